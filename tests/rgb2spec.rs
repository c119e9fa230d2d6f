//! Tests of the RGB-to-spectrum tables (spec §1.5, §6): the sigmoid
//! polynomial against its closed form, the optimiser by an independent round
//! trip RGB → coefficients → spectrum → XYZ → RGB, the table file loader on
//! corrupt input, and the `rgb2spec_opt` command line.

mod common;

use pbrt::color::rgb2spec::{
    sigmoid, Rgb2SpecGamut, RgbSigmoidPolynomial, RgbToSpectrumTable, TableError,
};
use pbrt::color::rgb2spec_cie::*;
use pbrt::tools::rgb2spec_opt::{cie_interp, optimize, GamutData};
use std::process::Command;
use std::sync::OnceLock;

fn close(a: f32, b: f32, tol: f32) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn sigmoid_closed_form_and_limits() {
    assert_eq!(sigmoid(0.0), 0.5);
    assert!(close(sigmoid(1.0), 0.5 + 1.0 / (2.0 * 2f32.sqrt()), 1e-7));
    assert!(close(sigmoid(-1.0), 0.5 - 1.0 / (2.0 * 2f32.sqrt()), 1e-7));
    assert!(close(sigmoid(3.0), 0.5 + 3.0 / (2.0 * 10f32.sqrt()), 1e-7));
    assert_eq!(sigmoid(f32::INFINITY), 1.0);
    assert_eq!(sigmoid(f32::NEG_INFINITY), 0.0);
    assert!(close(sigmoid(1e6), 1.0, 1e-6) && close(sigmoid(-1e6), 0.0, 1e-6));
    // s(x) + s(-x) = 1 and s is increasing.
    let mut prev = 0.0;
    for i in -200..=200 {
        let x = i as f32 * 0.25;
        assert!(close(sigmoid(x) + sigmoid(-x), 1.0, 1e-6));
        assert!(sigmoid(x) >= prev);
        prev = sigmoid(x);
    }
}

#[test]
fn polynomial_evaluate_and_max_value() {
    // x(λ) = 1e-4 λ² - 0.1 λ + 20; at 500 nm x = 25 - 50 + 20 = -5.
    let p = RgbSigmoidPolynomial::new(1e-4, -0.1, 20.0);
    assert!(close(
        p.evaluate(500.0),
        0.5 - 5.0 / (2.0 * 26f32.sqrt()),
        1e-5
    ));
    // A downward parabola peaking at 550 nm with value 2 there:
    // -1e-4 (λ - 550)² + 2 = -1e-4 λ² + 0.11 λ - 28.25.
    let q = RgbSigmoidPolynomial::new(-1e-4, 0.11, -28.25);
    assert!(close(q.max_value(), sigmoid(2.0), 1e-4));
    // Increasing over the range (vertex at 200 nm, outside): the maximum is at 830.
    let r = RgbSigmoidPolynomial::new(1e-5, -0.004, 0.0);
    assert_eq!(r.max_value(), r.evaluate(830.0));
    // Constant polynomial with infinite constant: pbrt-v4's black and white.
    let black = RgbSigmoidPolynomial::new(0.0, 0.0, f32::NEG_INFINITY);
    let white = RgbSigmoidPolynomial::new(0.0, 0.0, f32::INFINITY);
    assert_eq!(black.evaluate(550.0), 0.0);
    assert_eq!(white.evaluate(550.0), 1.0);
    assert_eq!(white.max_value(), 1.0);
}

#[test]
fn carried_cie_data_matches_the_standard() {
    // CIE 1931 2° observer spot values (CIE 15:2004): ȳ(555) = 1.0,
    // x̄(600) = 1.0622, z̄(450) = 1.77211, x̄(360) = 0.0001299.
    let at = |nm: usize| (nm - 360) / 5;
    assert_eq!(CIE_Y[at(555)], 1.0);
    assert_eq!(CIE_X[at(600)], 1.0622);
    assert!((CIE_Z[at(450)] - 1.77211).abs() < 1e-5);
    assert_eq!(CIE_X[0], 0.0001299);
    // CIE D65 relative SPD is 100 at 560 nm (normalisation point).
    assert!((ILLUM_D65[at(560)] - 100.0).abs() < 0.5);
}

