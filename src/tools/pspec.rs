//! `pspec` (pbrt-v4 `cmd/pspec.cpp`, spec §1.4): the power spectrum of 2D
//! point sets, averaged over several sets, written as a one-channel float
//! EXR (`<base>.exr`, channel "power") and as its radial average
//! (`<base>.txt`, lines `i avg` for integer radii 1 to res/2 - 1, the
//! central spike left out).
//!
//! The spectrum at integer frequency (wx, wy), with the image centre as 0,
//! is |Σ_k exp(-2πi (wx·u_k + wy·v_k))|², summed over the sets and divided by
//! the total number of points, so that white noise has power 1.
//!
//! # Speed
//! pbrt-v4 evaluates a cosine and a sine for every (frequency, point) pair.
//! The exponential separates, exp(-2πi wx u) · exp(-2πi wy v), so here the
//! per-axis factors are tabulated once per set (in `f64`, rounded to `f32`)
//! and the transform becomes a complex matrix product, computed in `f32` in
//! blocks that stay in cache, in parallel over blocks of frequency rows.
//! Each value is summed by one task in a fixed order, so the output does
//! not depend on the number of threads.
//!
//! # Differences from pbrt-v4
//! * `--nsets` defaults to 4 for generated point sets, as pbrt-v4's help
//!   says; pbrt-v4's code defaults to 0, which means "until the input runs
//!   out" and so never ends for generated sets. The stdin and file sources
//!   still read every set available unless `--nsets` is given.
//! * `pmj02bn`: set `i` uses pbrt-v4's table `i mod 5`, as its help
//!   describes; pbrt-v4's code uses table 1 for every set. (Our tables are
//!   generated, see `util::pmj02`.)
//! * The spectrum is divided by the number of points actually used; pbrt-v4
//!   divides by `--npoints` even when `grid` and `stratified` round it down
//!   to a square.
//! * A partial point set at the end of stdin is an error once it has one
//!   point (pbrt-v4: two); `cwd.pts` files are read in name order (pbrt-v4:
//!   directory order) and its error names the right pattern.
//! * Bad values (`--npoints 0`, a resolution above 8191, `--nsets 0` with a
//!   generated source, which pbrt-v4 would loop on forever) are errors.
//!
//! Everything else follows pbrt-v4: each set `i` is generated with seed
//! `MixBits(i)` (as a 32-bit `int`), with pbrt-v4's point constructions, so
//! for the generated sources other than `pmj02bn` the points are pbrt-v4's
//! bit for bit.

use std::io::{Read, Write};
use std::path::{Path, PathBuf};

use crate::image::{Image, ImageMetadata};
use crate::samplers::{IndependentSampler, PaddedSobolSampler, StratifiedSampler, ZSobolSampler};
use crate::util::args::{Arg, ArgError, Args};
use crate::util::error::{print_error, print_warning, Reporter};
use crate::util::hash::mix_bits;
use crate::util::lowdiscrepancy::{
    is_power_of_2, log2_int, owen_scrambled_radical_inverse, radical_inverse,
    scrambled_radical_inverse, sobol_sample, DigitPermutation, OwenScrambler, RandomizeStrategy,
};
use crate::util::pmj02::{get_pmj02bn_sample, N_PMJ02BN_SAMPLES, N_PMJ02BN_SETS};
use crate::util::rng::Rng;

/// The largest `--resolution` accepted (the spectrum takes 16 bytes per
/// frequency while it is computed: 1 GB at this size).
pub const MAX_RESOLUTION: i32 = 8191;

const USAGE: &str = r#"usage: pspec <sampler> [<options...>]

