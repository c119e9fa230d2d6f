//! Spectra (pbrt-v4 `util/spectrum.h/.cpp`, book chapter 4.5): the
//! [`Spectrum`] kinds and their evaluation, [`SampledSpectrum`] and
//! [`SampledWavelengths`], the CIE matching functions ([`cie`]), the named
//! measured spectra ([`named`]), conversions to XYZ and luminance, and
//! reading `.spd` text files.
//!
//! The RGB spectra take their sigmoid polynomial from
//! `crate::color::rgb2spec`; the colour-space lookup that produces it lives
//! in `crate::color`, so their constructors take that lookup as a function.

pub mod cie;
mod data;
pub mod named;
mod sampled;

use std::sync::Arc;

use crate::color::rgb2spec::RgbSigmoidPolynomial;

pub use sampled::{
    sample_visible_wavelengths, visible_wavelengths_pdf, SampledSpectrum, SampledWavelengths,
};

/// The visible range pbrt-v4 integrates and samples over (nm).
pub const LAMBDA_MIN: f32 = 360.0;
pub const LAMBDA_MAX: f32 = 830.0;
/// Wavelengths carried per camera sample.
pub const N_SPECTRUM_SAMPLES: usize = 4;
/// ∫ȳ(λ)dλ over the 1 nm table, the divisor that makes Y = 1 for ȳ-weighted
/// unit spectra (pbrt-v4 `CIE_Y_integral`).
pub const CIE_Y_INTEGRAL: f32 = 106.856_895;

/// Anything that has a value at a wavelength: every spectrum kind and the
/// [`Spectrum`] enum. Used by [`inner_product`] and the conversions.
pub trait SpectrumFn {
    /// The value at `lambda` (nm).
    fn eval(&self, lambda: f32) -> f32;
}

/// The same value at every wavelength.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConstantSpectrum {
    pub c: f32,
}

impl ConstantSpectrum {
    pub fn new(c: f32) -> Self {
        ConstantSpectrum { c }
    }
    pub fn max_value(&self) -> f32 {
        self.c
    }
}

/// One value per integer wavelength in `[lambda_min, lambda_max]`; a
/// wavelength is rounded to the nearest integer and is 0 outside the range
/// (pbrt-v4 `DenselySampledSpectrum`).
#[derive(Clone, Debug, PartialEq)]
pub struct DenselySampledSpectrum {
    lambda_min: i32,
    lambda_max: i32,
    values: Vec<f32>,
}

impl DenselySampledSpectrum {
    /// `values[i]` is the value at `lambda_min + i`. An empty `values` gives a
    /// spectrum that is 0 everywhere.
    pub fn from_values(lambda_min: i32, values: Vec<f32>) -> Self {
        let lambda_max = lambda_min + values.len() as i32 - 1;
        DenselySampledSpectrum {
            lambda_min,
            lambda_max,
            values,
        }
    }

    /// `func` at each integer wavelength of `[lambda_min, lambda_max]`
    /// (pbrt-v4 `SampleFunction`). An empty range gives the zero spectrum.
    pub fn sample_function(func: impl Fn(f32) -> f32, lambda_min: i32, lambda_max: i32) -> Self {
        let values = (lambda_min..=lambda_max).map(|l| func(l as f32)).collect();
        Self::from_values(lambda_min, values)
    }

    /// `s` sampled at each integer wavelength of the visible range.
    pub fn from_spectrum(s: &impl SpectrumFn) -> Self {
        Self::from_spectrum_range(s, LAMBDA_MIN as i32, LAMBDA_MAX as i32)
    }

    pub fn from_spectrum_range(s: &impl SpectrumFn, lambda_min: i32, lambda_max: i32) -> Self {
        Self::sample_function(|l| s.eval(l), lambda_min, lambda_max)
    }

    pub fn lambda_min(&self) -> i32 {
        self.lambda_min
    }
    pub fn lambda_max(&self) -> i32 {
        self.lambda_max
    }
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    #[inline]
    pub fn eval(&self, lambda: f32) -> f32 {
        // `as` saturates and maps NaN to 0, so any input lands in or outside
        // the table without overflow.
        let offset = (lambda.round() as i64) - self.lambda_min as i64;
        if offset < 0 || offset >= self.values.len() as i64 {
            0.0
        } else {
            self.values[offset as usize]
        }
    }

