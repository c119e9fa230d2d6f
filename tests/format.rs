//! `pbrt --format`, `--toply` and `--upgrade` (spec §2.9), through the
//! library: exact output for small inputs, derived by hand from pbrt-v4's
//! printing rules (`FormattingParserTarget` in parser.cpp,
//! `ToParameterDefinition` in paramdict.cpp, double-conversion's shortest
//! float form); formatting is a fixed point and preserves every directive
//! and parameter over a corpus; `--upgrade` produces pbrt-v4 syntax with
//! pbrt-v4's conversions; `--toply` writes PLY files whose data equals the
//! original arrays (read back with a small reader written here).

mod common;

use std::path::{Path, PathBuf};

use pbrt::scene::parser::parse_string;
use pbrt::scene::writer::{format_string, FormatMode, FormattingTarget};
use pbrt::scene::{ActiveTransform, FileLoc, ParsedParameter, ParsedParameterVector, ParserTarget, Result};
use pbrt::util::error::{Reporter, Severity};

const FORMAT: FormatMode = FormatMode { to_ply: false, upgrade: false, pbrt_layout: false };
const PBRT_LAYOUT: FormatMode = FormatMode { to_ply: false, upgrade: false, pbrt_layout: true };
const UPGRADE: FormatMode = FormatMode { to_ply: false, upgrade: true, pbrt_layout: false };

fn fmt_mode(text: &str, mode: FormatMode) -> (String, Reporter) {
    let (r, rep) = format_string(text, mode);
    match r {
        Ok(s) => (s, rep),
        Err(e) => panic!("formatting failed: {}\n--- input ---\n{}", e, text),
    }
}

fn fmt(text: &str) -> String {
    fmt_mode(text, FORMAT).0
}

fn upgrade(text: &str) -> (String, Reporter) {
    fmt_mode(text, UPGRADE)
}

fn warnings(rep: &Reporter) -> Vec<String> {
    rep.warnings().map(|d| d.message.clone()).collect()
}

// ---------------------------------------------------------------------------
// Exact layout, from pbrt-v4's printing rules.

#[test]
fn numbers_use_the_shortest_round_trip_form() {
    // double-conversion ToShortestSingle with decimal range [1e-6, 1e9):
    // plain digits inside it, bare exponents outside, "-0" for negative zero.
    assert_eq!(
        fmt("Translate 0.1 1e-7 1e9\nScale -0 1.5 100\nRotate 90 0 0.000001 1\n"),
        "Translate 0.1 1e-7 1e9\nScale -0 1.5 100\nRotate 90 0 0.000001 1\n"
    );
    assert_eq!(fmt("Translate 1.0000000 2.50 123456789\n"), "Translate 1 2.5 123456790\n");
    assert_eq!(fmt("TransformTimes 0 .5"), "TransformTimes 0 0.5\n");
}

#[test]
fn look_at_takes_three_lines() {
    assert_eq!(fmt("LookAt 1 2 3 4 5 6 7 8 9"), "LookAt 1 2 3\n    4 5 6\n    7 8 9\n");
    // Inside an attribute block the continuation lines keep the indent.
    assert_eq!(
        fmt("AttributeBegin LookAt 1 2 3 4 5 6 7 8 9 AttributeEnd"),
        "\nAttributeBegin\n    LookAt 1 2 3\n        4 5 6\n        7 8 9\nAttributeEnd\n"
    );
}

#[test]
fn transforms_print_sixteen_values_and_two_spaces() {
    // "Transform [ " then "%f " per value then " ]".
    let m = "1 0 0 0 0 1 0 0 0 0 1 0 0.5 0 0 1";
    assert_eq!(fmt(&format!("Transform [ {} ]", m)), "Transform [ 1 0 0 0 0 1 0 0 0 0 1 0 0.5 0 0 1  ]\n");
    assert_eq!(fmt(&format!("ConcatTransform [{}]", m)), "ConcatTransform [ 1 0 0 0 0 1 0 0 0 0 1 0 0.5 0 0 1  ]\n");
}

#[test]
fn world_begin_and_blocks() {
    assert_eq!(fmt("WorldBegin"), "\n\nWorldBegin\n\n");
    // A blank line before each AttributeBegin; 4 more spaces inside; a
    // directive's parameters 4 further than the directive.
    let text = "AttributeBegin\nAttributeBegin\nShape \"sphere\" \"float radius\" 2\nAttributeEnd\nAttributeEnd\n";
    assert_eq!(
        fmt(text),
        "\nAttributeBegin\n\n    AttributeBegin\n        Shape \"sphere\"\n            \"float radius\" [ 2 ]\n    AttributeEnd\nAttributeEnd\n"
    );
    // ObjectBegin does not indent.
    assert_eq!(
        fmt("ObjectBegin \"o\" Shape \"sphere\" ObjectEnd ObjectInstance \"o\""),
        "ObjectBegin \"o\"\nShape \"sphere\"\nObjectEnd\nObjectInstance \"o\"\n"
    );
    // An unmatched AttributeEnd does not push the indent below zero.
    assert_eq!(fmt("AttributeEnd\nIdentity"), "AttributeEnd\nIdentity\n");
    // Past MAX_INDENT_DEPTH levels the indent stops growing.
    let depth = pbrt::scene::writer::MAX_INDENT_DEPTH + 50;
    let out = fmt(&format!("{}Identity\n{}", "AttributeBegin\n".repeat(depth), "AttributeEnd\n".repeat(depth)));
    let identity = out.lines().find(|l| l.trim() == "Identity").unwrap();
    assert_eq!(identity.len() - "Identity".len(), 4 * pbrt::scene::writer::MAX_INDENT_DEPTH);
    assert!(out.ends_with("\nAttributeEnd\n") && out.lines().last() == Some("AttributeEnd"));
}

#[test]
fn simple_directives() {
    let text = "ReverseOrientation CoordinateSystem \"a\" CoordSysTransform \"camera\" \
                ActiveTransform StartTime ActiveTransform EndTime ActiveTransform All \
                ColorSpace \"aces2065-1\" MediumInterface \"in\" \"out\" MediumInterface \"both\" \
                NamedMaterial \"m\" Identity";
    assert_eq!(
        fmt(text),
        "ReverseOrientation\nCoordinateSystem \"a\"\nCoordSysTransform \"camera\"\n\
         ActiveTransform StartTime\nActiveTransform EndTime\nActiveTransform All\n\
         ColorSpace \"aces2065-1\"\nMediumInterface \"in\" \"out\"\nMediumInterface \"both\" \"both\"\n\
         NamedMaterial \"m\"\nIdentity\n"
    );
    // Option values are printed as written.
    assert_eq!(
        fmt("Option \"seed\" 5 Option \"disablepixeljitter\" true Option \"rendercoordsys\" \"world\""),
        "Option \"seed\" 5\nOption \"disablepixeljitter\" true\nOption \"rendercoordsys\" \"world\"\n"
    );
}

#[test]
fn parameters_one_per_line_with_brackets() {
    let text = "Shape \"sphere\" \"float radius\" 2 \"integer n\" [ 1 2 ] \"string s\" \"x\" \
                \"bool b\" false \"point2 p\" [ 0.5 1 ] \"texture alpha\" \"tex\"";
    assert_eq!(
        fmt(text),
        "Shape \"sphere\"\n    \"float radius\" [ 2 ]\n    \"integer n\" [ 1 2 ]\n    \"string s\" [ \"x\" ]\n    \
         \"bool b\" [ false ]\n    \"point2 p\" [ 0.5 1 ]\n    \"texture alpha\" [ \"tex\" ]\n"
    );
}

