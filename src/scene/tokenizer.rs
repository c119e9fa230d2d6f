//! The scene-file tokenizer (spec §2.1; pbrt-v4 `parser.cpp`, class
//! `Tokenizer`) and the number readers the parser uses (`parseFloat`,
//! `parseInt` there).
//!
//! Unlike pbrt-v4, which maps or slurps the whole file, this tokenizer reads
//! through a fixed buffer ([`DEFAULT_BUFFER_SIZE`]) that is refilled as it
//! goes; a token cut by the end of the buffer is moved to its front, and the
//! buffer grows only when one token is larger than it. Plain files, `.gz`
//! files (decompressed as a stream), stdin and in-memory text all go through
//! the same path, so memory use does not depend on the size of the scene
//! text.
//!
//! Tokens are byte ranges of the buffer, valid until the next call to
//! [`Tokenizer::next_token`]. Line and column are kept as integers; a [`FileLoc`]
//! (which holds an `Arc` of the file name) is only built on request.
//! Locations follow pbrt-v4's counting: lines from 1, columns from 0 counted
//! per byte, and, like pbrt-v4's `ungetChar`, a token that ends at a
//! delimiter other than a newline leaves the column one ahead for the rest of
//! the line.
//!
//! Big scenes are mostly numbers inside `[ ... ]`; [`Tokenizer::read_numbers`]
//! reads those straight from the buffer (one pass per number, eight digits
//! at a time) and hands anything unusual back to the general path, so both
//! give the same values, errors and locations.

use std::fs::File;
use std::io::{self, Read};
use std::path::Path;
use std::sync::Arc;

use super::{FileLoc, Result, SceneError};

/// Size of the read buffer. Large enough that refills are rare, small enough
/// not to matter next to the parsed data.
pub const DEFAULT_BUFFER_SIZE: usize = 1 << 20;

/// What kind of token [`Tokenizer::next_token`] found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TokenKind {
    /// A directive name, a number, `true`/`false` or any other bare word.
    Word,
    /// A `"..."` string; its text keeps the quotes (escapes decoded).
    String,
    /// `[`
    Open,
    /// `]`
    Close,
    /// `# ...` up to (not including) the end of the line.
    Comment,
}

/// One token: its kind, where its bytes are in the tokenizer's buffer, and
/// where it starts in the file. Read its bytes with [`Tokenizer::text`]
/// before the next call to [`Tokenizer::next_token`].
#[derive(Clone, Copy, Debug)]
pub struct Token {
    pub kind: TokenKind,
    pub line: u32,
    pub column: u32,
    start: usize,
    len: usize,
    /// The text lives in the tokenizer's escape buffer, not the read buffer.
    escaped: bool,
}

/// Bytes that end a bare word (pbrt-v4: whitespace, `"`, `[`, `]`).
static WORD_END: [bool; 256] = {
    let mut t = [false; 256];
    t[b' ' as usize] = true;
    t[b'\n' as usize] = true;
    t[b'\t' as usize] = true;
    t[b'\r' as usize] = true;
    t[b'"' as usize] = true;
    t[b'[' as usize] = true;
    t[b']' as usize] = true;
    t
};

/// Bytes that stop the scan of a string body: the closing quote, an escape
/// and a raw newline (an error).
static STRING_STOP: [bool; 256] = {
    let mut t = [false; 256];
    t[b'"' as usize] = true;
    t[b'\\' as usize] = true;
    t[b'\n' as usize] = true;
    t
};

pub struct Tokenizer {
    reader: Box<dyn Read>,
    /// Decompression errors are reported as pbrt-v4 reports them.
    gzip: bool,
    at_eof: bool,
    buf: Vec<u8>,
    /// Next byte to read; `buf[pos..end]` is unread data.
    pos: usize,
    end: usize,
    /// Absolute file offset of `buf[0]`.
    base: u64,
    /// Current line (from 1), absolute offset where it starts, and the
    /// column surplus left by pbrt-v4-style ungets on this line.
    line: u32,
    line_start: u64,
    column_bias: u32,
    file: Arc<str>,
    escaped: Vec<u8>,
    checked_bom: bool,
}

/// The text of an OS error as C's `strerror` gives it (Rust appends
/// " (os error N)", which pbrt-v4's messages do not have).
pub fn os_error_text(e: &io::Error) -> String {
    let s = e.to_string();
    match s.rfind(" (os error ") {
        Some(i) => s[..i].to_string(),
        None => s,
    }
}

