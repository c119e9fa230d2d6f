//! The diffuse area light (book §12.3; pbrt-v4 `DiffuseAreaLight`): a shape
//! emitting constant radiance (or an RGB image over its uv) from one side,
//! or both.
//!
//! Parameters (`AreaLightSource "diffuse"`):
//! | name | type | default | meaning |
//! |---|---|---|---|
//! | `L` | spectrum | colour space illuminant | emitted radiance |
//! | `filename` | string | none | RGB image of radiance over the shape's (u, v) (not with `L`) |
//! | `scale` | float | 1 | multiplies the emission (after photometric normalisation) |
//! | `twosided` | bool | false | emit from both sides |
//! | `power` | float | −1 | if > 0, the total emitted power |
//!
//! An alpha texture masks emission where it cuts the surface away (a
//! value between 0 and 1 keeps a point when a hash of its position is
//! below it, as pbrt-v4 does); a constant alpha of 0 makes the light
//! invisible to rays, so it is treated as a delta light sampled only by
//! light sampling, with its alpha dropped.

use std::f32::consts::PI;
use std::path::Path;
use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::common::{
    dense, illuminant_spectrum, photometric, read_light_image, select_rgb, RgbIlluminant,
};
use super::{LightBounds, LightLeSample, LightLiSample, LightSampleContext, LightType};
use crate::color::RgbColorSpace;
use crate::geometry::{Frame, Interaction, MediumInterface, Point3fi};
use crate::image::{Image, WrapMode};
use crate::render::spectra::get_one_spectrum;
use crate::scene::paramdict::{ParameterDictionary, SpectrumType};
use crate::scene::{Result, SceneError};
use crate::shapes::{Shape, ShapeSampleContext};
use crate::spectrum::{DenselySampledSpectrum, SampledSpectrum, SampledWavelengths, Spectrum};
use crate::textures::{FloatTexture, TextureEvalContext};
use crate::util::error::{FileLoc, Reporter};
use crate::util::file::resolve_filename;
use crate::util::hash::hash_float;
use crate::util::rng::ONE_MINUS_EPSILON;
use crate::util::sampling::{cosine_hemisphere_pdf, sample_cosine_hemisphere};
use crate::util::transform::Transform;

/// Emission given by an image over the surface's (u, v).
#[derive(Clone, Debug)]
struct EmissionImage {
    image: Image,
    emission: RgbIlluminant,
}

/// A shape that emits.
#[derive(Clone, Debug)]
pub struct DiffuseAreaLight {
    light_type: LightType,
    medium_interface: Option<MediumInterface>,
    shape: Shape,
    alpha: Option<Arc<FloatTexture>>,
    area: f32,
    two_sided: bool,
    l_emit: Arc<DenselySampledSpectrum>,
    scale: f32,
    image: Option<EmissionImage>,
}

impl DiffuseAreaLight {
    /// `image`, when given, must have exactly the channels R, G, B; it
    /// replaces `l`. A transform with scale is warned about (except for
    /// triangles and bilinear patches), as pbrt-v4 does.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        render_from_light: &Transform,
        medium_interface: Option<MediumInterface>,
        l: &Spectrum,
        scale: f32,
        shape: Shape,
        alpha: Option<Arc<FloatTexture>>,
        image: Option<(Image, &'static RgbColorSpace)>,
        two_sided: bool,
        reporter: &mut Reporter,
    ) -> std::result::Result<DiffuseAreaLight, String> {
        // A constant zero alpha: rays never see the shape, so only light
        // sampling can reach it (pbrt-v4 makes it a DeltaPosition light).
        let invisible = matches!(alpha.as_deref(), Some(FloatTexture::Constant(a)) if *a == 0.0);
        let light_type = if invisible {
            LightType::DeltaPosition
        } else {
            LightType::Area
        };
        let image = match image {
            Some((image, cs)) => {
                if image.channel_names() != ["R", "G", "B"] {
                    return Err(
                        "Image used for DiffuseAreaLight doesn't have R, G, B channels.".into(),
                    );
                }
                if image.width() == 0 || image.height() == 0 {
                    return Err("Image used for DiffuseAreaLight is empty.".into());
                }
                Some(EmissionImage {
                    image,
                    emission: RgbIlluminant::new(cs)?,
                })
            }
            None => None,
        };
        if render_from_light.has_scale()
            && !matches!(shape, Shape::Triangle(_) | Shape::BilinearPatch(_))
        {
            reporter.warning(
                None,
                "Scaling detected in rendering to light space transformation! The system has numerous \
                 assumptions, implicit and explicit, that this transform will have no scale factors in it. \
                 Proceed at your own risk; your image may have errors.",
            );
        }
        Ok(DiffuseAreaLight {
            light_type,
            medium_interface,
            area: shape.area(),
            shape,
            alpha: if invisible { None } else { alpha },
            two_sided,
            l_emit: dense(l),
            scale,
            image,
        })
    }

