//! Object instancing (book §7.1.2; pbrt-v4 `TransformedPrimitive` over an
//! instance definition's BVH): many instances share one prototype
//! accelerator and its primitives, each placed by its own transform.
//!
//! [`InstanceSource`] is a [`PrimitiveSource`] whose primitives are the
//! instances, so the scene's top-level accelerator is built over the
//! instances' boxes and traversed against it like any other source. An
//! instance test takes the ray into the prototype's space (origin and
//! direction by the inverse transform, the direction not renormalised, so
//! parametric distances stay those of the scene ray) and traverses the
//! shared accelerator. pbrt-v4 does not nest instances, and neither does
//! this: a prototype's primitives are plain primitives.
//!
//! Animated instances (pbrt-v4 `AnimatedPrimitive`; spec §3.6: animated
//! shapes get their own hierarchy) are instances whose placement is an
//! [`AnimatedTransform`]: the box is the transform's motion bound of the
//! prototype's box, and a ray goes into the prototype's space by the
//! transform interpolated at the ray's `time`. The placement is a type
//! parameter ([`Placement`]), so a source of static instances is
//! monomorphised to exactly the static code; [`InstancePlacement`] mixes
//! both kinds in one source at the cost of one branch per instance test.

use super::{Accelerator, PrimitiveSource};
use crate::geometry::{Bounds3f, Ray};
use crate::util::transform::{AnimatedTransform, Transform};

/// How an instance is placed in render space.
pub trait Placement: Sync {
    /// The render-space box of a prototype box `b` over the whole shutter.
    fn world_bounds(&self, b: &Bounds3f) -> Bounds3f;

    /// The ray in the prototype's space (origin and direction by the
    /// inverse transform at `ray.time`; the direction is not renormalised).
    fn local_ray(&self, ray: &Ray) -> Ray;
}

impl Placement for Transform {
    #[inline]
    fn world_bounds(&self, b: &Bounds3f) -> Bounds3f {
        self.apply_bounds(b)
    }

    #[inline]
    fn local_ray(&self, ray: &Ray) -> Ray {
        Ray { o: self.apply_inverse_point(ray.o), d: self.apply_inverse_vector(ray.d), ..*ray }
    }
}

impl Placement for AnimatedTransform {
    fn world_bounds(&self, b: &Bounds3f) -> Bounds3f {
        self.motion_bounds(b)
    }

    #[inline]
    fn local_ray(&self, ray: &Ray) -> Ray {
        if self.is_animated() {
            self.interpolate(ray.time).local_ray(ray)
        } else {
            self.start_transform.local_ray(ray)
        }
    }
}

/// A static or animated placement, for sources that hold both (the
/// animated transform is boxed to keep static instances small).
#[derive(Clone, Debug, PartialEq)]
pub enum InstancePlacement {
    Static(Transform),
    Animated(Box<AnimatedTransform>),
}

impl Placement for InstancePlacement {
    fn world_bounds(&self, b: &Bounds3f) -> Bounds3f {
        match self {
            InstancePlacement::Static(t) => t.world_bounds(b),
            InstancePlacement::Animated(a) => a.world_bounds(b),
        }
    }

    #[inline]
    fn local_ray(&self, ray: &Ray) -> Ray {
        match self {
            InstancePlacement::Static(t) => t.local_ray(ray),
            InstancePlacement::Animated(a) => a.local_ray(ray),
        }
    }
}

/// A shared accelerator and the primitives it was built over.
#[derive(Clone, Debug)]
pub struct Prototype<S> {
    pub accel: Accelerator,
    pub source: S,
}

/// One placement of a prototype (static by default).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Instance<X = Transform> {
    /// Index into the prototypes.
    pub prototype: u32,
    pub render_from_instance: X,
}

/// What an instance hit returns: which instance, which of the prototype's
/// primitives, and that primitive's hit record (in the prototype's space).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InstanceHit<H> {
    pub instance: u32,
    pub prim: u32,
    pub hit: H,
}

/// Prototypes and their instances, as one primitive source.
#[derive(Clone, Debug)]
pub struct InstanceSource<S, X = Transform> {
    pub prototypes: Vec<Prototype<S>>,
    pub instances: Vec<Instance<X>>,
}

/// The box around a box's eight corners after `t` (pbrt-v4
/// `Transform::operator()(Bounds3f)`).
pub fn transform_bounds(t: &Transform, b: &Bounds3f) -> Bounds3f {
    t.apply_bounds(b)
}

impl<S: PrimitiveSource, X: Placement> PrimitiveSource for InstanceSource<S, X> {
    type Hit = InstanceHit<S::Hit>;

    fn len(&self) -> usize {
        self.instances.len()
    }

    fn bounds(&self, i: usize) -> Bounds3f {
        let inst = &self.instances[i];
        let proto = &self.prototypes[inst.prototype as usize];
        inst.render_from_instance.world_bounds(&proto.accel.bounds())
    }

    #[inline]
    fn intersect(&self, i: usize, ray: &Ray, t_max: f32) -> Option<(f32, Self::Hit)> {
        let inst = &self.instances[i];
        let proto = &self.prototypes[inst.prototype as usize];
        let r = inst.render_from_instance.local_ray(ray);
        proto
            .accel
            .intersect(&proto.source, &r, t_max)
            .map(|(t, prim, hit)| (t, InstanceHit { instance: i as u32, prim, hit }))
    }

    #[inline]
    fn intersect_p(&self, i: usize, ray: &Ray, t_max: f32) -> bool {
        let inst = &self.instances[i];
        let proto = &self.prototypes[inst.prototype as usize];
        proto.accel.intersect_p(&proto.source, &inst.render_from_instance.local_ray(ray), t_max)
    }
}
