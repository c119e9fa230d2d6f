//! The `pbrt` command's render-time options, end to end: `--pixelmaterial`
//! (against the analytic hit), `--mse-reference-image`/`--mse-reference-out`
//! (one line per sample, as pbrt-v4 writes them with a reference image:
//! waves of one sample), and Ctrl-C (SIGINT writes the image rendered so
//! far, with the samples per pixel it has, and exits 130).

mod common;

use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

/// A fresh scratch folder for this test, removed when the guard is dropped.
fn temp_dir(tag: &str) -> common::TestDir {
    common::temp_dir(&format!("render-cli-{tag}"))
}

fn pbrt(dir: &Path, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_pbrt")).args(args).current_dir(dir).output().unwrap()
}

const BOX: &str = r#"LookAt 0 0 -3.9  0 0 0  0 1 0
Camera "perspective" "float fov" [ 37 ]
Sampler "independent" "integer pixelsamples" [ 8 ]
Integrator "path" "integer maxdepth" [ 3 ]
Film "rgb" "integer xresolution" [ 32 ] "integer yresolution" [ 32 ]
WorldBegin
AttributeBegin
  AreaLightSource "diffuse" "rgb L" [ 10 10 10 ]
  Shape "bilinearmesh" "point3 P" [ -0.3 0.99 -0.3  0.3 0.99 -0.3  -0.3 0.99 0.3  0.3 0.99 0.3 ]
      "normal N" [ 0 -1 0  0 -1 0  0 -1 0  0 -1 0 ]
AttributeEnd
MakeNamedMaterial "white" "string type" "diffuse" "rgb reflectance" [ 0.7 0.7 0.7 ]
NamedMaterial "white"
Shape "trianglemesh" "integer indices" [ 0 1 2 0 2 3  4 5 6 4 6 7  8 9 10 8 10 11 ]
    "point3 P" [ -1 -1 -1  1 -1 -1  1 -1 1  -1 -1 1  -1 1 -1  1 1 -1  1 1 1  -1 1 1  -1 -1 1  1 -1 1  1 1 1  -1 1 1 ]
"#;