/// XYZ → RGB of the spectrum `s` under the gamut's illuminant, integrated
/// independently of the optimiser: trapezoid rule at 0.1 nm over the linearly
/// interpolated 5 nm data.
fn spectrum_to_rgb(g: &GamutData, s: impl Fn(f64) -> f64) -> [f64; 3] {
    let n = 4700;
    let h = (CIE_LAMBDA_MAX - CIE_LAMBDA_MIN) / n as f64;
    let mut xyz = [0.0; 3];
    for i in 0..=n {
        let l = CIE_LAMBDA_MIN + i as f64 * h;
        let w = if i == 0 || i == n { 0.5 * h } else { h };
        let v = s(l) * cie_interp(&g.illuminant, l) * w;
        xyz[0] += cie_interp(&CIE_X, l) * v;
        xyz[1] += cie_interp(&CIE_Y, l) * v;
        xyz[2] += cie_interp(&CIE_Z, l) * v;
    }
    let m = g.xyz_to_rgb;
    [0, 1, 2].map(|r| m[r][0] * xyz[0] + m[r][1] * xyz[1] + m[r][2] * xyz[2])
}

fn srgb16() -> &'static RgbToSpectrumTable {
    static T: OnceLock<RgbToSpectrumTable> = OnceLock::new();
    T.get_or_init(|| optimize(Rgb2SpecGamut::Srgb, 16, false).expect("optimiser"))
}

/// Max and mean |RGB - roundtrip(RGB)| over a grid of `n` steps per axis on
/// [lo, hi]³.
fn round_trip_error(t: &RgbToSpectrumTable, lo: f64, hi: f64, n: usize) -> (f64, f64) {
    let g = GamutData::new(t.gamut());
    let (mut max, mut sum, mut count) = (0.0f64, 0.0, 0usize);
    for a in 0..=n {
        for b in 0..=n {
            for c in 0..=n {
                let v = |k: usize| lo + (hi - lo) * k as f64 / n as f64;
                let rgb = [v(a), v(b), v(c)];
                let p = t.eval(rgb.map(|x| x as f32));
                let back = spectrum_to_rgb(&g, |l| p.evaluate(l as f32) as f64);
                for k in 0..3 {
                    let e = (back[k] - rgb[k]).abs();
                    max = max.max(e);
                    sum += e;
                }
                count += 3;
            }
        }
    }
    (max, sum / count as f64)
}

#[test]
fn round_trip_srgb_res16() {
    let (max, mean) = round_trip_error(srgb16(), 0.1, 0.9, 16);
    eprintln!("sRGB res 16 round trip on [0.1,0.9]^3: max {max:.3e} mean {mean:.3e}");
    // The error is that of trilinear interpolation of the coefficients
    // between nodes 1/15 apart (the nodes themselves are exact to the
    // optimiser's tolerance, see `table_nodes_reproduce_their_colour`).
    // Measured: max 8.9e-3, mean 2.4e-3; the bounds allow twice that. The
    // interpolation error falls as h², so res 64 (h = 1/63) is ~16x smaller,
    // which `round_trip_srgb_res64` checks against the 1e-3.
    assert!(max < 2e-2, "max error {max}");
    assert!(mean < 5e-3, "mean error {mean}");
}

