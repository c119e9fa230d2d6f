//! The `curve` shape: cubic Bézier curve segments with a width, seen as a
//! flat strip facing the ray (`flat`), as a strip shaded like a tube
//! (`cylinder`), or as a strip with given normals (`ribbon`) (book 4th ed.
//! §6.7; pbrt-v4 `Curve`, `CurveCommon`, `Curve::Create` in `shapes.cpp`,
//! Bézier helpers in `util/splines.h`; Nakamaru and Ohno 2002 for the
//! recursive ray test).
//!
//! Scene parameters (pbrt-v4 `Curve::Create`):
//!
//! | name | type | default | meaning |
//! |---|---|---|---|
//! | `P` | point3[] | required | control points: Bézier 4 + 3n (degree 3) or 3 + 2n (degree 2); B-spline at least degree + 1 |
//! | `basis` | string | `bezier` | `bezier` or `bspline` (uniform) |
//! | `degree` | integer | 3 | 2 or 3 |
//! | `type` | string | `flat` | `flat`, `ribbon` or `cylinder` (anything else: Error, then `cylinder`) |
//! | `N` | normal[] | none | ribbon only: one normal per segment end (segments + 1), required for ribbons |
//! | `width` | float | 1 | width at both ends |
//! | `width0`, `width1` | float | `width` | width at the start and end of the whole curve, linear in between |
//! | `splitdepth` | integer | 3 | each segment becomes 2^splitdepth shapes |
//!
//! Every segment is turned into a cubic Bézier segment (B-splines by
//! blossoming, quadratics by degree elevation) sharing one [`CurveCommon`];
//! each [`Curve`] covers a parameter range of it. The ray test projects the
//! control points into a frame whose z axis is the ray, then bisects the
//! curve (to a depth set by its flatness) and tests the leaves as line
//! segments against the width.
//!
//! # Deviations from pbrt-v4
//! - Sampling: pbrt-v4's `Curve::Sample`/`PDF` abort the program. Here
//!   [`Curve::sample`] and [`Curve::sample_from`] return `None` and the
//!   densities are 0, so an area light on a curve is reached only by
//!   BSDF-sampled rays, which with MIS still gives the right answer. (A
//!   flat curve has no fixed surface — it turns to face each ray — so no
//!   area density matches its intersections.)
//! - [`Curve::area`] is pbrt-v4's estimate (control-polygon length times
//!   the mean width) measured in rendering space, the length from the
//!   transformed control points and the width scaled by the cube root of
//!   the transform's determinant, as the other shapes report rendering-space
//!   areas (pbrt-v4 reports the object-space estimate).
//! - Input pbrt-v4 crashes on is an error: too few control points for a
//!   Bézier curve (pbrt-v4's unsigned arithmetic passes the count check),
//!   and `splitdepth` is clamped to [0, 16] (with a warning above 16).
//! - A hit whose width is zero (a ribbon seen exactly edge-on) is a miss
//!   (pbrt-v4 would make a NaN normal).
//!
//! As in pbrt-v4, the geometric normal `dpdu × dpdv` of a `flat` or
//! `cylinder` curve points along the ray (away from its origin) where the
//! ray meets the spine, and tilts towards the side of the spine the ray
//! passes on for `cylinder` curves (by 180° × offset / width); a ribbon's
//! normal is its interpolated `N`, up to sign. The hit distance is the
//! depth of the spine point nearest the ray, not of a tube's surface.

use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::{ShapeIntersection, ShapeSample, ShapeSampleContext};
use crate::geometry::interaction::{Interaction, SurfaceInteraction};
use crate::geometry::vecmath::coordinate_system;
use crate::geometry::{transform_fi, Bounds3f, DirectionCone, Point3fi, Ray};
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result};
use crate::util::error::Reporter;
use crate::util::transform::Transform;

/// The largest `splitdepth` used (2^16 shapes per segment).
pub const MAX_SPLIT_DEPTH: i32 = 16;

