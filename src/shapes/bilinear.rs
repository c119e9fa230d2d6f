//! Bilinear patch meshes (book §6.6; pbrt-v4 `BilinearPatch`,
//! `BilinearPatchMesh`).
//!
//! `bilinearmesh` parameters:
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `indices` | integer[] | 0 1 2 3 when there are exactly 4 `P` | 4 per patch, in the order p00 p10 p01 p11; a count not a multiple of 4 is truncated with an Error |
//! | `P` | point3[] | required | vertex positions |
//! | `N` | normal[] | none | per-vertex shading normals (discarded with an Error if the count is not that of `P`) |
//! | `uv` | point2[] | none | per-vertex texture coordinates (same rule) |
//! | `faceIndices` | integer[] | none | one per patch (discarded with an Error otherwise) |
//! | `emissionfilename` | string | none | an image whose luminance (flipped in y) importance-samples points on each patch; ignored with an Error when `uv` is given |
//!
//! An index outside `P` discards the mesh (and the shape is fatal).
//!
//! The ray test is Reshetov's (2019) as pbrt-v4 writes it. Rectangles seen
//! from a point are sampled by solid angle (Ureña et al. 2013), warped by
//! the cosine there when the point has a shading normal; other patches are
//! sampled by area with a bilinear approximation of the area density.
//! Areas of non-rectangular patches are integrated by adaptive 5×5-point
//! Gauss–Legendre quadrature (pbrt-v4 sums a 3×3 grid of quads, a coarser
//! approximation; the area only sets a light's power).

use std::path::PathBuf;
use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::triangle::{error, mesh_faces, mesh_vertices, vertex_array, MeshKind, MeshVertices};
use super::{
    area_sample_to_solid_angle, Shape, ShapeIntersection, ShapeSample, ShapeSampleContext,
};
use crate::geometry::interaction::{Interaction, SurfaceInteraction};
use crate::geometry::vecmath::{
    clamp, cross, difference_of_products, face_forward, gamma, invert_bilinear, lerp2, lerp3,
    max_abs_component, mul_rows, quadratic, rotate_from_to, spherical_quad_area,
};
use crate::geometry::{Bounds3f, DirectionCone, Point3fi, Ray};
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result, SceneError};
use crate::util::error::Reporter;
use crate::util::sampling::{
    bilinear_pdf, invert_spherical_rectangle_sample, sample_bilinear, sample_spherical_rectangle,
    PiecewiseConstant2D,
};
use crate::util::transform::Transform;

use super::quadric::weingarten;

/// Below this solid angle (sr) a rectangle is sampled by area.
const MIN_SPHERICAL_SAMPLE_AREA: f32 = 1e-4;

/// A bilinear patch mesh in rendering space (pbrt-v4
/// `BilinearPatchMesh`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BilinearPatchMesh {
    /// Four vertex indices per patch (p00, p10, p01, p11), all in range.
    pub indices: Vec<u32>,
    pub p: Vec<Vec3>,
    /// Shading normals (negated for reverse orientation).
    pub n: Vec<Vec3>,
    pub uv: Vec<Vec2>,
    pub face_indices: Vec<i32>,
    pub reverse_orientation: bool,
    pub transform_swaps_handedness: bool,
    /// Importance distribution over (u, v) from `emissionfilename`.
    pub image_distribution: Option<PiecewiseConstant2D>,
}

impl BilinearPatchMesh {
    /// A mesh from object-space data (positions and normals are taken to
    /// rendering space). Indices must be in range; optional arrays empty or
    /// one per vertex.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        render_from_object: &Transform,
        reverse_orientation: bool,
        indices: Vec<u32>,
        mut p: Vec<Vec3>,
        mut n: Vec<Vec3>,
        uv: Vec<Vec2>,
        face_indices: Vec<i32>,
        image_distribution: Option<PiecewiseConstant2D>,
    ) -> BilinearPatchMesh {
        for pt in &mut p {
            *pt = render_from_object.apply_point(*pt);
        }
        for nn in &mut n {
            *nn = render_from_object.apply_normal(*nn);
            if reverse_orientation {
                *nn = -*nn;
            }
        }
        BilinearPatchMesh {
            indices,
            p,
            n,
            uv,
            face_indices,
            reverse_orientation,
            transform_swaps_handedness: render_from_object.swaps_handedness(),
            image_distribution,
        }
    }

    pub fn n_patches(&self) -> usize {
        self.indices.len() / 4
    }

    fn flip(&self) -> bool {
        self.reverse_orientation ^ self.transform_swaps_handedness
    }
}

