//! The `curve` shape (`pbrt::shapes::curve`), checked against independent
//! truth: the Bernstein closed form of Bézier curves and their derivatives,
//! the uniform B-spline basis functions, bounds holding sampled points of
//! the swept width, an analytic infinite cylinder for `cylinder` curves, a
//! strip of varying width for `flat` curves, a plane strip seen at an
//! angle and the slerp of end normals for `ribbon` curves, the length ×
//! width area of a straight curve, and pbrt-v4's parameter messages.

use std::sync::Arc;

use glam::{Vec2, Vec3};
use pbrt::color::NamedColorSpace;
use pbrt::geometry::Ray;
use pbrt::scene::paramdict::ParameterDictionary;
use pbrt::scene::{FileLoc, ParsedParameter};
use pbrt::shapes::curve::{
    blossom_cubic_bezier, create, cubic_bezier_control_points, cubic_bspline_to_bezier,
    elevate_quadratic_bezier_to_cubic, evaluate_cubic_bezier, quadratic_bspline_to_bezier,
    subdivide_cubic_bezier, Curve, CurveType,
};
use pbrt::shapes::ShapeIntersection;
use pbrt::util::error::Reporter;
use pbrt::util::rng::Rng;
use pbrt::util::transform::Transform;

// ---------------------------------------------------------------------------
// Helpers

fn loc() -> FileLoc {
    FileLoc::new("curve.pbrt".into(), 2, 5)
}

fn dict(params: Vec<ParsedParameter>) -> ParameterDictionary {
    ParameterDictionary::new(params, NamedColorSpace::default()).unwrap()
}

fn floats(ty: &str, name: &str, v: &[f32]) -> ParsedParameter {
    let mut p = ParsedParameter::new(ty, name, loc());
    p.floats.extend_from_slice(v);
    p
}

fn points(name: &str, v: &[Vec3]) -> ParsedParameter {
    floats(
        "point3",
        name,
        &v.iter().flat_map(|q| q.to_array()).collect::<Vec<_>>(),
    )
}

fn normals(v: &[Vec3]) -> ParsedParameter {
    floats(
        "normal",
        "N",
        &v.iter().flat_map(|q| q.to_array()).collect::<Vec<_>>(),
    )
}

fn string(name: &str, v: &str) -> ParsedParameter {
    let mut p = ParsedParameter::new("string", name, loc());
    p.strings.push(v.into());
    p
}

fn int(name: &str, v: i32) -> ParsedParameter {
    let mut p = ParsedParameter::new("integer", name, loc());
    p.ints.push(v);
    p
}

fn make(params: Vec<ParsedParameter>, t: Transform) -> (Vec<Curve>, Reporter) {
    let mut rep = Reporter::silent();
    let c = create(&dict(params), &Arc::new(t), false, &loc(), &mut rep).unwrap();
    (c, rep)
}

/// The closest hit over all pieces.
fn hit(curves: &[Curve], ray: &Ray) -> Option<ShapeIntersection> {
    let mut best: Option<ShapeIntersection> = None;
    for c in curves {
        if let Some(h) = c.intersect(ray, f32::INFINITY) {
            if best.as_ref().is_none_or(|b| h.t_hit < b.t_hit) {
                best = Some(h);
            }
        }
        assert_eq!(
            c.intersect(ray, f32::INFINITY).is_some(),
            c.intersect_p(ray, f32::INFINITY)
        );
    }
    best
}

fn random_points(rng: &mut Rng, n: usize) -> Vec<Vec3> {
    (0..n)
        .map(|_| Vec3::new(rng.uniform_f32(), rng.uniform_f32(), rng.uniform_f32()) * 4.0 - 2.0)
        .collect()
}

/// Σ C(n, i) uⁱ (1 − u)ⁿ⁻ⁱ pᵢ.
fn bernstein(p: &[Vec3], u: f32) -> Vec3 {
    let n = p.len() - 1;
    let binom =
        |n: usize, k: usize| (0..k).fold(1.0f32, |acc, i| acc * (n - i) as f32 / (i + 1) as f32);
    (0..=n)
        .map(|i| binom(n, i) * u.powi(i as i32) * (1.0 - u).powi((n - i) as i32) * p[i])
        .sum()
}

fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
    a.distance(b) <= tol
}