// ---------------------------------------------------------------------------
// Bézier and B-spline helpers

fn lerp3(t: f32, a: Vec3, b: Vec3) -> Vec3 {
    (1.0 - t) * a + t * b
}

/// The blossom `P(u0, u1, u2)` of a cubic Bézier curve: three rounds of de
/// Casteljau interpolation, one per argument. `P(u, u, u)` is the curve
/// point at `u`.
pub fn blossom_cubic_bezier(cp: &[Vec3; 4], u0: f32, u1: f32, u2: f32) -> Vec3 {
    let a = [
        lerp3(u0, cp[0], cp[1]),
        lerp3(u0, cp[1], cp[2]),
        lerp3(u0, cp[2], cp[3]),
    ];
    let b = [lerp3(u1, a[0], a[1]), lerp3(u1, a[1], a[2])];
    lerp3(u2, b[0], b[1])
}

/// The point at `u` and the derivative there. Where the derivative
/// vanishes (coincident control points) the chord `cp[3] - cp[0]` stands
/// in for it, as pbrt-v4 does.
pub fn evaluate_cubic_bezier(cp: &[Vec3; 4], u: f32) -> (Vec3, Vec3) {
    let a = [
        lerp3(u, cp[0], cp[1]),
        lerp3(u, cp[1], cp[2]),
        lerp3(u, cp[2], cp[3]),
    ];
    let b = [lerp3(u, a[0], a[1]), lerp3(u, a[1], a[2])];
    let d = b[1] - b[0];
    let deriv = if d.length_squared() > 0.0 {
        3.0 * d
    } else {
        cp[3] - cp[0]
    };
    (lerp3(u, b[0], b[1]), deriv)
}

/// Splits a cubic Bézier segment at u = 1/2: points 0..=3 are the first
/// half's control points, 3..=6 the second's.
pub fn subdivide_cubic_bezier(cp: &[Vec3; 4]) -> [Vec3; 7] {
    let [p0, p1, p2, p3] = *cp;
    [
        p0,
        (p0 + p1) / 2.0,
        (p0 + 2.0 * p1 + p2) / 4.0,
        (p0 + 3.0 * p1 + 3.0 * p2 + p3) / 8.0,
        (p1 + 2.0 * p2 + p3) / 4.0,
        (p2 + p3) / 2.0,
        p3,
    ]
}

/// The control points of the part of the curve over `[u_min, u_max]`
/// (blossoms with the arguments drawn from the two ends).
pub fn cubic_bezier_control_points(cp: &[Vec3; 4], u_min: f32, u_max: f32) -> [Vec3; 4] {
    [
        blossom_cubic_bezier(cp, u_min, u_min, u_min),
        blossom_cubic_bezier(cp, u_min, u_min, u_max),
        blossom_cubic_bezier(cp, u_min, u_max, u_max),
        blossom_cubic_bezier(cp, u_max, u_max, u_max),
    ]
}

/// The box of the control points, which holds the curve (convex hull
/// property of the Bernstein basis).
pub fn bound_cubic_bezier(cp: &[Vec3; 4]) -> Bounds3f {
    Bounds3f::from_points(cp.iter().copied())
}

/// The cubic Bézier control points of a quadratic Bézier segment.
pub fn elevate_quadratic_bezier_to_cubic(cp: &[Vec3; 3]) -> [Vec3; 4] {
    [
        cp[0],
        lerp3(2.0 / 3.0, cp[0], cp[1]),
        lerp3(1.0 / 3.0, cp[1], cp[2]),
        cp[2],
    ]
}

/// The quadratic Bézier control points of one segment of a uniform
/// quadratic B-spline with control points `cp`: the midpoints of the
/// control polygon's legs bracket the middle point.
pub fn quadratic_bspline_to_bezier(cp: &[Vec3; 3]) -> [Vec3; 3] {
    [(cp[0] + cp[1]) / 2.0, cp[1], (cp[1] + cp[2]) / 2.0]
}

