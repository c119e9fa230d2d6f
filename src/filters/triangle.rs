//! The triangle (tent) filter (pbrt-v4 `TriangleFilter`, book §8.8.5).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `xradius` | float | 2 | half-width in x (pixels) |
//! | `yradius` | float | 2 | half-width in y (pixels) |
//!
//! `f = max(0, r.x − |x|) · max(0, r.y − |y|)`; sampled exactly (a tent per
//! axis, weight 1); integral `r.x² · r.y²`.

use glam::Vec2;

use super::{read_radius, FilterSample};
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result};
use crate::util::sampling::{sample_discrete, sample_linear};

/// A separable tent over `[-r.x, r.x] × [-r.y, r.y]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleFilter {
    radius: Vec2,
}

/// A sample of the tent `max(0, r − |x|)` (pbrt-v4 `SampleTent`): pick a
/// half with probability 1/2, then a linear density on it.
pub fn sample_tent(u: f32, r: f32) -> f32 {
    match sample_discrete(&[0.5, 0.5], u) {
        Some((0, _, u)) => -r + r * sample_linear(u, 0.0, 1.0),
        Some((_, _, u)) => r * sample_linear(u, 1.0, 0.0),
        None => 0.0,
    }
}

impl TriangleFilter {
    pub fn new(radius: Vec2) -> TriangleFilter {
        TriangleFilter { radius }
    }

    /// From the parameters above.
    pub fn create(params: &ParameterDictionary, loc: Option<&FileLoc>) -> Result<TriangleFilter> {
        Ok(TriangleFilter::new(read_radius(params, 2.0, false, loc)?))
    }

    pub fn radius(&self) -> Vec2 {
        self.radius
    }

    #[inline]
    pub fn evaluate(&self, p: Vec2) -> f32 {
        (self.radius.x - p.x.abs()).max(0.0) * (self.radius.y - p.y.abs()).max(0.0)
    }

    #[inline]
    pub fn sample(&self, u: Vec2) -> FilterSample {
        FilterSample {
            p: Vec2::new(sample_tent(u.x, self.radius.x), sample_tent(u.y, self.radius.y)),
            weight: 1.0,
        }
    }

    pub fn integral(&self) -> f32 {
        self.radius.x * self.radius.x * self.radius.y * self.radius.y
    }
}
