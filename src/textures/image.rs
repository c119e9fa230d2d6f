//! The `imagemap` texture (book §10.4; pbrt-v4 `FloatImageTexture`,
//! `SpectrumImageTexture`, `ImageTextureBase`): an image file looked up
//! through a [`MIPMap`] over (s, t) of the 2D mapping, t flipped (texture
//! t = 0 is the image's bottom row).
//!
//! | name | type | default | meaning |
//! |---|---|---|---|
//! | `filename` | string | (required) | the image, resolved against the scene's folder |
//! | `filter` | string | `bilinear` | `point`, `bilinear`, `trilinear`, `ewa`/`EWA` (unknown: an error, and EWA) |
//! | `maxanisotropy` | float | 8 | EWA's largest axis ratio |
//! | `wrap` | string | `repeat` | `repeat`, `black`, `clamp`, `octahedralsphere` (unknown is fatal) |
//! | `scale` | float | 1 | multiplies the values |
//! | `invert` | bool | false | `1 − value` (after `scale`), clamped at 0 |
//! | `encoding` | string | `sRGB` for `.png`, else `linear` | how 8-bit PNG values decode: `linear`, `sRGB`, `gamma <g>` (other 8-bit formats are sRGB, as pbrt-v4 reads them) |
//! | mapping parameters | | | see `mapping.rs` |
//!
//! Spectrum textures turn the filtered RGB (in the image's colour space,
//! sRGB unless the file says otherwise) into a spectrum through that space's
//! RGB-to-spectrum table: albedo (RGB clamped to [0, 1]), unbounded, or
//! illuminant (times the space's illuminant), as pbrt-v4's
//! `SpectrumImageTexture::Evaluate`; a one-channel image is grey RGB.
//!
//! Deviation from pbrt-v4: after flipping t, the footprint's t derivatives
//! are negated too (pbrt-v4 keeps their sign, which mirrors EWA ellipses
//! that are not axis-aligned).

use std::path::PathBuf;
use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::create::TextureParams;
use super::mapping::TextureMapping2D;
use super::mipmap::{cached_from_file, FilterFunction, MIPMap, MIPMapFilterOptions};
use super::{FloatTexture, SpectrumTexture, TextureEvalContext};
use crate::color::rgb2spec::RgbToSpectrumTable;
use crate::color::{ColorEncoding, RgbColorSpace};
use crate::image::io::has_extension;
use crate::image::WrapMode;
use crate::scene::paramdict::SpectrumType;
use crate::scene::{Result, SceneError};
use crate::spectrum::{RgbAlbedoSpectrum, RgbUnboundedSpectrum, SampledSpectrum, SampledWavelengths};
use crate::util::error::Reporter;
use crate::util::file::resolve_filename;

/// What float and spectrum image textures share.
#[derive(Clone, Debug)]
pub struct ImageTextureBase {
    pub mapping: TextureMapping2D,
    pub filename: PathBuf,
    pub scale: f32,
    pub invert: bool,
    pub mipmap: Arc<MIPMap>,
}

impl ImageTextureBase {
    /// The filtered lookup at `ctx`, times `scale`.
    #[inline]
    fn lookup<T: super::mipmap::MipValue>(&self, ctx: &TextureEvalContext) -> T {
        let c = self.mapping.map(ctx);
        let st = Vec2::new(c.st.x, 1.0 - c.st.y);
        self.mipmap.filter::<T>(st, Vec2::new(c.dsdx, -c.dtdx), Vec2::new(c.dsdy, -c.dtdy)) * self.scale
    }

    /// The image texture's settings and its (shared) MIP map (pbrt-v4
    /// `FloatImageTexture::Create` / `SpectrumImageTexture::Create`).
    pub fn create(tp: &TextureParams, reporter: &mut Reporter) -> Result<ImageTextureBase> {
        let p = tp.params;
        let mapping = tp.mapping_2d(reporter)?;
        let max_anisotropy = p.get_one_float("maxanisotropy", 8.0)?;
        let filter_name = p.get_one_string("filter", "bilinear")?;
        let filter = FilterFunction::from_name(&filter_name).unwrap_or_else(|| {
            reporter.error(Some(tp.loc), format!("{}: filter function unknown", filter_name));
            MIPMapFilterOptions::default().filter
        });
        let wrap_name = p.get_one_string("wrap", "repeat")?;
        let wrap = WrapMode::from_name(&wrap_name)
            .ok_or_else(|| SceneError::at(tp.loc, format!("{}: wrap mode unknown", wrap_name)))?;
        let scale = p.get_one_float("scale", 1.0)?;
        let invert = p.get_one_bool("invert", false)?;
        let name = p.get_one_string("filename", "")?;
        if name.is_empty() {
            return Err(SceneError::at(tp.loc, "\"string filename\" not provided for image texture."));
        }
        let filename = resolve_filename(tp.search_dir, &name);
        let default_encoding = if has_extension(&filename, "png") { "sRGB" } else { "linear" };
        let encoding_name = p.get_one_string("encoding", default_encoding)?;
        let encoding = ColorEncoding::from_name(&encoding_name).map_err(|e| SceneError::at(tp.loc, e.to_string()))?;
        let options = MIPMapFilterOptions { filter, max_anisotropy };
        let mipmap = cached_from_file(&filename, options, wrap, encoding, tp.top_only)
            .map_err(|e| SceneError::at(tp.loc, e))?;
        Ok(ImageTextureBase { mapping, filename, scale, invert, mipmap })
    }
}

