//! The spectral film (pbrt-v4 `SpectralFilm`; spec §3.4): the RGB film's
//! output plus radiance averaged in `nbuckets` equal wavelength buckets,
//! written in the OpenEXR spectral layout (A. Fichet, R. Pacanowski and
//! A. Wilkie, "An OpenEXR layout for spectral images", JCGT 10(3), 2021).
//! EXR only.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `nbuckets` | integer | 16 | wavelength buckets |
//! | `lambdamin` | float | 360 | lower end of the range (nm; not below 360) |
//! | `lambdamax` | float | 830 | upper end of the range (nm; not above 830) |
//! | `maxcomponentvalue` | float | ∞ | clamp for the sensor RGB and, separately, the spectral values |
//! | `savefp16` | bool | true | write half floats (values above 65504 clamped, with a warning) |
//!
//! plus the shared film and sensor parameters. Wavelengths are sampled
//! uniformly over the range; each bucket holds `Σ w·L·CIE_Y_INTEGRAL /
//! Σ w` of the wavelengths that fell in it (the CIE factor undoes the
//! photometric normalisation of light spectra). Channels: `R G B` then
//! `S0.<centre>nm` per bucket, the centre printed with `%.3f` and the
//! decimal point written as a comma (`S0.374,688nm`); the metadata get
//! `spectralLayoutVersion` "1.0" and `emissiveUnits` "W.m^-2.sr^-1".
//!
//! Beyond pbrt-v4: `nbuckets` below 1 and an empty range are errors (pbrt-v4
//! would index out of bounds or divide by zero).

use std::sync::atomic::{AtomicU64, Ordering};

use glam::Vec2;

use super::base::{FilmBase, FilmBaseParameters, PixelGrid, SplatGrid, HALF_MAX};
use super::rgb::RgbPixel;
use super::sensor::PixelSensor;
use super::{build_image, clamp_max_component, finish_rgb, set_film_metadata, warn_clamped};
use crate::color::{RgbColorSpace, SquareMatrix3};
use crate::filters::Filter;
use crate::geometry::vecmath::lerp;
use crate::image::io::has_extension;
use crate::image::{Image, ImageMetadata};
use crate::scene::options::PbrtOptions;
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result, SceneError};
use crate::spectrum::{SampledSpectrum, SampledWavelengths, CIE_Y_INTEGRAL, LAMBDA_MAX, LAMBDA_MIN, N_SPECTRUM_SAMPLES};
use crate::util::error::Reporter;
use crate::util::float_fmt::{format_float, printf_f};

/// pbrt-v4's `SpectralFilm`.
pub struct SpectralFilm {
    pub(crate) base: FilmBase,
    color_space: &'static RgbColorSpace,
    lambda_min: f32,
    lambda_max: f32,
    n_buckets: usize,
    max_component_value: f32,
    write_fp16: bool,
    filter_integral: f32,
    pub(crate) output_rgb_from_sensor_rgb: SquareMatrix3,
    /// RGB sums (the lock also guards the pixel's buckets).
    pixels: PixelGrid<RgbPixel>,
    /// Per pixel: `n_buckets` radiance sums then `n_buckets` weight sums,
    /// as f64 bits; changed only under the pixel's lock.
    buckets: Vec<AtomicU64>,
    /// Per pixel: 3 RGB splats then `n_buckets` spectral splats.
    splats: SplatGrid,
}

impl std::fmt::Debug for SpectralFilm {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SpectralFilm")
            .field("base", &self.base)
            .field("lambda_min", &self.lambda_min)
            .field("lambda_max", &self.lambda_max)
            .field("n_buckets", &self.n_buckets)
            .field("max_component_value", &self.max_component_value)
            .field("write_fp16", &self.write_fp16)
            .finish_non_exhaustive()
    }
}

/// `a += v` under a lock that already serialises the writers.
#[inline]
fn add_locked(a: &AtomicU64, v: f64) {
    a.store((f64::from_bits(a.load(Ordering::Relaxed)) + v).to_bits(), Ordering::Relaxed);
}

#[inline]
fn load(a: &AtomicU64) -> f64 {
    f64::from_bits(a.load(Ordering::Relaxed))
}

