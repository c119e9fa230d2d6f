//! Images (pbrt-v4 `util/image.h`, book §B.5 and spec §4): the `Image` type
//! the renderer writes through and every tool reads, its metadata, and file
//! I/O.
//!
//! - this file: the core type: pixel formats (8-bit with a colour encoding,
//!   half, float), named channels, channel selection, per-pixel access with
//!   wrap modes, and the metadata pbrt-v4 keeps beside an image;
//! - `ops.rs`: whole-image operations (crop, flips, resampling, pyramids,
//!   statistics, error metrics, filters, format conversion);
//! - `io/`: reading and writing each file format.
//!
//! Layering: uses `util` and `color` only.

use std::collections::BTreeMap;

use half::f16;

use crate::color::{ColorEncoding, RgbColorSpace};
use crate::util::bounds::Bounds2i;
use crate::util::transform::Matrix4;

pub mod colormap;
pub mod flip;
pub mod io;
pub mod ops;
pub mod sky;

pub use io::{read, read_with_encoding, write, ImageAndMetadata, ImageError};

/// How pixel values are stored (pbrt-v4 `PixelFormat`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PixelFormat {
    /// 8 bits per channel, decoded through the image's [`ColorEncoding`].
    U256,
    /// IEEE half float, linear.
    Half,
    /// 32-bit float, linear.
    Float,
}

impl PixelFormat {
    /// The name `imgtool info` prints (pbrt-v4 `ToString(PixelFormat)`).
    pub fn name(self) -> &'static str {
        match self {
            PixelFormat::U256 => "U256",
            PixelFormat::Half => "Half",
            PixelFormat::Float => "Float",
        }
    }
    pub fn is_8bit(self) -> bool {
        self == PixelFormat::U256
    }
    pub fn is_16bit(self) -> bool {
        self == PixelFormat::Half
    }
    pub fn is_32bit(self) -> bool {
        self == PixelFormat::Float
    }
    /// Bytes per channel value.
    pub fn texel_bytes(self) -> usize {
        match self {
            PixelFormat::U256 => 1,
            PixelFormat::Half => 2,
            PixelFormat::Float => 4,
        }
    }
}

impl std::fmt::Display for PixelFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// What a lookup outside the image returns (pbrt-v4 `WrapMode`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum WrapMode {
    Black,
    Clamp,
    Repeat,
    /// The equal-area octahedral sphere map: coordinates past an edge fold
    /// back mirrored, as pbrt-v4 does for its environment maps.
    OctahedralSphere,
}

impl WrapMode {
    /// Parses the names pbrt-v4 accepts (`black`, `clamp`, `repeat`,
    /// `octahedralsphere`); pbrt-v4 `ParseWrapMode`.
    pub fn from_name(name: &str) -> Option<WrapMode> {
        match name {
            "black" => Some(WrapMode::Black),
            "clamp" => Some(WrapMode::Clamp),
            "repeat" => Some(WrapMode::Repeat),
            "octahedralsphere" => Some(WrapMode::OctahedralSphere),
            _ => None,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            WrapMode::Black => "black",
            WrapMode::Clamp => "clamp",
            WrapMode::Repeat => "repeat",
            WrapMode::OctahedralSphere => "octahedralsphere",
        }
    }
}

/// A wrap mode per axis (pbrt-v4 `WrapMode2D`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct WrapMode2D {
    pub wrap: [WrapMode; 2],
}

impl From<WrapMode> for WrapMode2D {
    fn from(w: WrapMode) -> WrapMode2D {
        WrapMode2D { wrap: [w, w] }
    }
}

/// Maps pixel coordinates `p` into `[0, res)` by the wrap mode; `false` when
/// the lookup should return black (pbrt-v4 `RemapPixelCoords`). The
/// octahedral mode needs both axes in that mode and a square image.
pub fn remap_pixel_coords(p: &mut [i32; 2], res: [i32; 2], wrap: WrapMode2D) -> bool {
    if res[0] <= 0 || res[1] <= 0 {
        return false;
    }
    if wrap.wrap[0] == WrapMode::OctahedralSphere {
        // Off one edge: mirror across the centre line of that edge and wrap
        // to the other side, which is where the octahedral parameterisation
        // continues on the sphere.
        if p[0] < 0 {
            p[0] = -p[0];
            p[1] = res[1] - 1 - p[1];
        } else if p[0] >= res[0] {
            p[0] = 2 * res[0] - 1 - p[0];
            p[1] = res[1] - 1 - p[1];
        }
        if p[1] < 0 {
            p[0] = res[0] - 1 - p[0];
            p[1] = -p[1];
        } else if p[1] >= res[1] {
            p[0] = res[0] - 1 - p[0];
            p[1] = 2 * res[1] - 1 - p[1];
        }
        // Far outside (more than one image away) there is no fold; clamp.
        p[0] = p[0].clamp(0, res[0] - 1);
        p[1] = p[1].clamp(0, res[1] - 1);
        return true;
    }
    for c in 0..2 {
        if p[c] >= 0 && p[c] < res[c] {
            continue;
        }
        match wrap.wrap[c] {
            WrapMode::Repeat => p[c] = p[c].rem_euclid(res[c]),
            WrapMode::Clamp => p[c] = p[c].clamp(0, res[c] - 1),
            WrapMode::Black => return false,
            WrapMode::OctahedralSphere => p[c] = p[c].clamp(0, res[c] - 1),
        }
    }
    true
}