/// One shape per patch.
pub fn patches(mesh: &Arc<BilinearPatchMesh>) -> Vec<Shape> {
    (0..mesh.n_patches() as u32)
        .map(|i| Shape::BilinearPatch(BilinearPatch::new(mesh, i)))
        .collect()
}

/// The `(u, v)` and parameter of a ray–patch hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BilinearIntersection {
    pub uv: Vec2,
    pub t: f32,
}

/// Determinant of the 3×3 matrix with columns `a`, `b`, `c`, by minors in
/// [`difference_of_products`] (pbrt-v4 `Determinant`).
fn det3(a: Vec3, b: Vec3, c: Vec3) -> f32 {
    // Rows are (a.x, b.x, c.x), (a.y, b.y, c.y), (a.z, b.z, c.z).
    let minor12 = difference_of_products(b.y, c.z, c.y, b.z);
    let minor02 = difference_of_products(a.y, c.z, c.y, a.z);
    let minor01 = difference_of_products(a.y, b.z, b.y, a.z);
    c.x.mul_add(minor01, difference_of_products(a.x, minor12, b.x, minor02))
}

/// Reshetov's ray–bilinear-patch test as pbrt-v4 writes it
/// (`IntersectBilinearPatch`): a quadratic in u for the iso-lines the ray
/// meets, then v and t from each root.
pub fn intersect_bilinear_patch(
    ray: &Ray,
    t_max: f32,
    p00: Vec3,
    p10: Vec3,
    p01: Vec3,
    p11: Vec3,
) -> Option<BilinearIntersection> {
    let a = cross(p10 - p00, p01 - p11).dot(ray.d);
    let c = cross(p00 - ray.o, ray.d).dot(p01 - p00);
    let b = cross(p10 - ray.o, ray.d).dot(p11 - p10) - (a + c);
    let (u1, u2) = quadratic(a, b, c)?;
    // t must exceed this for the hit to be certain.
    let eps = gamma(30)
        * (max_abs_component(ray.o)
            + max_abs_component(ray.d)
            + max_abs_component(p00)
            + max_abs_component(p10)
            + max_abs_component(p01)
            + max_abs_component(p11));
    let solve = |u: f32| {
        let uo = lerp3(u, p00, p10);
        let ud = lerp3(u, p01, p11) - uo;
        let deltao = uo - ray.o;
        let perp = cross(ray.d, ud);
        let p2 = perp.length_squared();
        let v = det3(deltao, ray.d, perp);
        let t = det3(deltao, ud, perp);
        (v, t, p2)
    };
    let mut best: Option<(f32, f32, f32)> = None;
    if (0.0..=1.0).contains(&u1) {
        let (v1, t1, p2) = solve(u1);
        if t1 > p2 * eps && 0.0 <= v1 && v1 <= p2 {
            best = Some((u1, v1 / p2, t1 / p2));
        }
    }
    if (0.0..=1.0).contains(&u2) && u2 != u1 {
        let (v2, t2, p2) = solve(u2);
        let t2 = t2 / p2;
        let t_best = best.map(|b| b.2).unwrap_or(t_max);
        if 0.0 <= v2 && v2 <= p2 && t_best > t2 && t2 > eps {
            best = Some((u2, v2 / p2, t2));
        }
    }
    let (u, v, t) = best?;
    if t >= t_max {
        return None;
    }
    Some(BilinearIntersection {
        uv: Vec2::new(u, v),
        t,
    })
}

/// One patch of a shared mesh, with its area.
#[derive(Clone, Debug)]
pub struct BilinearPatch {
    pub mesh: Arc<BilinearPatchMesh>,
    pub index: u32,
    area: f32,
}

