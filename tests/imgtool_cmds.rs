//! `imgtool` assemble, average, bloom, cat, makeemitters, makeequiarea,
//! scalenormalmap, splitn, whitebalance and the OptiX stubs, driven through
//! `pbrt::tools::imgtool::main` with in-memory streams and temporary
//! folders. Expected values come from independent computations here
//! (direct 2D convolution, means in f64, closed-form sphere integrals, the
//! published sRGB matrix and CIE chromaticities, the documented output
//! formats), never from the commands' own output.

use std::path::Path;

use pbrt::color::RgbColorSpace;
use pbrt::image::{Image, ImageMetadata, WrapMode};
use pbrt::scene::builder::BasicSceneBuilder;
use pbrt::scene::options::PbrtOptions;
use pbrt::scene::parser::parse_string;
use pbrt::util::bounds::Bounds2i;
use pbrt::util::error::Reporter;

mod common;
use common::{run, s};

fn temp_dir() -> common::TestDir {
    common::temp_dir("imgtool-cmds")
}

/// A small deterministic generator (64-bit LCG, top bits) for test data.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f32 {
        self.0 = self.0.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
}

fn float_image(w: i32, h: i32, names: &[&str], mut f: impl FnMut(i32, i32, usize) -> f32) -> Image {
    let nc = names.len();
    let mut data = Vec::with_capacity((w * h) as usize * nc);
    for y in 0..h {
        for x in 0..w {
            for c in 0..nc {
                data.push(f(x, y, c));
            }
        }
    }
    Image::from_f32(data, [w, h], names).unwrap()
}

fn write_image(path: &Path, image: &Image, metadata: &ImageMetadata) {
    pbrt::image::write(image, metadata, path).unwrap_or_else(|e| panic!("writing {}: {e}", path.display()));
}

fn read_image(path: &Path) -> pbrt::image::ImageAndMetadata {
    pbrt::image::read(path).unwrap_or_else(|e| panic!("reading {}: {e}", path.display()))
}

/// Channel `c` of pixel (x, y); for an image with R, G, B channels, `c`
/// counts R, G, B by name (EXR files store channels sorted by name, so a
/// file read back has them as B, G, R).
fn px(im: &Image, x: i32, y: i32, c: usize) -> f32 {
    let c = match im.get_channel_desc(RGB) {
        Ok(d) if c < 3 => d.offset[c],
        _ => c,
    };
    im.get_channel([x, y], c, WrapMode::Clamp.into())
}

const RGB: &[&str] = &["R", "G", "B"];

// ---------------------------------------------------------------------------
// Usage, help and the commands that need no files

#[test]
fn help_lists_each_command_with_pbrt_usage_lines() {
    for (cmd, usage) in [
        ("assemble", "usage: imgtool assemble [options] <filenames...>"),
        ("average", "usage: imgtool average [options] <filename base>"),
        ("bloom", "usage: imgtool bloom [options] <filename>"),
        ("cat", "usage: imgtool cat [options] <filename>"),
        ("makeemitters", "usage: imgtool makeemitters [options] <filename>"),
        ("makeequiarea", "usage: imgtool makeequiarea [options] <filename>"),
        ("scalenormalmap", "usage: imgtool scalenormalmap [options] <filename>"),
        ("splitn", "usage: imgtool splitn [options] <filenames>"),
        ("whitebalance", "usage: imgtool whitebalance [options] <filename>"),
        ("denoise-optix", "usage: imgtool denoise-optix [options] <filename>"),
        ("scale-optix", "usage: imgtool scale-optix [options] <filename>"),
    ] {
        let r = run(&["help", cmd]);
        assert_eq!(r.code, 0, "{cmd}");
        assert!(r.err.starts_with(&format!("{usage}\n\noptions:\n")), "{cmd}: {}", r.err);
    }
    let r = run(&["help", "bloom"]);
    assert!(r.err.contains(
        "    --width <w>        Width of Gaussian used to generate bloom images.\n                       Default: 15\n"
    ));
}