    #[inline]
    pub fn sample(&self, lambda: &SampledWavelengths) -> SampledSpectrum {
        SampledSpectrum::new(lambda.lambda().map(|l| self.eval(l)))
    }

    pub fn scale(&mut self, s: f32) {
        for v in &mut self.values {
            *v *= s;
        }
    }

    pub fn max_value(&self) -> f32 {
        self.values.iter().copied().reduce(f32::max).unwrap_or(0.0)
    }
}

/// Linear interpolation between `(λ, value)` samples with strictly
/// increasing λ; 0 outside `[λ_first, λ_last]` (pbrt-v4 `PiecewiseLinearSpectrum`).
#[derive(Clone, Debug, PartialEq)]
pub struct PiecewiseLinearSpectrum {
    lambdas: Vec<f32>,
    values: Vec<f32>,
}

impl PiecewiseLinearSpectrum {
    /// `None` unless the two have the same length and `lambdas` strictly increases.
    pub fn new(lambdas: Vec<f32>, values: Vec<f32>) -> Option<Self> {
        if lambdas.len() != values.len()
            || lambdas
                .windows(2)
                .any(|w| w[0].partial_cmp(&w[1]) != Some(std::cmp::Ordering::Less))
        {
            return None;
        }
        Some(PiecewiseLinearSpectrum { lambdas, values })
    }

    /// From interleaved `λ0 v0 λ1 v1 ...` (pbrt-v4 `FromInterleaved`): the
    /// end values are extended to `LAMBDA_MIN − 1` and `LAMBDA_MAX + 1` when
    /// the samples do not reach them, and with `normalize` the spectrum is
    /// scaled so that ∫ȳ·s = `CIE_Y_INTEGRAL`, i.e. its luminance Y is 1.
    /// `None` for an empty or odd-length input, non-increasing wavelengths, or
    /// (with `normalize`) a spectrum with zero luminance.
    pub fn from_interleaved(samples: &[f32], normalize: bool) -> Option<Self> {
        if samples.is_empty() || samples.len() % 2 != 0 {
            return None;
        }
        let mut lambdas = Vec::with_capacity(samples.len() / 2 + 2);
        let mut values = Vec::with_capacity(samples.len() / 2 + 2);
        if samples[0] > LAMBDA_MIN {
            lambdas.push(LAMBDA_MIN - 1.0);
            values.push(samples[1]);
        }
        for p in samples.chunks_exact(2) {
            lambdas.push(p[0]);
            values.push(p[1]);
        }
        if let (Some(&l), Some(&v)) = (lambdas.last(), values.last()) {
            if l < LAMBDA_MAX {
                lambdas.push(LAMBDA_MAX + 1.0);
                values.push(v);
            }
        }
        let mut s = Self::new(lambdas, values)?;
        if normalize {
            let y = inner_product(&s, cie::y());
            if y == 0.0 || !y.is_finite() {
                return None;
            }
            s.scale(CIE_Y_INTEGRAL / y);
        }
        Some(s)
    }

    pub fn lambdas(&self) -> &[f32] {
        &self.lambdas
    }
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    pub fn scale(&mut self, s: f32) {
        for v in &mut self.values {
            *v *= s;
        }
    }

    pub fn eval(&self, lambda: f32) -> f32 {
        let (Some(&first), Some(&last)) = (self.lambdas.first(), self.lambdas.last()) else {
            return 0.0;
        };
        if !(lambda >= first && lambda <= last) {
            return 0.0;
        }
        // Largest index with lambdas[o] <= lambda, clamped so o+1 exists.
        let o = self
            .lambdas
            .partition_point(|&l| l <= lambda)
            .saturating_sub(1)
            .min(self.lambdas.len().saturating_sub(2));
        if self.lambdas.len() == 1 {
            return self.values[0];
        }
        let t = (lambda - self.lambdas[o]) / (self.lambdas[o + 1] - self.lambdas[o]);
        (1.0 - t) * self.values[o] + t * self.values[o + 1]
    }

