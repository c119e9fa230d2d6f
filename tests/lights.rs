//! Lights (`pbrt::lights`) against independent truth:
//! - point and spot lights: irradiance `I cos θ / r²` at a receiver, the
//!   spotlight's full / smoothstep / zero regions from the closed form;
//! - `power`, `illuminance` and photometric normalisation: the emitted
//!   power (intensity integrated over the sphere, or radiance over area
//!   and hemisphere) weighted by the CIE ȳ curve over 360–830 nm equals
//!   the requested value; `Phi` equals the same integrals (pbrt-v4's
//!   `SpotLight.Power`, `GoniometricLight.Power`, `ProjectionLight.Power`);
//! - `sample_le` of spot, goniometric and projection lights: the mean of
//!   L/pdf equals `Phi` (pbrt-v4's `*.Sampling` tests);
//! - infinite lights: `pdf_li` integrates to 1 over the sphere (midpoint
//!   quadrature in θ, φ), sample densities equal `pdf_li`, sampled pixel
//!   frequencies match the pixel averages (chi-square, significance 1e-4),
//!   Monte Carlo irradiance from `sample_li` matches a quadrature of `le`;
//!   portal lights likewise over the directions through the portal;
//! - area lights: `sample_li` densities equal `pdf_li`, the estimated
//!   irradiance from a disk (π L sin²θ) and a sphere (π L (R/d)²),
//!   one- and two-sided emission, alpha masking, image emission over uv;
//! - `LightBounds` importance as pbrt-v4's `LightBounds.Basics`;
//! - creation errors with pbrt-v4's messages.

mod common;
mod stats;

use std::f64::consts::PI;
use std::path::Path;
use std::sync::Arc;

use glam::{DVec3, Vec2, Vec3};
use pbrt::color::{ColorEncoding, NamedColorSpace, RgbColorSpace};
use pbrt::geometry::{Bounds3f, MediumInterface, Point3fi, Ray};
use pbrt::image::sky::{equal_area_sphere_to_square, equal_area_square_to_sphere};
use pbrt::image::{Image, ImageMetadata, PixelFormat};
use pbrt::lights::*;
use pbrt::scene::description::{LightSceneEntity, SceneEntity};
use pbrt::scene::paramdict::ParameterDictionary;
use pbrt::scene::{FileLoc, ParsedParameter};
use pbrt::shapes::{bilinear, BilinearPatchMesh, Disk, Shape, Sphere};
use pbrt::spectrum::{cie, ConstantSpectrum, SampledSpectrum, SampledWavelengths, Spectrum};
use pbrt::textures::FloatTexture;
use pbrt::util::error::Reporter;
use pbrt::util::lowdiscrepancy::radical_inverse;
use pbrt::util::sampling::sample_uniform_sphere;
use pbrt::util::transform::{AnimatedTransform, CameraTransform, Transform};
use stats::{assert_chi_square, TestRng};

// ---------------------------------------------------------------------------
// Helpers

fn loc() -> FileLoc {
    FileLoc::new(Arc::from("lights.pbrt"), 4, 2)
}

fn floats(ty: &str, name: &str, v: &[f32]) -> ParsedParameter {
    let mut p = ParsedParameter::new(ty, name, loc());
    p.floats = v.to_vec();
    p
}

fn float(name: &str, v: f32) -> ParsedParameter {
    floats("float", name, &[v])
}

fn string(name: &str, v: &str) -> ParsedParameter {
    let mut p = ParsedParameter::new("string", name, loc());
    p.strings = vec![v.to_string()];
    p
}

fn boolean(name: &str, v: bool) -> ParsedParameter {
    let mut p = ParsedParameter::new("bool", name, loc());
    p.bools = vec![v];
    p
}

fn dict(params: Vec<ParsedParameter>) -> ParameterDictionary {
    ParameterDictionary::new(params, NamedColorSpace::Srgb).unwrap()
}

fn try_light(
    name: &str,
    params: Vec<ParsedParameter>,
    t: Transform,
) -> pbrt::scene::Result<(Light, Reporter)> {
    let entity = LightSceneEntity {
        name: name.to_string(),
        parameters: dict(params),
        loc: loc(),
        render_from_light: Arc::new(AnimatedTransform::from_static(t)),
        medium: Arc::from(""),
    };
    let mut rep = Reporter::silent();
    let l = create_light(
        &entity,
        &CameraTransform::default(),
        None,
        Default::default(),
        &mut rep,
    )?;
    Ok((l, rep))
}

fn light(name: &str, params: Vec<ParsedParameter>, t: Transform) -> Light {
    let (mut l, _) = try_light(name, params, t).unwrap();
    l.preprocess(&Bounds3f::new(Vec3::splat(-1.0), Vec3::splat(1.0)));
    l
}

fn area_light(
    params: Vec<ParsedParameter>,
    shape: Shape,
    alpha: Option<Arc<FloatTexture>>,
) -> pbrt::scene::Result<Light> {
    let entity = SceneEntity::new("diffuse", dict(params), Some(loc()));
    let mut rep = Reporter::silent();
    create_area_light(
        &entity,
        &Transform::IDENTITY,
        None,
        shape,
        alpha,
        None,
        &mut rep,
    )
}

fn disk(radius: f32, t: Transform) -> Shape {
    Shape::Disk(Arc::new(Disk::new(
        &Arc::new(t),
        false,
        0.0,
        radius,
        0.0,
        360.0,
    )))
}

fn sphere(radius: f32, t: Transform) -> Shape {
    Shape::Sphere(Arc::new(Sphere::new(
        &Arc::new(t),
        false,
        radius,
        -radius,
        radius,
        360.0,
    )))
}

/// A patch with corners p00, p10, p01, p11 (uv = the bilinear parameters).
fn patch(p: [Vec3; 4]) -> Shape {
    let m = BilinearPatchMesh::new(
        &Transform::IDENTITY,
        false,
        vec![0, 1, 2, 3],
        p.to_vec(),
        vec![],
        vec![],
        vec![],
        None,
    );
    bilinear::patches(&Arc::new(m)).remove(0)
}

fn constant(c: f32) -> Spectrum {
    Spectrum::Constant(ConstantSpectrum::new(c))
}

fn lambda_500() -> SampledWavelengths {
    SampledWavelengths::from_parts([450.0, 500.0, 550.0, 600.0], [1.0; 4])
}

/// Σ over integer λ in 360..=830 of ȳ(λ) f(λ), evaluating `f` four
/// wavelengths at a time (the photometric integral pbrt-v4 normalises by).
fn y_integral(f: impl Fn(&SampledWavelengths) -> SampledSpectrum) -> f64 {
    let ls: Vec<f32> = (360..=830).map(|l| l as f32).collect();
    let mut sum = 0.0;
    for chunk in ls.chunks(4) {
        let mut l = [chunk[0]; 4];
        l[..chunk.len()].copy_from_slice(chunk);
        let s = f(&SampledWavelengths::from_parts(l, [1.0; 4]));
        for (i, &li) in chunk.iter().enumerate() {
            sum += cie::y().eval(li) as f64 * s[i] as f64;
        }
    }
    sum
}

