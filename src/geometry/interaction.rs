//! Points where light interacts with the scene (book §2.10 and §4.1;
//! pbrt-v4 `interaction.h`, `ray.h`): [`Interaction`] (a point with error
//! bounds, normal, uv, time and media) and [`SurfaceInteraction`] (adds the
//! surface's partial derivatives and the shading frame), with pbrt-v4's
//! robust spawning of secondary rays (book §6.8.6): the origin is pushed
//! along the normal just past the point's error box and rounded away from
//! the surface, so a ray leaving a surface never hits it again at t ≈ 0.
//!
//! Every interaction carries the media around it: a [`MediumInterface`]
//! when the surface separates two media, otherwise the one medium it is in
//! (set from the ray by [`SurfaceInteraction::set_medium_properties`]).

use glam::{Vec2, Vec3};

use super::interval::Point3fi;
use super::ray::{MediumInterface, MediumRef, Ray, RayDifferential};
use super::transform_fi;
use super::vecmath::{difference_of_products, face_forward, next_float_down, next_float_up};
use crate::util::transform::Transform;

/// How far short of the target a shadow ray stops (`t_max = 1 -
/// SHADOW_EPSILON` for rays from [`Interaction::spawn_ray_to`]; pbrt-v4
/// `ShadowEpsilon`).
pub const SHADOW_EPSILON: f32 = 0.0001;

/// The point just off `pi` on the side of the normal `n` that `w` points
/// to: offset along `n` by the error box's extent in that direction, then
/// rounded one float further (pbrt-v4 `OffsetRayOrigin`). With `n` zero
/// (a point in a medium) the point itself.
pub fn offset_ray_origin(pi: &Point3fi, n: Vec3, w: Vec3) -> Vec3 {
    let d = n.abs().dot(pi.error());
    let mut offset = d * n;
    if w.dot(n) < 0.0 {
        offset = -offset;
    }
    let mut po = pi.mid() + offset;
    for i in 0..3 {
        if offset[i] > 0.0 {
            po[i] = next_float_up(po[i]);
        } else if offset[i] < 0.0 {
            po[i] = next_float_down(po[i]);
        }
    }
    po
}

/// A ray leaving `pi` in direction `d` (pbrt-v4 `SpawnRay`).
pub fn spawn_ray(pi: &Point3fi, n: Vec3, time: f32, d: Vec3) -> Ray {
    Ray::with_time(offset_ray_origin(pi, n, d), d, time, MediumRef::NONE)
}

/// A ray from `p_from` whose `t = 1` is `p_to` (pbrt-v4 `SpawnRayTo`).
pub fn spawn_ray_to(p_from: &Point3fi, n: Vec3, time: f32, p_to: Vec3) -> Ray {
    spawn_ray(p_from, n, time, p_to - p_from.mid())
}

/// A ray between two surface points, both ends offset off their surfaces.
pub fn spawn_ray_between(
    p_from: &Point3fi,
    n_from: Vec3,
    time: f32,
    p_to: &Point3fi,
    n_to: Vec3,
) -> Ray {
    let pf = offset_ray_origin(p_from, n_from, p_to.mid() - p_from.mid());
    let pt = offset_ray_origin(p_to, n_to, pf - p_to.mid());
    Ray::with_time(pf, pt - pf, time, MediumRef::NONE)
}

/// The ray-spawning methods [`Interaction`] and [`SurfaceInteraction`]
/// share, written once over their common fields (`pi`, `n`, `time`,
/// `medium_interface`, `medium`).
macro_rules! spawn_methods {
    () => {
        /// The ray origin for direction `w`, offset off the surface by the
        /// point's error bounds.
        pub fn offset_ray_origin(&self, w: Vec3) -> Vec3 {
            offset_ray_origin(&self.pi, self.n, w)
        }

        /// A ray leaving in direction `d`, in the medium on that side.
        pub fn spawn_ray(&self, d: Vec3) -> Ray {
            let mut r = spawn_ray(&self.pi, self.n, self.time, d);
            r.medium = self.get_medium(d);
            r
        }

        /// A ray to `p2` (at `t = 1`); trace it to `1 - SHADOW_EPSILON`.
        pub fn spawn_ray_to(&self, p2: Vec3) -> Ray {
            let mut r = spawn_ray_to(&self.pi, self.n, self.time, p2);
            r.medium = self.get_medium(r.d);
            r
        }

        /// A ray to another interaction, both ends offset off their surfaces.
        pub fn spawn_ray_to_interaction(&self, it: &Interaction) -> Ray {
            let mut r = spawn_ray_between(&self.pi, self.n, self.time, &it.pi, it.n);
            r.medium = self.get_medium(r.d);
            r
        }

        /// The medium a ray leaving in direction `w` enters.
        pub fn get_medium(&self, w: Vec3) -> MediumRef {
            get_medium(self.medium_interface.as_ref(), self.medium, self.n, w)
        }
    };
}

