//! Tests of `pbrt::spectrum` against independent truth: the CIE tables'
//! published values, standard white points, Planck's and Wien's laws, the
//! Schott catalogue's refractive indices, closed-form densities, and
//! pbrt-v4's documented behaviour (normalisation, `.spd` error texts).

mod common;

use pbrt::spectrum::{
    cie, daylight, inner_product, named, parse_spd, read_spd_file, sample_visible_wavelengths,
    spectrum_to_xyz, spectrum_to_y, visible_wavelengths_pdf, BlackbodySpectrum, ConstantSpectrum,
    PiecewiseLinearSpectrum, SampledSpectrum, SampledWavelengths, SpdError, Spectrum, SpectrumFn,
    CIE_Y_INTEGRAL, LAMBDA_MAX, LAMBDA_MIN,
};

fn chromaticity(xyz: [f32; 3]) -> (f64, f64) {
    let s = xyz[0] as f64 + xyz[1] as f64 + xyz[2] as f64;
    (xyz[0] as f64 / s, xyz[1] as f64 / s)
}

fn assert_close(a: f64, b: f64, tol: f64, what: &str) {
    assert!((a - b).abs() <= tol, "{what}: {a} vs {b} (tolerance {tol})");
}

/// A small deterministic generator (SplitMix64) for the statistical tests.
struct SplitMix(u64);
impl SplitMix {
    fn next_f32(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 40) as f32 / (1u64 << 24) as f32
    }
}

// --- CIE matching functions -------------------------------------------------

#[test]
fn cie_y_integral_matches_the_table() {
    let sum: f64 = cie::y().values().iter().map(|&v| v as f64).sum();
    assert_close(sum, 106.856895, 1e-4, "sum of y-bar over 360..=830");
    assert_close(CIE_Y_INTEGRAL as f64, sum, 1e-4, "CIE_Y_INTEGRAL");
    assert_eq!(cie::y().values().len(), 471);
    assert_eq!((LAMBDA_MIN, LAMBDA_MAX), (360.0, 830.0));
}

#[test]
fn cie_spot_values_from_the_standard() {
    // CIE 1931 2° observer, CIE 15:2004 Table T.4 (5 nm values).
    let table: [(f32, f32, f32, f32); 6] = [
        (450.0, 0.33620, 0.03800, 1.77211),
        (500.0, 0.00490, 0.32300, 0.27200),
        (555.0, 0.51205, 1.00000, 0.00575),
        (600.0, 1.06220, 0.63100, 0.00080),
        (650.0, 0.28350, 0.10700, 0.00002),
        (700.0, 0.011359, 0.004102, 0.0),
    ];
    for (l, x, y, z) in table {
        assert_close(cie::x().eval(l) as f64, x as f64, 1e-4, &format!("x({l})"));
        assert_close(cie::y().eval(l) as f64, y as f64, 1e-4, &format!("y({l})"));
        assert_close(cie::z().eval(l) as f64, z as f64, 1e-4, &format!("z({l})"));
    }
    // y-bar peaks at exactly 1 at 555 nm.
    assert_eq!(cie::y().eval(555.0), 1.0);
    assert_eq!(cie::y().max_value(), 1.0);
    // Outside the table the functions are 0.
    assert_eq!(cie::x().eval(359.0), 0.0);
    assert_eq!(cie::y().eval(831.0), 0.0);
}

#[test]
fn equal_energy_white_is_one_third() {
    // Illuminant E: x = y = 1/3 by construction of the CIE 1931 functions
    // (their integrals are equal to within the table's rounding).
    let (x, y) = chromaticity(spectrum_to_xyz(&ConstantSpectrum::new(1.0)));
    assert_close(x, 1.0 / 3.0, 2e-4, "E x");
    assert_close(y, 1.0 / 3.0, 2e-4, "E y");
    assert_close(
        spectrum_to_y(&ConstantSpectrum::new(1.0)) as f64,
        1.0,
        1e-5,
        "E luminance",
    );
}

// --- Illuminants -------------------------------------------------------------

