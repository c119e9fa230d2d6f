//! The realistic camera (pbrt-v4 `RealisticCamera`, book §5.4): rays from
//! the film traced through a lens system of spherical interfaces and an
//! aperture stop.
//!
//! Parameters: `string lensfile` (required; see `lensfile.rs` for the
//! format), `float aperturediameter` 1 (mm; a value above the stop's own
//! diameter is clamped with a warning), `float focusdistance` 10 (m, from
//! the film), `string aperture` (see `aperture.rs`), and the shutter. The
//! film diagonal gives the sensor size.
//!
//! Lens space has the film at z = 0 and the lens towards −z (the lens file's
//! first interface is the front, furthest from the film); camera space is
//! the same with z negated, so rays leave along +z.
//!
//! At creation, as pbrt-v4:
//! * the lens is focused by its thick-lens approximation: cardinal points
//!   from one paraxial ray traced each way (height 0.1 % of the film
//!   diagonal), then the lens–film distance that images the plane
//!   `focusdistance` from the film sharply (book §5.4.4);
//! * the exit pupil is bounded for 64 rings of film radius: 2²⁰ rays per
//!   ring from points along the ring's radius on +x to a (2, 3) Halton
//!   pattern over 1.5× the rear element's square, the box of those that
//!   pass expanded by twice the pattern spacing (book §5.4.5); a film point
//!   off the x axis uses its ring's box rotated to its angle.
//!
//! A ray's weight is cos⁴θ / (p(pupil point) · z_rear²) times the aperture
//! image's value, θ the angle of the film-to-pupil ray with the axis.

use std::path::Path;

use glam::{Vec2, Vec3};
use rayon::prelude::*;

use super::aperture;
use super::base::{finite_difference_differential, CameraBase};
use super::lensfile::read_lens_file;
use super::{
    base_from_params, Bounds2f, CameraFilm, CameraRay, CameraRayDifferential, CameraSample,
};
use crate::geometry::vecmath::{face_forward, lerp, quadratic};
use crate::geometry::{MediumRef, Ray};
use crate::image::Image;
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result, SceneError};
use crate::spectrum::{SampledSpectrum, SampledWavelengths};
use crate::util::error::Reporter;
use crate::util::file::resolve_filename;
use crate::util::float_fmt::format_float as ff;
use crate::util::lowdiscrepancy::radical_inverse;
use crate::util::transform::CameraTransform;

/// Rings of film radius the exit pupil is bounded for.
pub const EXIT_PUPIL_SEGMENTS: usize = 64;
/// Rays traced per ring (pbrt-v4's 1024²).
pub const EXIT_PUPIL_SAMPLES: usize = 1 << 20;

/// One spherical interface or the aperture stop (curvature radius 0), in
/// metres. `eta` is the index of refraction behind the interface (film
/// side); `thickness` the distance to the next interface (or the film).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LensElementInterface {
    pub curvature_radius: f32,
    pub thickness: f32,
    pub eta: f32,
    pub aperture_radius: f32,
}

impl LensElementInterface {
    fn is_stop(&self) -> bool {
        self.curvature_radius == 0.0
    }

    /// The index of refraction, with 0 (as lens files write air and the
    /// stop) read as 1.
    fn eta_or_air(&self) -> f32 {
        if self.eta == 0.0 {
            1.0
        } else {
            self.eta
        }
    }
}

/// What the realistic camera is made from besides the lens.
#[derive(Clone, Debug)]
pub struct RealisticSettings {
    /// Distance from the film to the plane in focus (m).
    pub focus_distance: f32,
    /// The stop diameter asked for (mm).
    pub aperture_diameter: f32,
    /// The aperture image (one float channel, normalised), or `None` for a
    /// circular stop.
    pub aperture: Option<Image>,
    /// Rays per ring for the exit-pupil bounds ([`EXIT_PUPIL_SAMPLES`]).
    pub pupil_samples: usize,
}

