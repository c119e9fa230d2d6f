//! Image file I/O (pbrt-v4 `Image::Read` / `Image::Write`, spec §4): the
//! format is chosen by the file extension, case-insensitively.
//! (Format modules are filled in by issue 4's work in progress.)

use std::path::Path;

use super::{Image, ImageMetadata};
use crate::color::ColorEncoding;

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

/// Reads an image (8-bit formats decoded as their file says, sRGB by default).
pub fn read(path: &Path) -> Result<ImageAndMetadata, ImageError> {
    read_with_encoding(path, None)
}

/// Reads an image; `encoding` overrides the colour encoding of 8-bit files.
pub fn read_with_encoding(
    path: &Path,
    _encoding: Option<ColorEncoding>,
) -> Result<ImageAndMetadata, ImageError> {
    Err(ImageError::Format {
        file: path.display().to_string(),
        message: "image reading is being implemented".into(),
    })
}

/// Writes an image with its metadata, to a temporary file renamed into place.
pub fn write(_image: &Image, _metadata: &ImageMetadata, path: &Path) -> Result<(), ImageError> {
    Err(ImageError::Format {
        file: path.display().to_string(),
        message: "image writing is being implemented".into(),
    })
}
