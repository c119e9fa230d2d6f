//! Low-discrepancy machinery (pbrt-v4 `util/lowdiscrepancy.{h,cpp}` and the
//! bit tricks of `util/math.h` it needs; book chapter 8.6–8.7):
//!
//! * radical inverses over the [`PRIMES`] table, plain, with random digit
//!   permutations ([`DigitPermutation`], Faure's scrambling as in the book
//!   §8.6.2), and Owen-scrambled by hashing the digits above each digit
//!   ([`owen_scrambled_radical_inverse`], §8.6.3);
//! * Sobol' samples from the generator matrices of
//!   [`crate::util::sobol_matrices`], with the four randomizations of
//!   [`RandomizeStrategy`]: none, a random XOR ("permute digits" in base 2),
//!   Laine and Karras's fast hash-based Owen scrambling ("Stratified Sampling
//!   for Stochastic Transparency", 2011, as improved by Burley, "Practical
//!   Hash-based Owen Scrambling", JCGT 2020) and full Owen scrambling;
//! * the (0,2)-sequence (Sobol' dimensions 0 and 1) and van der Corput;
//! * [`sobol_interval_to_index`]: which sample indices of the (0,2)-sequence
//!   land in a given cell of a 2^m × 2^m grid (Grünschloss et al. 2010);
//! * [`permutation_element`] (Kensler, "Correlated Multi-Jittered
//!   Sampling", 2013), Morton encoding, and pbrt-v4's `BlueNoiseSample`.
//!
//! Every function reproduces pbrt-v4's arithmetic (the same `f32`
//! operations in the same order), so the values are pbrt-v4's bit for bit.

use crate::util::hash::{hash, mix_bits};
pub use crate::util::primes::{PRIMES, PRIME_TABLE_SIZE};
pub use crate::util::rng::ONE_MINUS_EPSILON;
use crate::util::sobol_matrices::{
    sobol_matrices_32, vdc_sobol_matrices, vdc_sobol_matrices_inv, MAX_VDC_LOG2_RESOLUTION,
    N_SOBOL_DIMENSIONS, SOBOL_MATRIX_SIZE,
};

/// How a low-discrepancy sequence is randomized (pbrt-v4 `RandomizeStrategy`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum RandomizeStrategy {
    None,
    PermuteDigits,
    FastOwen,
    Owen,
}

impl RandomizeStrategy {
    /// The scene-file spelling: `none`, `permutedigits`, `fastowen`, `owen`.
    pub fn from_name(name: &str) -> Option<RandomizeStrategy> {
        match name {
            "none" => Some(RandomizeStrategy::None),
            "permutedigits" => Some(RandomizeStrategy::PermuteDigits),
            "fastowen" => Some(RandomizeStrategy::FastOwen),
            "owen" => Some(RandomizeStrategy::Owen),
            _ => None,
        }
    }

    /// pbrt-v4's `ToString(RandomizeStrategy)`.
    pub fn name(self) -> &'static str {
        match self {
            RandomizeStrategy::None => "None",
            RandomizeStrategy::PermuteDigits => "PermuteDigits",
            RandomizeStrategy::FastOwen => "FastOwen",
            RandomizeStrategy::Owen => "Owen",
        }
    }
}

// ---- bit tricks (pbrt-v4 util/math.h) ----------------------------------

/// The `i`-th element of a random permutation of `0..l` chosen by `p`,
/// computed without storing the permutation (Kensler 2013, as pbrt-v4's
/// `PermutationElement`; cycle-walking over the next power of two).
#[inline]
pub fn permutation_element(mut i: u32, l: u32, p: u32) -> i32 {
    if l == 0 {
        return 0;
    }
    let mut w = l - 1;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    loop {
        i ^= p;
        i = i.wrapping_mul(0xe170893d);
        i ^= p >> 16;
        i ^= (i & w) >> 4;
        i ^= p >> 8;
        i = i.wrapping_mul(0x0929eb3f);
        i ^= p >> 23;
        i ^= (i & w) >> 1;
        i = i.wrapping_mul(1 | (p >> 27));
        i = i.wrapping_mul(0x6935fa69);
        i ^= (i & w) >> 11;
        i = i.wrapping_mul(0x74dcb303);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0x9e501cc3);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0xc860a3df);
        i &= w;
        i ^= i >> 5;
        if i < l {
            break;
        }
    }
    (i.wrapping_add(p) % l) as i32
}

