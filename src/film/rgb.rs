//! The RGB film (pbrt-v4 `RGBFilm`, book §5.4.4): sensor RGB accumulated
//! per pixel with the filter weights, written as R, G, B in the output
//! colour space.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `maxcomponentvalue` | float | ∞ | a sample's sensor RGB is scaled down so no component exceeds it |
//! | `savefp16` | bool | true | write half floats (values above 65504 are clamped, with a warning) |
//!
//! plus the shared film and sensor parameters (`base.rs`, `sensor.rs`).

use glam::Vec2;

use super::base::{FilmBase, FilmBaseParameters, PixelGrid, SplatGrid};
use super::sensor::PixelSensor;
use super::{build_image, clamp_max_component, clamp_rgb_half, finish_rgb, set_film_metadata, warn_clamped};
use crate::color::{RgbColorSpace, SquareMatrix3};
use crate::filters::Filter;
use crate::image::{Image, ImageMetadata};
use crate::scene::options::PbrtOptions;
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result};
use crate::spectrum::{SampledSpectrum, SampledWavelengths};
use crate::util::error::Reporter;

/// The weighted sums of one pixel.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct RgbPixel {
    pub rgb_sum: [f64; 3],
    pub weight_sum: f64,
}

/// pbrt-v4's `RGBFilm`.
#[derive(Debug)]
pub struct RgbFilm {
    pub(crate) base: FilmBase,
    color_space: &'static RgbColorSpace,
    max_component_value: f32,
    write_fp16: bool,
    filter_integral: f32,
    pub(crate) output_rgb_from_sensor_rgb: SquareMatrix3,
    pixels: PixelGrid<RgbPixel>,
    splats: SplatGrid,
}

impl RgbFilm {
    pub fn new(
        p: FilmBaseParameters,
        color_space: &'static RgbColorSpace,
        max_component_value: f32,
        write_fp16: bool,
    ) -> RgbFilm {
        let base = FilmBase::new(p);
        let output_rgb_from_sensor_rgb = color_space.rgb_from_xyz * base.sensor.xyz_from_sensor_rgb;
        RgbFilm {
            filter_integral: base.filter.integral(),
            pixels: PixelGrid::new(base.pixel_bounds),
            splats: SplatGrid::new(base.pixel_bounds, 3),
            base,
            color_space,
            max_component_value,
            write_fp16,
            output_rgb_from_sensor_rgb,
        }
    }

    /// From the parameters above (pbrt-v4 `RGBFilm::Create`).
    pub fn create(
        params: &ParameterDictionary,
        exposure_time: f32,
        filter: Filter,
        color_space: &'static RgbColorSpace,
        options: &PbrtOptions,
        loc: Option<&FileLoc>,
        reporter: &mut Reporter,
    ) -> Result<RgbFilm> {
        let max_component_value = params.get_one_float("maxcomponentvalue", f32::INFINITY)?;
        let write_fp16 = params.get_one_bool("savefp16", true)?;
        let sensor = PixelSensor::create(params, color_space, exposure_time, loc)?;
        let p = FilmBaseParameters::new(params, filter, sensor, options, loc, reporter)?;
        Ok(RgbFilm::new(p, color_space, max_component_value, write_fp16))
    }

    pub fn color_space(&self) -> &'static RgbColorSpace {
        self.color_space
    }

    pub fn max_component_value(&self) -> f32 {
        self.max_component_value
    }

    pub fn write_fp16(&self) -> bool {
        self.write_fp16
    }

    #[inline]
    pub fn add_sample(&self, p: [i32; 2], l: SampledSpectrum, lambda: &SampledWavelengths, weight: f32) {
        let rgb = clamp_max_component(self.base.sensor.to_sensor_rgb(l, lambda), self.max_component_value);
        debug_assert!(self.base.pixel_bounds.inside_exclusive(p), "sample at {p:?} outside the film");
        if let Some(mut px) = self.pixels.lock(p) {
            for (sum, c) in px.rgb_sum.iter_mut().zip(rgb) {
                *sum += (weight * c) as f64;
            }
            px.weight_sum += weight as f64;
        }
    }

    pub fn add_splat(&self, p: Vec2, l: SampledSpectrum, lambda: &SampledWavelengths) {
        let rgb = clamp_max_component(self.base.sensor.to_sensor_rgb(l, lambda), self.max_component_value);
        self.base.splat_footprint(p, |pi, wt| self.splats.add_rgb(pi, wt, rgb));
    }

    fn pixel_rgb_at(&self, i: usize, splat_scale: f32) -> [f32; 3] {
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
        self.pixels.index(p).map_or([0.0; 3], |i| self.pixel_rgb_at(i, splat_scale))
    }

    pub fn reset_pixel(&self, p: [i32; 2]) {
        if let Some(i) = self.pixels.index(p) {
            *self.pixels.lock_index(i) = RgbPixel::default();
            self.splats.reset_index(i);
        }
    }

    pub fn get_image(&self, metadata: &mut ImageMetadata, splat_scale: f32, reporter: &mut Reporter) -> Image {
        let (image, clamped) = build_image(self.base.pixel_bounds, &["R", "G", "B"], self.write_fp16, |p, out| {
            let mut rgb = self.get_pixel_rgb(p, splat_scale);
            let over = self.write_fp16 && clamp_rgb_half(&mut rgb);
            out.copy_from_slice(&rgb);
            usize::from(over)
        });
        warn_clamped(clamped, reporter);
        set_film_metadata(metadata, &self.base, self.color_space);
        image
    }
}
