//! End-to-end tests of the `pbrt` binary: its command line (spec §1.0,
//! §1.1; pbrt-v4 `cmd/pbrt.cpp`, `util/args.h`), the plain run that renders
//! and writes its image, `--format` on files and stdin, and the error corpus in
//! `tests/data/scenes/errors/`, whose expected messages and locations were
//! taken from pbrt-v4's source (see each file's header), not from our output.

mod common;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

/// A fresh scratch folder (removed when the guard is dropped), the output image
/// path in it, and the flags that render only a 2x2 corner into that image (so
/// that a plain run in the corpus folder writes nothing there).
fn tiny_render_args(tag: &str) -> (common::TestDir, PathBuf, Vec<String>) {
    let dir = common::temp_dir(&format!("cli-{tag}"));
    let out = dir.join("out.exr");
    let args =
        vec!["--outfile".to_string(), out.to_string_lossy().into_owned(), "--pixelbounds".into(), "0,2,0,2".into()];
    (dir, out, args)
}

fn pbrt() -> Command {
    Command::new(env!("CARGO_BIN_EXE_pbrt"))
}

fn scenes_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/scenes")
}

fn run_in(dir: &Path, args: &[&str], stdin: Option<&[u8]>) -> Output {
    let mut cmd = pbrt();
    cmd.args(args).current_dir(dir).stdout(Stdio::piped()).stderr(Stdio::piped());
    cmd.stdin(if stdin.is_some() { Stdio::piped() } else { Stdio::null() });
    let mut child = cmd.spawn().expect("spawn pbrt");
    if let Some(input) = stdin {
        let mut pipe = child.stdin.take().expect("stdin");
        pipe.write_all(input).expect("write stdin");
    }
    child.wait_with_output().expect("wait for pbrt")
}

fn run(args: &[&str]) -> Output {
    run_in(&scenes_dir().join("valid"), args, None)
}

/// Removes ANSI colour sequences (pbrt-v4 always colours "Error"/"Warning").
fn strip_ansi(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut chars = s.chars().peekable();
    while let Some(c) = chars.next() {
        if c == '\x1b' && chars.peek() == Some(&'[') {
            chars.next();
            for d in chars.by_ref() {
                if d.is_ascii_alphabetic() {
                    break;
                }
            }
        } else {
            out.push(c);
        }
    }
    out
}

