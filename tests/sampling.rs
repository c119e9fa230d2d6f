//! Sampling functions (`util::sampling`) against independent truth: sample
//! histograms against closed-form bin probabilities by Pearson's chi-square
//! test (significance 1e-4 per test, fixed seeds), densities that integrate
//! to 1 (closed form or Monte Carlo with a stated tolerance), and inverses
//! that round-trip. Solid angles used as truth are computed here in f64 by
//! Van Oosterom and Strackee's formula, independently of the library.

mod stats;

use std::f64::consts::PI;

use glam::{DVec3, Vec2, Vec3};
use pbrt::util::sampling::*;
use stats::{assert_chi_square, TestRng};

const N: usize = 200_000;

/// A stratified-ish stream of `u ∈ [0,1)²` (independent random numbers).
fn us(seed: u64, n: usize) -> impl Iterator<Item = Vec2> {
    let mut rng = TestRng::new(seed);
    (0..n).map(move |_| Vec2::new(rng.f32(), rng.f32()))
}

fn phi_of(v: DVec3) -> f64 {
    let p = v.y.atan2(v.x);
    if p < 0.0 {
        p + 2.0 * PI
    } else {
        p
    }
}

#[test]
fn statistics_helpers_work() {
    stats::self_check();
}

/// Histogram of directions by (z, φ) cells: `nz` cells in z over
/// `[z0, z1]`, `np` in φ; `cdf_z(z)` is the closed-form probability of a
/// height at most z.
fn check_directions(
    name: &str,
    dirs: impl Iterator<Item = Vec3>,
    z0: f64,
    z1: f64,
    cdf_z: impl Fn(f64) -> f64,
) {
    let (nz, np) = (20, 24);
    let mut obs = vec![0.0; nz * np];
    let mut n = 0usize;
    for d in dirs {
        let d = d.as_dvec3();
        assert!((d.length() - 1.0).abs() < 1e-5, "{name}: not unit: {d}");
        let iz = (((d.z - z0) / (z1 - z0)) * nz as f64)
            .floor()
            .clamp(0.0, nz as f64 - 1.0) as usize;
        let ip = ((phi_of(d) / (2.0 * PI)) * np as f64)
            .floor()
            .clamp(0.0, np as f64 - 1.0) as usize;
        obs[iz * np + ip] += 1.0;
        n += 1;
    }
    let mut exp = vec![0.0; nz * np];
    for iz in 0..nz {
        let (a, b) = (
            z0 + (z1 - z0) * iz as f64 / nz as f64,
            z0 + (z1 - z0) * (iz + 1) as f64 / nz as f64,
        );
        let p = (cdf_z(b) - cdf_z(a)) / np as f64;
        for ip in 0..np {
            exp[iz * np + ip] = p * n as f64;
        }
    }
    assert_chi_square(name, &obs, &exp);
}

#[test]
fn uniform_sphere_and_hemisphere() {
    check_directions(
        "uniform sphere",
        us(1, N).map(sample_uniform_sphere),
        -1.0,
        1.0,
        |z| (z + 1.0) / 2.0,
    );
    check_directions(
        "uniform hemisphere",
        us(2, N).map(sample_uniform_hemisphere),
        0.0,
        1.0,
        |z| z,
    );
    assert!((uniform_sphere_pdf() as f64 - 1.0 / (4.0 * PI)).abs() < 1e-8);
    assert!((uniform_hemisphere_pdf() as f64 - 1.0 / (2.0 * PI)).abs() < 1e-8);
    for u in us(3, 1000) {
        let u = u.clamp(Vec2::splat(1e-3), Vec2::splat(0.999));
        assert!((invert_uniform_sphere_sample(sample_uniform_sphere(u)) - u).length() < 1e-4);
        assert!(
            (invert_uniform_hemisphere_sample(sample_uniform_hemisphere(u)) - u).length() < 1e-4
        );
    }
}

#[test]
fn cosine_hemisphere() {
    // P(cos θ ≤ z) = z² for density cos θ / π.
    check_directions(
        "cosine hemisphere",
        us(4, N).map(sample_cosine_hemisphere),
        0.0,
        1.0,
        |z| z * z,
    );
    // The density integrates to 1: ∫ cos θ / π dω by a fine midpoint rule.
    let nt = 400;
    let mut sum = 0.0;
    for i in 0..nt {
        // dω = dz dφ; the integrand does not depend on φ.
        let z = (i as f64 + 0.5) / nt as f64;
        sum += cosine_hemisphere_pdf(z as f32) as f64 * (1.0 / nt as f64) * 2.0 * PI;
    }
    assert!((sum - 1.0).abs() < 1e-4, "{sum}");
    for u in us(5, 1000) {
        let u = u.clamp(Vec2::splat(1e-3), Vec2::splat(0.999));
        let back = invert_cosine_hemisphere_sample(sample_cosine_hemisphere(u));
        assert!((back - u).length() < 1e-3, "{u} -> {back}");
    }
}

