//! Progressive multi-jittered (0,2) point sets with blue-noise properties,
//! "pmj02bn" (pbrt-v4 `util/pmj02tables.{h,cpp}`): [`N_PMJ02BN_SETS`] sets of
//! [`N_PMJ02BN_SAMPLES`] 2D points each, stored as 32-bit fixed point
//! (value × 2^-32), as pbrt-v4 stores its tables.
//!
//! pbrt-v4 embeds tables that Christensen, Kensler and Kilpatrick generated
//! ("Progressive Multi-Jittered Sample Sequences", EGSR 2018); they are not
//! reproducible, so ours are generated here, **deterministically, at first
//! use** (each set on its own, about 0.1 s of CPU per set in a release build;
//! [`pmj02bn_set`] caches it for the life of the process). Set `s` is
//! generated from PCG32 stream `s`, so the points are the same on every
//! machine and every run, but they are not pbrt-v4's points.
//!
//! The construction is the paper's pmj02: the first sample is uniform; then,
//! for N = 1, 4, 16, ...: each of the first N samples gets a new sample in
//! the diagonally opposite sub-quadrant of its cell (samples N..2N), then
//! each gets two more in the two remaining sub-quadrants (samples 2N..4N),
//! the choice of which comes first made once per generation (Helmer's
//! "consistent swap", which keeps samples 2N..4N a (0,2) set of their own).
//! Inside a sub-quadrant, the positions that keep every elementary interval
//! of the current level empty factor into valid x strata and valid y strata,
//! found directly by walking the strata from the square shape towards the
//! thin ones (Pharr, "Efficient Generation of Points that Satisfy
//! Two-Dimensional Elementary Intervals", JCGT 8(1), 2019), so no point is
//! ever rejected. For blue noise, each sample is the best of
//! [`BEST_CANDIDATES`] valid candidates: the one farthest from the samples
//! already placed, measured on the torus (distances wrap around, so tiles of
//! a set have no seams).
//!
//! Every prefix of 2^k points of a set is a (0,k,2)-net in base 2, and every
//! prefix holds at most one point per elementary interval of the next power
//! of two; `tests/lowdiscrepancy.rs` checks both for all five sets.

use std::sync::OnceLock;

use crate::util::rng::Rng;

/// pbrt-v4 `nPMJ02bnSets`.
pub const N_PMJ02BN_SETS: usize = 5;
/// pbrt-v4 `nPMJ02bnSamples`.
pub const N_PMJ02BN_SAMPLES: usize = 65536;
/// Candidates per sample for best-candidate blue noise (the number Helmer's
/// pmj02bn implementation uses).
pub const BEST_CANDIDATES: usize = 10;

static SETS: [OnceLock<Vec<[u32; 2]>>; N_PMJ02BN_SETS] = [
    OnceLock::new(),
    OnceLock::new(),
    OnceLock::new(),
    OnceLock::new(),
    OnceLock::new(),
];

/// Set `set_index % 5` as fixed-point points, generated on first use.
pub fn pmj02bn_set(set_index: usize) -> &'static [[u32; 2]] {
    let s = set_index % N_PMJ02BN_SETS;
    SETS[s].get_or_init(|| generate_pmj02bn(N_PMJ02BN_SAMPLES, s as u64, BEST_CANDIDATES))
}

/// pbrt-v4 `GetPMJ02BNSample`: point `sample_index` of set `set_index`
/// (both taken modulo the table sizes), converted through `f64` as pbrt-v4
/// does on the CPU.
pub fn get_pmj02bn_sample(set_index: i32, sample_index: i32) -> [f32; 2] {
    let set = pmj02bn_set(set_index.rem_euclid(N_PMJ02BN_SETS as i32) as usize);
    let p = set[sample_index.rem_euclid(N_PMJ02BN_SAMPLES as i32) as usize];
    [
        (p[0] as f64 * (1.0 / 4294967296.0)) as f32,
        (p[1] as f64 * (1.0 / 4294967296.0)) as f32,
    ]
}

/// Generates `n_samples` pmj02 points (`n_candidates` > 1: pmj02bn) from
/// PCG32 stream `seed`.
pub fn generate_pmj02bn(n_samples: usize, seed: u64, n_candidates: usize) -> Vec<[u32; 2]> {
    let n_samples = n_samples.min(1 << 30);
    if n_samples == 0 {
        return Vec::new();
    }
    let mut g = Generator::new(n_samples, seed, n_candidates.max(1));
    let first = [g.rng.uniform_u32(), g.rng.uniform_u32()];
    g.add(first);
    let mut n = 1usize;
    while n < n_samples {
        // Samples n..2n: the diagonally opposite sub-quadrant.
        g.subdivide();
        for i in 0..n {
            if g.samples.len() >= n_samples {
                break;
            }
            let (cx, cy) = g.cell(g.samples[i]);
            g.new_sample(cx ^ 1, cy ^ 1);
        }
        // Samples 2n..4n: the two other sub-quadrants, swapping x (or y)
        // first for the whole generation.
        g.subdivide();
        let swap_x = g.rng.uniform_u32() & 1 != 0;
        for pass in 0..2 {
            for i in 0..n {
                if g.samples.len() >= n_samples {
                    break;
                }
                let (cx, cy) = g.cell(g.samples[i]);
                let first_x = swap_x == (pass == 0);
                if first_x {
                    g.new_sample(cx ^ 1, cy);
                } else {
                    g.new_sample(cx, cy ^ 1);
                }
            }
        }
        n *= 4;
    }
    g.samples
}

