//! Perlin noise and its sums (book §10.6; pbrt-v4 `util/noise.{h,cpp}`):
//! gradient noise on the integer lattice with Perlin's improved quintic
//! weight, fractional Brownian motion and turbulence with the number of
//! octaves limited by the screen-space footprint (antialiasing by
//! clamping, book §10.6.2).
//!
//! The permutation table is Ken Perlin's reference permutation of 0..255,
//! repeated once, as pbrt-v4 embeds it (`NoisePerm` in `util/noise.cpp`).

use glam::Vec3;

const PERM_SIZE: usize = 256;

/// Perlin's permutation (numbers from pbrt-v4 `util/noise.cpp` `NoisePerm`,
/// first half; the second half repeats it).
const PERM_HALF: [u8; PERM_SIZE] = [
    151, 160, 137, 91, 90, 15, 131, 13, 201, 95, 96, 53, 194, 233, 7, 225, 140, 36, 103, 30, 69,
    142, 8, 99, 37, 240, 21, 10, 23, 190, 6, 148, 247, 120, 234, 75, 0, 26, 197, 62, 94, 252, 219,
    203, 117, 35, 11, 32, 57, 177, 33, 88, 237, 149, 56, 87, 174, 20, 125, 136, 171, 168, 68, 175,
    74, 165, 71, 134, 139, 48, 27, 166, 77, 146, 158, 231, 83, 111, 229, 122, 60, 211, 133, 230,
    220, 105, 92, 41, 55, 46, 245, 40, 244, 102, 143, 54, 65, 25, 63, 161, 1, 216, 80, 73, 209, 76,
    132, 187, 208, 89, 18, 169, 200, 196, 135, 130, 116, 188, 159, 86, 164, 100, 109, 198, 173, 186,
    3, 64, 52, 217, 226, 250, 124, 123, 5, 202, 38, 147, 118, 126, 255, 82, 85, 212, 207, 206, 59,
    227, 47, 16, 58, 17, 182, 189, 28, 42, 223, 183, 170, 213, 119, 248, 152, 2, 44, 154, 163, 70,
    221, 153, 101, 155, 167, 43, 172, 9, 129, 22, 39, 253, 19, 98, 108, 110, 79, 113, 224, 232, 178,
    185, 112, 104, 218, 246, 97, 228, 251, 34, 242, 193, 238, 210, 144, 12, 191, 179, 162, 241, 81,
    51, 145, 235, 249, 14, 239, 107, 49, 192, 214, 31, 181, 199, 106, 157, 184, 84, 204, 176, 115,
    121, 50, 45, 127, 4, 150, 254, 138, 236, 205, 93, 222, 114, 67, 29, 24, 72, 243, 141, 128, 195,
    78, 66, 215, 61, 156, 180,
];

#[inline]
fn perm(i: usize) -> usize {
    PERM_HALF[i & (PERM_SIZE - 1)] as usize
}

/// The gradient at lattice point `(x, y, z)` dotted with the offset
/// `(dx, dy, dz)`: one of Perlin's 12 edge directions (16 entries), chosen
/// by hashing the point through the permutation.
#[inline]
fn grad(x: usize, y: usize, z: usize, dx: f32, dy: f32, dz: f32) -> f32 {
    let h = perm(perm(perm(x) + y) + z) & 15;
    let u = if h < 8 || h == 12 || h == 13 { dx } else { dy };
    let v = if h < 4 || h == 12 || h == 13 { dy } else { dz };
    (if h & 1 != 0 { -u } else { u }) + (if h & 2 != 0 { -v } else { v })
}

/// Perlin's quintic fade `6t⁵ − 15t⁴ + 10t³`.
#[inline]
fn noise_weight(t: f32) -> f32 {
    let t3 = t * t * t;
    let t4 = t3 * t;
    6.0 * t4 * t - 15.0 * t4 + 10.0 * t3
}

#[inline]
fn lerp(t: f32, a: f32, b: f32) -> f32 {
    (1.0 - t) * a + t * b
}

/// pbrt-v4's `Clamp`: `low` below, `high` above, else the value (NaN stays
/// NaN; never panics, unlike `f32::clamp` with `low > high`).
#[inline]
pub(crate) fn clamp(v: f32, low: f32, high: f32) -> f32 {
    if v < low {
        low
    } else if v > high {
        high
    } else {
        v
    }
}

