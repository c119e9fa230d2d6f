//! Loop subdivision (`loopsubdiv` shape), checked against facts independent
//! of the implementation: counts (F' = 4F, V' = V + E), closed surfaces
//! staying closed with Euler's formula, valences of new vertices, limit
//! positions worked out by hand from Loop's masks, the limit projection
//! being the same whatever the level (the eigenvector property), the
//! convex-hull property, symmetry, planes staying planar (boundaries
//! included) with normals along the plane normal, affine invariance, and
//! pbrt-v4's parameter errors; and the refined control mesh against
//! trimesh's independent Loop implementation (fixtures in
//! `tests/data/loopsubdiv/`, made by `make_fixtures.py` there).

mod common;

use std::collections::{HashMap, HashSet};

use glam::{Mat3, Vec3};
use pbrt::color::NamedColorSpace;
use pbrt::scene::paramdict::ParameterDictionary;
use pbrt::scene::{FileLoc, ParsedParameter};
use pbrt::shapes::loopsubdiv::{create, loop_refine, loop_subdivide, LoopError};

use common::geometry::octahedron;

fn icosahedron() -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let g = (1.0 + 5f32.sqrt()) / 2.0;
    let p = [
        (-1.0, g, 0.0),
        (1.0, g, 0.0),
        (-1.0, -g, 0.0),
        (1.0, -g, 0.0),
        (0.0, -1.0, g),
        (0.0, 1.0, g),
        (0.0, -1.0, -g),
        (0.0, 1.0, -g),
        (g, 0.0, -1.0),
        (g, 0.0, 1.0),
        (-g, 0.0, -1.0),
        (-g, 0.0, 1.0),
    ]
    .map(|(x, y, z)| Vec3::new(x, y, z))
    .to_vec();
    let t = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    (p, t)
}

