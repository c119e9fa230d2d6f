//! The `loopsubdiv` shape: Loop subdivision of a triangle mesh, refined a
//! fixed number of levels, pushed to the limit surface, with limit-surface
//! normals; the result is an ordinary triangle mesh (pbrt-v4
//! `util/loopsubdiv.cpp`, book 3rd ed. §3.8 "Subdivision Surfaces"; Loop's
//! 1987 thesis; vertex weights after Warren).
//!
//! Scene parameters (pbrt-v4 `Shape::Create`, `loopsubdiv`):
//!
//! | name | type | default | meaning |
//! |---|---|---|---|
//! | `levels` | integer | 3 | subdivision levels (each splits every triangle in four); below 0 acts as 0 |
//! | `indices` | integer[] | required | three vertex indices per triangle (a trailing partial triangle is ignored, as pbrt-v4) |
//! | `P` | point3[] | required | control-mesh vertex positions |
//! | `scheme` | string | `loop` | read and ignored, as pbrt-v4 |
//!
//! Rules, as pbrt-v4 applies them at each level:
//! - even (old) interior vertex of valence n: `(1 - nβ) p + β Σ ring`, with
//!   β = 3/16 for n = 3 and 3/(8n) otherwise (1/16 for the regular n = 6);
//! - even boundary vertex: `3/4 p + 1/8 (a + b)`, a and b its two boundary
//!   neighbours;
//! - odd (edge) vertex: `3/8 (a + b) + 1/8 (c + d)` inside (c, d opposite
//!   the edge), the midpoint on a boundary edge.
//!
//! After the last level every vertex is moved to its limit position:
//! interior `(1 - nγ) p + γ Σ ring` with γ = 1/(n + 3/(8β)), the exact
//! limit mask for these weights; boundary `3/5 p + 1/5 (a + b)`, pbrt-v4's
//! value (the exact cubic B-spline limit mask would be 4/6, 1/6, 1/6, so
//! boundary vertices end slightly off the limit curve, as in pbrt-v4).
//! Normals are pbrt-v4's `S × T` from the one-ring tangent masks, left
//! unnormalised as pbrt-v4 hands them to its triangle mesh. With pbrt-v4's
//! ring order they point against the winding: for triangles counter-clockwise
//! seen from +z, the normals point to −z. (pbrt-v4's triangles then follow
//! the shading normals, so that side becomes the surface's outside.)
//!
//! Output vertex order is pbrt-v4's: at each level the even vertices keep
//! their indices and the edge vertices follow in the order faces and their
//! edges are met; each triangle becomes its three corner triangles and then
//! the middle one. Differences from pbrt-v4, all on input pbrt-v4 crashes
//! on: non-manifold or inconsistently oriented meshes, repeated vertices in
//! a triangle and out-of-range indices are errors; vertices no triangle uses
//! are dropped; a result above [`MAX_TRIANGLES`] is an error.

use std::collections::HashMap;
use std::f32::consts::PI;

use glam::Vec3;

use crate::mesh::displace::TriMesh;
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{Result as SceneResult, SceneError};
use crate::util::error::FileLoc;

/// The most triangles a subdivision may produce (2^27).
pub const MAX_TRIANGLES: usize = 1 << 27;

const NONE: u32 = u32::MAX;

/// Vertex positions and triangles of a control mesh.
pub type ControlMesh = (Vec<Vec3>, Vec<[u32; 3]>);

/// What makes a control mesh unusable.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LoopError {
    #[error("vertex index {index} out of range: {count} vertices")]
    IndexOutOfRange { index: i64, count: usize },
    #[error("triangle {0} uses the same vertex twice")]
    DegenerateTriangle(usize),
    #[error("edge ({0}, {1}) is shared by more than two triangles")]
    NonManifoldEdge(u32, u32),
    #[error("edge ({0}, {1}) is used twice in the same direction: triangles are not consistently oriented")]
    InconsistentOrientation(u32, u32),
    #[error("vertex {0} joins separate fans of triangles (non-manifold vertex)")]
    NonManifoldVertex(u32),
    #[error("{levels} levels of subdivision of {triangles} triangles make more than {MAX_TRIANGLES} triangles")]
    TooManyTriangles { levels: i32, triangles: usize },
}

/// `next(i)` and `prev(i)` around a triangle.
fn next(i: usize) -> usize {
    (i + 1) % 3
}
fn prev(i: usize) -> usize {
    (i + 2) % 3
}

/// Loop's even-vertex weight β for valence `n` (Warren's simplification;
/// 3/16 for n = 3, as pbrt-v4's `beta`).
fn beta(n: usize) -> f32 {
    if n == 3 {
        3.0 / 16.0
    } else {
        3.0 / (8.0 * n as f32)
    }
}

