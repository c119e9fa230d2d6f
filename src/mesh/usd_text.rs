//! The text form of USD (`.usda`) as a flat list of prim specs: the
//! grammar subset that usd-core writes for stages of meshes and transforms
//! (the grammar is Pixar's `sdf/textFileFormat.yy`; this is our own
//! reading of it).
//!
//! What is understood:
//! * the `#usda 1.0` header and the layer's metadata block (`upAxis`,
//!   `metersPerUnit`; everything else is skipped; `subLayers` is refused);
//! * `def`, `over` and `class` prims with an optional type name and a
//!   metadata block (`active` is read; the composition arcs `references`,
//!   `payload`, `inherits`, `specializes` are refused, since their content
//!   lives elsewhere), nested to any depth;
//! * attribute declarations `[custom] [uniform|varying|config] type[[]]
//!   name [= value] [( metadata )]`, where a value is a number, string,
//!   token, path `<...>`, asset `@...@`, tuple `(...)`, list `[...]` or
//!   dictionary `{...}` (skipped); `interpolation` is read from an
//!   attribute's metadata; `name.timeSamples = {...}` and `.spline` mark the
//!   attribute as animated (whoever needs its value refuses it then),
//!   `.connect` is skipped;
//! * `rel` declarations and `reorder` statements (skipped);
//! * `variantSet` blocks are refused.
//!
//! Prims are kept in document order with their parent's index, so the
//! nesting is walked with an explicit stack (no recursion driven by the
//! input); only value nesting recurses, capped at [`MAX_VALUE_DEPTH`].

use std::fmt;

/// Deepest nesting of tuples and lists accepted in one value.
pub(crate) const MAX_VALUE_DEPTH: usize = 16;

/// A parse failure at a line of the file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) struct ParseError {
    pub line: u32,
    pub msg: String,
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "line {}: {}", self.line, self.msg)
    }
}

type PResult<T> = Result<T, ParseError>;

