//! Creating textures from the scene description (pbrt-v4
//! `FloatTexture::Create`, `SpectrumTexture::Create`,
//! `BasicScene::CreateTextures`).
//!
//! Classes: float `constant`, `scale`, `mix`, `directionmix`, `bilerp`,
//! `imagemap`, `checkerboard`, `dots`, `fbm`, `wrinkled`, `windy`;
//! spectrum `constant`, `scale`, `mix`, `directionmix`, `bilerp`,
//! `imagemap`, `checkerboard`, `dots`, `marble`. `ptex` is refused (this
//! build has no Ptex reader). `constant` reads `value` (float, or a
//! spectrum of the texture's type), default 1.
//!
//! Order, as pbrt-v4: image textures first (they read no other texture),
//! then the other float textures in file order, then the other spectrum
//! textures in file order, so a texture can use any image texture and the
//! textures defined before it. Every spectrum texture is made three times,
//! as an albedo, an unbounded and an illuminant spectrum texture (image
//! textures share one MIP map through the image cache). Unused parameters
//! are fatal after each creation, as pbrt-v4's `ReportUnused`.

use std::path::Path;
use std::sync::Arc;

use super::mapping::{TextureMapping2D, TextureMapping3D};
use super::{bilerp, checkerboard, dots, fbm, image, marble, mix, scale};
use super::{FloatTexture, NamedTextures, SpectrumTexture};
use crate::render::spectra::get_one_spectrum;
use crate::scene::description::{SceneDescription, TextureSceneEntity};
use crate::scene::paramdict::{ParameterDictionary, SpectrumType};
use crate::scene::{FileLoc, Result, SceneError};
use crate::spectrum::{ConstantSpectrum, Spectrum};
use crate::util::error::Reporter;
use crate::util::transform::Transform;

/// What a texture's `create` reads: its parameters, placement, the textures
/// made before it and the options that affect textures.
pub struct TextureParams<'a> {
    pub params: &'a ParameterDictionary,
    /// Render from texture space (the start of the texture's CTM).
    pub render_from_texture: Transform,
    pub loc: &'a FileLoc,
    pub named: &'a NamedTextures,
    /// Where relative file names are resolved.
    pub search_dir: Option<&'a Path>,
    /// `--disable-texture-filtering`: mappings report zero derivatives.
    pub unfiltered: bool,
    /// `--disable-image-textures`: image textures keep only their average.
    pub top_only: bool,
}

impl<'a> TextureParams<'a> {
    /// The parameters of `entity` in scene `desc`.
    pub fn new(entity: &'a TextureSceneEntity, named: &'a NamedTextures, desc: &'a SceneDescription) -> Self {
        TextureParams {
            params: &entity.parameters,
            render_from_texture: entity.render_from_object.start_transform,
            loc: &entity.loc,
            named,
            search_dir: desc.search_directory.as_deref(),
            unfiltered: desc.options.disable_texture_filtering,
            top_only: desc.options.disable_image_textures,
        }
    }

    /// The float texture parameter `name`, a constant `default` if absent.
    pub fn float(&self, name: &str, default: f32) -> Result<Arc<FloatTexture>> {
        self.named.float_param(self.params, name, default)
    }

    /// The spectrum texture parameter `name` of type `ty`, the constant
    /// spectrum `default` if absent.
    pub fn spectrum(
        &self,
        name: &str,
        default: f32,
        ty: SpectrumType,
        reporter: &mut Reporter,
    ) -> Result<Arc<SpectrumTexture>> {
        let default = Spectrum::Constant(ConstantSpectrum::new(default));
        self.named.spectrum_param(self.params, name, default, ty, self.search_dir, reporter)
    }

    /// The 2D mapping the parameters describe.
    pub fn mapping_2d(&self, reporter: &mut Reporter) -> Result<TextureMapping2D> {
        let mut m = TextureMapping2D::create(self.params, &self.render_from_texture, self.loc, reporter)?;
        m.unfiltered = self.unfiltered;
        Ok(m)
    }

    /// The 3D mapping (texture space).
    pub fn mapping_3d(&self) -> TextureMapping3D {
        let mut m = TextureMapping3D::new(&self.render_from_texture);
        m.unfiltered = self.unfiltered;
        m
    }
}

/// The error for a `ptex` texture.
fn ptex_unsupported(loc: &FileLoc, texture: Option<&str>) -> SceneError {
    match texture {
        Some(name) => SceneError::at(loc, format!("\"{}\": ptex textures are not supported by this build", name)),
        None => SceneError::at(loc, "ptex textures are not supported by this build"),
    }
}

