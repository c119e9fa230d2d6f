//! `imgtool diff`, `error`, `makesky` and `falsecolor`, driven through
//! `pbrt::tools::imgtool::main` with in-memory streams and temporary
//! folders. Expected numbers are closed forms computed here in f64 from the
//! constructed pixel values (means of |d|, d², d²/(r+0.01)², sample
//! variances), pbrt-v4's documented messages and formats (spec §1.2), and
//! OpenImageIO idiff's documented verdict rule; never the commands' own
//! output.

use std::path::{Path, PathBuf};

use pbrt::color::RgbColorSpace;
use pbrt::image::{Image, ImageMetadata, WrapMode};

mod common;
use common::{run, s};

fn temp_dir() -> common::TestDir {
    common::temp_dir("imgtool-diff")
}

const RGB: &[&str] = &["R", "G", "B"];

fn float_image(w: i32, h: i32, names: &[&str], mut f: impl FnMut(i32, i32, usize) -> f32) -> Image {
    let mut data = Vec::new();
    for y in 0..h {
        for x in 0..w {
            for c in 0..names.len() {
                data.push(f(x, y, c));
            }
        }
    }
    Image::from_f32(data, [w, h], names).unwrap()
}

fn write(path: &Path, image: &Image, metadata: &ImageMetadata) {
    pbrt::image::write(image, metadata, path).unwrap_or_else(|e| panic!("writing {}: {e}", path.display()));
}

fn write_plain(path: &Path, image: &Image) {
    write(path, image, &ImageMetadata::default())
}

/// Channel `name` of pixel (x, y).
fn px(im: &Image, x: i32, y: i32, name: &str) -> f32 {
    let c = im.get_channel_desc(&[name]).unwrap().offset[0];
    im.get_channel([x, y], c, WrapMode::Clamp.into())
}

/// The numbers of pbrt-v4's report: (image avg, reference avg, delta text,
/// metric name, error).
fn report(out: &str) -> (f32, f32, String, String, f32) {
    let line = out.lines().nth(2).unwrap_or_else(|| panic!("no report in {out:?}"));
    let rest = line.strip_prefix("\tavg = ").unwrap();
    let (ia, rest) = rest.split_once(" / ").unwrap();
    let (ra, rest) = rest.split_once(" (").unwrap();
    let (delta, rest) = rest.split_once("), ").unwrap();
    let (metric, err) = rest.split_once(" = ").unwrap();
    (ia.parse().unwrap(), ra.parse().unwrap(), delta.to_string(), metric.to_string(), err.parse().unwrap())
}

fn close(a: f32, b: f64, rel: f64) -> bool {
    (a as f64 - b).abs() <= rel * b.abs().max(1e-30)
}

/// Reference r and image a = r + d with a mix of positive and negative d.
fn pair(w: i32, h: i32) -> (Image, Image) {
    let r = float_image(w, h, RGB, |x, y, c| 0.1 + 0.05 * x as f32 + 0.1 * y as f32 + 0.2 * c as f32);
    let a = float_image(w, h, RGB, |x, y, c| {
        let d = ((x * 7 + y * 3 + c as i32 * 5) % 11) as f32 / 100.0 - 0.05;
        0.1 + 0.05 * x as f32 + 0.1 * y as f32 + 0.2 * c as f32 + d
    });
    (a, r)
}

/// The metric over all pixels of the given channels, in f64 from the
/// f32 values, averaged over the channels (pbrt-v4's definitions).
fn expected(a: &Image, r: &Image, names: &[&str], region: [i32; 4], term: impl Fn(f64, f64) -> f64) -> f64 {
    let [x0, x1, y0, y1] = region;
    let n = ((x1 - x0) * (y1 - y0)) as f64;
    names
        .iter()
        .map(|c| {
            let mut s = 0.0;
            for y in y0..y1 {
                for x in x0..x1 {
                    s += term(px(a, x, y, c) as f64, px(r, x, y, c) as f64);
                }
            }
            s / n
        })
        .sum::<f64>()
        / names.len() as f64
}

/// `a` and `r` written as `a.exr` and `r.exr` in `dir`.
fn write_pair(dir: &Path, a: &Image, r: &Image) -> (PathBuf, PathBuf) {
    let (fa, fr) = (dir.join("a.exr"), dir.join("r.exr"));
    write_plain(&fa, a);
    write_plain(&fr, r);
    (fa, fr)
}

/// The metrics with their per-value terms.
type Term = fn(f64, f64) -> f64;
const METRICS: [(&str, Term); 3] = [("MAE", mae), ("MSE", mse), ("MRSE", mrse)];