/// A float image texture.
#[derive(Clone, Debug)]
pub struct FloatImageTexture {
    pub base: ImageTextureBase,
}

impl FloatImageTexture {
    /// The value at `ctx`.
    #[inline]
    pub fn evaluate(&self, ctx: &TextureEvalContext) -> f32 {
        let v: f32 = self.base.lookup(ctx);
        if self.base.invert {
            (1.0 - v).max(0.0)
        } else {
            v
        }
    }

    /// A copy with its scale multiplied by `s` (pbrt-v4 `MultiplyScale`).
    pub fn with_scale(&self, s: f32) -> FloatImageTexture {
        let mut t = self.clone();
        t.base.scale *= s;
        t
    }
}

/// A spectrum image texture of one spectrum type.
#[derive(Clone)]
pub struct SpectrumImageTexture {
    pub base: ImageTextureBase,
    pub spectrum_type: SpectrumType,
    color_space: &'static RgbColorSpace,
    table: &'static RgbToSpectrumTable,
}

impl std::fmt::Debug for SpectrumImageTexture {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SpectrumImageTexture")
            .field("base", &self.base)
            .field("spectrum_type", &self.spectrum_type)
            .field("color_space", &self.color_space.named_space())
            .finish()
    }
}

impl SpectrumImageTexture {
    /// The texture over `base`, its image's colour space's table loaded.
    pub fn new(base: ImageTextureBase, spectrum_type: SpectrumType, loc: Option<&crate::scene::FileLoc>) -> Result<Self> {
        let color_space = base.mipmap.color_space();
        let table = color_space.load_rgb_to_spectrum_table().map_err(|e| {
            SceneError::new(loc, format!("{}: {}", base.filename.display(), e))
        })?;
        Ok(SpectrumImageTexture { base, spectrum_type, color_space, table })
    }

    /// The filtered RGB after `scale` and `invert`, clamped at 0.
    #[inline]
    pub fn rgb(&self, ctx: &TextureEvalContext) -> [f32; 3] {
        let rgb: Vec3 = self.base.lookup(ctx);
        let rgb = if self.base.invert { Vec3::ONE - rgb } else { rgb };
        rgb.max(Vec3::ZERO).to_array()
    }

    /// The spectrum at `ctx` for the four wavelengths.
    #[inline]
    pub fn evaluate(&self, ctx: &TextureEvalContext, lambda: &SampledWavelengths) -> SampledSpectrum {
        let rgb = self.rgb(ctx);
        let coeffs = |c: [f32; 3]| self.table.eval(c);
        match self.spectrum_type {
            SpectrumType::Albedo => RgbAlbedoSpectrum::new(rgb.map(|c| c.min(1.0)), coeffs).sample(lambda),
            SpectrumType::Unbounded => RgbUnboundedSpectrum::new(rgb, coeffs).sample(lambda),
            // pbrt-v4 `RGBIlluminantSpectrum`: the unbounded spectrum times
            // the colour space's illuminant.
            SpectrumType::Illuminant => {
                RgbUnboundedSpectrum::new(rgb, coeffs).sample(lambda) * self.color_space.illuminant.sample(lambda)
            }
        }
    }

    /// A copy with its scale multiplied by `s` (pbrt-v4 `MultiplyScale`).
    pub fn with_scale(&self, s: f32) -> SpectrumImageTexture {
        let mut t = self.clone();
        t.base.scale *= s;
        t
    }
}

/// The float `imagemap` texture.
pub fn create_float(tp: &TextureParams, reporter: &mut Reporter) -> Result<FloatTexture> {
    Ok(FloatTexture::Image(FloatImageTexture { base: ImageTextureBase::create(tp, reporter)? }))
}

/// The spectrum `imagemap` texture of type `ty`.
pub fn create_spectrum(tp: &TextureParams, ty: SpectrumType, reporter: &mut Reporter) -> Result<SpectrumTexture> {
    let base = ImageTextureBase::create(tp, reporter)?;
    Ok(SpectrumTexture::Image(SpectrumImageTexture::new(base, ty, Some(tp.loc))?))
}