fn stderr(o: &Output) -> String {
    strip_ansi(&String::from_utf8_lossy(&o.stderr))
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn code(o: &Output) -> i32 {
    // A signal (a crash) has no code; make it fail every comparison.
    o.status.code().unwrap_or(-1000)
}

const USAGE_START: &str = "usage: pbrt [<options>] <filename.pbrt...>";

#[test]
fn help_prints_usage_and_exits_0() {
    for flag in ["--help", "-help", "-h"] {
        let o = run(&[flag]);
        assert_eq!(code(&o), 0, "{}", flag);
        let e = stderr(&o);
        assert!(e.starts_with(USAGE_START), "{}: {}", flag, e);
        assert!(
            e.contains("Rendering options:") && e.contains("Logging options:") && e.contains("Reformatting options:")
        );
        assert!(stdout(&o).is_empty(), "usage goes to stderr, as in pbrt-v4");
    }
}

#[test]
fn unknown_argument_is_reported_with_usage_and_exit_1() {
    let o = run(&["--bogus", "minimal.pbrt"]);
    assert_eq!(code(&o), 1);
    let e = stderr(&o);
    let expected_head = format!("pbrt: argument \"--bogus\" unknown\n\n{}\n", USAGE_START);
    assert!(e.starts_with(&expected_head), "{:?}", e);
    assert!(stdout(&o).is_empty(), "no banner before argument errors");
    // pbrt-v4 compares --help exactly, so these are unknown.
    for s in ["--HELP", "--h", "--"] {
        let o = run(&[s]);
        assert_eq!(code(&o), 1, "{}", s);
        assert!(stderr(&o).starts_with(&format!("pbrt: argument \"{}\" unknown", s)));
    }
}

/// Every flag's argument errors, as pbrt-v4's usage(msg) prints them.
#[test]
fn flag_value_errors() {
    let cases: &[(&[&str], &str)] = &[
        (&["--spp"], "missing value after --spp argument"),
        (&["-nThreads"], "missing value after --nThreads argument"),
        (&["--spp", "many"], "invalid value \"many\" for --spp argument"),
        (&["--spp=4x"], "invalid value \"4x\" for --spp argument"),
        (&["--seed", "1.5"], "invalid value \"1.5\" for --seed argument"),
        (&["--nthreads", "-1"], "invalid value \"-1\" for --nthreads argument"),
        (&["--n_threads=x"], "invalid value \"x\" for --nthreads argument"),
        (&["--displacement-edge-scale", "big"], "invalid value \"big\" for --displacement-edge-scale argument"),
        (&["--quick=tru3"], "invalid value \"tru3\" for --quick argument"),
        (&["--outfile="], "invalid value \"\" for --outfile argument"),
        (&["--log-level"], "missing value after --log-level argument"),
        (&["--cropwindow", "0,1,0"], "Didn't find four values after --cropwindow"),
        (&["--cropwindow", "0,1,a,1"], "Didn't find four values after --cropwindow"),
        (&["--pixel", "1,2,3"], "Didn't find two values after --pixel"),
        (&["--pixelbounds", "0,1.5,0,1"], "Didn't find four integer values after --pixelbounds"),
        (&["--pixelmaterial", "7"], "Didn't find two values after --pixelmaterial"),
    ];
    for (args, msg) in cases {
        let o = run(args);
        assert_eq!(code(&o), 1, "{:?}", args);
        let e = stderr(&o);
        let head = format!("pbrt: {}\n\n{}", msg, USAGE_START);
        assert!(e.starts_with(&head), "{:?}: got {:?}", args, e.lines().next());
    }
}

#[test]
fn gpu_flags_say_this_build_has_no_gpu() {
    for args in [&["--gpu"][..], &["--gpu-device", "0"], &["-GPU=true"]] {
        let o = run(args);
        assert_eq!(code(&o), 1, "{:?}", args);
        let first = stderr(&o).lines().next().unwrap_or_default().to_string();
        assert!(first.starts_with("pbrt: ") && first.contains("no GPU renderer"), "{:?}: {}", args, first);
    }
}

/// The checks pbrt-v4 makes after its banner: fatal `Error: ...`, exit 1.
#[test]
fn option_consistency_errors() {
    let cases: &[(&[&str], &str)] = &[
        (&["--render-coord-sys", "screen"], "screen: unknown rendering coordinate system."),
        (&["--mse-reference-image", "ref.exr"], "Must provide MSE reference output filename via --mse-reference-out"),
        (&["--mse-reference-out", "mse.txt"], "Must provide MSE reference image via --mse-reference-image"),
        (&["--interactive"], "The --interactive option is only supported with the --gpu and --wavefront integrators."),
        (&["--fullscreen"], "The --fullscreen option is only supported in interactive mode"),
        (&["--interactive", "--wavefront", "--quick"], "The --quick option is not supported in interactive mode"),
        (&["--log-level", "debug"], "Invalid --log-level specified."),
    ];
    for (args, msg) in cases {
        let mut v = args.to_vec();
        v.push("minimal.pbrt");
        let o = run(&v);
        assert_eq!(code(&o), 1, "{:?}", args);
        let e = stderr(&o);
        assert!(e.lines().any(|l| l == format!("Error: {}", msg)), "{:?}: {}", args, e);
        assert!(stdout(&o).starts_with("pbrt-rs version "), "the banner comes first, as in pbrt-v4");
    }
}

/// `=`, one dash, and name normalisation: every spelling is accepted and
/// the scene renders (only the missing MSE reference image stops it).
#[test]
fn argument_spellings() {
    let spellings: &[&[&str]] = &[
        &["--nThreads=4"],
        &["--n_threads", "4"],
        // pbrt-v4 reads the value of this one wrongly (spec §1.0 NOTE).
        &["--n_threads=4"],
        &["-nthreads", "4"],
        &["-spp", "4"],
        &["-SPP=4"],
        &["--Disable_Pixel_Jitter"],
        &["--disablepixeljitter=true"],
        &["--render_coord_sys=world"],
        &["-rendercoordsys", "camera"],
        &["--seed", "-3"],
        &["--seed=-3"],
        &["--cropwindow=0,1,0,1"],
        &["--pixelbounds", "0,4,0,4"],
        &["--pixel=1,1"],
        &["--quick", "--stats", "--pixelstats", "--write-partial-images", "--force-diffuse"],
        &["--outfile", "x.exr", "--debugstart", "1,2,3", "--display-server", "localhost:14158"],
        &["--mse-reference-image", "ref.exr", "--mse-reference-out", "mse.txt"],
        &["--wavefront", "--interactive", "--fullscreen"],
        &["--log-level=fatal", "--log-utilization"],
        &["--displacement-edge-scale", "0.5", "--disable-texture-filtering"],
        &["--disable-wavelength-jitter", "--disable-image-textures"],
    ];
    for args in spellings {
        let (_dir, out, extra) = tiny_render_args("spellings");
        let mut v = args.to_vec();
        v.extend(extra.iter().map(String::as_str));
        v.push("minimal.pbrt");
        let o = run(&v);
        if args.contains(&"ref.exr") {
            assert_eq!(code(&o), 1, "{:?}: {}", args, stderr(&o));
            assert!(stderr(&o).contains("ref.exr"), "{}", stderr(&o));
            continue;
        }
        assert_eq!(code(&o), 0, "{:?}: {}", args, stderr(&o));
        assert!(out.exists(), "{:?}: no image written", args);
    }
}

#[test]
fn plain_run_renders_and_writes_the_image() {
    let (_dir, out, extra) = tiny_render_args("plain");
    let mut v: Vec<&str> = extra.iter().map(String::as_str).collect();
    v.push("instances.pbrt");
    let o = run(&v);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    assert!(stdout(&o).starts_with("pbrt-rs version "), "banner: {}", stdout(&o));
    assert!(!stderr(&o).contains("Error"), "{}", stderr(&o));
    let img = pbrt::image::io::read(&out).expect("the image is written").image;
    assert_eq!(img.resolution(), [2, 2]);

    let (_dir, out, extra) = tiny_render_args("quiet");
    let mut v: Vec<&str> = vec!["--quiet"];
    v.extend(extra.iter().map(String::as_str));
    v.push("instances.pbrt");
    let q = run(&v);
    assert_eq!(code(&q), 0);
    assert!(!stdout(&q).contains("pbrt-rs version"), "--quiet drops the banner");
    assert!(out.exists());
}

#[test]
fn plain_run_reads_stdin() {
    let text = b"WorldBegin\nShape \"sphere\"\n";
    for args in [&[][..], &["-"]] {
        let (_dir, out, extra) = tiny_render_args("stdin");
        let mut v: Vec<&str> = extra.iter().map(String::as_str).collect();
        v.extend_from_slice(args);
        let o = run_in(&scenes_dir(), &v, Some(text));
        assert_eq!(code(&o), 0, "{:?}: {}", args, stderr(&o));
        assert!(out.exists());
    }
}

#[test]
fn missing_scene_file() {
    let o = run(&["no-such-scene.pbrt"]);
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).lines().any(|l| l == "Error: no-such-scene.pbrt: No such file or directory"), "{}", stderr(&o));
}