#[test]
fn long_parameter_lists_wrap_after_column_80() {
    // ToParameterDefinition at indent 0: the text so far is `"float x" [ `
    // (12 characters), the column starts at 0 + 4 + 12 = 16 and each "1 "
    // adds 2. A value goes on a new line when the column has passed 80
    // before it: after 33 values the column is 82, so value 34 starts a
    // new line indented 0 + 10 + len("float") + len("x") = 16 spaces.
    let values = vec!["1"; 40].join(" ");
    let expected =
        format!("Shape \"x\"\n    \"float x\" [ {}\n{}{}]\n", "1 ".repeat(33), " ".repeat(16), "1 ".repeat(7));
    assert_eq!(fmt(&format!("Shape \"x\" \"float x\" [ {} ]", values)), expected);

    // Inside a block (indent 4) the same list wraps after 31 values (the
    // column starts at 4 + 4 + 12 = 20) and continues at 4 + 16 = 20.
    let expected = format!(
        "\nAttributeBegin\n    Shape \"x\"\n        \"float x\" [ {}\n{}{}]\nAttributeEnd\n",
        "1 ".repeat(31),
        " ".repeat(20),
        "1 ".repeat(9)
    );
    assert_eq!(fmt(&format!("AttributeBegin Shape \"x\" \"float x\" [ {} ] AttributeEnd", values)), expected);
}

#[test]
fn attribute_and_named_medium_layouts() {
    // One parameter: on the directive's line, after ToParameterList(0)'s
    // four spaces, and followed by an extra newline.
    assert_eq!(fmt("Attribute \"shape\" \"float radius\" 2"), "Attribute \"shape\"     \"float radius\" [ 2 ]\n\n");
    assert_eq!(
        fmt("Attribute \"light\" \"float scale\" 2 \"float power\" 3"),
        "Attribute \"light\" \n    \"float scale\" [ 2 ]\n    \"float power\" [ 3 ]\n"
    );
    // MakeNamedMedium is followed by a blank line.
    assert_eq!(
        fmt("MakeNamedMedium \"m\" \"string type\" \"homogeneous\""),
        "MakeNamedMedium \"m\"\n    \"string type\" [ \"homogeneous\" ]\n\n"
    );
    assert_eq!(
        fmt("Texture \"t\" \"float\" \"constant\" \"float value\" 1"),
        "Texture \"t\" \"float\" \"constant\"\n    \"float value\" [ 1 ]\n"
    );
    assert_eq!(fmt("Accelerator \"kdtree\""), "Accelerator \"kdtree\"\n");
}

#[test]
fn comments_stay_in_place_at_the_current_indent() {
    let text = "# top\nShape \"sphere\" \"float radius\" 1 # after\nAttributeBegin\n# inside\nAttributeEnd\n";
    assert_eq!(
        fmt(text),
        "# top\nShape \"sphere\"\n    \"float radius\" [ 1 ]\n# after\n\nAttributeBegin\n    # inside\nAttributeEnd\n"
    );
    // pbrt-v4 prints a comment when its parser reads it, which for a
    // comment after a parameter list is before the directive is printed.
    assert_eq!(
        fmt_mode(text, PBRT_LAYOUT).0,
        "# top\n# after\nShape \"sphere\"\n    \"float radius\" [ 1 ]\n\nAttributeBegin\n    # inside\nAttributeEnd\n"
    );
}

#[test]
fn include_and_import_are_printed_not_followed() {
    let out = fmt("Include \"no/such file.pbrt\"\nWorldBegin\nAttributeBegin\nImport \"missing.pbrt\"\nAttributeEnd\n");
    assert_eq!(
        out,
        "Include \"no/such file.pbrt\"\n\n\nWorldBegin\n\n\nAttributeBegin\n    Import \"missing.pbrt\"\nAttributeEnd\n"
    );
}

#[test]
fn transform_begin_end_become_attribute_begin_end() {
    let (out, rep) = fmt_mode("TransformBegin\nTranslate 1 0 0\nTransformEnd\nWorldBegin\nWorldEnd\n", FORMAT);
    assert_eq!(out, "\nAttributeBegin\n    Translate 1 0 0\nAttributeEnd\n\n\nWorldBegin\n\n");
    assert_eq!(
        warnings(&rep),
        ["Rewriting \"TransformBegin\" to \"AttributeBegin\".", "Rewriting \"TransformEnd\" to \"AttributeEnd\"."]
    );
    assert_eq!(rep.warnings().next().and_then(|d| d.loc.as_ref()).map(|l| l.line), Some(1));
    // pbrt-v4 itself prints no blank line before the rewritten one.
    let (out, _) = fmt_mode("TransformBegin\nTransformEnd\n", PBRT_LAYOUT);
    assert_eq!(out, "AttributeBegin\nAttributeEnd\n");
}

#[test]
fn v3_parameter_types_and_quoted_bools_are_rewritten() {
    let out = fmt("Shape \"x\" \"point P\" [ 1 2 3 ] \"vector S\" [ 0 0 1 ] \"color Kd\" [ .5 .5 .5 ] \"bool b\" \"true\" \"bool c\" [ \"false\" \"true\" ]");
    assert_eq!(
        out,
        "Shape \"x\"\n    \"point3 P\" [ 1 2 3 ]\n    \"vector3 S\" [ 0 0 1 ]\n    \"rgb Kd\" [ 0.5 0.5 0.5 ]\n    \
         \"bool b\" [ true ]\n    \"bool c\" [ false true ]\n"
    );
}

#[test]
fn parameter_order() {
    let text = "Shape \"sphere\" \"float radius\" 1 \"float zmin\" -1 \"float radius\" 2";
    // Written order, so the later duplicate still wins after a round trip.
    assert_eq!(
        fmt(text),
        "Shape \"sphere\"\n    \"float radius\" [ 1 ]\n    \"float zmin\" [ -1 ]\n    \"float radius\" [ 2 ]\n"
    );
    // pbrt-v4 prints its dictionary's reversed list.
    assert_eq!(
        fmt_mode(text, PBRT_LAYOUT).0,
        "Shape \"sphere\"\n    \"float radius\" [ 2 ]\n    \"float zmin\" [ -1 ]\n    \"float radius\" [ 1 ]\n"
    );
}

#[test]
fn parameter_type_errors_are_fatal() {
    let (r, _) = format_string("Shape \"x\" \"normal3 N\" [ 0 0 1 ]", FORMAT);
    let e = r.unwrap_err();
    assert_eq!(e.message, "\"normal3\": unknown parameter type");
    assert_eq!(e.loc.map(|l| l.line), Some(1));
    let (r, _) = format_string("Shape \"x\" \"float r\" \"abc\"", FORMAT);
    assert_eq!(r.unwrap_err().message, "\"r\": non-numeric values provided for numeric-valued parameter");
    let (r, _) = format_string("Shape \"x\" \"string s\" 1", FORMAT);
    assert_eq!(r.unwrap_err().message, "\"s\": non-string values provided for string-valued parameter");
    let (r, rep) = format_string("Shape \"x\" \"bool b\" \"maybe\"", FORMAT);
    assert_eq!(r.unwrap_err().message, "\"b\": non-Boolean values provided for Boolean-valued parameter");
    assert!(rep.errors().any(|d| d.message.contains("neither \"true\" nor \"false\"")));
}

