//! The renderer against closed forms (spec §5 and pbrt-v4's
//! `integrators_test.cpp`): white-furnace scenes whose exact radiance is
//! known for every integrator and sampler, a point light over a diffuse
//! plane (E = I cos θ / r²), a spot light's cone, a diffuse sphere under a
//! uniform sky, convergence as 1/spp, and thread-count determinism.

mod common;

use common::render::{channel_means, mse, render_text, rgb, try_render_text, Settings};

const SAMPLERS: &[&str] = &["halton", "paddedsobol", "zsobol", "sobol", "independent", "stratified", "pmj02bn"];

/// pbrt-v4's furnace scenes, from inside a reversed unit sphere of diffuse
/// reflectance 0.5 (the camera at its centre): a point light of intensity
/// π at the centre gives irradiance π, so direct radiance 0.5, and every
/// further bounce halves it; an emitting sphere with Le = 0.5 the same.
/// The series to `maxdepth` 8 sums to 1 − 2⁻⁹.
fn furnace_scene(sampler: &str, integrator: &str, light: &str) -> String {
    let (light_line, area) = match light {
        "point" => ("LightSource \"point\" \"rgb I\" [ 1 1 1 ] \"float scale\" [ 3.14159265 ]\n".to_string(), ""),
        "points4" => ("LightSource \"point\" \"rgb I\" [ 1 1 1 ] \"float scale\" [ 0.785398163 ]\n".repeat(4), ""),
        _ => (String::new(), "AreaLightSource \"diffuse\" \"rgb L\" [ 1 1 1 ] \"float scale\" [ 0.5 ]\n"),
    };
    let sampler_line = if sampler == "stratified" {
        "Sampler \"stratified\" \"integer xsamples\" [ 16 ] \"integer ysamples\" [ 16 ]".to_string()
    } else {
        format!("Sampler \"{}\" \"integer pixelsamples\" [ 256 ]", sampler)
    };
    format!(
        "LookAt 0 0 0  0 0 1  0 1 0\n\
         Camera \"perspective\" \"float fov\" [ 45 ]\n\
         {sampler_line}\n\
         Integrator \"{integrator}\" \"integer maxdepth\" [ 8 ]\n\
         PixelFilter \"box\"\n\
         Film \"rgb\" \"integer xresolution\" [ 10 ] \"integer yresolution\" [ 10 ]\n\
         WorldBegin\n\
         {light_line}\
         Material \"diffuse\" \"rgb reflectance\" [ 0.5 0.5 0.5 ]\n\
         {area}\
         ReverseOrientation\n\
         Shape \"sphere\" \"float radius\" [ 1 ]\n"
    )
}

/// pbrt-v4's `CheckSceneAverage`: the mean over pixels and channels within
/// 0.025 of the expected value.
fn check_average(text: &str, expected: f64, what: &str) {
    let img = render_text(text, &Settings::default());
    let m = channel_means(&img);
    let avg = (m[0] + m[1] + m[2]) / 3.0;
    assert!((avg - expected).abs() < 0.025, "{what}: average {avg} (R/G/B {m:?}), expected {expected}");
}

#[test]
fn furnace_path_and_volpath_every_sampler() {
    let expected = 1.0 - 0.5f64.powi(9);
    for integrator in ["path", "volpath"] {
        for sampler in SAMPLERS {
            for light in ["point", "points4", "area"] {
                let text = furnace_scene(sampler, integrator, light);
                check_average(&text, expected, &format!("{integrator}, {sampler}, {light}"));
            }
        }
    }
}

#[test]
fn furnace_simplepath() {
    let expected = 1.0 - 0.5f64.powi(9);
    for light in ["point", "area"] {
        let text = furnace_scene("halton", "simplepath", light);
        check_average(&text, expected, &format!("simplepath, {light}"));
    }
    // Without light sampling only emission found by BSDF sampling counts
    // (a point light is never hit, so use the emitting sphere).
    let text = furnace_scene("halton", "simplepath", "area")
        .replace("\"integer maxdepth\" [ 8 ]", "\"integer maxdepth\" [ 8 ] \"bool samplelights\" [ false ]");
    check_average(&text, expected, "simplepath without light sampling");
    let text = furnace_scene("halton", "simplepath", "area")
        .replace("\"integer maxdepth\" [ 8 ]", "\"integer maxdepth\" [ 8 ] \"bool samplebsdf\" [ false ]");
    check_average(&text, expected, "simplepath with uniform directions");
}

