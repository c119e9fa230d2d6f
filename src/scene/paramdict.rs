//! The parameter dictionary (pbrt-v4 `paramdict.h/.cpp`; spec §2.3): a
//! directive's parameter list plus any `Attribute` defaults, with pbrt-v4's
//! typed getters, lookup order, value-count checks and unused-parameter
//! report.
//!
//! Lookup order: the directive's parameters reversed, then the `Attribute`
//! defaults reversed; every getter takes the first match by (name, type).
//! So a later duplicate on the same line wins, directive values beat
//! `Attribute` defaults, and later `Attribute`s beat earlier ones.
//!
//! Getters mark what they read; [`ParameterDictionary::report_unused`] then
//! names the first parameter nobody read, as every pbrt-v4 `Create()` does.
//! Spectra are returned as a [`SpectrumValue`] *description* (the spectrum
//! library turns them into sampled spectra), textures as the
//! texture-name-or-value [`FloatTextureParam`] / [`SpectrumTextureParam`].
//!
//! Everything fatal in pbrt-v4 (`ErrorExit`) is an `Err` here; the one
//! warning (a single-wavelength spectrum) goes to the [`Reporter`] passed in.

use std::collections::HashMap;
use std::path::PathBuf;

use crate::color::NamedColorSpace;
use crate::scene::{FileLoc, ParsedParameter, Result, SceneError};
use crate::util::error::Reporter;
use crate::util::float_fmt::format_float;

/// The parameter types pbrt-v4 accepts when rendering (`checkParameterTypes`).
pub const PARAMETER_TYPES: &[&str] = &[
    "bool",
    "float",
    "integer",
    "point2",
    "vector2",
    "point3",
    "vector3",
    "normal",
    "rgb",
    "blackbody",
    "spectrum",
    "string",
    "texture",
];

/// How an `rgb` value will be turned into a spectrum (pbrt-v4 `SpectrumType`):
/// albedos must lie in [0, 1]; unbounded and illuminant values only need to
/// be non-negative.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SpectrumType {
    Illuminant,
    Albedo,
    Unbounded,
}

/// A spectrum as the scene describes it; the spectrum library (a later
/// layer) makes the sampled spectrum from it.
#[derive(Clone, Debug, PartialEq)]
pub enum SpectrumValue {
    /// `"rgb"`: the colour space is the parameter's own (Attribute
    /// parameters keep theirs) or the dictionary's.
    Rgb {
        rgb: [f32; 3],
        color_space: NamedColorSpace,
    },
    /// `"blackbody"`: temperature in kelvin (normalised to peak 1 later).
    Blackbody(f32),
    /// `"spectrum" [λ v λ v ...]`: strictly increasing wavelengths (nm).
    PiecewiseLinear(Vec<(f32, f32)>),
    /// `"spectrum" "name"` naming one of pbrt-v4's built-in spectra.
    Named(String),
    /// `"spectrum" "file"`: any other string, a file of λ/value pairs, as
    /// written (the spectrum library resolves it against the search
    /// directory, reads it, and reports `unable to read valid spectrum file`).
    File(PathBuf),
}

/// A "float texture" parameter: a `texture` reference or a constant `float`.
#[derive(Clone, Debug, PartialEq)]
pub enum FloatTextureParam {
    Texture(String),
    Value(f32),
}

/// A "spectrum texture" parameter: a `texture` reference or a constant
/// spectrum given as `rgb`, `spectrum` or `blackbody`.
#[derive(Clone, Debug, PartialEq)]
pub enum SpectrumTextureParam {
    Texture(String),
    Value(SpectrumValue),
}

/// Whether a `"spectrum"` string names one of pbrt-v4's built-in spectra
/// (spec §3.13); anything else is a file name.
pub fn is_named_spectrum(name: &str) -> bool {
    crate::spectrum::named::get(name).is_some()
}

/// Which value vector of a parameter a getter reads.
#[derive(Clone, Copy)]
enum Kind {
    Float,
    Int,
    Bool,
    String,
}

/// Gives back spare capacity in a parameter's value vectors (a no-op when
/// the parser sized them exactly, as it does for bulk numbers).
fn shrink_values(p: &mut ParsedParameter) {
    if p.floats.capacity() > p.floats.len() {
        p.floats.shrink_to_fit();
    }
    if p.ints.capacity() > p.ints.len() {
        p.ints.shrink_to_fit();
    }
    if p.strings.capacity() > p.strings.len() {
        p.strings.shrink_to_fit();
    }
    if p.bools.capacity() > p.bools.len() {
        p.bools.shrink_to_fit();
    }
}

fn fatal(loc: &FileLoc, message: String) -> SceneError {
    SceneError::at(loc, message)
}

/// A directive's parameters in pbrt-v4's lookup order, with the colour space
/// current at the directive.
///
/// Equality is by meaning: the same colour space and, for every parameter
/// name, the same parameters of that name in the same order (types, values,
/// colour spaces, Attribute flag; not locations or looked-up flags). The
/// relative order of parameters with different names never changes what a
/// lookup returns, so it is not compared (`--format` prints them reversed).
#[derive(Clone, Debug, Default)]
pub struct ParameterDictionary {
    params: Vec<ParsedParameter>,
    /// How many of `params` (at the front) came from the directive itself
    /// (`u32` keeps the dictionary at 32 bytes; no scene has 2^32 parameters
    /// on one directive, and the count saturates if one did).
    n_owned: u32,
    color_space: NamedColorSpace,
}

impl PartialEq for ParameterDictionary {
    fn eq(&self, other: &Self) -> bool {
        if self.color_space != other.color_space || self.params.len() != other.params.len() {
            return false;
        }
        // A stable sort by name keeps each name's own order.
        let by_name = |ps: &[ParsedParameter]| {
            let mut idx: Vec<usize> = (0..ps.len()).collect();
            idx.sort_by(|&a, &b| ps[a].name.cmp(&ps[b].name));
            idx
        };
        let (a, b) = (by_name(&self.params), by_name(&other.params));
        a.iter()
            .zip(&b)
            .all(|(&i, &j)| self.params[i] == other.params[j])
    }
}

impl ParameterDictionary {
    /// A directive's parameters, type-checked as when rendering.
    pub fn new(
        params: Vec<ParsedParameter>,
        color_space: NamedColorSpace,
    ) -> Result<ParameterDictionary> {
        ParameterDictionary::with_attributes(params, &[], color_space)
    }

    /// A directive's parameters followed by the `Attribute` defaults that
    /// apply to it (pbrt-v4's two-list constructor), type-checked.
    pub fn with_attributes(
        params: Vec<ParsedParameter>,
        attributes: &[ParsedParameter],
        color_space: NamedColorSpace,
    ) -> Result<ParameterDictionary> {
        let d = ParameterDictionary::unchecked(params, attributes, color_space);
        d.check_parameter_types()?;
        Ok(d)
    }

