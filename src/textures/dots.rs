//! The `dots` texture (book §10.5.4; pbrt-v4 `FloatDotsTexture`,
//! `SpectrumDotsTexture`, `InsidePolkaDot`): randomly placed polka dots,
//! at most one per unit cell of (s, t), not antialiased.
//!
//! | name | type | default | meaning |
//! |---|---|---|---|
//! | `inside` | float / spectrum texture | 1 | inside a dot |
//! | `outside` | float / spectrum texture | 0 | elsewhere |
//! | mapping parameters | | | see `mapping.rs` |
//!
//! A cell (centred on integer (s, t)) holds a dot of radius 0.35 when the
//! noise at its centre is positive; the dot's centre is shifted by noise
//! by up to 0.15 on each axis.

use std::sync::Arc;

use glam::Vec2;

use super::create::TextureParams;
use super::mapping::TextureMapping2D;
use super::noise::noise;
use super::{FloatTexture, SpectrumTexture, TextureEvalContext};
use crate::scene::paramdict::SpectrumType;
use crate::scene::Result;
use crate::util::error::Reporter;

/// `inside` within the dots, `outside` elsewhere.
#[derive(Clone, Debug)]
pub struct DotsTexture<T> {
    pub mapping: TextureMapping2D,
    pub outside: Arc<T>,
    pub inside: Arc<T>,
}

impl<T> DotsTexture<T> {
    /// The value, with `eval` evaluating the texture that applies.
    #[inline]
    pub fn evaluate<V>(&self, ctx: &TextureEvalContext, eval: impl Fn(&T) -> V) -> V {
        let c = self.mapping.map(ctx);
        if inside_polka_dot(c.st) {
            eval(&self.inside)
        } else {
            eval(&self.outside)
        }
    }
}

/// Whether `st` lies in the dot of its cell (pbrt-v4 `InsidePolkaDot`).
pub fn inside_polka_dot(st: Vec2) -> bool {
    // The cell's integer coordinates, as floats (exact for any cell a float
    // can tell apart).
    let s_cell = (st.x + 0.5).floor();
    let t_cell = (st.y + 0.5).floor();
    if noise(s_cell + 0.5, t_cell + 0.5, 0.5) <= 0.0 {
        return false;
    }
    let radius = 0.35f32;
    let max_shift = 0.5 - radius;
    let s_center = s_cell + max_shift * noise(s_cell + 1.5, t_cell + 2.8, 0.5);
    let t_center = t_cell + max_shift * noise(s_cell + 4.5, t_cell + 9.8, 0.5);
    (st - Vec2::new(s_center, t_center)).length_squared() < radius * radius
}

/// The float `dots` texture.
pub fn create_float(tp: &TextureParams, reporter: &mut Reporter) -> Result<FloatTexture> {
    let mapping = tp.mapping_2d(reporter)?;
    Ok(FloatTexture::Dots(DotsTexture { mapping, inside: tp.float("inside", 1.0)?, outside: tp.float("outside", 0.0)? }))
}

/// The spectrum `dots` texture of type `ty`.
pub fn create_spectrum(tp: &TextureParams, ty: SpectrumType, reporter: &mut Reporter) -> Result<SpectrumTexture> {
    let mapping = tp.mapping_2d(reporter)?;
    Ok(SpectrumTexture::Dots(DotsTexture {
        mapping,
        inside: tp.spectrum("inside", 1.0, ty, reporter)?,
        outside: tp.spectrum("outside", 0.0, ty, reporter)?,
    }))
}
