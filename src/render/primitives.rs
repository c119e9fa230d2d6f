//! The scene's primitives and its aggregate (pbrt-v4 `primitive.{h,cpp}`:
//! `GeometricPrimitive`, `SimplePrimitive`, `TransformedPrimitive`,
//! `AnimatedPrimitive`; the top-level `Aggregate`).
//!
//! A [`Primitive`] is a shape with the index of its shared attributes
//! (material, medium interface, alpha texture) and of its area light.
//! [`Primitives`] is the accelerator's [`PrimitiveSource`]. Traversal keeps
//! only a small [`PrimHit`] per candidate: a triangle's barycentrics, or for
//! other shapes the `t_max` the winning test ran with. The full
//! `SurfaceInteraction` is computed once, for the closest hit, by repeating
//! that test exactly (pbrt-v4 computes it for every closer candidate).
//!
//! Alpha follows pbrt-v4: a hit whose alpha is below 1 is ignored when a
//! hash of the ray exceeds it, and the ray continues past it through the
//! same primitive.
//!
//! Object instances and animated shapes are instances (`accel::instance`)
//! of prototypes that are themselves [`Primitives`]; the aggregate holds
//! the plain primitives and the instances under two accelerators and
//! returns the nearer hit.

use std::sync::Arc;

use crate::accel::instance::{InstancePlacement, Placement};
use crate::accel::{Accelerator, InstanceSource, PrimitiveSource};
use crate::geometry::interaction::SurfaceInteraction;
use crate::geometry::{Bounds3f, MediumInterface, Ray};
use crate::shapes::triangle::{intersect_triangle, TriangleIntersection};
use crate::shapes::{alpha_ignores_hit, Shape, ShapeIntersection};
use crate::textures::{FloatTexture, TextureEvalContext};

/// What primitives made from one `Shape` directive share.
#[derive(Clone, Debug, Default)]
pub struct PrimAttributes {
    /// Index into the scene's materials; `None` for `interface`.
    pub material: Option<u32>,
    /// Set only when the shape separates two different media.
    pub medium_interface: Option<MediumInterface>,
    pub alpha: Option<Arc<FloatTexture>>,
}

/// No area light.
pub const NO_LIGHT: u32 = u32::MAX;

/// One shape of the scene.
#[derive(Clone, Debug)]
pub struct Primitive {
    pub shape: Shape,
    /// Index into [`Primitives::attributes`].
    pub attr: u32,
    /// Index into the scene's lights, or [`NO_LIGHT`].
    pub area_light: u32,
}

/// The small record traversal keeps for a candidate hit.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PrimHit {
    /// Barycentrics of a triangle hit.
    pub b: [f32; 3],
    /// For other shapes: the `t_max` of the test that found the hit.
    pub t_max: f32,
}

/// A list of primitives with their shared attributes.
#[derive(Clone, Debug, Default)]
pub struct Primitives {
    pub prims: Vec<Primitive>,
    pub attributes: Vec<PrimAttributes>,
}

impl Primitives {
    fn alpha(&self, p: &Primitive) -> Option<&FloatTexture> {
        self.attributes[p.attr as usize].alpha.as_deref()
    }

    /// pbrt-v4's stochastic alpha test at a hit of `ray`.
    fn alpha_rejects(alpha: &FloatTexture, si: &SurfaceInteraction, ray: &Ray) -> bool {
        let a = alpha.evaluate(&TextureEvalContext::from_si(si));
        alpha_ignores_hit(a, ray.o, ray.d)
    }

    /// The full closest hit of primitive `i` in `(0, t_max)`, alpha
    /// included (continuing past rejected hits as pbrt-v4 does).
    fn intersect_full(&self, i: usize, ray: &Ray, t_max: f32) -> Option<ShapeIntersection> {
        let p = &self.prims[i];
        let alpha = self.alpha(p);
        let mut r = *ray;
        let mut t_max = t_max;
        let mut t_offset = 0.0;
        // A closed shape can be hit at most a few times along one ray.
        for _ in 0..16 {
            let mut si = p.shape.intersect(&r, t_max)?;
            match alpha {
                Some(a) if Self::alpha_rejects(a, &si.intr, &r) => {
                    let next = si.intr.spawn_ray(r.d);
                    t_max -= si.t_hit;
                    t_offset += si.t_hit;
                    r = Ray { time: r.time, medium: r.medium, ..next };
                    if t_max <= 0.0 {
                        return None;
                    }
                }
                _ => {
                    si.t_hit += t_offset;
                    return Some(si);
                }
            }
        }
        None
    }

    fn triangle_hit(tri: &crate::shapes::Triangle, ray: &Ray, t_max: f32) -> Option<TriangleIntersection> {
        let [p0, p1, p2] = tri.vertices();
        intersect_triangle(ray, t_max, p0, p1, p2)
    }

