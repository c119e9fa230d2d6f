//! `Material "mix"` (pbrt-v4 `MixMaterial`): at each hit, one of two named
//! materials, chosen by a float texture (not a blend of the two).
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `materials` | two strings | required | names of two materials made earlier by `MakeNamedMaterial`; neither may be `interface` |
//! | `amount` | float texture | 0.5 | ≤ 0 always the first, ≥ 1 always the second, else the second with this probability |
//!
//! The choice is deterministic per hit: the second material is used when
//! a hash of the hit point, `wo` and the two materials, mapped to [0, 1),
//! is at most `amount` (pbrt-v4 `ChooseMaterial`; pbrt-v4 hashes the two
//! materials' addresses, we hash their indices).

use std::collections::HashMap;
use std::sync::Arc;

use super::common::CreateContext;
use crate::geometry::SurfaceInteraction;
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result, SceneError};
use crate::textures::{FloatTexture, TextureEvalContext};
use crate::util::hash::hash_float;

/// A per-hit choice between two materials (indices into `Materials::all`).
#[derive(Clone, Debug)]
pub struct MixMaterial {
    pub materials: [u32; 2],
    pub amount: Arc<FloatTexture>,
}

impl MixMaterial {
    /// `named` maps the named materials made so far to their indices;
    /// `is_interface` says whether an index is an `interface` material.
    pub fn create(
        params: &ParameterDictionary,
        ctx: &mut CreateContext,
        named: &HashMap<String, u32>,
        is_interface: impl Fn(u32) -> bool,
        loc: Option<&FileLoc>,
    ) -> Result<MixMaterial> {
        let names = params.get_string_array("materials")?;
        if names.len() != 2 {
            return Err(SceneError::new(
                loc,
                "Must provide two values for \"string materials\" for mix material.",
            ));
        }
        let mut materials = [0u32; 2];
        for (slot, name) in materials.iter_mut().zip(&names) {
            let id = *named
                .get(name)
                .ok_or_else(|| SceneError::new(loc, format!("{}: named material not found.", name)))?;
            if is_interface(id) {
                return Err(SceneError::new(
                    loc,
                    format!(
                        "{}: an \"interface\" material cannot be used as an element of the \"mix\" material.",
                        name
                    ),
                ));
            }
            *slot = id;
        }
        let amount = ctx.textures.float_param(params, "amount", 0.5)?;
        Ok(MixMaterial { materials, amount })
    }

    /// The material used at `si`.
    pub fn choose(&self, si: &SurfaceInteraction) -> u32 {
        let amount = self.amount.evaluate(&TextureEvalContext::from_si(si));
        if amount <= 0.0 {
            return self.materials[0];
        }
        if amount >= 1.0 {
            return self.materials[1];
        }
        let u = hash_float(&(si.p().to_array(), si.wo.to_array(), self.materials[0], self.materials[1]));
        if amount < u {
            self.materials[0]
        } else {
            self.materials[1]
        }
    }
}
