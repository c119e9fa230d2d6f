//! Light samplers (`pbrt::lightsamplers`) against independent truth:
//! - for uniform, power, BVH and exhaustive samplers over a mix of point,
//!   spot, triangle area, distant and infinite lights: `pmf` sums to 1 over
//!   the lights at a fixed reference point, every sample's probability
//!   equals `pmf` for that light, and sampling frequencies match `pmf`
//!   (Pearson's chi-square, significance 1e-4 per test);
//! - the power sampler's probabilities are the lights' relative powers
//!   (constant spectra, so the closed form is intensity / Σ intensity);
//! - the BVH sampler from very far away picks lights in proportion to
//!   their power (pbrt-v4's `PointVaryPower`: within 3 %), returns a lone
//!   spotlight exactly when it illuminates the point (`OneSpot`) and never
//!   refuses a point a lone triangle lights (`OneTri`);
//! - infinite lights get probability 1/(n_inf + 1) each;
//! - degenerate sets (no lights, thousands of coincident or collinear
//!   lights) build and sample without panicking;
//! - an unknown sampler name gives pbrt-v4's error and the BVH sampler.

mod stats;

use std::sync::Arc;

use glam::{Vec2, Vec3};
use pbrt::geometry::{Bounds3f, MediumInterface, Point3fi};
use pbrt::lights::*;
use pbrt::lightsamplers::{LightSampler, SampledLight};
use pbrt::shapes::{triangle, Shape, TriangleMesh};
use pbrt::spectrum::{ConstantSpectrum, SampledWavelengths, Spectrum};
use pbrt::util::error::Reporter;
use pbrt::util::transform::Transform;
use stats::{assert_chi_square, TestRng};

fn constant(c: f32) -> Spectrum {
    Spectrum::Constant(ConstantSpectrum::new(c))
}

fn point(p: Vec3, i: f32) -> Light {
    Light::Point(PointLight::new(
        Transform::translate(p),
        MediumInterface::default(),
        &constant(i),
        1.0,
    ))
}

fn triangle_shape(p: [Vec3; 3]) -> Shape {
    let mesh = TriangleMesh::new(
        &Transform::IDENTITY,
        false,
        vec![0, 1, 2],
        p.to_vec(),
        vec![],
        vec![],
        vec![],
        vec![],
    );
    triangle::triangles(&Arc::new(mesh)).remove(0)
}

fn tri_light(p: [Vec3; 3], l: f32) -> Light {
    let mut rep = Reporter::silent();
    Light::DiffuseArea(
        DiffuseAreaLight::new(
            &Transform::IDENTITY,
            None,
            &constant(l),
            1.0,
            triangle_shape(p),
            None,
            None,
            false,
            &mut rep,
        )
        .unwrap(),
    )
}

fn rvec(rng: &mut TestRng, lo: f64, hi: f64) -> Vec3 {
    Vec3::new(
        rng.range(lo, hi) as f32,
        rng.range(lo, hi) as f32,
        rng.range(lo, hi) as f32,
    )
}

