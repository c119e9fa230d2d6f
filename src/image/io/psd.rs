//! Adobe Photoshop PSD files: the flattened composite only, read as
//! pbrt-v4 reads them (its `Image::Read` hands unknown extensions to
//! `stbi_load`, whose `stbi__psd_load` recognises the `8BPS` signature
//! whatever the file is called; spec §4). The layout follows Adobe's
//! "Photoshop File Formats Specification" (file header, colour mode data,
//! image resources, layer and mask information, image data).
//!
//! What is read, as in stb_image:
//! * version 1 (PSB, version 2, is refused), depth 8 or 16 (16-bit samples
//!   keep their high byte, `v >> 8`), width and height up to 2²⁴;
//! * compression 0 (raw planes) or 1 (PackBits; the table of per-row byte
//!   counts is skipped and each channel is decoded as one run of packets);
//!   the ZIP compressions 2 and 3 are refused;
//! * colour mode 3 (RGB): the first channels are R, G, B and, when there are
//!   4 or more, alpha; missing colour channels are 0. Photoshop composites
//!   a transparent image over white; for alpha strictly between 0 and 255
//!   stb_image removes that matte, `c' = c/a + 255·(1 − 1/a)` in `f32`
//!   truncated to 8 bits (a negative result, possible only for data not
//!   matted over white, becomes 0 here, where C leaves it undefined).
//!   Channels beyond the fourth are ignored.
//!
//! stb_image always returns 4 channels; pbrt-v4 keeps R,G,B of them, so the
//! result is U256 `R,G,B`, sRGB-encoded, with no metadata.
//!
//! Beyond stb_image: colour mode 1 (grayscale) reads the first channel as
//! one `Y` channel (any others, alpha included, are dropped as pbrt-v4
//! drops a second channel), and up to 56 channels (the format's limit;
//! stb_image stops at 16) are accepted. 16-bit PackBits data is decoded as
//! rows of 2-byte samples (stb_image decodes it as if it were 8-bit).
//!
//! Stricter than stb_image, which reads zeros past the end of a file: a
//! section or pixel data that does not fit in the file, PackBits packets
//! that overrun a channel, zero channels and zero width or height are
//! errors naming what is wrong. Every size is checked against the file's
//! length before anything is allocated.

use super::{check_decoded_size, product, ImageAndMetadata, ImageError};
use crate::color::ColorEncoding;
use crate::image::{Image, ImageMetadata};

/// The first four bytes of every PSD file; `other.rs` dispatches on them.
pub(super) const SIGNATURE: &[u8; 4] = b"8BPS";

/// stb_image's `STBI_MAX_DIMENSIONS`.
const MAX_DIMENSION: u32 = 1 << 24;
/// The format's limit on the channel count.
const MAX_CHANNELS: u16 = 56;
/// A 2-byte PackBits packet expands to at most 128 bytes.
const PACKBITS_RATIO: u64 = 64;

/// Colour modes of the header (Adobe's specification), for messages.
fn mode_name(mode: u16) -> &'static str {
    match mode {
        0 => "bitmap",
        1 => "grayscale",
        2 => "indexed",
        3 => "RGB",
        4 => "CMYK",
        7 => "multichannel",
        8 => "duotone",
        9 => "Lab",
        _ => "unknown",
    }
}