/// ∫ of `f` over the square `[u0, u0 + size] × [v0, v0 + size]` by 5×5
/// Gauss–Legendre points, refined into quadrants (to depth 4) where that
/// changes the result by more than 1e-6 relative: the area element is
/// smooth unless the patch folds over, where it has a kink.
fn adaptive_area(f: &dyn Fn(f32, f32) -> f64, u0: f32, v0: f32, size: f32, depth: u32) -> f64 {
    let whole = gauss_square(f, u0, v0, size);
    if depth >= 4 {
        return whole;
    }
    let h = size / 2.0;
    let quads = [(u0, v0), (u0 + h, v0), (u0, v0 + h), (u0 + h, v0 + h)];
    let parts: f64 = quads.iter().map(|&(u, v)| gauss_square(f, u, v, h)).sum();
    if (parts - whole).abs() <= 1e-6 * parts.abs() {
        return parts;
    }
    quads
        .iter()
        .map(|&(u, v)| adaptive_area(f, u, v, h, depth + 1))
        .sum()
}

fn gauss_square(f: &dyn Fn(f32, f32) -> f64, u0: f32, v0: f32, size: f32) -> f64 {
    let mut a = 0.0;
    for &(u, wu) in &GL5 {
        for &(v, wv) in &GL5 {
            a += (wu * wv) as f64 * f(u0 + size * u, v0 + size * v);
        }
    }
    a * (size * size) as f64
}

/// Gauss–Legendre nodes on [0, 1] and weights (5 points).
const GL5: [(f32, f32); 5] = [
    (0.046_910_077, 0.118_463_44),
    (0.230_765_35, 0.239_314_34),
    (0.5, 0.284_444_45),
    (0.769_234_65, 0.239_314_34),
    (0.953_089_9, 0.118_463_44),
];

impl BilinearPatch {
    pub fn new(mesh: &Arc<BilinearPatchMesh>, index: u32) -> BilinearPatch {
        let mut bp = BilinearPatch {
            mesh: mesh.clone(),
            index,
            area: 0.0,
        };
        let [p00, p10, p01, p11] = bp.vertices();
        bp.area = if bp.is_rectangle() {
            p00.distance(p01) * p00.distance(p10)
        } else {
            let element = |u: f32, v: f32| {
                let (dpdu, dpdv) = partials(p00, p10, p01, p11, Vec2::new(u, v));
                dpdu.cross(dpdv).length() as f64
            };
            adaptive_area(&element, 0.0, 0.0, 1.0, 0) as f32
        };
        bp
    }

    #[inline]
    fn v(&self) -> [usize; 4] {
        let i = 4 * self.index as usize;
        let ix = &self.mesh.indices;
        [
            ix[i] as usize,
            ix[i + 1] as usize,
            ix[i + 2] as usize,
            ix[i + 3] as usize,
        ]
    }

    /// `[p00, p10, p01, p11]` in rendering space.
    #[inline]
    pub fn vertices(&self) -> [Vec3; 4] {
        let v = self.v();
        let p = &self.mesh.p;
        [p[v[0]], p[v[1]], p[v[2]], p[v[3]]]
    }

    fn per_vertex<T: Copy>(&self, a: &[T]) -> [T; 4] {
        let v = self.v();
        [a[v[0]], a[v[1]], a[v[2]], a[v[3]]]
    }

    /// Planar with equal distances from the centre to all four corners,
    /// within pbrt-v4's tolerances.
    pub fn is_rectangle(&self) -> bool {
        let [p00, p10, p01, p11] = self.vertices();
        if p00 == p01 || p01 == p11 || p11 == p10 || p10 == p00 {
            return false;
        }
        let n = (p10 - p00).cross(p01 - p00).normalize();
        if (p11 - p00).normalize().dot(n).abs() > 1e-5 {
            return false;
        }
        let c = (p00 + p01 + p10 + p11) / 4.0;
        let d2 = [
            p00.distance_squared(c),
            p01.distance_squared(c),
            p10.distance_squared(c),
            p11.distance_squared(c),
        ];
        d2[1..].iter().all(|&d| ((d - d2[0]) / d2[0]).abs() <= 1e-4)
    }

    pub fn area(&self) -> f32 {
        self.area
    }

