//! Infinite area lights (book §12.5; pbrt-v4 `UniformInfiniteLight`,
//! `ImageInfiniteLight`): radiance arriving from every direction, constant
//! or looked up in a square equal-area (octahedral) environment map.
//!
//! The image light samples directions in proportion to the map's pixel
//! averages; with `allow_incomplete_pdf` it uses pbrt-v4's compensated
//! distribution instead (the map minus its average, clamped at zero, so
//! that BSDF sampling takes the dim directions; Karlík et al. 2019), and
//! the uniform light returns no sample at all.
//!
//! The `LightSource "infinite"` parameters are read in `create.rs`
//! (`L`, `filename`, `portal`, `scale`, `illuminance`).

use std::f32::consts::PI;
use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::common::{dense, light_interaction, RgbIlluminant};
use super::{LightLeSample, LightLiSample, LightSampleContext};
use crate::color::RgbColorSpace;
use crate::geometry::{Bounds3f, Frame, MediumInterface, MediumRef, Ray};
use crate::image::sky::{equal_area_sphere_to_square, equal_area_square_to_sphere};
use crate::image::{Image, WrapMode};
use crate::spectrum::{DenselySampledSpectrum, SampledSpectrum, SampledWavelengths, Spectrum};
use crate::util::sampling::{
    sample_uniform_disk_concentric, sample_uniform_sphere, uniform_sphere_pdf, PiecewiseConstant2D,
};
use crate::util::transform::Transform;

/// A ray entering the scene's bounding sphere along `w` from a point of
/// the disk facing it (the ray-origin sampling all infinite lights share).
fn ray_into_scene(center: Vec3, radius: f32, w: Vec3, u: Vec2, time: f32) -> Ray {
    let frame = Frame::from_z(-w);
    let cd = sample_uniform_disk_concentric(u);
    let p_disk = center + radius * frame.from_local(Vec3::new(cd.x, cd.y, 0.0));
    Ray::with_time(p_disk + radius * -w, w, time, MediumRef::NONE)
}

/// Constant radiance from all directions.
#[derive(Clone, Debug)]
pub struct UniformInfiniteLight {
    render_from_light: Transform,
    l_emit: Arc<DenselySampledSpectrum>,
    scale: f32,
    scene_center: Vec3,
    scene_radius: f32,
}

impl UniformInfiniteLight {
    pub fn new(render_from_light: Transform, l: &Spectrum, scale: f32) -> UniformInfiniteLight {
        UniformInfiniteLight {
            render_from_light,
            l_emit: dense(l),
            scale,
            scene_center: Vec3::ZERO,
            scene_radius: 0.0,
        }
    }

    pub fn render_from_light(&self) -> &Transform {
        &self.render_from_light
    }

    pub fn preprocess(&mut self, scene_bounds: &Bounds3f) {
        (self.scene_center, self.scene_radius) = scene_bounds.bounding_sphere();
    }

    pub fn le(&self, _ray: &Ray, lambda: &SampledWavelengths) -> SampledSpectrum {
        self.scale * self.l_emit.sample(lambda)
    }

    pub fn sample_li(
        &self,
        ctx: &LightSampleContext,
        u: Vec2,
        lambda: &SampledWavelengths,
        allow_incomplete_pdf: bool,
    ) -> Option<LightLiSample> {
        if allow_incomplete_pdf {
            return None;
        }
        let wi = sample_uniform_sphere(u);
        Some(LightLiSample {
            l: self.scale * self.l_emit.sample(lambda),
            wi,
            pdf: uniform_sphere_pdf(),
            p_light: light_interaction(
                ctx.p() + wi * (2.0 * self.scene_radius),
                Some(MediumInterface::default()),
            ),
        })
    }

    pub fn pdf_li(&self, _ctx: &LightSampleContext, _w: Vec3, allow_incomplete_pdf: bool) -> f32 {
        if allow_incomplete_pdf {
            0.0
        } else {
            uniform_sphere_pdf()
        }
    }

    pub fn phi(&self, lambda: &SampledWavelengths) -> SampledSpectrum {
        4.0 * PI
            * PI
            * self.scene_radius
            * self.scene_radius
            * self.scale
            * self.l_emit.sample(lambda)
    }

