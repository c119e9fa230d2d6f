//! The PLY header: the format line, the elements with their instance
//! counts, and each element's properties (scalars and lists), as Greg
//! Turk's PLY format defines them (the format rply, pbrt-v4's PLY library,
//! reads; Paul Bourke's description "PLY - Polygon File Format").
//!
//! Accepted: the type names of both PLY generations (`char`/`int8`,
//! `uchar`/`uint8`, `short`/`int16`, `ushort`/`uint16`, `int`/`int32`,
//! `uint`/`uint32`, `float`/`float32`, `double`/`float64`), `comment` and
//! `obj_info` lines, `\n` or `\r\n` line ends, any version number on the
//! format line. List counts must have an integer type.

use super::PlyFormat;

/// The header may be at most this long: a file whose first 16 MiB hold no
/// `end_header` line is not a PLY file worth reading.
pub(crate) const MAX_HEADER_BYTES: usize = 16 << 20;

/// A PLY value type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScalarType {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl ScalarType {
    /// The type for a header word, either generation's spelling.
    pub fn from_word(word: &str) -> Option<ScalarType> {
        Some(match word {
            "char" | "int8" => ScalarType::I8,
            "uchar" | "uint8" => ScalarType::U8,
            "short" | "int16" => ScalarType::I16,
            "ushort" | "uint16" => ScalarType::U16,
            "int" | "int32" => ScalarType::I32,
            "uint" | "uint32" => ScalarType::U32,
            "float" | "float32" => ScalarType::F32,
            "double" | "float64" => ScalarType::F64,
            _ => return None,
        })
    }

    /// Bytes per value in a binary body.
    pub fn size(self) -> usize {
        match self {
            ScalarType::I8 | ScalarType::U8 => 1,
            ScalarType::I16 | ScalarType::U16 => 2,
            ScalarType::I32 | ScalarType::U32 | ScalarType::F32 => 4,
            ScalarType::F64 => 8,
        }
    }

    /// Every type but `float` and `double`.
    pub fn is_integer(self) -> bool {
        !matches!(self, ScalarType::F32 | ScalarType::F64)
    }

    /// `char`, `short` and `int`.
    pub fn is_signed(self) -> bool {
        matches!(self, ScalarType::I8 | ScalarType::I16 | ScalarType::I32)
    }
}

/// A property's shape: one value, or a count followed by that many items.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PropertyKind {
    Scalar(ScalarType),
    List { count: ScalarType, item: ScalarType },
}

/// One `property` line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PropertyDef {
    pub name: String,
    pub kind: PropertyKind,
}

/// One `element` line with its properties.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ElementDef {
    pub name: String,
    /// Instances declared by the header.
    pub count: u64,
    pub properties: Vec<PropertyDef>,
}

impl ElementDef {
    /// Bytes per instance in a binary body when every property is a
    /// scalar; `None` when a list makes the size vary.
    pub fn fixed_stride(&self) -> Option<usize> {
        self.properties
            .iter()
            .map(|p| match p.kind {
                PropertyKind::Scalar(t) => Some(t.size()),
                PropertyKind::List { .. } => None,
            })
            .sum()
    }

    /// The fewest bytes one instance can take in a binary body (a list
    /// at its shortest, zero items).
    pub fn min_binary_size(&self) -> usize {
        self.properties
            .iter()
            .map(|p| match p.kind {
                PropertyKind::Scalar(t) => t.size(),
                PropertyKind::List { count, .. } => count.size(),
            })
            .sum()
    }

    /// The first property called `name`, with its position.
    pub fn property(&self, name: &str) -> Option<(usize, &PropertyDef)> {
        self.properties.iter().enumerate().find(|(_, p)| p.name == name)
    }
}

/// A parsed header.
#[derive(Clone, Debug, PartialEq)]
pub struct PlyHeader {
    pub format: PlyFormat,
    /// The version on the format line (`1.0` in every file seen).
    pub version: String,
    pub elements: Vec<ElementDef>,
    pub comments: Vec<String>,
    pub obj_info: Vec<String>,
}

impl PlyHeader {
    /// The first element called `name`.
    pub fn element(&self, name: &str) -> Option<&ElementDef> {
        self.elements.iter().find(|e| e.name == name)
    }
}