/// Σ ȳ over 360..=830 (the photometric integral of a unit spectrum).
fn y_sum() -> f64 {
    (360..=830).map(|l| cie::y().eval(l as f32) as f64).sum()
}

/// Midpoint quadrature of `f(ω)` over the unit sphere on a grid uniform in
/// μ = cos θ (n cells) and φ (2n cells); dω = dμ dφ, so a Lambertian
/// factor |μ| is integrated exactly when n is even.
fn sphere_quadrature(n: usize, mut f: impl FnMut(Vec3) -> f64) -> f64 {
    let mut sum = 0.0;
    for_sphere_grid(n, |w, dw| sum += f(w) * dw);
    sum
}

/// [`sphere_quadrature`] of a spectrum, per wavelength.
fn sphere_quadrature4(n: usize, mut f: impl FnMut(Vec3) -> SampledSpectrum) -> SampledSpectrum {
    let mut acc = [0.0f64; 4];
    for_sphere_grid(n, |w, dw| {
        let v = f(w);
        for (k, a) in acc.iter_mut().enumerate() {
            *a += v[k] as f64 * dw;
        }
    });
    SampledSpectrum::new(acc.map(|v| v as f32))
}

fn for_sphere_grid(n: usize, mut f: impl FnMut(Vec3, f64)) {
    let n_phi = 2 * n;
    let (dmu, dphi) = (2.0 / n as f64, 2.0 * PI / n_phi as f64);
    for i in 0..n {
        let mu = -1.0 + (i as f64 + 0.5) * dmu;
        let s = (1.0 - mu * mu).sqrt();
        for j in 0..n_phi {
            let phi = (j as f64 + 0.5) * dphi;
            f(
                DVec3::new(s * phi.cos(), s * phi.sin(), mu).as_vec3(),
                dmu * dphi,
            );
        }
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-30)
}

fn ctx_at(p: Vec3, n: Vec3) -> LightSampleContext {
    LightSampleContext::new(Point3fi::exact(p), n, n)
}

/// A fresh scratch folder for this test, removed when the guard is dropped.
fn temp_dir(tag: &str) -> common::TestDir {
    common::temp_dir(&format!("lights-{tag}"))
}

/// Writes a float RGB image (PFM) whose pixel (x, y), y from the top, is
/// `f(x, y)`.
fn write_rgb(path: &Path, w: i32, h: i32, f: impl Fn(i32, i32) -> [f32; 3]) -> Image {
    let mut im = Image::new(
        PixelFormat::Float,
        [w, h],
        &["R", "G", "B"],
        ColorEncoding::Linear,
    );
    for y in 0..h {
        for x in 0..w {
            im.set_channels([x, y], &f(x, y));
        }
    }
    pbrt::image::write(&im, &ImageMetadata::default(), path).unwrap();
    im
}

// ---------------------------------------------------------------------------
// Point and spot lights

#[test]
fn point_light_irradiance_is_inverse_square_with_cosine() {
    // A flat spectrum of 2: photometric normalisation divides by 2 Σȳ.
    let mut i = ParsedParameter::new("spectrum", "I", loc());
    i.floats = vec![360.0, 2.0, 830.0, 2.0];
    let from = Vec3::new(1.0, -2.0, 0.5);
    let l = light(
        "point",
        vec![
            i,
            float("scale", 3.0),
            floats("point3", "from", &from.to_array()),
        ],
        Transform::translate(Vec3::new(0.0, 0.0, 1.0)),
    );
    let p_light = from + Vec3::Z;
    let intensity = 3.0 * 2.0 / (2.0 * y_sum());
    let lambda = lambda_500();
    let mut rng = TestRng::new(3);
    for _ in 0..50 {
        let r = rng.range(0.1, 20.0) as f32;
        let d = sample_uniform_sphere(Vec2::new(rng.f32(), rng.f32()));
        let p = p_light + r * d;
        let n = sample_uniform_sphere(Vec2::new(rng.f32(), rng.f32()));
        let ls = l
            .sample_li(&ctx_at(p, n), Vec2::new(0.3, 0.7), &lambda, false)
            .unwrap();
        assert!((ls.wi + d).length() < 1e-5, "wi points at the light");
        assert_eq!(ls.pdf, 1.0);
        let cos = (-d).dot(n).abs() as f64;
        let e = ls.l[1] as f64 * ls.wi.dot(n).abs() as f64;
        assert!(rel(e, intensity * cos / (r as f64 * r as f64)) < 1e-4);
        assert!(ls.p_light.p().distance(p_light) < 1e-5);
    }
    assert_eq!(l.light_type(), LightType::DeltaPosition);
    assert_eq!(l.pdf_li(&ctx_at(Vec3::ZERO, Vec3::Z), Vec3::Z, false), 0.0);
}

#[test]
fn spot_light_cone_falloff_matches_closed_form() {
    let from = Vec3::new(0.5, 1.0, -2.0);
    let to = Vec3::new(2.0, -1.0, 1.0);
    let axis = (to - from).normalize();
    let l = light(
        "spot",
        vec![
            floats("point3", "from", &from.to_array()),
            floats("point3", "to", &to.to_array()),
            float("coneangle", 30.0),
            float("conedeltaangle", 10.0),
        ],
        Transform::IDENTITY,
    );
    let lambda = lambda_500();
    let (u, v) = pbrt::geometry::vecmath::coordinate_system(axis);
    let at = |theta_deg: f64, phi: f64, r: f32| {
        let t = theta_deg.to_radians();
        let d = (axis * t.cos() as f32)
            + (u * phi.cos() as f32 + v * phi.sin() as f32) * t.sin() as f32;
        let p = from + r * d;
        l.sample_li(&ctx_at(p, -d), Vec2::ZERO, &lambda, false)
            .map(|s| s.l[2] as f64 * (r * r) as f64)
    };
    let i0 = at(0.0, 0.0, 1.0).unwrap();
    let (c20, c30) = (20f64.to_radians().cos(), 30f64.to_radians().cos());
    let mut rng = TestRng::new(5);
    for _ in 0..200 {
        let theta = rng.range(0.0, 60.0);
        let phi = rng.range(0.0, 2.0 * PI);
        let r = rng.range(0.5, 5.0) as f32;
        let got = at(theta, phi, r);
        // Skip the rounding band at the cone edge.
        if (theta - 30.0).abs() < 0.01 {
            continue;
        }
        if theta < 20.0 {
            assert!(rel(got.unwrap(), i0) < 1e-4, "inside at {theta}°");
        } else if theta < 30.0 {
            let t = (theta.to_radians().cos() - c30) / (c20 - c30);
            let want = i0 * t * t * (3.0 - 2.0 * t);
            assert!(
                (got.unwrap() - want).abs() < 1e-3 * i0,
                "band at {theta}°: {got:?} vs {want}"
            );
        } else {
            assert!(got.is_none(), "outside at {theta}°");
        }
    }
}