#[test]
fn uniform_cone() {
    for cos_max in [0.3f32, 0.9, 0.999] {
        let c = cos_max as f64;
        check_directions(
            &format!("uniform cone {cos_max}"),
            us(6, N).map(|u| sample_uniform_cone(u, cos_max)),
            c,
            1.0,
            |z| (z - c) / (1.0 - c),
        );
        let pdf = uniform_cone_pdf(cos_max) as f64;
        assert!((pdf * 2.0 * PI * (1.0 - c) - 1.0).abs() < 1e-5);
        for u in us(7, 200) {
            let u = u.clamp(Vec2::splat(1e-2), Vec2::splat(0.99));
            let back = invert_uniform_cone_sample(sample_uniform_cone(u, cos_max), cos_max);
            assert!(
                (back - u).length() < 2e-3 / (1.0 - cos_max).sqrt(),
                "{u} -> {back}"
            );
        }
    }
}

/// Histogram of points on the unit disk by (r², φ) cells, which have equal
/// area.
fn check_disk(name: &str, pts: impl Iterator<Item = Vec2>) {
    let (nr, np) = (16, 24);
    let mut obs = vec![0.0; nr * np];
    let mut n = 0;
    for p in pts {
        let p = p.as_dvec2();
        let r2 = p.length_squared();
        assert!(r2 <= 1.0 + 1e-6, "{name}: outside the disk");
        let ir = ((r2 * nr as f64) as usize).min(nr - 1);
        let ip =
            ((phi_of(DVec3::new(p.x, p.y, 0.0)) / (2.0 * PI) * np as f64) as usize).min(np - 1);
        obs[ir * np + ip] += 1.0;
        n += 1;
    }
    let exp = vec![n as f64 / (nr * np) as f64; nr * np];
    assert_chi_square(name, &obs, &exp);
}

#[test]
fn disks() {
    check_disk(
        "concentric disk",
        us(8, N).map(sample_uniform_disk_concentric),
    );
    check_disk("polar disk", us(9, N).map(sample_uniform_disk_polar));
    for u in us(10, 2000) {
        let back = invert_uniform_disk_concentric_sample(sample_uniform_disk_concentric(u));
        assert!((back - u).length() < 1e-4, "{u} -> {back}");
    }
}

/// Index of the level-k midpoint-subdivision sub-triangle (n = 2^k cells
/// per edge) holding barycentrics (b1, b2): `2 (i n + j) + upper`.
fn subtriangle_index(b1: f64, b2: f64, n: usize) -> usize {
    let (x, y) = (b1.max(0.0) * n as f64, b2.max(0.0) * n as f64);
    let i = (x.floor() as usize).min(n - 1);
    let j = (y.floor() as usize).min(n - 1 - i);
    let upper = i + j + 1 < n && (x - i as f64) + (y - j as f64) > 1.0;
    2 * (i * n + j) + upper as usize
}

/// The sub-triangles as barycentric (b1, b2) corners, by index.
fn subtriangles(n: usize) -> Vec<(usize, [(f64, f64); 3])> {
    let f = |k: usize| k as f64 / n as f64;
    let mut out = Vec::new();
    for i in 0..n {
        for j in 0..n - i {
            out.push((
                2 * (i * n + j),
                [(f(i), f(j)), (f(i + 1), f(j)), (f(i), f(j + 1))],
            ));
            if i + j + 1 < n {
                out.push((
                    2 * (i * n + j) + 1,
                    [(f(i + 1), f(j)), (f(i + 1), f(j + 1)), (f(i), f(j + 1))],
                ));
            }
        }
    }
    out
}

