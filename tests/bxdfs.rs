//! BxDFs and the BSDF (`pbrt::bxdfs`) against independent truth, modelled
//! on pbrt-v4's `bsdfs_test.cpp`:
//!
//! - sampling matches the densities: Pearson's chi-square test of 10⁶
//!   samples in an 80 × 160 (θ, φ) histogram against the pdf integrated
//!   over each cell (nested adaptive Simpson in f64); cells expected below
//!   5 are pooled as pbrt-v4 pools them (sorted by expectation, pooled
//!   until the pool reaches 5); significance 0.01 with Šidák's correction
//!   over the runs of one BxDF; more than 10⁻⁵ of the samples in cells of
//!   expected count 0 rejects. wo alternates between the two hemispheres.
//!   A deliberately wrong pdf must fail the same test.
//! - energy: the Monte Carlo directional albedo (16384 samples) of every
//!   BxDF is at most 1.01 (importance transport, so transmission is not
//!   scaled by 1/η²); a white Lambertian has albedo 1 (white furnace); a
//!   nearly smooth dielectric loses under 5 %.
//! - reciprocity of reflection, f(wo, wi) = f(wi, wo), to 1e-4 relative.
//! - Fresnel: the smooth dielectric's reflection probability and value
//!   against the trigonometric Fresnel equations in f64 (both sides,
//!   total internal reflection); the conductor against
//!   ((n−1)² + k²)/((n+1)² + k²) at normal incidence and the exact
//!   two-term conductor formula (Born & Wolf) at oblique angles; the thin
//!   slab against the summed series 2R/(1+R).
//! - Trowbridge–Reitz: ∫ D(wm) cos θm dωm = 1 and Smith's
//!   ∫ G1(wo) max(0, wo·wm) D(wm) dωm = cos θo (f64 quadrature).
//! - refraction obeys Snell's law; radiance transport scales transmission
//!   by 1/η'²; the BSDF's degenerate cases give nothing.

mod stats;

use std::f64::consts::PI;

use glam::{Vec2, Vec3};
use pbrt::bxdfs::fresnel::{fr_complex, fr_dielectric};
use pbrt::bxdfs::scattering::refract;
use pbrt::bxdfs::*;
use pbrt::spectrum::SampledSpectrum;
use pbrt::util::sampling::{sample_cosine_hemisphere, sample_uniform_hemisphere};
use stats::{gamma_q, TestRng};

const RAD: TransportMode = TransportMode::Radiance;
const IMP: TransportMode = TransportMode::Importance;
const ALL: BxDFReflTransFlags = BxDFReflTransFlags::ALL;

// ---------------------------------------------------------------------------
// Helpers

/// A shading frame that is not the identity, so that the render/local
/// conversions are exercised.
fn tilted_bsdf(bxdf: BxDF) -> BSDF {
    let ns = Vec3::new(0.3, -0.5, 0.8).normalize();
    let t = Vec3::new(1.0, 0.2, 0.0);
    let dpdus = t - t.dot(ns) * ns;
    BSDF::new(ns, dpdus * 3.0, bxdf)
}

fn alpha(roughness: f32) -> f32 {
    TrowbridgeReitzDistribution::roughness_to_alpha(roughness)
}

fn conductor(eta: f32, k: f32, rx: f32, ry: f32) -> BxDF {
    let d = TrowbridgeReitzDistribution::new(alpha(rx), alpha(ry));
    BxDF::Conductor(ConductorBxDF::new(d, SampledSpectrum::splat(eta), SampledSpectrum::splat(k)))
}

fn dielectric(eta: f32, rx: f32, ry: f32) -> BxDF {
    let d = TrowbridgeReitzDistribution::new(alpha(rx), alpha(ry));
    BxDF::Dielectric(DielectricBxDF::new(eta, d))
}

fn diffuse(r: f32) -> BxDF {
    BxDF::Diffuse(DiffuseBxDF::new(SampledSpectrum::splat(r)))
}

fn diffuse_transmission(r: f32, t: f32) -> BxDF {
    BxDF::DiffuseTransmission(DiffuseTransmissionBxDF::new(SampledSpectrum::splat(r), SampledSpectrum::splat(t)))
}

fn v2(rng: &mut TestRng) -> Vec2 {
    Vec2::new(rng.f32(), rng.f32())
}

fn from_spherical(theta: f64, phi: f64) -> Vec3 {
    Vec3::new(
        (theta.sin() * phi.cos()) as f32,
        (theta.sin() * phi.sin()) as f32,
        theta.cos() as f32,
    )
}