// ---------------------------------------------------------------------------
// Corpus properties: fixed point and preserved meaning.

fn corpus() -> Vec<(PathBuf, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/scenes");
    let mut files = Vec::new();
    for dir in ["format", "valid"] {
        let Ok(entries) = std::fs::read_dir(root.join(dir)) else { continue };
        for e in entries.flatten() {
            let p = e.path();
            if p.extension().is_some_and(|x| x == "pbrt") {
                let text = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {}", p.display(), e));
                files.push((p, text));
            }
        }
    }
    files.sort();
    assert!(files.len() >= 4, "the format corpus is missing");
    files
}

#[test]
fn formatting_is_a_fixed_point() {
    for (path, text) in corpus() {
        let once = fmt(&text);
        let twice = fmt(&once);
        assert_eq!(once, twice, "{}: formatting the output changed it", path.display());
        // --upgrade prints some lines in its own layout (as pbrt-v4 does),
        // which --format then settles.
        let (upgraded, _) = upgrade(&text);
        let once = fmt(&upgraded);
        assert_eq!(fmt(&once), once, "{}: formatting upgraded output is not a fixed point", path.display());
    }
}

/// Records every directive the parser reports, with its arguments (floats
/// by bit pattern) and parameters, normalised the way formatting changes
/// spelling but not meaning: v3 type names, quoted bools, TransformBegin.
#[derive(Default)]
struct Recorder {
    calls: Vec<(String, Vec<ParsedParameter>)>,
}

fn bits(v: &[f32]) -> Vec<u32> {
    v.iter().map(|x| x.to_bits()).collect()
}

impl Recorder {
    fn push(&mut self, what: String) -> Result<()> {
        self.calls.push((what, Vec::new()));
        Ok(())
    }
    fn with(&mut self, what: String, params: ParsedParameterVector) -> Result<()> {
        let params = params
            .into_iter()
            .map(|mut p| {
                match p.ty.as_str() {
                    "point" => p.ty = "point3".into(),
                    "vector" => p.ty = "vector3".into(),
                    "color" => p.ty = "rgb".into(),
                    _ => {}
                }
                if p.ty == "bool" && !p.strings.is_empty() {
                    p.bools = p.strings.iter().map(|s| s == "true").collect();
                    p.strings.clear();
                }
                p
            })
            .collect();
        self.calls.push((what, params));
        Ok(())
    }
}

impl ParserTarget for Recorder {
    fn option(&mut self, name: &str, value: &str, _: FileLoc) -> Result<()> {
        self.push(format!("Option {} {}", name, value))
    }
    fn identity(&mut self, _: FileLoc) -> Result<()> {
        self.push("Identity".into())
    }
    fn translate(&mut self, d: [f32; 3], _: FileLoc) -> Result<()> {
        self.push(format!("Translate {:?}", bits(&d)))
    }
    fn rotate(&mut self, a: f32, v: [f32; 3], _: FileLoc) -> Result<()> {
        self.push(format!("Rotate {} {:?}", a.to_bits(), bits(&v)))
    }
    fn scale(&mut self, s: [f32; 3], _: FileLoc) -> Result<()> {
        self.push(format!("Scale {:?}", bits(&s)))
    }
    fn look_at(&mut self, e: [f32; 3], l: [f32; 3], u: [f32; 3], _: FileLoc) -> Result<()> {
        self.push(format!("LookAt {:?} {:?} {:?}", bits(&e), bits(&l), bits(&u)))
    }
    fn concat_transform(&mut self, m: [f32; 16], _: FileLoc) -> Result<()> {
        self.push(format!("ConcatTransform {:?}", bits(&m)))
    }
    fn transform(&mut self, m: [f32; 16], _: FileLoc) -> Result<()> {
        self.push(format!("Transform {:?}", bits(&m)))
    }
    fn coordinate_system(&mut self, n: &str, _: FileLoc) -> Result<()> {
        self.push(format!("CoordinateSystem {}", n))
    }
    fn coord_sys_transform(&mut self, n: &str, _: FileLoc) -> Result<()> {
        self.push(format!("CoordSysTransform {}", n))
    }
    fn active_transform(&mut self, w: ActiveTransform, _: FileLoc) -> Result<()> {
        self.push(format!("ActiveTransform {:?}", w))
    }
    fn transform_times(&mut self, s: f32, e: f32, _: FileLoc) -> Result<()> {
        self.push(format!("TransformTimes {} {}", s.to_bits(), e.to_bits()))
    }
    fn color_space(&mut self, n: &str, _: FileLoc) -> Result<()> {
        self.push(format!("ColorSpace {}", n))
    }
    fn pixel_filter(&mut self, n: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.with(format!("PixelFilter {}", n), p)
    }
    fn film(&mut self, n: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.with(format!("Film {}", n), p)
    }
    fn sampler(&mut self, n: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.with(format!("Sampler {}", n), p)
    }
    fn accelerator(&mut self, n: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.with(format!("Accelerator {}", n), p)
    }
    fn integrator(&mut self, n: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.with(format!("Integrator {}", n), p)
    }
    fn camera(&mut self, n: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.with(format!("Camera {}", n), p)
    }
    fn make_named_medium(&mut self, n: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.with(format!("MakeNamedMedium {}", n), p)
    }
    fn medium_interface(&mut self, i: &str, o: &str, _: FileLoc) -> Result<()> {
        self.push(format!("MediumInterface {} {}", i, o))
    }
    fn world_begin(&mut self, _: FileLoc) -> Result<()> {
        self.push("WorldBegin".into())
    }
    fn attribute_begin(&mut self, _: FileLoc) -> Result<()> {
        self.push("AttributeBegin".into())
    }
    fn attribute_end(&mut self, _: FileLoc) -> Result<()> {
        self.push("AttributeEnd".into())
    }
    fn transform_begin(&mut self, _: FileLoc) -> Result<()> {
        self.push("AttributeBegin".into())
    }
    fn transform_end(&mut self, _: FileLoc) -> Result<()> {
        self.push("AttributeEnd".into())
    }
    fn attribute(&mut self, t: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.with(format!("Attribute {}", t), p)
    }
    fn texture(&mut self, n: &str, t: &str, c: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.with(format!("Texture {} {} {}", n, t, c), p)
    }
    fn material(&mut self, n: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.with(format!("Material {}", n), p)
    }
    fn make_named_material(&mut self, n: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.with(format!("MakeNamedMaterial {}", n), p)
    }
    fn named_material(&mut self, n: &str, _: FileLoc) -> Result<()> {
        self.push(format!("NamedMaterial {}", n))
    }
    fn light_source(&mut self, n: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.with(format!("LightSource {}", n), p)
    }
    fn area_light_source(&mut self, n: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.with(format!("AreaLightSource {}", n), p)
    }
    fn shape(&mut self, n: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.with(format!("Shape {}", n), p)
    }
    fn reverse_orientation(&mut self, _: FileLoc) -> Result<()> {
        self.push("ReverseOrientation".into())
    }
    fn object_begin(&mut self, n: &str, _: FileLoc) -> Result<()> {
        self.push(format!("ObjectBegin {}", n))
    }
    fn object_end(&mut self, _: FileLoc) -> Result<()> {
        self.push("ObjectEnd".into())
    }
    fn object_instance(&mut self, n: &str, _: FileLoc) -> Result<()> {
        self.push(format!("ObjectInstance {}", n))
    }
    fn end_of_files(&mut self) -> Result<()> {
        Ok(())
    }
    fn import(&mut self, f: &str, _: FileLoc) -> Result<()> {
        self.push(format!("Import {}", f))
    }
}

