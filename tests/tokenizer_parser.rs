//! Tests of the scene tokenizer and parser (`src/scene/tokenizer.rs`,
//! `src/scene/parser.rs`): the cases of pbrt-v4's `parser_test.cpp`, a
//! character-at-a-time model of pbrt-v4's tokenizer for token texts and
//! locations, every directive through a recording `ParserTarget`,
//! parameter typing and messages, `.gz`, Include/Import and the search
//! directory, buffer boundaries, and hostile input.

mod common;

use std::io::Write;
use std::path::{Path, PathBuf};

use pbrt::scene::parser::{parse_file, parse_files, parse_str_no_end, parse_string, parse_tokenizer};
use pbrt::scene::tokenizer::{parse_float, parse_int, TokenKind, Tokenizer};
use pbrt::scene::{ActiveTransform, FileLoc, ParsedParameter, ParsedParameterVector, ParserTarget, Result, SceneError};

// ---------------------------------------------------------------------------
// Helpers

fn tokens_of(mut t: Tokenizer) -> std::result::Result<Vec<String>, SceneError> {
    let mut out = Vec::new();
    while let Some(tok) = t.next_token()? {
        out.push(String::from_utf8_lossy(t.text(&tok)).into_owned());
    }
    Ok(out)
}

fn tokens(s: &str) -> Vec<String> {
    tokens_of(Tokenizer::from_string(s)).expect("tokenize")
}

fn token_error(s: &str) -> SceneError {
    tokens_of(Tokenizer::from_string(s)).expect_err("expected a tokenizer error")
}

/// A fresh scratch folder for this test, removed when the guard is dropped.
fn temp_dir(tag: &str) -> common::TestDir {
    common::temp_dir(&format!("tp-{tag}"))
}

fn gzip(bytes: &[u8]) -> Vec<u8> {
    let mut e = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    e.write_all(bytes).unwrap();
    e.finish().unwrap()
}

/// A tiny deterministic generator (xorshift64*), so failures reproduce.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
}

// ---------------------------------------------------------------------------
// A recording target