// ---------------------------------------------------------------------------
// Bézier and B-spline maths

#[test]
fn bezier_evaluation_matches_bernstein_form() {
    let mut rng = Rng::with_sequence(1);
    for _ in 0..50 {
        let p = random_points(&mut rng, 4);
        let cp = [p[0], p[1], p[2], p[3]];
        for k in 0..=20 {
            let u = k as f32 / 20.0;
            let (q, d) = evaluate_cubic_bezier(&cp, u);
            assert!(close(q, bernstein(&p, u), 1e-5));
            // C'(u) = 3 Σ B_{i,2}(u) (p_{i+1} − p_i).
            let legs: Vec<Vec3> = (0..3).map(|i| 3.0 * (p[i + 1] - p[i])).collect();
            assert!(close(d, bernstein(&legs, u), 1e-4));
            assert!(close(blossom_cubic_bezier(&cp, u, u, u), q, 1e-5));
        }
        // The blossom is symmetric in its arguments.
        let (a, b, c) = (0.2, 0.7, 0.45);
        let s = blossom_cubic_bezier(&cp, a, b, c);
        assert!(close(s, blossom_cubic_bezier(&cp, c, a, b), 1e-5));
        assert!(close(s, blossom_cubic_bezier(&cp, b, c, a), 1e-5));
    }
}

#[test]
fn subdivision_and_subranges_trace_the_same_curve() {
    let mut rng = Rng::with_sequence(2);
    for _ in 0..30 {
        let p = random_points(&mut rng, 4);
        let cp = [p[0], p[1], p[2], p[3]];
        let s = subdivide_cubic_bezier(&cp);
        let (lo, hi) = ([s[0], s[1], s[2], s[3]], [s[3], s[4], s[5], s[6]]);
        let (u0, u1) = (0.15, 0.8);
        let sub = cubic_bezier_control_points(&cp, u0, u1);
        for k in 0..=10 {
            let t = k as f32 / 10.0;
            assert!(close(bernstein(&lo, t), bernstein(&p, t / 2.0), 1e-5));
            assert!(close(bernstein(&hi, t), bernstein(&p, 0.5 + t / 2.0), 1e-5));
            assert!(close(
                bernstein(&sub, t),
                bernstein(&p, u0 + t * (u1 - u0)),
                1e-5
            ));
        }
    }
}

#[test]
fn bspline_and_quadratic_conversions_reproduce_the_curve() {
    let mut rng = Rng::with_sequence(3);
    for _ in 0..30 {
        let p = random_points(&mut rng, 4);
        let bez = cubic_bspline_to_bezier(&[p[0], p[1], p[2], p[3]]);
        let q = elevate_quadratic_bezier_to_cubic(&[p[0], p[1], p[2]]);
        let qb = quadratic_bspline_to_bezier(&[p[0], p[1], p[2]]);
        for k in 0..=10 {
            let t = k as f32 / 10.0;
            // Uniform cubic B-spline basis.
            let b3 = ((1.0 - t).powi(3) * p[0]
                + (3.0 * t.powi(3) - 6.0 * t * t + 4.0) * p[1]
                + (-3.0 * t.powi(3) + 3.0 * t * t + 3.0 * t + 1.0) * p[2]
                + t.powi(3) * p[3])
                / 6.0;
            assert!(close(bernstein(&bez, t), b3, 1e-5));
            // Degree elevation keeps the quadratic.
            assert!(close(bernstein(&q, t), bernstein(&p[..3], t), 1e-5));
            // Uniform quadratic B-spline basis.
            let b2 =
                ((1.0 - t).powi(2) * p[0] + (-2.0 * t * t + 2.0 * t + 1.0) * p[1] + t * t * p[2])
                    / 2.0;
            assert!(close(bernstein(&qb, t), b2, 1e-5));
        }
    }
}

