//! What every film shares (pbrt-v4 `FilmBaseParameters` and `FilmBase` in
//! `film.{h,cpp}`; spec §3.4): resolution, the pixel bounds a crop window
//! or pixel bounds select, the filter, the sensor, the diagonal and the
//! output file name; and the per-pixel storage the films accumulate into.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `filename` | string | `"pbrt.exr"` | output file (`--outfile` overrides it, with a warning if both are given) |
//! | `xresolution` | integer | 1280 | full image width (`--quick`: a quarter, at least 1) |
//! | `yresolution` | integer | 720 | full image height (`--quick`: a quarter, at least 1) |
//! | `pixelbounds` | integer[4] | the whole image | `x0 x1 y0 y1`, clamped to the image with a warning |
//! | `cropwindow` | float[4] | `0 1 0 1` | `x0 x1 y0 y1` in [0,1]; pixel bounds `⌈res · crop⌉` |
//! | `diagonal` | float | 35 | film diagonal in mm (for the realistic camera) |
//!
//! The command line's `--cropwindow` and `--pixelbounds` (and `--pixel`)
//! win over the scene's, with pbrt-v4's warnings; a crop window wins over
//! pixel bounds. Empty pixel bounds are fatal.
//!
//! # Accumulation
//! `add_sample` takes `&self` and is called from many threads, each pixel
//! from one thread at a time. Each pixel's accumulators sit behind their
//! own uncontended `Mutex`, so a pixel's sums are taken in the order its
//! samples arrive, which the render loop makes the same for any thread
//! count. Splats may come from any thread for any pixel: they are added
//! with f64 compare-and-swap (pbrt-v4's `AtomicDouble`), so their sums can
//! differ in the last bits between runs, as in pbrt-v4; their storage is
//! only allocated by the first splat.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Mutex, MutexGuard, OnceLock};

use glam::Vec2;

use super::sensor::PixelSensor;
use crate::filters::Filter;
use crate::scene::options::PbrtOptions;
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result, SceneError};
use crate::util::bounds::{Bounds2, Bounds2i};
use crate::util::error::Reporter;
use crate::util::float_fmt::format_float;

/// The largest film we allocate (pbrt-v4 would try any size).
const MAX_PIXELS: i64 = 1 << 31;

/// The film parameters every film type reads (pbrt-v4
/// `FilmBaseParameters`).
#[derive(Clone, Debug)]
pub struct FilmBaseParameters {
    pub full_resolution: [i32; 2],
    pub pixel_bounds: Bounds2i,
    pub filter: Filter,
    /// In millimetres, as given.
    pub diagonal: f32,
    pub sensor: PixelSensor,
    pub filename: String,
}

/// pbrt-v4's `Bounds2` text: `[ [ x0, y0 ] - [ x1, y1 ] ]`.
fn bounds_text<T: Copy>(b: &Bounds2<T>, f: impl Fn(T) -> String) -> String {
    format!("[ [ {}, {} ] - [ {}, {} ] ]", f(b.min[0]), f(b.min[1]), f(b.max[0]), f(b.max[1]))
}

/// Bounds from two corners in any order (pbrt-v4's `Bounds2` constructor).
fn sorted<T: Copy + PartialOrd>(a: [T; 2], b: [T; 2]) -> Bounds2<T> {
    let lo = |x: T, y: T| if y < x { y } else { x };
    let hi = |x: T, y: T| if y > x { y } else { x };
    Bounds2 {
        min: [lo(a[0], b[0]), lo(a[1], b[1])],
        max: [hi(a[0], b[0]), hi(a[1], b[1])],
    }
}

/// The pixel bounds a crop window selects: `⌈res · crop⌉` on both corners.
pub fn crop_window_pixel_bounds(full_resolution: [i32; 2], crop: &Bounds2<f32>) -> Bounds2i {
    let c = |res: i32, v: f32| (res as f32 * v).ceil() as i32;
    Bounds2i::new(
        [c(full_resolution[0], crop.min[0]), c(full_resolution[1], crop.min[1])],
        [c(full_resolution[0], crop.max[0]), c(full_resolution[1], crop.max[1])],
    )
}

