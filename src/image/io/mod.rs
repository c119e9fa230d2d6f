//! Image file I/O (pbrt-v4 `Image::Read` / `Image::Write` in
//! `util/image.cpp`, spec §4): the format is chosen by the file extension,
//! case-insensitively.
//!
//! | extension | read | write | module |
//! |---|---|---|---|
//! | `.exr` | all channels, Half or Float, metadata attributes | Half or Float (8-bit converted to Half), ZIP | `exr.rs` |
//! | `.png` | 8-bit (U256) or 16-bit (Half after linearisation) | 8-bit, blue-noise dithered | `png.rs` |
//! | `.pfm` | `PF`/`Pf`, either byte order | `PF`, little-endian, bottom-up | `pfm.rs` |
//! | `.hdr` | Radiance RGBE as float RGB | RGBE (beyond pbrt-v4, which only reads it) | `hdr.rs` |
//! | `.qoi` | U256 RGB/RGBA, sRGB or linear | 3 or 4 channels | `qoi.rs` |
//! | others | JPEG, TGA, BMP, GIF, PNM by content, 8-bit sRGB | — | `other.rs` |
//! | others | PSD composite by content (`8BPS`), 8-bit sRGB | — | `psd.rs` |
//!
//! # Warnings
//! pbrt-v4 prints warnings (and some non-fatal errors) while it reads and
//! writes. Here they go to a [`Reporter`]: [`read_reporting`] and
//! [`write_reporting`] take one, so tools print them where they print
//! everything else and tests can inspect them; [`read`],
//! [`read_with_encoding`] and [`write`] use a reporter that prints to
//! stderr as pbrt-v4 does. Anything that stops a read or write is an
//! [`ImageError`] naming the file.
//!
//! # Robustness
//! Files are read whole into memory and decoded from there. Before a decoder
//! allocates the pixels a header declares, the size is checked with checked
//! arithmetic against what a file of this length can decode to (the
//! format's largest compression ratio, see [`check_decoded_size`]), so a
//! corrupt header cannot ask for terabytes. Truncated or corrupt files give
//! an `ImageError`, never a panic (`tests/image_io.rs` truncates and flips
//! bits in files of every format).
//!
//! Every write encodes the whole file in memory, then writes it with
//! [`write_atomically`] (a temporary file renamed into place).

use std::path::Path;

use super::{Image, ImageChannelDesc, ImageMetadata, PixelFormat};
use crate::color::{convert_rgb_color_space, ColorEncoding, RgbColorSpace};
use crate::util::error::Reporter;
use crate::util::file::write_atomically;

pub mod bluenoise;
mod exr;
pub use exr::{open_lines, ExrLines};
mod hdr;
mod other;
mod pfm;
mod png;
mod psd;
mod qoi;

/// An image with the metadata read from its file.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ImageAndMetadata {
    pub image: Image,
    pub metadata: ImageMetadata,
}

/// Why an image could not be read or written; the message names the file.
#[derive(Debug, thiserror::Error)]
pub enum ImageError {
    #[error("{file}: {message}")]
    Format { file: String, message: String },
    #[error("{file}: {source}")]
    Io { file: String, source: std::io::Error },
}

impl ImageError {
    pub(crate) fn format(file: &str, message: impl Into<String>) -> ImageError {
        ImageError::Format {
            file: file.to_string(),
            message: message.into(),
        }
    }
}

/// True if `path`'s extension is `ext`, compared without case (pbrt-v4
/// `HasExtension`).
pub fn has_extension(path: &Path, ext: &str) -> bool {
    path.extension()
        .map(|e| e.to_string_lossy().eq_ignore_ascii_case(ext))
        .unwrap_or(false)
}

/// Reads an image (8-bit formats decoded as their file says, sRGB by
/// default); warnings are printed to stderr.
pub fn read(path: &Path) -> Result<ImageAndMetadata, ImageError> {
    read_with_encoding(path, None)
}

/// Reads an image; `encoding` overrides the colour encoding of 8-bit PNG
/// files (pbrt-v4's `encoding` argument of `Image::Read`, which only its
/// PNG reader uses). Warnings are printed to stderr.
pub fn read_with_encoding(path: &Path, encoding: Option<ColorEncoding>) -> Result<ImageAndMetadata, ImageError> {
    read_reporting(path, encoding, &mut Reporter::stderr(false))
}

