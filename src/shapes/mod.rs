//! Shapes (book chapter 6; pbrt-v4 `shapes.h`, `shapes.cpp`,
//! `base/shape.h`): the [`Shape`] enum over spheres, cylinders, disks,
//! triangles and bilinear patches, dispatched by `match`, and their
//! creation from scene parameters ([`create_shapes`]).
//!
//! Every shape answers the same questions, all in rendering space:
//! bounds, normal bounds, area, ray intersection (with error bounds on the
//! hit point so secondary rays can be spawned robustly), sampling a point
//! by area (density per unit area) and sampling a point as seen from a
//! reference point (density per unit solid angle there).
//!
//! # Deviations from pbrt-v4
//! - Quadric areas and area densities are in rendering space, as the book's
//!   interface requires (pbrt-v4 uses object-space areas; mmp/pbrt-v4
//!   issue #494): a uniform scale multiplies the closed form by s², other
//!   linear maps are integrated numerically once at creation, and the
//!   density of a sampled point includes the local area scale.
//! - Partial spheres and disks (z range, φmax, inner radius) are sampled on
//!   the partial surface; pbrt-v4 samples the full sphere or disk. Partial
//!   spheres seen from outside are sampled by area, since the cone of the
//!   full sphere would give points off the surface.
//! - Solid-angle densities are 0 for directions that miss the shape: the
//!   full-sphere cone and spherical-triangle densities test the direction
//!   (pbrt-v4 returns the constant for any direction, since it is only
//!   asked about hits), so every `pdf_from` integrates to 1.
//! - Disk hits are bounded in interval arithmetic as the other quadrics'
//!   are (pbrt-v4 uses plain floats there, and a ray spawned off a disk
//!   under a large transform can hit it again).
//! - Points sampled on rectangles by solid angle carry the same error
//!   bound as area-sampled ones (pbrt-v4 gives them none).
//! - `plymesh` gives each face its own `face_indices` entry when triangles
//!   and quads are mixed (pbrt-v4 passes the whole array to both meshes).
//!
//! `curve.rs` and `loopsubdiv.rs` (written separately) supply the `curve`
//! shape and the `loopsubdiv` mesh, which becomes triangles here.

pub mod bilinear;
pub mod curve;
pub mod cylinder;
pub mod disk;
pub mod loopsubdiv;
pub mod plymesh;
pub mod quadric;
pub mod sphere;
pub mod triangle;

use std::path::PathBuf;
use std::sync::Arc;

use glam::{Vec2, Vec3};

use crate::geometry::interaction::{offset_ray_origin, Interaction, SurfaceInteraction};
use crate::geometry::{Bounds3f, DirectionCone, Point3fi, Ray};
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result, SceneError};
use crate::util::error::Reporter;
use crate::util::transform::Transform;

use quadric::Quadric;

pub use bilinear::{BilinearPatch, BilinearPatchMesh};
pub use cylinder::Cylinder;
pub use disk::Disk;
pub use sphere::Sphere;
pub use triangle::{Triangle, TriangleMesh};

/// A point sampled on a shape with its density: per unit area for
/// [`Shape::sample`], per unit solid angle at the reference point for
/// [`Shape::sample_from`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeSample {
    pub intr: Interaction,
    pub pdf: f32,
}

/// The reference point of solid-angle sampling (pbrt-v4
/// `ShapeSampleContext`): a point with error bounds, its geometric and
/// shading normals (zero in a medium) and the time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ShapeSampleContext {
    pub pi: Point3fi,
    pub n: Vec3,
    pub ns: Vec3,
    pub time: f32,
}

impl ShapeSampleContext {
    pub fn new(pi: Point3fi, n: Vec3, ns: Vec3, time: f32) -> ShapeSampleContext {
        ShapeSampleContext { pi, n, ns, time }
    }

    /// At an exact point in space (no normal).
    pub fn at_point(p: Vec3, time: f32) -> ShapeSampleContext {
        ShapeSampleContext {
            pi: Point3fi::exact(p),
            time,
            ..Default::default()
        }
    }

    pub fn from_surface(si: &SurfaceInteraction) -> ShapeSampleContext {
        ShapeSampleContext {
            pi: si.pi,
            n: si.n,
            ns: si.shading.n,
            time: si.time,
        }
    }

