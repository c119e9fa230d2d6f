//! USD `Mesh` prims read from and written to text `.usda` (and, through
//! the `openusd` crate's reader, binary `.usdc`), following the UsdGeom
//! schema (openusd.org, "UsdGeomMesh", "UsdGeomXformable",
//! "UsdGeomPrimvar"); parsing is in [`super::usd_text`].
//!
//! Reading:
//! * every defined (`def`, active, under defined ancestors), typed `Mesh`
//!   prim becomes one [`Mesh`] named after the prim;
//! * `points`, `faceVertexCounts`, `faceVertexIndices`; faces of fewer
//!   than three vertices or indices out of range are errors;
//! * normals from `primvars:normals` (which UsdGeom prefers) or `normals`,
//!   uvs from `primvars:st`, else the first `texCoord2*[]` primvar; each
//!   with `constant`, `uniform`, `vertex`/`varying` or `faceVarying`
//!   interpolation (default `vertex` for `normals`, `constant` for
//!   primvars, as UsdGeom says) and optional `:indices`. Where a point
//!   carries more than one normal or uv, it is split into one vertex per
//!   distinct (point, normal, uv), so seams survive;
//! * `orientation = "leftHanded"` reverses each face (first vertex kept);
//! * `xformOpOrder` with `translate`, `scale`, `rotateX|Y|Z`,
//!   `rotateXYZ` (and the five other orders), `orient` (quaternion, real
//!   part first as usda writes it), `transform` (matrix4d, USD's row-vector
//!   layout), `!invert!` and `!resetXformStack!`, composed through the
//!   prim hierarchy into a world matrix applied to points and normals;
//! * the layer's `upAxis` and `metersPerUnit`.
//!
//! Attributes with only time samples are refused with a message (their
//! default value is used when one is authored too).
//!
//! Writing: one `def Mesh` per mesh under a `def Xform "Root"` (the
//! `defaultPrim`), with `points`, `faceVertexCounts`, `faceVertexIndices`
//! (polygons kept), `normals` and `primvars:st` with `vertex` interpolation,
//! `extent`, and `subdivisionScheme = "none"`; the stage's `upAxis` and
//! `metersPerUnit` from the set, `"Y"` and `1` where it has none (rather
//! than leaving usd-core to assume centimetres). Prim names are the mesh
//! names made into identifiers and made unique. Floats are written in the
//! shortest form that reads back to the same `f32`.
//!
//! `.usdc` is read by converting it to usda text with `openusd` and parsing
//! that. It is not written: `openusd`'s crate writer (0.5 and 0.6) makes
//! files that usd-core 0.26 refuses ("Invalid children found in
//! primChildren field"), and newer `openusd` needs a newer rustc.

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;

use anyhow::{anyhow, bail, Context, Result};
use glam::{DMat4, DQuat, DVec3, Vec3};

use super::usd_text::{parse_layer, Attr, Layer, Prim, Specifier, Value};
use super::{Mesh, MeshSet, UpAxis};
use crate::util::float_fmt::push_float;

/// Reads the `Mesh` prims of a `.usda` file.
pub fn read_usda(path: &Path) -> Result<MeshSet> {
    let text = std::fs::read_to_string(path).with_context(|| format!("{}: cannot read", path.display()))?;
    read_usda_str(&text).map_err(|e| anyhow!("{}: {e:#}", path.display()))
}

/// Reads the `Mesh` prims of usda text (errors carry the line, not a file
/// name).
pub fn read_usda_str(text: &str) -> Result<MeshSet> {
    let layer = parse_layer(text).map_err(|e| anyhow!("{e}"))?;
    stage_meshes(&layer)
}

/// Reads the `Mesh` prims of a binary `.usdc` file.
pub fn read_usdc(path: &Path) -> Result<MeshSet> {
    let name = path.display().to_string();
    // The crate reader is not ours: a panic in it on a malformed file
    // becomes an error here.
    let text = std::panic::catch_unwind(|| -> Result<String> {
        let data = openusd::usdc::read_file(path)?;
        openusd::usda::TextWriter::write_to_string(&*data)
    })
    .map_err(|_| anyhow!("{name}: the usdc reader failed on this file"))?
    .map_err(|e| anyhow!("{name}: not a readable usdc file: {e:#}"))?;
    read_usda_str(&text).map_err(|e| anyhow!("{name} (as text): {e:#}"))
}

