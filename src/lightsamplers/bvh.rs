//! The BVH light sampler (book §12.6.3; pbrt-v4 `BVHLightSampler`,
//! `CompactLightBounds`, `LightBVHNode`): a binary tree over the lights'
//! [`LightBounds`], built with pbrt-v4's modified surface-area heuristic
//! (power × direction-cone measure × box area, 12 buckets per axis), and
//! sampled by descending from the root, choosing each child in proportion
//! to its importance at the reference point. Each light's path from the
//! root (its bit trail) lets `pmf` repeat the choices without a search.
//!
//! Node bounds are quantised as pbrt-v4 stores them: the box to 16 bits
//! per coordinate within the bounds of all lights (rounded outwards), the
//! cone cosines to 15 bits (rounded down, i.e. widened), the direction as
//! a 16-bit octahedral vector.

use std::f32::consts::PI;

use glam::Vec3;

use crate::geometry::vecmath::{safe_acos, safe_sqrt};
use crate::geometry::Bounds3f;
use crate::lights::bounds::importance;
use crate::lights::{Light, LightBounds, LightSampleContext};
use crate::util::rng::ONE_MINUS_EPSILON;
use crate::util::sampling::sample_discrete;

use super::{uniform_pmf, uniform_sample, SampledLight};

/// A unit vector in two 16-bit octahedral coordinates (pbrt-v4
/// `OctahedralVector`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct OctahedralVector {
    x: u16,
    y: u16,
}

impl OctahedralVector {
    fn encode(f: f32) -> u16 {
        (((f + 1.0) / 2.0).clamp(0.0, 1.0) * 65535.0).round() as u16
    }

    fn new(v: Vec3) -> OctahedralVector {
        let v = v / (v.x.abs() + v.y.abs() + v.z.abs());
        if v.z >= 0.0 {
            OctahedralVector {
                x: Self::encode(v.x),
                y: Self::encode(v.y),
            }
        } else {
            OctahedralVector {
                x: Self::encode((1.0 - v.y.abs()) * 1f32.copysign(v.x)),
                y: Self::encode((1.0 - v.x.abs()) * 1f32.copysign(v.y)),
            }
        }
    }

    fn decode(&self) -> Vec3 {
        let mut v = Vec3::new(
            -1.0 + 2.0 * (self.x as f32 / 65535.0),
            -1.0 + 2.0 * (self.y as f32 / 65535.0),
            0.0,
        );
        v.z = 1.0 - (v.x.abs() + v.y.abs());
        if v.z < 0.0 {
            let xo = v.x;
            v.x = (1.0 - v.y.abs()) * 1f32.copysign(xo);
            v.y = (1.0 - xo.abs()) * 1f32.copysign(v.y);
        }
        v.normalize()
    }
}

/// [`LightBounds`] quantised relative to the bounds of all lights.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CompactLightBounds {
    w: OctahedralVector,
    phi: f32,
    q_cos_theta_o: u16,
    q_cos_theta_e: u16,
    two_sided: bool,
    qb: [[u16; 3]; 2],
}

fn quantize_cos(c: f32) -> u16 {
    (32767.0 * ((c.clamp(-1.0, 1.0) + 1.0) / 2.0)).floor() as u16
}

fn quantize_bounds(c: f32, min: f32, max: f32) -> f32 {
    if min == max {
        return 0.0;
    }
    65535.0 * ((c - min) / (max - min)).clamp(0.0, 1.0)
}

impl CompactLightBounds {
    pub fn new(lb: &LightBounds, allb: &Bounds3f) -> CompactLightBounds {
        let w = if lb.w.is_finite() && lb.w != Vec3::ZERO {
            lb.w.normalize()
        } else {
            Vec3::Z
        };
        let q = |v: f32, c: usize| quantize_bounds(v, allb.min[c], allb.max[c]);
        let qb = [
            std::array::from_fn(|c| q(lb.bounds.min[c], c).floor() as u16),
            std::array::from_fn(|c| q(lb.bounds.max[c], c).ceil() as u16),
        ];
        CompactLightBounds {
            w: OctahedralVector::new(w),
            phi: lb.phi,
            q_cos_theta_o: quantize_cos(lb.cos_theta_o),
            q_cos_theta_e: quantize_cos(lb.cos_theta_e),
            two_sided: lb.two_sided,
            qb,
        }
    }

    pub fn two_sided(&self) -> bool {
        self.two_sided
    }

    pub fn phi(&self) -> f32 {
        self.phi
    }