#[test]
fn table_nodes_reproduce_their_colour() {
    // At a table node the lookup returns the optimised coefficients, whose
    // spectrum must give back the node's RGB (the optimiser's own residual
    // threshold: squared CIELAB error < 1e-6).
    let t = srgb16();
    let g = GamutData::new(Rgb2SpecGamut::Srgb);
    let res = t.resolution();
    let z = t.z_nodes();
    let mut max = 0.0f64;
    // Interior nodes only: at the gamut edge (a component 0 or 1) no
    // reflectance reaches the colour exactly.
    for k in [res / 2, 3 * res / 4] {
        for j in 2..res - 2 {
            for i in 2..res - 2 {
                let b = z[k] as f64;
                let rgb = [
                    b,
                    i as f64 / (res - 1) as f64 * b,
                    j as f64 / (res - 1) as f64 * b,
                ];
                let e = t.entry(0, k, j, i).unwrap();
                let p = RgbSigmoidPolynomial::new(e[0], e[1], e[2]);
                let back = spectrum_to_rgb(&g, |l| p.evaluate(l as f32) as f64);
                for c in 0..3 {
                    max = max.max((back[c] - rgb[c]).abs());
                }
            }
        }
    }
    eprintln!("sRGB res 16 node error: {max:.3e}");
    assert!(max < 1e-3, "node error {max}");
}

#[test]
fn round_trip_srgb_res64() {
    let t = optimize(Rgb2SpecGamut::Srgb, 64, false).unwrap();
    let (max, mean) = round_trip_error(&t, 0.05, 0.95, 30);
    eprintln!("sRGB res 64 round trip on [0.05,0.95]^3: max {max:.3e} mean {mean:.3e}");
    assert!(max < 1e-3, "max error {max}");
}

#[test]
fn uniform_rgb_gives_constant_spectrum() {
    // s((v - 1/2) / sqrt(v (1 - v))) = v exactly.
    let t = srgb16();
    for i in 0..=20 {
        let v = i as f32 / 20.0;
        let p = t.eval([v, v, v]);
        for l in [360.0, 500.0, 830.0] {
            assert!(close(p.evaluate(l), v, 1e-6), "{v} -> {}", p.evaluate(l));
        }
    }
}

#[test]
fn albedo_spectra_stay_in_unit_interval() {
    let t = srgb16();
    let n = 12;
    for a in 0..=n {
        for b in 0..=n {
            for c in 0..=n {
                let rgb = [a, b, c].map(|x| x as f32 / n as f32);
                let p = t.eval(rgb);
                assert!(p.max_value() <= 1.0 && p.max_value() >= 0.0, "{rgb:?}");
                for l in (360..=830).step_by(5) {
                    let v = p.evaluate(l as f32);
                    assert!((0.0..=1.0).contains(&v), "{rgb:?} at {l}: {v}");
                }
            }
        }
    }
    // Out-of-range input is clamped, never a panic.
    for rgb in [[-1.0, 0.5, 2.0], [f32::NAN, 0.2, 0.1], [f32::INFINITY; 3]] {
        let v = t.eval(rgb).evaluate(550.0);
        assert!((0.0..=1.0).contains(&v));
    }
}

#[test]
fn optimiser_is_deterministic_and_file_round_trips() {
    let a = optimize(Rgb2SpecGamut::DciP3, 6, false).unwrap();
    let b = optimize(Rgb2SpecGamut::DciP3, 6, false).unwrap();
    assert_eq!(a.to_bytes(), b.to_bytes());
    let bytes = a.to_bytes();
    assert_eq!(bytes.len(), RgbToSpectrumTable::file_len(6));
    assert_eq!(&bytes[..8], b"RGB2SPEC");
    let back = RgbToSpectrumTable::from_bytes(&bytes).unwrap();
    assert_eq!(back, a);
    assert_eq!(back.gamut(), Rgb2SpecGamut::DciP3);
}

