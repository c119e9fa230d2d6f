//! `plytool split` (pbrt-v4 `cmd/plytool.cpp` `split`, spec §1.3): cuts a
//! triangle mesh into pieces of at most `--maxfaces` triangles (default
//! 1000000), written to `<outbase>-%03d.ply` (`outbase` defaults to the
//! input name without its last extension). The triangles are dealt out in
//! order, `nFaces / nMeshes` to each piece and the rest to the last; each
//! piece holds the vertices its triangles use, numbered in order of first
//! use, with their normals and uvs. Messages (stderr) are pbrt-v4's:
//!
//! ```text
//! <file>: mesh has N faces and will be split into M meshes.
//! <file>: mesh has N faces and so has not been split up.        (exit 0)
//! <file>: sorry, mesh has quad faces. plytool currently only supports triangle meshes.   (exit 1)
//! <file>: sorry, mesh has faceIndices, which are not currently supported by plytool.    (exit 1)
//! ```
//!
//! Deviation: `--maxfaces` below 1 is an error (pbrt-v4 divides by zero).

use std::collections::HashMap;
use std::path::Path;

use super::{read_tri_quad, Ctx, Failure};
use crate::mesh::ply::{write_tri_quad_ply, PlyFormat, TriQuadMesh};
use crate::util::args::{Arg, Args};

/// What `plytool help split` prints (pbrt-v4's text).
pub const USAGE: &str = r#"usage: plytool split [options] <filename>

options:
  --maxfaces <n>    Maximum number of faces in an output PLY file.
                    (Default: 1000000)
  --outbase <name>  Base name for emitted PLY files.  Consecutive numbers
                    and a ".ply" suffix will be appended to <name>.
                    (Default: based on <source.ply>.)
"#;

/// pbrt-v4's `RemoveExtension`: the name without its last `.ext`.
pub fn remove_extension(name: &str) -> String {
    match Path::new(name).extension() {
        Some(ext) if !ext.is_empty() => name[..name.len() - ext.len() - 1].to_string(),
        _ => name.to_string(),
    }
}

fn parse(args: &[String]) -> Result<(String, String, i32), Failure> {
    let (mut input, mut outbase, mut max_faces) = (String::new(), String::new(), 1_000_000i32);
    let mut a = Args::new(args.iter().cloned());
    while let Some(arg) = a.next() {
        let raw = match arg {
            Arg::Option(raw) => {
                if a.set("maxfaces", &mut max_faces)? || a.set("outbase", &mut outbase)? {
                    continue;
                }
                raw
            }
            Arg::Positional(raw) => raw,
        };
        if input.is_empty() {
            input = raw;
        } else {
            return Err(Failure::Usage(format!("unexpected argument \"{raw}\"")));
        }
    }
    if input.is_empty() {
        return Err(Failure::Usage("must specify source PLY filename.".into()));
    }
    if max_faces < 1 {
        return Err(Failure::Usage(format!("invalid value \"{max_faces}\" for --maxfaces argument")));
    }
    if outbase.is_empty() {
        outbase = remove_extension(&input);
    }
    Ok((input, outbase, max_faces))
}

/// Runs `plytool split`.
pub fn run(args: &[String], ctx: &mut Ctx) -> Result<i32, Failure> {
    let (input, outbase, max_faces) = parse(args)?;
    let mesh = read_tri_quad(ctx, &input)?;
    if !mesh.quad_indices.is_empty() {
        let _ = writeln!(
            ctx.err,
            "{input}: sorry, mesh has quad faces. plytool currently only supports triangle meshes."
        );
        return Ok(1);
    }
    if !mesh.face_indices.is_empty() {
        let _ = writeln!(ctx.err, "{input}: sorry, mesh has faceIndices, which are not currently supported by plytool.");
        return Ok(1);
    }
    let n_faces = mesh.triangle_count();
    if n_faces <= max_faces as usize {
        let _ = writeln!(ctx.err, "{input}: mesh has {n_faces} faces and so has not been split up.");
        return Ok(0);
    }
    let pieces = split_mesh(&mesh, max_faces as usize);
    let _ = writeln!(ctx.err, "{input}: mesh has {n_faces} faces and will be split into {} meshes.", pieces.len());
    for (i, piece) in pieces.iter().enumerate() {
        let name = format!("{outbase}-{i:03}.ply");
        write_tri_quad_ply(Path::new(&name), piece, PlyFormat::native())
            .map_err(|e| Failure::Fatal(format!("{name}: {e}")))?;
    }
    Ok(0)
}

/// The pieces pbrt-v4 cuts a triangle mesh into (see the module doc).
pub fn split_mesh(mesh: &TriQuadMesh, max_faces: usize) -> Vec<TriQuadMesh> {
    let n_faces = mesh.triangle_count();
    let max_faces = max_faces.max(1);
    let n_meshes = n_faces.div_ceil(max_faces).max(1);
    let per_mesh = n_faces / n_meshes;
    (0..n_meshes)
        .map(|i| {
            let first = i * per_mesh;
            let last = if i == n_meshes - 1 { n_faces } else { (i + 1) * per_mesh };
            piece(mesh, first, last)
        })
        .collect()
}

/// Triangles `first..last` with the vertices they use, renumbered in order
/// of first use.
fn piece(mesh: &TriQuadMesh, first: usize, last: usize) -> TriQuadMesh {
    let mut remap: HashMap<i32, i32> = HashMap::new();
    let mut out = TriQuadMesh::default();
    for &v in &mesh.tri_indices[3 * first..3 * last] {
        let next = remap.len() as i32;
        let new = *remap.entry(v).or_insert_with(|| {
            let k = v as usize;
            out.p.push(mesh.p[k]);
            if !mesh.n.is_empty() {
                out.n.push(mesh.n[k]);
            }
            if !mesh.uv.is_empty() {
                out.uv.push(mesh.uv[k]);
            }
            next
        });
        out.tri_indices.push(new);
    }
    out
}
