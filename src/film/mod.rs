//! Films (pbrt-v4 `film.{h,cpp}`, `base/film.h`, book §5.4; spec §3.4 and
//! §4): where camera samples are accumulated into pixels and turned into
//! the output image. The [`Film`] enum dispatches by `match`:
//!
//! | name | file | what it writes |
//! |---|---|---|
//! | `rgb` (the default) | `rgb.rs` | R, G, B in the film's colour space |
//! | `gbuffer` | `gbuffer.rs` | R, G, B plus albedo, position, depth derivatives, normals, uv, variance (EXR only) |
//! | `spectral` | `spectral.rs` | R, G, B plus `nbuckets` spectral channels in the OpenEXR spectral layout (EXR only) |
//!
//! Parameters every film reads are listed in `base.rs` (resolution, crop
//! window, pixel bounds, file name, diagonal) and `sensor.rs` (`sensor`,
//! `iso`, `whitebalance`); each film's own in its file. The output colour
//! space is the one current at the `Film` directive.
//!
//! A pixel's value is `Σ wᵢ·rgbᵢ / Σ wᵢ + splat_scale · splat / ∫filter`,
//! then `RGBFromXYZ · XYZFromSensorRGB` takes it from sensor RGB to the
//! output space. [`Film::add_sample`] may be called from many threads at
//! once, each pixel from one thread at a time; a pixel's sums are taken in
//! the order its samples arrive (see `base.rs`).
//!
//! Deviation: pbrt-v4's `SpectralFilm::ToOutputRGB` is a fatal error (only
//! SPPM calls it); here it converts as the RGB film does.

mod base;
mod gbuffer;
mod rgb;
mod sensor;
mod spectral;

pub use base::{
    atomic_add_f64, crop_window_pixel_bounds, FilmBase, FilmBaseParameters, PixelGrid, SplatGrid, HALF_MAX,
};
pub use gbuffer::{GBufferFilm, VarianceEstimator, GBUFFER_CHANNELS};
pub use rgb::RgbFilm;
pub use sensor::PixelSensor;
pub use spectral::SpectralFilm;

use std::path::Path;

use glam::{Vec2, Vec3};
use half::f16;
use rayon::prelude::*;

use crate::color::{ColorEncoding, RgbColorSpace, SquareMatrix3};
use crate::filters::Filter;
use crate::geometry::vecmath::face_forward;
use crate::geometry::SurfaceInteraction;
use crate::image::{Image, ImageMetadata, PixelFormat};
use crate::scene::description::SceneEntity;
use crate::scene::options::PbrtOptions;
use crate::scene::{Result, SceneError};
use crate::spectrum::{SampledSpectrum, SampledWavelengths};
use crate::util::bounds::{Bounds2, Bounds2i};
use crate::util::error::Reporter;
use crate::util::transform::CameraTransform;

/// The film names pbrt-v4 knows.
pub const FILM_NAMES: &[&str] = &["rgb", "gbuffer", "spectral"];

/// The geometry at the first visible surface of a camera ray, for the
/// G-buffer film (pbrt-v4 `VisibleSurface`), in render space. pbrt-v4's
/// `set` flag is the `Option` around it in [`Film::add_sample`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VisibleSurface {
    pub p: Vec3,
    /// Geometric normal, facing the viewer.
    pub n: Vec3,
    /// Shading normal, facing the viewer.
    pub ns: Vec3,
    pub uv: Vec2,
    pub time: f32,
    /// Screen-space derivatives of the position (the film writes the z of
    /// each in its output space as `dzdx`, `dzdy`).
    pub dpdx: Vec3,
    pub dpdy: Vec3,
    /// The material's reflectance (rho), at the sample's wavelengths.
    pub albedo: SampledSpectrum,
}

impl VisibleSurface {
    /// From a surface hit and its material's albedo; the normals are
    /// flipped to the side of `si.wo`.
    pub fn new(si: &SurfaceInteraction, albedo: SampledSpectrum) -> VisibleSurface {
        VisibleSurface {
            p: si.p(),
            n: face_forward(si.n, si.wo),
            ns: face_forward(si.shading.n, si.wo),
            uv: si.uv,
            time: si.time,
            dpdx: si.dpdx,
            dpdy: si.dpdy,
            albedo,
        }
    }
}

