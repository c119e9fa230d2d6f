//! The projection light (book §12.2.2; pbrt-v4 `ProjectionLight`): a point
//! light that projects an RGB image through a perspective frustum, like a
//! slide projector.
//!
//! Parameters (`LightSource "projection"`):
//! | name | type | default | meaning |
//! |---|---|---|---|
//! | `filename` | string | required | RGB image to project |
//! | `scale` | float | 1 | multiplies the emission (after photometric normalisation) |
//! | `fov` | float | 90 | field of view of the shorter image axis (degrees) |
//! | `power` | float | −1 | if > 0, the total emitted power |
//!
//! The screen window spans `[-aspect, aspect] × [-1, 1]` (or the transpose
//! for a tall image) at distance `1 / tan(fov/2)`; directions with
//! `z < 1e-3` emit nothing. The light's y axis is flipped so the image
//! appears upright.

use std::path::Path;

use glam::{Vec2, Vec3};

use super::common::{point_source_li, read_light_image, select_rgb, RgbIlluminant};
use super::{LightBounds, LightLeSample, LightLiSample, LightSampleContext};
use crate::color::RgbColorSpace;
use crate::geometry::{Bounds3f, MediumInterface, MediumRef, Ray};
use crate::image::{Image, WrapMode};
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{Result, SceneError};
use crate::spectrum::{SampledSpectrum, SampledWavelengths};
use crate::util::bounds::Bounds2;
use crate::util::error::{FileLoc, Reporter};
use crate::util::file::resolve_filename;
use crate::util::sampling::PiecewiseConstant2D;
use crate::util::transform::Transform;

/// The near plane below which directions emit nothing (pbrt-v4 `hither`).
const HITHER: f32 = 1e-3;

/// The projection frustum of an image with the given resolution and field
/// of view: the screen window, `tan(fov/2)` and the window's area `A` at
/// unit distance.
#[derive(Clone, Copy, Debug)]
struct Frustum {
    screen_min: Vec2,
    screen_max: Vec2,
    tan_half: f32,
    area: f32,
}

impl Frustum {
    fn new(res: [i32; 2], fov: f32) -> Frustum {
        let aspect = res[0] as f32 / res[1] as f32;
        let (screen_min, screen_max) = if aspect > 1.0 {
            (Vec2::new(-aspect, -1.0), Vec2::new(aspect, 1.0))
        } else {
            (Vec2::new(-1.0, -1.0 / aspect), Vec2::new(1.0, 1.0 / aspect))
        };
        let tan_half = (fov.to_radians() / 2.0).tan();
        let area = 4.0 * tan_half * tan_half * if aspect > 1.0 { aspect } else { 1.0 / aspect };
        Frustum {
            screen_min,
            screen_max,
            tan_half,
            area,
        }
    }

    /// The unit light-space direction through screen point `ps`
    /// (pbrt-v4 `lightFromScreen` applied to `(ps, 0)`, normalised).
    fn direction(&self, ps: Vec2) -> Vec3 {
        Vec3::new(ps.x * self.tan_half, ps.y * self.tan_half, 1.0).normalize()
    }

    /// The screen point of a light-space direction with `w.z > 0`.
    fn screen_point(&self, w: Vec3) -> Vec2 {
        Vec2::new(w.x, w.y) / (w.z * self.tan_half)
    }

    fn inside(&self, ps: Vec2) -> bool {
        ps.x >= self.screen_min.x
            && ps.x <= self.screen_max.x
            && ps.y >= self.screen_min.y
            && ps.y <= self.screen_max.y
    }

    /// The screen point at the centre of pixel `(x, y)`.
    fn pixel_center(&self, x: i32, y: i32, res: [i32; 2]) -> Vec2 {
        let t = Vec2::new(
            (x as f32 + 0.5) / res[0] as f32,
            (y as f32 + 0.5) / res[1] as f32,
        );
        self.screen_min + t * (self.screen_max - self.screen_min)
    }

    fn screen_area(&self) -> f32 {
        let d = self.screen_max - self.screen_min;
        d.x * d.y
    }
}