struct Generator {
    rng: Rng,
    samples: Vec<[u32; 2]>,
    n_candidates: usize,
    /// Current level: 2^k strata per shape.
    k: u32,
    /// `strata[j]`: occupancy of the shape with 2^(k-j) columns and 2^j
    /// rows, row-major.
    strata: Vec<Vec<bool>>,
    /// log2 of the side of the square grid (2^ceil(k/2)) used for
    /// sub-quadrants and the nearest-neighbour search.
    log2_dim: u32,
    /// `grid[y * dim + x]`: 1 + the index of the sample in that cell, or 0.
    grid: Vec<u32>,
    xs: Vec<u32>,
    ys: Vec<u32>,
}

#[inline]
fn top_bits(v: u32, bits: u32) -> usize {
    ((v as u64) >> (32 - bits)) as usize
}

impl Generator {
    fn new(n_samples: usize, seed: u64, n_candidates: usize) -> Generator {
        Generator {
            rng: Rng::with_sequence(seed),
            samples: Vec::with_capacity(n_samples),
            n_candidates,
            k: 0,
            strata: vec![vec![false]],
            log2_dim: 0,
            grid: vec![0],
            xs: Vec::new(),
            ys: Vec::new(),
        }
    }

    fn cell(&self, p: [u32; 2]) -> (usize, usize) {
        (top_bits(p[0], self.log2_dim), top_bits(p[1], self.log2_dim))
    }

    /// Goes to the next level and marks the strata and grid cells the
    /// existing samples occupy.
    fn subdivide(&mut self) {
        self.k += 1;
        self.log2_dim = self.k.div_ceil(2);
        let n = 1usize << self.k;
        self.strata = vec![vec![false; n]; self.k as usize + 1];
        let dim = 1usize << self.log2_dim;
        self.grid = vec![0; dim * dim];
        for i in 0..self.samples.len() {
            let p = self.samples[i];
            self.mark(p, i);
        }
    }

    fn mark(&mut self, p: [u32; 2], index: usize) {
        let k = self.k;
        for j in 0..=k {
            let x = top_bits(p[0], k - j);
            let y = top_bits(p[1], j);
            self.strata[j as usize][(y << (k - j)) | x] = true;
        }
        let (cx, cy) = self.cell(p);
        self.grid[(cy << self.log2_dim) | cx] = index as u32 + 1;
    }

    fn add(&mut self, p: [u32; 2]) {
        let index = self.samples.len();
        self.samples.push(p);
        self.mark(p, index);
    }

    fn occupied(&self, j: u32, x: usize, y: usize) -> bool {
        self.strata[j as usize][(y << (self.k - j)) | x]
    }

    /// Valid finest x strata below shape `j`'s interval (x, y) (Pharr 2019).
    fn collect_x(&self, x: usize, y: usize, j: u32, out: &mut Vec<u32>) {
        if self.occupied(j, x, y) {
            return;
        }
        if j == 0 {
            out.push(x as u32);
        } else {
            self.collect_x(2 * x, y / 2, j - 1, out);
            self.collect_x(2 * x + 1, y / 2, j - 1, out);
        }
    }

    fn collect_y(&self, x: usize, y: usize, j: u32, out: &mut Vec<u32>) {
        if self.occupied(j, x, y) {
            return;
        }
        if j == self.k {
            out.push(y as u32);
        } else {
            self.collect_y(x / 2, 2 * y, j + 1, out);
            self.collect_y(x / 2, 2 * y + 1, j + 1, out);
        }
    }

