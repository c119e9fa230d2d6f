//! The random number generator pbrt-v4 uses everywhere (`util/rng.h`):
//! Melissa O'Neill's PCG32 (XSH-RR output of a 64-bit LCG; "PCG: A Family of
//! Simple Fast Space-Efficient Statistically Good Algorithms for Random
//! Number Generation", 2014; pcg-random.org), with pbrt-v4's default state,
//! stream and multiplier, its seeding (`SetSequence`), float conversion
//! (`Uniform<float>`, clamped to [`ONE_MINUS_EPSILON`]), `Advance` (Brown,
//! "Random Number Generation with Arbitrary Strides", 1994) and distance.
//! Also the `OneMinusEpsilon` constants of pbrt-v4's `util/float.h`.

use crate::util::hash::mix_bits;

/// pbrt-v4 `PCG32_DEFAULT_STATE`.
pub const PCG32_DEFAULT_STATE: u64 = 0x853c49e6748fea9b;
/// pbrt-v4 `PCG32_DEFAULT_STREAM`.
pub const PCG32_DEFAULT_STREAM: u64 = 0xda3e39cb94b95bdb;
/// pbrt-v4 `PCG32_MULT`.
pub const PCG32_MULT: u64 = 0x5851f42d4c957f2d;

/// The largest `f32` below 1 (pbrt-v4 `FloatOneMinusEpsilon`, 0x1.fffffep-1):
/// every sample value is clamped to it so that samples lie in [0, 1).
pub const ONE_MINUS_EPSILON: f32 = 0.99999994;
/// The largest `f64` below 1 (pbrt-v4 `DoubleOneMinusEpsilon`).
pub const DOUBLE_ONE_MINUS_EPSILON: f64 = 0.9999999999999999;

/// PCG32 (pbrt-v4 `RNG`). `Copy`, 16 bytes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rng {
    state: u64,
    inc: u64,
}

impl Default for Rng {
    fn default() -> Self {
        Rng::new()
    }
}

impl Rng {
    /// pbrt-v4 `RNG()`: the default state and stream.
    pub const fn new() -> Rng {
        Rng {
            state: PCG32_DEFAULT_STATE,
            inc: PCG32_DEFAULT_STREAM,
        }
    }

    /// pbrt-v4 `RNG(seqIndex, offset)`.
    pub fn with_sequence_offset(sequence_index: u64, offset: u64) -> Rng {
        let mut r = Rng::new();
        r.set_sequence_offset(sequence_index, offset);
        r
    }

    /// pbrt-v4 `RNG(seqIndex)`: the offset is `MixBits(seqIndex)`.
    pub fn with_sequence(sequence_index: u64) -> Rng {
        Rng::with_sequence_offset(sequence_index, mix_bits(sequence_index))
    }

    /// pbrt-v4 `SetSequence(sequenceIndex, seed)`, which is PCG's
    /// `pcg32_srandom_r(seed, sequenceIndex)`.
    pub fn set_sequence_offset(&mut self, sequence_index: u64, offset: u64) {
        self.state = 0;
        self.inc = (sequence_index << 1) | 1;
        self.uniform_u32();
        self.state = self.state.wrapping_add(offset);
        self.uniform_u32();
    }

    /// pbrt-v4 `SetSequence(sequenceIndex)`.
    pub fn set_sequence(&mut self, sequence_index: u64) {
        self.set_sequence_offset(sequence_index, mix_bits(sequence_index));
    }

