//! The scene layer: reading pbrt-v4 scene text into a typed scene
//! description. It knows nothing about rendering.
//!
//! Data flow: [`tokenizer`] turns bytes into tokens, [`parser`] turns
//! tokens into calls on a [`ParserTarget`]. Two targets exist:
//! [`builder::BasicSceneBuilder`], which applies pbrt-v4's graphics-state
//! semantics and produces a [`description::SceneDescription`], and
//! [`writer::FormattingTarget`], which reprints the scene (`--format`,
//! `--toply`, `--upgrade`).

pub mod builder;
pub mod description;
pub mod paramdict;
pub mod options;
pub mod parser;
pub mod tokenizer;
pub mod upgrade;
pub mod writer;

use std::cell::Cell;
use std::fmt;

pub use crate::util::error::FileLoc;

/// A fatal scene error: pbrt-v4's `ErrorExit`, with the location when known.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub struct SceneError {
    pub loc: Option<FileLoc>,
    pub message: String,
}

impl SceneError {
    pub fn new(loc: Option<&FileLoc>, message: impl Into<String>) -> SceneError {
        SceneError { loc: loc.cloned(), message: message.into() }
    }
    pub fn at(loc: &FileLoc, message: impl Into<String>) -> SceneError {
        SceneError { loc: Some(loc.clone()), message: message.into() }
    }
    pub fn msg(message: impl Into<String>) -> SceneError {
        SceneError { loc: None, message: message.into() }
    }
}

impl fmt::Display for SceneError {
    /// `file:line:col: message`, or just the message; the binaries put
    /// `Error: ` in front, as pbrt-v4 does.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.loc {
            Some(loc) => write!(f, "{}: {}", loc, self.message),
            None => write!(f, "{}", self.message),
        }
    }
}

pub type Result<T> = std::result::Result<T, SceneError>;

/// One `"type name" value(s)` item of a directive's parameter list, as the
/// parser read it (pbrt-v4's `ParsedParameter`). Exactly one of the value
/// vectors is non-empty (or none, for an empty `[ ]`). Floats are `f32`, as
/// pbrt-v4's `Float` is, and are parsed as `f32` directly.
#[derive(Clone, Debug)]
pub struct ParsedParameter {
    /// The declared type, e.g. `float`, `rgb`, `point3` (v3's `point`,
    /// `vector`, `color` are rewritten only when formatting). Reads like a
    /// `&str` (`p.ty == "float"`, `p.ty.as_str()`); the known type names
    /// take no heap allocation.
    pub ty: ParamType,
    pub name: String,
    /// Where the `"type name"` string starts.
    pub loc: FileLoc,
    pub floats: Vec<f32>,
    pub ints: Vec<i32>,
    pub strings: Vec<String>,
    pub bools: Vec<bool>,
    /// Set by the parameter dictionary's getters; unused parameters are errors.
    pub looked_up: Cell<bool>,
    /// The colour space current when the parameter was given (for `rgb`).
    pub color_space: Option<crate::color::NamedColorSpace>,
    /// Parameters from `Attribute` defaults are never reported as unused.
    pub may_be_unused: bool,
}

impl ParsedParameter {
    pub fn new(ty: impl Into<ParamType>, name: impl Into<String>, loc: FileLoc) -> ParsedParameter {
        ParsedParameter {
            ty: ty.into(),
            name: name.into(),
            loc,
            floats: Vec::new(),
            ints: Vec::new(),
            strings: Vec::new(),
            bools: Vec::new(),
            looked_up: Cell::new(false),
            color_space: None,
            may_be_unused: false,
        }
    }

    /// Number of values of whichever kind this parameter holds.
    pub fn value_count(&self) -> usize {
        self.floats.len() + self.ints.len() + self.strings.len() + self.bools.len()
    }
}

/// The declared type of a [`ParsedParameter`]: one of pbrt-v4's type names
/// (v4's and v3's), stored as a small index, or any other text as written
/// (kept for error messages and the formatter).
#[derive(Clone, PartialEq, Eq, Hash)]
pub struct ParamType(ParamTypeRepr);

#[derive(Clone, PartialEq, Eq, Hash)]
enum ParamTypeRepr {
    Known(u8),
    Other(Box<str>),
}