// ---------------------------------------------------------------------------
// Chi-square machinery

const THETA_RES: usize = 80;
const PHI_RES: usize = 2 * THETA_RES;
const SAMPLE_COUNT: usize = 1_000_000;
const MIN_EXP_FREQUENCY: f64 = 5.0;
const SIGNIFICANCE: f64 = 0.01;
const RUNS: usize = 5;

/// Adaptive Simpson quadrature on [a, b] (Lyness's stopping rule with
/// Richardson extrapolation, at most `depth` halvings).
fn adaptive_simpson(f: &dyn Fn(f64) -> f64, a: f64, b: f64, eps: f64, depth: u32) -> f64 {
    #[allow(clippy::too_many_arguments)]
    fn step(f: &dyn Fn(f64) -> f64, a: f64, m: f64, b: f64, fa: f64, fm: f64, fb: f64, whole: f64, eps: f64, depth: u32) -> f64 {
        let (lm, rm) = (0.5 * (a + m), 0.5 * (m + b));
        let (flm, frm) = (f(lm), f(rm));
        let left = (m - a) / 6.0 * (fa + 4.0 * flm + fm);
        let right = (b - m) / 6.0 * (fm + 4.0 * frm + fb);
        let both = left + right;
        if depth == 0 || (both - whole).abs() < 15.0 * eps {
            return both + (both - whole) / 15.0;
        }
        step(f, a, lm, m, fa, flm, fm, left, 0.5 * eps, depth - 1) + step(f, m, rm, b, fm, frm, fb, right, 0.5 * eps, depth - 1)
    }
    let m = 0.5 * (a + b);
    let (fa, fm, fb) = (f(a), f(m), f(b));
    let whole = (b - a) / 6.0 * (fa + 4.0 * fm + fb);
    step(f, a, m, b, fa, fm, fb, whole, eps, depth)
}

fn adaptive_simpson_2d(f: &dyn Fn(f64, f64) -> f64, x0: f64, y0: f64, x1: f64, y1: f64) -> f64 {
    let inner = |y: f64| adaptive_simpson(&|x| f(x, y), x0, x1, 1e-6, 6);
    adaptive_simpson(&inner, y0, y1, 1e-6, 6)
}

/// Histogram of sampled directions (local θ, φ); specular samples skipped.
fn frequency_table(bsdf: &BSDF, wo: Vec3, rng: &mut TestRng) -> Vec<f64> {
    let mut t = vec![0.0; THETA_RES * PHI_RES];
    let (ft, fp) = (THETA_RES as f64 / PI, PHI_RES as f64 / (2.0 * PI));
    for _ in 0..SAMPLE_COUNT {
        let uc = rng.f32();
        let u = v2(rng);
        let Some(bs) = bsdf.sample_f(wo, uc, u, RAD, ALL) else { continue };
        if bs.is_specular() {
            continue;
        }
        let w = bsdf.render_to_local(bs.wi);
        let theta = (w.z as f64).clamp(-1.0, 1.0).acos() * ft;
        let mut phi = (w.y as f64).atan2(w.x as f64) * fp;
        if phi < 0.0 {
            phi += 2.0 * PI * fp;
        }
        let i = (theta.floor().max(0.0) as usize).min(THETA_RES - 1);
        let j = (phi.floor().max(0.0) as usize).min(PHI_RES - 1);
        t[i * PHI_RES + j] += 1.0;
    }
    t
}

/// Expected counts: `SAMPLE_COUNT ×` the pdf integrated over each cell.
fn expected_table(pdf: &dyn Fn(Vec3) -> f32) -> Vec<f64> {
    let (dt, dp) = (PI / THETA_RES as f64, 2.0 * PI / PHI_RES as f64);
    let mut t = Vec::with_capacity(THETA_RES * PHI_RES);
    for i in 0..THETA_RES {
        for j in 0..PHI_RES {
            let f = |theta: f64, phi: f64| pdf(from_spherical(theta, phi)) as f64 * theta.sin();
            let v = adaptive_simpson_2d(&f, i as f64 * dt, j as f64 * dp, (i + 1) as f64 * dt, (j + 1) as f64 * dp);
            t.push(SAMPLE_COUNT as f64 * v);
        }
    }
    t
}

