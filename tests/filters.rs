//! Pixel filters (`src/filters/`): pbrt-v4's `filters_test.cpp` properties
//! and more, each against an independent truth.
//!
//! - `integral()` against midpoint quadrature of `evaluate()` on a
//!   1024² grid (pbrt-v4 checks against 256² stratified samples), for the
//!   radii pbrt-v4's test uses and non-default parameters; the default
//!   Gaussian against the published 3σ mass erf(3/√2) = 0.9973002039.
//! - Zero past the radius (pbrt-v4 `Filter.ZeroPastRadius`).
//! - `sample()`: a chi-square test of the sample histogram against
//!   `|f| / ∫|f|` integrated over each bin by quadrature; every weight has
//!   the sign of `f` where `f` is clearly non-zero and the magnitude
//!   `∫|f|`; the mean weight over the mean |weight| is `∫f / ∫|f|`.
//! - `create`: pbrt-v4's defaults (spec §3.3), its messages.

use glam::Vec2;

use pbrt::color::NamedColorSpace;
use pbrt::filters::{
    BoxFilter, Filter, GaussianFilter, LanczosSincFilter, MitchellFilter, TriangleFilter,
};
use pbrt::scene::paramdict::ParameterDictionary;
use pbrt::scene::{FileLoc, ParsedParameter};
use pbrt::util::error::Reporter;
use pbrt::util::rng::Rng;

fn loc() -> FileLoc {
    FileLoc::new("filters.pbrt".into(), 3, 7)
}

fn floats(name: &str, v: f32) -> ParsedParameter {
    let mut p = ParsedParameter::new("float", name, loc());
    p.floats.push(v);
    p
}

fn dict(params: Vec<ParsedParameter>) -> ParameterDictionary {
    ParameterDictionary::new(params, NamedColorSpace::default()).unwrap()
}

fn create(name: &str, params: Vec<ParsedParameter>) -> Result<Filter, String> {
    Filter::create(name, &dict(params), Some(&loc()), &mut Reporter::silent()).map_err(|e| e.message)
}

/// Every filter type at radius `r` with pbrt-v4's default parameters.
fn all_filters(r: Vec2) -> Vec<Filter> {
    vec![
        Filter::Box(BoxFilter::new(r)),
        Filter::Gaussian(GaussianFilter::new(r, 0.5)),
        Filter::Mitchell(MitchellFilter::new(r, 1.0 / 3.0, 1.0 / 3.0)),
        Filter::Sinc(LanczosSincFilter::new(r, 3.0)),
        Filter::Triangle(TriangleFilter::new(r)),
    ]
}

/// `∫∫ g` over `[-r, r]²` by the midpoint rule on `n × n` cells, in f64.
fn quadrature(r: Vec2, n: usize, g: impl Fn(Vec2) -> f32) -> f64 {
    let (hx, hy) = (2.0 * r.x as f64 / n as f64, 2.0 * r.y as f64 / n as f64);
    let mut sum = 0.0;
    for j in 0..n {
        let y = -r.y as f64 + (j as f64 + 0.5) * hy;
        for i in 0..n {
            let x = -r.x as f64 + (i as f64 + 0.5) * hx;
            sum += g(Vec2::new(x as f32, y as f32)) as f64;
        }
    }
    sum * hx * hy
}

fn rel_close(a: f64, b: f64, tol: f64) -> bool {
    if a.abs().max(b.abs()) < 1e-3 {
        (a - b).abs() < 1e-5
    } else {
        (a - b).abs() <= tol * a.abs().max(b.abs())
    }
}

