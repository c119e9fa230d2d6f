//! Command-line argument syntax shared by the pbrt-v4-compatible tools
//! (`pbrt`, and later `imgtool`, `plytool`, `pspec`): pbrt-v4's
//! `util/args.h` (`ParseArg`, `initArg`, `normalizeArg`), spec §1.0.
//!
//! # The syntax
//! * An option starts with one or two dashes: `-spp 4` is `--spp 4`.
//! * Names are compared after normalisation ([`normalize`]): lowercased, and
//!   every `-` and `_` removed, so `--nThreads`, `--n_threads` and
//!   `--nthreads` are one option, as are `--aces-filmic` and `--acesfilmic`.
//! * A value follows as the next argument (`--spp 4`) or after `=`
//!   (`--spp=4`). The value after `=` is all the text after the *first* `=`.
//!   (pbrt-v4 cuts at `len(name) + 1` characters of the un-normalised
//!   argument, which gives the wrong value for `--n_threads=4`; spec §1.0
//!   NOTE. We fix that.)
//! * A bool option needs no value (`--quick`); `--quick=true` and
//!   `--quick=false` also work, the value normalised like a name; anything
//!   else (`--quick=tru3`) is an error. A bool never takes the *next*
//!   argument as its value.
//! * Integers start with a digit or `-` (as pbrt-v4's `initArg` requires
//!   before `std::stoi`) and must fit in the type. Unlike `std::stoi` we
//!   reject trailing junk: `--spp 4x` is an error, not 4.
//! * Floats are read by Rust's `f32`/`f64` parser (decimal, exponent,
//!   `inf`, `nan`; surrounding blanks allowed as `std::stof` skips them); a
//!   finite number too large for the type is an error, as `std::stof`'s
//!   `out_of_range` is.
//! * Comma-separated lists (`x0,x1,y0,y1`) must have exactly the expected
//!   number of entries ([`ArgValue`] for `[T; N]`).
//! * Strings must not be empty (`--outfile=` is an error).
//! * Errors use pbrt-v4's words: `missing value after --X argument` (X as
//!   the user typed it, dashes removed) and `invalid value "V" for --X
//!   argument` (X the tool's own spelling); an argument no option claims is
//!   `argument "X" unknown` (cmd/pbrt.cpp).
//! * A lone `-` is a positional argument (it names stdin for `pbrt`).
//!   pbrt-v4 reports it as an unknown argument, although its parser reads
//!   `-` as stdin; we let it through.
//!
//! # Why not clap
//! clap cannot compare option names after removing `-`/`_` and lowercasing,
//! and it treats `-spp` as the short options `-s -p -p`; pbrt-v4's tools
//! accept both forms, so scripts written for them would break. clap stays
//! the choice for tools of our own that have no pbrt-v4 counterpart.
//!
//! # Use
//! Walk the arguments with [`Args::next`]; for each option, offer it to
//! each known option name in turn with [`Args::value`] or [`Args::set`]; the
//! first that claims it wins. Nothing here prints or exits: errors come back
//! as [`ArgError`] for the tool to report with its usage text.
//!
//! ```
//! use pbrt::util::args::{Arg, Args, ArgError};
//! let mut quick = false;
//! let mut spp: Option<i32> = None;
//! let mut files = Vec::new();
//! let mut args = Args::new(["-SPP=16", "scene.pbrt", "--quick"]);
//! while let Some(arg) = args.next() {
//!     match arg {
//!         Arg::Positional(f) => files.push(f),
//!         Arg::Option(raw) => {
//!             if args.set("spp", &mut spp)? || args.set("quick", &mut quick)? {
//!             } else {
//!                 return Err(ArgError::Unknown(raw));
//!             }
//!         }
//!     }
//! }
//! assert_eq!((quick, spp, files), (true, Some(16), vec!["scene.pbrt".to_string()]));
//! # Ok::<(), ArgError>(())
//! ```

use std::fmt;

/// pbrt-v4's `normalizeArg`: lowercase (ASCII) and drop every `-` and `_`.
pub fn normalize(name: &str) -> String {
    name.chars().filter(|&c| c != '-' && c != '_').map(|c| c.to_ascii_lowercase()).collect()
}

/// Why an argument could not be used. `Display` gives pbrt-v4's text.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ArgError {
    /// An option that takes a value was last on the line. `arg` is the
    /// option as typed, without its leading dashes.
    Missing { arg: String },
    /// The value does not parse as the option's type. `name` is the
    /// option's canonical name.
    Invalid { value: String, name: String },
    /// No option claimed this argument (the argument as typed).
    Unknown(String),
}