/// One token of the text.
#[derive(Clone, Debug, PartialEq)]
enum Tok<'a> {
    /// Identifiers, keywords and namespaced property names (`primvars:st`,
    /// `xformOp:translate.timeSamples`).
    Ident(&'a str),
    /// A number as written (parsed later at the precision its type asks).
    Num(&'a str),
    Str(String),
    Asset(String),
    /// A path between `<` and `>`.
    PathRef(&'a str),
    Punct(u8),
}

impl Tok<'_> {
    fn describe(&self) -> String {
        match self {
            Tok::Ident(s) => format!("'{s}'"),
            Tok::Num(s) => format!("number {s}"),
            Tok::Str(s) => format!("string \"{s}\""),
            Tok::Asset(s) => format!("asset @{s}@"),
            Tok::PathRef(s) => format!("path <{s}>"),
            Tok::Punct(c) => format!("'{}'", *c as char),
        }
    }
}

/// Splits the text into tokens, one token of look-ahead.
struct Lexer<'a> {
    src: &'a str,
    pos: usize,
    line: u32,
    peeked: Option<(Option<Tok<'a>>, u32)>,
}

impl<'a> Lexer<'a> {
    fn new(src: &'a str) -> Lexer<'a> {
        Lexer { src, pos: 0, line: 1, peeked: None }
    }

    fn err<T>(&self, line: u32, msg: impl Into<String>) -> PResult<T> {
        Err(ParseError { line, msg: msg.into() })
    }

    /// The line of the next token.
    fn line(&mut self) -> PResult<u32> {
        self.fill()?;
        Ok(self.peeked.as_ref().map_or(self.line, |p| p.1))
    }

    fn fill(&mut self) -> PResult<()> {
        if self.peeked.is_none() {
            let t = self.lex()?;
            self.peeked = Some(t);
        }
        Ok(())
    }

    fn peek(&mut self) -> PResult<Option<&Tok<'a>>> {
        self.fill()?;
        Ok(self.peeked.as_ref().and_then(|p| p.0.as_ref()))
    }

    fn next(&mut self) -> PResult<Option<Tok<'a>>> {
        self.fill()?;
        Ok(self.peeked.take().and_then(|p| p.0))
    }

    fn peek_is(&mut self, c: u8) -> PResult<bool> {
        Ok(matches!(self.peek()?, Some(Tok::Punct(p)) if *p == c))
    }

    /// The next token, which must exist.
    fn expect_any(&mut self, what: &str) -> PResult<Tok<'a>> {
        let line = self.line()?;
        match self.next()? {
            Some(t) => Ok(t),
            None => self.err(line, format!("unexpected end of file, expected {what}")),
        }
    }

    fn expect_punct(&mut self, c: u8) -> PResult<()> {
        let line = self.line()?;
        match self.expect_any(&format!("'{}'", c as char))? {
            Tok::Punct(p) if p == c => Ok(()),
            t => self.err(line, format!("expected '{}', found {}", c as char, t.describe())),
        }
    }

    fn expect_ident(&mut self, what: &str) -> PResult<&'a str> {
        let line = self.line()?;
        match self.expect_any(what)? {
            Tok::Ident(s) => Ok(s),
            t => self.err(line, format!("expected {what}, found {}", t.describe())),
        }
    }

    fn bytes(&self) -> &'a [u8] {
        self.src.as_bytes()
    }

    fn skip_space(&mut self) {
        let b = self.bytes();
        while self.pos < b.len() {
            match b[self.pos] {
                b'\n' => {
                    self.line += 1;
                    self.pos += 1;
                }
                b' ' | b'\t' | b'\r' => self.pos += 1,
                b'#' => {
                    while self.pos < b.len() && b[self.pos] != b'\n' {
                        self.pos += 1;
                    }
                }
                _ => break,
            }
        }
    }

    fn lex(&mut self) -> PResult<(Option<Tok<'a>>, u32)> {
        self.skip_space();
        let line = self.line;
        let b = self.bytes();
        let Some(&c) = b.get(self.pos) else { return Ok((None, line)) };
        let next = b.get(self.pos + 1).copied().unwrap_or(0);
        let tok = if c.is_ascii_alphabetic() || c == b'_' {
            Tok::Ident(self.take_while(|c| c.is_ascii_alphanumeric() || matches!(c, b'_' | b':' | b'.')))
        } else if c.is_ascii_digit()
            || (c == b'.' && next.is_ascii_digit())
            || (matches!(c, b'-' | b'+') && (next.is_ascii_alphanumeric() || next == b'.'))
        {
            self.lex_number()
        } else {
            match c {
                b'"' | b'\'' => Tok::Str(self.lex_string(c)?),
                b'@' => Tok::Asset(self.lex_asset()?),
                b'<' => {
                    self.pos += 1;
                    let s = self.take_while(|c| c != b'>' && c != b'\n');
                    if self.bytes().get(self.pos) != Some(&b'>') {
                        return self.err(line, "path '<' not closed by '>' on the same line");
                    }
                    self.pos += 1;
                    Tok::PathRef(s)
                }
                b'(' | b')' | b'[' | b']' | b'{' | b'}' | b'=' | b',' | b';' | b':' | b'&' => {
                    self.pos += 1;
                    Tok::Punct(c)
                }
                _ => {
                    let ch = self.src[self.pos..].chars().next().unwrap_or('?');
                    return self.err(line, format!("unexpected character '{ch}'"));
                }
            }
        };
        Ok((Some(tok), line))
    }

    fn take_while(&mut self, f: impl Fn(u8) -> bool) -> &'a str {
        let start = self.pos;
        let b = self.bytes();
        while self.pos < b.len() && f(b[self.pos]) {
            self.pos += 1;
        }
        &self.src[start..self.pos]
    }

    /// A number: optional sign, then digits with `.` and an exponent, or a
    /// word (`inf`, `nan`), checked when the value is converted.
    fn lex_number(&mut self) -> Tok<'a> {
        let start = self.pos;
        let b = self.bytes();
        if matches!(b[self.pos], b'-' | b'+') {
            self.pos += 1;
        }
        if b.get(self.pos).is_some_and(|c| c.is_ascii_alphabetic()) {
            self.take_while(|c| c.is_ascii_alphabetic());
        } else {
            let mut prev = 0u8;
            while let Some(&c) = b.get(self.pos) {
                let ok = c.is_ascii_digit()
                    || c == b'.'
                    || c == b'e'
                    || c == b'E'
                    || (matches!(c, b'-' | b'+') && matches!(prev, b'e' | b'E'));
                if !ok {
                    break;
                }
                prev = c;
                self.pos += 1;
            }
        }
        Tok::Num(&self.src[start..self.pos])
    }

    /// A quoted string, single or triple quoted, with C escapes.
    fn lex_string(&mut self, q: u8) -> PResult<String> {
        let line = self.line;
        let b = self.bytes();
        let triple = b.get(self.pos + 1) == Some(&q) && b.get(self.pos + 2) == Some(&q);
        self.pos += if triple { 3 } else { 1 };
        let mut out = Vec::new();
        loop {
            let Some(&c) = b.get(self.pos) else {
                return self.err(line, "string not closed before the end of the file");
            };
            if c == q && (!triple || (b.get(self.pos + 1) == Some(&q) && b.get(self.pos + 2) == Some(&q))) {
                self.pos += if triple { 3 } else { 1 };
                break;
            }
            if c == b'\n' {
                if !triple {
                    return self.err(line, "string not closed on its line");
                }
                self.line += 1;
            }
            if c == b'\\' && self.pos + 1 < b.len() {
                let e = b[self.pos + 1];
                out.push(match e {
                    b'n' => b'\n',
                    b't' => b'\t',
                    b'r' => b'\r',
                    _ => e,
                });
                self.pos += 2;
                continue;
            }
            out.push(c);
            self.pos += 1;
        }
        Ok(String::from_utf8_lossy(&out).into_owned())
    }

    /// `@path@` or `@@@path@@@`.
    fn lex_asset(&mut self) -> PResult<String> {
        let line = self.line;
        let rest = &self.src[self.pos..];
        let (open, close) = if rest.starts_with("@@@") { (3, "@@@") } else { (1, "@") };
        match rest[open..].find(close) {
            Some(end) if !rest[open..open + end].contains('\n') => {
                self.pos += open + end + close.len();
                Ok(rest[open..open + end].to_string())
            }
            _ => self.err(line, "asset path '@' not closed on its line"),
        }
    }
}