/// The type names that need no allocation: pbrt-v4's `checkParameterTypes`
/// list plus the v3 spellings `--upgrade` rewrites.
const KNOWN_PARAM_TYPES: &[&str] = &[
    "bool", "float", "integer", "point2", "vector2", "point3", "vector3", "normal", "rgb",
    "blackbody", "spectrum", "string", "texture", "point", "vector", "color", "normal3",
];

impl ParamType {
    pub fn as_str(&self) -> &str {
        match &self.0 {
            ParamTypeRepr::Known(i) => KNOWN_PARAM_TYPES.get(usize::from(*i)).copied().unwrap_or(""),
            ParamTypeRepr::Other(s) => s,
        }
    }

    fn known(s: &str) -> Option<ParamType> {
        KNOWN_PARAM_TYPES
            .iter()
            .position(|k| *k == s)
            .and_then(|i| u8::try_from(i).ok())
            .map(|i| ParamType(ParamTypeRepr::Known(i)))
    }
}

impl std::ops::Deref for ParamType {
    type Target = str;
    fn deref(&self) -> &str {
        self.as_str()
    }
}

impl AsRef<str> for ParamType {
    fn as_ref(&self) -> &str {
        self.as_str()
    }
}

impl From<&str> for ParamType {
    fn from(s: &str) -> ParamType {
        ParamType::known(s).unwrap_or_else(|| ParamType(ParamTypeRepr::Other(s.into())))
    }
}

impl From<String> for ParamType {
    fn from(s: String) -> ParamType {
        ParamType::known(&s).unwrap_or_else(|| ParamType(ParamTypeRepr::Other(s.into_boxed_str())))
    }
}

impl From<&String> for ParamType {
    fn from(s: &String) -> ParamType {
        ParamType::from(s.as_str())
    }
}

impl PartialEq<str> for ParamType {
    fn eq(&self, o: &str) -> bool {
        self.as_str() == o
    }
}

impl PartialEq<&str> for ParamType {
    fn eq(&self, o: &&str) -> bool {
        self.as_str() == *o
    }
}

impl PartialEq<String> for ParamType {
    fn eq(&self, o: &String) -> bool {
        self.as_str() == o.as_str()
    }
}

impl PartialEq<ParamType> for str {
    fn eq(&self, o: &ParamType) -> bool {
        self == o.as_str()
    }
}

impl PartialEq<ParamType> for &str {
    fn eq(&self, o: &ParamType) -> bool {
        *self == o.as_str()
    }
}

impl fmt::Display for ParamType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl fmt::Debug for ParamType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self.as_str(), f)
    }
}

/// Equality compares what the scene says (type, name, values, colour space),
/// not bookkeeping (location, looked-up flag).
impl PartialEq for ParsedParameter {
    fn eq(&self, other: &Self) -> bool {
        self.ty == other.ty
            && self.name == other.name
            && self.floats.len() == other.floats.len()
            && self.floats.iter().zip(&other.floats).all(|(a, b)| a.to_bits() == b.to_bits() || a == b)
            && self.ints == other.ints
            && self.strings == other.strings
            && self.bools == other.bools
            && self.color_space == other.color_space
            && self.may_be_unused == other.may_be_unused
    }
}

pub type ParsedParameterVector = Vec<ParsedParameter>;

/// `ActiveTransform All|StartTime|EndTime`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ActiveTransform {
    All,
    StartTime,
    EndTime,
}