    /// The surface interaction for a hit found by traversal, with the
    /// primitive's material, area light and media set.
    pub fn interaction(&self, i: usize, ray: &Ray, t: f32, hit: &PrimHit) -> Option<SurfaceInteraction> {
        let p = &self.prims[i];
        let mut si = match &p.shape {
            Shape::Triangle(tri) => {
                let ti = TriangleIntersection { b0: hit.b[0], b1: hit.b[1], b2: hit.b[2], t };
                tri.interaction_from_intersection(&ti, ray.time, -ray.d)
            }
            _ => self.intersect_full(i, ray, hit.t_max)?.intr,
        };
        let attr = &self.attributes[p.attr as usize];
        si.material = attr.material;
        si.area_light = (p.area_light != NO_LIGHT).then_some(p.area_light);
        si.set_medium_properties(attr.medium_interface.as_ref(), ray.medium);
        Some(si)
    }
}

impl PrimitiveSource for Primitives {
    type Hit = PrimHit;

    fn len(&self) -> usize {
        self.prims.len()
    }

    fn bounds(&self, i: usize) -> Bounds3f {
        self.prims[i].shape.bounds()
    }

    #[inline]
    fn intersect(&self, i: usize, ray: &Ray, t_max: f32) -> Option<(f32, PrimHit)> {
        let p = &self.prims[i];
        if let Shape::Triangle(tri) = &p.shape {
            let ti = Self::triangle_hit(tri, ray, t_max)?;
            if let Some(a) = self.alpha(p) {
                let si = tri.interaction_from_intersection(&ti, ray.time, -ray.d);
                if Self::alpha_rejects(a, &si, ray) {
                    return None;
                }
            }
            return Some((ti.t, PrimHit { b: [ti.b0, ti.b1, ti.b2], t_max }));
        }
        let si = self.intersect_full(i, ray, t_max)?;
        Some((si.t_hit, PrimHit { b: [0.0; 3], t_max }))
    }

    #[inline]
    fn intersect_p(&self, i: usize, ray: &Ray, t_max: f32) -> bool {
        let p = &self.prims[i];
        if self.alpha(p).is_some() {
            return self.intersect(i, ray, t_max).is_some();
        }
        p.shape.intersect_p(ray, t_max)
    }
}

/// A surface hit: the interaction (material, light and media set) and the
/// ray parameter.
#[derive(Clone, Copy, Debug)]
pub struct SceneIntersection {
    pub si: SurfaceInteraction,
    pub t_hit: f32,
}

/// Everything rays are traced against.
#[derive(Clone, Debug)]
pub struct Aggregate {
    pub prims: Primitives,
    pub accel: Option<Accelerator>,
    pub instances: InstanceSource<Primitives, InstancePlacement>,
    pub instance_accel: Option<Accelerator>,
}

impl Aggregate {
    /// The box around everything.
    pub fn bounds(&self) -> Bounds3f {
        let a = self.accel.as_ref().map(|a| a.bounds()).unwrap_or_default();
        let b = self.instance_accel.as_ref().map(|a| a.bounds()).unwrap_or_default();
        a.union(&b)
    }

    /// The closest hit in `(0, t_max)`.
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<SceneIntersection> {
        let mut t_max = t_max;
        let mut best = None;
        if let Some(a) = &self.accel {
            if let Some((t, i, hit)) = a.intersect(&self.prims, ray, t_max) {
                t_max = t;
                best = Some((t, Err((i, hit))));
            }
        }
        if let Some(a) = &self.instance_accel {
            if let Some((t, _, ih)) = a.intersect(&self.instances, ray, t_max) {
                best = Some((t, Ok(ih)));
            }
        }
        let (t, which) = best?;
        let si = match which {
            Err((i, hit)) => self.prims.interaction(i as usize, ray, t, &hit)?,
            Ok(ih) => {
                let inst = &self.instances.instances[ih.instance as usize];
                let proto = &self.instances.prototypes[inst.prototype as usize];
                let local = inst.render_from_instance.local_ray(ray);
                let si = proto.source.interaction(ih.prim as usize, &local, t, &ih.hit)?;
                let xf = match &inst.render_from_instance {
                    InstancePlacement::Static(x) => *x,
                    InstancePlacement::Animated(a) => a.interpolate(ray.time),
                };
                // The prototype's primitive set material, light and media;
                // `transformed` keeps them.
                si.transformed(&xf)
            }
        };
        Some(SceneIntersection { si, t_hit: t })
    }

    /// Whether anything is hit in `(0, t_max)`.
    pub fn intersect_p(&self, ray: &Ray, t_max: f32) -> bool {
        self.accel.as_ref().is_some_and(|a| a.intersect_p(&self.prims, ray, t_max))
            || self.instance_accel.as_ref().is_some_and(|a| a.intersect_p(&self.instances, ray, t_max))
    }
}