/// A parsed value.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum Value<'a> {
    Num(&'a str),
    Str(String),
    /// A bare word: a token-valued keyword (`None`, `true`, `inf`, ...).
    Ident(&'a str),
    Path(&'a str),
    Asset(String),
    Tuple(Vec<Value<'a>>),
    List(Vec<Value<'a>>),
    /// A dictionary or time-sample block, skipped.
    Dict,
}

/// How a prim spec is introduced.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Specifier {
    Def,
    Over,
    Class,
}

/// An attribute of a prim.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Attr<'a> {
    /// Property name without a `.timeSamples`-like suffix.
    pub name: &'a str,
    /// Value type name without `[]` (`point3f`, `token`, ...).
    pub type_name: &'a str,
    pub array: bool,
    /// The default value; `None` when not authored or authored as `None`.
    pub value: Option<Value<'a>>,
    /// `interpolation` metadata.
    pub interpolation: Option<String>,
    /// Whether time samples or a spline are authored.
    pub animated: bool,
    pub line: u32,
}

/// One prim spec.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Prim<'a> {
    pub specifier: Specifier,
    /// Type name; empty for a typeless prim.
    pub type_name: &'a str,
    pub name: String,
    /// Index of the parent prim in [`Layer::prims`]; `None` at the root.
    pub parent: Option<usize>,
    pub active: bool,
    pub attrs: Vec<Attr<'a>>,
    pub line: u32,
}

impl<'a> Prim<'a> {
    /// The attribute called `name`, if declared.
    pub fn attr(&self, name: &str) -> Option<&Attr<'a>> {
        self.attrs.iter().find(|a| a.name == name)
    }
}

/// A whole layer.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Layer<'a> {
    pub up_axis: Option<String>,
    pub meters_per_unit: Option<f64>,
    /// Prim specs in document order (a parent before its children).
    pub prims: Vec<Prim<'a>>,
}