/// The cubic Bézier control points of one segment of a uniform cubic
/// B-spline with control points `cp` (blossoming over knots 0..5: the
/// inner Bézier points split the middle leg in thirds, the end points are
/// `(P0 + 4 P1 + P2) / 6` and `(P1 + 4 P2 + P3) / 6`).
pub fn cubic_bspline_to_bezier(cp: &[Vec3; 4]) -> [Vec3; 4] {
    let b1 = lerp3(1.0 / 3.0, cp[1], cp[2]);
    let b2 = lerp3(2.0 / 3.0, cp[1], cp[2]);
    let left = lerp3(2.0 / 3.0, cp[0], cp[1]);
    let right = lerp3(1.0 / 3.0, cp[2], cp[3]);
    [(left + b1) / 2.0, b1, b2, (b2 + right) / 2.0]
}

// ---------------------------------------------------------------------------
// The shape

/// How the strip is oriented and shaded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CurveType {
    /// Always faces the ray.
    Flat,
    /// Faces the ray, with normals turned across the width like a tube's.
    Cylinder,
    /// Oriented by normals given at the two ends (interpolated by slerp).
    Ribbon,
}

/// What the split pieces of one Bézier segment share.
#[derive(Clone, Debug)]
pub struct CurveCommon {
    pub curve_type: CurveType,
    /// Object-space control points.
    pub cp_obj: [Vec3; 4],
    /// Widths at u = 0 and u = 1.
    pub width: [f32; 2],
    /// Ribbon normals at the two ends (unit; zero for other types).
    pub n: [Vec3; 2],
    normal_angle: f32,
    inv_sin_normal_angle: f32,
    render_from_object: Arc<Transform>,
    reverse_orientation: bool,
    transform_swaps_handedness: bool,
    /// Rendering-space width per object-space width (cube root of |det|).
    width_scale: f32,
}

impl CurveCommon {
    /// A Bézier segment; `normals` are used for ribbons (normalised here).
    pub fn new(
        cp: [Vec3; 4],
        width0: f32,
        width1: f32,
        curve_type: CurveType,
        normals: Option<[Vec3; 2]>,
        render_from_object: &Arc<Transform>,
        reverse_orientation: bool,
    ) -> CurveCommon {
        let (n, normal_angle) = match normals {
            Some([a, b]) => {
                let (a, b) = (a.normalize(), b.normalize());
                ([a, b], angle_between(a, b))
            }
            None => ([Vec3::ZERO; 2], 0.0),
        };
        let t = render_from_object;
        let det = t
            .apply_vector(Vec3::X)
            .dot(t.apply_vector(Vec3::Y).cross(t.apply_vector(Vec3::Z)));
        CurveCommon {
            curve_type,
            cp_obj: cp,
            width: [width0, width1],
            n,
            normal_angle,
            inv_sin_normal_angle: 1.0 / normal_angle.sin(),
            render_from_object: render_from_object.clone(),
            reverse_orientation,
            transform_swaps_handedness: t.swaps_handedness(),
            width_scale: det.abs().cbrt(),
        }
    }

    fn width_at(&self, u: f32) -> f32 {
        (1.0 - u) * self.width[0] + u * self.width[1]
    }

    /// The ribbon normal at `u` (slerp between the end normals).
    fn ribbon_normal(&self, u: f32) -> Vec3 {
        if self.normal_angle == 0.0 {
            return self.n[0];
        }
        let s0 = ((1.0 - u) * self.normal_angle).sin() * self.inv_sin_normal_angle;
        let s1 = (u * self.normal_angle).sin() * self.inv_sin_normal_angle;
        s0 * self.n[0] + s1 * self.n[1]
    }
}

/// The angle between unit vectors, accurate near 0 and π (pbrt-v4
/// `AngleBetween`).
fn angle_between(a: Vec3, b: Vec3) -> f32 {
    if a.dot(b) < 0.0 {
        std::f32::consts::PI - 2.0 * ((a + b).length() / 2.0).min(1.0).asin()
    } else {
        2.0 * ((b - a).length() / 2.0).min(1.0).asin()
    }
}

