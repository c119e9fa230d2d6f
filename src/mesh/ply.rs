//! PLY meshes as a library: reading (ASCII, binary little and big endian,
//! gzip-compressed) into the general [`Mesh`] or into pbrt-v4's
//! [`TriQuadMesh`], and writing both.
//!
//! * [`read_ply`] / [`read_ply_bytes`] → [`PlyData`]: every polygon, for
//!   conversion (`ply_read.rs`);
//! * [`read_tri_quad_ply`] → [`TriQuadPly`]: triangles and quads as pbrt-v4's
//!   `TriQuadMesh::ReadPly` keeps them (`ply_triquad.rs`);
//! * [`write_ply`] ([`PlyMesh`], the `--toply` layout), [`write_mesh_ply`],
//!   [`write_tri_quad_ply`] (`ply_write.rs`);
//! * the header model ([`PlyHeader`], `ply_header.rs`).
//!
//! Every reader error names the file and what is wrong with it; no input
//! makes a reader panic (`tests/ply.rs` truncates and bit-flips files).

#[path = "ply_header.rs"]
mod header;
#[path = "ply_read.rs"]
mod read;
#[path = "ply_triquad.rs"]
mod triquad;
#[path = "ply_write.rs"]
mod write;

pub use header::{parse_header, ElementDef, PlyHeader, PropertyDef, PropertyKind, ScalarType};
pub use read::{read_ply, read_ply_bytes, read_ply_from, PlyData};
pub use triquad::{read_tri_quad_ply, TriQuadMesh, TriQuadPly};
pub use write::{
    write_mesh_ply, write_mesh_ply_to, write_ply, write_ply_to, write_tri_quad_ply, write_tri_quad_ply_to, PlyMesh,
};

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

    /// The word of the header's `format` line.
    pub fn header_word(self) -> &'static str {
        match self {
            PlyFormat::BinaryLittleEndian => "binary_little_endian",
            PlyFormat::BinaryBigEndian => "binary_big_endian",
            PlyFormat::Ascii => "ascii",
        }
    }
}

/// Why a PLY file could not be read. `Display` is `<file>: <problem>`.
#[derive(Debug, thiserror::Error)]
pub enum PlyError {
    #[error("{file}: {message}")]
    Format { file: String, message: String },
    #[error("{file}: {source}")]
    Io {
        file: String,
        #[source]
        source: std::io::Error,
    },
}

impl PlyError {
    pub(crate) fn format(file: &str, message: impl Into<String>) -> PlyError {
        PlyError::Format { file: file.to_string(), message: message.into() }
    }

    pub(crate) fn io(file: &str, source: std::io::Error) -> PlyError {
        PlyError::Io { file: file.to_string(), source }
    }
}