    /// Places the next sample in grid cell (cx, cy).
    fn new_sample(&mut self, cx: usize, cy: usize) {
        let k = self.k;
        let mut xs = std::mem::take(&mut self.xs);
        let mut ys = std::mem::take(&mut self.ys);
        xs.clear();
        ys.clear();
        if k % 2 == 0 {
            self.collect_x(cx, cy, k / 2, &mut xs);
            self.collect_y(cx, cy, k / 2, &mut ys);
        } else {
            self.collect_x(cx, cy / 2, (k - 1) / 2, &mut xs);
            self.collect_y(cx / 2, cy, k.div_ceil(2), &mut ys);
        }
        // The construction always leaves a valid stratum (Christensen et
        // al. 2018, §5); tests/lowdiscrepancy.rs checks every set.
        assert!(!xs.is_empty() && !ys.is_empty(), "pmj02: no valid strata");
        let mut best = [0u32; 2];
        let mut best_dist = -1.0f64;
        for _ in 0..self.n_candidates {
            let sx = xs[self.rng.uniform_u32_below(xs.len() as u32) as usize];
            let sy = ys[self.rng.uniform_u32_below(ys.len() as u32) as usize];
            let jx = self.rng.uniform_u32();
            let jy = self.rng.uniform_u32();
            let p = [
                ((sx as u64) << (32 - k)) as u32 | ((jx as u64) >> k) as u32,
                ((sy as u64) << (32 - k)) as u32 | ((jy as u64) >> k) as u32,
            ];
            if self.n_candidates == 1 {
                best = p;
                break;
            }
            let d = self.nearest_distance_sq(p);
            if d > best_dist {
                best_dist = d;
                best = p;
            }
        }
        self.xs = xs;
        self.ys = ys;
        self.add(best);
    }

    /// Squared toroidal distance (in units of 2^-32) from `p` to the nearest
    /// sample, searching rings of grid cells outwards.
    fn nearest_distance_sq(&self, p: [u32; 2]) -> f64 {
        let dim = 1i64 << self.log2_dim;
        let cell = (1u64 << (32 - self.log2_dim)) as f64;
        let (cx, cy) = self.cell(p);
        let (cx, cy) = (cx as i64, cy as i64);
        let dist = |q: [u32; 2]| {
            let dx = p[0].wrapping_sub(q[0]) as i32 as f64;
            let dy = p[1].wrapping_sub(q[1]) as i32 as f64;
            dx * dx + dy * dy
        };
        let mut best = f64::INFINITY;
        let visit = |x: i64, y: i64, best: &mut f64| {
            let (x, y) = (x.rem_euclid(dim), y.rem_euclid(dim));
            let s = self.grid[((y << self.log2_dim) | x) as usize];
            if s != 0 {
                *best = best.min(dist(self.samples[(s - 1) as usize]));
            }
        };
        visit(cx, cy, &mut best);
        let mut r = 1i64;
        while 2 * r - 1 < dim {
            for x in cx - r..=cx + r {
                visit(x, cy - r, &mut best);
                visit(x, cy + r, &mut best);
            }
            for y in cy - r + 1..cy + r {
                visit(cx - r, y, &mut best);
                visit(cx + r, y, &mut best);
            }
            // Anything unvisited is at least r cells away on some axis.
            let reach = r as f64 * cell;
            if best <= reach * reach {
                break;
            }
            r += 1;
        }
        best
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The ring search finds the true nearest sample on the torus.
    #[test]
    fn nearest_distance_is_brute_force_distance() {
        let mut g = Generator::new(300, 3, 1);
        let first = [g.rng.uniform_u32(), g.rng.uniform_u32()];
        g.add(first);
        let mut n = 1;
        let mut rng = Rng::with_sequence(99);
        while g.samples.len() < 256 {
            g.subdivide();
            for i in 0..n {
                let (cx, cy) = g.cell(g.samples[i]);
                g.new_sample(cx ^ 1, cy ^ 1);
            }
            g.subdivide();
            for pass in 0..2 {
                for i in 0..n {
                    let (cx, cy) = g.cell(g.samples[i]);
                    if pass == 0 {
                        g.new_sample(cx ^ 1, cy)
                    } else {
                        g.new_sample(cx, cy ^ 1)
                    }
                }
            }
            n *= 4;
            for _ in 0..50 {
                let p = [rng.uniform_u32(), rng.uniform_u32()];
                let brute = g
                    .samples
                    .iter()
                    .map(|q| {
                        let dx = p[0].wrapping_sub(q[0]) as i32 as f64;
                        let dy = p[1].wrapping_sub(q[1]) as i32 as f64;
                        dx * dx + dy * dy
                    })
                    .fold(f64::INFINITY, f64::min);
                assert_eq!(
                    g.nearest_distance_sq(p),
                    brute,
                    "{} samples",
                    g.samples.len()
                );
            }
        }
    }

    /// Every prefix of 2^k points of a small set is a (0,k,2)-net.
    #[test]
    fn small_sets_are_02_nets() {
        for seed in 0..4 {
            for cand in [1, BEST_CANDIDATES] {
                let pts = generate_pmj02bn(1024, seed, cand);
                for k in 0..=10u32 {
                    let n = 1usize << k;
                    for j in 0..=k {
                        let mut seen = vec![false; n];
                        for p in &pts[..n] {
                            let x = top_bits(p[0], k - j);
                            let y = top_bits(p[1], j);
                            let i = (y << (k - j)) | x;
                            assert!(!seen[i], "seed {seed} k {k} shape {j}");
                            seen[i] = true;
                        }
                    }
                }
            }
        }
    }
}
