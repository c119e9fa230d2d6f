//! The render loop (pbrt-v4 `ImageTileIntegrator::Render` and
//! `RayIntegrator::EvaluatePixelSample`): waves of samples over the pixel
//! bounds (1, 2, 4, ... up to 64 samples per pixel a wave), each wave's
//! tiles in parallel with rayon, the image written when all samples are
//! done (and after every wave with `--write-partial-images`), the MSE
//! against `--mse-reference-image` after every wave.
//!
//! Determinism: every sample is a pure function of (pixel, sample index,
//! dimension, seed), each pixel is rendered by one thread in sample order,
//! so the image is the same for any thread count.
//!
//! Interruption: when `cancel` is set (Ctrl-C), the remaining tiles are
//! skipped and the image rendered so far is written; every pixel has had at
//! least the samples of the completed waves.

use std::io::IsTerminal;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use glam::Vec2;
use rayon::prelude::*;

use crate::cameras::CameraSample;
use crate::film::VisibleSurface;
use crate::filters::Filter;
use crate::image::{Image, ImageMetadata};
use crate::integrators::{Counters, Integrator, RenderStats, ThreadCtx};
use crate::samplers::Sampler;
use crate::spectrum::SampledSpectrum;
use crate::util::bounds::Bounds2i;

use super::scene::{CreatedScene, RenderScene};

/// Side of the square tiles the image is split into.
const TILE: i32 = 16;

/// What a finished (or interrupted) render reports.
#[derive(Clone, Debug)]
pub struct RenderOutcome {
    /// Samples per pixel completed in every pixel.
    pub spp: i32,
    pub interrupted: bool,
    pub seconds: f64,
    pub counters: Counters,
}

/// pbrt-v4 `GetCameraSample`: the filter-importance-sampled film position,
/// time and lens position for one sample of pixel `p`.
pub fn camera_sample(sampler: &mut Sampler, p: [i32; 2], filter: &Filter, disable_jitter: bool) -> CameraSample {
    let fs = filter.sample(Vec2::from(sampler.get_pixel_2d()));
    let base = Vec2::new(p[0] as f32 + 0.5, p[1] as f32 + 0.5);
    let time = sampler.get_1d();
    let lens = Vec2::from(sampler.get_2d());
    if disable_jitter {
        return CameraSample { p_film: base, p_lens: Vec2::splat(0.5), time: 0.5, filter_weight: 1.0 };
    }
    CameraSample { p_film: base + fs.p, p_lens: lens, time, filter_weight: fs.weight }
}

/// One sample of one pixel, added to the film (pbrt-v4
/// `RayIntegrator::EvaluatePixelSample`).
fn evaluate_pixel_sample(scene: &RenderScene, integrator: &Integrator, p: [i32; 2], ctx: &mut ThreadCtx) {
    let opts = &scene.options;
    let film = &scene.film;
    let mut lu = ctx.sampler.get_1d();
    if opts.disable_wavelength_jitter {
        lu = 0.5;
    }
    let mut lambda = film.sample_wavelengths(lu);
    let cs = camera_sample(&mut ctx.sampler, p, film.filter(), opts.disable_pixel_jitter);
    let mut l = SampledSpectrum::splat(0.0);
    let mut visible: Option<VisibleSurface> = None;
    if let Some(mut cr) = scene.camera.generate_ray_differential(cs, &lambda) {
        let spp = ctx.sampler.samples_per_pixel() as f32;
        if !opts.disable_pixel_jitter {
            cr.ray.scale_differentials((1.0 / spp.sqrt()).max(0.125));
        }
        ctx.counters.camera_rays += 1;
        let want_visible = film.uses_visible_surface();
        let li = integrator.li(scene, cr.ray, &mut lambda, ctx, want_visible.then_some(&mut visible));
        l = cr.weight * li;
        if l.has_nans() || l.y(&lambda).is_infinite() {
            l = SampledSpectrum::splat(0.0);
        }
    }
    film.add_sample(p, l, &lambda, visible.as_ref(), cs.filter_weight);
}

/// The tiles covering `b`, row by row.
fn tiles(b: Bounds2i) -> Vec<Bounds2i> {
    let mut out = Vec::new();
    let mut y = b.min[1];
    while y < b.max[1] {
        let mut x = b.min[0];
        while x < b.max[0] {
            out.push(Bounds2i::new([x, y], [(x + TILE).min(b.max[0]), (y + TILE).min(b.max[1])]));
            x += TILE;
        }
        y += TILE;
    }
    out
}

/// A thread's state; its counters join the totals when it is dropped.
struct Worker<'a> {
    ctx: ThreadCtx,
    stats: &'a RenderStats,
}

impl Drop for Worker<'_> {
    fn drop(&mut self) {
        self.stats.add(&self.ctx.counters);
    }
}

fn progress_bar(total: u64, quiet: bool) -> indicatif::ProgressBar {
    if quiet || !std::io::stdout().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let b = indicatif::ProgressBar::with_draw_target(Some(total), indicatif::ProgressDrawTarget::stdout());
    if let Ok(style) = indicatif::ProgressStyle::with_template("Rendering: [{bar:40}]  ({elapsed}|{eta})") {
        b.set_style(style.progress_chars("+ "));
    }
    b
}

