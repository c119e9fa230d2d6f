//! `imgtool falsecolor` (pbrt-v4 `cmd/imgtool.cpp` `falsecolor`, spec §1.2):
//! a false-colour picture of the per-pixel channel average.
//!
//! | flag | default | meaning |
//! |---|---|---|
//! | `--maxvalue v` | max over pixels of \|channel average\| | value mapped to the top of the ramp |
//! | `--outfile f` | (required) | output image |
//! | `--plusminus` | off | green for positive values, red for negative ones |
//! | `--ramp` | off | write the 10×300 ramp itself (top = 1) instead of an image |
//!
//! As pbrt-v4: each pixel's value is the average of its channels divided by
//! the maximum; without `--plusminus` it is clamped to [0, 1] (so negative
//! values get the ramp's first colour) and picks viridis entry ⌊v·256⌋
//! (`image::colormap`); with it the colour is (0, v, 0) or (|v|, 0, 0). The
//! sRGB ramp colours are linearised and written as half floats, RGB, with no
//! metadata. A value of 0/0 (an all-black image) picks the first entry, where
//! pbrt-v4 indexes the table with an undefined integer.

use std::path::Path;

use half::f16;

use super::{Ctx, Failure, Usage};
use crate::color::encoding::srgb_to_linear;
use crate::image::colormap::viridis;
use crate::image::{Image, ImageMetadata};
use crate::util::args::{Arg, Args};

pub static USAGE: Usage = Usage {
    usage: "falsecolor [options] <filename>",
    description: "Generate a false color image encoding the magnitude of the\n    average of the channels in each pixel in the provided image.",
    options: r#"
    --maxvalue <v>     Value to map to the last value in the color ramp.
                       (Default: maximum pixel value in the image.)
    --outfile <name>   Filename for output image.
    --plusminus        Visualize green > 0, red < 0.
    --ramp             Generate an image of the color ramp; <filename> is ignored
                       if specified.
"#,
};

/// The 10×300 one-channel ramp image: 1 at the top row, 0 at the bottom.
pub fn ramp_image() -> Image {
    let (xres, yres) = (10usize, 300usize);
    let data = (0..yres).flat_map(|y| std::iter::repeat_n((yres - 1 - y) as f32 / (yres - 1) as f32, xres));
    Image::from_f32(data.collect(), [xres as i32, yres as i32], &["Y"]).unwrap_or_default()
}

/// The false-colour image of `image` (half float RGB, linear).
/// `max_value` of `None` uses the largest |channel average|.
pub fn false_color(image: &Image, max_value: Option<f32>, plus_minus: bool) -> Image {
    let res = image.resolution();
    let nc = image.n_channels();
    let values = image.linear_values();
    // The channel average of each pixel (pbrt-v4 `ImageChannelValues::Average`).
    let averages: Vec<f32> = if nc == 0 {
        vec![0.0; image.width() * image.height()]
    } else {
        values.chunks_exact(nc).map(|px| px.iter().sum::<f32>() / nc as f32).collect()
    };
    let max_value = max_value.unwrap_or_else(|| averages.iter().fold(f32::NEG_INFINITY, |m, a| m.max(a.abs())));
    let mut data = Vec::with_capacity(averages.len() * 3);
    for a in &averages {
        let v = a / max_value;
        let rgb = if plus_minus {
            if v > 0.0 {
                [0.0, v, 0.0]
            } else {
                [v.abs(), 0.0, 0.0]
            }
        } else {
            viridis(v)
        };
        data.extend(rgb.map(|c| {
            let l = srgb_to_linear(c);
            // NaN is stored as 0, as `Image::set_channel` does.
            f16::from_f32(if l.is_nan() { 0.0 } else { l })
        }));
    }
    Image::from_f16(data, res, &["R", "G", "B"]).unwrap_or_default()
}

pub fn run(argv: &[String], _ctx: &mut Ctx) -> Result<i32, Failure> {
    let mut outfile = String::new();
    let mut infile = String::new();
    let (mut plus_minus, mut ramp) = (false, false);
    let mut max_value = f32::NEG_INFINITY;
    let mut args = Args::new(argv.iter().cloned());
    while let Some(arg) = args.next() {
        match arg {
            Arg::Positional(p) if infile.is_empty() => infile = p,
            Arg::Positional(p) => return Err(Failure::Usage(format!("{p}: unknown command flag"))),
            Arg::Option(raw) => {
                if !(args.set("outfile", &mut outfile)?
                    || args.set("plusminus", &mut plus_minus)?
                    || args.set("ramp", &mut ramp)?
                    || args.set("maxvalue", &mut max_value)?)
                {
                    return Err(Failure::Usage(format!("{raw}: unknown command flag")));
                }
            }
        }
    }
    if !ramp && infile.is_empty() {
        return Err(Failure::Usage("expecting input image filename.".into()));
    }
    if outfile.is_empty() {
        return Err(Failure::Usage("expecting --outfile filename.".into()));
    }
    let image = if ramp { ramp_image() } else { crate::image::read(Path::new(&infile))?.image };
    // pbrt-v4's default is -Infinity, meaning "compute it".
    let max = if max_value == f32::NEG_INFINITY { None } else { Some(max_value) };
    let out = false_color(&image, max, plus_minus);
    crate::image::write(&out, &ImageMetadata::default(), Path::new(&outfile))?;
    Ok(0)
}
