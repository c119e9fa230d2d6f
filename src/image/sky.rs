//! The Hosek–Wilkie spectral sky model and the equal-area square ↔ sphere
//! mapping, for `imgtool makesky` (pbrt-v4 `cmd/imgtool.cpp` `makesky`,
//! which calls the authors' sample code in `src/ext/skymodel`).
//!
//! # Sky model
//! L. Hosek and A. Wilkie, "An Analytic Model for Full Spectral Sky-Dome
//! Radiance", ACM TOG 31(4), SIGGRAPH 2012, and "Adding a Solar-Radiance
//! Function to the Hošek–Wilkie Skylight Model", IEEE CG&A 33(3), 2013.
//! Our implementation of the published model with the authors' fitted
//! coefficients (`data/hosek-wilkie/`, version 1.4a, source and licence in
//! its README), for the 11 bands 320, 360, …, 720 nm:
//!
//! * sky dome: L(θ, γ, λ) = F(θ, γ)·L_M, with the extended Perez form
//!   F = (1 + A·e^(B/(cos θ + 0.01)))·(C + D·e^(Eγ) + F·cos²γ + G·χ(H, γ) +
//!   I·√cos θ), χ(g, α) = (1 + cos²α)/(1 + g² − 2g·cos α)^(3/2) (paper
//!   eq. 9); θ is the view direction's zenith angle and γ its angle to the
//!   sun. Each parameter and the radiance scale L_M is a quintic Bézier
//!   curve in (solar elevation/(π/2))^(1/3) (eq. 10), interpolated
//!   linearly between the albedo 0 and 1 fits and between integer
//!   turbidities; bands are interpolated linearly in λ.
//! * solar disc (CG&A 2013): inside the disc of radius 0.255°, the direct
//!   radiance is a piecewise cubic in the view direction's elevation (45
//!   pieces with breakpoints at (k/45)³·π/2), interpolated in turbidity and
//!   λ, times the limb-darkening polynomial in the cosine across the disc.
//!
//! [`SkyModel::radiance`] is the sum of both, as pbrt-v4 uses it (the
//! sample code's `arhosekskymodel_solar_radiance`).
//!
//! One deliberate difference from the sample code: it finds the disc from
//! sin γ alone, so a second, ghost disc appears around the anti-solar point
//! (γ near π). We require cos γ > 0. `makesky` never shows the difference
//! except for suns less than one disc radius above the horizon, where the
//! ghost would sit just above the opposite horizon.
//!
//! # Equal-area mapping
//! P. Clarberg, "Fast Equal-Area Mapping of the (Hemi)Sphere using SIMD",
//! Journal of Graphics Tools 13(3), 2008: the square [0,1]² folded onto
//! the sphere as an octahedron, the upper hemisphere (z > 0) in the inner
//! diamond |u| + |v| < 1 of u, v ∈ [−1, 1]; every region keeps its area up
//! to the factor 4π (pbrt-v4 `EqualAreaSquareToSphere` /
//! `EqualAreaSphereToSquare`, `util/math.cpp`; book §3.8.3). The inverse
//! here uses the exact arctangent where pbrt-v4 uses a polynomial fit.

use std::f64::consts::{FRAC_PI_2, PI};
use std::sync::OnceLock;

// ---------------------------------------------------------------------------
// Equal-area octahedral mapping

/// The direction for a point of the unit square (values outside [0, 1] are
/// clamped).
pub fn equal_area_square_to_sphere(p: [f32; 2]) -> [f32; 3] {
    let u = 2.0 * p[0].clamp(0.0, 1.0) - 1.0;
    let v = 2.0 * p[1].clamp(0.0, 1.0) - 1.0;
    let (up, vp) = (u.abs(), v.abs());
    // Signed distance from the diagonal |u| + |v| = 1 (the equator);
    // r = 1 − |distance| is the radius on the folded octahedron.
    let signed_distance = 1.0 - (up + vp);
    let r = 1.0 - signed_distance.abs();
    let phi = if r == 0.0 { 1.0 } else { (vp - up) / r + 1.0 } * std::f32::consts::FRAC_PI_4;
    let z = (1.0 - r * r).copysign(signed_distance);
    let cos_phi = phi.cos().copysign(u);
    let sin_phi = phi.sin().copysign(v);
    let s = r * (2.0 - r * r).max(0.0).sqrt();
    [cos_phi * s, sin_phi * s, z]
}