#[test]
fn usage_errors_print_pbrt_messages_and_exit_1() {
    for (args, msg) in [
        (&["assemble"][..], "imgtool assemble: no filenames provided to \"assemble\"?"),
        (&["assemble", "a.exr"][..], "imgtool assemble: --outfile not provided for \"assemble\""),
        (&["assemble", "--bogus", "a.exr"][..], "imgtool assemble: --bogus: unknown command flag"),
        (&["assemble", "--outfile", "o.exr", "a.png"][..], "only EXR images include the image bounding boxes"),
        (&["average", "x"][..], "imgtool average: must provide --outfile."),
        (&["average", "--outfile", "o.exr"][..], "imgtool average: must provide base filename."),
        (&["average", "a", "b"][..], "imgtool average: b: unknown argument"),
        (&["bloom", "in.exr"][..], "imgtool bloom: --outfile must be specified"),
        (&["bloom", "--outfile", "o.exr"][..], "imgtool bloom: input filename must be specified"),
        (&["bloom", "--outfile", "o.exr", "--width", "x", "in.exr"][..], "invalid value \"x\" for --width argument"),
        (&["cat"][..], "imgtool cat: no filenames provided to \"cat\"?"),
        (&["makeemitters"][..], "imgtool makeemitters: missing image filename"),
        (&["makeemitters", "a", "b"][..], "imgtool makeemitters: multiple input filenames provided."),
        (&["makeemitters", "--downsample", "0", "a"][..], "--downsample must be at least 1"),
        (&["makeequiarea", "in.exr"][..], "imgtool makeequiarea: output image filename must be provided."),
        (&["makeequiarea", "--outfile", "o.exr"][..], "imgtool makeequiarea: input image filename must be provided."),
        (&["scalenormalmap", "--outfile", "o.exr"][..], "imgtool scalenormalmap: Must provide base filename."),
        (&["splitn"][..], "imgtool splitn: no filenames provided to \"splitn\"?"),
        (&["splitn", "a.exr"][..], "imgtool splitn: --outfile not provided for \"splitn\""),
        (
            &["splitn", "--outfile", "o.exr", "--crop", "1,2,3", "a.exr"][..],
            "imgtool splitn: 2 values not provided to --crop",
        ),
        (
            &["whitebalance", "--outfile", "o.exr", "in.exr"][..],
            "must provide one of --illuminant, --primaries, or --temperature",
        ),
        (
            &["whitebalance", "--outfile", "o.exr", "--illuminant", "A", "--temperature", "5000", "in.exr"][..],
            "can only provide one of --illuminant, --primaries, --temperature",
        ),
        (&["denoise-optix", "in.exr"][..], "imgtool denoise-optix: output image filename must be provided."),
        (&["scale-optix", "--outfile", "o.exr"][..], "imgtool scale-optix: input image filename must be provided."),
    ] {
        let r = run(args);
        assert_eq!(r.code, 1, "{args:?}: {}", r.err);
        assert!(r.err.contains(msg), "{args:?}: expected {msg:?} in {:?}", r.err);
        assert!(r.err.contains("usage: imgtool "), "{args:?}: {}", r.err);
    }
}

#[test]
fn optix_commands_say_optix_is_missing() {
    for cmd in ["denoise-optix", "scale-optix"] {
        let r = run(&[cmd, "--outfile", "o.exr", "in.exr"]);
        assert_eq!(r.code, 1);
        assert!(r.err.starts_with("Error: ") && r.err.contains("no NVIDIA OptiX"), "{}", r.err);
        assert!(r.out.is_empty());
    }
}

// ---------------------------------------------------------------------------
// cat

/// Values whose shortest round-trip text and C `%f` text are known.
const KNOWN: [(f32, &str, &str); 8] = [
    (0.5, "0.5", "0.500000"),
    (1.25, "1.25", "1.250000"),
    (-3.0, "-3", "-3.000000"),
    (100.0, "100", "100.000000"),
    (0.1, "0.1", "0.100000"),
    (2.0e-7, "2e-7", "0.000000"),
    (0.0, "0", "0.000000"),
    (1.5e9, "1.5e9", "1500000000.000000"),
];

#[test]
fn cat_prints_pixels_in_pixel_bounds_coordinates() {
    let dir = temp_dir();
    let file = dir.join("cat.exr");
    // 2 x 2 pixels, 2 channels, value index (2 (y·2 + x) + c) mod 8.
    let idx = |x: i32, y: i32, c: usize| (2 * (y * 2 + x) as usize + c) % 8;
    let im = float_image(2, 2, &["A", "B"], |x, y, c| KNOWN[idx(x, y, c)].0);
    let md = ImageMetadata {
        pixel_bounds: Some(Bounds2i::new([10, 20], [12, 22])),
        full_resolution: Some([30, 30]),
        ..Default::default()
    };
    write_image(&file, &im, &md);

    let r = run(&["cat", s(&file)]);
    assert_eq!(r.code, 0, "{}", r.err);
    let mut expected = String::new();
    for y in 0..2 {
        for x in 0..2 {
            expected += &format!("({}, {}): {},{}\n", 10 + x, 20 + y, KNOWN[idx(x, y, 0)].1, KNOWN[idx(x, y, 1)].1);
        }
    }
    assert_eq!(r.out, expected);

    let r = run(&["cat", "--csv", s(&file)]);
    let csv: String = expected.lines().map(|l| format!("{}\n", l.split_once(": ").unwrap().1)).collect();
    assert_eq!(r.out, csv);

    // --sort: by channel average (0.875, 48.5, 0.05, 7.5e8 for the four
    // pixels in raster order).
    let r = run(&["cat", "--sort", s(&file)]);
    let lines: Vec<&str> = expected.lines().collect();
    let sorted: String = [2, 0, 1, 3].iter().map(|&i| format!("{}\n", lines[i])).collect();
    assert_eq!(r.out, sorted);

    // --sort with --csv is refused when the file is reached.
    let r = run(&["cat", "--sort", "--csv", s(&file)]);
    assert_eq!(r.code, 1);
    assert_eq!(r.err, "imgtool: --sort and --csv don't make sense to use together.\n");
    // Toggles: given twice, a flag is off again.
    let r = run(&["cat", "--csv", "--csv", s(&file)]);
    assert_eq!(r.out, expected);
}

