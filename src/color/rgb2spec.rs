//! RGB-to-spectrum: the sigmoid-of-quadratic spectra of Jakob and Hanika
//! (2019), "A Low-Dimensional Function Space for Efficient Spectral
//! Upsampling", and the coefficient tables that `rgb2spec_opt` writes and the
//! renderer reads (pbrt-v4 `util/color.h`/`color.cpp`: `RGBSigmoidPolynomial`,
//! `RGBToSpectrumTable`). The optimiser itself is in
//! [`crate::tools::rgb2spec_opt`].
//!
//! # Table file format (version 1)
//!
//! All integers are `u32` and all reals `f32`, little-endian, packed:
//!
//! | offset | size | field |
//! | --- | --- | --- |
//! | 0 | 8 | magic `b"RGB2SPEC"` |
//! | 8 | 4 | version, `1` |
//! | 12 | 4 | `res`, the resolution (at least 2, at most [`MAX_RES`]) |
//! | 16 | 4 | gamut code: the index in [`Rgb2SpecGamut::ALL`] (0 sRGB, 1 eRGB, 2 XYZ, 3 ProPhotoRGB, 4 ACES2065_1, 5 REC2020, 6 DCI_P3) |
//! | 20 | 4·res | z nodes (the brightness of each slice), non-decreasing, in [0, 1], the first two distinct |
//! | 20+4·res | 36·res³ | coefficients `[3][res][res][res][3]` |
//!
//! The coefficient array is indexed `[maxc][z][y][x][c]` exactly as pbrt-v4's
//! `RGBToSpectrumTable::CoefficientArray`: `maxc` the largest RGB component,
//! `z` the brightness node, `y`/`x` the other two components over the largest
//! (`(maxc+2)%3` and `(maxc+1)%3`), `c` the coefficients `c0, c1, c2` of
//! [`RgbSigmoidPolynomial`] (λ in nm). The file length must be exactly
//! `20 + 4·res + 36·res³`; every real must be finite.
//!
//! # How the renderer gets its tables
//!
//! [`RgbToSpectrumTable::for_color_space`] loads the resolution-64 table of
//! a colour space once per process from [`cache_dir`], optimising and
//! caching it there on first use. Measured on the 2-core development machine
//! (release build): optimising at res 64 costs 10.5 s CPU for sRGB, 11.5 s
//! DCI_P3, 14.8 s REC2020, 23.0 s ACES2065_1; two threads halve the wall
//! time on an idle machine (res 32 sRGB: 1.83 s with one, 0.89 s with two).
//! pbrt-v4's own tool, built with g++ -O3, takes 57 s CPU (36.9 s wall) for
//! sRGB at res 64 on the same machine. A file is 9,437,460 bytes (gzip −9
//! saves 6–14 %, xz −9 20–26 %),
//! so the four tables would be 37.7 MB of committed data; loading and
//! validating one takes 7–20 ms. Generated Rust source instead of the binary
//! format is 51 MB per table and takes rustc 30 s and 1.5 GB at opt-level 0,
//! so there is no `--format rust`.

use std::fmt;
use std::path::Path;

/// A spectrum `s(c0 λ² + c1 λ + c2)` with `s(x) = 1/2 + x / (2 sqrt(1 + x²))`,
/// λ in nanometres (pbrt-v4 `RGBSigmoidPolynomial`).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct RgbSigmoidPolynomial {
    /// Coefficient of λ².
    pub c0: f32,
    /// Coefficient of λ.
    pub c1: f32,
    /// Constant term.
    pub c2: f32,
}

impl RgbSigmoidPolynomial {
    pub fn new(c0: f32, c1: f32, c2: f32) -> Self {
        RgbSigmoidPolynomial { c0, c1, c2 }
    }

    /// The value at wavelength `lambda` (nm).
    #[inline]
    pub fn evaluate(&self, lambda: f32) -> f32 {
        sigmoid(self.c2 + lambda * (self.c1 + lambda * self.c0))
    }

    /// The maximum over 360..=830 nm: the larger end point, or the vertex of
    /// the quadratic when it lies inside the range (pbrt-v4 `MaxValue`).
    pub fn max_value(&self) -> f32 {
        let mut result = self.evaluate(360.0).max(self.evaluate(830.0));
        let lambda = -self.c1 / (2.0 * self.c0);
        if (360.0..=830.0).contains(&lambda) {
            result = result.max(self.evaluate(lambda));
        }
        result
    }
}

