//! Aperture stop shapes for the realistic camera (pbrt-v4
//! `RealisticCamera::Create`): a one-channel float image over the stop's
//! bounding square [−r, r]², looked up bilinearly (black outside) for each
//! ray that reaches the stop; its value multiplies the ray's weight and 0
//! blocks the ray.
//!
//! Built-in shapes are 256 × 256: `gaussian` (e^(−r²) − e^(−1), clamped at
//! 0), `square` (the middle half of each axis), `pentagon` (a regular
//! pentagon of circumradius 0.8) and `star` (five points, inner radius
//! cos 72°/cos 36°). Any other name is an image file; a file with more
//! than one channel is averaged over R, G and B. Every image is flipped
//! in y and scaled so that its average is π/4, so that it passes as much
//! light as the circular stop it replaces. `circular` (or no `aperture`)
//! is the plain circular stop; pbrt-v4 has no name for it.

use std::path::Path;

use glam::Vec2;

use crate::color::ColorEncoding;
use crate::image::{Image, PixelFormat, WrapMode};
use crate::util::error::Reporter;

/// Side of the built-in aperture images.
pub const BUILTIN_RESOLUTION: i32 = 256;

/// A blank one-channel float image.
fn blank(res: [i32; 2]) -> Image {
    Image::new(PixelFormat::Float, res, &["Y"], ColorEncoding::Linear)
}

/// The centre of pixel (x, y) in [−1, 1]².
fn pixel_centre(x: i32, y: i32, res: [i32; 2]) -> Vec2 {
    Vec2::new(
        -1.0 + 2.0 * (x as f32 + 0.5) / res[0] as f32,
        -1.0 + 2.0 * (y as f32 + 0.5) / res[1] as f32,
    )
}

/// A builtin image with `f` evaluated at each pixel centre.
fn tabulate(f: impl Fn(Vec2) -> f32) -> Image {
    let res = [BUILTIN_RESOLUTION; 2];
    let mut im = blank(res);
    for y in 0..res[1] {
        for x in 0..res[0] {
            im.set_channel([x, y], 0, f(pixel_centre(x, y, res)));
        }
    }
    im
}

/// Whether `p` is inside the polygon `vert` by the non-zero winding rule
/// (crossings of the horizontal line through `p`, signed by edge side).
pub fn winding_number(p: Vec2, vert: &[Vec2]) -> i32 {
    let mut w = 0;
    for (i, &a) in vert.iter().enumerate() {
        let b = vert[(i + 1) % vert.len()];
        let side = (p.x - a.x) * (b.y - a.y) - (p.y - a.y) * (b.x - a.x);
        if a.y <= p.y {
            if b.y > p.y && side > 0.0 {
                w += 1;
            }
        } else if b.y <= p.y && side < 0.0 {
            w -= 1;
        }
    }
    w
}

fn polygon(vert: &[Vec2]) -> Image {
    tabulate(|p| {
        if winding_number(p, vert) == 0 {
            0.0
        } else {
            1.0
        }
    })
}

/// The regular pentagon of circumradius 0.8 with a vertex at +y
/// (coordinates from MathWorld's "Regular Pentagon").
fn pentagon_vertices() -> Vec<Vec2> {
    let s5 = 5.0f32.sqrt();
    let c1 = (s5 - 1.0) / 4.0;
    let c2 = (s5 + 1.0) / 4.0;
    let s1 = (10.0 + 2.0 * s5).sqrt() / 4.0;
    let s2 = (10.0 - 2.0 * s5).sqrt() / 4.0;
    [
        Vec2::new(0.0, 1.0),
        Vec2::new(s1, c1),
        Vec2::new(s2, -c2),
        Vec2::new(-s2, -c2),
        Vec2::new(-s1, c1),
    ]
    .iter()
    .map(|&v| 0.8 * v)
    .collect()
}

/// A five-pointed star: outer radius 1 at odd vertices, the inner radius
/// that makes its edges collinear at even ones.
fn star_vertices() -> Vec<Vec2> {
    let inner = 72f32.to_radians().cos() / 36f32.to_radians().cos();
    (0..10)
        .rev()
        .map(|i| {
            let r = if i & 1 == 1 { 1.0 } else { inner };
            let a = std::f32::consts::PI * i as f32 / 5.0;
            Vec2::new(r * a.cos(), r * a.sin())
        })
        .collect()
}

