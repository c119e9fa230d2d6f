//! `rgb2spec_opt`: optimises the RGB-to-spectrum coefficient tables (spec
//! §1.5 and §6), following pbrt-v4 `src/pbrt/cmd/rgb2spec_opt.cpp` and Jakob
//! and Hanika (2019), "A Low-Dimensional Function Space for Efficient
//! Spectral Upsampling".
//!
//! For each RGB the spectrum is `s(A t² + B t + C)` with `t` the wavelength
//! mapped from 360..830 nm to 0..1; the coefficients minimise, by
//! Gauss–Newton, the CIELAB difference between the target RGB and the RGB of
//! the spectrum under the gamut's illuminant (CIE 1931 curves and illuminant
//! at 5 nm, integrated with composite Simpson 3/8 on a 5/3 nm grid). The
//! table has three slices (which component is largest); in each, the other
//! two components relative to the largest run over a `res × res` grid and
//! the largest component over `res` brightness nodes
//! `smoothstep(smoothstep(k/(res-1)))`. Each (slice, y) row is solved
//! independently, sweeping brightness from `res/5` up and then down, each
//! solve warm-started from the previous one; rows run in parallel (rayon), so
//! the result is deterministic. The coefficients are finally rescaled to λ in
//! nm, as pbrt-v4 does.
//!
//! Deviation: the Jacobian is computed analytically in the same pass as the
//! residual, where pbrt-v4 takes central differences (ε = 1e-4) of the
//! residual; the two agree to O(ε²) and the analytic one costs one pass over
//! the spectrum instead of seven.

// Small fixed-size linear algebra reads best with explicit indices.
#![allow(clippy::needless_range_loop)]

use std::io::{IsTerminal, Write};
use std::path::Path;

use rayon::prelude::*;

use crate::color::rgb2spec::{Rgb2SpecGamut, RgbToSpectrumTable};
use crate::color::rgb2spec_cie::*;

/// Number of quadrature nodes: three per 5 nm interval plus one
/// (rgb2spec_opt.cpp `CIE_FINE_SAMPLES`).
pub const CIE_FINE_SAMPLES: usize = (CIE_SAMPLES - 1) * 3 + 1;

// RGB <-> XYZ matrices of rgb2spec_opt.cpp, as data.
type M3 = [[f64; 3]; 3];
const XYZ_TO_SRGB: M3 = [
    [3.240479, -1.537150, -0.498535],
    [-0.969256, 1.875991, 0.041556],
    [0.055648, -0.204043, 1.057311],
];
const SRGB_TO_XYZ: M3 = [
    [0.412453, 0.357580, 0.180423],
    [0.212671, 0.715160, 0.072169],
    [0.019334, 0.119193, 0.950227],
];
const XYZ_TO_XYZ: M3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
const XYZ_TO_ERGB: M3 = [
    [2.689989, -1.276020, -0.413844],
    [-1.022095, 1.978261, 0.043821],
    [0.061203, -0.224411, 1.162859],
];
const ERGB_TO_XYZ: M3 = [
    [0.496859, 0.339094, 0.164047],
    [0.256193, 0.678188, 0.065619],
    [0.023290, 0.113031, 0.863978],
];
const XYZ_TO_PROPHOTO: M3 = [
    [1.3459433, -0.2556075, -0.0511118],
    [-0.5445989, 1.5081673, 0.0205351],
    [0.0000000, 0.0000000, 1.2118128],
];
const PROPHOTO_TO_XYZ: M3 = [
    [0.7976749, 0.1351917, 0.0313534],
    [0.2880402, 0.7118741, 0.0000857],
    [0.0000000, 0.0000000, 0.8252100],
];
const XYZ_TO_ACES: M3 = [
    [1.0498110175, 0.0000000000, -0.0000974845],
    [-0.4959030231, 1.3733130458, 0.0982400361],
    [0.0000000000, 0.0000000000, 0.9912520182],
];
const ACES_TO_XYZ: M3 = [
    [0.9525523959, 0.0000000000, 0.0000936786],
    [0.3439664498, 0.7281660966, -0.0721325464],
    [0.0000000000, 0.0000000000, 1.0088251844],
];
const XYZ_TO_REC2020: M3 = [
    [1.7166511880, -0.3556707838, -0.2533662814],
    [-0.6666843518, 1.6164812366, 0.0157685458],
    [0.0176398574, -0.0427706133, 0.9421031212],
];
const REC2020_TO_XYZ: M3 = [
    [0.6369580483, 0.1446169036, 0.1688809752],
    [0.2627002120, 0.6779980715, 0.0593017165],
    [0.0000000000, 0.0280726930, 1.0609850577],
];
const XYZ_TO_DCIP3: M3 = [
    [2.4931748, -0.93126315, -0.40265882],
    [-0.82950425, 1.7626965, 0.023625137],
    [0.035853732, -0.07618918, 0.9570952],
];
const DCIP3_TO_XYZ: M3 = [
    [0.48663378, 0.26566276, 0.19817366],
    [0.22900413, 0.69172573, 0.079269454],
    [0., 0.04511256, 1.0437145],
];

