//! `Material "dielectric"` (pbrt-v4 `DielectricMaterial`): a smooth or rough
//! interface between two dielectrics (glass, water...).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `eta` | float, or spectrum (unbounded) | 1.5 | index of refraction, inside over outside; a non-constant spectrum makes the renderer follow only the first wavelength from this hit on |
//! | `roughness` | float texture | 0 | both roughnesses |
//! | `uroughness`, `vroughness` | float texture | `roughness` | roughness along u and v |
//! | `remaproughness` | bool | true | roughness → alpha as `sqrt` |
//! | `displacement` | float texture | none | bump map |
//! | `normalmap` | string | none | tangent-space normal map image |

use std::sync::Arc;

use super::common::{CreateContext, Eta, Roughness, SurfaceMaps};
use crate::bxdfs::{BxDF, DielectricBxDF};
use crate::image::Image;
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::Result;
use crate::spectrum::SampledWavelengths;
use crate::textures::TextureEvalContext;

/// A dielectric interface.
#[derive(Clone, Debug)]
pub struct DielectricMaterial {
    pub eta: Eta,
    pub roughness: Roughness,
    pub maps: SurfaceMaps,
}

impl DielectricMaterial {
    pub fn create(
        params: &ParameterDictionary,
        ctx: &mut CreateContext,
        normal_map: Option<Arc<Image>>,
    ) -> Result<DielectricMaterial> {
        let eta = Eta::create(params, "eta", 1.5, ctx)?;
        let roughness = Roughness::create(params, ctx.textures)?;
        let maps = SurfaceMaps::create(params, ctx.textures, normal_map)?;
        Ok(DielectricMaterial { eta, roughness, maps })
    }

    /// The BxDF at `ctx`; a spectral `eta` terminates the secondary
    /// wavelengths of `lambda`.
    pub fn bxdf(&self, ctx: &TextureEvalContext, lambda: &mut SampledWavelengths) -> BxDF {
        let eta = self.eta.sample(lambda);
        BxDF::Dielectric(DielectricBxDF::new(eta, self.roughness.distribution(ctx)))
    }
}
