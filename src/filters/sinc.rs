//! The Lanczos windowed-sinc filter (pbrt-v4 `LanczosSincFilter`, book
//! §8.8.5).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `xradius` | float | 4 | half-width in x (pixels) |
//! | `yradius` | float | 4 | half-width in y (pixels) |
//! | `tau` | float | 3 | lobes of sinc under the Lanczos window |
//!
//! `f = w(x, r.x) · w(y, r.y)` with `w(x, r) = sinc(x) · sinc(x/τ)` for
//! `|x| ≤ r` (pbrt-v4 `WindowedSinc`). Sampled through the tabulated
//! [`FilterSampler`] (negative lobes give negative weights).
//!
//! The integral has no closed form. pbrt-v4 estimates it with 64²
//! stratified Monte Carlo samples of its RNG; here it is the product of the
//! two 1D integrals by composite Simpson quadrature (256 intervals per unit
//! of radius), which is deterministic and accurate to f32 precision, so it
//! differs from pbrt-v4's estimate by that estimate's noise (about 1e-4
//! relative).

use std::sync::Arc;

use glam::Vec2;

use super::{read_radius, FilterSample, FilterSampler};
use crate::image::ops::windowed_sinc;
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result, SceneError};

/// The separable Lanczos filter.
#[derive(Clone, Debug)]
pub struct LanczosSincFilter {
    radius: Vec2,
    tau: f32,
    integral: f32,
    sampler: Arc<FilterSampler>,
}

/// `∫ w(x, r) dx` over `[-r, r]` by composite Simpson's rule.
fn windowed_sinc_integral(r: f32, tau: f32) -> f64 {
    let n = ((256.0 * r).ceil() as usize).max(2) * 2;
    let (a, h) = (-r as f64, 2.0 * r as f64 / n as f64);
    let w = |i: usize| windowed_sinc((a + i as f64 * h) as f32, r, tau) as f64;
    let interior: f64 = (1..n).map(|i| if i % 2 == 1 { 4.0 * w(i) } else { 2.0 * w(i) }).sum();
    (w(0) + interior + w(n)) * h / 3.0
}

impl LanczosSincFilter {
    /// `tau` must be non-zero.
    pub fn new(radius: Vec2, tau: f32) -> LanczosSincFilter {
        let sampler = Arc::new(FilterSampler::new(radius, |p| {
            windowed_sinc(p.x, radius.x, tau) * windowed_sinc(p.y, radius.y, tau)
        }));
        let integral = (windowed_sinc_integral(radius.x, tau) * windowed_sinc_integral(radius.y, tau)) as f32;
        LanczosSincFilter {
            radius,
            tau,
            integral,
            sampler,
        }
    }

    /// From the parameters above.
    pub fn create(params: &ParameterDictionary, loc: Option<&FileLoc>) -> Result<LanczosSincFilter> {
        let radius = read_radius(params, 4.0, true, loc)?;
        let tau = params.get_one_float("tau", 3.0)?;
        if tau == 0.0 || !tau.is_finite() {
            return Err(SceneError::new(
                params.loc("tau").or(loc),
                format!("\"tau\" must be a finite non-zero value (got {tau})"),
            ));
        }
        Ok(LanczosSincFilter::new(radius, tau))
    }

    pub fn radius(&self) -> Vec2 {
        self.radius
    }

    pub fn tau(&self) -> f32 {
        self.tau
    }

    #[inline]
    pub fn evaluate(&self, p: Vec2) -> f32 {
        windowed_sinc(p.x, self.radius.x, self.tau) * windowed_sinc(p.y, self.radius.y, self.tau)
    }

    #[inline]
    pub fn sample(&self, u: Vec2) -> FilterSample {
        self.sampler.sample(u)
    }

    pub fn integral(&self) -> f32 {
        self.integral
    }
}