/// The metadata pbrt-v4 keeps with an image (pbrt-v4 `ImageMetadata`, spec
/// §4.1); every field is optional. In EXR files they are the attributes
/// `renderTimeSeconds`, `worldToCamera`, `worldToNDC`, `samplesPerPixel`,
/// `MSE`, `chromaticities`, the data window (pixel bounds) and the display
/// window (full resolution), plus every string and string-vector attribute.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ImageMetadata {
    pub render_time_seconds: Option<f32>,
    pub camera_from_world: Option<Matrix4>,
    pub ndc_from_world: Option<Matrix4>,
    /// Where this image lies in the full image, half-open (a crop render).
    pub pixel_bounds: Option<Bounds2i>,
    pub full_resolution: Option<[i32; 2]>,
    pub samples_per_pixel: Option<i32>,
    pub mse: Option<f32>,
    pub color_space: Option<&'static RgbColorSpace>,
    pub strings: BTreeMap<String, String>,
    pub string_vectors: BTreeMap<String, Vec<String>>,
}

impl ImageMetadata {
    /// The colour space, sRGB when none is recorded (pbrt-v4
    /// `ImageMetadata::GetColorSpace`).
    pub fn get_color_space(&self) -> &'static RgbColorSpace {
        self.color_space.unwrap_or_else(RgbColorSpace::srgb)
    }
}

/// A selection of channels by offset (pbrt-v4 `ImageChannelDesc`).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ImageChannelDesc {
    pub offset: Vec<usize>,
}

impl ImageChannelDesc {
    pub fn len(&self) -> usize {
        self.offset.len()
    }
    pub fn is_empty(&self) -> bool {
        self.offset.is_empty()
    }
    /// Selects every channel in order.
    pub fn is_identity(&self) -> bool {
        self.offset.iter().enumerate().all(|(i, &o)| i == o)
    }
}

/// The values of some channels of one pixel (pbrt-v4 `ImageChannelValues`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ImageChannelValues(pub Vec<f32>);

impl ImageChannelValues {
    pub fn new(n: usize, v: f32) -> ImageChannelValues {
        ImageChannelValues(vec![v; n])
    }
    pub fn len(&self) -> usize {
        self.0.len()
    }
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
    /// The largest value (NaN-ignoring, as `std::max` over the values);
    /// 0 for no values.
    pub fn max_value(&self) -> f32 {
        let mut it = self.0.iter().copied();
        let first = it.next().unwrap_or(0.0);
        it.fold(first, |m, v| if v > m { v } else { m })
    }
    /// The mean of the values; 0 for no values.
    pub fn average(&self) -> f32 {
        if self.0.is_empty() {
            return 0.0;
        }
        self.0.iter().sum::<f32>() / self.0.len() as f32
    }
}

impl std::ops::Index<usize> for ImageChannelValues {
    type Output = f32;
    fn index(&self, i: usize) -> &f32 {
        &self.0[i]
    }
}

impl std::ops::IndexMut<usize> for ImageChannelValues {
    fn index_mut(&mut self, i: usize) -> &mut f32 {
        &mut self.0[i]
    }
}

/// A requested channel the image does not have, or a bad pixel buffer.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ChannelError {
    #[error("{0}: image does not have a channel with this name")]
    Missing(String),
}

/// An image: `resolution[0] × resolution[1]` pixels of `channel_names.len()`
/// interleaved channels, row by row from the top, in one pixel format.
/// Exactly one of the three buffers is in use.
#[derive(Clone, Debug, PartialEq)]
pub struct Image {
    format: PixelFormat,
    resolution: [i32; 2],
    channel_names: Vec<String>,
    encoding: ColorEncoding,
    p8: Vec<u8>,
    p16: Vec<f16>,
    p32: Vec<f32>,
}

impl Default for Image {
    fn default() -> Image {
        Image {
            format: PixelFormat::U256,
            resolution: [0, 0],
            channel_names: Vec::new(),
            encoding: ColorEncoding::Linear,
            p8: Vec::new(),
            p16: Vec::new(),
            p32: Vec::new(),
        }
    }
}

