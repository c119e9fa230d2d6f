//! Films and the pixel sensor (`src/film/`), each checked against an
//! independent truth:
//!
//! - colour: an RGB illuminant spectrum, photometrically normalised as
//!   pbrt-v4's lights normalise it, accumulated with arbitrary weights,
//!   comes back as its RGB (1 %), in the film's colour space and converted
//!   into another; the spectral film's buckets are the spectrum's mean
//!   over each bucket (brute-force 0.01 nm integration);
//! - the imaging ratio (ISO, exposure) and `maxcomponentvalue` by ratios of
//!   pixels; fp16 clamping at 65504;
//! - crop windows and pixel bounds: pixel counts by pbrt-v4's ceil rule
//!   (spec §3.4) on values exact in binary, with the command-line overrides
//!   and their warnings;
//! - splats: a triangle filter of integer radius sums to its integral over
//!   the integer lattice, so a splat's pixel sum is its RGB exactly;
//! - determinism: the same image bit for bit for 1 and 4 threads;
//! - G-buffer: positions, normals and dz in camera and world space against
//!   coordinates worked out by hand for a LookAt camera; albedo; variance
//!   against the sample variance of known values;
//! - camera sensors: the fitted matrix satisfies the least-squares normal
//!   equations on the 24 Macbeth swatches (integrated here in f64);
//!   a white-balanced cie1931 sensor maps its illuminant to the output white;
//! - files: EXRs read back by our reader and, when `.venv` has it, by the
//!   OpenEXR Python bindings: channel names and types, the metadata
//!   attributes, the OpenEXR spectral layout's channel names (the bucket
//!   centres rounded half to even, as C's `%.3f`).

mod common;

use std::path::{Path, PathBuf};

use glam::{Vec2, Vec3};

use pbrt::color::{convert_rgb_color_space, NamedColorSpace, RgbColorSpace};
use pbrt::film::{Film, PixelSensor, VisibleSurface};
use pbrt::filters::Filter;
use pbrt::image::{ImageMetadata, PixelFormat};
use pbrt::scene::builder::BasicSceneBuilder;
use pbrt::scene::description::SceneDescription;
use pbrt::scene::options::{Bounds2, PbrtOptions};
use pbrt::scene::parser::parse_string;
use pbrt::spectrum::{
    cie, daylight, named, spectrum_to_photometric, SampledSpectrum, SampledWavelengths, Spectrum, SpectrumFn,
};
use pbrt::util::bounds::Bounds2i;
use pbrt::util::error::Reporter;
use pbrt::util::transform::Matrix4;

// ---------------------------------------------------------------------------
// Helpers

fn scene(text: &str, options: PbrtOptions) -> SceneDescription {
    let mut b = BasicSceneBuilder::new(options, Reporter::silent());
    parse_string(&mut b, &format!("{text}\nWorldBegin\n")).expect("scene parses");
    b.finish().expect("scene builds").0
}

/// The film of a scene's options block, with its warnings.
fn film_with(text: &str, options: PbrtOptions, exposure: f32) -> Result<(Film, Reporter), String> {
    let desc = scene(text, options);
    let mut rep = Reporter::silent();
    let filter = Filter::from_entity(&desc.filter, &mut rep).map_err(|e| e.message)?;
    Film::create(&desc.film, exposure, &desc.camera.camera_transform, filter, &desc.options, &mut rep)
        .map(|f| (f, rep))
        .map_err(|e| e.message)
}

fn film(text: &str) -> Film {
    film_with(text, PbrtOptions::default(), 1.0).unwrap().0
}

fn warnings(r: &Reporter) -> Vec<String> {
    r.warnings().map(|d| d.message.clone()).collect()
}

fn errors(r: &Reporter) -> Vec<String> {
    r.errors().map(|d| d.message.clone()).collect()
}

/// An RGB illuminant spectrum of `cs` scaled by 1 / its photometric
/// integral, as pbrt-v4's lights scale their spectra.
fn illuminant(rgb: [f32; 3], cs: NamedColorSpace) -> (Spectrum, f32) {
    let space = RgbColorSpace::named(cs);
    space.load_rgb_to_spectrum_table().expect("RGB-to-spectrum table");
    let s = Spectrum::RgbIlluminant(space.illuminant_spectrum(rgb).unwrap());
    let scale = 1.0 / spectrum_to_photometric(&s);
    (s, scale)
}

/// Adds `n` samples of `s · scale` to pixel `p` at stratified wavelengths
/// with weights that vary from sample to sample.
fn add_spectrum(film: &Film, p: [i32; 2], s: &Spectrum, scale: f32, n: usize) {
    for i in 0..n {
        let lambda = film.sample_wavelengths((i as f32 + 0.5) / n as f32);
        let weight = 0.1 + (i % 7) as f32 * 0.3;
        film.add_sample(p, s.sample(&lambda) * scale, &lambda, None, weight);
    }
}

fn assert_rgb_close(got: [f32; 3], want: [f32; 3], rel: f32, what: &str) {
    for c in 0..3 {
        assert!(
            (got[c] - want[c]).abs() <= rel * want[c].abs().max(1e-3),
            "{what}: got {got:?}, want {want:?}"
        );
    }
}

/// A fresh scratch folder for this test, removed when the guard is dropped.
fn tmp_dir(name: &str) -> common::TestDir {
    common::temp_dir(&format!("film-{name}"))
}

fn file_text(dir: &Path, name: &str) -> String {
    dir.join(name).display().to_string()
}

/// The venv's Python with OpenEXR, if set up (scripts/setup makes it).
fn python() -> Option<PathBuf> {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(".venv/bin/python");
    let ok = p.exists()
        && std::process::Command::new(&p)
            .args(["-c", "import OpenEXR"])
            .status()
            .map(|s| s.success())
            .unwrap_or(false);
    ok.then_some(p)
}

