//! The pixel sensor (pbrt-v4 `PixelSensor` in `film.{h,cpp}`, book §5.4.2;
//! spec §3.4): how sampled radiance becomes the sensor's RGB, and the
//! matrix from that RGB to XYZ.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `sensor` | string | `"cie1931"` | `cie1931` (the XYZ matching functions) or a camera whose curves are the named spectra `<name>_r`, `<name>_g`, `<name>_b` |
//! | `iso` | float | 100 | sensitivity; imaging ratio = exposure time · iso / 100 |
//! | `whitebalance` | float | 0 | colour temperature (K) of the CIE D illuminant to balance for; 0 is none for `cie1931` and 6500 for a camera |
//!
//! The exposure time is the camera's shutter interval, passed in by the
//! caller. For `cie1931` the sensor RGB is XYZ, and a white balance is a
//! Bradford von Kries transform from the illuminant's white to the output
//! colour space's. For a camera, `XYZFromSensorRGB` is the least-squares
//! fit that maps the camera's responses to the 24 Macbeth ColorChecker
//! swatches under the balancing illuminant to their XYZ under the output
//! space's illuminant (scaled by the illuminant's Y over the camera's G).

use crate::color::colorspace::xyz_to_xy;
use crate::color::{white_balance, RgbColorSpace, SquareMatrix3};
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result, SceneError};
use crate::spectrum::{
    cie, daylight, inner_product, named, spectrum_to_xyz, DenselySampledSpectrum, SampledSpectrum,
    SampledWavelengths, SpectrumFn, LAMBDA_MAX, LAMBDA_MIN,
};

/// A sensor: three response curves, the imaging ratio, and the matrix from
/// its RGB to XYZ.
#[derive(Clone, Debug)]
pub struct PixelSensor {
    r_bar: DenselySampledSpectrum,
    g_bar: DenselySampledSpectrum,
    b_bar: DenselySampledSpectrum,
    imaging_ratio: f32,
    /// Sensor RGB to CIE XYZ (identity for an unbalanced `cie1931`).
    pub xyz_from_sensor_rgb: SquareMatrix3,
}

/// `(Σ b₁·ρ·E, Σ b₂·ρ·E, Σ b₃·ρ·E) / Σ b₂·E` over the integer wavelengths
/// of the visible range (pbrt-v4 `ProjectReflectance`), summed in f64.
fn project_reflectance(
    refl: &impl SpectrumFn,
    illum: &impl SpectrumFn,
    b: [&DenselySampledSpectrum; 3],
) -> [f64; 3] {
    let mut result = [0.0f64; 3];
    let mut g_integral = 0.0f64;
    for l in LAMBDA_MIN as i32..=LAMBDA_MAX as i32 {
        let l = l as f32;
        let e = illum.eval(l) as f64;
        let re = refl.eval(l) as f64 * e;
        g_integral += b[1].eval(l) as f64 * e;
        for c in 0..3 {
            result[c] += b[c].eval(l) as f64 * re;
        }
    }
    result.map(|v| v / g_integral)
}

/// The matrix `M` minimising `Σᵢ |M·aᵢ − bᵢ|²` (pbrt-v4
/// `LinearLeastSquares`: the normal equations, sums in f64); `None` when
/// `AᵀA` is singular.
fn linear_least_squares(a: &[[f64; 3]], b: &[[f64; 3]]) -> Option<SquareMatrix3> {
    let mut ata = [[0.0f64; 3]; 3];
    let mut atb = [[0.0f64; 3]; 3];
    for (ar, br) in a.iter().zip(b) {
        for i in 0..3 {
            for j in 0..3 {
                ata[i][j] += ar[i] * ar[j];
                atb[i][j] += ar[i] * br[j];
            }
        }
    }
    let to32 = |m: [[f64; 3]; 3]| SquareMatrix3::new(m.map(|r| r.map(|v| v as f32)));
    let ata_inv = to32(ata).inverse()?;
    Some((ata_inv * to32(atb)).transpose())
}