    pub fn sample(&self, lambda: &SampledWavelengths) -> SampledSpectrum {
        SampledSpectrum::new(lambda.lambda().map(|l| self.eval(l)))
    }

    pub fn max_value(&self) -> f32 {
        self.values.iter().copied().reduce(f32::max).unwrap_or(0.0)
    }
}

/// Planck's law: emitted spectral radiance (W·sr⁻¹·m⁻³) of a blackbody at
/// temperature `t` kelvin and wavelength `lambda` nm; 0 for `t <= 0`
/// (pbrt-v4 `Blackbody`, with its constants; evaluated in f64).
pub fn blackbody(lambda: f32, t: f32) -> f32 {
    if t.is_nan() || t <= 0.0 {
        return 0.0;
    }
    const C: f64 = 299_792_458.0;
    const H: f64 = 6.626_069_57e-34;
    const KB: f64 = 1.380_648_8e-23;
    let l = lambda as f64 * 1e-9;
    let le = (2.0 * H * C * C) / (l.powi(5) * (((H * C) / (l * KB * t as f64)).exp() - 1.0));
    if le.is_nan() {
        0.0
    } else {
        le as f32
    }
}

/// Planck's law normalised so that its peak, at Wien's λ_max = b/T, is 1
/// (pbrt-v4 `BlackbodySpectrum`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BlackbodySpectrum {
    t: f32,
    normalization_factor: f32,
}

impl BlackbodySpectrum {
    /// Wien's displacement constant as pbrt-v4 uses it (m·K).
    #[allow(clippy::excessive_precision)]
    pub const WIEN_B: f32 = 2.897_772_1e-3;

    pub fn new(t: f32) -> Self {
        let lambda_max = Self::WIEN_B / t;
        let peak = blackbody(lambda_max * 1e9, t);
        let normalization_factor = if peak > 0.0 { 1.0 / peak } else { 0.0 };
        BlackbodySpectrum {
            t,
            normalization_factor,
        }
    }

    pub fn temperature(&self) -> f32 {
        self.t
    }

    #[inline]
    pub fn eval(&self, lambda: f32) -> f32 {
        blackbody(lambda, self.t) * self.normalization_factor
    }

    pub fn sample(&self, lambda: &SampledWavelengths) -> SampledSpectrum {
        SampledSpectrum::new(lambda.lambda().map(|l| self.eval(l)))
    }

    pub fn max_value(&self) -> f32 {
        1.0
    }
}

/// A reflectance in [0, 1] from an RGB in [0, 1]³ (pbrt-v4 `RGBAlbedoSpectrum`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RgbAlbedoSpectrum {
    pub rsp: RgbSigmoidPolynomial,
}

impl RgbAlbedoSpectrum {
    /// `to_coeffs` is the colour space's RGB-to-coefficients lookup
    /// (pbrt-v4 `RGBColorSpace::ToRGBCoeffs`); `rgb` should be in [0, 1]³.
    pub fn new(rgb: [f32; 3], to_coeffs: impl Fn([f32; 3]) -> RgbSigmoidPolynomial) -> Self {
        RgbAlbedoSpectrum {
            rsp: to_coeffs(rgb),
        }
    }
    #[inline]
    pub fn eval(&self, lambda: f32) -> f32 {
        self.rsp.evaluate(lambda)
    }
    pub fn sample(&self, lambda: &SampledWavelengths) -> SampledSpectrum {
        SampledSpectrum::new(self.rsp.evaluate4(*lambda.lambda()))
    }
    pub fn max_value(&self) -> f32 {
        self.rsp.max_value()
    }
}

/// `2·max(rgb)` times the sigmoid spectrum of `rgb / (2·max)`, so any
/// non-negative RGB is representable (pbrt-v4 `RGBUnboundedSpectrum`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RgbUnboundedSpectrum {
    pub scale: f32,
    pub rsp: RgbSigmoidPolynomial,
}

