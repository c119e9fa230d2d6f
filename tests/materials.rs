//! Materials (`pbrt::materials`) from scene text to BSDFs, against
//! independent truth:
//!
//! - defaults and parameters as pbrt-v4 documents them (spec §3.8):
//!   the BSDF a material gives is checked through closed forms — a
//!   Lambertian's value R/π, a smooth dielectric's normal-incidence
//!   reflectance ((η−1)/(η+1))², a conductor's ((n−1)²+k²)/((n+1)²+k²)
//!   from the named Cu spectra (and, for `reflectance`, the reflectance
//!   itself), roughness remapping alpha = √roughness;
//! - a spectral `eta` (glass-BK7) uses the first wavelength's index and
//!   terminates the others;
//! - `mix` picks the second material with probability `amount` (binomial
//!   test, 5 standard deviations) and always the same one for a hit;
//! - bump mapping on a plane with a linear height field gives the normal
//!   of the displaced plane, (−a, −b, 1)/‖·‖; a constant displacement on
//!   a sphere scales dpdu by (1 + d/r) and keeps the normal; a normal map
//!   image gives its tangent-space normal in the shading frame;
//! - errors and warnings with pbrt-v4's messages at their file:line:column
//!   (unknown type, unused parameter, later-issue types, conductor
//!   `reflectance` with `eta`, bad `mix` lists, deprecated `none`).

mod common;

use std::f32::consts::FRAC_1_PI;
use std::path::PathBuf;
use std::sync::Arc;

use glam::{Vec2, Vec3};
use pbrt::bxdfs::fresnel::fr_complex;
use pbrt::bxdfs::{BxDF, BxDFReflTransFlags, TransportMode};
use pbrt::geometry::{Point3fi, SurfaceInteraction};
use pbrt::image::{Image, ImageMetadata};
use pbrt::materials::bump::{bump_map, normal_map};
use pbrt::materials::{create_materials, Material, Materials};
use pbrt::scene::builder::BasicSceneBuilder;
use pbrt::scene::description::{MaterialRef, SceneDescription};
use pbrt::scene::options::PbrtOptions;
use pbrt::scene::parser::parse_string;
use pbrt::scene::SceneError;
use pbrt::spectrum::{SampledWavelengths, N_SPECTRUM_SAMPLES};
use pbrt::textures::{FloatTexture, NamedTextures};
use pbrt::util::error::{Reporter, Severity};

// ---------------------------------------------------------------------------
// Helpers

fn scene(text: &str) -> SceneDescription {
    let mut b = BasicSceneBuilder::new(PbrtOptions::default(), Reporter::silent());
    parse_string(&mut b, text).unwrap_or_else(|e| panic!("parse: {e}"));
    b.finish().unwrap_or_else(|e| panic!("build: {e}")).0
}

fn create(text: &str) -> Result<(Materials, Reporter), SceneError> {
    let d = scene(&format!("WorldBegin\n{text}"));
    let mut rep = Reporter::silent();
    create_materials(&d, &NamedTextures::default(), &mut rep).map(|m| (m, rep))
}

fn materials(text: &str) -> Materials {
    create(text).unwrap_or_else(|e| panic!("{e}")).0
}

fn error(text: &str) -> String {
    match create(text) {
        Ok(_) => panic!("expected an error for {text}"),
        Err(e) => e.to_string(),
    }
}

/// The last anonymous material (the one the text's last `Material` made).
fn last(m: &Materials) -> u32 {
    *m.anonymous.last().unwrap()
}

/// A hit on the plane z = 0 at (x, y) with uv = (x, y), seen from `wo`.
fn plane_hit(x: f32, y: f32, wo: Vec3) -> SurfaceInteraction {
    SurfaceInteraction::new(
        Point3fi::exact(Vec3::new(x, y, 0.0)),
        Vec2::new(x, y),
        wo,
        Vec3::X,
        Vec3::Y,
        Vec3::ZERO,
        Vec3::ZERO,
        0.0,
        false,
    )
}

fn lambda() -> SampledWavelengths {
    SampledWavelengths::sample_visible(0.37)
}

/// The BxDF material `id` gives on the plane, seen from straight above.
fn bxdf_of(m: &Materials, id: u32) -> (BxDF, SampledWavelengths) {
    let mut si = plane_hit(0.2, 0.3, Vec3::Z);
    let mut l = lambda();
    let bsdf = m.bsdf(id, &mut si, &mut l, false).expect("a BSDF");
    (bsdf.bxdf, l)
}

