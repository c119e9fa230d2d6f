//! Light samplers (book §12.6; pbrt-v4 `lightsamplers.h`,
//! `lightsamplers.cpp`, `base/lightsampler.h`): choosing one light per
//! shading point, with its probability.
//!
//! - `uniform`: every light equally likely;
//! - `power`: in proportion to emitted power (luminance-weighted, as
//!   pbrt-v4: `phi` at visible-importance wavelengths divided by their
//!   densities, averaged), through an alias table;
//! - `bvh` (the default): pbrt-v4's light BVH (Conty Estevez and Kulla
//!   2018) over the lights with bounds, traversed by the importance of
//!   each child at the reference point; infinite and distant lights are
//!   chosen uniformly with probability `n_inf / (n_inf + 1)`;
//! - `exhaustive`: the importance of every bounded light evaluated at each
//!   lookup (weighted reservoir sampling), infinite lights as for `bvh`.
//!
//! Lights are referred to by their index in the slice the sampler was
//! built from. Build samplers after the lights' `preprocess`.
//!
//! # Deviations from pbrt-v4
//! - The BVH and exhaustive samplers' `pmf` is 0 for a bounded light of
//!   zero power (never sampled); pbrt-v4's BVH returns the infinite-light
//!   probability for it.
//! - BVH bit trails are 64 bits, and splits deeper than 63 − ⌈log₂ n⌉
//!   become median splits, so any number of lights fits (pbrt-v4: 32-bit
//!   trails, which overflow past depth 32).

mod bvh;
mod exhaustive;
mod power;

use crate::lights::{Light, LightSampleContext};
use crate::scene::Result;
use crate::util::error::{FileLoc, Reporter};

pub use bvh::{BvhLightSampler, CompactLightBounds};
pub use exhaustive::ExhaustiveLightSampler;
pub use power::{AliasTable, PowerLightSampler};

/// A chosen light (its index) and the probability of choosing it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampledLight {
    pub light: u32,
    pub p: f32,
}

/// Every light with probability 1/n.
#[derive(Clone, Debug)]
pub struct UniformLightSampler {
    n: usize,
}

impl UniformLightSampler {
    pub fn new(lights: &[Light]) -> UniformLightSampler {
        UniformLightSampler { n: lights.len() }
    }

    pub fn sample(&self, u: f32) -> Option<SampledLight> {
        uniform_sample(self.n, u)
    }

    pub fn pmf(&self, light: u32) -> f32 {
        uniform_pmf(self.n, light)
    }
}

/// Index `⌊u n⌋` (clamped) with probability 1/n.
pub(crate) fn uniform_sample(n: usize, u: f32) -> Option<SampledLight> {
    if n == 0 {
        return None;
    }
    let i = ((u * n as f32) as usize).min(n - 1);
    Some(SampledLight {
        light: i as u32,
        p: 1.0 / n as f32,
    })
}

pub(crate) fn uniform_pmf(n: usize, light: u32) -> f32 {
    if (light as usize) < n {
        1.0 / n as f32
    } else {
        0.0
    }
}

/// One of pbrt-v4's light samplers.
#[derive(Clone, Debug)]
pub enum LightSampler {
    Uniform(UniformLightSampler),
    Power(PowerLightSampler),
    Bvh(BvhLightSampler),
    Exhaustive(ExhaustiveLightSampler),
}

impl LightSampler {
    /// The sampler called `name` over `lights` (pbrt-v4
    /// `LightSampler::Create`): an unknown name is reported as an error to
    /// `reporter` and the BVH sampler is used.
    pub fn create(
        name: &str,
        lights: &[Light],
        loc: Option<&FileLoc>,
        reporter: &mut Reporter,
    ) -> Result<LightSampler> {
        Ok(match name {
            "uniform" => LightSampler::Uniform(UniformLightSampler::new(lights)),
            "power" => LightSampler::Power(PowerLightSampler::new(lights)),
            "bvh" => LightSampler::Bvh(BvhLightSampler::new(lights)),
            "exhaustive" => LightSampler::Exhaustive(ExhaustiveLightSampler::new(lights)),
            _ => {
                reporter.error(
                    loc,
                    format!("Light sample distribution type \"{name}\" unknown. Using \"bvh\"."),
                );
                LightSampler::Bvh(BvhLightSampler::new(lights))
            }
        })
    }

    /// A light for the reference point `ctx` from `u ∈ [0,1)`.
    #[inline]
    pub fn sample(&self, ctx: &LightSampleContext, u: f32) -> Option<SampledLight> {
        match self {
            LightSampler::Uniform(s) => s.sample(u),
            LightSampler::Power(s) => s.sample(u),
            LightSampler::Bvh(s) => s.sample(ctx, u),
            LightSampler::Exhaustive(s) => s.sample(ctx, u),
        }
    }

    /// The probability that [`LightSampler::sample`] at `ctx` picks `light`.
    #[inline]
    pub fn pmf(&self, ctx: &LightSampleContext, light: u32) -> f32 {
        match self {
            LightSampler::Uniform(s) => s.pmf(light),
            LightSampler::Power(s) => s.pmf(light),
            LightSampler::Bvh(s) => s.pmf(ctx, light),
            LightSampler::Exhaustive(s) => s.pmf(ctx, light),
        }
    }

    /// A light chosen without a reference point (for paths starting at
    /// lights).
    pub fn sample_no_ctx(&self, u: f32) -> Option<SampledLight> {
        match self {
            LightSampler::Uniform(s) => s.sample(u),
            LightSampler::Power(s) => s.sample(u),
            LightSampler::Bvh(s) => s.sample_no_ctx(u),
            LightSampler::Exhaustive(s) => s.sample_no_ctx(u),
        }
    }

    /// The probability that [`LightSampler::sample_no_ctx`] picks `light`.
    pub fn pmf_no_ctx(&self, light: u32) -> f32 {
        match self {
            LightSampler::Uniform(s) => s.pmf(light),
            LightSampler::Power(s) => s.pmf(light),
            LightSampler::Bvh(s) => s.pmf_no_ctx(light),
            LightSampler::Exhaustive(s) => s.pmf_no_ctx(light),
        }
    }
}
