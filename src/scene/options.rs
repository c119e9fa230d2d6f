//! pbrt-v4's run-time options (`options.h`): filled from the command line
//! by `tools::pbrt`, then changed by `Option` directives while the scene is
//! built (spec §2.6). Object creation reads the final values.

/// `--render-coord-sys` / `Option "rendercoordsys"` (spec §2.7).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum RenderingCoordinateSystem {
    Camera,
    #[default]
    CameraWorld,
    World,
}

impl RenderingCoordinateSystem {
    pub fn from_name(name: &str) -> Option<RenderingCoordinateSystem> {
        match name {
            "camera" => Some(RenderingCoordinateSystem::Camera),
            "cameraworld" => Some(RenderingCoordinateSystem::CameraWorld),
            "world" => Some(RenderingCoordinateSystem::World),
            _ => None,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            RenderingCoordinateSystem::Camera => "camera",
            RenderingCoordinateSystem::CameraWorld => "cameraworld",
            RenderingCoordinateSystem::World => "world",
        }
    }
}

/// `--log-level`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum LogLevel {
    Verbose,
    #[default]
    Error,
    Fatal,
}

pub use crate::util::bounds::Bounds2;

/// Every field of pbrt-v4's `PBRTOptions`, with its defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct PbrtOptions {
    pub seed: i32,
    pub quiet: bool,
    pub disable_pixel_jitter: bool,
    pub disable_wavelength_jitter: bool,
    pub disable_texture_filtering: bool,
    pub disable_image_textures: bool,
    pub force_diffuse: bool,
    pub use_gpu: bool,
    pub wavefront: bool,
    pub interactive: bool,
    pub fullscreen: bool,
    pub rendering_space: RenderingCoordinateSystem,
    /// 0 means all cores.
    pub n_threads: usize,
    pub log_level: LogLevel,
    pub log_file: Option<String>,
    pub log_utilization: bool,
    pub write_partial_images: bool,
    pub record_pixel_statistics: bool,
    pub print_statistics: bool,
    pub pixel_samples: Option<i32>,
    pub gpu_device: Option<i32>,
    pub quick_render: bool,
    pub upgrade: bool,
    /// `--outfile`.
    pub image_file: Option<String>,
    pub mse_reference_image: Option<String>,
    pub mse_reference_output: Option<String>,
    pub debug_start: Option<String>,
    pub display_server: Option<String>,
    pub crop_window: Option<Bounds2<f32>>,
    pub pixel_bounds: Option<Bounds2<i32>>,
    pub pixel_material: Option<[i32; 2]>,
    pub displacement_edge_scale: f32,
}

impl Default for PbrtOptions {
    fn default() -> Self {
        PbrtOptions {
            seed: 0,
            quiet: false,
            disable_pixel_jitter: false,
            disable_wavelength_jitter: false,
            disable_texture_filtering: false,
            disable_image_textures: false,
            force_diffuse: false,
            use_gpu: false,
            wavefront: false,
            interactive: false,
            fullscreen: false,
            rendering_space: RenderingCoordinateSystem::CameraWorld,
            n_threads: 0,
            log_level: LogLevel::Error,
            log_file: None,
            log_utilization: false,
            write_partial_images: false,
            record_pixel_statistics: false,
            print_statistics: false,
            pixel_samples: None,
            gpu_device: None,
            quick_render: false,
            upgrade: false,
            image_file: None,
            mse_reference_image: None,
            mse_reference_output: None,
            debug_start: None,
            display_server: None,
            crop_window: None,
            pixel_bounds: None,
            pixel_material: None,
            displacement_edge_scale: 1.0,
        }
    }
}
