//! Triangle primitive sources and generated geometry for the accelerator
//! tests, `examples/ray_query.rs` and `examples/ray_bench.rs`.
//!
//! The triangle test is Möller and Trumbore's ("Fast, minimum storage
//! ray/triangle intersection", 1997) in `f32`: simple and fast, but not
//! watertight, and not the renderer's triangle (that is pbrt-v4's
//! watertight test in `shapes/triangle.rs`). [`TriangleMesh`] reads its
//! vertices through the index buffer as a renderer mesh does;
//! [`TriangleSoup`] stores each triangle's first vertex and two edges in
//! leaf order, the layout the benchmark uses for the fastest traversal.
//! Both compute the same numbers.

use glam::Vec3;

use super::PrimitiveSource;
use crate::geometry::{Bounds3f, Ray};
use crate::util::rng::Rng;

/// Barycentrics `(b1, b2)` of a hit on a triangle.
pub type TriangleHit = [f32; 2];

/// Möller–Trumbore with precomputed edges: the hit in `(0, t_max)`.
#[inline(always)]
pub fn intersect_triangle(p0: Vec3, e1: Vec3, e2: Vec3, ray: &Ray, t_max: f32) -> Option<(f32, TriangleHit)> {
    let pv = ray.d.cross(e2);
    let det = e1.dot(pv);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    let tv = ray.o - p0;
    let u = tv.dot(pv) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let qv = tv.cross(e1);
    let v = ray.d.dot(qv) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(qv) * inv;
    if t > 0.0 && t < t_max {
        Some((t, [u, v]))
    } else {
        None
    }
}

/// An indexed triangle mesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleMesh {
    pub positions: Vec<Vec3>,
    pub indices: Vec<[u32; 3]>,
}

impl TriangleMesh {
    #[inline(always)]
    pub fn vertices(&self, i: usize) -> [Vec3; 3] {
        let [a, b, c] = self.indices[i];
        [self.positions[a as usize], self.positions[b as usize], self.positions[c as usize]]
    }

    /// The triangles as a soup, in the order `order` gives (all of them in
    /// index order when `order` is empty).
    pub fn to_soup(&self, order: &[u32]) -> TriangleSoup {
        let tri = |i: usize| {
            let [a, b, c] = self.vertices(i);
            [a, b - a, c - a]
        };
        let tris = if order.is_empty() {
            (0..self.indices.len()).map(tri).collect()
        } else {
            order.iter().map(|&i| tri(i as usize)).collect()
        };
        TriangleSoup { tris }
    }
}

impl PrimitiveSource for TriangleMesh {
    type Hit = TriangleHit;

    fn len(&self) -> usize {
        self.indices.len()
    }

    fn bounds(&self, i: usize) -> Bounds3f {
        Bounds3f::from_points(self.vertices(i))
    }

    #[inline(always)]
    fn intersect(&self, i: usize, ray: &Ray, t_max: f32) -> Option<(f32, TriangleHit)> {
        let [a, b, c] = self.vertices(i);
        intersect_triangle(a, b - a, c - a, ray, t_max)
    }

    #[inline(always)]
    fn intersect_p(&self, i: usize, ray: &Ray, t_max: f32) -> bool {
        self.intersect(i, ray, t_max).is_some()
    }
}

/// Triangles as `[p0, p1 - p0, p2 - p0]`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleSoup {
    pub tris: Vec<[Vec3; 3]>,
}

impl PrimitiveSource for TriangleSoup {
    type Hit = TriangleHit;

    fn len(&self) -> usize {
        self.tris.len()
    }

    fn bounds(&self, i: usize) -> Bounds3f {
        let [a, e1, e2] = self.tris[i];
        Bounds3f::from_points([a, a + e1, a + e2])
    }

    #[inline(always)]
    fn intersect(&self, i: usize, ray: &Ray, t_max: f32) -> Option<(f32, TriangleHit)> {
        let [a, e1, e2] = self.tris[i];
        intersect_triangle(a, e1, e2, ray, t_max)
    }

    #[inline(always)]
    fn intersect_p(&self, i: usize, ray: &Ray, t_max: f32) -> bool {
        self.intersect(i, ray, t_max).is_some()
    }
}

