//! Conductors (book §9.4–9.6; pbrt-v4 `bxdfs.h` `ConductorBxDF`): a perfect
//! mirror with the complex Fresnel reflectance when the Trowbridge–Reitz
//! distribution is effectively smooth, otherwise the Torrance–Sparrow
//! microfacet BRDF `D(wm) F(wo·wm) G(wo, wi) / (4 |cos θo| |cos θi|)`,
//! sampled by visible normals.

use glam::{Vec2, Vec3};

use super::fresnel::fr_complex_spectrum;
use super::microfacet::TrowbridgeReitzDistribution;
use super::scattering::{abs_cos_theta, reflect, same_hemisphere};
use super::{BSDFSample, BxDFFlags, BxDFReflTransFlags, TransportMode};
use crate::geometry::vecmath::face_forward;
use crate::spectrum::SampledSpectrum;

/// A conductor with complex index of refraction `eta + i k` per wavelength.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConductorBxDF {
    pub mf_distrib: TrowbridgeReitzDistribution,
    pub eta: SampledSpectrum,
    pub k: SampledSpectrum,
}

impl ConductorBxDF {
    pub fn new(mf_distrib: TrowbridgeReitzDistribution, eta: SampledSpectrum, k: SampledSpectrum) -> ConductorBxDF {
        ConductorBxDF { mf_distrib, eta, k }
    }

    pub fn flags(&self) -> BxDFFlags {
        if self.mf_distrib.effectively_smooth() {
            BxDFFlags::SPECULAR_REFLECTION
        } else {
            BxDFFlags::GLOSSY_REFLECTION
        }
    }

    /// The microfacet BRDF for a pair on the same side with half vector `wm`.
    fn torrance_sparrow(&self, wo: Vec3, wi: Vec3, wm: Vec3) -> SampledSpectrum {
        let (cos_o, cos_i) = (abs_cos_theta(wo), abs_cos_theta(wi));
        let fresnel = fr_complex_spectrum(wo.dot(wm).abs(), self.eta, self.k);
        fresnel * (self.mf_distrib.d(wm) * self.mf_distrib.g(wo, wi) / (4.0 * cos_i * cos_o))
    }

    pub fn f(&self, wo: Vec3, wi: Vec3, _mode: TransportMode) -> SampledSpectrum {
        let zero = SampledSpectrum::splat(0.0);
        if !same_hemisphere(wo, wi) || self.mf_distrib.effectively_smooth() {
            return zero;
        }
        if abs_cos_theta(wi) == 0.0 || abs_cos_theta(wo) == 0.0 {
            return zero;
        }
        let wm = wi + wo;
        if wm.length_squared() == 0.0 {
            return zero;
        }
        self.torrance_sparrow(wo, wi, wm.normalize())
    }

    pub fn sample_f(
        &self,
        wo: Vec3,
        _uc: f32,
        u: Vec2,
        _mode: TransportMode,
        sample_flags: BxDFReflTransFlags,
    ) -> Option<BSDFSample> {
        if !sample_flags.has_reflection() {
            return None;
        }
        if self.mf_distrib.effectively_smooth() {
            let wi = Vec3::new(-wo.x, -wo.y, wo.z);
            let cos_i = abs_cos_theta(wi);
            let f = fr_complex_spectrum(cos_i, self.eta, self.k) / cos_i;
            return Some(BSDFSample::new(f, wi, 1.0, BxDFFlags::SPECULAR_REFLECTION));
        }
        if wo.z == 0.0 {
            return None;
        }
        let wm = self.mf_distrib.sample_wm(wo, u);
        let wi = reflect(wo, wm);
        if !same_hemisphere(wo, wi) {
            return None;
        }
        let pdf = self.mf_distrib.pdf(wo, wm) / (4.0 * wo.dot(wm).abs());
        if abs_cos_theta(wi) == 0.0 || abs_cos_theta(wo) == 0.0 {
            return None;
        }
        let f = self.torrance_sparrow(wo, wi, wm);
        Some(BSDFSample::new(f, wi, pdf, BxDFFlags::GLOSSY_REFLECTION))
    }

    pub fn pdf(&self, wo: Vec3, wi: Vec3, _mode: TransportMode, sample_flags: BxDFReflTransFlags) -> f32 {
        if !sample_flags.has_reflection() || !same_hemisphere(wo, wi) || self.mf_distrib.effectively_smooth() {
            return 0.0;
        }
        let wm = wo + wi;
        if wm.length_squared() == 0.0 {
            return 0.0;
        }
        let wm = face_forward(wm.normalize(), Vec3::Z);
        self.mf_distrib.pdf(wo, wm) / (4.0 * wo.dot(wm).abs())
    }

    pub fn regularize(&mut self) {
        self.mf_distrib.regularize();
    }
}
