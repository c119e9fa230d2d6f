//! Portable FloatMap (pbrt-v4 `ReadPFM` / `Image::WritePFM`, spec §4;
//! format: <http://netpbm.sourceforge.net/doc/pfm.html>).
//!
//! The header is three whitespace-separated words, `PF` (RGB) or `Pf`
//! (grey, channel `Y`), the width and height, and the scale, whose sign
//! gives the byte order (negative: little-endian) and whose magnitude, when
//! not 1, multiplies every value. One whitespace character separates the
//! scale from the raster (a `\r\n` pair counts as one, for files written on
//! Windows; pbrt-v4 accepts only space, tab and newline, one between each
//! word). Rows run bottom to top. Colour space sRGB.
//!
//! Writing needs exactly 3 channels (pbrt-v4 has a 1-channel branch that
//! its own check makes unreachable) and writes `PF`, the size, `-1.000000`
//! and little-endian rows bottom to top.

use super::{product, ImageAndMetadata, ImageError};
use crate::color::RgbColorSpace;
use crate::image::{Image, ImageMetadata};

fn is_space(c: u8) -> bool {
    matches!(c, b' ' | b'\n' | b'\t' | b'\r')
}

/// The next word at `*pos`, after skipping whitespace; at most 80 bytes, as
/// pbrt-v4's `readWord` buffer.
fn word<'a>(bytes: &'a [u8], pos: &mut usize) -> Option<&'a [u8]> {
    while *pos < bytes.len() && is_space(bytes[*pos]) {
        *pos += 1;
    }
    let start = *pos;
    while *pos < bytes.len() && !is_space(bytes[*pos]) {
        *pos += 1;
        if *pos - start > 80 {
            return None;
        }
    }
    (*pos > start).then(|| &bytes[start..*pos])
}

pub(super) fn read(bytes: &[u8], name: &str) -> Result<ImageAndMetadata, ImageError> {
    let mut pos = 0;
    let eof = || ImageError::format(name, "premature end of file in PFM file");
    let magic = word(bytes, &mut pos).ok_or_else(|| ImageError::format(name, "unable to read PFM file"))?;
    let n_channels = match magic {
        b"Pf" => 1usize,
        b"PF" => 3,
        other => {
            let shown: String = other.iter().take(2).map(|&b| b as char).collect();
            return Err(ImageError::format(
                name,
                format!("unable to decode PFM file type \"{shown}\""),
            ));
        }
    };
    let text = |w: &[u8]| String::from_utf8_lossy(w).into_owned();
    let wtok = word(bytes, &mut pos).ok_or_else(eof)?;
    let width: i32 = std::str::from_utf8(wtok)
        .ok()
        .and_then(|s| s.parse().ok())
        .filter(|&v| v >= 0)
        .ok_or_else(|| ImageError::format(name, format!("unable to decode width \"{}\"", text(wtok))))?;
    let htok = word(bytes, &mut pos).ok_or_else(eof)?;
    let height: i32 = std::str::from_utf8(htok)
        .ok()
        .and_then(|s| s.parse().ok())
        .filter(|&v| v >= 0)
        .ok_or_else(|| ImageError::format(name, format!("unable to decode height \"{}\"", text(htok))))?;
    let stok = word(bytes, &mut pos).ok_or_else(eof)?;
    let scale: f32 = std::str::from_utf8(stok)
        .ok()
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| ImageError::format(name, format!("unable to decode scale \"{}\"", text(stok))))?;
    // Exactly one whitespace character (or CR LF) before the raster.
    if pos < bytes.len() {
        if bytes[pos] == b'\r' && bytes.get(pos + 1) == Some(&b'\n') {
            pos += 2;
        } else {
            pos += 1;
        }
    }
    let n_floats = product(&[n_channels as u64, width as u64, height as u64]).and_then(|n| usize::try_from(n).ok());
    let n_bytes = n_floats.and_then(|n| n.checked_mul(4));
    let (Some(n_floats), Some(n_bytes)) = (n_floats, n_bytes) else {
        return Err(eof());
    };
    let data = bytes.get(pos..).filter(|d| d.len() >= n_bytes).ok_or_else(eof)?;
    let little = scale < 0.0;
    let abs = scale.abs();
    let row = n_channels * width as usize;
    let mut values = vec![0.0f32; n_floats];
    if row > 0 {
        // File rows are bottom to top; ours top to bottom.
        for (y, out) in values.chunks_exact_mut(row).enumerate() {
            let src_row = height as usize - 1 - y;
            let src = &data[src_row * row * 4..(src_row + 1) * row * 4];
            for (o, b) in out.iter_mut().zip(src.chunks_exact(4)) {
                let b = [b[0], b[1], b[2], b[3]];
                let v = if little {
                    f32::from_le_bytes(b)
                } else {
                    f32::from_be_bytes(b)
                };
                *o = if abs != 1.0 { v * abs } else { v };
            }
        }
    }
    let names: &[&str] = if n_channels == 1 { &["Y"] } else { &["R", "G", "B"] };
    let image = Image::from_f32(values, [width, height], names)
        .ok_or_else(|| ImageError::format(name, "PFM data does not match its size"))?;
    let metadata = ImageMetadata {
        color_space: Some(RgbColorSpace::srgb()),
        ..ImageMetadata::default()
    };
    Ok(ImageAndMetadata { image, metadata })
}

pub(super) fn write(image: &Image, name: &str) -> Result<Vec<u8>, ImageError> {
    if image.n_channels() != 3 {
        return Err(ImageError::format(name, "only 3-channel images are supported for PFM."));
    }
    let (w, h) = (image.width(), image.height());
    let mut out = format!("PF\n{} {}\n{:.6}\n", w, h, -1.0f32).into_bytes();
    out.reserve(w * h * 12);
    let mut row = vec![0.0f32; w * 3];
    for y in (0..h).rev() {
        image.row_linear(y, &mut row);
        for v in &row {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    Ok(out)
}