fn valid_scenes() -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(scenes_dir().join("valid"))
        .expect("valid scenes")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".pbrt"))
        .collect();
    v.sort();
    assert!(v.len() >= 10, "the valid corpus is missing: {:?}", v);
    v
}

#[test]
fn format_on_a_file_and_on_stdin() {
    let dir = scenes_dir().join("valid");
    let from_file = run(&["--format", "transforms.pbrt"]);
    assert_eq!(code(&from_file), 0, "{}", stderr(&from_file));
    let out = stdout(&from_file);
    assert!(!out.contains("pbrt-rs version"), "no banner with --format");
    assert!(out.contains("WorldBegin") && out.contains("CoordSysTransform \"camera\""), "{}", out);

    let text = std::fs::read(dir.join("transforms.pbrt")).unwrap();
    for args in [&["--format", "-"][..], &["--format"]] {
        let o = run_in(&dir, args, Some(&text));
        assert_eq!(code(&o), 0, "{:?}: {}", args, stderr(&o));
        assert_eq!(stdout(&o), out, "{:?}: stdin and file give the same text", args);
    }
}

/// Scenes of the valid corpus that parse and build but stop when their
/// render objects are created, as they would in pbrt-v4 (or for want of a
/// later issue), with the error expected.
const STOPS_AT_CREATION: &[(&str, &str)] = &[
    // Syntax tests: "float sigma" (pbrt-v3's diffuse) and the "string note"
    // parameters are unused parameters, an error in pbrt-v4 too.
    ("syntax.pbrt", "syntax.pbrt:20:54: \"sigma\": unused parameter."),
    // Option "msereferenceimage" names a file that does not exist.
    ("options_block.pbrt", "ref.exr"),
    // Layered materials and participating media come with later issues.
    ("textures_materials.pbrt", "coateddiffuse: material type not yet supported"),
    ("media_lights.pbrt", "not supported by this build of pbrt-rs yet"),
];