#[test]
fn furnace_randomwalk() {
    // Uniform sphere sampling is noisy: more samples and pixels.
    let text = furnace_scene("sobol", "randomwalk", "area")
        .replace("[ 256 ]", "[ 1024 ]")
        .replace("[ 10 ]", "[ 16 ]");
    check_average(&text, 1.0 - 0.5f64.powi(9), "randomwalk");
}

#[test]
fn ambient_occlusion_open_and_closed() {
    // Looking down at a plane with nothing above it: fully open, so the
    // illuminant normalised to luminance 1, which is RGB (1,1,1) in sRGB.
    let open = "LookAt 0 1 0  0 0 0  0 0 1\nCamera \"orthographic\"\nSampler \"halton\" \"integer pixelsamples\" [ 16 ]\n\
        Integrator \"ambientocclusion\"\nFilm \"rgb\" \"integer xresolution\" [ 8 ] \"integer yresolution\" [ 8 ]\n\
        WorldBegin\nShape \"bilinearmesh\" \"point3 P\" [ -5 0 -5  5 0 -5  -5 0 5  5 0 5 ]\n";
    let m = channel_means(&render_text(open, &Settings::default()));
    for c in m {
        assert!((c - 1.0).abs() < 0.01, "open AO {m:?}");
    }
    // Inside a closed sphere: fully occluded, unless maxdistance is below
    // the distance to the wall (radius 1 from the centre).
    let closed = furnace_scene("halton", "ambientocclusion", "none").replace("\"integer maxdepth\" [ 8 ]", "");
    let m = channel_means(&render_text(&closed, &Settings::default()));
    assert!(m.iter().all(|&c| c < 1e-6), "closed AO {m:?}");
}

/// A point light at height h over a diffuse plane of reflectance ρ seen by
/// an orthographic camera from above: the radiance at (x, z) is
/// ρ/π · I h / (x² + z² + h²)^{3/2}. Each pixel is compared with that
/// radiance averaged over the pixel (8×8 quadrature).
#[test]
fn point_light_over_plane_falls_with_cos_over_r2() {
    let (h, rho, intensity) = (1.0f64, 0.5f64, 2.0f64);
    let n = 16usize;
    let text = format!(
        "LookAt 0 5 0  0 0 0  0 0 1\n\
         Camera \"orthographic\" \"float screenwindow\" [ -2 2 -2 2 ]\n\
         Sampler \"halton\" \"integer pixelsamples\" [ 1024 ]\n\
         Integrator \"path\" \"integer maxdepth\" [ 1 ]\n\
         PixelFilter \"box\"\n\
         Film \"rgb\" \"integer xresolution\" [ {n} ] \"integer yresolution\" [ {n} ]\n\
         WorldBegin\n\
         LightSource \"point\" \"point3 from\" [ 0 {h} 0 ] \"rgb I\" [ 1 1 1 ] \"float scale\" [ {intensity} ]\n\
         Material \"diffuse\" \"rgb reflectance\" [ {rho} {rho} {rho} ]\n\
         Shape \"bilinearmesh\" \"point3 P\" [ -5 0 -5  5 0 -5  -5 0 5  5 0 5 ]\n"
    );
    let img = render_text(&text, &Settings::default());
    let radiance = |x: f64, z: f64| rho / std::f64::consts::PI * intensity * h / (x * x + z * z + h * h).powf(1.5);
    let px = 4.0 / n as f64;
    let mut worst = 0.0f64;
    for j in 0..n {
        for i in 0..n {
            // Camera +x is image right; looking down -y with up +z, image
            // right is world -x and image down is world -z.
            let mut expected = 0.0;
            for a in 0..8 {
                for b in 0..8 {
                    let sx = 2.0 - (i as f64 + (a as f64 + 0.5) / 8.0) * px;
                    let sz = 2.0 - (j as f64 + (b as f64 + 0.5) / 8.0) * px;
                    expected += radiance(sx, sz) / 64.0;
                }
            }
            let v = rgb(&img, i, j);
            for c in v {
                worst = worst.max(((c as f64) - expected).abs() / expected);
            }
        }
    }
    // Wavelength sampling makes each channel noisy: at 1024 spp the worst
    // channel of the worst pixel is within 1 % (about 0.3 % measured).
    assert!(worst < 0.01, "worst relative error {worst}");
}

