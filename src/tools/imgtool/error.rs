//! `imgtool error` (pbrt-v4 `cmd/imgtool.cpp` `error`, spec §1.2): the
//! average error of a set of renders against a reference, and optionally
//! an image of the per-pixel variance across the set.
//!
//! | flag | default | meaning |
//! |---|---|---|
//! | `--crop x0,x1,y0,y1` | none | crop every image first (negative x1 / y1: width / height) |
//! | `--errorfile f` | none | one-channel float image named after the metric: per-pixel variance |
//! | `--metric m` | `MSE` | `MAE`, `MSE` or `MRSE` |
//! | `--reference f` | (required) | the reference image |
//!
//! Every regular file whose name starts with the given prefix (in its
//! folder; pbrt-v4 `MatchingFilenames`) is read, cropped and compared with
//! the reference by the metric, averaged over its channels. Every file must
//! carry `samplesPerPixel` metadata and all must agree (`<file>: spp N
//! mismatch. <first> has M.`, exit 1). Prints `<METRIC> estimate = %.9g`.
//! The error file holds, per pixel, the sample variance across the files
//! of each channel's value (for MRSE of value / (0.01 + reference)),
//! averaged over the channels.
//!
//! Deviations from pbrt-v4, deliberate:
//! - The estimate is the mean of the per-file errors, sum / n. pbrt-v4
//!   divides the sum by n − 1 (spec §1.2 NOTE), which overstates the error
//!   of n independent renders by n/(n − 1) and divides by zero for a single
//!   file. (The per-pixel variance in the error file rightly uses n − 1.)
//! - A file without `samplesPerPixel`, or whose resolution or channels do
//!   not match the reference, is an error naming the file (pbrt-v4 aborts
//!   on a failed CHECK). The reference's channels are matched by name.
//! - Files are listed in name order (pbrt-v4 takes directory order).
//! - `FLIP` is refused, as in pbrt-v4; use `imgtool diff --metric FLIP`.

use std::path::Path;

use rayon::prelude::*;

use super::{Ctx, Failure, Usage};
use crate::image::{Image, ImageChannelDesc};
use crate::util::args::{Arg, Args};
use crate::util::float_fmt::printf_g;

use super::diff::crop_bounds;

pub static USAGE: Usage = Usage {
    usage: "error [options] <filename prefix>",
    description: "Compute the average error of a set of images with respect to a\n    reference image. All image files starting with <filename prefix>\n    are used to compute error.",
    options: r#"
    --crop <x0,x1,y0,y1> Crop images before performing diff.
    --errorfile <name>   Output average error image.
    --metric <name>      Error metric to use. (Options: "MAE", "MSE", "MRSE")
    --reference <name>   Reference image filename.

    The estimate printed is the mean of the files' errors (sum / n); pbrt-v4
    divides the sum by n - 1 instead. The error image holds each pixel's
    variance across the files, averaged over the channels. FLIP is not
    offered here (use "imgtool diff --metric FLIP").
"#,
};

/// The metrics `error` accepts.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorMetric {
    Mae,
    Mse,
    Mrse,
}

impl ErrorMetric {
    pub fn from_name(name: &str) -> Option<ErrorMetric> {
        match name {
            "MAE" => Some(ErrorMetric::Mae),
            "MSE" => Some(ErrorMetric::Mse),
            "MRSE" => Some(ErrorMetric::Mrse),
            _ => None,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            ErrorMetric::Mae => "MAE",
            ErrorMetric::Mse => "MSE",
            ErrorMetric::Mrse => "MRSE",
        }
    }
}

/// Per-pixel, per-channel running mean and sum of squared deviations
/// across images (Welford; pbrt-v4 `VarianceEstimator`).
pub struct PixelVariance {
    n: u64,
    mean: Vec<f64>,
    s: Vec<f64>,
}

impl PixelVariance {
    pub fn new(len: usize) -> PixelVariance {
        PixelVariance { n: 0, mean: vec![0.0; len], s: vec![0.0; len] }
    }
    /// Adds one image's values (same length as at creation).
    pub fn add(&mut self, values: &[f32]) {
        self.n += 1;
        let n = self.n as f64;
        self.mean.par_iter_mut().zip(self.s.par_iter_mut()).zip(values.par_iter()).for_each(|((m, s), &x)| {
            let x = x as f64;
            let d = x - *m;
            *m += d / n;
            *s += d * (x - *m);
        });
    }
    /// The sample variance (divided by n − 1; 0 for fewer than 2 images).
    pub fn variance(&self) -> Vec<f64> {
        if self.n < 2 {
            return vec![0.0; self.s.len()];
        }
        let d = (self.n - 1) as f64;
        self.s.iter().map(|s| s / d).collect()
    }
}

