//! Textures (`src/textures/`): mappings against finite differences, the
//! checkerboard's closed-form filtering against brute-force integration,
//! noise properties, image textures against the sRGB formula, and texture
//! creation from parsed scenes (values by hand, sharing, errors with their
//! locations).

mod common;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Vec2, Vec3};
use pbrt::color::RgbColorSpace;
use pbrt::scene::builder::BasicSceneBuilder;
use pbrt::scene::description::SceneDescription;
use pbrt::scene::options::PbrtOptions;
use pbrt::scene::parser::parse_string;
use pbrt::scene::SceneError;
use pbrt::spectrum::{SampledSpectrum, SampledWavelengths};
use pbrt::textures::checkerboard::{checkerboard, CheckerboardMapping};
use pbrt::textures::mapping::{Mapping2DKind, TextureMapping2D, TextureMapping3D};
use pbrt::textures::noise::{fbm, noise, turbulence};
use pbrt::textures::{create_textures, FloatTexture, NamedTextures, SpectrumTexture, TextureEvalContext};
use pbrt::util::error::Reporter;
use pbrt::util::transform::Transform;

// ---------------------------------------------------------------------------
// Helpers

fn ctx_uv(uv: Vec2, dudx: f32, dudy: f32, dvdx: f32, dvdy: f32) -> TextureEvalContext {
    TextureEvalContext { uv, dudx, dudy, dvdx, dvdy, ..Default::default() }
}

fn ctx_p(p: Vec3, dpdx: Vec3, dpdy: Vec3) -> TextureEvalContext {
    TextureEvalContext { p, dpdx, dpdy, n: Vec3::Z, ..Default::default() }
}

/// Deterministic values in [0, 1).
fn values(n: usize, seed: u32) -> Vec<f32> {
    let mut s = seed.wrapping_mul(747796405).wrapping_add(2891336453);
    (0..n)
        .map(|_| {
            s = s.wrapping_mul(1664525).wrapping_add(1013904223);
            (s >> 8) as f32 / (1u32 << 24) as f32
        })
        .collect()
}

fn lambda() -> SampledWavelengths {
    SampledWavelengths::sample_uniform(0.37)
}

/// A fresh scratch folder for this test, removed when the guard is dropped.
fn temp_dir() -> common::TestDir {
    common::temp_dir("textures")
}

fn parse_with(options: PbrtOptions, text: &str) -> (SceneDescription, Reporter) {
    let mut b = BasicSceneBuilder::new(options, Reporter::silent());
    parse_string(&mut b, text).unwrap();
    let (desc, rep) = b.into_parts();
    (desc.unwrap(), rep)
}

fn textures_with(options: PbrtOptions, text: &str) -> (Result<NamedTextures, SceneError>, Reporter) {
    let (desc, mut rep) = parse_with(options, text);
    (create_textures(&desc, &mut rep), rep)
}

fn textures(body: &str) -> NamedTextures {
    let (t, rep) = textures_with(PbrtOptions::default(), &format!("WorldBegin\n{body}\n"));
    match t {
        Ok(t) => t,
        Err(e) => panic!("{e} (diagnostics {:?})", rep.diagnostics),
    }
}

fn texture_error(body: &str) -> SceneError {
    match textures_with(PbrtOptions::default(), &format!("WorldBegin\n{body}\n")).0 {
        Ok(_) => panic!("expected an error"),
        Err(e) => e,
    }
}

fn float(t: &NamedTextures, name: &str) -> Arc<FloatTexture> {
    t.float.get(name).cloned().unwrap_or_else(|| panic!("no float texture {name}"))
}

fn close(a: f32, b: f32, tol: f32) -> bool {
    (a - b).abs() <= tol
}

#[track_caller]
fn assert_spectra_close(a: SampledSpectrum, b: SampledSpectrum, tol: f32) {
    for i in 0..4 {
        assert!(close(a[i], b[i], tol * b[i].abs().max(1.0)), "{a:?} vs {b:?}");
    }
}

// ---------------------------------------------------------------------------
// Mappings

/// Central differences of the mapping's (s, t) along the context's own
/// screen-space steps, against the derivatives it reports.
#[track_caller]
fn check_2d_derivatives(map: &TextureMapping2D, ctx: TextureEvalContext) {
    // Steps of 0.1 pixel: large enough for f32 differences, small enough
    // for the curvature of the spherical and cylindrical maps.
    let h = 0.1f32;
    let c = map.map(&ctx);
    let step = |k: f32, x: bool| {
        let mut q = ctx;
        let (dp, du, dv) = if x { (ctx.dpdx, ctx.dudx, ctx.dvdx) } else { (ctx.dpdy, ctx.dudy, ctx.dvdy) };
        q.p += k * dp;
        q.uv += k * Vec2::new(du, dv);
        map.map(&q).st
    };
    let fd_x = (step(h, true) - step(-h, true)) / (2.0 * h);
    let fd_y = (step(h, false) - step(-h, false)) / (2.0 * h);
    let tol = |v: f32| 2e-3 * v.abs().max(0.05);
    for (name, fd, d) in [
        ("ds/dx", fd_x.x, c.dsdx),
        ("dt/dx", fd_x.y, c.dtdx),
        ("ds/dy", fd_y.x, c.dsdy),
        ("dt/dy", fd_y.y, c.dtdy),
    ] {
        assert!(close(fd, d, tol(fd)), "{:?} {name}: finite difference {fd}, mapping {d}", map.kind);
    }
}

