//! `AnimatedTransform::motion_bounds` (src/util/transform.rs) against
//! dense sampling of the motion it bounds and closed forms.
//!
//! Truth: the points of a box (its corners and random interior points)
//! carried by `AnimatedTransform::apply_point` at 10,000 times across the
//! shutter must all lie in the bound; a static transform's bound must be
//! the box of the corners transformed in `f64` here; a point rotating
//! half a turn about z must give the half-disc's box (closed form); and for
//! moderate motion the bound must not be loose: its volume at most
//! `LOOSENESS` times that of the box around the densely sampled corners.

use glam::{DVec3, Vec3};

use pbrt::geometry::Bounds3f;
use pbrt::util::rng::Rng;
use pbrt::util::transform::{AnimatedTransform, Transform};

const N_TIMES: usize = 10_000;
/// The most the bound's volume may exceed that of the densely sampled
/// motion for moderate motion (rotation ≤ 90°): the bound grows each side
/// by at most 1/1000 of the end boxes' diagonal, plus rounding.
const LOOSENESS: f32 = 1.05;

fn uniform(rng: &mut Rng, lo: f32, hi: f32) -> f32 {
    lo + (hi - lo) * rng.uniform_f32()
}

fn random_vec(rng: &mut Rng, h: f32) -> Vec3 {
    Vec3::new(uniform(rng, -h, h), uniform(rng, -h, h), uniform(rng, -h, h))
}

fn random_axis(rng: &mut Rng) -> Vec3 {
    loop {
        let v = random_vec(rng, 1.0);
        if v.length() > 0.1 {
            return v;
        }
    }
}

fn random_scale(rng: &mut Rng) -> Transform {
    Transform::scale(uniform(rng, 0.5, 2.0), uniform(rng, 0.5, 2.0), uniform(rng, 0.5, 2.0))
}

/// Keyframes `T R S` with the end rotation up to `max_turn` degrees from
/// the start, over a random time range.
fn random_animated(rng: &mut Rng, max_turn: f32) -> AnimatedTransform {
    let r0 = Transform::rotate(uniform(rng, 0.0, 360.0), random_axis(rng));
    let r1 = Transform::rotate(uniform(rng, 0.0, max_turn), random_axis(rng)) * r0;
    let start = Transform::translate(random_vec(rng, 5.0)) * r0 * random_scale(rng);
    let end = Transform::translate(random_vec(rng, 5.0)) * r1 * random_scale(rng);
    let t0 = uniform(rng, -1.0, 1.0);
    AnimatedTransform::new(start, t0, end, t0 + uniform(rng, 0.1, 2.0))
}

fn random_box(rng: &mut Rng) -> Bounds3f {
    let c = random_vec(rng, 3.0);
    let half = Vec3::new(uniform(rng, 0.25, 1.5), uniform(rng, 0.25, 1.5), uniform(rng, 0.25, 1.5));
    Bounds3f::new(c - half, c + half)
}

/// `N_TIMES` times covering the range, both ends included.
fn times(a: &AnimatedTransform) -> impl Iterator<Item = f32> + '_ {
    (0..N_TIMES).map(move |k| {
        let u = k as f32 / (N_TIMES - 1) as f32;
        if k == N_TIMES - 1 { a.end_time } else { a.start_time + u * (a.end_time - a.start_time) }
    })
}

/// The box around the corners carried through the sampled times.
fn sampled_box(a: &AnimatedTransform, b: &Bounds3f) -> Bounds3f {
    times(a).fold(Bounds3f::EMPTY, |acc, t| {
        (0..8).fold(acc, |acc, i| acc.union_point(a.apply_point(b.corner(i), t)))
    })
}

#[test]
fn bound_holds_every_sampled_point() {
    let mut rng = Rng::with_sequence(31);
    for case in 0..60 {
        let a = random_animated(&mut rng, 180.0);
        let b = random_box(&mut rng);
        let mb = a.motion_bounds(&b);
        let mut pts: Vec<Vec3> = (0..8).map(|i| b.corner(i)).collect();
        for _ in 0..8 {
            pts.push(b.lerp(Vec3::new(rng.uniform_f32(), rng.uniform_f32(), rng.uniform_f32())));
        }
        for t in times(&a) {
            for &p in &pts {
                let q = a.apply_point(p, t);
                assert!(mb.inside(q), "case {case}: {p} at time {t} goes to {q}, outside {mb:?}");
            }
        }
    }
}

