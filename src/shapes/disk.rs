//! Disks and annuli in the plane z = height (book §6.4; pbrt-v4 `Disk`).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `height` | float | 0 | z of the disk's plane |
//! | `radius` | float | 1 | outer radius |
//! | `innerradius` | float | 0 | inner radius (an annulus when > 0) |
//! | `phimax` | float | 360 | azimuth range in degrees (clamped to [0, 360]) |
//!
//! Area sampling uses the concentric map for a whole disk, as pbrt-v4
//! does, and the polar map over the annulus sector otherwise (pbrt-v4
//! samples the whole disk even then).

use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::quadric::{phi_max_radians, phi_of, Placement, Quadric, QuadricIntersection};
use super::ShapeSample;
use crate::geometry::interaction::{Interaction, SurfaceInteraction};
use crate::geometry::vecmath::lerp;
use crate::geometry::{Bounds3f, DirectionCone, Interval, Point3fi, Ray};
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::Result;
use crate::util::sampling::sample_uniform_disk_concentric;
use crate::util::transform::Transform;

/// A disk of radius `radius` (minus `inner_radius`) at object-space height
/// `height`, facing +z, over azimuths `[0, φmax]`.
#[derive(Clone, Debug)]
pub struct Disk {
    placement: Placement,
    height: f32,
    radius: f32,
    inner_radius: f32,
    phi_max: f32,
    area: f32,
}

/// A `disk` from its parameters.
pub fn create(
    params: &ParameterDictionary,
    render_from_object: &Arc<Transform>,
    reverse: bool,
) -> Result<Disk> {
    let height = params.get_one_float("height", 0.0)?;
    let radius = params.get_one_float("radius", 1.0)?;
    let inner = params.get_one_float("innerradius", 0.0)?;
    let phimax = params.get_one_float("phimax", 360.0)?;
    Ok(Disk::new(
        render_from_object,
        reverse,
        height,
        radius,
        inner,
        phimax,
    ))
}

impl Disk {
    pub fn new(
        render_from_object: &Arc<Transform>,
        reverse_orientation: bool,
        height: f32,
        radius: f32,
        inner_radius: f32,
        phi_max_degrees: f32,
    ) -> Disk {
        let mut d = Disk {
            placement: Placement::new(render_from_object, reverse_orientation),
            height,
            radius,
            inner_radius,
            phi_max: phi_max_radians(phi_max_degrees),
            area: 0.0,
        };
        // The area scale of a plane is the same everywhere.
        d.area = d.object_area() * d.placement.area_scale(Vec3::Z);
        d
    }

    fn object_area(&self) -> f32 {
        self.phi_max * 0.5 * (self.radius * self.radius - self.inner_radius * self.inner_radius)
    }

    fn is_whole(&self) -> bool {
        self.inner_radius == 0.0 && self.phi_max >= phi_max_radians(360.0)
    }

    pub fn bounds(&self) -> Bounds3f {
        let r = self.radius;
        self.placement.bounds(&Bounds3f::new(
            Vec3::new(-r, -r, self.height),
            Vec3::new(r, r, self.height),
        ))
    }

    pub fn normal_bounds(&self) -> DirectionCone {
        let mut n = self.placement.transform().apply_normal(Vec3::Z);
        if self.placement.reverse_orientation {
            n = -n;
        }
        DirectionCone::from_direction(n)
    }

    pub fn area(&self) -> f32 {
        self.area
    }

}

impl Quadric for Disk {
    /// The hit with the plane, if inside the radii and φmax. Unlike pbrt-v4
    /// (plain floats), t is bounded in interval arithmetic and the hit kept
    /// only when certainly positive, so that a ray spawned off the disk
    /// under a transform with large rounding error cannot hit it again.
    fn basic_intersect(&self, r: &Ray, t_max: f32) -> Option<QuadricIntersection> {
        let (oi, di) = self.placement.object_ray(r);
        if di.z.midpoint() == 0.0 {
            return None;
        }
        let ti = (Interval::exact(self.height) - oi.z) / di.z;
        let t = ti.midpoint();
        if ti.low <= 0.0 || t >= t_max {
            return None;
        }
        let p = oi.mid() + t * di.mid();
        let dist2 = p.x * p.x + p.y * p.y;
        if dist2 > self.radius * self.radius || dist2 < self.inner_radius * self.inner_radius {
            return None;
        }
        let phi = phi_of(p.y, p.x);
        if phi > self.phi_max {
            return None;
        }
        Some(QuadricIntersection {
            t_hit: t,
            p_obj: p,
            phi,
        })
    }

    fn interaction_from_intersection(
        &self,
        isect: &QuadricIntersection,
        wo: Vec3,
        time: f32,
    ) -> SurfaceInteraction {
        let mut p = isect.p_obj;
        let pm = self.phi_max;
        let u = isect.phi / pm;
        let r_hit = (p.x * p.x + p.y * p.y).sqrt();
        let v = (self.radius - r_hit) / (self.radius - self.inner_radius);
        let dpdu = Vec3::new(-pm * p.y, pm * p.x, 0.0);
        let dpdv = Vec3::new(p.x, p.y, 0.0) * (self.inner_radius - self.radius) / r_hit;
        // The point is put exactly on the plane, so it has no error there.
        p.z = self.height;
        self.placement.render_interaction(
            Point3fi::exact(p),
            Vec2::new(u, v),
            wo,
            (dpdu, dpdv),
            (Vec3::ZERO, Vec3::ZERO),
            time,
        )
    }

    /// A point uniform in area on the disk, annulus or sector.
    fn sample(&self, u: Vec2) -> Option<ShapeSample> {
        let (pd, phi) = if self.is_whole() {
            let pd = sample_uniform_disk_concentric(u);
            (pd, phi_of(pd.y, pd.x))
        } else {
            let ri2 = self.inner_radius * self.inner_radius;
            let r = lerp(u.x, ri2, self.radius * self.radius).max(0.0).sqrt() / self.radius;
            let phi = u.y * self.phi_max;
            (r * Vec2::new(phi.cos(), phi.sin()), phi)
        };
        let p_obj = Vec3::new(pd.x * self.radius, pd.y * self.radius, self.height);
        let r_sample = (p_obj.x * p_obj.x + p_obj.y * p_obj.y).sqrt();
        let uv = Vec2::new(
            phi / self.phi_max,
            (self.radius - r_sample) / (self.radius - self.inner_radius),
        );
        // Exact in object space: the error is the transform's alone.
        self.placement
            .area_sample(p_obj, Vec3::ZERO, Vec3::Z, uv, 1.0 / self.area)
    }

    fn pdf(&self, _intr: &Interaction) -> f32 {
        1.0 / self.area
    }
}
