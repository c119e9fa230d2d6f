//! Robustness: damaged and hostile scene text never panics, never hangs,
//! and every error names a location when the error is about a place in the
//! text (issue 2 §4; spec §2.2).
//!
//! A seeded, deterministic generator (a PCG32 in this file, no crates)
//! mutates the valid scenes in `tests/data/scenes/valid/`: bit flips, byte
//! deletions, insertions of tokens/bytes/brackets/quotes, duplicated and
//! swapped regions, truncation at every N-th byte; plus hand-made hostile
//! inputs: 10^5-deep AttributeBegin nesting, huge numbers, megabyte
//! strings, NUL bytes, invalid UTF-8, UTF-16 byte-order marks. Each input
//! goes through the library twice: parser → `BasicSceneBuilder` (and its
//! `SceneDescription`), and parser → `FormattingTarget` (plain, `--toply`
//! and `--upgrade` modes). A few cases run the `pbrt` binary to check that
//! garbage ends in exit status 1 with an `Error:` line, not a signal.
//!
//! A failing input is written to `target/robustness-failures/` so it can be
//! replayed with `pbrt <file>`.

mod common;

use std::panic::{self, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::time::{Duration, Instant};

use pbrt::scene::builder::BasicSceneBuilder;
use pbrt::scene::options::PbrtOptions;
use pbrt::scene::parser::parse_tokenizer;
use pbrt::scene::tokenizer::Tokenizer;
use pbrt::scene::writer::{FormatMode, FormattingTarget};
use pbrt::scene::{ParserTarget, SceneError};
use pbrt::util::error::Reporter;

/// PCG32 (O'Neill 2014, "PCG: A Family of Simple Fast Space-Efficient
/// Statistically Good Algorithms for Random Number Generation"), XSH RR.
struct Pcg32 {
    state: u64,
    inc: u64,
}

impl Pcg32 {
    fn new(seed: u64, stream: u64) -> Pcg32 {
        let mut r = Pcg32 { state: 0, inc: (stream << 1) | 1 };
        r.next_u32();
        r.state = r.state.wrapping_add(seed);
        r.next_u32();
        r
    }
    fn next_u32(&mut self) -> u32 {
        let old = self.state;
        self.state = old.wrapping_mul(6364136223846793005).wrapping_add(self.inc);
        let xorshifted = (((old >> 18) ^ old) >> 27) as u32;
        let rot = (old >> 59) as u32;
        xorshifted.rotate_right(rot)
    }
    /// Uniform in [0, n) for n > 0 (n = 0 gives 0).
    fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            ((self.next_u32() as u64 * n as u64) >> 32) as usize
        }
    }
    fn pick<'a, T>(&mut self, v: &'a [T]) -> &'a T {
        &v[self.below(v.len())]
    }
}

fn valid_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/scenes/valid")
}

fn corpus() -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(valid_dir())
        .expect("valid corpus")
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "pbrt"))
        .map(|p| (p.file_name().unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap()))
        .collect();
    v.sort();
    assert!(v.len() >= 10, "valid corpus missing");
    v
}

/// Tokens worth inserting: directives, brackets, quotes, numbers, odd bytes.
const TOKENS: &[&str] = &[
    "[",
    "]",
    "\"",
    "\"\"",
    "#",
    "\n",
    " ",
    "\\",
    "\"\\",
    "AttributeBegin",
    "AttributeEnd",
    "ObjectBegin \"o\"",
    "ObjectEnd",
    "ObjectInstance \"o\"",
    "WorldBegin",
    "WorldEnd",
    "Include \"nope.pbrt\"",
    "Import \"nope.pbrt\"",
    "Shape \"sphere\"",
    "\"float radius\"",
    "\"integer indices\"",
    "\"bool b\"",
    "\"rgb L\"",
    "\"spectrum s\"",
    "\"texture t\"",
    "\"point3 P\"",
    "true",
    "false",
    "0",
    "-1",
    "1e38",
    "1e39",
    "-1e-45",
    "2147483648",
    "-2147483649",
    "0x1p3",
    "nan",
    "inf",
    ".",
    "-",
    "+",
    "e",
    "NamedMaterial \"m\"",
    "MakeNamedMaterial \"m\"",
    "Texture \"t\" \"float\" \"constant\"",
    "Option \"seed\"",
    "Option \"rendercoordsys\" \"x\"",
    "Camera \"perspective\"",
    "ActiveTransform",
    "ActiveTransform EndTime",
    "Translate 1 2",
    "ConcatTransform [",
    "Transform [ 1 ]",
    "LookAt 0 0 0",
    "Rotate 90",
    "MediumInterface \"a\"",
    "CoordSysTransform \"camera\"",
    "\u{0}",
    "\u{fffd}",
    "\u{1F600}",
];