    /// pbrt-v4 `DiffuseAreaLight::Create`.
    #[allow(clippy::too_many_arguments)]
    pub fn create(
        render_from_light: &Transform,
        medium_interface: Option<MediumInterface>,
        params: &ParameterDictionary,
        loc: Option<&FileLoc>,
        shape: Shape,
        alpha: Option<Arc<FloatTexture>>,
        search_dir: Option<&Path>,
        reporter: &mut Reporter,
    ) -> Result<DiffuseAreaLight> {
        let l = get_one_spectrum(params, "L", SpectrumType::Illuminant, search_dir, reporter)?;
        let mut scale = params.get_one_float("scale", 1.0)?;
        let two_sided = params.get_one_bool("twosided", false)?;
        let filename = params.get_one_string("filename", "")?;
        let color_space = RgbColorSpace::named(params.color_space());

        let mut image = None;
        if !filename.is_empty() {
            if l.is_some() {
                return Err(SceneError::new(
                    loc,
                    "Both \"L\" and \"filename\" specified for DiffuseAreaLight.",
                ));
            }
            let path = resolve_filename(search_dir, &filename);
            let im = read_light_image(&path, loc)?;
            let rgb = select_rgb(&im.image).ok_or_else(|| {
                SceneError::new(
                    loc,
                    format!(
                        "{}: Image provided to \"diffuse\" area light must have R, G, and B channels.",
                        path.display()
                    ),
                )
            })?;
            image = Some((rgb, im.metadata.get_color_space()));
        }
        let l = l.unwrap_or_else(|| illuminant_spectrum(color_space));
        // Radiance equivalent to 1 nit (the parameter's colour space's
        // illuminant when an image gives the emission).
        scale /= photometric(&l);

        let phi_v = params.get_one_float("power", -1.0)?;
        if phi_v > 0.0 {
            let mut k_e = 1.0;
            if let Some((im, cs)) = &image {
                let lum = cs.luminance_vector();
                let [w, h] = im.resolution();
                k_e = 0.0;
                for y in 0..h {
                    for x in 0..w {
                        for (c, lc) in lum.iter().enumerate() {
                            k_e += im.get_channel_clamp([x, y], c) * lc;
                        }
                    }
                }
                k_e /= (w * h) as f32;
            }
            k_e *= if two_sided { 2.0 } else { 1.0 } * shape.area() * PI;
            if k_e > 0.0 {
                scale *= phi_v / k_e;
            }
        }
        DiffuseAreaLight::new(
            render_from_light,
            medium_interface,
            &l,
            scale,
            shape,
            alpha,
            image,
            two_sided,
            reporter,
        )
        .map_err(|e| SceneError::new(loc, e))
    }

    pub fn light_type(&self) -> LightType {
        self.light_type
    }

    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    pub fn is_two_sided(&self) -> bool {
        self.two_sided
    }

    /// Whether the alpha texture cuts the surface away at `intr`.
    fn alpha_masked(&self, intr: &Interaction) -> bool {
        let Some(alpha) = &self.alpha else {
            return false;
        };
        let a = alpha.evaluate(&TextureEvalContext::from_interaction(intr));
        if a >= 1.0 {
            return false;
        }
        if a <= 0.0 {
            return true;
        }
        hash_float(&intr.p().to_array()) > a
    }

    /// Radiance emitted at `p` (normal `n`, surface coordinates `uv`) in
    /// direction `w`.
    pub fn l(
        &self,
        p: Vec3,
        n: Vec3,
        uv: Vec2,
        w: Vec3,
        lambda: &SampledWavelengths,
    ) -> SampledSpectrum {
        if !self.two_sided && n.dot(w) < 0.0 {
            return SampledSpectrum::splat(0.0);
        }
        let intr = Interaction {
            pi: Point3fi::exact(p),
            uv,
            ..Default::default()
        };
        if self.alpha_masked(&intr) {
            return SampledSpectrum::splat(0.0);
        }
        match &self.image {
            Some(im) => {
                let st = [uv.x, 1.0 - uv.y];
                let wrap = WrapMode::Clamp.into();
                let rgb = [0, 1, 2].map(|c| im.image.bilerp_channel(st, c, wrap));
                self.scale * im.emission.sample(rgb, lambda)
            }
            None => self.scale * self.l_emit.sample(lambda),
        }
    }

