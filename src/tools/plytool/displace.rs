//! `plytool displace` (pbrt-v4 `cmd/plytool.cpp` `displace`, spec §1.3):
//! reads a PLY mesh, splits quads into triangles, bisects edges until every
//! edge is shorter than `--edge-length`, moves each vertex along its normal
//! by `scale` × the average of the image's channels, bilinearly sampled
//! with repeat wrapping at (uvscale·u, 1 − uvscale·v), recomputes the
//! normals and writes a triangle PLY with positions, normals and uvs
//! (binary, this machine's byte order, as pbrt-v4's rply writes).
//!
//! The refinement and displacement are `mesh::displace::displace`, which
//! follows pbrt-v4's `TriQuadMesh::Displace`. Options (pbrt-v4's):
//! `--scale` 1, `--uvscale` 1, `--edge-length` 1, `--image` (required),
//! `--outfile` (required). An argument no option claims is the input file,
//! or, once there is one, an error (pbrt-v4 does the same, so `--bogus`
//! alone is taken as a file name). Deviation: an edge length that is not
//! a positive finite number is an error (pbrt-v4 recurses without end).

use std::path::Path;

use super::{read_tri_quad, Ctx, Failure};
use crate::image::{Image, WrapMode};
use crate::mesh::displace::{displace, TriMesh};
use crate::mesh::ply::{write_tri_quad_ply, PlyFormat, TriQuadMesh};
use crate::util::args::{Arg, Args};

/// What `plytool help displace` prints (pbrt-v4's text).
pub const USAGE: &str = r#"usage: plytool displace [options] <filename>

options:
  --scale <s>       Scale to apply to displacement value in image.
                    (Default: 1)
  --uvscale <s>     Scale to apply to uv texture coordinates in image.
                    (Default: 1)
  --edge-length <s> Maximum length of an edge in the undisplaced mesh.
                    (Default: 1)
  --image <name>    Filename for image used to define displacements.
  --outfile <name>  Filename name for emitted PLY file.
"#;

/// What the command line asks for.
#[derive(Clone, Debug, PartialEq)]
pub struct Options {
    pub scale: f32,
    pub uv_scale: f32,
    pub edge_length: f32,
    pub image: String,
    pub outfile: String,
    pub filename: String,
}

/// pbrt-v4's argument loop and checks, in its order.
pub fn parse(args: &[String]) -> Result<Options, Failure> {
    let (mut scale, mut uv_scale, mut edge_length) = (1.0f32, 1.0f32, 1.0f32);
    let (mut filename, mut image, mut outfile) = (String::new(), String::new(), String::new());
    let mut a = Args::new(args.iter().cloned());
    while let Some(arg) = a.next() {
        let raw = match arg {
            Arg::Option(raw) => {
                if a.set("scale", &mut scale)?
                    || a.set("uvscale", &mut uv_scale)?
                    || a.set("image", &mut image)?
                    || a.set("outfile", &mut outfile)?
                    || a.set("edge-length", &mut edge_length)?
                {
                    continue;
                }
                raw
            }
            Arg::Positional(raw) => raw,
        };
        if filename.is_empty() {
            filename = raw;
        } else {
            return Err(Failure::Usage(format!("unexpected argument \"{raw}\"")));
        }
    }
    if filename.is_empty() {
        return Err(Failure::Usage("must specify source PLY filename.".into()));
    }
    if outfile.is_empty() {
        return Err(Failure::Usage("must specify output PLY filename.".into()));
    }
    if image.is_empty() {
        return Err(Failure::Usage("must specify image displacement map.".into()));
    }
    Ok(Options { scale, uv_scale, edge_length, image, outfile, filename })
}

/// Runs `plytool displace`.
pub fn run(args: &[String], ctx: &mut Ctx) -> Result<i32, Failure> {
    let opts = parse(args)?;
    let mesh = read_tri_quad(ctx, &opts.filename)?;
    let image = crate::image::read(Path::new(&opts.image)).map_err(|e| Failure::Fatal(e.to_string()))?.image;
    let out = displace_mesh(mesh, &image, &opts).map_err(|m| Failure::Fatal(format!("{}: {m}", opts.filename)))?;
    write_tri_quad_ply(Path::new(&opts.outfile), &out, PlyFormat::native())
        .map_err(|e| Failure::Fatal(format!("{}: {e}", opts.outfile)))?;
    Ok(0)
}

/// The average of the image's channels at `uv` (pbrt-v4
/// `Image::Bilerp(...).Average()`).
pub fn average_at(image: &Image, uv: [f32; 2]) -> f32 {
    let nc = image.n_channels();
    if nc == 0 {
        return 0.0;
    }
    let sum: f32 = (0..nc).map(|c| image.bilerp_channel(uv, c, WrapMode::Repeat.into())).sum();
    sum / nc as f32
}

/// pbrt-v4's `TriQuadMesh::Displace` with plytool's displacement function:
/// the output mesh (triangles only, no face indices, as plytool writes).
pub fn displace_mesh(mut mesh: TriQuadMesh, image: &Image, opts: &Options) -> Result<TriQuadMesh, String> {
    mesh.convert_to_only_triangles();
    let tri = TriMesh {
        positions: mesh.p,
        normals: mesh.n,
        uvs: mesh.uv,
        triangles: mesh.tri_indices.chunks_exact(3).map(|t| [t[0] as u32, t[1] as u32, t[2] as u32]).collect(),
        face_indices: Vec::new(),
    };
    let (scale, uv_scale) = (opts.scale, opts.uv_scale);
    let out = displace(&tri, opts.edge_length, |a, b| a.distance(b), |_, _, uv| {
        scale * average_at(image, [uv_scale * uv[0], 1.0 - uv_scale * uv[1]])
    })
    .map_err(|e| e.to_string())?;
    if out.positions.len() > i32::MAX as usize {
        return Err(format!("{} vertices do not fit PLY int indices", out.positions.len()));
    }
    Ok(TriQuadMesh {
        p: out.positions,
        n: out.normals,
        uv: out.uvs,
        tri_indices: out.triangles.iter().flatten().map(|&i| i as i32).collect(),
        ..Default::default()
    })
}