/// A camera with a lens system.
#[derive(Clone, Debug)]
pub struct RealisticCamera {
    pub base: CameraBase,
    /// The film diagonal (m).
    pub film_diagonal: f32,
    /// The film's extent in lens space (m), centred on the axis.
    pub physical_extent: Bounds2f,
    /// The interfaces from the front (scene side) to the rear.
    pub elements: Vec<LensElementInterface>,
    pub aperture: Option<Image>,
    /// Exit-pupil bounds on the rear element's plane, per ring of film
    /// radius (ring i spans radii [i, i+1]·diagonal/(2·64)).
    pub exit_pupil_bounds: Vec<Bounds2f>,
}

#[inline]
fn flip_z(v: Vec3) -> Vec3 {
    Vec3::new(v.x, v.y, -v.z)
}

/// Snell's law in vector form: the direction transmitted from `wi`
/// (pointing away from the surface) through a surface with normal `n`,
/// for the relative index `eta` = η_t/η_i; `None` on total internal
/// reflection (book §9.3.2).
fn refract(wi: Vec3, n: Vec3, eta: f32) -> Option<Vec3> {
    let (mut n, mut eta) = (n, eta);
    let mut cos_i = n.dot(wi);
    if cos_i < 0.0 {
        eta = 1.0 / eta;
        cos_i = -cos_i;
        n = -n;
    }
    let sin2_i = (1.0 - cos_i * cos_i).max(0.0);
    let sin2_t = sin2_i / (eta * eta);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some(-wi / eta + (cos_i / eta - cos_t) * n)
}

/// The hit of the ray (o, d) with the sphere of `radius` centred on the
/// axis at `z_center`: the near or far root depending on which side of the
/// sphere the lens surface is, and the normal facing the ray.
fn intersect_spherical_element(
    radius: f32,
    z_center: f32,
    o: Vec3,
    d: Vec3,
) -> Option<(f32, Vec3)> {
    let oc = o - Vec3::new(0.0, 0.0, z_center);
    let (t0, t1) = quadratic(d.dot(d), 2.0 * d.dot(oc), oc.dot(oc) - radius * radius)?;
    let use_closer = (d.z > 0.0) ^ (radius < 0.0);
    let t = if use_closer { t0 } else { t1 };
    if t.is_nan() || t < 0.0 {
        return None;
    }
    let n = face_forward((oc + t * d).normalize(), -d);
    Some((t, n))
}

/// Where a ray crosses the optical axis (x = 0) and where it reaches the
/// height of the incoming ray: the focal and principal planes, as lens-
/// space z (pbrt-v4 `ComputeCardinalPoints`).
fn cardinal_points(r_in: &Ray, r_out: &Ray) -> (f32, f32) {
    let tf = -r_out.o.x / r_out.d.x;
    let fz = -r_out.at(tf).z;
    let tp = (r_in.o.x - r_out.o.x) / r_out.d.x;
    let pz = -r_out.at(tp).z;
    (pz, fz)
}

impl RealisticCamera {
    /// A camera from the lens file's numbers (mm; four per interface).
    /// Errors: no interfaces, and the thick-lens focusing failures pbrt-v4
    /// stops on, at `loc`.
    pub fn new(
        base: CameraBase,
        film_diagonal: f32,
        lens_params: &[f32],
        settings: RealisticSettings,
        loc: Option<&FileLoc>,
        reporter: &mut Reporter,
    ) -> Result<RealisticCamera> {
        let res = base.full_resolution;
        let aspect = res[1] as f32 / res[0] as f32;
        let x = (film_diagonal * film_diagonal / (1.0 + aspect * aspect)).sqrt();
        let y = aspect * x;
        let physical_extent =
            Bounds2f::new(Vec2::new(-x / 2.0, -y / 2.0), Vec2::new(x / 2.0, y / 2.0));

        let elements = lens_elements(lens_params, settings.aperture_diameter, loc, reporter);
        if elements.is_empty() {
            return Err(SceneError::new(
                loc,
                "realistic: the lens description has no elements.",
            ));
        }
        let mut cam = RealisticCamera {
            base,
            film_diagonal,
            physical_extent,
            elements,
            aperture: settings.aperture,
            exit_pupil_bounds: Vec::new(),
        };
        let film_distance = cam
            .focus_thick_lens(settings.focus_distance)
            .map_err(|m| SceneError::new(loc, m))?;
        if let Some(last) = cam.elements.last_mut() {
            last.thickness = film_distance;
        }
        let pattern = pupil_pattern(settings.pupil_samples.max(1));
        let ring = |i: usize| i as f32 / EXIT_PUPIL_SEGMENTS as f32 * film_diagonal / 2.0;
        cam.exit_pupil_bounds = (0..EXIT_PUPIL_SEGMENTS)
            .into_par_iter()
            .map(|i| cam.bound_exit_pupil_with(ring(i), ring(i + 1), &pattern))
            .collect();
        let m = cam
            .base
            .find_minimum_differentials(|s, l| cam.generate_ray_differential(s, l));
        cam.base.min_differentials = m;
        Ok(cam)
    }

