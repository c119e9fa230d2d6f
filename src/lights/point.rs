//! The isotropic point light (book §12.1; pbrt-v4 `PointLight`).
//!
//! Parameters (`LightSource "point"`):
//! | name | type | default | meaning |
//! |---|---|---|---|
//! | `I` | spectrum | colour space illuminant | radiant intensity spectrum |
//! | `scale` | float | 1 | multiplies `I` (after photometric normalisation) |
//! | `power` | float | −1 | if > 0, the total power (`I` scaled by power/4π) |
//! | `from` | point3 | (0,0,0) | position in light space |

use std::f32::consts::PI;
use std::path::Path;
use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::common::{point_source_li, dense, photometric, spectrum_or_illuminant};
use super::{LightBounds, LightLeSample, LightLiSample, LightSampleContext};
use crate::geometry::{Bounds3f, MediumInterface, MediumRef, Ray};
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::Result;
use crate::spectrum::{DenselySampledSpectrum, SampledSpectrum, SampledWavelengths, Spectrum};
use crate::util::error::Reporter;
use crate::util::sampling::{sample_uniform_sphere, uniform_sphere_pdf};
use crate::util::transform::Transform;

/// A point emitting intensity `scale · I` equally in all directions.
#[derive(Clone, Debug)]
pub struct PointLight {
    render_from_light: Transform,
    medium_interface: MediumInterface,
    i: Arc<DenselySampledSpectrum>,
    scale: f32,
}

impl PointLight {
    /// At the light-space origin.
    pub fn new(
        render_from_light: Transform,
        medium_interface: MediumInterface,
        i: &Spectrum,
        scale: f32,
    ) -> PointLight {
        PointLight {
            render_from_light,
            medium_interface,
            i: dense(i),
            scale,
        }
    }

    /// pbrt-v4 `PointLight::Create`.
    pub fn create(
        render_from_light: &Transform,
        medium: MediumRef,
        params: &ParameterDictionary,
        search_dir: Option<&Path>,
        reporter: &mut Reporter,
    ) -> Result<PointLight> {
        let i = spectrum_or_illuminant(params, "I", search_dir, reporter)?;
        let mut sc = params.get_one_float("scale", 1.0)?;
        sc /= photometric(&i);
        let phi_v = params.get_one_float("power", -1.0)?;
        if phi_v > 0.0 {
            sc *= phi_v / (4.0 * PI);
        }
        let from = Vec3::from(params.get_one_point3("from", [0.0; 3])?);
        let t = *render_from_light * Transform::translate(from);
        Ok(PointLight::new(t, MediumInterface::uniform(medium), &i, sc))
    }

    /// The light's position in rendering space.
    pub fn position(&self) -> Vec3 {
        self.render_from_light.apply_point(Vec3::ZERO)
    }

    pub fn sample_li(
        &self,
        ctx: &LightSampleContext,
        _u: Vec2,
        lambda: &SampledWavelengths,
        _allow_incomplete_pdf: bool,
    ) -> Option<LightLiSample> {
        point_source_li(&self.render_from_light, self.medium_interface, ctx, false, |_| {
            self.scale * self.i.sample(lambda)
        })
    }

    pub fn pdf_li(&self, _ctx: &LightSampleContext, _wi: Vec3, _allow_incomplete_pdf: bool) -> f32 {
        0.0
    }

    pub fn phi(&self, lambda: &SampledWavelengths) -> SampledSpectrum {
        4.0 * PI * self.scale * self.i.sample(lambda)
    }

    pub fn bounds(&self) -> LightBounds {
        let p = self.position();
        let phi = 4.0 * PI * self.scale * self.i.max_value();
        LightBounds::new(
            Bounds3f::from_point(p),
            Vec3::Z,
            phi,
            PI.cos(),
            (PI / 2.0).cos(),
            false,
        )
    }

    pub fn sample_le(
        &self,
        u1: Vec2,
        _u2: Vec2,
        lambda: &SampledWavelengths,
        time: f32,
    ) -> Option<LightLeSample> {
        let ray = Ray::with_time(
            self.position(),
            sample_uniform_sphere(u1),
            time,
            self.medium_interface.outside,
        );
        Some(LightLeSample {
            l: self.scale * self.i.sample(lambda),
            ray,
            intr: None,
            pdf_pos: 1.0,
            pdf_dir: uniform_sphere_pdf(),
        })
    }

    pub fn pdf_le(&self, _ray: &Ray) -> (f32, f32) {
        (0.0, uniform_sphere_pdf())
    }
}
