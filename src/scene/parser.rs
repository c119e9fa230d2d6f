//! The scene-file parser: tokens to [`ParserTarget`] calls (spec §2.3, §2.4;
//! pbrt-v4 `parser.cpp`: `parse`, `parseParameters`, `ParseFiles`,
//! `ParseString`).
//!
//! It owns the grammar of every directive and of parameter lists, `Include`
//! (a stack of open files, never recursion, with a cap so that a cycle ends
//! in an error) and the resolution of `Include`/`Import` names against the
//! search directory (spec §2.8). What a directive *means* (block placement,
//! graphics state, `Import`'s separate state) belongs to the target.
//!
//! Error messages are pbrt-v4's, located at the offending token.

use std::cell::Cell;
use std::path::{Path, PathBuf};

use super::tokenizer::{lossy, parse_float, parse_int, Token, TokenKind, Tokenizer};
use super::{ActiveTransform, FileLoc, ParsedParameter, ParsedParameterVector, ParserTarget, Result, SceneError};
use crate::util::file::{resolve_filename, search_directory_for};

/// The most scene files open at once on one thread (nested `Include`s, and
/// `Import`s parsed by the target through [`parse_file`]). pbrt-v4 has no
/// limit; an `Include` cycle there never ends.
pub const MAX_OPEN_FILES: usize = 100;

thread_local! {
    static OPEN_FILES: Cell<usize> = const { Cell::new(0) };
}

fn too_many_files_message() -> String {
    format!(
        "more than {} scene files open at once through Include/Import (is there an Include or Import cycle?)",
        MAX_OPEN_FILES
    )
}

/// Parses the command-line scene files in order (pbrt-v4 `ParseFiles`): an
/// empty list means stdin, and so does `"-"`. Before each named file the
/// search directory becomes that file's directory (and the target is told).
/// Calls [`ParserTarget::end_of_files`] at the end.
pub fn parse_files<T: ParserTarget>(target: &mut T, filenames: &[String]) -> Result<()> {
    if filenames.is_empty() {
        parse_tokenizer(target, Tokenizer::from_stdin(), None)?;
    } else {
        let mut search_dir: Option<PathBuf> = None;
        for name in filenames {
            if name == "-" {
                parse_tokenizer(target, Tokenizer::from_stdin(), search_dir.as_deref())?;
            } else {
                let path = Path::new(name);
                let dir = search_directory_for(path);
                target.set_search_directory(Some(&dir));
                search_dir = Some(dir);
                let t = Tokenizer::from_file(path)?;
                parse_tokenizer(target, t, search_dir.as_deref())?;
            }
        }
    }
    target.end_of_files()
}

/// Parses scene text (pbrt-v4 `ParseString`; locations name `<stdin>`) and
/// calls [`ParserTarget::end_of_files`].
pub fn parse_string<T: ParserTarget>(target: &mut T, text: &str) -> Result<()> {
    parse_str_no_end(target, text, "<stdin>", None)?;
    target.end_of_files()
}

/// Parses one file without calling `end_of_files` (the builder uses it for
/// `Import`). `"-"` is stdin.
pub fn parse_file<T: ParserTarget>(target: &mut T, path: &Path, search_dir: Option<&Path>) -> Result<()> {
    let t = if path.as_os_str() == "-" { Tokenizer::from_stdin() } else { Tokenizer::from_file(path)? };
    parse_tokenizer(target, t, search_dir)
}

/// Parses `text` as if it were a file called `name`, without calling
/// `end_of_files`.
pub fn parse_str_no_end<T: ParserTarget>(
    target: &mut T,
    text: &str,
    name: &str,
    search_dir: Option<&Path>,
) -> Result<()> {
    parse_tokenizer(target, Tokenizer::from_bytes(text.as_bytes().to_vec(), name), search_dir)
}