/// The `(scale, rgb / scale)` split shared by the unbounded and illuminant
/// spectra; all-zero RGB stays zero with scale 0.
fn split_scale(rgb: [f32; 3]) -> (f32, [f32; 3]) {
    let m = rgb[0].max(rgb[1]).max(rgb[2]);
    let scale = 2.0 * m;
    if scale != 0.0 {
        (scale, rgb.map(|c| c / scale))
    } else {
        (scale, [0.0; 3])
    }
}

impl RgbUnboundedSpectrum {
    pub fn new(rgb: [f32; 3], to_coeffs: impl Fn([f32; 3]) -> RgbSigmoidPolynomial) -> Self {
        let (scale, c) = split_scale(rgb);
        RgbUnboundedSpectrum {
            scale,
            rsp: to_coeffs(c),
        }
    }
    #[inline]
    pub fn eval(&self, lambda: f32) -> f32 {
        self.scale * self.rsp.evaluate(lambda)
    }
    pub fn sample(&self, lambda: &SampledWavelengths) -> SampledSpectrum {
        SampledSpectrum::new(self.rsp.evaluate4(*lambda.lambda()).map(|v| self.scale * v))
    }
    pub fn max_value(&self) -> f32 {
        self.scale * self.rsp.max_value()
    }
}

/// An unbounded RGB spectrum times the colour space's illuminant, for light
/// sources given in RGB (pbrt-v4 `RGBIlluminantSpectrum`).
#[derive(Clone, Debug, PartialEq)]
pub struct RgbIlluminantSpectrum {
    pub scale: f32,
    pub rsp: RgbSigmoidPolynomial,
    pub illuminant: Arc<DenselySampledSpectrum>,
}

impl RgbIlluminantSpectrum {
    pub fn new(
        rgb: [f32; 3],
        to_coeffs: impl Fn([f32; 3]) -> RgbSigmoidPolynomial,
        illuminant: Arc<DenselySampledSpectrum>,
    ) -> Self {
        let (scale, c) = split_scale(rgb);
        RgbIlluminantSpectrum {
            scale,
            rsp: to_coeffs(c),
            illuminant,
        }
    }
    #[inline]
    pub fn eval(&self, lambda: f32) -> f32 {
        self.scale * self.rsp.evaluate(lambda) * self.illuminant.eval(lambda)
    }
    pub fn sample(&self, lambda: &SampledWavelengths) -> SampledSpectrum {
        let l = lambda.lambda();
        let s = self.rsp.evaluate4(*l);
        SampledSpectrum::new(std::array::from_fn(|i| self.scale * s[i] * self.illuminant.eval(l[i])))
    }
    pub fn max_value(&self) -> f32 {
        self.scale * self.rsp.max_value() * self.illuminant.max_value()
    }
}

/// Every spectrum kind, dispatched by `match` (pbrt-v4's `Spectrum` tagged pointer).
#[derive(Clone, Debug, PartialEq)]
pub enum Spectrum {
    Constant(ConstantSpectrum),
    DenselySampled(DenselySampledSpectrum),
    PiecewiseLinear(PiecewiseLinearSpectrum),
    Blackbody(BlackbodySpectrum),
    RgbAlbedo(RgbAlbedoSpectrum),
    RgbUnbounded(RgbUnboundedSpectrum),
    RgbIlluminant(RgbIlluminantSpectrum),
}

impl Spectrum {
    /// The value at `lambda` nm.
    #[inline]
    pub fn eval(&self, lambda: f32) -> f32 {
        match self {
            Spectrum::Constant(s) => s.c,
            Spectrum::DenselySampled(s) => s.eval(lambda),
            Spectrum::PiecewiseLinear(s) => s.eval(lambda),
            Spectrum::Blackbody(s) => s.eval(lambda),
            Spectrum::RgbAlbedo(s) => s.eval(lambda),
            Spectrum::RgbUnbounded(s) => s.eval(lambda),
            Spectrum::RgbIlluminant(s) => s.eval(lambda),
        }
    }