/// Every valid scene: a plain run renders it without errors (or stops with
/// the error [`STOPS_AT_CREATION`] expects); `--format` succeeds, is a fixed
/// point, and its output renders the same way. (That the formatted text
/// builds to an equal scene description is `tests/scene_corpus.rs`'s.)
#[test]
fn valid_corpus() {
    let dir = scenes_dir().join("valid");
    let mut failures = Vec::new();
    for name in valid_scenes() {
        let (_dir, _, extra) = tiny_render_args("valid");
        let mut v: Vec<&str> = vec!["--quiet"];
        v.extend(extra.iter().map(String::as_str));
        let mut plain = v.clone();
        plain.push(&name);
        let o = run(&plain);
        let e = stderr(&o);
        let ok = match STOPS_AT_CREATION.iter().find(|(n, _)| *n == name) {
            Some((_, msg)) => code(&o) == 1 && e.contains(msg),
            None => code(&o) == 0 && !e.contains("Error"),
        };
        if !ok {
            failures.push(format!("{}: plain run: status {} stderr {}", name, code(&o), e));
            continue;
        }
        let f1 = run(&["--format", &name]);
        if code(&f1) != 0 {
            failures.push(format!("{}: --format: status {} stderr {}", name, code(&f1), stderr(&f1)));
            continue;
        }
        let f2 = run_in(&dir, &["--format"], Some(&f1.stdout));
        if code(&f2) != 0 || f2.stdout != f1.stdout {
            failures.push(format!("{}: --format is not a fixed point", name));
        }
        let r = run_in(&dir, &v, Some(&f1.stdout));
        if code(&r) != code(&o) {
            failures.push(format!("{}: formatted text renders differently: {}", name, stderr(&r)));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

/// One `# expect:` line of an error scene.
#[derive(Debug)]
struct Expected {
    severity: String,
    /// (file suffix, line, column); the file is the scene itself unless
    /// the line names another.
    loc: Option<(String, u32, u32)>,
    message: String,
}

/// (severity, (file, line, column) if located, message).
type Printed = (String, Option<(String, u32, u32)>, String);

/// Splits `Error: [file:]line:col: message` or `Error: message`.
fn split_diagnostic(line: &str) -> Option<Printed> {
    let (sev, rest) = line.split_once(": ")?;
    if sev != "Error" && sev != "Warning" {
        return None;
    }
    // A location is "<file>:<line>:<col>" before the first ": " (the file
    // may be absent in an expectation, meaning the scene itself).
    if let Some((head, message)) = rest.split_once(": ") {
        let parts: Vec<&str> = head.rsplitn(3, ':').collect();
        if parts.len() >= 2 {
            if let (Ok(col), Ok(ln)) = (parts[0].parse::<u32>(), parts[1].parse::<u32>()) {
                let file = parts.get(2).map(|f| f.to_string()).unwrap_or_default();
                return Some((sev.into(), Some((file, ln, col)), message.to_string()));
            }
        }
    }
    Some((sev.into(), None, rest.to_string()))
}

fn parse_expectations(text: &str, scene: &str) -> (Vec<Expected>, i32) {
    let mut expects = Vec::new();
    let mut status = 1;
    for line in text.lines() {
        if let Some(e) = line.strip_prefix("# expect: ") {
            let e = e.replace("{file}", scene);
            let (severity, loc, message) =
                split_diagnostic(&e).unwrap_or_else(|| panic!("{}: bad expectation {}", scene, e));
            let loc = loc.map(|(f, l, c)| (if f.is_empty() { scene.to_string() } else { f }, l, c));
            expects.push(Expected { severity, loc, message });
        } else if let Some(s) = line.strip_prefix("# expect-status: ") {
            status = s.trim().parse().expect("expect-status");
        }
    }
    (expects, status)
}

/// The same file, allowing for how each implementation spells the path of
/// an included or imported file (pbrt-v4 makes resolved names absolute).
fn same_file(printed: &str, expected: &str) -> bool {
    let p = printed.strip_prefix("./").unwrap_or(printed);
    p == expected || Path::new(p).ends_with(expected)
}

#[test]
fn error_corpus_messages_and_locations() {
    let dir = scenes_dir().join("errors");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .expect("errors dir")
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".pbrt"))
        .collect();
    names.sort();
    assert!(names.len() >= 40, "the error corpus is missing");
    let mut failures = Vec::new();
    for name in &names {
        let text = std::fs::read_to_string(dir.join(name)).unwrap();
        assert!(text.starts_with("# Written for pbrt-rs's tests"), "{}: provenance header", name);
        let (expects, status) = parse_expectations(&text, name);
        assert!(!expects.is_empty(), "{}: no expectation", name);
        // Not --quiet: it hides the deferred errors (pbrt-v4 prints them
        // with Error(), which --quiet silences).
        let (_dir, _, extra) = tiny_render_args("errors");
        let mut v: Vec<&str> = extra.iter().map(String::as_str).collect();
        v.push(name);
        let o = run_in(&dir, &v, None);
        let err = stderr(&o);
        if code(&o) != status {
            failures.push(format!("{}: exit status {} (want {}); stderr:\n{}", name, code(&o), status, err));
            continue;
        }
        let printed: Vec<_> = err.lines().filter_map(split_diagnostic).collect();
        for e in &expects {
            let found = printed.iter().any(|(sev, loc, msg)| {
                sev == &e.severity
                    && msg == &e.message
                    && match (&e.loc, loc) {
                        (None, None) => true,
                        (Some((ef, el, ec)), Some((pf, pl, pc))) => same_file(pf, ef) && el == pl && ec == pc,
                        _ => false,
                    }
            });
            if !found {
                failures.push(format!("{}: missing {:?}; stderr:\n{}", name, e, err));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} error scenes differ:\n{}",
        failures.len(),
        names.len(),
        failures.join("\n\n")
    );
}

#[test]
fn utf16_byte_order_mark() {
    let dir = common::temp_dir("cli-bom");
    for (i, bom) in [[0xffu8, 0xfe], [0xfe, 0xff]].iter().enumerate() {
        let name = format!("bom{}.pbrt", i);
        let mut bytes = bom.to_vec();
        for c in "WorldBegin\n".encode_utf16() {
            bytes.extend_from_slice(&c.to_le_bytes());
        }
        std::fs::write(dir.join(&name), &bytes).unwrap();
        let o = run_in(&dir, &[&name], None);
        assert_eq!(code(&o), 1);
        let want = format!(
            "Error: {}:1:0: File is encoded with UTF-16, which is not currently supported by pbrt \
             (https://github.com/mmp/pbrt-v4/issues/136).",
            name
        );
        assert!(stderr(&o).lines().any(|l| l == want), "{}", stderr(&o));
    }
}

#[test]
fn format_stops_on_a_fatal_error() {
    let dir = scenes_dir().join("errors");
    let o = run_in(&dir, &["--format", "syn_unknown_directive.pbrt"], None);
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains("Unknown directive: Sphere"));
}

#[test]
fn split_diagnostic_reads_locations() {
    assert_eq!(
        split_diagnostic("Error: a.pbrt:3:14: x: y"),
        Some(("Error".into(), Some(("a.pbrt".into(), 3, 14)), "x: y".into()))
    );
    assert_eq!(
        split_diagnostic("Error: 3:14: msg"),
        Some(("Error".into(), Some((String::new(), 3, 14)), "msg".into()))
    );
    assert_eq!(
        split_diagnostic("Error: premature end of file"),
        Some(("Error".into(), None, "premature end of file".into()))
    );
    assert_eq!(
        split_diagnostic("Error: m: multiply defined"),
        Some(("Error".into(), None, "m: multiply defined".into()))
    );
    assert_eq!(split_diagnostic("pbrt: x"), None);
}

/// `--quiet` silences warnings and non-fatal errors (pbrt-v4's
/// SuppressErrorMessages) but never the fatal one (ErrorExit).
#[test]
fn quiet_keeps_only_fatal_errors() {
    let dir = scenes_dir().join("errors");
    let o = run_in(&dir, &["--quiet", "gs_medium_redefined.pbrt"], None);
    assert_eq!(code(&o), 1);
    let lines: Vec<String> = stderr(&o).lines().map(str::to_string).collect();
    assert_eq!(lines, ["Error: Fatal errors during scene construction"]);

    let (_dir, out, extra) = tiny_render_args("quiet-errors");
    let mut v: Vec<&str> = vec!["--quiet"];
    v.extend(extra.iter().map(String::as_str));
    v.push("gs_color_space_unknown.pbrt");
    let o = run_in(&dir, &v, None);
    assert_eq!(code(&o), 0);
    assert!(!stderr(&o).contains("Error"), "{}", stderr(&o));
    assert!(out.exists(), "the scene still renders");

    let o = run_in(&dir, &["--quiet", "syn_unknown_directive.pbrt"], None);
    assert_eq!(code(&o), 1);
    assert!(stderr(&o).contains("Unknown directive: Sphere"));
}

/// `--toply` end to end: the big mesh goes to `mesh_00001.ply` in the
/// current directory (or `$PLY_PREFIX_00001.ply`), the small one stays, and
/// the output is a scene that builds.
#[test]
fn toply_writes_ply_files_in_the_current_directory() {
    let dir = common::temp_dir("cli-toply");
    let scene = scenes_dir().join("valid/large_mesh.pbrt");
    let scene = scene.to_string_lossy().into_owned();
    let o = run_in(&dir, &["--toply", &scene], None);
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("\"plymesh\"") && out.contains("mesh_00001.ply"), "{}", out);
    assert_eq!(out.matches("\"trianglemesh\"").count(), 1, "the 3-index mesh stays inline");
    let ply = std::fs::read(dir.join("mesh_00001.ply")).expect("PLY written");
    assert!(ply.starts_with(b"ply\n"));

    let (_image_dir, image, extra) = tiny_render_args("toply");
    let mut v: Vec<&str> = vec!["--quiet"];
    v.extend(extra.iter().map(String::as_str));
    let built = run_in(&dir, &v, Some(out.as_bytes()));
    assert_eq!(code(&built), 0, "{}", stderr(&built));
    assert!(image.exists(), "the rewritten scene renders");

    let mut cmd = pbrt();
    let o = cmd
        .args(["--toply", &scene])
        .current_dir(&dir)
        .env("PLY_PREFIX", "geom")
        .stdin(Stdio::null())
        .output()
        .unwrap();
    assert_eq!(code(&o), 0);
    assert!(dir.join("geom_00001.ply").exists());
}

/// `--upgrade` end to end on a pbrt-v3 fragment (spec §2.9): `matte`
/// becomes `diffuse`, `color Kd` becomes `rgb reflectance`, WorldEnd goes.
#[test]
fn upgrade_reads_pbrt_v3() {
    let v3 = b"Film \"image\" \"string filename\" \"a.exr\"\nWorldBegin\nMaterial \"matte\" \"color Kd\" [ 0.5 0.5 0.5 ]\nShape \"sphere\"\nWorldEnd\n";
    let o = run_in(&scenes_dir(), &["--upgrade"], Some(v3));
    assert_eq!(code(&o), 0, "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("Film \"rgb\""), "{}", out);
    assert!(out.contains("Material \"diffuse\"") && out.contains("\"rgb reflectance\""), "{}", out);
    assert!(!out.contains("WorldEnd") && !out.contains("pbrt-rs version"), "{}", out);
    // The v3 text itself does not build (the v3 type "color" is unknown).
    let plain = run_in(&scenes_dir(), &[], Some(v3));
    assert_eq!(code(&plain), 1);
}