#[test]
fn uniform_triangle() {
    // Level-3 midpoint subdivision: 64 congruent sub-triangles.
    let n = 8usize;
    let mut obs = vec![0.0; 2 * n * n];
    for u in us(11, N) {
        let b = sample_uniform_triangle(u);
        assert!(
            b.iter().all(|&x| (-1e-6..=1.0 + 1e-6).contains(&x))
                && (b[0] + b[1] + b[2] - 1.0).abs() < 1e-5
        );
        obs[subtriangle_index(b[1] as f64, b[2] as f64, n)] += 1.0;
    }
    let mut exp = vec![0.0; 2 * n * n];
    let cells = subtriangles(n);
    assert_eq!(cells.len(), n * n);
    for (k, _) in cells {
        exp[k] = N as f64 / (n * n) as f64;
    }
    assert_chi_square("uniform triangle", &obs, &exp);
    for u in us(12, 2000) {
        let back = invert_uniform_triangle_sample(sample_uniform_triangle(u));
        assert!((back - u).length() < 1e-5, "{u} -> {back}");
    }
}

#[test]
fn linear_and_bilinear() {
    for (a, b) in [(1.0f32, 3.0f32), (0.0, 1.0), (2.0, 0.0), (0.5, 0.5)] {
        let nb = 40;
        let mut obs = vec![0.0; nb];
        let mut rng = TestRng::new(13);
        for _ in 0..N {
            let x = sample_linear(rng.f32(), a, b) as f64;
            assert!((0.0..1.0).contains(&x));
            obs[((x * nb as f64) as usize).min(nb - 1)] += 1.0;
        }
        // ∫ 2 lerp(x, a, b) / (a + b) over a bin, exactly.
        let cdf = |x: f64| (2.0 * a as f64 * x + (b - a) as f64 * x * x) / (a + b) as f64;
        let exp: Vec<f64> = (0..nb)
            .map(|i| (cdf((i + 1) as f64 / nb as f64) - cdf(i as f64 / nb as f64)) * N as f64)
            .collect();
        assert_chi_square(&format!("linear {a} {b}"), &obs, &exp);
        for i in 1..100 {
            let u = i as f32 / 100.0;
            assert!((invert_linear_sample(sample_linear(u, a, b), a, b) - u).abs() < 1e-5);
        }
    }
    for w in [
        [1.0f32, 2.0, 3.0, 4.0],
        [0.01, 1.0, 1.0, 0.01],
        [5.0, 0.0, 0.0, 0.0],
    ] {
        let nb = 16;
        let mut obs = vec![0.0; nb * nb];
        for u in us(14, N) {
            let p = sample_bilinear(u, &w);
            let (i, j) = (
                ((p.x * nb as f32) as usize).min(nb - 1),
                ((p.y * nb as f32) as usize).min(nb - 1),
            );
            obs[j * nb + i] += 1.0;
        }
        // A bilinear function's mean over a cell is its value at the
        // centre, so each cell's mass is exact.
        let sum: f64 = w.iter().map(|&x| x as f64).sum();
        let f = |x: f64, y: f64| {
            4.0 * ((1.0 - x) * (1.0 - y) * w[0] as f64
                + x * (1.0 - y) * w[1] as f64
                + (1.0 - x) * y * w[2] as f64
                + x * y * w[3] as f64)
                / sum
        };
        let mut exp = vec![0.0; nb * nb];
        let mut total = 0.0;
        for j in 0..nb {
            for i in 0..nb {
                let c = f((i as f64 + 0.5) / nb as f64, (j as f64 + 0.5) / nb as f64)
                    / (nb * nb) as f64;
                exp[j * nb + i] = c * N as f64;
                total += c;
                let pdf = bilinear_pdf(
                    Vec2::new((i as f32 + 0.5) / nb as f32, (j as f32 + 0.5) / nb as f32),
                    &w,
                ) as f64;
                assert!(
                    (pdf - f((i as f64 + 0.5) / nb as f64, (j as f64 + 0.5) / nb as f64)).abs()
                        < 1e-5
                );
            }
        }
        assert!((total - 1.0).abs() < 1e-9);
        assert_chi_square(&format!("bilinear {w:?}"), &obs, &exp);
        for u in us(15, 1000) {
            let u = u.clamp(Vec2::splat(1e-3), Vec2::splat(0.999));
            let back = invert_bilinear_sample(sample_bilinear(u, &w), &w);
            assert!((back - u).length() < 1e-3, "{w:?}: {u} -> {back}");
        }
    }
}

/// Solid angle of the triangle (a, b, c) seen from `p`, in f64.
fn solid_angle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let (a, b, c) = (
        (a - p).normalize(),
        (b - p).normalize(),
        (c - p).normalize(),
    );
    (2.0 * a
        .dot(b.cross(c))
        .atan2(1.0 + a.dot(b) + a.dot(c) + b.dot(c)))
    .abs()
}

fn rand_point(rng: &mut TestRng, r: f64) -> DVec3 {
    DVec3::new(rng.range(-r, r), rng.range(-r, r), rng.range(-r, r))
}