/// pbrt-v4's `Chi2Test`: `Ok(p-value)` or why the fit is rejected.
fn chi2_test(freq: &[f64], exp: &[f64], num_tests: usize) -> Result<f64, String> {
    let mut cells: Vec<usize> = (0..exp.len()).collect();
    cells.sort_by(|&a, &b| exp[a].total_cmp(&exp[b]));
    let (mut pooled_f, mut pooled_e, mut chsq) = (0.0, 0.0, 0.0);
    let mut dof: i64 = 0;
    for &c in &cells {
        if exp[c] == 0.0 {
            if freq[c] > SAMPLE_COUNT as f64 * 1e-5 {
                return Err(format!("{} samples in a cell of expected frequency 0", freq[c]));
            }
        } else if exp[c] < MIN_EXP_FREQUENCY || (pooled_e > 0.0 && pooled_e < MIN_EXP_FREQUENCY) {
            pooled_f += freq[c];
            pooled_e += exp[c];
        } else {
            chsq += (freq[c] - exp[c]).powi(2) / exp[c];
            dof += 1;
        }
    }
    if pooled_e > 0.0 || pooled_f > 0.0 {
        chsq += (pooled_f - pooled_e).powi(2) / pooled_e;
        dof += 1;
    }
    dof -= 1;
    if dof <= 0 {
        return Err(format!("too few degrees of freedom ({dof})"));
    }
    let p = gamma_q(dof as f64 / 2.0, chsq / 2.0);
    let alpha = 1.0 - (1.0 - SIGNIFICANCE).powf(1.0 / num_tests as f64);
    if p < alpha || !p.is_finite() {
        return Err(format!("p-value {p:e} below {alpha:e} (chi-square {chsq:.1}, {dof} dof)"));
    }
    Ok(p)
}

/// Runs the chi-square test of `bsdf` for `RUNS` cosine-distributed wo,
/// alternately above and below the surface; `pdf_of` gives the density
/// compared against (the BSDF's own, or a wrong one for the controls).
fn chi2_runs(bsdf: &BSDF, pdf_of: &dyn Fn(Vec3, Vec3) -> f32, seed: u64) -> Result<(), String> {
    let mut rng = TestRng::new(seed);
    for k in 0..RUNS {
        let mut wo_l = sample_cosine_hemisphere(v2(&mut rng));
        if k % 2 == 1 {
            wo_l.z = -wo_l.z;
        }
        let wo = bsdf.local_to_render(wo_l);
        let freq = frequency_table(bsdf, wo, &mut rng);
        let exp = expected_table(&|wi_l| pdf_of(wo, bsdf.local_to_render(wi_l)));
        chi2_test(&freq, &exp, RUNS).map_err(|e| format!("run {k} (wo local {wo_l:?}): {e}"))?;
    }
    Ok(())
}

fn check_sampling(name: &str, bxdf: BxDF, seed: u64) {
    let bsdf = tilted_bsdf(bxdf);
    let pdf = |wo: Vec3, wi: Vec3| bsdf.pdf(wo, wi, RAD, ALL);
    if let Err(e) = chi2_runs(&bsdf, &pdf, seed) {
        panic!("{name}: {e}");
    }
}

#[test]
fn stats_self_check() {
    stats::self_check();
}

#[test]
fn chi2_lambertian() {
    check_sampling("Lambertian", diffuse(1.0), 1);
}

#[test]
fn chi2_diffuse_transmission() {
    check_sampling("DiffuseTransmission", diffuse_transmission(0.7, 0.3), 2);
}

#[test]
fn chi2_rough_conductor_isotropic() {
    check_sampling("TRCondIso", conductor(2.0, 4.0, 0.5, 0.5), 3);
}

#[test]
fn chi2_rough_conductor_anisotropic() {
    check_sampling("TRCondAniso", conductor(2.0, 4.0, 0.3, 0.15), 4);
}

#[test]
fn chi2_rough_dielectric_isotropic() {
    check_sampling("TRDielIso", dielectric(1.5, 0.5, 0.5), 5);
}

#[test]
fn chi2_rough_dielectric_anisotropic() {
    check_sampling("TRDielAniso", dielectric(1.5, 0.3, 0.15), 6);
}

#[test]
fn chi2_rough_dielectric_inverted_eta() {
    check_sampling("TRDielIsoInv", dielectric(1.0 / 1.5, 0.5, 0.5), 7);
    check_sampling("TRDielAnisoInv", dielectric(1.0 / 1.5, 0.3, 0.15), 8);
}

