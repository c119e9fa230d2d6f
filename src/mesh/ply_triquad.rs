//! pbrt-v4's `TriQuadMesh` (`util/mesh.h`, `mesh.cpp`): what a `plymesh`
//! shape and `plytool` see of a PLY file. Triangles and quads only: faces
//! of other sizes are skipped with a warning, as `TriQuadMesh::ReadPly`
//! does; quads are kept in bilinear-patch vertex order (file vertices 0, 1,
//! 3, 2), the order pbrt-v4's `bilinearmesh` wants and `plytool cat` prints.
//!
//! `face_indices` holds the triangles' values, then the quads' (pbrt-v4
//! keeps them in file order, which misaligns them once triangles and quads
//! are separated, and keeps them for skipped faces too; here each value
//! stays with its face, and a skipped face takes its value with it).

use std::path::Path;

use glam::Vec3;

use super::{read_ply, PlyError, PlyHeader};
use crate::mesh::Mesh;

/// A triangle and quad mesh (pbrt-v4 `TriQuadMesh`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriQuadMesh {
    pub p: Vec<Vec3>,
    /// Empty, or one normal per vertex.
    pub n: Vec<Vec3>,
    /// Empty, or one (u, v) per vertex.
    pub uv: Vec<[f32; 2]>,
    /// Empty, or one value per face: triangles first, then quads.
    pub face_indices: Vec<i32>,
    /// Three vertex indices per triangle.
    pub tri_indices: Vec<i32>,
    /// Four vertex indices per quad, in bilinear-patch order.
    pub quad_indices: Vec<i32>,
}

/// A PLY file read as pbrt-v4 reads it.
#[derive(Clone, Debug)]
pub struct TriQuadPly {
    pub mesh: TriQuadMesh,
    pub header: PlyHeader,
    /// What pbrt-v4 warns about (faces of other sizes skipped).
    pub warnings: Vec<String>,
    /// What was read but not used ([`super::PlyData::notes`]).
    pub notes: Vec<String>,
}

/// Reads `path` as pbrt-v4's `TriQuadMesh::ReadPly` does.
pub fn read_tri_quad_ply(path: &Path) -> Result<TriQuadPly, PlyError> {
    let data = read_ply(path)?;
    let name = path.display().to_string();
    let (mesh, warnings) = TriQuadMesh::from_mesh(data.mesh).map_err(|m| PlyError::format(&name, m))?;
    Ok(TriQuadPly { mesh, header: data.header, warnings, notes: data.notes })
}

impl TriQuadMesh {
    /// Keeps the triangles and quads of `mesh`, with one warning per face
    /// size skipped. Fails when a vertex index does not fit in an `int`.
    pub fn from_mesh(mesh: Mesh) -> Result<(TriQuadMesh, Vec<String>), String> {
        if mesh.positions.len() > i32::MAX as usize {
            return Err(format!("{} vertices are more than int indices can address", mesh.positions.len()));
        }
        let mut out = TriQuadMesh { p: mesh.positions, n: mesh.normals, uv: mesh.uvs, ..Default::default() };
        if mesh.face_sizes.iter().all(|&n| n == 3) {
            // The common case: the index array is the triangle array.
            out.tri_indices = mesh.indices.into_iter().map(|i| i as i32).collect();
            out.face_indices = mesh.face_indices;
            return Ok((out, Vec::new()));
        }
        let has_fi = !mesh.face_indices.is_empty();
        let mut quad_fi = Vec::new();
        // Skipped faces by size, in order of first appearance.
        let mut skipped: Vec<(u32, u64)> = Vec::new();
        let mut start = 0usize;
        for (k, &n) in mesh.face_sizes.iter().enumerate() {
            let f = &mesh.indices[start..start + n as usize];
            start += n as usize;
            match n {
                3 => {
                    out.tri_indices.extend(f.iter().map(|&i| i as i32));
                    if has_fi {
                        out.face_indices.push(mesh.face_indices[k]);
                    }
                }
                4 => {
                    out.quad_indices.extend([f[0], f[1], f[3], f[2]].map(|i| i as i32));
                    if has_fi {
                        quad_fi.push(mesh.face_indices[k]);
                    }
                }
                _ => match skipped.iter_mut().find(|(s, _)| *s == n) {
                    Some((_, c)) => *c += 1,
                    None => skipped.push((n, 1)),
                },
            }
        }
        out.face_indices.extend(quad_fi);
        let warnings = skipped
            .iter()
            .map(|&(n, c)| {
                let faces = if c == 1 { "face".to_string() } else { format!("{c} faces") };
                format!("plymesh: Ignoring {faces} with {n} vertices (only triangles and quads are supported!)")
            })
            .collect();
        Ok((out, warnings))
    }