    /// The values at the four sampled wavelengths.
    #[inline]
    pub fn sample(&self, lambda: &SampledWavelengths) -> SampledSpectrum {
        match self {
            Spectrum::Constant(s) => SampledSpectrum::splat(s.c),
            Spectrum::DenselySampled(s) => s.sample(lambda),
            Spectrum::PiecewiseLinear(s) => s.sample(lambda),
            Spectrum::Blackbody(s) => s.sample(lambda),
            Spectrum::RgbAlbedo(s) => s.sample(lambda),
            Spectrum::RgbUnbounded(s) => s.sample(lambda),
            Spectrum::RgbIlluminant(s) => s.sample(lambda),
        }
    }

    /// An upper bound on the value over all wavelengths (pbrt-v4 `MaxValue`).
    pub fn max_value(&self) -> f32 {
        match self {
            Spectrum::Constant(s) => s.max_value(),
            Spectrum::DenselySampled(s) => s.max_value(),
            Spectrum::PiecewiseLinear(s) => s.max_value(),
            Spectrum::Blackbody(s) => s.max_value(),
            Spectrum::RgbAlbedo(s) => s.max_value(),
            Spectrum::RgbUnbounded(s) => s.max_value(),
            Spectrum::RgbIlluminant(s) => s.max_value(),
        }
    }
}

macro_rules! impl_spectrum_fn {
    ($($t:ty),*) => {$(
        impl SpectrumFn for $t {
            #[inline]
            fn eval(&self, lambda: f32) -> f32 {
                <$t>::eval(self, lambda)
            }
        }
    )*};
}
impl_spectrum_fn!(
    Spectrum,
    DenselySampledSpectrum,
    PiecewiseLinearSpectrum,
    BlackbodySpectrum,
    RgbAlbedoSpectrum,
    RgbUnboundedSpectrum,
    RgbIlluminantSpectrum
);

impl SpectrumFn for ConstantSpectrum {
    fn eval(&self, _lambda: f32) -> f32 {
        self.c
    }
}

/// A closure `λ ↦ value` is a spectrum too, for products in [`inner_product`].
impl<F: Fn(f32) -> f32> SpectrumFn for F {
    fn eval(&self, lambda: f32) -> f32 {
        self(lambda)
    }
}

impl From<ConstantSpectrum> for Spectrum {
    fn from(s: ConstantSpectrum) -> Self {
        Spectrum::Constant(s)
    }
}
impl From<DenselySampledSpectrum> for Spectrum {
    fn from(s: DenselySampledSpectrum) -> Self {
        Spectrum::DenselySampled(s)
    }
}
impl From<PiecewiseLinearSpectrum> for Spectrum {
    fn from(s: PiecewiseLinearSpectrum) -> Self {
        Spectrum::PiecewiseLinear(s)
    }
}
impl From<BlackbodySpectrum> for Spectrum {
    fn from(s: BlackbodySpectrum) -> Self {
        Spectrum::Blackbody(s)
    }
}

/// Σ f(λ)g(λ) over the integer wavelengths 360..=830 (pbrt-v4 `InnerProduct`).
pub fn inner_product(f: &impl SpectrumFn, g: &impl SpectrumFn) -> f32 {
    let mut sum = 0.0f32;
    for l in LAMBDA_MIN as i32..=LAMBDA_MAX as i32 {
        sum += f.eval(l as f32) * g.eval(l as f32);
    }
    sum
}

/// CIE XYZ of `s`, scaled so a spectrum with ∫ȳ·s = `CIE_Y_INTEGRAL` has
/// Y = 1 (pbrt-v4 `SpectrumToXYZ`).
pub fn spectrum_to_xyz(s: &impl SpectrumFn) -> [f32; 3] {
    [
        inner_product(cie::x(), s) / CIE_Y_INTEGRAL,
        inner_product(cie::y(), s) / CIE_Y_INTEGRAL,
        inner_product(cie::z(), s) / CIE_Y_INTEGRAL,
    ]
}

/// The Y (luminance) component of [`spectrum_to_xyz`].
pub fn spectrum_to_y(s: &impl SpectrumFn) -> f32 {
    inner_product(cie::y(), s) / CIE_Y_INTEGRAL
}