fn mae(a: f64, r: f64) -> f64 {
    (a - r).abs()
}
fn mse(a: f64, r: f64) -> f64 {
    (a - r) * (a - r)
}
fn mrse(a: f64, r: f64) -> f64 {
    (a - r) * (a - r) / ((r + 0.01) * (r + 0.01))
}

// ---------------------------------------------------------------------------
// diff

#[test]
fn diff_metrics_match_closed_forms() {
    let dir = temp_dir();
    let (a, r) = pair(5, 4);
    let (fa, fr) = write_pair(&dir, &a, &r);
    for (metric, term) in METRICS {
        let o = run(&["diff", "--metric", metric, "--reference", s(&fr), s(&fa)]);
        assert_eq!(o.code, 1, "{metric}: {}", o.err);
        let lines: Vec<&str> = o.out.lines().collect();
        assert_eq!(lines.len(), 3);
        assert_eq!(lines[0], "Images differ:");
        assert_eq!(lines[1], format!("\t{} {}", s(&fa), s(&fr)));
        let (ia, ra, _, m, e) = report(&o.out);
        assert_eq!(m, metric);
        let want = expected(&a, &r, RGB, [0, 5, 0, 4], term);
        assert!(close(e, want, 1e-6), "{metric}: {e} vs {want}");
        let avg = |im: &Image| expected(im, im, RGB, [0, 5, 0, 4], |v, _| v);
        assert!(close(ia, avg(&a), 1e-6) && close(ra, avg(&r), 1e-6));
    }
    // The default metric is MSE.
    let o = run(&["diff", "--reference", s(&fr), s(&fa)]);
    assert_eq!(report(&o.out).3, "MSE");
}

#[test]
fn identical_images_print_nothing_and_exit_0() {
    let dir = temp_dir();
    let (a, _) = pair(6, 3);
    let fa = dir.join("a.exr");
    write_plain(&fa, &a);
    for metric in ["MAE", "MSE", "MRSE", "FLIP"] {
        let o = run(&["diff", "--metric", metric, "--reference", s(&fa), s(&fa), "--outfile", s(&dir.join("e.exr"))]);
        assert_eq!((o.code, o.out.as_str(), o.err.as_str()), (0, "", ""), "{metric}");
    }
    // pbrt-v4 returns before writing the error image when nothing differs.
    assert!(!dir.join("e.exr").exists());
}

#[test]
fn delta_is_coloured_as_pbrt_does() {
    let dir = temp_dir();
    let fr = dir.join("r.exr");
    write_plain(&fr, &float_image(2, 2, RGB, |_, _, _| 1.0));
    // delta = 100·(avg − 1): 0.0005 % plain, 0.005 % yellow, 1 % red.
    for (v, colour) in [(1.000005f32, ""), (1.00005, "\x1b[1m\x1b[38;5;100m"), (1.01, "\x1b[1m\x1b[31m")] {
        let fa = dir.join("a.exr");
        write_plain(&fa, &float_image(2, 2, RGB, |_, _, _| v));
        let o = run(&["diff", "--reference", s(&fr), s(&fa)]);
        let (_, _, delta, _, _) = report(&o.out);
        let d = 100.0 * (v - 1.0);
        let text = format!("{}% delta", pbrt::util::float_fmt::format_float(d));
        if colour.is_empty() {
            assert_eq!(delta, text);
        } else {
            assert_eq!(delta, format!("{colour}{text}\x1b[0m"));
        }
    }
}

#[test]
fn diff_usage_errors() {
    let dir = temp_dir();
    let fa = dir.join("a.exr");
    write_plain(&fa, &pair(2, 2).0);
    let cases: &[(&[&str], &str)] = &[
        (&["diff"], "imgtool diff: must specify image to compute difference with.\n\nusage: imgtool diff [options] <filename>\n"),
        (&["diff", s(&fa)], "imgtool diff: must specify --reference image\n"),
        (&["diff", "--reference", s(&fa), s(&fa), "--metric", "mse"], "imgtool diff: mse: --metric must be \"MAE\", \"MSE\", \"MRSE\", or \"FLIP\".\n"),
        (&["diff", "--reference", s(&fa), s(&fa), "--difftol", "1"], "imgtool diff: --difftol: unknown command flag\n"),
        (&["diff", "--reference", s(&fa), s(&fa), "extra.exr"], "imgtool diff: extra.exr: excess argument\n"),
        (&["diff", "--reference", s(&fa), s(&fa), "--crop", "1,1,0,2"], "imgtool diff: --crop: the crop window has no area\n"),
        (&["diff", "--reference", s(&fa), s(&fa), "--fail", "-1"], "imgtool diff: --fail must be a number >= 0\n"),
    ];
    for (args, want) in cases {
        let o = run(args);
        assert_eq!(o.code, 1, "{args:?}");
        assert!(o.err.starts_with(want), "{args:?}: {}", o.err);
        assert!(o.out.is_empty());
    }
    // The help does not offer pbrt-v4's unparsed --difftol, and says so.
    let o = run(&["help", "diff"]);
    assert!(!o.err.contains("--difftol <v>"));
    assert!(o.err.contains("--difftol option that it never implemented"));
}

