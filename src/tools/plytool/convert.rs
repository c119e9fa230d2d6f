//! `plytool convert` (ours; pbrt-v4's plytool has no such command): reads
//! a mesh file and writes it in another format, each format chosen by its
//! file's extension (see [`crate::mesh::io`] for the formats and what
//! survives each conversion).
//!
//! `plytool convert [--ascii|--binary] <in> <out>`: the flags choose the
//! PLY encoding (binary little-endian by default) and are refused for
//! other outputs. Success prints nothing and exits 0 (as `cp` does);
//! failure prints `Error: <message>` naming the file and exits 1; a
//! command-line mistake prints the message and the usage and exits 1.

use std::path::Path;

use super::Ctx;
use crate::mesh::io::{read_mesh_file, write_mesh_file, MeshFormat, WriteOptions};
use crate::util::error::print_error;

/// The usage line.
pub const USAGE: &str = "usage: plytool convert [--ascii|--binary] <input> <output>

Converts a mesh between PLY (.ply, .ply.gz), OBJ (.obj), glTF (.gltf, .glb)
and USD (.usda, .usd; .usdc is read only), each format chosen by its file's
extension.

options:
    --ascii            Write PLY output as ASCII text.
    --binary           Write PLY output as binary (the default).
";

/// What the command line asks for.
struct Request {
    input: String,
    output: String,
    ply: Option<bool>,
}

fn parse_args(args: &[String]) -> Result<Option<Request>, String> {
    let mut files = Vec::new();
    let mut ply = None;
    for a in args {
        match a.as_str() {
            "--ascii" | "-ascii" => ply = Some(true),
            "--binary" | "-binary" => ply = Some(false),
            "--help" | "-help" | "-h" => return Ok(None),
            s if s.starts_with('-') && s.len() > 1 => return Err(format!("unknown option \"{s}\"")),
            s => files.push(s.to_string()),
        }
    }
    match <[String; 2]>::try_from(files) {
        Ok([input, output]) => Ok(Some(Request { input, output, ply })),
        Err(files) => Err(format!("expected an input and an output file, got {} file names", files.len())),
    }
}

/// Runs `plytool convert` with its arguments; returns the exit code.
pub fn main(args: &[String], ctx: &mut Ctx) -> i32 {
    let req = match parse_args(args) {
        Ok(Some(r)) => r,
        Ok(None) => {
            let _ = write!(ctx.err, "{USAGE}");
            return 0;
        }
        Err(msg) => {
            let _ = write!(ctx.err, "plytool convert: {msg}\n\n{USAGE}");
            return 1;
        }
    };
    match run(&req) {
        Ok(()) => 0,
        Err(e) => {
            print_error(ctx.err, &format!("{e:#}"));
            1
        }
    }
}

fn run(req: &Request) -> anyhow::Result<()> {
    let out = Path::new(&req.output);
    let format = MeshFormat::from_path(out)?;
    if req.ply.is_some() && !matches!(format, MeshFormat::Ply { .. }) {
        anyhow::bail!("--ascii and --binary apply only to PLY output, not {}", req.output);
    }
    let set = read_mesh_file(Path::new(&req.input))?;
    write_mesh_file(out, &set, &WriteOptions { ply_ascii: req.ply == Some(true) })
}