fn clamp01(v: f32) -> f32 {
    v.clamp(0.0, 1.0)
}

impl FilmBaseParameters {
    /// Reads the parameters above, applying the command-line overrides in
    /// `options`, as pbrt-v4 does (same order of lookups and messages).
    pub fn new(
        params: &ParameterDictionary,
        filter: Filter,
        sensor: PixelSensor,
        options: &PbrtOptions,
        loc: Option<&FileLoc>,
        reporter: &mut Reporter,
    ) -> Result<FilmBaseParameters> {
        let scene_filename = params.get_one_string("filename", "")?;
        let filename = match &options.image_file {
            Some(f) if !f.is_empty() => {
                if !scene_filename.is_empty() {
                    reporter.warning(
                        loc,
                        format!(
                            "Output filename supplied on command line, \"{f}\" will override filename provided in scene description file, \"{scene_filename}\"."
                        ),
                    );
                }
                f.clone()
            }
            _ if scene_filename.is_empty() => "pbrt.exr".to_string(),
            _ => scene_filename,
        };

        let mut full_resolution = [params.get_one_int("xresolution", 1280)?, params.get_one_int("yresolution", 720)?];
        if options.quick_render {
            full_resolution = full_resolution.map(|r| (r / 4).max(1));
        }

        let full = Bounds2i::new([0, 0], full_resolution);
        let mut pixel_bounds = full;
        let pb = params.get_int_array("pixelbounds")?;
        let clamp_to_image = |b: Bounds2i, reporter: &mut Reporter| {
            if b.intersect(&full) != b {
                reporter.warning(loc, "Supplied pixel bounds extend beyond image resolution. Clamping.");
            }
            b.intersect(&full)
        };
        if let Some(ob) = options.pixel_bounds {
            pixel_bounds = clamp_to_image(sorted(ob.min, ob.max), reporter);
            if !pb.is_empty() {
                reporter.warning(loc, "Both pixel bounds and crop window were specified. Using the crop window.");
            }
        } else if !pb.is_empty() {
            if pb.len() != 4 {
                reporter.error(loc, format!("{} values supplied for \"pixelbounds\". Expected 4.", pb.len()));
            } else {
                pixel_bounds = clamp_to_image(sorted([pb[0], pb[2]], [pb[1], pb[3]]), reporter);
            }
        }

        let cr = params.get_float_array("cropwindow")?;
        if let Some(oc) = options.crop_window {
            let mut crop = sorted(oc.min, oc.max);
            // pbrt-v4's Intersect with [0,1]²: an inverted result (a window
            // entirely outside) stays inverted and ends as degenerate bounds.
            let unit = Bounds2 {
                min: [crop.min[0].max(0.0), crop.min[1].max(0.0)],
                max: [crop.max[0].min(1.0), crop.max[1].min(1.0)],
            };
            if unit != crop {
                reporter.error(
                    loc,
                    format!(
                        "Film crop window {} is not in [0,1] range; did you mean to use \"pixelbounds\"? Clamping to valid range.",
                        bounds_text(&crop, format_float)
                    ),
                );
                crop = unit;
            }
            pixel_bounds = crop_window_pixel_bounds(full_resolution, &crop);
            if !cr.is_empty() {
                reporter.warning(loc, "Crop window supplied on command line will override crop window specified with Film.");
            }
            if options.pixel_bounds.is_some() || !pb.is_empty() {
                reporter.warning(loc, "Both pixel bounds and crop window were specified. Using the crop window.");
            }
        } else if !cr.is_empty() {
            if options.pixel_bounds.is_some() {
                reporter.warning(loc, "Ignoring \"cropwindow\" since pixel bounds were specified on the command line.");
            } else if cr.len() == 4 {
                if !pb.is_empty() {
                    reporter.warning(loc, "Both pixel bounds and crop window were specified. Using the crop window.");
                }
                let crop = Bounds2 {
                    min: [clamp01(cr[0].min(cr[1])), clamp01(cr[2].min(cr[3]))],
                    max: [clamp01(cr[0].max(cr[1])), clamp01(cr[2].max(cr[3]))],
                };
                pixel_bounds = crop_window_pixel_bounds(full_resolution, &crop);
            } else {
                reporter.error(loc, format!("{} values supplied for \"cropwindow\". Expected 4.", cr.len()));
            }
        }

        if pixel_bounds.is_empty() {
            return Err(SceneError::new(
                loc,
                format!("Degenerate pixel bounds provided to film: {}.", bounds_text(&pixel_bounds, |v| v.to_string())),
            ));
        }
        if pixel_bounds.area() > MAX_PIXELS {
            return Err(SceneError::new(
                loc,
                format!("film pixel bounds cover {} pixels; at most {MAX_PIXELS} are supported", pixel_bounds.area()),
            ));
        }
        let diagonal = params.get_one_float("diagonal", 35.0)?;
        Ok(FilmBaseParameters {
            full_resolution,
            pixel_bounds,
            filter,
            diagonal,
            sensor,
            filename,
        })
    }
}

