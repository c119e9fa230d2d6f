//! Tests of `pbrt::color` (colour spaces, encodings, white balance) against
//! independent truth: the published primaries and white points of
//! ITU-R BT.709 / IEC 61966-2-1 (sRGB), SMPTE EG 432-1 (P3-D65), ITU-R
//! BT.2020 and SMPTE ST 2065-1 (ACES); the matrices those standards (and
//! ITU-R BT.2087) publish; the sRGB curve's defining constants; pbrt-v4's
//! documented name parsing; and algebraic identities.

use pbrt::color::colorspace::{xyz_from_xyy, xyz_to_xy};
use pbrt::color::encoding::ColorEncodingError;
use pbrt::color::encoding::{linear_to_srgb, linear_to_srgb8, srgb8_to_linear, srgb_to_linear};
use pbrt::color::white_balance::{LMS_FROM_XYZ, XYZ_FROM_LMS};
use pbrt::color::{
    convert_rgb_color_space, white_balance, ColorEncoding, NamedColorSpace, RgbColorSpace,
    SquareMatrix3,
};
use pbrt::spectrum::{named, spectrum_to_xyz, SampledSpectrum, SampledWavelengths};

fn assert_close(a: f64, b: f64, tol: f64, what: &str) {
    assert!((a - b).abs() <= tol, "{what}: {a} vs {b} (tolerance {tol})");
}

fn assert_matrix(m: &SquareMatrix3, want: [[f64; 3]; 3], tol: f64, what: &str) {
    for (i, (row, wrow)) in m.m.iter().zip(&want).enumerate() {
        for (j, (&v, &w)) in row.iter().zip(wrow).enumerate() {
            assert_close(v as f64, w, tol, &format!("{what}[{i}][{j}]"));
        }
    }
}

