//! The low-discrepancy machinery (issue 5; spec §5 sampling_test
//! LowDiscrepancy / Sobol, hash_test, rng_test): net properties checked
//! against their definitions, radical inverses against direct digit
//! expansion, permutations, the pmj02bn tables, and the published Sobol'
//! and Halton values.

use pbrt::util::lowdiscrepancy::*;
use pbrt::util::pmj02::{generate_pmj02bn, pmj02bn_set, N_PMJ02BN_SAMPLES, N_PMJ02BN_SETS};
use pbrt::util::rng::Rng;
use pbrt::util::sobol_matrices::{sobol_matrices_32, N_SOBOL_DIMENSIONS, SOBOL_MATRIX_SIZE};

/// The interval of shape 2^j × 2^(k-j) holding the fixed-point point p.
fn interval(p: [u32; 2], k: u32, j: u32) -> usize {
    let x = ((p[0] as u64) >> (32 - j)) as usize;
    let y = ((p[1] as u64) >> (32 - (k - j))) as usize;
    (y << j) | x
}

/// Every elementary interval of area 2^-k holds exactly one of the points.
fn assert_net(points: &[[u32; 2]], k: u32, what: &str) {
    assert_eq!(points.len(), 1 << k);
    let mut seen = vec![false; 1 << k];
    for j in 0..=k {
        seen.iter_mut().for_each(|s| *s = false);
        for p in points {
            let i = interval(*p, k, j);
            assert!(
                !seen[i],
                "{what}: k = {k}, {} x {} intervals",
                1 << j,
                1 << (k - j)
            );
            seen[i] = true;
        }
    }
}

fn randomized(r: RandomizeStrategy, seed: u32, v: u32) -> u32 {
    match r {
        RandomizeStrategy::None => v,
        RandomizeStrategy::PermuteDigits => BinaryPermuteScrambler(seed).randomize(v),
        RandomizeStrategy::FastOwen => FastOwenScrambler(seed).randomize(v),
        RandomizeStrategy::Owen => OwenScrambler(seed).randomize(v),
    }
}

/// The (0,2)-sequence (Sobol' dimensions 0 and 1): the first 2^k points are
/// a (0,k,2)-net for every k up to 16, unrandomized and under each
/// randomization pbrt-v4 offers (XOR, hash-based Owen and Owen scrambling
/// are all nested digit scramblings, which preserve nets: Owen 1995).
/// Also every aligned block of 2^k points, as (0,2)-sequences guarantee.
#[test]
fn sobol_02_nets_up_to_2_16_points() {
    let n = 1usize << 16;
    for r in [
        RandomizeStrategy::None,
        RandomizeStrategy::PermuteDigits,
        RandomizeStrategy::FastOwen,
        RandomizeStrategy::Owen,
    ] {
        for seed in [0u32, 0x9e3779b9] {
            let (s0, s1) = (seed, pbrt::util::hash::mix_bits(seed as u64) as u32);
            let pts: Vec<[u32; 2]> = (0..n as u64)
                .map(|i| {
                    [
                        randomized(r, s0, sobol_bits(i, 0)),
                        randomized(r, s1, sobol_bits(i, 1)),
                    ]
                })
                .collect();
            for k in 0..=16 {
                assert_net(&pts[..1 << k], k, &format!("{:?}", r));
            }
            for k in [4, 9] {
                for block in [1usize, 3, 17] {
                    assert_net(
                        &pts[block << k..(block + 1) << k],
                        k,
                        &format!("{:?} block", r),
                    );
                }
            }
        }
    }
}

/// As pbrt-v4's sampler test does, on the float values (small k, where
/// rounding to f32 cannot move a point across an interval edge).
#[test]
fn sample_02_float_values_are_nets() {
    for scramble in [[0u32, 0], [0x12345678, 0xdeadbeef]] {
        for k in 0..=8u32 {
            let n = 1usize << k;
            for j in 0..=k {
                let (nx, ny) = ((1 << j) as f32, (1 << (k - j)) as f32);
                let mut seen = vec![false; n];
                for a in 0..n as u64 {
                    let u = sample_02(a, scramble);
                    assert!(u[0] < 1.0 && u[1] < 1.0);
                    let i = (u[1] * ny) as usize * (1 << j) + (u[0] * nx) as usize;
                    assert!(!seen[i]);
                    seen[i] = true;
                }
            }
        }
    }
    // van der Corput is the bit reversal; its scrambled form XORs it.
    assert_eq!(van_der_corput(1, 0), 0.5);
    assert_eq!(van_der_corput(3, 0), 0.75);
    assert_eq!(van_der_corput(0, 0x40000000), 0.25);
}

