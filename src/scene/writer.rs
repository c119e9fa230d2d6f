//! `pbrt --format`, `--toply` and `--upgrade`: the [`ParserTarget`] that
//! prints the scene back out (pbrt-v4's `FormattingParserTarget`,
//! `parser.cpp`; parameter printing from `paramdict.cpp`,
//! `ParameterDictionary::ToParameterList` / `ToParameterDefinition`).
//!
//! The output follows pbrt-v4 byte for byte: each directive at the current
//! indent (4 more inside `AttributeBegin`/`AttributeEnd`; `ObjectBegin` does
//! not indent), a blank line before `AttributeBegin`, `WorldBegin` as
//! `\n\nWorldBegin\n\n`, comments at the current indent, one parameter per
//! line indented 4 further as `"type name" [ v v ]`, wrapped once a line
//! passes column 80, numbers in the shortest form that reads back exactly
//! ([`crate::util::float_fmt`]), `LookAt` on three lines, `Include`/`Import`
//! printed and not followed. The v3 → v4 rewrites of `--upgrade` are in
//! [`super::upgrade`]; `--toply` writes each `trianglemesh` with at least
//! 500 `indices` entries to `<PLY_PREFIX or mesh>_%05d.ply` (numbered from
//! 1) with [`crate::mesh::ply`] and prints a `plymesh` shape instead.
//!
//! Where pbrt-v4's output would not read back as the same scene, or where
//! formatting it again would change it, this writer does better,
//! deliberately ([`FormatMode::pbrt_layout`] turns the first three back to
//! pbrt-v4's behaviour, for byte comparisons with pbrt-v4's output):
//! * Parameters are printed in the order written. pbrt-v4 prints its
//!   dictionary's internal, reversed order, so formatting twice restores
//!   the original order (formatting is not a fixed point) and, where a
//!   directive repeats a parameter, the other copy wins after a round trip.
//! * A comment is printed where it is in the file. pbrt-v4 prints a comment
//!   when its parser reads it, and the parser reads on past a directive's
//!   parameter list before the directive is printed, so a comment that
//!   follows a directive with parameters moved above that directive, one
//!   more directive per formatting pass.
//! * `TransformBegin` is rewritten to exactly what `AttributeBegin` prints,
//!   blank line included, so a second formatting pass changes nothing
//!   (pbrt-v4 omits the blank line).
//! * Strings are printed with `\\`, `"`, newline and carriage return
//!   escaped, so they read back unchanged (pbrt-v4 prints them raw; a `"`
//!   in a string would end it early). The same holds for a quoted `Option`
//!   value.
//! * With `--toply` and `--upgrade` together, shapes are upgraded before the
//!   mesh is written (pbrt-v4 skips the upgrade of every trianglemesh then).
//! * An unmatched `AttributeEnd` leaves the indent at 0 (pbrt-v4's would go
//!   negative and fail), and blocks nested more than [`MAX_INDENT_DEPTH`]
//!   deep are not indented further.
//! * A mesh `--toply` cannot convert (no `P`, an index out of range) is
//!   printed unchanged after pbrt-v4's error message (pbrt-v4 crashes).

use std::io::{self, BufWriter, Write};
use std::path::PathBuf;

use super::upgrade::{tri_mesh_uv_text, upgrade_tri_mesh_uvs, Abort, Diag, ParamList, Rewrite, Upgrader};
use super::{ActiveTransform, FileLoc, ParsedParameter, ParsedParameterVector, ParserTarget, Result, SceneError};
use crate::mesh::ply::{write_ply, PlyFormat, PlyMesh};
use crate::util::error::Reporter;
use crate::util::float_fmt::{format_float, push_float};
use std::fmt::Write as _;

/// Nesting deeper than this is printed at this depth's indent, so that the
/// output of a pathologically nested scene stays linear in its size (pbrt-v4
/// indents without limit: 10^5 nested blocks would print ~20 GB).
pub const MAX_INDENT_DEPTH: usize = 100;

