//! Floating-point and vector helpers that shapes, sampling and interactions
//! share (pbrt-v4 `util/float.h`, `util/math.h`, `util/vecmath.h`): next
//! representable floats, directed rounding for interval arithmetic, the
//! error-free `difference_of_products`, safe inverse trigonometry, the
//! accurate cross product, coordinate systems, spherical geometry and the
//! quadratic solver.
//!
//! Points, vectors and normals are `glam::Vec3`; 2D points are `glam::Vec2`.

use glam::{Vec2, Vec3};
use std::f32::consts::PI;

// ---------------------------------------------------------------------------
// Floats

/// The next float above `v` (pbrt-v4 `NextFloatUp`): +inf and NaN stay, -0
/// goes to the smallest positive value's neighbour through +0.
#[inline]
pub fn next_float_up(v: f32) -> f32 {
    if v.is_nan() || (v.is_infinite() && v > 0.0) {
        return v;
    }
    let v = if v == -0.0 { 0.0 } else { v };
    let bits = v.to_bits();
    let bits = if v >= 0.0 { bits + 1 } else { bits - 1 };
    f32::from_bits(bits)
}

/// The next float below `v` (pbrt-v4 `NextFloatDown`); -inf and NaN stay.
#[inline]
pub fn next_float_down(v: f32) -> f32 {
    if v.is_nan() || (v.is_infinite() && v < 0.0) {
        return v;
    }
    let v = if v == 0.0 { -0.0 } else { v };
    let bits = v.to_bits();
    let bits = if v > 0.0 { bits - 1 } else { bits + 1 };
    f32::from_bits(bits)
}

/// `a + b` rounded towards +inf (conservatively: one float up, as
/// pbrt-v4 does on the CPU).
#[inline]
pub fn add_round_up(a: f32, b: f32) -> f32 {
    next_float_up(a + b)
}
#[inline]
pub fn add_round_down(a: f32, b: f32) -> f32 {
    next_float_down(a + b)
}
#[inline]
pub fn sub_round_up(a: f32, b: f32) -> f32 {
    add_round_up(a, -b)
}
#[inline]
pub fn sub_round_down(a: f32, b: f32) -> f32 {
    add_round_down(a, -b)
}
#[inline]
pub fn mul_round_up(a: f32, b: f32) -> f32 {
    next_float_up(a * b)
}
#[inline]
pub fn mul_round_down(a: f32, b: f32) -> f32 {
    next_float_down(a * b)
}
#[inline]
pub fn div_round_up(a: f32, b: f32) -> f32 {
    next_float_up(a / b)
}
#[inline]
pub fn div_round_down(a: f32, b: f32) -> f32 {
    next_float_down(a / b)
}
#[inline]
pub fn sqrt_round_up(a: f32) -> f32 {
    next_float_up(a.sqrt())
}
/// Square root rounded down, never below 0.
#[inline]
pub fn sqrt_round_down(a: f32) -> f32 {
    next_float_down(a.sqrt()).max(0.0)
}

/// `a b - c d` with one rounding's worth of error, using the FMA trick of
/// Kahan (pbrt-v4 `DifferenceOfProducts`, book §B.2.9).
#[inline]
pub fn difference_of_products(a: f32, b: f32, c: f32, d: f32) -> f32 {
    let cd = c * d;
    let dop = a.mul_add(b, -cd);
    let err = (-c).mul_add(d, cd);
    dop + err
}

/// `a b + c d` computed as [`difference_of_products`] is.
#[inline]
pub fn sum_of_products(a: f32, b: f32, c: f32, d: f32) -> f32 {
    let cd = c * d;
    let sop = a.mul_add(b, cd);
    let err = c.mul_add(d, -cd);
    sop + err
}