/// Each of the 1024 dimensions alone is a (0,1)-sequence: the first 2^k
/// values take each 2^-k interval once (the generator matrices are
/// triangular with unit diagonal).
#[test]
fn every_sobol_dimension_is_stratified() {
    for d in 0..N_SOBOL_DIMENSIONS {
        let mut seen = vec![false; 1 << 10];
        for a in 0..1u64 << 10 {
            let i = (sobol_bits(a, d) >> 22) as usize;
            assert!(!seen[i], "dimension {d}");
            seen[i] = true;
        }
    }
}

/// Published values: the first points of the Joe–Kuo Sobol' sequence in
/// dimensions 0–2 (as in Joe and Kuo's own tables, and SciPy's
/// `qmc.Sobol(d=3, scramble=False)`, which lists them in Gray-code order):
/// 0, (1/2, 1/2, 1/2), (1/4, 3/4, 3/4), (3/4, 1/4, 1/4), (3/8, 5/8, 1/8)
/// ... here in natural order (index bits select generator columns).
#[test]
fn sobol_first_points_match_published_values() {
    let expect: [[f32; 3]; 8] = [
        [0.0, 0.0, 0.0],
        [0.5, 0.5, 0.5],
        [0.25, 0.75, 0.75],
        [0.75, 0.25, 0.25],
        [0.125, 0.625, 0.375],
        [0.625, 0.125, 0.875],
        [0.375, 0.375, 0.625],
        [0.875, 0.875, 0.125],
    ];
    for (a, e) in expect.iter().enumerate() {
        for (d, &want) in e.iter().enumerate() {
            assert_eq!(
                sobol_sample(a as u64, d, NoRandomizer),
                want,
                "point {a} dimension {d}"
            );
        }
    }
    // pbrt-v4 sampling_test LowDiscrepancy.SobolFirstDimension: dimension 0
    // is the base-2 radical inverse.
    for a in 0..4096u64 {
        assert_eq!(sobol_sample(a, 0, NoRandomizer), radical_inverse(0, a));
    }
    assert_eq!(
        sobol_matrices_32().len(),
        N_SOBOL_DIMENSIONS * SOBOL_MATRIX_SIZE
    );
}

/// SobolIntervalToIndex enumerates, for each cell of a 2^m × 2^m grid, the
/// indices of the (0,2)-sequence points inside it: frame f's index lies in
/// the f-th block of 4^m indices, the cells of a block are a permutation,
/// and the point (in fixed point) falls in its cell. pbrt-v4's
/// Sobol.IntervalToIndex checks the float sample instead; so do we.
#[test]
fn sobol_interval_to_index_finds_the_pixel() {
    for m in 0..=6u32 {
        let res = 1i32 << m;
        for frame in 0..6u64 {
            let mut seen = std::collections::HashSet::new();
            for y in 0..res {
                for x in 0..res {
                    let i = sobol_interval_to_index(m, frame, [x, y]);
                    assert_eq!(i >> (2 * m), frame);
                    assert!(seen.insert(i));
                    if m > 0 {
                        assert_eq!((sobol_bits(i, 0) >> (32 - m)) as i32, x);
                        assert_eq!((sobol_bits(i, 1) >> (32 - m)) as i32, y);
                    }
                    let u = [
                        sobol_sample(i, 0, NoRandomizer),
                        sobol_sample(i, 1, NoRandomizer),
                    ];
                    for (c, p) in [x, y].iter().enumerate() {
                        let t = u[c] * res as f32;
                        assert!(
                            t >= *p as f32 && t <= (*p + 1) as f32,
                            "m {m} frame {frame} ({x}, {y})"
                        );
                    }
                }
            }
        }
    }
    // Large grids: a few random cells of a 2^20 grid.
    let mut rng = Rng::new();
    for _ in 0..200 {
        let p = [
            (rng.uniform_u32() >> 12) as i32,
            (rng.uniform_u32() >> 12) as i32,
        ];
        let frame = (rng.uniform_u32() % 1000) as u64;
        let i = sobol_interval_to_index(20, frame, p);
        assert_eq!((sobol_bits(i, 0) >> 12) as i32, p[0]);
        assert_eq!((sobol_bits(i, 1) >> 12) as i32, p[1]);
    }
}