impl fmt::Display for ArgError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ArgError::Missing { arg } => write!(f, "missing value after --{} argument", arg),
            ArgError::Invalid { value, name } => {
                write!(f, "invalid value \"{}\" for --{} argument", value, name)
            }
            ArgError::Unknown(arg) => write!(f, "argument \"{}\" unknown", arg),
        }
    }
}

impl std::error::Error for ArgError {}

/// A type an option's value can be read as (pbrt-v4's `initArg` overloads).
pub trait ArgValue: Sized {
    /// Bool options: given alone they mean `true` and take no value.
    const IS_FLAG: bool = false;
    /// The value from its text, or `None` if the text is not valid.
    fn parse_arg(text: &str) -> Option<Self>;
    /// The value of a flag given with no `=value` (only called when
    /// `IS_FLAG`).
    fn enabled() -> Option<Self> {
        None
    }
}

impl ArgValue for bool {
    const IS_FLAG: bool = true;
    fn parse_arg(text: &str) -> Option<bool> {
        match normalize(text).as_str() {
            "true" => Some(true),
            "false" => Some(false),
            _ => None,
        }
    }
    fn enabled() -> Option<bool> {
        Some(true)
    }
}

/// pbrt-v4's rule for a lone integer: it must start with a digit or `-`.
fn parse_int_strict<T: std::str::FromStr>(text: &str) -> Option<T> {
    let first = text.bytes().next()?;
    if !(first.is_ascii_digit() || first == b'-') {
        return None;
    }
    text.parse::<T>().ok()
}

impl ArgValue for i32 {
    fn parse_arg(text: &str) -> Option<i32> {
        parse_int_strict(text)
    }
}

impl ArgValue for i64 {
    fn parse_arg(text: &str) -> Option<i64> {
        parse_int_strict(text)
    }
}

/// Counts (thread counts, sizes): like `i32`, but negative values are
/// invalid rather than wrapping.
impl ArgValue for usize {
    fn parse_arg(text: &str) -> Option<usize> {
        parse_int_strict(text)
    }
}

/// A float as `std::stof`/`std::stod` accept it, minus trailing junk.
fn parse_float_text(text: &str) -> Option<f64> {
    let t = text.trim_matches(|c: char| c.is_ascii_whitespace());
    let v: f64 = t.parse().ok()?;
    if v.is_infinite() && !is_infinity_literal(t) {
        return None;
    }
    Some(v)
}

fn is_infinity_literal(t: &str) -> bool {
    let unsigned = t.strip_prefix(['+', '-']).unwrap_or(t);
    unsigned.to_ascii_lowercase().starts_with("inf")
}

impl ArgValue for f64 {
    fn parse_arg(text: &str) -> Option<f64> {
        parse_float_text(text)
    }
}

impl ArgValue for f32 {
    fn parse_arg(text: &str) -> Option<f32> {
        let t = text.trim_matches(|c: char| c.is_ascii_whitespace());
        // Parse as f32 directly so the value is correctly rounded once.
        let v: f32 = t.parse().ok()?;
        if v.is_infinite() && !is_infinity_literal(t) {
            return None;
        }
        Some(v)
    }
}

impl ArgValue for String {
    fn parse_arg(text: &str) -> Option<String> {
        if text.is_empty() {
            None
        } else {
            Some(text.to_string())
        }
    }
}

/// pbrt-v4's `pstd::optional<T>` overload: a valid value makes it `Some`.
impl<T: ArgValue> ArgValue for Option<T> {
    const IS_FLAG: bool = T::IS_FLAG;
    fn parse_arg(text: &str) -> Option<Option<T>> {
        T::parse_arg(text).map(Some)
    }
    fn enabled() -> Option<Option<T>> {
        T::enabled().map(Some)
    }
}

/// An element of a comma-separated list (pbrt-v4's `SplitStringTo*`, which
/// use `std::stoi`/`std::stof` per entry, so blanks around an entry and a
/// leading `+` are allowed).
pub trait ListElement: Sized + Copy {
    fn parse_element(text: &str) -> Option<Self>;
}

impl ListElement for i32 {
    fn parse_element(text: &str) -> Option<i32> {
        text.trim_matches(|c: char| c.is_ascii_whitespace()).parse().ok()
    }
}

