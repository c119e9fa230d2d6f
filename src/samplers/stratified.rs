//! `stratified` (pbrt-v4 `StratifiedSampler`, book §8.5): each dimension
//! (1D or 2D) is split into `xsamples · ysamples` strata; pixel sample `i`
//! takes stratum `PermutationElement(i, n, Hash(pixel, dimension, seed))`,
//! so the strata are used once each, in an order that differs per pixel and
//! dimension, jittered by PCG32 values from the pixel's stream.
//!
//! Parameters: `bool jitter` true, `integer xsamples` 4, `integer ysamples`
//! 4, `integer seed` (`--seed`). `--spp n` replaces the counts by x = n / d,
//! y = n / x with d the largest divisor of n at most sqrt(n); `--quick`
//! makes them 1 × 1.
//!
//! Deviation: pbrt-v4 returns `(stratum + jitter) / n` unclamped, which is
//! exactly 1.0 when the last stratum's jitter rounds up; we clamp to the
//! largest float below 1 so that every value lies in [0, 1).

use crate::scene::options::PbrtOptions;
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result};
use crate::util::hash::hash;
use crate::util::lowdiscrepancy::{permutation_element, ONE_MINUS_EPSILON};
use crate::util::rng::Rng;

#[derive(Clone, Debug)]
pub struct StratifiedSampler {
    x_pixel_samples: i32,
    y_pixel_samples: i32,
    seed: i32,
    jitter: bool,
    rng: Rng,
    pixel: [i32; 2],
    sample_index: i32,
    dimension: i32,
}

impl StratifiedSampler {
    /// `x_pixel_samples` and `y_pixel_samples` must be positive.
    pub fn new(
        x_pixel_samples: i32,
        y_pixel_samples: i32,
        jitter: bool,
        seed: i32,
    ) -> StratifiedSampler {
        StratifiedSampler {
            x_pixel_samples: x_pixel_samples.max(1),
            y_pixel_samples: y_pixel_samples.max(1),
            seed,
            jitter,
            rng: Rng::new(),
            pixel: [0, 0],
            sample_index: 0,
            dimension: 0,
        }
    }

    /// pbrt-v4 `StratifiedSampler::Create`.
    pub fn create(
        params: &ParameterDictionary,
        options: &PbrtOptions,
        loc: Option<&FileLoc>,
    ) -> Result<StratifiedSampler> {
        let jitter = params.get_one_bool("jitter", true)?;
        let mut x = params.get_one_int("xsamples", 4)?;
        let mut y = params.get_one_int("ysamples", 4)?;
        if let Some(n) = options.pixel_samples {
            super::check_positive(n, "pixelsamples", params, loc)?;
            (x, y) = factor_spp(n);
        }
        if options.quick_render {
            x = 1;
            y = 1;
        }
        super::check_positive(x, "xsamples", params, loc)?;
        super::check_positive(y, "ysamples", params, loc)?;
        let seed = super::seed(params, options)?;
        Ok(StratifiedSampler::new(x, y, jitter, seed))
    }

    pub fn x_pixel_samples(&self) -> i32 {
        self.x_pixel_samples
    }

    pub fn y_pixel_samples(&self) -> i32 {
        self.y_pixel_samples
    }

    pub fn jitter(&self) -> bool {
        self.jitter
    }

    #[inline]
    pub fn samples_per_pixel(&self) -> i32 {
        self.x_pixel_samples.saturating_mul(self.y_pixel_samples)
    }

    #[inline]
    pub fn start_pixel_sample(&mut self, p: [i32; 2], index: i32, dim: i32) {
        self.pixel = p;
        self.sample_index = index;
        self.dimension = dim;
        self.rng.set_sequence(hash(&(p, self.seed)));
        let offset = (index as i64 as u64)
            .wrapping_mul(65536)
            .wrapping_add(dim as i64 as u64);
        self.rng.advance(offset as i64);
    }

    #[inline]
    fn stratum(&self) -> i32 {
        let h = hash(&(self.pixel, self.dimension, self.seed));
        permutation_element(
            self.sample_index as u32,
            self.samples_per_pixel() as u32,
            h as u32,
        )
    }

    #[inline]
    pub fn get_1d(&mut self) -> f32 {
        let stratum = self.stratum();
        self.dimension = self.dimension.wrapping_add(1);
        let delta = if self.jitter {
            self.rng.uniform_f32()
        } else {
            0.5
        };
        ((stratum as f32 + delta) / self.samples_per_pixel() as f32).min(ONE_MINUS_EPSILON)
    }

    #[inline]
    pub fn get_2d(&mut self) -> [f32; 2] {
        let stratum = self.stratum();
        self.dimension = self.dimension.wrapping_add(2);
        let (x, y) = (
            stratum % self.x_pixel_samples,
            stratum / self.x_pixel_samples,
        );
        let dx = if self.jitter {
            self.rng.uniform_f32()
        } else {
            0.5
        };
        let dy = if self.jitter {
            self.rng.uniform_f32()
        } else {
            0.5
        };
        [
            ((x as f32 + dx) / self.x_pixel_samples as f32).min(ONE_MINUS_EPSILON),
            ((y as f32 + dy) / self.y_pixel_samples as f32).min(ONE_MINUS_EPSILON),
        ]
    }

    #[inline]
    pub fn get_pixel_2d(&mut self) -> [f32; 2] {
        self.get_2d()
    }
}

/// pbrt-v4's factoring of `--spp n` into (x, y): d = the largest divisor of
/// n at most sqrt(n), x = n / d, y = n / x.
pub fn factor_spp(n: i32) -> (i32, i32) {
    let n = n.max(1);
    let mut div = ((n as f64).sqrt() as i32).max(1);
    while n % div != 0 {
        div -= 1;
    }
    let x = n / div;
    (x, n / x)
}