/// Reads the composite image of a PSD file.
pub(super) fn read(bytes: &[u8], name: &str) -> Result<ImageAndMetadata, ImageError> {
    let mut r = Reader { bytes, pos: 0, name };
    let h = Header::parse(&mut r)?;
    for section in ["colour mode data", "image resources", "layer and mask information"] {
        let len = r.u32(section)? as usize;
        r.take(len, section)?;
    }
    let compression = r.u16("compression")?;
    let planes = h.planes_needed();
    let n = h.width as usize * h.height as usize;
    let sample = h.depth as usize / 8;
    let data = match compression {
        0 => raw_planes(&mut r, planes, n * sample)?,
        1 => packbits_planes(&mut r, &h, planes, n * sample)?,
        2 | 3 => return Err(r.error(format!("PSD ZIP compression ({compression}) is not supported"))),
        c => return Err(r.error(format!("unknown PSD compression {c}"))),
    };
    let planes: Vec<Vec<u8>> = data.into_iter().map(|p| to_8bit(p, h.depth)).collect();
    let res = [h.width as i32, h.height as i32];
    let image = if h.mode == 1 {
        Image::from_u8(planes.into_iter().next().unwrap_or_default(), res, &["Y"], ColorEncoding::Srgb)
    } else {
        Image::from_u8(composite_rgb(&planes, n), res, &["R", "G", "B"], ColorEncoding::Srgb)
    };
    let image = image.ok_or_else(|| r.error("decoded PSD data does not match the image size"))?;
    Ok(ImageAndMetadata {
        image,
        metadata: ImageMetadata::default(),
    })
}

/// The fixed 26-byte file header.
struct Header {
    channels: u16,
    height: u32,
    width: u32,
    depth: u16,
    mode: u16,
}

impl Header {
    fn parse(r: &mut Reader) -> Result<Header, ImageError> {
        if r.take(4, "signature")? != SIGNATURE {
            return Err(r.error("not a PSD file (no 8BPS signature)"));
        }
        let version = r.u16("version")?;
        if version != 1 {
            return Err(r.error(format!(
                "unsupported PSD version {version} (only 1 is read; large-document PSB files are version 2)"
            )));
        }
        r.take(6, "reserved bytes")?;
        let channels = r.u16("channel count")?;
        let height = r.u32("height")?;
        let width = r.u32("width")?;
        let depth = r.u16("depth")?;
        let mode = r.u16("colour mode")?;
        if channels == 0 || channels > MAX_CHANNELS {
            return Err(r.error(format!("PSD channel count {channels} is not in 1..{MAX_CHANNELS}")));
        }
        if width == 0 || height == 0 {
            return Err(r.error(format!("PSD image is empty ({width} x {height})")));
        }
        if width > MAX_DIMENSION || height > MAX_DIMENSION {
            return Err(r.error(format!(
                "PSD resolution {width} x {height} is larger than {MAX_DIMENSION} (corrupt?)"
            )));
        }
        if depth != 8 && depth != 16 {
            return Err(r.error(format!("PSD bit depth {depth} is not supported (only 8 and 16)")));
        }
        if mode != 1 && mode != 3 {
            return Err(r.error(format!(
                "PSD colour mode {mode} ({}) is not supported (only RGB and grayscale)",
                mode_name(mode)
            )));
        }
        Ok(Header {
            channels,
            height,
            width,
            depth,
            mode,
        })
    }

    /// How many leading channels the result uses: the grey one, or R, G, B
    /// and alpha (for the matte) of those present.
    fn planes_needed(&self) -> usize {
        if self.mode == 1 {
            1
        } else {
            self.channels.min(4) as usize
        }
    }
}

/// `planes` uncompressed channels of `len` bytes each.
fn raw_planes(r: &mut Reader, planes: usize, len: usize) -> Result<Vec<Vec<u8>>, ImageError> {
    let total = product(&[planes as u64, len as u64]).unwrap_or(u64::MAX);
    if total > r.remaining() as u64 {
        return Err(r.error(format!(
            "truncated PSD file: raw image data needs {total} bytes, {} remain",
            r.remaining()
        )));
    }
    (0..planes)
        .map(|_| r.take(len, "raw image data").map(<[u8]>::to_vec))
        .collect()
}

