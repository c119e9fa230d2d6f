//! The cameras (issue 7, part C; spec §3.1), against closed forms and brute
//! force: pinhole and thin-lens geometry, the orthographic screen window,
//! the spherical maps (closed-form equirectangular directions, a
//! chi-square test of the equal-area map's uniformity), the realistic
//! camera against Gaussian optics of a thick lens of our own (lensmaker's
//! equation), its exit-pupil bounds against rays traced by brute force and
//! its weights against the projected solid angle of the stop, ray
//! differentials against finite differences, motion through the shutter,
//! `approximate_dp_dxy`, metadata, and creation errors with locations.

mod common;

use std::f64::consts::PI as PI64;
use std::path::Path;

use glam::{Vec2, Vec3};
use pbrt::cameras::realistic::{RealisticSettings, EXIT_PUPIL_SEGMENTS};
use pbrt::cameras::*;
use pbrt::geometry::{MediumRef, Ray};
use pbrt::image::ImageMetadata;
use pbrt::scene::builder::BasicSceneBuilder;
use pbrt::scene::description::CameraSceneEntity;
use pbrt::scene::options::{PbrtOptions, RenderingCoordinateSystem};
use pbrt::scene::paramdict::ParameterDictionary;
use pbrt::scene::parser::parse_string;
use pbrt::scene::{ParsedParameter, SceneError};
use pbrt::spectrum::SampledWavelengths;
use pbrt::util::error::Reporter;
use pbrt::util::transform::{AnimatedTransform, CameraTransform, Transform};

// ---------------------------------------------------------------------------
// Helpers

/// The camera entity of a scene's text (options block only).
fn entity(text: &str) -> CameraSceneEntity {
    entity_with(text, PbrtOptions::default())
}

fn entity_with(text: &str, options: PbrtOptions) -> CameraSceneEntity {
    let mut b = BasicSceneBuilder::new(options, Reporter::silent());
    parse_string(&mut b, &format!("{text}\nWorldBegin\n")).unwrap();
    b.finish().unwrap().0.camera
}

fn film(w: i32, h: i32) -> CameraFilm {
    CameraFilm::new([w, h], 0.035)
}

fn make(text: &str, f: &CameraFilm) -> Camera {
    make_in(text, f, None).0
}

fn make_in(text: &str, f: &CameraFilm, dir: Option<&Path>) -> (Camera, Reporter) {
    let mut rep = Reporter::silent();
    let c = create(&entity(text), f, MediumRef::NONE, dir, &mut rep).unwrap();
    (c, rep)
}

fn try_make(
    text: &str,
    f: &CameraFilm,
    dir: Option<&Path>,
) -> (Result<Camera, SceneError>, Reporter) {
    let mut rep = Reporter::silent();
    let r = create(&entity(text), f, MediumRef::NONE, dir, &mut rep);
    (r, rep)
}

fn lambda() -> SampledWavelengths {
    SampledWavelengths::sample_visible(0.5)
}

fn sample(x: f32, y: f32) -> CameraSample {
    CameraSample {
        p_film: Vec2::new(x, y),
        p_lens: Vec2::splat(0.5),
        time: 0.5,
        filter_weight: 1.0,
    }
}

fn ray(c: &Camera, s: CameraSample) -> Ray {
    c.generate_ray(s, &lambda()).expect("camera ray").ray
}

fn close(a: Vec3, b: Vec3, eps: f32) -> bool {
    (a - b).abs().max_element() <= eps
}

/// SplitMix64: a small deterministic generator for the statistical tests.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    fn f32(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
    fn vec2(&mut self) -> Vec2 {
        Vec2::new(self.f32(), self.f32())
    }
}

/// A fresh scratch folder for this test, removed when the guard is dropped.
fn temp_dir() -> common::TestDir {
    common::temp_dir("cameras")
}

/// A folder holding `lens.dat` with this text.
fn lens_dir(text: &str) -> common::TestDir {
    let dir = temp_dir();
    std::fs::write(dir.join("lens.dat"), text).unwrap();
    dir
}

// ---------------------------------------------------------------------------
// Perspective

#[test]
fn perspective_centre_ray_follows_the_view_direction() {
    let f = film(64, 48);
    let c = make("Camera \"perspective\"", &f);
    let r = ray(&c, sample(32.0, 24.0));
    assert!(close(r.o, Vec3::ZERO, 1e-6));
    assert!(close(r.d, Vec3::Z, 1e-6), "{:?}", r.d);
    assert!((r.d.length() - 1.0).abs() < 1e-6);

    // A camera placed with LookAt: in the default cameraworld rendering
    // space the axes are the world's, the camera at the origin.
    let (pos, look) = (Vec3::new(1.0, 2.0, 3.0), Vec3::new(4.0, -2.0, 15.0));
    let c = make("LookAt 1 2 3  4 -2 15  0 1 0\nCamera \"perspective\"", &f);
    let r = ray(&c, sample(32.0, 24.0));
    assert!(close(r.d, (look - pos).normalize(), 1e-5), "{:?}", r.d);
    assert!(close(r.o, Vec3::ZERO, 1e-5));
    let world = c.camera_transform().world_from_render().apply_point(r.o);
    assert!(close(world, pos, 1e-5));
}

#[test]
fn perspective_fov_spans_the_shorter_axis() {
    let fov = 60.0f32;
    let t = (fov.to_radians() / 2.0).tan();
    let angle = |d: Vec3| d.z.clamp(-1.0, 1.0).acos();
    // Landscape: y is the shorter axis, x spans [-2, 2] on the screen.
    let f = film(200, 100);
    let c = make("Camera \"perspective\" \"float fov\" 60", &f);
    let top_mid = ray(&c, sample(100.0, 0.0)).d;
    assert!((angle(top_mid) - fov.to_radians() / 2.0).abs() < 1e-5);
    assert!(top_mid.y > 0.0, "raster y = 0 is the top of the image");
    let corner = ray(&c, sample(0.0, 0.0)).d;
    let expect = (1.0 / (1.0 + 5.0 * t * t).sqrt()).acos();
    assert!(
        (angle(corner) - expect).abs() < 1e-5,
        "{} vs {expect}",
        angle(corner)
    );
    assert!(
        corner.x < 0.0 && corner.y > 0.0,
        "raster (0,0) is top left: {corner:?}"
    );
    let expect_dir = Vec3::new(-2.0 * t, t, 1.0).normalize();
    assert!(close(corner, expect_dir, 1e-6));
    // Portrait: now x is the shorter axis.
    let f = film(100, 200);
    let c = make("Camera \"perspective\" \"float fov\" 60", &f);
    let left_mid = ray(&c, sample(0.0, 100.0)).d;
    assert!((angle(left_mid) - fov.to_radians() / 2.0).abs() < 1e-5);
    // An explicit screen window widens the view: [-2,2]² with fov 60.
    let f = film(100, 100);
    let c = make(
        "Camera \"perspective\" \"float fov\" 60 \"float screenwindow\" [-2 2 -2 2]",
        &f,
    );
    let edge = ray(&c, sample(100.0, 50.0)).d;
    assert!((edge.x / edge.z - 2.0 * t).abs() < 1e-5);
}