/// Which rewriting `pbrt` was asked for.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FormatMode {
    /// `--toply`: large triangle meshes go to PLY files.
    pub to_ply: bool,
    /// `--upgrade`: pbrt-v3 syntax becomes pbrt-v4 syntax.
    pub upgrade: bool,
    /// Reproduce pbrt-v4's layout exactly, including what makes its output
    /// change when formatted again: reversed parameter order, comments
    /// printed when read, no blank line before a rewritten `TransformBegin`
    /// (see the module notes). Strings are escaped either way.
    pub pbrt_layout: bool,
}

/// `s` in double quotes, with the characters the tokenizer would not read
/// back as themselves escaped (pbrt-v4's tokenizer decodes `\\ \" \n \r`
/// and more; a raw newline inside a string is an error there).
pub fn quote(s: &str) -> String {
    let mut q = String::with_capacity(s.len() + 2);
    q.push('"');
    for c in s.chars() {
        match c {
            '\\' => q.push_str("\\\\"),
            '"' => q.push_str("\\\""),
            '\n' => q.push_str("\\n"),
            '\r' => q.push_str("\\r"),
            c => q.push(c),
        }
    }
    q.push('"');
    q
}

/// pbrt-v4's `ToParameterDefinition`: `"type name" [ v v ... ]`. Values
/// are added one at a time; before each, a line that has passed column 80
/// is broken and the next one indented to just past the `[`.
pub fn parameter_definition(p: &ParsedParameter, indent: usize) -> String {
    let mut s = format!("{} [ ", quote(&format!("{} {}", p.ty, p.name)));
    let continuation = indent + 10 + p.ty.len() + p.name.len();
    let mut column = indent + 4 + s.len();
    let mut add = |s: &mut String, val: &str| {
        if column > 80 {
            s.push('\n');
            s.push_str(&" ".repeat(continuation));
            column = continuation;
        }
        column += val.len();
        s.push_str(val);
    };
    let mut val = String::new();
    for &v in &p.floats {
        val.clear();
        push_float(&mut val, v);
        val.push(' ');
        add(&mut s, &val);
    }
    for &i in &p.ints {
        val.clear();
        let _ = write!(val, "{} ", i);
        add(&mut s, &val);
    }
    for st in &p.strings {
        val.clear();
        val.push_str(&quote(st));
        val.push(' ');
        add(&mut s, &val);
    }
    for &b in &p.bools {
        add(&mut s, if b { "true " } else { "false " });
    }
    s.push(']');
    s
}

/// pbrt-v4's `ToParameterList`: one definition per line, each indented
/// `indent + 4`.
pub fn parameter_list(params: &[ParsedParameter], indent: usize, pbrt_order: bool) -> String {
    let mut s = String::new();
    let mut one = |p: &ParsedParameter| {
        s.push_str(&" ".repeat(indent + 4));
        s.push_str(&parameter_definition(p, indent));
        s.push('\n');
    };
    if pbrt_order {
        params.iter().rev().for_each(&mut one);
    } else {
        params.iter().for_each(&mut one);
    }
    s
}

/// pbrt-v4's `ParameterDictionary::checkParameterTypes`, which every
/// directive with parameters runs when formatting too: fatal for an unknown
/// type or values of the wrong kind.
pub fn check_parameter_types(params: &[ParsedParameter]) -> Result<()> {
    for p in params {
        let problem = match p.ty.as_str() {
            "bool" => p.bools.is_empty().then_some("non-Boolean values provided for Boolean-valued parameter"),
            "float" | "integer" | "point2" | "vector2" | "point3" | "vector3" | "normal" | "rgb" | "blackbody" => {
                (p.ints.is_empty() && p.floats.is_empty())
                    .then_some("non-numeric values provided for numeric-valued parameter")
            }
            "string" | "texture" => {
                p.strings.is_empty().then_some("non-string values provided for string-valued parameter")
            }
            "spectrum" => (p.strings.is_empty() && p.ints.is_empty() && p.floats.is_empty())
                .then_some("expecting string or numeric-valued parameter for spectrum parameter"),
            _ => return Err(SceneError::at(&p.loc, format!("\"{}\": unknown parameter type", p.ty))),
        };
        if let Some(msg) = problem {
            return Err(SceneError::at(&p.loc, format!("\"{}\": {}", p.name, msg)));
        }
    }
    Ok(())
}