#[test]
fn cat_list_prints_c_fixed_rows() {
    let dir = temp_dir();
    let file = dir.join("list.exr");
    let im = float_image(4, 2, &["Y"], |x, y, _| KNOWN[(y * 4 + x) as usize].0);
    write_image(&file, &im, &ImageMetadata::default());
    let r = run(&["cat", "--list", s(&file)]);
    assert_eq!(r.code, 0, "{}", r.err);
    let row = |y: usize| KNOWN[4 * y..4 * y + 4].iter().map(|k| format!("{} ", k.2)).collect::<String>();
    assert_eq!(r.out, format!("{}\n{}\n", row(0), row(1)));

    let rgb = dir.join("rgb.exr");
    write_image(&rgb, &float_image(2, 2, RGB, |_, _, _| 1.0), &ImageMetadata::default());
    let r = run(&["cat", "--list", s(&rgb)]);
    assert_eq!(r.code, 1);
    assert!(r.err.contains("one-channel"), "{}", r.err);
}

// ---------------------------------------------------------------------------
// assemble

#[test]
fn assemble_of_crop_tiles_equals_the_full_image() {
    let dir = temp_dir();
    let (w, h) = (37, 23);
    let mut rng = Lcg(7);
    let vals: Vec<f32> = (0..w * h * 3).map(|_| rng.next() * 4.0 - 1.0).collect();
    let full = Image::from_f32(vals.clone(), [w, h], RGB).unwrap();
    let cs = RgbColorSpace::rec2020();
    // Four tiles covering the image exactly.
    let tiles = [
        Bounds2i::new([0, 0], [20, 10]),
        Bounds2i::new([20, 0], [37, 10]),
        Bounds2i::new([0, 10], [11, 23]),
        Bounds2i::new([11, 10], [37, 23]),
    ];
    let mut files = Vec::new();
    for (i, b) in tiles.iter().enumerate() {
        let d = b.diagonal();
        let tile = float_image(d[0], d[1], RGB, |x, y, c| px(&full, x + b.min[0], y + b.min[1], c));
        let md = ImageMetadata {
            pixel_bounds: Some(*b),
            full_resolution: Some([w, h]),
            color_space: Some(cs),
            samples_per_pixel: Some(16),
            ..Default::default()
        };
        let f = dir.join(format!("tile{i}.exr"));
        write_image(&f, &tile, &md);
        files.push(f);
    }
    let out = dir.join("full.exr");
    let mut args = vec!["assemble", "--outfile", s(&out)];
    args.extend(files.iter().map(|f| s(f)));
    let r = run(&args);
    assert_eq!(r.code, 0, "{}", r.err);
    assert!(r.err.is_empty(), "{}", r.err);
    let got = read_image(&out);
    assert_eq!(got.image.resolution(), [w, h]);
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                assert_eq!(px(&got.image, x, y, c), px(&full, x, y, c), "({x}, {y}) channel {c}");
            }
        }
    }
    assert!(std::ptr::eq(got.metadata.get_color_space(), cs) || *got.metadata.get_color_space() == *cs);
    assert_eq!(got.metadata.samples_per_pixel, None, "only the colour space is kept");
}

