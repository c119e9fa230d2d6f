//! Integrators (book chapters 13 and 14; pbrt-v4 `cpu/integrators.{h,cpp}`):
//! `path`, `simplepath`, `ambientocclusion`, `randomwalk` and `volpath`
//! behind the [`Integrator`] enum, and what they share: tracing against the
//! scene, the BSDF at a hit (`GetBSDF`), emitted radiance, shadow rays.
//!
//! Every integrator estimates radiance along one camera ray from one
//! sampler stream (`li`); the render loop (`render::render`) owns the
//! pixels, waves and threads. The sample dimensions each integrator draws,
//! and their order, are pbrt-v4's, so that with the same sampler and seed
//! the sample patterns are the same as pbrt-v4's.

mod ao;
mod path;
mod randomwalk;
mod simplepath;
mod volpath;

use std::sync::atomic::{AtomicU64, Ordering};

use glam::{Vec2, Vec3};

use crate::bxdfs::BSDF;
use crate::film::VisibleSurface;
use crate::geometry::interaction::{Interaction, SurfaceInteraction};
use crate::geometry::{Ray, RayDifferential};
use crate::lights::{Light, LightSampleContext};
use crate::lightsamplers::LightSampler;
use crate::render::scene::RenderScene;
use crate::samplers::Sampler;
use crate::scene::description::SceneEntity;
use crate::scene::{Result, SceneError};
use crate::spectrum::{SampledSpectrum, SampledWavelengths, Spectrum};
use crate::util::error::Reporter;

pub use ao::AmbientOcclusionIntegrator;
pub use path::PathIntegrator;
pub use randomwalk::RandomWalkIntegrator;
pub use simplepath::SimplePathIntegrator;
pub use volpath::VolPathIntegrator;

pub use crate::geometry::SHADOW_EPSILON;

/// Integrators of later issues, with the issue that adds them.
const LATER: &[(&str, &str)] = &[
    ("bdpt", "bidirectional path tracing"),
    ("mlt", "Metropolis light transport"),
    ("sppm", "stochastic progressive photon mapping"),
    ("lightpath", "light path tracing"),
    ("simplevolpath", "participating media"),
    ("function", "function integration"),
];

/// Counters of one thread, summed into [`RenderStats`] when its work ends.
#[derive(Clone, Copy, Debug, Default)]
pub struct Counters {
    pub camera_rays: u64,
    pub intersection_tests: u64,
    pub shadow_tests: u64,
    pub path_vertices: u64,
}

/// The counters `--stats` prints, summed over threads.
#[derive(Debug, Default)]
pub struct RenderStats {
    pub camera_rays: AtomicU64,
    pub intersection_tests: AtomicU64,
    pub shadow_tests: AtomicU64,
    pub path_vertices: AtomicU64,
}

impl RenderStats {
    pub fn add(&self, c: &Counters) {
        self.camera_rays.fetch_add(c.camera_rays, Ordering::Relaxed);
        self.intersection_tests.fetch_add(c.intersection_tests, Ordering::Relaxed);
        self.shadow_tests.fetch_add(c.shadow_tests, Ordering::Relaxed);
        self.path_vertices.fetch_add(c.path_vertices, Ordering::Relaxed);
    }

    pub fn get(&self) -> Counters {
        Counters {
            camera_rays: self.camera_rays.load(Ordering::Relaxed),
            intersection_tests: self.intersection_tests.load(Ordering::Relaxed),
            shadow_tests: self.shadow_tests.load(Ordering::Relaxed),
            path_vertices: self.path_vertices.load(Ordering::Relaxed),
        }
    }
}

/// What one thread brings to radiance estimation: its sampler and counters.
pub struct ThreadCtx {
    pub sampler: Sampler,
    pub counters: Counters,
}

/// One of the integrators.
#[derive(Clone, Debug)]
pub enum Integrator {
    Path(PathIntegrator),
    SimplePath(SimplePathIntegrator),
    AmbientOcclusion(AmbientOcclusionIntegrator),
    RandomWalk(RandomWalkIntegrator),
    VolPath(VolPathIntegrator),
}

