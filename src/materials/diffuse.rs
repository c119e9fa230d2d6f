//! `Material "diffuse"` (pbrt-v4 `DiffuseMaterial`): Lambertian reflection.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `reflectance` | spectrum texture (albedo) | 0.5 | reflectance, clamped to [0, 1] |
//! | `displacement` | float texture | none | bump map |
//! | `normalmap` | string | none | tangent-space normal map image |

use std::sync::Arc;

use super::common::{CreateContext, SurfaceMaps};
use crate::bxdfs::{BxDF, DiffuseBxDF};
use crate::image::Image;
use crate::scene::paramdict::{ParameterDictionary, SpectrumType};
use crate::scene::Result;
use crate::spectrum::{ConstantSpectrum, SampledWavelengths, Spectrum};
use crate::textures::{SpectrumTexture, TextureEvalContext};

/// A Lambertian material.
#[derive(Clone, Debug)]
pub struct DiffuseMaterial {
    pub reflectance: Arc<SpectrumTexture>,
    pub maps: SurfaceMaps,
}

impl DiffuseMaterial {
    pub fn create(
        params: &ParameterDictionary,
        ctx: &mut CreateContext,
        normal_map: Option<Arc<Image>>,
    ) -> Result<DiffuseMaterial> {
        let reflectance = ctx.textures.spectrum_param(
            params,
            "reflectance",
            Spectrum::Constant(ConstantSpectrum::new(0.5)),
            SpectrumType::Albedo,
            ctx.search_dir,
            ctx.reporter,
        )?;
        let maps = SurfaceMaps::create(params, ctx.textures, normal_map)?;
        Ok(DiffuseMaterial { reflectance, maps })
    }

    pub fn bxdf(&self, ctx: &TextureEvalContext, lambda: &SampledWavelengths) -> BxDF {
        let r = self.reflectance.evaluate(ctx, lambda).clamp(0.0, 1.0);
        BxDF::Diffuse(DiffuseBxDF::new(r))
    }
}