#[test]
fn incompatible_images_are_errors_with_pbrt_messages() {
    let dir = temp_dir();
    let (fa, fr, fb, fc) = (dir.join("a.exr"), dir.join("r.exr"), dir.join("b.exr"), dir.join("c.exr"));
    write_plain(&fa, &pair(5, 4).0);
    write_plain(&fr, &pair(4, 4).1);
    let o = run(&["diff", "--reference", s(&fr), s(&fa)]);
    assert_eq!(o.code, 1);
    assert_eq!(o.err, format!("Error: {}: image resolution (5, 4) doesn't match \"{}\" (4, 4).\n", s(&fa), s(&fr)));
    // idiff mode: different sizes exit 3.
    assert_eq!(run(&["diff", "--fail", "0.1", "--reference", s(&fr), s(&fa)]).code, 3);

    let o = run(&["diff", "--channels", "R,G,Z", "--reference", s(&fa), s(&fa)]);
    assert_eq!(
        (o.code, o.err.as_str()),
        (1, format!("Error: {}: image does not have \"R,G,Z\" channels.\n", s(&fa)).as_str())
    );

    // A colour space mismatch (Rec2020 chromaticities in one file).
    let rec = ImageMetadata { color_space: Some(RgbColorSpace::rec2020()), ..Default::default() };
    write(&fb, &pair(5, 4).1, &rec);
    let o = run(&["diff", "--reference", s(&fb), s(&fa)]);
    assert_eq!(
        (o.code, o.err.as_str()),
        (1, format!("Error: {}: color space does not match \"{}\".\n", s(&fa), s(&fb)).as_str())
    );

    // FLIP needs 3 channels.
    write_plain(&fc, &float_image(3, 3, &["Y"], |x, _, _| x as f32 / 3.0));
    let o = run(&["diff", "--metric", "FLIP", "--channels", "Y", "--reference", s(&fc), s(&fc)]);
    assert_eq!(o.code, 1);
    assert_eq!(o.err, format!("Error: {}: only 3 channel images are currently supported for FLIP.\n", s(&fc)));

    // A missing file is fatal (idiff mode: exit 4).
    let o = run(&["diff", "--reference", s(&dir.join("none.exr")), s(&fa)]);
    assert_eq!(o.code, 1);
    assert!(o.err.starts_with("Error: ") && o.err.contains("none.exr"), "{}", o.err);
    assert_eq!(run(&["diff", "--warn", "0", "--reference", s(&dir.join("none.exr")), s(&fa)]).code, 4);
}

#[test]
fn infinities_are_replaced_by_zero_with_a_warning() {
    let dir = temp_dir();
    let (mut a, r) = pair(4, 3);
    let c = a.get_channel_desc(&["G"]).unwrap().offset[0];
    a.set_channel([1, 1], c, f32::INFINITY);
    a.set_channel([2, 0], c, f32::NEG_INFINITY);
    let (fa, fr) = write_pair(&dir, &a, &r);
    let o = run(&["diff", "--metric", "MAE", "--reference", s(&fr), s(&fa)]);
    assert_eq!(o.code, 1);
    assert_eq!(o.err, format!("Warning: {}: clamped 2 infinite pixel values.\n", s(&fa)));
    let mut z = a.clone();
    z.set_channel([1, 1], c, 0.0);
    z.set_channel([2, 0], c, 0.0);
    let want = expected(&z, &r, RGB, [0, 4, 0, 3], mae);
    assert!(close(report(&o.out).4, want, 1e-6));
}