/// A spot light pointing straight down at a plane: full intensity inside
/// `coneangle − conedeltaangle`, pbrt-v4's smoothstep falloff to zero at
/// `coneangle`, nothing outside; I(θ)·cos θ / r² with a diffuse plane.
#[test]
fn spot_light_cone() {
    let (h, cone, delta) = (2.0f64, 30.0f64, 10.0f64);
    let n = 32usize;
    let text = format!(
        "LookAt 0 5 0  0 0 0  0 0 1\n\
         Camera \"orthographic\" \"float screenwindow\" [ -1.5 1.5 -1.5 1.5 ]\n\
         Sampler \"halton\" \"integer pixelsamples\" [ 256 ]\n\
         Integrator \"path\" \"integer maxdepth\" [ 1 ]\n\
         PixelFilter \"box\" \"float xradius\" [ 0.5 ] \"float yradius\" [ 0.5 ]\n\
         Film \"rgb\" \"integer xresolution\" [ {n} ] \"integer yresolution\" [ {n} ]\n\
         WorldBegin\n\
         LightSource \"spot\" \"point3 from\" [ 0 {h} 0 ] \"point3 to\" [ 0 0 0 ] \"rgb I\" [ 1 1 1 ]\n\
             \"float coneangle\" [ {cone} ] \"float conedeltaangle\" [ {delta} ]\n\
         Material \"diffuse\" \"rgb reflectance\" [ 1 1 1 ]\n\
         Shape \"bilinearmesh\" \"point3 P\" [ -5 0 -5  5 0 -5  -5 0 5  5 0 5 ]\n"
    );
    let img = render_text(&text, &Settings { ..Default::default() });
    let cos_total = cone.to_radians().cos();
    let cos_falloff = (cone - delta).to_radians().cos();
    let smoothstep = |x: f64, a: f64, b: f64| {
        let t = ((x - a) / (b - a)).clamp(0.0, 1.0);
        t * t * (3.0 - 2.0 * t)
    };
    let px = 3.0 / n as f64;
    let radiance = |x: f64, z: f64| {
        let r2 = x * x + z * z + h * h;
        let cos = h / r2.sqrt();
        smoothstep(cos, cos_total, cos_falloff) * cos / r2 / std::f64::consts::PI
    };
    let (mut inside, mut outside) = (0, 0);
    for j in 0..n {
        for i in 0..n {
            // The smoothstep is C¹, so the pixel average (8×8 quadrature) is
            // the value to compare with, edges of the cone included.
            let mut expected = 0.0;
            for a in 0..8 {
                for b in 0..8 {
                    let x = 1.5 - (i as f64 + (a as f64 + 0.5) / 8.0) * px;
                    let z = 1.5 - (j as f64 + (b as f64 + 0.5) / 8.0) * px;
                    expected += radiance(x, z) / 64.0;
                }
            }
            let v = rgb(&img, i, j)[1] as f64;
            if expected == 0.0 {
                outside += 1;
                assert!(v < 1e-6, "pixel ({i},{j}) outside the cone has {v}");
            } else {
                inside += 1;
                assert!((v - expected).abs() <= 0.02 * expected + 1e-4, "pixel ({i},{j}): {v} vs {expected}");
            }
        }
    }
    assert!(inside > 50 && outside > 50, "{inside} inside, {outside} outside");
}

