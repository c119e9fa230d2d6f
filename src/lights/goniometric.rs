//! The goniometric light (book §12.2.3; pbrt-v4 `GoniometricLight`): a
//! point light whose intensity over directions is given by a square
//! equal-area (octahedral) image.
//!
//! Parameters (`LightSource "goniometric"`):
//! | name | type | default | meaning |
//! |---|---|---|---|
//! | `I` | spectrum | colour space illuminant | intensity spectrum |
//! | `scale` | float | 1 | multiplies `I` (after photometric normalisation) |
//! | `filename` | string | none | square equal-area image, `Y` or `R`,`G`,`B` (averaged) |
//! | `power` | float | −1 | if > 0, the total emitted power |
//!
//! The light's y and z axes are swapped (pbrt-v4's convention for these
//! maps: +y in the light's space is the image's pole).

use std::f32::consts::PI;
use std::path::Path;
use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::common::{point_source_li, 
    dense, photometric, read_light_image, spectrum_or_illuminant,
};
use super::{LightBounds, LightLeSample, LightLiSample, LightSampleContext};
use crate::geometry::{Bounds3f, MediumInterface, MediumRef, Ray};
use crate::image::sky::{equal_area_sphere_to_square, equal_area_square_to_sphere};
use crate::image::{Image, PixelFormat, WrapMode};
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{Result, SceneError};
use crate::spectrum::{DenselySampledSpectrum, SampledSpectrum, SampledWavelengths, Spectrum};
use crate::util::error::Reporter;
use crate::util::file::resolve_filename;
use crate::util::sampling::PiecewiseConstant2D;
use crate::util::transform::{Matrix4, Transform};

/// A point light with tabulated intensity.
#[derive(Clone, Debug)]
pub struct GoniometricLight {
    render_from_light: Transform,
    medium_interface: MediumInterface,
    i: Arc<DenselySampledSpectrum>,
    scale: f32,
    image: Image,
    distrib: PiecewiseConstant2D,
}

impl GoniometricLight {
    /// `image` must be square with one channel (the relative intensity).
    pub fn new(
        render_from_light: Transform,
        medium_interface: MediumInterface,
        i: &Spectrum,
        scale: f32,
        image: Image,
    ) -> std::result::Result<GoniometricLight, String> {
        let [w, h] = image.resolution();
        if image.n_channels() != 1 || w != h || w <= 0 {
            return Err(format!(
                "goniometric light image must be square with one channel (it is {w}x{h} with {} channels)",
                image.n_channels()
            ));
        }
        let distrib =
            PiecewiseConstant2D::new(&image.get_sampling_distribution(), w as usize, h as usize);
        Ok(GoniometricLight {
            render_from_light,
            medium_interface,
            i: dense(i),
            scale,
            image,
            distrib,
        })
    }

    /// pbrt-v4 `GoniometricLight::Create`.
    pub fn create(
        render_from_light: &Transform,
        medium: MediumRef,
        params: &ParameterDictionary,
        loc: Option<&crate::util::error::FileLoc>,
        search_dir: Option<&Path>,
        reporter: &mut Reporter,
    ) -> Result<GoniometricLight> {
        let i = spectrum_or_illuminant(params, "I", search_dir, reporter)?;
        let mut sc = params.get_one_float("scale", 1.0)?;
        let filename = params.get_one_string("filename", "")?;
        let image = if filename.is_empty() {
            reporter.warning(
                loc,
                "No \"filename\" parameter provided for goniometric light.",
            );
            let mut im = Image::new(
                PixelFormat::Float,
                [1, 1],
                &["Y"],
                crate::color::ColorEncoding::Linear,
            );
            im.set_channel([0, 0], 0, 1.0);
            im
        } else {
            intensity_image(&resolve_filename(search_dir, &filename), loc)?
        };

        sc /= photometric(&i);
        let phi_v = params.get_one_float("power", -1.0)?;
        let k_e = 4.0 * PI * mean_channel(&image);
        if phi_v > 0.0 && k_e > 0.0 {
            sc *= phi_v / k_e;
        }
        let swap_yz = Matrix4::new([
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ]);
        let t = *render_from_light * Transform::from_matrices(swap_yz, swap_yz);
        GoniometricLight::new(t, MediumInterface::uniform(medium), &i, sc, image)
            .map_err(|e| SceneError::new(loc, e))
    }

    pub fn position(&self) -> Vec3 {
        self.render_from_light.apply_point(Vec3::ZERO)
    }