/// The float texture of class `name_of_class` described by `entity`
/// (pbrt-v4 `FloatTexture::Create`); `named` holds the textures it may use.
pub fn create_float_texture(
    name_of_class: &str,
    entity: &TextureSceneEntity,
    named: &NamedTextures,
    desc: &SceneDescription,
    reporter: &mut Reporter,
) -> Result<Arc<FloatTexture>> {
    let tp = TextureParams::new(entity, named, desc);
    let tex = match name_of_class {
        "constant" => FloatTexture::Constant(tp.params.get_one_float("value", 1.0)?),
        "scale" => {
            let t = scale::create_float(&tp)?;
            entity.parameters.report_unused()?;
            return Ok(t);
        }
        "mix" => mix::create_float_mix(&tp)?,
        "directionmix" => mix::create_float_direction_mix(&tp)?,
        "bilerp" => bilerp::create_float(&tp, reporter)?,
        "imagemap" => image::create_float(&tp, reporter)?,
        "checkerboard" => checkerboard::create_float(&tp, reporter)?,
        "dots" => dots::create_float(&tp, reporter)?,
        "fbm" => fbm::create_fbm(&tp)?,
        "wrinkled" => fbm::create_wrinkled(&tp)?,
        "windy" => fbm::create_windy(&tp),
        "ptex" => return Err(ptex_unsupported(&entity.loc, None)),
        other => return Err(SceneError::at(&entity.loc, format!("{}: float texture type unknown.", other))),
    };
    entity.parameters.report_unused()?;
    Ok(Arc::new(tex))
}

/// The spectrum texture of class `name_of_class` and type `ty` described by
/// `entity` (pbrt-v4 `SpectrumTexture::Create`).
pub fn create_spectrum_texture(
    name_of_class: &str,
    entity: &TextureSceneEntity,
    named: &NamedTextures,
    desc: &SceneDescription,
    ty: SpectrumType,
    reporter: &mut Reporter,
) -> Result<Arc<SpectrumTexture>> {
    let tp = TextureParams::new(entity, named, desc);
    let tex = match name_of_class {
        "constant" => SpectrumTexture::Constant(
            get_one_spectrum(tp.params, "value", ty, tp.search_dir, reporter)?
                .unwrap_or(Spectrum::Constant(ConstantSpectrum::new(1.0))),
        ),
        "scale" => {
            let t = scale::create_spectrum(&tp, ty, reporter)?;
            entity.parameters.report_unused()?;
            return Ok(t);
        }
        "mix" => mix::create_spectrum_mix(&tp, ty, reporter)?,
        "directionmix" => mix::create_spectrum_direction_mix(&tp, ty, reporter)?,
        "bilerp" => bilerp::create_spectrum(&tp, ty, reporter)?,
        "imagemap" => image::create_spectrum(&tp, ty, reporter)?,
        "checkerboard" => checkerboard::create_spectrum(&tp, ty, reporter)?,
        "dots" => dots::create_spectrum(&tp, ty, reporter)?,
        "marble" => marble::create(&tp)?,
        "ptex" => return Err(ptex_unsupported(&entity.loc, None)),
        other => return Err(SceneError::at(&entity.loc, format!("{}: spectrum texture type unknown.", other))),
    };
    entity.parameters.report_unused()?;
    Ok(Arc::new(tex))
}

/// Whether pbrt-v4 creates this texture ahead of the others (it reads no
/// other texture).
fn is_image(entity: &TextureSceneEntity) -> bool {
    entity.name == "imagemap" || entity.name == "ptex"
}

/// The spectrum texture `name` in its three forms, added to `named`.
fn add_spectrum_texture(
    name: &str,
    entity: &TextureSceneEntity,
    named: &mut NamedTextures,
    desc: &SceneDescription,
    reporter: &mut Reporter,
) -> Result<()> {
    let mut make = |ty| create_spectrum_texture(&entity.name, entity, named, desc, ty, reporter);
    let albedo = make(SpectrumType::Albedo)?;
    let unbounded = make(SpectrumType::Unbounded)?;
    let illuminant = make(SpectrumType::Illuminant)?;
    named.albedo.insert(name.to_string(), albedo);
    named.unbounded.insert(name.to_string(), unbounded);
    named.illuminant.insert(name.to_string(), illuminant);
    Ok(())
}

/// Every named texture of `desc` (pbrt-v4 `BasicScene::CreateTextures`):
/// fatal `N missing textures` if the builder dropped image textures whose
/// file was missing; then image textures, the other float textures and the
/// other spectrum textures, each group in file order.
pub fn create_textures(desc: &SceneDescription, reporter: &mut Reporter) -> Result<NamedTextures> {
    if desc.missing_textures > 0 {
        return Err(SceneError::msg(format!("{} missing textures", desc.missing_textures)));
    }
    let mut named = NamedTextures::default();
    if let Some((name, entity)) = desc.float_textures.iter().chain(&desc.spectrum_textures).find(|(_, e)| e.name == "ptex") {
        return Err(ptex_unsupported(&entity.loc, Some(name)));
    }
    for (name, entity) in desc.float_textures.iter().filter(|(_, e)| is_image(e)) {
        let t = create_float_texture(&entity.name, entity, &named, desc, reporter)?;
        named.float.insert(name.clone(), t);
    }
    for (name, entity) in desc.spectrum_textures.iter().filter(|(_, e)| is_image(e)) {
        add_spectrum_texture(name, entity, &mut named, desc, reporter)?;
    }
    for (name, entity) in desc.float_textures.iter().filter(|(_, e)| !is_image(e)) {
        let t = create_float_texture(&entity.name, entity, &named, desc, reporter)?;
        named.float.insert(name.clone(), t);
    }
    for (name, entity) in desc.spectrum_textures.iter().filter(|(_, e)| !is_image(e)) {
        if entity.render_from_object.is_animated() {
            reporter.warning(
                Some(&entity.loc),
                "Animated world to texture transform not supported. Using start transform.",
            );
        }
        add_spectrum_texture(name, entity, &mut named, desc, reporter)?;
    }
    Ok(named)
}
