//! `plytool cat` (pbrt-v4 `cmd/plytool.cpp` `cat`): the mesh as text, in
//! pbrt-v4's order and words:
//!
//! ```text
//! Triangle: %d %d %d                 each triangle
//! Quad: %d %d %d %d                  each quad, in bilinear-patch order (file 0 1 3 2)
//! Vertex position %d: [ x, y, z ]    then normals and uvs likewise
//! Vertex normal %d: [ x, y, z ]
//! Vertex uv %d: [ u, v ]
//! ```
//!
//! Floats print as pbrt-v4 prints a `Float` (shortest round-trip text).
//! The one argument is the file name; pbrt-v4 parses no options here.

use std::io::{self, Write};

use super::{read_tri_quad, Ctx, Failure};
use crate::mesh::ply::TriQuadMesh;
use crate::util::float_fmt::push_float;

/// What `plytool help cat` prints (pbrt-v4's text).
pub const USAGE: &str = "usage: plytool cat <filename>\n";

/// Runs `plytool cat`.
pub fn run(args: &[String], ctx: &mut Ctx) -> Result<i32, Failure> {
    let mut filename: Option<&String> = None;
    for a in args {
        if filename.is_none() {
            filename = Some(a);
        } else {
            return Err(Failure::Usage(format!("{a}: unexpected argument")));
        }
    }
    let Some(filename) = filename else {
        return Err(Failure::Usage("must specify PLY filename.".to_string()));
    };
    let mesh = read_tri_quad(ctx, filename)?;
    write_cat(ctx.out, &mesh).map_err(|e| Failure::Fatal(format!("writing to standard output: {e}")))?;
    Ok(0)
}

/// `[ a, b, c ]` of floats, as pbrt-v4's `Tuple3::ToString`.
pub fn floats_string(v: &[f32]) -> String {
    let mut s = String::from("[ ");
    for (i, x) in v.iter().enumerate() {
        if i > 0 {
            s.push_str(", ");
        }
        push_float(&mut s, *x);
    }
    s.push_str(" ]");
    s
}

/// Writes everything `plytool cat` prints for `mesh`, line by line.
pub fn write_cat(w: &mut dyn Write, mesh: &TriQuadMesh) -> io::Result<()> {
    for t in mesh.tri_indices.chunks_exact(3) {
        writeln!(w, "Triangle: {} {} {}", t[0], t[1], t[2])?;
    }
    for q in mesh.quad_indices.chunks_exact(4) {
        writeln!(w, "Quad: {} {} {} {}", q[0], q[1], q[2], q[3])?;
    }
    for (i, p) in mesh.p.iter().enumerate() {
        writeln!(w, "Vertex position {i}: {}", floats_string(&p.to_array()))?;
    }
    for (i, n) in mesh.n.iter().enumerate() {
        writeln!(w, "Vertex normal {i}: {}", floats_string(&n.to_array()))?;
    }
    for (i, uv) in mesh.uv.iter().enumerate() {
        writeln!(w, "Vertex uv {i}: {}", floats_string(uv))?;
    }
    Ok(())
}