#[derive(Clone, Debug, PartialEq)]
enum Call {
    Plain(&'static str),
    Named(&'static str, String),
    Params(&'static str, String, ParsedParameterVector),
    Floats(&'static str, Vec<f32>),
    Texture(String, String, String, ParsedParameterVector),
    Medium(String, String),
    Option(String, String),
    Active(ActiveTransform),
    Comment(String),
    Include(String),
    Import(String),
    SearchDir(Option<PathBuf>),
    ParseError(String),
    End,
}

#[derive(Default)]
struct Recorder {
    calls: Vec<Call>,
    locs: Vec<Option<FileLoc>>,
    formatting: bool,
}

impl Recorder {
    fn formatting() -> Recorder {
        Recorder { formatting: true, ..Recorder::default() }
    }
    fn push(&mut self, c: Call, loc: FileLoc) -> Result<()> {
        self.calls.push(c);
        self.locs.push(Some(loc));
        Ok(())
    }
    fn params(&mut self, what: &'static str, name: &str, p: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.push(Call::Params(what, name.to_string(), p), loc)
    }
    /// Calls without the locations, comments or search-directory notes.
    fn directives(&self) -> Vec<Call> {
        self.calls.iter().filter(|c| !matches!(c, Call::SearchDir(_))).cloned().collect()
    }
}

impl ParserTarget for Recorder {
    fn option(&mut self, name: &str, value: &str, loc: FileLoc) -> Result<()> {
        self.push(Call::Option(name.into(), value.into()), loc)
    }
    fn identity(&mut self, loc: FileLoc) -> Result<()> {
        self.push(Call::Plain("Identity"), loc)
    }
    fn translate(&mut self, d: [f32; 3], loc: FileLoc) -> Result<()> {
        self.push(Call::Floats("Translate", d.to_vec()), loc)
    }
    fn rotate(&mut self, angle: f32, axis: [f32; 3], loc: FileLoc) -> Result<()> {
        self.push(Call::Floats("Rotate", vec![angle, axis[0], axis[1], axis[2]]), loc)
    }
    fn scale(&mut self, s: [f32; 3], loc: FileLoc) -> Result<()> {
        self.push(Call::Floats("Scale", s.to_vec()), loc)
    }
    fn look_at(&mut self, e: [f32; 3], l: [f32; 3], u: [f32; 3], loc: FileLoc) -> Result<()> {
        self.push(Call::Floats("LookAt", [e, l, u].concat()), loc)
    }
    fn concat_transform(&mut self, m: [f32; 16], loc: FileLoc) -> Result<()> {
        self.push(Call::Floats("ConcatTransform", m.to_vec()), loc)
    }
    fn transform(&mut self, m: [f32; 16], loc: FileLoc) -> Result<()> {
        self.push(Call::Floats("Transform", m.to_vec()), loc)
    }
    fn coordinate_system(&mut self, name: &str, loc: FileLoc) -> Result<()> {
        self.push(Call::Named("CoordinateSystem", name.into()), loc)
    }
    fn coord_sys_transform(&mut self, name: &str, loc: FileLoc) -> Result<()> {
        self.push(Call::Named("CoordSysTransform", name.into()), loc)
    }
    fn active_transform(&mut self, which: ActiveTransform, loc: FileLoc) -> Result<()> {
        self.push(Call::Active(which), loc)
    }
    fn transform_times(&mut self, start: f32, end: f32, loc: FileLoc) -> Result<()> {
        self.push(Call::Floats("TransformTimes", vec![start, end]), loc)
    }
    fn color_space(&mut self, name: &str, loc: FileLoc) -> Result<()> {
        self.push(Call::Named("ColorSpace", name.into()), loc)
    }
    fn pixel_filter(&mut self, name: &str, p: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.params("PixelFilter", name, p, loc)
    }
    fn film(&mut self, name: &str, p: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.params("Film", name, p, loc)
    }
    fn sampler(&mut self, name: &str, p: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.params("Sampler", name, p, loc)
    }
    fn accelerator(&mut self, name: &str, p: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.params("Accelerator", name, p, loc)
    }
    fn integrator(&mut self, name: &str, p: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.params("Integrator", name, p, loc)
    }
    fn camera(&mut self, name: &str, p: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.params("Camera", name, p, loc)
    }
    fn make_named_medium(&mut self, name: &str, p: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.params("MakeNamedMedium", name, p, loc)
    }
    fn medium_interface(&mut self, inside: &str, outside: &str, loc: FileLoc) -> Result<()> {
        self.push(Call::Medium(inside.into(), outside.into()), loc)
    }
    fn world_begin(&mut self, loc: FileLoc) -> Result<()> {
        self.push(Call::Plain("WorldBegin"), loc)
    }
    fn attribute_begin(&mut self, loc: FileLoc) -> Result<()> {
        self.push(Call::Plain("AttributeBegin"), loc)
    }
    fn attribute_end(&mut self, loc: FileLoc) -> Result<()> {
        self.push(Call::Plain("AttributeEnd"), loc)
    }
    fn transform_begin(&mut self, loc: FileLoc) -> Result<()> {
        self.push(Call::Plain("TransformBegin"), loc)
    }
    fn transform_end(&mut self, loc: FileLoc) -> Result<()> {
        self.push(Call::Plain("TransformEnd"), loc)
    }
    fn attribute(&mut self, target: &str, p: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.params("Attribute", target, p, loc)
    }
    fn texture(&mut self, name: &str, ty: &str, class: &str, p: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.push(Call::Texture(name.into(), ty.into(), class.into(), p), loc)
    }
    fn material(&mut self, name: &str, p: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.params("Material", name, p, loc)
    }
    fn make_named_material(&mut self, name: &str, p: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.params("MakeNamedMaterial", name, p, loc)
    }
    fn named_material(&mut self, name: &str, loc: FileLoc) -> Result<()> {
        self.push(Call::Named("NamedMaterial", name.into()), loc)
    }
    fn light_source(&mut self, name: &str, p: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.params("LightSource", name, p, loc)
    }
    fn area_light_source(&mut self, name: &str, p: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.params("AreaLightSource", name, p, loc)
    }
    fn shape(&mut self, name: &str, p: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.params("Shape", name, p, loc)
    }
    fn reverse_orientation(&mut self, loc: FileLoc) -> Result<()> {
        self.push(Call::Plain("ReverseOrientation"), loc)
    }
    fn object_begin(&mut self, name: &str, loc: FileLoc) -> Result<()> {
        self.push(Call::Named("ObjectBegin", name.into()), loc)
    }
    fn object_end(&mut self, loc: FileLoc) -> Result<()> {
        self.push(Call::Plain("ObjectEnd"), loc)
    }
    fn object_instance(&mut self, name: &str, loc: FileLoc) -> Result<()> {
        self.push(Call::Named("ObjectInstance", name.into()), loc)
    }
    fn end_of_files(&mut self) -> Result<()> {
        self.calls.push(Call::End);
        self.locs.push(None);
        Ok(())
    }
    fn is_formatting(&self) -> bool {
        self.formatting
    }
    fn comment(&mut self, text: &str, loc: FileLoc) -> Result<()> {
        self.push(Call::Comment(text.into()), loc)
    }
    fn include(&mut self, filename: &str, loc: FileLoc) -> Result<()> {
        self.push(Call::Include(filename.into()), loc)
    }
    fn import(&mut self, filename: &str, loc: FileLoc) -> Result<()> {
        self.push(Call::Import(filename.into()), loc)
    }
    fn set_search_directory(&mut self, dir: Option<&Path>) {
        self.calls.push(Call::SearchDir(dir.map(Path::to_path_buf)));
        self.locs.push(None);
    }
    fn parse_error(&mut self, loc: &FileLoc, message: &str) {
        self.calls.push(Call::ParseError(message.into()));
        self.locs.push(Some(loc.clone()));
    }
}

fn parse_ok(text: &str) -> Recorder {
    let mut r = Recorder::default();
    parse_string(&mut r, text).unwrap_or_else(|e| panic!("unexpected error {} for {:?}", e, text));
    r
}

fn parse_err(text: &str) -> SceneError {
    let mut r = Recorder::default();
    match parse_string(&mut r, text) {
        Ok(()) => panic!("expected an error for {:?}", text),
        Err(e) => e,
    }
}

fn param(ty: &str, name: &str) -> ParsedParameter {
    ParsedParameter::new(ty, name, FileLoc::new("<stdin>".into(), 1, 0))
}
fn floats(ty: &str, name: &str, v: &[f32]) -> ParsedParameter {
    let mut p = param(ty, name);
    p.floats = v.to_vec();
    p
}
fn ints(name: &str, v: &[i32]) -> ParsedParameter {
    let mut p = param("integer", name);
    p.ints = v.to_vec();
    p
}
fn strings(ty: &str, name: &str, v: &[&str]) -> ParsedParameter {
    let mut p = param(ty, name);
    p.strings = v.iter().map(|s| s.to_string()).collect();
    p
}
fn bools(name: &str, v: &[bool]) -> ParsedParameter {
    let mut p = param("bool", name);
    p.bools = v.to_vec();
    p
}

fn loc_of(e: &SceneError) -> (u32, u32) {
    let l = e.loc.as_ref().expect("error without location");
    (l.line, l.column)
}

// ---------------------------------------------------------------------------
// pbrt-v4 parser_test.cpp

#[test]
fn tokenizer_basics() {
    assert_eq!(
        tokens("Shape \"sphere\" \"float radius\" [1]"),
        ["Shape", "\"sphere\"", "\"float radius\"", "[", "1", "]"]
    );
    assert_eq!(
        tokens("Shape \"sphere\"\n\"float radius\" [1]"),
        ["Shape", "\"sphere\"", "\"float radius\"", "[", "1", "]"]
    );
    assert_eq!(
        tokens("\nShape\"sphere\" # foo bar [\n\"float radius\\\"\" 1"),
        ["Shape", "\"sphere\"", "# foo bar [", "\"float radius\"\"", "1"]
    );
}

#[test]
fn tokenizer_errors() {
    assert_eq!(token_error("Shape\"sphere\"\t\t # foo bar\n\"float radius").message, "premature EOF");
    assert_eq!(token_error("Shape\"sphere\"\t\t # foo bar\n\"float radius\\").message, "premature EOF");
    assert_eq!(token_error("Shape\"sphere\"\t\t # foo bar\n\"float radius\n\" 5").message, "unterminated string");
    // Both are located at the start of the string (line 2, column 0).
    assert_eq!(loc_of(&token_error("Shape\"sphere\"\t\t # foo bar\n\"float radius")), (2, 0));
    assert_eq!(loc_of(&token_error("Shape\"sphere\"\t\t # foo bar\n\"float radius\n\" 5")), (2, 0));
}

#[test]
fn tokenize_file() {
    let dir = temp_dir("tokfile");
    let path = dir.join("test.tok");
    std::fs::write(&path, "\nWorldBegin # hello\nIntegrator \"deep\" \"float density\" [ 2 2.66612 -5e-51]\n").unwrap();
    let toks = tokens_of(Tokenizer::from_file(&path).unwrap()).unwrap();
    assert_eq!(
        toks,
        ["WorldBegin", "# hello", "Integrator", "\"deep\"", "\"float density\"", "[", "2", "2.66612", "-5e-51", "]"]
    );
}

// ---------------------------------------------------------------------------
// A model of pbrt-v4's tokenizer, one character at a time with pbrt-v4's
// getChar/ungetChar bookkeeping, for token texts (raw, before escape
// decoding) and locations.

fn model_tokens(input: &[u8]) -> Vec<(Vec<u8>, u32, u32)> {
    let mut out = Vec::new();
    let (mut pos, mut line, mut col) = (0usize, 1u32, 0u32);
    let get = |pos: &mut usize, line: &mut u32, col: &mut u32| -> Option<u8> {
        let c = *input.get(*pos)?;
        *pos += 1;
        if c == b'\n' {
            *line += 1;
            *col = 0;
        } else {
            *col += 1;
        }
        Some(c)
    };
    loop {
        let (start, sline, scol) = (pos, line, col);
        let Some(c) = get(&mut pos, &mut line, &mut col) else { break };
        match c {
            b' ' | b'\n' | b'\t' | b'\r' => {}
            b'"' => loop {
                match get(&mut pos, &mut line, &mut col) {
                    Some(b'"') => break,
                    Some(b'\\') => {
                        get(&mut pos, &mut line, &mut col);
                    }
                    Some(_) => {}
                    None => return out,
                }
            },
            b'[' | b']' => {}
            _ => {
                let comment = c == b'#';
                while let Some(c) = get(&mut pos, &mut line, &mut col) {
                    let stop = if comment {
                        c == b'\n' || c == b'\r'
                    } else {
                        matches!(c, b' ' | b'\n' | b'\t' | b'\r' | b'"' | b'[' | b']')
                    };
                    if stop {
                        // ungetChar: back one byte; a newline takes the
                        // line back, the column is left alone.
                        pos -= 1;
                        if c == b'\n' {
                            line -= 1;
                        }
                        break;
                    }
                }
            }
        }
        if !matches!(c, b' ' | b'\n' | b'\t' | b'\r') {
            out.push((input[start..pos].to_vec(), sline, scol));
        }
    }
    out
}

fn our_raw_tokens(input: &[u8], buffer: usize) -> Vec<(Vec<u8>, u32, u32)> {
    let mut t = Tokenizer::with_capacity(Box::new(std::io::Cursor::new(input.to_vec())), "m", buffer);
    let mut out = Vec::new();
    while let Some(tok) = t.next_token().unwrap() {
        out.push((t.text(&tok).to_vec(), tok.line, tok.column));
    }
    out
}

#[test]
fn locations_follow_pbrt_counting() {
    // Hand-counted as pbrt-v4 counts (columns from 0; a word ended by a
    // non-newline delimiter leaves the column one ahead for the line).
    let toks = our_raw_tokens(b"Shape \"sphere\"\n  \"float radius\" [ 1 abc ]", 1 << 16);
    let locs: Vec<(u32, u32)> = toks.iter().map(|t| (t.1, t.2)).collect();
    assert_eq!(locs, [(1, 0), (1, 7), (2, 2), (2, 17), (2, 19), (2, 22), (2, 27)]);
    let e = parse_err("Shape \"sphere\"\n  \"float radius\" [ 1 abc ]");
    assert_eq!(e.message, "abc: expected a number");
    assert_eq!(loc_of(&e), (2, 22));
}

#[test]
fn tokens_and_locations_match_the_model() {
    let pieces: &[&[u8]] = &[
        b"Shape",
        b" ",
        b"\n",
        b"\t",
        b"\r",
        b"\r\n",
        b"\"str\"",
        b"\"a b\"",
        b"[",
        b"]",
        b"# comment",
        b"#c\r",
        b"1.5",
        b"-0.25e-3",
        b"x",
        b"\"\"",
        b"Shape\"s\"",
        b"a#b",
    ];
    let mut rng = Rng(0x9e3779b97f4a7c15);
    for case in 0..400 {
        let mut input = Vec::new();
        for _ in 0..rng.below(30) {
            input.extend_from_slice(pieces[rng.below(pieces.len() as u64) as usize]);
            if rng.below(3) == 0 {
                input.push(b' ');
            }
        }
        // Every string is closed and holds no newline, so both read the
        // whole input (escapes are in the next test).
        let expected: Vec<_> = model_tokens(&input);
        for buffer in [1, 2, 3, 7, 64, 1 << 20] {
            let ours = our_raw_tokens(&input, buffer);
            assert_eq!(ours, expected, "case {} buffer {}: {:?}", case, buffer, String::from_utf8_lossy(&input));
        }
    }
}

fn decode_model(tokens: Vec<(Vec<u8>, u32, u32)>) -> Vec<(Vec<u8>, u32, u32)> {
    tokens
        .into_iter()
        .map(|(t, l, c)| {
            if t.first() == Some(&b'"') {
                let mut d = Vec::new();
                let mut i = 0;
                while i < t.len() {
                    if t[i] == b'\\' && i + 1 < t.len() {
                        d.push(match t[i + 1] {
                            b'n' => b'\n',
                            b't' => b'\t',
                            other => other,
                        });
                        i += 2;
                    } else {
                        d.push(t[i]);
                        i += 1;
                    }
                }
                (d, l, c)
            } else {
                (t, l, c)
            }
        })
        .collect()
}

#[test]
fn decoded_tokens_match_the_model() {
    // Same as above but with escapes (\" \n \\) whose decoded text we know.
    let pieces: &[&[u8]] = &[b"W", b" ", b"\n", b"\"q\\\"x\"", b"\"n\\n\"", b"\"b\\\\\"", b"[", b"]", b"#c", b"9"];
    let mut rng = Rng(12345);
    for case in 0..300 {
        let mut input = Vec::new();
        for _ in 0..rng.below(25) {
            input.extend_from_slice(pieces[rng.below(pieces.len() as u64) as usize]);
            input.push(b' ');
        }
        let expected = decode_model(model_tokens(&input));
        for buffer in [1, 5, 7, 1 << 20] {
            assert_eq!(our_raw_tokens(&input, buffer), expected, "case {} buffer {}", case, buffer);
        }
    }
}

// ---------------------------------------------------------------------------
// Tokenizer details

#[test]
fn escapes_are_decoded() {
    let r = parse_ok("Shape \"s\" \"string a\" \"\\b\\f\\n\\r\\t\\\\\\'\\\"\"");
    assert_eq!(r.calls[0], Call::Params("Shape", "s".into(), vec![strings("string", "a", &["\u{8}\u{c}\n\r\t\\'\""])]));
    let e = parse_err("Shape \"s\" \"string a\" \"x\\qy\"");
    assert_eq!(e.message, "unexpected escaped character \"q\"");
    assert_eq!(loc_of(&e), (1, 22));
    // An escaped newline is not a valid escape either.
    let e = parse_err("Shape \"a\\\nb\"");
    assert_eq!(e.message, "unexpected escaped character \"\n\"");
}

#[test]
fn comment_ends_at_cr_or_lf() {
    assert_eq!(tokens("#a\rB\n#c\nD"), ["#a", "B", "#c", "D"]);
    assert_eq!(tokens("# only"), ["# only"]);
    assert_eq!(tokens("a#b c"), ["a#b", "c"]);
}

#[test]
fn utf16_bom_is_rejected() {
    for bom in [[0xfeu8, 0xff], [0xff, 0xfe]] {
        let mut bytes = bom.to_vec();
        bytes.extend_from_slice(b"W\0o\0");
        let e = tokens_of(Tokenizer::from_bytes(bytes, "u.pbrt")).unwrap_err();
        assert!(e.message.starts_with("File is encoded with UTF-16, which is not currently supported by pbrt"));
        assert_eq!(e.loc, Some(FileLoc::new("u.pbrt".into(), 1, 0)));
    }
    // Even when the reader hands out one byte at a time.
    let mut t = Tokenizer::with_capacity(Box::new(std::io::Cursor::new(vec![0xff, 0xfe, b'x'])), "u", 1);
    assert!(t.next_token().is_err());
}

#[test]
fn missing_file_error() {
    let dir = temp_dir("missing");
    let path = dir.join("nope.pbrt");
    let e = Tokenizer::from_file(&path).err().unwrap();
    assert_eq!(e.message, format!("{}: No such file or directory", path.display()));
    assert!(e.loc.is_none());
    let mut r = Recorder::default();
    let e = parse_files(&mut r, &[path.to_string_lossy().into_owned()]).unwrap_err();
    assert_eq!(e.message, format!("{}: No such file or directory", path.display()));
}

#[test]
fn float_numbers_as_pbrt_reads_them() {
    // Reference values are Rust's own correctly rounded f32 parse.
    for s in ["2.66612", "-0.123456", "1.5e-3", "+.5", "5.", "-.5e3", "1E5", "007.25", "3.4028235e38", "1e-45"] {
        assert_eq!(parse_float(s.as_bytes()), Ok(s.parse::<f32>().unwrap()), "{}", s);
    }
    assert_eq!(parse_float(b"7"), Ok(7.0));
    assert_eq!(parse_float(b"123456789"), Ok(123456789.0f32));
    assert_eq!(parse_float(b"-5e-51").map(f32::to_bits), Ok((-0.0f32).to_bits()));
    assert_eq!(parse_float(b"-0").map(f32::to_bits), Ok((-0.0f32).to_bits()));
    assert_eq!(parse_float(b"1e400"), Ok(f32::INFINITY));
    // strtol saturates at LONG_MAX, which is then rounded to float.
    assert_eq!(parse_float(b"99999999999999999999999"), Ok(9223372036854775807i64 as f64 as f32));
    // double-conversion with ALLOW_HEX.
    assert_eq!(parse_float(b"0x10"), Ok(16.0));
    assert_eq!(parse_float(b"-0Xff"), Ok(-255.0));
    // No numeric prefix, or trailing junk: pbrt-v4's message.
    for s in [
        "1.5abc", "abc", "inf", "-inf", "nan", "Infinity", "1e", "1e+", "-.", "+e", "--1", "0x", "0x1p3", "1.5f", "1,5",
    ] {
        assert_eq!(parse_float(s.as_bytes()), Err(format!("{}: expected a number", s)), "{}", s);
    }
    // A single character is reported in quotes.
    for s in ["-", "+", ".", "e"] {
        assert_eq!(parse_float(s.as_bytes()), Err(format!("\"{}\": expected a number", s)));
    }
    assert_eq!(parse_float(b"x"), Err("\"x\": expected a number".to_string()));
}

#[test]
fn integers_as_pbrt_reads_them() {
    assert_eq!(parse_int(b"42"), Ok(42));
    assert_eq!(parse_int(b"-42"), Ok(-42));
    assert_eq!(parse_int(b"+7"), Ok(7));
    assert_eq!(parse_int(b"2147483647"), Ok(i32::MAX));
    let too_large = Err("Numeric value too large to represent as a 32-bit integer.".to_string());
    assert_eq!(parse_int(b"2147483648"), too_large);
    // pbrt-v4 checks the magnitude before negating.
    assert_eq!(parse_int(b"-2147483648"), too_large);
    assert_eq!(parse_int(b"1.5"), Err("\".\": expected a number".to_string()));
    assert_eq!(parse_int(b"12a"), Err("\"a\": expected a number".to_string()));
    // A lone sign reads as 0 there.
    assert_eq!(parse_int(b"-"), Ok(0));
}

// ---------------------------------------------------------------------------
// Directives

const ALL_DIRECTIVES: &str = r#"
Option "disablepixeljitter" true
Option "rendercoordsys" "world"
ColorSpace "aces2065-1"
Identity
Translate 1 2 3
Rotate 90 0 0 1
Scale 2 3 4
LookAt 0 0 5  0 0 0  0 1 0
ConcatTransform [ 1 0 0 0 0 1 0 0 0 0 1 0 4 5 6 1 ]
Transform [ 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 ]
CoordinateSystem "mine"
CoordSysTransform "camera"
ActiveTransform StartTime
ActiveTransform EndTime
ActiveTransform All
TransformTimes 0.25 0.75
PixelFilter "gaussian" "float xradius" 2
Film "rgb" "integer xresolution" [ 400 ] "string filename" "out.exr"
Sampler "zsobol" "integer pixelsamples" 16
Accelerator "bvh" "integer maxnodeprims" 4
Integrator "volpath" "integer maxdepth" [5]
Camera "perspective" "float fov" [ 45 ]
MakeNamedMedium "fog" "string type" "homogeneous" "rgb sigma_a" [ .1 .2 .3 ]
MediumInterface "fog" "vacuum"
MediumInterface "fog"
MediumInterface "" ""
WorldBegin
AttributeBegin
Attribute "shape" "float radius" 2
Texture "checks" "spectrum" "checkerboard" "float uscale" 8 "rgb tex1" [1 0 0]
Material "diffuse" "texture reflectance" "checks"
MakeNamedMaterial "gold" "string type" "conductor" "spectrum eta" "metal-Au-eta"
NamedMaterial "gold"
LightSource "point" "blackbody I" 5500
AreaLightSource "diffuse" "bool twosided" true
Shape "sphere" "float radius" 1 "point3 P" [ 0 0 0 ]
ReverseOrientation
AttributeEnd
TransformBegin
TransformEnd
ObjectBegin "thing"
ObjectEnd
ObjectInstance "thing"
Import "other.pbrt"
"#;

#[test]
fn every_directive_reaches_its_method() {
    let r = parse_ok(ALL_DIRECTIVES);
    let sigma = floats("rgb", "sigma_a", &[0.1, 0.2, 0.3]);
    let expected = vec![
        Call::Option("disablepixeljitter".into(), "true".into()),
        Call::Option("rendercoordsys".into(), "\"world\"".into()),
        Call::Named("ColorSpace", "aces2065-1".into()),
        Call::Plain("Identity"),
        Call::Floats("Translate", vec![1.0, 2.0, 3.0]),
        Call::Floats("Rotate", vec![90.0, 0.0, 0.0, 1.0]),
        Call::Floats("Scale", vec![2.0, 3.0, 4.0]),
        Call::Floats("LookAt", vec![0.0, 0.0, 5.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0]),
        Call::Floats(
            "ConcatTransform",
            vec![1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 4.0, 5.0, 6.0, 1.0],
        ),
        Call::Floats("Transform", (1..=16).map(|i| i as f32).collect()),
        Call::Named("CoordinateSystem", "mine".into()),
        Call::Named("CoordSysTransform", "camera".into()),
        Call::Active(ActiveTransform::StartTime),
        Call::Active(ActiveTransform::EndTime),
        Call::Active(ActiveTransform::All),
        Call::Floats("TransformTimes", vec![0.25, 0.75]),
        Call::Params("PixelFilter", "gaussian".into(), vec![floats("float", "xradius", &[2.0])]),
        Call::Params(
            "Film",
            "rgb".into(),
            vec![ints("xresolution", &[400]), strings("string", "filename", &["out.exr"])],
        ),
        Call::Params("Sampler", "zsobol".into(), vec![ints("pixelsamples", &[16])]),
        Call::Params("Accelerator", "bvh".into(), vec![ints("maxnodeprims", &[4])]),
        Call::Params("Integrator", "volpath".into(), vec![ints("maxdepth", &[5])]),
        Call::Params("Camera", "perspective".into(), vec![floats("float", "fov", &[45.0])]),
        Call::Params("MakeNamedMedium", "fog".into(), vec![strings("string", "type", &["homogeneous"]), sigma]),
        Call::Medium("fog".into(), "vacuum".into()),
        Call::Medium("fog".into(), "fog".into()),
        Call::Medium("".into(), "".into()),
        Call::Plain("WorldBegin"),
        Call::Plain("AttributeBegin"),
        Call::Params("Attribute", "shape".into(), vec![floats("float", "radius", &[2.0])]),
        Call::Texture(
            "checks".into(),
            "spectrum".into(),
            "checkerboard".into(),
            vec![floats("float", "uscale", &[8.0]), floats("rgb", "tex1", &[1.0, 0.0, 0.0])],
        ),
        Call::Params("Material", "diffuse".into(), vec![strings("texture", "reflectance", &["checks"])]),
        Call::Params(
            "MakeNamedMaterial",
            "gold".into(),
            vec![strings("string", "type", &["conductor"]), strings("spectrum", "eta", &["metal-Au-eta"])],
        ),
        Call::Named("NamedMaterial", "gold".into()),
        Call::Params("LightSource", "point".into(), vec![floats("blackbody", "I", &[5500.0])]),
        Call::Params("AreaLightSource", "diffuse".into(), vec![bools("twosided", &[true])]),
        Call::Params(
            "Shape",
            "sphere".into(),
            vec![floats("float", "radius", &[1.0]), floats("point3", "P", &[0.0, 0.0, 0.0])],
        ),
        Call::Plain("ReverseOrientation"),
        Call::Plain("AttributeEnd"),
        Call::Plain("TransformBegin"),
        Call::Plain("TransformEnd"),
        Call::Named("ObjectBegin", "thing".into()),
        Call::Plain("ObjectEnd"),
        Call::Named("ObjectInstance", "thing".into()),
        // No search directory for text: the name as written.
        Call::Import("other.pbrt".into()),
        Call::End,
    ];
    assert_eq!(r.calls.len(), expected.len());
    for (i, (got, want)) in r.calls.iter().zip(&expected).enumerate() {
        assert_eq!(got, want, "call {}", i);
    }
    // Directive locations: the line of each directive, column 0.
    for (loc, line) in r.locs.iter().take(5).zip([2, 3, 4, 5, 6]) {
        assert_eq!(loc.as_ref().map(|l| (l.line, l.column)), Some((line, 0)));
    }
}

#[test]
fn parameter_locations_are_the_declarations() {
    let r = parse_ok("Shape \"sphere\"\n    \"float radius\" 1 \"string name\" \"x\"");
    let Call::Params(_, _, p) = &r.calls[0] else { panic!() };
    assert_eq!((p[0].loc.line, p[0].loc.column), (2, 4));
    // After "1" (a word ended by a space), the column runs one ahead.
    assert_eq!((p[1].loc.line, p[1].loc.column), (2, 22));
    assert_eq!(&*p[0].loc.file, "<stdin>");
}

#[test]
fn parameter_typing() {
    let r = parse_ok(
        "Shape \"x\" \"integer i\" [ 1 -2 +3 ] \"float f\" [ 1 -2.5 ] \"point P\" [1 2 3] \"color c\" [.5 .5 .5] \
         \"bool b\" [ true false ] \"string s\" [ \"a\" \"b c\" ] \"float empty\" [ ] \"bool q\" \"true\" \
         \"  float   spaced\t\" 1 \"float extra words\" 2",
    );
    let Call::Params(_, _, p) = &r.calls[0] else { panic!() };
    assert_eq!(p[0], ints("i", &[1, -2, 3]));
    assert_eq!(p[1], floats("float", "f", &[1.0, -2.5]));
    // v3 spellings are kept when not formatting (the builder rejects them).
    assert_eq!(p[2], floats("point", "P", &[1.0, 2.0, 3.0]));
    assert_eq!(p[3], floats("color", "c", &[0.5, 0.5, 0.5]));
    assert_eq!(p[4], bools("b", &[true, false]));
    assert_eq!(p[5], strings("string", "s", &["a", "b c"]));
    assert_eq!(p[6], param("float", "empty"));
    assert_eq!(p[7], strings("bool", "q", &["true"]));
    assert_eq!(p[8], floats("float", "spaced", &[1.0]));
    assert_eq!(p[9], floats("float", "extra", &[2.0]));
}

#[test]
fn formatting_upgrades_types_and_quoted_bools() {
    let mut r = Recorder::formatting();
    let text =
        "Shape \"x\" \"point P\" [1 2 3] \"vector v\" [1 0 0] \"color c\" [1 1 1] \"bool b\" [ \"true\" \"false\" ] \
         \"bool bad\" [ \"maybe\" \"true\" ]";
    parse_string(&mut r, text).unwrap();
    let Call::Params(_, _, p) = &r.calls[1] else { panic!("{:?}", r.calls) };
    assert_eq!(p[0].ty, "point3");
    assert_eq!(p[1].ty, "vector3");
    assert_eq!(p[2].ty, "rgb");
    assert_eq!(p[3], bools("b", &[true, false]));
    assert_eq!(p[4], bools("bad", &[true]));
    // The non-fatal error came first, at the parameter's declaration.
    assert_eq!(r.calls[0], Call::ParseError("maybe: neither \"true\" nor \"false\" in bool parameter list.".into()));
    let model = model_tokens(text.as_bytes());
    let decl = model.iter().find(|t| t.0 == b"\"bool bad\"").unwrap();
    assert_eq!(r.locs[0].as_ref().map(|l| (l.line, l.column)), Some((decl.1, decl.2)));
}

#[test]
fn mixed_value_kinds_are_errors() {
    let cases = [
        ("\"float a\" [ 1 \"x\" ]", "\"x\": expected floating-point value"),
        ("\"float a\" [ 1 true ]", "true: expected floating-point value"),
        ("\"integer a\" [ \"x\" ]", "\"x\": expected integer value"),
        ("\"integer a\" [ false ]", "false: expected integer value"),
        ("\"string a\" [ \"x\" 1 ]", "1: expected string value"),
        ("\"string a\" [ \"x\" true ]", "true: expected string value"),
        ("\"bool a\" [ true 1 ]", "1: expected Boolean value"),
        ("\"bool a\" [ true \"x\" ]", "\"x\": expected Boolean value"),
        ("\"float a\" [ [ ]", "\"[\": expected a number"),
        ("\"float a\" ]", "\"]\": expected a number"),
        ("\"integer a\" 1.5", "\".\": expected a number"),
        ("\"integer a\" 3000000000", "Numeric value too large to represent as a 32-bit integer."),
        ("\"float a\" 1.5abc", "1.5abc: expected a number"),
        ("\"float\" 1", "Unable to find parameter name from \"float\""),
        ("\"\" 1", "Parameter \"\" doesn't have a type declaration?!"),
        (" \" \t \" 1", "Parameter \" \t \" doesn't have a type declaration?!"),
        ("\"float a\"", "premature end of file"),
        ("\"float a\" [ 1 2", "premature end of file"),
    ];
    for (params, message) in cases {
        let e = parse_err(&format!("Shape \"s\" {}", params));
        assert_eq!(e.message, message, "for {}", params);
    }
    // The location is the offending value's.
    let e = parse_err("Shape \"s\" \"float a\" [ 1 \"x\" ]");
    assert_eq!(loc_of(&e), (1, 26));
}

#[test]
fn directive_errors() {
    let e = parse_err("WorldBegin\nFoo 1 2");
    assert_eq!(e.message, "Unknown directive: Foo");
    assert_eq!(loc_of(&e), (2, 0));
    assert_eq!(parse_err("\"Shape\"").message, "Unknown directive: \"Shape\"");
    assert_eq!(parse_err("[").message, "Unknown directive: [");
    assert_eq!(parse_err("shape \"sphere\"").message, "Unknown directive: shape");
    // WorldEnd is only swallowed when formatting.
    assert_eq!(parse_err("WorldBegin WorldEnd").message, "Unknown directive: WorldEnd");
    let mut r = Recorder::formatting();
    parse_string(&mut r, "WorldBegin WorldEnd").unwrap();
    assert_eq!(r.calls, [Call::Plain("WorldBegin"), Call::End]);
    // pbrt-v4 names the directive, not the bad keyword.
    let e = parse_err("Identity\nActiveTransform Sometimes");
    assert_eq!(e.message, "Unknown directive: ActiveTransform");
    assert_eq!(loc_of(&e), (2, 0));
    assert_eq!(parse_err("ActiveTransform \"All\"").message, "Unknown directive: ActiveTransform");
    assert_eq!(parse_err("ConcatTransform 1 0 0 0").message, "Unknown directive: ConcatTransform");
    assert_eq!(
        parse_err("Transform [ 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 ]").message,
        "Unknown directive: Transform"
    );
    assert_eq!(parse_err("Transform [ 1 2 3 ]").message, "\"]\": expected a number");
    let e = parse_err("Shape sphere");
    assert_eq!(e.message, "\"sphere\": expected quoted string");
    assert_eq!(loc_of(&e), (1, 7));
    assert_eq!(parse_err("Shape").message, "premature end of file");
    assert!(parse_err("Shape").loc.is_none());
    assert_eq!(parse_err("Translate 1 2").message, "premature end of file");
    assert_eq!(parse_err("Translate 1 two 3").message, "two: expected a number");
    assert_eq!(parse_err("Rotate 1 \"2\" 3 4").message, "\"2\": expected a number");
    assert_eq!(parse_err("LookAt 1 2 3 4 5 6 7 8").message, "premature end of file");
    assert_eq!(parse_err("Texture \"a\" \"float\"").message, "premature end of file");
    assert_eq!(parse_err("Texture \"a\" float \"imagemap\"").message, "\"float\": expected quoted string");
    assert_eq!(parse_err("MediumInterface").message, "premature end of file");
    assert_eq!(parse_err("Option \"seed\"").message, "premature end of file");
    assert_eq!(parse_err("Include").message, "premature end of file");
}

#[test]
fn medium_interface_puts_back_a_non_string() {
    let r = parse_ok("MediumInterface \"a\" Identity MediumInterface \"b\"");
    assert_eq!(
        r.calls,
        [
            Call::Medium("a".into(), "a".into()),
            Call::Plain("Identity"),
            Call::Medium("b".into(), "b".into()),
            Call::End
        ]
    );
}

#[test]
fn option_value_is_the_raw_token() {
    let r = parse_ok("Option \"seed\" 5 Option \"msereferenceimage\" \"a\\\"b.exr\" Option \"x\" [");
    assert_eq!(
        r.directives(),
        [
            Call::Option("seed".into(), "5".into()),
            Call::Option("msereferenceimage".into(), "\"a\"b.exr\"".into()),
            Call::Option("x".into(), "[".into()),
            Call::End
        ]
    );
}

#[test]
fn comments_only_when_formatting() {
    let text = "# first\nWorldBegin # after\nShape \"s\" # inside\n \"float r\" 1 # end";
    let r = parse_ok(text);
    assert!(r.calls.iter().all(|c| !matches!(c, Call::Comment(_))));
    let mut f = Recorder::formatting();
    parse_string(&mut f, text).unwrap();
    assert_eq!(f.calls[0], Call::Comment("# first".into()));
    assert_eq!(f.calls[1], Call::Plain("WorldBegin"));
    assert_eq!(f.calls[2], Call::Comment("# after".into()));
    // pbrt-v4 prints comments as it reads them, so one inside a parameter
    // list comes before its directive, and so does the one after it (read
    // while looking for more parameters).
    assert_eq!(f.calls[3], Call::Comment("# inside".into()));
    assert_eq!(f.calls[4], Call::Comment("# end".into()));
    assert!(matches!(&f.calls[5], Call::Params("Shape", _, p) if p.len() == 1));
    assert_eq!(f.locs[2].as_ref().map(|l| (l.line, l.column)), Some((2, 12)));
}

// ---------------------------------------------------------------------------
// Files: .gz, Include, Import, the search directory

#[test]
fn gzip_input_gives_the_same_calls() {
    let dir = temp_dir("gz");
    let plain = dir.join("scene.pbrt");
    std::fs::write(&plain, ALL_DIRECTIVES).unwrap();
    let gz = dir.join("scene.pbrt.gz");
    std::fs::write(&gz, gzip(ALL_DIRECTIVES.as_bytes())).unwrap();
    // Two gzip members back to back are one stream (as gunzip reads them).
    let half = ALL_DIRECTIVES.len() / 2;
    let cut = ALL_DIRECTIVES[..half].rfind('\n').unwrap() + 1;
    let mut two = gzip(&ALL_DIRECTIVES.as_bytes()[..cut]);
    two.extend(gzip(&ALL_DIRECTIVES.as_bytes()[cut..]));
    let gz2 = dir.join("two.PBRT.GZ");
    std::fs::write(&gz2, two).unwrap();

    let mut a = Recorder::default();
    parse_file(&mut a, &plain, Some(&dir)).unwrap();
    for path in [&gz, &gz2] {
        let mut b = Recorder::default();
        parse_file(&mut b, path, Some(&dir)).unwrap();
        assert_eq!(a.calls, b.calls, "{}", path.display());
        let la: Vec<_> = a.locs.iter().map(|l| l.as_ref().map(|l| (l.line, l.column))).collect();
        let lb: Vec<_> = b.locs.iter().map(|l| l.as_ref().map(|l| (l.line, l.column))).collect();
        assert_eq!(la, lb);
        assert_eq!(&*b.locs[0].as_ref().unwrap().file, &*path.to_string_lossy());
    }
    // Corrupt data (here a wrong CRC in the trailer): pbrt-v4's message.
    let bad = dir.join("bad.pbrt.gz");
    let mut bytes = gzip(ALL_DIRECTIVES.as_bytes());
    let n = bytes.len();
    bytes[n - 8] ^= 0x5a;
    std::fs::write(&bad, bytes).unwrap();
    let e = parse_file(&mut Recorder::default(), &bad, None).unwrap_err();
    assert_eq!(e.message, format!("{}: invalid or corrupt compressed data", bad.display()));
}

#[test]
fn include_is_relative_to_the_command_line_file() {
    let dir = temp_dir("include");
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    let main = dir.join("main.pbrt");
    std::fs::write(&main, "Identity\nInclude \"sub/a.pbrt\"\nInclude \"tail.pbrt\"\nScale 1 2 3\n").unwrap();
    // "b.pbrt.gz" is looked up next to main.pbrt, not next to sub/a.pbrt;
    // the parameter list begun in b continues in a, as in pbrt-v4.
    std::fs::write(dir.join("sub/a.pbrt"), "Translate 1 1 1\nInclude \"b.pbrt.gz\"\n[ 3 ]\n").unwrap();
    std::fs::write(dir.join("b.pbrt.gz"), gzip(b"ReverseOrientation\nShape \"sphere\" \"float radius\"")).unwrap();
    std::fs::write(dir.join("sub/b.pbrt.gz"), gzip(b"Unknown")).unwrap();
    std::fs::write(dir.join("tail.pbrt"), "Import \"sub/a.pbrt\"").unwrap();
    let mut r = Recorder::default();
    parse_files(&mut r, &[main.to_string_lossy().into_owned()]).unwrap();
    let imported = dir.join("sub/a.pbrt").to_string_lossy().into_owned();
    assert_eq!(
        r.calls,
        [
            Call::SearchDir(Some(dir.to_path_buf())),
            Call::Plain("Identity"),
            Call::Floats("Translate", vec![1.0; 3]),
            Call::Plain("ReverseOrientation"),
            Call::Params("Shape", "sphere".into(), vec![floats("float", "radius", &[3.0])]),
            Call::Import(imported),
            Call::Floats("Scale", vec![1.0, 2.0, 3.0]),
            Call::End,
        ]
    );
    // Each call is located in its own file.
    let file_of = |i: usize| r.locs[i].as_ref().unwrap().file.to_string();
    assert!(file_of(2).ends_with("a.pbrt"));
    assert!(file_of(3).ends_with("b.pbrt.gz"));
    assert!(file_of(4).ends_with("b.pbrt.gz"));
    assert!(file_of(5).ends_with("tail.pbrt"));
    assert!(file_of(6).ends_with("main.pbrt"));
    // When formatting, Include and Import are reported as written.
    let mut f = Recorder::formatting();
    parse_file(&mut f, &main, Some(&dir)).unwrap();
    assert_eq!(
        f.calls,
        [
            Call::Plain("Identity"),
            Call::Include("sub/a.pbrt".into()),
            Call::Include("tail.pbrt".into()),
            Call::Floats("Scale", vec![1.0, 2.0, 3.0])
        ]
    );
}

#[test]
fn include_errors() {
    let dir = temp_dir("cycle");
    std::fs::write(dir.join("a.pbrt"), "Identity\nInclude \"b.pbrt\"\n").unwrap();
    std::fs::write(dir.join("b.pbrt"), "Include \"a.pbrt\"\n").unwrap();
    let mut r = Recorder::default();
    let e = parse_files(&mut r, &[dir.join("a.pbrt").to_string_lossy().into_owned()]).unwrap_err();
    assert!(e.message.contains("Include"), "{}", e);
    assert!(e.loc.is_some());
    // A file that includes itself.
    std::fs::write(dir.join("self.pbrt"), "Include \"self.pbrt\"").unwrap();
    assert!(parse_file(&mut Recorder::default(), &dir.join("self.pbrt"), Some(&dir)).is_err());
    // Afterwards nothing is left counted as open: a normal parse works.
    parse_string(&mut Recorder::default(), "Identity").unwrap();
    // A missing include: the name as resolved (not found, so as written).
    let e =
        parse_str_no_end(&mut Recorder::default(), "\n Include \"nothere.pbrt\"", "x.pbrt", Some(&dir)).unwrap_err();
    assert_eq!(e.message, "nothere.pbrt: No such file or directory");
    assert_eq!(loc_of(&e), (2, 1));
}

#[test]
fn parse_files_sets_search_directories_and_ends_once() {
    let dir = temp_dir("files");
    std::fs::create_dir_all(dir.join("one")).unwrap();
    std::fs::create_dir_all(dir.join("two")).unwrap();
    std::fs::write(dir.join("one/s.pbrt"), "Identity").unwrap();
    std::fs::write(dir.join("two/t.pbrt"), "Import \"x.pbrt\"").unwrap();
    std::fs::write(dir.join("two/x.pbrt"), "").unwrap();
    let mut r = Recorder::default();
    let names: Vec<String> =
        [dir.join("one/s.pbrt"), dir.join("two/t.pbrt")].iter().map(|p| p.to_string_lossy().into_owned()).collect();
    parse_files(&mut r, &names).unwrap();
    assert_eq!(
        r.calls,
        [
            Call::SearchDir(Some(dir.join("one"))),
            Call::Plain("Identity"),
            Call::SearchDir(Some(dir.join("two"))),
            Call::Import(dir.join("two/x.pbrt").to_string_lossy().into_owned()),
            Call::End
        ]
    );
}

// ---------------------------------------------------------------------------
// Buffer boundaries

fn calls_with_buffer(text: &[u8], buffer: usize) -> (Vec<Call>, Vec<Option<(u32, u32)>>) {
    let mut r = Recorder::formatting();
    let t = Tokenizer::with_capacity(Box::new(std::io::Cursor::new(text.to_vec())), "b.pbrt", buffer);
    parse_tokenizer(&mut r, t, None).unwrap();
    let locs = r.locs.iter().map(|l| l.as_ref().map(|l| (l.line, l.column))).collect();
    (r.calls, locs)
}

#[test]
fn tokens_split_across_buffer_refills() {
    let mut text = String::from(ALL_DIRECTIVES);
    text.push_str("# a comment that is longer than the small buffers\r\n");
    text.push_str("Shape \"trianglemesh\" \"point3 P\" [ -0.123456 1.5e-3 2 0x1F 1234567.875 ]\n");
    text.push_str("  \"string s\" [ \"escape \\\" \\\\ \\n inside\" \"long string without escapes at all\" ]\n");
    text.push_str(&format!("Shape \"s\" \"float x\" {}\n", "1".repeat(100)));
    let reference = calls_with_buffer(text.as_bytes(), 1 << 20);
    assert!(reference.0.len() > 40);
    for buffer in 1..=17 {
        assert_eq!(calls_with_buffer(text.as_bytes(), buffer), reference, "buffer {}", buffer);
    }
}

// ---------------------------------------------------------------------------
// Hostile input: errors, never panics or hangs

#[test]
fn invalid_utf8_is_an_error() {
    let mut r = Recorder::default();
    let t = Tokenizer::from_bytes(b"Shape \"sph\xffere\"".to_vec(), "u.pbrt");
    let e = parse_tokenizer(&mut r, t, None).unwrap_err();
    assert!(e.message.contains("UTF-8"), "{}", e);
    assert_eq!(loc_of(&e), (1, 7));
    let t = Tokenizer::from_bytes(b"Shape \"s\" \"string a\" [ \"ok\" \"\xc3\x28\" ]".to_vec(), "u.pbrt");
    let e = parse_tokenizer(&mut Recorder::default(), t, None).unwrap_err();
    assert!(e.message.contains("UTF-8"), "{}", e);
    assert_eq!(loc_of(&e), (1, 29));
    let t = Tokenizer::from_bytes(b"\xff\xfe\xfd".to_vec(), "u.pbrt");
    let e = parse_tokenizer(&mut Recorder::default(), t, None).unwrap_err();
    assert!(e.message.starts_with("File is encoded with UTF-16"));
    let t = Tokenizer::from_bytes(b"Sh\xe9pe".to_vec(), "u.pbrt");
    let e = parse_tokenizer(&mut Recorder::default(), t, None).unwrap_err();
    assert_eq!(e.message, "Unknown directive: Sh\u{fffd}pe");
    // Valid UTF-8 names pass through.
    let r = parse_ok("NamedMaterial \"żółw ☃\"");
    assert_eq!(r.calls[0], Call::Named("NamedMaterial", "żółw ☃".into()));
}

#[test]
fn garbage_and_truncations_never_panic() {
    let mut rng = Rng(7);
    for size in [0usize, 1, 2, 10, 100, 1000, 10_000] {
        for _ in 0..20 {
            let bytes: Vec<u8> = (0..size).map(|_| rng.next() as u8).collect();
            for buffer in [3, 1 << 20] {
                let t = Tokenizer::with_capacity(Box::new(std::io::Cursor::new(bytes.clone())), "g", buffer);
                let _ = parse_tokenizer(&mut Recorder::default(), t, None);
                let t = Tokenizer::with_capacity(Box::new(std::io::Cursor::new(bytes.clone())), "g", buffer);
                let _ = parse_tokenizer(&mut Recorder::formatting(), t, None);
            }
        }
    }
    let text = ALL_DIRECTIVES.as_bytes();
    for cut in 0..text.len() {
        let t = Tokenizer::from_bytes(text[..cut].to_vec(), "cut");
        let _ = parse_tokenizer(&mut Recorder::default(), t, None);
    }
    // Mutations of a valid scene.
    for _ in 0..2000 {
        let mut bytes = text.to_vec();
        for _ in 0..1 + rng.below(4) {
            let i = rng.below(bytes.len() as u64) as usize;
            match rng.below(3) {
                0 => bytes[i] = rng.next() as u8,
                1 => {
                    bytes.remove(i);
                }
                _ => bytes.insert(i, b"[]\"#\\\n 0"[rng.below(8) as usize]),
            }
        }
        let t = Tokenizer::with_capacity(Box::new(std::io::Cursor::new(bytes)), "m", 1 + rng.below(40) as usize);
        let _ = parse_tokenizer(&mut Recorder::default(), t, None);
    }
}

#[test]
fn deep_brackets_and_huge_tokens() {
    let deep = "[".repeat(1_000_000);
    assert_eq!(parse_err(&format!("Shape \"s\" \"float a\" {}", deep)).message, "\"[\": expected a number");
    assert_eq!(parse_err(&deep).message, "Unknown directive: [");
    let huge = "A".repeat(5 << 20);
    let e = parse_err(&huge);
    assert!(e.message.starts_with("Unknown directive: AAAA"));
    // A huge number token read through a small buffer (the buffer grows).
    let text = format!("Translate 1{} 2 3", "0".repeat(3 << 20));
    let t = Tokenizer::with_capacity(Box::new(std::io::Cursor::new(text.into_bytes())), "h", 64);
    let mut r = Recorder::default();
    parse_tokenizer(&mut r, t, None).unwrap();
    // All digits: strtol saturates, as in pbrt-v4.
    assert_eq!(r.calls[0], Call::Floats("Translate", vec![i64::MAX as f64 as f32, 2.0, 3.0]));
    // A long string with many escapes.
    let s = format!("NamedMaterial \"{}\"", "\\\"".repeat(100_000));
    let r = parse_ok(&s);
    assert_eq!(r.calls[0], Call::Named("NamedMaterial", "\"".repeat(100_000)));
}

#[test]
fn import_is_resolved_against_the_search_directory() {
    let dir = temp_dir("import");
    std::fs::write(dir.join("geo.pbrt"), "").unwrap();
    let mut r = Recorder::default();
    parse_str_no_end(&mut r, "Import \"geo.pbrt\" Import \"absent.pbrt\"", "m.pbrt", Some(&dir)).unwrap();
    assert_eq!(
        r.calls,
        [Call::Import(dir.join("geo.pbrt").to_string_lossy().into_owned()), Call::Import("absent.pbrt".into())]
    );
    let mut f = Recorder::formatting();
    parse_str_no_end(&mut f, "Import \"geo.pbrt\"", "m.pbrt", Some(&dir)).unwrap();
    assert_eq!(f.calls, [Call::Import("geo.pbrt".into())]);
}

#[test]
fn token_kinds() {
    let mut t = Tokenizer::from_string("A \"s\" [ ] # c");
    let mut kinds = Vec::new();
    while let Some(tok) = t.next_token().unwrap() {
        kinds.push(tok.kind);
    }
    assert_eq!(kinds, [TokenKind::Word, TokenKind::String, TokenKind::Open, TokenKind::Close, TokenKind::Comment]);
}

// ---------------------------------------------------------------------------
// The bulk-number fast path agrees with the general path

/// Random number-like words: decimals of every length, exponents, signs,
/// hex, long digit strings, and near-misses that must be errors.
fn number_word(rng: &mut Rng) -> String {
    let digits = |rng: &mut Rng, n: u64| -> String { (0..n).map(|_| (b'0' + rng.below(10) as u8) as char).collect() };
    let mut w = String::new();
    match rng.below(4) {
        0 => w.push('-'),
        1 if rng.below(4) == 0 => w.push('+'),
        _ => {}
    }
    match rng.below(10) {
        0 => {
            w.push_str("0x");
            for _ in 0..1 + rng.below(20) {
                w.push(b"0123456789abcdefABCDEF"[rng.below(22) as usize] as char);
            }
        }
        1 => {
            let n = 1 + rng.below(30);
            w.push_str(&digits(rng, n));
        }
        _ => {
            let n = rng.below(12);
            w.push_str(&digits(rng, n));
            if rng.below(4) != 0 {
                w.push('.');
                let n = rng.below(14);
                w.push_str(&digits(rng, n));
            }
            if rng.below(3) == 0 {
                w.push(if rng.below(2) == 0 { 'e' } else { 'E' });
                match rng.below(3) {
                    0 => w.push('-'),
                    1 => w.push('+'),
                    _ => {}
                }
                let n = rng.below(4);
                w.push_str(&digits(rng, n));
            }
        }
    }
    if rng.below(30) == 0 || w.is_empty() {
        w.push(b"x.e-+_"[rng.below(6) as usize] as char);
    }
    w
}

fn first_floats(r: &Recorder) -> Vec<u32> {
    match &r.calls[0] {
        Call::Params(_, _, p) => p[0].floats.iter().map(|f| f.to_bits()).collect(),
        other => panic!("{:?}", other),
    }
}

#[test]
fn bulk_numbers_match_single_values() {
    let mut rng = Rng(2024);
    let words: Vec<String> = (0..20_000).map(|_| number_word(&mut rng)).collect();
    let mut good = Vec::new();
    for w in &words {
        let single = parse_string(&mut Recorder::default(), &format!("Shape \"s\" \"float a\" {}", w));
        let expected = parse_float(w.as_bytes());
        match (&single, &expected) {
            (Ok(()), Ok(_)) | (Err(_), Err(_)) => {}
            _ => panic!("{}: {:?} vs {:?}", w, single, expected),
        }
        // An independent check: Rust's correctly rounded parse, wherever
        // pbrt-v4's reading is plain decimal conversion (not strtol's
        // saturation of long digit strings, not hex).
        if let Ok(v) = expected {
            good.push(w.clone());
            let plain_digits = w.bytes().all(|c| c.is_ascii_digit());
            if !(w.contains(['x', 'X']) || plain_digits && w.len() > 15) {
                assert_eq!(v.to_bits(), w.parse::<f32>().unwrap().to_bits(), "{}", w);
            }
        }
    }
    assert!(good.len() > 15_000, "{} good words", good.len());
    // All good words in one list, read through small and large buffers.
    let text = format!("Shape \"s\" \"float a\" [ {} ]", good.join(" "));
    let expected: Vec<u32> = good.iter().map(|w| parse_float(w.as_bytes()).unwrap().to_bits()).collect();
    for buffer in [3, 16, 100, 1 << 20] {
        let t = Tokenizer::with_capacity(Box::new(std::io::Cursor::new(text.clone().into_bytes())), "n", buffer);
        let mut r = Recorder::default();
        parse_tokenizer(&mut r, t, None).unwrap();
        assert_eq!(first_floats(&r), expected, "buffer {}", buffer);
    }
    // And each bad word ends the list with the general path's message at
    // its location.
    for w in words.iter().filter(|w| parse_float(w.as_bytes()).is_err()).take(200) {
        let text = format!("Shape \"s\" \"float a\" [ 1 2.5\n  -3 {} 4 ]", w);
        let e = parse_err(&text);
        assert_eq!(e.message, parse_float(w.as_bytes()).unwrap_err(), "{}", w);
        let model = model_tokens(text.as_bytes());
        let tok = model.iter().find(|t| t.0 == w.as_bytes()).unwrap();
        assert_eq!(loc_of(&e), (tok.1, tok.2), "{}", w);
    }
}

#[test]
fn bulk_integers_match_single_values() {
    let mut rng = Rng(77);
    let mut words = Vec::new();
    for _ in 0..5000 {
        let n = 1 + rng.below(12);
        let mut w: String = (0..n).map(|_| (b'0' + rng.below(10) as u8) as char).collect();
        match rng.below(5) {
            0 => w.insert(0, '-'),
            1 => w.insert(0, '+'),
            _ => {}
        }
        words.push(w);
    }
    words.extend(
        ["2147483647", "2147483648", "-2147483647", "-2147483648", "0000000000002147483647", "-", "+"]
            .map(String::from),
    );
    for w in &words {
        let expected = parse_int(w.as_bytes());
        let text = format!("Shape \"s\" \"integer a\" [ 5 {} ]", w);
        let mut r = Recorder::default();
        match (parse_string(&mut r, &text), &expected) {
            (Ok(()), Ok(v)) => {
                let Call::Params(_, _, p) = &r.calls[0] else { panic!() };
                assert_eq!(p[0].ints, [5, *v], "{}", w);
            }
            (Err(e), Err(m)) => assert_eq!(&e.message, m, "{}", w),
            (got, _) => panic!("{}: {:?} vs {:?}", w, got, expected),
        }
        // Independent truth for in-range values: Rust's integer parse.
        if let Ok(v) = expected {
            if w.len() > 1 || w.as_bytes()[0].is_ascii_digit() {
                assert_eq!(Ok(v), w.parse::<i32>().map_err(|_| String::new()), "{}", w);
            }
        }
    }
}

#[test]
fn comments_and_errors_inside_number_lists() {
    let mut f = Recorder::formatting();
    parse_string(&mut f, "Shape \"s\" \"float a\" [ 1 2 # two\n 3 ] \"integer i\" [ 1 # one\n2 ]").unwrap();
    assert_eq!(f.calls[0], Call::Comment("# two".into()));
    assert_eq!(f.calls[1], Call::Comment("# one".into()));
    assert_eq!(
        f.calls[2],
        Call::Params("Shape", "s".into(), vec![floats("float", "a", &[1.0, 2.0, 3.0]), ints("i", &[1, 2])])
    );
    let e = parse_err("Shape \"s\" \"integer i\" [ 1 2 3.5 ]");
    assert_eq!((e.message.as_str(), loc_of(&e)), ("\".\": expected a number", (1, 31)));
    let e = parse_err("Shape \"s\" \"float f\" [ 1 2 true ]");
    assert_eq!(e.message, "true: expected floating-point value");
    let e = parse_err("Shape \"s\" \"integer f\" [ 1\n 99999999999 ]");
    assert_eq!((e.message.as_str(), loc_of(&e)), ("Numeric value too large to represent as a 32-bit integer.", (2, 1)));
}