#[test]
fn assemble_reports_overlaps_holes_and_mismatches() {
    let dir = temp_dir();
    let (w, h) = (10, 8);
    let tile = |name: &str, b: Bounds2i, full_res: [i32; 2], v: f32| {
        let d = b.diagonal();
        let f = dir.join(name);
        let md = ImageMetadata { pixel_bounds: Some(b), full_resolution: Some(full_res), ..Default::default() };
        write_image(&f, &float_image(d[0], d[1], RGB, |_, _, _| v), &md);
        f
    };
    // Columns 0-5 and 4-8 (2 x 8 overlapping pixels, column 9 missing), a
    // file with another full resolution, a file with 1 channel.
    let a = tile("a.exr", Bounds2i::new([0, 0], [6, 8]), [w, h], 1.0);
    let b = tile("b.exr", Bounds2i::new([4, 0], [9, 8]), [w, h], 2.0);
    let c = tile("c.exr", Bounds2i::new([0, 0], [10, 8]), [w + 1, h], 3.0);
    let d = dir.join("d.exr");
    write_image(
        &d,
        &float_image(10, 8, &["Y"], |_, _, _| 4.0),
        &ImageMetadata {
            pixel_bounds: Some(Bounds2i::new([0, 0], [10, 8])),
            full_resolution: Some([w, h]),
            ..Default::default()
        },
    );
    let out = dir.join("o.exr");
    let r = run(&["assemble", "--outfile", s(&out), s(&a), s(&b), s(&c), s(&d)]);
    assert_eq!(r.code, 0, "{}", r.err);
    assert!(r.err.contains(&format!(
        "Warning: {}: full resolution (11, 8) in EXR file doesn't match the full resolution of first EXR file (10, 8). Ignoring this file.",
        s(&c)
    )), "{}", r.err);
    assert!(r.err.contains(&format!("Warning: {}: 1 channel image; expecting 3 channels.", s(&d))), "{}", r.err);
    assert!(r.err.contains(&format!("Warning: {}: 16 pixels present in multiple images.", s(&out))), "{}", r.err);
    assert!(r.err.contains(&format!("Warning: {}: 8 pixels not present in any images.", s(&out))), "{}", r.err);
    let got = read_image(&out).image;
    for y in 0..h {
        assert_eq!(px(&got, 3, y, 0), 1.0);
        assert_eq!(px(&got, 5, y, 0), 2.0, "later files overwrite earlier ones");
        assert_eq!(px(&got, 9, y, 0), 0.0, "holes stay black");
    }
}

// ---------------------------------------------------------------------------
// average

#[test]
fn average_is_the_mean_of_the_matching_files() {
    let dir = temp_dir();
    let (w, h) = (9, 7);
    let mut rng = Lcg(11);
    let images: Vec<Image> = (0..3).map(|_| float_image(w, h, RGB, |_, _, _| rng.next() * 10.0 - 2.0)).collect();
    for (i, im) in images.iter().enumerate() {
        write_image(&dir.join(format!("run-{i}.exr")), im, &ImageMetadata::default());
    }
    // Not matched: another prefix, and a folder with the prefix.
    write_image(&dir.join("other.exr"), &float_image(w, h, RGB, |_, _, _| 1e6), &ImageMetadata::default());
    std::fs::create_dir_all(dir.join("run-dir")).unwrap();
    let out = dir.join("avg.exr");
    let r = run(&["average", &format!("{}/run-", s(&dir)), "--outfile", s(&out)]);
    assert_eq!(r.code, 0, "{}", r.err);
    let got = read_image(&out).image;
    assert_eq!(got.format(), pbrt::image::PixelFormat::Float);
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                let mean: f64 = images.iter().map(|im| px(im, x, y, c) as f64).sum::<f64>() / 3.0;
                let g = px(&got, x, y, c) as f64;
                assert!((g - mean).abs() <= 1e-5 * mean.abs().max(1.0), "({x}, {y}) {c}: {g} vs {mean}");
            }
        }
    }
}

#[test]
fn average_treats_inf_as_zero_and_stops_at_nan() {
    let dir = temp_dir();
    write_image(
        &dir.join("p-0.exr"),
        &float_image(2, 1, &["Y"], |x, _, _| if x == 0 { f32::INFINITY } else { 1.0 }),
        &ImageMetadata::default(),
    );
    write_image(&dir.join("p-1.exr"), &float_image(2, 1, &["Y"], |_, _, _| 3.0), &ImageMetadata::default());
    let out = dir.join("avg.exr");
    let r = run(&["average", &format!("{}/p-", s(&dir)), "--outfile", s(&out)]);
    assert_eq!(r.code, 0, "{}", r.err);
    let got = read_image(&out).image;
    assert_eq!(px(&got, 0, 0, 0), 1.5, "inf contributes 0: (0 + 3) / 2");
    assert_eq!(px(&got, 1, 0, 0), 2.0);

    write_image(
        &dir.join("q-0.exr"),
        &float_image(3, 2, &["Y"], |x, y, _| if (x, y) == (2, 1) { f32::NAN } else { 1.0 }),
        &ImageMetadata::default(),
    );
    let r = run(&["average", &format!("{}/q-", s(&dir)), "--outfile", s(&out)]);
    assert_eq!(r.code, 1);
    assert!(r.err.contains(&format!("NAN Pixel at [ 2, 1 ] in {}/q-0.exr", s(&dir))), "{}", r.err);

    write_image(&dir.join("r-0.exr"), &float_image(3, 2, &["Y"], |_, _, _| 1.0), &ImageMetadata::default());
    write_image(&dir.join("r-1.exr"), &float_image(2, 2, &["Y"], |_, _, _| 1.0), &ImageMetadata::default());
    let r = run(&["average", &format!("{}/r-", s(&dir)), "--outfile", s(&out)]);
    assert_eq!(r.code, 1);
    assert!(r.err.contains("image resolution (2, 2) doesn't match"), "{}", r.err);

    let r = run(&["average", &format!("{}/nothing-", s(&dir)), "--outfile", s(&out)]);
    assert_eq!(r.code, 1);
    assert!(r.err.contains("no matching filenames!"), "{}", r.err);
}