/// What [`FormattingTarget::finish`] hands back.
pub struct Finished<W> {
    /// The output sink, flushed.
    pub out: W,
    /// Every warning and error reported while formatting.
    pub reporter: Reporter,
    /// `Err("Fatal errors during scene updating.")` when a deferred error
    /// was reported (pbrt-v4's destructor check), or the write error.
    pub result: Result<()>,
}

/// The `--format` / `--toply` / `--upgrade` target. It writes to any
/// [`Write`]: the `pbrt` binary passes stdout, tests a `Vec<u8>`.
pub struct FormattingTarget<W: Write = Box<dyn Write>> {
    mode: FormatMode,
    out: BufWriter<W>,
    diag: Diag,
    upgrader: Upgrader,
    /// Attribute nesting depth; pbrt-v4's `catIndentCount` is 4 times it.
    depth: usize,
    /// Folder the PLY files go in (pbrt-v4: the current directory).
    ply_dir: PathBuf,
    /// pbrt-v4: `$PLY_PREFIX`, or `mesh`.
    ply_prefix: String,
    /// Number of the next PLY file (pbrt-v4 starts at 1).
    ply_count: u32,
    /// Comments read but not yet printed: each waits for the first
    /// directive that comes after it in the file.
    pending_comments: Vec<(String, FileLoc)>,
}

impl<W: Write> FormattingTarget<W> {
    /// PLY files go to the current directory, named with `$PLY_PREFIX`
    /// (default `mesh`), as pbrt-v4 does.
    pub fn new(mode: FormatMode, out: W, reporter: Reporter) -> FormattingTarget<W> {
        let prefix = std::env::var("PLY_PREFIX").unwrap_or_else(|_| "mesh".to_string());
        FormattingTarget {
            mode,
            out: BufWriter::with_capacity(1 << 16, out),
            diag: Diag::new(reporter),
            upgrader: Upgrader::new(),
            depth: 0,
            ply_dir: PathBuf::from("."),
            ply_prefix: prefix,
            ply_count: 1,
            pending_comments: Vec::new(),
        }
    }

    /// Puts the PLY files in `dir` and names them `<prefix>_%05d.ply`; the
    /// printed `filename` is the name without `dir`, as it would be read
    /// from a scene file in `dir`.
    pub fn set_ply_output(&mut self, dir: impl Into<PathBuf>, prefix: impl Into<String>) {
        self.ply_dir = dir.into();
        self.ply_prefix = prefix.into();
    }

    pub fn reporter(&self) -> &Reporter {
        &self.diag.reporter
    }

    /// Flushes the output and reports whether the run succeeded.
    pub fn finish(mut self) -> Finished<W> {
        let comments = self.flush_comments(None);
        let FormattingTarget { out, diag, .. } = self;
        let (out, flushed) = match out.into_inner() {
            Ok(w) => (w, Ok(())),
            Err(e) => {
                let err = write_error(e.error());
                let (w, _) = e.into_inner().into_parts();
                (w, Err(err))
            }
        };
        let result = comments.and(flushed).and_then(|()| {
            if diag.deferred_errors > 0 {
                Err(SceneError::msg("Fatal errors during scene updating."))
            } else {
                Ok(())
            }
        });
        Finished { out, reporter: diag.reporter, result }
    }

    /// Prints the pending comments that come before `loc` in the input (a
    /// comment from an earlier file counts as before), or all of them.
    fn flush_comments(&mut self, loc: Option<&FileLoc>) -> Result<()> {
        let n = self
            .pending_comments
            .iter()
            .take_while(|(_, c)| match loc {
                None => true,
                Some(l) => c.file != l.file || (c.line, c.column) < (l.line, l.column),
            })
            .count();
        if n == 0 {
            return Ok(());
        }
        let ind = self.ind(0);
        let mut s = String::new();
        for (text, _) in self.pending_comments.drain(..n) {
            s += &ind;
            s += &text;
            s.push('\n');
        }
        self.emit(&s)
    }

    /// pbrt-v4's `catIndentCount`, except that it stops growing past
    /// [`MAX_INDENT_DEPTH`] levels.
    fn indent(&self) -> usize {
        self.depth.min(MAX_INDENT_DEPTH) * 4
    }

