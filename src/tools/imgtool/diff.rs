//! `imgtool diff` (pbrt-v4 `cmd/imgtool.cpp` `diff`, spec §1.2): compares an
//! image with a reference by MAE, MSE, MRSE or FLIP, and optionally writes
//! the per-pixel error image.
//!
//! | flag | default | meaning |
//! |---|---|---|
//! | `--channels a,b,..` | `R,G,B` | channels compared (both images need them) |
//! | `--crop x0,x1,y0,y1` | none | crop both first; a negative x1 / y1 is a width / height |
//! | `--metric m` | `MSE` | `MAE`, `MSE`, `MRSE` or `FLIP` (exact spelling) |
//! | `--outfile f` | none | the per-pixel error image |
//! | `--reference f` | (required) | the reference image |
//! | `--fail t`, `--warn t`, `--failpercent p`, `--warnpercent p` | 1e-6, 1e-6, 0, 0 | OpenImageIO `idiff` verdicts (below) |
//!
//! Steps, as pbrt-v4: read the reference and crop it; read the image;
//! select the channels of both; crop the image; check that resolution,
//! channel count, names and colour space agree (an Error, exit 1); replace
//! infinite values by 0 (warning `<file>: clamped N infinite pixel
//! values.`); average all channels of both; compute the metric per channel
//! (`Image::mae`/`mse`/`mrse`; FLIP on both images clamped to [0, 1], 3
//! channels only, `image::flip` with default options). If the largest
//! per-channel error is 0 nothing is printed and the exit code is 0;
//! otherwise
//!
//! ```text
//! Images differ:
//! \t<image> <reference>
//! \tavg = <imageAvg> / <refAvg> (<delta>% delta), <METRIC> = <error>
//! ```
//!
//! goes to stdout (numbers in pbrt-v4's shortest round-trip form, the delta
//! text bold red when |delta| > 0.1, yellow when > 0.001), the error image
//! (float, the compared channels' names, or one `Error` channel for FLIP,
//! with the image's metadata) is written, and the exit code is 1.
//!
//! Deviations: pbrt-v4 lists a `--difftol` option that it never parses
//! (spec §1.2 NOTE); it is not offered here. pbrt-v4 aborts on a crop window
//! with no area; this is a usage error here.
//!
//! # idiff verdicts (our extension)
//! Only when one of `--fail`, `--warn`, `--failpercent`, `--warnpercent` is
//! given, with OpenImageIO `idiff`'s semantics and defaults: a pixel *fails*
//! when any compared channel differs by more than the fail threshold (a NaN
//! difference counts as exceeding), and *warns* likewise for the warn
//! threshold; the verdict is FAILURE when more than `failpercent` % of the
//! pixels fail, else WARNING when more than `warnpercent` % warn, else
//! PASS. After pbrt-v4's report, two lines `\t<n> pixels (<p>%) over <t>`
//! (warn, then fail) and the verdict go to stdout, and the exit code is 0
//! (PASS), 1 (WARNING), 2 (FAILURE), 3 (the images cannot be compared:
//! resolution, channels or colour space) or 4 (a file could not be read or
//! the error image not written). Usage errors still exit 1.

use std::path::Path;

use rayon::prelude::*;

use super::{Ctx, Failure, Usage};
use crate::color::RgbColorSpace;
use crate::image::flip::{self, FlipOptions};
use crate::image::io::{open_lines, ExrLines};
use crate::image::{Image, ImageAndMetadata, ImageChannelDesc, ImageChannelValues};
use crate::util::args::{Arg, Args};
use crate::util::bounds::Bounds2i;
use crate::util::error::{print_error, print_warning, Reporter};
use crate::util::float_fmt::{format_float, printf_g};

pub static USAGE: Usage = Usage {
    usage: "diff [options] <filename>",
    description: "Compute the difference between an image and a reference image\n    according to a variety of metrics and optionally output a\n    difference image.",
    options: r#"
    --channels <names> Comma-separated list of channels to include in comparison.
                       Default: R,G,B.
    --crop <x0,x1,y0,y1> Crop images before performing diff.
    --metric <name>    Error metric to use. (Options: "MAE", "MSE", "MRSE", "FLIP")
    --outfile <name>   Filename to use for saving an image that encodes the
                       absolute value of per-pixel differences.
    --reference <name> Filename for reference image

    FLIP (LDR-FLIP, 67 pixels per degree) is given both images clamped to
    [0,1], their linear values passed on as pbrt-v4 does (FLIP reads its
    input as sRGB). Exit status 0 if the images are identical, 1 if they
    differ or on error.
    (pbrt-v4 also lists a --difftol option that it never implemented; it is
    not accepted here either.)

  Thresholds in the style of OpenImageIO's idiff (any of these flags turns
  them on; the report above is still printed):
    --fail <t>         A pixel fails if any channel differs by more than t.
                       Default: 1e-06
    --failpercent <p>  Allow up to p percent of the pixels to fail. Default: 0
    --warn <t>         A pixel warns if any channel differs by more than t.
                       Default: 1e-06
    --warnpercent <p>  Allow up to p percent of the pixels to warn. Default: 0
    The verdict PASS, WARNING or FAILURE is printed and sets the exit status:
    0 pass, 1 warning, 2 failure, 3 images not comparable (resolution,
    channels, colour space), 4 unreadable input or unwritable --outfile.
