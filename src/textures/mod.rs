//! Textures (book chapter 10; pbrt-v4 `textures.{h,cpp}`, `util/mipmap`,
//! `util/noise`): float and spectrum textures behind two enums (`match`
//! dispatch), the texture-space mappings, and the named textures of a scene.
//!
//! Evaluation takes a [`TextureEvalContext`] (position, uv and their
//! screen-space derivatives, which drive filtering) and, for spectrum
//! textures, the sampled wavelengths.
//!
//! Files: `mapping.rs` (2D and 3D mappings), `mipmap.rs` (image pyramids,
//! filters, the shared image cache), `noise.rs` (Perlin noise, FBm,
//! turbulence), one file per texture class with its parameters
//! (`scale.rs`, `mix.rs` (mix and directionmix), `bilerp.rs`,
//! `checkerboard.rs`, `dots.rs`, `image.rs` (imagemap), `fbm.rs` (fbm,
//! wrinkled, windy), `marble.rs`), and `create.rs` (the class dispatch and
//! [`create_textures`]).

use std::collections::HashMap;
use std::ops::{Add, Mul};
use std::path::Path;
use std::sync::Arc;

use glam::{Vec2, Vec3};

use crate::geometry::interaction::{Interaction, SurfaceInteraction};
use crate::render::spectra::spectrum_from_value;
use crate::scene::paramdict::{FloatTextureParam, ParameterDictionary, SpectrumTextureParam, SpectrumType};
use crate::scene::Result;
use crate::spectrum::{SampledSpectrum, SampledWavelengths, Spectrum};
use crate::util::error::Reporter;

pub mod bilerp;
pub mod checkerboard;
pub mod create;
pub mod dots;
pub mod fbm;
pub mod image;
pub mod mapping;
pub mod marble;
pub mod mipmap;
pub mod mix;
pub mod noise;
pub mod scale;

pub use bilerp::BilerpTexture;
pub use checkerboard::{checkerboard, CheckerboardMapping, CheckerboardTexture};
pub use create::{create_float_texture, create_spectrum_texture, create_textures, TextureParams};
pub use dots::DotsTexture;
pub use fbm::{FBmTexture, WindyTexture, WrinkledTexture};
pub use image::{FloatImageTexture, ImageTextureBase, SpectrumImageTexture};
pub use mapping::{Mapping2DKind, TexCoord2D, TexCoord3D, TextureMapping2D, TextureMapping3D};
pub use marble::MarbleTexture;
pub use mipmap::{FilterFunction, MIPMap, MIPMapFilterOptions};
pub use mix::{DirectionMixTexture, MixTexture};
pub use scale::ScaledTexture;

/// Where a texture is evaluated (pbrt-v4 `TextureEvalContext`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TextureEvalContext {
    pub p: Vec3,
    pub dpdx: Vec3,
    pub dpdy: Vec3,
    pub n: Vec3,
    pub uv: Vec2,
    pub dudx: f32,
    pub dudy: f32,
    pub dvdx: f32,
    pub dvdy: f32,
    pub face_index: i32,
}

impl TextureEvalContext {
    /// The context at a surface hit (its screen-space derivatives as set
    /// from the ray differentials).
    pub fn from_si(si: &SurfaceInteraction) -> TextureEvalContext {
        TextureEvalContext {
            p: si.p(),
            dpdx: si.dpdx,
            dpdy: si.dpdy,
            n: si.n,
            uv: si.uv,
            dudx: si.dudx,
            dudy: si.dudy,
            dvdx: si.dvdx,
            dvdy: si.dvdy,
            face_index: si.face_index,
        }
    }

    /// The context at a plain interaction (no derivatives), as alpha tests
    /// and area lights use.
    pub fn from_interaction(intr: &Interaction) -> TextureEvalContext {
        TextureEvalContext {
            p: intr.p(),
            n: intr.n,
            uv: intr.uv,
            ..Default::default()
        }
    }
}