/// pbrt-v4's `HasExtension(name, ".gz")`: compares the end of the file's
/// extension, ignoring case (so `.tgz` counts, as it does there).
fn is_gzip_name(path: &Path) -> bool {
    match path.extension().and_then(|e| e.to_str()) {
        Some(ext) => ext.len() >= 2 && ext.as_bytes()[ext.len() - 2..].eq_ignore_ascii_case(b"gz"),
        None => false,
    }
}

impl Tokenizer {
    /// A tokenizer over any reader; `name` is the file name used in
    /// locations.
    pub fn from_reader(reader: Box<dyn Read>, name: &str) -> Tokenizer {
        Tokenizer::with_capacity(reader, name, DEFAULT_BUFFER_SIZE)
    }

    /// As [`Tokenizer::from_reader`] with a given buffer size (at least 1).
    /// Tests use tiny buffers to cut tokens at buffer boundaries.
    pub fn with_capacity(reader: Box<dyn Read>, name: &str, buffer_size: usize) -> Tokenizer {
        Tokenizer {
            reader,
            gzip: false,
            at_eof: false,
            buf: vec![0; buffer_size.max(1)],
            pos: 0,
            end: 0,
            base: 0,
            line: 1,
            line_start: 0,
            column_bias: 0,
            file: Arc::from(name),
            escaped: Vec::new(),
            checked_bom: false,
        }
    }

    /// Opens a scene file; a name ending in `gz` is decompressed as it is
    /// read. A missing file is pbrt-v4's `<file>: <strerror>` error.
    pub fn from_file(path: &Path) -> Result<Tokenizer> {
        Tokenizer::from_file_with_capacity(path, DEFAULT_BUFFER_SIZE)
    }

    pub fn from_file_with_capacity(path: &Path, buffer_size: usize) -> Result<Tokenizer> {
        let name = path.to_string_lossy();
        let file = File::open(path).map_err(|e| SceneError::msg(format!("{}: {}", name, os_error_text(&e))))?;
        if let Ok(meta) = file.metadata() {
            if meta.is_dir() {
                return Err(SceneError::msg(format!("{}: Is a directory", name)));
            }
        }
        let gzip = is_gzip_name(path);
        // A small plain file needs no more buffer than its size (scenes
        // with many small Includes stay small).
        let buffer_size = match file.metadata() {
            Ok(meta) if !gzip && meta.len() < buffer_size as u64 => (meta.len() as usize + 1).max(16).min(buffer_size),
            _ => buffer_size,
        };
        let reader: Box<dyn Read> =
            if gzip { Box::new(flate2::read::MultiGzDecoder::new(io::BufReader::new(file))) } else { Box::new(file) };
        let mut t = Tokenizer::with_capacity(reader, &name, buffer_size);
        t.gzip = gzip;
        Ok(t)
    }

    /// Standard input, read as a stream, named `<stdin>` as in pbrt-v4.
    pub fn from_stdin() -> Tokenizer {
        Tokenizer::from_reader(Box::new(io::stdin()), "<stdin>")
    }

    /// In-memory text, named `<stdin>` as pbrt-v4's `CreateFromString` does.
    pub fn from_string(text: &str) -> Tokenizer {
        Tokenizer::from_bytes(text.as_bytes().to_vec(), "<stdin>")
    }

    /// In-memory bytes with the given name.
    pub fn from_bytes(bytes: Vec<u8>, name: &str) -> Tokenizer {
        let size = bytes.len().saturating_add(1).min(DEFAULT_BUFFER_SIZE);
        Tokenizer::with_capacity(Box::new(io::Cursor::new(bytes)), name, size)
    }

    /// The name used in locations.
    pub fn file_name(&self) -> &Arc<str> {
        &self.file
    }

    /// The bytes of `t` (with quotes for strings, escapes decoded). Only
    /// meaningful for the token most recently returned by [`Tokenizer::next_token`].
    #[inline]
    pub fn text(&self, t: &Token) -> &[u8] {
        let src: &[u8] = if t.escaped { &self.escaped } else { &self.buf };
        src.get(t.start..t.start.saturating_add(t.len)).unwrap_or(&[])
    }

    /// The location of `t`.
    pub fn loc(&self, t: &Token) -> FileLoc {
        FileLoc::new(self.file.clone(), t.line, t.column)
    }

    /// The location where the file starts (for whole-file errors).
    fn start_loc(&self) -> FileLoc {
        FileLoc::new(self.file.clone(), 1, 0)
    }

