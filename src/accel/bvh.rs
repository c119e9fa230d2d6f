//! The bounding volume hierarchy (book §7.3; pbrt-v4 `BVHAggregate`):
//! construction with the four split methods, the compact depth-first node
//! layout, and pbrt-v4's binary traversal.
//!
//! Construction follows pbrt-v4:
//! - a node over one primitive, or whose box has zero area, or whose
//!   primitive centroids coincide on the widest centroid axis, is a leaf;
//! - `sah`: 12 buckets along the widest centroid axis, the split after the
//!   bucket of least `1/2 + (n_below A_below + n_above A_above) / A`; a leaf
//!   when that is no less than the leaf cost `n` and `n <= maxnodeprims`;
//!   nodes of two primitives are split into one each;
//! - `middle`: at the midpoint of the centroid bounds, falling back to
//!   `equal` when that leaves one side empty;
//! - `equal`: at the median centroid;
//! - `hlbvh`: Morton codes (10 bits per axis) of the centroids, stably
//!   sorted; treelets of equal top 12 bits, each split bit by bit (a leaf
//!   under `maxnodeprims` primitives or when the bits run out); the
//!   treelets joined by a bucketed SAH with cost `1/8 + ...`.
//!
//! Deviations, all for determinism or robustness: leaves are laid out in
//! the order the build partitions the primitives, not in the order
//! parallel tasks finish (pbrt-v4's atomic counter), so the tree is the same
//! whatever the thread count; a leaf that would hold more than
//! [`MAX_LEAF_PRIMS`] primitives (pbrt-v4 allows 65535 when centroids
//! coincide) is halved instead, and below depth [`FORCE_EQUAL_DEPTH`] every
//! split is `equal`, which bounds the depth so a fixed traversal stack can
//! never overflow; the HLBVH upper SAH, where pbrt-v4 stops on coincident
//! treelet centroids, halves the treelet list.
//!
//! The build is parallel (rayon): large nodes reduce bounds and buckets in
//! parallel (min/max and integer counts, so exactly) and build their two
//! children with `rayon::join`, each into a node chunk of its own; the
//! chunks are joined once at the end in depth-first order.

use glam::Vec3;
use rayon::prelude::*;

use super::{PrimitiveSource, RayBoxQuery};
use crate::geometry::{Bounds3f, Ray};
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::Result;
use crate::util::error::{FileLoc, Reporter};

/// The largest leaf the build makes; bigger sets of coincident primitives
/// are split in halves.
pub const MAX_LEAF_PRIMS: usize = 255;

/// From this depth on every split is at the median, so a tree over fewer
/// than 2^32 primitives is at most `FORCE_EQUAL_DEPTH + 32` deep.
pub const FORCE_EQUAL_DEPTH: u32 = 48;

/// Entries of the traversal stack; no tree is deeper (see
/// [`FORCE_EQUAL_DEPTH`]).
pub(crate) const STACK_SIZE: usize = 128;

/// Nodes with at least this many primitives build their children in
/// parallel (the tree does not depend on it).
const PARALLEL_BUILD_MIN: usize = 32 * 1024;

/// Nodes with at least this many primitives reduce bounds and buckets in
/// parallel.
const PARALLEL_REDUCE_MIN: usize = 256 * 1024;

/// Buckets of the SAH split search (pbrt-v4).
const N_BUCKETS: usize = 12;

/// How interior nodes split their primitives (pbrt-v4 `SplitMethod`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum SplitMethod {
    #[default]
    Sah,
    Hlbvh,
    Middle,
    EqualCounts,
}

impl SplitMethod {
    /// The method of a `splitmethod` name, or `None` when unknown.
    pub fn from_name(name: &str) -> Option<SplitMethod> {
        match name {
            "sah" => Some(SplitMethod::Sah),
            "hlbvh" => Some(SplitMethod::Hlbvh),
            "middle" => Some(SplitMethod::Middle),
            "equal" => Some(SplitMethod::EqualCounts),
            _ => None,
        }
    }
}

