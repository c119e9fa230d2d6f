//! What the three quadrics (sphere, cylinder, disk) share: their placement
//! in rendering space, the object-space ray with error bounds, the
//! Weingarten equations for normal derivatives (book §6.2.3), and the
//! rendering-space area scale that makes their areas and area densities
//! correct under any linear part of the transform (see the deviations in
//! the module doc of `shapes`); also the root selection of the sphere's and
//! cylinder's quadratic (book §6.2.2) and the steps every quadric's
//! intersection, interaction and sampling end with.

use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::{
    area_sample_to_solid_angle, solid_angle_pdf_by_intersection, ShapeIntersection, ShapeSample,
    ShapeSampleContext,
};
use crate::geometry::interaction::{Interaction, SurfaceInteraction};
use crate::geometry::transform_fi;
use crate::geometry::vecmath::difference_of_products;
use crate::geometry::{Bounds3f, Interval, Point3fi, Ray, Vector3fi};
use crate::util::transform::Transform;

/// A quadric's hit in object space, before the surface interaction is
/// made (pbrt-v4 `QuadricIntersection`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuadricIntersection {
    pub t_hit: f32,
    pub p_obj: Vec3,
    pub phi: f32,
}

/// Where a quadric sits: render-from-object and what follows from it.
#[derive(Clone, Debug)]
pub struct Placement {
    pub render_from_object: Arc<Transform>,
    pub reverse_orientation: bool,
    pub transform_swaps_handedness: bool,
    /// |det| of the linear part.
    det: f32,
    /// The scale factor when the linear part is a uniform scale times a
    /// rotation (or reflection); then areas scale by its square.
    pub similarity: Option<f32>,
}

impl Placement {
    pub fn new(render_from_object: &Arc<Transform>, reverse_orientation: bool) -> Placement {
        let t = render_from_object;
        let c = [
            t.apply_vector(Vec3::X),
            t.apply_vector(Vec3::Y),
            t.apply_vector(Vec3::Z),
        ];
        let det = c[0].dot(c[1].cross(c[2])).abs();
        let l = [c[0].length(), c[1].length(), c[2].length()];
        let s = (l[0] + l[1] + l[2]) / 3.0;
        let tol = 1e-4;
        let uniform = l.iter().all(|&li| (li - s).abs() <= tol * s)
            && [(0, 1), (1, 2), (2, 0)]
                .iter()
                .all(|&(i, j)| c[i].dot(c[j]).abs() <= tol * s * s);
        Placement {
            render_from_object: render_from_object.clone(),
            reverse_orientation,
            transform_swaps_handedness: t.swaps_handedness(),
            det,
            similarity: if uniform && s > 0.0 && s.is_finite() {
                Some(s)
            } else {
                None
            },
        }
    }

    /// Whether the geometric normal is flipped from `cross(dpdu, dpdv)`.
    pub fn flip_normal(&self) -> bool {
        self.reverse_orientation ^ self.transform_swaps_handedness
    }

    #[inline]
    pub fn transform(&self) -> &Transform {
        &self.render_from_object
    }

    /// The ray's origin and direction in object space, with error bounds.
    #[inline]
    pub fn object_ray(&self, r: &Ray) -> (Point3fi, Vector3fi) {
        let t = self.transform();
        (
            transform_fi::inverse_point_fi(t, &Point3fi::exact(r.o)),
            transform_fi::inverse_vector_fi(t, &Point3fi::exact(r.d)),
        )
    }

    /// Rendering-space area per object-space area at a point whose unit
    /// object-space normal is `n_obj`: |det M| |M⁻ᵀ n|.
    pub fn area_scale(&self, n_obj: Vec3) -> f32 {
        match self.similarity {
            Some(s) => s * s,
            None => self.det * self.transform().apply_normal(n_obj).length(),
        }
    }

    /// The object-space interaction taken to rendering space.
    pub fn to_render(&self, si: &SurfaceInteraction) -> SurfaceInteraction {
        si.transformed(self.transform())
    }

    pub fn object_point(&self, p: Vec3) -> Vec3 {
        transform_fi::inverse_point(self.transform(), p)
    }

    pub fn object_vector(&self, v: Vec3) -> Vec3 {
        transform_fi::inverse_vector(self.transform(), v)
    }

    pub fn render_point_fi(&self, p_obj: Vec3, err: Vec3) -> Point3fi {
        transform_fi::point_fi(
            self.transform(),
            &Point3fi::from_value_and_error(p_obj, err),
        )
    }