/// Parses everything `tokenizer` yields (and the files it includes), without
/// calling `end_of_files`. Lets tests and benchmarks choose the buffer size.
pub fn parse_tokenizer<T: ParserTarget>(target: &mut T, tokenizer: Tokenizer, search_dir: Option<&Path>) -> Result<()> {
    let formatting = target.is_formatting();
    let mut parser =
        Parser { target, files: Vec::new(), unget: None, formatting, search_dir: search_dir.map(Path::to_path_buf) };
    if OPEN_FILES.with(Cell::get) >= MAX_OPEN_FILES {
        return Err(SceneError::msg(format!("{}: {}", tokenizer.file_name(), too_many_files_message())));
    }
    parser.push_file(tokenizer);
    parser.run()
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum ValType {
    Unknown,
    String,
    Bool,
    Float,
    Int,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Directive {
    Accelerator,
    ActiveTransform,
    AreaLightSource,
    Attribute,
    AttributeBegin,
    AttributeEnd,
    Camera,
    ColorSpace,
    ConcatTransform,
    CoordinateSystem,
    CoordSysTransform,
    Film,
    Identity,
    Import,
    Include,
    Integrator,
    LightSource,
    LookAt,
    MakeNamedMaterial,
    MakeNamedMedium,
    Material,
    MediumInterface,
    NamedMaterial,
    ObjectBegin,
    ObjectEnd,
    ObjectInstance,
    Option,
    PixelFilter,
    ReverseOrientation,
    Rotate,
    Sampler,
    Scale,
    Shape,
    Texture,
    Transform,
    TransformBegin,
    TransformEnd,
    TransformTimes,
    Translate,
    WorldBegin,
    WorldEnd,
}

impl Directive {
    fn from_bytes(b: &[u8]) -> Option<Directive> {
        use Directive::*;
        Some(match b {
            b"Accelerator" => Accelerator,
            b"ActiveTransform" => ActiveTransform,
            b"AreaLightSource" => AreaLightSource,
            b"Attribute" => Attribute,
            b"AttributeBegin" => AttributeBegin,
            b"AttributeEnd" => AttributeEnd,
            b"Camera" => Camera,
            b"ColorSpace" => ColorSpace,
            b"ConcatTransform" => ConcatTransform,
            b"CoordinateSystem" => CoordinateSystem,
            b"CoordSysTransform" => CoordSysTransform,
            b"Film" => Film,
            b"Identity" => Identity,
            b"Import" => Import,
            b"Include" => Include,
            b"Integrator" => Integrator,
            b"LightSource" => LightSource,
            b"LookAt" => LookAt,
            b"MakeNamedMaterial" => MakeNamedMaterial,
            b"MakeNamedMedium" => MakeNamedMedium,
            b"Material" => Material,
            b"MediumInterface" => MediumInterface,
            b"NamedMaterial" => NamedMaterial,
            b"ObjectBegin" => ObjectBegin,
            b"ObjectEnd" => ObjectEnd,
            b"ObjectInstance" => ObjectInstance,
            b"Option" => Option,
            b"PixelFilter" => PixelFilter,
            b"ReverseOrientation" => ReverseOrientation,
            b"Rotate" => Rotate,
            b"Sampler" => Sampler,
            b"Scale" => Scale,
            b"Shape" => Shape,
            b"Texture" => Texture,
            b"Transform" => Transform,
            b"TransformBegin" => TransformBegin,
            b"TransformEnd" => TransformEnd,
            b"TransformTimes" => TransformTimes,
            b"Translate" => Translate,
            b"WorldBegin" => WorldBegin,
            b"WorldEnd" => WorldEnd,
            _ => return None,
        })
    }

    fn name(self) -> &'static str {
        use Directive::*;
        match self {
            Accelerator => "Accelerator",
            ActiveTransform => "ActiveTransform",
            AreaLightSource => "AreaLightSource",
            Attribute => "Attribute",
            AttributeBegin => "AttributeBegin",
            AttributeEnd => "AttributeEnd",
            Camera => "Camera",
            ColorSpace => "ColorSpace",
            ConcatTransform => "ConcatTransform",
            CoordinateSystem => "CoordinateSystem",
            CoordSysTransform => "CoordSysTransform",
            Film => "Film",
            Identity => "Identity",
            Import => "Import",
            Include => "Include",
            Integrator => "Integrator",
            LightSource => "LightSource",
            LookAt => "LookAt",
            MakeNamedMaterial => "MakeNamedMaterial",
            MakeNamedMedium => "MakeNamedMedium",
            Material => "Material",
            MediumInterface => "MediumInterface",
            NamedMaterial => "NamedMaterial",
            ObjectBegin => "ObjectBegin",
            ObjectEnd => "ObjectEnd",
            ObjectInstance => "ObjectInstance",
            Option => "Option",
            PixelFilter => "PixelFilter",
            ReverseOrientation => "ReverseOrientation",
            Rotate => "Rotate",
            Sampler => "Sampler",
            Scale => "Scale",
            Shape => "Shape",
            Texture => "Texture",
            Transform => "Transform",
            TransformBegin => "TransformBegin",
            TransformEnd => "TransformEnd",
            TransformTimes => "TransformTimes",
            Translate => "Translate",
            WorldBegin => "WorldBegin",
            WorldEnd => "WorldEnd",
        }
    }
}

struct Parser<'a, T: ParserTarget> {
    target: &'a mut T,
    /// The open files, innermost last; tokens come from the last one.
    files: Vec<Tokenizer>,
    /// One token put back (the token after a parameter list, or after a
    /// one-name `MediumInterface`). It always belongs to the last file.
    unget: Option<Token>,
    formatting: bool,
    search_dir: Option<PathBuf>,
}

