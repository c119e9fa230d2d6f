//! Accelerators (src/accel/) against brute force: every BVH split method in
//! both layouts and the kd-tree must report the hit that testing every
//! primitive reports, on random triangle soups and a tessellated torus,
//! for 100,000 random rays each, with and without `t_max` limits; plus
//! degenerate inputs, thread-count determinism, pbrt-v4's SAH leaf/split
//! rule on hand-computed cases, parameters, and instancing.
//!
//! Truth is twofold: the same `f32` triangle test applied to every
//! primitive (the accelerator must find exactly that closest hit, up to
//! ties), and an independent Möller–Trumbore in `f64` written here, which
//! the `f32` test must match except on rays that pass within 1e-4
//! (barycentric) of a triangle edge, where `f32` rounding may pick the
//! neighbour.

use glam::{DVec3, Vec3};
use rayon::prelude::*;

use pbrt::accel::bvh::{FORCE_EQUAL_DEPTH, MAX_LEAF_PRIMS};
use pbrt::accel::instance::{Prototype, transform_bounds};
use pbrt::accel::testing::{random_rays, random_soup, torus_mesh, TriangleMesh};
use pbrt::accel::{
    Accelerator, Bvh, BvhLayout, BvhParams, Instance, InstanceSource, KdTree, KdTreeParams, PrimitiveSource,
    SplitMethod, WideBvh,
};
use pbrt::color::NamedColorSpace;
use pbrt::geometry::{Bounds3f, Ray};
use pbrt::scene::paramdict::ParameterDictionary;
use pbrt::scene::{FileLoc, ParsedParameter};
use pbrt::util::error::Reporter;
use pbrt::util::rng::Rng;
use pbrt::util::transform::Transform;

const N_RAYS: usize = 100_000;

// ---------------------------------------------------------------------------
// Truth

/// Möller–Trumbore in f64 without the inside test: distance and the
/// smallest barycentric (negative outside the triangle).
fn mt64(p: [Vec3; 3], o: DVec3, d: DVec3) -> Option<(f64, f64)> {
    let (p0, p1, p2) = (p[0].as_dvec3(), p[1].as_dvec3(), p[2].as_dvec3());
    let (e1, e2) = (p1 - p0, p2 - p0);
    let pv = d.cross(e2);
    let det = e1.dot(pv);
    if det == 0.0 {
        return None;
    }
    let tv = o - p0;
    let u = tv.dot(pv) / det;
    let qv = tv.cross(e1);
    let v = d.dot(qv) / det;
    let t = e2.dot(qv) / det;
    Some((t, u.min(v).min(1.0 - u - v)))
}

/// The closest hit over all triangles of a world-space triangle list.
#[derive(Clone, Copy, Debug)]
struct Truth64 {
    hit: Option<(f64, u32)>,
    /// Some triangle is hit or missed within 1e-4 (barycentric) of an edge,
    /// or the two closest hits are within 1e-4 relative, or a hit is within
    /// 1e-4 relative of `t_max`: the f32 test may legitimately differ.
    ambiguous: bool,
}

fn truth64(tris: &[[Vec3; 3]], ray: &Ray, t_max: f32) -> Truth64 {
    let (o, d) = (ray.o.as_dvec3(), ray.d.as_dvec3());
    let t_max = t_max as f64;
    let (mut first, mut second) = (None::<(f64, u32)>, f64::INFINITY);
    let mut ambiguous = false;
    for (i, &p) in tris.iter().enumerate() {
        let Some((t, margin)) = mt64(p, o, d) else { continue };
        if t <= 0.0 || margin < -1e-4 {
            continue;
        }
        ambiguous |= margin < 1e-4 || (t - t_max).abs() <= 1e-4 * t;
        if margin < 0.0 || t >= t_max {
            continue;
        }
        match first {
            Some((t0, _)) if t >= t0 => second = second.min(t),
            _ => {
                if let Some((t0, _)) = first {
                    second = t0;
                }
                first = Some((t, i as u32));
            }
        }
    }
    if let Some((t0, _)) = first {
        ambiguous |= second - t0 <= 1e-4 * t0;
    }
    Truth64 { hit: first, ambiguous }
}