    /// As [`ParameterDictionary::with_attributes`] without the type check
    /// (for the formatter and `--upgrade`, which see v3 types).
    pub fn unchecked(
        mut params: Vec<ParsedParameter>,
        attributes: &[ParsedParameter],
        color_space: NamedColorSpace,
    ) -> ParameterDictionary {
        params.reverse();
        let n_owned = u32::try_from(params.len()).unwrap_or(u32::MAX);
        params.extend(attributes.iter().rev().cloned());
        // The parser's vectors grow by doubling; the description keeps one
        // dictionary per entity for the whole scene, so drop the slack.
        params.shrink_to_fit();
        for p in &mut params {
            shrink_values(p);
        }
        ParameterDictionary {
            params,
            n_owned,
            color_space,
        }
    }

    /// The colour space current when the directive was given.
    pub fn color_space(&self) -> NamedColorSpace {
        self.color_space
    }

    /// All parameters in lookup order (directive's reversed, then
    /// Attribute defaults reversed).
    pub fn params(&self) -> &[ParsedParameter] {
        &self.params
    }

    /// Mutable access, for the upgrade rewrites.
    pub fn params_mut(&mut self) -> &mut Vec<ParsedParameter> {
        &mut self.params
    }

    /// The parameters that came from the directive itself (not Attribute),
    /// in lookup order.
    pub fn owned_params(&self) -> &[ParsedParameter] {
        &self.params[..(self.n_owned as usize).min(self.params.len())]
    }

    pub fn into_params(self) -> Vec<ParsedParameter> {
        self.params
    }

    pub fn is_empty(&self) -> bool {
        self.params.is_empty()
    }

    /// Location of the first parameter called `name`.
    pub fn loc(&self, name: &str) -> Option<&FileLoc> {
        self.params.iter().find(|p| p.name == name).map(|p| &p.loc)
    }

    /// Whether any parameter is called `name` (of any type); marks nothing.
    pub fn has(&self, name: &str) -> bool {
        self.params.iter().any(|p| p.name == name)
    }

    /// The first parameter of this name and type, without marking it.
    pub fn find(&self, name: &str, ty: &str) -> Option<&ParsedParameter> {
        self.params.iter().find(|p| p.name == name && p.ty == ty)
    }

    /// pbrt-v4's `checkParameterTypes`: every parameter has a known type and
    /// values of the right kind.
    pub fn check_parameter_types(&self) -> Result<()> {
        for p in &self.params {
            match p.ty.as_str() {
                "bool" => {
                    if p.bools.is_empty() {
                        return Err(fatal(
                            &p.loc,
                            format!(
                                "\"{}\": non-Boolean values provided for Boolean-valued parameter",
                                p.name
                            ),
                        ));
                    }
                }
                "float" | "integer" | "point2" | "vector2" | "point3" | "vector3" | "normal"
                | "rgb" | "blackbody" => {
                    if p.ints.is_empty() && p.floats.is_empty() {
                        return Err(fatal(
                            &p.loc,
                            format!(
                                "\"{}\": non-numeric values provided for numeric-valued parameter",
                                p.name
                            ),
                        ));
                    }
                }
                "string" | "texture" => {
                    if p.strings.is_empty() {
                        return Err(fatal(
                            &p.loc,
                            format!(
                                "\"{}\": non-string values provided for string-valued parameter",
                                p.name
                            ),
                        ));
                    }
                }
                "spectrum" => {
                    if p.strings.is_empty() && p.ints.is_empty() && p.floats.is_empty() {
                        return Err(fatal(
                            &p.loc,
                            format!(
                                "\"{}\": expecting string or numeric-valued parameter for spectrum parameter",
                                p.name
                            ),
                        ));
                    }
                }
                _ => {
                    return Err(fatal(
                        &p.loc,
                        format!("\"{}\": unknown parameter type", p.ty),
                    ))
                }
            }
        }
        Ok(())
    }

    // ---- single values -------------------------------------------------

    /// pbrt-v4 `lookupSingle`: the first parameter of this name and type must
    /// hold exactly `n` values of the kind.
    fn lookup_single(
        &self,
        name: &str,
        ty: &str,
        kind: Kind,
        n: usize,
    ) -> Result<Option<&ParsedParameter>> {
        for p in &self.params {
            if p.name != name || p.ty != ty {
                continue;
            }
            let count = match kind {
                Kind::Float => p.floats.len(),
                Kind::Int => p.ints.len(),
                Kind::Bool => p.bools.len(),
                Kind::String => p.strings.len(),
            };
            if count == 0 {
                return Err(fatal(
                    &p.loc,
                    format!("No values provided for parameter \"{}\".", name),
                ));
            }
            if count != n {
                return Err(fatal(
                    &p.loc,
                    format!("Expected {} values for parameter \"{}\".", n, name),
                ));
            }
            p.looked_up.set(true);
            return Ok(Some(p));
        }
        Ok(None)
    }

    pub fn get_one_float(&self, name: &str, default: f32) -> Result<f32> {
        Ok(self
            .lookup_single(name, "float", Kind::Float, 1)?
            .map_or(default, |p| p.floats[0]))
    }

    pub fn get_one_int(&self, name: &str, default: i32) -> Result<i32> {
        Ok(self
            .lookup_single(name, "integer", Kind::Int, 1)?
            .map_or(default, |p| p.ints[0]))
    }

    pub fn get_one_bool(&self, name: &str, default: bool) -> Result<bool> {
        Ok(self
            .lookup_single(name, "bool", Kind::Bool, 1)?
            .map_or(default, |p| p.bools[0]))
    }

    pub fn get_one_string(&self, name: &str, default: &str) -> Result<String> {
        Ok(self
            .lookup_single(name, "string", Kind::String, 1)?
            .map_or_else(|| default.to_string(), |p| p.strings[0].clone()))
    }

    fn get_one_floats<const N: usize>(
        &self,
        name: &str,
        ty: &str,
        default: [f32; N],
    ) -> Result<[f32; N]> {
        Ok(match self.lookup_single(name, ty, Kind::Float, N)? {
            Some(p) => {
                let mut v = [0.0; N];
                v.copy_from_slice(&p.floats[..N]);
                v
            }
            None => default,
        })
    }

    pub fn get_one_point2(&self, name: &str, default: [f32; 2]) -> Result<[f32; 2]> {
        self.get_one_floats(name, "point2", default)
    }

    pub fn get_one_vector2(&self, name: &str, default: [f32; 2]) -> Result<[f32; 2]> {
        self.get_one_floats(name, "vector2", default)
    }