impl Integrator {
    /// pbrt-v4 `Integrator::Create`: the `Integrator` directive's integrator
    /// over the scene's lights. `illuminant` is the film colour space's
    /// illuminant (ambient occlusion's).
    pub fn create(
        entity: &SceneEntity,
        lights: &[Light],
        illuminant: &Spectrum,
        reporter: &mut Reporter,
    ) -> Result<Integrator> {
        let p = &entity.parameters;
        let loc = entity.loc.as_ref();
        let light_sampler = |name: &str, reporter: &mut Reporter| LightSampler::create(name, lights, loc, reporter);
        let integrator = match entity.name.as_str() {
            "path" => {
                let max_depth = p.get_one_int("maxdepth", 5)?;
                let ls = p.get_one_string("lightsampler", "bvh")?;
                let regularize = p.get_one_bool("regularize", false)?;
                Integrator::Path(PathIntegrator { max_depth, light_sampler: light_sampler(&ls, reporter)?, regularize })
            }
            "volpath" => {
                let max_depth = p.get_one_int("maxdepth", 5)?;
                let ls = p.get_one_string("lightsampler", "bvh")?;
                let regularize = p.get_one_bool("regularize", false)?;
                Integrator::VolPath(VolPathIntegrator { max_depth, light_sampler: light_sampler(&ls, reporter)?, regularize })
            }
            "simplepath" => {
                let max_depth = p.get_one_int("maxdepth", 5)?;
                let sample_lights = p.get_one_bool("samplelights", true)?;
                let sample_bsdf = p.get_one_bool("samplebsdf", true)?;
                Integrator::SimplePath(SimplePathIntegrator {
                    max_depth,
                    sample_lights,
                    sample_bsdf,
                    light_sampler: light_sampler("uniform", reporter)?,
                })
            }
            "ambientocclusion" => {
                let cos_sample = p.get_one_bool("cossample", true)?;
                let max_distance = p.get_one_float("maxdistance", f32::INFINITY)?;
                Integrator::AmbientOcclusion(AmbientOcclusionIntegrator::new(cos_sample, max_distance, illuminant.clone()))
            }
            "randomwalk" => Integrator::RandomWalk(RandomWalkIntegrator { max_depth: p.get_one_int("maxdepth", 5)? }),
            name => {
                if let Some((_, what)) = LATER.iter().find(|(n, _)| *n == name) {
                    return Err(SceneError::new(
                        loc,
                        format!("{}: integrator not yet supported by pbrt-rs (it comes with {}).", name, what),
                    ));
                }
                return Err(SceneError::new(loc, format!("{}: integrator type unknown.", name)));
            }
        };
        p.report_unused()?;
        Ok(integrator)
    }

    /// The integrator's name as in the scene file.
    pub fn name(&self) -> &'static str {
        match self {
            Integrator::Path(_) => "path",
            Integrator::SimplePath(_) => "simplepath",
            Integrator::AmbientOcclusion(_) => "ambientocclusion",
            Integrator::RandomWalk(_) => "randomwalk",
            Integrator::VolPath(_) => "volpath",
        }
    }

    /// The radiance arriving along `ray` (pbrt-v4 `RayIntegrator::Li`).
    /// `visible`, when given, receives the first visible surface (gbuffer
    /// films).
    pub fn li(
        &self,
        scene: &RenderScene,
        ray: RayDifferential,
        lambda: &mut SampledWavelengths,
        ctx: &mut ThreadCtx,
        visible: Option<&mut Option<VisibleSurface>>,
    ) -> SampledSpectrum {
        match self {
            Integrator::Path(i) => i.li(scene, ray, lambda, ctx, visible),
            Integrator::SimplePath(i) => i.li(scene, ray, lambda, ctx),
            Integrator::AmbientOcclusion(i) => i.li(scene, ray, lambda, ctx),
            Integrator::RandomWalk(i) => i.li(scene, ray, lambda, ctx, 0),
            Integrator::VolPath(i) => i.li(scene, ray, lambda, ctx, visible),
        }
    }
}

// ---------------------------------------------------------------------------
// What the integrators share

/// pbrt-v4's 16 fixed samples for estimating a BSDF's albedo at the first
/// hit (`PathIntegrator::Li`, `ucRho` and `uRho`).
#[allow(clippy::excessive_precision)]
const RHO_UC: [f32; 16] = [
    0.75741637, 0.37870818, 0.7083487, 0.18935409, 0.9149363, 0.35417435, 0.5990858, 0.09467703, 0.8578725,
    0.45746812, 0.686759, 0.17708716, 0.9674518, 0.2995429, 0.5083201, 0.047338516,
];
#[allow(clippy::excessive_precision)]
const RHO_U: [Vec2; 16] = [
    Vec2::new(0.855985, 0.570367),
    Vec2::new(0.381823, 0.851844),
    Vec2::new(0.285328, 0.764262),
    Vec2::new(0.733380, 0.114073),
    Vec2::new(0.542663, 0.344465),
    Vec2::new(0.127274, 0.414848),
    Vec2::new(0.964700, 0.947162),
    Vec2::new(0.594089, 0.643463),
    Vec2::new(0.095109, 0.170369),
    Vec2::new(0.825444, 0.263359),
    Vec2::new(0.429467, 0.454469),
    Vec2::new(0.244460, 0.816459),
    Vec2::new(0.756135, 0.731258),
    Vec2::new(0.516165, 0.152852),
    Vec2::new(0.180888, 0.214174),
    Vec2::new(0.898579, 0.503897),
];

/// The albedo estimate pbrt-v4 stores in the visible surface.
fn first_hit_albedo(bsdf: &BSDF, wo: Vec3) -> SampledSpectrum {
    bsdf.rho_hd(wo, &RHO_UC, &RHO_U)
}

