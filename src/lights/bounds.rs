//! Bounds on a light's emission for the light BVH (book §12.6.3; pbrt-v4
//! `LightBounds` in `lights.h`, `LightBounds::Importance` in `lights.cpp`):
//! a box around the emitter, the power `phi`, a cone of principal emission
//! directions (`w`, `cos_theta_o`) and the spread past it (`cos_theta_e`).
//!
//! [`importance`] is the conservative estimate of the light's contribution
//! at a point (Conty Estevez and Kulla 2018, as modified by pbrt-v4); the
//! BVH sampler evaluates it on quantised bounds, so it takes its inputs
//! piecewise.

use glam::Vec3;

use crate::geometry::vecmath::safe_sqrt;
use crate::geometry::{Bounds3f, DirectionCone};

/// Emission bounds of one light or a group of lights.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightBounds {
    pub bounds: Bounds3f,
    /// Emitted power (an upper bound over wavelengths).
    pub phi: f32,
    /// Principal emission direction (unit).
    pub w: Vec3,
    /// Cosine of the spread of the principal directions around `w`.
    pub cos_theta_o: f32,
    /// Cosine of the angle past `θ_o` to which emission extends.
    pub cos_theta_e: f32,
    /// Whether emission goes both ways along the directions.
    pub two_sided: bool,
}

impl Default for LightBounds {
    /// No light: zero power and an empty box (the identity of [`LightBounds::union`]).
    fn default() -> LightBounds {
        LightBounds {
            bounds: Bounds3f::EMPTY,
            phi: 0.0,
            w: Vec3::Z,
            cos_theta_o: 1.0,
            cos_theta_e: 1.0,
            two_sided: false,
        }
    }
}

impl LightBounds {
    /// `w` is normalised here.
    pub fn new(
        bounds: Bounds3f,
        w: Vec3,
        phi: f32,
        cos_theta_o: f32,
        cos_theta_e: f32,
        two_sided: bool,
    ) -> LightBounds {
        LightBounds {
            bounds,
            phi,
            w: w.normalize(),
            cos_theta_o,
            cos_theta_e,
            two_sided,
        }
    }

    pub fn centroid(&self) -> Vec3 {
        (self.bounds.min + self.bounds.max) / 2.0
    }

    /// The importance of the bounded lights at point `p` with surface
    /// normal `n` (zero for a point in a medium).
    pub fn importance(&self, p: Vec3, n: Vec3) -> f32 {
        importance(
            &self.bounds,
            self.w,
            self.phi,
            self.cos_theta_o,
            self.cos_theta_e,
            self.two_sided,
            p,
            n,
        )
    }

    /// Bounds of both (pbrt-v4 `Union`): a zero-power side is ignored.
    pub fn union(&self, b: &LightBounds) -> LightBounds {
        if self.phi == 0.0 {
            return *b;
        }
        if b.phi == 0.0 {
            return *self;
        }
        let cone = DirectionCone::new(self.w, self.cos_theta_o)
            .union(&DirectionCone::new(b.w, b.cos_theta_o));
        LightBounds::new(
            self.bounds.union(&b.bounds),
            cone.w,
            self.phi + b.phi,
            cone.cos_theta,
            self.cos_theta_e.min(b.cos_theta_e),
            self.two_sided || b.two_sided,
        )
    }
}

/// cos(θa − θb), or 1 when θa < θb (the angle difference clamped at 0).
#[inline]
fn cos_sub_clamped(sin_a: f32, cos_a: f32, sin_b: f32, cos_b: f32) -> f32 {
    if cos_a > cos_b {
        1.0
    } else {
        cos_a * cos_b + sin_a * sin_b
    }
}

/// sin(θa − θb), or 0 when θa < θb.
#[inline]
fn sin_sub_clamped(sin_a: f32, cos_a: f32, sin_b: f32, cos_b: f32) -> f32 {
    if cos_a > cos_b {
        0.0
    } else {
        sin_a * cos_b - cos_a * sin_b
    }
}

/// The importance function of pbrt-v4 (`LightBounds::Importance`, book
/// §12.6.3): `phi · cos θ' / d²` where θ' is the smallest angle between
/// the emission cone and the direction to `p` over the box, zero past
/// `θ_o + θ_e`; at a surface (`n` non-zero) also times the clamped cosine
/// at the receiver. `d²` is clamped below by half the box diagonal's length,
/// as pbrt-v4 does.
#[allow(clippy::too_many_arguments)]
pub fn importance(
    bounds: &Bounds3f,
    w: Vec3,
    phi: f32,
    cos_theta_o: f32,
    cos_theta_e: f32,
    two_sided: bool,
    p: Vec3,
    n: Vec3,
) -> f32 {
    let pc = (bounds.min + bounds.max) / 2.0;
    let d2 = p.distance_squared(pc).max(bounds.diagonal().length() / 2.0);

    let wi = (p - pc).normalize();
    let mut cos_theta_w = w.dot(wi);
    if two_sided {
        cos_theta_w = cos_theta_w.abs();
    }
    let sin_theta_w = safe_sqrt(1.0 - cos_theta_w * cos_theta_w);

    let cos_theta_b = DirectionCone::bound_subtended_directions(bounds, p).cos_theta;
    let sin_theta_b = safe_sqrt(1.0 - cos_theta_b * cos_theta_b);

    let sin_theta_o = safe_sqrt(1.0 - cos_theta_o * cos_theta_o);
    let cos_theta_x = cos_sub_clamped(sin_theta_w, cos_theta_w, sin_theta_o, cos_theta_o);
    let sin_theta_x = sin_sub_clamped(sin_theta_w, cos_theta_w, sin_theta_o, cos_theta_o);
    let cos_theta_p = cos_sub_clamped(sin_theta_x, cos_theta_x, sin_theta_b, cos_theta_b);
    if cos_theta_p <= cos_theta_e {
        return 0.0;
    }

    let mut imp = phi * cos_theta_p / d2;
    if n != Vec3::ZERO {
        let cos_theta_i = wi.dot(n).abs();
        let sin_theta_i = safe_sqrt(1.0 - cos_theta_i * cos_theta_i);
        imp *= cos_sub_clamped(sin_theta_i, cos_theta_i, sin_theta_b, cos_theta_b);
    }
    // Also maps NaN (p at the centre of a point light) to 0.
    if imp > 0.0 {
        imp
    } else {
        0.0
    }
}