/// The part `[u_min, u_max]` of a shared Bézier segment: one shape.
#[derive(Clone, Debug)]
pub struct Curve {
    common: Arc<CurveCommon>,
    u_min: f32,
    u_max: f32,
}

/// An orthonormal frame with its origin at the ray origin and z along the
/// ray (pbrt-v4 builds it with `LookAt`): x follows the projection of the
/// curve's chord, so the curve runs roughly along x.
struct RayFrame {
    o: Vec3,
    x: Vec3,
    y: Vec3,
    z: Vec3,
}

impl RayFrame {
    fn new(o: Vec3, d: Vec3, chord: Vec3) -> Option<RayFrame> {
        let z = d.normalize();
        if !z.is_finite() {
            return None;
        }
        let mut up = z.cross(chord).normalize_or_zero();
        if up == Vec3::ZERO || !up.is_finite() {
            up = coordinate_system(z).0;
        }
        let x = up.cross(z).normalize();
        Some(RayFrame {
            o,
            x,
            y: z.cross(x),
            z,
        })
    }

    fn point(&self, p: Vec3) -> Vec3 {
        self.vector(p - self.o)
    }

    fn vector(&self, v: Vec3) -> Vec3 {
        Vec3::new(v.dot(self.x), v.dot(self.y), v.dot(self.z))
    }

    fn to_object(&self, v: Vec3) -> Vec3 {
        v.x * self.x + v.y * self.y + v.z * self.z
    }
}

/// What a leaf test finds, enough to build the interaction afterwards.
#[derive(Clone, Copy, Debug)]
struct LeafHit {
    t_hit: f32,
    u: f32,
    hit_width: f32,
    /// Curve point in ray space and its derivative there.
    pc: Vec3,
    dpcdw: Vec3,
    n_hit: Vec3,
}

/// `round(log2 v)` with pbrt-v4's `Log2Int` rounding (up from √2 times a
/// power of two); 0 for values that are not positive.
fn log2_int(v: f32) -> i32 {
    if v.is_nan() || v <= 0.0 {
        return 0;
    }
    if v < 1.0 {
        return -log2_int(1.0 / v);
    }
    let bits = v.to_bits();
    let exponent = ((bits >> 23) & 0xff) as i32 - 127;
    let significand = bits & ((1 << 23) - 1);
    // The significand of √2.
    exponent + (significand >= 0b011_0101_0000_0100_1111_0011) as i32
}

/// Whether the ray-space box of `cp` grown by `half_width` meets the ray's
/// span `[0, z_max]` of the z axis.
fn overlaps_ray(cp: &[Vec3; 4], half_width: f32, z_max: f32) -> bool {
    let b = bound_cubic_bezier(cp);
    let (lo, hi) = (
        b.min - Vec3::splat(half_width),
        b.max + Vec3::splat(half_width),
    );
    lo.x <= 0.0 && hi.x >= 0.0 && lo.y <= 0.0 && hi.y >= 0.0 && hi.z >= 0.0 && lo.z <= z_max
}

impl Curve {
    pub fn new(common: Arc<CurveCommon>, u_min: f32, u_max: f32) -> Curve {
        Curve {
            common,
            u_min,
            u_max,
        }
    }

    pub fn common(&self) -> &CurveCommon {
        &self.common
    }

    /// The parameter range of the shared segment this shape covers.
    pub fn u_range(&self) -> (f32, f32) {
        (self.u_min, self.u_max)
    }

    fn max_width(&self) -> f32 {
        self.common
            .width_at(self.u_min)
            .max(self.common.width_at(self.u_max))
    }

    fn segment_cp(&self) -> [Vec3; 4] {
        cubic_bezier_control_points(&self.common.cp_obj, self.u_min, self.u_max)
    }