#[test]
fn spot_power_and_sampling_match_pbrt_tests() {
    let i = constant(10.0);
    // pbrt-v4 SpotLight.Power: total width 60°, falloff start 40°.
    let spot = SpotLight::new(
        Transform::IDENTITY,
        MediumInterface::default(),
        &i,
        1.0,
        60.0,
        40.0,
    );
    let lambda = lambda_500();
    let phi = spot.phi(&lambda)[0] as f64;
    let integral = sphere_quadrature(2000, |w| spot.intensity(w, &lambda)[0] as f64);
    assert!(rel(integral, phi) < 1e-4, "{integral} vs {phi}");
    // Closed form: 2π I [(1 − cos 40°) + (cos 40° − cos 60°)/2].
    let (c40, c60) = (40f64.to_radians().cos(), 60f64.to_radians().cos());
    assert!(rel(phi, 2.0 * PI * 10.0 * ((1.0 - c40) + (c40 - c60) / 2.0)) < 1e-5);

    // pbrt-v4 SpotLight.Sampling: importance sampling is perfect.
    for (width, start) in [(50.0, 0.0), (40.0, 10.0), (60.0, 5.0), (70.0, 70.0)] {
        let s = Light::Spot(SpotLight::new(
            Transform::IDENTITY,
            MediumInterface::default(),
            &i,
            1.0,
            width,
            start,
        ));
        let phi = s.phi(&lambda)[0];
        let mut rng = TestRng::new(7);
        for _ in 0..100 {
            let u1 = Vec2::new(rng.f32(), rng.f32());
            let u2 = Vec2::new(rng.f32(), rng.f32());
            let ls = s.sample_le(u1, u2, &lambda, 0.0).unwrap();
            assert_eq!(ls.ray.o, Vec3::ZERO);
            assert_eq!(ls.pdf_pos, 1.0);
            assert!(
                (phi - ls.l[0] / ls.pdf_dir).abs() < 1e-3 * phi.max(1.0),
                "{width} {start}"
            );
            let (_, pdf_dir) = s.pdf_le(&ls.ray);
            assert!(rel(pdf_dir as f64, ls.pdf_dir as f64) < 1e-3);
        }
    }
}

/// ∫ȳ ∫ I(ω) dω of a delta-position light at `center`: Li r² at r = 2.
fn intensity_power(l: &Light, center: Vec3, n: usize) -> f64 {
    y_integral(|lambda| {
        sphere_quadrature4(n, |w| {
            l.sample_li(&ctx_at(center + 2.0 * w, -w), Vec2::ZERO, lambda, false)
                .map_or(SampledSpectrum::splat(0.0), |s| s.l * 4.0)
        })
    })
}

#[test]
fn point_and_spot_power_parameter_gives_requested_power() {
    let mut bb = ParsedParameter::new("blackbody", "I", loc());
    bb.floats = vec![3000.0];
    let p = light(
        "point",
        vec![bb.clone(), float("power", 100.0), float("scale", 7.0)],
        Transform::IDENTITY,
    );
    let power = intensity_power(&p, Vec3::ZERO, 40);
    assert!(rel(power, 7.0 * 100.0) < 1e-4, "point power {power}");

    // A spot light aimed with from/to.
    let from = Vec3::new(1.0, 0.0, 0.0);
    let s = light(
        "spot",
        vec![
            bb,
            float("power", 50.0),
            float("coneangle", 40.0),
            float("conedeltaangle", 15.0),
            floats("point3", "from", &from.to_array()),
            floats("point3", "to", &[1.0, 1.0, 1.0]),
        ],
        Transform::IDENTITY,
    );
    let power = intensity_power(&s, from, 200);
    assert!(rel(power, 50.0) < 3e-3, "spot power {power}");
}

#[test]
fn rgb_intensity_power_is_scaled_by_its_luminance() {
    // pbrt-v4 normalises RGB emission by the illuminant alone, so `power`
    // then gives power × the colour's luminance (sRGB Y row).
    let mut rgb = floats("rgb", "I", &[0.8, 0.5, 0.2]);
    rgb.color_space = Some(NamedColorSpace::Srgb);
    let p = light(
        "point",
        vec![rgb, float("power", 10.0)],
        Transform::IDENTITY,
    );
    let i = y_integral(|lambda| {
        p.sample_li(&ctx_at(Vec3::Z, -Vec3::Z), Vec2::ZERO, lambda, false)
            .unwrap()
            .l
    });
    let lum = RgbColorSpace::srgb().luminance([0.8, 0.5, 0.2]) as f64;
    assert!(
        rel(i * 4.0 * PI, 10.0 * lum) < 5e-3,
        "{} vs {}",
        i * 4.0 * PI,
        10.0 * lum
    );
}

// ---------------------------------------------------------------------------
// Goniometric and projection lights (pbrt-v4's Power and Sampling tests)

/// pbrt-v4's `MakeLightImage` pattern at pixel (x, y) of a 512×256 image.
fn light_image_value(x: i32, y: i32) -> f32 {
    if ((30..=200).contains(&x) || x > 400) && (40..=220).contains(&y) {
        (0.2 + (100.0 * x as f32 * y as f32 / (512.0 * 256.0)).sin()).max(0.0)
    } else {
        0.0
    }
}

/// Mean of L/pdf over `n` Halton `sample_le` samples, relative to Phi.
fn sample_le_phi_ratio(l: &Light, n: u64) -> f64 {
    let lambda = lambda_500();
    let mut sum = 0.0;
    for i in 0..n {
        let u1 = Vec2::new(radical_inverse(0, i), radical_inverse(1, i));
        let u2 = Vec2::new(radical_inverse(2, i), radical_inverse(3, i));
        if let Some(ls) = l.sample_le(u1, u2, &lambda, 0.0) {
            assert_eq!(ls.ray.o, Vec3::ZERO);
            assert_eq!(ls.pdf_pos, 1.0);
            sum += ls.l[0] as f64 / ls.pdf_dir as f64;
        }
    }
    sum / n as f64 / l.phi(&lambda)[0] as f64
}

