//! What every camera shares (pbrt-v4 `CameraBase`, book §5.1): the camera
//! transform, the shutter interval, the medium the camera sits in, the
//! film resolution, the finite-difference ray differentials of the
//! non-projective cameras, and the minimum differentials found at creation
//! that `approximate_dp_dxy` uses to estimate texture footprints for rays
//! that carry no differentials (book §10.1.1).

use glam::Vec3;

use super::{CameraFilm, CameraRay, CameraRayDifferential, CameraSample};
use crate::geometry::transform_fi;
use crate::geometry::vecmath::{lerp, mul_rows, rotate_from_to};
use crate::geometry::{Frame, MediumRef, Ray, RayDifferential};
use crate::spectrum::SampledWavelengths;
use crate::util::error::Reporter;
use crate::util::transform::CameraTransform;

/// pbrt-v4's warning for a camera transform with scale in it.
const SCALE_WARNING: &str = "Scaling detected in rendering space to camera space transformation!\n\
The system has numerous assumptions, implicit and explicit,\n\
that this transform will have no scale factors in it.\n\
Proceed at your own risk; your image may have errors or\n\
the system may crash as a result of this.";

/// The smallest changes of ray origin and direction (camera space; the
/// directions in the ray's local frame) over one pixel step, found over the
/// film's diagonal (pbrt-v4 `FindMinimumDifferentials`). Infinite until
/// found, and where no ray could be made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MinimumDifferentials {
    pub pos_x: Vec3,
    pub pos_y: Vec3,
    pub dir_x: Vec3,
    pub dir_y: Vec3,
}

impl Default for MinimumDifferentials {
    fn default() -> MinimumDifferentials {
        let inf = Vec3::splat(f32::INFINITY);
        MinimumDifferentials {
            pos_x: inf,
            pos_y: inf,
            dir_x: inf,
            dir_y: inf,
        }
    }
}

/// The shared camera state (pbrt-v4 `CameraBase`).
#[derive(Clone, Debug)]
pub struct CameraBase {
    pub camera_transform: CameraTransform,
    pub shutter_open: f32,
    pub shutter_close: f32,
    /// The medium every generated ray starts in.
    pub medium: MediumRef,
    pub full_resolution: [i32; 2],
    /// `--disable-pixel-jitter` (differentials are not scaled by the
    /// sample count).
    pub disable_pixel_jitter: bool,
    pub min_differentials: MinimumDifferentials,
}

impl CameraBase {
    /// A base for `film`; warns, as pbrt-v4 does, when the camera transform
    /// scales. The minimum differentials are found once the camera exists
    /// ([`CameraBase::find_minimum_differentials`]).
    pub fn new(
        camera_transform: CameraTransform,
        shutter_open: f32,
        shutter_close: f32,
        medium: MediumRef,
        film: &CameraFilm,
        reporter: &mut Reporter,
    ) -> CameraBase {
        if camera_transform.camera_from_render_has_scale() {
            reporter.warning(None, SCALE_WARNING);
        }
        CameraBase {
            camera_transform,
            shutter_open,
            shutter_close,
            medium,
            full_resolution: film.full_resolution,
            disable_pixel_jitter: film.disable_pixel_jitter,
            min_differentials: MinimumDifferentials::default(),
        }
    }

    /// Linear in `u` across the shutter interval.
    pub fn sample_time(&self, u: f32) -> f32 {
        lerp(u, self.shutter_open, self.shutter_close)
    }

    /// A camera-space ray carried to render space at its time, its origin
    /// moved past the transform's rounding error (pbrt-v4's ray transform).
    pub fn render_from_camera_ray(&self, r: &Ray) -> Ray {
        let t = self
            .camera_transform
            .render_from_camera()
            .interpolate(r.time);
        transform_fi::ray(&t, r, None)
    }

    /// As [`CameraBase::render_from_camera_ray`], with the offset rays.
    pub fn render_from_camera_differential(&self, r: &RayDifferential) -> RayDifferential {
        let t = self
            .camera_transform
            .render_from_camera()
            .interpolate(r.ray.time);
        RayDifferential {
            ray: transform_fi::ray(&t, &r.ray, None),
            has_differentials: r.has_differentials,
            rx_origin: t.apply_point(r.rx_origin),
            ry_origin: t.apply_point(r.ry_origin),
            rx_direction: t.apply_vector(r.rx_direction),
            ry_direction: t.apply_vector(r.ry_direction),
        }
    }