fn placement() -> Transform {
    Transform::translate(Vec3::new(0.3, -0.2, 0.5))
        * Transform::rotate(35.0, Vec3::new(1.0, 2.0, 0.5).normalize())
        * Transform::scale(1.5, 0.8, 1.2)
}

#[test]
fn mapping_derivatives_match_finite_differences() {
    let texture_from_render = placement().inverse();
    let maps = [
        TextureMapping2D::uv(2.0, -3.0, 0.1, 0.4),
        TextureMapping2D::new(Mapping2DKind::Spherical { texture_from_render }),
        TextureMapping2D::new(Mapping2DKind::Cylindrical { texture_from_render }),
        TextureMapping2D::new(Mapping2DKind::Planar {
            texture_from_render,
            vs: Vec3::new(1.0, 0.5, -0.2),
            vt: Vec3::new(-0.3, 0.2, 1.1),
            ds: 0.25,
            dt: -0.5,
        }),
    ];
    // Points away from the poles and from the φ = 0 seam in texture space.
    let points = [Vec3::new(-0.7, 0.9, 0.6), Vec3::new(-1.1, -0.4, 1.3), Vec3::new(0.9, 1.4, -0.2)];
    for map in &maps {
        for (i, &p_tex) in points.iter().enumerate() {
            let p = placement().apply_point(p_tex);
            let ctx = TextureEvalContext {
                p,
                dpdx: Vec3::new(0.02, -0.01, 0.015) * (i + 1) as f32,
                dpdy: Vec3::new(-0.005, 0.02, 0.01),
                uv: Vec2::new(0.3, 0.7),
                dudx: 0.01,
                dudy: -0.02,
                dvdx: 0.015,
                dvdy: 0.004,
                ..Default::default()
            };
            check_2d_derivatives(map, ctx);
        }
    }
}

#[test]
fn mapping_values_by_hand() {
    let id = Transform::IDENTITY;
    let uv = TextureMapping2D::uv(2.0, 3.0, 0.5, -1.0).map(&ctx_uv(Vec2::new(0.25, 0.5), 1.0, 2.0, 3.0, 4.0));
    assert_eq!((uv.st, uv.dsdx, uv.dsdy, uv.dtdx, uv.dtdy), (Vec2::new(1.0, 0.5), 2.0, 4.0, 9.0, 12.0));
    // Spherical: +x is θ = π/2, φ = 0; +y is φ = π/2.
    let sph = TextureMapping2D::new(Mapping2DKind::Spherical { texture_from_render: id });
    let c = sph.map(&ctx_p(Vec3::new(0.0, 2.0, 0.0), Vec3::ZERO, Vec3::ZERO));
    assert!((c.st - Vec2::new(0.5, 0.25)).length() < 1e-6, "{}", c.st);
    // Cylindrical: s = (π + atan2(y, x))/2π, t = z.
    let cyl = TextureMapping2D::new(Mapping2DKind::Cylindrical { texture_from_render: id });
    let c = cyl.map(&ctx_p(Vec3::new(1.0, 0.0, 0.7), Vec3::ZERO, Vec3::ZERO));
    assert!((c.st - Vec2::new(0.5, 0.7)).length() < 1e-6, "{}", c.st);
    // The texture space is the inverse of the placement.
    let t = Transform::translate(Vec3::new(0.0, 0.0, 5.0));
    let planar = TextureMapping2D::new(Mapping2DKind::Planar {
        texture_from_render: t.inverse(),
        vs: Vec3::X,
        vt: Vec3::Z,
        ds: 0.0,
        dt: 0.0,
    });
    let c = planar.map(&ctx_p(Vec3::new(0.25, 9.0, 5.5), Vec3::new(1.0, 0.0, 2.0), Vec3::ZERO));
    assert_eq!((c.st, c.dsdx, c.dtdx), (Vec2::new(0.25, 0.5), 1.0, 2.0));
    let m3 = TextureMapping3D::new(&t).map(&ctx_p(Vec3::new(1.0, 2.0, 3.0), Vec3::X, Vec3::Y));
    assert_eq!((m3.p, m3.dpdx, m3.dpdy), (Vec3::new(1.0, 2.0, -2.0), Vec3::X, Vec3::Y));
}

// ---------------------------------------------------------------------------
// Checkerboard

/// The point checkerboard: 0 where ⌊s⌋ + ⌊t⌋ (+ ⌊z⌋) is even, else 1.
fn point_checker(c: &[f32]) -> f32 {
    (c.iter().map(|v| v.floor() as i64).sum::<i64>().rem_euclid(2)) as f32
}

