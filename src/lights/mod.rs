//! Light sources (book chapter 12; pbrt-v4 `base/light.h`, `lights.h`,
//! `lights.cpp`): the [`Light`] enum over point, spot, goniometric,
//! projection, distant, uniform and image infinite, portal infinite and
//! diffuse area lights, dispatched by `match`, and their creation from
//! `LightSource` / `AreaLightSource` directives ([`create_light`],
//! [`create_area_light`] in `create.rs`).
//!
//! Every light answers, in rendering space:
//! - `sample_li`: an incident direction at a reference point with the
//!   radiance arriving along it and its density per unit solid angle (1
//!   for delta lights); `pdf_li` the density of a given direction;
//! - `l` (area lights: emitted radiance at a surface point) and `le`
//!   (infinite lights: radiance arriving along an escaping ray);
//! - `phi` (emitted power), `bounds` (for the BVH light sampler; `None`
//!   for infinite and distant lights), `preprocess` (the scene's bounding
//!   sphere, which distant and infinite lights need);
//! - `sample_le` / `pdf_le` / `pdf_le_area`: rays leaving the light, for
//!   integrators that trace from lights.
//!
//! Call `preprocess` with the scene bounds before `phi`, `sample_li` or
//! `sample_le` of a distant or infinite light, and before building a light
//! sampler (the power sampler uses `phi`).
//!
//! # Deviations from pbrt-v4
//! - A goniometric light without `filename` emits uniformly (an image of
//!   one pixel of value 1); pbrt-v4 warns and then aborts on a check.
//! - A negative `conedeltaangle` is an error (pbrt-v4 aborts on a check).
//! - `from` equal to `to` is an error for spot and distant lights (pbrt-v4
//!   makes a NaN transform).
//! - A `power` or `illuminance` whose normaliser is zero (a black image, a
//!   shape of zero area) leaves the scale as it is (pbrt-v4 divides by 0).
//! - A `portal` with neither `L` nor `filename` uses the colour space's
//!   illuminant as `L` (pbrt-v4 reads past an empty array).
//! - The `illuminance` normalisation of an image infinite light sums the
//!   image's R, G and B channels (pbrt-v4 its first three, whatever they
//!   are). As in pbrt-v4, that sum uses 2π/N per pixel where the
//!   equal-area solid angle is 4π/N, so the upper-hemisphere illuminance
//!   of such a light is twice the requested value (uniform and distant
//!   lights give the requested value).
//! - The portal light's `pdf_li` is 0 for directions that miss the portal
//!   (pbrt-v4 returns the window's density there; `le` is 0 for them).
//! - Directions given to the goniometric and projection lights are
//!   normalised before lookup (pbrt-v4 assumes a transform without scale).

pub mod bounds;
pub mod common;
mod create;
pub mod diffuse;
pub mod distant;
pub mod goniometric;
pub mod infinite;
pub mod point;
pub mod portal;
pub mod projection;
pub mod spot;

use glam::{Vec2, Vec3};

use crate::geometry::{Bounds3f, Interaction, Point3fi, Ray, SurfaceInteraction};
use crate::spectrum::{SampledSpectrum, SampledWavelengths};

pub use bounds::LightBounds;
pub use create::{create_area_light, create_light};
pub use diffuse::DiffuseAreaLight;
pub use distant::DistantLight;
pub use goniometric::GoniometricLight;
pub use infinite::{ImageInfiniteLight, UniformInfiniteLight};
pub use point::PointLight;
pub use portal::PortalImageInfiniteLight;
pub use projection::ProjectionLight;
pub use spot::SpotLight;

/// How a light's emission is distributed (pbrt-v4 `LightType`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum LightType {
    /// A single point (point, spot, goniometric, projection lights).
    DeltaPosition,
    /// A single direction (distant light).
    DeltaDirection,
    /// Emitted from a surface.
    Area,
    /// Arriving from infinitely far away along escaping rays.
    Infinite,
}

/// Whether a light of this type is described by a delta distribution
/// (and so cannot be hit by rays or sampled with MIS).
pub fn is_delta_light(t: LightType) -> bool {
    matches!(t, LightType::DeltaPosition | LightType::DeltaDirection)
}

/// The reference point of light sampling (pbrt-v4 `LightSampleContext`):
/// a point with error bounds and its geometric and shading normals (zero
/// for a point in a medium).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LightSampleContext {
    pub pi: Point3fi,
    pub n: Vec3,
    pub ns: Vec3,
}

