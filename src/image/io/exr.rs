//! OpenEXR (pbrt-v4 `ReadEXR` / `Image::WriteEXR`, spec §4): headers read
//! by the `exr` crate; the pixels of single-part scan-line files with no,
//! ZIPS or ZIP compression (pbrt-v4's output and most renders) decoded by
//! our own parallel chunk reader straight into the interleaved buffer
//! (`read_scanlines_fast`), everything else by the crate; written by our own
//! encoder.
//!
//! Reading takes the first part of the file, largest resolution level, all
//! channels in file order (EXR keeps them sorted by name, so this is the
//! order pbrt-v4 reads them in). Channels must all be half or all float:
//! mixed types, 32-bit unsigned channels, subsampled channels and deep data
//! are errors. The data window becomes `pixel_bounds` (EXR's inclusive
//! maximum made exclusive), the display window's size `full_resolution`;
//! the attributes `renderTimeSeconds` (float), `worldToCamera` and
//! `worldToNDC` (M44f, element `[i][j]` at `4i + j` as pbrt-v4 copies them),
//! `samplesPerPixel` (int) and `MSE` (float) fill the metadata fields,
//! `chromaticities` is matched to a standard colour space (a warning and
//! sRGB when none matches), and every `string` and `stringvector`
//! attribute is kept, including the standard ones the `exr` crate parses
//! into fields of their own (`owner`, `comments`, `capDate`, ...).
//!
//! Writing is our own encoder of the OpenEXR file layout (single part,
//! scan lines), not the `exr` crate's, so that blocks are deflated in
//! parallel at a level we choose (see [`ZIP_LEVEL`]). It converts 8-bit
//! images to half first, writes the channels sorted by name as EXR requires
//! (in-memory order is unchanged), attributes in name order as OpenEXR does,
//! ZIP-compressed blocks of 16 scan lines (OpenEXR's default compression;
//! a block that deflate shrinks by less than 1/16 is stored raw, see
//! [`RAW_UNLESS_SAVED`]), the display
//! window from `full_resolution` (else the image size), the data window
//! from `pixel_bounds` (else the image), the attributes above, and
//! `chromaticities` only when the colour space is not sRGB (pbrt-v4's
//! choice: macOS Preview gamma-corrects EXRs that carry primaries).

use exr::prelude::{AttributeValue, FlatSamples, LayerAttributes, ReadChannels, ReadLayers, SampleType, Text, Vec2};
use half::f16;
use rayon::prelude::*;

use super::{check_decoded_size, product, ImageAndMetadata, ImageError};
use crate::color::RgbColorSpace;
use crate::image::{Image, ImageMetadata, PixelFormat};
use crate::util::bounds::Bounds2i;
use crate::util::error::Reporter;
use crate::util::float_fmt::format_float;
use crate::util::transform::Matrix4;

/// The largest expansion from file bytes to pixel bytes of the compressions
/// the `exr` crate reads (deflate's bound is 1032; RLE 64; PIZ's
/// run-length Huffman codes a few hundred), with room to spare.
const MAX_RATIO: u64 = 2048;

/// EXR strings are bytes; UTF-8 when valid (as OpenEXR's own tools write
/// them), else read as Latin-1.
fn string(t: &Text) -> String {
    match std::str::from_utf8(t.bytes()) {
        Ok(s) => s.to_string(),
        Err(_) => t.bytes().iter().map(|&b| b as char).collect(),
    }
}

fn matrix_from_exr(m: &[f32; 16]) -> Matrix4 {
    let mut out = [[0.0f32; 4]; 4];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = m[4 * i + j];
        }
    }
    Matrix4::new(out)
}

fn matrix_to_exr(m: &Matrix4) -> [f32; 16] {
    let mut out = [0.0f32; 16];
    for i in 0..4 {
        for j in 0..4 {
            out[4 * i + j] = m.m[i][j];
        }
    }
    out
}

