//! BxDFs: how light scatters at a surface point, in the local shading frame
//! where the normal is +z (book chapter 9; pbrt-v4 `base/bxdf.h`,
//! `bxdfs.{h,cpp}`, `bsdf.h`, `util/scattering.h`).
//!
//! - [`BxDFFlags`], [`BxDFReflTransFlags`], [`TransportMode`],
//!   [`BSDFSample`]: the vocabulary every BxDF shares.
//! - [`BxDF`]: the enum over the concrete BxDFs (`match` dispatch; later
//!   issues add the coated/layered, hair and measured ones as further
//!   variants, each holding its components by value so that the enum stays
//!   `Copy` and [`BSDF`] wraps them unchanged).
//! - [`BSDF`] (`bsdf.rs`): a BxDF with its shading frame, taking
//!   render-space directions.
//! - `microfacet.rs` (Trowbridge–Reitz), `fresnel.rs`, `scattering.rs`
//!   (local trigonometry, reflection and refraction).

pub mod bsdf;
pub mod conductor;
pub mod dielectric;
pub mod diffuse;
pub mod fresnel;
pub mod microfacet;
pub mod scattering;

use std::fmt;
use std::ops::{BitAnd, BitOr, BitOrAssign, Not};

use glam::{Vec2, Vec3};

pub use bsdf::BSDF;
pub use conductor::ConductorBxDF;
pub use dielectric::{DielectricBxDF, ThinDielectricBxDF};
pub use diffuse::{DiffuseBxDF, DiffuseTransmissionBxDF};
pub use microfacet::TrowbridgeReitzDistribution;

use crate::spectrum::SampledSpectrum;
use crate::util::sampling::{sample_uniform_hemisphere, uniform_hemisphere_pdf};
use scattering::abs_cos_theta;

/// Which quantity a path carries: radiance from lights (camera paths) or
/// importance from the camera (light paths). BTDFs that change the
/// index of refraction are not symmetric between the two.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum TransportMode {
    Radiance,
    Importance,
}

impl Not for TransportMode {
    type Output = TransportMode;
    fn not(self) -> TransportMode {
        match self {
            TransportMode::Radiance => TransportMode::Importance,
            TransportMode::Importance => TransportMode::Radiance,
        }
    }
}

/// What kinds of scattering a BxDF (or one sample of it) has: reflection
/// and/or transmission, each diffuse, glossy or specular (pbrt-v4
/// `BxDFFlags`, the same bit values).
#[derive(Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct BxDFFlags(pub u8);

impl BxDFFlags {
    pub const UNSET: BxDFFlags = BxDFFlags(0);
    pub const REFLECTION: BxDFFlags = BxDFFlags(1);
    pub const TRANSMISSION: BxDFFlags = BxDFFlags(2);
    pub const DIFFUSE: BxDFFlags = BxDFFlags(4);
    pub const GLOSSY: BxDFFlags = BxDFFlags(8);
    pub const SPECULAR: BxDFFlags = BxDFFlags(16);
    pub const DIFFUSE_REFLECTION: BxDFFlags = BxDFFlags(4 | 1);
    pub const DIFFUSE_TRANSMISSION: BxDFFlags = BxDFFlags(4 | 2);
    pub const GLOSSY_REFLECTION: BxDFFlags = BxDFFlags(8 | 1);
    pub const GLOSSY_TRANSMISSION: BxDFFlags = BxDFFlags(8 | 2);
    pub const SPECULAR_REFLECTION: BxDFFlags = BxDFFlags(16 | 1);
    pub const SPECULAR_TRANSMISSION: BxDFFlags = BxDFFlags(16 | 2);
    pub const ALL: BxDFFlags = BxDFFlags(31);

    /// No flag set (a BxDF that scatters nothing).
    pub fn is_unset(self) -> bool {
        self.0 == 0
    }
    /// Whether any of `other`'s bits is set.
    pub fn intersects(self, other: BxDFFlags) -> bool {
        self.0 & other.0 != 0
    }
    pub fn is_reflective(self) -> bool {
        self.intersects(BxDFFlags::REFLECTION)
    }
    pub fn is_transmissive(self) -> bool {
        self.intersects(BxDFFlags::TRANSMISSION)
    }
    pub fn is_diffuse(self) -> bool {
        self.intersects(BxDFFlags::DIFFUSE)
    }
    pub fn is_glossy(self) -> bool {
        self.intersects(BxDFFlags::GLOSSY)
    }
    pub fn is_specular(self) -> bool {
        self.intersects(BxDFFlags::SPECULAR)
    }
    /// Diffuse or glossy: something light sampling can help with.
    pub fn is_non_specular(self) -> bool {
        self.intersects(BxDFFlags(BxDFFlags::DIFFUSE.0 | BxDFFlags::GLOSSY.0))
    }
    /// Whether these flags have reflection or transmission of a kind that
    /// `sample_flags` allows (pbrt-v4's `flags & sampleFlags`).
    pub fn allows(self, sample_flags: BxDFReflTransFlags) -> bool {
        self.0 & sample_flags.0 != 0
    }
}

