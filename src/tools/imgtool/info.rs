//! `imgtool info` (pbrt-v4 `cmd/imgtool.cpp` `info` and `printImageStats`,
//! spec §1.2): for each file, its resolution, pixel format, colour space,
//! metadata and per-channel statistics, printed with pbrt-v4's C `printf`
//! formats:
//!
//! ```text
//! <name>:
//! \tresolution (W, H)
//! \tpixel format: U256|Half|Float
//! \tcolor space : sRGB|DCI-P3|rec2020|ACES| r: %f %f g: %f %f b: %f %f w: %f %f   or " (unspecified)"
//! \tfull resolution (W, H)                      if present
//! \tpixel bounds (x0, y0) - (x1, y1)            if present
//! \trender time: %dh %dm %.02fs (total %.02fs)  if present
//! \tcamera from world: [ [ a, b, c, d ], ... ]  if present
//! \tNDC from world: [ ... ]                     if present
//! \tsamples per pixel: %d                       if present
//! \tMSE vs. reference image: %g                 if present
//! \t"key": "value"                              each string attribute
//! \t"key": [ "a" "b" ]                          each string-vector attribute
//! \tChannels:
//! \t    %20s: min %12g max %12g avg %12g (%d infinite, %d not-a-number)
//! ```
//!
//! Matrices print as pbrt-v4's `SquareMatrix::ToString`, each element with
//! its shortest round-trip `%f` (spec §1.8). The statistics skip NaN and
//! infinite values; a channel with no finite value prints `min inf max
//! -inf avg -nan`, as pbrt-v4 does on x86-64 (its 0/0 is a negative NaN).
//! Every argument is a file name (pbrt-v4 parses no options here); an
//! unreadable file is fatal, after the files before it have been printed.

use std::fmt::Write as _;
use std::path::Path;

use super::{Ctx, Failure, Usage};
use crate::color::RgbColorSpace;
use crate::image::{Image, ImageMetadata};
use crate::util::error::Reporter;
use crate::util::float_fmt::{format_float, printf_f, printf_g};
use crate::util::transform::Matrix4;

pub static USAGE: Usage = Usage {
    usage: "info <filename>",
    description: "Prints out image information including resolution, colorspace and pixel stats",
    options: r#"
    (No options)
"#,
};

pub fn run(args: &[String], ctx: &mut Ctx) -> Result<i32, Failure> {
    for file in args {
        let mut reporter = Reporter::silent();
        let read = crate::image::io::read_reporting(Path::new(file), None, &mut reporter);
        for d in &reporter.diagnostics {
            let _ = writeln!(ctx.err, "{}", d.plain());
        }
        let im = read?;
        let text = image_stats(file, &im.image, &im.metadata);
        ctx.out
            .write_all(text.as_bytes())
            .map_err(|e| Failure::Fatal(format!("writing to standard output: {e}")))?;
    }
    Ok(0)
}

/// pbrt-v4 `SquareMatrix<4>::ToString`.
pub fn matrix_string(m: &Matrix4) -> String {
    let mut s = String::from("[ [");
    for i in 0..4 {
        for j in 0..4 {
            s.push(' ');
            s.push_str(&format_float(m.m[i][j]));
            s.push_str(if j < 3 { "," } else { " ]" });
        }
        if i < 3 {
            s.push_str(", [");
        }
    }
    s.push_str(" ]");
    s
}

/// The text `imgtool info` prints for one image (pbrt-v4
/// `printImageStats`).
pub fn image_stats(name: &str, image: &Image, md: &ImageMetadata) -> String {
    let mut s = String::new();
    let res = image.resolution();
    let _ = writeln!(s, "{name}:\n\tresolution ({}, {})", res[0], res[1]);
    let _ = writeln!(s, "\tpixel format: {}", image.format().name());
    s.push_str("\tcolor space : ");
    match md.color_space {
        Some(cs) => {
            if cs == RgbColorSpace::srgb() {
                s.push_str("sRGB");
            } else if cs == RgbColorSpace::dci_p3() {
                s.push_str("DCI-P3");
            } else if cs == RgbColorSpace::rec2020() {
                s.push_str("rec2020");
            } else if cs == RgbColorSpace::aces2065_1() {
                s.push_str("ACES");
            } else {
                let f = |v: f32| printf_f(v as f64, 6);
                let _ = write!(
                    s,
                    " r: {} {} g: {} {} b: {} {} w: {} {}",
                    f(cs.r[0]),
                    f(cs.r[1]),
                    f(cs.g[0]),
                    f(cs.g[1]),
                    f(cs.b[0]),
                    f(cs.b[1]),
                    f(cs.w[0]),
                    f(cs.w[1])
                );
            }
            s.push('\n');
        }
        None => s.push_str(" (unspecified)\n"),
    }
    if let Some(fr) = md.full_resolution {
        let _ = writeln!(s, "\tfull resolution ({}, {})", fr[0], fr[1]);
    }
    if let Some(pb) = md.pixel_bounds {
        let _ = writeln!(
            s,
            "\tpixel bounds ({}, {}) - ({}, {})",
            pb.min[0], pb.min[1], pb.max[0], pb.max[1]
        );
    }
    if let Some(total) = md.render_time_seconds {
        // As pbrt-v4: whole hours and minutes by integer division, the
        // remainder in float.
        let mut sec = total;
        let h = (sec as i32) / 3600;
        sec -= (h * 3600) as f32;
        let m = (sec as i32) / 60;
        sec -= (m * 60) as f32;
        let _ = writeln!(
            s,
            "\trender time: {h}h {m}m {}s (total {}s)",
            printf_f(sec as f64, 2),
            printf_f(total as f64, 2)
        );
    }
    if let Some(m) = &md.camera_from_world {
        let _ = writeln!(s, "\tcamera from world: {}", matrix_string(m));
    }
    if let Some(m) = &md.ndc_from_world {
        let _ = writeln!(s, "\tNDC from world: {}", matrix_string(m));
    }
    if let Some(spp) = md.samples_per_pixel {
        let _ = writeln!(s, "\tsamples per pixel: {spp}");
    }
    if let Some(mse) = md.mse {
        let _ = writeln!(s, "\tMSE vs. reference image: {}", printf_g(mse as f64, 0, None));
    }
    for (k, v) in &md.strings {
        let _ = writeln!(s, "\t\"{k}\": \"{v}\"");
    }
    for (k, v) in &md.string_vectors {
        let _ = write!(s, "\t\"{k}\": [ ");
        for e in v {
            let _ = write!(s, "\"{e}\" ");
        }
        s.push_str("]\n");
    }
    s.push_str("\tChannels:\n");
    for (i, ch) in image.channel_names().iter().enumerate() {
        // pbrt-v4 looks the channel up by name: the first of that name.
        let c = image.channel_names().iter().position(|n| n == ch).unwrap_or(i);
        let st = image.channel_stats(c);
        let avg = if st.n_valid == 0 { -f64::NAN } else { st.average() };
        let _ = writeln!(
            s,
            "\t    {}{}: min {} max {} avg {} ({} infinite, {} not-a-number)",
            // %20s pads by bytes.
            " ".repeat(20usize.saturating_sub(ch.len())),
            ch,
            printf_g(st.min as f64, 12, None),
            printf_g(st.max as f64, 12, None),
            printf_g(avg, 12, None),
            st.n_inf,
            st.n_nan
        );
    }
    s
}
