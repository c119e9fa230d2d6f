//! Texture-space mappings (book §10.2; pbrt-v4 `textures.h` `UVMapping`,
//! `SphericalMapping`, `CylindricalMapping`, `PlanarMapping`,
//! `PointTransformMapping`, and `TextureMapping2D::Create`).
//!
//! Each mapping turns a [`TextureEvalContext`] into texture coordinates and
//! their screen-space derivatives, which the filtering textures use for
//! their footprints.
//!
//! Scene parameters of the 2D mapping (read by every uv-mapped texture):
//!
//! | name | type | default | meaning |
//! |---|---|---|---|
//! | `mapping` | string | `uv` | `uv`, `spherical`, `cylindrical` or `planar` (anything else: an error, and uv) |
//! | `uscale`, `vscale` | float | 1 | uv: scale of u and v |
//! | `udelta`, `vdelta` | float | 0 | uv and planar: offset added to s and t |
//! | `v1`, `v2` | vector3 | (1,0,0), (0,1,0) | planar: the axes s and t are measured along |
//!
//! The spherical, cylindrical and planar mappings and the 3D mapping work in
//! texture space: the inverse of the texture's render-from-object transform.
//!
//! Deviation from pbrt-v4: its `SphericalMapping` returns `s = θ/π`,
//! `t = φ/2π` but the derivatives of `φ/2π` as `ds` and of `θ/π` as `dt`
//! (swapped); here each derivative belongs to its own coordinate, so the
//! filter footprint matches the coordinates looked up.
//!
//! With `--disable-texture-filtering` every derivative is zero (`unfiltered`),
//! which is what pbrt-v4 gets by zeroing the ray differentials.

use std::f32::consts::PI;

use glam::{Vec2, Vec3};

use super::TextureEvalContext;
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result};
use crate::util::error::Reporter;
use crate::util::transform::Transform;

/// 2D texture coordinates with their screen-space derivatives (pbrt-v4
/// `TexCoord2D`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TexCoord2D {
    pub st: Vec2,
    pub dsdx: f32,
    pub dsdy: f32,
    pub dtdx: f32,
    pub dtdy: f32,
}

/// A 3D texture-space point with its screen-space derivatives (pbrt-v4
/// `TexCoord3D`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct TexCoord3D {
    pub p: Vec3,
    pub dpdx: Vec3,
    pub dpdy: Vec3,
}

/// The kinds of 2D mapping.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mapping2DKind {
    /// `(su·u + du, sv·v + dv)`.
    Uv { su: f32, sv: f32, du: f32, dv: f32 },
    /// `(θ/π, φ/2π)` of the texture-space point seen from the origin.
    Spherical { texture_from_render: Transform },
    /// `((π + atan2(y, x))/2π, z)` in texture space.
    Cylindrical { texture_from_render: Transform },
    /// `(ds + p·vs, dt + p·vt)` in texture space.
    Planar { texture_from_render: Transform, vs: Vec3, vt: Vec3, ds: f32, dt: f32 },
}

/// A 2D texture mapping (pbrt-v4 `TextureMapping2D`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureMapping2D {
    pub kind: Mapping2DKind,
    /// Report zero derivatives (`--disable-texture-filtering`).
    pub unfiltered: bool,
}

impl TextureMapping2D {
    /// The uv mapping with the given scales and offsets.
    pub fn uv(su: f32, sv: f32, du: f32, dv: f32) -> TextureMapping2D {
        TextureMapping2D { kind: Mapping2DKind::Uv { su, sv, du, dv }, unfiltered: false }
    }

    /// A mapping of the given kind, filtered.
    pub fn new(kind: Mapping2DKind) -> TextureMapping2D {
        TextureMapping2D { kind, unfiltered: false }
    }

    /// The mapping the texture parameters describe (pbrt-v4
    /// `TextureMapping2D::Create`); an unknown `mapping` is reported as an
    /// error and gives the default uv mapping, as pbrt-v4 does.
    pub fn create(
        params: &ParameterDictionary,
        render_from_texture: &Transform,
        loc: &FileLoc,
        reporter: &mut Reporter,
    ) -> Result<TextureMapping2D> {
        let ty = params.get_one_string("mapping", "uv")?;
        let texture_from_render = render_from_texture.inverse();
        let kind = match ty.as_str() {
            "uv" => Mapping2DKind::Uv {
                su: params.get_one_float("uscale", 1.0)?,
                sv: params.get_one_float("vscale", 1.0)?,
                du: params.get_one_float("udelta", 0.0)?,
                dv: params.get_one_float("vdelta", 0.0)?,
            },
            "spherical" => Mapping2DKind::Spherical { texture_from_render },
            "cylindrical" => Mapping2DKind::Cylindrical { texture_from_render },
            "planar" => Mapping2DKind::Planar {
                texture_from_render,
                vs: Vec3::from_array(params.get_one_vector3("v1", [1.0, 0.0, 0.0])?),
                vt: Vec3::from_array(params.get_one_vector3("v2", [0.0, 1.0, 0.0])?),
                ds: params.get_one_float("udelta", 0.0)?,
                dt: params.get_one_float("vdelta", 0.0)?,
            },
            other => {
                reporter.error(Some(loc), format!("2D texture mapping \"{}\" unknown", other));
                Mapping2DKind::Uv { su: 1.0, sv: 1.0, du: 0.0, dv: 0.0 }
            }
        };
        Ok(TextureMapping2D::new(kind))
    }

