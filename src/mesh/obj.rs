//! Wavefront OBJ read (through `tobj`) and write.
//!
//! Reading: every `o` or `g` section becomes its own [`Mesh`] named after
//! it, and so does each run of faces after a `usemtl` change inside one
//! (tobj splits there; the material itself is read from the MTL file when
//! it can be found but not kept, since a [`Mesh`] has no material).
//! Faces keep their polygon sizes; points and lines are dropped. Vertices
//! are one per distinct `v/vt/vn` triple, so a position with two normals or
//! uvs becomes two vertices (the seam stays). Negative (relative) indices
//! count back from the last `v`, `vt` or `vn` read so far. Before tobj
//! sees the file, every face index is checked here, so a bad one is
//! reported with its line (and tobj's unchecked arithmetic on huge
//! indices is never reached).
//!
//! Writing: one `o` section per mesh; `v`, then `vt` and `vn` where the
//! mesh has them, with faces `f a/a/a` sharing one index for all three
//! (`a//a`, `a/a` or `a` when attributes are missing). uvs mean the same as
//! in PLY and USD (v up), so they are written as they are. Floats are the
//! shortest text that reads back to the same `f32`.

use std::fmt::Write as _;
use std::io::BufReader;
use std::path::Path;

use anyhow::{anyhow, bail, Context, Result};
use glam::Vec3;

use super::{Mesh, MeshSet};
use crate::util::float_fmt::push_float;

/// Reads an OBJ file (and its MTL, if any, for tobj's grouping).
pub fn read_obj(path: &Path) -> Result<MeshSet> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).with_context(|| format!("{name}: cannot read"))?;
    check_face_indices(&bytes).map_err(|e| anyhow!("{name}: {e}"))?;
    let dir = path.parent().map(Path::to_path_buf).unwrap_or_default();
    let opts = tobj::LoadOptions { single_index: true, triangulate: false, ignore_points: true, ignore_lines: true };
    let (models, _materials) = tobj::load_obj_buf(&mut BufReader::new(&bytes[..]), &opts, |p| tobj::load_mtl(dir.join(p)))
        .map_err(|e| anyhow!("{name}: {e}"))?;
    let meshes = models.into_iter().map(model_mesh).collect::<Result<Vec<_>>>().map_err(|e| anyhow!("{name}: {e}"))?;
    Ok(MeshSet { meshes, ..MeshSet::default() })
}

/// Checks that every index of every `f` line refers to an element read
/// before it (1-based, or negative counting back); the message has the line.
fn check_face_indices(bytes: &[u8]) -> Result<()> {
    let text = String::from_utf8_lossy(bytes);
    let mut counts = [0i64; 3];
    for (ln, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => counts[0] += 1,
            Some("vt") => counts[1] += 1,
            Some("vn") => counts[2] += 1,
            Some("f") => {
                for corner in words {
                    for (k, part) in corner.split('/').enumerate().take(3) {
                        if part.is_empty() && k > 0 {
                            continue;
                        }
                        let what = ["vertex", "texture coordinate", "normal"][k];
                        let i: i64 = part.parse().map_err(|_| anyhow!("line {}: bad face index '{corner}'", ln + 1))?;
                        let n = counts[k];
                        if i == 0 || i > n || (i < 0 && -i > n) {
                            bail!("line {}: face {what} index {i} out of range ({n} defined so far)", ln + 1);
                        }
                    }
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// One tobj model as a [`Mesh`].
fn model_mesh(model: tobj::Model) -> Result<Mesh> {
    let m = model.mesh;
    let nv = m.positions.len() / 3;
    let vec3s = |a: &[f32]| a.chunks_exact(3).map(|c| Vec3::new(c[0], c[1], c[2])).collect::<Vec<_>>();
    for (what, len, per) in [("normals (vn)", m.normals.len(), 3), ("texture coordinates (vt)", m.texcoords.len(), 2)] {
        if len != 0 && len != per * nv {
            bail!("object '{}': some face corners have {what} and some do not", model.name);
        }
    }
    let face_sizes = if m.face_arities.is_empty() { vec![3; m.indices.len() / 3] } else { m.face_arities };
    Ok(Mesh {
        name: model.name,
        positions: vec3s(&m.positions),
        normals: vec3s(&m.normals),
        uvs: m.texcoords.chunks_exact(2).map(|c| [c[0], c[1]]).collect(),
        face_sizes,
        indices: m.indices,
        face_indices: Vec::new(),
    })
}

/// Writes `set` as an OBJ file.
pub fn write_obj(path: &Path, set: &MeshSet) -> Result<()> {
    std::fs::write(path, obj_string(set)).with_context(|| format!("{}: cannot write", path.display()))
}

fn push_row(out: &mut String, tag: &str, values: &[f32]) {
    out.push_str(tag);
    for &x in values {
        out.push(' ');
        push_float(out, x);
    }
    out.push('\n');
}

/// The OBJ text of `set`.
pub fn obj_string(set: &MeshSet) -> String {
    let mut out = String::from("# written by pbrt-rs\n");
    let mut base = 1u64;
    for mesh in &set.meshes {
        // A name is the rest of the `o` line: no line breaks in it.
        let name = mesh.name.replace(['\n', '\r'], " ");
        let name = if name.trim().is_empty() { "mesh" } else { name.trim() };
        let _ = writeln!(out, "o {name}");
        for p in &mesh.positions {
            push_row(&mut out, "v", &p.to_array());
        }
        for t in &mesh.uvs {
            push_row(&mut out, "vt", t);
        }
        for n in &mesh.normals {
            push_row(&mut out, "vn", &n.to_array());
        }
        let (has_t, has_n) = (!mesh.uvs.is_empty(), !mesh.normals.is_empty());
        let mut start = 0usize;
        for &size in &mesh.face_sizes {
            out.push('f');
            for &i in &mesh.indices[start..start + size as usize] {
                let k = base + i as u64;
                let _ = match (has_t, has_n) {
                    (true, true) => write!(out, " {k}/{k}/{k}"),
                    (false, true) => write!(out, " {k}//{k}"),
                    (true, false) => write!(out, " {k}/{k}"),
                    (false, false) => write!(out, " {k}"),
                };
            }
            out.push('\n');
            start += size as usize;
        }
        base += mesh.positions.len() as u64;
    }
    out
}