/// The state every film shares (pbrt-v4 `FilmBase`).
#[derive(Clone, Debug)]
pub struct FilmBase {
    pub full_resolution: [i32; 2],
    pub pixel_bounds: Bounds2i,
    pub filter: Filter,
    /// In metres.
    pub diagonal: f32,
    pub sensor: PixelSensor,
    pub filename: String,
}

impl FilmBase {
    pub fn new(p: FilmBaseParameters) -> FilmBase {
        FilmBase {
            full_resolution: p.full_resolution,
            pixel_bounds: p.pixel_bounds,
            filter: p.filter,
            diagonal: p.diagonal * 0.001,
            sensor: p.sensor,
            filename: p.filename,
        }
    }

    /// The area camera samples are drawn from: the pixel bounds grown by
    /// the filter radius less half a pixel (pbrt-v4 `SampleBounds`).
    pub fn sample_bounds(&self) -> Bounds2<f32> {
        let r = self.filter.radius();
        let b = &self.pixel_bounds;
        Bounds2 {
            min: [b.min[0] as f32 - r.x + 0.5, b.min[1] as f32 - r.y + 0.5],
            max: [b.max[0] as f32 + r.x - 0.5, b.max[1] as f32 + r.y - 0.5],
        }
    }

    /// The pixels a splat at `p` touches and the filter weight of each
    /// (pbrt-v4's splat bounds: `⌊p + ½ ± r⌋`, clipped to the pixel bounds).
    pub fn splat_footprint(&self, p: Vec2, mut each: impl FnMut([i32; 2], f32)) {
        let radius = self.filter.radius();
        let d = p + Vec2::splat(0.5);
        let lo = (d - radius).floor();
        let hi = (d + radius).floor();
        let b = Bounds2i::new([lo.x as i32, lo.y as i32], [hi.x as i32 + 1, hi.y as i32 + 1]).intersect(&self.pixel_bounds);
        for pi in b.pixels() {
            let offset = p - Vec2::new(pi[0] as f32, pi[1] as f32) - Vec2::splat(0.5);
            let wt = self.filter.evaluate(offset);
            if wt != 0.0 {
                each(pi, wt);
            }
        }
    }
}

/// Row-major index of `p` in `bounds`, or `None` outside.
#[inline]
fn pixel_index(bounds: &Bounds2i, p: [i32; 2]) -> Option<usize> {
    if !bounds.inside_exclusive(p) {
        return None;
    }
    let w = (bounds.max[0] - bounds.min[0]) as usize;
    Some((p[1] - bounds.min[1]) as usize * w + (p[0] - bounds.min[0]) as usize)
}

/// One lock per pixel over the film's pixel bounds.
pub struct PixelGrid<P> {
    bounds: Bounds2i,
    cells: Vec<Mutex<P>>,
}

impl<P: Default> PixelGrid<P> {
    pub fn new(bounds: Bounds2i) -> PixelGrid<P> {
        let n = bounds.area() as usize;
        PixelGrid {
            bounds,
            cells: (0..n).map(|_| Mutex::new(P::default())).collect(),
        }
    }