    /// The texture coordinates and their derivatives at `ctx`.
    #[inline]
    pub fn map(&self, ctx: &TextureEvalContext) -> TexCoord2D {
        let mut c = self.kind.map(ctx);
        if self.unfiltered {
            c.dsdx = 0.0;
            c.dsdy = 0.0;
            c.dtdx = 0.0;
            c.dtdy = 0.0;
        }
        c
    }
}

impl Mapping2DKind {
    fn map(&self, ctx: &TextureEvalContext) -> TexCoord2D {
        match self {
            Mapping2DKind::Uv { su, sv, du, dv } => TexCoord2D {
                st: Vec2::new(su * ctx.uv.x + du, sv * ctx.uv.y + dv),
                dsdx: su * ctx.dudx,
                dsdy: su * ctx.dudy,
                dtdx: sv * ctx.dvdx,
                dtdy: sv * ctx.dvdy,
            },
            Mapping2DKind::Spherical { texture_from_render } => spherical(texture_from_render, ctx),
            Mapping2DKind::Cylindrical { texture_from_render } => {
                let pt = texture_from_render.apply_point(ctx.p);
                let x2y2 = pt.x * pt.x + pt.y * pt.y;
                let dsdp = Vec3::new(-pt.y, pt.x, 0.0) / (2.0 * PI * x2y2);
                let dtdp = Vec3::Z;
                let (dpdx, dpdy) = render_derivatives(texture_from_render, ctx);
                TexCoord2D {
                    st: Vec2::new((PI + pt.y.atan2(pt.x)) / (2.0 * PI), pt.z),
                    dsdx: dsdp.dot(dpdx),
                    dsdy: dsdp.dot(dpdy),
                    dtdx: dtdp.dot(dpdx),
                    dtdy: dtdp.dot(dpdy),
                }
            }
            Mapping2DKind::Planar { texture_from_render, vs, vt, ds, dt } => {
                let vec = texture_from_render.apply_point(ctx.p);
                let (dpdx, dpdy) = render_derivatives(texture_from_render, ctx);
                TexCoord2D {
                    st: Vec2::new(ds + vec.dot(*vs), dt + vec.dot(*vt)),
                    dsdx: vs.dot(dpdx),
                    dsdy: vs.dot(dpdy),
                    dtdx: vt.dot(dpdx),
                    dtdy: vt.dot(dpdy),
                }
            }
        }
    }
}

/// `dpdx`, `dpdy` of `ctx` in texture space.
#[inline]
fn render_derivatives(texture_from_render: &Transform, ctx: &TextureEvalContext) -> (Vec3, Vec3) {
    (texture_from_render.apply_vector(ctx.dpdx), texture_from_render.apply_vector(ctx.dpdy))
}

/// The spherical mapping: `s = θ/π` (θ from +z), `t = φ/2π` (φ in [0, 2π)),
/// with `∂θ/∂p = (xz/r, yz/r, −r)/|p|²` and `∂φ/∂p = (−y, x, 0)/r²`,
/// `r² = x² + y²`.
fn spherical(texture_from_render: &Transform, ctx: &TextureEvalContext) -> TexCoord2D {
    let pt = texture_from_render.apply_point(ctx.p);
    let x2y2 = pt.x * pt.x + pt.y * pt.y;
    let r = x2y2.sqrt();
    let dphidp = Vec3::new(-pt.y, pt.x, 0.0) / (2.0 * PI * x2y2);
    let dthetadp = Vec3::new(pt.x * pt.z / r, pt.y * pt.z / r, -r) / (PI * (x2y2 + pt.z * pt.z));
    let (dpdx, dpdy) = render_derivatives(texture_from_render, ctx);
    let v = pt.normalize();
    let theta = v.z.clamp(-1.0, 1.0).acos();
    let mut phi = v.y.atan2(v.x);
    if phi < 0.0 {
        phi += 2.0 * PI;
    }
    TexCoord2D {
        st: Vec2::new(theta / PI, phi / (2.0 * PI)),
        dsdx: dthetadp.dot(dpdx),
        dsdy: dthetadp.dot(dpdy),
        dtdx: dphidp.dot(dpdx),
        dtdy: dphidp.dot(dpdy),
    }
}

/// The 3D mapping: the point and its derivatives in texture space (pbrt-v4
/// `PointTransformMapping`, the only `TextureMapping3D`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TextureMapping3D {
    pub texture_from_render: Transform,
    /// Report zero derivatives (`--disable-texture-filtering`).
    pub unfiltered: bool,
}

impl TextureMapping3D {
    /// The mapping for a texture placed by `render_from_texture` (pbrt-v4
    /// `TextureMapping3D::Create`, which reads no parameters).
    pub fn new(render_from_texture: &Transform) -> TextureMapping3D {
        TextureMapping3D { texture_from_render: render_from_texture.inverse(), unfiltered: false }
    }

    /// The texture-space point and derivatives at `ctx`.
    #[inline]
    pub fn map(&self, ctx: &TextureEvalContext) -> TexCoord3D {
        let p = self.texture_from_render.apply_point(ctx.p);
        if self.unfiltered {
            return TexCoord3D { p, dpdx: Vec3::ZERO, dpdy: Vec3::ZERO };
        }
        let (dpdx, dpdy) = render_derivatives(&self.texture_from_render, ctx);
        TexCoord3D { p, dpdx, dpdy }
    }
}