Where <sampler> is one of:
    cwd.pts:         Each file named "pts-*" in the current directory is read to
                     find the sample values for a single point set. Files are
                     plain text and should just be whitespace-separated sample
                     values between 0 and 1.
    grid:            A regular grid of sample points, with floor(sqrt(npoints))
                     samples.
    halton:          The first two dimensions of the Halton sequence.
    halton.owen:     The first two dimensions of the Halton sequence, randomized
                     with Owen scrambling.
    halton.permutedigits:
                     The first two dimensions of the Halton sequence, randomized
                     using random digit permutations.
    independent:     Independent uniform random samples.
    lhs:             Latin hypercube sampling.
    pmj02bn:         Progressive multi-jittered (0,2) blue noise points. (Note:
                     pbrt uses precomputed tables for these and only has five;
                     set i uses table i mod 5, so nsets > 5 does not make sense
                     in this case.)
    sobol:           The first two dimensions of the Sobol' sequence.
    sobol.fastowen:  The first two dimensions of the Sobol' sequence, randomized
                     using a fast hashing approach that operates on all bits in
                     parallel.
    sobol.owen:      The first two dimensions of the Sobol' sequence, randomized
                     using Owen scrambling.
    sobol.permutedigits:
                     The first two dimensions of the Sobol' sequence, randomized
                     with bitwise permutations.
    sobol.z:         Randomized Morton z-curve Sobol' corresponding to the
                     ZSobolSampler.
    stdin.binary:    Sample values are read from standard input as binary 32-bit
                     floats. Multiple point sets may be provided by providing
                     successive point sets one after the previous.
    stdin.dat:       Sample values are read from standard input as plain text
                     numbers.  Multiple point sets may be provided by separating
                     them with a '#' character.
    stratified:      A grid of stratified sample points, with floor(sqrt(npoints))
                     in each dimension.

Options:
  --npoints <n>        Number of sample points to generate in each set.
                       (Default: 1024).
  --nsets <n>          Number of independent sets of sample points.
                       (Default: 4 for the generated point sets; all of them
                       for cwd.pts, stdin.binary and stdin.dat. pbrt-v4's
                       pspec documents 4 but defaults to "all of them" for
                       every source, so it never ends unless --nsets is
                       given; this one stops after 4.)
  --outbase <name>     Base filename to use for saving output.  The power
                       spectrum is saved in a file with the given name and an
                       ".exr" suffix, and its radial average is saved with a
                       ".txt" suffix.
                       (Default: <sampler>-<npoints>pts-<nsets>sets.)
  --resolution <res>   Resolution of image for power spectrum. (Default: 1500;
                       an even value is increased by one).

"#;

/// The point sources `pspec` knows, in its help's order.
pub const SOURCES: &[&str] = &[
    "cwd.pts",
    "grid",
    "halton",
    "halton.owen",
    "halton.permutedigits",
    "independent",
    "lhs",
    "pmj02bn",
    "sobol",
    "sobol.fastowen",
    "sobol.owen",
    "sobol.permutedigits",
    "sobol.z",
    "stdin.binary",
    "stdin.dat",
    "stratified",
];

/// True for the sources that read their points rather than generate them.
pub fn is_input_source(name: &str) -> bool {
    matches!(name, "cwd.pts" | "stdin.binary" | "stdin.dat")
}

/// pbrt-v4's seed for set `set_index`: `Options->seed = MixBits(i)`,
/// stored in an `int`.
pub fn set_seed(set_index: i32) -> i32 {
    mix_bits(set_index as i64 as u64) as u32 as i32
}