/// A bumpy torus (major radius 1, minor 0.3, `bumps` ripples of relative
/// height 0.1 around the tube) tessellated into `nu × nv` quads, two
/// triangles each: a closed, smooth-ish mesh of `2 nu nv` triangles.
pub fn torus_mesh(nu: u32, nv: u32, bumps: f32) -> TriangleMesh {
    use std::f32::consts::TAU;
    let (nu, nv) = (nu.max(3), nv.max(3));
    let mut positions = Vec::with_capacity((nu * nv) as usize);
    for i in 0..nu {
        let u = TAU * i as f32 / nu as f32;
        for j in 0..nv {
            let v = TAU * j as f32 / nv as f32;
            let r = 0.3 * (1.0 + 0.1 * (bumps * u).sin() * (bumps * v).cos());
            let ring = 1.0 + r * v.cos();
            positions.push(Vec3::new(ring * u.cos(), ring * u.sin(), r * v.sin()));
        }
    }
    let id = |i: u32, j: u32| (i % nu) * nv + (j % nv);
    let mut indices = Vec::with_capacity(2 * (nu * nv) as usize);
    for i in 0..nu {
        for j in 0..nv {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            indices.push([a, b, c]);
            indices.push([a, c, d]);
        }
    }
    TriangleMesh { positions, indices }
}

/// `n` random triangles: centres uniform in the cube `[-1, 1]^3`, vertices
/// within `size` of the centre.
pub fn random_soup(n: usize, size: f32, seed: u64) -> TriangleMesh {
    let mut rng = Rng::with_sequence(seed);
    let mut positions = Vec::with_capacity(3 * n);
    for _ in 0..n {
        let c = random_in_cube(&mut rng, 1.0);
        for _ in 0..3 {
            positions.push(c + random_in_cube(&mut rng, size));
        }
    }
    let indices = (0..n as u32).map(|i| [3 * i, 3 * i + 1, 3 * i + 2]).collect();
    TriangleMesh { positions, indices }
}

/// A point uniform in `[-h, h]^3`.
pub fn random_in_cube(rng: &mut Rng, h: f32) -> Vec3 {
    Vec3::new(rng.uniform_f32(), rng.uniform_f32(), rng.uniform_f32()) * (2.0 * h) - Vec3::splat(h)
}

/// A direction uniform on the unit sphere.
pub fn random_direction(rng: &mut Rng) -> Vec3 {
    let z = 1.0 - 2.0 * rng.uniform_f32();
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = std::f32::consts::TAU * rng.uniform_f32();
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// `n` rays with origins uniform in `bounds` grown by `margin` of its
/// diagonal on every side, and uniform directions.
pub fn random_rays(bounds: &Bounds3f, margin: f32, n: usize, seed: u64) -> Vec<Ray> {
    let mut rng = Rng::with_sequence(seed);
    let grow = bounds.diagonal() * margin;
    let b = Bounds3f { min: bounds.min - grow, max: bounds.max + grow };
    (0..n)
        .map(|_| {
            let t = Vec3::new(rng.uniform_f32(), rng.uniform_f32(), rng.uniform_f32());
            Ray::new(b.lerp(t), random_direction(&mut rng))
        })
        .collect()
}

/// A pinhole camera's rays: a `w × h` grid through an image plane at unit
/// distance with the given vertical field of view, from `eye` towards
/// `look`, scanline order.
pub fn camera_rays(eye: Vec3, look: Vec3, fov_degrees: f32, w: usize, h: usize) -> Vec<Ray> {
    let fwd = (look - eye).normalize();
    let up0 = if fwd.z.abs() < 0.9 { Vec3::Z } else { Vec3::X };
    let right = fwd.cross(up0).normalize();
    let up = right.cross(fwd);
    let half = (0.5 * fov_degrees.to_radians()).tan();
    let aspect = w as f32 / h as f32;
    let mut rays = Vec::with_capacity(w * h);
    for y in 0..h {
        for x in 0..w {
            let sx = (2.0 * (x as f32 + 0.5) / w as f32 - 1.0) * half * aspect;
            let sy = (1.0 - 2.0 * (y as f32 + 0.5) / h as f32) * half;
            rays.push(Ray::new(eye, (fwd + sx * right + sy * up).normalize()));
        }
    }
    rays
}
