//! Colour encodings of 8-bit and float image values (pbrt-v4 `util/color.h/.cpp`:
//! `ColorEncoding`, `LinearColorEncoding`, `sRGBColorEncoding`,
//! `GammaColorEncoding`, `LinearToSRGB`, `SRGBToLinear`, `SRGB8ToLinear`;
//! spec §3.12), and their lookup by the names scene files and images use.
//!
//! Deviation: pbrt-v4 evaluates the sRGB curves with minimax rational
//! approximations; here they are the exact IEC 61966-2-1 piecewise curves
//! (the two agree to about 1e-6). The 8-bit decode is a 256-entry table of
//! the exact curve at `i/255`, which is what pbrt-v4's `SRGBToLinearLUT`
//! tabulates.

use std::collections::HashMap;
use std::sync::{Mutex, OnceLock};

/// The transfer function `v ↦ linear` of an image channel (pbrt-v4
/// `ColorEncoding`). Cheap to copy; gamma encodings are interned per gamma.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ColorEncoding {
    Linear,
    Srgb,
    Gamma(&'static GammaColorEncoding),
}

/// Why [`ColorEncoding::from_name`] failed; the texts are pbrt-v4's.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum ColorEncodingError {
    #[error("{0}: expected \"gamma <value>\" for color encoding")]
    Syntax(String),
    #[error("{0}: unable to parse gamma value")]
    BadGamma(String),
}

/// A power-law encoding: `linear = v^gamma`, with pbrt-v4's tables for 8-bit
/// values (`applyLUT` of 256 decodes, `inverseLUT` of 1024 encodes).
#[derive(Debug, PartialEq)]
pub struct GammaColorEncoding {
    gamma: f32,
    apply: [f32; 256],
    inverse: [u8; 1024],
}

impl GammaColorEncoding {
    fn new(gamma: f32) -> Self {
        let mut apply = [0.0f32; 256];
        for (i, a) in apply.iter_mut().enumerate() {
            *a = (i as f32 / 255.0).powf(gamma);
        }
        let mut inverse = [0u8; 1024];
        let n = (inverse.len() - 1) as f32;
        for (i, v) in inverse.iter_mut().enumerate() {
            let e = 255.0 * (i as f32 / n).powf(1.0 / gamma) + 0.5;
            // Clamped to [0, 255], then truncated as pbrt-v4's float-to-u8 store.
            *v = e.clamp(0.0, 255.0) as u8;
        }
        GammaColorEncoding {
            gamma,
            apply,
            inverse,
        }
    }

    pub fn gamma(&self) -> f32 {
        self.gamma
    }
}

/// The interned encoding for `gamma` (pbrt-v4 caches one per value).
fn gamma_encoding(gamma: f32) -> &'static GammaColorEncoding {
    static CACHE: OnceLock<Mutex<HashMap<u32, &'static GammaColorEncoding>>> = OnceLock::new();
    let mut cache = CACHE
        .get_or_init(|| Mutex::new(HashMap::new()))
        .lock()
        .unwrap_or_else(|e| e.into_inner());
    cache
        .entry(gamma.to_bits())
        .or_insert_with(|| Box::leak(Box::new(GammaColorEncoding::new(gamma))))
}

/// The longest leading part of `s` that is a decimal number, as C's `atof`
/// reads it; 0 when there is none. (`inf`/`nan` and hexadecimal are not read.)
fn atof(s: &str) -> f32 {
    let s = s.trim_start();
    let end = s
        .find(|c: char| !(c.is_ascii_digit() || matches!(c, '+' | '-' | '.' | 'e' | 'E')))
        .unwrap_or(s.len());
    let cand = &s[..end];
    if let Ok(v) = cand.parse::<f32>() {
        return v;
    }
    // A malformed tail ("2.4e", "1-2"): the longest prefix that parses, with
    // the search bounded so that a huge token stays cheap.
    (1..cand.len().min(64))
        .rev()
        .find_map(|n| cand[..n].parse::<f32>().ok())
        .unwrap_or(0.0)
}

impl ColorEncoding {
    /// The encoding called `name` as pbrt-v4's `ColorEncoding::Get` reads it:
    /// exactly `linear` or `sRGB` (case matters), or `gamma <value>` (two
    /// whitespace-separated words, the value read like `atof` and non-zero).
    pub fn from_name(name: &str) -> Result<ColorEncoding, ColorEncodingError> {
        match name {
            "linear" => return Ok(ColorEncoding::Linear),
            "sRGB" => return Ok(ColorEncoding::Srgb),
            _ => {}
        }
        let params: Vec<&str> = name.split_whitespace().collect();
        if params.len() != 2 || params[0] != "gamma" {
            return Err(ColorEncodingError::Syntax(name.to_string()));
        }
        let gamma = atof(params[1]);
        // NaN is also refused (pbrt-v4 would accept "nan").
        if gamma == 0.0 || gamma.is_nan() {
            return Err(ColorEncodingError::BadGamma(params[1].to_string()));
        }
        Ok(ColorEncoding::gamma(gamma))
    }

