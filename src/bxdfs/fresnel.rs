//! Fresnel reflectance (book §9.3.5–9.3.6; pbrt-v4 `util/scattering.h`
//! `FrDielectric`, `FrComplex`): the unpolarised reflectance of a smooth
//! interface between dielectrics, and of a conductor whose index of
//! refraction is complex (`eta + i k`), per sampled wavelength.

use crate::spectrum::{SampledSpectrum, N_SPECTRUM_SAMPLES};

/// Reflectance of a dielectric interface for incident `cos θi` (negative
/// when arriving from inside) and relative index `eta` (inside over
/// outside). 1 under total internal reflection.
#[inline]
pub fn fr_dielectric(cos_theta_i: f32, eta: f32) -> f32 {
    let mut cos_i = cos_theta_i.clamp(-1.0, 1.0);
    let mut eta = eta;
    if cos_i < 0.0 {
        eta = 1.0 / eta;
        cos_i = -cos_i;
    }
    let sin2_i = 1.0 - cos_i * cos_i;
    let sin2_t = sin2_i / (eta * eta);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).max(0.0).sqrt();
    let r_parl = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
    let r_perp = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
    (r_parl * r_parl + r_perp * r_perp) / 2.0
}

/// A complex number, just what the conductor Fresnel term needs.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Complex {
    re: f32,
    im: f32,
}

impl Complex {
    fn new(re: f32, im: f32) -> Complex {
        Complex { re, im }
    }
    fn real(re: f32) -> Complex {
        Complex { re, im: 0.0 }
    }
    fn add(self, o: Complex) -> Complex {
        Complex::new(self.re + o.re, self.im + o.im)
    }
    fn sub(self, o: Complex) -> Complex {
        Complex::new(self.re - o.re, self.im - o.im)
    }
    fn mul(self, o: Complex) -> Complex {
        Complex::new(self.re * o.re - self.im * o.im, self.re * o.im + self.im * o.re)
    }
    fn scale(self, s: f32) -> Complex {
        Complex::new(self.re * s, self.im * s)
    }
    /// Squared magnitude.
    fn norm(self) -> f32 {
        self.re * self.re + self.im * self.im
    }
    fn div(self, o: Complex) -> Complex {
        let d = o.norm();
        Complex::new(
            (self.re * o.re + self.im * o.im) / d,
            (self.im * o.re - self.re * o.im) / d,
        )
    }
    /// The principal square root (real part ≥ 0).
    fn sqrt(self) -> Complex {
        let n = self.norm().sqrt();
        if n == 0.0 {
            return Complex::real(0.0);
        }
        let t1 = (0.5 * (n + self.re.abs())).sqrt();
        let t2 = 0.5 * self.im / t1;
        if self.re >= 0.0 {
            Complex::new(t1, t2)
        } else {
            Complex::new(t2.abs(), t1.copysign(self.im))
        }
    }
}

/// Reflectance of a conductor with complex index `eta + i k` for incident
/// `cos θi` (clamped to [0, 1]).
pub fn fr_complex(cos_theta_i: f32, eta: f32, k: f32) -> f32 {
    let cos_i = cos_theta_i.clamp(0.0, 1.0);
    let eta = Complex::new(eta, k);
    let sin2_i = 1.0 - cos_i * cos_i;
    let sin2_t = Complex::real(sin2_i).div(eta.mul(eta));
    let cos_t = Complex::real(1.0).sub(sin2_t).sqrt();
    let eci = eta.scale(cos_i);
    let r_parl = eci.sub(cos_t).div(eci.add(cos_t));
    let ect = eta.mul(cos_t);
    let ci = Complex::real(cos_i);
    let r_perp = ci.sub(ect).div(ci.add(ect));
    (r_parl.norm() + r_perp.norm()) / 2.0
}

/// [`fr_complex`] at each sampled wavelength.
pub fn fr_complex_spectrum(cos_theta_i: f32, eta: SampledSpectrum, k: SampledSpectrum) -> SampledSpectrum {
    let mut r = SampledSpectrum::splat(0.0);
    for i in 0..N_SPECTRUM_SAMPLES {
        r[i] = fr_complex(cos_theta_i, eta[i], k[i]);
    }
    r
}