/// 20 triangle emitters and 20 point lights in the unit cube (pbrt-v4's
/// `randomLights`), two spotlights, a distant light and two uniform
/// infinite lights, preprocessed with the cube's bounds.
fn mixed_lights() -> Vec<Light> {
    let mut rng = TestRng::new(6502);
    let mut lights = Vec::new();
    for _ in 0..20 {
        let p = [
            rvec(&mut rng, 0.0, 1.0),
            rvec(&mut rng, 0.0, 1.0),
            rvec(&mut rng, 0.0, 1.0),
        ];
        lights.push(tri_light(p, rng.range(0.1, 1.0) as f32));
        lights.push(point(rvec(&mut rng, 0.0, 1.0), rng.range(0.1, 1.0) as f32));
    }
    let spot = |from: Vec3, to: Vec3| {
        let f = pbrt::geometry::Frame::from_z((to - from).normalize());
        let m = pbrt::util::transform::Matrix4::new([
            [f.x.x, f.y.x, f.z.x, from.x],
            [f.x.y, f.y.y, f.z.y, from.y],
            [f.x.z, f.y.z, f.z.z, from.z],
            [0.0, 0.0, 0.0, 1.0],
        ]);
        Light::Spot(SpotLight::new(
            Transform::from_matrix(m),
            MediumInterface::default(),
            &constant(2.0),
            1.0,
            30.0,
            25.0,
        ))
    };
    lights.push(spot(Vec3::new(0.5, 0.5, 2.0), Vec3::new(0.5, 0.5, 0.0)));
    lights.push(spot(Vec3::new(-1.0, 0.2, 0.3), Vec3::new(1.0, 0.2, 0.3)));
    lights.push(Light::Distant(DistantLight::new(
        Transform::IDENTITY,
        &constant(0.5),
        1.0,
    )));
    lights.push(Light::UniformInfinite(UniformInfiniteLight::new(
        Transform::IDENTITY,
        &constant(0.2),
        1.0,
    )));
    lights.push(Light::UniformInfinite(UniformInfiniteLight::new(
        Transform::IDENTITY,
        &constant(0.1),
        1.0,
    )));
    let b = Bounds3f::new(Vec3::ZERO, Vec3::ONE);
    for l in &mut lights {
        l.preprocess(&b);
    }
    lights
}

fn sampler(name: &str, lights: &[Light]) -> LightSampler {
    let mut rep = Reporter::silent();
    let s = LightSampler::create(name, lights, None, &mut rep).unwrap();
    assert_eq!(rep.errors().count(), 0);
    s
}

fn contexts(rng: &mut TestRng) -> Vec<LightSampleContext> {
    let mut v = Vec::new();
    for k in 0..6 {
        let p = rvec(rng, -2.0, 3.0);
        // Half with a surface normal, half in a medium.
        let n = if k % 2 == 0 {
            pbrt::util::sampling::sample_uniform_sphere(Vec2::new(rng.f32(), rng.f32()))
        } else {
            Vec3::ZERO
        };
        v.push(LightSampleContext::new(Point3fi::exact(p), n, n));
    }
    v
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-30)
}

/// Samples `n` times at `ctx` with stratified u; checks each probability
/// against `pmf` and returns the counts per light.
fn histogram(
    s: &LightSampler,
    ctx: &LightSampleContext,
    n_lights: usize,
    n: usize,
) -> (Vec<f64>, usize) {
    let mut counts = vec![0.0; n_lights];
    let mut none = 0;
    for i in 0..n {
        let u = (i as f32 + 0.5) / n as f32;
        match s.sample(ctx, u) {
            Some(SampledLight { light, p }) => {
                assert!(p > 0.0);
                let pmf = s.pmf(ctx, light);
                assert!(
                    rel(p as f64, pmf as f64) < 1e-5,
                    "sample p {p} vs pmf {pmf}"
                );
                counts[light as usize] += 1.0;
            }
            None => none += 1,
        }
    }
    (counts, none)
}