/// Writes `set` as a `.usda` file.
pub fn write_usda(path: &Path, set: &MeshSet) -> Result<()> {
    std::fs::write(path, usda_string(set)).with_context(|| format!("{}: cannot write", path.display()))
}

/// The path of prim `i` (`/A/B`), for messages.
fn prim_path(layer: &Layer<'_>, i: usize) -> String {
    let mut names = Vec::new();
    let mut at = Some(i);
    while let Some(k) = at {
        names.push(layer.prims[k].name.as_str());
        at = layer.prims[k].parent;
    }
    names.reverse();
    format!("/{}", names.join("/"))
}

fn stage_meshes(layer: &Layer<'_>) -> Result<MeshSet> {
    let up_axis = match layer.up_axis.as_deref() {
        None => None,
        Some("Y") => Some(UpAxis::Y),
        Some("Z") => Some(UpAxis::Z),
        Some(a) => bail!("upAxis \"{a}\" is neither \"Y\" nor \"Z\""),
    };
    let mut set = MeshSet { meshes: Vec::new(), up_axis, meters_per_unit: layer.meters_per_unit };
    let n = layer.prims.len();
    let mut world = vec![DMat4::IDENTITY; n];
    let mut defined = vec![false; n];
    for (i, prim) in layer.prims.iter().enumerate() {
        let (parent_world, parent_defined) = match prim.parent {
            Some(p) => (world[p], defined[p]),
            None => (DMat4::IDENTITY, true),
        };
        defined[i] = parent_defined && prim.specifier == Specifier::Def && prim.active;
        if !defined[i] {
            continue;
        }
        let path = prim_path(layer, i);
        let (local, reset) = local_transform(prim).with_context(|| format!("prim <{path}>, line {}", prim.line))?;
        world[i] = if reset { local } else { parent_world * local };
        if prim.type_name == "Mesh" {
            let mut mesh = prim_mesh(prim).with_context(|| format!("Mesh <{path}>, line {}", prim.line))?;
            if world[i] != DMat4::IDENTITY {
                mesh.transform(&world[i].as_mat4());
            }
            set.meshes.push(mesh);
        }
    }
    Ok(set)
}

/// The default value of `attr`, refusing one that is only animated.
fn value_of<'v>(attr: &'v Attr<'_>) -> Result<Option<&'v Value<'v>>> {
    match (&attr.value, attr.animated) {
        (Some(v), _) => Ok(Some(v)),
        (None, true) => bail!(
            "attribute '{}' (line {}) has only time samples, which are not supported (a default value is needed)",
            attr.name,
            attr.line
        ),
        (None, false) => Ok(None),
    }
}

fn num<T: std::str::FromStr>(v: &Value<'_>, what: &str) -> Result<T> {
    match v {
        Value::Num(s) | Value::Ident(s) => s.parse::<T>().map_err(|_| anyhow!("{what}: '{s}' is not a number")),
        other => bail!("{what}: expected a number, found {other:?}"),
    }
}

/// A tuple of `N` numbers.
fn tuple<T: std::str::FromStr + Copy + Default, const N: usize>(v: &Value<'_>, what: &str) -> Result<[T; N]> {
    match v {
        Value::Tuple(items) if items.len() == N => {
            let mut out = [T::default(); N];
            for (o, item) in out.iter_mut().zip(items) {
                *o = num(item, what)?;
            }
            Ok(out)
        }
        other => bail!("{what}: expected a tuple of {N} numbers, found {other:?}"),
    }
}

fn list<'v>(v: &'v Value<'v>, what: &str) -> Result<&'v [Value<'v>]> {
    match v {
        Value::List(items) => Ok(items),
        other => bail!("{what}: expected a list, found {other:?}"),
    }
}

/// The attribute `name` of `prim` as a list of `N`-tuples, if authored.
fn tuples_attr<T: std::str::FromStr + Copy + Default, const N: usize>(
    prim: &Prim<'_>,
    name: &str,
) -> Result<Option<Vec<[T; N]>>> {
    let Some(attr) = prim.attr(name) else { return Ok(None) };
    let Some(v) = value_of(attr)? else { return Ok(None) };
    let what = format!("'{name}' (line {})", attr.line);
    list(v, &what)?.iter().map(|item| tuple::<T, N>(item, &what)).collect::<Result<Vec<_>>>().map(Some)
}