const IDENTITY: [[f64; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
const D65_XY: [f64; 2] = [0.3127, 0.3290];

fn all_spaces() -> [&'static RgbColorSpace; 4] {
    [
        RgbColorSpace::srgb(),
        RgbColorSpace::dci_p3(),
        RgbColorSpace::rec2020(),
        RgbColorSpace::aces2065_1(),
    ]
}

/// The chromaticities of RGB (1,0,0), (0,1,0), (0,0,1) and (1,1,1) through
/// the space's matrix must be the published primaries and white.
fn check_space(cs: &RgbColorSpace, prim: [[f64; 2]; 3], white: [f64; 2], wtol: f64, name: &str) {
    for (k, p) in prim.iter().enumerate() {
        let mut rgb = [0.0f32; 3];
        rgb[k] = 1.0;
        let xy = xyz_to_xy(cs.to_xyz(rgb));
        assert_close(xy[0] as f64, p[0], 1e-5, &format!("{name} primary {k} x"));
        assert_close(xy[1] as f64, p[1], 1e-5, &format!("{name} primary {k} y"));
    }
    let w = xyz_to_xy(cs.to_xyz([1.0; 3]));
    assert_close(w[0] as f64, white[0], wtol, &format!("{name} white x"));
    assert_close(w[1] as f64, white[1], wtol, &format!("{name} white y"));
    assert_close(cs.w[0] as f64, white[0], wtol, &format!("{name} w x"));
    assert_close(cs.w[1] as f64, white[1], wtol, &format!("{name} w y"));
}

#[test]
fn srgb_primaries_and_white() {
    check_space(
        RgbColorSpace::srgb(),
        [[0.64, 0.33], [0.30, 0.60], [0.15, 0.06]],
        D65_XY,
        1e-4,
        "sRGB",
    );
}

#[test]
fn dci_p3_primaries_and_white() {
    // SMPTE EG 432-1 P3-D65.
    check_space(
        RgbColorSpace::dci_p3(),
        [[0.680, 0.320], [0.265, 0.690], [0.150, 0.060]],
        D65_XY,
        1e-4,
        "DCI-P3",
    );
}

#[test]
fn rec2020_primaries_and_white() {
    // ITU-R BT.2020 table 3.
    check_space(
        RgbColorSpace::rec2020(),
        [[0.708, 0.292], [0.170, 0.797], [0.131, 0.046]],
        D65_XY,
        1e-4,
        "Rec2020",
    );
}

#[test]
fn aces_primaries_and_white() {
    // SMPTE ST 2065-1: AP0 primaries and the ACES white (0.32168, 0.33767).
    check_space(
        RgbColorSpace::aces2065_1(),
        [[0.7347, 0.2653], [0.0, 1.0], [0.0001, -0.0770]],
        [0.32168, 0.33767],
        2e-4,
        "ACES2065-1",
    );
}

#[test]
fn srgb_matrix_matches_iec_61966_2_1() {
    let cs = RgbColorSpace::srgb();
    assert_matrix(
        &cs.rgb_from_xyz,
        [
            [3.2406, -1.5372, -0.4986],
            [-0.9689, 1.8758, 0.0415],
            [0.0557, -0.2040, 1.0570],
        ],
        1e-3,
        "sRGB rgb_from_xyz",
    );
    assert_matrix(
        &cs.xyz_from_rgb,
        [
            [0.4124, 0.3576, 0.1805],
            [0.2126, 0.7152, 0.0722],
            [0.0193, 0.1192, 0.9505],
        ],
        1e-3,
        "sRGB xyz_from_rgb",
    );
    // BT.709 luma coefficients.
    let l = cs.luminance_vector();
    for (k, want) in [0.2126, 0.7152, 0.0722].into_iter().enumerate() {
        assert_close(l[k] as f64, want, 1e-3, "sRGB luminance vector");
    }
    assert_close(
        cs.luminance([1.0; 3]) as f64,
        1.0,
        1e-4,
        "luminance of white",
    );
}

#[test]
fn aces_matrix_matches_st_2065_1() {
    // SMPTE ST 2065-1 / Academy TB-2014-004, XYZ from ACES AP0.
    assert_matrix(
        &RgbColorSpace::aces2065_1().xyz_from_rgb,
        [
            [0.952_552_395_9, 0.0, 0.000_093_678_6],
            [0.343_966_449_8, 0.728_166_096_6, -0.072_132_546_4],
            [0.0, 0.0, 1.008_825_184_4],
        ],
        2e-3,
        "ACES xyz_from_rgb",
    );
}

#[test]
fn matrices_are_inverses_and_white_maps_to_illuminant() {
    for cs in all_spaces() {
        assert_matrix(
            &(cs.xyz_from_rgb * cs.rgb_from_xyz),
            IDENTITY,
            1e-5,
            "xyz·rgb",
        );
        assert_matrix(
            &(cs.rgb_from_xyz * cs.xyz_from_rgb),
            IDENTITY,
            1e-5,
            "rgb·xyz",
        );
        // RGB (1,1,1) is the illuminant's XYZ, and back.
        let w = spectrum_to_xyz(&*cs.illuminant);
        let xyz = cs.to_xyz([1.0; 3]);
        for k in 0..3 {
            assert_close(xyz[k] as f64, w[k] as f64, 1e-5, "white XYZ");
        }
        let rgb = cs.to_rgb(w);
        for c in rgb {
            assert_close(c as f64, 1.0, 1e-5, "illuminant RGB");
        }
    }
}

#[test]
fn conversion_between_spaces() {
    let (s, r) = (RgbColorSpace::srgb(), RgbColorSpace::rec2020());
    assert!(convert_rgb_color_space(s, s).is_identity());
    // ITU-R BT.2087 (equation 4): linear BT.709 RGB to BT.2020 RGB.
    assert_matrix(
        &convert_rgb_color_space(s, r),
        [
            [0.6274, 0.3293, 0.0433],
            [0.0691, 0.9195, 0.0114],
            [0.0164, 0.0880, 0.8956],
        ],
        1e-3,
        "709→2020",
    );
    let there_and_back = convert_rgb_color_space(r, s) * convert_rgb_color_space(s, r);
    assert_matrix(&there_and_back, IDENTITY, 1e-5, "round trip");
}

#[test]
fn names_and_lookup() {
    for (name, n) in [
        ("srgb", NamedColorSpace::Srgb),
        ("sRGB", NamedColorSpace::Srgb),
        ("DCI-P3", NamedColorSpace::DciP3),
        ("rec2020", NamedColorSpace::Rec2020),
        ("ACES2065-1", NamedColorSpace::Aces2065_1),
    ] {
        let cs = RgbColorSpace::get_named(name).expect(name);
        assert!(std::ptr::eq(cs, <&RgbColorSpace>::from(n)), "{name}");
        assert_eq!(cs.named_space(), Some(n));
    }
    assert!(RgbColorSpace::get_named("adobergb").is_none());
    assert!(RgbColorSpace::get_named("").is_none());
    // EXR chromaticities within pbrt-v4's relative 1e-3 find the space.
    let p3 = RgbColorSpace::lookup([0.68, 0.32], [0.265, 0.69], [0.15, 0.06], [0.3127, 0.329]);
    assert!(std::ptr::eq(p3.expect("P3"), RgbColorSpace::dci_p3()));
    assert!(RgbColorSpace::lookup([0.7, 0.3], [0.2, 0.7], [0.1, 0.1], [0.3127, 0.329]).is_none());
}

#[test]
fn custom_space_and_degenerate_primaries() {
    let d65 = named::get("stdillum-D65").unwrap();
    let cs = RgbColorSpace::new([0.64, 0.33], [0.3, 0.6], [0.15, 0.06], d65, None).unwrap();
    assert_eq!(&cs, RgbColorSpace::srgb());
    assert!(cs.named_space().is_none());
    assert!(cs.to_rgb_coeffs([0.5; 3]).is_none(), "no table attached");
    // Collinear primaries: singular, refused without panicking.
    assert!(RgbColorSpace::new([0.2, 0.2], [0.3, 0.3], [0.4, 0.4], d65, None).is_err());
}

#[test]
fn sampled_spectrum_to_rgb_of_the_illuminant_is_white() {
    // Stratified wavelength samples of D65: the Monte Carlo XYZ estimate
    // converges to the illuminant's XYZ, i.e. sRGB (1, 1, 1).
    let cs = RgbColorSpace::srgb();
    let n = 4000;
    let mut sum = [0.0f64; 3];
    for i in 0..n {
        let lambda = SampledWavelengths::sample_visible((i as f32 + 0.5) / n as f32);
        let s: SampledSpectrum = cs.illuminant.sample(&lambda);
        let rgb = cs.sampled_to_rgb(&s, &lambda);
        for k in 0..3 {
            sum[k] += rgb[k] as f64 / n as f64;
        }
    }
    for c in sum {
        assert_close(c, 1.0, 5e-3, "MC RGB of D65");
    }
}

#[test]
fn xy_helpers_round_trip() {
    let xyz = xyz_from_xyy([0.3127, 0.3290], 0.5);
    assert_close(xyz[1] as f64, 0.5, 0.0, "Y");
    let xy = xyz_to_xy(xyz);
    assert_close(xy[0] as f64, 0.3127, 1e-6, "x");
    assert_close(xy[1] as f64, 0.3290, 1e-6, "y");
    assert_eq!(xyz_from_xyy([0.3, 0.0], 1.0), [0.0; 3]);
}

#[test]
fn srgb_curve_known_values() {
    // The breakpoints of IEC 61966-2-1: 0.0031308 ↔ 0.04045 on both pieces.
    assert_close(
        linear_to_srgb(0.003_130_8) as f64,
        0.04045,
        1e-6,
        "boundary",
    );
    let above = 1.055 * 0.003_130_8f64.powf(1.0 / 2.4) - 0.055;
    assert_close(above, 0.04045, 1e-6, "curve continuity");
    assert_close(
        srgb_to_linear(0.04045) as f64,
        0.003_130_8,
        1e-7,
        "inverse boundary",
    );
    assert_close(linear_to_srgb(0.5) as f64, 0.735_356_9, 1e-6, "0.5");
    assert_close(srgb_to_linear(0.735_356_9) as f64, 0.5, 1e-6, "inverse 0.5");
    assert_eq!(linear_to_srgb(0.0), 0.0);
    assert_close(linear_to_srgb(1.0) as f64, 1.0, 1e-6, "1");
    assert_close(srgb_to_linear(1.0) as f64, 1.0, 1e-6, "inverse 1");
    // Round trip over [0, 1].
    for i in 0..=1000 {
        let v = i as f32 / 1000.0;
        assert_close(
            srgb_to_linear(linear_to_srgb(v)) as f64,
            v as f64,
            2e-6,
            "round trip",
        );
    }
}

#[test]
fn srgb_8bit_semantics() {
    for i in 0..=255u8 {
        let s = i as f64 / 255.0;
        let want = if s <= 0.04045 {
            s / 12.92
        } else {
            ((s + 0.055) / 1.055).powf(2.4)
        };
        assert_close(srgb8_to_linear(i) as f64, want, 1e-7, "LUT");
        let enc = ColorEncoding::Srgb;
        assert_eq!(enc.to_linear_u8(i), srgb8_to_linear(i));
        assert_eq!(
            enc.from_linear_u8(enc.to_linear_u8(i)),
            i,
            "8-bit round trip {i}"
        );
    }
    assert_eq!(linear_to_srgb8(-1.0, 0.0), 0);
    assert_eq!(linear_to_srgb8(2.0, 0.0), 255);
    assert_eq!(linear_to_srgb8(f32::NAN, 0.0), 0);
    assert_eq!(linear_to_srgb8(0.5, 0.0), 188); // round(255 · 0.7353569) = 188
}

#[test]
fn linear_and_gamma_encodings() {
    let lin = ColorEncoding::Linear;
    for i in 0..=255u8 {
        assert_eq!(lin.to_linear_u8(i), i as f32 / 255.0);
        assert_eq!(lin.from_linear_u8(lin.to_linear_u8(i)), i);
    }
    assert_eq!(lin.from_linear_u8(-3.0), 0);
    assert_eq!(lin.from_linear_u8(7.0), 255);
    assert_eq!(lin.to_float_linear(0.25), 0.25);

    let g = ColorEncoding::gamma(2.2);
    for i in 0..=1000 {
        let v = i as f32 / 1000.0;
        let l = g.to_float_linear(v);
        assert_close(l as f64, (v as f64).powf(2.2), 1e-6, "gamma curve");
        assert_close(
            (l as f64).powf(1.0 / 2.2),
            v as f64,
            1e-5,
            "gamma round trip",
        );
    }
    for i in 0..=255u8 {
        assert_close(
            g.to_linear_u8(i) as f64,
            (i as f64 / 255.0).powf(2.2),
            1e-6,
            "gamma LUT",
        );
        // The 1024-entry encode table is coarse near 0 where the curve is
        // steep; elsewhere it must return within one code.
        let back = g.from_linear_u8(g.to_linear_u8(i)) as i32;
        if i >= 64 {
            assert!(
                (back - i as i32).abs() <= 1,
                "gamma 8-bit round trip {i} → {back}"
            );
        }
    }
    assert_eq!(g.from_linear_u8(0.0), 0);
    assert_eq!(g.from_linear_u8(1.0), 255);
    assert_eq!(g.from_linear_u8(f32::NAN), 0);
    let mut out = [0f32; 3];
    g.to_linear(&[0, 255, 128], &mut out);
    assert_eq!(out[1], 1.0);
}

#[test]
fn encoding_names_as_pbrt_parses_them() {
    assert_eq!(
        ColorEncoding::from_name("linear"),
        Ok(ColorEncoding::Linear)
    );
    assert_eq!(ColorEncoding::from_name("sRGB"), Ok(ColorEncoding::Srgb));
    match ColorEncoding::from_name("gamma 2.2") {
        Ok(ColorEncoding::Gamma(g)) => assert_eq!(g.gamma(), 2.2),
        other => panic!("gamma 2.2: {other:?}"),
    }
    // Interned: the same gamma gives the same tables.
    match (
        ColorEncoding::gamma(1.8),
        ColorEncoding::from_name("gamma   1.8"),
    ) {
        (ColorEncoding::Gamma(a), Ok(ColorEncoding::Gamma(b))) => assert!(std::ptr::eq(a, b)),
        other => panic!("{other:?}"),
    }
    // atof reads a numeric prefix.
    for (text, want) in [
        ("gamma 2.4x", 2.4),
        ("gamma 2.5e", 2.5),
        ("gamma +1.5-", 1.5),
    ] {
        match ColorEncoding::from_name(text) {
            Ok(ColorEncoding::Gamma(g)) => assert_eq!(g.gamma(), want, "{text}"),
            other => panic!("{text}: {other:?}"),
        }
    }
    let long = format!("gamma {}", "9".repeat(100_000));
    assert!(
        ColorEncoding::from_name(&long).is_ok(),
        "a huge value parses (to inf), quickly"
    );
    assert_eq!(
        ColorEncoding::from_name("srgb").unwrap_err().to_string(),
        "srgb: expected \"gamma <value>\" for color encoding"
    );
    assert!(matches!(
        ColorEncoding::from_name("gamma"),
        Err(ColorEncodingError::Syntax(_))
    ));
    assert!(matches!(
        ColorEncoding::from_name("gamma 1 2"),
        Err(ColorEncodingError::Syntax(_))
    ));
    assert_eq!(
        ColorEncoding::from_name("gamma foo")
            .unwrap_err()
            .to_string(),
        "foo: unable to parse gamma value"
    );
    assert!(matches!(
        ColorEncoding::from_name("gamma 0"),
        Err(ColorEncodingError::BadGamma(_))
    ));
    for e in [
        ColorEncoding::Linear,
        ColorEncoding::Srgb,
        ColorEncoding::gamma(2.2),
    ] {
        assert_eq!(ColorEncoding::from_name(&e.name()), Ok(e));
    }
}

#[test]
fn bradford_matrices() {
    assert_matrix(&(LMS_FROM_XYZ * XYZ_FROM_LMS), IDENTITY, 1e-5, "LMS·XYZ");
    assert_matrix(&(XYZ_FROM_LMS * LMS_FROM_XYZ), IDENTITY, 1e-5, "XYZ·LMS");
    // The tabulated inverse is the inverse of the Bradford matrix to its digits.
    let inv = LMS_FROM_XYZ.inverse().unwrap();
    for i in 0..3 {
        for j in 0..3 {
            assert_close(
                inv.m[i][j] as f64,
                XYZ_FROM_LMS.m[i][j] as f64,
                2e-6,
                "inverse",
            );
        }
    }
}

#[test]
fn white_balance_maps_source_white_to_target() {
    let d65 = [0.3127f32, 0.3290];
    let a = xyz_to_xy(spectrum_to_xyz(named::get("stdillum-A").unwrap()));
    let d50 = [0.3457f32, 0.3585];
    assert_matrix(&white_balance(d65, d65), IDENTITY, 1e-5, "D65→D65");
    for (src, dst) in [(a, d65), (d65, d50), (d50, a)] {
        let m = white_balance(src, dst);
        let got = m.mul_vec(xyz_from_xyy(src, 1.0));
        let want = xyz_from_xyy(dst, 1.0);
        for k in 0..3 {
            assert_close(got[k] as f64, want[k] as f64, 1e-5, "balanced white");
        }
    }
    // Lindbloom's published Bradford adaptation D65 → D50.
    assert_matrix(
        &white_balance([0.31271, 0.32902], [0.34567, 0.35850]),
        [
            [1.047_811_2, 0.022_886_6, -0.050_127_0],
            [0.029_542_4, 0.990_484_4, -0.017_049_1],
            [-0.009_234_5, 0.015_043_6, 0.752_131_6],
        ],
        1e-3,
        "Bradford D65→D50",
    );
}

#[test]
fn attaching_an_rgb_to_spectrum_table() {
    use pbrt::color::rgb2spec::{Rgb2SpecGamut, RgbToSpectrumTable};
    // A resolution-2 table whose coefficients are all zero: every lookup
    // of non-grey RGB is the sigmoid of 0, i.e. 0.5 at every wavelength.
    let make = |gamut| {
        let t = RgbToSpectrumTable::from_parts(gamut, 2, vec![0.0, 1.0], &[0.0; 9 * 8]).unwrap();
        &*Box::leak(Box::new(t))
    };
    let d65 = named::get("stdillum-D65").unwrap();
    let cs = RgbColorSpace::new([0.64, 0.33], [0.3, 0.6], [0.15, 0.06], d65, None).unwrap();
    assert!(cs.albedo_spectrum([0.2, 0.5, 0.8]).is_none());
    let table = make(Rgb2SpecGamut::Srgb);
    cs.set_rgb_to_spectrum_table(table).unwrap();
    assert!(
        cs.set_rgb_to_spectrum_table(make(Rgb2SpecGamut::Srgb))
            .is_err(),
        "set twice"
    );
    assert!(std::ptr::eq(cs.rgb_to_spectrum_table().unwrap(), table));
    let albedo = cs.albedo_spectrum([0.2, 0.5, 0.8]).unwrap();
    for l in [400.0, 550.0, 700.0] {
        assert_close(albedo.eval(l) as f64, 0.5, 1e-7, "albedo");
    }
    let illum = cs.illuminant_spectrum([0.2, 0.5, 0.8]).unwrap();
    // scale = 2·max = 1.6, times 0.5, times the illuminant.
    assert_close(
        illum.eval(550.0) as f64,
        (1.6 * 0.5 * cs.illuminant.eval(550.0)) as f64,
        1e-6,
        "illuminant spectrum",
    );
    let unb = cs.unbounded_spectrum([2.0, 1.0, 0.0]).unwrap();
    assert_close(unb.eval(500.0) as f64, 2.0, 1e-6, "unbounded: 4 · 0.5");
    // Negative RGB is clamped before the lookup.
    assert!(cs.to_rgb_coeffs([-1.0, 0.5, 0.2]).is_some());
    // A standard space refuses a table optimised for another gamut.
    assert!(RgbColorSpace::aces2065_1()
        .set_rgb_to_spectrum_table(make(Rgb2SpecGamut::Xyz))
        .is_err());
    assert!(RgbColorSpace::aces2065_1()
        .rgb_to_spectrum_table()
        .is_none());
}