#[test]
fn standard_white_points() {
    // CIE 15:2004 Tables T.3 and T.8 (2° observer).
    let cases = [
        ("stdillum-D65", 0.31272, 0.32903),
        ("stdillum-A", 0.44757, 0.40745),
        // ACES white point (SMPTE ST 2065-1).
        ("illum-acesD60", 0.32168, 0.33767),
        ("stdillum-F1", 0.31310, 0.33727),
        ("stdillum-F2", 0.37208, 0.37529),
        ("stdillum-F3", 0.40910, 0.39430),
        ("stdillum-F4", 0.44018, 0.40329),
        ("stdillum-F5", 0.31379, 0.34531),
        ("stdillum-F6", 0.37790, 0.38835),
        ("stdillum-F7", 0.31292, 0.32933),
        ("stdillum-F8", 0.34588, 0.35875),
        ("stdillum-F9", 0.37417, 0.37281),
        ("stdillum-F11", 0.38052, 0.37713),
        ("stdillum-F12", 0.43695, 0.40441),
    ];
    for (name, x0, y0) in cases {
        let s = named::get(name).expect(name);
        let (x, y) = chromaticity(spectrum_to_xyz(s));
        assert_close(x, x0, 1e-4, &format!("{name} x"));
        assert_close(y, y0, 1e-4, &format!("{name} y"));
    }
    // sRGB's D65 white as usually quoted.
    let (x, y) = chromaticity(spectrum_to_xyz(named::get("stdillum-D65").unwrap()));
    assert_close(x, 0.3127, 1e-4, "D65 x");
    assert_close(y, 0.3290, 1e-4, "D65 y");
}

/// CIE D50 computed as the CIE defines it: S0 + M1 S1 + M2 S2 with the
/// rounded M1 = −1.040, M2 = 0.367 (CIE 15:2004 §3.1, CCT 5003 K).
fn cie_d50() -> PiecewiseLinearSpectrum {
    let b = cie::daylight_basis();
    let v = (0..b.lambda.len())
        .map(|i| b.s0[i] - 1.040 * b.s1[i] + 0.367 * b.s2[i])
        .collect();
    PiecewiseLinearSpectrum::new(b.lambda.clone(), v).unwrap()
}

#[test]
fn d50_white_point() {
    let (x, y) = chromaticity(spectrum_to_xyz(&cie_d50()));
    assert_close(x, 0.34567, 1e-4, "CIE D50 x");
    assert_close(y, 0.35850, 1e-4, "CIE D50 y");
    // pbrt-v4's "stdillum-D50" table (CIE_Illum_D5000), carried verbatim,
    // agrees with CIE D50 only below ~400 nm and is bluer overall: its
    // white point is off by about 0.009 in x. This test documents that the
    // data are pbrt-v4's, not the CIE's; see data/spectra/illuminants.txt.
    let pbrt = named::get("stdillum-D50").unwrap();
    let cie = cie_d50();
    for l in [300.0, 340.0, 380.0] {
        assert_close(
            (pbrt.eval(l) / pbrt.eval(560.0)) as f64,
            (cie.eval(l) / cie.eval(560.0)) as f64,
            2e-3,
            "D50 UV",
        );
    }
    let (x, _) = chromaticity(spectrum_to_xyz(pbrt));
    assert!(
        (x - 0.34567).abs() > 5e-3,
        "pbrt-v4's D50 table now matches the CIE: x = {x}"
    );
}

#[test]
fn illuminants_are_normalised_to_unit_luminance() {
    // pbrt-v4 FromInterleaved(normalize = true): scaled so that
    // InnerProduct(s, Y) = CIE_Y_integral, i.e. luminance Y = 1, and the
    // shape is unchanged (a pure scale of the tabulated values).
    let mut names: Vec<String> = vec![
        "stdillum-A".into(),
        "stdillum-D50".into(),
        "stdillum-D65".into(),
        "illum-acesD60".into(),
    ];
    names.extend((1..=12).map(|i| format!("stdillum-F{i}")));
    for name in &names {
        let s = named::get(name).unwrap();
        let y = inner_product(s, cie::y()) as f64;
        assert_close(y / CIE_Y_INTEGRAL as f64, 1.0, 1e-5, name);
        assert_close(spectrum_to_y(s) as f64, 1.0, 1e-5, name);
    }
    // D65 tabulated value at 560 nm is 100.000 and at 460 nm 117.812 (CIE
    // 15:2004): the ratio survives normalisation.
    let d65 = named::get("stdillum-D65").unwrap();
    assert_close(
        (d65.eval(460.0) / d65.eval(560.0)) as f64,
        1.17812,
        1e-4,
        "D65 460/560",
    );
    // Illuminant A is 100 at 560 nm and 9.7951 at 380 nm.
    let a = named::get("stdillum-A").unwrap();
    assert_close(
        (a.eval(380.0) / a.eval(560.0)) as f64,
        0.097951,
        1e-5,
        "A 380/560",
    );
}

