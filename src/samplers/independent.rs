//! `independent` (pbrt-v4 `IndependentSampler`, book §8.3): uniform random
//! values from PCG32. Each pixel gets its own stream, `Hash(pixel, seed)`,
//! and each pixel sample starts 65536 steps after the previous one, offset
//! by the starting dimension.
//!
//! Parameters: `integer pixelsamples` 4 (not changed by `--quick`),
//! `integer seed` (`--seed`).

use crate::scene::options::PbrtOptions;
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result};
use crate::util::hash::hash;
use crate::util::rng::Rng;

#[derive(Clone, Debug)]
pub struct IndependentSampler {
    samples_per_pixel: i32,
    seed: i32,
    rng: Rng,
}

impl IndependentSampler {
    pub fn new(samples_per_pixel: i32, seed: i32) -> IndependentSampler {
        IndependentSampler {
            samples_per_pixel,
            seed,
            rng: Rng::new(),
        }
    }

    /// pbrt-v4 `IndependentSampler::Create`.
    pub fn create(
        params: &ParameterDictionary,
        options: &PbrtOptions,
        loc: Option<&FileLoc>,
    ) -> Result<IndependentSampler> {
        let n = super::pixel_samples(params, 4, options, false, loc)?;
        let seed = super::seed(params, options)?;
        Ok(IndependentSampler::new(n, seed))
    }

    pub fn samples_per_pixel(&self) -> i32 {
        self.samples_per_pixel
    }

    pub fn seed(&self) -> i32 {
        self.seed
    }

    #[inline]
    pub fn start_pixel_sample(&mut self, p: [i32; 2], sample_index: i32, dimension: i32) {
        self.rng.set_sequence(hash(&(p, self.seed)));
        // pbrt-v4: sampleIndex * 65536ull + dimension, in 64-bit unsigned.
        let offset = (sample_index as i64 as u64)
            .wrapping_mul(65536)
            .wrapping_add(dimension as i64 as u64);
        self.rng.advance(offset as i64);
    }

    #[inline]
    pub fn get_1d(&mut self) -> f32 {
        self.rng.uniform_f32()
    }

    #[inline]
    pub fn get_2d(&mut self) -> [f32; 2] {
        let x = self.rng.uniform_f32();
        let y = self.rng.uniform_f32();
        [x, y]
    }

    #[inline]
    pub fn get_pixel_2d(&mut self) -> [f32; 2] {
        self.get_2d()
    }
}
