//! Mesh files by extension: one entry point to read any supported format
//! into a [`MeshSet`] and one to write a [`MeshSet`] in any of them.
//!
//! | extension | read | write |
//! | --- | --- | --- |
//! | `.ply`, `.ply.gz` | [`super::ply`] (gzip told by its magic bytes) | [`super::ply`] (ASCII or binary little-endian) |
//! | `.obj` | [`super::obj`] | [`super::obj`] |
//! | `.gltf`, `.glb` | [`super::gltf`] | [`super::gltf`] |
//! | `.usda` | [`super::usd`] | [`super::usd`] |
//! | `.usdc` | [`super::usd`] (through `openusd`) | refused |
//! | `.usd` | text or binary, told by the first bytes | as `.usda` text |
//!
//! Extensions are matched without regard to case.
//!
//! What converts and what does not:
//! * positions, per-vertex normals and uvs, polygon faces go everywhere;
//!   glTF stores triangles only: polygons are fan-triangulated by
//!   [`Mesh::triangulate`]; PLY, OBJ and USD keep polygons;
//! * PLY holds one mesh: a set of several is merged into one (normals or
//!   uvs kept only when every mesh has them); `face_indices` survive only
//!   PLY to PLY;
//! * the up axis and units: kept by USD; glTF write turns Z-up sets to
//!   Y-up and scales to metres (see [`super::gltf`]); OBJ and PLY have no
//!   such notion, so coordinates pass through as they are and the notion is
//!   lost;
//! * names: OBJ objects, glTF meshes and USD prims carry the mesh name.

use std::io::Write;
use std::path::Path;

use anyhow::{anyhow, bail, Context, Result};

use super::{Mesh, MeshSet};

/// A mesh file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshFormat {
    /// PLY; `gz` for `.ply.gz`.
    Ply { gz: bool },
    Obj,
    Gltf,
    Glb,
    Usda,
    Usdc,
    /// `.usd`: text or binary.
    Usd,
}

impl MeshFormat {
    /// The format named by the extension of `path`.
    pub fn from_path(path: &Path) -> Result<MeshFormat> {
        let name = path.file_name().map(|n| n.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
        let ext = |e: &str| name.ends_with(e);
        Ok(if ext(".ply.gz") {
            MeshFormat::Ply { gz: true }
        } else if ext(".ply") {
            MeshFormat::Ply { gz: false }
        } else if ext(".obj") {
            MeshFormat::Obj
        } else if ext(".gltf") {
            MeshFormat::Gltf
        } else if ext(".glb") {
            MeshFormat::Glb
        } else if ext(".usda") {
            MeshFormat::Usda
        } else if ext(".usdc") {
            MeshFormat::Usdc
        } else if ext(".usd") {
            MeshFormat::Usd
        } else {
            bail!(
                "{}: unknown mesh format (expected .ply, .ply.gz, .obj, .gltf, .glb, .usda, .usdc or .usd)",
                path.display()
            )
        })
    }
}

/// Choices for writing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct WriteOptions {
    /// PLY output in ASCII rather than binary (little-endian).
    pub ply_ascii: bool,
}

/// Reads a mesh file, the format from its extension. Every mesh read is
/// checked with [`Mesh::validate`].
pub fn read_mesh_file(path: &Path) -> Result<MeshSet> {
    let set = match MeshFormat::from_path(path)? {
        MeshFormat::Ply { .. } => plyfile::read(path)?,
        MeshFormat::Obj => super::obj::read_obj(path)?,
        MeshFormat::Gltf | MeshFormat::Glb => super::gltf::read_gltf(path)?,
        MeshFormat::Usda => super::usd::read_usda(path)?,
        MeshFormat::Usdc => super::usd::read_usdc(path)?,
        MeshFormat::Usd => {
            let mut head = [0u8; 8];
            let n = std::fs::File::open(path)
                .and_then(|mut f| std::io::Read::read(&mut f, &mut head))
                .with_context(|| format!("{}: cannot read", path.display()))?;
            if head[..n].starts_with(b"PXR-USDC") {
                super::usd::read_usdc(path)?
            } else {
                super::usd::read_usda(path)?
            }
        }
    };
    for m in &set.meshes {
        m.validate().map_err(|e| anyhow!("{}: mesh '{}': {e}", path.display(), m.name))?;
    }
    Ok(set)
}