/// Reflectance at normal incidence of a specular BxDF, per wavelength.
fn normal_reflectance(b: &BxDF) -> [f32; N_SPECTRUM_SAMPLES] {
    let s = b
        .sample_f(Vec3::Z, 0.0, Vec2::splat(0.5), TransportMode::Radiance, BxDFReflTransFlags::REFLECTION)
        .expect("a reflection sample");
    assert!(s.is_specular());
    (s.f * s.wi.z / s.pdf).values
}

/// A fresh scratch folder for this test, removed when the guard is dropped.
fn temp_dir(tag: &str) -> common::TestDir {
    common::temp_dir(&format!("materials-{tag}"))
}

// ---------------------------------------------------------------------------
// Creation and defaults

#[test]
fn default_material_is_half_grey_diffuse() {
    let m = materials("");
    assert_eq!(m.anonymous.len(), 1);
    let (b, l) = bxdf_of(&m, m.anonymous[0]);
    let f = b.f(Vec3::Z, Vec3::new(0.0, 0.6, 0.8), TransportMode::Radiance);
    for v in f.values {
        assert!((v - 0.5 * FRAC_1_PI).abs() < 1e-6);
    }
    assert!(!l.secondary_terminated());
    assert_eq!(m.lookup(&MaterialRef::Index(0)), Some(m.anonymous[0]));
}

#[test]
fn diffuse_and_diffusetransmission_parameters() {
    let m = materials("Material \"diffuse\" \"spectrum reflectance\" [300 0.8 900 0.8]");
    let (b, _) = bxdf_of(&m, last(&m));
    let f = b.f(Vec3::Z, Vec3::Z, TransportMode::Radiance);
    assert!((f.values[0] - 0.8 * FRAC_1_PI).abs() < 1e-6);

    let m = materials("Material \"diffusetransmission\"");
    let (b, _) = bxdf_of(&m, last(&m));
    let down = Vec3::new(0.0, 0.6, -0.8);
    assert!((b.f(Vec3::Z, Vec3::Z, TransportMode::Radiance).values[0] - 0.25 * FRAC_1_PI).abs() < 1e-6);
    assert!((b.f(Vec3::Z, down, TransportMode::Radiance).values[0] - 0.25 * FRAC_1_PI).abs() < 1e-6);

    // scale multiplies both, then they are clamped to 1.
    let m = materials(
        "Material \"diffusetransmission\" \"spectrum reflectance\" [300 0.3 900 0.3] \
         \"spectrum transmittance\" [300 0.6 900 0.6] \"float scale\" 2",
    );
    let (b, _) = bxdf_of(&m, last(&m));
    assert!((b.f(Vec3::Z, Vec3::Z, TransportMode::Radiance).values[0] - 0.6 * FRAC_1_PI).abs() < 1e-6);
    assert!((b.f(Vec3::Z, down, TransportMode::Radiance).values[0] - FRAC_1_PI).abs() < 1e-6);
}

#[test]
fn dielectric_eta_float_and_spectrum() {
    let m = materials("Material \"dielectric\"");
    let (b, l) = bxdf_of(&m, last(&m));
    assert!(b.flags().is_specular());
    for r in normal_reflectance(&b) {
        assert!((r - 0.04).abs() < 1e-5, "default eta 1.5: R = {r}");
    }
    assert!(!l.secondary_terminated());

    let m = materials("Material \"dielectric\" \"float eta\" 2.0");
    let (b, _) = bxdf_of(&m, last(&m));
    let expected = (1.0f32 / 3.0).powi(2);
    assert!((normal_reflectance(&b)[0] - expected).abs() < 1e-5);

    // A spectral index: the first wavelength's value, the others dropped.
    let m = materials("Material \"dielectric\" \"spectrum eta\" \"glass-BK7\"");
    let (b, l) = bxdf_of(&m, last(&m));
    assert!(l.secondary_terminated());
    let bk7 = pbrt::spectrum::named::get("glass-BK7").unwrap();
    let eta = bk7.eval(l[0]);
    assert!(eta > 1.4 && eta < 1.6);
    let expected = ((eta - 1.0) / (eta + 1.0)).powi(2);
    assert!((normal_reflectance(&b)[0] - expected).abs() < 1e-5);

    let m = materials("Material \"thindielectric\" \"float eta\" 2.0");
    let (b, _) = bxdf_of(&m, last(&m));
    let r = (1.0f32 / 3.0).powi(2);
    assert!((normal_reflectance(&b)[0] - 2.0 * r / (1.0 + r)).abs() < 1e-5);
}