/// Spreads the low 32 bits of `x` to the even bit positions.
#[inline]
pub fn left_shift2(mut x: u64) -> u64 {
    x &= 0xffffffff;
    x = (x ^ (x << 16)) & 0x0000ffff0000ffff;
    x = (x ^ (x << 8)) & 0x00ff00ff00ff00ff;
    x = (x ^ (x << 4)) & 0x0f0f0f0f0f0f0f0f;
    x = (x ^ (x << 2)) & 0x3333333333333333;
    x = (x ^ (x << 1)) & 0x5555555555555555;
    x
}

/// Morton code of (x, y): x in the even bits, y in the odd ones.
#[inline]
pub fn encode_morton2(x: u32, y: u32) -> u64 {
    (left_shift2(y as u64) << 1) | left_shift2(x as u64)
}

/// pbrt-v4 `Log2Int` for positive integers (floor); 0 for 0.
#[inline]
pub fn log2_int(v: u64) -> i32 {
    if v == 0 {
        0
    } else {
        63 - v.leading_zeros() as i32
    }
}

/// pbrt-v4 `Log4Int`: floor(log4 v).
#[inline]
pub fn log4_int(v: u64) -> i32 {
    log2_int(v) / 2
}

/// The smallest power of 2 at or above `v` (1 for 0).
#[inline]
pub fn round_up_pow2(v: u64) -> u64 {
    v.max(1).next_power_of_two()
}

/// The smallest power of 4 at or above `v`.
#[inline]
pub fn round_up_pow4(v: u64) -> u64 {
    let p = round_up_pow2(v);
    if p.trailing_zeros() % 2 == 1 {
        p << 1
    } else {
        p
    }
}

pub fn is_power_of_2(v: i64) -> bool {
    v > 0 && v & (v - 1) == 0
}

pub fn is_power_of_4(v: i64) -> bool {
    is_power_of_2(v) && v.trailing_zeros() % 2 == 0
}

// ---- radical inverses ---------------------------------------------------

/// Per-digit random permutations of `0..base` for
/// [`scrambled_radical_inverse`] (pbrt-v4 `DigitPermutation`): one for each
/// digit that can change an `f32` result.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DigitPermutation {
    base: i32,
    n_digits: i32,
    permutations: Vec<u16>,
}

impl DigitPermutation {
    /// Permutations for `base` (2 ≤ base < 65536) from `seed`: digit `d`'s
    /// permutation is chosen by `Hash(base, d, seed)`.
    pub fn new(base: i32, seed: u32) -> DigitPermutation {
        let base = base.clamp(2, 65535);
        // Digits while 1 - (base - 1) / base^n still rounds below 1 in f32.
        let inv_base = 1.0f32 / base as f32;
        let mut inv_base_m = 1.0f32;
        let mut n_digits = 0;
        while 1.0f32 - (base - 1) as f32 * inv_base_m < 1.0 {
            n_digits += 1;
            inv_base_m *= inv_base;
        }
        let mut permutations = Vec::with_capacity((n_digits * base) as usize);
        for digit_index in 0..n_digits {
            let dseed = hash(&(base, digit_index, seed)) as u32;
            for digit_value in 0..base {
                permutations
                    .push(permutation_element(digit_value as u32, base as u32, dseed) as u16);
            }
        }
        DigitPermutation {
            base,
            n_digits,
            permutations,
        }
    }

    pub fn base(&self) -> i32 {
        self.base
    }

    pub fn n_digits(&self) -> i32 {
        self.n_digits
    }

    /// The permuted value of digit `digit_index` (pbrt-v4 `Permute`).
    #[inline]
    pub fn permute(&self, digit_index: i32, digit_value: i32) -> i32 {
        let i = (digit_index * self.base + digit_value) as usize;
        self.permutations.get(i).copied().unwrap_or(0) as i32
    }
}