/// The closest hit along `ray`, counted.
#[inline]
fn intersect(scene: &RenderScene, ray: &Ray, t_max: f32, c: &mut Counters) -> Option<crate::render::primitives::SceneIntersection> {
    c.intersection_tests += 1;
    scene.aggregate.intersect(ray, t_max)
}

/// Whether nothing blocks the segment between two points (pbrt-v4
/// `Integrator::Unoccluded`), counted.
#[inline]
fn unoccluded(scene: &RenderScene, from: &SurfaceInteraction, to: &Interaction, c: &mut Counters) -> bool {
    c.shadow_tests += 1;
    let r = from.spawn_ray_to_interaction(to);
    !scene.aggregate.intersect_p(&r, 1.0 - SHADOW_EPSILON)
}

/// Radiance emitted by the surface at a hit towards `w` (pbrt-v4
/// `SurfaceInteraction::Le`).
#[inline]
fn surface_le(scene: &RenderScene, si: &SurfaceInteraction, w: Vec3, lambda: &SampledWavelengths) -> SampledSpectrum {
    match si.area_light {
        Some(l) => scene.lights[l as usize].l(si.p(), si.n, si.uv, w, lambda),
        None => SampledSpectrum::splat(0.0),
    }
}

/// The BSDF at a hit (pbrt-v4 `SurfaceInteraction::GetBSDF`): screen-space
/// differentials, mix materials resolved, bump or normal mapping, and
/// `--force-diffuse`. `None` for an `interface` surface (the ray passes).
fn get_bsdf(
    scene: &RenderScene,
    si: &mut SurfaceInteraction,
    ray: &RayDifferential,
    lambda: &mut SampledWavelengths,
    sampler: &mut Sampler,
) -> Option<BSDF> {
    let spp = sampler.samples_per_pixel();
    let camera = &scene.camera;
    si.compute_differentials(ray, scene.options.disable_texture_filtering, |p, n, time| {
        camera.approximate_dp_dxy(p, n, time, spp)
    });
    let id = scene.materials.resolve(si.material?, si)?;
    let bsdf = scene.materials.bsdf(id, si, lambda, false)?;
    if scene.options.force_diffuse {
        let uc = sampler.get_1d();
        let u = sampler.get_2d();
        return Some(bsdf.to_diffuse(si.wo, uc, Vec2::from(u)));
    }
    Some(bsdf)
}

/// The ray that continues a path after scattering by `bs` at `si`.
fn spawn_after_scatter(si: &SurfaceInteraction, ray: &RayDifferential, bs: &crate::bxdfs::BSDFSample) -> RayDifferential {
    let spec = bs.flags.is_specular();
    let refl = spec && bs.flags.is_reflective() && !bs.flags.is_transmissive();
    let trans = spec && bs.flags.is_transmissive() && !bs.flags.is_reflective();
    si.spawn_ray_scattered(ray, bs.wi, refl, trans, bs.eta)
}

/// The light sampling context at a surface hit, nudged to the side the
/// BSDF scatters to (pbrt-v4 `PathIntegrator::SampleLd`'s first lines).
fn light_context(si: &SurfaceInteraction, bsdf: &BSDF) -> LightSampleContext {
    let mut ctx = LightSampleContext::from_si(si);
    let flags = bsdf.flags();
    if flags.is_reflective() && !flags.is_transmissive() {
        ctx.pi = crate::geometry::Point3fi::exact(si.offset_ray_origin(si.wo));
    } else if flags.is_transmissive() && !flags.is_reflective() {
        ctx.pi = crate::geometry::Point3fi::exact(si.offset_ray_origin(-si.wo));
    }
    ctx
}

/// The light-sampling step of next-event estimation at a surface hit
/// (pbrt-v4 `SampleLd`'s first half): a light chosen by `sampler` from the
/// nudged context (one 1D sample), a point on it (one 2D sample, drawn
/// even when no light is chosen, as pbrt-v4 does), and the probability of
/// choosing that light. `None` when nothing useful was sampled.
fn sample_light<'a>(
    scene: &'a RenderScene,
    sampler: &LightSampler,
    si: &SurfaceInteraction,
    bsdf: &BSDF,
    lambda: &SampledWavelengths,
    ctx: &mut ThreadCtx,
) -> Option<(&'a Light, crate::lights::LightLiSample, f32)> {
    let lctx = light_context(si, bsdf);
    let u = ctx.sampler.get_1d();
    let sampled = sampler.sample(&lctx, u);
    let u_light = ctx.sampler.get_2d();
    let sampled = sampled?;
    let light = &scene.lights[sampled.light as usize];
    let ls = light.sample_li(&lctx, u_light.into(), lambda, true)?;
    (ls.l.is_nonzero() && ls.pdf > 0.0).then_some((light, ls, sampled.p))
}

/// The visible surface a gbuffer film records at the first hit.
fn visible_surface(si: &SurfaceInteraction, bsdf: &BSDF) -> VisibleSurface {
    VisibleSurface::new(si, first_hit_albedo(bsdf, si.wo))
}