fn record(text: &str) -> Vec<(String, Vec<ParsedParameter>)> {
    // WorldEnd is only accepted when formatting.
    let text: String = text.lines().filter(|l| l.trim() != "WorldEnd").map(|l| format!("{}\n", l)).collect();
    let mut r = Recorder::default();
    if let Err(e) = parse_string(&mut r, &text) {
        panic!("recording failed: {}\n{}", e, text);
    }
    r.calls
}

#[test]
fn formatting_preserves_every_directive_and_parameter() {
    for (path, text) in corpus() {
        // Include/Import are not followed when formatting but are when
        // recording; those files are covered by the fixed-point test.
        if text.lines().any(|l| l.trim_start().starts_with("Include") || l.trim_start().starts_with("Import")) {
            continue;
        }
        let before = record(&text);
        let after = record(&fmt(&text));
        assert_eq!(before.len(), after.len(), "{}: directive count changed", path.display());
        for (b, a) in before.iter().zip(&after) {
            assert_eq!(b, a, "{}: a directive changed", path.display());
        }
    }
}

#[test]
fn strings_are_escaped_so_they_read_back() {
    let text = "Shape \"x\" \"string s\" [ \"a\\\"b\" \"back\\\\slash\" \"new\\nline\" \"cr\\rx\" \"tab\\tz\" ]\n\
                Texture \"we\\\"ird\" \"float\" \"constant\"\nNamedMaterial \"m\\\\\"\n";
    let out = fmt(text);
    assert!(out.contains("\"a\\\"b\" \"back\\\\slash\" \"new\\nline\" \"cr\\rx\""), "{}", out);
    assert_eq!(record(text), record(&out));
    let strings = &record(&out)[0].1[0].strings;
    assert_eq!(strings, &["a\"b", "back\\slash", "new\nline", "cr\rx", "tab\tz"]);
}

// ---------------------------------------------------------------------------
// --upgrade

fn param_value_line<'a>(out: &'a str, decl: &str) -> &'a str {
    out.lines().find(|l| l.trim_start().starts_with(decl)).unwrap_or_else(|| panic!("no {} in\n{}", decl, out))
}

/// The single float in a `"float name" [ v ]` line.
fn float_in(out: &str, decl: &str) -> f32 {
    let l = param_value_line(out, decl);
    let v = l[l.find('[').unwrap() + 1..l.find(']').unwrap()].trim();
    v.parse().unwrap_or_else(|_| panic!("{:?} in {:?}", v, l))
}

#[test]
fn upgrade_film_filter_sampler_camera() {
    let (out, _) =
        upgrade("Film \"image\" \"float scale\" 2.5 \"float maxsampleluminance\" 20 \"integer xresolution\" 8");
    assert_eq!(
        out,
        "Film \"rgb\"\n    \"float maxcomponentvalue\" [ 20 ]\n    \"float iso\" [ 250 ]\n    \"integer xresolution\" [ 8 ]\n"
    );

    // Lookups take the last-written parameter, as pbrt-v4's dictionary
    // does; every copy of a converted parameter goes.
    let (out, _) = upgrade("Film \"rgb\" \"float scale\" 1 \"float scale\" 3");
    assert_eq!(out, "Film \"rgb\"\n    \"float iso\" [ 300 ]\n");

    // Gaussian alpha a becomes sigma 1/sqrt(2a), in single precision.
    for a in [2.0f32, 0.5, 1.0, 3.0, 0.125] {
        let (out, _) =
            upgrade(&format!("PixelFilter \"gaussian\" \"float alpha\" {} \"float xwidth\" 1.5 \"float ywidth\" 2", a));
        let sigma = float_in(&out, "\"float sigma\"");
        assert_eq!(sigma.to_bits(), (1.0f32 / (2.0f32 * a).sqrt()).to_bits(), "alpha {}", a);
        assert_eq!(float_in(&out, "\"float xradius\""), 1.5);
        assert_eq!(float_in(&out, "\"float yradius\""), 2.0);
        assert!(!out.contains("width") && !out.contains("alpha"), "{}", out);
    }
    // Only the gaussian's alpha is converted.
    let (out, _) = upgrade("PixelFilter \"mitchell\" \"float alpha\" 2");
    assert!(out.contains("\"float alpha\" [ 2 ]"));

    for (v3, v4) in [
        ("lowdiscrepancy", "paddedsobol"),
        ("02sequence", "paddedsobol"),
        ("maxmindist", "pmj02bn"),
        ("random", "independent"),
        ("halton", "halton"),
    ] {
        assert_eq!(upgrade(&format!("Sampler \"{}\"", v3)).0, format!("Sampler \"{}\"\n", v4));
    }
    assert_eq!(upgrade("Camera \"environment\"").0, "Camera \"spherical\" \"string mapping\" \"equirectangular\"\n");
    assert_eq!(
        upgrade("Camera \"realistic\" \"bool simpleweighting\" true \"string lensfile\" \"a.dat\"").0,
        "Camera \"realistic\"\n    \"string lensfile\" [ \"a.dat\" ]\n"
    );
    // Without --upgrade nothing is renamed.
    assert_eq!(fmt("Sampler \"random\""), "Sampler \"random\"\n");
}

#[test]
fn upgrade_integrators() {
    let (out, _) = upgrade("Integrator \"directlighting\" \"float rrthreshold\" 0.5");
    assert_eq!(out, "Integrator \"path\"\n    \"integer maxdepth\" [ 1 ]\n");
    // v4 reads "lightsampler"; v3's "spatial" is v4's "bvh".
    let (out, _) = upgrade("Integrator \"path\" \"string lightsamplestrategy\" \"spatial\" \"integer maxdepth\" 5");
    assert_eq!(out, "Integrator \"path\"\n    \"string lightsampler\" \"bvh\"\n    \"integer maxdepth\" [ 5 ]\n");
    let (out, _) = upgrade("Integrator \"volpath\" \"string lightsamplestrategy\" \"power\"");
    assert_eq!(out, "Integrator \"volpath\"\n    \"string lightsampler\" \"power\"\n");
    let (out, rep) = upgrade(
        "Integrator \"sppm\" \"integer numiterations\" 64 \"integer imagewritefrequency\" 8 \"integer maxdepth\" 4",
    );
    assert_eq!(out, "Integrator \"sppm\"\n    \"integer maxdepth\" [ 4 ]\n");
    assert_eq!(
        warnings(&rep),
        ["The SPPM integrator no longer takes a \"numiterations\" parameter. This value is now set via the Sampler's number of pixel samples."]
    );
}

#[test]
fn upgrade_media() {
    let (out, _) = upgrade("MakeNamedMedium \"smoke\" \"string type\" \"heterogeneous\" \"integer nx\" 2");
    assert_eq!(out, "MakeNamedMedium \"smoke\"\n    \"string type\" [ \"uniformgrid\" ]\n    \"integer nx\" [ 2 ]\n\n");
    // A medium *named* heterogeneous keeps its name (and its type).
    let (out, _) = upgrade("MakeNamedMedium \"heterogeneous\" \"string type\" \"homogeneous\"");
    assert_eq!(out, "MakeNamedMedium \"heterogeneous\"\n    \"string type\" [ \"homogeneous\" ]\n\n");
}

