//! The spotlight (book §12.1.1; pbrt-v4 `SpotLight`): a point light whose
//! intensity is full inside a cone, falls off by a smoothstep over a band
//! at its edge and is zero outside.
//!
//! Parameters (`LightSource "spot"`):
//! | name | type | default | meaning |
//! |---|---|---|---|
//! | `I` | spectrum | colour space illuminant | intensity on the axis |
//! | `scale` | float | 1 | multiplies `I` (after photometric normalisation) |
//! | `power` | float | −1 | if > 0, the total emitted power |
//! | `coneangle` | float | 30 | total half-angle of the cone (degrees) |
//! | `conedeltaangle` | float | 5 | width of the falloff band inside it (degrees) |
//! | `from`, `to` | point3 | (0,0,0), (0,0,1) | position and aim in light space |

use std::f32::consts::PI;
use std::path::Path;
use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::common::{point_source_li, 
    dense, frame_transform, photometric, sample_smooth_step, smooth_step,
    smooth_step_pdf, spectrum_or_illuminant,
};
use super::{LightBounds, LightLeSample, LightLiSample, LightSampleContext};
use crate::geometry::vecmath::{safe_sqrt, spherical_direction};
use crate::geometry::{Bounds3f, Frame, MediumInterface, MediumRef, Ray};
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{Result, SceneError};
use crate::spectrum::{DenselySampledSpectrum, SampledSpectrum, SampledWavelengths, Spectrum};
use crate::util::error::Reporter;
use crate::util::sampling::{sample_discrete, sample_uniform_cone, uniform_cone_pdf};
use crate::util::transform::Transform;

/// A spotlight at the light-space origin shining along +z.
#[derive(Clone, Debug)]
pub struct SpotLight {
    render_from_light: Transform,
    medium_interface: MediumInterface,
    i: Arc<DenselySampledSpectrum>,
    scale: f32,
    cos_falloff_start: f32,
    cos_falloff_end: f32,
}

/// 2π ∫ smoothstep over the cone: the solid-angle measure of the
/// spotlight's emission (pbrt-v4 `SpotLight::Phi` without the spectrum).
fn cone_measure(cos_start: f32, cos_end: f32) -> f32 {
    2.0 * PI * ((1.0 - cos_start) + (cos_start - cos_end) / 2.0)
}

impl SpotLight {
    /// `total_width` and `falloff_start` are half-angles in degrees, the
    /// latter not larger than the former.
    pub fn new(
        render_from_light: Transform,
        medium_interface: MediumInterface,
        i: &Spectrum,
        scale: f32,
        total_width: f32,
        falloff_start: f32,
    ) -> SpotLight {
        SpotLight {
            render_from_light,
            medium_interface,
            i: dense(i),
            scale,
            cos_falloff_end: total_width.to_radians().cos(),
            cos_falloff_start: falloff_start.to_radians().cos(),
        }
    }

    /// pbrt-v4 `SpotLight::Create`.
    pub fn create(
        render_from_light: &Transform,
        medium: MediumRef,
        params: &ParameterDictionary,
        search_dir: Option<&Path>,
        reporter: &mut Reporter,
    ) -> Result<SpotLight> {
        let i = spectrum_or_illuminant(params, "I", search_dir, reporter)?;
        let mut sc = params.get_one_float("scale", 1.0)?;
        let coneangle = params.get_one_float("coneangle", 30.0)?;
        let conedelta = params.get_one_float("conedeltaangle", 5.0)?;
        if conedelta < 0.0 {
            return Err(SceneError::new(
                params.loc("conedeltaangle"),
                format!("spot: \"conedeltaangle\" {conedelta} must not be negative"),
            ));
        }
        let from = Vec3::from(params.get_one_point3("from", [0.0; 3])?);
        let to = Vec3::from(params.get_one_point3("to", [0.0, 0.0, 1.0])?);
        if from == to {
            return Err(SceneError::new(
                params.loc("to").or(params.loc("from")),
                "spot: \"from\" and \"to\" are the same point",
            ));
        }
        let dir_to_z = frame_transform(&Frame::from_z((to - from).normalize()));
        let t = *render_from_light * Transform::translate(from) * dir_to_z.inverse();

        sc /= photometric(&i);
        let phi_v = params.get_one_float("power", -1.0)?;
        if phi_v > 0.0 {
            let cos_end = coneangle.to_radians().cos();
            let cos_start = (coneangle - conedelta).to_radians().cos();
            sc *= phi_v / cone_measure(cos_start, cos_end);
        }
        Ok(SpotLight::new(
            t,
            MediumInterface::uniform(medium),
            &i,
            sc,
            coneangle,
            coneangle - conedelta,
        ))
    }