    /// pbrt-v4 `RealisticCamera::Create`. `Ok(None)` where pbrt-v4 reports
    /// an error and fails the camera (the caller turns that into
    /// "realistic: unable to create camera.").
    pub fn create(
        params: &ParameterDictionary,
        camera_transform: &CameraTransform,
        film: &CameraFilm,
        medium: MediumRef,
        loc: Option<&FileLoc>,
        search_dir: Option<&Path>,
        reporter: &mut Reporter,
    ) -> Result<Option<RealisticCamera>> {
        let base = base_from_params(params, camera_transform, film, medium, loc, reporter)?;
        let lens_name = params.get_one_string("lensfile", "")?;
        let aperture_diameter = params.get_one_float("aperturediameter", 1.0)?;
        let focus_distance = params.get_one_float("focusdistance", 10.0)?;
        if lens_name.is_empty() {
            reporter.error(loc, "No lens description file supplied!");
            return Ok(None);
        }
        let lens_file = resolve_filename(search_dir, &lens_name);
        let lens_params = match read_lens_file(&lens_file) {
            Ok(v) => v,
            Err(e) if e.fatal => return Err(SceneError::new(loc, e.message)),
            Err(e) => {
                reporter.error(None, e.message);
                Vec::new()
            }
        };
        let file = lens_file.display();
        if lens_params.is_empty() {
            reporter.error(
                loc,
                format!("Error reading lens specification file \"{file}\"."),
            );
            return Ok(None);
        }
        if lens_params.len() % 4 != 0 {
            reporter.error(
                loc,
                format!(
                    "{file}: excess values in lens specification file; must be multiple-of-four \
                     values, read {}.",
                    lens_params.len()
                ),
            );
            return Ok(None);
        }
        let aperture_name = params.get_one_string("aperture", "")?;
        let aperture = aperture_image(&aperture_name, search_dir, loc, reporter)?;
        let settings = RealisticSettings {
            focus_distance,
            aperture_diameter,
            aperture,
            pupil_samples: EXIT_PUPIL_SAMPLES,
        };
        RealisticCamera::new(base, film.diagonal, &lens_params, settings, loc, reporter).map(Some)
    }

    /// Distance from the film to the rear interface.
    pub fn lens_rear_z(&self) -> f32 {
        self.elements.last().map_or(0.0, |e| e.thickness)
    }

    /// Distance from the film to the front interface.
    pub fn lens_front_z(&self) -> f32 {
        self.elements.iter().map(|e| e.thickness).sum()
    }

    pub fn rear_element_radius(&self) -> f32 {
        self.elements.last().map_or(0.0, |e| e.aperture_radius)
    }

