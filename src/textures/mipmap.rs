//! MIP maps (book §10.4.3; pbrt-v4 `util/mipmap.{h,cpp}`): an image
//! pyramid and its filtered lookups.
//!
//! - The pyramid is [`Image::generate_pyramid`] (pbrt-v4 `GeneratePyramid`:
//!   a resolution that is not a power of two is first resampled up to one,
//!   then levels are 2×2 box averages down to 1×1; levels keep the image's
//!   pixel format and encoding).
//! - Lookups: `point` (nearest texel of the level the footprint selects),
//!   `bilinear` (bilinear at that level), `trilinear` (between the two
//!   levels around it), `ewa` (the elliptically weighted average of Heckbert
//!   1989, with a Gaussian weight from pbrt-v4's 128-entry table, the ellipse
//!   clamped to `maxanisotropy`, blended between two levels). A footprint
//!   wider than the image returns the top (1×1) level.
//! - RGB lookups read channels 0..2 (one-channel images give grey). Float
//!   lookups, as pbrt-v4's `MIPMap::Texel<Float>`/`Bilerp<Float>`: point,
//!   EWA and top-level reads take channel 0, bilinear reads take the only
//!   channel, the average of three, or the alpha of four.
//!
//! `MIPMap::from_file` reads an image as pbrt-v4's `CreateFromFile` does:
//! RGBA keeps alpha only when some alpha differs from 1, other multi-channel
//! images need R, G and B. [`cached_from_file`] shares one map between all
//! textures naming the same file with the same filter, wrap mode and
//! encoding (pbrt-v4's `ImageTextureBase` texture cache), process-wide.
//!
//! `--disable-image-textures` keeps only the top level (every lookup is the
//! image's average), as pbrt-v4 does.

use std::collections::HashMap;
use std::fmt;
use std::ops::{Add, Div, Mul};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

use glam::{Vec2, Vec3};

use crate::color::{ColorEncoding, RgbColorSpace};
use crate::image::{remap_pixel_coords, Image, PixelFormat, WrapMode, WrapMode2D};

/// The lookup filter (pbrt-v4 `FilterFunction`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum FilterFunction {
    Point,
    Bilinear,
    Trilinear,
    Ewa,
}

impl FilterFunction {
    /// The names pbrt-v4's `ParseFilter` accepts: `point`, `bilinear`,
    /// `trilinear`, `ewa` or `EWA`.
    pub fn from_name(name: &str) -> Option<FilterFunction> {
        match name {
            "ewa" | "EWA" => Some(FilterFunction::Ewa),
            "trilinear" => Some(FilterFunction::Trilinear),
            "bilinear" => Some(FilterFunction::Bilinear),
            "point" => Some(FilterFunction::Point),
            _ => None,
        }
    }
}

/// Filter settings (pbrt-v4 `MIPMapFilterOptions`; its default filter is
/// EWA, the image textures' default is bilinear).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MIPMapFilterOptions {
    pub filter: FilterFunction,
    pub max_anisotropy: f32,
}

impl Default for MIPMapFilterOptions {
    fn default() -> Self {
        MIPMapFilterOptions { filter: FilterFunction::Ewa, max_anisotropy: 8.0 }
    }
}