#[test]
fn thin_lens_rays_converge_on_the_plane_of_focus() {
    let f = film(80, 60);
    let focus = 7.0f32;
    let c = make(
        "Camera \"perspective\" \"float fov\" 45 \"float lensradius\" 0.5 \"float focaldistance\" 7",
        &f,
    );
    let pinhole = make("Camera \"perspective\" \"float fov\" 45", &f);
    let mut rng = Rng(1);
    for _ in 0..20 {
        let p = rng.vec2() * Vec2::new(80.0, 60.0);
        let d0 = ray(&pinhole, sample(p.x, p.y)).d;
        let target = d0 * (focus / d0.z);
        let mut spread = 0.0f32;
        for _ in 0..50 {
            let mut s = sample(p.x, p.y);
            s.p_lens = rng.vec2();
            let r = ray(&c, s);
            assert!(r.o.z.abs() < 1e-6 && r.o.truncate().length() <= 0.5 + 1e-6);
            let hit = r.o + r.d * ((focus - r.o.z) / r.d.z);
            assert!(close(hit, target, 2e-5 * focus), "{hit:?} vs {target:?}");
            spread = spread.max(r.o.length());
        }
        assert!(spread > 0.25, "the lens spreads the origins");
    }
    // The orthographic camera's thin lens focuses the same way.
    let c = make(
        "Camera \"orthographic\" \"float lensradius\" 0.2 \"float focaldistance\" 3",
        &f,
    );
    let s = sample(10.0, 20.0);
    let target = ray(&make("Camera \"orthographic\"", &f), s).o + Vec3::new(0.0, 0.0, 3.0);
    for _ in 0..50 {
        let mut s = s;
        s.p_lens = rng.vec2();
        let r = ray(&c, s);
        let hit = r.o + r.d * ((3.0 - r.o.z) / r.d.z);
        assert!(close(hit, target, 1e-5), "{hit:?} vs {target:?}");
    }
}

// ---------------------------------------------------------------------------
// Orthographic

#[test]
fn orthographic_rays_are_parallel_and_span_the_screen_window() {
    let f = film(40, 20);
    let c = make(
        "Camera \"orthographic\" \"float screenwindow\" [-2 2 -1 1]",
        &f,
    );
    for (x, y, o) in [
        (0.0, 0.0, Vec3::new(-2.0, 1.0, 0.0)),
        (40.0, 20.0, Vec3::new(2.0, -1.0, 0.0)),
        (40.0, 0.0, Vec3::new(2.0, 1.0, 0.0)),
        (20.0, 10.0, Vec3::ZERO),
        (10.0, 15.0, Vec3::new(-1.0, -0.5, 0.0)),
    ] {
        let r = ray(&c, sample(x, y));
        assert!(close(r.d, Vec3::Z, 1e-7), "{:?}", r.d);
        assert!(close(r.o, o, 1e-6), "({x},{y}): {:?} vs {o:?}", r.o);
    }
    // Default screen window for 2:1 is [-2,2]x[-1,1] as well.
    let d = make("Camera \"orthographic\"", &f);
    assert!(close(
        ray(&d, sample(0.0, 0.0)).o,
        Vec3::new(-2.0, 1.0, 0.0),
        1e-6
    ));
    let rd = c
        .generate_ray_differential(sample(5.0, 5.0), &lambda())
        .unwrap()
        .ray;
    assert!(rd.has_differentials);
    assert!(close(
        rd.rx_origin - rd.ray.o,
        Vec3::new(0.1, 0.0, 0.0),
        1e-6
    ));
    assert!(close(
        rd.ry_origin - rd.ray.o,
        Vec3::new(0.0, -0.1, 0.0),
        1e-6
    ));
    assert!(close(rd.rx_direction, Vec3::Z, 0.0));
}

// ---------------------------------------------------------------------------
// Spherical

#[test]
fn equirectangular_directions_match_the_closed_form() {
    let f = film(64, 32);
    let c = make(
        "Camera \"spherical\" \"string mapping\" \"equirectangular\"",
        &f,
    );
    let mut rng = Rng(2);
    for _ in 0..200 {
        let uv = rng.vec2();
        let d = ray(&c, sample(uv.x * 64.0, uv.y * 32.0)).d;
        let (theta, phi) = (
            std::f32::consts::PI * uv.y,
            2.0 * std::f32::consts::PI * uv.x,
        );
        // θ from +y (camera up), φ from +x towards +z.
        let expect = Vec3::new(
            theta.sin() * phi.cos(),
            theta.cos(),
            theta.sin() * phi.sin(),
        );
        assert!(close(d, expect, 2e-6), "{uv:?}: {d:?} vs {expect:?}");
    }
}

/// Chi-square statistic of directions over `nb` bands of equal z (y here:
/// camera up) times `np` azimuth sectors: equal solid angle per bin.
fn sphere_chi_square(dirs: &[Vec3], nb: usize, np: usize) -> f64 {
    let mut counts = vec![0u32; nb * np];
    for d in dirs {
        let b = (((d.y + 1.0) / 2.0 * nb as f32) as usize).min(nb - 1);
        let phi = d.z.atan2(d.x).rem_euclid(2.0 * std::f32::consts::PI);
        let p = ((phi / (2.0 * std::f32::consts::PI) * np as f32) as usize).min(np - 1);
        counts[b * np + p] += 1;
    }
    let e = dirs.len() as f64 / (nb * np) as f64;
    counts.iter().map(|&c| (c as f64 - e).powi(2) / e).sum()
}

