//! `pbrt --upgrade`: the pbrt-v3 → pbrt-v4 rewrites (spec §2.9), as
//! pbrt-v4's `FormattingParserTarget` makes them (`parser.cpp`, from
//! `FormattingParserTarget::PixelFilter` to the end, and the dictionary
//! editing helpers in `paramdict.cpp`).
//!
//! [`ParamList`] is a directive's parameter list with pbrt-v4's
//! `ParameterDictionary` lookup rule (the last-written parameter of a name
//! and type wins) and its editing helpers (`Remove*`, `RenameParameter`,
//! `RenameUsedTextures`, `UpgradeBlackbody`). [`Upgrader`] keeps the state
//! that spans directives (which textures, named materials and object
//! instances were defined, and their renamings) and rewrites one directive
//! at a time into a [`Rewrite`]: the new directive name, lines to print
//! after the directive line (`extra`, pre-rendered in pbrt-v4's exact text),
//! and whether an error stopped the directive from being printed.
//!
//! Deliberate deviations from pbrt-v4, each so that the upgraded scene loads
//! in pbrt-v4 with the meaning the v3 scene had:
//! * Integrator `lightsamplestrategy` becomes `"string lightsampler"` (the
//!   name v4 reads) for every value, `spatial` mapped to `bvh`; pbrt-v4
//!   writes `"string lightsamplestrategy" "bvh"` for `spatial` only, which v4
//!   then rejects as an unused parameter.
//! * imagemap/ptex float `gamma` becomes `"string encoding" "gamma g"` on its
//!   own line; pbrt-v4 writes the parameter name with a stray trailing space
//!   and no newline after it.
//! * A medium whose `"string type"` is `heterogeneous` gets type
//!   `uniformgrid`; pbrt-v4 instead renames a medium *named* `heterogeneous`.
//! * `uber`: the `eta` converted from `index` is kept when the result is
//!   `coateddiffuse` (and dropped for `diffuse`, which has no `eta`);
//!   pbrt-v4 always drops it (its early `return ""` discards the text made
//!   from `index`), so the coating's index of refraction was lost.
//! * Renamed named materials are also followed by later `NamedMaterial`
//!   directives and by `mix`'s `namedmaterial1/2`; pbrt-v4 only renames the
//!   definition, so later uses silently referred to the first definition.
//! * A `mix` already in v4 form (`"string materials"`, no
//!   `namedmaterial1/2`) is left as it is; pbrt-v4 reports both
//!   `namedmaterial` parameters missing.
//! * Textures are tracked per kind (float / spectrum), as v4 keeps them in
//!   two namespaces, so a float and a spectrum texture of one name are not a
//!   redefinition; and a redefinition's own texture references are resolved
//!   before it is added, so `Texture "a" ... "texture tex" "a"` still refers
//!   to the previous `a`. Texture references are renamed in every
//!   directive's parameters (pbrt-v4: only in Texture and materials).
//! * A one-value (v4-style) `blackbody` on a light is left alone; pbrt-v4
//!   stops with "Expected two values for legacy \"blackbody\" parameter.".
//! * `AreaLightSource` folds an existing float `scale` into the scale it
//!   computes, as `LightSource` does; pbrt-v4 would print two `scale`s.
//! * `Remove*` removes every parameter of that name and type (pbrt-v4
//!   removes one; a leftover duplicate would be an unused parameter in v4).
//! * Named spectra and spectrum files are not opened while upgrading
//!   (pbrt-v4 resolves them when it looks a spectrum up); v4 checks them
//!   when the scene loads.

use std::collections::HashMap;

use super::writer::parameter_definition;
use super::{FileLoc, ParsedParameter, Result, SceneError};
use crate::util::error::Reporter;
use crate::util::float_fmt::format_float;

/// Warnings and errors of a formatting run. Deferred errors (pbrt-v4's
/// `ErrorExitDeferred`) are counted: the run then ends with "Fatal errors
/// during scene updating.".
#[derive(Debug, Default)]
pub struct Diag {
    pub reporter: Reporter,
    pub deferred_errors: usize,
}

impl Diag {
    pub fn new(reporter: Reporter) -> Diag {
        Diag { reporter, deferred_errors: 0 }
    }
    pub fn warning(&mut self, loc: Option<&FileLoc>, message: impl Into<String>) {
        self.reporter.warning(loc, message);
    }
    /// A non-fatal error (pbrt-v4's `Error`): printed, the run goes on and
    /// still succeeds.
    pub fn error(&mut self, loc: Option<&FileLoc>, message: impl Into<String>) {
        self.reporter.error(loc, message);
    }
    /// pbrt-v4's `ErrorExitDeferred`.
    pub fn error_deferred(&mut self, loc: Option<&FileLoc>, message: impl Into<String>) {
        self.reporter.error(loc, message);
        self.deferred_errors += 1;
    }
}

fn fatal(loc: &FileLoc, message: String) -> SceneError {
    SceneError::at(loc, message)
}

/// A directive's parameters in the order written, with pbrt-v4's
/// `ParameterDictionary` lookup rule: a lookup takes the last-written
/// parameter with that name (and type).
#[derive(Clone, Debug, Default)]
pub struct ParamList {
    pub params: Vec<ParsedParameter>,
}