pub fn run(argv: &[String], ctx: &mut Ctx) -> Result<i32, Failure> {
    let (mut reference_file, mut error_file, mut metric) = (String::new(), String::new(), "MSE".to_string());
    let mut prefix = String::new();
    let mut crop = [-1i32, 0, -1, 0];
    let mut args = Args::new(argv.iter().cloned());
    while let Some(arg) = args.next() {
        match arg {
            Arg::Positional(p) if prefix.is_empty() && !p.is_empty() => prefix = p,
            Arg::Positional(p) => return Err(Failure::Usage(format!("{p}: unknown argument"))),
            Arg::Option(raw) => {
                if !(args.set("reference", &mut reference_file)?
                    || args.set("errorfile", &mut error_file)?
                    || args.set("metric", &mut metric)?
                    || args.set("crop", &mut crop)?)
                {
                    return Err(Failure::Usage(format!("{raw}: unknown argument")));
                }
            }
        }
    }
    if prefix.is_empty() {
        return Err(Failure::Usage("Must provide base filename.".into()));
    }
    let Some(metric) = ErrorMetric::from_name(&metric) else {
        return Err(Failure::Usage(format!("{metric}: --metric must be \"MAE\", \"MSE\", or \"MRSE\".")));
    };
    let filenames = crate::util::file::matching_filenames(&prefix).map_err(Failure::Fatal)?;
    if filenames.is_empty() {
        crate::util::error::print_error(ctx.err, &format!("{prefix}: no matching filenames!"));
        return Ok(1);
    }
    if reference_file.is_empty() {
        return Err(Failure::Usage("must provide --reference file.".into()));
    }
    let crop = crop_bounds(crop);
    if let Some(b) = crop {
        if b.area() <= 0 {
            return Err(Failure::Usage("--crop: the crop window has no area".into()));
        }
    }
    let cropped = |im: Image| match crop {
        Some(b) => im.crop(b),
        None => im,
    };
    let reference = cropped(crate::image::read(Path::new(&reference_file))?.image);
    let ref_values = reference.linear_values().into_owned();

    let mut sum_errors = 0.0f64;
    let mut spp = Vec::with_capacity(filenames.len());
    let mut variance: Option<PixelVariance> = None;
    let mut ref_desc: Option<ImageChannelDesc> = None;
    for file in &filenames {
        let read = crate::image::read(Path::new(file))?;
        let image = cropped(read.image);
        let Some(n) = read.metadata.samples_per_pixel else {
            return Err(Failure::Fatal(format!("{file}: image has no \"samplesPerPixel\" metadata")));
        };
        spp.push(n);
        let all = image.all_channels_desc();
        let error = match metric {
            ErrorMetric::Mae => image.mae(&all, &reference, None),
            ErrorMetric::Mse => image.mse(&all, &reference, None),
            ErrorMetric::Mrse => image.mrse(&all, &reference, None),
        }
        .map_err(|e| Failure::Fatal(format!("{file}: {e}")))?;
        sum_errors += error.average() as f64;

        if !error_file.is_empty() {
            // The metric found the image's channels in the reference, by name.
            let names: Vec<&str> = image.channel_names().iter().map(|s| s.as_str()).collect();
            let desc = reference.get_channel_desc(&names).map_err(|e| Failure::Fatal(format!("{file}: {e}")))?;
            if ref_desc.as_ref().is_some_and(|d| *d != desc) {
                return Err(Failure::Fatal(format!("{file}: channels differ from \"{}\"", filenames[0])));
            }
            let nc = image.n_channels();
            let mut values = image.linear_values().into_owned();
            if metric == ErrorMetric::Mrse {
                let rnc = reference.n_channels();
                values.par_chunks_mut(nc.max(1)).zip(ref_values.par_chunks(rnc.max(1))).for_each(|(px, rp)| {
                    for (v, &o) in px.iter_mut().zip(&desc.offset) {
                        *v /= 0.01 + rp[o];
                    }
                });
            }
            let var = variance.get_or_insert_with(|| PixelVariance::new(values.len()));
            if var.mean.len() != values.len() {
                return Err(Failure::Fatal(format!("{file}: channels differ from \"{}\"", filenames[0])));
            }
            var.add(&values);
            ref_desc = Some(desc);
        }
    }
    for (i, file) in filenames.iter().enumerate().skip(1) {
        if spp[i] != spp[0] {
            crate::util::error::print_error(
                ctx.err,
                &format!("{file}: spp {} mismatch. {} has {}.", spp[i], filenames[0], spp[0]),
            );
            return Ok(1);
        }
    }

    let estimate = sum_errors / filenames.len() as f64;
    let _ = writeln!(ctx.out, "{} estimate = {}", metric.name(), printf_g(estimate, 0, Some(9)));

    if let Some(var) = variance {
        let res = reference.resolution();
        let npix = reference.width() * reference.height();
        let v = var.variance();
        let nc = v.len().checked_div(npix).unwrap_or(0).max(1);
        let data: Vec<f32> = v.chunks(nc).map(|px| (px.iter().sum::<f64>() / nc as f64) as f32).collect();
        let image = Image::from_f32(data, res, &[metric.name()])
            .ok_or_else(|| Failure::Fatal(format!("{error_file}: error image size mismatch")))?;
        crate::image::write(&image, &Default::default(), Path::new(&error_file))?;
    }
    Ok(0)
}
