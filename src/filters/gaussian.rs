//! The Gaussian filter (pbrt-v4 `GaussianFilter`, book §8.8.3).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `xradius` | float | 1.5 | half-width in x (pixels) |
//! | `yradius` | float | 1.5 | half-width in y (pixels) |
//! | `sigma` | float | 0.5 | standard deviation (pbrt-v3's `alpha` 2) |
//!
//! `f = max(0, g(x) − g(r.x)) · max(0, g(y) − g(r.y))` with `g` the normal
//! density, so it falls to zero at the radius. Sampled through the
//! tabulated [`FilterSampler`]; the integral is in closed form with `erf`.

use std::sync::Arc;

use glam::Vec2;

use super::{read_radius, FilterSample, FilterSampler};
use crate::image::ops::gaussian;
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result, SceneError};

/// A truncated, shifted Gaussian.
#[derive(Clone, Debug)]
pub struct GaussianFilter {
    radius: Vec2,
    sigma: f32,
    exp_x: f32,
    exp_y: f32,
    sampler: Arc<FilterSampler>,
}

/// The error function, by its Maclaurin series in f64 (absolute error
/// below 1e-10 for |x| < 4; beyond, `erf` rounds to ±1 in f32 as
/// `erfc(4)` ≈ 1.5e-8).
pub(crate) fn erf(x: f64) -> f64 {
    if x.abs() >= 4.0 {
        return x.signum();
    }
    // erf x = 2/√π Σ (−1)ⁿ x^(2n+1) / (n! (2n+1))
    let x2 = x * x;
    let mut term = x; // (−1)ⁿ x^(2n+1) / n!
    let mut sum = x;
    for n in 1..200 {
        term *= -x2 / n as f64;
        let t = term / (2 * n + 1) as f64;
        sum += t;
        if t.abs() < 1e-17 * sum.abs() {
            break;
        }
    }
    sum * 2.0 / std::f64::consts::PI.sqrt()
}

/// `∫ g(x; μ, σ) dx` over `[x0, x1]` (pbrt-v4 `GaussianIntegral`).
fn gaussian_integral(x0: f32, x1: f32, mu: f32, sigma: f32) -> f64 {
    let s = sigma as f64 * std::f64::consts::SQRT_2;
    0.5 * (erf((mu as f64 - x0 as f64) / s) - erf((mu as f64 - x1 as f64) / s))
}

impl GaussianFilter {
    /// `sigma` must be positive.
    pub fn new(radius: Vec2, sigma: f32) -> GaussianFilter {
        let exp_x = gaussian(radius.x, 0.0, sigma);
        let exp_y = gaussian(radius.y, 0.0, sigma);
        let eval = move |p: Vec2| {
            (gaussian(p.x, 0.0, sigma) - exp_x).max(0.0) * (gaussian(p.y, 0.0, sigma) - exp_y).max(0.0)
        };
        let sampler = Arc::new(FilterSampler::new(radius, eval));
        GaussianFilter {
            radius,
            sigma,
            exp_x,
            exp_y,
            sampler,
        }
    }

    /// From the parameters above.
    pub fn create(params: &ParameterDictionary, loc: Option<&FileLoc>) -> Result<GaussianFilter> {
        let radius = read_radius(params, 1.5, true, loc)?;
        let sigma = params.get_one_float("sigma", 0.5)?;
        if !(sigma > 0.0 && sigma.is_finite()) {
            return Err(SceneError::new(
                params.loc("sigma").or(loc),
                format!("\"sigma\" must be a finite positive value (got {sigma})"),
            ));
        }
        Ok(GaussianFilter::new(radius, sigma))
    }

    pub fn radius(&self) -> Vec2 {
        self.radius
    }

    pub fn sigma(&self) -> f32 {
        self.sigma
    }

    #[inline]
    pub fn evaluate(&self, p: Vec2) -> f32 {
        (gaussian(p.x, 0.0, self.sigma) - self.exp_x).max(0.0)
            * (gaussian(p.y, 0.0, self.sigma) - self.exp_y).max(0.0)
    }

    #[inline]
    pub fn sample(&self, u: Vec2) -> FilterSample {
        self.sampler.sample(u)
    }

    /// Per axis: the Gaussian's mass in `[-r, r]` minus the subtracted
    /// constant `g(r)` times the width.
    pub fn integral(&self) -> f32 {
        let axis = |r: f32, e: f32| gaussian_integral(-r, r, 0.0, self.sigma) - 2.0 * r as f64 * e as f64;
        (axis(self.radius.x, self.exp_x) * axis(self.radius.y, self.exp_y)) as f32
    }
}

#[cfg(test)]
mod tests {
    use super::erf;

    #[test]
    fn erf_matches_published_values() {
        // Abramowitz & Stegun, Table 7.1.
        for (x, v) in [(0.5, 0.520_499_877_8), (1.0, 0.842_700_792_9), (2.0, 0.995_322_265_0), (3.0, 0.999_977_909_5)] {
            assert!((erf(x) - v).abs() < 1e-9, "erf({x}) = {}", erf(x));
            assert!((erf(-x) + v).abs() < 1e-9);
        }
        assert_eq!(erf(0.0), 0.0);
    }
}