    fn read_error(&self, e: &io::Error) -> SceneError {
        if self.gzip {
            SceneError::msg(format!("{}: invalid or corrupt compressed data", self.file))
        } else {
            SceneError::msg(format!("{}: {}", self.file, os_error_text(e)))
        }
    }

    /// Makes more bytes available after `end`, first moving `buf[keep..end]`
    /// to the front (and growing the buffer if that fills it). Returns the
    /// amount every index ≥ `keep` moved down by, and whether any byte was
    /// added (false at end of input). `pos` is adjusted here; callers adjust
    /// their own indices.
    fn refill(&mut self, keep: usize) -> Result<(usize, bool)> {
        if self.at_eof {
            return Ok((0, false));
        }
        let keep = keep.min(self.end);
        if keep > 0 {
            self.buf.copy_within(keep..self.end, 0);
            self.end -= keep;
            self.pos = self.pos.saturating_sub(keep);
            self.base += keep as u64;
        }
        if self.end == self.buf.len() {
            let grown = self.buf.len().saturating_mul(2).max(16);
            self.buf.resize(grown, 0);
        }
        loop {
            match self.reader.read(&mut self.buf[self.end..]) {
                Ok(0) => {
                    self.at_eof = true;
                    return Ok((keep, false));
                }
                Ok(n) => {
                    self.end += n.min(self.buf.len() - self.end);
                    return Ok((keep, true));
                }
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(self.read_error(&e)),
            }
        }
    }

    /// pbrt-v4's `CheckUTF`: a UTF-16 byte-order mark is an error.
    fn check_bom(&mut self) -> Result<()> {
        self.checked_bom = true;
        while self.end - self.pos < 2 {
            let (_, more) = self.refill(self.pos)?;
            if !more {
                break;
            }
        }
        let b = &self.buf[self.pos..self.end];
        if b.len() >= 2 && ((b[0] == 0xfe && b[1] == 0xff) || (b[0] == 0xff && b[1] == 0xfe)) {
            return Err(SceneError::at(
                &self.start_loc(),
                "File is encoded with UTF-16, which is not currently supported by pbrt \
                 (https://github.com/mmp/pbrt-v4/issues/136).",
            ));
        }
        Ok(())
    }

    #[inline]
    fn column_at(&self, index: usize) -> u32 {
        let offset = (self.base + index as u64).saturating_sub(self.line_start);
        u32::try_from(offset).unwrap_or(u32::MAX).saturating_add(self.column_bias)
    }

    #[inline]
    fn new_line_at(&mut self, index_after_newline: usize) {
        self.line = self.line.saturating_add(1);
        self.line_start = self.base + index_after_newline as u64;
        self.column_bias = 0;
    }

    /// The next token, `None` at end of input. Errors are pbrt-v4's
    /// tokenizer errors, located at the token's start.
    pub fn next_token(&mut self) -> Result<Option<Token>> {
        if !self.checked_bom {
            self.check_bom()?;
        }
        // Skip whitespace.
        loop {
            if self.pos == self.end {
                let (_, more) = self.refill(self.pos)?;
                if !more {
                    return Ok(None);
                }
            }
            match self.buf[self.pos] {
                b' ' | b'\t' | b'\r' => self.pos += 1,
                b'\n' => {
                    self.pos += 1;
                    self.new_line_at(self.pos);
                }
                _ => break,
            }
        }
        let start = self.pos;
        let line = self.line;
        let column = self.column_at(start);
        match self.buf[start] {
            b'"' => self.scan_string(start, line, column),
            b'[' => {
                self.pos += 1;
                Ok(Some(Token { kind: TokenKind::Open, line, column, start, len: 1, escaped: false }))
            }
            b']' => {
                self.pos += 1;
                Ok(Some(Token { kind: TokenKind::Close, line, column, start, len: 1, escaped: false }))
            }
            b'#' => self.scan_comment(start, line, column),
            _ => self.scan_word(start, line, column),
        }
    }

    #[inline]
    fn scan_word(&mut self, mut start: usize, line: u32, column: u32) -> Result<Option<Token>> {
        let mut i = start + 1;
        loop {
            // The hot loop of the whole parser: numbers are words.
            while i < self.end && !WORD_END[self.buf[i] as usize] {
                i += 1;
            }
            if i < self.end {
                // pbrt-v4 reads the delimiter and ungets it without taking
                // the column back; a newline resets the column anyway.
                if self.buf[i] != b'\n' {
                    self.column_bias = self.column_bias.saturating_add(1);
                }
                break;
            }
            let (shift, more) = self.refill(start)?;
            start -= shift;
            i -= shift;
            if !more {
                break;
            }
        }
        self.pos = i;
        Ok(Some(Token { kind: TokenKind::Word, line, column, start, len: i - start, escaped: false }))
    }