/// Digit permutations for every prime base (pbrt-v4
/// `ComputeRadicalInversePermutations`), computed in parallel (each base's
/// permutations depend only on the base and the seed).
pub fn compute_radical_inverse_permutations(seed: u32) -> Vec<DigitPermutation> {
    use rayon::prelude::*;
    PRIMES
        .par_iter()
        .map(|&p| DigitPermutation::new(p, seed))
        .collect()
}

/// The radical inverse of `a` in base `PRIMES[base_index]` (pbrt-v4
/// `RadicalInverse`): its digits mirrored about the radix point.
#[inline]
pub fn radical_inverse(base_index: usize, mut a: u64) -> f32 {
    let base = PRIMES[base_index.min(PRIME_TABLE_SIZE - 1)] as u64;
    // Stop before reversed_digits * base + digit could overflow.
    let limit = u64::MAX / base - base;
    let inv_base = 1.0f32 / base as f32;
    let mut inv_base_m = 1.0f32;
    let mut reversed_digits = 0u64;
    while a != 0 && reversed_digits < limit {
        let next = a / base;
        let digit = a - next * base;
        reversed_digits = reversed_digits * base + digit;
        inv_base_m *= inv_base;
        a = next;
    }
    (reversed_digits as f32 * inv_base_m).min(ONE_MINUS_EPSILON)
}

/// The index whose first `n_digits` base-`base` digits, reversed, are those
/// of `inverse` (pbrt-v4 `InverseRadicalInverse`).
#[inline]
pub fn inverse_radical_inverse(mut inverse: u64, base: u64, n_digits: i32) -> u64 {
    let mut index = 0u64;
    for _ in 0..n_digits {
        let digit = inverse % base;
        inverse /= base;
        index = index.wrapping_mul(base).wrapping_add(digit);
    }
    index
}

/// The radical inverse with each digit permuted by `perm` (pbrt-v4
/// `ScrambledRadicalInverse`). Digits past the last nonzero one are
/// permuted too (zero digits map to nonzero ones).
#[inline]
pub fn scrambled_radical_inverse(base_index: usize, mut a: u64, perm: &DigitPermutation) -> f32 {
    let base = PRIMES[base_index.min(PRIME_TABLE_SIZE - 1)] as u64;
    let limit = u64::MAX / base - base;
    let inv_base = 1.0f32 / base as f32;
    let mut inv_base_m = 1.0f32;
    let mut reversed_digits = 0u64;
    let mut digit_index = 0;
    while 1.0f32 - (base - 1) as f32 * inv_base_m < 1.0 && reversed_digits < limit {
        let next = a / base;
        let digit_value = (a - next * base) as i32;
        reversed_digits = reversed_digits * base + perm.permute(digit_index, digit_value) as u64;
        inv_base_m *= inv_base;
        digit_index += 1;
        a = next;
    }
    (inv_base_m * reversed_digits as f32).min(ONE_MINUS_EPSILON)
}

/// The radical inverse Owen-scrambled by `hash`: each digit is permuted by
/// a permutation chosen by hashing the digits before it (pbrt-v4
/// `OwenScrambledRadicalInverse`).
#[inline]
pub fn owen_scrambled_radical_inverse(base_index: usize, mut a: u64, hash: u32) -> f32 {
    let base = PRIMES[base_index.min(PRIME_TABLE_SIZE - 1)] as u64;
    let limit = u64::MAX / base - base;
    let inv_base = 1.0f32 / base as f32;
    let mut inv_base_m = 1.0f32;
    let mut reversed_digits = 0u64;
    while 1.0f32 - inv_base_m < 1.0 && reversed_digits < limit {
        let next = a / base;
        let digit_value = (a - next * base) as u32;
        let digit_hash = mix_bits(hash as u64 ^ reversed_digits) as u32;
        let digit_value = permutation_element(digit_value, base as u32, digit_hash) as u64;
        reversed_digits = reversed_digits * base + digit_value;
        inv_base_m *= inv_base;
        a = next;
    }
    (inv_base_m * reversed_digits as f32).min(ONE_MINUS_EPSILON)
}

