//! The `plymesh` shape (pbrt-v4 `Shape::Create` for "plymesh"): a PLY file
//! read as pbrt-v4's `TriQuadMesh` (`mesh::ply`), its triangles as a
//! triangle mesh and its quads as bilinear patches (vertex order 0 1 3 2 of
//! the file's quad, as the reader keeps them), optionally displaced.
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `filename` | string | "" | the PLY file (ASCII or binary, gzip-compressed or not) |
//! | `displacement` | texture | none | float texture moving each vertex along its normal |
//! | `edgelength` | float | 1 | with displacement: edges are split until shorter than this (in rendering space), times `--displacement-edge-scale` |
//!
//! A file that cannot be read, an index out of range, a missing texture
//! and displacement without uvs are fatal.

use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::bilinear::{self, BilinearPatchMesh};
use super::triangle::{self, TriangleMesh};
use super::{Shape, ShapeOptions};
use crate::mesh::displace::{displace, TriMesh};
use crate::mesh::ply::{read_tri_quad_ply, TriQuadMesh};
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result, SceneError};
use crate::util::error::Reporter;
use crate::util::transform::Transform;

/// The shapes of a `plymesh`.
pub fn create(
    params: &ParameterDictionary,
    render_from_object: &Arc<Transform>,
    reverse_orientation: bool,
    loc: &FileLoc,
    opts: &ShapeOptions<'_>,
    reporter: &mut Reporter,
) -> Result<Vec<Shape>> {
    let filename = params.get_one_string("filename", "")?;
    let path = opts.resolve(&filename);
    let ply = read_tri_quad_ply(&path).map_err(|e| SceneError::at(loc, e.to_string()))?;
    for w in &ply.warnings {
        reporter.warning(Some(loc), w.clone());
    }
    let mut mesh = ply.mesh;
    mesh.validate()
        .map_err(|m| SceneError::at(loc, format!("{}: {}", path.display(), m)))?;
    let edge_length = params.get_one_float("edgelength", 1.0)? * opts.edge_scale();
    if let Some(tex) = params.get_texture("displacement")? {
        let textures = match opts.textures {
            Some(t) if t.has(&tex) => t,
            _ => {
                return Err(SceneError::at(
                    loc,
                    format!("{}: no such texture defined.", tex),
                ))
            }
        };
        mesh = displaced(&mesh, render_from_object, edge_length, &|p, n, uv| {
            textures.evaluate(&tex, p, n, uv)
        })
        .map_err(|m| SceneError::at(loc, m))?;
    }
    Ok(shapes_of(mesh, render_from_object, reverse_orientation))
}

/// Triangles, then bilinear patches, of a validated mesh.
pub fn shapes_of(
    mesh: TriQuadMesh,
    render_from_object: &Arc<Transform>,
    reverse_orientation: bool,
) -> Vec<Shape> {
    let nt = mesh.triangle_count();
    let uv: Vec<Vec2> = mesh.uv.iter().map(|&a| Vec2::from_array(a)).collect();
    let (tri_fi, quad_fi) = if mesh.face_indices.is_empty() {
        (Vec::new(), Vec::new())
    } else {
        let (a, b) = mesh.face_indices.split_at(nt);
        (a.to_vec(), b.to_vec())
    };
    let mut shapes = Vec::new();
    if !mesh.tri_indices.is_empty() {
        let tm = TriangleMesh::new(
            render_from_object,
            reverse_orientation,
            mesh.tri_indices.iter().map(|&i| i as u32).collect(),
            mesh.p.clone(),
            Vec::new(),
            mesh.n.clone(),
            uv.clone(),
            tri_fi,
        );
        shapes.extend(triangle::triangles(&Arc::new(tm)));
    }
    if !mesh.quad_indices.is_empty() {
        let bm = BilinearPatchMesh::new(
            render_from_object,
            reverse_orientation,
            mesh.quad_indices.iter().map(|&i| i as u32).collect(),
            mesh.p,
            mesh.n,
            uv,
            quad_fi,
            None,
        );
        shapes.extend(bilinear::patches(&Arc::new(bm)));
    }
    shapes
}

/// pbrt-v4's `TriQuadMesh::Displace`: quads split into triangles, normals
/// computed if absent, edges split until shorter than `edge_length` in
/// rendering space, vertices moved by `f(p, n, uv)` along the normal
/// (object-space p and n, as pbrt-v4 passes them), normals recomputed.
fn displaced(
    mesh: &TriQuadMesh,
    render_from_object: &Transform,
    edge_length: f32,
    f: &(dyn Fn(Vec3, Vec3, Vec2) -> f32 + Sync),
) -> std::result::Result<TriQuadMesh, String> {
    let mut m = mesh.clone();
    m.convert_to_only_triangles();
    let tri = TriMesh {
        positions: m.p,
        normals: m.n,
        uvs: m.uv,
        triangles: m
            .tri_indices
            .chunks_exact(3)
            .map(|t| [t[0] as u32, t[1] as u32, t[2] as u32])
            .collect(),
        face_indices: m.face_indices,
    };
    let distance = |a: Vec3, b: Vec3| {
        render_from_object
            .apply_point(a)
            .distance(render_from_object.apply_point(b))
    };
    let out = displace(&tri, edge_length, distance, |p, n, uv| {
        f(p, n, Vec2::from_array(uv))
    })
    .map_err(|e| e.to_string())?;
    Ok(TriQuadMesh {
        p: out.positions,
        n: out.normals,
        uv: out.uvs,
        face_indices: out.face_indices,
        tri_indices: out
            .triangles
            .iter()
            .flat_map(|t| t.iter().map(|&i| i as i32))
            .collect(),
        quad_indices: Vec::new(),
    })
}
