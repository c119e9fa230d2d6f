//! `Material "conductor"` (pbrt-v4 `ConductorMaterial`): a smooth or rough
//! metal, given by its complex index of refraction or by a reflectance.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `eta` | spectrum texture (unbounded) | `metal-Cu-eta` | real part of the index of refraction |
//! | `k` | spectrum texture (unbounded) | `metal-Cu-k` | imaginary part (absorption) |
//! | `reflectance` | spectrum texture (albedo) | none | instead of `eta`/`k`: normal-incidence reflectance (`eta` 1, `k = 2√r/√(1−r)`, r clamped to [0, 0.9999]); an error together with `eta` or `k` |
//! | `roughness` | float texture | 0 | both roughnesses |
//! | `uroughness`, `vroughness` | float texture | `roughness` | roughness along u and v |
//! | `remaproughness` | bool | true | roughness → alpha as `sqrt` |
//! | `displacement` | float texture | none | bump map |
//! | `normalmap` | string | none | tangent-space normal map image |

use std::sync::Arc;

use super::common::{CreateContext, Roughness, SurfaceMaps};
use crate::bxdfs::{BxDF, ConductorBxDF};
use crate::image::Image;
use crate::scene::paramdict::{ParameterDictionary, SpectrumType};
use crate::scene::{FileLoc, Result, SceneError};
use crate::spectrum::{SampledSpectrum, SampledWavelengths};
use crate::textures::{SpectrumTexture, TextureEvalContext};

/// How the conductor's optical constants are given.
#[derive(Clone, Debug)]
pub enum ConductorSpectra {
    EtaK { eta: Arc<SpectrumTexture>, k: Arc<SpectrumTexture> },
    Reflectance(Arc<SpectrumTexture>),
}

/// A metal.
#[derive(Clone, Debug)]
pub struct ConductorMaterial {
    pub spectra: ConductorSpectra,
    pub roughness: Roughness,
    pub maps: SurfaceMaps,
}

/// The named spectrum `name` as a constant texture.
fn named_texture(name: &str, loc: Option<&FileLoc>) -> Result<Arc<SpectrumTexture>> {
    crate::spectrum::named::get(name)
        .map(|s| Arc::new(SpectrumTexture::Constant(s.clone())))
        .ok_or_else(|| SceneError::new(loc, format!("{}: named spectrum not found.", name)))
}

impl ConductorMaterial {
    pub fn create(
        params: &ParameterDictionary,
        ctx: &mut CreateContext,
        normal_map: Option<Arc<Image>>,
        loc: Option<&FileLoc>,
    ) -> Result<ConductorMaterial> {
        let mut spectrum = |name: &str, ty| {
            ctx.textures
                .spectrum_param_or_none(params, name, ty, ctx.search_dir, ctx.reporter)
        };
        let eta = spectrum("eta", SpectrumType::Unbounded)?;
        let k = spectrum("k", SpectrumType::Unbounded)?;
        let reflectance = spectrum("reflectance", SpectrumType::Albedo)?;
        let spectra = match (reflectance, eta, k) {
            (Some(_), Some(_), _) | (Some(_), _, Some(_)) => {
                return Err(SceneError::new(
                    loc,
                    "For the conductor material, both \"reflectance\" and \"eta\" and \"k\" can't be provided.",
                ))
            }
            (Some(r), None, None) => ConductorSpectra::Reflectance(r),
            (None, eta, k) => ConductorSpectra::EtaK {
                eta: eta.map_or_else(|| named_texture("metal-Cu-eta", loc), Ok)?,
                k: k.map_or_else(|| named_texture("metal-Cu-k", loc), Ok)?,
            },
        };
        let roughness = Roughness::create(params, ctx.textures)?;
        let maps = SurfaceMaps::create(params, ctx.textures, normal_map)?;
        Ok(ConductorMaterial {
            spectra,
            roughness,
            maps,
        })
    }

    pub fn bxdf(&self, ctx: &TextureEvalContext, lambda: &SampledWavelengths) -> BxDF {
        let distrib = self.roughness.distribution(ctx);
        let (eta, k) = match &self.spectra {
            ConductorSpectra::EtaK { eta, k } => (eta.evaluate(ctx, lambda), k.evaluate(ctx, lambda)),
            ConductorSpectra::Reflectance(r) => {
                // Below 1 so that k stays finite.
                let r = r.evaluate(ctx, lambda).clamp(0.0, 0.9999);
                let one = SampledSpectrum::splat(1.0);
                (one, 2.0 * r.sqrt() / (one - r).clamp_zero().sqrt())
            }
        };
        BxDF::Conductor(ConductorBxDF::new(distrib, eta, k))
    }
}