#[test]
fn created_segments_follow_the_bspline_closed_form() {
    // Six B-spline control points, degree 3: three segments, each split in
    // 2^splitdepth pieces; together they trace the closed-form B-spline.
    let mut rng = Rng::with_sequence(4);
    let p = random_points(&mut rng, 6);
    let (curves, rep) = make(
        vec![
            points("P", &p),
            string("basis", "bspline"),
            int("splitdepth", 1),
        ],
        Transform::default(),
    );
    assert_eq!(rep.diagnostics.len(), 0);
    assert_eq!(curves.len(), 3 * 2);
    for (i, c) in curves.iter().enumerate() {
        let seg = i / 2;
        let (u0, u1) = c.u_range();
        assert_eq!((u0, u1), if i % 2 == 0 { (0.0, 0.5) } else { (0.5, 1.0) });
        for k in 0..=8 {
            let t = k as f32 / 8.0;
            let (q, _) = evaluate_cubic_bezier(&c.common().cp_obj, t);
            let b = ((1.0 - t).powi(3) * p[seg]
                + (3.0 * t.powi(3) - 6.0 * t * t + 4.0) * p[seg + 1]
                + (-3.0 * t.powi(3) + 3.0 * t * t + 3.0 * t + 1.0) * p[seg + 2]
                + t.powi(3) * p[seg + 3])
                / 6.0;
            assert!(close(q, b, 1e-5));
        }
    }
    // Degree-2 Bézier: 5 points make two segments sharing the middle point.
    let (curves, _) = make(
        vec![points("P", &p[..5]), int("degree", 2), int("splitdepth", 0)],
        Transform::default(),
    );
    assert_eq!(curves.len(), 2);
    for (seg, c) in curves.iter().enumerate() {
        for k in 0..=8 {
            let t = k as f32 / 8.0;
            let (q, _) = evaluate_cubic_bezier(&c.common().cp_obj, t);
            assert!(close(q, bernstein(&p[2 * seg..2 * seg + 3], t), 1e-5));
        }
    }
}

// ---------------------------------------------------------------------------
// Bounds and area

#[test]
fn bounds_hold_the_swept_width() {
    let mut rng = Rng::with_sequence(5);
    let t = Transform::translate(Vec3::new(1.0, -2.0, 0.5))
        * Transform::rotate(35.0, Vec3::new(1.0, 2.0, 3.0))
        * Transform::scale(2.0, 2.0, 2.0);
    for _ in 0..10 {
        let p = random_points(&mut rng, 7);
        let (curves, _) = make(
            vec![
                points("P", &p),
                floats("float", "width0", &[0.3]),
                floats("float", "width1", &[0.05]),
            ],
            t,
        );
        assert_eq!(curves.len(), 2 * 8);
        for c in &curves {
            let b = c.bounds();
            let (u0, u1) = c.u_range();
            let cm = c.common();
            for k in 0..=16 {
                let u = u0 + (u1 - u0) * k as f32 / 16.0;
                let (q, _) = evaluate_cubic_bezier(&cm.cp_obj, u);
                let r = 0.5 * ((1.0 - u) * cm.width[0] + u * cm.width[1]);
                // Every point within half the width of the spine, in any direction.
                for d in [
                    Vec3::X,
                    Vec3::NEG_X,
                    Vec3::Y,
                    Vec3::NEG_Y,
                    Vec3::Z,
                    Vec3::NEG_Z,
                ] {
                    let x = t.apply_point(q + r * d);
                    let outside_by = (x - x.clamp(b.min, b.max)).length();
                    assert!(
                        outside_by <= 1e-5 * (1.0 + x.abs().max_element()),
                        "{x} outside {b:?}"
                    );
                }
            }
        }
    }
}

fn straight_x(width: &[ParsedParameter]) -> Vec<ParsedParameter> {
    let p = [-1.0, -1.0 / 3.0, 1.0 / 3.0, 1.0].map(|x| Vec3::new(x, 0.0, 0.0));
    let mut v = vec![points("P", &p)];
    v.extend(width.iter().cloned());
    v
}

#[test]
fn area_of_a_straight_curve_is_length_times_width() {
    let (curves, _) = make(
        straight_x(&[floats("float", "width", &[0.2])]),
        Transform::default(),
    );
    let a: f32 = curves.iter().map(|c| c.area()).sum();
    assert!((a - 0.4).abs() < 1e-5, "{a}");
    let (curves, _) = make(
        straight_x(&[floats("float", "width", &[0.2])]),
        Transform::scale(2.0, 2.0, 2.0),
    );
    let a: f32 = curves.iter().map(|c| c.area()).sum();
    assert!((a - 1.6).abs() < 1e-4, "{a}");
    // Tapering linearly from 0.1 to 0.3: mean width 0.2.
    let w = [
        floats("float", "width0", &[0.1]),
        floats("float", "width1", &[0.3]),
    ];
    let (curves, _) = make(straight_x(&w), Transform::default());
    let a: f32 = curves.iter().map(|c| c.area()).sum();
    assert!((a - 0.4).abs() < 1e-5, "{a}");
    assert!(curves.iter().all(|c| c.sample(Vec2::splat(0.5)).is_none()));
}