/// A built-in aperture image by name, or `None` for a name that is not
/// built in.
pub fn builtin(name: &str) -> Option<Image> {
    match name {
        "gaussian" => Some(tabulate(|p| {
            ((-p.length_squared()).exp() - (-1.0f32).exp()).max(0.0)
        })),
        "square" => Some(tabulate(|p| {
            if p.x.abs() < 0.5 && p.y.abs() < 0.5 {
                4.0
            } else {
                0.0
            }
        })),
        "pentagon" => Some(polygon(&pentagon_vertices())),
        "star" => Some(polygon(&star_vertices())),
        _ => None,
    }
}

/// Reads an aperture image file: one channel as is, more averaged over R,
/// G and B. Errors name the file.
pub fn read_image(path: &Path, name: &str, reporter: &mut Reporter) -> Result<Image, String> {
    let im = crate::image::io::read_reporting(path, None, reporter)
        .map_err(|e| e.to_string())?
        .image;
    let res = im.resolution();
    let mut mono = blank(res);
    if im.n_channels() == 1 {
        for y in 0..res[1] {
            for x in 0..res[0] {
                mono.set_channel([x, y], 0, im.get_channel_clamp([x, y], 0));
            }
        }
        return Ok(mono);
    }
    let rgb = im.get_channel_desc(&["R", "G", "B"]).map_err(|_| {
        format!("{name}: didn't find R, G, B channels to average for aperture image.")
    })?;
    for y in 0..res[1] {
        for x in 0..res[0] {
            let avg = im
                .get_channels_desc([x, y], &rgb, WrapMode::Clamp.into())
                .average();
            mono.set_channel([x, y], 0, avg);
        }
    }
    Ok(mono)
}

/// Flips the image in y and scales it to average π/4 (an all-black image
/// is left black).
pub fn normalize(mut im: Image) -> Image {
    im.flip_y();
    let n = im.f32_data().len();
    if n == 0 {
        return im;
    }
    let avg = im.f32_data().iter().map(|&v| f64::from(v)).sum::<f64>() / n as f64;
    if avg > 0.0 && avg.is_finite() {
        let scale = (std::f64::consts::FRAC_PI_4 / avg) as f32;
        for v in im.f32_data_mut() {
            *v *= scale;
        }
    }
    im
}

/// The aperture weight at a stop point `p` for a stop of radius `r`.
#[inline]
pub fn weight(im: &Image, p: Vec2, r: f32) -> f32 {
    let uv = [(p.x / r + 1.0) / 2.0, (p.y / r + 1.0) / 2.0];
    im.bilerp_channel(uv, 0, WrapMode::Black.into())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn winding_rule_on_a_square() {
        let sq = [
            Vec2::new(-1.0, -1.0),
            Vec2::new(1.0, -1.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(-1.0, 1.0),
        ];
        assert_ne!(winding_number(Vec2::ZERO, &sq), 0);
        assert_eq!(winding_number(Vec2::new(2.0, 0.0), &sq), 0);
        // Clockwise order flips the sign but not the inside test.
        let cw: Vec<Vec2> = sq.iter().rev().copied().collect();
        assert_eq!(
            winding_number(Vec2::ZERO, &cw),
            -winding_number(Vec2::ZERO, &sq)
        );
    }

    #[test]
    fn builtin_polygon_areas() {
        // Fraction of the [−1,1]² image covered, against the closed-form
        // areas: pentagon of circumradius R: (5/2) R² sin 72°; star: ten
        // triangles of outer radius 1, inner radius ρ, angle 36°.
        let covered = |im: &Image| {
            im.f32_data().iter().filter(|&&v| v > 0.0).count() as f32 / im.f32_data().len() as f32
        };
        let pent = builtin("pentagon").unwrap();
        let r = 0.8f32;
        let area = 2.5 * r * r * 72f32.to_radians().sin();
        assert!(
            (covered(&pent) - area / 4.0).abs() < 0.005,
            "{}",
            covered(&pent)
        );
        let star = builtin("star").unwrap();
        let rho = 72f32.to_radians().cos() / 36f32.to_radians().cos();
        let area = 10.0 * 0.5 * rho * 36f32.to_radians().sin();
        assert!(
            (covered(&star) - area / 4.0).abs() < 0.005,
            "{}",
            covered(&star)
        );
        let sq = builtin("square").unwrap();
        assert!((covered(&sq) - 0.25).abs() < 1e-6);
        assert!(builtin("circular").is_none());
    }
}