#[test]
fn roughness_parameters_and_remapping() {
    let alphas = |text: &str| {
        let m = materials(text);
        match bxdf_of(&m, last(&m)).0 {
            BxDF::Conductor(c) => (c.mf_distrib.alpha_x(), c.mf_distrib.alpha_y()),
            BxDF::Dielectric(d) => (d.mf_distrib.alpha_x(), d.mf_distrib.alpha_y()),
            other => panic!("{other:?}"),
        }
    };
    assert_eq!(alphas("Material \"conductor\" \"float roughness\" 0.25"), (0.5, 0.5));
    assert_eq!(
        alphas("Material \"conductor\" \"float roughness\" 0.25 \"bool remaproughness\" false"),
        (0.25, 0.25)
    );
    assert_eq!(
        alphas("Material \"dielectric\" \"float uroughness\" 0.16 \"float roughness\" 0.64"),
        (0.4, 0.8)
    );
    assert_eq!(
        alphas("Material \"dielectric\" \"float vroughness\" 0.09 \"bool remaproughness\" false"),
        (1e-4, 0.09)
    );
    let m = materials("Material \"conductor\"");
    assert!(bxdf_of(&m, last(&m)).0.flags().is_specular());
}

#[test]
fn conductor_defaults_to_copper_and_accepts_reflectance() {
    let m = materials("Material \"conductor\"");
    let (b, l) = bxdf_of(&m, last(&m));
    let eta = pbrt::spectrum::named::get("metal-Cu-eta").unwrap();
    let k = pbrt::spectrum::named::get("metal-Cu-k").unwrap();
    let r = normal_reflectance(&b);
    for i in 0..N_SPECTRUM_SAMPLES {
        let (n, k) = (eta.eval(l[i]), k.eval(l[i]));
        let expected = ((n - 1.0).powi(2) + k * k) / ((n + 1.0).powi(2) + k * k);
        assert!((r[i] - expected).abs() < 1e-4, "λ {}: {} vs {expected}", l[i], r[i]);
    }

    let m = materials("Material \"conductor\" \"spectrum eta\" [300 0.2 900 0.2] \"spectrum k\" [300 3 900 3]");
    let r = normal_reflectance(&bxdf_of(&m, last(&m)).0);
    assert!((r[0] - (0.64 + 9.0) / (1.44 + 9.0)).abs() < 1e-5);

    // With eta = 1, k = 2√r/√(1−r) the normal-incidence reflectance is r.
    let m = materials("Material \"conductor\" \"spectrum reflectance\" [300 0.7 900 0.7]");
    let r = normal_reflectance(&bxdf_of(&m, last(&m)).0);
    for v in r {
        assert!((v - 0.7).abs() < 1e-4, "{v}");
    }
}

#[test]
fn interface_and_deprecated_names() {
    let (m, rep) = create("Material \"interface\"\nMaterial \"none\"\nMaterial \"\"").unwrap();
    for &id in &m.anonymous[1..] {
        assert!(m.is_interface(id));
        let mut si = plane_hit(0.0, 0.0, Vec3::Z);
        assert_eq!(m.resolve(id, &si), None);
        let mut l = lambda();
        assert!(m.bsdf(id, &mut si, &mut l, false).is_none());
    }
    let warnings: Vec<String> = rep
        .warnings()
        .filter(|d| d.severity == Severity::Warning)
        .map(|d| d.plain())
        .collect();
    assert_eq!(warnings.len(), 2, "{warnings:?}");
    assert!(warnings[0].contains("<stdin>:3:0") && warnings[0].contains("Material \"none\" is deprecated; use \"interface\" instead."));
    assert!(warnings[1].contains("Material \"\" is deprecated"));
}

#[test]
fn named_materials_and_lookup() {
    let m = materials(
        "MakeNamedMaterial \"gold\" \"string type\" \"conductor\" \"spectrum eta\" \"metal-Au-eta\" \"spectrum k\" \"metal-Au-k\"\n\
         MakeNamedMaterial \"glass\" \"string type\" \"dielectric\"\n\
         NamedMaterial \"glass\"\nShape \"sphere\"",
    );
    assert_eq!(m.named.len(), 2);
    let gold = m.lookup(&MaterialRef::Named(Arc::from("gold"))).unwrap();
    assert!(matches!(m.all[gold as usize], Material::Conductor(_)));
    let glass = m.named["glass"];
    assert!(matches!(m.all[glass as usize], Material::Dielectric(_)));
    assert_eq!(m.lookup(&MaterialRef::Named(Arc::from("nope"))), None);
    assert!(!m.has_displacement(gold));
}