/// The EWA weights `exp(−2r²) − exp(−2)` at `r² = i/127` (numbers from
/// pbrt-v4 `util/mipmap.cpp` `MIPFilterLUT`, which states that formula).
const EWA_LUT_SIZE: usize = 128;
#[allow(clippy::excessive_precision)]
const EWA_LUT: [f32; EWA_LUT_SIZE] = [
    0.864664733, 0.849040031, 0.83365953, 0.818519294, 0.80361563, 0.788944781, 0.774503231,
    0.760287285, 0.746293485, 0.732518315, 0.718958378, 0.705610275, 0.692470789, 0.679536581,
    0.666804492, 0.654271305, 0.641933978, 0.629789352, 0.617834508, 0.606066525, 0.594482362,
    0.583079159, 0.571854174, 0.560804546, 0.549927592, 0.539220572, 0.528680861, 0.518305838,
    0.50809288, 0.498039544, 0.488143265, 0.478401601, 0.468812168, 0.45937258, 0.450080454,
    0.440933526, 0.431929469, 0.423066139, 0.414341331, 0.405752778, 0.397298455, 0.388976216,
    0.380784035, 0.372719884, 0.364781618, 0.356967449, 0.34927541, 0.341703475, 0.334249914,
    0.32691282, 0.319690347, 0.312580705, 0.305582166, 0.298692942, 0.291911423, 0.285235822,
    0.278664529, 0.272195935, 0.265828371, 0.259560347, 0.253390193, 0.247316495, 0.241337672,
    0.235452279, 0.229658857, 0.223955944, 0.21834214, 0.212816045, 0.207376286, 0.202021524,
    0.196750447, 0.191561714, 0.186454013, 0.181426153, 0.176476851, 0.171604887, 0.166809067,
    0.162088141, 0.157441005, 0.152866468, 0.148363426, 0.143930718, 0.139567271, 0.135272011,
    0.131043866, 0.126881793, 0.122784719, 0.11875169, 0.114781633, 0.11087364, 0.107026696,
    0.103239879, 0.0995122194, 0.0958427936, 0.0922307223, 0.0886750817, 0.0851749927,
    0.0817295909, 0.0783380121, 0.0749994367, 0.0717130303, 0.0684779733, 0.0652934611,
    0.0621587038, 0.0590728968, 0.0560353249, 0.0530452281, 0.0501018465, 0.0472044498,
    0.0443523228, 0.0415447652, 0.0387810767, 0.0360605568, 0.0333825648, 0.0307464004,
    0.0281514227, 0.0255970061, 0.0230824798, 0.0206072628, 0.0181707144, 0.0157722086,
    0.013411209, 0.0110870898, 0.0087992847, 0.0065472275, 0.00433036685, 0.0021481365, 0.0,
];

/// The weight the EWA filter gives a texel at squared ellipse radius `r2`
/// (< 1).
#[inline]
pub fn ewa_weight(r2: f32) -> f32 {
    EWA_LUT[((r2 * EWA_LUT_SIZE as f32) as usize).min(EWA_LUT_SIZE - 1)]
}

/// Pixel coordinates are kept within ±2³⁰ before integer arithmetic, so that
/// absurd texture coordinates cannot overflow (at that size a float has no
/// sub-texel precision left anyway).
const COORD_LIMIT: f32 = (1u32 << 30) as f32;

#[inline]
fn to_pixel(v: f32) -> i32 {
    // NaN becomes 0.
    v.clamp(-COORD_LIMIT, COORD_LIMIT) as i32
}

/// Channel value `i` (an index into the pixel data) of `img`, linear.
#[inline]
fn raw(img: &Image, i: usize) -> f32 {
    match img.format() {
        PixelFormat::U256 => img.encoding().to_linear_u8(img.u8_data()[i]),
        PixelFormat::Half => img.f16_data()[i].to_f32(),
        PixelFormat::Float => img.f32_data()[i],
    }
}

/// The data index of pixel `p` after the wrap mode, or `None` for black.
#[inline]
fn texel_offset(img: &Image, p: [i32; 2], wrap: WrapMode2D) -> Option<usize> {
    let mut p = p;
    remap_pixel_coords(&mut p, img.resolution(), wrap).then(|| img.pixel_offset(p))
}

/// The four texels around `st` (pixel centres at half-integers) and their
/// bilinear weights, in pbrt-v4's order (0,0), (1,0), (0,1), (1,1).
#[inline]
fn bilerp_taps(img: &Image, st: Vec2, wrap: WrapMode2D) -> [(Option<usize>, f32); 4] {
    let res = img.resolution();
    let x = st.x * res[0] as f32 - 0.5;
    let y = st.y * res[1] as f32 - 0.5;
    let (xf, yf) = (x.floor(), y.floor());
    let (dx, dy) = (x - xf, y - yf);
    let (xi, yi) = (to_pixel(xf), to_pixel(yf));
    [
        (texel_offset(img, [xi, yi], wrap), (1.0 - dx) * (1.0 - dy)),
        (texel_offset(img, [xi + 1, yi], wrap), dx * (1.0 - dy)),
        (texel_offset(img, [xi, yi + 1], wrap), (1.0 - dx) * dy),
        (texel_offset(img, [xi + 1, yi + 1], wrap), dx * dy),
    ]
}

/// Bilinear interpolation of channel `c` from precomputed taps.
#[inline]
fn bilerp_channel(img: &Image, taps: &[(Option<usize>, f32); 4], c: usize) -> f32 {
    taps.iter()
        .map(|&(o, w)| w * o.map_or(0.0, |o| raw(img, o + c)))
        .fold(0.0, |a, b| a + b)
}