    /// The (interned) power-law encoding with exponent `gamma`.
    pub fn gamma(gamma: f32) -> ColorEncoding {
        ColorEncoding::Gamma(gamma_encoding(gamma))
    }

    /// The name [`from_name`](Self::from_name) accepts for this encoding.
    pub fn name(&self) -> String {
        match self {
            ColorEncoding::Linear => "linear".to_string(),
            ColorEncoding::Srgb => "sRGB".to_string(),
            ColorEncoding::Gamma(g) => format!("gamma {}", g.gamma),
        }
    }

    /// One encoded float to linear (pbrt-v4 `ToFloatLinear`).
    pub fn to_float_linear(&self, v: f32) -> f32 {
        match self {
            ColorEncoding::Linear => v,
            ColorEncoding::Srgb => srgb_to_linear(v),
            ColorEncoding::Gamma(g) => v.powf(g.gamma),
        }
    }

    /// One 8-bit value to linear: `v/255` for linear, the tables for sRGB
    /// and gamma (pbrt-v4 `ToLinear`).
    pub fn to_linear_u8(&self, v: u8) -> f32 {
        match self {
            ColorEncoding::Linear => v as f32 / 255.0,
            ColorEncoding::Srgb => srgb8_to_linear(v),
            ColorEncoding::Gamma(g) => g.apply[v as usize],
        }
    }

    /// One linear value to 8 bits (pbrt-v4 `FromLinear`): linear is
    /// `clamp(255·v + ½)` truncated, sRGB is [`linear_to_srgb8`] without
    /// dither, gamma reads its 1024-entry table at `clamp(1023·v)`
    /// truncated. NaN gives 0.
    pub fn from_linear_u8(&self, v: f32) -> u8 {
        match self {
            ColorEncoding::Linear => (v * 255.0 + 0.5).clamp(0.0, 255.0) as u8,
            ColorEncoding::Srgb => linear_to_srgb8(v, 0.0),
            ColorEncoding::Gamma(g) => {
                let n = (g.inverse.len() - 1) as f32;
                g.inverse[(v * n).clamp(0.0, n) as usize]
            }
        }
    }

    /// [`to_linear_u8`](Self::to_linear_u8) over a slice; `vout` takes
    /// `min(vin.len(), vout.len())` values.
    pub fn to_linear(&self, vin: &[u8], vout: &mut [f32]) {
        for (o, &i) in vout.iter_mut().zip(vin) {
            *o = self.to_linear_u8(i);
        }
    }

    /// [`from_linear_u8`](Self::from_linear_u8) over a slice; `vout` takes
    /// `min(vin.len(), vout.len())` values.
    pub fn from_linear(&self, vin: &[f32], vout: &mut [u8]) {
        for (o, &i) in vout.iter_mut().zip(vin) {
            *o = self.from_linear_u8(i);
        }
    }
}

impl std::fmt::Display for ColorEncoding {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.name())
    }
}

/// The sRGB encoding curve (IEC 61966-2-1): `12.92·v` up to 0.0031308,
/// else `1.055·v^(1/2.4) − 0.055`. Computed in f64.
pub fn linear_to_srgb(v: f32) -> f32 {
    if v <= 0.003_130_8 {
        return 12.92 * v;
    }
    (1.055 * (v as f64).powf(1.0 / 2.4) - 0.055) as f32
}

/// The inverse of [`linear_to_srgb`]: `v/12.92` up to 0.04045, else
/// `((v + 0.055)/1.055)^2.4`. Computed in f64.
pub fn srgb_to_linear(v: f32) -> f32 {
    if v <= 0.040_45 {
        return v / 12.92;
    }
    ((v as f64 + 0.055) / 1.055).powf(2.4) as f32
}

/// Linear to 8-bit sRGB (pbrt-v4 `LinearToSRGB8`): 0 for v ≤ 0, 255 for
/// v ≥ 1, else `round(255·linear_to_srgb(v) + dither)` clamped.
pub fn linear_to_srgb8(v: f32, dither: f32) -> u8 {
    if v <= 0.0 {
        return 0;
    }
    if v >= 1.0 {
        return 255;
    }
    (255.0 * linear_to_srgb(v) + dither)
        .round()
        .clamp(0.0, 255.0) as u8
}

/// 8-bit sRGB to linear through a 256-entry table of
/// `srgb_to_linear(i/255)` (pbrt-v4 `SRGB8ToLinear`).
pub fn srgb8_to_linear(v: u8) -> f32 {
    static LUT: OnceLock<[f32; 256]> = OnceLock::new();
    let lut = LUT.get_or_init(|| {
        let mut t = [0.0f32; 256];
        for (i, e) in t.iter_mut().enumerate() {
            let s = i as f64 / 255.0;
            *e = if s <= 0.040_45 {
                s / 12.92
            } else {
                ((s + 0.055) / 1.055).powf(2.4)
            } as f32;
        }
        t
    });
    lut[v as usize]
}