impl<T: ParserTarget> Drop for Parser<'_, T> {
    fn drop(&mut self) {
        let n = self.files.len();
        OPEN_FILES.with(|c| c.set(c.get().saturating_sub(n)));
    }
}

/// Converts scene bytes to a Rust string; the scene format has no encoding
/// rule, so anything but UTF-8 is an error here (pbrt-v4 passes bytes on).
fn utf8(bytes: &[u8], loc: &FileLoc) -> Result<String> {
    match std::str::from_utf8(bytes) {
        Ok(s) => Ok(s.to_string()),
        Err(_) => Err(SceneError::at(loc, format!("\"{}\": invalid UTF-8 in string", lossy(bytes)))),
    }
}

/// Splits a parameter declaration at spaces and tabs (pbrt-v4's
/// `parseParameters`): the first run is the type, the second the name;
/// anything after is ignored, as there.
fn split_declaration(decl: &[u8]) -> (Option<&[u8]>, Option<&[u8]>) {
    let is_space = |c: &u8| *c == b' ' || *c == b'\t';
    let mut words = decl.split(is_space).filter(|w| !w.is_empty());
    let ty = words.next();
    let name = words.next();
    (ty, name)
}

impl<T: ParserTarget> Parser<'_, T> {
    fn push_file(&mut self, t: Tokenizer) {
        self.files.push(t);
        OPEN_FILES.with(|c| c.set(c.get() + 1));
    }

    fn pop_file(&mut self) {
        if self.files.pop().is_some() {
            OPEN_FILES.with(|c| c.set(c.get().saturating_sub(1)));
        }
    }

    /// The next token of the file stack (pbrt-v4's `nextToken` with
    /// `TokenOptional`): finished files are closed, and comments go to the
    /// target when formatting and are dropped otherwise.
    #[inline]
    fn next(&mut self) -> Result<Option<Token>> {
        if let Some(t) = self.unget.take() {
            return Ok(Some(t));
        }
        loop {
            let Some(tokenizer) = self.files.last_mut() else {
                return Ok(None);
            };
            match tokenizer.next_token()? {
                None => self.pop_file(),
                Some(t) if t.kind == TokenKind::Comment => {
                    if self.formatting {
                        let text = lossy(tokenizer.text(&t));
                        let loc = tokenizer.loc(&t);
                        self.target.comment(&text, loc)?;
                    }
                }
                Some(t) => return Ok(Some(t)),
            }
        }
    }

    /// `nextToken(TokenRequired)`: end of input is an error.
    #[inline]
    fn next_required(&mut self) -> Result<Token> {
        match self.next()? {
            Some(t) => Ok(t),
            None => Err(SceneError::msg("premature end of file")),
        }
    }

    #[inline]
    fn text(&self, t: &Token) -> &[u8] {
        match self.files.last() {
            Some(f) => f.text(t),
            None => &[],
        }
    }

    fn loc(&self, t: &Token) -> FileLoc {
        match self.files.last() {
            Some(f) => f.loc(t),
            None => FileLoc::new("<stdin>".into(), t.line, t.column),
        }
    }

    /// pbrt-v4's `dequoteString`: the token must be a quoted string.
    fn dequote(&self, t: &Token) -> Result<String> {
        let text = self.text(t);
        if t.kind != TokenKind::String || text.len() < 2 {
            return Err(SceneError::at(&self.loc(t), format!("\"{}\": expected quoted string", lossy(text))));
        }
        utf8(&text[1..text.len() - 1], &self.loc(t))
    }

    fn next_quoted(&mut self) -> Result<String> {
        let t = self.next_required()?;
        self.dequote(&t)
    }

    fn next_float(&mut self) -> Result<f32> {
        let t = self.next_required()?;
        parse_float(self.text(&t)).map_err(|m| SceneError::at(&self.loc(&t), m))
    }

    fn next_floats<const N: usize>(&mut self) -> Result<[f32; N]> {
        let mut v = [0.0; N];
        for x in v.iter_mut() {
            *x = self.next_float()?;
        }
        Ok(v)
    }

    fn unknown(&self, name: &str, loc: &FileLoc) -> SceneError {
        SceneError::at(loc, format!("Unknown directive: {}", name))
    }

    /// `[` 16 numbers `]` for Transform and ConcatTransform; a missing
    /// bracket is reported as pbrt-v4 does, as an unknown directive.
    fn matrix(&mut self, d: Directive, loc: &FileLoc) -> Result<[f32; 16]> {
        if self.next_required()?.kind != TokenKind::Open {
            return Err(self.unknown(d.name(), loc));
        }
        let m = self.next_floats::<16>()?;
        if self.next_required()?.kind != TokenKind::Close {
            return Err(self.unknown(d.name(), loc));
        }
        Ok(m)
    }

    /// `"name" params`, the shape of most directives.
    fn name_and_params(&mut self) -> Result<(String, ParsedParameterVector)> {
        let name = self.next_quoted()?;
        let params = self.parse_parameters()?;
        Ok((name, params))
    }

    fn value_error(&self, t: &Token, what: &str) -> SceneError {
        SceneError::at(&self.loc(t), format!("{}: expected {} value", lossy(self.text(t)), what))
    }

    /// One value of a parameter list (pbrt-v4's `addVal`). The first value
    /// fixes the kind; the message for a mismatch is the first one pbrt-v4's
    /// fall-through `switch` prints.
    #[inline]
    fn add_value(&self, p: &mut ParsedParameter, vt: &mut ValType, t: &Token) -> Result<()> {
        let text = self.text(t);
        if t.kind == TokenKind::String {
            match *vt {
                ValType::Unknown => *vt = ValType::String,
                ValType::String => {}
                ValType::Float => return Err(self.value_error(t, "floating-point")),
                ValType::Int => return Err(self.value_error(t, "integer")),
                ValType::Bool => return Err(self.value_error(t, "Boolean")),
            }
            let inner = text.get(1..text.len().saturating_sub(1)).unwrap_or(&[]);
            p.strings.push(utf8(inner, &self.loc(t))?);
        } else if text == b"true" || text == b"false" {
            match *vt {
                ValType::Unknown => *vt = ValType::Bool,
                ValType::String => return Err(self.value_error(t, "string")),
                ValType::Float => return Err(self.value_error(t, "floating-point")),
                ValType::Int => return Err(self.value_error(t, "integer")),
                ValType::Bool => {}
            }
            p.bools.push(text == b"true");
        } else {
            match *vt {
                ValType::Unknown => *vt = ValType::Float,
                ValType::String => return Err(self.value_error(t, "string")),
                ValType::Float | ValType::Int => {}
                ValType::Bool => return Err(self.value_error(t, "Boolean")),
            }
            if *vt == ValType::Int {
                p.ints.push(parse_int(text).map_err(|m| SceneError::at(&self.loc(t), m))?);
            } else {
                p.floats.push(parse_float(text).map_err(|m| SceneError::at(&self.loc(t), m))?);
            }
        }
        Ok(())
    }

    /// pbrt-v4's `parseParameters`: `"type name"` followed by one value or a
    /// bracketed list, repeated until a token that is not a quoted string
    /// (which is put back).
    fn parse_parameters(&mut self) -> Result<ParsedParameterVector> {
        let mut params = ParsedParameterVector::new();
        loop {
            let Some(t) = self.next()? else {
                return Ok(params);
            };
            if t.kind != TokenKind::String {
                self.unget = Some(t);
                return Ok(params);
            }
            let loc = self.loc(&t);
            let (mut ty, name) = {
                let text = self.text(&t);
                let decl = text.get(1..text.len().saturating_sub(1)).unwrap_or(&[]);
                let (ty, name) = split_declaration(decl);
                let Some(ty) = ty else {
                    return Err(SceneError::at(
                        &loc,
                        format!("Parameter \"{}\" doesn't have a type declaration?!", lossy(decl)),
                    ));
                };
                let Some(name) = name else {
                    return Err(SceneError::at(
                        &loc,
                        format!("Unable to find parameter name from \"{}\"", lossy(decl)),
                    ));
                };
                (utf8(ty, &loc)?, utf8(name, &loc)?)
            };
            if self.formatting {
                // pbrt-v4 upgrades v3 spellings only when reformatting.
                match ty.as_str() {
                    "point" => ty = "point3".to_string(),
                    "vector" => ty = "vector3".to_string(),
                    "color" => ty = "rgb".to_string(),
                    _ => {}
                }
            }
            let mut vt = if ty == "integer" { ValType::Int } else { ValType::Unknown };
            let mut p = ParsedParameter::new(ty, name, loc);

            let v = self.next_required()?;
            if v.kind == TokenKind::Open {
                loop {
                    if vt != ValType::String && vt != ValType::Bool && self.unget.is_none() {
                        // Numbers in bulk; whatever stops it (the `]`, a
                        // comment, an error) is read below.
                        if let Some(f) = self.files.last_mut() {
                            let had = p.floats.len();
                            f.read_numbers(vt == ValType::Int, &mut p.floats, &mut p.ints)?;
                            if vt == ValType::Unknown && p.floats.len() > had {
                                vt = ValType::Float;
                            }
                        }
                    }
                    let v = self.next_required()?;
                    if v.kind == TokenKind::Close {
                        break;
                    }
                    self.add_value(&mut p, &mut vt, &v)?;
                }
            } else {
                self.add_value(&mut p, &mut vt, &v)?;
            }

            if self.formatting && p.ty == "bool" {
                let strings = std::mem::take(&mut p.strings);
                for s in strings {
                    match s.as_str() {
                        "true" => p.bools.push(true),
                        "false" => p.bools.push(false),
                        _ => {
                            let msg = format!("{}: neither \"true\" nor \"false\" in bool parameter list.", s);
                            self.target.parse_error(&p.loc, &msg);
                        }
                    }
                }
            }
            params.push(p);
        }
    }

    fn run(&mut self) -> Result<()> {
        while let Some(tok) = self.next()? {
            let loc = self.loc(&tok);
            let directive = if tok.kind == TokenKind::Word { Directive::from_bytes(self.text(&tok)) } else { None };
            let Some(d) = directive else {
                return Err(SceneError::at(&loc, format!("Unknown directive: {}", lossy(self.text(&tok)))));
            };
            self.directive(d, loc)?;
        }
        Ok(())
    }

    fn directive(&mut self, d: Directive, loc: FileLoc) -> Result<()> {
        use Directive as D;
        match d {
            D::Accelerator => {
                let (n, p) = self.name_and_params()?;
                self.target.accelerator(&n, p, loc)
            }
            D::ActiveTransform => {
                let a = self.next_required()?;
                let which = match self.text(&a) {
                    b"All" => ActiveTransform::All,
                    b"EndTime" => ActiveTransform::EndTime,
                    b"StartTime" => ActiveTransform::StartTime,
                    _ => return Err(self.unknown(d.name(), &loc)),
                };
                self.target.active_transform(which, loc)
            }
            D::AreaLightSource => {
                let (n, p) = self.name_and_params()?;
                self.target.area_light_source(&n, p, loc)
            }
            D::Attribute => {
                let (n, p) = self.name_and_params()?;
                self.target.attribute(&n, p, loc)
            }
            D::AttributeBegin => self.target.attribute_begin(loc),
            D::AttributeEnd => self.target.attribute_end(loc),
            D::Camera => {
                let (n, p) = self.name_and_params()?;
                self.target.camera(&n, p, loc)
            }
            D::ColorSpace => {
                let n = self.next_quoted()?;
                self.target.color_space(&n, loc)
            }
            D::ConcatTransform => {
                let m = self.matrix(d, &loc)?;
                self.target.concat_transform(m, loc)
            }
            D::CoordinateSystem => {
                let n = self.next_quoted()?;
                self.target.coordinate_system(&n, loc)
            }
            D::CoordSysTransform => {
                let n = self.next_quoted()?;
                self.target.coord_sys_transform(&n, loc)
            }
            D::Film => {
                let (n, p) = self.name_and_params()?;
                self.target.film(&n, p, loc)
            }
            D::Identity => self.target.identity(loc),
            D::Import => {
                let name = self.next_quoted()?;
                if self.formatting {
                    self.target.import(&name, loc)
                } else {
                    let path = resolve_filename(self.search_dir.as_deref(), &name);
                    self.target.import(&path.to_string_lossy(), loc)
                }
            }
            D::Include => {
                let name = self.next_quoted()?;
                if self.formatting {
                    return self.target.include(&name, loc);
                }
                if OPEN_FILES.with(Cell::get) >= MAX_OPEN_FILES {
                    return Err(SceneError::at(&loc, too_many_files_message()));
                }
                let path = resolve_filename(self.search_dir.as_deref(), &name);
                let t = if path.as_os_str() == "-" {
                    Tokenizer::from_stdin()
                } else {
                    // pbrt-v4 reports a file it cannot open without a
                    // location; the Include's location helps more.
                    Tokenizer::from_file(&path).map_err(|mut e| {
                        if e.loc.is_none() {
                            e.loc = Some(loc.clone());
                        }
                        e
                    })?
                };
                self.push_file(t);
                Ok(())
            }
            D::Integrator => {
                let (n, p) = self.name_and_params()?;
                self.target.integrator(&n, p, loc)
            }
            D::LightSource => {
                let (n, p) = self.name_and_params()?;
                self.target.light_source(&n, p, loc)
            }
            D::LookAt => {
                let v = self.next_floats::<9>()?;
                self.target.look_at([v[0], v[1], v[2]], [v[3], v[4], v[5]], [v[6], v[7], v[8]], loc)
            }
            D::MakeNamedMaterial => {
                let (n, p) = self.name_and_params()?;
                self.target.make_named_material(&n, p, loc)
            }
            D::MakeNamedMedium => {
                let (n, p) = self.name_and_params()?;
                self.target.make_named_medium(&n, p, loc)
            }
            D::Material => {
                let (n, p) = self.name_and_params()?;
                self.target.material(&n, p, loc)
            }
            D::MediumInterface => {
                let inside = self.next_quoted()?;
                let outside = match self.next()? {
                    Some(t) if t.kind == TokenKind::String => self.dequote(&t)?,
                    Some(t) => {
                        self.unget = Some(t);
                        inside.clone()
                    }
                    None => inside.clone(),
                };
                self.target.medium_interface(&inside, &outside, loc)
            }
            D::NamedMaterial => {
                let n = self.next_quoted()?;
                self.target.named_material(&n, loc)
            }
            D::ObjectBegin => {
                let n = self.next_quoted()?;
                self.target.object_begin(&n, loc)
            }
            D::ObjectEnd => self.target.object_end(loc),
            D::ObjectInstance => {
                let n = self.next_quoted()?;
                self.target.object_instance(&n, loc)
            }
            D::Option => {
                let name = self.next_quoted()?;
                let v = self.next_required()?;
                let value = utf8(self.text(&v), &self.loc(&v))?;
                self.target.option(&name, &value, loc)
            }
            D::PixelFilter => {
                let (n, p) = self.name_and_params()?;
                self.target.pixel_filter(&n, p, loc)
            }
            D::ReverseOrientation => self.target.reverse_orientation(loc),
            D::Rotate => {
                let v = self.next_floats::<4>()?;
                self.target.rotate(v[0], [v[1], v[2], v[3]], loc)
            }
            D::Sampler => {
                let (n, p) = self.name_and_params()?;
                self.target.sampler(&n, p, loc)
            }
            D::Scale => {
                let v = self.next_floats::<3>()?;
                self.target.scale(v, loc)
            }
            D::Shape => {
                let (n, p) = self.name_and_params()?;
                self.target.shape(&n, p, loc)
            }
            D::Texture => {
                let name = self.next_quoted()?;
                let ty = self.next_quoted()?;
                let class = self.next_quoted()?;
                let p = self.parse_parameters()?;
                self.target.texture(&name, &ty, &class, p, loc)
            }
            D::Transform => {
                let m = self.matrix(d, &loc)?;
                self.target.transform(m, loc)
            }
            D::TransformBegin => self.target.transform_begin(loc),
            D::TransformEnd => self.target.transform_end(loc),
            D::TransformTimes => {
                let v = self.next_floats::<2>()?;
                self.target.transform_times(v[0], v[1], loc)
            }
            D::Translate => {
                let v = self.next_floats::<3>()?;
                self.target.translate(v, loc)
            }
            D::WorldBegin => self.target.world_begin(loc),
            D::WorldEnd => {
                if self.formatting {
                    Ok(())
                } else {
                    Err(self.unknown(d.name(), &loc))
                }
            }
        }
    }
}