#[test]
fn spherical_triangle() {
    let mut rng = TestRng::new(16);
    let mut tested = 0;
    while tested < 12 {
        let v = [
            rand_point(&mut rng, 1.0),
            rand_point(&mut rng, 1.0),
            rand_point(&mut rng, 1.0),
        ];
        let p = rand_point(&mut rng, 2.5);
        let omega = solid_angle(p, v[0], v[1], v[2]);
        if !(0.01..3.0).contains(&omega) || (v[1] - v[0]).cross(v[2] - v[0]).length() < 0.1 {
            continue;
        }
        tested += 1;
        let vf = v.map(|x| x.as_vec3());
        let pf = p.as_vec3();
        // Sub-triangles of the planar triangle (level-2 subdivision: 16);
        // each one's probability is its own solid angle over the whole.
        let n = 4usize;
        let at = |(b1, b2): (f64, f64)| v[0] + (v[1] - v[0]) * b1 + (v[2] - v[0]) * b2;
        let mut exp = vec![0.0; 2 * n * n];
        for (k, c) in subtriangles(n) {
            exp[k] = solid_angle(p, at(c[0]), at(c[1]), at(c[2])) / omega * N as f64;
        }
        let mut obs = vec![0.0; 2 * n * n];
        for u in us(17 + tested as u64, N) {
            let (b, pdf) = sample_spherical_triangle(&vf, pf, u);
            assert!(
                ((pdf as f64) * omega - 1.0).abs() < 1e-3,
                "pdf {pdf} vs 1/{omega}"
            );
            obs[subtriangle_index(b[1] as f64, b[2] as f64, n)] += 1.0;
        }
        assert_chi_square(&format!("spherical triangle {tested}"), &obs, &exp);
        // Inversion: u → direction → u.
        for u in us(99, 300) {
            let u = u.clamp(Vec2::splat(0.01), Vec2::splat(0.99));
            let (b, _) = sample_spherical_triangle(&vf, pf, u);
            let q = b[0] * vf[0] + b[1] * vf[1] + b[2] * vf[2];
            let back = invert_spherical_triangle_sample(&vf, pf, (q - pf).normalize());
            assert!(
                (back - u).length() < 5e-3,
                "{u} -> {back} (solid angle {omega})"
            );
        }
    }
}

#[test]
fn spherical_rectangle() {
    let mut rng = TestRng::new(18);
    for t in 0..10 {
        let s = rand_point(&mut rng, 1.0);
        let ex = rand_point(&mut rng, 1.0);
        let ey = rand_point(&mut rng, 1.0);
        let ey = (ey - ex * ey.dot(ex) / ex.length_squared()).normalize() * rng.range(0.3, 1.5);
        let p = s
            + ex * rng.range(-1.0, 2.0)
            + ey * rng.range(-1.0, 2.0)
            + ex.cross(ey).normalize() * rng.range(-2.0, 2.0);
        let (sf, exf, eyf, pf) = (s.as_vec3(), ex.as_vec3(), ey.as_vec3(), p.as_vec3());
        let corner = |a: f64, b: f64| s + ex * a + ey * b;
        let cell_omega = |a0: f64, a1: f64, b0: f64, b1: f64| {
            solid_angle(p, corner(a0, b0), corner(a1, b0), corner(a1, b1))
                + solid_angle(p, corner(a0, b0), corner(a1, b1), corner(a0, b1))
        };
        let omega = cell_omega(0.0, 1.0, 0.0, 1.0);
        if omega < 2e-3 {
            continue;
        }
        let n = 6usize;
        let mut exp = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                let f = |k: usize| k as f64 / n as f64;
                exp[j * n + i] = cell_omega(f(i), f(i + 1), f(j), f(j + 1)) / omega * N as f64;
            }
        }
        let mut obs = vec![0.0; n * n];
        for u in us(40 + t, N) {
            let (q, pdf) = sample_spherical_rectangle(pf, sf, exf, eyf, u);
            assert!(
                ((pdf as f64) * omega - 1.0).abs() < 2e-3,
                "pdf {pdf} vs 1/{omega}"
            );
            let d = q.as_dvec3() - s;
            let (a, b) = (
                d.dot(ex) / ex.length_squared(),
                d.dot(ey) / ey.length_squared(),
            );
            assert!(
                (-1e-3..=1.001).contains(&a) && (-1e-3..=1.001).contains(&b),
                "off the rectangle: {a} {b}"
            );
            let (i, j) = (
                ((a * n as f64) as usize).min(n - 1),
                ((b * n as f64) as usize).min(n - 1),
            );
            obs[j * n + i] += 1.0;
        }
        assert_chi_square(
            &format!("spherical rectangle {t} (Ω = {omega:.3})"),
            &obs,
            &exp,
        );
        for u in us(60 + t, 300) {
            let u = u.clamp(Vec2::splat(0.01), Vec2::splat(0.99));
            let (q, _) = sample_spherical_rectangle(pf, sf, exf, eyf, u);
            let back = invert_spherical_rectangle_sample(pf, sf, exf, eyf, q);
            assert!((back - u).length() < 5e-3, "{u} -> {back} (Ω = {omega})");
        }
    }
}

