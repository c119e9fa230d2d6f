//! Every other extension (pbrt-v4 hands these to `stbi_load`, spec §4):
//! the format is recognised from the file's content, as stb_image does
//! (TGA, which has no signature, by its extension), and
//! decoded by the `image` crate (JPEG, TGA, BMP, GIF, PNM) or, for PSD
//! (the `8BPS` signature), by `psd.rs`. The result is 8-bit sRGB with
//! no metadata: 1 channel → `Y`; grey+alpha → `Y` (alpha dropped); 3 →
//! `R,G,B`; 4 → `R,G,B` (alpha dropped). Deeper files are reduced to 8
//! bits, as `stbi_load` does. Read-only: writing these formats is an error
//! (`io/mod.rs`).

use image::{ImageFormat, ImageReader, Limits};

use super::{ImageAndMetadata, ImageError};
use crate::color::ColorEncoding;
use crate::image::{Image, ImageMetadata};

/// Generous bound on the expansion of these formats (GIF's LZW and JPEG's
/// progressive end-of-band runs compress best).
const MAX_RATIO: u64 = 16384;
const SLACK: u64 = 1 << 26;

pub(super) fn read(bytes: &[u8], name: &str) -> Result<ImageAndMetadata, ImageError> {
    if bytes.starts_with(super::psd::SIGNATURE) {
        return super::psd::read(bytes, name);
    }
    let unsupported = || ImageError::format(name, "no support for reading images with this extension");
    let mut reader = ImageReader::new(std::io::Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|_| unsupported())?;
    if reader.format().is_none() {
        // TGA has no signature: go by the extension for it.
        match ImageFormat::from_path(name) {
            Ok(f @ ImageFormat::Tga) => reader.set_format(f),
            _ => return Err(unsupported()),
        }
    }
    let mut limits = Limits::default();
    limits.max_alloc = Some((bytes.len() as u64).saturating_mul(MAX_RATIO).saturating_add(SLACK));
    reader.limits(limits);
    let img = reader.decode().map_err(|e| ImageError::format(name, e.to_string()))?;
    let res = [img.width() as i32, img.height() as i32];
    let color = img.color();
    let image = if color.has_color() {
        Image::from_u8(img.into_rgb8().into_raw(), res, &["R", "G", "B"], ColorEncoding::Srgb)
    } else {
        Image::from_u8(img.into_luma8().into_raw(), res, &["Y"], ColorEncoding::Srgb)
    };
    let image = image.ok_or_else(|| ImageError::format(name, "decoded data does not match the image size"))?;
    Ok(ImageAndMetadata {
        image,
        metadata: ImageMetadata::default(),
    })
}