/// `a v - c w` per component with [`difference_of_products`].
#[inline]
pub fn difference_of_products_v(a: f32, v: Vec3, c: f32, w: Vec3) -> Vec3 {
    Vec3::new(
        difference_of_products(a, v.x, c, w.x),
        difference_of_products(a, v.y, c, w.y),
        difference_of_products(a, v.z, c, w.z),
    )
}

#[inline]
pub fn lerp(t: f32, a: f32, b: f32) -> f32 {
    (1.0 - t) * a + t * b
}

#[inline]
pub fn lerp3(t: f32, a: Vec3, b: Vec3) -> Vec3 {
    (1.0 - t) * a + t * b
}

#[inline]
pub fn lerp2(t: f32, a: Vec2, b: Vec2) -> Vec2 {
    (1.0 - t) * a + t * b
}

/// `x` clamped to `[lo, hi]`; NaN stays NaN (unlike `f32::clamp` this never
/// panics on a bad range).
#[inline]
pub fn clamp(x: f32, lo: f32, hi: f32) -> f32 {
    if x < lo {
        lo
    } else if x > hi {
        hi
    } else {
        x
    }
}

#[inline]
pub fn safe_sqrt(x: f32) -> f32 {
    x.max(0.0).sqrt()
}

#[inline]
pub fn safe_asin(x: f32) -> f32 {
    clamp(x, -1.0, 1.0).asin()
}

#[inline]
pub fn safe_acos(x: f32) -> f32 {
    clamp(x, -1.0, 1.0).acos()
}

/// The error bound `n ε / (1 - n ε)` (re-exported from `bounds3`).
pub use super::bounds3::gamma;

/// Real roots of `a t² + b t + c` in increasing order (pbrt-v4's float
/// `Quadratic`: a linear equation when `a` is 0, the discriminant by
/// [`difference_of_products`], and the numerically stable root pairing).
pub fn quadratic(a: f32, b: f32, c: f32) -> Option<(f32, f32)> {
    if a == 0.0 {
        if b == 0.0 {
            return None;
        }
        let t = -c / b;
        return Some((t, t));
    }
    let discrim = difference_of_products(b, b, 4.0 * a, c);
    if discrim < 0.0 {
        return None;
    }
    let root = discrim.sqrt();
    let q = -0.5 * (b + root.copysign(b));
    let (t0, t1) = (q / a, c / q);
    Some(if t0 > t1 { (t1, t0) } else { (t0, t1) })
}

// ---------------------------------------------------------------------------
// Vectors

/// The cross product with each component by [`difference_of_products`]
/// (pbrt-v4's `Cross`, more accurate than the plain formula).
#[inline]
pub fn cross(v: Vec3, w: Vec3) -> Vec3 {
    Vec3::new(
        difference_of_products(v.y, w.z, v.z, w.y),
        difference_of_products(v.z, w.x, v.x, w.z),
        difference_of_products(v.x, w.y, v.y, w.x),
    )
}

/// `v` flipped, if needed, into the hemisphere of `w`.
#[inline]
pub fn face_forward(v: Vec3, w: Vec3) -> Vec3 {
    if v.dot(w) < 0.0 {
        -v
    } else {
        v
    }
}

/// The angle between two unit vectors, accurate for nearly parallel and
/// nearly opposite ones (pbrt-v4 `AngleBetween`).
#[inline]
pub fn angle_between(v1: Vec3, v2: Vec3) -> f32 {
    if v1.dot(v2) < 0.0 {
        PI - 2.0 * safe_asin((v1 + v2).length() / 2.0)
    } else {
        2.0 * safe_asin((v2 - v1).length() / 2.0)
    }
}

/// `v` minus its component along the unit vector `w`.
#[inline]
pub fn gram_schmidt(v: Vec3, w: Vec3) -> Vec3 {
    v - v.dot(w) * w
}