/// One random mutation of `base`.
fn mutate(rng: &mut Pcg32, base: &[u8]) -> (Vec<u8>, &'static str) {
    let mut v = base.to_vec();
    let n = v.len().max(1);
    let kind = rng.below(8);
    let name = match kind {
        0 => {
            for _ in 0..1 + rng.below(8) {
                if !v.is_empty() {
                    let i = rng.below(v.len());
                    v[i] ^= 1 << rng.below(8);
                }
            }
            "bit flips"
        }
        1 => {
            let i = rng.below(n);
            let len = 1 + rng.below(64.min(n));
            let end = (i + len).min(v.len());
            if i < end {
                v.drain(i..end);
            }
            "deletion"
        }
        2 => {
            for _ in 0..1 + rng.below(4) {
                let i = rng.below(v.len() + 1);
                let t = rng.pick(TOKENS).as_bytes();
                let mut ins = Vec::with_capacity(t.len() + 2);
                ins.push(b' ');
                ins.extend_from_slice(t);
                ins.push(b' ');
                v.splice(i..i, ins);
            }
            "token insertion"
        }
        3 => {
            for _ in 0..1 + rng.below(8) {
                let i = rng.below(v.len() + 1);
                let b = *rng.pick(&[b'[', b']', b'"', b'\\', b'#', b'\n', 0u8, 0xff, 0xc3, 0x80, b'-', b'.']);
                v.insert(i, b);
            }
            "byte insertion"
        }
        4 => {
            let i = rng.below(n);
            let len = 1 + rng.below(256.min(n));
            let end = (i + len).min(v.len());
            let region = v.get(i..end).unwrap_or_default().to_vec();
            let at = rng.below(v.len() + 1);
            for _ in 0..1 + rng.below(3) {
                v.splice(at..at, region.iter().copied());
            }
            "duplicated region"
        }
        5 => {
            // Swap two regions of equal length.
            let len = 1 + rng.below(32.min(n));
            if v.len() > 2 * len {
                let a = rng.below(v.len() - 2 * len);
                let b = a + len + rng.below(v.len() - a - 2 * len + 1);
                for k in 0..len {
                    v.swap(a + k, b + k);
                }
            }
            "swapped regions"
        }
        6 => {
            for _ in 0..1 + rng.below(16) {
                if !v.is_empty() {
                    let i = rng.below(v.len());
                    v[i] = rng.next_u32() as u8;
                }
            }
            "random bytes"
        }
        _ => {
            // Keep a random prefix, then splice on random tokens.
            let cut = rng.below(v.len() + 1);
            v.truncate(cut);
            for _ in 0..rng.below(4) {
                v.push(b' ');
                v.extend_from_slice(rng.pick(TOKENS).as_bytes());
            }
            "truncation plus tokens"
        }
    };
    (v, name)
}

/// Which library path a case goes through.
#[derive(Clone, Copy, Debug)]
enum Target {
    Builder,
    Format,
    ToPly,
    Upgrade,
}

fn format_mode(t: Target) -> FormatMode {
    FormatMode { to_ply: matches!(t, Target::ToPly), upgrade: matches!(t, Target::Upgrade), ..FormatMode::default() }
}

