//! Rendering helpers for the renderer's integration tests: render a scene
//! text with chosen overrides and get the image back.
#![allow(dead_code)]

use std::path::Path;
use std::sync::atomic::AtomicBool;

use pbrt::image::Image;
use pbrt::integrators::RenderStats;
use pbrt::render::{create_scene, describe_string, render};
use pbrt::scene::options::PbrtOptions;

/// What a test render may override.
#[derive(Clone, Debug, Default)]
pub struct Settings {
    pub spp: Option<i32>,
    pub seed: i32,
    /// 0: all cores.
    pub threads: usize,
    /// The folder relative file names in the scene are resolved against.
    pub search_dir: Option<std::path::PathBuf>,
}

/// Renders `text` and returns the film's image (read back from the file the
/// film wrote, as a user would).
pub fn render_text(text: &str, s: &Settings) -> Image {
    try_render_text(text, s).unwrap_or_else(|e| panic!("render failed: {e}"))
}

/// As [`render_text`], returning the error a scene gives.
pub fn try_render_text(text: &str, s: &Settings) -> Result<Image, String> {
    let dir = super::temp_dir("render");
    let out = dir.join("out.exr");
    let options = PbrtOptions {
        quiet: true,
        seed: s.seed,
        pixel_samples: s.spp,
        n_threads: s.threads,
        image_file: Some(out.to_string_lossy().into_owned()),
        ..Default::default()
    };
    let (desc, mut reporter) =
        describe_string(text, options, s.search_dir.as_deref()).map_err(|e| e.to_string())?;
    let threads = if s.threads == 0 { 2 } else { s.threads };
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let created = create_scene(&desc, &mut reporter).map_err(|e| e.to_string())?;
    let stats = RenderStats::default();
    pool.install(|| render(&created, &AtomicBool::new(false), &stats))?;
    let img = pbrt::image::io::read(&out).map_err(|e| e.to_string())?.image;
    Ok(img)
}

/// Reads an EXR (or any image) from disk.
pub fn read_image(path: &Path) -> Image {
    pbrt::image::io::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display())).image
}

/// The value of channel `c` (in R, G, B order) at pixel (x, y).
pub fn rgb(img: &Image, x: usize, y: usize) -> [f32; 3] {
    let names = img.channel_names();
    let idx = |n: &str| names.iter().position(|c| c == n).expect("channel");
    let (r, g, b) = (idx("R"), idx("G"), idx("B"));
    let p = [x as i32, y as i32];
    [img.get_channel_clamp(p, r), img.get_channel_clamp(p, g), img.get_channel_clamp(p, b)]
}

/// The mean of each of R, G, B over all pixels, in double precision.
pub fn channel_means(img: &Image) -> [f64; 3] {
    let mut m = [0.0f64; 3];
    for y in 0..img.height() {
        for x in 0..img.width() {
            let v = rgb(img, x, y);
            for c in 0..3 {
                m[c] += v[c] as f64;
            }
        }
    }
    let n = (img.width() * img.height()) as f64;
    m.map(|v| v / n)
}

/// Mean squared error over R, G, B between two images of the same size.
pub fn mse(a: &Image, b: &Image) -> f64 {
    assert_eq!(a.resolution(), b.resolution());
    let mut s = 0.0f64;
    for y in 0..a.height() {
        for x in 0..a.width() {
            let (p, q) = (rgb(a, x, y), rgb(b, x, y));
            for c in 0..3 {
                let d = p[c] as f64 - q[c] as f64;
                s += d * d;
            }
        }
    }
    s / (3 * a.width() * a.height()) as f64
}
