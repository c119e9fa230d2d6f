//! `imgtool scalenormalmap` (pbrt-v4 `cmd/imgtool.cpp` `scalenormalmap`,
//! spec §1.2): flattens or steepens a tangent-space normal map.
//!
//! As pbrt-v4: R, G, B are mapped from [0, 1] to [−1, 1]; x and y are
//! multiplied by `--scale`; z becomes `sqrt(max(0, 1 − x² − y²))`; the
//! result is mapped back to [0, 1] and written in the input's format with
//! its metadata. Other channels are copied unchanged. (x and y are not
//! renormalised, so with |(x, y)| > 1 the normal is not unit length; that is
//! pbrt-v4's behaviour.)
//!
//! Deviations: pbrt-v4's usage messages for this command say
//! `imgtool error:` and print the `error` command's usage (its code passes
//! the wrong name); ours name `scalenormalmap`. A missing `--outfile` is a
//! usage error (pbrt-v4 fails to write a file called "").

use std::path::Path;

use super::{Ctx, Failure, Usage};
use crate::image::WrapMode;
use crate::util::args::{Arg, Args};
use crate::util::error::print_error;

pub static USAGE: Usage = Usage {
    usage: "scalenormalmap [options] <filename>",
    description: "Scale the provided normal map by applying the given factor for x and y\n    \
                  and output the resulting normal map.",
    options: r#"
    --scale <s>        Scale factor. Default: 1
    --outfile <name>   Filename to store final image in.
"#,
};

/// One encoded normal scaled (the per-pixel step above).
pub(super) fn scale_normal(rgb: [f32; 3], scale: f32) -> [f32; 3] {
    let x = (2.0 * rgb[0] - 1.0) * scale;
    let y = (2.0 * rgb[1] - 1.0) * scale;
    let z = (1.0 - x * x - y * y).max(0.0).sqrt();
    [(x + 1.0) / 2.0, (y + 1.0) / 2.0, (z + 1.0) / 2.0]
}

pub fn run(argv: &[String], ctx: &mut Ctx) -> Result<i32, Failure> {
    let (mut filename, mut outfile) = (String::new(), String::new());
    let mut scale: f32 = 1.0;
    let mut args = Args::new(argv.iter().cloned());
    while let Some(arg) = args.next() {
        match arg {
            Arg::Option(raw) => {
                if !(args.set("scale", &mut scale)? || args.set("outfile", &mut outfile)?) {
                    return Err(Failure::Usage(format!("{raw}: unknown argument")));
                }
            }
            Arg::Positional(p) if filename.is_empty() && !p.starts_with('-') => filename = p,
            Arg::Positional(p) => return Err(Failure::Usage(format!("{p}: unknown argument"))),
        }
    }
    if filename.is_empty() {
        return Err(Failure::Usage("Must provide base filename.".into()));
    }
    if outfile.is_empty() {
        return Err(Failure::Usage("must provide --outfile.".into()));
    }

    let mut read = super::average::read_image(Path::new(&filename), ctx.err)?;
    let image = &mut read.image;
    let Ok(desc) = image.get_channel_desc(&["R", "G", "B"]) else {
        print_error(ctx.err, &format!("{filename}: doesn't have R, G, B channels."));
        return Ok(1);
    };
    let clamp = WrapMode::Clamp.into();
    for y in 0..image.resolution()[1] {
        for x in 0..image.resolution()[0] {
            let v = image.get_channels_desc([x, y], &desc, clamp);
            let out = scale_normal([v[0], v[1], v[2]], scale);
            image.set_channels_desc([x, y], &desc, &out);
        }
    }
    super::average::write_image(image, &read.metadata, Path::new(&outfile), ctx.err)?;
    Ok(0)
}