#[test]
fn non_illuminants_are_not_normalised() {
    // Raw refractive indices and sensor curves keep their values.
    let bk7 = named::get("glass-BK7").unwrap();
    assert!(bk7.eval(550.0) > 1.5 && bk7.eval(550.0) < 1.53);
}

#[test]
fn glass_indices_match_the_schott_catalogue() {
    // n_d at the helium d line, 587.56 nm (Schott optical glass catalogue).
    let cases = [
        ("glass-BK7", 1.5168),
        ("glass-BAF10", 1.6700),
        ("glass-FK51A", 1.4866),
        ("glass-LASF9", 1.8503),
        ("glass-F5", 1.6727),  // SF5
        ("glass-F10", 1.7283), // SF10
        ("glass-F11", 1.7847), // SF11
    ];
    for (name, nd) in cases {
        let n = named::get(name).unwrap().eval(587.56) as f64;
        assert_close(n, nd, 6e-4, name);
    }
}

#[test]
fn metal_spot_values_are_plausible() {
    // Gold: n ≈ 0.2–0.3 and k ≈ 3 near 620 nm (Johnson & Christy 1972).
    let n = named::get("metal-Au-eta").unwrap().eval(620.0);
    let k = named::get("metal-Au-k").unwrap().eval(620.0);
    assert!((0.1..0.4).contains(&n), "Au n(620) = {n}");
    assert!((2.8..3.6).contains(&k), "Au k(620) = {k}");
    // Silver: n < 0.2, k ≈ 3.5–4.2 at 550 nm.
    let n = named::get("metal-Ag-eta").unwrap().eval(550.0);
    let k = named::get("metal-Ag-k").unwrap().eval(550.0);
    assert!(n < 0.2 && (3.0..4.2).contains(&k), "Ag {n} {k}");
}

#[test]
fn camera_curves_peak_in_their_bands() {
    for cam in [
        "canon_eos_5d_mkiv",
        "nikon_d850",
        "sony_ilce_7m3",
        "hasselblad_l1d_20c",
    ] {
        let peak = |ch: &str| {
            let s = named::get(&format!("{cam}_{ch}")).unwrap();
            (380..=780)
                .max_by(|&a, &b| s.eval(a as f32).total_cmp(&s.eval(b as f32)))
                .unwrap()
        };
        let (r, g, b) = (peak("r"), peak("g"), peak("b"));
        assert!(b < g && g < r, "{cam}: peaks b {b} g {g} r {r}");
        assert!((420..500).contains(&b) && (500..580).contains(&g) && (570..650).contains(&r));
    }
}

#[test]
fn macbeth_swatches() {
    let sw = named::swatch_reflectances();
    assert_eq!(sw.len(), 24);
    let d65 = named::get("stdillum-D65").unwrap();
    let lum =
        |s: &Spectrum| inner_product(s, &|l: f32| d65.eval(l) * cie::y().eval(l)) / CIE_Y_INTEGRAL;
    // Chart luminances (BabelColor averages): white 9.5 ≈ 0.90, neutral 5
    // ≈ 0.19, black 2 ≈ 0.03.
    assert_close(lum(&sw[18]) as f64, 0.90, 0.03, "white 9.5");
    assert_close(lum(&sw[21]) as f64, 0.19, 0.02, "neutral 5");
    assert_close(lum(&sw[23]) as f64, 0.03, 0.01, "black 2");
    for s in sw {
        for l in 360..=830 {
            let v = s.eval(l as f32);
            assert!((0.0..=1.0).contains(&v));
        }
    }
}

// --- Daylight and blackbody --------------------------------------------------

#[test]
fn blackbody_peaks_at_wiens_law() {
    // Wien: λ_max = b / T with b = 2.8977719e-3 m·K (CODATA). In f32 the
    // curve is flat to one ulp over ±0.3 nm around the peak, so the check is
    // (a) the value at λ_max is 1 and nothing on a 0.01 nm grid exceeds it
    // beyond f32 rounding, and (b) the grid's argmax is within 2e-4 of λ_max.
    for t in [2000.0f32, 3000.0, 5000.0, 6500.0] {
        let b = BlackbodySpectrum::new(t);
        let lmax = 2.8977719e-3 / t as f64 * 1e9;
        assert_close(
            b.eval(lmax as f32) as f64,
            1.0,
            2e-7,
            "value at Wien's lambda",
        );
        let mut best = (0.0f64, 0.0f32);
        let mut l = lmax * 0.5;
        while l < lmax * 2.0 {
            let v = b.eval(l as f32);
            assert!(v <= 1.0 + 2e-7, "{t} K: {v} at {l}");
            if v > best.1 {
                best = (l, v);
            }
            l += 0.01;
        }
        assert_close(best.0 / lmax, 1.0, 2e-4, &format!("argmax at {t} K"));
        assert_eq!(b.max_value(), 1.0);
    }
}

