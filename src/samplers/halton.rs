//! `halton` (pbrt-v4 `HaltonSampler`, book §8.6): the Halton sequence over
//! the whole image. The first two dimensions (bases 2 and 3) are scaled so
//! that a 2^j × 3^k block of samples covers up to 128 × 128 pixels; the
//! pixel's first sample index is found with the Chinese remainder theorem,
//! and later samples of the pixel are every `2^j 3^k`-th. Other dimensions
//! use the next primes, wrapping to dimension 2 after the 1000th prime.
//!
//! Parameters: `integer pixelsamples` 16, `string randomization`
//! "permutedigits" ("none", "permutedigits", "owen"; "fastowen" is an
//! error), `integer seed` (`--seed`; used by "permutedigits" only, as in
//! pbrt-v4).

use std::sync::Arc;

use crate::scene::options::PbrtOptions;
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result, SceneError};
use crate::util::hash::mix_bits;
use crate::util::lowdiscrepancy::{
    compute_radical_inverse_permutations, inverse_radical_inverse, owen_scrambled_radical_inverse,
    radical_inverse, scrambled_radical_inverse, DigitPermutation, RandomizeStrategy,
    PRIME_TABLE_SIZE,
};

/// pbrt-v4 `MaxHaltonResolution`.
pub const MAX_HALTON_RESOLUTION: i32 = 128;

#[derive(Clone, Debug)]
pub struct HaltonSampler {
    samples_per_pixel: i32,
    randomize: RandomizeStrategy,
    digit_permutations: Option<Arc<Vec<DigitPermutation>>>,
    base_scales: [i64; 2],
    base_exponents: [i32; 2],
    mult_inverse: [i64; 2],
    halton_index: i64,
    dimension: i32,
}

impl HaltonSampler {
    /// `randomize` may not be `FastOwen` (it is treated as `Owen`).
    pub fn new(
        samples_per_pixel: i32,
        full_resolution: [i32; 2],
        randomize: RandomizeStrategy,
        seed: i32,
    ) -> HaltonSampler {
        let randomize = if randomize == RandomizeStrategy::FastOwen {
            RandomizeStrategy::Owen
        } else {
            randomize
        };
        let digit_permutations = (randomize == RandomizeStrategy::PermuteDigits)
            .then(|| Arc::new(compute_radical_inverse_permutations(seed as u32)));
        let mut base_scales = [1i64; 2];
        let mut base_exponents = [0i32; 2];
        for i in 0..2 {
            let base = if i == 0 { 2 } else { 3 };
            let (mut scale, mut exp) = (1i64, 0);
            while scale < full_resolution[i].min(MAX_HALTON_RESOLUTION) as i64 {
                scale *= base;
                exp += 1;
            }
            base_scales[i] = scale;
            base_exponents[i] = exp;
        }
        let mult_inverse = [
            multiplicative_inverse(base_scales[1], base_scales[0]),
            multiplicative_inverse(base_scales[0], base_scales[1]),
        ];
        HaltonSampler {
            samples_per_pixel,
            randomize,
            digit_permutations,
            base_scales,
            base_exponents,
            mult_inverse,
            halton_index: 0,
            dimension: 0,
        }
    }

    /// pbrt-v4 `HaltonSampler::Create`.
    pub fn create(
        params: &ParameterDictionary,
        full_resolution: [i32; 2],
        options: &PbrtOptions,
        loc: Option<&FileLoc>,
    ) -> Result<HaltonSampler> {
        let n = super::pixel_samples(params, 16, options, true, loc)?;
        let seed = super::seed(params, options)?;
        let s = params.get_one_string("randomization", "permutedigits")?;
        let randomize = match s.as_str() {
            "none" => RandomizeStrategy::None,
            "permutedigits" => RandomizeStrategy::PermuteDigits,
            "fastowen" => {
                return Err(SceneError::msg(
                    "\"fastowen\" randomization not supported by Halton sampler.",
                ))
            }
            "owen" => RandomizeStrategy::Owen,
            _ => {
                return Err(SceneError::new(
                    loc,
                    format!(
                        "{}: unknown randomization strategy given to HaltonSampler",
                        s
                    ),
                ))
            }
        };
        Ok(HaltonSampler::new(n, full_resolution, randomize, seed))
    }