#[test]
fn loader_rejects_corrupt_files() {
    // Small resolutions make the warm-started sweep diverge for some gamuts
    // (pbrt-v4's tool aborts there too); XYZ converges at 4.
    let good = optimize(Rgb2SpecGamut::Xyz, 4, false).unwrap().to_bytes();
    // Every truncation is an error, never a panic.
    for len in 0..good.len() {
        assert!(
            RgbToSpectrumTable::from_bytes(&good[..len]).is_err(),
            "length {len}"
        );
    }
    assert!(matches!(
        RgbToSpectrumTable::from_bytes(&good[..good.len() - 1]),
        Err(TableError::Truncated { .. })
    ));
    let mut long = good.clone();
    long.push(0);
    assert!(matches!(
        RgbToSpectrumTable::from_bytes(&long),
        Err(TableError::TooLong { .. })
    ));
    let patch = |at: usize, v: &[u8]| {
        let mut b = good.clone();
        b[at..at + v.len()].copy_from_slice(v);
        RgbToSpectrumTable::from_bytes(&b)
    };
    assert_eq!(patch(0, b"X"), Err(TableError::BadMagic));
    assert_eq!(
        patch(8, &2u32.to_le_bytes()),
        Err(TableError::BadVersion(2))
    );
    assert_eq!(
        patch(12, &1u32.to_le_bytes()),
        Err(TableError::BadResolution(1))
    );
    assert_eq!(
        patch(12, &u32::MAX.to_le_bytes()),
        Err(TableError::BadResolution(u32::MAX))
    );
    assert!(matches!(
        patch(12, &5u32.to_le_bytes()),
        Err(TableError::Truncated { .. })
    ));
    assert_eq!(patch(16, &7u32.to_le_bytes()), Err(TableError::BadGamut(7)));
    assert_eq!(patch(20, &0.5f32.to_le_bytes()), Err(TableError::BadZNodes));
    assert_eq!(
        patch(20, &f32::NAN.to_le_bytes()),
        Err(TableError::BadZNodes)
    );
    assert_eq!(
        patch(20 + 16 + 4, &f32::INFINITY.to_le_bytes()),
        Err(TableError::NonFinite { index: 1 })
    );
    let err = RgbToSpectrumTable::load(std::path::Path::new("/nonexistent/table.bin")).unwrap_err();
    assert!(err.contains("/nonexistent/table.bin"), "{err}");
    // Messages are readable.
    assert!(TableError::BadMagic
        .to_string()
        .contains("not an RGB-to-spectrum table"));
}

#[test]
fn gamut_names_are_pbrt_v4s() {
    let names: Vec<_> = Rgb2SpecGamut::ALL.iter().map(|g| g.name()).collect();
    assert_eq!(
        names,
        [
            "sRGB",
            "eRGB",
            "XYZ",
            "ProPhotoRGB",
            "ACES2065_1",
            "REC2020",
            "DCI_P3"
        ]
    );
    assert_eq!(Rgb2SpecGamut::from_name("srgb"), Some(Rgb2SpecGamut::Srgb));
    assert_eq!(
        Rgb2SpecGamut::from_name("dci_p3"),
        Some(Rgb2SpecGamut::DciP3)
    );
    assert_eq!(Rgb2SpecGamut::from_name("P3"), None);
}

fn tool() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rgb2spec_opt"))
}

#[test]
fn tool_usage_errors() {
    let out = tool().output().unwrap();
    assert_eq!(out.status.code(), Some(255));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.starts_with("Syntax: rgb2spec_opt <resolution> <output> [<gamut>]"),
        "{text}"
    );
    assert!(text.contains("sRGB,eRGB,XYZ,ProPhotoRGB,ACES2065_1,REC2020,DCI_P3"));

    let dir = common::temp_dir("rgb2spec-test");
    let file = dir.join("t.bin");

    let out = tool()
        .args(["8", file.to_str().unwrap(), "bogus"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(255));
    assert!(String::from_utf8_lossy(&out.stderr).contains("Could not parse gamut `bogus'!"));

    for bad in ["0", "abc", "1", "-3"] {
        let out = tool().args([bad, file.to_str().unwrap()]).output().unwrap();
        assert_eq!(out.status.code(), Some(255), "{bad}");
        assert!(
            String::from_utf8_lossy(&out.stdout).contains("Invalid resolution!"),
            "{bad}"
        );
    }
    assert!(!file.exists());

    let out = tool()
        .args(["4", "/nonexistent/dir/t.bin", "XYZ"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(255));
    assert!(String::from_utf8_lossy(&out.stderr).contains("Could not create file!"));

    let out = tool()
        .args(["5", file.to_str().unwrap(), "dci_p3"])
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("Optimizing dci_p3 spectra..."));
    let t = RgbToSpectrumTable::load(&file).unwrap();
    assert_eq!((t.gamut(), t.resolution()), (Rgb2SpecGamut::DciP3, 5));
}