/// What a lookup returns: a float or an RGB triple (pbrt-v4's `Float` and
/// `RGB` instantiations of the `MIPMap` templates).
pub trait MipValue:
    Copy + Default + Add<Output = Self> + Mul<f32, Output = Self> + Div<f32, Output = Self>
{
    /// Texel `p` of `img` after the wrap mode.
    fn texel(img: &Image, p: [i32; 2], wrap: WrapMode2D) -> Self;
    /// Bilinear interpolation at `st` in [0,1]².
    fn bilerp(img: &Image, st: Vec2, wrap: WrapMode2D) -> Self;
}

impl MipValue for f32 {
    #[inline]
    fn texel(img: &Image, p: [i32; 2], wrap: WrapMode2D) -> f32 {
        if img.n_channels() == 0 {
            return 0.0;
        }
        texel_offset(img, p, wrap).map_or(0.0, |o| raw(img, o))
    }

    #[inline]
    fn bilerp(img: &Image, st: Vec2, wrap: WrapMode2D) -> f32 {
        let taps = bilerp_taps(img, st, wrap);
        match img.n_channels() {
            0 => 0.0,
            3 => (0..3).map(|c| bilerp_channel(img, &taps, c)).sum::<f32>() / 3.0,
            4 => bilerp_channel(img, &taps, 3),
            _ => bilerp_channel(img, &taps, 0),
        }
    }
}

impl MipValue for Vec3 {
    #[inline]
    fn texel(img: &Image, p: [i32; 2], wrap: WrapMode2D) -> Vec3 {
        let nc = img.n_channels();
        match (nc, texel_offset(img, p, wrap)) {
            (0, _) | (_, None) => Vec3::ZERO,
            (1 | 2, Some(o)) => Vec3::splat(raw(img, o)),
            (_, Some(o)) => Vec3::new(raw(img, o), raw(img, o + 1), raw(img, o + 2)),
        }
    }

    #[inline]
    fn bilerp(img: &Image, st: Vec2, wrap: WrapMode2D) -> Vec3 {
        let taps = bilerp_taps(img, st, wrap);
        match img.n_channels() {
            0 => Vec3::ZERO,
            1 | 2 => Vec3::splat(bilerp_channel(img, &taps, 0)),
            _ => Vec3::new(
                bilerp_channel(img, &taps, 0),
                bilerp_channel(img, &taps, 1),
                bilerp_channel(img, &taps, 2),
            ),
        }
    }
}

#[inline]
fn lerp<T: MipValue>(t: f32, a: T, b: T) -> T {
    a * (1.0 - t) + b * t
}

/// An image pyramid with its filter settings (pbrt-v4 `MIPMap`).
pub struct MIPMap {
    pyramid: Vec<Image>,
    color_space: &'static RgbColorSpace,
    wrap: WrapMode2D,
    options: MIPMapFilterOptions,
}

impl fmt::Debug for MIPMap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let res: Vec<[i32; 2]> = self.pyramid.iter().map(|l| l.resolution()).collect();
        f.debug_struct("MIPMap")
            .field("levels", &res)
            .field("channels", &self.pyramid.first().map(|l| l.channel_names().to_vec()))
            .field("color_space", &self.color_space.named_space())
            .field("wrap", &self.wrap)
            .field("options", &self.options)
            .finish()
    }
}

impl MIPMap {
    /// The pyramid of `image` (which must have pixels). `top_only` keeps
    /// just the 1×1 level (`--disable-image-textures`).
    pub fn new(
        image: Image,
        color_space: &'static RgbColorSpace,
        wrap: WrapMode,
        options: MIPMapFilterOptions,
        top_only: bool,
    ) -> Result<MIPMap, String> {
        let wrap = WrapMode2D::from(wrap);
        let mut pyramid = Image::generate_pyramid(image, wrap);
        if pyramid.is_empty() {
            return Err("image has no pixels or is too large for a MIP map".into());
        }
        if top_only {
            pyramid.drain(..pyramid.len() - 1);
        }
        Ok(MIPMap { pyramid, color_space, wrap, options })
    }

    /// Reads `path` (8-bit PNG values decoded with `encoding`) and builds
    /// its pyramid (pbrt-v4 `MIPMap::CreateFromFile`).
    pub fn from_file(
        path: &Path,
        options: MIPMapFilterOptions,
        wrap: WrapMode,
        encoding: ColorEncoding,
        top_only: bool,
    ) -> Result<MIPMap, String> {
        let read = crate::image::read_with_encoding(path, Some(encoding)).map_err(|e| e.to_string())?;
        let image = texture_channels(read.image, path)?;
        MIPMap::new(image, read.metadata.get_color_space(), wrap, options, top_only)
    }

    /// The number of levels.
    pub fn levels(&self) -> usize {
        self.pyramid.len()
    }