    pub fn bounds(&self) -> Bounds3f {
        Bounds3f::from_points(self.vertices())
    }

    pub fn normal_bounds(&self) -> DirectionCone {
        let mesh = &*self.mesh;
        let [p00, p10, p01, p11] = self.vertices();
        if p00 == p10 || p10 == p11 || p11 == p01 || p01 == p00 {
            // A triangle: one normal.
            let (dpdu, dpdv) = partials(p00, p10, p01, p11, Vec2::splat(0.5));
            let mut n = dpdu.cross(dpdv).normalize();
            if !mesh.n.is_empty() {
                let ns = self.per_vertex(&mesh.n);
                n = face_forward(n, (ns[0] + ns[1] + ns[2] + ns[3]) / 4.0);
            } else if mesh.flip() {
                n = -n;
            }
            return DirectionCone::from_direction(n);
        }
        let mut corner = [
            (p10 - p00).cross(p01 - p00).normalize(),
            (p11 - p10).cross(p00 - p10).normalize(),
            (p00 - p01).cross(p11 - p01).normalize(),
            (p01 - p11).cross(p10 - p11).normalize(),
        ];
        if !mesh.n.is_empty() {
            let ns = self.per_vertex(&mesh.n);
            for (c, n) in corner.iter_mut().zip(ns) {
                *c = face_forward(*c, n);
            }
        } else if mesh.flip() {
            for c in &mut corner {
                *c = -*c;
            }
        }
        let n = (corner[0] + corner[1] + corner[2] + corner[3]).normalize();
        let cos_theta = corner
            .iter()
            .map(|c| n.dot(*c))
            .fold(f32::INFINITY, f32::min);
        DirectionCone::new(n, clamp(cos_theta, -1.0, 1.0))
    }

    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<ShapeIntersection> {
        let [p00, p10, p01, p11] = self.vertices();
        let bi = intersect_bilinear_patch(ray, t_max, p00, p10, p01, p11)?;
        let intr = self.interaction_from_intersection(bi.uv, ray.time, -ray.d);
        Some(ShapeIntersection { intr, t_hit: bi.t })
    }

    pub fn intersect_p(&self, ray: &Ray, t_max: f32) -> bool {
        let [p00, p10, p01, p11] = self.vertices();
        intersect_bilinear_patch(ray, t_max, p00, p10, p01, p11).is_some()
    }

    /// Texture coordinates at parametric `uv` and the derivatives of the
    /// parameters with respect to them `(du/ds, du/dt, dv/ds, dv/dt)`.
    fn st(&self, uv: Vec2) -> (Vec2, [f32; 4]) {
        if self.mesh.uv.is_empty() {
            return (uv, [1.0, 0.0, 0.0, 1.0]);
        }
        let [uv00, uv10, uv01, uv11] = self.per_vertex(&self.mesh.uv);
        let st = lerp2(uv.x, lerp2(uv.y, uv00, uv01), lerp2(uv.y, uv10, uv11));
        let dstdu = lerp2(uv.y, uv10, uv11) - lerp2(uv.y, uv00, uv01);
        let dstdv = lerp2(uv.x, uv01, uv11) - lerp2(uv.x, uv00, uv10);
        let inv = |x: f32| if x.abs() < 1e-8 { 0.0 } else { 1.0 / x };
        (st, [inv(dstdu.x), inv(dstdu.y), inv(dstdv.x), inv(dstdv.y)])
    }