#[test]
fn planck_law_absolute_value() {
    // B(500 nm, 5000 K) = 2hc²/λ⁵ / (exp(hc/λkT) − 1) ≈ 1.2107e13 W·sr⁻¹·m⁻³.
    let h = 6.62607015e-34f64;
    let c = 299792458.0f64;
    let k = 1.380649e-23f64;
    let l = 500e-9f64;
    let expect = 2.0 * h * c * c / l.powi(5) / ((h * c / (l * k * 5000.0)).exp() - 1.0);
    let got = pbrt::spectrum::blackbody(500.0, 5000.0) as f64;
    assert_close(got / expect, 1.0, 1e-5, "Planck");
    assert_eq!(pbrt::spectrum::blackbody(500.0, 0.0), 0.0);
    assert_eq!(pbrt::spectrum::blackbody(500.0, -3.0), 0.0);
}

#[test]
fn blackbody_at_2856k_is_illuminant_a() {
    // Illuminant A is a Planckian radiator at 2856 K on the 1968 scale
    // (c2 = 1.4388e-2 m·K; CIE 15:2004 §3.1), so its chromaticity is A's.
    let (x, y) = chromaticity(spectrum_to_xyz(&BlackbodySpectrum::new(2856.0)));
    assert_close(x, 0.44757, 3e-4, "x");
    assert_close(y, 0.40745, 3e-4, "y");
}

#[test]
fn daylight_reproduces_d65_and_d50() {
    // pbrt-v4 Spectra::D converts T to the CCT with 1.4388/1.4380; D(6500)
    // lands on D65's CCT 6504 K and D(5000) on D50's 5003 K.
    let (x, y) = chromaticity(spectrum_to_xyz(&daylight(6500.0)));
    assert_close(x, 0.31272, 3e-4, "D(6500) x");
    assert_close(y, 0.32903, 3e-4, "D(6500) y");
    let (x, y) = chromaticity(spectrum_to_xyz(&daylight(5000.0)));
    assert_close(x, 0.34567, 3e-4, "D(5000) x");
    assert_close(y, 0.35850, 3e-4, "D(5000) y");
    // Below 4000 K it is a (normalised) blackbody.
    let d = daylight(3000.0);
    let b = BlackbodySpectrum::new(3000.0 * 1.4388 / 1.4380);
    for l in [400.0, 555.0, 700.0] {
        assert_close(d.eval(l) as f64, b.eval(l) as f64, 1e-6, "D(3000)");
    }
}

// --- Wavelength sampling -----------------------------------------------------

/// The closed-form CDF of the visible density on [360, 830].
fn visible_cdf(l: f64) -> f64 {
    let t = |x: f64| (0.0072 * (x - 538.0)).tanh();
    (t(l) - t(360.0)) / (t(830.0) - t(360.0))
}

#[test]
fn visible_pdf_integrates_to_one() {
    // Midpoint rule with 47 000 intervals.
    let n = 47_000;
    let h = 470.0 / n as f64;
    let sum: f64 = (0..n)
        .map(|i| visible_wavelengths_pdf((360.0 + (i as f64 + 0.5) * h) as f32) as f64)
        .sum();
    assert_close(sum * h, 1.0, 1e-4, "integral of the visible pdf");
    assert_eq!(visible_wavelengths_pdf(359.9), 0.0);
    assert_eq!(visible_wavelengths_pdf(830.1), 0.0);
    // The sampler maps [0, 1] onto [360, 830].
    assert_close(sample_visible_wavelengths(0.0) as f64, 360.0, 0.05, "u = 0");
    assert_close(sample_visible_wavelengths(1.0) as f64, 830.0, 0.05, "u = 1");
}

