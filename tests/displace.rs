//! Edge splitting and displacement (`pbrt::mesh::displace`), checked against
//! geometric facts: edge lengths, edge sharing of a closed surface (no
//! T-junctions), Euler's formula, area of a planar mesh, linear uv fields,
//! exact moves along normals, and hand-worked splits.

mod common;

use std::collections::HashMap;

use glam::Vec3;
use pbrt::mesh::displace::{
    displace, displace_vertices, split_edges, split_edges_capped, split_edges_with, vertex_normals,
    DisplaceError, TriMesh,
};
use pbrt::mesh::Mesh;

fn octahedron() -> TriMesh {
    let (positions, triangles) = common::geometry::octahedron();
    let uvs = positions.iter().map(|p| [p.x, p.y]).collect();
    TriMesh { positions, triangles, uvs, ..TriMesh::default() }
}

/// The unit square in z = 0 as two triangles, uv = (x, y).
fn square(size: f32) -> TriMesh {
    let positions = vec![
        Vec3::ZERO,
        Vec3::new(size, 0.0, 0.0),
        Vec3::new(size, size, 0.0),
        Vec3::new(0.0, size, 0.0),
    ];
    let uvs = positions.iter().map(|p| [p.x, p.y]).collect();
    TriMesh {
        positions,
        uvs,
        triangles: vec![[0, 1, 2], [0, 2, 3]],
        ..TriMesh::default()
    }
}

type EdgeCounts = HashMap<(u32, u32), usize>;

/// Undirected edge → number of triangles using it, and directed-edge counts.
fn edge_use(m: &TriMesh) -> (EdgeCounts, EdgeCounts) {
    let (mut und, mut dir) = (HashMap::new(), HashMap::new());
    for t in &m.triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *und.entry((a.min(b), a.max(b))).or_insert(0) += 1;
            *dir.entry((a, b)).or_insert(0) += 1;
        }
    }
    (und, dir)
}

fn max_edge(m: &TriMesh) -> f32 {
    m.triangles
        .iter()
        .flat_map(|t| (0..3).map(move |k| (t[k], t[(k + 1) % 3])))
        .map(|(a, b)| m.positions[a as usize].distance(m.positions[b as usize]))
        .fold(0.0, f32::max)
}

fn assert_closed_manifold(m: &TriMesh) {
    let (und, dir) = edge_use(m);
    assert!(
        und.values().all(|&c| c == 2),
        "an edge not shared by exactly two triangles"
    );
    assert!(dir.values().all(|&c| c == 1), "inconsistent winding");
    let used: std::collections::HashSet<u32> = m.triangles.iter().flatten().copied().collect();
    // Euler characteristic of a sphere.
    let chi = used.len() as i64 - und.len() as i64 + m.triangles.len() as i64;
    assert_eq!(chi, 2);
}

#[test]
fn all_edges_shorter_than_the_limit() {
    for max in [1.0f32, 0.3, 0.07] {
        let out = split_edges(&octahedron(), max).unwrap();
        assert!(
            max_edge(&out) < max,
            "max {max}: longest edge {}",
            max_edge(&out)
        );
        out.validate().unwrap();
    }
}

#[test]
fn closed_mesh_stays_watertight() {
    for max in [1.2f32, 0.5, 0.11] {
        let out = split_edges(&octahedron(), max).unwrap();
        assert!(out.triangles.len() > 8);
        assert_closed_manifold(&out);
        // Every vertex (old or new) lies on the octahedron |x|+|y|+|z| = 1.
        for p in &out.positions {
            assert!((p.abs().element_sum() - 1.0).abs() < 1e-6, "{p}");
        }
    }
}

#[test]
fn planar_area_is_preserved_and_uvs_stay_linear() {
    let out = split_edges(&square(2.0), 0.13).unwrap();
    assert!((out.area() - 4.0).abs() < 1e-5, "area {}", out.area());
    assert!(max_edge(&out) < 0.13);
    for (p, uv) in out.positions.iter().zip(&out.uvs) {
        assert_eq!(p.z, 0.0);
        // Midpoints of a linear field are exact in binary: u = x, v = y.
        assert_eq!([p.x, p.y], *uv);
    }
    // No triangle flipped: every one still faces +z.
    for t in &out.triangles {
        let p = t.map(|i| out.positions[i as usize]);
        assert!((p[1] - p[0]).cross(p[2] - p[0]).z > 0.0);
    }
    // Boundary edges (used once) lie on the square's border and add up to its perimeter.
    let (und, _) = edge_use(&out);
    let mut perimeter = 0.0;
    for (&(a, b), &c) in &und {
        assert!(c == 1 || c == 2);
        if c == 1 {
            let (pa, pb) = (out.positions[a as usize], out.positions[b as usize]);
            let on_border = |p: Vec3| p.x == 0.0 || p.y == 0.0 || p.x == 2.0 || p.y == 2.0;
            assert!(on_border(pa) && on_border(pb) && (pa.x == pb.x || pa.y == pb.y));
            perimeter += pa.distance(pb);
        }
    }
    assert!((perimeter - 8.0).abs() < 1e-5);
}

