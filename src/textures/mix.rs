//! The `mix` and `directionmix` textures (pbrt-v4 `FloatMixTexture`,
//! `SpectrumMixTexture`, `FloatDirectionMixTexture`,
//! `SpectrumDirectionMixTexture`).
//!
//! `mix`: `(1 − amount)·tex1 + amount·tex2`.
//!
//! | name | type | default | meaning |
//! |---|---|---|---|
//! | `tex1` | float / spectrum texture | 0 | weight `1 − amount` |
//! | `tex2` | float / spectrum texture | 1 | weight `amount` |
//! | `amount` | float texture | 0.5 | the blend |
//!
//! `directionmix`: `a·tex1 + (1 − a)·tex2` with `a = |n · dir|`.
//!
//! | name | type | default | meaning |
//! |---|---|---|---|
//! | `tex1` | float / spectrum texture | 0 | where the normal is along `dir` |
//! | `tex2` | float / spectrum texture | 1 | where it is perpendicular |
//! | `dir` | vector3 | (0, 1, 0) | in texture space (normalised in render space) |
//!
//! A texture whose weight is 0 is not evaluated.

use std::sync::Arc;

use glam::Vec3;

use super::create::TextureParams;
use super::{FloatTexture, SpectrumTexture, TextureEvalContext, TextureValue};
use crate::scene::paramdict::SpectrumType;
use crate::scene::{Result, SceneError};
use crate::util::error::Reporter;

/// `(1 − amount)·tex1 + amount·tex2`.
#[derive(Clone, Debug)]
pub struct MixTexture<T> {
    pub tex1: Arc<T>,
    pub tex2: Arc<T>,
    pub amount: Arc<FloatTexture>,
}

impl<T> MixTexture<T> {
    /// The value, with `eval` evaluating `tex1`/`tex2`.
    #[inline]
    pub fn evaluate<V: TextureValue>(&self, ctx: &TextureEvalContext, eval: impl Fn(&T) -> V) -> V {
        let amt = self.amount.evaluate(ctx);
        let t1 = if amt != 1.0 { eval(&self.tex1) } else { V::zero() };
        let t2 = if amt != 0.0 { eval(&self.tex2) } else { V::zero() };
        t1 * (1.0 - amt) + t2 * amt
    }
}

/// `|n·dir|·tex1 + (1 − |n·dir|)·tex2`, `dir` a unit render-space vector.
#[derive(Clone, Debug)]
pub struct DirectionMixTexture<T> {
    pub tex1: Arc<T>,
    pub tex2: Arc<T>,
    pub dir: Vec3,
}

impl<T> DirectionMixTexture<T> {
    /// The value, with `eval` evaluating `tex1`/`tex2`.
    #[inline]
    pub fn evaluate<V: TextureValue>(&self, ctx: &TextureEvalContext, eval: impl Fn(&T) -> V) -> V {
        let amt = ctx.n.dot(self.dir).abs();
        let t1 = if amt != 0.0 { eval(&self.tex1) } else { V::zero() };
        let t2 = if amt != 1.0 { eval(&self.tex2) } else { V::zero() };
        t1 * amt + t2 * (1.0 - amt)
    }
}

/// The float `mix` texture.
pub fn create_float_mix(tp: &TextureParams) -> Result<FloatTexture> {
    Ok(FloatTexture::Mix(MixTexture {
        tex1: tp.float("tex1", 0.0)?,
        tex2: tp.float("tex2", 1.0)?,
        amount: tp.float("amount", 0.5)?,
    }))
}

/// The spectrum `mix` texture of type `ty`.
pub fn create_spectrum_mix(tp: &TextureParams, ty: SpectrumType, reporter: &mut Reporter) -> Result<SpectrumTexture> {
    Ok(SpectrumTexture::Mix(MixTexture {
        tex1: tp.spectrum("tex1", 0.0, ty, reporter)?,
        tex2: tp.spectrum("tex2", 1.0, ty, reporter)?,
        amount: tp.float("amount", 0.5)?,
    }))
}

/// `dir` in render space, normalised (pbrt-v4 normalises
/// `renderFromTexture(dir)`). A zero direction, which pbrt-v4 would turn
/// into NaN, is an error.
fn direction(tp: &TextureParams) -> Result<Vec3> {
    let dir = tp.render_from_texture.apply_vector(Vec3::from_array(tp.params.get_one_vector3("dir", [0.0, 1.0, 0.0])?));
    let len = dir.length();
    if !(len > 0.0 && len.is_finite()) {
        return Err(SceneError::at(tp.loc, "directionmix: \"dir\" must be a non-zero vector"));
    }
    Ok(dir / len)
}

/// The float `directionmix` texture.
pub fn create_float_direction_mix(tp: &TextureParams) -> Result<FloatTexture> {
    let dir = direction(tp)?;
    Ok(FloatTexture::DirectionMix(DirectionMixTexture {
        tex1: tp.float("tex1", 0.0)?,
        tex2: tp.float("tex2", 1.0)?,
        dir,
    }))
}

/// The spectrum `directionmix` texture of type `ty`.
pub fn create_spectrum_direction_mix(
    tp: &TextureParams,
    ty: SpectrumType,
    reporter: &mut Reporter,
) -> Result<SpectrumTexture> {
    let dir = direction(tp)?;
    Ok(SpectrumTexture::DirectionMix(DirectionMixTexture {
        tex1: tp.spectrum("tex1", 0.0, ty, reporter)?,
        tex2: tp.spectrum("tex2", 1.0, ty, reporter)?,
        dir,
    }))
}
