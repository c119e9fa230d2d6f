//! PLY writing (reading arrives with the geometry issue).
//!
//! The layout is the one pbrt-v4 writes (`util/mesh.cpp`, `WritePLY`, through
//! rply): a `vertex` element with `float` `x y z`, then `nx ny nz` when
//! normals are given, then `u v` when texture coordinates are given; a `face`
//! element with `property list uint8 int vertex_indices` (triangles first,
//! then quads) and, when given, `property int face_indices`. The header
//! words are rply's (`ply_write_header`): `format <mode> 1.0`, type names
//! `float`, `uint8`, `int`.
//!
//! Differences from pbrt-v4, both deliberate: pbrt writes quads'
//! `face_indices` starting again from entry 0 (it indexes them by the quad
//! number); here entry `nTriangles + i` belongs to quad `i`, so one
//! `face_indices` value per face in file order. ASCII output uses the
//! shortest round-trip float text instead of rply's `%g`, so it is lossless.

use std::io::{self, Write};
use std::path::Path;

use crate::util::float_fmt::format_float;

/// How the PLY body is stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PlyFormat {
    BinaryLittleEndian,
    BinaryBigEndian,
    Ascii,
}

impl PlyFormat {
    /// The storage mode of this machine, as rply's `PLY_DEFAULT` picks it
    /// (pbrt-v4 writes its meshes that way).
    pub fn native() -> PlyFormat {
        if cfg!(target_endian = "big") {
            PlyFormat::BinaryBigEndian
        } else {
            PlyFormat::BinaryLittleEndian
        }
    }

    fn header_word(self) -> &'static str {
        match self {
            PlyFormat::BinaryLittleEndian => "binary_little_endian",
            PlyFormat::BinaryBigEndian => "binary_big_endian",
            PlyFormat::Ascii => "ascii",
        }
    }
}

/// A triangle/quad mesh to write, borrowed as flat arrays (pbrt-v4's
/// `TriQuadMesh` content): `p` holds x,y,z per vertex; `n` is empty or
/// holds one normal per vertex; `uv` is empty or holds u,v per vertex;
/// `tri_indices` has 3 and `quad_indices` 4 entries per face; `face_indices`
/// is empty or holds one value per face (triangles, then quads).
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
    pub fn vertex_count(&self) -> usize {
        self.p.len() / 3
    }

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
        let mut h = String::new();
        h.push_str("ply\n");
        h.push_str(&format!("format {} 1.0\n", format.header_word()));
        h.push_str(&format!("element vertex {}\n", self.vertex_count()));
        h.push_str("property float x\nproperty float y\nproperty float z\n");
        if !self.n.is_empty() {
            h.push_str("property float nx\nproperty float ny\nproperty float nz\n");
        }
        if !self.uv.is_empty() {
            h.push_str("property float u\nproperty float v\n");
        }
        h.push_str(&format!("element face {}\n", self.face_count()));
        h.push_str("property list uint8 int vertex_indices\n");
        if !self.face_indices.is_empty() {
            h.push_str("property int face_indices\n");
        }
        h.push_str("end_header\n");
        h
    }
}

/// Writes `mesh` as a PLY file to `w`.
pub fn write_ply_to(w: &mut dyn Write, mesh: &PlyMesh<'_>, format: PlyFormat) -> io::Result<()> {
    mesh.validate().map_err(|e| io::Error::new(io::ErrorKind::InvalidInput, e))?;
    w.write_all(mesh.header(format).as_bytes())?;
    let nv = mesh.vertex_count();
    let has_n = !mesh.n.is_empty();
    let has_uv = !mesh.uv.is_empty();
    let has_fi = !mesh.face_indices.is_empty();

    // Faces in file order: triangles then quads, each with its face index.
    let faces = mesh.tri_indices.chunks_exact(3).chain(mesh.quad_indices.chunks_exact(4)).enumerate();

    match format {
        PlyFormat::Ascii => {
            let mut line = String::new();
            for i in 0..nv {
                line.clear();
                let mut vals: Vec<f32> = mesh.p[3 * i..3 * i + 3].to_vec();
                if has_n {
                    vals.extend_from_slice(&mesh.n[3 * i..3 * i + 3]);
                }
                if has_uv {
                    vals.extend_from_slice(&mesh.uv[2 * i..2 * i + 2]);
                }
                for (k, v) in vals.iter().enumerate() {
                    if k > 0 {
                        line.push(' ');
                    }
                    line.push_str(&format_float(*v));
                }
                line.push('\n');
                w.write_all(line.as_bytes())?;
            }
            for (f, verts) in faces {
                line.clear();
                line.push_str(&verts.len().to_string());
                for v in verts {
                    line.push(' ');
                    line.push_str(&v.to_string());
                }
                if has_fi {
                    line.push(' ');
                    line.push_str(&mesh.face_indices[f].to_string());
                }
                line.push('\n');
                w.write_all(line.as_bytes())?;
            }
        }
        PlyFormat::BinaryLittleEndian | PlyFormat::BinaryBigEndian => {
            let le = format == PlyFormat::BinaryLittleEndian;
            let f32_bytes = |x: f32| if le { x.to_le_bytes() } else { x.to_be_bytes() };
            let i32_bytes = |x: i32| if le { x.to_le_bytes() } else { x.to_be_bytes() };
            // Staged through a buffer so a large mesh costs few write calls.
            let mut buf: Vec<u8> = Vec::with_capacity(1 << 16);
            for i in 0..nv {
                for v in &mesh.p[3 * i..3 * i + 3] {
                    buf.extend_from_slice(&f32_bytes(*v));
                }
                if has_n {
                    for v in &mesh.n[3 * i..3 * i + 3] {
                        buf.extend_from_slice(&f32_bytes(*v));
                    }
                }
                if has_uv {
                    for v in &mesh.uv[2 * i..2 * i + 2] {
                        buf.extend_from_slice(&f32_bytes(*v));
                    }
                }
                if buf.len() >= (1 << 16) - 64 {
                    w.write_all(&buf)?;
                    buf.clear();
                }
            }
            for (f, verts) in faces {
                buf.push(verts.len() as u8);
                for v in verts {
                    buf.extend_from_slice(&i32_bytes(*v));
                }
                if has_fi {
                    buf.extend_from_slice(&i32_bytes(mesh.face_indices[f]));
                }
                if buf.len() >= (1 << 16) - 64 {
                    w.write_all(&buf)?;
                    buf.clear();
                }
            }
            w.write_all(&buf)?;
        }
    }
    Ok(())
}

/// Writes `mesh` to the file `path`, atomically (a failed write never
/// leaves a truncated file behind).
pub fn write_ply(path: &Path, mesh: &PlyMesh<'_>, format: PlyFormat) -> io::Result<()> {
    mesh.validate().map_err(|e| io::Error::new(io::ErrorKind::InvalidInput, e))?;
    crate::util::file::write_atomically(path, |w| write_ply_to(w, mesh, format))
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
}
