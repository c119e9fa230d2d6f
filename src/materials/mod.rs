//! Materials (book chapter 10.5; pbrt-v4 `materials.{h,cpp}`,
//! `BasicScene::CreateMaterials`, `SurfaceInteraction::GetBSDF`): what the
//! scene's `Material` and `MakeNamedMaterial` directives make, and the BSDF
//! each gives at a hit.
//!
//! - [`Material`]: the enum over the material types of this issue
//!   (`match` dispatch; one file per type with its parameter table).
//!   `coateddiffuse`, `coatedconductor`, `hair`, `measured` and
//!   `subsurface` come with later issues and are refused with a
//!   [`SceneError`] at their location until then.
//! - [`create_materials`]: every named material (in file order, so a `mix`
//!   may use those before it) and every anonymous one, with pbrt-v4's
//!   parameters, defaults and errors, and unused parameters reported.
//! - [`Materials::resolve`] follows `mix` materials to the one used at a
//!   hit; [`Materials::bsdf`] applies the bump or normal map to the
//!   shading geometry, evaluates the textures and returns the [`BSDF`].

pub mod bump;
pub mod common;
pub mod conductor;
pub mod dielectric;
pub mod diffuse;
pub mod diffusetransmission;
pub mod mix;
pub mod thindielectric;

use std::collections::HashMap;

use glam::Vec2;

pub use common::{CreateContext, Eta, Roughness, SurfaceMaps};
pub use conductor::{ConductorMaterial, ConductorSpectra};
pub use dielectric::DielectricMaterial;
pub use diffuse::DiffuseMaterial;
pub use diffusetransmission::DiffuseTransmissionMaterial;
pub use mix::MixMaterial;
pub use thindielectric::ThinDielectricMaterial;

use crate::bxdfs::{BxDF, BSDF};
use crate::geometry::SurfaceInteraction;
use crate::scene::description::{MaterialRef, SceneDescription, SceneEntity};
use crate::scene::{Result, SceneError};
use crate::spectrum::SampledWavelengths;
use crate::textures::{NamedTextures, TextureEvalContext};
use crate::util::error::Reporter;
use crate::util::hash::hash;
use crate::util::rng::Rng;

/// A material (pbrt-v4 `Material`; `Interface` is its null material, a
/// boundary between media with no surface).
#[derive(Clone, Debug)]
pub enum Material {
    Diffuse(DiffuseMaterial),
    Conductor(ConductorMaterial),
    Dielectric(DielectricMaterial),
    ThinDielectric(ThinDielectricMaterial),
    DiffuseTransmission(DiffuseTransmissionMaterial),
    Mix(MixMaterial),
    Interface,
}

impl Material {
    /// The bump and normal maps (`None` for `mix` and `interface`, which
    /// have none).
    pub fn surface_maps(&self) -> Option<&SurfaceMaps> {
        match self {
            Material::Diffuse(m) => Some(&m.maps),
            Material::Conductor(m) => Some(&m.maps),
            Material::Dielectric(m) => Some(&m.maps),
            Material::ThinDielectric(m) => Some(&m.maps),
            Material::DiffuseTransmission(m) => Some(&m.maps),
            Material::Mix(_) | Material::Interface => None,
        }
    }

    /// The BxDF at `ctx` (`None` for `mix` and `interface`). A spectral
    /// index of refraction terminates the secondary wavelengths.
    pub fn bxdf(&self, ctx: &TextureEvalContext, lambda: &mut SampledWavelengths) -> Option<BxDF> {
        Some(match self {
            Material::Diffuse(m) => m.bxdf(ctx, lambda),
            Material::Conductor(m) => m.bxdf(ctx, lambda),
            Material::Dielectric(m) => m.bxdf(ctx, lambda),
            Material::ThinDielectric(m) => m.bxdf(lambda),
            Material::DiffuseTransmission(m) => m.bxdf(ctx, lambda),
            Material::Mix(_) | Material::Interface => return None,
        })
    }
}

