//! `paddedsobol` (pbrt-v4 `PaddedSobolSampler`, book §8.7.4): each 1D or 2D
//! dimension is its own randomized Sobol' set of `pixelsamples` points (1D:
//! van der Corput; 2D: the (0,2)-sequence), with the pixel's sample index
//! permuted by `Hash(pixel, dimension, seed)` so that dimensions are
//! decorrelated ("padding").
//!
//! Parameters: `integer pixelsamples` 16 (a warning if not a power of 2),
//! `string randomization` "fastowen" ("none", "permutedigits", "fastowen",
//! "owen"), `integer seed` (`--seed`).

use crate::scene::options::PbrtOptions;
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result};
use crate::util::error::Reporter;
use crate::util::hash::hash;
use crate::util::lowdiscrepancy::{
    is_power_of_2, permutation_element, sobol_sample, BinaryPermuteScrambler, FastOwenScrambler,
    NoRandomizer, OwenScrambler, RandomizeStrategy,
};

#[derive(Clone, Debug)]
pub struct PaddedSobolSampler {
    samples_per_pixel: i32,
    seed: i32,
    randomize: RandomizeStrategy,
    pixel: [i32; 2],
    sample_index: i32,
    dimension: i32,
}

/// pbrt-v4's warning for the padded and z-order Sobol' samplers.
pub(crate) fn warn_not_power_of_2(samples_per_pixel: i32, reporter: &mut Reporter) {
    if !is_power_of_2(samples_per_pixel as i64) {
        reporter.warning(
            None,
            format!(
                "Sobol samplers with non power-of-two sample counts ({}) are suboptimal.",
                samples_per_pixel
            ),
        );
    }
}

/// A Sobol' sample randomized by `strategy` with `hash` (pbrt-v4's
/// `SampleDimension` of the padded and z-order samplers).
#[inline]
pub(crate) fn randomized_sobol(
    strategy: RandomizeStrategy,
    dimension: usize,
    a: u64,
    hash: u32,
) -> f32 {
    match strategy {
        RandomizeStrategy::None => sobol_sample(a, dimension, NoRandomizer),
        RandomizeStrategy::PermuteDigits => {
            sobol_sample(a, dimension, BinaryPermuteScrambler(hash))
        }
        RandomizeStrategy::FastOwen => sobol_sample(a, dimension, FastOwenScrambler(hash)),
        RandomizeStrategy::Owen => sobol_sample(a, dimension, OwenScrambler(hash)),
    }
}

impl PaddedSobolSampler {
    pub fn new(
        samples_per_pixel: i32,
        randomize: RandomizeStrategy,
        seed: i32,
        reporter: &mut Reporter,
    ) -> PaddedSobolSampler {
        warn_not_power_of_2(samples_per_pixel, reporter);
        PaddedSobolSampler {
            samples_per_pixel,
            seed,
            randomize,
            pixel: [0, 0],
            sample_index: 0,
            dimension: 0,
        }
    }

    /// pbrt-v4 `PaddedSobolSampler::Create`.
    pub fn create(
        params: &ParameterDictionary,
        options: &PbrtOptions,
        loc: Option<&FileLoc>,
        reporter: &mut Reporter,
    ) -> Result<PaddedSobolSampler> {
        let n = super::pixel_samples(params, 16, options, true, loc)?;
        let seed = super::seed(params, options)?;
        let randomize = super::sobol_randomization(params, "PaddedSobolSampler", loc)?;
        Ok(PaddedSobolSampler::new(n, randomize, seed, reporter))
    }

    pub fn samples_per_pixel(&self) -> i32 {
        self.samples_per_pixel
    }

    pub fn randomize_strategy(&self) -> RandomizeStrategy {
        self.randomize
    }

    #[inline]
    pub fn start_pixel_sample(&mut self, p: [i32; 2], index: i32, dim: i32) {
        self.pixel = p;
        self.sample_index = index;
        self.dimension = dim;
    }

    #[inline]
    fn permuted_index(&self) -> (u64, u64) {
        let h = hash(&(self.pixel, self.dimension, self.seed));
        let index = permutation_element(
            self.sample_index as u32,
            self.samples_per_pixel as u32,
            h as u32,
        );
        (index as u32 as u64, h)
    }

    #[inline]
    pub fn get_1d(&mut self) -> f32 {
        let (index, h) = self.permuted_index();
        self.dimension = self.dimension.wrapping_add(1);
        randomized_sobol(self.randomize, 0, index, (h >> 32) as u32)
    }

    #[inline]
    pub fn get_2d(&mut self) -> [f32; 2] {
        let (index, h) = self.permuted_index();
        self.dimension = self.dimension.wrapping_add(2);
        [
            randomized_sobol(self.randomize, 0, index, h as u32),
            randomized_sobol(self.randomize, 1, index, (h >> 32) as u32),
        ]
    }

    #[inline]
    pub fn get_pixel_2d(&mut self) -> [f32; 2] {
        self.get_2d()
    }
}