/// The point of the unit square for a unit direction (inverse of
/// [`equal_area_square_to_sphere`]).
pub fn equal_area_sphere_to_square(d: [f32; 3]) -> [f32; 2] {
    let (x, y, z) = (d[0].abs(), d[1].abs(), d[2].abs());
    let r = (1.0 - z).max(0.0).sqrt();
    let (a, b) = (x.max(y), x.min(y));
    // Angle within the octant, as a fraction of π/2.
    let mut phi = if a == 0.0 { 0.0 } else { (b / a).atan() * std::f32::consts::FRAC_2_PI };
    if x < y {
        phi = 1.0 - phi;
    }
    let mut v = phi * r;
    let mut u = r - v;
    if d[2] < 0.0 {
        // Lower hemisphere: mirror into the outer triangles.
        std::mem::swap(&mut u, &mut v);
        u = 1.0 - u;
        v = 1.0 - v;
    }
    let u = u.copysign(d[0]);
    let v = v.copysign(d[1]);
    [0.5 * (u + 1.0), 0.5 * (v + 1.0)]
}

/// Folds a point just outside the unit square back in, where the
/// octahedral map continues across that edge (pbrt-v4
/// `WrapEqualAreaSquare`).
pub fn wrap_equal_area_square(mut p: [f32; 2]) -> [f32; 2] {
    if p[0] < 0.0 {
        p = [-p[0], 1.0 - p[1]];
    } else if p[0] > 1.0 {
        p = [2.0 - p[0], 1.0 - p[1]];
    }
    if p[1] < 0.0 {
        p = [1.0 - p[0], -p[1]];
    } else if p[1] > 1.0 {
        p = [1.0 - p[0], 2.0 - p[1]];
    }
    p
}

// ---------------------------------------------------------------------------
// Coefficient data

/// The model's 11 spectral bands: 320 + 40·k nm.
pub const N_BANDS: usize = 11;
pub const BAND_MIN: f64 = 320.0;
pub const BAND_STEP: f64 = 40.0;

/// Numbers per band in each data file.
const SKY_PARAMS_PER_BAND: usize = 2 * 10 * 6 * 9;
const SKY_RADIANCE_PER_BAND: usize = 2 * 10 * 6;
const SOLAR_PER_BAND: usize = 10 * SOLAR_PIECES * 4;
const LIMB_PER_BAND: usize = 6;
const SOLAR_PIECES: usize = 45;

/// The published coefficients, parsed from `data/hosek-wilkie/`.
pub struct SkyData {
    /// Per band: [albedo][turbidity 1..10][control point][parameter A..I as stored].
    pub sky_params: Vec<Vec<f64>>,
    /// Per band: [albedo][turbidity][control point].
    pub sky_radiance: Vec<Vec<f64>>,
    /// Per band: [turbidity][piece][4 coefficients, highest power first].
    pub solar: Vec<Vec<f64>>,
    /// Per band: 6 limb-darkening coefficients, constant term first.
    pub limb_darkening: Vec<Vec<f64>>,
}

/// Splits a data file into its `per_band`-sized blocks; the file holds
/// exactly `N_BANDS` of them.
fn parse_blocks(name: &str, text: &str, per_band: usize) -> Result<Vec<Vec<f64>>, String> {
    let mut values = Vec::with_capacity(N_BANDS * per_band);
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        for tok in line.split_whitespace() {
            let v: f64 = tok.parse().map_err(|_| format!("{name}:{}: bad number \"{tok}\"", i + 1))?;
            values.push(v);
        }
    }
    if values.len() != N_BANDS * per_band {
        return Err(format!("{name}: {} numbers, expected {}", values.len(), N_BANDS * per_band));
    }
    Ok(values.chunks(per_band).map(|c| c.to_vec()).collect())
}