#[test]
fn goniometric_phi_matches_integral_and_sampling() {
    let res = [128, 128];
    let mut im = Image::new(PixelFormat::Float, res, &["Y"], ColorEncoding::Linear);
    for y in 0..res[1] {
        for x in 0..res[0] {
            im.set_channel([x, y], 0, light_image_value(x * 4, y * 2) + 0.05);
        }
    }
    let i = constant(10.0);
    let g = GoniometricLight::new(
        Transform::IDENTITY,
        MediumInterface::default(),
        &i,
        1.0,
        im.clone(),
    )
    .unwrap();
    let lambda = lambda_500();
    let phi = g.phi(&lambda)[0] as f64;
    let integral = sphere_quadrature(1500, |w| g.intensity(w, &lambda)[0] as f64);
    assert!(rel(integral, phi) < 2e-3, "{integral} vs {phi}");
    // Intensity is the nearest pixel of the equal-area map times 10.
    let w = Vec3::from(equal_area_square_to_sphere([(5.5) / 128.0, (60.5) / 128.0]));
    assert!(
        rel(
            g.intensity(w, &lambda)[0] as f64,
            10.0 * im.get_channel_clamp([5, 60], 0) as f64
        ) < 1e-5
    );
    let ratio = sample_le_phi_ratio(&Light::Goniometric(g), 100_000);
    assert!((ratio - 1.0).abs() < 1e-2, "sampling ratio {ratio}");
}

#[test]
fn projection_phi_matches_integral_and_sampling() {
    let lambda = lambda_500();
    for res in [[128, 64], [60, 180]] {
        let mut im = Image::new(
            PixelFormat::Float,
            res,
            &["R", "G", "B"],
            ColorEncoding::Linear,
        );
        for y in 0..res[1] {
            for x in 0..res[0] {
                let v = light_image_value(x * 512 / res[0], y * 256 / res[1]);
                im.set_channels([x, y], &[v, 0.5 * v + 0.1, 0.2]);
            }
        }
        let p = ProjectionLight::new(
            Transform::IDENTITY,
            MediumInterface::default(),
            im,
            RgbColorSpace::srgb(),
            10.0,
            30.0,
        )
        .unwrap();
        let phi = p.phi(&lambda)[0] as f64;
        // The frustum (fov 30° on the short axis) lies within 45° of +z;
        // integrate over that cap.
        let (nt, np) = (1200, 1600);
        let tmax = 45f64.to_radians();
        let mut integral = 0.0;
        for i in 0..nt {
            let t = (i as f64 + 0.5) * tmax / nt as f64;
            for j in 0..np {
                let ph = (j as f64 + 0.5) * 2.0 * PI / np as f64;
                let w = DVec3::new(t.sin() * ph.cos(), t.sin() * ph.sin(), t.cos()).as_vec3();
                integral += p.intensity(w, &lambda)[0] as f64
                    * t.sin()
                    * (tmax / nt as f64)
                    * (2.0 * PI / np as f64);
            }
        }
        assert!(rel(integral, phi) < 3e-3, "{res:?}: {integral} vs {phi}");
        assert_eq!(
            p.intensity(Vec3::new(0.0, 0.8, 0.6), &lambda)[0],
            0.0,
            "outside the frustum"
        );
        let ratio = sample_le_phi_ratio(&Light::Projection(p), 100_000);
        assert!(
            (ratio - 1.0).abs() < 1e-2,
            "{res:?}: sampling ratio {ratio}"
        );
    }
}

#[test]
fn goniometric_and_projection_creation_power_and_orientation() {
    let dir = temp_dir("gonio");
    let mut bb = ParsedParameter::new("blackbody", "I", loc());
    bb.floats = vec![2700.0];

    // Goniometric: an RGB map (averaged to Y) bright around its centre,
    // which is +y in rendering space (the y and z axes are swapped).
    let n = 32;
    let gpath = dir.join("gonio.pfm");
    write_rgb(&gpath, n, n, |x, y| {
        let w = Vec3::from(equal_area_square_to_sphere([
            (x as f32 + 0.5) / n as f32,
            (y as f32 + 0.5) / n as f32,
        ]));
        let v = 0.1 + 3.0 * w.z.max(0.0).powi(4);
        [v, 0.5 * v, 1.5 * v]
    });
    let g = light(
        "goniometric",
        vec![
            bb.clone(),
            string("filename", gpath.to_str().unwrap()),
            float("power", 20.0),
        ],
        Transform::IDENTITY,
    );
    let power = intensity_power(&g, Vec3::ZERO, 100);
    assert!(rel(power, 20.0) < 3e-3, "goniometric power {power}");
    let lambda = lambda_500();
    let i_at = |l: &Light, w: Vec3| {
        l.sample_li(&ctx_at(3.0 * w, -w), Vec2::ZERO, &lambda, false)
            .map_or(0.0, |s| s.l[0] * 9.0)
    };
    assert!(
        i_at(&g, Vec3::Y) > 10.0 * i_at(&g, -Vec3::Y),
        "the map's centre is +y"
    );

    // Projection: the image's top half bright; it appears upright (+y).
    let ppath = dir.join("slide.pfm");
    write_rgb(&ppath, 48, 32, |x, y| {
        if y < 16 {
            [1.0, 0.8, 0.3 + x as f32 / 96.0]
        } else {
            [0.1, 0.1, 0.1]
        }
    });
    let p = light(
        "projection",
        vec![
            string("filename", ppath.to_str().unwrap()),
            float("power", 15.0),
            float("fov", 40.0),
        ],
        Transform::IDENTITY,
    );
    assert!(
        i_at(&p, Vec3::new(0.0, 0.2, 1.0).normalize())
            > 5.0 * i_at(&p, Vec3::new(0.0, -0.2, 1.0).normalize())
    );
    // ∫ȳ ∫ I dω over the cap holding the frustum (within 40° of +z).
    let (nt, np) = (200, 300);
    let tmax = 40f64.to_radians();
    let power = y_integral(|lambda| {
        let mut acc = SampledSpectrum::splat(0.0);
        for i in 0..nt {
            let t = (i as f64 + 0.5) * tmax / nt as f64;
            let dw = (t.sin() * (tmax / nt as f64) * (2.0 * PI / np as f64)) as f32;
            for j in 0..np {
                let ph = (j as f64 + 0.5) * 2.0 * PI / np as f64;
                let w = DVec3::new(t.sin() * ph.cos(), t.sin() * ph.sin(), t.cos()).as_vec3();
                if let Some(s) = p.sample_li(&ctx_at(2.0 * w, -w), Vec2::ZERO, lambda, false) {
                    acc += s.l * (4.0 * dw);
                }
            }
        }
        acc
    });
    // The RGB emission's luminance is the luminance vector's (±1 %).
    assert!(rel(power, 15.0) < 2e-2, "projection power {power}");
}

// ---------------------------------------------------------------------------
// Distant and infinite lights

#[test]
fn distant_light_illuminance_and_direction() {
    let mut bb = ParsedParameter::new("blackbody", "L", loc());
    bb.floats = vec![4000.0];
    let from = Vec3::new(1.0, 2.0, 3.0);
    let to = Vec3::new(-1.0, 0.5, 0.0);
    let l = light(
        "distant",
        vec![
            bb,
            float("illuminance", 7.0),
            floats("point3", "from", &from.to_array()),
            floats("point3", "to", &to.to_array()),
        ],
        Transform::IDENTITY,
    );
    let ctx = ctx_at(Vec3::new(0.3, 0.1, -0.2), Vec3::Z);
    let e = y_integral(|lambda| l.sample_li(&ctx, Vec2::ZERO, lambda, false).unwrap().l);
    assert!(rel(e, 7.0) < 1e-4, "illuminance {e}");
    let ls = l.sample_li(&ctx, Vec2::ZERO, &lambda_500(), false).unwrap();
    assert!((ls.wi - (from - to).normalize()).length() < 1e-5);
    assert_eq!(l.light_type(), LightType::DeltaDirection);
    assert!(l.bounds().is_none());
    // Outside the scene's bounding sphere (radius √3 here).
    assert!((ls.p_light.p() - ctx.p()).length() > 3.0f32.sqrt() * 1.99);
}