    /// Rendering-space bounds: the segment's control-point box grown by half
    /// its largest width, transformed.
    pub fn bounds(&self) -> Bounds3f {
        let b = bound_cubic_bezier(&self.segment_cp());
        let h = Vec3::splat(0.5 * self.max_width());
        let grown = Bounds3f {
            min: b.min - h,
            max: b.max + h,
        };
        transform_fi::bounds(&self.common.render_from_object, &grown)
    }

    /// Curves face every way.
    pub fn normal_bounds(&self) -> DirectionCone {
        DirectionCone::entire_sphere()
    }

    /// pbrt-v4's estimate: control-polygon length times the mean width
    /// (in rendering space, see the module doc).
    pub fn area(&self) -> f32 {
        let t = &self.common.render_from_object;
        let cp = self.segment_cp().map(|p| t.apply_point(p));
        let length: f32 = (0..3).map(|i| cp[i].distance(cp[i + 1])).sum();
        let mean_width =
            0.5 * (self.common.width_at(self.u_min) + self.common.width_at(self.u_max));
        length * mean_width * self.common.width_scale
    }

    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<ShapeIntersection> {
        let (obj_ray, frame, hit) = self.intersect_ray(ray, t_max, false)?;
        self.interaction(&obj_ray, &frame, &hit)
    }

    pub fn intersect_p(&self, ray: &Ray, t_max: f32) -> bool {
        self.intersect_ray(ray, t_max, true).is_some()
    }

    /// pbrt-v4's curves cannot be sampled; see the module doc.
    pub fn sample(&self, _u: Vec2) -> Option<ShapeSample> {
        None
    }

    pub fn pdf(&self, _intr: &Interaction) -> f32 {
        0.0
    }

    pub fn sample_from(&self, _ctx: &ShapeSampleContext, _u: Vec2) -> Option<ShapeSample> {
        None
    }

    pub fn pdf_from(&self, _ctx: &ShapeSampleContext, _wi: Vec3) -> f32 {
        0.0
    }

    /// The closest hit (or, with `any`, the first found) as a leaf hit,
    /// with the object-space ray and the ray frame it was found in.
    fn intersect_ray(&self, r: &Ray, t_max: f32, any: bool) -> Option<(Ray, RayFrame, LeafHit)> {
        let ray = transform_fi::inverse_ray(&self.common.render_from_object, r, None);
        let cp_obj = self.segment_cp();
        let frame = RayFrame::new(ray.o, ray.d, cp_obj[3] - cp_obj[0])?;
        let cp = cp_obj.map(|p| frame.point(p));
        let ray_length = ray.d.length();
        let z_max = ray_length * t_max;
        if !overlaps_ray(&cp, 0.5 * self.max_width(), z_max) {
            return None;
        }
        let depth = self.refinement_depth(&cp);
        let mut search = Search {
            curve: self,
            ray_d: ray.d,
            ray_length,
            z_max,
            any,
            best: None,
        };
        search.recurse(&cp, self.u_min, self.u_max, depth);
        search.best.map(|h| (ray, frame, h))
    }

    /// Bisection depth giving leaves flat to within a twentieth of the
    /// width (pbrt-v4's bound on the second differences, capped at 10).
    fn refinement_depth(&self, cp: &[Vec3; 4]) -> i32 {
        let second = |i: usize| (cp[i] - 2.0 * cp[i + 1] + cp[i + 2]).abs().max_element();
        let l0 = second(0).max(second(1));
        if l0.is_nan() || l0 <= 0.0 {
            return 0;
        }
        let eps = self.common.width[0].max(self.common.width[1]) * 0.05;
        let r0 = log2_int(std::f32::consts::SQRT_2 * 6.0 * l0 / (8.0 * eps)) / 2;
        r0.clamp(0, 10)
    }