/// The test can fail: the conductor's samples against the pdf of a
/// rougher conductor, and the Lambertian's against a uniform hemisphere.
#[test]
fn chi2_rejects_wrong_densities() {
    let bsdf = tilted_bsdf(conductor(2.0, 4.0, 0.3, 0.3));
    let wrong = tilted_bsdf(conductor(2.0, 4.0, 0.35, 0.3));
    let pdf = |wo: Vec3, wi: Vec3| wrong.pdf(wo, wi, RAD, ALL);
    assert!(chi2_runs(&bsdf, &pdf, 9).is_err());

    let bsdf = tilted_bsdf(diffuse(1.0));
    let uniform = |wo: Vec3, wi: Vec3| {
        let (a, b) = (bsdf.render_to_local(wo), bsdf.render_to_local(wi));
        if a.z * b.z > 0.0 {
            (0.5 / PI) as f32
        } else {
            0.0
        }
    };
    assert!(chi2_runs(&bsdf, &uniform, 10).is_err());
}

// ---------------------------------------------------------------------------
// Energy conservation

/// Monte Carlo ρ_hd(wo) of the BSDF in transport mode `mode`.
fn albedo(bsdf: &BSDF, wo: Vec3, mode: TransportMode, rng: &mut TestRng, n: usize) -> SampledSpectrum {
    let mut sum = SampledSpectrum::splat(0.0);
    let ns = bsdf.local_to_render(Vec3::Z);
    for _ in 0..n {
        let uc = rng.f32();
        let u = v2(rng);
        if let Some(bs) = bsdf.sample_f(wo, uc, u, mode, ALL) {
            sum += bs.f * (bs.wi.dot(ns).abs() / bs.pdf);
        }
    }
    sum / n as f32
}

#[test]
fn energy_conservation() {
    let cases = [
        ("diffuse 1", diffuse(1.0)),
        ("diffuse transmission", diffuse_transmission(0.6, 0.4)),
        ("rough conductor", conductor(0.2, 3.0, 0.3, 0.3)),
        ("anisotropic conductor", conductor(0.2, 3.0, 0.05, 0.6)),
        ("smooth conductor", conductor(0.2, 3.0, 0.0, 0.0)),
        ("rough dielectric", dielectric(1.5, 0.3, 0.3)),
        ("rough dielectric inside", dielectric(1.0 / 1.33, 0.6, 0.2)),
        ("smooth dielectric", dielectric(1.5, 0.0, 0.0)),
        ("thin dielectric", BxDF::ThinDielectric(ThinDielectricBxDF::new(1.5))),
    ];
    let mut rng = TestRng::new(11);
    for (name, bxdf) in cases {
        let bsdf = tilted_bsdf(bxdf);
        for i in 0..10 {
            let mut w = sample_uniform_hemisphere(v2(&mut rng));
            if i % 2 == 1 {
                w.z = -w.z;
            }
            let wo = bsdf.local_to_render(w);
            let a = albedo(&bsdf, wo, IMP, &mut rng, 16384);
            assert!(a.max_component_value() < 1.01, "{name}: albedo {a:?} for local wo {w:?}");
        }
    }
}

#[test]
fn white_furnace_lambertian() {
    let bsdf = tilted_bsdf(diffuse(1.0));
    let mut rng = TestRng::new(12);
    for _ in 0..10 {
        let wo = bsdf.local_to_render(sample_uniform_hemisphere(v2(&mut rng)));
        let a = albedo(&bsdf, wo, RAD, &mut rng, 16384);
        for v in a.values {
            assert!((v - 1.0).abs() < 1e-3, "albedo {a:?}");
        }
    }
}

/// A nearly smooth rough dielectric keeps nearly all energy (the
/// single-scattering microfacet loss is small at low roughness) and the
/// smooth one and the thin slab keep all of it.
#[test]
fn dielectrics_keep_energy() {
    let mut rng = TestRng::new(13);
    for (bxdf, lo) in [
        (dielectric(1.5, 0.0025, 0.0025), 0.95),
        (dielectric(1.5, 0.0, 0.0), 0.999),
        (BxDF::ThinDielectric(ThinDielectricBxDF::new(1.5)), 0.999),
    ] {
        let bsdf = tilted_bsdf(bxdf);
        for cos in [0.9f32, 0.5, -0.7] {
            let w = Vec3::new((1.0 - cos * cos).sqrt(), 0.0, cos);
            let a = albedo(&bsdf, bsdf.local_to_render(w), IMP, &mut rng, 16384);
            let v = a.values[0];
            assert!(v > lo && v < 1.01, "{bxdf:?}: albedo {v} at cos {cos}");
        }
    }
}

// ---------------------------------------------------------------------------
// Reciprocity

