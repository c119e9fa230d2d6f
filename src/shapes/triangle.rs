//! Triangle meshes (book §6.5; pbrt-v4 `Triangle`, `TriangleMesh`).
//!
//! `trianglemesh` parameters:
//!
//! | parameter | type | default | meaning |
//! |---|---|---|---|
//! | `indices` | integer[] | 0 1 2 when there are exactly 3 `P` | 3 vertex indices per triangle; a count not a multiple of 3 is truncated with an Error |
//! | `P` | point3[] | required | vertex positions |
//! | `N` | normal[] | none | per-vertex shading normals (discarded with an Error if the count is not that of `P`) |
//! | `S` | vector3[] | none | per-vertex shading tangents (same rule) |
//! | `uv` | point2[] | none | per-vertex texture coordinates (same rule) |
//! | `faceIndices` | integer[] | none | one per triangle (discarded with an Error otherwise) |
//!
//! An index outside `P` discards the whole mesh (then the shape is
//! fatal: `unable to create shape`).
//!
//! Vertices are stored in rendering space. The ray test is the watertight
//! one of Woop, Benthin and Wald (2013) with pbrt-v4's double-precision
//! retry on edges and its conservative bound on t; seen from a point, a
//! triangle subtending between 3·10⁻⁴ and 6.22 sr is sampled uniformly by
//! solid angle (Arvo 1995), warped by the cosine at the point when it has a
//! shading normal; other triangles are sampled by area.

use std::sync::Arc;

use glam::{Vec2, Vec3};

use super::Shape;
use super::{
    area_sample_to_solid_angle, solid_angle_pdf_by_intersection, ShapeIntersection, ShapeSample,
    ShapeSampleContext,
};
use crate::geometry::interaction::{Interaction, SurfaceInteraction};
use crate::geometry::vecmath::{
    coordinate_system, cross, difference_of_products, difference_of_products_v, face_forward,
    gamma, max_abs_component, max_component_index, spherical_triangle_area,
};
use crate::geometry::{Bounds3f, DirectionCone, Point3fi, Ray};
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result};
use crate::util::error::Reporter;
use crate::util::sampling::{
    bilinear_pdf, invert_spherical_triangle_sample, sample_bilinear, sample_spherical_triangle,
    sample_uniform_triangle,
};
use crate::util::transform::Transform;

/// Below this solid angle (sr) spherical sampling is not worth it.
const MIN_SPHERICAL_SAMPLE_AREA: f32 = 3e-4;
/// Above this one it is numerically unstable.
const MAX_SPHERICAL_SAMPLE_AREA: f32 = 6.22;

/// A triangle mesh in rendering space (pbrt-v4 `TriangleMesh`). Optional
/// per-vertex arrays are empty or hold one entry per vertex.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleMesh {
    /// Three vertex indices per triangle, all in range.
    pub indices: Vec<u32>,
    pub p: Vec<Vec3>,
    /// Shading normals (negated for reverse orientation).
    pub n: Vec<Vec3>,
    /// Shading tangents.
    pub s: Vec<Vec3>,
    pub uv: Vec<Vec2>,
    pub face_indices: Vec<i32>,
    pub reverse_orientation: bool,
    pub transform_swaps_handedness: bool,
}

impl TriangleMesh {
    /// A mesh from object-space data; positions, normals and tangents are
    /// taken to rendering space. The caller guarantees that indices are in
    /// range and the optional arrays are empty or of the right length.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        render_from_object: &Transform,
        reverse_orientation: bool,
        indices: Vec<u32>,
        mut p: Vec<Vec3>,
        mut s: Vec<Vec3>,
        mut n: Vec<Vec3>,
        uv: Vec<Vec2>,
        face_indices: Vec<i32>,
    ) -> TriangleMesh {
        for pt in &mut p {
            *pt = render_from_object.apply_point(*pt);
        }
        for nn in &mut n {
            *nn = render_from_object.apply_normal(*nn);
            if reverse_orientation {
                *nn = -*nn;
            }
        }
        for ss in &mut s {
            *ss = render_from_object.apply_vector(*ss);
        }
        TriangleMesh {
            indices,
            p,
            n,
            s,
            uv,
            face_indices,
            reverse_orientation,
            transform_swaps_handedness: render_from_object.swaps_handedness(),
        }
    }

    pub fn n_triangles(&self) -> usize {
        self.indices.len() / 3
    }

    fn flip(&self) -> bool {
        self.reverse_orientation ^ self.transform_swaps_handedness
    }
}