/// The attribute `name` of `prim` as a list of integers, if authored.
fn ints_attr(prim: &Prim<'_>, name: &str) -> Result<Option<Vec<i64>>> {
    let Some(attr) = prim.attr(name) else { return Ok(None) };
    let Some(v) = value_of(attr)? else { return Ok(None) };
    let what = format!("'{name}' (line {})", attr.line);
    list(v, &what)?.iter().map(|item| num::<i64>(item, &what)).collect::<Result<Vec<_>>>().map(Some)
}

/// The local transform of a prim and whether it resets the parent's.
fn local_transform(prim: &Prim<'_>) -> Result<(DMat4, bool)> {
    let Some(order_attr) = prim.attr("xformOpOrder") else { return Ok((DMat4::IDENTITY, false)) };
    let Some(order) = value_of(order_attr)? else { return Ok((DMat4::IDENTITY, false)) };
    let mut m = DMat4::IDENTITY;
    let mut reset = false;
    for entry in list(order, "xformOpOrder")? {
        let op = match entry {
            Value::Str(s) => s.as_str(),
            other => bail!("xformOpOrder: expected a token, found {other:?}"),
        };
        if op == "!resetXformStack!" {
            // Ops before it have no meaning; the parent's transform is dropped.
            m = DMat4::IDENTITY;
            reset = true;
            continue;
        }
        let (inverse, name) = match op.strip_prefix("!invert!") {
            Some(rest) => (true, rest),
            None => (false, op),
        };
        let attr = prim.attr(name).ok_or_else(|| anyhow!("xformOpOrder names '{name}', which is not authored"))?;
        let value = value_of(attr)?.ok_or_else(|| anyhow!("xform op '{name}' has no value"))?;
        let mut op_m = op_matrix(name, value)?;
        if inverse {
            if op_m.determinant() == 0.0 {
                bail!("xform op '{name}' cannot be inverted");
            }
            op_m = op_m.inverse();
        }
        // USD composes row-vector matrices as op_n * ... * op_0; with
        // column vectors the ops multiply in xformOpOrder's order.
        m *= op_m;
    }
    Ok((m, reset))
}

/// The matrix of one xform op (`xformOp:<kind>[:suffix]`).
fn op_matrix(name: &str, v: &Value<'_>) -> Result<DMat4> {
    let kind = name.strip_prefix("xformOp:").map(|s| s.split(':').next().unwrap_or("")).unwrap_or("");
    let what = format!("xform op '{name}'");
    let axis = |c: char| match c {
        'X' => DVec3::X,
        'Y' => DVec3::Y,
        _ => DVec3::Z,
    };
    Ok(match kind {
        "translate" => DMat4::from_translation(DVec3::from(tuple::<f64, 3>(v, &what)?)),
        "scale" => DMat4::from_scale(DVec3::from(tuple::<f64, 3>(v, &what)?)),
        "rotateX" | "rotateY" | "rotateZ" => {
            let deg: f64 = num(v, &what)?;
            DMat4::from_axis_angle(axis(kind.chars().last().unwrap_or('Z')), deg.to_radians())
        }
        "rotateXYZ" | "rotateXZY" | "rotateYXZ" | "rotateYZX" | "rotateZXY" | "rotateZYX" => {
            let deg = tuple::<f64, 3>(v, &what)?;
            // rotateABC turns about A first, then B, then C; each angle is
            // the component of its own axis.
            let mut m = DMat4::IDENTITY;
            for c in kind["rotate".len()..].chars() {
                let a = match c {
                    'X' => deg[0],
                    'Y' => deg[1],
                    _ => deg[2],
                };
                m = DMat4::from_axis_angle(axis(c), a.to_radians()) * m;
            }
            m
        }
        "orient" => {
            let [w, x, y, z] = tuple::<f64, 4>(v, &what)?;
            let q = DQuat::from_xyzw(x, y, z, w);
            if q.length_squared() == 0.0 {
                bail!("{what}: zero quaternion");
            }
            DMat4::from_quat(q.normalize())
        }
        "transform" => {
            let rows = match v {
                Value::Tuple(rows) if rows.len() == 4 => rows,
                other => bail!("{what}: expected a matrix of 4 rows, found {other:?}"),
            };
            let mut a = [0.0f64; 16];
            for (r, row) in rows.iter().enumerate() {
                a[4 * r..4 * r + 4].copy_from_slice(&tuple::<f64, 4>(row, &what)?);
            }
            // USD's rows (translation in the last) are glam's columns.
            DMat4::from_cols_array(&a)
        }
        _ => bail!("unsupported xform op '{name}'"),
    })
}

