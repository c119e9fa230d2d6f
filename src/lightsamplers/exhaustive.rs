//! The exhaustive light sampler (pbrt-v4 `ExhaustiveLightSampler`): every
//! bounded light's importance is evaluated at the reference point and one
//! is chosen in proportion by weighted reservoir sampling, seeded from the
//! sample value as pbrt-v4 seeds it; infinite lights are chosen uniformly
//! with probability `n_inf / (n_inf + 1)`.

use crate::lights::{Light, LightBounds, LightSampleContext};
use crate::util::hash::mix_bits;
use crate::util::rng::{Rng, ONE_MINUS_EPSILON};

use super::{uniform_pmf, uniform_sample, SampledLight};

/// Importance sampling over all bounded lights at each lookup.
#[derive(Clone, Debug)]
pub struct ExhaustiveLightSampler {
    n_lights: usize,
    bounded_lights: Vec<u32>,
    light_bounds: Vec<LightBounds>,
    infinite_lights: Vec<u32>,
    /// For each light, its position in `bounded_lights`.
    bounded_index: Vec<Option<u32>>,
}

impl ExhaustiveLightSampler {
    pub fn new(lights: &[Light]) -> ExhaustiveLightSampler {
        let mut s = ExhaustiveLightSampler {
            n_lights: lights.len(),
            bounded_lights: Vec::new(),
            light_bounds: Vec::new(),
            infinite_lights: Vec::new(),
            bounded_index: vec![None; lights.len()],
        };
        for (i, light) in lights.iter().enumerate() {
            match light.bounds() {
                Some(lb) => {
                    s.bounded_index[i] = Some(s.bounded_lights.len() as u32);
                    s.bounded_lights.push(i as u32);
                    s.light_bounds.push(lb);
                }
                None => s.infinite_lights.push(i as u32),
            }
        }
        s
    }

    fn p_infinite(&self) -> f32 {
        let n_inf = self.infinite_lights.len() as f32;
        let denom = n_inf
            + if self.light_bounds.is_empty() {
                0.0
            } else {
                1.0
            };
        if denom == 0.0 {
            0.0
        } else {
            n_inf / denom
        }
    }

    pub fn sample(&self, ctx: &LightSampleContext, u: f32) -> Option<SampledLight> {
        let p_inf = self.p_infinite();
        if u < p_inf {
            let n = self.infinite_lights.len();
            let index = (((u / p_inf) * n as f32) as usize).min(n - 1);
            return Some(SampledLight {
                light: self.infinite_lights[index],
                p: p_inf / n as f32,
            });
        }
        let u = ((u - p_inf) / (1.0 - p_inf)).min(ONE_MINUS_EPSILON);
        let mut rng = Rng::with_sequence(mix_bits(u.to_bits() as u64));
        // Weighted reservoir sampling (one uniform number per light, as
        // pbrt-v4's `WeightedReservoirSampler::Add`).
        let (mut weight_sum, mut chosen) = (0.0f32, None);
        for (i, lb) in self.light_bounds.iter().enumerate() {
            let w = lb.importance(ctx.p(), ctx.n);
            weight_sum += w;
            if rng.uniform_f32() < w / weight_sum {
                chosen = Some((i, w));
            }
        }
        let (i, w) = chosen.filter(|_| weight_sum > 0.0)?;
        Some(SampledLight {
            light: self.bounded_lights[i],
            p: (1.0 - p_inf) * w / weight_sum,
        })
    }

    pub fn pmf(&self, ctx: &LightSampleContext, light: u32) -> f32 {
        let Some(&slot) = self.bounded_index.get(light as usize) else {
            return 0.0;
        };
        let Some(bi) = slot else {
            let n = self.infinite_lights.len() as f32;
            return 1.0
                / (n + if self.light_bounds.is_empty() {
                    0.0
                } else {
                    1.0
                });
        };
        let mut sum = 0.0f32;
        let mut mine = 0.0f32;
        for (i, lb) in self.light_bounds.iter().enumerate() {
            let imp = lb.importance(ctx.p(), ctx.n);
            sum += imp;
            if i == bi as usize {
                mine = imp;
            }
        }
        if sum == 0.0 {
            return 0.0;
        }
        mine / sum * (1.0 - self.p_infinite())
    }

    /// Uniform over all lights.
    pub fn sample_no_ctx(&self, u: f32) -> Option<SampledLight> {
        uniform_sample(self.n_lights, u)
    }

    pub fn pmf_no_ctx(&self, light: u32) -> f32 {
        uniform_pmf(self.n_lights, light)
    }
}