impl SpectralFilm {
    /// `n_buckets ≥ 1` over `lambda_min < lambda_max`.
    pub fn new(
        p: FilmBaseParameters,
        lambda_min: f32,
        lambda_max: f32,
        n_buckets: usize,
        color_space: &'static RgbColorSpace,
        max_component_value: f32,
        write_fp16: bool,
    ) -> SpectralFilm {
        let base = FilmBase::new(p);
        let output_rgb_from_sensor_rgb = color_space.rgb_from_xyz * base.sensor.xyz_from_sensor_rgb;
        let n_pixels = base.pixel_bounds.area() as usize;
        SpectralFilm {
            filter_integral: base.filter.integral(),
            pixels: PixelGrid::new(base.pixel_bounds),
            buckets: (0..2 * n_buckets * n_pixels).map(|_| AtomicU64::new(0)).collect(),
            splats: SplatGrid::new(base.pixel_bounds, 3 + n_buckets),
            base,
            color_space,
            lambda_min,
            lambda_max,
            n_buckets,
            max_component_value,
            write_fp16,
            output_rgb_from_sensor_rgb,
        }
    }

    /// From the parameters above (pbrt-v4 `SpectralFilm::Create`).
    pub fn create(
        params: &ParameterDictionary,
        exposure_time: f32,
        filter: Filter,
        color_space: &'static RgbColorSpace,
        options: &PbrtOptions,
        loc: Option<&FileLoc>,
        reporter: &mut Reporter,
    ) -> Result<SpectralFilm> {
        let sensor = PixelSensor::create(params, color_space, exposure_time, loc)?;
        let p = FilmBaseParameters::new(params, filter, sensor, options, loc, reporter)?;
        let write_fp16 = params.get_one_bool("savefp16", true)?;
        if !has_extension(std::path::Path::new(&p.filename), "exr") {
            return Err(SceneError::new(
                loc,
                format!("{}: EXR is the only output format supported by the SpectralFilm.", p.filename),
            ));
        }
        let n_buckets = params.get_one_int("nbuckets", 16)?;
        let lambda_min = params.get_one_float("lambdamin", LAMBDA_MIN)?;
        let lambda_max = params.get_one_float("lambdamax", LAMBDA_MAX)?;
        if lambda_min < LAMBDA_MIN || lambda_max > LAMBDA_MAX {
            return Err(SceneError::new(
                loc,
                format!(
                    "Unfortunately pbrt must be recompiled to render wavelengths beyond the [{},{}] range ([{},{}] was specified). Please update Lambda_min and/or Lambda_max as necessary in src/pbrt/util/spectrum.h and recompile.",
                    format_float(LAMBDA_MIN),
                    format_float(LAMBDA_MAX),
                    format_float(lambda_min),
                    format_float(lambda_max)
                ),
            ));
        }
        if lambda_min >= lambda_max || lambda_min.is_nan() || lambda_max.is_nan() {
            return Err(SceneError::new(
                loc,
                format!("\"lambdamin\" ({lambda_min}) must be less than \"lambdamax\" ({lambda_max})"),
            ));
        }
        if n_buckets < 1 {
            return Err(SceneError::new(
                params.loc("nbuckets").or(loc),
                format!("\"nbuckets\" must be at least 1 (got {n_buckets})"),
            ));
        }
        let max_component_value = params.get_one_float("maxcomponentvalue", f32::INFINITY)?;
        Ok(SpectralFilm::new(
            p,
            lambda_min,
            lambda_max,
            n_buckets as usize,
            color_space,
            max_component_value,
            write_fp16,
        ))
    }

    pub fn n_buckets(&self) -> usize {
        self.n_buckets
    }

    /// `(lambdamin, lambdamax)`.
    pub fn lambda_range(&self) -> (f32, f32) {
        (self.lambda_min, self.lambda_max)
    }

    /// Uniform over the film's wavelength range.
    #[inline]
    pub fn sample_wavelengths(&self, u: f32) -> SampledWavelengths {
        SampledWavelengths::sample_uniform_range(u, self.lambda_min, self.lambda_max)
    }

    /// The bucket of wavelength `lambda`, clamped to the range.
    #[inline]
    pub fn lambda_to_bucket(&self, lambda: f32) -> usize {
        let b = self.n_buckets as f32 * (lambda - self.lambda_min) / (self.lambda_max - self.lambda_min);
        (b as i64).clamp(0, self.n_buckets as i64 - 1) as usize
    }

    /// The channel names: R, G, B, then `S0.<centre>nm` per bucket.
    pub fn channel_names(&self) -> Vec<String> {
        let mut names: Vec<String> = ["R", "G", "B"].iter().map(|s| s.to_string()).collect();
        for i in 0..self.n_buckets {
            let centre = lerp((i as f32 + 0.5) / self.n_buckets as f32, self.lambda_min, self.lambda_max);
            names.push(format!("S0.{}nm", printf_f(centre as f64, 3).replace('.', ",")));
        }
        names
    }

    /// `maxcomponentvalue` applied to a spectral sample.
    fn clamp_spectrum(&self, l: SampledSpectrum) -> SampledSpectrum {
        let m = l.max_component_value();
        if m > self.max_component_value {
            l * (self.max_component_value / m)
        } else {
            l
        }
    }