/// Set `set_index` of a generated point source (not the stdin and file
/// sources), as pbrt-v4's `GenerateSamples` makes it. Errors are pbrt-v4's
/// messages.
pub fn generate_points(name: &str, n_points: i32, set_index: i32) -> Result<Vec<[f32; 2]>, String> {
    let n = n_points.max(0);
    let seed = set_seed(set_index);
    // pbrt-v4's RNG(Options->seed, iter): the seed (sign-extended) picks the
    // stream, the set index the offset.
    let stream_rng = || Rng::with_sequence_offset(seed as i64 as u64, set_index as i64 as u64);
    let mut points = Vec::with_capacity(n as usize);
    let mut silent = Reporter::silent();
    match name {
        "grid" => {
            let s = (n as f64).sqrt() as i32;
            for i in 0..s {
                for j in 0..s {
                    points.push([i as f32 / s as f32, j as f32 / s as f32]);
                }
            }
        }
        "lhs" => {
            let mut rng = stream_rng();
            for i in 0..n {
                // g++ evaluates the two constructor arguments right to left.
                let y = (i as f32 + rng.uniform_f32()) / n as f32;
                let x = (i as f32 + rng.uniform_f32()) / n as f32;
                points.push([x, y]);
            }
            for i in 0..n {
                let other = i + rng.uniform_u32_below((n - i) as u32) as i32;
                let t = points[i as usize][0];
                points[i as usize][0] = points[other as usize][0];
                points[other as usize][0] = t;
            }
        }
        "halton" => {
            for i in 0..n {
                points.push([radical_inverse(0, i as u64), radical_inverse(1, i as u64)]);
            }
        }
        "halton.permutedigits" => {
            let mut rng = stream_rng();
            let perm2 = DigitPermutation::new(2, rng.uniform_u32());
            let perm3 = DigitPermutation::new(3, rng.uniform_u32());
            for i in 0..n {
                points.push([
                    scrambled_radical_inverse(0, i as u64, &perm2),
                    scrambled_radical_inverse(1, i as u64, &perm3),
                ]);
            }
        }
        "halton.owen" => {
            let mut rng = stream_rng();
            let r = [rng.uniform_u32(), rng.uniform_u32()];
            for i in 0..n {
                points.push([
                    sobol_sample(i as u64, 0, OwenScrambler(r[0])),
                    owen_scrambled_radical_inverse(1, i as u64, r[1]),
                ]);
            }
        }
        "sobol.z" => {
            if !is_power_of_2(n as i64) {
                return Err("Must use power of 2 points for \"sobol.z\".".into());
            }
            let side = 1i32 << (log2_int(n as u64) / 2);
            let spp = n / (side * side);
            let mut s = ZSobolSampler::new(
                spp,
                [side, side],
                RandomizeStrategy::Owen,
                seed,
                &mut silent,
            );
            for y in 0..side {
                for x in 0..side {
                    // As pbrt-v4: the pixel's points are successive
                    // dimensions of its sample 0.
                    s.start_pixel_sample([x, y], 0, 0);
                    for _ in 0..spp {
                        let u = s.get_2d();
                        points.push([
                            (x as f32 + u[0]) / side as f32,
                            (y as f32 + u[1]) / side as f32,
                        ]);
                    }
                }
            }
        }
        "pmj02bn" => {
            if n as usize > N_PMJ02BN_SAMPLES {
                return Err(format!(
                    "PMJ02BNSampler only supports up to {} samples per pixel",
                    N_PMJ02BN_SAMPLES
                ));
            }
            let table = set_index.rem_euclid(N_PMJ02BN_SETS as i32);
            for i in 0..n {
                points.push(get_pmj02bn_sample(table, i));
            }
        }
        "independent" => {
            let mut s = IndependentSampler::new(n, seed);
            for i in 0..n {
                s.start_pixel_sample([0, 0], i, 0);
                points.push(s.get_2d());
            }
        }
        "stratified" => {
            let side = (n as f64).sqrt() as i32;
            let mut s = StratifiedSampler::new(side.max(1), side.max(1), true, seed);
            for i in 0..side * side {
                s.start_pixel_sample([0, 0], i, 0);
                points.push(s.get_2d());
            }
        }
        "sobol" | "sobol.permutedigits" | "sobol.fastowen" | "sobol.owen" => {
            let r = match name {
                "sobol" => RandomizeStrategy::None,
                "sobol.permutedigits" => RandomizeStrategy::PermuteDigits,
                "sobol.fastowen" => RandomizeStrategy::FastOwen,
                _ => RandomizeStrategy::Owen,
            };
            let mut s = PaddedSobolSampler::new(n, r, seed, &mut silent);
            for i in 0..n {
                s.start_pixel_sample([0, 0], i, 0);
                points.push(s.get_2d());
            }
        }
        _ => return Err(format!("{}: sampler unknown", name)),
    }
    Ok(points)
}

// ---- the transform ------------------------------------------------------

/// Columns per block of the matrix product (the tables are padded to it).
const CHUNK: usize = 64;
/// Frequency rows per task.
const ROWS: usize = 8;
/// Points transformed together (bounds the per-axis tables' memory).
pub const POINT_BLOCK: usize = 2048;

/// The power spectrum accumulated over point sets (`res` × `res`, row-major,
/// frequency (x - res/2, y - res/2) at pixel (x, y)).
#[derive(Clone, Debug)]
pub struct PowerSpectrum {
    res: usize,
    sum: Vec<f64>,
    n_points: u64,
    n_sets: u32,
}

