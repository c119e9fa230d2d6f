//! Cameras (pbrt-v4 `cameras.{h,cpp}`, `base/camera.h`; book chapter 5 and
//! §10.1.1; spec §3.1): the [`Camera`] enum dispatches by `match` to one
//! type per file.
//!
//! | file | camera |
//! |---|---|
//! | `base.rs` | [`CameraBase`]: transform, shutter, medium, finite-difference ray differentials, the minimum differentials and `approximate_dp_dxy` |
//! | `projective.rs` | the screen window and the screen/raster/camera transforms shared by `perspective` and `orthographic`, and the thin lens |
//! | `perspective.rs`, `orthographic.rs` | the two projective cameras |
//! | `spherical.rs` | `spherical` (equal-area or equirectangular) |
//! | `realistic.rs`, `lensfile.rs`, `aperture.rs` | `realistic`: lens systems read from files, thick-lens focusing, exit pupils, aperture shapes |
//!
//! # Scene parameters
//!
//! Every camera: `float shutteropen` 0, `float shutterclose` 1 (swapped
//! with a warning when close < open). The projective parameters are read
//! by perspective, orthographic and spherical (which ignores their values):
//! `float lensradius` 0, `float focaldistance` 1e6 (spherical 1e30),
//! `float frameaspectratio` xres/yres, `float[4] screenwindow` (default
//! [−frame, frame]×[−1, 1] when frame > 1, else [−1, 1]×[−1/frame,
//! 1/frame]; a count other than 4 is a non-fatal error; ignored with a
//! warning in fullscreen mode).
//!
//! | camera | its own parameters |
//! |---|---|
//! | `perspective` | `float fov` 90 (degrees, across the shorter image axis) |
//! | `orthographic` | none |
//! | `spherical` | `string mapping` "equalarea" or "equirectangular" |
//! | `realistic` | `string lensfile` (required), `float aperturediameter` 1 (mm), `float focusdistance` 10 (m), `string aperture` (circular by default; "gaussian", "square", "pentagon", "star" or an image file) |
//!
//! Rays are generated in camera space and carried to render space by the
//! camera transform at the ray's time (so an animated camera blurs), every
//! ray in the camera's medium.

pub mod aperture;
pub mod base;
pub mod lensfile;
pub mod orthographic;
pub mod perspective;
pub mod projective;
pub mod realistic;
pub mod spherical;

use std::path::Path;

use glam::{Vec2, Vec3};

use crate::geometry::{MediumRef, Ray, RayDifferential};
use crate::image::ImageMetadata;
use crate::scene::description::CameraSceneEntity;
use crate::scene::options::PbrtOptions;
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result, SceneError};
use crate::spectrum::{SampledSpectrum, SampledWavelengths};
use crate::util::error::Reporter;
use crate::util::transform::CameraTransform;

pub use base::{CameraBase, MinimumDifferentials};
pub use orthographic::OrthographicCamera;
pub use perspective::PerspectiveCamera;
pub use projective::ProjectiveTransforms;
pub use realistic::{LensElementInterface, RealisticCamera};
pub use spherical::{SphericalCamera, SphericalMapping};

/// The camera names pbrt-v4 knows.
pub const CAMERA_NAMES: &[&str] = &["perspective", "orthographic", "realistic", "spherical"];

/// Where a camera ray starts: a point on the film in raster coordinates
/// (pixels, y down), a point on the lens in [0,1)², a time sample in [0,1)
/// (mapped into the shutter interval) and the filter weight the film gives
/// the sample (pbrt-v4 `CameraSample`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraSample {
    pub p_film: Vec2,
    pub p_lens: Vec2,
    pub time: f32,
    pub filter_weight: f32,
}

impl Default for CameraSample {
    fn default() -> CameraSample {
        CameraSample {
            p_film: Vec2::ZERO,
            p_lens: Vec2::ZERO,
            time: 0.0,
            filter_weight: 1.0,
        }
    }
}

/// A render-space camera ray and the weight its radiance gets (1 except for
/// the realistic camera, whose weight accounts for the exit pupil and the
/// aperture).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraRay {
    pub ray: Ray,
    pub weight: SampledSpectrum,
}

/// A camera ray with the offset rays of one pixel step in x and y.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraRayDifferential {
    pub ray: RayDifferential,
    pub weight: SampledSpectrum,
}

/// What a camera needs to know about the film (the lead passes the film's
/// values) and the two command-line options that change cameras.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CameraFilm {
    /// The film's full resolution in pixels (before any crop window): the
    /// raster space every camera maps onto.
    pub full_resolution: [i32; 2],
    /// The film diagonal in metres (the film's `diagonal` parameter is in
    /// mm; pbrt-v4's `Film::Diagonal` returns metres). Only the realistic
    /// camera uses it.
    pub diagonal: f32,
    /// `--fullscreen`: `screenwindow` is ignored with a warning.
    pub fullscreen: bool,
    /// `--disable-pixel-jitter`: `approximate_dp_dxy` does not scale the
    /// differentials by the sample count.
    pub disable_pixel_jitter: bool,
}