/// `1/2 + x / (2 sqrt(1 + x²))`, with the infinite limits 0 and 1.
#[inline]
pub fn sigmoid(x: f32) -> f32 {
    if x.is_infinite() {
        return if x > 0.0 { 1.0 } else { 0.0 };
    }
    0.5 + x / (2.0 * (1.0 + x * x).sqrt())
}

/// The gamuts `rgb2spec_opt` optimises for, with pbrt-v4's names
/// (`rgb2spec_opt.cpp` `parse_gamut`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Rgb2SpecGamut {
    Srgb,
    Ergb,
    Xyz,
    ProPhotoRgb,
    Aces2065_1,
    Rec2020,
    DciP3,
}

impl Rgb2SpecGamut {
    /// Every gamut, in file-code order.
    pub const ALL: [Rgb2SpecGamut; 7] = [
        Rgb2SpecGamut::Srgb,
        Rgb2SpecGamut::Ergb,
        Rgb2SpecGamut::Xyz,
        Rgb2SpecGamut::ProPhotoRgb,
        Rgb2SpecGamut::Aces2065_1,
        Rgb2SpecGamut::Rec2020,
        Rgb2SpecGamut::DciP3,
    ];

    /// pbrt-v4's name for the gamut.
    pub fn name(self) -> &'static str {
        match self {
            Rgb2SpecGamut::Srgb => "sRGB",
            Rgb2SpecGamut::Ergb => "eRGB",
            Rgb2SpecGamut::Xyz => "XYZ",
            Rgb2SpecGamut::ProPhotoRgb => "ProPhotoRGB",
            Rgb2SpecGamut::Aces2065_1 => "ACES2065_1",
            Rgb2SpecGamut::Rec2020 => "REC2020",
            Rgb2SpecGamut::DciP3 => "DCI_P3",
        }
    }

    /// Lookup by pbrt-v4's names, case-insensitively (as its `strcasecmp`).
    pub fn from_name(name: &str) -> Option<Rgb2SpecGamut> {
        Rgb2SpecGamut::ALL
            .into_iter()
            .find(|g| g.name().eq_ignore_ascii_case(name))
    }

    /// The code stored in table files.
    pub fn code(self) -> u32 {
        self as u32
    }

    /// The gamut with file code `code`.
    pub fn from_code(code: u32) -> Option<Rgb2SpecGamut> {
        Rgb2SpecGamut::ALL.get(code as usize).copied()
    }

    /// The table the renderer uses for a `ColorSpace` (pbrt-v4
    /// `RGBToSpectrumTable::Init`).
    pub fn for_color_space(cs: super::NamedColorSpace) -> Rgb2SpecGamut {
        match cs {
            super::NamedColorSpace::Srgb => Rgb2SpecGamut::Srgb,
            super::NamedColorSpace::DciP3 => Rgb2SpecGamut::DciP3,
            super::NamedColorSpace::Rec2020 => Rgb2SpecGamut::Rec2020,
            super::NamedColorSpace::Aces2065_1 => Rgb2SpecGamut::Aces2065_1,
        }
    }
}

/// File magic of a table file.
pub const MAGIC: &[u8; 8] = b"RGB2SPEC";
/// The table file version this code reads and writes.
pub const VERSION: u32 = 1;
/// The largest resolution a table file may declare (keeps a corrupt header
/// from asking for an absurd allocation).
pub const MAX_RES: u32 = 1024;
const HEADER_LEN: usize = 20;

/// Why a table file could not be read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TableError {
    Io(String),
    Truncated { expected: usize, found: usize },
    TooLong { expected: usize, found: usize },
    BadMagic,
    BadVersion(u32),
    BadResolution(u32),
    BadGamut(u32),
    BadZNodes,
    NonFinite { index: usize },
}

impl fmt::Display for TableError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            TableError::Io(e) => write!(f, "{e}"),
            TableError::Truncated { expected, found } => {
                write!(
                    f,
                    "RGB-to-spectrum table is truncated: {found} bytes, expected {expected}"
                )
            }
            TableError::TooLong { expected, found } => {
                write!(
                    f,
                    "RGB-to-spectrum table has trailing data: {found} bytes, expected {expected}"
                )
            }
            TableError::BadMagic => write!(f, "not an RGB-to-spectrum table (bad magic)"),
            TableError::BadVersion(v) => write!(
                f,
                "unsupported RGB-to-spectrum table version {v} (expected {VERSION})"
            ),
            TableError::BadResolution(r) => {
                write!(
                    f,
                    "invalid RGB-to-spectrum table resolution {r} (must be 2..={MAX_RES})"
                )
            }
            TableError::BadGamut(g) => write!(f, "invalid RGB-to-spectrum table gamut code {g}"),
            TableError::BadZNodes => {
                write!(
                    f,
                    "corrupt RGB-to-spectrum table: z nodes are not increasing in [0, 1]"
                )
            }
            TableError::NonFinite { index } => {
                write!(
                    f,
                    "corrupt RGB-to-spectrum table: coefficient {index} is not finite"
                )
            }
        }
    }
}

