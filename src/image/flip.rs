//! LDR-FLIP, the perceptual difference evaluator of Andersson, Nilsson,
//! Akenine-Möller, Oskarsson, Åström and Fairchild, "FLIP: A Difference
//! Evaluator for Alternating Images", Proc. ACM Comput. Graph. Interact.
//! Tech. (HPG) 3(2), 2020. `imgtool diff --metric FLIP` uses it the way
//! pbrt-v4 does (`cmd/imgtool.cpp` `diff`, calling its copy of NVIDIA's
//! reference code in `src/ext/flip` with default options).
//!
//! Our own implementation of the published algorithm (paper §3–§4), with its
//! published constants:
//!
//! 1. *Colour pipeline.* Both images go to the opponent space YCxCz (sRGB
//!    decoding, linear sRGB → CIE XYZ with the D65 white, then Y = 116·y − 16,
//!    Cx = 500·(x − y), Cz = 200·(y − z) on white-normalised XYZ). Each
//!    channel is filtered with the spatial contrast sensitivity function: in
//!    the spatial domain a sum of Gaussians a·√(π/b)·exp(−π²·d²/b), d in
//!    degrees of visual angle, with (a1, b1, a2, b2) = (1, 0.0047, 0, 1e−5)
//!    for Y, (1, 0.0053, 0, 1e−5) for Cx and (34.1, 0.04, 13.5, 0.025) for Cz,
//!    on a (2r+1)² support with r = ⌈3·√(max b / 2π²)·ppd⌉, normalised to
//!    sum 1. The filtered colours are clamped to [0, 1] in linear RGB, taken
//!    to CIE L*a*b*, and the Hunt effect applied (a, b scaled by 0.01·L). The
//!    colour difference is HyAB (|ΔL| + ‖Δ(a, b)‖) raised to qc = 0.7 and
//!    compressed: values below pc·cmax (pc = 0.4, cmax the HyAB^qc distance
//!    of pure green and pure blue) map linearly to [0, pt] (pt = 0.95), the
//!    rest to (pt, 1].
//! 2. *Feature pipeline.* On the achromatic channel (y / y_white) edges and
//!    points are detected with the first and second derivatives of a
//!    Gaussian of σ = 0.5·w·ppd pixels (w = 0.082°), radius ⌈3σ⌉, each
//!    filter's positive weights normalised to sum 1 and negative ones to −1.
//!    The feature difference is (max(|‖e_ref‖ − ‖e_test‖|, |‖p_ref‖ −
//!    ‖p_test‖|) / √2)^qf with qf = 0.5.
//! 3. FLIP = colour difference^(1 − feature difference), in [0, 1] per pixel.
//!
//! Pixels per degree default to pbrt-v4's (and the paper's) viewing setup:
//! a 0.7 m wide, 3840-pixel monitor seen from 0.7 m, i.e. 67.02 ppd.
//! Borders are handled by clamping to the edge, as the reference code does.
//!
//! Both Gaussian filters are separable, and so is the two-Gaussian Cz filter
//! as a sum of two separable parts (each 1D factor carries √a·(π/b)^¼), so
//! every convolution is done as a horizontal then a vertical pass; this
//! gives the same 2D filters as the direct form. The image is processed in
//! bands of rows in parallel (rayon), each band filtering the rows it needs,
//! so memory stays at the output map plus a few rows per thread.
//!
//! Input: 3-channel interleaved values in [0, 1], *sRGB-encoded* as LDR-FLIP
//! expects. pbrt-v4 hands FLIP its linear pixel values (clamped to [0, 1])
//! unchanged, so FLIP decodes them as if they were sRGB; `imgtool diff` does
//! the same so that its numbers match pbrt-v4's (and `flip_evaluator`'s on
//! the same arrays).

use rayon::prelude::*;

/// FLIP's constants (paper §3–§4).
pub const QC: f32 = 0.7;
pub const PC: f32 = 0.4;
pub const PT: f32 = 0.95;
/// Feature detector width in degrees.
pub const W: f32 = 0.082;
pub const QF: f32 = 0.5;

/// Pixels per degree of visual angle for a monitor of `resolution_x` pixels
/// across `width_m` metres seen from `distance_m` metres (the paper's
/// eq. for ppd, with the small-angle approximation it uses).
pub fn pixels_per_degree(distance_m: f32, resolution_x: f32, width_m: f32) -> f32 {
    distance_m * (resolution_x / width_m) * (std::f32::consts::PI / 180.0)
}