impl ParamList {
    pub fn new(params: Vec<ParsedParameter>) -> ParamList {
        ParamList { params }
    }

    /// Index of the winning parameter named `name` with type `ty`.
    pub fn find(&self, name: &str, ty: &str) -> Option<usize> {
        self.params.iter().rposition(|p| p.name == name && p.ty == ty)
    }

    /// The winning parameter of a name whatever its type (pbrt-v4's
    /// `loc(name)` and `ToParameterDefinition(name)`).
    pub fn find_any(&self, name: &str) -> Option<&ParsedParameter> {
        self.params.iter().rev().find(|p| p.name == name)
    }

    pub fn loc(&self, name: &str) -> Option<&FileLoc> {
        self.find_any(name).map(|p| &p.loc)
    }

    /// pbrt-v4's `lookupArray` checks: at least one value, a whole number of
    /// items.
    fn array(&self, name: &str, ty: &str, per_item: usize) -> Result<Option<&ParsedParameter>> {
        let Some(i) = self.find(name, ty) else { return Ok(None) };
        let p = &self.params[i];
        let n = p.value_count();
        if n == 0 {
            return Err(fatal(&p.loc, format!("No values provided for \"{}\".", name)));
        }
        if n % per_item != 0 {
            return Err(fatal(
                &p.loc,
                format!("Number of values provided for \"{}\" not a multiple of {}", name, per_item),
            ));
        }
        Ok(Some(p))
    }

    /// pbrt-v4's `lookupSingle` checks: exactly `per_item` values.
    fn single(&self, name: &str, ty: &str, per_item: usize) -> Result<Option<&ParsedParameter>> {
        let Some(i) = self.find(name, ty) else { return Ok(None) };
        let p = &self.params[i];
        let n = p.value_count();
        if n == 0 {
            return Err(fatal(&p.loc, format!("No values provided for parameter \"{}\".", name)));
        }
        if n != per_item {
            return Err(fatal(&p.loc, format!("Expected {} values for parameter \"{}\".", per_item, name)));
        }
        Ok(Some(p))
    }

    pub fn float_array(&self, name: &str) -> Result<Vec<f32>> {
        Ok(self.array(name, "float", 1)?.map(|p| p.floats.clone()).unwrap_or_default())
    }
    pub fn int_array(&self, name: &str) -> Result<Vec<i32>> {
        Ok(self.array(name, "integer", 1)?.map(|p| p.ints.clone()).unwrap_or_default())
    }
    pub fn bool_array(&self, name: &str) -> Result<Vec<bool>> {
        Ok(self.array(name, "bool", 1)?.map(|p| p.bools.clone()).unwrap_or_default())
    }
    /// Flat x,y pairs.
    pub fn point2_array(&self, name: &str) -> Result<Vec<f32>> {
        Ok(self.array(name, "point2", 2)?.map(|p| p.floats.clone()).unwrap_or_default())
    }
    /// Number of points in a `point3` array.
    pub fn point3_count(&self, name: &str) -> Result<usize> {
        Ok(self.array(name, "point3", 3)?.map(|p| p.floats.len() / 3).unwrap_or(0))
    }
    pub fn one_float(&self, name: &str, default: f32) -> Result<f32> {
        Ok(self.single(name, "float", 1)?.and_then(|p| p.floats.first().copied()).unwrap_or(default))
    }
    pub fn one_string(&self, name: &str, default: &str) -> Result<String> {
        Ok(self
            .single(name, "string", 1)?
            .and_then(|p| p.strings.first().cloned())
            .unwrap_or_else(|| default.to_string()))
    }

    /// pbrt-v4's `GetTexture`: the named texture, or "" when there is none.
    pub fn texture(&self, name: &str) -> Result<String> {
        let Some(i) = self.find(name, "texture") else { return Ok(String::new()) };
        let p = &self.params[i];
        match p.strings.len() {
            0 => Err(fatal(&p.loc, format!("No string values provided for parameter \"{}\".", name))),
            1 => Ok(p.strings[0].clone()),
            _ => Err(fatal(&p.loc, format!("More than one value provided for parameter \"{}\".", name))),
        }
    }

    /// pbrt-v4's `GetOneRGB`: the first three values of the winning `rgb`.
    pub fn one_rgb(&self, name: &str) -> Result<Option<[f32; 3]>> {
        let Some(i) = self.find(name, "rgb") else { return Ok(None) };
        let p = &self.params[i];
        if p.floats.len() < 3 {
            return Err(fatal(&p.loc, format!("Insufficient values for \"rgb\" parameter \"{}\".", p.name)));
        }
        Ok(Some([p.floats[0], p.floats[1], p.floats[2]]))
    }

