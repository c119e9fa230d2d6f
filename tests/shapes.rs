//! Shapes (`pbrt::shapes`) against independent truth:
//! - areas against closed forms, or f64 numeric integration of the surface
//!   element for ellipsoids, elliptic cylinders and curved bilinear patches;
//! - intersections against f64 analytic solutions (quadrics, Möller–Trumbore
//!   for triangles, a finely tessellated surface for curved patches);
//! - robustness as pbrt-v4's own tests check it: rays spawned from random
//!   hits never hit the same surface again (random transforms with scales
//!   10^±4 and translations up to 10^8), and rays from inside a closed
//!   triangle mesh, including rays aimed at its vertices and edges, never
//!   miss it;
//! - sampling: area densities equal 1/area or integrate to 1 over the
//!   surface; solid-angle densities integrate to 1 over the directions
//!   (stratified Monte Carlo, tolerance 1.5 %) and match the samples'
//!   reported densities; sample histograms on the surface match the
//!   densities by Pearson's chi-square test (significance 1e-4 per test);
//! - creation from scene parameters: defaults, pbrt-v4's Errors and fatal
//!   errors, alpha, `plymesh` with a quad.

mod common;
mod stats;

use std::f64::consts::PI;
use std::sync::Arc;

use glam::{DMat4, DVec2, DVec3, Vec2, Vec3};
use pbrt::geometry::{Interaction, Ray};
use pbrt::shapes::*;
use pbrt::util::transform::Transform;
use stats::{assert_chi_square, TestRng};

// ---------------------------------------------------------------------------
// Helpers

fn identity() -> Arc<Transform> {
    Arc::new(Transform::IDENTITY)
}

fn dm(t: &Transform) -> DMat4 {
    let m = &t.matrix().m;
    DMat4::from_cols_array_2d(&[
        [
            m[0][0] as f64,
            m[1][0] as f64,
            m[2][0] as f64,
            m[3][0] as f64,
        ],
        [
            m[0][1] as f64,
            m[1][1] as f64,
            m[2][1] as f64,
            m[3][1] as f64,
        ],
        [
            m[0][2] as f64,
            m[1][2] as f64,
            m[2][2] as f64,
            m[3][2] as f64,
        ],
        [
            m[0][3] as f64,
            m[1][3] as f64,
            m[2][3] as f64,
            m[3][3] as f64,
        ],
    ])
}

fn rand_dir(rng: &mut TestRng) -> DVec3 {
    let z = 1.0 - 2.0 * rng.f64();
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * PI * rng.f64();
    DVec3::new(r * phi.cos(), r * phi.sin(), z)
}

fn rand_vec(rng: &mut TestRng, r: f64) -> DVec3 {
    DVec3::new(rng.range(-r, r), rng.range(-r, r), rng.range(-r, r))
}

/// pbrt-v4's test `randomTransform`: scale 10^±4 per axis, translation of
/// magnitude 10^±8, rotation up to 200° about a random axis.
fn random_transform(rng: &mut TestRng) -> Transform {
    let s = [rng.exp10(4.0), rng.exp10(4.0), rng.exp10(4.0)];
    let mut rt = || {
        let f = rng.exp10(8.0);
        if rng.f64() > 0.5 {
            f
        } else {
            -f
        }
    };
    let t = DVec3::new(rt(), rt(), rt());
    let angle = rng.range(-10.0, 10.0) * 20.0;
    let axis = rand_dir(rng);
    Transform::scale(s[0] as f32, s[1] as f32, s[2] as f32)
        * Transform::translate(t.as_vec3())
        * Transform::rotate(angle as f32, axis.as_vec3())
}

/// A moderate random transform (for comparisons with f64 truth).
fn moderate_transform(rng: &mut TestRng) -> Transform {
    let s = rng.range(0.3, 3.0);
    Transform::translate(rand_vec(rng, 5.0).as_vec3())
        * Transform::rotate(rng.range(0.0, 360.0) as f32, rand_dir(rng).as_vec3())
        * Transform::scale(s as f32, s as f32, s as f32)
}

fn phi_of(y: f64, x: f64) -> f64 {
    let p = y.atan2(x);
    if p < 0.0 {
        p + 2.0 * PI
    } else {
        p
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-30)
}

fn sphere(r: f32, zmin: f32, zmax: f32, phimax: f32, t: Transform) -> Shape {
    Shape::Sphere(Arc::new(Sphere::new(
        &Arc::new(t),
        false,
        r,
        zmin,
        zmax,
        phimax,
    )))
}

fn cylinder(r: f32, zmin: f32, zmax: f32, phimax: f32, t: Transform) -> Shape {
    Shape::Cylinder(Arc::new(Cylinder::new(
        &Arc::new(t),
        false,
        r,
        zmin,
        zmax,
        phimax,
    )))
}

fn disk(h: f32, r: f32, ri: f32, phimax: f32, t: Transform) -> Shape {
    Shape::Disk(Arc::new(Disk::new(&Arc::new(t), false, h, r, ri, phimax)))
}

fn tri_mesh(p: &[DVec3], idx: &[u32]) -> Arc<TriangleMesh> {
    let p = p.iter().map(|v| v.as_vec3()).collect();
    Arc::new(TriangleMesh::new(
        &Transform::IDENTITY,
        false,
        idx.to_vec(),
        p,
        vec![],
        vec![],
        vec![],
        vec![],
    ))
}

fn triangle(p: [DVec3; 3]) -> Shape {
    triangle::triangles(&tri_mesh(&p, &[0, 1, 2])).remove(0)
}

/// A patch with corners p00, p10, p01, p11.
fn patch(p: [DVec3; 4]) -> Shape {
    let p = p.iter().map(|v| v.as_vec3()).collect();
    let m = BilinearPatchMesh::new(
        &Transform::IDENTITY,
        false,
        vec![0, 1, 2, 3],
        p,
        vec![],
        vec![],
        vec![],
        None,
    );
    bilinear::patches(&Arc::new(m)).remove(0)
}

fn bilerp(p: &[DVec3; 4], u: f64, v: f64) -> DVec3 {
    (1.0 - u) * (1.0 - v) * p[0] + u * (1.0 - v) * p[1] + (1.0 - u) * v * p[2] + u * v * p[3]
}

fn bilerp_partials(p: &[DVec3; 4], u: f64, v: f64) -> (DVec3, DVec3) {
    (
        (1.0 - v) * (p[1] - p[0]) + v * (p[3] - p[2]),
        (1.0 - u) * (p[2] - p[0]) + u * (p[3] - p[1]),
    )
}

/// ∫∫ |∂p/∂u × ∂p/∂v| du dv by an n×n midpoint rule in f64.
fn numeric_area(n: usize, f: impl Fn(f64, f64) -> (DVec3, DVec3)) -> f64 {
    let mut a = 0.0;
    for i in 0..n {
        for j in 0..n {
            let (du, dv) = f((i as f64 + 0.5) / n as f64, (j as f64 + 0.5) / n as f64);
            a += du.cross(dv).length();
        }
    }
    a / (n * n) as f64
}

/// f64 partial derivatives of a linear map applied to object partials.
fn lin(m: &DMat4, v: DVec3) -> DVec3 {
    m.transform_vector3(v)
}

// ---------------------------------------------------------------------------
// Areas

#[test]
fn areas_match_closed_forms() {
    let close = |name: &str, got: f32, want: f64, tol: f64| {
        assert!(
            rel(got as f64, want) < tol,
            "{name}: area {got}, expected {want}"
        );
    };
    let rot = Transform::translate(Vec3::new(3.0, -1.0, 2.0))
        * Transform::rotate(33.0, Vec3::new(1.0, 2.0, 3.0).normalize());
    close(
        "sphere",
        sphere(2.0, -2.0, 2.0, 360.0, Transform::IDENTITY).area(),
        16.0 * PI,
        1e-6,
    );
    close(
        "sphere rotated",
        sphere(2.0, -2.0, 2.0, 360.0, rot).area(),
        16.0 * PI,
        1e-5,
    );
    close(
        "sphere scaled",
        sphere(2.0, -2.0, 2.0, 360.0, Transform::scale(3.0, 3.0, 3.0)).area(),
        16.0 * PI * 9.0,
        1e-5,
    );
    close(
        "partial sphere",
        sphere(2.0, -0.5, 1.2, 270.0, Transform::IDENTITY).area(),
        1.5 * PI * 2.0 * 1.7,
        1e-6,
    );
    // zmin/zmax beyond the radius are clamped; order does not matter.
    close(
        "clamped sphere",
        sphere(1.0, 5.0, -5.0, 360.0, Transform::IDENTITY).area(),
        4.0 * PI,
        1e-6,
    );
    close(
        "cylinder",
        cylinder(1.5, -1.0, 2.0, 360.0, Transform::IDENTITY).area(),
        3.0 * 1.5 * 2.0 * PI,
        1e-6,
    );
    close(
        "partial cylinder",
        cylinder(1.5, 2.0, -1.0, 90.0, rot).area(),
        3.0 * 1.5 * PI / 2.0,
        1e-5,
    );
    close(
        "disk",
        disk(0.3, 2.0, 0.0, 360.0, Transform::IDENTITY).area(),
        4.0 * PI,
        1e-6,
    );
    close(
        "annulus sector",
        disk(0.3, 2.0, 0.5, 120.0, Transform::IDENTITY).area(),
        (4.0 - 0.25) * PI / 3.0,
        1e-6,
    );
    // An ellipse: π a b.
    close(
        "scaled disk",
        disk(0.0, 1.0, 0.0, 360.0, Transform::scale(2.0, 3.0, 5.0)).area(),
        6.0 * PI,
        1e-5,
    );

    // An ellipsoid and an elliptic cylinder under a non-uniform scale:
    // f64 integration in (θ, φ), unlike the library's (φ, z).
    let sc = Transform::rotate(20.0, Vec3::X) * Transform::scale(1.0, 2.0, 3.0);
    let m = dm(&sc);
    let want = numeric_area(800, |u, v| {
        let (th, ph) = (u * PI, v * 2.0 * PI);
        let dth = DVec3::new(th.cos() * ph.cos(), th.cos() * ph.sin(), -th.sin()) * PI;
        let dph = DVec3::new(-th.sin() * ph.sin(), th.sin() * ph.cos(), 0.0) * 2.0 * PI;
        (lin(&m, dth), lin(&m, dph))
    });
    close(
        "ellipsoid",
        sphere(1.0, -1.0, 1.0, 360.0, sc).area(),
        want,
        2e-4,
    );
    let want = numeric_area(800, |u, v| {
        let ph = u * 2.0 * PI;
        let dph = DVec3::new(-ph.sin(), ph.cos(), 0.0) * 2.0 * PI;
        let dz = DVec3::new(0.0, 0.0, 2.0);
        let _ = v;
        (lin(&m, dph), lin(&m, dz))
    });
    close(
        "elliptic cylinder",
        cylinder(1.0, -1.0, 1.0, 360.0, sc).area(),
        want,
        2e-4,
    );

    let mut rng = TestRng::new(1);
    for _ in 0..20 {
        let p = [
            rand_vec(&mut rng, 3.0),
            rand_vec(&mut rng, 3.0),
            rand_vec(&mut rng, 3.0),
        ];
        close(
            "triangle",
            triangle(p).area(),
            0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length(),
            1e-5,
        );
    }
    // Rectangle: exact; planar quad and curved patches: numeric.
    close(
        "rectangle",
        patch([
            DVec3::ZERO,
            DVec3::new(2.0, 0.0, 0.0),
            DVec3::new(0.0, 3.0, 0.0),
            DVec3::new(2.0, 3.0, 0.0),
        ])
        .area(),
        6.0,
        1e-6,
    );
    for k in 0..10 {
        let mut p = [
            rand_vec(&mut rng, 2.0),
            rand_vec(&mut rng, 2.0),
            rand_vec(&mut rng, 2.0),
            rand_vec(&mut rng, 2.0),
        ];
        if k % 2 == 0 {
            // Planar, not a rectangle.
            p = [
                DVec3::ZERO,
                DVec3::new(2.0, 0.3, 0.0),
                DVec3::new(-0.4, 1.5, 0.0),
                DVec3::new(2.5, 2.0 + k as f64 * 0.1, 0.0),
            ];
        }
        let want = numeric_area(600, |u, v| bilerp_partials(&p, u, v));
        close("bilinear patch", patch(p).area(), want, 2e-4);
    }
}