#[test]
fn integral_matches_quadrature() {
    let radii = [Vec2::new(1.0, 1.0), Vec2::new(2.5, 1.0), Vec2::new(1.0, 2.5), Vec2::new(3.4, 2.5), Vec2::new(0.5, 1.5)];
    let mut filters: Vec<Filter> = radii.iter().flat_map(|&r| all_filters(r)).collect();
    filters.push(Filter::Gaussian(GaussianFilter::new(Vec2::new(2.0, 3.0), 1.0)));
    filters.push(Filter::Mitchell(MitchellFilter::new(Vec2::splat(2.0), 0.0, 0.5)));
    filters.push(Filter::Mitchell(MitchellFilter::new(Vec2::new(1.5, 3.0), 1.0, 0.0)));
    filters.push(Filter::Sinc(LanczosSincFilter::new(Vec2::new(4.0, 2.7), 2.0)));
    filters.push(Filter::default());
    for f in &filters {
        let q = quadrature(f.radius(), 1024, |p| f.evaluate(p));
        let i = f.integral() as f64;
        assert!(rel_close(i, q, 1e-3), "{} radius {:?}: integral {i}, quadrature {q}", f.name(), f.radius());
    }
}

#[test]
fn closed_form_integrals_of_the_defaults() {
    let make = |name: &str| create(name, vec![]).unwrap();
    // erf(3/√2): the mass of a normal distribution within 3σ.
    let erf_3_sigma = 0.997_300_203_936_739_8_f64;
    let g_at_3_sigma = (-4.5f64).exp() / (0.5 * (2.0 * std::f64::consts::PI).sqrt());
    let axis = erf_3_sigma - 3.0 * g_at_3_sigma;
    assert!((make("gaussian").integral() as f64 - axis * axis).abs() < 1e-5);
    assert_eq!(make("box").integral(), 1.0);
    assert_eq!(make("triangle").integral(), 16.0);
    // Every Mitchell–Netravali cubic integrates to 1 over [-2, 2].
    assert!((make("mitchell").integral() - 1.0).abs() < 1e-6);
}

#[test]
fn zero_past_radius() {
    for r in [Vec2::new(1.0, 1.0), Vec2::new(1.5, 0.25), Vec2::new(0.33, 5.2), Vec2::new(0.1, 0.1), Vec2::new(3.0, 3.0)] {
        for f in all_filters(r) {
            let d = 1e-3;
            for p in [
                Vec2::new(0.0, r.y + d),
                Vec2::new(r.x, r.y + d),
                Vec2::new(-r.x, r.y + d),
                Vec2::new(0.0, -r.y - d),
                Vec2::new(r.x, -r.y - d),
                Vec2::new(-r.x, -r.y - d),
                Vec2::new(r.x + d, 0.0),
                Vec2::new(r.x + d, r.y),
                Vec2::new(r.x + d, -r.y),
                Vec2::new(-r.x - d, 0.0),
                Vec2::new(-r.x - d, r.y),
                Vec2::new(-r.x - d, -r.y),
            ] {
                assert_eq!(f.evaluate(p), 0.0, "{} radius {r:?} at {p:?}", f.name());
            }
        }
    }
}

/// Wilson–Hilferty: the standard normal deviate of a chi-square value
/// `x` with `k` degrees of freedom.
fn chi2_z(x: f64, k: f64) -> f64 {
    let a = 2.0 / (9.0 * k);
    ((x / k).powf(1.0 / 3.0) - (1.0 - a)) / a.sqrt()
}