    /// The fast path for the bulk of big scenes, the numbers inside a
    /// parameter's `[ ... ]`: reads consecutive number words straight from
    /// the buffer into `floats` (or `ints` when `integers`), with the same
    /// line/column bookkeeping as [`Tokenizer::next_token`] but no token per
    /// number. It stops, consuming nothing more, at anything that is not a
    /// plain number word: `]`, a string, a comment, `true`, or a word that
    /// does not parse (which [`Tokenizer::next_token`] then returns, so the
    /// caller reports errors exactly as on the general path).
    pub fn read_numbers(&mut self, integers: bool, floats: &mut Vec<f32>, ints: &mut Vec<i32>) -> Result<()> {
        if !self.checked_bom {
            self.check_bom()?;
        }
        loop {
            // Work on a local view of the buffered bytes (and local
            // bookkeeping) so the loop stays in registers; leave it to
            // refill at the end of the buffer.
            let buf = &self.buf[..self.end];
            let mut pos = self.pos;
            let mut line = self.line;
            let mut line_start = self.line_start;
            let mut bias = self.column_bias;
            let base = self.base;
            let stop = loop {
                while let Some(&c) = buf.get(pos) {
                    if c > b' ' {
                        break;
                    }
                    match c {
                        b' ' | b'\t' | b'\r' => pos += 1,
                        b'\n' => {
                            pos += 1;
                            line = line.saturating_add(1);
                            line_start = base + pos as u64;
                            bias = 0;
                        }
                        _ => break,
                    }
                }
                if pos == buf.len() {
                    break false;
                }
                let c = buf[pos];
                if !(c.is_ascii_digit() || c == b'-' || c == b'+' || c == b'.') {
                    break true;
                }
                // Common numbers are read and delimited in one pass.
                if integers {
                    if let Some((v, end)) = quick_int(buf, pos) {
                        ints.push(v);
                        if buf[end] != b'\n' {
                            bias = bias.saturating_add(1);
                        }
                        pos = end;
                        continue;
                    }
                } else if let Some((v, end)) = quick_float(buf, pos) {
                    floats.push(v);
                    if buf[end] != b'\n' {
                        bias = bias.saturating_add(1);
                    }
                    pos = end;
                    continue;
                }
                let mut i = pos + 1;
                while i < buf.len() && !WORD_END[buf[i] as usize] {
                    i += 1;
                }
                if i == buf.len() && !self.at_eof {
                    // The word may go on in the next read.
                    break false;
                }
                let word = &buf[pos..i];
                let ok = if integers {
                    parse_int(word).map(|v| ints.push(v)).is_ok()
                } else {
                    parse_float(word).map(|v| floats.push(v)).is_ok()
                };
                if !ok {
                    break true;
                }
                if i < buf.len() && buf[i] != b'\n' {
                    bias = bias.saturating_add(1);
                }
                pos = i;
            };
            self.pos = pos;
            self.line = line;
            self.line_start = line_start;
            self.column_bias = bias;
            if stop {
                return Ok(());
            }
            let at_eof_before = self.at_eof;
            let (_, more) = self.refill(self.pos)?;
            if !more && (at_eof_before || self.pos == self.end) {
                return Ok(());
            }
        }
    }

    fn scan_comment(&mut self, mut start: usize, line: u32, column: u32) -> Result<Option<Token>> {
        let mut i = start + 1;
        loop {
            while i < self.end && self.buf[i] != b'\n' && self.buf[i] != b'\r' {
                i += 1;
            }
            if i < self.end {
                if self.buf[i] == b'\r' {
                    self.column_bias = self.column_bias.saturating_add(1);
                }
                break;
            }
            let (shift, more) = self.refill(start)?;
            start -= shift;
            i -= shift;
            if !more {
                break;
            }
        }
        self.pos = i;
        Ok(Some(Token { kind: TokenKind::Comment, line, column, start, len: i - start, escaped: false }))
    }

