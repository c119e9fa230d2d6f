//! `imgtool makeequiarea` (pbrt-v4 `cmd/imgtool.cpp` `makeequiarea`, spec
//! §1.2): resamples an equirectangular (lat-long) environment map, as
//! pbrt-v3 used, into pbrt-v4's square equal-area octahedral map (Clarberg,
//! "Fast Equal-Area Mapping of the (Hemi)Sphere using SIMD", JGT 2008; book
//! §3.8.3).
//!
//! As pbrt-v4: the output is `n × n` (`--resolution`, default the input
//! width) in the input's pixel format, channels and encoding. Each output
//! pixel averages 6 × 6 stratified samples whose offsets from the pixel
//! centre follow a Gaussian filter of radius 1.5 and sigma 2, sampled as
//! pbrt-v4's `FilterSampler` does (the filter tabulated at 32 cells per unit
//! radius, cell chosen by its tabulated value, uniform inside the cell; the
//! sample weights `f/pdf` are then all equal, so the estimate is the plain
//! mean). A sample point past the square's edge folds back as pbrt-v4's
//! `WrapEqualAreaSquare`, maps to a direction, and reads the lat-long map
//! bilinearly at `(φ/2π, θ/π)` with wrap "repeat" in u and "clamp" in v.
//! Results are clamped to ≥ 0. The metadata keeps the camera matrix, colour
//! space, strings and string vectors. A map that is not 2:1 gets a warning.
//!
//! Deviations: each output row v draws from its own `Rng` sequence v
//! (pbrt-v4 seeds one `RNG(v0)` per parallel chunk starting at row v0, so
//! its output depends on how rows are split among threads); the warning
//! says "resolution" (pbrt-v4: "esolution"); a negative `--resolution` is a
//! usage error.
//!
//! The lookup goes from the square straight to lat-long coordinates (the
//! angles `image::sky::equal_area_square_to_sphere`'s direction has; a test
//! checks they agree); the edge folding is private here until a shared
//! version exists.

use std::f32::consts::PI;
use std::path::Path;

use rayon::prelude::*;

use super::{Ctx, Failure, Usage};
use crate::image::sky::wrap_equal_area_square;
use crate::image::{Image, ImageMetadata, WrapMode};
use crate::util::args::{Arg, Args};
use crate::util::error::print_warning;
use crate::util::rng::Rng;

pub static USAGE: Usage = Usage {
    usage: "makeequiarea [options] <filename>",
    description: "Convert a equirectangular environment map (as used in pbrt-v3)\n    \
                  to an equi-area parameterization (as used in pbrt-v4).",
    options: r#"
    --outfile <name>   Filename of lat-long (equirect) environment map image.
    --resolution <n>   Resolution of output image. Default: calculated
                       from resolution of provided image.
"#,
};

/// Samples per pixel along each axis.
const SQRT_SAMPLES: usize = 6;
/// The most values (pixels × channels) an output may have: 4 GiB of floats.
const MAX_VALUES: u64 = 1 << 30;
/// The Gaussian filter's radius and standard deviation.
const FILTER_RADIUS: f32 = 1.5;
const FILTER_SIGMA: f32 = 2.0;

/// A 1D piecewise-constant distribution over `[-radius, radius]` (pbrt-v4
/// `PiecewiseConstant1D`, as its `FilterSampler` builds one per axis for a
/// separable filter).
struct FilterAxis {
    cdf: Vec<f32>,
    radius: f32,
}

impl FilterAxis {
    fn gaussian(radius: f32, sigma: f32) -> FilterAxis {
        let g = |x: f32| (-(x * x) / (2.0 * sigma * sigma)).exp() / (2.0 * PI * sigma * sigma).sqrt();
        let edge = g(radius);
        let n = ((32.0 * radius) as usize).max(1);
        let values: Vec<f32> = (0..n)
            .map(|i| {
                let x = -radius + 2.0 * radius * (i as f32 + 0.5) / n as f32;
                (g(x) - edge).max(0.0)
            })
            .collect();
        let total: f32 = values.iter().sum();
        let mut cdf = Vec::with_capacity(n + 1);
        cdf.push(0.0);
        let mut acc = 0.0;
        for (i, v) in values.iter().enumerate() {
            acc += if total > 0.0 { v / total } else { 1.0 / n as f32 };
            cdf.push(if i + 1 == n { 1.0 } else { acc });
        }
        FilterAxis { cdf, radius }
    }

    /// The offset for a uniform `u` in [0, 1).
    fn sample(&self, u: f32) -> f32 {
        let n = self.cdf.len() - 1;
        // The last cell whose cdf start is <= u.
        let o = self.cdf.partition_point(|&c| c <= u).saturating_sub(1).min(n - 1);
        let width = self.cdf[o + 1] - self.cdf[o];
        let du = if width > 0.0 { (u - self.cdf[o]) / width } else { 0.0 };
        -self.radius + 2.0 * self.radius * (o as f32 + du) / n as f32
    }
}

