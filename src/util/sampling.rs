//! Sampling functions (book appendix A and §6.5; pbrt-v4 `util/sampling.h`,
//! `util/sampling.cpp`): warps from `[0,1)²` to disks, spheres, cones,
//! triangles, spherical triangles (Arvo 1995) and spherical rectangles
//! (Ureña et al. 2013), the linear and bilinear densities used to fold a
//! cosine factor into light sampling, and piecewise-constant 1D and 2D
//! distributions. Each warp comes with its density and, where shapes or
//! tests need it, its inverse.
//!
//! The inverses of the spherical samplers are ours where pbrt-v4's lose
//! precision: for triangles, `u0` is the area of the sub-triangle
//! (a, b, c') by Van Oosterom and Strackee's formula over the whole (pbrt-v4
//! sums angles and rounds to 0 near a); for rectangles, `u0` is the solid
//! angle of the sub-rectangle left of the point over the whole and `u1`
//! inverts the monotone height map directly (pbrt-v4 picks between two
//! roots of a quadratic). Both follow from how the samplers are built.

use glam::{Vec2, Vec3};
use std::f32::consts::{FRAC_1_PI, FRAC_PI_2, FRAC_PI_4, PI};

use crate::geometry::frame::Frame;
use crate::geometry::vecmath::{
    angle_between, clamp, difference_of_products, gram_schmidt, lerp, safe_sqrt,
    spherical_direction, spherical_phi, spherical_triangle_area, sum_of_products,
};
use crate::util::rng::ONE_MINUS_EPSILON;

const INV_2PI: f32 = 0.5 * FRAC_1_PI;
const INV_4PI: f32 = 0.25 * FRAC_1_PI;

// ---------------------------------------------------------------------------
// Discrete, linear and bilinear

/// Picks index `i` with probability `weights[i] / sum`; returns the index,
/// its probability and `u` remapped to `[0,1)` within the chosen slot.
/// `None` when there are no weights or they sum to zero.
pub fn sample_discrete(weights: &[f32], u: f32) -> Option<(usize, f32, f32)> {
    let sum: f32 = weights.iter().sum();
    if weights.is_empty() || sum <= 0.0 {
        return None;
    }
    let mut up = u * sum;
    if up == sum {
        up = crate::geometry::vecmath::next_float_down(up);
    }
    let mut acc = 0.0;
    let mut i = 0;
    while i + 1 < weights.len() && acc + weights[i] <= up {
        acc += weights[i];
        i += 1;
    }
    let pmf = weights[i] / sum;
    let remapped = ((up - acc) / weights[i]).min(ONE_MINUS_EPSILON);
    Some((i, pmf, remapped))
}

/// Density on `[0,1]` proportional to the line from `a` at 0 to `b` at 1.
pub fn linear_pdf(x: f32, a: f32, b: f32) -> f32 {
    if !(0.0..=1.0).contains(&x) {
        return 0.0;
    }
    2.0 * lerp(x, a, b) / (a + b)
}

/// Samples [`linear_pdf`] by inverting its CDF in a cancellation-free form.
pub fn sample_linear(u: f32, a: f32, b: f32) -> f32 {
    if u == 0.0 && a == 0.0 {
        return 0.0;
    }
    let x = u * (a + b) / (a + lerp(u, a * a, b * b).sqrt());
    x.min(ONE_MINUS_EPSILON)
}

/// The `u` that [`sample_linear`] maps to `x` (its CDF).
pub fn invert_linear_sample(x: f32, a: f32, b: f32) -> f32 {
    x * (a * (2.0 - x) + b * x) / (a + b)
}