#[test]
fn upgrade_materials() {
    // uber with Ks 0 becomes diffuse; Kd is renamed; Kr/Kt removed.
    let (out, rep) = upgrade("Material \"uber\" \"rgb Kd\" [ .2 .3 .4 ] \"rgb Ks\" [ 0 0 0 ] \"rgb Kr\" [ 0 0 0 ] \"float roughness\" 0.1 \"float index\" 1.33");
    assert_eq!(out, "Material \"diffuse\"\n    \"rgb reflectance\" [ 0.2 0.3 0.4 ]\n");
    assert!(warnings(&rep).is_empty());
    // Otherwise coateddiffuse, keeping index as eta.
    let (out, _) = upgrade("Material \"uber\" \"rgb Kd\" [ .2 .3 .4 ] \"float index\" 1.33");
    assert_eq!(
        out,
        "Material \"coateddiffuse\"\n    \"float eta\" [ 1.33 ]\n    \"rgb reflectance\" [ 0.2 0.3 0.4 ]\n"
    );
    let (r, rep) = format_string("Material \"uber\" \"texture opacity\" \"mask\"", UPGRADE);
    assert_eq!(r.unwrap_err().message, "Fatal errors during scene updating.");
    assert!(rep.errors().any(|d| d.message.starts_with("Non-opaque \"opacity\" texture in \"uber\"")));

    // plastic: Ks not constant 0 → coateddiffuse, with a warning for the
    // removed Ks; constant 0 → diffuse without roughness.
    let (out, rep) =
        upgrade("Material \"plastic\" \"rgb Kd\" [ .5 .5 .5 ] \"rgb Ks\" [ .25 .25 .25 ] \"float roughness\" 0.1");
    assert_eq!(
        out,
        "Material \"coateddiffuse\"\n    \"rgb reflectance\" [ 0.5 0.5 0.5 ]\n    \"float roughness\" [ 0.1 ]\n"
    );
    assert_eq!(
        warnings(&rep),
        ["Parameter is being removed when converting to \"coateddiffuse\" material: \"rgb Ks\" [ 0.25 0.25 0.25 ]"]
    );
    let (out, _) = upgrade("Material \"plastic\" \"rgb Ks\" [ 0 0 0 ] \"float roughness\" 0.1");
    assert_eq!(out, "Material \"diffuse\"\n");

    let (out, _) = upgrade("Material \"glass\" \"float index\" 1.5 \"rgb Kr\" [ 1 1 1 ]");
    assert_eq!(out, "Material \"dielectric\"\n    \"float eta\" [ 1.5 ]\n");
    let (out, _) = upgrade("Material \"glass\" \"texture index\" \"ior\"");
    assert_eq!(out, "Material \"dielectric\"\n    \"texture eta\" \"ior\"\n");
    let (r, _) = format_string("Material \"glass\" \"float index\" 1.5 \"float eta\" 1.4", UPGRADE);
    assert!(r.is_err());

    let (out, _) = upgrade("Material \"matte\" \"rgb Kd\" [ 1 0 0 ] \"float sigma\" 20");
    assert_eq!(out, "Material \"diffuse\"\n    \"rgb reflectance\" [ 1 0 0 ]\n");
    let (out, _) = upgrade("Material \"mirror\"");
    assert_eq!(
        out,
        "Material \"conductor\"\n    \"float roughness\" [ 0 ]\n    \"spectrum eta\" [ \"metal-Ag-eta\" ]\n    \"spectrum k\" [ \"metal-Ag-k\" ]\n"
    );
    let (out, _) = upgrade("Material \"metal\" \"spectrum eta\" \"metal-Cu-eta\" \"rgb Kr\" [ 1 1 1 ]");
    assert_eq!(out, "Material \"conductor\"\n    \"spectrum eta\" [ \"metal-Cu-eta\" ]\n");
    let (out, _) = upgrade("Material \"substrate\" \"rgb Kd\" [ .5 .5 .5 ] \"rgb Ks\" [ 1 1 1 ]");
    assert_eq!(out, "Material \"coateddiffuse\"\n    \"rgb reflectance\" [ 0.5 0.5 0.5 ]\n");
    let (out, _) = upgrade(
        "Material \"translucent\" \"rgb Kd\" [ .5 .5 .5 ] \"rgb reflect\" [ 0 0 0 ] \"rgb transmit\" [ 1 1 1 ]",
    );
    assert_eq!(out, "Material \"diffusetransmission\"\n    \"rgb transmittance\" [ 0.5 0.5 0.5 ]\n");
    let (out, _) = upgrade("Material \"kdsubsurface\" \"rgb Kd\" [ .5 .5 .5 ]");
    assert_eq!(out, "Material \"subsurface\"\n    \"rgb reflectance\" [ 0.5 0.5 0.5 ]\n");
    let (out, _) = upgrade("Material \"disney\" \"rgb color\" [ .5 .5 .5 ]");
    assert_eq!(out, "Material \"diffuse\"\n    \"rgb reflectance\" [ 0.5 0.5 0.5 ]\n");
    let (out, _) = upgrade("Material \"hair\" \"rgb color\" [ .5 .5 .5 ]");
    assert_eq!(out, "Material \"hair\"\n    \"rgb reflectance\" [ 0.5 0.5 0.5 ]\n");
    assert_eq!(upgrade("Material \"\"").0, "Material \"interface\"\n");
    assert_eq!(upgrade("Material \"none\"").0, "Material \"interface\"\n");
    assert_eq!(
        upgrade("Material \"diffuse\" \"texture bumpmap\" \"b\"").0,
        "Material \"diffuse\"\n    \"texture displacement\" [ \"b\" ]\n"
    );
    let (out, rep) = upgrade("Material \"fourier\" \"string bsdffile\" \"x.bsdf\"");
    assert_eq!(out, "Material \"fourier\"\n    \"string bsdffile\" [ \"x.bsdf\" ]\n");
    assert_eq!(warnings(&rep), ["\"fourier\" material is no longer supported. (But there is \"measured\"!)"]);
}

#[test]
fn upgrade_mix_swaps_materials_and_averages_amount() {
    let (out, rep) = upgrade(
        "MakeNamedMaterial \"A\" \"string type\" \"matte\"\nMakeNamedMaterial \"B\" \"string type\" \"matte\"\n\
         MakeNamedMaterial \"AB\" \"string type\" \"mix\" \"string namedmaterial1\" \"A\" \"string namedmaterial2\" \"B\" \
         \"rgb amount\" [ 0.25 0.5 0.75 ]",
    );
    assert!(
        out.ends_with(
            "MakeNamedMaterial \"AB\"\n    \"string type\" [ \"mix\" ]\n    \"float amount\" [ 0.5 ]\n    \"string materials\" [ \"B\" \"A\" ]\n"
        ),
        "{}",
        out
    );
    assert_eq!(warnings(&rep), ["Changing RGB \"amount\" (0.25, 0.5, 0.75) to scalar average 0.5"]);
    let (out, _) = upgrade(
        "Material \"mix\" \"string namedmaterial1\" \"x\" \"string namedmaterial2\" \"y\" \"rgb amount\" [ .3 .3 .3 ]",
    );
    assert_eq!(out, "Material \"mix\"\n    \"float amount\" [ 0.3 ]\n    \"string materials\" [ \"y\" \"x\" ]\n");
    let (r, rep) = format_string("Material \"mix\" \"string namedmaterial1\" \"x\"", UPGRADE);
    assert!(r.is_err());
    assert!(rep.errors().any(|d| d.message == "Didn't find \"namedmaterial2\" parameter for \"mix\" material."));
}

