//! `imgtool convert` (pbrt-v4 `cmd/imgtool.cpp` `convert`, spec §1.2):
//! reads an image, optionally processes it, and writes it in the format of
//! the output file's extension.
//!
//! Steps, in pbrt-v4's order:
//! 1. channel selection: `--channels`, or, when the input has channels
//!    other than R, G, B, A and the output is not EXR, R,G,B with a warning;
//! 2. `--crop x0,x1,y0,y1` in pixel-bounds coordinates (a negative x1 or y1
//!    is a width or height), checked against the pixel bounds and the full
//!    resolution; the output metadata records the crop as its pixel bounds;
//! 3. conversion to float when more than one of `--colorspace`, `--scale`,
//!    `--gamma`, `--tonemap`, `--preservecolors`, `--aces-filmic` is given
//!    (each later step otherwise re-quantises 8-bit and half values, as in
//!    pbrt-v4);
//! 4. `--clamp v`: a pixel whose largest channel exceeds v is scaled so
//!    that it is v;
//! 5. `--colorspace`: R,G,B converted from the file's colour space;
//! 6. `--bw`: every channel replaced by the pixel's channel average;
//! 7. `--despike v`: pixels whose channel average is at least v become the
//!    median (by average) of their 3×3 neighbourhood; prints
//!    `<file>: despiked N pixels`;
//! 8. `--scale`;
//! 9. `--gamma` (`max(0, v)^γ`);
//! 10. `--tonemap` (Reinhard: `(1 + L/maxY²)/(1 + L)` with L the channel
//!     average);
//! 11. `--preservecolors` (divide by the largest channel when it exceeds 1);
//! 12. `--aces-filmic` (Narkowicz's fit, clamped to [0, 1]);
//! 13. `--repeatpix n` (nearest-neighbour enlargement; metadata bounds
//!     scaled);
//! 14. `--flipy`;
//! 15. `--fp16`.
//!
//! The output metadata keeps the colour space, camera-from-world and
//! NDC-from-world matrices, pixel bounds and full resolution.
//!
//! Deviations from pbrt-v4, all fixes: a one-channel image (`Y`, as grey
//! PNGs read) converts to any format (pbrt-v4 takes `Y` for an AOV, selects
//! R,G,B for non-EXR outputs and fails); `--despike` keeps its neighbourhood
//! inside the image (pbrt-v4 admits the column `x = width`, which its clamped
//! lookup turns into a second copy of the last column); `--flipy` flips the
//! metadata's half-open pixel bounds `[y0, y1)` to `[H − y1, H − y0)` (pbrt-v4
//! computes `[H − 1 − y1, H − 1 − y0)`, one row off). A crop window with no
//! area is an error (pbrt-v4 aborts on a CHECK).

use std::io::Write;
use std::path::Path;

use super::{Ctx, Failure, Usage};
use crate::color::{ColorEncoding, RgbColorSpace};
use crate::image::io::{convert_rgb_in_place, has_extension, read_reporting, write_reporting};
use crate::image::{Image, ImageChannelValues, ImageMetadata, PixelFormat, WrapMode};
use crate::util::args::{Arg, Args};
use crate::util::bounds::Bounds2i;
use crate::util::error::{print_error, print_warning, Reporter};

pub static USAGE: Usage = Usage {
    usage: "convert [options] <filename>",
    description: "Convert an image, possibly going from one format to another.\n    A variety of image processing operations can be performed as well.",
    options: r#"
    --aces-filmic      Apply the ACES filmic s-curve to map values to [0,1].
    --bw               Convert to black and white (average channels)
    --channels <names> Process the provided comma-delineated set of channels.
                       Default: R,G,B.
    --clamp <value>    Rescale pixel components if necessary so that they do not
                       exceed <value>. Default: no clamping.
    --crop <x0,x1,y0,y1> Crop image to the given dimensions. Default: no crop.
    --colorspace <n>   Convert image to given colorspace.
                       (Options: "ACES2065-1", "Rec2020", "DCI-P3", "sRGB")
    --despike <v>      For any pixels with a luminance value greater than <v>,
                       replace the pixel with the median of the 3x3 neighboring
                       pixels. Default: infinity (i.e., disabled).
    --flipy            Flip the image along the y axis
    --fp16             Convert image to fp16 pixel format.
    --gamma <v>        Apply a gamma curve with exponent v. (Default: 1 (none)).
    --maxluminance <n> Luminance value mapped to white by tonemapping.
                       Default: 1
    --outfile <name>   Output image filename.
    --preservecolors   By default, out-of-gammut colors have each component
                       clamped to [0,1] when written to non-HDR formats. With
                       this option enabled, such colors are scaled by their
                       maximum component, which preserves the relative ratio
                       between RGB components.
    --repeatpix <n>    Repeat each pixel value n times in both directions
    --scale <scale>    Scale pixel values by given amount
    --tonemap          Apply tonemapping to the image (Reinhard et al.'s
                       photographic tone mapping operator)
"#,
};

