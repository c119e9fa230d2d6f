//! A 4-wide BVH collapsed from the binary tree (not in pbrt-v4; the layout
//! of Wald et al., "Getting Rid of Packets", 2008, and Embree's BVH4).
//!
//! Each node holds the boxes of up to four children as structure-of-arrays
//! (`[axis][child]`), so one slab test over four lanes tests all of them;
//! plain arrays that the compiler turns into 4-lane SSE operations, no
//! target-specific code. The collapse keeps the binary tree's leaves and
//! primitive order: starting from a node's two children it repeatedly opens
//! the interior child of largest surface area until there are four.
//!
//! Closest-hit traversal visits hit children nearest first and skips
//! popped entries that lie beyond the closest hit so far; any-hit
//! traversal visits them in any order. The slab test is pbrt-v4's
//! (`(b - o) / d`, far distances scaled by `1 + 2 gamma(3)`), so a box
//! the binary traversal enters is entered here too.

use std::mem::MaybeUninit;

use super::bvh::{Bvh, STACK_SIZE};
use super::{PrimitiveSource, RayBoxQuery, SLAB_FAR_SCALE};
use crate::geometry::{Bounds3f, Ray};

const W: usize = 4;

/// One node: four child boxes (empty ones never hit) and what they are.
#[repr(C, align(64))]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WideNode {
    /// `bmin[axis][child]`.
    pub bmin: [[f32; W]; 3],
    pub bmax: [[f32; W]; 3],
    /// Interior child: its node index. Leaf child: its first primitive slot.
    pub child: [u32; W],
    /// Primitives of a leaf child; 0 for an interior child or an empty slot.
    pub count: [u16; W],
}

impl WideNode {
    const EMPTY: WideNode = WideNode {
        bmin: [[f32::INFINITY; W]; 3],
        bmax: [[f32::NEG_INFINITY; W]; 3],
        child: [0; W],
        count: [0; W],
    };

    fn set_box(&mut self, k: usize, b: &Bounds3f) {
        for a in 0..3 {
            self.bmin[a][k] = b.min[a];
            self.bmax[a][k] = b.max[a];
        }
    }

    /// The entry distances of the four children and the mask of those the
    /// ray enters within `(0, t_max)`.
    #[inline(always)]
    fn intersect(&self, q: &RayBoxQuery, t_max: f32) -> ([f32; W], u32) {
        let mut t_near = [0.0f32; W];
        let mut t_far = [t_max; W];
        for a in 0..3 {
            let (near, far) = if q.neg[a] != 0 { (&self.bmax[a], &self.bmin[a]) } else { (&self.bmin[a], &self.bmax[a]) };
            let (o, inv) = (q.o[a], q.inv_dir[a]);
            for k in 0..W {
                let t0 = (near[k] - o) * inv;
                let t1 = (far[k] - o) * inv * SLAB_FAR_SCALE;
                // Comparisons written so that a NaN (0 * inf) is ignored.
                t_near[k] = if t0 > t_near[k] { t0 } else { t_near[k] };
                t_far[k] = if t1 < t_far[k] { t1 } else { t_far[k] };
            }
        }
        let mut mask = 0;
        for k in 0..W {
            mask |= ((t_near[k] <= t_far[k]) as u32) << k;
        }
        (t_near, mask)
    }
}

/// Traversal stack size: a wide node stands for two binary levels, so a
/// tree the binary traversal's `STACK_SIZE` bounds is at most
/// `STACK_SIZE / 2` wide levels deep, and each level leaves at most three
/// siblings on the stack.
const WIDE_STACK: usize = 3 * STACK_SIZE / 2 + 4;

/// A stack entry: a node or leaf to visit and where the ray enters it.
#[derive(Clone, Copy, Default)]
struct Entry {
    child: u32,
    count: u32,
    t: f32,
}

/// The 4-wide BVH.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct WideBvh {
    nodes: Vec<WideNode>,
    prim_order: Vec<u32>,
    bounds: Bounds3f,
}

impl WideBvh {
    /// Collapses a binary tree; leaves and primitive order are kept.
    pub fn from_bvh(bvh: &Bvh) -> WideBvh {
        let mut nodes = Vec::with_capacity(bvh.nodes().len() / 2 + 1);
        if !bvh.nodes().is_empty() {
            collapse(bvh, 0, &mut nodes);
        }
        WideBvh { nodes, prim_order: bvh.prim_order().to_vec(), bounds: bvh.bounds() }
    }

    /// The nodes, root first.
    pub fn nodes(&self) -> &[WideNode] {
        &self.nodes
    }

    /// Leaf slot → primitive index (see [`Bvh::prim_order`]).
    pub fn prim_order(&self) -> &[u32] {
        &self.prim_order
    }