#[test]
fn piecewise_constant() {
    let f = [0.0f32, 1.0, 4.0, 0.5, 0.0, 2.5];
    let d = PiecewiseConstant1D::with_domain(&f, -1.0, 2.0);
    let total: f64 = f.iter().map(|&x| x as f64).sum();
    assert!((d.integral() as f64 - total * 3.0 / 6.0).abs() < 1e-5);
    let mut obs = vec![0.0; f.len()];
    let mut rng = TestRng::new(19);
    for _ in 0..N {
        let (x, pdf, o) = d.sample(rng.f32());
        assert!((-1.0..=2.0).contains(&x));
        let bin = (((x + 1.0) / 3.0 * 6.0) as usize).min(5);
        assert_eq!(bin, o);
        assert!((pdf - d.pdf(x)).abs() < 1e-5);
        obs[bin] += 1.0;
        let back = d.invert(x).unwrap();
        let (x2, _, _) = d.sample(back);
        assert!((x2 - x).abs() < 1e-4);
    }
    let exp: Vec<f64> = f.iter().map(|&x| x as f64 / total * N as f64).collect();
    assert_chi_square("piecewise constant 1D", &obs, &exp);

    let (nu, nv) = (5, 4);
    let func: Vec<f32> = (0..nu * nv)
        .map(|i| ((i * 7) % 5) as f32 + 0.25 * (i % 3) as f32)
        .collect();
    let d2 = PiecewiseConstant2D::new(&func, nu, nv);
    let total: f64 = func.iter().map(|&x| x as f64).sum();
    let mut obs = vec![0.0; nu * nv];
    for u in us(20, N) {
        let (p, pdf) = d2.sample(u);
        let (i, j) = (
            ((p.x * nu as f32) as usize).min(nu - 1),
            ((p.y * nv as f32) as usize).min(nv - 1),
        );
        obs[j * nu + i] += 1.0;
        // Density = f / mean(f) over the unit square.
        let want = func[j * nu + i] as f64 / (total / (nu * nv) as f64);
        assert!((pdf as f64 - want).abs() < 1e-4 && (d2.pdf(p) as f64 - want).abs() < 1e-4);
    }
    let exp: Vec<f64> = func.iter().map(|&x| x as f64 / total * N as f64).collect();
    assert_chi_square("piecewise constant 2D", &obs, &exp);
    for u in us(21, 500) {
        let (p, _) = d2.sample(u);
        let back = d2.invert(p).unwrap();
        assert!((back - u).length() < 1e-4, "{u} -> {back}");
    }
    // All zero: sampled uniformly, density reported as 0 (pbrt-v4).
    let z = PiecewiseConstant1D::new(&[0.0, 0.0]);
    assert_eq!(z.sample(0.75).0, 0.75);
    assert_eq!(z.sample(0.75).1, 0.0);
}

#[test]
fn discrete_and_heuristics() {
    let w = [1.0f32, 0.0, 3.0];
    let mut counts = [0.0; 3];
    let mut rng = TestRng::new(22);
    for _ in 0..N {
        let (i, pmf, rem) = sample_discrete(&w, rng.f32()).unwrap();
        assert!((pmf - w[i] / 4.0).abs() < 1e-7 && (0.0..1.0).contains(&rem));
        counts[i] += 1.0;
    }
    assert_eq!(counts[1], 0.0);
    assert_chi_square(
        "discrete",
        &[counts[0], counts[2]],
        &[N as f64 / 4.0, 3.0 * N as f64 / 4.0],
    );
    assert!(sample_discrete(&[], 0.5).is_none());
    assert!((power_heuristic(1, 1.0, 1, 3.0) - 0.1).abs() < 1e-6);
    assert!((balance_heuristic(1, 1.0, 1, 3.0) - 0.25).abs() < 1e-6);
}
