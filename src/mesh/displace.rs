//! Displacement mapping of triangle meshes: pbrt-v4's `TriQuadMesh::Displace`
//! (`util/mesh.h`), used by the `plymesh` shape's `displacement` parameter and
//! by `plytool displace`.
//!
//! The pipeline, as pbrt-v4 runs it:
//! 1. vertex normals are computed if the mesh has none ([`vertex_normals`]);
//! 2. every triangle is bisected on its longest edge, at the edge's midpoint,
//!    until all three of its edges are shorter than the maximum length
//!    ([`split_edges`]); a midpoint is made once per edge and shared by both
//!    triangles on it, so the refined mesh has no T-junctions or cracks;
//!    normals (normalised sum) and uvs (mean) of new vertices come from the
//!    edge's endpoints;
//! 3. each vertex moves along its normal by `f(p, n, uv)` ([`displace_vertices`]);
//! 4. normals are recomputed from the displaced positions.
//!
//! [`displace`] runs all four. Differences from pbrt-v4, all on input pbrt-v4
//! does not survive: the refinement uses an explicit stack instead of
//! recursion, stops with an error past [`MAX_TRIANGLES`] or on non-finite
//! positions or lengths and leaves edges that f32 cannot halve (pbrt-v4
//! recurses without end), and keeps one face index per output triangle
//! (pbrt-v4 keeps the input's array unchanged).

use std::collections::HashMap;

use glam::Vec3;
use rayon::prelude::*;

use super::Mesh;

/// Refinement stops with [`DisplaceError::TooManyTriangles`] rather than
/// produce more triangles than this (2^27: 1.5 GiB of indices alone).
pub const MAX_TRIANGLES: usize = 1 << 27;

/// A triangle mesh with optional per-vertex normals and uvs.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriMesh {
    pub positions: Vec<Vec3>,
    /// Empty, or one normal per vertex.
    pub normals: Vec<Vec3>,
    /// Empty, or one (u, v) per vertex.
    pub uvs: Vec<[f32; 2]>,
    /// Vertex indices of each triangle.
    pub triangles: Vec<[u32; 3]>,
    /// Empty, or one integer per triangle (PLY `face_indices`).
    pub face_indices: Vec<i32>,
}

/// What stops a displacement.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DisplaceError {
    /// pbrt-v4's own limitation, with its message.
    #[error("Vertex uvs are currently required by Displace(). Sorry.")]
    MissingUvs,
    #[error("maximum edge length {0} must be a positive finite number")]
    BadEdgeLength(f32),
    #[error("edge between vertices {0} and {1} has a non-finite length")]
    NonFinite(u32, u32),
    #[error("refining to edges shorter than {0} needs too many triangles (more than {1})")]
    TooManyTriangles(f32, usize),
    #[error("invalid mesh: {0}")]
    Invalid(String),
}

impl TriMesh {
    /// The triangles of a polygon mesh, faces fan-triangulated from their
    /// first vertex. For a PLY quad read in pbrt-v4's bilinear order
    /// (0, 1, 3, 2 of the file) this gives the same two triangles as
    /// pbrt-v4's `ConvertToOnlyTriangles`. Face indices are repeated for each
    /// triangle of a face.
    pub fn from_mesh(mesh: &Mesh) -> TriMesh {
        let triangles = mesh.triangulate();
        let face_indices = if mesh.face_indices.is_empty() {
            Vec::new()
        } else {
            let per_face = mesh
                .face_sizes
                .iter()
                .map(|&n| n.saturating_sub(2) as usize);
            mesh.face_indices
                .iter()
                .zip(per_face)
                .flat_map(|(&fi, k)| std::iter::repeat_n(fi, k))
                .collect()
        };
        TriMesh {
            positions: mesh.positions.clone(),
            normals: mesh.normals.clone(),
            uvs: mesh.uvs.clone(),
            triangles,
            face_indices,
        }
    }

    /// The polygon-mesh form (every face a triangle), named `name`.
    pub fn into_mesh(self, name: String) -> Mesh {
        Mesh {
            name,
            face_sizes: vec![3; self.triangles.len()],
            indices: self.triangles.iter().flatten().copied().collect(),
            positions: self.positions,
            normals: self.normals,
            uvs: self.uvs,
            face_indices: self.face_indices,
        }
    }

    /// Checks attribute counts and index ranges; the message says what is wrong.
    pub fn validate(&self) -> Result<(), String> {
        let nv = self.positions.len();
        if !self.normals.is_empty() && self.normals.len() != nv {
            return Err(format!(
                "{} normals for {} vertices",
                self.normals.len(),
                nv
            ));
        }
        if !self.uvs.is_empty() && self.uvs.len() != nv {
            return Err(format!("{} uvs for {} vertices", self.uvs.len(), nv));
        }
        if !self.face_indices.is_empty() && self.face_indices.len() != self.triangles.len() {
            let (f, t) = (self.face_indices.len(), self.triangles.len());
            return Err(format!("{f} face indices for {t} triangles"));
        }
        for (t, tri) in self.triangles.iter().enumerate() {
            if let Some(&i) = tri.iter().find(|&&i| i as usize >= nv) {
                return Err(format!(
                    "triangle {t}: vertex index {i} out of range: {nv} vertices"
                ));
            }
        }
        Ok(())
    }

