//! Lambertian BxDFs (book §9.2; pbrt-v4 `bxdfs.h` `DiffuseBxDF`,
//! `DiffuseTransmissionBxDF`): constant reflection `R/π` in the hemisphere
//! of `wo` and, for the transmitting one, constant transmission `T/π` in
//! the other; both sampled by cosine-weighted hemispheres.

use std::f32::consts::FRAC_1_PI;

use glam::{Vec2, Vec3};

use super::scattering::{abs_cos_theta, same_hemisphere};
use super::{BSDFSample, BxDFFlags, BxDFReflTransFlags, TransportMode};
use crate::spectrum::SampledSpectrum;
use crate::util::sampling::{cosine_hemisphere_pdf, sample_cosine_hemisphere};

/// Lambertian reflection with reflectance `r`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiffuseBxDF {
    pub r: SampledSpectrum,
}

/// A cosine-weighted direction on the side of `wo` (`same_side`) or the
/// other side.
fn cosine_direction(wo: Vec3, u: Vec2, same_side: bool) -> Vec3 {
    let mut wi = sample_cosine_hemisphere(u);
    let flip = if same_side { wo.z < 0.0 } else { wo.z > 0.0 };
    if flip {
        wi.z = -wi.z;
    }
    wi
}

impl DiffuseBxDF {
    pub fn new(r: SampledSpectrum) -> DiffuseBxDF {
        DiffuseBxDF { r }
    }

    pub fn f(&self, wo: Vec3, wi: Vec3, _mode: TransportMode) -> SampledSpectrum {
        if !same_hemisphere(wo, wi) {
            return SampledSpectrum::splat(0.0);
        }
        self.r * FRAC_1_PI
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
        let wi = cosine_direction(wo, u, true);
        let pdf = cosine_hemisphere_pdf(abs_cos_theta(wi));
        Some(BSDFSample::new(self.r * FRAC_1_PI, wi, pdf, BxDFFlags::DIFFUSE_REFLECTION))
    }

    pub fn pdf(&self, wo: Vec3, wi: Vec3, _mode: TransportMode, sample_flags: BxDFReflTransFlags) -> f32 {
        if !sample_flags.has_reflection() || !same_hemisphere(wo, wi) {
            return 0.0;
        }
        cosine_hemisphere_pdf(abs_cos_theta(wi))
    }

    pub fn flags(&self) -> BxDFFlags {
        if self.r.is_nonzero() {
            BxDFFlags::DIFFUSE_REFLECTION
        } else {
            BxDFFlags::UNSET
        }
    }
}

/// Lambertian reflection `r` and transmission `t`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DiffuseTransmissionBxDF {
    pub r: SampledSpectrum,
    pub t: SampledSpectrum,
}

impl DiffuseTransmissionBxDF {
    pub fn new(r: SampledSpectrum, t: SampledSpectrum) -> DiffuseTransmissionBxDF {
        DiffuseTransmissionBxDF { r, t }
    }

    pub fn f(&self, wo: Vec3, wi: Vec3, _mode: TransportMode) -> SampledSpectrum {
        if same_hemisphere(wo, wi) {
            self.r * FRAC_1_PI
        } else {
            self.t * FRAC_1_PI
        }
    }

    /// The probabilities of sampling reflection and transmission: the
    /// largest component of each, zero where `sample_flags` excludes it.
    fn probabilities(&self, sample_flags: BxDFReflTransFlags) -> Option<(f32, f32)> {
        let pr = if sample_flags.has_reflection() { self.r.max_component_value() } else { 0.0 };
        let pt = if sample_flags.has_transmission() { self.t.max_component_value() } else { 0.0 };
        if pr == 0.0 && pt == 0.0 {
            None
        } else {
            Some((pr, pt))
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
        let (pr, pt) = self.probabilities(sample_flags)?;
        let reflect = uc < pr / (pr + pt);
        let wi = cosine_direction(wo, u, reflect);
        let (p, flags) = if reflect {
            (pr, BxDFFlags::DIFFUSE_REFLECTION)
        } else {
            (pt, BxDFFlags::DIFFUSE_TRANSMISSION)
        };
        let pdf = cosine_hemisphere_pdf(abs_cos_theta(wi)) * p / (pr + pt);
        Some(BSDFSample::new(self.f(wo, wi, mode), wi, pdf, flags))
    }

    pub fn pdf(&self, wo: Vec3, wi: Vec3, _mode: TransportMode, sample_flags: BxDFReflTransFlags) -> f32 {
        let Some((pr, pt)) = self.probabilities(sample_flags) else {
            return 0.0;
        };
        let p = if same_hemisphere(wo, wi) { pr } else { pt };
        p / (pr + pt) * cosine_hemisphere_pdf(abs_cos_theta(wi))
    }

    pub fn flags(&self) -> BxDFFlags {
        let mut f = BxDFFlags::UNSET;
        if self.r.is_nonzero() {
            f |= BxDFFlags::DIFFUSE_REFLECTION;
        }
        if self.t.is_nonzero() {
            f |= BxDFFlags::DIFFUSE_TRANSMISSION;
        }
        f
    }
}