fn load() -> Result<SkyData, String> {
    Ok(SkyData {
        sky_params: parse_blocks(
            "sky_params.txt",
            include_str!("../../data/hosek-wilkie/sky_params.txt"),
            SKY_PARAMS_PER_BAND,
        )?,
        sky_radiance: parse_blocks(
            "sky_radiance.txt",
            include_str!("../../data/hosek-wilkie/sky_radiance.txt"),
            SKY_RADIANCE_PER_BAND,
        )?,
        solar: parse_blocks(
            "solar_radiance.txt",
            include_str!("../../data/hosek-wilkie/solar_radiance.txt"),
            SOLAR_PER_BAND,
        )?,
        limb_darkening: parse_blocks(
            "limb_darkening.txt",
            include_str!("../../data/hosek-wilkie/limb_darkening.txt"),
            LIMB_PER_BAND,
        )?,
    })
}

/// The coefficient tables, parsed once. They are compiled in, so an error
/// here is a defect of the build (tested), reported rather than panicking.
pub fn data() -> Result<&'static SkyData, String> {
    static DATA: OnceLock<Result<SkyData, String>> = OnceLock::new();
    DATA.get_or_init(load).as_ref().map_err(|e| e.clone())
}

// ---------------------------------------------------------------------------
// The model

/// The angular radius of the sun's disc: 0.51° / 2.
pub const SOLAR_RADIUS: f64 = 0.51 * PI / 180.0 / 2.0;

/// The quintic Bernstein weights at `s`.
fn bezier5(s: f64) -> [f64; 6] {
    let t = 1.0 - s;
    [t.powi(5), 5.0 * t.powi(4) * s, 10.0 * t.powi(3) * s * s, 10.0 * t * t * s.powi(3), 5.0 * t * s.powi(4), s.powi(5)]
}

/// The blend of the (albedo, integer turbidity) fits: (albedo index,
/// turbidity index 0..9, weight) for the up to four fits used.
fn fit_weights(turbidity: f64, albedo: f64) -> Vec<(usize, usize, f64)> {
    let t_int = (turbidity.floor() as usize).clamp(1, 10);
    let t_rem = turbidity - t_int as f64;
    let mut w = vec![(0, t_int - 1, (1.0 - albedo) * (1.0 - t_rem)), (1, t_int - 1, albedo * (1.0 - t_rem))];
    if t_int < 10 {
        w.push((0, t_int, (1.0 - albedo) * t_rem));
        w.push((1, t_int, albedo * t_rem));
    }
    w
}

/// The model set up for one sun and atmosphere (the sample code's
/// `ArHosekSkyModelState`).
#[derive(Clone, Debug)]
pub struct SkyModel {
    /// Per band: the 9 distribution parameters in stored order A B C D E F G I H.
    configs: [[f64; 9]; N_BANDS],
    /// Per band: the radiance scale L_M.
    radiances: [f64; N_BANDS],
    turbidity: f64,
}

impl SkyModel {
    /// `solar_elevation` in radians above the horizon, clamped to [0, π/2];
    /// `turbidity` clamped to the fitted [1, 10]; `albedo` (the ground's,
    /// uniform over λ) to [0, 1]. A NaN argument is taken as the lower
    /// bound.
    pub fn new(solar_elevation: f64, turbidity: f64, albedo: f64) -> Result<SkyModel, String> {
        let clamp = |v: f64, lo: f64, hi: f64| if v.is_nan() { lo } else { v.clamp(lo, hi) };
        let elevation = clamp(solar_elevation, 0.0, FRAC_PI_2);
        let turbidity = clamp(turbidity, 1.0, 10.0);
        let albedo = clamp(albedo, 0.0, 1.0);
        let d = data()?;
        let bern = bezier5((elevation / FRAC_PI_2).cbrt());
        let fits = fit_weights(turbidity, albedo);
        let mut configs = [[0.0; 9]; N_BANDS];
        let mut radiances = [0.0; N_BANDS];
        for band in 0..N_BANDS {
            for &(a, t, w) in &fits {
                let base = (a * 10 + t) * 6 * 9;
                for (k, b) in bern.iter().enumerate() {
                    for (i, c) in configs[band].iter_mut().enumerate() {
                        *c += w * b * d.sky_params[band][base + k * 9 + i];
                    }
                }
                let base = (a * 10 + t) * 6;
                for (k, b) in bern.iter().enumerate() {
                    radiances[band] += w * b * d.sky_radiance[band][base + k];
                }
            }
        }
        Ok(SkyModel { configs, radiances, turbidity })
    }