    /// The outward object normal in rendering space, normalised, flipped by
    /// reverse orientation only (pbrt-v4's convention for sampled points).
    pub fn sample_normal(&self, n_obj: Vec3) -> Vec3 {
        let n = self.transform().apply_normal(n_obj).normalize();
        if self.reverse_orientation {
            -n
        } else {
            n
        }
    }

    /// The rendering-space surface interaction of an object-space hit at
    /// `pi` with parameters `uv`, position derivatives `dp = (∂p/∂u, ∂p/∂v)`
    /// and normal derivatives `dn`; `wo` is in rendering space.
    pub fn render_interaction(
        &self,
        pi: Point3fi,
        uv: Vec2,
        wo: Vec3,
        (dpdu, dpdv): (Vec3, Vec3),
        (dndu, dndv): (Vec3, Vec3),
        time: f32,
    ) -> SurfaceInteraction {
        let si = SurfaceInteraction::new(
            pi,
            uv,
            self.object_vector(wo),
            dpdu,
            dpdv,
            dndu,
            dndv,
            time,
            self.flip_normal(),
        );
        self.to_render(&si)
    }

    /// An area sample at the object-space point `p_obj` (error `err`) with
    /// outward object normal `n_obj`, parameters `uv` and density `pdf`.
    pub fn area_sample(
        &self,
        p_obj: Vec3,
        err: Vec3,
        n_obj: Vec3,
        uv: Vec2,
        pdf: f32,
    ) -> Option<ShapeSample> {
        let pi = self.render_point_fi(p_obj, err);
        let n = self.sample_normal(n_obj);
        Some(ShapeSample {
            intr: Interaction::on_surface(pi, n, 0.0, uv),
            pdf,
        })
    }

    pub fn bounds(&self, b: &Bounds3f) -> Bounds3f {
        transform_fi::bounds(self.transform(), b)
    }

    /// The rendering-space area of a surface with object-space area
    /// `area_obj`: closed form times s² for a similarity, else the
    /// integral over `[0,1]²` of `area_scale(normal(u, v))` times the
    /// object area (for quadrics whose object area element is constant in
    /// the chosen `(u, v)`; `nu × nv` midpoint cells).
    pub fn render_area(
        &self,
        area_obj: f32,
        nu: usize,
        nv: usize,
        normal: impl Fn(f32, f32) -> Vec3,
    ) -> f32 {
        if let Some(s) = self.similarity {
            return area_obj * s * s;
        }
        let mut sum = 0.0f64;
        for i in 0..nu {
            for j in 0..nv {
                let (u, v) = ((i as f32 + 0.5) / nu as f32, (j as f32 + 0.5) / nv as f32);
                sum += self.area_scale(normal(u, v)) as f64;
            }
        }
        (sum / (nu * nv) as f64 * area_obj as f64) as f32
    }
}

/// What sphere, cylinder and disk each supply (their object-space hit,
/// its interaction, their area sampling), and the shape queries that
/// follow from those the same way for all three.
pub trait Quadric {
    /// The nearest hit in `(0, t_max)` in object space (pbrt-v4
    /// `BasicIntersect`).
    fn basic_intersect(&self, r: &Ray, t_max: f32) -> Option<QuadricIntersection>;

    /// The rendering-space surface interaction for an object-space hit;
    /// `wo` in rendering space.
    fn interaction_from_intersection(
        &self,
        isect: &QuadricIntersection,
        wo: Vec3,
        time: f32,
    ) -> SurfaceInteraction;

    /// A point on the surface with its density per unit area.
    fn sample(&self, u: Vec2) -> Option<ShapeSample>;

    /// The area density [`Quadric::sample`] gives a point on the surface.
    fn pdf(&self, intr: &Interaction) -> f32;

    /// The first hit along `ray` with `0 < t < t_max`.
    fn intersect(&self, ray: &Ray, t_max: f32) -> Option<ShapeIntersection> {
        let isect = self.basic_intersect(ray, t_max)?;
        let intr = self.interaction_from_intersection(&isect, -ray.d, ray.time);
        Some(ShapeIntersection {
            intr,
            t_hit: isect.t_hit,
        })
    }

    /// Whether `ray` hits the shape with `0 < t < t_max`.
    fn intersect_p(&self, ray: &Ray, t_max: f32) -> bool {
        self.basic_intersect(ray, t_max).is_some()
    }