    fn scan_string(&mut self, mut start: usize, line: u32, column: u32) -> Result<Option<Token>> {
        let loc = |t: &Tokenizer| FileLoc::new(t.file.clone(), line, column);
        let mut i = start + 1;
        let mut has_escape = false;
        loop {
            while i < self.end && !STRING_STOP[self.buf[i] as usize] {
                i += 1;
            }
            if i == self.end {
                let (shift, more) = self.refill(start)?;
                start -= shift;
                i -= shift;
                if !more {
                    return Err(SceneError::at(&loc(self), "premature EOF"));
                }
                continue;
            }
            match self.buf[i] {
                b'"' => {
                    i += 1;
                    break;
                }
                b'\n' => return Err(SceneError::at(&loc(self), "unterminated string")),
                _ => {
                    // A backslash: the next byte, whatever it is, belongs to
                    // the string (an escaped newline still counts a line).
                    has_escape = true;
                    i += 1;
                    if i == self.end {
                        let (shift, more) = self.refill(start)?;
                        start -= shift;
                        i -= shift;
                        if !more {
                            return Err(SceneError::at(&loc(self), "premature EOF"));
                        }
                    }
                    if self.buf[i] == b'\n' {
                        self.new_line_at(i + 1);
                    }
                    i += 1;
                }
            }
        }
        self.pos = i;
        if !has_escape {
            return Ok(Some(Token { kind: TokenKind::String, line, column, start, len: i - start, escaped: false }));
        }
        // Decode the escapes (only now, as pbrt-v4 does: an unterminated
        // string is reported before a bad escape).
        self.escaped.clear();
        let mut j = start;
        while j < i {
            let b = self.buf[j];
            if b != b'\\' {
                self.escaped.push(b);
                j += 1;
                continue;
            }
            let c = self.buf.get(j + 1).copied().unwrap_or(b'\\');
            let decoded = match c {
                b'b' => 0x08,
                b'f' => 0x0c,
                b'n' => b'\n',
                b'r' => b'\r',
                b't' => b'\t',
                b'\\' => b'\\',
                b'\'' => b'\'',
                b'"' => b'"',
                _ => {
                    let shown = char_at(&self.buf[(j + 1).min(i)..i]);
                    return Err(SceneError::at(&loc(self), format!("unexpected escaped character \"{}\"", shown)));
                }
            };
            self.escaped.push(decoded);
            j += 2;
        }
        let len = self.escaped.len();
        Ok(Some(Token { kind: TokenKind::String, line, column, start: 0, len, escaped: true }))
    }
}

/// The character that starts `bytes`, for messages that quote one
/// character (pbrt-v4 prints a raw byte with `%c`).
pub fn char_at(bytes: &[u8]) -> String {
    let n = bytes.len().min(4);
    for k in (1..=n).rev() {
        if let Ok(s) = std::str::from_utf8(&bytes[..k]) {
            if let Some(c) = s.chars().next() {
                if c.len_utf8() == k {
                    return c.to_string();
                }
            }
        }
    }
    match bytes.first() {
        Some(b) => format!("\\x{:02x}", b),
        None => String::new(),
    }
}