#[test]
fn every_sampler_pmf_sums_to_one_and_matches_frequencies() {
    let lights = mixed_lights();
    let n_lights = lights.len();
    let mut rng = TestRng::new(17);
    let ctxs = contexts(&mut rng);
    for name in ["uniform", "power", "bvh", "exhaustive"] {
        let s = sampler(name, &lights);
        for (k, ctx) in ctxs.iter().enumerate() {
            let pmfs: Vec<f64> = (0..n_lights).map(|i| s.pmf(ctx, i as u32) as f64).collect();
            let sum: f64 = pmfs.iter().sum();
            // The BVH may refuse a point where a node's conservative bound
            // is positive but both children's are zero (pbrt-v4 does the
            // same): then Σ pmf is the probability of returning a light.
            let p_none = 1.0 - sum;
            if name == "bvh" {
                assert!(
                    (-1e-5..0.01).contains(&p_none),
                    "{name} ctx {k}: Σ pmf = {sum}"
                );
            } else {
                assert!(p_none.abs() < 1e-5, "{name} ctx {k}: Σ pmf = {sum}");
            }
            // Random u for the chi-square (stratified u would pass trivially),
            // with a bin for "no light".
            let n = 100_000;
            let mut counts = vec![0.0; n_lights + 1];
            for _ in 0..n {
                match s.sample(ctx, rng.f32()) {
                    Some(sl) => {
                        assert!(
                            rel(sl.p as f64, pmfs[sl.light as usize]) < 1e-5,
                            "{name}: p vs pmf"
                        );
                        counts[sl.light as usize] += 1.0;
                    }
                    None => counts[n_lights] += 1.0,
                }
            }
            let mut exp: Vec<f64> = pmfs.iter().map(|p| p * n as f64).collect();
            exp.push(p_none.max(0.0) * n as f64);
            assert_chi_square(&format!("{name} ctx {k}"), &counts, &exp);
            // Stratified u: every probability still equals pmf.
            let m = 4096;
            let (_, none) = histogram(&s, ctx, n_lights, m);
            assert!(
                (none as f64 / m as f64 - p_none).abs() < 2e-3,
                "{name} ctx {k}: {none} refused"
            );
        }
        // Without a context: uniform for all but the power sampler.
        let sum: f64 = (0..n_lights).map(|i| s.pmf_no_ctx(i as u32) as f64).sum();
        assert!((sum - 1.0).abs() < 1e-5);
        let sl = s.sample_no_ctx(0.37).unwrap();
        assert!(rel(sl.p as f64, s.pmf_no_ctx(sl.light) as f64) < 1e-6);
    }
}

#[test]
fn bvh_pmf_sums_to_one_for_point_lights() {
    // pbrt-v4 BVHLightSampling.Point: point lights never refuse.
    let mut rng = TestRng::new(12);
    let lights: Vec<Light> = (0..33)
        .map(|_| point(rvec(&mut rng, -5.0, 5.0), 1.0))
        .collect();
    let s = sampler("bvh", &lights);
    let r = |rng: &mut TestRng| {
        if rng.f64() < 0.5 {
            rng.range(-15.0, -7.0)
        } else {
            rng.range(7.0, 16.0)
        }
    };
    for _ in 0..10 {
        let p = Vec3::new(r(&mut rng) as f32, r(&mut rng) as f32, r(&mut rng) as f32);
        let ctx = LightSampleContext::new(Point3fi::exact(p), Vec3::ZERO, Vec3::ZERO);
        let sum: f64 = (0..33).map(|i| s.pmf(&ctx, i as u32) as f64).sum();
        assert!((sum - 1.0).abs() < 1e-5, "Σ pmf = {sum}");
        let (counts, none) = histogram(&s, &ctx, 33, 10_000);
        assert_eq!(none, 0);
        // Σ over samples of 1/(p n) per light ≈ 1 (pbrt-v4: within 2 %).
        for (i, c) in counts.iter().enumerate() {
            let w = c / (s.pmf(&ctx, i as u32) as f64 * 10_000.0);
            assert!((0.98..1.02).contains(&w), "light {i}: {w}");
        }
    }
}

#[test]
fn infinite_lights_get_their_share() {
    let lights = mixed_lights();
    let n = lights.len() as u32;
    let ctx = LightSampleContext::new(Point3fi::exact(Vec3::splat(0.5)), Vec3::ZERO, Vec3::ZERO);
    for name in ["bvh", "exhaustive"] {
        let s = sampler(name, &lights);
        // The distant light and two infinite lights have no bounds.
        for i in n - 3..n {
            assert!(rel(s.pmf(&ctx, i) as f64, 0.25) < 1e-6, "{name}: light {i}");
        }
    }
    // Only infinite lights: each 1/n; none at all: nothing.
    let inf: Vec<Light> = lights[lights.len() - 2..].to_vec();
    let s = sampler("bvh", &inf);
    assert_eq!(s.pmf(&ctx, 0), 0.5);
    assert_eq!(s.sample(&ctx, 0.75).unwrap().light, 1);
    for name in ["uniform", "power", "bvh", "exhaustive"] {
        let s = sampler(name, &[]);
        assert!(s.sample(&ctx, 0.5).is_none() && s.sample_no_ctx(0.5).is_none());
        assert_eq!(s.pmf(&ctx, 0), 0.0);
    }
}

