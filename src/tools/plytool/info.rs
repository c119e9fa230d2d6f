//! `plytool info` (pbrt-v4 `cmd/plytool.cpp` `info`): for each file,
//!
//! ```text
//! <filename>:
//! \tTriangles: %d
//! \tQuads: %d
//! \tVertex positions: %d
//! \tVertex normals: %d
//! \tVertex uvs: %d
//! \tFace indices: %d
//! Notice: vertex %d is not used.          each vertex no face uses
//! \tBounding box: [ [ x, y, z ] - [ x, y, z ] ]
//! ```
//!
//! Every argument is a file name (pbrt-v4 parses no options here). PLY
//! files are read as pbrt-v4 reads them (triangles and quads; other faces
//! skipped with a warning). Ours also takes OBJ, glTF/GLB and USD files
//! (`mesh::io::read_mesh_file`, the format from the extension): their
//! meshes are merged into one and counted the same way. An unreadable file
//! is fatal, after the files before it have been printed.

use std::fmt::Write as _;
use std::path::Path;

use super::cat::floats_string;
use super::{emit, print_warnings, read_tri_quad, Ctx, Failure};
use crate::mesh::io::{merge_meshes, read_mesh_file, MeshFormat};
use crate::mesh::ply::TriQuadMesh;

/// What `plytool help info` prints (pbrt-v4's text).
pub const USAGE: &str = "usage: plytool info <filename...>\n";

/// Runs `plytool info`.
pub fn run(args: &[String], ctx: &mut Ctx) -> Result<i32, Failure> {
    for file in args {
        let mesh = read_any(ctx, file)?;
        emit(ctx, &info_text(file, &mesh))?;
    }
    Ok(0)
}

/// PLY (and any name with no known mesh extension, as pbrt-v4 reads every
/// file as PLY) through the PLY reader; the other formats through
/// `read_mesh_file`.
fn read_any(ctx: &mut Ctx, file: &str) -> Result<TriQuadMesh, Failure> {
    match MeshFormat::from_path(Path::new(file)) {
        Ok(MeshFormat::Ply { .. }) | Err(_) => read_tri_quad(ctx, file),
        Ok(_) => {
            let set = read_mesh_file(Path::new(file)).map_err(|e| Failure::Fatal(format!("{e:#}")))?;
            let (mesh, warnings) = TriQuadMesh::from_mesh(merge_meshes(&set))
                .map_err(|m| Failure::Fatal(format!("{file}: {m}")))?;
            print_warnings(ctx, &warnings);
            Ok(mesh)
        }
    }
}

/// Everything `plytool info` prints for one file.
pub fn info_text(file: &str, mesh: &TriQuadMesh) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{file}:");
    let _ = writeln!(s, "\tTriangles: {}", mesh.triangle_count());
    let _ = writeln!(s, "\tQuads: {}", mesh.quad_count());
    let _ = writeln!(s, "\tVertex positions: {}", mesh.p.len());
    let _ = writeln!(s, "\tVertex normals: {}", mesh.n.len());
    let _ = writeln!(s, "\tVertex uvs: {}", mesh.uv.len());
    let _ = writeln!(s, "\tFace indices: {}", mesh.face_indices.len());
    let mut used = vec![false; mesh.p.len()];
    for &v in mesh.tri_indices.iter().chain(&mesh.quad_indices) {
        if let Some(u) = used.get_mut(v as usize) {
            *u = true;
        }
    }
    for (i, _) in used.iter().enumerate().filter(|(_, &u)| !u) {
        let _ = writeln!(s, "Notice: vertex {i} is not used.");
    }
    // pbrt-v4's empty Bounds3f starts at (max, max, max) - (lowest, ...).
    let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
    for p in &mesh.p {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let _ = writeln!(s, "\tBounding box: [ {} - {} ]", floats_string(&lo), floats_string(&hi));
    s
}