#[test]
fn visible_samples_follow_the_pdf_chi_square() {
    // 200 000 samples of lane 0 into 47 bins of 10 nm; expected counts from
    // the midpoint-rule integral of the pdf over each bin. Critical value of
    // χ² with 46 degrees of freedom at significance 0.001: 81.48
    // (Wilson–Hilferty).
    let n = 200_000;
    let mut rng = SplitMix(7);
    let mut counts = [0u32; 47];
    for _ in 0..n {
        let w = SampledWavelengths::sample_visible(rng.next_f32());
        let bin = (((w[0] - 360.0) / 10.0) as usize).min(46);
        counts[bin] += 1;
    }
    let mut chi2 = 0.0;
    for (b, &c) in counts.iter().enumerate() {
        let lo = 360.0 + 10.0 * b as f64;
        let m = 1000;
        let p: f64 = (0..m)
            .map(|i| {
                visible_wavelengths_pdf((lo + (i as f64 + 0.5) * 10.0 / m as f64) as f32) as f64
            })
            .sum::<f64>()
            * 10.0
            / m as f64;
        let e = p * n as f64;
        chi2 += (c as f64 - e).powi(2) / e;
    }
    assert!(chi2 < 81.48, "chi-square {chi2}");
}

#[test]
fn visible_lanes_are_stratified() {
    // Lane i sits at CDF value (u + i/4) mod 1, and its pdf is the density.
    for u in [0.0f32, 0.1, 0.37, 0.74, 0.999] {
        let w = SampledWavelengths::sample_visible(u);
        for i in 0..4 {
            let mut up = u as f64 + i as f64 / 4.0;
            if up > 1.0 {
                up -= 1.0;
            }
            assert_close(visible_cdf(w[i] as f64), up, 2e-4, "lane CDF");
            assert_eq!(w.pdf()[i], visible_wavelengths_pdf(w[i]));
        }
    }
}

#[test]
fn uniform_sampling() {
    let w = SampledWavelengths::sample_uniform(0.25);
    assert_eq!(w.lambda(), &[477.5, 595.0, 712.5, 830.0]);
    let w = SampledWavelengths::sample_uniform(0.5);
    assert_eq!(w.lambda(), &[595.0, 712.5, 830.0, 477.5]);
    for i in 0..4 {
        assert_eq!(w.pdf()[i], 1.0 / 470.0);
    }
}

#[test]
fn sampled_to_xyz_is_an_unbiased_estimator() {
    // Average the 4-wavelength estimate over a stratified grid of u: it must
    // converge to the integral, for D65 under visible and uniform sampling.
    let d65 = named::get("stdillum-D65").unwrap();
    let exact = spectrum_to_xyz(d65);
    for visible in [true, false] {
        let m = 20_000;
        let mut acc = [0.0f64; 3];
        let mut acc_y = 0.0f64;
        for i in 0..m {
            let u = (i as f32 + 0.5) / m as f32;
            let w = if visible {
                SampledWavelengths::sample_visible(u)
            } else {
                SampledWavelengths::sample_uniform(u)
            };
            let s = d65.sample(&w);
            let xyz = s.to_xyz(&w);
            for c in 0..3 {
                acc[c] += xyz[c] as f64 / m as f64;
            }
            acc_y += s.y(&w) as f64 / m as f64;
        }
        for c in 0..3 {
            assert_close(acc[c], exact[c] as f64, 3e-3, "MC XYZ");
        }
        assert_close(acc_y, acc[1], 1e-6, "y() equals XYZ's Y");
    }
}

// --- SampledSpectrum arithmetic ---------------------------------------------

