//! Geometry of scattering in the local shading frame, where the surface
//! normal is +z (book §9.1 and §9.3; pbrt-v4 `util/vecmath.h` spherical
//! helpers and `util/scattering.h` `Reflect`/`Refract`).
//!
//! Directions point away from the surface; `cos θ` is a direction's `z`.

use glam::Vec3;

/// `cos θ` of a local direction.
#[inline]
pub fn cos_theta(w: Vec3) -> f32 {
    w.z
}

/// `cos² θ`.
#[inline]
pub fn cos2_theta(w: Vec3) -> f32 {
    w.z * w.z
}

/// `|cos θ|`.
#[inline]
pub fn abs_cos_theta(w: Vec3) -> f32 {
    w.z.abs()
}

/// `sin² θ`, never negative.
#[inline]
pub fn sin2_theta(w: Vec3) -> f32 {
    (1.0 - cos2_theta(w)).max(0.0)
}

/// `sin θ`.
#[inline]
pub fn sin_theta(w: Vec3) -> f32 {
    sin2_theta(w).sqrt()
}

/// `tan θ` (infinite at grazing directions).
#[inline]
pub fn tan_theta(w: Vec3) -> f32 {
    sin_theta(w) / cos_theta(w)
}

/// `tan² θ` (infinite at grazing directions).
#[inline]
pub fn tan2_theta(w: Vec3) -> f32 {
    sin2_theta(w) / cos2_theta(w)
}

/// `cos φ`; 1 along the normal, where φ is undefined.
#[inline]
pub fn cos_phi(w: Vec3) -> f32 {
    let s = sin_theta(w);
    if s == 0.0 {
        1.0
    } else {
        (w.x / s).clamp(-1.0, 1.0)
    }
}

/// `sin φ`; 0 along the normal.
#[inline]
pub fn sin_phi(w: Vec3) -> f32 {
    let s = sin_theta(w);
    if s == 0.0 {
        0.0
    } else {
        (w.y / s).clamp(-1.0, 1.0)
    }
}

/// Whether two local directions lie on the same side of the surface.
#[inline]
pub fn same_hemisphere(w: Vec3, wp: Vec3) -> bool {
    w.z * wp.z > 0.0
}

/// `wo` mirrored about the unit vector `n`.
#[inline]
pub fn reflect(wo: Vec3, n: Vec3) -> Vec3 {
    -wo + 2.0 * wo.dot(n) * n
}

/// The direction `wi` refracts into across an interface with normal `n`
/// and relative index of refraction `eta` (inside over outside, where
/// "outside" is the side `n` points to), and the relative index along the
/// ray (`eta`, or `1/eta` when `wi` arrives from the inside). `None` on
/// total internal reflection. Snell's law, book §9.3.2.
#[inline]
pub fn refract(wi: Vec3, n: Vec3, eta: f32) -> Option<(Vec3, f32)> {
    let mut cos_theta_i = n.dot(wi);
    let (mut eta, mut n) = (eta, n);
    if cos_theta_i < 0.0 {
        eta = 1.0 / eta;
        cos_theta_i = -cos_theta_i;
        n = -n;
    }
    let sin2_theta_i = (1.0 - cos_theta_i * cos_theta_i).max(0.0);
    let sin2_theta_t = sin2_theta_i / (eta * eta);
    if sin2_theta_t >= 1.0 {
        return None;
    }
    let cos_theta_t = (1.0 - sin2_theta_t).sqrt();
    let wt = -wi / eta + (cos_theta_i / eta - cos_theta_t) * n;
    Some((wt, eta))
}