/// ∫ȳ·s without the `CIE_Y_INTEGRAL` divisor, and for an RGB illuminant
/// spectrum only its illuminant counts (pbrt-v4 `SpectrumToPhotometric`).
pub fn spectrum_to_photometric(s: &Spectrum) -> f32 {
    match s {
        Spectrum::RgbIlluminant(r) => inner_product(cie::y(), &*r.illuminant),
        _ => inner_product(cie::y(), s),
    }
}

/// CIE daylight illuminant for temperature `t` K as pbrt-v4 `Spectra::D`
/// computes it: the CCT correction `t·1.4388/1.4380`; below 4000 K a
/// normalised blackbody; else the chromaticity x from the CIE D-series
/// polynomials, y = −3x² + 2.870x − 0.275, and S0 + M1·S1 + M2·S2 (× 0.01),
/// sampled densely over the visible range.
pub fn daylight(t: f32) -> DenselySampledSpectrum {
    let cct = t * 1.4388 / 1.4380;
    if cct < 4000.0 {
        return DenselySampledSpectrum::from_spectrum(&BlackbodySpectrum::new(cct));
    }
    let x = if cct <= 7000.0 {
        -4.607 * 1e9 / cct.powi(3) + 2.9678 * 1e6 / (cct * cct) + 0.09911 * 1e3 / cct + 0.244063
    } else {
        -2.0064 * 1e9 / cct.powi(3) + 1.9018 * 1e6 / (cct * cct) + 0.24748 * 1e3 / cct + 0.23704
    };
    let y = -3.0 * x * x + 2.870 * x - 0.275;
    let m = 0.0241 + 0.2562 * x - 0.7341 * y;
    let m1 = (-1.3515 - 1.7703 * x + 5.9114 * y) / m;
    let m2 = (0.0300 - 31.4424 * x + 30.0717 * y) / m;
    let b = cie::daylight_basis();
    let values: Vec<f32> = (0..b.lambda.len())
        .map(|i| (b.s0[i] + b.s1[i] * m1 + b.s2[i] * m2) * 0.01)
        .collect();
    match PiecewiseLinearSpectrum::new(b.lambda.clone(), values) {
        Some(p) => DenselySampledSpectrum::from_spectrum(&p),
        None => DenselySampledSpectrum::from_values(LAMBDA_MIN as i32, Vec::new()),
    }
}

/// Errors reading a `.spd` file, with pbrt-v4's message texts
/// (`ReadFloatFile` in `util/file.cpp`, `PiecewiseLinearSpectrum::Read`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpdError {
    #[error("{0}: unable to open file")]
    Open(String),
    #[error("{file}: unexpected character \"{ch}\" found at line {line}.")]
    UnexpectedCharacter { file: String, ch: char, line: usize },
    #[error("{file}: unable to parse float value \"{text}\"")]
    BadFloat { file: String, text: String },
    #[error("{0}: unable to read spectrum file.")]
    Empty(String),
    #[error("{0}: extra value found in spectrum file.")]
    ExtraValue(String),
    #[error("{file}: spectrum file invalid: at {index}'th entry, wavelengths aren't increasing: {prev:.6} >= {cur:.6}.")]
    NotIncreasing {
        file: String,
        index: usize,
        prev: f32,
        cur: f32,
    },
}

/// Read a spectrum file: whitespace-separated `λ value` numbers, `#` to end
/// of line a comment, wavelengths strictly increasing (pbrt-v4
/// `PiecewiseLinearSpectrum::Read`). The samples are used as given: no
/// extension to the visible range, no normalisation.
pub fn read_spd_file(path: &std::path::Path) -> Result<PiecewiseLinearSpectrum, SpdError> {
    let name = path.display().to_string();
    let text = std::fs::read(path).map_err(|_| SpdError::Open(name.clone()))?;
    parse_spd(&String::from_utf8_lossy(&text), &name)
}