// ---------------------------------------------------------------------------
// Intersections against f64 truth

/// First root in (0, ∞) of a t² + b t + c that `keep` accepts, in f64, and
/// whether the case is too close to call (grazing ray, root near 0, or a
/// root within 1e-4 of a clipping edge, which `keep` reports as its margin).
fn first_root(a: f64, b: f64, c: f64, keep: impl Fn(f64) -> (bool, f64)) -> (Option<f64>, bool) {
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return (None, disc > -1e-6 * b * b);
    }
    let s = disc.sqrt();
    let q = -0.5 * (b + s.copysign(b));
    let (mut t0, mut t1) = (q / a, c / q);
    if t0 > t1 {
        std::mem::swap(&mut t0, &mut t1);
    }
    let mut marginal = disc < 1e-6 * b * b;
    for t in [t0, t1] {
        if t.abs() < 1e-4 * (1.0 + t0.abs().max(t1.abs())) {
            marginal = true;
        }
        if t > 0.0 {
            let (ok, margin) = keep(t);
            marginal |= margin < 1e-4;
            if ok {
                return (Some(t), marginal);
            }
        }
    }
    (None, marginal)
}

/// Accepts a point of a clipped quadric at azimuth `phi` and normalised
/// heights `lo`, `hi` above the lower and below the upper limit; the
/// margin is the distance to the nearest limit.
fn clip(phi: f64, pm: f64, lo: f64, hi: f64, clip_phi: bool) -> (bool, f64) {
    let mut margin = lo.abs().min(hi.abs());
    let mut ok = lo >= 0.0 && hi >= 0.0;
    if clip_phi {
        margin = margin
            .min((phi - pm).abs() / pm)
            .min(phi.min(2.0 * PI - phi) / pm);
        ok &= phi <= pm;
    }
    (ok, margin)
}

/// Compares a shape's hits with f64 truth for rays from random origins to
/// random points of its bounds; `truth(o, d)` gives the parameter of the
/// first hit in object space (render-space ray given) and whether the case
/// is marginal. Returns how many rays hit.
fn compare_hits(
    name: &str,
    shape: &Shape,
    seed: u64,
    n: usize,
    truth: impl Fn(DVec3, DVec3) -> (Option<f64>, bool),
) -> usize {
    let mut rng = TestRng::new(seed);
    let b = shape.bounds();
    let (lo, hi) = (b.min.as_dvec3(), b.max.as_dvec3());
    let (mut hits, mut skipped) = (0, 0);
    for i in 0..n {
        let target = lo + (hi - lo) * DVec3::new(rng.f64(), rng.f64(), rng.f64());
        let o = target + rand_dir(&mut rng) * (hi - lo).length() * rng.range(0.6, 3.0);
        let mut d = target - o;
        if i % 2 == 0 {
            d = d.normalize();
        }
        let (o32, d32) = (o.as_vec3(), d.as_vec3());
        let (o, d) = (o32.as_dvec3(), d32.as_dvec3());
        let (want, marginal) = truth(o, d);
        let ray = Ray::new(o32, d32);
        let got = shape.intersect(&ray, f32::INFINITY);
        assert_eq!(
            got.is_some(),
            shape.intersect_p(&ray, f32::INFINITY),
            "{name}: intersect and intersect_p disagree"
        );
        if marginal {
            skipped += 1;
            continue;
        }
        match (got, want) {
            (None, None) => {}
            (Some(g), Some(t)) => {
                hits += 1;
                assert!(
                    rel(g.t_hit as f64, t) < 1e-4,
                    "{name}: t {} vs {t}",
                    g.t_hit
                );
                let p = g.intr.p().as_dvec3();
                let scale = o.abs().max_element().max(d.abs().max_element() * t);
                assert!(
                    (p - (o + t * d)).length() < 1e-4 * scale,
                    "{name}: point {p} vs {}",
                    o + t * d
                );
                // A tighter t_max misses it.
                assert!(
                    shape.intersect(&ray, (t * 0.999) as f32).is_none(),
                    "{name}: hit beyond t_max"
                );
            }
            (g, w) => panic!(
                "{name}: ray {i} hit {:?}, expected {w:?}",
                g.map(|g| g.t_hit)
            ),
        }
    }
    // Too-close-to-call rays are rare; most rays are compared.
    assert!(
        skipped * 20 < n,
        "{name}: {skipped} of {n} rays skipped as marginal"
    );
    hits
}

#[test]
fn quadric_intersections_match_analytic() {
    let mut rng = TestRng::new(2);
    for k in 0..12 {
        let t = if k == 0 {
            Transform::IDENTITY
        } else {
            moderate_transform(&mut rng)
        };
        let minv = dm(&t.inverse());
        let m = dm(&t);
        let (r, zmin, zmax, phimax) = if k % 3 == 0 {
            (1.3, -1.3, 1.3, 360.0)
        } else {
            (
                rng.range(0.5, 2.0),
                rng.range(-1.0, -0.3),
                rng.range(0.3, 1.0),
                rng.range(120.0, 359.0),
            )
        };
        let zmin = zmin * r;
        let zmax = zmax * r;
        let sh = sphere(r as f32, zmin as f32, zmax as f32, phimax as f32, t);
        let pm = (phimax as f32).to_radians() as f64;
        let full = k % 3 == 0;
        let hits = compare_hits("sphere", &sh, 100 + k, 400, |o, d| {
            let (oo, dd) = (minv.transform_point3(o), minv.transform_vector3(d));
            first_root(dd.dot(dd), 2.0 * dd.dot(oo), oo.dot(oo) - r * r, |t| {
                let p = oo + t * dd;
                if full {
                    return (true, 1.0);
                }
                let z = p.z * r / p.length();
                clip(
                    phi_of(p.y, p.x),
                    pm,
                    (z - zmin) / r,
                    (zmax - z) / r,
                    phimax < 360.0,
                )
            })
        });
        assert!(hits > 25, "sphere: only {hits} hits");
        // Normals: outward object normal in render space; uv from (φ, θ).
        for _ in 0..50 {
            let o = m.transform_point3(rand_dir(&mut rng) * 5.0 * r);
            let target = m.transform_point3(rand_dir(&mut rng) * 0.3 * r);
            let ray = Ray::new(o.as_vec3(), (target - o).as_vec3());
            if let Some(hit) = sh.intersect(&ray, f32::INFINITY) {
                let po = minv.transform_point3(hit.intr.p().as_dvec3());
                let n_want = (minv.transpose().transform_vector3(po)).normalize();
                let n_want = if t.swaps_handedness() {
                    -n_want
                } else {
                    n_want
                };
                assert!(hit.intr.n.as_dvec3().dot(n_want) > 0.9999, "sphere normal");
                let theta_min = (zmin / r).clamp(-1.0, 1.0).acos();
                let theta_max = (zmax / r).clamp(-1.0, 1.0).acos();
                let v_want = ((po.z / po.length()).acos() - theta_min) / (theta_max - theta_min);
                let u_want = phi_of(po.y, po.x) / pm;
                assert!(
                    (hit.intr.uv.as_dvec2() - DVec2::new(u_want, v_want)).length() < 1e-3,
                    "sphere uv"
                );
                // dp/du points along increasing φ.
                assert!(hit.intr.dpdu.length() > 0.0 && hit.intr.shading.n.dot(hit.intr.n) > 0.0);
            }
        }

        let t = if k == 0 {
            Transform::IDENTITY
        } else {
            moderate_transform(&mut rng)
        };
        let minv = dm(&t.inverse());
        let (zmin, zmax) = (rng.range(-2.0, 0.0), rng.range(0.1, 2.0));
        let phimax = if k % 2 == 0 {
            360.0
        } else {
            rng.range(60.0, 300.0)
        };
        let pm = (phimax as f32).to_radians() as f64;
        let cy = cylinder(r as f32, zmin as f32, zmax as f32, phimax as f32, t);
        let hits = compare_hits("cylinder", &cy, 200 + k, 400, |o, d| {
            let (oo, dd) = (minv.transform_point3(o), minv.transform_vector3(d));
            let a = dd.x * dd.x + dd.y * dd.y;
            first_root(
                a,
                2.0 * (dd.x * oo.x + dd.y * oo.y),
                oo.x * oo.x + oo.y * oo.y - r * r,
                |t| {
                    let p = oo + t * dd;
                    let len = zmax - zmin;
                    clip(
                        phi_of(p.y, p.x),
                        pm,
                        (p.z - zmin) / len,
                        (zmax - p.z) / len,
                        phimax < 360.0,
                    )
                },
            )
        });
        assert!(hits > 25, "cylinder: only {hits} hits");

        let t = if k == 0 {
            Transform::IDENTITY
        } else {
            moderate_transform(&mut rng)
        };
        let minv = dm(&t.inverse());
        let (h, ri) = (rng.range(-1.0, 1.0), if k % 2 == 0 { 0.0 } else { 0.3 * r });
        let di = disk(h as f32, r as f32, ri as f32, phimax as f32, t);
        let hits = compare_hits("disk", &di, 300 + k, 400, |o, d| {
            let (oo, dd) = (minv.transform_point3(o), minv.transform_vector3(d));
            if dd.z.abs() < 1e-9 {
                return (None, true);
            }
            let tt = (h - oo.z) / dd.z;
            let p = oo + tt * dd;
            let (rr, phi) = (p.truncate().length(), phi_of(p.y, p.x));
            if tt <= 0.0 || rr > r || rr < ri || phi > pm {
                let near = (rr - r).abs() < 1e-4 * r
                    || (rr - ri).abs() < 1e-4 * r
                    || (phi - pm).abs() < 1e-4
                    || !(1e-4..=2.0 * PI - 1e-4).contains(&phi);
                return (None, near || tt.abs() < 1e-4);
            }
            let margin = ((r - rr) / r).min(if ri > 0.0 { (rr - ri) / r } else { 1.0 });
            let margin = if phimax < 360.0 {
                margin.min((pm - phi) / pm).min(phi / pm)
            } else {
                margin
            };
            (Some(tt), margin < 1e-4 || dd.z.abs() < 1e-4 * dd.length())
        });
        assert!(hits > 25, "disk: only {hits} hits");
    }
}

