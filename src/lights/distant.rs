//! The distant (directional) light (book §12.4; pbrt-v4 `DistantLight`):
//! radiance arriving from one direction everywhere in the scene.
//!
//! Parameters (`LightSource "distant"`):
//! | name | type | default | meaning |
//! |---|---|---|---|
//! | `L` | spectrum | colour space illuminant | emitted radiance |
//! | `scale` | float | 1 | multiplies `L` (after photometric normalisation) |
//! | `from`, `to` | point3 | (0,0,0), (0,0,1) | light arrives travelling from `from` towards `to` |
//! | `illuminance` | float | −1 | if > 0, the illuminance on a surface facing the light |

use std::f32::consts::PI;
use std::path::Path;
use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::common::{dense, light_interaction, photometric, spectrum_or_illuminant};
use super::{LightLeSample, LightLiSample, LightSampleContext};
use crate::geometry::vecmath::coordinate_system;
use crate::geometry::{Bounds3f, Frame, MediumRef, Ray};
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::Result;
use crate::spectrum::{DenselySampledSpectrum, SampledSpectrum, SampledWavelengths, Spectrum};
use crate::util::error::Reporter;
use crate::util::sampling::sample_uniform_disk_concentric;
use crate::util::transform::{Matrix4, Transform};

/// Light arriving from the light-space direction +z (the direction
/// towards the light).
#[derive(Clone, Debug)]
pub struct DistantLight {
    render_from_light: Transform,
    l_emit: Arc<DenselySampledSpectrum>,
    scale: f32,
    scene_center: Vec3,
    scene_radius: f32,
}

impl DistantLight {
    pub fn new(render_from_light: Transform, l: &Spectrum, scale: f32) -> DistantLight {
        DistantLight {
            render_from_light,
            l_emit: dense(l),
            scale,
            scene_center: Vec3::ZERO,
            scene_radius: 0.0,
        }
    }

    /// pbrt-v4 `DistantLight::Create`.
    pub fn create(
        render_from_light: &Transform,
        params: &ParameterDictionary,
        search_dir: Option<&Path>,
        reporter: &mut Reporter,
    ) -> Result<DistantLight> {
        let l = spectrum_or_illuminant(params, "L", search_dir, reporter)?;
        let mut sc = params.get_one_float("scale", 1.0)?;
        let from = Vec3::from(params.get_one_point3("from", [0.0; 3])?);
        let to = Vec3::from(params.get_one_point3("to", [0.0, 0.0, 1.0])?);
        if from == to {
            return Err(crate::scene::SceneError::new(
                params.loc("to").or(params.loc("from")),
                "distant: \"from\" and \"to\" are the same point",
            ));
        }
        let w = (from - to).normalize();
        let (v1, v2) = coordinate_system(w);
        let m = Matrix4::new([
            [v1.x, v2.x, w.x, 0.0],
            [v1.y, v2.y, w.y, 0.0],
            [v1.z, v2.z, w.z, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ]);
        let t = *render_from_light * Transform::from_matrix(m);
        sc /= photometric(&l);
        // As for infinite lights, illuminance is measured on a patch
        // facing the light.
        let e_v = params.get_one_float("illuminance", -1.0)?;
        if e_v > 0.0 {
            sc *= e_v;
        }
        Ok(DistantLight::new(t, &l, sc))
    }

    /// The unit direction towards the light.
    pub fn direction(&self) -> Vec3 {
        self.render_from_light.apply_vector(Vec3::Z).normalize()
    }

    pub fn preprocess(&mut self, scene_bounds: &Bounds3f) {
        let (c, r) = scene_bounds.bounding_sphere();
        self.scene_center = c;
        self.scene_radius = r;
    }

    pub fn sample_li(
        &self,
        ctx: &LightSampleContext,
        _u: Vec2,
        lambda: &SampledWavelengths,
        _allow_incomplete_pdf: bool,
    ) -> Option<LightLiSample> {
        let wi = self.direction();
        let p_outside = ctx.p() + wi * (2.0 * self.scene_radius);
        Some(LightLiSample {
            l: self.scale * self.l_emit.sample(lambda),
            wi,
            pdf: 1.0,
            p_light: light_interaction(p_outside, None),
        })
    }

    pub fn pdf_li(&self, _ctx: &LightSampleContext, _wi: Vec3, _allow_incomplete_pdf: bool) -> f32 {
        0.0
    }

    /// Power through the disk of the scene's bounding sphere.
    pub fn phi(&self, lambda: &SampledWavelengths) -> SampledSpectrum {
        self.scale * self.l_emit.sample(lambda) * PI * self.scene_radius * self.scene_radius
    }

    pub fn sample_le(
        &self,
        u1: Vec2,
        _u2: Vec2,
        lambda: &SampledWavelengths,
        time: f32,
    ) -> Option<LightLeSample> {
        let w = self.direction();
        let frame = Frame::from_z(w);
        let cd = sample_uniform_disk_concentric(u1);
        let p_disk =
            self.scene_center + self.scene_radius * frame.from_local(Vec3::new(cd.x, cd.y, 0.0));
        let ray = Ray::with_time(p_disk + self.scene_radius * w, -w, time, MediumRef::NONE);
        Some(LightLeSample {
            l: self.scale * self.l_emit.sample(lambda),
            ray,
            intr: None,
            pdf_pos: 1.0 / (PI * self.scene_radius * self.scene_radius),
            pdf_dir: 1.0,
        })
    }

    pub fn pdf_le(&self, _ray: &Ray) -> (f32, f32) {
        (1.0 / (PI * self.scene_radius * self.scene_radius), 0.0)
    }
}