#[test]
fn equal_area_mapping_is_uniform_over_the_sphere() {
    let f = film(128, 128);
    let c = make("Camera \"spherical\"", &f);
    let mut rng = Rng(3);
    let n = 100_000;
    let dirs: Vec<Vec3> = (0..n)
        .map(|_| {
            let p = rng.vec2() * 128.0;
            ray(&c, sample(p.x, p.y)).d
        })
        .collect();
    assert!(dirs.iter().all(|d| (d.length() - 1.0).abs() < 1e-5));
    // 200 bins, 199 degrees of freedom: mean 199, sd 20; 300 is p ≈ 1e-6.
    let chi2 = sphere_chi_square(&dirs, 10, 20);
    assert!(chi2 < 300.0, "equal-area chi-square {chi2}");
    // The same statistic rejects the equirectangular map (not uniform).
    let c = make(
        "Camera \"spherical\" \"string mapping\" \"equirectangular\"",
        &f,
    );
    let dirs: Vec<Vec3> = (0..n)
        .map(|_| {
            let p = rng.vec2() * 128.0;
            ray(&c, sample(p.x, p.y)).d
        })
        .collect();
    let chi2 = sphere_chi_square(&dirs, 10, 20);
    assert!(chi2 > 1000.0, "equirectangular chi-square {chi2}");
    // Film points just outside the square wrap to their mirror images.
    let c = make("Camera \"spherical\"", &f);
    let a = ray(&c, sample(-3.0, 40.0)).d;
    let b = ray(&c, sample(3.0, 128.0 - 40.0)).d;
    assert!(close(a, b, 1e-5), "{a:?} vs {b:?}");
}

// ---------------------------------------------------------------------------
// Realistic: a biconvex singlet of our own.
//
// R1 = 100 mm, R2 = −100 mm, centre thickness 10 mm, n = 1.5, 30 mm across.
// Lensmaker's equation: 1/f = (n−1)(1/R1 − 1/R2 + (n−1)d/(n R1 R2)); the
// principal planes lie h = −f(n−1)d/(n R2) behind the front vertex and
// h' = −f(n−1)d/(n R1) from the rear vertex (negative: inside the lens).

const R1: f64 = 100.0;
const R2: f64 = -100.0;
const THICK: f64 = 10.0;
const N_GLASS: f64 = 1.5;

fn lensmaker_f() -> f64 {
    let n = N_GLASS;
    1.0 / ((n - 1.0) * (1.0 / R1 - 1.0 / R2 + (n - 1.0) * THICK / (n * R1 * R2)))
}

/// The film-to-rear-vertex distance (mm) that images the plane `d_mm` from
/// the film sharply, by Gaussian optics: with s' = t − h' and s = D − t − d
/// + h, 1/s + 1/s' = 1/f gives s'² − L s' + L f = 0, L = D − d + h − h'.
fn gaussian_film_distance(d_mm: f64) -> f64 {
    let f = lensmaker_f();
    let h = -f * (N_GLASS - 1.0) * THICK / (N_GLASS * R2);
    let hp = -f * (N_GLASS - 1.0) * THICK / (N_GLASS * R1);
    let l = d_mm - THICK + h - hp;
    let s_image = (l - (l * l - 4.0 * l * f).sqrt()) / 2.0;
    s_image + hp
}

/// The singlet with a stop 2 mm in front of it (20 mm across).
const FRONT_STOP_LENS: &str = "# stop, then a biconvex singlet (mm)\n\
    0     2   0    20\n\
    100   10  1.5  30\n\
    -100  95  1    30\n";

/// The singlet with the stop behind it, last before the film (10 mm).
const REAR_STOP_LENS: &str = "100 10 1.5 30\n-100 2 1 30\n0 90 0 10\n";

fn realistic(c: &Camera) -> &RealisticCamera {
    match c {
        Camera::Realistic(r) => r,
        _ => panic!("not a realistic camera"),
    }
}

/// A realistic camera made directly, with `pupil_samples` rays per ring.
fn realistic_direct(
    lens: &str,
    focus: f32,
    aperture_mm: f32,
    aperture: Option<pbrt::image::Image>,
    pupil_samples: usize,
) -> RealisticCamera {
    let values = pbrt::cameras::lensfile::parse_lens_text(lens, "lens").unwrap();
    let f = film(60, 40);
    let mut rep = Reporter::silent();
    let ct = CameraTransform::new(
        &AnimatedTransform::from_static(Transform::IDENTITY),
        RenderingCoordinateSystem::CameraWorld,
    );
    let base = CameraBase::new(ct, 0.0, 1.0, MediumRef::NONE, &f, &mut rep);
    let settings = RealisticSettings {
        focus_distance: focus,
        aperture_diameter: aperture_mm,
        aperture,
        pupil_samples,
    };
    RealisticCamera::new(base, f.diagonal, &values, settings, None, &mut rep).unwrap()
}

#[test]
fn realistic_thick_lens_matches_the_lensmaker_equation() {
    let cam = realistic_direct(FRONT_STOP_LENS, 2.0, 20.0, None, 1 << 12);
    let (pz, fz) = cam.thick_lens_approximation().unwrap();
    let f_eff = f64::from(fz[0] - pz[0]) * 1000.0;
    let f = lensmaker_f();
    assert!(
        (f_eff - f).abs() / f < 1e-3,
        "effective focal length {f_eff} mm, lensmaker {f} mm"
    );
    // Both sides of a lens in air have the same focal length.
    let f_front = f64::from(pz[1] - fz[1]) * 1000.0;
    assert!(
        (f_front - f).abs() / f < 1e-3,
        "front focal length {f_front} mm"
    );
    // Focused at 2 m, the film sits where Gaussian optics puts the image.
    let t = f64::from(cam.lens_rear_z()) * 1000.0;
    let expect = gaussian_film_distance(2000.0);
    assert!(
        (t - expect).abs() < 0.05,
        "film distance {t} mm, Gaussian optics {expect} mm"
    );
    // Focused far away, it sits at the back focal length f(1 − (n−1)d/(n R1)).
    let far = realistic_direct(FRONT_STOP_LENS, 200.0, 20.0, None, 1 << 12);
    let bfl = f * (1.0 - (N_GLASS - 1.0) * THICK / (N_GLASS * R1));
    let t = f64::from(far.lens_rear_z()) * 1000.0;
    assert!((t - gaussian_film_distance(200_000.0)).abs() < 0.05);
    assert!(
        (t - bfl).abs() < 0.1,
        "film distance {t} mm, back focal length {bfl} mm"
    );
}