    pub fn sample_le(
        &self,
        u1: Vec2,
        u2: Vec2,
        lambda: &SampledWavelengths,
        time: f32,
    ) -> Option<LightLeSample> {
        let w = sample_uniform_sphere(u1);
        Some(LightLeSample {
            l: self.scale * self.l_emit.sample(lambda),
            ray: ray_into_scene(self.scene_center, self.scene_radius, w, u2, time),
            intr: None,
            pdf_pos: 1.0 / (PI * self.scene_radius * self.scene_radius),
            pdf_dir: uniform_sphere_pdf(),
        })
    }

    pub fn pdf_le(&self, _ray: &Ray) -> (f32, f32) {
        (
            1.0 / (PI * self.scene_radius * self.scene_radius),
            uniform_sphere_pdf(),
        )
    }
}

/// Radiance from a square equal-area environment map.
#[derive(Clone, Debug)]
pub struct ImageInfiniteLight {
    render_from_light: Transform,
    image: Image,
    emission: RgbIlluminant,
    scale: f32,
    scene_center: Vec3,
    scene_radius: f32,
    distribution: PiecewiseConstant2D,
    compensated_distribution: PiecewiseConstant2D,
}

impl ImageInfiniteLight {
    /// `image` must be square with exactly the channels R, G, B; `filename`
    /// names it in messages.
    pub fn new(
        render_from_light: Transform,
        image: Image,
        color_space: &'static RgbColorSpace,
        scale: f32,
        filename: &str,
    ) -> Result<ImageInfiniteLight, String> {
        if image.channel_names() != ["R", "G", "B"] {
            return Err(format!(
                "{filename}: image used for ImageInfiniteLight doesn't have R, G, B channels."
            ));
        }
        let [w, h] = image.resolution();
        if w != h || w <= 0 {
            return Err(format!(
                "{filename}: image resolution ({w}, {h}) is non-square. It's unlikely this is an equal area environment map."
            ));
        }
        let (n, m) = (w as usize, h as usize);
        let mut d = image.get_sampling_distribution();
        let distribution = PiecewiseConstant2D::new(&d, n, m);
        // The compensated density: the function minus its average, clamped
        // at 0 (uniform if nothing is left).
        let average = (d.iter().map(|&v| v as f64).sum::<f64>() / d.len() as f64) as f32;
        for v in &mut d {
            *v = (*v - average).max(0.0);
        }
        if d.iter().all(|&v| v == 0.0) {
            d.fill(1.0);
        }
        let compensated_distribution = PiecewiseConstant2D::new(&d, n, m);
        Ok(ImageInfiniteLight {
            render_from_light,
            image,
            emission: RgbIlluminant::new(color_space)?,
            scale,
            scene_center: Vec3::ZERO,
            scene_radius: 0.0,
            distribution,
            compensated_distribution,
        })
    }

    pub fn render_from_light(&self) -> &Transform {
        &self.render_from_light
    }

    pub fn preprocess(&mut self, scene_bounds: &Bounds3f) {
        (self.scene_center, self.scene_radius) = scene_bounds.bounding_sphere();
    }

    /// Emission at map coordinates `uv` (nearest pixel, octahedral wrap).
    fn image_le(&self, uv: Vec2, lambda: &SampledWavelengths) -> SampledSpectrum {
        let wrap = WrapMode::OctahedralSphere.into();
        let rgb = [0, 1, 2].map(|c| self.image.lookup_nearest_channel(uv.to_array(), c, wrap));
        self.scale * self.emission.sample(rgb, lambda)
    }

    /// Map coordinates of the rendering-space direction `w`.
    fn uv_of(&self, w: Vec3) -> Vec2 {
        let w_light = self.render_from_light.apply_inverse_vector(w).normalize();
        Vec2::from(equal_area_sphere_to_square(w_light.to_array()))
    }

    /// The rendering-space direction of map coordinates `uv`.
    fn direction_of(&self, uv: Vec2) -> Vec3 {
        let w_light = Vec3::from(equal_area_square_to_sphere(uv.to_array()));
        self.render_from_light.apply_vector(w_light).normalize()
    }