impl BitOr for BxDFFlags {
    type Output = BxDFFlags;
    fn bitor(self, o: BxDFFlags) -> BxDFFlags {
        BxDFFlags(self.0 | o.0)
    }
}

impl BitOrAssign for BxDFFlags {
    fn bitor_assign(&mut self, o: BxDFFlags) {
        self.0 |= o.0;
    }
}

impl BitAnd for BxDFFlags {
    type Output = BxDFFlags;
    fn bitand(self, o: BxDFFlags) -> BxDFFlags {
        BxDFFlags(self.0 & o.0)
    }
}

impl fmt::Debug for BxDFFlags {
    /// pbrt-v4's `ToString(BxDFFlags)`: `Unset`, or the names with commas.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_unset() {
            return write!(f, "Unset");
        }
        let names = [
            (BxDFFlags::REFLECTION, "Reflection"),
            (BxDFFlags::TRANSMISSION, "Transmission"),
            (BxDFFlags::DIFFUSE, "Diffuse"),
            (BxDFFlags::GLOSSY, "Glossy"),
            (BxDFFlags::SPECULAR, "Specular"),
        ];
        for (flag, name) in names {
            if self.intersects(flag) {
                write!(f, "{},", name)?;
            }
        }
        Ok(())
    }
}

/// Which hemispheres a sampling call may choose from (pbrt-v4
/// `BxDFReflTransFlags`; the bits equal [`BxDFFlags::REFLECTION`] and
/// [`BxDFFlags::TRANSMISSION`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct BxDFReflTransFlags(pub u8);

impl BxDFReflTransFlags {
    pub const UNSET: BxDFReflTransFlags = BxDFReflTransFlags(0);
    pub const REFLECTION: BxDFReflTransFlags = BxDFReflTransFlags(1);
    pub const TRANSMISSION: BxDFReflTransFlags = BxDFReflTransFlags(2);
    pub const ALL: BxDFReflTransFlags = BxDFReflTransFlags(3);

    pub fn has_reflection(self) -> bool {
        self.0 & 1 != 0
    }
    pub fn has_transmission(self) -> bool {
        self.0 & 2 != 0
    }
}

impl BitOr for BxDFReflTransFlags {
    type Output = BxDFReflTransFlags;
    fn bitor(self, o: BxDFReflTransFlags) -> BxDFReflTransFlags {
        BxDFReflTransFlags(self.0 | o.0)
    }
}

/// One sampled scattering direction (pbrt-v4 `BSDFSample`): the BxDF value
/// `f`, the direction `wi`, its density `pdf` (a discrete probability for
/// specular samples), what kind of scattering it was, the relative index
/// of refraction along the path for transmission (1 otherwise), and
/// whether `pdf` is only proportional to the true density (stochastic
/// layered BxDFs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BSDFSample {
    pub f: SampledSpectrum,
    pub wi: Vec3,
    pub pdf: f32,
    pub flags: BxDFFlags,
    pub eta: f32,
    pub pdf_is_proportional: bool,
}

impl BSDFSample {
    /// A sample with `eta` 1 and an exact pdf.
    pub fn new(f: SampledSpectrum, wi: Vec3, pdf: f32, flags: BxDFFlags) -> BSDFSample {
        BSDFSample {
            f,
            wi,
            pdf,
            flags,
            eta: 1.0,
            pdf_is_proportional: false,
        }
    }

    /// The same sample with relative index `eta`.
    pub fn with_eta(mut self, eta: f32) -> BSDFSample {
        self.eta = eta;
        self
    }

    pub fn is_reflection(&self) -> bool {
        self.flags.is_reflective()
    }
    pub fn is_transmission(&self) -> bool {
        self.flags.is_transmissive()
    }
    pub fn is_diffuse(&self) -> bool {
        self.flags.is_diffuse()
    }
    pub fn is_glossy(&self) -> bool {
        self.flags.is_glossy()
    }
    pub fn is_specular(&self) -> bool {
        self.flags.is_specular()
    }
}

/// A BxDF in the local shading frame (pbrt-v4 `BxDF`, the types of this
/// issue; coated/layered, hair and measured BxDFs are later variants).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BxDF {
    Diffuse(DiffuseBxDF),
    DiffuseTransmission(DiffuseTransmissionBxDF),
    Conductor(ConductorBxDF),
    Dielectric(DielectricBxDF),
    ThinDielectric(ThinDielectricBxDF),
}