/// How a primvar's values map onto a mesh.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Interp {
    Constant,
    Uniform,
    Vertex,
    FaceVarying,
}

/// A primvar's values with their interpolation and optional indices.
struct Primvar<T> {
    values: Vec<T>,
    interp: Interp,
    indices: Option<Vec<i64>>,
    name: String,
}

impl<T: Copy> Primvar<T> {
    /// Checks counts and ranges against a mesh with `faces` faces, `points`
    /// points and `corners` face corners.
    fn check(&self, faces: usize, points: usize, corners: usize) -> Result<()> {
        let (need, per) = match self.interp {
            Interp::Constant => (1, "constant"),
            Interp::Uniform => (faces, "uniform (one per face)"),
            Interp::Vertex => (points, "vertex (one per point)"),
            Interp::FaceVarying => (corners, "faceVarying (one per face corner)"),
        };
        let n = self.values.len();
        match &self.indices {
            Some(ix) => {
                if ix.len() < need {
                    bail!("'{}:indices' has {} entries; {per} needs {need}", self.name, ix.len());
                }
                if let Some((k, &i)) = ix.iter().enumerate().find(|(_, &i)| i < 0 || i as usize >= n) {
                    bail!("'{}:indices' entry {k} is {i}, out of range for {n} values", self.name);
                }
            }
            None if n < need => bail!("'{}' has {n} values; {per} needs {need}", self.name),
            None => {}
        }
        Ok(())
    }

    /// The value at one face corner.
    fn at(&self, face: usize, point: usize, corner: usize) -> T {
        let k = match self.interp {
            Interp::Constant => 0,
            Interp::Uniform => face,
            Interp::Vertex => point,
            Interp::FaceVarying => corner,
        };
        let k = self.indices.as_ref().map_or(k, |ix| ix[k] as usize);
        self.values[k]
    }

    /// Whether one value per point suffices.
    fn per_point(&self) -> bool {
        matches!(self.interp, Interp::Vertex | Interp::Constant)
    }
}

/// The primvar (or, for `normals`, plain attribute) `name`, if authored.
fn primvar<T: std::str::FromStr + Copy + Default, const N: usize>(
    prim: &Prim<'_>,
    name: &str,
    default: Interp,
) -> Result<Option<Primvar<[T; N]>>> {
    let Some(values) = tuples_attr::<T, N>(prim, name)? else { return Ok(None) };
    let interp = match prim.attr(name).and_then(|a| a.interpolation.as_deref()) {
        None => default,
        Some("constant") => Interp::Constant,
        Some("uniform") => Interp::Uniform,
        Some("vertex" | "varying") => Interp::Vertex,
        Some("faceVarying") => Interp::FaceVarying,
        Some(other) => bail!("'{name}' has unknown interpolation \"{other}\""),
    };
    let indices = ints_attr(prim, &format!("{name}:indices"))?;
    Ok(Some(Primvar { values, interp, indices, name: name.to_string() }))
}

/// The texture-coordinate primvar: `primvars:st`, else the first
/// `texCoord2*[]` primvar.
fn uv_primvar(prim: &Prim<'_>) -> Result<Option<Primvar<[f32; 2]>>> {
    let name = if prim.attr("primvars:st").is_some() {
        "primvars:st"
    } else {
        match prim.attrs.iter().find(|a| {
            a.array && a.name.starts_with("primvars:") && !a.name.ends_with(":indices") && a.type_name.starts_with("texCoord2")
        }) {
            Some(a) => a.name,
            None => return Ok(None),
        }
    };
    primvar::<f32, 2>(prim, name, Interp::Constant)
}