/// The same in a wider image, in both files, for every metric: infinities inside the
/// four-value runs the streamed comparison vectorises, at a line's end (41 is not a
/// multiple of 4) and in the partial last band (20 lines are a band of 16 and one of 4).
#[test]
fn infinities_anywhere_in_a_line_are_replaced_by_zero() {
    let dir = temp_dir();
    let (mut a, mut r) = pair(41, 20);
    let spots_a = [(0, 0, "R"), (5, 3, "G"), (6, 3, "B"), (40, 7, "G"), (17, 18, "R"), (39, 19, "B")];
    let spots_r = [(2, 1, "B"), (33, 16, "R"), (40, 19, "G")];
    let put = |im: &mut Image, spots: &[(i32, i32, &str)], v: f32| {
        for &(x, y, name) in spots {
            let c = im.get_channel_desc(&[name]).unwrap().offset[0];
            im.set_channel([x, y], c, v);
        }
    };
    let (mut za, mut zr) = (a.clone(), r.clone());
    put(&mut a, &spots_a, f32::INFINITY);
    put(&mut r, &spots_r[..2], f32::NEG_INFINITY);
    put(&mut r, &spots_r[2..], f32::INFINITY);
    put(&mut za, &spots_a, 0.0);
    put(&mut zr, &spots_r, 0.0);
    let (fa, fr) = write_pair(&dir, &a, &r);
    for (metric, term) in METRICS {
        let o = run(&["diff", "--metric", metric, "--reference", s(&fr), s(&fa)]);
        assert_eq!(o.code, 1, "{metric}: {}", o.err);
        assert_eq!(
            o.err,
            format!(
                "Warning: {}: clamped 6 infinite pixel values.\nWarning: {}: clamped 3 infinite pixel values.\n",
                s(&fa),
                s(&fr)
            ),
            "{metric}"
        );
        let (ia, ra, _, _, err) = report(&o.out);
        let want = expected(&za, &zr, RGB, [0, 41, 0, 20], term);
        assert!(close(err, want, 1e-6), "{metric}: {err} vs {want}");
        assert!(close(ia, expected(&za, &zr, RGB, [0, 41, 0, 20], |a, _| a), 1e-6), "{metric}: {ia}");
        assert!(close(ra, expected(&za, &zr, RGB, [0, 41, 0, 20], |_, r| r), 1e-6), "{metric}: {ra}");
    }
}

#[test]
fn crop_and_channel_selection() {
    let dir = temp_dir();
    let (a, r) = pair(6, 5);
    let (fa, fr) = write_pair(&dir, &a, &r);
    // Negative x1 / y1 are widths: 1,-3,2,-2 is x in [1, 4), y in [2, 4).
    let o = run(&["diff", "--crop", "1,-3,2,-2", "--reference", s(&fr), s(&fa)]);
    let want = expected(&a, &r, RGB, [1, 4, 2, 4], mse);
    assert!(close(report(&o.out).4, want, 1e-6));
    let o = run(&["diff", "--crop", "1,4,2,4", "--reference", s(&fr), s(&fa)]);
    assert!(close(report(&o.out).4, want, 1e-6));
    let o = run(&["diff", "--channels", "G", "--metric", "MAE", "--reference", s(&fr), s(&fa)]);
    assert!(close(report(&o.out).4, expected(&a, &r, &["G"], [0, 6, 0, 5], mae), 1e-6));
}

#[test]
fn error_image_holds_per_pixel_errors() {
    let dir = temp_dir();
    let (a, r) = pair(5, 4);
    let (fa, fr, fe, ff) = (dir.join("a.exr"), dir.join("r.exr"), dir.join("e.exr"), dir.join("f.exr"));
    write_plain(&fa, &a);
    write_plain(&fr, &r);
    let o = run(&["diff", "--metric", "MSE", "--outfile", s(&fe), "--reference", s(&fr), s(&fa)]);
    assert_eq!(o.code, 1);
    let e = pbrt::image::read(&fe).unwrap().image;
    assert_eq!(e.resolution(), [5, 4]);
    for y in 0..4 {
        for x in 0..5 {
            for c in RGB {
                let want = mse(px(&a, x, y, c) as f64, px(&r, x, y, c) as f64);
                assert!(close(px(&e, x, y, c), want, 1e-6));
            }
        }
    }
    // FLIP: one "Error" channel in [0, 1] whose mean is the printed value.
    let o = run(&["diff", "--metric", "FLIP", "--outfile", s(&ff), "--reference", s(&fr), s(&fa)]);
    assert_eq!(o.code, 1);
    let f = pbrt::image::read(&ff).unwrap().image;
    assert_eq!(f.channel_names(), &["Error".to_string()]);
    let vals: Vec<f32> = (0..4).flat_map(|y| (0..5).map(move |x| (x, y))).map(|(x, y)| px(&f, x, y, "Error")).collect();
    assert!(vals.iter().all(|v| (0.0..=1.0).contains(v)));
    let mean = vals.iter().map(|&v| v as f64).sum::<f64>() / vals.len() as f64;
    assert!(close(report(&o.out).4, mean, 1e-5));
}

// ---------------------------------------------------------------------------
// idiff verdicts