/// pbrt-v4's messages that have no location because they are about no
/// place in the text (end of input, whole files, totals, options).
fn may_lack_location(message: &str) -> bool {
    const WHOLE: &[&str] = &[
        "premature end of file",
        "End of files before \"WorldBegin\".",
        "Missing end to AttributeBegin",
        "Fatal errors during scene construction",
        "Fatal errors during scene updating.",
    ];
    WHOLE.contains(&message)
        || message.ends_with(" missing textures")
        || message.ends_with(": unknown rendering coordinate system.")
        || message.contains(": multiply defined ")
        // Include/Import of a file that cannot be read: "<file>: <os error>".
        || message.contains("nope.pbrt")
        || message.contains("Include or Import cycle")
}

/// Runs one input through `target`; `Err` describes a property violation.
fn check_one(bytes: &[u8], target: Target, ply_dir: &Path) -> Result<(), String> {
    let text_lines = bytes.split(|&b| b == b'\n').count() as u32;
    let result = panic::catch_unwind(AssertUnwindSafe(|| -> Result<(), SceneError> {
        let tokenizer = Tokenizer::from_bytes(bytes.to_vec(), "<mutant>");
        let search = valid_dir();
        match target {
            Target::Builder => {
                let mut b = BasicSceneBuilder::new(PbrtOptions::default(), Reporter::silent());
                b.set_search_directory(Some(&search));
                parse_tokenizer(&mut b, tokenizer, Some(&search))?;
                b.end_of_files()?;
                let (description, _) = b.finish()?;
                let _ = description.summary();
                Ok(())
            }
            Target::Format | Target::ToPly | Target::Upgrade => {
                let mode = format_mode(target);
                let mut f = FormattingTarget::new(mode, std::io::sink(), Reporter::silent());
                f.set_ply_output(ply_dir, "mesh");
                parse_tokenizer(&mut f, tokenizer, Some(&search))?;
                f.end_of_files()?;
                f.finish().result
            }
        }
    }));
    match result {
        Err(p) => {
            let msg = p
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            Err(format!("panic: {}", msg))
        }
        Ok(Ok(())) => Ok(()),
        Ok(Err(e)) => {
            match &e.loc {
                Some(loc) if &*loc.file == "<mutant>" && (loc.line == 0 || loc.line > text_lines + 1) => {
                    return Err(format!("location outside the text: {}", e));
                }
                None if !may_lack_location(&e.message) => {
                    return Err(format!("error without a location: {}", e.message));
                }
                _ => {}
            }
            if e.message.is_empty() {
                return Err("empty error message".into());
            }
            Ok(())
        }
    }
}

/// Longest a single case may take (a hang is a failure; debug builds of
/// the tests are slower, so this is generous).
const CASE_LIMIT: Duration = Duration::from_secs(20);

/// Runs every case on a worker thread, watching each for a hang.
/// Returns the failures, each with its case name; saves failing inputs.
fn run_cases(label: &str, cases: Vec<(String, Vec<u8>)>, targets: &'static [Target]) {
    let total = cases.len() * targets.len();
    let (tx, rx) = mpsc::channel::<(usize, String, Option<String>)>();
    let ply_dir = common::temp_dir(&format!("robust-{label}"));
    let worker_ply_dir = ply_dir.to_path_buf();
    let worker_label = label.to_string();
    let worker = std::thread::Builder::new()
        .name(format!("robustness-{}", label))
        // The parser and builder must not recurse per token; leave the
        // default-sized stack (tests' threads have 2 MiB) plus headroom
        // for the harness.
        .stack_size(4 << 20)
        .spawn(move || {
            let mut k = 0;
            for (name, bytes) in &cases {
                for &t in targets {
                    let _ = tx.send((k, format!("{} [{:?}]", name, t), None));
                    let r = check_one(bytes, t, &worker_ply_dir).err();
                    if let Some(why) = r {
                        save_failure(&worker_label, k, bytes);
                        let _ = tx.send((k, format!("{} [{:?}]", name, t), Some(why)));
                    }
                    k += 1;
                }
            }
        })
        .unwrap();

    let prev_hook = panic::take_hook();
    // Panics are caught and reported per case; keep their default printing
    // short by not printing at all (the failure report carries the text).
    panic::set_hook(Box::new(|_| {}));
    let mut failures = Vec::new();
    let mut current = String::from("(start)");
    loop {
        match rx.recv_timeout(CASE_LIMIT) {
            Ok((_, name, None)) => current = name,
            Ok((k, name, Some(why))) => failures.push(format!("case {} {}: {}", k, name, why)),
            Err(mpsc::RecvTimeoutError::Disconnected) => break,
            Err(mpsc::RecvTimeoutError::Timeout) => {
                panic::set_hook(prev_hook);
                panic!("{}: case {} ran longer than {:?} (a hang?)", label, current, CASE_LIMIT);
            }
        }
    }
    let _ = worker.join();
    panic::set_hook(prev_hook);
    assert!(
        failures.is_empty(),
        "{}: {} of {} cases failed (inputs saved under target/robustness-failures/):\n{}",
        label,
        failures.len(),
        total,
        failures.iter().take(30).cloned().collect::<Vec<_>>().join("\n")
    );
}