// ---- Sobol' ---------------------------------------------------------------

/// A scrambling applied to a 32-bit Sobol' value before it becomes a float.
pub trait SobolRandomizer {
    fn randomize(&self, v: u32) -> u32;
}

/// No randomization (pbrt-v4 `NoRandomizer`).
#[derive(Clone, Copy, Debug, Default)]
pub struct NoRandomizer;

impl SobolRandomizer for NoRandomizer {
    #[inline]
    fn randomize(&self, v: u32) -> u32 {
        v
    }
}

/// XOR with a random value: a random permutation of each binary digit that
/// does not depend on the other digits (pbrt-v4 `BinaryPermuteScrambler`).
#[derive(Clone, Copy, Debug)]
pub struct BinaryPermuteScrambler(pub u32);

impl SobolRandomizer for BinaryPermuteScrambler {
    #[inline]
    fn randomize(&self, v: u32) -> u32 {
        self.0 ^ v
    }
}

/// Hash-based Owen scrambling of all bits at once (pbrt-v4
/// `FastOwenScrambler`): in bit-reversed order, each bit is changed only by
/// bits below it, the Laine–Karras property.
#[derive(Clone, Copy, Debug)]
pub struct FastOwenScrambler(pub u32);

impl SobolRandomizer for FastOwenScrambler {
    #[inline]
    fn randomize(&self, v: u32) -> u32 {
        let seed = self.0;
        let mut v = v.reverse_bits();
        v ^= v.wrapping_mul(0x3d20adea);
        v = v.wrapping_add(seed);
        v = v.wrapping_mul((seed >> 16) | 1);
        v ^= v.wrapping_mul(0x05526c56);
        v ^= v.wrapping_mul(0x53a22864);
        v.reverse_bits()
    }
}

/// Full Owen scrambling: bit `b` (from the top) is flipped by a hash of
/// the `b` bits above it (pbrt-v4 `OwenScrambler`).
#[derive(Clone, Copy, Debug)]
pub struct OwenScrambler(pub u32);

impl SobolRandomizer for OwenScrambler {
    #[inline]
    fn randomize(&self, mut v: u32) -> u32 {
        let seed = self.0;
        if seed & 1 != 0 {
            v ^= 1 << 31;
        }
        for b in 1..32 {
            let mask = (!0u32) << (32 - b);
            if (mix_bits(((v & mask) ^ seed) as u64) as u32) & (1u32 << b) != 0 {
                v ^= 1u32 << (31 - b);
            }
        }
        v
    }
}

/// The product of a generator matrix and the bits of `a` over GF(2)
/// (pbrt-v4 `MultiplyGenerator`).
#[inline]
pub fn multiply_generator(c: &[u32], mut a: u32) -> u32 {
    let mut v = 0u32;
    let mut i = 0;
    while a != 0 && i < c.len() {
        if a & 1 != 0 {
            v ^= c[i];
        }
        a >>= 1;
        i += 1;
    }
    v
}

/// The 32-bit Sobol' value of sample `a` in `dimension`, before
/// randomization. Index bits past the 52 the matrices cover are ignored.
/// The result is the matrix-vector product over GF(2); dimensions 0 and 1,
/// which every sampler uses most, take closed forms of their matrices.
#[inline]
pub fn sobol_bits(a: u64, dimension: usize) -> u32 {
    match dimension {
        // The identity: van der Corput.
        0 => (a as u32).reverse_bits(),
        1 if a >> 32 == 0 => pascal_bits(a as u32),
        _ => {
            let dim = dimension.min(N_SOBOL_DIMENSIONS - 1);
            let cols = &sobol_matrices_32()[dim * SOBOL_MATRIX_SIZE..(dim + 1) * SOBOL_MATRIX_SIZE];
            let mut a = a & ((1u64 << SOBOL_MATRIX_SIZE) - 1);
            let mut v = 0u32;
            while a != 0 {
                v ^= cols[a.trailing_zeros() as usize];
                a &= a - 1;
            }
            v
        }
    }
}

