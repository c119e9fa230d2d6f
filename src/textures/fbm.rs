//! The noise float textures `fbm`, `wrinkled` and `windy` (book §10.6;
//! pbrt-v4 `FBmTexture`, `WrinkledTexture`, `WindyTexture`), over the
//! texture-space point of the 3D mapping.
//!
//! | texture | name | type | default | meaning |
//! |---|---|---|---|---|
//! | fbm, wrinkled | `octaves` | integer | 8 | most octaves summed |
//! | fbm, wrinkled | `roughness` | float | 0.5 | ω, the falloff of each octave's weight |
//!
//! `fbm` is fractional Brownian motion, `wrinkled` turbulence (sum of
//! `|noise|`), `windy` `|fbm(0.1 p; ω 0.5, 3 octaves)| · fbm(p; ω 0.5, 6
//! octaves)`. `windy` reads no parameters.

use super::create::TextureParams;
use super::mapping::TextureMapping3D;
use super::noise::{fbm, turbulence};
use super::{FloatTexture, TextureEvalContext};
use crate::scene::Result;

/// Fractional Brownian motion.
#[derive(Clone, Copy, Debug)]
pub struct FBmTexture {
    pub mapping: TextureMapping3D,
    pub omega: f32,
    pub octaves: i32,
}

impl FBmTexture {
    /// The value at `ctx`.
    #[inline]
    pub fn evaluate(&self, ctx: &TextureEvalContext) -> f32 {
        let c = self.mapping.map(ctx);
        fbm(c.p, c.dpdx, c.dpdy, self.omega, self.octaves)
    }
}

/// Turbulence.
#[derive(Clone, Copy, Debug)]
pub struct WrinkledTexture {
    pub mapping: TextureMapping3D,
    pub omega: f32,
    pub octaves: i32,
}

impl WrinkledTexture {
    /// The value at `ctx`.
    #[inline]
    pub fn evaluate(&self, ctx: &TextureEvalContext) -> f32 {
        let c = self.mapping.map(ctx);
        turbulence(c.p, c.dpdx, c.dpdy, self.omega, self.octaves)
    }
}

/// Waves whose height is modulated by a low-frequency "wind strength".
#[derive(Clone, Copy, Debug)]
pub struct WindyTexture {
    pub mapping: TextureMapping3D,
}

impl WindyTexture {
    /// The value at `ctx`.
    #[inline]
    pub fn evaluate(&self, ctx: &TextureEvalContext) -> f32 {
        let c = self.mapping.map(ctx);
        let wind_strength = fbm(0.1 * c.p, 0.1 * c.dpdx, 0.1 * c.dpdy, 0.5, 3);
        let wave_height = fbm(c.p, c.dpdx, c.dpdy, 0.5, 6);
        wind_strength.abs() * wave_height
    }
}

/// `octaves` and `roughness`.
fn octaves_omega(tp: &TextureParams) -> Result<(i32, f32)> {
    Ok((tp.params.get_one_int("octaves", 8)?, tp.params.get_one_float("roughness", 0.5)?))
}

/// The `fbm` texture.
pub fn create_fbm(tp: &TextureParams) -> Result<FloatTexture> {
    let mapping = tp.mapping_3d();
    let (octaves, omega) = octaves_omega(tp)?;
    Ok(FloatTexture::FBm(FBmTexture { mapping, omega, octaves }))
}

/// The `wrinkled` texture.
pub fn create_wrinkled(tp: &TextureParams) -> Result<FloatTexture> {
    let mapping = tp.mapping_3d();
    let (octaves, omega) = octaves_omega(tp)?;
    Ok(FloatTexture::Wrinkled(WrinkledTexture { mapping, omega, octaves }))
}

/// The `windy` texture.
pub fn create_windy(tp: &TextureParams) -> FloatTexture {
    FloatTexture::Windy(WindyTexture { mapping: tp.mapping_3d() })
}