/// Chi-square test of `f.sample` against `|f|` on a `bins × bins` grid.
fn chi_square_sampling(f: &Filter, n: usize, seed: u64) {
    let bins = 16;
    let r = f.radius();
    let (bw, bh) = (2.0 * r.x / bins as f32, 2.0 * r.y / bins as f32);
    // Expected mass per bin: quadrature of |f| with 16² points per bin.
    let mut expected = vec![0.0f64; bins * bins];
    let sub = 16;
    for by in 0..bins {
        for bx in 0..bins {
            let mut s = 0.0f64;
            for j in 0..sub {
                for i in 0..sub {
                    let x = -r.x + bw * (bx as f32 + (i as f32 + 0.5) / sub as f32);
                    let y = -r.y + bh * (by as f32 + (j as f32 + 0.5) / sub as f32);
                    s += f.evaluate(Vec2::new(x, y)).abs() as f64;
                }
            }
            expected[by * bins + bx] = s;
        }
    }
    let total: f64 = expected.iter().sum();
    let mut observed = vec![0.0f64; bins * bins];
    let mut rng = Rng::with_sequence(seed);
    for _ in 0..n {
        let u = Vec2::new(rng.uniform_f32(), rng.uniform_f32());
        let s = f.sample(u);
        assert!(s.p.x.abs() <= r.x && s.p.y.abs() <= r.y, "{}: sample {:?} outside radius {r:?}", f.name(), s.p);
        let bx = (((s.p.x + r.x) / bw) as usize).min(bins - 1);
        let by = (((s.p.y + r.y) / bh) as usize).min(bins - 1);
        observed[by * bins + bx] += 1.0;
    }
    // Pool bins expecting fewer than 5 samples.
    let (mut chi2, mut dof, mut pool_e, mut pool_o) = (0.0, 0.0, 0.0, 0.0);
    for (o, e) in observed.iter().zip(&expected) {
        let e = e / total * n as f64;
        if e < 5.0 {
            pool_e += e;
            pool_o += o;
            if e == 0.0 {
                assert_eq!(*o, 0.0, "{}: samples where |f| = 0", f.name());
            }
        } else {
            chi2 += (o - e) * (o - e) / e;
            dof += 1.0;
        }
    }
    if pool_e >= 5.0 {
        chi2 += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
        dof += 1.0;
    }
    dof -= 1.0;
    let z = chi2_z(chi2, dof);
    // z = 3.7 is p ≈ 1e-4.
    assert!(z < 3.7, "{} radius {r:?}: chi2 {chi2:.1} with {dof} dof (z = {z:.2})", f.name());
}

fn sampling_filters() -> Vec<Filter> {
    let mut v = vec![
        create("box", vec![]).unwrap(),
        create("gaussian", vec![]).unwrap(),
        create("mitchell", vec![]).unwrap(),
        create("sinc", vec![]).unwrap(),
        create("triangle", vec![]).unwrap(),
    ];
    v.push(Filter::Gaussian(GaussianFilter::new(Vec2::new(2.5, 1.0), 0.8)));
    v.push(Filter::Mitchell(MitchellFilter::new(Vec2::new(1.5, 2.5), 0.0, 0.75)));
    v.push(Filter::Sinc(LanczosSincFilter::new(Vec2::new(2.0, 3.0), 2.0)));
    v.push(Filter::Triangle(TriangleFilter::new(Vec2::new(0.7, 1.9))));
    v.push(Filter::Box(BoxFilter::new(Vec2::new(1.5, 0.25))));
    v
}

#[test]
fn samples_follow_abs_f() {
    for (i, f) in sampling_filters().iter().enumerate() {
        chi_square_sampling(f, 200_000, 17 + i as u64);
    }
}

#[test]
fn weights_carry_the_sign_of_f_and_its_abs_integral() {
    for (i, f) in sampling_filters().iter().enumerate() {
        let r = f.radius();
        let abs_int = quadrature(r, 1024, |p| f.evaluate(p).abs());
        let max = (0..=64)
            .flat_map(|j| (0..=64).map(move |i| (i, j)))
            .map(|(i, j)| f.evaluate(Vec2::new(r.x * (i as f32 / 32.0 - 1.0), r.y * (j as f32 / 32.0 - 1.0))).abs() as f64)
            .fold(0.0, f64::max);
        let exact = matches!(f, Filter::Box(_) | Filter::Triangle(_));
        let mut rng = Rng::with_sequence(100 + i as u64);
        let mut negative = 0usize;
        let n = 50_000;
        for _ in 0..n {
            let s = f.sample(Vec2::new(rng.uniform_f32(), rng.uniform_f32()));
            let v = f.evaluate(s.p) as f64;
            if exact {
                assert_eq!(s.weight, 1.0, "{}", f.name());
                continue;
            }
            assert!(
                rel_close(s.weight.abs() as f64, abs_int, 5e-3),
                "{}: |weight| {} against ∫|f| {abs_int}",
                f.name(),
                s.weight
            );
            if v.abs() > 0.02 * max {
                assert_eq!(s.weight > 0.0, v > 0.0, "{}: weight {} at {:?} where f = {v}", f.name(), s.weight, s.p);
            }
            negative += usize::from(s.weight < 0.0);
        }
        // Mitchell and sinc have negative lobes; their share of samples is
        // their share of ∫|f| (binomial, 5σ).
        let neg_mass = quadrature(r, 1024, |p| f.evaluate(p).min(0.0).abs()) / abs_int;
        let sd = (neg_mass * (1.0 - neg_mass) / n as f64).sqrt();
        let frac = negative as f64 / n as f64;
        if !exact {
            assert!((frac - neg_mass).abs() <= 5.0 * sd + 2e-3, "{}: {frac} negative, expected {neg_mass}", f.name());
        }
        if matches!(f, Filter::Mitchell(_) | Filter::Sinc(_)) {
            assert!(negative > 0, "{}: no negative weights", f.name());
        }
    }
}