/// One shape per triangle of the mesh.
pub fn triangles(mesh: &Arc<TriangleMesh>) -> Vec<Shape> {
    (0..mesh.n_triangles() as u32)
        .map(|i| {
            Shape::Triangle(Triangle {
                mesh: mesh.clone(),
                index: i,
            })
        })
        .collect()
}

/// Barycentrics and parameter of a ray–triangle hit.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleIntersection {
    pub b0: f32,
    pub b1: f32,
    pub b2: f32,
    pub t: f32,
}

/// The watertight ray–triangle test (Woop et al. 2013, pbrt-v4
/// `IntersectTriangle`): the ray is made the +z axis by a translation, an
/// axis permutation and a shear; the signs of the 2D edge functions of the
/// transformed vertices decide the hit (recomputed in double precision when
/// one is exactly 0), and the hit is kept only if `t` exceeds its
/// conservative rounding-error bound.
pub fn intersect_triangle(
    ray: &Ray,
    t_max: f32,
    p0: Vec3,
    p1: Vec3,
    p2: Vec3,
) -> Option<TriangleIntersection> {
    if cross(p2 - p0, p1 - p0).length_squared() == 0.0 {
        return None;
    }
    let (mut p0t, mut p1t, mut p2t) = (p0 - ray.o, p1 - ray.o, p2 - ray.o);
    let kz = max_component_index(ray.d.abs());
    let kx = (kz + 1) % 3;
    let ky = (kx + 1) % 3;
    let perm = |v: Vec3| Vec3::new(v[kx], v[ky], v[kz]);
    let d = perm(ray.d);
    p0t = perm(p0t);
    p1t = perm(p1t);
    p2t = perm(p2t);
    let (sx, sy, sz) = (-d.x / d.z, -d.y / d.z, 1.0 / d.z);
    for p in [&mut p0t, &mut p1t, &mut p2t] {
        p.x += sx * p.z;
        p.y += sy * p.z;
    }
    let mut e0 = difference_of_products(p1t.x, p2t.y, p1t.y, p2t.x);
    let mut e1 = difference_of_products(p2t.x, p0t.y, p2t.y, p0t.x);
    let mut e2 = difference_of_products(p0t.x, p1t.y, p0t.y, p1t.x);
    if e0 == 0.0 || e1 == 0.0 || e2 == 0.0 {
        // Products of floats are exact in double, so the signs are right.
        let ed =
            |a: Vec3, b: Vec3| ((b.x as f64) * (a.y as f64) - (b.y as f64) * (a.x as f64)) as f32;
        e0 = ed(p1t, p2t);
        e1 = ed(p2t, p0t);
        e2 = ed(p0t, p1t);
    }
    if (e0 < 0.0 || e1 < 0.0 || e2 < 0.0) && (e0 > 0.0 || e1 > 0.0 || e2 > 0.0) {
        return None;
    }
    let det = e0 + e1 + e2;
    if det == 0.0 {
        return None;
    }
    p0t.z *= sz;
    p1t.z *= sz;
    p2t.z *= sz;
    let t_scaled = e0 * p0t.z + e1 * p1t.z + e2 * p2t.z;
    if det < 0.0 && (t_scaled >= 0.0 || t_scaled < t_max * det) {
        return None;
    }
    if det > 0.0 && (t_scaled <= 0.0 || t_scaled > t_max * det) {
        return None;
    }
    let inv_det = 1.0 / det;
    let (b0, b1, b2) = (e0 * inv_det, e1 * inv_det, e2 * inv_det);
    let t = t_scaled * inv_det;
    // t must exceed its error bound (book §6.8.7).
    let max_zt = max_abs_component(Vec3::new(p0t.z, p1t.z, p2t.z));
    let delta_z = gamma(3) * max_zt;
    let max_xt = max_abs_component(Vec3::new(p0t.x, p1t.x, p2t.x));
    let max_yt = max_abs_component(Vec3::new(p0t.y, p1t.y, p2t.y));
    let delta_x = gamma(5) * (max_xt + max_zt);
    let delta_y = gamma(5) * (max_yt + max_zt);
    let delta_e = 2.0 * (gamma(2) * max_xt * max_yt + delta_y * max_xt + delta_x * max_yt);
    let max_e = max_abs_component(Vec3::new(e0, e1, e2));
    let delta_t =
        3.0 * (gamma(3) * max_e * max_zt + delta_e * max_zt + delta_z * max_e) * inv_det.abs();
    if t <= delta_t || t.is_nan() {
        return None;
    }
    Some(TriangleIntersection { b0, b1, b2, t })
}