// ---------------------------------------------------------------------------
// bloom

/// The normal density's weights at integer offsets, normalised.
fn gaussian_taps(radius: i32, sigma: f64) -> Vec<f64> {
    let w: Vec<f64> = (-radius..=radius).map(|d| (-(d * d) as f64 / (2.0 * sigma * sigma)).exp()).collect();
    let sum: f64 = w.iter().sum();
    w.into_iter().map(|v| v / sum).collect()
}

/// One blur by direct 2D convolution with edge clamping.
fn direct_blur(img: &[Vec<f64>], w: i32, h: i32, taps: &[f64]) -> Vec<Vec<f64>> {
    let r = (taps.len() / 2) as i32;
    let mut out = vec![vec![0.0; img[0].len()]; img.len()];
    for y in 0..h {
        for x in 0..w {
            for dy in -r..=r {
                for dx in -r..=r {
                    let sx = (x + dx).clamp(0, w - 1);
                    let sy = (y + dy).clamp(0, h - 1);
                    let k = taps[(dx + r) as usize] * taps[(dy + r) as usize];
                    for c in 0..img[0].len() {
                        out[(y * w + x) as usize][c] += k * img[(sy * w + sx) as usize][c];
                    }
                }
            }
        }
    }
    out
}

#[test]
fn bloom_matches_direct_convolution() {
    let dir = temp_dir();
    let (w, h) = (21, 17);
    let mut rng = Lcg(3);
    let mut vals: Vec<f32> = (0..w * h * 3).map(|_| rng.next() * 0.9).collect();
    // A few bright pixels, one bright in a single channel only, one at an edge.
    for (x, y, v) in [(5, 5, [4.0, 3.0, 2.0]), (15, 9, [0.2, 6.0, 0.1]), (0, 16, [2.0, 2.0, 2.0])] {
        let i = ((y * w + x) * 3) as usize;
        vals[i..i + 3].copy_from_slice(&v);
    }
    let input = Image::from_f32(vals.clone(), [w, h], RGB).unwrap();
    let inf = dir.join("in.exr");
    write_image(&inf, &input, &ImageMetadata::default());
    let out = dir.join("out.exr");
    let r = run(&[
        "bloom",
        "--level",
        "1",
        "--width",
        "5",
        "--iterations",
        "2",
        "--scale",
        "0.5",
        "--outfile",
        s(&out),
        s(&inf),
    ]);
    assert_eq!(r.code, 0, "{}", r.err);

    let pixel = |x: i32, y: i32| -> Vec<f64> { (0..3).map(|c| vals[((y * w + x) * 3) as usize + c] as f64).collect() };
    let thresholded: Vec<Vec<f64>> = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| {
            let p = pixel(x, y);
            if p.iter().any(|&v| v > 1.0) {
                p
            } else {
                vec![0.0; 3]
            }
        })
        .collect();
    // width 5: radius 2, sigma 1.
    let taps = gaussian_taps(2, 1.0);
    let b1 = direct_blur(&thresholded, w, h, &taps);
    let b2 = direct_blur(&b1, w, h, &taps);
    let got = read_image(&out).image;
    for y in 0..h {
        for x in 0..w {
            for c in 0..3 {
                let i = (y * w + x) as usize;
                let expected = pixel(x, y)[c] + 0.5 / 2.0 * (b1[i][c] + b2[i][c]);
                let g = px(&got, x, y, c) as f64;
                assert!((g - expected).abs() < 1e-5, "({x}, {y}) {c}: {g} vs {expected}");
            }
        }
    }

    // An even width is bumped, with a warning.
    let r = run(&["bloom", "--level", "1", "--width", "4", "--outfile", s(&out), s(&inf)]);
    assert_eq!(r.code, 0);
    assert!(r.err.contains("Warning: Bloom width must be an odd value. Rounding up to 5."), "{}", r.err);
    // Nothing above the level (the default is infinity): warning, exit 1.
    let r = run(&["bloom", "--outfile", s(&out), s(&inf)]);
    assert_eq!(r.code, 1);
    assert_eq!(r.err, "Warning: No pixels were above bloom threshold Inf\n");
}

// ---------------------------------------------------------------------------
// makeemitters