/// Midpoint-rule nodes and weights of the triangle filter of half-width `r`
/// (weight `(r − |u|)/r²`, integral 1).
fn triangle_nodes(r: f32, n: usize) -> Vec<(f32, f64)> {
    let h = 2.0 * r as f64 / n as f64;
    (0..n)
        .map(|i| {
            let u = -r as f64 + (i as f64 + 0.5) * h;
            (u as f32, (r as f64 - u.abs()) / (r as f64 * r as f64) * h)
        })
        .collect()
}

#[test]
fn checkerboard_filter_matches_brute_force_2d() {
    let map = CheckerboardMapping::TwoD(TextureMapping2D::uv(1.0, 1.0, 0.0, 0.0));
    let cases = [
        (Vec2::new(0.3, 0.8), [0.2, -0.1, 0.05, 0.3]),
        (Vec2::new(2.95, -1.02), [0.05, 0.02, -0.04, 0.01]),
        (Vec2::new(-0.5, 0.5), [0.9, 0.1, 0.2, -1.3]),
        (Vec2::new(10.01, 3.5), [0.004, 0.0, 0.0, 0.002]),
        (Vec2::new(0.5, 0.5), [0.1, 0.1, 0.1, 0.1]), // no edge inside: the point value
    ];
    for (uv, d) in cases {
        let ctx = ctx_uv(uv, d[0], d[1], d[2], d[3]);
        let got = checkerboard(&ctx, &map);
        // pbrt-v4's footprint: a separable triangle of half-width 1.5 × the
        // larger derivative on each axis.
        let rs = 1.5 * d[0].abs().max(d[1].abs());
        let rt = 1.5 * d[2].abs().max(d[3].abs());
        let (ns, nt) = (triangle_nodes(rs, 1000), triangle_nodes(rt, 1000));
        let mut want = 0.0f64;
        for &(u, wu) in &ns {
            for &(v, wv) in &nt {
                want += wu * wv * point_checker(&[uv.x + u, uv.y + v]) as f64;
            }
        }
        assert!((got as f64 - want).abs() < 3e-3, "at {uv} {d:?}: closed form {got}, brute force {want}");
    }
}

#[test]
fn checkerboard_filter_matches_brute_force_3d() {
    let map = CheckerboardMapping::ThreeD(TextureMapping3D::new(&Transform::IDENTITY));
    let cases = [
        (Vec3::new(0.1, 0.95, -0.3), Vec3::new(0.2, 0.1, 0.05), Vec3::new(-0.1, 0.05, 0.3)),
        (Vec3::new(1.97, 0.5, 4.02), Vec3::new(0.03, 0.0, 0.02), Vec3::new(0.01, 0.4, 0.0)),
    ];
    for (p, dx, dy) in cases {
        let got = checkerboard(&ctx_p(p, dx, dy), &map);
        let r = dx.abs().max(dy.abs()) * 1.5;
        let nodes = [triangle_nodes(r.x, 120), triangle_nodes(r.y, 120), triangle_nodes(r.z, 120)];
        let mut want = 0.0f64;
        for &(a, wa) in &nodes[0] {
            for &(b, wb) in &nodes[1] {
                for &(c, wc) in &nodes[2] {
                    want += wa * wb * wc * point_checker(&[p.x + a, p.y + b, p.z + c]) as f64;
                }
            }
        }
        assert!((got as f64 - want).abs() < 0.02, "at {p}: closed form {got}, brute force {want}");
    }
}

#[test]
fn checkerboard_texture_blends_its_two_textures() {
    let t = textures(
        r#"Texture "a" "float" "constant" "float value" 0.25
        Texture "c" "float" "checkerboard" "texture tex1" "a" "float tex2" 2 "float uscale" 2 "float vscale" 2"#,
    );
    let c = float(&t, "c");
    // (u, v) = (0.1, 0.1) → (s, t) = (0.2, 0.2): even square, tex1.
    assert_eq!(c.evaluate(&ctx_uv(Vec2::new(0.1, 0.1), 0.0, 0.0, 0.0, 0.0)), 0.25);
    // (0.6, 0.1) → (1.2, 0.2): odd, tex2.
    assert_eq!(c.evaluate(&ctx_uv(Vec2::new(0.6, 0.1), 0.0, 0.0, 0.0, 0.0)), 2.0);
    // A footprint far wider than a square averages the two.
    let v = c.evaluate(&ctx_uv(Vec2::new(0.6, 0.1), 30.0, 0.0, 0.0, 30.0));
    assert!(close(v, 0.5 * (0.25 + 2.0), 1e-2), "{v}");
    // --disable-texture-filtering: the same wide footprint is ignored.
    let opts = PbrtOptions { disable_texture_filtering: true, ..PbrtOptions::default() };
    let (t, _) = textures_with(opts, "WorldBegin\nTexture \"c\" \"float\" \"checkerboard\"\n");
    let c = float(&t.unwrap(), "c");
    assert_eq!(c.evaluate(&ctx_uv(Vec2::new(0.6, 0.1), 30.0, 0.0, 0.0, 30.0)), 1.0);
    // 3D, in texture space (here scaled by 1/2): tex1 (1) where the floors
    // of the texture-space point sum to an even number.
    let t = textures("Scale 2 2 2\nTexture \"c3\" \"float\" \"checkerboard\" \"integer dimension\" 3");
    let c3 = float(&t, "c3");
    assert_eq!(c3.evaluate(&ctx_p(Vec3::new(0.5, 0.5, 0.5), Vec3::ZERO, Vec3::ZERO)), 1.0);
    assert_eq!(c3.evaluate(&ctx_p(Vec3::new(2.5, 0.5, 0.5), Vec3::ZERO, Vec3::ZERO)), 0.0);
    assert_eq!(c3.evaluate(&ctx_p(Vec3::new(2.5, 2.5, 0.5), Vec3::ZERO, Vec3::ZERO)), 1.0);
}