    /// Level `i` (0 is the full resolution).
    pub fn level(&self, i: usize) -> &Image {
        &self.pyramid[i]
    }

    /// The resolution of level `i`.
    pub fn level_resolution(&self, i: usize) -> [i32; 2] {
        self.pyramid[i].resolution()
    }

    /// The colour space of the image's RGB values.
    pub fn color_space(&self) -> &'static RgbColorSpace {
        self.color_space
    }

    /// The filter settings.
    pub fn options(&self) -> MIPMapFilterOptions {
        self.options
    }

    /// The wrap mode (the same on both axes).
    pub fn wrap_mode(&self) -> WrapMode {
        self.wrap.wrap[0]
    }

    /// Texel `p` of level `level`.
    #[inline]
    pub fn texel<T: MipValue>(&self, level: usize, p: [i32; 2]) -> T {
        T::texel(&self.pyramid[level], p, self.wrap)
    }

    /// Bilinear interpolation at `st` on level `level`.
    #[inline]
    pub fn bilerp<T: MipValue>(&self, level: usize, st: Vec2) -> T {
        T::bilerp(&self.pyramid[level], st, self.wrap)
    }

    #[inline]
    fn top<T: MipValue>(&self) -> T {
        self.texel(self.levels() - 1, [0, 0])
    }

    /// The filtered value at `st` for a footprint spanned by `dst0` and
    /// `dst1` (the texture-coordinate changes for one pixel step in x and
    /// y; pbrt-v4 `MIPMap::Filter`).
    pub fn filter<T: MipValue>(&self, st: Vec2, dst0: Vec2, dst1: Vec2) -> T {
        if self.options.filter == FilterFunction::Ewa {
            return self.filter_ewa(st, dst0, dst1);
        }
        // The level whose texel spacing matches the footprint's width.
        let width = 2.0 * dst0.x.abs().max(dst0.y.abs()).max(dst1.x.abs()).max(dst1.y.abs());
        let n_levels = self.levels() as f32;
        let level = n_levels - 1.0 + width.max(1e-8).log2();
        if level >= n_levels - 1.0 {
            return self.top();
        }
        let i_level = level.floor().max(0.0) as usize;
        match self.options.filter {
            FilterFunction::Point => {
                let res = self.level_resolution(i_level);
                let p = [
                    to_pixel((st.x * res[0] as f32 - 0.5).round()),
                    to_pixel((st.y * res[1] as f32 - 0.5).round()),
                ];
                self.texel(i_level, p)
            }
            FilterFunction::Bilinear => self.bilerp(i_level, st),
            _ if i_level == 0 => self.bilerp(0, st),
            _ => lerp(
                level - i_level as f32,
                self.bilerp(i_level, st),
                self.bilerp(i_level + 1, st),
            ),
        }
    }

    fn filter_ewa<T: MipValue>(&self, st: Vec2, mut dst0: Vec2, mut dst1: Vec2) -> T {
        // dst0 is the major axis.
        if dst0.length_squared() < dst1.length_squared() {
            std::mem::swap(&mut dst0, &mut dst1);
        }
        let longer = dst0.length();
        let mut shorter = dst1.length();
        // Widen the minor axis of a too-eccentric ellipse (bounds the work;
        // blurs instead of aliasing).
        if shorter * self.options.max_anisotropy < longer && shorter > 0.0 {
            let scale = longer / (shorter * self.options.max_anisotropy);
            dst1 *= scale;
            shorter *= scale;
        }
        if shorter == 0.0 {
            return self.bilerp(0, st);
        }
        let n_levels = self.levels() as f32;
        let lod = (n_levels - 1.0 + shorter.log2()).max(0.0);
        // Both levels at or past the top give the top texel; clamping keeps
        // the integer in range.
        let ilod = lod.floor().min(n_levels);
        lerp(
            lod - ilod,
            self.ewa(ilod as usize, st, dst0, dst1),
            self.ewa(ilod as usize + 1, st, dst0, dst1),
        )
    }

    /// The EWA sum on one level (pbrt-v4 `MIPMap::EWA`).
    fn ewa<T: MipValue>(&self, level: usize, st: Vec2, dst0: Vec2, dst1: Vec2) -> T {
        if level >= self.levels() {
            return self.top();
        }
        let res = self.level_resolution(level);
        let resf = Vec2::new(res[0] as f32, res[1] as f32);
        let st = st * resf - Vec2::splat(0.5);
        let (d0, d1) = (dst0 * resf, dst1 * resf);
        // The implicit ellipse A s² + B s t + C t² < 1 (plus one texel of
        // blur on each axis), scaled so that F = 1.
        let mut a = d0.y * d0.y + d1.y * d1.y + 1.0;
        let mut b = -2.0 * (d0.x * d0.y + d1.x * d1.y);
        let mut c = d0.x * d0.x + d1.x * d1.x + 1.0;
        let inv_f = 1.0 / (a * c - b * b * 0.25);
        a *= inv_f;
        b *= inv_f;
        c *= inv_f;
        // Its bounding box in texels, kept within a few image widths.
        let det = -b * b + 4.0 * a * c;
        let inv_det = 1.0 / det;
        let u_sqrt = (det * c).max(0.0).sqrt();
        let v_sqrt = (a * det).max(0.0).sqrt();
        let max_extent = 2.0 * resf.max_element() + 2.0;
        let du = (2.0 * inv_det * u_sqrt).min(max_extent);
        let dv = (2.0 * inv_det * v_sqrt).min(max_extent);
        let (s0, s1) = (to_pixel((st.x - du).ceil()), to_pixel((st.x + du).floor()));
        let (t0, t1) = (to_pixel((st.y - dv).ceil()), to_pixel((st.y + dv).floor()));
        let img = &self.pyramid[level];
        let mut sum = T::default();
        let mut sum_wts = 0.0f32;
        for it in t0..=t1 {
            let tt = it as f32 - st.y;
            for is in s0..=s1 {
                let ss = is as f32 - st.x;
                let r2 = a * ss * ss + b * ss * tt + c * tt * tt;
                if r2 < 1.0 {
                    let w = ewa_weight(r2);
                    sum = sum + T::texel(img, [is, it], self.wrap) * w;
                    sum_wts += w;
                }
            }
        }
        sum / sum_wts
    }
}