impl CameraFilm {
    /// A film of this resolution and diagonal (metres), with both options off.
    pub fn new(full_resolution: [i32; 2], diagonal: f32) -> CameraFilm {
        CameraFilm {
            full_resolution,
            diagonal,
            fullscreen: false,
            disable_pixel_jitter: false,
        }
    }

    /// Takes `fullscreen` and `disable_pixel_jitter` from the options.
    pub fn with_options(self, options: &PbrtOptions) -> CameraFilm {
        CameraFilm {
            fullscreen: options.fullscreen,
            disable_pixel_jitter: options.disable_pixel_jitter,
            ..self
        }
    }

    /// The resolution as floats.
    pub(crate) fn resolution_f(&self) -> Vec2 {
        Vec2::new(
            self.full_resolution[0] as f32,
            self.full_resolution[1] as f32,
        )
    }
}

/// An axis-aligned 2D box of floats (pbrt-v4 `Bounds2f`): screen windows
/// and exit pupils. The default is empty (min above max), as pbrt-v4's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds2f {
    pub min: Vec2,
    pub max: Vec2,
}

impl Default for Bounds2f {
    fn default() -> Bounds2f {
        Bounds2f::EMPTY
    }
}

impl Bounds2f {
    pub const EMPTY: Bounds2f = Bounds2f {
        min: Vec2::splat(f32::MAX),
        max: Vec2::splat(f32::MIN),
    };

    pub fn new(min: Vec2, max: Vec2) -> Bounds2f {
        Bounds2f { min, max }
    }

    /// True when min exceeds max on either axis.
    pub fn is_degenerate(&self) -> bool {
        self.min.x > self.max.x || self.min.y > self.max.y
    }

    /// Closed containment test (pbrt-v4 `Inside`).
    pub fn inside(&self, p: Vec2) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }

    pub fn union_point(&self, p: Vec2) -> Bounds2f {
        Bounds2f::new(self.min.min(p), self.max.max(p))
    }

    pub fn union(&self, b: &Bounds2f) -> Bounds2f {
        Bounds2f::new(self.min.min(b.min), self.max.max(b.max))
    }

    pub fn expand(&self, delta: f32) -> Bounds2f {
        Bounds2f::new(self.min - Vec2::splat(delta), self.max + Vec2::splat(delta))
    }

    pub fn diagonal(&self) -> Vec2 {
        self.max - self.min
    }

    pub fn area(&self) -> f32 {
        let d = self.diagonal();
        d.x * d.y
    }

    /// The point at fractions `t` of the way across each axis.
    pub fn lerp(&self, t: Vec2) -> Vec2 {
        self.min + t * (self.max - self.min)
    }
}

/// A camera (pbrt-v4 `Camera`).
#[derive(Clone, Debug)]
pub enum Camera {
    Perspective(PerspectiveCamera),
    Orthographic(OrthographicCamera),
    Spherical(SphericalCamera),
    Realistic(Box<RealisticCamera>),
}

impl Camera {
    /// The parts every camera shares.
    pub fn base(&self) -> &CameraBase {
        match self {
            Camera::Perspective(c) => &c.base,
            Camera::Orthographic(c) => &c.base,
            Camera::Spherical(c) => &c.base,
            Camera::Realistic(c) => &c.base,
        }
    }

    /// A ray for a film sample, or `None` when the sample makes no ray (a
    /// realistic camera's ray blocked by the lens system).
    pub fn generate_ray(
        &self,
        sample: CameraSample,
        lambda: &SampledWavelengths,
    ) -> Option<CameraRay> {
        match self {
            Camera::Perspective(c) => c.generate_ray(sample, lambda),
            Camera::Orthographic(c) => c.generate_ray(sample, lambda),
            Camera::Spherical(c) => c.generate_ray(sample, lambda),
            Camera::Realistic(c) => c.generate_ray(sample, lambda),
        }
    }

    /// A ray with differentials: in closed form for the projective
    /// cameras, by finite differences of [`Camera::generate_ray`] (a
    /// twentieth of a pixel, forward or else backward) for the others.
    pub fn generate_ray_differential(
        &self,
        sample: CameraSample,
        lambda: &SampledWavelengths,
    ) -> Option<CameraRayDifferential> {
        match self {
            Camera::Perspective(c) => c.generate_ray_differential(sample, lambda),
            Camera::Orthographic(c) => c.generate_ray_differential(sample, lambda),
            Camera::Spherical(c) => c.generate_ray_differential(sample, lambda),
            Camera::Realistic(c) => c.generate_ray_differential(sample, lambda),
        }
    }