/// [`read_spd_file`] on text already in memory; `name` goes into messages.
pub fn parse_spd(text: &str, name: &str) -> Result<PiecewiseLinearSpectrum, SpdError> {
    let vals = read_floats(text, name)?;
    if vals.is_empty() {
        return Err(SpdError::Empty(name.to_string()));
    }
    if vals.len() % 2 != 0 {
        return Err(SpdError::ExtraValue(name.to_string()));
    }
    let mut lambdas: Vec<f32> = Vec::with_capacity(vals.len() / 2);
    let mut values = Vec::with_capacity(vals.len() / 2);
    for (i, p) in vals.chunks_exact(2).enumerate() {
        if let Some(&prev) = lambdas.last() {
            if p[0].partial_cmp(&prev) != Some(std::cmp::Ordering::Greater) {
                return Err(SpdError::NotIncreasing {
                    file: name.to_string(),
                    index: i,
                    prev,
                    cur: p[0],
                });
            }
        }
        lambdas.push(p[0]);
        values.push(p[1]);
    }
    Ok(PiecewiseLinearSpectrum { lambdas, values })
}

/// The numbers of a float file as pbrt-v4's `ReadFloatFile` scans them: a
/// number starts with a digit, `.`, `-` or `+` and continues through digits,
/// `.`, `e`, `E`, `-`, `+`; `#` skips to the end of the line; any other
/// non-space character is an error. Unlike pbrt-v4, a number that ends the
/// file without a trailing newline is kept, and a `#` directly after a
/// number starts a comment.
fn read_floats(text: &str, name: &str) -> Result<Vec<f32>, SpdError> {
    let mut values = Vec::new();
    let mut line = 1;
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        if c.is_ascii_digit() || c == '.' || c == '-' || c == '+' {
            let mut num = String::from(c);
            while let Some(&d) = chars.peek() {
                if d.is_ascii_digit() || matches!(d, '.' | 'e' | 'E' | '-' | '+') {
                    num.push(d);
                    chars.next();
                } else {
                    break;
                }
            }
            match num.parse::<f32>() {
                Ok(v) => values.push(v),
                Err(_) => {
                    return Err(SpdError::BadFloat {
                        file: name.to_string(),
                        text: num,
                    })
                }
            }
        } else if c == '#' {
            for d in chars.by_ref() {
                if d == '\n' {
                    line += 1;
                    break;
                }
            }
        } else if c == '\n' {
            line += 1;
        } else if !c.is_whitespace() {
            return Err(SpdError::UnexpectedCharacter {
                file: name.to_string(),
                ch: c,
                line,
            });
        }
    }
    Ok(values)
}

fn fmt_rsp(r: &RgbSigmoidPolynomial) -> String {
    format!(
        "[ RGBSigmoidPolynomial c0: {:.6} c1: {:.6} c2: {:.6} ]",
        r.c0, r.c1, r.c2
    )
}