    pub fn add_sample(&self, p: [i32; 2], l: SampledSpectrum, lambda: &SampledWavelengths, weight: f32) {
        let rgb = clamp_max_component(self.base.sensor.to_sensor_rgb(l, lambda), self.max_component_value);
        let l = self.clamp_spectrum(l) * (weight * CIE_Y_INTEGRAL);
        debug_assert!(self.base.pixel_bounds.inside_exclusive(p), "sample at {p:?} outside the film");
        let Some(i) = self.pixels.index(p) else { return };
        let mut px = self.pixels.lock_index(i);
        for (sum, c) in px.rgb_sum.iter_mut().zip(rgb) {
            *sum += (weight * c) as f64;
        }
        px.weight_sum += weight as f64;
        let nb = self.n_buckets;
        let (sums, weights) = self.buckets[2 * nb * i..2 * nb * (i + 1)].split_at(nb);
        for k in 0..N_SPECTRUM_SAMPLES {
            let b = self.lambda_to_bucket(lambda[k]);
            add_locked(&sums[b], l[k] as f64);
            add_locked(&weights[b], weight as f64);
        }
    }

    pub fn add_splat(&self, p: Vec2, l: SampledSpectrum, lambda: &SampledWavelengths) {
        let rgb = clamp_max_component(self.base.sensor.to_sensor_rgb(l, lambda), self.max_component_value);
        let l = self.clamp_spectrum(l).safe_div(lambda.pdf()) / N_SPECTRUM_SAMPLES as f32;
        self.base.splat_footprint(p, |pi, wt| {
            self.splats.add_rgb(pi, wt, rgb);
            for k in 0..N_SPECTRUM_SAMPLES {
                let b = self.lambda_to_bucket(lambda[k]);
                self.splats.add(pi, 3 + b, (wt * l[k]) as f64);
            }
        });
    }

    fn rgb_at(&self, i: usize, splat_scale: f32) -> [f32; 3] {
        let px = *self.pixels.lock_index(i);
        let splat = [0, 1, 2].map(|c| self.splats.get_index(i, c));
        finish_rgb(
            px.rgb_sum,
            px.weight_sum,
            splat,
            splat_scale,
            self.filter_integral,
            &self.output_rgb_from_sensor_rgb,
        )
    }

    /// The output RGB of pixel `p` (zero outside the pixel bounds).
    pub fn get_pixel_rgb(&self, p: [i32; 2], splat_scale: f32) -> [f32; 3] {
        self.pixels.index(p).map_or([0.0; 3], |i| self.rgb_at(i, splat_scale))
    }

    /// Bucket `b`'s value at pixel index `i` (0 where no sample fell).
    fn bucket_value(&self, i: usize, b: usize, splat_scale: f32) -> f32 {
        let nb = self.n_buckets;
        let w = load(&self.buckets[2 * nb * i + nb + b]);
        if w > 0.0 {
            let s = load(&self.buckets[2 * nb * i + b]);
            (s / w + splat_scale as f64 * self.splats.get_index(i, 3 + b) / self.filter_integral as f64) as f32
        } else {
            0.0
        }
    }

    pub fn reset_pixel(&self, p: [i32; 2]) {
        if let Some(i) = self.pixels.index(p) {
            let mut px = self.pixels.lock_index(i);
            *px = RgbPixel::default();
            let nb = self.n_buckets;
            for a in &self.buckets[2 * nb * i..2 * nb * (i + 1)] {
                a.store(0, Ordering::Relaxed);
            }
            self.splats.reset_index(i);
        }
    }

    pub fn get_image(&self, metadata: &mut ImageMetadata, splat_scale: f32, reporter: &mut Reporter) -> Image {
        let names = self.channel_names();
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        let fp16 = self.write_fp16;
        let (image, clamped) = build_image(self.base.pixel_bounds, &names, fp16, |p, out| {
            let Some(i) = self.pixels.index(p) else { return 0 };
            let rgb = self.rgb_at(i, splat_scale);
            out[..3].copy_from_slice(&rgb);
            for b in 0..self.n_buckets {
                out[3 + b] = self.bucket_value(i, b, splat_scale);
            }
            let mut n = 0;
            if fp16 {
                for v in out.iter_mut() {
                    if *v > HALF_MAX {
                        *v = HALF_MAX;
                        n += 1;
                    }
                }
            }
            n
        });
        warn_clamped(clamped, reporter);
        set_film_metadata(metadata, &self.base, self.color_space);
        metadata.strings.insert("spectralLayoutVersion".into(), "1.0".into());
        metadata.strings.insert("emissiveUnits".into(), "W.m^-2.sr^-1".into());
        image
    }
}
