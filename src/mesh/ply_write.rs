//! PLY writing: the triangle/quad layout pbrt-v4 writes (`--toply`,
//! `plytool split` and `displace`), and general polygon meshes.
//!
//! The layout is the one pbrt-v4 writes (`util/mesh.cpp`, `WritePLY`, through
//! rply): a `vertex` element with `float` `x y z`, then `nx ny nz` when
//! normals are given, then `u v` when texture coordinates are given; a `face`
//! element with `property list uint8 int vertex_indices` (triangles first,
//! then quads) and, when given, `property int face_indices`. The header
//! words are rply's (`ply_write_header`): `format <mode> 1.0`, type names
//! `float`, `uint8`, `int`. A general [`Mesh`] with a face of more than 255
//! vertices gets `list uint int` instead, the one layout change it needs.
//!
//! Differences from pbrt-v4, both deliberate: pbrt writes quads'
//! `face_indices` starting again from entry 0 (it indexes them by the quad
//! number); here entry `nTriangles + i` belongs to quad `i`, so one
//! `face_indices` value per face in file order. ASCII output uses the
//! shortest round-trip float text instead of rply's `%g`, so it is lossless.

use std::io::{self, Write};
use std::path::Path;

use super::{PlyFormat, TriQuadMesh};
use crate::mesh::Mesh;
use crate::util::float_fmt::push_float;

/// A triangle/quad mesh to write, borrowed as flat arrays (pbrt-v4's
/// `TriQuadMesh` content): `p` holds x,y,z per vertex; `n` is empty or
/// holds one normal per vertex; `uv` is empty or holds u,v per vertex;
/// `tri_indices` has 3 and `quad_indices` 4 entries per face, written as
/// given (file order); `face_indices` is empty or holds one value per face
/// (triangles, then quads).
#[derive(Clone, Copy, Debug, Default)]
pub struct PlyMesh<'a> {
    pub p: &'a [f32],
    pub n: &'a [f32],
    pub uv: &'a [f32],
    pub tri_indices: &'a [i32],
    pub quad_indices: &'a [i32],
    pub face_indices: &'a [i32],
}

impl PlyMesh<'_> {
    /// Vertices (`p.len() / 3`).
    pub fn vertex_count(&self) -> usize {
        self.p.len() / 3
    }

    /// Triangles and quads.
    pub fn face_count(&self) -> usize {
        self.tri_indices.len() / 3 + self.quad_indices.len() / 4
    }

    /// Checks that the arrays fit together; the message says which does not.
    pub fn validate(&self) -> Result<(), String> {
        let nv = self.vertex_count();
        if self.p.len() % 3 != 0 {
            return Err(format!("{} position values is not a multiple of 3", self.p.len()));
        }
        if !self.n.is_empty() && self.n.len() != 3 * nv {
            return Err(format!("{} normal values for {} vertices", self.n.len(), nv));
        }
        if !self.uv.is_empty() && self.uv.len() != 2 * nv {
            return Err(format!("{} uv values for {} vertices", self.uv.len(), nv));
        }
        if self.tri_indices.len() % 3 != 0 {
            return Err(format!("{} triangle indices is not a multiple of 3", self.tri_indices.len()));
        }
        if self.quad_indices.len() % 4 != 0 {
            return Err(format!("{} quad indices is not a multiple of 4", self.quad_indices.len()));
        }
        if !self.face_indices.is_empty() && self.face_indices.len() != self.face_count() {
            return Err(format!("{} face indices for {} faces", self.face_indices.len(), self.face_count()));
        }
        if let Some(&bad) = self.tri_indices.iter().chain(self.quad_indices).find(|&&i| i < 0 || i as usize >= nv) {
            return Err(format!("vertex index {} out of range for {} vertices", bad, nv));
        }
        Ok(())
    }

    /// The PLY header, exactly as rply writes it for this mesh.
    pub fn header(&self, format: PlyFormat) -> String {
        header_for(self, format)
    }
}