#[test]
fn sampled_spectrum_arithmetic() {
    let a = SampledSpectrum::new([1.0, 2.0, 3.0, 4.0]);
    let b = SampledSpectrum::new([0.5, 4.0, -1.0, 2.0]);
    assert_eq!((a + b).values, [1.5, 6.0, 2.0, 6.0]);
    assert_eq!((a - b).values, [0.5, -2.0, 4.0, 2.0]);
    assert_eq!((a * b).values, [0.5, 8.0, -3.0, 8.0]);
    assert_eq!((a / b).values, [2.0, 0.5, -3.0, 2.0]);
    assert_eq!((a * 2.0).values, [2.0, 4.0, 6.0, 8.0]);
    assert_eq!((2.0 * a).values, [2.0, 4.0, 6.0, 8.0]);
    assert_eq!((1.0 - a).values, [0.0, -1.0, -2.0, -3.0]);
    assert_eq!((a / 2.0).values, [0.5, 1.0, 1.5, 2.0]);
    assert_eq!((-a).values, [-1.0, -2.0, -3.0, -4.0]);
    let mut c = a;
    c += b;
    c -= b;
    c *= b;
    c /= b;
    assert_eq!(c, a);
    assert_eq!(a.average(), 2.5);
    assert_eq!(b.min_component_value(), -1.0);
    assert_eq!(b.max_component_value(), 4.0);
    assert_eq!(b.clamp(0.0, 1.0).values, [0.5, 1.0, 0.0, 1.0]);
    assert_eq!(b.clamp_zero().values, [0.5, 4.0, 0.0, 2.0]);
    assert_eq!(
        b.safe_sqrt().values,
        [0.5f32.sqrt(), 2.0, 0.0, 2.0f32.sqrt()]
    );
    assert!(b.sqrt().has_nans());
    assert_eq!(SampledSpectrum::splat(0.0).exp().values, [1.0; 4]);
    assert_eq!(a.powf(2.0).values, [1.0, 4.0, 9.0, 16.0]);
    assert_eq!(
        a.safe_div(SampledSpectrum::new([0.0, 2.0, 0.0, 1.0]))
            .values,
        [0.0, 1.0, 0.0, 4.0]
    );
    assert!(!SampledSpectrum::splat(0.0).is_nonzero());
    assert!(SampledSpectrum::new([0.0, 0.0, 1e-30, 0.0]).is_nonzero());
    assert_eq!(
        SampledSpectrum::lerp(0.25, a, b).values,
        [0.875, 2.5, 2.0, 3.5]
    );
    let corners = [
        SampledSpectrum::splat(0.0),
        SampledSpectrum::splat(1.0),
        SampledSpectrum::splat(2.0),
        SampledSpectrum::splat(3.0),
    ];
    assert_eq!(
        SampledSpectrum::bilerp([0.5, 0.5], &corners).values,
        [1.5; 4]
    );
    assert_eq!(a[2], 3.0);
}

#[test]
fn spectrum_enum_dispatch() {
    let w = SampledWavelengths::sample_uniform(0.1);
    let c: Spectrum = ConstantSpectrum::new(0.7).into();
    assert_eq!(c.sample(&w).values, [0.7; 4]);
    assert_eq!(c.max_value(), 0.7);
    let p: Spectrum = PiecewiseLinearSpectrum::new(vec![300.0, 900.0], vec![0.0, 6.0])
        .unwrap()
        .into();
    let s = p.sample(&w);
    for i in 0..4 {
        assert!((s[i] - (w[i] - 300.0) / 100.0).abs() < 1e-4);
        assert_eq!(s[i], p.eval(w[i]));
    }
    assert_eq!(p.max_value(), 6.0);
    let bb: Spectrum = BlackbodySpectrum::new(4000.0).into();
    assert_eq!(bb.sample(&w)[1], bb.eval(w[1]));
    let normalized =
        PiecewiseLinearSpectrum::from_interleaved(&[400.0, 2.0, 700.0, 2.0], true).unwrap();
    assert_close(spectrum_to_y(&normalized) as f64, 1.0, 1e-5, "normalized Y");
    // A spectrum with zero luminance cannot be normalised.
    assert!(PiecewiseLinearSpectrum::from_interleaved(&[300.0, 0.0, 900.0, 0.0], true).is_none());
}

// --- .spd files --------------------------------------------------------------

/// A scratch folder (removed when the guard is dropped) holding `name` with
/// `contents`, and that file's path.
fn temp_file(name: &str, contents: &str) -> (common::TestDir, std::path::PathBuf) {
    let dir = common::temp_dir("spectrum-test");
    let p = dir.join(name);
    std::fs::write(&p, contents).unwrap();
    (dir, p)
}

#[test]
fn read_spd_with_comments() {
    let (_dir, p) = temp_file(
        "ok.spd",
        "# a measured spectrum\n400 0.5 # blue\n\n500\t1.0\n# trailer\n600 2.5e-1\n",
    );
    let s = read_spd_file(&p).unwrap();
    assert_eq!(s.lambdas(), &[400.0, 500.0, 600.0]);
    assert_eq!(s.values(), &[0.5, 1.0, 0.25]);
    assert_eq!(s.eval(450.0), 0.75);
    assert_eq!(s.eval(399.0), 0.0, "no extension to the visible range");
    // No trailing newline: the last number still counts.
    assert_eq!(parse_spd("400 1 500 2", "x").unwrap().values(), &[1.0, 2.0]);
}