#[test]
fn realistic_rays_from_the_axis_meet_it_at_the_focus_distance() {
    // Rays from the film centre cross the axis at z(h) = z₀ + k h² + O(h⁴)
    // for height h on the lens (spherical aberration); the paraxial focus
    // z₀ must be the focus distance, and a positive singlet is
    // undercorrected (k < 0).
    let dir = lens_dir(FRONT_STOP_LENS);
    let f = film(60, 40);
    let (c, _) = make_in(
        "Camera \"realistic\" \"string lensfile\" \"lens.dat\" \"float focusdistance\" 2 \
         \"float aperturediameter\" 4",
        &f,
        Some(&dir),
    );
    let mut rng = Rng(4);
    let mut pts: Vec<(f64, f64)> = Vec::new();
    for _ in 0..2000 {
        let mut s = sample(30.0, 20.0);
        s.p_lens = rng.vec2();
        let Some(cr) = c.generate_ray(s, &lambda()) else {
            continue;
        };
        let r = cr.ray;
        let h = Vec2::new(r.o.x, r.o.y).length();
        if h < 0.3e-3 {
            continue; // too close to the axis to place the crossing well
        }
        let radial = Vec2::new(r.d.x, r.d.y);
        let t = -(r.o.x * r.d.x + r.o.y * r.d.y) / radial.length_squared();
        let miss = (Vec2::new(r.o.x, r.o.y) + t * radial).length();
        assert!(
            miss < 1e-6,
            "a ray from the axis stays in a meridional plane"
        );
        pts.push((f64::from(h * 1000.0).powi(2), f64::from(r.o.z + t * r.d.z)));
    }
    assert!(pts.len() > 500, "{} rays", pts.len());
    // Least squares z = z₀ + k h².
    let n = pts.len() as f64;
    let (sx, sy) = pts.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
    let (mx, my) = (sx / n, sy / n);
    let k = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
        / pts.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    let z0 = my - k * mx;
    assert!((z0 - 2.0).abs() < 2e-3, "paraxial focus at {z0} m");
    assert!(k < 0.0, "{k}");
    let worst = pts
        .iter()
        .map(|p| (p.1 - z0 - k * p.0).abs())
        .fold(0.0, f64::max);
    assert!(worst < 2e-3, "residual {worst} m");
}

#[test]
fn realistic_exit_pupil_bounds_hold_every_ray_that_passes() {
    let dir = lens_dir(FRONT_STOP_LENS);
    let f = film(60, 40);
    let (c, _) = make_in(
        "Camera \"realistic\" \"string lensfile\" \"lens.dat\" \"float focusdistance\" 2 \
         \"float aperturediameter\" 20",
        &f,
        Some(&dir),
    );
    let cam = realistic(&c);
    assert_eq!(cam.exit_pupil_bounds.len(), EXIT_PUPIL_SEGMENTS);
    let rear = cam.rear_element_radius();
    let rear_z = cam.lens_rear_z();
    let mut rng = Rng(5);
    let (mut passed, mut tried) = (0, 0);
    let mut centre_extent = Vec2::ZERO;
    for k in 0..300 {
        let r = if k < 20 {
            0.0
        } else {
            rng.f32() * cam.film_diagonal / 2.0
        };
        let a = rng.f32() * 2.0 * std::f32::consts::PI;
        let p_film = Vec3::new(r * a.cos(), r * a.sin(), 0.0);
        let bounds = cam.exit_pupil_bounds[cam.pupil_ring(p_film.truncate())];
        for _ in 0..1000 {
            let u = rng.vec2();
            let pd = pbrt::util::sampling::sample_uniform_disk_concentric(u) * rear;
            tried += 1;
            let ray = Ray::new(p_film, Vec3::new(pd.x, pd.y, rear_z) - p_film);
            if cam.trace_lenses_from_film(&ray).is_none() {
                continue;
            }
            passed += 1;
            // Into the frame where the film point lies on +x.
            let q = Vec2::new(
                a.cos() * pd.x + a.sin() * pd.y,
                -a.sin() * pd.x + a.cos() * pd.y,
            );
            assert!(bounds.inside(q), "film r {r}: {q:?} outside {bounds:?}");
            if r == 0.0 {
                centre_extent = centre_extent.max(q.abs());
            }
        }
    }
    assert!(
        passed > tried / 10 && passed < tried,
        "{passed} of {tried} passed"
    );
    // The bounds are tight: at the centre, within a few % of the brute-force
    // extent (the front stop's image is smaller than the rear element).
    let b = cam.exit_pupil_bounds[0];
    assert!(
        b.max.x < 1.05 * centre_extent.x + 1e-4 && b.max.x < rear,
        "{b:?} vs {centre_extent:?}"
    );
}

/// ∫ cos⁴θ / Z² dA over the disk of radius `a` at distance `z` seen from a
/// film point `x0` off the axis: the projected solid angle (midpoint rule
/// in polar coordinates, f64).
fn disk_projected_solid_angle(a: f64, z: f64, x0: f64) -> f64 {
    let (nr, nphi) = (400, 400);
    let mut sum = 0.0;
    for i in 0..nr {
        let r = (i as f64 + 0.5) / nr as f64 * a;
        for j in 0..nphi {
            let phi = (j as f64 + 0.5) / nphi as f64 * 2.0 * PI64;
            let (x, y) = (r * phi.cos() - x0, r * phi.sin());
            let c2 = z * z / (z * z + x * x + y * y);
            sum += c2 * c2 / (z * z) * r;
        }
    }
    sum * (a / nr as f64) * (2.0 * PI64 / nphi as f64)
}

/// The mean camera-ray weight over uniform lens samples at raster point `p`
/// (blocked rays count 0).
fn mean_weight(c: &Camera, p: Vec2, n: usize, seed: u64) -> f64 {
    let mut rng = Rng(seed);
    let mut sum = 0.0;
    for _ in 0..n {
        let mut s = sample(p.x, p.y);
        s.p_lens = rng.vec2();
        if let Some(cr) = c.generate_ray(s, &lambda()) {
            sum += f64::from(cr.weight.average());
        }
    }
    sum / n as f64
}

