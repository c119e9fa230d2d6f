//! The `simplepath` integrator (book §13.3; pbrt-v4 `SimplePathIntegrator`):
//! a path tracer without MIS that samples either lights (uniformly chosen)
//! or emission by BSDF sampling, and either the BSDF or uniform directions.

use crate::bxdfs::{BxDFReflTransFlags, TransportMode};
use crate::geometry::RayDifferential;
use crate::lights::LightSampleContext;
use crate::lightsamplers::LightSampler;
use crate::render::scene::RenderScene;
use crate::spectrum::{SampledSpectrum, SampledWavelengths};
use crate::util::sampling::{
    sample_uniform_hemisphere, sample_uniform_sphere, uniform_hemisphere_pdf, uniform_sphere_pdf,
};

use super::{get_bsdf, intersect, surface_le, unoccluded, ThreadCtx};

/// `Integrator "simplepath"`: `maxdepth` 5, `samplelights` true, `samplebsdf` true.
#[derive(Clone, Debug)]
pub struct SimplePathIntegrator {
    pub max_depth: i32,
    pub sample_lights: bool,
    pub sample_bsdf: bool,
    /// Always uniform, as pbrt-v4's.
    pub light_sampler: LightSampler,
}

impl SimplePathIntegrator {
    pub fn li(
        &self,
        scene: &RenderScene,
        mut ray: RayDifferential,
        lambda: &mut SampledWavelengths,
        ctx: &mut ThreadCtx,
    ) -> SampledSpectrum {
        let mut l = SampledSpectrum::splat(0.0);
        let mut beta = SampledSpectrum::splat(1.0);
        let mut specular_bounce = true;
        let mut depth = 0;
        while beta.is_nonzero() {
            let Some(hit) = intersect(scene, &ray.ray, f32::INFINITY, &mut ctx.counters) else {
                if !self.sample_lights || specular_bounce {
                    for &i in &scene.infinite_lights {
                        l += beta * scene.lights[i as usize].le(&ray.ray, lambda);
                    }
                }
                break;
            };
            ctx.counters.path_vertices += 1;
            let mut si = hit.si;
            if !self.sample_lights || specular_bounce {
                l += beta * surface_le(scene, &si, -ray.ray.d, lambda);
            }
            if depth == self.max_depth {
                break;
            }
            depth += 1;
            let Some(bsdf) = get_bsdf(scene, &mut si, &ray, lambda, &mut ctx.sampler) else {
                specular_bounce = true;
                si.skip_intersection(&mut ray, hit.t_hit);
                continue;
            };
            let wo = -ray.ray.d;
            if self.sample_lights {
                if let Some(sl) = self.light_sampler.sample_no_ctx(ctx.sampler.get_1d()) {
                    let u_light = ctx.sampler.get_2d();
                    let lctx = LightSampleContext::from_si(&si);
                    if let Some(ls) = scene.lights[sl.light as usize].sample_li(&lctx, u_light.into(), lambda, false) {
                        if ls.l.is_nonzero() && ls.pdf > 0.0 {
                            let f = bsdf.f(wo, ls.wi, TransportMode::Radiance) * ls.wi.dot(si.shading.n).abs();
                            if f.is_nonzero() && unoccluded(scene, &si, &ls.p_light, &mut ctx.counters) {
                                l += beta * f * ls.l / (sl.p * ls.pdf);
                            }
                        }
                    }
                }
            }
            if self.sample_bsdf {
                let u = ctx.sampler.get_1d();
                let u2 = ctx.sampler.get_2d();
                let Some(bs) = bsdf.sample_f(wo, u, u2.into(), TransportMode::Radiance, BxDFReflTransFlags::ALL)
                else {
                    break;
                };
                beta *= bs.f * bs.wi.dot(si.shading.n).abs() / bs.pdf;
                specular_bounce = bs.is_specular();
                ray = RayDifferential::new(si.spawn_ray(bs.wi));
            } else {
                let flags = bsdf.flags();
                let u = ctx.sampler.get_2d().into();
                let (wi, pdf) = if flags.is_reflective() && flags.is_transmissive() {
                    (sample_uniform_sphere(u), uniform_sphere_pdf())
                } else {
                    let mut wi = sample_uniform_hemisphere(u);
                    let side = wo.dot(si.n) * wi.dot(si.n);
                    if (flags.is_reflective() && side < 0.0) || (flags.is_transmissive() && side > 0.0) {
                        wi = -wi;
                    }
                    (wi, uniform_hemisphere_pdf())
                };
                beta *= bsdf.f(wo, wi, TransportMode::Radiance) * wi.dot(si.shading.n).abs() / pdf;
                specular_bounce = false;
                ray = RayDifferential::new(si.spawn_ray(wi));
            }
        }
        l
    }
}