#[test]
fn makeemitters_output_is_a_valid_pbrt_v4_scene() {
    let dir = temp_dir();
    let (w, h) = (5, 3);
    let f = |x: i32, y: i32, c: usize| 0.125 * (1 + x + 5 * y) as f32 + 0.5 * c as f32;
    let file = dir.join("em.exr");
    write_image(&file, &float_image(w, h, RGB, f), &ImageMetadata::default());

    for rate in [1, 2] {
        let r = run(&["makeemitters", "--downsample", &rate.to_string(), s(&file)]);
        assert_eq!(r.code, 0, "{}", r.err);
        assert!(r.out.starts_with("AttributeBegin\nMaterial \"diffuse\" \"rgb reflectance\" [0 0 0]\n"));
        assert!(r.out.ends_with("AttributeEnd\n"));

        let mut b = BasicSceneBuilder::new(PbrtOptions::default(), Reporter::silent());
        parse_string(&mut b, &format!("WorldBegin\n{}", r.out)).expect("makeemitters output parses");
        let (scene, rep) = b.into_parts();
        let scene = scene.expect("scene builds");
        assert!(rep.diagnostics.is_empty(), "{:?}", rep.diagnostics);
        pbrt::tools::pbrt::preflight(&scene, &mut Reporter::silent()).expect("preflight");

        let blocks: Vec<(i32, i32)> =
            (0..h).step_by(rate as usize).flat_map(|y| (0..w).step_by(rate as usize).map(move |x| (x, y))).collect();
        assert_eq!(scene.shapes.len(), blocks.len());
        let aspect = w as f64 / h as f64;
        for (shape, &(x, y)) in scene.shapes.iter().zip(&blocks) {
            assert_eq!(shape.name, "bilinearmesh");
            let light = &scene.area_lights[shape.light_index.expect("each quad emits")];
            assert_eq!(light.name, "diffuse");
            // Radiance: the mean of the block's pixels inside the image.
            let (x1, y1) = ((x + rate).min(w), (y + rate).min(h));
            let n = ((x1 - x) * (y1 - y)) as f64;
            let l = &light.parameters.find("L", "rgb").unwrap().floats;
            for (c, &lc) in l.iter().enumerate() {
                let mean: f64 = (y..y1).flat_map(|yy| (x..x1).map(move |xx| f(xx, yy, c) as f64)).sum::<f64>() / n;
                assert!((lc as f64 - mean).abs() <= 5e-7, "block ({x}, {y}) {c}: {lc} vs {mean}");
            }
            // Corners: image x runs towards -x, y downwards from 1.
            let px_x = |xx: i32| aspect * (1.0 - xx as f64 / w as f64) - aspect / 2.0;
            let px_y = |yy: i32| 1.0 - yy as f64 / h as f64;
            let expect =
                [px_x(x), px_y(y), 0.0, px_x(x1), px_y(y), 0.0, px_x(x), px_y(y1), 0.0, px_x(x1), px_y(y1), 0.0];
            let p = &shape.parameters.find("P", "point3").unwrap().floats;
            assert_eq!(p.len(), 12);
            for (a, e) in p.iter().zip(expect) {
                assert!((*a as f64 - e).abs() <= 1e-6, "{p:?} vs {expect:?}");
            }
        }
        assert_eq!(scene.materials.last().unwrap().name, "diffuse");
    }
}

// ---------------------------------------------------------------------------
// makeequiarea

/// A lat-long map of `f(direction)` sampled at the pixel centres.
fn latlong(w: i32, h: i32, f: impl Fn([f64; 3]) -> f64) -> Image {
    float_image(w, h, RGB, |x, y, c| {
        let phi = 2.0 * std::f64::consts::PI * (x as f64 + 0.5) / w as f64;
        let theta = std::f64::consts::PI * (y as f64 + 0.5) / h as f64;
        let d = [theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos()];
        (f(d) * (1.0 + 0.25 * c as f64)) as f32
    })
}