    /// Estimates of ∂p/∂x and ∂p/∂y at a surface point (render space) from
    /// the minimum differentials found at creation (pbrt-v4
    /// `CameraBase::Approximate_dp_dxy`).
    pub fn approximate_dp_dxy(
        &self,
        p: Vec3,
        n: Vec3,
        time: f32,
        samples_per_pixel: i32,
    ) -> (Vec3, Vec3) {
        self.base()
            .approximate_dp_dxy(p, n, time, samples_per_pixel)
    }

    pub fn camera_transform(&self) -> &CameraTransform {
        &self.base().camera_transform
    }

    /// The time for a sample `u` in [0,1): linear across the shutter interval.
    pub fn sample_time(&self, u: f32) -> f32 {
        self.base().sample_time(u)
    }

    /// Shutter close minus shutter open.
    pub fn exposure_time(&self) -> f32 {
        let b = self.base();
        b.shutter_close - b.shutter_open
    }

    /// Writes camera-from-world (at shutter open) and, for the projective
    /// cameras, NDC-from-world into the image metadata, as pbrt-v4 does.
    pub fn init_metadata(&self, metadata: &mut ImageMetadata) {
        let base = self.base();
        let camera_from_world = base.camera_transform.camera_from_world(base.shutter_open);
        metadata.camera_from_world = Some(*camera_from_world.matrix());
        let projective = match self {
            Camera::Perspective(c) => Some(&c.proj),
            Camera::Orthographic(c) => Some(&c.proj),
            Camera::Spherical(_) | Camera::Realistic(_) => None,
        };
        if let Some(proj) = projective {
            metadata.ndc_from_world = Some(*proj.ndc_from_world(&camera_from_world).matrix());
        }
    }
}

/// The exposure time (shutter close − open) the film's sensor needs, read
/// from the camera's parameters before the camera exists (pbrt-v4
/// `BasicScene::SetOptions`), with its fatal error when the shutter never
/// opens. The scene builder already makes that check at `WorldBegin`, so
/// the swap in [`create`] only matters to descriptions built otherwise.
pub fn exposure_time(entity: &CameraSceneEntity) -> Result<f32> {
    let params = &entity.parameters;
    let t =
        params.get_one_float("shutterclose", 1.0)? - params.get_one_float("shutteropen", 0.0)?;
    if t <= 0.0 {
        return Err(SceneError::new(
            entity.loc.as_ref(),
            "The specified camera shutter times imply that the shutter does not open.  A black \
             image will result.",
        ));
    }
    Ok(t)
}

/// Creates the camera a `Camera` directive describes (pbrt-v4
/// `Camera::Create`): parameters with pbrt-v4's defaults, warnings and
/// errors, then the unused-parameter check. `medium` is the camera's
/// medium, carried by every ray it makes; `search_dir` resolves the lens
/// and aperture files.
pub fn create(
    entity: &CameraSceneEntity,
    film: &CameraFilm,
    medium: MediumRef,
    search_dir: Option<&Path>,
    reporter: &mut Reporter,
) -> Result<Camera> {
    let params = &entity.parameters;
    let loc = entity.loc.as_ref();
    let ct = &entity.camera_transform;
    let camera = match entity.name.as_str() {
        "perspective" => Some(Camera::Perspective(PerspectiveCamera::create(
            params, ct, film, medium, loc, reporter,
        )?)),
        "orthographic" => Some(Camera::Orthographic(OrthographicCamera::create(
            params, ct, film, medium, loc, reporter,
        )?)),
        "realistic" => {
            RealisticCamera::create(params, ct, film, medium, loc, search_dir, reporter)?
                .map(|c| Camera::Realistic(Box::new(c)))
        }
        "spherical" => Some(Camera::Spherical(SphericalCamera::create(
            params, ct, film, medium, loc, reporter,
        )?)),
        name => {
            return Err(SceneError::new(
                loc,
                format!("{name}: camera type unknown."),
            ))
        }
    };
    let Some(camera) = camera else {
        return Err(SceneError::new(
            loc,
            format!("{}: unable to create camera.", entity.name),
        ));
    };
    params.report_unused()?;
    Ok(camera)
}

/// The shared first step of every camera's `create`: shutter times (swapped
/// with pbrt-v4's warning when close < open) and the scale warning.
pub(crate) fn base_from_params(
    params: &ParameterDictionary,
    camera_transform: &CameraTransform,
    film: &CameraFilm,
    medium: MediumRef,
    loc: Option<&FileLoc>,
    reporter: &mut Reporter,
) -> Result<CameraBase> {
    use crate::util::float_fmt::format_float as ff;
    let mut open = params.get_one_float("shutteropen", 0.0)?;
    let mut close = params.get_one_float("shutterclose", 1.0)?;
    if close < open {
        reporter.warning(
            loc,
            format!(
                "Shutter close time {} < shutter open {}.  Swapping them.",
                ff(close),
                ff(open)
            ),
        );
        std::mem::swap(&mut open, &mut close);
    }
    Ok(CameraBase::new(
        *camera_transform,
        open,
        close,
        medium,
        film,
        reporter,
    ))
}
