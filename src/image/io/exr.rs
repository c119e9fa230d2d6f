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
//! a block that does not shrink is stored raw, as OpenEXR does), the display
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
    exr::meta::header::standard_names::ALL
        .iter()
        .any(|n| *n == name.as_bytes())
}

fn exr_error(name: &str, e: exr::error::Error) -> ImageError {
    ImageError::format(name, format!("unable to read EXR image: {e}"))
}

pub(super) fn read(bytes: &[u8], name: &str, reporter: &mut Reporter) -> Result<ImageAndMetadata, ImageError> {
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
                    return Err(ImageError::format(
                        name,
                        "images with multiple channel types are not supported",
                    ));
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
        return Err(ImageError::format(
            name,
            format!("image resolution {w} x {h} is too large"),
        ));
    }

    let res = [w as i32, h as i32];
    let names: Vec<String> = header.channels.list.iter().map(|c| string(&c.name)).collect();
    let name_refs: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
    let out = match read_scanlines_fast(bytes, &meta, name) {
        Some(Ok(pixels)) => pixels.into_image(res, &name_refs),
        Some(Err(e)) => return Err(e),
        None => read_pixels_with_crate(bytes, name, sample_type)?.into_image(res, &name_refs),
    };
    let Some(out) = out else {
        return Err(ImageError::format(name, "pixel data does not match the resolution"));
    };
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
        md.string_vectors
            .insert("multiView".to_string(), v.iter().map(string).collect());
    }
    md.camera_from_world = la.world_to_camera.as_ref().map(matrix_from_exr);
    md.ndc_from_world = la.world_to_normalized_device.as_ref().map(matrix_from_exr);
    let pos = la.layer_position;
    md.pixel_bounds = Some(Bounds2i::new(
        [pos.0, pos.1],
        [pos.0.saturating_add(res[0]), pos.1.saturating_add(res[1])],
    ));
    let dw = ia.display_window.size;
    md.full_resolution = Some([
        i32::try_from(dw.0).unwrap_or(i32::MAX),
        i32::try_from(dw.1).unwrap_or(i32::MAX),
    ]);
    if let Some(c) = &ia.chromaticities {
        let xy = |v: Vec2<f32>| [v.0, v.1];
        md.color_space = Some(
            match RgbColorSpace::lookup(xy(c.red), xy(c.green), xy(c.blue), xy(c.white)) {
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
            },
        );
    }
    Ok(ImageAndMetadata {
        image: out,
        metadata: md,
    })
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

/// The common case read directly (pbrt-v4's own output and most renders):
/// one part, scan lines, no / ZIPS / ZIP compression, one sample type. Each
/// chunk is inflated and unpredicted on its own thread and written straight
/// into the interleaved buffer, without the planar copy the general path
/// makes. `None` for anything else, which then goes to the `exr` crate; a
/// file that claims the common case but is inconsistent is an error.
fn read_scanlines_fast(bytes: &[u8], meta: &exr::meta::MetaData, name: &str) -> Option<Result<Pixels, ImageError>> {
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
    // value) up to an empty name; then the offset table, one u64 per chunk.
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
    let y0 = header.own_attributes.layer_position.1 as i64;
    let job = Chunks { bytes, table, y0, w, nc, lines_per_chunk, zip: header.compression != Compression::Uncompressed };
    // Anything inconsistent sends the file to the general reader, whose
    // error message then describes it.
    match sample_type {
        SampleType::F16 => {
            let v = job.decode(h, |b| u16::from_le_bytes([b[0], b[1]])).ok()?;
            Some(Ok(Pixels::Half(v.into_iter().map(f16::from_bits).collect())))
        }
        _ => {
            let v = job.decode(h, |b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])).ok()?;
            Some(Ok(Pixels::Float(v)))
        }
    }
}

/// The scan-line chunks of a single-part file and how to lay them out.
struct Chunks<'a> {
    bytes: &'a [u8],
    /// The offset table, one little-endian u64 per chunk.
    table: &'a [u8],
    /// The data window's first line.
    y0: i64,
    w: usize,
    nc: usize,
    lines_per_chunk: usize,
    zip: bool,
}