fn save_failure(label: &str, k: usize, bytes: &[u8]) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("target/robustness-failures");
    let _ = std::fs::create_dir_all(&dir);
    let _ = std::fs::write(dir.join(format!("{}-{}.pbrt", label, k)), bytes);
}

const ALL_TARGETS: &[Target] = &[Target::Builder, Target::Format, Target::ToPly, Target::Upgrade];
const BUILD_AND_FORMAT: &[Target] = &[Target::Builder, Target::Format];

/// The unmodified corpus builds and formats without error. (`--upgrade`
/// is for pbrt-v3 scenes: on v4 syntax it may report errors, as pbrt-v4's
/// does, e.g. for a v4 `mix` material; the mutation tests cover it.)
#[test]
fn corpus_itself_is_clean() {
    for (name, bytes) in corpus() {
        for &t in &[Target::Builder, Target::Format, Target::ToPly] {
            let ply_dir = common::temp_dir("robust-clean");
            let r = panic::catch_unwind(AssertUnwindSafe(|| {
                let tokenizer = Tokenizer::from_bytes(bytes.clone(), &name);
                let search = valid_dir();
                match t {
                    Target::Builder => {
                        let mut b = BasicSceneBuilder::new(PbrtOptions::default(), Reporter::silent());
                        b.set_search_directory(Some(&search));
                        parse_tokenizer(&mut b, tokenizer, Some(&search))
                            .and_then(|_| b.end_of_files())
                            .and_then(|_| b.finish().map(|_| ()))
                    }
                    _ => {
                        let mut f = FormattingTarget::new(format_mode(t), Vec::<u8>::new(), Reporter::silent());
                        f.set_ply_output(ply_dir.path(), "mesh");
                        parse_tokenizer(&mut f, tokenizer, Some(&search))
                            .and_then(|_| f.end_of_files())
                            .and_then(|_| f.finish().result)
                    }
                }
            }));
            match r {
                Ok(Ok(())) => {}
                Ok(Err(e)) => panic!("{} [{:?}]: {}", name, t, e),
                Err(_) => panic!("{} [{:?}]: panic", name, t),
            }
        }
    }
}

/// Random mutations: 150 per valid scene (about 1,800 inputs), each through
/// the builder and the formatter.
#[test]
fn random_mutations() {
    let mut rng = Pcg32::new(0x5eed_2024, 2);
    let mut cases = Vec::new();
    for (name, bytes) in corpus() {
        for i in 0..150 {
            let (mut m, kind) = mutate(&mut rng, &bytes);
            // Now and then stack a second mutation.
            let mut kinds = kind.to_string();
            if rng.below(4) == 0 {
                let (m2, k2) = mutate(&mut rng, &m);
                m = m2;
                kinds = format!("{}+{}", kinds, k2);
            }
            cases.push((format!("{} #{} ({})", name, i, kinds), m));
        }
    }
    run_cases("mutations", cases, BUILD_AND_FORMAT);
}

/// Truncation at every N-th byte (N chosen for about 40 cuts per scene), in
/// every mode.
#[test]
fn truncations() {
    let mut cases = Vec::new();
    for (name, bytes) in corpus() {
        let step = (bytes.len() / 40).max(1);
        let mut cut = 0;
        while cut < bytes.len() {
            cases.push((format!("{} cut at {}", name, cut), bytes[..cut].to_vec()));
            cut += step;
        }
    }
    run_cases("truncations", cases, ALL_TARGETS);
}