    /// The extended Perez distribution F(θ, γ) of one band, from cos θ,
    /// γ and cos γ.
    fn distribution(c: &[f64; 9], cos_theta: f64, gamma: f64, cos_gamma: f64) -> f64 {
        let exp_m = (c[4] * gamma).exp();
        let ray_m = cos_gamma * cos_gamma;
        let mie_m = (1.0 + cos_gamma * cos_gamma) / (1.0 + c[8] * c[8] - 2.0 * c[8] * cos_gamma).powf(1.5);
        let zenith = cos_theta.max(0.0).sqrt();
        (1.0 + c[0] * (c[1] / (cos_theta + 0.01)).exp())
            * (c[2] + c[3] * exp_m + c[5] * ray_m + c[6] * mie_m + c[7] * zenith)
    }

    /// Spectral radiance of the sky dome (without the sun's disc) in
    /// W/(m²·sr·nm), for a view direction at zenith angle `theta` and angle
    /// `gamma` from the sun, at `lambda` nm; 0 outside 320–760 nm (the last
    /// band fades out linearly past 720 nm, as the sample code does).
    pub fn sky_radiance(&self, theta: f64, gamma: f64, lambda: f64) -> f64 {
        let t = (lambda - BAND_MIN) / BAND_STEP;
        if t.is_nan() || t < 0.0 || t >= N_BANDS as f64 {
            return 0.0;
        }
        let low = t.floor() as usize;
        let frac = t - low as f64;
        let (cos_theta, cos_gamma) = (theta.cos(), gamma.cos());
        let band = |b: usize| Self::distribution(&self.configs[b], cos_theta, gamma, cos_gamma) * self.radiances[b];
        let v_low = band(low);
        if frac < 1e-6 {
            return v_low;
        }
        let mut v = (1.0 - frac) * v_low;
        if low + 1 < N_BANDS {
            v += frac * band(low + 1);
        }
        v
    }

    /// The sun's direct spectral radiance for a view direction inside its
    /// disc (0 outside), at zenith angle `theta`, angle `gamma` from the
    /// sun's centre, `lambda` in 320–720 nm (0 outside).
    pub fn solar_disc_radiance(&self, theta: f64, gamma: f64, lambda: f64) -> f64 {
        if !(BAND_MIN..=BAND_MIN + BAND_STEP * (N_BANDS - 1) as f64).contains(&lambda)
            || gamma.is_nan()
            || gamma.cos() <= 0.0
        {
            return 0.0;
        }
        let Ok(d) = data() else { return 0.0 };
        // Cosine across the disc: 1 at the centre, 0 at the limb.
        let sin_r = SOLAR_RADIUS.sin();
        let sin_g = gamma.sin();
        let sample_cos2 = 1.0 - (sin_g * sin_g) / (sin_r * sin_r);
        if sample_cos2.is_nan() || sample_cos2 <= 0.0 {
            return 0.0;
        }
        let sample_cos = sample_cos2.sqrt();
        let elevation = (FRAC_PI_2 - theta).clamp(0.0, FRAC_PI_2);

        let mut turb_low = (self.turbidity.floor() as usize).clamp(1, 10) - 1;
        let mut turb_frac = self.turbidity - (turb_low + 1) as f64;
        if turb_low == 9 {
            turb_low = 8;
            turb_frac = 1.0;
        }
        let t = (lambda - BAND_MIN) / BAND_STEP;
        let mut wl_low = (t.floor() as usize).min(N_BANDS - 1);
        let mut wl_frac = t - wl_low as f64;
        if wl_low == N_BANDS - 1 {
            wl_low = N_BANDS - 2;
            wl_frac = 1.0;
        }
        // The piecewise cubic of one (turbidity, band) fit.
        let piece = ((elevation / FRAC_PI_2).cbrt() * SOLAR_PIECES as f64).floor() as usize;
        let piece = piece.min(SOLAR_PIECES - 1);
        let break_x = (piece as f64 / SOLAR_PIECES as f64).powi(3) * FRAC_PI_2;
        let x = elevation - break_x;
        let cubic = |turb: usize, band: usize| {
            let o = (turb * SOLAR_PIECES + piece) * 4;
            let c = &d.solar[band][o..o + 4];
            ((c[0] * x + c[1]) * x + c[2]) * x + c[3]
        };
        let direct = (1.0 - turb_frac)
            * ((1.0 - wl_frac) * cubic(turb_low, wl_low) + wl_frac * cubic(turb_low, wl_low + 1))
            + turb_frac * ((1.0 - wl_frac) * cubic(turb_low + 1, wl_low) + wl_frac * cubic(turb_low + 1, wl_low + 1));
        let ld0 = &d.limb_darkening[wl_low];
        let ld1 = &d.limb_darkening[wl_low + 1];
        let mut darkening = 0.0;
        let mut p = 1.0;
        for i in 0..LIMB_PER_BAND {
            darkening += ((1.0 - wl_frac) * ld0[i] + wl_frac * ld1[i]) * p;
            p *= sample_cos;
        }
        direct * darkening
    }