impl ListElement for f32 {
    fn parse_element(text: &str) -> Option<f32> {
        f32::parse_arg(text)
    }
}

impl ListElement for f64 {
    fn parse_element(text: &str) -> Option<f64> {
        f64::parse_arg(text)
    }
}

/// Splits `text` on `,` and parses every entry; `None` if any entry is bad.
/// An empty text is an empty list (pbrt-v4's `SplitString`).
pub fn split_list<T: ListElement>(text: &str) -> Option<Vec<T>> {
    if text.is_empty() {
        return Some(Vec::new());
    }
    text.split(',').map(T::parse_element).collect()
}

/// `x0,x1,...` with exactly `N` entries (pbrt-v4's `span<T>` overloads).
impl<T: ListElement + Default, const N: usize> ArgValue for [T; N] {
    fn parse_arg(text: &str) -> Option<[T; N]> {
        let v = split_list::<T>(text)?;
        if v.len() != N {
            return None;
        }
        let mut out = [T::default(); N];
        out.copy_from_slice(&v);
        Some(out)
    }
}

/// One command-line argument as [`Args::next`] sees it.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Arg {
    /// Not an option: a file name (or `-`, or an empty string).
    Positional(String),
    /// Starts with a dash; offer it to [`Args::value`] / [`Args::set`].
    /// Holds the argument as typed.
    Option(String),
}

/// A cursor over a tool's arguments (without the program name).
#[derive(Clone, Debug)]
pub struct Args {
    args: Vec<String>,
    /// Index of the next argument to return.
    pos: usize,
    /// The option being offered, and whether an option name claimed it.
    current: Option<Current>,
}

#[derive(Clone, Debug)]
struct Current {
    /// As typed.
    raw: String,
    /// Without the leading dashes.
    bare: String,
    /// Normalised name, before any `=`.
    key: String,
    /// The text after the first `=`, if there was one.
    inline_value: Option<String>,
    claimed: bool,
}

impl Args {
    pub fn new<I, S>(args: I) -> Args
    where
        I: IntoIterator<Item = S>,
        S: Into<String>,
    {
        Args { args: args.into_iter().map(Into::into).collect(), pos: 0, current: None }
    }

    /// The next argument, or `None` at the end.
    #[allow(clippy::should_implement_trait)]
    pub fn next(&mut self) -> Option<Arg> {
        let arg = self.args.get(self.pos)?.clone();
        self.pos += 1;
        if !arg.starts_with('-') || arg == "-" {
            self.current = None;
            return Some(Arg::Positional(arg));
        }
        // One or two leading dashes, as pbrt-v4 strips them.
        let bare = arg.strip_prefix("--").unwrap_or(&arg[1..]).to_string();
        let (key, inline_value) = match bare.split_once('=') {
            Some((k, v)) => (normalize(k), Some(v.to_string())),
            None => (normalize(&bare), None),
        };
        self.current = Some(Current { raw: arg.clone(), bare, key, inline_value, claimed: false });
        Some(Arg::Option(arg))
    }

    /// The option being offered, as typed (empty before the first option).
    pub fn current(&self) -> &str {
        self.current.as_ref().map(|c| c.raw.as_str()).unwrap_or("")
    }

    /// True if the current option is exactly `--help`, `-help` or `-h`, the
    /// spellings pbrt-v4 accepts (they are not normalised).
    pub fn is_help(&self) -> bool {
        matches!(self.current(), "--help" | "-help" | "-h")
    }

    /// True if the current option's name is `name` (normalised), whether or
    /// not it has an `=value`. Does not claim it.
    pub fn is(&self, name: &str) -> bool {
        matches!(&self.current, Some(c) if !c.claimed && c.key == normalize(name))
    }

    /// Offers the current option to `name`. `Ok(None)`: it is another
    /// option. `Ok(Some(v))`: it is this one, and its value (taken from
    /// after `=`, or the next argument, which is then consumed; a flag
    /// alone is `true`). Once claimed, later offers return `Ok(None)`.
    pub fn value<T: ArgValue>(&mut self, name: &str) -> Result<Option<T>, ArgError> {
        if !self.is(name) {
            return Ok(None);
        }
        let Some(cur) = self.current.as_mut() else {
            return Ok(None);
        };
        cur.claimed = true;
        let invalid = |value: &str| ArgError::Invalid { value: value.to_string(), name: name.to_string() };
        if let Some(v) = &cur.inline_value {
            return T::parse_arg(v).map(Some).ok_or_else(|| invalid(v));
        }
        if T::IS_FLAG {
            if let Some(v) = T::enabled() {
                return Ok(Some(v));
            }
        }
        let Some(next) = self.args.get(self.pos) else {
            return Err(ArgError::Missing { arg: cur.bare.clone() });
        };
        self.pos += 1;
        T::parse_arg(next).map(Some).ok_or_else(|| invalid(next))
    }