#[test]
fn realistic_weight_is_the_projected_solid_angle_of_the_pupil() {
    let dir = lens_dir(REAR_STOP_LENS);
    let f = film(60, 40);
    let text = "Camera \"realistic\" \"string lensfile\" \"lens.dat\" \"float focusdistance\" 3 \
                \"float aperturediameter\" 10";
    let (c, rep) = make_in(text, &f, Some(&dir));
    assert_eq!(rep.diagnostics.len(), 0, "{:?}", rep.diagnostics);
    let cam = realistic(&c);
    let (a, z) = (0.005f64, f64::from(cam.lens_rear_z()));
    // On the axis, the stop (the exit pupil, being last) subtends
    // π a² / (a² + Z²) of projected solid angle.
    let w = mean_weight(&c, Vec2::new(30.0, 20.0), 40_000, 6);
    let expect = PI64 * a * a / (a * a + z * z);
    assert!(
        (w - expect).abs() / expect < 0.015,
        "centre: {w} vs {expect}"
    );
    assert!((disk_projected_solid_angle(a, z, 0.0) - expect).abs() / expect < 1e-4);
    // Off the axis (cos⁴ falloff, no vignetting by the singlet here).
    // The film corner is 17 mm out; the disk integral is symmetric in the
    // angle, so only the distance from the axis matters.
    let corner = Vec2::new(59.5, 39.5);
    let x0 = f64::from(cam.film_point(corner).truncate().length());
    let w = mean_weight(&c, corner, 40_000, 7);
    let expect_off = disk_projected_solid_angle(a, z, x0);
    assert!(expect_off < 0.97 * expect, "{expect_off} vs {expect}");
    assert!(
        (w - expect_off).abs() / expect_off < 0.015,
        "off axis: {w} vs {expect_off}"
    );

    // Shaped apertures pass the light of the circle they replace (one
    // named in the scene, the others built directly with a coarser pupil
    // search, which only loosens the bounds).
    let (c, _) = make_in(
        &format!("{text} \"string aperture\" \"square\""),
        &f,
        Some(&dir),
    );
    let w = mean_weight(&c, Vec2::new(30.0, 20.0), 40_000, 8);
    assert!(
        (w - expect).abs() / expect < 0.03,
        "square: {w} vs {expect}"
    );
    for shape in ["gaussian", "pentagon", "star"] {
        let im =
            pbrt::cameras::aperture::normalize(pbrt::cameras::aperture::builtin(shape).unwrap());
        let cam = realistic_direct(REAR_STOP_LENS, 3.0, 10.0, Some(im), 1 << 16);
        let w = mean_weight(
            &Camera::Realistic(Box::new(cam)),
            Vec2::new(30.0, 20.0),
            40_000,
            8,
        );
        assert!(
            (w - expect).abs() / expect < 0.03,
            "{shape}: {w} vs {expect}"
        );
    }
    // An image file works the same way: a white square image, RGB.
    let im_path = dir.join("ap.pfm");
    let mut im = pbrt::image::Image::new(
        pbrt::image::PixelFormat::Float,
        [16, 16],
        &["R", "G", "B"],
        pbrt::color::ColorEncoding::Linear,
    );
    for y in 4..12 {
        for x in 4..12 {
            im.set_channels([x, y], &[1.0, 1.0, 1.0]);
        }
    }
    pbrt::image::write(&im, &ImageMetadata::default(), &im_path).unwrap();
    let (c, _) = make_in(
        &format!("{text} \"string aperture\" \"ap.pfm\""),
        &f,
        Some(&dir),
    );
    let w = mean_weight(&c, Vec2::new(30.0, 20.0), 40_000, 9);
    assert!(
        (w - expect).abs() / expect < 0.03,
        "image aperture: {w} vs {expect}"
    );
}

#[test]
fn realistic_creation_errors() {
    let f = film(60, 40);
    // No lens file.
    let (r, rep) = try_make("Camera \"realistic\"", &f, None);
    let e = r.unwrap_err();
    assert_eq!(e.message, "realistic: unable to create camera.");
    assert!(e.to_string().starts_with("<stdin>:1:"), "{e}");
    assert!(rep
        .errors()
        .any(|d| d.message == "No lens description file supplied!"));
    // A bad character: the file and the line.
    let dir = lens_dir("# lens\n100 10 1.5 30\n-100 x 1 30\n");
    let (r, rep) = try_make(
        "\nCamera \"realistic\" \"string lensfile\" \"lens.dat\"",
        &f,
        Some(&dir),
    );
    let e = r.unwrap_err();
    assert!(e.to_string().starts_with("<stdin>:2:"), "{e}");
    let lens = dir.join("lens.dat").display().to_string();
    let msgs: Vec<String> = rep.errors().map(|d| d.plain()).collect();
    assert!(
        msgs.iter()
            .any(|m| m == &format!("Error: {lens}: unexpected character \"x\" found at line 3.")),
        "{msgs:?}"
    );
    assert!(msgs.iter().any(|m| m.contains(&format!(
        "Error reading lens specification file \"{lens}\"."
    ))));
    // A number that does not parse is fatal at once, with its line.
    let dir = lens_dir("100 10 1.5 30\n\n-1-0 1 1 30\n");
    let (r, _) = try_make(
        "Camera \"realistic\" \"string lensfile\" \"lens.dat\"",
        &f,
        Some(&dir),
    );
    let e = r.unwrap_err();
    assert!(
        e.message
            .ends_with("unable to parse float value \"-1-0\" at line 3"),
        "{e}"
    );
    // Not a multiple of four.
    let dir = lens_dir("100 10 1.5 30 1\n");
    let (r, rep) = try_make(
        "Camera \"realistic\" \"string lensfile\" \"lens.dat\"",
        &f,
        Some(&dir),
    );
    assert!(r.is_err());
    assert!(rep.errors().any(|d| d.message.contains(
        "excess values in lens specification file; must be multiple-of-four values, read 5."
    )));
    // A missing file.
    let dir = temp_dir();
    let (r, rep) = try_make(
        "Camera \"realistic\" \"string lensfile\" \"none.dat\"",
        &f,
        Some(&dir),
    );
    assert!(r.is_err());
    assert!(rep
        .errors()
        .any(|d| d.message.contains("none.dat: unable to open file")));
    // Focused closer than the lens allows.
    let dir = lens_dir(FRONT_STOP_LENS);
    let (r, _) = try_make(
        "Camera \"realistic\" \"string lensfile\" \"lens.dat\" \"float focusdistance\" 0.2",
        &f,
        Some(&dir),
    );
    let e = r.unwrap_err();
    assert!(
        e.message.starts_with("Coefficient must be positive."),
        "{e}"
    );
    assert!(e.loc.is_some());
    // A stop too wide for the lens: clamped with a warning.
    let (r, rep) = try_make(
        "Camera \"realistic\" \"string lensfile\" \"lens.dat\" \"float aperturediameter\" 50",
        &f,
        Some(&dir),
    );
    let cam = r.unwrap();
    assert!(rep.warnings().any(|d| d.message
        == "Aperture diameter 0.05 is greater than maximum possible 0.02. Clamping it."));
    assert_eq!(realistic(&cam).elements[0].aperture_radius, 0.01);
    // An aperture image that is not there.
    let (r, _) = try_make(
        "Camera \"realistic\" \"string lensfile\" \"lens.dat\" \"string aperture\" \"nothing.png\"",
        &f,
        Some(&dir),
    );
    assert!(r.unwrap_err().message.contains("nothing.png"));
    // Two channels that are not R, G, B.
    let mut im = pbrt::image::Image::new(
        pbrt::image::PixelFormat::Float,
        [4, 4],
        &["A", "B"],
        pbrt::color::ColorEncoding::Linear,
    );
    im.set_channels([1, 1], &[1.0, 1.0]);
    pbrt::image::write(&im, &ImageMetadata::default(), &dir.join("ab.exr")).unwrap();
    let (r, _) = try_make(
        "Camera \"realistic\" \"string lensfile\" \"lens.dat\" \"string aperture\" \"ab.exr\"",
        &f,
        Some(&dir),
    );
    assert_eq!(
        r.unwrap_err().message,
        "ab.exr: didn't find R, G, B channels to average for aperture image."
    );
    // "circular" names the plain stop.
    let (r, _) = try_make(
        "Camera \"realistic\" \"string lensfile\" \"lens.dat\" \"string aperture\" \"circular\"",
        &f,
        Some(&dir),
    );
    assert!(realistic(&r.unwrap()).aperture.is_none());
}