/// Reads an image, sending warnings to `reporter`.
pub fn read_reporting(
    path: &Path,
    encoding: Option<ColorEncoding>,
    reporter: &mut Reporter,
) -> Result<ImageAndMetadata, ImageError> {
    let name = path.display().to_string();
    let bytes = crate::util::file::read_bytes(path).map_err(|source| ImageError::Io {
        file: name.clone(),
        source,
    })?;
    decode(&bytes, path, encoding, reporter)
}

/// Decodes an image file already in memory; `path` gives the format (by
/// its extension) and the name used in messages.
pub fn decode(
    bytes: &[u8],
    path: &Path,
    encoding: Option<ColorEncoding>,
    reporter: &mut Reporter,
) -> Result<ImageAndMetadata, ImageError> {
    let name = path.display().to_string();
    if has_extension(path, "exr") {
        exr::read(bytes, &name, reporter)
    } else if has_extension(path, "png") {
        png::read(bytes, &name, encoding.unwrap_or(ColorEncoding::Srgb))
    } else if has_extension(path, "pfm") {
        pfm::read(bytes, &name)
    } else if has_extension(path, "hdr") {
        hdr::read(bytes, &name)
    } else if has_extension(path, "qoi") {
        qoi::read(bytes, &name)
    } else {
        other::read(bytes, &name)
    }
}

/// Writes an image with its metadata, to a temporary file renamed into
/// place; warnings are printed to stderr.
pub fn write(image: &Image, metadata: &ImageMetadata, path: &Path) -> Result<(), ImageError> {
    write_reporting(image, metadata, path, &mut Reporter::stderr(false))
}

/// Writes an image, sending warnings (and pbrt-v4's non-fatal errors, such
/// as dropped channels) to `reporter`.
pub fn write_reporting(
    image: &Image,
    metadata: &ImageMetadata,
    path: &Path,
    reporter: &mut Reporter,
) -> Result<(), ImageError> {
    let bytes = encode(image, metadata, path, reporter)?;
    let name = path.display().to_string();
    write_atomically(path, |w| w.write_all(&bytes)).map_err(|source| ImageError::Io { file: name, source })
}

/// The bytes of the file [`write_reporting`] would write: pbrt-v4's rules
/// for each format (spec §4). The metadata's pixel bounds, when present,
/// must cover exactly as many pixels as the image has.
pub fn encode(
    image: &Image,
    metadata: &ImageMetadata,
    path: &Path,
    reporter: &mut Reporter,
) -> Result<Vec<u8>, ImageError> {
    let name = path.display().to_string();
    if let Some(pb) = metadata.pixel_bounds {
        let area = image.width() as i64 * image.height() as i64;
        if pb.area() != area || pb.is_empty() != (area == 0) {
            return Err(ImageError::format(
                &name,
                format!(
                    "metadata pixel bounds ({}, {}) - ({}, {}) cover {} pixels but the image has {} ({} x {})",
                    pb.min[0],
                    pb.min[1],
                    pb.max[0],
                    pb.max[1],
                    pb.area(),
                    area,
                    image.width(),
                    image.height()
                ),
            ));
        }
    }
    if !image.is_valid() {
        return Err(ImageError::format(&name, "unable to write an image with no pixels"));
    }
    if has_extension(path, "exr") {
        return exr::write(image, metadata, &name, reporter);
    }
    let kind = if has_extension(path, "pfm") {
        Kind::Pfm
    } else if has_extension(path, "png") {
        Kind::Png
    } else if has_extension(path, "qoi") {
        Kind::Qoi
    } else if has_extension(path, "hdr") {
        Kind::Hdr
    } else {
        return Err(ImageError::format(
            &name,
            "no support for writing images with this extension",
        ));
    };
    let (out, _meta) = prepare_rgb_output(image, metadata, &name, reporter)?;
    match kind {
        Kind::Pfm => pfm::write(&out, &name),
        Kind::Png => png::write(&out, &name, reporter),
        Kind::Qoi => qoi::write(&out, &name, reporter),
        Kind::Hdr => hdr::write(&out, &name, reporter),
    }
}

enum Kind {
    Pfm,
    Png,
    Qoi,
    Hdr,
}

