//! The spherical camera (pbrt-v4 `SphericalCamera`, book §5.3): every
//! direction from one point, the film being a map of the sphere.
//!
//! Parameters: `string mapping` "equalarea" (default: Clarberg's square
//! equal-area octahedral map, as image infinite lights use) or
//! "equirectangular" (θ = π v from +y, φ = 2π u); the projective
//! parameters are read, so they are not reported unused, but ignored.
//!
//! Camera space is y up: both maps are computed about +z and then y and z
//! are swapped, as pbrt-v4 does.

use glam::{Vec2, Vec3};

use super::base::{finite_difference_differential, CameraBase};
use super::projective::read_projective_params;
use super::{base_from_params, CameraFilm, CameraRay, CameraRayDifferential, CameraSample};
use crate::geometry::vecmath::spherical_direction;
use crate::geometry::{MediumRef, Ray};
use crate::image::sky::{equal_area_square_to_sphere, wrap_equal_area_square};
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result, SceneError};
use crate::spectrum::{SampledSpectrum, SampledWavelengths};
use crate::util::error::Reporter;
use crate::util::transform::CameraTransform;

/// How the film maps onto the sphere of directions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SphericalMapping {
    EquiRectangular,
    EqualArea,
}

/// A camera seeing the whole sphere.
#[derive(Clone, Debug)]
pub struct SphericalCamera {
    pub base: CameraBase,
    pub mapping: SphericalMapping,
}

impl SphericalCamera {
    pub fn new(base: CameraBase, mapping: SphericalMapping) -> SphericalCamera {
        let mut cam = SphericalCamera { base, mapping };
        let m = cam
            .base
            .find_minimum_differentials(|s, l| cam.generate_ray_differential(s, l));
        cam.base.min_differentials = m;
        cam
    }

    /// pbrt-v4 `SphericalCamera::Create`.
    pub fn create(
        params: &ParameterDictionary,
        camera_transform: &CameraTransform,
        film: &CameraFilm,
        medium: MediumRef,
        loc: Option<&FileLoc>,
        reporter: &mut Reporter,
    ) -> Result<SphericalCamera> {
        let base = base_from_params(params, camera_transform, film, medium, loc, reporter)?;
        // Read (so they count as used) but unused, as in pbrt-v4.
        let _ = read_projective_params(params, film, 1e30, loc, reporter)?;
        let mapping = match params.get_one_string("mapping", "equalarea")?.as_str() {
            "equalarea" => SphericalMapping::EqualArea,
            "equirectangular" => SphericalMapping::EquiRectangular,
            m => {
                return Err(SceneError::new(
                    loc,
                    format!(
                        "{m}: unknown mapping for spherical camera. (Must be \"equalarea\" or \
                         \"equirectangular\".)"
                    ),
                ))
            }
        };
        Ok(SphericalCamera::new(base, mapping))
    }

    /// The camera-space direction for film coordinates `uv` in [0,1]²
    /// (film point over resolution).
    pub fn direction(&self, uv: Vec2) -> Vec3 {
        let d = match self.mapping {
            SphericalMapping::EquiRectangular => {
                let theta = std::f32::consts::PI * uv.y;
                let phi = 2.0 * std::f32::consts::PI * uv.x;
                spherical_direction(theta.sin(), theta.cos(), phi)
            }
            SphericalMapping::EqualArea => {
                let w = Vec2::from(wrap_equal_area_square(uv.to_array()));
                Vec3::from(equal_area_square_to_sphere([w.x, w.y]))
            }
        };
        Vec3::new(d.x, d.z, d.y)
    }

    pub fn generate_ray(
        &self,
        sample: CameraSample,
        _lambda: &SampledWavelengths,
    ) -> Option<CameraRay> {
        let res = self.base.full_resolution;
        let uv = sample.p_film / Vec2::new(res[0] as f32, res[1] as f32);
        let ray = Ray::with_time(
            Vec3::ZERO,
            self.direction(uv),
            self.base.sample_time(sample.time),
            self.base.medium,
        );
        Some(CameraRay {
            ray: self.base.render_from_camera_ray(&ray),
            weight: SampledSpectrum::splat(1.0),
        })
    }

    pub fn generate_ray_differential(
        &self,
        sample: CameraSample,
        lambda: &SampledWavelengths,
    ) -> Option<CameraRayDifferential> {
        finite_difference_differential(sample, |s| self.generate_ray(s, lambda))
    }
}