#[test]
fn read_spd_errors_use_pbrt_messages() {
    let missing = std::env::temp_dir().join("pbrt-rs-no-such-file.spd");
    let e = read_spd_file(&missing).unwrap_err();
    assert_eq!(e, SpdError::Open(missing.display().to_string()));
    assert_eq!(
        e.to_string(),
        format!("{}: unable to open file", missing.display())
    );

    let e = parse_spd("# nothing\n", "f.spd").unwrap_err();
    assert_eq!(e.to_string(), "f.spd: unable to read spectrum file.");
    let e = parse_spd("400 1\n500\n", "f.spd").unwrap_err();
    assert_eq!(e.to_string(), "f.spd: extra value found in spectrum file.");
    let e = parse_spd("400 1\n500 2\n450 3\n", "f.spd").unwrap_err();
    assert_eq!(
        e.to_string(),
        "f.spd: spectrum file invalid: at 2'th entry, wavelengths aren't increasing: 500.000000 >= 450.000000."
    );
    let e = parse_spd("400 1\n500 x\n", "f.spd").unwrap_err();
    assert_eq!(
        e.to_string(),
        "f.spd: unexpected character \"x\" found at line 2."
    );
    let e = parse_spd("400 1e\n", "f.spd").unwrap_err();
    assert_eq!(e.to_string(), "f.spd: unable to parse float value \"1e\"");
    let e = parse_spd("400 1\n500 1\n500 2\n", "f.spd").unwrap_err();
    assert!(matches!(e, SpdError::NotIncreasing { index: 2, .. }));
}

#[test]
fn inner_product_of_constant_and_closure() {
    // <1, y-bar> is the Y integral itself; a closure works as a spectrum.
    let one = ConstantSpectrum::new(1.0);
    assert_close(
        inner_product(&one, cie::y()) as f64,
        CIE_Y_INTEGRAL as f64,
        1e-3,
        "<1, y>",
    );
    let ramp = |l: f32| (l - 360.0) / 470.0;
    // Σ_{k=0}^{470} k/470 = 471/2.
    assert_close(inner_product(&one, &ramp) as f64, 235.5, 1e-3, "<1, ramp>");
    assert_eq!(ramp.eval(830.0), 1.0);
}

// --- RGB spectra (semantics; the coefficient tables are tested in color) ----

use pbrt::color::rgb2spec::RgbSigmoidPolynomial;
use pbrt::spectrum::{
    spectrum_to_photometric, DenselySampledSpectrum, RgbAlbedoSpectrum, RgbIlluminantSpectrum,
    RgbUnboundedSpectrum,
};
use std::sync::Arc;

#[test]
fn rgb_albedo_stays_in_unit_interval_and_under_max_value() {
    let mut rng = SplitMix(11);
    for _ in 0..2000 {
        let c = [
            (rng.next_f32() - 0.5) * 2e-3,
            (rng.next_f32() - 0.5) * 2.0,
            (rng.next_f32() - 0.5) * 400.0,
        ];
        let s = RgbAlbedoSpectrum::new([0.5; 3], |_| RgbSigmoidPolynomial::new(c[0], c[1], c[2]));
        let m = s.max_value();
        for l in (360..=830).step_by(5) {
            let v = s.eval(l as f32);
            assert!((0.0..=1.0).contains(&v), "{c:?} at {l}: {v}");
            assert!(v <= m + 1e-6, "{c:?} at {l}: {v} > max {m}");
        }
    }
}