#[test]
fn cache_generates_loads_and_repairs() {
    use pbrt::color::rgb2spec::cache_file_name;
    // The cache folder itself starts missing, inside a scratch folder.
    let scratch = common::temp_dir("rgb2spec-cache");
    let dir = scratch.join("cache");
    let path = dir.join(cache_file_name(Rgb2SpecGamut::Xyz, 4));
    assert_eq!(path.file_name().unwrap(), "XYZ-4.v1.rgb2spec");
    // Missing folder and file: optimised and written.
    let a = RgbToSpectrumTable::load_or_generate(&dir, Rgb2SpecGamut::Xyz, 4).unwrap();
    assert_eq!(RgbToSpectrumTable::load(&path).unwrap(), a);
    // Present: loaded as is (a marker value in the file survives).
    let mut bytes = std::fs::read(&path).unwrap();
    let last = bytes.len() - 4;
    bytes[last..].copy_from_slice(&123.5f32.to_le_bytes());
    std::fs::write(&path, &bytes).unwrap();
    let b = RgbToSpectrumTable::load_or_generate(&dir, Rgb2SpecGamut::Xyz, 4).unwrap();
    assert_eq!(b.entry(2, 3, 3, 3).unwrap()[2], 123.5);
    // Corrupt: regenerated and repaired on disk.
    std::fs::write(&path, b"RGB2SPEC garbage").unwrap();
    let c = RgbToSpectrumTable::load_or_generate(&dir, Rgb2SpecGamut::Xyz, 4).unwrap();
    assert_eq!(c, a);
    assert_eq!(RgbToSpectrumTable::load(&path).unwrap(), a);
}

/// The indexed z-node search gives what pbrt-v4's FindInterval (a binary search) gives: the
/// largest i in [0, res-2] with z_nodes[i] < z, or 0. Checked at every node, one ulp either
/// side of it, the ends, and a dense sweep, for the resolutions the tests use.
#[test]
fn z_interval_matches_binary_search() {
    for res in [2usize, 3, 5, 16, 64, 300] {
        let z_nodes: Vec<f32> = (0..res)
            .map(|i| {
                let s = |x: f64| x * x * (3.0 - 2.0 * x);
                s(s(i as f64 / (res - 1) as f64)) as f32
            })
            .collect();
        let t = RgbToSpectrumTable::from_parts(Rgb2SpecGamut::Srgb, res, z_nodes.clone(), &vec![0.0; 9 * res * res * res])
            .expect("table");
        let reference = |z: f32| z_nodes[..res - 1].partition_point(|&n| n < z).saturating_sub(1);
        let mut zs: Vec<f32> = vec![0.0, 1.0, f32::MIN_POSITIVE, 1.0 - f32::EPSILON];
        for &n in &z_nodes {
            zs.extend([n, n.next_up(), n.next_down()]);
        }
        zs.extend((0..=20_000).map(|k| k as f32 / 20_000.0));
        for z in zs.into_iter().filter(|z| (0.0..=1.0).contains(z)) {
            assert_eq!(t.z_interval(z), reference(z), "res {res}, z {z:e}");
        }
    }
}

