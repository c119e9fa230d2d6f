//! `SampledSpectrum` and `SampledWavelengths`: a spectrum's values at the
//! four wavelengths a camera sample carries, and those wavelengths with their
//! sampling densities (pbrt-v4 `util/spectrum.h`, book §4.5.4–4.5.5).

use std::ops::{
    Add, AddAssign, Div, DivAssign, Index, IndexMut, Mul, MulAssign, Neg, Sub, SubAssign,
};

use super::{cie, CIE_Y_INTEGRAL, LAMBDA_MAX, LAMBDA_MIN, N_SPECTRUM_SAMPLES};

/// Values of a spectrum at the `N_SPECTRUM_SAMPLES` wavelengths of a
/// [`SampledWavelengths`].
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct SampledSpectrum {
    pub values: [f32; N_SPECTRUM_SAMPLES],
}

impl SampledSpectrum {
    /// Every sample set to `c`.
    #[inline]
    pub fn splat(c: f32) -> Self {
        SampledSpectrum {
            values: [c; N_SPECTRUM_SAMPLES],
        }
    }

    #[inline]
    pub fn new(values: [f32; N_SPECTRUM_SAMPLES]) -> Self {
        SampledSpectrum { values }
    }

    #[inline]
    fn map(self, f: impl Fn(f32) -> f32) -> Self {
        SampledSpectrum {
            values: self.values.map(f),
        }
    }

    #[inline]
    fn zip(self, o: Self, f: impl Fn(f32, f32) -> f32) -> Self {
        let mut r = self;
        for i in 0..N_SPECTRUM_SAMPLES {
            r.values[i] = f(self.values[i], o.values[i]);
        }
        r
    }

    /// True when any sample is non-zero (pbrt-v4's `operator bool`).
    #[inline]
    pub fn is_nonzero(&self) -> bool {
        self.values.iter().any(|&v| v != 0.0)
    }

    #[inline]
    pub fn has_nans(&self) -> bool {
        self.values.iter().any(|v| v.is_nan())
    }

    #[inline]
    pub fn min_component_value(&self) -> f32 {
        self.values.iter().copied().fold(self.values[0], f32::min)
    }

    #[inline]
    pub fn max_component_value(&self) -> f32 {
        self.values.iter().copied().fold(self.values[0], f32::max)
    }

    #[inline]
    pub fn average(&self) -> f32 {
        self.values.iter().sum::<f32>() / N_SPECTRUM_SAMPLES as f32
    }

    /// `a / b` per sample, 0 where `b` is 0 (pbrt-v4 `SafeDiv`).
    #[inline]
    pub fn safe_div(self, b: SampledSpectrum) -> Self {
        self.zip(b, |x, y| if y != 0.0 { x / y } else { 0.0 })
    }

    #[inline]
    pub fn clamp(self, low: f32, high: f32) -> Self {
        self.map(|v| v.max(low).min(high))
    }

    #[inline]
    pub fn clamp_zero(self) -> Self {
        self.map(|v| v.max(0.0))
    }

    #[inline]
    pub fn sqrt(self) -> Self {
        self.map(f32::sqrt)
    }

    /// Square root of `max(0, v)`.
    #[inline]
    pub fn safe_sqrt(self) -> Self {
        self.map(|v| v.max(0.0).sqrt())
    }

    #[inline]
    pub fn powf(self, e: f32) -> Self {
        self.map(|v| v.powf(e))
    }

    #[inline]
    pub fn exp(self) -> Self {
        self.map(f32::exp)
    }

    /// `(1 - t) a + t b`.
    #[inline]
    pub fn lerp(t: f32, a: SampledSpectrum, b: SampledSpectrum) -> Self {
        a * (1.0 - t) + b * t
    }

    /// Bilinear interpolation of four corner spectra at `p` (pbrt-v4 `Bilerp`;
    /// corners in the order (0,0), (1,0), (0,1), (1,1)).
    pub fn bilerp(p: [f32; 2], v: &[SampledSpectrum; 4]) -> Self {
        v[0] * ((1.0 - p[0]) * (1.0 - p[1]))
            + v[1] * (p[0] * (1.0 - p[1]))
            + v[2] * ((1.0 - p[0]) * p[1])
            + v[3] * (p[0] * p[1])
    }