// ---------------------------------------------------------------------------
// Intersection

#[test]
fn cylinder_curve_hits_like_an_analytic_cylinder() {
    // Axis: the x axis from −1 to 1, radius 0.1. Rays from all around,
    // aimed near the middle of the axis.
    let r = 0.1f32;
    let (curves, _) = make(
        straight_x(&[
            floats("float", "width", &[2.0 * r]),
            string("type", "cylinder"),
        ]),
        Transform::default(),
    );
    let mut rng = Rng::with_sequence(6);
    let (mut hits, mut misses) = (0, 0);
    for _ in 0..4000 {
        let dir = loop {
            let v = Vec3::new(rng.uniform_f32(), rng.uniform_f32(), rng.uniform_f32()) * 2.0 - 1.0;
            if v.length() > 0.1 && v.length() <= 1.0 && v.normalize().x.abs() < 0.7 {
                break v.normalize();
            }
        };
        let target = Vec3::new(
            rng.uniform_f32() - 0.5,
            0.3 * (rng.uniform_f32() - 0.5),
            0.3 * (rng.uniform_f32() - 0.5),
        );
        let ray = Ray::new(target - 4.0 * dir, dir * 1.7);
        // Distance between the ray's line and the x axis, and where they are closest.
        let (o, d) = (ray.o, ray.d);
        let dyz = Vec2::new(d.y, d.z);
        let t_axis = -Vec2::new(o.y, o.z).dot(dyz) / dyz.length_squared();
        let dist = (Vec2::new(o.y, o.z) + t_axis * dyz).length();
        let x_at = o.x + t_axis * d.x;
        if (dist - r).abs() < 2e-3 || x_at.abs() > 0.7 {
            continue;
        }
        let h = hit(&curves, &ray);
        assert_eq!(h.is_some(), dist < r, "dist {dist}");
        let Some(h) = h else {
            misses += 1;
            continue;
        };
        hits += 1;
        // Front surface of the cylinder: |(o + t d)_yz| = r.
        let half = (r * r - dist * dist).max(0.0).sqrt() / dyz.length();
        let t_front = t_axis - half;
        assert!(
            h.t_hit >= t_front - 1e-4 && h.t_hit <= t_axis + 1e-4,
            "t {} front {t_front} axis {t_axis}",
            h.t_hit
        );
        // The curve is met at the depth of its spine point nearest the ray.
        assert!(
            (h.t_hit - t_axis).abs() < 2e-3 * r / dyz.length() + 1e-4,
            "{} vs {t_axis}",
            h.t_hit
        );
        assert!(close(h.intr.p(), ray.at(h.t_hit), 1e-4));
        assert!((h.intr.uv.x - (x_at + 1.0) / 2.0).abs() < 1e-3);
        // Tube-like normal: perpendicular to the axis, leaning towards the
        // side of the axis the ray passes, within the linear-vs-arcsine
        // angle mapping (≤ 19°) of the analytic cylinder's normal.
        let n = h.intr.n;
        assert!(n.x.abs() < 1e-3, "{n}");
        let side = (Vec2::new(o.y, o.z) + t_axis * dyz).normalize();
        let analytic_sin = dist / r;
        let lean = Vec2::new(n.y, n.z).dot(side);
        if dist > 0.02 * r {
            assert!(lean > 0.0, "n {n} side {side} dist {dist}");
        }
        assert!(
            (lean.asin() - analytic_sin.asin()).abs() <= 19.5f32.to_radians(),
            "{lean} {analytic_sin}"
        );
    }
    assert!(hits > 300 && misses > 300, "{hits} {misses}");
}

