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
    /// The permuted digits that come from the pixel alone, per dimension
    /// below [`CACHED_DIMENSIONS`], for the pixel of the current sample.
    pixel_digits: PixelDigits,
}

/// Dimensions whose pixel digits [`PixelDigits`] keeps.
const CACHED_DIMENSIONS: usize = 64;

/// A digit of the sample index whose bits and higher bits all lie above the
/// sample-number bits depends only on the pixel and the dimension, so it is
/// the same for every sample of a pixel; the renderer takes a pixel's
/// samples one after another, so those digits (7 of 10 at 128² and 64 spp)
/// are permuted once per pixel and dimension instead of once per sample.
/// The cache changes no result: `sample_index` ORs the same bits.
#[derive(Clone, Debug)]
struct PixelDigits {
    /// The pixel (`morton_index >> log2 spp`) the entries belong to.
    pixel: u64,
    /// Bit d: `bits[d]` holds dimension d's pixel digits.
    valid: u64,
    /// Boxed, so the `Sampler` enum stays small (there is one sampler per
    /// thread, and the box is read once per sample index).
    bits: Box<[u64; CACHED_DIMENSIONS]>,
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
            pixel_digits: PixelDigits { pixel: 0, valid: 0, bits: Box::new([0; CACHED_DIMENSIONS]) },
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
        let pixel = self.morton_index >> self.log2_samples_per_pixel;
        if pixel != self.pixel_digits.pixel {
            self.pixel_digits.pixel = pixel;
            self.pixel_digits.valid = 0;
        }
    }

    /// The global Sobol' index of the current sample in the current
    /// dimension (pbrt-v4 `GetSampleIndex`), with the digits that depend on
    /// the pixel alone from [`PixelDigits`].
    #[inline]
    pub fn sample_index(&mut self) -> u64 {
        // The digits at or above bit `log2 spp` come from the pixel alone
        // (their higher digits too); a sample index in [0, spp) does not
        // reach them.
        let split = self.first_pixel_digit();
        let d = self.dimension;
        let pixel_bits = if (0..CACHED_DIMENSIONS as i32).contains(&d) {
            let bit = 1u64 << d;
            if self.pixel_digits.valid & bit == 0 {
                self.pixel_digits.bits[d as usize] = self.permuted_digits(split, self.n_base4_digits);
                self.pixel_digits.valid |= bit;
            }
            self.pixel_digits.bits[d as usize]
        } else {
            self.permuted_digits(split, self.n_base4_digits)
        };
        pixel_bits | self.sample_digits(split)
    }

    /// The sample index computed digit by digit with no cache (pbrt-v4
    /// `GetSampleIndex` as written), for tests of the cache.
    pub fn sample_index_uncached(&self) -> u64 {
        let split = self.first_pixel_digit();
        self.permuted_digits(split, self.n_base4_digits) | self.sample_digits(split)
    }

    /// Whether the sample count is an odd power of 2: then the lowest bit
    /// is a base-2 digit of its own.
    #[inline]
    fn odd_power(&self) -> bool {
        self.log2_samples_per_pixel & 1 != 0
    }

    /// The bit where base-4 digit `i` starts.
    #[inline]
    fn digit_shift(&self, i: i32) -> i32 {
        2 * i - self.odd_power() as i32
    }

    /// The lowest base-4 digit whose bits lie at or above `log2 spp`.
    #[inline]
    fn first_pixel_digit(&self) -> i32 {
        // digit_shift(i) >= log2 spp  <=>  2i >= log2 spp + odd.
        (self.log2_samples_per_pixel + self.odd_power() as i32 + 1) / 2
    }

    /// Digits `lo..hi` of the sample index (each permuted by one of the 24
    /// permutations of four, chosen by hashing the digits above it with the
    /// dimension), ORed together in place.
    #[inline]
    fn permuted_digits(&self, lo: i32, hi: i32) -> u64 {
        let salt = 0x55555555u32.wrapping_mul(self.dimension as u32) as u64;
        let mut bits = 0u64;
        for i in lo.max(self.odd_power() as i32)..hi {
            let shift = self.digit_shift(i) as u32;
            let below = self.morton_index.checked_shr(shift).unwrap_or(0);
            let digit = (below & 3) as usize;
            let higher_digits = below >> 2;
            let p = ((mix_bits(higher_digits ^ salt) >> 24) % 24) as usize;
            bits |= (PERMUTATIONS_4[p][digit] as u64).checked_shl(shift).unwrap_or(0);
        }
        bits
    }

    /// The digits below `split` (those that involve the sample number),
    /// with the odd power's lowest bit.
    #[inline]
    fn sample_digits(&self, split: i32) -> u64 {
        let mut bits = self.permuted_digits(0, split.min(self.n_base4_digits));
        if self.odd_power() {
            let salt = 0x55555555u32.wrapping_mul(self.dimension as u32) as u64;
            let digit = self.morton_index & 1;
            bits |= digit ^ (mix_bits((self.morton_index >> 1) ^ salt) & 1);
        }
        bits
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