/// A convex diffuse object under a uniform sky only sees the sky: its
/// radiance is ρ L, the background L.
#[test]
fn diffuse_sphere_under_uniform_sky() {
    let text = "LookAt 0 0 -5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" [ 30 ]\n\
        Sampler \"zsobol\" \"integer pixelsamples\" [ 256 ]\nIntegrator \"volpath\" \"integer maxdepth\" [ 5 ]\n\
        Film \"rgb\" \"integer xresolution\" [ 24 ] \"integer yresolution\" [ 24 ]\nPixelFilter \"box\"\n\
        WorldBegin\nLightSource \"infinite\" \"rgb L\" [ 1 1 1 ]\n\
        Material \"diffuse\" \"rgb reflectance\" [ 0.5 0.5 0.5 ]\nShape \"sphere\" \"float radius\" [ 1 ]\n";
    let img = render_text(text, &Settings::default());
    // The sphere subtends a half-angle of asin(1/5) = 11.5°: the central
    // pixels are on it, the corners off it.
    for (x, y, expected) in [(12, 12, 0.5), (11, 11, 0.5), (0, 0, 1.0), (23, 23, 1.0), (0, 12, 1.0)] {
        let v = rgb(&img, x, y);
        for c in v {
            assert!(((c as f64) - expected).abs() < 0.01, "pixel ({x},{y}) {v:?}, expected {expected}");
        }
    }
}

/// The small scene for the convergence and determinism checks: a box with
/// an area light and a sphere.
fn small_box(sampler: &str, spp: i32) -> String {
    format!(
        "LookAt 0 1 3.2  0 1 0  0 1 0\nCamera \"perspective\" \"float fov\" [ 40 ]\n\
         Sampler \"{sampler}\" \"integer pixelsamples\" [ {spp} ]\nIntegrator \"path\" \"integer maxdepth\" [ 4 ]\n\
         Film \"rgb\" \"integer xresolution\" [ 24 ] \"integer yresolution\" [ 24 ]\nWorldBegin\n\
         AttributeBegin\nAreaLightSource \"diffuse\" \"rgb L\" [ 8 8 8 ]\n\
         Shape \"bilinearmesh\" \"point3 P\" [ -0.3 1.99 -0.3  0.3 1.99 -0.3  -0.3 1.99 0.3  0.3 1.99 0.3 ]\n\
             \"normal N\" [ 0 -1 0  0 -1 0  0 -1 0  0 -1 0 ]\nAttributeEnd\n\
         Material \"diffuse\" \"rgb reflectance\" [ 0.7 0.7 0.7 ]\n\
         Shape \"trianglemesh\" \"integer indices\" [ 0 1 2 0 2 3  4 5 6 4 6 7  8 9 10 8 10 11 ]\n\
             \"point3 P\" [ -1 0 -1  1 0 -1  1 0 1  -1 0 1  -1 2 -1  -1 2 1  1 2 1  1 2 -1  -1 0 -1  -1 2 -1  1 2 -1  1 0 -1 ]\n\
         Material \"diffuse\" \"rgb reflectance\" [ 0.6 0.1 0.1 ]\n\
         Shape \"trianglemesh\" \"integer indices\" [ 0 1 2 0 2 3 ] \"point3 P\" [ -1 0 -1  -1 0 1  -1 2 1  -1 2 -1 ]\n\
         AttributeBegin\nTranslate 0.3 0.4 0\nMaterial \"conductor\" \"float roughness\" [ 0.2 ]\n\
         Shape \"sphere\" \"float radius\" [ 0.4 ]\nAttributeEnd\n"
    )
}

/// MSE against a high-sample render falls as 1/spp: with independent
/// samples, MSE(n) = σ²(1/n + 1/N); from 4 to 16 spp against N = 1024 the
/// ratio is 3.77. Accept 2.8 to 5 (the estimate of σ² from 576 pixels has
/// a few per cent of noise; correlated estimates would fall faster).
#[test]
fn mse_falls_as_one_over_spp() {
    let reference = render_text(&small_box("independent", 1024), &Settings { seed: 7, ..Default::default() });
    let e4 = mse(&render_text(&small_box("independent", 4), &Settings { seed: 1, ..Default::default() }), &reference);
    let e16 = mse(&render_text(&small_box("independent", 16), &Settings { seed: 2, ..Default::default() }), &reference);
    let ratio = e4 / e16;
    assert!((2.8..5.0).contains(&ratio), "MSE 4 spp {e4}, 16 spp {e16}, ratio {ratio}");
}

