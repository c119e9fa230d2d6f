//! Lights from scene directives (pbrt-v4 `Light::Create`,
//! `Light::CreateArea`): `LightSource` by name, with the `infinite`
//! light's choice between uniform, image and portal lights, and
//! `AreaLightSource "diffuse"`. Unused parameters are reported after
//! creation, as pbrt-v4 does.

use std::f32::consts::PI;
use std::path::Path;
use std::sync::Arc;

use glam::Vec3;

use super::common::{
    illuminant_spectrum, photometric, read_light_image, select_rgb, RgbIlluminant,
};
use super::infinite::image_upper_hemisphere_illuminance;
use super::{
    DiffuseAreaLight, DistantLight, GoniometricLight, ImageInfiniteLight, Light, PointLight,
    PortalImageInfiniteLight, ProjectionLight, SpotLight, UniformInfiniteLight,
};
use crate::color::{ColorEncoding, RgbColorSpace};
use crate::geometry::{MediumInterface, MediumRef};
use crate::image::{Image, ImageAndMetadata, PixelFormat};
use crate::render::spectra::get_spectrum_array;
use crate::scene::description::{LightSceneEntity, SceneEntity};
use crate::scene::paramdict::{ParameterDictionary, SpectrumType};
use crate::scene::{Result, SceneError};
use crate::shapes::Shape;
use crate::spectrum::{spectrum_to_xyz, Spectrum};
use crate::textures::FloatTexture;
use crate::util::error::{FileLoc, Reporter};
use crate::util::file::resolve_filename;
use crate::util::transform::{CameraTransform, Transform};

/// The light of a `LightSource` directive, in rendering space (its
/// transform's start; `medium` is the medium it sits in).
pub fn create_light(
    entity: &LightSceneEntity,
    camera_transform: &CameraTransform,
    search_dir: Option<&Path>,
    medium: MediumRef,
    reporter: &mut Reporter,
) -> Result<Light> {
    let params = &entity.parameters;
    let loc = Some(&entity.loc);
    let rfl = &entity.render_from_light.start_transform;
    let light = match entity.name.as_str() {
        "point" => Light::Point(PointLight::create(
            rfl, medium, params, search_dir, reporter,
        )?),
        "spot" => Light::Spot(SpotLight::create(
            rfl, medium, params, search_dir, reporter,
        )?),
        "goniometric" => Light::Goniometric(GoniometricLight::create(
            rfl, medium, params, loc, search_dir, reporter,
        )?),
        "projection" => Light::Projection(ProjectionLight::create(
            rfl, medium, params, loc, search_dir, reporter,
        )?),
        "distant" => Light::Distant(DistantLight::create(rfl, params, search_dir, reporter)?),
        "infinite" => create_infinite(rfl, camera_transform, params, loc, search_dir, reporter)?,
        name => {
            return Err(SceneError::at(
                &entity.loc,
                format!("{name}: light type unknown."),
            ))
        }
    };
    params.report_unused()?;
    Ok(light)
}

/// The light of an `AreaLightSource` for one shape (pbrt-v4
/// `Light::CreateArea`; only `diffuse` exists). The light takes the
/// outside medium of `medium_interface` on both sides, as pbrt-v4 does.
pub fn create_area_light(
    entity: &SceneEntity,
    render_from_light: &Transform,
    medium_interface: Option<MediumInterface>,
    shape: Shape,
    alpha: Option<Arc<FloatTexture>>,
    search_dir: Option<&Path>,
    reporter: &mut Reporter,
) -> Result<Light> {
    let loc = entity.loc.as_ref();
    if entity.name != "diffuse" {
        return Err(SceneError::new(
            loc,
            format!("{}: area light type unknown.", entity.name),
        ));
    }
    let mi = medium_interface.map(|mi| MediumInterface::uniform(mi.outside));
    let light = DiffuseAreaLight::create(
        render_from_light,
        mi,
        &entity.parameters,
        loc,
        shape,
        alpha,
        search_dir,
        reporter,
    )?;
    entity.parameters.report_unused()?;
    Ok(Light::DiffuseArea(light))
}

