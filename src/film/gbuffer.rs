//! The G-buffer film (pbrt-v4 `GBufferFilm`; spec §3.4, §4.3): the RGB
//! film's output plus the geometry of the first visible surface, for
//! denoisers. EXR only.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `maxcomponentvalue` | float | ∞ | a sample's sensor RGB is scaled down so no component exceeds it |
//! | `savefp16` | bool | true | write half floats (RGB above 65504 is clamped, with a warning) |
//! | `coordinatesystem` | string | `"camera"` | space of P, N, Ns and dz: `camera` or `world` |
//!
//! plus the shared film and sensor parameters. Channels, in this order
//! (EXR files store them sorted by name): `R G B Albedo.R Albedo.G
//! Albedo.B P.X P.Y P.Z dzdx dzdy N.X N.Y N.Z Ns.X Ns.Y Ns.Z u v
//! Variance.R Variance.G Variance.B RelativeVariance.R RelativeVariance.G
//! RelativeVariance.B`. P, uv and dz are averaged over the samples that
//! hit a surface (dz as absolute values), N and Ns are normalised sums,
//! albedo is rho times the colour space's illuminant as RGB (normalised by
//! all samples' weight, as pbrt-v4), and the variances are of the sensor
//! RGB of the samples that hit a surface.

use glam::{Vec2, Vec3};

use super::base::{FilmBase, FilmBaseParameters, PixelGrid, SplatGrid};
use super::sensor::PixelSensor;
use super::{
    build_image, clamp_max_component, clamp_rgb_half, finish_rgb, set_film_metadata, warn_clamped, VisibleSurface,
};
use crate::color::{RgbColorSpace, SquareMatrix3};
use crate::filters::Filter;
use crate::image::io::has_extension;
use crate::image::{Image, ImageMetadata};
use crate::scene::options::PbrtOptions;
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result, SceneError};
use crate::spectrum::{SampledSpectrum, SampledWavelengths};
use crate::util::error::Reporter;
use crate::util::transform::{AnimatedTransform, CameraTransform};

/// The G-buffer's channels, in pbrt-v4's order.
pub const GBUFFER_CHANNELS: [&str; 25] = [
    "R",
    "G",
    "B",
    "Albedo.R",
    "Albedo.G",
    "Albedo.B",
    "P.X",
    "P.Y",
    "P.Z",
    "dzdx",
    "dzdy",
    "N.X",
    "N.Y",
    "N.Z",
    "Ns.X",
    "Ns.Y",
    "Ns.Z",
    "u",
    "v",
    "Variance.R",
    "Variance.G",
    "Variance.B",
    "RelativeVariance.R",
    "RelativeVariance.G",
    "RelativeVariance.B",
];

/// Welford's running mean and variance (pbrt-v4 `VarianceEstimator`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VarianceEstimator {
    mean: f32,
    s: f32,
    n: i64,
}

impl VarianceEstimator {
    pub fn add(&mut self, x: f32) {
        self.n += 1;
        let delta = x - self.mean;
        self.mean += delta / self.n as f32;
        self.s += delta * (x - self.mean);
    }

    pub fn mean(&self) -> f32 {
        self.mean
    }

    pub fn count(&self) -> i64 {
        self.n
    }

    /// The sample variance (0 with fewer than two values).
    pub fn variance(&self) -> f32 {
        if self.n > 1 {
            self.s / (self.n - 1) as f32
        } else {
            0.0
        }
    }

    /// Variance over mean (0 with no values or a zero mean).
    pub fn relative_variance(&self) -> f32 {
        if self.n < 1 || self.mean == 0.0 {
            0.0
        } else {
            self.variance() / self.mean
        }
    }
}

/// The sums of one G-buffer pixel.
#[derive(Clone, Copy, Debug, Default)]
struct GBufferPixel {
    rgb_sum: [f64; 3],
    weight_sum: f64,
    g_buffer_weight_sum: f64,
    p_sum: Vec3,
    dzdx_sum: f32,
    dzdy_sum: f32,
    n_sum: Vec3,
    ns_sum: Vec3,
    uv_sum: Vec2,
    albedo_sum: [f64; 3],
    variance: [VarianceEstimator; 3],
}

/// One sample's surface values in the output space.
struct SurfaceSample {
    p: Vec3,
    n: Vec3,
    ns: Vec3,
    dzdx: f32,
    dzdy: f32,
    albedo: [f32; 3],
}