// ---------------------------------------------------------------------------
// Mix

#[test]
fn mix_chooses_by_amount_and_deterministically() {
    let m = materials(
        "MakeNamedMaterial \"a\" \"string type\" \"diffuse\"\n\
         MakeNamedMaterial \"b\" \"string type\" \"conductor\"\n\
         Material \"mix\" \"string materials\" [\"a\" \"b\"] \"float amount\" 0.3\n\
         Material \"mix\" \"string materials\" [\"a\" \"b\"] \"float amount\" 0\n\
         Material \"mix\" \"string materials\" [\"a\" \"b\"] \"float amount\" 1\n\
         Material \"mix\" \"string materials\" [\"a\" \"b\"]",
    );
    let (a, b) = (m.named["a"], m.named["b"]);
    let ids: Vec<u32> = m.anonymous[1..].to_vec();
    let n = 20_000;
    let mut seconds = [0usize; 4];
    for i in 0..n {
        let (x, y) = ((i % 200) as f32 * 0.013, (i / 200) as f32 * 0.021);
        let wo = Vec3::new(0.1 * (i % 7) as f32, -0.05 * (i % 5) as f32, 1.0).normalize();
        let si = plane_hit(x, y, wo);
        for (k, &id) in ids.iter().enumerate() {
            let r = m.resolve(id, &si).unwrap();
            assert!(r == a || r == b);
            assert_eq!(m.resolve(id, &si), Some(r), "the same hit chooses the same material");
            if r == b {
                seconds[k] += 1;
            }
        }
    }
    assert_eq!(seconds[1], 0);
    assert_eq!(seconds[2], n);
    for (k, p) in [(0usize, 0.3f64), (3, 0.5)] {
        let mean = n as f64 * p;
        let sd = (n as f64 * p * (1.0 - p)).sqrt();
        assert!((seconds[k] as f64 - mean).abs() < 5.0 * sd, "amount {p}: {} of {n}", seconds[k]);
    }
    // bsdf() resolves a mix itself.
    let mut si = plane_hit(0.5, 0.5, Vec3::Z);
    let mut l = lambda();
    let bsdf = m.bsdf(ids[2], &mut si, &mut l, false).unwrap();
    assert!(matches!(bsdf.bxdf, BxDF::Conductor(_)));
}

#[test]
fn mix_errors() {
    let named = "MakeNamedMaterial \"a\" \"string type\" \"diffuse\"\nMakeNamedMaterial \"i\" \"string type\" \"interface\"\n";
    let e = error(&format!("{named}Material \"mix\" \"string materials\" [\"a\"]"));
    assert!(e.contains("Must provide two values for \"string materials\" for mix material."), "{e}");
    let e = error(&format!("{named}Material \"mix\" \"string materials\" [\"a\" \"zz\"]"));
    assert!(e.contains("zz: named material not found."), "{e}");
    let e = error(&format!("{named}Material \"mix\" \"string materials\" [\"a\" \"i\"]"));
    assert!(
        e.contains("i: an \"interface\" material cannot be used as an element of the \"mix\" material."),
        "{e}"
    );
    // A named mix may only use named materials defined before it.
    let e = error("MakeNamedMaterial \"m\" \"string type\" \"mix\" \"string materials\" [\"a\" \"b\"]\n\
                   MakeNamedMaterial \"a\" \"string type\" \"diffuse\"\nMakeNamedMaterial \"b\" \"string type\" \"diffuse\"");
    assert!(e.contains("a: named material not found."), "{e}");
}

// ---------------------------------------------------------------------------
// Errors