    /// Whether pbrt-v4's `GetSpectrumArray(name)` would find a value: the
    /// first (winning) parameter of that name that is an `rgb`, `blackbody`
    /// or `spectrum` with values, checked as pbrt-v4 checks it (named
    /// spectra and spectrum files are not opened here).
    pub fn has_spectrum(&self, name: &str) -> Result<bool> {
        for p in self.params.iter().rev().filter(|p| p.name == name) {
            let per_item = match p.ty.as_str() {
                "rgb" => 3,
                "blackbody" => 1,
                "spectrum" if !p.floats.is_empty() => {
                    if p.floats.len() % 2 != 0 {
                        return Err(fatal(&p.loc, format!("Found odd number of values for \"{}\"", p.name)));
                    }
                    p.floats.len()
                }
                "spectrum" if !p.strings.is_empty() => 1,
                _ => continue,
            };
            let n = p.value_count();
            if n == 0 {
                return Err(fatal(&p.loc, format!("No values provided for \"{}\".", p.name)));
            }
            if n % per_item != 0 {
                return Err(fatal(
                    &p.loc,
                    format!("Number of values provided for \"{}\" not a multiple of {}", p.name, per_item),
                ));
            }
            if p.ty == "rgb" && p.floats.iter().any(|&v| v < 0.0) {
                return Err(fatal(&p.loc, format!("RGB parameter \"{}\" has negative component.", p.name)));
            }
            return Ok(true);
        }
        Ok(false)
    }

    /// Removes every parameter `name` of type `ty`.
    pub fn remove(&mut self, name: &str, ty: &str) {
        self.params.retain(|p| !(p.name == name && p.ty == ty));
    }

    /// pbrt-v4's `RemoveSpectrum`: `spectrum`, `rgb` and `blackbody`.
    pub fn remove_spectrum(&mut self, name: &str) {
        self.params.retain(|p| !(p.name == name && matches!(p.ty.as_str(), "spectrum" | "rgb" | "blackbody")));
    }

    /// Renames every parameter `before`, whatever its type.
    pub fn rename(&mut self, before: &str, after: &str) {
        for p in self.params.iter_mut().filter(|p| p.name == before) {
            p.name = after.to_string();
        }
    }

    /// pbrt-v4's `UpgradeBlackbody`: a legacy two-value `blackbody [T s]`
    /// keeps `T`; the product of the `s`s is returned to go into `scale`.
    /// A one-value (v4) blackbody is left alone.
    pub fn upgrade_blackbody(&mut self, name: &str) -> Result<f32> {
        let mut scale = 1.0f32;
        for p in self.params.iter_mut().filter(|p| p.name == name && p.ty == "blackbody") {
            match p.floats.len() {
                1 => {}
                2 => {
                    scale *= p.floats[1];
                    p.floats.pop();
                }
                _ => return Err(fatal(&p.loc, "Expected two values for legacy \"blackbody\" parameter.".into())),
            }
        }
        Ok(scale)
    }
}

/// How an upgraded directive is printed: `name` (with `header_suffix` on the
/// same line) as the directive's first line, then `extra` (complete lines),
/// then the remaining parameters.
#[derive(Clone, Debug, Default)]
pub struct Rewrite {
    pub name: String,
    pub header_suffix: String,
    pub extra: String,
    pub abort: Abort,
}

/// Whether a deferred error stopped the directive.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Abort {
    #[default]
    No,
    /// Print the directive line only (pbrt-v4's `LightSource` on error).
    AfterHeader,
    /// Print nothing (pbrt-v4's `Texture`, `AreaLightSource` on error).
    Everything,
}

impl Rewrite {
    fn named(name: impl Into<String>) -> Rewrite {
        Rewrite { name: name.into(), ..Rewrite::default() }
    }
}

/// Float and spectrum textures live in separate namespaces in v4.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum TexKind {
    Float,
    Spectrum,
}

/// The v3 → v4 state that spans directives.
#[derive(Debug, Default)]
pub struct Upgrader {
    /// (kind, v3 name) → (name in the output, definition sequence number).
    textures: HashMap<(TexKind, String), (String, u64)>,
    named_materials: HashMap<String, String>,
    object_instances: HashMap<String, String>,
    texture_renames: u32,
    material_renames: u32,
    instance_renames: u32,
    sequence: u64,
}

fn line(indent: &str, text: &str) -> String {
    format!("{}{}\n", indent, text)
}

fn quote(s: &str) -> String {
    super::writer::quote(s)
}

impl Upgrader {
    pub fn new() -> Upgrader {
        Upgrader::default()
    }

    /// The name a texture reference should use now: the latest renaming of
    /// a texture of that name (of whichever kind was defined last).
    fn texture_reference(&self, name: &str) -> Option<&str> {
        let f = self.textures.get(&(TexKind::Float, name.to_string()));
        let s = self.textures.get(&(TexKind::Spectrum, name.to_string()));
        match (f, s) {
            (Some(a), Some(b)) => Some(if a.1 > b.1 { &a.0 } else { &b.0 }),
            (Some(a), None) | (None, Some(a)) => Some(&a.0),
            (None, None) => None,
        }
    }

    /// pbrt-v4's `RenameUsedTextures`.
    pub fn rename_used_textures(&self, params: &mut ParamList) {
        for p in params.params.iter_mut().filter(|p| p.ty == "texture") {
            for s in p.strings.iter_mut() {
                if let Some(new) = self.texture_reference(s) {
                    if new != s {
                        *s = new.to_string();
                    }
                }
            }
        }
    }

    fn named_material_reference(&self, name: &str) -> String {
        self.named_materials.get(name).cloned().unwrap_or_else(|| name.to_string())
    }