/// Möller–Trumbore in f64 with a margin flag near edges.
fn mt(o: DVec3, d: DVec3, p: [DVec3; 3]) -> (Option<f64>, bool) {
    let (e1, e2) = (p[1] - p[0], p[2] - p[0]);
    let pv = d.cross(e2);
    let det = e1.dot(pv);
    if det.abs() < 1e-12 * e1.length() * e2.length() * d.length() {
        return (None, true);
    }
    let tv = o - p[0];
    let u = tv.dot(pv) / det;
    let qv = tv.cross(e1);
    let v = d.dot(qv) / det;
    let t = e2.dot(qv) / det;
    let margin = u.min(v).min(1.0 - u - v);
    if margin.abs() < 1e-5 {
        return (None, true);
    }
    if margin < 0.0 || t <= 0.0 {
        return (None, t.abs() < 1e-6);
    }
    (Some(t), false)
}

#[test]
fn triangle_and_patch_intersections_match_truth() {
    let mut rng = TestRng::new(3);
    for k in 0..20 {
        let p = [
            rand_vec(&mut rng, 3.0),
            rand_vec(&mut rng, 3.0),
            rand_vec(&mut rng, 3.0),
        ];
        let p = p.map(|v| v.as_vec3().as_dvec3());
        if (p[1] - p[0]).cross(p[2] - p[0]).length() < 0.2 {
            continue;
        }
        let tri = triangle(p);
        let hits = compare_hits("triangle", &tri, 400 + k, 300, |o, d| mt(o, d, p));
        assert!(hits > 30, "triangle: {hits} hits");
    }
    // Curved patches: truth from a 120×120 tessellation in f64.
    for k in 0..6 {
        let p = [
            rand_vec(&mut rng, 2.0),
            rand_vec(&mut rng, 2.0),
            rand_vec(&mut rng, 2.0),
            rand_vec(&mut rng, 2.0),
        ];
        let p = p.map(|v| v.as_vec3().as_dvec3());
        let bp = patch(p);
        let n = 120;
        let grid: Vec<DVec3> = (0..=n)
            .flat_map(|j| (0..=n).map(move |i| (i, j)))
            .map(|(i, j)| bilerp(&p, i as f64 / n as f64, j as f64 / n as f64))
            .collect();
        let at = |i: usize, j: usize| grid[j * (n + 1) + i];
        let hits = compare_hits_patch(&bp, &p, 500 + k, 150, |o, d| {
            let mut best: Option<(f64, f64, f64)> = None;
            let mut marginal = false;
            for j in 0..n {
                for i in 0..n {
                    for tri in [
                        [at(i, j), at(i + 1, j), at(i + 1, j + 1)],
                        [at(i, j), at(i + 1, j + 1), at(i, j + 1)],
                    ] {
                        let (t, m) = mt(o, d, tri);
                        marginal |= m && (i == 0 || j == 0 || i == n - 1 || j == n - 1);
                        if let Some(t) = t {
                            if best.is_none_or(|b| t < b.0) {
                                best = Some((t, i as f64 / n as f64, j as f64 / n as f64));
                            }
                        }
                    }
                }
            }
            // Near the patch boundary or a second sheet, the tessellation
            // is not the truth.
            if let Some((_, u, v)) = best {
                marginal |= u < 0.02 || v < 0.02 || u > 0.97 || v > 0.97;
            }
            (best.map(|b| b.0), marginal)
        });
        assert!(hits > 10, "patch: {hits} hits");
    }
}

/// As [`compare_hits`] for a curved patch, where t agrees only to the
/// tessellation's accuracy and the returned (u, v) must reproduce the point.
fn compare_hits_patch(
    shape: &Shape,
    p: &[DVec3; 4],
    seed: u64,
    n: usize,
    truth: impl Fn(DVec3, DVec3) -> (Option<f64>, bool),
) -> usize {
    let mut rng = TestRng::new(seed);
    let mut hits = 0;
    for _ in 0..n {
        let target = bilerp(p, rng.range(-0.2, 1.2), rng.range(-0.2, 1.2));
        let o = target + rand_dir(&mut rng) * rng.range(2.0, 6.0);
        let (o32, d32) = (o.as_vec3(), (target - o).as_vec3());
        let (o, d) = (o32.as_dvec3(), d32.as_dvec3());
        let (want, marginal) = truth(o, d);
        let got = shape.intersect(&Ray::new(o32, d32), f32::INFINITY);
        if marginal {
            continue;
        }
        match (got, want) {
            (None, None) => {}
            (Some(g), Some(t)) => {
                hits += 1;
                assert!(rel(g.t_hit as f64, t) < 2e-3, "patch: t {} vs {t}", g.t_hit);
                let uv = g.intr.uv.as_dvec2();
                assert!(
                    (bilerp(p, uv.x, uv.y) - (o + g.t_hit as f64 * d)).length() < 1e-3,
                    "patch: uv does not give the point"
                );
            }
            (g, w) => panic!("patch: hit {:?}, expected {w:?}", g.map(|g| g.t_hit)),
        }
    }
    hits
}

// ---------------------------------------------------------------------------
// Robust spawning

/// pbrt-v4's `TestReintersectConvex`: from a hit on a convex shape, rays
/// leaving into the normal's hemisphere never hit it again. Returns the
/// number of re-hits.
fn reintersect_convex(shape: &Shape, rng: &mut TestRng, rays: usize) -> usize {
    let o = DVec3::new(rng.exp10(8.0), rng.exp10(8.0), rng.exp10(8.0)).as_vec3();
    let b = shape.bounds();
    let target = b.lerp(Vec3::new(rng.f32(), rng.f32(), rng.f32()));
    let mut d = target - o;
    if rng.f64() < 0.5 {
        d = d.normalize();
    }
    let Some(si) = shape.intersect(&Ray::new(o, d), f32::INFINITY) else {
        return 0;
    };
    let isect = si.intr;
    let mut n = 0;
    for _ in 0..rays {
        let mut w = rand_dir(rng).as_vec3();
        if w.dot(isect.n) < 0.0 {
            w = -w;
        }
        let r_out = isect.spawn_ray(w);
        n += shape.intersect_p(&r_out, f32::INFINITY) as usize
            + shape.intersect(&r_out, f32::INFINITY).is_some() as usize;
        let p2 = DVec3::new(rng.exp10(8.0), rng.exp10(8.0), rng.exp10(8.0)).as_vec3();
        let mut w = p2 - isect.p();
        if w.dot(isect.n) < 0.0 {
            w = -w;
        }
        let r_out = isect.spawn_ray_to(isect.p() + w);
        n += shape.intersect_p(&r_out, 1.0) as usize
            + shape.intersect(&r_out, 1.0).is_some() as usize;
    }
    n
}