/// `exp(-2πi w u)` for w = -c..res-c, as (re, im) rows, computed in f64.
fn axis_factors(u: f32, res: usize, padded: usize, re: &mut [f32], im: &mut [f32]) {
    let c = (res / 2) as i64;
    for x in 0..padded {
        if x >= res {
            re[x] = 0.0;
            im[x] = 0.0;
            continue;
        }
        let w = x as i64 - c;
        // Reduce the phase w·u to [0, 1) first: w·u is exact in f64.
        let t = (w as f64 * u as f64).rem_euclid(1.0);
        let (s, co) = (-2.0 * std::f64::consts::PI * t).sin_cos();
        re[x] = co as f32;
        im[x] = s as f32;
    }
}

impl PowerSpectrum {
    /// An empty spectrum of `res` × `res` frequencies (`res` ≥ 1).
    pub fn new(res: usize) -> PowerSpectrum {
        let res = res.max(1);
        PowerSpectrum {
            res,
            sum: vec![0.0; res * res],
            n_points: 0,
            n_sets: 0,
        }
    }

    pub fn resolution(&self) -> usize {
        self.res
    }

    pub fn n_sets(&self) -> u32 {
        self.n_sets
    }

    pub fn n_points(&self) -> u64 {
        self.n_points
    }

    /// Adds one point set's |F|², in parallel over the current rayon pool.
    /// Points are taken [`POINT_BLOCK`] at a time, so memory stays at the
    /// transform (res² complex values) plus one block's tables; each
    /// frequency still sums its terms in point order.
    pub fn add_set(&mut self, points: &[[f32; 2]]) {
        use rayon::prelude::*;
        let res = self.res;
        self.n_points += points.len() as u64;
        self.n_sets += 1;
        if points.is_empty() {
            return;
        }
        let padded = res.div_ceil(CHUNK) * CHUNK;
        // The transform F, row-major over (y, x), carried across blocks.
        let mut f_re = vec![0.0f32; res * res];
        let mut f_im = vec![0.0f32; res * res];
        for block in points.chunks(POINT_BLOCK) {
            let n = block.len();
            // ex[p][x] for the x axis (one padded row per point), ey[y][p].
            let mut ex_re = vec![0.0f32; n * padded];
            let mut ex_im = vec![0.0f32; n * padded];
            ex_re
                .par_chunks_mut(padded)
                .zip(ex_im.par_chunks_mut(padded))
                .zip(block.par_iter())
                .for_each(|((re, im), p)| axis_factors(p[0], res, padded, re, im));
            let mut ey_re = vec![0.0f32; res * n];
            let mut ey_im = vec![0.0f32; res * n];
            {
                let mut t_re = vec![0.0f32; n * padded];
                let mut t_im = vec![0.0f32; n * padded];
                t_re.par_chunks_mut(padded)
                    .zip(t_im.par_chunks_mut(padded))
                    .zip(block.par_iter())
                    .for_each(|((re, im), p)| axis_factors(p[1], res, padded, re, im));
                ey_re
                    .par_chunks_mut(n)
                    .zip(ey_im.par_chunks_mut(n))
                    .enumerate()
                    .for_each(|(y, (re, im))| {
                        for p in 0..n {
                            re[p] = t_re[p * padded + y];
                            im[p] = t_im[p * padded + y];
                        }
                    });
            }
            let tables = Tables {
                ex_re: &ex_re,
                ex_im: &ex_im,
                ey_re: &ey_re,
                ey_im: &ey_im,
                n,
                res,
                padded,
            };
            f_re.par_chunks_mut(ROWS * res)
                .zip(f_im.par_chunks_mut(ROWS * res))
                .enumerate()
                .for_each(|(row_block, (fr, fi))| {
                    accumulate_rows(&tables, row_block * ROWS, fr, fi)
                });
        }
        self.sum
            .par_chunks_mut(res)
            .zip(f_re.par_chunks(res).zip(f_im.par_chunks(res)))
            .for_each(|(out, (re, im))| {
                for ((o, &r), &i) in out.iter_mut().zip(re).zip(im) {
                    let (r, i) = (r as f64, i as f64);
                    *o += r * r + i * i;
                }
            });
    }

    /// The spectrum divided by the number of points added (pbrt-v4's
    /// normalisation), as `f32`.
    pub fn normalized(&self) -> Vec<f32> {
        let scale = if self.n_points == 0 {
            0.0
        } else {
            1.0 / self.n_points as f64
        };
        self.sum.iter().map(|&v| (v * scale) as f32).collect()
    }
}

