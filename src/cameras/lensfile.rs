//! Lens description files for the realistic camera: plain text, numbers
//! separated by white space, `#` to the end of the line a comment, four
//! numbers per lens interface from the scene side to the film side:
//! curvature radius, thickness (distance to the next interface, or to the
//! film for the last), index of refraction of the medium behind it (0 or
//! 1 for air) and aperture diameter, all lengths in mm; a radius of 0 marks
//! the aperture stop (pbrt-v4 reads them with `ReadFloatFile`).
//!
//! Numbers are scanned as pbrt-v4's `ReadFloatFile` scans them: a number
//! starts with a digit, `.`, `-` or `+` and continues through digits, `.`,
//! `e`, `E`, `-`, `+`; any other character outside a comment is an error.
//! Messages name the file and, unlike pbrt-v4's for an unreadable number,
//! the line. A number that ends the file without a newline is kept (pbrt-v4
//! drops it).

use std::path::Path;

/// Why a lens file could not be read; `fatal` where pbrt-v4 stops at once
/// (`ErrorExit`) rather than reporting an error and failing the camera.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LensFileError {
    pub message: String,
    pub fatal: bool,
}

/// Reads the numbers of the file at `path`.
pub fn read_lens_file(path: &Path) -> Result<Vec<f32>, LensFileError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| LensFileError {
        message: format!("{name}: unable to open file ({e})"),
        fatal: false,
    })?;
    parse_lens_text(&String::from_utf8_lossy(&bytes), &name)
}

fn starts_number(c: char) -> bool {
    c.is_ascii_digit() || matches!(c, '.' | '-' | '+')
}

fn continues_number(c: char) -> bool {
    c.is_ascii_digit() || matches!(c, '.' | 'e' | 'E' | '-' | '+')
}

/// The numbers of a lens file's text; `name` is used in messages.
pub fn parse_lens_text(text: &str, name: &str) -> Result<Vec<f32>, LensFileError> {
    let mut values = Vec::new();
    let mut line = 1u32;
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        if starts_number(c) {
            let mut num = String::from(c);
            while let Some(&d) = chars.peek() {
                if !continues_number(d) {
                    break;
                }
                num.push(d);
                chars.next();
            }
            match num.parse::<f32>() {
                Ok(v) => values.push(v),
                Err(_) => {
                    return Err(LensFileError {
                        message: format!(
                            "{name}: unable to parse float value \"{num}\" at line {line}"
                        ),
                        fatal: true,
                    })
                }
            }
        } else if c == '#' {
            for d in chars.by_ref() {
                if d == '\n' {
                    line += 1;
                    break;
                }
            }
        } else if c == '\n' {
            line += 1;
        } else if !c.is_whitespace() {
            return Err(LensFileError {
                message: format!("{name}: unexpected character \"{c}\" found at line {line}."),
                fatal: false,
            });
        }
    }
    Ok(values)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_comments_and_lines() {
        let t = "# header\n 50 5 1.5 20\n-5e1 1e-3 1 +20 # tail\n0 2 0 8";
        assert_eq!(
            parse_lens_text(t, "l.dat").unwrap(),
            vec![50.0, 5.0, 1.5, 20.0, -50.0, 1e-3, 1.0, 20.0, 0.0, 2.0, 0.0, 8.0]
        );
        let e = parse_lens_text("1 2\n3 x 4", "l.dat").unwrap_err();
        assert_eq!(
            e.message,
            "l.dat: unexpected character \"x\" found at line 2."
        );
        assert!(!e.fatal);
        let e = parse_lens_text("# c\n\n1.2.3", "l.dat").unwrap_err();
        assert_eq!(
            e.message,
            "l.dat: unable to parse float value \"1.2.3\" at line 3"
        );
        assert!(e.fatal);
    }
}