    /// The surface interaction at parametric `uv` (pbrt-v4
    /// `BilinearPatch::InteractionFromIntersection`).
    pub fn interaction_from_intersection(
        &self,
        uv: Vec2,
        time: f32,
        wo: Vec3,
    ) -> SurfaceInteraction {
        let mesh = &*self.mesh;
        let [p00, p10, p01, p11] = self.vertices();
        let p = bilerp(p00, p10, p01, p11, uv);
        let (mut dpdu, mut dpdv) = partials(p00, p10, p01, p11, uv);
        let (st, [duds, dudt, dvds, dvdt]) = self.st(uv);
        if !mesh.uv.is_empty() {
            // Derivatives with respect to (s, t) instead of (u, v).
            let dpds = dpdu * duds + dpdv * dvds;
            let mut dpdt = dpdu * dudt + dpdv * dvdt;
            if dpds.cross(dpdt) != Vec3::ZERO {
                if dpdu.cross(dpdv).dot(dpds.cross(dpdt)) < 0.0 {
                    dpdt = -dpdt;
                }
                dpdu = dpds;
                dpdv = dpdt;
            }
        }
        let d2pduv = (p00 - p01) + (p11 - p10);
        let (dndu, dndv) = weingarten(dpdu, dpdv, Vec3::ZERO, d2pduv, Vec3::ZERO);
        let (dndu, dndv) = (dndu * duds + dndv * dvds, dndu * dudt + dndv * dvdt);
        let err = gamma(6) * (p00.abs() + p01.abs() + p10.abs() + p11.abs());
        let mut isect = SurfaceInteraction::new(
            Point3fi::from_value_and_error(p, err),
            st,
            wo,
            dpdu,
            dpdv,
            dndu,
            dndv,
            time,
            mesh.flip(),
        );
        isect.face_index = mesh
            .face_indices
            .get(self.index as usize)
            .copied()
            .unwrap_or(0);
        if !mesh.n.is_empty() {
            let [n00, n10, n01, n11] = self.per_vertex(&mesh.n);
            let ns = lerp3(uv.x, lerp3(uv.y, n00, n01), lerp3(uv.y, n10, n11));
            if ns.length_squared() > 0.0 {
                let ns = ns.normalize();
                let dndu = lerp3(uv.y, n10, n11) - lerp3(uv.y, n00, n01);
                let dndv = lerp3(uv.x, n01, n11) - lerp3(uv.x, n00, n10);
                let (dnds, dndt) = (dndu * duds + dndv * dvds, dndu * dudt + dndv * dvdt);
                let r = rotate_from_to(isect.n.normalize(), ns);
                isect.set_shading_geometry(
                    ns,
                    mul_rows(&r, dpdu),
                    mul_rows(&r, dpdv),
                    dnds,
                    dndt,
                    true,
                );
            }
        }
        isect
    }

    /// Corner weights proportional to the area element, for approximately
    /// uniform area sampling of a non-rectangular patch.
    fn area_weights(&self) -> [f32; 4] {
        let [p00, p10, p01, p11] = self.vertices();
        [
            (p10 - p00).cross(p01 - p00).length(),
            (p10 - p00).cross(p11 - p10).length(),
            (p01 - p00).cross(p11 - p01).length(),
            (p11 - p10).cross(p11 - p01).length(),
        ]
    }

    /// Orientation of the normal at parametric `uv` for sampled points.
    fn oriented_normal(&self, n: Vec3, uv: Vec2) -> Vec3 {
        let mesh = &*self.mesh;
        if !mesh.n.is_empty() {
            let [n00, n10, n01, n11] = self.per_vertex(&mesh.n);
            face_forward(n, lerp3(uv.x, lerp3(uv.y, n00, n01), lerp3(uv.y, n10, n11)))
        } else if mesh.flip() {
            -n
        } else {
            n
        }
    }

    fn point_error(&self) -> Vec3 {
        let [p00, p10, p01, p11] = self.vertices();
        gamma(6) * (p00.abs() + p01.abs() + p10.abs() + p11.abs())
    }

    /// A point on the patch: by the emission image's distribution when
    /// there is one, uniform for a rectangle, approximately uniform by a
    /// bilinear density otherwise; the density is per unit area.
    pub fn sample(&self, u: Vec2) -> Option<ShapeSample> {
        let [p00, p10, p01, p11] = self.vertices();
        let (uv, pdf) = if let Some(d) = &self.mesh.image_distribution {
            d.sample(u)
        } else if !self.is_rectangle() {
            let w = self.area_weights();
            let uv = sample_bilinear(u, &w);
            (uv, bilinear_pdf(uv, &w))
        } else {
            (u, 1.0)
        };
        let p = bilerp(p00, p10, p01, p11, uv);
        let (dpdu, dpdv) = partials(p00, p10, p01, p11, uv);
        if dpdu.length_squared() == 0.0 || dpdv.length_squared() == 0.0 {
            return None;
        }
        let (st, _) = self.st(uv);
        let n = self.oriented_normal(dpdu.cross(dpdv).normalize(), uv);
        let intr = Interaction::on_surface(
            Point3fi::from_value_and_error(p, self.point_error()),
            n,
            0.0,
            st,
        );
        Some(ShapeSample {
            intr,
            pdf: pdf / dpdu.cross(dpdv).length(),
        })
    }