    /// [`Args::value`] that stores into `out`: `Ok(true)` if the option was
    /// `name`. Chains with `||` as pbrt-v4's `ParseArg` calls do.
    pub fn set<T: ArgValue>(&mut self, name: &str, out: &mut T) -> Result<bool, ArgError> {
        match self.value::<T>(name)? {
            Some(v) => {
                *out = v;
                Ok(true)
            }
            None => Ok(false),
        }
    }

    /// The error for an option nobody claimed.
    pub fn unknown(&self) -> ArgError {
        ArgError::Unknown(self.current().to_string())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs `argv` through a table like a tool's and returns what was set.
    fn one<T: ArgValue>(argv: &[&str], name: &str) -> Result<Option<T>, ArgError> {
        let mut a = Args::new(argv.iter().copied());
        match a.next() {
            Some(Arg::Option(_)) => a.value::<T>(name),
            other => panic!("expected an option, got {:?}", other),
        }
    }

    #[test]
    fn normalisation_matches_pbrt() {
        assert_eq!(normalize("n_Threads"), "nthreads");
        assert_eq!(normalize("--Disable-Pixel_Jitter"), "disablepixeljitter");
        for spelling in ["--nthreads", "-nthreads", "--nThreads", "--n_threads", "--N-THREADS", "---nthreads"] {
            assert_eq!(one::<i32>(&[spelling, "4"], "nthreads"), Ok(Some(4)), "{}", spelling);
        }
    }

    #[test]
    fn equals_form_takes_text_after_first_equals() {
        assert_eq!(one::<i32>(&["--nThreads=4"], "nthreads"), Ok(Some(4)));
        // pbrt-v4 would cut at len("nthreads")+1 = 9 characters of
        // "n_threads=4" and read "=4"; we read "4".
        assert_eq!(one::<i32>(&["--n_threads=4"], "nthreads"), Ok(Some(4)));
        assert_eq!(one::<i32>(&["--seed=-5"], "seed"), Ok(Some(-5)));
        assert_eq!(one::<String>(&["--outfile=a=b.exr"], "outfile"), Ok(Some("a=b.exr".into())));
        assert_eq!(
            one::<String>(&["--outfile="], "outfile"),
            Err(ArgError::Invalid { value: String::new(), name: "outfile".into() })
        );
    }

    #[test]
    fn value_from_next_argument_even_if_it_starts_with_dash() {
        let mut a = Args::new(["--seed", "-3", "file"]);
        assert!(matches!(a.next(), Some(Arg::Option(_))));
        assert_eq!(a.value::<i32>("seed"), Ok(Some(-3)));
        assert_eq!(a.next(), Some(Arg::Positional("file".into())));
        assert_eq!(a.next(), None);
    }

    #[test]
    fn bools() {
        assert_eq!(one::<bool>(&["--quick"], "quick"), Ok(Some(true)));
        assert_eq!(one::<bool>(&["--quick=false"], "quick"), Ok(Some(false)));
        assert_eq!(one::<bool>(&["--quick=TRUE"], "quick"), Ok(Some(true)));
        assert_eq!(
            one::<bool>(&["--quick=tru3"], "quick"),
            Err(ArgError::Invalid { value: "tru3".into(), name: "quick".into() })
        );
        // A flag never eats the next argument.
        let mut a = Args::new(["--quick", "false"]);
        a.next();
        assert_eq!(a.value::<bool>("quick"), Ok(Some(true)));
        assert_eq!(a.next(), Some(Arg::Positional("false".into())));
    }

    #[test]
    fn missing_value_names_the_option_as_typed() {
        let e = one::<i32>(&["-nThreads"], "nthreads").unwrap_err();
        assert_eq!(e.to_string(), "missing value after --nThreads argument");
        let e = one::<i32>(&["--spp", "four"][..1], "spp").unwrap_err();
        assert_eq!(e.to_string(), "missing value after --spp argument");
    }

    #[test]
    fn invalid_value_names_the_canonical_option() {
        let e = one::<i32>(&["--SPP", "four"], "spp").unwrap_err();
        assert_eq!(e.to_string(), "invalid value \"four\" for --spp argument");
    }

    #[test]
    fn integers_are_strict() {
        for good in ["0", "7", "-12", "2147483647", "-2147483648"] {
            assert_eq!(i32::parse_arg(good), good.parse().ok(), "{}", good);
        }
        for bad in ["", "+5", " 5", "4x", "1.5", "2147483648", "0x10", "--1"] {
            assert_eq!(i32::parse_arg(bad), None, "{}", bad);
        }
        assert_eq!(usize::parse_arg("-1"), None);
        assert_eq!(usize::parse_arg("16"), Some(16));
    }

    #[test]
    fn floats() {
        assert_eq!(f32::parse_arg("1.5"), Some(1.5));
        assert_eq!(f32::parse_arg(" .25 "), Some(0.25));
        assert_eq!(f32::parse_arg("-2e3"), Some(-2000.0));
        assert_eq!(f32::parse_arg("inf"), Some(f32::INFINITY));
        assert_eq!(f32::parse_arg("1e39"), None, "out of range for f32");
        assert_eq!(f64::parse_arg("1e39"), Some(1e39));
        assert_eq!(f32::parse_arg("1.5x"), None);
        assert_eq!(f32::parse_arg(""), None);
        // 0.1 rounded once to f32, not via f64.
        assert_eq!(f32::parse_arg("0.1").map(f32::to_bits), Some(0.1f32.to_bits()));
    }

    #[test]
    fn lists_need_exact_counts() {
        assert_eq!(<[f32; 4]>::parse_arg("0,0.5, 0.25 ,1"), Some([0.0, 0.5, 0.25, 1.0]));
        assert_eq!(<[f32; 4]>::parse_arg("0,1,0"), None);
        assert_eq!(<[f32; 4]>::parse_arg("0,1,0,1,1"), None);
        assert_eq!(<[f32; 4]>::parse_arg("0,1,,1"), None);
        assert_eq!(<[i32; 2]>::parse_arg("3,-4"), Some([3, -4]));
        assert_eq!(<[i32; 2]>::parse_arg("3,4.5"), None);
        assert_eq!(split_list::<i32>(""), Some(vec![]));
        assert_eq!(split_list::<i32>("1,2,3"), Some(vec![1, 2, 3]));
        assert_eq!(split_list::<i32>("1,x"), None);
    }

    #[test]
    fn positional_and_unknown() {
        let mut a = Args::new(["-", "", "--bogus", "--"]);
        assert_eq!(a.next(), Some(Arg::Positional("-".into())));
        assert_eq!(a.next(), Some(Arg::Positional("".into())));
        assert_eq!(a.next(), Some(Arg::Option("--bogus".into())));
        assert_eq!(a.value::<bool>("quick"), Ok(None));
        assert_eq!(a.unknown().to_string(), "argument \"--bogus\" unknown");
        assert_eq!(a.next(), Some(Arg::Option("--".into())));
        assert_eq!(a.value::<bool>("quick"), Ok(None));
        assert_eq!(a.unknown().to_string(), "argument \"--\" unknown");
    }

    #[test]
    fn a_claimed_option_is_not_offered_twice() {
        let mut a = Args::new(["--spp", "4", "5"]);
        a.next();
        let mut spp: Option<i32> = None;
        assert_eq!(a.set("spp", &mut spp), Ok(true));
        assert_eq!(a.set("spp", &mut spp), Ok(false));
        assert_eq!(spp, Some(4));
        assert_eq!(a.next(), Some(Arg::Positional("5".into())));
    }

    #[test]
    fn prefix_of_another_name_does_not_match() {
        // pbrt's --pixel and --pixelbounds.
        assert_eq!(one::<String>(&["--pixelbounds=0,1,0,1"], "pixel"), Ok(None));
        assert_eq!(one::<String>(&["--pixelbounds=0,1,0,1"], "pixelbounds"), Ok(Some("0,1,0,1".into())));
    }

    #[test]
    fn help_spellings() {
        for (s, help) in [("--help", true), ("-help", true), ("-h", true), ("--HELP", false), ("--h", false)] {
            let mut a = Args::new([s]);
            a.next();
            assert_eq!(a.is_help(), help, "{}", s);
        }
    }
}