    pub fn from_medium(intr: &Interaction) -> ShapeSampleContext {
        ShapeSampleContext {
            pi: intr.pi,
            n: Vec3::ZERO,
            ns: Vec3::ZERO,
            time: intr.time,
        }
    }

    #[inline]
    pub fn p(&self) -> Vec3 {
        self.pi.mid()
    }

    pub fn offset_ray_origin(&self, w: Vec3) -> Vec3 {
        offset_ray_origin(&self.pi, self.n, w)
    }

    pub fn offset_ray_origin_to(&self, pt: Vec3) -> Vec3 {
        self.offset_ray_origin(pt - self.p())
    }

    /// A ray leaving the reference point in direction `w` (no medium: it is
    /// only traced against the shape).
    pub fn spawn_ray(&self, w: Vec3) -> Ray {
        Ray::with_time(self.offset_ray_origin(w), w, self.time, Default::default())
    }
}

/// A ray–shape hit: the surface interaction and the ray parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShapeIntersection {
    pub intr: SurfaceInteraction,
    pub t_hit: f32,
}

/// One of pbrt-v4's shapes. Cloning is cheap (shared geometry).
#[derive(Clone, Debug)]
pub enum Shape {
    Sphere(Arc<Sphere>),
    Cylinder(Arc<Cylinder>),
    Disk(Arc<Disk>),
    Triangle(Triangle),
    BilinearPatch(BilinearPatch),
    Curve(curve::Curve),
}

macro_rules! dispatch {
    ($self:expr, $s:ident => $body:expr) => {
        match $self {
            Shape::Sphere($s) => $body,
            Shape::Cylinder($s) => $body,
            Shape::Disk($s) => $body,
            Shape::Triangle($s) => $body,
            Shape::BilinearPatch($s) => $body,
            Shape::Curve($s) => $body,
        }
    };
}

impl Shape {
    /// The rendering-space bounding box.
    pub fn bounds(&self) -> Bounds3f {
        dispatch!(self, s => s.bounds())
    }

    /// A cone holding every surface normal.
    pub fn normal_bounds(&self) -> DirectionCone {
        dispatch!(self, s => s.normal_bounds())
    }

    /// Surface area in rendering space.
    pub fn area(&self) -> f32 {
        dispatch!(self, s => s.area())
    }

    /// The first hit along `ray` with `0 < t < t_max`.
    #[inline]
    pub fn intersect(&self, ray: &Ray, t_max: f32) -> Option<ShapeIntersection> {
        dispatch!(self, s => s.intersect(ray, t_max))
    }

    /// Whether `ray` hits the shape with `0 < t < t_max`.
    #[inline]
    pub fn intersect_p(&self, ray: &Ray, t_max: f32) -> bool {
        dispatch!(self, s => s.intersect_p(ray, t_max))
    }

    /// A point on the surface from `u ∈ [0,1)²`, with its density per unit
    /// area.
    pub fn sample(&self, u: Vec2) -> Option<ShapeSample> {
        dispatch!(self, s => s.sample(u))
    }

    /// The area density [`Shape::sample`] gives the point `intr` (a point
    /// on the surface).
    pub fn pdf(&self, intr: &Interaction) -> f32 {
        dispatch!(self, s => s.pdf(intr))
    }

    /// A point on the surface as seen from `ctx`, with its density per unit
    /// solid angle at `ctx`.
    pub fn sample_from(&self, ctx: &ShapeSampleContext, u: Vec2) -> Option<ShapeSample> {
        dispatch!(self, s => s.sample_from(ctx, u))
    }

    /// The solid-angle density [`Shape::sample_from`] gives direction `wi`
    /// (unit) at `ctx`; 0 when the ray from `ctx` along `wi` misses.
    pub fn pdf_from(&self, ctx: &ShapeSampleContext, wi: Vec3) -> f32 {
        dispatch!(self, s => s.pdf_from(ctx, wi))
    }
}

// ---------------------------------------------------------------------------
// Helpers shared by the shapes

