//! The `volpath` integrator, pbrt-v4's default (book §14.2; pbrt-v4
//! `VolPathIntegrator`), for scenes without participating media: path
//! tracing whose MIS weights are carried as the rescaled path
//! probabilities `r_u` (unidirectional) and `r_l` (light), as pbrt-v4
//! does, so that media (a later issue) add their events to the same state.
//! Scenes with media are refused when the scene is created, until then.
//!
//! The sample dimensions are drawn as pbrt-v4 draws them without media:
//! light choice and light point, BSDF sample, and a Russian-roulette value
//! at every vertex.

use crate::bxdfs::{BxDFReflTransFlags, TransportMode, BSDF};
use crate::film::VisibleSurface;
use crate::geometry::interaction::SurfaceInteraction;
use crate::geometry::RayDifferential;
use crate::lights::{is_delta_light, LightSampleContext};
use crate::lightsamplers::LightSampler;
use crate::render::scene::RenderScene;
use crate::spectrum::{SampledSpectrum, SampledWavelengths};

use super::{
    get_bsdf, intersect, sample_light, spawn_after_scatter, surface_le, visible_surface, Counters, ThreadCtx,
    SHADOW_EPSILON,
};
use crate::geometry::interaction::Interaction;

/// Whether light passes from `to` to `from`: surfaces with a material block
/// it, `interface` surfaces (medium boundaries) do not (the surface part of
/// pbrt-v4's transmittance loop in `VolPathIntegrator::SampleLd`).
fn transmits(scene: &RenderScene, from: &SurfaceInteraction, to: &Interaction, c: &mut Counters) -> bool {
    let mut ray = from.spawn_ray_to_interaction(to);
    // Each step passes one surface; a bound keeps a degenerate scene finite.
    for _ in 0..256 {
        if ray.d == glam::Vec3::ZERO {
            return true;
        }
        c.shadow_tests += 1;
        match scene.aggregate.intersect(&ray, 1.0 - SHADOW_EPSILON) {
            None => return true,
            Some(h) if h.si.material.is_some() => return false,
            Some(h) => ray = h.si.spawn_ray_to_interaction(to),
        }
    }
    false
}

/// `Integrator "volpath"`: `maxdepth` 5, `lightsampler` "bvh", `regularize` false.
#[derive(Clone, Debug)]
pub struct VolPathIntegrator {
    pub max_depth: i32,
    pub light_sampler: LightSampler,
    pub regularize: bool,
}

