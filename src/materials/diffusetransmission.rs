//! `Material "diffusetransmission"` (pbrt-v4 `DiffuseTransmissionMaterial`):
//! Lambertian reflection and transmission.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `reflectance` | spectrum texture (albedo) | 0.25 | reflectance; `scale ×` it is clamped to [0, 1] |
//! | `transmittance` | spectrum texture (albedo) | 0.25 | transmittance; `scale ×` it is clamped to [0, 1] |
//! | `scale` | float | 1 | factor on both |
//! | `displacement` | float texture | none | bump map |
//! | `normalmap` | string | none | tangent-space normal map image |

use std::sync::Arc;

use super::common::{CreateContext, SurfaceMaps};
use crate::bxdfs::{BxDF, DiffuseTransmissionBxDF};
use crate::image::Image;
use crate::scene::paramdict::{ParameterDictionary, SpectrumType};
use crate::scene::Result;
use crate::spectrum::{ConstantSpectrum, SampledWavelengths, Spectrum};
use crate::textures::{SpectrumTexture, TextureEvalContext};

/// A Lambertian reflector and transmitter.
#[derive(Clone, Debug)]
pub struct DiffuseTransmissionMaterial {
    pub reflectance: Arc<SpectrumTexture>,
    pub transmittance: Arc<SpectrumTexture>,
    pub scale: f32,
    pub maps: SurfaceMaps,
}

impl DiffuseTransmissionMaterial {
    pub fn create(
        params: &ParameterDictionary,
        ctx: &mut CreateContext,
        normal_map: Option<Arc<Image>>,
    ) -> Result<DiffuseTransmissionMaterial> {
        let mut albedo = |name: &str| {
            ctx.textures.spectrum_param(
                params,
                name,
                Spectrum::Constant(ConstantSpectrum::new(0.25)),
                SpectrumType::Albedo,
                ctx.search_dir,
                ctx.reporter,
            )
        };
        let reflectance = albedo("reflectance")?;
        let transmittance = albedo("transmittance")?;
        let maps = SurfaceMaps::create(params, ctx.textures, normal_map)?;
        let scale = params.get_one_float("scale", 1.0)?;
        Ok(DiffuseTransmissionMaterial {
            reflectance,
            transmittance,
            scale,
            maps,
        })
    }

    pub fn bxdf(&self, ctx: &TextureEvalContext, lambda: &SampledWavelengths) -> BxDF {
        let r = (self.reflectance.evaluate(ctx, lambda) * self.scale).clamp(0.0, 1.0);
        let t = (self.transmittance.evaluate(ctx, lambda) * self.scale).clamp(0.0, 1.0);
        BxDF::DiffuseTransmission(DiffuseTransmissionBxDF::new(r, t))
    }
}