/// Density on `[0,1]²` proportional to the bilinear interpolation of the
/// corner weights `w = [w00, w10, w01, w11]`; uniform when they are all 0.
pub fn bilinear_pdf(p: Vec2, w: &[f32; 4]) -> f32 {
    if p.x < 0.0 || p.x > 1.0 || p.y < 0.0 || p.y > 1.0 {
        return 0.0;
    }
    let sum = w[0] + w[1] + w[2] + w[3];
    if sum == 0.0 {
        return 1.0;
    }
    4.0 * ((1.0 - p.x) * (1.0 - p.y) * w[0]
        + p.x * (1.0 - p.y) * w[1]
        + (1.0 - p.x) * p.y * w[2]
        + p.x * p.y * w[3])
        / sum
}

/// Samples [`bilinear_pdf`]: `y` from its marginal, then `x` given `y`.
pub fn sample_bilinear(u: Vec2, w: &[f32; 4]) -> Vec2 {
    let y = sample_linear(u.y, w[0] + w[1], w[2] + w[3]);
    let x = sample_linear(u.x, lerp(y, w[0], w[2]), lerp(y, w[1], w[3]));
    Vec2::new(x, y)
}

/// The `u` that [`sample_bilinear`] maps to `p`.
pub fn invert_bilinear_sample(p: Vec2, w: &[f32; 4]) -> Vec2 {
    Vec2::new(
        invert_linear_sample(p.x, lerp(p.y, w[0], w[2]), lerp(p.y, w[1], w[3])),
        invert_linear_sample(p.y, w[0] + w[1], w[2] + w[3]),
    )
}

// ---------------------------------------------------------------------------
// Disks, spheres, cones, triangles

/// Uniform barycentrics `[b0, b1, b2]` on a triangle (Heitz 2019's
/// area-preserving map, as pbrt-v4).
pub fn sample_uniform_triangle(u: Vec2) -> [f32; 3] {
    let (b0, b1) = if u.x < u.y {
        let b0 = u.x / 2.0;
        (b0, u.y - b0)
    } else {
        let b1 = u.y / 2.0;
        (u.x - b1, b1)
    };
    [b0, b1, 1.0 - b0 - b1]
}

/// The `u` that [`sample_uniform_triangle`] maps to barycentrics `b`.
pub fn invert_uniform_triangle_sample(b: [f32; 3]) -> Vec2 {
    if b[0] > b[1] {
        Vec2::new(b[0] + b[1], 2.0 * b[1])
    } else {
        Vec2::new(2.0 * b[0], b[1] + b[0])
    }
}

/// Uniform point on the unit disk by polar coordinates (`r = √u0`).
pub fn sample_uniform_disk_polar(u: Vec2) -> Vec2 {
    let r = u.x.sqrt();
    let theta = 2.0 * PI * u.y;
    Vec2::new(r * theta.cos(), r * theta.sin())
}

/// Uniform point on the unit disk by Shirley and Chiu's concentric map,
/// which keeps strata compact.
pub fn sample_uniform_disk_concentric(u: Vec2) -> Vec2 {
    let o = 2.0 * u - Vec2::ONE;
    if o.x == 0.0 && o.y == 0.0 {
        return Vec2::ZERO;
    }
    let (r, theta) = if o.x.abs() > o.y.abs() {
        (o.x, FRAC_PI_4 * (o.y / o.x))
    } else {
        (o.y, FRAC_PI_2 - FRAC_PI_4 * (o.x / o.y))
    };
    r * Vec2::new(theta.cos(), theta.sin())
}

/// The `u` that [`sample_uniform_disk_concentric`] maps to `p`.
pub fn invert_uniform_disk_concentric_sample(p: Vec2) -> Vec2 {
    let theta = p.y.atan2(p.x);
    let r = p.length();
    let mut uo = Vec2::ZERO;
    if theta.abs() < FRAC_PI_4 || theta.abs() > 3.0 * FRAC_PI_4 {
        let r = r.copysign(p.x);
        uo.x = r;
        uo.y = if p.x < 0.0 {
            if p.y < 0.0 {
                (PI + theta) * r / FRAC_PI_4
            } else {
                (theta - PI) * r / FRAC_PI_4
            }
        } else {
            theta * r / FRAC_PI_4
        };
    } else {
        let r = r.copysign(p.y);
        uo.y = r;
        uo.x = if p.y < 0.0 {
            -(FRAC_PI_2 + theta) * r / FRAC_PI_4
        } else {
            (FRAC_PI_2 - theta) * r / FRAC_PI_4
        };
    }
    (uo + Vec2::ONE) / 2.0
}