    fn ind(&self, extra: usize) -> String {
        " ".repeat(self.indent() + 4 * extra)
    }

    fn emit(&mut self, s: &str) -> Result<()> {
        self.out.write_all(s.as_bytes()).map_err(|e| write_error(&e))
    }

    fn list(&self, params: &ParamList) -> String {
        parameter_list(&params.params, self.indent(), self.mode.pbrt_layout)
    }

    /// Prints `Directive "name"<suffix>`, the extra lines and the list, as
    /// most directives do.
    fn print_rewrite(&mut self, directive: &str, rw: &Rewrite, params: &ParamList) -> Result<()> {
        if rw.abort == Abort::Everything {
            return Ok(());
        }
        let mut s = format!("{}{} {}{}\n", self.ind(0), directive, quote(&rw.name), rw.header_suffix);
        if rw.abort == Abort::AfterHeader {
            return self.emit(&s);
        }
        s += &rw.extra;
        s += &self.list(params);
        self.emit(&s)
    }

    fn params(&self, params: ParsedParameterVector) -> Result<ParamList> {
        check_parameter_types(&params)?;
        let mut list = ParamList::new(params);
        if self.mode.upgrade {
            self.upgrader.rename_used_textures(&mut list);
        }
        Ok(list)
    }

    fn transform_line(&mut self, directive: &str, m: &[f32; 16]) -> Result<()> {
        // pbrt-v4: "Transform [ " then "%f " per value then " ]".
        let mut s = format!("{}{} [ ", self.ind(0), directive);
        for v in m {
            s += &format_float(*v);
            s.push(' ');
        }
        s += " ]\n";
        self.emit(&s)
    }

    /// `--toply` for one trianglemesh with at least 500 indices: checks the
    /// arrays as pbrt-v4's `Triangle::CreateMesh` does, writes the PLY and
    /// prints the `plymesh` shape. Returns false (after pbrt-v4's error
    /// message) when the mesh cannot be made; the caller then prints it
    /// unchanged.
    fn write_ply_mesh(&mut self, params: &mut ParamList, loc: &FileLoc) -> Result<bool> {
        let get = |params: &ParamList, name: &str, ty: &str| params.find(name, ty);
        let vi_idx = get(params, "indices", "integer");
        let p_idx = get(params, "P", "point3");
        let uv_idx = get(params, "uv", "point2");
        let n_idx = get(params, "N", "normal");
        let s_idx = get(params, "S", "vector3");
        let fi_idx = get(params, "faceIndices", "integer");
        // The whole-number-of-items checks pbrt-v4's getters make.
        params.int_array("indices")?;
        params.point3_count("P")?;
        params.point2_array("uv")?;
        for (name, ty, per) in [("N", "normal", 3usize), ("S", "vector3", 3)] {
            if let Some(i) = get(params, name, ty) {
                let p = &params.params[i];
                if p.floats.len() % per != 0 {
                    return Err(SceneError::at(
                        &p.loc,
                        format!("Number of values provided for \"{}\" not a multiple of {}", name, per),
                    ));
                }
            }
        }

        let empty_f: &[f32] = &[];
        let empty_i: &[i32] = &[];
        let fl = |i: Option<usize>| i.map(|i| params.params[i].floats.as_slice()).unwrap_or(empty_f);
        let il = |i: Option<usize>| i.map(|i| params.params[i].ints.as_slice()).unwrap_or(empty_i);
        let mut vi = il(vi_idx);
        let p = fl(p_idx);
        let mut uv = fl(uv_idx);
        let mut n = fl(n_idx);
        let mut s = fl(s_idx);
        let mut fi = il(fi_idx);
        let nv = p.len() / 3;

        if vi.len() % 3 != 0 {
            self.diag.error(
                Some(loc),
                format!(
                    "Number of vertex indices {} not a multiple of 3. Discarding {} excess.",
                    vi.len(),
                    vi.len() % 3
                ),
            );
            vi = &vi[..vi.len() - vi.len() % 3];
        }
        if p.is_empty() {
            self.diag.error(Some(loc), "Vertex positions \"P\" must be provided with triangle mesh.");
            return Ok(false);
        }
        if !uv.is_empty() && uv.len() / 2 != nv {
            self.diag.error(Some(loc), "Number of \"uv\"s for triangle mesh must match \"P\"s. Discarding uvs.");
            uv = empty_f;
        }
        if !s.is_empty() && s.len() / 3 != nv {
            self.diag.error(Some(loc), "Number of \"S\"s for triangle mesh must match \"P\"s. Discarding \"S\"s.");
            s = empty_f;
        }
        if !n.is_empty() && n.len() / 3 != nv {
            self.diag.error(Some(loc), "Number of \"N\"s for triangle mesh must match \"P\"s. Discarding \"N\"s.");
            n = empty_f;
        }
        if let Some(&bad) = vi.iter().find(|&&i| i < 0 || i as usize >= nv) {
            self.diag.error(
                Some(loc),
                format!(
                    "trianglemesh has out of-bounds vertex index {} ({} \"P\" values were given. \
                     Discarding this mesh.",
                    bad, nv
                ),
            );
            return Ok(false);
        }
        if !fi.is_empty() && fi.len() != vi.len() / 3 {
            self.diag.error(
                Some(loc),
                format!(
                    "Number of face indices {} does not match number of triangles {}. Discarding face indices.",
                    fi.len(),
                    vi.len() / 3
                ),
            );
            fi = empty_i;
        }

        let file_name = format!("{}_{:05}.ply", self.ply_prefix, self.ply_count);
        self.ply_count += 1;
        if !s.is_empty() {
            self.diag.warning(None, format!("{}: PLY mesh will be missing tangent vectors \"S\".", file_name));
        }
        let mesh = PlyMesh { p, n, uv, tri_indices: vi, quad_indices: &[], face_indices: fi };
        let path = self.ply_dir.join(&file_name);
        if let Err(e) = write_ply(&path, &mesh, PlyFormat::native()) {
            return Err(SceneError::at(loc, format!("{}: unable to write PLY file. ({})", file_name, e)));
        }

        params.remove("indices", "integer");
        params.remove("P", "point3");
        params.remove("uv", "point2");
        params.remove("N", "normal");
        params.remove("S", "vector3");
        params.remove("faceIndices", "integer");
        let text = format!(
            "{}Shape \"plymesh\" \"string filename\" {}\n{}",
            self.ind(0),
            quote(&file_name),
            self.list(params)
        );
        self.emit(&text)?;
        Ok(true)
    }
}