// ---------------------------------------------------------------------------
// Noise

#[test]
fn noise_properties() {
    // Gradient noise vanishes on the lattice.
    for (x, y, z) in [(0.0, 0.0, 0.0), (3.0, -7.0, 12.0), (255.0, 256.0, -1.0)] {
        assert_eq!(noise(x, y, z), 0.0);
    }
    let u = values(30000, 11);
    let pts: Vec<Vec3> = u.chunks(3).map(|c| Vec3::new(c[0], c[1], c[2]) * 50.0 - Vec3::splat(25.0)).collect();
    let n: Vec<f32> = pts.iter().map(|p| noise(p.x, p.y, p.z)).collect();
    assert!(n.iter().all(|v| v.abs() <= 1.05), "noise outside [-1, 1]");
    let mean = n.iter().map(|&v| v as f64).sum::<f64>() / n.len() as f64;
    let var = n.iter().map(|&v| (v as f64 - mean).powi(2)).sum::<f64>() / n.len() as f64;
    // 10⁴ samples: the standard error of the mean is about 0.002.
    assert!(mean.abs() < 0.02, "mean {mean}");
    assert!(var > 0.01, "variance {var}");
    // Continuous (the gradients are bounded by a small constant).
    for p in pts.iter().take(500) {
        let d = noise(p.x + 1e-3, p.y, p.z) - noise(p.x, p.y, p.z);
        assert!(d.abs() < 1e-2, "jump {d} at {p}");
    }
    // Periodic with period 256 on the lattice permutation.
    let a = noise(1.3, 2.7, 0.4);
    assert!(close(a, noise(1.3 + 256.0, 2.7, 0.4 - 256.0), 1e-4));
}

#[test]
fn fbm_and_turbulence_octave_limits() {
    let p = Vec3::new(0.37, 1.21, -2.6);
    let wide = Vec3::splat(2.0);
    let tiny = Vec3::splat(1e-6);
    // A footprint of a unit or more leaves no octave.
    assert_eq!(fbm(p, wide, wide, 0.5, 8), 0.0);
    // One octave allowed: exactly the noise.
    assert_eq!(fbm(p, tiny, tiny, 0.5, 1), noise(p.x, p.y, p.z));
    // Two: noise(p) + ω noise(1.99 p).
    let q = 1.99 * p;
    assert!(close(fbm(p, tiny, tiny, 0.3, 2), noise(p.x, p.y, p.z) + 0.3 * noise(q.x, q.y, q.z), 1e-6));
    // Turbulence with no octave: the average 0.2 for the faded octave and for
    // each of the octaves dropped (pbrt-v4's accounting).
    let omega = 0.5f32;
    let want = 0.2 + (0..8).map(|i| 0.2 * omega.powi(i)).sum::<f32>();
    assert!(close(turbulence(p, wide, wide, omega, 8), want, 1e-6));
    // One octave: |noise| plus 0.2·ω for the faded octave after it.
    assert!(close(turbulence(p, tiny, tiny, omega, 1), noise(p.x, p.y, p.z).abs() + 0.2 * omega, 1e-6));
    // No panic for nonsensical octave counts.
    let _ = fbm(p, tiny, tiny, 0.5, -3);
    let _ = turbulence(p, Vec3::ZERO, Vec3::ZERO, 0.5, -3);
}

