//! RGB colour spaces (pbrt-v4 `util/colorspace.h/.cpp`, book section 4.6.3;
//! spec §3.12): [`RgbColorSpace`] with its primaries, a white point computed
//! from its illuminant spectrum, the XYZ↔RGB matrices, the four standard
//! spaces and their lookup by name; plus the small colour maths they need:
//! the 3×3 [`SquareMatrix3`] and xy chromaticity helpers.
//!
//! RGB and XYZ values are plain `[f32; 3]`, as in `crate::spectrum`.
//!
//! The RGB-to-spectrum coefficient table of a space is an attachable slot:
//! the standard spaces are created without one, and the renderer attaches
//! the tables of the spaces a scene uses with
//! [`RgbColorSpace::load_rgb_to_spectrum_table`] (from the table cache,
//! generated there on first use) or any table with
//! [`RgbColorSpace::set_rgb_to_spectrum_table`]. Until then
//! [`RgbColorSpace::to_rgb_coeffs`] and the spectrum constructors return
//! `None`: loading is explicit, because generating a missing table takes
//! seconds.

use std::sync::{Arc, OnceLock};

use super::rgb2spec::{Rgb2SpecGamut, RgbSigmoidPolynomial, RgbToSpectrumTable};
use super::NamedColorSpace;
use crate::spectrum::{
    named, spectrum_to_xyz, DenselySampledSpectrum, RgbAlbedoSpectrum, RgbIlluminantSpectrum,
    RgbUnboundedSpectrum, SampledSpectrum, SampledWavelengths,
};

/// A row-major 3×3 matrix (pbrt-v4 `SquareMatrix<3>`): `m[i][j]` is row `i`,
/// column `j`, and it multiplies column vectors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SquareMatrix3 {
    pub m: [[f32; 3]; 3],
}

impl Default for SquareMatrix3 {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl SquareMatrix3 {
    pub const IDENTITY: SquareMatrix3 = SquareMatrix3 {
        m: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
    };

    pub const fn new(m: [[f32; 3]; 3]) -> Self {
        SquareMatrix3 { m }
    }

    pub fn diag(d: [f32; 3]) -> Self {
        SquareMatrix3 {
            m: [[d[0], 0.0, 0.0], [0.0, d[1], 0.0], [0.0, 0.0, d[2]]],
        }
    }

    pub fn is_identity(&self) -> bool {
        *self == Self::IDENTITY
    }

    pub fn transpose(&self) -> Self {
        let m = &self.m;
        SquareMatrix3 {
            m: [
                [m[0][0], m[1][0], m[2][0]],
                [m[0][1], m[1][1], m[2][1]],
                [m[0][2], m[1][2], m[2][2]],
            ],
        }
    }

    /// `self · v`, accumulated in f64.
    pub fn mul_vec(&self, v: [f32; 3]) -> [f32; 3] {
        let row = |r: &[f32; 3]| {
            (r[0] as f64 * v[0] as f64 + r[1] as f64 * v[1] as f64 + r[2] as f64 * v[2] as f64)
                as f32
        };
        [row(&self.m[0]), row(&self.m[1]), row(&self.m[2])]
    }

    /// The inverse, computed in f64 from the cofactors; `None` when the
    /// matrix is singular (or not finite).
    pub fn inverse(&self) -> Option<SquareMatrix3> {
        inverse64(&to_f64(self)).map(|m| from_f64(&m))
    }
}

/// The matrix product, accumulated in f64.
impl std::ops::Mul for SquareMatrix3 {
    type Output = SquareMatrix3;
    fn mul(self, o: SquareMatrix3) -> SquareMatrix3 {
        from_f64(&mul64(&to_f64(&self), &to_f64(&o)))
    }
}

type M64 = [[f64; 3]; 3];

fn to_f64(a: &SquareMatrix3) -> M64 {
    a.m.map(|r| r.map(|v| v as f64))
}

fn from_f64(a: &M64) -> SquareMatrix3 {
    SquareMatrix3 {
        m: a.map(|r| r.map(|v| v as f32)),
    }
}

fn mul64(a: &M64, b: &M64) -> M64 {
    let mut r = [[0.0; 3]; 3];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            *v = (0..3).map(|k| a[i][k] * b[k][j]).sum();
        }
    }
    r
}