    /// Total area of the triangles (in f64).
    pub fn area(&self) -> f64 {
        self.triangles
            .iter()
            .map(|t| {
                let p = |i: u32| self.positions[i as usize].as_dvec3();
                0.5 * (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0])).length()
            })
            .sum()
    }
}

/// Per-vertex normals as pbrt-v4's `TriQuadMesh::ComputeNormals`: the
/// normalised sum of the unit normals of the triangles around the vertex
/// (each triangle counts once, whatever its area or angle), oriented by the
/// winding (`(p1 - p0) × (p2 - p1)`). Degenerate triangles add nothing; a
/// vertex on none gets the zero vector. Indices must be in range.
pub fn vertex_normals(positions: &[Vec3], triangles: &[[u32; 3]]) -> Vec<Vec3> {
    let mut n = vec![Vec3::ZERO; positions.len()];
    for t in triangles {
        let p = t.map(|i| positions[i as usize]);
        let face = (p[1] - p[0]).cross(p[2] - p[1]);
        if face.length_squared() > 0.0 {
            let face = face.normalize();
            for &i in t {
                n[i as usize] += face;
            }
        }
    }
    for v in &mut n {
        *v = v.normalize_or_zero();
    }
    n
}

/// Refines with the Euclidean distance: see [`split_edges_with`].
pub fn split_edges(mesh: &TriMesh, max_edge_length: f32) -> Result<TriMesh, DisplaceError> {
    split_edges_with(mesh, max_edge_length, |a, b| a.distance(b))
}

/// Bisects triangles at the midpoint of their longest edge until every
/// edge's `distance` is below `max_edge_length` (an edge exactly that long is
/// split, as pbrt-v4 does). `distance` lets the caller measure in another
/// space (pbrt-v4 measures `plymesh` edges in render space). Midpoints are
/// shared between the triangles on an edge, so the result is conforming:
/// the edges of the input that no triangle splits stay as they are and
/// every split edge is split the same way from both sides. Output triangles
/// keep their parent's winding and face index; new vertices are appended
/// after the input's, with interpolated normals and uvs where the input has
/// them. Output order is pbrt-v4's (depth first, first half first).
/// An edge whose halves would not both be at most 3/4 of its length
/// (f32 rounding far from the origin, or a `distance` that is not a
/// metric) is left as it is, whatever its length, where pbrt-v4 never stops.
pub fn split_edges_with(
    mesh: &TriMesh,
    max_edge_length: f32,
    distance: impl Fn(Vec3, Vec3) -> f32,
) -> Result<TriMesh, DisplaceError> {
    split_edges_capped(mesh, max_edge_length, distance, MAX_TRIANGLES)
}

/// [`split_edges_with`] with a cap on the output triangle count other than
/// [`MAX_TRIANGLES`]: more than `max_triangles` is an error.
pub fn split_edges_capped(
    mesh: &TriMesh,
    max_edge_length: f32,
    distance: impl Fn(Vec3, Vec3) -> f32,
    max_triangles: usize,
) -> Result<TriMesh, DisplaceError> {
    if !(max_edge_length > 0.0 && max_edge_length.is_finite()) {
        return Err(DisplaceError::BadEdgeLength(max_edge_length));
    }
    mesh.validate().map_err(DisplaceError::Invalid)?;
    let mut out = TriMesh {
        positions: mesh.positions.clone(),
        normals: mesh.normals.clone(),
        uvs: mesh.uvs.clone(),
        triangles: Vec::with_capacity(mesh.triangles.len()),
        face_indices: Vec::new(),
    };
    let mut midpoints: HashMap<(u32, u32), u32> = HashMap::new();
    let mut stack: Vec<[u32; 3]> = Vec::new();
    for (t, &tri) in mesh.triangles.iter().enumerate() {
        stack.push(tri);
        while let Some(v) = stack.pop() {
            match longest_edge_to_split(&out.positions, v, max_edge_length, &distance)? {
                None => {
                    if out.triangles.len() >= max_triangles {
                        return Err(DisplaceError::TooManyTriangles(
                            max_edge_length,
                            max_triangles,
                        ));
                    }
                    out.triangles.push(v);
                }
                Some([a, b, c]) => {
                    let m = midpoint_vertex(&mut out, &mut midpoints, a, b).ok_or(
                        DisplaceError::TooManyTriangles(max_edge_length, max_triangles),
                    )?;
                    // Pushed second-half first so the first half comes out first.
                    stack.push([m, b, c]);
                    stack.push([a, m, c]);
                }
            }
        }
        if let Some(&fi) = mesh.face_indices.get(t) {
            out.face_indices.resize(out.triangles.len(), fi);
        }
    }
    Ok(out)
}