#[test]
fn power_sampler_follows_relative_power() {
    let mut rng = TestRng::new(3);
    let intensities: Vec<f32> = (0..30).map(|_| rng.range(0.01, 5.0) as f32).collect();
    let lights: Vec<Light> = intensities
        .iter()
        .map(|&i| point(rvec(&mut rng, -3.0, 3.0), i))
        .collect();
    let s = sampler("power", &lights);
    let total: f64 = intensities.iter().map(|&i| i as f64).sum();
    for (k, &i) in intensities.iter().enumerate() {
        assert!(rel(s.pmf_no_ctx(k as u32) as f64, i as f64 / total) < 1e-5);
    }
    // All dark: uniform.
    let dark: Vec<Light> = (0..4).map(|k| point(Vec3::splat(k as f32), 0.0)).collect();
    let s = sampler("power", &dark);
    assert!(rel(s.pmf_no_ctx(2) as f64, 0.25) < 1e-6);
    // The uniform sampler is uniform.
    let s = sampler("uniform", &lights);
    assert_eq!(s.pmf_no_ctx(5), 1.0 / 30.0);
}

#[test]
fn bvh_far_away_sampling_is_proportional_to_power() {
    // pbrt-v4 BVHLightSampling.PointVaryPower.
    let mut rng = TestRng::new(53251);
    let power: Vec<f32> = (0..82).map(|_| rng.range(0.0, 1.0) as f32).collect();
    let lights: Vec<Light> = power
        .iter()
        .map(|&p| point(rvec(&mut rng, -5.0, 5.0), p))
        .collect();
    let sum: f64 = power.iter().map(|&p| p as f64).sum();
    let s = sampler("bvh", &lights);
    let r = |rng: &mut TestRng| {
        if rng.f64() < 0.5 {
            rng.range(-15.0, -7.0)
        } else {
            rng.range(7.0, 16.0)
        }
    };
    for _ in 0..10 {
        let p = Vec3::new(r(&mut rng) as f32, r(&mut rng) as f32, r(&mut rng) as f32) * 10_000.0;
        let ctx = LightSampleContext::new(Point3fi::exact(p), Vec3::ZERO, Vec3::ZERO);
        for (k, &pw) in power.iter().enumerate() {
            let want = pw as f64 / sum;
            assert!(rel(s.pmf(&ctx, k as u32) as f64, want) < 0.03, "light {k}");
        }
    }
}

#[test]
fn bvh_one_spot_and_one_triangle() {
    // pbrt-v4 BVHLightSampling.OneSpot: total width 45°, falloff start 44°.
    let spot = Light::Spot(SpotLight::new(
        Transform::IDENTITY,
        MediumInterface::default(),
        &constant(1.0),
        1.0,
        45.0,
        44.0,
    ));
    let lights = vec![spot];
    let s = sampler("bvh", &lights);
    let lambda = SampledWavelengths::sample_uniform(0.5);
    let mut rng = TestRng::new(1);
    let mut tested = 0;
    while tested < 500 {
        let p = rvec(&mut rng, -5.0, 5.0);
        let angle = p.normalize().z.acos().to_degrees();
        if 44.75 < angle && angle < 45.25 {
            continue;
        }
        tested += 1;
        let ctx = LightSampleContext::from_interaction(&pbrt::geometry::Interaction {
            pi: Point3fi::exact(p),
            ..Default::default()
        });
        let ls = lights[0].sample_li(&ctx, Vec2::new(rng.f32(), rng.f32()), &lambda, false);
        match s.sample(&ctx, rng.f32()) {
            None => assert!(ls.is_none(), "refused a lit point at {angle}°"),
            Some(sl) => {
                assert!(
                    ls.is_some_and(|l| l.l.is_nonzero()),
                    "chose an unlit point at {angle}°"
                );
                assert_eq!((sl.light, sl.p), (0, 1.0));
            }
        }
    }

    // pbrt-v4 BVHLightSampling.OneTri: lighting points with z > 0.
    let tri = tri_light(
        [
            Vec3::new(-1.0, -1.0, 0.0),
            Vec3::new(1.0, -1.0, 0.0),
            Vec3::new(0.0, 1.0, 0.0),
        ],
        1.0,
    );
    let lights = vec![tri];
    for name in ["bvh", "exhaustive"] {
        let s = sampler(name, &lights);
        let mut rng = TestRng::new(5251);
        let mut refused = 0;
        for _ in 0..2000 {
            let p = rvec(&mut rng, -5.0, 5.0);
            let ctx = LightSampleContext::new(Point3fi::exact(p), Vec3::ZERO, Vec3::ZERO);
            let ls = lights[0].sample_li(&ctx, Vec2::new(rng.f32(), rng.f32()), &lambda, false);
            if s.sample(&ctx, rng.f32()).is_none() {
                refused += 1;
                assert!(ls.is_none(), "{name} refused a lit point {p}");
                assert_eq!(s.pmf(&ctx, 0), 0.0);
            }
        }
        // The back half of space is refused.
        assert!(refused > 600, "{name}: {refused}");
    }
}