/// Parameters of a BVH build (pbrt-v4 `BVHAggregate::Create`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BvhParams {
    /// `maxnodeprims`, clamped to [1, 255] as pbrt-v4 clamps it to 255.
    pub max_prims_in_node: usize,
    pub split_method: SplitMethod,
}

impl Default for BvhParams {
    fn default() -> BvhParams {
        BvhParams { max_prims_in_node: 4, split_method: SplitMethod::Sah }
    }
}

impl BvhParams {
    /// `splitmethod` (default `sah`; unknown → warning and `sah`) and
    /// `maxnodeprims` (default 4) from the `Accelerator` parameters.
    pub fn from_params(
        params: &ParameterDictionary,
        loc: Option<&FileLoc>,
        reporter: &mut Reporter,
    ) -> Result<BvhParams> {
        let name = params.get_one_string("splitmethod", "sah")?;
        let split_method = SplitMethod::from_name(&name).unwrap_or_else(|| {
            reporter.warning(loc, format!("BVH split method \"{}\" unknown.  Using \"sah\".", name));
            SplitMethod::Sah
        });
        let max = params.get_one_int("maxnodeprims", 4)?;
        Ok(BvhParams { max_prims_in_node: max.clamp(1, 255) as usize, split_method })
    }
}

/// One node of the flattened tree, 32 bytes as pbrt-v4's `LinearBVHNode`.
/// Nodes are in depth-first order: an interior node's first child follows
/// it, its second child is at `offset`.
#[repr(C, align(32))]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LinearBvhNode {
    pub min: [f32; 3],
    /// Leaf: the first primitive slot. Interior: the second child's index.
    pub offset: u32,
    pub max: [f32; 3],
    /// Primitives of a leaf; 0 for an interior node.
    pub count: u16,
    /// The split axis of an interior node.
    pub axis: u8,
    _pad: u8,
}

impl LinearBvhNode {
    fn new(b: &Bounds3f) -> LinearBvhNode {
        LinearBvhNode { min: b.min.to_array(), max: b.max.to_array(), ..Default::default() }
    }

    /// The node's box.
    #[inline(always)]
    pub fn bounds(&self) -> Bounds3f {
        Bounds3f { min: Vec3::from_array(self.min), max: Vec3::from_array(self.max) }
    }

    pub fn is_leaf(&self) -> bool {
        self.count > 0
    }
}

/// A bounding volume hierarchy over primitives given by their boxes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Bvh {
    nodes: Vec<LinearBvhNode>,
    /// Leaf slot → primitive index; empty once the owner has reordered.
    prim_order: Vec<u32>,
    n_prims: usize,
}

/// A primitive during the build: its box and index (28 bytes).
#[derive(Clone, Copy, Debug)]
struct BuildPrim {
    min: Vec3,
    index: u32,
    max: Vec3,
}

impl BuildPrim {
    #[inline(always)]
    fn centroid(&self) -> Vec3 {
        0.5 * self.min + 0.5 * self.max
    }

    #[inline(always)]
    fn bounds(&self) -> Bounds3f {
        Bounds3f { min: self.min, max: self.max }
    }
}

/// What the build of one node produces before flattening: a chunk of
/// flattened nodes (child offsets relative to the chunk), or an interior
/// node whose children were built in parallel.
enum Subtree {
    Flat(Vec<LinearBvhNode>),
    Node { bounds: Bounds3f, axis: u8, children: Box<[Subtree; 2]> },
}

impl Subtree {
    fn bounds(&self) -> Bounds3f {
        match self {
            Subtree::Flat(v) => v[0].bounds(),
            Subtree::Node { bounds, .. } => *bounds,
        }
    }

    fn node_count(&self) -> usize {
        match self {
            Subtree::Flat(v) => v.len(),
            Subtree::Node { children, .. } => 1 + children[0].node_count() + children[1].node_count(),
        }
    }

