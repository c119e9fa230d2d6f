//! Ray-intersection accelerators (book chapter 7; pbrt-v4
//! `cpu/aggregates.{h,cpp}`; spec §3.6): the bounding volume hierarchy with
//! its four split methods, a 4-wide BVH collapsed from it, the kd-tree, and
//! instancing of shared hierarchies.
//!
//! # Design
//!
//! The accelerators know nothing about shapes. A tree is *built from
//! bounds only* (`&[Bounds3f]`, one box per primitive) and *traversed
//! against a [`PrimitiveSource`]*, a trait the caller implements for its
//! primitives: the box of primitive `i`, and the closest-hit and any-hit
//! tests of one primitive. Traversal is generic over the source, so every
//! call is monomorphised and inlined (no `dyn` on the hot path); the scene's
//! primitive enum, a triangle soup in a test, or a list of instances are all
//! just sources.
//!
//! A built tree refers to its primitives by their index in the slice it was
//! built from. The leaves store primitives in *leaf order*
//! ([`Bvh::prim_order`]); an owner that wants no indirection on the hot path
//! (pbrt-v4 reorders its primitive vector the same way) permutes its
//! primitives with [`permute`] and calls [`Bvh::set_identity_order`].
//!
//! | accelerator | `Accelerator` parameters (pbrt-v4 defaults) |
//! |---|---|
//! | `bvh` (default) | `integer maxnodeprims` 4 (at most 255), `string splitmethod` "sah" (`sah`, `hlbvh`, `middle`, `equal`; unknown → warning and `sah`) |
//! | `kdtree` | `integer intersectcost` 5, `integer traversalcost` 1, `float emptybonus` 0.5, `integer maxprims` 1, `integer maxdepth` -1 (→ round(8 + 1.3 log2 N)) |
//!
//! `bvh` is traversed as the 4-wide [`WideBvh`] collapsed from the binary
//! tree the split method builds (measured faster: `examples/ray_bench.rs`,
//! run by `scripts/bench`); [`BvhLayout::Binary`] keeps pbrt-v4's binary
//! traversal.
//!
//! The scene's primitives (pbrt-v4's geometric, transformed and animated
//! primitives) plug in as one `PrimitiveSource` over their enum; object
//! instances are an [`InstanceSource`] of prototypes that each hold an
//! accelerator over their own primitives.

pub mod bvh;
pub mod instance;
pub mod kdtree;
pub mod testing;
pub mod wide;

pub use bvh::{Bvh, BvhParams, LinearBvhNode, SplitMethod};
pub use instance::{Instance, InstanceSource};
pub use kdtree::{KdTree, KdTreeParams};
pub use wide::WideBvh;

use glam::Vec3;

use crate::geometry::bounds3::gamma;
use crate::geometry::{Bounds3f, Ray};
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{Result, SceneError};
use crate::util::error::{FileLoc, Reporter};

/// The primitives an accelerator is traversed against. `i` is the index of
/// the primitive in the bounds the tree was built from (or its leaf slot
/// after [`Bvh::set_identity_order`]).
pub trait PrimitiveSource: Sync {
    /// What a closest-hit query returns besides the distance.
    type Hit: Copy;

    /// The number of primitives.
    fn len(&self) -> usize;

    /// True when there are no primitives.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The box of primitive `i` (conservative).
    fn bounds(&self, i: usize) -> Bounds3f;

    /// The closest hit of `ray` with primitive `i` in `(0, t_max)`: its
    /// parametric distance and hit record.
    fn intersect(&self, i: usize, ray: &Ray, t_max: f32) -> Option<(f32, Self::Hit)>;

    /// Whether `ray` hits primitive `i` in `(0, t_max)` (shadow rays).
    fn intersect_p(&self, i: usize, ray: &Ray, t_max: f32) -> bool;
}

/// The boxes of all primitives of a source, in parallel.
pub fn source_bounds<S: PrimitiveSource>(source: &S) -> Vec<Bounds3f> {
    use rayon::prelude::*;
    (0..source.len()).into_par_iter().map(|i| source.bounds(i)).collect()
}

/// `items` in leaf order: element `k` of the result is `items[order[k]]`.
/// `order` must be a permutation of `0..items.len()` (as every tree's
/// [`Bvh::prim_order`] is).
pub fn permute<T: Clone>(items: &[T], order: &[u32]) -> Vec<T> {
    order.iter().map(|&i| items[i as usize].clone()).collect()
}

/// A ray prepared for box tests: reciprocal direction and its signs, as
/// pbrt-v4 computes once per traversal.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RayBoxQuery {
    pub o: Vec3,
    pub inv_dir: Vec3,
    /// 1 where the direction component is negative.
    pub neg: [usize; 3],
}

