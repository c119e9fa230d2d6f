//! Spheres, full or partial (book §6.2; pbrt-v4 `Sphere`).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `radius` | float | 1 | radius |
//! | `zmin` | float | −radius | lower clipping height (clamped to ±radius) |
//! | `zmax` | float | radius | upper clipping height (clamped to ±radius) |
//! | `phimax` | float | 360 | azimuth range in degrees (clamped to [0, 360]) |
//!
//! Intersection runs in interval arithmetic in object space; the hit point
//! is reprojected onto the sphere, with error bound γ₅|p|. Seen from
//! outside, a full sphere is sampled uniformly in the cone it subtends;
//! otherwise by area (see the `shapes` module doc for how partial spheres
//! and non-uniform scales differ from pbrt-v4).

use std::f32::consts::PI;
use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::quadric::{
    nearest_root, phi_max_radians, phi_of, weingarten, Placement, Quadric,
    QuadricIntersection,
};
use super::{ShapeSample, ShapeSampleContext};
use crate::geometry::interaction::{Interaction, SurfaceInteraction};
use crate::geometry::vecmath::{clamp, gamma, lerp, safe_acos, safe_sqrt, spherical_direction};
use crate::geometry::{Bounds3f, DirectionCone, Frame, Interval, Point3fi, Ray};
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::Result;
use crate::util::transform::Transform;

/// sin²(1.5°): below it the cone is sampled by its small-angle expansion.
const SMALL_CONE_SIN2: f32 = 0.00068523;

/// A sphere about the object-space origin, clipped to `[z_min, z_max]` and
/// `[0, φmax]`.
#[derive(Clone, Debug)]
pub struct Sphere {
    placement: Placement,
    radius: f32,
    z_min: f32,
    z_max: f32,
    theta_z_min: f32,
    theta_z_max: f32,
    phi_max: f32,
    /// Whole sphere (no clipping): cone sampling applies.
    full: bool,
    area: f32,
}

/// A `sphere` from its parameters.
pub fn create(
    params: &ParameterDictionary,
    render_from_object: &Arc<Transform>,
    reverse: bool,
) -> Result<Sphere> {
    let radius = params.get_one_float("radius", 1.0)?;
    let zmin = params.get_one_float("zmin", -radius)?;
    let zmax = params.get_one_float("zmax", radius)?;
    let phimax = params.get_one_float("phimax", 360.0)?;
    Ok(Sphere::new(
        render_from_object,
        reverse,
        radius,
        zmin,
        zmax,
        phimax,
    ))
}

impl Sphere {
    /// A sphere; `phi_max_degrees` in degrees, the z range in either order.
    pub fn new(
        render_from_object: &Arc<Transform>,
        reverse_orientation: bool,
        radius: f32,
        z_min: f32,
        z_max: f32,
        phi_max_degrees: f32,
    ) -> Sphere {
        let (lo, hi) = (z_min.min(z_max), z_min.max(z_max));
        let z_min = clamp(lo, -radius, radius);
        let z_max = clamp(hi, -radius, radius);
        let phi_max = phi_max_radians(phi_max_degrees);
        let placement = Placement::new(render_from_object, reverse_orientation);
        let full = z_min <= -radius && z_max >= radius && phi_max >= phi_max_radians(360.0);
        let mut s = Sphere {
            placement,
            radius,
            z_min,
            z_max,
            theta_z_min: safe_acos(lo / radius),
            theta_z_max: safe_acos(hi / radius),
            phi_max,
            full,
            area: 0.0,
        };
        let area_obj = s.object_area();
        let area = s.placement.render_area(area_obj, 64, 64, |u, v| {
            s.normal_at(u * s.phi_max, lerp(v, s.z_min, s.z_max))
        });
        s.area = area;
        s
    }

    fn object_area(&self) -> f32 {
        self.phi_max * self.radius * (self.z_max - self.z_min)
    }

    /// The unit object normal at azimuth `phi` and height `z`.
    fn normal_at(&self, phi: f32, z: f32) -> Vec3 {
        let ct = clamp(z / self.radius, -1.0, 1.0);
        spherical_direction(safe_sqrt(1.0 - ct * ct), ct, phi)
    }

    pub fn radius(&self) -> f32 {
        self.radius
    }

    pub fn bounds(&self) -> Bounds3f {
        let r = self.radius;
        self.placement.bounds(&Bounds3f::new(
            Vec3::new(-r, -r, self.z_min),
            Vec3::new(r, r, self.z_max),
        ))
    }