/// Lossy text of a token for error messages.
pub fn lossy(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// A number as pbrt-v4's `parseFloat` reads it: one digit directly; an
/// all-digit token with `strtol` (saturating at `i64::MAX`) then rounded to
/// `f32` via `f64`; anything else with double-conversion's
/// `StringToFloat(ALLOW_HEX)`, which must consume the whole token (no
/// `inf`/`nan`, no trailing junk). The error is the message pbrt-v4 prints.
#[inline]
pub fn parse_float(text: &[u8]) -> std::result::Result<f32, String> {
    match text {
        [] => Err(": expected a number".to_string()),
        [c] => {
            if c.is_ascii_digit() {
                Ok((c - b'0') as f32)
            } else {
                Err(format!("\"{}\": expected a number", char_at(text)))
            }
        }
        _ => {
            if let Some(v) = all_digits_value(text) {
                return Ok(v);
            }
            parse_decimal_or_hex(text).ok_or_else(|| format!("{}: expected a number", lossy(text)))
        }
    }
}

/// `strtol` of an all-digit token (no sign), or `None` if a byte is not a
/// digit.
#[inline]
fn all_digits_value(text: &[u8]) -> Option<f32> {
    let mut v: i64 = 0;
    for &c in text {
        let d = c.wrapping_sub(b'0');
        if d > 9 {
            return None;
        }
        v = v.saturating_mul(10).saturating_add(d as i64);
    }
    Some(v as f64 as f32)
}

#[inline]
fn parse_decimal_or_hex(text: &[u8]) -> Option<f32> {
    let (negative, body) = match text.first() {
        Some(b'-') => (true, &text[1..]),
        Some(b'+') => (false, &text[1..]),
        _ => (false, text),
    };
    match body {
        [b'0', b'x' | b'X', hex @ ..] => {
            let v = parse_hex(hex)?;
            Some(if negative { -v } else { v })
        }
        [c, ..] if c.is_ascii_digit() || *c == b'.' => {
            // fast-float's grammar is double-conversion's decimal grammar;
            // the first byte check keeps out its inf/nan spellings.
            match fast_float2::parse_partial::<f32, _>(text) {
                Ok((v, n)) if n == text.len() => Some(v),
                _ => None,
            }
        }
        _ => None,
    }
}

/// A hexadecimal integer (double-conversion `ALLOW_HEX`, no hex floats),
/// correctly rounded to `f32`.
fn parse_hex(hex: &[u8]) -> Option<f32> {
    if hex.is_empty() {
        return None;
    }
    let mut mantissa: u64 = 0;
    let mut significant = 0usize;
    let mut dropped = 0i32;
    let mut sticky = false;
    for &c in hex {
        let d = match c {
            b'0'..=b'9' => c - b'0',
            b'a'..=b'f' => c - b'a' + 10,
            b'A'..=b'F' => c - b'A' + 10,
            _ => return None,
        } as u64;
        if significant < 15 {
            mantissa = mantissa * 16 + d;
            if mantissa != 0 {
                significant += 1;
            }
        } else {
            // Beyond 60 bits only the exponent and a sticky bit matter (round
            // to odd keeps the final rounding to 24 bits correct).
            dropped = dropped.saturating_add(4);
            sticky |= d != 0;
        }
    }
    let m = if sticky { mantissa | 1 } else { mantissa };
    // `as f32` rounds correctly (the sticky bit stands for the dropped
    // tail); scaling by a power of two is exact, or overflows to infinity
    // as double-conversion does.
    let v = m as f32;
    if dropped == 0 {
        return Some(v);
    }
    Some((v as f64 * 2f64.powi(dropped)) as f32)
}

/// Exact powers of ten in `f64` (10^22 = 2^22 * 5^22 and 5^22 < 2^53).
static POW10_F64: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20,
    1e21, 1e22,
];

/// Whether `x` (an `f64` that rounded to `f`) lies exactly halfway between
/// `f` and its neighbour on `x`'s side, where a second rounding can go the
/// wrong way. The sum of two adjacent `f32`s and its half are exact in `f64`.
#[inline(always)]
fn lands_on_f32_tie(x: f64, f: f32) -> bool {
    let fd = f as f64;
    if fd == x || !f.is_finite() {
        return false;
    }
    let other = if x > fd { f.next_up() } else { f.next_down() };
    (fd + other as f64) * 0.5 == x
}

/// `m` (below 2^52) as `f64`, exactly: placed in the mantissa of 2^52,
/// which is then taken away. Unlike `m as f64` this does not depend on the
/// previous contents of the register it lands in (x86's `cvtsi2sd` keeps
/// the upper half of its target, chaining every number to the one before).
#[inline(always)]
fn exact_f64(m: u64) -> f64 {
    const TWO_52: f64 = 4_503_599_627_370_496.0;
    f64::from_bits(TWO_52.to_bits() | m) - TWO_52
}

static POW10_U64: [u64; 9] = [1, 10, 100, 1_000, 10_000, 100_000, 1_000_000, 10_000_000, 100_000_000];

/// The value of eight digits held one per byte (already minus `'0'`), the
/// first digit in the lowest byte (the SWAR combination fast-float and
/// simdjson use).
#[inline(always)]
fn eight_digits(x: u64) -> u64 {
    const MASK: u64 = 0x0000_00FF_0000_00FF;
    const MUL1: u64 = 100 + (1_000_000 << 32);
    const MUL2: u64 = 1 + (10_000 << 32);
    let v = x.wrapping_mul(10).wrapping_add(x >> 8);
    let v1 = (v & MASK).wrapping_mul(MUL1);
    let v2 = ((v >> 16) & MASK).wrapping_mul(MUL2);
    (v1.wrapping_add(v2) >> 32) as u32 as u64
}

