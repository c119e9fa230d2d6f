//! Statistics for the sampling tests (shared by tests/sampling.rs and
//! tests/shapes.rs): Pearson's chi-square goodness-of-fit test with its
//! p-value from the regularised incomplete gamma function (Numerical
//! Recipes §6.2: series below a + 1, Lentz's continued fraction above),
//! bins of expected count under 5 pooled as Mitsuba's test does.
#![allow(dead_code)]

/// Per-test significance level: a correct sampler fails one given test with
/// this probability (the seeds are fixed, so a run is reproducible).
pub const SIGNIFICANCE: f64 = 1e-4;

fn ln_gamma(x: f64) -> f64 {
    // Lanczos (g = 7, n = 9), accurate to ~1e-15 for x > 0.
    const C: [f64; 9] = [
        0.999_999_999_999_809_9,
        676.520_368_121_885_1,
        -1_259.139_216_722_402_8,
        771.323_428_777_653_1,
        -176.615_029_162_140_6,
        12.507_343_278_686_905,
        -0.138_571_095_265_720_12,
        9.984_369_578_019_572e-6,
        1.505_632_735_149_311_6e-7,
    ];
    if x < 0.5 {
        return (std::f64::consts::PI / (std::f64::consts::PI * x).sin()).ln() - ln_gamma(1.0 - x);
    }
    let x = x - 1.0;
    let mut a = C[0];
    let t = x + 7.5;
    for (i, &c) in C.iter().enumerate().skip(1) {
        a += c / (x + i as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (x + 0.5) * t.ln() - t + a.ln()
}

/// Q(a, x) = Γ(a, x) / Γ(a), the upper regularised incomplete gamma.
pub fn gamma_q(a: f64, x: f64) -> f64 {
    if x <= 0.0 {
        return 1.0;
    }
    let gln = ln_gamma(a);
    if x < a + 1.0 {
        let mut ap = a;
        let mut sum = 1.0 / a;
        let mut del = sum;
        for _ in 0..10_000 {
            ap += 1.0;
            del *= x / ap;
            sum += del;
            if del.abs() < sum.abs() * 1e-15 {
                break;
            }
        }
        1.0 - sum * (-x + a * x.ln() - gln).exp()
    } else {
        let tiny = 1e-300;
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / tiny;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..10_000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < tiny {
                d = tiny;
            }
            c = b + an / c;
            if c.abs() < tiny {
                c = tiny;
            }
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-15 {
                break;
            }
        }
        (-x + a * x.ln() - gln).exp() * h
    }
}

/// Result of [`chi_square`].
#[derive(Debug)]
pub struct ChiSquare {
    pub statistic: f64,
    pub dof: usize,
    pub p_value: f64,
    /// A sample fell in a bin of expected count 0.
    pub impossible_sample: bool,
}

impl ChiSquare {
    pub fn passes(&self) -> bool {
        !self.impossible_sample && self.p_value >= SIGNIFICANCE
    }
}

/// Pearson's test of `observed` counts against `expected` ones (same
/// total). Bins expected below 5 are pooled into one bin; if that pool is
/// itself below 5 it joins the smallest remaining bin.
pub fn chi_square(observed: &[f64], expected: &[f64]) -> ChiSquare {
    assert_eq!(observed.len(), expected.len());
    let mut impossible = false;
    let mut bins: Vec<(f64, f64)> = Vec::new();
    let (mut pool_o, mut pool_e) = (0.0, 0.0);
    for (&o, &e) in observed.iter().zip(expected) {
        if e <= 0.0 {
            if o > 0.0 {
                impossible = true;
            }
            continue;
        }
        if e < 5.0 {
            pool_o += o;
            pool_e += e;
        } else {
            bins.push((o, e));
        }
    }
    if pool_e > 0.0 {
        if pool_e >= 5.0 || bins.is_empty() {
            bins.push((pool_o, pool_e));
        } else {
            let k = (0..bins.len())
                .min_by(|&a, &b| bins[a].1.total_cmp(&bins[b].1))
                .unwrap();
            bins[k].0 += pool_o;
            bins[k].1 += pool_e;
        }
    }
    let statistic: f64 = bins.iter().map(|&(o, e)| (o - e) * (o - e) / e).sum();
    let dof = bins.len().saturating_sub(1).max(1);
    let p_value = gamma_q(dof as f64 / 2.0, statistic / 2.0);
    ChiSquare {
        statistic,
        dof,
        p_value,
        impossible_sample: impossible,
    }
}

/// Asserts that the histogram passes, naming the test on failure.
pub fn assert_chi_square(name: &str, observed: &[f64], expected: &[f64]) {
    let r = chi_square(observed, expected);
    assert!(
        r.passes(),
        "{name}: chi-square {:.2} with {} dof, p = {:.3e} (level {:e}), impossible sample: {}",
        r.statistic,
        r.dof,
        r.p_value,
        SIGNIFICANCE,
        r.impossible_sample
    );
}

/// A small deterministic generator for test inputs (SplitMix64), so the
/// tests do not depend on the library's own RNG.
pub struct TestRng(u64);

impl TestRng {
    pub fn new(seed: u64) -> TestRng {
        TestRng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ 0xD1B5_4A32_D192_ED03)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// Uniform in [0, 1) as f32 (never 1).
    pub fn f32(&mut self) -> f32 {
        ((self.next_u64() >> 40) as f32) * (1.0 / (1u64 << 24) as f32)
    }

    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.f64()
    }

    /// 10^x with x uniform in [-e, e] (pbrt-v4's test `pExp`).
    pub fn exp10(&mut self, e: f64) -> f64 {
        10f64.powf(self.range(-e, e))
    }

    pub fn below(&mut self, n: usize) -> usize {
        (self.f64() * n as f64) as usize % n.max(1)
    }
}

/// Checks of the statistics themselves, run from the test binaries that
/// include this module.
pub fn self_check() {
    // Q(1, x) = e^-x; Q(k/2, x/2) at the chi-square 95% point for 1 and 10 dof.
    assert!((gamma_q(1.0, 2.0) - (-2.0f64).exp()).abs() < 1e-12);
    assert!((gamma_q(0.5, 3.841_458_8 / 2.0) - 0.05).abs() < 1e-6);
    assert!((gamma_q(5.0, 18.307_038 / 2.0) - 0.05).abs() < 1e-6);
    // A fair histogram passes; a biased one fails.
    let mut rng = TestRng::new(1);
    let n = 100_000;
    let mut fair = vec![0.0; 50];
    let mut biased = vec![0.0; 50];
    for _ in 0..n {
        let u = rng.f64();
        fair[(u * 50.0) as usize] += 1.0;
        biased[((u.powf(1.1)) * 50.0) as usize] += 1.0;
    }
    let expected = vec![n as f64 / 50.0; 50];
    assert!(chi_square(&fair, &expected).passes());
    assert!(!chi_square(&biased, &expected).passes());
}