    /// The next 32 random bits (pbrt-v4 `Uniform<uint32_t>`).
    #[inline]
    pub fn uniform_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(PCG32_MULT).wrapping_add(self.inc);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }

    /// Two outputs, the first in the high half (pbrt-v4 `Uniform<uint64_t>`).
    #[inline]
    pub fn uniform_u64(&mut self) -> u64 {
        let v0 = self.uniform_u32() as u64;
        let v1 = self.uniform_u32() as u64;
        (v0 << 32) | v1
    }

    /// pbrt-v4 `Uniform<int32_t>`: the bits reinterpreted.
    #[inline]
    pub fn uniform_i32(&mut self) -> i32 {
        self.uniform_u32() as i32
    }

    /// pbrt-v4 `Uniform<int64_t>`.
    #[inline]
    pub fn uniform_i64(&mut self) -> i64 {
        self.uniform_u64() as i64
    }

    /// An integer uniform in [0, b) without modulo bias (pbrt-v4
    /// `Uniform<uint32_t>(b)`: rejects values below 2^32 mod b). `b` must
    /// be positive; 0 gives 0.
    pub fn uniform_u32_below(&mut self, b: u32) -> u32 {
        if b == 0 {
            return 0;
        }
        let threshold = b.wrapping_neg() % b;
        loop {
            let r = self.uniform_u32();
            if r >= threshold {
                return r % b;
            }
        }
    }

    /// A float in [0, 1) (pbrt-v4 `Uniform<float>`): 32 random bits times
    /// 2^-32, rounded to `f32`, clamped to [`ONE_MINUS_EPSILON`].
    #[inline]
    pub fn uniform_f32(&mut self) -> f32 {
        (self.uniform_u32() as f32 * (1.0 / 4294967296.0)).min(ONE_MINUS_EPSILON)
    }

    /// A double in [0, 1) (pbrt-v4 `Uniform<double>`). pbrt-v4 clamps to
    /// `OneMinusEpsilon`, which in its default (float) build is the *float*
    /// constant, so values are at most 0.99999994; we do the same so that
    /// the two agree bit for bit.
    #[inline]
    pub fn uniform_f64(&mut self) -> f64 {
        (self.uniform_u64() as f64 * (1.0 / 18446744073709551616.0)).min(ONE_MINUS_EPSILON as f64)
    }

    /// Jumps `delta` steps ahead (negative: back) in O(log delta)
    /// (pbrt-v4 `Advance`).
    pub fn advance(&mut self, delta: i64) {
        let (mut cur_mult, mut cur_plus) = (PCG32_MULT, self.inc);
        let (mut acc_mult, mut acc_plus) = (1u64, 0u64);
        let mut delta = delta as u64;
        while delta > 0 {
            if delta & 1 != 0 {
                acc_mult = acc_mult.wrapping_mul(cur_mult);
                acc_plus = acc_plus.wrapping_mul(cur_mult).wrapping_add(cur_plus);
            }
            cur_plus = cur_mult.wrapping_add(1).wrapping_mul(cur_plus);
            cur_mult = cur_mult.wrapping_mul(cur_mult);
            delta /= 2;
        }
        self.state = acc_mult.wrapping_mul(self.state).wrapping_add(acc_plus);
    }

    /// How many steps `other` must advance to reach `self` (pbrt-v4
    /// `operator-`). `None` if they are on different streams.
    pub fn distance_from(&self, other: &Rng) -> Option<i64> {
        if self.inc != other.inc {
            return None;
        }
        let (mut cur_mult, mut cur_plus, mut cur_state) = (PCG32_MULT, self.inc, other.state);
        let (mut the_bit, mut distance) = (1u64, 0u64);
        while self.state != cur_state {
            if (self.state & the_bit) != (cur_state & the_bit) {
                cur_state = cur_state.wrapping_mul(cur_mult).wrapping_add(cur_plus);
                distance |= the_bit;
            }
            the_bit <<= 1;
            if the_bit == 0 {
                // Every bit agrees by now for any LCG with an odd
                // increment; stop rather than loop on corrupt state.
                break;
            }
            cur_plus = cur_mult.wrapping_add(1).wrapping_mul(cur_plus);
            cur_mult = cur_mult.wrapping_mul(cur_mult);
        }
        Some(distance as i64)
    }

    /// The raw state and increment (pbrt-v4's `ToString` shows them).
    pub fn state(&self) -> (u64, u64) {
        (self.state, self.inc)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// pcg-random.org's pcg32-demo seeds with `pcg32_srandom_r(&rng, 42u,
    /// 54u)` and prints, for round 1,
    /// `0xa15c02b7 0x7b47f409 0xba1d3330 0x83d2f293 0xbfa4784b 0xcbed606e`.
    #[test]
    fn matches_pcg32_reference_output() {
        let mut r = Rng::with_sequence_offset(54, 42);
        let got: Vec<u32> = (0..6).map(|_| r.uniform_u32()).collect();
        assert_eq!(
            got,
            [0xa15c02b7, 0x7b47f409, 0xba1d3330, 0x83d2f293, 0xbfa4784b, 0xcbed606e]
        );
    }

    #[test]
    fn one_minus_epsilon_is_the_float_below_one() {
        assert_eq!(ONE_MINUS_EPSILON, f32::from_bits(1.0f32.to_bits() - 1));
        assert_eq!(
            DOUBLE_ONE_MINUS_EPSILON,
            f64::from_bits(1.0f64.to_bits() - 1)
        );
        let mut r = Rng::new();
        // 0xffffffff * 2^-32 rounds to 1.0 in f32; the clamp keeps it below.
        for _ in 0..1000 {
            assert!(r.uniform_f32() < 1.0);
        }
        assert_eq!(
            (u32::MAX as f32 * (1.0 / 4294967296.0)).min(ONE_MINUS_EPSILON),
            ONE_MINUS_EPSILON
        );
    }

    /// pbrt-v4 rng_test Reseed and Advance.
    #[test]
    fn reseed_and_advance() {
        let mut r = Rng::with_sequence(1234);
        let v: Vec<u32> = (0..100).map(|_| r.uniform_u32()).collect();
        r.set_sequence(1234);
        for &x in &v {
            assert_eq!(x, r.uniform_u32());
        }
        let mut r = Rng::with_sequence_offset(1234, 6502);
        let v: Vec<f32> = (0..1000).map(|_| r.uniform_f32()).collect();
        for i in (0..v.len()).rev() {
            r.set_sequence_offset(1234, 6502);
            r.advance(i as i64);
            assert_eq!(r.uniform_f32(), v[i]);
        }
    }

    /// pbrt-v4 rng_test OperatorMinus.
    #[test]
    fn distance() {
        let (mut ra, mut rb) = (Rng::with_sequence(1337), Rng::with_sequence(1337));
        let mut rng = Rng::new();
        for _ in 0..10 {
            let step = 1 + rng.uniform_u32_below(1000) as i64;
            for _ in 0..step {
                ra.uniform_u32();
            }
            assert_eq!(ra.distance_from(&rb), Some(step));
            assert_eq!(rb.distance_from(&ra), Some(-step));
            if rng.uniform_u32() & 1 != 0 {
                rb.advance(step);
            } else {
                ra.advance(-step);
            }
            assert_eq!(ra.distance_from(&rb), Some(0));
        }
        assert_eq!(
            Rng::with_sequence(1).distance_from(&Rng::with_sequence(2)),
            None
        );
    }

    /// pbrt-v4 rng_test Int, Uint64, Double.
    #[test]
    fn distribution() {
        let mut r = Rng::new();
        let n = 10000;
        let (mut pos, mut neg, mut zero) = (0, 0, 0);
        for _ in 0..n {
            match r.uniform_i32() {
                v if v < 0 => neg += 1,
                0 => zero += 1,
                _ => pos += 1,
            }
        }
        assert!(pos > n * 48 / 100 && pos < n * 52 / 100);
        assert!(neg > n * 48 / 100 && neg < n * 52 / 100);
        assert!(zero < n / 1000 + 1);
        let mut bits = [0; 64];
        for _ in 0..n {
            let v = r.uniform_u64();
            for (b, c) in bits.iter_mut().enumerate() {
                *c += ((v >> b) & 1) as i32;
            }
        }
        assert!(bits.iter().all(|&c| c > n * 48 / 100 && c < n * 52 / 100));
        // Doubles carry more than float precision.
        assert!((0..10).any(|_| {
            let v = r.uniform_f64();
            v != v as f32 as f64
        }));
    }
}