/// `planes` PackBits channels of `len` decoded bytes each, after the table
/// of 2-byte row byte counts for every row of every channel.
fn packbits_planes(r: &mut Reader, h: &Header, planes: usize, len: usize) -> Result<Vec<Vec<u8>>, ImageError> {
    let table = h.height as usize * h.channels as usize * 2;
    r.take(table, "PackBits row byte counts")?;
    let decoded = product(&[planes as u64, len as u64]);
    check_decoded_size(r.name, r.remaining(), decoded, PACKBITS_RATIO, 128, || {
        format!("PSD header declares {} x {} pixels", h.width, h.height)
    })?;
    (0..planes).map(|_| unpack_bits(r, len)).collect()
}

/// Decodes PackBits packets until `len` bytes are out: a header byte `n`
/// below 128 copies the next `n + 1` bytes, above 128 repeats the next
/// byte `257 − n` times, and 128 is a no-op. A packet that would pass `len`
/// is an error, as in stb_image.
fn unpack_bits(r: &mut Reader, len: usize) -> Result<Vec<u8>, ImageError> {
    let mut out = Vec::with_capacity(len);
    while out.len() < len {
        let n = r.take(1, "PackBits data")?[0] as usize;
        let count = match n {
            128 => continue,
            0..=127 => n + 1,
            _ => 257 - n,
        };
        if count > len - out.len() {
            return Err(r.error(format!(
                "corrupt PSD PackBits data: a packet of {count} bytes overruns a channel of {len} bytes"
            )));
        }
        if n < 128 {
            out.extend_from_slice(r.take(count, "PackBits data")?);
        } else {
            let v = r.take(1, "PackBits data")?[0];
            out.resize(out.len() + count, v);
        }
    }
    Ok(out)
}

/// 16-bit big-endian samples keep their high byte (`stbi_load`'s `v >> 8`).
fn to_8bit(plane: Vec<u8>, depth: u16) -> Vec<u8> {
    if depth == 16 {
        plane.chunks_exact(2).map(|s| s[0]).collect()
    } else {
        plane
    }
}

/// Interleaved R,G,B from up to 4 planes: absent colour planes are 0, and a
/// fourth (alpha) plane removes Photoshop's white matte.
fn composite_rgb(planes: &[Vec<u8>], n: usize) -> Vec<u8> {
    let mut out = vec![0u8; n * 3];
    for (c, plane) in planes.iter().take(3).enumerate() {
        for (px, &v) in out.chunks_exact_mut(3).zip(plane) {
            px[c] = v;
        }
    }
    if let Some(alpha) = planes.get(3) {
        for (px, &a) in out.chunks_exact_mut(3).zip(alpha) {
            if a != 0 && a != 255 {
                remove_white_matte(px, a);
            }
        }
    }
    out
}

/// stb_image's un-matting of a colour composited over white with alpha `a`
/// (in f32 as there; `as u8` truncates and saturates).
fn remove_white_matte(px: &mut [u8], a: u8) {
    let ra = 1.0f32 / (a as f32 / 255.0);
    let inv_a = 255.0f32 * (1.0 - ra);
    for v in px {
        *v = (*v as f32 * ra + inv_a) as u8;
    }
}

/// A bounds-checked big-endian cursor over the file.
struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
    name: &'a str,
}

impl<'a> Reader<'a> {
    fn remaining(&self) -> usize {
        self.bytes.len() - self.pos
    }

    fn error(&self, message: impl Into<String>) -> ImageError {
        ImageError::format(self.name, message)
    }

    /// The next `n` bytes, or an error naming `what` did not fit.
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], ImageError> {
        if n > self.remaining() {
            return Err(self.error(format!(
                "truncated PSD file: {what} needs {n} bytes at offset {}, {} remain",
                self.pos,
                self.remaining()
            )));
        }
        let s = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    fn u16(&mut self, what: &str) -> Result<u16, ImageError> {
        let b = self.take(2, what)?;
        Ok(u16::from_be_bytes([b[0], b[1]]))
    }

    fn u32(&mut self, what: &str) -> Result<u32, ImageError> {
        let b = self.take(4, what)?;
        Ok(u32::from_be_bytes([b[0], b[1], b[2], b[3]]))
    }
}
