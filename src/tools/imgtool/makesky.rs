//! `imgtool makesky` (pbrt-v4 `cmd/imgtool.cpp` `makesky`, spec §1.2): a
//! Hosek–Wilkie sky (`image::sky`) as an environment map in pbrt-v4's
//! equal-area octahedral square parameterisation.
//!
//! | flag | default | meaning |
//! |---|---|---|
//! | `--albedo a` | 0.5 | ground albedo, [0, 1] |
//! | `--elevation e` | 10 | sun elevation above the horizon in degrees, [0, 90] |
//! | `--outfile f` | (required) | output image |
//! | `--turbidity t` | 3 | atmospheric turbidity, [1.7, 10] |
//! | `--resolution r` | 2048 | width and height of the square map, ≥ 1 |
//!
//! As pbrt-v4: the sun is at (0, cos e, sin e) with z up; each pixel centre
//! is mapped to its direction; directions with z ≤ 0 stay black; the model
//! (sky dome plus solar disc) is evaluated at 13 wavelengths evenly spaced
//! from 320 to 720 nm, taken as a piecewise-linear spectrum to CIE XYZ
//! (1 nm CIE 1931 tables, 360–830 nm) and to ACES2065-1 RGB, stored as
//! float. Metadata: colour space ACES2065-1 and the string vectors
//! `makesky.albedo`, `makesky.elevation` (in radians) and
//! `makesky.turbidity`, each printed with C's `%f` (`std::to_string`).
//!
//! Differences: a NaN argument is rejected (pbrt-v4's range checks let it
//! through), and a resolution too large to allocate is an error rather than
//! an abort.

use std::path::Path;

use rayon::prelude::*;

use super::{Ctx, Failure, Usage};
use crate::color::RgbColorSpace;
use crate::image::sky::{equal_area_square_to_sphere, SkyModel};
use crate::image::{Image, ImageMetadata};
use crate::spectrum::{spectrum_to_xyz, PiecewiseLinearSpectrum};
use crate::util::args::{Arg, Args};

pub static USAGE: Usage = Usage {
    usage: "makesky [options]",
    description: "Generate an environment map based on the Hosek-Wilkie sky model.",
    options: r#"
    --albedo <a>       Albedo of ground-plane (range 0-1). Default: 0.5
    --elevation <e>    Elevation of the sun in degrees (range 0-90). Default: 10
    --outfile <name>   Filename to store environment map in.
    --turbidity <t>    Atmospheric turbidity (range 1.7-10). Default: 3
    --resolution <r>   Resolution of generated environment map. Default: 2048
"#,
};

/// The wavelengths pbrt-v4 samples: 1 + (720 − 320)/32 = 13 (integer
/// division), `Lerp(i/12, 320, 720)` in single precision.
pub fn wavelengths() -> Vec<f32> {
    let n = 1 + (720 - 320) / 32;
    (0..n)
        .map(|i| {
            let t = i as f32 / (n - 1) as f32;
            (1.0 - t) * 320.0 + t * 720.0
        })
        .collect()
}

/// XYZ of the piecewise-linear spectrum through `(lambdas[i], values[i])`
/// is linear in the values: XYZ = Σ values[i]·W[i], with W[i] the XYZ of the
/// spectrum that is 1 at `lambdas[i]` and 0 at the other nodes.
pub fn xyz_weights(lambdas: &[f32]) -> Vec<[f32; 3]> {
    (0..lambdas.len())
        .map(|i| {
            let values: Vec<f32> = (0..lambdas.len()).map(|j| if i == j { 1.0 } else { 0.0 }).collect();
            match PiecewiseLinearSpectrum::new(lambdas.to_vec(), values) {
                Some(s) => spectrum_to_xyz(&s),
                None => [0.0; 3],
            }
        })
        .collect()
}

/// The sky map: `resolution²` RGB float pixels in ACES2065-1. `elevation`
/// is in radians. `None` if the image cannot be allocated.
pub fn render_sky(model: &SkyModel, elevation: f32, resolution: usize) -> Option<Image> {
    let n = resolution.checked_mul(resolution)?.checked_mul(3)?;
    let res_i32 = i32::try_from(resolution).ok()?;
    let mut data: Vec<f32> = Vec::new();
    data.try_reserve_exact(n).ok()?;
    data.resize(n, 0.0);
    let sun = [0.0f32, elevation.cos(), elevation.sin()];
    let lambdas = wavelengths();
    let weights = xyz_weights(&lambdas);
    let rgb_from_xyz = RgbColorSpace::aces2065_1().rgb_from_xyz;
    data.par_chunks_mut(resolution * 3).enumerate().for_each(|(iy, row)| {
        let y = (iy as f32 + 0.5) / resolution as f32;
        for (ix, px) in row.chunks_exact_mut(3).enumerate() {
            let x = (ix as f32 + 0.5) / resolution as f32;
            let v = equal_area_square_to_sphere([x, y]);
            if v[2] <= 0.0 {
                continue; // the lower hemisphere stays black
            }
            let theta = v[2].clamp(-1.0, 1.0).acos();
            let cos_gamma = v[0] * sun[0] + v[1] * sun[1] + v[2] * sun[2];
            let gamma = cos_gamma.clamp(-1.0, 1.0).acos();
            let mut xyz = [0.0f32; 3];
            for (&l, w) in lambdas.iter().zip(&weights) {
                // pbrt-v4 keeps the samples as Float.
                let s = model.radiance(theta as f64, gamma as f64, l as f64) as f32;
                for c in 0..3 {
                    xyz[c] += s * w[c];
                }
            }
            px.copy_from_slice(&rgb_from_xyz.mul_vec(xyz));
        }
    });
    Image::from_f32(data, [res_i32, res_i32], &["R", "G", "B"])
}