/// Σ d_i b^-(i+1) over the base-b digits d_i of a, in f64.
fn direct_radical_inverse(
    mut a: u64,
    b: u64,
    digit: impl Fn(usize, u64) -> u64,
    n_digits: usize,
) -> f64 {
    let (mut v, mut scale) = (0.0f64, 1.0 / b as f64);
    for i in 0..n_digits {
        v += digit(i, a % b) as f64 * scale;
        a /= b;
        scale /= b as f64;
    }
    v
}

#[test]
fn radical_inverse_matches_direct_computation() {
    let mut rng = Rng::with_sequence(7);
    for base_index in (0..30).chain([100, 500, 999]) {
        let b = PRIMES[base_index] as u64;
        let check = |a: u64| {
            let got = radical_inverse(base_index, a) as f64;
            let want = direct_radical_inverse(a, b, |_, d| d, 64);
            // pbrt-v4 forms b^-n by n float multiplications, each rounding.
            let n_digits = (a as f64 + 1.0).log(b as f64).ceil() + 2.0;
            let tol = n_digits * f32::EPSILON as f64 * want + 1e-12;
            assert!(
                (got - want).abs() <= tol,
                "base {b}, a {a}: {got} vs {want}"
            );
            assert!(got < 1.0);
        };
        for a in 0..2000 {
            check(a);
        }
        for _ in 0..200 {
            check(rng.uniform_u64() >> 20);
        }
    }
    // Closed forms: base 2 and 3.
    assert_eq!(radical_inverse(0, 1), 0.5);
    assert_eq!(radical_inverse(0, 6), 0.375);
    assert_eq!(radical_inverse(1, 1), 1.0 / 3.0);
    // 5 = 12 in base 3, so its radical inverse is 0.21 (base 3) = 7/9.
    assert!((radical_inverse(1, 5) - 7.0 / 9.0).abs() < 1e-7);
}

#[test]
fn digit_permutations_are_permutations() {
    for seed in [0u32, 1, 0xabcdef] {
        for &b in PRIMES.iter().take(60).chain([PRIMES[999]].iter()) {
            let perm = DigitPermutation::new(b, seed);
            assert!(perm.n_digits() >= 1);
            for d in 0..perm.n_digits() {
                let mut seen = vec![false; b as usize];
                for v in 0..b {
                    let p = perm.permute(d, v);
                    assert!(
                        (0..b).contains(&p) && !seen[p as usize],
                        "base {b} digit {d}"
                    );
                    seen[p as usize] = true;
                }
            }
        }
    }
    // Different seeds give different permutations.
    assert_ne!(DigitPermutation::new(7, 1), DigitPermutation::new(7, 2));
}

#[test]
fn scrambled_radical_inverse_matches_direct_computation() {
    for base_index in [0usize, 1, 2, 5, 20, 200] {
        let b = PRIMES[base_index] as u64;
        let perm = DigitPermutation::new(b as i32, 42);
        let nd = perm.n_digits() as usize;
        for a in (0..3000u64).chain([123456789, 987654321]) {
            let got = scrambled_radical_inverse(base_index, a, &perm) as f64;
            let want =
                direct_radical_inverse(a, b, |i, d| perm.permute(i as i32, d as i32) as u64, nd);
            let tol = (nd as f64 + 2.0) * f32::EPSILON as f64;
            assert!((got - want).abs() <= tol, "base {b} a {a}: {got} vs {want}");
            assert!(got < 1.0);
        }
    }
}

/// Scrambled radical inverses keep the radical inverse's stratification:
/// the first b^k indices take each interval [j b^-k, (j+1) b^-k) once.
#[test]
fn scrambled_radical_inverses_are_stratified() {
    for base_index in [0usize, 1, 2, 3, 10] {
        let b = PRIMES[base_index] as usize;
        let perm = DigitPermutation::new(b as i32, 5);
        for k in 1..=3u32 {
            let n = b.pow(k);
            if n > 20000 {
                continue;
            }
            for f in [0, 1, 2] {
                let mut v: Vec<f64> = (0..n as u64)
                    .map(|a| match f {
                        0 => radical_inverse(base_index, a),
                        1 => scrambled_radical_inverse(base_index, a, &perm),
                        _ => owen_scrambled_radical_inverse(base_index, a, 0x1234567),
                    } as f64)
                    .collect();
                v.sort_by(|a, b| a.partial_cmp(b).unwrap());
                // One value per interval: the i-th smallest lies in the i-th
                // (allowing for float rounding at the edges).
                for (i, x) in v.iter().enumerate() {
                    let lo = i as f64 / n as f64 - 1e-6;
                    let hi = (i + 1) as f64 / n as f64 + 1e-6;
                    assert!(
                        *x >= lo && *x < hi,
                        "base {b} k {k} kind {f}: {x} not in interval {i}"
                    );
                }
            }
        }
    }
}