/// Every option, with pbrt-v4's defaults.
struct Options {
    aces_filmic: bool,
    scale: f32,
    gamma: f32,
    repeat: i32,
    flipy: bool,
    tonemap: bool,
    max_y: f32,
    despike: f32,
    preserve_colors: bool,
    bw: bool,
    fp16: bool,
    in_file: String,
    out_file: String,
    colorspace: String,
    channels: String,
    crop: [i32; 4],
    clamp: f32,
}

fn parse(args: &[String]) -> Result<Options, Failure> {
    let mut o = Options {
        aces_filmic: false,
        scale: 1.0,
        gamma: 1.0,
        repeat: 1,
        flipy: false,
        tonemap: false,
        max_y: 1.0,
        despike: f32::INFINITY,
        preserve_colors: false,
        bw: false,
        fp16: false,
        in_file: String::new(),
        out_file: String::new(),
        colorspace: String::new(),
        channels: String::new(),
        crop: [-1, 0, -1, 0],
        clamp: f32::INFINITY,
    };
    let mut a = Args::new(args.iter().cloned());
    while let Some(arg) = a.next() {
        match arg {
            Arg::Positional(f) if o.in_file.is_empty() && f != "-" && !f.is_empty() => o.in_file = f,
            Arg::Positional(f) => return Err(Failure::Usage(format!("{f}: unknown command flag"))),
            Arg::Option(raw) => {
                let claimed = a.set("acesfilmic", &mut o.aces_filmic)?
                    || a.set("bw", &mut o.bw)?
                    || a.set("channels", &mut o.channels)?
                    || a.set("clamp", &mut o.clamp)?
                    || a.set("colorspace", &mut o.colorspace)?
                    || a.set("crop", &mut o.crop)?
                    || a.set("despike", &mut o.despike)?
                    || a.set("fp16", &mut o.fp16)?
                    || a.set("flipy", &mut o.flipy)?
                    || a.set("gamma", &mut o.gamma)?
                    || a.set("maxluminance", &mut o.max_y)?
                    || a.set("outfile", &mut o.out_file)?
                    || a.set("preservecolors", &mut o.preserve_colors)?
                    || a.set("repeatpix", &mut o.repeat)?
                    || a.set("scale", &mut o.scale)?
                    || a.set("tonemap", &mut o.tonemap)?;
                if !claimed {
                    return Err(Failure::Usage(format!("{raw}: unknown command flag")));
                }
            }
        }
    }
    if o.max_y <= 0.0 {
        return Err(Failure::Usage("--maxluminance value must be greater than zero".into()));
    }
    if o.repeat <= 0 {
        return Err(Failure::Usage("--repeatpix value must be greater than zero".into()));
    }
    if o.scale == 0.0 {
        return Err(Failure::Usage("--scale value must be non-zero".into()));
    }
    if o.out_file.is_empty() {
        return Err(Failure::Usage("--outfile filename must be specified".into()));
    }
    if o.in_file.is_empty() {
        return Err(Failure::Usage("input filename not specified".into()));
    }
    Ok(o)
}

fn report(reporter: &Reporter, err: &mut dyn Write) {
    for d in &reporter.diagnostics {
        let _ = writeln!(err, "{}", d.plain());
    }
}

