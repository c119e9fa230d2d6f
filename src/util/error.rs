//! Diagnostics in pbrt-v4's style (`util/error.cpp`).
//!
//! Every message is one line: `Error: file:line:col: message` or
//! `Warning: message`, with the word `Error`/`Warning` in ANSI bold red
//! whether or not stderr is a terminal, as pbrt-v4 prints it. A message
//! identical to the previous one is not printed again.

use std::fmt;
use std::sync::Arc;

/// A position in a scene file: 1-based line, 0-based column, as pbrt-v4 counts.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct FileLoc {
    pub file: Arc<str>,
    pub line: u32,
    pub column: u32,
}

impl FileLoc {
    pub fn new(file: Arc<str>, line: u32, column: u32) -> FileLoc {
        FileLoc { file, line, column }
    }
}

impl fmt::Display for FileLoc {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file, self.line, self.column)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Severity {
    Warning,
    Error,
}

impl Severity {
    pub fn word(self) -> &'static str {
        match self {
            Severity::Warning => "Warning",
            Severity::Error => "Error",
        }
    }
}

/// One warning or error, with its location when it has one.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Diagnostic {
    pub severity: Severity,
    pub loc: Option<FileLoc>,
    pub message: String,
}

impl Diagnostic {
    /// The line pbrt-v4 prints, without colour.
    pub fn plain(&self) -> String {
        match &self.loc {
            Some(loc) => format!("{}: {}: {}", self.severity.word(), loc, self.message),
            None => format!("{}: {}", self.severity.word(), self.message),
        }
    }

    /// The line pbrt-v4 prints, with the severity word in bold red.
    pub fn colored(&self) -> String {
        let word = format!("\x1b[1m\x1b[31m{}\x1b[0m", self.severity.word());
        match &self.loc {
            Some(loc) => format!("{}: {}: {}", word, loc, self.message),
            None => format!("{}: {}", word, self.message),
        }
    }
}

/// Where warnings and non-fatal errors go. It keeps every diagnostic (tests
/// and library users read them) and, when `echo` is set, prints each to
/// stderr as it arrives, as pbrt-v4 does.
#[derive(Debug, Default)]
pub struct Reporter {
    pub diagnostics: Vec<Diagnostic>,
    /// Print to stderr as they arrive.
    pub echo: bool,
    /// `--quiet`: suppress warnings and errors on stderr (they are still kept).
    pub quiet: bool,
    last_printed: Option<String>,
}

impl Reporter {
    /// A reporter that only records (for tests and library use).
    pub fn silent() -> Reporter {
        Reporter::default()
    }

    /// A reporter that prints to stderr as pbrt-v4 does.
    pub fn stderr(quiet: bool) -> Reporter {
        Reporter { echo: true, quiet, ..Reporter::default() }
    }

    pub fn report(&mut self, severity: Severity, loc: Option<&FileLoc>, message: impl Into<String>) {
        let d = Diagnostic { severity, loc: loc.cloned(), message: message.into() };
        if self.echo && !self.quiet {
            let line = d.colored();
            if self.last_printed.as_deref() != Some(line.as_str()) {
                eprintln!("{}", line);
                self.last_printed = Some(line);
            }
        }
        self.diagnostics.push(d);
    }

    pub fn warning(&mut self, loc: Option<&FileLoc>, message: impl Into<String>) {
        self.report(Severity::Warning, loc, message);
    }

    pub fn error(&mut self, loc: Option<&FileLoc>, message: impl Into<String>) {
        self.report(Severity::Error, loc, message);
    }

    pub fn warnings(&self) -> impl Iterator<Item = &Diagnostic> {
        self.diagnostics.iter().filter(|d| d.severity == Severity::Warning)
    }

    pub fn errors(&self) -> impl Iterator<Item = &Diagnostic> {
        self.diagnostics.iter().filter(|d| d.severity == Severity::Error)
    }
}

/// Writes `Error: <msg>` as a line (pbrt-v4 `Error` without a location), for
/// the tools that print to a stream of their own (`imgtool`, `plytool`, ...).
pub fn print_error(w: &mut dyn std::io::Write, msg: &str) {
    let _ = writeln!(w, "Error: {msg}");
}

/// Writes `Warning: <msg>` as a line (pbrt-v4 `Warning` without a location).
pub fn print_warning(w: &mut dyn std::io::Write, msg: &str) {
    let _ = writeln!(w, "Warning: {msg}");
}