/// 10×10 pixels: the reference is black; in the image 10 pixels have
/// R = 0.5 and 20 others G = 0.01.
fn idiff_pair(dir: &Path) -> (PathBuf, PathBuf) {
    let r = float_image(10, 10, RGB, |_, _, _| 0.0);
    let a = float_image(10, 10, RGB, |x, y, c| {
        let i = y * 10 + x;
        match (i, c) {
            (0..=9, 0) => 0.5,
            (10..=29, 1) => 0.01,
            _ => 0.0,
        }
    });
    write_pair(dir, &a, &r)
}

#[test]
fn idiff_verdicts_follow_the_openimageio_rule() {
    let dir = temp_dir();
    let (fa, fr) = idiff_pair(&dir);
    let cases: &[(&[&str], i32, &str, &str)] = &[
        // 10 % fail at 0.1 > 5 %: FAILURE.
        (&["--fail", "0.1", "--failpercent", "5"], 2, "\t30 pixels (30%) over 1e-06", "\t10 pixels (10%) over 0.1"),
        // 10 % ≤ 15 %, but 30 % warn at the default 1e-6 > 0 %: WARNING.
        (&["--fail", "0.1", "--failpercent", "15"], 1, "\t30 pixels (30%) over 1e-06", "\t10 pixels (10%) over 0.1"),
        (
            &["--fail", "0.1", "--failpercent", "15", "--warn", "0.001", "--warnpercent", "25"],
            1,
            "\t30 pixels (30%) over 0.001",
            "\t10 pixels (10%) over 0.1",
        ),
        (
            &["--fail", "0.1", "--failpercent", "15", "--warn", "0.001", "--warnpercent", "35"],
            0,
            "\t30 pixels (30%) over 0.001",
            "\t10 pixels (10%) over 0.1",
        ),
        // Only the 0.5 pixels pass a 0.2 warn threshold; nothing exceeds 1.
        (&["--warn", "0.2", "--fail", "1"], 1, "\t10 pixels (10%) over 0.2", "\t0 pixels (0%) over 1"),
        // Exactly at the allowance is not over it: 10 % fail with 10 % allowed.
        (
            &["--fail", "0.1", "--failpercent", "10", "--warn", "0.1", "--warnpercent", "10"],
            0,
            "\t10 pixels (10%) over 0.1",
            "\t10 pixels (10%) over 0.1",
        ),
    ];
    let words = ["PASS", "WARNING", "FAILURE"];
    for (flags, code, warn_line, fail_line) in cases {
        let mut args = vec!["diff", "--reference", s(&fr), s(&fa)];
        args.extend_from_slice(flags);
        let o = run(&args);
        assert_eq!(o.code, *code, "{flags:?}: {}", o.out);
        let lines: Vec<&str> = o.out.lines().collect();
        // pbrt-v4's report, then the two counts and the verdict.
        assert_eq!(lines.len(), 6, "{}", o.out);
        assert_eq!(lines[0], "Images differ:");
        assert_eq!((lines[3], lines[4], lines[5]), (*warn_line, *fail_line, words[*code as usize]));
    }
    // Identical images: no report, PASS.
    let o = run(&["diff", "--reference", s(&fr), s(&fr), "--fail", "0"]);
    assert_eq!(o.code, 0);
    assert_eq!(o.out, "\t0 pixels (0%) over 1e-06\n\t0 pixels (0%) over 0\nPASS\n");
    // Without the flags the same images give pbrt-v4's exit 1.
    assert_eq!(run(&["diff", "--reference", s(&fr), s(&fa)]).code, 1);
}

#[test]
fn idiff_counts_nan_differences_as_failing() {
    let dir = temp_dir();
    let r = float_image(4, 4, RGB, |_, _, _| 0.25);
    // (Built directly: `set_channel` stores NaN as 0, as pbrt-v4 does.)
    let a = float_image(4, 4, RGB, |x, y, c| if (x, y, c) == (3, 2, 1) { f32::NAN } else { 0.25 });
    let (fa, fr) = write_pair(&dir, &a, &r);
    let o = run(&["diff", "--fail", "0.5", "--warn", "0.5", "--reference", s(&fr), s(&fa)]);
    assert_eq!(o.code, 2, "{}", o.out);
    assert!(o.out.contains("\t1 pixels (6.25%) over 0.5\n"), "{}", o.out);
}

// ---------------------------------------------------------------------------
// error