#[test]
fn hand_worked_split_of_a_right_triangle() {
    // Legs 1, hypotenuse √2: with a limit of 1.01 only the hypotenuse is split,
    // at (0.5, 0.5), giving two triangles with the original winding.
    let m = TriMesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        normals: vec![Vec3::Z, Vec3::Z, Vec3::new(0.0, 0.6, 0.8)],
        uvs: vec![[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]],
        triangles: vec![[0, 1, 2]],
        face_indices: vec![7],
    };
    let out = split_edges(&m, 1.01).unwrap();
    assert_eq!(out.positions.len(), 4);
    assert_eq!(out.positions[3], Vec3::new(0.5, 0.5, 0.0));
    assert_eq!(out.uvs[3], [0.5, 0.5]);
    let n = (Vec3::Z + Vec3::new(0.0, 0.6, 0.8)).normalize();
    assert!(out.normals[3].distance(n) < 1e-6);
    assert_eq!(out.triangles.len(), 2);
    assert_eq!(out.face_indices, vec![7, 7]);
    let mut tris: Vec<_> = out.triangles.iter().map(|t| canonical(*t)).collect();
    tris.sort();
    let mut want = vec![canonical([1, 3, 0]), canonical([3, 2, 0])];
    want.sort();
    assert_eq!(tris, want);
    // A limit of exactly 1 splits the legs too (an edge must be shorter than the limit).
    assert!(max_edge(&split_edges(&m, 1.0).unwrap()) < 1.0);
}

