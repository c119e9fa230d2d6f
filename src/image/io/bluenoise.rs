//! Blue-noise dither tiles for 8-bit output (pbrt-v4 `util/bluenoise.h`,
//! used by `QuantizePixelsToU256`).
//!
//! pbrt-v4 ships a table of 48 precomputed 128×128 blue-noise textures and
//! dithers channel `c` of pixel (x, y) with texture `c mod 48` at
//! `(x mod 128, y mod 128)`. Instead of carrying that table, we generate
//! [`N_TILES`] tiles of [`TILE`]×[`TILE`] once, on first use, with Ulichney's
//! void-and-cluster method (R. Ulichney, "The void-and-cluster method for
//! dither array generation", Proc. SPIE 1913, 1993):
//!
//! 1. an initial binary pattern of about 10 % ones, placed by a seeded
//!    SplitMix64 generator (one seed per tile), is relaxed by repeatedly
//!    moving the "tightest cluster" (the one with the highest Gaussian
//!    energy, σ = 1.5 pixels, on the torus) into the "largest void" (the
//!    zero with the lowest energy) until the move would undo itself;
//! 2. phase I ranks the initial ones by removing tightest clusters, giving
//!    ranks `ones − 1` down to 0;
//! 3. phases II and III rank the zeros by filling largest voids, giving
//!    ranks `ones` up to `N − 1`. (Ulichney's phase III looks for the
//!    tightest cluster of zeros; with a kernel that sums to a constant, that
//!    is the zero with the lowest energy of ones, so the two phases share
//!    one rule.)
//!
//! Ties go to the lowest index, so the tiles are deterministic. The value
//! of a pixel is `(rank + ½) / N`, uniform in (0, 1). `tests/image_io.rs`
//! checks that each tile is a permutation of the ranks and that its
//! low-frequency power is far below that of white noise.

use std::sync::OnceLock;

/// Tile side in pixels.
pub const TILE: usize = 64;
/// Number of distinct tiles (channel `c` uses tile `c mod N_TILES`).
pub const N_TILES: usize = 4;

const SIGMA: f64 = 1.5;
/// Kernel half-width on the torus; exp(−R²/2σ²) ≈ 2e-5 at R = 7.
const RADIUS: i32 = 7;

fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

struct Field {
    ones: Vec<bool>,
    energy: Vec<f64>,
    kernel: Vec<f64>,
}

impl Field {
    fn new() -> Field {
        let k = (2 * RADIUS + 1) as usize;
        let mut kernel = vec![0.0; k * k];
        for dy in -RADIUS..=RADIUS {
            for dx in -RADIUS..=RADIUS {
                let r2 = (dx * dx + dy * dy) as f64;
                kernel[(dy + RADIUS) as usize * k + (dx + RADIUS) as usize] = (-r2 / (2.0 * SIGMA * SIGMA)).exp();
            }
        }
        Field {
            ones: vec![false; TILE * TILE],
            energy: vec![0.0; TILE * TILE],
            kernel,
        }
    }

    fn toggle(&mut self, i: usize, on: bool) {
        if self.ones[i] == on {
            return;
        }
        self.ones[i] = on;
        let sign = if on { 1.0 } else { -1.0 };
        let (x, y) = ((i % TILE) as i32, (i / TILE) as i32);
        let k = (2 * RADIUS + 1) as usize;
        let t = TILE as i32;
        for dy in -RADIUS..=RADIUS {
            let yy = (y + dy).rem_euclid(t) as usize;
            for dx in -RADIUS..=RADIUS {
                let xx = (x + dx).rem_euclid(t) as usize;
                self.energy[yy * TILE + xx] += sign * self.kernel[(dy + RADIUS) as usize * k + (dx + RADIUS) as usize];
            }
        }
    }

    /// The one with the highest energy.
    fn tightest_cluster(&self) -> Option<usize> {
        let mut best: Option<(usize, f64)> = None;
        for (i, (&on, &e)) in self.ones.iter().zip(&self.energy).enumerate() {
            if on && best.is_none_or(|(_, b)| e > b) {
                best = Some((i, e));
            }
        }
        best.map(|b| b.0)
    }

    /// The zero with the lowest energy.
    fn largest_void(&self) -> Option<usize> {
        let mut best: Option<(usize, f64)> = None;
        for (i, (&on, &e)) in self.ones.iter().zip(&self.energy).enumerate() {
            if !on && best.is_none_or(|(_, b)| e < b) {
                best = Some((i, e));
            }
        }
        best.map(|b| b.0)
    }
}

/// One tile of ranks, row-major.
fn void_and_cluster(seed: u64) -> Vec<u32> {
    let n = TILE * TILE;
    let mut field = Field::new();
    let mut state = seed;
    let n_ones = n / 10;
    let mut placed = 0;
    while placed < n_ones {
        let i = (splitmix64(&mut state) % n as u64) as usize;
        if !field.ones[i] {
            field.toggle(i, true);
            placed += 1;
        }
    }
    // Relax the initial pattern (bounded, though it settles long before).
    for _ in 0..4 * n {
        let (Some(c), Some(_)) = (field.tightest_cluster(), field.largest_void()) else {
            break;
        };
        field.toggle(c, false);
        let Some(v) = field.largest_void() else { break };
        if v == c {
            field.toggle(c, true);
            break;
        }
        field.toggle(v, true);
    }
    let prototype = field.ones.clone();
    let proto_energy = field.energy.clone();
    let mut rank = vec![0u32; n];
    // Phase I: remove tightest clusters.
    let mut r = n_ones;
    while r > 0 {
        let Some(c) = field.tightest_cluster() else { break };
        r -= 1;
        rank[c] = r as u32;
        field.toggle(c, false);
    }
    // Phases II and III: fill largest voids.
    field.ones = prototype;
    field.energy = proto_energy;
    for r in n_ones..n {
        let Some(v) = field.largest_void() else { break };
        rank[v] = r as u32;
        field.toggle(v, true);
    }
    rank
}

/// The tiles as ranks, generated on first use.
pub fn tiles() -> &'static [Vec<u32>; N_TILES] {
    static TILES: OnceLock<[Vec<u32>; N_TILES]> = OnceLock::new();
    // Plain threads, not rayon: a rayon worker waiting inside this
    // initialiser could steal a task that calls `tiles()` again and block
    // on its own initialisation.
    TILES.get_or_init(|| {
        std::thread::scope(|s| {
            let handles: Vec<_> = (0..N_TILES)
                .map(|t| s.spawn(move || void_and_cluster(0x626c_7565_6e6f_6973 ^ (t as u64 + 1))))
                .collect();
            let mut it = handles.into_iter().map(|h| h.join().unwrap_or_default());
            std::array::from_fn(|_| it.next().unwrap_or_default())
        })
    })
}

/// The blue-noise value in (0, 1) for channel `c` at pixel (x, y) (pbrt-v4
/// `BlueNoise(c, p)`, with our tiles).
#[inline]
pub fn blue_noise(c: usize, x: usize, y: usize) -> f32 {
    let tile = &tiles()[c % N_TILES];
    let r = tile.get((y % TILE) * TILE + x % TILE).copied().unwrap_or(0);
    (r as f32 + 0.5) / (TILE * TILE) as f32
}
