//! What the lights share (pbrt-v4 `LightBase` and the helpers of
//! `lights.cpp`): emission spectra densely sampled once at creation (as
//! pbrt-v4's `LookupSpectrum`), RGB emission from image pixels through a
//! colour space's RGB-to-spectrum table (`RGBIlluminantSpectrum`), reading
//! images that lights use with pbrt-v4's checks, and pbrt-v4's smoothstep
//! with its sampling routines.

use std::path::Path;
use std::sync::Arc;

use glam::Vec3;

use crate::color::rgb2spec::RgbToSpectrumTable;
use crate::color::RgbColorSpace;
use crate::geometry::{Interaction, MediumInterface, Point3fi};
use crate::image::{Image, ImageAndMetadata, ImageChannelDesc};
use crate::scene::{Result, SceneError};
use crate::spectrum::{
    cie, inner_product, spectrum_to_photometric, DenselySampledSpectrum, SampledSpectrum,
    SampledWavelengths, Spectrum,
};
use crate::util::error::FileLoc;

/// A light's emission spectrum, densely sampled over 360–830 nm.
pub fn dense(s: &Spectrum) -> Arc<DenselySampledSpectrum> {
    match s {
        Spectrum::DenselySampled(d) => Arc::new(d.clone()),
        _ => Arc::new(DenselySampledSpectrum::from_spectrum(s)),
    }
}

/// pbrt-v4 `SpectrumToPhotometric`: ∫ȳ·s (only the illuminant of an RGB
/// illuminant spectrum counts).
pub fn photometric(s: &Spectrum) -> f32 {
    spectrum_to_photometric(s)
}

/// ∫ȳ·s of a densely sampled spectrum (a colour space's illuminant).
pub fn photometric_dense(s: &DenselySampledSpectrum) -> f32 {
    inner_product(cie::y(), s)
}

/// The colour space's illuminant as a [`Spectrum`].
pub fn illuminant_spectrum(cs: &RgbColorSpace) -> Spectrum {
    Spectrum::DenselySampled((*cs.illuminant).clone())
}

/// Emission for RGB values of one colour space (pbrt-v4
/// `RGBIlluminantSpectrum(cs, ClampZero(rgb))` evaluated at the sampled
/// wavelengths), with the space's RGB-to-spectrum table held directly.
#[derive(Clone, Copy, Debug)]
pub struct RgbIlluminant {
    pub color_space: &'static RgbColorSpace,
    table: &'static RgbToSpectrumTable,
}

impl RgbIlluminant {
    /// Loads the colour space's RGB-to-spectrum table if needed.
    pub fn new(color_space: &'static RgbColorSpace) -> std::result::Result<RgbIlluminant, String> {
        let table = color_space.load_rgb_to_spectrum_table()?;
        Ok(RgbIlluminant { color_space, table })
    }

    /// As [`RgbIlluminant::new`], the failure as a scene error at `loc`.
    pub fn for_scene(
        color_space: &'static RgbColorSpace,
        loc: Option<&FileLoc>,
    ) -> Result<RgbIlluminant> {
        RgbIlluminant::new(color_space).map_err(|e| SceneError::new(loc, e))
    }

    /// The spectrum of `rgb` (negative components clamped to 0) at `lambda`.
    pub fn sample(&self, rgb: [f32; 3], lambda: &SampledWavelengths) -> SampledSpectrum {
        let rgb = rgb.map(|c| c.max(0.0));
        let m = rgb[0].max(rgb[1]).max(rgb[2]);
        let scale = 2.0 * m;
        if scale == 0.0 {
            return SampledSpectrum::splat(0.0);
        }
        let rsp = self.table.eval(rgb.map(|c| c / scale));
        let l = lambda.lambda();
        let s = rsp.evaluate4(*l);
        let illum = &self.color_space.illuminant;
        SampledSpectrum::new(std::array::from_fn(|i| scale * s[i] * illum.eval(l[i])))
    }

    /// ∫ȳ of the colour space's illuminant (the photometric normaliser of
    /// RGB emission).
    pub fn illuminant_photometric(&self) -> f32 {
        photometric_dense(&self.color_space.illuminant)
    }
}

/// An interaction at a light's position (pbrt-v4 `Interaction(p, &mi)`).
pub fn light_interaction(p: Vec3, mi: Option<MediumInterface>) -> Interaction {
    Interaction {
        pi: Point3fi::exact(p),
        medium_interface: mi,
        ..Default::default()
    }
}

/// The incident radiance at `ctx` from a light at a single point, the origin
/// of light space (the point, spot, goniometric and projection lights):
/// the radiant intensity toward the receiver, `intensity(w)` with `w` the
/// light-space direction from the light to it (not normalised), over the
/// squared distance, with pdf 1. With `skip_zero`, no sample where that is
/// zero (pbrt-v4's spot and projection lights; its point and goniometric
/// lights return it).
pub fn point_source_li(
    render_from_light: &crate::util::transform::Transform,
    medium_interface: MediumInterface,
    ctx: &super::LightSampleContext,
    skip_zero: bool,
    intensity: impl FnOnce(Vec3) -> crate::spectrum::SampledSpectrum,
) -> Option<super::LightLiSample> {
    let p = render_from_light.apply_point(Vec3::ZERO);
    let wi = (p - ctx.p()).normalize();
    let l = intensity(render_from_light.apply_inverse_vector(-wi)) / p.distance_squared(ctx.p());
    if skip_zero && !l.is_nonzero() {
        return None;
    }
    Some(super::LightLiSample { l, wi, pdf: 1.0, p_light: light_interaction(p, Some(medium_interface)) })
}

