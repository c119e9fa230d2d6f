//! Dielectric interfaces (book §9.5 and §9.7; pbrt-v4 `bxdfs.h`/`.cpp`
//! `DielectricBxDF`, `ThinDielectricBxDF`).
//!
//! `DielectricBxDF` is a smooth interface (specular reflection and
//! refraction weighted by Fresnel) when its microfacet distribution is
//! effectively smooth or `eta` is 1, otherwise the rough Walter et al.
//! (2007) BSDF with the generalised half vector, sampled by visible
//! normals. Transmitted radiance is scaled by `1/eta'²` in
//! [`TransportMode::Radiance`] (the non-symmetric BTDF, book §9.5.2), not
//! for importance.
//!
//! `ThinDielectricBxDF` is a thin slab: specular reflection and straight
//! transmission with the interreflections between its two faces summed.

use glam::{Vec2, Vec3};

use super::fresnel::fr_dielectric;
use super::microfacet::TrowbridgeReitzDistribution;
use super::scattering::{abs_cos_theta, cos_theta, reflect, refract, same_hemisphere};
use super::{BSDFSample, BxDFFlags, BxDFReflTransFlags, TransportMode};
use crate::geometry::vecmath::face_forward;
use crate::spectrum::SampledSpectrum;

/// Probabilities of reflection `r` and transmission `t` under the allowed
/// sampling flags; `None` when both are zero.
fn choice(r: f32, t: f32, sample_flags: BxDFReflTransFlags) -> Option<(f32, f32)> {
    let pr = if sample_flags.has_reflection() { r } else { 0.0 };
    let pt = if sample_flags.has_transmission() { t } else { 0.0 };
    if pr == 0.0 && pt == 0.0 {
        None
    } else {
        Some((pr, pt))
    }
}

/// The `1/eta'²` radiance scaling of transmission.
#[inline]
fn transmission_scale(mode: TransportMode, etap: f32) -> f32 {
    match mode {
        TransportMode::Radiance => 1.0 / (etap * etap),
        TransportMode::Importance => 1.0,
    }
}

/// An interface between two dielectrics with relative index `eta`
/// (inside over outside; the inside is −z).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DielectricBxDF {
    pub eta: f32,
    pub mf_distrib: TrowbridgeReitzDistribution,
}

/// The generalised half vector of a pair, turned to +z, with the relative
/// index along the path and whether it is a reflection; `None` for
/// degenerate pairs and back-facing microfacets.
struct HalfVector {
    wm: Vec3,
    etap: f32,
    reflect: bool,
}

impl DielectricBxDF {
    pub fn new(eta: f32, mf_distrib: TrowbridgeReitzDistribution) -> DielectricBxDF {
        DielectricBxDF { eta, mf_distrib }
    }

    fn is_smooth(&self) -> bool {
        self.eta == 1.0 || self.mf_distrib.effectively_smooth()
    }

    pub fn flags(&self) -> BxDFFlags {
        let mut flags = if self.eta == 1.0 {
            BxDFFlags::TRANSMISSION
        } else {
            BxDFFlags::REFLECTION | BxDFFlags::TRANSMISSION
        };
        flags |= if self.mf_distrib.effectively_smooth() {
            BxDFFlags::SPECULAR
        } else {
            BxDFFlags::GLOSSY
        };
        flags
    }

    fn half_vector(&self, wo: Vec3, wi: Vec3) -> Option<HalfVector> {
        let (cos_o, cos_i) = (cos_theta(wo), cos_theta(wi));
        let reflect = cos_i * cos_o > 0.0;
        let etap = if reflect {
            1.0
        } else if cos_o > 0.0 {
            self.eta
        } else {
            1.0 / self.eta
        };
        let wm = wi * etap + wo;
        if cos_i == 0.0 || cos_o == 0.0 || wm.length_squared() == 0.0 {
            return None;
        }
        let wm = face_forward(wm.normalize(), Vec3::Z);
        if wm.dot(wi) * cos_i < 0.0 || wm.dot(wo) * cos_o < 0.0 {
            return None;
        }
        Some(HalfVector { wm, etap, reflect })
    }