"#,
};

/// An error metric of `imgtool diff`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Metric {
    Mae,
    Mse,
    Mrse,
    Flip,
}

impl Metric {
    /// The names pbrt-v4 accepts (case matters, as there).
    pub fn from_name(name: &str) -> Option<Metric> {
        match name {
            "MAE" => Some(Metric::Mae),
            "MSE" => Some(Metric::Mse),
            "MRSE" => Some(Metric::Mrse),
            "FLIP" => Some(Metric::Flip),
            _ => None,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Metric::Mae => "MAE",
            Metric::Mse => "MSE",
            Metric::Mrse => "MRSE",
            Metric::Flip => "FLIP",
        }
    }

    /// The per-value error of `u` against the reference `v` (FLIP's pass
    /// reports the MSE terms alongside), as pbrt-v4 computes it in double.
    #[inline]
    pub fn term(self, u: f64, v: f64) -> f64 {
        match self {
            Metric::Mae => (u - v).abs(),
            Metric::Mse | Metric::Flip => (u - v) * (u - v),
            Metric::Mrse => (u - v) * (u - v) / ((v + 0.01) * (v + 0.01)),
        }
    }

    /// [`term`](Self::term) for four values at once.
    #[inline]
    fn term4(self, u: glam::DVec4, v: glam::DVec4) -> glam::DVec4 {
        let d = u - v;
        match self {
            Metric::Mae => d.abs(),
            Metric::Mse | Metric::Flip => d * d,
            Metric::Mrse => d * d / ((v + 0.01) * (v + 0.01)),
        }
    }
}

/// idiff's thresholds (OpenImageIO `idiff` defaults).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Thresholds {
    pub fail: f32,
    pub fail_percent: f32,
    pub warn: f32,
    pub warn_percent: f32,
}

impl Default for Thresholds {
    fn default() -> Thresholds {
        Thresholds { fail: 1e-6, fail_percent: 0.0, warn: 1e-6, warn_percent: 0.0 }
    }
}

/// idiff's verdict; the value is the exit code.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verdict {
    Pass = 0,
    Warning = 1,
    Failure = 2,
}

impl Verdict {
    pub fn word(self) -> &'static str {
        match self {
            Verdict::Pass => "PASS",
            Verdict::Warning => "WARNING",
            Verdict::Failure => "FAILURE",
        }
    }
}

/// Exit codes of the idiff mode besides the verdicts.
pub const EXIT_NOT_COMPARABLE: i32 = 3;
pub const EXIT_FILE: i32 = 4;

/// idiff's rule: FAILURE when more than `fail_percent` % of the pixels
/// fail, else WARNING when more than `warn_percent` % warn, else PASS.
pub fn verdict(n_warn: u64, n_fail: u64, n_pixels: u64, t: &Thresholds) -> Verdict {
    let n = n_pixels as f64;
    if n_fail as f64 > t.fail_percent as f64 / 100.0 * n {
        Verdict::Failure
    } else if n_warn as f64 > t.warn_percent as f64 / 100.0 * n {
        Verdict::Warning
    } else {
        Verdict::Pass
    }
}

/// The result of comparing two compatible images.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// The metric per channel (FLIP: the mean FLIP value in every channel).
    pub error: ImageChannelValues,
    /// The average over all channels of the image and of the reference,
    /// after infinite values were replaced by 0.
    pub image_average: f32,
    pub reference_average: f32,
    /// Per-pixel errors when asked for (float, the channels' names; FLIP:
    /// one `Error` channel).
    pub error_image: Option<Image>,
    /// How many infinite values were replaced in each.
    pub image_infinities: u64,
    pub reference_infinities: u64,
    /// With thresholds: pixels over the warn and over the fail threshold.
    pub over: Option<(u64, u64)>,
}

/// Per-chunk partial results of [`fused_pass`].
#[derive(Clone, Default)]
struct Partial {
    err: Vec<f64>,
    sum_a: Vec<f64>,
    sum_b: Vec<f64>,
    inf_a: u64,
    inf_b: u64,
    n_warn: u64,
    n_fail: u64,
}

impl Partial {
    fn new(nc: usize) -> Partial {
        Partial { err: vec![0.0; nc], sum_a: vec![0.0; nc], sum_b: vec![0.0; nc], ..Default::default() }
    }
    fn merge(mut self, o: Partial) -> Partial {
        for (d, s) in [(&mut self.err, &o.err), (&mut self.sum_a, &o.sum_a), (&mut self.sum_b, &o.sum_b)] {
            d.iter_mut().zip(s).for_each(|(x, y)| *x += y);
        }
        self.inf_a += o.inf_a;
        self.inf_b += o.inf_b;
        self.n_warn += o.n_warn;
        self.n_fail += o.n_fail;
        self
    }
}