    pub fn sample_li(
        &self,
        ctx: &LightSampleContext,
        u: Vec2,
        lambda: &SampledWavelengths,
        _allow_incomplete_pdf: bool,
    ) -> Option<LightLiSample> {
        let shape_ctx = ShapeSampleContext::new(ctx.pi, ctx.n, ctx.ns, 0.0);
        let mut ss = self.shape.sample_from(&shape_ctx, u)?;
        if ss.pdf == 0.0 || (ss.intr.p() - ctx.p()).length_squared() == 0.0 {
            return None;
        }
        ss.intr.medium_interface = self.medium_interface;
        if self.alpha_masked(&ss.intr) {
            return None;
        }
        let wi = (ss.intr.p() - ctx.p()).normalize();
        let le = self.l(ss.intr.p(), ss.intr.n, ss.intr.uv, -wi, lambda);
        if !le.is_nonzero() {
            return None;
        }
        Some(LightLiSample {
            l: le,
            wi,
            pdf: ss.pdf,
            p_light: ss.intr,
        })
    }

    pub fn pdf_li(&self, ctx: &LightSampleContext, wi: Vec3, _allow_incomplete_pdf: bool) -> f32 {
        let shape_ctx = ShapeSampleContext::new(ctx.pi, ctx.n, ctx.ns, 0.0);
        self.shape.pdf_from(&shape_ctx, wi)
    }

    /// π · area · (mean) radiance, doubled when two-sided.
    pub fn phi(&self, lambda: &SampledWavelengths) -> SampledSpectrum {
        let l = match &self.image {
            Some(im) => {
                let [w, h] = im.image.resolution();
                let mut sum = SampledSpectrum::splat(0.0);
                for y in 0..h {
                    for x in 0..w {
                        let rgb = [0, 1, 2].map(|c| im.image.get_channel_clamp([x, y], c));
                        sum += im.emission.sample(rgb, lambda);
                    }
                }
                sum * self.scale / (w * h) as f32
            }
            None => self.l_emit.sample(lambda) * self.scale,
        };
        PI * if self.two_sided { 2.0 } else { 1.0 } * self.area * l
    }

    pub fn bounds(&self) -> LightBounds {
        let mut phi = match &self.image {
            Some(im) => {
                let [w, h] = im.image.resolution();
                let mut sum = 0.0f32;
                for y in 0..h {
                    for x in 0..w {
                        for c in 0..3 {
                            sum += im.image.get_channel_clamp([x, y], c);
                        }
                    }
                }
                sum / (3 * w * h) as f32
            }
            None => self.l_emit.max_value(),
        };
        phi *= self.scale * self.area * PI;
        let nb = self.shape.normal_bounds();
        LightBounds::new(
            self.shape.bounds(),
            nb.w,
            phi,
            nb.cos_theta,
            (PI / 2.0).cos(),
            self.two_sided,
        )
    }

    pub fn sample_le(
        &self,
        u1: Vec2,
        u2: Vec2,
        lambda: &SampledWavelengths,
        time: f32,
    ) -> Option<LightLeSample> {
        let mut ss = self.shape.sample(u1)?;
        ss.intr.time = time;
        ss.intr.medium_interface = self.medium_interface;
        if self.alpha_masked(&ss.intr) {
            return None;
        }
        let (w, pdf_dir) = if self.two_sided {
            let (ux, flip) = if u2.x < 0.5 {
                ((u2.x * 2.0).min(ONE_MINUS_EPSILON), false)
            } else {
                (((u2.x - 0.5) * 2.0).min(ONE_MINUS_EPSILON), true)
            };
            let mut w = sample_cosine_hemisphere(Vec2::new(ux, u2.y));
            if flip {
                w.z = -w.z;
            }
            (w, cosine_hemisphere_pdf(w.z.abs()) / 2.0)
        } else {
            let w = sample_cosine_hemisphere(u2);
            (w, cosine_hemisphere_pdf(w.z))
        };
        if pdf_dir == 0.0 {
            return None;
        }
        let intr = ss.intr;
        let w = Frame::from_z(intr.n).from_local(w);
        let le = self.l(intr.p(), intr.n, intr.uv, w, lambda);
        Some(LightLeSample {
            l: le,
            ray: intr.spawn_ray(w),
            intr: Some(intr),
            pdf_pos: ss.pdf,
            pdf_dir,
        })
    }

    /// The densities of emitting from surface point `intr` in direction `w`.
    pub fn pdf_le_area(&self, intr: &Interaction, w: Vec3) -> (f32, f32) {
        let pdf_pos = self.shape.pdf(intr);
        let pdf_dir = if self.two_sided {
            cosine_hemisphere_pdf(intr.n.dot(w).abs()) / 2.0
        } else {
            cosine_hemisphere_pdf(intr.n.dot(w).max(0.0))
        };
        (pdf_pos, pdf_dir)
    }
}