#[test]
fn errors_name_their_location() {
    assert_eq!(error("\nMaterial \"plastic\""), "<stdin>:3:0: plastic: material type unknown.");
    assert_eq!(
        error("Material \"diffuse\"\n  \"float bogus\" 1"),
        "<stdin>:3:2: \"bogus\": unused parameter."
    );
    // Columns count from 0; a word ended by a space (`Material`) leaves the
    // rest of the line one column ahead, as pbrt-v4's tokenizer does.
    assert_eq!(
        error("Material \"dielectric\" \"rgb reflectance\" [0.5 0.5 0.5]"),
        "<stdin>:2:23: \"reflectance\": unused parameter."
    );
    // Mix and interface read no displacement: pbrt-v4 reports it unused for mix.
    let e = error(
        "MakeNamedMaterial \"a\" \"string type\" \"diffuse\"\n\
         Material \"mix\" \"string materials\" [\"a\" \"a\"] \"float displacement\" 1",
    );
    assert!(e.ends_with("\"displacement\": unused parameter."), "{e}");
    for (name, work) in [
        ("coateddiffuse", "layered"),
        ("coatedconductor", "layered"),
        ("hair", "hair"),
        ("measured", "measured"),
        ("subsurface", "subsurface"),
    ] {
        let e = error(&format!("\n\n   Material \"{name}\""));
        assert!(e.starts_with(&format!("<stdin>:4:3: {name}: material type not yet supported (issue")), "{e}");
        assert!(e.contains(work), "{e}");
    }
    let e = error("Material \"conductor\" \"spectrum reflectance\" [300 0.5 900 0.5] \"spectrum k\" \"metal-Cu-k\"");
    assert_eq!(
        e,
        "<stdin>:2:0: For the conductor material, both \"reflectance\" and \"eta\" and \"k\" can't be provided."
    );
    let e = error("MakeNamedMaterial \"x\" \"float roughness\" 1");
    assert_eq!(e, "<stdin>:2:0: x: \"string type\" not provided in named material's parameters.");
    let e = error("Material \"diffuse\" \"texture reflectance\" \"nowhere\"");
    assert!(e.contains("Couldn't find spectrum texture named \"nowhere\""), "{e}");
}

// ---------------------------------------------------------------------------
// Bump and normal mapping

#[test]
fn bump_map_tilts_the_normal_as_the_displaced_surface() {
    for (a, b) in [(0.3f32, -0.2f32), (2.0, 0.0), (0.0, -1.5)] {
        let si = plane_hit(0.4, 0.7, Vec3::Z);
        let (dpdu, dpdv) = bump_map(|c| a * c.uv.x + b * c.uv.y, &si);
        let ns = dpdu.cross(dpdv).normalize();
        let expected = Vec3::new(-a, -b, 1.0).normalize();
        assert!((ns - expected).length() < 2e-3, "a {a} b {b}: {ns:?} vs {expected:?}");
    }
    // With screen-space derivatives the step follows them (a quadratic
    // height field then shows the forward difference's step).
    let mut si = plane_hit(0.0, 0.0, Vec3::Z);
    si.dudx = 0.1;
    si.dudy = 0.1;
    let (dpdu, _) = bump_map(|c| c.uv.x * c.uv.x, &si);
    assert!((dpdu.z - 0.1).abs() < 1e-5, "forward difference over du = 0.1: {}", dpdu.z);
}

#[test]
fn constant_displacement_on_a_sphere() {
    // A sphere of radius 2 at (0, 0, 2) on the +z axis, u along φ.
    let r = 2.0f32;
    let p = Vec3::new(r, 0.0, 0.0);
    let dpdu = Vec3::new(0.0, r, 0.0);
    let dpdv = Vec3::new(0.0, 0.0, r);
    let si = SurfaceInteraction::new(Point3fi::exact(p), Vec2::new(0.1, 0.2), Vec3::X, dpdu, dpdv, dpdu / r, dpdv / r, 0.0, false);
    let m = materials("Material \"diffuse\" \"float displacement\" 0.5");
    let id = last(&m);
    assert!(m.has_displacement(id));
    let mut si2 = si;
    let mut l = lambda();
    let bsdf = m.bsdf(id, &mut si2, &mut l, false).unwrap();
    assert!((si2.shading.dpdu - dpdu * (1.0 + 0.5 / r)).length() < 1e-5);
    assert!((si2.shading.n - Vec3::X).length() < 1e-6);
    assert!((bsdf.local_to_render(Vec3::Z) - Vec3::X).length() < 1e-6);
}

fn write_image(dir: &common::TestDir, name: &str, rgb: [f32; 3], channels: &[&str]) -> PathBuf {
    let n = channels.len();
    let data: Vec<f32> = (0..4 * 4).flat_map(|_| rgb[..n].to_vec()).collect();
    let img = Image::from_f32(data, [4, 4], channels).unwrap();
    let path = dir.join(name);
    pbrt::image::write(&img, &ImageMetadata::default(), &path).unwrap();
    path
}