    /// The area density of [`BilinearPatch::sample`] at the point whose
    /// texture coordinates are `intr.uv`.
    pub fn pdf(&self, intr: &Interaction) -> f32 {
        let [p00, p10, p01, p11] = self.vertices();
        let uv = if self.mesh.uv.is_empty() {
            intr.uv
        } else {
            invert_bilinear(intr.uv, self.per_vertex(&self.mesh.uv))
        };
        let pdf = if let Some(d) = &self.mesh.image_distribution {
            d.pdf(uv)
        } else if !self.is_rectangle() {
            bilinear_pdf(uv, &self.area_weights())
        } else {
            1.0
        };
        let (dpdu, dpdv) = partials(p00, p10, p01, p11, uv);
        pdf / dpdu.cross(dpdv).length()
    }

    /// Unit directions from the reference point to the four corners.
    fn corner_directions(&self, rp: Vec3) -> [Vec3; 4] {
        let [p00, p10, p01, p11] = self.vertices();
        [
            (p00 - rp).normalize(),
            (p10 - rp).normalize(),
            (p01 - rp).normalize(),
            (p11 - rp).normalize(),
        ]
    }

    /// Whether `ctx` sees the patch as a spherical rectangle worth sampling.
    fn samples_rectangle(&self, dirs: &[Vec3; 4]) -> bool {
        let [v00, v10, v01, v11] = *dirs;
        self.is_rectangle()
            && self.mesh.image_distribution.is_none()
            && spherical_quad_area(v00, v10, v11, v01) > MIN_SPHERICAL_SAMPLE_AREA
    }

    fn cos_weights(ctx: &ShapeSampleContext, dirs: &[Vec3; 4]) -> [f32; 4] {
        let w = |v: Vec3| v.dot(ctx.ns).abs().max(0.01);
        [w(dirs[0]), w(dirs[1]), w(dirs[2]), w(dirs[3])]
    }

    pub fn sample_from(&self, ctx: &ShapeSampleContext, u: Vec2) -> Option<ShapeSample> {
        let dirs = self.corner_directions(ctx.p());
        if !self.samples_rectangle(&dirs) {
            return area_sample_to_solid_angle(self.sample(u), ctx);
        }
        let mut pdf = 1.0;
        let mut u = u;
        if ctx.ns != Vec3::ZERO {
            let w = Self::cos_weights(ctx, &dirs);
            u = sample_bilinear(u, &w);
            pdf *= bilinear_pdf(u, &w);
        }
        let [p00, p10, p01, _] = self.vertices();
        let (eu, ev) = (p10 - p00, p01 - p00);
        let (p, quad_pdf) = sample_spherical_rectangle(ctx.p(), p00, eu, ev, u);
        pdf *= quad_pdf;
        let uv = Vec2::new(
            (p - p00).dot(eu) / p10.distance_squared(p00),
            (p - p00).dot(ev) / p01.distance_squared(p00),
        );
        let n = self.oriented_normal(eu.cross(ev).normalize(), uv);
        let (st, _) = self.st(uv);
        // pbrt-v4 gives this point no error bound; the area path's bound
        // lets shadow rays to it be offset as well.
        let intr = Interaction::on_surface(
            Point3fi::from_value_and_error(p, self.point_error()),
            n,
            ctx.time,
            st,
        );
        Some(ShapeSample { intr, pdf })
    }

