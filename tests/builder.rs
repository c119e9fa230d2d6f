//! The scene builder end to end: scene text through the parser into a
//! `SceneDescription`, checked against pbrt-v4's documented semantics
//! (spec §2.3–2.8). Expected transforms are computed here from closed forms
//! (rotation formulas, hand-derived LookAt frames), not by the library.

mod common;

use std::path::{Path, PathBuf};

use glam::Vec3;
use pbrt::color::NamedColorSpace;
use pbrt::scene::builder::{BasicSceneBuilder, FATAL_ERRORS_MESSAGE};
use pbrt::scene::description::{InstanceTransform, MaterialRef, SceneDescription};
use pbrt::scene::options::{PbrtOptions, RenderingCoordinateSystem};
use pbrt::scene::paramdict::{SpectrumType, SpectrumValue};
use pbrt::scene::parser::{parse_files, parse_string};
use pbrt::scene::SceneError;
use pbrt::util::error::{Diagnostic, Reporter, Severity};
use pbrt::util::transform::Transform;

struct Run {
    result: Result<SceneDescription, SceneError>,
    diagnostics: Vec<Diagnostic>,
}

impl Run {
    fn ok(self) -> SceneDescription {
        match self.result {
            Ok(d) => d,
            Err(e) => panic!("scene failed: {} (diagnostics: {:?})", e, self.diagnostics),
        }
    }
    fn err(&self) -> &SceneError {
        match &self.result {
            Ok(_) => panic!("expected an error (diagnostics: {:?})", self.diagnostics),
            Err(e) => e,
        }
    }
    fn messages(&self, severity: Severity) -> Vec<String> {
        self.diagnostics
            .iter()
            .filter(|d| d.severity == severity)
            .map(|d| d.message.clone())
            .collect()
    }
    fn errors(&self) -> Vec<String> {
        self.messages(Severity::Error)
    }
    fn warnings(&self) -> Vec<String> {
        self.messages(Severity::Warning)
    }
}

fn run_with(options: PbrtOptions, text: &str) -> Run {
    let mut b = BasicSceneBuilder::new(options, Reporter::silent());
    match parse_string(&mut b, text) {
        Ok(()) => {
            let (result, rep) = b.into_parts();
            Run {
                result,
                diagnostics: rep.diagnostics,
            }
        }
        Err(e) => Run {
            result: Err(e),
            diagnostics: b.into_reporter().diagnostics,
        },
    }
}

fn run(text: &str) -> Run {
    run_with(PbrtOptions::default(), text)
}

fn world(body: &str) -> SceneDescription {
    run(&format!("WorldBegin\n{}\n", body)).ok()
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() < 1e-5
}

#[track_caller]
fn assert_maps(t: &Transform, from: [f32; 3], to: [f32; 3]) {
    let got = t.apply_point(Vec3::from_array(from));
    assert!(
        close(got, Vec3::from_array(to)),
        "{:?} maps to {:?}, expected {:?}",
        from,
        got,
        to
    );
}

/// Rotation by `deg` about z, by the closed form.
fn rot_z(deg: f32, p: [f32; 3]) -> [f32; 3] {
    let (s, c) = deg.to_radians().sin_cos();
    [p[0] * c - p[1] * s, p[0] * s + p[1] * c, p[2]]
}