/// One of pbrt-v4's films.
#[derive(Debug)]
pub enum Film {
    Rgb(RgbFilm),
    GBuffer(Box<GBufferFilm>),
    Spectral(SpectralFilm),
}

impl Film {
    /// pbrt-v4 `Film::Create`: the film named by `entity`, in the colour
    /// space of its parameters, with the camera's shutter interval as the
    /// exposure time and the command-line overrides of `options`
    /// (`--outfile`, `--cropwindow`, `--pixelbounds`, `--quick`). Unused
    /// parameters are an error.
    pub fn create(
        entity: &SceneEntity,
        exposure_time: f32,
        camera_transform: &CameraTransform,
        filter: Filter,
        options: &PbrtOptions,
        reporter: &mut Reporter,
    ) -> Result<Film> {
        let params = &entity.parameters;
        let loc = entity.loc.as_ref();
        let cs = RgbColorSpace::named(params.color_space());
        let film = match entity.name.as_str() {
            "rgb" => Film::Rgb(RgbFilm::create(params, exposure_time, filter, cs, options, loc, reporter)?),
            "gbuffer" => Film::GBuffer(Box::new(GBufferFilm::create(
                params,
                exposure_time,
                camera_transform,
                filter,
                cs,
                options,
                loc,
                reporter,
            )?)),
            "spectral" => {
                Film::Spectral(SpectralFilm::create(params, exposure_time, filter, cs, options, loc, reporter)?)
            }
            name => return Err(SceneError::new(loc, format!("{}: film type unknown.", name))),
        };
        params.report_unused()?;
        Ok(film)
    }

    fn base(&self) -> &FilmBase {
        match self {
            Film::Rgb(f) => &f.base,
            Film::GBuffer(f) => &f.base,
            Film::Spectral(f) => &f.base,
        }
    }