impl std::error::Error for TableError {}

/// A three-slice RGB-to-spectrum coefficient table (pbrt-v4
/// `RGBToSpectrumTable`).
#[derive(Clone, Debug, PartialEq)]
pub struct RgbToSpectrumTable {
    gamut: Rgb2SpecGamut,
    res: usize,
    z_nodes: Vec<f32>,
    /// `[3][res][res][res]` triples of `c0, c1, c2`.
    coeffs: Vec<[f32; 3]>,
    /// For each of [`Z_BINS`] equal bins of z, where the z-node search
    /// starts (derived from `z_nodes`; see [`build_z_index`]).
    z_index: Vec<u16>,
}

/// Bins of the z-node index: a power of two, so `z * Z_BINS` and the bin
/// edges are exact in `f32`.
const Z_BINS: usize = 1024;

/// For bin `b` (z in `[b, b+1) / Z_BINS`), the largest `i <= res - 2` whose
/// node lies below the bin's lower edge (0 if none): the search for z then
/// only steps forward over the few nodes inside the bin, instead of a binary
/// search whose every step waits on the previous load.
fn build_z_index(z_nodes: &[f32]) -> Vec<u16> {
    let last = z_nodes.len().saturating_sub(2);
    (0..Z_BINS)
        .map(|b| {
            let lo = b as f32 / Z_BINS as f32;
            z_nodes[..last + 1].partition_point(|&n| n < lo).saturating_sub(1) as u16
        })
        .collect()
}

fn read_u32(bytes: &[u8], at: usize) -> u32 {
    let mut b = [0u8; 4];
    b.copy_from_slice(&bytes[at..at + 4]);
    u32::from_le_bytes(b)
}

fn read_f32(bytes: &[u8], at: usize) -> f32 {
    f32::from_bits(read_u32(bytes, at))
}

impl RgbToSpectrumTable {
    /// Builds a table from its parts. `z_nodes` must have `res` entries and
    /// `coeffs` `3·res³·3` (the file layout); returns `None` otherwise.
    pub fn from_parts(
        gamut: Rgb2SpecGamut,
        res: usize,
        z_nodes: Vec<f32>,
        coeffs: &[f32],
    ) -> Option<Self> {
        if res < 2 || z_nodes.len() != res || coeffs.len() != 9 * res * res * res {
            return None;
        }
        let coeffs = coeffs.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        let z_index = build_z_index(&z_nodes);
        Some(RgbToSpectrumTable {
            gamut,
            res,
            z_nodes,
            coeffs,
            z_index,
        })
    }

    pub fn gamut(&self) -> Rgb2SpecGamut {
        self.gamut
    }

    pub fn resolution(&self) -> usize {
        self.res
    }

    pub fn z_nodes(&self) -> &[f32] {
        &self.z_nodes
    }

    /// The coefficients of table entry `[maxc][z][y][x]`, or `None` out of range.
    pub fn entry(&self, maxc: usize, z: usize, y: usize, x: usize) -> Option<[f32; 3]> {
        let r = self.res;
        if maxc >= 3 || z >= r || y >= r || x >= r {
            return None;
        }
        self.coeffs.get(((maxc * r + z) * r + y) * r + x).copied()
    }

    /// The exact byte length of a file of resolution `res`.
    pub fn file_len(res: usize) -> usize {
        HEADER_LEN + 4 * res + 36 * res * res * res
    }