/// What a texture returns, for the textures written once for both kinds
/// (`f32` or [`SampledSpectrum`]).
pub trait TextureValue: Copy + Add<Output = Self> + Mul<f32, Output = Self> {
    fn zero() -> Self;
}

impl TextureValue for f32 {
    #[inline]
    fn zero() -> f32 {
        0.0
    }
}

impl TextureValue for SampledSpectrum {
    #[inline]
    fn zero() -> SampledSpectrum {
        SampledSpectrum::splat(0.0)
    }
}

/// A texture returning a float (pbrt-v4 `FloatTexture`).
#[derive(Clone, Debug)]
pub enum FloatTexture {
    Constant(f32),
    Scaled(ScaledTexture<FloatTexture>),
    Mix(MixTexture<FloatTexture>),
    DirectionMix(DirectionMixTexture<FloatTexture>),
    Bilerp(BilerpTexture<f32>),
    Checkerboard(CheckerboardTexture<FloatTexture>),
    Dots(DotsTexture<FloatTexture>),
    Image(FloatImageTexture),
    FBm(FBmTexture),
    Wrinkled(WrinkledTexture),
    Windy(WindyTexture),
}

impl FloatTexture {
    /// The value at `ctx`.
    #[inline]
    pub fn evaluate(&self, ctx: &TextureEvalContext) -> f32 {
        let eval = |t: &FloatTexture| t.evaluate(ctx);
        match self {
            FloatTexture::Constant(v) => *v,
            FloatTexture::Scaled(t) => t.evaluate(ctx, eval),
            FloatTexture::Mix(t) => t.evaluate(ctx, eval),
            FloatTexture::DirectionMix(t) => t.evaluate(ctx, eval),
            FloatTexture::Bilerp(t) => t.evaluate(ctx, |v| *v),
            FloatTexture::Checkerboard(t) => t.evaluate(ctx, eval),
            FloatTexture::Dots(t) => t.evaluate(ctx, eval),
            FloatTexture::Image(t) => t.evaluate(ctx),
            FloatTexture::FBm(t) => t.evaluate(ctx),
            FloatTexture::Wrinkled(t) => t.evaluate(ctx),
            FloatTexture::Windy(t) => t.evaluate(ctx),
        }
    }

    /// The constant's value, for a constant texture.
    pub fn as_constant(&self) -> Option<f32> {
        match self {
            FloatTexture::Constant(v) => Some(*v),
            _ => None,
        }
    }
}

/// A texture returning a spectrum (pbrt-v4 `SpectrumTexture`).
#[derive(Clone, Debug)]
pub enum SpectrumTexture {
    Constant(Spectrum),
    Scaled(ScaledTexture<SpectrumTexture>),
    Mix(MixTexture<SpectrumTexture>),
    DirectionMix(DirectionMixTexture<SpectrumTexture>),
    Bilerp(BilerpTexture<Spectrum>),
    Checkerboard(CheckerboardTexture<SpectrumTexture>),
    Dots(DotsTexture<SpectrumTexture>),
    Image(SpectrumImageTexture),
    Marble(MarbleTexture),
}

impl SpectrumTexture {
    /// The values at `ctx` for the four wavelengths.
    #[inline]
    pub fn evaluate(&self, ctx: &TextureEvalContext, lambda: &SampledWavelengths) -> SampledSpectrum {
        let eval = |t: &SpectrumTexture| t.evaluate(ctx, lambda);
        match self {
            SpectrumTexture::Constant(s) => s.sample(lambda),
            SpectrumTexture::Scaled(t) => t.evaluate(ctx, eval),
            SpectrumTexture::Mix(t) => t.evaluate(ctx, eval),
            SpectrumTexture::DirectionMix(t) => t.evaluate(ctx, eval),
            SpectrumTexture::Bilerp(t) => t.evaluate(ctx, |s| s.sample(lambda)),
            SpectrumTexture::Checkerboard(t) => t.evaluate(ctx, eval),
            SpectrumTexture::Dots(t) => t.evaluate(ctx, eval),
            SpectrumTexture::Image(t) => t.evaluate(ctx, lambda),
            SpectrumTexture::Marble(t) => t.evaluate(ctx, lambda),
        }
    }
}