    pub fn pixel_filter(&self, name: &str, params: &mut ParamList, ind1: &str) -> Result<Rewrite> {
        let mut rw = Rewrite::named(name);
        let xr = params.float_array("xwidth")?;
        if xr.len() == 1 {
            params.remove("xwidth", "float");
            rw.extra += &line(ind1, &format!("\"float xradius\" [ {} ]", format_float(xr[0])));
        }
        let yr = params.float_array("ywidth")?;
        if yr.len() == 1 {
            params.remove("ywidth", "float");
            rw.extra += &line(ind1, &format!("\"float yradius\" [ {} ]", format_float(yr[0])));
        }
        if name == "gaussian" {
            let alpha = params.float_array("alpha")?;
            if alpha.len() == 1 {
                params.remove("alpha", "float");
                let sigma = 1.0f32 / (2.0f32 * alpha[0]).sqrt();
                rw.extra += &line(ind1, &format!("\"float sigma\" [ {} ]", format_float(sigma)));
            }
        }
        Ok(rw)
    }

    pub fn film(&self, name: &str, params: &mut ParamList, ind1: &str) -> Result<Rewrite> {
        let mut rw = Rewrite::named(if name == "image" { "rgb" } else { name });
        let m = params.float_array("maxsampleluminance")?;
        if let Some(&m0) = m.first() {
            params.remove("maxsampleluminance", "float");
            rw.extra += &line(ind1, &format!("\"float maxcomponentvalue\" [ {} ]", format_float(m0)));
        }
        let s = params.float_array("scale")?;
        if let Some(&s0) = s.first() {
            params.remove("scale", "float");
            rw.extra += &line(ind1, &format!("\"float iso\" [ {} ]", format_float(100.0f32 * s0)));
        }
        Ok(rw)
    }

    pub fn sampler(&self, name: &str) -> Rewrite {
        Rewrite::named(match name {
            "lowdiscrepancy" | "02sequence" => "paddedsobol",
            "maxmindist" => "pmj02bn",
            "random" => "independent",
            other => other,
        })
    }

    pub fn integrator(
        &self,
        name: &str,
        params: &mut ParamList,
        ind1: &str,
        loc: &FileLoc,
        diag: &mut Diag,
    ) -> Result<Rewrite> {
        let mut rw = Rewrite::named(name);
        params.remove("rrthreshold", "float");
        if name == "sppm" {
            params.remove("imagewritefrequency", "integer");
            if !params.int_array("numiterations")?.is_empty() {
                params.remove("numiterations", "integer");
                diag.warning(
                    Some(loc),
                    "The SPPM integrator no longer takes a \"numiterations\" parameter. \
                     This value is now set via the Sampler's number of pixel samples.",
                );
            }
        }
        // v3's "lightsamplestrategy" is v4's "lightsampler"; v3's "spatial"
        // is v4's "bvh" (see the module notes for how pbrt-v4 differs).
        if params.find("lightsamplestrategy", "string").is_some() {
            let lss = params.one_string("lightsamplestrategy", "")?;
            params.remove("lightsamplestrategy", "string");
            let v4 = if lss == "spatial" { "bvh".to_string() } else { lss };
            rw.extra += &line(ind1, &format!("\"string lightsampler\" {}", quote(&v4)));
        }
        if name == "directlighting" {
            rw.name = "path".into();
            rw.extra += &line(ind1, "\"integer maxdepth\" [ 1 ]");
        }
        Ok(rw)
    }

    pub fn camera(&self, name: &str, params: &mut ParamList) -> Rewrite {
        let mut rw = Rewrite::named(name);
        if name == "environment" {
            rw.name = "spherical".into();
            rw.header_suffix = " \"string mapping\" \"equirectangular\"".into();
        }
        if name == "realistic" {
            params.remove("simpleweighting", "bool");
        }
        rw
    }

    pub fn make_named_medium(&self, name: &str, params: &mut ParamList) -> Result<Rewrite> {
        // The medium's type, not its name, says whether it is a v3
        // "heterogeneous" medium (see the module notes).
        if params.one_string("type", "")? == "heterogeneous" {
            if let Some(i) = params.find("type", "string") {
                params.params[i].strings = vec!["uniformgrid".to_string()];
            }
        }
        Ok(Rewrite::named(name))
    }

