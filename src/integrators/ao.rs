//! The `ambientocclusion` integrator (pbrt-v4 `AOIntegrator`): the fraction
//! of the hemisphere around the first hit's geometric normal that is
//! unoccluded within `maxdistance`, times the colour space's illuminant
//! normalised to luminance 1, so that a fully open point is 1.

use crate::geometry::frame::Frame;
use crate::geometry::RayDifferential;
use crate::render::scene::RenderScene;
use crate::spectrum::{SampledSpectrum, SampledWavelengths, Spectrum};
use crate::util::sampling::{cosine_hemisphere_pdf, sample_cosine_hemisphere, sample_uniform_hemisphere, uniform_hemisphere_pdf};

use super::{get_bsdf, intersect, ThreadCtx};

/// `Integrator "ambientocclusion"`: `cossample` true, `maxdistance` infinity.
#[derive(Clone, Debug)]
pub struct AmbientOcclusionIntegrator {
    pub cos_sample: bool,
    pub max_distance: f32,
    pub illuminant: Spectrum,
    /// 1 / the illuminant's photometric value.
    pub illum_scale: f32,
}

impl AmbientOcclusionIntegrator {
    pub fn new(cos_sample: bool, max_distance: f32, illuminant: Spectrum) -> Self {
        let illum_scale = 1.0 / crate::spectrum::spectrum_to_photometric(&illuminant);
        AmbientOcclusionIntegrator { cos_sample, max_distance, illuminant, illum_scale }
    }

    pub fn li(
        &self,
        scene: &RenderScene,
        mut ray: RayDifferential,
        lambda: &mut SampledWavelengths,
        ctx: &mut ThreadCtx,
    ) -> SampledSpectrum {
        let zero = SampledSpectrum::splat(0.0);
        // Each pass goes through one interface surface.
        for _ in 0..256 {
            let Some(hit) = intersect(scene, &ray.ray, f32::INFINITY, &mut ctx.counters) else { return zero };
            let mut si = hit.si;
            if get_bsdf(scene, &mut si, &ray, lambda, &mut ctx.sampler).is_none() {
                si.skip_intersection(&mut ray, hit.t_hit);
                continue;
            }
            let n = crate::geometry::vecmath::face_forward(si.n, -ray.ray.d);
            let u = ctx.sampler.get_2d().into();
            let (wi, pdf) = if self.cos_sample {
                let w = sample_cosine_hemisphere(u);
                (w, cosine_hemisphere_pdf(w.z.abs()))
            } else {
                (sample_uniform_hemisphere(u), uniform_hemisphere_pdf())
            };
            if pdf == 0.0 {
                return zero;
            }
            let wi = Frame::from_z(n).from_local(wi);
            let r = si.spawn_ray(wi);
            ctx.counters.shadow_tests += 1;
            if !scene.aggregate.intersect_p(&r, self.max_distance) {
                return self.illuminant.sample(lambda) * (self.illum_scale * wi.dot(n) / (std::f32::consts::PI * pdf));
            }
            return zero;
        }
        zero
    }
}