    pub fn get_one_point3(&self, name: &str, default: [f32; 3]) -> Result<[f32; 3]> {
        self.get_one_floats(name, "point3", default)
    }

    pub fn get_one_vector3(&self, name: &str, default: [f32; 3]) -> Result<[f32; 3]> {
        self.get_one_floats(name, "vector3", default)
    }

    /// Type `normal` (pbrt-v4 spells it so; `normal3` is not accepted).
    pub fn get_one_normal3(&self, name: &str, default: [f32; 3]) -> Result<[f32; 3]> {
        self.get_one_floats(name, "normal", default)
    }

    // ---- arrays ----------------------------------------------------------

    /// pbrt-v4 `lookupArray`/`returnArray`: the first parameter of this name
    /// and type; its value count must be a non-zero multiple of `n`.
    fn lookup_array(
        &self,
        name: &str,
        ty: &str,
        kind: Kind,
        n: usize,
    ) -> Result<Option<&ParsedParameter>> {
        match self.params.iter().find(|p| p.name == name && p.ty == ty) {
            None => Ok(None),
            Some(p) => {
                let count = match kind {
                    Kind::Float => p.floats.len(),
                    Kind::Int => p.ints.len(),
                    Kind::Bool => p.bools.len(),
                    Kind::String => p.strings.len(),
                };
                check_array_count(p, count, n)?;
                p.looked_up.set(true);
                Ok(Some(p))
            }
        }
    }

    pub fn get_float_array(&self, name: &str) -> Result<Vec<f32>> {
        Ok(self
            .lookup_array(name, "float", Kind::Float, 1)?
            .map_or_else(Vec::new, |p| p.floats.clone()))
    }

    pub fn get_int_array(&self, name: &str) -> Result<Vec<i32>> {
        Ok(self
            .lookup_array(name, "integer", Kind::Int, 1)?
            .map_or_else(Vec::new, |p| p.ints.clone()))
    }

    pub fn get_bool_array(&self, name: &str) -> Result<Vec<bool>> {
        Ok(self
            .lookup_array(name, "bool", Kind::Bool, 1)?
            .map_or_else(Vec::new, |p| p.bools.clone()))
    }

    pub fn get_string_array(&self, name: &str) -> Result<Vec<String>> {
        Ok(self
            .lookup_array(name, "string", Kind::String, 1)?
            .map_or_else(Vec::new, |p| p.strings.clone()))
    }

    fn get_tuple_array<const N: usize>(&self, name: &str, ty: &str) -> Result<Vec<[f32; N]>> {
        Ok(match self.lookup_array(name, ty, Kind::Float, N)? {
            None => Vec::new(),
            Some(p) => p
                .floats
                .chunks_exact(N)
                .map(|c| {
                    let mut v = [0.0; N];
                    v.copy_from_slice(c);
                    v
                })
                .collect(),
        })
    }

    pub fn get_point2_array(&self, name: &str) -> Result<Vec<[f32; 2]>> {
        self.get_tuple_array(name, "point2")
    }

    pub fn get_vector2_array(&self, name: &str) -> Result<Vec<[f32; 2]>> {
        self.get_tuple_array(name, "vector2")
    }

    pub fn get_point3_array(&self, name: &str) -> Result<Vec<[f32; 3]>> {
        self.get_tuple_array(name, "point3")
    }

    pub fn get_vector3_array(&self, name: &str) -> Result<Vec<[f32; 3]>> {
        self.get_tuple_array(name, "vector3")
    }

    pub fn get_normal3_array(&self, name: &str) -> Result<Vec<[f32; 3]>> {
        self.get_tuple_array(name, "normal")
    }

    // ---- spectra ---------------------------------------------------------

    /// pbrt-v4 `extractSpectrumArray`: the spectra a parameter holds, or
    /// `None` when its type is not a spectrum type. Marks it looked up.
    fn extract_spectrum_array(
        &self,
        p: &ParsedParameter,
        ty: SpectrumType,
        reporter: &mut Reporter,
    ) -> Result<Option<Vec<SpectrumValue>>> {
        match p.ty.as_str() {
            "rgb" => {
                check_array_count(p, p.floats.len(), 3)?;
                let cs = p.color_space.unwrap_or(self.color_space);
                let mut out = Vec::with_capacity(p.floats.len() / 3);
                for c in p.floats.chunks_exact(3) {
                    let rgb = [c[0], c[1], c[2]];
                    if rgb.iter().any(|&v| v < 0.0) {
                        return Err(fatal(
                            &p.loc,
                            format!("RGB parameter \"{}\" has negative component.", p.name),
                        ));
                    }
                    if ty == SpectrumType::Albedo && rgb.iter().any(|&v| v > 1.0) {
                        return Err(fatal(
                            &p.loc,
                            format!("RGB parameter \"{}\" has > 1 component.", p.name),
                        ));
                    }
                    out.push(SpectrumValue::Rgb {
                        rgb,
                        color_space: cs,
                    });
                }
                p.looked_up.set(true);
                Ok(Some(out))
            }
            "blackbody" => {
                check_array_count(p, p.floats.len(), 1)?;
                p.looked_up.set(true);
                Ok(Some(
                    p.floats
                        .iter()
                        .map(|&t| SpectrumValue::Blackbody(t))
                        .collect(),
                ))
            }
            "spectrum" if !p.floats.is_empty() => {
                if p.floats.len() % 2 != 0 {
                    return Err(fatal(
                        &p.loc,
                        format!("Found odd number of values for \"{}\"", p.name),
                    ));
                }
                let n = p.floats.len() / 2;
                if n == 1 {
                    reporter.warning(
                        Some(&p.loc),
                        "Specified spectrum is only non-zero at a single wavelength. This is probably unintended.",
                    );
                }
                let mut pairs: Vec<(f32, f32)> = Vec::with_capacity(n);
                for (i, c) in p.floats.chunks_exact(2).enumerate() {
                    if let Some(&(prev, _)) = pairs.last() {
                        if c[0] <= prev {
                            return Err(fatal(
                                &p.loc,
                                format!(
                                    "Spectrum description invalid: at {}'th entry, wavelengths aren't increasing: \
                                     {} >= {}.",
                                    i - 1,
                                    format_float(prev),
                                    format_float(c[0])
                                ),
                            ));
                        }
                    }
                    pairs.push((c[0], c[1]));
                }
                p.looked_up.set(true);
                Ok(Some(vec![SpectrumValue::PiecewiseLinear(pairs)]))
            }
            "spectrum" if !p.strings.is_empty() => {
                p.looked_up.set(true);
                Ok(Some(
                    p.strings
                        .iter()
                        .map(|s| {
                            if is_named_spectrum(s) {
                                SpectrumValue::Named(s.clone())
                            } else {
                                SpectrumValue::File(PathBuf::from(s))
                            }
                        })
                        .collect(),
                ))
            }
            _ => Ok(None),
        }
    }