    /// Serialises the table in the format of the module documentation.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::with_capacity(Self::file_len(self.res));
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&VERSION.to_le_bytes());
        out.extend_from_slice(&(self.res as u32).to_le_bytes());
        out.extend_from_slice(&self.gamut.code().to_le_bytes());
        for z in &self.z_nodes {
            out.extend_from_slice(&z.to_le_bytes());
        }
        for c in &self.coeffs {
            for v in c {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        out
    }

    /// Parses and validates a table file's bytes.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, TableError> {
        if bytes.len() < HEADER_LEN {
            if bytes.len() >= 8 && &bytes[..8] != MAGIC {
                return Err(TableError::BadMagic);
            }
            return Err(TableError::Truncated {
                expected: HEADER_LEN,
                found: bytes.len(),
            });
        }
        if &bytes[..8] != MAGIC {
            return Err(TableError::BadMagic);
        }
        let version = read_u32(bytes, 8);
        if version != VERSION {
            return Err(TableError::BadVersion(version));
        }
        let res32 = read_u32(bytes, 12);
        if !(2..=MAX_RES).contains(&res32) {
            return Err(TableError::BadResolution(res32));
        }
        let gamut_code = read_u32(bytes, 16);
        let gamut = Rgb2SpecGamut::from_code(gamut_code).ok_or(TableError::BadGamut(gamut_code))?;
        let res = res32 as usize;
        let expected = Self::file_len(res);
        if bytes.len() < expected {
            return Err(TableError::Truncated {
                expected,
                found: bytes.len(),
            });
        }
        if bytes.len() > expected {
            return Err(TableError::TooLong {
                expected,
                found: bytes.len(),
            });
        }
        let z_nodes: Vec<f32> = (0..res)
            .map(|i| read_f32(bytes, HEADER_LEN + 4 * i))
            .collect();
        // Non-decreasing (at high resolutions the top nodes round to 1.0 in
        // f32) with a non-empty first interval, so no lookup divides by zero.
        let z_ok = z_nodes.iter().all(|z| (0.0..=1.0).contains(z))
            && z_nodes.windows(2).all(|w| w[0] <= w[1])
            && z_nodes[0] < z_nodes[1];
        if !z_ok {
            return Err(TableError::BadZNodes);
        }
        let base = HEADER_LEN + 4 * res;
        let n = 3 * res * res * res;
        let mut coeffs = Vec::with_capacity(n);
        for e in 0..n {
            let at = base + 12 * e;
            let c = [
                read_f32(bytes, at),
                read_f32(bytes, at + 4),
                read_f32(bytes, at + 8),
            ];
            if let Some(k) = c.iter().position(|v| !v.is_finite()) {
                return Err(TableError::NonFinite { index: 3 * e + k });
            }
            coeffs.push(c);
        }
        let z_index = build_z_index(&z_nodes);
        Ok(RgbToSpectrumTable {
            gamut,
            res,
            z_nodes,
            coeffs,
            z_index,
        })
    }

    /// Reads and validates a table file; errors name the file.
    pub fn load(path: &Path) -> Result<Self, String> {
        let bytes = std::fs::read(path).map_err(|e| format!("{}: {}", path.display(), e))?;
        Self::from_bytes(&bytes).map_err(|e| format!("{}: {}", path.display(), e))
    }

    /// The largest `i` in `[0, res-2]` with `z_nodes[i] < z`, or 0 if there
    /// is none (pbrt-v4 `FindInterval` over the z nodes), for z in [0, 1].
    #[inline]
    pub fn z_interval(&self, z: f32) -> usize {
        let last = self.res - 2;
        let bin = ((z * Z_BINS as f32) as usize).min(Z_BINS - 1);
        let mut i = self.z_index.get(bin).map_or(0, |&i| i as usize).min(last);
        while i < last && self.z_nodes[i + 1] < z {
            i += 1;
        }
        i
    }

    /// The sigmoid polynomial for `rgb` (pbrt-v4 `RGBToSpectrumTable::operator()`):
    /// uniform RGB gives the constant sigmoid exactly; otherwise the largest
    /// component picks the slice and trilinear interpolation runs over the
    /// other two components (relative to the largest) and the brightness
    /// nodes. Components are clamped to [0, 1] (NaN to 0) instead of pbrt-v4's
    /// debug assertion, so the lookup never panics.
    #[inline]
    pub fn eval(&self, rgb: [f32; 3]) -> RgbSigmoidPolynomial {
        let c = |v: f32| if v >= 0.0 { v.min(1.0) } else { 0.0 };
        let rgb = [c(rgb[0]), c(rgb[1]), c(rgb[2])];
        if rgb[0] == rgb[1] && rgb[1] == rgb[2] {
            return RgbSigmoidPolynomial::new(
                0.0,
                0.0,
                (rgb[0] - 0.5) / (rgb[0] * (1.0 - rgb[0])).sqrt(),
            );
        }
        let maxc = if rgb[0] > rgb[1] {
            if rgb[0] > rgb[2] {
                0
            } else {
                2
            }
        } else if rgb[1] > rgb[2] {
            1
        } else {
            2
        };
        let res = self.res;
        let scale = (res - 1) as f32;
        let z = rgb[maxc];
        let x = rgb[(maxc + 1) % 3] * scale / z;
        let y = rgb[(maxc + 2) % 3] * scale / z;
        let xi = (x as usize).min(res - 2);
        let yi = (y as usize).min(res - 2);
        let zi = self.z_interval(z);
        let dx = x - xi as f32;
        let dy = y - yi as f32;
        let dz = (z - self.z_nodes[zi]) / (self.z_nodes[zi + 1] - self.z_nodes[zi]);
        let stride_y = res;
        let stride_z = res * res;
        let base = ((maxc * res + zi) * res + yi) * res + xi;
        let co = |o: usize| self.coeffs[base + o];
        let lerp = |t: f32, a: f32, b: f32| (1.0 - t) * a + t * b;
        let mut out = [0.0f32; 3];
        let (c000, c100, c010, c110) = (co(0), co(1), co(stride_y), co(stride_y + 1));
        let (c001, c101, c011, c111) = (
            co(stride_z),
            co(stride_z + 1),
            co(stride_z + stride_y),
            co(stride_z + stride_y + 1),
        );
        for (i, o) in out.iter_mut().enumerate() {
            *o = lerp(
                dz,
                lerp(dy, lerp(dx, c000[i], c100[i]), lerp(dx, c010[i], c110[i])),
                lerp(dy, lerp(dx, c001[i], c101[i]), lerp(dx, c011[i], c111[i])),
            );
        }
        RgbSigmoidPolynomial::new(out[0], out[1], out[2])
    }
}