/// Pixels per parallel chunk.
const CHUNK: usize = 16384;

/// The per-chunk body of [`fused_pass`] for `N` channels (a constant, so
/// the accumulators live in registers), with the metric's term `term`.
fn chunk_kernel<const N: usize>(
    ca: &[f32],
    cb: &[f32],
    ce: Option<&mut [f32]>,
    thresholds: Option<&Thresholds>,
    term: impl Fn(f64, f64) -> f64 + Copy,
) -> Partial {
    // Separate instances with and without the error image and the counts,
    // so the hot loop has no branches on them.
    match (ce, thresholds) {
        (Some(ce), Some(t)) => chunk_kernel_impl::<N, true, true>(ca, cb, ce, t.warn, t.fail, term),
        (Some(ce), None) => chunk_kernel_impl::<N, true, false>(ca, cb, ce, 0.0, 0.0, term),
        (None, Some(t)) => chunk_kernel_impl::<N, false, true>(ca, cb, &mut [], t.warn, t.fail, term),
        (None, None) => chunk_kernel_impl::<N, false, false>(ca, cb, &mut [], 0.0, 0.0, term),
    }
}

fn chunk_kernel_impl<const N: usize, const WRITE: bool, const COUNT: bool>(
    ca: &[f32],
    cb: &[f32],
    ce: &mut [f32],
    warn: f32,
    fail: f32,
    term: impl Fn(f64, f64) -> f64,
) -> Partial {
    let (mut err, mut sa, mut sb) = ([0.0f64; N], [0.0f64; N], [0.0f64; N]);
    let (mut inf_a, mut inf_b, mut n_warn, mut n_fail) = (0u64, 0u64, 0u64, 0u64);
    for (i, (pa, pb)) in ca.chunks_exact(N).zip(cb.chunks_exact(N)).enumerate() {
        let (mut warned, mut failed) = (false, false);
        for c in 0..N {
            let (u, v) = (pa[c], pb[c]);
            inf_a += u.is_infinite() as u64;
            inf_b += v.is_infinite() as u64;
            let u = if u.is_infinite() { 0.0 } else { u };
            let v = if v.is_infinite() { 0.0 } else { v };
            sa[c] += u as f64;
            sb[c] += v as f64;
            let e = term(u as f64, v as f64);
            // Infinite terms are skipped (and left 0 in the error image).
            let e = if e.is_infinite() { 0.0 } else { e };
            err[c] += e;
            if WRITE {
                ce[i * N + c] = if e.is_nan() { 0.0 } else { e as f32 };
            }
            if COUNT {
                let ad = (u - v).abs();
                // A NaN difference counts as over.
                warned |= ad.is_nan() || ad > warn;
                failed |= ad.is_nan() || ad > fail;
            }
        }
        n_warn += warned as u64;
        n_fail += failed as u64;
    }
    Partial { err: err.to_vec(), sum_a: sa.to_vec(), sum_b: sb.to_vec(), inf_a, inf_b, n_warn, n_fail }
}

/// One channel's sums over a run of values (see [`PlaneSums`]).
struct PlaneSums {
    err: f64,
    sum_a: f64,
    sum_b: f64,
    inf_a: u64,
    inf_b: u64,
}

/// The sums of [`chunk_kernel_impl`] for one channel of one line, with the
/// same treatment of infinities, in four interleaved partial sums so that
/// the loop vectorises (a single f64 sum is a chain of dependent adds).
fn plane_kernel(a: &[f32], b: &[f32], metric: Metric) -> PlaneSums {
    use glam::{DVec4, Vec4};
    let term = |u: f64, v: f64| metric.term(u, v);
    let term4 = |u: DVec4, v: DVec4| {
        let e = metric.term4(u, v);
        // Infinite terms (MRSE can give them for finite values) are
        // skipped; the terms are never negative.
        DVec4::select(e.cmpeq(DVec4::INFINITY), DVec4::ZERO, e)
    };
    // Four lanes of sums, each taking every fourth value, for the runs with
    // no infinities (almost all): vector code without selections.
    let (mut err4, mut sa4, mut sb4) = (DVec4::ZERO, DVec4::ZERO, DVec4::ZERO);
    // The rest, one value at a time, with infinities counted and replaced
    // by 0 as in `chunk_kernel_impl`.
    let (mut err, mut sa, mut sb) = (0.0f64, 0.0f64, 0.0f64);
    let (mut inf_a, mut inf_b) = (0u64, 0u64);
    let mut one = |u: f32, v: f32| {
        inf_a += u.is_infinite() as u64;
        inf_b += v.is_infinite() as u64;
        let u = if u.is_infinite() { 0.0 } else { u };
        let v = if v.is_infinite() { 0.0 } else { v };
        sa += u as f64;
        sb += v as f64;
        let e = term(u as f64, v as f64);
        err += if e.is_infinite() { 0.0 } else { e };
    };
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (pa, pb) in ca.zip(cb) {
        let (u, v) = (Vec4::from_slice(pa), Vec4::from_slice(pb));
        if !(u.is_finite() & v.is_finite()) {
            // NaN is not infinite: such runs go value by value too, with
            // the same result.
            pa.iter().zip(pb).for_each(|(&u, &v)| one(u, v));
            continue;
        }
        let (u, v) = (u.as_dvec4(), v.as_dvec4());
        sa4 += u;
        sb4 += v;
        err4 += term4(u, v);
    }
    ra.iter().zip(rb).for_each(|(&u, &v)| one(u, v));
    PlaneSums {
        err: err + err4.element_sum(),
        sum_a: sa + sa4.element_sum(),
        sum_b: sb + sb4.element_sum(),
        inf_a,
        inf_b,
    }
}

