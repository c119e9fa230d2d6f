//! Transforms applied with floating-point error bounds (book §6.8.3–6.8.6;
//! pbrt-v4 `Transform::operator()` on `Point3fi`, `Vector3fi`, `Ray` and
//! `Bounds3f`), as free functions over [`Transform`] so that
//! `util::transform` stays free of geometry types. The `inverse_*` forms use
//! the stored inverse matrix directly (no copy of the transform).

use glam::Vec3;

use super::bounds3::{gamma, Bounds3f};
use super::interval::{Point3fi, Vector3fi};
use super::ray::Ray;
use crate::util::transform::Transform;

type M = [[f32; 4]; 4];

fn point_fi_m(m: &M, p: &Point3fi) -> Point3fi {
    let (x, y, z) = (p.x.midpoint(), p.y.midpoint(), p.z.midpoint());
    let row = |r: &[f32; 4]| (r[0] * x + r[1] * y) + (r[2] * z + r[3]);
    let (xp, yp, zp, wp) = (row(&m[0]), row(&m[1]), row(&m[2]), row(&m[3]));
    let g3 = gamma(3);
    let abs_row =
        |r: &[f32; 4]| (r[0] * x).abs() + (r[1] * y).abs() + (r[2] * z).abs() + r[3].abs();
    let mut err = Vec3::new(
        g3 * abs_row(&m[0]),
        g3 * abs_row(&m[1]),
        g3 * abs_row(&m[2]),
    );
    if !p.is_exact() {
        let e = p.error();
        let in_row = |r: &[f32; 4]| r[0].abs() * e.x + r[1].abs() * e.y + r[2].abs() * e.z;
        err += (g3 + 1.0) * Vec3::new(in_row(&m[0]), in_row(&m[1]), in_row(&m[2]));
    }
    let out = Point3fi::from_value_and_error(Vec3::new(xp, yp, zp), err);
    if wp == 1.0 {
        out
    } else {
        out.div_f(wp)
    }
}

fn vector_fi_m(m: &M, v: &Vector3fi) -> Vector3fi {
    let (x, y, z) = (v.x.midpoint(), v.y.midpoint(), v.z.midpoint());
    let row = |r: &[f32; 4]| r[0] * x + r[1] * y + r[2] * z;
    let g3 = gamma(3);
    let abs_row = |r: &[f32; 4]| (r[0] * x).abs() + (r[1] * y).abs() + (r[2] * z).abs();
    let mut err = Vec3::new(
        g3 * abs_row(&m[0]),
        g3 * abs_row(&m[1]),
        g3 * abs_row(&m[2]),
    );
    if !v.is_exact() {
        let e = v.error();
        let in_row = |r: &[f32; 4]| r[0].abs() * e.x + r[1].abs() * e.y + r[2].abs() * e.z;
        err += (g3 + 1.0) * Vec3::new(in_row(&m[0]), in_row(&m[1]), in_row(&m[2]));
    }
    Point3fi::from_value_and_error(Vec3::new(row(&m[0]), row(&m[1]), row(&m[2])), err)
}

fn point_m(m: &M, p: Vec3) -> Vec3 {
    let row = |r: &[f32; 4]| (r[0] * p.x + r[1] * p.y) + (r[2] * p.z + r[3]);
    let (xp, yp, zp, wp) = (row(&m[0]), row(&m[1]), row(&m[2]), row(&m[3]));
    let q = Vec3::new(xp, yp, zp);
    if wp == 1.0 {
        q
    } else {
        q / wp
    }
}

fn vector_m(m: &M, v: Vec3) -> Vec3 {
    let row = |r: &[f32; 4]| r[0] * v.x + r[1] * v.y + r[2] * v.z;
    Vec3::new(row(&m[0]), row(&m[1]), row(&m[2]))
}

/// Normals transform by the transpose of `mt` (pass the inverse matrix to
/// apply a transform to a normal).
fn normal_m(mt: &M, n: Vec3) -> Vec3 {
    Vec3::new(
        mt[0][0] * n.x + mt[1][0] * n.y + mt[2][0] * n.z,
        mt[0][1] * n.x + mt[1][1] * n.y + mt[2][1] * n.z,
        mt[0][2] * n.x + mt[1][2] * n.y + mt[2][2] * n.z,
    )
}

#[inline]
fn fwd(t: &Transform) -> &M {
    &t.matrix().m
}

#[inline]
fn inv(t: &Transform) -> &M {
    &t.inverse_matrix().m
}

/// `t` applied to a point with error bounds.
pub fn point_fi(t: &Transform, p: &Point3fi) -> Point3fi {
    point_fi_m(fwd(t), p)
}

/// The inverse of `t` applied to a point with error bounds.
pub fn inverse_point_fi(t: &Transform, p: &Point3fi) -> Point3fi {
    point_fi_m(inv(t), p)
}

/// `t` applied to a vector with error bounds.
pub fn vector_fi(t: &Transform, v: &Vector3fi) -> Vector3fi {
    vector_fi_m(fwd(t), v)
}

/// The inverse of `t` applied to a vector with error bounds.
pub fn inverse_vector_fi(t: &Transform, v: &Vector3fi) -> Vector3fi {
    vector_fi_m(inv(t), v)
}

/// The inverse of `t` applied to a point (same bracketing as
/// [`point_fi`], so the midpoint is the point it would give).
pub fn inverse_point(t: &Transform, p: Vec3) -> Vec3 {
    point_m(inv(t), p)
}

/// `t` applied to a point with [`point_fi`]'s bracketing.
pub fn point(t: &Transform, p: Vec3) -> Vec3 {
    point_m(fwd(t), p)
}

/// The inverse of `t` applied to a vector.
pub fn inverse_vector(t: &Transform, v: Vec3) -> Vec3 {
    vector_m(inv(t), v)
}

/// The inverse of `t` applied to a normal (by the transpose of the forward
/// matrix).
pub fn inverse_normal(t: &Transform, n: Vec3) -> Vec3 {
    normal_m(fwd(t), n)
}

fn ray_m(m: &M, r: &Ray, t_max: Option<&mut f32>) -> Ray {
    let o = point_fi_m(m, &Point3fi::exact(r.o));
    let d = vector_m(m, r.d);
    let mut origin = o.mid();
    // Move the origin to the edge of its error box along the direction, so
    // that the transformed ray never starts on the wrong side of a surface.
    let len2 = d.length_squared();
    if len2 > 0.0 {
        let dt = d.abs().dot(o.error()) / len2;
        origin += d * dt;
        if let Some(tm) = t_max {
            *tm -= dt;
        }
    }
    Ray {
        o: origin,
        d,
        time: r.time,
        medium: r.medium,
    }
}

/// `t` applied to a ray: the origin is offset past its rounding error
/// along the direction and `t_max`, if given, shortened to match.
pub fn ray(t: &Transform, r: &Ray, t_max: Option<&mut f32>) -> Ray {
    ray_m(fwd(t), r, t_max)
}

/// The inverse of `t` applied to a ray, as [`ray`].
pub fn inverse_ray(t: &Transform, r: &Ray, t_max: Option<&mut f32>) -> Ray {
    ray_m(inv(t), r, t_max)
}

/// The box bounding the eight transformed corners of `b`.
pub fn bounds(t: &Transform, b: &Bounds3f) -> Bounds3f {
    if b.is_empty() {
        return *b;
    }
    (0..8).fold(Bounds3f::EMPTY, |acc, i| {
        acc.union_point(point_m(fwd(t), b.corner(i)))
    })
}