#[test]
fn reflection_is_reciprocal() {
    let cases = [
        diffuse(0.8),
        diffuse_transmission(0.5, 0.3),
        conductor(0.2, 3.0, 0.3, 0.3),
        conductor(1.5, 2.0, 0.1, 0.5),
        dielectric(1.5, 0.3, 0.3),
        dielectric(1.5, 0.2, 0.6),
        dielectric(1.0 / 1.5, 0.4, 0.4),
    ];
    let mut rng = TestRng::new(14);
    for bxdf in cases {
        let mut checked = 0;
        for i in 0..2000 {
            let mut wo = sample_uniform_hemisphere(v2(&mut rng));
            let mut wi = sample_uniform_hemisphere(v2(&mut rng));
            if i % 2 == 1 {
                wo.z = -wo.z;
                wi.z = -wi.z;
            }
            for mode in [RAD, IMP] {
                let a = bxdf.f(wo, wi, mode).values[0];
                let b = bxdf.f(wi, wo, mode).values[0];
                assert!(
                    (a - b).abs() <= 1e-4 * a.abs().max(b.abs()) + 1e-7,
                    "{bxdf:?}: f(wo, wi) = {a}, f(wi, wo) = {b} for {wo:?} {wi:?}"
                );
                if a > 0.0 {
                    checked += 1;
                }
            }
        }
        assert!(checked > 1000, "{bxdf:?}: only {checked} non-zero pairs");
    }
}

// ---------------------------------------------------------------------------
// Fresnel

/// Unpolarised Fresnel reflectance from the angles (Hecht, Optics, §4.6):
/// Rs = sin²(θi−θt)/sin²(θi+θt), Rp = tan²(θi−θt)/tan²(θi+θt), for light
/// going from index `n1` into `n2`.
fn fresnel_angles(cos_i: f64, n1: f64, n2: f64) -> f64 {
    let ti = cos_i.acos();
    let st = n1 / n2 * ti.sin();
    if st >= 1.0 {
        return 1.0;
    }
    let tt = st.asin();
    if ti < 1e-6 {
        return ((n1 - n2) / (n1 + n2)).powi(2);
    }
    let rs = ((ti - tt).sin() / (ti + tt).sin()).powi(2);
    let rp = ((ti - tt).tan() / (ti + tt).tan()).powi(2);
    (rs + rp) / 2.0
}

#[test]
fn smooth_dielectric_matches_fresnel_equations() {
    let eta = 1.5f32;
    let bxdf = dielectric(eta, 0.0, 0.0);
    for i in 0..=40 {
        let cos = 1.0 - i as f32 / 40.0 * 0.999;
        let sin = (1.0 - cos * cos).sqrt();
        for side in [1.0f32, -1.0] {
            let wo = Vec3::new(sin, 0.0, side * cos);
            let (n1, n2) = if side > 0.0 { (1.0, eta as f64) } else { (eta as f64, 1.0) };
            let r = fresnel_angles(cos as f64, n1, n2);
            assert!((fr_dielectric(side * cos, eta) as f64 - r).abs() < 2e-5, "cos {cos} side {side}");
            // uc = 0 always picks reflection (probability R).
            let bs = bxdf.sample_f(wo, 0.0, Vec2::ZERO, RAD, ALL).unwrap();
            assert!(bs.is_reflection() && bs.is_specular());
            assert!((bs.pdf as f64 - r).abs() < 2e-5);
            assert!((bs.f.values[0] as f64 * bs.wi.z.abs() as f64 - r).abs() < 2e-5);
            assert_eq!(bs.wi, Vec3::new(-wo.x, -wo.y, wo.z));
            if r < 1.0 {
                let bt = bxdf.sample_f(wo, 0.999_999, Vec2::ZERO, IMP, ALL).unwrap();
                assert!(bt.is_transmission() && bt.wi.z * wo.z < 0.0);
                assert!((bt.pdf as f64 - (1.0 - r)).abs() < 2e-5);
                assert!((bt.f.values[0] as f64 * bt.wi.z.abs() as f64 - (1.0 - r)).abs() < 2e-5);
                let expected_eta = if side > 0.0 { eta } else { 1.0 / eta };
                assert!((bt.eta - expected_eta).abs() < 1e-6);
            }
        }
    }
    // Normal incidence: ((n - 1)/(n + 1))².
    assert!((fr_dielectric(1.0, 1.5) - 0.04).abs() < 1e-6);
}