    /// The scene name of this film.
    pub fn name(&self) -> &'static str {
        match self {
            Film::Rgb(_) => "rgb",
            Film::GBuffer(_) => "gbuffer",
            Film::Spectral(_) => "spectral",
        }
    }

    /// The whole image's resolution (the crop is inside it).
    pub fn full_resolution(&self) -> [i32; 2] {
        self.base().full_resolution
    }

    /// The pixels this film holds, half-open.
    pub fn pixel_bounds(&self) -> Bounds2i {
        self.base().pixel_bounds
    }

    /// The region camera samples are drawn from (pbrt-v4 `SampleBounds`).
    pub fn sample_bounds(&self) -> Bounds2<f32> {
        self.base().sample_bounds()
    }

    /// The film diagonal in metres.
    pub fn diagonal(&self) -> f32 {
        self.base().diagonal
    }

    pub fn filter(&self) -> &Filter {
        &self.base().filter
    }

    pub fn sensor(&self) -> &PixelSensor {
        &self.base().sensor
    }

    /// The output file name.
    pub fn filename(&self) -> &str {
        &self.base().filename
    }

    /// Wavelengths for a camera sample: visible-importance sampled, or
    /// uniform over the film's range for the spectral film.
    #[inline]
    pub fn sample_wavelengths(&self, u: f32) -> SampledWavelengths {
        match self {
            Film::Spectral(f) => f.sample_wavelengths(u),
            _ => SampledWavelengths::sample_visible(u),
        }
    }

    /// Whether [`Film::add_sample`] wants the visible surface (only the
    /// G-buffer film does).
    pub fn uses_visible_surface(&self) -> bool {
        matches!(self, Film::GBuffer(_))
    }

    /// Adds radiance `l` at `lambda` with filter weight `weight` to pixel
    /// `p_pixel` (which must be inside the pixel bounds; others are
    /// ignored). Safe from many threads, each pixel from one at a time.
    #[inline]
    pub fn add_sample(
        &self,
        p_pixel: [i32; 2],
        l: SampledSpectrum,
        lambda: &SampledWavelengths,
        visible: Option<&VisibleSurface>,
        weight: f32,
    ) {
        match self {
            Film::Rgb(f) => f.add_sample(p_pixel, l, lambda, weight),
            Film::GBuffer(f) => f.add_sample(p_pixel, l, lambda, visible, weight),
            Film::Spectral(f) => f.add_sample(p_pixel, l, lambda, weight),
        }
    }

    /// Adds `l` at continuous film position `p` to every pixel the filter
    /// reaches, weighted by the filter (light tracing, BDPT, MLT). Safe
    /// from any thread for any pixel.
    pub fn add_splat(&self, p: Vec2, l: SampledSpectrum, lambda: &SampledWavelengths) {
        match self {
            Film::Rgb(f) => f.add_splat(p, l, lambda),
            Film::GBuffer(f) => f.add_splat(p, l, lambda),
            Film::Spectral(f) => f.add_splat(p, l, lambda),
        }
    }

    /// The final RGB of pixel `p` in the output colour space.
    pub fn get_pixel_rgb(&self, p: [i32; 2], splat_scale: f32) -> [f32; 3] {
        match self {
            Film::Rgb(f) => f.get_pixel_rgb(p, splat_scale),
            Film::GBuffer(f) => f.get_pixel_rgb(p, splat_scale),
            Film::Spectral(f) => f.get_pixel_rgb(p, splat_scale),
        }
    }

    /// Radiance as output RGB without accumulating it (pbrt-v4
    /// `ToOutputRGB`, used by SPPM).
    pub fn to_output_rgb(&self, l: SampledSpectrum, lambda: &SampledWavelengths) -> [f32; 3] {
        let m = match self {
            Film::Rgb(f) => &f.output_rgb_from_sensor_rgb,
            Film::GBuffer(f) => &f.output_rgb_from_sensor_rgb,
            Film::Spectral(f) => &f.output_rgb_from_sensor_rgb,
        };
        m.mul_vec(self.sensor().to_sensor_rgb(l, lambda))
    }

    /// Clears pixel `p` (samples and splats).
    pub fn reset_pixel(&self, p: [i32; 2]) {
        match self {
            Film::Rgb(f) => f.reset_pixel(p),
            Film::GBuffer(f) => f.reset_pixel(p),
            Film::Spectral(f) => f.reset_pixel(p),
        }
    }

    /// The image of the pixel bounds; fills `metadata`'s pixel bounds,
    /// full resolution and colour space (and the spectral layout's
    /// strings). Warnings (values clamped to the half-float range) go to
    /// stderr.
    pub fn get_image(&self, metadata: &mut ImageMetadata, splat_scale: f32) -> Image {
        self.get_image_reporting(metadata, splat_scale, &mut Reporter::stderr(false))
    }

    /// [`Film::get_image`] with warnings sent to `reporter`.
    pub fn get_image_reporting(&self, metadata: &mut ImageMetadata, splat_scale: f32, reporter: &mut Reporter) -> Image {
        match self {
            Film::Rgb(f) => f.get_image(metadata, splat_scale, reporter),
            Film::GBuffer(f) => f.get_image(metadata, splat_scale, reporter),
            Film::Spectral(f) => f.get_image(metadata, splat_scale, reporter),
        }
    }

    /// Writes the image to [`Film::filename`] (format by extension,
    /// atomically: a temporary file renamed into place) with `metadata`
    /// (render time, samples per pixel, camera matrices, MSE as the caller
    /// sets them) completed by [`Film::get_image`]. Warnings go to stderr.
    pub fn write_image(&self, metadata: &ImageMetadata, splat_scale: f32) -> std::result::Result<(), String> {
        self.write_image_reporting(metadata, splat_scale, &mut Reporter::stderr(false))
    }

    /// [`Film::write_image`] with warnings sent to `reporter`.
    pub fn write_image_reporting(
        &self,
        metadata: &ImageMetadata,
        splat_scale: f32,
        reporter: &mut Reporter,
    ) -> std::result::Result<(), String> {
        let mut md = metadata.clone();
        let image = self.get_image_reporting(&mut md, splat_scale, reporter);
        crate::image::io::write_reporting(&image, &md, Path::new(self.filename()), reporter).map_err(|e| e.to_string())
    }
}