/// The colour data rgb2spec_opt.cpp uses for a gamut (its `init_tables`):
/// the illuminant (5 nm, normalised by pbrt-v4's divisor), XYZ→RGB and
/// RGB→XYZ.
pub struct GamutData {
    pub illuminant: [f64; CIE_SAMPLES],
    pub xyz_to_rgb: [[f64; 3]; 3],
    pub rgb_to_xyz: [[f64; 3]; 3],
}

impl GamutData {
    pub fn new(gamut: Rgb2SpecGamut) -> GamutData {
        let (raw, div, xyz_to_rgb, rgb_to_xyz) = match gamut {
            Rgb2SpecGamut::Srgb => (&ILLUM_D65, ILLUM_D65_DIVISOR, XYZ_TO_SRGB, SRGB_TO_XYZ),
            Rgb2SpecGamut::Ergb => (&ILLUM_E, ILLUM_E_DIVISOR, XYZ_TO_ERGB, ERGB_TO_XYZ),
            Rgb2SpecGamut::Xyz => (&ILLUM_E, ILLUM_E_DIVISOR, XYZ_TO_XYZ, XYZ_TO_XYZ),
            Rgb2SpecGamut::ProPhotoRgb => (
                &ILLUM_D50,
                ILLUM_D50_DIVISOR,
                XYZ_TO_PROPHOTO,
                PROPHOTO_TO_XYZ,
            ),
            Rgb2SpecGamut::Aces2065_1 => (&ILLUM_D60, ILLUM_D60_DIVISOR, XYZ_TO_ACES, ACES_TO_XYZ),
            Rgb2SpecGamut::Rec2020 => (
                &ILLUM_D65,
                ILLUM_D65_DIVISOR,
                XYZ_TO_REC2020,
                REC2020_TO_XYZ,
            ),
            Rgb2SpecGamut::DciP3 => (&ILLUM_D65, ILLUM_D65_DIVISOR, XYZ_TO_DCIP3, DCIP3_TO_XYZ),
        };
        let mut illuminant = [0.0; CIE_SAMPLES];
        for (o, v) in illuminant.iter_mut().zip(raw.iter()) {
            *o = v / div;
        }
        GamutData {
            illuminant,
            xyz_to_rgb,
            rgb_to_xyz,
        }
    }
}

/// Linear interpolation in a 5 nm table, clamped to its ends
/// (rgb2spec_opt.cpp `cie_interp`).
pub fn cie_interp(data: &[f64; CIE_SAMPLES], lambda: f64) -> f64 {
    let x =
        (lambda - CIE_LAMBDA_MIN) * ((CIE_SAMPLES - 1) as f64 / (CIE_LAMBDA_MAX - CIE_LAMBDA_MIN));
    let offset = (x.max(0.0) as usize).min(CIE_SAMPLES - 2);
    let w = x - offset as f64;
    (1.0 - w) * data[offset] + w * data[offset + 1]
}

/// The quadrature tables of one gamut.
struct Tables {
    /// Quadrature wavelengths mapped to [0, 1].
    t: [f64; CIE_FINE_SAMPLES],
    /// Per node: XYZ→RGB · CMF · illuminant · quadrature weight.
    rgb: [[f64; 3]; CIE_FINE_SAMPLES],
    rgb_to_xyz: M3,
    white: [f64; 3],
}