    /// Appends the subtree in depth-first order.
    fn flatten_into(self, out: &mut Vec<LinearBvhNode>) {
        match self {
            Subtree::Flat(v) => {
                let base = out.len() as u32;
                out.extend(v.into_iter().map(|mut n| {
                    if n.count == 0 {
                        n.offset += base;
                    }
                    n
                }));
            }
            Subtree::Node { bounds, axis, children } => {
                let me = out.len();
                let mut node = LinearBvhNode::new(&bounds);
                node.axis = axis;
                out.push(node);
                let [a, b] = *children;
                a.flatten_into(out);
                out[me].offset = out.len() as u32;
                b.flatten_into(out);
            }
        }
    }
}

/// How a node is to be built.
enum Decision {
    Leaf,
    /// Split after `mid` primitives (already partitioned) on `axis`.
    Split { axis: usize, mid: usize },
}

impl Bvh {
    /// Builds the tree over primitives with the given boxes. The result
    /// depends only on the boxes and parameters, never on the thread count.
    pub fn build(bounds: &[Bounds3f], params: &BvhParams) -> Bvh {
        let n_prims = bounds.len();
        if n_prims == 0 {
            return Bvh::default();
        }
        let mut prims: Vec<BuildPrim> = bounds
            .par_iter()
            .enumerate()
            .map(|(i, b)| BuildPrim { min: b.min, index: i as u32, max: b.max })
            .collect();
        let builder = Builder { max_prims: params.max_prims_in_node.clamp(1, 255), method: params.split_method };
        let tree = match params.split_method {
            SplitMethod::Hlbvh => builder.build_hlbvh(&mut prims),
            _ => builder.build_parallel(&mut prims, 0, 0),
        };
        let mut nodes = Vec::with_capacity(tree.node_count());
        tree.flatten_into(&mut nodes);
        let prim_order = prims.iter().map(|p| p.index).collect();
        Bvh { nodes, prim_order, n_prims }
    }

    /// [`Bvh::build`] over the boxes of a source's primitives.
    pub fn build_from<S: PrimitiveSource>(source: &S, params: &BvhParams) -> Bvh {
        Bvh::build(&super::source_bounds(source), params)
    }

    /// The flattened nodes, root first (empty for no primitives).
    pub fn nodes(&self) -> &[LinearBvhNode] {
        &self.nodes
    }

    /// Leaf slot → primitive index (empty after
    /// [`Bvh::set_identity_order`]).
    pub fn prim_order(&self) -> &[u32] {
        &self.prim_order
    }

    /// The owner has permuted its primitives into leaf order (see
    /// [`super::permute`]): the source is now indexed by leaf slot.
    pub fn set_identity_order(&mut self) {
        self.prim_order = Vec::new();
    }

    /// The number of primitives the tree was built over.
    pub fn prim_count(&self) -> usize {
        self.n_prims
    }

    /// The box around all primitives (empty for none).
    pub fn bounds(&self) -> Bounds3f {
        self.nodes.first().map_or(Bounds3f::EMPTY, |n| n.bounds())
    }

    /// The depth of the deepest leaf (the root is at depth 0).
    pub fn depth(&self) -> usize {
        let mut max = 0;
        let mut stack = vec![(0usize, 0usize)];
        while let Some((i, d)) = stack.pop() {
            let n = &self.nodes[i];
            max = max.max(d);
            if n.count == 0 {
                stack.push((i + 1, d + 1));
                stack.push((n.offset as usize, d + 1));
            }
        }
        if self.nodes.is_empty() {
            0
        } else {
            max
        }
    }

    #[inline(always)]
    pub(crate) fn prim_index(order: &[u32], slot: usize) -> usize {
        if order.is_empty() {
            slot
        } else {
            order[slot] as usize
        }
    }