    /// Triangles (`tri_indices.len() / 3`).
    pub fn triangle_count(&self) -> usize {
        self.tri_indices.len() / 3
    }

    /// Quads (`quad_indices.len() / 4`).
    pub fn quad_count(&self) -> usize {
        self.quad_indices.len() / 4
    }

    /// Triangles and quads.
    pub fn face_count(&self) -> usize {
        self.triangle_count() + self.quad_count()
    }

    /// Checks that the arrays fit together; the message says which does not.
    pub fn validate(&self) -> Result<(), String> {
        let nv = self.p.len();
        if !self.n.is_empty() && self.n.len() != nv {
            return Err(format!("{} normals for {} vertices", self.n.len(), nv));
        }
        if !self.uv.is_empty() && self.uv.len() != nv {
            return Err(format!("{} uvs for {} vertices", self.uv.len(), nv));
        }
        if self.tri_indices.len() % 3 != 0 || self.quad_indices.len() % 4 != 0 {
            return Err("index arrays are not whole triangles and quads".to_string());
        }
        if !self.face_indices.is_empty() && self.face_indices.len() != self.face_count() {
            return Err(format!("{} face indices for {} faces", self.face_indices.len(), self.face_count()));
        }
        if let Some(&bad) = self.tri_indices.iter().chain(&self.quad_indices).find(|&&i| i < 0 || i as usize >= nv) {
            return Err(format!("vertex index {bad} out of range for {nv} vertices"));
        }
        Ok(())
    }

    /// Splits every quad into two triangles (file vertices 0 1 2 and
    /// 0 2 3), appended after the triangles (pbrt-v4
    /// `ConvertToOnlyTriangles`); a quad's face index goes to both.
    pub fn convert_to_only_triangles(&mut self) {
        if self.quad_indices.is_empty() {
            return;
        }
        let nt = self.triangle_count();
        self.tri_indices.reserve(6 * self.quad_count());
        for q in self.quad_indices.chunks_exact(4) {
            // Bilinear order q = (v0, v1, v3, v2) of the file's quad.
            self.tri_indices.extend_from_slice(&[q[0], q[1], q[3], q[0], q[3], q[2]]);
        }
        if !self.face_indices.is_empty() {
            let quad_fi = self.face_indices.split_off(nt);
            self.face_indices.extend(quad_fi.iter().flat_map(|&f| [f, f]));
        }
        self.quad_indices.clear();
    }

    /// Vertex normals as the normalised sum of the unit normals of the
    /// triangles around each vertex (pbrt-v4 `ComputeNormals`; quads count
    /// as their two triangles). A vertex with no non-degenerate triangle
    /// gets (0, 0, 0). Triangles with an index out of range are passed over.
    pub fn compute_normals(&mut self) {
        let nv = self.p.len();
        let mut n = vec![Vec3::ZERO; nv];
        let mut add = |v: [i32; 3]| {
            let [a, b, c] = v.map(|i| i as usize);
            if a >= nv || b >= nv || c >= nv {
                return;
            }
            let face = (self.p[b] - self.p[a]).cross(self.p[c] - self.p[b]);
            if face.length_squared() > 0.0 {
                let face = face.normalize();
                n[a] += face;
                n[b] += face;
                n[c] += face;
            }
        };
        for t in self.tri_indices.chunks_exact(3) {
            add([t[0], t[1], t[2]]);
        }
        for q in self.quad_indices.chunks_exact(4) {
            add([q[0], q[1], q[3]]);
            add([q[0], q[3], q[2]]);
        }
        for v in &mut n {
            if v.length_squared() > 0.0 {
                *v = v.normalize();
            }
        }
        self.n = n;
    }
}