    /// The surface interaction (rendering space) for a leaf hit.
    fn interaction(&self, ray: &Ray, frame: &RayFrame, h: &LeafHit) -> Option<ShapeIntersection> {
        let c = &self.common;
        let dist = (h.pc.x * h.pc.x + h.pc.y * h.pc.y).sqrt();
        let edge_func = h.dpcdw.x * -h.pc.y + h.pc.x * h.dpcdw.y;
        let v = if edge_func > 0.0 {
            0.5 + dist / h.hit_width
        } else {
            0.5 - dist / h.hit_width
        };
        let (_, dpdu) = evaluate_cubic_bezier(&c.cp_obj, h.u);
        if dpdu == Vec3::ZERO {
            return None;
        }
        let dpdv = if c.curve_type == CurveType::Ribbon {
            h.n_hit.cross(dpdu).normalize() * h.hit_width
        } else {
            let dpdu_plane = frame.vector(dpdu);
            let mut dpdv_plane =
                Vec3::new(-dpdu_plane.y, dpdu_plane.x, 0.0).normalize() * h.hit_width;
            if c.curve_type == CurveType::Cylinder {
                // Turn across the width from −90° to 90° about the tangent
                // for a tube-like normal.
                let theta = (-90.0 + 180.0 * v).to_radians();
                dpdv_plane = rotate(dpdv_plane, dpdu_plane.normalize(), -theta);
            }
            frame.to_object(dpdv_plane)
        };
        let p = ray.at(h.t_hit);
        let pi = Point3fi::from_value_and_error(p, Vec3::splat(h.hit_width.abs()));
        let flip = c.reverse_orientation ^ c.transform_swaps_handedness;
        let si = SurfaceInteraction::new(
            pi,
            Vec2::new(h.u, v),
            -ray.d,
            dpdu,
            dpdv,
            Vec3::ZERO,
            Vec3::ZERO,
            ray.time,
            flip,
        );
        Some(ShapeIntersection {
            intr: si.transformed(&c.render_from_object),
            t_hit: h.t_hit,
        })
    }
}

/// `v` turned by `angle` radians about the unit `axis`, right-handed
/// (Rodrigues' formula).
fn rotate(v: Vec3, axis: Vec3, angle: f32) -> Vec3 {
    let (s, c) = angle.sin_cos();
    v * c + axis.cross(v) * s + axis * axis.dot(v) * (1.0 - c)
}

/// The state of one recursive ray–curve test.
struct Search<'a> {
    curve: &'a Curve,
    /// Object-space ray direction (not normalised) and its length.
    ray_d: Vec3,
    ray_length: f32,
    /// The far end of the ray's span along the ray-space z axis.
    z_max: f32,
    /// Stop at the first hit (shadow rays).
    any: bool,
    best: Option<LeafHit>,
}