/// Runs `script` with the venv's Python (argv[1] = `exr`), failing the
/// test if it fails; says so and returns when there is no venv.
fn check_with_openexr(exr: &Path, script: &str) {
    let Some(py) = python() else {
        eprintln!("note: no .venv with OpenEXR; skipping the OpenEXR cross-check of {}", exr.display());
        return;
    };
    let out = std::process::Command::new(py).arg("-c").arg(script).arg(exr).output().unwrap();
    assert!(
        out.status.success(),
        "OpenEXR check of {} failed:\n{}{}",
        exr.display(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

// ---------------------------------------------------------------------------
// Colour

#[test]
fn constant_illuminant_comes_back_as_its_rgb() {
    let rgb = [0.2, 0.4, 0.6];
    for cs in [NamedColorSpace::Srgb, NamedColorSpace::Rec2020, NamedColorSpace::DciP3] {
        let f = film(&format!(
            "ColorSpace \"{}\"\nFilm \"rgb\" \"integer xresolution\" [2] \"integer yresolution\" [1]",
            cs.name()
        ));
        let (s, scale) = illuminant(rgb, cs);
        add_spectrum(&f, [1, 0], &s, scale, 4096);
        assert_rgb_close(f.get_pixel_rgb([1, 0], 1.0), rgb, 0.01, cs.name());
        assert_eq!(f.get_pixel_rgb([0, 0], 1.0), [0.0; 3], "an empty pixel is black");
    }
    // sRGB light on a Rec.2020 film: the colour converted between spaces.
    let f = film("ColorSpace \"rec2020\"\nFilm \"rgb\" \"integer xresolution\" [1] \"integer yresolution\" [1]");
    let (s, scale) = illuminant(rgb, NamedColorSpace::Srgb);
    add_spectrum(&f, [0, 0], &s, scale, 4096);
    let want = convert_rgb_color_space(RgbColorSpace::srgb(), RgbColorSpace::rec2020()).mul_vec(rgb);
    assert_rgb_close(f.get_pixel_rgb([0, 0], 1.0), want, 0.01, "srgb on rec2020");
}

#[test]
fn spectral_film_rgb_and_buckets() {
    let f = film(
        "Film \"spectral\" \"integer xresolution\" [1] \"integer yresolution\" [1] \"integer nbuckets\" [8] \"float lambdamin\" [400] \"float lambdamax\" [720]",
    );
    let Film::Spectral(sf) = &f else { panic!("not a spectral film") };
    assert_eq!(sf.n_buckets(), 8);
    let rgb = [0.3, 0.5, 0.2];
    let (s, scale) = illuminant(rgb, NamedColorSpace::Srgb);
    add_spectrum(&f, [0, 0], &s, scale, 8192);
    // RGB over [400, 720] nm only: the XYZ matching functions outside it
    // are small, so the colour is within a few per cent.
    assert_rgb_close(f.get_pixel_rgb([0, 0], 1.0), rgb, 0.04, "spectral rgb");
    let mut md = ImageMetadata::default();
    let im = f.get_image_reporting(&mut md, 1.0, &mut Reporter::silent());
    assert_eq!(im.n_channels(), 3 + 8);
    for b in 0..8 {
        // Mean of s·scale·CIE_Y_INTEGRAL over the bucket, by brute force.
        let (lo, hi) = (400.0 + 40.0 * b as f64, 440.0 + 40.0 * b as f64);
        let steps = 4000;
        let mean: f64 = (0..steps)
            .map(|k| s.eval((lo + (k as f64 + 0.5) * (hi - lo) / steps as f64) as f32) as f64)
            .sum::<f64>()
            / steps as f64
            * scale as f64
            * pbrt::spectrum::CIE_Y_INTEGRAL as f64;
        let got = im.get_channel([0, 0], 3 + b, pbrt::image::WrapMode::Clamp.into()) as f64;
        assert!((got - mean).abs() < 0.01 * mean + 2e-3, "bucket {b}: {got} against {mean}");
    }
}

#[test]
fn imaging_ratio_scales_by_iso_and_exposure() {
    let text = "Film \"rgb\" \"integer xresolution\" [1] \"integer yresolution\" [1]";
    let (s, scale) = illuminant([0.5, 0.25, 0.1], NamedColorSpace::Srgb);
    let base = film_with(text, PbrtOptions::default(), 1.0).unwrap().0;
    let scaled = film_with(&format!("{text} \"float iso\" [400]"), PbrtOptions::default(), 0.5).unwrap().0;
    assert_eq!(scaled.sensor().imaging_ratio(), 2.0);
    add_spectrum(&base, [0, 0], &s, scale, 64);
    add_spectrum(&scaled, [0, 0], &s, scale, 64);
    let (a, b) = (base.get_pixel_rgb([0, 0], 1.0), scaled.get_pixel_rgb([0, 0], 1.0));
    for c in 0..3 {
        assert!((b[c] - 2.0 * a[c]).abs() <= 1e-5 * a[c].abs(), "{a:?} {b:?}");
    }
}

#[test]
fn max_component_value_clamps_the_sensor_rgb() {
    let text = "Film \"rgb\" \"integer xresolution\" [1] \"integer yresolution\" [1]";
    let free = film(text);
    let clamped = film(&format!("{text} \"float maxcomponentvalue\" [10]"));
    let lambda = SampledWavelengths::sample_visible(0.3);
    let l = SampledSpectrum::new([40.0, 1.0, 3.0, 0.5]);
    free.add_sample([0, 0], l, &lambda, None, 1.0);
    clamped.add_sample([0, 0], l, &lambda, None, 1.0);
    // The cie1931 sensor's RGB is XYZ · CIE_Y_INTEGRAL (imaging ratio 1).
    let xyz = l.to_xyz(&lambda).map(|v| v * pbrt::spectrum::CIE_Y_INTEGRAL);
    let m = xyz[0].max(xyz[1]).max(xyz[2]);
    assert!(m > 10.0, "the test sample must exceed the clamp ({m})");
    let (a, b) = (free.get_pixel_rgb([0, 0], 1.0), clamped.get_pixel_rgb([0, 0], 1.0));
    for c in 0..3 {
        assert!((b[c] - a[c] * 10.0 / m).abs() <= 1e-4 * a[c].abs(), "{a:?} {b:?}");
    }
    // Below the clamp nothing changes.
    let small = film(&format!("{text} \"float maxcomponentvalue\" [1e6]"));
    small.add_sample([0, 0], l, &lambda, None, 1.0);
    assert_eq!(small.get_pixel_rgb([0, 0], 1.0), a);
}

#[test]
fn half_output_clamps_at_65504() {
    let text = "Film \"rgb\" \"integer xresolution\" [2] \"integer yresolution\" [1]";
    let lambda = SampledWavelengths::sample_visible(0.5);
    for (fp16, format) in [(true, PixelFormat::Half), (false, PixelFormat::Float)] {
        let f = film(&format!("{text} \"bool savefp16\" {}", fp16));
        f.add_sample([0, 0], SampledSpectrum::splat(1e6), &lambda, None, 1.0);
        f.add_sample([1, 0], SampledSpectrum::splat(1e-3), &lambda, None, 1.0);
        let mut rep = Reporter::silent();
        let im = f.get_image_reporting(&mut ImageMetadata::default(), 1.0, &mut rep);
        assert_eq!(im.format(), format);
        let px = f.get_pixel_rgb([0, 0], 1.0);
        let got: Vec<f32> = (0..3).map(|c| im.get_channel([0, 0], c, pbrt::image::WrapMode::Clamp.into())).collect();
        if fp16 {
            for c in 0..3 {
                assert_eq!(got[c], px[c].min(65504.0));
            }
            assert_eq!(warnings(&rep), vec!["1 pixel values clamped to maximum fp16 value.".to_string()]);
        } else {
            assert_eq!(got, px.to_vec());
            assert!(warnings(&rep).is_empty());
        }
    }
}

// ---------------------------------------------------------------------------
// Resolution, crop window, pixel bounds

fn bounds_of(text: &str, options: PbrtOptions) -> (Bounds2i, Vec<String>, Vec<String>) {
    let (f, rep) = film_with(text, options, 1.0).unwrap();
    (f.pixel_bounds(), warnings(&rep), errors(&rep))
}

#[test]
fn defaults_and_quick() {
    let (f, rep) = film_with("", PbrtOptions::default(), 1.0).unwrap();
    assert_eq!(f.name(), "rgb");
    assert_eq!(f.full_resolution(), [1280, 720]);
    assert_eq!(f.pixel_bounds(), Bounds2i::new([0, 0], [1280, 720]));
    assert_eq!(f.filename(), "pbrt.exr");
    assert!((f.diagonal() - 0.035).abs() < 1e-7);
    assert_eq!(f.filter().name(), "gaussian");
    assert!(!f.uses_visible_surface());
    assert!(rep.diagnostics.is_empty());
    let quick = PbrtOptions { quick_render: true, ..PbrtOptions::default() };
    let (f, _) = film_with("Film \"rgb\" \"integer xresolution\" [6]", quick, 1.0).unwrap();
    assert_eq!(f.full_resolution(), [1, 180]);
    let outfile = PbrtOptions { image_file: Some("out.png".into()), ..PbrtOptions::default() };
    let (f, rep) = film_with("Film \"rgb\" \"string filename\" \"scene.exr\"", outfile, 1.0).unwrap();
    assert_eq!(f.filename(), "out.png");
    assert_eq!(
        warnings(&rep),
        vec!["Output filename supplied on command line, \"out.png\" will override filename provided in scene description file, \"scene.exr\".".to_string()]
    );
}

#[test]
fn crop_window_uses_ceil() {
    let film_text = |extra: &str| format!("Film \"rgb\" \"integer xresolution\" [10] \"integer yresolution\" [8] {extra}");
    // x: ⌈2.5⌉ = 3, ⌈7.5⌉ = 8; y: ⌈1⌉ = 1, ⌈4⌉ = 4.
    let (b, w, e) = bounds_of(&film_text("\"float cropwindow\" [0.25 0.75 0.125 0.5]"), PbrtOptions::default());
    assert_eq!(b, Bounds2i::new([3, 1], [8, 4]));
    assert_eq!(b.area(), 15);
    assert!(w.is_empty() && e.is_empty());
    // Corners in either order; values clamped to [0, 1].
    let (b, _, _) = bounds_of(&film_text("\"float cropwindow\" [0.75 0.25 0.5 0.125]"), PbrtOptions::default());
    assert_eq!(b, Bounds2i::new([3, 1], [8, 4]));
    let (b, _, _) = bounds_of(&film_text("\"float cropwindow\" [-0.5 2 0.0625 1]"), PbrtOptions::default());
    assert_eq!(b, Bounds2i::new([0, 1], [10, 8]));
    // The command line's window wins.
    let opt = PbrtOptions {
        crop_window: Some(Bounds2 { min: [0.5, 0.0], max: [1.0, 0.25] }),
        ..PbrtOptions::default()
    };
    let (b, w, _) = bounds_of(&film_text("\"float cropwindow\" [0 0.5 0 0.5]"), opt.clone());
    assert_eq!(b, Bounds2i::new([5, 0], [10, 2]));
    assert_eq!(w, vec!["Crop window supplied on command line will override crop window specified with Film.".to_string()]);
    // Out of [0, 1] on the command line: an error, then clamped.
    let opt = PbrtOptions {
        crop_window: Some(Bounds2 { min: [-0.5, 0.0], max: [0.5, 1.5] }),
        ..PbrtOptions::default()
    };
    let (b, _, e) = bounds_of(&film_text(""), opt);
    assert_eq!(b, Bounds2i::new([0, 0], [5, 8]));
    assert_eq!(
        e,
        vec!["Film crop window [ [ -0.5, 0 ] - [ 0.5, 1.5 ] ] is not in [0,1] range; did you mean to use \"pixelbounds\"? Clamping to valid range.".to_string()]
    );
    // Wrong count.
    let (b, _, e) = bounds_of(&film_text("\"float cropwindow\" [0 0.5 0]"), PbrtOptions::default());
    assert_eq!(b, Bounds2i::new([0, 0], [10, 8]));
    assert_eq!(e, vec!["3 values supplied for \"cropwindow\". Expected 4.".to_string()]);
}

#[test]
fn pixel_bounds_and_their_overrides() {
    let film_text = |extra: &str| format!("Film \"rgb\" \"integer xresolution\" [10] \"integer yresolution\" [8] {extra}");
    let (b, w, _) = bounds_of(&film_text("\"integer pixelbounds\" [2 7 1 5]"), PbrtOptions::default());
    assert_eq!((b, b.area()), (Bounds2i::new([2, 1], [7, 5]), 20));
    assert!(w.is_empty());
    let (b, w, _) = bounds_of(&film_text("\"integer pixelbounds\" [-3 4 6 20]"), PbrtOptions::default());
    assert_eq!(b, Bounds2i::new([0, 6], [4, 8]));
    assert_eq!(w, vec!["Supplied pixel bounds extend beyond image resolution. Clamping.".to_string()]);
    // Both in the scene: the crop window wins.
    let (b, w, _) = bounds_of(
        &film_text("\"integer pixelbounds\" [2 7 1 5] \"float cropwindow\" [0 0.5 0 0.5]"),
        PbrtOptions::default(),
    );
    assert_eq!(b, Bounds2i::new([0, 0], [5, 4]));
    assert_eq!(w, vec!["Both pixel bounds and crop window were specified. Using the crop window.".to_string()]);
    // --pixelbounds wins over the scene's crop window.
    let opt = PbrtOptions {
        pixel_bounds: Some(Bounds2 { min: [1, 2], max: [3, 6] }),
        ..PbrtOptions::default()
    };
    let (b, w, _) = bounds_of(&film_text("\"float cropwindow\" [0 0.5 0 0.5]"), opt.clone());
    assert_eq!(b, Bounds2i::new([1, 2], [3, 6]));
    assert_eq!(w, vec!["Ignoring \"cropwindow\" since pixel bounds were specified on the command line.".to_string()]);
    // --pixelbounds and --cropwindow: the crop window wins, with a warning.
    let opt = PbrtOptions {
        crop_window: Some(Bounds2 { min: [0.5, 0.5], max: [1.0, 1.0] }),
        ..opt
    };
    let (b, w, _) = bounds_of(&film_text(""), opt);
    assert_eq!(b, Bounds2i::new([5, 4], [10, 8]));
    assert_eq!(w, vec!["Both pixel bounds and crop window were specified. Using the crop window.".to_string()]);
    // Empty bounds are fatal.
    let err = film_with(&film_text("\"integer pixelbounds\" [3 3 0 8]"), PbrtOptions::default(), 1.0).unwrap_err();
    assert_eq!(err, "Degenerate pixel bounds provided to film: [ [ 3, 0 ] - [ 3, 8 ] ].");
}

#[test]
fn sample_bounds_grow_by_the_filter_radius() {
    let f = film("Film \"rgb\" \"integer xresolution\" [4] \"integer yresolution\" [3]\nPixelFilter \"box\" \"float xradius\" [1.5] \"float yradius\" [0.5]");
    let b = f.sample_bounds();
    assert_eq!((b.min, b.max), ([-1.0, 0.0], [5.0, 3.0]));
}

// ---------------------------------------------------------------------------
// Splats and threads

#[test]
fn splats_sum_to_their_rgb() {
    // Σₖ max(0, 2 − |k + δ|) over the integers is 4 = ∫ for any δ, so the
    // splat's filter weights over the pixels sum to the filter integral.
    let f = film("Film \"rgb\" \"integer xresolution\" [12] \"integer yresolution\" [12]\nPixelFilter \"triangle\"");
    let lambda = SampledWavelengths::sample_visible(0.4);
    let l = SampledSpectrum::new([0.5, 2.0, 1.0, 0.25]);
    let want = f.to_output_rgb(l, &lambda);
    for p in [Vec2::new(6.0, 6.0), Vec2::new(5.3, 7.9), Vec2::new(4.71, 5.02)] {
        for px in f.pixel_bounds().pixels() {
            f.reset_pixel(px);
        }
        f.add_splat(p, l, &lambda);
        let mut sum = [0.0f64; 3];
        for px in f.pixel_bounds().pixels() {
            let v = f.get_pixel_rgb(px, 2.0);
            for c in 0..3 {
                sum[c] += v[c] as f64;
            }
        }
        for c in 0..3 {
            assert!((sum[c] - 2.0 * want[c] as f64).abs() < 1e-4 * want[c].abs() as f64 + 1e-6, "{p}: {sum:?} vs 2 x {want:?}");
        }
    }
    // A splat past the edge only reaches the pixels inside.
    let f = film("Film \"rgb\" \"integer xresolution\" [2] \"integer yresolution\" [2]\nPixelFilter \"box\"");
    f.add_splat(Vec2::new(0.5, 0.5), l, &lambda);
    f.add_splat(Vec2::new(-3.0, 0.5), l, &lambda);
    assert_eq!(f.get_pixel_rgb([0, 0], 1.0), want);
    assert_eq!(f.get_pixel_rgb([1, 0], 1.0), [0.0; 3]);
}

/// Adds the same samples to every pixel of a 32×24 film through a pool of
/// `threads` threads (rows in parallel, each row's samples in order).
fn render_with_threads(name: &str, threads: usize) -> Vec<u32> {
    use rayon::prelude::*;
    let f = film(&format!(
        "Film \"{name}\" \"integer xresolution\" [32] \"integer yresolution\" [24] \"bool savefp16\" false"
    ));
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    pool.install(|| {
        (0..24).into_par_iter().for_each(|y| {
            for x in 0..32 {
                for s in 0..16 {
                    let u = ((x * 7 + y * 13 + s * 5) % 97) as f32 / 97.0;
                    let lambda = f.sample_wavelengths(u);
                    let l = SampledSpectrum::new([u, 1.0 - u, 0.3 + u * u, 0.7]);
                    let vs = VisibleSurface {
                        p: Vec3::new(x as f32, y as f32, u),
                        n: Vec3::Z,
                        ns: Vec3::Z,
                        uv: Vec2::new(u, 0.5),
                        albedo: SampledSpectrum::splat(0.5),
                        ..VisibleSurface::default()
                    };
                    f.add_sample([x, y], l, &lambda, Some(&vs), 0.25 + (s % 3) as f32);
                }
            }
        })
    });
    let im = f.get_image_reporting(&mut ImageMetadata::default(), 1.0, &mut Reporter::silent());
    im.f32_data().iter().map(|v| v.to_bits()).collect()
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    for name in ["rgb", "gbuffer", "spectral"] {
        let a = render_with_threads(name, 1);
        let b = render_with_threads(name, 4);
        assert_eq!(a, b, "{name}");
        assert!(a.iter().any(|&v| v != 0));
    }
}

// ---------------------------------------------------------------------------
// G-buffer

/// A camera at (0, 0, 5) looking at the origin, y up (pbrt's camera looks
/// down +z; LookAt's right axis is up × dir = (−1, 0, 0)). In the default
/// rendering space (cameraworld) render = world − eye.
const CAMERA: &str = "LookAt 0 0 5  0 0 0  0 1 0\nCamera \"perspective\"";

#[test]
fn gbuffer_geometry_in_camera_and_world_space() {
    let eye = Vec3::new(0.0, 0.0, 5.0);
    let vs = VisibleSurface {
        p: Vec3::new(1.0, 0.0, 0.0) - eye,
        n: Vec3::new(0.0, 0.0, 1.0),
        ns: Vec3::new(0.6, 0.0, 0.8),
        uv: Vec2::new(0.25, 0.75),
        time: 0.5,
        dpdx: Vec3::new(0.1, 0.0, 0.3),
        dpdy: Vec3::new(0.0, 0.2, -0.4),
        albedo: SampledSpectrum::splat(0.5),
    };
    // (name, P, N, Ns, dzdx, dzdy)
    let cases = [
        ("camera", [-1.0, 0.0, 5.0], [0.0, 0.0, -1.0], [-0.6, 0.0, -0.8], 0.3, 0.4),
        ("world", [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.6, 0.0, 0.8], 0.3, 0.4),
    ];
    for (cs, p, n, ns, dzdx, dzdy) in cases {
        let f = film(&format!(
            "{CAMERA}\nFilm \"gbuffer\" \"integer xresolution\" [1] \"integer yresolution\" [1] \"string coordinatesystem\" \"{cs}\" \"string filename\" \"g.exr\""
        ));
        assert!(f.uses_visible_surface());
        for i in 0..512 {
            let lambda = f.sample_wavelengths((i as f32 + 0.5) / 512.0);
            f.add_sample([0, 0], SampledSpectrum::splat(1.0), &lambda, Some(&vs), 1.0);
        }
        let im = f.get_image_reporting(&mut ImageMetadata::default(), 1.0, &mut Reporter::silent());
        let names: Vec<&str> = im.channel_names().iter().map(String::as_str).collect();
        assert_eq!(
            names,
            [
                "R", "G", "B", "Albedo.R", "Albedo.G", "Albedo.B", "P.X", "P.Y", "P.Z", "dzdx", "dzdy", "N.X", "N.Y",
                "N.Z", "Ns.X", "Ns.Y", "Ns.Z", "u", "v", "Variance.R", "Variance.G", "Variance.B",
                "RelativeVariance.R", "RelativeVariance.G", "RelativeVariance.B",
            ]
        );
        let ch = |name: &str| {
            let d = im.get_channel_desc(&[name]).unwrap();
            im.get_channel([0, 0], d.offset[0], pbrt::image::WrapMode::Clamp.into())
        };
        // Half precision: 2^-11 relative.
        let close = |a: f32, b: f32, what: &str| assert!((a - b).abs() <= 2e-3 * b.abs().max(1.0), "{cs} {what}: {a} vs {b}");
        for (k, axis) in ["X", "Y", "Z"].iter().enumerate() {
            close(ch(&format!("P.{axis}")), p[k], "P");
            close(ch(&format!("N.{axis}")), n[k], "N");
            close(ch(&format!("Ns.{axis}")), ns[k], "Ns");
        }
        close(ch("dzdx"), dzdx, "dzdx");
        close(ch("dzdy"), dzdy, "dzdy");
        close(ch("u"), 0.25, "u");
        close(ch("v"), 0.75, "v");
        // rho 0.5 under the colour space's illuminant is grey 0.5.
        for c in ["Albedo.R", "Albedo.G", "Albedo.B"] {
            assert!((ch(c) - 0.5).abs() < 0.005, "{cs} {c}: {}", ch(c));
        }
    }
}

#[test]
fn gbuffer_averages_and_variance() {
    let f = film("Film \"gbuffer\" \"integer xresolution\" [1] \"integer yresolution\" [1] \"string coordinatesystem\" \"world\" \"string filename\" \"g.exr\" \"bool savefp16\" false");
    let lambda = SampledWavelengths::sample_visible(0.37);
    let base = SampledSpectrum::new([0.4, 0.9, 0.2, 0.6]);
    let ks = [1.0f32, 2.0, 3.0, 4.0, 10.0];
    let ws = [0.5f32, 1.0, 2.0, 1.5, 0.25];
    let mut vs = VisibleSurface { albedo: SampledSpectrum::splat(0.0), ..VisibleSurface::default() };
    for (i, (&k, &w)) in ks.iter().zip(&ws).enumerate() {
        vs.uv = Vec2::new(i as f32, 1.0);
        vs.p = Vec3::new(0.0, 2.0 * i as f32, 0.0);
        f.add_sample([0, 0], base * k, &lambda, Some(&vs), w);
    }
    // A sample that hits nothing counts in RGB, not in the G-buffer.
    f.add_sample([0, 0], base * 1000.0, &lambda, None, 3.0);
    let im = f.get_image_reporting(&mut ImageMetadata::default(), 1.0, &mut Reporter::silent());
    let ch = |name: &str| {
        let d = im.get_channel_desc(&[name]).unwrap();
        im.get_channel([0, 0], d.offset[0], pbrt::image::WrapMode::Clamp.into()) as f64
    };
    let wsum: f64 = ws.iter().map(|&w| w as f64).sum();
    let u_mean: f64 = ws.iter().enumerate().map(|(i, &w)| i as f64 * w as f64).sum::<f64>() / wsum;
    assert!((ch("u") - u_mean).abs() < 1e-5 && (ch("v") - 1.0).abs() < 1e-6);
    assert!((ch("P.Y") - 2.0 * u_mean).abs() < 1e-5);
    // Unweighted sample variance of the k's: mean 4, s² = 12.5. For each
    // channel c, RGB_c = s_c k, so RelVar² / Var = s² / mean² whatever s_c.
    let k_ratio = 12.5 / 16.0;
    for c in ["R", "G", "B"] {
        let (var, rel) = (ch(&format!("Variance.{c}")), ch(&format!("RelativeVariance.{c}")));
        assert!(var > 0.0);
        assert!((rel * rel / var - k_ratio).abs() < 1e-4, "{c}: {var} {rel}");
    }
}

#[test]
fn gbuffer_and_spectral_need_exr() {
    let err = film_with("Film \"gbuffer\" \"string filename\" \"g.png\"", PbrtOptions::default(), 1.0).unwrap_err();
    assert_eq!(err, "g.png: EXR is the only format supported by the GBufferFilm.");
    let err = film_with("Film \"spectral\" \"string filename\" \"s.pfm\"", PbrtOptions::default(), 1.0).unwrap_err();
    assert_eq!(err, "s.pfm: EXR is the only output format supported by the SpectralFilm.");
    let err = film_with("Film \"gbuffer\" \"string coordinatesystem\" \"screen\"", PbrtOptions::default(), 1.0).unwrap_err();
    assert_eq!(err, "screen: unknown coordinate system for GBufferFilm. (Expecting \"camera\" or \"world\".)");
    assert!(film_with("Film \"gbuffer\" \"string filename\" \"G.EXR\"", PbrtOptions::default(), 1.0).is_ok());
}

#[test]
fn creation_errors() {
    let e = |t: &str| film_with(t, PbrtOptions::default(), 1.0).unwrap_err();
    assert_eq!(e("Film \"spectrum\""), "spectrum: film type unknown.");
    assert_eq!(e("Film \"rgb\" \"string sensor\" \"leica_m\""), "leica_m: unknown sensor type");
    assert_eq!(e("Film \"rgb\" \"integer nbuckets\" [4]"), "\"nbuckets\": unused parameter.");
    assert!(e("Film \"spectral\" \"float lambdamin\" [300]")
        .starts_with("Unfortunately pbrt must be recompiled to render wavelengths beyond the [360,830] range ([300,830] was specified)."));
    assert!(e("Film \"spectral\" \"integer nbuckets\" [0]").contains("nbuckets"));
}

// ---------------------------------------------------------------------------
// Sensors

/// `Σ_λ a·b·c` over 360..=830 nm in f64.
fn sum3(a: &impl SpectrumFn, b: &impl SpectrumFn, c: &impl SpectrumFn) -> f64 {
    (360..=830).map(|l| a.eval(l as f32) as f64 * b.eval(l as f32) as f64 * c.eval(l as f32) as f64).sum()
}

#[test]
fn camera_sensor_matrix_is_the_least_squares_fit() {
    let one = |_: f32| 1.0f32;
    for (sensor, wb) in [("canon_eos_5d_mkiv", 6500.0), ("nikon_d850", 5000.0), ("sony_ilce_9", 3200.0)] {
        let f = film(&format!("Film \"rgb\" \"string sensor\" \"{sensor}\" \"float whitebalance\" [{wb}]"));
        let m = f.sensor().xyz_from_sensor_rgb;
        let curves: Vec<&Spectrum> = ["r", "g", "b"].iter().map(|c| named::get(&format!("{sensor}_{c}")).unwrap()).collect();
        let illum = daylight(wb);
        let out = RgbColorSpace::srgb();
        let g_white = sum3(&illum, curves[1], &one);
        let scale = sum3(&illum, cie::y(), &one) / g_white;
        let out_g = sum3(&*out.illuminant, cie::y(), &one);
        let mut normal = [[0.0f64; 3]; 3];
        let mut size = 0.0f64;
        for s in named::swatch_reflectances() {
            let a: Vec<f64> = curves.iter().map(|c| sum3(*c, s, &illum) / g_white).collect();
            let b: Vec<f64> = [cie::x(), cie::y(), cie::z()].iter().map(|c| sum3(*c, s, &*out.illuminant) / out_g * scale).collect();
            let fit: Vec<f64> = (0..3).map(|i| (0..3).map(|j| m.m[i][j] as f64 * a[j]).sum()).collect();
            for i in 0..3 {
                for k in 0..3 {
                    normal[i][k] += a[i] * (fit[k] - b[k]);
                }
                size += a[i] * b[i];
            }
        }
        // Aᵀ(AMᵀ − B) = 0 at the least-squares solution (to f32 rounding).
        for row in normal {
            for v in row {
                assert!(v.abs() < 1e-4 * size, "{sensor}: normal equations residual {v} (scale {size})");
            }
        }
    }
}

#[test]
fn camera_sensor_white_is_neutral() {
    // A perfect reflector under the balancing illuminant is (nearly) grey
    // in the output space; unbalanced it is visibly coloured.
    let white = |wb: f32, sensor: &str| {
        let f = film(&format!("Film \"rgb\" \"string sensor\" \"{sensor}\" \"float whitebalance\" [{wb}] \"integer xresolution\" [1] \"integer yresolution\" [1]"));
        let d = Spectrum::DenselySampled(daylight(wb));
        let scale = 1.0 / spectrum_to_photometric(&d);
        add_spectrum(&f, [0, 0], &d, scale, 4096);
        f.get_pixel_rgb([0, 0], 1.0)
    };
    for sensor in ["canon_eos_100d", "sony_ilce_7rm3"] {
        let rgb = white(6500.0, sensor);
        let g = rgb[1];
        assert!((rgb[0] / g - 1.0).abs() < 0.02 && (rgb[2] / g - 1.0).abs() < 0.02, "{sensor}: {rgb:?}");
    }
    // cie1931 white-balanced for 3000 K maps that illuminant to the output
    // white (von Kries adapts the source white to the target exactly).
    let f = film("Film \"rgb\" \"float whitebalance\" [3000] \"integer xresolution\" [1] \"integer yresolution\" [1]");
    let d = Spectrum::DenselySampled(daylight(3000.0));
    add_spectrum(&f, [0, 0], &d, 1.0 / spectrum_to_photometric(&d), 8192);
    let rgb = f.get_pixel_rgb([0, 0], 1.0);
    assert!((rgb[0] / rgb[1] - 1.0).abs() < 0.01 && (rgb[2] / rgb[1] - 1.0).abs() < 0.01, "{rgb:?}");
    // Without balancing, 3000 K is orange.
    let f = film("Film \"rgb\" \"integer xresolution\" [1] \"integer yresolution\" [1]");
    add_spectrum(&f, [0, 0], &d, 1.0 / spectrum_to_photometric(&d), 1024);
    let rgb = f.get_pixel_rgb([0, 0], 1.0);
    assert!(rgb[0] > 1.3 * rgb[1] && rgb[2] < 0.7 * rgb[1], "{rgb:?}");
    assert!(PixelSensor::create_default().xyz_from_sensor_rgb.is_identity());
}

// ---------------------------------------------------------------------------
// Files

fn metadata() -> ImageMetadata {
    ImageMetadata {
        render_time_seconds: Some(12.5),
        camera_from_world: Some(Matrix4::from_row_major(&[
            1.0, 0.5, 0.0, 2.0, 0.0, 1.0, 0.0, -3.25, 0.0, 0.0, 1.0, 8.0, 0.0, 0.0, 0.0, 1.0,
        ])),
        ndc_from_world: Some(Matrix4::from_row_major(&[
            2.0, 0.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0, 1.0, -0.5, 0.0, 0.0, 1.0, 0.0,
        ])),
        samples_per_pixel: Some(64),
        mse: Some(0.25),
        ..ImageMetadata::default()
    }
}

const OPENEXR_COMMON: &str = r#"
import sys, numpy as np, OpenEXR
f = OpenEXR.File(sys.argv[1], separate_channels=True)
h = f.header()
ch = f.channels()
def check(c, msg):
    if not c:
        print(msg); sys.exit(1)
check(abs(h["renderTimeSeconds"] - 12.5) < 1e-6, "renderTimeSeconds %r" % h.get("renderTimeSeconds"))
check(h["samplesPerPixel"] == 64, "samplesPerPixel")
check(abs(h["MSE"] - 0.25) < 1e-7, "MSE")
check(np.array_equal(np.asarray(h["worldToCamera"]), np.array([[1, .5, 0, 2], [0, 1, 0, -3.25], [0, 0, 1, 8], [0, 0, 0, 1]], dtype=np.float32)), "worldToCamera %r" % h["worldToCamera"])
check(np.array_equal(np.asarray(h["worldToNDC"]), np.array([[2, 0, 0, 0], [0, 2, 0, 0], [0, 0, 1, -.5], [0, 0, 1, 0]], dtype=np.float32)), "worldToNDC")
"#;

#[test]
fn rgb_exr_with_metadata() {
    let dir = tmp_dir("rgb");
    let out = file_text(&dir, "crop.exr");
    let f = film(&format!(
        "ColorSpace \"rec2020\"\nFilm \"rgb\" \"integer xresolution\" [8] \"integer yresolution\" [6] \"integer pixelbounds\" [2 6 1 4] \"string filename\" \"{out}\""
    ));
    let (s, scale) = illuminant([0.1, 0.2, 0.3], NamedColorSpace::Rec2020);
    for p in f.pixel_bounds().pixels() {
        add_spectrum(&f, p, &s, scale * (1.0 + p[0] as f32), 16);
    }
    f.write_image_reporting(&metadata(), 1.0, &mut Reporter::silent()).unwrap();
    let read = pbrt::image::read(Path::new(&out)).unwrap();
    let (im, md) = (read.image, read.metadata);
    assert_eq!(im.format(), PixelFormat::Half);
    assert_eq!(im.resolution(), [4, 3]);
    // EXR stores channels sorted by name; readers return them so.
    assert_eq!(im.channel_names(), ["B", "G", "R"]);
    assert_eq!(md.pixel_bounds, Some(Bounds2i::new([2, 1], [6, 4])));
    assert_eq!(md.full_resolution, Some([8, 6]));
    assert_eq!(md.render_time_seconds, Some(12.5));
    assert_eq!(md.samples_per_pixel, Some(64));
    assert_eq!(md.mse, Some(0.25));
    assert_eq!(md.camera_from_world, metadata().camera_from_world);
    assert_eq!(md.ndc_from_world, metadata().ndc_from_world);
    assert_eq!(md.get_color_space().named_space(), Some(NamedColorSpace::Rec2020));
    let rgb = im.get_channel_desc(&["R", "G", "B"]).unwrap();
    for p in f.pixel_bounds().pixels() {
        let want = f.get_pixel_rgb(p, 1.0);
        for (&c, w) in rgb.offset.iter().zip(want) {
            let got = im.get_channel([p[0] - 2, p[1] - 1], c, pbrt::image::WrapMode::Clamp.into());
            assert!((got - w).abs() <= 1e-3 * w.abs(), "{p:?}: {got} vs {w}");
        }
    }
    check_with_openexr(
        Path::new(&out),
        &format!(
            "{OPENEXR_COMMON}
check(sorted(ch) == ['B', 'G', 'R'], 'channels %r' % sorted(ch))
check(all(ch[n].pixels.dtype == np.float16 for n in ch), 'not half')
check(ch['R'].pixels.shape == (3, 4), 'shape %r' % (ch['R'].pixels.shape,))
dw = h['dataWindow']; check(list(dw[0]) == [2, 1] and list(dw[1]) == [5, 3], 'dataWindow %r' % (dw,))
sw = h['displayWindow']; check(list(sw[0]) == [0, 0] and list(sw[1]) == [7, 5], 'displayWindow %r' % (sw,))
check(np.allclose(h['chromaticities'][:6], (0.708, 0.292, 0.170, 0.797, 0.131, 0.046), atol=1e-4), 'chromaticities %r' % (h['chromaticities'],))
"
        ),
    );
}

/// `S0.<centre>nm` names by integer arithmetic: the centres
/// `lo + (hi − lo)(i + ½)/n` in units of 1e-4 nm (exact for these ranges),
/// rounded half to even to 1e-3 nm as C's `%.3f` rounds exact ties.
fn spectral_names(lo: i64, hi: i64, n: i64) -> Vec<String> {
    (0..n)
        .map(|i| {
            let num = (lo * 2 * n + (hi - lo) * (2 * i + 1)) * 10_000;
            assert_eq!(num % (2 * n), 0, "centre not exact in 1e-4 nm");
            let t = num / (2 * n); // 1e-4 nm
            let (q, r) = (t / 10, t % 10);
            let q = if r > 5 || (r == 5 && q % 2 == 1) { q + 1 } else { q };
            format!("S0.{},{:03}nm", q / 1000, q % 1000)
        })
        .collect()
}

#[test]
fn spectral_exr_layout() {
    let dir = tmp_dir("spectral");
    let out = file_text(&dir, "s.exr");
    let f = film(&format!(
        "Film \"spectral\" \"integer xresolution\" [3] \"integer yresolution\" [2] \"string filename\" \"{out}\""
    ));
    let Film::Spectral(sf) = &f else { panic!() };
    let expected = spectral_names(360, 830, 16);
    // The example in the spec (§3.4).
    assert_eq!(expected[0], "S0.374,688nm");
    let mut want = vec!["R".to_string(), "G".to_string(), "B".to_string()];
    want.extend(expected.iter().cloned());
    assert_eq!(sf.channel_names(), want);
    let (s, scale) = illuminant([0.3, 0.3, 0.3], NamedColorSpace::Srgb);
    for p in f.pixel_bounds().pixels() {
        add_spectrum(&f, p, &s, scale, 64);
    }
    let mut md = metadata();
    f.write_image_reporting(&md, 1.0, &mut Reporter::silent()).unwrap();
    let read = pbrt::image::read(Path::new(&out)).unwrap();
    let mut names: Vec<String> = read.image.channel_names().to_vec();
    names.sort();
    let mut sorted_want = want.clone();
    sorted_want.sort();
    assert_eq!(names, sorted_want);
    assert_eq!(read.metadata.strings.get("spectralLayoutVersion").map(String::as_str), Some("1.0"));
    assert_eq!(read.metadata.strings.get("emissiveUnits").map(String::as_str), Some("W.m^-2.sr^-1"));
    let _ = f.get_image_reporting(&mut md, 1.0, &mut Reporter::silent());
    assert_eq!(md.full_resolution, Some([3, 2]));
    check_with_openexr(
        Path::new(&out),
        &format!(
            "{OPENEXR_COMMON}
centres = [360 + (830 - 360) * (i + 0.5) / 16 for i in range(16)]
want = ['R', 'G', 'B'] + ['S0.' + ('%.3f' % c).replace('.', ',') + 'nm' for c in centres]
check(sorted(ch) == sorted(want), 'channels %r' % sorted(ch))
check(h['spectralLayoutVersion'] == '1.0', 'spectralLayoutVersion %r' % h.get('spectralLayoutVersion'))
check(h['emissiveUnits'] == 'W.m^-2.sr^-1', 'emissiveUnits')
check(all(ch[n].pixels.dtype == np.float16 for n in ch), 'not half')
"
        ),
    );
    // Other ranges.
    let f = film("Film \"spectral\" \"integer nbuckets\" [3] \"float lambdamin\" [400] \"float lambdamax\" [700] \"integer xresolution\" [1] \"integer yresolution\" [1]");
    let Film::Spectral(sf) = &f else { panic!() };
    assert_eq!(sf.channel_names()[3..], spectral_names(400, 700, 3)[..]);
}

#[test]
fn gbuffer_exr_channels() {
    let dir = tmp_dir("gbuffer");
    let out = file_text(&dir, "g.exr");
    let f = film(&format!(
        "{CAMERA}\nFilm \"gbuffer\" \"integer xresolution\" [2] \"integer yresolution\" [2] \"string filename\" \"{out}\""
    ));
    let lambda = SampledWavelengths::sample_visible(0.5);
    let vs = VisibleSurface { n: Vec3::Z, ns: Vec3::Z, albedo: SampledSpectrum::splat(0.5), ..VisibleSurface::default() };
    f.add_sample([1, 1], SampledSpectrum::splat(1.0), &lambda, Some(&vs), 1.0);
    f.write_image_reporting(&metadata(), 1.0, &mut Reporter::silent()).unwrap();
    let read = pbrt::image::read(Path::new(&out)).unwrap();
    assert_eq!(read.image.n_channels(), 25);
    check_with_openexr(
        Path::new(&out),
        &format!(
            "{OPENEXR_COMMON}
want = ['R', 'G', 'B', 'Albedo.R', 'Albedo.G', 'Albedo.B', 'P.X', 'P.Y', 'P.Z', 'dzdx', 'dzdy', 'N.X', 'N.Y', 'N.Z',
        'Ns.X', 'Ns.Y', 'Ns.Z', 'u', 'v', 'Variance.R', 'Variance.G', 'Variance.B', 'RelativeVariance.R',
        'RelativeVariance.G', 'RelativeVariance.B']
check(sorted(ch) == sorted(want), 'channels %r' % sorted(ch))
check(ch['N.Z'].pixels[1, 1] == -1.0 and ch['N.Z'].pixels[0, 0] == 0.0, 'N.Z %r' % ch['N.Z'].pixels)
"
        ),
    );
}

#[test]
fn other_formats_by_extension() {
    let dir = tmp_dir("formats");
    for ext in ["png", "pfm"] {
        let out = file_text(&dir, &format!("x.{ext}"));
        let f = film(&format!(
            "Film \"rgb\" \"integer xresolution\" [3] \"integer yresolution\" [2] \"string filename\" \"{out}\""
        ));
        let (s, scale) = illuminant([0.5, 0.25, 0.125], NamedColorSpace::Srgb);
        add_spectrum(&f, [0, 0], &s, scale, 256);
        f.write_image_reporting(&ImageMetadata::default(), 1.0, &mut Reporter::silent()).unwrap();
        let read = pbrt::image::read(Path::new(&out)).unwrap();
        assert_eq!(read.image.resolution(), [3, 2], "{ext}");
    }
    let f = film(&format!("Film \"rgb\" \"string filename\" \"{}\"", file_text(&dir, "x.bogus")));
    assert!(f.write_image_reporting(&ImageMetadata::default(), 1.0, &mut Reporter::silent()).is_err());
}