    /// Monte Carlo estimate of XYZ from these samples taken at `lambda`: each
    /// matching function times the value, over the wavelength pdf, averaged,
    /// divided by `CIE_Y_INTEGRAL` (pbrt-v4 `SampledSpectrum::ToXYZ`).
    pub fn to_xyz(&self, lambda: &SampledWavelengths) -> [f32; 3] {
        let pdf = lambda.pdf();
        let x = cie::x().sample(lambda);
        let y = cie::y().sample(lambda);
        let z = cie::z().sample(lambda);
        [
            (x * *self).safe_div(pdf).average() / CIE_Y_INTEGRAL,
            (y * *self).safe_div(pdf).average() / CIE_Y_INTEGRAL,
            (z * *self).safe_div(pdf).average() / CIE_Y_INTEGRAL,
        ]
    }

    /// The Y component of [`to_xyz`](Self::to_xyz) alone (pbrt-v4 `SampledSpectrum::y`).
    pub fn y(&self, lambda: &SampledWavelengths) -> f32 {
        let ys = cie::y().sample(lambda);
        (ys * *self).safe_div(lambda.pdf()).average() / CIE_Y_INTEGRAL
    }
}

impl Index<usize> for SampledSpectrum {
    type Output = f32;
    #[inline]
    fn index(&self, i: usize) -> &f32 {
        &self.values[i]
    }
}

impl IndexMut<usize> for SampledSpectrum {
    #[inline]
    fn index_mut(&mut self, i: usize) -> &mut f32 {
        &mut self.values[i]
    }
}

macro_rules! binop {
    ($tr:ident, $f:ident, $atr:ident, $af:ident, $op:tt) => {
        impl $tr for SampledSpectrum {
            type Output = SampledSpectrum;
            #[inline]
            fn $f(self, o: SampledSpectrum) -> SampledSpectrum {
                self.zip(o, |a, b| a $op b)
            }
        }
        impl $tr<f32> for SampledSpectrum {
            type Output = SampledSpectrum;
            #[inline]
            fn $f(self, o: f32) -> SampledSpectrum {
                self.map(|a| a $op o)
            }
        }
        impl $tr<SampledSpectrum> for f32 {
            type Output = SampledSpectrum;
            #[inline]
            fn $f(self, o: SampledSpectrum) -> SampledSpectrum {
                o.map(|b| self $op b)
            }
        }
        impl $atr for SampledSpectrum {
            #[inline]
            fn $af(&mut self, o: SampledSpectrum) {
                *self = *self $op o;
            }
        }
        impl $atr<f32> for SampledSpectrum {
            #[inline]
            fn $af(&mut self, o: f32) {
                *self = *self $op o;
            }
        }
    };
}

binop!(Add, add, AddAssign, add_assign, +);
binop!(Sub, sub, SubAssign, sub_assign, -);
binop!(Mul, mul, MulAssign, mul_assign, *);
binop!(Div, div, DivAssign, div_assign, /);

impl Neg for SampledSpectrum {
    type Output = SampledSpectrum;
    #[inline]
    fn neg(self) -> SampledSpectrum {
        self.map(|v| -v)
    }
}

/// The density of pbrt-v4's visible-wavelength sampling,
/// `0.0039398042 / cosh²(0.0072 (λ − 538))` on [360, 830] nm, 0 outside
/// (pbrt-v4 `util/sampling.h` `VisibleWavelengthsPDF`).
#[inline]
#[allow(clippy::excessive_precision)]
pub fn visible_wavelengths_pdf(lambda: f32) -> f32 {
    if !(360.0..=830.0).contains(&lambda) {
        return 0.0;
    }
    let c = (0.0072 * (lambda - 538.0)).cosh();
    0.0039398042 / (c * c)
}

/// The inverse of the visible density's CDF (pbrt-v4 `SampleVisibleWavelengths`):
/// `538 − 138.888889 · atanh(0.85691062 − 1.82750197 u)`.
#[inline]
#[allow(clippy::excessive_precision)]
pub fn sample_visible_wavelengths(u: f32) -> f32 {
    538.0 - 138.888889 * (0.85691062 - 1.82750197 * u).atanh()
}

/// The wavelengths (nm) a camera sample carries, with the density each was
/// sampled with. After [`terminate_secondary`](Self::terminate_secondary)
/// only the first carries weight.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SampledWavelengths {
    lambda: [f32; N_SPECTRUM_SAMPLES],
    pdf: [f32; N_SPECTRUM_SAMPLES],
}

impl SampledWavelengths {
    /// Wavelengths and pdfs given directly (for tests and special cases).
    pub fn from_parts(lambda: [f32; N_SPECTRUM_SAMPLES], pdf: [f32; N_SPECTRUM_SAMPLES]) -> Self {
        SampledWavelengths { lambda, pdf }
    }