/// The limit-mask weight γ for valence `n` (pbrt-v4's `loopGamma`).
fn loop_gamma(n: usize) -> f32 {
    1.0 / (n as f32 + 3.0 / (8.0 * beta(n)))
}

/// Face adjacency of a manifold, consistently oriented triangle mesh.
struct Topology {
    /// `adj[f][k]`: the triangle across edge k of `f` (from corner k to
    /// corner k+1), `NONE` on a boundary.
    adj: Vec<[u32; 3]>,
    /// One triangle around each vertex.
    start: Vec<u32>,
    boundary: Vec<bool>,
}

impl Topology {
    /// Builds the adjacency; every vertex must be used by some triangle.
    fn build(tris: &[[u32; 3]], nv: usize) -> Result<Topology, LoopError> {
        let mut adj = vec![[NONE; 3]; tris.len()];
        let mut start = vec![NONE; nv];
        let mut incident = vec![0u32; nv];
        // Undirected edge → (face, corner) of its first use, and whether paired.
        let mut edges: HashMap<(u32, u32), (u32, u8, bool)> =
            HashMap::with_capacity(tris.len() * 2);
        for (f, t) in tris.iter().enumerate() {
            for k in 0..3 {
                start[t[k] as usize] = f as u32;
                incident[t[k] as usize] += 1;
                let (a, b) = (t[k], t[next(k)]);
                match edges.entry((a.min(b), a.max(b))) {
                    std::collections::hash_map::Entry::Vacant(e) => {
                        e.insert((f as u32, k as u8, false));
                    }
                    std::collections::hash_map::Entry::Occupied(mut e) => {
                        let (g, j, paired) = *e.get();
                        if paired {
                            return Err(LoopError::NonManifoldEdge(a, b));
                        }
                        if tris[g as usize][j as usize] == a {
                            return Err(LoopError::InconsistentOrientation(a, b));
                        }
                        adj[g as usize][j as usize] = f as u32;
                        adj[f][k] = g;
                        e.get_mut().2 = true;
                    }
                }
            }
        }
        let mut topo = Topology {
            adj,
            start,
            boundary: vec![false; nv],
        };
        for v in 0..nv as u32 {
            let (fan, boundary) = topo.fan_size(tris, v, incident[v as usize]);
            if fan != incident[v as usize] {
                return Err(LoopError::NonManifoldVertex(v));
            }
            topo.boundary[v as usize] = boundary;
        }
        Ok(topo)
    }

    /// Triangles reachable around `v` from its start triangle, and whether
    /// the fan is open (a boundary vertex). At most `limit` steps each way.
    fn fan_size(&self, tris: &[[u32; 3]], v: u32, limit: u32) -> (u32, bool) {
        let s = self.start[v as usize];
        let (mut f, mut n) = (s, 1);
        while n <= limit {
            f = self.next_face(tris, f, v);
            if f == NONE || f == s {
                break;
            }
            n += 1;
        }
        if f == s {
            return (n, false);
        }
        let mut f = s;
        while n <= limit {
            f = self.prev_face(tris, f, v);
            if f == NONE {
                break;
            }
            n += 1;
        }
        (n, true)
    }

    fn next_face(&self, tris: &[[u32; 3]], f: u32, v: u32) -> u32 {
        self.adj[f as usize][vnum(&tris[f as usize], v)]
    }

    fn prev_face(&self, tris: &[[u32; 3]], f: u32, v: u32) -> u32 {
        self.adj[f as usize][prev(vnum(&tris[f as usize], v))]
    }

    /// The one-ring of `v` in pbrt-v4's order, into `ring`: inside, the
    /// next vertex of each triangle stepping across next edges; on a
    /// boundary, from the far end of the fan back along previous edges, so
    /// that the two boundary neighbours come first and last.
    fn ring(&self, tris: &[[u32; 3]], v: u32, ring: &mut Vec<u32>) {
        ring.clear();
        let corner = |f: u32, d: usize| tris[f as usize][(vnum(&tris[f as usize], v) + d) % 3];
        let s = self.start[v as usize];
        if !self.boundary[v as usize] {
            let mut f = s;
            loop {
                ring.push(corner(f, 1));
                f = self.next_face(tris, f, v);
                if f == s {
                    break;
                }
            }
        } else {
            let mut f = s;
            loop {
                let g = self.next_face(tris, f, v);
                if g == NONE {
                    break;
                }
                f = g;
            }
            ring.push(corner(f, 1));
            while f != NONE {
                ring.push(corner(f, 2));
                f = self.prev_face(tris, f, v);
            }
        }
    }
}

/// Corner of `v` in triangle `t` (the caller knows `v` is in it).
fn vnum(t: &[u32; 3], v: u32) -> usize {
    t.iter().position(|&w| w == v).unwrap_or(0)
}