/// pbrt-v4's channel rules for every format but EXR (`Image::Write`): 1
/// channel as is; 2 is an error; 3 and 4 reordered as R,G,B(,A) when they
/// have those names (a warning otherwise); more than 4 keep R,G,B with an
/// error listing the others (an error if there is no R,G,B). Then RGB in a
/// colour space other than sRGB is converted to sRGB, with a warning.
fn prepare_rgb_output(
    image: &Image,
    metadata: &ImageMetadata,
    name: &str,
    reporter: &mut Reporter,
) -> Result<(Image, ImageMetadata), ImageError> {
    let mut out = match image.n_channels() {
        1 => image.clone(),
        2 => {
            return Err(ImageError::format(
                name,
                "unable to write a 2 channel image in this format.",
            ))
        }
        3 => match image.get_channel_desc(&["R", "G", "B"]) {
            Ok(desc) => image.select_channels(&desc),
            Err(_) => {
                reporter.warning(
                    None,
                    format!("{name}: image has 3 channels but they are not R, G, and B. Image may be garbled."),
                );
                image.clone()
            }
        },
        4 => match image.get_channel_desc(&["R", "G", "B", "A"]) {
            Ok(desc) => image.select_channels(&desc),
            Err(_) => {
                reporter.warning(
                    None,
                    format!("{name}: image has 4 channels but they are not R, G, B, and A. Image may be garbled."),
                );
                image.clone()
            }
        },
        _ => match image.get_channel_desc(&["R", "G", "B"]) {
            Ok(desc) => {
                let mut err = format!("{name}: ignoring additional channels for this image format: ");
                for ch in image.channel_names() {
                    if ch != "R" && ch != "G" && ch != "B" {
                        err.push_str(&format!("\"{ch}\" "));
                    }
                }
                reporter.error(None, err);
                image.select_channels(&desc)
            }
            Err(_) => {
                return Err(ImageError::format(
                    name,
                    "multi-channel image does not have R, G, and B. Unable to write to this format.",
                ))
            }
        },
    };
    let mut meta = metadata.clone();
    let cs = metadata.get_color_space();
    if out.n_channels() != 1 && cs != RgbColorSpace::srgb() {
        reporter.warning(
            None,
            format!("{name}: converting pixel colors to sRGB to match output image format."),
        );
        if let Ok(rgb) = out.get_channel_desc(&["R", "G", "B"]) {
            convert_rgb_in_place(&mut out, &rgb, cs, RgbColorSpace::srgb());
            meta.color_space = Some(RgbColorSpace::srgb());
        }
    }
    Ok((out, meta))
}

/// Multiplies the `rgb` channels of every pixel by the matrix from `from`
/// to `to` (pbrt-v4 `ConvertRGBColorSpace` applied per pixel).
pub fn convert_rgb_in_place(image: &mut Image, rgb: &ImageChannelDesc, from: &RgbColorSpace, to: &RgbColorSpace) {
    let m = convert_rgb_color_space(from, to);
    let clamp = super::WrapMode::Clamp.into();
    for y in 0..image.height() as i32 {
        for x in 0..image.width() as i32 {
            let v = image.get_channels_desc([x, y], rgb, clamp);
            let c = m.mul_vec([v[0], v[1], v[2]]);
            image.set_channels_desc([x, y], rgb, &c);
        }
    }
}

/// Quantises every channel to 8-bit sRGB with blue-noise dithering of ±½
/// LSB (pbrt-v4 `QuantizePixelsToU256`); also returns the number of
/// values outside [0, 1] (which end up clamped).
pub(crate) fn quantize_to_u256(image: &Image) -> (Vec<u8>, usize) {
    use rayon::prelude::*;
    let (w, nc) = (image.width(), image.n_channels());
    let mut out = vec![0u8; w * image.height() * nc];
    if w == 0 || nc == 0 {
        return (out, 0);
    }
    // Build the tiles and the table before the parallel loop uses them.
    let _ = bluenoise::tiles();
    let _ = linear_to_srgb8_fast(0.5, 0.0);
    let counts: Vec<usize> = out
        .par_chunks_mut(w * nc)
        .enumerate()
        .map_init(
            || vec![0.0f32; w * nc],
            |buf, (y, row)| {
                image.row_linear(y, buf);
                let mut n = 0;
                for x in 0..w {
                    for c in 0..nc {
                        let v = buf[x * nc + c];
                        // Not `!(0.0..=1.0).contains(&v)`: NaN is not counted.
                        #[allow(clippy::manual_range_contains)]
                        if v < 0.0 || v > 1.0 {
                            n += 1;
                        }
                        let dither = -0.5 + bluenoise::blue_noise(c, x, y);
                        row[x * nc + c] = linear_to_srgb8_fast(v, dither);
                    }
                }
                n
            },
        )
        .collect();
    (out, counts.iter().sum())
}

