//! What the projective cameras share (pbrt-v4 `ProjectiveCamera`, book
//! §5.2): the screen window, the chain camera → screen → NDC → raster, and
//! the thin lens (book §5.2.3); also the reading of the projective
//! parameters, which the spherical camera reads too.
//!
//! Raster space has its origin at the top-left corner of the full image,
//! y down; NDC maps the screen window onto [0,1]² (y down as well).

use glam::{Vec2, Vec3};

use super::{Bounds2f, CameraFilm};
use crate::geometry::Ray;
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result};
use crate::util::error::Reporter;
use crate::util::sampling::sample_uniform_disk_concentric;
use crate::util::transform::Transform;

/// The projective parameters as read from the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProjectiveParams {
    pub lens_radius: f32,
    pub focal_distance: f32,
    pub screen_window: Bounds2f,
}

/// The default screen window for a frame aspect ratio: the shorter axis
/// spans [−1, 1].
pub fn default_screen_window(frame: f32) -> Bounds2f {
    if frame > 1.0 {
        Bounds2f::new(Vec2::new(-frame, -1.0), Vec2::new(frame, 1.0))
    } else {
        Bounds2f::new(Vec2::new(-1.0, -1.0 / frame), Vec2::new(1.0, 1.0 / frame))
    }
}

/// Reads `lensradius`, `focaldistance` (default `default_focal`),
/// `frameaspectratio` and `screenwindow` with pbrt-v4's defaults and
/// messages (a `screenwindow` without four values is a non-fatal error;
/// in fullscreen mode it is ignored with a warning).
pub fn read_projective_params(
    params: &ParameterDictionary,
    film: &CameraFilm,
    default_focal: f32,
    loc: Option<&FileLoc>,
    reporter: &mut Reporter,
) -> Result<ProjectiveParams> {
    let lens_radius = params.get_one_float("lensradius", 0.0)?;
    let focal_distance = params.get_one_float("focaldistance", default_focal)?;
    let res = film.resolution_f();
    let frame = params.get_one_float("frameaspectratio", res.x / res.y)?;
    let mut screen_window = default_screen_window(frame);
    let sw = params.get_float_array("screenwindow")?;
    if !sw.is_empty() {
        if film.fullscreen {
            reporter.warning(None, "\"screenwindow\" is ignored in fullscreen mode");
        } else if sw.len() == 4 {
            screen_window = Bounds2f::new(Vec2::new(sw[0], sw[2]), Vec2::new(sw[1], sw[3]));
        } else {
            reporter.error(loc, "\"screenwindow\" should have four values");
        }
    }
    Ok(ProjectiveParams {
        lens_radius,
        focal_distance,
        screen_window,
    })
}

/// The transforms of a projective camera and its thin lens.
#[derive(Clone, Copy, Debug)]
pub struct ProjectiveTransforms {
    pub screen_from_camera: Transform,
    pub camera_from_raster: Transform,
    pub raster_from_screen: Transform,
    pub screen_from_raster: Transform,
    pub lens_radius: f32,
    pub focal_distance: f32,
}

impl ProjectiveTransforms {
    /// The raster chain for a film of `full_resolution` looking through
    /// `screen_window` (book §5.2).
    pub fn new(
        screen_from_camera: Transform,
        screen_window: Bounds2f,
        lens_radius: f32,
        focal_distance: f32,
        full_resolution: [i32; 2],
    ) -> ProjectiveTransforms {
        let w = screen_window;
        let ndc_from_screen =
            Transform::scale(1.0 / (w.max.x - w.min.x), 1.0 / (w.max.y - w.min.y), 1.0)
                * Transform::translate(Vec3::new(-w.min.x, -w.max.y, 0.0));
        let raster_from_ndc =
            Transform::scale(full_resolution[0] as f32, -(full_resolution[1] as f32), 1.0);
        let raster_from_screen = raster_from_ndc * ndc_from_screen;
        let screen_from_raster = raster_from_screen.inverse();
        let camera_from_raster = screen_from_camera.inverse() * screen_from_raster;
        ProjectiveTransforms {
            screen_from_camera,
            camera_from_raster,
            raster_from_screen,
            screen_from_raster,
            lens_radius,
            focal_distance,
        }
    }

    /// The camera-space point on the near plane for a raster point.
    #[inline]
    pub fn camera_point(&self, p_film: Vec2) -> Vec3 {
        self.camera_from_raster
            .apply_point(Vec3::new(p_film.x, p_film.y, 0.0))
    }

    /// The lens point for a sample in [0,1)²: a disk of `lens_radius` at z = 0.
    #[inline]
    pub fn lens_point(&self, u: Vec2) -> Vec3 {
        let p = self.lens_radius * sample_uniform_disk_concentric(u);
        Vec3::new(p.x, p.y, 0.0)
    }

    /// Bends a pinhole ray through the thin lens: from a point on the lens
    /// towards where the pinhole ray meets the plane of focus (book
    /// §5.2.3). Does nothing without a lens.
    pub fn apply_thin_lens(&self, ray: &mut Ray, u_lens: Vec2) {
        if self.lens_radius > 0.0 {
            let p_lens = self.lens_point(u_lens);
            let p_focus = ray.at(self.focal_distance / ray.d.z);
            ray.o = p_lens;
            ray.d = (p_focus - p_lens).normalize();
        }
    }

    /// NDC-from-world for image metadata: NDC here maps the screen's
    /// [−1, 1]² onto [0, 1]³ (pbrt-v4 `ProjectiveCamera::InitMetadata`,
    /// which applies Translate(½)·Scale(½) to screen space whatever the
    /// screen window).
    pub fn ndc_from_world(&self, camera_from_world: &Transform) -> Transform {
        Transform::translate(Vec3::splat(0.5))
            * Transform::scale(0.5, 0.5, 0.5)
            * self.screen_from_camera
            * *camera_from_world
    }
}