#[test]
fn mean_weight_over_mean_abs_weight_is_the_signed_mass_ratio() {
    // A film divides Σ w·L by Σ w, so what matters is E[w] / E[|w|] =
    // ∫f / ∫|f| (exact samplers return weight 1, the tabulated ones ±∫|f|).
    // Stratified u keeps the estimate's noise well below the tolerance.
    for f in sampling_filters() {
        let m = 400;
        let mut rng = Rng::with_sequence(7);
        let (mut sum, mut sum_abs) = (0.0f64, 0.0f64);
        for j in 0..m {
            for i in 0..m {
                let u = Vec2::new((i as f32 + rng.uniform_f32()) / m as f32, (j as f32 + rng.uniform_f32()) / m as f32);
                let w = f.sample(u.min(Vec2::splat(0.99999994))).weight as f64;
                sum += w;
                sum_abs += w.abs();
            }
        }
        let q = quadrature(f.radius(), 1024, |p| f.evaluate(p));
        let q_abs = quadrature(f.radius(), 1024, |p| f.evaluate(p).abs());
        assert!(rel_close(sum / sum_abs, q / q_abs, 5e-3), "{}: E[w]/E[|w|] {}, ∫f/∫|f| {}", f.name(), sum / sum_abs, q / q_abs);
    }
}

#[test]
fn create_reads_pbrt_defaults_and_parameters() {
    for (name, r) in [("box", 0.5), ("gaussian", 1.5), ("mitchell", 2.0), ("sinc", 4.0), ("triangle", 2.0)] {
        let f = create(name, vec![]).unwrap();
        assert_eq!(f.radius(), Vec2::splat(r), "{name}");
        assert_eq!(f.name(), name);
    }
    let f = create("gaussian", vec![floats("xradius", 3.0), floats("yradius", 1.0), floats("sigma", 1.25)]).unwrap();
    assert_eq!(f.radius(), Vec2::new(3.0, 1.0));
    let Filter::Gaussian(g) = &f else { panic!("not a gaussian") };
    assert_eq!(g.sigma(), 1.25);
    let Filter::Mitchell(m) = create("mitchell", vec![floats("B", 0.0), floats("C", 0.5)]).unwrap() else { panic!() };
    assert_eq!(m.parameters(), (0.0, 0.5));
    let Filter::Sinc(s) = create("sinc", vec![floats("tau", 2.0)]).unwrap() else { panic!() };
    assert_eq!(s.tau(), 2.0);
    // The scene default.
    assert_eq!(Filter::default().radius(), Vec2::splat(1.5));
}

#[test]
fn create_errors() {
    assert_eq!(create("lanczos", vec![]).unwrap_err(), "lanczos: filter type unknown.");
    assert_eq!(create("box", vec![floats("sigma", 2.0)]).unwrap_err(), "\"sigma\": unused parameter.");
    assert!(create("gaussian", vec![floats("xradius", -1.0)]).unwrap_err().contains("xradius"));
    assert!(create("mitchell", vec![floats("yradius", 0.0)]).unwrap_err().contains("yradius"));
    assert!(create("gaussian", vec![floats("sigma", 0.0)]).unwrap_err().contains("sigma"));
    assert!(create("sinc", vec![floats("tau", 0.0)]).unwrap_err().contains("tau"));
    assert!(create("sinc", vec![floats("xradius", 1e6)]).unwrap_err().contains("at most"));
    // A box may be as narrow as a point.
    assert!(create("box", vec![floats("xradius", 0.0)]).is_ok());
}