    /// An area sample converted to solid angle at `ctx`.
    fn sample_from_by_area(&self, ctx: &ShapeSampleContext, u: Vec2) -> Option<ShapeSample> {
        area_sample_to_solid_angle(self.sample(u), ctx)
    }

    /// The solid-angle density at `ctx` of [`Quadric::sample_from_by_area`].
    fn pdf_from_by_area(&self, ctx: &ShapeSampleContext, wi: Vec3) -> f32 {
        let isect = self.intersect(&ctx.spawn_ray(wi), f32::INFINITY);
        solid_angle_pdf_by_intersection(isect, ctx, wi, |si| self.pdf(&si.interaction()))
    }

    /// A point on the surface as seen from `ctx`, density per unit solid
    /// angle; by area unless the shape knows better.
    fn sample_from(&self, ctx: &ShapeSampleContext, u: Vec2) -> Option<ShapeSample> {
        self.sample_from_by_area(ctx, u)
    }

    /// The solid-angle density [`Quadric::sample_from`] gives `wi` at `ctx`.
    fn pdf_from(&self, ctx: &ShapeSampleContext, wi: Vec3) -> f32 {
        self.pdf_from_by_area(ctx, wi)
    }
}

/// The nearest unclipped root in `(0, t_max)` of `a t² + b t + c` with
/// discriminant `discrim`, in interval arithmetic so that the chosen root
/// is certainly positive (book §6.2.2). `hit` gives the object-space point
/// and azimuth at a root; `clipped` says whether it is cut away, in which
/// case the farther root is tried.
pub fn nearest_root(
    (a, b, c): (Interval, Interval, Interval),
    discrim: Interval,
    t_max: f32,
    hit: impl Fn(Interval) -> (Vec3, f32),
    clipped: impl Fn(Vec3, f32) -> bool,
) -> Option<QuadricIntersection> {
    if discrim.low < 0.0 {
        return None;
    }
    let root = discrim.sqrt();
    let q = if b.midpoint() < 0.0 {
        -0.5 * (b - root)
    } else {
        -0.5 * (b + root)
    };
    let (mut t0, mut t1) = (q / a, c / q);
    if t0.low > t1.low {
        std::mem::swap(&mut t0, &mut t1);
    }
    if t0.high > t_max || t1.low <= 0.0 {
        return None;
    }
    let mut t = t0;
    if t.low <= 0.0 {
        t = t1;
        if t.high > t_max {
            return None;
        }
    }
    let (mut p, mut phi) = hit(t);
    if clipped(p, phi) {
        if t == t1 || t1.high > t_max {
            return None;
        }
        t = t1;
        (p, phi) = hit(t);
        if clipped(p, phi) {
            return None;
        }
    }
    Some(QuadricIntersection {
        t_hit: t.midpoint(),
        p_obj: p,
        phi,
    })
}

/// `∂n/∂u` and `∂n/∂v` from the first and second partial derivatives of
/// the surface by the Weingarten equations (book §6.2.3).
pub fn weingarten(
    dpdu: Vec3,
    dpdv: Vec3,
    d2pduu: Vec3,
    d2pduv: Vec3,
    d2pdvv: Vec3,
) -> (Vec3, Vec3) {
    let (e1, f1, g1) = (dpdu.dot(dpdu), dpdu.dot(dpdv), dpdv.dot(dpdv));
    let n = dpdu.cross(dpdv).normalize();
    let (e2, f2, g2) = (n.dot(d2pduu), n.dot(d2pduv), n.dot(d2pdvv));
    let egf2 = difference_of_products(e1, g1, f1, f1);
    let inv = if egf2 == 0.0 { 0.0 } else { 1.0 / egf2 };
    let dndu = (f2 * f1 - e2 * g1) * inv * dpdu + (e2 * f1 - f2 * e1) * inv * dpdv;
    let dndv = (g2 * f1 - f2 * g1) * inv * dpdu + (f2 * f1 - g2 * e1) * inv * dpdv;
    (dndu, dndv)
}

/// `atan2(y, x)` in `[0, 2π)`.
#[inline]
pub fn phi_of(y: f32, x: f32) -> f32 {
    let phi = y.atan2(x);
    if phi < 0.0 {
        phi + 2.0 * std::f32::consts::PI
    } else {
        phi
    }
}

/// pbrt-v4's degrees-to-radians `phimax`, clamped to `[0°, 360°]`.
pub fn phi_max_radians(degrees: f32) -> f32 {
    crate::geometry::vecmath::clamp(degrees, 0.0, 360.0).to_radians()
}