/// Reads the decimal digits starting at `i` into `m` (`m * 10^n + digits`,
/// wrapping; callers bound the digit count) and returns the index after
/// them. Eight bytes at a time while the buffer allows.
#[inline(always)]
fn read_digits(buf: &[u8], mut i: usize, m: &mut u64) -> usize {
    while let Some(chunk) = buf.get(i..i + 8) {
        let mut bytes = [0u8; 8];
        bytes.copy_from_slice(chunk);
        // Digits become 0..=9; any other byte gets a high nibble here (a
        // carry can only spoil bytes after the first non-digit).
        let x = u64::from_le_bytes(bytes) ^ 0x3030_3030_3030_3030;
        let non_digit = (x | x.wrapping_add(0x0606_0606_0606_0606)) & 0xF0F0_F0F0_F0F0_F0F0;
        if non_digit == 0 {
            *m = m.wrapping_mul(100_000_000).wrapping_add(eight_digits(x));
            i += 8;
            continue;
        }
        let n = (non_digit.trailing_zeros() / 8) as usize;
        if n > 0 {
            // Keep the first n digits, as the last n of eight (leading zeros).
            let y = x << (8 * (8 - n));
            *m = m.wrapping_mul(POW10_U64[n]).wrapping_add(eight_digits(y));
        }
        return i + n;
    }
    while let Some(&c) = buf.get(i) {
        let d = c.wrapping_sub(b'0');
        if d > 9 {
            break;
        }
        *m = m.wrapping_mul(10).wrapping_add(d as u64);
        i += 1;
    }
    i
}

/// The one-pass reader behind [`Tokenizer::read_numbers`] for the decimal
/// numbers exporters write: `[+-]digits[.digits][e[+-]digits]` ending at a
/// delimiter inside `buf`, with at most 19 digits. When the digits are
/// below 2^52 and the power of ten at most 10^22, both are exact in `f64`,
/// so one `f64` multiplication or division rounds correctly (Clinger's fast
/// path). Rounding that `f64` to `f32` is right unless the `f64` landed
/// exactly on a halfway point between two `f32`s (the operands are not
/// `f32`s, so Figueroa's double-rounding theorem does not apply: 16-digit
/// decimals near a halfway point do land there); those rare words, and
/// other words of that shape, go to
/// [`parse_float`]; anything else (hex, junk, a word running to the end of
/// the buffer) returns `None` for the general path.
#[inline(always)]
fn quick_float(buf: &[u8], pos: usize) -> Option<(f32, usize)> {
    let len = buf.len();
    let mut i = pos;
    let negative = buf[i] == b'-';
    if negative || buf[i] == b'+' {
        i += 1;
    }
    let mut m: u64 = 0;
    let digits_start = i;
    i = read_digits(buf, i, &mut m);
    let mut digits = i - digits_start;
    let mut exponent: i32 = 0;
    if i < len && buf[i] == b'.' {
        i += 1;
        let frac_start = i;
        i = read_digits(buf, i, &mut m);
        let frac = i - frac_start;
        digits += frac;
        exponent = -(frac.min(1000) as i32);
    }
    if digits == 0 || digits > 19 {
        return None;
    }
    if i < len && (buf[i] | 0x20) == b'e' {
        i += 1;
        let mut negative_exp = false;
        if i < len && (buf[i] == b'-' || buf[i] == b'+') {
            negative_exp = buf[i] == b'-';
            i += 1;
        }
        let exp_start = i;
        let mut e: i32 = 0;
        while i < len {
            let d = buf[i].wrapping_sub(b'0');
            if d > 9 {
                break;
            }
            e = e.saturating_mul(10).saturating_add(d as i32);
            i += 1;
        }
        if i == exp_start {
            return None;
        }
        exponent = exponent.saturating_add(if negative_exp { -e } else { e });
    }
    if i == len || !WORD_END[buf[i] as usize] {
        return None;
    }
    if m >= 1 << 52 || !(-22..=22).contains(&exponent) {
        return parse_float(&buf[pos..i]).ok().map(|v| (v, i));
    }
    let x = exact_f64(m);
    let q = if exponent < 0 { x / POW10_F64[(-exponent) as usize] } else { x * POW10_F64[exponent as usize] };
    let v = q as f32;
    if lands_on_f32_tie(q, v) {
        // Rounded twice, the value may have been pushed onto a halfway point
        // it was not on; only the exact parse can tell which way it goes.
        return parse_float(&buf[pos..i]).ok().map(|v| (v, i));
    }
    Some((if negative { -v } else { v }, i))
}