/// The `has_*` methods of a [`PlySource`] whose optional normals, uvs and
/// face indices are the fields named (empty when absent).
macro_rules! optional_arrays {
    ($n:ident, $uv:ident, $fi:ident) => {
        fn has_normals(&self) -> bool {
            !self.$n.is_empty()
        }
        fn has_uvs(&self) -> bool {
            !self.$uv.is_empty()
        }
        fn has_face_indices(&self) -> bool {
            !self.$fi.is_empty()
        }
    };
}

/// What the writer needs of a mesh: per-vertex values and the faces in
/// file order.
trait PlySource {
    fn vertex_count(&self) -> usize;
    fn has_normals(&self) -> bool;
    fn has_uvs(&self) -> bool;
    fn has_face_indices(&self) -> bool;
    fn face_count(&self) -> usize;
    fn max_face_size(&self) -> usize;
    fn position(&self, i: usize) -> [f32; 3];
    fn normal(&self, i: usize) -> [f32; 3];
    fn uv(&self, i: usize) -> [f32; 2];
    /// Calls `f(vertex indices, face index)` for every face in file order
    /// (the face index is 0 when there are none).
    fn for_each_face<F: FnMut(&[u32], i32) -> io::Result<()>>(&self, f: F) -> io::Result<()>;
    fn validate(&self) -> Result<(), String>;
}

impl PlySource for PlyMesh<'_> {
    fn vertex_count(&self) -> usize {
        PlyMesh::vertex_count(self)
    }
    optional_arrays!(n, uv, face_indices);
    fn face_count(&self) -> usize {
        PlyMesh::face_count(self)
    }
    fn max_face_size(&self) -> usize {
        4
    }
    fn position(&self, i: usize) -> [f32; 3] {
        [self.p[3 * i], self.p[3 * i + 1], self.p[3 * i + 2]]
    }
    fn normal(&self, i: usize) -> [f32; 3] {
        [self.n[3 * i], self.n[3 * i + 1], self.n[3 * i + 2]]
    }
    fn uv(&self, i: usize) -> [f32; 2] {
        [self.uv[2 * i], self.uv[2 * i + 1]]
    }
    fn for_each_face<F: FnMut(&[u32], i32) -> io::Result<()>>(&self, mut f: F) -> io::Result<()> {
        let faces = self.tri_indices.chunks_exact(3).chain(self.quad_indices.chunks_exact(4));
        let mut v = [0u32; 4];
        for (k, face) in faces.enumerate() {
            for (d, &s) in v.iter_mut().zip(face) {
                *d = s as u32;
            }
            f(&v[..face.len()], self.face_indices.get(k).copied().unwrap_or(0))?;
        }
        Ok(())
    }
    fn validate(&self) -> Result<(), String> {
        PlyMesh::validate(self)
    }
}

impl PlySource for Mesh {
    fn vertex_count(&self) -> usize {
        self.positions.len()
    }
    optional_arrays!(normals, uvs, face_indices);
    fn face_count(&self) -> usize {
        self.face_sizes.len()
    }
    fn max_face_size(&self) -> usize {
        self.face_sizes.iter().copied().max().unwrap_or(3) as usize
    }
    fn position(&self, i: usize) -> [f32; 3] {
        self.positions[i].to_array()
    }
    fn normal(&self, i: usize) -> [f32; 3] {
        self.normals[i].to_array()
    }
    fn uv(&self, i: usize) -> [f32; 2] {
        self.uvs[i]
    }
    fn for_each_face<F: FnMut(&[u32], i32) -> io::Result<()>>(&self, mut f: F) -> io::Result<()> {
        let mut start = 0usize;
        for (k, &n) in self.face_sizes.iter().enumerate() {
            let end = start + n as usize;
            f(&self.indices[start..end], self.face_indices.get(k).copied().unwrap_or(0))?;
            start = end;
        }
        Ok(())
    }
    fn validate(&self) -> Result<(), String> {
        Mesh::validate(self)?;
        if self.positions.len() > i32::MAX as usize {
            return Err(format!("{} vertices do not fit PLY int indices", self.positions.len()));
        }
        Ok(())
    }
}