    /// `Texture "name" "type" "texname"`: `rw.name` is the (possibly
    /// renamed) texture name and `rw.header_suffix` the rest of the line's
    /// type and class, already quoted.
    #[allow(clippy::too_many_arguments)]
    pub fn texture(
        &mut self,
        name: &str,
        ty: &str,
        texname: &str,
        params: &mut ParamList,
        ind1: &str,
        loc: &FileLoc,
        diag: &mut Diag,
    ) -> Result<Rewrite> {
        // References first, so that a redefinition that uses the previous
        // definition of its own name still points at it.
        self.rename_used_textures(params);

        let kind = if ty == "float" { TexKind::Float } else { TexKind::Spectrum };
        let key = (kind, name.to_string());
        self.sequence += 1;
        let new_name = if self.textures.contains_key(&key) {
            diag.warning(Some(loc), format!("{}: renaming multiply-defined texture", name));
            let n = format!("{}-renamed-{}", name, self.texture_renames);
            self.texture_renames += 1;
            n
        } else {
            name.to_string()
        };
        self.textures.insert(key, (new_name.clone(), self.sequence));

        let v4_type = if ty == "color" { "spectrum" } else { ty };
        let mut rw = Rewrite::named(new_name);
        rw.header_suffix = format!(" {} {}", quote(v4_type), quote(texname));

        if texname == "scale" {
            if ty == "float" {
                for p in params.params.iter_mut() {
                    if p.name == "tex1" {
                        p.name = "tex".into();
                    } else if p.name == "tex2" {
                        p.name = "scale".into();
                    }
                }
            } else {
                // One of tex1/tex2 must be a constant grey rgb: it becomes
                // the float "scale"; the other becomes "tex".
                let mut found_rgb = false;
                let mut found_texture = false;
                for p in params.params.iter_mut() {
                    if p.name != "tex1" && p.name != "tex2" {
                        continue;
                    }
                    if p.ty == "rgb" {
                        if found_rgb {
                            diag.error_deferred(
                                Some(&p.loc),
                                format!(
                                    "Two \"rgb\" textures found for \"scale\" texture \"{}\". \
                                     Please manually edit the file to upgrade.",
                                    name
                                ),
                            );
                            rw.abort = Abort::Everything;
                            return Ok(rw);
                        }
                        if p.floats.len() != 3 {
                            diag.error_deferred(
                                Some(&p.loc),
                                format!("Didn't find 3 values for \"rgb\" \"{}\".", p.name),
                            );
                            rw.abort = Abort::Everything;
                            return Ok(rw);
                        }
                        if p.floats[0] != p.floats[1] || p.floats[1] != p.floats[2] {
                            diag.error_deferred(
                                Some(&p.loc),
                                format!(
                                    "Non-constant \"rgb\" value found for \"scale\" texture parameter \
                                     \"{}\". Please manually edit the file to upgrade.",
                                    p.name
                                ),
                            );
                            rw.abort = Abort::Everything;
                            return Ok(rw);
                        }
                        found_rgb = true;
                        p.ty = "float".into();
                        p.name = "scale".into();
                        p.floats.truncate(1);
                    } else {
                        if found_texture {
                            diag.error_deferred(
                                Some(&p.loc),
                                format!(
                                    "Two textures found for \"scale\" texture \"{}\". \
                                     Please manually edit the file to upgrade.",
                                    name
                                ),
                            );
                            rw.abort = Abort::Everything;
                            return Ok(rw);
                        }
                        p.name = "tex".into();
                        found_texture = true;
                    }
                }
            }
        }

        if texname == "imagemap" {
            let tri = params.bool_array("trilinear")?;
            if tri.len() == 1 {
                params.remove("trilinear", "bool");
                let filter = if tri[0] { "trilinear" } else { "bilinear" };
                rw.extra += &line(ind1, &format!("\"string filter\" \"{}\"", filter));
            }
        }
        if texname == "imagemap" || texname == "ptex" {
            let gamma = params.one_float("gamma", 0.0)?;
            if gamma != 0.0 {
                params.remove("gamma", "float");
                rw.extra += &line(ind1, &format!("\"string encoding\" \"gamma {}\"", format_float(gamma)));
            } else {
                let g = params.bool_array("gamma")?;
                if g.len() == 1 {
                    params.remove("gamma", "bool");
                    let enc = if g[0] { "sRGB" } else { "linear" };
                    rw.extra += &line(ind1, &format!("\"string encoding\" \"{}\"", enc));
                }
            }
        }
        Ok(rw)
    }

    /// pbrt-v4's `upgradeMaterialIndex`: glass/uber `index` → `eta`.
    fn material_index(
        &self,
        name: &str,
        params: &mut ParamList,
        ind1: &str,
        loc: &FileLoc,
        diag: &mut Diag,
    ) -> Result<String> {
        if name != "glass" && name != "uber" {
            return Ok(String::new());
        }
        let tex = params.texture("index")?;
        if !tex.is_empty() {
            if !params.texture("eta")?.is_empty() {
                diag.error_deferred(
                    Some(loc),
                    format!("Material \"{}\" has both \"index\" and \"eta\" parameters.", name),
                );
                return Ok(String::new());
            }
            params.remove("index", "texture");
            return Ok(line(ind1, &format!("\"texture eta\" {}", quote(&tex))));
        }
        let index = params.float_array("index")?;
        if index.is_empty() {
            return Ok(String::new());
        }
        if index.len() != 1 {
            diag.error_deferred(Some(loc), "Multiple values provided for \"index\" parameter.");
            return Ok(String::new());
        }
        if !params.float_array("eta")?.is_empty() {
            diag.error_deferred(Some(loc), format!("Material \"{}\" has both \"index\" and \"eta\" parameters.", name));
            return Ok(String::new());
        }
        params.remove("index", "float");
        Ok(line(ind1, &format!("\"float eta\" [ {} ]", format_float(index[0]))))
    }