/// The closest hit by the source's own f32 test over every primitive.
fn brute<S: PrimitiveSource>(src: &S, ray: &Ray, t_max: f32) -> Option<(f32, u32)> {
    let mut best = None;
    let mut t_max = t_max;
    for i in 0..src.len() {
        if let Some((t, _)) = src.intersect(i, ray, t_max) {
            t_max = t;
            best = Some((t, i as u32));
        }
    }
    best
}

fn same_hit(a: Option<(f32, u32)>, b: Option<(f32, u32)>) -> bool {
    match (a, b) {
        (None, None) => true,
        (Some((ta, pa)), Some((tb, pb))) => pa == pb || (ta - tb).abs() <= 1e-4 * ta.abs().max(tb.abs()),
        _ => false,
    }
}

/// Rays with a `t_max` each: a third unlimited, the rest limited to a
/// random fraction of the scene's diagonal (some very short).
fn rays_with_limits(bounds: &Bounds3f, n: usize, seed: u64) -> Vec<(Ray, f32)> {
    let diag = bounds.diagonal().length();
    let mut rng = Rng::with_sequence(seed ^ 0x5eed);
    random_rays(bounds, 0.2, n, seed)
        .into_iter()
        .map(|r| {
            let t_max = match rng.uniform_u32_below(3) {
                0 => f32::INFINITY,
                1 => rng.uniform_f32() * diag,
                _ => rng.uniform_f32() * 0.05 * diag,
            };
            (r, t_max)
        })
        .collect()
}

fn all_accels(bounds: &[Bounds3f]) -> Vec<(String, Accelerator)> {
    let mut v = Vec::new();
    // Middle and equal ignore maxnodeprims, as in pbrt-v4.
    let configs = [(SplitMethod::Sah, 1), (SplitMethod::Sah, 4), (SplitMethod::Hlbvh, 1), (SplitMethod::Hlbvh, 4), (SplitMethod::Middle, 4), (SplitMethod::EqualCounts, 4)];
    for (m, max) in configs {
        {
            let bvh = Bvh::build(bounds, &BvhParams { max_prims_in_node: max, split_method: m });
            v.push((format!("{m:?}/{max}/wide"), Accelerator::Wide(WideBvh::from_bvh(&bvh))));
            v.push((format!("{m:?}/{max}/binary"), Accelerator::Bvh(bvh)));
        }
    }
    v.push(("kdtree".into(), Accelerator::KdTree(KdTree::build(bounds, &KdTreeParams::default()))));
    v.push((
        "kdtree/maxprims4".into(),
        Accelerator::KdTree(KdTree::build(bounds, &KdTreeParams { max_prims: 4, ..KdTreeParams::default() })),
    ));
    v
}

/// Every accelerator against the f32 brute force (exactly, up to ties),
/// and the f32 brute force against the f64 truth (except near edges).
fn check_against_brute_force(mesh: &TriangleMesh, n_rays: usize, seed: u64) {
    let bounds: Vec<Bounds3f> = (0..mesh.len()).map(|i| mesh.bounds(i)).collect();
    let world = bounds.iter().fold(Bounds3f::EMPTY, |a, b| a.union(b));
    let rays = rays_with_limits(&world, n_rays, seed);
    let tris: Vec<[Vec3; 3]> = (0..mesh.len()).map(|i| mesh.vertices(i)).collect();
    let expected: Vec<(Option<(f32, u32)>, Truth64)> =
        rays.par_iter().map(|(r, t)| (brute(mesh, r, *t), truth64(&tris, r, *t))).collect();

    let hits = expected.iter().filter(|e| e.0.is_some()).count();
    assert!(hits > n_rays / 20 && hits < n_rays - n_rays / 20, "rays should both hit and miss: {hits}");

    // The f32 test against the f64 truth.
    let mut ambiguous = 0;
    for (i, (b, t)) in expected.iter().enumerate() {
        let t64 = t.hit.map(|(t, p)| (t as f32, p));
        if t.ambiguous {
            ambiguous += 1;
            continue;
        }
        assert!(same_hit(*b, t64), "ray {i} {:?}: f32 {:?} vs f64 {:?}", rays[i], b, t.hit);
    }
    assert!(ambiguous < n_rays / 100, "too many near-edge rays: {ambiguous}");

    for (name, accel) in all_accels(&bounds) {
        let bad: Vec<usize> = (0..rays.len())
            .into_par_iter()
            .filter(|&i| {
                let (r, t_max) = &rays[i];
                let got = accel.intersect(mesh, r, *t_max).map(|h| (h.0, h.1));
                let any = accel.intersect_p(mesh, r, *t_max);
                !same_hit(got, expected[i].0) || any != expected[i].0.is_some()
            })
            .collect();
        assert!(bad.is_empty(), "{name}: {} of {} rays differ, first ray {:?}", bad.len(), rays.len(), rays[bad[0]]);
    }
}