/// `linear_to_srgb8(v, dither)` with the sRGB curve read from a table of
/// 16385 samples on [0, 1] and interpolated linearly: within 2·10⁻³ of an
/// 8-bit step of the exact curve (the worst place is the kink where the
/// linear toe meets the power curve; `tests` below measure it), so a result differs from the exact one only when
/// `255·srgb(v) + dither` lies that close to a rounding boundary. (pbrt-v4
/// itself evaluates the curve with a rational approximation.) Five times
/// faster than the exact `powf`.
pub(crate) fn linear_to_srgb8_fast(v: f32, dither: f32) -> u8 {
    use std::sync::OnceLock;
    const N: usize = 16384;
    static LUT: OnceLock<Vec<f32>> = OnceLock::new();
    if v <= 0.0 {
        return 0;
    }
    if v >= 1.0 {
        return 255;
    }
    if v.is_nan() {
        return 0;
    }
    let lut = LUT.get_or_init(|| {
        (0..=N)
            .map(|i| 255.0 * crate::color::encoding::linear_to_srgb(i as f32 / N as f32))
            .collect()
    });
    let t = v * N as f32;
    let i = (t as usize).min(N - 1);
    let f = t - i as f32;
    let s = lut[i] + f * (lut[i + 1] - lut[i]);
    (s + dither).round().clamp(0.0, 255.0) as u8
}

/// The 8-bit values a writer stores: the raw values of an 8-bit image, or
/// dithered sRGB for half and float images, with pbrt-v4's warning when
/// values were clamped.
pub(crate) fn pixels_u8(image: &Image, name: &str, reporter: &mut Reporter) -> Vec<u8> {
    if image.format() == PixelFormat::U256 {
        return image.u8_data().to_vec();
    }
    let (px, n_out) = quantize_to_u256(image);
    if n_out > 0 {
        reporter.warning(
            None,
            format!("{name}: {n_out} out of gamut pixel channels clamped to [0,1]."),
        );
    }
    px
}

/// Refuses to decode more than a file of `file_len` bytes can hold.
/// `ratio` is the format's largest expansion from file bytes to decoded
/// bytes (1032 for deflate, for example) and `slack` covers headers and
/// small files; `decoded` is `None` when the size computation overflowed.
pub(crate) fn check_decoded_size(
    name: &str,
    file_len: usize,
    decoded: Option<u64>,
    ratio: u64,
    slack: u64,
    what: impl FnOnce() -> String,
) -> Result<(), ImageError> {
    let limit = (file_len as u64).saturating_mul(ratio).saturating_add(slack);
    match decoded {
        Some(n) if n <= limit && usize::try_from(n).is_ok() => Ok(()),
        _ => Err(ImageError::format(
            name,
            format!(
                "{}: more pixel data than a {file_len}-byte file can hold (corrupt header?)",
                what()
            ),
        )),
    }
}

/// Checked `a·b·c·d` in `u64`.
pub(crate) fn product(factors: &[u64]) -> Option<u64> {
    factors.iter().try_fold(1u64, |acc, &f| acc.checked_mul(f))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fast_srgb8_is_the_exact_curve_but_for_boundary_ties() {
        let lut_value = |v: f32| {
            // The interpolated value before rounding, recovered by bisection
            // on the dither: the smallest dither that rounds up.
            let base = linear_to_srgb8_fast(v, 0.0) as f32;
            let (mut lo, mut hi) = (-1.0f32, 1.0f32);
            for _ in 0..40 {
                let mid = 0.5 * (lo + hi);
                if linear_to_srgb8_fast(v, mid) as f32 > base {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            base + 0.5 - hi
        };
        let mut worst = 0.0f32;
        // Below the value that rounds to 255 (where the clamp hides the
        // threshold).
        for i in 1..19900 {
            let v = i as f32 / 20000.0;
            let exact = 255.0 * crate::color::encoding::linear_to_srgb(v);
            worst = worst.max((lut_value(v) - exact).abs());
        }
        assert!(worst < 2e-3, "{worst}");
        assert_eq!(linear_to_srgb8_fast(f32::NAN, 0.0), 0);
        assert_eq!(linear_to_srgb8_fast(-1.0, 0.4), 0);
        assert_eq!(linear_to_srgb8_fast(2.0, -0.4), 255);
    }
}
