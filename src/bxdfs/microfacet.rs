//! The Trowbridge–Reitz (GGX) microfacet distribution (book §9.6; pbrt-v4
//! `util/scattering.h` `TrowbridgeReitzDistribution`), anisotropic with
//! roughnesses `alpha_x`, `alpha_y`, and sampled by its visible normals
//! (Heitz 2018, "Sampling the GGX Distribution of Visible Normals").
//!
//! All directions are in the local shading frame (normal +z).

use std::f32::consts::PI;

use glam::{Vec2, Vec3};

use super::scattering::{abs_cos_theta, cos2_theta, cos_phi, sin_phi, tan2_theta};
use crate::util::sampling::sample_uniform_disk_polar;

/// Below this largest alpha the surface is treated as perfectly smooth
/// (pbrt-v4 `EffectivelySmooth`).
const SMOOTH_ALPHA: f32 = 1e-3;

/// The anisotropic Trowbridge–Reitz distribution of microfacet normals.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrowbridgeReitzDistribution {
    alpha_x: f32,
    alpha_y: f32,
}

impl TrowbridgeReitzDistribution {
    /// A distribution with these alphas. When it is not effectively smooth,
    /// neither alpha may be below 1e-4 (the slope term of `d` would blow up
    /// along the smooth axis).
    pub fn new(alpha_x: f32, alpha_y: f32) -> TrowbridgeReitzDistribution {
        let mut d = TrowbridgeReitzDistribution { alpha_x, alpha_y };
        if !d.effectively_smooth() {
            d.alpha_x = d.alpha_x.max(1e-4);
            d.alpha_y = d.alpha_y.max(1e-4);
        }
        d
    }

    pub fn alpha_x(&self) -> f32 {
        self.alpha_x
    }

    pub fn alpha_y(&self) -> f32 {
        self.alpha_y
    }

    /// pbrt-v4's roughness-to-alpha remapping: `sqrt(roughness)` (kept so
    /// existing scenes render as in pbrt-v4, see its issue #479).
    pub fn roughness_to_alpha(roughness: f32) -> f32 {
        roughness.sqrt()
    }

    /// True when the surface should be treated as a perfect specular one.
    pub fn effectively_smooth(&self) -> bool {
        self.alpha_x.max(self.alpha_y) < SMOOTH_ALPHA
    }

    /// The density of microfacet normals `wm` (per unit projected area:
    /// `∫ d(wm) cos θm dωm = 1`).
    pub fn d(&self, wm: Vec3) -> f32 {
        let tan2 = tan2_theta(wm);
        if tan2.is_infinite() || tan2.is_nan() {
            return 0.0;
        }
        let cos4 = cos2_theta(wm) * cos2_theta(wm);
        if cos4 < 1e-16 {
            return 0.0;
        }
        let cx = cos_phi(wm) / self.alpha_x;
        let sy = sin_phi(wm) / self.alpha_y;
        let e = tan2 * (cx * cx + sy * sy);
        1.0 / (PI * self.alpha_x * self.alpha_y * cos4 * (1.0 + e) * (1.0 + e))
    }

    /// Smith's auxiliary function Λ(w).
    pub fn lambda(&self, w: Vec3) -> f32 {
        let tan2 = tan2_theta(w);
        if tan2.is_infinite() || tan2.is_nan() {
            return 0.0;
        }
        let ax = cos_phi(w) * self.alpha_x;
        let ay = sin_phi(w) * self.alpha_y;
        let alpha2 = ax * ax + ay * ay;
        ((1.0 + alpha2 * tan2).sqrt() - 1.0) / 2.0
    }

    /// Smith's masking function G1(w).
    pub fn g1(&self, w: Vec3) -> f32 {
        1.0 / (1.0 + self.lambda(w))
    }

    /// Height-correlated masking-shadowing G(wo, wi).
    pub fn g(&self, wo: Vec3, wi: Vec3) -> f32 {
        1.0 / (1.0 + self.lambda(wo) + self.lambda(wi))
    }

    /// The distribution of normals visible from `w` (pbrt-v4's two-argument
    /// `D(w, wm)`): `G1(w) / |cos θ| · D(wm) · |w · wm|`.
    pub fn d_wm(&self, w: Vec3, wm: Vec3) -> f32 {
        self.g1(w) / abs_cos_theta(w) * self.d(wm) * w.dot(wm).abs()
    }

    /// The density with which [`sample_wm`](Self::sample_wm) returns `wm`.
    pub fn pdf(&self, w: Vec3, wm: Vec3) -> f32 {
        self.d_wm(w, wm)
    }

    /// Samples a microfacet normal visible from `w`: stretch `w` to the
    /// hemisphere configuration, sample the projected half-disk uniformly,
    /// and map the point back to the ellipsoid.
    pub fn sample_wm(&self, w: Vec3, u: Vec2) -> Vec3 {
        let mut wh = Vec3::new(self.alpha_x * w.x, self.alpha_y * w.y, w.z).normalize();
        if wh.z < 0.0 {
            wh = -wh;
        }
        let t1 = if wh.z < 0.99999 {
            Vec3::Z.cross(wh).normalize()
        } else {
            Vec3::X
        };
        let t2 = wh.cross(t1);
        let mut p = sample_uniform_disk_polar(u);
        let h = (1.0 - p.x * p.x).sqrt();
        let s = (1.0 + wh.z) / 2.0;
        p.y = (1.0 - s) * h + s * p.y;
        let pz = (1.0 - p.length_squared()).max(0.0).sqrt();
        let nh = p.x * t1 + p.y * t2 + pz * wh;
        Vec3::new(self.alpha_x * nh.x, self.alpha_y * nh.y, nh.z.max(1e-6)).normalize()
    }

    /// Makes a near-specular distribution rougher, for path regularisation:
    /// each alpha below 0.3 is doubled and clamped to [0.1, 0.3].
    pub fn regularize(&mut self) {
        if self.alpha_x < 0.3 {
            self.alpha_x = (2.0 * self.alpha_x).clamp(0.1, 0.3);
        }
        if self.alpha_y < 0.3 {
            self.alpha_y = (2.0 * self.alpha_y).clamp(0.1, 0.3);
        }
    }
}