    pub fn pdf_from(&self, ctx: &ShapeSampleContext, wi: Vec3) -> f32 {
        let Some(isect) = self.intersect(&ctx.spawn_ray(wi), f32::INFINITY) else {
            return 0.0;
        };
        let dirs = self.corner_directions(ctx.p());
        if !self.samples_rectangle(&dirs) {
            let pdf = self.pdf(&isect.intr.interaction())
                * (ctx.p().distance_squared(isect.intr.p()) / isect.intr.n.dot(-wi).abs());
            return if pdf.is_infinite() { 0.0 } else { pdf };
        }
        let [v00, v10, v01, v11] = dirs;
        let pdf = 1.0 / spherical_quad_area(v00, v10, v11, v01);
        if ctx.ns == Vec3::ZERO {
            return pdf;
        }
        let [p00, p10, p01, _] = self.vertices();
        let u =
            invert_spherical_rectangle_sample(ctx.p(), p00, p10 - p00, p01 - p00, isect.intr.p());
        bilinear_pdf(u, &Self::cos_weights(ctx, &dirs)) * pdf
    }
}

/// The bilinear interpolation of the corners at `uv`.
#[inline]
fn bilerp(p00: Vec3, p10: Vec3, p01: Vec3, p11: Vec3, uv: Vec2) -> Vec3 {
    lerp3(uv.x, lerp3(uv.y, p00, p01), lerp3(uv.y, p10, p11))
}

/// `∂p/∂u` and `∂p/∂v` at `uv`.
#[inline]
fn partials(p00: Vec3, p10: Vec3, p01: Vec3, p11: Vec3, uv: Vec2) -> (Vec3, Vec3) {
    (
        lerp3(uv.y, p10, p11) - lerp3(uv.y, p00, p01),
        lerp3(uv.x, p01, p11) - lerp3(uv.x, p00, p10),
    )
}

/// How pbrt-v4's messages name the bilinear patch mesh.
const BILINEAR_MESH: MeshKind = MeshKind {
    face_size: 4,
    provided_with: "bilinear patch mesh shape",
    arrays_for: "bilinear patch mesh",
    index_name: "Bilinear patch mesh",
    faces: "bilinear patches",
};

/// The emission image's sampling distribution: luminance-like channel
/// average, rows flipped so that v runs up as the light's lookup expects.
fn image_distribution(path: &std::path::Path, loc: &FileLoc) -> Result<PiecewiseConstant2D> {
    let mut im = crate::image::io::read(path).map_err(|e| SceneError::at(loc, format!("{}", e)))?;
    im.image.flip_y();
    let (w, h) = (im.image.width(), im.image.height());
    if w == 0 || h == 0 {
        return Err(SceneError::at(
            loc,
            format!("{}: image has no pixels", path.display()),
        ));
    }
    let d = im.image.get_sampling_distribution();
    Ok(PiecewiseConstant2D::new(&d, w, h))
}

/// The `bilinearmesh` shape's mesh (pbrt-v4 `BilinearPatch::CreateMesh`);
/// `None` after an Error that discards it. `resolve` maps
/// `emissionfilename` to a path.
pub fn create_mesh(
    params: &ParameterDictionary,
    render_from_object: &Arc<Transform>,
    reverse_orientation: bool,
    loc: &FileLoc,
    resolve: &dyn Fn(&str) -> PathBuf,
    reporter: &mut Reporter,
) -> Result<Option<Arc<BilinearPatchMesh>>> {
    let kind = &BILINEAR_MESH;
    let Some(MeshVertices { indices: vi, p, uv }) = mesh_vertices(params, kind, loc, reporter)?
    else {
        return Ok(None);
    };
    let n = params.get_normal3_array("N")?;
    let n = vertex_array(n, "N", p.len(), kind, loc, reporter);
    let Some((indices, face_indices)) = mesh_faces(params, &vi, p.len(), kind, loc, reporter)?
    else {
        return Ok(None);
    };
    let filename = params.get_one_string("emissionfilename", "")?;
    let mut image = None;
    if !filename.is_empty() {
        if !uv.is_empty() {
            error(
                reporter,
                loc,
                "\"emissionfilename\" is currently ignored for bilinear patches if \"uv\" coordinates have been provided--sorry!"
                    .into(),
            );
        } else {
            image = Some(image_distribution(&resolve(&filename), loc)?);
        }
    }
    Ok(Some(Arc::new(BilinearPatchMesh::new(
        render_from_object,
        reverse_orientation,
        indices,
        p,
        n,
        uv,
        face_indices,
        image,
    ))))
}