/// One block of points' per-axis factors.
struct Tables<'a> {
    ex_re: &'a [f32],
    ex_im: &'a [f32],
    ey_re: &'a [f32],
    ey_im: &'a [f32],
    n: usize,
    res: usize,
    padded: usize,
}

/// Adds the block's terms to F for rows y0.. (as many as `f_re` holds).
fn accumulate_rows(t: &Tables, y0: usize, f_re: &mut [f32], f_im: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU supports AVX2 (checked just above). The
            // kernel does the same separately rounded multiplies and adds
            // either way (no FMA), so the results are identical.
            unsafe { accumulate_rows_avx2(t, y0, f_re, f_im) };
            return;
        }
    }
    accumulate_rows_generic(t, y0, f_re, f_im);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn accumulate_rows_avx2(t: &Tables, y0: usize, f_re: &mut [f32], f_im: &mut [f32]) {
    accumulate_rows_generic(t, y0, f_re, f_im);
}

#[inline(always)]
fn accumulate_rows_generic(t: &Tables, y0: usize, f_re: &mut [f32], f_im: &mut [f32]) {
    // ROWS × CHUNK complex accumulators stay in L1 while the points stream
    // by; each accumulator sums the points in order.
    let (n, res, padded) = (t.n, t.res, t.padded);
    let rows = (f_re.len() / res).min(ROWS);
    let mut a = [0.0f32; ROWS];
    let mut b = [0.0f32; ROWS];
    for x0 in (0..res).step_by(CHUNK) {
        let width = CHUNK.min(res - x0);
        let mut acc_re = [[0.0f32; CHUNK]; ROWS];
        let mut acc_im = [[0.0f32; CHUNK]; ROWS];
        for r in 0..rows {
            acc_re[r][..width].copy_from_slice(&f_re[r * res + x0..r * res + x0 + width]);
            acc_im[r][..width].copy_from_slice(&f_im[r * res + x0..r * res + x0 + width]);
        }
        for p in 0..n {
            let o = p * padded + x0;
            let (Some(xr), Some(xi)) = (t.ex_re.get(o..o + CHUNK), t.ex_im.get(o..o + CHUNK))
            else {
                continue;
            };
            let (Ok(xr), Ok(xi)) = (<&[f32; CHUNK]>::try_from(xr), <&[f32; CHUNK]>::try_from(xi))
            else {
                continue;
            };
            for r in 0..ROWS {
                a[r] = if r < rows {
                    t.ey_re[(y0 + r) * n + p]
                } else {
                    0.0
                };
                b[r] = if r < rows {
                    t.ey_im[(y0 + r) * n + p]
                } else {
                    0.0
                };
            }
            for r in 0..ROWS {
                let (ar, ai) = (&mut acc_re[r], &mut acc_im[r]);
                let (a, b) = (a[r], b[r]);
                for c in 0..CHUNK {
                    ar[c] += a * xr[c] - b * xi[c];
                    ai[c] += a * xi[c] + b * xr[c];
                }
            }
        }
        for r in 0..rows {
            f_re[r * res + x0..r * res + x0 + width].copy_from_slice(&acc_re[r][..width]);
            f_im[r * res + x0..r * res + x0 + width].copy_from_slice(&acc_im[r][..width]);
        }
    }
}

/// pbrt-v4's radial average: integer-radius buckets `floor(sqrt(dx² +
/// dy²))` about the centre, the centre left out, for radii 1 to res/2 - 1.
pub fn radial_average(spectrum: &[f32], res: usize) -> Vec<(usize, f64)> {
    let half = res / 2;
    let c = (res / 2) as i64;
    let mut sum = vec![0.0f64; half];
    let mut count = vec![0u64; half];
    for y in 0..res {
        for x in 0..res {
            let (dx, dy) = ((x as i64 - c).abs(), (y as i64 - c).abs());
            if dx == 0 && dy == 0 {
                continue;
            }
            let bucket = ((dx * dx + dy * dy) as f64).sqrt() as usize;
            if bucket >= half {
                continue;
            }
            sum[bucket] += spectrum[y * res + x] as f64;
            count[bucket] += 1;
        }
    }
    (1..half)
        .map(|i| {
            (
                i,
                if count[i] == 0 {
                    0.0
                } else {
                    sum[i] / count[i] as f64
                },
            )
        })
        .collect()
}