    /// The closest hit in `(0, t_max)`: its distance, the primitive index
    /// and the source's hit record (pbrt-v4 `BVHAggregate::Intersect`:
    /// the near child by the sign of the direction on the split axis).
    pub fn intersect<S: PrimitiveSource>(&self, src: &S, ray: &Ray, mut t_max: f32) -> Option<(f32, u32, S::Hit)> {
        if self.nodes.is_empty() {
            return None;
        }
        let q = RayBoxQuery::new(ray);
        let mut best = None;
        let mut stack = [0u32; STACK_SIZE];
        let mut sp = 0;
        let mut cur = 0usize;
        loop {
            let node = &self.nodes[cur];
            if node.bounds().intersect_p_inv(q.o, t_max, q.inv_dir, q.neg) {
                if node.count > 0 {
                    let first = node.offset as usize;
                    for slot in first..first + node.count as usize {
                        let i = Bvh::prim_index(&self.prim_order, slot);
                        if let Some((t, h)) = src.intersect(i, ray, t_max) {
                            t_max = t;
                            best = Some((t, i as u32, h));
                        }
                    }
                } else {
                    let (near, far) = if q.neg[node.axis as usize] != 0 {
                        (node.offset as usize, cur + 1)
                    } else {
                        (cur + 1, node.offset as usize)
                    };
                    stack[sp] = far as u32;
                    sp += 1;
                    cur = near;
                    continue;
                }
            }
            if sp == 0 {
                break;
            }
            sp -= 1;
            cur = stack[sp] as usize;
        }
        best
    }

    /// Whether anything is hit in `(0, t_max)` (pbrt-v4
    /// `BVHAggregate::IntersectP`).
    pub fn intersect_p<S: PrimitiveSource>(&self, src: &S, ray: &Ray, t_max: f32) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        let q = RayBoxQuery::new(ray);
        let mut stack = [0u32; STACK_SIZE];
        let mut sp = 0;
        let mut cur = 0usize;
        loop {
            let node = &self.nodes[cur];
            if node.bounds().intersect_p_inv(q.o, t_max, q.inv_dir, q.neg) {
                if node.count > 0 {
                    let first = node.offset as usize;
                    for slot in first..first + node.count as usize {
                        if src.intersect_p(Bvh::prim_index(&self.prim_order, slot), ray, t_max) {
                            return true;
                        }
                    }
                } else {
                    let (near, far) = if q.neg[node.axis as usize] != 0 {
                        (node.offset as usize, cur + 1)
                    } else {
                        (cur + 1, node.offset as usize)
                    };
                    stack[sp] = far as u32;
                    sp += 1;
                    cur = near;
                    continue;
                }
            }
            if sp == 0 {
                return false;
            }
            sp -= 1;
            cur = stack[sp] as usize;
        }
    }
}

/// Componentwise minimum and maximum by plain comparisons (the build's
/// inner loops; boxes here hold no NaN that matters).
#[inline(always)]
fn vmin(a: Vec3, b: Vec3) -> Vec3 {
    Vec3::new(if b.x < a.x { b.x } else { a.x }, if b.y < a.y { b.y } else { a.y }, if b.z < a.z { b.z } else { a.z })
}

#[inline(always)]
fn vmax(a: Vec3, b: Vec3) -> Vec3 {
    Vec3::new(if b.x > a.x { b.x } else { a.x }, if b.y > a.y { b.y } else { a.y }, if b.z > a.z { b.z } else { a.z })
}

#[inline(always)]
fn grow(b: &mut Bounds3f, min: Vec3, max: Vec3) {
    b.min = vmin(b.min, min);
    b.max = vmax(b.max, max);
}

/// The box around the primitives and the box around their centroids.
fn prim_and_centroid_bounds(prims: &[BuildPrim]) -> (Bounds3f, Bounds3f) {
    let serial = |ps: &[BuildPrim]| {
        let (mut b, mut c) = (Bounds3f::EMPTY, Bounds3f::EMPTY);
        for p in ps {
            grow(&mut b, p.min, p.max);
            let cp = p.centroid();
            grow(&mut c, cp, cp);
        }
        (b, c)
    };
    if prims.len() >= PARALLEL_REDUCE_MIN {
        let empty = (Bounds3f::EMPTY, Bounds3f::EMPTY);
        prims.par_chunks(16 * 1024).map(serial).reduce(|| empty, |a, b| (a.0.union(&b.0), a.1.union(&b.1)))
    } else {
        serial(prims)
    }
}