    /// The one spectrum parameter `name` (`rgb`, `blackbody` or `spectrum`),
    /// or `None`. Values are checked against `ty` as pbrt-v4 does.
    pub fn get_one_spectrum(
        &self,
        name: &str,
        ty: SpectrumType,
        reporter: &mut Reporter,
    ) -> Result<Option<SpectrumValue>> {
        for p in self.params.iter().filter(|p| p.name == name) {
            if let Some(mut s) = self.extract_spectrum_array(p, ty, reporter)? {
                if s.len() > 1 {
                    return Err(fatal(
                        &p.loc,
                        format!("More than one value provided for parameter \"{}\".", name),
                    ));
                }
                if let Some(v) = s.pop() {
                    return Ok(Some(v));
                }
            }
        }
        Ok(None)
    }

    pub fn get_spectrum_array(
        &self,
        name: &str,
        ty: SpectrumType,
        reporter: &mut Reporter,
    ) -> Result<Vec<SpectrumValue>> {
        for p in self.params.iter().filter(|p| p.name == name) {
            if let Some(s) = self.extract_spectrum_array(p, ty, reporter)? {
                if !s.is_empty() {
                    return Ok(s);
                }
            }
        }
        Ok(Vec::new())
    }

    // ---- textures --------------------------------------------------------

    /// The texture name of `"texture name"`, or `None` (pbrt-v4 `GetTexture`).
    pub fn get_texture(&self, name: &str) -> Result<Option<String>> {
        for p in &self.params {
            if p.name != name || p.ty != "texture" {
                continue;
            }
            if p.strings.is_empty() {
                return Err(fatal(
                    &p.loc,
                    format!("No string values provided for parameter \"{}\".", name),
                ));
            }
            if p.strings.len() > 1 {
                return Err(fatal(
                    &p.loc,
                    format!("More than one value provided for parameter \"{}\".", name),
                ));
            }
            p.looked_up.set(true);
            return Ok(Some(p.strings[0].clone()));
        }
        Ok(None)
    }