/// The `.txt` file's text: `i avg` per line, the average with `%f`.
pub fn radial_average_text(avg: &[(usize, f64)]) -> String {
    let mut s = String::new();
    for (i, v) in avg {
        s += &format!("{} {:.6}\n", i, v);
    }
    s
}

// ---- point input --------------------------------------------------------

/// Where point sets come from.
enum Input<'a> {
    Generated(String),
    StdinBinary(&'a mut dyn Read),
    StdinDat { chunks: Vec<String>, next: usize },
    CwdPts { files: Vec<PathBuf>, next: usize },
}

/// Reads up to `2 * n` floats (native little-endian f32 pairs).
fn read_binary_set(r: &mut dyn Read, n: usize) -> Result<Option<Vec<[f32; 2]>>, String> {
    let mut points = Vec::with_capacity(n);
    let mut buf = [0u8; 8];
    for i in 0..n {
        let mut got = 0;
        while got < 8 {
            match r.read(&mut buf[got..]) {
                Ok(0) => break,
                Ok(k) => got += k,
                Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
                Err(e) => return Err(format!("standard input: {}", e)),
            }
        }
        if got < 8 {
            if i > 0 {
                return Err(format!(
                    "Partial point set provided in standard input: have {} points at EOF.",
                    i
                ));
            }
            return Ok(None);
        }
        points.push([
            f32::from_le_bytes([buf[0], buf[1], buf[2], buf[3]]),
            f32::from_le_bytes([buf[4], buf[5], buf[6], buf[7]]),
        ]);
    }
    Ok(Some(points))
}

/// The first `n` points of whitespace-separated text, `Ok(None)` when the
/// text holds no number at all, and how many points it held if too few.
fn parse_text_points(text: &str, n: usize) -> Result<Result<Vec<[f32; 2]>, usize>, String> {
    let mut values = Vec::with_capacity(2 * n);
    for tok in text.split_ascii_whitespace() {
        if values.len() == 2 * n {
            break;
        }
        match tok.parse::<f32>() {
            Ok(v) => values.push(v),
            Err(_) => return Err(format!("\"{}\": not a number", tok)),
        }
    }
    if values.len() < 2 * n {
        return Ok(Err(values.len() / 2));
    }
    Ok(Ok(values.chunks_exact(2).map(|c| [c[0], c[1]]).collect()))
}

impl Input<'_> {
    /// The next set, `None` when the input has run out.
    fn next_set(
        &mut self,
        n: usize,
        set_index: i32,
        err: &mut dyn Write,
    ) -> Result<Option<Vec<[f32; 2]>>, String> {
        match self {
            Input::Generated(name) => generate_points(name, n as i32, set_index).map(Some),
            Input::StdinBinary(r) => read_binary_set(*r, n),
            Input::StdinDat { chunks, next } => {
                let Some(chunk) = chunks.get(*next) else {
                    return Ok(None);
                };
                *next += 1;
                match parse_text_points(chunk, n).map_err(|e| format!("standard input: {}", e))? {
                    Ok(p) => Ok(Some(p)),
                    Err(0) if chunk.trim().is_empty() => Ok(None),
                    Err(have) => Err(format!(
                        "Partial point set provided in standard input: have {} points at EOF.",
                        have
                    )),
                }
            }
            Input::CwdPts { files, next } => loop {
                let Some(file) = files.get(*next) else {
                    return Ok(None);
                };
                *next += 1;
                let text = std::fs::read_to_string(file)
                    .map_err(|_| format!("{}: unable to open file", file.display()))?;
                match parse_text_points(&text, n)
                    .map_err(|e| format!("{}: {}", file.display(), e))?
                {
                    Ok(p) => return Ok(Some(p)),
                    Err(have) => print_warning(
                        err,
                        &format!(
                            "{}: premature EOF. Read {} / {} points. Ignoring file.",
                            file.display(),
                            have,
                            n
                        ),
                    ),
                }
            },
        }
    }
}

/// The files `pts-*` in `dir`, in name order (named as pbrt-v4 names
/// them, `pts-...`, when `dir` is the current directory).
fn matching_files(dir: &Path) -> Result<Vec<PathBuf>, String> {
    let prefix = if dir == Path::new(".") {
        "pts-".to_string()
    } else {
        format!("{}/pts-", dir.display())
    };
    crate::util::file::matching_filenames(&prefix)
        .map(|v| v.into_iter().map(PathBuf::from).collect())
}