/// Standard attributes of type `string` that the `exr` crate keeps in
/// fields of `LayerAttributes`, by name.
fn standard_text_fields(a: &LayerAttributes) -> [(&'static str, &Option<Text>); 9] {
    [
        ("name", &a.layer_name),
        ("renderingTransform", &a.rendering_transform_name),
        ("lookModTransform", &a.look_modification_transform_name),
        ("owner", &a.owner),
        ("comments", &a.comments),
        ("capDate", &a.capture_date),
        ("wrapmodes", &a.wrap_mode_name),
        ("view", &a.view_name),
        ("software", &a.software_name),
    ]
}

fn is_reserved(name: &str) -> bool {
    exr::meta::header::standard_names::ALL.contains(&name.as_bytes())
}

fn exr_error(name: &str, e: exr::error::Error) -> ImageError {
    ImageError::format(name, format!("unable to read EXR image: {e}"))
}

/// What [`parse_header`] finds: the parsed headers, the one sample type,
/// the resolution and the channel names in file order.
struct Parsed {
    meta: exr::meta::MetaData,
    sample_type: SampleType,
    res: [i32; 2],
    names: Vec<String>,
}

/// Reads and checks the header: one sample type (half or float), no
/// subsampling, no deep data, a size the file can hold.
fn parse_header(bytes: &[u8], name: &str) -> Result<Parsed, ImageError> {
    // Check what the header asks for before anything is allocated for it.
    let meta =
        exr::meta::MetaData::read_from_buffered(std::io::Cursor::new(bytes), false).map_err(|e| exr_error(name, e))?;
    let Some(header) = meta.headers.first() else {
        return Err(ImageError::format(name, "EXR file has no image parts"));
    };
    if header.deep {
        return Err(ImageError::format(name, "deep EXR images are not supported"));
    }
    let mut sample_type: Option<SampleType> = None;
    for ch in &header.channels.list {
        if ch.sampling != Vec2(1, 1) {
            return Err(ImageError::format(
                name,
                format!("channel \"{}\" is subsampled, which is not supported", ch.name),
            ));
        }
        match ch.sample_type {
            SampleType::U32 => {
                return Err(ImageError::format(
                    name,
                    format!(
                        "channel \"{}\" has 32-bit unsigned integer samples; only half and float are supported",
                        ch.name
                    ),
                ))
            }
            t => {
                if sample_type.is_some_and(|s| s != t) {
                    return Err(ImageError::format(name, "images with multiple channel types are not supported"));
                }
                sample_type = Some(t);
            }
        }
    }
    let Some(sample_type) = sample_type else {
        return Err(ImageError::format(name, "EXR image has no channels"));
    };
    let (w, h) = (header.layer_size.0, header.layer_size.1);
    let nc = header.channels.list.len();
    let bytes_per = if sample_type == SampleType::F16 { 2 } else { 4 };
    let total = product(&[w as u64, h as u64, nc as u64, bytes_per]);
    check_decoded_size(name, bytes.len(), total, MAX_RATIO, 1 << 26, || {
        format!("header declares {w} x {h} pixels of {nc} channels")
    })?;
    if i32::try_from(w).is_err() || i32::try_from(h).is_err() {
        return Err(ImageError::format(name, format!("image resolution {w} x {h} is too large")));
    }
    let names = header.channels.list.iter().map(|c| string(&c.name)).collect();
    Ok(Parsed { sample_type, res: [w as i32, h as i32], names, meta })
}

pub(super) fn read(bytes: &[u8], name: &str, reporter: &mut Reporter) -> Result<ImageAndMetadata, ImageError> {
    let Parsed { meta, sample_type, res, names } = parse_header(bytes, name)?;
    let name_refs: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
    let out = match ScanLines::new(bytes, &meta, name) {
        Some(Ok(lines)) => lines.read_all().map_err(|e| ImageError::format(name, format!("corrupt EXR file: {e}"))),
        Some(Err(e)) => Err(e),
        None => read_pixels_with_crate(bytes, name, sample_type),
    };
    let Some(out) = out?.into_image(res, &name_refs) else {
        return Err(ImageError::format(name, "pixel data does not match the resolution"));
    };
    Ok(ImageAndMetadata { image: out, metadata: metadata(&meta.headers[0], res, reporter) })
}

/// The metadata of pbrt-v4's EXR reader from a part's header.
fn metadata(header: &exr::meta::header::Header, res: [i32; 2], reporter: &mut Reporter) -> ImageMetadata {
    let mut md = ImageMetadata::default();
    let la = &header.own_attributes;
    let ia = &header.shared_attributes;
    let others = la.other.iter().chain(ia.other.iter());
    for (key, value) in others {
        let key = string(key);
        match (key.as_str(), value) {
            ("renderTimeSeconds", AttributeValue::F32(v)) => md.render_time_seconds = Some(*v),
            ("samplesPerPixel", AttributeValue::I32(v)) => md.samples_per_pixel = Some(*v),
            ("MSE", AttributeValue::F32(v)) => md.mse = Some(*v),
            (_, AttributeValue::Text(t)) => {
                md.strings.insert(key, string(t));
            }
            (_, AttributeValue::TextVector(v)) => {
                md.string_vectors.insert(key, v.iter().map(string).collect());
            }
            _ => {}
        }
    }
    for (key, value) in standard_text_fields(la) {
        if let Some(t) = value {
            md.strings.insert(key.to_string(), string(t));
        }
    }
    if let Some(v) = &la.multi_view_names {
        md.string_vectors.insert("multiView".to_string(), v.iter().map(string).collect());
    }
    md.camera_from_world = la.world_to_camera.as_ref().map(matrix_from_exr);
    md.ndc_from_world = la.world_to_normalized_device.as_ref().map(matrix_from_exr);
    let pos = la.layer_position;
    md.pixel_bounds =
        Some(Bounds2i::new([pos.0, pos.1], [pos.0.saturating_add(res[0]), pos.1.saturating_add(res[1])]));
    let dw = ia.display_window.size;
    md.full_resolution = Some([i32::try_from(dw.0).unwrap_or(i32::MAX), i32::try_from(dw.1).unwrap_or(i32::MAX)]);
    if let Some(c) = &ia.chromaticities {
        let xy = |v: Vec2<f32>| [v.0, v.1];
        md.color_space = Some(match RgbColorSpace::lookup(xy(c.red), xy(c.green), xy(c.blue), xy(c.white)) {
            Some(cs) => cs,
            None => {
                reporter.warning(
                    None,
                    format!(
                        "Couldn't find supported color space that matches chromaticities: r ({}, {}) g ({}, {}) b ({}, {}), w ({}, {}). Using sRGB.",
                        format_float(c.red.0),
                        format_float(c.red.1),
                        format_float(c.green.0),
                        format_float(c.green.1),
                        format_float(c.blue.0),
                        format_float(c.blue.1),
                        format_float(c.white.0),
                        format_float(c.white.1)
                    ),
                );
                RgbColorSpace::srgb()
            }
        });
    }
    md
}

/// Decoded pixels, interleaved in file channel order.
enum Pixels {
    Half(Vec<f16>),
    Float(Vec<f32>),
}

impl Pixels {
    fn into_image(self, res: [i32; 2], names: &[&str]) -> Option<Image> {
        match self {
            Pixels::Half(v) => Image::from_f16(v, res, names),
            Pixels::Float(v) => Image::from_f32(v, res, names),
        }
    }
}

/// The general reader: the `exr` crate decodes every compression and layout;
/// its planar channels are interleaved afterwards.
fn read_pixels_with_crate(bytes: &[u8], name: &str, sample_type: SampleType) -> Result<Pixels, ImageError> {
    let image = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .first_valid_layer()
        .all_attributes()
        .from_buffered(std::io::Cursor::new(bytes))
        .map_err(|e| exr_error(name, e))?;
    let layer = &image.layer_data;
    let (w, h) = (layer.size.0, layer.size.1);
    let channels = &layer.channel_data.list;
    let nc = channels.len();
    let npix = w * h;
    for c in channels {
        let len = match &c.sample_data {
            FlatSamples::F16(v) => v.len(),
            FlatSamples::F32(v) => v.len(),
            FlatSamples::U32(v) => v.len(),
        };
        if len != npix {
            return Err(ImageError::format(
                name,
                format!("channel \"{}\" has {len} samples, expected {npix}", c.name),
            ));
        }
    }
    Ok(match sample_type {
        SampleType::F16 => {
            let planes: Vec<&[f16]> = channels
                .iter()
                .filter_map(|c| match &c.sample_data {
                    FlatSamples::F16(v) => Some(v.as_slice()),
                    _ => None,
                })
                .collect();
            if planes.len() != nc {
                return Err(ImageError::format(
                    name,
                    "images with multiple channel types are not supported",
                ));
            }
            Pixels::Half(interleave(&planes, w, h))
        }
        _ => {
            let planes: Vec<&[f32]> = channels
                .iter()
                .filter_map(|c| match &c.sample_data {
                    FlatSamples::F32(v) => Some(v.as_slice()),
                    _ => None,
                })
                .collect();
            if planes.len() != nc {
                return Err(ImageError::format(
                    name,
                    "images with multiple channel types are not supported",
                ));
            }
            Pixels::Float(interleave(&planes, w, h))
        }
    })
}

/// The pixels of a single-part scan-line file with no, ZIPS or ZIP
/// compression and one sample type (pbrt-v4's own output and most renders),
/// decoded by our own code: each chunk is inflated, its predictor undone
/// and its planar lines gathered straight into interleaved pixels, one
/// rayon task per chunk, without the planar copy of the general path. Also
/// the band-by-band access that lets `imgtool diff` compare two files
/// without holding either in memory ([`ExrLines`]).
struct ScanLines<'a> {
    bytes: &'a [u8],
    /// The offset table, one little-endian u64 per chunk.
    table: &'a [u8],
    /// The data window's first line.
    y0: i64,
    w: usize,
    h: usize,
    nc: usize,
    lines_per_chunk: usize,
    zip: bool,
    half: bool,
}