fn mul_vec64(a: &M64, v: [f64; 3]) -> [f64; 3] {
    a.map(|r| r[0] * v[0] + r[1] * v[1] + r[2] * v[2])
}

fn inverse64(a: &M64) -> Option<M64> {
    let c = |i: usize, j: usize| {
        let (i1, i2) = ((i + 1) % 3, (i + 2) % 3);
        let (j1, j2) = ((j + 1) % 3, (j + 2) % 3);
        a[i1][j1] * a[i2][j2] - a[i1][j2] * a[i2][j1]
    };
    let det = a[0][0] * c(0, 0) + a[0][1] * c(0, 1) + a[0][2] * c(0, 2);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let mut r = [[0.0; 3]; 3];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, v) in row.iter_mut().enumerate() {
            // The inverse is the transposed cofactor matrix over det.
            *v = c(j, i) / det;
        }
    }
    Some(r)
}

/// XYZ with luminance `y_lum` from chromaticity `xy` (pbrt-v4
/// `XYZ::FromxyY`); zero when `xy[1]` is 0.
pub fn xyz_from_xyy(xy: [f32; 2], y_lum: f32) -> [f32; 3] {
    if xy[1] == 0.0 {
        return [0.0; 3];
    }
    [
        xy[0] * y_lum / xy[1],
        y_lum,
        (1.0 - xy[0] - xy[1]) * y_lum / xy[1],
    ]
}

/// The chromaticity `(x, y) = (X, Y) / (X + Y + Z)` (pbrt-v4 `XYZ::xy`).
pub fn xyz_to_xy(xyz: [f32; 3]) -> [f32; 2] {
    let s = xyz[0] as f64 + xyz[1] as f64 + xyz[2] as f64;
    [(xyz[0] as f64 / s) as f32, (xyz[1] as f64 / s) as f32]
}

fn xyz_from_xyy64(xy: [f32; 2]) -> [f64; 3] {
    let (x, y) = (xy[0] as f64, xy[1] as f64);
    if y == 0.0 {
        return [0.0; 3];
    }
    [x / y, 1.0, (1.0 - x - y) / y]
}

/// An RGB colour space: primaries, white, the matrices between RGB and XYZ,
/// and (once attached) its RGB-to-spectrum table (pbrt-v4 `RGBColorSpace`).
#[derive(Debug)]
pub struct RgbColorSpace {
    /// Chromaticities of the red, green and blue primaries.
    pub r: [f32; 2],
    pub g: [f32; 2],
    pub b: [f32; 2],
    /// The white point's chromaticity, computed from `illuminant`.
    pub w: [f32; 2],
    /// The illuminant spectrum, as pbrt-v4 normalises it (luminance Y = 1
    /// for the named illuminants), so RGB (1, 1, 1) has XYZ equal to
    /// `spectrum_to_xyz(illuminant)`.
    pub illuminant: Arc<DenselySampledSpectrum>,
    pub xyz_from_rgb: SquareMatrix3,
    pub rgb_from_xyz: SquareMatrix3,
    named: Option<NamedColorSpace>,
    table: OnceLock<&'static RgbToSpectrumTable>,
}

/// Why a colour space could not be built.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ColorSpaceError {
    #[error(
        "colour space primaries or white point are degenerate: the RGB-to-XYZ matrix is singular"
    )]
    Singular,
}

impl RgbColorSpace {
    /// The space with primaries `r`, `g`, `b` (xy) and white the chromaticity
    /// of `illuminant`. As pbrt-v4's constructor does: with W the XYZ of the
    /// illuminant and P the matrix whose columns are the primaries' XYZ at
    /// Y = 1, the columns are scaled by `C = P⁻¹·W` so that RGB (1, 1, 1)
    /// maps to W; `xyz_from_rgb = P·diag(C)` and `rgb_from_xyz` its inverse.
    /// Computed in f64 and stored in f32.
    pub fn new(
        r: [f32; 2],
        g: [f32; 2],
        b: [f32; 2],
        illuminant: &impl crate::spectrum::SpectrumFn,
        table: Option<&'static RgbToSpectrumTable>,
    ) -> Result<RgbColorSpace, ColorSpaceError> {
        let illuminant = Arc::new(DenselySampledSpectrum::from_spectrum(illuminant));
        Self::build(r, g, b, illuminant, table, None)
    }