/// A triangle rotated so its smallest index comes first (same winding).
fn canonical(t: [u32; 3]) -> [u32; 3] {
    let k = (0..3).min_by_key(|&k| t[k]).unwrap();
    [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
}

#[test]
fn distance_function_scales_the_limit() {
    let a = split_edges_with(&octahedron(), 0.8, |p, q| 2.0 * p.distance(q)).unwrap();
    let b = split_edges(&octahedron(), 0.4).unwrap();
    assert_eq!(a, b);
}

#[test]
fn vertex_normals_of_the_octahedron_point_outward() {
    let o = octahedron();
    let n = vertex_normals(&o.positions, &o.triangles);
    for (p, n) in o.positions.iter().zip(&n) {
        // By symmetry each vertex normal is its position direction.
        assert!(n.distance(*p) < 1e-6, "{p} {n}");
    }
    // Unweighted mean of unit face normals (pbrt-v4): a vertex with one big and
    // one small face gets the bisector, not an area-biased direction.
    let positions = vec![
        Vec3::ZERO,
        Vec3::X * 10.0,
        Vec3::Y * 10.0,
        Vec3::new(0.0, 0.0, 0.1),
        Vec3::X * 0.1,
    ];
    let tris = vec![[0, 1, 2], [0, 3, 4]];
    let n = vertex_normals(&positions, &tris);
    let want = (Vec3::Z + Vec3::Y).normalize();
    assert!(n[0].distance(want) < 1e-6, "{}", n[0]);
}

#[test]
fn constant_displacement_moves_along_the_normal() {
    let mut m = split_edges(&octahedron(), 0.3).unwrap();
    m.normals = m.positions.iter().map(|p| p.normalize()).collect();
    let before = m.positions.clone();
    displace_vertices(&mut m, |_, _, _| 0.25);
    for ((p0, p1), n) in before.iter().zip(&m.positions).zip(&m.normals) {
        assert!((*p1 - *p0 - 0.25 * *n).length() < 1e-6);
    }
}

#[test]
fn full_pipeline_on_a_square() {
    // A plane displaced by a constant rises by that constant; by a ramp in u
    // it becomes the ramp z = 0.5 u; normals get recomputed accordingly.
    let out = displace(&square(1.0), 0.1, |a, b| a.distance(b), |_, _, _| 0.3).unwrap();
    assert!(out.positions.iter().all(|p| (p.z - 0.3).abs() < 1e-6));
    assert!(out.normals.iter().all(|n| n.distance(Vec3::Z) < 1e-6));
    let out = displace(
        &square(1.0),
        0.1,
        |a, b| a.distance(b),
        |_, _, uv| 0.5 * uv[0],
    )
    .unwrap();
    let want = Vec3::new(-0.5, 0.0, 1.0).normalize();
    for (p, n) in out.positions.iter().zip(&out.normals) {
        assert!((p.z - 0.5 * p.x).abs() < 1e-6);
        assert!(n.distance(want) < 1e-5, "{n}");
    }
    assert!((out.area() - 1.25f64.sqrt()).abs() < 1e-5);
}

#[test]
fn sphere_from_displaced_octahedron_closes_up() {
    // Push every vertex of the refined octahedron out to the unit sphere:
    // the mesh stays closed and every vertex ends on the sphere.
    let out = displace(
        &octahedron(),
        0.2,
        |a, b| a.distance(b),
        |p, _, _| 1.0 - p.length(),
    );
    // Computed normals are not radial at every vertex of the refined mesh,
    // so only watertightness is exact; radii are checked loosely.
    let out = out.unwrap();
    assert_closed_manifold(&out);
    for p in &out.positions {
        assert!((p.length() - 1.0).abs() < 0.2);
    }
}

#[test]
fn errors_instead_of_runaway_refinement() {
    let mut no_uv = octahedron();
    no_uv.uvs.clear();
    let id = |a: Vec3, b: Vec3| a.distance(b);
    assert_eq!(
        displace(&no_uv, 0.5, id, |_, _, _| 0.0),
        Err(DisplaceError::MissingUvs)
    );
    assert!(matches!(
        split_edges(&octahedron(), 0.0),
        Err(DisplaceError::BadEdgeLength(_))
    ));
    assert!(matches!(
        split_edges(&octahedron(), f32::NAN),
        Err(DisplaceError::BadEdgeLength(_))
    ));
    let mut nan = octahedron();
    nan.positions[2].x = f32::NAN;
    assert!(matches!(
        split_edges(&nan, 0.5),
        Err(DisplaceError::NonFinite(..))
    ));
    assert!(matches!(
        split_edges_capped(&octahedron(), 1e-3, id, 10_000),
        Err(DisplaceError::TooManyTriangles(..))
    ));
    let mut bad = octahedron();
    bad.triangles.push([0, 1, 99]);
    assert!(matches!(
        split_edges(&bad, 0.5),
        Err(DisplaceError::Invalid(_))
    ));
}

#[test]
fn edges_below_float_resolution_are_left_alone() {
    // At 1.6e7 neighbouring floats are 2 apart: edges cannot get shorter
    // than that, so a limit of 0.5 must stop there (conforming) instead of
    // splitting for ever.
    let mut m = square(16.0);
    for p in &mut m.positions {
        *p += Vec3::new(1.6e7, 0.0, 0.0);
    }
    let out = split_edges(&m, 0.5).unwrap();
    assert!(out.triangles.len() < 10_000, "{}", out.triangles.len());
    let (und, _) = edge_use(&out);
    assert!(und.values().all(|&c| c == 1 || c == 2));
    // Interior edges are shared twice, so the boundary alone is used once:
    // its total length is the square's perimeter.
    let perimeter: f32 = und
        .iter()
        .filter(|(_, &c)| c == 1)
        .map(|(&(a, b), _)| out.positions[a as usize].distance(out.positions[b as usize]))
        .sum();
    assert!((perimeter - 64.0).abs() < 1e-3, "{perimeter}");
}

#[test]
fn polygon_mesh_round_trip() {
    // A quad face fan-triangulates into two triangles; face indices repeat.
    let mesh = Mesh {
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
        face_sizes: vec![4],
        indices: vec![0, 1, 2, 3],
        face_indices: vec![5],
        ..Mesh::default()
    };
    let t = TriMesh::from_mesh(&mesh);
    assert_eq!(t.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    assert_eq!(t.face_indices, vec![5, 5]);
    let back = t.into_mesh("m".into());
    back.validate().unwrap();
    assert_eq!(back.triangle_count(), 2);
    assert!((back.area() - 1.0).abs() < 1e-9);
}