/// The lat-long lookup point `(φ/2π, θ/π)` of the direction that the
/// equal-area map (`image::sky::equal_area_square_to_sphere`) gives the
/// square point `p`, computed without forming the direction: the mapping
/// builds the direction from an angle φ' in [0, π/2] mirrored into the
/// quadrant of the signs of (2p − 1), and z = ±(1 − r²), so φ and θ follow
/// from those directly (no `atan2`, `cos`, `sin`).
fn square_to_latlong(p: [f32; 2]) -> [f32; 2] {
    let (u, v) = (2.0 * p[0] - 1.0, 2.0 * p[1] - 1.0);
    let (au, av) = (u.abs(), v.abs());
    let signed = 1.0 - (au + av);
    let r = 1.0 - signed.abs();
    let phi_q = if r == 0.0 { PI / 4.0 } else { ((av - au) / r + 1.0) * PI / 4.0 };
    let phi = match (u.is_sign_negative(), v.is_sign_negative()) {
        (false, false) => phi_q,
        (true, false) => PI - phi_q,
        (true, true) => PI + phi_q,
        (false, true) => 2.0 * PI - phi_q,
    };
    let z = (1.0 - r * r).copysign(signed);
    [phi / (2.0 * PI), z.clamp(-1.0, 1.0).acos() / PI]
}

/// A lat-long map as linear floats, looked up bilinearly with wrap
/// "repeat" in u and "clamp" in v (pbrt-v4 `Image::Bilerp` with that
/// `WrapMode2D`; pixel centres at half-integers).
struct LatLong {
    values: Vec<f32>,
    width: i32,
    height: i32,
    nc: usize,
}

impl LatLong {
    fn new(image: &Image) -> LatLong {
        let [width, height] = image.resolution();
        let nc = image.n_channels();
        let clamp = WrapMode::Clamp.into();
        let mut values = Vec::with_capacity(image.width() * image.height() * nc);
        for y in 0..height {
            for x in 0..width {
                for c in 0..nc {
                    values.push(image.get_channel([x, y], c, clamp));
                }
            }
        }
        LatLong { values, width, height, nc }
    }

    /// Adds the bilinear lookup at `p` to `sum` (one value per channel).
    #[inline]
    fn add_bilerp(&self, p: [f32; 2], sum: &mut [f32]) {
        let x = p[0] * self.width as f32 - 0.5;
        let y = p[1] * self.height as f32 - 0.5;
        let (xf, yf) = (x.floor(), y.floor());
        let (dx, dy) = (x - xf, y - yf);
        let (xi, yi) = (xf as i32, yf as i32);
        let (x0, x1) = (xi.rem_euclid(self.width), (xi + 1).rem_euclid(self.width));
        let (y0, y1) = (yi.clamp(0, self.height - 1), (yi + 1).clamp(0, self.height - 1));
        let at = |x: i32, y: i32| (y as usize * self.width as usize + x as usize) * self.nc;
        let (i00, i10, i01, i11) = (at(x0, y0), at(x1, y0), at(x0, y1), at(x1, y1));
        let (w00, w10, w01, w11) = ((1.0 - dx) * (1.0 - dy), dx * (1.0 - dy), (1.0 - dx) * dy, dx * dy);
        let v = &self.values;
        for (c, s) in sum.iter_mut().enumerate() {
            *s += w00 * v[i00 + c] + w10 * v[i10 + c] + w01 * v[i01 + c] + w11 * v[i11 + c];
        }
    }
}

/// The equal-area image of `latlong` (at least one pixel), `resolution`
/// pixels square.
pub(super) fn resample(latlong: &Image, resolution: usize) -> Image {
    let names: Vec<&str> = latlong.channel_names().iter().map(String::as_str).collect();
    let res = resolution as i32;
    let mut out = Image::new(latlong.format(), [res, res], &names, latlong.encoding());
    let nc = latlong.n_channels();
    let axis = FilterAxis::gaussian(FILTER_RADIUS, FILTER_SIGMA);
    let map = LatLong::new(latlong);
    let rows: Vec<Vec<f32>> = (0..resolution)
        .into_par_iter()
        .map(|v| {
            let mut rng = Rng::with_sequence(v as u64);
            let mut row = vec![0.0f32; resolution * nc];
            let mut sum = vec![0.0f32; nc];
            for u in 0..resolution {
                sum.iter_mut().for_each(|s| *s = 0.0);
                for dv in 0..SQRT_SAMPLES {
                    for du in 0..SQRT_SAMPLES {
                        let s0 = (du as f32 + rng.uniform_f32()) / SQRT_SAMPLES as f32;
                        let s1 = (dv as f32 + rng.uniform_f32()) / SQRT_SAMPLES as f32;
                        let off = [axis.sample(s0), axis.sample(s1)];
                        let sq = wrap_equal_area_square([
                            (u as f32 + 0.5 + off[0]) / resolution as f32,
                            (v as f32 + 0.5 + off[1]) / resolution as f32,
                        ]);
                        let sq = [sq[0].clamp(0.0, 1.0), sq[1].clamp(0.0, 1.0)];
                        map.add_bilerp(square_to_latlong(sq), &mut sum);
                    }
                }
                let n = (SQRT_SAMPLES * SQRT_SAMPLES) as f32;
                for c in 0..nc {
                    row[u * nc + c] = (sum[c] / n).max(0.0);
                }
            }
            row
        })
        .collect();
    for (v, row) in rows.iter().enumerate() {
        for u in 0..resolution {
            out.set_channels([u as i32, v as i32], &row[u * nc..(u + 1) * nc]);
        }
    }
    out
}

