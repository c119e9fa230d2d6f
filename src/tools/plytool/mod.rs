//! `plytool` (pbrt-v4 `cmd/plytool.cpp`, spec §1.3): one module per
//! subcommand (`cat`, `info`, `displace`, `split`, and our `convert`); this
//! file holds the general help, the dispatch and how failures print.
//!
//! As in pbrt-v4: the general help goes to standard output; a command-line
//! mistake prints `plytool: <message>`, a blank line (stderr) and the
//! general help (stdout), exit 1; `plytool help <cmd>` prints that
//! command's usage (stdout); no arguments prints the help, exit 0. A file
//! that cannot be read prints `Error: <file>: <problem>` and exits 1
//! (pbrt-v4 `ErrorExit`). Options follow pbrt-v4's syntax (`util::args`).
//!
//! One deviation: the command list also names `convert`, which pbrt-v4's
//! plytool does not have.


pub mod cat;
pub mod convert;
pub mod displace;
pub mod info;
pub mod split;

pub use super::{Ctx, Failure};

/// pbrt-v4's `help()` text (with our `convert` added to the list).
pub const HELP: &str = r#"plytool provides a number of operations on PLY meshes.

usage: plytool <command> [options]

where <command> is:

cat: Print a text representation of the mesh.

convert: Convert a mesh between PLY, OBJ, glTF and USD.

displace: Apply displacement mapping to a mesh.

info: Print general information about the mesh.

split: Split the mesh into multiple PLY files.

"plytool help <command>" provides detailed information about <command>.
"#;

/// A subcommand: its arguments and streams in, the exit code out.
pub type RunFn = fn(&[String], &mut Ctx) -> Result<i32, Failure>;

/// The subcommands pbrt-v4 has, with their `help <cmd>` text.
pub static COMMANDS: &[(&str, &str, RunFn)] = &[
    ("cat", cat::USAGE, cat::run),
    ("displace", displace::USAGE, displace::run),
    ("info", info::USAGE, info::run),
    ("split", split::USAGE, split::run),
];

fn find(name: &str) -> Option<&'static (&'static str, &'static str, RunFn)> {
    COMMANDS.iter().find(|c| c.0 == name)
}

/// pbrt-v4's `usage(msg)`: the message on stderr, the help on stdout, 1.
fn usage(ctx: &mut Ctx, msg: &str) -> i32 {
    let _ = write!(ctx.err, "plytool: {msg}\n\n");
    let _ = ctx.out.write_all(HELP.as_bytes());
    1
}

/// `plytool help [<cmd>...]`.
fn help(args: &[String], ctx: &mut Ctx) -> i32 {
    if args.is_empty() {
        let _ = ctx.out.write_all(HELP.as_bytes());
        return 0;
    }
    for cmd in args {
        if cmd == "convert" {
            convert::main(&["--help".to_string()], ctx);
        } else if let Some(c) = find(cmd) {
            let _ = ctx.out.write_all(c.1.as_bytes());
        } else {
            return usage(ctx, &format!("{cmd}: command unknown"));
        }
    }
    0
}

/// Runs `plytool` with `args` (program name excluded); returns the exit code.
pub fn main(args: &[String], ctx: &mut Ctx) -> i32 {
    let Some((cmd, rest)) = args.split_first() else {
        let _ = ctx.out.write_all(HELP.as_bytes());
        return 0;
    };
    match cmd.as_str() {
        "help" => return help(rest, ctx),
        "convert" => return convert::main(rest, ctx),
        _ => {}
    }
    let Some(c) = find(cmd) else {
        return usage(ctx, &format!("{cmd}: command unknown"));
    };
    match (c.2)(rest, ctx) {
        Ok(code) => code,
        Err(Failure::Usage(msg)) => usage(ctx, &msg),
        Err(Failure::Fatal(msg)) => {
            let _ = ctx.out.flush();
            crate::util::error::print_error(ctx.err, &msg);
            1
        }
    }
}

/// Prints the reader's warnings as pbrt-v4's `Warning` does.
fn print_warnings(ctx: &mut Ctx, warnings: &[String]) {
    for w in warnings {
        crate::util::error::print_warning(ctx.err, w);
    }
}

/// Reads `file` as pbrt-v4's `TriQuadMesh::ReadPLY` does, printing its
/// warnings.
fn read_tri_quad(ctx: &mut Ctx, file: &str) -> Result<crate::mesh::ply::TriQuadMesh, Failure> {
    let read = crate::mesh::ply::read_tri_quad_ply(std::path::Path::new(file))?;
    print_warnings(ctx, &read.warnings);
    Ok(read.mesh)
}

/// Writes `text` to standard output, a failure being fatal.
fn emit(ctx: &mut Ctx, text: &str) -> Result<(), Failure> {
    ctx.out.write_all(text.as_bytes()).map_err(|e| Failure::Fatal(format!("writing to standard output: {e}")))
}