/// A point on a surface or in a medium (pbrt-v4 `Interaction`). `n` is
/// zero for a point in a medium.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Interaction {
    pub pi: Point3fi,
    pub time: f32,
    /// Towards the viewer (normalised); zero when there is none.
    pub wo: Vec3,
    pub n: Vec3,
    pub uv: Vec2,
    /// Set when the point is on a surface between two media.
    pub medium_interface: Option<MediumInterface>,
    /// The medium the point is in, when `medium_interface` is not set.
    pub medium: MediumRef,
}

impl Interaction {
    /// A surface point with outgoing direction `wo` (normalised here when
    /// not zero).
    pub fn new(pi: Point3fi, n: Vec3, uv: Vec2, wo: Vec3, time: f32) -> Interaction {
        Interaction {
            pi,
            n,
            uv,
            wo: wo.normalize_or_zero(),
            time,
            ..Default::default()
        }
    }

    /// A surface point with no outgoing direction, as shape sampling makes.
    pub fn on_surface(pi: Point3fi, n: Vec3, time: f32, uv: Vec2) -> Interaction {
        Interaction {
            pi,
            n,
            uv,
            time,
            ..Default::default()
        }
    }

    /// A point in a medium.
    pub fn in_medium(p: Vec3, wo: Vec3, time: f32, medium: MediumRef) -> Interaction {
        Interaction {
            pi: Point3fi::exact(p),
            wo,
            time,
            medium,
            ..Default::default()
        }
    }

    /// The point (midpoint of its error box).
    #[inline]
    pub fn p(&self) -> Vec3 {
        self.pi.mid()
    }

    pub fn is_surface_interaction(&self) -> bool {
        self.n != Vec3::ZERO
    }

    pub fn is_medium_interaction(&self) -> bool {
        !self.is_surface_interaction()
    }

    spawn_methods!();

    pub fn offset_ray_origin_to(&self, pt: Vec3) -> Vec3 {
        self.offset_ray_origin(pt - self.p())
    }

    /// The medium at the point (the inside one when on an interface).
    pub fn medium(&self) -> MediumRef {
        self.medium_interface
            .map(|mi| mi.inside)
            .unwrap_or(self.medium)
    }
}

fn get_medium(mi: Option<&MediumInterface>, medium: MediumRef, n: Vec3, w: Vec3) -> MediumRef {
    match mi {
        Some(mi) if w.dot(n) > 0.0 => mi.outside,
        Some(mi) => mi.inside,
        None => medium,
    }
}

/// The shading frame: a perturbed normal and partial derivatives (bump or
/// interpolated normals) that shading uses in place of the true geometry.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Shading {
    pub n: Vec3,
    pub dpdu: Vec3,
    pub dpdv: Vec3,
    pub dndu: Vec3,
    pub dndv: Vec3,
}

