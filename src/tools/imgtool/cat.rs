//! `imgtool cat` (pbrt-v4 `cmd/imgtool.cpp` `cat`, spec §1.2): prints the
//! pixel values of images to standard output, in pixel-bounds coordinates.
//!
//! * default: `(x, y): v0,v1,...` per pixel, row by row, values in pbrt-v4's
//!   shortest round-trip form (its `Printf("%f")` of a `Float`, spec §1.8);
//! * `--csv`: the same without the `(x, y): ` prefix;
//! * `--list` (one-channel images): one line per row of C `printf("%f ")`
//!   values;
//! * `--sort`: pixels ordered by their channel average.
//!
//! As pbrt-v4: the three flags are toggles, spelt exactly `--x` or `-x`,
//! and apply to the file names after them; every other argument is a file
//! name, and `--sort` with `--csv` or `--list` stops with a message when the
//! next file is reached.
//!
//! Deviations: `--list` on a multi-channel image is a fatal error naming the
//! file (pbrt-v4 aborts on a `CHECK`); `--sort` orders NaN averages last
//! (IEEE total order) where pbrt-v4's `std::sort` has no defined order, and
//! keeps equal averages in raster order.
//!
//! Also holds [`c_printf_f`], C's `%f`, used by `makeemitters`.

use std::io::Write;
use std::path::Path;

use super::{Ctx, Failure, Usage};
use crate::image::{ImageChannelValues, WrapMode};
use crate::util::bounds::Bounds2i;
use crate::util::float_fmt::push_float;

pub static USAGE: Usage = Usage {
    usage: "cat [options] <filename>",
    description: "Print the pixel values of the specified image to standard output.",
    options: r#"
    --csv              Output pixel values in CSV format.
    --list             Output pixel values in a brace-delimited list
                       (Mathematica-compatible).
    --sort             Sort output by pixel luminance.
"#,
};

/// C `printf("%f", v)`: fixed notation with six decimals, `inf`/`-inf`,
/// `nan`/`-nan`. Rust's `{:.6}` rounds the exact binary value to nearest,
/// ties to even, as glibc does.
pub(super) fn c_printf_f(v: f64) -> String {
    if v.is_nan() {
        return if v.is_sign_negative() { "-nan".into() } else { "nan".into() };
    }
    if v.is_infinite() {
        return if v < 0.0 { "-inf".into() } else { "inf".into() };
    }
    format!("{v:.6}")
}

/// Flushes `buf` to `out` once it is large.
fn flush_if_big(buf: &mut String, out: &mut dyn Write) -> Result<(), Failure> {
    if buf.len() >= 1 << 16 {
        write_out(buf, out)?;
    }
    Ok(())
}

fn write_out(buf: &mut String, out: &mut dyn Write) -> Result<(), Failure> {
    out.write_all(buf.as_bytes()).map_err(|e| Failure::Fatal(format!("writing to standard output: {e}")))?;
    buf.clear();
    Ok(())
}

/// One pixel's line: `(x, y): ` unless `csv`, then the values.
fn push_pixel(buf: &mut String, p: [i32; 2], values: &ImageChannelValues, csv: bool) {
    use std::fmt::Write as _;
    if !csv {
        let _ = write!(buf, "({}, {}): ", p[0], p[1]);
    }
    for (i, &v) in values.0.iter().enumerate() {
        push_float(buf, v);
        buf.push(if i + 1 == values.len() { '\n' } else { ',' });
    }
    if values.is_empty() {
        buf.push('\n');
    }
}

pub fn run(args: &[String], ctx: &mut Ctx) -> Result<i32, Failure> {
    if args.is_empty() {
        return Err(Failure::Usage("no filenames provided to \"cat\"?".into()));
    }
    let (mut sort, mut csv, mut list) = (false, false, false);
    for arg in args {
        match arg.as_str() {
            "--sort" | "-sort" => {
                sort = !sort;
                continue;
            }
            "--csv" | "-csv" => {
                csv = !csv;
                continue;
            }
            "--list" | "-list" => {
                list = !list;
                continue;
            }
            _ => {}
        }
        if sort && csv {
            let _ = writeln!(ctx.err, "imgtool: --sort and --csv don't make sense to use together.");
            return Ok(1);
        }
        if sort && list {
            let _ = writeln!(ctx.err, "imgtool: --sort and --list don't make sense to use together.");
            return Ok(1);
        }
        print_file(arg, sort, csv, list, ctx)?;
    }
    Ok(0)
}

fn print_file(file: &str, sort: bool, csv: bool, list: bool, ctx: &mut Ctx) -> Result<(), Failure> {
    let im = super::average::read_image(Path::new(file), ctx.err)?;
    let image = &im.image;
    let bounds = im.metadata.pixel_bounds.unwrap_or_else(|| Bounds2i::new([0, 0], image.resolution()));
    let clamp = WrapMode::Clamp.into();
    let at = |p: [i32; 2]| image.get_channels([p[0] - bounds.min[0], p[1] - bounds.min[1]], clamp);
    let mut buf = String::new();
    if sort {
        let mut pixels: Vec<([i32; 2], ImageChannelValues)> = bounds.pixels().map(|p| (p, at(p))).collect();
        pixels.sort_by(|a, b| a.1.average().total_cmp(&b.1.average()));
        for (p, v) in &pixels {
            push_pixel(&mut buf, *p, v, csv);
            flush_if_big(&mut buf, ctx.out)?;
        }
    } else if list {
        if image.n_channels() != 1 {
            return Err(Failure::Fatal(format!(
                "{file}: --list needs a one-channel image; this one has {} channels.",
                image.n_channels()
            )));
        }
        for y in bounds.min[1]..bounds.max[1] {
            for x in bounds.min[0]..bounds.max[0] {
                let v = image.get_channel([x - bounds.min[0], y - bounds.min[1]], 0, clamp);
                buf.push_str(&c_printf_f(v as f64));
                buf.push(' ');
            }
            buf.push('\n');
            flush_if_big(&mut buf, ctx.out)?;
        }
    } else {
        for p in bounds.pixels() {
            push_pixel(&mut buf, p, &at(p), csv);
            flush_if_big(&mut buf, ctx.out)?;
        }
    }
    write_out(&mut buf, ctx.out)
}

#[cfg(test)]
mod tests {
    use super::c_printf_f;

    #[test]
    fn c_fixed_matches_printf() {
        // Values and texts as glibc's printf("%f") prints them.
        assert_eq!(c_printf_f(0.5), "0.500000");
        assert_eq!(c_printf_f(-0.0), "-0.000000");
        assert_eq!(c_printf_f(1e10), "10000000000.000000");
        assert_eq!(c_printf_f(0.0000005), "0.000000"); // below half a unit: 5e-7 is < 0.5e-6 in binary
        assert_eq!(c_printf_f(0.125), "0.125000");
        assert_eq!(c_printf_f(2.0000005), "2.000001"); // binary value is above the tie
        assert_eq!(c_printf_f(f64::INFINITY), "inf");
        assert_eq!(c_printf_f(f64::NEG_INFINITY), "-inf");
        assert_eq!(c_printf_f(f64::NAN), "nan");
    }
}