    /// Radiant intensity in the light-space direction `w`.
    pub fn intensity(&self, w: Vec3, lambda: &SampledWavelengths) -> SampledSpectrum {
        let uv = equal_area_sphere_to_square(w.normalize().to_array());
        let v = self
            .image
            .lookup_nearest_channel(uv, 0, WrapMode::Clamp.into());
        self.scale * self.i.sample(lambda) * v
    }

    pub fn sample_li(
        &self,
        ctx: &LightSampleContext,
        _u: Vec2,
        lambda: &SampledWavelengths,
        _allow_incomplete_pdf: bool,
    ) -> Option<LightLiSample> {
        point_source_li(&self.render_from_light, self.medium_interface, ctx, false, |w| {
            self.intensity(w, lambda)
        })
    }

    pub fn pdf_li(&self, _ctx: &LightSampleContext, _wi: Vec3, _allow_incomplete_pdf: bool) -> f32 {
        0.0
    }

    pub fn phi(&self, lambda: &SampledWavelengths) -> SampledSpectrum {
        self.scale * self.i.sample(lambda) * 4.0 * PI * mean_channel(&self.image)
    }

    /// Bounded as an isotropic point light, as pbrt-v4 does.
    pub fn bounds(&self) -> LightBounds {
        let phi = self.scale * self.i.max_value() * 4.0 * PI * mean_channel(&self.image);
        LightBounds::new(
            Bounds3f::from_point(self.position()),
            Vec3::Z,
            phi,
            PI.cos(),
            (PI / 2.0).cos(),
            false,
        )
    }

    pub fn sample_le(
        &self,
        u1: Vec2,
        _u2: Vec2,
        lambda: &SampledWavelengths,
        time: f32,
    ) -> Option<LightLeSample> {
        let (uv, pdf) = self.distrib.sample(u1);
        let w_light = Vec3::from(equal_area_square_to_sphere(uv.to_array()));
        let ray = Ray::with_time(
            self.position(),
            self.render_from_light.apply_vector(w_light),
            time,
            self.medium_interface.outside,
        );
        Some(LightLeSample {
            l: self.intensity(w_light, lambda),
            ray,
            intr: None,
            pdf_pos: 1.0,
            pdf_dir: pdf / (4.0 * PI),
        })
    }

    pub fn pdf_le(&self, ray: &Ray) -> (f32, f32) {
        let w_light = self
            .render_from_light
            .apply_inverse_vector(ray.d)
            .normalize();
        let uv = equal_area_sphere_to_square(w_light.to_array());
        (0.0, self.distrib.pdf(Vec2::from(uv)) / (4.0 * PI))
    }
}

/// The mean of channel 0 over the image's pixels.
fn mean_channel(image: &Image) -> f32 {
    let [w, h] = image.resolution();
    let mut sum = 0.0f32;
    for y in 0..h {
        for x in 0..w {
            sum += image.get_channel_clamp([x, y], 0);
        }
    }
    sum / (w as f32 * h as f32)
}

/// The one-channel intensity image of a goniometric light file: its `Y`
/// channel, or the average of `R`, `G`, `B` (pbrt-v4's checks and
/// messages).
fn intensity_image(path: &Path, loc: Option<&crate::util::error::FileLoc>) -> Result<Image> {
    let im = read_light_image(path, loc)?.image;
    let name = path.display();
    let [w, h] = im.resolution();
    if w != h {
        return Err(SceneError::new(
            loc,
            format!(
                "{name}: image resolution ({w}, {h}) is non-square. It's unlikely this is an equal-area environment map."
            ),
        ));
    }
    let rgb = im.get_channel_desc(&["R", "G", "B"]).ok();
    let y = im.get_channel_desc(&["Y"]).ok();
    match (rgb, y) {
        (Some(_), Some(_)) => Err(SceneError::new(
            loc,
            format!("{name}: has both \"R\", \"G\", and \"B\" or \"Y\" channels."),
        )),
        (Some(rgb), None) => {
            let mut out = Image::new(im.format(), [w, h], &["Y"], im.encoding());
            for py in 0..h {
                for px in 0..w {
                    let v = im
                        .get_channels_desc([px, py], &rgb, WrapMode::Clamp.into())
                        .average();
                    out.set_channel([px, py], 0, v);
                }
            }
            Ok(out)
        }
        (None, Some(y)) => Ok(im.select_channels(&y)),
        (None, None) => Err(SceneError::new(
            loc,
            format!("{name}: has neither \"R\", \"G\", and \"B\" or \"Y\" channels."),
        )),
    }
}