/// [`chunk_kernel`] for any channel count: the common counts get their own
/// instances; others go one channel at a time through the 1-channel one
/// (on strided copies).
fn chunk_dispatch(
    ca: &[f32],
    cb: &[f32],
    ce: Option<&mut [f32]>,
    nc: usize,
    metric: Metric,
    thresholds: Option<&Thresholds>,
) -> Partial {
    fn with<const N: usize>(
        ca: &[f32],
        cb: &[f32],
        ce: Option<&mut [f32]>,
        metric: Metric,
        t: Option<&Thresholds>,
    ) -> Partial {
        // One instance per metric, so the term is a constant in each loop.
        match metric {
            Metric::Mae => chunk_kernel::<N>(ca, cb, ce, t, |u, v| Metric::Mae.term(u, v)),
            Metric::Mse | Metric::Flip => chunk_kernel::<N>(ca, cb, ce, t, |u, v| Metric::Mse.term(u, v)),
            Metric::Mrse => chunk_kernel::<N>(ca, cb, ce, t, |u, v| Metric::Mrse.term(u, v)),
        }
    }
    match nc {
        1 => with::<1>(ca, cb, ce, metric, thresholds),
        2 => with::<2>(ca, cb, ce, metric, thresholds),
        3 => with::<3>(ca, cb, ce, metric, thresholds),
        4 => with::<4>(ca, cb, ce, metric, thresholds),
        _ => {
            // Per channel; a pixel warns/fails if any channel does, so the
            // counts are taken over the whole pixel afterwards.
            let np = ca.len() / nc;
            let mut total = Partial::new(nc);
            let mut ce = ce;
            let mut flags = vec![(false, false); np];
            for c in 0..nc {
                let a: Vec<f32> = ca.iter().skip(c).step_by(nc).copied().collect();
                let b: Vec<f32> = cb.iter().skip(c).step_by(nc).copied().collect();
                let mut e1 = ce.as_ref().map(|_| vec![0.0f32; np]);
                let p = with::<1>(&a, &b, e1.as_deref_mut(), metric, None);
                if let (Some(ce), Some(e1)) = (ce.as_deref_mut(), e1) {
                    for (i, e) in e1.into_iter().enumerate() {
                        ce[i * nc + c] = e;
                    }
                }
                if let Some(t) = thresholds {
                    for (f, (&u, &v)) in flags.iter_mut().zip(a.iter().zip(&b)) {
                        let z = |x: f32| if x.is_infinite() { 0.0 } else { x };
                        let ad = (z(u) - z(v)).abs();
                        f.0 |= ad.is_nan() || ad > t.warn;
                        f.1 |= ad.is_nan() || ad > t.fail;
                    }
                }
                total.err[c] = p.err[0];
                total.sum_a[c] = p.sum_a[0];
                total.sum_b[c] = p.sum_b[0];
                total.inf_a += p.inf_a;
                total.inf_b += p.inf_b;
            }
            if thresholds.is_some() {
                total.n_warn = flags.iter().filter(|f| f.0).count() as u64;
                total.n_fail = flags.iter().filter(|f| f.1).count() as u64;
            }
            total
        }
    }
}

/// One pass over both images' values (`nc` interleaved channels): the
/// infinity clamp, both per-channel sums, the metric's per-channel sums
/// with the per-value errors into `errors` (MAE/MSE/MRSE as pbrt-v4's
/// `Image::MAE`/`MSE`/`MRSE`, which `Image::mae`/`mse`/`mrse` in
/// `image/ops.rs` also implement: terms in f64, infinite terms skipped),
/// and the idiff counts. Fusing them reads each image once, which is what
/// makes a 4K diff fast. Chunk sums are added in order, so the result does
/// not depend on the thread count.
fn fused_pass(
    a: &[f32],
    b: &[f32],
    nc: usize,
    metric: Metric,
    thresholds: Option<&Thresholds>,
    errors: Option<&mut [f32]>,
) -> Partial {
    let n = CHUNK * nc;
    let work = |ca: &[f32], cb: &[f32], ce: Option<&mut [f32]>| chunk_dispatch(ca, cb, ce, nc, metric, thresholds);
    let parts: Vec<Partial> = match errors {
        Some(e) => a
            .par_chunks(n)
            .zip(b.par_chunks(n))
            .zip(e.par_chunks_mut(n))
            .map(|((ca, cb), ce)| work(ca, cb, Some(ce)))
            .collect(),
        None => a.par_chunks(n).zip(b.par_chunks(n)).map(|(ca, cb)| work(ca, cb, None)).collect(),
    };
    parts.into_iter().fold(Partial::new(nc), Partial::merge)
}