/// `None` when all edges of `v` are short enough, else `v` rotated so that
/// its first two vertices span the edge to split (pbrt-v4's choice on ties).
fn longest_edge_to_split(
    p: &[Vec3],
    v: [u32; 3],
    max: f32,
    distance: &impl Fn(Vec3, Vec3) -> f32,
) -> Result<Option<[u32; 3]>, DisplaceError> {
    let d = |a: u32, b: u32| -> Result<f32, DisplaceError> {
        let (pa, pb) = (p[a as usize], p[b as usize]);
        let d = distance(pa, pb);
        if !d.is_finite() {
            return Err(DisplaceError::NonFinite(a, b));
        }
        if d < max {
            return Ok(d);
        }
        // Halving must shorten the edge; where f32 rounding (or a distance
        // that is not a metric) defeats that, the edge counts as short.
        // This depends on the edge alone, so both its triangles agree.
        let m = (pa + pb) * 0.5;
        let progress = distance(pa, m) <= 0.75 * d && distance(m, pb) <= 0.75 * d;
        Ok(if progress { d } else { 0.0 })
    };
    let [v0, v1, v2] = v;
    let (d01, d12, d20) = (d(v0, v1)?, d(v1, v2)?, d(v2, v0)?);
    if d01 < max && d12 < max && d20 < max {
        return Ok(None);
    }
    Ok(Some(if d01 > d12 {
        if d01 > d20 {
            [v0, v1, v2]
        } else {
            [v2, v0, v1]
        }
    } else if d12 > d20 {
        [v1, v2, v0]
    } else {
        [v2, v0, v1]
    }))
}

/// The vertex at the midpoint of edge (a, b), made on first request;
/// `None` when vertex indices would overflow `u32`.
fn midpoint_vertex(
    mesh: &mut TriMesh,
    midpoints: &mut HashMap<(u32, u32), u32>,
    a: u32,
    b: u32,
) -> Option<u32> {
    let key = (a.min(b), a.max(b));
    if let Some(&m) = midpoints.get(&key) {
        return Some(m);
    }
    let m = u32::try_from(mesh.positions.len())
        .ok()
        .filter(|&m| m < u32::MAX)?;
    let (ai, bi) = (a as usize, b as usize);
    mesh.positions
        .push((mesh.positions[ai] + mesh.positions[bi]) * 0.5);
    if !mesh.normals.is_empty() {
        let n = mesh.normals[ai] + mesh.normals[bi];
        mesh.normals.push(if n.length_squared() > 0.0 {
            n.normalize()
        } else {
            n
        });
    }
    if !mesh.uvs.is_empty() {
        let (u, w) = (mesh.uvs[ai], mesh.uvs[bi]);
        mesh.uvs.push([(u[0] + w[0]) * 0.5, (u[1] + w[1]) * 0.5]);
    }
    midpoints.insert(key, m);
    Some(m)
}

/// Moves every vertex along its normal: `p += f(p, n, uv) * n`, in parallel.
/// The mesh must have one normal per vertex; vertices get `uv` (0, 0) when
/// the mesh has no uvs. Normals are left as they were.
pub fn displace_vertices(mesh: &mut TriMesh, f: impl Fn(Vec3, Vec3, [f32; 2]) -> f32 + Sync) {
    let TriMesh {
        positions,
        normals,
        uvs,
        ..
    } = mesh;
    let (normals, uvs) = (&*normals, &*uvs);
    positions.par_iter_mut().enumerate().for_each(|(i, p)| {
        let n = normals[i];
        let uv = uvs.get(i).copied().unwrap_or([0.0, 0.0]);
        *p += f(*p, n, uv) * n;
    });
}

/// pbrt-v4's displacement of a mesh, the whole pipeline (see the module
/// doc): normals if missing, [`split_edges_with`] under `distance`, then
/// `p += f(p, n, uv) * n`, then normals recomputed with [`vertex_normals`].
/// Errors: no uvs (as pbrt-v4), a bad edge length, non-finite positions,
/// too many triangles, an invalid mesh.
pub fn displace(
    mesh: &TriMesh,
    max_edge_length: f32,
    distance: impl Fn(Vec3, Vec3) -> f32,
    f: impl Fn(Vec3, Vec3, [f32; 2]) -> f32 + Sync,
) -> Result<TriMesh, DisplaceError> {
    if mesh.uvs.is_empty() {
        return Err(DisplaceError::MissingUvs);
    }
    mesh.validate().map_err(DisplaceError::Invalid)?;
    let mut refined = if mesh.normals.is_empty() {
        let with_normals = TriMesh {
            normals: vertex_normals(&mesh.positions, &mesh.triangles),
            ..mesh.clone()
        };
        split_edges_with(&with_normals, max_edge_length, distance)?
    } else {
        split_edges_with(mesh, max_edge_length, distance)?
    };
    displace_vertices(&mut refined, f);
    refined.normals = vertex_normals(&refined.positions, &refined.triangles);
    Ok(refined)
}