impl LightSampleContext {
    pub fn new(pi: Point3fi, n: Vec3, ns: Vec3) -> LightSampleContext {
        LightSampleContext { pi, n, ns }
    }

    /// At a surface hit (geometric and shading normals).
    pub fn from_si(si: &SurfaceInteraction) -> LightSampleContext {
        LightSampleContext {
            pi: si.pi,
            n: si.n,
            ns: si.shading.n,
        }
    }

    /// At an interaction, without normals (pbrt-v4 uses only the point).
    pub fn from_interaction(intr: &Interaction) -> LightSampleContext {
        LightSampleContext {
            pi: intr.pi,
            ..Default::default()
        }
    }

    /// At an exact point with no normal.
    pub fn at_point(p: Vec3) -> LightSampleContext {
        LightSampleContext {
            pi: Point3fi::exact(p),
            ..Default::default()
        }
    }

    #[inline]
    pub fn p(&self) -> Vec3 {
        self.pi.mid()
    }
}

/// A sampled incident direction (pbrt-v4 `LightLiSample`): the radiance
/// `l` arriving along `wi` (unit, towards the light), the density of `wi`
/// (per unit solid angle; 1 for delta lights) and the point on the light
/// (for the shadow ray).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightLiSample {
    pub l: SampledSpectrum,
    pub wi: Vec3,
    pub pdf: f32,
    pub p_light: Interaction,
}

/// A sampled ray leaving a light (pbrt-v4 `LightLeSample`): its radiance,
/// the ray, the point on an area light's surface, and the densities of
/// the origin (per unit area) and direction (per unit solid angle).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LightLeSample {
    pub l: SampledSpectrum,
    pub ray: Ray,
    pub intr: Option<Interaction>,
    pub pdf_pos: f32,
    pub pdf_dir: f32,
}

impl LightLeSample {
    /// |cos θ| between `w` and the surface normal (1 off surfaces).
    pub fn abs_cos_theta(&self, w: Vec3) -> f32 {
        match &self.intr {
            Some(i) => w.dot(i.n).abs(),
            None => 1.0,
        }
    }
}

/// One of pbrt-v4's light sources.
#[derive(Clone, Debug)]
pub enum Light {
    Point(PointLight),
    Spot(SpotLight),
    Goniometric(GoniometricLight),
    Projection(ProjectionLight),
    Distant(DistantLight),
    UniformInfinite(UniformInfiniteLight),
    ImageInfinite(ImageInfiniteLight),
    PortalInfinite(PortalImageInfiniteLight),
    DiffuseArea(DiffuseAreaLight),
}

macro_rules! dispatch {
    ($self:expr, $l:ident => $body:expr) => {
        match $self {
            Light::Point($l) => $body,
            Light::Spot($l) => $body,
            Light::Goniometric($l) => $body,
            Light::Projection($l) => $body,
            Light::Distant($l) => $body,
            Light::UniformInfinite($l) => $body,
            Light::ImageInfinite($l) => $body,
            Light::PortalInfinite($l) => $body,
            Light::DiffuseArea($l) => $body,
        }
    };
}

impl Light {
    pub fn light_type(&self) -> LightType {
        match self {
            Light::Point(_) | Light::Spot(_) | Light::Goniometric(_) | Light::Projection(_) => {
                LightType::DeltaPosition
            }
            Light::Distant(_) => LightType::DeltaDirection,
            Light::UniformInfinite(_) | Light::ImageInfinite(_) | Light::PortalInfinite(_) => {
                LightType::Infinite
            }
            Light::DiffuseArea(l) => l.light_type(),
        }
    }

    /// An incident direction at `ctx` towards the light, from `u ∈ [0,1)²`.
    /// With `allow_incomplete_pdf` the light may leave out directions that
    /// BSDF sampling covers well (the image light's compensated
    /// distribution; the uniform light then returns nothing).
    #[inline]
    pub fn sample_li(
        &self,
        ctx: &LightSampleContext,
        u: Vec2,
        lambda: &SampledWavelengths,
        allow_incomplete_pdf: bool,
    ) -> Option<LightLiSample> {
        dispatch!(self, l => l.sample_li(ctx, u, lambda, allow_incomplete_pdf))
    }