/// A ray–surface intersection point (pbrt-v4 `SurfaceInteraction`).
///
/// `n` is the geometric normal, `cross(dpdu, dpdv)` normalised and flipped
/// when the shape's orientation is reversed or its transform swaps
/// handedness. `shading.n` always lies in the same hemisphere as `n`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SurfaceInteraction {
    pub pi: Point3fi,
    pub time: f32,
    pub wo: Vec3,
    pub n: Vec3,
    pub uv: Vec2,
    pub medium_interface: Option<MediumInterface>,
    pub medium: MediumRef,
    pub dpdu: Vec3,
    pub dpdv: Vec3,
    pub dndu: Vec3,
    pub dndv: Vec3,
    pub shading: Shading,
    /// The mesh's `faceIndices` entry (Ptex face), 0 when it has none.
    pub face_index: i32,
    /// Screen-space derivatives, filled in from ray differentials when
    /// textures need them (zero until then).
    pub dpdx: Vec3,
    pub dpdy: Vec3,
    pub dudx: f32,
    pub dvdx: f32,
    pub dudy: f32,
    pub dvdy: f32,
    /// The material of the primitive hit (an index into the scene's
    /// materials; `None` for an `interface` material or before the
    /// primitive sets it).
    pub material: Option<u32>,
    /// The area light of the primitive hit (an index into the scene's
    /// lights), if it emits.
    pub area_light: Option<u32>,
}