#[test]
fn degenerate_light_sets_build_and_sample() {
    let mut rng = TestRng::new(8);
    // Coincident lights (no centroid extent), collinear lights (zero box
    // area, so every SAH cost is 0), and geometric spacing.
    let sets: Vec<Vec<Light>> = vec![
        (0..2000)
            .map(|_| point(Vec3::splat(1.0), rng.range(0.1, 1.0) as f32))
            .collect(),
        (0..3000)
            .map(|_| point(Vec3::new(rng.range(-10.0, 10.0) as f32, 0.0, 0.0), 1.0))
            .collect(),
        (0..200)
            .map(|k| point(Vec3::new(1.5f32.powi(k % 60), 0.0, k as f32 * 1e-3), 1.0))
            .collect(),
    ];
    // Lights at 1.3^k with power 1.3^k: splits peel off the farthest few,
    // so the tree is deeper than pbrt-v4's 32-bit trails allow.
    let deep: Vec<Light> = (0..100)
        .map(|k| {
            let x = 1.3f32.powi(k);
            point(Vec3::new(x, x * ((k % 5) as f32 / 10.0 + 0.1), 0.5 * x), x)
        })
        .collect();
    match sampler("bvh", &deep) {
        LightSampler::Bvh(b) => assert!(b.depth() > 32, "depth {}", b.depth()),
        _ => unreachable!(),
    }
    let sets: Vec<Vec<Light>> = sets.into_iter().chain(std::iter::once(deep)).collect();
    for (k, lights) in sets.iter().enumerate() {
        for name in ["bvh", "exhaustive"] {
            let s = sampler(name, lights);
            let ctx = LightSampleContext::new(
                Point3fi::exact(Vec3::new(0.3, 2.0, -1.0)),
                Vec3::ZERO,
                Vec3::ZERO,
            );
            let sum: f64 = (0..lights.len())
                .map(|i| s.pmf(&ctx, i as u32) as f64)
                .sum();
            assert!((sum - 1.0).abs() < 1e-3, "set {k} {name}: Σ pmf = {sum}");
            let (_, none) = histogram(&s, &ctx, lights.len(), 2000);
            assert_eq!(none, 0, "set {k} {name}");
        }
    }
}

#[test]
fn unknown_sampler_name_is_an_error_and_uses_bvh() {
    fn send_sync<T: Send + Sync>() {}
    send_sync::<Light>();
    send_sync::<LightSampler>();
    let lights = mixed_lights();
    let mut rep = Reporter::silent();
    let s = LightSampler::create("spatial", &lights, None, &mut rep).unwrap();
    assert!(matches!(s, LightSampler::Bvh(_)));
    let msgs: Vec<String> = rep.errors().map(|d| d.plain()).collect();
    assert!(
        msgs.iter()
            .any(|m| m
                .contains("Light sample distribution type \"spatial\" unknown. Using \"bvh\".")),
        "{msgs:?}"
    );
}