    pub fn w(&self) -> Vec3 {
        self.w.decode()
    }

    pub fn cos_theta_o(&self) -> f32 {
        2.0 * (self.q_cos_theta_o as f32 / 32767.0) - 1.0
    }

    pub fn cos_theta_e(&self) -> f32 {
        2.0 * (self.q_cos_theta_e as f32 / 32767.0) - 1.0
    }

    pub fn bounds(&self, allb: &Bounds3f) -> Bounds3f {
        let corner = |q: &[u16; 3]| {
            Vec3::from_array(std::array::from_fn(|c| {
                let t = q[c] as f32 / 65535.0;
                (1.0 - t) * allb.min[c] + t * allb.max[c]
            }))
        };
        Bounds3f {
            min: corner(&self.qb[0]),
            max: corner(&self.qb[1]),
        }
    }

    /// The importance at `p` with normal `n` (see
    /// [`crate::lights::bounds::importance`]).
    pub fn importance(&self, p: Vec3, n: Vec3, allb: &Bounds3f) -> f32 {
        importance(
            &self.bounds(allb),
            self.w(),
            self.phi,
            self.cos_theta_o(),
            self.cos_theta_e(),
            self.two_sided,
            p,
            n,
        )
    }
}

#[derive(Clone, Copy, Debug)]
struct LightBvhNode {
    bounds: CompactLightBounds,
    /// The second child (the first follows the node) or the light index.
    child_or_light: u32,
    is_leaf: bool,
}

/// How a light takes part in BVH sampling.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Membership {
    /// No bounds: sampled with the infinite lights.
    Infinite,
    /// Bounded with zero power: never sampled.
    Dark,
    /// In the tree; bit `d` chooses the child at depth `d` (1: second).
    Tree(u64),
}

/// The depth from which splits are median splits, so that a trail of
/// `n` lights fits in 64 bits: below it, at most ⌈log₂ n⌉ more levels.
fn max_sah_depth(n: usize) -> u32 {
    let levels = usize::BITS - n.saturating_sub(1).leading_zeros();
    63u32.saturating_sub(levels)
}
const N_BUCKETS: usize = 12;

/// The light BVH sampler.
#[derive(Clone, Debug)]
pub struct BvhLightSampler {
    n_lights: usize,
    infinite_lights: Vec<u32>,
    all_light_bounds: Bounds3f,
    nodes: Vec<LightBvhNode>,
    membership: Vec<Membership>,
}

impl BvhLightSampler {
    pub fn new(lights: &[Light]) -> BvhLightSampler {
        let mut s = BvhLightSampler {
            n_lights: lights.len(),
            infinite_lights: Vec::new(),
            all_light_bounds: Bounds3f::EMPTY,
            nodes: Vec::new(),
            membership: vec![Membership::Dark; lights.len()],
        };
        let mut bvh_lights = Vec::new();
        for (i, light) in lights.iter().enumerate() {
            match light.bounds() {
                None => {
                    s.infinite_lights.push(i as u32);
                    s.membership[i] = Membership::Infinite;
                }
                Some(lb) if lb.phi > 0.0 => {
                    s.all_light_bounds = s.all_light_bounds.union(&lb.bounds);
                    bvh_lights.push((i as u32, lb));
                }
                Some(_) => {}
            }
        }
        if !bvh_lights.is_empty() {
            let n = bvh_lights.len();
            s.build(&mut bvh_lights, 0, n, 0, 0, max_sah_depth(n));
        }
        s
    }

    /// Builds the subtree of `lights[start..end]`; returns its node index
    /// and bounds.
    fn build(
        &mut self,
        lights: &mut [(u32, LightBounds)],
        start: usize,
        end: usize,
        bit_trail: u64,
        depth: u32,
        sah_depth: u32,
    ) -> (usize, LightBounds) {
        if end - start == 1 {
            let node_index = self.nodes.len();
            let (light, lb) = lights[start];
            self.nodes.push(LightBvhNode {
                bounds: CompactLightBounds::new(&lb, &self.all_light_bounds),
                child_or_light: light,
                is_leaf: true,
            });
            self.membership[light as usize] = Membership::Tree(bit_trail);
            return (node_index, lb);
        }

        let mut mid = (start + end) / 2;
        if depth < sah_depth {
            if let Some((dim, bucket, centroid_bounds)) = choose_split(&lights[start..end]) {
                let split = partition(&mut lights[start..end], |l| {
                    bucket_of(&centroid_bounds, l.1.centroid(), dim) <= bucket
                });
                let m = start + split;
                if m != start && m != end {
                    mid = m;
                }
            }
        }

        let node_index = self.nodes.len();
        self.nodes.push(LightBvhNode {
            bounds: CompactLightBounds::default(),
            child_or_light: 0,
            is_leaf: false,
        });
        let child0 = self.build(lights, start, mid, bit_trail, depth + 1, sah_depth);
        let child1 = self.build(
            lights,
            mid,
            end,
            bit_trail | (1u64 << depth),
            depth + 1,
            sah_depth,
        );
        let lb = child0.1.union(&child1.1);
        self.nodes[node_index] = LightBvhNode {
            bounds: CompactLightBounds::new(&lb, &self.all_light_bounds),
            child_or_light: child1.0 as u32,
            is_leaf: false,
        };
        (node_index, lb)
    }