/// Parses a `.usda` text.
pub(crate) fn parse_layer(src: &str) -> PResult<Layer<'_>> {
    if !src.starts_with("#usda") {
        return Err(ParseError { line: 1, msg: "not a text USD file: it does not start with '#usda 1.0'".into() });
    }
    let mut lx = Lexer::new(src);
    let mut layer = Layer::default();
    if lx.peek_is(b'(')? {
        lx.next()?;
        read_layer_metadata(&mut lx, &mut layer)?;
    }
    // Indices of the prims whose bodies are open, innermost last.
    let mut open: Vec<usize> = Vec::new();
    loop {
        let line = lx.line()?;
        let Some(tok) = lx.next()? else {
            if let Some(&i) = open.last() {
                return lx.err(line, format!("prim \"{}\" (line {}) is not closed by '}}'", layer.prims[i].name, layer.prims[i].line));
            }
            return Ok(layer);
        };
        match tok {
            Tok::Punct(b'}') if !open.is_empty() => {
                open.pop();
            }
            Tok::Punct(b';') => {}
            Tok::Ident(kw @ ("def" | "over" | "class")) => {
                let prim = read_prim_header(&mut lx, kw, open.last().copied(), line)?;
                layer.prims.push(prim);
                open.push(layer.prims.len() - 1);
            }
            Tok::Ident(word) if !open.is_empty() => {
                let i = *open.last().unwrap_or(&0);
                read_prim_statement(&mut lx, word, &mut layer.prims[i], line)?;
            }
            t => {
                let where_ = if open.is_empty() { "at the top level" } else { "in a prim" };
                return lx.err(line, format!("unexpected {} {where_}", t.describe()));
            }
        }
    }
}

/// The layer metadata after its `(`: `upAxis`, `metersPerUnit`; refuses
/// `subLayers`.
fn read_layer_metadata(lx: &mut Lexer<'_>, layer: &mut Layer<'_>) -> PResult<()> {
    for (key, value, line) in read_metadata(lx)? {
        match (key, value) {
            ("upAxis", Value::Str(s)) => layer.up_axis = Some(s),
            ("metersPerUnit", Value::Num(n)) => match n.parse::<f64>() {
                Ok(v) if v.is_finite() && v > 0.0 => layer.meters_per_unit = Some(v),
                _ => return lx.err(line, format!("metersPerUnit {n} is not a positive number")),
            },
            ("subLayers", Value::List(l)) if !l.is_empty() => {
                return lx.err(line, "subLayers are not supported (only one layer is read)");
            }
            _ => {}
        }
    }
    Ok(())
}

/// Entries `[listop] key = value` of a metadata block up to its `)` (the
/// `(` already read), with the line of each; bare doc strings are skipped.
fn read_metadata<'a>(lx: &mut Lexer<'a>) -> PResult<Vec<(&'a str, Value<'a>, u32)>> {
    let mut out = Vec::new();
    loop {
        let line = lx.line()?;
        match lx.expect_any("')' closing the metadata")? {
            Tok::Punct(b')') => return Ok(out),
            Tok::Punct(b';') | Tok::Str(_) => {}
            Tok::Ident(word) => {
                let key = match word {
                    "prepend" | "append" | "add" | "delete" | "reorder" => lx.expect_ident("a metadata name")?,
                    _ => word,
                };
                lx.expect_punct(b'=')?;
                let value = read_value(lx, 0)?;
                out.push((key, value, line));
            }
            t => return lx.err(line, format!("unexpected {} in metadata", t.describe())),
        }
    }
}

/// `def|over|class [Type] "name" [( metadata )] {`, the keyword read.
fn read_prim_header<'a>(lx: &mut Lexer<'a>, kw: &str, parent: Option<usize>, line: u32) -> PResult<Prim<'a>> {
    let specifier = match kw {
        "def" => Specifier::Def,
        "over" => Specifier::Over,
        _ => Specifier::Class,
    };
    let mut type_name = "";
    if let Some(Tok::Ident(t)) = lx.peek()? {
        type_name = t;
        lx.next()?;
    }
    let name = match lx.expect_any("a prim name")? {
        Tok::Str(s) => s,
        t => return lx.err(line, format!("expected a quoted prim name, found {}", t.describe())),
    };
    let mut prim = Prim { specifier, type_name, name, parent, active: true, attrs: Vec::new(), line };
    if lx.peek_is(b'(')? {
        lx.next()?;
        for (key, value, mline) in read_metadata(lx)? {
            match key {
                "active" => prim.active = !matches!(value, Value::Ident("false") | Value::Num("0")),
                "references" | "payload" | "inherits" | "specializes"
                    if !matches!(value, Value::Ident("None")) && value != Value::List(Vec::new()) =>
                {
                    return lx.err(mline, format!("prim \"{}\" uses {key}, which this reader does not compose", prim.name));
                }
                _ => {}
            }
        }
    }
    lx.expect_punct(b'{')?;
    Ok(prim)
}