/// One triangle of a shared mesh.
#[derive(Clone, Debug)]
pub struct Triangle {
    pub mesh: Arc<TriangleMesh>,
    pub index: u32,
}

impl Triangle {
    #[inline]
    fn v(&self) -> [usize; 3] {
        let i = 3 * self.index as usize;
        let ix = &self.mesh.indices;
        [ix[i] as usize, ix[i + 1] as usize, ix[i + 2] as usize]
    }

    /// The three rendering-space vertices.
    #[inline]
    pub fn vertices(&self) -> [Vec3; 3] {
        let v = self.v();
        let p = &self.mesh.p;
        [p[v[0]], p[v[1]], p[v[2]]]
    }

    fn uvs(&self) -> [Vec2; 3] {
        if self.mesh.uv.is_empty() {
            return [
                Vec2::new(0.0, 0.0),
                Vec2::new(1.0, 0.0),
                Vec2::new(1.0, 1.0),
            ];
        }
        let v = self.v();
        [self.mesh.uv[v[0]], self.mesh.uv[v[1]], self.mesh.uv[v[2]]]
    }

    pub fn bounds(&self) -> Bounds3f {
        Bounds3f::from_points(self.vertices())
    }

    pub fn area(&self) -> f32 {
        let [p0, p1, p2] = self.vertices();
        0.5 * (p1 - p0).cross(p2 - p0).length()
    }

    /// The geometric normal oriented as sampled points report it: towards
    /// the interpolated shading normal when the mesh has normals, else by
    /// winding, flipped for reverse orientation or a handedness swap.
    fn oriented_normal(&self, b: [f32; 3]) -> Vec3 {
        let [p0, p1, p2] = self.vertices();
        let n = (p1 - p0).cross(p2 - p0).normalize();
        if !self.mesh.n.is_empty() {
            let v = self.v();
            let ns = b[0] * self.mesh.n[v[0]]
                + b[1] * self.mesh.n[v[1]]
                + (1.0 - b[0] - b[1]) * self.mesh.n[v[2]];
            face_forward(n, ns)
        } else if self.mesh.flip() {
            -n
        } else {
            n
        }
    }

    pub fn normal_bounds(&self) -> DirectionCone {
        let [p0, p1, p2] = self.vertices();
        let mut n = (p1 - p0).cross(p2 - p0).normalize();
        if !self.mesh.n.is_empty() {
            let v = self.v();
            n = face_forward(n, self.mesh.n[v[0]] + self.mesh.n[v[1]] + self.mesh.n[v[2]]);
        } else if self.mesh.flip() {
            n = -n;
        }
        DirectionCone::from_direction(n)
    }

    /// The solid angle the triangle subtends at `p`.
    pub fn solid_angle(&self, p: Vec3) -> f32 {
        let [p0, p1, p2] = self.vertices();
        spherical_triangle_area(
            (p0 - p).normalize(),
            (p1 - p).normalize(),
            (p2 - p).normalize(),
        )
    }

    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<ShapeIntersection> {
        let [p0, p1, p2] = self.vertices();
        let ti = intersect_triangle(ray, t_max, p0, p1, p2)?;
        let intr = self.interaction_from_intersection(&ti, ray.time, -ray.d);
        Some(ShapeIntersection { intr, t_hit: ti.t })
    }

    pub fn intersect_p(&self, ray: &Ray, t_max: f32) -> bool {
        let [p0, p1, p2] = self.vertices();
        intersect_triangle(ray, t_max, p0, p1, p2).is_some()
    }

