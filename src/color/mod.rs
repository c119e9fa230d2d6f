//! Colour (pbrt-v4 `util/color.*`, `util/colorspace.*`): RGB colour spaces
//! with their primaries, white points and matrices, colour encodings, white
//! balance, and the RGB-to-spectrum coefficient tables. The scene layer only
//! needs [`NamedColorSpace`]: which space an `rgb` value was given in.

pub mod rgb2spec;
pub mod rgb2spec_cie;
pub mod colorspace;
pub mod encoding;
pub mod white_balance;

pub use colorspace::{convert_rgb_color_space, RgbColorSpace, SquareMatrix3};
pub use encoding::ColorEncoding;
pub use white_balance::white_balance;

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