    pub fn normal_bounds(&self) -> DirectionCone {
        DirectionCone::entire_sphere()
    }

    pub fn area(&self) -> f32 {
        self.area
    }

    /// Whether the object-space point is cut away by the z or φ limits.
    fn clipped(&self, p: Vec3, phi: f32) -> bool {
        (self.z_min > -self.radius && p.z < self.z_min)
            || (self.z_max < self.radius && p.z > self.z_max)
            || phi > self.phi_max
    }

    /// The object-space hit point at parameter `t`, reprojected onto the
    /// sphere, and its azimuth.
    fn hit_point(&self, oi: &Point3fi, di: &Point3fi, t: Interval) -> (Vec3, f32) {
        let mut p = oi.mid() + t.midpoint() * di.mid();
        p *= self.radius / p.length();
        if p.x == 0.0 && p.y == 0.0 {
            p.x = 1e-5 * self.radius;
        }
        (p, phi_of(p.y, p.x))
    }

    /// `(u, v)` of an object-space point on the sphere.
    fn uv_of(&self, p_obj: Vec3) -> Vec2 {
        let theta = safe_acos(p_obj.z / self.radius);
        let phi = phi_of(p_obj.y, p_obj.x);
        Vec2::new(
            phi / self.phi_max,
            (theta - self.theta_z_min) / (self.theta_z_max - self.theta_z_min),
        )
    }

    /// The area density at an object-space point.
    fn area_pdf_obj(&self, p_obj: Vec3) -> f32 {
        1.0 / (self.object_area() * self.placement.area_scale(p_obj / self.radius))
    }

    /// Centre and rendering-space radius when cone sampling applies: a
    /// full sphere under a similarity, seen from outside.
    fn cone(&self, ctx: &ShapeSampleContext) -> Option<(Vec3, f32)> {
        if !self.full {
            return None;
        }
        let s = self.placement.similarity?;
        let center = self.placement.transform().apply_point(Vec3::ZERO);
        let radius = self.radius * s;
        let origin = ctx.offset_ray_origin_to(center);
        if origin.distance_squared(center) <= radius * radius {
            return None;
        }
        Some((center, radius))
    }
}

impl Quadric for Sphere {
    /// The nearest hit in `(0, t_max)` in object space (pbrt-v4
    /// `BasicIntersect`), with the quadratic solved in intervals so that
    /// the chosen root is certainly positive.
    fn basic_intersect(&self, r: &Ray, t_max: f32) -> Option<QuadricIntersection> {
        let (oi, di) = self.placement.object_ray(r);
        let radius = Interval::exact(self.radius);
        let a = di.length_squared();
        let b = 2.0 * di.dot(&oi);
        let c = oi.length_squared() - radius.sqr();
        // Discriminant as 4a(r + |v|)(r - |v|), v the closest approach
        // vector, which loses less precision than b² - 4ac.
        let v = oi - di.scale(b / (2.0 * a));
        let len = v.length();
        let discrim = 4.0 * a * (radius + len) * (radius - len);
        nearest_root(
            (a, b, c),
            discrim,
            t_max,
            |t| self.hit_point(&oi, &di, t),
            |p, phi| self.clipped(p, phi),
        )
    }

    /// The rendering-space surface interaction for an object-space hit.
    fn interaction_from_intersection(
        &self,
        isect: &QuadricIntersection,
        wo: Vec3,
        time: f32,
    ) -> SurfaceInteraction {
        let p = isect.p_obj;
        let phi = isect.phi;
        let (r, pm) = (self.radius, self.phi_max);
        let u = phi / pm;
        let cos_theta = p.z / r;
        let theta = safe_acos(cos_theta);
        let dtheta = self.theta_z_max - self.theta_z_min;
        let v = (theta - self.theta_z_min) / dtheta;
        let z_radius = (p.x * p.x + p.y * p.y).sqrt();
        let (cos_phi, sin_phi) = (p.x / z_radius, p.y / z_radius);
        let dpdu = Vec3::new(-pm * p.y, pm * p.x, 0.0);
        let sin_theta = safe_sqrt(1.0 - cos_theta * cos_theta);
        let dpdv = dtheta * Vec3::new(p.z * cos_phi, p.z * sin_phi, -r * sin_theta);
        let d2pduu = -pm * pm * Vec3::new(p.x, p.y, 0.0);
        let d2pduv = dtheta * p.z * pm * Vec3::new(-sin_phi, cos_phi, 0.0);
        let d2pdvv = -dtheta * dtheta * p;
        let (dndu, dndv) = weingarten(dpdu, dpdv, d2pduu, d2pduv, d2pdvv);
        let err = gamma(5) * p.abs();
        self.placement.render_interaction(
            Point3fi::from_value_and_error(p, err),
            Vec2::new(u, v),
            wo,
            (dpdu, dpdv),
            (dndu, dndv),
            time,
        )
    }