    /// The minimum differentials of the camera whose differential rays
    /// `generate` makes: 512 film points along the diagonal, lens at its
    /// centre, time 0.5 (pbrt-v4 `FindMinimumDifferentials`).
    pub fn find_minimum_differentials(
        &self,
        generate: impl Fn(CameraSample, &SampledWavelengths) -> Option<CameraRayDifferential>,
    ) -> MinimumDifferentials {
        const N: i32 = 512;
        let mut m = MinimumDifferentials::default();
        let lambda = SampledWavelengths::sample_visible(0.5);
        let res = self.full_resolution;
        let shorter = |v: Vec3, best: &mut Vec3| {
            if v.length() < best.length() {
                *best = v;
            }
        };
        for i in 0..N {
            let f = i as f32 / (N - 1) as f32;
            let sample = CameraSample {
                p_film: glam::Vec2::new(f * res[0] as f32, f * res[1] as f32),
                p_lens: glam::Vec2::splat(0.5),
                time: 0.5,
                filter_weight: 1.0,
            };
            let Some(crd) = generate(sample, &lambda) else {
                continue;
            };
            let r = &crd.ray;
            let camera_from_render = self.camera_transform.camera_from_render(r.ray.time);
            shorter(
                camera_from_render.apply_vector(r.rx_origin - r.ray.o),
                &mut m.pos_x,
            );
            shorter(
                camera_from_render.apply_vector(r.ry_origin - r.ray.o),
                &mut m.pos_y,
            );

            let d = r.ray.d.normalize();
            let frame = Frame::from_z(d);
            let df = frame.to_local(d);
            let dxf = frame.to_local(r.rx_direction.normalize()).normalize();
            let dyf = frame.to_local(r.ry_direction.normalize()).normalize();
            shorter(dxf - df, &mut m.dir_x);
            shorter(dyf - df, &mut m.dir_y);
        }
        m
    }

    /// ∂p/∂x and ∂p/∂y at render-space point `p` with normal `n`: the
    /// minimum differential rays, cast along the camera's view of `p`,
    /// meet the tangent plane there; the offsets are scaled by
    /// max(1/8, 1/√spp) unless pixel jitter is off.
    pub fn approximate_dp_dxy(
        &self,
        p: Vec3,
        n: Vec3,
        time: f32,
        samples_per_pixel: i32,
    ) -> (Vec3, Vec3) {
        let camera_from_render = self.camera_transform.camera_from_render(time);
        let p_camera = camera_from_render.apply_point(p);
        // A rotation taking the direction to p onto +z; its inverse is its
        // transpose.
        let down_z = rotate_from_to(p_camera.normalize(), Vec3::Z);
        let p_down_z = mul_rows(&down_z, p_camera);
        let n_down_z = mul_rows(&down_z, camera_from_render.apply_normal(n));
        let d = n_down_z.z * p_down_z.z;
        let plane_hit = |o: Vec3, dir: Vec3| {
            let t = -(n_down_z.dot(o) - d) / n_down_z.dot(dir);
            o + t * dir
        };
        let m = &self.min_differentials;
        let px = plane_hit(m.pos_x, Vec3::Z + m.dir_x);
        let py = plane_hit(m.pos_y, Vec3::Z + m.dir_y);

        let spp_scale = if self.disable_pixel_jitter {
            1.0
        } else {
            (1.0 / (samples_per_pixel as f32).sqrt()).max(0.125)
        };
        let render_from_camera = self.camera_transform.render_from_camera().interpolate(time);
        let back = |v: Vec3| {
            let undone = down_z[0] * v.x + down_z[1] * v.y + down_z[2] * v.z;
            spp_scale * render_from_camera.apply_vector(undone)
        };
        (back(px - p_down_z), back(py - p_down_z))
    }
}

/// Ray differentials by finite differences: the rays for the film point
/// moved a twentieth of a pixel in x and in y (forward, or backward where
/// forward makes no ray), scaled up to one pixel (pbrt-v4
/// `CameraBase::GenerateRayDifferential`).
pub fn finite_difference_differential(
    sample: CameraSample,
    generate: impl Fn(CameraSample) -> Option<CameraRay>,
) -> Option<CameraRayDifferential> {
    let cr = generate(sample)?;
    let mut rd = RayDifferential::new(cr.ray);
    let shifted = |axis: usize| {
        [0.05f32, -0.05].into_iter().find_map(|eps| {
            let mut s = sample;
            s.p_film[axis] += eps;
            generate(s).map(|r| {
                let o = cr.ray.o + (r.ray.o - cr.ray.o) / eps;
                let d = cr.ray.d + (r.ray.d - cr.ray.d) / eps;
                (o, d)
            })
        })
    };
    let rx = shifted(0);
    let ry = shifted(1);
    if let Some((o, d)) = rx {
        rd.rx_origin = o;
        rd.rx_direction = d;
    }
    if let Some((o, d)) = ry {
        rd.ry_origin = o;
        rd.ry_direction = d;
    }
    rd.has_differentials = rx.is_some() && ry.is_some();
    Some(CameraRayDifferential {
        ray: rd,
        weight: cr.weight,
    })
}