/// One statement inside a prim body that starts with `word`: a property,
/// `rel`, or `reorder`.
fn read_prim_statement<'a>(lx: &mut Lexer<'a>, word: &'a str, prim: &mut Prim<'a>, line: u32) -> PResult<()> {
    let mut word = word;
    match word {
        "variantSet" => return lx.err(line, format!("prim \"{}\" has a variantSet, which is not supported", prim.name)),
        "reorder" => {
            lx.expect_ident("'nameChildren' or 'properties'")?;
            lx.expect_punct(b'=')?;
            read_value(lx, 0)?;
            return Ok(());
        }
        _ => {}
    }
    while matches!(word, "custom" | "uniform" | "varying" | "config") {
        word = lx.expect_ident("a property type")?;
    }
    if word == "rel" {
        lx.expect_ident("a relationship name")?;
        skip_assignment_and_metadata(lx)?;
        return Ok(());
    }
    let type_name = word;
    let mut array = false;
    if lx.peek_is(b'[')? {
        lx.next()?;
        lx.expect_punct(b']')?;
        array = true;
    }
    let full = lx.expect_ident("an attribute name")?;
    let (name, suffix) = match full.split_once('.') {
        Some((n, s)) => (n, Some(s)),
        None => (full, None),
    };
    let mut value = None;
    if lx.peek_is(b'=')? {
        lx.next()?;
        value = Some(read_value(lx, 0)?);
    }
    let mut interpolation = None;
    if lx.peek_is(b'(')? {
        lx.next()?;
        for (key, v, _) in read_metadata(lx)? {
            if let ("interpolation", Value::Str(s)) = (key, v) {
                interpolation = Some(s);
            }
        }
    }
    let animated = match suffix {
        None => false,
        Some("timeSamples" | "spline") => true,
        Some("connect") => return Ok(()),
        Some(s) => return lx.err(line, format!("unknown attribute field '.{s}' on '{name}'")),
    };
    let value = if animated { None } else { value.filter(|v| *v != Value::Ident("None")) };
    if let Some(a) = prim.attrs.iter_mut().find(|a| a.name == name) {
        // A second statement for the same attribute (default, then samples).
        a.animated |= animated;
        if value.is_some() {
            a.value = value;
        }
        if interpolation.is_some() {
            a.interpolation = interpolation;
        }
    } else {
        prim.attrs.push(Attr { name, type_name, array, value, interpolation, animated, line });
    }
    Ok(())
}

/// Skips `[= value] [( metadata )]`.
fn skip_assignment_and_metadata(lx: &mut Lexer<'_>) -> PResult<()> {
    if lx.peek_is(b'=')? {
        lx.next()?;
        read_value(lx, 0)?;
    }
    if lx.peek_is(b'(')? {
        lx.next()?;
        read_metadata(lx)?;
    }
    Ok(())
}

/// One value (see [`Value`]).
fn read_value<'a>(lx: &mut Lexer<'a>, depth: usize) -> PResult<Value<'a>> {
    let line = lx.line()?;
    if depth > MAX_VALUE_DEPTH {
        return lx.err(line, format!("value nested more than {MAX_VALUE_DEPTH} deep"));
    }
    Ok(match lx.expect_any("a value")? {
        Tok::Num(s) => Value::Num(s),
        Tok::Str(s) => Value::Str(s),
        Tok::Ident(s) => Value::Ident(s),
        Tok::PathRef(s) => Value::Path(s),
        Tok::Asset(s) => {
            // `@file@</prim>` and a layer offset `( offset = 1 )` may follow.
            if let Some(Tok::PathRef(_)) = lx.peek()? {
                lx.next()?;
            }
            if lx.peek_is(b'(')? {
                lx.next()?;
                read_metadata(lx)?;
            }
            Value::Asset(s)
        }
        Tok::Punct(b'(') => Value::Tuple(read_sequence(lx, b')', depth)?),
        Tok::Punct(b'[') => Value::List(read_sequence(lx, b']', depth)?),
        Tok::Punct(b'{') => {
            skip_braces(lx, line)?;
            Value::Dict
        }
        t => return lx.err(line, format!("expected a value, found {}", t.describe())),
    })
}