/// The bucket of a centroid coordinate, as pbrt-v4 computes it from the
/// centroid bounds' `Offset` (a NaN offset falls in bucket 0).
#[inline(always)]
fn bucket_of(c: f32, lo: f32, hi: f32) -> usize {
    let b = (N_BUCKETS as f32 * ((c - lo) / (hi - lo))) as usize;
    b.min(N_BUCKETS - 1)
}

/// Counts and boxes of the SAH buckets.
#[derive(Clone, Copy)]
struct Buckets {
    count: [u32; N_BUCKETS],
    bounds: [Bounds3f; N_BUCKETS],
}

impl Buckets {
    const EMPTY: Buckets = Buckets { count: [0; N_BUCKETS], bounds: [Bounds3f::EMPTY; N_BUCKETS] };

    #[inline(always)]
    fn add(&mut self, b: usize, min: Vec3, max: Vec3) {
        self.count[b] += 1;
        grow(&mut self.bounds[b], min, max);
    }

    fn merge(mut self, o: &Buckets) -> Buckets {
        for i in 0..N_BUCKETS {
            self.count[i] += o.count[i];
            self.bounds[i] = self.bounds[i].union(&o.bounds[i]);
        }
        self
    }

    /// `n_below A_below + n_above A_above` for the split after each bucket
    /// (pbrt-v4's forward and backward scans).
    fn split_costs(&self) -> [f32; N_BUCKETS - 1] {
        let mut costs = [0.0f32; N_BUCKETS - 1];
        let (mut n, mut b) = (0u32, Bounds3f::EMPTY);
        for ((cost, bounds), count) in costs.iter_mut().zip(&self.bounds).zip(&self.count) {
            b = b.union(bounds);
            n += count;
            *cost += n as f32 * b.surface_area();
        }
        let (mut n, mut b) = (0u32, Bounds3f::EMPTY);
        for i in (1..N_BUCKETS).rev() {
            b = b.union(&self.bounds[i]);
            n += self.count[i];
            costs[i - 1] += n as f32 * b.surface_area();
        }
        costs
    }
}

/// The index and value of the least cost (the first of equal ones).
fn argmin(costs: &[f32]) -> (usize, f32) {
    let mut best = (0, f32::INFINITY);
    for (i, &c) in costs.iter().enumerate() {
        if c < best.1 {
            best = (i, c);
        }
    }
    best
}

/// In-place partition: the elements for which `pred` holds first; returns
/// their count.
fn partition<T, F: Fn(&T) -> bool>(v: &mut [T], pred: F) -> usize {
    let mut first = 0;
    for i in 0..v.len() {
        if pred(&v[i]) {
            v.swap(first, i);
            first += 1;
        }
    }
    first
}

struct Builder {
    max_prims: usize,
    method: SplitMethod,
}