#[test]
fn pixelmaterial_reports_the_surface_at_the_pixel() {
    let dir = temp_dir("pixel");
    std::fs::write(dir.join("box.pbrt"), BOX).unwrap();
    let o = pbrt(&dir, &["--quiet", "--pixelmaterial", "16,16", "box.pbrt"]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.contains("Intersection depth 1") && out.contains("Named material: white"), "{out}");
    // The centre pixel's ray goes straight to the back wall at z = 1:
    // distance 4.9 from the camera at z = -3.9 (within the pixel's width).
    let d: f32 = out
        .lines()
        .find_map(|l| l.strip_prefix("Distance from camera: "))
        .expect("distance line")
        .trim()
        .parse()
        .unwrap();
    assert!((d - 4.9).abs() < 0.02, "{out}");
    assert!(!dir.join("pbrt.exr").exists(), "no image is rendered");
    // A pixel that sees nothing.
    let sky = BOX.replace("NamedMaterial \"white\"\nShape", "NamedMaterial \"white\"\n#Shape");
    std::fs::write(dir.join("sky.pbrt"), sky.replace("    \"point3 P\" [ -1 -1 -1", "#")).unwrap();
    let o = pbrt(&dir, &["--quiet", "--pixelmaterial", "0,0", "sky.pbrt"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("No geometry visible at specified pixel."));
}

#[test]
fn mse_reference_output_has_one_line_per_sample() {
    let dir = temp_dir("mse");
    std::fs::write(dir.join("box.pbrt"), BOX).unwrap();
    // A high-sample render of our own is the reference.
    let o = pbrt(&dir, &["--quiet", "--spp", "256", "--seed", "9", "--outfile", "ref.exr", "box.pbrt"]);
    assert_eq!(o.status.code(), Some(0));
    let o = pbrt(
        &dir,
        &["--quiet", "--mse-reference-image", "ref.exr", "--mse-reference-out", "mse.txt", "--outfile", "out.exr", "box.pbrt"],
    );
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(dir.join("mse.txt")).unwrap();
    let rows: Vec<(i32, f64)> = text
        .lines()
        .map(|l| {
            let (a, b) = l.split_once(", ").expect("\"spp, mse\"");
            (a.parse().unwrap(), b.parse().unwrap())
        })
        .collect();
    assert_eq!(rows.iter().map(|r| r.0).collect::<Vec<_>>(), (1..=8).collect::<Vec<_>>(), "{text}");
    assert!(rows[7].1 < rows[0].1, "the error falls: {text}");
    // The last line is the MSE of the written image against the reference,
    // computed here independently, and recorded in its metadata.
    let read = |n: &str| pbrt::image::io::read(&dir.join(n)).unwrap();
    let (out, reference) = (read("out.exr"), read("ref.exr"));
    let mut sum = 0.0f64;
    let (w, h) = (out.image.width(), out.image.height());
    for y in 0..h as i32 {
        for x in 0..w as i32 {
            for c in 0..3 {
                let d = out.image.get_channel_clamp([x, y], c) as f64 - reference.image.get_channel_clamp([x, y], c) as f64;
                sum += d * d;
            }
        }
    }
    let mse = sum / (3 * w * h) as f64;
    assert!((rows[7].1 - mse).abs() <= 1e-3 * mse, "{} vs {mse}", rows[7].1);
    let recorded = out.metadata.mse.expect("MSE in the metadata") as f64;
    assert!((recorded - mse).abs() <= 1e-3 * mse);
}

#[test]
fn ctrl_c_writes_the_image_rendered_so_far() {
    let dir = temp_dir("sigint");
    let slow = BOX.replace("\"integer pixelsamples\" [ 8 ]", "\"integer pixelsamples\" [ 65536 ]");
    std::fs::write(dir.join("slow.pbrt"), slow).unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_pbrt"))
        .args(["--quiet", "--outfile", "out.exr", "slow.pbrt"])
        .current_dir(&dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    let kill = Command::new("kill").args(["-INT", &child.id().to_string()]).status().unwrap();
    assert!(kill.success());
    let o = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    let img = pbrt::image::io::read(&dir.join("out.exr")).expect("the partial image is written");
    let spp = img.metadata.samples_per_pixel.expect("spp in the metadata");
    assert!(spp > 0 && spp < 65536, "{spp}");
    // Every pixel has its samples: no pixel of the lit room (the central
    // 16x16; the box is open at the sides) is black.
    for y in 8..24 {
        for x in 8..24 {
            assert!(img.image.get_channel_clamp([x, y], 1) > 0.0, "pixel ({x},{y}) is black");
        }
    }
}

/// `--quick` (pbrt-v4): a quarter of the resolution and one sample per
/// pixel (except for the independent sampler, which pbrt-v4 leaves alone);
/// `--write-partial-images` writes the image after every wave, so
/// it is there with the final samples per pixel at the end as well.
#[test]
fn quick_and_partial_images() {
    let dir = temp_dir("quick");
    std::fs::write(dir.join("box.pbrt"), BOX).unwrap();
    std::fs::write(dir.join("zbox.pbrt"), BOX.replace("\"independent\"", "\"zsobol\"")).unwrap();
    for (scene, spp) in [("zbox.pbrt", 1), ("box.pbrt", 8)] {
        let o = pbrt(&dir, &["--quiet", "--quick", "--outfile", "q.exr", scene]);
        assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
        let q = pbrt::image::io::read(&dir.join("q.exr")).unwrap();
        assert_eq!(q.image.resolution(), [8, 8]);
        assert_eq!(q.metadata.samples_per_pixel, Some(spp), "{scene}");
    }
    let o = pbrt(&dir, &["--quiet", "--write-partial-images", "--outfile", "p.exr", "box.pbrt"]);
    assert_eq!(o.status.code(), Some(0));
    let p = pbrt::image::io::read(&dir.join("p.exr")).unwrap();
    assert_eq!(p.metadata.samples_per_pixel, Some(8));
}
