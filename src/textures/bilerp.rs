//! The `bilerp` texture (pbrt-v4 `FloatBilerpTexture`,
//! `SpectrumBilerpTexture`): bilinear interpolation of four corner values
//! over (s, t) of the 2D mapping (not clamped to the unit square).
//!
//! | name | type | default | meaning |
//! |---|---|---|---|
//! | `v00`, `v01`, `v10`, `v11` | float / spectrum | 0, 1, 0, 1 | the values at (s, t) = (0,0), (0,1), (1,0), (1,1) |
//! | mapping parameters | | | see `mapping.rs` |

use super::create::TextureParams;
use super::{FloatTexture, SpectrumTexture, TextureEvalContext, TextureMapping2D, TextureValue};
use crate::render::spectra::get_one_spectrum;
use crate::scene::paramdict::SpectrumType;
use crate::scene::Result;
use crate::spectrum::{ConstantSpectrum, Spectrum};
use crate::util::error::Reporter;

/// Four corner values `v00, v01, v10, v11` (first index s, second t).
#[derive(Clone, Debug)]
pub struct BilerpTexture<C> {
    pub mapping: TextureMapping2D,
    pub v00: C,
    pub v01: C,
    pub v10: C,
    pub v11: C,
}

impl<C> BilerpTexture<C> {
    /// The interpolated value, with `sample` turning a corner value into
    /// the texture's value.
    #[inline]
    pub fn evaluate<V: TextureValue>(&self, ctx: &TextureEvalContext, sample: impl Fn(&C) -> V) -> V {
        let c = self.mapping.map(ctx);
        let (s, t) = (c.st.x, c.st.y);
        sample(&self.v00) * ((1.0 - s) * (1.0 - t))
            + sample(&self.v10) * (s * (1.0 - t))
            + sample(&self.v01) * ((1.0 - s) * t)
            + sample(&self.v11) * (s * t)
    }
}

/// The float `bilerp` texture.
pub fn create_float(tp: &TextureParams, reporter: &mut Reporter) -> Result<FloatTexture> {
    let mapping = tp.mapping_2d(reporter)?;
    let p = tp.params;
    Ok(FloatTexture::Bilerp(BilerpTexture {
        mapping,
        v00: p.get_one_float("v00", 0.0)?,
        v01: p.get_one_float("v01", 1.0)?,
        v10: p.get_one_float("v10", 0.0)?,
        v11: p.get_one_float("v11", 1.0)?,
    }))
}

/// The spectrum `bilerp` texture of type `ty`.
pub fn create_spectrum(tp: &TextureParams, ty: SpectrumType, reporter: &mut Reporter) -> Result<SpectrumTexture> {
    let mapping = tp.mapping_2d(reporter)?;
    let mut corner = |name: &str, default: f32| -> Result<Spectrum> {
        Ok(get_one_spectrum(tp.params, name, ty, tp.search_dir, reporter)?
            .unwrap_or(Spectrum::Constant(ConstantSpectrum::new(default))))
    };
    Ok(SpectrumTexture::Bilerp(BilerpTexture {
        mapping,
        v00: corner("v00", 0.0)?,
        v01: corner("v01", 1.0)?,
        v10: corner("v10", 0.0)?,
        v11: corner("v11", 1.0)?,
    }))
}
