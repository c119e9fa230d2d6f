//! What several materials share (pbrt-v4 `materials.cpp`'s repeated
//! parameter reading): the creation context, the roughness parameters, a
//! float-or-spectrum index of refraction, and the per-material surface
//! maps (`displacement` and `normalmap`).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::bxdfs::TrowbridgeReitzDistribution;
use crate::color::encoding::ColorEncoding;
use crate::image::Image;
use crate::render::spectra::get_one_spectrum;
use crate::scene::paramdict::{ParameterDictionary, SpectrumType};
use crate::scene::{Result, SceneError};
use crate::spectrum::{ConstantSpectrum, SampledWavelengths, Spectrum};
use crate::textures::{FloatTexture, NamedTextures, TextureEvalContext};
use crate::util::error::Reporter;
use crate::util::file::resolve_filename;

/// What material creation reads besides the parameters.
pub struct CreateContext<'a> {
    pub textures: &'a NamedTextures,
    pub search_dir: Option<&'a Path>,
    pub reporter: &'a mut Reporter,
    /// Normal maps already read, by resolved file name (materials naming
    /// the same file share one image, as pbrt-v4's `normalMaps` map).
    pub normal_maps: HashMap<PathBuf, Arc<Image>>,
}

/// The Trowbridge–Reitz roughness parameters: `uroughness` and
/// `vroughness` (float textures), each falling back to `roughness`
/// (default 0); `remaproughness` (default true) maps them through
/// [`TrowbridgeReitzDistribution::roughness_to_alpha`].
#[derive(Clone, Debug)]
pub struct Roughness {
    pub u: Arc<FloatTexture>,
    pub v: Arc<FloatTexture>,
    pub remap: bool,
}

impl Roughness {
    /// Reads the roughness parameters, in pbrt-v4's order.
    pub fn create(params: &ParameterDictionary, textures: &NamedTextures) -> Result<Roughness> {
        let u = textures.float_param_or_none(params, "uroughness")?;
        let v = textures.float_param_or_none(params, "vroughness")?;
        let u = match u {
            Some(t) => t,
            None => textures.float_param(params, "roughness", 0.0)?,
        };
        let v = match v {
            Some(t) => t,
            None => textures.float_param(params, "roughness", 0.0)?,
        };
        let remap = params.get_one_bool("remaproughness", true)?;
        Ok(Roughness { u, v, remap })
    }

    /// The microfacet distribution at `ctx`.
    pub fn distribution(&self, ctx: &TextureEvalContext) -> TrowbridgeReitzDistribution {
        let (mut u, mut v) = (self.u.evaluate(ctx), self.v.evaluate(ctx));
        if self.remap {
            u = TrowbridgeReitzDistribution::roughness_to_alpha(u);
            v = TrowbridgeReitzDistribution::roughness_to_alpha(v);
        }
        TrowbridgeReitzDistribution::new(u, v)
    }
}

/// A dielectric's index of refraction: a constant or a spectrum (which
/// makes refraction depend on wavelength).
#[derive(Clone, Debug)]
pub struct Eta(pub Spectrum);

impl Eta {
    /// pbrt-v4's `eta` parameter: a `float` (its first value), else a
    /// spectrum (unbounded), else `default`.
    pub fn create(params: &ParameterDictionary, name: &str, default: f32, ctx: &mut CreateContext) -> Result<Eta> {
        let floats = params.get_float_array(name)?;
        if let Some(&e) = floats.first() {
            return Ok(Eta(Spectrum::Constant(ConstantSpectrum::new(e))));
        }
        let s = get_one_spectrum(params, name, SpectrumType::Unbounded, ctx.search_dir, ctx.reporter)?;
        Ok(Eta(s.unwrap_or(Spectrum::Constant(ConstantSpectrum::new(default)))))
    }

    /// The index at the first wavelength. A non-constant index terminates
    /// the secondary wavelengths (they would refract elsewhere); an index
    /// of 0 (a spectrum that does not cover the wavelength) becomes 1.
    pub fn sample(&self, lambda: &mut SampledWavelengths) -> f32 {
        let e = self.0.eval(lambda[0]);
        if !matches!(self.0, Spectrum::Constant(_)) {
            lambda.terminate_secondary();
        }
        if e == 0.0 {
            1.0
        } else {
            e
        }
    }
}

/// A material's shading-normal perturbation: the `displacement` float
/// texture (bump mapping) and the `normalmap` image (which wins when both
/// are given, as in pbrt-v4).
#[derive(Clone, Debug, Default)]
pub struct SurfaceMaps {
    pub displacement: Option<Arc<FloatTexture>>,
    pub normal_map: Option<Arc<Image>>,
}

impl SurfaceMaps {
    /// Reads `displacement`; `normal_map` was loaded by [`load_normal_map`].
    pub fn create(
        params: &ParameterDictionary,
        textures: &NamedTextures,
        normal_map: Option<Arc<Image>>,
    ) -> Result<SurfaceMaps> {
        Ok(SurfaceMaps {
            displacement: textures.float_param_or_none(params, "displacement")?,
            normal_map,
        })
    }

    pub fn is_empty(&self) -> bool {
        self.displacement.is_none() && self.normal_map.is_none()
    }
}

/// The image of the `normalmap` parameter, if any: read with a linear
/// encoding, reduced to its R, G and B channels, and shared between
/// materials naming the same file.
pub fn load_normal_map(params: &ParameterDictionary, ctx: &mut CreateContext) -> Result<Option<Arc<Image>>> {
    let name = params.get_one_string("normalmap", "")?;
    if name.is_empty() {
        return Ok(None);
    }
    let path = resolve_filename(ctx.search_dir, &name);
    if let Some(img) = ctx.normal_maps.get(&path) {
        return Ok(Some(img.clone()));
    }
    let loc = params.loc("normalmap");
    let read = crate::image::io::read_reporting(&path, Some(ColorEncoding::Linear), ctx.reporter)
        .map_err(|e| SceneError::new(loc, e.to_string()))?;
    let desc = read.image.get_channel_desc(&["R", "G", "B"]).map_err(|_| {
        SceneError::new(
            loc,
            format!("{}: normal map image must contain R, G, and B channels", path.display()),
        )
    })?;
    let img = Arc::new(read.image.select_channels(&desc));
    ctx.normal_maps.insert(path, img.clone());
    Ok(Some(img))
}
