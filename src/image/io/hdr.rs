//! Radiance RGBE `.hdr` (pbrt-v4 `ReadHDR`, which uses stb_image; spec
//! §4) through the `image` crate's HDR codec.
//!
//! Reading gives float `R,G,B` with no metadata, as pbrt-v4 (RGBE files
//! always have three channels).
//!
//! Writing is beyond pbrt-v4, which cannot write `.hdr`; the issue asks for
//! it. After the common channel rules of `io/mod.rs`, a 1-channel image is
//! written as grey (Y in all three), and a 4-channel image drops its alpha
//! with a warning. RGBE stores neither negative nor non-finite values:
//! those become 0, with a warning giving the count. The encoder writes
//! run-length-encoded scan lines, top to bottom (`-Y h +X w`).

use image::codecs::hdr::HdrEncoder;
use image::{ImageFormat, ImageReader, Limits, Rgb};

use super::{ImageAndMetadata, ImageError};
use crate::image::{Image, ImageMetadata};
use crate::util::error::Reporter;

/// New-style RLE repeats a byte up to 127 times from 2 bytes, per
/// component; each 4-byte RGBE pixel becomes 12 bytes of float.
const MAX_RATIO: u64 = 512;
const SLACK: u64 = 1 << 24;

pub(super) fn read(bytes: &[u8], name: &str) -> Result<ImageAndMetadata, ImageError> {
    let mut limits = Limits::default();
    limits.max_alloc = Some((bytes.len() as u64).saturating_mul(MAX_RATIO).saturating_add(SLACK));
    let mut reader = ImageReader::with_format(std::io::Cursor::new(bytes), ImageFormat::Hdr);
    reader.limits(limits);
    let img = reader.decode().map_err(|e| ImageError::format(name, e.to_string()))?;
    let res = [img.width() as i32, img.height() as i32];
    let rgb = img.into_rgb32f().into_raw();
    let image = Image::from_f32(rgb, res, &["R", "G", "B"])
        .ok_or_else(|| ImageError::format(name, "decoded HDR data does not match its size"))?;
    Ok(ImageAndMetadata {
        image,
        metadata: ImageMetadata::default(),
    })
}

pub(super) fn write(image: &Image, name: &str, reporter: &mut Reporter) -> Result<Vec<u8>, ImageError> {
    let nc = image.n_channels();
    if nc == 4 {
        reporter.warning(
            None,
            format!(
                "{name}: Radiance HDR has no alpha channel; channel \"{}\" dropped.",
                image.channel_names()[3]
            ),
        );
    }
    if nc != 1 && nc != 3 && nc != 4 {
        return Err(ImageError::format(
            name,
            format!("unexpected number of channels ({nc}) for HDR"),
        ));
    }
    let (w, h) = (image.width(), image.height());
    let mut row = vec![0.0f32; w * nc];
    let mut px = Vec::with_capacity(w * h);
    let mut n_bad = 0usize;
    let mut fix = |v: f32| {
        if v.is_finite() && v >= 0.0 {
            v
        } else {
            if v != 0.0 {
                n_bad += 1;
            }
            0.0
        }
    };
    for y in 0..h {
        image.row_linear(y, &mut row);
        for p in row.chunks_exact(nc) {
            px.push(if nc == 1 {
                let v = fix(p[0]);
                Rgb([v, v, v])
            } else {
                Rgb([fix(p[0]), fix(p[1]), fix(p[2])])
            });
        }
    }
    if n_bad > 0 {
        reporter.warning(
            None,
            format!("{name}: {n_bad} negative or non-finite pixel channels written as 0."),
        );
    }
    let mut out = Vec::new();
    HdrEncoder::new(&mut out)
        .encode(&px, w, h)
        .map_err(|e| ImageError::format(name, format!("error writing HDR: {e}")))?;
    Ok(out)
}
