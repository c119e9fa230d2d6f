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

use glam::Vec4;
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

    /// The value at wavelength `lambda` (nm). The polynomial is evaluated
    /// with fused multiply-adds, as pbrt-v4's `EvaluatePolynomial` does.
    #[inline]
    pub fn evaluate(&self, lambda: f32) -> f32 {
        sigmoid(self.c0.mul_add(lambda, self.c1).mul_add(lambda, self.c2))
    }

    /// The values at four wavelengths at once (the renderer's
    /// `SampledWavelengths`), as 4-lane vectors: one square root and one
    /// division for all four. Agrees with [`evaluate`](Self::evaluate) to
    /// within an ulp or two (the polynomial is the same fused multiply-adds;
    /// `1 + x²` is fused too, and `x / (2·sqrt(1 + x²))` is `0.5·(x / sqrt)`).
    #[inline]
    pub fn evaluate4(&self, lambda: [f32; 4]) -> [f32; 4] {
        let l = Vec4::from_array(lambda);
        let x = Vec4::splat(self.c0).mul_add(l, Vec4::splat(self.c1)).mul_add(l, Vec4::splat(self.c2));
        let root = Vec4::from_array(x.mul_add(x, Vec4::ONE).to_array().map(f32::sqrt));
        let s = (x / root).mul_add(Vec4::splat(0.5), Vec4::splat(0.5));
        // Beyond |x| = 1e9 the sigmoid is 0 or 1 in f32, which is also
        // what `sigmoid` gives there; the selection is off the critical
        // path, where clamping x before squaring it would lengthen it. (x²
        // overflows past 1.8e19, where pbrt-v4's formula gives 1/2, and NaN
        // at ±∞.)
        let limit = Vec4::select(x.cmpgt(Vec4::ZERO), Vec4::ONE, Vec4::ZERO);
        Vec4::select(x.abs().cmpgt(Vec4::splat(1e9)), limit, s).to_array()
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
    // Past 1e9 the value is 0 or 1 in f32; clamping keeps x² finite (pbrt-v4
    // returns 1/2 once x² overflows).
    let x = x.clamp(-1e9, 1e9);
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
    /// `[3][res][res][res]` entries `(c0, c1, c2, 0)`: padded to four
    /// lanes so that the trilinear interpolation runs on SIMD vectors.
    coeffs: Vec<Vec4>,
    /// `1 / (z_nodes[i+1] - z_nodes[i])`, so the lookup does not divide
    /// (0 for an empty interval, which [`z_interval`](Self::z_interval)
    /// never returns).
    inv_dz: Vec<f32>,
    /// `res - 1` as a float (the lookup's scale).
    scale: f32,
    /// `res³`, the size of one slice.
    stride_c: usize,
    /// `res - 2` as a float: the largest cell index along x and y.
    last_cell: f32,
    /// The byte distances between the corners of a cell along y, z and
    /// both (`res`, `res²` and `res² + res` entries).
    step_y: usize,
    step_z: usize,
    step_yz: usize,
    /// For each of [`Z_BINS`] equal bins of z, where the z-node search
    /// starts (derived from `z_nodes`; see [`build_z_index`]).
    z_index: Vec<u16>,
    /// Per bin of `z_index`, the [`Z_STEPS`] interior nodes after its start
    /// (infinity past the last), so the stepped search is one load.
    z_next: Vec<ZBin>,
    /// Whether the stepped search covers every bin (else binary search).
    z_stepped: bool,
}

/// Bins of the z-node index: a power of two, so `z * Z_BINS` and the bin
/// edges are exact in `f32`.
const Z_BINS: usize = 2048;

/// How many nodes past its bin's start a z lookup may have to step over;
/// the nodes of a table are checked against it when it is built.
const Z_STEPS: usize = 4;

/// One bin of the stepped z search: the nodes to compare z with.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(C, align(16))]
struct ZBin {
    next: [f32; Z_STEPS],
}

