//! Spectra from scene parameters: turns the [`SpectrumValue`] descriptions
//! the parameter dictionary returns into [`Spectrum`]s (pbrt-v4
//! `ParameterDictionary::GetOneSpectrum` / `GetSpectrumArray`, the part that
//! allocates spectra).
//!
//! - `rgb` becomes an RGB albedo, unbounded or illuminant spectrum in the
//!   parameter's colour space, by the requested [`SpectrumType`]; the colour
//!   space's RGB-to-spectrum table is loaded on first use.
//! - `blackbody` becomes a blackbody normalised to peak 1.
//! - `spectrum [λ v ...]` becomes a piecewise-linear spectrum.
//! - `spectrum "name"` is one of pbrt-v4's named spectra.
//! - `spectrum "file"` is read from the scene's search directory; files are
//!   read once per process (pbrt-v4 caches them the same way).

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

use crate::color::colorspace::RgbColorSpace;
use crate::color::NamedColorSpace;
use crate::scene::paramdict::{ParameterDictionary, SpectrumType, SpectrumValue};
use crate::scene::{Result, SceneError};
use crate::spectrum::{BlackbodySpectrum, PiecewiseLinearSpectrum, Spectrum};
use crate::util::error::{FileLoc, Reporter};
use crate::util::file::resolve_filename;

/// The colour space `cs` with its RGB-to-spectrum table loaded.
pub fn color_space_with_table(cs: NamedColorSpace, loc: Option<&FileLoc>) -> Result<&'static RgbColorSpace> {
    let space = RgbColorSpace::named(cs);
    space
        .load_rgb_to_spectrum_table()
        .map_err(|e| SceneError::new(loc, format!("{}: {}", cs.name(), e)))?;
    Ok(space)
}

/// The spectrum for an `rgb` value of type `ty` in colour space `cs`.
pub fn rgb_spectrum(rgb: [f32; 3], cs: NamedColorSpace, ty: SpectrumType, loc: Option<&FileLoc>) -> Result<Spectrum> {
    let space = color_space_with_table(cs, loc)?;
    let missing = || SceneError::new(loc, format!("{}: no RGB-to-spectrum table", cs.name()));
    Ok(match ty {
        SpectrumType::Albedo => Spectrum::RgbAlbedo(space.albedo_spectrum(rgb).ok_or_else(missing)?),
        SpectrumType::Unbounded => Spectrum::RgbUnbounded(space.unbounded_spectrum(rgb).ok_or_else(missing)?),
        SpectrumType::Illuminant => Spectrum::RgbIlluminant(space.illuminant_spectrum(rgb).ok_or_else(missing)?),
    })
}

fn file_cache() -> &'static Mutex<HashMap<PathBuf, Spectrum>> {
    static CACHE: OnceLock<Mutex<HashMap<PathBuf, Spectrum>>> = OnceLock::new();
    CACHE.get_or_init(|| Mutex::new(HashMap::new()))
}

/// A spectrum read from a file of λ/value pairs (resolved against
/// `search_dir`), cached by path.
pub fn spectrum_from_file(name: &Path, search_dir: Option<&Path>, loc: Option<&FileLoc>) -> Result<Spectrum> {
    let path = resolve_filename(search_dir, &name.to_string_lossy());
    if let Some(s) = file_cache().lock().map_err(|_| SceneError::new(loc, "spectrum cache poisoned"))?.get(&path) {
        return Ok(s.clone());
    }
    let s = crate::spectrum::read_spd_file(&path).map_err(|_| {
        SceneError::new(loc, format!("{}: unable to read valid spectrum file", name.display()))
    })?;
    let s = Spectrum::PiecewiseLinear(s);
    if let Ok(mut c) = file_cache().lock() {
        c.insert(path, s.clone());
    }
    Ok(s)
}

/// The spectrum a parameter value describes.
pub fn spectrum_from_value(
    value: &SpectrumValue,
    ty: SpectrumType,
    search_dir: Option<&Path>,
    loc: Option<&FileLoc>,
) -> Result<Spectrum> {
    match value {
        SpectrumValue::Rgb { rgb, color_space } => rgb_spectrum(*rgb, *color_space, ty, loc),
        SpectrumValue::Blackbody(t) => Ok(Spectrum::Blackbody(BlackbodySpectrum::new(*t))),
        SpectrumValue::PiecewiseLinear(pairs) => {
            let (l, v): (Vec<f32>, Vec<f32>) = pairs.iter().copied().unzip();
            PiecewiseLinearSpectrum::new(l, v)
                .map(Spectrum::PiecewiseLinear)
                .ok_or_else(|| SceneError::new(loc, "invalid piecewise-linear spectrum"))
        }
        SpectrumValue::Named(name) => crate::spectrum::named::get(name)
            .cloned()
            .ok_or_else(|| SceneError::new(loc, format!("{}: named spectrum not found.", name))),
        SpectrumValue::File(path) => spectrum_from_file(path, search_dir, loc),
    }
}

/// The one spectrum parameter `name` of `params`, as a [`Spectrum`] of type
/// `ty`, or `None` when the parameter is absent.
pub fn get_one_spectrum(
    params: &ParameterDictionary,
    name: &str,
    ty: SpectrumType,
    search_dir: Option<&Path>,
    reporter: &mut Reporter,
) -> Result<Option<Spectrum>> {
    match params.get_one_spectrum(name, ty, reporter)? {
        None => Ok(None),
        Some(v) => spectrum_from_value(&v, ty, search_dir, params.loc(name)).map(Some),
    }
}

/// Every value of the spectrum parameter `name` (empty when absent).
pub fn get_spectrum_array(
    params: &ParameterDictionary,
    name: &str,
    ty: SpectrumType,
    search_dir: Option<&Path>,
    reporter: &mut Reporter,
) -> Result<Vec<Spectrum>> {
    params
        .get_spectrum_array(name, ty, reporter)?
        .iter()
        .map(|v| spectrum_from_value(v, ty, search_dir, params.loc(name)))
        .collect()
}