impl PlySource for TriQuadMesh {
    fn vertex_count(&self) -> usize {
        self.p.len()
    }
    optional_arrays!(n, uv, face_indices);
    fn face_count(&self) -> usize {
        TriQuadMesh::face_count(self)
    }
    fn max_face_size(&self) -> usize {
        4
    }
    fn position(&self, i: usize) -> [f32; 3] {
        self.p[i].to_array()
    }
    fn normal(&self, i: usize) -> [f32; 3] {
        self.n[i].to_array()
    }
    fn uv(&self, i: usize) -> [f32; 2] {
        self.uv[i]
    }
    fn for_each_face<F: FnMut(&[u32], i32) -> io::Result<()>>(&self, mut f: F) -> io::Result<()> {
        let fi = |k: usize| self.face_indices.get(k).copied().unwrap_or(0);
        let nt = self.tri_indices.len() / 3;
        for (k, t) in self.tri_indices.chunks_exact(3).enumerate() {
            f(&[t[0] as u32, t[1] as u32, t[2] as u32], fi(k))?;
        }
        // Quads are held in bilinear-patch order (0, 1, 3, 2 of the file);
        // swapping the last two restores the file's order.
        for (k, q) in self.quad_indices.chunks_exact(4).enumerate() {
            f(&[q[0] as u32, q[1] as u32, q[3] as u32, q[2] as u32], fi(nt + k))?;
        }
        Ok(())
    }
    fn validate(&self) -> Result<(), String> {
        TriQuadMesh::validate(self)
    }
}

/// The header for `mesh` (rply's words, see the module doc).
fn header_for(mesh: &impl PlySource, format: PlyFormat) -> String {
    let mut h = String::new();
    h.push_str("ply\n");
    h.push_str(&format!("format {} 1.0\n", format.header_word()));
    h.push_str(&format!("element vertex {}\n", mesh.vertex_count()));
    h.push_str("property float x\nproperty float y\nproperty float z\n");
    if mesh.has_normals() {
        h.push_str("property float nx\nproperty float ny\nproperty float nz\n");
    }
    if mesh.has_uvs() {
        h.push_str("property float u\nproperty float v\n");
    }
    h.push_str(&format!("element face {}\n", mesh.face_count()));
    let count_type = if mesh.max_face_size() > 255 { "uint" } else { "uint8" };
    h.push_str(&format!("property list {count_type} int vertex_indices\n"));
    if mesh.has_face_indices() {
        h.push_str("property int face_indices\n");
    }
    h.push_str("end_header\n");
    h
}

/// Writes any [`PlySource`] as PLY to `w`.
fn write_source(w: &mut dyn Write, mesh: &impl PlySource, format: PlyFormat) -> io::Result<()> {
    mesh.validate().map_err(|e| io::Error::new(io::ErrorKind::InvalidInput, e))?;
    w.write_all(header_for(mesh, format).as_bytes())?;
    let (has_n, has_uv, has_fi) = (mesh.has_normals(), mesh.has_uvs(), mesh.has_face_indices());
    let wide_count = mesh.max_face_size() > 255;
    // Staged through a buffer so a large mesh costs few write calls.
    const FLUSH: usize = 1 << 16;
    let mut buf: Vec<u8> = Vec::with_capacity(FLUSH + 4096);
    match format {
        PlyFormat::Ascii => {
            let mut line = String::new();
            for i in 0..mesh.vertex_count() {
                line.clear();
                let mut vals = [0f32; 8];
                let mut k = 0;
                let mut put = |v: &[f32]| {
                    vals[k..k + v.len()].copy_from_slice(v);
                    k += v.len();
                };
                put(&mesh.position(i));
                if has_n {
                    put(&mesh.normal(i));
                }
                if has_uv {
                    put(&mesh.uv(i));
                }
                for (j, v) in vals[..k].iter().enumerate() {
                    if j > 0 {
                        line.push(' ');
                    }
                    push_float(&mut line, *v);
                }
                line.push('\n');
                w.write_all(line.as_bytes())?;
            }
            mesh.for_each_face(|verts, fi| {
                line.clear();
                line.push_str(&verts.len().to_string());
                for v in verts {
                    line.push(' ');
                    line.push_str(&v.to_string());
                }
                if has_fi {
                    line.push(' ');
                    line.push_str(&fi.to_string());
                }
                line.push('\n');
                w.write_all(line.as_bytes())
            })?;
        }
        PlyFormat::BinaryLittleEndian | PlyFormat::BinaryBigEndian => {
            let le = format == PlyFormat::BinaryLittleEndian;
            let f32_bytes = |x: f32| if le { x.to_le_bytes() } else { x.to_be_bytes() };
            let u32_bytes = |x: u32| if le { x.to_le_bytes() } else { x.to_be_bytes() };
            for i in 0..mesh.vertex_count() {
                for v in mesh.position(i) {
                    buf.extend_from_slice(&f32_bytes(v));
                }
                if has_n {
                    for v in mesh.normal(i) {
                        buf.extend_from_slice(&f32_bytes(v));
                    }
                }
                if has_uv {
                    for v in mesh.uv(i) {
                        buf.extend_from_slice(&f32_bytes(v));
                    }
                }
                if buf.len() >= FLUSH {
                    w.write_all(&buf)?;
                    buf.clear();
                }
            }
            mesh.for_each_face(|verts, fi| {
                if wide_count {
                    buf.extend_from_slice(&u32_bytes(verts.len() as u32));
                } else {
                    buf.push(verts.len() as u8);
                }
                for &v in verts {
                    buf.extend_from_slice(&u32_bytes(v));
                }
                if has_fi {
                    buf.extend_from_slice(&u32_bytes(fi as u32));
                }
                if buf.len() >= FLUSH {
                    w.write_all(&buf)?;
                    buf.clear();
                }
                Ok(())
            })?;
            w.write_all(&buf)?;
        }
    }
    Ok(())
}