/// The `--mse-reference-image`, cropped to this render's pixel bounds.
fn reference_image(path: &str, pixel_bounds: Bounds2i) -> Result<Image, String> {
    let r = crate::image::io::read(std::path::Path::new(path)).map_err(|e| format!("{}: {}", path, e))?;
    let res = r.image.resolution();
    let mb = r.metadata.pixel_bounds.unwrap_or(Bounds2i::new([0, 0], res));
    let inside = pixel_bounds.min[0] >= mb.min[0]
        && pixel_bounds.min[1] >= mb.min[1]
        && pixel_bounds.max[0] <= mb.max[0]
        && pixel_bounds.max[1] <= mb.max[1];
    if !inside {
        return Err(format!(
            "Output image pixel bounds [ {}, {} - {}, {} ] aren't inside the MSE image's pixel bounds [ {}, {} - {}, {} ].",
            pixel_bounds.min[0], pixel_bounds.min[1], pixel_bounds.max[0], pixel_bounds.max[1],
            mb.min[0], mb.min[1], mb.max[0], mb.max[1]
        ));
    }
    let crop = Bounds2i::new(
        [pixel_bounds.min[0] - mb.min[0], pixel_bounds.min[1] - mb.min[1]],
        [pixel_bounds.max[0] - mb.min[0], pixel_bounds.max[1] - mb.min[1]],
    );
    Ok(r.image.crop(crop))
}

/// Renders the scene with its integrator, writing the film's image.
/// `stats` receives the counters as threads finish.
pub fn render(created: &CreatedScene, cancel: &AtomicBool, stats: &RenderStats) -> Result<RenderOutcome, String> {
    let scene = &created.scene;
    let opts = &scene.options;
    let pixel_bounds = scene.film.pixel_bounds();
    let spp = created.sampler.samples_per_pixel();
    let tiles = tiles(pixel_bounds);
    let start = Instant::now();
    let progress = progress_bar(spp as u64 * pixel_bounds.area().max(0) as u64, opts.quiet);

    let reference = match &opts.mse_reference_image {
        Some(p) => Some(reference_image(p, pixel_bounds)?),
        None => None,
    };
    let mut mse_out = match (&reference, &opts.mse_reference_output) {
        (Some(_), Some(path)) => Some(std::fs::File::create(path).map_err(|e| format!("{}: {}", path, e))?),
        _ => None,
    };

    let (mut wave_start, mut wave_end, mut next_wave) = (0, 1.min(spp), 1);
    let mut interrupted = false;
    while wave_start < spp {
        tiles.par_iter().for_each_init(
            || Worker { ctx: ThreadCtx { sampler: created.sampler.clone(), counters: Counters::default() }, stats },
            |w, tile| {
                if cancel.load(Ordering::Relaxed) {
                    return;
                }
                for y in tile.min[1]..tile.max[1] {
                    for x in tile.min[0]..tile.max[0] {
                        for index in wave_start..wave_end {
                            w.ctx.sampler.start_pixel_sample([x, y], index, 0);
                            evaluate_pixel_sample(scene, &created.integrator, [x, y], &mut w.ctx);
                        }
                    }
                }
                progress.inc((wave_end - wave_start) as u64 * tile.area() as u64);
            },
        );
        if cancel.load(Ordering::Relaxed) {
            interrupted = true;
            // The last wave is partly done; weights keep every pixel's
            // estimate unbiased, so the image is still right, only noisier.
            wave_start = wave_end;
            break;
        }
        wave_start = wave_end;
        wave_end = spp.min(wave_end + next_wave);
        if reference.is_none() {
            next_wave = (2 * next_wave).min(64);
        }
        let last = wave_start == spp;
        if last || opts.write_partial_images || reference.is_some() {
            let mut md = ImageMetadata {
                render_time_seconds: Some(start.elapsed().as_secs_f32()),
                samples_per_pixel: Some(wave_start),
                ..Default::default()
            };
            if let Some(r) = &reference {
                let mut film_md = ImageMetadata::default();
                let img = scene.film.get_image(&mut film_md, 1.0 / wave_start as f32);
                let mse = img.mse(&img.all_channels_desc(), r, None).map_err(|e| e.to_string())?.average();
                if let Some(f) = mse_out.as_mut() {
                    use std::io::Write;
                    let _ = writeln!(f, "{}, {}", wave_start, crate::util::float_fmt::printf_g(mse as f64, 0, Some(9)));
                }
                md.mse = Some(mse);
            }
            if last || opts.write_partial_images {
                scene.camera.init_metadata(&mut md);
                scene.film.write_image(&md, 1.0 / wave_start as f32)?;
            }
        }
    }
    progress.finish_and_clear();
    let seconds = start.elapsed().as_secs_f64();
    if interrupted && wave_start > 0 {
        let mut md = ImageMetadata {
            render_time_seconds: Some(seconds as f32),
            samples_per_pixel: Some(wave_start),
            ..Default::default()
        };
        scene.camera.init_metadata(&mut md);
        scene.film.write_image(&md, 1.0 / wave_start as f32)?;
    }
    Ok(RenderOutcome { spp: wave_start, interrupted, seconds, counters: stats.get() })
}
