//! The Mitchell–Netravali filter (pbrt-v4 `MitchellFilter`, book §8.8.4;
//! D. Mitchell and A. Netravali, "Reconstruction filters in computer
//! graphics", SIGGRAPH 1988).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `xradius` | float | 2 | half-width in x (pixels) |
//! | `yradius` | float | 2 | half-width in y (pixels) |
//! | `B` | float | 1/3 | the family's B parameter |
//! | `C` | float | 1/3 | the family's C parameter |
//!
//! The 1D cubic on `[-2, 2]` is stretched to the radius:
//! `f = k(2x/r.x) · k(2y/r.y)`. It has negative lobes, so the tabulated
//! sampler's weights can be negative. Every member of the family
//! integrates to 1 on `[-2, 2]`, so the integral is `r.x · r.y / 4`.

use std::sync::Arc;

use glam::Vec2;

use super::{read_radius, FilterSample, FilterSampler};
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result};

/// The separable Mitchell–Netravali cubic.
#[derive(Clone, Debug)]
pub struct MitchellFilter {
    radius: Vec2,
    b: f32,
    c: f32,
    sampler: Arc<FilterSampler>,
}

/// The 1D Mitchell–Netravali cubic with parameters `b`, `c` on `[-2, 2]`.
fn mitchell_1d(x: f32, b: f32, c: f32) -> f32 {
    let x = x.abs();
    let k = if x <= 1.0 {
        (12.0 - 9.0 * b - 6.0 * c) * x * x * x + (-18.0 + 12.0 * b + 6.0 * c) * x * x + (6.0 - 2.0 * b)
    } else if x <= 2.0 {
        (-b - 6.0 * c) * x * x * x + (6.0 * b + 30.0 * c) * x * x + (-12.0 * b - 48.0 * c) * x + (8.0 * b + 24.0 * c)
    } else {
        0.0
    };
    k * (1.0 / 6.0)
}

fn mitchell_2d(p: Vec2, radius: Vec2, b: f32, c: f32) -> f32 {
    mitchell_1d(2.0 * p.x / radius.x, b, c) * mitchell_1d(2.0 * p.y / radius.y, b, c)
}

impl MitchellFilter {
    pub fn new(radius: Vec2, b: f32, c: f32) -> MitchellFilter {
        let sampler = Arc::new(FilterSampler::new(radius, |p| mitchell_2d(p, radius, b, c)));
        MitchellFilter { radius, b, c, sampler }
    }

    /// From the parameters above.
    pub fn create(params: &ParameterDictionary, loc: Option<&FileLoc>) -> Result<MitchellFilter> {
        let radius = read_radius(params, 2.0, true, loc)?;
        let b = params.get_one_float("B", 1.0 / 3.0)?;
        let c = params.get_one_float("C", 1.0 / 3.0)?;
        Ok(MitchellFilter::new(radius, b, c))
    }

    pub fn radius(&self) -> Vec2 {
        self.radius
    }

    /// `(B, C)`.
    pub fn parameters(&self) -> (f32, f32) {
        (self.b, self.c)
    }

    #[inline]
    pub fn evaluate(&self, p: Vec2) -> f32 {
        mitchell_2d(p, self.radius, self.b, self.c)
    }

    #[inline]
    pub fn sample(&self, u: Vec2) -> FilterSample {
        self.sampler.sample(u)
    }

    pub fn integral(&self) -> f32 {
        self.radius.x * self.radius.y / 4.0
    }
}