impl RayBoxQuery {
    #[inline(always)]
    pub fn new(ray: &Ray) -> RayBoxQuery {
        let inv_dir = Vec3::new(1.0 / ray.d.x, 1.0 / ray.d.y, 1.0 / ray.d.z);
        let neg = [
            (inv_dir.x < 0.0) as usize,
            (inv_dir.y < 0.0) as usize,
            (inv_dir.z < 0.0) as usize,
        ];
        RayBoxQuery { o: ray.o, inv_dir, neg }
    }
}

/// The far-distance scale of pbrt-v4's conservative slab test
/// (`1 + 2 gamma(3)`, book §6.8.2).
pub(crate) const SLAB_FAR_SCALE: f32 = 1.0 + 2.0 * gamma(3);

/// How a `bvh` is traversed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum BvhLayout {
    /// pbrt-v4's binary tree of 32-byte nodes, children ordered by the sign
    /// of the ray direction on the split axis.
    Binary,
    /// Four children per node, their boxes tested together, visited nearest
    /// first (the default: faster, see `examples/ray_bench.rs`).
    #[default]
    Wide,
}

/// A built accelerator over one list of primitives (pbrt-v4's aggregate
/// primitives `BVHAggregate` and `KdTreeAggregate`).
#[derive(Clone, Debug)]
pub enum Accelerator {
    Bvh(Bvh),
    Wide(WideBvh),
    KdTree(KdTree),
}

impl Accelerator {
    /// pbrt-v4 `CreateAccelerator`: the accelerator `name` (`bvh` or
    /// `kdtree`) over primitives with the given boxes, from its parameters.
    /// Warnings go to `reporter`; an unknown name and unused parameters are
    /// errors, as in pbrt-v4.
    pub fn create(
        name: &str,
        bounds: &[Bounds3f],
        params: &ParameterDictionary,
        layout: BvhLayout,
        loc: Option<&FileLoc>,
        reporter: &mut Reporter,
    ) -> Result<Accelerator> {
        let accel = match name {
            "bvh" => {
                let p = BvhParams::from_params(params, loc, reporter)?;
                let bvh = Bvh::build(bounds, &p);
                match layout {
                    BvhLayout::Binary => Accelerator::Bvh(bvh),
                    BvhLayout::Wide => Accelerator::Wide(WideBvh::from_bvh(&bvh)),
                }
            }
            "kdtree" => {
                let p = KdTreeParams::from_params(params, loc, reporter)?;
                Accelerator::KdTree(KdTree::build(bounds, &p))
            }
            _ => {
                return Err(SceneError::new(loc, format!("{}: accelerator type unknown.", name)))
            }
        };
        params.report_unused()?;
        Ok(accel)
    }

    /// The box around everything (empty when there are no primitives).
    pub fn bounds(&self) -> Bounds3f {
        match self {
            Accelerator::Bvh(a) => a.bounds(),
            Accelerator::Wide(a) => a.bounds(),
            Accelerator::KdTree(a) => a.bounds(),
        }
    }

    /// The leaf order of the primitives (see [`Bvh::prim_order`]); empty
    /// when it is the identity.
    pub fn prim_order(&self) -> &[u32] {
        match self {
            Accelerator::Bvh(a) => a.prim_order(),
            Accelerator::Wide(a) => a.prim_order(),
            Accelerator::KdTree(_) => &[],
        }
    }

    /// Drop the leaf order: the source is now indexed by leaf slot.
    pub fn set_identity_order(&mut self) {
        match self {
            Accelerator::Bvh(a) => a.set_identity_order(),
            Accelerator::Wide(a) => a.set_identity_order(),
            Accelerator::KdTree(_) => {}
        }
    }

    /// The closest hit in `(0, t_max)`: distance, primitive index, record.
    #[inline]
    pub fn intersect<S: PrimitiveSource>(&self, src: &S, ray: &Ray, t_max: f32) -> Option<(f32, u32, S::Hit)> {
        match self {
            Accelerator::Bvh(a) => a.intersect(src, ray, t_max),
            Accelerator::Wide(a) => a.intersect(src, ray, t_max),
            Accelerator::KdTree(a) => a.intersect(src, ray, t_max),
        }
    }

    /// Whether anything is hit in `(0, t_max)`.
    #[inline]
    pub fn intersect_p<S: PrimitiveSource>(&self, src: &S, ray: &Ray, t_max: f32) -> bool {
        match self {
            Accelerator::Bvh(a) => a.intersect_p(src, ray, t_max),
            Accelerator::Wide(a) => a.intersect_p(src, ray, t_max),
            Accelerator::KdTree(a) => a.intersect_p(src, ray, t_max),
        }
    }
}
