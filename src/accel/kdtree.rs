//! The kd-tree (book, 3rd edition §4.4; pbrt-v4 `KdTreeAggregate`):
//! SAH splits chosen among the primitives' box edges, 8-byte nodes, and
//! front-to-back traversal with a stack of far children.
//!
//! Construction follows pbrt-v4: a node with at most `maxprims` primitives,
//! or at the depth limit, is a leaf; otherwise the edges of the primitives'
//! boxes on the node's widest axis are sorted (starts before ends at equal
//! positions) and every edge strictly inside the node is a candidate split
//! of cost `traversalcost + intersectcost (1 - eb) (p_below n_below +
//! p_above n_above)`, `eb` = `emptybonus` when one side is empty; when no
//! edge is inside, the other two axes are tried. A node becomes a leaf when
//! no split exists, when the best cost exceeds four times the leaf cost
//! (`intersectcost n`) with fewer than 16 primitives, or at the third split
//! worse than its leaf. Primitives straddling the split go to both sides.
//!
//! Deviation: `maxdepth` is clamped to 64 (with a warning), the size of the
//! traversal stack (pbrt-v4's is 64 too, unchecked).

use super::{PrimitiveSource, RayBoxQuery};
use crate::geometry::{Bounds3f, Ray};
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::Result;
use crate::util::error::{FileLoc, Reporter};

/// The deepest tree built (and the traversal stack's size).
pub const MAX_DEPTH: i32 = 64;

/// Parameters of a kd-tree build (pbrt-v4 `KdTreeAggregate::Create`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KdTreeParams {
    pub intersect_cost: i32,
    pub traversal_cost: i32,
    pub empty_bonus: f32,
    pub max_prims: i32,
    /// At most 0: round(8 + 1.3 log2 N).
    pub max_depth: i32,
}

impl Default for KdTreeParams {
    fn default() -> KdTreeParams {
        KdTreeParams { intersect_cost: 5, traversal_cost: 1, empty_bonus: 0.5, max_prims: 1, max_depth: -1 }
    }
}

impl KdTreeParams {
    /// The kd-tree parameters from the `Accelerator` parameters.
    pub fn from_params(
        params: &ParameterDictionary,
        loc: Option<&FileLoc>,
        reporter: &mut Reporter,
    ) -> Result<KdTreeParams> {
        let d = KdTreeParams::default();
        let max_depth = params.get_one_int("maxdepth", d.max_depth)?;
        if max_depth > MAX_DEPTH {
            reporter.warning(loc, format!("kd-tree \"maxdepth\" {} is more than {}; using {}.", max_depth, MAX_DEPTH, MAX_DEPTH));
        }
        Ok(KdTreeParams {
            intersect_cost: params.get_one_int("intersectcost", d.intersect_cost)?,
            traversal_cost: params.get_one_int("traversalcost", d.traversal_cost)?,
            empty_bonus: params.get_one_float("emptybonus", d.empty_bonus)?,
            max_prims: params.get_one_int("maxprims", d.max_prims)?,
            max_depth,
        })
    }

    /// The depth limit for `n` primitives.
    pub fn depth_limit(&self, n: usize) -> i32 {
        let d = if self.max_depth <= 0 {
            let log2 = if n == 0 { 0 } else { n.ilog2() };
            (8.0 + 1.3 * log2 as f32).round() as i32
        } else {
            self.max_depth
        };
        d.min(MAX_DEPTH)
    }
}

/// One 8-byte node. Interior: `data` is the split position's bits, `flags`
/// the axis (0..2) and, above bit 2, the above child's index (the below
/// child follows the node). Leaf: `flags` is 3 and the primitive count
/// above bit 2; `data` the one primitive or the offset of the leaf's list
/// in the index array.
#[repr(C, align(8))]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct KdNode {
    data: u32,
    flags: u32,
}

impl KdNode {
    fn leaf(prims: &[u32], indices: &mut Vec<u32>) -> KdNode {
        let data = match prims.len() {
            0 => 0,
            1 => prims[0],
            _ => {
                let off = indices.len() as u32;
                indices.extend_from_slice(prims);
                off
            }
        };
        KdNode { data, flags: 3 | ((prims.len() as u32) << 2) }
    }

    #[inline(always)]
    fn is_leaf(&self) -> bool {
        self.flags & 3 == 3
    }

    #[inline(always)]
    fn axis(&self) -> usize {
        (self.flags & 3) as usize
    }

    #[inline(always)]
    fn split(&self) -> f32 {
        f32::from_bits(self.data)
    }

    #[inline(always)]
    fn above_child(&self) -> usize {
        (self.flags >> 2) as usize
    }

    #[inline(always)]
    fn prim_count(&self) -> usize {
        (self.flags >> 2) as usize
    }
}

/// A box edge during the build: position, primitive, and whether it starts.
#[derive(Clone, Copy, Debug)]
struct BoundEdge {
    t: f32,
    /// primitive << 1 | 1 for an end edge (so starts sort first).
    prim_end: u32,
}