impl Search<'_> {
    /// Tests the ray against `cp` (ray space) covering `[u0, u1]`, `depth`
    /// more bisections down (depth ≤ 10, so the recursion is bounded).
    /// Returns true when the search can stop (a hit with `any`).
    fn recurse(&mut self, cp: &[Vec3; 4], u0: f32, u1: f32, depth: i32) -> bool {
        if depth <= 0 {
            return self.leaf(cp, u0, u1);
        }
        let c = &self.curve.common;
        let split = subdivide_cubic_bezier(cp);
        let u = [u0, (u0 + u1) / 2.0, u1];
        for seg in 0..2 {
            let half = [
                split[3 * seg],
                split[3 * seg + 1],
                split[3 * seg + 2],
                split[3 * seg + 3],
            ];
            let max_width = c.width_at(u[seg]).max(c.width_at(u[seg + 1]));
            if overlaps_ray(&half, 0.5 * max_width, self.z_max)
                && self.recurse(&half, u[seg], u[seg + 1], depth - 1)
            {
                return true;
            }
        }
        false
    }

    /// The leaf test: the ray (the ray-space origin) against the segment
    /// `cp` taken as its chord, cut off by the perpendiculars to the end
    /// tangents; records the hit if it is the closest so far.
    fn leaf(&mut self, cp: &[Vec3; 4], u0: f32, u1: f32) -> bool {
        let c = &self.curve.common;
        // The origin must lie past the perpendicular to the tangent at each end.
        let start = (cp[1].y - cp[0].y) * -cp[0].y + cp[0].x * (cp[0].x - cp[1].x);
        let end = (cp[2].y - cp[3].y) * -cp[3].y + cp[3].x * (cp[3].x - cp[2].x);
        if start < 0.0 || end < 0.0 {
            return false;
        }
        // The parameter along the chord closest to the origin.
        let chord = Vec2::new(cp[3].x - cp[0].x, cp[3].y - cp[0].y);
        let denom = chord.length_squared();
        if denom == 0.0 {
            return false;
        }
        let w = -Vec2::new(cp[0].x, cp[0].y).dot(chord) / denom;
        let u = ((1.0 - w) * u0 + w * u1).clamp(u0, u1);
        let mut hit_width = c.width_at(u);
        let mut n_hit = Vec3::ZERO;
        if c.curve_type == CurveType::Ribbon {
            // A ribbon looks narrower by the cosine between its normal and the ray.
            n_hit = c.ribbon_normal(u);
            hit_width *= n_hit.dot(self.ray_d).abs() / self.ray_length;
        }
        let (pc, dpcdw) = evaluate_cubic_bezier(cp, w.clamp(0.0, 1.0));
        let dist2 = pc.x * pc.x + pc.y * pc.y;
        if hit_width.is_nan()
            || hit_width == 0.0
            || dist2 > hit_width * hit_width * 0.25
            || pc.z < 0.0
            || pc.z > self.z_max
        {
            return false;
        }
        let t_hit = pc.z / self.ray_length;
        if self.best.is_some_and(|b| t_hit > b.t_hit) {
            return false;
        }
        self.best = Some(LeafHit {
            t_hit,
            u,
            hit_width,
            pc,
            dpcdw,
            n_hit,
        });
        self.any
    }
}

// ---------------------------------------------------------------------------
// Creation