#[test]
fn radiance_transport_scales_transmission() {
    let mut rng = TestRng::new(15);
    for bxdf in [dielectric(1.5, 0.0, 0.0), dielectric(1.5, 0.4, 0.2)] {
        for _ in 0..200 {
            let mut wo = sample_uniform_hemisphere(v2(&mut rng));
            if rng.f32() < 0.5 {
                wo.z = -wo.z;
            }
            let (uc, u) = (0.999_999, v2(&mut rng));
            let (Some(r), Some(i)) = (bxdf.sample_f(wo, uc, u, RAD, ALL), bxdf.sample_f(wo, uc, u, IMP, ALL)) else {
                continue;
            };
            assert_eq!(r.wi, i.wi);
            if !r.is_transmission() {
                continue; // total internal reflection: reflection even at uc ≈ 1
            }
            let etap = if wo.z > 0.0 { 1.5 } else { 1.0 / 1.5 };
            assert!((r.eta - etap).abs() < 1e-6);
            let ratio = r.f.values[0] / i.f.values[0];
            assert!((ratio - 1.0 / (etap * etap)).abs() < 1e-4, "ratio {ratio}");
            if !r.is_specular() {
                let (fr, fi) = (bxdf.f(wo, r.wi, RAD).values[0], bxdf.f(wo, r.wi, IMP).values[0]);
                assert!((fr / fi - 1.0 / (etap * etap)).abs() < 1e-4);
            }
        }
    }
}

/// The exact reflectance of a conductor `n + ik` (Born & Wolf §14.4; the
/// form of pbrt-v3's `FrConductor`), in f64.
fn conductor_reflectance(cos_i: f64, n: f64, k: f64) -> f64 {
    let c2 = cos_i * cos_i;
    let s2 = 1.0 - c2;
    let t0 = n * n - k * k - s2;
    let a2b2 = (t0 * t0 + 4.0 * n * n * k * k).sqrt();
    let a = (0.5 * (a2b2 + t0)).max(0.0).sqrt();
    let rs = (a2b2 + c2 - 2.0 * a * cos_i) / (a2b2 + c2 + 2.0 * a * cos_i);
    let t3 = c2 * a2b2 + s2 * s2;
    let t4 = 2.0 * a * cos_i * s2;
    let rp = rs * (t3 - t4) / (t3 + t4);
    (rs + rp) / 2.0
}

#[test]
fn conductor_matches_closed_forms() {
    for (n, k) in [(0.2f32, 3.0f32), (2.0, 4.0), (1.1, 0.0), (0.05, 6.5), (1.7, 0.3)] {
        let normal = ((n - 1.0).powi(2) + k * k) / ((n + 1.0).powi(2) + k * k);
        assert!((fr_complex(1.0, n, k) - normal).abs() < 1e-5, "n {n} k {k}");
        for i in 0..=20 {
            let cos = (i as f64 / 20.0).max(1e-3);
            let exact = conductor_reflectance(cos, n as f64, k as f64);
            let ours = fr_complex(cos as f32, n, k) as f64;
            assert!((ours - exact).abs() < 5e-5, "n {n} k {k} cos {cos}: {ours} vs {exact}");
        }
        // The smooth conductor reflects F(cos θ) in the mirror direction.
        let bxdf = conductor(n, k, 0.0, 0.0);
        let wo = Vec3::new(0.6, 0.0, 0.8);
        let bs = bxdf.sample_f(wo, 0.5, Vec2::splat(0.5), RAD, ALL).unwrap();
        assert!(bs.is_specular() && bs.pdf == 1.0);
        assert!((bs.f.values[0] * bs.wi.z - conductor_reflectance(0.8, n as f64, k as f64) as f32).abs() < 5e-5);
    }
}

#[test]
fn thin_dielectric_sums_interreflections() {
    let bxdf = ThinDielectricBxDF::new(1.5);
    for cos in [1.0f32, 0.8, 0.3, 0.05] {
        let wo = Vec3::new((1.0 - cos * cos).sqrt(), 0.0, cos);
        let r1 = fresnel_angles(cos as f64, 1.0, 1.5);
        let total = 2.0 * r1 / (1.0 + r1);
        let bs = bxdf.sample_f(wo, 0.0, Vec2::ZERO, RAD, ALL).unwrap();
        assert!((bs.pdf as f64 - total).abs() < 2e-5, "cos {cos}");
        let bt = bxdf.sample_f(wo, 0.999_999, Vec2::ZERO, RAD, ALL).unwrap();
        assert_eq!(bt.wi, -wo);
        assert!((bt.f.values[0] as f64 * cos as f64 - (1.0 - total)).abs() < 2e-5);
    }
}