/// A planar n×n grid of unit squares in z = 0, each split into two
/// counter-clockwise triangles (seen from +z).
fn grid(n: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut p = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            p.push(Vec3::new(i as f32, j as f32, 0.0));
        }
    }
    let id = |i: u32, j: u32| j * (n + 1) + i;
    let mut t = Vec::new();
    for j in 0..n {
        for i in 0..n {
            t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    (p, t)
}

/// A torus (radii 2 and 0.7) of n × m vertices, each quad split along the
/// same diagonal, so every vertex has valence 6 (as `make_fixtures.py`).
fn torus(n: u32, m: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut p = Vec::new();
    for i in 0..n {
        for j in 0..m {
            let (theta, phi) = (
                2.0 * std::f64::consts::PI * i as f64 / n as f64,
                2.0 * std::f64::consts::PI * j as f64 / m as f64,
            );
            let rho = 2.0 + 0.7 * phi.cos();
            p.push(Vec3::new(
                (rho * theta.cos()) as f32,
                (rho * theta.sin()) as f32,
                (0.7 * phi.sin()) as f32,
            ));
        }
    }
    let id = |i: u32, j: u32| (i % n) * m + (j % m);
    let mut t = Vec::new();
    for i in 0..n {
        for j in 0..m {
            t.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            t.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    (p, t)
}

/// A half-disk fan in z = 0: centre on the boundary with `k` triangles, so
/// the centre is a boundary vertex of valence k + 1.
fn half_fan(k: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut p = vec![Vec3::ZERO];
    for i in 0..=k {
        let a = std::f32::consts::PI * i as f32 / k as f32;
        p.push(Vec3::new(a.cos(), a.sin(), 0.0));
    }
    let t = (0..k).map(|i| [0, i + 1, i + 2]).collect();
    (p, t)
}

fn undirected_edges(t: &[[u32; 3]]) -> HashMap<(u32, u32), usize> {
    let mut e = HashMap::new();
    for f in t {
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            *e.entry((a.min(b), a.max(b))).or_insert(0) += 1;
        }
    }
    e
}

fn valences(t: &[[u32; 3]], nv: usize) -> Vec<usize> {
    let mut nb: Vec<HashSet<u32>> = vec![HashSet::new(); nv];
    for &(a, b) in undirected_edges(t).keys() {
        nb[a as usize].insert(b);
        nb[b as usize].insert(a);
    }
    nb.iter().map(|s| s.len()).collect()
}

#[test]
fn counts_grow_as_loop_subdivision_requires() {
    for (p, t) in [octahedron(), icosahedron(), grid(3)] {
        let (mut v, mut f) = (p.len(), t.len());
        for level in 0..4 {
            let m = loop_subdivide(&p, &t, level).unwrap();
            assert_eq!(m.triangles.len(), f);
            assert_eq!(m.positions.len(), v);
            assert_eq!(m.normals.len(), v);
            // Each level: one new vertex per edge, four triangles per triangle.
            v += undirected_edges(&m.triangles).len();
            f *= 4;
        }
    }
}

#[test]
fn closed_meshes_stay_closed_with_consistent_winding() {
    for (p, t) in [octahedron(), icosahedron()] {
        let m = loop_subdivide(&p, &t, 3).unwrap();
        let e = undirected_edges(&m.triangles);
        assert!(e.values().all(|&c| c == 2));
        let mut directed = HashSet::new();
        for f in &m.triangles {
            for k in 0..3 {
                assert!(
                    directed.insert((f[k], f[(k + 1) % 3])),
                    "edge used twice in one direction"
                );
            }
        }
        let chi = m.positions.len() as i64 - e.len() as i64 + m.triangles.len() as i64;
        assert_eq!(chi, 2);
    }
}

#[test]
fn new_vertices_are_regular_and_old_ones_keep_their_valence() {
    let (p, t) = octahedron();
    let m = loop_subdivide(&p, &t, 2).unwrap();
    let val = valences(&m.triangles, m.positions.len());
    assert!(val[..6].iter().all(|&v| v == 4));
    assert!(val[6..].iter().all(|&v| v == 6));
    // A boundary: grid corners keep valence 2 or 3, new boundary vertices get 4.
    let (p, t) = grid(2);
    let m = loop_subdivide(&p, &t, 1).unwrap();
    let val = valences(&m.triangles, m.positions.len());
    assert!(val[p.len()..].iter().all(|&v| v == 4 || v == 6));
    let boundary_new = undirected_edges(&t).values().filter(|&&c| c == 1).count();
    assert_eq!(
        val[p.len()..].iter().filter(|&&v| v == 4).count(),
        boundary_new
    );
    assert_eq!(val[..p.len()], valences(&t, p.len())[..]);
}

/// The vertices of a fixture written by `tests/data/loopsubdiv/make_fixtures.py`.
fn fixture(name: &str) -> Vec<Vec3> {
    let path = format!(
        "{}/tests/data/loopsubdiv/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read_to_string(&path)
        .unwrap()
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| {
            let v: Vec<f32> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            Vec3::new(v[0], v[1], v[2])
        })
        .collect()
}

#[test]
fn refined_control_mesh_matches_trimesh() {
    // trimesh's even-vertex weight differs from pbrt-v4's except at valence
    // 3 and 6, which is all these closed meshes have.
    let tetra = (
        vec![
            Vec3::new(1.0, 1.0, 1.0),
            Vec3::new(1.0, -1.0, -1.0),
            Vec3::new(-1.0, 1.0, -1.0),
            Vec3::new(-1.0, -1.0, 1.0),
        ],
        vec![[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]],
    );
    for ((p, t), name) in [
        (tetra, "tetrahedron_l2.txt"),
        (torus(8, 6), "torus_8x6_l2.txt"),
    ] {
        let want = fixture(name);
        let (got, tris) = loop_refine(&p, &t, 2).unwrap();
        assert_eq!(got.len(), want.len(), "{name}");
        assert_eq!(tris.len(), t.len() * 16);
        // Same point sets (the vertex orders differ).
        for w in &want {
            let d = got
                .iter()
                .map(|g| g.distance(*w))
                .fold(f32::INFINITY, f32::min);
            assert!(
                d < 1e-5,
                "{name}: trimesh point {w} not produced (nearest {d})"
            );
        }
        for g in &got {
            assert!(
                want.iter().any(|w| w.distance(*g) < 1e-5),
                "{name}: extra point {g}"
            );
        }
    }
}

#[test]
fn octahedron_limit_points_worked_by_hand() {
    // Valence 4: β = 3/32, γ = 1/(4 + 3/(8β)) = 1/8, so an original vertex
    // v with ring {±e_j} has limit (1 - 4/8) v + (1/8) Σ ring = v / 2.
    let (p, t) = octahedron();
    for level in [0, 1, 3] {
        let m = loop_subdivide(&p, &t, level).unwrap();
        for (i, v) in p.iter().enumerate() {
            assert!(
                m.positions[i].distance(*v * 0.5) < 1e-6,
                "level {level}: {}",
                m.positions[i]
            );
        }
    }
    // Level 0, by symmetry, all limit normals are radial; with pbrt-v4's ring
    // order they point against the counter-clockwise winding, i.e. inward.
    let m = loop_subdivide(&p, &t, 0).unwrap();
    for (i, v) in p.iter().enumerate() {
        let n = m.normals[i].normalize();
        assert!(n.distance(-*v) < 1e-6, "{n}");
    }
}

#[test]
fn limit_projection_does_not_depend_on_level() {
    // The limit mask is the left eigenvector of the subdivision step, so the
    // limit point of a vertex is the same after any number of levels.
    let (p, t) = icosahedron();
    let l1 = loop_subdivide(&p, &t, 1).unwrap();
    let l4 = loop_subdivide(&p, &t, 4).unwrap();
    for i in 0..l1.positions.len() {
        let d = l1.positions[i].distance(l4.positions[i]);
        assert!(d < 2e-6 * l1.positions[i].length(), "vertex {i}: {d}");
    }
    // Normals of the limit surface agree too (in direction).
    for i in 0..l1.positions.len() {
        let (a, b) = (l1.normals[i].normalize(), l4.normals[i].normalize());
        assert!(a.dot(b) > 1.0 - 1e-5, "vertex {i}");
    }
}

#[test]
fn limit_normals_are_perpendicular_to_the_surface() {
    // As the mesh approaches the limit surface, the edges leaving a vertex
    // approach its tangent plane: the worst |cos| between a vertex normal and
    // an edge at that vertex falls like the edge length (halves per level).
    let (p, t) = icosahedron();
    let worst = |level: i32| {
        let m = loop_subdivide(&p, &t, level).unwrap();
        let mut worst: f32 = 0.0;
        for f in &m.triangles {
            for k in 0..3 {
                let (a, b) = (f[k] as usize, f[(k + 1) % 3] as usize);
                let e = (m.positions[b] - m.positions[a]).normalize();
                worst = worst.max(e.dot(m.normals[a].normalize()).abs());
            }
        }
        worst
    };
    let (w3, w4, w5) = (worst(3), worst(4), worst(5));
    assert!(
        w4 < 0.6 * w3 && w5 < 0.6 * w4 && w5 < 0.035,
        "{w3} {w4} {w5}"
    );
}

#[test]
fn stays_inside_the_control_hull_and_keeps_its_symmetry() {
    let (p, t) = octahedron();
    let m = loop_subdivide(&p, &t, 3).unwrap();
    let has = |w: Vec3| m.positions.iter().any(|q| q.distance(w) < 1e-5);
    for v in &m.positions {
        // Loop's masks are convex combinations: the convex hull of the
        // octahedron, |x| + |y| + |z| <= 1, holds every point.
        assert!(v.abs().element_sum() <= 1.0 + 1e-6);
        // Octahedral symmetry: coordinate swaps and sign flips map points to points.
        for w in [
            Vec3::new(v.y, v.x, v.z),
            Vec3::new(v.z, v.y, v.x),
            Vec3::new(-v.x, v.y, v.z),
        ] {
            assert!(has(w), "{w} missing");
        }
    }
}

#[test]
fn planes_stay_planar_with_boundaries_and_plane_normals() {
    // A tilted plane (affine image of the grid, whose corners have valence 2
    // and 3) and half fans whose centre is a boundary vertex of valence 3, 4,
    // 5, 7 exercise every boundary tangent rule.
    let tilt = Mat3::from_cols(
        Vec3::new(1.0, 0.2, 0.3),
        Vec3::new(-0.1, 1.0, 0.5),
        Vec3::new(0.0, 0.0, 1.0),
    );
    let plane_n = (tilt * Vec3::X).cross(tilt * Vec3::Y).normalize();
    let cases = [grid(3), half_fan(2), half_fan(3), half_fan(4), half_fan(6)];
    for (case, (p, t)) in cases.into_iter().enumerate() {
        let p: Vec<Vec3> = p.iter().map(|&v| tilt * v).collect();
        for level in [0, 1, 2] {
            let m = loop_subdivide(&p, &t, level).unwrap();
            for (q, n) in m.positions.iter().zip(&m.normals) {
                assert!(q.dot(plane_n).abs() < 1e-5, "point off the plane: {q}");
                assert!(n.length() > 0.0);
                // pbrt-v4's normals point against the counter-clockwise winding.
                let c = n.normalize().dot(plane_n);
                assert!(
                    c < -1.0 + 1e-5,
                    "case {case} level {level} normal {n} at {q} not along -plane normal ({c})"
                );
            }
        }
    }
}

#[test]
fn flat_grid_boundary_stays_on_the_square() {
    let (p, t) = grid(4);
    let m = loop_subdivide(&p, &t, 2).unwrap();
    let e = undirected_edges(&m.triangles);
    for (&(a, b), &c) in &e {
        if c == 1 {
            // Boundary edges stay on the border of [0, 4]² except near the
            // corners, which the boundary rule rounds off; all stay inside.
            for q in [m.positions[a as usize], m.positions[b as usize]] {
                assert!(q.x >= -1e-6 && q.y >= -1e-6 && q.x <= 4.0 + 1e-6 && q.y <= 4.0 + 1e-6);
            }
        }
    }
    // Midpoints of the bottom side away from the corners lie exactly on y = 0.
    let on_bottom = m
        .positions
        .iter()
        .filter(|q| q.y == 0.0 && q.x > 1.0 && q.x < 3.0)
        .count();
    assert!(on_bottom >= 7, "{on_bottom}");
}

#[test]
fn affine_maps_commute_with_subdivision() {
    let (p, t) = icosahedron();
    let a = Mat3::from_cols(
        Vec3::new(2.0, 0.1, 0.0),
        Vec3::new(0.0, 0.5, 0.3),
        Vec3::new(0.2, 0.0, 1.5),
    );
    let shift = Vec3::new(3.0, -1.0, 2.0);
    let q: Vec<Vec3> = p.iter().map(|&v| a * v + shift).collect();
    let m1 = loop_subdivide(&p, &t, 2).unwrap();
    let m2 = loop_subdivide(&q, &t, 2).unwrap();
    for (x, y) in m1.positions.iter().zip(&m2.positions) {
        assert!((a * *x + shift).distance(*y) < 1e-4);
    }
}

#[test]
fn bad_control_meshes_are_errors() {
    let (p, mut t) = octahedron();
    assert!(matches!(
        loop_subdivide(&p, &[[0, 1, 9]], 1),
        Err(LoopError::IndexOutOfRange { .. })
    ));
    assert!(matches!(
        loop_subdivide(&p, &[[0, 0, 1]], 1),
        Err(LoopError::DegenerateTriangle(0))
    ));
    // Flip one triangle: its edges now run the same way as its neighbours'.
    t[0] = [0, 4, 2];
    assert!(matches!(
        loop_subdivide(&p, &t, 1),
        Err(LoopError::InconsistentOrientation(..))
    ));
    // Three triangles on one edge.
    let (p, mut t) = octahedron();
    t.push([0, 2, 1]);
    assert!(matches!(
        loop_subdivide(&p, &t, 1),
        Err(LoopError::NonManifoldEdge(..))
    ));
    // Two fans touching at one vertex (a bow tie).
    let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::NEG_X, Vec3::NEG_Y];
    assert!(matches!(
        loop_subdivide(&p, &[[0, 1, 2], [0, 3, 4]], 1),
        Err(LoopError::NonManifoldVertex(0))
    ));
    // Too many levels.
    let (p, t) = octahedron();
    assert!(matches!(
        loop_subdivide(&p, &t, 14),
        Err(LoopError::TooManyTriangles { .. })
    ));
    // Unused vertices are dropped; negative levels act as 0.
    let mut p2 = p.clone();
    p2.push(Vec3::splat(9.0));
    assert_eq!(loop_subdivide(&p2, &t, 1).unwrap().positions.len(), 18);
    assert_eq!(loop_subdivide(&p, &t, -2).unwrap().triangles.len(), 8);
}

fn loc() -> FileLoc {
    FileLoc::new("test.pbrt".into(), 3, 7)
}

fn dict(params: Vec<ParsedParameter>) -> ParameterDictionary {
    ParameterDictionary::new(params, NamedColorSpace::default()).unwrap()
}

fn ints(name: &str, v: &[i32]) -> ParsedParameter {
    let mut p = ParsedParameter::new("integer", name, loc());
    p.ints.extend_from_slice(v);
    p
}

fn points(name: &str, v: &[Vec3]) -> ParsedParameter {
    let mut p = ParsedParameter::new("point3", name, loc());
    p.floats.extend(v.iter().flat_map(|q| q.to_array()));
    p
}

#[test]
fn creation_from_parameters() {
    let (p, t) = octahedron();
    let idx: Vec<i32> = t.iter().flatten().map(|&i| i as i32).collect();
    let d = dict(vec![
        points("P", &p),
        ints("indices", &idx),
        ints("levels", &[1]),
    ]);
    let m = create(&d, &loc()).unwrap();
    assert_eq!(m.triangles.len(), 32);
    d.report_unused().unwrap();
    // Default 3 levels; a trailing partial triangle is ignored.
    let mut idx2 = idx.clone();
    idx2.push(0);
    let m = create(&dict(vec![points("P", &p), ints("indices", &idx2)]), &loc()).unwrap();
    assert_eq!(m.triangles.len(), 8 * 64);

    let e = create(&dict(vec![points("P", &p)]), &loc()).unwrap_err();
    assert_eq!(
        e.message,
        "Vertex indices \"indices\" not provided for LoopSubdiv shape."
    );
    assert_eq!(e.loc, Some(loc()));
    let e = create(&dict(vec![ints("indices", &idx)]), &loc()).unwrap_err();
    assert_eq!(
        e.message,
        "Vertex positions \"P\" not provided for LoopSubdiv shape."
    );
    let e = create(
        &dict(vec![points("P", &p), ints("indices", &[0, 1, -1])]),
        &loc(),
    )
    .unwrap_err();
    assert!(e.message.contains("out of range"), "{}", e.message);
}