/// Two unit vectors that with the unit vector `v1` form an orthonormal
/// basis (Duff et al. 2017, as pbrt-v4 `CoordinateSystem`).
#[inline]
pub fn coordinate_system(v1: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f32.copysign(v1.z);
    let a = -1.0 / (sign + v1.z);
    let b = v1.x * v1.y * a;
    (
        Vec3::new(1.0 + sign * v1.x * v1.x * a, sign * b, -sign * v1.x),
        Vec3::new(b, sign + v1.y * v1.y * a, -v1.y),
    )
}

/// The unit vector at polar angle θ (given by its sine and cosine) and
/// azimuth φ about +z.
#[inline]
pub fn spherical_direction(sin_theta: f32, cos_theta: f32, phi: f32) -> Vec3 {
    let s = clamp(sin_theta, -1.0, 1.0);
    Vec3::new(s * phi.cos(), s * phi.sin(), clamp(cos_theta, -1.0, 1.0))
}

#[inline]
pub fn spherical_theta(v: Vec3) -> f32 {
    safe_acos(v.z)
}

/// The azimuth of `v` in `[0, 2π)`.
#[inline]
pub fn spherical_phi(v: Vec3) -> f32 {
    let p = v.y.atan2(v.x);
    if p < 0.0 {
        p + 2.0 * PI
    } else {
        p
    }
}

/// Solid angle of the spherical triangle with unit-vector vertices
/// (Van Oosterom and Strackee 1983, as pbrt-v4 `SphericalTriangleArea`).
pub fn spherical_triangle_area(a: Vec3, b: Vec3, c: Vec3) -> f32 {
    (2.0 * a
        .dot(cross(b, c))
        .atan2(1.0 + a.dot(b) + a.dot(c) + b.dot(c)))
    .abs()
}

/// Solid angle of the spherical quadrilateral with unit-vector vertices in
/// order around it: the sum of its interior angles minus 2π.
pub fn spherical_quad_area(a: Vec3, b: Vec3, c: Vec3, d: Vec3) -> f32 {
    let (axb, bxc, cxd, dxa) = (cross(a, b), cross(b, c), cross(c, d), cross(d, a));
    if [axb, bxc, cxd, dxa]
        .iter()
        .any(|v| v.length_squared() == 0.0)
    {
        return 0.0;
    }
    let (axb, bxc, cxd, dxa) = (
        axb.normalize(),
        bxc.normalize(),
        cxd.normalize(),
        dxa.normalize(),
    );
    let alpha = angle_between(dxa, -axb);
    let beta = angle_between(axb, -bxc);
    let gamma = angle_between(bxc, -cxd);
    let delta = angle_between(cxd, -dxa);
    (alpha + beta + gamma + delta - 2.0 * PI).abs()
}

/// The largest absolute component.
#[inline]
pub fn max_abs_component(v: Vec3) -> f32 {
    v.abs().max_element()
}

/// Index (0, 1, 2) of the largest component (x wins ties, then y).
#[inline]
pub fn max_component_index(v: Vec3) -> usize {
    if v.x > v.y {
        if v.x > v.z {
            0
        } else {
            2
        }
    } else if v.y > v.z {
        1
    } else {
        2
    }
}

/// `(u, v)` of the point `p` in the bilinear map of the 2D quad whose
/// corners are given in parametric order `v00, v10, v01, v11`
/// (Quílez's inverse bilinear interpolation, as pbrt-v4 `InvertBilinear`).
pub fn invert_bilinear(p: Vec2, vert: [Vec2; 4]) -> Vec2 {
    let (a, b, c, d) = (vert[0], vert[1], vert[3], vert[2]);
    let e = b - a;
    let f = d - a;
    let g = (a - b) + (c - d);
    let h = p - a;
    let cross2 = |a: Vec2, b: Vec2| difference_of_products(a.x, b.y, a.y, b.x);
    let k2 = cross2(g, f);
    let k1 = cross2(e, f) + cross2(h, g);
    let k0 = cross2(h, e);
    // Parallel edges: the equation is linear.
    if k2.abs() < 0.001 {
        if (e.x * k1 - g.x * k0).abs() < 1e-5 {
            return Vec2::new((h.y * k1 + f.y * k0) / (e.y * k1 - g.y * k0), -k0 / k1);
        }
        return Vec2::new((h.x * k1 + f.x * k0) / (e.x * k1 - g.x * k0), -k0 / k1);
    }
    let Some((v0, v1)) = quadratic(k2, k1, k0) else {
        return Vec2::ZERO;
    };
    let u = (h.x - f.x * v0) / (e.x + g.x * v0);
    if !(0.0..=1.0).contains(&u) || !(0.0..=1.0).contains(&v0) {
        return Vec2::new((h.x - f.x * v1) / (e.x + g.x * v1), v1);
    }
    Vec2::new(u, v0)
}