/// Converts an area sample to a solid-angle one at `ctx` (density times
/// distance² over |cos θ| at the sampled point); `None` when the point is
/// the reference point or seen exactly edge-on.
pub(crate) fn area_sample_to_solid_angle(
    ss: Option<ShapeSample>,
    ctx: &ShapeSampleContext,
) -> Option<ShapeSample> {
    let mut ss = ss?;
    ss.intr.time = ctx.time;
    let wi = ss.intr.p() - ctx.p();
    if wi.length_squared() == 0.0 {
        return None;
    }
    let wi = wi.normalize();
    ss.pdf /= ss.intr.n.dot(-wi).abs() / ctx.p().distance_squared(ss.intr.p());
    if ss.pdf.is_infinite() {
        return None;
    }
    Some(ss)
}

/// The solid-angle density at `ctx` of a shape sampled by area with density
/// `area_pdf` at the first point the ray along `wi` hits (0 on a miss).
pub(crate) fn solid_angle_pdf_by_intersection(
    isect: Option<ShapeIntersection>,
    ctx: &ShapeSampleContext,
    wi: Vec3,
    area_pdf: impl FnOnce(&SurfaceInteraction) -> f32,
) -> f32 {
    let Some(isect) = isect else {
        return 0.0;
    };
    let pdf = area_pdf(&isect.intr)
        / (isect.intr.n.dot(-wi).abs() / ctx.p().distance_squared(isect.intr.p()));
    if pdf.is_infinite() {
        0.0
    } else {
        pdf
    }
}

// ---------------------------------------------------------------------------
// Alpha

/// A shape's `alpha` cut-out, as pbrt-v4 keeps it with the primitive: none
/// (opaque), a constant below 1, or a float texture by name (resolved to
/// the scene's texture when its primitives are made, `render::scene`).
#[derive(Clone, Debug, PartialEq)]
pub enum ShapeAlpha {
    Opaque,
    Constant(f32),
    Texture(String),
}

impl ShapeAlpha {
    /// A constant alpha of 0 or less: every hit is ignored, so the shape
    /// might as well not be there.
    pub fn is_invisible(&self) -> bool {
        matches!(self, ShapeAlpha::Constant(a) if *a <= 0.0)
    }
}

/// pbrt-v4's stochastic alpha test for a hit with alpha `a` by the ray
/// `(o, d)`: whether to ignore the hit (always for `a <= 0`, never for
/// `a >= 1`, else when a hash of the ray exceeds `a`).
pub fn alpha_ignores_hit(a: f32, o: Vec3, d: Vec3) -> bool {
    if a >= 1.0 {
        return false;
    }
    let u = if a <= 0.0 {
        1.0
    } else {
        crate::util::hash::hash_float(&(o.to_array(), d.to_array()))
    };
    u > a
}

/// Reads `alpha` as pbrt-v4's scene code does: a `texture` parameter names
/// a float texture (checked with `textures` when given), else a `float`
/// below 1 is a constant, else the shape is opaque.
pub fn read_alpha(
    params: &ParameterDictionary,
    loc: &FileLoc,
    textures: Option<&dyn FloatTextures>,
) -> Result<ShapeAlpha> {
    if let Some(name) = params.get_texture("alpha")? {
        if let Some(t) = textures {
            if !t.has(&name) {
                return Err(SceneError::at(
                    loc,
                    format!(
                        "{}: couldn't find float texture for \"alpha\" parameter.",
                        name
                    ),
                ));
            }
        }
        return Ok(ShapeAlpha::Texture(name));
    }
    let a = params.get_one_float("alpha", 1.0)?;
    Ok(if a < 1.0 {
        ShapeAlpha::Constant(a)
    } else {
        ShapeAlpha::Opaque
    })
}

// ---------------------------------------------------------------------------
// Creation

/// The float textures of the scene, as shape creation needs them (the
/// `plymesh` displacement and the `alpha` check). The texture layer
/// implements it; without it a `displacement` texture cannot be applied.
pub trait FloatTextures: Sync {
    /// Whether a float texture of this name is defined.
    fn has(&self, name: &str) -> bool;
    /// The texture's value at a mesh vertex: its position and normal in the
    /// mesh's object space (as pbrt-v4 passes them to displacement) and uv.
    fn evaluate(&self, name: &str, p: Vec3, n: Vec3, uv: Vec2) -> f32;
}