impl Tables {
    fn new(gamut: Rgb2SpecGamut) -> Tables {
        let g = GamutData::new(gamut);
        let h = (CIE_LAMBDA_MAX - CIE_LAMBDA_MIN) / (CIE_FINE_SAMPLES - 1) as f64;
        let mut t = [0.0; CIE_FINE_SAMPLES];
        let mut rgb = [[0.0; 3]; CIE_FINE_SAMPLES];
        let mut white = [0.0; 3];
        for i in 0..CIE_FINE_SAMPLES {
            let lambda = CIE_LAMBDA_MIN + i as f64 * h;
            let xyz = [
                cie_interp(&CIE_X, lambda),
                cie_interp(&CIE_Y, lambda),
                cie_interp(&CIE_Z, lambda),
            ];
            let illum = cie_interp(&g.illuminant, lambda);
            // Composite Simpson 3/8: 1, 3, 3, 2, 3, 3, 2, ..., 3, 3, 1.
            let mut weight = 3.0 / 8.0 * h;
            if i == 0 || i == CIE_FINE_SAMPLES - 1 {
            } else if i % 3 == 0 {
                weight *= 2.0;
            } else {
                weight *= 3.0;
            }
            t[i] = (lambda - CIE_LAMBDA_MIN) / (CIE_LAMBDA_MAX - CIE_LAMBDA_MIN);
            for k in 0..3 {
                for j in 0..3 {
                    rgb[i][k] += g.xyz_to_rgb[k][j] * xyz[j] * illum * weight;
                }
                white[k] += xyz[k] * illum * weight;
            }
        }
        Tables {
            t,
            rgb,
            rgb_to_xyz: g.rgb_to_xyz,
            white,
        }
    }

    /// CIELAB of a linear RGB, and its derivative with respect to the RGB.
    fn lab(&self, p: [f64; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
        const DELTA: f64 = 6.0 / 29.0;
        let f = |t: f64| -> (f64, f64) {
            if t > DELTA * DELTA * DELTA {
                let c = t.cbrt();
                (c, 1.0 / (3.0 * c * c))
            } else {
                (
                    t / (DELTA * DELTA * 3.0) + 4.0 / 29.0,
                    1.0 / (DELTA * DELTA * 3.0),
                )
            }
        };
        let m = &self.rgb_to_xyz;
        let mut fv = [(0.0, 0.0); 3];
        for a in 0..3 {
            let v = m[a][0] * p[0] + m[a][1] * p[1] + m[a][2] * p[2];
            fv[a] = f(v / self.white[a]);
        }
        // d f_a / d p_j = f'_a / W_a · M[a][j]
        let g = |a: usize, j: usize| fv[a].1 / self.white[a] * m[a][j];
        let lab = [
            116.0 * fv[1].0 - 16.0,
            500.0 * (fv[0].0 - fv[1].0),
            200.0 * (fv[1].0 - fv[2].0),
        ];
        let mut d = [[0.0; 3]; 3];
        for j in 0..3 {
            d[0][j] = 116.0 * g(1, j);
            d[1][j] = 500.0 * (g(0, j) - g(1, j));
            d[2][j] = 200.0 * (g(1, j) - g(2, j));
        }
        (lab, d)
    }

    /// The residual `lab(target) - lab(rgb(coeffs))` and its Jacobian with
    /// respect to the coefficients (rgb2spec_opt.cpp `eval_residual`, with
    /// the Jacobian taken analytically).
    fn residual(&self, coeffs: &[f64; 3], target_lab: &[f64; 3]) -> ([f64; 3], [[f64; 3]; 3]) {
        let mut out = [0.0; 3];
        let mut dout = [[0.0; 3]; 3]; // d out_j / d coeff_k
        for i in 0..CIE_FINE_SAMPLES {
            let t = self.t[i];
            let x = (coeffs[0] * t + coeffs[1]) * t + coeffs[2];
            let r = 1.0 / (1.0 + x * x).sqrt();
            let s = 0.5 * x * r + 0.5;
            let ds = 0.5 * r * r * r;
            let w = self.rgb[i];
            let basis = [t * t * ds, t * ds, ds];
            for j in 0..3 {
                out[j] += w[j] * s;
                for k in 0..3 {
                    dout[j][k] += w[j] * basis[k];
                }
            }
        }
        let (lab, dlab) = self.lab(out);
        let mut res = [0.0; 3];
        let mut jac = [[0.0; 3]; 3];
        for a in 0..3 {
            res[a] = target_lab[a] - lab[a];
            for k in 0..3 {
                jac[a][k] =
                    -(dlab[a][0] * dout[0][k] + dlab[a][1] * dout[1][k] + dlab[a][2] * dout[2][k]);
            }
        }
        (res, jac)
    }

    /// Gauss–Newton from `coeffs` towards `rgb` (rgb2spec_opt.cpp
    /// `gauss_newton`: 15 iterations at most, coefficients rescaled when their
    /// maximum exceeds 200, stop once the squared residual is under 1e-6).
    fn gauss_newton(&self, rgb: [f64; 3], coeffs: &mut [f64; 3]) -> Result<(), OptError> {
        let (target_lab, _) = self.lab(rgb);
        for _ in 0..15 {
            let (res, jac) = self.residual(coeffs, &target_lab);
            let x = solve3(jac, res).ok_or(OptError {
                rgb,
                coeffs: *coeffs,
            })?;
            let mut r = 0.0;
            for j in 0..3 {
                coeffs[j] -= x[j];
                r += res[j] * res[j];
            }
            let max = coeffs[0].max(coeffs[1]).max(coeffs[2]);
            if max > 200.0 {
                for c in coeffs.iter_mut() {
                    *c *= 200.0 / max;
                }
            }
            if r < 1e-6 {
                break;
            }
        }
        Ok(())
    }
}

/// Solves `a x = b` by Gaussian elimination with partial pivoting; `None`
/// when a pivot is under 1e-15 (rgb2spec_opt.cpp `LUPDecompose`'s tolerance).
fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; 3]> {
    for i in 0..3 {
        let mut imax = i;
        let mut max = 0.0;
        for (k, row) in a.iter().enumerate().skip(i) {
            if row[i].abs() > max {
                max = row[i].abs();
                imax = k;
            }
        }
        if max.is_nan() || max < 1e-15 {
            return None;
        }
        a.swap(i, imax);
        b.swap(i, imax);
        for j in i + 1..3 {
            let f = a[j][i] / a[i][i];
            for k in i..3 {
                a[j][k] -= f * a[i][k];
            }
            b[j] -= f * b[i];
        }
    }
    let mut x = [0.0; 3];
    for i in (0..3).rev() {
        let mut v = b[i];
        for k in i + 1..3 {
            v -= a[i][k] * x[k];
        }
        x[i] = v / a[i][i];
    }
    Some(x)
}