fn pixel_count(res: [i32; 2]) -> usize {
    res[0].max(0) as usize * res[1].max(0) as usize
}

fn names(channels: &[&str]) -> Vec<String> {
    channels.iter().map(|s| s.to_string()).collect()
}

impl Image {
    /// A zero-filled image. `encoding` is what 8-bit values mean (ignored,
    /// and recorded as linear, for half and float images).
    pub fn new(
        format: PixelFormat,
        resolution: [i32; 2],
        channels: &[&str],
        encoding: ColorEncoding,
    ) -> Image {
        let n = pixel_count(resolution) * channels.len();
        let mut im = Image {
            format,
            resolution,
            channel_names: names(channels),
            encoding: if format.is_8bit() { encoding } else { ColorEncoding::Linear },
            ..Image::default()
        };
        match format {
            PixelFormat::U256 => im.p8 = vec![0; n],
            PixelFormat::Half => im.p16 = vec![f16::ZERO; n],
            PixelFormat::Float => im.p32 = vec![0.0; n],
        }
        im
    }

    /// Wraps 8-bit pixel data; `None` if its length is not
    /// `width·height·channels`.
    pub fn from_u8(
        data: Vec<u8>,
        resolution: [i32; 2],
        channels: &[&str],
        encoding: ColorEncoding,
    ) -> Option<Image> {
        (data.len() == pixel_count(resolution) * channels.len()).then(|| Image {
            format: PixelFormat::U256,
            resolution,
            channel_names: names(channels),
            encoding,
            p8: data,
            ..Image::default()
        })
    }

    /// Wraps half-float pixel data; `None` on a length mismatch.
    pub fn from_f16(data: Vec<f16>, resolution: [i32; 2], channels: &[&str]) -> Option<Image> {
        (data.len() == pixel_count(resolution) * channels.len()).then(|| Image {
            format: PixelFormat::Half,
            resolution,
            channel_names: names(channels),
            p16: data,
            ..Image::default()
        })
    }

    /// Wraps float pixel data; `None` on a length mismatch.
    pub fn from_f32(data: Vec<f32>, resolution: [i32; 2], channels: &[&str]) -> Option<Image> {
        (data.len() == pixel_count(resolution) * channels.len()).then(|| Image {
            format: PixelFormat::Float,
            resolution,
            channel_names: names(channels),
            p32: data,
            ..Image::default()
        })
    }

    pub fn format(&self) -> PixelFormat {
        self.format
    }
    pub fn resolution(&self) -> [i32; 2] {
        self.resolution
    }
    pub fn width(&self) -> usize {
        self.resolution[0].max(0) as usize
    }
    pub fn height(&self) -> usize {
        self.resolution[1].max(0) as usize
    }
    pub fn n_channels(&self) -> usize {
        self.channel_names.len()
    }
    pub fn channel_names(&self) -> &[String] {
        &self.channel_names
    }
    pub fn encoding(&self) -> ColorEncoding {
        self.encoding
    }
    /// True for an image with at least one pixel (pbrt-v4 `operator bool`).
    pub fn is_valid(&self) -> bool {
        self.resolution[0] > 0 && self.resolution[1] > 0
    }
    /// Bytes of pixel storage.
    pub fn bytes_used(&self) -> usize {
        self.p8.len() + 2 * self.p16.len() + 4 * self.p32.len()
    }

    /// The raw 8-bit values (empty unless the format is U256).
    pub fn u8_data(&self) -> &[u8] {
        &self.p8
    }
    pub fn u8_data_mut(&mut self) -> &mut [u8] {
        &mut self.p8
    }
    /// The raw half values (empty unless the format is Half).
    pub fn f16_data(&self) -> &[f16] {
        &self.p16
    }
    pub fn f16_data_mut(&mut self) -> &mut [f16] {
        &mut self.p16
    }
    /// The raw float values (empty unless the format is Float).
    pub fn f32_data(&self) -> &[f32] {
        &self.p32
    }
    pub fn f32_data_mut(&mut self) -> &mut [f32] {
        &mut self.p32
    }

    /// Renames the channels (same count); `false` if the count differs.
    pub fn set_channel_names(&mut self, channels: &[&str]) -> bool {
        if channels.len() != self.channel_names.len() {
            return false;
        }
        self.channel_names = names(channels);
        true
    }

    /// Index of the first value of pixel `p`, which must be inside.
    #[inline]
    pub fn pixel_offset(&self, p: [i32; 2]) -> usize {
        self.n_channels() * (p[1] as usize * self.resolution[0] as usize + p[0] as usize)
    }

