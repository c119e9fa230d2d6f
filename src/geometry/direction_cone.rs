//! Cones of directions (pbrt-v4 `DirectionCone`, book §3.8.4): the normal
//! bounds a shape reports and light BVHs merge.

use glam::Vec3;
use std::f32::consts::PI;

use super::bounds3::Bounds3f;
use super::vecmath::{angle_between, mul_rows, safe_acos, safe_sqrt};

/// The directions within angle θ of the unit axis `w` (`cos_theta` = cos θ).
/// The empty cone has `cos_theta = +inf`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DirectionCone {
    pub w: Vec3,
    pub cos_theta: f32,
}

impl Default for DirectionCone {
    fn default() -> DirectionCone {
        DirectionCone::EMPTY
    }
}

impl DirectionCone {
    pub const EMPTY: DirectionCone = DirectionCone {
        w: Vec3::Z,
        cos_theta: f32::INFINITY,
    };

    /// The cone about `w` (normalised here) with the given cos θ.
    pub fn new(w: Vec3, cos_theta: f32) -> DirectionCone {
        DirectionCone {
            w: w.normalize(),
            cos_theta,
        }
    }

    /// The single direction `w`.
    pub fn from_direction(w: Vec3) -> DirectionCone {
        DirectionCone::new(w, 1.0)
    }

    /// Every direction.
    pub fn entire_sphere() -> DirectionCone {
        DirectionCone {
            w: Vec3::Z,
            cos_theta: -1.0,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.cos_theta == f32::INFINITY
    }

    /// Whether direction `w` (any length) lies in the cone.
    pub fn inside(&self, w: Vec3) -> bool {
        !self.is_empty() && self.w.dot(w.normalize()) >= self.cos_theta
    }

    /// The directions from `p` to the bounding sphere of `b` (everything
    /// when `p` is inside it).
    pub fn bound_subtended_directions(b: &Bounds3f, p: Vec3) -> DirectionCone {
        let (c, r) = b.bounding_sphere();
        let d2 = p.distance_squared(c);
        if d2 < r * r {
            return DirectionCone::entire_sphere();
        }
        let sin2 = r * r / d2;
        DirectionCone::new(c - p, safe_sqrt(1.0 - sin2))
    }

    /// The smallest cone holding both (pbrt-v4 `Union`).
    pub fn union(&self, b: &DirectionCone) -> DirectionCone {
        let a = self;
        if a.is_empty() {
            return *b;
        }
        if b.is_empty() {
            return *a;
        }
        let (theta_a, theta_b) = (safe_acos(a.cos_theta), safe_acos(b.cos_theta));
        let theta_d = angle_between(a.w, b.w);
        if (theta_d + theta_b).min(PI) <= theta_a {
            return *a;
        }
        if (theta_d + theta_a).min(PI) <= theta_b {
            return *b;
        }
        let theta_o = (theta_a + theta_d + theta_b) / 2.0;
        if theta_o >= PI {
            return DirectionCone::entire_sphere();
        }
        // Rotate a's axis towards b's by theta_o - theta_a.
        let theta_r = theta_o - theta_a;
        let wr = a.w.cross(b.w);
        if wr.length_squared() == 0.0 {
            return DirectionCone::entire_sphere();
        }
        let w = mul_rows(&rotation(theta_r, wr.normalize()), a.w);
        DirectionCone::new(w, theta_o.cos())
    }
}

/// Rotation by `theta` radians about the unit `axis` (Rodrigues), as rows.
fn rotation(theta: f32, axis: Vec3) -> [Vec3; 3] {
    let (s, c) = theta.sin_cos();
    let a = axis;
    [
        Vec3::new(
            a.x * a.x + (1.0 - a.x * a.x) * c,
            a.x * a.y * (1.0 - c) - a.z * s,
            a.x * a.z * (1.0 - c) + a.y * s,
        ),
        Vec3::new(
            a.x * a.y * (1.0 - c) + a.z * s,
            a.y * a.y + (1.0 - a.y * a.y) * c,
            a.y * a.z * (1.0 - c) - a.x * s,
        ),
        Vec3::new(
            a.x * a.z * (1.0 - c) - a.y * s,
            a.y * a.z * (1.0 - c) + a.x * s,
            a.z * a.z + (1.0 - a.z * a.z) * c,
        ),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn union_holds_both() {
        let a = DirectionCone::new(Vec3::X, (0.2f32).cos());
        let b = DirectionCone::new(Vec3::Y, (0.3f32).cos());
        let u = a.union(&b);
        // Closed form: half-angle (0.2 + π/2 + 0.3) / 2.
        let expect = (0.2 + std::f32::consts::FRAC_PI_2 + 0.3) / 2.0;
        assert!((safe_acos(u.cos_theta) - expect).abs() < 1e-5);
        for w in [
            Vec3::X,
            Vec3::Y,
            Vec3::new(1.0, 0.0, 0.2).normalize(),
            Vec3::new(0.0, 1.0, -0.29).normalize(),
        ] {
            assert!(u.inside(w), "{w}");
        }
        assert_eq!(DirectionCone::EMPTY.union(&a), a);
        assert!(a.union(&DirectionCone::from_direction(-Vec3::X)).cos_theta <= -1.0 + 1e-6);
    }
}