/// The resolution of the renderer's tables (pbrt-v4
/// `RGBToSpectrumTable::res`).
pub const RENDER_RES: usize = 64;

/// The folder where [`RgbToSpectrumTable::for_color_space`] caches its
/// tables: `$PBRT_RGB2SPEC_CACHE` if set, else `$XDG_CACHE_HOME/pbrt-rs`,
/// else `$HOME/.cache/pbrt-rs`, else `pbrt-rs` in the temporary folder.
pub fn cache_dir() -> std::path::PathBuf {
    let var = |name: &str| std::env::var_os(name).filter(|v| !v.is_empty());
    if let Some(d) = var("PBRT_RGB2SPEC_CACHE") {
        return d.into();
    }
    if let Some(d) = var("XDG_CACHE_HOME") {
        return std::path::PathBuf::from(d).join("pbrt-rs");
    }
    if let Some(h) = var("HOME") {
        return std::path::PathBuf::from(h).join(".cache").join("pbrt-rs");
    }
    std::env::temp_dir().join("pbrt-rs")
}

/// The cache file name of a table: `<gamut>-<res>.v<version>.rgb2spec`.
pub fn cache_file_name(gamut: Rgb2SpecGamut, res: usize) -> String {
    format!("{}-{}.v{}.rgb2spec", gamut.name(), res, VERSION)
}

impl RgbToSpectrumTable {
    /// Loads the table of `gamut` at `res` from `dir`, or, when the file is
    /// missing or invalid (or its gamut/resolution differ), optimises it with
    /// [`crate::tools::rgb2spec_opt::optimize`] and writes it there
    /// atomically. A failure to write the cache is not an error: the
    /// optimised table is returned all the same.
    pub fn load_or_generate(dir: &Path, gamut: Rgb2SpecGamut, res: usize) -> Result<Self, String> {
        let path = dir.join(cache_file_name(gamut, res));
        if let Ok(t) = Self::load(&path) {
            if t.gamut == gamut && t.res == res {
                return Ok(t);
            }
        }
        let t =
            crate::tools::rgb2spec_opt::optimize(gamut, res, false).map_err(|e| e.to_string())?;
        let bytes = t.to_bytes();
        if std::fs::create_dir_all(dir).is_ok() {
            let _ = crate::util::file::write_atomically(&path, |w| w.write_all(&bytes));
        }
        Ok(t)
    }

    /// The renderer's table for a colour space (resolution 64), loaded once
    /// per process from [`cache_dir`] or generated into it on first use
    /// (which takes 10–25 s per table in a release build on two cores).
    pub fn for_color_space(
        cs: super::NamedColorSpace,
    ) -> Result<&'static RgbToSpectrumTable, String> {
        use std::sync::OnceLock;
        static TABLES: [OnceLock<Result<RgbToSpectrumTable, String>>; 4] = [
            OnceLock::new(),
            OnceLock::new(),
            OnceLock::new(),
            OnceLock::new(),
        ];
        let slot = match cs {
            super::NamedColorSpace::Srgb => 0,
            super::NamedColorSpace::DciP3 => 1,
            super::NamedColorSpace::Rec2020 => 2,
            super::NamedColorSpace::Aces2065_1 => 3,
        };
        let gamut = Rgb2SpecGamut::for_color_space(cs);
        TABLES[slot]
            .get_or_init(|| Self::load_or_generate(&cache_dir(), gamut, RENDER_RES))
            .as_ref()
            .map_err(Clone::clone)
    }
}