/// One `Mesh` prim in its own space.
fn prim_mesh(prim: &Prim<'_>) -> Result<Mesh> {
    let points: Vec<Vec3> = tuples_attr::<f32, 3>(prim, "points")?
        .ok_or_else(|| anyhow!("no 'points'"))?
        .into_iter()
        .map(Vec3::from)
        .collect();
    let counts = ints_attr(prim, "faceVertexCounts")?.unwrap_or_default();
    let fvi = ints_attr(prim, "faceVertexIndices")?.unwrap_or_default();
    let mut face_sizes = Vec::with_capacity(counts.len());
    for (f, &c) in counts.iter().enumerate() {
        if !(3..=u32::MAX as i64).contains(&c) {
            bail!("face {f} has {c} vertices (faceVertexCounts)");
        }
        face_sizes.push(c as u32);
    }
    let total: u64 = face_sizes.iter().map(|&c| c as u64).sum();
    if total != fvi.len() as u64 {
        bail!("faceVertexCounts add up to {total} but faceVertexIndices has {} entries", fvi.len());
    }
    let np = points.len();
    if let Some((k, &i)) = fvi.iter().enumerate().find(|(_, &i)| i < 0 || i as usize >= np) {
        bail!("faceVertexIndices entry {k} is {i}, out of range for {np} points");
    }
    let corner_points: Vec<u32> = fvi.iter().map(|&i| i as u32).collect();
    let normals = match primvar::<f32, 3>(prim, "primvars:normals", Interp::Constant)? {
        Some(n) => Some(n),
        None => primvar::<f32, 3>(prim, "normals", Interp::Vertex)?,
    };
    let uvs = uv_primvar(prim)?;
    let nc = corner_points.len();
    if let Some(n) = &normals {
        n.check(face_sizes.len(), np, nc)?;
    }
    if let Some(t) = &uvs {
        t.check(face_sizes.len(), np, nc)?;
    }
    let mut mesh = if normals.as_ref().is_none_or(|p| p.per_point()) && uvs.as_ref().is_none_or(|p| p.per_point()) {
        per_point_mesh(points, &face_sizes, corner_points, normals.as_ref(), uvs.as_ref())
    } else {
        split_mesh(&points, &face_sizes, &corner_points, normals.as_ref(), uvs.as_ref())
    };
    mesh.name = prim.name.clone();
    if let Some(a) = prim.attr("orientation") {
        if let Some(Value::Str(s)) = value_of(a)? {
            if s == "leftHanded" {
                reverse_faces(&mut mesh);
            }
        }
    }
    Ok(mesh)
}

/// The mesh when every attribute has one value per point.
fn per_point_mesh(
    points: Vec<Vec3>,
    face_sizes: &[u32],
    indices: Vec<u32>,
    normals: Option<&Primvar<[f32; 3]>>,
    uvs: Option<&Primvar<[f32; 2]>>,
) -> Mesh {
    let np = points.len();
    Mesh {
        normals: normals.map_or(Vec::new(), |n| (0..np).map(|p| Vec3::from(n.at(0, p, 0))).collect()),
        uvs: uvs.map_or(Vec::new(), |t| (0..np).map(|p| t.at(0, p, 0)).collect()),
        positions: points,
        face_sizes: face_sizes.to_vec(),
        indices,
        ..Mesh::default()
    }
}

/// The mesh with one vertex per distinct (point, normal, uv) over the face
/// corners (values compared bit for bit).
fn split_mesh(
    points: &[Vec3],
    face_sizes: &[u32],
    corner_points: &[u32],
    normals: Option<&Primvar<[f32; 3]>>,
    uvs: Option<&Primvar<[f32; 2]>>,
) -> Mesh {
    let mut mesh = Mesh { face_sizes: face_sizes.to_vec(), ..Mesh::default() };
    let mut seen: HashMap<(u32, [u32; 3], [u32; 2]), u32> = HashMap::new();
    let mut corner = 0usize;
    for (f, &size) in face_sizes.iter().enumerate() {
        for _ in 0..size {
            let p = corner_points[corner] as usize;
            let n = normals.map(|v| v.at(f, p, corner));
            let t = uvs.map(|v| v.at(f, p, corner));
            let key = (p as u32, n.unwrap_or_default().map(f32::to_bits), t.unwrap_or_default().map(f32::to_bits));
            let next = mesh.positions.len() as u32;
            let index = *seen.entry(key).or_insert_with(|| {
                mesh.positions.push(points[p]);
                if let Some(n) = n {
                    mesh.normals.push(Vec3::from(n));
                }
                if let Some(t) = t {
                    mesh.uvs.push(t);
                }
                next
            });
            mesh.indices.push(index);
            corner += 1;
        }
    }
    mesh
}

/// Reverses each face's winding, keeping its first vertex.
fn reverse_faces(mesh: &mut Mesh) {
    let mut start = 0usize;
    for &n in &mesh.face_sizes {
        mesh.indices[start + 1..start + n as usize].reverse();
        start += n as usize;
    }
}