    /// Row-major index of pixel `p`, `None` outside the bounds.
    #[inline]
    pub fn index(&self, p: [i32; 2]) -> Option<usize> {
        pixel_index(&self.bounds, p)
    }

    /// The pixel at row-major index `i`, locked.
    #[inline]
    pub fn lock_index(&self, i: usize) -> MutexGuard<'_, P> {
        // A panic while a pixel is held cannot leave it half-updated in a
        // way later samples care about; keep going rather than propagate.
        self.cells[i].lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Pixel `p` locked, `None` outside the bounds.
    #[inline]
    pub fn lock(&self, p: [i32; 2]) -> Option<MutexGuard<'_, P>> {
        self.index(p).map(|i| self.lock_index(i))
    }

    pub fn len(&self) -> usize {
        self.cells.len()
    }

    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }
}

/// Pixel storage prints as its size, not its contents.
impl<P> std::fmt::Debug for PixelGrid<P> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "PixelGrid {{ bounds: {:?}, pixels: {} }}", self.bounds, self.cells.len())
    }
}

/// `n` f64 accumulators per pixel, added to atomically from any thread;
/// allocated at the first add.
pub struct SplatGrid {
    bounds: Bounds2i,
    n: usize,
    values: OnceLock<Vec<AtomicU64>>,
}

/// `a += v` for an f64 stored as bits.
#[inline]
pub fn atomic_add_f64(a: &AtomicU64, v: f64) {
    let mut cur = a.load(Ordering::Relaxed);
    loop {
        let new = (f64::from_bits(cur) + v).to_bits();
        match a.compare_exchange_weak(cur, new, Ordering::Relaxed, Ordering::Relaxed) {
            Ok(_) => return,
            Err(x) => cur = x,
        }
    }
}

impl std::fmt::Debug for SplatGrid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "SplatGrid {{ bounds: {:?}, per_pixel: {}, allocated: {} }}",
            self.bounds,
            self.n,
            self.values.get().is_some()
        )
    }
}

impl SplatGrid {
    pub fn new(bounds: Bounds2i, n: usize) -> SplatGrid {
        SplatGrid {
            bounds,
            n,
            values: OnceLock::new(),
        }
    }

    fn values(&self) -> &[AtomicU64] {
        self.values.get_or_init(|| {
            let len = self.bounds.area() as usize * self.n;
            (0..len).map(|_| AtomicU64::new(0)).collect()
        })
    }

    /// Adds `v` to accumulator `c` of pixel `p` (ignored outside).
    #[inline]
    pub fn add(&self, p: [i32; 2], c: usize, v: f64) {
        if let Some(i) = pixel_index(&self.bounds, p) {
            atomic_add_f64(&self.values()[i * self.n + c], v);
        }
    }

    /// Adds `wt · rgb` to channels 0..3 of pixel `p` (every film keeps its
    /// splatted RGB there).
    pub fn add_rgb(&self, p: [i32; 2], wt: f32, rgb: [f32; 3]) {
        for (c, v) in rgb.iter().enumerate() {
            self.add(p, c, (wt * v) as f64);
        }
    }

    /// Accumulator `c` of the pixel at row-major index `i` (0 before any
    /// splat).
    #[inline]
    pub fn get_index(&self, i: usize, c: usize) -> f64 {
        match self.values.get() {
            Some(v) => f64::from_bits(v[i * self.n + c].load(Ordering::Relaxed)),
            None => 0.0,
        }
    }

    /// Zeroes every accumulator of the pixel at index `i`.
    pub fn reset_index(&self, i: usize) {
        if let Some(v) = self.values.get() {
            for a in &v[i * self.n..(i + 1) * self.n] {
                a.store(0, Ordering::Relaxed);
            }
        }
    }
}

/// The largest value a half float holds; larger outputs are clamped to it
/// when writing fp16 (pbrt-v4's 65504).
pub const HALF_MAX: f32 = 65504.0;