/// Formats scene text (as a file named `<stdin>`) and returns the printed
/// text, or the first fatal error, with every diagnostic. `--toply` files go
/// to the current directory; build a [`FormattingTarget`] and call
/// [`FormattingTarget::set_ply_output`] to put them elsewhere.
pub fn format_string(text: &str, mode: FormatMode) -> (Result<String>, Reporter) {
    let mut target = FormattingTarget::new(mode, Vec::new(), Reporter::silent());
    let parsed = super::parser::parse_string(&mut target, text);
    finish_to_string(target, parsed)
}

/// Formats scene files as `pbrt --format` does (an empty list is stdin),
/// returning the printed text.
pub fn format_files(files: &[String], mode: FormatMode, reporter: Reporter) -> (Result<String>, Reporter) {
    let mut target = FormattingTarget::new(mode, Vec::new(), reporter);
    let parsed = super::parser::parse_files(&mut target, files);
    finish_to_string(target, parsed)
}

/// Flushes a target that wrote to a `Vec<u8>` and returns its text; a
/// parse error comes first, then a deferred one.
pub fn finish_to_string(target: FormattingTarget<Vec<u8>>, parsed: Result<()>) -> (Result<String>, Reporter) {
    let done = target.finish();
    let text = String::from_utf8_lossy(&done.out).into_owned();
    let result = parsed.and(done.result).map(|()| text);
    (result, done.reporter)
}

fn write_error(e: &io::Error) -> SceneError {
    SceneError::msg(format!("Error writing the formatted scene: {}", e))
}

impl<W: Write> ParserTarget for FormattingTarget<W> {
    fn is_formatting(&self) -> bool {
        true
    }

    fn comment(&mut self, text: &str, loc: FileLoc) -> Result<()> {
        if self.mode.pbrt_layout {
            let s = format!("{}{}\n", self.ind(0), text);
            return self.emit(&s);
        }
        self.pending_comments.push((text.to_string(), loc));
        Ok(())
    }

