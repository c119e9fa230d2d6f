//! The `marble` spectrum texture (book §10.6.3; pbrt-v4 `MarbleTexture`):
//! layers along y perturbed by FBm, coloured through a cubic Bézier spline
//! of nine sRGB colours; the result is an sRGB albedo spectrum whatever the
//! texture's spectrum type (as pbrt-v4).
//!
//! | name | type | default | meaning |
//! |---|---|---|---|
//! | `octaves` | integer | 8 | most FBm octaves |
//! | `roughness` | float | 0.5 | FBm ω |
//! | `scale` | float | 1 | scale of the texture-space point |
//! | `variation` | float | 0.2 | strength of the FBm perturbation |

use glam::Vec3;

use super::create::TextureParams;
use super::mapping::TextureMapping3D;
use super::noise::fbm;
use super::{SpectrumTexture, TextureEvalContext};
use crate::color::rgb2spec::RgbToSpectrumTable;
use crate::color::NamedColorSpace;
use crate::render::spectra::color_space_with_table;
use crate::scene::{Result, SceneError};
use crate::spectrum::{RgbAlbedoSpectrum, SampledSpectrum, SampledWavelengths};

/// The spline's control colours (numbers from pbrt-v4 `MarbleTexture::Evaluate`).
const COLORS: [[f32; 3]; 9] = [
    [0.58, 0.58, 0.6],
    [0.58, 0.58, 0.6],
    [0.58, 0.58, 0.6],
    [0.5, 0.5, 0.5],
    [0.6, 0.59, 0.58],
    [0.58, 0.58, 0.6],
    [0.58, 0.58, 0.6],
    [0.2, 0.2, 0.33],
    [0.58, 0.58, 0.6],
];

/// Marble.
#[derive(Clone, Copy)]
pub struct MarbleTexture {
    pub mapping: TextureMapping3D,
    pub octaves: i32,
    pub omega: f32,
    pub scale: f32,
    pub variation: f32,
    /// The sRGB RGB-to-spectrum table.
    table: &'static RgbToSpectrumTable,
}

impl std::fmt::Debug for MarbleTexture {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MarbleTexture")
            .field("mapping", &self.mapping)
            .field("octaves", &self.octaves)
            .field("omega", &self.omega)
            .field("scale", &self.scale)
            .field("variation", &self.variation)
            .finish()
    }
}

/// The cubic Bézier curve of `cp` at `u` (de Casteljau; pbrt-v4
/// `EvaluateCubicBezier`).
fn cubic_bezier(cp: &[Vec3], u: f32) -> Vec3 {
    let l = |a: Vec3, b: Vec3| a * (1.0 - u) + b * u;
    let a = [l(cp[0], cp[1]), l(cp[1], cp[2]), l(cp[2], cp[3])];
    let b = [l(a[0], a[1]), l(a[1], a[2])];
    l(b[0], b[1])
}

impl MarbleTexture {
    /// The marble colour (sRGB, linear) at `ctx`.
    pub fn rgb(&self, ctx: &TextureEvalContext) -> [f32; 3] {
        let c = self.mapping.map(ctx);
        let p = c.p * self.scale;
        let marble = p.y + self.variation * fbm(p, self.scale * c.dpdx, self.scale * c.dpdy, self.omega, self.octaves);
        let t = 0.5 + 0.5 * marble.sin();
        let n_seg = COLORS.len() as i32 - 3;
        // Clamped below too: a NaN `t` must not index out of range.
        let first = ((t * n_seg as f32).floor() as i32).clamp(0, n_seg - 1);
        let t = t * n_seg as f32 - first as f32;
        let f = first as usize;
        let cps = [
            Vec3::from_array(COLORS[f]),
            Vec3::from_array(COLORS[f + 1]),
            Vec3::from_array(COLORS[f + 2]),
            Vec3::from_array(COLORS[f + 3]),
        ];
        (1.5 * cubic_bezier(&cps, t)).to_array()
    }

    /// The sRGB albedo spectrum of [`rgb`](Self::rgb) at the wavelengths.
    pub fn evaluate(&self, ctx: &TextureEvalContext, lambda: &SampledWavelengths) -> SampledSpectrum {
        let rgb = self.rgb(ctx);
        RgbAlbedoSpectrum::new(rgb, |c| self.table.eval(c)).sample(lambda)
    }
}

/// The `marble` texture.
pub fn create(tp: &TextureParams) -> Result<SpectrumTexture> {
    let mapping = tp.mapping_3d();
    let p = tp.params;
    let table = color_space_with_table(NamedColorSpace::Srgb, Some(tp.loc))?
        .rgb_to_spectrum_table()
        .ok_or_else(|| SceneError::at(tp.loc, "sRGB: no RGB-to-spectrum table"))?;
    Ok(SpectrumTexture::Marble(MarbleTexture {
        mapping,
        octaves: p.get_one_int("octaves", 8)?,
        omega: p.get_one_float("roughness", 0.5)?,
        scale: p.get_one_float("scale", 1.0)?,
        variation: p.get_one_float("variation", 0.2)?,
        table,
    }))
}