// ---------------------------------------------------------------------------
// Microfacet distribution

/// ∫ g(θ, φ) sin θ dθ dφ over the upper hemisphere by the midpoint rule,
/// θ on a grid that is fine near the pole (θ = (π/2) s², s uniform).
fn integrate_hemisphere(g: &dyn Fn(Vec3) -> f64) -> f64 {
    let (nt, np) = (3000, 256);
    let mut sum = 0.0;
    for i in 0..nt {
        let s = (i as f64 + 0.5) / nt as f64;
        let theta = PI / 2.0 * s * s;
        let dtheta = PI * s / nt as f64;
        for j in 0..np {
            let phi = (j as f64 + 0.5) / np as f64 * 2.0 * PI;
            sum += g(from_spherical(theta, phi)) * theta.sin() * dtheta * (2.0 * PI / np as f64);
        }
    }
    sum
}

#[test]
fn trowbridge_reitz_is_normalised() {
    for (ax, ay) in [(0.5f32, 0.5f32), (0.1, 0.1), (0.3, 0.15), (0.8, 0.05), (1.0, 1.0)] {
        let d = TrowbridgeReitzDistribution::new(ax, ay);
        let projected = integrate_hemisphere(&|wm| d.d(wm) as f64 * wm.z as f64);
        assert!((projected - 1.0).abs() < 2e-3, "alpha ({ax}, {ay}): ∫ D cos = {projected}");
        for wo in [Vec3::Z, Vec3::new(0.6, 0.0, 0.8), Vec3::new(-0.3, 0.9, 0.3).normalize()] {
            let visible = integrate_hemisphere(&|wm| {
                d.g1(wo) as f64 * (wo.dot(wm).max(0.0) as f64) * d.d(wm) as f64
            });
            assert!(
                (visible - wo.z as f64).abs() < 3e-3,
                "alpha ({ax}, {ay}) wo {wo:?}: Smith integral {visible} vs cos {}",
                wo.z
            );
        }
    }
}

#[test]
fn trowbridge_reitz_properties() {
    let d = TrowbridgeReitzDistribution::new(0.0, 0.0);
    assert!(d.effectively_smooth());
    let mut d = TrowbridgeReitzDistribution::new(0.05, 0.0);
    assert!(!d.effectively_smooth());
    assert_eq!(d.alpha_y(), 1e-4);
    d.regularize();
    assert_eq!((d.alpha_x(), d.alpha_y()), (0.1, 0.1));
    let mut d = TrowbridgeReitzDistribution::new(0.2, 0.5);
    d.regularize();
    assert_eq!((d.alpha_x(), d.alpha_y()), (0.3, 0.5));
    assert_eq!(TrowbridgeReitzDistribution::roughness_to_alpha(0.25), 0.5);
    // Sampled normals are visible from w and in the upper hemisphere.
    let d = TrowbridgeReitzDistribution::new(0.4, 0.2);
    let mut rng = TestRng::new(16);
    for _ in 0..1000 {
        let w = sample_uniform_hemisphere(v2(&mut rng));
        let wm = d.sample_wm(w, v2(&mut rng));
        assert!(wm.z > 0.0 && (wm.length() - 1.0).abs() < 1e-5);
        assert!(w.dot(wm) > -1e-4);
    }
}

// ---------------------------------------------------------------------------
// Geometry and the BSDF wrapper

#[test]
fn refraction_obeys_snell() {
    let mut rng = TestRng::new(17);
    for _ in 0..1000 {
        let mut wi = sample_uniform_hemisphere(v2(&mut rng));
        if rng.f32() < 0.5 {
            wi.z = -wi.z;
        }
        let n = Vec3::Z;
        let eta = 1.0 + 1.5 * rng.f32();
        let (n_i, n_t) = if wi.z > 0.0 { (1.0, eta) } else { (eta, 1.0) };
        let sin_i = (1.0 - wi.z * wi.z).max(0.0).sqrt();
        match refract(wi, n, eta) {
            None => assert!(n_i * sin_i / n_t >= 0.9999, "TIR at sin {sin_i}"),
            Some((wt, etap)) => {
                assert!((etap - n_t / n_i).abs() < 1e-5);
                assert!((wt.length() - 1.0).abs() < 1e-4);
                assert!(wt.z * wi.z < 0.0);
                let sin_t = (1.0 - wt.z * wt.z).max(0.0).sqrt();
                assert!((n_i * sin_i - n_t * sin_t).abs() < 1e-4);
                // In the plane of incidence, on the other side of the normal.
                assert!(wi.cross(n).dot(wt).abs() < 1e-4);
                assert!(wi.x * wt.x + wi.y * wt.y <= 1e-6);
            }
        }
    }
    let r = pbrt::bxdfs::scattering::reflect(Vec3::new(0.6, 0.0, 0.8), Vec3::Z);
    assert!((r - Vec3::new(-0.6, 0.0, 0.8)).length() < 1e-6);
}