    /// Sky plus solar disc radiance (the sample code's
    /// `arhosekskymodel_solar_radiance`, which pbrt-v4's `makesky` uses).
    pub fn radiance(&self, theta: f64, gamma: f64, lambda: f64) -> f64 {
        self.solar_disc_radiance(theta, gamma, lambda) + self.sky_radiance(theta, gamma, lambda)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A small deterministic generator for test points.
    fn lcg(state: &mut u64) -> f32 {
        *state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((*state >> 40) as f32) / (1u64 << 24) as f32
    }

    #[test]
    fn data_tables_load_with_the_published_counts() {
        let d = data().unwrap();
        assert_eq!(d.sky_params.len(), N_BANDS);
        assert!(d.sky_params.iter().all(|b| b.len() == 1080));
        assert!(d.sky_radiance.iter().all(|b| b.len() == 120));
        assert!(d.solar.iter().all(|b| b.len() == 1800));
        assert!(d.limb_darkening.iter().all(|b| b.len() == 6));
        // First and last values of the original arrays (dataset320[0],
        // limbDarkeningDataset720[5]).
        assert_eq!(d.sky_params[0][0], -13.41049);
        assert_eq!(d.limb_darkening[10][5], 0.440004);
        assert!(parse_blocks("x", "1 2\n# c\n3", 1).is_err(), "wrong count is an error");
        assert!(parse_blocks("x", "1 2 z", 3).is_err(), "bad number is an error");
    }

    /// Radiances computed by the authors' sample code (ArHosekSkyModel.c
    /// v1.4a, `arhosekskymodel_solar_radiance`, compiled from pbrt-v4's
    /// src/ext/skymodel) for (solar elevation, turbidity, albedo, θ, γ, λ).
    /// Over 10 800 such points our results agreed to 6e-14 relative.
    #[test]
    #[allow(clippy::approx_constant, clippy::excessive_precision)]
    fn matches_the_authors_sample_code() {
        let cases: [[f64; 7]; 11] = [
            [0.01, 1.0, 0.0, 0.1, 0.0, 320.0, 2390.1807466771165],
            [0.01, 3.0, 0.0, 1.5, 0.001, 720.0, 8851.5819834663671],
            [0.01, 10.0, 0.5, 0.1, 0.003, 720.0, 11703.272476752292],
            [0.1745329, 1.7, 1.0, 1.5, 0.3, 700.0, 0.14856644209642117],
            [0.1745329, 10.0, 0.0, 0.1, 1.2, 700.0, 0.013653762944818038],
            [0.5, 1.7, 0.5, 1.5, 2.5, 555.0, 0.22317127461440833],
            [0.5, 5.5, 1.0, 0.8, 0.0, 555.0, 18748.410456123751],
            [1.2, 1.7, 0.0, 0.3707963, 0.001, 400.0, 12480.690698484164],
            [1.2, 5.5, 0.5, 0.8, 0.003, 400.0, 7661.0716736752829],
            [1.5707963, 1.0, 1.0, 0.0, 0.3, 353.3333435, 0.11463951235544553],
            [1.5707963, 5.5, 0.0, 0.8, 1.2, 353.3333435, 0.063918913451621498],
        ];
        for c in cases {
            let m = SkyModel::new(c[0], c[1], c[2]).unwrap();
            let v = m.radiance(c[3], c[4], c[5]);
            assert!((v - c[6]).abs() <= 1e-12 * c[6].abs(), "{c:?}: {v}");
        }
    }

    #[test]
    fn brightens_toward_the_sun_along_the_almucantar() {
        // At the sun's own zenith angle, moving in azimuth toward the sun
        // (γ from 90° down to the disc edge) the sky gets brighter.
        for (elev, turb) in [(0.2f64, 2.0), (0.5, 3.0), (0.9, 6.0)] {
            let m = SkyModel::new(elev, turb, 0.3).unwrap();
            let theta = FRAC_PI_2 - elev;
            for lambda in [400.0, 550.0, 700.0] {
                let mut last = 0.0;
                for k in 0..=89 {
                    let phi = (90 - k) as f64 * PI / 180.0; // azimuth offset
                    let cos_g = theta.cos().powi(2) + theta.sin().powi(2) * phi.cos();
                    let v = m.sky_radiance(theta, cos_g.clamp(-1.0, 1.0).acos(), lambda);
                    assert!(v > last, "elev {elev} λ {lambda} φ {phi}: {v} after {last}");
                    last = v;
                }
            }
        }
    }

    #[test]
    fn solar_disc_has_the_published_radius_and_no_ghost() {
        let m = SkyModel::new(0.4, 3.0, 0.5).unwrap();
        let theta = FRAC_PI_2 - 0.4;
        let centre = m.solar_disc_radiance(theta, 0.0, 550.0);
        assert!(centre > 1e3 * m.sky_radiance(theta, 0.0, 550.0), "the sun outshines the sky");
        assert!(m.solar_disc_radiance(theta, 0.99 * SOLAR_RADIUS, 550.0) > 0.0);
        assert!(m.solar_disc_radiance(theta, 0.99 * SOLAR_RADIUS, 550.0) < centre, "limb darkening");
        assert_eq!(m.solar_disc_radiance(theta, 1.01 * SOLAR_RADIUS, 550.0), 0.0);
        assert_eq!(m.solar_disc_radiance(theta, PI - 0.5 * SOLAR_RADIUS, 550.0), 0.0, "no anti-solar disc");
        assert_eq!(m.radiance(theta, 0.0, 319.0), 0.0);
    }

    #[test]
    fn equal_area_round_trips() {
        let mut s = 1u64;
        for _ in 0..20000 {
            let p = [lcg(&mut s), lcg(&mut s)];
            let d = equal_area_square_to_sphere(p);
            let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            assert!((len - 1.0).abs() < 1e-5, "{p:?} -> {d:?}");
            let q = equal_area_sphere_to_square(d);
            assert!((q[0] - p[0]).abs() < 2e-5 && (q[1] - p[1]).abs() < 2e-5, "{p:?} -> {d:?} -> {q:?}");
            // The upper hemisphere is the inner diamond |u| + |v| < 1.
            let (u, v) = (2.0 * p[0] - 1.0, 2.0 * p[1] - 1.0);
            if u.abs() + v.abs() < 0.999 {
                assert!(d[2] > 0.0);
            } else if u.abs() + v.abs() > 1.001 {
                assert!(d[2] < 0.0);
            }
        }
        for _ in 0..20000 {
            let z = 2.0 * lcg(&mut s) - 1.0;
            let phi = 2.0 * std::f32::consts::PI * lcg(&mut s);
            let r = (1.0 - z * z).max(0.0).sqrt();
            let d = [r * phi.cos(), r * phi.sin(), z];
            let e = equal_area_square_to_sphere(equal_area_sphere_to_square(d));
            assert!((0..3).all(|i| (d[i] - e[i]).abs() < 1e-5), "{d:?} -> {e:?}");
        }
        // Poles and the centre.
        assert_eq!(equal_area_square_to_sphere([0.5, 0.5]), [0.0, 0.0, 1.0]);
        assert_eq!(equal_area_sphere_to_square([0.0, 0.0, 1.0]), [0.5, 0.5]);
        assert_eq!(equal_area_square_to_sphere([0.0, 0.0])[2], -1.0);
    }

    /// Equal area: the Jacobian |∂S/∂x × ∂S/∂y| of the square → sphere map
    /// is the constant 4π (the sphere's area over the square's), checked by
    /// central differences in f64 away from the creases (the axes and the
    /// equator diamond, where the map is not differentiable).
    #[test]
    fn equal_area_jacobian_is_four_pi() {
        let f = |x: f64, y: f64| equal_area_square_to_sphere([x as f32, y as f32]).map(|v| v as f64);
        let h = 1e-3;
        let mut s = 7u64;
        let mut checked = 0;
        while checked < 2000 {
            let (x, y) = (lcg(&mut s) as f64, lcg(&mut s) as f64);
            let (u, v) = (2.0 * x - 1.0, 2.0 * y - 1.0);
            let margin = 4.0 * h;
            if u.abs() < margin
                || v.abs() < margin
                || (u.abs() + v.abs() - 1.0).abs() < margin
                || !(margin..1.0 - margin).contains(&x)
                || !(margin..1.0 - margin).contains(&y)
            {
                continue;
            }
            let (a, b) = (f(x + h, y), f(x - h, y));
            let (c, d) = (f(x, y + h), f(x, y - h));
            let dx = [0, 1, 2].map(|i| (a[i] - b[i]) / (2.0 * h));
            let dy = [0, 1, 2].map(|i| (c[i] - d[i]) / (2.0 * h));
            let cross = [dx[1] * dy[2] - dx[2] * dy[1], dx[2] * dy[0] - dx[0] * dy[2], dx[0] * dy[1] - dx[1] * dy[0]];
            let j = (cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2]).sqrt();
            assert!((j / (4.0 * PI) - 1.0).abs() < 2e-3, "({x}, {y}): {j}");
            checked += 1;
        }
    }