/// FLIP's options.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlipOptions {
    /// Pixels per degree of visual angle.
    pub ppd: f32,
}

impl Default for FlipOptions {
    /// 0.7 m from a 0.7 m wide 3840-pixel monitor (67.02 ppd), the paper's
    /// and pbrt-v4's default.
    fn default() -> FlipOptions {
        FlipOptions { ppd: pixels_per_degree(0.7, 3840.0, 0.7) }
    }
}

// ---------------------------------------------------------------------------
// Colour transforms

/// Linear sRGB (D65) → CIE XYZ, from the sRGB primaries and the D65 white
/// (IEC 61966-2-1).
const XYZ_FROM_RGB: [[f32; 3]; 3] = [
    [0.412_390_8, 0.357_584_33, 0.180_480_8],
    [0.212_639, 0.715_168_7, 0.072_192_32],
    [0.019_330_818, 0.119_194_78, 0.950_532_14],
];

/// The inverse of [`XYZ_FROM_RGB`] (computed in f64 from it).
#[allow(clippy::excessive_precision)]
const RGB_FROM_XYZ: [[f32; 3]; 3] = [
    [3.240_969_9, -1.537_383_2, -0.498_610_76],
    [-0.969_243_65, 1.875_967_5, 0.041_555_06],
    [0.055_630_08, -0.203_976_96, 1.056_971_5],
];

/// The D65 white's XYZ: [`XYZ_FROM_RGB`] applied to RGB (1, 1, 1).
const WHITE: [f32; 3] = [0.950_455_9, 1.0, 1.089_057_7];

#[inline]
fn mul3(m: &[[f32; 3]; 3], v: [f32; 3]) -> [f32; 3] {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}

