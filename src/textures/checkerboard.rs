//! The `checkerboard` texture (book §10.5.3; pbrt-v4
//! `FloatCheckerboardTexture`, `SpectrumCheckerboardTexture`,
//! `Checkerboard`): `tex1` on the squares (cubes) whose integer coordinates
//! sum to an even number, `tex2` on the others, antialiased in closed form.
//!
//! | name | type | default | meaning |
//! |---|---|---|---|
//! | `dimension` | integer | 2 | 2: over (s, t) of the 2D mapping; 3: over the texture-space point |
//! | `tex1` | float / spectrum texture | 1 | the even squares |
//! | `tex2` | float / spectrum texture | 0 | the odd squares |
//! | mapping parameters | | | 2D only, see `mapping.rs` |
//!
//! Antialiasing: the ±1 square wave `c(x)` is convolved, per axis, with a
//! triangle filter of half-width `r = 1.5·max(|∂x/∂screen|)`; the
//! convolution is `(d(x+r) − 2d(x) + d(x−r))/r²` with `d` the second
//! antiderivative of `c`, and the 2D (3D) filtered board is the product of
//! the axes' filtered waves (the filter is separable). Where no edge lies
//! within the filter the point value is used.

use std::sync::Arc;

use super::create::TextureParams;
use super::mapping::{TextureMapping2D, TextureMapping3D};
use super::{FloatTexture, SpectrumTexture, TextureEvalContext, TextureValue};
use crate::scene::paramdict::SpectrumType;
use crate::scene::{Result, SceneError};
use crate::util::error::Reporter;

/// Which mapping a checkerboard uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CheckerboardMapping {
    TwoD(TextureMapping2D),
    ThreeD(TextureMapping3D),
}

/// The checkerboard of `tex[0]` and `tex[1]`.
#[derive(Clone, Debug)]
pub struct CheckerboardTexture<T> {
    pub mapping: CheckerboardMapping,
    pub tex: [Arc<T>; 2],
}

impl<T> CheckerboardTexture<T> {
    /// The filtered value, with `eval` evaluating the two textures (each
    /// only when its weight is non-zero).
    #[inline]
    pub fn evaluate<V: TextureValue>(&self, ctx: &TextureEvalContext, eval: impl Fn(&T) -> V) -> V {
        let w = checkerboard(ctx, &self.mapping);
        let t0 = if w != 1.0 { eval(&self.tex[0]) } else { V::zero() };
        let t1 = if w != 0.0 { eval(&self.tex[1]) } else { V::zero() };
        t0 * (1.0 - w) + t1 * w
    }
}

/// `∫∫ c`: the second antiderivative of the square wave that is +1 on
/// `[2k, 2k+1)` and −1 on `[2k+1, 2k+2)`.
#[inline]
fn d(x: f32) -> f32 {
    let y = x / 2.0 - (x / 2.0).floor() - 0.5;
    x / 2.0 + y * (1.0 - 2.0 * y.abs())
}

/// The square wave at `x` convolved with a triangle filter of half-width
/// `r` (its point value when no edge is within `r`).
#[inline]
fn box_filtered_wave(x: f32, r: f32) -> f32 {
    if (x - r).floor() == (x + r).floor() {
        // `as i32` saturates: absurd coordinates cannot overflow.
        return 1.0 - 2.0 * ((x.floor() as i32) & 1) as f32;
    }
    (d(x + r) - 2.0 * d(x) + d(x - r)) / (r * r)
}

/// The weight of the second texture at `ctx`: 0 on even squares, 1 on odd
/// ones, in between near edges as the footprint covers both (pbrt-v4
/// `Checkerboard`).
pub fn checkerboard(ctx: &TextureEvalContext, mapping: &CheckerboardMapping) -> f32 {
    match mapping {
        CheckerboardMapping::TwoD(map) => {
            let c = map.map(ctx);
            let ds = 1.5 * c.dsdx.abs().max(c.dsdy.abs());
            let dt = 1.5 * c.dtdx.abs().max(c.dtdy.abs());
            0.5 - box_filtered_wave(c.st.x, ds) * box_filtered_wave(c.st.y, dt) / 2.0
        }
        CheckerboardMapping::ThreeD(map) => {
            let c = map.map(ctx);
            let r = (c.dpdx.abs().max(c.dpdy.abs())) * 1.5;
            0.5 - 0.5
                * box_filtered_wave(c.p.x, r.x)
                * box_filtered_wave(c.p.y, r.y)
                * box_filtered_wave(c.p.z, r.z)
        }
    }
}

/// `dimension`, which must be 2 or 3; another value is reported as pbrt-v4
/// reports it, then creation fails.
fn dimension(tp: &TextureParams, reporter: &mut Reporter) -> Result<i32> {
    match tp.params.get_one_int("dimension", 2)? {
        dim @ (2 | 3) => Ok(dim),
        dim => {
            reporter.error(Some(tp.loc), format!("{} dimensional checkerboard texture not supported", dim));
            Err(SceneError::at(tp.loc, "checkerboard: unable to create texture."))
        }
    }
}

/// The mapping of a board of dimension `dim` (read after the textures, as
/// pbrt-v4 reads them).
fn mapping(tp: &TextureParams, dim: i32, reporter: &mut Reporter) -> Result<CheckerboardMapping> {
    Ok(if dim == 2 {
        CheckerboardMapping::TwoD(tp.mapping_2d(reporter)?)
    } else {
        CheckerboardMapping::ThreeD(tp.mapping_3d())
    })
}

/// The float `checkerboard` texture.
pub fn create_float(tp: &TextureParams, reporter: &mut Reporter) -> Result<FloatTexture> {
    let dim = dimension(tp, reporter)?;
    let tex = [tp.float("tex1", 1.0)?, tp.float("tex2", 0.0)?];
    Ok(FloatTexture::Checkerboard(CheckerboardTexture { mapping: mapping(tp, dim, reporter)?, tex }))
}

/// The spectrum `checkerboard` texture of type `ty`.
pub fn create_spectrum(tp: &TextureParams, ty: SpectrumType, reporter: &mut Reporter) -> Result<SpectrumTexture> {
    let dim = dimension(tp, reporter)?;
    let tex = [tp.spectrum("tex1", 1.0, ty, reporter)?, tp.spectrum("tex2", 0.0, ty, reporter)?];
    Ok(SpectrumTexture::Checkerboard(CheckerboardTexture { mapping: mapping(tp, dim, reporter)?, tex }))
}