/// Applies `f` to every pixel's linear values and stores the result back in
/// the image's own format (so an 8-bit or half image is re-quantised after
/// each step, as pbrt-v4's `SetChannel` loops do).
fn map_pixels(image: &mut Image, f: impl Fn(&mut [f32]) + Sync) {
    use rayon::prelude::*;
    let nc = image.n_channels();
    if nc == 0 || !image.is_valid() {
        return;
    }
    let fix = |v: f32| if v.is_nan() { 0.0 } else { v };
    match image.format() {
        PixelFormat::Float => image.f32_data_mut().par_chunks_mut(nc).for_each(|px| {
            f(px);
            for v in px.iter_mut() {
                *v = fix(*v);
            }
        }),
        PixelFormat::Half => image.f16_data_mut().par_chunks_mut(nc).for_each_init(
            || vec![0.0f32; nc],
            |buf, px| {
                for (b, v) in buf.iter_mut().zip(px.iter()) {
                    *b = v.to_f32();
                }
                f(buf);
                for (v, b) in px.iter_mut().zip(buf.iter()) {
                    *v = half::f16::from_f32(fix(*b));
                }
            },
        ),
        PixelFormat::U256 => {
            let enc = image.encoding();
            image.u8_data_mut().par_chunks_mut(nc).for_each_init(
                || vec![0.0f32; nc],
                |buf, px| {
                    for (b, v) in buf.iter_mut().zip(px.iter()) {
                        *b = enc.to_linear_u8(*v);
                    }
                    f(buf);
                    for (v, b) in px.iter_mut().zip(buf.iter()) {
                        *v = enc.from_linear_u8(fix(*b));
                    }
                },
            );
        }
    }
}

fn average(px: &[f32]) -> f32 {
    px.iter().sum::<f32>() / px.len() as f32
}

/// Narkowicz's fit of the ACES filmic curve
/// (knarkowicz.wordpress.com/2016/01/06/aces-filmic-tone-mapping-curve/),
/// constants as pbrt-v4 uses them.
fn aces_film(x: f32) -> f32 {
    if x <= 0.0 {
        return 0.0;
    }
    let (a, b, c, d, e) = (2.51f32, 0.03f32, 2.43f32, 0.59f32, 0.14f32);
    ((x * (a * x + b)) / (x * (c * x + d) + e)).clamp(0.0, 1.0)
}