/// The channels an image texture uses (pbrt-v4 `CreateFromFile`): one
/// channel as is; otherwise R, G, B, plus A when some alpha is not 1.
fn texture_channels(image: Image, path: &Path) -> Result<Image, String> {
    if image.n_channels() == 1 {
        return Ok(image);
    }
    if let Ok(rgba) = image.get_channel_desc(&["R", "G", "B", "A"]) {
        let wrap = WrapMode::Clamp.into();
        let [w, h] = image.resolution();
        let all_one = (0..h).all(|y| (0..w).all(|x| image.get_channel([x, y], rgba.offset[3], wrap) == 1.0));
        if !all_one {
            return Ok(image.select_channels(&rgba));
        }
    }
    match image.get_channel_desc(&["R", "G", "B"]) {
        Ok(rgb) => Ok(image.select_channels(&rgb)),
        Err(_) => Err(format!("{}: image doesn't have R, G, and B channels", path.display())),
    }
}

/// What identifies a shared MIP map (pbrt-v4 `TexInfo`, plus
/// `--disable-image-textures`).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
struct TexInfo {
    filename: PathBuf,
    filter: FilterFunction,
    max_anisotropy_bits: u32,
    wrap: WrapMode,
    encoding: String,
    top_only: bool,
}

fn texture_cache() -> &'static Mutex<HashMap<TexInfo, Arc<MIPMap>>> {
    static CACHE: OnceLock<Mutex<HashMap<TexInfo, Arc<MIPMap>>>> = OnceLock::new();
    CACHE.get_or_init(|| Mutex::new(HashMap::new()))
}

/// The MIP map of `path` with these settings, read once per process and
/// shared by every texture that asks for the same (pbrt-v4's image texture
/// cache).
pub fn cached_from_file(
    path: &Path,
    options: MIPMapFilterOptions,
    wrap: WrapMode,
    encoding: ColorEncoding,
    top_only: bool,
) -> Result<Arc<MIPMap>, String> {
    let key = TexInfo {
        filename: path.to_path_buf(),
        filter: options.filter,
        max_anisotropy_bits: options.max_anisotropy.to_bits(),
        wrap,
        encoding: encoding.name(),
        top_only,
    };
    let lock = || texture_cache().lock().unwrap_or_else(|e| e.into_inner());
    if let Some(m) = lock().get(&key) {
        return Ok(m.clone());
    }
    // Read without holding the lock; a texture that raced us keeps its copy.
    let m = Arc::new(MIPMap::from_file(path, options, wrap, encoding, top_only)?);
    Ok(lock().entry(key).or_insert(m).clone())
}

/// Empties the image texture cache (pbrt-v4 `ImageTextureBase::ClearCache`).
pub fn clear_texture_cache() {
    texture_cache().lock().unwrap_or_else(|e| e.into_inner()).clear();
}