#[test]
fn flat_curve_width_tapers_linearly() {
    let (w0, w1) = (0.1f32, 0.3f32);
    let params = straight_x(&[
        floats("float", "width0", &[w0]),
        floats("float", "width1", &[w1]),
    ]);
    // Placed by a rigid motion: rays are placed the same way.
    let t = Transform::translate(Vec3::new(0.5, 2.0, -1.0))
        * Transform::rotate(60.0, Vec3::new(0.3, -1.0, 0.2));
    let (curves, _) = make(params, t);
    for k in 0..=40 {
        let x = -0.95 + 1.9 * k as f32 / 40.0;
        let u = (x + 1.0) / 2.0;
        let half = 0.5 * ((1.0 - u) * w0 + u * w1);
        for (y, inside) in [
            (0.98 * half, true),
            (-0.98 * half, true),
            (1.02 * half, false),
            (-1.02 * half, false),
            (0.0, true),
        ] {
            let o = t.apply_point(Vec3::new(x, y, 5.0));
            let d = t.apply_vector(Vec3::new(0.0, 0.0, -1.0));
            let ray = Ray::new(o, d);
            let h = hit(&curves, &ray);
            assert_eq!(h.is_some(), inside, "x {x} y {y} half {half}");
            if let Some(h) = h {
                assert!((h.t_hit - 5.0).abs() < 1e-3);
                assert!((h.intr.uv.x - u).abs() < 1e-3);
                // v runs across the width: 1/2 on the spine, 0 and 1 at the edges.
                let v_off = (h.intr.uv.y - 0.5).abs();
                assert!(
                    (v_off - y.abs() / (2.0 * half)).abs() < 2e-3,
                    "v {}",
                    h.intr.uv.y
                );
                // A flat curve faces the ray.
                assert!(h.intr.n.dot(d).abs() > 0.9999);
            }
        }
    }
    // Beyond the ends of the curve: no hit.
    for x in [-1.05f32, 1.05] {
        let ray = Ray::new(
            t.apply_point(Vec3::new(x, 0.0, 5.0)),
            t.apply_vector(Vec3::new(0.0, 0.0, -1.0)),
        );
        assert!(hit(&curves, &ray).is_none());
    }
    // t_max below the distance: no hit.
    let ray = Ray::new(
        t.apply_point(Vec3::new(0.0, 0.0, 5.0)),
        t.apply_vector(Vec3::NEG_Z),
    );
    assert!(curves.iter().all(|c| !c.intersect_p(&ray, 4.9)));
}

#[test]
fn ribbon_matches_a_plane_strip_seen_at_an_angle() {
    // A strip in the plane z = 0, |y| ≤ w/2, along the x axis.
    let w = 0.4f32;
    let mut params = straight_x(&[floats("float", "width", &[w]), string("type", "ribbon")]);
    params.push(normals(&[Vec3::Z, Vec3::Z]));
    let (curves, rep) = make(params, Transform::default());
    assert_eq!(rep.diagnostics.len(), 0);
    for alpha_deg in [0.0f32, 30.0, 60.0, 80.0] {
        let a = alpha_deg.to_radians();
        let d = Vec3::new(0.0, a.sin(), -a.cos());
        let e = Vec3::X.cross(d); // across the view, perpendicular to the spine
        for k in 0..=20 {
            let b = (k as f32 / 10.0 - 1.0) * 0.5 * w;
            let x0 = 0.3;
            let ray = Ray::new(Vec3::new(x0, 0.0, 0.0) + b * e - 5.0 * d, d);
            // Where the ray meets the strip's plane.
            let t_plane = -ray.o.z / ray.d.z;
            let y = ray.at(t_plane).y;
            if ((y.abs() - 0.5 * w) / w).abs() < 0.02 {
                continue;
            }
            let h = hit(&curves, &ray);
            assert_eq!(
                h.is_some(),
                y.abs() <= 0.5 * w,
                "alpha {alpha_deg} b {b} y {y}"
            );
            if let Some(h) = h {
                assert!(h.intr.n.cross(Vec3::Z).length() < 1e-4, "{}", h.intr.n);
            }
        }
    }
    // Twisting ribbon: normal z at the start, y at the end; at u = 1/2 the
    // slerp gives (0, 1, 1)/√2 and the geometric normal follows it.
    let mut params = straight_x(&[floats("float", "width", &[w]), string("type", "ribbon")]);
    params.push(normals(&[Vec3::Z, Vec3::Y]));
    let (curves, _) = make(params, Transform::default());
    let want = Vec3::new(0.0, 1.0, 1.0).normalize();
    let ray = Ray::new(5.0 * want, -want);
    let h = hit(&curves, &ray).unwrap();
    assert!((h.intr.uv.x - 0.5).abs() < 1e-3);
    assert!(h.intr.n.cross(want).length() < 1e-3, "{}", h.intr.n);
}

