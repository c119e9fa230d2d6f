//! `imgtool bloom` (pbrt-v4 `cmd/imgtool.cpp` `bloom`, spec §1.2): adds a
//! glow around bright pixels.
//!
//! As pbrt-v4: the pixels with any channel above `--level` are kept (all
//! their channels), the rest set to 0; that image is blurred `--iterations`
//! times in succession with a separable Gaussian (pbrt-v4
//! `Image::GaussianFilter`: `width/2` taps each side, sigma `radius/2`,
//! weights normalised to sum 1, edges clamped), and
//! `scale / iterations × Σ blurred_i` is added to the original, which keeps
//! its pixel format and metadata. An even `--width` is bumped to the next
//! odd value with a warning. With no pixel above the level it warns and
//! exits 1, so the default level (infinity) does nothing.
//!
//! Deviations: `--width` and `--iterations` below 1 are usage errors
//! (pbrt-v4 crashes or fills the image with NaN); width 1 (radius 0) blurs
//! with the single weight 1 where pbrt-v4's sigma 0 gives NaN weights; the
//! Gaussian uses `exp`, not pbrt-v4's `FastExp` approximation. The blur is
//! `Image::gaussian_filter` (`image/ops.rs`).

use std::path::Path;

use super::{Ctx, Failure, Usage};
use crate::image::{Image, WrapMode};
use crate::util::args::{Arg, Args};
use crate::util::error::print_warning;
use crate::util::float_fmt::format_float;

pub static USAGE: Usage = Usage {
    usage: "bloom [options] <filename>",
    description: "Apply a bloom effect to the specified image where pixels that are\n    \
                  brighter than a threshold are blurred and added to nearby pixels.",
    options: r#"
    --iterations <n>   Number of filtering iterations used to generate the bloom
                       image. Default: 5
    --level <n>        Minimum RGB value for a pixel for it to contribute to bloom.
                       Default: Infinity (i.e., no bloom is applied)
    --outfile <name>   Output image filename.
    --scale <s>        Amount by which the bloom image is scaled before being
                       added to the original image. Default: 0.3
    --width <w>        Width of Gaussian used to generate bloom images.
                       Default: 15
"#,
};

pub fn run(argv: &[String], ctx: &mut Ctx) -> Result<i32, Failure> {
    let (mut infile, mut outfile) = (String::new(), String::new());
    let mut level = f32::INFINITY;
    let mut width: i32 = 15;
    let mut scale: f32 = 0.3;
    let mut iterations: i32 = 5;
    let mut args = Args::new(argv.iter().cloned());
    while let Some(arg) = args.next() {
        match arg {
            Arg::Option(raw) => {
                if !(args.set("outfile", &mut outfile)?
                    || args.set("level", &mut level)?
                    || args.set("width", &mut width)?
                    || args.set("iterations", &mut iterations)?
                    || args.set("scale", &mut scale)?)
                {
                    return Err(Failure::Usage(format!("argument {raw} invalid")));
                }
            }
            Arg::Positional(p) if infile.is_empty() && !p.starts_with('-') => infile = p,
            Arg::Positional(p) => return Err(Failure::Usage(format!("argument {p} invalid"))),
        }
    }
    if outfile.is_empty() {
        return Err(Failure::Usage("--outfile must be specified".into()));
    }
    if infile.is_empty() {
        return Err(Failure::Usage("input filename must be specified".into()));
    }
    if width < 1 {
        return Err(Failure::Usage(format!("--width must be at least 1 (got {width})")));
    }
    if iterations < 1 {
        return Err(Failure::Usage(format!("--iterations must be at least 1 (got {iterations})")));
    }

    let mut read = super::average::read_image(Path::new(&infile), ctx.err)?;
    let image = &mut read.image;
    let [w, h] = [image.width(), image.height()];
    let nc = image.n_channels();
    let clamp = WrapMode::Clamp.into();

    // Threshold.
    let mut survivors = 0usize;
    let mut thresholded = vec![0.0f32; w * h * nc];
    for y in 0..h {
        for x in 0..w {
            let p = [x as i32, y as i32];
            let v = image.get_channels(p, clamp);
            if v.0.iter().any(|&c| c > level) {
                survivors += 1;
                thresholded[(y * w + x) * nc..(y * w + x + 1) * nc].copy_from_slice(&v.0);
            }
        }
    }
    if survivors == 0 {
        print_warning(ctx.err, &format!("No pixels were above bloom threshold {}", format_float(level)));
        return Ok(1);
    }
    if width % 2 == 0 {
        width += 1;
        print_warning(ctx.err, &format!("Bloom width must be an odd value. Rounding up to {width}."));
    }
    let radius = (width / 2) as usize;
    let sigma = radius as f32 / 2.0;

    let names: Vec<&str> = image.channel_names().iter().map(String::as_str).collect();
    let mut current = Image::from_f32(thresholded, [w as i32, h as i32], &names)
        .ok_or_else(|| Failure::Fatal(format!("{infile}: inconsistent image size")))?;
    let all = current.all_channels_desc();
    let mut blurred_sum = vec![0.0f32; w * h * nc];
    for _ in 0..iterations {
        // Radius 0 is the one-tap filter of weight 1 (pbrt-v4's sigma 0
        // would make it NaN).
        if radius > 0 {
            current = current.gaussian_filter(&all, radius, sigma);
        }
        for (s, &v) in blurred_sum.iter_mut().zip(current.f32_data()) {
            *s += v;
        }
    }

    let k = scale / iterations as f32;
    for y in 0..h {
        for x in 0..w {
            let p = [x as i32, y as i32];
            for c in 0..nc {
                let v = image.get_channel(p, c, clamp) + k * blurred_sum[(y * w + x) * nc + c];
                image.set_channel(p, c, v);
            }
        }
    }
    super::average::write_image(image, &read.metadata, Path::new(&outfile), ctx.err)?;
    Ok(0)
}