/// Writes `set` in the format of the extension of `path`.
pub fn write_mesh_file(path: &Path, set: &MeshSet, opts: &WriteOptions) -> Result<()> {
    let format = MeshFormat::from_path(path)?;
    for m in &set.meshes {
        m.validate().map_err(|e| anyhow!("{}: mesh '{}' is not valid: {e}", path.display(), m.name))?;
    }
    match format {
        MeshFormat::Ply { gz } => plyfile::write(path, &merge_meshes(set), opts.ply_ascii, gz),
        MeshFormat::Obj => super::obj::write_obj(path, set),
        MeshFormat::Gltf => super::gltf::write_gltf(path, set, false),
        MeshFormat::Glb => super::gltf::write_gltf(path, set, true),
        MeshFormat::Usda | MeshFormat::Usd => super::usd::write_usda(path, set),
        MeshFormat::Usdc => bail!(
            "{}: writing binary USD is not supported; write .usda (text) instead",
            path.display()
        ),
    }
}

/// All meshes of `set` as one: positions concatenated, indices offset;
/// normals and uvs kept only when every mesh has them, `face_indices` only
/// when every mesh has them. The name is the first mesh's.
pub fn merge_meshes(set: &MeshSet) -> Mesh {
    if set.meshes.len() == 1 {
        return set.meshes[0].clone();
    }
    let all = |f: fn(&Mesh) -> bool| !set.meshes.is_empty() && set.meshes.iter().all(f);
    let (normals, uvs, fi) = (all(|m| !m.normals.is_empty()), all(|m| !m.uvs.is_empty()), all(|m| !m.face_indices.is_empty()));
    let mut out = Mesh { name: set.meshes.first().map(|m| m.name.clone()).unwrap_or_default(), ..Mesh::default() };
    for m in &set.meshes {
        let base = out.positions.len() as u32;
        out.positions.extend_from_slice(&m.positions);
        if normals {
            out.normals.extend_from_slice(&m.normals);
        }
        if uvs {
            out.uvs.extend_from_slice(&m.uvs);
        }
        if fi {
            out.face_indices.extend_from_slice(&m.face_indices);
        }
        out.face_sizes.extend_from_slice(&m.face_sizes);
        out.indices.extend(m.indices.iter().map(|&i| i + base));
    }
    out
}

/// PLY through [`super::ply`]: its reader detects gzip by the magic
/// bytes; its writer writes polygons of any size.
mod plyfile {
    use super::*;
    use crate::mesh::ply::{read_ply, write_mesh_ply, write_mesh_ply_to, PlyFormat};

    pub(super) fn read(path: &Path) -> Result<MeshSet> {
        let data = read_ply(path)?;
        Ok(MeshSet { meshes: vec![data.mesh], ..MeshSet::default() })
    }

    pub(super) fn write(path: &Path, mesh: &Mesh, ascii: bool, gz: bool) -> Result<()> {
        let format = if ascii { PlyFormat::Ascii } else { PlyFormat::BinaryLittleEndian };
        let name = path.display();
        if !gz {
            return write_mesh_ply(path, mesh, format).with_context(|| format!("{name}: cannot write"));
        }
        let file = std::fs::File::create(path).with_context(|| format!("{name}: cannot create"))?;
        let mut enc = flate2::write::GzEncoder::new(std::io::BufWriter::new(file), flate2::Compression::default());
        write_mesh_ply_to(&mut enc, mesh, format)
            .and_then(|_| enc.finish())
            .and_then(|mut w| w.flush())
            .with_context(|| format!("{name}: cannot write"))
    }
}