/// The 3×3 rotation taking unit vector `from` to unit vector `to`, by two
/// reflections (Möller and Hughes 1999, as pbrt-v4 `RotateFromTo`); rows of
/// the matrix.
pub fn rotate_from_to(from: Vec3, to: Vec3) -> [Vec3; 3] {
    let refl = if from.x.abs() < 0.72 && to.x.abs() < 0.72 {
        Vec3::X
    } else if from.y.abs() < 0.72 && to.y.abs() < 0.72 {
        Vec3::Y
    } else {
        Vec3::Z
    };
    let u = refl - from;
    let v = refl - to;
    let (uu, vv, uv) = (u.dot(u), v.dot(v), u.dot(v));
    let mut r = [Vec3::ZERO; 3];
    for (i, row) in r.iter_mut().enumerate() {
        for j in 0..3 {
            let id = if i == j { 1.0 } else { 0.0 };
            row[j] = id - 2.0 / uu * u[i] * u[j] - 2.0 / vv * v[i] * v[j]
                + 4.0 * uv / (uu * vv) * v[i] * u[j];
        }
    }
    r
}

/// Applies a 3×3 matrix given by its rows.
#[inline]
pub fn mul_rows(r: &[Vec3; 3], v: Vec3) -> Vec3 {
    Vec3::new(r[0].dot(v), r[1].dot(v), r[2].dot(v))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn next_float() {
        assert_eq!(next_float_up(1.0), 1.0 + f32::EPSILON);
        assert_eq!(next_float_down(1.0), 1.0 - f32::EPSILON / 2.0);
        assert!(next_float_up(-0.0) > 0.0);
        assert!(next_float_down(0.0) < 0.0);
        assert_eq!(next_float_up(f32::INFINITY), f32::INFINITY);
        assert_eq!(next_float_down(f32::NEG_INFINITY), f32::NEG_INFINITY);
        assert_eq!(next_float_up(-1.0), -1.0 + f32::EPSILON / 2.0);
    }

    #[test]
    fn dop_is_accurate() {
        // 4097² - 4095·4097 = 8194 exactly; both products exceed 2^24, so
        // the plain f32 formula rounds them.
        let (x, y) = (4097.0f32, 4095.0f32);
        assert_eq!(difference_of_products(x, x, y, x), 8194.0);
        assert_eq!(sum_of_products(x, x, -y, x), 8194.0);
    }

    #[test]
    fn quadratic_roots() {
        let (t0, t1) = quadratic(1.0, -3.0, 2.0).unwrap();
        assert_eq!((t0, t1), (1.0, 2.0));
        assert!(quadratic(1.0, 0.0, 1.0).is_none());
        assert_eq!(quadratic(0.0, 2.0, -4.0), Some((2.0, 2.0)));
    }

    #[test]
    fn rotation_takes_from_to_to() {
        let from = Vec3::new(0.3, -0.5, 0.8).normalize();
        let to = Vec3::new(-0.9, 0.1, 0.2).normalize();
        let r = rotate_from_to(from, to);
        assert!((mul_rows(&r, from) - to).length() < 1e-5);
    }
}