#[test]
fn degenerate_input_makes_no_panic() {
    let dir = lens_dir("0 0 0 0\n");
    let zeros = lens_dir("0 0 0 0 100 0 1.5 0\n");
    for (w, h) in [(0, 0), (1, 1), (3, 0), (-4, 5)] {
        let f = CameraFilm::new([w, h], 0.0);
        for text in [
            "Camera \"perspective\" \"float fov\" 0",
            "Camera \"perspective\" \"float fov\" -30 \"float lensradius\" 1 \"float focaldistance\" 0",
            "Camera \"perspective\" \"float fov\" 180 \"float frameaspectratio\" 0",
            "Camera \"orthographic\" \"float screenwindow\" [0 0 0 0]",
            "Camera \"spherical\" \"string mapping\" \"equirectangular\"",
            "Camera \"spherical\"",
        ] {
            let (r, _) = try_make(text, &f, None);
            let c = r.unwrap();
            for p in [Vec2::ZERO, Vec2::new(0.5, 0.5), Vec2::splat(f32::NAN), Vec2::splat(1e30)] {
                let _ = c.generate_ray_differential(sample(p.x, p.y), &lambda());
                let _ = c.approximate_dp_dxy(Vec3::new(p.x, 1.0, 2.0), Vec3::Z, 0.5, 0);
            }
        }
        for d in [&dir, &zeros] {
            let (r, _) = try_make(
                "Camera \"realistic\" \"string lensfile\" \"lens.dat\"",
                &f,
                Some(d),
            );
            assert!(r.is_err());
        }
    }
}

// ---------------------------------------------------------------------------
// Ray differentials

#[test]
fn ray_differentials_are_one_pixel_differences_of_generate_ray() {
    let f = film(50, 40);
    let l = lambda();
    for text in [
        "Camera \"perspective\" \"float fov\" 50",
        "Camera \"perspective\" \"float fov\" 50 \"float lensradius\" 0.3 \"float focaldistance\" 4",
        "Camera \"orthographic\"",
        "Camera \"orthographic\" \"float lensradius\" 0.3 \"float focaldistance\" 4",
        "LookAt 1 2 3  0 0 0  0 0 1\nCamera \"perspective\"",
    ] {
        let c = make(text, &f);
        let mut rng = Rng(10);
        for _ in 0..20 {
            let mut s = sample(rng.f32() * 50.0, rng.f32() * 40.0);
            s.p_lens = rng.vec2();
            let rd = c.generate_ray_differential(s, &l).unwrap().ray;
            assert!(rd.has_differentials);
            let main = ray(&c, s);
            assert!(close(rd.ray.o, main.o, 1e-6) && close(rd.ray.d, main.d, 1e-6));
            let mut sx = s;
            sx.p_film.x += 1.0;
            let rx = ray(&c, sx);
            let mut sy = s;
            sy.p_film.y += 1.0;
            let ry = ray(&c, sy);
            assert!(close(rd.rx_origin, rx.o, 1e-5), "{text}: {:?} vs {:?}", rd.rx_origin, rx.o);
            assert!(close(rd.rx_direction, rx.d, 1e-5), "{text}: {:?} vs {:?}", rd.rx_direction, rx.d);
            assert!(close(rd.ry_origin, ry.o, 1e-5));
            assert!(close(rd.ry_direction, ry.d, 1e-5));
        }
    }
    // Spherical: the finite differences approach the closed-form
    // derivative of the equirectangular direction, per pixel.
    let c = make(
        "Camera \"spherical\" \"string mapping\" \"equirectangular\"",
        &f,
    );
    let (u, v) = (0.3f32, 0.4f32);
    let rd = c
        .generate_ray_differential(sample(u * 50.0, v * 40.0), &l)
        .unwrap()
        .ray;
    let (theta, phi) = (std::f32::consts::PI * v, 2.0 * std::f32::consts::PI * u);
    let dphi = 2.0 * std::f32::consts::PI / 50.0;
    let dtheta = std::f32::consts::PI / 40.0;
    let d_du = Vec3::new(-theta.sin() * phi.sin(), 0.0, theta.sin() * phi.cos()) * dphi;
    let d_dv = Vec3::new(
        theta.cos() * phi.cos(),
        -theta.sin(),
        theta.cos() * phi.sin(),
    ) * dtheta;
    assert!(
        close(rd.rx_direction - rd.ray.d, d_du, 2e-3),
        "{:?} vs {d_du:?}",
        rd.rx_direction - rd.ray.d
    );
    assert!(close(rd.ry_direction - rd.ray.d, d_dv, 2e-3));
    assert!(close(rd.rx_origin, rd.ray.o, 1e-6));
}

// ---------------------------------------------------------------------------
// Shutter and motion