    fn texture_reference<'a>(
        &self,
        p: &'a ParsedParameter,
        name: &str,
        what: &str,
        exists: &dyn Fn(&str) -> bool,
    ) -> Result<&'a str> {
        if p.strings.is_empty() {
            return Err(fatal(
                &p.loc,
                format!("No texture name provided for parameter \"{}\".", name),
            ));
        }
        if p.strings.len() != 1 {
            return Err(fatal(
                &p.loc,
                format!(
                    "More than one texture name provided for parameter \"{}\".",
                    name
                ),
            ));
        }
        p.looked_up.set(true);
        let tex = p.strings[0].as_str();
        if !exists(tex) {
            return Err(fatal(
                &p.loc,
                format!(
                    "Couldn't find {} texture named \"{}\" for parameter \"{}\"",
                    what, tex, p.name
                ),
            ));
        }
        Ok(tex)
    }

    /// A "float texture" parameter (`texture` or `float`), or `None`
    /// (pbrt-v4 `GetFloatTextureOrNull`). `exists` says whether a float
    /// texture of that name is defined.
    pub fn get_float_texture_or_none(
        &self,
        name: &str,
        exists: &dyn Fn(&str) -> bool,
    ) -> Result<Option<FloatTextureParam>> {
        for p in self.params.iter().filter(|p| p.name == name) {
            match p.ty.as_str() {
                "texture" => {
                    let tex = self.texture_reference(p, name, "float", exists)?;
                    return Ok(Some(FloatTextureParam::Texture(tex.to_string())));
                }
                "float" => {
                    return Ok(Some(FloatTextureParam::Value(
                        self.get_one_float(name, 0.0)?,
                    )))
                }
                _ => {}
            }
        }
        Ok(None)
    }

    /// As [`ParameterDictionary::get_float_texture_or_none`], falling back
    /// to a constant.
    pub fn get_float_texture(
        &self,
        name: &str,
        default: f32,
        exists: &dyn Fn(&str) -> bool,
    ) -> Result<FloatTextureParam> {
        Ok(self
            .get_float_texture_or_none(name, exists)?
            .unwrap_or(FloatTextureParam::Value(default)))
    }

    /// A "spectrum texture" parameter (`texture`, `rgb`, `spectrum` or
    /// `blackbody`), or `None` (pbrt-v4 `GetSpectrumTextureOrNull`). An `rgb`
    /// constant here uses the dictionary's colour space, as pbrt-v4 does.
    pub fn get_spectrum_texture_or_none(
        &self,
        name: &str,
        ty: SpectrumType,
        exists: &dyn Fn(&str) -> bool,
        reporter: &mut Reporter,
    ) -> Result<Option<SpectrumTextureParam>> {
        for p in self.params.iter().filter(|p| p.name == name) {
            match p.ty.as_str() {
                "texture" => {
                    let tex = self.texture_reference(p, name, "spectrum", exists)?;
                    return Ok(Some(SpectrumTextureParam::Texture(tex.to_string())));
                }
                "rgb" => {
                    if p.floats.len() != 3 {
                        return Err(fatal(
                            &p.loc,
                            format!(
                                "Didn't find three values for \"rgb\" parameter \"{}\".",
                                p.name
                            ),
                        ));
                    }
                    p.looked_up.set(true);
                    let rgb = [p.floats[0], p.floats[1], p.floats[2]];
                    if rgb.iter().any(|&v| v < 0.0) {
                        return Err(fatal(
                            &p.loc,
                            format!("Negative value provided for RGB parameter \"{}\".", p.name),
                        ));
                    }
                    if ty == SpectrumType::Albedo && rgb.iter().any(|&v| v > 1.0) {
                        return Err(fatal(
                            &p.loc,
                            format!(
                                "RGB parameter \"{}\" used as an albedo has > 1 component.",
                                p.name
                            ),
                        ));
                    }
                    let value = SpectrumValue::Rgb {
                        rgb,
                        color_space: self.color_space,
                    };
                    return Ok(Some(SpectrumTextureParam::Value(value)));
                }
                "spectrum" | "blackbody" => {
                    return Ok(self
                        .get_one_spectrum(name, ty, reporter)?
                        .map(SpectrumTextureParam::Value));
                }
                _ => {}
            }
        }
        Ok(None)
    }

    // ---- --upgrade helpers ---------------------------------------------

    /// The first `rgb` parameter's first three values (pbrt-v4
    /// `GetOneRGB`, used by `--upgrade`; does not mark it).
    pub fn get_one_rgb(&self, name: &str) -> Result<Option<[f32; 3]>> {
        match self.find(name, "rgb") {
            None => Ok(None),
            Some(p) if p.floats.len() < 3 => Err(fatal(
                &p.loc,
                format!("Insufficient values for \"rgb\" parameter \"{}\".", p.name),
            )),
            Some(p) => Ok(Some([p.floats[0], p.floats[1], p.floats[2]])),
        }
    }

    /// All triples of the first `rgb` parameter called `name` (pbrt-v4
    /// `GetRGBArray`).
    pub fn get_rgb_array(&self, name: &str) -> Result<Vec<[f32; 3]>> {
        match self.find(name, "rgb") {
            None => Ok(Vec::new()),
            Some(p) => {
                if p.floats.len() % 3 != 0 {
                    // pbrt-v4's format string here lacks its arguments; we name the parameter.
                    return Err(fatal(
                        &p.loc,
                        format!("Number of values given for \"rgb\" parameter \"{}\" isn't a multiple of 3.", p.name),
                    ));
                }
                p.looked_up.set(true);
                Ok(p.floats
                    .chunks_exact(3)
                    .map(|c| [c[0], c[1], c[2]])
                    .collect())
            }
        }
    }

    /// v3's two-value `blackbody [T scale]`: drops the scale from every such
    /// parameter and returns the product of the scales (pbrt-v4
    /// `UpgradeBlackbody`).
    pub fn upgrade_blackbody(&mut self, name: &str) -> Result<f32> {
        let mut scale = 1.0;
        for p in self
            .params
            .iter_mut()
            .filter(|p| p.name == name && p.ty == "blackbody")
        {
            if p.floats.len() != 2 {
                return Err(fatal(
                    &p.loc,
                    "Expected two values for legacy \"blackbody\" parameter.".to_string(),
                ));
            }
            scale *= p.floats[1];
            p.floats.pop();
        }
        Ok(scale)
    }

    /// Removes the first parameter of this name and type.
    pub fn remove(&mut self, name: &str, ty: &str) {
        if let Some(i) = self
            .params
            .iter()
            .position(|p| p.name == name && p.ty == ty)
        {
            self.params.remove(i);
            if i < self.n_owned as usize {
                self.n_owned -= 1;
            }
        }
    }

    pub fn remove_float(&mut self, name: &str) {
        self.remove(name, "float")
    }
    pub fn remove_int(&mut self, name: &str) {
        self.remove(name, "integer")
    }
    pub fn remove_bool(&mut self, name: &str) {
        self.remove(name, "bool")
    }
    pub fn remove_point2(&mut self, name: &str) {
        self.remove(name, "point2")
    }
    pub fn remove_vector2(&mut self, name: &str) {
        self.remove(name, "vector2")
    }
    pub fn remove_point3(&mut self, name: &str) {
        self.remove(name, "point3")
    }
    pub fn remove_vector3(&mut self, name: &str) {
        self.remove(name, "vector3")
    }
    pub fn remove_normal3(&mut self, name: &str) {
        self.remove(name, "normal")
    }
    pub fn remove_string(&mut self, name: &str) {
        self.remove(name, "string")
    }
    pub fn remove_texture(&mut self, name: &str) {
        self.remove(name, "texture")
    }
    /// Removes one each of `spectrum`, `rgb` and `blackbody` called `name`.
    pub fn remove_spectrum(&mut self, name: &str) {
        self.remove(name, "spectrum");
        self.remove(name, "rgb");
        self.remove(name, "blackbody");
    }

    /// Renames every parameter called `before`.
    pub fn rename_parameter(&mut self, before: &str, after: &str) {
        for p in self.params.iter_mut().filter(|p| p.name == before) {
            p.name = after.to_string();
        }
    }

    /// Rewrites `texture` references through `renames` (old → new name).
    pub fn rename_used_textures(&mut self, renames: &HashMap<String, String>) {
        for p in self.params.iter_mut().filter(|p| p.ty == "texture") {
            if let Some(first) = p.strings.first_mut() {
                if let Some(new) = renames.get(first.as_str()) {
                    *first = new.clone();
                }
            }
        }
    }

    // ---- unused ----------------------------------------------------------

    /// pbrt-v4 `ReportUnused`: the first parameter nobody looked up is an
    /// error, unless it came from `Attribute` or a used parameter of the
    /// same type and name shadows it.
    pub fn report_unused(&self) -> Result<()> {
        let mut seen: Vec<(&str, &str)> = Vec::new();
        for p in &self.params {
            if p.may_be_unused {
                continue;
            }
            let have_seen = seen.iter().any(|&(t, n)| t == p.ty && n == p.name);
            if p.looked_up.get() {
                if !have_seen {
                    seen.push((&p.ty, &p.name));
                }
            } else if !have_seen {
                return Err(fatal(&p.loc, format!("\"{}\": unused parameter.", p.name)));
            }
        }
        Ok(())
    }
}