    pub fn f(&self, wo: Vec3, wi: Vec3, mode: TransportMode) -> SampledSpectrum {
        let zero = SampledSpectrum::splat(0.0);
        if self.is_smooth() {
            return zero;
        }
        let Some(h) = self.half_vector(wo, wi) else {
            return zero;
        };
        let (cos_o, cos_i) = (cos_theta(wo), cos_theta(wi));
        let fresnel = fr_dielectric(wo.dot(h.wm), self.eta);
        let dg = self.mf_distrib.d(h.wm) * self.mf_distrib.g(wo, wi);
        let value = if h.reflect {
            dg * fresnel / (4.0 * cos_i * cos_o).abs()
        } else {
            let denom = sqr(wi.dot(h.wm) + wo.dot(h.wm) / h.etap) * cos_i * cos_o;
            dg * (1.0 - fresnel) * (wi.dot(h.wm) * wo.dot(h.wm) / denom).abs()
                * transmission_scale(mode, h.etap)
        };
        SampledSpectrum::splat(value)
    }

    pub fn pdf(&self, wo: Vec3, wi: Vec3, _mode: TransportMode, sample_flags: BxDFReflTransFlags) -> f32 {
        if self.is_smooth() {
            return 0.0;
        }
        let Some(h) = self.half_vector(wo, wi) else {
            return 0.0;
        };
        let r = fr_dielectric(wo.dot(h.wm), self.eta);
        let Some((pr, pt)) = choice(r, 1.0 - r, sample_flags) else {
            return 0.0;
        };
        if h.reflect {
            self.mf_distrib.pdf(wo, h.wm) / (4.0 * wo.dot(h.wm).abs()) * pr / (pr + pt)
        } else {
            let denom = sqr(wi.dot(h.wm) + wo.dot(h.wm) / h.etap);
            let dwm_dwi = wi.dot(h.wm).abs() / denom;
            self.mf_distrib.pdf(wo, h.wm) * dwm_dwi * pt / (pr + pt)
        }
    }

    pub fn sample_f(
        &self,
        wo: Vec3,
        uc: f32,
        u: Vec2,
        mode: TransportMode,
        sample_flags: BxDFReflTransFlags,
    ) -> Option<BSDFSample> {
        if self.is_smooth() {
            self.sample_smooth(wo, uc, mode, sample_flags)
        } else {
            self.sample_rough(wo, uc, u, mode, sample_flags)
        }
    }

    fn sample_smooth(
        &self,
        wo: Vec3,
        uc: f32,
        mode: TransportMode,
        sample_flags: BxDFReflTransFlags,
    ) -> Option<BSDFSample> {
        let r = fr_dielectric(cos_theta(wo), self.eta);
        let t = 1.0 - r;
        let (pr, pt) = choice(r, t, sample_flags)?;
        if uc < pr / (pr + pt) {
            let wi = Vec3::new(-wo.x, -wo.y, wo.z);
            let fr = SampledSpectrum::splat(r / abs_cos_theta(wi));
            Some(BSDFSample::new(fr, wi, pr / (pr + pt), BxDFFlags::SPECULAR_REFLECTION))
        } else {
            let (wi, etap) = refract(wo, Vec3::Z, self.eta)?;
            let ft = SampledSpectrum::splat(t / abs_cos_theta(wi) * transmission_scale(mode, etap));
            Some(BSDFSample::new(ft, wi, pt / (pr + pt), BxDFFlags::SPECULAR_TRANSMISSION).with_eta(etap))
        }
    }

