//! The box filter (pbrt-v4 `BoxFilter`, book §8.8.2).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `xradius` | float | 0.5 | half-width in x (pixels) |
//! | `yradius` | float | 0.5 | half-width in y (pixels) |
//!
//! `f = 1` inside the (closed) box; sampled uniformly with weight 1;
//! integral `2·xradius · 2·yradius`.

use glam::Vec2;

use super::{read_radius, FilterSample};
use crate::geometry::vecmath::lerp;
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result};

/// A constant filter over `[-r.x, r.x] × [-r.y, r.y]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BoxFilter {
    radius: Vec2,
}

impl BoxFilter {
    pub fn new(radius: Vec2) -> BoxFilter {
        BoxFilter { radius }
    }

    /// From the parameters above.
    pub fn create(params: &ParameterDictionary, loc: Option<&FileLoc>) -> Result<BoxFilter> {
        Ok(BoxFilter::new(read_radius(params, 0.5, false, loc)?))
    }

    pub fn radius(&self) -> Vec2 {
        self.radius
    }

    #[inline]
    pub fn evaluate(&self, p: Vec2) -> f32 {
        if p.x.abs() <= self.radius.x && p.y.abs() <= self.radius.y {
            1.0
        } else {
            0.0
        }
    }

    #[inline]
    pub fn sample(&self, u: Vec2) -> FilterSample {
        let p = Vec2::new(lerp(u.x, -self.radius.x, self.radius.x), lerp(u.y, -self.radius.y, self.radius.y));
        FilterSample { p, weight: 1.0 }
    }

    pub fn integral(&self) -> f32 {
        2.0 * self.radius.x * 2.0 * self.radius.y
    }
}