/// `(1 - n w) p + w Σ ring` (pbrt-v4's `weightOneRing`).
fn weight_one_ring(p: &[Vec3], v: u32, ring: &[u32], w: f32) -> Vec3 {
    let n = ring.len() as f32;
    ring.iter().fold((1.0 - n * w) * p[v as usize], |acc, &r| {
        acc + w * p[r as usize]
    })
}

/// `(1 - 2w) p + w (a + b)`, a and b the boundary neighbours
/// (pbrt-v4's `weightBoundary`).
fn weight_boundary(p: &[Vec3], v: u32, ring: &[u32], w: f32) -> Vec3 {
    let (a, b) = (ring[0], ring[ring.len() - 1]);
    (1.0 - 2.0 * w) * p[v as usize] + w * p[a as usize] + w * p[b as usize]
}

/// One level of Loop subdivision.
fn refine(p: &[Vec3], tris: &[[u32; 3]], topo: &Topology) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut ring = Vec::new();
    let mut out: Vec<Vec3> = (0..p.len() as u32)
        .map(|v| {
            topo.ring(tris, v, &mut ring);
            if topo.boundary[v as usize] {
                weight_boundary(p, v, &ring, 1.0 / 8.0)
            } else {
                weight_one_ring(p, v, &ring, beta(ring.len()))
            }
        })
        .collect();
    let mut edge_vertex: HashMap<(u32, u32), u32> = HashMap::with_capacity(tris.len() * 2);
    let mut new_tris = Vec::with_capacity(tris.len() * 4);
    for (f, t) in tris.iter().enumerate() {
        let mut m = [0u32; 3];
        for k in 0..3 {
            let (a, b) = (t[k], t[next(k)]);
            m[k] = *edge_vertex.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let (pa, pb) = (p[a as usize], p[b as usize]);
                let across = topo.adj[f][k];
                out.push(if across == NONE {
                    0.5 * pa + 0.5 * pb
                } else {
                    let c = t[prev(k)];
                    let d = other_vertex(&tris[across as usize], a, b);
                    3.0 / 8.0 * pa
                        + 3.0 / 8.0 * pb
                        + 1.0 / 8.0 * p[c as usize]
                        + 1.0 / 8.0 * p[d as usize]
                });
                (out.len() - 1) as u32
            });
        }
        // Corner triangles k = 0, 1, 2 keep corner k in place k; then the middle one.
        new_tris.push([t[0], m[0], m[2]]);
        new_tris.push([m[0], t[1], m[1]]);
        new_tris.push([m[2], m[1], t[2]]);
        new_tris.push([m[0], m[1], m[2]]);
    }
    (out, new_tris)
}

/// The vertex of `t` that is neither `a` nor `b`.
fn other_vertex(t: &[u32; 3], a: u32, b: u32) -> u32 {
    t.iter()
        .copied()
        .find(|&w| w != a && w != b)
        .unwrap_or(t[0])
}

/// pbrt-v4's limit-surface tangents S and T at `v` from its ring (of limit
/// positions), crossed.
fn limit_normal(p: &[Vec3], v: u32, ring: &[u32], boundary: bool) -> Vec3 {
    let r = |k: usize| p[ring[k] as usize];
    let pv = p[v as usize];
    let n = ring.len();
    let (s, t) = if !boundary {
        (0..n).fold((Vec3::ZERO, Vec3::ZERO), |(s, t), j| {
            let a = 2.0 * PI * j as f32 / n as f32;
            (s + a.cos() * r(j), t + a.sin() * r(j))
        })
    } else {
        let s = r(n - 1) - r(0);
        let t = match n {
            2 => r(0) + r(1) - 2.0 * pv,
            3 => r(1) - pv,
            4 => -r(0) + 2.0 * r(1) + 2.0 * r(2) - r(3) - 2.0 * pv,
            _ => {
                let theta = PI / (n - 1) as f32;
                let ends = theta.sin() * (r(0) + r(n - 1));
                let t = (1..n - 1).fold(ends, |t, k| {
                    t + (2.0 * theta.cos() - 2.0) * (k as f32 * theta).sin() * r(k)
                });
                -t
            }
        };
        (s, t)
    };
    s.cross(t)
}

/// The control mesh after `levels` Loop steps (positions and triangles,
/// before the limit projection), with its adjacency. Vertices no triangle
/// uses are dropped first; `levels` below 0 acts as 0.
fn refine_levels(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    levels: i32,
) -> Result<(ControlMesh, Topology), LoopError> {
    let (mut p, mut tris) = compact(positions, triangles)?;
    let levels_u = levels.max(0) as u32;
    let final_count = 4usize
        .checked_pow(levels_u)
        .and_then(|k| k.checked_mul(tris.len()))
        .filter(|&n| n <= MAX_TRIANGLES);
    if final_count.is_none() {
        return Err(LoopError::TooManyTriangles {
            levels,
            triangles: tris.len(),
        });
    }
    let mut topo = Topology::build(&tris, p.len())?;
    for _ in 0..levels_u {
        (p, tris) = refine(&p, &tris, &topo);
        topo = Topology::build(&tris, p.len())?;
    }
    Ok(((p, tris), topo))
}