/// The curves of a `curve` directive: 2^splitdepth shapes per Bézier
/// segment. Problems pbrt-v4 reports as non-fatal errors (bad degree,
/// basis, control-point or normal counts, missing ribbon normals) go to
/// `reporter` and yield no shapes (the caller then fails with "unable to
/// create shape", as pbrt-v4).
pub fn create(
    params: &ParameterDictionary,
    render_from_object: &Arc<Transform>,
    reverse_orientation: bool,
    loc: &FileLoc,
    reporter: &mut Reporter,
) -> Result<Vec<Curve>> {
    let width = params.get_one_float("width", 1.0)?;
    let width0 = params.get_one_float("width0", width)?;
    let width1 = params.get_one_float("width1", width)?;
    let degree = params.get_one_int("degree", 3)?;
    if degree != 2 && degree != 3 {
        reporter.error(
            Some(loc),
            format!("Invalid degree {degree}: only degree 2 and 3 curves are supported."),
        );
        return Ok(Vec::new());
    }
    let degree = degree as usize;
    let basis = params.get_one_string("basis", "bezier")?;
    let bezier = match basis.as_str() {
        "bezier" => true,
        "bspline" => false,
        _ => {
            reporter.error(
                Some(loc),
                format!(
                    "Invalid basis \"{basis}\": only \"bezier\" and \"bspline\" are supported."
                ),
            );
            return Ok(Vec::new());
        }
    };
    let cp: Vec<Vec3> = params
        .get_point3_array("P")?
        .into_iter()
        .map(Vec3::from)
        .collect();
    let n_segments = if bezier {
        if cp.len() < degree + 1 || (cp.len() - 1 - degree) % degree != 0 {
            reporter.error(
                Some(loc),
                format!(
                    "Invalid number of control points {}: for the degree {degree} Bezier basis {} + n * {degree} \
                     are required, for n >= 0.",
                    cp.len(),
                    degree + 1
                ),
            );
            return Ok(Vec::new());
        }
        (cp.len() - 1) / degree
    } else {
        if cp.len() < degree + 1 {
            reporter.error(
                Some(loc),
                format!(
                    "Invalid number of control points {}: for the degree {degree} b-spline basis, must have >= {}.",
                    cp.len(),
                    degree + 1
                ),
            );
            return Ok(Vec::new());
        }
        cp.len() - degree
    };
    let type_name = params.get_one_string("type", "flat")?;
    let curve_type = match type_name.as_str() {
        "flat" => CurveType::Flat,
        "ribbon" => CurveType::Ribbon,
        "cylinder" => CurveType::Cylinder,
        _ => {
            reporter.error(
                Some(loc),
                format!("Unknown curve type \"{type_name}\".  Using \"cylinder\"."),
            );
            CurveType::Cylinder
        }
    };
    let mut normals: Vec<Vec3> = params
        .get_normal3_array("N")?
        .into_iter()
        .map(Vec3::from)
        .collect();
    if !normals.is_empty() {
        if curve_type != CurveType::Ribbon {
            reporter.warning(
                None,
                "Curve normals are only used with \"ribbon\" type curves.",
            );
            normals.clear();
        } else if normals.len() != n_segments + 1 {
            reporter.error(
                Some(loc),
                format!(
                    "Invalid number of normals {}: must provide {} normals for ribbon curves with {} segments.",
                    normals.len(),
                    n_segments + 1,
                    n_segments
                ),
            );
            return Ok(Vec::new());
        }
    } else if curve_type == CurveType::Ribbon {
        reporter.error(
            Some(loc),
            "Must provide normals \"N\" at curve endpoints with ribbon curves.",
        );
        return Ok(Vec::new());
    }
    let mut split_depth = params.get_one_int("splitdepth", 3)?;
    if split_depth > MAX_SPLIT_DEPTH {
        reporter.warning(
            Some(loc),
            format!("splitdepth {split_depth} is too large; using {MAX_SPLIT_DEPTH}."),
        );
        split_depth = MAX_SPLIT_DEPTH;
    }
    let split_depth = split_depth.max(0) as u32;

    let mut curves = Vec::with_capacity(n_segments << split_depth);
    for seg in 0..n_segments {
        let bez = segment_bezier(&cp, seg, degree, bezier);
        let seg_normals = (!normals.is_empty()).then(|| [normals[seg], normals[seg + 1]]);
        let w = |s: usize| {
            let t = s as f32 / n_segments as f32;
            (1.0 - t) * width0 + t * width1
        };
        let common = Arc::new(CurveCommon::new(
            bez,
            w(seg),
            w(seg + 1),
            curve_type,
            seg_normals,
            render_from_object,
            reverse_orientation,
        ));
        curves.extend(split(&common, split_depth));
    }
    Ok(curves)
}

/// The cubic Bézier control points of segment `seg` of the control points
/// `cp` (counts already checked).
fn segment_bezier(cp: &[Vec3], seg: usize, degree: usize, bezier: bool) -> [Vec3; 4] {
    let three = |o: usize| [cp[o], cp[o + 1], cp[o + 2]];
    let four = |o: usize| [cp[o], cp[o + 1], cp[o + 2], cp[o + 3]];
    match (bezier, degree) {
        // Bézier segments share their end points.
        (true, 2) => elevate_quadratic_bezier_to_cubic(&three(seg * 2)),
        (true, _) => four(seg * 3),
        // B-spline segments slide by one control point.
        (false, 2) => elevate_quadratic_bezier_to_cubic(&quadratic_bspline_to_bezier(&three(seg))),
        (false, _) => cubic_bspline_to_bezier(&four(seg)),
    }
}

/// `2^depth` shapes covering equal parameter ranges of `common`.
pub fn split(common: &Arc<CurveCommon>, depth: u32) -> impl Iterator<Item = Curve> + '_ {
    let n = 1u32 << depth;
    (0..n).map(move |i| {
        Curve::new(
            common.clone(),
            i as f32 / n as f32,
            (i + 1) as f32 / n as f32,
        )
    })
}