#[test]
fn shutter_times_and_an_animated_camera() {
    let f = film(20, 20);
    // The camera moves from world x = 0 to x = 10 over transform times
    // [0, 1]; the shutter is open over [0.25, 0.75].
    let text = "ActiveTransform StartTime\nTranslate 0 0 0\nActiveTransform EndTime\n\
                Translate -10 0 0\nActiveTransform All\n\
                Camera \"perspective\" \"float shutteropen\" 0.25 \"float shutterclose\" 0.75";
    let c = make(text, &f);
    assert_eq!(c.sample_time(0.0), 0.25);
    assert_eq!(c.sample_time(1.0), 0.75);
    assert!((c.sample_time(0.3) - 0.4).abs() < 1e-7);
    assert!((c.exposure_time() - 0.5).abs() < 1e-7);
    let to_world = *c.camera_transform().world_from_render();
    for u in [0.0f32, 0.2, 0.5, 0.9, 1.0] {
        let mut s = sample(10.0, 10.0);
        s.time = u;
        let r = ray(&c, s);
        let t = 0.25 + 0.5 * u;
        assert!((r.time - t).abs() < 1e-7);
        let world = to_world.apply_point(r.o);
        assert!(
            close(world, Vec3::new(10.0 * t, 0.0, 0.0), 1e-5),
            "u {u}: {world:?}"
        );
        assert!(close(r.d, Vec3::Z, 1e-6));
    }
    // A turning camera: 0 to 90 degrees about y; slerp turns it uniformly.
    let text = "ActiveTransform EndTime\nRotate -90 0 1 0\nActiveTransform All\n\
                Camera \"perspective\"";
    let c = make(text, &f);
    for u in [0.0f32, 0.25, 0.5, 1.0] {
        let mut s = sample(10.0, 10.0);
        s.time = u;
        let d = ray(&c, s).d;
        let a = (90.0 * u).to_radians();
        assert!(
            close(d, Vec3::new(a.sin(), 0.0, a.cos()), 1e-5),
            "u {u}: {d:?}"
        );
    }
}

/// A camera entity with float parameters set by hand (the scene builder
/// already rejects a shutter that never opens).
fn entity_with_floats(name: &str, floats: &[(&str, f32)]) -> CameraSceneEntity {
    let mut e = entity(&format!("Camera \"{name}\""));
    let loc = e.loc.clone().unwrap();
    let params = floats
        .iter()
        .map(|&(n, v)| {
            let mut p = ParsedParameter::new("float", n, loc.clone());
            p.floats = vec![v];
            p
        })
        .collect();
    e.parameters = ParameterDictionary::new(params, e.parameters.color_space()).unwrap();
    e
}

#[test]
fn shutter_rules() {
    let f = film(20, 20);
    let e = entity_with_floats(
        "perspective",
        &[("shutteropen", 2.0), ("shutterclose", 1.0)],
    );
    let mut rep = Reporter::silent();
    let c = create(&e, &f, MediumRef::NONE, None, &mut rep).unwrap();
    assert_eq!((c.sample_time(0.0), c.sample_time(1.0)), (1.0, 2.0));
    assert!(rep
        .warnings()
        .any(|d| d.message == "Shutter close time 1 < shutter open 2.  Swapping them."));
    let e = entity_with_floats(
        "perspective",
        &[("shutteropen", 1.0), ("shutterclose", 1.0)],
    );
    let err = exposure_time(&e).unwrap_err();
    assert!(err.message.contains("shutter does not open"), "{err}");
    assert!(err.loc.is_some());
    assert_eq!(
        exposure_time(&entity("Camera \"perspective\"")).unwrap(),
        1.0
    );
    let e = entity_with_floats(
        "orthographic",
        &[("shutteropen", 0.5), ("shutterclose", 2.0)],
    );
    assert_eq!(exposure_time(&e).unwrap(), 1.5);
}

// ---------------------------------------------------------------------------
// approximate_dp_dxy

#[test]
fn approximate_dp_dxy_matches_the_pixel_footprint() {
    // Orthographic, pixel 0.1 wide; a plane through (0,0,5) tilted by α
    // about y: the offset ray (δ,0,0)+t z meets it at (δ, 0, 5 + δ tan α).
    let f = film(40, 20);
    let c = make(
        "Camera \"orthographic\" \"float screenwindow\" [-2 2 -1 1]",
        &f,
    );
    let alpha = 30f32.to_radians();
    let n = Vec3::new(alpha.sin(), 0.0, -alpha.cos());
    let p = Vec3::new(0.0, 0.0, 5.0);
    let (dpdx, dpdy) = c.approximate_dp_dxy(p, n, 0.5, 1);
    assert!(
        close(dpdx, Vec3::new(0.1, 0.0, 0.1 * alpha.tan()), 1e-5),
        "{dpdx:?}"
    );
    assert!(close(dpdy, Vec3::new(0.0, -0.1, 0.0), 1e-5), "{dpdy:?}");
    // Scaled by max(1/8, 1/√spp).
    let (dx16, _) = c.approximate_dp_dxy(p, n, 0.5, 16);
    assert!(close(dx16, dpdx * 0.25, 1e-6));
    let (dx1000, _) = c.approximate_dp_dxy(p, n, 0.5, 1000);
    assert!(close(dx1000, dpdx * 0.125, 1e-6));
    // ... unless pixel jitter is off.
    let opts = PbrtOptions {
        disable_pixel_jitter: true,
        ..PbrtOptions::default()
    };
    let fj = f.with_options(&opts);
    let mut rep = Reporter::silent();
    let cj = create(
        &entity("Camera \"orthographic\" \"float screenwindow\" [-2 2 -1 1]"),
        &fj,
        MediumRef::NONE,
        None,
        &mut rep,
    )
    .unwrap();
    assert!(close(cj.approximate_dp_dxy(p, n, 0.5, 16).0, dpdx, 1e-6));

    // A narrow perspective camera: a facing surface at distance d from the
    // camera, anywhere in view, has a footprint of d·(pixel angle).
    let f = film(100, 100);
    let c = make(
        "LookAt 0 0 0  0 0 1  0 1 0\nCamera \"perspective\" \"float fov\" 1",
        &f,
    );
    let pixel = 2.0 * 0.5f32.to_radians().tan() / 100.0;
    for p in [Vec3::new(0.0, 0.0, 7.0), Vec3::new(0.02, -0.03, 6.0)] {
        let (dpdx, dpdy) = c.approximate_dp_dxy(p, -p.normalize(), 0.5, 1);
        let d = p.length();
        assert!((dpdx.length() / (d * pixel) - 1.0).abs() < 2e-3, "{dpdx:?}");
        assert!((dpdy.length() / (d * pixel) - 1.0).abs() < 2e-3, "{dpdy:?}");
        assert!(dpdx.dot(p).abs() < 1e-3 * dpdx.length() * d && dpdx.x > 0.0);
    }
}

// ---------------------------------------------------------------------------
// Metadata, media, creation