    /// pbrt-v4's `upgradeMaterial`: renames the material type in `name` and
    /// returns the extra parameter lines.
    pub fn material(
        &self,
        name: &mut String,
        params: &mut ParamList,
        ind1: &str,
        loc: &FileLoc,
        diag: &mut Diag,
    ) -> Result<String> {
        let mut extra = self.material_index(name, params, ind1, loc, diag)?;
        params.rename("bumpmap", "displacement");

        // pbrt-v4's removeParamSilentIfConstant: true when `param` is an rgb
        // equal to (value, value, value); warns when something else is lost.
        let remove_if_constant =
            |params: &mut ParamList, param: &str, value: f32, name: &str, diag: &mut Diag| -> Result<bool> {
                let rgb = params.one_rgb(param)?;
                let matches = matches!(rgb, Some([r, g, b]) if r == value && g == value && b == value);
                if !matches && params.has_spectrum(param)? {
                    let def = params.find_any(param).map(|p| parameter_definition(p, 0)).unwrap_or_default();
                    diag.warning(
                        Some(loc),
                        format!("Parameter is being removed when converting to \"{}\" material: {}", name, def),
                    );
                }
                params.remove_spectrum(param);
                params.remove(param, "texture");
                Ok(matches)
            };

        match name.as_str() {
            "uber" => {
                *name = "coateddiffuse".into();
                if remove_if_constant(params, "Ks", 0.0, name, diag)? {
                    *name = "diffuse".into();
                    params.remove("eta", "float");
                    params.remove("roughness", "float");
                    // diffuse has no eta: drop the one made from "index" too.
                    extra.clear();
                }
                remove_if_constant(params, "Kr", 0.0, name, diag)?;
                remove_if_constant(params, "Kt", 0.0, name, diag)?;
                params.rename("Kd", "reflectance");

                if !params.texture("opacity")?.is_empty() {
                    diag.error_deferred(
                        Some(loc),
                        "Non-opaque \"opacity\" texture in \"uber\" material not supported in pbrt-v4. \
                         Please edit the file manually.",
                    );
                    return Ok(String::new());
                }
                if params.has_spectrum("opacity")? {
                    if params.one_rgb("opacity")? == Some([1.0, 1.0, 1.0]) {
                        params.remove_spectrum("opacity");
                    } else {
                        diag.error_deferred(
                            Some(loc),
                            "A non-opaque \"opacity\" in the \"uber\" material is not supported in pbrt-v4. \
                             Please edit the file manually.",
                        );
                    }
                }
            }
            "mix" => {
                if let Some([r, g, b]) = params.one_rgb("amount")? {
                    if r == g && g == b {
                        extra += &line(ind1, &format!("\"float amount\" [ {} ]", format_float(r)));
                    } else {
                        let avg = (r + g + b) / 3.0;
                        diag.warning(
                            Some(loc),
                            format!(
                                "Changing RGB \"amount\" ({}, {}, {}) to scalar average {}",
                                format_float(r),
                                format_float(g),
                                format_float(b),
                                format_float(avg)
                            ),
                        );
                        extra += &line(ind1, &format!("\"float amount\" [ {} ]", format_float(avg)));
                    }
                } else if params.has_spectrum("amount")? {
                    let def = params.find_any("amount").map(|p| parameter_definition(p, 0)).unwrap_or_default();
                    diag.error_deferred(
                        Some(loc),
                        format!("Unable to update non-RGB spectrum \"amount\" to a scalar: {}", def),
                    );
                }
                params.remove_spectrum("amount");

                // Already v4 syntax: only follow renamings.
                if params.find("materials", "string").is_some()
                    && params.find("namedmaterial1", "string").is_none()
                    && params.find("namedmaterial2", "string").is_none()
                {
                    if let Some(i) = params.find("materials", "string") {
                        let renamed: Vec<String> =
                            params.params[i].strings.iter().map(|m| self.named_material_reference(m)).collect();
                        params.params[i].strings = renamed;
                    }
                    return Ok(extra);
                }

                let m1 = params.one_string("namedmaterial1", "")?;
                if m1.is_empty() {
                    diag.error_deferred(Some(loc), "Didn't find \"namedmaterial1\" parameter for \"mix\" material.");
                }
                params.remove("namedmaterial1", "string");
                let m2 = params.one_string("namedmaterial2", "")?;
                if m2.is_empty() {
                    diag.error_deferred(Some(loc), "Didn't find \"namedmaterial2\" parameter for \"mix\" material.");
                }
                params.remove("namedmaterial2", "string");
                // v4's "materials" lists them in the opposite order to v3's
                // namedmaterial1/2 (pbrt-v4 notes the swap).
                let (m1, m2) = (self.named_material_reference(&m1), self.named_material_reference(&m2));
                extra += &line(ind1, &format!("\"string materials\" [ {} {} ]", quote(&m2), quote(&m1)));
            }
            "substrate" => {
                *name = "coateddiffuse".into();
                remove_if_constant(params, "Ks", 1.0, name, diag)?;
                params.rename("Kd", "reflectance");
            }
            "glass" => {
                *name = "dielectric".into();
                remove_if_constant(params, "Kr", 1.0, name, diag)?;
                remove_if_constant(params, "Kt", 1.0, name, diag)?;
            }
            "plastic" => {
                *name = "coateddiffuse".into();
                if remove_if_constant(params, "Ks", 0.0, name, diag)? {
                    *name = "diffuse".into();
                    params.remove("roughness", "float");
                    params.remove("eta", "float");
                }
                params.rename("Kd", "reflectance");
            }
            "fourier" => {
                diag.warning(Some(loc), "\"fourier\" material is no longer supported. (But there is \"measured\"!)");
            }
            "kdsubsurface" => {
                *name = "subsurface".into();
                params.rename("Kd", "reflectance");
            }
            "matte" => {
                *name = "diffuse".into();
                params.rename("Kd", "reflectance");
                params.remove("sigma", "float");
                params.remove("sigma", "texture");
            }
            "metal" => {
                *name = "conductor".into();
                remove_if_constant(params, "Kr", 1.0, name, diag)?;
            }
            "translucent" => {
                *name = "diffusetransmission".into();
                params.rename("Kd", "transmittance");
                remove_if_constant(params, "reflect", 0.0, name, diag)?;
                remove_if_constant(params, "transmit", 1.0, name, diag)?;
                remove_if_constant(params, "Ks", 0.0, name, diag)?;
                params.remove("roughness", "float");
            }
            "mirror" => {
                *name = "conductor".into();
                extra += &line(ind1, "\"float roughness\" [ 0 ]");
                extra += &line(ind1, "\"spectrum eta\" [ \"metal-Ag-eta\" ]");
                extra += &line(ind1, "\"spectrum k\" [ \"metal-Ag-k\" ]");
                remove_if_constant(params, "Kr", 0.0, name, diag)?;
            }
            "disney" => {
                *name = "diffuse".into();
                params.rename("color", "reflectance");
            }
            "hair" => params.rename("color", "reflectance"),
            "" | "none" => *name = "interface".into(),
            _ => {}
        }
        Ok(extra)
    }

