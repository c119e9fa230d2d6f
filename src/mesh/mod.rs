//! Meshes as a library: the in-memory polygon mesh every reader fills and
//! every writer takes, and the readers and writers for PLY, OBJ, glTF/GLB
//! and USD.
//!
//! Attributes are per vertex. Formats that index attributes per face corner
//! (OBJ's separate `v/vt/vn` indices, USD `faceVarying` primvars) have
//! their vertices split on read wherever a position carries more than one
//! normal or uv, so that every format converts into every other without
//! losing a seam (trimesh does the same).

pub mod displace;
pub mod gltf;
pub mod io;
pub mod obj;
pub mod ply;
pub mod usd;
mod usd_text;

use glam::{Mat4, Vec3};

/// A polygon mesh: positions, optional per-vertex normals and uvs, and
/// faces of any size (`face_sizes[i]` vertex indices of face `i`, stored
/// one after another in `indices`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Name of the mesh (node, prim or object name) where the format has one.
    pub name: String,
    pub positions: Vec<Vec3>,
    /// Empty, or one normal per vertex.
    pub normals: Vec<Vec3>,
    /// Empty, or one (u, v) per vertex.
    pub uvs: Vec<[f32; 2]>,
    /// Number of vertices of each face (3 or more).
    pub face_sizes: Vec<u32>,
    /// Vertex indices of all faces, concatenated.
    pub indices: Vec<u32>,
    /// Empty, or one integer per face (PLY `face_indices`, pbrt-v4's
    /// `faceIndices`, used for Ptex lookups).
    pub face_indices: Vec<i32>,
}

/// The meshes of one file, with the units a scene format declares.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshSet {
    pub meshes: Vec<Mesh>,
    /// The up axis the file declares (USD `upAxis`, glTF is +Y); `None`
    /// where the format has no such notion.
    pub up_axis: Option<UpAxis>,
    /// Metres per scene unit (USD `metersPerUnit`; glTF is 1).
    pub meters_per_unit: Option<f64>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum UpAxis {
    Y,
    Z,
}

impl Mesh {
    pub fn face_count(&self) -> usize {
        self.face_sizes.len()
    }

    /// Number of triangles after fan triangulation.
    pub fn triangle_count(&self) -> usize {
        self.face_sizes.iter().map(|&n| n.saturating_sub(2) as usize).sum()
    }

    /// True when every face is a triangle.
    pub fn is_triangles(&self) -> bool {
        self.face_sizes.iter().all(|&n| n == 3)
    }

    /// Triangle vertex indices by fan triangulation of each face from its
    /// first vertex (the convention of OBJ, USD and trimesh for convex
    /// polygons), faces in order.
    pub fn triangulate(&self) -> Vec<[u32; 3]> {
        let mut tris = Vec::with_capacity(self.triangle_count());
        let mut start = 0usize;
        for &n in &self.face_sizes {
            let f = &self.indices[start..start + n as usize];
            for k in 1..(n as usize).saturating_sub(1) {
                tris.push([f[0], f[k], f[k + 1]]);
            }
            start += n as usize;
        }
        tris
    }

    /// Total surface area of the triangulated mesh.
    pub fn area(&self) -> f64 {
        self.triangulate()
            .iter()
            .map(|t| {
                let p = |i: u32| self.positions[i as usize].as_dvec3();
                0.5 * (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0])).length()
            })
            .sum()
    }

    /// Checks the invariants: sizes ≥ 3 summing to `indices.len()`, every
    /// index in range, attribute arrays empty or one per vertex,
    /// `face_indices` empty or one per face. The message says what is wrong.
    pub fn validate(&self) -> Result<(), String> {
        let nv = self.positions.len();
        if !self.normals.is_empty() && self.normals.len() != nv {
            return Err(format!("{} normals for {} vertices", self.normals.len(), nv));
        }
        if !self.uvs.is_empty() && self.uvs.len() != nv {
            return Err(format!("{} uvs for {} vertices", self.uvs.len(), nv));
        }
        if !self.face_indices.is_empty() && self.face_indices.len() != self.face_sizes.len() {
            return Err(format!(
                "{} face indices for {} faces",
                self.face_indices.len(),
                self.face_sizes.len()
            ));
        }
        let mut total = 0usize;
        for (i, &n) in self.face_sizes.iter().enumerate() {
            if n < 3 {
                return Err(format!("face {i} has {n} vertices"));
            }
            total += n as usize;
        }
        if total != self.indices.len() {
            return Err(format!("faces need {total} vertex indices, {} given", self.indices.len()));
        }
        if let Some((k, &i)) = self.indices.iter().enumerate().find(|(_, &i)| i as usize >= nv) {
            return Err(format!("vertex index {i} (entry {k}) out of range: {nv} vertices"));
        }
        Ok(())
    }

    /// Applies an affine transform to positions and (by the inverse
    /// transpose, renormalised) to normals. A transform that swaps
    /// handedness also reverses each face's winding so that faces keep
    /// facing the way their normals do.
    pub fn transform(&mut self, m: &Mat4) {
        for p in &mut self.positions {
            *p = m.transform_point3(*p);
        }
        if !self.normals.is_empty() {
            let nm = m.inverse().transpose();
            for n in &mut self.normals {
                *n = nm.transform_vector3(*n).normalize_or_zero();
            }
        }
        if m.determinant() < 0.0 {
            let mut start = 0usize;
            for &n in &self.face_sizes {
                // Keep the first vertex, reverse the rest: fan triangulation
                // from the same first vertex stays consistent.
                self.indices[start + 1..start + n as usize].reverse();
                start += n as usize;
            }
        }
    }
}