impl Builder {
    /// A leaf, or a split with `prims` partitioned around it.
    fn decide(&self, prims: &mut [BuildPrim], depth: u32) -> (Bounds3f, Decision) {
        let n = prims.len();
        let (bounds, cb) = prim_and_centroid_bounds(prims);
        let dim = cb.max_dimension();
        // Halves a set pbrt-v4 would keep as one leaf when it is too big.
        let leaf_or_halve = || if n > MAX_LEAF_PRIMS { Decision::Split { axis: dim, mid: n / 2 } } else { Decision::Leaf };
        // Negated so that a NaN area or extent also makes a leaf.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        if n == 1 || !(bounds.surface_area() > 0.0) || !(cb.max[dim] > cb.min[dim]) {
            return (bounds, leaf_or_halve());
        }
        if depth >= FORCE_EQUAL_DEPTH {
            return (bounds, equal_split(prims, dim));
        }
        let d = match self.method {
            SplitMethod::Middle => {
                let pmid = (cb.min[dim] + cb.max[dim]) / 2.0;
                let mid = partition(prims, |p| p.centroid()[dim] < pmid);
                split_or_median(prims, dim, mid)
            }
            SplitMethod::EqualCounts => equal_split(prims, dim),
            SplitMethod::Sah | SplitMethod::Hlbvh => {
                if n <= 2 {
                    equal_split(prims, dim)
                } else {
                    self.sah_split(prims, &bounds, &cb, dim)
                }
            }
        };
        (bounds, d)
    }

    /// pbrt-v4's bucketed SAH decision for a node of more than 2 primitives.
    fn sah_split(&self, prims: &mut [BuildPrim], bounds: &Bounds3f, cb: &Bounds3f, dim: usize) -> Decision {
        let (lo, hi) = (cb.min[dim], cb.max[dim]);
        let bin = |ps: &[BuildPrim]| {
            let mut acc = Buckets::EMPTY;
            for p in ps {
                acc.add(bucket_of(p.centroid()[dim], lo, hi), p.min, p.max);
            }
            acc
        };
        let buckets = if prims.len() >= PARALLEL_REDUCE_MIN {
            prims.par_chunks(16 * 1024).map(bin).reduce(|| Buckets::EMPTY, |a, b| a.merge(&b))
        } else {
            bin(prims)
        };
        let (split, cost) = argmin(&buckets.split_costs());
        let cost = 0.5 + cost / bounds.surface_area();
        let leaf_cost = prims.len() as f32;
        if prims.len() > self.max_prims || cost < leaf_cost {
            let mid = partition(prims, |p| bucket_of(p.centroid()[dim], lo, hi) <= split);
            split_or_median(prims, dim, mid)
        } else {
            Decision::Leaf
        }
    }

    /// Builds the subtree over `prims`, whose first slot is `first`, into
    /// `out`; returns the index of its root in `out`.
    fn build_serial(&self, prims: &mut [BuildPrim], first: u32, depth: u32, out: &mut Vec<LinearBvhNode>) -> usize {
        let (bounds, d) = self.decide(prims, depth);
        let me = out.len();
        out.push(LinearBvhNode::new(&bounds));
        match d {
            Decision::Leaf => {
                out[me].offset = first;
                out[me].count = prims.len() as u16;
            }
            Decision::Split { axis, mid } => {
                let (a, b) = prims.split_at_mut(mid);
                self.build_serial(a, first, depth + 1, out);
                let second = self.build_serial(b, first + mid as u32, depth + 1, out);
                out[me].offset = second as u32;
                out[me].axis = axis as u8;
            }
        }
        me
    }

    /// Builds large subtrees' children in parallel.
    fn build_parallel(&self, prims: &mut [BuildPrim], first: u32, depth: u32) -> Subtree {
        if prims.len() < PARALLEL_BUILD_MIN {
            let mut out = Vec::with_capacity(2 * prims.len() / self.max_prims.min(2) + 1);
            self.build_serial(prims, first, depth, &mut out);
            return Subtree::Flat(out);
        }
        let (bounds, d) = self.decide(prims, depth);
        match d {
            Decision::Leaf => {
                let mut leaf = LinearBvhNode::new(&bounds);
                leaf.offset = first;
                leaf.count = prims.len() as u16;
                Subtree::Flat(vec![leaf])
            }
            Decision::Split { axis, mid } => {
                let (a, b) = prims.split_at_mut(mid);
                let (ta, tb) = rayon::join(
                    || self.build_parallel(a, first, depth + 1),
                    || self.build_parallel(b, first + mid as u32, depth + 1),
                );
                Subtree::Node { bounds, axis: axis as u8, children: Box::new([ta, tb]) }
            }
        }
    }

    /// HLBVH (book §7.3.3): Morton-ordered treelets joined by an upper SAH.
    fn build_hlbvh(&self, prims: &mut [BuildPrim]) -> Subtree {
        let (_, cb) = prim_and_centroid_bounds(prims);
        let mut coded: Vec<(u32, BuildPrim)> = prims
            .par_iter()
            .map(|p| {
                let o = cb.offset(p.centroid()) * 1024.0;
                (encode_morton3(o.x as u32, o.y as u32, o.z as u32), *p)
            })
            .collect();
        // Stable, as pbrt-v4's radix sort.
        coded.par_sort_by_key(|&(code, _)| code);
        let codes: Vec<u32> = coded.iter().map(|c| c.0).collect();
        for (dst, (_, p)) in prims.iter_mut().zip(&coded) {
            *dst = *p;
        }
        drop(coded);
        // Treelets: runs of equal top 12 bits (bits 18..29).
        const TREELET_MASK: u32 = 0b0011_1111_1111_1100_0000_0000_0000_0000;
        let mut starts = vec![0usize];
        for i in 1..codes.len() {
            if codes[i] & TREELET_MASK != codes[i - 1] & TREELET_MASK {
                starts.push(i);
            }
        }
        starts.push(codes.len());
        let ranges: Vec<(usize, usize)> = starts.windows(2).map(|w| (w[0], w[1])).collect();
        let prims_ro: &[BuildPrim] = prims;
        let treelets: Vec<Subtree> = ranges
            .par_iter()
            .map(|&(s, e)| {
                let mut out = Vec::with_capacity(2 * (e - s));
                self.emit_lbvh(&prims_ro[s..e], &codes[s..e], s as u32, 17, 0, &mut out);
                Subtree::Flat(out)
            })
            .collect();
        let bounds: Vec<Bounds3f> = treelets.iter().map(|t| t.bounds()).collect();
        let mut slots: Vec<Option<Subtree>> = treelets.into_iter().map(Some).collect();
        let mut ids: Vec<usize> = (0..slots.len()).collect();
        self.upper_sah(&mut ids, &bounds, &mut slots, 0)
    }

    /// One treelet, split on Morton bit `bit` and below; `first` is the
    /// slot of `prims[0]`.
    fn emit_lbvh(&self, prims: &[BuildPrim], codes: &[u32], first: u32, bit: i32, depth: u32, out: &mut Vec<LinearBvhNode>) -> usize {
        let n = prims.len();
        let me = out.len();
        if bit < 0 || n < self.max_prims {
            if n > MAX_LEAF_PRIMS {
                return self.halve_lbvh(prims, codes, first, bit, depth, out);
            }
            let b = prims.iter().fold(Bounds3f::EMPTY, |b, p| b.union(&p.bounds()));
            let mut leaf = LinearBvhNode::new(&b);
            leaf.offset = first;
            leaf.count = n as u16;
            out.push(leaf);
            return me;
        }
        let mask = 1u32 << bit;
        if codes[0] & mask == codes[n - 1] & mask {
            return self.emit_lbvh(prims, codes, first, bit - 1, depth, out);
        }
        // Codes are sorted and share the bits above `bit`: zeros come first.
        let mid = codes.partition_point(|&c| c & mask == 0);
        out.push(LinearBvhNode::default());
        self.emit_lbvh(&prims[..mid], &codes[..mid], first, bit - 1, depth + 1, out);
        let second = self.emit_lbvh(&prims[mid..], &codes[mid..], first + mid as u32, bit - 1, depth + 1, out);
        self.finish_interior(out, me, second, (bit % 3) as u8);
        me
    }

    /// Splits an over-full LBVH leaf in halves (see [`MAX_LEAF_PRIMS`]).
    fn halve_lbvh(&self, prims: &[BuildPrim], codes: &[u32], first: u32, bit: i32, depth: u32, out: &mut Vec<LinearBvhNode>) -> usize {
        let me = out.len();
        let mid = prims.len() / 2;
        out.push(LinearBvhNode::default());
        self.emit_lbvh(&prims[..mid], &codes[..mid], first, bit, depth + 1, out);
        let second = self.emit_lbvh(&prims[mid..], &codes[mid..], first + mid as u32, bit, depth + 1, out);
        self.finish_interior(out, me, second, 0);
        me
    }

    /// Sets interior node `me` (children at `me + 1` and `second`).
    fn finish_interior(&self, out: &mut [LinearBvhNode], me: usize, second: usize, axis: u8) {
        let b = out[me + 1].bounds().union(&out[second].bounds());
        let mut node = LinearBvhNode::new(&b);
        node.offset = second as u32;
        node.axis = axis;
        out[me] = node;
    }

    /// pbrt-v4's `buildUpperSAH` over the treelets `ids` (their boxes in
    /// `bounds`), always splitting, with cost `1/8 + ...`.
    fn upper_sah(&self, ids: &mut [usize], bounds: &[Bounds3f], slots: &mut [Option<Subtree>], depth: u32) -> Subtree {
        if ids.len() == 1 {
            return slots[ids[0]].take().expect("each treelet is used once");
        }
        let total = ids.iter().fold(Bounds3f::EMPTY, |b, &i| b.union(&bounds[i]));
        let cb = ids.iter().fold(Bounds3f::EMPTY, |b, &i| b.union_point(bounds[i].centroid()));
        let dim = cb.max_dimension();
        let (lo, hi) = (cb.min[dim], cb.max[dim]);
        // Negated so that a NaN extent also halves by count.
        #[allow(clippy::neg_cmp_op_on_partial_ord)]
        let mid = if !(hi > lo) || depth >= FORCE_EQUAL_DEPTH {
            ids.len() / 2
        } else {
            let mut buckets = Buckets::EMPTY;
            for &i in ids.iter() {
                buckets.add(bucket_of(bounds[i].centroid()[dim], lo, hi), bounds[i].min, bounds[i].max);
            }
            let costs = buckets.split_costs().map(|c| 0.125 + c / total.surface_area());
            let (split, _) = argmin(&costs);
            let mid = partition(ids, |&i| bucket_of(bounds[i].centroid()[dim], lo, hi) <= split);
            // Only non-finite boxes can leave one side empty.
            if mid == 0 || mid == ids.len() {
                ids.len() / 2
            } else {
                mid
            }
        };
        let (a, b) = ids.split_at_mut(mid);
        let ta = self.upper_sah(a, bounds, slots, depth + 1);
        let tb = self.upper_sah(b, bounds, slots, depth + 1);
        let bounds = ta.bounds().union(&tb.bounds());
        Subtree::Node { bounds, axis: dim as u8, children: Box::new([ta, tb]) }
    }
}

