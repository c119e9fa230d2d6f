//! The CIE 1931 2° colour-matching functions x̄, ȳ, z̄ at 1 nm over
//! 360–830 nm, from `data/spectra/cie1931.txt` (CIE 15:2004 via pbrt-v4
//! `util/spectrum.cpp`), parsed once at first use into densely sampled
//! spectra (pbrt-v4 `Spectra::X/Y/Z`), and the CIE daylight basis S0/S1/S2.

use std::sync::OnceLock;

use super::data::parse_columns;
use super::DenselySampledSpectrum;

pub use super::{CIE_Y_INTEGRAL, LAMBDA_MAX, LAMBDA_MIN};

const CIE1931: &str = include_str!("../../data/spectra/cie1931.txt");
const DAYLIGHT: &str = include_str!("../../data/spectra/cie_daylight_basis.txt");

struct Cie {
    x: DenselySampledSpectrum,
    y: DenselySampledSpectrum,
    z: DenselySampledSpectrum,
}

fn cie() -> &'static Cie {
    static CIE: OnceLock<Cie> = OnceLock::new();
    CIE.get_or_init(|| {
        let cols = parse_columns(CIE1931, 4, "cie1931.txt");
        // The table is exactly one sample per nm from 360 to 830, so the
        // columns are already the densely sampled values.
        assert_eq!(cols[0].len(), (LAMBDA_MAX - LAMBDA_MIN) as usize + 1);
        for (i, &l) in cols[0].iter().enumerate() {
            assert_eq!(l, LAMBDA_MIN + i as f32, "cie1931.txt: wavelength grid");
        }
        let dense =
            |v: &Vec<f32>| DenselySampledSpectrum::from_values(LAMBDA_MIN as i32, v.clone());
        Cie {
            x: dense(&cols[1]),
            y: dense(&cols[2]),
            z: dense(&cols[3]),
        }
    })
}

/// x̄ (pbrt-v4 `Spectra::X()`).
pub fn x() -> &'static DenselySampledSpectrum {
    &cie().x
}

/// ȳ, the luminous efficiency function (pbrt-v4 `Spectra::Y()`).
pub fn y() -> &'static DenselySampledSpectrum {
    &cie().y
}

/// z̄ (pbrt-v4 `Spectra::Z()`).
pub fn z() -> &'static DenselySampledSpectrum {
    &cie().z
}

/// The CIE daylight basis: wavelengths (300–830 nm at 5 nm) and S0, S1, S2.
pub struct DaylightBasis {
    pub lambda: Vec<f32>,
    pub s0: Vec<f32>,
    pub s1: Vec<f32>,
    pub s2: Vec<f32>,
}

pub fn daylight_basis() -> &'static DaylightBasis {
    static BASIS: OnceLock<DaylightBasis> = OnceLock::new();
    BASIS.get_or_init(|| {
        let mut c = parse_columns(DAYLIGHT, 4, "cie_daylight_basis.txt").into_iter();
        let mut next = || c.next().unwrap_or_default();
        DaylightBasis {
            lambda: next(),
            s0: next(),
            s1: next(),
            s2: next(),
        }
    })
}