impl SurfaceInteraction {
    /// The interaction at `pi` on a surface with the given parametric
    /// derivatives; the normal is `cross(dpdu, dpdv)`, flipped when
    /// `flip_normal`; the shading frame starts equal to the true one.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        pi: Point3fi,
        uv: Vec2,
        wo: Vec3,
        dpdu: Vec3,
        dpdv: Vec3,
        dndu: Vec3,
        dndv: Vec3,
        time: f32,
        flip_normal: bool,
    ) -> SurfaceInteraction {
        let mut n = dpdu.cross(dpdv).normalize();
        if flip_normal {
            n = -n;
        }
        SurfaceInteraction {
            pi,
            time,
            wo: wo.normalize_or_zero(),
            n,
            uv,
            dpdu,
            dpdv,
            dndu,
            dndv,
            shading: Shading {
                n,
                dpdu,
                dpdv,
                dndu,
                dndv,
            },
            ..Default::default()
        }
    }

    #[inline]
    pub fn p(&self) -> Vec3 {
        self.pi.mid()
    }

    /// The plain [`Interaction`] part.
    pub fn interaction(&self) -> Interaction {
        Interaction {
            pi: self.pi,
            time: self.time,
            wo: self.wo,
            n: self.n,
            uv: self.uv,
            medium_interface: self.medium_interface,
            medium: self.medium,
        }
    }

    /// Sets the shading frame. When `orientation_is_authoritative`, the
    /// geometric normal is flipped to the shading normal's side, otherwise
    /// the other way round. Very long shading tangents are scaled down.
    pub fn set_shading_geometry(
        &mut self,
        ns: Vec3,
        dpdus: Vec3,
        dpdvs: Vec3,
        dndus: Vec3,
        dndvs: Vec3,
        orientation_is_authoritative: bool,
    ) {
        self.shading.n = ns;
        if orientation_is_authoritative {
            self.n = face_forward(self.n, self.shading.n);
        } else {
            self.shading.n = face_forward(self.shading.n, self.n);
        }
        self.shading.dpdu = dpdus;
        self.shading.dpdv = dpdvs;
        self.shading.dndu = dndus;
        self.shading.dndv = dndvs;
        while self.shading.dpdu.length_squared() > 1e16 || self.shading.dpdv.length_squared() > 1e16
        {
            self.shading.dpdu /= 1e8;
            self.shading.dpdv /= 1e8;
        }
    }

    /// Sets the media after a primitive is hit: its interface when it
    /// separates two media, otherwise the ray's medium (pbrt-v4's medium
    /// part of `SetIntersectionProperties`).
    pub fn set_medium_properties(&mut self, prim: Option<&MediumInterface>, ray_medium: MediumRef) {
        match prim {
            Some(mi) if mi.is_transition() => self.medium_interface = Some(*mi),
            _ => {
                self.medium_interface = None;
                self.medium = ray_medium;
            }
        }
    }

    spawn_methods!();

    /// Continues `ray` past this point (as for an alpha-cut-out hit at
    /// parametric distance `t`), keeping its differentials in step.
    pub fn skip_intersection(&self, ray: &mut RayDifferential, t: f32) {
        let d = ray.ray.d;
        ray.ray = self.spawn_ray(d);
        if ray.has_differentials {
            ray.rx_origin += t * ray.rx_direction;
            ray.ry_origin += t * ray.ry_direction;
        }
    }

    /// This interaction under transform `t` (pbrt-v4
    /// `Transform::operator()(SurfaceInteraction)`): the point with error
    /// bounds, normals by the inverse transpose and renormalised, and the
    /// shading normal turned to the geometric normal's side.
    pub fn transformed(&self, t: &Transform) -> SurfaceInteraction {
        let v = |x: Vec3| t.apply_vector(x);
        let nrm = |x: Vec3| t.apply_normal(x);
        let shading_n = nrm(self.shading.n).normalize();
        let n = nrm(self.n).normalize();
        SurfaceInteraction {
            pi: transform_fi::point_fi(t, &self.pi),
            time: self.time,
            wo: v(self.wo).normalize_or_zero(),
            n,
            uv: self.uv,
            medium_interface: self.medium_interface,
            medium: self.medium,
            dpdu: v(self.dpdu),
            dpdv: v(self.dpdv),
            dndu: nrm(self.dndu),
            dndv: nrm(self.dndv),
            shading: Shading {
                n: face_forward(shading_n, n),
                dpdu: v(self.shading.dpdu),
                dpdv: v(self.shading.dpdv),
                dndu: nrm(self.shading.dndu),
                dndv: nrm(self.shading.dndv),
            },
            face_index: self.face_index,
            dpdx: v(self.dpdx),
            dpdy: v(self.dpdy),
            dudx: self.dudx,
            dvdx: self.dvdx,
            dudy: self.dudy,
            dvdy: self.dvdy,
            material: self.material,
            area_light: self.area_light,
        }
    }

    /// Estimates the screen-space derivatives of the point and of (u, v)
    /// (pbrt-v4 `ComputeDifferentials`): from the ray's differentials where
    /// they meet the tangent plane, else from `approximate` (the camera's
    /// `Approximate_dp_dxy`). `disable` (`--disable-texture-filtering`)
    /// zeroes them all.
    pub fn compute_differentials(
        &mut self,
        ray: &RayDifferential,
        disable: bool,
        approximate: impl FnOnce(Vec3, Vec3, f32) -> (Vec3, Vec3),
    ) {
        if disable {
            self.dudx = 0.0;
            self.dudy = 0.0;
            self.dvdx = 0.0;
            self.dvdy = 0.0;
            self.dpdx = Vec3::ZERO;
            self.dpdy = Vec3::ZERO;
            return;
        }
        let n = self.n;
        let p = self.p();
        if ray.has_differentials && n.dot(ray.rx_direction) != 0.0 && n.dot(ray.ry_direction) != 0.0 {
            let d = -n.dot(p);
            let tx = (-n.dot(ray.rx_origin) - d) / n.dot(ray.rx_direction);
            let ty = (-n.dot(ray.ry_origin) - d) / n.dot(ray.ry_direction);
            self.dpdx = ray.rx_origin + tx * ray.rx_direction - p;
            self.dpdy = ray.ry_origin + ty * ray.ry_direction - p;
        } else {
            let (dx, dy) = approximate(p, n, self.time);
            self.dpdx = dx;
            self.dpdy = dy;
        }
        // Least squares for (du, dv) from dp = dpdu du + dpdv dv.
        let (a00, a01, a11) = (self.dpdu.dot(self.dpdu), self.dpdu.dot(self.dpdv), self.dpdv.dot(self.dpdv));
        let inv_det = 1.0 / difference_of_products(a00, a11, a01, a01);
        let inv_det = if inv_det.is_finite() { inv_det } else { 0.0 };
        let (b0x, b1x) = (self.dpdu.dot(self.dpdx), self.dpdv.dot(self.dpdx));
        let (b0y, b1y) = (self.dpdu.dot(self.dpdy), self.dpdv.dot(self.dpdy));
        let clamp = |v: f32| if v.is_finite() { v.clamp(-1e8, 1e8) } else { 0.0 };
        self.dudx = clamp(difference_of_products(a11, b0x, a01, b1x) * inv_det);
        self.dvdx = clamp(difference_of_products(a00, b1x, a01, b0x) * inv_det);
        self.dudy = clamp(difference_of_products(a11, b0y, a01, b1y) * inv_det);
        self.dvdy = clamp(difference_of_products(a00, b1y, a01, b0y) * inv_det);
    }

    /// The ray leaving in direction `wi` after scattering, with ray
    /// differentials for perfectly specular reflection or transmission
    /// (pbrt-v4 `SurfaceInteraction::SpawnRay(rayi, bsdf, wi, flags, eta)`;
    /// `specular_reflection`/`specular_transmission` say which the sampled
    /// lobe was, exactly).
    pub fn spawn_ray_scattered(
        &self,
        rayi: &RayDifferential,
        wi: Vec3,
        specular_reflection: bool,
        specular_transmission: bool,
        eta: f32,
    ) -> RayDifferential {
        let mut rd = RayDifferential::new(self.spawn_ray(wi));
        if rayi.has_differentials && (specular_reflection || specular_transmission) {
            let mut n = self.shading.n;
            let mut dndx = self.shading.dndu * self.dudx + self.shading.dndv * self.dvdx;
            let mut dndy = self.shading.dndu * self.dudy + self.shading.dndv * self.dvdy;
            let wo = self.wo;
            let dwodx = -rayi.rx_direction - wo;
            let dwody = -rayi.ry_direction - wo;
            rd.has_differentials = true;
            rd.rx_origin = self.p() + self.dpdx;
            rd.ry_origin = self.p() + self.dpdy;
            if specular_reflection {
                let dx = dwodx.dot(n) + wo.dot(dndx);
                let dy = dwody.dot(n) + wo.dot(dndy);
                rd.rx_direction = wi - dwodx + 2.0 * (wo.dot(n) * dndx + dx * n);
                rd.ry_direction = wi - dwody + 2.0 * (wo.dot(n) * dndy + dy * n);
            } else {
                if wo.dot(n) < 0.0 {
                    n = -n;
                    dndx = -dndx;
                    dndy = -dndy;
                }
                let dx = dwodx.dot(n) + wo.dot(dndx);
                let dy = dwody.dot(n) + wo.dot(dndy);
                let mu = wo.dot(n) / eta - wi.dot(n).abs();
                let k = 1.0 / eta + 1.0 / (eta * eta) * wo.dot(n) / wi.dot(n);
                rd.rx_direction = wi - eta * dwodx + (mu * dndx + dx * k * n);
                rd.ry_direction = wi - eta * dwody + (mu * dndy + dy * k * n);
            }
        }
        if rd.rx_direction.length_squared() > 1e16
            || rd.ry_direction.length_squared() > 1e16
            || rd.rx_origin.length_squared() > 1e16
            || rd.ry_origin.length_squared() > 1e16
        {
            rd.has_differentials = false;
        }
        rd
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn offset_leaves_the_error_box_on_the_right_side() {
        let p = Vec3::new(1.0, 2.0, 3.0);
        let pi = Point3fi::from_value_and_error(p, Vec3::splat(1e-3));
        let n = Vec3::new(0.0, 0.0, 1.0);
        let up = offset_ray_origin(&pi, n, Vec3::new(0.3, 0.0, 1.0));
        let down = offset_ray_origin(&pi, n, Vec3::new(0.3, 0.0, -1.0));
        assert!(up.z > pi.z.high && down.z < pi.z.low);
        assert_eq!((up.x, up.y), (p.x, p.y));
    }

    #[test]
    fn media_follow_the_normal() {
        let mut si = SurfaceInteraction::new(
            Point3fi::exact(Vec3::ZERO),
            Vec2::ZERO,
            Vec3::Z,
            Vec3::X,
            Vec3::Y,
            Vec3::ZERO,
            Vec3::ZERO,
            0.0,
            false,
        );
        assert_eq!(si.n, Vec3::Z);
        let mi = MediumInterface {
            inside: MediumRef(Some(1)),
            outside: MediumRef(Some(2)),
        };
        si.set_medium_properties(Some(&mi), MediumRef(Some(7)));
        assert_eq!(si.spawn_ray(Vec3::Z).medium, MediumRef(Some(2)));
        assert_eq!(si.spawn_ray(-Vec3::Z).medium, MediumRef(Some(1)));
        si.set_medium_properties(
            Some(&MediumInterface::uniform(MediumRef(Some(3)))),
            MediumRef(Some(7)),
        );
        assert_eq!(si.spawn_ray(-Vec3::Z).medium, MediumRef(Some(7)));
    }
}