/// Uniform direction on the hemisphere about +z.
pub fn sample_uniform_hemisphere(u: Vec2) -> Vec3 {
    let z = u.x;
    let r = safe_sqrt(1.0 - z * z);
    let phi = 2.0 * PI * u.y;
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

pub fn uniform_hemisphere_pdf() -> f32 {
    INV_2PI
}

pub fn invert_uniform_hemisphere_sample(w: Vec3) -> Vec2 {
    Vec2::new(w.z, spherical_phi(w) / (2.0 * PI))
}

/// Uniform direction on the unit sphere.
pub fn sample_uniform_sphere(u: Vec2) -> Vec3 {
    let z = 1.0 - 2.0 * u.x;
    let r = safe_sqrt(1.0 - z * z);
    let phi = 2.0 * PI * u.y;
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

pub fn uniform_sphere_pdf() -> f32 {
    INV_4PI
}

pub fn invert_uniform_sphere_sample(w: Vec3) -> Vec2 {
    Vec2::new((1.0 - w.z) / 2.0, spherical_phi(w) / (2.0 * PI))
}

/// Cosine-weighted direction on the hemisphere about +z (Malley's method).
pub fn sample_cosine_hemisphere(u: Vec2) -> Vec3 {
    let d = sample_uniform_disk_concentric(u);
    Vec3::new(d.x, d.y, safe_sqrt(1.0 - d.x * d.x - d.y * d.y))
}

pub fn cosine_hemisphere_pdf(cos_theta: f32) -> f32 {
    cos_theta * FRAC_1_PI
}

pub fn invert_cosine_hemisphere_sample(w: Vec3) -> Vec2 {
    invert_uniform_disk_concentric_sample(Vec2::new(w.x, w.y))
}

/// Uniform direction in the cone of half-angle θmax about +z.
pub fn sample_uniform_cone(u: Vec2, cos_theta_max: f32) -> Vec3 {
    let cos_theta = (1.0 - u.x) + u.x * cos_theta_max;
    let sin_theta = safe_sqrt(1.0 - cos_theta * cos_theta);
    spherical_direction(sin_theta, cos_theta, u.y * 2.0 * PI)
}

pub fn uniform_cone_pdf(cos_theta_max: f32) -> f32 {
    1.0 / (2.0 * PI * (1.0 - cos_theta_max))
}

pub fn invert_uniform_cone_sample(w: Vec3, cos_theta_max: f32) -> Vec2 {
    Vec2::new(
        (w.z - 1.0) / (cos_theta_max - 1.0),
        spherical_phi(w) / (2.0 * PI),
    )
}

/// Multiple-importance-sampling weights (Veach 1997).
pub fn balance_heuristic(nf: i32, f_pdf: f32, ng: i32, g_pdf: f32) -> f32 {
    (nf as f32 * f_pdf) / (nf as f32 * f_pdf + ng as f32 * g_pdf)
}

pub fn power_heuristic(nf: i32, f_pdf: f32, ng: i32, g_pdf: f32) -> f32 {
    let (f, g) = (nf as f32 * f_pdf, ng as f32 * g_pdf);
    if f.is_infinite() {
        return 1.0;
    }
    f * f / (f * f + g * g)
}

// ---------------------------------------------------------------------------
// Spherical triangles (Arvo 1995)

/// The unit directions from `p` to the triangle's vertices and the three
/// interior angles; `None` when the triangle seen from `p` is degenerate.
struct SphericalTriangle {
    a: Vec3,
    b: Vec3,
    c: Vec3,
    alpha: f32,
    beta: f32,
    gamma: f32,
}

impl SphericalTriangle {
    fn new(v: &[Vec3; 3], p: Vec3) -> Option<SphericalTriangle> {
        let (a, b, c) = (v[0] - p, v[1] - p, v[2] - p);
        if [a, b, c].iter().any(|x| x.length_squared() == 0.0) {
            return None;
        }
        let (a, b, c) = (a.normalize(), b.normalize(), c.normalize());
        let (n_ab, n_bc, n_ca) = (a.cross(b), b.cross(c), c.cross(a));
        if [n_ab, n_bc, n_ca].iter().any(|x| x.length_squared() == 0.0) {
            return None;
        }
        let (n_ab, n_bc, n_ca) = (n_ab.normalize(), n_bc.normalize(), n_ca.normalize());
        Some(SphericalTriangle {
            a,
            b,
            c,
            alpha: angle_between(n_ab, -n_ca),
            beta: angle_between(n_bc, -n_ab),
            gamma: angle_between(n_ca, -n_bc),
        })
    }

    fn area(&self) -> f32 {
        self.alpha + self.beta + self.gamma - PI
    }
}

/// Samples the triangle `v` uniformly by the solid angle it subtends at `p`
/// (Arvo 1995). Returns barycentrics of the point hit in direction of the
/// sample and the density `1 / solid angle` (0 when the triangle is
/// degenerate as seen from `p`).
pub fn sample_spherical_triangle(v: &[Vec3; 3], p: Vec3, u: Vec2) -> ([f32; 3], f32) {
    let Some(t) = SphericalTriangle::new(v, p) else {
        return ([0.0; 3], 0.0);
    };
    let area = t.area();
    let pdf = if area <= 0.0 { 0.0 } else { 1.0 / area };
    // Choose the sub-triangle area A' uniformly, then the point c' on arc
    // ac that bounds a sub-triangle (a, b, c') of that area.
    let ap_pi = lerp(u.x, PI, t.alpha + t.beta + t.gamma);
    let (sin_alpha, cos_alpha) = t.alpha.sin_cos();
    let (sin_ap, cos_ap) = ap_pi.sin_cos();
    let sin_phi = sin_ap * cos_alpha - cos_ap * sin_alpha;
    let cos_phi = cos_ap * cos_alpha + sin_ap * sin_alpha;
    let k1 = cos_phi + cos_alpha;
    let k2 = sin_phi - sin_alpha * t.a.dot(t.b);
    let cos_bp = (k2 + difference_of_products(k2, cos_phi, k1, sin_phi) * cos_alpha)
        / (sum_of_products(k2, sin_phi, k1, cos_phi) * sin_alpha);
    // NaN when the triangle covers about a hemisphere; callers avoid it.
    let cos_bp = clamp(if cos_bp.is_nan() { 1.0 } else { cos_bp }, -1.0, 1.0);
    let sin_bp = safe_sqrt(1.0 - cos_bp * cos_bp);
    let cp = cos_bp * t.a + sin_bp * gram_schmidt(t.c, t.a).normalize();
    // Then a point on arc b c' with the right density.
    let cos_theta = 1.0 - u.y * (1.0 - cp.dot(t.b));
    let sin_theta = safe_sqrt(1.0 - cos_theta * cos_theta);
    let w = cos_theta * t.b + sin_theta * gram_schmidt(cp, t.b).normalize();
    (ray_triangle_barycentrics(v, p, w), pdf)
}

/// Barycentrics of where the ray `p + t w` meets the plane of `v`, clamped
/// into the triangle (Möller–Trumbore without the range tests).
fn ray_triangle_barycentrics(v: &[Vec3; 3], p: Vec3, w: Vec3) -> [f32; 3] {
    let e1 = v[1] - v[0];
    let e2 = v[2] - v[0];
    let s1 = w.cross(e2);
    let divisor = s1.dot(e1);
    if divisor == 0.0 {
        // A triangle covering (nearly) the whole hemisphere.
        return [1.0 / 3.0; 3];
    }
    let inv = 1.0 / divisor;
    let s = p - v[0];
    let mut b1 = clamp(s.dot(s1) * inv, 0.0, 1.0);
    let mut b2 = clamp(w.dot(s.cross(e1)) * inv, 0.0, 1.0);
    if b1 + b2 > 1.0 {
        let sum = b1 + b2;
        b1 /= sum;
        b2 /= sum;
    }
    [1.0 - b1 - b2, b1, b2]
}

/// The `u` that [`sample_spherical_triangle`] maps to direction `w` (after
/// Arvo's `SphTri.C`, with the sub-triangle area computed as noted below).
pub fn invert_spherical_triangle_sample(v: &[Vec3; 3], p: Vec3, w: Vec3) -> Vec2 {
    let Some(t) = SphericalTriangle::new(v, p) else {
        return Vec2::ZERO;
    };
    // c' is where the great circle through b and w meets arc ac.
    let mut cp = t.b.cross(w).cross(t.c.cross(t.a)).normalize();
    if cp.dot(t.a + t.c) < 0.0 {
        cp = -cp;
    }
    // The sub-triangle (a, b, c') holds fraction u0 of the area. Its area
    // by Van Oosterom and Strackee's formula stays accurate when it is
    // thin (pbrt-v4 sums its angles and rounds u0 to 0 within 0.1° of a).
    let u0 = spherical_triangle_area(t.a, t.b, cp) / t.area();
    let u1 = (1.0 - w.dot(t.b)) / (1.0 - cp.dot(t.b));
    Vec2::new(clamp(u0, 0.0, 1.0), clamp(u1, 0.0, 1.0))
}

// ---------------------------------------------------------------------------
// Spherical rectangles (Ureña, Fajardo and King 2013)

/// A rectangle `s + [0,1] ex + [0,1] ey` (edges perpendicular) seen from a
/// reference point, in a frame whose z axis points from the rectangle's
/// plane towards the point.
struct SphericalRectangle {
    frame: Frame,
    x0: f32,
    x1: f32,
    y0: f32,
    y1: f32,
    z0: f32,
    /// Normals of the planes through the point and the edges at y0 and y1.
    b0: f32,
    b1: f32,
    /// Interior angles.
    g: [f32; 4],
    solid_angle: f32,
}

impl SphericalRectangle {
    fn new(p_ref: Vec3, s: Vec3, ex: Vec3, ey: Vec3) -> SphericalRectangle {
        let (exl, eyl) = (ex.length(), ey.length());
        let mut frame = Frame::from_xy(ex / exl, ey / eyl);
        let d = frame.to_local(s - p_ref);
        let mut z0 = d.z;
        if z0 > 0.0 {
            frame.z = -frame.z;
            z0 = -z0;
        }
        let (x0, y0) = (d.x, d.y);
        let (x1, y1) = (x0 + exl, y0 + eyl);
        let g = rectangle_angles(x0, x1, y0, y1, z0);
        let n0 = Vec3::new(x0, y0, z0)
            .cross(Vec3::new(x1, y0, z0))
            .normalize();
        let n2 = Vec3::new(x1, y1, z0)
            .cross(Vec3::new(x0, y1, z0))
            .normalize();
        let solid_angle = g[0] + g[1] + g[2] + g[3] - 2.0 * PI;
        SphericalRectangle {
            frame,
            x0,
            x1,
            y0,
            y1,
            z0,
            b0: n0.z,
            b1: n2.z,
            g,
            solid_angle,
        }
    }

    /// `h(y)`: the sine of the elevation of `(x, y, z0)` in the plane of
    /// constant x at distance `dd`; monotone in y.
    fn h(dd: f32, y: f32) -> f32 {
        y / (dd * dd + y * y).sqrt()
    }
}

/// Interior angles of the spherical rectangle `[x0,x1]×[y0,y1]` at
/// height `z0` seen from the origin.
fn rectangle_angles(x0: f32, x1: f32, y0: f32, y1: f32, z0: f32) -> [f32; 4] {
    let v00 = Vec3::new(x0, y0, z0);
    let v01 = Vec3::new(x0, y1, z0);
    let v10 = Vec3::new(x1, y0, z0);
    let v11 = Vec3::new(x1, y1, z0);
    let n0 = v00.cross(v10).normalize();
    let n1 = v10.cross(v11).normalize();
    let n2 = v11.cross(v01).normalize();
    let n3 = v01.cross(v00).normalize();
    [
        angle_between(-n0, n1),
        angle_between(-n1, n2),
        angle_between(-n2, n3),
        angle_between(-n3, n0),
    ]
}

/// Samples the rectangle `s + [0,1] ex + [0,1] ey` (perpendicular edges)
/// uniformly by solid angle from `p_ref`. Returns the point and the density
/// `1 / solid angle`; a rectangle too small to sample (solid angle under
/// 1e-3) falls back to the bilinear point of `u`, with the same density.
pub fn sample_spherical_rectangle(
    p_ref: Vec3,
    s: Vec3,
    ex: Vec3,
    ey: Vec3,
    u: Vec2,
) -> (Vec3, f32) {
    let r = SphericalRectangle::new(p_ref, s, ex, ey);
    if r.solid_angle.is_nan() || r.solid_angle <= 0.0 {
        return (s + u.x * ex + u.y * ey, 0.0);
    }
    let pdf = 1.0 / r.solid_angle;
    if r.solid_angle < 1e-3 {
        return (s + u.x * ex + u.y * ey, pdf);
    }
    // x: the sub-rectangle left of xu holds fraction u0 of the solid angle.
    let [g0, g1, g2, g3] = r.g;
    let au = u.x * (g0 + g1 - 2.0 * PI) + (u.x - 1.0) * (g2 + g3);
    let fu = (au.cos() * r.b0 - r.b1) / au.sin();
    let cu = (1.0 / (fu * fu + r.b0 * r.b0).sqrt()).copysign(fu);
    let cu = clamp(cu, -ONE_MINUS_EPSILON, ONE_MINUS_EPSILON);
    let xu = clamp(-(cu * r.z0) / safe_sqrt(1.0 - cu * cu), r.x0, r.x1);
    // y: uniform in h between the rectangle's two y edges.
    let dd = (xu * xu + r.z0 * r.z0).sqrt();
    let (h0, h1) = (
        SphericalRectangle::h(dd, r.y0),
        SphericalRectangle::h(dd, r.y1),
    );
    let hv = h0 + u.y * (h1 - h0);
    let hv2 = hv * hv;
    let yv = if hv2 < 1.0 - 1e-6 {
        hv * dd / (1.0 - hv2).sqrt()
    } else {
        r.y1
    };
    (p_ref + r.frame.from_local(Vec3::new(xu, yv, r.z0)), pdf)
}

/// The `u` that [`sample_spherical_rectangle`] maps to the point `p_rect`
/// on the rectangle.
pub fn invert_spherical_rectangle_sample(
    p_ref: Vec3,
    s: Vec3,
    ex: Vec3,
    ey: Vec3,
    p_rect: Vec3,
) -> Vec2 {
    let r = SphericalRectangle::new(p_ref, s, ex, ey);
    if r.solid_angle.is_nan() || r.solid_angle < 1e-3 {
        let q = p_rect - s;
        return Vec2::new(
            q.dot(ex) / ex.length_squared(),
            q.dot(ey) / ey.length_squared(),
        );
    }
    let local = r.frame.to_local(p_rect - p_ref);
    let xu = clamp(local.x, r.x0, r.x1);
    let yv = clamp(local.y, r.y0, r.y1);
    let left = if xu <= r.x0 {
        0.0
    } else {
        let g = rectangle_angles(r.x0, xu, r.y0, r.y1, r.z0);
        (g[0] + g[1] + g[2] + g[3] - 2.0 * PI).max(0.0)
    };
    let u0 = left / r.solid_angle;
    let dd = (xu * xu + r.z0 * r.z0).sqrt();
    let (h0, h1) = (
        SphericalRectangle::h(dd, r.y0),
        SphericalRectangle::h(dd, r.y1),
    );
    let u1 = (SphericalRectangle::h(dd, yv) - h0) / (h1 - h0);
    Vec2::new(clamp(u0, 0.0, 1.0), clamp(u1, 0.0, 1.0))
}

// ---------------------------------------------------------------------------
// Piecewise-constant distributions

/// A piecewise-constant density on `[min, max]` from `n` non-negative
/// function values (absolute values are taken), sampled by inverting its
/// CDF (book §A.4.1). A function that is zero everywhere samples uniformly.
#[derive(Clone, Debug, PartialEq)]
pub struct PiecewiseConstant1D {
    pub func: Vec<f32>,
    pub cdf: Vec<f32>,
    pub min: f32,
    pub max: f32,
    pub func_int: f32,
}

impl PiecewiseConstant1D {
    /// On `[0, 1]`.
    pub fn new(f: &[f32]) -> PiecewiseConstant1D {
        PiecewiseConstant1D::with_domain(f, 0.0, 1.0)
    }

    /// On `[min, max]` (`max > min`); an empty `f` counts as one zero.
    pub fn with_domain(f: &[f32], min: f32, max: f32) -> PiecewiseConstant1D {
        let func: Vec<f32> = if f.is_empty() {
            vec![0.0]
        } else {
            f.iter().map(|v| v.abs()).collect()
        };
        let n = func.len();
        let mut cdf = vec![0.0f32; n + 1];
        for i in 1..=n {
            cdf[i] = cdf[i - 1] + func[i - 1] * (max - min) / n as f32;
        }
        let func_int = cdf[n];
        for (i, c) in cdf.iter_mut().enumerate().skip(1) {
            *c = if func_int == 0.0 {
                i as f32 / n as f32
            } else {
                *c / func_int
            };
        }
        PiecewiseConstant1D {
            func,
            cdf,
            min,
            max,
            func_int,
        }
    }

    pub fn integral(&self) -> f32 {
        self.func_int
    }

    pub fn size(&self) -> usize {
        self.func.len()
    }

    /// A sample, its density and the index of its piece.
    pub fn sample(&self, u: f32) -> (f32, f32, usize) {
        // The last CDF entry not above u.
        let o = self
            .cdf
            .partition_point(|&c| c <= u)
            .saturating_sub(1)
            .min(self.size() - 1);
        let mut du = u - self.cdf[o];
        let width = self.cdf[o + 1] - self.cdf[o];
        if width > 0.0 {
            du /= width;
        }
        let pdf = if self.func_int > 0.0 {
            self.func[o] / self.func_int
        } else {
            0.0
        };
        let x = lerp((o as f32 + du) / self.size() as f32, self.min, self.max);
        (x, pdf, o)
    }

    /// The density at `x` (0 outside the domain, and everywhere when the
    /// function is zero, as [`PiecewiseConstant1D::sample`] reports).
    pub fn pdf(&self, x: f32) -> f32 {
        if x < self.min || x > self.max || self.func_int == 0.0 {
            return 0.0;
        }
        let n = self.size();
        let i = (((x - self.min) / (self.max - self.min) * n as f32) as usize).min(n - 1);
        self.func[i] / self.func_int
    }

    /// The `u` that [`PiecewiseConstant1D::sample`] maps to `x`.
    pub fn invert(&self, x: f32) -> Option<f32> {
        if x < self.min || x > self.max {
            return None;
        }
        let c = (x - self.min) / (self.max - self.min) * self.size() as f32;
        let o = (c as usize).min(self.size() - 1);
        Some(lerp(c - o as f32, self.cdf[o], self.cdf[o + 1]))
    }
}

/// A piecewise-constant density on a 2D box from an `nu × nv` grid of
/// values (row `v`, column `u`, row-major), sampled as the marginal in v
/// and the conditional in u (book §A.4.2).
#[derive(Clone, Debug, PartialEq)]
pub struct PiecewiseConstant2D {
    /// `[u_min, v_min]` and `[u_max, v_max]`.
    pub domain_min: Vec2,
    pub domain_max: Vec2,
    conditional: Vec<PiecewiseConstant1D>,
    marginal: PiecewiseConstant1D,
}

impl PiecewiseConstant2D {
    /// On `[0,1]²`. `func.len()` must be `nu * nv` (extra values are
    /// ignored, missing ones count as zero).
    pub fn new(func: &[f32], nu: usize, nv: usize) -> PiecewiseConstant2D {
        PiecewiseConstant2D::with_domain(func, nu, nv, Vec2::ZERO, Vec2::ONE)
    }

    pub fn with_domain(
        func: &[f32],
        nu: usize,
        nv: usize,
        min: Vec2,
        max: Vec2,
    ) -> PiecewiseConstant2D {
        let (nu, nv) = (nu.max(1), nv.max(1));
        let row = |v: usize| -> Vec<f32> {
            (0..nu)
                .map(|u| func.get(v * nu + u).copied().unwrap_or(0.0))
                .collect()
        };
        let conditional: Vec<PiecewiseConstant1D> = (0..nv)
            .map(|v| PiecewiseConstant1D::with_domain(&row(v), min.x, max.x))
            .collect();
        let marg: Vec<f32> = conditional.iter().map(|c| c.integral()).collect();
        let marginal = PiecewiseConstant1D::with_domain(&marg, min.y, max.y);
        PiecewiseConstant2D {
            domain_min: min,
            domain_max: max,
            conditional,
            marginal,
        }
    }

    pub fn integral(&self) -> f32 {
        self.marginal.integral()
    }

    /// `(nu, nv)`.
    pub fn resolution(&self) -> (usize, usize) {
        (self.conditional[0].size(), self.marginal.size())
    }

    /// A sample and its density.
    pub fn sample(&self, u: Vec2) -> (Vec2, f32) {
        let (d1, pdf1, v) = self.marginal.sample(u.y);
        let (d0, pdf0, _) = self.conditional[v].sample(u.x);
        (Vec2::new(d0, d1), pdf0 * pdf1)
    }

    /// The density at `p` (0 everywhere for a zero function).
    pub fn pdf(&self, p: Vec2) -> f32 {
        let o = (p - self.domain_min) / (self.domain_max - self.domain_min);
        let (nu, nv) = self.resolution();
        let iu = ((o.x * nu as f32).max(0.0) as usize).min(nu - 1);
        let iv = ((o.y * nv as f32).max(0.0) as usize).min(nv - 1);
        if self.integral() == 0.0 {
            return 0.0;
        }
        self.conditional[iv].func[iu] / self.integral()
    }

    /// The `u` that [`PiecewiseConstant2D::sample`] maps to `p`.
    pub fn invert(&self, p: Vec2) -> Option<Vec2> {
        let m = self.marginal.invert(p.y)?;
        let o = (p.y - self.domain_min.y) / (self.domain_max.y - self.domain_min.y);
        if !(0.0..=1.0).contains(&o) {
            return None;
        }
        let n = self.conditional.len();
        let row = ((o * n as f32) as usize).min(n - 1);
        let c = self.conditional[row].invert(p.x)?;
        Some(Vec2::new(c, m))
    }
}