/// Compares `image` with `reference`, which must have the same resolution
/// and channels (check with [`check_compatibility`] first), from pbrt-v4's
/// infinity clamp on. `want_error_image` computes the per-pixel error
/// image; `thresholds` the idiff counts. The error is a message (FLIP with
/// other than 3 channels, or images of different shapes).
pub fn compare(
    image: &Image,
    reference: &Image,
    metric: Metric,
    want_error_image: bool,
    thresholds: Option<&Thresholds>,
) -> Result<Comparison, String> {
    let nc = image.n_channels();
    if nc == 0 || nc != reference.n_channels() || image.resolution() != reference.resolution() {
        return Err("images of different shapes cannot be compared".into());
    }
    if metric == Metric::Flip && nc != 3 {
        return Err("only 3 channel images are currently supported for FLIP.".into());
    }
    let (a, b) = (image.linear_values(), reference.linear_values());
    let res = image.resolution();
    let mut errors = (want_error_image && metric != Metric::Flip).then(|| vec![0.0f32; a.len()]);
    let p = fused_pass(&a, &b, nc, metric, thresholds, errors.as_deref_mut());
    let npix = (res[0] as f32 * res[1] as f32) as f64;
    let mean = |s: &[f64]| ImageChannelValues(s.iter().map(|&v| (v / npix) as f32).collect());
    let names: Vec<&str> = image.channel_names().iter().map(|s| s.as_str()).collect();
    let (error, error_image) = if metric == Metric::Flip {
        // Both images clamped to [0, 1], infinities already replaced by 0.
        let clamp = |v: &[f32]| {
            v.par_iter().map(|&x| if x.is_infinite() { 0.0 } else { x.clamp(0.0, 1.0) }).collect::<Vec<f32>>()
        };
        let map = flip::flip_ldr(&clamp(&b), &clamp(&a), image.width(), image.height(), &FlipOptions::default())
            .ok_or("FLIP: image buffer size mismatch")?;
        let m = flip::mean(&map) as f32;
        let ei = if want_error_image { Image::from_f32(map, res, &["Error"]) } else { None };
        (ImageChannelValues(vec![m; nc]), ei)
    } else {
        (mean(&p.err), errors.and_then(|e| Image::from_f32(e, res, &names)))
    };
    Ok(Comparison { error, error_image, ..finish(&p, res, thresholds.is_some()) })
}

/// The comparison from the sums of [`fused_pass`] (no error image; the
/// per-channel metric is the mean of the terms).
fn finish(p: &Partial, res: [i32; 2], counted: bool) -> Comparison {
    // pbrt-v4 divides the f64 sums by Float(x)·Float(y).
    let npix = (res[0] as f32 * res[1] as f32) as f64;
    let mean = |s: &[f64]| ImageChannelValues(s.iter().map(|&v| (v / npix) as f32).collect());
    Comparison {
        error: mean(&p.err),
        image_average: mean(&p.sum_a).average(),
        reference_average: mean(&p.sum_b).average(),
        error_image: None,
        image_infinities: p.inf_a,
        reference_infinities: p.inf_b,
        over: counted.then_some((p.n_warn, p.n_fail)),
    }
}

/// The comparison of two EXR files a band of lines at a time, both bands
/// decoded and compared in the same task (`ExrLines`), so neither image is
/// ever held in memory and each value is touched once: what makes a 4K
/// diff fast. The numbers are those of [`compare`] on the whole images
/// (same terms, same f64 sums added in band order, whatever the thread
/// count). `None` when some band cannot be decoded: the caller then reads
/// the files whole, which reports what is wrong with them.
fn compare_streamed(
    image: &ExrLines,
    channels: &[usize],
    reference: &ExrLines,
    ref_channels: &[usize],
    metric: Metric,
    thresholds: Option<&Thresholds>,
) -> Option<Comparison> {
    let nc = channels.len();
    let parts: Option<Vec<Partial>> = (0..image.band_count())
        .into_par_iter()
        .map_init(
            || (Vec::new(), Vec::new(), Vec::new()),
            |(scratch, a, b), k| {
                // Without thresholds nothing is per pixel, so each line is
                // compared a channel at a time in the file's own layout.
                let planar = thresholds.is_none();
                image.read_band(k, channels, planar, scratch, a).ok()?;
                reference.read_band(k, ref_channels, planar, scratch, b).ok()?;
                if !planar {
                    return Some(chunk_dispatch(a, b, None, nc, metric, thresholds));
                }
                let w = image.resolution()[0] as usize;
                let mut p = Partial::new(nc);
                for (la, lb) in a.chunks_exact(w * nc).zip(b.chunks_exact(w * nc)) {
                    for (c, (pa, pb)) in la.chunks_exact(w).zip(lb.chunks_exact(w)).enumerate() {
                        let q = plane_kernel(pa, pb, metric);
                        p.err[c] += q.err;
                        p.sum_a[c] += q.sum_a;
                        p.sum_b[c] += q.sum_b;
                        p.inf_a += q.inf_a;
                        p.inf_b += q.inf_b;
                    }
                }
                Some(p)
            },
        )
        .collect();
    let p = parts?.into_iter().fold(Partial::new(nc), Partial::merge);
    Some(finish(&p, image.resolution(), thresholds.is_some()))
}