#[test]
fn upgrade_renames_redefinitions_and_follows_them() {
    let (out, rep) = upgrade(
        "Texture \"t\" \"float\" \"constant\" \"float value\" 1\n\
         Texture \"t\" \"spectrum\" \"constant\" \"rgb value\" [ 1 1 1 ]\n\
         Texture \"t\" \"float\" \"scale\" \"texture tex1\" \"t\" \"float tex2\" 2\n\
         Material \"diffuse\" \"texture displacement\" \"t\"\n\
         MakeNamedMaterial \"m\" \"string type\" \"diffuse\"\nMakeNamedMaterial \"m\" \"string type\" \"conductor\"\n\
         MakeNamedMaterial \"m\" \"string type\" \"mix\" \"string namedmaterial1\" \"m\" \"string namedmaterial2\" \"m\"\n\
         NamedMaterial \"m\"\n\
         ObjectBegin \"o\"\nObjectEnd\nObjectBegin \"o\"\nObjectEnd\nObjectInstance \"o\"\nObjectInstance \"other\"\n",
    );
    let lines: Vec<&str> = out.lines().collect();
    // A float and a spectrum texture of one name are not a redefinition.
    assert_eq!(lines[0], "Texture \"t\" \"float\" \"constant\"");
    assert_eq!(lines[2], "Texture \"t\" \"spectrum\" \"constant\"");
    // The redefinition is renamed; its own reference is to the earlier "t".
    assert_eq!(lines[4], "Texture \"t-renamed-0\" \"float\" \"scale\"");
    assert_eq!(lines[5], "    \"texture tex\" [ \"t\" ]");
    assert_eq!(lines[6], "    \"float scale\" [ 2 ]");
    // Later references use the newest definition.
    assert_eq!(lines[8], "    \"texture displacement\" [ \"t-renamed-0\" ]");
    assert!(out.contains("MakeNamedMaterial \"m-renamed-0\"\n    \"string type\" [ \"conductor\" ]\n"));
    assert!(out.contains("MakeNamedMaterial \"m-renamed-1\"\n    \"string type\" [ \"mix\" ]\n    \"string materials\" [ \"m-renamed-0\" \"m-renamed-0\" ]\n"));
    assert!(out.contains("NamedMaterial \"m-renamed-1\"\n"));
    assert!(out.contains(
        "ObjectBegin \"o-renamed-0\"\nObjectEnd\nObjectInstance \"o-renamed-0\"\nObjectInstance \"other\"\n"
    ));
    assert_eq!(
        warnings(&rep),
        [
            "t: renaming multiply-defined texture",
            "m: renaming multiply-defined named material",
            "m: renaming multiply-defined named material",
            "o: renaming multiply-defined object instance"
        ]
    );
}

#[test]
fn upgrade_textures() {
    let (out, _) = upgrade("Texture \"i\" \"color\" \"imagemap\" \"string filename\" \"a.png\" \"bool trilinear\" \"true\" \"float gamma\" 2.2");
    assert_eq!(
        out,
        "Texture \"i\" \"spectrum\" \"imagemap\"\n    \"string filter\" \"trilinear\"\n    \"string encoding\" \"gamma 2.2\"\n    \"string filename\" [ \"a.png\" ]\n"
    );
    let (out, _) = upgrade("Texture \"i\" \"float\" \"imagemap\" \"bool trilinear\" false \"bool gamma\" true");
    assert_eq!(
        out,
        "Texture \"i\" \"float\" \"imagemap\"\n    \"string filter\" \"bilinear\"\n    \"string encoding\" \"sRGB\"\n"
    );
    let (out, _) = upgrade("Texture \"p\" \"spectrum\" \"ptex\" \"bool gamma\" false");
    assert_eq!(out, "Texture \"p\" \"spectrum\" \"ptex\"\n    \"string encoding\" \"linear\"\n");
    // A spectrum scale texture: the grey rgb becomes the float scale.
    let (out, _) = upgrade("Texture \"s\" \"color\" \"scale\" \"rgb tex1\" [ .5 .5 .5 ] \"texture tex2\" \"i\"");
    assert_eq!(
        out,
        "Texture \"s\" \"spectrum\" \"scale\"\n    \"float scale\" [ 0.5 ]\n    \"texture tex\" [ \"i\" ]\n"
    );
    let (r, rep) =
        format_string("Texture \"s\" \"spectrum\" \"scale\" \"rgb tex1\" [ .5 .6 .5 ] \"texture tex2\" \"i\"", UPGRADE);
    assert_eq!(r.unwrap_err().message, "Fatal errors during scene updating.");
    assert!(rep
        .errors()
        .any(|d| d.message.starts_with("Non-constant \"rgb\" value found for \"scale\" texture parameter \"tex1\"")));
}

#[test]
fn upgrade_lights() {
    let (out, _) = upgrade("LightSource \"point\" \"rgb scale\" [ 2 2 2 ] \"blackbody I\" [ 3000 1.5 ] \"integer samples\" 4 \"float scale\" 2");
    // 2 (rgb scale) × 1.5 (legacy blackbody scale) × 2 (float scale).
    assert_eq!(out, "LightSource \"point\"\n    \"float scale\" [6]\n    \"blackbody I\" [ 3000 ]\n");
    let (out, _) = upgrade("LightSource \"infinite\" \"string mapname\" \"sky.exr\" \"rgb L\" [ 3 3 3 ]");
    assert_eq!(out, "LightSource \"infinite\"\n    \"float scale\" [3]\n    \"string filename\" \"sky.exr\"\n");
    let (out, _) = upgrade("LightSource \"projection\" \"string mapname\" \"slide.png\"");
    assert_eq!(out, "LightSource \"projection\"\n    \"string filename\" \"slide.png\"\n");
    // A v4 one-value blackbody is already fine.
    assert_eq!(
        upgrade("LightSource \"spot\" \"blackbody I\" 5000").0,
        "LightSource \"spot\"\n    \"blackbody I\" [ 5000 ]\n"
    );
    let (r, rep) = format_string("LightSource \"point\" \"rgb scale\" [ 1 2 3 ]", UPGRADE);
    assert_eq!(r.unwrap_err().message, "Fatal errors during scene updating.");
    let e = rep.errors().next().unwrap();
    assert_eq!(
        e.message,
        "In pbrt-v4, \"scale\" is a \"float\" parameter to light sources. Please modify your scene file manually."
    );
    // At the parameter, as pbrt-v4's dict.loc("scale").
    assert!(e.loc.as_ref().is_some_and(|l| l.column > 15), "{:?}", e.loc);
    let (r, _) = format_string("LightSource \"infinite\" \"string mapname\" \"a.exr\" \"rgb L\" [ 1 2 3 ]", UPGRADE);
    assert!(r.is_err());

    let (out, _) =
        upgrade("AreaLightSource \"area\" \"blackbody L\" [ 6500 4 ] \"integer nsamples\" 8 \"bool twosided\" true");
    assert_eq!(out, "AreaLightSource \"diffuse\"\n    \"float scale\" [4]\n    \"blackbody L\" [ 6500 ]\n    \"bool twosided\" [ true ]\n");
}