/// Material types of pbrt-v4 that later issues add, and which work adds
/// each.
const LATER_MATERIALS: &[(&str, &str)] = &[
    ("coateddiffuse", "layered BSDFs"),
    ("coatedconductor", "layered BSDFs"),
    ("hair", "hair BSDF"),
    ("measured", "measured BSDFs"),
    ("subsurface", "subsurface scattering"),
];

/// The scene's materials: `all` holds every one; `named[name]` and
/// `anonymous[i]` (for `desc.materials[i]`) are indices into it.
#[derive(Clone, Debug, Default)]
pub struct Materials {
    pub all: Vec<Material>,
    pub named: HashMap<String, u32>,
    pub anonymous: Vec<u32>,
}

/// Makes every material of `desc` (pbrt-v4 `CreateMaterials`): named ones
/// first, in the order given, then the anonymous ones.
pub fn create_materials(desc: &SceneDescription, textures: &NamedTextures, reporter: &mut Reporter) -> Result<Materials> {
    let mut ctx = CreateContext {
        textures,
        search_dir: desc.search_directory.as_deref(),
        reporter,
        normal_maps: HashMap::new(),
    };
    let mut out = Materials::default();
    for (name, entity) in &desc.named_materials {
        if out.named.contains_key(name) {
            return Err(SceneError::new(
                entity.loc.as_ref(),
                format!("{}: trying to redefine named material.", name),
            ));
        }
        let ty = entity.parameters.get_one_string("type", "")?;
        if ty.is_empty() {
            return Err(SceneError::new(
                entity.loc.as_ref(),
                format!("{}: \"string type\" not provided in named material's parameters.", name),
            ));
        }
        let m = create_material(&ty, entity, &out, &mut ctx)?;
        out.all.push(m);
        out.named.insert(name.clone(), (out.all.len() - 1) as u32);
    }
    for entity in &desc.materials {
        let m = create_material(&entity.name, entity, &out, &mut ctx)?;
        out.all.push(m);
        out.anonymous.push((out.all.len() - 1) as u32);
    }
    Ok(out)
}

/// One material of type `name` (pbrt-v4 `Material::Create`); `so_far`
/// holds the named materials a `mix` may refer to.
fn create_material(name: &str, entity: &SceneEntity, so_far: &Materials, ctx: &mut CreateContext) -> Result<Material> {
    let params = &entity.parameters;
    let loc = entity.loc.as_ref();
    let normal_map = common::load_normal_map(params, ctx)?;
    let material = match name {
        "" | "none" => {
            ctx.reporter.warning(
                loc,
                format!("Material \"{}\" is deprecated; use \"interface\" instead.", name),
            );
            return Ok(Material::Interface);
        }
        "interface" => return Ok(Material::Interface),
        "diffuse" => Material::Diffuse(DiffuseMaterial::create(params, ctx, normal_map)?),
        "conductor" => Material::Conductor(ConductorMaterial::create(params, ctx, normal_map, loc)?),
        "dielectric" => Material::Dielectric(DielectricMaterial::create(params, ctx, normal_map)?),
        "thindielectric" => Material::ThinDielectric(ThinDielectricMaterial::create(params, ctx, normal_map)?),
        "diffusetransmission" => {
            Material::DiffuseTransmission(DiffuseTransmissionMaterial::create(params, ctx, normal_map)?)
        }
        "mix" => Material::Mix(MixMaterial::create(
            params,
            ctx,
            &so_far.named,
            |id| so_far.is_interface(id),
            loc,
        )?),
        _ => {
            if let Some((_, work)) = LATER_MATERIALS.iter().find(|(n, _)| *n == name) {
                return Err(SceneError::new(
                    loc,
                    format!("{}: material type not yet supported (issue: {})", name, work),
                ));
            }
            return Err(SceneError::new(loc, format!("{}: material type unknown.", name)));
        }
    };
    params.report_unused()?;
    Ok(material)
}

/// Most `mix` materials followed for one hit (mixes can only name earlier
/// materials, so chains are finite; this only guards against a
/// hand-built cycle).
const MAX_MIX_DEPTH: usize = 64;