/// `name` made into a USD identifier (`[A-Za-z_][A-Za-z0-9_]*`).
fn identifier(name: &str) -> String {
    let mut s: String = name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '_' { c } else { '_' }).collect();
    if s.is_empty() {
        s.push_str("mesh");
    }
    if s.starts_with(|c: char| c.is_ascii_digit()) {
        s.insert(0, '_');
    }
    s
}

/// Prim names for the meshes: identifiers, unique.
fn prim_names(set: &MeshSet) -> Vec<String> {
    let mut used = std::collections::HashSet::new();
    set.meshes
        .iter()
        .map(|m| {
            let base = identifier(&m.name);
            let mut name = base.clone();
            let mut k = 1;
            while !used.insert(name.clone()) {
                name = format!("{base}_{k}");
                k += 1;
            }
            name
        })
        .collect()
}

/// A float as usda writes it (`inf`, `-inf`, `nan` for the non-finite).
fn push_usd_float(out: &mut String, x: f32) {
    if x.is_nan() {
        out.push_str("nan");
    } else if x.is_infinite() {
        out.push_str(if x < 0.0 { "-inf" } else { "inf" });
    } else {
        push_float(out, x);
    }
}

/// Appends `[(a, b, c), ...]` for rows of floats.
fn push_tuples<const N: usize>(out: &mut String, rows: impl Iterator<Item = [f32; N]>) {
    out.push('[');
    for (i, row) in rows.enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        out.push('(');
        for (k, &x) in row.iter().enumerate() {
            if k > 0 {
                out.push_str(", ");
            }
            push_usd_float(out, x);
        }
        out.push(')');
    }
    out.push(']');
}

fn push_ints(out: &mut String, values: impl Iterator<Item = u32>) {
    out.push('[');
    for (i, v) in values.enumerate() {
        if i > 0 {
            out.push_str(", ");
        }
        let _ = write!(out, "{v}");
    }
    out.push(']');
}

/// The usda text of `set` (see the module documentation for the layout).
pub fn usda_string(set: &MeshSet) -> String {
    let up = match set.up_axis {
        Some(UpAxis::Z) => "Z",
        _ => "Y",
    };
    let mut out = String::from("#usda 1.0\n(\n    defaultPrim = \"Root\"\n    metersPerUnit = ");
    let _ = write!(out, "{}", set.meters_per_unit.unwrap_or(1.0));
    let _ = write!(out, "\n    upAxis = \"{up}\"\n)\n\ndef Xform \"Root\"\n{{\n");
    for (i, (mesh, name)) in set.meshes.iter().zip(prim_names(set)).enumerate() {
        if i > 0 {
            out.push('\n');
        }
        push_mesh_prim(&mut out, mesh, &name);
    }
    out.push_str("}\n");
    out
}

fn push_mesh_prim(out: &mut String, mesh: &Mesh, name: &str) {
    let _ = write!(out, "    def Mesh \"{name}\"\n    {{\n");
    if !mesh.positions.is_empty() {
        let (lo, hi) = mesh.positions.iter().fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), p| (lo.min(*p), hi.max(*p)));
        out.push_str("        float3[] extent = ");
        push_tuples(out, [lo.to_array(), hi.to_array()].into_iter());
        out.push('\n');
    }
    out.push_str("        int[] faceVertexCounts = ");
    push_ints(out, mesh.face_sizes.iter().copied());
    out.push_str("\n        int[] faceVertexIndices = ");
    push_ints(out, mesh.indices.iter().copied());
    out.push('\n');
    if !mesh.normals.is_empty() {
        out.push_str("        normal3f[] normals = ");
        push_tuples(out, mesh.normals.iter().map(|n| n.to_array()));
        out.push_str(" (\n            interpolation = \"vertex\"\n        )\n");
    }
    out.push_str("        point3f[] points = ");
    push_tuples(out, mesh.positions.iter().map(|p| p.to_array()));
    out.push('\n');
    if !mesh.uvs.is_empty() {
        out.push_str("        texCoord2f[] primvars:st = ");
        push_tuples(out, mesh.uvs.iter().copied());
        out.push_str(" (\n            interpolation = \"vertex\"\n        )\n");
    }
    out.push_str("        uniform token subdivisionScheme = \"none\"\n    }\n");
}