#[test]
fn normal_map_sets_the_tangent_space_normal() {
    let dir = temp_dir("nmap");
    let n = Vec3::new(0.3, -0.4, 0.866).normalize();
    let rgb = [0.5 + 0.5 * n.x, 0.5 + 0.5 * n.y, 0.5 + 0.5 * n.z];
    let path = write_image(&dir, "n.exr", rgb, &["R", "G", "B"]);
    let m = materials(&format!(
        "Material \"conductor\" \"string normalmap\" \"{}\"\nMaterial \"diffuse\" \"string normalmap\" \"{}\"",
        path.display(),
        path.display()
    ));
    let (c, d) = (m.anonymous[1], m.anonymous[2]);
    assert!(m.has_normal_map(c) && m.has_normal_map(d));
    // Both materials share one image.
    let img = |id: u32| m.all[id as usize].surface_maps().unwrap().normal_map.clone().unwrap();
    assert!(Arc::ptr_eq(&img(c), &img(d)));
    let mut si = plane_hit(0.3, 0.6, Vec3::Z);
    let mut l = lambda();
    let bsdf = m.bsdf(c, &mut si, &mut l, false).unwrap();
    // The plane's shading frame is (x, y, z), so the normal is n itself.
    assert!((si.shading.n - n).length() < 1e-4, "{:?}", si.shading.n);
    assert!((bsdf.local_to_render(Vec3::Z) - n).length() < 1e-4);
    // Directly: a rotated tangent frame.
    let mut si = plane_hit(0.3, 0.6, Vec3::Z);
    si.shading.dpdu = Vec3::Y * 2.0;
    si.shading.dpdv = -Vec3::X * 3.0;
    let (dpdu, dpdv) = normal_map(&img(c), &si);
    let ns = dpdu.cross(dpdv).normalize();
    let expected = n.x * Vec3::Y + n.y * (Vec3::Z.cross(Vec3::Y)) + n.z * Vec3::Z;
    assert!((ns - expected).length() < 1e-4);
    assert!((dpdu.length() - 2.0).abs() < 1e-4 && (dpdv.length() - 3.0).abs() < 1e-4);

    let path = write_image(&dir, "rg.exr", rgb, &["R", "G"]);
    let e = error(&format!("Material \"diffuse\" \"string normalmap\" \"{}\"", path.display()));
    assert!(e.contains("normal map image must contain R, G, and B channels"), "{e}");
    let e = error("Material \"diffuse\" \"string normalmap\" \"/nonexistent/n.png\"");
    assert!(e.starts_with("<stdin>:2:20: ") && e.contains("n.png"), "{e}");
}

// ---------------------------------------------------------------------------
// Textures by name and --force-diffuse

#[test]
fn textures_are_looked_up_by_name() {
    let d = scene("WorldBegin\nMaterial \"conductor\" \"texture roughness\" \"r\" \"texture displacement\" \"h\"");
    let mut tex = NamedTextures::default();
    tex.float.insert("r".into(), Arc::new(FloatTexture::Constant(0.36)));
    tex.float.insert("h".into(), Arc::new(FloatTexture::Constant(0.0)));
    let m = create_materials(&d, &tex, &mut Reporter::silent()).unwrap();
    match bxdf_of(&m, last(&m)).0 {
        BxDF::Conductor(c) => assert!((c.mf_distrib.alpha_x() - 0.6).abs() < 1e-6),
        other => panic!("{other:?}"),
    }
    assert!(m.has_displacement(last(&m)));
}

#[test]
fn force_diffuse_uses_the_reflectance() {
    let m = materials("Material \"conductor\" \"spectrum eta\" [300 0.2 900 0.2] \"spectrum k\" [300 3 900 3]");
    let wo = Vec3::new(0.6, 0.0, 0.8);
    let mut si = plane_hit(0.1, 0.1, wo);
    let mut l = lambda();
    let bsdf = m.bsdf(last(&m), &mut si, &mut l, true).unwrap();
    // A smooth conductor's ρ_hd(wo) is its Fresnel reflectance at θo.
    let BxDF::Diffuse(d) = bsdf.bxdf else { panic!("{:?}", bsdf.bxdf) };
    let f = fr_complex(0.8, 0.2, 3.0);
    assert!((d.r.values[0] - f).abs() < 1e-4, "{:?} vs {f}", d.r);
    let mut si = plane_hit(0.1, 0.1, wo);
    let again = m.bsdf_with(last(&m), &mut si, &mut l, Some((0.3, Vec2::new(0.2, 0.9)))).unwrap();
    assert!(matches!(again.bxdf, BxDF::Diffuse(_)));
}
