//! `imgtool` (pbrt-v4 `cmd/imgtool.cpp`, spec §1.2): one module per
//! subcommand; this file holds the command table, the help texts' layout and
//! the dispatch. Every subcommand reads its arguments with pbrt-v4's syntax
//! (`util::args`) and writes to the `Ctx` streams, so tests can drive it.

use std::io::Write;

pub mod assemble;
pub mod average;
pub mod bloom;
pub mod cat;
pub mod convert;
pub mod diff;
pub mod error;
pub mod falsecolor;
pub mod info;
pub mod makeemitters;
pub mod makeequiarea;
pub mod makesky;
pub mod optix;
pub mod scalenormalmap;
pub mod splitn;
pub mod whitebalance;

pub use super::{Ctx, Failure};

/// A subcommand's help: `usage` follows `imgtool `, `description` is the
/// one-paragraph summary of the command list, `options` the flag list
/// (starting with a newline, as pbrt-v4's raw strings do; empty for none).
pub struct Usage {
    pub usage: &'static str,
    pub description: &'static str,
    pub options: &'static str,
}

pub type RunFn = fn(&[String], &mut Ctx) -> Result<i32, Failure>;

/// One subcommand.
pub struct Command {
    pub name: &'static str,
    pub usage: &'static Usage,
    pub run: RunFn,
}

/// Every subcommand, in the alphabetical order pbrt-v4's help lists them
/// (its `std::map`).
pub static COMMANDS: &[Command] = &[
    Command { name: "assemble", usage: &assemble::USAGE, run: assemble::run },
    Command { name: "average", usage: &average::USAGE, run: average::run },
    Command { name: "bloom", usage: &bloom::USAGE, run: bloom::run },
    Command { name: "cat", usage: &cat::USAGE, run: cat::run },
    Command { name: "convert", usage: &convert::USAGE, run: convert::run },
    Command { name: "denoise-optix", usage: &optix::DENOISE_USAGE, run: optix::run_denoise },
    Command { name: "diff", usage: &diff::USAGE, run: diff::run },
    Command { name: "error", usage: &error::USAGE, run: error::run },
    Command { name: "falsecolor", usage: &falsecolor::USAGE, run: falsecolor::run },
    Command { name: "info", usage: &info::USAGE, run: info::run },
    Command { name: "makeemitters", usage: &makeemitters::USAGE, run: makeemitters::run },
    Command { name: "makeequiarea", usage: &makeequiarea::USAGE, run: makeequiarea::run },
    Command { name: "makesky", usage: &makesky::USAGE, run: makesky::run },
    Command { name: "scale-optix", usage: &optix::SCALE_USAGE, run: optix::run_scale },
    Command { name: "scalenormalmap", usage: &scalenormalmap::USAGE, run: scalenormalmap::run },
    Command { name: "splitn", usage: &splitn::USAGE, run: splitn::run },
    Command { name: "whitebalance", usage: &whitebalance::USAGE, run: whitebalance::run },
];

pub fn find(name: &str) -> Option<&'static Command> {
    COMMANDS.iter().find(|c| c.name == name)
}

/// The general help (pbrt-v4 `help()`), to `err`.
pub fn print_help(err: &mut dyn Write) {
    let _ = writeln!(err, "usage: imgtool <command> [options]\n");
    let _ = writeln!(err, "where <command> is:\n");
    for c in COMMANDS {
        let _ = writeln!(err, "{}: {}\n", c.name, c.usage.description);
    }
    let _ = writeln!(err);
    let _ = writeln!(err, "\"imgtool help <command>\" provides detailed information about <command>.");
}

/// One command's usage and options (pbrt-v4 `usage` without a message).
pub fn print_usage(cmd: &Command, err: &mut dyn Write) {
    let _ = writeln!(err, "usage: imgtool {}\n", cmd.usage.usage);
    if !cmd.usage.options.is_empty() {
        let _ = writeln!(err, "options:{}", cmd.usage.options);
    }
}

/// Runs `imgtool` with `args` (without the program name); returns the exit
/// code.
pub fn main(args: &[String], ctx: &mut Ctx) -> i32 {
    let Some((cmd, rest)) = args.split_first() else {
        print_help(ctx.err);
        return 0;
    };
    if matches!(cmd.as_str(), "help" | "-help" | "--help" | "-h") {
        if rest.is_empty() {
            print_help(ctx.err);
            return 0;
        }
        for name in rest {
            match find(name) {
                Some(c) => print_usage(c, ctx.err),
                None => {
                    let _ = writeln!(ctx.err, "imgtool help: command \"{name}\" not known.");
                    print_help(ctx.err);
                    return 1;
                }
            }
        }
        return 0;
    }
    let Some(c) = find(cmd) else {
        let _ = writeln!(ctx.err, "imgtool: unknown command \"{cmd}\".");
        print_help(ctx.err);
        return 1;
    };
    match (c.run)(rest, ctx) {
        Ok(code) => code,
        Err(Failure::Usage(msg)) => {
            let _ = writeln!(ctx.err, "imgtool {}: {}\n", c.name, msg);
            print_usage(c, ctx.err);
            1
        }
        Err(Failure::Fatal(msg)) => {
            crate::util::error::print_error(ctx.err, &msg);
            1
        }
    }
}