/// The scene's named textures (pbrt-v4 `NamedTextures`): float textures and
/// each spectrum texture in its albedo, unbounded and illuminant forms
/// (RGB values become different spectra in each).
#[derive(Clone, Debug, Default)]
pub struct NamedTextures {
    pub float: HashMap<String, Arc<FloatTexture>>,
    pub albedo: HashMap<String, Arc<SpectrumTexture>>,
    pub unbounded: HashMap<String, Arc<SpectrumTexture>>,
    pub illuminant: HashMap<String, Arc<SpectrumTexture>>,
}

impl NamedTextures {
    /// The spectrum textures of type `ty`.
    pub fn spectrum_map(&self, ty: SpectrumType) -> &HashMap<String, Arc<SpectrumTexture>> {
        match ty {
            SpectrumType::Albedo => &self.albedo,
            SpectrumType::Unbounded => &self.unbounded,
            SpectrumType::Illuminant => &self.illuminant,
        }
    }

    /// The float texture parameter `name` of `params` (a `texture`
    /// reference or a `float` constant), or `None` when absent (pbrt-v4
    /// `GetFloatTextureOrNull`).
    pub fn float_param_or_none(&self, params: &ParameterDictionary, name: &str) -> Result<Option<Arc<FloatTexture>>> {
        let exists = |n: &str| self.float.contains_key(n);
        Ok(match params.get_float_texture_or_none(name, &exists)? {
            None => None,
            Some(FloatTextureParam::Value(v)) => Some(Arc::new(FloatTexture::Constant(v))),
            Some(FloatTextureParam::Texture(t)) => self.float.get(&t).cloned(),
        })
    }

    /// As [`NamedTextures::float_param_or_none`], a constant `default` when
    /// absent (pbrt-v4 `GetFloatTexture`).
    pub fn float_param(&self, params: &ParameterDictionary, name: &str, default: f32) -> Result<Arc<FloatTexture>> {
        Ok(self
            .float_param_or_none(params, name)?
            .unwrap_or_else(|| Arc::new(FloatTexture::Constant(default))))
    }

    /// The spectrum texture parameter `name` (a `texture` reference or an
    /// `rgb`/`spectrum`/`blackbody` constant of type `ty`), or `None` when
    /// absent (pbrt-v4 `GetSpectrumTextureOrNull`).
    pub fn spectrum_param_or_none(
        &self,
        params: &ParameterDictionary,
        name: &str,
        ty: SpectrumType,
        search_dir: Option<&Path>,
        reporter: &mut Reporter,
    ) -> Result<Option<Arc<SpectrumTexture>>> {
        let map = self.spectrum_map(ty);
        let exists = |n: &str| map.contains_key(n);
        Ok(match params.get_spectrum_texture_or_none(name, ty, &exists, reporter)? {
            None => None,
            Some(SpectrumTextureParam::Value(v)) => Some(Arc::new(SpectrumTexture::Constant(
                spectrum_from_value(&v, ty, search_dir, params.loc(name))?,
            ))),
            Some(SpectrumTextureParam::Texture(t)) => map.get(&t).cloned(),
        })
    }

    /// As [`NamedTextures::spectrum_param_or_none`], a constant `default`
    /// when absent (pbrt-v4 `GetSpectrumTexture`).
    pub fn spectrum_param(
        &self,
        params: &ParameterDictionary,
        name: &str,
        default: Spectrum,
        ty: SpectrumType,
        search_dir: Option<&Path>,
        reporter: &mut Reporter,
    ) -> Result<Arc<SpectrumTexture>> {
        Ok(self
            .spectrum_param_or_none(params, name, ty, search_dir, reporter)?
            .unwrap_or_else(|| Arc::new(SpectrumTexture::Constant(default))))
    }
}