    fn sample_rough(
        &self,
        wo: Vec3,
        uc: f32,
        u: Vec2,
        mode: TransportMode,
        sample_flags: BxDFReflTransFlags,
    ) -> Option<BSDFSample> {
        let wm = self.mf_distrib.sample_wm(wo, u);
        let r = fr_dielectric(wo.dot(wm), self.eta);
        let t = 1.0 - r;
        let (pr, pt) = choice(r, t, sample_flags)?;
        let d = &self.mf_distrib;
        if uc < pr / (pr + pt) {
            let wi = reflect(wo, wm);
            if !same_hemisphere(wo, wi) {
                return None;
            }
            let pdf = d.pdf(wo, wm) / (4.0 * wo.dot(wm).abs()) * pr / (pr + pt);
            let f = d.d(wm) * d.g(wo, wi) * r / (4.0 * cos_theta(wi) * cos_theta(wo));
            Some(BSDFSample::new(SampledSpectrum::splat(f), wi, pdf, BxDFFlags::GLOSSY_REFLECTION))
        } else {
            let (wi, etap) = refract(wo, wm, self.eta)?;
            if same_hemisphere(wo, wi) || wi.z == 0.0 {
                return None;
            }
            let denom = sqr(wi.dot(wm) + wo.dot(wm) / etap);
            let dwm_dwi = wi.dot(wm).abs() / denom;
            let pdf = d.pdf(wo, wm) * dwm_dwi * pt / (pr + pt);
            let ft = t
                * d.d(wm)
                * d.g(wo, wi)
                * (wi.dot(wm) * wo.dot(wm) / (cos_theta(wi) * cos_theta(wo) * denom)).abs()
                * transmission_scale(mode, etap);
            Some(
                BSDFSample::new(SampledSpectrum::splat(ft), wi, pdf, BxDFFlags::GLOSSY_TRANSMISSION)
                    .with_eta(etap),
            )
        }
    }

    pub fn regularize(&mut self) {
        self.mf_distrib.regularize();
    }
}

#[inline]
fn sqr(x: f32) -> f32 {
    x * x
}

/// A thin dielectric slab of relative index `eta`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThinDielectricBxDF {
    pub eta: f32,
}

impl ThinDielectricBxDF {
    pub fn new(eta: f32) -> ThinDielectricBxDF {
        ThinDielectricBxDF { eta }
    }

    pub fn flags(&self) -> BxDFFlags {
        BxDFFlags::REFLECTION | BxDFFlags::TRANSMISSION | BxDFFlags::SPECULAR
    }

    pub fn f(&self, _wo: Vec3, _wi: Vec3, _mode: TransportMode) -> SampledSpectrum {
        SampledSpectrum::splat(0.0)
    }

    pub fn pdf(&self, _wo: Vec3, _wi: Vec3, _mode: TransportMode, _sample_flags: BxDFReflTransFlags) -> f32 {
        0.0
    }

    pub fn sample_f(
        &self,
        wo: Vec3,
        uc: f32,
        _u: Vec2,
        _mode: TransportMode,
        sample_flags: BxDFReflTransFlags,
    ) -> Option<BSDFSample> {
        let mut r = fr_dielectric(abs_cos_theta(wo), self.eta);
        let mut t = 1.0 - r;
        // The geometric series of bounces inside the slab (book §9.5.3).
        if r < 1.0 {
            r += t * t * r / (1.0 - r * r);
            t = 1.0 - r;
        }
        let (pr, pt) = choice(r, t, sample_flags)?;
        if uc < pr / (pr + pt) {
            let wi = Vec3::new(-wo.x, -wo.y, wo.z);
            let fr = SampledSpectrum::splat(r / abs_cos_theta(wi));
            Some(BSDFSample::new(fr, wi, pr / (pr + pt), BxDFFlags::SPECULAR_REFLECTION))
        } else {
            let wi = -wo;
            let ft = SampledSpectrum::splat(t / abs_cos_theta(wi));
            Some(BSDFSample::new(ft, wi, pt / (pr + pt), BxDFFlags::SPECULAR_TRANSMISSION))
        }
    }
}