/// Comma-separated values up to `close` (the opening bracket read).
fn read_sequence<'a>(lx: &mut Lexer<'a>, close: u8, depth: usize) -> PResult<Vec<Value<'a>>> {
    let mut items = Vec::new();
    loop {
        if lx.peek_is(close)? {
            lx.next()?;
            return Ok(items);
        }
        items.push(read_value(lx, depth + 1)?);
        let line = lx.line()?;
        match lx.expect_any(&format!("',' or '{}'", close as char))? {
            Tok::Punct(b',') => {}
            Tok::Punct(c) if c == close => return Ok(items),
            t => return lx.err(line, format!("expected ',' or '{}', found {}", close as char, t.describe())),
        }
    }
}

/// Skips tokens up to the `}` matching an already read `{`.
fn skip_braces(lx: &mut Lexer<'_>, line: u32) -> PResult<()> {
    let mut depth = 1usize;
    while depth > 0 {
        match lx.next()? {
            Some(Tok::Punct(b'{')) => depth += 1,
            Some(Tok::Punct(b'}')) => depth -= 1,
            Some(_) => {}
            None => return lx.err(line, "'{' not closed before the end of the file"),
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nested_prims_and_attributes() {
        let src = r#"#usda 1.0
(
    doc = """multi
line"""
    upAxis = "Z"
    metersPerUnit = 0.01
    customLayerData = { string a = "}" }
)
def Xform "W" (kind = "component")
{
    double3 xformOp:translate = (1, 2, 3)
    double3 xformOp:translate.timeSamples = { 0: (1, 2, 3) }
    uniform token[] xformOpOrder = ["xformOp:translate"]
    def Mesh "m" (prepend apiSchemas = ["MaterialBindingAPI"])
    {
        point3f[] points = [(0, 0, 0), (1, -2.5e-1, 0)]
        texCoord2f[] primvars:st = [(0, 1)] (
            interpolation = "faceVarying"
        )
        rel material:binding = </W/mat>
    }
}
over "O" {}
"#;
        let l = parse_layer(src).unwrap();
        assert_eq!(l.up_axis.as_deref(), Some("Z"));
        assert_eq!(l.meters_per_unit, Some(0.01));
        assert_eq!(l.prims.len(), 3);
        assert_eq!(l.prims[1].parent, Some(0));
        assert_eq!(l.prims[2].parent, None);
        assert_eq!(l.prims[2].specifier, Specifier::Over);
        let t = l.prims[0].attr("xformOp:translate").unwrap();
        assert!(t.animated);
        assert_eq!(t.value, Some(Value::Tuple(vec![Value::Num("1"), Value::Num("2"), Value::Num("3")])));
        let st = l.prims[1].attr("primvars:st").unwrap();
        assert_eq!(st.interpolation.as_deref(), Some("faceVarying"));
        assert!(st.array);
        assert_eq!(st.type_name, "texCoord2f");
    }

    #[test]
    fn errors_name_the_line() {
        let e = parse_layer("#usda 1.0\ndef Mesh \"m\"\n{\n  int[] a = [1, 2\n}\n").unwrap_err();
        assert_eq!(e.line, 5, "{e}");
        let e = parse_layer("#usda 1.0\ndef Mesh \"m\" {\n").unwrap_err();
        assert!(e.msg.contains("not closed"), "{e}");
        let e = parse_layer("not usd").unwrap_err();
        assert!(e.msg.contains("#usda"), "{e}");
        let deep = format!("#usda 1.0\ndef \"a\" {{ int a = {}1{} }}", "(".repeat(100), ")".repeat(100));
        assert!(parse_layer(&deep).unwrap_err().msg.contains("nested"));
    }
}