/// `rgb` scaled down so its largest component is at most `max` (pbrt-v4's
/// `maxcomponentvalue` clamp).
#[inline]
pub(crate) fn clamp_max_component(rgb: [f32; 3], max: f32) -> [f32; 3] {
    let m = rgb[0].max(rgb[1]).max(rgb[2]);
    if m > max {
        rgb.map(|c| c * (max / m))
    } else {
        rgb
    }
}

/// The output RGB of a pixel from its sums: `sum / weight` (when the weight
/// is non-zero) plus `splat_scale · splat / filter_integral`, through `m`.
pub(crate) fn finish_rgb(
    sum: [f64; 3],
    weight: f64,
    splat: [f64; 3],
    splat_scale: f32,
    filter_integral: f32,
    m: &SquareMatrix3,
) -> [f32; 3] {
    let mut rgb = sum.map(|v| v as f32);
    let w = weight as f32;
    if w != 0.0 {
        rgb = rgb.map(|c| c / w);
    }
    for c in 0..3 {
        rgb[c] += (splat_scale as f64 * splat[c] / filter_integral as f64) as f32;
    }
    m.mul_vec(rgb)
}

/// Clamps each of `rgb` to the half-float maximum; true if any was above.
pub(crate) fn clamp_rgb_half(rgb: &mut [f32; 3]) -> bool {
    let over = rgb.iter().any(|&c| c > HALF_MAX);
    if over {
        for c in rgb.iter_mut() {
            *c = c.min(HALF_MAX);
        }
    }
    over
}

/// An image of `bounds` with `channels`, half or float, filled in parallel
/// by rows: `pixel(p, values)` writes pixel `p`'s channels (NaN is stored
/// as 0, as pbrt-v4's `SetChannel`) and returns how many values it
/// clamped. Returns the image and the total clamped.
pub(crate) fn build_image(
    bounds: Bounds2i,
    channels: &[&str],
    fp16: bool,
    pixel: impl Fn([i32; 2], &mut [f32]) -> usize + Sync,
) -> (Image, usize) {
    let [w, h] = bounds.diagonal();
    let nc = channels.len();
    let rows: Vec<(Vec<f32>, usize)> = (0..h)
        .into_par_iter()
        .map(|y| {
            let mut row = vec![0.0f32; w as usize * nc];
            let mut clamped = 0;
            for x in 0..w {
                let p = [bounds.min[0] + x, bounds.min[1] + y];
                clamped += pixel(p, &mut row[x as usize * nc..(x as usize + 1) * nc]);
            }
            (row, clamped)
        })
        .collect();
    let clamped = rows.iter().map(|r| r.1).sum();
    let values = rows.into_iter().flat_map(|r| r.0).map(|v| if v.is_nan() { 0.0 } else { v });
    let res = [w, h];
    let image = if fp16 {
        Image::from_f16(values.map(f16::from_f32).collect(), res, channels)
    } else {
        Image::from_f32(values.collect(), res, channels)
    };
    let format = if fp16 { PixelFormat::Half } else { PixelFormat::Float };
    (image.unwrap_or_else(|| Image::new(format, res, channels, ColorEncoding::Linear)), clamped)
}

/// Records the film's part of the metadata (pbrt-v4's `GetImage`).
pub(crate) fn set_film_metadata(metadata: &mut ImageMetadata, base: &FilmBase, cs: &'static RgbColorSpace) {
    metadata.pixel_bounds = Some(base.pixel_bounds);
    metadata.full_resolution = Some(base.full_resolution);
    metadata.color_space = Some(cs);
}

/// Warns about values clamped to the half-float range.
pub(crate) fn warn_clamped(n: usize, reporter: &mut Reporter) {
    if n > 0 {
        reporter.warning(None, format!("{n} pixel values clamped to maximum fp16 value."));
    }
}
