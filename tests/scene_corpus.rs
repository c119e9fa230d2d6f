//! Whole-scene properties over every scene we have: the reference scenes that pbrt-v4 itself
//! parsed without a single warning (tests/data/reference-scenes, see PROVENANCE.md), the
//! README's example scene, and the valid test corpus (tests/data/scenes/valid).
//!
//! - the builder accepts each with no error and no warning, as pbrt-v4 did;
//! - `--format` preserves meaning: the description built from the formatted text equals the
//!   one built from the original;
//! - `--format` is a fixed point: formatting formatted output changes nothing.

use std::path::{Path, PathBuf};

use pbrt::scene::builder::BasicSceneBuilder;
use pbrt::scene::description::SceneDescription;
use pbrt::scene::options::PbrtOptions;
use pbrt::scene::parser::{parse_files, parse_str_no_end};
use pbrt::scene::writer::{FormatMode, FormattingTarget};
use pbrt::scene::ParserTarget;
use pbrt::util::error::Reporter;

fn corpus() -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![root.join("scenes/cornell-box.pbrt")];
    for dir in ["tests/data/reference-scenes", "tests/data/scenes/valid"] {
        let Ok(rd) = std::fs::read_dir(root.join(dir)) else { continue };
        let mut v: Vec<PathBuf> = rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "pbrt"))
            .collect();
        v.sort();
        files.extend(v);
    }
    files
}

fn build_file(path: &Path) -> (SceneDescription, Reporter) {
    let mut b = BasicSceneBuilder::new(PbrtOptions::default(), Reporter::silent());
    let r = parse_files(&mut b, &[path.to_string_lossy().into_owned()]);
    let (desc, rep) = b.into_parts();
    if let Err(e) = r.and(desc.as_ref().map(|_| ()).map_err(|e| e.clone())) {
        panic!("{}: {}\n{:?}", path.display(), e, rep.diagnostics);
    }
    (desc.unwrap(), rep)
}

/// Builds from text as if it were the file `as_file` (same search directory, same name).
fn build_text(text: &str, as_file: &Path) -> SceneDescription {
    let mut b = BasicSceneBuilder::new(PbrtOptions::default(), Reporter::silent());
    let dir = pbrt::util::file::search_directory_for(as_file);
    b.set_search_directory(Some(&dir));
    let r = parse_str_no_end(&mut b, text, &as_file.to_string_lossy(), Some(&dir)).and_then(|_| b.end_of_files());
    let (desc, rep) = b.into_parts();
    match r.and(desc.as_ref().map(|_| ()).map_err(|e| e.clone())) {
        Ok(()) => desc.unwrap(),
        Err(e) => panic!("{} (formatted): {}\n{:?}\n---\n{}", as_file.display(), e, rep.diagnostics, text),
    }
}

fn format_text(text: &str, name: &Path) -> String {
    let mut t = FormattingTarget::new(FormatMode::default(), Vec::<u8>::new(), Reporter::silent());
    let dir = pbrt::util::file::search_directory_for(name);
    parse_str_no_end(&mut t, text, &name.to_string_lossy(), Some(&dir))
        .and_then(|_| t.end_of_files())
        .unwrap_or_else(|e| panic!("{}: format failed: {}", name.display(), e));
    let f = t.finish();
    f.result.unwrap_or_else(|e| panic!("{}: format failed: {}", name.display(), e));
    String::from_utf8(f.out).expect("formatter wrote invalid UTF-8")
}

#[test]
fn pbrt_v4_reference_scenes_build_without_diagnostics() {
    let files: Vec<PathBuf> = corpus().into_iter().filter(|f| !f.to_string_lossy().contains("scenes/valid")).collect();
    assert!(files.len() >= 21, "reference scenes missing: {:?}", files);
    for f in &files {
        let (desc, rep) = build_file(f);
        assert!(
            rep.diagnostics.is_empty(),
            "{}: pbrt-v4 printed nothing for this scene, we printed {:?}",
            f.display(),
            rep.diagnostics
        );
        assert!(!desc.shapes.is_empty(), "{}: no shapes", f.display());
    }
}

#[test]
fn valid_corpus_builds() {
    for f in corpus() {
        build_file(&f);
    }
}

#[test]
fn format_preserves_meaning_and_is_a_fixed_point() {
    for f in corpus() {
        let original = std::fs::read_to_string(&f).unwrap();
        let (desc, _) = build_file(&f);
        let once = format_text(&original, &f);
        let twice = format_text(&once, &f);
        assert_eq!(once, twice, "{}: formatting formatted output changed it", f.display());
        let desc2 = build_text(&once, &f);
        assert!(desc == desc2, "{}: description differs after --format\n{}", f.display(), once);
    }
}

/// Control for the test above: the description comparison does see a one-ulp change in a
/// material parameter, a changed transform and a dropped parameter.
#[test]
fn description_equality_detects_changes() {
    let f = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/cornell-box.pbrt");
    let original = std::fs::read_to_string(&f).unwrap();
    let base = build_text(&original, &f);
    for (from, to) in [
        ("[ 0.75 0.75 0.75 ]", "[ 0.75 0.75 0.75000006 ]"),
        ("Translate -0.4 -0.6 0.3", "Translate -0.4 -0.6 0.31"),
        ("\"float roughness\" [ 0.05 ]", ""),
    ] {
        assert!(original.contains(from), "fixture changed: {from}");
        let changed = build_text(&original.replacen(from, to, 1), &f);
        assert!(base != changed, "change {from:?} -> {to:?} not seen by SceneDescription equality");
    }
}
