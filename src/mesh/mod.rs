//! Mesh readers and writers (PLY now; OBJ, glTF, USD with issue 6).

pub mod ply;
