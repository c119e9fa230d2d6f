//! Shading normals from bump and normal maps (book §10.5.3; pbrt-v4
//! `materials.h` `BumpMap`, `NormalMap`, and `SurfaceInteraction::GetBSDF`
//! which applies them).
//!
//! - Bump mapping treats the displacement texture `d(u, v)` as an offset
//!   along the shading normal and differentiates the displaced surface by
//!   forward differences: the step in u is half the pixel footprint
//!   `(|du/dx| + |du/dy|) / 2`, or 0.0005 when there are no differentials
//!   (the same for v).
//! - Normal mapping reads a tangent-space normal from the image at
//!   `(u, 1 - v)` (bilinear, repeating), each channel mapped from [0, 1]
//!   to [-1, 1], expressed in the frame (shading `dpdu`, ·, shading `n`).
//!
//! Either gives new shading `dpdu`/`dpdv`; the shading normal becomes
//! their normalised cross product, turned to the geometric normal's side.

use glam::{Vec2, Vec3};

use super::common::SurfaceMaps;
use crate::geometry::vecmath::gram_schmidt;
use crate::geometry::{Frame, SurfaceInteraction};
use crate::image::{Image, WrapMode};
use crate::textures::TextureEvalContext;

/// The u (or v) step: half the screen-space footprint, 0.0005 without
/// differentials.
fn step(dx: f32, dy: f32) -> f32 {
    let d = 0.5 * (dx.abs() + dy.abs());
    if d == 0.0 {
        0.0005
    } else {
        d
    }
}

/// Shading `(dpdu, dpdv)` of the surface displaced by the texture that
/// `displacement` evaluates (any float texture evaluator).
pub fn bump_map(displacement: impl Fn(&TextureEvalContext) -> f32, si: &SurfaceInteraction) -> (Vec3, Vec3) {
    let ctx = TextureEvalContext::from_si(si);
    let sh = &si.shading;
    let du = step(si.dudx, si.dudy);
    let mut shifted = ctx;
    shifted.p = ctx.p + du * sh.dpdu;
    shifted.uv = ctx.uv + Vec2::new(du, 0.0);
    let u_displace = displacement(&shifted);
    let dv = step(si.dvdx, si.dvdy);
    shifted.p = ctx.p + dv * sh.dpdv;
    shifted.uv = ctx.uv + Vec2::new(0.0, dv);
    let v_displace = displacement(&shifted);
    let displace = displacement(&ctx);
    let dpdu = sh.dpdu + (u_displace - displace) / du * sh.n + displace * sh.dndu;
    let dpdv = sh.dpdv + (v_displace - displace) / dv * sh.n + displace * sh.dndv;
    (dpdu, dpdv)
}

/// Shading `(dpdu, dpdv)` whose cross product is the normal map's normal
/// at this hit; their lengths are those of the current shading ones.
pub fn normal_map(image: &Image, si: &SurfaceInteraction) -> (Vec3, Vec3) {
    let wrap = WrapMode::Repeat.into();
    let uv = [si.uv.x, 1.0 - si.uv.y];
    let c = |i| 2.0 * image.bilerp_channel(uv, i, wrap) - 1.0;
    let ns_local = Vec3::new(c(0), c(1), c(2)).normalize();
    let sh = &si.shading;
    let frame = Frame::from_xz(sh.dpdu.normalize(), sh.n);
    let ns = frame.from_local(ns_local);
    let (ulen, vlen) = (sh.dpdu.length(), sh.dpdv.length());
    let dpdu = gram_schmidt(sh.dpdu, ns).normalize() * ulen;
    let dpdv = ns.cross(dpdu).normalize() * vlen;
    (dpdu, dpdv)
}

/// Applies `maps` to `si.shading` (nothing when there are none, or when the
/// new tangents are degenerate).
pub fn apply_surface_maps(maps: &SurfaceMaps, si: &mut SurfaceInteraction) {
    let (dpdu, dpdv) = if let Some(img) = &maps.normal_map {
        normal_map(img, si)
    } else if let Some(d) = &maps.displacement {
        bump_map(|ctx| d.evaluate(ctx), si)
    } else {
        return;
    };
    let ns = dpdu.cross(dpdv).normalize();
    if !ns.is_finite() {
        return;
    }
    let (dndu, dndv) = (si.shading.dndu, si.shading.dndv);
    si.set_shading_geometry(ns, dpdu, dpdv, dndu, dndv, false);
}