/// Parses the header text: every line from the `ply` magic line to the
/// `end_header` line, both included. The error names the line (1-based)
/// and what is wrong with it.
pub fn parse_header(text: &str) -> Result<PlyHeader, String> {
    let mut lines = text.split('\n').map(|l| l.strip_suffix('\r').unwrap_or(l)).enumerate();
    match lines.next() {
        Some((_, "ply")) => {}
        _ => return Err("not a PLY file (the first line is not \"ply\")".to_string()),
    }
    let mut format: Option<(PlyFormat, String)> = None;
    let mut elements: Vec<ElementDef> = Vec::new();
    let mut comments = Vec::new();
    let mut obj_info = Vec::new();
    for (i, line) in lines {
        let n = i + 1;
        let bad = |what: String| format!("bad header: line {n}: {what}");
        let mut words = line.split_ascii_whitespace();
        let Some(keyword) = words.next() else { continue };
        match keyword {
            "comment" => comments.push(rest_after(line, "comment")),
            "obj_info" => obj_info.push(rest_after(line, "obj_info")),
            "format" => {
                if format.is_some() {
                    return Err(bad("a second format line".into()));
                }
                let mode = match words.next() {
                    Some("ascii") => PlyFormat::Ascii,
                    Some("binary_little_endian") => PlyFormat::BinaryLittleEndian,
                    Some("binary_big_endian") => PlyFormat::BinaryBigEndian,
                    Some(w) => return Err(bad(format!("unknown format \"{w}\""))),
                    None => return Err(bad("format line without a format".into())),
                };
                let version = words.next().unwrap_or("").to_string();
                format = Some((mode, version));
            }
            "element" => {
                let (Some(name), Some(count), None) = (words.next(), words.next(), words.next()) else {
                    return Err(bad(format!("expected \"element <name> <count>\", found \"{line}\"")));
                };
                let count: u64 =
                    count.parse().map_err(|_| bad(format!("bad instance count \"{count}\" for element \"{name}\"")))?;
                elements.push(ElementDef { name: name.to_string(), count, properties: Vec::new() });
            }
            "property" => {
                let Some(element) = elements.last_mut() else {
                    return Err(bad("property before any element".into()));
                };
                let words: Vec<&str> = words.collect();
                let ty = |w: &str| ScalarType::from_word(w).ok_or_else(|| bad(format!("unknown type \"{w}\"")));
                let def = match words.as_slice() {
                    ["list", count, item, name] => {
                        let count = ty(count)?;
                        if !count.is_integer() {
                            return Err(bad(format!("list \"{name}\" has a non-integer count type")));
                        }
                        PropertyDef { name: name.to_string(), kind: PropertyKind::List { count, item: ty(item)? } }
                    }
                    [t, name] if *t != "list" => PropertyDef { name: name.to_string(), kind: PropertyKind::Scalar(ty(t)?) },
                    _ => return Err(bad(format!("expected \"property <type> <name>\" or \"property list <count type> <item type> <name>\", found \"{line}\""))),
                };
                element.properties.push(def);
            }
            "end_header" => {
                let Some((format, version)) = format else {
                    return Err(bad("end_header before any format line".into()));
                };
                return Ok(PlyHeader { format, version, elements, comments, obj_info });
            }
            other => return Err(bad(format!("unknown keyword \"{other}\""))),
        }
    }
    Err("bad header: no end_header line".to_string())
}

/// The text after a line's keyword, without the one separating blank.
fn rest_after(line: &str, keyword: &str) -> String {
    let rest = line.trim_start().strip_prefix(keyword).unwrap_or("");
    rest.strip_prefix([' ', '\t']).unwrap_or(rest).to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_both_type_spellings_and_lists() {
        let h = parse_header(
            "ply\r\nformat binary_big_endian 1.0\r\ncomment made by hand\r\nobj_info x\r\n\
             element vertex 3\r\nproperty float32 x\r\nproperty double y\r\nproperty uchar red\r\n\
             element face 1\r\nproperty list uint16 uint vertex_indices\r\nend_header\r\n",
        )
        .unwrap();
        assert_eq!(h.format, PlyFormat::BinaryBigEndian);
        assert_eq!(h.comments, vec!["made by hand".to_string()]);
        assert_eq!(h.elements.len(), 2);
        assert_eq!(h.elements[0].fixed_stride(), Some(4 + 8 + 1));
        assert_eq!(
            h.elements[1].properties[0].kind,
            PropertyKind::List { count: ScalarType::U16, item: ScalarType::U32 }
        );
        assert_eq!(h.elements[1].fixed_stride(), None);
        assert_eq!(h.elements[1].min_binary_size(), 2);
    }

    #[test]
    fn errors_name_the_line() {
        let e = parse_header("ply\nformat ascii 1.0\nelement vertex 1\nproperty int64 x\nend_header\n").unwrap_err();
        assert!(e.contains("line 4") && e.contains("int64"), "{e}");
        assert!(parse_header("plx\n").unwrap_err().contains("not a PLY file"));
        assert!(parse_header("ply\nelement vertex 1\nend_header\n").unwrap_err().contains("format"));
        assert!(parse_header("ply\nformat ascii 1.0\nproperty float x\n").unwrap_err().contains("before any element"));
        assert!(parse_header("ply\nformat ascii 1.0\nelement v -1\n").unwrap_err().contains("count"));
        assert!(parse_header("ply\nformat ascii 1.0\n").unwrap_err().contains("end_header"));
        assert!(parse_header("ply\nformat ascii 1.0\nelement f 1\nproperty list float int i\nend_header")
            .unwrap_err()
            .contains("non-integer"));
    }
}