/// Writes `mesh` as a PLY file to `w`.
pub fn write_ply_to(w: &mut dyn Write, mesh: &PlyMesh<'_>, format: PlyFormat) -> io::Result<()> {
    write_source(w, mesh, format)
}

/// Writes `mesh` to the file `path`, atomically (a failed write never
/// leaves a truncated file behind).
pub fn write_ply(path: &Path, mesh: &PlyMesh<'_>, format: PlyFormat) -> io::Result<()> {
    write_file(path, mesh, format)
}

/// Writes a general polygon mesh (positions, normals, uvs, faces of any
/// size, face indices) as PLY to `w`.
pub fn write_mesh_ply_to(w: &mut dyn Write, mesh: &Mesh, format: PlyFormat) -> io::Result<()> {
    write_source(w, mesh, format)
}

/// [`write_mesh_ply_to`] into the file `path`, atomically.
pub fn write_mesh_ply(path: &Path, mesh: &Mesh, format: PlyFormat) -> io::Result<()> {
    write_file(path, mesh, format)
}

/// Writes a [`TriQuadMesh`] (quads back in file order) to `w`.
pub fn write_tri_quad_ply_to(w: &mut dyn Write, mesh: &TriQuadMesh, format: PlyFormat) -> io::Result<()> {
    write_source(w, mesh, format)
}

/// [`write_tri_quad_ply_to`] into the file `path`, atomically.
pub fn write_tri_quad_ply(path: &Path, mesh: &TriQuadMesh, format: PlyFormat) -> io::Result<()> {
    write_file(path, mesh, format)
}

fn write_file(path: &Path, mesh: &impl PlySource, format: PlyFormat) -> io::Result<()> {
    mesh.validate().map_err(|e| io::Error::new(io::ErrorKind::InvalidInput, e))?;
    crate::util::file::write_atomically(path, |w| write_source(w, mesh, format))
}

#[cfg(test)]
mod tests {
    use super::*;

    type Arrays = (Vec<f32>, Vec<f32>, Vec<f32>, Vec<i32>, Vec<i32>, Vec<i32>);