/// pbrt-v4's `GBufferFilm`.
#[derive(Debug)]
pub struct GBufferFilm {
    pub(crate) base: FilmBase,
    output_from_render: AnimatedTransform,
    apply_inverse: bool,
    color_space: &'static RgbColorSpace,
    max_component_value: f32,
    write_fp16: bool,
    filter_integral: f32,
    pub(crate) output_rgb_from_sensor_rgb: SquareMatrix3,
    pixels: PixelGrid<GBufferPixel>,
    splats: SplatGrid,
}

impl GBufferFilm {
    /// `output_from_render` (applied inverted when `apply_inverse`) takes
    /// render-space geometry to the output space.
    pub fn new(
        p: FilmBaseParameters,
        output_from_render: AnimatedTransform,
        apply_inverse: bool,
        color_space: &'static RgbColorSpace,
        max_component_value: f32,
        write_fp16: bool,
    ) -> GBufferFilm {
        let base = FilmBase::new(p);
        let output_rgb_from_sensor_rgb = color_space.rgb_from_xyz * base.sensor.xyz_from_sensor_rgb;
        GBufferFilm {
            filter_integral: base.filter.integral(),
            pixels: PixelGrid::new(base.pixel_bounds),
            splats: SplatGrid::new(base.pixel_bounds, 3),
            base,
            output_from_render,
            apply_inverse,
            color_space,
            max_component_value,
            write_fp16,
            output_rgb_from_sensor_rgb,
        }
    }

    /// From the parameters above (pbrt-v4 `GBufferFilm::Create`).
    #[allow(clippy::too_many_arguments)]
    pub fn create(
        params: &ParameterDictionary,
        exposure_time: f32,
        camera_transform: &CameraTransform,
        filter: Filter,
        color_space: &'static RgbColorSpace,
        options: &PbrtOptions,
        loc: Option<&FileLoc>,
        reporter: &mut Reporter,
    ) -> Result<GBufferFilm> {
        let max_component_value = params.get_one_float("maxcomponentvalue", f32::INFINITY)?;
        let write_fp16 = params.get_one_bool("savefp16", true)?;
        let sensor = PixelSensor::create(params, color_space, exposure_time, loc)?;
        let p = FilmBaseParameters::new(params, filter, sensor, options, loc, reporter)?;
        if !has_extension(std::path::Path::new(&p.filename), "exr") {
            return Err(SceneError::new(
                loc,
                format!("{}: EXR is the only format supported by the GBufferFilm.", p.filename),
            ));
        }
        let coordinate_system = params.get_one_string("coordinatesystem", "camera")?;
        let (output_from_render, apply_inverse) = match coordinate_system.as_str() {
            "camera" => (*camera_transform.render_from_camera(), true),
            "world" => (AnimatedTransform::from_static(*camera_transform.world_from_render()), false),
            _ => {
                return Err(SceneError::new(
                    loc,
                    format!(
                        "{coordinate_system}: unknown coordinate system for GBufferFilm. (Expecting \"camera\" or \"world\".)"
                    ),
                ))
            }
        };
        Ok(GBufferFilm::new(p, output_from_render, apply_inverse, color_space, max_component_value, write_fp16))
    }