/// Dimension 1's product for a 32-bit index: the Pascal matrix mod 2 has
/// row r, column j set when r ⊆ j (Lucas), so row r is the XOR of the index
/// bits at supersets of r, a superset transform done bit-parallel in five
/// steps; row r is bit 31 - r of the result.
#[inline]
fn pascal_bits(a: u32) -> u32 {
    let mut y = a;
    y ^= (y >> 1) & 0x55555555;
    y ^= (y >> 2) & 0x33333333;
    y ^= (y >> 4) & 0x0f0f0f0f;
    y ^= (y >> 8) & 0x00ff00ff;
    y ^= (y >> 16) & 0x0000ffff;
    y.reverse_bits()
}

/// Sample `a` of the Sobol' sequence in `dimension`, randomized, as a float
/// in [0, 1) (pbrt-v4 `SobolSample`).
#[inline]
pub fn sobol_sample<R: SobolRandomizer>(a: u64, dimension: usize, randomizer: R) -> f32 {
    let v = randomizer.randomize(sobol_bits(a, dimension));
    (v as f32 * (1.0 / 4294967296.0)).min(ONE_MINUS_EPSILON)
}

/// The van der Corput sequence (Sobol' dimension 0) XOR-scrambled.
#[inline]
pub fn van_der_corput(a: u32, scramble: u32) -> f32 {
    ((a.reverse_bits() ^ scramble) as f32 * (1.0 / 4294967296.0)).min(ONE_MINUS_EPSILON)
}

/// Point `a` of the (0,2)-sequence (Sobol' dimensions 0 and 1), each
/// coordinate XOR-scrambled: every block of 2^k points aligned at a multiple
/// of 2^k is a (0,k,2)-net, scrambled or not.
#[inline]
pub fn sample_02(a: u64, scramble: [u32; 2]) -> [f32; 2] {
    [
        sobol_sample(a, 0, BinaryPermuteScrambler(scramble[0])),
        sobol_sample(a, 1, BinaryPermuteScrambler(scramble[1])),
    ]
}

/// The index of the `frame`-th sample of the (0,2)-sequence that falls in
/// cell `p` of a 2^m × 2^m grid over [0,1)² (pbrt-v4 `SobolIntervalToIndex`).
/// `m` above 26 is not supported (the result is then `frame`'s own index
/// without the cell adjustment).
pub fn sobol_interval_to_index(m: u32, mut frame: u64, p: [i32; 2]) -> u64 {
    if m == 0 || m as usize > MAX_VDC_LOG2_RESOLUTION {
        return frame;
    }
    let (vdc, vdc_inv) = (vdc_sobol_matrices(), vdc_sobol_matrices_inv());
    let row = (m - 1) as usize;
    let m2 = m << 1;
    let mut index = frame.checked_shl(m2).unwrap_or(0);
    let mut delta = 0u64;
    let mut c = 0;
    while frame != 0 && c < SOBOL_MATRIX_SIZE {
        if frame & 1 != 0 {
            delta ^= vdc[row][c];
        }
        frame >>= 1;
        c += 1;
    }
    let mut b = (((p[0] as u32 as u64) << m) | (p[1] as u32 as u64)) ^ delta;
    let mut c = 0;
    while b != 0 && c < SOBOL_MATRIX_SIZE {
        if b & 1 != 0 {
            index ^= vdc_inv[row][c];
        }
        b >>= 1;
        c += 1;
    }
    index
}

/// The 24 permutations of four digits, in pbrt-v4's order (used by
/// [`blue_noise_sample`] and the zsobol sampler).
pub const PERMUTATIONS_4: [[u8; 4]; 24] = [
    [0, 1, 2, 3],
    [0, 1, 3, 2],
    [0, 2, 1, 3],
    [0, 2, 3, 1],
    [0, 3, 2, 1],
    [0, 3, 1, 2],
    [1, 0, 2, 3],
    [1, 0, 3, 2],
    [1, 2, 0, 3],
    [1, 2, 3, 0],
    [1, 3, 2, 0],
    [1, 3, 0, 2],
    [2, 1, 0, 3],
    [2, 1, 3, 0],
    [2, 0, 1, 3],
    [2, 0, 3, 1],
    [2, 3, 0, 1],
    [2, 3, 1, 0],
    [3, 1, 2, 0],
    [3, 1, 0, 2],
    [3, 2, 1, 0],
    [3, 2, 0, 1],
    [3, 0, 2, 1],
    [3, 0, 1, 2],
];