    /// Channel `c` of pixel `p`, linear, after the wrap mode (0 outside with
    /// `Black`, or for a channel index out of range).
    #[inline]
    pub fn get_channel(&self, p: [i32; 2], c: usize, wrap: WrapMode2D) -> f32 {
        let mut p = p;
        if c >= self.n_channels() || !remap_pixel_coords(&mut p, self.resolution, wrap) {
            return 0.0;
        }
        let i = self.pixel_offset(p) + c;
        match self.format {
            PixelFormat::U256 => self.encoding.to_linear_u8(self.p8[i]),
            PixelFormat::Half => self.p16[i].to_f32(),
            PixelFormat::Float => self.p32[i],
        }
    }

    /// [`get_channel`](Self::get_channel) with clamping at the edges.
    #[inline]
    pub fn get_channel_clamp(&self, p: [i32; 2], c: usize) -> f32 {
        self.get_channel(p, c, WrapMode::Clamp.into())
    }

    /// Bilinear interpolation of channel `c` at `p` in [0,1]², pixel centres
    /// at half-integers (pbrt-v4 `BilerpChannel`).
    pub fn bilerp_channel(&self, p: [f32; 2], c: usize, wrap: WrapMode2D) -> f32 {
        let x = p[0] * self.resolution[0] as f32 - 0.5;
        let y = p[1] * self.resolution[1] as f32 - 0.5;
        let (xf, yf) = (x.floor(), y.floor());
        let (xi, yi) = (xf as i32, yf as i32);
        let (dx, dy) = (x - xf, y - yf);
        let v00 = self.get_channel([xi, yi], c, wrap);
        let v10 = self.get_channel([xi + 1, yi], c, wrap);
        let v01 = self.get_channel([xi, yi + 1], c, wrap);
        let v11 = self.get_channel([xi + 1, yi + 1], c, wrap);
        (1.0 - dx) * (1.0 - dy) * v00 + dx * (1.0 - dy) * v10 + (1.0 - dx) * dy * v01 + dx * dy * v11
    }

    /// Sets channel `c` of pixel `p` (inside the image) from a linear value;
    /// 8-bit images encode it, NaN is stored as 0 (pbrt-v4 `SetChannel`).
    #[inline]
    pub fn set_channel(&mut self, p: [i32; 2], c: usize, value: f32) {
        let value = if value.is_nan() { 0.0 } else { value };
        let i = self.pixel_offset(p) + c;
        match self.format {
            PixelFormat::U256 => self.p8[i] = self.encoding.from_linear_u8(value),
            PixelFormat::Half => self.p16[i] = f16::from_f32(value),
            PixelFormat::Float => self.p32[i] = value,
        }
    }

    /// All channels of pixel `p`.
    pub fn get_channels(&self, p: [i32; 2], wrap: WrapMode2D) -> ImageChannelValues {
        ImageChannelValues((0..self.n_channels()).map(|c| self.get_channel(p, c, wrap)).collect())
    }

    /// The selected channels of pixel `p`.
    pub fn get_channels_desc(
        &self,
        p: [i32; 2],
        desc: &ImageChannelDesc,
        wrap: WrapMode2D,
    ) -> ImageChannelValues {
        ImageChannelValues(desc.offset.iter().map(|&c| self.get_channel(p, c, wrap)).collect())
    }

    /// Sets all channels of pixel `p` from `values` (extra values ignored).
    pub fn set_channels(&mut self, p: [i32; 2], values: &[f32]) {
        for (c, &v) in values.iter().enumerate().take(self.n_channels()) {
            self.set_channel(p, c, v);
        }
    }

    /// Sets the selected channels of pixel `p`.
    pub fn set_channels_desc(&mut self, p: [i32; 2], desc: &ImageChannelDesc, values: &[f32]) {
        for (&c, &v) in desc.offset.iter().zip(values) {
            self.set_channel(p, c, v);
        }
    }

    /// The channels called `requested`, in that order (pbrt-v4
    /// `GetChannelDesc`); the error names the first one missing.
    pub fn get_channel_desc(&self, requested: &[&str]) -> Result<ImageChannelDesc, ChannelError> {
        let mut offset = Vec::with_capacity(requested.len());
        for r in requested {
            match self.channel_names.iter().position(|n| n == r) {
                Some(i) => offset.push(i),
                None => return Err(ChannelError::Missing(r.to_string())),
            }
        }
        Ok(ImageChannelDesc { offset })
    }

    /// Every channel, in order.
    pub fn all_channels_desc(&self) -> ImageChannelDesc {
        ImageChannelDesc { offset: (0..self.n_channels()).collect() }
    }

    /// The names of the selected channels.
    pub fn channel_names_desc(&self, desc: &ImageChannelDesc) -> Vec<String> {
        desc.offset.iter().filter_map(|&i| self.channel_names.get(i).cloned()).collect()
    }
}
