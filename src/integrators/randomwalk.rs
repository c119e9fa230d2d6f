//! The `randomwalk` integrator (book §1.3.6; pbrt-v4 `RandomWalkIntegrator`):
//! uniformly sampled directions on the sphere at every hit, no light
//! sampling. A teaching integrator; its estimate is unbiased but noisy.

use crate::bxdfs::TransportMode;
use crate::geometry::RayDifferential;
use crate::render::scene::RenderScene;
use crate::spectrum::{SampledSpectrum, SampledWavelengths};
use crate::util::sampling::sample_uniform_sphere;

use super::{get_bsdf, intersect, surface_le, ThreadCtx};

/// `Integrator "randomwalk"`: `maxdepth` 5.
#[derive(Clone, Debug)]
pub struct RandomWalkIntegrator {
    pub max_depth: i32,
}

impl RandomWalkIntegrator {
    /// pbrt-v4 recurses; this walks the same path iteratively, carrying the
    /// product of the factors.
    pub fn li(
        &self,
        scene: &RenderScene,
        mut ray: RayDifferential,
        lambda: &mut SampledWavelengths,
        ctx: &mut ThreadCtx,
        mut depth: i32,
    ) -> SampledSpectrum {
        let mut l = SampledSpectrum::splat(0.0);
        let mut beta = SampledSpectrum::splat(1.0);
        loop {
            let Some(hit) = intersect(scene, &ray.ray, f32::INFINITY, &mut ctx.counters) else {
                for &i in &scene.infinite_lights {
                    l += beta * scene.lights[i as usize].le(&ray.ray, lambda);
                }
                return l;
            };
            ctx.counters.path_vertices += 1;
            let mut si = hit.si;
            let wo = -ray.ray.d;
            l += beta * surface_le(scene, &si, wo, lambda);
            if depth == self.max_depth {
                return l;
            }
            let Some(bsdf) = get_bsdf(scene, &mut si, &ray, lambda, &mut ctx.sampler) else { return l };
            let wp = sample_uniform_sphere(ctx.sampler.get_2d().into());
            let fcos = bsdf.f(wo, wp, TransportMode::Radiance) * wp.dot(si.shading.n).abs();
            if !fcos.is_nonzero() {
                return l;
            }
            beta *= fcos * (4.0 * std::f32::consts::PI);
            ray = RayDifferential::new(si.spawn_ray(wp));
            depth += 1;
        }
    }
}