/// Three renders r_1..r_3 = reference + d_i and a reference, in `dir`.
fn error_set(dir: &Path, d: [f32; 3], spp: [i32; 3]) -> (Vec<Image>, Image) {
    let r = float_image(3, 2, RGB, |x, y, c| 0.2 + 0.1 * x as f32 + 0.3 * y as f32 + 0.05 * c as f32);
    write_plain(&dir.join("ref.exr"), &r);
    let mut v = Vec::new();
    for i in 0..3 {
        let im = float_image(3, 2, RGB, |x, y, c| px(&r, x, y, RGB[c]) + d[i] * (1.0 + c as f32));
        let md = ImageMetadata { samples_per_pixel: Some(spp[i]), ..Default::default() };
        write(&dir.join(format!("r_{}.exr", i + 1)), &im, &md);
        v.push(im);
    }
    (v, r)
}

fn estimate(out: &str, metric: &str) -> f64 {
    let rest = out.strip_prefix(&format!("{metric} estimate = ")).unwrap_or_else(|| panic!("{out:?}"));
    rest.trim_end().parse().unwrap()
}

#[test]
fn error_estimate_is_the_mean_over_files() {
    let dir = temp_dir();
    let (ims, r) = error_set(&dir, [0.1, -0.2, 0.4], [16, 16, 16]);
    let prefix = dir.join("r_");
    for (metric, term) in [("MSE", mse as fn(f64, f64) -> f64), ("MAE", mae), ("MRSE", mrse)] {
        let o = run(&["error", "--metric", metric, "--reference", s(&dir.join("ref.exr")), s(&prefix)]);
        assert_eq!(o.code, 0, "{}", o.err);
        let want = ims.iter().map(|im| expected(im, &r, RGB, [0, 3, 0, 2], term)).sum::<f64>() / 3.0;
        let got = estimate(&o.out, metric);
        // %.9g of the f64 estimate.
        assert!((got - want).abs() <= 2e-7 * want, "{metric}: {got} vs {want}");
        assert_eq!(o.out.lines().count(), 1);
    }
}

#[test]
fn error_file_holds_the_per_pixel_sample_variance() {
    let dir = temp_dir();
    let (ims, _) = error_set(&dir, [0.1, -0.2, 0.4], [4, 4, 4]);
    let fe = dir.join("var.exr");
    let o = run(&["error", "--errorfile", s(&fe), "--reference", s(&dir.join("ref.exr")), s(&dir.join("r_"))]);
    assert_eq!(o.code, 0, "{}", o.err);
    let e = pbrt::image::read(&fe).unwrap().image;
    assert_eq!(e.channel_names(), &["MSE".to_string()]);
    for y in 0..2 {
        for x in 0..3 {
            let var = |c: &str| {
                let v: Vec<f64> = ims.iter().map(|im| px(im, x, y, c) as f64).collect();
                let m = v.iter().sum::<f64>() / 3.0;
                v.iter().map(|a| (a - m) * (a - m)).sum::<f64>() / 2.0
            };
            let want = RGB.iter().map(|c| var(c)).sum::<f64>() / 3.0;
            assert!(close(px(&e, x, y, "MSE"), want, 1e-5), "({x}, {y})");
        }
    }
}

#[test]
fn error_checks_and_messages() {
    let dir = temp_dir();
    error_set(&dir, [0.1, 0.2, 0.3], [16, 16, 32]);
    let fr = dir.join("ref.exr");
    let prefix = dir.join("r_");
    let o = run(&["error", "--reference", s(&fr), s(&prefix)]);
    assert_eq!(o.code, 1);
    assert_eq!(
        o.err,
        format!("Error: {}: spp 32 mismatch. {} has 16.\n", s(&dir.join("r_3.exr")), s(&dir.join("r_1.exr")))
    );
    let o = run(&["error", "--reference", s(&fr), s(&dir.join("zz"))]);
    assert_eq!(
        (o.code, o.err.as_str()),
        (1, format!("Error: {}: no matching filenames!\n", s(&dir.join("zz"))).as_str())
    );
    let o = run(&["error", "--metric", "FLIP", "--reference", s(&fr), s(&prefix)]);
    assert_eq!(o.code, 1);
    assert!(o.err.starts_with("imgtool error: FLIP: --metric must be \"MAE\", \"MSE\", or \"MRSE\".\n"));
    let o = run(&["error", s(&prefix)]);
    assert!(o.err.starts_with("imgtool error: must provide --reference file.\n"), "{}", o.err);
    let o = run(&["error"]);
    assert!(o.err.starts_with("imgtool error: Must provide base filename.\n"));
    // A file without samplesPerPixel metadata.
    let d2 = temp_dir();
    write_plain(&d2.join("x_1.exr"), &pair(3, 2).0);
    write_plain(&d2.join("ref.exr"), &pair(3, 2).1);
    let o = run(&["error", "--reference", s(&d2.join("ref.exr")), s(&d2.join("x_"))]);
    assert_eq!(o.code, 1);
    assert!(o.err.contains("samplesPerPixel"), "{}", o.err);
    // The help says how the estimate differs from pbrt-v4's.
    assert!(run(&["help", "error"]).err.contains("divides the sum by n - 1"));
}