#[test]
fn makeequiarea_keeps_constants_and_integrals() {
    let dir = temp_dir();
    let inf = dir.join("ll.exr");
    let out = dir.join("eq.exr");
    write_image(&inf, &latlong(64, 32, |_| 0.7), &ImageMetadata::default());
    let r = run(&["makeequiarea", "--outfile", s(&out), s(&inf)]);
    assert_eq!(r.code, 0, "{}", r.err);
    assert!(r.err.is_empty(), "{}", r.err);
    let got = read_image(&out).image;
    assert_eq!(got.resolution(), [64, 64], "default resolution: the input width");
    for y in 0..64 {
        for x in 0..64 {
            for c in 0..3 {
                let e = 0.7 * (1.0 + 0.25 * c as f32);
                assert!((px(&got, x, y, c) - e).abs() < 1e-5);
            }
        }
    }

    // f = 1 + z/2 + x/4: its mean over the sphere is 1, and since the map is
    // equal-area so is the mean over the pixels; g = z²: mean 1/3. The
    // centre of an odd-sized square is +z and its corners -z.
    for (f, mean, centre, corner) in [
        (Box::new(|d: [f64; 3]| 1.0 + 0.5 * d[2] + 0.25 * d[0]) as Box<dyn Fn([f64; 3]) -> f64>, 1.0, 1.5, 0.5),
        (Box::new(|d: [f64; 3]| d[2] * d[2]), 1.0 / 3.0, 1.0, 1.0),
    ] {
        write_image(&inf, &latlong(256, 128, &f), &ImageMetadata::default());
        let r = run(&["makeequiarea", "--resolution", "65", "--outfile", s(&out), s(&inf)]);
        assert_eq!(r.code, 0, "{}", r.err);
        let got = read_image(&out).image;
        assert_eq!(got.resolution(), [65, 65]);
        for c in 0..3 {
            let k = 1.0 + 0.25 * c as f64;
            let m: f64 =
                (0..65).flat_map(|y| (0..65).map(move |x| (x, y))).map(|(x, y)| px(&got, x, y, c) as f64).sum::<f64>()
                    / (65.0 * 65.0);
            assert!((m - mean * k).abs() < 0.01 * k, "channel {c}: mean {m} vs {}", mean * k);
            assert!((px(&got, 32, 32, c) as f64 - centre * k).abs() < 0.02 * k);
            assert!((px(&got, 0, 0, c) as f64 - corner * k).abs() < 0.03 * k);
        }
    }

    // Not 2:1: a warning.
    write_image(&inf, &latlong(30, 20, |_| 1.0), &ImageMetadata::default());
    let r = run(&["makeequiarea", "--outfile", s(&out), s(&inf)]);
    assert_eq!(r.code, 0);
    assert!(r.err.contains("doesn't have a 2:1 aspect ratio"), "{}", r.err);
}

// ---------------------------------------------------------------------------
// scalenormalmap

#[test]
fn scalenormalmap_gives_unit_normals_with_scaled_xy() {
    let dir = temp_dir();
    let (w, h) = (16, 8);
    let mut rng = Lcg(5);
    // Unit normals in the upper hemisphere, encoded (n + 1) / 2.
    let normals: Vec<[f32; 3]> = (0..w * h)
        .map(|_| {
            let (a, r) = (rng.next() * 2.0 * std::f32::consts::PI, rng.next().sqrt() * 0.95);
            [r * a.cos(), r * a.sin(), (1.0 - r * r).sqrt()]
        })
        .collect();
    let im = float_image(w, h, RGB, |x, y, c| (normals[(y * w + x) as usize][c] + 1.0) / 2.0);
    let inf = dir.join("n.exr");
    write_image(&inf, &im, &ImageMetadata::default());
    let out = dir.join("n2.exr");
    let r = run(&["scalenormalmap", "--scale", "0.5", "--outfile", s(&out), s(&inf)]);
    assert_eq!(r.code, 0, "{}", r.err);
    let got = read_image(&out).image;
    for y in 0..h {
        for x in 0..w {
            let n: Vec<f64> = (0..3).map(|c| 2.0 * px(&got, x, y, c) as f64 - 1.0).collect();
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            assert!((len - 1.0).abs() < 1e-5, "({x}, {y}): |n| = {len}");
            let orig = normals[(y * w + x) as usize];
            assert!((n[0] - 0.5 * orig[0] as f64).abs() < 1e-5);
            assert!((n[1] - 0.5 * orig[1] as f64).abs() < 1e-5);
            assert!(n[2] > 0.0);
        }
    }
}

// ---------------------------------------------------------------------------
// whitebalance

/// XYZ to linear sRGB, IEC 61966-2-1:1999 (the published 4-digit matrix).
fn srgb_from_xyz(xyz: [f64; 3]) -> [f64; 3] {
    let m = [[3.2406, -1.5372, -0.4986], [-0.9689, 1.8758, 0.0415], [0.0557, -0.2040, 1.0570]];
    m.map(|r| r[0] * xyz[0] + r[1] * xyz[1] + r[2] * xyz[2])
}

fn xyz_of_white(x: f64, y: f64) -> [f64; 3] {
    [x / y, 1.0, (1.0 - x - y) / y]
}

