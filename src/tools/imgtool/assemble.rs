//! `imgtool assemble` (pbrt-v4 `cmd/imgtool.cpp` `assemble`, spec §1.2):
//! stitches crop-window renders (EXR files carrying `fullResolution` and
//! `pixelBounds` metadata, i.e. display and data windows) into one image.
//!
//! As pbrt-v4: every input must be `.exr` (a usage error otherwise); a file
//! without full resolution or pixel bounds is skipped with an error; the
//! first usable file sets the full resolution, format, channels, encoding
//! and colour space, and a later file whose full resolution, bounds (not
//! inside the full image), channel count or colour space disagrees is
//! skipped with a warning. Overlaps and holes are counted and reported as
//! warnings (holes stay 0). The output's metadata holds only the colour
//! space.
//!
//! Deviations: the first file's pixel bounds are checked too (pbrt-v4 checks
//! only later files and aborts on a `CHECK` if the first is outside); the
//! extension must be exactly `exr` in any case (pbrt-v4's `HasExtension`
//! compares a suffix of the extension, so `x.myexr` passes); a full
//! resolution that is not positive or too large to allocate is fatal; when
//! no file is usable the command stops with an error instead of writing an
//! empty image. The colour spaces in the warning are named, or given by
//! their primaries and white, not by pbrt-v4's long `ToString`.

use std::path::Path;

use super::{Ctx, Failure, Usage};
use crate::color::RgbColorSpace;
use crate::image::{Image, ImageMetadata, WrapMode};
use crate::util::args::{Arg, Args};
use crate::util::bounds::Bounds2i;
use crate::util::error::{print_error, print_warning};
use crate::util::float_fmt::format_float;

pub static USAGE: Usage = Usage {
    usage: "assemble [options] <filenames...>",
    description: "Assemble multiple images representing cropped regions of a larger\n    \
                  image into a single composite image.",
    options: r#"
    --outfile <name>   Output image filename.
"#,
};

/// The most pixels × channels an assembled image may have (4 GiB of
/// floats); a larger full resolution in a file is treated as corrupt.
const MAX_VALUES: u64 = 1 << 30;

/// A colour space for messages: its standard name, or its chromaticities.
pub(super) fn color_space_text(cs: &RgbColorSpace) -> String {
    if let Some(n) = cs.named_space() {
        return n.name().to_string();
    }
    let p = |xy: [f32; 2]| format!("[ {}, {} ]", format_float(xy[0]), format_float(xy[1]));
    format!("r: {} g: {} b: {} w: {}", p(cs.r), p(cs.g), p(cs.b), p(cs.w))
}

/// `file` ends in `.exr`, case-insensitively.
fn has_exr_extension(file: &str) -> bool {
    Path::new(file).extension().map(|e| e.to_string_lossy().eq_ignore_ascii_case("exr")).unwrap_or(false)
}

/// `inner` lies inside `outer` (pbrt-v4 `Union(inner, outer) == outer`).
fn inside(inner: &Bounds2i, outer: &Bounds2i) -> bool {
    inner.min[0] >= outer.min[0]
        && inner.min[1] >= outer.min[1]
        && inner.max[0] <= outer.max[0]
        && inner.max[1] <= outer.max[1]
}

