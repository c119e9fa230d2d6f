//! The logic of each binary, callable as a library.

pub mod imgtool;
pub mod pbrt;
pub mod plytool;
pub mod pspec;
pub mod rgb2spec_opt;

/// Where a tool's subcommand writes (`imgtool`, `plytool`): streams, so
/// tests can run the tools in memory.
pub struct Ctx<'a> {
    pub out: &'a mut dyn std::io::Write,
    pub err: &'a mut dyn std::io::Write,
}

/// How a tool's subcommand failed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Failure {
    /// A command-line mistake: `<tool> <cmd>: <msg>`, a blank line, the
    /// command's usage and options (pbrt-v4 `usage`), exit 1.
    Usage(String),
    /// A fatal error: `Error: <msg>` (pbrt-v4 `ErrorExit`), exit 1.
    Fatal(String),
}

impl From<crate::util::args::ArgError> for Failure {
    fn from(e: crate::util::args::ArgError) -> Failure {
        Failure::Usage(e.to_string())
    }
}

impl From<crate::image::ImageError> for Failure {
    fn from(e: crate::image::ImageError) -> Failure {
        Failure::Fatal(e.to_string())
    }
}

impl From<crate::mesh::ply::PlyError> for Failure {
    fn from(e: crate::mesh::ply::PlyError) -> Failure {
        Failure::Fatal(e.to_string())
    }
}