#[test]
fn metadata_matrices() {
    let f = film(50, 50);
    let c = make(
        "LookAt 1 2 3  1 2 10  0 1 0\nCamera \"perspective\" \"float fov\" 40",
        &f,
    );
    let mut md = ImageMetadata::default();
    c.init_metadata(&mut md);
    let cfw = Transform::from_matrix(md.camera_from_world.unwrap());
    assert!(close(
        cfw.apply_point(Vec3::new(1.0, 2.0, 3.0)),
        Vec3::ZERO,
        1e-5
    ));
    assert!(close(cfw.apply_vector(Vec3::Z), Vec3::Z, 1e-6));
    let ndc = Transform::from_matrix(md.ndc_from_world.unwrap());
    let on_axis = ndc.apply_point(Vec3::new(1.0, 2.0, 8.0));
    assert!(
        (on_axis.x - 0.5).abs() < 1e-5 && (on_axis.y - 0.5).abs() < 1e-5,
        "{on_axis:?}"
    );
    // The ray through raster (0, 0) lands on the screen corner (−1, +1):
    // NDC (0, 1) by pbrt-v4's Translate(½)·Scale(½).
    let r = ray(&c, sample(0.0, 0.0));
    let world = c
        .camera_transform()
        .world_from_render()
        .apply_point(r.at(4.0));
    let corner = ndc.apply_point(world);
    assert!(
        close(
            Vec3::new(corner.x, corner.y, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
            1e-4
        ),
        "{corner:?}"
    );
    // Spherical cameras write camera-from-world only.
    let c = make("LookAt 1 2 3  1 2 10  0 1 0\nCamera \"spherical\"", &f);
    let mut md = ImageMetadata::default();
    c.init_metadata(&mut md);
    assert!(md.camera_from_world.is_some() && md.ndc_from_world.is_none());
}

#[test]
fn every_ray_carries_the_camera_medium() {
    let f = film(30, 20);
    let dir = lens_dir(REAR_STOP_LENS);
    let m = MediumRef(Some(3));
    for text in [
        "Camera \"perspective\"",
        "Camera \"perspective\" \"float lensradius\" 0.1",
        "Camera \"orthographic\"",
        "Camera \"spherical\"",
        "Camera \"realistic\" \"string lensfile\" \"lens.dat\" \"float aperturediameter\" 10",
    ] {
        let mut rep = Reporter::silent();
        let c = create(&entity(text), &f, m, Some(&dir), &mut rep).unwrap();
        let s = sample(15.0, 10.0);
        assert_eq!(ray(&c, s).medium, m, "{text}");
        assert_eq!(
            c.generate_ray_differential(s, &lambda())
                .unwrap()
                .ray
                .ray
                .medium,
            m,
            "{text}"
        );
    }
}

#[test]
fn creation_messages() {
    let f = film(30, 20);
    let (r, _) = try_make("Camera \"fisheye\"", &f, None);
    let e = r.unwrap_err();
    let loc = entity("Camera \"fisheye\"").loc.unwrap();
    assert_eq!((loc.line, &*loc.file), (1, "<stdin>"));
    assert_eq!(
        e.to_string(),
        format!("{loc}: fisheye: camera type unknown.")
    );
    let (r, _) = try_make("Camera \"spherical\" \"string mapping\" \"cube\"", &f, None);
    assert_eq!(
        r.unwrap_err().message,
        "cube: unknown mapping for spherical camera. (Must be \"equalarea\" or \"equirectangular\".)"
    );
    // Unused parameters are errors at their location.
    let (r, _) = try_make("Camera \"perspective\"\n  \"float fvo\" 30", &f, None);
    let e = r.unwrap_err();
    assert_eq!(e.message, "\"fvo\": unused parameter.");
    assert!(e.to_string().starts_with("<stdin>:2:"), "{e}");
    // A screen window of three values is a non-fatal error.
    let (r, rep) = try_make(
        "Camera \"orthographic\" \"float screenwindow\" [1 2 3]",
        &f,
        None,
    );
    assert!(r.is_ok());
    assert!(rep
        .errors()
        .any(|d| d.message == "\"screenwindow\" should have four values"));
    // Fullscreen ignores it with a warning.
    let opts = PbrtOptions {
        fullscreen: true,
        ..PbrtOptions::default()
    };
    let mut rep = Reporter::silent();
    let c = create(
        &entity("Camera \"orthographic\" \"float screenwindow\" [-1 1 -1 1]"),
        &f.with_options(&opts),
        MediumRef::NONE,
        None,
        &mut rep,
    )
    .unwrap();
    assert!(rep
        .warnings()
        .any(|d| d.message == "\"screenwindow\" is ignored in fullscreen mode"));
    assert!(close(
        ray(&c, sample(0.0, 0.0)).o,
        Vec3::new(-1.5, 1.0, 0.0),
        1e-6
    ));
    // A camera transform that scales draws pbrt-v4's warning.
    let (_, rep) = make_in("Scale 2 2 2\nCamera \"perspective\"", &f, None);
    assert!(rep
        .warnings()
        .any(|d| d.message.starts_with("Scaling detected")));
    // The spherical camera reads, and so accepts, the projective parameters.
    assert!(try_make(
        "Camera \"spherical\" \"float lensradius\" 1 \"float frameaspectratio\" 2",
        &f,
        None
    )
    .0
    .is_ok());
}

#[test]
fn rendering_space_changes_nothing_in_world() {
    // The same camera in each rendering space gives the same world-space ray.
    let f = film(40, 30);
    let mut world_rays = Vec::new();
    for space in [
        RenderingCoordinateSystem::Camera,
        RenderingCoordinateSystem::CameraWorld,
        RenderingCoordinateSystem::World,
    ] {
        let opts = PbrtOptions {
            rendering_space: space,
            ..PbrtOptions::default()
        };
        let e = entity_with(
            "LookAt 3 1 -2  0 0 5  0 1 0\nCamera \"perspective\" \"float fov\" 70",
            opts,
        );
        let mut rep = Reporter::silent();
        let c = create(&e, &f, MediumRef::NONE, None, &mut rep).unwrap();
        let r = ray(&c, sample(7.0, 22.0));
        let w = c.camera_transform().world_from_render();
        world_rays.push((w.apply_point(r.o), w.apply_vector(r.d)));
    }
    for (o, d) in &world_rays[1..] {
        assert!(close(*o, world_rays[0].0, 1e-5) && close(*d, world_rays[0].1, 1e-5));
    }
    assert!(close(world_rays[0].0, Vec3::new(3.0, 1.0, -2.0), 1e-5));
}