/// Why two images cannot be compared.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Incompatible {
    /// Resolution or channel count: idiff's "different sizes".
    Size(String),
    /// Channel names or colour space.
    Other(String),
}

impl Incompatible {
    pub fn message(&self) -> &str {
        match self {
            Incompatible::Size(m) | Incompatible::Other(m) => m,
        }
    }
}

/// pbrt-v4's `checkImageCompatibility`, with its messages.
pub fn check_compatibility(
    file1: &str,
    im1: &Image,
    cs1: &RgbColorSpace,
    file2: &str,
    im2: &Image,
    cs2: &RgbColorSpace,
) -> Result<(), Incompatible> {
    let (a, b) = ((im1.resolution(), im1.channel_names()), (im2.resolution(), im2.channel_names()));
    check_shapes(file1, a, cs1, file2, b, cs2)
}

/// [`check_compatibility`] on resolutions and channel names.
fn check_shapes(
    file1: &str,
    (r1, names1): ([i32; 2], &[String]),
    cs1: &RgbColorSpace,
    file2: &str,
    (r2, names2): ([i32; 2], &[String]),
    cs2: &RgbColorSpace,
) -> Result<(), Incompatible> {
    if r1 != r2 {
        return Err(Incompatible::Size(format!(
            "{file1}: image resolution ({}, {}) doesn't match \"{file2}\" ({}, {}).",
            r1[0], r1[1], r2[0], r2[1]
        )));
    }
    if names1.len() != names2.len() {
        return Err(Incompatible::Size(format!(
            "{file1}: image channel count {} doesn't match \"{file2}\", {}.",
            names1.len(),
            names2.len()
        )));
    }
    if names1 != names2 {
        return Err(Incompatible::Other(format!(
            "{file1}: warning: image channel names \"{}\" don't match \"{file2}\" with \"{}\".",
            names1.join(", "),
            names2.join(", ")
        )));
    }
    if cs1 != cs2 {
        return Err(Incompatible::Other(format!("{file1}: color space does not match \"{file2}\".")));
    }
    Ok(())
}

/// pbrt-v4's crop window rule: negative x1 / y1 are taken as deltas from
/// x0 / y0; the crop applies when x0 ≥ 0 and y0 ≥ 0. `Bounds2i` of the two
/// corners, sorted per axis as pbrt-v4's `Bounds2` constructor does.
pub fn crop_bounds(window: [i32; 4]) -> Option<Bounds2i> {
    let [x0, mut x1, y0, mut y1] = window;
    if x1 < 0 {
        x1 = x0.saturating_sub(x1);
    }
    if y1 < 0 {
        y1 = y0.saturating_sub(y1);
    }
    (x0 >= 0 && y0 >= 0).then(|| Bounds2i::new([x0.min(x1), y0.min(y1)], [x0.max(x1), y0.max(y1)]))
}

/// Text in pbrt-v4's bold red (`Red`, `util/print.h`).
pub fn red(s: &str) -> String {
    format!("\x1b[1m\x1b[31m{s}\x1b[0m")
}

/// Text in pbrt-v4's bold yellow (`Yellow`).
pub fn yellow(s: &str) -> String {
    format!("\x1b[1m\x1b[38;5;100m{s}\x1b[0m")
}

/// The report's lines after `Images differ:` (pbrt-v4's `Printf`).
pub fn report(image_file: &str, reference_file: &str, metric: Metric, c: &Comparison) -> String {
    let delta = 100.0f32 * (c.image_average - c.reference_average) / c.reference_average;
    let mut delta_text = format!("{}% delta", format_float(delta));
    if delta.abs() > 0.1 {
        delta_text = red(&delta_text);
    } else if delta.abs() > 0.001 {
        delta_text = yellow(&delta_text);
    }
    format!(
        "Images differ:\n\t{image_file} {reference_file}\n\tavg = {} / {} ({delta_text}), {} = {}\n",
        format_float(c.image_average),
        format_float(c.reference_average),
        metric.name(),
        format_float(c.error.average())
    )
}

struct Options {
    outfile: String,
    image_file: String,
    reference_file: String,
    metric: Metric,
    channels: String,
    crop: Option<Bounds2i>,
    thresholds: Option<Thresholds>,
}