fn repeat(s: &str, n: usize) -> String {
    s.repeat(n)
}

/// Inputs made to hurt: deep nesting, huge numbers and strings, NULs,
/// invalid UTF-8, byte-order marks, and long runs of brackets.
#[test]
fn hostile_inputs() {
    let deep = 100_000;
    // Nesting 10^5 deep, through the builder. (The formatter indents by 4
    // per level, so its output for this is about 2*10^10 bytes, as
    // pbrt-v4's would be; it gets the same inputs 10^4 deep below.)
    let nested = |n: usize| -> Vec<(String, Vec<u8>)> {
        vec![
            (
                format!("{} nested AttributeBegin, balanced", n),
                format!(
                    "WorldBegin\n{}Shape \"sphere\"\n{}",
                    repeat("AttributeBegin\n", n),
                    repeat("AttributeEnd\n", n)
                )
                .into_bytes(),
            ),
            (
                format!("{} nested AttributeBegin, never closed", n),
                format!("WorldBegin\n{}", repeat("AttributeBegin ", n)).into_bytes(),
            ),
            (format!("{} AttributeEnd", n), format!("WorldBegin\n{}", repeat("AttributeEnd\n", n)).into_bytes()),
            (
                format!("{} nested ObjectBegin", n),
                format!("WorldBegin\n{}", repeat("ObjectBegin \"o\"\n", n)).into_bytes(),
            ),
            (
                format!("{} nested TransformBegin", n),
                format!("WorldBegin\n{}{}", repeat("TransformBegin\n", n), repeat("TransformEnd\n", n)).into_bytes(),
            ),
        ]
    };
    run_cases("deep", nested(deep), &[Target::Builder]);
    let mut cases: Vec<(String, Vec<u8>)> = nested(10_000);
    cases.extend(vec![
        (
            "10^5 open brackets".into(),
            format!("WorldBegin\nShape \"sphere\" \"float radius\" {}", repeat("[ ", deep)).into_bytes(),
        ),
        ("10^5 close brackets".into(), format!("WorldBegin\n{}", repeat("] ", deep)).into_bytes()),
        ("huge exponent".into(), b"WorldBegin\nShape \"sphere\" \"float radius\" 1e999999999999".to_vec()),
        ("tiny exponent".into(), b"WorldBegin\nShape \"sphere\" \"float radius\" 1e-999999999999".to_vec()),
        (
            "a 100,000-digit number".into(),
            format!("WorldBegin\nShape \"sphere\" \"float radius\" {}", repeat("9", 100_000)).into_bytes(),
        ),
        (
            "a 100,000-digit integer".into(),
            format!("WorldBegin\nShape \"trianglemesh\" \"integer indices\" [ {} ]", repeat("7", 100_000)).into_bytes(),
        ),
        (
            "leading zeros".into(),
            format!("WorldBegin\nShape \"sphere\" \"float radius\" {}1", repeat("0", 10_000)).into_bytes(),
        ),
        ("int overflow by one".into(), b"Sampler \"halton\" \"integer pixelsamples\" 2147483648 WorldBegin".to_vec()),
        ("int min".into(), b"Sampler \"halton\" \"integer pixelsamples\" -2147483648 WorldBegin".to_vec()),
        ("int below min".into(), b"Sampler \"halton\" \"integer pixelsamples\" -2147483649 WorldBegin".to_vec()),
        (
            "a 4 MB string".into(),
            format!("WorldBegin\nShape \"sphere\" \"string name\" \"{}\"", repeat("x", 4 << 20)).into_bytes(),
        ),
        ("a 4 MB unterminated string".into(), format!("WorldBegin\nShape \"{}", repeat("y", 4 << 20)).into_bytes()),
        ("a 4 MB directive name".into(), repeat("Z", 4 << 20).into_bytes()),
        ("a 4 MB comment".into(), format!("#{}\nWorldBegin\n", repeat("c", 4 << 20)).into_bytes()),
        (
            "10^5 parameters".into(),
            format!("WorldBegin\nShape \"sphere\" {}", repeat("\"float radius\" 1 ", deep)).into_bytes(),
        ),
        (
            "10^6 values".into(),
            format!("WorldBegin\nShape \"trianglemesh\" \"point3 P\" [ {} ]", repeat("0.5 ", 1_000_000)).into_bytes(),
        ),
        ("NUL bytes".into(), b"WorldBegin\0\nShape \"sph\0ere\" \"float\0radius\" 1\0".to_vec()),
        ("only NULs".into(), vec![0u8; 10_000]),
        ("invalid UTF-8 in a string".into(), b"WorldBegin\nShape \"sphere\" \"string name\" \"\xff\xfe\xc3\x28\"".to_vec()),
        ("invalid UTF-8 in names".into(), b"WorldBegin\nMakeNamedMaterial \"\xc0\xaf\" \"string type\" \"diffuse\"\nNamedMaterial \"\xe2\x82\"\nShape \"sphere\"\nObjectBegin \"\xed\xa0\x80\"\nObjectEnd\nObjectInstance \"\xed\xa0\x80\"".to_vec()),
        ("invalid UTF-8 directive".into(), b"\xff\xffWorldBegin".to_vec()),
        ("invalid UTF-8 parameter declaration".into(), b"WorldBegin\nShape \"sphere\" \"\xff \xfe\" 1".to_vec()),
        ("UTF-16 LE BOM".into(), b"\xff\xfeW\0o\0r\0l\0d\0B\0e\0g\0i\0n\0".to_vec()),
        ("UTF-16 BE BOM".into(), b"\xfe\xff\0W\0o\0r\0l\0d\0B\0e\0g\0i\0n".to_vec()),
        ("UTF-8 BOM".into(), b"\xef\xbb\xbfWorldBegin\n".to_vec()),
        ("lone backslash at end of string".into(), b"WorldBegin\nShape \"sphere\\".to_vec()),
        ("escaped quote at end".into(), b"WorldBegin\nShape \"sphere\\\"".to_vec()),
        ("CR only line ends".into(), b"WorldBegin\rShape \"sphere\"\r\"float radius\" [ 1 ]\r".to_vec()),
        ("empty".into(), Vec::new()),
        ("whitespace only".into(), b" \t\r\n\n ".to_vec()),
        ("just a quote".into(), b"\"".to_vec()),
        ("just a bracket".into(), b"[".to_vec()),
        ("Include of itself (text)".into(), b"Include \"<mutant>\"\nWorldBegin".to_vec()),
        ("Import of a directory".into(), b"WorldBegin\nImport \".\"\n".to_vec()),
        ("Include of a directory".into(), b"Include \"inc\"\nWorldBegin\n".to_vec()),
        ("NaN transform".into(), b"Translate nan nan nan\nLookAt 0 0 0 0 0 0 0 0 0\nCamera \"perspective\"\nWorldBegin\nScale 0 0 0\nShape \"sphere\"\nObjectBegin \"a\"\nObjectEnd\nObjectInstance \"a\"".to_vec()),
        ("singular camera transform".into(), b"Scale 0 0 0\nCamera \"perspective\"\nWorldBegin\nCoordSysTransform \"camera\"\nShape \"sphere\"".to_vec()),
        ("inf rotate".into(), b"Rotate inf 1 0 0\nRotate 1e38 0 0 0\nWorldBegin\nRotate 90 0 0 0\nShape \"sphere\"".to_vec()),
        ("transform times reversed".into(), b"TransformTimes 1 -1\nActiveTransform EndTime\nTranslate 1 0 0\nWorldBegin\nShape \"sphere\"".to_vec()),
        (
            "ActiveTransform keywords without values".into(),
            b"ActiveTransform\nActiveTransform StartTime\nActiveTransform".to_vec(),
        ),
        (
            "every directive with no arguments".into(),
            b"Accelerator ActiveTransform AreaLightSource Attribute AttributeBegin AttributeEnd Camera ColorSpace \
              ConcatTransform CoordinateSystem CoordSysTransform Film Identity Import Include Integrator LightSource \
              LookAt MakeNamedMaterial MakeNamedMedium Material MediumInterface NamedMaterial ObjectBegin ObjectEnd \
              ObjectInstance Option PixelFilter ReverseOrientation Rotate Sampler Scale Shape Texture Transform \
              TransformBegin TransformEnd TransformTimes Translate WorldBegin WorldEnd"
                .to_vec(),
        ),
    ]);
    // Each directive cut off after each of its first few tokens.
    let full = "Option \"seed\" 3 Texture \"t\" \"float\" \"constant\" \"float value\" [ 1 ] LookAt 1 2 3 4 5 6 7 8 9 \
                ConcatTransform [ 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1 ] MediumInterface \"a\" \"b\" WorldBegin";
    let words: Vec<&str> = full.split(' ').collect();
    for k in 0..words.len() {
        cases.push((format!("directives cut after {} words", k), words[..k].join(" ").into_bytes()));
    }
    run_cases("hostile", cases, ALL_TARGETS);
}