/// Gauss–Newton met a singular Jacobian (pbrt-v4 throws
/// "LU decomposition failed!").
#[derive(Debug, Clone, PartialEq)]
pub struct OptError {
    pub rgb: [f64; 3],
    pub coeffs: [f64; 3],
}

impl std::fmt::Display for OptError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "LU decomposition failed! RGB {} {} {} -> {} {} {}",
            self.rgb[0], self.rgb[1], self.rgb[2], self.coeffs[0], self.coeffs[1], self.coeffs[2]
        )
    }
}

impl std::error::Error for OptError {}

fn smoothstep(x: f64) -> f64 {
    x * x * (3.0 - 2.0 * x)
}

/// The brightness nodes `smoothstep(smoothstep(k / (res - 1)))`, as f32.
pub fn z_nodes(res: usize) -> Vec<f32> {
    (0..res)
        .map(|k| smoothstep(smoothstep(k as f64 / (res - 1) as f64)) as f32)
        .collect()
}

/// Optimises the table for `gamut` at resolution `res` (at least 2). With
/// `progress`, draws a progress bar on stderr when stderr is a terminal.
pub fn optimize(
    gamut: Rgb2SpecGamut,
    res: usize,
    progress: bool,
) -> Result<RgbToSpectrumTable, OptError> {
    assert!(res >= 2, "rgb2spec_opt::optimize needs res >= 2");
    let tables = Tables::new(gamut);
    let scale = z_nodes(res);
    let bar = if progress && std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new(3 * res as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "{msg} [{bar:40}] {pos}/{len} rows, {elapsed} (eta {eta})",
        ) {
            b.set_style(style.progress_chars("=> "));
        }
        b.set_message(format!("{} spectra", gamut.name()));
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    // One row per (slice l, y index j): entries [k][i][3].
    let rows: Vec<Vec<f32>> = (0..3 * res)
        .into_par_iter()
        .map(|row| {
            let out = optimize_row(&tables, &scale, res, row / res, row % res);
            bar.inc(1);
            out
        })
        .collect::<Result<_, _>>()?;
    bar.finish_and_clear();
    let mut data = vec![0.0f32; 9 * res * res * res];
    for (row, vals) in rows.iter().enumerate() {
        let (l, j) = (row / res, row % res);
        for k in 0..res {
            let dst = 3 * (((l * res + k) * res + j) * res);
            data[dst..dst + 3 * res].copy_from_slice(&vals[3 * k * res..3 * (k + 1) * res]);
        }
    }
    Ok(RgbToSpectrumTable::from_parts(gamut, res, scale, &data).expect("sizes are consistent"))
}

