//! MIP map pyramid and lookups (`src/textures/mipmap.rs`), against
//! closed forms: box filtering preserves the mean, bilinear interpolation
//! reproduces texels at their centres, trilinear is the stated blend of two
//! hand-built levels, EWA of a constant is the constant, EWA at level 0 is
//! the Gaussian-weighted average of the texels in the ellipse (computed
//! here by brute force with the exact Gaussian), a footprint wider than the
//! image gives the image mean.

use glam::{Vec2, Vec3};
use pbrt::color::RgbColorSpace;
use pbrt::image::{Image, WrapMode};
use pbrt::textures::mipmap::{FilterFunction, MIPMap, MIPMapFilterOptions};

/// Deterministic values in [0, 1) (a 32-bit LCG).
fn values(n: usize, seed: u32) -> Vec<f32> {
    let mut s = seed.wrapping_mul(747796405).wrapping_add(2891336453);
    (0..n)
        .map(|_| {
            s = s.wrapping_mul(1664525).wrapping_add(1013904223);
            (s >> 8) as f32 / (1u32 << 24) as f32
        })
        .collect()
}

fn gray(res: [i32; 2], v: Vec<f32>) -> Image {
    Image::from_f32(v, res, &["Y"]).unwrap()
}

fn mipmap(image: Image, filter: FilterFunction, wrap: WrapMode) -> MIPMap {
    let options = MIPMapFilterOptions { filter, max_anisotropy: 8.0 };
    MIPMap::new(image, RgbColorSpace::srgb(), wrap, options, false).unwrap()
}

fn mean(img: &Image) -> f64 {
    let [w, h] = img.resolution();
    let mut s = 0.0f64;
    for y in 0..h {
        for x in 0..w {
            s += img.get_channel([x, y], 0, WrapMode::Clamp.into()) as f64;
        }
    }
    s / (w * h) as f64
}

#[test]
fn pyramid_levels_keep_the_mean() {
    // Power of two, not square: 16×8 → 8×4 → 4×2 → 2×1 → 1×1.
    let v = values(16 * 8, 1);
    let m0: f64 = v.iter().map(|&x| x as f64).sum::<f64>() / v.len() as f64;
    let m = mipmap(gray([16, 8], v), FilterFunction::Bilinear, WrapMode::Repeat);
    let res: Vec<[i32; 2]> = (0..m.levels()).map(|i| m.level_resolution(i)).collect();
    assert_eq!(res, vec![[16, 8], [8, 4], [4, 2], [2, 1], [1, 1]]);
    for i in 0..m.levels() {
        assert!((mean(m.level(i)) - m0).abs() < 1e-5, "level {i}: {} vs {m0}", mean(m.level(i)));
    }

    // Not a power of two: level 0 is resampled up to 16×8; the box levels
    // keep its mean exactly and the resampling keeps a smooth image's mean
    // closely.
    let (w, h) = (13, 7);
    let smooth: Vec<f32> = (0..w * h)
        .map(|i| {
            let (x, y) = ((i % w) as f32, (i / w) as f32);
            0.5 + 0.3 * (0.4 * x).sin() * (0.5 * y).cos()
        })
        .collect();
    let m1: f64 = smooth.iter().map(|&x| x as f64).sum::<f64>() / smooth.len() as f64;
    let m = mipmap(gray([w, h], smooth), FilterFunction::Bilinear, WrapMode::Clamp);
    assert_eq!(m.level_resolution(0), [16, 8]);
    let l0 = mean(m.level(0));
    assert!((l0 - m1).abs() < 0.02 * m1, "resampled mean {l0} vs {m1}");
    for i in 1..m.levels() {
        assert!((mean(m.level(i)) - l0).abs() < 1e-5);
    }
}