fn parse(argv: &[String]) -> Result<Options, Failure> {
    let (mut outfile, mut image_file, mut reference_file) = (String::new(), String::new(), String::new());
    let mut metric = "MSE".to_string();
    let mut channels = "R,G,B".to_string();
    let mut crop = [-1i32, 0, -1, 0];
    let mut t = Thresholds::default();
    let mut idiff = false;
    let mut args = Args::new(argv.iter().cloned());
    while let Some(arg) = args.next() {
        match arg {
            Arg::Positional(p) if image_file.is_empty() => image_file = p,
            Arg::Positional(p) => return Err(Failure::Usage(format!("{p}: excess argument"))),
            Arg::Option(raw) => {
                let known = args.set("outfile", &mut outfile)?
                    || args.set("reference", &mut reference_file)?
                    || args.set("metric", &mut metric)?
                    || args.set("channels", &mut channels)?
                    || args.set("crop", &mut crop)?;
                if known {
                    continue;
                }
                let thresholds = args.set("fail", &mut t.fail)?
                    || args.set("failpercent", &mut t.fail_percent)?
                    || args.set("warn", &mut t.warn)?
                    || args.set("warnpercent", &mut t.warn_percent)?;
                if !thresholds {
                    return Err(Failure::Usage(format!("{raw}: unknown command flag")));
                }
                idiff = true;
            }
        }
    }
    if image_file.is_empty() {
        return Err(Failure::Usage("must specify image to compute difference with.".into()));
    }
    if reference_file.is_empty() {
        return Err(Failure::Usage("must specify --reference image".into()));
    }
    let Some(metric) = Metric::from_name(&metric) else {
        return Err(Failure::Usage(format!("{metric}: --metric must be \"MAE\", \"MSE\", \"MRSE\", or \"FLIP\".")));
    };
    let crop = crop_bounds(crop);
    if let Some(b) = crop {
        if b.area() <= 0 {
            return Err(Failure::Usage("--crop: the crop window has no area".into()));
        }
    }
    for (name, v) in
        [("fail", t.fail), ("failpercent", t.fail_percent), ("warn", t.warn), ("warnpercent", t.warn_percent)]
    {
        if v.is_nan() || v < 0.0 {
            return Err(Failure::Usage(format!("--{name} must be a number >= 0")));
        }
    }
    Ok(Options { outfile, image_file, reference_file, metric, channels, crop, thresholds: idiff.then_some(t) })
}

/// The selected channels (no copy when that is all of them in order).
fn select(image: Image, desc: &ImageChannelDesc) -> Image {
    if desc.is_identity() && desc.len() == image.n_channels() {
        image
    } else {
        image.select_channels(desc)
    }
}

pub fn run(argv: &[String], ctx: &mut Ctx) -> Result<i32, Failure> {
    let o = parse(argv)?;
    let idiff = o.thresholds.is_some();
    // In idiff mode errors are reported here with idiff's exit codes;
    // otherwise pbrt-v4's exit 1.
    let fail = |ctx: &mut Ctx, msg: &str, idiff_code: i32| {
        print_error(ctx.err, msg);
        if idiff {
            idiff_code
        } else {
            1
        }
    };
    if let Some(code) = run_streamed(&o, ctx) {
        return Ok(code);
    }
    let read = |file: &str| crate::image::read(Path::new(file));

    let ref_read = read(&o.reference_file);
    let ImageAndMetadata { image: mut ref_image, metadata: ref_metadata } = match ref_read {
        Ok(r) => r,
        Err(e) if idiff => return Ok(fail(ctx, &e.to_string(), EXIT_FILE)),
        Err(e) => return Err(e.into()),
    };
    if let Some(b) = o.crop {
        ref_image = ref_image.crop(b);
    }
    let ImageAndMetadata { mut image, metadata } = match read(&o.image_file) {
        Ok(r) => r,
        Err(e) if idiff => return Ok(fail(ctx, &e.to_string(), EXIT_FILE)),
        Err(e) => return Err(e.into()),
    };

    let wanted: Vec<&str> = o.channels.split(',').collect();
    let Ok(ref_desc) = ref_image.get_channel_desc(&wanted) else {
        let msg = format!("{}: image does not have \"{}\" channels.", o.reference_file, o.channels);
        return Ok(fail(ctx, &msg, EXIT_NOT_COMPARABLE));
    };
    ref_image = select(ref_image, &ref_desc);
    let Ok(desc) = image.get_channel_desc(&wanted) else {
        let msg = format!("{}: image does not have \"{}\" channels.", o.image_file, o.channels);
        return Ok(fail(ctx, &msg, EXIT_NOT_COMPARABLE));
    };
    image = select(image, &desc);
    if let Some(b) = o.crop {
        image = image.crop(b);
    }
    if let Err(e) = check_compatibility(
        &o.image_file,
        &image,
        metadata.get_color_space(),
        &o.reference_file,
        &ref_image,
        ref_metadata.get_color_space(),
    ) {
        return Ok(fail(ctx, e.message(), EXIT_NOT_COMPARABLE));
    }

    let want_error_image = !o.outfile.is_empty();
    let c = match compare(&image, &ref_image, o.metric, want_error_image, o.thresholds.as_ref()) {
        Ok(c) => c,
        Err(msg) => return Ok(fail(ctx, &format!("{}: {msg}", o.reference_file), EXIT_NOT_COMPARABLE)),
    };
    let code = print_outcome(&o, &c, (image.width() * image.height()) as u64, ctx);
    let differ = c.error.max_value() != 0.0;
    if let (true, Some(error_image)) = (differ, &c.error_image) {
        if let Err(e) = crate::image::write(error_image, &metadata, Path::new(&o.outfile)) {
            print_error(ctx.err, &e.to_string());
            return Ok(if idiff { EXIT_FILE } else { 1 });
        }
    }
    Ok(code)
}