    /// The surface interaction at a hit (pbrt-v4
    /// `Triangle::InteractionFromIntersection`).
    pub fn interaction_from_intersection(
        &self,
        ti: &TriangleIntersection,
        time: f32,
        wo: Vec3,
    ) -> SurfaceInteraction {
        let mesh = &*self.mesh;
        let v = self.v();
        let [p0, p1, p2] = self.vertices();
        let uv = self.uvs();
        let (duv02, duv12) = (uv[0] - uv[2], uv[1] - uv[2]);
        let (dp02, dp12) = (p0 - p2, p1 - p2);
        let det = difference_of_products(duv02.x, duv12.y, duv02.y, duv12.x);
        let degenerate_uv = det.abs() < 1e-9;
        let (mut dpdu, mut dpdv) = (Vec3::ZERO, Vec3::ZERO);
        if !degenerate_uv {
            let inv = 1.0 / det;
            dpdu = difference_of_products_v(duv12.y, dp02, duv02.y, dp12) * inv;
            dpdv = difference_of_products_v(duv02.x, dp12, duv12.x, dp02) * inv;
        }
        if degenerate_uv || dpdu.cross(dpdv).length_squared() == 0.0 {
            let mut ng = cross(p2 - p0, p1 - p0);
            if ng.length_squared() == 0.0 {
                let (a, b) = ((p2 - p0).as_dvec3(), (p1 - p0).as_dvec3());
                ng = a.cross(b).as_vec3();
            }
            let ng = if ng.length_squared() > 0.0 {
                ng.normalize()
            } else {
                Vec3::Z
            };
            (dpdu, dpdv) = coordinate_system(ng);
        }
        let p_hit = ti.b0 * p0 + ti.b1 * p1 + ti.b2 * p2;
        let uv_hit = ti.b0 * uv[0] + ti.b1 * uv[1] + ti.b2 * uv[2];
        let abs_sum = (ti.b0 * p0).abs() + (ti.b1 * p1).abs() + (ti.b2 * p2).abs();
        let err = gamma(7) * abs_sum;
        let mut isect = SurfaceInteraction::new(
            Point3fi::from_value_and_error(p_hit, err),
            uv_hit,
            wo,
            dpdu,
            dpdv,
            Vec3::ZERO,
            Vec3::ZERO,
            time,
            mesh.flip(),
        );
        isect.face_index = mesh
            .face_indices
            .get(self.index as usize)
            .copied()
            .unwrap_or(0);
        // The true normal from the vertices, independent of the uv layout.
        let mut n = cross(dp02, dp12).normalize();
        if mesh.flip() {
            n = -n;
        }
        isect.n = n;
        isect.shading.n = n;
        if !mesh.n.is_empty() || !mesh.s.is_empty() {
            self.set_shading(&mut isect, ti, v, uv);
        }
        isect
    }

    /// Shading frame from interpolated vertex normals and tangents.
    fn set_shading(
        &self,
        isect: &mut SurfaceInteraction,
        ti: &TriangleIntersection,
        v: [usize; 3],
        uv: [Vec2; 3],
    ) {
        let mesh = &*self.mesh;
        let interp = |a: &[Vec3]| ti.b0 * a[v[0]] + ti.b1 * a[v[1]] + ti.b2 * a[v[2]];
        let ns = if mesh.n.is_empty() {
            isect.n
        } else {
            let ns = interp(&mesh.n);
            if ns.length_squared() > 0.0 {
                ns.normalize()
            } else {
                isect.n
            }
        };
        let mut ss = if mesh.s.is_empty() {
            isect.dpdu
        } else {
            interp(&mesh.s)
        };
        if ss.length_squared() == 0.0 {
            ss = isect.dpdu;
        }
        let mut ts = ns.cross(ss);
        if ts.length_squared() > 0.0 {
            ss = ts.cross(ns);
        } else {
            (ss, ts) = coordinate_system(ns);
        }
        let (dndu, dndv) = if mesh.n.is_empty() {
            (Vec3::ZERO, Vec3::ZERO)
        } else {
            let (duv02, duv12) = (uv[0] - uv[2], uv[1] - uv[2]);
            let dn1 = mesh.n[v[0]] - mesh.n[v[2]];
            let dn2 = mesh.n[v[1]] - mesh.n[v[2]];
            let det = difference_of_products(duv02.x, duv12.y, duv02.y, duv12.x);
            if det.abs() < 1e-9 {
                // Derivatives in the same arbitrary frame as dpdu, dpdv, so
                // that ray differentials off such triangles stay sensible.
                let dn = (mesh.n[v[2]] - mesh.n[v[0]]).cross(mesh.n[v[1]] - mesh.n[v[0]]);
                if dn.length_squared() == 0.0 {
                    (Vec3::ZERO, Vec3::ZERO)
                } else {
                    coordinate_system(dn)
                }
            } else {
                let inv = 1.0 / det;
                (
                    difference_of_products_v(duv12.y, dn1, duv02.y, dn2) * inv,
                    difference_of_products_v(duv02.x, dn2, duv12.x, dn1) * inv,
                )
            }
        };
        isect.set_shading_geometry(ns, ss, ts, dndu, dndv, true);
    }

