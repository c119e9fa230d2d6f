//! The named spectra of pbrt-v4 (`util/spectrum.cpp`, `Spectra::Init` and
//! `GetNamedSpectrum`; spec §3.13): glasses, metals' η and k, standard
//! illuminants (normalised to luminance Y = 1), camera sensor curves; plus
//! the 24 Macbeth ColorChecker reflectances pbrt-v4 keeps in `film.cpp`.
//! The data live in `data/spectra/*.txt` and are parsed once, at first use.

use std::collections::BTreeMap;
use std::sync::OnceLock;

use super::data::parse_groups;
use super::{PiecewiseLinearSpectrum, Spectrum};

const GLASSES: &str = include_str!("../../data/spectra/glasses.txt");
const METALS: &str = include_str!("../../data/spectra/metals.txt");
const ILLUMINANTS: &str = include_str!("../../data/spectra/illuminants.txt");
const CAMERAS: &str = include_str!("../../data/spectra/cameras.txt");
const MACBETH: &str = include_str!("../../data/spectra/macbeth.txt");

fn load(text: &str, file: &str, normalize: bool, out: &mut BTreeMap<String, Spectrum>) {
    for (name, samples) in parse_groups(text, file) {
        let s = PiecewiseLinearSpectrum::from_interleaved(&samples, normalize)
            .unwrap_or_else(|| panic!("{file}: [{name}] is not a valid spectrum"));
        out.insert(name, Spectrum::PiecewiseLinear(s));
    }
}

/// Name → spectrum, sorted by name (pbrt-v4 keeps a `std::map`, and
/// [`find_matching`] searches in that order).
fn table() -> &'static BTreeMap<String, Spectrum> {
    static TABLE: OnceLock<BTreeMap<String, Spectrum>> = OnceLock::new();
    TABLE.get_or_init(|| {
        let mut m = BTreeMap::new();
        load(GLASSES, "glasses.txt", false, &mut m);
        load(METALS, "metals.txt", false, &mut m);
        load(ILLUMINANTS, "illuminants.txt", true, &mut m);
        load(CAMERAS, "cameras.txt", false, &mut m);
        m
    })
}

/// The named spectrum `name` (e.g. `"stdillum-D65"`, `"metal-Au-eta"`,
/// `"glass-BK7"`, `"canon_eos_5d_r"`), or `None` (pbrt-v4 `GetNamedSpectrum`).
pub fn get(name: &str) -> Option<&'static Spectrum> {
    table().get(name)
}

/// Every name, sorted.
pub fn names() -> impl Iterator<Item = &'static str> {
    table().keys().map(String::as_str)
}

/// The first named spectrum (in name order) equal to `s` at pbrt-v4's 14
/// probe wavelengths, for printing a spectrum by name (pbrt-v4
/// `FindMatchingNamedSpectrum`).
pub fn find_matching(s: &Spectrum) -> Option<&'static str> {
    #[allow(clippy::excessive_precision)]
    const PROBES: [f32; 14] = [
        306.0, 360.932007, 380.0, 402.0, 455.0, 503.0, 579.0, 610.0, 660.0, 692.0, 702.0, 760.0,
        800.0, 860.0,
    ];
    table()
        .iter()
        .find(|(_, n)| PROBES.iter().all(|&l| n.eval(l) == s.eval(l)))
        .map(|(k, _)| k.as_str())
}

/// The 24 Macbeth ColorChecker swatch reflectances in chart order (1 = dark
/// skin … 24 = black 2), extended to the visible range like pbrt-v4's
/// `PixelSensor::swatchReflectances`.
pub fn swatch_reflectances() -> &'static [Spectrum] {
    static SWATCHES: OnceLock<Vec<Spectrum>> = OnceLock::new();
    SWATCHES.get_or_init(|| {
        parse_groups(MACBETH, "macbeth.txt")
            .into_iter()
            .map(|(name, samples)| {
                let s = PiecewiseLinearSpectrum::from_interleaved(&samples, false)
                    .unwrap_or_else(|| panic!("macbeth.txt: [{name}] is not a valid spectrum"));
                Spectrum::PiecewiseLinear(s)
            })
            .collect()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_pbrt_name_is_present() {
        let mut expected = vec![
            "glass-BK7",
            "glass-BAF10",
            "glass-FK51A",
            "glass-LASF9",
            "glass-F5",
            "glass-F10",
            "glass-F11",
            "stdillum-A",
            "stdillum-D50",
            "stdillum-D65",
            "illum-acesD60",
        ]
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>();
        for m in ["Ag", "Al", "Au", "Cu", "CuZn", "MgO", "TiO2"] {
            expected.push(format!("metal-{m}-eta"));
            expected.push(format!("metal-{m}-k"));
        }
        for i in 1..=12 {
            expected.push(format!("stdillum-F{i}"));
        }
        for c in [
            "canon_eos_100d",
            "canon_eos_1dx_mkii",
            "canon_eos_200d",
            "canon_eos_200d_mkii",
            "canon_eos_5d",
            "canon_eos_5d_mkii",
            "canon_eos_5d_mkiii",
            "canon_eos_5d_mkiv",
            "canon_eos_5ds",
            "canon_eos_m",
            "hasselblad_l1d_20c",
            "nikon_d810",
            "nikon_d850",
            "sony_ilce_6400",
            "sony_ilce_7m3",
            "sony_ilce_7rm3",
            "sony_ilce_9",
        ] {
            for ch in ["r", "g", "b"] {
                expected.push(format!("{c}_{ch}"));
            }
        }
        for n in &expected {
            assert!(get(n).is_some(), "{n} missing");
        }
        assert_eq!(names().count(), expected.len());
        assert!(get("stdillum-D66").is_none());
        assert_eq!(swatch_reflectances().len(), 24);
    }

    #[test]
    fn find_matching_names_a_named_spectrum() {
        assert_eq!(
            find_matching(get("metal-Cu-k").unwrap()),
            Some("metal-Cu-k")
        );
        assert_eq!(
            find_matching(&Spectrum::Constant(super::super::ConstantSpectrum::new(
                0.3
            ))),
            None
        );
    }
}