#[test]
fn spawned_rays_never_reintersect_quadrics() {
    for i in 0..150u64 {
        let mut rng = TestRng::new(1000 + i);
        let r = rng.exp10(4.0) as f32;
        let full = sphere(r, -r, r, 360.0, Transform::IDENTITY);
        assert_eq!(
            reintersect_convex(&full, &mut rng, 60),
            0,
            "full sphere {i}"
        );
        let tr = random_transform(&mut rng);
        assert_eq!(
            reintersect_convex(&sphere(r, -r, r, 360.0, tr), &mut rng, 60),
            0,
            "transformed sphere {i}"
        );
        let zmin = if rng.f64() < 0.5 {
            -r
        } else {
            rng.range(-r as f64, r as f64) as f32
        };
        let zmax = if rng.f64() < 0.5 {
            r
        } else {
            rng.range(-r as f64, r as f64) as f32
        };
        let phimax = if rng.f64() < 0.5 {
            360.0
        } else {
            rng.f32() * 360.0
        };
        assert_eq!(
            reintersect_convex(
                &sphere(r, zmin, zmax, phimax, Transform::IDENTITY),
                &mut rng,
                60
            ),
            0,
            "partial sphere {i}"
        );
        let zmin = (rng.exp10(4.0) * if rng.f64() < 0.5 { -1.0 } else { 1.0 }) as f32;
        let zmax = (rng.exp10(4.0) * if rng.f64() < 0.5 { -1.0 } else { 1.0 }) as f32;
        assert_eq!(
            reintersect_convex(
                &cylinder(r, zmin, zmax, phimax, Transform::IDENTITY),
                &mut rng,
                60
            ),
            0,
            "cylinder {i}"
        );
        let tr = random_transform(&mut rng);
        assert_eq!(
            reintersect_convex(&cylinder(r, zmin, zmax, phimax, tr), &mut rng, 60),
            0,
            "transformed cylinder {i}"
        );
        // A disk is flat: rays leaving either side never come back.
        let tr = random_transform(&mut rng);
        let h = rng.range(-10.0, 10.0) as f32;
        assert_eq!(
            reintersect_convex(&disk(h, r, 0.1 * r, phimax, tr), &mut rng, 60),
            0,
            "disk {i}"
        );
    }
}

#[test]
fn spawned_rays_never_reintersect_triangles() {
    // pbrt-v4's Triangle.Reintersect: vertices and origins 10^±8.
    let mut tested = 0;
    for i in 0..400u64 {
        let mut rng = TestRng::new(2000 + i);
        let v =
            [0, 1, 2].map(|_| DVec3::new(rng.exp10(8.0), rng.exp10(8.0), rng.exp10(8.0)).as_vec3());
        if (v[1] - v[0]).cross(v[2] - v[0]).length_squared() < 1e-20 {
            continue;
        }
        let tri = triangle(v.map(|x| x.as_dvec3()));
        let ts = tri.sample(Vec2::new(rng.f32(), rng.f32())).unwrap();
        let o = DVec3::new(rng.exp10(8.0), rng.exp10(8.0), rng.exp10(8.0)).as_vec3();
        let Some(si) = tri.intersect(&Ray::new(o, ts.intr.p() - o), f32::INFINITY) else {
            continue;
        };
        tested += 1;
        for _ in 0..100 {
            let w = rand_dir(&mut rng).as_vec3();
            let r = si.intr.spawn_ray(w);
            assert!(
                !tri.intersect_p(&r, f32::INFINITY) && tri.intersect(&r, f32::INFINITY).is_none(),
                "triangle {i}: re-hit"
            );
            let p2 = DVec3::new(rng.exp10(8.0), rng.exp10(8.0), rng.exp10(8.0)).as_vec3();
            let r = si.intr.spawn_ray_to(p2);
            assert!(
                !tri.intersect_p(&r, 1.0) && tri.intersect(&r, 1.0).is_none(),
                "triangle {i}: shadow ray re-hit"
            );
        }
    }
    assert!(tested > 200, "only {tested} triangles hit");
}

#[test]
fn spawned_rays_never_reintersect_patches() {
    // pbrt-v4's BilinearPatch.Offset: planar patches at |y| up to 400,
    // rays continuing through the hit; plus general planar quads and
    // rectangles at tiny and huge scales, spawned both ways.
    let mut rng = TestRng::new(4);
    for i in 0..200 {
        let scale = if i % 3 == 0 { 1.0 } else { rng.exp10(4.0) };
        let reach = rng.exp10(6.0);
        let offset = rand_vec(&mut rng, reach);
        let h = rng.range(-400.0, 400.0);
        let (x0, z0) = (rng.range(-400.0, 400.0), rng.range(-400.0, 400.0));
        let (x1, z1) = (x0 + 400.0 * rng.f64(), z0 + 400.0 * rng.f64());
        let mut p = [
            DVec3::new(x0, h, z0),
            DVec3::new(x1, h, z0),
            DVec3::new(x0, h, z1),
            DVec3::new(x1, h, z1),
        ];
        if i % 2 == 1 {
            // A non-rectangular planar quad.
            p[3] = DVec3::new(x1 + 50.0 * rng.f64(), h, z1 + 30.0 * rng.f64());
        }
        let p = p.map(|v| (v * scale + offset).as_vec3().as_dvec3());
        let bp = patch(p);
        for _ in 0..60 {
            let o = (rand_vec(&mut rng, 20.0) * scale
                + offset
                + DVec3::new(0.0, h * scale, 0.0)
                + rand_dir(&mut rng) * 300.0 * scale)
                .as_vec3();
            let target = bilerp(&p, rng.f64(), rng.f64()).as_vec3();
            let r = Ray::new(o, target - o);
            let Some(si) = bp.intersect(&r, f32::INFINITY) else {
                continue;
            };
            for w in [r.d, -r.d, rand_dir(&mut rng).as_vec3()] {
                let spawned = si.intr.spawn_ray(w);
                assert!(
                    bp.intersect(&spawned, f32::INFINITY).is_none(),
                    "patch {i}: re-hit (scale {scale})"
                );
            }
        }
    }
}

/// The closed triangulated sphere of pbrt-v4's `Triangle.Watertight`
/// test: vertices pushed out by random radii, poles and seam shared.
fn closed_sphere_mesh(rng: &mut TestRng) -> (Vec<DVec3>, Vec<u32>) {
    let (nt, np) = (16usize, 16usize);
    let mut v: Vec<DVec3> = Vec::new();
    for t in 0..nt {
        let theta = PI * t as f64 / (nt - 1) as f64;
        for p in 0..np {
            let phi = 2.0 * PI * p as f64 / (np - 1) as f64;
            if t == 0 {
                v.push(DVec3::Z);
            } else if t == nt - 1 {
                v.push(-DVec3::Z);
            } else if p == np - 1 {
                v.push(v[v.len() - (np - 1)]);
            } else {
                let r = 1.0 + 5.0 * rng.f64();
                v.push(
                    r * DVec3::new(
                        theta.sin() * phi.cos(),
                        theta.sin() * phi.sin(),
                        theta.cos(),
                    ),
                );
            }
        }
    }
    let v: Vec<DVec3> = v.iter().map(|x| x.as_vec3().as_dvec3()).collect();
    let at = |t: usize, p: usize| (t * np + p) as u32;
    let mut idx = Vec::new();
    for p in 0..np - 1 {
        idx.extend([at(0, 0), at(1, p), at(1, p + 1)]);
    }
    for t in 1..nt - 2 {
        for p in 0..np - 1 {
            idx.extend([at(t, p), at(t + 1, p), at(t + 1, p + 1)]);
            idx.extend([at(t, p), at(t + 1, p + 1), at(t, p + 1)]);
        }
    }
    for p in 0..np - 1 {
        idx.extend([at(nt - 1, 0), at(nt - 2, p), at(nt - 2, p + 1)]);
    }
    (v, idx)
}

#[test]
fn closed_mesh_is_watertight() {
    let mut rng = TestRng::new(5);
    let (v, idx) = closed_sphere_mesh(&mut rng);
    let mesh = tri_mesh(&v, &idx);
    let tris = triangle::triangles(&mesh);
    let hits = |r: &Ray| {
        tris.iter()
            .filter(|t| t.intersect(r, f32::INFINITY).is_some())
            .count()
    };
    let mut edges = Vec::new();
    for t in idx.chunks(3) {
        for k in 0..3 {
            edges.push((v[t[k] as usize], v[t[(k + 1) % 3] as usize]));
        }
    }
    for i in 0..20_000 {
        let o = (rand_dir(&mut rng) * 0.5 * rng.f64().cbrt()).as_vec3();
        let r = Ray::new(o, rand_dir(&mut rng).as_vec3());
        assert!(hits(&r) >= 1, "ray {i} from {o} along {} escaped", r.d);
        // Straight at a vertex.
        let pv = v[rng.below(v.len())].as_vec3();
        let r = Ray::new(o, pv - o);
        assert!(hits(&r) >= 1, "ray {i} at vertex {pv} escaped");
        // Through a point on a shared edge.
        let (a, b) = edges[rng.below(edges.len())];
        let pe = a.lerp(b, rng.f64()).as_vec3();
        let r = Ray::new(o, pe - o);
        assert!(hits(&r) >= 1, "ray {i} through edge point {pe} escaped");
    }
}

#[test]
#[allow(clippy::excessive_precision)]
fn pbrt_v4_bad_triangle_case_misses() {
    // pbrt-v4's Triangle.BadCases: a degenerate-looking sliver that must
    // not be hit by this ray with tMax 0.9999... (here the default t_max).
    let p = [
        DVec3::new(-1113.45459, -79.049614, -56.2431908),
        DVec3::new(-1113.45459, -87.0922699, -56.2431908),
        DVec3::new(-1113.45459, -79.2090149, -56.2431908),
    ];
    let tri = triangle(p);
    let ray = Ray::new(
        Vec3::new(-1081.47925, 99.9999542, 87.7701111),
        Vec3::new(-32.1072998, -183.355865, -144.607635),
    );
    assert!(tri.intersect(&ray, f32::INFINITY).is_none());
}

// ---------------------------------------------------------------------------
// Sampling

/// A shape with an analytic parameterisation of its surface on [0,1]²
/// (render space), for binning samples and integrating densities.
struct Surface {
    /// Point and partial derivatives at (s, t).
    param: Box<dyn Fn(f64, f64) -> (DVec3, DVec3, DVec3)>,
    /// (s, t) of a render-space point on the surface.
    locate: Box<dyn Fn(DVec3) -> (f64, f64)>,
}

const NB: usize = 10;

fn bin_of(st: (f64, f64)) -> usize {
    let i = ((st.0 * NB as f64).floor().max(0.0) as usize).min(NB - 1);
    let j = ((st.1 * NB as f64).floor().max(0.0) as usize).min(NB - 1);
    j * NB + i
}