    fn build(
        r: [f32; 2],
        g: [f32; 2],
        b: [f32; 2],
        illuminant: Arc<DenselySampledSpectrum>,
        table: Option<&'static RgbToSpectrumTable>,
        named: Option<NamedColorSpace>,
    ) -> Result<RgbColorSpace, ColorSpaceError> {
        let wxyz = spectrum_to_xyz(&*illuminant);
        let w = xyz_to_xy(wxyz);
        let wv = wxyz.map(|v| v as f64);
        let (pr, pg, pb) = (xyz_from_xyy64(r), xyz_from_xyy64(g), xyz_from_xyy64(b));
        let p: M64 = [
            [pr[0], pg[0], pb[0]],
            [pr[1], pg[1], pb[1]],
            [pr[2], pg[2], pb[2]],
        ];
        let c = mul_vec64(&inverse64(&p).ok_or(ColorSpaceError::Singular)?, wv);
        let xyz_from_rgb = mul64(&p, &[[c[0], 0.0, 0.0], [0.0, c[1], 0.0], [0.0, 0.0, c[2]]]);
        let rgb_from_xyz = inverse64(&xyz_from_rgb).ok_or(ColorSpaceError::Singular)?;
        let slot = OnceLock::new();
        if let Some(t) = table {
            let _ = slot.set(t);
        }
        Ok(RgbColorSpace {
            r,
            g,
            b,
            w,
            illuminant,
            xyz_from_rgb: from_f64(&xyz_from_rgb),
            rgb_from_xyz: from_f64(&rgb_from_xyz),
            named,
            table: slot,
        })
    }

    fn standard(n: NamedColorSpace) -> RgbColorSpace {
        // Primaries and illuminants of pbrt-v4 `RGBColorSpace::Init`.
        let (r, g, b, illum) = match n {
            // ITU-R BT.709
            NamedColorSpace::Srgb => ([0.64, 0.33], [0.3, 0.6], [0.15, 0.06], "stdillum-D65"),
            // P3-D65 (display), SMPTE EG 432-1
            NamedColorSpace::DciP3 => ([0.68, 0.32], [0.265, 0.69], [0.15, 0.06], "stdillum-D65"),
            // ITU-R BT.2020
            NamedColorSpace::Rec2020 => (
                [0.708, 0.292],
                [0.17, 0.797],
                [0.131, 0.046],
                "stdillum-D65",
            ),
            // SMPTE ST 2065-1 (ACES AP0)
            NamedColorSpace::Aces2065_1 => (
                [0.7347, 0.2653],
                [0.0, 1.0],
                [0.0001, -0.077],
                "illum-acesD60",
            ),
        };
        let spd = named::get(illum)
            .unwrap_or_else(|| panic!("named spectrum {illum} is missing from the built-in data"));
        let illuminant = Arc::new(DenselySampledSpectrum::from_spectrum(spd));
        Self::build(r, g, b, illuminant, None, Some(n))
            .unwrap_or_else(|e| panic!("standard colour space {}: {e}", n.name()))
    }