pub fn run(argv: &[String], ctx: &mut Ctx) -> Result<i32, Failure> {
    let (mut infile, mut outfile) = (String::new(), String::new());
    let mut resolution: i32 = 0;
    let mut args = Args::new(argv.iter().cloned());
    while let Some(arg) = args.next() {
        match arg {
            Arg::Option(raw) => {
                if !(args.set("resolution", &mut resolution)? || args.set("outfile", &mut outfile)?) {
                    return Err(Failure::Usage(format!("{raw}: unknown command flag")));
                }
            }
            Arg::Positional(p) if infile.is_empty() => infile = p,
            Arg::Positional(_) => return Err(Failure::Usage("multiple input filenames provided.".into())),
        }
    }
    if infile.is_empty() {
        return Err(Failure::Usage("input image filename must be provided.".into()));
    }
    if outfile.is_empty() {
        return Err(Failure::Usage("output image filename must be provided.".into()));
    }
    if resolution < 0 {
        return Err(Failure::Usage(format!("--resolution must not be negative (got {resolution})")));
    }

    let read = super::average::read_image(Path::new(&infile), ctx.err)?;
    let latlong = &read.image;
    let [w, h] = latlong.resolution();
    if !latlong.is_valid() {
        return Err(Failure::Fatal(format!("{infile}: image has no pixels.")));
    }
    if 2 * h as i64 != w as i64 {
        print_warning(
            ctx.err,
            &format!(
                "{infile}: resolution ({w}, {h}) doesn't have a 2:1 aspect ratio. It is doubtful that this is a lat-long environment map."
            ),
        );
    }
    let resolution = if resolution == 0 { w as usize } else { resolution as usize };
    if (resolution as u64).pow(2) * latlong.n_channels() as u64 > MAX_VALUES {
        return Err(Failure::Usage(format!("resolution {resolution} is too large")));
    }
    let out = resample(latlong, resolution);
    let metadata = ImageMetadata {
        camera_from_world: read.metadata.camera_from_world,
        color_space: read.metadata.color_space,
        strings: read.metadata.strings.clone(),
        string_vectors: read.metadata.string_vectors.clone(),
        ..Default::default()
    };
    super::average::write_image(&out, &metadata, Path::new(&outfile), ctx.err)?;
    Ok(0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::image::sky::equal_area_square_to_sphere;

    #[test]
    fn latlong_point_matches_the_direction() {
        // (φ/2π, θ/π) from the square directly equals atan2/acos of the
        // direction `image::sky` maps the point to.
        let n = 101;
        for i in 0..=n {
            for j in 0..=n {
                let p = [i as f32 / n as f32, j as f32 / n as f32];
                let d = equal_area_square_to_sphere(p);
                let mut phi = d[1].atan2(d[0]);
                if phi < 0.0 {
                    phi += 2.0 * PI;
                }
                let theta = d[2].clamp(-1.0, 1.0).acos();
                let got = square_to_latlong(p);
                let r = (d[0] * d[0] + d[1] * d[1]).sqrt();
                // φ is undefined at the poles; 0 and 2π are the same meridian.
                let dphi = (got[0] - phi / (2.0 * PI)).abs();
                assert!(r < 1e-6 || dphi < 1e-5 || (1.0 - dphi).abs() < 1e-5, "{p:?}: {got:?} vs {phi}");
                assert!((got[1] - theta / PI).abs() < 1e-5, "{p:?}");
            }
        }
    }

    #[test]
    fn wrapping_is_continuous_across_edges() {
        // A point just outside an edge maps to nearly the same direction as
        // the point just inside it.
        let eps = 1e-3;
        for k in 1..20 {
            let t = k as f32 / 20.0;
            for (inside, outside) in [
                ([eps, t], [-eps, t]),
                ([1.0 - eps, t], [1.0 + eps, t]),
                ([t, eps], [t, -eps]),
                ([t, 1.0 - eps], [t, 1.0 + eps]),
            ] {
                let a = equal_area_square_to_sphere(inside);
                let b = equal_area_square_to_sphere(wrap_equal_area_square(outside));
                let dot = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
                assert!(dot > 0.999, "{inside:?} vs {outside:?}: {dot}");
            }
        }
    }

    #[test]
    fn filter_axis_stays_in_radius_and_is_symmetric() {
        let a = FilterAxis::gaussian(FILTER_RADIUS, FILTER_SIGMA);
        let mut mean = 0.0;
        let n = 10000;
        for i in 0..n {
            let x = a.sample((i as f32 + 0.5) / n as f32);
            assert!(x.abs() <= FILTER_RADIUS);
            mean += x / n as f32;
        }
        assert!(mean.abs() < 1e-3);
        assert!(a.sample(0.5).abs() < 1e-3);
    }
}