pub fn run(args: &[String], ctx: &mut Ctx) -> Result<i32, Failure> {
    let o = parse(args)?;
    let mut reporter = Reporter::silent();
    let read = read_reporting(Path::new(&o.in_file), None, &mut reporter);
    report(&reporter, ctx.err);
    let im = read?;
    let mut image = im.image;
    let metadata = im.metadata;
    let mut out_md = ImageMetadata {
        color_space: metadata.color_space,
        camera_from_world: metadata.camera_from_world,
        ndc_from_world: metadata.ndc_from_world,
        pixel_bounds: metadata.pixel_bounds,
        full_resolution: metadata.full_resolution,
        ..ImageMetadata::default()
    };
    let in_file = &o.in_file;

    let mut channels = o.channels.clone();
    if channels.is_empty() {
        // A one-channel image is written as grey by every format, so it has
        // nothing to drop (pbrt-v4 counts a lone `Y` as an AOV and then
        // fails to find R,G,B).
        let has_aovs = image.n_channels() > 1
            && image
                .channel_names()
                .iter()
                .any(|n| !matches!(n.as_str(), "R" | "G" | "B" | "A"));
        if has_aovs && !has_extension(Path::new(&o.out_file), "exr") {
            print_warning(
                ctx.err,
                &format!(
                    "{in_file}: image has non-RGBA channels but converting to an image format that can't store them. Converting RGB only."
                ),
            );
            channels = "R,G,B".into();
        }
    }
    if !channels.is_empty() {
        let names: Vec<&str> = channels.split(',').collect();
        match image.get_channel_desc(&names) {
            Ok(desc) => image = image.select_channels(&desc),
            Err(_) => {
                print_error(
                    ctx.err,
                    &format!("{in_file}: image doesn't have channels \"{channels}\"."),
                );
                return Ok(1);
            }
        }
    }

    // Crop; negative x1 / y1 are a width / height.
    let mut cw = o.crop;
    if cw[1] < 0 {
        cw[1] = cw[0].saturating_sub(cw[1]);
    }
    if cw[3] < 0 {
        cw[3] = cw[2].saturating_sub(cw[3]);
    }
    if cw[0] >= 0 && cw[2] >= 0 {
        // pbrt-v4's Bounds2i(p0, p1) orders the corners.
        let mut crop = Bounds2i::new(
            [cw[0].min(cw[1]), cw[2].min(cw[3])],
            [cw[0].max(cw[1]), cw[2].max(cw[3])],
        );
        let full = metadata.full_resolution.unwrap_or(image.resolution());
        let inside = |a: &Bounds2i, b: &Bounds2i| {
            a.min[0] >= b.min[0] && a.max[0] <= b.max[0] && a.min[1] >= b.min[1] && a.max[1] <= b.max[1]
        };
        if let Some(pb) = metadata.pixel_bounds.filter(|pb| !inside(&crop, pb)) {
            print_error(
                ctx.err,
                &format!(
                    "{in_file}: crop window bounds ({},{})-({},{}) are not inside image's pixel bounds ({},{})-({},{}).",
                    crop.min[0], crop.min[1], crop.max[0], crop.max[1], pb.min[0], pb.min[1], pb.max[0], pb.max[1]
                ),
            );
            return Ok(1);
        } else if !inside(&crop, &Bounds2i::new([0, 0], full)) {
            print_error(
                ctx.err,
                &format!(
                    "{in_file}: crop window bounds ({},{})-({},{}) are not inside image's resolution ({},{}).",
                    crop.min[0], crop.min[1], crop.max[0], crop.max[1], full[0], full[1]
                ),
            );
            return Ok(1);
        }
        if crop.area() <= 0 {
            print_error(
                ctx.err,
                &format!(
                    "{in_file}: crop window bounds ({},{})-({},{}) are empty.",
                    crop.min[0], crop.min[1], crop.max[0], crop.max[1]
                ),
            );
            return Ok(1);
        }
        out_md.full_resolution = Some(full);
        out_md.pixel_bounds = Some(crop);
        if let Some(pb) = metadata.pixel_bounds {
            crop = Bounds2i::new(
                [crop.min[0] - pb.min[0], crop.min[1] - pb.min[1]],
                [crop.max[0] - pb.min[0], crop.max[1] - pb.min[1]],
            );
        }
        image = image.crop(crop);
    }

    let n_modifying = [
        !o.colorspace.is_empty(),
        o.scale != 1.0,
        o.gamma != 1.0,
        o.tonemap,
        o.preserve_colors,
        o.aces_filmic,
    ]
    .iter()
    .filter(|&&b| b)
    .count();
    if n_modifying > 1 && image.format() != PixelFormat::Float {
        image = image.convert_to_format(PixelFormat::Float, ColorEncoding::Linear);
    }

    if o.clamp < f32::INFINITY {
        let clamp = o.clamp;
        map_pixels(&mut image, |px| {
            let m = px.iter().fold(0.0f32, |m, &v| if v > m { v } else { m });
            if m > clamp {
                let s = clamp / m;
                for v in px.iter_mut() {
                    *v *= s;
                }
            }
        });
    }

    if !o.colorspace.is_empty() {
        let Some(dest) = RgbColorSpace::get_named(&o.colorspace) else {
            print_error(ctx.err, &format!("{}: color space unknown.", o.colorspace));
            return Ok(1);
        };
        let Ok(rgb) = image.get_channel_desc(&["R", "G", "B"]) else {
            print_error(ctx.err, &format!("{in_file}: doesn't have R, G, B channels."));
            return Ok(1);
        };
        convert_rgb_in_place(&mut image, &rgb, metadata.get_color_space(), dest);
        out_md.color_space = Some(dest);
    }

    if o.bw {
        map_pixels(&mut image, |px| {
            let a = average(px);
            px.fill(a);
        });
    }

    if o.despike < f32::INFINITY {
        let (filtered, count) = despike(&image, o.despike);
        image = filtered;
        let _ = writeln!(ctx.err, "{in_file}: despiked {count} pixels");
    }

    if o.scale != 1.0 {
        let s = o.scale;
        map_pixels(&mut image, |px| px.iter_mut().for_each(|v| *v *= s));
    }
    if o.gamma != 1.0 {
        let g = o.gamma;
        map_pixels(&mut image, |px| px.iter_mut().for_each(|v| *v = v.max(0.0).powf(g)));
    }
    if o.tonemap {
        let max_y = o.max_y;
        map_pixels(&mut image, |px| {
            let lum = average(px);
            // Reinhard et al. 2002, photographic tone reproduction.
            let s = (1.0 + lum / (max_y * max_y)) / (1.0 + lum);
            px.iter_mut().for_each(|v| *v *= s);
        });
    }
    if o.preserve_colors {
        map_pixels(&mut image, |px| {
            let m = px.iter().skip(1).fold(px[0], |m, &v| if v > m { v } else { m });
            if m > 1.0 {
                px.iter_mut().for_each(|v| *v /= m);
            }
        });
    }
    if o.aces_filmic {
        map_pixels(&mut image, |px| px.iter_mut().for_each(|v| *v = aces_film(*v)));
    }

    if o.repeat > 1 {
        let r = o.repeat;
        let res = image.resolution();
        let (Some(nw), Some(nh)) = (res[0].checked_mul(r), res[1].checked_mul(r)) else {
            print_error(
                ctx.err,
                &format!("{in_file}: --repeatpix {r} makes the image too large."),
            );
            return Ok(1);
        };
        let names: Vec<&str> = image.channel_names().iter().map(|s| s.as_str()).collect();
        let mut scaled = Image::new(image.format(), [nw, nh], &names, image.encoding());
        let nc = image.n_channels();
        let clamp = WrapMode::Clamp.into();
        for y in 0..nh {
            for x in 0..nw {
                for c in 0..nc {
                    scaled.set_channel([x, y], c, image.get_channel([x / r, y / r], c, clamp));
                }
            }
        }
        image = scaled;
        if let Some(fr) = &mut out_md.full_resolution {
            *fr = [fr[0].saturating_mul(r), fr[1].saturating_mul(r)];
        }
        if let Some(pb) = &mut out_md.pixel_bounds {
            *pb = Bounds2i::new(
                [pb.min[0].saturating_mul(r), pb.min[1].saturating_mul(r)],
                [pb.max[0].saturating_mul(r), pb.max[1].saturating_mul(r)],
            );
        }
    }

    if o.flipy {
        image.flip_y();
        if let (Some(pb), Some(fr)) = (&mut out_md.pixel_bounds, out_md.full_resolution) {
            let (y0, y1) = (fr[1] - pb.max[1], fr[1] - pb.min[1]);
            pb.min[1] = y0;
            pb.max[1] = y1;
        }
    }

    if o.fp16 {
        image = image.convert_to_format(PixelFormat::Half, ColorEncoding::Linear);
    }

    let mut reporter = Reporter::silent();
    let written = write_reporting(&image, &out_md, Path::new(&o.out_file), &mut reporter);
    report(&reporter, ctx.err);
    written?;
    Ok(0)
}

/// `--despike`: pixels whose channel average is at least `limit` get the
/// median, by channel average, of their 3×3 neighbourhood inside the image;
/// also the number of such pixels.
fn despike(image: &Image, limit: f32) -> (Image, usize) {
    let mut out = image.clone();
    let res = image.resolution();
    let clamp = WrapMode::Clamp.into();
    let mut count = 0;
    let mut neighbours: Vec<ImageChannelValues> = Vec::with_capacity(9);
    for y in 0..res[1] {
        for x in 0..res[0] {
            if image.get_channels([x, y], clamp).average() < limit {
                continue;
            }
            count += 1;
            neighbours.clear();
            for dy in -1..=1 {
                if y + dy < 0 || y + dy >= res[1] {
                    continue;
                }
                for dx in -1..=1 {
                    if x + dx < 0 || x + dx >= res[0] {
                        continue;
                    }
                    neighbours.push(image.get_channels([x + dx, y + dy], clamp));
                }
            }
            let mid = neighbours.len() / 2;
            neighbours.sort_by(|a, b| a.average().total_cmp(&b.average()));
            if let Some(m) = neighbours.get(mid) {
                out.set_channels([x, y], &m.0);
            }
        }
    }
    (out, count)
}