    fn include(&mut self, filename: &str, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let s = format!("{}Include {}\n", self.ind(0), quote(filename));
        self.emit(&s)
    }

    fn import(&mut self, filename: &str, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let s = format!("{}Import {}\n", self.ind(0), quote(filename));
        self.emit(&s)
    }

    fn parse_error(&mut self, loc: &FileLoc, message: &str) {
        self.diag.error(Some(loc), message);
    }

    fn option(&mut self, name: &str, value: &str, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        // pbrt-v4 prints the value token as written; a quoted one is
        // re-escaped so that it reads back the same.
        let value = match value.strip_prefix('"').and_then(|v| v.strip_suffix('"')) {
            Some(inner) if value.len() >= 2 => quote(inner),
            _ => value.to_string(),
        };
        let s = format!("{}Option {} {}\n", self.ind(0), quote(name), value);
        self.emit(&s)
    }

    fn identity(&mut self, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let s = format!("{}Identity\n", self.ind(0));
        self.emit(&s)
    }

    fn translate(&mut self, d: [f32; 3], loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let s =
            format!("{}Translate {} {} {}\n", self.ind(0), format_float(d[0]), format_float(d[1]), format_float(d[2]));
        self.emit(&s)
    }

    fn rotate(&mut self, angle: f32, a: [f32; 3], loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let s = format!(
            "{}Rotate {} {} {} {}\n",
            self.ind(0),
            format_float(angle),
            format_float(a[0]),
            format_float(a[1]),
            format_float(a[2])
        );
        self.emit(&s)
    }

    fn scale(&mut self, v: [f32; 3], loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let s = format!("{}Scale {} {} {}\n", self.ind(0), format_float(v[0]), format_float(v[1]), format_float(v[2]));
        self.emit(&s)
    }

    fn look_at(&mut self, eye: [f32; 3], look: [f32; 3], up: [f32; 3], loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let ind = self.ind(0);
        let three = |v: [f32; 3]| format!("{} {} {}", format_float(v[0]), format_float(v[1]), format_float(v[2]));
        let s = format!("{ind}LookAt {}\n{ind}    {}\n{ind}    {}\n", three(eye), three(look), three(up));
        self.emit(&s)
    }

    fn concat_transform(&mut self, m: [f32; 16], loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        self.transform_line("ConcatTransform", &m)
    }

    fn transform(&mut self, m: [f32; 16], loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        self.transform_line("Transform", &m)
    }

    fn coordinate_system(&mut self, name: &str, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let s = format!("{}CoordinateSystem {}\n", self.ind(0), quote(name));
        self.emit(&s)
    }

    fn coord_sys_transform(&mut self, name: &str, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let s = format!("{}CoordSysTransform {}\n", self.ind(0), quote(name));
        self.emit(&s)
    }

    fn active_transform(&mut self, which: ActiveTransform, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let w = match which {
            ActiveTransform::All => "All",
            ActiveTransform::StartTime => "StartTime",
            ActiveTransform::EndTime => "EndTime",
        };
        let s = format!("{}ActiveTransform {}\n", self.ind(0), w);
        self.emit(&s)
    }

    fn transform_times(&mut self, start: f32, end: f32, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let s = format!("{}TransformTimes {} {}\n", self.ind(0), format_float(start), format_float(end));
        self.emit(&s)
    }

    fn color_space(&mut self, name: &str, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let s = format!("{}ColorSpace {}\n", self.ind(0), quote(name));
        self.emit(&s)
    }

    fn pixel_filter(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let mut params = self.params(params)?;
        let rw = if self.mode.upgrade {
            self.upgrader.pixel_filter(name, &mut params, &self.ind(1))?
        } else {
            Rewrite { name: name.into(), ..Rewrite::default() }
        };
        self.print_rewrite("PixelFilter", &rw, &params)
    }

    fn film(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let mut params = self.params(params)?;
        let rw = if self.mode.upgrade {
            self.upgrader.film(name, &mut params, &self.ind(1))?
        } else {
            Rewrite { name: name.into(), ..Rewrite::default() }
        };
        self.print_rewrite("Film", &rw, &params)
    }

