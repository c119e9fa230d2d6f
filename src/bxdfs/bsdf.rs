//! The BSDF at a surface point (book §9.1.2; pbrt-v4 `bsdf.h`): a [`BxDF`]
//! with the shading frame (x along the shading `dpdu`, z the shading
//! normal), taking and returning render-space directions.
//!
//! Degenerate cases are answered as pbrt-v4 does: a `wo` in the tangent
//! plane gives zero `f`, zero pdf and no sample; a sample whose value is
//! zero, whose pdf is zero or whose `wi` lies in the tangent plane is
//! dropped; sampling flags that exclude every component give no sample.

use glam::{Vec2, Vec3};

use super::{BSDFSample, BxDF, BxDFFlags, BxDFReflTransFlags, DiffuseBxDF, TransportMode};
use crate::geometry::Frame;
use crate::spectrum::SampledSpectrum;

/// A BxDF placed in render space by its shading frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BSDF {
    pub bxdf: BxDF,
    pub frame: Frame,
}

impl BSDF {
    /// The BSDF with shading normal `ns` (unit) and shading `dpdus`
    /// (perpendicular to `ns`; normalised here). A zero or non-finite
    /// `dpdus` gets an arbitrary tangent around `ns` rather than NaNs.
    pub fn new(ns: Vec3, dpdus: Vec3, bxdf: BxDF) -> BSDF {
        let x = dpdus.normalize_or_zero();
        let frame = if x == Vec3::ZERO {
            Frame::from_z(ns)
        } else {
            Frame::from_xz(x, ns)
        };
        BSDF { bxdf, frame }
    }

    #[inline]
    pub fn flags(&self) -> BxDFFlags {
        self.bxdf.flags()
    }

    #[inline]
    pub fn render_to_local(&self, v: Vec3) -> Vec3 {
        self.frame.to_local(v)
    }

    #[inline]
    pub fn local_to_render(&self, v: Vec3) -> Vec3 {
        self.frame.from_local(v)
    }

    /// The BSDF value for render-space `wo`, `wi`.
    pub fn f(&self, wo_render: Vec3, wi_render: Vec3, mode: TransportMode) -> SampledSpectrum {
        let wi = self.render_to_local(wi_render);
        let wo = self.render_to_local(wo_render);
        if wo.z == 0.0 {
            return SampledSpectrum::splat(0.0);
        }
        self.bxdf.f(wo, wi, mode)
    }

    /// Samples an incident direction (returned in render space).
    pub fn sample_f(
        &self,
        wo_render: Vec3,
        u: f32,
        u2: Vec2,
        mode: TransportMode,
        sample_flags: BxDFReflTransFlags,
    ) -> Option<BSDFSample> {
        let wo = self.render_to_local(wo_render);
        if wo.z == 0.0 || !self.bxdf.flags().allows(sample_flags) {
            return None;
        }
        let mut bs = self.bxdf.sample_f(wo, u, u2, mode, sample_flags)?;
        if !bs.f.is_nonzero() || bs.pdf == 0.0 || bs.wi.z == 0.0 {
            return None;
        }
        bs.wi = self.local_to_render(bs.wi);
        Some(bs)
    }

    /// The density of sampling render-space `wi` for `wo`.
    pub fn pdf(&self, wo_render: Vec3, wi_render: Vec3, mode: TransportMode, sample_flags: BxDFReflTransFlags) -> f32 {
        let wo = self.render_to_local(wo_render);
        let wi = self.render_to_local(wi_render);
        if wo.z == 0.0 {
            return 0.0;
        }
        self.bxdf.pdf(wo, wi, mode, sample_flags)
    }

    /// See [`BxDF::regularize`].
    pub fn regularize(&mut self) {
        self.bxdf.regularize();
    }

    /// ρ_hd for render-space `wo` (see [`BxDF::rho_hd`]).
    pub fn rho_hd(&self, wo_render: Vec3, uc: &[f32], u2: &[Vec2]) -> SampledSpectrum {
        self.bxdf.rho_hd(self.render_to_local(wo_render), uc, u2)
    }

    /// ρ_hh (see [`BxDF::rho_hh`]).
    pub fn rho_hh(&self, u1: &[Vec2], uc: &[f32], u2: &[Vec2]) -> SampledSpectrum {
        self.bxdf.rho_hh(u1, uc, u2)
    }

    /// pbrt-v4's `--force-diffuse`: a Lambertian BSDF in the same frame
    /// whose reflectance is this BSDF's ρ_hd(wo) estimated from the one
    /// sample (`uc`, `u`).
    pub fn to_diffuse(&self, wo_render: Vec3, uc: f32, u: Vec2) -> BSDF {
        let r = self.rho_hd(wo_render, &[uc], &[u]);
        BSDF {
            bxdf: BxDF::Diffuse(DiffuseBxDF::new(r)),
            frame: self.frame,
        }
    }
}
