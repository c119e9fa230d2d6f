//! `zsobol`, pbrt-v4's default (`ZSobolSampler`, book §8.7.5): Ahmed and
//! Wonka, "Screen-Space Blue-Noise Diffusion of Monte Carlo Sampling Error
//! via Hierarchical Ordering of Pixels" (SIGGRAPH Asia 2020). Pixel samples
//! are numbered along a Morton (Z) curve over the film, `(Morton(pixel) <<
//! log2 spp) | index`, and each base-4 digit of that number is permuted by
//! one of the 24 permutations of four, chosen by hashing the digits above it
//! and the dimension; the result indexes one global Sobol' (0,2)-sequence
//! (randomized per dimension with `Hash(dimension, seed)`). Neighbouring
//! pixels thus get well-stratified, blue-noise-distributed samples.
//!
//! Parameters: `integer pixelsamples` 16 (a warning if not a power of 2;
//! the count used is the power of 2 at or below it, as in pbrt-v4),
//! `string randomization` "fastowen" ("none", "permutedigits", "fastowen",
//! "owen"), `integer seed` (`--seed`).

use crate::scene::options::PbrtOptions;
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result};
use crate::util::error::Reporter;
use crate::util::hash::{hash, mix_bits};
use crate::util::lowdiscrepancy::{
    encode_morton2, log2_int, round_up_pow2, RandomizeStrategy, PERMUTATIONS_4,
};

use super::paddedsobol::{randomized_sobol, warn_not_power_of_2};

#[derive(Clone, Debug)]
pub struct ZSobolSampler {
    randomize: RandomizeStrategy,
    seed: i32,
    log2_samples_per_pixel: i32,
    n_base4_digits: i32,
    morton_index: u64,
    dimension: i32,
}

impl ZSobolSampler {
    pub fn new(
        samples_per_pixel: i32,
        full_resolution: [i32; 2],
        randomize: RandomizeStrategy,
        seed: i32,
        reporter: &mut Reporter,
    ) -> ZSobolSampler {
        warn_not_power_of_2(samples_per_pixel, reporter);
        let log2_spp = log2_int(samples_per_pixel.max(1) as u64);
        let res = round_up_pow2(full_resolution[0].max(full_resolution[1]).max(1) as u64);
        let log4_spp = (log2_spp + 1) / 2;
        ZSobolSampler {
            randomize,
            seed,
            log2_samples_per_pixel: log2_spp,
            n_base4_digits: log2_int(res) + log4_spp,
            morton_index: 0,
            dimension: 0,
        }
    }

    /// pbrt-v4 `ZSobolSampler::Create`.
    pub fn create(
        params: &ParameterDictionary,
        full_resolution: [i32; 2],
        options: &PbrtOptions,
        loc: Option<&FileLoc>,
        reporter: &mut Reporter,
    ) -> Result<ZSobolSampler> {
        let n = super::pixel_samples(params, 16, options, true, loc)?;
        let seed = super::seed(params, options)?;
        let randomize = super::sobol_randomization(params, "ZSobolSampler", loc)?;
        Ok(ZSobolSampler::new(
            n,
            full_resolution,
            randomize,
            seed,
            reporter,
        ))
    }

    pub fn samples_per_pixel(&self) -> i32 {
        1 << self.log2_samples_per_pixel
    }

    pub fn randomize_strategy(&self) -> RandomizeStrategy {
        self.randomize
    }

    #[inline]
    pub fn start_pixel_sample(&mut self, p: [i32; 2], index: i32, dim: i32) {
        self.dimension = dim;
        self.morton_index = (encode_morton2(p[0] as u32, p[1] as u32)
            << self.log2_samples_per_pixel)
            | index as i64 as u64;
    }

    /// The global Sobol' index of the current sample in the current
    /// dimension (pbrt-v4 `GetSampleIndex`).
    #[inline]
    pub fn sample_index(&self) -> u64 {
        let salt = 0x55555555u32.wrapping_mul(self.dimension as u32) as u64;
        let mut sample_index = 0u64;
        let pow2_samples = self.log2_samples_per_pixel & 1 != 0;
        let last_digit = if pow2_samples { 1 } else { 0 };
        let mut i = self.n_base4_digits - 1;
        while i >= last_digit {
            let digit_shift = 2 * i - if pow2_samples { 1 } else { 0 };
            let digit = (self
                .morton_index
                .checked_shr(digit_shift as u32)
                .unwrap_or(0)
                & 3) as usize;
            let higher_digits = self
                .morton_index
                .checked_shr(digit_shift as u32 + 2)
                .unwrap_or(0);
            let p = ((mix_bits(higher_digits ^ salt) >> 24) % 24) as usize;
            sample_index |= (PERMUTATIONS_4[p][digit] as u64)
                .checked_shl(digit_shift as u32)
                .unwrap_or(0);
            i -= 1;
        }
        if pow2_samples {
            let digit = self.morton_index & 1;
            sample_index |= digit ^ (mix_bits((self.morton_index >> 1) ^ salt) & 1);
        }
        sample_index
    }

    #[inline]
    pub fn get_1d(&mut self) -> f32 {
        let sample_index = self.sample_index();
        self.dimension = self.dimension.wrapping_add(1);
        let h = hash(&(self.dimension, self.seed)) as u32;
        randomized_sobol(self.randomize, 0, sample_index, h)
    }

    #[inline]
    pub fn get_2d(&mut self) -> [f32; 2] {
        let sample_index = self.sample_index();
        self.dimension = self.dimension.wrapping_add(2);
        let bits = hash(&(self.dimension, self.seed));
        [
            randomized_sobol(self.randomize, 0, sample_index, bits as u32),
            randomized_sobol(self.randomize, 1, sample_index, (bits >> 32) as u32),
        ]
    }

    #[inline]
    pub fn get_pixel_2d(&mut self) -> [f32; 2] {
        self.get_2d()
    }
}
