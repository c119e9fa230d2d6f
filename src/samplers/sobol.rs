//! `sobol` (pbrt-v4 `SobolSampler`, book §8.7.3): one Sobol' sequence over
//! the whole image. Dimensions 0 and 1, scaled by the next power of two at
//! or above the larger film side, give the pixel positions; the sample
//! indices that fall in a pixel are found with `SobolIntervalToIndex`.
//! Later dimensions (2 to 1023, then wrapping to 2) are randomized with a
//! hash of (dimension, seed).
//!
//! Parameters: `integer pixelsamples` 16 (a warning if not a power of 2),
//! `string randomization` "fastowen" ("none", "permutedigits", "fastowen",
//! "owen"), `integer seed` (`--seed`).

use crate::scene::options::PbrtOptions;
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result, SceneError};
use crate::util::error::Reporter;
use crate::util::hash::hash;
use crate::util::lowdiscrepancy::{
    is_power_of_2, log2_int, round_up_pow2, sobol_interval_to_index, sobol_sample,
    BinaryPermuteScrambler, FastOwenScrambler, NoRandomizer, OwenScrambler, RandomizeStrategy,
    ONE_MINUS_EPSILON,
};
use crate::util::sobol_matrices::{MAX_VDC_LOG2_RESOLUTION, N_SOBOL_DIMENSIONS};

#[derive(Clone, Debug)]
pub struct SobolSampler {
    samples_per_pixel: i32,
    scale: i32,
    seed: i32,
    randomize: RandomizeStrategy,
    pixel: [i32; 2],
    dimension: i32,
    sobol_index: i64,
}

impl SobolSampler {
    /// Warns (to `reporter`) as pbrt-v4 does for a count that is not a power
    /// of 2. The larger film side must be at most 2^26.
    pub fn new(
        samples_per_pixel: i32,
        full_resolution: [i32; 2],
        randomize: RandomizeStrategy,
        seed: i32,
        reporter: &mut Reporter,
    ) -> SobolSampler {
        if !is_power_of_2(samples_per_pixel as i64) {
            reporter.warning(
                None,
                format!(
                    "Non power-of-two sample count {} will perform suboptimally with the SobolSampler.",
                    samples_per_pixel
                ),
            );
        }
        let side = full_resolution[0]
            .max(full_resolution[1])
            .clamp(1, 1 << MAX_VDC_LOG2_RESOLUTION);
        SobolSampler {
            samples_per_pixel,
            scale: round_up_pow2(side as u64) as i32,
            seed,
            randomize,
            pixel: [0, 0],
            dimension: 0,
            sobol_index: 0,
        }
    }

    /// pbrt-v4 `SobolSampler::Create`.
    pub fn create(
        params: &ParameterDictionary,
        full_resolution: [i32; 2],
        options: &PbrtOptions,
        loc: Option<&FileLoc>,
        reporter: &mut Reporter,
    ) -> Result<SobolSampler> {
        let n = super::pixel_samples(params, 16, options, true, loc)?;
        let randomize = super::sobol_randomization(params, "SobolSampler", loc)?;
        let seed = super::seed(params, options)?;
        if full_resolution[0].max(full_resolution[1]) > 1 << MAX_VDC_LOG2_RESOLUTION {
            return Err(SceneError::new(
                loc,
                format!(
                    "SobolSampler supports film resolutions up to {} pixels.",
                    1 << MAX_VDC_LOG2_RESOLUTION
                ),
            ));
        }
        Ok(SobolSampler::new(
            n,
            full_resolution,
            randomize,
            seed,
            reporter,
        ))
    }

    pub fn samples_per_pixel(&self) -> i32 {
        self.samples_per_pixel
    }

    pub fn randomize_strategy(&self) -> RandomizeStrategy {
        self.randomize
    }

    /// The global Sobol' index of the current pixel sample.
    pub fn sobol_index(&self) -> i64 {
        self.sobol_index
    }

    #[inline]
    pub fn start_pixel_sample(&mut self, p: [i32; 2], sample_index: i32, dim: i32) {
        self.pixel = p;
        self.dimension = dim.max(2);
        let m = log2_int(self.scale as u64) as u32;
        self.sobol_index = sobol_interval_to_index(m, sample_index as i64 as u64, p) as i64;
    }

    #[inline]
    fn sample_dimension(&self, dimension: i32) -> f32 {
        let a = self.sobol_index as u64;
        let d = dimension as usize;
        if self.randomize == RandomizeStrategy::None {
            return sobol_sample(a, d, NoRandomizer);
        }
        let h = hash(&(dimension, self.seed)) as u32;
        match self.randomize {
            RandomizeStrategy::PermuteDigits => sobol_sample(a, d, BinaryPermuteScrambler(h)),
            RandomizeStrategy::FastOwen => sobol_sample(a, d, FastOwenScrambler(h)),
            _ => sobol_sample(a, d, OwenScrambler(h)),
        }
    }

    #[inline]
    pub fn get_1d(&mut self) -> f32 {
        if self.dimension >= N_SOBOL_DIMENSIONS as i32 {
            self.dimension = 2;
        }
        let d = self.dimension;
        self.dimension += 1;
        self.sample_dimension(d)
    }

    #[inline]
    pub fn get_2d(&mut self) -> [f32; 2] {
        if self.dimension + 1 >= N_SOBOL_DIMENSIONS as i32 {
            self.dimension = 2;
        }
        let d = self.dimension;
        let u = [self.sample_dimension(d), self.sample_dimension(d + 1)];
        self.dimension += 2;
        u
    }

    #[inline]
    pub fn get_pixel_2d(&mut self) -> [f32; 2] {
        let a = self.sobol_index as u64;
        let mut u = [
            sobol_sample(a, 0, NoRandomizer),
            sobol_sample(a, 1, NoRandomizer),
        ];
        for (dim, v) in u.iter_mut().enumerate() {
            // pbrt-v4's Clamp(u * scale - pixel, 0, OneMinusEpsilon).
            *v = (*v * self.scale as f32 - self.pixel[dim] as f32).clamp(0.0, ONE_MINUS_EPSILON);
        }
        u
    }
}