/// The control mesh after `levels` Loop steps, not pushed to the limit
/// surface: positions and triangles in pbrt-v4's order (see the module
/// doc). [`loop_subdivide`] is this plus the limit projection and normals.
pub fn loop_refine(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    levels: i32,
) -> Result<ControlMesh, LoopError> {
    refine_levels(positions, triangles, levels).map(|(mesh, _)| mesh)
}

/// Loop-subdivides a control mesh `levels` times and returns the limit
/// mesh: positions, pbrt-v4's unnormalised limit normals, triangles (no
/// uvs). Vertices no triangle uses are dropped first.
pub fn loop_subdivide(
    positions: &[Vec3],
    triangles: &[[u32; 3]],
    levels: i32,
) -> Result<TriMesh, LoopError> {
    let ((p, tris), topo) = refine_levels(positions, triangles, levels)?;
    let mut ring = Vec::new();
    let limit: Vec<Vec3> = (0..p.len() as u32)
        .map(|v| {
            topo.ring(&tris, v, &mut ring);
            if topo.boundary[v as usize] {
                weight_boundary(&p, v, &ring, 1.0 / 5.0)
            } else {
                weight_one_ring(&p, v, &ring, loop_gamma(ring.len()))
            }
        })
        .collect();
    let normals = (0..p.len() as u32)
        .map(|v| {
            topo.ring(&tris, v, &mut ring);
            limit_normal(&limit, v, &ring, topo.boundary[v as usize])
        })
        .collect();
    Ok(TriMesh {
        positions: limit,
        normals,
        triangles: tris,
        ..TriMesh::default()
    })
}

/// Checks the triangles and drops unused vertices, renumbering in order.
fn compact(positions: &[Vec3], triangles: &[[u32; 3]]) -> Result<ControlMesh, LoopError> {
    let mut remap = vec![NONE; positions.len()];
    for (f, t) in triangles.iter().enumerate() {
        if let Some(&i) = t.iter().find(|&&i| i as usize >= positions.len()) {
            return Err(LoopError::IndexOutOfRange {
                index: i as i64,
                count: positions.len(),
            });
        }
        if t[0] == t[1] || t[1] == t[2] || t[2] == t[0] {
            return Err(LoopError::DegenerateTriangle(f));
        }
        for &i in t {
            remap[i as usize] = 0;
        }
    }
    let mut p = Vec::with_capacity(positions.len());
    for (i, r) in remap.iter_mut().enumerate() {
        if *r == 0 {
            *r = p.len() as u32;
            p.push(positions[i]);
        }
    }
    let tris = triangles
        .iter()
        .map(|t| t.map(|i| remap[i as usize]))
        .collect();
    Ok((p, tris))
}

/// Creates the `loopsubdiv` shape's mesh (object space) from its
/// parameters, with pbrt-v4's errors for missing `indices` or `P`; a bad
/// control mesh is an error at `loc`.
pub fn create(params: &ParameterDictionary, loc: &FileLoc) -> SceneResult<TriMesh> {
    let levels = params.get_one_int("levels", 3)?;
    let indices = params.get_int_array("indices")?;
    if indices.is_empty() {
        return Err(SceneError::at(
            loc,
            "Vertex indices \"indices\" not provided for LoopSubdiv shape.",
        ));
    }
    let points = params.get_point3_array("P")?;
    if points.is_empty() {
        return Err(SceneError::at(
            loc,
            "Vertex positions \"P\" not provided for LoopSubdiv shape.",
        ));
    }
    // Read so that it is not reported unused; pbrt-v4 ignores it too.
    params.get_one_string("scheme", "loop")?;
    let positions: Vec<Vec3> = points.iter().map(|&p| Vec3::from(p)).collect();
    let mut triangles = Vec::with_capacity(indices.len() / 3);
    for c in indices.chunks_exact(3) {
        let mut t = [0u32; 3];
        for (k, &i) in c.iter().enumerate() {
            if i < 0 || i as usize >= positions.len() {
                let e = LoopError::IndexOutOfRange {
                    index: i as i64,
                    count: positions.len(),
                };
                return Err(SceneError::at(loc, format!("loopsubdiv: {e}")));
            }
            t[k] = i as u32;
        }
        triangles.push(t);
    }
    loop_subdivide(&positions, &triangles, levels)
        .map_err(|e| SceneError::at(loc, format!("loopsubdiv: {e}")))
}
