//! Cylinders about the z axis, open at both ends (book §6.3; pbrt-v4
//! `Cylinder`).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `radius` | float | 1 | radius |
//! | `zmin` | float | −1 | lower end (the two ends may be given in either order) |
//! | `zmax` | float | 1 | upper end |
//! | `phimax` | float | 360 | azimuth range in degrees (clamped to [0, 360]) |
//!
//! Intersection solves the quadratic in interval arithmetic; the hit is
//! reprojected onto the cylinder with error bound γ₃|(x, y, 0)|. Sampling is
//! by area (converted to solid angle for [`Cylinder::sample_from`]).

use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::quadric::{
    nearest_root, phi_max_radians, phi_of, weingarten, Placement, Quadric,
    QuadricIntersection,
};
use super::ShapeSample;
use crate::geometry::interaction::{Interaction, SurfaceInteraction};
use crate::geometry::vecmath::{gamma, lerp};
use crate::geometry::{Bounds3f, DirectionCone, Interval, Point3fi, Ray};
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::Result;
use crate::util::transform::Transform;

/// A cylinder of radius `radius` about the object-space z axis, from
/// `z_min` to `z_max`, over azimuths `[0, φmax]`.
#[derive(Clone, Debug)]
pub struct Cylinder {
    placement: Placement,
    radius: f32,
    z_min: f32,
    z_max: f32,
    phi_max: f32,
    area: f32,
}

/// A `cylinder` from its parameters.
pub fn create(
    params: &ParameterDictionary,
    render_from_object: &Arc<Transform>,
    reverse: bool,
) -> Result<Cylinder> {
    let radius = params.get_one_float("radius", 1.0)?;
    let zmin = params.get_one_float("zmin", -1.0)?;
    let zmax = params.get_one_float("zmax", 1.0)?;
    let phimax = params.get_one_float("phimax", 360.0)?;
    Ok(Cylinder::new(
        render_from_object,
        reverse,
        radius,
        zmin,
        zmax,
        phimax,
    ))
}

impl Cylinder {
    pub fn new(
        render_from_object: &Arc<Transform>,
        reverse_orientation: bool,
        radius: f32,
        z_min: f32,
        z_max: f32,
        phi_max_degrees: f32,
    ) -> Cylinder {
        let mut c = Cylinder {
            placement: Placement::new(render_from_object, reverse_orientation),
            radius,
            z_min: z_min.min(z_max),
            z_max: z_min.max(z_max),
            phi_max: phi_max_radians(phi_max_degrees),
            area: 0.0,
        };
        let pm = c.phi_max;
        let area = c.placement.render_area(c.object_area(), 1024, 1, |u, _| {
            let phi = u * pm;
            Vec3::new(phi.cos(), phi.sin(), 0.0)
        });
        c.area = area;
        c
    }

    fn object_area(&self) -> f32 {
        (self.z_max - self.z_min) * self.radius * self.phi_max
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

    /// `p` moved radially onto the cylinder.
    fn reproject(&self, mut p: Vec3) -> Vec3 {
        let hit_rad = (p.x * p.x + p.y * p.y).sqrt();
        p.x *= self.radius / hit_rad;
        p.y *= self.radius / hit_rad;
        p
    }

    fn hit_point(&self, oi: &Point3fi, di: &Point3fi, t: Interval) -> (Vec3, f32) {
        let p = self.reproject(oi.mid() + t.midpoint() * di.mid());
        (p, phi_of(p.y, p.x))
    }

    fn clipped(&self, p: Vec3, phi: f32) -> bool {
        p.z < self.z_min || p.z > self.z_max || phi > self.phi_max
    }

    fn area_pdf_obj(&self, p_obj: Vec3) -> f32 {
        let n = Vec3::new(p_obj.x, p_obj.y, 0.0) / self.radius;
        1.0 / (self.object_area() * self.placement.area_scale(n))
    }

}

impl Quadric for Cylinder {
    /// The nearest hit in `(0, t_max)` in object space.
    fn basic_intersect(&self, r: &Ray, t_max: f32) -> Option<QuadricIntersection> {
        let (oi, di) = self.placement.object_ray(r);
        let radius = Interval::exact(self.radius);
        let a = di.x.sqr() + di.y.sqr();
        let b = 2.0 * (di.x * oi.x + di.y * oi.y);
        let c = oi.x.sqr() + oi.y.sqr() - radius.sqr();
        let f = b / (2.0 * a);
        let (vx, vy) = (oi.x - f * di.x, oi.y - f * di.y);
        let len = (vx.sqr() + vy.sqr()).sqrt();
        let discrim = 4.0 * a * (radius + len) * (radius - len);
        nearest_root(
            (a, b, c),
            discrim,
            t_max,
            |t| self.hit_point(&oi, &di, t),
            |p, phi| self.clipped(p, phi),
        )
    }

    fn interaction_from_intersection(
        &self,
        isect: &QuadricIntersection,
        wo: Vec3,
        time: f32,
    ) -> SurfaceInteraction {
        let p = isect.p_obj;
        let pm = self.phi_max;
        let u = isect.phi / pm;
        let v = (p.z - self.z_min) / (self.z_max - self.z_min);
        let dpdu = Vec3::new(-pm * p.y, pm * p.x, 0.0);
        let dpdv = Vec3::new(0.0, 0.0, self.z_max - self.z_min);
        let d2pduu = -pm * pm * Vec3::new(p.x, p.y, 0.0);
        let (dndu, dndv) = weingarten(dpdu, dpdv, d2pduu, Vec3::ZERO, Vec3::ZERO);
        let err = gamma(3) * Vec3::new(p.x, p.y, 0.0).abs();
        self.placement.render_interaction(
            Point3fi::from_value_and_error(p, err),
            Vec2::new(u, v),
            wo,
            (dpdu, dpdv),
            (dndu, dndv),
            time,
        )
    }

    /// A point uniform in object-space area: z and φ uniform.
    fn sample(&self, u: Vec2) -> Option<ShapeSample> {
        let z = lerp(u.x, self.z_min, self.z_max);
        let phi = u.y * self.phi_max;
        let p = self.reproject(Vec3::new(
            self.radius * phi.cos(),
            self.radius * phi.sin(),
            z,
        ));
        let err = gamma(3) * Vec3::new(p.x, p.y, 0.0).abs();
        let uv = Vec2::new(
            phi / self.phi_max,
            (p.z - self.z_min) / (self.z_max - self.z_min),
        );
        let n_obj = Vec3::new(p.x, p.y, 0.0);
        self.placement
            .area_sample(p, err, n_obj, uv, self.area_pdf_obj(p))
    }

    fn pdf(&self, intr: &Interaction) -> f32 {
        if self.placement.similarity.is_some() {
            return 1.0 / self.area;
        }
        self.area_pdf_obj(self.placement.object_point(intr.p()))
    }
}