    /// The solid-angle density with which `sample_li` picks the unit
    /// direction `wi` at `ctx` (0 for delta lights).
    #[inline]
    pub fn pdf_li(&self, ctx: &LightSampleContext, wi: Vec3, allow_incomplete_pdf: bool) -> f32 {
        dispatch!(self, l => l.pdf_li(ctx, wi, allow_incomplete_pdf))
    }

    /// Radiance emitted by an area light at surface point `p` (normal `n`,
    /// surface coordinates `uv`) in direction `w`; zero for other lights.
    #[inline]
    pub fn l(
        &self,
        p: Vec3,
        n: Vec3,
        uv: Vec2,
        w: Vec3,
        lambda: &SampledWavelengths,
    ) -> SampledSpectrum {
        match self {
            Light::DiffuseArea(l) => l.l(p, n, uv, w, lambda),
            _ => SampledSpectrum::splat(0.0),
        }
    }

    /// Radiance an infinite light sends along a ray that escapes the
    /// scene; zero for other lights.
    #[inline]
    pub fn le(&self, ray: &Ray, lambda: &SampledWavelengths) -> SampledSpectrum {
        match self {
            Light::UniformInfinite(l) => l.le(ray, lambda),
            Light::ImageInfinite(l) => l.le(ray, lambda),
            Light::PortalInfinite(l) => l.le(ray, lambda),
            _ => SampledSpectrum::splat(0.0),
        }
    }

    /// Total emitted power.
    pub fn phi(&self, lambda: &SampledWavelengths) -> SampledSpectrum {
        dispatch!(self, l => l.phi(lambda))
    }

    /// Records the scene's bounding sphere (distant and infinite lights).
    pub fn preprocess(&mut self, scene_bounds: &Bounds3f) {
        match self {
            Light::Distant(l) => l.preprocess(scene_bounds),
            Light::UniformInfinite(l) => l.preprocess(scene_bounds),
            Light::ImageInfinite(l) => l.preprocess(scene_bounds),
            Light::PortalInfinite(l) => l.preprocess(scene_bounds),
            _ => {}
        }
    }

    /// Emission bounds for the BVH light sampler; `None` for infinite and
    /// distant lights.
    pub fn bounds(&self) -> Option<LightBounds> {
        match self {
            Light::Point(l) => Some(l.bounds()),
            Light::Spot(l) => Some(l.bounds()),
            Light::Goniometric(l) => Some(l.bounds()),
            Light::Projection(l) => Some(l.bounds()),
            Light::DiffuseArea(l) => Some(l.bounds()),
            Light::Distant(_)
            | Light::UniformInfinite(_)
            | Light::ImageInfinite(_)
            | Light::PortalInfinite(_) => None,
        }
    }

    /// A ray leaving the light from `u1`, `u2 ∈ [0,1)²` at `time`.
    pub fn sample_le(
        &self,
        u1: Vec2,
        u2: Vec2,
        lambda: &SampledWavelengths,
        time: f32,
    ) -> Option<LightLeSample> {
        dispatch!(self, l => l.sample_le(u1, u2, lambda, time))
    }

    /// The densities `(pdf_pos, pdf_dir)` of [`Light::sample_le`] giving
    /// `ray`, for lights that are not area lights (zeros for area lights).
    pub fn pdf_le(&self, ray: &Ray) -> (f32, f32) {
        match self {
            Light::DiffuseArea(_) => (0.0, 0.0),
            Light::Point(l) => l.pdf_le(ray),
            Light::Spot(l) => l.pdf_le(ray),
            Light::Goniometric(l) => l.pdf_le(ray),
            Light::Projection(l) => l.pdf_le(ray),
            Light::Distant(l) => l.pdf_le(ray),
            Light::UniformInfinite(l) => l.pdf_le(ray),
            Light::ImageInfinite(l) => l.pdf_le(ray),
            Light::PortalInfinite(l) => l.pdf_le(ray),
        }
    }

    /// The densities `(pdf_pos, pdf_dir)` of an area light emitting from
    /// `intr` in direction `w` (zeros for other lights).
    pub fn pdf_le_area(&self, intr: &Interaction, w: Vec3) -> (f32, f32) {
        match self {
            Light::DiffuseArea(l) => l.pdf_le_area(intr, w),
            _ => (0.0, 0.0),
        }
    }
}