/// A point light projecting an image.
#[derive(Clone, Debug)]
pub struct ProjectionLight {
    render_from_light: Transform,
    medium_interface: MediumInterface,
    image: Image,
    emission: RgbIlluminant,
    scale: f32,
    frustum: Frustum,
    distrib: PiecewiseConstant2D,
}

impl ProjectionLight {
    /// `image` must have exactly the channels R, G, B (in that order).
    pub fn new(
        render_from_light: Transform,
        medium_interface: MediumInterface,
        image: Image,
        color_space: &'static RgbColorSpace,
        scale: f32,
        fov: f32,
    ) -> std::result::Result<ProjectionLight, String> {
        if image.channel_names() != ["R", "G", "B"] {
            return Err("Image used for ProjectionLight does not have R, G, B channels.".into());
        }
        let res = image.resolution();
        if res[0] <= 0 || res[1] <= 0 {
            return Err("Image used for ProjectionLight is empty.".into());
        }
        let frustum = Frustum::new(res, fov);
        let f = frustum;
        let d = image.get_sampling_distribution_with(
            move |p| f.direction(Vec2::from(p)).z.powi(3),
            Bounds2 {
                min: frustum.screen_min.to_array(),
                max: frustum.screen_max.to_array(),
            },
        );
        let distrib = PiecewiseConstant2D::with_domain(
            &d,
            res[0] as usize,
            res[1] as usize,
            frustum.screen_min,
            frustum.screen_max,
        );
        Ok(ProjectionLight {
            render_from_light,
            medium_interface,
            image,
            emission: RgbIlluminant::new(color_space)?,
            scale,
            frustum,
            distrib,
        })
    }

    /// pbrt-v4 `ProjectionLight::Create`.
    pub fn create(
        render_from_light: &Transform,
        medium: MediumRef,
        params: &ParameterDictionary,
        loc: Option<&FileLoc>,
        search_dir: Option<&Path>,
        _reporter: &mut Reporter,
    ) -> Result<ProjectionLight> {
        let mut scale = params.get_one_float("scale", 1.0)?;
        let power = params.get_one_float("power", -1.0)?;
        let fov = params.get_one_float("fov", 90.0)?;
        let filename = params.get_one_string("filename", "")?;
        if filename.is_empty() {
            return Err(SceneError::new(
                loc,
                "Must provide \"filename\" to \"projection\" light source",
            ));
        }
        let path = resolve_filename(search_dir, &filename);
        let im = read_light_image(&path, loc)?;
        let color_space = im.metadata.get_color_space();
        let image = select_rgb(&im.image).ok_or_else(|| {
            SceneError::new(
                loc,
                "Image provided to \"projection\" light must have R, G, and B channels.",
            )
        })?;
        let emission = RgbIlluminant::for_scene(color_space, loc)?;
        scale /= emission.illuminant_photometric();
        if power > 0.0 {
            let res = image.resolution();
            let frustum = Frustum::new(res, fov);
            let lum = color_space.luminance_vector();
            let mut sum = 0.0f32;
            for y in 0..res[1] {
                for x in 0..res[0] {
                    let dwda = frustum.direction(frustum.pixel_center(x, y, res)).z.powi(3);
                    for (c, l) in lum.iter().enumerate() {
                        sum += image.get_channel_clamp([x, y], c) * l * dwda;
                    }
                }
            }
            let k_e = frustum.area * sum / (res[0] * res[1]) as f32;
            if k_e > 0.0 {
                scale *= power / k_e;
            }
        }
        let flip = Transform::scale(1.0, -1.0, 1.0);
        ProjectionLight::new(
            *render_from_light * flip,
            MediumInterface::uniform(medium),
            image,
            color_space,
            scale,
            fov,
        )
        .map_err(|e| SceneError::new(loc, e))
    }

    pub fn position(&self) -> Vec3 {
        self.render_from_light.apply_point(Vec3::ZERO)
    }

    fn rgb_at(&self, uv: Vec2) -> [f32; 3] {
        let wrap = WrapMode::Clamp.into();
        let p = uv.to_array();
        [0, 1, 2].map(|c| self.image.lookup_nearest_channel(p, c, wrap))
    }