    pub fn samples_per_pixel(&self) -> i32 {
        self.samples_per_pixel
    }

    pub fn randomize_strategy(&self) -> RandomizeStrategy {
        self.randomize
    }

    #[inline]
    pub fn start_pixel_sample(&mut self, p: [i32; 2], sample_index: i32, dim: i32) {
        self.halton_index = 0;
        let sample_stride = self.base_scales[0] * self.base_scales[1];
        if sample_stride > 1 {
            let pm = [
                p[0].rem_euclid(MAX_HALTON_RESOLUTION),
                p[1].rem_euclid(MAX_HALTON_RESOLUTION),
            ];
            let mut index = 0u64;
            for (i, &pm_i) in pm.iter().enumerate() {
                let base = if i == 0 { 2 } else { 3 };
                let dim_offset = inverse_radical_inverse(pm_i as u64, base, self.base_exponents[i]);
                index = index.wrapping_add(
                    dim_offset
                        .wrapping_mul((sample_stride / self.base_scales[i]) as u64)
                        .wrapping_mul(self.mult_inverse[i] as u64),
                );
            }
            self.halton_index = (index as i64).rem_euclid(sample_stride);
        }
        self.halton_index = self
            .halton_index
            .wrapping_add((sample_index as i64).wrapping_mul(sample_stride));
        self.dimension = dim.max(2);
    }

    #[inline]
    fn sample_dimension(&self, dimension: i32) -> f32 {
        let d = dimension as usize;
        let a = self.halton_index as u64;
        match self.randomize {
            RandomizeStrategy::None => radical_inverse(d, a),
            RandomizeStrategy::PermuteDigits => match &self.digit_permutations {
                Some(perms) => scrambled_radical_inverse(d, a, &perms[d.min(perms.len() - 1)]),
                None => radical_inverse(d, a),
            },
            // pbrt-v4 hashes only the dimension here, not the seed.
            _ => {
                owen_scrambled_radical_inverse(d, a, mix_bits(1 + ((dimension as u64) << 4)) as u32)
            }
        }
    }

    #[inline]
    pub fn get_1d(&mut self) -> f32 {
        if self.dimension >= PRIME_TABLE_SIZE as i32 {
            self.dimension = 2;
        }
        let d = self.dimension;
        self.dimension += 1;
        self.sample_dimension(d)
    }

    #[inline]
    pub fn get_2d(&mut self) -> [f32; 2] {
        if self.dimension + 1 >= PRIME_TABLE_SIZE as i32 {
            self.dimension = 2;
        }
        let d = self.dimension;
        self.dimension += 2;
        [self.sample_dimension(d), self.sample_dimension(d + 1)]
    }

    #[inline]
    pub fn get_pixel_2d(&mut self) -> [f32; 2] {
        let a = self.halton_index as u64;
        [
            radical_inverse(0, a >> self.base_exponents[0]),
            radical_inverse(1, a / self.base_scales[1] as u64),
        ]
    }
}

/// The inverse of `a` modulo `n` (pbrt-v4 `multiplicativeInverse`, by the
/// extended Euclidean algorithm; iterative here).
fn multiplicative_inverse(a: i64, n: i64) -> i64 {
    let (mut old_r, mut r) = (a, n);
    let (mut old_s, mut s) = (1i64, 0i64);
    while r != 0 {
        let q = old_r / r;
        (old_r, r) = (r, old_r - q * r);
        (old_s, s) = (s, old_s - q * s);
    }
    if n == 0 {
        old_s
    } else {
        old_s.rem_euclid(n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_mod() {
        assert_eq!(multiplicative_inverse(3, 8), 3); // 9 = 1 mod 8
        assert_eq!(multiplicative_inverse(27, 128) * 27 % 128, 1);
        assert_eq!(multiplicative_inverse(128, 243) * 128 % 243, 1);
        assert_eq!(multiplicative_inverse(3, 1), 0);
    }
}
