//! The power light sampler (pbrt-v4 `PowerLightSampler`) and the alias
//! table it samples with (pbrt-v4 `AliasTable`, book §A.1; Walker 1977,
//! Vose 1991): O(1) sampling of a discrete distribution.

use crate::lights::Light;
use crate::spectrum::SampledWavelengths;
use crate::util::rng::ONE_MINUS_EPSILON;

use super::SampledLight;

#[derive(Clone, Copy, Debug, Default, PartialEq)]
struct Bin {
    /// Probability of keeping this bin's own outcome.
    q: f32,
    /// The outcome's probability.
    p: f32,
    /// The other outcome of the bin (`None` when `q` is 1).
    alias: Option<u32>,
}

/// A discrete distribution as n equal bins, each holding one or two
/// outcomes.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct AliasTable {
    bins: Vec<Bin>,
}

impl AliasTable {
    /// From non-negative weights with a positive sum; `None` otherwise.
    pub fn new(weights: &[f32]) -> Option<AliasTable> {
        let sum: f64 = weights.iter().map(|&w| w as f64).sum();
        if weights.is_empty()
            || sum.is_nan()
            || sum <= 0.0
            || weights.iter().any(|&w| w.is_nan() || w < 0.0)
        {
            return None;
        }
        let n = weights.len();
        let mut bins: Vec<Bin> = weights
            .iter()
            .map(|&w| Bin {
                q: 0.0,
                p: (w as f64 / sum) as f32,
                alias: None,
            })
            .collect();
        // Work lists of (scaled probability, index) below and above 1.
        let mut under: Vec<(f64, usize)> = Vec::new();
        let mut over: Vec<(f64, usize)> = Vec::new();
        for (i, b) in bins.iter().enumerate() {
            let p_hat = b.p as f64 * n as f64;
            if p_hat < 1.0 {
                under.push((p_hat, i));
            } else {
                over.push((p_hat, i));
            }
        }
        while let (Some(&un), Some(&ov)) = (under.last(), over.last()) {
            under.pop();
            over.pop();
            bins[un.1].q = un.0 as f32;
            bins[un.1].alias = Some(ov.1 as u32);
            let excess = un.0 + ov.0 - 1.0;
            if excess < 1.0 {
                under.push((excess, ov.1));
            } else {
                over.push((excess, ov.1));
            }
        }
        for (_, i) in over.into_iter().chain(under) {
            bins[i].q = 1.0;
            bins[i].alias = None;
        }
        Some(AliasTable { bins })
    }

    pub fn len(&self) -> usize {
        self.bins.len()
    }

    pub fn is_empty(&self) -> bool {
        self.bins.is_empty()
    }

    /// The probability of outcome `i`.
    pub fn pmf(&self, i: usize) -> f32 {
        self.bins.get(i).map_or(0.0, |b| b.p)
    }

    /// An outcome, its probability and `u` remapped to `[0,1)`.
    pub fn sample(&self, u: f32) -> Option<(usize, f32, f32)> {
        let n = self.bins.len();
        if n == 0 {
            return None;
        }
        let offset = ((u * n as f32) as usize).min(n - 1);
        let up = (u * n as f32 - offset as f32).min(ONE_MINUS_EPSILON);
        let b = &self.bins[offset];
        match b.alias {
            Some(a) if up >= b.q => {
                let a = a as usize;
                let ur = ((up - b.q) / (1.0 - b.q)).min(ONE_MINUS_EPSILON);
                Some((a, self.bins[a].p, ur))
            }
            _ => Some((offset, b.p, (up / b.q).min(ONE_MINUS_EPSILON))),
        }
    }
}

/// Lights in proportion to their power.
#[derive(Clone, Debug)]
pub struct PowerLightSampler {
    alias: Option<AliasTable>,
}

impl PowerLightSampler {
    /// Power is `phi` at the visible-importance wavelengths of `u = 0.5`
    /// divided by their densities and averaged; if every light has zero
    /// power they are sampled uniformly.
    pub fn new(lights: &[Light]) -> PowerLightSampler {
        if lights.is_empty() {
            return PowerLightSampler { alias: None };
        }
        let lambda = SampledWavelengths::sample_visible(0.5);
        let mut power: Vec<f32> = lights
            .iter()
            .map(|l| {
                let p = l.phi(&lambda).safe_div(lambda.pdf()).average();
                if p.is_finite() && p > 0.0 {
                    p
                } else {
                    0.0
                }
            })
            .collect();
        if power.iter().sum::<f32>() == 0.0 {
            power.fill(1.0);
        }
        PowerLightSampler {
            alias: AliasTable::new(&power),
        }
    }

    pub fn sample(&self, u: f32) -> Option<SampledLight> {
        let (i, p, _) = self.alias.as_ref()?.sample(u)?;
        Some(SampledLight { light: i as u32, p })
    }

    pub fn pmf(&self, light: u32) -> f32 {
        self.alias.as_ref().map_or(0.0, |a| a.pmf(light as usize))
    }
}