/// The infinity warnings, pbrt-v4's report when the images differ and the
/// idiff lines; returns the exit code.
fn print_outcome(o: &Options, c: &Comparison, n_pixels: u64, ctx: &mut Ctx) -> i32 {
    if c.image_infinities > 0 {
        print_warning(ctx.err, &format!("{}: clamped {} infinite pixel values.", o.image_file, c.image_infinities));
    }
    if c.reference_infinities > 0 {
        print_warning(
            ctx.err,
            &format!("{}: clamped {} infinite pixel values.", o.reference_file, c.reference_infinities),
        );
    }
    let differ = c.error.max_value() != 0.0;
    if differ {
        let _ = write!(ctx.out, "{}", report(&o.image_file, &o.reference_file, o.metric, c));
    }
    match &o.thresholds {
        None => i32::from(differ),
        Some(t) => {
            let (n_warn, n_fail) = c.over.unwrap_or((0, 0));
            let pct = |n: u64| printf_g(100.0 * n as f64 / n_pixels.max(1) as f64, 0, Some(3));
            let v = verdict(n_warn, n_fail, n_pixels, t);
            let _ = writeln!(ctx.out, "\t{n_warn} pixels ({}%) over {}", pct(n_warn), printf_g(t.warn as f64, 0, None));
            let _ = writeln!(ctx.out, "\t{n_fail} pixels ({}%) over {}", pct(n_fail), printf_g(t.fail as f64, 0, None));
            let _ = writeln!(ctx.out, "{}", v.word());
            v as i32
        }
    }
}

/// The whole command through [`compare_streamed`] when it applies: two EXR
/// files of the kind `ExrLines` reads, no crop, no error image, not FLIP,
/// the channels found and the images comparable. `None` otherwise, or on
/// any problem with the files, and the general path then does the work
/// (and reports the problem).
fn run_streamed(o: &Options, ctx: &mut Ctx) -> Option<i32> {
    let is_exr = |f: &str| Path::new(f).extension().is_some_and(|e| e.eq_ignore_ascii_case("exr"));
    if o.crop.is_some() || !o.outfile.is_empty() || o.metric == Metric::Flip {
        return None;
    }
    if !is_exr(&o.image_file) || !is_exr(&o.reference_file) {
        return None;
    }
    let (ref_bytes, bytes) = rayon::join(
        || crate::util::file::read_bytes(Path::new(&o.reference_file)),
        || crate::util::file::read_bytes(Path::new(&o.image_file)),
    );
    let (ref_bytes, bytes) = (ref_bytes.ok()?, bytes.ok()?);
    // Warnings (an unknown colour space) are printed by the general path
    // when it runs; keep them back until this one is known to apply.
    let mut ref_reporter = Reporter::silent();
    let mut reporter = Reporter::silent();
    let reference = open_lines(&ref_bytes, &o.reference_file, &mut ref_reporter).ok()??;
    let image = open_lines(&bytes, &o.image_file, &mut reporter).ok()??;
    let wanted: Vec<&str> = o.channels.split(',').collect();
    let find = |names: &[String]| -> Option<Vec<usize>> {
        wanted.iter().map(|w| names.iter().position(|n| n == w)).collect()
    };
    let (ref_channels, channels) = (find(reference.channel_names())?, find(image.channel_names())?);
    let names = |l: &ExrLines, ch: &[usize]| -> Vec<String> { ch.iter().map(|&i| l.channel_names()[i].clone()).collect() };
    let (ref_names, image_names) = (names(&reference, &ref_channels), names(&image, &channels));
    check_shapes(
        &o.image_file,
        (image.resolution(), &image_names),
        image.metadata().get_color_space(),
        &o.reference_file,
        (reference.resolution(), &ref_names),
        reference.metadata().get_color_space(),
    )
    .ok()?;
    let c = compare_streamed(&image, &channels, &reference, &ref_channels, o.metric, o.thresholds.as_ref())?;
    for d in ref_reporter.diagnostics.iter().chain(&reporter.diagnostics) {
        eprintln!("{}", d.colored());
    }
    let res = image.resolution();
    Some(print_outcome(o, &c, res[0] as u64 * res[1] as u64, ctx))
}