    /// Equal area over whole cells: each of 8×8 cells, split into 64×64
    /// spherical quadrilaterals (areas by the Van Oosterom–Strackee
    /// triangle formula), covers 4π/64 sr.
    #[test]
    fn equal_area_cells_cover_equal_solid_angles() {
        let tri = |a: [f64; 3], b: [f64; 3], c: [f64; 3]| {
            let dot = |p: [f64; 3], q: [f64; 3]| p[0] * q[0] + p[1] * q[1] + p[2] * q[2];
            let cross = [b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2], b[0] * c[1] - b[1] * c[0]];
            let num = dot(a, cross).abs();
            let den = 1.0 + dot(a, b) + dot(b, c) + dot(c, a);
            2.0 * num.atan2(den)
        };
        let p = |x: f64, y: f64| equal_area_square_to_sphere([x as f32, y as f32]).map(|v| v as f64);
        let (n, m) = (8, 64);
        let mut total = 0.0;
        for cy in 0..n {
            for cx in 0..n {
                let mut area = 0.0;
                for j in 0..m {
                    for i in 0..m {
                        let s = 1.0 / (n * m) as f64;
                        let (x0, y0) = ((cx * m + i) as f64 * s, (cy * m + j) as f64 * s);
                        let (a, b, c, d) = (p(x0, y0), p(x0 + s, y0), p(x0 + s, y0 + s), p(x0, y0 + s));
                        area += tri(a, b, c) + tri(a, c, d);
                    }
                }
                assert!((area / (4.0 * PI / (n * n) as f64) - 1.0).abs() < 1e-3, "cell ({cx}, {cy}): {area}");
                total += area;
            }
        }
        assert!((total / (4.0 * PI) - 1.0).abs() < 1e-4);
    }
}