    /// See [`Bvh::set_identity_order`].
    pub fn set_identity_order(&mut self) {
        self.prim_order = Vec::new();
    }

    /// The box around all primitives.
    pub fn bounds(&self) -> Bounds3f {
        self.bounds
    }

    /// The closest hit in `(0, t_max)`: distance, primitive index, record.
    pub fn intersect<S: PrimitiveSource>(&self, src: &S, ray: &Ray, mut t_max: f32) -> Option<(f32, u32, S::Hit)> {
        if self.nodes.is_empty() {
            return None;
        }
        let q = RayBoxQuery::new(ray);
        let mut best = None;
        // Not zero-initialised: clearing the whole stack cost about 3 % of
        // a render's time. Only slots below `sp` are ever read, and each was
        // written before `sp` passed it.
        let mut stack = [MaybeUninit::<Entry>::uninit(); WIDE_STACK];
        stack[0].write(Entry { child: 0, count: 0, t: 0.0 });
        let mut sp = 1;
        while sp > 0 {
            sp -= 1;
            // SAFETY: slot `sp < sp_before` was written (see above).
            let e = unsafe { stack[sp].assume_init() };
            if e.t > t_max {
                continue;
            }
            if e.count > 0 {
                for slot in e.child as usize..(e.child + e.count) as usize {
                    let i = Bvh::prim_index(&self.prim_order, slot);
                    if let Some((t, h)) = src.intersect(i, ray, t_max) {
                        t_max = t;
                        best = Some((t, i as u32, h));
                    }
                }
                continue;
            }
            let node = &self.nodes[e.child as usize];
            let (t_near, mut mask) = node.intersect(&q, t_max);
            let base = sp;
            while mask != 0 {
                let k = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                let entry = Entry { child: node.child[k], count: node.count[k] as u32, t: t_near[k] };
                // Insert keeping the pushed entries farthest first.
                let mut j = sp;
                // SAFETY: `base <= j - 1 < sp`, a written slot.
                while j > base && unsafe { stack[j - 1].assume_init() }.t < entry.t {
                    stack[j] = stack[j - 1];
                    j -= 1;
                }
                stack[j].write(entry);
                sp += 1;
            }
        }
        best
    }

    /// Whether anything is hit in `(0, t_max)`.
    pub fn intersect_p<S: PrimitiveSource>(&self, src: &S, ray: &Ray, t_max: f32) -> bool {
        if self.nodes.is_empty() {
            return false;
        }
        let q = RayBoxQuery::new(ray);
        let mut stack = [MaybeUninit::<(u32, u32)>::uninit(); WIDE_STACK];
        stack[0].write((0, 0));
        let mut sp = 1;
        while sp > 0 {
            sp -= 1;
            // SAFETY: as in `intersect`, only written slots are read.
            let (child, count) = unsafe { stack[sp].assume_init() };
            if count > 0 {
                for slot in child as usize..(child + count) as usize {
                    if src.intersect_p(Bvh::prim_index(&self.prim_order, slot), ray, t_max) {
                        return true;
                    }
                }
                continue;
            }
            let node = &self.nodes[child as usize];
            let (_, mut mask) = node.intersect(&q, t_max);
            while mask != 0 {
                let k = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                stack[sp].write((node.child[k], node.count[k] as u32));
                sp += 1;
            }
        }
        false
    }
}

/// Appends the wide node for binary node `b` and its subtree; returns its
/// index.
fn collapse(bvh: &Bvh, b: usize, out: &mut Vec<WideNode>) -> u32 {
    let bin = bvh.nodes();
    let me = out.len();
    out.push(WideNode::EMPTY);
    let mut kids: Vec<usize> = if bin[b].is_leaf() { vec![b] } else { vec![b + 1, bin[b].offset as usize] };
    while kids.len() < W {
        // Open the interior child of largest area.
        let widest = kids
            .iter()
            .enumerate()
            .filter(|(_, &k)| !bin[k].is_leaf())
            .max_by(|a, b| bin[*a.1].bounds().surface_area().total_cmp(&bin[*b.1].bounds().surface_area()));
        let Some((pos, &k)) = widest else { break };
        kids[pos] = k + 1;
        kids.push(bin[k].offset as usize);
    }
    for (slot, &k) in kids.iter().enumerate() {
        let n = &bin[k];
        let (child, count) = if n.is_leaf() { (n.offset, n.count) } else { (collapse(bvh, k, out), 0) };
        let w = &mut out[me];
        w.set_box(slot, &n.bounds());
        w.child[slot] = child;
        w.count[slot] = count;
    }
    me as u32
}