#[test]
fn whitebalance_maps_the_source_white_to_the_image_white() {
    let dir = temp_dir();
    // CIE 15:2004 chromaticities (2° observer): A, D50, D65. pbrt-v4's
    // `Spectra::D(T)` scales T by 1.4388/1.4380 (the revised c2), so D50 and
    // D65 are T = 5000 and 6500.
    let a = (0.44757, 0.40745);
    let d50 = (0.34567, 0.35850);
    let d65 = (0.31271, 0.32902);
    for (flags, white, tol) in [
        (vec!["--primaries", "0.44757,0.40745"], a, 3e-3),
        (vec!["--illuminant", "A"], a, 3e-3),
        // pbrt-v4's `stdillum-D50` table departs from CIE D50 above 400 nm;
        // its white is (0.3368, 0.3580) (data/spectra/illuminants.txt).
        (vec!["--illuminant", "D50"], (0.3368, 0.3580), 3e-3),
        (vec!["--illuminant", "D65"], d65, 3e-3),
        (vec!["--primaries", "0.34567,0.35850"], d50, 3e-3),
        (vec!["--temperature", "5000"], d50, 5e-3),
        (vec!["--temperature", "6500"], d65, 5e-3),
    ] {
        // A pixel of the source white (Y = 1) and one of half its value.
        let rgb = srgb_from_xyz(xyz_of_white(white.0, white.1));
        let im = float_image(2, 1, RGB, |x, _, c| (rgb[c] * if x == 0 { 1.0 } else { 0.5 }) as f32);
        let inf = dir.join("wb.exr");
        write_image(&inf, &im, &ImageMetadata::default());
        let out = dir.join("wb-out.exr");
        let mut args = vec!["whitebalance"];
        args.extend(flags.iter().copied());
        args.extend(["--outfile", s(&out), s(&inf)]);
        let r = run(&args);
        assert_eq!(r.code, 0, "{flags:?}: {}", r.err);
        let got = read_image(&out).image;
        for c in 0..3 {
            assert!((px(&got, 0, 0, c) as f64 - 1.0).abs() < tol, "{flags:?} channel {c}: {}", px(&got, 0, 0, c));
            assert!((px(&got, 1, 0, c) as f64 - 0.5).abs() < tol / 2.0, "{flags:?} channel {c}");
        }
    }

    let inf = dir.join("wb.exr");
    let r = run(&["whitebalance", "--illuminant", "Q7", "--outfile", s(&dir.join("x.exr")), s(&inf)]);
    assert_eq!(r.code, 1);
    assert_eq!(r.err, "Error: stdillum-Q7: illuminant unknown.\n");
}

// ---------------------------------------------------------------------------
// splitn

#[test]
fn splitn_makes_slanted_strips_and_framed_crops() {
    let dir = temp_dir();
    let (w, h) = (60, 30);
    let values = [0.2f32, 0.5, 0.8];
    let mut files = Vec::new();
    for (i, v) in values.iter().enumerate() {
        let f = dir.join(format!("s{i}.exr"));
        write_image(&f, &float_image(w, h, RGB, |_, _, _| *v), &ImageMetadata::default());
        files.push(f);
    }
    let out = dir.join("split.exr");
    let r = run(&[
        "splitn",
        "--outfile",
        s(&out),
        "--crop",
        "40,20",
        "--cropsize",
        "8",
        s(&files[0]),
        s(&files[1]),
        s(&files[2]),
    ]);
    assert_eq!(r.code, 0, "{}", r.err);
    let got = read_image(&out).image;
    let crop = Bounds2i::new([40, 20], [48, 28]);
    let in_frame = |x: i32, y: i32| {
        x >= crop.min[0] - 5
            && x < crop.max[0] + 5
            && y >= crop.min[1] - 5
            && y < crop.max[1] + 5
            && !crop.inside_exclusive([x, y])
    };
    let n = values.len();
    for y in 0..h {
        // Boundaries per the documented rule, slope constant 15.
        let bounds: Vec<i32> = (0..n - 1)
            .map(|i| {
                ((i + 1) as f32 / n as f32 * w as f32 + (2.0 * (y as f32 / h as f32) - 1.0) * w as f32 / -15.0) as i32
            })
            .collect();
        for x in 0..w {
            let v = px(&got, x, y, 0);
            if in_frame(x, y) {
                assert_eq!([v, px(&got, x, y, 1), px(&got, x, y, 2)], [0.8, 0.15, 0.15], "red frame at ({x}, {y})");
                continue;
            }
            let strip = bounds.iter().filter(|&&b| x >= b + 3).count();
            let in_gap = bounds.iter().any(|&b| x >= b - 3 && x < b + 3);
            let expected = if in_gap { 0.0 } else { values[strip] };
            assert_eq!(v, expected, "({x}, {y})");
        }
    }
    // The crops image: one framed cell per input, 6 px apart, on white.
    let crops = read_image(&dir.join("crops-split.exr")).image;
    let cell = 8 + 10;
    assert_eq!(crops.resolution(), [3 * cell + 2 * 6, cell]);
    for (i, v) in values.iter().enumerate() {
        let x0 = i as i32 * (cell + 6);
        assert_eq!(px(&crops, x0 + 5 + 3, 5 + 3, 1), *v, "crop {i} interior");
        assert_eq!([px(&crops, x0, 0, 0), px(&crops, x0, 0, 1)], [0.8, 0.15], "crop {i} frame");
        if i + 1 < n {
            assert_eq!(px(&crops, x0 + cell + 2, 5, 0), 1.0, "white gap");
        }
    }
}