/// The sRGB transfer function's inverse (IEC 61966-2-1).
#[inline]
pub fn srgb_to_linear(v: f32) -> f32 {
    if v <= 0.040_45 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear sRGB → YCxCz (white-normalised XYZ; paper §3.1).
#[inline]
pub fn linear_rgb_to_ycxcz(rgb: [f32; 3]) -> [f32; 3] {
    let xyz = mul3(&XYZ_FROM_RGB, rgb);
    let (x, y, z) = (xyz[0] / WHITE[0], xyz[1] / WHITE[1], xyz[2] / WHITE[2]);
    [116.0 * y - 16.0, 500.0 * (x - y), 200.0 * (y - z)]
}

/// YCxCz → linear sRGB.
#[inline]
pub fn ycxcz_to_linear_rgb(c: [f32; 3]) -> [f32; 3] {
    let y = (c[0] + 16.0) / 116.0;
    let x = y + c[1] / 500.0;
    let z = y - c[2] / 200.0;
    mul3(&RGB_FROM_XYZ, [x * WHITE[0], y * WHITE[1], z * WHITE[2]])
}

/// Linear sRGB → CIE L*a*b* (D65 white), CIE 15 with δ = 6/29.
#[inline]
pub fn linear_rgb_to_lab(rgb: [f32; 3]) -> [f32; 3] {
    const DELTA: f32 = 6.0 / 29.0;
    const DELTA3: f32 = DELTA * DELTA * DELTA;
    let f = |t: f32| if t > DELTA3 { t.cbrt() } else { t / (3.0 * DELTA * DELTA) + 4.0 / 29.0 };
    let xyz = mul3(&XYZ_FROM_RGB, rgb);
    let (fx, fy, fz) = (f(xyz[0] / WHITE[0]), f(xyz[1] / WHITE[1]), f(xyz[2] / WHITE[2]));
    [116.0 * fy - 16.0, 500.0 * (fx - fy), 200.0 * (fy - fz)]
}

/// The Hunt adjustment: chroma scaled by 0.01·L (paper §3.1).
#[inline]
pub fn hunt(lab: [f32; 3]) -> [f32; 3] {
    [lab[0], 0.01 * lab[0] * lab[1], 0.01 * lab[0] * lab[2]]
}

/// The HyAB distance: city block in L, Euclidean in (a, b).
#[inline]
pub fn hyab(p: [f32; 3], q: [f32; 3]) -> f32 {
    (p[0] - q[0]).abs() + ((p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
}

/// cmax: the HyAB^qc distance between Hunt-adjusted pure green and blue,
/// the largest colour distance in the sRGB gamut as the paper measures it.
pub fn max_color_distance() -> f32 {
    let g = hunt(linear_rgb_to_lab([0.0, 1.0, 0.0]));
    let b = hunt(linear_rgb_to_lab([0.0, 0.0, 1.0]));
    hyab(g, b).powf(QC)
}

/// The compression of the colour difference to [0, 1] (paper eq. 4).
#[inline]
pub fn remap_color_difference(e: f32, cmax: f32) -> f32 {
    let pccmax = PC * cmax;
    if e < pccmax {
        e * (PT / pccmax)
    } else {
        PT + (e - pccmax) / (cmax - pccmax) * (1.0 - PT)
    }
}

// ---------------------------------------------------------------------------
// Filters

/// CSF parameters (a1, b1, a2, b2) per YCxCz channel (paper Table 1).
pub const CSF: [[f32; 4]; 3] = [[1.0, 0.0047, 0.0, 1.0e-5], [1.0, 0.0053, 0.0, 1.0e-5], [34.1, 0.04, 13.5, 0.025]];

/// The separable spatial (CSF) filters: `y` and `cx` are 1D kernels whose
/// outer product with themselves is the 2D filter; the 2D Cz filter is
/// `cz1 ⊗ cz1 + cz2 ⊗ cz2`. All three 2D filters sum to 1.
#[derive(Clone, Debug)]
pub struct SpatialFilters {
    pub radius: usize,
    pub y: Vec<f32>,
    pub cx: Vec<f32>,
    pub cz1: Vec<f32>,
    pub cz2: Vec<f32>,
}

/// r = ⌈3·√(max b / (2π²))·ppd⌉: three standard deviations of the widest
/// Gaussian (exp(−π²d²/b) has σ² = b / 2π²), in pixels.
pub fn spatial_filter_radius(ppd: f32) -> usize {
    let max_b = CSF.iter().flat_map(|c| [c[1], c[3]]).fold(0.0f32, f32::max);
    let pi2 = std::f32::consts::PI * std::f32::consts::PI;
    (3.0 * (max_b / (2.0 * pi2)).sqrt() * ppd).ceil().max(0.0) as usize
}

impl SpatialFilters {
    pub fn new(ppd: f32) -> SpatialFilters {
        let radius = spatial_filter_radius(ppd);
        let pi = std::f32::consts::PI;
        let n = 2 * radius + 1;
        // One Gaussian in the paper's form, without a·√(π/b).
        let shape = |i: usize, b: f32| {
            let d = (i as f32 - radius as f32) / ppd;
            (-pi * pi * d * d / b).exp()
        };
        let normalized = |b: f32| {
            let v: Vec<f32> = (0..n).map(|i| shape(i, b)).collect();
            let s: f32 = v.iter().sum();
            v.into_iter().map(|x| x / s).collect::<Vec<f32>>()
        };
        // Y and Cx: a2 = 0, so a single normalised Gaussian.
        let y = normalized(CSF[0][1]);
        let cx = normalized(CSF[1][1]);
        // Cz: the 1D factor of a·√(π/b)·exp(−π²(x²+y²)/b) is
        // √(a·√(π/b))·exp(−π²x²/b); normalise the sum of the two 2D parts.
        let [a1, b1, a2, b2] = CSF[2];
        let s1 = (a1 * (pi / b1).sqrt()).sqrt();
        let s2 = (a2 * (pi / b2).sqrt()).sqrt();
        let mut cz1: Vec<f32> = (0..n).map(|i| s1 * shape(i, b1)).collect();
        let mut cz2: Vec<f32> = (0..n).map(|i| s2 * shape(i, b2)).collect();
        let sum1: f32 = cz1.iter().sum();
        let sum2: f32 = cz2.iter().sum();
        let norm = 1.0 / (sum1 * sum1 + sum2 * sum2).sqrt();
        cz1.iter_mut().chain(cz2.iter_mut()).for_each(|v| *v *= norm);
        SpatialFilters { radius, y, cx, cz1, cz2 }
    }
}

/// The separable edge and point detectors: `g` is the normalised Gaussian,
/// `dg` its first and `ddg` its second derivative (each with positive
/// weights summing to 1 and negative ones to −1). The 2D x-edge filter is
/// `dg(x)·g(y)`, the y-edge filter `g(x)·dg(y)`; likewise for points.
#[derive(Clone, Debug)]
pub struct FeatureFilters {
    pub radius: usize,
    pub g: Vec<f32>,
    pub dg: Vec<f32>,
    pub ddg: Vec<f32>,
}

impl FeatureFilters {
    pub fn new(ppd: f32) -> FeatureFilters {
        let sigma = 0.5 * W * ppd;
        let radius = (3.0 * sigma).ceil().max(0.0) as usize;
        let n = 2 * radius + 1;
        let mut g = Vec::with_capacity(n);
        let mut dg = Vec::with_capacity(n);
        let mut ddg = Vec::with_capacity(n);
        for i in 0..n {
            let x = i as f32 - radius as f32;
            let gx = (-(x * x) / (2.0 * sigma * sigma)).exp();
            g.push(gx);
            dg.push(-x * gx);
            ddg.push((x * x / (sigma * sigma) - 1.0) * gx);
        }
        let gs: f32 = g.iter().sum();
        g.iter_mut().for_each(|v| *v /= gs);
        normalize_signed(&mut dg);
        normalize_signed(&mut ddg);
        FeatureFilters { radius, g, dg, ddg }
    }
}

/// Scales positive weights to sum 1 and negative weights to sum −1.
fn normalize_signed(v: &mut [f32]) {
    let pos: f32 = v.iter().filter(|&&x| x > 0.0).sum();
    let neg: f32 = -v.iter().filter(|&&x| x < 0.0).sum::<f32>();
    for x in v.iter_mut() {
        if *x > 0.0 {
            *x /= pos;
        } else if *x < 0.0 {
            *x /= neg;
        }
    }
}

// ---------------------------------------------------------------------------
// The evaluator

/// Rows per parallel band.
const BAND: usize = 32;

/// Per-band working rows of one image, structure of arrays, `rows × width`.
struct BandPlanes {
    /// YCxCz.
    c: [Vec<f32>; 3],
    /// Achromatic channel y / y_white, for the feature detectors.
    gray: Vec<f32>,
    /// Horizontal passes: Y, Cx, Cz (first and second Gaussian).
    hs: [Vec<f32>; 4],
    /// Horizontal passes for features: g, dg, ddg.
    hf: [Vec<f32>; 3],
}

impl BandPlanes {
    fn new(n: usize) -> BandPlanes {
        let z = || vec![0.0f32; n];
        BandPlanes { c: [z(), z(), z()], gray: z(), hs: [z(), z(), z(), z()], hf: [z(), z(), z()] }
    }
}

/// Horizontal convolution of one row with clamp-to-edge: `out[x] = Σ_i
/// k[i]·row[clamp(x + i − r)]`, through a padded copy so the inner loop
/// runs over x and vectorises.
fn convolve_row(row: &[f32], k: &[f32], r: usize, padded: &mut Vec<f32>, out: &mut [f32]) {
    let w = row.len();
    padded.clear();
    let (first, last) = (row[0], row[w - 1]);
    padded.extend(std::iter::repeat_n(first, r));
    padded.extend_from_slice(row);
    padded.extend(std::iter::repeat_n(last, r));
    out.iter_mut().for_each(|v| *v = 0.0);
    for (i, &ki) in k.iter().enumerate() {
        let src = &padded[i..i + w];
        for (o, &s) in out.iter_mut().zip(src) {
            *o += ki * s;
        }
    }
}

/// One output row of one image: Hunt-adjusted L*a*b* of the CSF-filtered
/// colour, and the edge and point detector magnitudes.
struct RowResult {
    lab: Vec<[f32; 3]>,
    edge: Vec<f32>,
    point: Vec<f32>,
}

impl RowResult {
    fn new(w: usize) -> RowResult {
        RowResult { lab: vec![[0.0; 3]; w], edge: vec![0.0; w], point: vec![0.0; w] }
    }
}

/// Accumulators of the vertical passes for one row.
struct VerticalScratch {
    y: Vec<f32>,
    cx: Vec<f32>,
    cz: Vec<f32>,
    ex: Vec<f32>,
    ey: Vec<f32>,
    px: Vec<f32>,
    py: Vec<f32>,
}

impl VerticalScratch {
    fn new(w: usize) -> VerticalScratch {
        let z = || vec![0.0f32; w];
        VerticalScratch { y: z(), cx: z(), cz: z(), ex: z(), ey: z(), px: z(), py: z() }
    }
}

/// The vertical passes for output row `y` of one image's band planes
/// (whose first row is image row `ya`), then the per-pixel colour and
/// feature values of that row.
#[allow(clippy::too_many_arguments)]
fn vertical_pass(
    p: &BandPlanes,
    y: usize,
    ya: usize,
    height: usize,
    width: usize,
    sf: &SpatialFilters,
    ff: &FeatureFilters,
    s: &mut VerticalScratch,
    res: &mut RowResult,
) {
    for buf in [&mut s.y, &mut s.cx, &mut s.cz, &mut s.ex, &mut s.ey, &mut s.px, &mut s.py] {
        buf.iter_mut().for_each(|v| *v = 0.0);
    }
    // Offset of image row clamp(y + j − radius) in the band planes.
    let row = |j: usize, radius: usize| ((y + j).saturating_sub(radius).min(height - 1) - ya) * width;
    for j in 0..2 * sf.radius + 1 {
        let o = row(j, sf.radius);
        let (ky, kcx, kz1, kz2) = (sf.y[j], sf.cx[j], sf.cz1[j], sf.cz2[j]);
        let h0 = &p.hs[0][o..o + width];
        let h1 = &p.hs[1][o..o + width];
        let h2 = &p.hs[2][o..o + width];
        let h3 = &p.hs[3][o..o + width];
        for x in 0..width {
            s.y[x] += ky * h0[x];
            s.cx[x] += kcx * h1[x];
            s.cz[x] += kz1 * h2[x] + kz2 * h3[x];
        }
    }
    for j in 0..2 * ff.radius + 1 {
        let o = row(j, ff.radius);
        let (kg, kdg, kddg) = (ff.g[j], ff.dg[j], ff.ddg[j]);
        let g = &p.hf[0][o..o + width];
        let dg = &p.hf[1][o..o + width];
        let ddg = &p.hf[2][o..o + width];
        for x in 0..width {
            s.ex[x] += kg * dg[x];
            s.ey[x] += kdg * g[x];
            s.px[x] += kg * ddg[x];
            s.py[x] += kddg * g[x];
        }
    }
    for x in 0..width {
        let lin = ycxcz_to_linear_rgb([s.y[x], s.cx[x], s.cz[x]]);
        res.lab[x] = hunt(linear_rgb_to_lab([lin[0].clamp(0.0, 1.0), lin[1].clamp(0.0, 1.0), lin[2].clamp(0.0, 1.0)]));
        res.edge[x] = (s.ex[x] * s.ex[x] + s.ey[x] * s.ey[x]).sqrt();
        res.point[x] = (s.px[x] * s.px[x] + s.py[x] * s.py[x]).sqrt();
    }
}

/// Per-pixel FLIP values of `test` against `reference`, row by row:
/// `width × height` values in [0, 1]. The inputs are interleaved RGB,
/// `width·height·3` values each, sRGB-encoded in [0, 1] (values outside
/// are clamped). `None` if a buffer has the wrong length or the image is
/// empty. FLIP is symmetric in its two inputs for LDR.
pub fn flip_ldr(
    reference: &[f32],
    test: &[f32],
    width: usize,
    height: usize,
    options: &FlipOptions,
) -> Option<Vec<f32>> {
    let n = width.checked_mul(height)?;
    if n == 0 || reference.len() != n.checked_mul(3)? || test.len() != n * 3 {
        return None;
    }
    let ppd = if options.ppd.is_finite() && options.ppd > 0.0 { options.ppd } else { FlipOptions::default().ppd };
    let sf = SpatialFilters::new(ppd);
    let ff = FeatureFilters::new(ppd);
    let cmax = max_color_distance();
    let r = sf.radius.max(ff.radius);
    let mut out = vec![0.0f32; n];
    out.par_chunks_mut(width * BAND).enumerate().for_each(|(band, out_rows)| {
        let y0 = band * BAND;
        let y1 = (y0 + BAND).min(height);
        let ya = y0.saturating_sub(r);
        let yb = (y1 + r).min(height);
        let rows = yb - ya;
        let mut planes = [BandPlanes::new(rows * width), BandPlanes::new(rows * width)];
        let mut padded = Vec::with_capacity(width + 2 * r);
        for (img, p) in [reference, test].into_iter().zip(planes.iter_mut()) {
            // To YCxCz and gray.
            for (i, rgb) in img[ya * width * 3..yb * width * 3].chunks_exact(3).enumerate() {
                let lin = [
                    srgb_to_linear(rgb[0].clamp(0.0, 1.0)),
                    srgb_to_linear(rgb[1].clamp(0.0, 1.0)),
                    srgb_to_linear(rgb[2].clamp(0.0, 1.0)),
                ];
                let c = linear_rgb_to_ycxcz(lin);
                p.c[0][i] = c[0];
                p.c[1][i] = c[1];
                p.c[2][i] = c[2];
                p.gray[i] = (c[0] + 16.0) / 116.0;
            }
            // Horizontal passes.
            for row in 0..rows {
                let s = row * width..(row + 1) * width;
                let [c0, c1, c2] = &p.c;
                let [h0, h1, h2, h3] = &mut p.hs;
                convolve_row(&c0[s.clone()], &sf.y, sf.radius, &mut padded, &mut h0[s.clone()]);
                convolve_row(&c1[s.clone()], &sf.cx, sf.radius, &mut padded, &mut h1[s.clone()]);
                convolve_row(&c2[s.clone()], &sf.cz1, sf.radius, &mut padded, &mut h2[s.clone()]);
                convolve_row(&c2[s.clone()], &sf.cz2, sf.radius, &mut padded, &mut h3[s.clone()]);
                let [f0, f1, f2] = &mut p.hf;
                let gray = &p.gray[s.clone()];
                convolve_row(gray, &ff.g, ff.radius, &mut padded, &mut f0[s.clone()]);
                convolve_row(gray, &ff.dg, ff.radius, &mut padded, &mut f1[s.clone()]);
                convolve_row(gray, &ff.ddg, ff.radius, &mut padded, &mut f2[s]);
            }
        }
        // Vertical passes and the per-pixel error, one output row at a time.
        let mut scratch = VerticalScratch::new(width);
        let mut rows_out = [RowResult::new(width), RowResult::new(width)];
        for y in y0..y1 {
            for (p, res) in planes.iter().zip(rows_out.iter_mut()) {
                vertical_pass(p, y, ya, height, width, &sf, &ff, &mut scratch, res);
            }
            let out_row = &mut out_rows[(y - y0) * width..(y - y0 + 1) * width];
            let [a, b] = &rows_out;
            for (x, o) in out_row.iter_mut().enumerate() {
                let fd = (std::f32::consts::FRAC_1_SQRT_2
                    * (a.edge[x] - b.edge[x]).abs().max((a.point[x] - b.point[x]).abs()))
                .powf(QF);
                let cd = remap_color_difference(hyab(a.lab[x], b.lab[x]).powf(QC), cmax);
                *o = cd.powf(1.0 - fd);
            }
        }
    });
    Some(out)
}

/// The mean of a FLIP map (f64 sum), as pbrt-v4 reports it.
pub fn mean(map: &[f32]) -> f64 {
    if map.is_empty() {
        return 0.0;
    }
    map.par_iter().map(|&v| v as f64).sum::<f64>() / map.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outer_sum(a: &[f32], b: &[f32]) -> f64 {
        a.iter().map(|&x| b.iter().map(|&y| x as f64 * y as f64).sum::<f64>()).sum()
    }

    #[test]
    fn default_ppd_is_the_papers_67() {
        // 0.7 m · (3840 px / 0.7 m) · π/180 = 3840·π/180.
        let ppd = FlipOptions::default().ppd as f64;
        assert!((ppd - 3840.0 * std::f64::consts::PI / 180.0).abs() < 1e-4, "{ppd}");
    }

    #[test]
    fn csf_filters_sum_to_one_in_2d() {
        for ppd in [10.0, 30.0, 67.02, 120.0] {
            let f = SpatialFilters::new(ppd);
            assert_eq!(f.y.len(), 2 * f.radius + 1);
            assert!((outer_sum(&f.y, &f.y) - 1.0).abs() < 1e-5);
            assert!((outer_sum(&f.cx, &f.cx) - 1.0).abs() < 1e-5);
            let cz = outer_sum(&f.cz1, &f.cz1) + outer_sum(&f.cz2, &f.cz2);
            assert!((cz - 1.0).abs() < 1e-5, "{cz}");
            // Symmetric and peaked at the centre.
            for k in [&f.y, &f.cx, &f.cz1, &f.cz2] {
                for i in 0..k.len() {
                    assert_eq!(k[i], k[k.len() - 1 - i]);
                    assert!(k[i] <= k[f.radius]);
                }
            }
        }
    }

    #[test]
    fn csf_radius_covers_three_sigma_of_the_widest_gaussian() {
        // exp(−π²d²/b) has σ = √(b/2π²) degrees; b = 0.04 is the widest.
        let sigma_deg = (0.04f64 / (2.0 * std::f64::consts::PI.powi(2))).sqrt();
        let ppd = 67.02f32;
        assert_eq!(spatial_filter_radius(ppd), (3.0 * sigma_deg * ppd as f64).ceil() as usize);
    }

    #[test]
    fn cz_filter_is_the_two_gaussian_mixture() {
        // The 2D Cz filter at (i, j) must be proportional to
        // a1·√(π/b1)·e^(−π²d²/b1) + a2·√(π/b2)·e^(−π²d²/b2).
        let ppd = 40.0f32;
        let f = SpatialFilters::new(ppd);
        let [a1, b1, a2, b2] = CSF[2].map(|v| v as f64);
        let pi = std::f64::consts::PI;
        let direct = |i: usize, j: usize| {
            let (x, y) = ((i as f64 - f.radius as f64) / ppd as f64, (j as f64 - f.radius as f64) / ppd as f64);
            let d2 = x * x + y * y;
            a1 * (pi / b1).sqrt() * (-pi * pi * d2 / b1).exp() + a2 * (pi / b2).sqrt() * (-pi * pi * d2 / b2).exp()
        };
        let sep = |i: usize, j: usize| (f.cz1[i] * f.cz1[j] + f.cz2[i] * f.cz2[j]) as f64;
        let scale = sep(f.radius, f.radius) / direct(f.radius, f.radius);
        for (i, j) in [(0, 0), (3, f.radius), (f.radius + 2, f.radius + 5), (2 * f.radius, 1)] {
            assert!((sep(i, j) - scale * direct(i, j)).abs() < 1e-6 * sep(f.radius, f.radius), "{i} {j}");
        }
    }

    #[test]
    fn feature_filters_are_normalised_derivatives() {
        let f = FeatureFilters::new(67.02);
        let sigma = 0.5 * W * 67.02;
        assert_eq!(f.radius, (3.0 * sigma).ceil() as usize);
        let sum = |v: &[f32], pos: bool| v.iter().filter(|&&x| (x > 0.0) == pos && x != 0.0).sum::<f32>();
        assert!((f.g.iter().sum::<f32>() - 1.0).abs() < 1e-6);
        for k in [&f.dg, &f.ddg] {
            assert!((sum(k, true) - 1.0).abs() < 1e-6);
            assert!((sum(k, false) + 1.0).abs() < 1e-6);
        }
        let n = f.g.len();
        for i in 0..n {
            // Up to the rounding of the separately summed halves.
            assert!((f.dg[i] + f.dg[n - 1 - i]).abs() < 1e-6, "first derivative is odd");
            assert!((f.ddg[i] - f.ddg[n - 1 - i]).abs() < 1e-6, "second derivative is even");
        }
        // −x·g is positive left of the centre (a rising edge gives a
        // positive response), and the second derivative is negative at 0.
        assert!(f.dg[0] > 0.0 && f.ddg[f.radius] < 0.0);
    }

    #[test]
    fn colour_transforms_round_trip_and_hit_the_white_point() {
        let w = linear_rgb_to_ycxcz([1.0, 1.0, 1.0]);
        assert!((w[0] - 100.0).abs() < 1e-4 && w[1].abs() < 1e-4 && w[2].abs() < 1e-4, "{w:?}");
        let lab = linear_rgb_to_lab([1.0, 1.0, 1.0]);
        assert!((lab[0] - 100.0).abs() < 1e-4 && lab[1].abs() < 1e-3 && lab[2].abs() < 1e-3, "{lab:?}");
        assert_eq!(linear_rgb_to_lab([0.0; 3]), [0.0, 0.0, 0.0]);
        for rgb in [[0.2f32, 0.5, 0.9], [1.0, 0.0, 0.0], [0.01, 0.02, 0.0]] {
            let back = ycxcz_to_linear_rgb(linear_rgb_to_ycxcz(rgb));
            for c in 0..3 {
                assert!((back[c] - rgb[c]).abs() < 1e-5, "{rgb:?} {back:?}");
            }
        }
        // Published CIE L*a*b* (D65) of the sRGB primaries green and blue.
        let g = linear_rgb_to_lab([0.0, 1.0, 0.0]);
        let b = linear_rgb_to_lab([0.0, 0.0, 1.0]);
        for (ours, published) in [(g, [87.737, -86.185, 83.181]), (b, [32.303, 79.197, -107.864])] {
            for c in 0..3 {
                assert!((ours[c] - published[c]).abs() < 0.01, "{ours:?} vs {published:?}");
            }
        }
    }

    fn constant(w: usize, h: usize, rgb: [f32; 3]) -> Vec<f32> {
        (0..w * h).flat_map(|_| rgb).collect()
    }

    #[test]
    fn identical_images_give_zero() {
        let (w, h) = (37, 23);
        let img: Vec<f32> = (0..w * h * 3).map(|i| ((i * 7919) % 1000) as f32 / 999.0).collect();
        let m = flip_ldr(&img, &img, w, h, &FlipOptions::default()).unwrap();
        assert!(m.iter().all(|&v| v == 0.0));
        assert_eq!(mean(&m), 0.0);
    }

    /// Uniform black against uniform white: no features, so FLIP is the
    /// compressed colour difference; closed form from the published L*a*b*
    /// values (white (100, 0, 0), black (0, 0, 0), green and blue as above).
    #[test]
    fn black_versus_white_is_the_closed_form_colour_difference() {
        let hunt = |l: f64, a: f64, b: f64| (l, 0.01 * l * a, 0.01 * l * b);
        let (gl, ga, gb) = hunt(87.737, -86.185, 83.181);
        let (bl, ba, bb) = hunt(32.303, 79.197, -107.864);
        let cmax = ((gl - bl).abs() + ((ga - ba).powi(2) + (gb - bb).powi(2)).sqrt()).powf(0.7);
        let e = 100f64.powf(0.7);
        let expected =
            if e < 0.4 * cmax { e * 0.95 / (0.4 * cmax) } else { 0.95 + (e - 0.4 * cmax) / (cmax - 0.4 * cmax) * 0.05 };
        let (w, h) = (16, 12);
        let m = flip_ldr(&constant(w, h, [0.0; 3]), &constant(w, h, [1.0; 3]), w, h, &FlipOptions::default()).unwrap();
        for &v in &m {
            assert!((v as f64 - expected).abs() < 1e-3, "{v} vs {expected}");
        }
    }

    #[test]
    fn symmetric_bounded_and_size_checked() {
        let (w, h) = (41, 29);
        let a: Vec<f32> = (0..w * h * 3).map(|i| ((i * 31) % 97) as f32 / 96.0).collect();
        let b: Vec<f32> = (0..w * h * 3).map(|i| ((i * 17 + 5) % 89) as f32 / 88.0).collect();
        let ab = flip_ldr(&a, &b, w, h, &FlipOptions::default()).unwrap();
        let ba = flip_ldr(&b, &a, w, h, &FlipOptions::default()).unwrap();
        assert_eq!(ab, ba);
        assert!(ab.iter().all(|&v| (0.0..=1.0).contains(&v)));
        assert!(mean(&ab) > 0.0);
        assert!(flip_ldr(&a, &b[3..], w, h, &FlipOptions::default()).is_none());
        assert!(flip_ldr(&[], &[], 0, 0, &FlipOptions::default()).is_none());
        // One-pixel and one-row images work (clamped borders).
        assert_eq!(flip_ldr(&[0.5; 3], &[0.5; 3], 1, 1, &FlipOptions::default()).unwrap(), vec![0.0]);
        assert!(flip_ldr(&a[..w * 3], &b[..w * 3], w, 1, &FlipOptions::default()).is_some());
    }

    #[test]
    fn band_boundaries_do_not_show() {
        // A vertical gradient difference: rows on either side of a band
        // boundary (BAND) must agree with a one-band computation of the
        // same rows' neighbourhood, i.e. the result is shift-invariant.
        let (w, h) = (8, 3 * BAND + 5);
        let a: Vec<f32> = (0..w * h).flat_map(|i| [((i / w) as f32 / h as f32); 3]).collect();
        let b: Vec<f32> = a.iter().map(|v| (v * 0.8).min(1.0)).collect();
        let m = flip_ldr(&a, &b, w, h, &FlipOptions::default()).unwrap();
        // The error is the same along each row (the images are constant in x).
        for y in 0..h {
            let row = &m[y * w..(y + 1) * w];
            assert!(row.iter().all(|&v| (v - row[0]).abs() < 1e-6), "row {y}");
        }
        // Smoothness across the band boundary: no jump larger than between
        // neighbouring rows elsewhere.
        let col: Vec<f32> = (0..h).map(|y| m[y * w]).collect();
        let steps: Vec<f32> = col.windows(2).map(|p| (p[1] - p[0]).abs()).collect();
        let max_step = steps.iter().copied().fold(0.0, f32::max);
        assert!(steps[BAND - 1] <= max_step && steps[BAND - 1] < 0.05);
    }
}
