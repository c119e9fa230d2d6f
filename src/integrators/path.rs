//! The `path` integrator (book §13.4; pbrt-v4 `PathIntegrator`): unidirectional
//! path tracing with next-event estimation, multiple importance sampling of
//! light and BSDF samples (power heuristic), and Russian roulette.

use crate::bxdfs::{BxDFReflTransFlags, TransportMode, BSDF};
use crate::film::VisibleSurface;
use crate::geometry::interaction::SurfaceInteraction;
use crate::geometry::RayDifferential;
use crate::lights::{is_delta_light, LightSampleContext};
use crate::lightsamplers::LightSampler;
use crate::render::scene::RenderScene;
use crate::spectrum::{SampledSpectrum, SampledWavelengths};
use crate::util::sampling::power_heuristic;

use super::{
    get_bsdf, intersect, sample_light, spawn_after_scatter, surface_le, unoccluded, visible_surface, ThreadCtx,
};

/// `Integrator "path"`: `maxdepth` 5, `lightsampler` "bvh", `regularize` false.
#[derive(Clone, Debug)]
pub struct PathIntegrator {
    pub max_depth: i32,
    pub light_sampler: LightSampler,
    pub regularize: bool,
}

impl PathIntegrator {
    pub fn li(
        &self,
        scene: &RenderScene,
        mut ray: RayDifferential,
        lambda: &mut SampledWavelengths,
        ctx: &mut ThreadCtx,
        mut visible: Option<&mut Option<VisibleSurface>>,
    ) -> SampledSpectrum {
        let mut l = SampledSpectrum::splat(0.0);
        let mut beta = SampledSpectrum::splat(1.0);
        let mut depth = 0;
        let mut p_b = 1.0f32;
        let mut eta_scale = 1.0f32;
        let mut specular_bounce = false;
        let mut any_non_specular = false;
        let mut prev_ctx = LightSampleContext::default();
        loop {
            let Some(hit) = intersect(scene, &ray.ray, f32::INFINITY, &mut ctx.counters) else {
                for &i in &scene.infinite_lights {
                    let light = &scene.lights[i as usize];
                    let le = light.le(&ray.ray, lambda);
                    if depth == 0 || specular_bounce {
                        l += beta * le;
                    } else {
                        let p_l = self.light_sampler.pmf(&prev_ctx, i) * light.pdf_li(&prev_ctx, ray.ray.d, true);
                        l += beta * power_heuristic(1, p_b, 1, p_l) * le;
                    }
                }
                break;
            };
            ctx.counters.path_vertices += 1;
            let mut si = hit.si;
            let le = surface_le(scene, &si, -ray.ray.d, lambda);
            if le.is_nonzero() {
                if depth == 0 || specular_bounce {
                    l += beta * le;
                } else if let Some(li) = si.area_light {
                    let light = &scene.lights[li as usize];
                    let p_l = self.light_sampler.pmf(&prev_ctx, li) * light.pdf_li(&prev_ctx, ray.ray.d, true);
                    l += beta * power_heuristic(1, p_b, 1, p_l) * le;
                }
            }
            let Some(mut bsdf) = get_bsdf(scene, &mut si, &ray, lambda, &mut ctx.sampler) else {
                specular_bounce = true;
                si.skip_intersection(&mut ray, hit.t_hit);
                continue;
            };
            if depth == 0 {
                if let Some(v) = visible.as_deref_mut() {
                    *v = Some(visible_surface(&si, &bsdf));
                }
            }
            if self.regularize && any_non_specular {
                bsdf.regularize();
            }
            if depth == self.max_depth {
                break;
            }
            depth += 1;
            if bsdf.flags().is_non_specular() {
                l += beta * self.sample_ld(scene, &si, &bsdf, lambda, ctx);
            }
            let wo = -ray.ray.d;
            let u = ctx.sampler.get_1d();
            let u2 = ctx.sampler.get_2d();
            let Some(bs) = bsdf.sample_f(wo, u, u2.into(), TransportMode::Radiance, BxDFReflTransFlags::ALL) else {
                break;
            };
            beta *= bs.f * bs.wi.dot(si.shading.n).abs() / bs.pdf;
            p_b = if bs.pdf_is_proportional {
                bsdf.pdf(wo, bs.wi, TransportMode::Radiance, BxDFReflTransFlags::ALL)
            } else {
                bs.pdf
            };
            specular_bounce = bs.is_specular();
            any_non_specular |= !bs.is_specular();
            if bs.is_transmission() {
                eta_scale *= bs.eta * bs.eta;
            }
            prev_ctx = LightSampleContext::from_si(&si);
            ray = spawn_after_scatter(&si, &ray, &bs);
            let rr_beta = beta * eta_scale;
            if rr_beta.max_component_value() < 1.0 && depth > 1 {
                let q = (1.0 - rr_beta.max_component_value()).max(0.0);
                if ctx.sampler.get_1d() < q {
                    break;
                }
                beta /= 1.0 - q;
            }
        }
        l
    }

    /// Light-sampled direct illumination with MIS (pbrt-v4
    /// `PathIntegrator::SampleLd`).
    fn sample_ld(
        &self,
        scene: &RenderScene,
        si: &SurfaceInteraction,
        bsdf: &BSDF,
        lambda: &SampledWavelengths,
        ctx: &mut ThreadCtx,
    ) -> SampledSpectrum {
        let zero = SampledSpectrum::splat(0.0);
        let Some((light, ls, p_light)) = sample_light(scene, &self.light_sampler, si, bsdf, lambda, ctx) else {
            return zero;
        };
        let (wo, wi) = (si.wo, ls.wi);
        let f = bsdf.f(wo, wi, TransportMode::Radiance) * wi.dot(si.shading.n).abs();
        if !f.is_nonzero() || !unoccluded(scene, si, &ls.p_light, &mut ctx.counters) {
            return zero;
        }
        let p_l = p_light * ls.pdf;
        if is_delta_light(light.light_type()) {
            ls.l * f / p_l
        } else {
            let p_b = bsdf.pdf(wo, wi, TransportMode::Radiance, BxDFReflTransFlags::ALL);
            ls.l * f * (power_heuristic(1, p_l, 1, p_b) / p_l)
        }
    }
}
