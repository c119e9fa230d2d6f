//! QOI, the Quite OK Image format (pbrt-v4 `ReadQOI` / `Image::WriteQOI`,
//! spec §4), through the `qoi` crate.
//!
//! Reading gives U256 `R,G,B` or `R,G,B,A`, encoded sRGB or linear as the
//! header's colour-space byte says, colour space sRGB.
//!
//! Writing takes 3 or 4 channels (after the common channel rules of
//! `io/mod.rs`). An 8-bit image is stored as is, flagged linear or sRGB by
//! its encoding (other encodings are an error, as in pbrt-v4); half and
//! float images are quantised to dithered sRGB and flagged sRGB. (pbrt-v4
//! quantises the image before its R,G,B(,A) reordering; we quantise the
//! reordered one.)

use super::{check_decoded_size, pixels_u8, product, ImageAndMetadata, ImageError};
use crate::color::{ColorEncoding, RgbColorSpace};
use crate::image::{Image, ImageMetadata, PixelFormat};
use crate::util::error::Reporter;

/// One `QOI_OP_RUN` byte stands for up to 62 pixels of 4 bytes.
const MAX_RATIO: u64 = 248;
const SLACK: u64 = 1 << 20;

pub(super) fn read(bytes: &[u8], name: &str) -> Result<ImageAndMetadata, ImageError> {
    let header = ::qoi::decode_header(bytes).map_err(|e| ImageError::format(name, format!("invalid QOI file: {e}")))?;
    let n = product(&[
        header.width as u64,
        header.height as u64,
        header.channels.as_u8() as u64,
    ]);
    check_decoded_size(name, bytes.len(), n, MAX_RATIO, SLACK, || {
        format!("header declares {} x {} pixels", header.width, header.height)
    })?;
    let (header, data) =
        ::qoi::decode_to_vec(bytes).map_err(|e| ImageError::format(name, format!("invalid QOI file: {e}")))?;
    let names: &[&str] = if header.channels == ::qoi::Channels::Rgba {
        &["R", "G", "B", "A"]
    } else {
        &["R", "G", "B"]
    };
    let encoding = match header.colorspace {
        ::qoi::ColorSpace::Srgb => ColorEncoding::Srgb,
        ::qoi::ColorSpace::Linear => ColorEncoding::Linear,
    };
    let (Ok(w), Ok(h)) = (i32::try_from(header.width), i32::try_from(header.height)) else {
        return Err(ImageError::format(name, "QOI resolution is too large"));
    };
    let image = Image::from_u8(data, [w, h], names, encoding)
        .ok_or_else(|| ImageError::format(name, "decoded QOI data does not match its size"))?;
    let metadata = ImageMetadata {
        color_space: Some(RgbColorSpace::srgb()),
        ..ImageMetadata::default()
    };
    Ok(ImageAndMetadata { image, metadata })
}

pub(super) fn write(image: &Image, name: &str, reporter: &mut Reporter) -> Result<Vec<u8>, ImageError> {
    let nc = image.n_channels();
    if nc != 3 && nc != 4 {
        return Err(ImageError::format(
            name,
            "only 3 and 4 channel images are supported for QOI",
        ));
    }
    let colorspace = if image.format() == PixelFormat::U256 {
        match image.encoding() {
            ColorEncoding::Linear => ::qoi::ColorSpace::Linear,
            ColorEncoding::Srgb => ::qoi::ColorSpace::Srgb,
            other => {
                return Err(ImageError::format(
                    name,
                    format!("{other}: only linear and sRGB encodings are supported by QOI."),
                ))
            }
        }
    } else {
        ::qoi::ColorSpace::Srgb
    };
    let px = pixels_u8(image, name, reporter);
    let (w, h) = (image.width() as u32, image.height() as u32);
    ::qoi::Encoder::new(&px, w, h)
        .map(|e| e.with_colorspace(colorspace))
        .and_then(|e| e.encode_to_vec())
        .map_err(|e| ImageError::format(name, format!("error writing QOI file: {e}")))
}