/// The one-pass reader for `integer` values: `[+-]digits` ending at a
/// delimiter inside `buf` and within `i32` (as [`parse_int`] reads it);
/// anything else returns `None` for the general path.
#[inline(always)]
fn quick_int(buf: &[u8], pos: usize) -> Option<(i32, usize)> {
    let len = buf.len();
    let mut i = pos;
    let negative = buf[i] == b'-';
    if negative || buf[i] == b'+' {
        i += 1;
    }
    let start = i;
    let mut m: u64 = 0;
    i = read_digits(buf, i, &mut m);
    // More than 10 digits may have wrapped; leave those to `parse_int`.
    if i == start || i - start > 10 || m > i32::MAX as u64 || i == len || !WORD_END[buf[i] as usize] {
        return None;
    }
    let v = m as i64;
    Some((if negative { -(v as i32) } else { v as i32 }, i))
}

/// pbrt-v4's strict `parseInt` for `integer` parameters: optional sign, then
/// digits only; more than `INT_MAX` is fatal (so is `-2147483648`, as there).
#[inline]
pub fn parse_int(text: &[u8]) -> std::result::Result<i32, String> {
    let (negative, digits) = match text.first() {
        Some(b'-') => (true, &text[1..]),
        Some(b'+') => (false, &text[1..]),
        _ => (false, text),
    };
    let mut v: i64 = 0;
    for (k, &c) in digits.iter().enumerate() {
        let d = c.wrapping_sub(b'0');
        if d > 9 {
            return Err(format!("\"{}\": expected a number", char_at(&digits[k..])));
        }
        v = v * 10 + d as i64;
        if v > i32::MAX as i64 {
            return Err("Numeric value too large to represent as a 32-bit integer.".to_string());
        }
    }
    Ok(if negative { -(v as i32) } else { v as i32 })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The `f64` fast path of `quick_float` against Rust's correctly
    /// rounded parse, on the words where double rounding could show: up to
    /// 16 significant digits, f32 halfway points, powers up to 10^±22.
    #[test]
    fn quick_float_rounds_correctly() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut words: Vec<String> = vec![
            "16777217".into(),
            "16777219".into(),
            "-16777217.0".into(),
            "0.1".into(),
            "4503599627370495".into(),
            "4503599627370496".into(),
            "9007199254740993".into(),
            "3.4028235e38".into(),
            "1e-22".into(),
            "1e22".into(),
        ];
        for _ in 0..200_000 {
            let digits = 1 + next() % 16;
            let mut w = String::new();
            if next() % 2 == 0 {
                w.push('-');
            }
            let mut d: String = (0..digits).map(|_| (b'0' + (next() % 10) as u8) as char).collect();
            let dot = (next() % (digits + 1)) as usize;
            d.insert(dot, '.');
            w.push_str(&d);
            if next() % 3 == 0 {
                w.push_str(&format!("e{}", (next() % 31) as i64 - 15));
            }
            words.push(w);
        }
        // 16-digit decimals nearest to f32 halfway points: without the tie
        // check about one in nine of these came out one ulp off.
        for _ in 0..50_000 {
            let f = f32::from_bits(0x3400_0000 + (next() % 0x1800_0000) as u32);
            let mid = (f as f64 + f.next_up() as f64) * 0.5;
            words.push(format!("{:.15e}", mid));
        }
        for w in &words {
            let text = format!("{} ", w);
            let (v, end) = quick_float(text.as_bytes(), 0).unwrap_or_else(|| panic!("{}", w));
            assert_eq!(end, w.len(), "{}", w);
            assert_eq!(v.to_bits(), w.parse::<f32>().unwrap().to_bits(), "{}", w);
        }
    }

    #[test]
    fn hex_rounding() {
        assert_eq!(parse_float(b"0x10"), Ok(16.0));
        assert_eq!(parse_float(b"-0x10"), Ok(-16.0));
        assert_eq!(parse_float(b"0xFFFFFFFF"), Ok(4294967296.0));
        // 2^24 + 1 rounds to even.
        assert_eq!(parse_float(b"0x1000001"), Ok(16777216.0));
        assert_eq!(parse_float(b"0x1000003"), Ok(16777220.0));
        // 2^64 + 1, beyond the 15 kept digits.
        assert_eq!(parse_float(b"0x10000000000000001"), Ok(18446744073709551616.0));
        assert!(parse_float(b"0x").is_err());
        assert!(parse_float(b"0x1g").is_err());
        assert!(parse_float(b"0x1p3").is_err());
    }
}
