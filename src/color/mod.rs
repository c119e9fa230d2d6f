//! Colour: the named RGB colour spaces. The spectral issue (#3) adds
//! primaries, matrices and the RGB-to-spectrum tables; the scene layer only
//! needs to know which space an `rgb` value was given in.

/// The colour spaces the `ColorSpace` directive names (spec §3.12).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub enum NamedColorSpace {
    #[default]
    Srgb,
    DciP3,
    Rec2020,
    Aces2065_1,
}

impl NamedColorSpace {
    /// Lookup by the names pbrt-v4 accepts, case-insensitively.
    pub fn from_name(name: &str) -> Option<NamedColorSpace> {
        match name.to_ascii_lowercase().as_str() {
            "srgb" => Some(NamedColorSpace::Srgb),
            "dci-p3" => Some(NamedColorSpace::DciP3),
            "rec2020" => Some(NamedColorSpace::Rec2020),
            "aces2065-1" => Some(NamedColorSpace::Aces2065_1),
            _ => None,
        }
    }

    /// The canonical name, as `ColorSpace` takes it.
    pub fn name(self) -> &'static str {
        match self {
            NamedColorSpace::Srgb => "srgb",
            NamedColorSpace::DciP3 => "dci-p3",
            NamedColorSpace::Rec2020 => "rec2020",
            NamedColorSpace::Aces2065_1 => "aces2065-1",
        }
    }
}