/// What shape creation needs beyond the shape's own parameters.
#[derive(Clone, Copy, Default)]
pub struct ShapeOptions<'a> {
    /// The directory relative file names are resolved against.
    pub search_dir: Option<&'a std::path::Path>,
    /// `--displacement-edge-scale` (the `plymesh` `edgelength` multiplier);
    /// 0 is read as 1.
    pub displacement_edge_scale: f32,
    pub textures: Option<&'a dyn FloatTextures>,
}

impl ShapeOptions<'_> {
    fn resolve(&self, name: &str) -> PathBuf {
        crate::util::file::resolve_filename(self.search_dir, name)
    }

    fn edge_scale(&self) -> f32 {
        if self.displacement_edge_scale == 0.0 {
            1.0
        } else {
            self.displacement_edge_scale
        }
    }
}

/// The shapes made from one `Shape` directive, with its alpha.
#[derive(Clone, Debug)]
pub struct CreatedShapes {
    pub shapes: Vec<Shape>,
    pub alpha: ShapeAlpha,
}

/// pbrt-v4 `Shape::Create` plus the scene's alpha lookup: the shapes of a
/// `Shape "name"` directive in rendering space. Non-fatal problems (count
/// mismatches, discarded arrays) go to `reporter` as pbrt-v4's `Error`s;
/// an unknown shape, a shape that yields nothing (`unable to create
/// shape`), an unreadable file or a missing texture is fatal. Parameters
/// are consumed as they are read, so the caller's `report_unused` names
/// any left.
pub fn create_shapes(
    name: &str,
    params: &ParameterDictionary,
    render_from_object: &Arc<Transform>,
    reverse_orientation: bool,
    loc: &FileLoc,
    opts: &ShapeOptions<'_>,
    reporter: &mut Reporter,
) -> Result<CreatedShapes> {
    let shapes = match name {
        "sphere" => vec![Shape::Sphere(Arc::new(sphere::create(
            params,
            render_from_object,
            reverse_orientation,
        )?))],
        "cylinder" => {
            vec![Shape::Cylinder(Arc::new(cylinder::create(
                params,
                render_from_object,
                reverse_orientation,
            )?))]
        }
        "disk" => vec![Shape::Disk(Arc::new(disk::create(
            params,
            render_from_object,
            reverse_orientation,
        )?))],
        "trianglemesh" => {
            match triangle::create_mesh(
                params,
                render_from_object,
                reverse_orientation,
                loc,
                reporter,
            )? {
                Some(mesh) => triangle::triangles(&mesh),
                None => Vec::new(),
            }
        }
        "bilinearmesh" => {
            let image = |f: &str| opts.resolve(f);
            match bilinear::create_mesh(
                params,
                render_from_object,
                reverse_orientation,
                loc,
                &image,
                reporter,
            )? {
                Some(mesh) => bilinear::patches(&mesh),
                None => Vec::new(),
            }
        }
        "plymesh" => plymesh::create(
            params,
            render_from_object,
            reverse_orientation,
            loc,
            opts,
            reporter,
        )?,
        "curve" => curve::create(
            params,
            render_from_object,
            reverse_orientation,
            loc,
            reporter,
        )?
        .into_iter()
        .map(Shape::Curve)
        .collect(),
        "loopsubdiv" => {
            let m = loopsubdiv::create(params, loc)?;
            let indices = m.triangles.iter().flatten().copied().collect();
            let mesh = TriangleMesh::new(
                render_from_object,
                reverse_orientation,
                indices,
                m.positions,
                Vec::new(),
                m.normals,
                Vec::new(),
                Vec::new(),
            );
            triangle::triangles(&Arc::new(mesh))
        }
        _ => {
            return Err(SceneError::at(
                loc,
                format!("{}: shape type unknown.", name),
            ))
        }
    };
    if shapes.is_empty() {
        return Err(SceneError::at(
            loc,
            format!("{}: unable to create shape.", name),
        ));
    }
    let alpha = read_alpha(params, loc, opts.textures)?;
    Ok(CreatedShapes { shapes, alpha })
}