/// pbrt-v4's `ToString` texts; a piecewise-linear spectrum that matches a
/// named one prints as that name in quotes (`FindMatchingNamedSpectrum`).
impl std::fmt::Display for Spectrum {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Spectrum::Constant(s) => write!(f, "[ ConstantSpectrum c: {:.6} ]", s.c),
            Spectrum::DenselySampled(s) => {
                write!(
                    f,
                    "[ DenselySampledSpectrum lambda_min: {} lambda_max: {} values: [ ",
                    s.lambda_min, s.lambda_max
                )?;
                for v in &s.values {
                    write!(f, "{v:.6} ")?;
                }
                write!(f, "] ]")
            }
            Spectrum::PiecewiseLinear(s) => {
                if let Some(name) = named::find_matching(self) {
                    return write!(f, "\"{name}\"");
                }
                write!(f, "[ PiecewiseLinearSpectrum ")?;
                for (l, v) in s.lambdas.iter().zip(&s.values) {
                    write!(f, "{l:.6} {v:.6} ")?;
                }
                write!(f, " ]")
            }
            Spectrum::Blackbody(s) => write!(f, "[ BlackbodySpectrum T: {:.6} ]", s.t),
            Spectrum::RgbAlbedo(s) => write!(f, "[ RGBAlbedoSpectrum rsp: {} ]", fmt_rsp(&s.rsp)),
            Spectrum::RgbUnbounded(s) => {
                write!(f, "[ RGBUnboundedSpectrum rsp: {} ]", fmt_rsp(&s.rsp))
            }
            Spectrum::RgbIlluminant(s) => write!(
                f,
                "[ RGBIlluminantSpectrum: rsp: {} scale: {:.6} illuminant: {} ]",
                fmt_rsp(&s.rsp),
                s.scale,
                Spectrum::DenselySampled((*s.illuminant).clone())
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn piecewise_linear_interpolates_and_is_zero_outside() {
        let s =
            PiecewiseLinearSpectrum::new(vec![400.0, 500.0, 600.0], vec![1.0, 3.0, 2.0]).unwrap();
        assert_eq!(s.eval(450.0), 2.0);
        assert_eq!(s.eval(600.0), 2.0);
        assert_eq!(s.eval(400.0), 1.0);
        assert_eq!(s.eval(399.9), 0.0);
        assert_eq!(s.eval(f32::NAN), 0.0);
        assert_eq!(s.max_value(), 3.0);
        assert!(PiecewiseLinearSpectrum::new(vec![1.0, 1.0], vec![0.0, 0.0]).is_none());
    }

    #[test]
    fn from_interleaved_extends_ends() {
        let s =
            PiecewiseLinearSpectrum::from_interleaved(&[400.0, 0.5, 700.0, 0.25], false).unwrap();
        assert_eq!(s.eval(360.0), 0.5);
        assert_eq!(s.eval(830.0), 0.25);
        assert_eq!(s.lambdas()[0], 359.0);
        assert!(PiecewiseLinearSpectrum::from_interleaved(&[400.0], false).is_none());
    }

    #[test]
    fn densely_sampled_rounds_to_nearest() {
        let d = DenselySampledSpectrum::from_values(400, vec![1.0, 2.0, 3.0]);
        assert_eq!(d.eval(400.4), 1.0);
        assert_eq!(d.eval(400.6), 2.0);
        assert_eq!(d.eval(403.0), 0.0);
        assert_eq!(d.eval(f32::INFINITY), 0.0);
        assert_eq!(d.max_value(), 3.0);
        assert_eq!(
            DenselySampledSpectrum::from_values(400, vec![]).max_value(),
            0.0
        );
    }

    #[test]
    fn rgb_unbounded_splits_scale() {
        let seen = std::cell::Cell::new([9.0f32; 3]);
        let s = RgbUnboundedSpectrum::new([0.2, 0.8, 0.4], |c| {
            seen.set(c);
            RgbSigmoidPolynomial::new(0.0, 0.0, 0.0)
        });
        assert_eq!(s.scale, 1.6);
        assert_eq!(seen.get(), [0.125, 0.5, 0.25]);
        // sigmoid(0) = 1/2, so the spectrum is flat at scale/2 = max(rgb).
        assert!((s.eval(550.0) - 0.8).abs() < 1e-6);
        let z = RgbUnboundedSpectrum::new([0.0; 3], |c| {
            seen.set(c);
            RgbSigmoidPolynomial::default()
        });
        assert_eq!(z.scale, 0.0);
        assert_eq!(seen.get(), [0.0; 3]);
    }

    #[test]
    fn display_uses_pbrt_texts_and_names() {
        assert_eq!(
            Spectrum::Constant(ConstantSpectrum::new(0.5)).to_string(),
            "[ ConstantSpectrum c: 0.500000 ]"
        );
        assert_eq!(
            Spectrum::Blackbody(BlackbodySpectrum::new(3000.0)).to_string(),
            "[ BlackbodySpectrum T: 3000.000000 ]"
        );
        assert_eq!(
            named::get("glass-BK7").unwrap().to_string(),
            "\"glass-BK7\""
        );
        let p = PiecewiseLinearSpectrum::new(vec![400.0, 500.0], vec![1.0, 2.0]).unwrap();
        assert_eq!(
            Spectrum::PiecewiseLinear(p).to_string(),
            "[ PiecewiseLinearSpectrum 400.000000 1.000000 500.000000 2.000000  ]"
        );
    }
}
