//! `imgtool makeemitters` (pbrt-v4 `cmd/imgtool.cpp` `makeemitters`, spec
//! §1.2): prints, to standard output, scene text that turns an image into a
//! wall of small emitting quadrilaterals, one per (downsampled) pixel.
//!
//! The picture spans y in [0, 1] and x in [−aspect/2, aspect/2] on the
//! z = 0 plane, with image x running towards −x (as pbrt-v4 lays it out);
//! each block of `--downsample`² pixels becomes one quad whose radiance is
//! the block's average RGB. Numbers are C `printf("%f")` (six decimals), as
//! pbrt-v4 prints them. The text goes inside a world block.
//!
//! Deviations, each because pbrt-v4's output is not a valid pbrt-v4 scene or
//! its arithmetic is off:
//! * the material is `Material "diffuse" "rgb reflectance" [0 0 0]` and the
//!   shapes `Shape "bilinearmesh"`: pbrt-v4 prints the v3 names
//!   `"matte" "rgb Kd"` and `"bilinear"`, which pbrt-v4 itself rejects;
//! * negative and NaN radiance values print as 0 (pbrt-v4 rejects negative
//!   RGB values in a scene);
//! * a block that runs past the image's right or bottom edge averages only
//!   the pixels inside (pbrt-v4 tests `x >= w && y >= h`, so it reads edge
//!   pixels again, and always divides by `downsample²`);
//! * `--downsample` below 1 is a usage error (pbrt-v4 loops forever at 0).

use std::fmt::Write as _;
use std::path::Path;

use super::cat::c_printf_f;
use super::{Ctx, Failure, Usage};
use crate::image::WrapMode;
use crate::util::args::{Arg, Args};
use crate::util::error::print_error;

pub static USAGE: Usage = Usage {
    usage: "makeemitters [options] <filename>",
    description: "Generate the description of a small quadrilateral emitter for\n    \
                  every pixel in the image.",
    options: r#"
    --downsample <n>   Downsample the image by a factor of n in both dimensions
                       (using simple box filtering). Default: 1.

    The output is pbrt-v4 scene text for a world block: a black "diffuse"
    material, then one "diffuse" area light and "bilinearmesh" shape per
    (downsampled) pixel. (pbrt-v4's own imgtool prints the pbrt-v3 names
    "matte" and "bilinear", which pbrt-v4 does not accept.)
"#,
};

pub fn run(argv: &[String], ctx: &mut Ctx) -> Result<i32, Failure> {
    let mut filename = String::new();
    let mut rate: i32 = 1;
    let mut args = Args::new(argv.iter().cloned());
    while let Some(arg) = args.next() {
        match arg {
            Arg::Option(raw) => {
                if !args.set("downsample", &mut rate)? {
                    return Err(Failure::Usage(format!("{raw}: unknown command flag")));
                }
            }
            Arg::Positional(p) if filename.is_empty() => filename = p,
            Arg::Positional(_) => return Err(Failure::Usage("multiple input filenames provided.".into())),
        }
    }
    if filename.is_empty() {
        return Err(Failure::Usage("missing image filename".into()));
    }
    if rate < 1 {
        return Err(Failure::Usage(format!("--downsample must be at least 1 (got {rate})")));
    }

    let read = super::average::read_image(Path::new(&filename), ctx.err)?;
    let image = &read.image;
    let Ok(rgb) = image.get_channel_desc(&["R", "G", "B"]) else {
        print_error(ctx.err, &format!("{filename}: didn't find R, G, and B channels"));
        return Ok(1);
    };
    let [w, h] = image.resolution();
    let aspect = w as f32 / h as f32;
    let clamp = WrapMode::Clamp.into();
    let f = |v: f32| c_printf_f(v as f64);

    let mut out = String::new();
    out.push_str("AttributeBegin\n");
    out.push_str("Material \"diffuse\" \"rgb reflectance\" [0 0 0]\n");
    for y in (0..h).step_by(rate as usize) {
        for x in (0..w).step_by(rate as usize) {
            let x_end = x.saturating_add(rate).min(w);
            let y_end = y.saturating_add(rate).min(h);
            let mut sum = [0.0f32; 3];
            for py in y..y_end {
                for px in x..x_end {
                    let v = image.get_channels_desc([px, py], &rgb, clamp);
                    for c in 0..3 {
                        sum[c] += v[c];
                    }
                }
            }
            let n = ((x_end - x) * (y_end - y)) as f32;
            let l = sum.map(|s| {
                let v = s / n;
                if v > 0.0 {
                    v
                } else {
                    0.0
                }
            });
            let _ = writeln!(out, "AreaLightSource \"diffuse\" \"rgb L\" [ {} {} {} ]", f(l[0]), f(l[1]), f(l[2]));
            let x0 = aspect * (1.0 - x as f32 / w as f32) - aspect / 2.0;
            let x1 = aspect * (1.0 - x_end as f32 / w as f32) - aspect / 2.0;
            let y0 = 1.0 - y as f32 / h as f32;
            let y1 = 1.0 - y_end as f32 / h as f32;
            let _ = writeln!(
                out,
                "Shape \"bilinearmesh\" \"point3 P\" [ {} {} 0 {} {} 0 {} {} 0 {} {} 0 ]",
                f(x0),
                f(y0),
                f(x1),
                f(y0),
                f(x0),
                f(y1),
                f(x1),
                f(y1)
            );
            if out.len() >= 1 << 16 {
                ctx.out
                    .write_all(out.as_bytes())
                    .map_err(|e| Failure::Fatal(format!("writing to standard output: {e}")))?;
                out.clear();
            }
        }
    }
    out.push_str("AttributeEnd\n");
    ctx.out.write_all(out.as_bytes()).map_err(|e| Failure::Fatal(format!("writing to standard output: {e}")))?;
    Ok(0)
}