    /// Hits interface `el` at lens-space depth `element_z` from (o, d):
    /// the hit point, the direction after refraction into the medium of
    /// relative index `eta` (η_t/η_i), and the aperture weight (the
    /// aperture image's at the stop when `use_image`, else 1). `None` when
    /// the ray misses or is blocked.
    fn cross_interface(
        &self,
        el: &LensElementInterface,
        element_z: f32,
        o: Vec3,
        d: Vec3,
        eta: f32,
        use_image: bool,
    ) -> Option<(Vec3, Vec3, f32)> {
        let (t, n) = if el.is_stop() {
            let t = (element_z - o.z) / d.z;
            if t.is_nan() || t < 0.0 {
                return None;
            }
            (t, Vec3::ZERO)
        } else {
            intersect_spherical_element(el.curvature_radius, element_z + el.curvature_radius, o, d)?
        };
        let p = o + t * d;
        let mut weight = 1.0;
        match (&self.aperture, el.is_stop() && use_image) {
            (Some(im), true) => {
                weight = aperture::weight(im, Vec2::new(p.x, p.y), el.aperture_radius);
                if weight == 0.0 {
                    return None;
                }
            }
            _ => {
                if p.x * p.x + p.y * p.y > el.aperture_radius * el.aperture_radius {
                    return None;
                }
            }
        }
        if el.is_stop() {
            return Some((p, d, weight));
        }
        Some((p, refract((-d).normalize(), n, eta)?, weight))
    }

    /// Traces a camera-space ray leaving the film through the lens system
    /// (pbrt-v4 `TraceLensesFromFilm`): the ray leaving the front element
    /// (camera space) and its aperture weight, or `None` if blocked.
    pub fn trace_lenses_from_film(&self, r_camera: &Ray) -> Option<(f32, Ray)> {
        let (mut o, mut d) = (flip_z(r_camera.o), flip_z(r_camera.d));
        let mut element_z = 0.0;
        let mut weight = 1.0;
        for (i, el) in self.elements.iter().enumerate().rev() {
            element_z -= el.thickness;
            let eta_t = if i > 0 {
                self.elements[i - 1].eta_or_air()
            } else {
                1.0
            };
            let (p, dn, w) =
                self.cross_interface(el, element_z, o, d, eta_t / el.eta_or_air(), true)?;
            if el.is_stop() && self.aperture.is_some() {
                weight = w;
            }
            o = p;
            d = dn;
        }
        let mut out = Ray::new(flip_z(o), flip_z(d));
        out.time = r_camera.time;
        Some((weight, out))
    }

    /// Traces a camera-space ray from the scene through the lens system
    /// towards the film (pbrt-v4 `TraceLensesFromScene`; the aperture image
    /// is not consulted), or `None` if blocked.
    pub fn trace_lenses_from_scene(&self, r_camera: &Ray) -> Option<Ray> {
        let (mut o, mut d) = (flip_z(r_camera.o), flip_z(r_camera.d));
        let mut element_z = -self.lens_front_z();
        for (i, el) in self.elements.iter().enumerate() {
            let eta_i = if i > 0 {
                self.elements[i - 1].eta_or_air()
            } else {
                1.0
            };
            let (p, dn, _) =
                self.cross_interface(el, element_z, o, d, el.eta_or_air() / eta_i, false)?;
            o = p;
            d = dn;
            element_z += el.thickness;
        }
        let mut out = Ray::new(flip_z(o), flip_z(d));
        out.time = r_camera.time;
        Some(out)
    }

    /// The thick-lens approximation: lens-space z of the principal planes
    /// and focal points, `([p', p], [f', f])` with the primed (film-side)
    /// ones first (pbrt-v4 `ComputeThickLensApproximation`). The effective
    /// focal length is `f'[0] − p'[0]`.
    pub fn thick_lens_approximation(&self) -> std::result::Result<([f32; 2], [f32; 2]), String> {
        let x = 0.001 * self.film_diagonal;
        let r_scene = Ray::new(Vec3::new(x, 0.0, self.lens_front_z() + 1.0), -Vec3::Z);
        let r_film = self.trace_lenses_from_scene(&r_scene).ok_or_else(|| {
            "Unable to trace ray from scene to film for thick lens approximation. Is aperture \
             stop extremely small?"
                .to_string()
        })?;
        let (p0, f0) = cardinal_points(&r_scene, &r_film);
        let r_film = Ray::new(Vec3::new(x, 0.0, self.lens_rear_z() - 1.0), Vec3::Z);
        let (_, r_scene) = self.trace_lenses_from_film(&r_film).ok_or_else(|| {
            "Unable to trace ray from film to scene for thick lens approximation. Is aperture \
             stop extremely small?"
                .to_string()
        })?;
        let (p1, f1) = cardinal_points(&r_film, &r_scene);
        Ok(([p0, p1], [f0, f1]))
    }