fn optimize_row(
    tables: &Tables,
    scale: &[f32],
    res: usize,
    l: usize,
    j: usize,
) -> Result<Vec<f32>, OptError> {
    let mut out = vec![0.0f32; 3 * res * res];
    let y = j as f64 / (res - 1) as f64;
    let start = res / 5;
    for i in 0..res {
        let x = i as f64 / (res - 1) as f64;
        let mut solve = |k: usize, coeffs: &mut [f64; 3]| -> Result<(), OptError> {
            let b = scale[k] as f64;
            let mut rgb = [0.0; 3];
            rgb[l] = b;
            rgb[(l + 1) % 3] = x * b;
            rgb[(l + 2) % 3] = y * b;
            tables.gauss_newton(rgb, coeffs)?;
            // Rescale from t = (λ - 360) / 470 to λ in nm.
            let (c0, c1) = (CIE_LAMBDA_MIN, 1.0 / (CIE_LAMBDA_MAX - CIE_LAMBDA_MIN));
            let (a, bb, c) = (coeffs[0], coeffs[1], coeffs[2]);
            let o = 3 * (k * res + i);
            out[o] = (a * c1 * c1) as f32;
            out[o + 1] = (bb * c1 - 2.0 * a * c0 * c1 * c1) as f32;
            out[o + 2] = (c - bb * c0 * c1 + a * (c0 * c1) * (c0 * c1)) as f32;
            Ok(())
        };
        let mut coeffs = [0.0; 3];
        for k in start..res {
            solve(k, &mut coeffs)?;
        }
        let mut coeffs = [0.0; 3];
        for k in (0..=start).rev() {
            solve(k, &mut coeffs)?;
        }
    }
    Ok(out)
}

const USAGE: &str = "Syntax: rgb2spec_opt <resolution> <output> [<gamut>]\n\
where <gamut> is one of sRGB,eRGB,XYZ,ProPhotoRGB,ACES2065_1,REC2020,DCI_P3\n";

/// C `atoi`: optional whitespace and sign, then leading digits; 0 if none.
fn atoi(s: &str) -> i64 {
    let s = s.trim_start();
    let (neg, digits) = match s.as_bytes().first() {
        Some(b'-') => (true, &s[1..]),
        Some(b'+') => (false, &s[1..]),
        _ => (false, s),
    };
    let mut v: i64 = 0;
    for b in digits.bytes().take_while(|b| b.is_ascii_digit()) {
        v = v.saturating_mul(10).saturating_add((b - b'0') as i64);
    }
    if neg {
        -v
    } else {
        v
    }
}

/// The `rgb2spec_opt` command line (`args` without the program name).
/// Returns the exit status. Messages follow pbrt-v4's rgb2spec_opt.cpp; it
/// exits with -1 (255) on every error, as here.
pub fn main(args: Vec<String>) -> i32 {
    // Unlocked handles: the progress bar writes to stderr from the worker
    // threads, so holding the stderr lock here would deadlock.
    run(args, &mut std::io::stdout(), &mut std::io::stderr(), true)
}

/// [`main`] with its output streams given (for tests).
pub fn run(
    args: Vec<String>,
    stdout: &mut dyn Write,
    stderr: &mut dyn Write,
    progress: bool,
) -> i32 {
    if args.len() < 2 {
        let _ = stdout.write_all(USAGE.as_bytes());
        return 255;
    }
    let gamut_name = args.get(2).map(String::as_str).unwrap_or("sRGB");
    let Some(gamut) = Rgb2SpecGamut::from_name(gamut_name) else {
        let _ = writeln!(stderr, "Could not parse gamut `{gamut_name}'!");
        return 255;
    };
    let res = atoi(&args[0]);
    // pbrt-v4 rejects only 0; resolutions below 2 divide by zero there and
    // the loader's limit bounds the top.
    if res < 2 || res > crate::color::rgb2spec::MAX_RES as i64 {
        let _ = writeln!(stdout, "Invalid resolution!");
        return 255;
    }
    let _ = writeln!(stdout, "Optimizing {gamut_name} spectra...");
    let _ = stdout.flush();
    let table = match optimize(gamut, res as usize, progress) {
        Ok(t) => t,
        Err(e) => {
            let _ = writeln!(stderr, "{e}");
            return 255;
        }
    };
    let path = Path::new(&args[1]);
    let bytes = table.to_bytes();
    if let Err(e) = crate::util::file::write_atomically(path, |w| w.write_all(&bytes)) {
        let _ = writeln!(stderr, "Could not create file! {}: {}", path.display(), e);
        return 255;
    }
    0
}