/// Forwards a call to the concrete BxDF of every variant.
macro_rules! dispatch {
    ($self:expr, $b:ident => $call:expr) => {
        match $self {
            BxDF::Diffuse($b) => $call,
            BxDF::DiffuseTransmission($b) => $call,
            BxDF::Conductor($b) => $call,
            BxDF::Dielectric($b) => $call,
            BxDF::ThinDielectric($b) => $call,
        }
    };
}

impl BxDF {
    /// The kinds of scattering this BxDF has.
    #[inline]
    pub fn flags(&self) -> BxDFFlags {
        dispatch!(self, b => b.flags())
    }

    /// The BxDF value for the pair (zero for specular components).
    #[inline]
    pub fn f(&self, wo: Vec3, wi: Vec3, mode: TransportMode) -> SampledSpectrum {
        dispatch!(self, b => b.f(wo, wi, mode))
    }

    /// Samples an incident direction for `wo` with the 1D sample `uc`
    /// (choosing a component) and the 2D sample `u`.
    #[inline]
    pub fn sample_f(
        &self,
        wo: Vec3,
        uc: f32,
        u: Vec2,
        mode: TransportMode,
        sample_flags: BxDFReflTransFlags,
    ) -> Option<BSDFSample> {
        dispatch!(self, b => b.sample_f(wo, uc, u, mode, sample_flags))
    }

    /// The density with which [`sample_f`](Self::sample_f) returns `wi`
    /// (zero for specular components).
    #[inline]
    pub fn pdf(&self, wo: Vec3, wi: Vec3, mode: TransportMode, sample_flags: BxDFReflTransFlags) -> f32 {
        dispatch!(self, b => b.pdf(wo, wi, mode, sample_flags))
    }

    /// Roughens near-specular microfacet distributions (path
    /// regularisation); a no-op for the others (and, as in pbrt-v4, for
    /// the thin dielectric).
    pub fn regularize(&mut self) {
        match self {
            BxDF::Conductor(b) => b.regularize(),
            BxDF::Dielectric(b) => b.regularize(),
            BxDF::Diffuse(_) | BxDF::DiffuseTransmission(_) | BxDF::ThinDielectric(_) => {}
        }
    }

    /// Monte Carlo estimate of the hemispherical-directional reflectance
    /// ρ_hd(wo), one sample per entry of `uc`/`u2` (book §4.3.2; pbrt-v4
    /// `BxDF::rho`).
    pub fn rho_hd(&self, wo: Vec3, uc: &[f32], u2: &[Vec2]) -> SampledSpectrum {
        let mut r = SampledSpectrum::splat(0.0);
        if wo.z == 0.0 || uc.is_empty() {
            return r;
        }
        for (&c, &u) in uc.iter().zip(u2) {
            if let Some(bs) = self.sample_f(wo, c, u, TransportMode::Radiance, BxDFReflTransFlags::ALL) {
                if bs.pdf > 0.0 {
                    r += bs.f * (abs_cos_theta(bs.wi) / bs.pdf);
                }
            }
        }
        r / uc.len() as f32
    }

    /// Monte Carlo estimate of the hemispherical-hemispherical reflectance
    /// ρ_hh, `wo` uniform over the upper hemisphere from `u1`.
    pub fn rho_hh(&self, u1: &[Vec2], uc: &[f32], u2: &[Vec2]) -> SampledSpectrum {
        let mut r = SampledSpectrum::splat(0.0);
        if uc.is_empty() {
            return r;
        }
        for ((&uo, &c), &u) in u1.iter().zip(uc).zip(u2) {
            let wo = sample_uniform_hemisphere(uo);
            if wo.z == 0.0 {
                continue;
            }
            let pdfo = uniform_hemisphere_pdf();
            if let Some(bs) = self.sample_f(wo, c, u, TransportMode::Radiance, BxDFReflTransFlags::ALL) {
                if bs.pdf > 0.0 {
                    r += bs.f * (abs_cos_theta(bs.wi) * abs_cos_theta(wo) / (pdfo * bs.pdf));
                }
            }
        }
        r / (std::f32::consts::PI * uc.len() as f32)
    }
}

impl From<DiffuseBxDF> for BxDF {
    fn from(b: DiffuseBxDF) -> BxDF {
        BxDF::Diffuse(b)
    }
}
impl From<DiffuseTransmissionBxDF> for BxDF {
    fn from(b: DiffuseTransmissionBxDF) -> BxDF {
        BxDF::DiffuseTransmission(b)
    }
}
impl From<ConductorBxDF> for BxDF {
    fn from(b: ConductorBxDF) -> BxDF {
        BxDF::Conductor(b)
    }
}
impl From<DielectricBxDF> for BxDF {
    fn from(b: DielectricBxDF) -> BxDF {
        BxDF::Dielectric(b)
    }
}
impl From<ThinDielectricBxDF> for BxDF {
    fn from(b: ThinDielectricBxDF) -> BxDF {
        BxDF::ThinDielectric(b)
    }
}
