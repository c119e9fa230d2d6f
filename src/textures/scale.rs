//! The `scale` texture (pbrt-v4 `FloatScaledTexture`,
//! `SpectrumScaledTexture`): `tex · scale`.
//!
//! | name | type | default | meaning |
//! |---|---|---|---|
//! | `tex` | float / spectrum texture | 1 | the texture scaled |
//! | `scale` | float texture | 1 | the factor (where it is 0, `tex` is not evaluated) |
//!
//! As pbrt-v4 does at creation: a constant scale of 1 returns `tex` itself,
//! and a constant scale of an image texture is folded into the image
//! texture's own scale. For float textures the two roles are tried both
//! ways round (a constant-1 `tex` returns `scale`; a constant `tex` times an
//! image `scale` folds too).

use std::sync::Arc;

use super::create::TextureParams;
use super::{FloatTexture, SpectrumTexture, TextureEvalContext, TextureValue};
use crate::scene::paramdict::SpectrumType;
use crate::scene::Result;
use crate::util::error::Reporter;

/// `tex · scale`.
#[derive(Clone, Debug)]
pub struct ScaledTexture<T> {
    pub tex: Arc<T>,
    pub scale: Arc<FloatTexture>,
}

impl<T> ScaledTexture<T> {
    /// The value, with `eval` evaluating `tex`.
    #[inline]
    pub fn evaluate<V: TextureValue>(&self, ctx: &TextureEvalContext, eval: impl Fn(&T) -> V) -> V {
        let sc = self.scale.evaluate(ctx);
        if sc == 0.0 {
            return V::zero();
        }
        eval(&self.tex) * sc
    }
}

/// The float `scale` texture, simplified as pbrt-v4's
/// `FloatScaledTexture::Create` does.
pub fn create_float(tp: &TextureParams) -> Result<Arc<FloatTexture>> {
    let tex = tp.float("tex", 1.0)?;
    let scale = tp.float("scale", 1.0)?;
    if let Some(t) = fold_float(&tex, &scale).or_else(|| fold_float(&scale, &tex)) {
        return Ok(t);
    }
    Ok(Arc::new(FloatTexture::Scaled(ScaledTexture { tex, scale })))
}

/// `tex` alone when `scale` is the constant 1; an image `tex` with a
/// constant `scale` folded in.
fn fold_float(tex: &Arc<FloatTexture>, scale: &Arc<FloatTexture>) -> Option<Arc<FloatTexture>> {
    let cs = scale.as_constant()?;
    if cs == 1.0 {
        return Some(tex.clone());
    }
    match &**tex {
        FloatTexture::Image(image) => Some(Arc::new(FloatTexture::Image(image.with_scale(cs)))),
        _ => None,
    }
}

/// The spectrum `scale` texture of type `ty` (pbrt-v4
/// `SpectrumScaledTexture::Create`).
pub fn create_spectrum(tp: &TextureParams, ty: SpectrumType, reporter: &mut Reporter) -> Result<Arc<SpectrumTexture>> {
    let tex = tp.spectrum("tex", 1.0, ty, reporter)?;
    let scale = tp.float("scale", 1.0)?;
    if let Some(cs) = scale.as_constant() {
        if cs == 1.0 {
            return Ok(tex);
        }
        if let SpectrumTexture::Image(image) = &*tex {
            return Ok(Arc::new(SpectrumTexture::Image(image.with_scale(cs))));
        }
    }
    Ok(Arc::new(SpectrumTexture::Scaled(ScaledTexture { tex, scale })))
}