    /// The probability of choosing an infinite light.
    fn p_infinite(&self) -> f32 {
        let n_inf = self.infinite_lights.len() as f32;
        let denom = n_inf + if self.nodes.is_empty() { 0.0 } else { 1.0 };
        if denom == 0.0 {
            0.0
        } else {
            n_inf / denom
        }
    }

    fn child_importances(&self, node_index: usize, p: Vec3, n: Vec3) -> [f32; 2] {
        let node = &self.nodes[node_index];
        let allb = &self.all_light_bounds;
        [
            self.nodes[node_index + 1].bounds.importance(p, n, allb),
            self.nodes[node.child_or_light as usize]
                .bounds
                .importance(p, n, allb),
        ]
    }

    pub fn sample(&self, ctx: &LightSampleContext, u: f32) -> Option<SampledLight> {
        let p_inf = self.p_infinite();
        if u < p_inf {
            let n = self.infinite_lights.len();
            let index = (((u / p_inf) * n as f32) as usize).min(n - 1);
            return Some(SampledLight {
                light: self.infinite_lights[index],
                p: p_inf / n as f32,
            });
        }
        if self.nodes.is_empty() {
            return None;
        }
        let (p, n) = (ctx.p(), ctx.ns);
        let mut u = ((u - p_inf) / (1.0 - p_inf)).min(ONE_MINUS_EPSILON);
        let mut node_index = 0usize;
        let mut pmf = 1.0 - p_inf;
        loop {
            let node = &self.nodes[node_index];
            if node.is_leaf {
                if node_index > 0 || node.bounds.importance(p, n, &self.all_light_bounds) > 0.0 {
                    return Some(SampledLight {
                        light: node.child_or_light,
                        p: pmf,
                    });
                }
                return None;
            }
            let ci = self.child_importances(node_index, p, n);
            if ci[0] == 0.0 && ci[1] == 0.0 {
                return None;
            }
            let (child, node_pmf, ur) = sample_discrete(&ci, u)?;
            pmf *= node_pmf;
            u = ur;
            node_index = if child == 0 {
                node_index + 1
            } else {
                node.child_or_light as usize
            };
        }
    }

    pub fn pmf(&self, ctx: &LightSampleContext, light: u32) -> f32 {
        let Some(m) = self.membership.get(light as usize) else {
            return 0.0;
        };
        let mut bit_trail = match *m {
            Membership::Infinite => {
                let n = self.infinite_lights.len() as f32;
                return 1.0 / (n + if self.nodes.is_empty() { 0.0 } else { 1.0 });
            }
            Membership::Dark => return 0.0,
            Membership::Tree(t) => t,
        };
        let (p, n) = (ctx.p(), ctx.ns);
        let mut pmf = 1.0 - self.p_infinite();
        let mut node_index = 0usize;
        loop {
            let node = &self.nodes[node_index];
            if node.is_leaf {
                // Zero at a root leaf that `sample` would refuse.
                if node_index == 0 && node.bounds.importance(p, n, &self.all_light_bounds) <= 0.0 {
                    return 0.0;
                }
                return pmf;
            }
            let ci = self.child_importances(node_index, p, n);
            let side = (bit_trail & 1) as usize;
            let sum = ci[0] + ci[1];
            if ci[side] <= 0.0 {
                return 0.0;
            }
            pmf *= ci[side] / sum;
            node_index = if side == 1 {
                node.child_or_light as usize
            } else {
                node_index + 1
            };
            bit_trail >>= 1;
        }
    }