#[test]
fn all_radical_inverse_permutations() {
    let perms = compute_radical_inverse_permutations(3);
    assert_eq!(perms.len(), PRIME_TABLE_SIZE);
    for (p, &b) in perms.iter().zip(PRIMES.iter()) {
        assert_eq!(p.base(), b);
    }
}

/// pbrt-v4's BlueNoiseSample: over a 256 × 256 tile each of the 65536
/// values k / 65536 occurs once (each base-4 digit is permuted bijectively).
#[test]
fn blue_noise_sample_is_a_permutation_of_the_tile() {
    for instance in [0, 1, 7] {
        let mut seen = vec![false; 65536];
        for y in 0..256 {
            for x in 0..256 {
                let v = blue_noise_sample([x, y], instance);
                let k = (v * 65536.0) as usize;
                assert_eq!(k as f32 / 65536.0, v);
                assert!(!seen[k]);
                seen[k] = true;
            }
        }
        assert_eq!(
            blue_noise_sample([3, 4], instance),
            blue_noise_sample([259, 516], instance)
        );
    }
}

/// The pmj02bn tables: five sets of 65536 points; every prefix of 2^k
/// points is a (0,k,2)-net for k up to 16; prefixes of other lengths hold
/// at most one point per elementary interval of the next power of 2; and
/// points 2^k..2^(k+1) are a net of their own (Christensen et al.'s
/// balance, from the consistent sub-quadrant choice).
#[test]
fn pmj02bn_sets_are_progressive_02_sequences() {
    for s in 0..N_PMJ02BN_SETS {
        let pts = pmj02bn_set(s);
        assert_eq!(pts.len(), N_PMJ02BN_SAMPLES);
        for k in 0..=16 {
            assert_net(&pts[..1 << k], k, &format!("pmj02bn set {s}"));
        }
        for k in 1..=12 {
            assert_net(
                &pts[1 << k..2 << k],
                k,
                &format!("pmj02bn set {s} second half"),
            );
        }
        for n in [3usize, 5, 100, 1000, 3000] {
            let k = (n as u32).next_power_of_two().trailing_zeros();
            for j in 0..=k {
                let mut seen = vec![false; 1 << k];
                for p in &pts[..n] {
                    let i = interval(*p, k, j);
                    assert!(!seen[i], "set {s} prefix {n}");
                    seen[i] = true;
                }
            }
        }
    }
    // The sets differ, and generation is deterministic.
    assert_ne!(pmj02bn_set(0)[..16], pmj02bn_set(1)[..16]);
    assert_eq!(&generate_pmj02bn(4096, 2, 10)[..], &pmj02bn_set(2)[..4096]);
}

/// Best-candidate selection is what makes pmj02 "bn": it moves power away
/// from the low frequencies. Measured on 8 sets of 1024 points (mean power
/// over radii 1–16): 0.176 for pmj02, 0.159 for pmj02bn (`BEST_CANDIDATES`).
#[test]
fn pmj02bn_has_less_low_frequency_power_than_pmj02() {
    use pbrt::tools::pspec::{radial_average, PowerSpectrum};
    let low_power = |cand: usize| {
        let mut ps = PowerSpectrum::new(65);
        for seed in 100..108 {
            let pts: Vec<[f32; 2]> = generate_pmj02bn(1024, seed, cand)
                .iter()
                .map(|p| {
                    [
                        (p[0] as f64 / 4294967296.0) as f32,
                        (p[1] as f64 / 4294967296.0) as f32,
                    ]
                })
                .collect();
            ps.add_set(&pts);
        }
        let r = radial_average(&ps.normalized(), 65);
        let band: Vec<f64> = r
            .iter()
            .filter(|(i, _)| *i <= 16)
            .map(|(_, v)| *v)
            .collect();
        band.iter().sum::<f64>() / band.len() as f64
    };
    let (plain, bn) = (low_power(1), low_power(pbrt::util::pmj02::BEST_CANDIDATES));
    assert!(bn < plain * 0.95, "pmj02 {plain}, pmj02bn {bn}");
}