/// ∫ over each bin of `density(p, n)` dA, by 20×20 midpoints per bin
/// (fine enough for the visibility edge that cuts bins).
fn bin_masses(surf: &Surface, density: impl Fn(DVec3, DVec3) -> f64) -> Vec<f64> {
    let sub = 20;
    let mut out = vec![0.0; NB * NB];
    let h = 1.0 / (NB * sub) as f64;
    for j in 0..NB * sub {
        for i in 0..NB * sub {
            let (s, t) = ((i as f64 + 0.5) * h, (j as f64 + 0.5) * h);
            let (p, ds, dt) = (surf.param)(s, t);
            let c = ds.cross(dt);
            out[(j / sub) * NB + i / sub] += density(p, c.normalize()) * c.length() * h * h;
        }
    }
    out
}

fn sphere_surface(r: f64, zmin: f64, zmax: f64, phimax: f64, m: DMat4) -> Surface {
    let minv = m.inverse();
    let pm = (phimax as f32).to_radians() as f64;
    Surface {
        param: Box::new(move |s, t| {
            let (phi, z) = (s * pm, zmin + t * (zmax - zmin));
            let rho = (r * r - z * z).max(0.0).sqrt();
            let p = DVec3::new(rho * phi.cos(), rho * phi.sin(), z);
            let ds = DVec3::new(-rho * phi.sin(), rho * phi.cos(), 0.0) * pm;
            let drho = if rho > 0.0 { -z / rho } else { 0.0 };
            let dt = DVec3::new(drho * phi.cos(), drho * phi.sin(), 1.0) * (zmax - zmin);
            (m.transform_point3(p), lin(&m, ds), lin(&m, dt))
        }),
        locate: Box::new(move |p| {
            let q = minv.transform_point3(p);
            (phi_of(q.y, q.x) / pm, (q.z - zmin) / (zmax - zmin))
        }),
    }
}

fn cylinder_surface(r: f64, zmin: f64, zmax: f64, phimax: f64, m: DMat4) -> Surface {
    let minv = m.inverse();
    let pm = (phimax as f32).to_radians() as f64;
    Surface {
        param: Box::new(move |s, t| {
            let (phi, z) = (s * pm, zmin + t * (zmax - zmin));
            let p = DVec3::new(r * phi.cos(), r * phi.sin(), z);
            let ds = DVec3::new(-r * phi.sin(), r * phi.cos(), 0.0) * pm;
            (
                m.transform_point3(p),
                lin(&m, ds),
                lin(&m, DVec3::new(0.0, 0.0, zmax - zmin)),
            )
        }),
        locate: Box::new(move |p| {
            let q = minv.transform_point3(p);
            (phi_of(q.y, q.x) / pm, (q.z - zmin) / (zmax - zmin))
        }),
    }
}

fn disk_surface(h: f64, r: f64, ri: f64, phimax: f64, m: DMat4) -> Surface {
    let minv = m.inverse();
    let pm = (phimax as f32).to_radians() as f64;
    // t = normalised r², so that bins of equal t have equal area.
    Surface {
        param: Box::new(move |s, t| {
            let phi = s * pm;
            let rr = (ri * ri + t * (r * r - ri * ri)).sqrt();
            let p = DVec3::new(rr * phi.cos(), rr * phi.sin(), h);
            let ds = DVec3::new(-rr * phi.sin(), rr * phi.cos(), 0.0) * pm;
            let drr = (r * r - ri * ri) / (2.0 * rr);
            let dt = DVec3::new(phi.cos(), phi.sin(), 0.0) * drr;
            (m.transform_point3(p), lin(&m, ds), lin(&m, dt))
        }),
        locate: Box::new(move |p| {
            let q = minv.transform_point3(p);
            (
                phi_of(q.y, q.x) / pm,
                (q.x * q.x + q.y * q.y - ri * ri) / (r * r - ri * ri),
            )
        }),
    }
}