fn check_array_count(p: &ParsedParameter, count: usize, n: usize) -> Result<()> {
    if count == 0 {
        return Err(fatal(
            &p.loc,
            format!("No values provided for \"{}\".", p.name),
        ));
    }
    if count % n != 0 {
        return Err(fatal(
            &p.loc,
            format!(
                "Number of values provided for \"{}\" not a multiple of {}",
                p.name, n
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    fn loc(line: u32) -> FileLoc {
        FileLoc::new(Arc::from("t.pbrt"), line, 0)
    }

    fn fp(ty: &str, name: &str, v: &[f32], line: u32) -> ParsedParameter {
        let mut p = ParsedParameter::new(ty, name, loc(line));
        p.floats = v.to_vec();
        p
    }

    fn ip(name: &str, v: &[i32], line: u32) -> ParsedParameter {
        let mut p = ParsedParameter::new("integer", name, loc(line));
        p.ints = v.to_vec();
        p
    }

    fn sp(ty: &str, name: &str, v: &[&str], line: u32) -> ParsedParameter {
        let mut p = ParsedParameter::new(ty, name, loc(line));
        p.strings = v.iter().map(|s| s.to_string()).collect();
        p
    }

    fn bp(name: &str, v: &[bool], line: u32) -> ParsedParameter {
        let mut p = ParsedParameter::new("bool", name, loc(line));
        p.bools = v.to_vec();
        p
    }

    fn attr(mut p: ParsedParameter, cs: NamedColorSpace) -> ParsedParameter {
        p.may_be_unused = true;
        p.color_space = Some(cs);
        p
    }

    fn dict(ps: Vec<ParsedParameter>) -> ParameterDictionary {
        ParameterDictionary::new(ps, NamedColorSpace::Srgb).unwrap()
    }

    fn msg<T: std::fmt::Debug>(r: Result<T>) -> String {
        r.unwrap_err().message
    }

    #[test]
    fn typed_getters_and_defaults() {
        let d = dict(vec![
            fp("float", "f", &[1.5], 1),
            ip("i", &[7], 2),
            bp("b", &[true], 3),
            sp("string", "s", &["hi"], 4),
            fp("point2", "p2", &[1.0, 2.0], 5),
            fp("vector2", "v2", &[3.0, 4.0], 6),
            fp("point3", "p3", &[1.0, 2.0, 3.0], 7),
            fp("vector3", "v3", &[4.0, 5.0, 6.0], 8),
            fp("normal", "n", &[0.0, 0.0, 1.0], 9),
        ]);
        assert_eq!(d.get_one_float("f", 0.0).unwrap(), 1.5);
        assert_eq!(d.get_one_float("missing", 9.0).unwrap(), 9.0);
        assert_eq!(d.get_one_int("i", 0).unwrap(), 7);
        assert!(d.get_one_bool("b", false).unwrap());
        assert_eq!(d.get_one_string("s", "").unwrap(), "hi");
        assert_eq!(d.get_one_point2("p2", [0.0; 2]).unwrap(), [1.0, 2.0]);
        assert_eq!(d.get_one_vector2("v2", [0.0; 2]).unwrap(), [3.0, 4.0]);
        assert_eq!(d.get_one_point3("p3", [0.0; 3]).unwrap(), [1.0, 2.0, 3.0]);
        assert_eq!(d.get_one_vector3("v3", [0.0; 3]).unwrap(), [4.0, 5.0, 6.0]);
        assert_eq!(d.get_one_normal3("n", [0.0; 3]).unwrap(), [0.0, 0.0, 1.0]);
        // A different type of the same name is not a match.
        assert_eq!(d.get_one_int("f", 3).unwrap(), 3);
        d.report_unused().unwrap();
    }

    #[test]
    fn later_duplicate_wins_and_shadowed_is_not_unused() {
        let d = dict(vec![
            fp("float", "radius", &[1.0], 1),
            fp("float", "radius", &[2.0], 2),
        ]);
        assert_eq!(d.get_one_float("radius", 0.0).unwrap(), 2.0);
        d.report_unused().unwrap();
    }

    #[test]
    fn directive_beats_attributes_and_later_attributes_beat_earlier() {
        let attrs = vec![
            attr(fp("float", "radius", &[10.0], 1), NamedColorSpace::Srgb),
            attr(fp("float", "radius", &[20.0], 2), NamedColorSpace::Srgb),
            attr(fp("float", "zmax", &[5.0], 3), NamedColorSpace::Srgb),
        ];
        let d =
            ParameterDictionary::with_attributes(vec![], &attrs, NamedColorSpace::Srgb).unwrap();
        assert_eq!(d.get_one_float("radius", 0.0).unwrap(), 20.0);
        let d = ParameterDictionary::with_attributes(
            vec![fp("float", "radius", &[1.0], 4)],
            &attrs,
            NamedColorSpace::Srgb,
        )
        .unwrap();
        assert_eq!(d.get_one_float("radius", 0.0).unwrap(), 1.0);
        // Unread attributes are never reported.
        d.report_unused().unwrap();
        assert_eq!(d.owned_params().len(), 1);
    }

    #[test]
    fn unused_parameter_is_reported_at_its_location() {
        let d = dict(vec![
            fp("float", "radius", &[1.0], 1),
            fp("float", "radious", &[2.0], 5),
        ]);
        d.get_one_float("radius", 0.0).unwrap();
        let e = d.report_unused().unwrap_err();
        assert_eq!(e.message, "\"radious\": unused parameter.");
        assert_eq!(e.loc.unwrap().line, 5);
        // Wrong type given: the default is used and the parameter is unused.
        let d = dict(vec![ip("radius", &[1], 3)]);
        assert_eq!(d.get_one_float("radius", 0.5).unwrap(), 0.5);
        assert_eq!(msg(d.report_unused()), "\"radius\": unused parameter.");
    }

    #[test]
    fn value_count_errors() {
        let d = dict(vec![
            fp("float", "f", &[1.0, 2.0], 1),
            fp("point3", "p", &[1.0, 2.0], 2),
        ]);
        assert_eq!(
            msg(d.get_one_float("f", 0.0)),
            "Expected 1 values for parameter \"f\"."
        );
        assert_eq!(
            msg(d.get_one_point3("p", [0.0; 3])),
            "Expected 3 values for parameter \"p\"."
        );
        assert_eq!(
            msg(d.get_point3_array("p")),
            "Number of values provided for \"p\" not a multiple of 3"
        );
        assert_eq!(d.get_float_array("f").unwrap(), vec![1.0, 2.0]);
        let d = dict(vec![fp("point2", "uv", &[0.0, 1.0, 2.0, 3.0], 1)]);
        assert_eq!(
            d.get_point2_array("uv").unwrap(),
            vec![[0.0, 1.0], [2.0, 3.0]]
        );
        // Empty values: only reachable without the type check.
        let d = ParameterDictionary::unchecked(
            vec![fp("float", "f", &[], 1)],
            &[],
            NamedColorSpace::Srgb,
        );
        assert_eq!(
            msg(d.get_one_float("f", 0.0)),
            "No values provided for parameter \"f\"."
        );
        assert_eq!(msg(d.get_float_array("f")), "No values provided for \"f\".");
    }

    #[test]
    fn parameter_type_check() {
        let e = ParameterDictionary::new(
            vec![fp("point", "P", &[1.0, 2.0, 3.0], 4)],
            NamedColorSpace::Srgb,
        )
        .unwrap_err();
        assert_eq!(e.message, "\"point\": unknown parameter type");
        assert_eq!(e.loc.unwrap().line, 4);
        assert_eq!(
            msg(ParameterDictionary::new(
                vec![fp("normal3", "N", &[1.0, 2.0, 3.0], 1)],
                NamedColorSpace::Srgb
            )),
            "\"normal3\": unknown parameter type"
        );
        assert_eq!(
            msg(ParameterDictionary::new(
                vec![sp("bool", "b", &["true"], 1)],
                NamedColorSpace::Srgb
            )),
            "\"b\": non-Boolean values provided for Boolean-valued parameter"
        );
        assert_eq!(
            msg(ParameterDictionary::new(
                vec![sp("float", "f", &["x"], 1)],
                NamedColorSpace::Srgb
            )),
            "\"f\": non-numeric values provided for numeric-valued parameter"
        );
        assert_eq!(
            msg(ParameterDictionary::new(
                vec![fp("string", "s", &[1.0], 1)],
                NamedColorSpace::Srgb
            )),
            "\"s\": non-string values provided for string-valued parameter"
        );
        assert_eq!(
            msg(ParameterDictionary::new(
                vec![bp("spectrum", &[true], 1)]
                    .into_iter()
                    .map(|mut p| {
                        p.ty = "spectrum".into();
                        p
                    })
                    .collect(),
                NamedColorSpace::Srgb
            )),
            "\"spectrum\": expecting string or numeric-valued parameter for spectrum parameter"
        );
        // Attribute parameters are checked too.
        let attrs = vec![attr(
            fp("color", "Kd", &[1.0, 1.0, 1.0], 9),
            NamedColorSpace::Srgb,
        )];
        assert_eq!(
            msg(ParameterDictionary::with_attributes(
                vec![],
                &attrs,
                NamedColorSpace::Srgb
            )),
            "\"color\": unknown parameter type"
        );
    }

    #[test]
    fn spectrum_lookups() {
        let mut r = Reporter::silent();
        let d = ParameterDictionary::new(
            vec![
                fp("rgb", "Kd", &[0.1, 0.2, 0.3], 1),
                fp("blackbody", "L", &[6500.0], 2),
                fp("spectrum", "eta", &[400.0, 1.5, 500.0, 1.6], 3),
                sp("spectrum", "k", &["metal-Cu-k"], 4),
                sp("spectrum", "file", &["my.spd"], 5),
            ],
            NamedColorSpace::Rec2020,
        )
        .unwrap();
        assert_eq!(
            d.get_one_spectrum("Kd", SpectrumType::Albedo, &mut r)
                .unwrap(),
            Some(SpectrumValue::Rgb {
                rgb: [0.1, 0.2, 0.3],
                color_space: NamedColorSpace::Rec2020
            })
        );
        assert_eq!(
            d.get_one_spectrum("L", SpectrumType::Illuminant, &mut r)
                .unwrap(),
            Some(SpectrumValue::Blackbody(6500.0))
        );
        assert_eq!(
            d.get_one_spectrum("eta", SpectrumType::Unbounded, &mut r)
                .unwrap(),
            Some(SpectrumValue::PiecewiseLinear(vec![
                (400.0, 1.5),
                (500.0, 1.6)
            ]))
        );
        assert_eq!(
            d.get_one_spectrum("k", SpectrumType::Unbounded, &mut r)
                .unwrap(),
            Some(SpectrumValue::Named("metal-Cu-k".into()))
        );
        assert_eq!(
            d.get_one_spectrum("file", SpectrumType::Unbounded, &mut r)
                .unwrap(),
            Some(SpectrumValue::File("my.spd".into()))
        );
        assert_eq!(
            d.get_one_spectrum("none", SpectrumType::Albedo, &mut r)
                .unwrap(),
            None
        );
        d.report_unused().unwrap();
        assert!(r.diagnostics.is_empty());
    }

    #[test]
    fn spectrum_errors() {
        let mut r = Reporter::silent();
        let d = dict(vec![fp("rgb", "Kd", &[0.5, -0.1, 0.2], 1)]);
        assert_eq!(
            msg(d.get_one_spectrum("Kd", SpectrumType::Unbounded, &mut r)),
            "RGB parameter \"Kd\" has negative component."
        );
        let d = dict(vec![fp("rgb", "Kd", &[0.5, 1.1, 0.2], 1)]);
        assert_eq!(
            msg(d.get_one_spectrum("Kd", SpectrumType::Albedo, &mut r)),
            "RGB parameter \"Kd\" has > 1 component."
        );
        // Above 1 is fine when not an albedo.
        assert!(d
            .get_one_spectrum("Kd", SpectrumType::Illuminant, &mut r)
            .unwrap()
            .is_some());
        let d = dict(vec![fp("rgb", "Kd", &[0.5, 0.1, 0.2, 0.3], 1)]);
        assert_eq!(
            msg(d.get_one_spectrum("Kd", SpectrumType::Albedo, &mut r)),
            "Number of values provided for \"Kd\" not a multiple of 3"
        );
        let d = dict(vec![fp("rgb", "Kd", &[0.5, 0.1, 0.2, 0.3, 0.2, 0.1], 1)]);
        assert_eq!(
            msg(d.get_one_spectrum("Kd", SpectrumType::Albedo, &mut r)),
            "More than one value provided for parameter \"Kd\"."
        );
        assert_eq!(
            d.get_spectrum_array("Kd", SpectrumType::Albedo, &mut r)
                .unwrap()
                .len(),
            2
        );
        let d = dict(vec![fp("spectrum", "s", &[400.0, 1.0, 500.0], 1)]);
        assert_eq!(
            msg(d.get_one_spectrum("s", SpectrumType::Albedo, &mut r)),
            "Found odd number of values for \"s\""
        );
        let d = dict(vec![fp(
            "spectrum",
            "s",
            &[400.0, 1.0, 500.0, 1.0, 450.0, 1.0],
            1,
        )]);
        assert_eq!(
            msg(d.get_one_spectrum("s", SpectrumType::Albedo, &mut r)),
            "Spectrum description invalid: at 1'th entry, wavelengths aren't increasing: 500 >= 450."
        );
        let d = dict(vec![fp("spectrum", "s", &[400.0, 1.0, 400.0, 1.0], 1)]);
        assert!(d
            .get_one_spectrum("s", SpectrumType::Albedo, &mut r)
            .is_err());
        assert!(r.diagnostics.is_empty());
        let d = dict(vec![fp("spectrum", "s", &[550.0, 1.0], 7)]);
        assert!(d
            .get_one_spectrum("s", SpectrumType::Albedo, &mut r)
            .unwrap()
            .is_some());
        assert_eq!(r.warnings().count(), 1);
        assert_eq!(
            r.diagnostics[0].message,
            "Specified spectrum is only non-zero at a single wavelength. This is probably unintended."
        );
        assert_eq!(r.diagnostics[0].loc.as_ref().unwrap().line, 7);
    }

    #[test]
    fn attribute_rgb_keeps_its_colour_space() {
        let mut r = Reporter::silent();
        let attrs = vec![attr(
            fp("rgb", "Kd", &[0.1, 0.2, 0.3], 1),
            NamedColorSpace::DciP3,
        )];
        let d =
            ParameterDictionary::with_attributes(vec![], &attrs, NamedColorSpace::Srgb).unwrap();
        assert_eq!(
            d.get_one_spectrum("Kd", SpectrumType::Albedo, &mut r)
                .unwrap(),
            Some(SpectrumValue::Rgb {
                rgb: [0.1, 0.2, 0.3],
                color_space: NamedColorSpace::DciP3
            })
        );
    }

    #[test]
    fn texture_lookups() {
        let mut r = Reporter::silent();
        let known = |n: &str| n == "checks";
        let d = dict(vec![
            sp("texture", "roughness", &["checks"], 1),
            fp("float", "sigma", &[0.3], 2),
            sp("texture", "Kd", &["checks"], 3),
            fp("rgb", "Ks", &[0.2, 0.2, 0.2], 4),
            fp("blackbody", "L", &[3000.0], 5),
            sp("texture", "bad", &["nope"], 6),
        ]);
        assert_eq!(
            d.get_float_texture_or_none("roughness", &known).unwrap(),
            Some(FloatTextureParam::Texture("checks".into()))
        );
        assert_eq!(
            d.get_float_texture("sigma", 0.0, &known).unwrap(),
            FloatTextureParam::Value(0.3)
        );
        assert_eq!(
            d.get_float_texture("absent", 0.25, &known).unwrap(),
            FloatTextureParam::Value(0.25)
        );
        assert_eq!(
            d.get_spectrum_texture_or_none("Kd", SpectrumType::Albedo, &known, &mut r)
                .unwrap(),
            Some(SpectrumTextureParam::Texture("checks".into()))
        );
        assert_eq!(
            d.get_spectrum_texture_or_none("Ks", SpectrumType::Albedo, &known, &mut r)
                .unwrap(),
            Some(SpectrumTextureParam::Value(SpectrumValue::Rgb {
                rgb: [0.2, 0.2, 0.2],
                color_space: NamedColorSpace::Srgb
            }))
        );
        assert_eq!(
            d.get_spectrum_texture_or_none("L", SpectrumType::Illuminant, &known, &mut r)
                .unwrap(),
            Some(SpectrumTextureParam::Value(SpectrumValue::Blackbody(
                3000.0
            )))
        );
        assert_eq!(
            msg(d.get_float_texture_or_none("bad", &known)),
            "Couldn't find float texture named \"nope\" for parameter \"bad\""
        );
        assert_eq!(
            msg(d.get_spectrum_texture_or_none("bad", SpectrumType::Albedo, &known, &mut r)),
            "Couldn't find spectrum texture named \"nope\" for parameter \"bad\""
        );
        d.report_unused().unwrap();

        let d = dict(vec![fp("rgb", "Kd", &[2.0, 0.0, 0.0], 1)]);
        assert_eq!(
            msg(d.get_spectrum_texture_or_none("Kd", SpectrumType::Albedo, &known, &mut r)),
            "RGB parameter \"Kd\" used as an albedo has > 1 component."
        );
        let d = dict(vec![fp("rgb", "Kd", &[-2.0, 0.0, 0.0], 1)]);
        assert_eq!(
            msg(d.get_spectrum_texture_or_none("Kd", SpectrumType::Unbounded, &known, &mut r)),
            "Negative value provided for RGB parameter \"Kd\"."
        );
        let d = dict(vec![fp("rgb", "Kd", &[0.1, 0.1], 1)]);
        assert_eq!(
            msg(d.get_spectrum_texture_or_none("Kd", SpectrumType::Unbounded, &known, &mut r)),
            "Didn't find three values for \"rgb\" parameter \"Kd\"."
        );
        let d = dict(vec![sp("texture", "t", &["a", "b"], 1)]);
        assert_eq!(
            msg(d.get_float_texture_or_none("t", &known)),
            "More than one texture name provided for parameter \"t\"."
        );
        assert_eq!(
            msg(d.get_texture("t")),
            "More than one value provided for parameter \"t\"."
        );
        let d = dict(vec![sp("texture", "t", &["checks"], 1)]);
        assert_eq!(d.get_texture("t").unwrap().as_deref(), Some("checks"));
    }

    #[test]
    fn editing_helpers() {
        let mut d = dict(vec![
            fp("float", "a", &[1.0], 1),
            fp("rgb", "Kd", &[1.0, 1.0, 1.0], 2),
            sp("texture", "Ks", &["old"], 3),
            fp("blackbody", "L", &[5000.0, 3.0], 4),
        ]);
        d.rename_parameter("Kd", "reflectance");
        assert!(d.find("reflectance", "rgb").is_some());
        let mut m = HashMap::new();
        m.insert("old".to_string(), "new".to_string());
        d.rename_used_textures(&m);
        assert_eq!(
            d.find("Ks", "texture").unwrap().strings,
            vec!["new".to_string()]
        );
        assert_eq!(d.upgrade_blackbody("L").unwrap(), 3.0);
        assert_eq!(d.find("L", "blackbody").unwrap().floats, vec![5000.0]);
        d.remove_float("a");
        d.remove_spectrum("reflectance");
        d.remove_spectrum("L");
        d.remove_texture("Ks");
        assert!(d.is_empty());
    }

    #[test]
    fn equality_ignores_locations_and_use() {
        let a = dict(vec![fp("float", "f", &[1.0], 1)]);
        let b = dict(vec![fp("float", "f", &[1.0], 99)]);
        b.get_one_float("f", 0.0).unwrap();
        assert_eq!(a, b);
        let c =
            ParameterDictionary::new(vec![fp("float", "f", &[1.0], 1)], NamedColorSpace::Rec2020)
                .unwrap();
        assert_ne!(a, c);
        // Different names in either order: equal (no lookup can tell).
        let x = dict(vec![
            fp("float", "a", &[1.0], 1),
            fp("float", "b", &[2.0], 2),
        ]);
        let y = dict(vec![
            fp("float", "b", &[2.0], 1),
            fp("float", "a", &[1.0], 2),
        ]);
        assert_eq!(x, y);
        // The same name in the other order: a lookup gives another value.
        let x = dict(vec![
            fp("float", "r", &[1.0], 1),
            fp("float", "r", &[2.0], 2),
        ]);
        let y = dict(vec![
            fp("float", "r", &[2.0], 1),
            fp("float", "r", &[1.0], 2),
        ]);
        assert_ne!(
            x.get_one_float("r", 0.0).unwrap(),
            y.get_one_float("r", 0.0).unwrap()
        );
        assert_ne!(x, y);
        // A texture and an rgb of one name: order decides which a spectrum
        // texture lookup sees, so it counts.
        let x = dict(vec![
            sp("texture", "Kd", &["t"], 1),
            fp("rgb", "Kd", &[1.0, 1.0, 1.0], 2),
        ]);
        let y = dict(vec![
            fp("rgb", "Kd", &[1.0, 1.0, 1.0], 1),
            sp("texture", "Kd", &["t"], 2),
        ]);
        assert_ne!(x, y);
    }
}