    /// Uniform over [`LAMBDA_MIN`, `LAMBDA_MAX`].
    pub fn sample_uniform(u: f32) -> Self {
        Self::sample_uniform_range(u, LAMBDA_MIN, LAMBDA_MAX)
    }

    /// The first wavelength at `lerp(u, min, max)`, the others spaced evenly by
    /// `(max − min)/4` and wrapped into the range; pdf `1/(max − min)` for each
    /// (pbrt-v4 `SampleUniform`).
    pub fn sample_uniform_range(u: f32, lambda_min: f32, lambda_max: f32) -> Self {
        let mut lambda = [0.0; N_SPECTRUM_SAMPLES];
        lambda[0] = (1.0 - u) * lambda_min + u * lambda_max;
        let delta = (lambda_max - lambda_min) / N_SPECTRUM_SAMPLES as f32;
        for i in 1..N_SPECTRUM_SAMPLES {
            lambda[i] = lambda[i - 1] + delta;
            if lambda[i] > lambda_max {
                lambda[i] = lambda_min + (lambda[i] - lambda_max);
            }
        }
        SampledWavelengths {
            lambda,
            pdf: [1.0 / (lambda_max - lambda_min); N_SPECTRUM_SAMPLES],
        }
    }

    /// Importance sampling of the visible range: sample `i` uses `u + i/4`
    /// wrapped into [0, 1] through the inverse CDF, so the four are stratified
    /// (pbrt-v4 `SampleVisible`).
    pub fn sample_visible(u: f32) -> Self {
        let mut lambda = [0.0; N_SPECTRUM_SAMPLES];
        let mut pdf = [0.0; N_SPECTRUM_SAMPLES];
        for i in 0..N_SPECTRUM_SAMPLES {
            let mut up = u + i as f32 / N_SPECTRUM_SAMPLES as f32;
            if up > 1.0 {
                up -= 1.0;
            }
            lambda[i] = sample_visible_wavelengths(up);
            pdf[i] = visible_wavelengths_pdf(lambda[i]);
        }
        SampledWavelengths { lambda, pdf }
    }

    #[inline]
    pub fn lambda(&self) -> &[f32; N_SPECTRUM_SAMPLES] {
        &self.lambda
    }

    /// The densities as a spectrum, for dividing estimates by.
    #[inline]
    pub fn pdf(&self) -> SampledSpectrum {
        SampledSpectrum::new(self.pdf)
    }

    /// Keep only the first wavelength (for wavelength-dependent events such as
    /// dispersion): the others get pdf 0 and the first's pdf is divided by 4.
    /// Idempotent (pbrt-v4 `TerminateSecondary`).
    pub fn terminate_secondary(&mut self) {
        if self.secondary_terminated() {
            return;
        }
        for p in self.pdf.iter_mut().skip(1) {
            *p = 0.0;
        }
        self.pdf[0] /= N_SPECTRUM_SAMPLES as f32;
    }

    pub fn secondary_terminated(&self) -> bool {
        self.pdf.iter().skip(1).all(|&p| p == 0.0)
    }
}

impl Index<usize> for SampledWavelengths {
    type Output = f32;
    #[inline]
    fn index(&self, i: usize) -> &f32 {
        &self.lambda[i]
    }
}

impl IndexMut<usize> for SampledWavelengths {
    #[inline]
    fn index_mut(&mut self, i: usize) -> &mut f32 {
        &mut self.lambda[i]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn safe_div_zero_denominator_gives_zero() {
        let a = SampledSpectrum::new([1.0, 2.0, 3.0, 4.0]);
        let b = SampledSpectrum::new([2.0, 0.0, 0.5, 0.0]);
        assert_eq!(a.safe_div(b).values, [0.5, 0.0, 6.0, 0.0]);
    }

    #[test]
    fn terminate_secondary_preserves_total_weight() {
        let mut w = SampledWavelengths::sample_visible(0.3);
        let p0 = w.pdf()[0];
        w.terminate_secondary();
        assert!(w.secondary_terminated());
        assert_eq!(w.pdf().values, [p0 / 4.0, 0.0, 0.0, 0.0]);
        w.terminate_secondary();
        assert_eq!(w.pdf()[0], p0 / 4.0);
    }

    #[test]
    fn uniform_wraps_into_range() {
        let w = SampledWavelengths::sample_uniform(0.9);
        for &l in w.lambda() {
            assert!((LAMBDA_MIN..=LAMBDA_MAX).contains(&l), "{l}");
        }
        assert!((w.pdf()[2] - 1.0 / 470.0).abs() < 1e-9);
    }
}