/// Reads an image a light uses and applies pbrt-v4's checks (no infinite
/// or NaN pixels); errors name the file and are placed at `loc`.
pub fn read_light_image(path: &Path, loc: Option<&FileLoc>) -> Result<ImageAndMetadata> {
    let im = crate::image::read(path).map_err(|e| SceneError::new(loc, e.to_string()))?;
    let name = path.display();
    if im.image.has_any_infinite_pixels() {
        return Err(SceneError::new(
            loc,
            format!("{name}: image has infinite pixel values and so is not suitable as a light."),
        ));
    }
    if im.image.has_any_nan_pixels() {
        return Err(SceneError::new(
            loc,
            format!(
                "{name}: image has not-a-number pixel values and so is not suitable as a light."
            ),
        ));
    }
    Ok(im)
}

/// The image's R, G and B channels as a new three-channel image, or `None`
/// when one is missing.
pub fn select_rgb(image: &Image) -> Option<Image> {
    let desc: ImageChannelDesc = image.get_channel_desc(&["R", "G", "B"]).ok()?;
    Some(image.select_channels(&desc))
}

/// pbrt-v4 `SmoothStep`: 0 below `a`, 1 above `b`, the cubic Hermite ramp
/// between (a step at `a` when `a == b`).
pub fn smooth_step(x: f32, a: f32, b: f32) -> f32 {
    if a == b {
        return if x < a { 0.0 } else { 1.0 };
    }
    let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// The density on `[a, b]` proportional to [`smooth_step`] (pbrt-v4
/// `SmoothStepPDF`).
pub fn smooth_step_pdf(x: f32, a: f32, b: f32) -> f32 {
    if x < a || x > b {
        return 0.0;
    }
    (2.0 / (b - a)) * smooth_step(x, a, b)
}

/// Samples [`smooth_step_pdf`] by inverting its CDF `2t³ − t⁴` with
/// safeguarded Newton iteration (pbrt-v4 `SampleSmoothStep`,
/// `NewtonBisection` with tolerances 1e-6).
pub fn sample_smooth_step(u: f32, a: f32, b: f32) -> f32 {
    let f = |x: f32| {
        let t = (x - a) / (b - a);
        (
            2.0 * t * t * t - t * t * t * t - u,
            smooth_step_pdf(x, a, b),
        )
    };
    let (mut x0, mut x1) = (a, b);
    let (fx0, fx1) = (f(x0).0, f(x1).0);
    if fx0.abs() < 1e-6 {
        return x0;
    }
    if fx1.abs() < 1e-6 {
        return x1;
    }
    let start_is_negative = fx0 < 0.0;
    let mut x_mid = x0 + (x1 - x0) * -fx0 / (fx1 - fx0);
    // Bounded: bisection halves the bracket at least every other step.
    for _ in 0..200 {
        if !(x0 < x_mid && x_mid < x1) {
            x_mid = (x0 + x1) / 2.0;
        }
        let (fm, dfm) = f(x_mid);
        if start_is_negative == (fm < 0.0) {
            x0 = x_mid;
        } else {
            x1 = x_mid;
        }
        if (x1 - x0) < 1e-6 || fm.abs() < 1e-6 {
            return x_mid;
        }
        x_mid -= fm / dfm;
    }
    x_mid
}

/// The spectrum parameter `name` of type illuminant, or the dictionary's
/// colour space illuminant when absent (the default of every light's `I`
/// or `L`).
pub fn spectrum_or_illuminant(
    params: &crate::scene::paramdict::ParameterDictionary,
    name: &str,
    search_dir: Option<&Path>,
    reporter: &mut crate::util::error::Reporter,
) -> Result<Spectrum> {
    let ty = crate::scene::paramdict::SpectrumType::Illuminant;
    Ok(
        match crate::render::spectra::get_one_spectrum(params, name, ty, search_dir, reporter)? {
            Some(s) => s,
            None => illuminant_spectrum(RgbColorSpace::named(params.color_space())),
        },
    )
}

/// The rotation taking rendering-space vectors to `frame`'s local
/// coordinates (pbrt-v4 `Transform(const Frame &)`: the axes as rows); its
/// inverse is the transpose.
pub fn frame_transform(frame: &crate::geometry::Frame) -> crate::util::transform::Transform {
    use crate::util::transform::{Matrix4, Transform};
    let (x, y, z) = (frame.x, frame.y, frame.z);
    let m = Matrix4::new([
        [x.x, x.y, x.z, 0.0],
        [y.x, y.y, y.z, 0.0],
        [z.x, z.y, z.z, 0.0],
        [0.0, 0.0, 0.0, 1.0],
    ]);
    Transform::from_matrices(m, m.transpose())
}