impl BoundEdge {
    fn is_end(&self) -> bool {
        self.prim_end & 1 != 0
    }
    fn prim(&self) -> u32 {
        self.prim_end >> 1
    }
}

/// The kd-tree.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct KdTree {
    nodes: Vec<KdNode>,
    prim_indices: Vec<u32>,
    bounds: Bounds3f,
}

struct KdBuilder<'a> {
    p: KdTreeParams,
    prim_bounds: &'a [Bounds3f],
    nodes: Vec<KdNode>,
    prim_indices: Vec<u32>,
    edges: Vec<BoundEdge>,
}

impl KdTree {
    /// Builds the tree over primitives with the given boxes.
    pub fn build(prim_bounds: &[Bounds3f], params: &KdTreeParams) -> KdTree {
        let bounds = prim_bounds.iter().fold(Bounds3f::EMPTY, |b, p| b.union(p));
        if prim_bounds.is_empty() {
            return KdTree::default();
        }
        let mut b = KdBuilder {
            p: *params,
            prim_bounds,
            nodes: Vec::new(),
            prim_indices: Vec::new(),
            edges: Vec::with_capacity(2 * prim_bounds.len()),
        };
        let all: Vec<u32> = (0..prim_bounds.len() as u32).collect();
        b.build_node(&bounds, &all, params.depth_limit(prim_bounds.len()), 0);
        KdTree { nodes: b.nodes, prim_indices: b.prim_indices, bounds }
    }

    /// [`KdTree::build`] over the boxes of a source's primitives.
    pub fn build_from<S: PrimitiveSource>(source: &S, params: &KdTreeParams) -> KdTree {
        KdTree::build(&super::source_bounds(source), params)
    }

    /// The box around all primitives.
    pub fn bounds(&self) -> Bounds3f {
        self.bounds
    }

    /// The number of nodes.
    pub fn node_count(&self) -> usize {
        self.nodes.len()
    }

    /// The primitives of a leaf.
    #[inline(always)]
    fn leaf_prims<'a>(&'a self, node: &'a KdNode) -> &'a [u32] {
        match node.prim_count() {
            0 => &[],
            1 => std::slice::from_ref(&node.data),
            n => &self.prim_indices[node.data as usize..node.data as usize + n],
        }
    }

    /// Steps through the nodes the ray crosses, front to back, calling
    /// `leaf` on each leaf's primitives with the current `t_max` until it
    /// returns true; `t_max` (the closest hit so far) ends the walk once it
    /// is before the next node.
    #[inline(always)]
    fn walk<F: FnMut(&[u32], &mut f32) -> bool>(&self, ray: &Ray, t_max_in: f32, mut leaf: F) {
        let Some((mut t_min, mut t_max)) = self.bounds.intersect_p(ray.o, ray.d, t_max_in) else { return };
        let mut ray_t_max = t_max_in;
        let q = RayBoxQuery::new(ray);
        let mut stack = [(0u32, 0.0f32, 0.0f32); MAX_DEPTH as usize];
        let mut sp = 0;
        let mut cur = 0usize;
        loop {
            if ray_t_max < t_min {
                return;
            }
            let node = &self.nodes[cur];
            if !node.is_leaf() {
                let axis = node.axis();
                let split = node.split();
                let t_split = (split - q.o[axis]) * q.inv_dir[axis];
                let below_first = q.o[axis] < split || (q.o[axis] == split && ray.d[axis] <= 0.0);
                let (first, second) =
                    if below_first { (cur + 1, node.above_child()) } else { (node.above_child(), cur + 1) };
                if t_split > t_max || t_split <= 0.0 {
                    cur = first;
                } else if t_split < t_min {
                    cur = second;
                } else {
                    stack[sp] = (second as u32, t_split, t_max);
                    sp += 1;
                    cur = first;
                    t_max = t_split;
                }
                continue;
            }
            if leaf(self.leaf_prims(node), &mut ray_t_max) {
                return;
            }
            if sp == 0 {
                return;
            }
            sp -= 1;
            let (n, a, b) = stack[sp];
            cur = n as usize;
            t_min = a;
            t_max = b;
        }
    }

    /// The closest hit in `(0, t_max)` (pbrt-v4 `KdTreeAggregate::Intersect`).
    pub fn intersect<S: PrimitiveSource>(&self, src: &S, ray: &Ray, t_max: f32) -> Option<(f32, u32, S::Hit)> {
        if self.nodes.is_empty() {
            return None;
        }
        let mut best = None;
        self.walk(ray, t_max, |prims, t_max| {
            for &i in prims {
                if let Some((t, h)) = src.intersect(i as usize, ray, *t_max) {
                    *t_max = t;
                    best = Some((t, i, h));
                }
            }
            false
        });
        best
    }