/// pbrt-v4's `SmoothStep(x, a, b)`.
#[inline]
fn smooth_step(x: f32, a: f32, b: f32) -> f32 {
    if a == b {
        return if x < a { 0.0 } else { 1.0 };
    }
    let t = clamp((x - a) / (b - a), 0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Perlin noise at `(x, y, z)`, in about [−1, 1] and zero on the lattice
/// (pbrt-v4 `Noise`). Coordinates are first reduced modulo 2³⁰ so the cell
/// offsets stay exact.
pub fn noise(x: f32, y: f32, z: f32) -> f32 {
    const LIMIT: f32 = (1u32 << 30) as f32;
    let (x, y, z) = (x % LIMIT, y % LIMIT, z % LIMIT);
    let (fx, fy, fz) = (x.floor(), y.floor(), z.floor());
    let (dx, dy, dz) = (x - fx, y - fy, z - fz);
    // Reduced to [0, 255]; `as i32` of a floor within ±2^30 is exact.
    let cell = |f: f32| (f as i32 & (PERM_SIZE as i32 - 1)) as usize;
    let (ix, iy, iz) = (cell(fx), cell(fy), cell(fz));
    let w000 = grad(ix, iy, iz, dx, dy, dz);
    let w100 = grad(ix + 1, iy, iz, dx - 1.0, dy, dz);
    let w010 = grad(ix, iy + 1, iz, dx, dy - 1.0, dz);
    let w110 = grad(ix + 1, iy + 1, iz, dx - 1.0, dy - 1.0, dz);
    let w001 = grad(ix, iy, iz + 1, dx, dy, dz - 1.0);
    let w101 = grad(ix + 1, iy, iz + 1, dx - 1.0, dy, dz - 1.0);
    let w011 = grad(ix, iy + 1, iz + 1, dx, dy - 1.0, dz - 1.0);
    let w111 = grad(ix + 1, iy + 1, iz + 1, dx - 1.0, dy - 1.0, dz - 1.0);
    let (wx, wy, wz) = (noise_weight(dx), noise_weight(dy), noise_weight(dz));
    let x00 = lerp(wx, w000, w100);
    let x10 = lerp(wx, w010, w110);
    let x01 = lerp(wx, w001, w101);
    let x11 = lerp(wx, w011, w111);
    let y0 = lerp(wy, x00, x10);
    let y1 = lerp(wy, x01, x11);
    lerp(wz, y0, y1)
}

/// [`noise`] at a point.
#[inline]
pub fn noise_p(p: Vec3) -> f32 {
    noise(p.x, p.y, p.z)
}

/// A forward-difference gradient of the noise (step 0.01; pbrt-v4 `DNoise`).
pub fn dnoise(p: Vec3) -> Vec3 {
    let delta = 0.01;
    let n = noise_p(p);
    let shifted = Vec3::new(
        noise_p(p + Vec3::new(delta, 0.0, 0.0)),
        noise_p(p + Vec3::new(0.0, delta, 0.0)),
        noise_p(p + Vec3::new(0.0, 0.0, delta)),
    );
    (shifted - Vec3::splat(n)) / delta
}

/// How many octaves the footprint allows: `−1 − log2(len²)/2` clamped to
/// `[0, max_octaves]`, where `len` is the longer screen-space derivative
/// (the highest frequency kept is below the Nyquist limit of the sampling
/// rate).
#[inline]
fn octave_count(dpdx: Vec3, dpdy: Vec3, max_octaves: i32) -> f32 {
    let len2 = dpdx.length_squared().max(dpdy.length_squared());
    clamp(-1.0 - len2.log2() / 2.0, 0.0, max_octaves as f32)
}

/// Fractional Brownian motion: `Σ ωⁱ noise(1.99ⁱ p)` over the octaves the
/// footprint allows, the last one faded in (pbrt-v4 `FBm`).
pub fn fbm(p: Vec3, dpdx: Vec3, dpdy: Vec3, omega: f32, max_octaves: i32) -> f32 {
    let n = octave_count(dpdx, dpdy, max_octaves);
    let n_int = n.floor() as i32;
    let (mut sum, mut lambda, mut o) = (0.0f32, 1.0f32, 1.0f32);
    for _ in 0..n_int {
        sum += o * noise_p(lambda * p);
        lambda *= 1.99;
        o *= omega;
    }
    let n_partial = n - n_int as f32;
    sum + o * smooth_step(n_partial, 0.3, 0.7) * noise_p(lambda * p)
}

/// Turbulence: as [`fbm`] with `|noise|`; the octaves the footprint drops
/// contribute their average 0.2 each (pbrt-v4 `Turbulence`, including its
/// accounting: the faded octave and the first dropped one share a weight).
pub fn turbulence(p: Vec3, dpdx: Vec3, dpdy: Vec3, omega: f32, max_octaves: i32) -> f32 {
    let n = octave_count(dpdx, dpdy, max_octaves);
    let n_int = n.floor() as i32;
    let (mut sum, mut lambda, mut o) = (0.0f32, 1.0f32, 1.0f32);
    for _ in 0..n_int {
        sum += o * noise_p(lambda * p).abs();
        lambda *= 1.99;
        o *= omega;
    }
    let n_partial = n - n_int as f32;
    sum += o * lerp(smooth_step(n_partial, 0.3, 0.7), 0.2, noise_p(lambda * p).abs());
    for _ in n_int..max_octaves {
        sum += o * 0.2;
        o *= omega;
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permutation_is_a_permutation() {
        let mut seen = [false; PERM_SIZE];
        for &v in &PERM_HALF {
            assert!(!seen[v as usize], "{v} twice");
            seen[v as usize] = true;
        }
    }
}