pub fn run(argv: &[String], _ctx: &mut Ctx) -> Result<i32, Failure> {
    let mut outfile = String::new();
    let mut albedo: f32 = 0.5;
    let mut turbidity: f32 = 3.0;
    let mut elevation: f32 = 10.0;
    let mut resolution: i32 = 2048;
    let mut args = Args::new(argv.iter().cloned());
    while let Some(arg) = args.next() {
        match arg {
            Arg::Positional(p) => return Err(Failure::Usage(format!("argument {p} invalid"))),
            Arg::Option(raw) => {
                if !(args.set("outfile", &mut outfile)?
                    || args.set("albedo", &mut albedo)?
                    || args.set("turbidity", &mut turbidity)?
                    || args.set("elevation", &mut elevation)?
                    || args.set("resolution", &mut resolution)?)
                {
                    return Err(Failure::Usage(format!("argument {raw} invalid")));
                }
            }
        }
    }
    if outfile.is_empty() {
        return Err(Failure::Usage("--outfile must be specified".into()));
    }
    if !(0.0..=1.0).contains(&albedo) {
        return Err(Failure::Usage("--albedo must be between 0 and 1".into()));
    }
    if !(1.7..=10.0).contains(&turbidity) {
        return Err(Failure::Usage("--turbidity must be between 1.7 and 10.".into()));
    }
    if !(0.0..=90.0).contains(&elevation) {
        return Err(Failure::Usage("--elevation must be between 0. and 90.".into()));
    }
    let elevation = (std::f32::consts::PI / 180.0) * elevation;
    if resolution < 1 {
        return Err(Failure::Usage("--resolution must be >= 1".into()));
    }

    let model = SkyModel::new(elevation as f64, turbidity as f64, albedo as f64).map_err(Failure::Fatal)?;
    let Some(image) = render_sky(&model, elevation, resolution as usize) else {
        return Err(Failure::Fatal(format!(
            "--resolution {resolution}: not enough memory for a {resolution}x{resolution} image"
        )));
    };

    let mut metadata = ImageMetadata { color_space: Some(RgbColorSpace::aces2065_1()), ..Default::default() };
    // std::to_string(float) is printf's "%f" of the value as a double.
    let f = |v: f32| format!("{:.6}", v as f64);
    metadata.string_vectors.insert("makesky.albedo".into(), vec![f(albedo)]);
    metadata.string_vectors.insert("makesky.elevation".into(), vec![f(elevation)]);
    metadata.string_vectors.insert("makesky.turbidity".into(), vec![f(turbidity)]);
    crate::image::write(&image, &metadata, Path::new(&outfile))?;
    Ok(0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spectrum::{cie, CIE_Y_INTEGRAL};

    #[test]
    fn thirteen_wavelengths_from_320_to_720() {
        let l = wavelengths();
        assert_eq!(l.len(), 13);
        for (i, &v) in l.iter().enumerate() {
            assert!((v as f64 - (320.0 + 400.0 * i as f64 / 12.0)).abs() < 1e-4, "{i}: {v}");
        }
    }

    /// The hat functions of the nodes sum to 1 on [320, 720], so the weights
    /// sum to the XYZ of that box spectrum: Σ over λ = 360…720 of the CIE
    /// matching functions, over the CIE Y integral.
    #[test]
    fn xyz_weights_sum_to_the_box_spectrum() {
        let w = xyz_weights(&wavelengths());
        let cmf = [cie::x(), cie::y(), cie::z()];
        for c in 0..3 {
            let sum: f64 = w.iter().map(|v| v[c] as f64).sum();
            let direct: f64 = (360..=720).map(|l| cmf[c].eval(l as f32) as f64).sum::<f64>() / CIE_Y_INTEGRAL as f64;
            assert!((sum - direct).abs() < 1e-4 * direct, "{c}: {sum} vs {direct}");
        }
    }

    #[test]
    fn lower_hemisphere_is_black_and_the_zenith_is_lit() {
        let model = SkyModel::new(0.3, 3.0, 0.5).unwrap();
        let im = render_sky(&model, 0.3, 9).unwrap();
        let d = im.f32_data();
        let at = |x: usize, y: usize| &d[(y * 9 + x) * 3..(y * 9 + x) * 3 + 3];
        assert!(at(4, 4).iter().all(|&v| v > 0.0), "zenith");
        for (x, y) in [(0, 0), (8, 0), (0, 8), (8, 8), (1, 0)] {
            assert_eq!(at(x, y), &[0.0; 3], "({x}, {y})");
        }
        assert!(render_sky(&model, 0.3, usize::MAX).is_none());
    }
}