    fn sampler(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let params = self.params(params)?;
        let rw = if self.mode.upgrade {
            self.upgrader.sampler(name)
        } else {
            Rewrite { name: name.into(), ..Rewrite::default() }
        };
        self.print_rewrite("Sampler", &rw, &params)
    }

    fn accelerator(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let params = self.params(params)?;
        let rw = Rewrite { name: name.into(), ..Rewrite::default() };
        self.print_rewrite("Accelerator", &rw, &params)
    }

    fn integrator(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let mut params = self.params(params)?;
        let rw = if self.mode.upgrade {
            let ind1 = self.ind(1);
            self.upgrader.integrator(name, &mut params, &ind1, &loc, &mut self.diag)?
        } else {
            Rewrite { name: name.into(), ..Rewrite::default() }
        };
        self.print_rewrite("Integrator", &rw, &params)
    }

    fn camera(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let mut params = self.params(params)?;
        let rw = if self.mode.upgrade {
            self.upgrader.camera(name, &mut params)
        } else {
            Rewrite { name: name.into(), ..Rewrite::default() }
        };
        self.print_rewrite("Camera", &rw, &params)
    }

    fn make_named_medium(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let mut params = self.params(params)?;
        let rw = if self.mode.upgrade {
            self.upgrader.make_named_medium(name, &mut params)?
        } else {
            Rewrite { name: name.into(), ..Rewrite::default() }
        };
        // pbrt-v4 adds a blank line after the parameters.
        self.print_rewrite("MakeNamedMedium", &rw, &params)?;
        self.emit("\n")
    }

    fn medium_interface(&mut self, inside: &str, outside: &str, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let s = format!("{}MediumInterface {} {}\n", self.ind(0), quote(inside), quote(outside));
        self.emit(&s)
    }

    fn world_begin(&mut self, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        self.emit("\n\nWorldBegin\n\n")
    }

    fn attribute_begin(&mut self, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let s = format!("\n{}AttributeBegin\n", self.ind(0));
        self.depth += 1;
        self.emit(&s)
    }

    fn attribute_end(&mut self, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        self.depth = self.depth.saturating_sub(1);
        let s = format!("{}AttributeEnd\n", self.ind(0));
        self.emit(&s)
    }

    fn transform_begin(&mut self, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        self.diag.warning(Some(&loc), "Rewriting \"TransformBegin\" to \"AttributeBegin\".");
        if self.mode.pbrt_layout {
            let s = format!("{}AttributeBegin\n", self.ind(0));
            self.depth += 1;
            return self.emit(&s);
        }
        self.attribute_begin(loc)
    }

    fn transform_end(&mut self, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        self.depth = self.depth.saturating_sub(1);
        self.diag.warning(Some(&loc), "Rewriting \"TransformEnd\" to \"AttributeEnd\".");
        let s = format!("{}AttributeEnd\n", self.ind(0));
        self.emit(&s)
    }

    fn attribute(&mut self, target: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let one = params.len() == 1;
        let params = self.params(params)?;
        let s = if one {
            // pbrt-v4 puts a single parameter on the directive's line (with
            // its list indent of 4 and an extra newline).
            format!("{}Attribute {} {}\n", self.ind(0), quote(target), parameter_list(&params.params, 0, false))
        } else {
            format!("{}Attribute {} \n{}", self.ind(0), quote(target), self.list(&params))
        };
        self.emit(&s)
    }