    /// `MakeNamedMaterial`: the (possibly renamed) material name and the
    /// extra lines, starting with the upgraded `"string type"`. (Texture
    /// references are renamed by the caller, as for every directive.)
    pub fn make_named_material(
        &mut self,
        name: &str,
        params: &mut ParamList,
        ind1: &str,
        loc: &FileLoc,
        diag: &mut Diag,
    ) -> Result<Rewrite> {
        let mut mat_type = params.one_string("type", "")?;
        // Resolve this definition's own references (mix) before it shadows
        // an earlier definition of its name.
        let extra = self.material(&mut mat_type, params, ind1, loc, diag)?;
        params.remove("type", "string");

        let new_name = if self.named_materials.contains_key(name) {
            diag.warning(Some(loc), format!("{}: renaming multiply-defined named material", name));
            let n = format!("{}-renamed-{}", name, self.material_renames);
            self.material_renames += 1;
            n
        } else {
            name.to_string()
        };
        self.named_materials.insert(name.to_string(), new_name.clone());

        let mut rw = Rewrite::named(new_name);
        rw.extra = line(ind1, &format!("\"string type\" [ {} ]", quote(&mat_type))) + &extra;
        Ok(rw)
    }

    /// `NamedMaterial`: follows renamings (see the module notes).
    pub fn named_material(&self, name: &str) -> String {
        self.named_material_reference(name)
    }

    /// pbrt-v4's `upgradeRGBToScale`: an rgb `param` must be grey; its value
    /// is multiplied into `total` and it is removed. False when it is not
    /// grey (or not an rgb at all but some other spectrum).
    fn rgb_to_scale(params: &mut ParamList, param: &str, total: &mut f32) -> Result<bool> {
        if !params.has_spectrum(param)? {
            return Ok(true);
        }
        match params.one_rgb(param)? {
            Some([r, g, b]) if r == g && g == b => {
                *total *= r;
                params.remove_spectrum(param);
                Ok(true)
            }
            _ => Ok(false),
        }
    }

    /// `LightSource`: `rw.extra` holds the `scale` line (printed first, as
    /// pbrt-v4 does) and the `mapname` → `filename` line.
    pub fn light_source(&self, name: &str, params: &mut ParamList, ind1: &str, diag: &mut Diag) -> Result<Rewrite> {
        let mut rw = Rewrite::named(name);
        let mut total = 1.0f32;
        let scale_msg = "In pbrt-v4, \"scale\" is a \"float\" parameter to light sources. \
                         Please modify your scene file manually.";
        if !Self::rgb_to_scale(params, "scale", &mut total)? {
            diag.error_deferred(params.loc("scale"), scale_msg);
            rw.abort = Abort::AfterHeader;
            return Ok(rw);
        }
        params.remove("samples", "integer");

        if !params.one_string("mapname", "")?.is_empty() {
            if name == "infinite" && !Self::rgb_to_scale(params, "L", &mut total)? {
                diag.error_deferred(
                    params.loc("L"),
                    "Non-constant \"L\" is no longer supported with \"mapname\" for the \"infinite\" \
                     light source. Please upgrade your scene file manually.",
                );
                rw.abort = Abort::AfterHeader;
                return Ok(rw);
            } else if name == "projection" && !Self::rgb_to_scale(params, "I", &mut total)? {
                diag.error_deferred(
                    params.loc("I"),
                    "\"I\" is no longer supported with \"mapname\" for the \"projection\" light \
                     source. Please upgrade your scene file manually.",
                );
                rw.abort = Abort::AfterHeader;
                return Ok(rw);
            }
        }

        total *= params.upgrade_blackbody("I")?;
        total *= params.upgrade_blackbody("L")?;

        let mut mapname_line = String::new();
        let mapname = params.one_string("mapname", "")?;
        if !mapname.is_empty() {
            params.remove("mapname", "string");
            mapname_line = line(ind1, &format!("\"string filename\" {}", quote(&mapname)));
        }

        if total != 1.0 {
            total *= params.one_float("scale", 1.0)?;
            params.remove("scale", "float");
            rw.extra += &line(ind1, &format!("\"float scale\" [{}]", format_float(total)));
        }
        rw.extra += &mapname_line;
        Ok(rw)
    }

