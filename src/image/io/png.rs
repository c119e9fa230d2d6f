//! PNG (pbrt-v4 `ReadPNG` / `Image::WritePNG`, spec §4) through the
//! `image` crate's PNG codec.
//!
//! Reading follows the colour type stored in the file's IHDR, as pbrt-v4
//! (lodepng) does: grey and grey+alpha become one `Y` channel (alpha
//! dropped) with no colour space in the metadata; everything else becomes
//! `R,G,B`, plus `A` only for true RGBA files (a palette or a tRNS chunk
//! does not add alpha), with colour space sRGB. 8-bit files stay U256 with
//! the requested encoding (sRGB by default); 16-bit files become Half after
//! each value `v/65535` is linearised through the encoding.
//!
//! Writing stores 8 bits per channel (1, 3 or 4 channels after the common
//! channel rules of `io/mod.rs`): the raw values of an 8-bit image, or
//! blue-noise-dithered sRGB for half and float images, with pbrt-v4's
//! warning `N out of gamut pixel channels clamped to [0,1].`

use image::codecs::png::{CompressionType, FilterType, PngEncoder};
use image::{DynamicImage, ExtendedColorType, ImageEncoder, ImageFormat, ImageReader, Limits};

use super::{check_decoded_size, pixels_u8, product, ImageAndMetadata, ImageError};
use crate::color::{ColorEncoding, RgbColorSpace};
use crate::image::{Image, ImageMetadata, PixelFormat};
use crate::util::error::Reporter;

/// Deflate expands at most 1032:1; PNG adds a filter byte per row.
const MAX_RATIO: u64 = 1100;
const SLACK: u64 = 1 << 24;

pub(super) fn read(bytes: &[u8], name: &str, encoding: ColorEncoding) -> Result<ImageAndMetadata, ImageError> {
    const SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];
    if bytes.len() < 33 || bytes[..8] != SIGNATURE || &bytes[12..16] != b"IHDR" {
        return Err(ImageError::format(
            name,
            "not a PNG file (missing signature or IHDR chunk)",
        ));
    }
    let be32 = |o: usize| u32::from_be_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
    let (w, h) = (be32(16), be32(20));
    let (bit_depth, color_type) = (bytes[24], bytes[25]);
    let channels_in_file: u64 = match color_type {
        0 => 1,
        2 => 3,
        3 => 4,
        4 => 2,
        6 => 4,
        t => return Err(ImageError::format(name, format!("invalid PNG colour type {t}"))),
    };
    let decoded = product(&[
        w as u64,
        h as u64,
        channels_in_file,
        if bit_depth == 16 { 2 } else { 1 },
    ]);
    check_decoded_size(name, bytes.len(), decoded, MAX_RATIO, SLACK, || {
        format!("header declares {w} x {h} pixels")
    })?;
    let mut limits = Limits::default();
    limits.max_alloc = Some(
        (bytes.len() as u64)
            .saturating_mul(2 * MAX_RATIO)
            .saturating_add(4 * SLACK),
    );
    let mut reader = ImageReader::with_format(std::io::Cursor::new(bytes), ImageFormat::Png);
    reader.limits(limits);
    let img = reader.decode().map_err(|e| ImageError::format(name, e.to_string()))?;
    let res = [img.width() as i32, img.height() as i32];
    let grey = color_type == 0 || color_type == 4;
    let has_alpha = color_type == 6;
    let err = || ImageError::format(name, "decoded PNG data does not match its size");
    if grey {
        let image = if bit_depth == 16 {
            let l = img.to_luma16();
            let data = l
                .as_raw()
                .iter()
                .map(|&v| half::f16::from_f32(encoding.to_float_linear(v as f32 / 65535.0)));
            Image::from_f16(data.collect(), res, &["Y"])
        } else {
            Image::from_u8(img.to_luma8().into_raw(), res, &["Y"], encoding)
        };
        return Ok(ImageAndMetadata {
            image: image.ok_or_else(err)?,
            metadata: ImageMetadata::default(),
        });
    }
    let metadata = ImageMetadata {
        color_space: Some(RgbColorSpace::srgb()),
        ..ImageMetadata::default()
    };
    let sixteen = bit_depth == 16;
    let image = match (sixteen, has_alpha) {
        (true, true) => half_from_u16(img.to_rgba16().into_raw(), res, &["R", "G", "B", "A"], encoding),
        (true, false) => half_from_u16(img.to_rgb16().into_raw(), res, &["R", "G", "B"], encoding),
        (false, true) => Image::from_u8(rgba8(img), res, &["R", "G", "B", "A"], encoding),
        (false, false) => Image::from_u8(img.to_rgb8().into_raw(), res, &["R", "G", "B"], encoding),
    };
    Ok(ImageAndMetadata {
        image: image.ok_or_else(err)?,
        metadata,
    })
}

fn rgba8(img: DynamicImage) -> Vec<u8> {
    match img {
        DynamicImage::ImageRgba8(b) => b.into_raw(),
        other => other.to_rgba8().into_raw(),
    }
}

fn half_from_u16(v: Vec<u16>, res: [i32; 2], names: &[&str], encoding: ColorEncoding) -> Option<Image> {
    use rayon::prelude::*;
    let data: Vec<half::f16> = v
        .par_iter()
        .map(|&x| half::f16::from_f32(encoding.to_float_linear(x as f32 / 65535.0)))
        .collect();
    Image::from_f16(data, res, names)
}

pub(super) fn write(image: &Image, name: &str, reporter: &mut Reporter) -> Result<Vec<u8>, ImageError> {
    let color = match image.n_channels() {
        1 => ExtendedColorType::L8,
        3 => ExtendedColorType::Rgb8,
        4 => ExtendedColorType::Rgba8,
        n => {
            return Err(ImageError::format(
                name,
                format!("unexpected number of channels ({n}) for PNG"),
            ))
        }
    };
    let px = if image.format() == PixelFormat::U256 {
        image.u8_data().to_vec()
    } else {
        pixels_u8(image, name, reporter)
    };
    let mut out = Vec::new();
    let (w, h) = (image.width() as u32, image.height() as u32);
    PngEncoder::new_with_quality(&mut out, CompressionType::Fast, FilterType::Adaptive)
        .write_image(&px, w, h, color)
        .map_err(|e| ImageError::format(name, format!("error writing PNG: {e}")))?;
    Ok(out)
}