// ---- the command ----------------------------------------------------------

/// The parsed command line.
#[derive(Clone, Debug, PartialEq)]
pub struct PspecOptions {
    pub sampler: String,
    pub n_points: i32,
    /// `None`: the default (4 for generated sets, all for input sources).
    pub n_sets: Option<i32>,
    pub resolution: i32,
    pub outbase: Option<String>,
}

impl Default for PspecOptions {
    fn default() -> Self {
        PspecOptions {
            sampler: String::new(),
            n_points: 1024,
            n_sets: None,
            resolution: 1500,
            outbase: None,
        }
    }
}

/// What `pspec` produced.
#[derive(Clone, Debug)]
pub struct PspecResult {
    pub base: String,
    pub resolution: usize,
    pub n_sets: u32,
    /// The normalised spectrum (res × res, row-major).
    pub spectrum: Vec<f32>,
    /// (radius, average power) for radii 1 to res/2 - 1.
    pub radial: Vec<(usize, f64)>,
}

fn usage(err: &mut dyn Write, msg: &str) {
    let _ = writeln!(err);
    if !msg.is_empty() {
        let _ = writeln!(err, "pspec: {}\n", msg);
    }
    let _ = write!(err, "{}", USAGE);
}

enum Parsed {
    Run(PspecOptions),
    Exit(i32),
}

fn parse_args(args: &[String], err: &mut dyn Write) -> Parsed {
    if args.is_empty() {
        usage(err, "");
        return Parsed::Exit(1);
    }
    let mut o = PspecOptions::default();
    let mut nsets: i32 = -1;
    let mut outbase = String::new();
    let mut a = Args::new(args.iter().cloned());
    let res: Result<Option<i32>, ArgError> = (|| {
        while let Some(arg) = a.next() {
            match arg {
                Arg::Option(_) => {
                    if a.set("npoints", &mut o.n_points)?
                        || a.set("resolution", &mut o.resolution)?
                        || a.set("outbase", &mut outbase)?
                        || a.set("nsets", &mut nsets)?
                    {
                    } else if o.sampler.is_empty() {
                        // pbrt-v4: any other option before the sampler name
                        // (--help among them) prints the usage, status 0.
                        usage(err, "");
                        return Ok(Some(0));
                    } else {
                        usage(err, &format!("unknown argument \"{}\"", a.current()));
                        return Ok(Some(1));
                    }
                }
                Arg::Positional(s) => {
                    if o.sampler.is_empty() {
                        o.sampler = s;
                    } else {
                        usage(err, &format!("unknown argument \"{}\"", s));
                        return Ok(Some(1));
                    }
                }
            }
        }
        Ok(None)
    })();
    match res {
        Err(e) => {
            usage(err, &e.to_string());
            return Parsed::Exit(1);
        }
        Ok(Some(code)) => return Parsed::Exit(code),
        Ok(None) => {}
    }
    if o.sampler.is_empty() {
        usage(err, "Must specify name of sampler.\n");
        return Parsed::Exit(1);
    }
    if nsets >= 0 {
        o.n_sets = Some(nsets);
    }
    if !outbase.is_empty() {
        o.outbase = Some(outbase);
    }
    Parsed::Run(o)
}