impl Chunks<'_> {
    /// All `h` lines, interleaved, each value read from its little-endian
    /// bytes by `read`; one rayon task per chunk.
    fn decode<T: Copy + Default + Send>(&self, h: usize, read: impl Fn(&[u8]) -> T + Sync) -> Result<Vec<T>, String> {
        use rayon::prelude::*;
        let size = std::mem::size_of::<T>();
        let row = self.w * self.nc;
        let line_bytes = row * size;
        let mut out = vec![T::default(); h * row];
        out.par_chunks_mut(self.lines_per_chunk * row).enumerate().try_for_each(|(k, band)| {
            let planar = self.chunk_bytes(k, band.len() * size)?;
            // Planar per line (channel after channel, w samples each) to
            // interleaved.
            for (dst, src) in band.chunks_exact_mut(row).zip(planar.chunks_exact(line_bytes)) {
                for (c, plane) in src.chunks_exact(self.w * size).enumerate() {
                    for (px, v) in dst.chunks_exact_mut(self.nc).zip(plane.chunks_exact(size)) {
                        px[c] = read(v);
                    }
                }
            }
            Ok::<(), String>(())
        })?;
        Ok(out)
    }

    /// Chunk `k`'s uncompressed bytes (`expect` of them), checked to hold
    /// the lines that band `k` of the image needs.
    fn chunk_bytes(&self, k: usize, expect: usize) -> Result<std::borrow::Cow<'_, [u8]>, String> {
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
            return Ok(std::borrow::Cow::Borrowed(data));
        }
        if !self.zip || packed > expect {
            return Err(format!("chunk {k}: {packed} bytes where {expect} are stored"));
        }
        let options = zune_inflate::DeflateOptions::default().set_limit(expect).set_size_hint(expect);
        let v = zune_inflate::DeflateDecoder::new_with_options(data, options)
            .decode_zlib()
            .map_err(|_| format!("chunk {k}: zlib data malformed"))?;
        if v.len() != expect {
            return Err(format!("chunk {k}: inflated to {} bytes, expected {expect}", v.len()));
        }
        // Undo OpenEXR's ZIP preprocessing: the byte predictor, then the
        // split into even bytes (first half) and odd bytes (second half).
        let mut t = v;
        for i in 1..t.len() {
            t[i] = t[i - 1].wrapping_add(t[i]).wrapping_sub(128);
        }
        let half = t.len().div_ceil(2);
        let (even, odd) = t.split_at(half);
        let mut u = vec![0u8; t.len()];
        // Pairs first (a loop the compiler vectorises), then the odd tail.
        let pairs = odd.len();
        for ((p, &e), &o) in u.chunks_exact_mut(2).zip(even).zip(odd) {
            p[0] = e;
            p[1] = o;
        }
        if half > pairs {
            u[2 * pairs] = even[pairs];
        }
        Ok(std::borrow::Cow::Owned(u))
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

/// The deflate level for ZIP blocks. OpenEXR's default is 4. Measured with
/// `examples/image_bench.rs` (1024² noisy float RGB, 2 cores): the `exr`
/// crate's writer at level 4 gave 24 MB/s and a file of 94 % of the raw
/// size; this writer at level 1 gives 58 MB/s and 99 % (half data: 2.5 MB
/// either way). Float render output has noisy mantissas that deflate barely
/// shrinks at any level, so speed wins.
const ZIP_LEVEL: u32 = 1;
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
    use std::io::Write as _;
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
            let mut z =
                flate2::write::ZlibEncoder::new(Vec::with_capacity(raw.len() / 2), flate2::Compression::new(ZIP_LEVEL));
            let packed = z.write_all(&zip_predict(&raw)).and_then(|_| z.finish());
            // A block that does not shrink is stored raw, as OpenEXR does
            // (readers recognise it by its size).
            let data = match packed {
                Ok(p) if p.len() < raw.len() => p,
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