    /// Radiant intensity in the light-space direction `w`.
    pub fn intensity(&self, w: Vec3, lambda: &SampledWavelengths) -> SampledSpectrum {
        let w = w.normalize();
        if w.z.is_nan() || w.z < HITHER {
            return SampledSpectrum::splat(0.0);
        }
        let ps = self.frustum.screen_point(w);
        if !self.frustum.inside(ps) {
            return SampledSpectrum::splat(0.0);
        }
        let uv =
            (ps - self.frustum.screen_min) / (self.frustum.screen_max - self.frustum.screen_min);
        self.scale * self.emission.sample(self.rgb_at(uv), lambda)
    }

    pub fn sample_li(
        &self,
        ctx: &LightSampleContext,
        _u: Vec2,
        lambda: &SampledWavelengths,
        _allow_incomplete_pdf: bool,
    ) -> Option<LightLiSample> {
        point_source_li(&self.render_from_light, self.medium_interface, ctx, true, |w| {
            self.intensity(w, lambda)
        })
    }

    pub fn pdf_li(&self, _ctx: &LightSampleContext, _wi: Vec3, _allow_incomplete_pdf: bool) -> f32 {
        0.0
    }

    /// Σ over pixels of emission × cos³θ (the solid angle per unit screen
    /// area), times `A / N`.
    pub fn phi(&self, lambda: &SampledWavelengths) -> SampledSpectrum {
        let res = self.image.resolution();
        let mut sum = SampledSpectrum::splat(0.0);
        for y in 0..res[1] {
            for x in 0..res[0] {
                let dwda = self
                    .frustum
                    .direction(self.frustum.pixel_center(x, y, res))
                    .z
                    .powi(3);
                let rgb = [0, 1, 2].map(|c| self.image.get_channel_clamp([x, y], c));
                sum += self.emission.sample(rgb, lambda) * dwda;
            }
        }
        self.scale * self.frustum.area * sum / (res[0] * res[1]) as f32
    }

    pub fn bounds(&self) -> LightBounds {
        let res = self.image.resolution();
        let mut sum = 0.0f32;
        for y in 0..res[1] {
            for x in 0..res[0] {
                let v = [0, 1, 2].map(|c| self.image.get_channel_clamp([x, y], c));
                sum += v[0].max(v[1]).max(v[2]);
            }
        }
        let phi = self.scale * sum / (res[0] * res[1]) as f32;
        let cos_total_width = self.frustum.direction(self.frustum.screen_max).z;
        let p = self.position();
        let w = self.render_from_light.apply_vector(Vec3::Z).normalize();
        LightBounds::new(Bounds3f::from_point(p), w, phi, 1.0, cos_total_width, false)
    }

    pub fn sample_le(
        &self,
        u1: Vec2,
        _u2: Vec2,
        lambda: &SampledWavelengths,
        time: f32,
    ) -> Option<LightLeSample> {
        let (ps, pdf) = self.distrib.sample(u1);
        if pdf == 0.0 {
            return None;
        }
        let w = self.frustum.direction(ps);
        let pdf_dir = pdf * self.frustum.screen_area() / (self.frustum.area * w.z.powi(3));
        let uv =
            (ps - self.frustum.screen_min) / (self.frustum.screen_max - self.frustum.screen_min);
        let l = self.scale * self.emission.sample(self.rgb_at(uv), lambda);
        let ray = Ray::with_time(
            self.position(),
            self.render_from_light.apply_vector(w),
            time,
            self.medium_interface.outside,
        );
        Some(LightLeSample {
            l,
            ray,
            intr: None,
            pdf_pos: 1.0,
            pdf_dir,
        })
    }

    pub fn pdf_le(&self, ray: &Ray) -> (f32, f32) {
        let w = self
            .render_from_light
            .apply_inverse_vector(ray.d)
            .normalize();
        if w.z.is_nan() || w.z < HITHER {
            return (0.0, 0.0);
        }
        let ps = self.frustum.screen_point(w);
        if !self.frustum.inside(ps) {
            return (0.0, 0.0);
        }
        let pdf =
            self.distrib.pdf(ps) * self.frustum.screen_area() / (self.frustum.area * w.z.powi(3));
        (0.0, pdf)
    }
}