    /// The rear-element-to-film distance that focuses the plane
    /// `focus_distance` from the film, by the thick-lens equation: moving
    /// the lens by δ solves a quadratic (book §5.4.4).
    pub fn focus_thick_lens(&self, focus_distance: f32) -> std::result::Result<f32, String> {
        let (pz, fz) = self.thick_lens_approximation()?;
        let f = fz[0] - pz[0];
        let z = -focus_distance;
        let c = (pz[1] - z - pz[0]) * (pz[1] - z - 4.0 * f - pz[0]);
        if c.is_nan() || c <= 0.0 {
            return Err(format!(
                "Coefficient must be positive. It looks focusDistance {}  is too short for a given \
                 lenses configuration",
                ff(focus_distance)
            ));
        }
        let delta = (pz[1] - z + pz[0] - c.sqrt()) / 2.0;
        Ok(self.lens_rear_z() + delta)
    }

    /// The box on the rear element's plane holding every point that a ray
    /// from film points (x, 0) with x ∈ [x0, x1] passes the lens through,
    /// found with `n` rays (pbrt-v4 `BoundExitPupil`); empty if none pass.
    pub fn bound_exit_pupil(&self, x0: f32, x1: f32, n: usize) -> Bounds2f {
        self.bound_exit_pupil_with(x0, x1, &pupil_pattern(n.max(1)))
    }

    /// [`Self::bound_exit_pupil`] with the sample pattern precomputed (it
    /// is the same for every ring).
    fn bound_exit_pupil_with(&self, x0: f32, x1: f32, pattern: &[Vec2]) -> Bounds2f {
        let n = pattern.len();
        let r = 1.5 * self.rear_element_radius();
        let proj = Bounds2f::new(Vec2::splat(-r), Vec2::splat(r));
        let rear_z = self.lens_rear_z();
        let mut bounds = Bounds2f::EMPTY;
        for (i, &u) in pattern.iter().enumerate() {
            let p_rear = proj.lerp(u);
            if bounds.inside(p_rear) {
                continue;
            }
            let p_film = Vec3::new(lerp((i as f32 + 0.5) / n as f32, x0, x1), 0.0, 0.0);
            let ray = Ray::new(p_film, Vec3::new(p_rear.x, p_rear.y, rear_z) - p_film);
            if self.trace_lenses_from_film(&ray).is_some() {
                bounds = bounds.union_point(p_rear);
            }
        }
        if bounds.is_degenerate() {
            return bounds;
        }
        bounds.expand(2.0 * proj.diagonal().length() / (n as f32).sqrt())
    }

    /// The index of the exit-pupil ring holding a lens-space film point
    /// (its bounds are for points on +x; see [`Self::sample_exit_pupil`]).
    pub fn pupil_ring(&self, p_film: Vec2) -> usize {
        let r = p_film.length();
        let i = (r / (self.film_diagonal / 2.0) * EXIT_PUPIL_SEGMENTS as f32) as usize;
        i.min(self.exit_pupil_bounds.len().saturating_sub(1))
    }