/// For bin `b` (z in `[b, b+1) / Z_BINS`), how many of the interior nodes
/// `z_nodes[1..=res-2]` lie below the bin's lower edge: the interval index
/// for any z in the bin is that count plus the number of the next
/// [`Z_STEPS`] nodes below z. Also returns whether `Z_STEPS` suffices for
/// every bin (it does for the smoothstep-spaced nodes of `rgb2spec_opt`,
/// whose densest bins, at the two ends, hold 4 nodes at resolution 64 with
/// 2048 bins; with 1024 they would hold 5).
fn build_z_index(z_nodes: &[f32]) -> (Vec<u16>, bool) {
    let interior = &z_nodes[1..z_nodes.len() - 1];
    let mut ok = true;
    let index = (0..Z_BINS)
        .map(|b| {
            let lo = b as f32 / Z_BINS as f32;
            let hi = (b + 1) as f32 / Z_BINS as f32;
            let below = interior.partition_point(|&n| n < lo);
            let inside = interior.iter().filter(|&&n| n >= lo && (n < hi || b == Z_BINS - 1)).count();
            ok &= inside <= Z_STEPS;
            below as u16
        })
        .collect();
    (index, ok)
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
        let coeffs = coeffs.chunks_exact(3).map(|c| Vec4::new(c[0], c[1], c[2], 0.0)).collect();
        Some(Self::assemble(gamut, res, z_nodes, coeffs))
    }

    fn assemble(gamut: Rgb2SpecGamut, res: usize, z_nodes: Vec<f32>, coeffs: Vec<Vec4>) -> Self {
        let (z_index, z_stepped) = build_z_index(&z_nodes);
        let interior = &z_nodes[1..res - 1];
        let z_next = z_index
            .iter()
            .map(|&start| ZBin {
                next: std::array::from_fn(|j| {
                    interior.get(start as usize + j).copied().unwrap_or(f32::INFINITY)
                }),
            })
            .collect();
        let inv_dz = z_nodes
            .windows(2)
            .map(|w| if w[1] > w[0] { 1.0 / (w[1] - w[0]) } else { 0.0 })
            .collect();
        let scale = (res - 1) as f32;
        let stride_c = res * res * res;
        let entry = std::mem::size_of::<Vec4>();
        RgbToSpectrumTable {
            gamut,
            res,
            z_nodes,
            coeffs,
            inv_dz,
            scale,
            stride_c,
            last_cell: (res - 2) as f32,
            step_y: res * entry,
            step_z: res * res * entry,
            step_yz: (res * res + res) * entry,
            z_index,
            z_next,
            z_stepped,
        }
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
        self.coeffs.get(((maxc * r + z) * r + y) * r + x).map(|c| [c.x, c.y, c.z])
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
            for v in [c.x, c.y, c.z] {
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
            coeffs.push(Vec4::new(c[0], c[1], c[2], 0.0));
        }
        Ok(Self::assemble(gamut, res, z_nodes, coeffs))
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
        if self.z_stepped {
            // z in [0, 1], so the product is in [0, Z_BINS] (NaN converts
            // to 0). The Z_STEPS comparisons are independent loads, not a
            // chain of dependent ones as in a binary search.
            // The float clamp (NaN to 0) makes the conversion exact.
            let zb = z * Z_BINS as f32;
            let zb = if zb > 0.0 { zb } else { 0.0 };
            let zb = if zb < (Z_BINS - 1) as f32 { zb } else { (Z_BINS - 1) as f32 };
            // SAFETY: zb is finite and in [0, Z_BINS - 1].
            let bin = unsafe { zb.to_int_unchecked::<u32>() } as usize;
            debug_assert!(self.z_index.len() == Z_BINS && self.z_next.len() == Z_BINS);
            // SAFETY: `z_index` and `z_next` have Z_BINS entries (built in
            // `assemble`); each start is at most res - 2 (a count of the
            // res - 2 interior nodes).
            let steps: usize = unsafe {
                let start = *self.z_index.get_unchecked(bin) as usize;
                let n = Vec4::from_array(self.z_next.get_unchecked(bin).next);
                start + n.cmplt(Vec4::splat(z)).bitmask().count_ones() as usize
            };
            return steps.min(last);
        }
        // Branch-free binary search over the interior nodes.
        let n = &self.z_nodes;
        let mut size = self.res as isize - 2;
        let mut first: isize = 1;
        while size > 0 {
            let half = size >> 1;
            let middle = first + half;
            let below = n.get(middle as usize).is_some_and(|&v| v < z);
            first = if below { middle + 1 } else { first };
            size = if below { size - (half + 1) } else { half };
        }
        (first - 1).clamp(0, self.res as isize - 2) as usize
    }

    /// The sigmoid polynomial for `rgb` (pbrt-v4 `RGBToSpectrumTable::operator()`):
    /// uniform RGB gives the constant sigmoid exactly; otherwise the largest
    /// component picks the slice and trilinear interpolation runs over the
    /// other two components (relative to the largest) and the brightness
    /// nodes. Components are clamped to [0, 1] (NaN to 0) instead of pbrt-v4's
    /// debug assertion, so the lookup never panics.
    ///
    /// Faster than pbrt-v4's own (`scripts/bench`): one division instead of
    /// four (`x` and `y` use `(res-1)/z`, which differs from pbrt-v4's
    /// `x·(res-1)/z` by at most an ulp; `dz` uses the stored reciprocal
    /// interval widths), the z interval from a bin index instead of a binary
    /// search, clamps that are one `max` and one `min` instruction, the
    /// corners addressed by precomputed byte offsets, and the eight corners
    /// interpolated as 4-lane vectors.
    #[inline]
    pub fn eval(&self, rgb: [f32; 3]) -> RgbSigmoidPolynomial {
        // As written, a max and a min instruction (NaN to 0).
        let c = |v: f32| {
            let v = if v > 0.0 { v } else { 0.0 };
            if v < 1.0 { v } else { 1.0 }
        };
        let (r, g, b) = (c(rgb[0]), c(rgb[1]), c(rgb[2]));
        if r == g && g == b {
            return RgbSigmoidPolynomial::new(0.0, 0.0, (r - 0.5) / (r * (1.0 - r)).sqrt());
        }
        // pbrt-v4's choice, ties included: r if r > g and r > b; else g if
        // g > b (and not r > g); else b. Then the other two in cyclic order,
        // selected by bit masks. `maxc` itself is left to a branch: with it
        // predicted, the corner loads start before the comparisons finish,
        // and measured (`scripts/bench`), two branch-free formulations were
        // twice as slow even on random colours, where it often mispredicts.
        let maxc: usize = if r > g { if r > b { 0 } else { 2 } } else if g > b { 1 } else { 2 };
        let m = |c: usize| ((maxc == c) as u32).wrapping_neg();
        let (m0, m1, m2) = (m(0), m(1), m(2));
        let pick = |a: f32, b: f32, c: f32| {
            f32::from_bits((a.to_bits() & m0) | (b.to_bits() & m1) | (c.to_bits() & m2))
        };
        // The largest component is the maximum whichever index the ties
        // pick; only the order of the other two depends on `maxc`. (The
        // components are not NaN here, so these are plain `max` operations.)
        let z = if r > g { r } else { g };
        let z = if z > b { z } else { b };
        let (u, v) = (pick(g, b, r), pick(b, r, g));
        let k = self.scale / z;
        // x, y are in [0, res - 1] (z > 0 is the largest component); the
        // float clamp (NaN to 0) keeps the cells in [0, res - 2] whatever
        // happens to x and y, so the conversions need no saturation.
        let x = u * k;
        let y = v * k;
        let cell = |t: f32| {
            let t = if t > 0.0 { t } else { 0.0 };
            let t = if t < self.last_cell { t } else { self.last_cell };
            // SAFETY: t is finite and in [0, res - 2].
            unsafe { t.to_int_unchecked::<u32>() }
        };
        let (xi, yi) = (cell(x), cell(y));
        let zi = self.z_interval(z);
        let dx = x - xi as f32;
        let dy = y - yi as f32;
        // Independent products, not a Horner chain that waits on zi.
        let base = maxc * self.stride_c + zi * (self.res * self.res) + yi as usize * self.res + xi as usize;
        debug_assert!(zi <= self.res - 2 && base + self.step_yz / 16 + 1 < self.coeffs.len());
        // SAFETY: maxc <= 2 and xi, yi, zi <= res - 2, so the farthest corner,
        // base + res² + res + 1, is at most 3·res³ - 1, and `coeffs` has
        // 3·res³ entries, `z_nodes` res and `inv_dz` res - 1 (checked when
        // the table was built: `from_parts`, `from_bytes`). The corners are
        // addressed in bytes from the first, so each load is one instruction.
        let (z0, idz, corner) = unsafe {
            let p = self.coeffs.as_ptr().add(base) as *const u8;
            let e = std::mem::size_of::<Vec4>();
            let co = |o: usize| *(p.add(o) as *const Vec4);
            (
                *self.z_nodes.get_unchecked(zi),
                *self.inv_dz.get_unchecked(zi),
                [
                    co(0),
                    co(e),
                    co(self.step_y),
                    co(self.step_y + e),
                    co(self.step_z),
                    co(self.step_z + e),
                    co(self.step_yz),
                    co(self.step_yz + e),
                ],
            )
        };
        let dz = (z - z0) * idz;
        // The eight trilinear weights are ready before the corners arrive,
        // so the interpolation after the loads is one multiply and an adder
        // tree rather than three dependent lerps.
        let (ex, ey, ez) = (1.0 - dx, 1.0 - dy, 1.0 - dz);
        let (w00, w10, w01, w11) = (ex * ey, dx * ey, ex * dy, dx * dy);
        let lo = (corner[0] * w00 + corner[1] * w10) + (corner[2] * w01 + corner[3] * w11);
        let hi = (corner[4] * w00 + corner[5] * w10) + (corner[6] * w01 + corner[7] * w11);
        let out = lo * ez + hi * dz;
        RgbSigmoidPolynomial::new(out.x, out.y, out.z)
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