#[test]
fn same_image_for_any_thread_count() {
    for sampler in ["zsobol", "halton", "independent"] {
        let a = render_text(&small_box(sampler, 8), &Settings { threads: 1, ..Default::default() });
        let b = render_text(&small_box(sampler, 8), &Settings { threads: 2, ..Default::default() });
        let c = render_text(&small_box(sampler, 8), &Settings { threads: 3, ..Default::default() });
        assert_eq!(mse(&a, &b), 0.0, "{sampler}: 1 vs 2 threads");
        assert_eq!(mse(&a, &c), 0.0, "{sampler}: 1 vs 3 threads");
    }
}

#[test]
fn seed_changes_the_noise_not_the_mean() {
    let a = render_text(&small_box("independent", 64), &Settings { seed: 1, ..Default::default() });
    let b = render_text(&small_box("independent", 64), &Settings { seed: 2, ..Default::default() });
    assert!(mse(&a, &b) > 0.0);
    let (ma, mb) = (channel_means(&a), channel_means(&b));
    for c in 0..3 {
        assert!((ma[c] - mb[c]).abs() < 0.03 * ma[c], "{ma:?} vs {mb:?}");
    }
}

#[test]
fn media_and_later_integrators_are_refused_at_their_location() {
    let base = small_box("independent", 1);
    let e = try_render_text(&base.replace("WorldBegin", "WorldBegin\nMakeNamedMedium \"fog\" \"string type\" \"homogeneous\""), &Settings::default())
        .unwrap_err();
    assert!(e.contains("fog") && e.contains(":7:"), "{e}");
    let e = try_render_text(&base.replace("Integrator \"path\"", "Integrator \"bdpt\""), &Settings::default()).unwrap_err();
    assert!(e.contains("bdpt") && e.contains(":4:"), "{e}");
    let e = try_render_text(&base.replace("Integrator \"path\"", "Integrator \"pathh\""), &Settings::default()).unwrap_err();
    assert!(e.contains("integrator type unknown"), "{e}");
}

/// `plymesh` displacement reads the scene's float textures now: a flat
/// quad at z = 0 with normals +z, displaced by a constant 0.25 texture
/// after edge splitting, lies at z = 0.25 (issue 6 left this to the
/// renderer's textures).
#[test]
fn plymesh_displacement_uses_the_scene_texture() {
    let dir = common::temp_dir("displace");
    std::fs::write(
        dir.join("quad.ply"),
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n\
         property float nx\nproperty float ny\nproperty float nz\nproperty float u\nproperty float v\n\
         element face 2\nproperty list uchar int vertex_indices\nend_header\n\
         0 0 0 0 0 1 0 0\n1 0 0 0 0 1 1 0\n1 1 0 0 0 1 1 1\n0 1 0 0 0 1 0 1\n3 0 1 2\n3 0 2 3\n",
    )
    .unwrap();
    let text = "WorldBegin\nTexture \"d\" \"float\" \"constant\" \"float value\" [ 0.25 ]\n\
        Shape \"plymesh\" \"string filename\" \"quad.ply\" \"texture displacement\" \"d\" \"float edgelength\" [ 0.3 ]\n";
    let (desc, mut reporter) =
        pbrt::render::describe_string(text, Default::default(), Some(&dir)).expect("scene builds");
    let created = pbrt::render::create_scene(&desc, &mut reporter).expect("scene is created");
    let b = created.scene.aggregate.bounds();
    assert!((b.min.z - 0.25).abs() < 1e-5 && (b.max.z - 0.25).abs() < 1e-5, "{b:?}");
    // Edge splitting to 0.3 turned 2 triangles into many.
    assert!(created.scene.aggregate.prims.prims.len() > 8, "{}", created.scene.aggregate.prims.prims.len());
}