    /// A point on the rear element's plane for a film point and a lens
    /// sample, uniform over the film point's exit-pupil box turned to the
    /// point's angle, with its density per unit area (pbrt-v4
    /// `SampleExitPupil`).
    pub fn sample_exit_pupil(&self, p_film: Vec2, u_lens: Vec2) -> Option<(Vec3, f32)> {
        let bounds = *self.exit_pupil_bounds.get(self.pupil_ring(p_film))?;
        if bounds.is_degenerate() {
            return None;
        }
        let p = bounds.lerp(u_lens);
        let pdf = 1.0 / bounds.area();
        let r = p_film.length();
        let (sin, cos) = if r != 0.0 {
            (p_film.y / r, p_film.x / r)
        } else {
            (0.0, 1.0)
        };
        let rotated = Vec3::new(
            cos * p.x - sin * p.y,
            sin * p.x + cos * p.y,
            self.lens_rear_z(),
        );
        Some((rotated, pdf))
    }

    /// The lens-space film point for a raster point (x mirrored, as the
    /// lens inverts the image).
    pub fn film_point(&self, p_raster: Vec2) -> Vec3 {
        let res = self.base.full_resolution;
        let s = p_raster / Vec2::new(res[0] as f32, res[1] as f32);
        let p = self.physical_extent.lerp(s);
        Vec3::new(-p.x, p.y, 0.0)
    }

    pub fn generate_ray(
        &self,
        sample: CameraSample,
        _lambda: &SampledWavelengths,
    ) -> Option<CameraRay> {
        let p_film = self.film_point(sample.p_film);
        let (p_pupil, pdf) =
            self.sample_exit_pupil(Vec2::new(p_film.x, p_film.y), sample.p_lens)?;
        let r_film = Ray::new(p_film, p_pupil - p_film);
        let (aperture_weight, mut ray) = self.trace_lenses_from_film(&r_film)?;
        ray.time = self.base.sample_time(sample.time);
        ray.medium = self.base.medium;
        let mut ray = self.base.render_from_camera_ray(&ray);
        ray.d = ray.d.normalize();
        let cos_theta = r_film.d.normalize().z;
        let rear_z = self.lens_rear_z();
        let weight = aperture_weight * cos_theta.powi(4) / (pdf * rear_z * rear_z);
        Some(CameraRay {
            ray,
            weight: SampledSpectrum::splat(weight),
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

/// The first `n` points of the (2, 3) Halton sequence, the pattern every
/// exit-pupil ring is sampled with.
fn pupil_pattern(n: usize) -> Vec<Vec2> {
    (0..n as u64)
        .into_par_iter()
        .map(|i| Vec2::new(radical_inverse(0, i), radical_inverse(1, i)))
        .collect()
}

/// The interfaces of a lens file's numbers (mm → m); the stop takes the
/// asked-for diameter unless that exceeds its own, which is kept with a
/// warning.
fn lens_elements(
    lens_params: &[f32],
    aperture_diameter_mm: f32,
    loc: Option<&FileLoc>,
    reporter: &mut Reporter,
) -> Vec<LensElementInterface> {
    let asked = aperture_diameter_mm / 1000.0;
    lens_params
        .chunks_exact(4)
        .map(|v| {
            let mut diameter = v[3] / 1000.0;
            if v[0] == 0.0 {
                if asked > diameter {
                    reporter.warning(
                        loc,
                        format!(
                            "Aperture diameter {} is greater than maximum possible {}. Clamping it.",
                            ff(asked),
                            ff(diameter)
                        ),
                    );
                } else {
                    diameter = asked;
                }
            }
            LensElementInterface {
                curvature_radius: v[0] / 1000.0,
                thickness: v[1] / 1000.0,
                eta: v[2],
                aperture_radius: diameter / 2.0,
            }
        })
        .collect()
}

/// The aperture image the `aperture` parameter names, normalised; `None`
/// for the circular stop.
fn aperture_image(
    name: &str,
    search_dir: Option<&Path>,
    loc: Option<&FileLoc>,
    reporter: &mut Reporter,
) -> Result<Option<Image>> {
    if name.is_empty() || name == "circular" {
        return Ok(None);
    }
    let im = match aperture::builtin(name) {
        Some(im) => im,
        None => {
            let path = resolve_filename(search_dir, name);
            aperture::read_image(&path, name, reporter).map_err(|m| SceneError::new(loc, m))?
        }
    };
    Ok(Some(aperture::normalize(im)))
}