/// A fresh temporary folder for Import/Include fixtures, removed when dropped.
fn temp_dir() -> common::TestDir {
    common::temp_dir("builder")
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

fn run_files(files: &[PathBuf]) -> Run {
    let mut b = BasicSceneBuilder::new(PbrtOptions::default(), Reporter::silent());
    let names: Vec<String> = files
        .iter()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    match parse_files(&mut b, &names) {
        Ok(()) => {
            let (result, rep) = b.into_parts();
            Run {
                result,
                diagnostics: rep.diagnostics,
            }
        }
        Err(e) => Run {
            result: Err(e),
            diagnostics: b.into_reporter().diagnostics,
        },
    }
}

// ---------------------------------------------------------------------------
// Defaults

#[test]
fn scene_defaults() {
    let d = world("");
    assert_eq!(d.camera.name, "perspective");
    assert_eq!(d.sampler.name, "zsobol");
    assert_eq!(d.filter.name, "gaussian");
    assert_eq!(d.integrator.name, "volpath");
    assert_eq!(d.accelerator.name, "bvh");
    assert_eq!(d.film.name, "rgb");
    assert_eq!(d.materials.len(), 1);
    assert_eq!(d.materials[0].name, "diffuse");
    assert!(d.materials[0].parameters.is_empty());
    assert_eq!(d.film_color_space, NamedColorSpace::Srgb);
    assert_eq!(d.options, PbrtOptions::default());
    // No Camera directive: render space is world space.
    assert!(d.camera.camera_transform.world_from_render().is_identity());
}

#[test]
fn options_block_entities() {
    let d = run(r#"
        Film "gbuffer" "integer xresolution" 64 "integer yresolution" 32
        Sampler "halton" "integer pixelsamples" 4
        PixelFilter "box"
        Integrator "path" "integer maxdepth" 3
        Accelerator "kdtree"
        Camera "orthographic"
        WorldBegin
    "#)
    .ok();
    assert_eq!(d.film.name, "gbuffer");
    assert_eq!(d.film.parameters.get_one_int("xresolution", 0).unwrap(), 64);
    assert_eq!(d.sampler.name, "halton");
    assert_eq!(d.filter.name, "box");
    assert_eq!(d.integrator.name, "path");
    assert_eq!(
        d.integrator.parameters.get_one_int("maxdepth", 5).unwrap(),
        3
    );
    assert_eq!(d.accelerator.name, "kdtree");
    assert_eq!(d.camera.name, "orthographic");
    assert_eq!(d.camera.loc.as_ref().unwrap().line, 7);
    let s = d.summary();
    assert!(s.contains("gbuffer 64x32"), "{}", s);
    assert!(s.contains("kdtree"));
    // summary() read nothing.
    assert_eq!(
        d.sampler.parameters.report_unused().unwrap_err().message,
        "\"pixelsamples\": unused parameter."
    );
}

// ---------------------------------------------------------------------------
// Transforms

#[test]
fn transform_directives_compose_on_the_right() {
    let d = world(
        r#"
        AttributeBegin Translate 1 2 3 Scale 2 2 2 Shape "sphere" AttributeEnd
        AttributeBegin Rotate 90 0 0 1 Shape "sphere" AttributeEnd
        AttributeBegin Rotate 30 0 0 7 Translate 1 0 0 Shape "sphere" AttributeEnd
        AttributeBegin ConcatTransform [1 0 0 0  0 1 0 0  0 0 1 0  5 6 7 1] Scale 1 1 -1 Shape "sphere" AttributeEnd
        AttributeBegin Translate 9 9 9 Transform [0 1 0 0  -1 0 0 0  0 0 1 0  1 0 0 1] Shape "sphere" AttributeEnd
        AttributeBegin Translate 9 9 9 Identity Shape "sphere" AttributeEnd
        "#,
    );
    let t: Vec<&Transform> = d.shapes.iter().map(|s| &*s.render_from_object).collect();
    // Translate then scale: p -> 2p + (1,2,3).
    assert_maps(t[0], [1.0, 1.0, 1.0], [3.0, 4.0, 5.0]);
    // Rotate 90 about z: x -> y.
    assert_maps(t[1], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
    // Rotate 30 about (non-unit) z after... the translation applies first.
    assert_maps(t[2], [0.0, 0.0, 0.0], rot_z(30.0, [1.0, 0.0, 0.0]));
    assert_maps(t[2], [1.0, 1.0, 0.0], rot_z(30.0, [2.0, 1.0, 0.0]));
    // Column-major numbers: translation (5,6,7); then z flipped.
    assert_maps(t[3], [1.0, 1.0, 1.0], [6.0, 7.0, 6.0]);
    // Transform replaces the CTM: columns are images of x, y, z, origin.
    assert_maps(t[4], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0]);
    assert_maps(t[4], [0.0, 1.0, 0.0], [0.0, 0.0, 0.0]);
    assert!(t[5].is_identity());
    // object_from_render is the inverse.
    for s in &d.shapes {
        let p = Vec3::new(0.3, -1.2, 2.5);
        assert!(close(
            s.object_from_render()
                .apply_point(s.render_from_object.apply_point(p)),
            p
        ));
    }
}

#[test]
fn equal_transforms_are_shared_and_compared_by_value() {
    use std::sync::Arc;
    let text = r#"
        MakeNamedMedium "fog" "string type" "homogeneous"
        Translate 1 2 3
        MediumInterface "fog" ""
        Shape "sphere"
        AttributeBegin Translate 0 0 1 Shape "disk" AttributeEnd
        Shape "cylinder"
        LightSource "point"
        LightSource "spot"
        AttributeBegin Translate 0 0 1 Shape "disk" AttributeEnd
        ObjectBegin "o" Shape "sphere" ObjectEnd
        ObjectInstance "o"
        ObjectInstance "o"
        "#;
    let d = world(text);
    let s = &d.shapes;
    assert_eq!(s.len(), 4);
    // The same CTM (restored by AttributeEnd) gives one shared transform.
    assert!(Arc::ptr_eq(&s[0].render_from_object, &s[2].render_from_object));
    assert!(Arc::ptr_eq(&s[1].render_from_object, &s[3].render_from_object));
    assert!(!Arc::ptr_eq(&s[0].render_from_object, &s[1].render_from_object));
    assert_maps(&s[1].render_from_object, [0.0; 3], [1.0, 2.0, 4.0]);
    // Instance-definition shapes share with world shapes of the same CTM.
    let def = &d.instance_definitions["o"];
    assert!(Arc::ptr_eq(&def.shapes[0].render_from_object, &s[0].render_from_object));
    assert!(Arc::ptr_eq(&d.lights[0].render_from_light, &d.lights[1].render_from_light));
    match (&d.instances[0].render_from_instance, &d.instances[1].render_from_instance) {
        (InstanceTransform::Static(a), InstanceTransform::Static(b)) => assert!(Arc::ptr_eq(a, b)),
        other => panic!("expected static instance transforms, got {:?}", other),
    }
    // Medium names are shared, not copied per shape.
    assert_eq!(&*s[0].inside_medium, "fog");
    assert!(Arc::ptr_eq(&s[0].inside_medium, &s[2].inside_medium));
    assert!(Arc::ptr_eq(&s[0].outside_medium, &d.lights[0].medium));
    // object_from_render undoes render_from_object.
    let p = Vec3::new(0.5, -2.0, 7.0);
    assert!(close(s[1].object_from_render().apply_point(s[1].render_from_object.apply_point(p)), p));

    // A second build shares nothing with the first but compares equal.
    let e = world(text);
    assert!(!Arc::ptr_eq(&d.shapes[0].render_from_object, &e.shapes[0].render_from_object));
    assert_eq!(d, e);
    let f = world(&text.replace("Translate 0 0 1", "Translate 0 0 2"));
    assert_ne!(d, f);
}

#[test]
fn look_at_in_world_block() {
    // Eye at (1,2,3) looking down -x with +z up: the eye maps to the
    // origin, -x to +z, +z to +y and right = up x dir = -y to +x.
    let d = world(r#"LookAt 1 2 3  0 2 3  0 0 1  Shape "sphere""#);
    let t = &d.shapes[0].render_from_object;
    assert_maps(t, [1.0, 2.0, 3.0], [0.0, 0.0, 0.0]);
    assert_maps(t, [0.0, 2.0, 3.0], [0.0, 0.0, 1.0]);
    assert_maps(t, [1.0, 2.0, 4.0], [0.0, 1.0, 0.0]);
    assert_maps(t, [1.0, 1.0, 3.0], [1.0, 0.0, 0.0]);
}

#[test]
fn degenerate_look_at_is_fatal() {
    let r = run("LookAt 0 0 0  0 0 1  0 0 1\nWorldBegin");
    let e = r.err();
    assert_eq!(
        e.message,
        "LookAt: \"up\" vector (0, 0, 1) and viewing direction (0, 0, 1) passed to LookAt are pointing in the \
         same direction."
    );
    assert_eq!(e.loc.as_ref().unwrap().line, 1);
}

#[test]
fn named_coordinate_systems() {
    let r = run(r#"
        WorldBegin
        Translate 1 0 0
        CoordinateSystem "moved"
        AttributeBegin
          Translate 0 5 0
          CoordinateSystem "inner"
        AttributeEnd
        Identity
        AttributeBegin CoordSysTransform "moved" Shape "sphere" AttributeEnd
        AttributeBegin CoordSysTransform "inner" Shape "sphere" AttributeEnd
        AttributeBegin Translate 3 3 3 CoordSysTransform "world" Shape "sphere" AttributeEnd
        AttributeBegin Translate 3 3 3 CoordSysTransform "nope" Shape "sphere" AttributeEnd
    "#);
    assert_eq!(
        r.warnings(),
        vec!["Couldn't find named coordinate system \"nope\"".to_string()]
    );
    let d = r.ok();
    assert_maps(&d.shapes[0].render_from_object, [0.0; 3], [1.0, 0.0, 0.0]);
    // Coordinate systems are global: "inner" survives its AttributeEnd.
    assert_maps(&d.shapes[1].render_from_object, [0.0; 3], [1.0, 5.0, 0.0]);
    assert!(d.shapes[2].render_from_object.is_identity());
    // Unknown: the CTM is unchanged.
    assert_maps(&d.shapes[3].render_from_object, [0.0; 3], [3.0, 3.0, 3.0]);
}

/// Camera at (5,0,0) looking at the origin, +y up: dir = -x, right =
/// y × (-x) = +z, up = +y. World point (0,0,1) is camera point (1,0,5).
const CAMERA_AT_5: &str = "LookAt 5 0 0  0 0 0  0 1 0\nCamera \"perspective\"\n";

fn camera_scene(options: PbrtOptions, extra_options: &str) -> SceneDescription {
    run_with(
        options,
        &format!(
            "{}{}WorldBegin\nAttributeBegin Translate 0 0 1 Shape \"sphere\" AttributeEnd\n\
             AttributeBegin CoordSysTransform \"camera\" Shape \"sphere\" AttributeEnd\n",
            extra_options, CAMERA_AT_5
        ),
    )
    .ok()
}

#[test]
fn rendering_coordinate_systems() {
    let opts = |r| PbrtOptions {
        rendering_space: r,
        ..PbrtOptions::default()
    };

    // cameraworld (default): translation only, to the camera position.
    let d = camera_scene(PbrtOptions::default(), "");
    assert_maps(&d.shapes[0].render_from_object, [0.0; 3], [-5.0, 0.0, 1.0]);
    assert_maps(
        d.camera.camera_transform.world_from_render(),
        [0.0; 3],
        [5.0, 0.0, 0.0],
    );
    // The "camera" coordinate system is world-from-camera: its origin is the eye.
    assert_maps(&d.shapes[1].render_from_object, [0.0; 3], [0.0, 0.0, 0.0]);
    assert_maps(
        &d.shapes[1].render_from_object,
        [0.0, 0.0, 1.0],
        [-1.0, 0.0, 0.0],
    );

    // camera: render space is camera space.
    let d = camera_scene(opts(RenderingCoordinateSystem::Camera), "");
    assert_maps(&d.shapes[0].render_from_object, [0.0; 3], [1.0, 0.0, 5.0]);
    assert_maps(
        &d.shapes[1].render_from_object,
        [0.2, 0.3, 0.4],
        [0.2, 0.3, 0.4],
    );
    assert!(d
        .camera
        .camera_transform
        .render_from_camera()
        .start_transform
        .apply_point(Vec3::ONE)
        .abs_diff_eq(Vec3::ONE, 1e-5));

    // world: identity.
    let d = camera_scene(opts(RenderingCoordinateSystem::World), "");
    assert_maps(&d.shapes[0].render_from_object, [0.0; 3], [0.0, 0.0, 1.0]);
    assert_maps(&d.shapes[1].render_from_object, [0.0; 3], [5.0, 0.0, 0.0]);
    assert!(d.camera.camera_transform.world_from_render().is_identity());

    // The Option directive, before Camera, has the same effect.
    let d = camera_scene(
        PbrtOptions::default(),
        "Option \"rendercoordsys\" \"world\"\n",
    );
    assert_eq!(d.options.rendering_space, RenderingCoordinateSystem::World);
    assert_maps(&d.shapes[0].render_from_object, [0.0; 3], [0.0, 0.0, 1.0]);
    let d = camera_scene(
        PbrtOptions::default(),
        "Option \"rendercoordsys\" \"camera\"\n",
    );
    assert_maps(&d.shapes[0].render_from_object, [0.0; 3], [1.0, 0.0, 5.0]);

    // After Camera it is too late for the camera transform (pbrt-v4 reads
    // the option when Camera is given), though the option is recorded.
    let d = run(&format!(
        "{}Option \"rendercoordsys\" \"world\"\nWorldBegin\nShape \"sphere\"",
        CAMERA_AT_5
    ))
    .ok();
    assert_eq!(d.options.rendering_space, RenderingCoordinateSystem::World);
    assert_maps(&d.shapes[0].render_from_object, [0.0; 3], [-5.0, 0.0, 0.0]);
}

#[test]
fn camera_medium_and_motion() {
    let d = run(r#"
        MakeNamedMedium "fog" "string type" "homogeneous"
        MediumInterface "" "fog"
        TransformTimes 0 2
        ActiveTransform EndTime
        Translate 0 0 -4
        ActiveTransform All
        Camera "perspective"
        WorldBegin
    "#)
    .ok();
    assert_eq!(d.camera.medium, "fog");
    let rfc = d.camera.camera_transform.render_from_camera();
    assert!(rfc.is_animated());
    assert_eq!((rfc.start_time, rfc.end_time), (0.0, 2.0));
    // Camera-from-world at the end is Translate(0,0,-4): the camera moves to
    // (0,0,4) in world space; cameraworld puts render-space origin at the
    // mid-shutter position (0,0,2).
    assert_maps(
        d.camera.camera_transform.world_from_render(),
        [0.0; 3],
        [0.0, 0.0, 2.0],
    );
    assert!(rfc
        .apply_point(Vec3::ZERO, 2.0)
        .abs_diff_eq(Vec3::new(0.0, 0.0, 2.0), 1e-5));
    assert!(rfc
        .apply_point(Vec3::ZERO, 0.0)
        .abs_diff_eq(Vec3::new(0.0, 0.0, -2.0), 1e-5));
}

#[test]
fn animated_shapes_lights_media_textures_instances() {
    let r = run(r#"
        TransformTimes 0 2
        WorldBegin
        ActiveTransform EndTime
        Translate 2 0 0
        ActiveTransform All
        Shape "sphere"
        LightSource "point"
        MakeNamedMedium "m" "string type" "homogeneous"
        Texture "t" "float" "constant"
        Texture "s" "spectrum" "constant"
        ObjectBegin "o" Shape "sphere" ObjectEnd
        ObjectInstance "o"
    "#);
    assert_eq!(
        r.warnings(),
        vec![
            "Animated lights aren't supported. Using the start transform.",
            "Animated transformation provided for medium. Only the start transform will be used.",
            // Only float textures warn while parsing (pbrt-v4 AddFloatTexture).
            "Animated world to texture transforms are not supported. Using start transform.",
        ]
    );
    let d = r.ok();
    assert!(d.shapes.is_empty());
    assert_eq!(d.animated_shapes.len(), 1);
    let a = &d.animated_shapes[0].render_from_object;
    assert!(a
        .interpolate(1.0)
        .apply_point(Vec3::ZERO)
        .abs_diff_eq(Vec3::new(1.0, 0.0, 0.0), 1e-5));
    assert!(a
        .interpolate(2.0)
        .apply_point(Vec3::ZERO)
        .abs_diff_eq(Vec3::new(2.0, 0.0, 0.0), 1e-5));
    // The instance definition's shape is animated too (its CTM is).
    assert_eq!(d.instance_definitions["o"].animated_shapes.len(), 1);
    match &d.instances[0].render_from_instance {
        InstanceTransform::Animated(at) => {
            assert!(at
                .end_transform
                .apply_point(Vec3::ZERO)
                .abs_diff_eq(Vec3::new(2.0, 0.0, 0.0), 1e-5))
        }
        other => panic!("expected an animated instance, got {:?}", other),
    }
    assert!(d.lights[0].render_from_light.is_animated());
}

#[test]
fn active_transform_start_only() {
    let d = run(r#"
        WorldBegin
        ActiveTransform StartTime
        Translate 1 0 0
        ActiveTransform EndTime
        Translate 0 1 0
        ActiveTransform All
        Translate 0 0 1
        Shape "sphere"
    "#)
    .ok();
    let a = &d.animated_shapes[0].render_from_object;
    assert_maps(&a.start_transform, [0.0; 3], [1.0, 0.0, 1.0]);
    assert_maps(&a.end_transform, [0.0; 3], [0.0, 1.0, 1.0]);
}

// ---------------------------------------------------------------------------
// Graphics state

#[test]
fn attribute_stack_restores_everything_but_named_things() {
    let d = world(
        r#"
        AttributeBegin
          Material "conductor"
          ReverseOrientation
          MediumInterface "a"
          ColorSpace "rec2020"
          Translate 1 0 0
          Shape "sphere" "rgb c" [0.1 0.2 0.3]
        AttributeEnd
        Shape "sphere" "rgb c" [0.1 0.2 0.3]
        "#,
    );
    let (a, b) = (&d.shapes[0], &d.shapes[1]);
    assert_eq!(a.material, MaterialRef::Index(1));
    assert!(a.reverse_orientation);
    assert_eq!(
        (&*a.inside_medium, &*a.outside_medium),
        ("a", "a")
    );
    assert_eq!(a.parameters.color_space(), NamedColorSpace::Rec2020);
    assert_maps(&a.render_from_object, [0.0; 3], [1.0, 0.0, 0.0]);
    assert_eq!(b.material, MaterialRef::Index(0));
    assert!(!b.reverse_orientation);
    assert_eq!(
        (&*b.inside_medium, &*b.outside_medium),
        ("", "")
    );
    assert_eq!(b.parameters.color_space(), NamedColorSpace::Srgb);
    assert!(b.render_from_object.is_identity());
    // The material itself stays in the list.
    assert_eq!(d.materials.len(), 2);
}

#[test]
fn reverse_orientation_toggles() {
    let d = world(r#"ReverseOrientation Shape "sphere" ReverseOrientation Shape "sphere""#);
    assert!(d.shapes[0].reverse_orientation);
    assert!(!d.shapes[1].reverse_orientation);
}

#[test]
fn medium_interface_two_names() {
    let d = world(
        r#"MakeNamedMedium "in" "string type" "homogeneous"
           MediumInterface "in" ""
           Shape "sphere"
           LightSource "point""#,
    );
    assert_eq!(&*d.shapes[0].inside_medium, "in");
    assert_eq!(&*d.shapes[0].outside_medium, "");
    assert_eq!(&*d.lights[0].medium, "");
    let r = run("WorldBegin\nMediumInterface \"in\" \"out\"\nLightSource \"point\"");
    assert_eq!(r.err().message, "out: medium is not defined.");
}

#[test]
fn transform_begin_end_warn_once_and_act_as_attributes() {
    let r = run(r#"
        WorldBegin
        TransformBegin Translate 1 0 0 Material "conductor" Shape "sphere" TransformEnd
        TransformBegin TransformEnd
        Shape "sphere"
    "#);
    assert_eq!(
        r.warnings(),
        vec![
            "TransformBegin/End are deprecated and should be replaced with AttributeBegin/End"
                .to_string()
        ]
    );
    assert_eq!(r.diagnostics[0].loc.as_ref().unwrap().line, 3);
    let d = r.ok();
    assert!(d.shapes[1].render_from_object.is_identity());
    // Like AttributeEnd, TransformEnd restores the material too.
    assert_eq!(d.shapes[1].material, MaterialRef::Index(0));
}

#[test]
fn attribute_precedence_and_colour_space() {
    let r = run(r#"
        WorldBegin
        Attribute "shape" "float radius" 2 "float zmax" 0.5
        Attribute "shape" "float radius" 3
        Shape "sphere"
        Shape "sphere" "float radius" 4 "float radius" 5
        ColorSpace "rec2020"
        Attribute "material" "rgb reflectance" [0.1 0.2 0.3]
        ColorSpace "aces2065-1"
        Material "diffuse"
        Attribute "light" "float scale" 2
        LightSource "point"
        AreaLightSource "diffuse"
        Attribute "medium" "float g" 0.3
        MakeNamedMedium "m" "string type" "homogeneous"
        Attribute "texture" "float scale" 4
        Texture "t" "float" "constant"
        Attribute "camera" "float fov" 30
    "#);
    assert_eq!(
        r.errors(),
        vec![
            "Unknown attribute target \"camera\". Must be \"shape\", \"light\", \"material\", \"medium\", or \
             \"texture\"."
        ]
    );
    assert_eq!(r.err().message, FATAL_ERRORS_MESSAGE);

    // Same scene without the bad target builds.
    let d = world(
        r#"
        Attribute "shape" "float radius" 2 "float zmax" 0.5
        Attribute "shape" "float radius" 3
        Shape "sphere"
        Shape "sphere" "float radius" 4 "float radius" 5
        ColorSpace "rec2020"
        Attribute "material" "rgb reflectance" [0.1 0.2 0.3]
        ColorSpace "aces2065-1"
        Material "diffuse"
        Attribute "light" "float scale" 2
        LightSource "point"
        AreaLightSource "diffuse"
        Shape "disk"
        Attribute "medium" "float g" 0.3
        MakeNamedMedium "m" "string type" "homogeneous"
        Attribute "texture" "float scale" 4
        Texture "t" "float" "constant"
        "#,
    );
    // Later Attribute beats earlier.
    assert_eq!(
        d.shapes[0].parameters.get_one_float("radius", 0.0).unwrap(),
        3.0
    );
    assert_eq!(
        d.shapes[0].parameters.get_one_float("zmax", 0.0).unwrap(),
        0.5
    );
    // The directive beats Attribute, and its later duplicate wins.
    assert_eq!(
        d.shapes[1].parameters.get_one_float("radius", 0.0).unwrap(),
        5.0
    );
    // Attribute parameters are never unused.
    d.shapes[1].parameters.report_unused().unwrap();
    // The rgb keeps the colour space current at its Attribute.
    let mut rep = Reporter::silent();
    let m = &d.materials[1];
    assert_eq!(m.parameters.color_space(), NamedColorSpace::Aces2065_1);
    assert_eq!(
        m.parameters
            .get_one_spectrum("reflectance", SpectrumType::Albedo, &mut rep)
            .unwrap(),
        Some(SpectrumValue::Rgb {
            rgb: [0.1, 0.2, 0.3],
            color_space: NamedColorSpace::Rec2020
        })
    );
    assert_eq!(
        d.lights[0].parameters.get_one_float("scale", 1.0).unwrap(),
        2.0
    );
    assert_eq!(
        d.area_lights[0]
            .parameters
            .get_one_float("scale", 1.0)
            .unwrap(),
        2.0
    );
    assert_eq!(
        d.media["m"].parameters.get_one_float("g", 0.0).unwrap(),
        0.3
    );
    assert_eq!(
        d.float_textures[0]
            .1
            .parameters
            .get_one_float("scale", 1.0)
            .unwrap(),
        4.0
    );
}

#[test]
fn film_colour_space_is_the_one_at_film() {
    let d = run("ColorSpace \"rec2020\"\nFilm \"rgb\"\nColorSpace \"srgb\"\nWorldBegin").ok();
    assert_eq!(d.film_color_space, NamedColorSpace::Rec2020);
    let r = run("ColorSpace \"adobergb\"\nWorldBegin");
    assert_eq!(r.errors(), vec!["adobergb: color space unknown"]);
    // A plain Error: the scene still builds.
    assert!(r.result.is_ok());
    // Names are case-insensitive.
    let d = run("ColorSpace \"DCI-P3\"\nWorldBegin\nShape \"sphere\"").ok();
    assert_eq!(d.shapes[0].parameters.color_space(), NamedColorSpace::DciP3);
}

// ---------------------------------------------------------------------------
// Materials, textures, media, lights

#[test]
fn materials_and_named_materials() {
    let d = world(
        r#"
        MakeNamedMaterial "gold" "string type" "conductor"
        Material "dielectric"
        Shape "sphere"
        NamedMaterial "gold"
        Shape "sphere"
        Material "diffuse"
        Shape "sphere"
        "#,
    );
    assert_eq!(
        d.materials
            .iter()
            .map(|m| m.name.as_str())
            .collect::<Vec<_>>(),
        vec!["diffuse", "dielectric", "diffuse"]
    );
    assert_eq!(d.shapes[0].material, MaterialRef::Index(1));
    assert_eq!(d.shapes[1].material, MaterialRef::Named("gold".into()));
    assert_eq!(d.shapes[2].material, MaterialRef::Index(2));
    let gold = d.named_material("gold").unwrap();
    assert_eq!(gold.name, "");
    assert_eq!(
        gold.parameters.get_one_string("type", "").unwrap(),
        "conductor"
    );
    // Undefined named materials are only found when shapes are created.
    let d = world(r#"NamedMaterial "nothing" Shape "sphere""#);
    assert_eq!(d.shapes[0].material, MaterialRef::Named("nothing".into()));
}

#[test]
fn names_are_nfc_normalised() {
    // "é" written decomposed for the definition, composed for the use.
    let d = world(
        "MakeNamedMaterial \"caf\u{65}\u{301}\" \"string type\" \"diffuse\"\n\
         NamedMaterial \"caf\u{e9}\"\nShape \"sphere\"\n\
         ObjectBegin \"\u{41}\u{30a}\" ObjectEnd\nObjectInstance \"\u{c5}\"",
    );
    assert_eq!(d.named_materials[0].0, "caf\u{e9}");
    assert_eq!(d.shapes[0].material, MaterialRef::Named("caf\u{e9}".into()));
    assert!(d.instance_definitions.contains_key("\u{c5}"));
    assert_eq!(d.instances[0].name, "\u{c5}");
}

#[test]
fn textures() {
    let dir = temp_dir();
    write(&dir, "tex.png", "not really a png");
    let main = write(
        &dir,
        "scene.pbrt",
        r#"
        WorldBegin
        Translate 0 0 3
        Texture "checks" "spectrum" "checkerboard" "float uscale" 4
        Texture "checks" "float" "checkerboard"
        Texture "img" "spectrum" "imagemap" "string filename" "tex.png"
        Texture "gone" "float" "imagemap" "string filename" "missing.png"
        Texture "nofile" "float" "imagemap"
        "#,
    );
    let r = run_files(&[main]);
    let errs = r.errors();
    assert_eq!(errs.len(), 2, "{:?}", errs);
    assert_eq!(errs[0], "missing.png: file not found.");
    assert_eq!(
        errs[1],
        "\"string filename\" not provided for image texture."
    );
    let d = r.ok();
    assert_eq!(d.missing_textures, 2);
    // A float and a spectrum texture may share a name.
    assert_eq!(d.spectrum_textures.len(), 2);
    assert_eq!(d.float_textures.len(), 1);
    let checks = d.spectrum_texture("checks").unwrap();
    assert_eq!(checks.name, "checkerboard");
    assert_maps(
        &checks.render_from_object.start_transform,
        [0.0; 3],
        [0.0, 0.0, 3.0],
    );
    assert!(d.spectrum_texture("img").is_some());
    assert_eq!(d.search_directory.as_deref(), Some(dir.path()));
}

#[test]
fn media() {
    let d = run(r#"
        Translate 1 0 0
        MakeNamedMedium "smoke" "string type" "homogeneous" "rgb sigma_a" [1 1 1]
        WorldBegin
        MakeNamedMedium "fog" "string type" "uniformgrid"
    "#)
    .ok();
    assert_eq!(d.media.len(), 2);
    // Media before WorldBegin use the CTM as it is then.
    assert_maps(
        &d.media["smoke"].render_from_object.start_transform,
        [0.0; 3],
        [1.0, 0.0, 0.0],
    );
    assert!(d.media["fog"]
        .render_from_object
        .start_transform
        .is_identity());

    let r = run("WorldBegin\nMakeNamedMedium \"m\" \"float g\" 0");
    assert_eq!(
        r.err().message,
        "No parameter \"string type\" found for medium."
    );
    let r = run("WorldBegin\nMakeNamedMedium \"m\" \"string type\" \"homogeneous\"\nMakeNamedMedium \"m\" \"string type\" \"homogeneous\"");
    assert_eq!(r.errors(), vec!["Named medium \"m\" redefined."]);
    assert_eq!(r.diagnostics[0].loc.as_ref().unwrap().line, 3);
    assert_eq!(r.err().message, FATAL_ERRORS_MESSAGE);
    let r = run("MediumInterface \"x\" \"x\"\nCamera \"perspective\"\nWorldBegin");
    assert_eq!(r.err().message, "x: medium is not defined.");
    assert_eq!(r.err().loc.as_ref().unwrap().line, 2);
}

#[test]
fn area_lights() {
    let r = run(r#"
        WorldBegin
        AttributeBegin
          AreaLightSource "diffuse" "blackbody L" 5500
          Shape "sphere"
          Shape "disk"
          ObjectBegin "lamp"
            Shape "sphere"
          ObjectEnd
        AttributeEnd
        Shape "sphere"
    "#);
    assert_eq!(
        r.warnings(),
        vec!["Area lights not supported with object instancing".to_string()]
    );
    let d = r.ok();
    assert_eq!(d.shapes[0].light_index, Some(0));
    assert_eq!(d.shapes[1].light_index, Some(1));
    assert_eq!(d.shapes[2].light_index, None);
    // One area-light entity per shape (the instance's shape included).
    assert_eq!(d.area_lights.len(), 3);
    assert_eq!(d.area_lights[0].name, "diffuse");
    assert_eq!(
        d.instance_definitions["lamp"].shapes[0].light_index,
        Some(2)
    );
}

// ---------------------------------------------------------------------------
// Object instancing

#[test]
fn instances_carry_render_from_instance() {
    // cameraworld with the camera at (0,0,-5): render = world + (0,0,5).
    let d = run(r#"
        LookAt 0 0 -5  0 0 0  0 1 0
        Camera "perspective"
        WorldBegin
        ObjectBegin "thing"
          Translate 1 0 0
          Shape "sphere"
        ObjectEnd
        AttributeBegin
          Translate 0 2 0
          ObjectInstance "thing"
        AttributeEnd
    "#)
    .ok();
    let def = &d.instance_definitions["thing"];
    // Shapes in the definition are render-from-object with the CTM inside.
    assert_maps(&def.shapes[0].render_from_object, [0.0; 3], [1.0, 0.0, 5.0]);
    // render-from-instance = render-from-world * CTM * world-from-render: a
    // render-space point r goes to r + (0,2,0).
    match &d.instances[0].render_from_instance {
        InstanceTransform::Static(t) => assert_maps(t, [1.0, 0.0, 5.0], [1.0, 2.0, 5.0]),
        other => panic!("{:?}", other),
    }
    // Object contents do not leak into the scene's shapes.
    assert!(d.shapes.is_empty());
    // ObjectBegin pushes the graphics state: the Translate inside is undone.
}

#[test]
fn instancing_errors() {
    let r = run(r#"
        WorldBegin
        ObjectBegin "a"
          ObjectBegin "b"
          ObjectInstance "a"
        ObjectEnd
        ObjectEnd
        ObjectBegin "a" ObjectEnd
        ObjectEnd
    "#);
    assert_eq!(
        r.errors(),
        vec![
            "ObjectBegin called inside of instance definition",
            "ObjectInstance can't be called inside instance definition",
            "ObjectEnd called outside of instance definition",
            "a: trying to redefine an object instance",
            // The redefinition's ObjectBegin pushed the state but opened no
            // definition, so its ObjectEnd (and the last one) find none.
            "ObjectEnd called outside of instance definition",
            "ObjectEnd called outside of instance definition",
            // Both failed ObjectBegins left a pushed graphics state behind.
            "Missing end to AttributeBegin",
            "Missing end to AttributeBegin",
        ]
    );
    assert_eq!(r.err().message, FATAL_ERRORS_MESSAGE);

    let r = run("WorldBegin\nObjectBegin \"a\"\nAttributeBegin\nObjectEnd\nAttributeEnd");
    let errs = r.errors();
    assert_eq!(errs.len(), 2, "{:?}", errs);
    assert_eq!(
        errs[0],
        "Mismatched nesting: open AttributeBegin from <stdin>:3:0 at ObjectEnd"
    );
    assert_eq!(
        errs[1],
        "Mismatched nesting: open ObjectBegin from <stdin>:2:0 at AttributeEnd"
    );
}

// ---------------------------------------------------------------------------
// Errors and their texts

#[test]
fn block_placement_errors() {
    for (text, expect) in [
        (
            "Shape \"sphere\"",
            "Scene description must be inside world block; \"Shape\" is not allowed.",
        ),
        (
            "AttributeBegin",
            "Scene description must be inside world block; \"AttributeBegin\" is not allowed.",
        ),
        (
            "Material \"diffuse\"",
            "Scene description must be inside world block; \"Material\" is not allowed.",
        ),
        (
            "LightSource \"point\"",
            "Scene description must be inside world block; \"LightSource\" is not allowed.",
        ),
        (
            "Texture \"t\" \"float\" \"constant\"",
            "Scene description must be inside world block; \"Texture\" is not allowed.",
        ),
        (
            "ObjectBegin \"o\"",
            "Scene description must be inside world block; \"ObjectBegin\" is not allowed.",
        ),
        (
            "ReverseOrientation",
            "Scene description must be inside world block; \"ReverseOrientation\" is not allowed.",
        ),
        (
            "NamedMaterial \"m\"",
            "Scene description must be inside world block; \"NamedMaterial\" is not allowed.",
        ),
        (
            "WorldBegin\nCamera \"perspective\"",
            "Options cannot be set inside world block; \"Camera\" is not allowed.",
        ),
        (
            "WorldBegin\nFilm \"rgb\"",
            "Options cannot be set inside world block; \"Film\" is not allowed.",
        ),
        (
            "WorldBegin\nSampler \"halton\"",
            "Options cannot be set inside world block; \"Sampler\" is not allowed.",
        ),
        (
            "WorldBegin\nWorldBegin",
            "Options cannot be set inside world block; \"WorldBegin\" is not allowed.",
        ),
        (
            "WorldBegin\nTransformTimes 0 1",
            "Options cannot be set inside world block; \"TransformTimes\" is not allowed.",
        ),
        (
            "WorldBegin\nPixelFilter \"box\"",
            "Options cannot be set inside world block; \"PixelFilter\" is not allowed.",
        ),
        (
            "WorldBegin\nIntegrator \"path\"",
            "Options cannot be set inside world block; \"Integrator\" is not allowed.",
        ),
        (
            "WorldBegin\nAccelerator \"bvh\"",
            "Options cannot be set inside world block; \"Accelerator\" is not allowed.",
        ),
        (
            "Import \"x.pbrt\"",
            "Import statement only allowed inside world definition block.",
        ),
    ] {
        let r = run(text);
        assert_eq!(r.err().message, expect, "for {:?}", text);
        assert!(r.err().loc.is_some(), "for {:?}", text);
    }
    // Allowed anywhere.
    run("Attribute \"shape\" \"float radius\" 1\nMakeNamedMedium \"m\" \"string type\" \"homogeneous\"\n\
         MediumInterface \"m\"\nColorSpace \"srgb\"\nCoordinateSystem \"c\"\nWorldBegin\nOption \"seed\" 3\n\
         Translate 1 2 3\nCoordSysTransform \"c\"")
    .ok();
}

#[test]
fn parameter_type_errors_come_first() {
    // The dictionary is checked before the block for Camera, as in pbrt-v4.
    let r = run("WorldBegin\nCamera \"perspective\" \"point fov\" [1 2 3]");
    assert_eq!(r.err().message, "\"point\": unknown parameter type");
    // ...but after it for Shape.
    let r = run("Shape \"sphere\" \"point P\" [1 2 3]");
    assert_eq!(
        r.err().message,
        "Scene description must be inside world block; \"Shape\" is not allowed."
    );
    let r = run("WorldBegin\nShape \"sphere\"\n  \"color Kd\" [1 1 1]");
    let e = r.err();
    assert_eq!(e.message, "\"color\": unknown parameter type");
    assert_eq!(e.loc.as_ref().unwrap().line, 3);
    let r = run("WorldBegin\nShape \"sphere\" \"normal3 N\" [0 0 1]");
    assert_eq!(r.err().message, "\"normal3\": unknown parameter type");
    let r = run("WorldBegin\nShape \"sphere\" \"bool b\" \"true\"");
    assert_eq!(
        r.err().message,
        "\"b\": non-Boolean values provided for Boolean-valued parameter"
    );
}

#[test]
fn end_of_input_errors() {
    let r = run("Shape_is_not_here 1");
    assert!(r.result.is_err());
    let r = run("Camera \"perspective\"");
    assert_eq!(r.errors(), vec!["End of files before \"WorldBegin\"."]);
    assert_eq!(r.err().message, FATAL_ERRORS_MESSAGE);
    let r = run("WorldBegin\nAttributeBegin\nAttributeBegin\nAttributeEnd");
    assert_eq!(r.errors(), vec!["Missing end to AttributeBegin"]);
    assert_eq!(r.err().message, FATAL_ERRORS_MESSAGE);
}

#[test]
fn unmatched_attribute_end_is_not_fatal() {
    let r = run("WorldBegin\nAttributeEnd\nShape \"sphere\"");
    assert_eq!(
        r.errors(),
        vec!["Unmatched AttributeEnd encountered. Ignoring it."]
    );
    assert_eq!(r.diagnostics[0].loc.as_ref().unwrap().line, 2);
    assert_eq!(r.ok().shapes.len(), 1);
}

#[test]
fn shutter_that_never_opens() {
    let r = run(
        "Camera \"perspective\" \"float shutteropen\" 1 \"float shutterclose\" 0.5\nWorldBegin",
    );
    let e = r.err();
    assert_eq!(
        e.message,
        "The specified camera shutter times imply that the shutter does not open.  A black image will result."
    );
    assert_eq!(e.loc.as_ref().unwrap().line, 1);
}

// ---------------------------------------------------------------------------
// Option

#[test]
fn every_option() {
    let d = run(r#"
        Option "disablepixeljitter" true
        Option "disable-texture-filtering" true
        Option "Disable_Wavelength_Jitter" true
        Option "forcediffuse" true
        Option "pixelstats" true
        Option "wavefront" true
        Option "displacementedgescale" 2.5
        Option "msereferenceimage" "ref.exr"
        Option "msereferenceout" "mse.txt"
        Option "rendercoordsys" "camera"
        Option "seed" 42
        WorldBegin
    "#)
    .ok();
    let o = &d.options;
    assert!(o.disable_pixel_jitter);
    assert!(o.disable_texture_filtering);
    assert!(o.disable_wavelength_jitter);
    assert!(o.force_diffuse);
    assert!(o.record_pixel_statistics);
    assert!(o.wavefront);
    assert_eq!(o.displacement_edge_scale, 2.5);
    assert_eq!(o.mse_reference_image.as_deref(), Some("ref.exr"));
    assert_eq!(o.mse_reference_output.as_deref(), Some("mse.txt"));
    assert_eq!(o.rendering_space, RenderingCoordinateSystem::Camera);
    assert_eq!(o.seed, 42);

    // false turns a command-line true off.
    let start = PbrtOptions {
        force_diffuse: true,
        ..PbrtOptions::default()
    };
    let d = run_with(start, "Option \"forcediffuse\" false\nWorldBegin").ok();
    assert!(!d.options.force_diffuse);
}

#[test]
fn option_errors() {
    let r = run(r#"
        Option "wavefront" "true"
        Option "forcediffuse" yes
        Option "displacementedgescale" "big"
        Option "msereferenceimage" ref.exr
        Option "nosuchoption" 1
        Option "seed" x
        WorldBegin
    "#);
    assert_eq!(
        r.errors(),
        vec![
            "\"true\": expected \"true\" or \"false\" for option value",
            "yes: expected \"true\" or \"false\" for option value",
            "\"big\": expected floating-point option value",
            "ref.exr: expected quoted string for option value",
            "nosuchoption: unknown option",
        ]
    );
    assert_eq!(r.err().message, FATAL_ERRORS_MESSAGE);
    let r = run("Option \"rendercoordsys\" \"screen\"\nWorldBegin");
    assert_eq!(
        r.err().message,
        "screen: unknown rendering coordinate system."
    );
}

// ---------------------------------------------------------------------------
// Import

#[test]
fn import_merges_shapes_materials_textures() {
    let dir = temp_dir();
    write(
        &dir,
        "part.pbrt",
        r#"
        Translate 10 0 0
        Material "conductor"
        MakeNamedMaterial "imported" "string type" "diffuse"
        Texture "itex" "float" "constant"
        Shape "sphere"
        LightSource "point"
        ObjectBegin "iobj" Shape "disk" ObjectEnd
        ObjectInstance "iobj"
        AttributeBegin
        "#,
    );
    let main = write(
        &dir,
        "main.pbrt",
        r#"
        WorldBegin
        Translate 0 1 0
        Shape "cylinder"
        Import "part.pbrt"
        Shape "disk"
        NamedMaterial "imported"
        Shape "sphere"
        "#,
    );
    let r = run_files(&[main]);
    // The imported file's open AttributeBegin is reported at the merge.
    assert_eq!(r.errors(), vec!["Missing end to AttributeBegin"]);
    assert_eq!(r.err().message, FATAL_ERRORS_MESSAGE);

    write(
        &dir,
        "part.pbrt",
        &std::fs::read_to_string(dir.join("part.pbrt"))
            .unwrap()
            .replace("AttributeBegin", ""),
    );
    let d = run_files(&[dir.join("main.pbrt")]).ok();
    // Imported shapes come first (pbrt-v4 adds them when the import ends).
    let names: Vec<&str> = d.shapes.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, vec!["sphere", "cylinder", "disk", "sphere"]);
    // The import starts from the importer's CTM ...
    assert_maps(&d.shapes[0].render_from_object, [0.0; 3], [10.0, 1.0, 0.0]);
    assert_eq!(d.shapes[0].material, MaterialRef::Index(1));
    // ... and its changes do not leak back.
    assert_maps(&d.shapes[2].render_from_object, [0.0; 3], [0.0, 1.0, 0.0]);
    assert_eq!(d.shapes[2].material, MaterialRef::Index(0));
    // The importer's shapes before and after the import share one transform.
    assert!(std::sync::Arc::ptr_eq(
        &d.shapes[1].render_from_object,
        &d.shapes[2].render_from_object
    ));
    assert_eq!(d.shapes[3].material, MaterialRef::Named("imported".into()));
    assert!(d.named_material("imported").is_some());
    assert!(d.float_texture("itex").is_some());
    assert_eq!(d.lights.len(), 1);
    assert!(d.instance_definitions.contains_key("iobj"));
    assert_eq!(d.instances.len(), 1);
}

#[test]
fn import_duplicates_and_coordinate_systems() {
    let dir = temp_dir();
    write(
        &dir,
        "dup.pbrt",
        r#"
        MakeNamedMaterial "m" "string type" "diffuse"
        Texture "t" "spectrum" "constant"
        CoordSysTransform "camera"
        CoordinateSystem "fromimport"
        "#,
    );
    let main = write(
        &dir,
        "main.pbrt",
        r#"
        Camera "perspective"
        WorldBegin
        MakeNamedMaterial "m" "string type" "diffuse"
        Texture "t" "spectrum" "constant"
        Import "dup.pbrt"
        CoordSysTransform "fromimport"
        "#,
    );
    let r = run_files(&[main]);
    // Named coordinate systems are not copied into an import, nor out of it.
    assert_eq!(
        r.warnings(),
        vec![
            "Couldn't find named coordinate system \"camera\"".to_string(),
            "Couldn't find named coordinate system \"fromimport\"".to_string()
        ]
    );
    assert_eq!(
        r.errors(),
        vec![
            "m: multiply defined named material.",
            "t: multiply defined texture."
        ]
    );
    assert_eq!(r.err().message, FATAL_ERRORS_MESSAGE);
}

#[test]
fn import_into_an_instance_definition() {
    let dir = temp_dir();
    write(&dir, "shapes.pbrt", "Shape \"sphere\"\nShape \"disk\"\n");
    write(&dir, "ends.pbrt", "ObjectEnd\n");
    let main = write(
        &dir,
        "main.pbrt",
        "WorldBegin\nObjectBegin \"o\"\nShape \"cone\"\nImport \"shapes.pbrt\"\nObjectEnd\nObjectInstance \"o\"\n",
    );
    let d = run_files(&[main]).ok();
    let names: Vec<&str> = d.instance_definitions["o"]
        .shapes
        .iter()
        .map(|s| s.name.as_str())
        .collect();
    assert_eq!(names, vec!["cone", "sphere", "disk"]);
    assert!(d.shapes.is_empty());

    let main = write(
        &dir,
        "main2.pbrt",
        "WorldBegin\nObjectBegin \"o\"\nImport \"ends.pbrt\"\nObjectEnd\n",
    );
    let r = run_files(&[main]);
    assert_eq!(
        r.errors(),
        vec!["ObjectEnd called inside Import for instance definition"]
    );
}

#[test]
fn import_cycle_is_an_error_not_a_crash() {
    let dir = temp_dir();
    let main = write(&dir, "loop.pbrt", "WorldBegin\nImport \"again.pbrt\"\n");
    write(
        &dir,
        "again.pbrt",
        "Shape \"sphere\"\nImport \"again.pbrt\"\n",
    );
    let r = run_files(&[main]);
    let e = r.err();
    assert!(
        e.message.contains("cycle") || e.message.contains("deeper"),
        "{}",
        e
    );
}

#[test]
fn import_missing_file_is_fatal() {
    let dir = temp_dir();
    let main = write(&dir, "m.pbrt", "WorldBegin\nImport \"nothing-here.pbrt\"\n");
    let r = run_files(std::slice::from_ref(&main));
    // The error names the Import's location.
    let loc = r.err().loc.clone().expect("a location");
    assert_eq!(
        (loc.file.as_ref(), loc.line),
        (main.to_string_lossy().as_ref(), 2)
    );
}

// ---------------------------------------------------------------------------
// Equality and summary

#[test]
fn equality_ignores_layout_and_locations() {
    let a = run("Camera \"perspective\" \"float fov\" 45\nWorldBegin\nShape \"sphere\" \"float radius\" 2\n").ok();
    let b = run("\n\n  Camera   \"perspective\"\n\"float fov\" [ 45 ]\n\nWorldBegin Shape \"sphere\"\n \"float radius\" [2.0]").ok();
    assert_eq!(a, b);
    let c = run("Camera \"perspective\" \"float fov\" 45\nWorldBegin\nShape \"sphere\" \"float radius\" 3\n").ok();
    assert_ne!(a, c);
}

#[test]
fn summary_counts() {
    let d = world(
        r#"
        Shape "sphere" Shape "sphere" Shape "trianglemesh" "point3 P" [0 0 0 1 0 0 0 1 0] "integer indices" [0 1 2]
        LightSource "point" LightSource "distant" LightSource "point"
        Material "conductor"
        MakeNamedMaterial "n" "string type" "diffuse"
        Texture "a" "float" "constant"
        MakeNamedMedium "m" "string type" "homogeneous"
        ObjectBegin "o" Shape "disk" ObjectEnd
        ObjectInstance "o" ObjectInstance "o"
        "#,
    );
    let s = d.summary();
    assert!(
        s.contains("shapes:       3 (2 sphere, 1 trianglemesh)"),
        "{}",
        s
    );
    assert!(s.contains("lights:       3 (1 distant, 2 point)"), "{}", s);
    assert!(s.contains("materials:    2"), "{}", s);
    assert!(s.contains("named materials: 1"), "{}", s);
    assert!(s.contains("1 float, 0 spectrum"), "{}", s);
    assert!(s.contains("media:        1"), "{}", s);
    assert!(s.contains("1 definitions, 2 uses"), "{}", s);
    assert!(s.lines().count() < 25);
}

#[test]
fn redefinitions_are_deferred_errors() {
    let r = run(r#"
        WorldBegin
        MakeNamedMaterial "m" "string type" "diffuse"
        MakeNamedMaterial "m" "string type" "conductor"
        Texture "t" "float" "constant"
        Texture "t" "float" "constant"
        Texture "t" "spectrum" "constant"
        Texture "c" "color" "constant"
        Shape "sphere"
    "#);
    assert_eq!(
        r.errors(),
        vec![
            "m: named material redefined.",
            "Redefining texture \"t\".",
            "color: texture type unknown. Must be \"float\" or \"spectrum\".",
        ]
    );
    let lines: Vec<u32> = r
        .diagnostics
        .iter()
        .map(|d| d.loc.as_ref().unwrap().line)
        .collect();
    assert_eq!(lines, vec![4, 6, 8]);
    // Deferred: parsing went on to the end.
    assert_eq!(r.err().message, FATAL_ERRORS_MESSAGE);
}

#[test]
fn imported_files_resolve_paths_against_the_search_directory() {
    // Paths are relative to the command-line file's folder, not to the
    // folder of the file that names them (spec §2.8).
    let dir = temp_dir();
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    write(&dir, "wood.png", "x");
    write(
        &dir,
        "sub/part.pbrt",
        "Texture \"w\" \"spectrum\" \"imagemap\" \"string filename\" \"wood.png\"\n",
    );
    let main = write(&dir, "main.pbrt", "WorldBegin\nImport \"sub/part.pbrt\"\n");
    let d = run_files(&[main]).ok();
    assert_eq!(d.missing_textures, 0);
    assert!(d.spectrum_texture("w").is_some());
}