/// `LightSource "infinite"`: uniform with `L` (or the illuminant), an
/// image map with `filename`, a portal light with `portal`.
fn create_infinite(
    render_from_light: &Transform,
    camera_transform: &CameraTransform,
    params: &ParameterDictionary,
    loc: Option<&FileLoc>,
    search_dir: Option<&Path>,
    reporter: &mut Reporter,
) -> Result<Light> {
    let color_space = RgbColorSpace::named(params.color_space());
    let l = get_spectrum_array(params, "L", SpectrumType::Illuminant, search_dir, reporter)?;
    let mut scale = params.get_one_float("scale", 1.0)?;
    let portal = params.get_point3_array("portal")?;
    let filename = params.get_one_string("filename", "")?;
    let e_v = params.get_one_float("illuminance", -1.0)?;

    if filename.is_empty() && portal.is_empty() {
        // Uniform: `L`, or the colour space's illuminant.
        let l0 = l
            .first()
            .cloned()
            .unwrap_or_else(|| illuminant_spectrum(color_space));
        scale /= photometric(&l0);
        if e_v > 0.0 {
            // Illuminance of uniform unit radiance on the upper hemisphere.
            scale *= e_v / PI;
        }
        return Ok(Light::UniformInfinite(UniformInfiniteLight::new(
            *render_from_light,
            &l0,
            scale,
        )));
    }
    if !l.is_empty() && portal.is_empty() {
        return Err(SceneError::new(
            loc,
            "Can't specify both emission \"L\" and \"filename\" with ImageInfiniteLight",
        ));
    }

    let (im, name) = if filename.is_empty() {
        (
            uniform_portal_image(l.first(), color_space, loc, reporter),
            String::new(),
        )
    } else {
        let path = resolve_filename(search_dir, &filename);
        (read_light_image(&path, loc)?, path.display().to_string())
    };
    let image_cs = im.metadata.get_color_space();
    let image = select_rgb(&im.image).ok_or_else(|| {
        SceneError::new(
            loc,
            format!("{name}: image provided to \"infinite\" light must have R, G, and B channels."),
        )
    })?;
    scale /= RgbIlluminant::for_scene(image_cs, loc)?.illuminant_photometric();
    if e_v > 0.0 {
        let k_e = image_upper_hemisphere_illuminance(&image, image_cs.luminance_vector());
        if k_e > 0.0 {
            scale *= e_v / k_e;
        }
    }

    if portal.is_empty() {
        return ImageInfiniteLight::new(*render_from_light, image, image_cs, scale, &name)
            .map(Light::ImageInfinite)
            .map_err(|e| SceneError::new(loc, e));
    }
    let render_from_world = camera_transform.render_from_world();
    let portal: Vec<Vec3> = portal
        .iter()
        .map(|p| render_from_world.apply_point(Vec3::from(*p)))
        .collect();
    PortalImageInfiniteLight::new(
        *render_from_light,
        &image,
        image_cs,
        scale,
        &name,
        &portal,
        reporter,
    )
    .map(Light::PortalInfinite)
    .map_err(|e| SceneError::new(loc, e))
}

/// A 1×1 sRGB image of the portal light's `L` (pbrt-v4 converts the
/// spectrum to RGB so that the portal machinery can use it, warning when
/// it was not RGB). Without `L`, the colour space's illuminant.
fn uniform_portal_image(
    l: Option<&Spectrum>,
    color_space: &RgbColorSpace,
    loc: Option<&FileLoc>,
    reporter: &mut Reporter,
) -> ImageAndMetadata {
    let l = l
        .cloned()
        .unwrap_or_else(|| illuminant_spectrum(color_space));
    if !matches!(l, Spectrum::RgbIlluminant(_)) {
        reporter.warning(
            loc,
            "Converting non-RGB \"L\" parameter to RGB so that a portal light can be used.",
        );
    }
    let srgb = RgbColorSpace::srgb();
    let rgb = srgb.to_rgb(spectrum_to_xyz(&l));
    let mut image = Image::new(
        PixelFormat::Float,
        [1, 1],
        &["R", "G", "B"],
        ColorEncoding::Linear,
    );
    image.set_channels([0, 0], &rgb);
    let mut im = ImageAndMetadata {
        image,
        ..Default::default()
    };
    im.metadata.color_space = Some(srgb);
    im
}