#[test]
fn random_soup_matches_brute_force() {
    check_against_brute_force(&random_soup(2000, 0.08, 7), N_RAYS, 1);
}

#[test]
fn long_thin_soup_matches_brute_force() {
    // Long overlapping triangles: large boxes, many overlaps.
    check_against_brute_force(&random_soup(1000, 0.6, 8), N_RAYS / 2, 2);
}

#[test]
fn torus_matches_brute_force() {
    check_against_brute_force(&torus_mesh(40, 25, 5.0), N_RAYS, 3);
}

// ---------------------------------------------------------------------------
// Degenerate inputs

fn mesh_of(tris: &[[Vec3; 3]]) -> TriangleMesh {
    TriangleMesh {
        positions: tris.iter().flatten().copied().collect(),
        indices: (0..tris.len() as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect(),
    }
}

#[test]
fn empty_scene() {
    let mesh = TriangleMesh::default();
    for (name, a) in all_accels(&[]) {
        assert!(a.bounds().is_empty(), "{name}");
        let r = Ray::new(Vec3::ZERO, Vec3::X);
        assert!(a.intersect(&mesh, &r, f32::INFINITY).is_none(), "{name}");
        assert!(!a.intersect_p(&mesh, &r, f32::INFINITY), "{name}");
    }
}

#[test]
fn one_primitive() {
    let mesh = mesh_of(&[[Vec3::new(-1.0, -1.0, 2.0), Vec3::new(1.0, -1.0, 2.0), Vec3::new(0.0, 1.0, 2.0)]]);
    let bounds = [mesh.bounds(0)];
    for (name, a) in all_accels(&bounds) {
        let hit = a.intersect(&mesh, &Ray::new(Vec3::ZERO, Vec3::Z), f32::INFINITY);
        assert_eq!(hit.map(|h| (h.0, h.1)), Some((2.0, 0)), "{name}");
        assert!(a.intersect_p(&mesh, &Ray::new(Vec3::ZERO, Vec3::Z), 2.5), "{name}");
        assert!(!a.intersect_p(&mesh, &Ray::new(Vec3::ZERO, Vec3::Z), 1.5), "{name}");
        assert!(!a.intersect_p(&mesh, &Ray::new(Vec3::ZERO, -Vec3::Z), f32::INFINITY), "{name}");
        assert!(a.intersect(&mesh, &Ray::new(Vec3::new(5.0, 0.0, 0.0), Vec3::Z), f32::INFINITY).is_none(), "{name}");
    }
}

#[test]
fn identical_centroids() {
    // 1000 triangles of different sizes and orientations about one centre:
    // pbrt-v4 would make one leaf; ours halves it to leaves of at most 255.
    let mut rng = Rng::with_sequence(11);
    let tris: Vec<[Vec3; 3]> = (0..1000)
        .map(|_| {
            let a = pbrt::accel::testing::random_in_cube(&mut rng, 1.0);
            let b = pbrt::accel::testing::random_in_cube(&mut rng, 1.0);
            [a, b, -a - b] // centroid of the vertices 0; box centroids differ
        })
        .collect();
    let same: Vec<[Vec3; 3]> = (0..1000).map(|_| tris[0]).collect();
    for mesh in [mesh_of(&tris), mesh_of(&same)] {
        let bounds: Vec<Bounds3f> = (0..mesh.len()).map(|i| mesh.bounds(i)).collect();
        for m in [SplitMethod::Sah, SplitMethod::Hlbvh, SplitMethod::Middle, SplitMethod::EqualCounts] {
            let bvh = Bvh::build(&bounds, &BvhParams { max_prims_in_node: 4, split_method: m });
            assert!(bvh.nodes().iter().all(|n| (n.count as usize) <= MAX_LEAF_PRIMS), "{m:?}");
            check_structure(&bvh, &bounds);
        }
        let world = bounds.iter().fold(Bounds3f::EMPTY, |a, b| a.union(b));
        let rays = rays_with_limits(&world, 1000, 5);
        for (name, a) in all_accels(&bounds) {
            for (r, t) in &rays {
                let e = brute(&mesh, r, *t);
                assert!(same_hit(a.intersect(&mesh, r, *t).map(|h| (h.0, h.1)), e), "{name} {r:?}");
                assert_eq!(a.intersect_p(&mesh, r, *t), e.is_some(), "{name}");
            }
        }
    }
}

#[test]
fn flat_boxes_and_axis_parallel_rays() {
    // A grid of triangles in the plane z = 0 (every box flat in z), hit by
    // rays along the axes, some lying in the plane, some starting on it.
    let mut tris = Vec::new();
    for i in 0..30 {
        for j in 0..30 {
            let p = Vec3::new(i as f32, j as f32, 0.0);
            tris.push([p, p + Vec3::X, p + Vec3::Y]);
            tris.push([p + Vec3::X, p + Vec3::X + Vec3::Y, p + Vec3::Y]);
        }
    }
    let mesh = mesh_of(&tris);
    let bounds: Vec<Bounds3f> = (0..mesh.len()).map(|i| mesh.bounds(i)).collect();
    let mut rays = Vec::new();
    let mut rng = Rng::with_sequence(4);
    for _ in 0..3000 {
        let x = rng.uniform_f32() * 32.0 - 1.0;
        let y = rng.uniform_f32() * 32.0 - 1.0;
        rays.push(Ray::new(Vec3::new(x, y, 3.0), -Vec3::Z));
        rays.push(Ray::new(Vec3::new(x, y, -3.0), Vec3::Z));
        rays.push(Ray::new(Vec3::new(x, y, 0.0), Vec3::X));
        rays.push(Ray::new(Vec3::new(x, y, 1.0), Vec3::new(1.0, 1.0, -1.0)));
    }
    for (name, a) in all_accels(&bounds) {
        for r in &rays {
            let e = brute(&mesh, r, f32::INFINITY);
            assert!(same_hit(a.intersect(&mesh, r, f32::INFINITY).map(|h| (h.0, h.1)), e), "{name} {r:?}");
            assert_eq!(a.intersect_p(&mesh, r, f32::INFINITY), e.is_some(), "{name} {r:?}");
        }
        // Every ray straight down over the grid hits.
        let down = Ray::new(Vec3::new(10.3, 20.6, 3.0), -Vec3::Z);
        assert_eq!(a.intersect(&mesh, &down, f32::INFINITY).map(|h| h.0), Some(3.0), "{name}");
    }
}

#[test]
fn depth_is_bounded_on_adversarial_spacing() {
    // Centroids at 2^-k: each middle split peels off one primitive.
    let tris: Vec<[Vec3; 3]> = (0..400)
        .map(|k| {
            let x = (2.0f32).powi(-(k % 120)) + k as f32 * 1e-30;
            let p = Vec3::new(x, 0.0, 0.0);
            [p, p + Vec3::new(0.0, 1e-3, 0.0), p + Vec3::new(0.0, 0.0, 1e-3)]
        })
        .collect();
    let mesh = mesh_of(&tris);
    let bounds: Vec<Bounds3f> = (0..mesh.len()).map(|i| mesh.bounds(i)).collect();
    for m in [SplitMethod::Sah, SplitMethod::Middle, SplitMethod::Hlbvh] {
        let bvh = Bvh::build(&bounds, &BvhParams { max_prims_in_node: 1, split_method: m });
        assert!(bvh.depth() <= FORCE_EQUAL_DEPTH as usize + 32, "{m:?}: depth {}", bvh.depth());
        check_structure(&bvh, &bounds);
    }
}

/// Every node's box holds its primitives' boxes (leaves) or equals its
/// children's union (interior); every primitive is in exactly one leaf.
fn check_structure(bvh: &Bvh, bounds: &[Bounds3f]) {
    let nodes = bvh.nodes();
    let mut seen = vec![0u32; bounds.len()];
    let order = bvh.prim_order();
    assert_eq!(order.len(), bounds.len());
    for (i, n) in nodes.iter().enumerate() {
        let b = n.bounds();
        if n.is_leaf() {
            for &p in &order[n.offset as usize..(n.offset + n.count as u32) as usize] {
                let p = p as usize;
                seen[p] += 1;
                let u = b.union(&bounds[p]);
                assert_eq!(u, b, "leaf {i} does not hold primitive {p}");
            }
        } else {
            let u = nodes[i + 1].bounds().union(&nodes[n.offset as usize].bounds());
            assert_eq!(u, b, "interior {i} is not its children's union");
            assert!(n.offset as usize > i + 1);
        }
    }
    assert!(seen.iter().all(|&c| c == 1), "each primitive in exactly one leaf");
}

#[test]
fn structure_and_leaf_sizes() {
    let mesh = random_soup(5000, 0.05, 21);
    let bounds: Vec<Bounds3f> = (0..mesh.len()).map(|i| mesh.bounds(i)).collect();
    for max in [1, 2, 4, 8, 255] {
        for m in [SplitMethod::Sah, SplitMethod::Hlbvh, SplitMethod::Middle, SplitMethod::EqualCounts] {
            let bvh = Bvh::build(&bounds, &BvhParams { max_prims_in_node: max, split_method: m });
            check_structure(&bvh, &bounds);
            let largest = bvh.nodes().iter().map(|n| n.count as usize).max().unwrap();
            match m {
                // pbrt-v4: SAH leaves only at or under maxnodeprims.
                SplitMethod::Sah => assert!(largest <= max.max(1), "sah {max}: leaf of {largest}"),
                // Middle and equal split down to single primitives.
                SplitMethod::Middle | SplitMethod::EqualCounts => assert_eq!(largest, 1, "{m:?}"),
                // LBVH leaves are under maxnodeprims or share all 30 bits.
                SplitMethod::Hlbvh => assert!(largest < max.max(2) || largest <= 8, "hlbvh {max}: {largest}"),
            }
        }
    }
}

// ---------------------------------------------------------------------------
// pbrt-v4's SAH rule on cases computed by hand

fn unit_box_at(x: f32) -> Bounds3f {
    Bounds3f::new(Vec3::new(x, 0.0, 0.0), Vec3::new(x + 1.0, 1.0, 1.0))
}

#[test]
fn sah_leaf_or_split_by_hand() {
    let sah = |max| BvhParams { max_prims_in_node: max, split_method: SplitMethod::Sah };
    // Three nearly coincident unit boxes: node area 6.08; the best split
    // costs 1/2 + (1 * 6 + 2 * 6.04) / 6.08 = 3.47, more than the leaf's 3.
    let close = [unit_box_at(0.0), unit_box_at(0.01), unit_box_at(0.02)];
    assert_eq!(Bvh::build(&close, &sah(4)).nodes().len(), 1, "a leaf when it is cheaper and 3 <= 4");
    assert!(Bvh::build(&close, &sah(2)).nodes().len() > 1, "more than maxnodeprims: split");
    // Far apart: node area 86; split cost 1/2 + (6 + 2 * 46) / 86 = 1.64.
    let far = [unit_box_at(0.0), unit_box_at(10.0), unit_box_at(20.0)];
    let bvh = Bvh::build(&far, &sah(4));
    assert_eq!(bvh.nodes().len(), 5, "split into 1 + 2, then 2 into 1 + 1");
    assert_eq!(bvh.nodes()[0].axis, 0);
    // Two primitives are always split (pbrt-v4's equal split for n <= 2).
    assert_eq!(Bvh::build(&close[..2], &sah(4)).nodes().len(), 3);
}

#[test]
fn kdtree_default_depth() {
    let p = KdTreeParams::default();
    // round(8 + 1.3 floor(log2 N))
    assert_eq!(p.depth_limit(1), 8);
    assert_eq!(p.depth_limit(1000), 20); // 8 + 1.3 * 9 = 19.7
    assert_eq!(p.depth_limit(1 << 20), 34); // 8 + 26
    assert_eq!(KdTreeParams { max_depth: 5, ..p }.depth_limit(1 << 20), 5);
    assert_eq!(KdTreeParams { max_depth: 500, ..p }.depth_limit(10), 64);
}

// ---------------------------------------------------------------------------
// Determinism

#[test]
fn build_is_independent_of_thread_count() {
    // Large enough for parallel children and parallel bucket reduction.
    let mesh = random_soup(300_000, 0.01, 31);
    let bounds: Vec<Bounds3f> = (0..mesh.len()).map(|i| mesh.bounds(i)).collect();
    let pool = |n| rayon::ThreadPoolBuilder::new().num_threads(n).build().unwrap();
    for m in [SplitMethod::Sah, SplitMethod::Hlbvh, SplitMethod::Middle, SplitMethod::EqualCounts] {
        let p = BvhParams { max_prims_in_node: 4, split_method: m };
        let one = pool(1).install(|| Bvh::build(&bounds, &p));
        let three = pool(3).install(|| Bvh::build(&bounds, &p));
        assert!(one == three, "{m:?}: the tree depends on the thread count");
        assert_eq!(WideBvh::from_bvh(&one), WideBvh::from_bvh(&three));
    }
}

// ---------------------------------------------------------------------------
// Parameters

fn dict(params: Vec<ParsedParameter>) -> ParameterDictionary {
    ParameterDictionary::new(params, NamedColorSpace::default()).unwrap()
}

fn loc() -> FileLoc {
    FileLoc::new("test.pbrt".into(), 1, 1)
}

fn string_param(name: &str, v: &str) -> ParsedParameter {
    let mut p = ParsedParameter::new("string", name, loc());
    p.strings.push(v.into());
    p
}

fn int_param(name: &str, v: i32) -> ParsedParameter {
    let mut p = ParsedParameter::new("integer", name, loc());
    p.ints.push(v);
    p
}

#[test]
fn parameters() {
    let mut rep = Reporter::default();
    let p = BvhParams::from_params(&dict(vec![]), None, &mut rep).unwrap();
    assert_eq!(p, BvhParams { max_prims_in_node: 4, split_method: SplitMethod::Sah });
    for (name, m) in [("sah", SplitMethod::Sah), ("hlbvh", SplitMethod::Hlbvh), ("middle", SplitMethod::Middle), ("equal", SplitMethod::EqualCounts)] {
        let d = dict(vec![string_param("splitmethod", name), int_param("maxnodeprims", 7)]);
        let p = BvhParams::from_params(&d, None, &mut rep).unwrap();
        assert_eq!(p, BvhParams { max_prims_in_node: 7, split_method: m });
    }
    assert_eq!(rep.warnings().count(), 0);
    let d = dict(vec![string_param("splitmethod", "octree")]);
    assert_eq!(BvhParams::from_params(&d, None, &mut rep).unwrap().split_method, SplitMethod::Sah);
    let w: Vec<_> = rep.warnings().map(|d| d.message.clone()).collect();
    assert_eq!(w, vec!["BVH split method \"octree\" unknown.  Using \"sah\".".to_string()]);
    let d = dict(vec![int_param("maxnodeprims", 1000)]);
    assert_eq!(BvhParams::from_params(&d, None, &mut rep).unwrap().max_prims_in_node, 255);

    let k = KdTreeParams::from_params(&dict(vec![]), None, &mut rep).unwrap();
    assert_eq!(k, KdTreeParams { intersect_cost: 5, traversal_cost: 1, empty_bonus: 0.5, max_prims: 1, max_depth: -1 });
    let d = dict(vec![int_param("intersectcost", 80), int_param("maxprims", 3), int_param("maxdepth", 12)]);
    let k = KdTreeParams::from_params(&d, None, &mut rep).unwrap();
    assert_eq!((k.intersect_cost, k.max_prims, k.max_depth), (80, 3, 12));

    // CreateAccelerator: unknown names and unused parameters are errors.
    let b = [unit_box_at(0.0)];
    let mut rep = Reporter::default();
    assert!(Accelerator::create("bvh", &b, &dict(vec![]), BvhLayout::Wide, None, &mut rep).is_ok());
    assert!(Accelerator::create("kdtree", &b, &dict(vec![]), BvhLayout::Wide, None, &mut rep).is_ok());
    let e = Accelerator::create("octree", &b, &dict(vec![]), BvhLayout::Wide, None, &mut rep).unwrap_err();
    assert!(e.message.contains("octree: accelerator type unknown."), "{}", e.message);
    let d = dict(vec![int_param("maxprims", 3)]);
    assert!(Accelerator::create("bvh", &b, &d, BvhLayout::Wide, None, &mut rep).is_err(), "maxprims is a kd-tree parameter");
}

// ---------------------------------------------------------------------------
// Instancing

#[test]
fn instances_match_flattened_geometry() {
    let proto_mesh = torus_mesh(16, 8, 3.0);
    let mut rng = Rng::with_sequence(9);
    let mut instances = Vec::new();
    let mut world_tris: Vec<([Vec3; 3], u32, u32)> = Vec::new();
    for k in 0..60u32 {
        let t = Transform::translate(pbrt::accel::testing::random_in_cube(&mut rng, 6.0))
            * Transform::rotate(360.0 * rng.uniform_f32(), pbrt::accel::testing::random_direction(&mut rng))
            * Transform::scale(0.5 + rng.uniform_f32(), 0.5 + rng.uniform_f32(), 0.5 + rng.uniform_f32());
        let proto = k % 2;
        instances.push(Instance { prototype: proto, render_from_instance: t });
        let n = if proto == 0 { proto_mesh.len() } else { 1 };
        for i in 0..n {
            let v = if proto == 0 { proto_mesh.vertices(i) } else { [Vec3::ZERO, Vec3::X, Vec3::Y] };
            world_tris.push((v.map(|p| t.apply_point(p)), k, i as u32));
        }
    }
    let single = mesh_of(&[[Vec3::ZERO, Vec3::X, Vec3::Y]]);
    let prototypes: Vec<Prototype<TriangleMesh>> = [proto_mesh, single]
        .into_iter()
        .map(|m| {
            let b: Vec<Bounds3f> = (0..m.len()).map(|i| m.bounds(i)).collect();
            let accel = Accelerator::Wide(WideBvh::from_bvh(&Bvh::build(&b, &BvhParams::default())));
            Prototype { accel, source: m }
        })
        .collect();
    let scene = InstanceSource { prototypes, instances };
    let inst_bounds: Vec<Bounds3f> = (0..scene.len()).map(|i| scene.bounds(i)).collect();
    for (i, b) in inst_bounds.iter().enumerate() {
        let inst = &scene.instances[i];
        let proto_b = scene.prototypes[inst.prototype as usize].accel.bounds();
        assert_eq!(*b, transform_bounds(&inst.render_from_instance, &proto_b));
    }
    let world = inst_bounds.iter().fold(Bounds3f::EMPTY, |a, b| a.union(b));
    let tris: Vec<[Vec3; 3]> = world_tris.iter().map(|t| t.0).collect();
    let rays = rays_with_limits(&world, 20_000, 17);
    for layout in [BvhLayout::Binary, BvhLayout::Wide] {
        let bvh = Bvh::build(&inst_bounds, &BvhParams::default());
        let top = match layout {
            BvhLayout::Binary => Accelerator::Bvh(bvh),
            BvhLayout::Wide => Accelerator::Wide(WideBvh::from_bvh(&bvh)),
        };
        let bad = rays
            .par_iter()
            .filter(|(r, t_max)| {
                let truth = truth64(&tris, r, *t_max);
                if truth.ambiguous {
                    return false;
                }
                let got = top.intersect(&scene, r, *t_max);
                let any = top.intersect_p(&scene, r, *t_max);
                let ok = match (got, truth.hit) {
                    (None, None) => true,
                    (Some((t, inst, h)), Some((te, p))) => {
                        let (ke, ie) = (world_tris[p as usize].1, world_tris[p as usize].2);
                        (inst == ke && h.prim == ie) || ((t as f64 - te).abs() <= 1e-4 * te)
                    }
                    _ => false,
                };
                !ok || any != truth.hit.is_some()
            })
            .count();
        assert_eq!(bad, 0, "{layout:?}: {bad} instanced rays differ from the flattened scene");
    }
}

/// Animated instances (spec §3.6, pbrt-v4 `AnimatedPrimitive`) mixed with
/// static ones: for rays at several times, the instanced scene must report
/// the hits of brute force over every prototype triangle carried into
/// render space by its instance's transform at that ray's time.
#[test]
fn animated_instances_match_geometry_at_ray_time() {
    use pbrt::accel::instance::InstancePlacement;
    use pbrt::accel::testing::{random_direction, random_in_cube};
    use pbrt::util::transform::AnimatedTransform;

    let proto_mesh = torus_mesh(16, 8, 3.0);
    let single = [Vec3::ZERO, Vec3::X, Vec3::Y];
    let mut rng = Rng::with_sequence(23);
    let placement = |rng: &mut Rng| {
        Transform::translate(random_in_cube(rng, 6.0))
            * Transform::rotate(360.0 * rng.uniform_f32(), random_direction(rng))
            * Transform::scale(0.5 + rng.uniform_f32(), 0.5 + rng.uniform_f32(), 0.5 + rng.uniform_f32())
    };
    let instances: Vec<Instance<InstancePlacement>> = (0..40u32)
        .map(|k| {
            let start = placement(&mut rng);
            let render_from_instance = if k % 4 == 3 {
                InstancePlacement::Static(start)
            } else {
                let end = placement(&mut rng);
                InstancePlacement::Animated(Box::new(AnimatedTransform::new(start, 0.0, end, 1.0)))
            };
            Instance { prototype: k % 2, render_from_instance }
        })
        .collect();
    let prototypes: Vec<Prototype<TriangleMesh>> = [proto_mesh.clone(), mesh_of(&[single])]
        .into_iter()
        .map(|m| {
            let b: Vec<Bounds3f> = (0..m.len()).map(|i| m.bounds(i)).collect();
            Prototype { accel: Accelerator::Wide(WideBvh::from_bvh(&Bvh::build(&b, &BvhParams::default()))), source: m }
        })
        .collect();
    let scene = InstanceSource { prototypes, instances };
    let inst_bounds: Vec<Bounds3f> = (0..scene.len()).map(|i| scene.bounds(i)).collect();
    let world = inst_bounds.iter().fold(Bounds3f::EMPTY, |a, b| a.union(b));
    let bvh = Bvh::build(&inst_bounds, &BvhParams::default());
    let tops = [Accelerator::Wide(WideBvh::from_bvh(&bvh)), Accelerator::Bvh(bvh)];

    // Times at and between the keyframes, one past the end (clamped).
    for (k, time) in [0.0f32, 0.13, 0.5, 0.77, 1.0, 1.5].into_iter().enumerate() {
        // Render-space triangles at `time`, with (instance, prim) labels.
        let mut world_tris: Vec<([Vec3; 3], u32, u32)> = Vec::new();
        for (j, inst) in scene.instances.iter().enumerate() {
            let t = match &inst.render_from_instance {
                InstancePlacement::Static(t) => *t,
                InstancePlacement::Animated(a) => a.interpolate(time),
            };
            let n = if inst.prototype == 0 { proto_mesh.len() } else { 1 };
            for i in 0..n {
                let v = if inst.prototype == 0 { proto_mesh.vertices(i) } else { single };
                let w = v.map(|p| t.apply_point(p));
                // The motion bound holds the geometry at this time.
                assert!(w.iter().all(|&p| inst_bounds[j].inside(p)), "instance {j} leaves its box at {time}");
                world_tris.push((w, j as u32, i as u32));
            }
        }
        let tris: Vec<[Vec3; 3]> = world_tris.iter().map(|t| t.0).collect();
        let rays: Vec<(Ray, f32)> = rays_with_limits(&world, 3_000, 40 + k as u64)
            .into_iter()
            .map(|(r, t_max)| (Ray { time, ..r }, t_max))
            .collect();
        for top in &tops {
            let bad = rays
                .par_iter()
                .filter(|(r, t_max)| {
                    let truth = truth64(&tris, r, *t_max);
                    if truth.ambiguous {
                        return false;
                    }
                    let ok = match (top.intersect(&scene, r, *t_max), truth.hit) {
                        (None, None) => true,
                        (Some((t, inst, h)), Some((te, p))) => {
                            let (ke, ie) = (world_tris[p as usize].1, world_tris[p as usize].2);
                            (inst == ke && h.prim == ie) || ((t as f64 - te).abs() <= 1e-4 * te)
                        }
                        _ => false,
                    };
                    !ok || top.intersect_p(&scene, r, *t_max) != truth.hit.is_some()
                })
                .count();
            assert_eq!(bad, 0, "time {time}: {bad} rays differ from the geometry at that time");
        }
    }
}