    /// The point, its error bound and uv at barycentrics `b`.
    fn point_at(&self, b: [f32; 3]) -> (Point3fi, Vec2) {
        let [p0, p1, p2] = self.vertices();
        let b2 = 1.0 - b[0] - b[1];
        let p = b[0] * p0 + b[1] * p1 + b[2] * p2;
        let err = gamma(6) * ((b[0] * p0).abs() + (b[1] * p1).abs() + (b2 * p2).abs());
        let uv = self.uvs();
        (
            Point3fi::from_value_and_error(p, err),
            b[0] * uv[0] + b[1] * uv[1] + b[2] * uv[2],
        )
    }

    /// A point uniform in area.
    pub fn sample(&self, u: Vec2) -> Option<ShapeSample> {
        let b = sample_uniform_triangle(u);
        let (pi, uv) = self.point_at(b);
        let n = self.oriented_normal(b);
        Some(ShapeSample {
            intr: Interaction::on_surface(pi, n, 0.0, uv),
            pdf: 1.0 / self.area(),
        })
    }

    pub fn pdf(&self, _intr: &Interaction) -> f32 {
        1.0 / self.area()
    }

    fn spherical_sampling_pays(&self, solid_angle: f32) -> bool {
        (MIN_SPHERICAL_SAMPLE_AREA..=MAX_SPHERICAL_SAMPLE_AREA).contains(&solid_angle)
    }

    /// Bilinear weights approximating the cosine at the reference point
    /// over the spherical triangle's sample domain (corners (0,0) and
    /// (1,0) map to vertex 1, (0,1) to vertex 0, (1,1) to vertex 2).
    fn cos_weights(&self, ctx: &ShapeSampleContext) -> [f32; 4] {
        let rp = ctx.p();
        let [p0, p1, p2] = self.vertices();
        let w = |p: Vec3| ctx.ns.dot((p - rp).normalize()).abs().max(0.01);
        [w(p1), w(p1), w(p0), w(p2)]
    }

    pub fn sample_from(&self, ctx: &ShapeSampleContext, u: Vec2) -> Option<ShapeSample> {
        let solid_angle = self.solid_angle(ctx.p());
        if !self.spherical_sampling_pays(solid_angle) {
            return area_sample_to_solid_angle(self.sample(u), ctx);
        }
        let mut pdf = 1.0;
        let mut u = u;
        if ctx.ns != Vec3::ZERO {
            let w = self.cos_weights(ctx);
            u = sample_bilinear(u, &w);
            pdf = bilinear_pdf(u, &w);
        }
        let (b, tri_pdf) = sample_spherical_triangle(&self.vertices(), ctx.p(), u);
        if tri_pdf == 0.0 {
            return None;
        }
        pdf *= tri_pdf;
        let (pi, uv) = self.point_at(b);
        let n = self.oriented_normal(b);
        Some(ShapeSample {
            intr: Interaction::on_surface(pi, n, ctx.time, uv),
            pdf,
        })
    }

    /// Whether direction `w` from `p` lies in the spherical triangle the
    /// triangle subtends: on the inner side of the three great circles
    /// through its edges (which also excludes the antipodal triangle),
    /// edges included with 1e-5 rad of slack so that points sampled on an
    /// edge count as inside.
    fn subtends(&self, p: Vec3, w: Vec3) -> bool {
        let [a, b, c] = self.vertices().map(|v| (v - p).normalize());
        let w = w.normalize();
        let orient = a.dot(b.cross(c)).signum();
        [(a, b), (b, c), (c, a)].iter().all(|&(x, y)| {
            let n = x.cross(y);
            let len = n.length();
            len > 0.0 && orient * w.dot(n) / len >= -1e-5
        })
    }

