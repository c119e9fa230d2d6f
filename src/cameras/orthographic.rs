//! The orthographic camera (pbrt-v4 `OrthographicCamera`, book §5.2.1):
//! parallel rays along +z from the screen window, optionally through a
//! thin lens.
//!
//! Parameters: the projective ones (`lensradius` 0, `focaldistance` 1e6,
//! `frameaspectratio`, `screenwindow`) and the shutter; nothing else.

use glam::Vec3;

use super::base::{CameraBase, MinimumDifferentials};
use super::projective::{read_projective_params, ProjectiveTransforms};
use super::{
    base_from_params, Bounds2f, CameraFilm, CameraRay, CameraRayDifferential, CameraSample,
};
use crate::geometry::{MediumRef, Ray, RayDifferential};
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result};
use crate::spectrum::{SampledSpectrum, SampledWavelengths};
use crate::util::error::Reporter;
use crate::util::transform::{CameraTransform, Transform};

/// The orthographic projection keeping x and y and mapping z ∈ [near, far]
/// to [0, 1] (pbrt-v4 `Orthographic`).
pub fn orthographic(near: f32, far: f32) -> Transform {
    Transform::scale(1.0, 1.0, 1.0 / (far - near))
        * Transform::translate(Vec3::new(0.0, 0.0, -near))
}

/// An orthographic camera.
#[derive(Clone, Debug)]
pub struct OrthographicCamera {
    pub base: CameraBase,
    pub proj: ProjectiveTransforms,
    /// Camera-space change of the ray origin per pixel in x and y.
    pub dx_camera: Vec3,
    pub dy_camera: Vec3,
}

impl OrthographicCamera {
    pub fn new(
        mut base: CameraBase,
        screen_window: Bounds2f,
        lens_radius: f32,
        focal_distance: f32,
    ) -> OrthographicCamera {
        let proj = ProjectiveTransforms::new(
            orthographic(0.0, 1.0),
            screen_window,
            lens_radius,
            focal_distance,
            base.full_resolution,
        );
        let dx_camera = proj.camera_from_raster.apply_vector(Vec3::X);
        let dy_camera = proj.camera_from_raster.apply_vector(Vec3::Y);
        // Every ray has the same direction, so the minimum differentials
        // are known without a search.
        base.min_differentials = MinimumDifferentials {
            pos_x: dx_camera,
            pos_y: dy_camera,
            dir_x: Vec3::ZERO,
            dir_y: Vec3::ZERO,
        };
        OrthographicCamera {
            base,
            proj,
            dx_camera,
            dy_camera,
        }
    }

    /// pbrt-v4 `OrthographicCamera::Create`.
    pub fn create(
        params: &ParameterDictionary,
        camera_transform: &CameraTransform,
        film: &CameraFilm,
        medium: MediumRef,
        loc: Option<&FileLoc>,
        reporter: &mut Reporter,
    ) -> Result<OrthographicCamera> {
        let base = base_from_params(params, camera_transform, film, medium, loc, reporter)?;
        let p = read_projective_params(params, film, 1e6, loc, reporter)?;
        Ok(OrthographicCamera::new(
            base,
            p.screen_window,
            p.lens_radius,
            p.focal_distance,
        ))
    }

    fn camera_ray(&self, sample: &CameraSample) -> (Vec3, Ray) {
        let p_camera = self.proj.camera_point(sample.p_film);
        let mut ray = Ray::with_time(
            p_camera,
            Vec3::Z,
            self.base.sample_time(sample.time),
            self.base.medium,
        );
        self.proj.apply_thin_lens(&mut ray, sample.p_lens);
        (p_camera, ray)
    }

    pub fn generate_ray(
        &self,
        sample: CameraSample,
        _lambda: &SampledWavelengths,
    ) -> Option<CameraRay> {
        let (_, ray) = self.camera_ray(&sample);
        Some(CameraRay {
            ray: self.base.render_from_camera_ray(&ray),
            weight: SampledSpectrum::splat(1.0),
        })
    }

    /// Closed-form differentials: origins one pixel over (through the same
    /// lens point towards the shifted focus point with a lens).
    pub fn generate_ray_differential(
        &self,
        sample: CameraSample,
        _lambda: &SampledWavelengths,
    ) -> Option<CameraRayDifferential> {
        let (p_camera, ray) = self.camera_ray(&sample);
        let mut rd = RayDifferential::new(ray);
        if self.proj.lens_radius > 0.0 {
            let p_lens = self.proj.lens_point(sample.p_lens);
            // The pinhole ray runs along +z, so the plane of focus is
            // `focal_distance` away. (pbrt-v4 divides by the z of the ray
            // already bent by the lens here, which puts the offset rays'
            // focus slightly beyond the main ray's.)
            let ft = self.proj.focal_distance;
            let through_focus =
                |offset: Vec3| (p_camera + offset + ft * Vec3::Z - p_lens).normalize();
            rd.rx_origin = p_lens;
            rd.ry_origin = p_lens;
            rd.rx_direction = through_focus(self.dx_camera);
            rd.ry_direction = through_focus(self.dy_camera);
        } else {
            rd.rx_origin = ray.o + self.dx_camera;
            rd.ry_origin = ray.o + self.dy_camera;
            rd.rx_direction = ray.d;
            rd.ry_direction = ray.d;
        }
        rd.has_differentials = true;
        Some(CameraRayDifferential {
            ray: self.base.render_from_camera_differential(&rd),
            weight: SampledSpectrum::splat(1.0),
        })
    }
}