    pub fn le(&self, ray: &Ray, lambda: &SampledWavelengths) -> SampledSpectrum {
        self.image_le(self.uv_of(ray.d), lambda)
    }

    pub fn sample_li(
        &self,
        ctx: &LightSampleContext,
        u: Vec2,
        lambda: &SampledWavelengths,
        allow_incomplete_pdf: bool,
    ) -> Option<LightLiSample> {
        let dist = if allow_incomplete_pdf {
            &self.compensated_distribution
        } else {
            &self.distribution
        };
        let (uv, map_pdf) = dist.sample(u);
        if map_pdf == 0.0 {
            return None;
        }
        let wi = self.direction_of(uv);
        Some(LightLiSample {
            l: self.image_le(uv, lambda),
            wi,
            pdf: map_pdf / (4.0 * PI),
            p_light: light_interaction(
                ctx.p() + wi * (2.0 * self.scene_radius),
                Some(MediumInterface::default()),
            ),
        })
    }

    pub fn pdf_li(&self, _ctx: &LightSampleContext, w: Vec3, allow_incomplete_pdf: bool) -> f32 {
        let uv = self.uv_of(w);
        let pdf = if allow_incomplete_pdf {
            self.compensated_distribution.pdf(uv)
        } else {
            self.distribution.pdf(uv)
        };
        pdf / (4.0 * PI)
    }

    /// Fluence through the scene's bounding disk: 4π · mean radiance ·
    /// π r² (pbrt-v4's convention for infinite lights).
    pub fn phi(&self, lambda: &SampledWavelengths) -> SampledSpectrum {
        let [w, h] = self.image.resolution();
        let wrap = WrapMode::OctahedralSphere.into();
        let mut sum = SampledSpectrum::splat(0.0);
        for v in 0..h {
            for u in 0..w {
                let rgb = [0, 1, 2].map(|c| self.image.get_channel([u, v], c, wrap));
                sum += self.emission.sample(rgb, lambda);
            }
        }
        4.0 * PI * PI * self.scene_radius * self.scene_radius * self.scale * sum / (w * h) as f32
    }

    pub fn sample_le(
        &self,
        u1: Vec2,
        u2: Vec2,
        lambda: &SampledWavelengths,
        time: f32,
    ) -> Option<LightLeSample> {
        let (uv, map_pdf) = self.distribution.sample(u1);
        if map_pdf == 0.0 {
            return None;
        }
        let w = -self.direction_of(uv);
        Some(LightLeSample {
            l: self.image_le(uv, lambda),
            ray: ray_into_scene(self.scene_center, self.scene_radius, w, u2, time),
            intr: None,
            pdf_pos: 1.0 / (PI * self.scene_radius * self.scene_radius),
            pdf_dir: map_pdf / (4.0 * PI),
        })
    }

    pub fn pdf_le(&self, ray: &Ray) -> (f32, f32) {
        let map_pdf = self.distribution.pdf(self.uv_of(-ray.d));
        (
            1.0 / (PI * self.scene_radius * self.scene_radius),
            map_pdf / (4.0 * PI),
        )
    }
}

/// The upper-hemisphere (+z in light space) illuminance of an RGB
/// equal-area map as pbrt-v4's `illuminance` option computes it: Σ over
/// pixels with z > 0 of luminance · cos θ, times 2π / N.
pub fn image_upper_hemisphere_illuminance(image: &Image, luminance: [f32; 3]) -> f32 {
    let [w, h] = image.resolution();
    let mut e = 0.0f32;
    for y in 0..h {
        let v = (y as f32 + 0.5) / h as f32;
        for x in 0..w {
            let u = (x as f32 + 0.5) / w as f32;
            let d = equal_area_square_to_sphere([u, v]);
            if d[2] <= 0.0 {
                continue;
            }
            for (c, l) in luminance.iter().enumerate() {
                e += image.get_channel_clamp([x, y], c) * l * d[2];
            }
        }
    }
    e * 2.0 * PI / (w * h) as f32
}