#[test]
fn procedural_textures_from_a_scene() {
    let t = textures(
        r#"Texture "f" "float" "fbm"
        Texture "w" "float" "wrinkled" "integer octaves" 3
        Texture "wind" "float" "windy"
        Texture "d" "float" "dots" "float inside" 5 "float outside" -1
        Texture "b" "float" "bilerp" "float v00" 1 "float v10" 2 "float v01" 3 "float v11" 4
        Texture "m" "spectrum" "marble""#,
    );
    let ctx = ctx_p(Vec3::new(0.4, 0.2, 0.9), Vec3::splat(1e-4), Vec3::splat(1e-4));
    let c = Vec3::new(0.4, 0.2, 0.9);
    assert!(close(float(&t, "f").evaluate(&ctx), fbm(c, Vec3::splat(1e-4), Vec3::splat(1e-4), 0.5, 8), 1e-6));
    assert!(close(float(&t, "w").evaluate(&ctx), turbulence(c, Vec3::splat(1e-4), Vec3::splat(1e-4), 0.5, 3), 1e-6));
    let wide = ctx_p(c, Vec3::splat(100.0), Vec3::ZERO);
    assert_eq!(float(&t, "wind").evaluate(&wide), 0.0);
    // Bilerp at (s, t) = (0.25, 0.5): by hand.
    let b = float(&t, "b").evaluate(&ctx_uv(Vec2::new(0.25, 0.5), 0.0, 0.0, 0.0, 0.0));
    let want = 0.75 * 0.5 * 1.0 + 0.25 * 0.5 * 2.0 + 0.75 * 0.5 * 3.0 + 0.25 * 0.5 * 4.0;
    assert!(close(b, want, 1e-6));
    // Dots: a cell centre is inside its dot exactly when the cell has one
    // (the noise at the cell centre is positive; the dot centre moves by at
    // most 0.15 per axis, inside the radius 0.35).
    let d = float(&t, "d");
    let (mut with, mut without) = (0, 0);
    for i in 0..20 {
        for j in 0..20 {
            let st = Vec2::new(i as f32, j as f32);
            let has = noise(i as f32 + 0.5, j as f32 + 0.5, 0.5) > 0.0;
            let v = d.evaluate(&ctx_uv(st, 0.0, 0.0, 0.0, 0.0));
            assert_eq!(v, if has { 5.0 } else { -1.0 }, "cell {i},{j}");
            // A cell corner is never inside (0.35 or more from any dot centre on
            // each axis).
            let corner = d.evaluate(&ctx_uv(st + Vec2::splat(0.5), 0.0, 0.0, 0.0, 0.0));
            assert_eq!(corner, -1.0);
            if has { with += 1 } else { without += 1 }
        }
    }
    assert!(with > 50 && without > 50, "{with} cells with dots, {without} without");
    // Marble is an albedo: within [0, 1].
    let m = t.albedo.get("m").unwrap();
    for p in values(300, 12).chunks(3) {
        let s = m.evaluate(&ctx_p(Vec3::new(p[0], p[1], p[2]) * 10.0, Vec3::ZERO, Vec3::ZERO), &lambda());
        assert!((0..4).all(|i| (0.0..=1.0).contains(&s[i])), "{s:?}");
    }
}

// ---------------------------------------------------------------------------
// Constant, scale, mix, directionmix

#[test]
fn scale_mix_directionmix_by_hand() {
    let t = textures(
        r#"Texture "a" "float" "constant" "float value" 0.25
        Texture "b" "float" "constant" "float value" 0.75
        Texture "m" "float" "mix" "texture tex1" "a" "texture tex2" "b" "float amount" 0.3
        Texture "mt" "float" "mix" "texture tex1" "a" "texture tex2" "b" "texture amount" "m"
        Texture "s" "float" "scale" "texture tex" "m" "float scale" 2
        Texture "st" "float" "scale" "texture tex" "m" "texture scale" "b"
        Texture "same" "float" "scale" "texture tex" "a"
        Texture "same2" "float" "scale" "float tex" 1 "texture scale" "b"
        AttributeBegin
          Rotate 90 1 0 0
          Texture "dm" "float" "directionmix" "texture tex1" "a" "texture tex2" "b" "vector3 dir" [0 0 1]
        AttributeEnd
        Texture "sa" "spectrum" "constant" "spectrum value" [300 0.2 900 0.2]
        Texture "sb" "spectrum" "constant" "blackbody value" 5000
        Texture "sm" "spectrum" "mix" "texture tex1" "sa" "spectrum tex2" [300 0.6 900 0.6] "float amount" 0.25
        Texture "ss" "spectrum" "scale" "texture tex" "sm" "float scale" 3
        Texture "sd" "spectrum" "directionmix" "texture tex1" "sa" "texture tex2" "sb""#,
    );
    let ctx = TextureEvalContext { n: Vec3::new(0.0, 0.6, 0.8), ..Default::default() };
    let f = |name: &str| float(&t, name).evaluate(&ctx);
    assert_eq!(f("a"), 0.25);
    assert!(close(f("m"), 0.7 * 0.25 + 0.3 * 0.75, 1e-6));
    let m = 0.7 * 0.25 + 0.3 * 0.75;
    assert!(close(f("mt"), (1.0 - m) * 0.25 + m * 0.75, 1e-6));
    assert!(close(f("s"), 2.0 * m, 1e-6));
    assert!(close(f("st"), 0.75 * m, 1e-6));
    // A constant scale of 1 is folded away, whichever side it is on.
    assert!(Arc::ptr_eq(&float(&t, "same"), &float(&t, "a")));
    assert!(Arc::ptr_eq(&float(&t, "same2"), &float(&t, "b")));
    // dir (0,0,1) rotated 90° about x is (0,−1,0): |n·dir| = 0.6.
    assert!(close(f("dm"), 0.6 * 0.25 + 0.4 * 0.75, 1e-6));
    let l = lambda();
    for map in [&t.albedo, &t.unbounded, &t.illuminant] {
        let s = |name: &str| map.get(name).unwrap().evaluate(&ctx, &l);
        assert_spectra_close(s("sm"), SampledSpectrum::splat(0.75 * 0.2 + 0.25 * 0.6), 1e-6);
        assert_spectra_close(s("ss"), SampledSpectrum::splat(3.0 * (0.75 * 0.2 + 0.25 * 0.6)), 1e-6);
        // directionmix with the default dir (0,1,0): |n·dir| = 0.6.
        let bb = map.get("sb").unwrap().evaluate(&ctx, &l);
        assert_spectra_close(s("sd"), SampledSpectrum::splat(0.2) * 0.6 + bb * 0.4, 1e-6);
    }
}

