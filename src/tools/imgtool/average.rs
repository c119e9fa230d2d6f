//! `imgtool average` (pbrt-v4 `cmd/imgtool.cpp` `average`, spec §1.2):
//! averages every image whose file name starts with a prefix.
//!
//! The files are those pbrt-v4's `MatchingFilenames` (`util/file.cpp`)
//! finds: the regular files (not symbolic links, not directories) in the
//! prefix's directory (`.` when it has none) whose names start with the
//! prefix's last component, byte for byte. All must match the first in
//! resolution, channel count, channel names and colour space (pbrt-v4's
//! `checkImageCompatibility`, whose messages are printed as errors; exit 1).
//! Each value contributes `v / n`; a NaN is fatal (`NAN Pixel at [ x, y ] in
//! <file>`), an infinite contribution counts as 0. The output is a float
//! image with the first file's channel names; its metadata holds only the
//! colour space.
//!
//! Deviation: pbrt-v4 takes the files in directory order (`readdir`, which
//! is unspecified, and sums them on several threads); we sort the names, so
//! the "first" file of the compatibility messages and the summation order
//! are reproducible.
//!
//! Also holds helpers the other commands of this group share:
//! [`check_image_compatibility`] (`splitn`),
//! [`read_image`] and [`write_image`] (every command here).

use std::path::Path;

use super::{Ctx, Failure, Usage};
use crate::color::{ColorEncoding, RgbColorSpace};
use crate::image::io::{read_reporting, write_reporting};
use crate::image::{Image, ImageAndMetadata, ImageMetadata, PixelFormat, WrapMode};
use crate::util::args::{Arg, Args};
use crate::util::error::{print_error, Reporter};
use crate::util::float_fmt::format_float;

pub static USAGE: Usage = Usage {
    usage: "average [options] <filename base>",
    description: "Generate an image that is the result of averaging multiple images.\n    \
                  The constituent images are specified with a path that gives their\n    \
                  prefix.",
    options: r#"
    --outfile <name>   Output image filename.
"#,
};

/// Reads an image, printing the reader's warnings to `err` (pbrt-v4 prints
/// them to stderr as it reads).
pub(super) fn read_image(path: &Path, err: &mut dyn std::io::Write) -> Result<ImageAndMetadata, Failure> {
    let mut reporter = Reporter::silent();
    let read = read_reporting(path, None, &mut reporter);
    for d in &reporter.diagnostics {
        let _ = writeln!(err, "{}", d.plain());
    }
    Ok(read?)
}

/// Writes an image, printing the writer's warnings and non-fatal errors to
/// `err`.
pub(super) fn write_image(
    image: &Image,
    metadata: &ImageMetadata,
    path: &Path,
    err: &mut dyn std::io::Write,
) -> Result<(), Failure> {
    let mut reporter = Reporter::silent();
    let written = write_reporting(image, metadata, path, &mut reporter);
    for d in &reporter.diagnostics {
        let _ = writeln!(err, "{}", d.plain());
    }
    Ok(written?)
}

/// Whether two images can be combined: same resolution, channel count,
/// channel names and colour space (pbrt-v4 `checkImageCompatibility`). On a
/// mismatch the reason is printed as an error (pbrt-v4's texts) and the
/// result is `false`.
pub(super) fn check_image_compatibility(
    err: &mut dyn std::io::Write,
    fn1: &str,
    im1: &Image,
    cs1: &RgbColorSpace,
    fn2: &str,
    im2: &Image,
    cs2: &RgbColorSpace,
) -> bool {
    let (r1, r2) = (im1.resolution(), im2.resolution());
    if r1 != r2 {
        print_error(
            err,
            &format!("{fn1}: image resolution ({}, {}) doesn't match \"{fn2}\" ({}, {}).", r1[0], r1[1], r2[0], r2[1]),
        );
        return false;
    }
    if im1.n_channels() != im2.n_channels() {
        print_error(
            err,
            &format!("{fn1}: image channel count {} doesn't match \"{fn2}\", {}.", im1.n_channels(), im2.n_channels()),
        );
        return false;
    }
    if im1.channel_names() != im2.channel_names() {
        print_error(
            err,
            &format!(
                "{fn1}: warning: image channel names \"{}\" don't match \"{fn2}\" with \"{}\".",
                im1.channel_names().join(", "),
                im2.channel_names().join(", ")
            ),
        );
        return false;
    }
    if cs1 != cs2 {
        print_error(err, &format!("{fn1}: color space does not match \"{fn2}\"."));
        return false;
    }
    true
}

pub fn run(argv: &[String], ctx: &mut Ctx) -> Result<i32, Failure> {
    let mut outfile = String::new();
    let mut base = String::new();
    let mut args = Args::new(argv.iter().cloned());
    while let Some(arg) = args.next() {
        match arg {
            Arg::Option(raw) => {
                if !args.set("outfile", &mut outfile)? {
                    return Err(Failure::Usage(format!("{raw}: unknown argument")));
                }
            }
            Arg::Positional(p) if base.is_empty() && !p.starts_with('-') => base = p,
            Arg::Positional(p) => return Err(Failure::Usage(format!("{p}: unknown argument"))),
        }
    }
    if base.is_empty() {
        return Err(Failure::Usage("must provide base filename.".into()));
    }
    if outfile.is_empty() {
        return Err(Failure::Usage("must provide --outfile.".into()));
    }

    let filenames = crate::util::file::matching_filenames(&base).map_err(Failure::Fatal)?;
    if filenames.is_empty() {
        print_error(ctx.err, &format!("{base}: no matching filenames!"));
        return Ok(1);
    }
    let n = filenames.len() as f32;
    let mut avg = Image::default();
    let mut color_space: &'static RgbColorSpace = RgbColorSpace::srgb();
    let clamp = WrapMode::Clamp.into();
    for (i, file) in filenames.iter().enumerate() {
        let read = read_image(Path::new(file), ctx.err)?;
        let im = &read.image;
        let cs = read.metadata.get_color_space();
        if i == 0 {
            let names: Vec<&str> = im.channel_names().iter().map(String::as_str).collect();
            avg = Image::new(PixelFormat::Float, im.resolution(), &names, ColorEncoding::Linear);
            color_space = cs;
        } else if !check_image_compatibility(ctx.err, file, im, cs, &filenames[0], &avg, color_space) {
            return Ok(1);
        }
        let nc = avg.n_channels();
        let width = avg.width();
        let data = avg.f32_data_mut();
        for y in 0..im.resolution()[1] {
            for x in 0..im.resolution()[0] {
                let base = nc * (y as usize * width + x as usize);
                for c in 0..nc {
                    let v = im.get_channel([x, y], c, clamp) / n;
                    if v.is_nan() {
                        return Err(Failure::Fatal(format!(
                            "NAN Pixel at [ {}, {} ] in {file}",
                            format_float(x as f32),
                            format_float(y as f32)
                        )));
                    }
                    if v.is_finite() {
                        data[base + c] += v;
                    }
                }
            }
        }
    }

    let metadata = ImageMetadata { color_space: Some(color_space), ..Default::default() };
    write_image(&avg, &metadata, Path::new(&outfile), ctx.err)?;
    Ok(0)
}