impl PixelSensor {
    /// pbrt-v4 `PixelSensor::Create`: the sensor from the film's
    /// parameters, its output colour space and the camera's exposure time.
    pub fn create(
        params: &ParameterDictionary,
        color_space: &RgbColorSpace,
        exposure_time: f32,
        loc: Option<&FileLoc>,
    ) -> Result<PixelSensor> {
        let iso = params.get_one_float("iso", 100.0)?;
        let mut white_balance_temp = params.get_one_float("whitebalance", 0.0)?;
        let sensor_name = params.get_one_string("sensor", "cie1931")?;
        // A camera is balanced for D65 unless told otherwise; cie1931 is
        // left alone.
        if sensor_name != "cie1931" && white_balance_temp == 0.0 {
            white_balance_temp = 6500.0;
        }
        let imaging_ratio = exposure_time * iso / 100.0;
        let illum = (white_balance_temp != 0.0).then(|| daylight(white_balance_temp));

        if sensor_name == "cie1931" {
            return Ok(PixelSensor::cie1931(color_space, illum.as_ref(), imaging_ratio));
        }
        let curve = |ch: &str| named::get(&format!("{sensor_name}_{ch}"));
        let (Some(r), Some(g), Some(b)) = (curve("r"), curve("g"), curve("b")) else {
            return Err(SceneError::new(loc, format!("{sensor_name}: unknown sensor type")));
        };
        let illum = illum.unwrap_or_else(|| daylight(6500.0));
        PixelSensor::with_curves(r, g, b, color_space, &illum, imaging_ratio)
            .ok_or_else(|| SceneError::new(loc, "Sensor XYZ from RGB matrix could not be solved."))
    }

    /// pbrt-v4 `PixelSensor::CreateDefault`: `cie1931` for sRGB output with
    /// imaging ratio 1.
    pub fn create_default() -> PixelSensor {
        PixelSensor::cie1931(RgbColorSpace::srgb(), None::<&DenselySampledSpectrum>, 1.0)
    }

    /// The XYZ-matching sensor, white balanced from `sensor_illum`'s white
    /// to `output`'s when given.
    pub fn cie1931(
        output: &RgbColorSpace,
        sensor_illum: Option<&impl SpectrumFn>,
        imaging_ratio: f32,
    ) -> PixelSensor {
        let xyz_from_sensor_rgb = match sensor_illum {
            Some(illum) => white_balance(xyz_to_xy(spectrum_to_xyz(illum)), output.w),
            None => SquareMatrix3::IDENTITY,
        };
        PixelSensor {
            r_bar: cie::x().clone(),
            g_bar: cie::y().clone(),
            b_bar: cie::z().clone(),
            imaging_ratio,
            xyz_from_sensor_rgb,
        }
    }

    /// A sensor with response curves `r`, `g`, `b`, its XYZ matrix fitted
    /// on the Macbeth swatches lit by `sensor_illum`; `None` if the fit is
    /// singular (e.g. all-zero curves).
    pub fn with_curves(
        r: &impl SpectrumFn,
        g: &impl SpectrumFn,
        b: &impl SpectrumFn,
        output: &RgbColorSpace,
        sensor_illum: &impl SpectrumFn,
        imaging_ratio: f32,
    ) -> Option<PixelSensor> {
        let (r_bar, g_bar, b_bar) = (
            DenselySampledSpectrum::from_spectrum(r),
            DenselySampledSpectrum::from_spectrum(g),
            DenselySampledSpectrum::from_spectrum(b),
        );
        let swatches = named::swatch_reflectances();
        let rgb_camera: Vec<[f64; 3]> = swatches
            .iter()
            .map(|s| project_reflectance(s, sensor_illum, [&r_bar, &g_bar, &b_bar]))
            .collect();
        let white_g = inner_product(sensor_illum, &g_bar) as f64;
        let white_y = inner_product(sensor_illum, cie::y()) as f64;
        let xyz = [cie::x(), cie::y(), cie::z()];
        let xyz_output: Vec<[f64; 3]> = swatches
            .iter()
            .map(|s| project_reflectance(s, &*output.illuminant, xyz).map(|v| v * (white_y / white_g)))
            .collect();
        let xyz_from_sensor_rgb = linear_least_squares(&rgb_camera, &xyz_output)?;
        Some(PixelSensor {
            r_bar,
            g_bar,
            b_bar,
            imaging_ratio,
            xyz_from_sensor_rgb,
        })
    }

    /// exposure time · ISO / 100.
    pub fn imaging_ratio(&self) -> f32 {
        self.imaging_ratio
    }

    /// The response curves `(r̄, ḡ, b̄)`.
    pub fn curves(&self) -> [&DenselySampledSpectrum; 3] {
        [&self.r_bar, &self.g_bar, &self.b_bar]
    }

    /// The sensor's RGB for radiance `l` sampled at `lambda`: each curve
    /// times `l / pdf(λ)`, averaged over the wavelengths, times the imaging
    /// ratio (pbrt-v4 `ToSensorRGB`).
    #[inline]
    pub fn to_sensor_rgb(&self, l: SampledSpectrum, lambda: &SampledWavelengths) -> [f32; 3] {
        let l = l.safe_div(lambda.pdf());
        [
            self.imaging_ratio * (self.r_bar.sample(lambda) * l).average(),
            self.imaging_ratio * (self.g_bar.sample(lambda) * l).average(),
            self.imaging_ratio * (self.b_bar.sample(lambda) * l).average(),
        ]
    }
}