#[test]
fn rgb_constants_follow_the_spectrum_type() {
    let t = textures(r#"Texture "c" "spectrum" "constant" "rgb value" [0.2 0.5 0.8]"#);
    let cs = RgbColorSpace::srgb();
    cs.load_rgb_to_spectrum_table().unwrap();
    let l = lambda();
    let ctx = TextureEvalContext::default();
    let rgb = [0.2, 0.5, 0.8];
    assert_spectra_close(t.albedo["c"].evaluate(&ctx, &l), cs.albedo_spectrum(rgb).unwrap().sample(&l), 1e-6);
    assert_spectra_close(t.unbounded["c"].evaluate(&ctx, &l), cs.unbounded_spectrum(rgb).unwrap().sample(&l), 1e-6);
    assert_spectra_close(t.illuminant["c"].evaluate(&ctx, &l), cs.illuminant_spectrum(rgb).unwrap().sample(&l), 1e-6);
}

// ---------------------------------------------------------------------------
// Image textures

/// The sRGB transfer function (IEC 61966-2-1), decoding.
fn srgb_to_linear(v: f32) -> f32 {
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// A 4×2 grey PNG and a 4×2 RGB PNG written with the `image` crate.
fn write_pngs(dir: &Path) -> (PathBuf, Vec<u8>, PathBuf, Vec<u8>) {
    let grey: Vec<u8> = vec![0, 10, 60, 128, 200, 255, 33, 90];
    let gpath = dir.join("grey.png");
    image::GrayImage::from_raw(4, 2, grey.clone()).unwrap().save(&gpath).unwrap();
    let rgb: Vec<u8> = (0..24).map(|i| (i * 11 + 3) as u8).collect();
    let cpath = dir.join("rgb.png");
    image::RgbImage::from_raw(4, 2, rgb.clone()).unwrap().save(&cpath).unwrap();
    (gpath, grey, cpath, rgb)
}

/// The context at the centre of pixel (x, y) of a w×h image (image row 0
/// is at the top, texture t = 1).
fn pixel_ctx(x: usize, y: usize, w: usize, h: usize) -> TextureEvalContext {
    ctx_uv(Vec2::new((x as f32 + 0.5) / w as f32, 1.0 - (y as f32 + 0.5) / h as f32), 0.0, 0.0, 0.0, 0.0)
}

#[test]
fn image_textures_decode_as_the_encoding_says() {
    let dir = temp_dir();
    let (g, grey, c, rgb) = write_pngs(&dir);
    let t = textures(&format!(
        r#"Texture "srgb" "float" "imagemap" "string filename" "{g}" "string filter" "point"
        Texture "lin" "float" "imagemap" "string filename" "{g}" "string encoding" "linear"
        Texture "gam" "float" "imagemap" "string filename" "{g}" "string encoding" "gamma 2.2" "string filter" "trilinear"
        Texture "inv" "float" "imagemap" "string filename" "{g}" "float scale" 2 "bool invert" true
        Texture "twice" "float" "scale" "texture tex" "srgb" "float scale" 3
        Texture "col" "spectrum" "imagemap" "string filename" "{c}" "string filter" "ewa""#,
        g = g.display(),
        c = c.display()
    ));
    let cs = RgbColorSpace::srgb();
    cs.load_rgb_to_spectrum_table().unwrap();
    let l = lambda();
    for y in 0..2 {
        for x in 0..4 {
            let ctx = pixel_ctx(x, y, 4, 2);
            let v = grey[y * 4 + x] as f32 / 255.0;
            let f = |n: &str| float(&t, n).evaluate(&ctx);
            assert!(close(f("srgb"), srgb_to_linear(v), 1e-5), "({x},{y}): {} vs {}", f("srgb"), srgb_to_linear(v));
            assert!(close(f("lin"), v, 1e-6));
            // Level 0 is stored back in 8 bits through the gamma encoding's
            // 1024-entry inverse table (pbrt-v4 `GammaColorEncoding::FromLinear`:
            // index ⌊1023·x⌋, entry ⌊255·(i/1023)^(1/γ) + ½⌋), which loses
            // small values.
            let i = (v.powf(2.2) * 1023.0).clamp(0.0, 1023.0) as i32;
            let stored = (255.0 * (i as f32 / 1023.0).powf(1.0 / 2.2) + 0.5).clamp(0.0, 255.0).floor();
            let want = (stored / 255.0).powf(2.2);
            assert!(close(f("gam"), want, 1e-6), "{} vs {want} (exact {})", f("gam"), v.powf(2.2));
            assert!(close(f("inv"), (1.0 - 2.0 * srgb_to_linear(v)).max(0.0), 1e-5));
            assert!(close(f("twice"), 3.0 * srgb_to_linear(v), 1e-5));
            let o = (y * 4 + x) * 3;
            let lin = [rgb[o], rgb[o + 1], rgb[o + 2]].map(|b| srgb_to_linear(b as f32 / 255.0));
            let s = |m: &std::collections::HashMap<String, Arc<SpectrumTexture>>| m["col"].evaluate(&ctx, &l);
            assert_spectra_close(s(&t.albedo), cs.albedo_spectrum(lin).unwrap().sample(&l), 1e-4);
            assert_spectra_close(s(&t.unbounded), cs.unbounded_spectrum(lin).unwrap().sample(&l), 1e-4);
            assert_spectra_close(s(&t.illuminant), cs.illuminant_spectrum(lin).unwrap().sample(&l), 1e-4);
        }
    }
    // A constant scale is folded into the image texture.
    assert!(matches!(&*float(&t, "twice"), FloatTexture::Image(_)));
    // Textures naming the same file with the same settings share one MIP
    // map; other settings get their own; the three spectrum forms share.
    let mip = |tex: &FloatTexture| match tex {
        FloatTexture::Image(i) => i.base.mipmap.clone(),
        _ => panic!("not an image texture"),
    };
    let smip = |tex: &SpectrumTexture| match tex {
        SpectrumTexture::Image(i) => i.base.mipmap.clone(),
        _ => panic!("not an image texture"),
    };
    assert!(Arc::ptr_eq(&mip(&float(&t, "srgb")), &mip(&float(&t, "twice"))));
    assert!(!Arc::ptr_eq(&mip(&float(&t, "srgb")), &mip(&float(&t, "lin"))));
    assert!(Arc::ptr_eq(&smip(&t.albedo["col"]), &smip(&t.illuminant["col"])));
    assert!(Arc::ptr_eq(&smip(&t.albedo["col"]), &smip(&t.unbounded["col"])));
}

#[test]
fn albedo_image_values_are_clamped() {
    let dir = temp_dir();
    let (_, _, c, rgb) = write_pngs(&dir);
    let t = textures(&format!(
        r#"Texture "col" "spectrum" "imagemap" "string filename" "{}" "string filter" "point" "float scale" 4"#,
        c.display()
    ));
    let cs = RgbColorSpace::srgb();
    cs.load_rgb_to_spectrum_table().unwrap();
    let l = lambda();
    let ctx = pixel_ctx(3, 1, 4, 2);
    let o = (4 + 3) * 3;
    let lin = [rgb[o], rgb[o + 1], rgb[o + 2]].map(|b| 4.0 * srgb_to_linear(b as f32 / 255.0));
    assert!(lin.iter().any(|&v| v > 1.0));
    assert_spectra_close(t.albedo["col"].evaluate(&ctx, &l), cs.albedo_spectrum(lin.map(|v| v.min(1.0))).unwrap().sample(&l), 1e-4);
    assert_spectra_close(t.unbounded["col"].evaluate(&ctx, &l), cs.unbounded_spectrum(lin).unwrap().sample(&l), 1e-4);
}

#[test]
fn image_texture_footprint_orientation() {
    // Diagonal stripes in texture space, constant along s = t: a footprint
    // elongated along (1, 1) keeps the stripe's value, one along (1, −1)
    // averages (checks that the t flip of the lookup also flips the
    // footprint).
    let dir = temp_dir();
    let n = 64u32;
    let mut px = Vec::new();
    for y in 0..n {
        for x in 0..n {
            // Image row y is texture t = 1 − (y + ½)/n; stripes of 4 texels
            // in s − t.
            let (s, t) = (x as i32, (n - 1 - y) as i32);
            px.push(if (s - t).rem_euclid(8) < 4 { 255u8 } else { 0 });
        }
    }
    let path = dir.join("diag.png");
    image::GrayImage::from_raw(n, n, px).unwrap().save(&path).unwrap();
    let t = textures(&format!(
        r#"Texture "d" "float" "imagemap" "string filename" "{}" "string filter" "ewa" "string encoding" "linear""#,
        path.display()
    ));
    let d = float(&t, "d");
    // Texel (s, t) = (33, 31) has s − t = 2: in the middle of a stripe of 1s.
    let uv = Vec2::new(33.5 / 64.0, 31.5 / 64.0);
    let long = 0.1;
    let short = 0.3 / 64.0;
    let along = d.evaluate(&ctx_uv(uv, long, short, long, -short));
    let across = d.evaluate(&ctx_uv(uv, long, short, -long, short));
    assert!(along > 0.9, "along the stripes {along}");
    assert!((across - 0.5).abs() < 0.2, "across the stripes {across}");
}

// ---------------------------------------------------------------------------
// Creation: order, errors and locations

#[test]
fn textures_see_image_textures_and_earlier_ones() {
    let dir = temp_dir();
    let (g, ..) = write_pngs(&dir);
    // "s" names an image texture defined after it (pbrt-v4 creates image
    // textures first) and the earlier "a".
    let t = textures(&format!(
        r#"Texture "a" "float" "constant" "float value" 2
        Texture "s" "float" "scale" "texture tex" "img" "texture scale" "a"
        Texture "img" "float" "imagemap" "string filename" "{}""#,
        g.display()
    ));
    assert!(t.float.contains_key("s"));
    // A non-image texture defined later is not visible.
    let e = texture_error(
        r#"Texture "s" "float" "scale" "texture tex" "later"
        Texture "later" "float" "constant""#,
    );
    assert!(e.message.contains("Couldn't find float texture named \"later\""), "{e}");
    assert_eq!(e.loc.as_ref().map(|l| l.line), Some(2));
}

#[test]
fn unknown_classes_and_bad_parameters_fail_at_their_location() {
    let e = texture_error("Texture \"ok\" \"float\" \"constant\"\n  Texture \"bad\" \"float\" \"nosuch\"");
    assert_eq!(e.message, "nosuch: float texture type unknown.");
    let loc = e.loc.clone().expect("location");
    assert_eq!((loc.line, loc.column), (3, 2), "{loc}");
    assert_eq!(e.to_string(), format!("{}:3:2: nosuch: float texture type unknown.", loc.file));

    let e = texture_error("Texture \"bad\" \"spectrum\" \"windy\"");
    assert_eq!(e.message, "windy: spectrum texture type unknown.");
    assert_eq!(e.loc.map(|l| l.line), Some(2));

    let e = texture_error("Texture \"u\" \"float\" \"constant\" \"float value\" 1 \"float bogus\" 2");
    assert_eq!(e.message, "\"bogus\": unused parameter.");

    let e = texture_error("Texture \"c\" \"float\" \"checkerboard\" \"integer dimension\" 4");
    assert_eq!(e.message, "checkerboard: unable to create texture.");

    let dir = temp_dir();
    let (g, ..) = write_pngs(&dir);
    let e = texture_error(&format!(
        "Texture \"w\" \"float\" \"imagemap\" \"string filename\" \"{}\" \"string wrap\" \"mirror\"",
        g.display()
    ));
    assert_eq!(e.message, "mirror: wrap mode unknown");
    let e = texture_error(&format!(
        "Texture \"w\" \"float\" \"imagemap\" \"string filename\" \"{}\" \"string encoding\" \"gamma\"",
        g.display()
    ));
    assert!(e.message.contains("expected \"gamma <value>\""), "{e}");

    // A file that is not an image: the reader's message at the texture.
    let bad = dir.join("bad.png");
    std::fs::write(&bad, b"not a png").unwrap();
    let e = texture_error(&format!("Texture \"b\" \"spectrum\" \"imagemap\" \"string filename\" \"{}\"", bad.display()));
    assert!(e.message.contains("bad.png"), "{e}");
    assert_eq!(e.loc.map(|l| l.line), Some(2));

    // ptex: refused with the texture's name and location.
    let e = texture_error(&format!("\n Texture \"pt\" \"spectrum\" \"ptex\" \"string filename\" \"{}\"", g.display()));
    assert!(e.message.contains("\"pt\"") && e.message.contains("ptex textures are not supported"), "{e}");
    assert_eq!(e.loc.map(|l| (l.line, l.column)), Some((3, 1)));

    // A missing file was reported while parsing; creation stops.
    let (t, rep) = textures_with(
        PbrtOptions::default(),
        "WorldBegin\nTexture \"m\" \"float\" \"imagemap\" \"string filename\" \"/nonexistent/x.png\"\n",
    );
    assert_eq!(t.err().map(|e| e.message), Some("1 missing textures".to_string()));
    assert!(rep.errors().any(|d| d.message.contains("file not found")));
}

#[test]
fn warnings_for_unknown_filter_and_mapping() {
    let dir = temp_dir();
    let (g, ..) = write_pngs(&dir);
    let (t, rep) = textures_with(
        PbrtOptions::default(),
        &format!(
            "WorldBegin\nTexture \"i\" \"float\" \"imagemap\" \"string filename\" \"{}\" \"string filter\" \"gauss\"\n\
             Texture \"c\" \"float\" \"checkerboard\" \"string mapping\" \"toroidal\"\n",
            g.display()
        ),
    );
    let t = t.unwrap();
    let errors: Vec<String> = rep.errors().map(|d| d.message.clone()).collect();
    assert!(errors.contains(&"gauss: filter function unknown".to_string()), "{errors:?}");
    assert!(errors.contains(&"2D texture mapping \"toroidal\" unknown".to_string()), "{errors:?}");
    // The unknown filter falls back to EWA, as pbrt-v4's default options.
    match &*float(&t, "i") {
        FloatTexture::Image(i) => assert_eq!(i.base.mipmap.options().filter, pbrt::textures::FilterFunction::Ewa),
        _ => panic!(),
    }
}

#[test]
fn textures_can_be_shared_between_threads() {
    fn shared<T: Send + Sync>() {}
    shared::<FloatTexture>();
    shared::<SpectrumTexture>();
    shared::<NamedTextures>();
}