    pub fn color_space(&self) -> &'static RgbColorSpace {
        self.color_space
    }

    /// `vs` in the output space, with its albedo as RGB.
    fn surface_sample(&self, vs: &VisibleSurface, lambda: &SampledWavelengths) -> SurfaceSample {
        let t = self.output_from_render.interpolate(vs.time);
        let (p, n, ns, dpdx, dpdy) = if self.apply_inverse {
            (
                t.apply_inverse_point(vs.p),
                t.apply_inverse_normal(vs.n),
                t.apply_inverse_normal(vs.ns),
                t.apply_inverse_vector(vs.dpdx),
                t.apply_inverse_vector(vs.dpdy),
            )
        } else {
            (
                t.apply_point(vs.p),
                t.apply_normal(vs.n),
                t.apply_normal(vs.ns),
                t.apply_vector(vs.dpdx),
                t.apply_vector(vs.dpdy),
            )
        };
        let albedo = vs.albedo * self.color_space.illuminant.sample(lambda);
        SurfaceSample {
            p,
            n,
            ns,
            dzdx: dpdx.z,
            dzdy: dpdy.z,
            albedo: self.color_space.sampled_to_rgb(&albedo, lambda),
        }
    }

    pub fn add_sample(
        &self,
        p: [i32; 2],
        l: SampledSpectrum,
        lambda: &SampledWavelengths,
        visible: Option<&VisibleSurface>,
        weight: f32,
    ) {
        let rgb = clamp_max_component(self.base.sensor.to_sensor_rgb(l, lambda), self.max_component_value);
        let surface = visible.map(|vs| (self.surface_sample(vs, lambda), vs.uv));
        debug_assert!(self.base.pixel_bounds.inside_exclusive(p), "sample at {p:?} outside the film");
        let Some(mut px) = self.pixels.lock(p) else { return };
        if let Some((s, uv)) = surface {
            px.g_buffer_weight_sum += weight as f64;
            for (v, c) in px.variance.iter_mut().zip(rgb) {
                v.add(c);
            }
            px.p_sum += weight * s.p;
            px.n_sum += weight * s.n;
            px.ns_sum += weight * s.ns;
            px.dzdx_sum += weight * s.dzdx;
            px.dzdy_sum += weight * s.dzdy;
            px.uv_sum += weight * uv;
            for c in 0..3 {
                px.albedo_sum[c] += (weight * s.albedo[c]) as f64;
            }
        }
        for (sum, c) in px.rgb_sum.iter_mut().zip(rgb) {
            *sum += (c * weight) as f64;
        }
        px.weight_sum += weight as f64;
    }

    pub fn add_splat(&self, p: Vec2, l: SampledSpectrum, lambda: &SampledWavelengths) {
        let rgb = clamp_max_component(self.base.sensor.to_sensor_rgb(l, lambda), self.max_component_value);
        self.base.splat_footprint(p, |pi, wt| self.splats.add_rgb(pi, wt, rgb));
    }

    fn splat_at(&self, i: usize) -> [f64; 3] {
        [0, 1, 2].map(|c| self.splats.get_index(i, c))
    }

    /// The output RGB of pixel `p` (zero outside the pixel bounds).
    pub fn get_pixel_rgb(&self, p: [i32; 2], splat_scale: f32) -> [f32; 3] {
        let Some(i) = self.pixels.index(p) else { return [0.0; 3] };
        let px = *self.pixels.lock_index(i);
        finish_rgb(
            px.rgb_sum,
            px.weight_sum,
            self.splat_at(i),
            splat_scale,
            self.filter_integral,
            &self.output_rgb_from_sensor_rgb,
        )
    }

    pub fn reset_pixel(&self, p: [i32; 2]) {
        if let Some(i) = self.pixels.index(p) {
            *self.pixels.lock_index(i) = GBufferPixel::default();
            self.splats.reset_index(i);
        }
    }

    /// Every channel of pixel index `i` into `out`; true if RGB was
    /// clamped to the half range.
    fn pixel_channels(&self, i: usize, splat_scale: f32, out: &mut [f32]) -> bool {
        let px = *self.pixels.lock_index(i);
        let mut rgb = finish_rgb(
            px.rgb_sum,
            px.weight_sum,
            self.splat_at(i),
            splat_scale,
            self.filter_integral,
            &self.output_rgb_from_sensor_rgb,
        );
        let over = self.write_fp16 && clamp_rgb_half(&mut rgb);
        let mut albedo = px.albedo_sum.map(|v| v as f32);
        if px.weight_sum != 0.0 {
            albedo = albedo.map(|a| a / px.weight_sum as f32);
        }
        let (mut pt, mut uv, mut dzdx, mut dzdy) = (px.p_sum, px.uv_sum, px.dzdx_sum, px.dzdy_sum);
        if px.g_buffer_weight_sum != 0.0 {
            let w = px.g_buffer_weight_sum as f32;
            pt /= w;
            uv /= w;
            dzdx /= w;
            dzdy /= w;
        }
        let unit = |v: Vec3| if v.length_squared() > 0.0 { v.normalize() } else { Vec3::ZERO };
        let (n, ns) = (unit(px.n_sum), unit(px.ns_sum));
        let var = px.variance;
        let values = [
            rgb[0],
            rgb[1],
            rgb[2],
            albedo[0],
            albedo[1],
            albedo[2],
            pt.x,
            pt.y,
            pt.z,
            dzdx.abs(),
            dzdy.abs(),
            n.x,
            n.y,
            n.z,
            ns.x,
            ns.y,
            ns.z,
            uv.x,
            uv.y,
            var[0].variance(),
            var[1].variance(),
            var[2].variance(),
            var[0].relative_variance(),
            var[1].relative_variance(),
            var[2].relative_variance(),
        ];
        out.copy_from_slice(&values);
        over
    }

    pub fn get_image(&self, metadata: &mut ImageMetadata, splat_scale: f32, reporter: &mut Reporter) -> Image {
        let (image, clamped) = build_image(self.base.pixel_bounds, &GBUFFER_CHANNELS, self.write_fp16, |p, out| {
            self.pixels.index(p).map_or(0, |i| usize::from(self.pixel_channels(i, splat_scale, out)))
        });
        warn_clamped(clamped, reporter);
        set_film_metadata(metadata, &self.base, self.color_space);
        image
    }
}