fn triangle_surface(p: [DVec3; 3]) -> Surface {
    // (s, t) ↦ the square-to-triangle fold that keeps area uniform
    // (b1 = s(1 - t), b2 = s t has density ∝ s; use √s instead).
    Surface {
        param: Box::new(move |s, t| {
            let a = s.sqrt();
            let q = p[0] + (p[1] - p[0]) * a * (1.0 - t) + (p[2] - p[0]) * a * t;
            let e = (p[1] - p[0]) * (1.0 - t) + (p[2] - p[0]) * t;
            let ds = e * (0.5 / a.max(1e-12));
            let dt = ((p[2] - p[0]) - (p[1] - p[0])) * a;
            (q, ds, dt)
        }),
        locate: Box::new(move |q| {
            // Barycentrics by least squares in the triangle's plane.
            let (e1, e2, w) = (p[1] - p[0], p[2] - p[0], q - p[0]);
            let (d11, d12, d22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
            let (w1, w2) = (w.dot(e1), w.dot(e2));
            let det = d11 * d22 - d12 * d12;
            let b1 = (d22 * w1 - d12 * w2) / det;
            let b2 = (d11 * w2 - d12 * w1) / det;
            let a = b1 + b2;
            (a * a, if a > 0.0 { b2 / a } else { 0.0 })
        }),
    }
}

fn patch_surface(p: [DVec3; 4]) -> Surface {
    let q = p;
    Surface {
        param: Box::new(move |s, t| {
            let (du, dv) = bilerp_partials(&p, s, t);
            (bilerp(&p, s, t), du, dv)
        }),
        // Newton's method on the bilinear map, from the centre.
        locate: Box::new(move |x| {
            let mut uv = DVec2::splat(0.5);
            for _ in 0..30 {
                let (du, dv) = bilerp_partials(&q, uv.x, uv.y);
                let r = bilerp(&q, uv.x, uv.y) - x;
                let (a, b, c) = (du.dot(du), du.dot(dv), dv.dot(dv));
                let (g1, g2) = (du.dot(r), dv.dot(r));
                let det = a * c - b * b;
                uv -= DVec2::new((c * g1 - b * g2) / det, (a * g2 - b * g1) / det);
            }
            (uv.x, uv.y)
        }),
    }
}

/// Area sampling: every sample's density equals `shape.pdf` at it; the
/// density integrates to 1 over the surface; samples fall in bins as the
/// density says.
fn check_area_sampling(name: &str, shape: &Shape, surf: &Surface, seed: u64) {
    let n = 100_000;
    let mut rng = TestRng::new(seed);
    let mut obs = vec![0.0; NB * NB];
    for _ in 0..n {
        let ss = shape
            .sample(Vec2::new(rng.f32(), rng.f32()))
            .expect("sample");
        let pdf = shape.pdf(&ss.intr);
        assert!(
            rel(ss.pdf as f64, pdf as f64) < 1e-3,
            "{name}: sample pdf {} vs pdf {pdf}",
            ss.pdf
        );
        obs[bin_of((surf.locate)(ss.intr.p().as_dvec3()))] += 1.0;
    }
    // The density at a surface point, via an interaction there.
    let density = |p: DVec3, nrm: DVec3| {
        let (s, t) = (surf.locate)(p);
        let it = Interaction::on_surface(
            pbrt::geometry::Point3fi::exact(p.as_vec3()),
            nrm.as_vec3(),
            0.0,
            Vec2::new(s as f32, t as f32),
        );
        shape.pdf(&it) as f64
    };
    let masses = bin_masses(surf, density);
    let total: f64 = masses.iter().sum();
    assert!(
        (total - 1.0).abs() < 3e-3,
        "{name}: area density integrates to {total}"
    );
    let exp: Vec<f64> = masses.iter().map(|m| m / total * n as f64).collect();
    assert_chi_square(name, &obs, &exp);
}

#[test]
fn area_sampling_matches_densities() {
    let id = DMat4::IDENTITY;
    let rot = Transform::translate(Vec3::new(1.0, 2.0, -3.0))
        * Transform::rotate(40.0, Vec3::new(1.0, 1.0, 0.0).normalize());
    let rm = dm(&rot);
    check_area_sampling(
        "sphere",
        &sphere(1.5, -1.5, 1.5, 360.0, rot),
        &sphere_surface(1.5, -1.5, 1.5, 360.0, rm),
        1,
    );
    check_area_sampling(
        "partial sphere",
        &sphere(1.5, -0.4, 1.1, 250.0, Transform::IDENTITY),
        &sphere_surface(1.5, -0.4, 1.1, 250.0, id),
        2,
    );
    let aniso = Transform::rotate(25.0, Vec3::Y) * Transform::scale(1.0, 2.0, 0.5);
    check_area_sampling(
        "ellipsoid",
        &sphere(1.0, -1.0, 1.0, 360.0, aniso),
        &sphere_surface(1.0, -1.0, 1.0, 360.0, dm(&aniso)),
        3,
    );
    check_area_sampling(
        "cylinder",
        &cylinder(0.7, -1.0, 2.0, 300.0, rot),
        &cylinder_surface(0.7, -1.0, 2.0, 300.0, rm),
        4,
    );
    check_area_sampling(
        "elliptic cylinder",
        &cylinder(0.7, -1.0, 2.0, 360.0, aniso),
        &cylinder_surface(0.7, -1.0, 2.0, 360.0, dm(&aniso)),
        5,
    );
    check_area_sampling(
        "disk",
        &disk(0.5, 2.0, 0.0, 360.0, rot),
        &disk_surface(0.5, 2.0, 0.0, 360.0, rm),
        6,
    );
    check_area_sampling(
        "annulus sector",
        &disk(0.5, 2.0, 0.8, 200.0, Transform::IDENTITY),
        &disk_surface(0.5, 2.0, 0.8, 200.0, id),
        7,
    );
    let tp = [
        DVec3::new(0.1, 0.2, 0.3),
        DVec3::new(2.0, -0.5, 1.0),
        DVec3::new(-0.7, 1.9, 0.4),
    ]
    .map(|v| v.as_vec3().as_dvec3());
    check_area_sampling("triangle", &triangle(tp), &triangle_surface(tp), 8);
    let rect = [
        DVec3::ZERO,
        DVec3::new(2.0, 0.0, 0.0),
        DVec3::new(0.0, 0.0, 1.0),
        DVec3::new(2.0, 0.0, 1.0),
    ];
    check_area_sampling("rectangle", &patch(rect), &patch_surface(rect), 9);
    let curved = [
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(2.0, 0.5, 0.0),
        DVec3::new(0.2, 0.1, 1.5),
        DVec3::new(1.7, -1.0, 2.2),
    ];
    check_area_sampling("curved patch", &patch(curved), &patch_surface(curved), 10);
}

/// Writes a little-endian RGB PFM whose first row is the bottom one.
fn write_pfm(path: &std::path::Path, w: usize, h: usize, rows_bottom_up: &[f32]) {
    let mut bytes = format!("PF\n{w} {h}\n-1\n").into_bytes();
    for &v in rows_bottom_up {
        for _ in 0..3 {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    std::fs::write(path, bytes).unwrap();
}

#[test]
fn emission_image_distribution_samples_patches() {
    let dir = common::temp_dir("shapes-emission");
    let (w, h) = (4usize, 3usize);
    let values: Vec<f32> = (0..w * h)
        .map(|i| [0.0, 1.0, 3.0, 0.5, 2.0, 0.25][i % 6] + (i / 6) as f32)
        .collect();
    let path = dir.join("emit.pfm");
    write_pfm(&path, w, h, &values);
    let params = dict(vec![
        pt3(
            "P",
            &[0.0, 0.0, 0.0, 3.0, 0.0, 0.0, 0.0, 2.0, 0.0, 3.0, 2.0, 0.0],
        ),
        string("emissionfilename", path.to_str().unwrap()),
    ]);
    let mut rep = pbrt::util::error::Reporter::silent();
    let shapes = create("bilinearmesh", &params, &mut rep).unwrap().shapes;
    assert_eq!(shapes.len(), 1);
    // uv cell (i, j), j from the bottom, has mass ∝ the file's row j.
    let total: f64 = values.iter().map(|&v| v as f64).sum();
    let n = 100_000;
    let mut obs = vec![0.0; w * h];
    let mut rng = TestRng::new(11);
    for _ in 0..n {
        let ss = shapes[0].sample(Vec2::new(rng.f32(), rng.f32())).unwrap();
        let uv = ss.intr.uv;
        let p = ss.intr.p();
        assert!((p.x - 3.0 * uv.x).abs() < 1e-4 && (p.y - 2.0 * uv.y).abs() < 1e-4);
        let (i, j) = (
            ((uv.x * w as f32) as usize).min(w - 1),
            ((uv.y * h as f32) as usize).min(h - 1),
        );
        obs[j * w + i] += 1.0;
        // Area density: the image density over the area (6).
        let want = values[j * w + i] as f64 / (total / (w * h) as f64) / 6.0;
        assert!(
            rel(ss.pdf as f64, want) < 1e-3 && rel(shapes[0].pdf(&ss.intr) as f64, want) < 1e-3
        );
    }
    let exp: Vec<f64> = values
        .iter()
        .map(|&v| v as f64 / total * n as f64)
        .collect();
    assert_chi_square("emission image", &obs, &exp);
}

/// Directions uniform in the cone of half-angle asin(R/d) about the
/// direction from `p` to `c` (the whole sphere when `p` is inside),
/// stratified n×n; returns the cone's solid angle and the directions.
fn cone_directions(p: DVec3, c: DVec3, radius: f64, n: usize) -> (f64, Vec<DVec3>) {
    let d = c - p;
    let cos_max = if d.length() <= radius {
        -1.0
    } else {
        (1.0 - (radius / d.length()).powi(2)).sqrt()
    };
    let z = if d.length() <= radius {
        DVec3::Z
    } else {
        d.normalize()
    };
    let x = if z.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    let x = (x - z * x.dot(z)).normalize();
    let y = z.cross(x);
    let mut out = Vec::with_capacity(n * n);
    for i in 0..n {
        for j in 0..n {
            let ct = 1.0 - (i as f64 + 0.5) / n as f64 * (1.0 - cos_max);
            let st = (1.0 - ct * ct).max(0.0).sqrt();
            let phi = 2.0 * PI * (j as f64 + 0.5) / n as f64;
            out.push(x * st * phi.cos() + y * st * phi.sin() + z * ct);
        }
    }
    (2.0 * PI * (1.0 - cos_max), out)
}

/// Solid-angle sampling from `ctx`: reported densities match `pdf_from`;
/// `pdf_from` integrates to 1 over the directions; samples fall in surface
/// bins as the density (converted to area: × |cos| / d², over the parts of
/// the surface `visible` from the point) says.
fn check_solid_angle_sampling(
    name: &str,
    shape: &Shape,
    surf: &Surface,
    ctx: ShapeSampleContext,
    visible: &dyn Fn(DVec3, DVec3) -> bool,
    seed: u64,
) {
    let rp = ctx.p().as_dvec3();
    let b = shape.bounds();
    let (c, r) = (
        (b.min + b.max).as_dvec3() * 0.5,
        (b.max - b.min).as_dvec3().length() * 0.5,
    );
    let (omega, dirs) = cone_directions(rp, c, r * 1.01, 256);
    let integral: f64 = dirs
        .iter()
        .map(|w| shape.pdf_from(&ctx, w.as_vec3()) as f64)
        .sum::<f64>()
        * omega
        / dirs.len() as f64;
    assert!(
        (integral - 1.0).abs() < 0.015,
        "{name}: solid-angle density integrates to {integral}"
    );

    let n = 100_000;
    let mut rng = TestRng::new(seed);
    let mut obs = vec![0.0; NB * NB];
    let mut got = 0;
    for _ in 0..n {
        let Some(ss) = shape.sample_from(&ctx, Vec2::new(rng.f32(), rng.f32())) else {
            continue;
        };
        got += 1;
        let p = ss.intr.p();
        let wi = (p - ctx.p()).normalize();
        let pdf = shape.pdf_from(&ctx, wi);
        assert!(
            rel(ss.pdf as f64, pdf as f64) < 2e-3,
            "{name}: sample pdf {} vs pdf_from {pdf} at {p}",
            ss.pdf
        );
        obs[bin_of((surf.locate)(p.as_dvec3()))] += 1.0;
    }
    assert!(
        got as f64 > 0.999 * n as f64,
        "{name}: {got} of {n} samples"
    );
    let masses = bin_masses(surf, |p, nrm| {
        let d = p - rp;
        if !visible(p, nrm) {
            return 0.0;
        }
        let w = d.normalize();
        shape.pdf_from(&ctx, w.as_vec3()) as f64 * nrm.dot(w).abs() / d.length_squared()
    });
    let total: f64 = masses.iter().sum();
    assert!(
        (total - 1.0).abs() < 0.01,
        "{name}: density over the surface integrates to {total}"
    );
    let exp: Vec<f64> = masses.iter().map(|m| m / total * got as f64).collect();
    assert_chi_square(name, &obs, &exp);
}

#[test]
fn solid_angle_sampling_matches_densities() {
    let all = |_: DVec3, _: DVec3| true;
    let id = DMat4::IDENTITY;
    let at = |p: DVec3| ShapeSampleContext::at_point(p.as_vec3(), 0.0);
    let with_normal = |p: DVec3, n: DVec3| {
        let n = n.normalize().as_vec3();
        ShapeSampleContext::new(pbrt::geometry::Point3fi::exact(p.as_vec3()), n, n, 0.0)
    };

    // Spheres from outside: the cone; only the near side is seen.
    let rot = Transform::translate(Vec3::new(0.5, -0.2, 0.3)) * Transform::rotate(30.0, Vec3::X);
    let sh = sphere(1.0, -1.0, 1.0, 360.0, rot);
    let surf = sphere_surface(1.0, -1.0, 1.0, 360.0, dm(&rot));
    let center = DVec3::new(0.5, -0.2, 0.3);
    for (k, rp) in [
        DVec3::new(3.0, 1.0, 0.5),
        DVec3::new(1.6, -0.2, 0.5),
        DVec3::new(30.0, 10.0, -5.0),
    ]
    .into_iter()
    .enumerate()
    {
        let front = move |p: DVec3, _: DVec3| (p - center).dot(rp - p) > 0.0;
        check_solid_angle_sampling(
            &format!("sphere from outside {k}"),
            &sh,
            &surf,
            at(rp),
            &front,
            20 + k as u64,
        );
    }
    // From inside: by area.
    check_solid_angle_sampling(
        "sphere from inside",
        &sh,
        &surf,
        at(center + DVec3::new(0.3, 0.2, -0.1)),
        &all,
        23,
    );
    // Partial spheres (by area) where no ray meets them twice: a bowl
    // seen from inside the sphere, a cap seen from below through the
    // missing part.
    let bowl = sphere(1.0, -1.0, 0.0, 360.0, Transform::IDENTITY);
    check_solid_angle_sampling(
        "bowl",
        &bowl,
        &sphere_surface(1.0, -1.0, 0.0, 360.0, id),
        at(DVec3::new(0.2, 0.1, 0.5)),
        &all,
        24,
    );
    let cap = sphere(1.0, 0.5, 1.0, 300.0, Transform::IDENTITY);
    check_solid_angle_sampling(
        "cap",
        &cap,
        &sphere_surface(1.0, 0.5, 1.0, 300.0, id),
        at(DVec3::new(0.1, -0.2, -3.0)),
        &all,
        34,
    );
    // An ellipsoid (non-uniform scale) from inside: by area, with the
    // rendering-space density.
    let aniso = Transform::rotate(25.0, Vec3::Y) * Transform::scale(1.0, 2.0, 0.5);
    check_solid_angle_sampling(
        "ellipsoid from inside",
        &sphere(1.0, -1.0, 1.0, 360.0, aniso),
        &sphere_surface(1.0, -1.0, 1.0, 360.0, dm(&aniso)),
        at(DVec3::new(0.1, 0.3, -0.05)),
        &all,
        35,
    );
    // A cylinder from a point inside it.
    let cy = cylinder(1.0, -1.0, 1.5, 360.0, rot);
    check_solid_angle_sampling(
        "cylinder from inside",
        &cy,
        &cylinder_surface(1.0, -1.0, 1.5, 360.0, dm(&rot)),
        at(dm(&rot).transform_point3(DVec3::new(0.2, -0.3, 0.1))),
        &all,
        25,
    );
    // Disks and annuli from above.
    let di = disk(0.0, 1.0, 0.3, 270.0, Transform::IDENTITY);
    check_solid_angle_sampling(
        "annulus",
        &di,
        &disk_surface(0.0, 1.0, 0.3, 270.0, id),
        at(DVec3::new(0.4, 0.2, 0.7)),
        &all,
        26,
    );

    // Triangles: spherical sampling (with and without the cosine warp) and
    // area sampling for a tiny one.
    let tp = [
        DVec3::new(-1.0, -1.0, 0.0),
        DVec3::new(1.5, -0.8, 0.2),
        DVec3::new(0.0, 1.2, -0.1),
    ]
    .map(|v| v.as_vec3().as_dvec3());
    let tri = triangle(tp);
    let ts = triangle_surface(tp);
    check_solid_angle_sampling(
        "triangle, spherical",
        &tri,
        &ts,
        at(DVec3::new(0.2, 0.3, 1.0)),
        &all,
        27,
    );
    check_solid_angle_sampling(
        "triangle, close",
        &tri,
        &ts,
        at(DVec3::new(0.0, 0.0, 0.15)),
        &all,
        28,
    );
    check_solid_angle_sampling(
        "triangle, cosine-warped",
        &tri,
        &ts,
        with_normal(DVec3::new(0.5, -0.2, 0.8), DVec3::new(0.3, 0.4, -1.0)),
        &all,
        29,
    );
    check_solid_angle_sampling(
        "triangle, far (area)",
        &tri,
        &ts,
        at(DVec3::new(40.0, 60.0, 80.0)),
        &all,
        30,
    );

    // Rectangles: spherical rectangle sampling, plain and warped; a curved
    // patch by area.
    let rect = [
        DVec3::new(-1.0, 0.0, -1.0),
        DVec3::new(1.0, 0.0, -1.0),
        DVec3::new(-1.0, 0.0, 0.5),
        DVec3::new(1.0, 0.0, 0.5),
    ];
    let rs = patch_surface(rect);
    let rp = patch(rect);
    check_solid_angle_sampling(
        "rectangle, spherical",
        &rp,
        &rs,
        at(DVec3::new(0.3, 0.8, 0.2)),
        &all,
        31,
    );
    check_solid_angle_sampling(
        "rectangle, warped",
        &rp,
        &rs,
        with_normal(DVec3::new(-0.4, 0.6, 0.1), DVec3::new(0.5, -1.0, 0.3)),
        &all,
        32,
    );
    let curved = [
        DVec3::new(0.0, 0.0, 0.0),
        DVec3::new(2.0, 0.5, 0.0),
        DVec3::new(0.2, 0.1, 1.5),
        DVec3::new(1.7, 0.3, 2.2),
    ];
    check_solid_angle_sampling(
        "curved patch",
        &patch(curved),
        &patch_surface(curved),
        at(DVec3::new(0.8, 4.0, 0.9)),
        &all,
        33,
    );
}

// ---------------------------------------------------------------------------
// Creation from parameters

use pbrt::scene::paramdict::ParameterDictionary;
use pbrt::scene::{FileLoc, ParsedParameter};

fn loc() -> FileLoc {
    FileLoc::new(Arc::from("test.pbrt"), 3, 7)
}

fn p(ty: &str, name: &str) -> ParsedParameter {
    ParsedParameter::new(ty, name, loc())
}

fn float(name: &str, v: &[f32]) -> ParsedParameter {
    let mut x = p("float", name);
    x.floats = v.to_vec();
    x
}

fn ints(name: &str, v: &[i32]) -> ParsedParameter {
    let mut x = p("integer", name);
    x.ints = v.to_vec();
    x
}

fn pt3(name: &str, v: &[f32]) -> ParsedParameter {
    let mut x = p("point3", name);
    x.floats = v.to_vec();
    x
}

fn normals(name: &str, v: &[f32]) -> ParsedParameter {
    let mut x = p("normal", name);
    x.floats = v.to_vec();
    x
}

fn string(name: &str, v: &str) -> ParsedParameter {
    let mut x = p("string", name);
    x.strings = vec![v.to_string()];
    x
}

fn texture(name: &str, v: &str) -> ParsedParameter {
    let mut x = p("texture", name);
    x.strings = vec![v.to_string()];
    x
}

fn dict(params: Vec<ParsedParameter>) -> ParameterDictionary {
    ParameterDictionary::new(params, Default::default()).unwrap()
}

fn create(
    name: &str,
    params: &ParameterDictionary,
    rep: &mut pbrt::util::error::Reporter,
) -> pbrt::scene::Result<CreatedShapes> {
    create_shapes(
        name,
        params,
        &identity(),
        false,
        &loc(),
        &ShapeOptions::default(),
        rep,
    )
}

#[test]
fn quadrics_from_parameters() {
    let mut rep = pbrt::util::error::Reporter::silent();
    let d = dict(vec![]);
    let s = create("sphere", &d, &mut rep).unwrap();
    assert_eq!(s.shapes.len(), 1);
    assert!(rel(s.shapes[0].area() as f64, 4.0 * PI) < 1e-6);
    assert_eq!(s.alpha, ShapeAlpha::Opaque);
    let d = dict(vec![
        float("radius", &[2.0]),
        float("zmin", &[0.0]),
        float("phimax", &[180.0]),
    ]);
    // zmax defaults to the radius: a quarter of the sphere.
    assert!(
        rel(
            create("sphere", &d, &mut rep).unwrap().shapes[0].area() as f64,
            4.0 * PI
        ) < 1e-6
    );
    d.report_unused().unwrap();
    let d = dict(vec![]);
    assert!(
        rel(
            create("cylinder", &d, &mut rep).unwrap().shapes[0].area() as f64,
            4.0 * PI
        ) < 1e-6
    );
    let d = dict(vec![float("innerradius", &[0.5]), float("height", &[3.0])]);
    let s = create("disk", &d, &mut rep).unwrap();
    assert!(rel(s.shapes[0].area() as f64, 0.75 * PI) < 1e-6);
    assert!((s.shapes[0].bounds().min.z - 3.0).abs() < 1e-6);
    assert!(rep.diagnostics.is_empty());
    // A misspelled parameter is left for report_unused.
    let d = dict(vec![float("radious", &[2.0])]);
    create("sphere", &d, &mut rep).unwrap();
    let e = d.report_unused().unwrap_err();
    assert!(e.message.contains("radious"), "{}", e.message);
    // Unknown shapes are fatal with the location.
    let e = create("teapot", &dict(vec![]), &mut rep).unwrap_err();
    assert_eq!(e.to_string(), "test.pbrt:3:7: teapot: shape type unknown.");
}

#[test]
fn alpha_is_recorded() {
    let mut rep = pbrt::util::error::Reporter::silent();
    let s = create("sphere", &dict(vec![float("alpha", &[0.0])]), &mut rep).unwrap();
    assert_eq!(s.alpha, ShapeAlpha::Constant(0.0));
    assert!(s.alpha.is_invisible());
    let s = create("disk", &dict(vec![float("alpha", &[0.5])]), &mut rep).unwrap();
    assert_eq!(s.alpha, ShapeAlpha::Constant(0.5));
    assert!(!s.alpha.is_invisible());
    assert_eq!(
        create("disk", &dict(vec![float("alpha", &[1.0])]), &mut rep)
            .unwrap()
            .alpha,
        ShapeAlpha::Opaque
    );
    let d = dict(vec![texture("alpha", "leaves")]);
    assert_eq!(
        create("disk", &d, &mut rep).unwrap().alpha,
        ShapeAlpha::Texture("leaves".into())
    );
    d.report_unused().unwrap();
    // The stochastic test: alpha 0 always skips, 1 never, 0.5 about half.
    let mut rng = TestRng::new(9);
    let mut skipped = 0;
    for _ in 0..10_000 {
        let (o, d) = (
            rand_vec(&mut rng, 10.0).as_vec3(),
            rand_dir(&mut rng).as_vec3(),
        );
        assert!(alpha_ignores_hit(0.0, o, d) && !alpha_ignores_hit(1.0, o, d));
        skipped += alpha_ignores_hit(0.5, o, d) as usize;
    }
    assert!((4700..5300).contains(&skipped), "{skipped}");
}

#[test]
fn triangle_meshes_from_parameters() {
    let quad = [
        0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 1.0, 0.0,
    ];
    let mut rep = pbrt::util::error::Reporter::silent();
    // Indices may be omitted for exactly three points.
    let s = create("trianglemesh", &dict(vec![pt3("P", &quad[..9])]), &mut rep).unwrap();
    assert_eq!(s.shapes.len(), 1);
    assert!(rel(s.shapes[0].area() as f64, 0.5) < 1e-6);
    // Not a multiple of 3: truncated with an Error.
    let d = dict(vec![pt3("P", &quad), ints("indices", &[0, 1, 2, 0, 2])]);
    let s = create("trianglemesh", &d, &mut rep).unwrap();
    assert_eq!(s.shapes.len(), 1);
    assert_eq!(rep.diagnostics.len(), 1);
    assert_eq!(
        rep.diagnostics[0].plain(),
        "Error: test.pbrt:3:7: Number of vertex indices 5 not a multiple of 3. Discarding 2 excess."
    );
    // Normals of the wrong count are discarded with an Error.
    let mut rep = pbrt::util::error::Reporter::silent();
    let d = dict(vec![
        pt3("P", &quad),
        ints("indices", &[0, 1, 2, 0, 2, 3]),
        normals("N", &[0.0, 0.0, 1.0]),
    ]);
    let s = create("trianglemesh", &d, &mut rep).unwrap();
    assert_eq!(s.shapes.len(), 2);
    assert!(rep.diagnostics[0]
        .message
        .contains("\"N\"s for triangle mesh must match"));
    if let Shape::Triangle(t) = &s.shapes[0] {
        assert!(t.mesh.n.is_empty());
    } else {
        panic!("not a triangle");
    }
    // An index out of range discards the mesh: fatal.
    let mut rep = pbrt::util::error::Reporter::silent();
    let d = dict(vec![pt3("P", &quad), ints("indices", &[0, 1, 4])]);
    let e = create("trianglemesh", &d, &mut rep).unwrap_err();
    assert_eq!(
        e.to_string(),
        "test.pbrt:3:7: trianglemesh: unable to create shape."
    );
    assert!(rep.diagnostics[0]
        .message
        .contains("out of-bounds vertex index 4 (4 \"P\""));
    let e = create(
        "trianglemesh",
        &dict(vec![pt3("P", &quad), ints("indices", &[0, -1, 2])]),
        &mut rep,
    )
    .unwrap_err();
    assert!(e.message.contains("unable to create shape"));
    // No P / no indices for 4 P.
    assert!(create(
        "trianglemesh",
        &dict(vec![ints("indices", &[0, 1, 2])]),
        &mut rep
    )
    .is_err());
    assert!(create("trianglemesh", &dict(vec![pt3("P", &quad)]), &mut rep).is_err());
    // Shading normals are interpolated and respected.
    let mut rep = pbrt::util::error::Reporter::silent();
    let d = dict(vec![
        pt3("P", &quad[..9]),
        normals("N", &[0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 0.3, 0.0, 1.0]),
        ints("faceIndices", &[7]),
    ]);
    let s = create("trianglemesh", &d, &mut rep).unwrap();
    let hit = s.shapes[0]
        .intersect(&Ray::new(Vec3::new(0.9, 0.5, 1.0), -Vec3::Z), f32::INFINITY)
        .unwrap();
    assert_eq!(hit.intr.face_index, 7);
    assert!(hit.intr.shading.n.x > 0.0 && hit.intr.n.dot(hit.intr.shading.n) > 0.0);
    assert!(rep.diagnostics.is_empty());
}

#[test]
fn bilinear_meshes_from_parameters() {
    let pts = [
        0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0,
    ];
    let mut rep = pbrt::util::error::Reporter::silent();
    let s = create("bilinearmesh", &dict(vec![pt3("P", &pts)]), &mut rep).unwrap();
    assert_eq!(s.shapes.len(), 1);
    assert!(rel(s.shapes[0].area() as f64, 1.0) < 1e-6);
    let d = dict(vec![pt3("P", &pts), ints("indices", &[0, 1, 2, 3, 0, 1])]);
    assert_eq!(
        create("bilinearmesh", &d, &mut rep).unwrap().shapes.len(),
        1
    );
    assert!(rep.diagnostics[0].message.contains("not a multiple of 4"));
    let e = create(
        "bilinearmesh",
        &dict(vec![pt3("P", &pts), ints("indices", &[0, 1, 2, 9])]),
        &mut rep,
    )
    .unwrap_err();
    assert!(e.message.contains("unable to create shape"));
    // emissionfilename is ignored with an Error when uv is given.
    let mut rep = pbrt::util::error::Reporter::silent();
    let mut uv = p("point2", "uv");
    uv.floats = vec![0.0, 0.0, 1.0, 0.0, 0.0, 1.0, 1.0, 1.0];
    let d = dict(vec![
        pt3("P", &pts),
        uv,
        string("emissionfilename", "nonexistent.exr"),
    ]);
    assert_eq!(
        create("bilinearmesh", &d, &mut rep).unwrap().shapes.len(),
        1
    );
    assert!(rep.diagnostics[0]
        .message
        .contains("\"emissionfilename\" is currently ignored"));
    // A missing emission image is fatal.
    let d = dict(vec![
        pt3("P", &pts),
        string("emissionfilename", "nonexistent.exr"),
    ]);
    assert!(create("bilinearmesh", &d, &mut rep).is_err());
}

#[test]
fn plymesh_quads_become_patches() {
    let dir = common::temp_dir("shapes-ply");
    let ply = "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\n\
               element face 2\nproperty list uchar int vertex_indices\nend_header\n\
               0 0 0\n2 0 0\n2 1 0\n0 1 0\n3 3 3\n4 0 1 2 3\n3 1 4 2\n";
    std::fs::write(dir.join("m.ply"), ply).unwrap();
    let opts = ShapeOptions {
        search_dir: Some(&dir),
        ..Default::default()
    };
    let mut rep = pbrt::util::error::Reporter::silent();
    let d = dict(vec![string("filename", "m.ply")]);
    let s = create_shapes("plymesh", &d, &identity(), false, &loc(), &opts, &mut rep).unwrap();
    assert_eq!(s.shapes.len(), 2);
    let (mut tris, mut patches) = (0, 0);
    for sh in &s.shapes {
        match sh {
            Shape::Triangle(_) => tris += 1,
            Shape::BilinearPatch(bp) => {
                patches += 1;
                // File quad 0 1 2 3 is p00 p10 p01 p11 = 0 1 3 2.
                let v = bp.vertices();
                assert_eq!(
                    v,
                    [
                        Vec3::new(0.0, 0.0, 0.0),
                        Vec3::new(2.0, 0.0, 0.0),
                        Vec3::new(0.0, 1.0, 0.0),
                        Vec3::new(2.0, 1.0, 0.0)
                    ]
                );
                assert!(rel(sh.area() as f64, 2.0) < 1e-6);
            }
            _ => panic!("unexpected shape"),
        }
    }
    assert_eq!((tris, patches), (1, 1));
    d.report_unused().unwrap();
    // A missing file is fatal at the shape's location.
    let d = dict(vec![string("filename", "missing.ply")]);
    let e = create_shapes("plymesh", &d, &identity(), false, &loc(), &opts, &mut rep).unwrap_err();
    assert!(e.to_string().starts_with("test.pbrt:3:7: "), "{e}");
    // Displacement needs the texture.
    let d = dict(vec![
        string("filename", "m.ply"),
        texture("displacement", "bumps"),
    ]);
    let e = create_shapes("plymesh", &d, &identity(), false, &loc(), &opts, &mut rep).unwrap_err();
    assert!(e.message.contains("bumps: no such texture defined."), "{e}");
}

#[test]
fn cosine_warp_follows_the_cosine_at_the_corners() {
    // With a shading normal at the reference point, spherical sampling is
    // warped by bilinear weights equal to |cos θ| towards each corner, so
    // the density near corner i over that near corner j is cos_i / cos_j.
    let ns = DVec3::new(0.2, 0.3, -1.0).normalize();
    let rp = DVec3::new(0.1, 0.2, 1.5);
    let ctx = ShapeSampleContext::new(
        pbrt::geometry::Point3fi::exact(rp.as_vec3()),
        ns.as_vec3(),
        ns.as_vec3(),
        0.0,
    );
    let check = |name: &str, shape: &Shape, corners: &[DVec3]| {
        let centre = corners.iter().sum::<DVec3>() / corners.len() as f64;
        let near = |c: DVec3| c + (centre - c) * 1e-3;
        let cos = |c: DVec3| (near(c) - rp).normalize().dot(ns).abs();
        let pdf = |c: DVec3| shape.pdf_from(&ctx, (near(c) - rp).normalize().as_vec3()) as f64;
        for &a in corners {
            for &b in corners {
                let (r_pdf, r_cos) = (pdf(a) / pdf(b), cos(a) / cos(b));
                assert!(
                    rel(r_pdf, r_cos) < 0.02,
                    "{name}: density ratio {r_pdf} vs cosine ratio {r_cos}"
                );
            }
        }
    };
    let tp = [
        DVec3::new(-1.0, -1.0, 0.0),
        DVec3::new(1.5, -0.8, 0.2),
        DVec3::new(0.0, 1.2, -0.1),
    ]
    .map(|v| v.as_vec3().as_dvec3());
    check("triangle", &triangle(tp), &tp);
    let rect = [
        DVec3::new(-1.0, -1.0, 0.0),
        DVec3::new(1.0, -1.0, 0.0),
        DVec3::new(-1.0, 1.5, 0.0),
        DVec3::new(1.0, 1.5, 0.0),
    ];
    check("rectangle", &patch(rect), &rect);
}

#[test]
fn curves_and_subdivision_surfaces_from_parameters() {
    let mut rep = pbrt::util::error::Reporter::silent();
    // One cubic Bézier segment split 2^2 ways.
    let d = dict(vec![
        pt3(
            "P",
            &[0.0, 0.0, 0.0, 1.0, 1.0, 0.0, 2.0, -1.0, 0.0, 3.0, 0.0, 0.0],
        ),
        ints("splitdepth", &[2]),
    ]);
    let s = create("curve", &d, &mut rep).unwrap();
    assert_eq!(s.shapes.len(), 4);
    assert!(s.shapes.iter().all(|c| matches!(c, Shape::Curve(_))));
    d.report_unused().unwrap();
    // A tetrahedron refined twice: 4 · 4² triangles.
    let d = dict(vec![
        pt3(
            "P",
            &[
                1.0, 1.0, 1.0, -1.0, -1.0, 1.0, -1.0, 1.0, -1.0, 1.0, -1.0, -1.0,
            ],
        ),
        ints("indices", &[0, 1, 2, 0, 3, 1, 0, 2, 3, 1, 3, 2]),
        ints("levels", &[2]),
    ]);
    let s = create("loopsubdiv", &d, &mut rep).unwrap();
    assert_eq!(s.shapes.len(), 64);
    assert!(s.shapes.iter().all(|t| matches!(t, Shape::Triangle(_))));
    // The limit surface lies inside the control tetrahedron's bounds.
    let b = s
        .shapes
        .iter()
        .fold(pbrt::geometry::Bounds3f::EMPTY, |b, t| b.union(&t.bounds()));
    assert!(b.min.cmpge(Vec3::splat(-1.0)).all() && b.max.cmple(Vec3::splat(1.0)).all());
    assert!(create("loopsubdiv", &dict(vec![]), &mut rep).is_err());
}