impl VolPathIntegrator {
    pub fn li(
        &self,
        scene: &RenderScene,
        mut ray: RayDifferential,
        lambda: &mut SampledWavelengths,
        ctx: &mut ThreadCtx,
        mut visible: Option<&mut Option<VisibleSurface>>,
    ) -> SampledSpectrum {
        let one = SampledSpectrum::splat(1.0);
        let mut l = SampledSpectrum::splat(0.0);
        let mut beta = one;
        let r_u = one;
        let mut r_l = one;
        let mut specular_bounce = false;
        let mut any_non_specular = false;
        let mut depth = 0;
        let mut eta_scale = 1.0f32;
        let mut prev_ctx = LightSampleContext::default();
        loop {
            let Some(hit) = intersect(scene, &ray.ray, f32::INFINITY, &mut ctx.counters) else {
                for &i in &scene.infinite_lights {
                    let light = &scene.lights[i as usize];
                    let le = light.le(&ray.ray, lambda);
                    if !le.is_nonzero() {
                        continue;
                    }
                    if depth == 0 || specular_bounce {
                        l += beta * le / r_u.average();
                    } else {
                        let p_l = self.light_sampler.pmf(&prev_ctx, i) * light.pdf_li(&prev_ctx, ray.ray.d, true);
                        r_l *= p_l;
                        l += beta * le / (r_u + r_l).average();
                    }
                }
                break;
            };
            ctx.counters.path_vertices += 1;
            let mut si = hit.si;
            let le = surface_le(scene, &si, -ray.ray.d, lambda);
            if le.is_nonzero() {
                if depth == 0 || specular_bounce {
                    l += beta * le / r_u.average();
                } else if let Some(li) = si.area_light {
                    let light = &scene.lights[li as usize];
                    let p_l = self.light_sampler.pmf(&prev_ctx, li) * light.pdf_li(&prev_ctx, ray.ray.d, true);
                    r_l *= p_l;
                    l += beta * le / (r_u + r_l).average();
                }
            }
            let Some(mut bsdf) = get_bsdf(scene, &mut si, &ray, lambda, &mut ctx.sampler) else {
                si.skip_intersection(&mut ray, hit.t_hit);
                continue;
            };
            if depth == 0 {
                if let Some(v) = visible.as_deref_mut() {
                    *v = Some(visible_surface(&si, &bsdf));
                }
            }
            if depth >= self.max_depth {
                return l;
            }
            depth += 1;
            if self.regularize && any_non_specular {
                bsdf.regularize();
            }
            if bsdf.flags().is_non_specular() {
                l += self.sample_ld(scene, &si, &bsdf, lambda, ctx, beta, r_u);
            }
            prev_ctx = LightSampleContext::from_si(&si);
            let wo = si.wo;
            let u = ctx.sampler.get_1d();
            let u2 = ctx.sampler.get_2d();
            let Some(bs) = bsdf.sample_f(wo, u, u2.into(), TransportMode::Radiance, BxDFReflTransFlags::ALL) else {
                break;
            };
            beta *= bs.f * bs.wi.dot(si.shading.n).abs() / bs.pdf;
            r_l = if bs.pdf_is_proportional {
                r_u / bsdf.pdf(wo, bs.wi, TransportMode::Radiance, BxDFReflTransFlags::ALL)
            } else {
                r_u / bs.pdf
            };
            specular_bounce = bs.is_specular();
            any_non_specular |= !bs.is_specular();
            if bs.is_transmission() {
                eta_scale *= bs.eta * bs.eta;
            }
            ray = spawn_after_scatter(&si, &ray, &bs);
            if !beta.is_nonzero() {
                break;
            }
            let rr_beta = beta * eta_scale / r_u.average();
            let u_rr = ctx.sampler.get_1d();
            if rr_beta.max_component_value() < 1.0 && depth > 1 {
                let q = (1.0 - rr_beta.max_component_value()).max(0.0);
                if u_rr < q {
                    break;
                }
                beta /= 1.0 - q;
            }
        }
        l
    }

    /// Light-sampled direct illumination (pbrt-v4
    /// `VolPathIntegrator::SampleLd` on a surface, without media).
    #[allow(clippy::too_many_arguments)]
    fn sample_ld(
        &self,
        scene: &RenderScene,
        si: &SurfaceInteraction,
        bsdf: &BSDF,
        lambda: &SampledWavelengths,
        ctx: &mut ThreadCtx,
        beta: SampledSpectrum,
        r_p: SampledSpectrum,
    ) -> SampledSpectrum {
        let zero = SampledSpectrum::splat(0.0);
        let Some((light, ls, p_light)) = sample_light(scene, &self.light_sampler, si, bsdf, lambda, ctx) else {
            return zero;
        };
        let p_l = p_light * ls.pdf;
        let (wo, wi) = (si.wo, ls.wi);
        let f_hat = bsdf.f(wo, wi, TransportMode::Radiance) * wi.dot(si.shading.n).abs();
        if !f_hat.is_nonzero() {
            return zero;
        }
        let scatter_pdf = bsdf.pdf(wo, wi, TransportMode::Radiance, BxDFReflTransFlags::ALL);
        if !transmits(scene, si, &ls.p_light, &mut ctx.counters) {
            return zero;
        }
        let r_l = r_p * p_l;
        let r_u = r_p * scatter_pdf;
        if is_delta_light(light.light_type()) {
            beta * f_hat * ls.l / r_l.average()
        } else {
            beta * f_hat * ls.l / (r_l + r_u).average()
        }
    }
}