    /// A point uniform in object-space area on the (partial) surface: z
    /// uniform in `[z_min, z_max]` (Archimedes), φ uniform in `[0, φmax]`.
    fn sample(&self, u: Vec2) -> Option<ShapeSample> {
        let z = lerp(u.x, self.z_max, self.z_min);
        let phi = u.y * self.phi_max;
        let mut p_obj = self.radius * self.normal_at(phi, z);
        p_obj *= self.radius / p_obj.length();
        let err = gamma(5) * p_obj.abs();
        let uv = self.uv_of(p_obj);
        self.placement
            .area_sample(p_obj, err, p_obj, uv, self.area_pdf_obj(p_obj))
    }

    fn pdf(&self, intr: &Interaction) -> f32 {
        if self.placement.similarity.is_some() {
            return 1.0 / self.area;
        }
        self.area_pdf_obj(self.placement.object_point(intr.p()))
    }

    fn sample_from(&self, ctx: &ShapeSampleContext, u: Vec2) -> Option<ShapeSample> {
        let Some((center, radius)) = self.cone(ctx) else {
            return self.sample_from_by_area(ctx, u);
        };
        let sin_theta_max = radius / ctx.p().distance(center);
        let sin2_theta_max = sin_theta_max * sin_theta_max;
        let cos_theta_max = safe_sqrt(1.0 - sin2_theta_max);
        let mut one_minus_cos_theta_max = 1.0 - cos_theta_max;
        let mut cos_theta = (cos_theta_max - 1.0) * u.x + 1.0;
        let mut sin2_theta = 1.0 - cos_theta * cos_theta;
        if sin2_theta_max < SMALL_CONE_SIN2 {
            // Taylor expansion: cos θ is too close to 1 for f32.
            sin2_theta = sin2_theta_max * u.x;
            cos_theta = (1.0 - sin2_theta).sqrt();
            one_minus_cos_theta_max = sin2_theta_max / 2.0;
        }
        // Angle α at the centre between the axis and the sampled point.
        let cos_alpha =
            sin2_theta / sin_theta_max + cos_theta * safe_sqrt(1.0 - sin2_theta / sin2_theta_max);
        let sin_alpha = safe_sqrt(1.0 - cos_alpha * cos_alpha);
        let w = spherical_direction(sin_alpha, cos_alpha, u.y * 2.0 * PI);
        let frame = Frame::from_z((center - ctx.p()).normalize());
        let mut n = frame.from_local(-w);
        let p = center + radius * n;
        if self.placement.reverse_orientation {
            n = -n;
        }
        let err = gamma(5) * p.abs();
        let uv = self.uv_of(self.placement.object_point(p));
        let intr = Interaction::on_surface(Point3fi::from_value_and_error(p, err), n, ctx.time, uv);
        Some(ShapeSample {
            intr,
            pdf: 1.0 / (2.0 * PI * one_minus_cos_theta_max),
        })
    }

    fn pdf_from(&self, ctx: &ShapeSampleContext, wi: Vec3) -> f32 {
        let Some((center, radius)) = self.cone(ctx) else {
            return self.pdf_from_by_area(ctx, wi);
        };
        let to_center = center - ctx.p();
        let sin2_theta_max = radius * radius / to_center.length_squared();
        // Outside the cone (tested by the sine, accurate for tiny cones;
        // pbrt-v4 does not test). The slack of 1e-3 in sin² keeps samples
        // on the silhouette, rounded just outside, inside.
        let axis = to_center.normalize();
        let w = wi.normalize();
        if w.dot(axis) <= 0.0 || w.cross(axis).length_squared() > sin2_theta_max * (1.0 + 1e-3) {
            return 0.0;
        }
        let one_minus_cos = if sin2_theta_max < SMALL_CONE_SIN2 {
            sin2_theta_max / 2.0
        } else {
            1.0 - safe_sqrt(1.0 - sin2_theta_max)
        };
        1.0 / (2.0 * PI * one_minus_cos)
    }
}