// ---------------------------------------------------------------------------
// makesky

#[test]
fn makesky_writes_a_symmetric_upper_hemisphere() {
    let dir = temp_dir();
    let f = dir.join("sky.exr");
    let n = 48;
    let o =
        run(&["makesky", "--outfile", s(&f), "--resolution", &n.to_string(), "--elevation", "30", "--turbidity", "4"]);
    assert_eq!(o.code, 0, "{}", o.err);
    let read = pbrt::image::read(&f).unwrap();
    let (im, md) = (read.image, read.metadata);
    assert_eq!(im.resolution(), [n, n]);
    assert_eq!(md.color_space.map(|c| c.named_space()), Some(RgbColorSpace::aces2065_1().named_space()));
    let sv = |k: &str| md.string_vectors.get(k).cloned().unwrap_or_default();
    assert_eq!(sv("makesky.albedo"), vec!["0.500000".to_string()]);
    assert_eq!(sv("makesky.turbidity"), vec!["4.000000".to_string()]);
    // 30° in radians, printf %f.
    assert_eq!(sv("makesky.elevation"), vec![format!("{:.6}", 30.0f64.to_radians())]);
    let lum = |x: i32, y: i32| RGB.iter().map(|c| px(&im, x, y, c)).sum::<f32>();
    for y in 0..n {
        for x in 0..n {
            // Pixel centre in [-1, 1]²: the upper hemisphere is |u| + |v| < 1.
            let (u, v) = (2.0 * (x as f64 + 0.5) / n as f64 - 1.0, 2.0 * (y as f64 + 0.5) / n as f64 - 1.0);
            let l = lum(x, y);
            // (Centres exactly on the equator are left out.)
            if u.abs() + v.abs() > 1.0 + 1e-9 {
                assert_eq!(l, 0.0, "lower hemisphere at ({x}, {y})");
            } else if u.abs() + v.abs() < 1.0 - 1e-9 {
                assert!(l > 0.0, "sky at ({x}, {y})");
            }
            if (u.abs() + v.abs() - 1.0).abs() <= 1e-9 {
                continue;
            }
            // The sun is in the y–z plane: mirror symmetry in x.
            let m = lum(n - 1 - x, y);
            assert!((l - m).abs() <= 1e-4 * l.max(m), "({x}, {y}): {l} vs {m}");
        }
    }
}

/// The sun's disc lands in the pixel whose centre is the sun direction
/// (0, cos e, sin e). On the square's v axis r = 1 − |d| and z = 1 − r², so
/// with n = 15 the centre of pixel (7, 11), v = 23/15 − 1, is the sun for
/// sin e = 1 − (8/15)².
#[test]
fn makesky_puts_the_sun_where_the_mapping_says() {
    let dir = temp_dir();
    let f = dir.join("sun.exr");
    let r = 23.0f64 / 15.0 - 1.0;
    let e = (1.0 - r * r).asin().to_degrees();
    let o = run(&["makesky", "--outfile", s(&f), "--resolution", "15", "--elevation", &format!("{e:.9}")]);
    assert_eq!(o.code, 0, "{}", o.err);
    let im = pbrt::image::read(&f).unwrap().image;
    let lum = |x: i32, y: i32| RGB.iter().map(|c| px(&im, x, y, c)).sum::<f32>();
    let sun = lum(7, 11);
    for y in 0..15 {
        for x in 0..15 {
            if (x, y) != (7, 11) {
                assert!(sun > 100.0 * lum(x, y), "({x}, {y}): {} vs sun {sun}", lum(x, y));
            }
        }
    }
}

#[test]
fn makesky_checks_its_ranges() {
    let dir = temp_dir();
    let f = dir.join("sky.exr");
    let cases: &[(&[&str], &str)] = &[
        (&["makesky"], "imgtool makesky: --outfile must be specified\n"),
        (&["makesky", "--outfile", s(&f), "--albedo", "1.5"], "imgtool makesky: --albedo must be between 0 and 1\n"),
        (&["makesky", "--outfile", s(&f), "--albedo", "nan"], "imgtool makesky: --albedo must be between 0 and 1\n"),
        (
            &["makesky", "--outfile", s(&f), "--turbidity", "1.6"],
            "imgtool makesky: --turbidity must be between 1.7 and 10.\n",
        ),
        (
            &["makesky", "--outfile", s(&f), "--elevation", "90.5"],
            "imgtool makesky: --elevation must be between 0. and 90.\n",
        ),
        (&["makesky", "--outfile", s(&f), "--resolution", "0"], "imgtool makesky: --resolution must be >= 1\n"),
        (&["makesky", "--outfile", s(&f), "extra"], "imgtool makesky: argument extra invalid\n"),
    ];
    for (args, want) in cases {
        let o = run(args);
        assert_eq!(o.code, 1, "{args:?}");
        assert!(o.err.starts_with(want), "{args:?}: {}", o.err);
    }
    assert!(!f.exists());
}