/// The optimised lookup (one reciprocal, stepped z search, weighted corner sum) gives what
/// pbrt-v4's formulation gives: x = c·(res-1)/z with a division per coordinate, a binary
/// search for z, and three nested lerps, written out here from the table's own entries.
/// Checked on random RGB, on ties between the largest components, on the faces of the
/// cube and on out-of-range input (clamped). Tolerance: a few f32 ulps of the coefficients.
#[test]
fn lookup_matches_the_textbook_trilinear_formula() {
    let t = srgb16();
    let res = t.resolution();
    let zn = t.z_nodes();
    // Returns the coefficients and, per coefficient, the largest magnitude among the eight
    // corners (the scale of the rounding error of any interpolation formula).
    let reference = |rgb: [f32; 3]| -> ([f32; 3], [f32; 3]) {
        let rgb = rgb.map(|v| if v >= 0.0 { v.min(1.0) } else { 0.0 });
        if rgb[0] == rgb[1] && rgb[1] == rgb[2] {
            let c2 = (rgb[0] - 0.5) / (rgb[0] * (1.0 - rgb[0])).sqrt();
            return ([0.0, 0.0, c2], [0.0, 0.0, c2.abs()]);
        }
        let maxc = if rgb[0] > rgb[1] {
            if rgb[0] > rgb[2] { 0 } else { 2 }
        } else if rgb[1] > rgb[2] {
            1
        } else {
            2
        };
        let z = rgb[maxc];
        let x = rgb[(maxc + 1) % 3] * (res - 1) as f32 / z;
        let y = rgb[(maxc + 2) % 3] * (res - 1) as f32 / z;
        let xi = (x as usize).min(res - 2);
        let yi = (y as usize).min(res - 2);
        let zi = zn[..res - 1].partition_point(|&n| n < z).saturating_sub(1);
        let (dx, dy) = (x - xi as f32, y - yi as f32);
        let dz = (z - zn[zi]) / (zn[zi + 1] - zn[zi]);
        let lerp = |t: f32, a: f32, b: f32| (1.0 - t) * a + t * b;
        let co = |i: usize, ox: usize, oy: usize, oz: usize| t.entry(maxc, zi + oz, yi + oy, xi + ox).unwrap()[i];
        let value = std::array::from_fn(|i| {
            lerp(
                dz,
                lerp(dy, lerp(dx, co(i, 0, 0, 0), co(i, 1, 0, 0)), lerp(dx, co(i, 0, 1, 0), co(i, 1, 1, 0))),
                lerp(dy, lerp(dx, co(i, 0, 0, 1), co(i, 1, 0, 1)), lerp(dx, co(i, 0, 1, 1), co(i, 1, 1, 1))),
            )
        });
        let scale = std::array::from_fn(|i| {
            (0..8).map(|k| co(i, k & 1, (k >> 1) & 1, k >> 2).abs()).fold(0.0f32, f32::max)
        });
        (value, scale)
    };
    let mut s = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 40) as f32 / (1u64 << 24) as f32
    };
    let mut cases: Vec<[f32; 3]> = (0..20_000).map(|_| [next(), next(), next()]).collect();
    for _ in 0..2000 {
        let (a, b) = (next(), next() * 0.9);
        cases.extend([[a, a, b], [a, b, a], [b, a, a], [1.0, b, a * b], [a, 0.0, b], [1.5, a, -0.25], [f32::NAN, a, b]]);
    }
    for rgb in cases {
        let p = t.eval(rgb);
        let got = [p.c0, p.c1, p.c2];
        let (want, scale) = reference(rgb);
        for i in 0..3 {
            // x·((res-1)/z) against x·(res-1)/z moves dx by an ulp or two, which moves the
            // result by that much of a corner difference; 16 ulps of the corners' scale.
            let tol = 16.0 * f32::EPSILON * scale[i];
            assert!(
                (got[i] - want[i]).abs() <= tol,
                "rgb {rgb:?}: coefficient {i} is {} but the textbook lookup gives {}",
                got[i],
                want[i]
            );
        }
        // And the 4-wide evaluation agrees with the scalar one.
        let l = [380.0 + 400.0 * next(), 450.0, 555.5, 829.0];
        let v4 = p.evaluate4(l);
        for k in 0..4 {
            assert!((v4[k] - p.evaluate(l[k])).abs() <= 2e-7, "evaluate4 at {} nm", l[k]);
        }
    }
}