#[test]
fn uniform_infinite_light_pdf_and_illuminance() {
    let mut s = ParsedParameter::new("spectrum", "L", loc());
    s.floats = vec![400.0, 1.0, 700.0, 3.0];
    let l = light(
        "infinite",
        vec![s, float("illuminance", 3.0)],
        Transform::IDENTITY,
    );
    let ctx = ctx_at(Vec3::ZERO, Vec3::ZERO);
    let total = sphere_quadrature(200, |w| l.pdf_li(&ctx, w, false) as f64);
    assert!(rel(total, 1.0) < 1e-4);
    assert!(l
        .sample_li(&ctx, Vec2::new(0.2, 0.4), &lambda_500(), true)
        .is_none());
    assert_eq!(l.pdf_li(&ctx, Vec3::Z, true), 0.0);
    let ls = l
        .sample_li(&ctx, Vec2::new(0.2, 0.4), &lambda_500(), false)
        .unwrap();
    assert!(rel(ls.pdf as f64, 1.0 / (4.0 * PI)) < 1e-6);
    // Upper-hemisphere illuminance of ȳ-weighted le.
    let e = y_integral(|lambda| upper_irradiance(&l, Vec3::ZERO, lambda, 20));
    assert!(rel(e, 3.0) < 1e-4, "illuminance {e}");

    // Phi: π r² times the radiance integrated over the sphere (r = √3).
    let lambda = lambda_500();
    let quad = sphere_quadrature4(20, |w| l.le(&Ray::new(Vec3::ZERO, w), &lambda));
    let phi = l.phi(&lambda);
    for k in 0..4 {
        assert!(rel(phi[k] as f64, PI * 3.0 * quad[k] as f64) < 1e-4);
    }

    // Without L: the colour space illuminant at 1 nit.
    let d = light("infinite", vec![], Transform::IDENTITY);
    let y = y_integral(|lambda| d.le(&Ray::new(Vec3::ZERO, Vec3::X), lambda));
    assert!(rel(y, 1.0) < 1e-4);
}

/// An environment map 32×32 with smooth colour lobes and a dim floor.
fn env_value(x: i32, y: i32, n: i32) -> [f32; 3] {
    let w = Vec3::from(equal_area_square_to_sphere([
        (x as f32 + 0.5) / n as f32,
        (y as f32 + 0.5) / n as f32,
    ]));
    let d1 = Vec3::new(0.3, 0.4, 0.8).normalize();
    let d2 = Vec3::new(-0.7, 0.1, -0.2).normalize();
    [
        0.05 + 4.0 * w.dot(d1).max(0.0).powi(6),
        0.1 + 2.0 * w.dot(d2).max(0.0).powi(2),
        0.2 + 0.1 * w.z.abs(),
    ]
}

#[test]
fn image_infinite_light_sampling_matches_densities() {
    let dir = temp_dir("env");
    let n = 32;
    let path = dir.join("env.pfm");
    let im = write_rgb(&path, n, n, |x, y| env_value(x, y, n));
    let rot = Transform::rotate(35.0, Vec3::new(1.0, 2.0, 0.5));
    let l = light(
        "infinite",
        vec![string("filename", path.to_str().unwrap())],
        rot,
    );
    let ctx = ctx_at(Vec3::new(0.1, 0.2, 0.3), Vec3::ZERO);
    let lambda = lambda_500();
    let avg = |x: i32, y: i32| {
        im.get_channels([x, y], pbrt::image::WrapMode::Clamp.into())
            .average() as f64
    };
    let mean: f64 = (0..n * n).map(|i| avg(i % n, i / n)).sum::<f64>() / (n * n) as f64;

    for allow in [false, true] {
        let total = sphere_quadrature(600, |w| l.pdf_li(&ctx, w, allow) as f64);
        assert!(rel(total, 1.0) < 2e-3, "allow {allow}: ∫pdf = {total}");

        // Pixel frequencies against the pixel averages (compensated: minus
        // the mean, clamped).
        let weight = |x: i32, y: i32| {
            if allow {
                (avg(x, y) - mean).max(0.0)
            } else {
                avg(x, y)
            }
        };
        let wsum: f64 = (0..n * n).map(|i| weight(i % n, i / n)).sum();
        let samples = 200_000;
        let mut obs = vec![0.0; (n * n) as usize];
        let mut rng = TestRng::new(if allow { 2 } else { 1 });
        let mut mismatched = 0;
        for _ in 0..samples {
            let ls = l
                .sample_li(&ctx, Vec2::new(rng.f32(), rng.f32()), &lambda, allow)
                .unwrap();
            let wl = rot.apply_inverse_vector(ls.wi).normalize();
            let uv = equal_area_sphere_to_square(wl.to_array());
            let (px, py) = (
                ((uv[0] * n as f32) as i32).min(n - 1),
                ((uv[1] * n as f32) as i32).min(n - 1),
            );
            obs[(py * n + px) as usize] += 1.0;
            let pdf = l.pdf_li(&ctx, ls.wi, allow);
            if rel(pdf as f64, ls.pdf as f64) > 1e-3 {
                // The direction mapped back into a neighbouring pixel.
                mismatched += 1;
            } else if rng.f32() < 0.02 {
                // le along wi is the sample's radiance.
                let le = l.le(&Ray::new(ctx.p(), ls.wi), &lambda);
                assert!(rel(le[0] as f64, ls.l[0] as f64) < 1e-3);
            }
        }
        assert!(
            mismatched < samples / 10_000,
            "allow {allow}: {mismatched} pdf mismatches"
        );
        let exp: Vec<f64> = (0..n * n)
            .map(|i| weight(i % n, i / n) / wsum * samples as f64)
            .collect();
        assert_chi_square(&format!("image light pixels (allow {allow})"), &obs, &exp);
    }

    // Irradiance at a few normals: Monte Carlo with sample_li against a
    // quadrature of le.
    for nrm in [Vec3::Z, Vec3::new(1.0, -1.0, 0.5).normalize(), -Vec3::X] {
        let quad = sphere_quadrature(700, |w| {
            let c = w.dot(nrm);
            if c > 0.0 {
                l.le(&Ray::new(ctx.p(), w), &lambda)[1] as f64 * c as f64
            } else {
                0.0
            }
        });
        let m = 100_000;
        let mut est = 0.0;
        for i in 0..m {
            let u = Vec2::new(radical_inverse(0, i), radical_inverse(1, i));
            let ls = l.sample_li(&ctx, u, &lambda, false).unwrap();
            est += ls.l[1] as f64 * ls.wi.dot(nrm).max(0.0) as f64 / ls.pdf as f64;
        }
        est /= m as f64;
        assert!(
            rel(est, quad) < 1e-2,
            "normal {nrm}: MC {est} vs quadrature {quad}"
        );
    }
}