// ---------------------------------------------------------------------------
// Parameters

fn messages(rep: &Reporter) -> Vec<String> {
    rep.diagnostics.iter().map(|d| d.plain()).collect()
}

#[test]
fn parameter_errors_as_pbrt_reports_them() {
    let p = random_points(&mut Rng::with_sequence(7), 8);
    let id = Transform::default;
    let (c, rep) = make(vec![points("P", &p[..5])], id());
    assert!(c.is_empty());
    assert_eq!(
        messages(&rep),
        ["Error: curve.pbrt:2:5: Invalid number of control points 5: for the degree 3 Bezier basis 4 + n * 3 are required, for n >= 0."]
    );
    // Too few points (pbrt-v4's unsigned arithmetic would let 1 through).
    let (c, rep) = make(vec![points("P", &p[..1])], id());
    assert!(c.is_empty() && rep.errors().count() == 1);
    let (c, rep) = make(
        vec![
            points("P", &p[..2]),
            string("basis", "bspline"),
            int("degree", 2),
        ],
        id(),
    );
    assert!(c.is_empty());
    assert_eq!(
        messages(&rep),
        ["Error: curve.pbrt:2:5: Invalid number of control points 2: for the degree 2 b-spline basis, must have >= 3."]
    );
    let (c, rep) = make(vec![points("P", &p[..4]), int("degree", 4)], id());
    assert!(c.is_empty());
    assert_eq!(
        messages(&rep),
        ["Error: curve.pbrt:2:5: Invalid degree 4: only degree 2 and 3 curves are supported."]
    );
    let (c, rep) = make(vec![points("P", &p[..4]), string("basis", "hermite")], id());
    assert!(c.is_empty());
    assert_eq!(
        messages(&rep),
        ["Error: curve.pbrt:2:5: Invalid basis \"hermite\": only \"bezier\" and \"bspline\" are supported."]
    );
    let (c, rep) = make(vec![points("P", &p[..4]), string("type", "tube")], id());
    assert_eq!(c.len(), 8);
    assert_eq!(c[0].common().curve_type, CurveType::Cylinder);
    assert_eq!(
        messages(&rep),
        ["Error: curve.pbrt:2:5: Unknown curve type \"tube\".  Using \"cylinder\"."]
    );
    let (c, rep) = make(vec![points("P", &p[..4]), string("type", "ribbon")], id());
    assert!(c.is_empty());
    assert_eq!(
        messages(&rep),
        ["Error: curve.pbrt:2:5: Must provide normals \"N\" at curve endpoints with ribbon curves."]
    );
    let (c, rep) = make(
        vec![
            points("P", &p[..7]),
            string("type", "ribbon"),
            normals(&[Vec3::Z; 2]),
        ],
        id(),
    );
    assert!(c.is_empty());
    assert_eq!(
        messages(&rep),
        ["Error: curve.pbrt:2:5: Invalid number of normals 2: must provide 3 normals for ribbon curves with 2 segments."]
    );
    let (c, rep) = make(vec![points("P", &p[..4]), normals(&[Vec3::Z; 2])], id());
    assert_eq!(c.len(), 8);
    assert_eq!(
        messages(&rep),
        ["Warning: Curve normals are only used with \"ribbon\" type curves."]
    );
    // splitdepth: 2^d pieces; negative acts as 0.
    let (c, _) = make(vec![points("P", &p[..4]), int("splitdepth", 5)], id());
    assert_eq!(c.len(), 32);
    let (c, _) = make(vec![points("P", &p[..4]), int("splitdepth", -3)], id());
    assert_eq!(c.len(), 1);
    // Widths along a multi-segment curve: linear in the segment index.
    let (c, _) = make(
        vec![
            points("P", &p[..7]),
            floats("float", "width0", &[1.0]),
            floats("float", "width1", &[3.0]),
            int("splitdepth", 0),
        ],
        id(),
    );
    assert_eq!(c[0].common().width, [1.0, 2.0]);
    assert_eq!(c[1].common().width, [2.0, 3.0]);
}