#[test]
fn upgrade_shapes() {
    let (out, _) = upgrade("Shape \"trianglemesh\" \"point P\" [ 0 0 0 1 0 0 1 1 0 ] \"integer indices\" [ 0 1 2 ] \"color Kd\" [ 1 1 1 ] \"bool discarddegenerateUVs\" \"true\" \"texture shadowalpha\" \"a\"");
    assert_eq!(
        out,
        "Shape \"trianglemesh\"\n    \"point3 P\" [ 0 0 0 1 0 0 1 1 0 ]\n    \"rgb reflectance\" [ 1 1 1 ]\n"
    );
    // Indices are kept when they are not the trivial [0 1 2].
    let (out, _) = upgrade("Shape \"trianglemesh\" \"point3 P\" [ 0 0 0 1 0 0 1 1 0 ] \"integer indices\" [ 0 2 1 ]");
    assert!(out.contains("\"integer indices\" [ 0 2 1 ]"));
    let (out, _) =
        upgrade("Shape \"bilinearmesh\" \"point3 P\" [ 0 0 0 1 0 0 0 1 0 1 1 0 ] \"integer indices\" [ 0 1 2 3 ]");
    assert_eq!(out, "Shape \"bilinearmesh\"\n    \"point3 P\" [ 0 0 0 1 0 0 0 1 0 1 1 0 ]\n");
    let (out, _) = upgrade("Shape \"loopsubdiv\" \"integer nlevels\" 3");
    assert_eq!(out, "Shape \"loopsubdiv\"\n    \"integer levels\" [ 3 ]\n");
    // Float uv pairs become point2 uv, four pairs to a line.
    let (out, _) =
        upgrade("Shape \"trianglemesh\" \"float uv\" [ 0 0 1 0 1 1 0 1 0.5 0.5 ] \"integer indices\" [ 0 1 2 ]");
    assert_eq!(
        out,
        "Shape \"trianglemesh\"\n    \"point2 uv\" [ 0 0 1 0 1 1 0 1 \n        0.5 0.5 ]\n    \"integer indices\" [ 0 1 2 ]\n"
    );
    let (out, _) = upgrade("Shape \"trianglemesh\" \"point2 st\" [ 0 0 1 0 1 1 ]");
    assert_eq!(out, "Shape \"trianglemesh\"\n    \"point2 uv\" [ 0 0 1 0 1 1 ]\n");
}

/// Every parameter type pbrt-v4 accepts when rendering.
const V4_TYPES: &[&str] = &[
    "integer",
    "float",
    "point2",
    "vector2",
    "point3",
    "vector3",
    "normal",
    "bool",
    "string",
    "texture",
    "rgb",
    "blackbody",
    "spectrum",
];

#[test]
fn upgraded_scene_is_pbrt_v4_syntax() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/scenes/format");
    let text = std::fs::read_to_string(root.join("v3_scene.pbrt")).unwrap();
    let (out, _) = upgrade(&text);
    let calls = record(&out);
    let gone = [
        "lightsamplestrategy",
        "xwidth",
        "ywidth",
        "alpha",
        "nlevels",
        "mapname",
        "Kd",
        "index",
        "namedmaterial1",
        "maxsampleluminance",
        "trilinear",
        "gamma",
    ];
    for (what, params) in &calls {
        for p in params {
            if p.name == "type" {
                for v3 in ["uber", "matte", "plastic", "glass", "mirror", "heterogeneous", "mix2"] {
                    assert!(!p.strings.iter().any(|s| s == v3), "{}: v3 type {}", what, v3);
                }
            }
            assert!(V4_TYPES.contains(&p.ty.as_str()), "{}: v3 type {}", what, p.ty);
            assert!(!gone.contains(&p.name.as_str()), "{}: v3 parameter {} left", what, p.name);
        }
        for v3 in [
            "image",
            "lowdiscrepancy",
            "directlighting",
            "environment",
            "uber",
            "matte",
            "plastic",
            "glass",
            "mirror",
            "heterogeneous",
            "\"area\"",
        ] {
            assert!(!what.ends_with(&format!(" {}", v3.trim_matches('"'))), "v3 name left: {}", what);
        }
    }
    assert!(calls.iter().any(|(w, _)| w == "WorldBegin"));
}

// ---------------------------------------------------------------------------
// --toply

struct Ply {
    vertex_props: Vec<String>,
    face_props: Vec<String>,
    vertices: Vec<Vec<f32>>,
    faces: Vec<(Vec<i32>, Option<i32>)>,
}

/// A tiny binary-little-endian PLY reader, enough for what --toply writes.
fn read_ply(path: &Path) -> Ply {
    let data = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {}", path.display(), e));
    let end = b"end_header\n";
    let header_len = data.windows(end.len()).position(|w| w == end).expect("no end_header") + end.len();
    let header = std::str::from_utf8(&data[..header_len]).unwrap();
    let mut lines = header.lines();
    assert_eq!(lines.next(), Some("ply"));
    assert_eq!(lines.next(), Some("format binary_little_endian 1.0"));
    let (mut nv, mut nf) = (0usize, 0usize);
    let (mut vprops, mut fprops) = (Vec::new(), Vec::new());
    let mut in_face = false;
    for l in lines {
        let w: Vec<&str> = l.split_whitespace().collect();
        match w.as_slice() {
            ["element", "vertex", n] => nv = n.parse().unwrap(),
            ["element", "face", n] => {
                nf = n.parse().unwrap();
                in_face = true;
            }
            ["property", "float", name] if !in_face => vprops.push(name.to_string()),
            ["property", "list", "uint8", "int", "vertex_indices"] => fprops.push("vertex_indices".to_string()),
            ["property", "int", name] if in_face => fprops.push(name.to_string()),
            ["end_header"] => {}
            other => panic!("unexpected header line {:?}", other),
        }
    }
    let mut pos = header_len;
    let f32_at = |pos: &mut usize| {
        let v = f32::from_le_bytes(data[*pos..*pos + 4].try_into().unwrap());
        *pos += 4;
        v
    };
    let mut vertices = Vec::new();
    for _ in 0..nv {
        vertices.push((0..vprops.len()).map(|_| f32_at(&mut pos)).collect());
    }
    let i32_at = |pos: &mut usize| {
        let v = i32::from_le_bytes(data[*pos..*pos + 4].try_into().unwrap());
        *pos += 4;
        v
    };
    let mut faces = Vec::new();
    for _ in 0..nf {
        let n = data[pos] as usize;
        pos += 1;
        let idx: Vec<i32> = (0..n).map(|_| i32_at(&mut pos)).collect();
        let fi = if fprops.len() > 1 { Some(i32_at(&mut pos)) } else { None };
        faces.push((idx, fi));
    }
    assert_eq!(pos, data.len(), "trailing bytes in {}", path.display());
    Ply { vertex_props: vprops, face_props: fprops, vertices, faces }
}

/// A fresh scratch folder for this test, removed when the guard is dropped.
fn temp_dir(name: &str) -> common::TestDir {
    common::temp_dir(&format!("format-{name}"))
}

/// A grid mesh of (n+1)² vertices and 2n² triangles, with awkward floats.
struct Grid {
    p: Vec<f32>,
    n: Vec<f32>,
    uv: Vec<f32>,
    indices: Vec<i32>,
    face_indices: Vec<i32>,
}

