//! Agreement with pbrt-v4 (issue 7 §4): the reference scenes rendered at
//! 64 samples per pixel with their own sampler, compared with the images
//! pbrt-v4 rendered of them (`tests/data/reference-renders/`, see its
//! PROVENANCE.md):
//!
//! - each channel's mean within 1 % of pbrt-v4's 1024 spp image's;
//! - our MSE against pbrt-v4's 1024 spp image at most 1.2 times pbrt-v4's
//!   own 64 spp image's MSE against it (`results.json` → `mse64`);
//! - and, because our samplers and the order samples are drawn in are
//!   pbrt-v4's, our 64 spp image is close to pbrt-v4's own 64 spp image
//!   sample for sample: their MSE is under a quarter of `mse64` (measured:
//!   1e-11 to 1e-7 on most scenes, 5–8 % of `mse64` on the dielectric and
//!   bump-mapping scenes).
//!
//! Scenes that need later issues (coated materials, media) must fail with
//! an error naming the directive and its location.

mod common;

use std::path::{Path, PathBuf};

use common::render::{channel_means, mse, read_image, render_text, try_render_text, Settings};

fn data() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data")
}

/// pbrt-v4's figures for one scene from `results.json`: the 1024 spp
/// channel means and the 64 spp MSE.
fn pbrt_v4_figures(scene: &str) -> ([f64; 3], f64) {
    let text = std::fs::read_to_string(data().join("reference-renders/results.json")).unwrap();
    // A tiny extraction, enough for this file's fixed layout: find the
    // scene's object, then its "1024" means and "mse64" value.
    let start = text.find(&format!("\"{scene}\": {{")).expect("scene in results.json");
    let body = &text[start..];
    let number_after = |s: &str, key: &str| -> f64 {
        let i = s.find(key).unwrap_or_else(|| panic!("{key} in {scene}")) + key.len();
        let rest = s[i..].trim_start_matches([':', ' ', '"']);
        let end = rest.find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-')).unwrap();
        rest[..end].parse().unwrap()
    };
    let means_1024 = &body[body.find("\"1024\"").unwrap()..];
    let means = [
        number_after(means_1024, "\"R\""),
        number_after(means_1024, "\"G\""),
        number_after(means_1024, "\"B\""),
    ];
    let mse64 = &body[body.find("\"mse64\"").unwrap()..];
    (means, number_after(mse64, "\"mse\""))
}

fn check_scene(scene: &str) {
    check_scene_with(scene, "path", true);
}

/// Renders `scene` with its `Integrator "path"` replaced by `integrator`;
/// `same_samples`: whether the render must also match pbrt-v4's 64 spp
/// image sample for sample (only when the integrator draws the same
/// dimensions as pbrt-v4's run did).
fn check_scene_with(scene: &str, integrator: &str, same_samples: bool) {
    let dir = data().join("reference-scenes");
    let text = std::fs::read_to_string(dir.join(format!("{scene}.pbrt"))).unwrap();
    let text = text.replace("Integrator \"path\"", &format!("Integrator \"{integrator}\""));
    let ours = render_text(&text, &Settings { spp: Some(64), search_dir: Some(dir), ..Default::default() });
    let reference = read_image(&data().join(format!("reference-renders/{scene}_1024.exr")));
    let (v4_means, v4_mse) = pbrt_v4_figures(scene);
    let m = channel_means(&ours);
    let e = mse(&ours, &reference);
    eprintln!("{scene}: means {m:?} (pbrt-v4 {v4_means:?}), MSE {e:.4e} (pbrt-v4 {v4_mse:.4e}, ratio {:.2})", e / v4_mse);
    for c in 0..3 {
        assert!((m[c] - v4_means[c]).abs() <= 0.01 * v4_means[c], "{scene} channel {c}: {} vs pbrt-v4 {}", m[c], v4_means[c]);
    }
    assert!(e <= 1.2 * v4_mse, "{scene}: MSE {e} vs pbrt-v4's {v4_mse} at 64 spp");
    if !same_samples {
        return;
    }
    let v4_64 = read_image(&data().join(format!("reference-renders/{scene}_64.exr")));
    let same = mse(&ours, &v4_64);
    eprintln!("{scene}: MSE against pbrt-v4's own 64 spp image {same:.3e}");
    assert!(same < 0.25 * v4_mse, "{scene}: {same} against pbrt-v4's 64 spp image");
}

#[test]
fn cornell() {
    check_scene("01_cornell");
}

#[test]
fn dof_gaussian() {
    check_scene("02_dof_gaussian");
}

#[test]
fn ortho_box_point_spot() {
    check_scene("03_ortho_box_point_spot");
}

#[test]
fn spherical_equalarea() {
    check_scene("04_spherical_equalarea");
}

#[test]
fn envmap_spheres() {
    check_scene("05_envmap_spheres");
}

#[test]
fn dielectric_conductor() {
    check_scene("06_dielectric_conductor");
}

#[test]
fn textures() {
    check_scene("07_textures");
}

#[test]
fn bump_alpha() {
    check_scene("10_bump_alpha");
}

/// pbrt-v4's default integrator, `volpath`, renders a scene without media
/// as `path` does: the same yardsticks against pbrt-v4's `path` images
/// (measured: MSE 1.02 and 1.05 times pbrt-v4's own 64 spp MSE). It draws
/// one more sample per bounce, so it is not compared sample by sample.
#[test]
fn volpath_agrees_with_path() {
    check_scene_with("01_cornell", "volpath", false);
    check_scene_with("06_dielectric_conductor", "volpath", false);
}

#[test]
fn later_features_are_refused_where_they_are_used() {
    let dir = data().join("reference-scenes");
    for (scene, what) in [("08_coated_mix_instances", "coateddiffuse"), ("09_media_volpath", "MakeNamedMedium")] {
        let text = std::fs::read_to_string(dir.join(format!("{scene}.pbrt"))).unwrap();
        let e = try_render_text(&text, &Settings { spp: Some(1), search_dir: Some(dir.clone()), ..Default::default() })
            .unwrap_err();
        assert!(e.contains(what), "{scene}: {e}");
        assert!(e.split(':').nth(1).is_some_and(|l| l.trim().parse::<u32>().is_ok()), "{scene}: no line in {e}");
    }
}