#[test]
fn bilinear_and_point_return_texels() {
    let (w, h) = (16, 8);
    let v = values(w * h, 2);
    for filter in [FilterFunction::Bilinear, FilterFunction::Trilinear, FilterFunction::Point, FilterFunction::Ewa] {
        let m = mipmap(gray([w as i32, h as i32], v.clone()), filter, WrapMode::Repeat);
        for y in 0..h {
            for x in 0..w {
                let st = Vec2::new((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
                let got: f32 = m.filter(st, Vec2::ZERO, Vec2::ZERO);
                assert!((got - v[y * w + x]).abs() < 1e-6, "{filter:?} at ({x},{y}): {got} vs {}", v[y * w + x]);
            }
        }
    }
    // Point lookups anywhere inside a texel give that texel.
    let m = mipmap(gray([w as i32, h as i32], v.clone()), FilterFunction::Point, WrapMode::Repeat);
    for (i, u) in values(200, 3).chunks(2).enumerate() {
        let st = Vec2::new(u[0], u[1]);
        let (x, y) = ((u[0] * w as f32) as usize, (u[1] * h as f32) as usize);
        let got: f32 = m.filter(st, Vec2::ZERO, Vec2::ZERO);
        assert_eq!(got, v[y * w + x], "sample {i} at {st}");
    }
}

#[test]
fn bilinear_between_texels_is_the_weighted_sum() {
    let (w, h) = (8, 4);
    let v = values(w * h, 4);
    let m = mipmap(gray([w as i32, h as i32], v.clone()), FilterFunction::Bilinear, WrapMode::Clamp);
    // Between texels (2,1), (3,1), (2,2), (3,2) at fractions 0.3, 0.6.
    let st = Vec2::new((2.5 + 0.3) / w as f32, (1.5 + 0.6) / h as f32);
    let at = |x: usize, y: usize| v[y * w + x];
    let want = 0.7 * 0.4 * at(2, 1) + 0.3 * 0.4 * at(3, 1) + 0.7 * 0.6 * at(2, 2) + 0.3 * 0.6 * at(3, 2);
    let got: f32 = m.filter(st, Vec2::ZERO, Vec2::ZERO);
    assert!((got - want).abs() < 1e-5, "{got} vs {want}");
}

/// The 2×2 box reduction of a `w`×`h` row-major image.
fn box_down(v: &[f32], w: usize, h: usize) -> Vec<f32> {
    let mut out = Vec::new();
    for y in 0..h / 2 {
        for x in 0..w / 2 {
            let s = v[2 * y * w + 2 * x] + v[2 * y * w + 2 * x + 1] + v[(2 * y + 1) * w + 2 * x] + v[(2 * y + 1) * w + 2 * x + 1];
            out.push(s / 4.0);
        }
    }
    out
}

#[test]
fn trilinear_blends_the_two_levels() {
    let v = values(64, 5);
    let l1 = box_down(&v, 8, 8); // 4×4
    let l2 = box_down(&l1, 4, 4); // 2×2
    let m = mipmap(gray([8, 8], v), FilterFunction::Trilinear, WrapMode::Clamp);
    assert_eq!(m.levels(), 4);
    // Level 1.25 = (levels − 1) + log2(width): width = 2^(1.25 − 3).
    let width = 2f32.powf(1.25 - 3.0);
    let d = Vec2::new(width / 2.0, 0.0);
    // The centre of level-1 texel (1,1): bilinear there is the texel; on
    // level 2 it lies a quarter of the way from texel (0,0) to (1,1).
    let st = Vec2::new(1.5 / 4.0, 1.5 / 4.0);
    let b2 = 0.75 * 0.75 * l2[0] + 0.25 * 0.75 * l2[1] + 0.75 * 0.25 * l2[2] + 0.25 * 0.25 * l2[3];
    let want = 0.75 * l1[4 + 1] + 0.25 * b2;
    let got: f32 = m.filter(st, d, Vec2::ZERO);
    assert!((got - want).abs() < 1e-5, "{got} vs {want}");
    // The bilinear filter stays on level 1 for the same footprint.
    let mb = mipmap(gray([8, 8], values(64, 5)), FilterFunction::Bilinear, WrapMode::Clamp);
    let got: f32 = mb.filter(st, d, Vec2::ZERO);
    assert!((got - l1[5]).abs() < 1e-5);
}

#[test]
fn wide_footprints_give_the_mean() {
    let v = values(16 * 16, 6);
    let m0 = v.iter().sum::<f32>() / v.len() as f32;
    for filter in [FilterFunction::Point, FilterFunction::Bilinear, FilterFunction::Trilinear, FilterFunction::Ewa] {
        let m = mipmap(gray([16, 16], v.clone()), filter, WrapMode::Repeat);
        let got: f32 = m.filter(Vec2::new(0.3, 0.7), Vec2::new(2.0, 0.5), Vec2::new(-0.5, 2.0));
        assert!((got - m0).abs() < 1e-5, "{filter:?}: {got} vs {m0}");
    }
}

#[test]
fn ewa_of_a_constant_is_the_constant() {
    let m = mipmap(gray([16, 16], vec![0.3; 256]), FilterFunction::Ewa, WrapMode::Repeat);
    let footprints = [
        (Vec2::new(0.01, 0.0), Vec2::new(0.0, 0.01)),
        (Vec2::new(0.2, 0.1), Vec2::new(-0.01, 0.02)),
        (Vec2::new(0.3, 0.0), Vec2::new(0.0, 1e-6)), // clamped anisotropy
        (Vec2::new(1e-3, 2e-3), Vec2::new(3e-3, -1e-3)),
        (Vec2::ZERO, Vec2::ZERO),
    ];
    for (a, b) in footprints {
        for st in [Vec2::new(0.5, 0.5), Vec2::new(0.01, 0.99), Vec2::new(-3.2, 7.7)] {
            let got: f32 = m.filter(st, a, b);
            assert!((got - 0.3).abs() < 1e-6, "{a} {b} at {st}: {got}");
        }
    }
}

/// A `n`×`n` checkerboard of `cell`-texel squares, 0 and 1.
fn checker(n: usize, cell: usize) -> Vec<f32> {
    (0..n * n).map(|i| (((i % n) / cell + (i / n) / cell) % 2) as f32).collect()
}

#[test]
fn ewa_of_a_checkerboard_averages_wide_footprints() {
    // One-texel checks: every level above 0 is 0.5.
    let m = mipmap(gray([32, 32], checker(32, 1)), FilterFunction::Ewa, WrapMode::Repeat);
    for (a, b) in [
        (Vec2::new(5.0, 0.0), Vec2::new(0.0, 5.0)),
        (Vec2::new(0.3, 0.2), Vec2::new(-0.1, 0.15)),
        (Vec2::new(0.1, 0.0), Vec2::new(0.0, 0.08)),
    ] {
        let got: f32 = m.filter(Vec2::new(0.37, 0.61), a, b);
        assert!((got - 0.5).abs() < 1e-5, "{a} {b}: {got}");
    }
}

#[test]
fn ewa_at_level_zero_is_the_gaussian_average() {
    let n = 32usize;
    let v = values(n * n, 7);
    let m = mipmap(gray([n as i32, n as i32], v.clone()), FilterFunction::Ewa, WrapMode::Clamp);
    // Minor axis under one texel (so level 0), ratio 4.
    let cases = [
        (Vec2::new(3.0, 2.0) / 32.0, Vec2::new(-0.5, 0.75) / 32.0, Vec2::new(0.41, 0.53)),
        (Vec2::new(0.0, 4.0) / 32.0, Vec2::new(0.9, 0.0) / 32.0, Vec2::new(0.6, 0.45)),
        (Vec2::new(2.5, -2.5) / 32.0, Vec2::new(0.6, 0.6) / 32.0, Vec2::new(0.5, 0.5)),
    ];
    for (d0, d1, st) in cases {
        // Heckbert's EWA in texel units: the ellipse of the Jacobian
        // columns d0, d1, convolved with a one-texel reconstruction filter.
        let (p, a, b) = (st * n as f32 - Vec2::splat(0.5), d0 * n as f32, d1 * n as f32);
        let (aa, bb, cc) = (
            (a.y * a.y + b.y * b.y + 1.0) as f64,
            (-2.0 * (a.x * a.y + b.x * b.y)) as f64,
            (a.x * a.x + b.x * b.x + 1.0) as f64,
        );
        let f = aa * cc - bb * bb / 4.0;
        let (mut sum, mut wsum) = (0.0f64, 0.0f64);
        for y in 0..n {
            for x in 0..n {
                let (ds, dt) = (x as f64 - p.x as f64, y as f64 - p.y as f64);
                let r2 = (aa * ds * ds + bb * ds * dt + cc * dt * dt) / f;
                if r2 < 1.0 {
                    let w = (-2.0 * r2).exp() - (-2.0f64).exp();
                    sum += w * v[y * n + x] as f64;
                    wsum += w;
                }
            }
        }
        let want = sum / wsum;
        let got: f32 = m.filter(st, d0, d1);
        assert!((got as f64 - want).abs() < 0.01, "{d0} {d1}: {got} vs {want}");
    }
}

#[test]
fn ewa_follows_the_ellipse_orientation() {
    // Vertical stripes 2 texels wide: a footprint long along y keeps a
    // stripe's value, one long along x averages across the stripes.
    let n = 64usize;
    let v: Vec<f32> = (0..n * n).map(|i| (((i % n) / 2) % 2) as f32).collect();
    let m = mipmap(gray([n as i32, n as i32], v), FilterFunction::Ewa, WrapMode::Repeat);
    let st = Vec2::new(3.0 / 64.0, 0.5); // the centre of the stripe of 1s over x in [2, 4)
    let along: f32 = m.filter(st, Vec2::new(0.0, 0.12), Vec2::new(0.5 / 64.0, 0.0));
    let across: f32 = m.filter(st, Vec2::new(0.25, 0.0), Vec2::new(0.0, 0.5 / 64.0));
    assert!(along > 0.99, "along the stripes: {along}");
    assert!((across - 0.5).abs() < 0.1, "across the stripes: {across}");
}

#[test]
fn rgb_lookups_and_wrap_modes() {
    let data: Vec<f32> = (0..4 * 4 * 3).map(|i| i as f32 / 48.0).collect();
    let img = Image::from_f32(data.clone(), [4, 4], &["R", "G", "B"]).unwrap();
    let texel = |x: usize, y: usize| Vec3::new(data[(y * 4 + x) * 3], data[(y * 4 + x) * 3 + 1], data[(y * 4 + x) * 3 + 2]);
    let opts = MIPMapFilterOptions { filter: FilterFunction::Point, max_anisotropy: 8.0 };
    let rep = MIPMap::new(img.clone(), RgbColorSpace::srgb(), WrapMode::Repeat, opts, false).unwrap();
    let black = MIPMap::new(img.clone(), RgbColorSpace::srgb(), WrapMode::Black, opts, false).unwrap();
    let clamp = MIPMap::new(img, RgbColorSpace::srgb(), WrapMode::Clamp, opts, false).unwrap();
    // Texel (1, 2) and its copies one period away.
    let st = Vec2::new(1.5 / 4.0, 2.5 / 4.0);
    let got: Vec3 = rep.filter(st, Vec2::ZERO, Vec2::ZERO);
    assert_eq!(got, texel(1, 2));
    let got: Vec3 = rep.filter(st + Vec2::new(1.0, -2.0), Vec2::ZERO, Vec2::ZERO);
    assert_eq!(got, texel(1, 2));
    let got: Vec3 = black.filter(st + Vec2::new(1.0, 0.0), Vec2::ZERO, Vec2::ZERO);
    assert_eq!(got, Vec3::ZERO);
    let got: Vec3 = clamp.filter(Vec2::new(7.0, -3.0), Vec2::ZERO, Vec2::ZERO);
    assert_eq!(got, texel(3, 0));
    // Float lookups of an RGB image with the bilinear filter average the
    // channels (pbrt-v4 `Bilerp<Float>`).
    let bil = MIPMap::new(
        Image::from_f32((0..48).map(|i| i as f32 / 48.0).collect(), [4, 4], &["R", "G", "B"]).unwrap(),
        RgbColorSpace::srgb(),
        WrapMode::Clamp,
        MIPMapFilterOptions { filter: FilterFunction::Bilinear, max_anisotropy: 8.0 },
        false,
    )
    .unwrap();
    let got: f32 = bil.filter(st, Vec2::ZERO, Vec2::ZERO);
    let t = texel(1, 2);
    assert!((got - (t.x + t.y + t.z) / 3.0).abs() < 1e-6);
}

#[test]
fn top_only_keeps_the_average() {
    let v = values(64, 8);
    let m0 = v.iter().sum::<f32>() / 64.0;
    let opts = MIPMapFilterOptions { filter: FilterFunction::Bilinear, max_anisotropy: 8.0 };
    let m = MIPMap::new(gray([8, 8], v), RgbColorSpace::srgb(), WrapMode::Repeat, opts, true).unwrap();
    assert_eq!(m.levels(), 1);
    let got: f32 = m.filter(Vec2::new(0.2, 0.9), Vec2::ZERO, Vec2::ZERO);
    assert!((got - m0).abs() < 1e-5);
}

#[test]
fn absurd_coordinates_do_not_panic() {
    for filter in [FilterFunction::Point, FilterFunction::Bilinear, FilterFunction::Trilinear, FilterFunction::Ewa] {
        for wrap in [WrapMode::Repeat, WrapMode::Clamp, WrapMode::Black, WrapMode::OctahedralSphere] {
            let m = mipmap(gray([8, 8], values(64, 9)), filter, wrap);
            for st in [Vec2::new(1e30, -1e30), Vec2::new(f32::NAN, 0.5), Vec2::new(f32::INFINITY, 0.0)] {
                for d in [Vec2::ZERO, Vec2::new(1e-30, 0.0), Vec2::new(f32::NAN, 1.0), Vec2::new(1e30, 1e-30)] {
                    let _: f32 = m.filter(st, d, Vec2::new(0.0, 1e-3));
                    let _: Vec3 = m.filter(st, d, d);
                }
            }
        }
    }
}