pub fn run(argv: &[String], ctx: &mut Ctx) -> Result<i32, Failure> {
    if argv.is_empty() {
        return Err(Failure::Usage("no filenames provided to \"assemble\"?".into()));
    }
    let mut outfile = String::new();
    let mut infiles: Vec<String> = Vec::new();
    let mut args = Args::new(argv.iter().cloned());
    while let Some(arg) = args.next() {
        match arg {
            Arg::Option(raw) => {
                if !args.set("outfile", &mut outfile)? {
                    return Err(Failure::Usage(format!("{raw}: unknown command flag")));
                }
            }
            Arg::Positional(p) => infiles.push(p),
        }
    }
    if outfile.is_empty() {
        return Err(Failure::Usage("--outfile not provided for \"assemble\"".into()));
    }

    struct Full {
        image: Image,
        color_space: &'static RgbColorSpace,
        seen: Vec<bool>,
        bounds: Bounds2i,
    }
    let mut full: Option<Full> = None;
    let mut seen_multiple: u64 = 0;
    let clamp = WrapMode::Clamp.into();

    for file in &infiles {
        if !has_exr_extension(file) {
            return Err(Failure::Usage(
                "only EXR images include the image bounding boxes that \"assemble\" needs.".into(),
            ));
        }
        let read = super::average::read_image(Path::new(file), ctx.err)?;
        let (image, metadata) = (&read.image, &read.metadata);
        let Some(full_res) = metadata.full_resolution else {
            print_error(ctx.err, &format!("{file}: doesn't have full resolution in image metadata. Skipping."));
            continue;
        };
        let Some(pb) = metadata.pixel_bounds else {
            print_error(ctx.err, &format!("{file}: doesn't have pixel bounds in image metadata. Skipping."));
            continue;
        };
        let cs = metadata.get_color_space();

        match &full {
            None => {
                let values = (full_res[0].max(0) as u64) * (full_res[1].max(0) as u64) * image.n_channels() as u64;
                if full_res[0] <= 0 || full_res[1] <= 0 || values > MAX_VALUES {
                    return Err(Failure::Fatal(format!(
                        "{file}: full resolution ({}, {}) in image metadata is not usable.",
                        full_res[0], full_res[1]
                    )));
                }
                let bounds = Bounds2i::new([0, 0], full_res);
                if !inside(&pb, &bounds) {
                    print_warning(
                        ctx.err,
                        &format!(
                            "{file}: pixel bounds ({}, {}) - ({}, {}) in EXR file isn't inside the full image (0, 0) - ({}, {}). Ignoring this file.",
                            pb.min[0], pb.min[1], pb.max[0], pb.max[1], bounds.max[0], bounds.max[1]
                        ),
                    );
                    continue;
                }
                let names: Vec<&str> = image.channel_names().iter().map(String::as_str).collect();
                full = Some(Full {
                    image: Image::new(image.format(), full_res, &names, image.encoding()),
                    color_space: cs,
                    seen: vec![false; (full_res[0] as usize) * (full_res[1] as usize)],
                    bounds,
                });
            }
            Some(f) => {
                let res = f.image.resolution();
                if full_res != res {
                    print_warning(
                        ctx.err,
                        &format!(
                            "{file}: full resolution ({}, {}) in EXR file doesn't match the full resolution of first EXR file ({}, {}). Ignoring this file.",
                            full_res[0], full_res[1], res[0], res[1]
                        ),
                    );
                    continue;
                }
                if !inside(&pb, &f.bounds) {
                    print_warning(
                        ctx.err,
                        &format!(
                            "{file}: pixel bounds ({}, {}) - ({}, {}) in EXR file isn't inside the full image (0, 0) - ({}, {}). Ignoring this file.",
                            pb.min[0], pb.min[1], pb.max[0], pb.max[1], f.bounds.max[0], f.bounds.max[1]
                        ),
                    );
                    continue;
                }
                if f.image.n_channels() != image.n_channels() {
                    print_warning(
                        ctx.err,
                        &format!(
                            "{file}: {} channel image; expecting {} channels.",
                            image.n_channels(),
                            f.image.n_channels()
                        ),
                    );
                    continue;
                }
                if cs != f.color_space {
                    print_warning(
                        ctx.err,
                        &format!(
                            "{file}: color space ({}) doesn't match first image's color space ({}).",
                            color_space_text(cs),
                            color_space_text(f.color_space)
                        ),
                    );
                    continue;
                }
            }
        }

        let Some(f) = full.as_mut() else { continue };
        let full_width = f.image.width();
        for y in 0..image.resolution()[1] {
            for x in 0..image.resolution()[0] {
                let fp = [x + pb.min[0], y + pb.min[1]];
                // The bounds are inside the full image; an image larger than
                // its bounds must not write past them.
                if !f.bounds.inside_exclusive(fp) {
                    continue;
                }
                let offset = fp[0] as usize + fp[1] as usize * full_width;
                if f.seen[offset] {
                    seen_multiple += 1;
                }
                f.seen[offset] = true;
                for c in 0..f.image.n_channels() {
                    f.image.set_channel(fp, c, image.get_channel([x, y], c, clamp));
                }
            }
        }
    }

    let Some(f) = full else {
        return Err(Failure::Fatal(format!("{outfile}: no images could be assembled.")));
    };
    let unseen = f.seen.iter().filter(|&&s| !s).count();
    if seen_multiple > 0 {
        print_warning(ctx.err, &format!("{outfile}: {seen_multiple} pixels present in multiple images."));
    }
    if unseen > 0 {
        print_warning(ctx.err, &format!("{outfile}: {unseen} pixels not present in any images."));
    }
    let metadata = ImageMetadata { color_space: Some(f.color_space), ..Default::default() };
    super::average::write_image(&f.image, &metadata, Path::new(&outfile), ctx.err)?;
    Ok(0)
}