/// The split after `mid` partitioned primitives, or the median split when
/// the partition left one side empty (pbrt-v4's `middle` fallback; for
/// `sah` only non-finite boxes can do that).
fn split_or_median(prims: &mut [BuildPrim], dim: usize, mid: usize) -> Decision {
    if mid == 0 || mid == prims.len() {
        equal_split(prims, dim)
    } else {
        Decision::Split { axis: dim, mid }
    }
}

/// The median split on `dim` (pbrt-v4's `nth_element`).
fn equal_split(prims: &mut [BuildPrim], dim: usize) -> Decision {
    let mid = prims.len() / 2;
    prims.select_nth_unstable_by(mid, |a, b| a.centroid()[dim].total_cmp(&b.centroid()[dim]));
    Decision::Split { axis: dim, mid }
}

/// Spreads the low 10 bits of `x` to every third bit (1024 counts as 1023,
/// as pbrt-v4's `LeftShift3`).
fn left_shift3(x: u32) -> u32 {
    let mut x = x.min(1023);
    x = (x | (x << 16)) & 0x0300_00ff;
    x = (x | (x << 8)) & 0x0300_f00f;
    x = (x | (x << 4)) & 0x030c_30c3;
    x = (x | (x << 2)) & 0x0924_9249;
    x
}

/// The 30-bit Morton code of (x, y, z), x in the lowest bit of each triple.
pub fn encode_morton3(x: u32, y: u32, z: u32) -> u32 {
    (left_shift3(z) << 2) | (left_shift3(y) << 1) | left_shift3(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn morton_interleaves() {
        assert_eq!(encode_morton3(1, 0, 0), 0b001);
        assert_eq!(encode_morton3(0, 1, 0), 0b010);
        assert_eq!(encode_morton3(0, 0, 1), 0b100);
        assert_eq!(encode_morton3(0b11, 0, 0), 0b001001);
        assert_eq!(encode_morton3(1023, 1023, 1023), (1 << 30) - 1);
        assert_eq!(encode_morton3(1024, 0, 0), encode_morton3(1023, 0, 0));
    }

    #[test]
    fn node_is_32_bytes() {
        assert_eq!(std::mem::size_of::<LinearBvhNode>(), 32);
    }
}