    pub fn area_light_source(
        &self,
        name: &str,
        params: &mut ParamList,
        ind1: &str,
        diag: &mut Diag,
    ) -> Result<Rewrite> {
        let mut rw = Rewrite::named(if name == "area" { "diffuse" } else { name });
        let mut total = 1.0f32;
        if !Self::rgb_to_scale(params, "scale", &mut total)? {
            diag.error_deferred(
                params.loc("scale"),
                "In pbrt-v4, \"scale\" is a \"float\" parameter to light sources. \
                 Please modify your scene file manually.",
            );
            rw.abort = Abort::Everything;
            return Ok(rw);
        }
        total *= params.upgrade_blackbody("L")?;
        params.remove("nsamples", "integer");
        if total != 1.0 {
            total *= params.one_float("scale", 1.0)?;
            params.remove("scale", "float");
            rw.extra += &line(ind1, &format!("\"float scale\" [{}]", format_float(total)));
        }
        Ok(rw)
    }

    /// `Shape`: everything but the trianglemesh `uv` conversion, which
    /// [`upgrade_tri_mesh_uvs`] does (the caller prints it or, for
    /// `--toply`, keeps it as a parameter). `rw.extra` holds the `levels`
    /// line for loopsubdiv. Texture references are renamed by the caller.
    pub fn shape(&self, name: &str, params: &mut ParamList, ind1: &str) -> Result<Rewrite> {
        let mut rw = Rewrite::named(name);
        if name == "trianglemesh" {
            let idx = params.int_array("indices")?;
            if idx == [0, 1, 2] && params.point3_count("P")? == 3 {
                params.remove("indices", "integer");
            }
        }
        if name == "bilinearmesh" {
            let idx = params.int_array("indices")?;
            if idx == [0, 1, 2, 3] && params.point3_count("P")? == 4 {
                params.remove("indices", "integer");
            }
        }
        if name == "loopsubdiv" {
            let levels = params.int_array("nlevels")?;
            if let Some(&l) = levels.first() {
                rw.extra += &line(ind1, &format!("\"integer levels\" [ {} ]", l));
                params.remove("nlevels", "integer");
            }
        }
        if name == "trianglemesh" || name == "plymesh" {
            params.remove("discarddegenerateUVs", "bool");
            params.remove("shadowalpha", "texture");
        }
        Ok(rw)
    }

    /// The last step of a shape's upgrade (after [`Upgrader::shape`] and the
    /// uv conversion), as pbrt-v4 orders it.
    pub fn shape_finish(&self, params: &mut ParamList) {
        params.rename("Kd", "reflectance");
    }

    pub fn object_begin(&mut self, name: &str, loc: &FileLoc, diag: &mut Diag) -> String {
        let new_name = if self.object_instances.contains_key(name) {
            diag.warning(Some(loc), format!("{}: renaming multiply-defined object instance", name));
            let n = format!("{}-renamed-{}", name, self.instance_renames);
            self.instance_renames += 1;
            n
        } else {
            name.to_string()
        };
        self.object_instances.insert(name.to_string(), new_name.clone());
        new_name
    }

    /// The most recent renaming of an instance (a name never defined here is
    /// kept: it may come from another file upgraded separately).
    pub fn object_instance(&self, name: &str) -> String {
        self.object_instances.get(name).cloned().unwrap_or_else(|| name.to_string())
    }
}

/// pbrt-v4's `upgradeTriMeshUVs`: `point2 st`, or `float uv` / `float st`
/// pairs, become `point2 uv` (flat u,v pairs, returned; the parameters are
/// removed). Empty when there is nothing to convert.
pub fn upgrade_tri_mesh_uvs(params: &mut ParamList) -> Result<Vec<f32>> {
    let mut uv = params.point2_array("st")?;
    if !uv.is_empty() {
        params.remove("st", "point2");
    } else {
        for name in ["uv", "st"] {
            let f = params.float_array(name)?;
            if f.is_empty() {
                continue;
            }
            let pairs = f.len() / 2;
            uv = f[..2 * pairs].to_vec();
            params.remove(name, "float");
        }
    }
    Ok(uv)
}

/// The `"point2 uv"` line pbrt-v4 prints for converted uvs: four pairs per
/// line, continuation lines indented by `ind2`.
pub fn tri_mesh_uv_text(uv: &[f32], ind1: &str, ind2: &str) -> String {
    let mut s = format!("{}\"point2 uv\" [ ", ind1);
    for (i, pair) in uv.chunks_exact(2).enumerate() {
        s += &format!("{} {} ", format_float(pair[0]), format_float(pair[1]));
        if (i + 1) % 4 == 0 {
            s.push('\n');
            s += ind2;
        }
    }
    s += "]\n";
    s
}