    /// The number of interior nodes on the longest path from the root to a
    /// leaf (0 for a single light or none).
    pub fn depth(&self) -> usize {
        let mut max = 0;
        let mut stack = vec![(0usize, 0usize)];
        while let Some((i, d)) = stack.pop() {
            match self.nodes.get(i) {
                Some(node) if !node.is_leaf => {
                    stack.push((i + 1, d + 1));
                    stack.push((node.child_or_light as usize, d + 1));
                }
                Some(_) => max = max.max(d),
                None => {}
            }
        }
        max
    }

    /// Uniform over all lights (pbrt-v4's context-free `Sample`).
    pub fn sample_no_ctx(&self, u: f32) -> Option<SampledLight> {
        uniform_sample(self.n_lights, u)
    }

    pub fn pmf_no_ctx(&self, light: u32) -> f32 {
        uniform_pmf(self.n_lights, light)
    }
}

/// The bucket of centroid `pc` along `dim`.
fn bucket_of(centroid_bounds: &Bounds3f, pc: Vec3, dim: usize) -> usize {
    let b = (N_BUCKETS as f32 * centroid_bounds.offset(pc)[dim]) as usize;
    b.min(N_BUCKETS - 1)
}

/// pbrt-v4's split choice: for each axis with extent, the bucket boundary
/// (after buckets 1..=10) of least [`evaluate_cost`]; `None` when no
/// boundary has a positive finite cost.
fn choose_split(lights: &[(u32, LightBounds)]) -> Option<(usize, usize, Bounds3f)> {
    let mut bounds = Bounds3f::EMPTY;
    let mut centroid_bounds = Bounds3f::EMPTY;
    for (_, lb) in lights {
        bounds = bounds.union(&lb.bounds);
        centroid_bounds = centroid_bounds.union_point(lb.centroid());
    }
    let mut min_cost = f32::INFINITY;
    let mut best = None;
    for dim in 0..3 {
        if centroid_bounds.max[dim] == centroid_bounds.min[dim] {
            continue;
        }
        let mut buckets = [LightBounds::default(); N_BUCKETS];
        for (_, lb) in lights {
            let b = bucket_of(&centroid_bounds, lb.centroid(), dim);
            buckets[b] = buckets[b].union(lb);
        }
        for i in 1..N_BUCKETS - 1 {
            let b0 = buckets[..=i]
                .iter()
                .fold(LightBounds::default(), |a, b| a.union(b));
            let b1 = buckets[i + 1..]
                .iter()
                .fold(LightBounds::default(), |a, b| a.union(b));
            // An empty side has no valid cost (pbrt-v4's is NaN there).
            if b0.phi == 0.0 || b1.phi == 0.0 {
                continue;
            }
            let cost = evaluate_cost(&b0, &bounds, dim) + evaluate_cost(&b1, &bounds, dim);
            if cost > 0.0 && cost < min_cost {
                min_cost = cost;
                best = Some((dim, i));
            }
        }
    }
    best.map(|(d, b)| (d, b, centroid_bounds))
}

/// pbrt-v4's split cost of one side: power × the direction-cone measure
/// M_Ω × the box's surface area, times the ratio of the longest extent to
/// the split axis's (which discourages thin slabs).
fn evaluate_cost(b: &LightBounds, bounds: &Bounds3f, dim: usize) -> f32 {
    let theta_o = safe_acos(b.cos_theta_o);
    let theta_e = safe_acos(b.cos_theta_e);
    let theta_w = (theta_o + theta_e).min(PI);
    let sin_theta_o = safe_sqrt(1.0 - b.cos_theta_o * b.cos_theta_o);
    let m_omega = 2.0 * PI * (1.0 - b.cos_theta_o)
        + PI / 2.0
            * (2.0 * theta_w * sin_theta_o
                - (theta_o - 2.0 * theta_w).cos()
                - 2.0 * theta_o * sin_theta_o
                + b.cos_theta_o);
    let d = bounds.diagonal();
    let kr = d.max_element() / d[dim];
    b.phi * m_omega * kr * b.bounds.surface_area()
}

/// Reorders `v` so that the elements satisfying `pred` come first and
/// returns their count, with the same swaps as libstdc++'s `std::partition`
/// (so trees match pbrt-v4's builds with it).
fn partition<T>(v: &mut [T], pred: impl Fn(&T) -> bool) -> usize {
    let (mut first, mut last) = (0usize, v.len());
    loop {
        loop {
            if first == last {
                return first;
            }
            if pred(&v[first]) {
                first += 1;
            } else {
                break;
            }
        }
        last -= 1;
        loop {
            if first == last {
                return first;
            }
            if !pred(&v[last]) {
                last -= 1;
            } else {
                break;
            }
        }
        v.swap(first, last);
        first += 1;
    }
}