/// A blue-noise value for pixel `p` (pbrt-v4 `BlueNoiseSample`): the
/// pixel's Morton index in a 256 × 256 tile with each base-4 digit permuted
/// by a hash of the digits above it (Ahmed and Wonka's construction), bit
/// reversed. Over a tile every value k / 65536 occurs once.
pub fn blue_noise_sample(p: [i32; 2], instance: i32) -> f32 {
    // pbrt-v4 computes 0x55555555 * instance in `int` and sign-extends it.
    let salt = 0x55555555i32.wrapping_mul(instance) as i64 as u64;
    let hash_perm = |index: u64| -> usize { ((mix_bits(index ^ salt) >> 24) as u32 % 24) as usize };
    let n_base4_digits = 8;
    let morton = encode_morton2((p[0] & 255) as u32, (p[1] & 255) as u32);
    let mut sample_index = 0u32;
    for i in (0..n_base4_digits).rev() {
        let digit_shift = 2 * i;
        let digit = ((morton >> digit_shift) & 3) as usize;
        let perm = hash_perm(morton >> (digit_shift + 2));
        sample_index |= (PERMUTATIONS_4[perm][digit] as u32) << digit_shift;
    }
    sample_index.reverse_bits() as f32 * (1.0 / 4294967296.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::util::sobol_matrices::sobol_matrices_32;

    /// pbrt-v4 sampling_test LowDiscrepancy.RadicalInverse: base 2 is
    /// ReverseBits32 · 2^-32.
    #[test]
    fn radical_inverse_base2_is_bit_reversal() {
        for a in 0..1024u32 {
            assert_eq!(
                radical_inverse(0, a as u64),
                a.reverse_bits() as f32 * (1.0 / 4294967296.0)
            );
        }
    }

    /// The closed forms for dimensions 0 and 1 equal the matrix product.
    #[test]
    fn sobol_bits_closed_forms_match_the_matrices() {
        let m = sobol_matrices_32();
        let product = |a: u64, d: usize| {
            let mut v = 0u32;
            for j in 0..SOBOL_MATRIX_SIZE {
                if (a >> j) & 1 != 0 {
                    v ^= m[d * SOBOL_MATRIX_SIZE + j];
                }
            }
            v
        };
        let mut r = crate::util::rng::Rng::new();
        let mut cases: Vec<u64> = (0..64).map(|b| 1u64 << b).collect();
        cases.extend((0..2000).map(|_| r.uniform_u64() >> (r.uniform_u32() % 64)));
        for a in cases {
            for d in [0, 1, 2, 7, 1023] {
                assert_eq!(sobol_bits(a, d), product(a, d), "a {a:#x} dimension {d}");
            }
        }
    }

    #[test]
    fn permutation_element_is_a_permutation() {
        for l in [1u32, 2, 3, 5, 16, 17, 100, 1000] {
            for p in [0u32, 1, 0xdeadbeef, 12345] {
                let mut seen = vec![false; l as usize];
                for i in 0..l {
                    let e = permutation_element(i, l, p);
                    assert!((0..l as i32).contains(&e));
                    assert!(!seen[e as usize]);
                    seen[e as usize] = true;
                }
            }
        }
    }

    #[test]
    fn morton_interleaves() {
        assert_eq!(encode_morton2(0b11, 0), 0b0101);
        assert_eq!(encode_morton2(0, 0b11), 0b1010);
        assert_eq!(encode_morton2(u32::MAX, 0), 0x5555555555555555);
    }

    #[test]
    fn powers() {
        assert_eq!(round_up_pow4(5), 16);
        assert_eq!(round_up_pow4(16), 16);
        assert_eq!(round_up_pow4(2), 4);
        assert_eq!(log4_int(65536), 8);
        assert!(is_power_of_4(64) && !is_power_of_4(32) && !is_power_of_4(0));
    }
}