    pub fn pdf_from(&self, ctx: &ShapeSampleContext, wi: Vec3) -> f32 {
        let solid_angle = self.solid_angle(ctx.p());
        if !self.spherical_sampling_pays(solid_angle) {
            let isect = self.intersect(&ctx.spawn_ray(wi), f32::INFINITY);
            return solid_angle_pdf_by_intersection(isect, ctx, wi, |si| {
                self.pdf(&si.interaction())
            });
        }
        // pbrt-v4 skips this test (it is only asked about directions that
        // hit); without it the density would not integrate to 1.
        if !self.subtends(ctx.p(), wi) {
            return 0.0;
        }
        let mut pdf = 1.0 / solid_angle;
        if ctx.ns != Vec3::ZERO {
            let u = invert_spherical_triangle_sample(&self.vertices(), ctx.p(), wi);
            pdf *= bilinear_pdf(u, &self.cos_weights(ctx));
        }
        pdf
    }
}

/// Reports a pbrt-v4 `Error` (non-fatal) at the shape.
pub(crate) fn error(reporter: &mut Reporter, loc: &FileLoc, msg: String) {
    reporter.error(Some(loc), msg);
}

/// Checks that every index lies in `0..n`, reporting the first that does
/// not with `what`'s message; returns the indices as `u32`.
pub(crate) fn checked_indices(
    indices: &[i32],
    n: usize,
    what: &str,
    loc: &FileLoc,
    reporter: &mut Reporter,
) -> Option<Vec<u32>> {
    match indices.iter().find(|&&i| i < 0 || i as usize >= n) {
        Some(&bad) => {
            error(
                reporter,
                loc,
                format!(
                    "{} has out of-bounds vertex index {} ({} \"P\" values were given. Discarding this mesh.",
                    what, bad, n
                ),
            );
            None
        }
        None => Some(indices.iter().map(|&i| i as u32).collect()),
    }
}

/// A per-vertex array, kept only when it has one entry per vertex (pbrt-v4
/// reports the mismatch with `msg` and drops the array).
fn per_vertex<T>(v: Vec<T>, n: usize, msg: &str, loc: &FileLoc, reporter: &mut Reporter) -> Vec<T> {
    if !v.is_empty() && v.len() != n {
        error(reporter, loc, msg.to_string());
        return Vec::new();
    }
    v
}

fn to_vec3(v: Vec<[f32; 3]>) -> Vec<Vec3> {
    v.into_iter().map(Vec3::from_array).collect()
}

/// How pbrt-v4's mesh messages name a kind of mesh, and its face size.
pub(crate) struct MeshKind {
    /// Vertices per face.
    pub face_size: usize,
    /// What follows "must be provided with ".
    pub provided_with: &'static str,
    /// What follows "Number of \"uv\"s for ".
    pub arrays_for: &'static str,
    /// What opens the out-of-bounds index message.
    pub index_name: &'static str,
    /// The faces, plural.
    pub faces: &'static str,
}

const TRIANGLE_MESH: MeshKind = MeshKind {
    face_size: 3,
    provided_with: "triangle mesh",
    arrays_for: "triangle mesh",
    index_name: "trianglemesh",
    faces: "triangles",
};

/// A mesh's vertex indices (as given, count checked), positions and uvs.
pub(crate) struct MeshVertices {
    pub indices: Vec<i32>,
    pub p: Vec<Vec3>,
    pub uv: Vec<Vec2>,
}