    pub fn position(&self) -> Vec3 {
        self.render_from_light.apply_point(Vec3::ZERO)
    }

    /// Radiant intensity in the light-space direction `w` (unit).
    pub fn intensity(&self, w: Vec3, lambda: &SampledWavelengths) -> SampledSpectrum {
        smooth_step(w.z, self.cos_falloff_end, self.cos_falloff_start)
            * self.scale
            * self.i.sample(lambda)
    }

    pub fn sample_li(
        &self,
        ctx: &LightSampleContext,
        _u: Vec2,
        lambda: &SampledWavelengths,
        _allow_incomplete_pdf: bool,
    ) -> Option<LightLiSample> {
        point_source_li(&self.render_from_light, self.medium_interface, ctx, true, |w| {
            self.intensity(w.normalize(), lambda)
        })
    }

    pub fn pdf_li(&self, _ctx: &LightSampleContext, _wi: Vec3, _allow_incomplete_pdf: bool) -> f32 {
        0.0
    }

    pub fn phi(&self, lambda: &SampledWavelengths) -> SampledSpectrum {
        self.scale
            * self.i.sample(lambda)
            * cone_measure(self.cos_falloff_start, self.cos_falloff_end)
    }

    pub fn bounds(&self) -> LightBounds {
        let p = self.position();
        let w = self.render_from_light.apply_vector(Vec3::Z).normalize();
        let phi = self.scale * self.i.max_value() * 4.0 * PI;
        let mut cos_theta_e = (self.cos_falloff_end.acos() - self.cos_falloff_start.acos()).cos();
        // pbrt-v4's slop for round-off in the importance's cos θ'.
        if cos_theta_e == 1.0 && self.cos_falloff_end != self.cos_falloff_start {
            cos_theta_e = 0.999;
        }
        LightBounds::new(
            Bounds3f::from_point(p),
            w,
            phi,
            self.cos_falloff_start,
            cos_theta_e,
            false,
        )
    }

    /// The probabilities of sampling the inner cone and the falloff band.
    fn section_weights(&self) -> [f32; 2] {
        [
            1.0 - self.cos_falloff_start,
            (self.cos_falloff_start - self.cos_falloff_end) / 2.0,
        ]
    }

    pub fn sample_le(
        &self,
        u1: Vec2,
        u2: Vec2,
        lambda: &SampledWavelengths,
        time: f32,
    ) -> Option<LightLeSample> {
        let (section, section_pdf, _) = sample_discrete(&self.section_weights(), u2.x)?;
        let (w_light, pdf_dir) = if section == 0 {
            (
                sample_uniform_cone(u1, self.cos_falloff_start),
                uniform_cone_pdf(self.cos_falloff_start) * section_pdf,
            )
        } else {
            let cos_theta = sample_smooth_step(u1.x, self.cos_falloff_end, self.cos_falloff_start);
            let sin_theta = safe_sqrt(1.0 - cos_theta * cos_theta);
            let w = spherical_direction(sin_theta, cos_theta, u1.y * 2.0 * PI);
            let pdf = smooth_step_pdf(cos_theta, self.cos_falloff_end, self.cos_falloff_start)
                * section_pdf
                / (2.0 * PI);
            (w, pdf)
        };
        let ray = Ray::with_time(
            self.position(),
            self.render_from_light.apply_vector(w_light),
            time,
            self.medium_interface.outside,
        );
        Some(LightLeSample {
            l: self.intensity(w_light, lambda),
            ray,
            intr: None,
            pdf_pos: 1.0,
            pdf_dir,
        })
    }

    pub fn pdf_le(&self, ray: &Ray) -> (f32, f32) {
        let p = self.section_weights();
        let cos_theta = self
            .render_from_light
            .apply_inverse_vector(ray.d)
            .normalize()
            .z;
        let pdf_dir = if cos_theta >= self.cos_falloff_start {
            uniform_cone_pdf(self.cos_falloff_start) * p[0] / (p[0] + p[1])
        } else {
            smooth_step_pdf(cos_theta, self.cos_falloff_end, self.cos_falloff_start) * p[1]
                / ((p[0] + p[1]) * (2.0 * PI))
        };
        (0.0, pdf_dir)
    }
}
