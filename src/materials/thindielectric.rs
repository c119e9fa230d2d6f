//! `Material "thindielectric"` (pbrt-v4 `ThinDielectricMaterial`): a thin
//! dielectric slab (a window pane), reflecting and passing light straight
//! through with the interreflections inside summed.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `eta` | float, or spectrum (unbounded) | 1.5 | index of refraction; a non-constant spectrum terminates the secondary wavelengths |
//! | `displacement` | float texture | none | bump map |
//! | `normalmap` | string | none | tangent-space normal map image |

use std::sync::Arc;

use super::common::{CreateContext, Eta, SurfaceMaps};
use crate::bxdfs::{BxDF, ThinDielectricBxDF};
use crate::image::Image;
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::Result;
use crate::spectrum::SampledWavelengths;

/// A thin dielectric slab.
#[derive(Clone, Debug)]
pub struct ThinDielectricMaterial {
    pub eta: Eta,
    pub maps: SurfaceMaps,
}

impl ThinDielectricMaterial {
    pub fn create(
        params: &ParameterDictionary,
        ctx: &mut CreateContext,
        normal_map: Option<Arc<Image>>,
    ) -> Result<ThinDielectricMaterial> {
        let eta = Eta::create(params, "eta", 1.5, ctx)?;
        let maps = SurfaceMaps::create(params, ctx.textures, normal_map)?;
        Ok(ThinDielectricMaterial { eta, maps })
    }

    pub fn bxdf(&self, lambda: &mut SampledWavelengths) -> BxDF {
        BxDF::ThinDielectric(ThinDielectricBxDF::new(self.eta.sample(lambda)))
    }
}