// ---------------------------------------------------------------------------
// falsecolor

fn srgb_to_linear(v: f64) -> f64 {
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

#[test]
fn falsecolor_ramp_spans_viridis() {
    let dir = temp_dir();
    let f = dir.join("ramp.exr");
    let o = run(&["falsecolor", "--ramp", "--outfile", s(&f)]);
    assert_eq!(o.code, 0, "{}", o.err);
    let im = pbrt::image::read(&f).unwrap().image;
    assert_eq!(im.resolution(), [10, 300]);
    assert_eq!(im.format(), pbrt::image::PixelFormat::Half);
    // matplotlib's viridis end points, top (value 1) and bottom (value 0).
    let top = [0.993248, 0.906157, 0.143936];
    let bottom = [0.267004, 0.004874, 0.329415];
    for (y, want) in [(0, top), (299, bottom)] {
        for x in [0, 9] {
            for (c, w) in RGB.iter().zip(want) {
                let got = px(&im, x, y, c) as f64;
                assert!((got - srgb_to_linear(w)).abs() < 1e-3 * srgb_to_linear(w) + 1e-6, "({x}, {y}) {c}");
            }
        }
    }
    // Row y has value (299 − y)/299 and takes entry ⌊v·256⌋.
    let v = pbrt::image::colormap::VIRIDIS;
    for y in [1, 100, 150, 298] {
        let i = (((299 - y) as f32 / 299.0) * 256.0) as usize;
        let g = px(&im, 3, y, "G") as f64;
        assert!((g - srgb_to_linear(v[i.min(255)][1] as f64)).abs() < 2e-3 * g.max(1e-3), "row {y}");
    }
}

#[test]
fn falsecolor_maps_channel_averages() {
    let dir = temp_dir();
    let (fi, fo, fp) = (dir.join("in.exr"), dir.join("out.exr"), dir.join("pm.exr"));
    // Channel averages −0.5, 0, 1, 2 in a 4×1 image.
    let avgs = [-0.5f32, 0.0, 1.0, 2.0];
    write_plain(&fi, &float_image(4, 1, RGB, |x, _, c| avgs[x as usize] + [0.3, -0.1, -0.2][c]));
    // Default max = max |average| = 2.
    assert_eq!(run(&["falsecolor", "--outfile", s(&fo), s(&fi)]).code, 0);
    let im = pbrt::image::read(&fo).unwrap().image;
    let v = pbrt::image::colormap::VIRIDIS;
    for (x, want) in [(0, v[0]), (1, v[0]), (2, v[128]), (3, v[255])] {
        for (c, w) in RGB.iter().zip(want) {
            let w = srgb_to_linear(w as f64);
            assert!((px(&im, x, 0, c) as f64 - w).abs() < 1e-3 * w + 1e-6, "x {x} {c}");
        }
    }
    // --plusminus with --maxvalue 4: green v/4 for positive, red |v|/4 for negative.
    assert_eq!(run(&["falsecolor", "--plusminus", "--maxvalue", "4", "--outfile", s(&fp), s(&fi)]).code, 0);
    let pm = pbrt::image::read(&fp).unwrap().image;
    let cases = [(0, [0.125, 0.0, 0.0]), (1, [0.0, 0.0, 0.0]), (2, [0.0, 0.25, 0.0]), (3, [0.0, 0.5, 0.0])];
    for (x, want) in cases {
        for (c, w) in RGB.iter().zip(want) {
            let w = srgb_to_linear(w);
            assert!((px(&pm, x, 0, c) as f64 - w).abs() < 1e-3 * w + 1e-6, "x {x} {c}");
        }
    }
    let o = run(&["falsecolor", "--outfile", s(&fo)]);
    assert!(o.code == 1 && o.err.starts_with("imgtool falsecolor: expecting input image filename.\n"));
    let o = run(&["falsecolor", s(&fi)]);
    assert!(o.code == 1 && o.err.starts_with("imgtool falsecolor: expecting --outfile filename.\n"));
    let o = run(&["falsecolor", "--outfile", s(&fo), s(&fi), "more"]);
    assert!(o.code == 1 && o.err.starts_with("imgtool falsecolor: more: unknown command flag\n"));
}