#[test]
fn bsdf_degenerate_cases() {
    let bsdf = tilted_bsdf(conductor(0.2, 3.0, 0.3, 0.3));
    let tangent = bsdf.local_to_render(Vec3::X);
    let up = bsdf.local_to_render(Vec3::new(0.0, 0.6, 0.8));
    // wo in the tangent plane (exactly, in local coordinates).
    let bx = BSDF::new(Vec3::Z, Vec3::X, diffuse(0.5));
    assert!(!bx.f(Vec3::X, Vec3::Z, RAD).is_nonzero());
    assert_eq!(bx.pdf(Vec3::X, Vec3::Z, RAD, ALL), 0.0);
    assert!(bx.sample_f(Vec3::X, 0.5, Vec2::splat(0.5), RAD, ALL).is_none());
    // Flags that exclude every component.
    assert!(bsdf.sample_f(up, 0.5, Vec2::splat(0.5), RAD, BxDFReflTransFlags::TRANSMISSION).is_none());
    assert_eq!(bsdf.pdf(up, up, RAD, BxDFReflTransFlags::TRANSMISSION), 0.0);
    // A black diffuse BSDF samples nothing.
    let black = tilted_bsdf(diffuse(0.0));
    assert!(black.flags().is_unset());
    assert!(black.sample_f(up, 0.5, Vec2::splat(0.5), RAD, ALL).is_none());
    // Render/local round trip and a zero tangent.
    let v = Vec3::new(0.3, -2.0, 5.0);
    assert!((bsdf.local_to_render(bsdf.render_to_local(v)) - v).length() < 1e-5);
    assert!(tangent.dot(bsdf.local_to_render(Vec3::Z)).abs() < 1e-6);
    let z = BSDF::new(Vec3::Y, Vec3::ZERO, diffuse(0.5));
    assert!((z.local_to_render(Vec3::Z) - Vec3::Y).length() < 1e-6);
    assert!(z.frame.x.is_finite() && z.frame.x.dot(Vec3::Y).abs() < 1e-6);
}

#[test]
fn flags_and_force_diffuse() {
    assert_eq!(dielectric(1.5, 0.0, 0.0).flags(), BxDFFlags::REFLECTION | BxDFFlags::TRANSMISSION | BxDFFlags::SPECULAR);
    assert_eq!(dielectric(1.0, 0.3, 0.3).flags(), BxDFFlags::TRANSMISSION | BxDFFlags::GLOSSY);
    assert_eq!(conductor(1.0, 1.0, 0.3, 0.3).flags(), BxDFFlags::GLOSSY_REFLECTION);
    assert_eq!(diffuse_transmission(0.0, 0.5).flags(), BxDFFlags::DIFFUSE_TRANSMISSION);
    assert!(BxDFFlags::GLOSSY_REFLECTION.is_non_specular() && !BxDFFlags::SPECULAR_REFLECTION.is_non_specular());
    assert_eq!(format!("{:?}", BxDFFlags::DIFFUSE_REFLECTION), "Reflection,Diffuse,");
    assert_eq!(!TransportMode::Radiance, TransportMode::Importance);
    // ρ_hd of a Lambertian is its reflectance, from any single sample.
    let bsdf = tilted_bsdf(diffuse(0.3));
    let wo = bsdf.local_to_render(Vec3::new(0.0, 0.6, 0.8));
    let d = bsdf.to_diffuse(wo, 0.2, Vec2::new(0.7, 0.1));
    match d.bxdf {
        BxDF::Diffuse(b) => assert!((b.r.values[0] - 0.3).abs() < 1e-5),
        other => panic!("{other:?}"),
    }
    // Regularising a smooth conductor makes it glossy.
    let mut b = tilted_bsdf(conductor(0.2, 3.0, 0.0, 0.0));
    assert!(b.flags().is_specular());
    b.regularize();
    assert_eq!(b.flags(), BxDFFlags::GLOSSY_REFLECTION);
}