    fn quad_and_tri() -> Arrays {
        let p = vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, -0.5];
        let n = vec![0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0];
        let uv = vec![0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0, 1.0];
        (p, n, uv, vec![0, 1, 2], vec![0, 1, 2, 3], vec![7, 9])
    }

    #[test]
    fn binary_layout_by_hand() {
        let (p, n, uv, tri, quad, fi) = quad_and_tri();
        let mesh = PlyMesh { p: &p, n: &n, uv: &uv, tri_indices: &tri, quad_indices: &quad, face_indices: &fi };
        let mut out = Vec::new();
        write_ply_to(&mut out, &mesh, PlyFormat::BinaryLittleEndian).unwrap();
        let header = "ply\nformat binary_little_endian 1.0\nelement vertex 4\n\
            property float x\nproperty float y\nproperty float z\n\
            property float nx\nproperty float ny\nproperty float nz\n\
            property float u\nproperty float v\nelement face 2\n\
            property list uint8 int vertex_indices\nproperty int face_indices\nend_header\n";
        assert!(out.starts_with(header.as_bytes()));
        let body = &out[header.len()..];
        // 4 vertices of 8 floats, a triangle (1 + 3*4 + 4), a quad (1 + 4*4 + 4).
        assert_eq!(body.len(), 4 * 8 * 4 + 17 + 21);
        let f = |off: usize| f32::from_le_bytes(body[off..off + 4].try_into().unwrap());
        assert_eq!(f(3 * 32 + 8), -0.5); // z of vertex 3
        assert_eq!(f(3 * 32 + 7 * 4), 1.0); // v of vertex 3
        let faces = &body[128..];
        assert_eq!(faces[0], 3);
        assert_eq!(i32::from_le_bytes(faces[13..17].try_into().unwrap()), 7);
        assert_eq!(faces[17], 4);
        assert_eq!(i32::from_le_bytes(faces[30..34].try_into().unwrap()), 3);
        assert_eq!(i32::from_le_bytes(faces[34..38].try_into().unwrap()), 9);
    }

    #[test]
    fn ascii_and_big_endian() {
        let (p, _, _, tri, _, _) = quad_and_tri();
        let mesh = PlyMesh { p: &p, tri_indices: &tri, ..Default::default() };
        let mut out = Vec::new();
        write_ply_to(&mut out, &mesh, PlyFormat::Ascii).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert!(text.contains("format ascii 1.0\n"));
        assert!(!text.contains("nx"));
        assert!(!text.contains("face_indices"));
        assert!(text.ends_with("end_header\n0 0 0\n1 0 0\n1 1 0\n0 1 -0.5\n3 0 1 2\n"), "{}", text);

        let mut out = Vec::new();
        write_ply_to(&mut out, &mesh, PlyFormat::BinaryBigEndian).unwrap();
        let h = mesh.header(PlyFormat::BinaryBigEndian);
        let body = &out[h.len()..];
        assert_eq!(f32::from_be_bytes(body[44..48].try_into().unwrap()), -0.5);
    }

    #[test]
    fn rejects_inconsistent_arrays() {
        let p = [0.0f32; 9];
        let bad_index = [0, 1, 3];
        let mesh = PlyMesh { p: &p, tri_indices: &bad_index, ..Default::default() };
        assert!(write_ply_to(&mut Vec::new(), &mesh, PlyFormat::Ascii).is_err());
        let n = [0.0f32; 6];
        let mesh = PlyMesh { p: &p, n: &n, tri_indices: &[0, 1, 2], ..Default::default() };
        assert!(mesh.validate().is_err());
        let mesh = PlyMesh { p: &p, tri_indices: &[0, 1, 2], face_indices: &[1, 2], ..Default::default() };
        assert!(mesh.validate().is_err());
    }

    #[test]
    fn wide_polygons_get_a_uint_count() {
        let n = 300;
        let mesh = Mesh {
            positions: (0..n).map(|i| glam::Vec3::new(i as f32, 0.0, 0.0)).collect(),
            face_sizes: vec![n as u32],
            indices: (0..n as u32).collect(),
            ..Default::default()
        };
        let mut out = Vec::new();
        write_mesh_ply_to(&mut out, &mesh, PlyFormat::BinaryLittleEndian).unwrap();
        let text = String::from_utf8_lossy(&out);
        assert!(text.contains("property list uint int vertex_indices\n"));
        // 300 vertices of 12 bytes, then a 4-byte count and 300 indices.
        let body = &out[out.len() - (n * 12 + 4 + 4 * n)..];
        assert_eq!(u32::from_le_bytes(body[n * 12..n * 12 + 4].try_into().unwrap()), n as u32);
    }
}