/// What the parser calls for each directive (pbrt-v4's `ParserTarget`).
/// Every method may fail with a fatal [`SceneError`]; non-fatal and
/// deferred errors go to the target's own [`crate::util::error::Reporter`].
pub trait ParserTarget {
    fn option(&mut self, name: &str, value: &str, loc: FileLoc) -> Result<()>;
    fn identity(&mut self, loc: FileLoc) -> Result<()>;
    fn translate(&mut self, d: [f32; 3], loc: FileLoc) -> Result<()>;
    fn rotate(&mut self, angle: f32, axis: [f32; 3], loc: FileLoc) -> Result<()>;
    fn scale(&mut self, s: [f32; 3], loc: FileLoc) -> Result<()>;
    fn look_at(&mut self, eye: [f32; 3], look: [f32; 3], up: [f32; 3], loc: FileLoc) -> Result<()>;
    /// The 16 numbers exactly as written (column by column).
    fn concat_transform(&mut self, m: [f32; 16], loc: FileLoc) -> Result<()>;
    fn transform(&mut self, m: [f32; 16], loc: FileLoc) -> Result<()>;
    fn coordinate_system(&mut self, name: &str, loc: FileLoc) -> Result<()>;
    fn coord_sys_transform(&mut self, name: &str, loc: FileLoc) -> Result<()>;
    fn active_transform(&mut self, which: ActiveTransform, loc: FileLoc) -> Result<()>;
    fn transform_times(&mut self, start: f32, end: f32, loc: FileLoc) -> Result<()>;
    fn color_space(&mut self, name: &str, loc: FileLoc) -> Result<()>;
    fn pixel_filter(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()>;
    fn film(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()>;
    fn sampler(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()>;
    fn accelerator(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()>;
    fn integrator(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()>;
    fn camera(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()>;
    fn make_named_medium(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()>;
    fn medium_interface(&mut self, inside: &str, outside: &str, loc: FileLoc) -> Result<()>;
    fn world_begin(&mut self, loc: FileLoc) -> Result<()>;
    fn attribute_begin(&mut self, loc: FileLoc) -> Result<()>;
    fn attribute_end(&mut self, loc: FileLoc) -> Result<()>;
    /// Deprecated v3 directive; the builder warns once and treats it as
    /// `AttributeBegin`, the formatter rewrites it.
    fn transform_begin(&mut self, loc: FileLoc) -> Result<()>;
    fn transform_end(&mut self, loc: FileLoc) -> Result<()>;
    fn attribute(&mut self, target: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()>;
    fn texture(
        &mut self,
        name: &str,
        ty: &str,
        texname: &str,
        params: ParsedParameterVector,
        loc: FileLoc,
    ) -> Result<()>;
    fn material(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()>;
    fn make_named_material(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()>;
    fn named_material(&mut self, name: &str, loc: FileLoc) -> Result<()>;
    fn light_source(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()>;
    fn area_light_source(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()>;
    fn shape(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()>;
    fn reverse_orientation(&mut self, loc: FileLoc) -> Result<()>;
    fn object_begin(&mut self, name: &str, loc: FileLoc) -> Result<()>;
    fn object_end(&mut self, loc: FileLoc) -> Result<()>;
    fn object_instance(&mut self, name: &str, loc: FileLoc) -> Result<()>;
    /// Called once after the last file.
    fn end_of_files(&mut self) -> Result<()>;

    /// True for the `--format`/`--toply`/`--upgrade` target: the parser then
    /// reports comments, does not follow Include/Import (it calls
    /// [`ParserTarget::include`] / [`ParserTarget::import`] with the name as
    /// written), swallows `WorldEnd`, and rewrites v3 parameter types.
    fn is_formatting(&self) -> bool {
        false
    }
    /// A `#` comment (only called when formatting), text including the `#`.
    fn comment(&mut self, _text: &str, _loc: FileLoc) -> Result<()> {
        Ok(())
    }
    /// Only called when formatting: `Include "file"` as written.
    fn include(&mut self, _filename: &str, _loc: FileLoc) -> Result<()> {
        Ok(())
    }
    /// `Import "file"`. When formatting, `filename` is as written; otherwise
    /// it is resolved against the search directory and the target parses it
    /// itself (the builder uses a copy of its state and merges the result).
    fn import(&mut self, filename: &str, loc: FileLoc) -> Result<()>;
    /// Called by `parse_files` before each command-line file with the
    /// search directory it sets (spec §2.8: the last file's directory wins).
    fn set_search_directory(&mut self, _dir: Option<&std::path::Path>) {}
    /// A non-fatal error found by the parser itself (pbrt-v4's `Error()`:
    /// printed, and parsing goes on). Today only when formatting: a quoted
    /// `bool` value that is neither "true" nor "false". A target with a
    /// [`crate::util::error::Reporter`] should forward it there; the default
    /// prints it to stderr as pbrt-v4 does.
    fn parse_error(&mut self, loc: &FileLoc, message: &str) {
        let d = crate::util::error::Diagnostic {
            severity: crate::util::error::Severity::Error,
            loc: Some(loc.clone()),
            message: message.to_string(),
        };
        eprintln!("{}", d.colored());
    }
}