    /// Whether anything is hit in `(0, t_max)` (pbrt-v4
    /// `KdTreeAggregate::IntersectP`).
    pub fn intersect_p<S: PrimitiveSource>(&self, src: &S, ray: &Ray, t_max: f32) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        let mut hit = false;
        self.walk(ray, t_max, |prims, t_max| {
            hit = prims.iter().any(|&i| src.intersect_p(i as usize, ray, *t_max));
            hit
        });
        hit
    }
}

impl KdBuilder<'_> {
    /// Appends the node over `prims` (and its subtree).
    fn build_node(&mut self, node_bounds: &Bounds3f, prims: &[u32], depth: i32, mut bad_refines: i32) {
        let me = self.nodes.len();
        if prims.len() as i64 <= self.p.max_prims as i64 || depth <= 0 {
            let leaf = KdNode::leaf(prims, &mut self.prim_indices);
            self.nodes.push(leaf);
            return;
        }
        self.nodes.push(KdNode::default());
        let leaf_cost = self.p.intersect_cost as f32 * prims.len() as f32;
        let (mut best_axis, mut best_offset, mut best_cost) = (None, 0, f32::INFINITY);
        let mut axis = node_bounds.max_dimension();
        for _retry in 0..3 {
            self.sort_edges(prims, axis);
            if let Some((offset, cost)) = self.best_split(node_bounds, axis, prims.len()) {
                best_axis = Some(axis);
                best_offset = offset;
                best_cost = cost;
                break;
            }
            axis = (axis + 1) % 3;
        }
        if best_cost > leaf_cost {
            bad_refines += 1;
        }
        let give_up = (best_cost > 4.0 * leaf_cost && prims.len() < 16) || bad_refines == 3;
        let Some(axis) = best_axis.filter(|_| !give_up) else {
            self.nodes[me] = KdNode::leaf(prims, &mut self.prim_indices);
            return;
        };
        // The edges are sorted for `axis`: the last axis tried.
        let below: Vec<u32> = self.edges[..best_offset].iter().filter(|e| !e.is_end()).map(|e| e.prim()).collect();
        let above: Vec<u32> = self.edges[best_offset + 1..].iter().filter(|e| e.is_end()).map(|e| e.prim()).collect();
        let t_split = self.edges[best_offset].t;
        let (mut b0, mut b1) = (*node_bounds, *node_bounds);
        b0.max[axis] = t_split;
        b1.min[axis] = t_split;
        self.build_node(&b0, &below, depth - 1, bad_refines);
        let above_child = self.nodes.len() as u32;
        self.nodes[me] = KdNode { data: t_split.to_bits(), flags: axis as u32 | (above_child << 2) };
        self.build_node(&b1, &above, depth - 1, bad_refines);
    }

    /// Fills `edges` with the primitives' edges on `axis`, sorted by
    /// position, starts first at equal positions.
    fn sort_edges(&mut self, prims: &[u32], axis: usize) {
        self.edges.clear();
        for &p in prims {
            let b = &self.prim_bounds[p as usize];
            // `+ 0.0` makes -0 into +0, which `total_cmp` would order apart.
            self.edges.push(BoundEdge { t: b.min[axis] + 0.0, prim_end: p << 1 });
            self.edges.push(BoundEdge { t: b.max[axis] + 0.0, prim_end: (p << 1) | 1 });
        }
        self.edges.sort_unstable_by(|a, b| a.t.total_cmp(&b.t).then((a.prim_end & 1).cmp(&(b.prim_end & 1))));
    }

    /// The least-cost split among the sorted edges strictly inside the node:
    /// its edge index and cost.
    fn best_split(&self, nb: &Bounds3f, axis: usize, n: usize) -> Option<(usize, f32)> {
        let d = nb.diagonal();
        let (o0, o1) = ((axis + 1) % 3, (axis + 2) % 3);
        let inv_total_sa = 1.0 / nb.surface_area();
        let (mut n_below, mut n_above) = (0usize, n);
        let mut best: Option<(usize, f32)> = None;
        for (i, e) in self.edges.iter().enumerate() {
            if e.is_end() {
                n_above -= 1;
            }
            let t = e.t;
            if t > nb.min[axis] && t < nb.max[axis] {
                let below_sa = 2.0 * (d[o0] * d[o1] + (t - nb.min[axis]) * (d[o0] + d[o1]));
                let above_sa = 2.0 * (d[o0] * d[o1] + (nb.max[axis] - t) * (d[o0] + d[o1]));
                let (p_below, p_above) = (below_sa * inv_total_sa, above_sa * inv_total_sa);
                let eb = if n_above == 0 || n_below == 0 { self.p.empty_bonus } else { 0.0 };
                let cost = self.p.traversal_cost as f32
                    + self.p.intersect_cost as f32 * (1.0 - eb) * (p_below * n_below as f32 + p_above * n_above as f32);
                if cost < best.map_or(f32::INFINITY, |b| b.1) {
                    best = Some((i, cost));
                }
            }
            if !e.is_end() {
                n_below += 1;
            }
        }
        best
    }
}