impl Materials {
    /// The material index a shape's [`MaterialRef`] names, or `None` for an
    /// unknown name or index.
    pub fn lookup(&self, r: &MaterialRef) -> Option<u32> {
        match r {
            MaterialRef::Index(i) => self.anonymous.get(*i).copied(),
            MaterialRef::Named(n) => self.named.get(&**n).copied(),
        }
    }

    /// The material used at `si`: `mix` materials followed to the one they
    /// choose there (the same hit and `wo` always choose the same one);
    /// `None` for `interface` (or an index out of range).
    pub fn resolve(&self, id: u32, si: &SurfaceInteraction) -> Option<u32> {
        let mut id = id;
        for _ in 0..MAX_MIX_DEPTH {
            match self.all.get(id as usize)? {
                Material::Mix(m) => id = m.choose(si),
                Material::Interface => return None,
                _ => return Some(id),
            }
        }
        None
    }

    /// Whether material `id` has a `displacement` texture (bump map).
    pub fn has_displacement(&self, id: u32) -> bool {
        self.all
            .get(id as usize)
            .and_then(Material::surface_maps)
            .is_some_and(|m| m.displacement.is_some())
    }

    /// Whether material `id` has a `normalmap`.
    pub fn has_normal_map(&self, id: u32) -> bool {
        self.all
            .get(id as usize)
            .and_then(Material::surface_maps)
            .is_some_and(|m| m.normal_map.is_some())
    }

    /// Whether material `id` is `interface` (no surface).
    pub fn is_interface(&self, id: u32) -> bool {
        matches!(self.all.get(id as usize), Some(Material::Interface))
    }

    /// The BSDF of material `id` (already [resolved](Self::resolve); a
    /// `mix` is resolved here too) at `si`: the bump or normal map is
    /// applied to `si.shading` first, then the textures are evaluated at
    /// `si`. `None` for `interface`.
    ///
    /// `force_diffuse` (`--force-diffuse`) replaces the BSDF by a
    /// Lambertian one of its reflectance ρ_hd(wo), estimated from one
    /// sample as pbrt-v4 does; here the sample comes from a hash of the
    /// hit and `wo` (pbrt-v4 draws it from the pixel sampler: use
    /// [`bsdf_with`](Self::bsdf_with) for that).
    pub fn bsdf(
        &self,
        id: u32,
        si: &mut SurfaceInteraction,
        lambda: &mut SampledWavelengths,
        force_diffuse: bool,
    ) -> Option<BSDF> {
        let sample = force_diffuse.then(|| hashed_rho_sample(si));
        self.bsdf_with(id, si, lambda, sample)
    }

    /// As [`bsdf`](Self::bsdf), with `force_diffuse` given as the sample
    /// `(uc, u)` for the ρ_hd estimate (pbrt-v4's `sampler.Get1D()`,
    /// `sampler.Get2D()`), or `None` for the material's own BSDF.
    pub fn bsdf_with(
        &self,
        id: u32,
        si: &mut SurfaceInteraction,
        lambda: &mut SampledWavelengths,
        force_diffuse: Option<(f32, Vec2)>,
    ) -> Option<BSDF> {
        let id = self.resolve(id, si)?;
        let material = self.all.get(id as usize)?;
        if let Some(maps) = material.surface_maps() {
            bump::apply_surface_maps(maps, si);
        }
        let ctx = TextureEvalContext::from_si(si);
        let bxdf = material.bxdf(&ctx, lambda)?;
        let bsdf = BSDF::new(si.shading.n, si.shading.dpdu, bxdf);
        Some(match force_diffuse {
            Some((uc, u)) => bsdf.to_diffuse(si.wo, uc, u),
            None => bsdf,
        })
    }
}

/// A deterministic sample for the `--force-diffuse` ρ estimate at `si`.
fn hashed_rho_sample(si: &SurfaceInteraction) -> (f32, Vec2) {
    let mut rng = Rng::with_sequence(hash(&(si.p().to_array(), si.wo.to_array())));
    let uc = rng.uniform_f32();
    let u = Vec2::new(rng.uniform_f32(), rng.uniform_f32());
    (uc, u)
}
