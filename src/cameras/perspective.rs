//! The perspective camera (pbrt-v4 `PerspectiveCamera`, book §5.2.2),
//! with an optional thin lens for depth of field.
//!
//! Parameters: `float fov` 90, in degrees, spanning the screen window's
//! [−1, 1] axis, which by default is the shorter image axis; plus the
//! projective ones (`lensradius` 0, `focaldistance` 1e6,
//! `frameaspectratio`, `screenwindow`) and the shutter.

use glam::{Vec2, Vec3};

use super::base::CameraBase;
use super::projective::{read_projective_params, ProjectiveTransforms};
use super::{base_from_params, CameraFilm, CameraRay, CameraRayDifferential, CameraSample};
use crate::geometry::{MediumRef, Ray, RayDifferential};
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result};
use crate::spectrum::{SampledSpectrum, SampledWavelengths};
use crate::util::error::Reporter;
use crate::util::transform::{CameraTransform, Matrix4, Transform};

/// pbrt-v4's near and far planes for the perspective projection (they only
/// fix where the raster plane sits in camera space, at z = near).
const NEAR: f32 = 1e-2;
const FAR: f32 = 1000.0;

/// The perspective projection with `fov` degrees across the [−1, 1] screen
/// axis, mapping z ∈ [near, far] to [0, 1] (pbrt-v4 `Perspective`).
pub fn perspective(fov: f32, near: f32, far: f32) -> Transform {
    let persp = Matrix4::new([
        [1.0, 0.0, 0.0, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, far / (far - near), -far * near / (far - near)],
        [0.0, 0.0, 1.0, 0.0],
    ]);
    let inv_tan = 1.0 / (fov.to_radians() / 2.0).tan();
    Transform::scale(inv_tan, inv_tan, 1.0) * Transform::from_matrix(persp)
}

/// A pinhole or thin-lens perspective camera.
#[derive(Clone, Debug)]
pub struct PerspectiveCamera {
    pub base: CameraBase,
    pub proj: ProjectiveTransforms,
    /// Camera-space change of the raster-plane point per pixel in x and y.
    pub dx_camera: Vec3,
    pub dy_camera: Vec3,
}

impl PerspectiveCamera {
    /// A camera with `fov` degrees across the screen window's unit axis.
    pub fn new(
        base: CameraBase,
        fov: f32,
        screen_window: super::Bounds2f,
        lens_radius: f32,
        focal_distance: f32,
    ) -> PerspectiveCamera {
        let proj = ProjectiveTransforms::new(
            perspective(fov, NEAR, FAR),
            screen_window,
            lens_radius,
            focal_distance,
            base.full_resolution,
        );
        let origin = proj.camera_point(Vec2::ZERO);
        let mut cam = PerspectiveCamera {
            dx_camera: proj.camera_point(Vec2::X) - origin,
            dy_camera: proj.camera_point(Vec2::Y) - origin,
            base,
            proj,
        };
        let m = cam
            .base
            .find_minimum_differentials(|s, l| cam.generate_ray_differential(s, l));
        cam.base.min_differentials = m;
        cam
    }

    /// pbrt-v4 `PerspectiveCamera::Create`.
    pub fn create(
        params: &ParameterDictionary,
        camera_transform: &CameraTransform,
        film: &CameraFilm,
        medium: MediumRef,
        loc: Option<&FileLoc>,
        reporter: &mut Reporter,
    ) -> Result<PerspectiveCamera> {
        let base = base_from_params(params, camera_transform, film, medium, loc, reporter)?;
        let p = read_projective_params(params, film, 1e6, loc, reporter)?;
        let fov = params.get_one_float("fov", 90.0)?;
        Ok(PerspectiveCamera::new(
            base,
            fov,
            p.screen_window,
            p.lens_radius,
            p.focal_distance,
        ))
    }

    /// The camera-space ray for a sample (before the thin lens).
    fn pinhole_ray(&self, sample: &CameraSample) -> (Vec3, Ray) {
        let p_camera = self.proj.camera_point(sample.p_film);
        let ray = Ray::with_time(
            Vec3::ZERO,
            p_camera.normalize(),
            self.base.sample_time(sample.time),
            self.base.medium,
        );
        (p_camera, ray)
    }

    pub fn generate_ray(
        &self,
        sample: CameraSample,
        _lambda: &SampledWavelengths,
    ) -> Option<CameraRay> {
        let (_, mut ray) = self.pinhole_ray(&sample);
        self.proj.apply_thin_lens(&mut ray, sample.p_lens);
        Some(CameraRay {
            ray: self.base.render_from_camera_ray(&ray),
            weight: SampledSpectrum::splat(1.0),
        })
    }

    /// Closed-form differentials: the rays through the raster points one
    /// pixel over, through the same lens point.
    pub fn generate_ray_differential(
        &self,
        sample: CameraSample,
        _lambda: &SampledWavelengths,
    ) -> Option<CameraRayDifferential> {
        let (p_camera, mut ray) = self.pinhole_ray(&sample);
        self.proj.apply_thin_lens(&mut ray, sample.p_lens);
        let mut rd = RayDifferential::new(ray);
        if self.proj.lens_radius > 0.0 {
            let p_lens = self.proj.lens_point(sample.p_lens);
            let through_focus = |offset: Vec3| {
                let d = (p_camera + offset).normalize();
                let p_focus = (self.proj.focal_distance / d.z) * d;
                (p_focus - p_lens).normalize()
            };
            rd.rx_origin = p_lens;
            rd.ry_origin = p_lens;
            rd.rx_direction = through_focus(self.dx_camera);
            rd.ry_direction = through_focus(self.dy_camera);
        } else {
            rd.rx_origin = ray.o;
            rd.ry_origin = ray.o;
            rd.rx_direction = (p_camera + self.dx_camera).normalize();
            rd.ry_direction = (p_camera + self.dy_camera).normalize();
        }
        rd.has_differentials = true;
        Some(CameraRayDifferential {
            ray: self.base.render_from_camera_differential(&rd),
            weight: SampledSpectrum::splat(1.0),
        })
    }
}