/// ∫ le(ω) max(0, ω_z) dω at `p` per wavelength.
fn upper_irradiance(l: &Light, p: Vec3, lambda: &SampledWavelengths, n: usize) -> SampledSpectrum {
    sphere_quadrature4(n, |w| {
        if w.z > 0.0 {
            l.le(&Ray::new(p, w), lambda) * w.z
        } else {
            SampledSpectrum::splat(0.0)
        }
    })
}

#[test]
fn image_infinite_illuminance_follows_pbrt_v4() {
    let dir = temp_dir("illum");
    let n = 64;
    let path = dir.join("env.pfm");
    write_rgb(&path, n, n, |x, y| env_value(x, y, n));
    let l = light(
        "infinite",
        vec![
            string("filename", path.to_str().unwrap()),
            float("illuminance", 5.0),
        ],
        Transform::IDENTITY,
    );
    let e = y_integral(|lambda| upper_irradiance(&l, Vec3::ZERO, lambda, 160));
    // pbrt-v4 counts 2π/N per pixel where the equal-area solid angle is
    // 4π/N: the result is twice the requested illuminance.
    assert!(rel(e, 2.0 * 5.0) < 1.5e-2, "illuminance {e}");
    // Phi: π r² times the radiance integrated over the sphere (r = √3).
    let lambda = lambda_500();
    let quad = sphere_quadrature4(600, |w| l.le(&Ray::new(Vec3::ZERO, w), &lambda));
    let phi = l.phi(&lambda);
    for k in 0..4 {
        assert!(
            rel(phi[k] as f64, PI * 3.0 * quad[k] as f64) < 5e-3,
            "Phi {phi:?} vs {quad:?}"
        );
    }
}

#[test]
fn portal_light_samples_through_the_portal() {
    let dir = temp_dir("portal");
    let n = 16;
    let path = dir.join("env.pfm");
    write_rgb(&path, n, n, |x, y| env_value(x * 2, y * 2, 32));
    // A 2×2 window at z = 2 facing +z.
    let portal = [
        -1.0, -1.0, 2.0, -1.0, 1.0, 2.0, 1.0, 1.0, 2.0, 1.0, -1.0, 2.0,
    ];
    let l = light(
        "infinite",
        vec![
            string("filename", path.to_str().unwrap()),
            floats("point3", "portal", &portal),
        ],
        Transform::IDENTITY,
    );
    let lambda = lambda_500();
    let through = |p: Vec3, w: Vec3| {
        if w.z <= 0.0 {
            return false;
        }
        let t = (2.0 - p.z) / w.z;
        let q = p + t * w;
        q.x.abs() <= 1.0 && q.y.abs() <= 1.0
    };
    for p in [Vec3::new(0.2, -0.3, 0.0), Vec3::new(-1.5, 0.5, -1.0)] {
        let ctx = ctx_at(p, Vec3::ZERO);
        let total = sphere_quadrature(1000, |w| l.pdf_li(&ctx, w, false) as f64);
        assert!(rel(total, 1.0) < 1e-2, "∫pdf = {total} from {p}");
        let mut rng = TestRng::new(9);
        let mut mismatched = 0;
        let m = 20_000;
        for _ in 0..m {
            let ls = l
                .sample_li(&ctx, Vec2::new(rng.f32(), rng.f32()), &lambda, false)
                .unwrap();
            assert!(
                through(p, ls.wi * 1.0001) || through(p, ls.wi),
                "sample misses the portal"
            );
            if rel(l.pdf_li(&ctx, ls.wi, false) as f64, ls.pdf as f64) > 1e-2 {
                mismatched += 1;
            }
        }
        assert!(mismatched < m / 1000, "{mismatched} pdf mismatches");
        // le is zero outside the portal.
        assert!(!l
            .le(&Ray::new(p, Vec3::new(0.0, 1.0, 0.1)), &lambda)
            .is_nonzero());
        assert!(!l.le(&Ray::new(p, -Vec3::Z), &lambda).is_nonzero());

        // Irradiance on a surface facing up: MC against a quadrature of le.
        let quad = sphere_quadrature(1000, |w| {
            if w.z > 0.0 {
                l.le(&Ray::new(p, w), &lambda)[0] as f64 * w.z as f64
            } else {
                0.0
            }
        });
        let mut est = 0.0;
        let m = 50_000;
        for i in 0..m {
            let u = Vec2::new(radical_inverse(0, i), radical_inverse(1, i));
            let ls = l.sample_li(&ctx, u, &lambda, false).unwrap();
            est += ls.l[0] as f64 * ls.wi.z.max(0.0) as f64 / ls.pdf as f64;
        }
        est /= m as f64;
        assert!(
            rel(est, quad) < 2e-2,
            "from {p}: MC {est} vs quadrature {quad}"
        );
    }

    // With a constant map the portal shows the same radiance as the plain
    // image light.
    let cpath = dir.join("const.pfm");
    write_rgb(&cpath, 8, 8, |_, _| [0.4, 0.7, 0.2]);
    let lp = light(
        "infinite",
        vec![
            string("filename", cpath.to_str().unwrap()),
            floats("point3", "portal", &portal),
        ],
        Transform::IDENTITY,
    );
    let li = light(
        "infinite",
        vec![string("filename", cpath.to_str().unwrap())],
        Transform::IDENTITY,
    );
    let ray = Ray::new(Vec3::ZERO, Vec3::new(0.1, 0.2, 1.0));
    let (a, b) = (lp.le(&ray, &lambda), li.le(&ray, &lambda));
    for k in 0..4 {
        assert!(rel(a[k] as f64, b[k] as f64) < 1e-4);
    }
}

// ---------------------------------------------------------------------------
// Area lights