impl<'a> ScanLines<'a> {
    /// `None` when the file is not of that kind (the `exr` crate then reads
    /// it); an error when it claims to be but its header is inconsistent.
    fn new(bytes: &'a [u8], meta: &exr::meta::MetaData, name: &str) -> Option<Result<ScanLines<'a>, ImageError>> {
        use exr::compression::Compression;
        let header = meta.headers.first()?;
        if meta.headers.len() != 1 || header.deep || !matches!(header.blocks, exr::meta::BlockDescription::ScanLines) {
            return None;
        }
        let lines_per_chunk = match header.compression {
            Compression::Uncompressed | Compression::ZIP1 => 1usize,
            Compression::ZIP16 => 16,
            _ => return None,
        };
        let sample_type = header.channels.uniform_sample_type?;
        if sample_type == SampleType::U32 {
            return None;
        }
        let (w, h) = (header.layer_size.0, header.layer_size.1);
        let nc = header.channels.list.len();
        if w == 0 || h == 0 || nc == 0 {
            return None;
        }
        let bad = |what: &str| Some(Err(ImageError::format(name, format!("corrupt EXR file: {what}"))));
        // The header: magic and version, then attributes (name, type, size,
        // value) up to an empty name; then the offset table, one u64 per
        // chunk.
        let mut at = 8usize;
        loop {
            let Some(end) = bytes.get(at..).and_then(|b| b.iter().position(|&c| c == 0)) else {
                return bad("unterminated header");
            };
            if end == 0 {
                at += 1;
                break;
            }
            at += end + 1;
            let Some(tend) = bytes.get(at..).and_then(|b| b.iter().position(|&c| c == 0)) else {
                return bad("unterminated attribute type");
            };
            at += tend + 1;
            let Some(len) = bytes.get(at..at + 4).map(|b| i32::from_le_bytes([b[0], b[1], b[2], b[3]])) else {
                return bad("truncated attribute");
            };
            let Ok(len) = usize::try_from(len) else { return bad("negative attribute size") };
            at = match at.checked_add(4 + len) {
                Some(a) if a <= bytes.len() => a,
                _ => return bad("truncated attribute"),
            };
        }
        let chunks = h.div_ceil(lines_per_chunk);
        if chunks != header.chunk_count {
            return None;
        }
        let Some(table) = bytes.get(at..at + 8 * chunks) else { return bad("truncated offset table") };
        Some(Ok(ScanLines {
            bytes,
            table,
            y0: header.own_attributes.layer_position.1 as i64,
            w,
            h,
            nc,
            lines_per_chunk,
            zip: header.compression != Compression::Uncompressed,
            half: sample_type == SampleType::F16,
        }))
    }

    /// The whole image, interleaved in file channel order.
    fn read_all(&self) -> Result<Pixels, String> {
        let all: Vec<usize> = (0..self.nc).collect();
        let row = self.w * self.nc;
        if self.half {
            let mut out = vec![0u16; self.h * row];
            out.par_chunks_mut(self.lines_per_chunk * row)
                .enumerate()
                .try_for_each(|(k, band)| self.chunk_into::<2, u16>(k, &all, band, u16::from_le_bytes))?;
            Ok(Pixels::Half(out.into_iter().map(f16::from_bits).collect()))
        } else {
            let mut out = vec![0f32; self.h * row];
            out.par_chunks_mut(self.lines_per_chunk * row)
                .enumerate()
                .try_for_each(|(k, band)| self.chunk_into::<4, f32>(k, &all, band, f32::from_le_bytes))?;
            Ok(Pixels::Float(out))
        }
    }

    /// Chunk `k`'s lines into `band` (those lines, `channels.len()` values
    /// per pixel: file channel `channels[c]` at position `c`), each value
    /// made from its `SIZE` little-endian bytes by `make`.
    fn chunk_into<const SIZE: usize, T: Copy>(
        &self,
        k: usize,
        channels: &[usize],
        band: &mut [T],
        make: impl Fn([u8; SIZE]) -> T + Copy,
    ) -> Result<(), String> {
        self.chunk_into_layout(k, channels, band, false, make)
    }

    /// [`chunk_into`](Self::chunk_into), or with `planar` each line as
    /// `channels.len()` runs of `w` values, one per channel (the file's own
    /// layout, which the conversion loops vectorise over).
    fn chunk_into_layout<const SIZE: usize, T: Copy>(
        &self,
        k: usize,
        channels: &[usize],
        band: &mut [T],
        planar: bool,
        make: impl Fn([u8; SIZE]) -> T + Copy,
    ) -> Result<(), String> {
        let nco = channels.len();
        let w = self.w;
        let lines = band.len() / (w * nco);
        let line_bytes = w * self.nc * SIZE;
        let data = self.chunk_bytes(k, lines * line_bytes)?;
        let plane = w * SIZE;
        for (l, dst) in band.chunks_exact_mut(w * nco).enumerate() {
            for (c, &fc) in channels.iter().enumerate() {
                let at = l * line_bytes + fc * plane;
                match &data {
                    Stored::Raw(b) if planar => gather_raw_contiguous(&b[at..at + plane], &mut dst[c * w..(c + 1) * w], make),
                    Stored::Raw(b) => gather_raw(&b[at..at + plane], &mut dst[c..], nco, make),
                    Stored::Split(t) => {
                        // Byte m of the stream is t[m / 2] in the first half
                        // when m is even, in the second when odd.
                        let (lo, hi) = t.split_at(t.len() / 2);
                        let r = at / 2..(at + plane) / 2;
                        if planar {
                            gather_split_contiguous(&lo[r.clone()], &hi[r], &mut dst[c * w..(c + 1) * w], make)
                        } else {
                            gather_split(&lo[r.clone()], &hi[r], &mut dst[c..], nco, make)
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// Chunk `k`'s bytes (`expect` of them, the lines band `k` needs): as
    /// stored, or inflated with the predictor undone and still split.
    fn chunk_bytes(&self, k: usize, expect: usize) -> Result<Stored<'a>, String> {
        let mut off = [0u8; 8];
        off.copy_from_slice(self.table.get(8 * k..8 * k + 8).ok_or("offset table too short")?);
        let off = usize::try_from(u64::from_le_bytes(off)).map_err(|_| "chunk offset out of range")?;
        let head = self.bytes.get(off..off.saturating_add(8)).ok_or("chunk offset past the end of the file")?;
        let y = i32::from_le_bytes([head[0], head[1], head[2], head[3]]) as i64;
        let packed = i32::from_le_bytes([head[4], head[5], head[6], head[7]]);
        let packed = usize::try_from(packed).map_err(|_| "negative chunk size")?;
        let data = self.bytes.get(off + 8..(off + 8).saturating_add(packed)).ok_or("chunk past the end of the file")?;
        if y - self.y0 != (k * self.lines_per_chunk) as i64 {
            return Err(format!("chunk {k} starts at line {y}"));
        }
        if packed == expect {
            // Stored as is (OpenEXR keeps a chunk raw when it does not shrink).
            return Ok(Stored::Raw(data));
        }
        if !self.zip || packed > expect {
            return Err(format!("chunk {k}: {packed} bytes where {expect} are stored"));
        }
        let mut t = vec![0u8; expect];
        // libdeflate needs the exact output size, which EXR gives: a chunk
        // that inflates to more or fewer bytes is an error either way.
        let n = libdeflater::Decompressor::new()
            .zlib_decompress(data, &mut t)
            .map_err(|e| format!("chunk {k}: zlib data malformed ({e})"))?;
        if n != expect {
            return Err(format!("chunk {k}: inflated to {n} bytes, expected {expect}"));
        }
        undo_predictor(&mut t);
        Ok(Stored::Split(t))
    }
}

/// An EXR file of the kind [`ScanLines`] reads, opened for reading band by
/// band: `imgtool diff` compares two such files a band at a time, in
/// parallel, without holding either image in memory.
pub struct ExrLines<'a> {
    lines: ScanLines<'a>,
    names: Vec<String>,
    res: [i32; 2],
    metadata: ImageMetadata,
}

/// Opens an EXR file held in `bytes` for band-by-band reading; `Ok(None)`
/// when it is not a single-part scan-line file with no, ZIPS or ZIP
/// compression (read it whole with `image::read` then).
pub fn open_lines<'a>(bytes: &'a [u8], name: &str, reporter: &mut Reporter) -> Result<Option<ExrLines<'a>>, ImageError> {
    let Parsed { meta, res, names, .. } = parse_header(bytes, name)?;
    let lines = match ScanLines::new(bytes, &meta, name) {
        None => return Ok(None),
        Some(l) => l?,
    };
    let metadata = metadata(&meta.headers[0], res, reporter);
    Ok(Some(ExrLines { lines, names, res, metadata }))
}

impl ExrLines<'_> {
    /// Lines per band: a multiple of every chunk height read here.
    pub const BAND: usize = 16;

    pub fn resolution(&self) -> [i32; 2] {
        self.res
    }

    /// Channel names in file order.
    pub fn channel_names(&self) -> &[String] {
        &self.names
    }

    pub fn metadata(&self) -> &ImageMetadata {
        &self.metadata
    }

    pub fn band_count(&self) -> usize {
        self.lines.h.div_ceil(Self::BAND)
    }

    /// Band `b` (lines `16 b` up to the next 16 or the image's end) as
    /// float values, `channels.len()` per pixel: file channel `channels[c]`
    /// at position `c`; or, with `planar`, each line as one run of `w`
    /// values per channel, in the order of `channels`. `scratch` holds half
    /// data before conversion; both buffers are resized and may be reused
    /// across calls.
    pub fn read_band(
        &self,
        b: usize,
        channels: &[usize],
        planar: bool,
        scratch: &mut Vec<u16>,
        out: &mut Vec<f32>,
    ) -> Result<(), String> {
        use half::slice::{HalfBitsSliceExt, HalfFloatSliceExt};
        let l = &self.lines;
        if channels.iter().any(|&c| c >= l.nc) || b >= self.band_count() {
            return Err("band or channel out of range".into());
        }
        let y = b * Self::BAND;
        let n = Self::BAND.min(l.h - y);
        let row = l.w * channels.len();
        out.resize(n * row, 0.0);
        let lpc = l.lines_per_chunk;
        let chunks = y / lpc..(y + n).div_ceil(lpc);
        if l.half {
            scratch.resize(n * row, 0);
            for k in chunks {
                let at = (k * lpc - y) * row;
                let lines = lpc.min(l.h - k * lpc);
                l.chunk_into_layout::<2, u16>(k, channels, &mut scratch[at..at + lines * row], planar, u16::from_le_bytes)?;
            }
            scratch.reinterpret_cast::<f16>().convert_to_f32_slice(out);
        } else {
            for k in chunks {
                let at = (k * lpc - y) * row;
                let lines = lpc.min(l.h - k * lpc);
                l.chunk_into_layout::<4, f32>(k, channels, &mut out[at..at + lines * row], planar, f32::from_le_bytes)?;
            }
        }
        Ok(())
    }
}

/// A chunk's bytes: as the file stores them, or inflated in OpenEXR's ZIP
/// layout (even bytes of the stream in the first half, odd in the second).
enum Stored<'a> {
    Raw(&'a [u8]),
    Split(Vec<u8>),
}

/// Values from consecutive little-endian bytes into every `stride`-th
/// entry of `dst`.
#[inline]
fn gather_raw<const SIZE: usize, T>(src: &[u8], dst: &mut [T], stride: usize, make: impl Fn([u8; SIZE]) -> T) {
    for (v, d) in src.chunks_exact(SIZE).zip(dst.iter_mut().step_by(stride)) {
        *d = make(std::array::from_fn(|m| v[m]));
    }
}

/// [`gather_raw`] into consecutive entries (a loop the compiler vectorises).
fn gather_raw_contiguous<const SIZE: usize, T>(src: &[u8], dst: &mut [T], make: impl Fn([u8; SIZE]) -> T) {
    for (v, d) in src.chunks_exact(SIZE).zip(dst.iter_mut()) {
        *d = make(std::array::from_fn(|m| v[m]));
    }
}

/// [`gather_split`] into consecutive entries (a loop the compiler vectorises).
#[inline]
fn gather_split_contiguous<const SIZE: usize, T>(lo: &[u8], hi: &[u8], dst: &mut [T], make: impl Fn([u8; SIZE]) -> T) {
    let half = SIZE / 2;
    for ((l, h), d) in lo.chunks_exact(half).zip(hi.chunks_exact(half)).zip(dst.iter_mut()) {
        *d = make(std::array::from_fn(|m| if m % 2 == 0 { l[m / 2] } else { h[m / 2] }));
    }
}

/// Values whose even bytes are in `lo` and odd bytes in `hi` (OpenEXR's
/// ZIP split) into every `stride`-th entry of `dst`.
#[inline]
fn gather_split<const SIZE: usize, T>(
    lo: &[u8],
    hi: &[u8],
    dst: &mut [T],
    stride: usize,
    make: impl Fn([u8; SIZE]) -> T,
) {
    let half = SIZE / 2;
    for ((l, h), d) in lo.chunks_exact(half).zip(hi.chunks_exact(half)).zip(dst.iter_mut().step_by(stride)) {
        *d = make(std::array::from_fn(|m| if m % 2 == 0 { l[m / 2] } else { h[m / 2] }));
    }
}

/// Undoes OpenEXR's ZIP byte predictor in place: `t[i] += t[i-1] - 128`
/// running from the start, a prefix sum of `t[i] - 128` (mod 256) plus 128.
fn undo_predictor(t: &mut [u8]) {
    #[cfg(target_arch = "x86_64")]
    let done = simd_prefix::undo_predictor_sse2(t);
    #[cfg(not(target_arch = "x86_64"))]
    let done = 1.min(t.len());
    for i in done.max(1)..t.len() {
        t[i] = t[i - 1].wrapping_add(t[i]).wrapping_sub(128);
    }
}

#[cfg(target_arch = "x86_64")]
mod simd_prefix {
    use std::arch::x86_64::*;

    /// The predictor undone 16 bytes at a time with SSE2 (part of every
    /// x86-64 CPU): in-register prefix sums by shifted adds, then the
    /// running value of the previous block broadcast and added. Returns how
    /// many leading bytes are done; the caller finishes the tail.
    pub(super) fn undo_predictor_sse2(t: &mut [u8]) -> usize {
        let n = t.len() / 16 * 16;
        // SAFETY: SSE2 is always available on x86_64; every load and store
        // is an unaligned access of 16 bytes at `i < n <= t.len() - 15`.
        unsafe {
            let bias = _mm_set1_epi8(-128);
            // Running prefix sum of (t - 128), broadcast to every byte.
            let mut carry = _mm_setzero_si128();
            let mut i = 0;
            while i < n {
                let p = t.as_mut_ptr().add(i) as *mut __m128i;
                let mut v = _mm_sub_epi8(_mm_loadu_si128(p), bias);
                v = _mm_add_epi8(v, _mm_slli_si128(v, 1));
                v = _mm_add_epi8(v, _mm_slli_si128(v, 2));
                v = _mm_add_epi8(v, _mm_slli_si128(v, 4));
                v = _mm_add_epi8(v, _mm_slli_si128(v, 8));
                v = _mm_add_epi8(v, carry);
                // Byte 15 to all bytes: duplicate the high bytes into words,
                // broadcast word 7 over the high half, then dword 3 over all.
                let hi = _mm_unpackhi_epi8(v, v);
                carry = _mm_shuffle_epi32(_mm_shufflehi_epi16(hi, 0xFF), 0xFF);
                _mm_storeu_si128(p, _mm_add_epi8(v, bias));
                i += 16;
            }
        }
        // The first byte is stored as is: t[0] - 128 + 128.
        n
    }
}

/// Planar channels to interleaved pixels.
fn interleave<T: Copy + Default + Send + Sync>(planes: &[&[T]], w: usize, h: usize) -> Vec<T> {
    let nc = planes.len();
    let mut out = vec![T::default(); w * h * nc];
    if w == 0 || nc == 0 {
        return out;
    }
    out.par_chunks_mut(w * nc).enumerate().for_each(|(y, row)| {
        for (c, plane) in planes.iter().enumerate() {
            let src = &plane[y * w..(y + 1) * w];
            for (x, &v) in src.iter().enumerate() {
                row[x * nc + c] = v;
            }
        }
    });
    out
}

/// The deflate level for ZIP blocks, compressed with libdeflate (not
/// flate2, whose level 1 means different things by backend: with zlib-rs,
/// which another dependency switches on, it is a static-Huffman quick mode
/// that left 4K half files 37 % larger). OpenEXR's default is 4. Measured
/// with `examples/image_bench.rs` on 4096² RGB with 1 % noise, idle 2 cores:
/// half data 185 MB/s and 37 % of raw size (the `exr` crate's writer at
/// level 4: 24 MB/s for float). Float render output has noisy mantissas
/// that deflate barely shrinks at any level, so speed wins.
const ZIP_LEVEL: i32 = 1;
/// A ZIP block is kept compressed only when deflate saves at least
/// 1/`RAW_UNLESS_SAVED` of it (6.25 %); otherwise it is stored raw, which
/// every OpenEXR reader accepts. OpenEXR stores raw only blocks that do not
/// shrink at all. Noisy float renders save about 1 % (see [`ZIP_LEVEL`]),
/// and inflating them is most of the cost of reading them: `imgtool diff` of
/// two 4K float files took 0.88 s with such blocks compressed and 0.21 s
/// raw, for files 1–6 % larger. Half data and images with smooth regions compress
/// far better and are unaffected.
const RAW_UNLESS_SAVED: usize = 16;
/// Scan lines per ZIP block (OpenEXR's ZIP_COMPRESSION).
const ZIP_LINES: usize = 16;

/// Header attribute writer (OpenEXR file layout: name, type name, size,
/// value).
struct Header {
    bytes: Vec<u8>,
    long_names: bool,
}

impl Header {
    fn attr(&mut self, name: &str, kind: &str, value: &[u8]) -> Result<(), String> {
        for n in [name, kind] {
            if n.len() > 255 || n.as_bytes().contains(&0) || n.is_empty() {
                return Err(format!("attribute name \"{n}\" cannot be stored in EXR"));
            }
            self.long_names |= n.len() > 31;
        }
        let size = i32::try_from(value.len()).map_err(|_| format!("attribute \"{name}\" is too large"))?;
        self.bytes.extend_from_slice(name.as_bytes());
        self.bytes.push(0);
        self.bytes.extend_from_slice(kind.as_bytes());
        self.bytes.push(0);
        self.bytes.extend_from_slice(&size.to_le_bytes());
        self.bytes.extend_from_slice(value);
        Ok(())
    }
}

fn f32s(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn i32s(v: &[i32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

/// OpenEXR's ZIP preprocessing of one block: bytes split into even and odd
/// halves, then each byte replaced by its difference from the previous one
/// (plus 128), which makes float data far more compressible.
fn zip_predict(raw: &[u8]) -> Vec<u8> {
    let n = raw.len();
    let mut t = vec![0u8; n];
    let half = n.div_ceil(2);
    for (i, &b) in raw.iter().enumerate() {
        if i % 2 == 0 {
            t[i / 2] = b;
        } else {
            t[half + i / 2] = b;
        }
    }
    let mut prev = t.first().copied().unwrap_or(0);
    for v in t.iter_mut().skip(1) {
        let cur = *v;
        *v = (cur as i32 - prev as i32 + 128 + 256) as u8;
        prev = cur;
    }
    t
}

pub(super) fn write(
    image: &Image,
    md: &ImageMetadata,
    name: &str,
    reporter: &mut Reporter,
) -> Result<Vec<u8>, ImageError> {
    if image.format() == PixelFormat::U256 {
        let half = image.convert_to_format(PixelFormat::Half, image.encoding());
        return write(&half, md, name, reporter);
    }
    let err = |m: String| ImageError::format(name, format!("error writing EXR: {m}"));
    let (w, h) = (image.width(), image.height());
    let nc = image.n_channels();
    if nc == 0 {
        return Err(err("the image has no channels".into()));
    }
    // Channels sorted by name, as EXR requires; our order stays in memory.
    let mut order: Vec<usize> = (0..nc).collect();
    order.sort_by(|&a, &b| {
        image.channel_names()[a]
            .as_bytes()
            .cmp(image.channel_names()[b].as_bytes())
    });
    for pair in order.windows(2) {
        if image.channel_names()[pair[0]] == image.channel_names()[pair[1]] {
            return Err(err(format!(
                "two channels are called \"{}\"",
                image.channel_names()[pair[0]]
            )));
        }
    }
    let is_half = image.format() == PixelFormat::Half;
    let bytes_per = if is_half { 2 } else { 4 };

    // Header, attributes in name order (as OpenEXR writes them).
    let mut hd = Header {
        bytes: Vec::new(),
        long_names: false,
    };
    let mut attrs: std::collections::BTreeMap<String, (&'static str, Vec<u8>)> = std::collections::BTreeMap::new();
    let mut chlist = Vec::new();
    for &c in &order {
        let n = &image.channel_names()[c];
        if n.is_empty() || n.len() > 255 || n.as_bytes().contains(&0) {
            return Err(err(format!("channel name \"{n}\" cannot be stored in EXR")));
        }
        hd.long_names |= n.len() > 31;
        chlist.extend_from_slice(n.as_bytes());
        chlist.push(0);
        chlist.extend_from_slice(&(if is_half { 1i32 } else { 2i32 }).to_le_bytes());
        chlist.extend_from_slice(&[0, 0, 0, 0]); // pLinear, reserved
        chlist.extend_from_slice(&i32s(&[1, 1])); // x and y sampling
    }
    chlist.push(0);
    attrs.insert("channels".into(), ("chlist", chlist));
    attrs.insert("compression".into(), ("compression", vec![3])); // ZIP_COMPRESSION
    let origin = md.pixel_bounds.map(|b| b.min).unwrap_or([0, 0]);
    let (Some(x1), Some(y1)) = (origin[0].checked_add(w as i32 - 1), origin[1].checked_add(h as i32 - 1)) else {
        return Err(err("data window out of range".into()));
    };
    attrs.insert("dataWindow".into(), ("box2i", i32s(&[origin[0], origin[1], x1, y1])));
    let full = md.full_resolution.unwrap_or(image.resolution());
    attrs.insert(
        "displayWindow".into(),
        ("box2i", i32s(&[0, 0, full[0] - 1, full[1] - 1])),
    );
    attrs.insert("lineOrder".into(), ("lineOrder", vec![0])); // INCREASING_Y
    attrs.insert("pixelAspectRatio".into(), ("float", f32s(&[1.0])));
    attrs.insert("screenWindowCenter".into(), ("v2f", f32s(&[0.0, 0.0])));
    attrs.insert("screenWindowWidth".into(), ("float", f32s(&[1.0])));
    if let Some(t) = md.render_time_seconds {
        attrs.insert("renderTimeSeconds".into(), ("float", f32s(&[t])));
    }
    if let Some(m) = &md.camera_from_world {
        attrs.insert("worldToCamera".into(), ("m44f", f32s(&matrix_to_exr(m))));
    }
    if let Some(m) = &md.ndc_from_world {
        attrs.insert("worldToNDC".into(), ("m44f", f32s(&matrix_to_exr(m))));
    }
    if let Some(spp) = md.samples_per_pixel {
        attrs.insert("samplesPerPixel".into(), ("int", i32s(&[spp])));
    }
    if let Some(mse) = md.mse {
        attrs.insert("MSE".into(), ("float", f32s(&[mse])));
    }
    let cs = md.get_color_space();
    if cs != RgbColorSpace::srgb() {
        attrs.insert(
            "chromaticities".into(),
            (
                "chromaticities",
                f32s(&[cs.r[0], cs.r[1], cs.g[0], cs.g[1], cs.b[0], cs.b[1], cs.w[0], cs.w[1]]),
            ),
        );
    }
    let is_taken = |k: &str, attrs: &std::collections::BTreeMap<String, (&'static str, Vec<u8>)>| attrs.contains_key(k);
    for (key, value) in &md.strings {
        if is_taken(key, &attrs) || (is_reserved(key) && standard_text_field(key).is_none()) {
            reporter.warning(
                None,
                format!("{name}: \"{key}\" is a standard EXR attribute of another type; string not written"),
            );
            continue;
        }
        attrs.insert(key.clone(), ("string", value.as_bytes().to_vec()));
    }
    for (key, values) in &md.string_vectors {
        if is_taken(key, &attrs) || (is_reserved(key) && key != "multiView") {
            reporter.warning(
                None,
                format!("{name}: \"{key}\" is a standard EXR attribute of another type; string vector not written"),
            );
            continue;
        }
        let mut v = Vec::new();
        for s in values {
            let len = i32::try_from(s.len()).map_err(|_| err(format!("string in \"{key}\" is too long")))?;
            v.extend_from_slice(&len.to_le_bytes());
            v.extend_from_slice(s.as_bytes());
        }
        attrs.insert(key.clone(), ("stringvector", v));
    }
    for (k, (kind, v)) in &attrs {
        hd.attr(k, kind, v).map_err(err)?;
    }
    hd.bytes.push(0);

    // Blocks of 16 scan lines, compressed in parallel.
    let n_blocks = h.div_ceil(ZIP_LINES);
    let row = w * nc;
    let blocks: Vec<Vec<u8>> = (0..n_blocks)
        .into_par_iter()
        .map(|b| {
            let (y0, y1) = (b * ZIP_LINES, ((b + 1) * ZIP_LINES).min(h));
            let mut raw = Vec::with_capacity((y1 - y0) * row * bytes_per);
            for y in y0..y1 {
                for &c in &order {
                    if is_half {
                        let d = &image.f16_data()[y * row..(y + 1) * row];
                        raw.extend(d.iter().skip(c).step_by(nc).flat_map(|v| v.to_bits().to_le_bytes()));
                    } else {
                        let d = &image.f32_data()[y * row..(y + 1) * row];
                        raw.extend(d.iter().skip(c).step_by(nc).flat_map(|v| v.to_le_bytes()));
                    }
                }
            }
            let predicted = zip_predict(&raw);
            let mut z = libdeflater::Compressor::new(libdeflater::CompressionLvl::new(ZIP_LEVEL).unwrap_or_default());
            let mut packed = vec![0u8; z.zlib_compress_bound(predicted.len())];
            let packed = z.zlib_compress(&predicted, &mut packed).map(|n| {
                packed.truncate(n);
                packed
            });
            // A block that deflate shrinks by less than RAW_UNLESS_SAVED is
            // stored raw (readers recognise that by its size, as for
            // OpenEXR's own raw blocks, which it writes when a block does
            // not shrink at all).
            let data = match packed {
                Ok(p) if p.len() < raw.len() - raw.len() / RAW_UNLESS_SAVED => p,
                _ => raw,
            };
            let mut chunk = Vec::with_capacity(data.len() + 8);
            chunk.extend_from_slice(&(origin[1] + y0 as i32).to_le_bytes());
            chunk.extend_from_slice(&(data.len() as i32).to_le_bytes());
            chunk.extend_from_slice(&data);
            chunk
        })
        .collect();

    let version: u32 = 2 | if hd.long_names { 0x400 } else { 0 };
    let table_len = 8 * n_blocks;
    let total = 8 + hd.bytes.len() + table_len + blocks.iter().map(|b| b.len()).sum::<usize>();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(&[0x76, 0x2f, 0x31, 0x01]);
    out.extend_from_slice(&version.to_le_bytes());
    out.extend_from_slice(&hd.bytes);
    let mut offset = (out.len() + table_len) as u64;
    for b in &blocks {
        out.extend_from_slice(&offset.to_le_bytes());
        offset += b.len() as u64;
    }
    for b in &blocks {
        out.extend_from_slice(b);
    }
    Ok(out)
}

fn standard_text_field(name: &str) -> Option<()> {
    matches!(
        name,
        "name"
            | "renderingTransform"
            | "lookModTransform"
            | "owner"
            | "comments"
            | "capDate"
            | "wrapmodes"
            | "view"
            | "software"
    )
    .then_some(())
}

#[cfg(test)]
mod tests {
    use super::undo_predictor;

    /// The predictor's definition (OpenEXR `ImfZip.cpp`): each byte is the
    /// previous output plus the stored byte minus 128, mod 256.
    #[test]
    fn undo_predictor_follows_the_recurrence_at_every_length() {
        let mut state = 0x9e3779b9u32;
        for len in 0..200usize {
            let stored: Vec<u8> = (0..len)
                .map(|_| {
                    state = state.wrapping_mul(1664525).wrapping_add(1013904223);
                    (state >> 24) as u8
                })
                .collect();
            let mut want = stored.clone();
            for i in 1..len {
                want[i] = (want[i - 1] as i32 + stored[i] as i32 - 128).rem_euclid(256) as u8;
            }
            let mut got = stored.clone();
            undo_predictor(&mut got);
            assert_eq!(got, want, "length {len}");
        }
    }
}