fn grid(n: usize) -> Grid {
    let mut g = Grid { p: vec![], n: vec![], uv: vec![], indices: vec![], face_indices: vec![] };
    for j in 0..=n {
        for i in 0..=n {
            let (u, v) = (i as f32 / n as f32, j as f32 / n as f32);
            g.p.extend([u * 3.3 - 1.7, (u * v).sin() * 1e-7, v * 1e9 - 0.1]);
            let len = (1.0f32 + u * u).sqrt();
            g.n.extend([u / len, 0.0, -1.0 / len]);
            g.uv.extend([u, 1.0 - v]);
        }
    }
    for j in 0..n {
        for i in 0..n {
            let a = (j * (n + 1) + i) as i32;
            let b = a + 1;
            let c = a + (n + 1) as i32;
            g.indices.extend([a, b, c + 1, a, c + 1, c]);
            g.face_indices.extend([(j * n + i) as i32, -((j * n + i) as i32)]);
        }
    }
    g
}

fn join(v: &[impl ToString]) -> String {
    v.iter().map(|x| x.to_string()).collect::<Vec<_>>().join(" ")
}

fn to_ply_run(text: &str, dir: &Path, upgrade: bool) -> (String, Reporter) {
    let mode = FormatMode { to_ply: true, upgrade, pbrt_layout: false };
    let mut target = FormattingTarget::new(mode, Vec::new(), Reporter::silent());
    target.set_ply_output(dir, "mesh");
    let parsed = parse_string(&mut target, text);
    let (r, rep) = pbrt::scene::writer::finish_to_string(target, parsed);
    (r.unwrap_or_else(|e| panic!("toply failed: {}", e)), rep)
}

#[test]
fn toply_writes_large_meshes_with_their_data() {
    let dir = temp_dir("toply");
    let g = grid(10); // 121 vertices, 200 triangles, 600 indices
    let big = format!(
        "Shape \"trianglemesh\" \"float alpha\" 0.5 \"point3 P\" [ {} ] \"normal N\" [ {} ] \"point2 uv\" [ {} ] \
         \"integer indices\" [ {} ] \"integer faceIndices\" [ {} ]\n",
        join(&g.p),
        join(&g.n),
        join(&g.uv),
        join(&g.indices),
        join(&g.face_indices)
    );
    // A mesh with 498 indices stays inline; one with exactly 500 does not.
    let small_idx: Vec<i32> = (0..498).map(|i| i % 3).collect();
    let small = format!(
        "Shape \"trianglemesh\" \"point3 P\" [ 0 0 0 1 0 0 0 1 0 ] \"integer indices\" [ {} ]\n",
        join(&small_idx)
    );
    let edge_idx: Vec<i32> = (0..501).map(|i| i % 3).collect();
    let edge = format!(
        "Shape \"trianglemesh\" \"point3 P\" [ 0 0 0 1 0 0 0 1 0 ] \"vector3 S\" [ 1 0 0 1 0 0 1 0 0 ] \"integer indices\" [ {} ]\n",
        join(&edge_idx[..500])
    );
    let text = format!("WorldBegin\n{}{}AttributeBegin\n{}AttributeEnd\nShape \"sphere\"\n", big, small, edge);
    let (out, rep) = to_ply_run(&text, &dir, false);

    assert!(
        out.starts_with("\n\nWorldBegin\n\nShape \"plymesh\" \"string filename\" \"mesh_00001.ply\"\n    \"float alpha\" [ 0.5 ]\nShape \"trianglemesh\"\n"),
        "{}",
        out
    );
    assert!(out.contains("\nAttributeBegin\n    Shape \"plymesh\" \"string filename\" \"mesh_00002.ply\"\nAttributeEnd\nShape \"sphere\"\n"), "{}", out);
    // 500 entries is 166 whole triangles: pbrt-v4's error, then the rest.
    let errs: Vec<String> = rep.errors().map(|d| d.message.clone()).collect();
    assert_eq!(errs, ["Number of vertex indices 500 not a multiple of 3. Discarding 2 excess."]);
    assert_eq!(warnings(&rep), ["mesh_00002.ply: PLY mesh will be missing tangent vectors \"S\"."]);

    let ply = read_ply(&dir.join("mesh_00001.ply"));
    assert_eq!(ply.vertex_props, ["x", "y", "z", "nx", "ny", "nz", "u", "v"]);
    assert_eq!(ply.face_props, ["vertex_indices", "face_indices"]);
    assert_eq!(ply.vertices.len(), 121);
    for (i, v) in ply.vertices.iter().enumerate() {
        assert_eq!(bits(&v[0..3]), bits(&g.p[3 * i..3 * i + 3]));
        assert_eq!(bits(&v[3..6]), bits(&g.n[3 * i..3 * i + 3]));
        assert_eq!(bits(&v[6..8]), bits(&g.uv[2 * i..2 * i + 2]));
    }
    assert_eq!(ply.faces.len(), 200);
    for (t, (idx, fi)) in ply.faces.iter().enumerate() {
        assert_eq!(idx.as_slice(), &g.indices[3 * t..3 * t + 3]);
        assert_eq!(*fi, Some(g.face_indices[t]));
    }

    let ply2 = read_ply(&dir.join("mesh_00002.ply"));
    assert_eq!(ply2.vertex_props, ["x", "y", "z"]);
    assert_eq!(ply2.face_props, ["vertex_indices"]);
    assert_eq!(ply2.faces.len(), 166);

    // The output reads back as the same directives, and settles under --format.
    assert_eq!(record(&fmt(&out)), record(&out));
    assert_eq!(fmt(&fmt(&out)), fmt(&out));
}

#[test]
fn toply_with_upgrade_keeps_v3_uvs_in_the_ply() {
    let dir = temp_dir("toply-upgrade");
    let g = grid(10);
    let text = format!(
        "Shape \"trianglemesh\" \"point P\" [ {} ] \"float uv\" [ {} ] \"integer indices\" [ {} ] \"color Kd\" [ 1 0 0 ]\n",
        join(&g.p),
        join(&g.uv),
        join(&g.indices)
    );
    let (out, _) = to_ply_run(&text, &dir, true);
    assert_eq!(out, "Shape \"plymesh\" \"string filename\" \"mesh_00001.ply\"\n    \"rgb reflectance\" [ 1 0 0 ]\n");
    let ply = read_ply(&dir.join("mesh_00001.ply"));
    assert_eq!(ply.vertex_props, ["x", "y", "z", "u", "v"]);
    for (i, v) in ply.vertices.iter().enumerate() {
        assert_eq!(bits(&v[3..5]), bits(&g.uv[2 * i..2 * i + 2]));
    }
}

#[test]
fn toply_leaves_a_broken_mesh_inline() {
    let dir = temp_dir("toply-broken");
    let idx: Vec<i32> = (0..600).map(|i| if i == 599 { 7 } else { i % 3 }).collect();
    let text =
        format!("Shape \"trianglemesh\" \"point3 P\" [ 0 0 0 1 0 0 0 1 0 ] \"integer indices\" [ {} ]\n", join(&idx));
    let (out, rep) = to_ply_run(&text, &dir, false);
    assert!(out.starts_with("Shape \"trianglemesh\"\n    \"point3 P\" [ 0 0 0 1 0 0 0 1 0 ]\n"));
    assert!(rep.errors().any(|d| d.severity == Severity::Error
        && d.message
            == "trianglemesh has out of-bounds vertex index 7 (3 \"P\" values were given. Discarding this mesh."));
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0);
}