/// The binary: garbage ends in exit status 1 with an `Error:` line, never
/// a crash signal; an Include cycle ends.
#[test]
fn binary_survives_garbage() {
    let dir = common::temp_dir("robust-bin");
    let mut rng = Pcg32::new(99, 7);
    // (file, contents, exit status of a plain run, of --format); None: not run.
    type Case = (String, Vec<u8>, Option<i32>, Option<i32>);
    let mut files: Vec<Case> = Vec::new();
    for i in 0..4 {
        let bytes: Vec<u8> = (0..4096).map(|_| rng.next_u32() as u8).collect();
        files.push((format!("garbage{}.pbrt", i), bytes, Some(1), Some(1)));
    }
    // --format prints an Include without following it, so the cycle is
    // only a cycle for the builder.
    files.push(("cycle.pbrt".into(), b"Include \"cycle.pbrt\"\nWorldBegin\n".to_vec(), Some(1), Some(0)));
    // 10^5 deep for the builder; the formatter's output for that would be
    // ~2*10^10 bytes of indentation, so it gets 10^4 (it does not check
    // that AttributeBegin/End balance, nor does pbrt-v4's).
    files.push((
        "deep.pbrt".into(),
        format!("WorldBegin\n{}", repeat("AttributeBegin\n", 100_000)).into_bytes(),
        Some(1),
        None,
    ));
    files.push((
        "deep-format.pbrt".into(),
        format!("WorldBegin\n{}", repeat("AttributeBegin\n", 10_000)).into_bytes(),
        Some(1),
        Some(0),
    ));
    files.push(("gz.pbrt.gz".into(), b"\x1f\x8b\x08\x00not really gzip".to_vec(), Some(1), Some(1)));
    for (name, bytes, _, _) in &files {
        std::fs::write(dir.join(name), bytes).unwrap();
    }
    for (name, _, plain, format) in &files {
        for (mode, want) in [(None, plain), (Some("--format"), format)] {
            let Some(want) = *want else { continue };
            let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_pbrt"));
            cmd.current_dir(&dir).arg("--quiet");
            if let Some(m) = mode {
                cmd.arg(m);
            }
            let start = Instant::now();
            let o = cmd
                .arg(name)
                .stdin(std::process::Stdio::null())
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::piped())
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(want), "{} {:?}: status {:?}, stderr {}", name, mode, o.status, err);
            if want == 1 {
                assert!(err.contains("Error"), "{} {:?}: {}", name, mode, err);
            }
            assert!(!err.contains("panicked"), "{} {:?}: {}", name, mode, err);
            assert!(start.elapsed() < Duration::from_secs(60), "{} {:?} took {:?}", name, mode, start.elapsed());
        }
    }
}

#[test]
fn pcg32_matches_the_reference_sequence() {
    // pcg32_random_r with the demo's seed (42, 54): the first outputs of
    // pcg32-global-demo from the PCG reference implementation.
    let mut r = Pcg32::new(42, 54);
    let got: Vec<u32> = (0..6).map(|_| r.next_u32()).collect();
    assert_eq!(got, [0xa15c02b7, 0x7b47f409, 0xba1d3330, 0x83d2f293, 0xbfa4784b, 0xcbed606e]);
}