#[test]
fn rgb_illuminant_is_scaled_sigmoid_times_illuminant() {
    let d65 = Arc::new(DenselySampledSpectrum::from_spectrum(
        named::get("stdillum-D65").unwrap(),
    ));
    // A flat sigmoid (1/2) with rgb (1,1,1): scale 2 · 1/2 · D65 = D65.
    let s = RgbIlluminantSpectrum::new([1.0; 3], |_| RgbSigmoidPolynomial::default(), d65.clone());
    assert_eq!(s.scale, 2.0);
    let a = spectrum_to_xyz(&s);
    let b = spectrum_to_xyz(&*d65);
    for c in 0..3 {
        assert_close(a[c] as f64, b[c] as f64, 1e-6, "XYZ");
    }
    assert_close(s.max_value() as f64, d65.max_value() as f64, 1e-6, "max");
    // Photometric power counts only the illuminant (pbrt-v4 SpectrumToPhotometric).
    let dim = Spectrum::RgbIlluminant(RgbIlluminantSpectrum::new(
        [0.1, 0.0, 0.0],
        |_| RgbSigmoidPolynomial::new(0.0, 0.0, -3.0),
        d65.clone(),
    ));
    assert_close(
        spectrum_to_photometric(&dim) as f64,
        inner_product(&*d65, cie::y()) as f64,
        1e-3,
        "photometric",
    );
    let w = SampledWavelengths::sample_visible(0.3);
    let sampled = dim.sample(&w);
    for i in 0..4 {
        assert_close(
            sampled[i] as f64,
            dim.eval(w[i]) as f64,
            1e-6,
            "sample = eval",
        );
    }
    // Unbounded: values scale with the RGB's maximum.
    let u = RgbUnboundedSpectrum::new([3.0, 0.0, 0.0], |_| RgbSigmoidPolynomial::default());
    assert_eq!(u.scale, 6.0);
    assert_eq!(u.eval(500.0), 3.0);
}

// --- Ported from pbrt-v4's util/spectrum_test.cpp ---------------------------

#[test]
fn blackbody_radiance_reference_values() {
    // Radiances from spectralcalc.com's blackbody calculator, as pbrt-v4's
    // test uses them: (λ nm, T K, W·sr⁻¹·m⁻³).
    for (l, t, le) in [
        (483.0, 6000.0, 3.1849e13),
        (600.0, 6000.0, 2.86772e13),
        (500.0, 3700.0, 1.59845e12),
        (600.0, 4500.0, 7.46497e12),
    ] {
        let v = pbrt::spectrum::blackbody(l, t) as f64;
        assert!(
            (v - le).abs() / le < 1e-3,
            "B({l}, {t}) = {v}, expected {le}"
        );
    }
    for t in [2700.0f32, 3000.0, 4500.0, 5600.0, 6000.0] {
        let lmax = BlackbodySpectrum::WIEN_B / t * 1e9;
        let b = |l: f32| pbrt::spectrum::blackbody(l, t);
        assert!(
            b(0.99 * lmax) < b(lmax) && b(lmax) > b(1.01 * lmax),
            "{t} K"
        );
    }
}

#[test]
fn max_values() {
    assert_eq!(
        Spectrum::Constant(ConstantSpectrum::new(2.5)).max_value(),
        2.5
    );
    let p = PiecewiseLinearSpectrum::new(
        vec![300.0, 380.0, 510.0, 662.0, 700.0],
        vec![1.5, 2.6, 10.1, 5.3, 7.7],
    )
    .unwrap();
    assert_eq!(p.max_value(), 10.1);
    let bb = BlackbodySpectrum::new(5000.0);
    let d = DenselySampledSpectrum::from_spectrum(&bb);
    assert!((d.max_value() - 1.0).abs() < 1e-4, "{}", d.max_value());
}

#[test]
fn constant_spectrum_xyz_under_uniform_sampling() {
    // XYZ of a unit spectrum is about (1, 1, 1) for the 1931 functions.
    let n = 100;
    let mut sum = [0.0f64; 3];
    for i in 0..n {
        let u = (i as f32 + 0.5) / n as f32;
        let w = SampledWavelengths::sample_uniform_range(u, 360.0, 830.0);
        let xyz = SampledSpectrum::splat(1.0).to_xyz(&w);
        for c in 0..3 {
            sum[c] += xyz[c] as f64 / n as f64;
        }
    }
    for c in sum {
        assert!((c - 1.0).abs() < 0.035, "{sum:?}");
    }
}

#[test]
fn visible_sampling_integrates_y_bar() {
    // ∫ȳ by importance sampling with the visible pdf: 1000 stratified
    // samples reach CIE_Y_INTEGRAL to 1e-3.
    let n = 1000;
    let mut sum = 0.0f64;
    for i in 0..n {
        let u = (i as f32 + 0.5) / n as f32;
        let l = sample_visible_wavelengths(u);
        let p = visible_wavelengths_pdf(l);
        if p > 0.0 {
            sum += (cie::y().eval(l) / p) as f64;
        }
    }
    let y = sum / n as f64;
    assert!(
        (y - CIE_Y_INTEGRAL as f64).abs() / (CIE_Y_INTEGRAL as f64) < 1e-3,
        "{y}"
    );
}