    fn texture(
        &mut self,
        name: &str,
        ty: &str,
        texname: &str,
        params: ParsedParameterVector,
        loc: FileLoc,
    ) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        check_parameter_types(&params)?;
        let mut params = ParamList::new(params);
        let rw = if self.mode.upgrade {
            let ind1 = self.ind(1);
            self.upgrader.texture(name, ty, texname, &mut params, &ind1, &loc, &mut self.diag)?
        } else {
            Rewrite {
                name: name.into(),
                header_suffix: format!(" {} {}", quote(ty), quote(texname)),
                ..Rewrite::default()
            }
        };
        self.print_rewrite("Texture", &rw, &params)
    }

    fn material(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let mut params = self.params(params)?;
        let mut rw = Rewrite { name: name.into(), ..Rewrite::default() };
        if self.mode.upgrade {
            let ind1 = self.ind(1);
            rw.extra = self.upgrader.material(&mut rw.name, &mut params, &ind1, &loc, &mut self.diag)?;
        }
        self.print_rewrite("Material", &rw, &params)
    }

    fn make_named_material(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let mut params = self.params(params)?;
        let rw = if self.mode.upgrade {
            let ind1 = self.ind(1);
            self.upgrader.make_named_material(name, &mut params, &ind1, &loc, &mut self.diag)?
        } else {
            Rewrite { name: name.into(), ..Rewrite::default() }
        };
        self.print_rewrite("MakeNamedMaterial", &rw, &params)
    }

    fn named_material(&mut self, name: &str, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let name = if self.mode.upgrade { self.upgrader.named_material(name) } else { name.to_string() };
        let s = format!("{}NamedMaterial {}\n", self.ind(0), quote(&name));
        self.emit(&s)
    }

    fn light_source(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let mut params = self.params(params)?;
        let rw = if self.mode.upgrade {
            let ind1 = self.ind(1);
            self.upgrader.light_source(name, &mut params, &ind1, &mut self.diag)?
        } else {
            Rewrite { name: name.into(), ..Rewrite::default() }
        };
        self.print_rewrite("LightSource", &rw, &params)
    }

    fn area_light_source(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let mut params = self.params(params)?;
        let rw = if self.mode.upgrade {
            let ind1 = self.ind(1);
            self.upgrader.area_light_source(name, &mut params, &ind1, &mut self.diag)?
        } else {
            Rewrite { name: name.into(), ..Rewrite::default() }
        };
        self.print_rewrite("AreaLightSource", &rw, &params)
    }

    fn shape(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let mut params = self.params(params)?;
        let mut rw = Rewrite { name: name.into(), ..Rewrite::default() };
        let mut uv = Vec::new();
        if self.mode.upgrade {
            rw = self.upgrader.shape(name, &mut params, &self.ind(1))?;
            if name == "trianglemesh" {
                uv = upgrade_tri_mesh_uvs(&mut params)?;
            }
            self.upgrader.shape_finish(&mut params);
        }

        if self.mode.to_ply && name == "trianglemesh" {
            if !uv.is_empty() {
                // Keep the converted uvs as a parameter so they go into the PLY.
                let mut p = ParsedParameter::new("point2", "uv", loc.clone());
                p.floats = std::mem::take(&mut uv);
                params.params.push(p);
            }
            let original = params.clone();
            if params.int_array("indices")?.len() >= 500 {
                if self.write_ply_mesh(&mut params, &loc)? {
                    return Ok(());
                }
                params = original;
            }
            // A small mesh: not worth a PLY file.
            return self.print_rewrite("Shape", &rw, &params);
        }

        if !uv.is_empty() {
            rw.extra += &tri_mesh_uv_text(&uv, &self.ind(1), &self.ind(2));
        }
        self.print_rewrite("Shape", &rw, &params)
    }

    fn reverse_orientation(&mut self, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let s = format!("{}ReverseOrientation\n", self.ind(0));
        self.emit(&s)
    }

    fn object_begin(&mut self, name: &str, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let name =
            if self.mode.upgrade { self.upgrader.object_begin(name, &loc, &mut self.diag) } else { name.to_string() };
        let s = format!("{}ObjectBegin {}\n", self.ind(0), quote(&name));
        self.emit(&s)
    }

    fn object_end(&mut self, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let s = format!("{}ObjectEnd\n", self.ind(0));
        self.emit(&s)
    }

    fn object_instance(&mut self, name: &str, loc: FileLoc) -> Result<()> {
        self.flush_comments(Some(&loc))?;
        let name = if self.mode.upgrade { self.upgrader.object_instance(name) } else { name.to_string() };
        let s = format!("{}ObjectInstance {}\n", self.ind(0), quote(&name));
        self.emit(&s)
    }

    fn end_of_files(&mut self) -> Result<()> {
        self.flush_comments(None)?;
        self.out.flush().map_err(|e| write_error(&e))
    }
}