#[test]
fn disk_and_sphere_area_light_irradiance_matches_closed_forms() {
    let mut rep = Reporter::silent();
    let lc = constant(3.0);
    let mk = |shape: Shape, two_sided: bool, rep: &mut Reporter| {
        Light::DiffuseArea(
            DiffuseAreaLight::new(
                &Transform::IDENTITY,
                None,
                &lc,
                1.0,
                shape,
                None,
                None,
                two_sided,
                rep,
            )
            .unwrap(),
        )
    };
    let lambda = lambda_500();
    let estimate = |l: &Light, ctx: &LightSampleContext, n: Vec3| {
        let m = 64;
        let mut sum = 0.0;
        let mut none = 0;
        for i in 0..m {
            for j in 0..m {
                let u = Vec2::new((i as f32 + 0.5) / m as f32, (j as f32 + 0.5) / m as f32);
                match l.sample_li(ctx, u, &lambda, false) {
                    Some(ls) => {
                        let pdf = l.pdf_li(ctx, ls.wi, false);
                        assert!(
                            rel(pdf as f64, ls.pdf as f64) < 2e-3,
                            "pdf {pdf} vs {}",
                            ls.pdf
                        );
                        sum += ls.l[0] as f64 * ls.wi.dot(n).abs() as f64 / ls.pdf as f64;
                    }
                    None => none += 1,
                }
            }
        }
        (sum / (m * m) as f64, none)
    };

    // Disk of radius 1 at z = 0 emitting towards +z, seen from its axis.
    let (r, h) = (1.0f64, 1.7f64);
    let one = mk(disk(r as f32, Transform::IDENTITY), false, &mut rep);
    let ctx = ctx_at(Vec3::new(0.0, 0.0, h as f32), -Vec3::Z);
    let (e, _) = estimate(&one, &ctx, -Vec3::Z);
    let want = PI * 3.0 * r * r / (r * r + h * h);
    assert!(rel(e, want) < 5e-3, "disk: {e} vs {want}");
    // From behind, one-sided emits nothing; two-sided the same.
    let below = ctx_at(Vec3::new(0.0, 0.0, -h as f32), Vec3::Z);
    let (e_back, none) = estimate(&one, &below, Vec3::Z);
    assert_eq!((e_back, none), (0.0, 64 * 64));
    let two = mk(disk(r as f32, Transform::IDENTITY), true, &mut rep);
    let (e2, _) = estimate(&two, &below, Vec3::Z);
    assert!(rel(e2, want) < 5e-3, "two-sided disk: {e2} vs {want}");

    // Sphere of radius 0.5 seen from distance 2: E = π L (R/d)².
    let s = mk(
        sphere(0.5, Transform::translate(Vec3::new(1.0, 1.0, 1.0))),
        false,
        &mut rep,
    );
    let dirn = Vec3::new(1.0, -2.0, 2.0).normalize();
    let ctx = ctx_at(Vec3::ONE + 2.0 * dirn, -dirn);
    let (e, _) = estimate(&s, &ctx, -dirn);
    let want = PI * 3.0 * 0.25 / 4.0;
    assert!(rel(e, want) < 5e-3, "sphere: {e} vs {want}");
}

#[test]
fn area_light_power_parameter_gives_requested_power() {
    let mut bb = ParsedParameter::new("blackbody", "L", loc());
    bb.floats = vec![5000.0];
    for two_sided in [false, true] {
        let shape = disk(1.5, Transform::translate(Vec3::new(0.0, 1.0, 0.0)));
        let l = area_light(
            vec![
                bb.clone(),
                float("power", 30.0),
                boolean("twosided", two_sided),
            ],
            shape.clone(),
            None,
        )
        .unwrap();
        let p = emitted_power(&l, &shape);
        assert!(rel(p, 30.0) < 2e-3, "two-sided {two_sided}: power {p}");
        let phi = y_integral(|lambda| l.phi(lambda));
        assert!(
            rel(phi, p) < 2e-3,
            "two-sided {two_sided}: Phi {phi} vs {p}"
        );
    }

    // Image emission: power through the image's mean luminance.
    let dir = temp_dir("arealight");
    let path = dir.join("emit.pfm");
    write_rgb(&path, 4, 3, |x, y| {
        [0.2 + x as f32 * 0.3, 0.1 + y as f32 * 0.2, 0.5]
    });
    let shape = patch([
        Vec3::ZERO,
        Vec3::new(2.0, 0.0, 0.0),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(2.0, 1.0, 0.0),
    ]);
    let l = area_light(
        vec![
            string("filename", path.to_str().unwrap()),
            float("power", 12.0),
        ],
        shape.clone(),
        None,
    )
    .unwrap();
    let p = emitted_power(&l, &shape);
    assert!(rel(p, 12.0) < 1.5e-2, "image power {p}");
    let phi = y_integral(|lambda| l.phi(lambda));
    assert!(rel(phi, p) < 1e-2, "image Phi {phi} vs {p}");
}

/// ∫ȳ ∫_A ∫_Ω L |cos θ| dω dA, with area points from stratified shape
/// samples and a quadrature over all directions (exact for the cosine).
fn emitted_power(l: &Light, shape: &Shape) -> f64 {
    let m = 24;
    y_integral(|lambda| {
        let mut acc = SampledSpectrum::splat(0.0);
        for i in 0..m {
            for j in 0..m {
                let u = Vec2::new((i as f32 + 0.5) / m as f32, (j as f32 + 0.5) / m as f32);
                let ss = shape.sample(u).unwrap();
                let it = ss.intr;
                let q = sphere_quadrature4(8, |w| {
                    l.l(it.p(), it.n, it.uv, w, lambda) * w.dot(it.n).abs()
                });
                acc += q / ss.pdf;
            }
        }
        acc / (m * m) as f32
    })
}

#[test]
fn area_light_alpha_and_image_emission() {
    let mut rep = Reporter::silent();
    let lc = constant(1.0);
    let half = Some(Arc::new(FloatTexture::Constant(0.5)));
    let l = DiffuseAreaLight::new(
        &Transform::IDENTITY,
        None,
        &lc,
        1.0,
        disk(1.0, Transform::IDENTITY),
        half,
        None,
        false,
        &mut rep,
    )
    .unwrap();
    let ctx = ctx_at(Vec3::new(0.0, 0.0, 1.0), -Vec3::Z);
    let lambda = lambda_500();
    let mut rng = TestRng::new(4);
    let m = 20_000;
    let masked = (0..m)
        .filter(|_| {
            l.sample_li(&ctx, Vec2::new(rng.f32(), rng.f32()), &lambda, false)
                .is_none()
        })
        .count();
    let frac = masked as f64 / m as f64;
    assert!((frac - 0.5).abs() < 0.02, "masked fraction {frac}");
    assert_eq!(l.light_type(), LightType::Area);
    // Alpha 0: invisible to rays, so a delta light that always emits.
    let zero = Some(Arc::new(FloatTexture::Constant(0.0)));
    let l0 = DiffuseAreaLight::new(
        &Transform::IDENTITY,
        None,
        &lc,
        1.0,
        disk(1.0, Transform::IDENTITY),
        zero,
        None,
        false,
        &mut rep,
    )
    .unwrap();
    assert_eq!(l0.light_type(), LightType::DeltaPosition);
    assert!(l0
        .sample_li(&ctx, Vec2::new(0.3, 0.3), &lambda, false)
        .is_some());

    // Image emission: grey pixels scale the spectrum; row 0 is v = 1.
    let mut im = Image::new(
        PixelFormat::Float,
        [2, 2],
        &["R", "G", "B"],
        ColorEncoding::Linear,
    );
    for (i, v) in [1.0f32, 2.0, 3.0, 4.0].iter().enumerate() {
        im.set_channels([i as i32 % 2, i as i32 / 2], &[*v; 3]);
    }
    let shape = patch([Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::new(1.0, 1.0, 0.0)]);
    let li = DiffuseAreaLight::new(
        &Transform::IDENTITY,
        None,
        &lc,
        1.0,
        shape,
        None,
        Some((im, RgbColorSpace::srgb())),
        false,
        &mut rep,
    )
    .unwrap();
    let n = Vec3::Z;
    let w = Vec3::new(0.0, 0.3, 1.0).normalize();
    let at = |u: f32, v: f32| li.l(Vec3::new(u, v, 0.0), n, Vec2::new(u, v), w, &lambda)[1];
    let top_left = at(0.25, 0.75);
    assert!(top_left > 0.0);
    assert!(rel(at(0.75, 0.75) as f64, 2.0 * top_left as f64) < 1e-4);
    assert!(rel(at(0.25, 0.25) as f64, 3.0 * top_left as f64) < 1e-4);
    assert!(rel(at(0.75, 0.25) as f64, 4.0 * top_left as f64) < 1e-4);
    assert!(
        !li.l(Vec3::ZERO, n, Vec2::new(0.25, 0.75), -w, &lambda)
            .is_nonzero(),
        "one-sided"
    );
}