/// Reads `indices`, `P` and `uv` and checks them as pbrt-v4's
/// `CreateMesh` functions do: indices default to the one face when `P` has
/// exactly its vertices, excess indices are dropped, `P` is required, a
/// mismatched `uv` is dropped. `None` after an Error that discards the mesh.
pub(crate) fn mesh_vertices(
    params: &ParameterDictionary,
    kind: &MeshKind,
    loc: &FileLoc,
    reporter: &mut Reporter,
) -> Result<Option<MeshVertices>> {
    let mut vi = params.get_int_array("indices")?;
    let p = to_vec3(params.get_point3_array("P")?);
    let uv: Vec<Vec2> = params
        .get_point2_array("uv")?
        .into_iter()
        .map(Vec2::from_array)
        .collect();
    let k = kind.face_size;
    if vi.is_empty() {
        if p.len() == k {
            vi = (0..k as i32).collect();
        } else {
            let msg = format!(
                "Vertex indices \"indices\" must be provided with {}.",
                kind.provided_with
            );
            error(reporter, loc, msg);
            return Ok(None);
        }
    } else if vi.len() % k != 0 {
        error(
            reporter,
            loc,
            format!(
                "Number of vertex indices {} not a multiple of {}. Discarding {} excess.",
                vi.len(),
                k,
                vi.len() % k
            ),
        );
        vi.truncate(vi.len() - vi.len() % k);
    }
    if p.is_empty() {
        let msg = format!(
            "Vertex positions \"P\" must be provided with {}.",
            kind.provided_with
        );
        error(reporter, loc, msg);
        return Ok(None);
    }
    let msg = format!(
        "Number of \"uv\"s for {} must match \"P\"s. Discarding uvs.",
        kind.arrays_for
    );
    let uv = per_vertex(uv, p.len(), &msg, loc, reporter);
    Ok(Some(MeshVertices { indices: vi, p, uv }))
}

/// The per-vertex array `name` (`S`, `N`) for `n` vertices, dropped with
/// pbrt-v4's message when its length differs.
pub(crate) fn vertex_array(
    v: Vec<[f32; 3]>,
    name: &str,
    n: usize,
    kind: &MeshKind,
    loc: &FileLoc,
    reporter: &mut Reporter,
) -> Vec<Vec3> {
    let msg = format!(
        "Number of \"{name}\"s for {} must match \"P\"s. Discarding \"{name}\"s.",
        kind.arrays_for
    );
    per_vertex(to_vec3(v), n, &msg, loc, reporter)
}

/// The vertex indices bounds-checked against `n` vertices, and
/// `faceIndices`, dropped when not one per face. `None` after an Error
/// that discards the mesh.
pub(crate) fn mesh_faces(
    params: &ParameterDictionary,
    vi: &[i32],
    n: usize,
    kind: &MeshKind,
    loc: &FileLoc,
    reporter: &mut Reporter,
) -> Result<Option<(Vec<u32>, Vec<i32>)>> {
    let Some(indices) = checked_indices(vi, n, kind.index_name, loc, reporter) else {
        return Ok(None);
    };
    let mut face_indices = params.get_int_array("faceIndices")?;
    let n_faces = indices.len() / kind.face_size;
    if !face_indices.is_empty() && face_indices.len() != n_faces {
        error(
            reporter,
            loc,
            format!(
                "Number of face indices {} does not match number of {} {}. Discarding face indices.",
                face_indices.len(),
                kind.faces,
                n_faces
            ),
        );
        face_indices.clear();
    }
    Ok(Some((indices, face_indices)))
}

/// The `trianglemesh` shape's mesh (pbrt-v4 `Triangle::CreateMesh`); `None`
/// after an Error that discards it.
pub fn create_mesh(
    params: &ParameterDictionary,
    render_from_object: &Arc<Transform>,
    reverse_orientation: bool,
    loc: &FileLoc,
    reporter: &mut Reporter,
) -> Result<Option<Arc<TriangleMesh>>> {
    let kind = &TRIANGLE_MESH;
    let Some(MeshVertices { indices: vi, p, uv }) = mesh_vertices(params, kind, loc, reporter)?
    else {
        return Ok(None);
    };
    let s = params.get_vector3_array("S")?;
    let s = vertex_array(s, "S", p.len(), kind, loc, reporter);
    let n = params.get_normal3_array("N")?;
    let n = vertex_array(n, "N", p.len(), kind, loc, reporter);
    let Some((indices, face_indices)) = mesh_faces(params, &vi, p.len(), kind, loc, reporter)?
    else {
        return Ok(None);
    };
    Ok(Some(Arc::new(TriangleMesh::new(
        render_from_object,
        reverse_orientation,
        indices,
        p,
        s,
        n,
        uv,
        face_indices,
    ))))
}