/// Computes the averaged spectrum for `o`, reading input sources from
/// `stdin` and `cwd`. Warnings go to `err`. Does not write files.
pub fn compute(
    o: &PspecOptions,
    stdin: &mut dyn Read,
    cwd: &Path,
    err: &mut dyn Write,
) -> Result<PspecResult, String> {
    if o.n_points < 1 {
        return Err(format!(
            "--npoints: {} is not a positive number of points.",
            o.n_points
        ));
    }
    if o.resolution < 1 || o.resolution > MAX_RESOLUTION {
        return Err(format!(
            "--resolution: {} is not between 1 and {}.",
            o.resolution, MAX_RESOLUTION
        ));
    }
    if let Some(n) = o.n_sets {
        if n < 0 {
            return Err(format!("--nsets: {} is negative.", n));
        }
    }
    let name = o.sampler.as_str();
    if !SOURCES.contains(&name) {
        return Err(format!("{}: sampler unknown", name));
    }
    let res = (o.resolution | 1) as usize;
    let n = o.n_points as usize;
    let mut input = match name {
        "stdin.binary" => Input::StdinBinary(stdin),
        "stdin.dat" => {
            let mut text = String::new();
            stdin
                .read_to_string(&mut text)
                .map_err(|e| format!("standard input: {}", e))?;
            Input::StdinDat {
                chunks: text.split('#').map(str::to_string).collect(),
                next: 0,
            }
        }
        "cwd.pts" => {
            let files = matching_files(cwd)?;
            if files.is_empty() {
                return Err("No \"pts-*\" files found in current directory.".into());
            }
            Input::CwdPts { files, next: 0 }
        }
        _ => Input::Generated(name.to_string()),
    };
    // 0 (pbrt-v4's default) means "until the input runs out".
    let n_sets = o
        .n_sets
        .unwrap_or(if is_input_source(name) { 0 } else { 4 });
    if n_sets == 0 && !is_input_source(name) {
        return Err(
            "--nsets 0 (all sets) only makes sense for cwd.pts and the stdin sources.".into(),
        );
    }
    let progress = progress_bar(n_sets);
    let mut spectrum = PowerSpectrum::new(res);
    let mut set_index = 0i32;
    while let Some(points) = input.next_set(n, set_index, err)? {
        spectrum.add_set(&points);
        set_index += 1;
        progress.inc(1);
        if n_sets != 0 && set_index == n_sets {
            break;
        }
    }
    progress.finish_and_clear();
    let normalized = spectrum.normalized();
    let base = o
        .outbase
        .clone()
        .unwrap_or_else(|| format!("{}-{}pts-{}sets", name, o.n_points, spectrum.n_sets()));
    let radial = radial_average(&normalized, res);
    Ok(PspecResult {
        base,
        resolution: res,
        n_sets: spectrum.n_sets(),
        spectrum: normalized,
        radial,
    })
}

fn progress_bar(n_sets: i32) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if n_sets <= 1 || !std::io::stdout().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let b = indicatif::ProgressBar::with_draw_target(
        Some(n_sets as u64),
        indicatif::ProgressDrawTarget::stdout(),
    );
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("Analyzing: [{bar:40}]  ({elapsed}|{eta})")
    {
        b.set_style(style.progress_chars("+ "));
    }
    b
}

/// Writes `<base>.exr` and `<base>.txt` for a result (relative names are
/// taken relative to `cwd`).
pub fn write_outputs(r: &PspecResult, cwd: &Path) -> Result<(), String> {
    let base = cwd.join(&r.base);
    let exr = PathBuf::from(format!("{}.exr", base.display()));
    let txt = PathBuf::from(format!("{}.txt", base.display()));
    let res = r.resolution as i32;
    let image = Image::from_f32(r.spectrum.clone(), [res, res], &["power"])
        .ok_or_else(|| "internal error: spectrum size".to_string())?;
    crate::image::write(&image, &ImageMetadata::default(), &exr).map_err(|e| e.to_string())?;
    let text = radial_average_text(&r.radial);
    crate::util::file::write_atomically(&txt, |w| w.write_all(text.as_bytes()))
        .map_err(|_| format!("{}: could not open output file", txt.display()))?;
    Ok(())
}

/// `pspec` with its streams and working directory given (for tests).
pub fn run(args: &[String], stdin: &mut dyn Read, err: &mut dyn Write, cwd: &Path) -> i32 {
    let o = match parse_args(args, err) {
        Parsed::Run(o) => o,
        Parsed::Exit(code) => return code,
    };
    if !SOURCES.contains(&o.sampler.as_str()) {
        usage(err, &format!("{}: sampler unknown", o.sampler));
        return 1;
    }
    let result = match compute(&o, stdin, cwd, err) {
        Ok(r) => r,
        Err(e) => {
            print_error(err, &e);
            return 1;
        }
    };
    if let Err(e) = write_outputs(&result, cwd) {
        print_error(err, &e);
        return 1;
    }
    0
}

/// The `pspec` command line (`args` without the program name).
pub fn main(args: Vec<String>) -> i32 {
    let mut stdin = std::io::stdin().lock();
    let mut stderr = std::io::stderr();
    run(&args, &mut stdin, &mut stderr, Path::new("."))
}