// ---------------------------------------------------------------------------
// Light bounds

#[test]
fn light_bounds_importance_basics() {
    // pbrt-v4 LightBounds.Basics.
    let b = LightBounds::new(
        Bounds3f::new(Vec3::ZERO, Vec3::new(0.1, 0.1, 0.01)),
        Vec3::Z,
        1.0,
        1.0,
        (std::f32::consts::PI / 2.0).cos(),
        false,
    );
    assert!(b.importance(Vec3::new(1.0, 1.0, 1.0), Vec3::ZERO) > 0.0);
    assert_eq!(b.importance(Vec3::new(1.0, 1.0, -1.0), Vec3::ZERO), 0.0);
    let high = b.importance(Vec3::new(1.0, 1.0, 1.0), Vec3::ZERO);
    let low = b.importance(Vec3::new(1.0, 1.0, 0.02), Vec3::ZERO);
    assert!(low / high < 0.2);
    // Two-sided: the back is as important as the front.
    let t = LightBounds {
        two_sided: true,
        ..b
    };
    let (f, k) = (
        t.importance(Vec3::new(0.5, 0.2, 2.0), Vec3::ZERO),
        t.importance(Vec3::new(0.5, 0.2, -2.0 + 0.01), Vec3::ZERO),
    );
    assert!(rel(f as f64, k as f64) < 1e-2);
    // A point light's bound falls off as 1/d².
    let p = LightBounds::new(
        Bounds3f::from_point(Vec3::ZERO),
        Vec3::Z,
        2.0,
        -1.0,
        0.0,
        false,
    );
    let (i1, i2) = (
        p.importance(Vec3::new(0.0, 3.0, 0.0), Vec3::ZERO),
        p.importance(Vec3::new(0.0, 6.0, 0.0), Vec3::ZERO),
    );
    assert!(rel(i1 as f64, 4.0 * i2 as f64) < 1e-5 && rel(i1 as f64, 2.0 / 9.0) < 1e-5);
}

// ---------------------------------------------------------------------------
// Creation errors

#[test]
fn creation_errors_follow_pbrt_v4() {
    let err = |r: pbrt::scene::Result<(Light, Reporter)>| match r {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    };
    assert!(err(try_light("nolight", vec![], Transform::IDENTITY))
        .contains("nolight: light type unknown."));
    assert!(err(try_light(
        "point",
        vec![float("radius", 1.0)],
        Transform::IDENTITY
    ))
    .contains("radius"));
    assert!(err(try_light("projection", vec![], Transform::IDENTITY))
        .contains("Must provide \"filename\""));

    let same = floats("point3", "to", &[0.0, 0.0, 0.0]);
    assert!(
        err(try_light("spot", vec![same.clone()], Transform::IDENTITY)).contains("the same point")
    );
    assert!(err(try_light("distant", vec![same], Transform::IDENTITY)).contains("the same point"));
    let e = err(try_light(
        "spot",
        vec![float("conedeltaangle", -2.0)],
        Transform::IDENTITY,
    ));
    assert!(e.contains("conedeltaangle"), "{e}");

    let dir = temp_dir("errors");
    let path = dir.join("wide.pfm");
    write_rgb(&path, 8, 4, |_, _| [1.0; 3]);
    let p = path.to_str().unwrap();
    let e = err(try_light(
        "infinite",
        vec![string("filename", p)],
        Transform::IDENTITY,
    ));
    assert!(
        e.contains("non-square") && e.starts_with("lights.pbrt:4:2"),
        "{e}"
    );
    let mut rgb = floats("rgb", "L", &[1.0, 1.0, 1.0]);
    rgb.color_space = Some(NamedColorSpace::Srgb);
    let e = err(try_light(
        "infinite",
        vec![rgb.clone(), string("filename", p)],
        Transform::IDENTITY,
    ));
    assert!(
        e.contains("Can't specify both emission \"L\" and \"filename\""),
        "{e}"
    );
    let e = area_light(
        vec![rgb, string("filename", p)],
        disk(1.0, Transform::IDENTITY),
        None,
    )
    .err()
    .unwrap()
    .to_string();
    assert!(
        e.contains("Both \"L\" and \"filename\" specified for DiffuseAreaLight."),
        "{e}"
    );
    let e = err(try_light(
        "infinite",
        vec![string(
            "filename",
            dir.join("missing.exr").to_str().unwrap(),
        )],
        Transform::IDENTITY,
    ));
    assert!(e.contains("missing.exr"), "{e}");

    let entity = SceneEntity::new("glow", dict(vec![]), Some(loc()));
    let e = create_area_light(
        &entity,
        &Transform::IDENTITY,
        None,
        disk(1.0, Transform::IDENTITY),
        None,
        None,
        &mut Reporter::silent(),
    )
    .err()
    .unwrap()
    .to_string();
    assert!(e.contains("glow: area light type unknown."), "{e}");

    // A goniometric light without an image warns and emits uniformly.
    let (g, rep) = try_light("goniometric", vec![], Transform::IDENTITY).unwrap();
    assert!(rep.warnings().any(|w| w
        .plain()
        .contains("No \"filename\" parameter provided for goniometric light.")));
    let lambda = lambda_500();
    let a = g
        .sample_li(&ctx_at(Vec3::X, -Vec3::X), Vec2::ZERO, &lambda, false)
        .unwrap()
        .l[0];
    let b = g
        .sample_li(&ctx_at(-Vec3::Z, Vec3::Z), Vec2::ZERO, &lambda, false)
        .unwrap()
        .l[0];
    assert!(a > 0.0 && rel(a as f64, b as f64) < 1e-6);
}