#[test]
fn half_turn_about_z_gives_the_half_disc_box() {
    // The point (1,0,0) turning 180° about z (the start and end quaternions
    // are a right angle apart; slerp takes the +z way round) sweeps the
    // upper half circle: x in [-1, 1], y in [0, 1], z = 0.
    let a = AnimatedTransform::new(Transform::IDENTITY, 0.0, Transform::rotate(179.0, Vec3::Z), 1.0);
    let mb = a.motion_bounds(&Bounds3f::from_point(Vec3::X));
    let truth_min = Vec3::new((179.0f32).to_radians().cos(), 0.0, 0.0);
    let truth_max = Vec3::new(1.0, 1.0, 0.0);
    let tol = 3e-3;
    assert!(mb.min.cmple(truth_min).all() && mb.max.cmpge(truth_max).all(), "{mb:?}");
    assert!((mb.min - truth_min).abs().max_element() <= tol, "{mb:?}");
    assert!((mb.max - truth_max).abs().max_element() <= tol, "{mb:?}");
}

#[test]
fn static_and_translating_bounds_are_exact() {
    let mut rng = Rng::with_sequence(5);
    for _ in 0..50 {
        let t = Transform::translate(random_vec(&mut rng, 5.0))
            * Transform::rotate(uniform(&mut rng, 0.0, 360.0), random_axis(&mut rng))
            * random_scale(&mut rng);
        let b = random_box(&mut rng);
        let mb = AnimatedTransform::from_static(t).motion_bounds(&b);
        // The corners transformed in f64 from the matrix.
        let m = t.matrix().m;
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        for i in 0..8 {
            let c = b.corner(i).as_dvec3();
            let row = |r: usize| {
                m[r][0] as f64 * c.x + m[r][1] as f64 * c.y + m[r][2] as f64 * c.z + m[r][3] as f64
            };
            let q = DVec3::new(row(0), row(1), row(2));
            lo = lo.min(q);
            hi = hi.max(q);
        }
        let tol = 1e-5 * (1.0 + hi.abs().max(lo.abs()).max_element());
        assert!((mb.min.as_dvec3() - lo).abs().max_element() <= tol, "{mb:?} vs {lo} {hi}");
        assert!((mb.max.as_dvec3() - hi).abs().max_element() <= tol, "{mb:?} vs {lo} {hi}");

        // Pure translation: the union of the box at both ends.
        let (d0, d1) = (random_vec(&mut rng, 5.0), random_vec(&mut rng, 5.0));
        let a = AnimatedTransform::new(Transform::translate(d0), 0.0, Transform::translate(d1), 1.0);
        let mb = a.motion_bounds(&b);
        let lo = (b.min + d0).min(b.min + d1);
        let hi = (b.max + d0).max(b.max + d1);
        assert!(mb.min.cmple(lo).all() && mb.max.cmpge(hi).all(), "{mb:?}");
        assert!((mb.min - lo).abs().max_element() <= 1e-3 && (mb.max - hi).abs().max_element() <= 1e-3, "{mb:?}");
    }
    assert_eq!(AnimatedTransform::default().motion_bounds(&Bounds3f::EMPTY), Bounds3f::EMPTY);
}

#[test]
fn bound_is_not_loose_for_moderate_motion() {
    let mut rng = Rng::with_sequence(77);
    let mut worst = 0.0f32;
    for _ in 0..40 {
        let a = random_animated(&mut rng, 90.0);
        let b = random_box(&mut rng);
        let dense = sampled_box(&a, &b);
        let ratio = a.motion_bounds(&b).volume() / dense.volume();
        worst = worst.max(ratio);
    }
    assert!(worst <= LOOSENESS, "bound volume {worst} times the sampled motion's");
    eprintln!("worst volume ratio {worst}");
}