    /// The standard space `n`, built once at first use.
    pub fn named(n: NamedColorSpace) -> &'static RgbColorSpace {
        static SPACES: [OnceLock<RgbColorSpace>; 4] = [
            OnceLock::new(),
            OnceLock::new(),
            OnceLock::new(),
            OnceLock::new(),
        ];
        let i = match n {
            NamedColorSpace::Srgb => 0,
            NamedColorSpace::DciP3 => 1,
            NamedColorSpace::Rec2020 => 2,
            NamedColorSpace::Aces2065_1 => 3,
        };
        SPACES[i].get_or_init(|| Self::standard(n))
    }

    pub fn srgb() -> &'static RgbColorSpace {
        Self::named(NamedColorSpace::Srgb)
    }
    pub fn dci_p3() -> &'static RgbColorSpace {
        Self::named(NamedColorSpace::DciP3)
    }
    pub fn rec2020() -> &'static RgbColorSpace {
        Self::named(NamedColorSpace::Rec2020)
    }
    pub fn aces2065_1() -> &'static RgbColorSpace {
        Self::named(NamedColorSpace::Aces2065_1)
    }

    /// The standard space called `name` — `srgb`, `dci-p3`, `rec2020`,
    /// `aces2065-1`, in any case — or `None` (pbrt-v4 `RGBColorSpace::GetNamed`).
    pub fn get_named(name: &str) -> Option<&'static RgbColorSpace> {
        NamedColorSpace::from_name(name).map(Self::named)
    }

    /// The standard space whose primaries and white all match within a
    /// relative 1e-3 (pbrt-v4 `RGBColorSpace::Lookup`, used for EXR
    /// chromaticities), searched in pbrt-v4's order.
    pub fn lookup(
        r: [f32; 2],
        g: [f32; 2],
        b: [f32; 2],
        w: [f32; 2],
    ) -> Option<&'static RgbColorSpace> {
        let close1 = |a: f32, b: f32| a == b || ((a - b) / b).abs() < 1e-3;
        let close = |a: [f32; 2], b: [f32; 2]| close1(a[0], b[0]) && close1(a[1], b[1]);
        [
            NamedColorSpace::Aces2065_1,
            NamedColorSpace::DciP3,
            NamedColorSpace::Rec2020,
            NamedColorSpace::Srgb,
        ]
        .into_iter()
        .map(Self::named)
        .find(|cs| close(r, cs.r) && close(g, cs.g) && close(b, cs.b) && close(w, cs.w))
    }

    /// Which standard space this is, if it is one.
    pub fn named_space(&self) -> Option<NamedColorSpace> {
        self.named
    }

    /// The gamut of the coefficient table this space needs, for the
    /// standard spaces.
    pub fn table_gamut(&self) -> Option<Rgb2SpecGamut> {
        self.named.map(Rgb2SpecGamut::for_color_space)
    }

    /// Attaches the RGB-to-spectrum table, once. Fails (returning the table)
    /// if one is already attached, or if this is a standard space and the
    /// table was optimised for another gamut.
    pub fn set_rgb_to_spectrum_table(
        &self,
        table: &'static RgbToSpectrumTable,
    ) -> Result<(), &'static RgbToSpectrumTable> {
        if let Some(g) = self.table_gamut() {
            if table.gamut() != g {
                return Err(table);
            }
        }
        self.table.set(table)
    }

    /// Attaches and returns the renderer's table of a standard space (pbrt-v4
    /// builds them into the binary; we load them from
    /// [`rgb2spec::cache_dir`](super::rgb2spec::cache_dir), generating a
    /// missing one there, see ARCHITECTURE.md). Returns the table already
    /// attached if there is one. A space that is not one of the four
    /// standard ones has no table of its own: attach one with
    /// [`set_rgb_to_spectrum_table`](Self::set_rgb_to_spectrum_table).
    pub fn load_rgb_to_spectrum_table(&self) -> Result<&'static RgbToSpectrumTable, String> {
        if let Some(t) = self.rgb_to_spectrum_table() {
            return Ok(t);
        }
        let Some(n) = self.named else {
            return Err("this colour space has no standard RGB-to-spectrum table".into());
        };
        let t = RgbToSpectrumTable::for_color_space(n)?;
        // Another thread may have attached the same table meanwhile.
        let _ = self.table.set(t);
        self.rgb_to_spectrum_table().ok_or_else(|| "RGB-to-spectrum table not attached".into())
    }

    pub fn rgb_to_spectrum_table(&self) -> Option<&'static RgbToSpectrumTable> {
        self.table.get().copied()
    }

    /// The sigmoid polynomial for `rgb` (clamped to ≥ 0) from the attached
    /// table (pbrt-v4 `RGBColorSpace::ToRGBCoeffs`); `None` without a table.
    pub fn to_rgb_coeffs(&self, rgb: [f32; 3]) -> Option<RgbSigmoidPolynomial> {
        let t = self.rgb_to_spectrum_table()?;
        Some(t.eval(rgb.map(|c| if c > 0.0 { c } else { 0.0 })))
    }

    /// A reflectance spectrum for `rgb` in [0, 1]³; `None` without a table.
    pub fn albedo_spectrum(&self, rgb: [f32; 3]) -> Option<RgbAlbedoSpectrum> {
        let t = self.rgb_to_spectrum_table()?;
        Some(RgbAlbedoSpectrum::new(rgb, |c| t.eval(c)))
    }

    /// An unbounded spectrum for non-negative `rgb`; `None` without a table.
    pub fn unbounded_spectrum(&self, rgb: [f32; 3]) -> Option<RgbUnboundedSpectrum> {
        let t = self.rgb_to_spectrum_table()?;
        Some(RgbUnboundedSpectrum::new(rgb, |c| t.eval(c)))
    }

    /// An emission spectrum for `rgb` under this space's illuminant; `None`
    /// without a table.
    pub fn illuminant_spectrum(&self, rgb: [f32; 3]) -> Option<RgbIlluminantSpectrum> {
        let t = self.rgb_to_spectrum_table()?;
        Some(RgbIlluminantSpectrum::new(
            rgb,
            |c| t.eval(c),
            self.illuminant.clone(),
        ))
    }

    /// XYZ to RGB in this space (pbrt-v4 `ToRGB`).
    pub fn to_rgb(&self, xyz: [f32; 3]) -> [f32; 3] {
        self.rgb_from_xyz.mul_vec(xyz)
    }

    /// RGB in this space to XYZ (pbrt-v4 `ToXYZ`).
    pub fn to_xyz(&self, rgb: [f32; 3]) -> [f32; 3] {
        self.xyz_from_rgb.mul_vec(rgb)
    }

    /// The Y row of `xyz_from_rgb` (pbrt-v4 `LuminanceVector`).
    pub fn luminance_vector(&self) -> [f32; 3] {
        self.xyz_from_rgb.m[1]
    }

    /// The luminance Y of `rgb`.
    pub fn luminance(&self, rgb: [f32; 3]) -> f32 {
        self.to_xyz(rgb)[1]
    }

    /// RGB of sampled spectral values: their Monte Carlo XYZ estimate
    /// converted to this space (pbrt-v4 `SampledSpectrum::ToRGB`).
    pub fn sampled_to_rgb(&self, s: &SampledSpectrum, lambda: &SampledWavelengths) -> [f32; 3] {
        self.to_rgb(s.to_xyz(lambda))
    }
}

/// Equal primaries, white point and attached table, as pbrt-v4's `operator==`.
impl PartialEq for RgbColorSpace {
    fn eq(&self, o: &Self) -> bool {
        let same_table = match (self.rgb_to_spectrum_table(), o.rgb_to_spectrum_table()) {
            (None, None) => true,
            (Some(a), Some(b)) => std::ptr::eq(a, b),
            _ => false,
        };
        self.r == o.r && self.g == o.g && self.b == o.b && self.w == o.w && same_table
    }
}

impl From<NamedColorSpace> for &'static RgbColorSpace {
    fn from(n: NamedColorSpace) -> Self {
        RgbColorSpace::named(n)
    }
}

/// The matrix taking RGB in `from` to RGB in `to`: identity for the same
/// space, else `to.rgb_from_xyz · from.xyz_from_rgb` (pbrt-v4
/// `ConvertRGBColorSpace`).
pub fn convert_rgb_color_space(from: &RgbColorSpace, to: &RgbColorSpace) -> SquareMatrix3 {
    if from == to {
        return SquareMatrix3::IDENTITY;
    }
    to.rgb_from_xyz * from.xyz_from_rgb
}
