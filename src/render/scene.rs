//! Render objects from a parsed scene (pbrt-v4 `BasicScene`'s `Create*`
//! functions and `cpu/render.cpp RenderCPU`): filter, film, camera,
//! sampler, textures, materials, lights, the primitives and their
//! accelerators, and the integrator, in pbrt-v4's order, so that the first
//! error reported is the one pbrt-v4 would stop at.
//!
//! Participating media are a later issue: a scene that defines a medium
//! fails here with an error at its `MakeNamedMedium`.

use std::path::Path;
use std::sync::Arc;

use glam::{Vec2, Vec3};

use crate::accel::instance::{Instance, InstancePlacement, Prototype};
use crate::accel::{source_bounds, Accelerator, BvhLayout, InstanceSource};
use crate::cameras::{Camera, CameraFilm};
use crate::film::Film;
use crate::filters::Filter;
use crate::integrators::Integrator;
use crate::lights::{create_area_light, create_light, Light, LightType};
use crate::materials::{create_materials, Materials};
use crate::samplers::Sampler;
use crate::scene::description::{
    AnimatedShapeSceneEntity, InstanceTransform, MaterialRef, SceneDescription, ShapeSceneEntity,
};
use crate::scene::options::PbrtOptions;
use crate::scene::{Result, SceneError};
use crate::shapes::{create_shapes, FloatTextures, ShapeAlpha, ShapeOptions};
use crate::spectrum::Spectrum;
use crate::textures::{create_textures, FloatTexture, NamedTextures, TextureEvalContext};
use crate::util::error::{FileLoc, Reporter};
use crate::util::transform::Transform;

use super::primitives::{Aggregate, PrimAttributes, Primitive, Primitives, NO_LIGHT};

/// Everything the integrators read while rendering.
#[derive(Debug)]
pub struct RenderScene {
    pub aggregate: Aggregate,
    pub lights: Vec<Light>,
    /// Indices of the infinite lights in `lights`.
    pub infinite_lights: Vec<u32>,
    pub materials: Materials,
    pub camera: Camera,
    pub film: Film,
    pub options: PbrtOptions,
}

/// A scene ready to render: the render objects, the sampler prototype each
/// thread clones, and the integrator.
#[derive(Debug)]
pub struct CreatedScene {
    pub scene: RenderScene,
    pub sampler: Sampler,
    pub integrator: Integrator,
}

/// Plymesh displacement textures evaluated at mesh vertices.
struct DisplacementTextures<'a>(&'a NamedTextures);

impl FloatTextures for DisplacementTextures<'_> {
    fn has(&self, name: &str) -> bool {
        self.0.float.contains_key(name)
    }

    fn evaluate(&self, name: &str, p: Vec3, n: Vec3, uv: Vec2) -> f32 {
        let ctx = TextureEvalContext { p, n, uv, ..Default::default() };
        self.0.float.get(name).map(|t| t.evaluate(&ctx)).unwrap_or(0.0)
    }
}

/// The first medium of the scene, refused until media land.
fn refuse_media(desc: &SceneDescription) -> Result<()> {
    if let Some((name, m)) = desc.media.iter().next() {
        return Err(SceneError::at(
            &m.loc,
            format!(
                "MakeNamedMedium \"{}\": participating media are not supported by this build of pbrt-rs yet \
                 (they come with the volumetric rendering work).",
                name
            ),
        ));
    }
    Ok(())
}

/// pbrt-v4's exposure time from the camera's shutter parameters
/// (`BasicScene::SetOptions`).
fn exposure_time(desc: &SceneDescription) -> Result<f32> {
    let p = &desc.camera.parameters;
    let open = p.get_one_float("shutteropen", 0.0)?;
    let close = p.get_one_float("shutterclose", 1.0)?;
    let t = close - open;
    if t <= 0.0 {
        return Err(SceneError::new(
            desc.camera.loc.as_ref(),
            "The specified camera shutter times imply that the shutter does not open.  A black image will result.",
        ));
    }
    Ok(t)
}

/// Creates every render object of `desc`.
pub fn create_scene(desc: &SceneDescription, reporter: &mut Reporter) -> Result<CreatedScene> {
    let options = desc.options.clone();
    let search_dir = desc.search_directory.as_deref();
    refuse_media(desc)?;

    let filter = Filter::create(&desc.filter.name, &desc.filter.parameters, desc.filter.loc.as_ref(), reporter)?;
    let exposure = exposure_time(desc)?;
    let film = Film::create(&desc.film, exposure, &desc.camera.camera_transform, filter, &options, reporter)?;
    let camera_film = CameraFilm {
        full_resolution: film.full_resolution(),
        diagonal: film.diagonal(),
        fullscreen: options.fullscreen,
        disable_pixel_jitter: options.disable_pixel_jitter,
    };
    let camera = crate::cameras::create(&desc.camera, &camera_film, Default::default(), search_dir, reporter)?;
    let sampler = Sampler::from_entity(&desc.sampler, film.full_resolution(), &options, reporter)?;

    let textures = create_textures(desc, reporter)?;
    let mut lights = Vec::with_capacity(desc.lights.len());
    for l in &desc.lights {
        lights.push(create_light(l, &desc.camera.camera_transform, search_dir, Default::default(), reporter)?);
    }
    let materials = create_materials(desc, &textures, reporter)?;
    let builder = PrimitiveBuilder { desc, textures: &textures, materials: &materials, search_dir, options: &options };
    let aggregate = builder.aggregate(&mut lights, reporter)?;

    let bounds = aggregate.bounds();
    for l in &mut lights {
        l.preprocess(&bounds);
    }
    let infinite_lights =
        (0..lights.len() as u32).filter(|&i| lights[i as usize].light_type() == LightType::Infinite).collect();
    let illuminant = Spectrum::DenselySampled(
        (*crate::color::colorspace::RgbColorSpace::named(desc.film_color_space).illuminant).clone(),
    );
    let integrator = Integrator::create(&desc.integrator, &lights, &illuminant, reporter)?;
    Ok(CreatedScene {
        scene: RenderScene { aggregate, lights, infinite_lights, materials, camera, film, options },
        sampler,
        integrator,
    })
}

/// Turns shape entities into primitives.
struct PrimitiveBuilder<'a> {
    desc: &'a SceneDescription,
    textures: &'a NamedTextures,
    materials: &'a Materials,
    search_dir: Option<&'a Path>,
    options: &'a PbrtOptions,
}

impl PrimitiveBuilder<'_> {
    fn material(&self, m: &MaterialRef, loc: &FileLoc) -> Result<Option<u32>> {
        let id = match m {
            MaterialRef::Index(i) => self.materials.anonymous.get(*i).copied(),
            MaterialRef::Named(n) => self.materials.named.get(&**n).copied(),
        };
        let id = id.ok_or_else(|| {
            let name = match m {
                MaterialRef::Named(n) => n.to_string(),
                MaterialRef::Index(i) => format!("#{}", i),
            };
            SceneError::at(loc, format!("{}: no named material defined.", name))
        })?;
        Ok((!self.materials.is_interface(id)).then_some(id))
    }

    fn alpha(&self, a: &ShapeAlpha, loc: &FileLoc) -> Result<Option<Arc<FloatTexture>>> {
        Ok(match a {
            ShapeAlpha::Opaque => None,
            ShapeAlpha::Constant(v) => Some(Arc::new(FloatTexture::Constant(*v))),
            ShapeAlpha::Texture(name) => Some(self.textures.float.get(name).cloned().ok_or_else(|| {
                SceneError::at(loc, format!("{}: couldn't find float texture for \"alpha\" parameter.", name))
            })?),
        })
    }

    /// The primitives of one shape entity, appended to `out`; area lights
    /// go to `lights` when `lights` is given.
    #[allow(clippy::too_many_arguments)]
    fn add_shape(
        &self,
        name: &str,
        params: &crate::scene::paramdict::ParameterDictionary,
        render_from_object: &Arc<Transform>,
        reverse_orientation: bool,
        material: &MaterialRef,
        light_index: Option<usize>,
        loc: &FileLoc,
        out: &mut Primitives,
        lights: Option<&mut Vec<Light>>,
        reporter: &mut Reporter,
    ) -> Result<()> {
        let created = create_shapes(
            name,
            params,
            render_from_object,
            reverse_orientation,
            loc,
            &ShapeOptions {
                search_dir: self.search_dir,
                displacement_edge_scale: self.options.displacement_edge_scale,
                textures: Some(&DisplacementTextures(self.textures)),
            },
            reporter,
        )?;
        params.report_unused()?;
        let material = self.material(material, loc)?;
        let alpha = self.alpha(&created.alpha, loc)?;
        let attr = out.attributes.len() as u32;
        out.attributes.push(PrimAttributes { material, medium_interface: None, alpha: alpha.clone() });
        let area = match (light_index, lights) {
            (Some(k), Some(lights)) if material.is_some() => Some((&self.desc.area_lights[k], lights)),
            _ => None,
        };
        match area {
            None => out.prims.extend(created.shapes.into_iter().map(|shape| Primitive { shape, attr, area_light: NO_LIGHT })),
            Some((entity, lights)) => {
                for shape in created.shapes {
                    let light = create_area_light(
                        entity,
                        render_from_object,
                        None,
                        shape.clone(),
                        alpha.clone(),
                        self.search_dir,
                        reporter,
                    )?;
                    lights.push(light);
                    out.prims.push(Primitive { shape, attr, area_light: lights.len() as u32 - 1 });
                }
                entity.parameters.report_unused()?;
            }
        }
        Ok(())
    }

    fn add_static(&self, sh: &ShapeSceneEntity, out: &mut Primitives, lights: Option<&mut Vec<Light>>, r: &mut Reporter) -> Result<()> {
        self.add_shape(
            &sh.name,
            &sh.parameters,
            &sh.render_from_object,
            sh.reverse_orientation,
            &sh.material,
            sh.light_index,
            &sh.loc,
            out,
            lights,
            r,
        )
    }

    /// An animated shape: its primitives in object space, placed by its
    /// animated transform.
    fn animated_prototype(&self, sh: &AnimatedShapeSceneEntity, r: &mut Reporter) -> Result<(Primitives, InstancePlacement)> {
        let mut prims = Primitives::default();
        let identity = Arc::new(Transform::default());
        self.add_shape(
            &sh.name,
            &sh.parameters,
            &identity,
            sh.reverse_orientation,
            &sh.material,
            None,
            &sh.loc,
            &mut prims,
            None,
            r,
        )?;
        Ok((prims, InstancePlacement::Animated(Box::new(*sh.render_from_object))))
    }

    fn accelerator(&self, prims: &mut Primitives, reporter: &mut Reporter) -> Result<Option<Accelerator>> {
        if prims.prims.is_empty() {
            return Ok(None);
        }
        let bounds = source_bounds(prims);
        let acc = &self.desc.accelerator;
        let mut accel = Accelerator::create(&acc.name, &bounds, &acc.parameters, BvhLayout::Wide, acc.loc.as_ref(), reporter)?;
        let order = accel.prim_order().to_vec();
        if !order.is_empty() {
            prims.prims = crate::accel::permute(&prims.prims, &order);
            accel.set_identity_order();
        }
        Ok(Some(accel))
    }

    fn aggregate(&self, lights: &mut Vec<Light>, reporter: &mut Reporter) -> Result<Aggregate> {
        let mut prims = Primitives::default();
        for sh in &self.desc.shapes {
            self.add_static(sh, &mut prims, Some(lights), reporter)?;
        }
        let mut instances = InstanceSource { prototypes: Vec::new(), instances: Vec::new() };
        for sh in &self.desc.animated_shapes {
            let (mut p, placement) = self.animated_prototype(sh, reporter)?;
            if let Some(accel) = self.accelerator(&mut p, reporter)? {
                instances.instances.push(Instance { prototype: instances.prototypes.len() as u32, render_from_instance: placement });
                instances.prototypes.push(Prototype { accel, source: p });
            }
        }
        let mut proto_index = std::collections::HashMap::new();
        for inst in &self.desc.instances {
            let def = self
                .desc
                .instance_definitions
                .get(&inst.name)
                .ok_or_else(|| SceneError::at(&inst.loc, format!("{}: object instance not defined", inst.name)))?;
            let proto = match proto_index.get(&inst.name) {
                Some(&i) => i,
                None => {
                    let mut p = Primitives::default();
                    for sh in &def.shapes {
                        self.add_static(sh, &mut p, None, reporter)?;
                    }
                    // Animated shapes inside an instance: pbrt-v4 gives them
                    // their own hierarchy; here they take the definition's
                    // start transform.
                    for sh in &def.animated_shapes {
                        let start = Arc::new(sh.render_from_object.start_transform);
                        self.add_shape(&sh.name, &sh.parameters, &start, sh.reverse_orientation, &sh.material, None, &sh.loc, &mut p, None, reporter)?;
                    }
                    let i = match self.accelerator(&mut p, reporter)? {
                        Some(accel) => {
                            instances.prototypes.push(Prototype { accel, source: p });
                            Some(instances.prototypes.len() as u32 - 1)
                        }
                        None => None,
                    };
                    proto_index.insert(inst.name.clone(), i);
                    i
                }
            };
            let Some(prototype) = proto else { continue };
            let render_from_instance = match &inst.render_from_instance {
                InstanceTransform::Static(t) => InstancePlacement::Static(**t),
                InstanceTransform::Animated(a) => InstancePlacement::Animated(Box::new(**a)),
            };
            instances.instances.push(Instance { prototype, render_from_instance });
        }
        let accel = self.accelerator(&mut prims, reporter)?;
        let instance_accel = if instances.instances.is_empty() {
            None
        } else {
            let bounds = source_bounds(&instances);
            let acc = &self.desc.accelerator;
            let mut a = Accelerator::create(&acc.name, &bounds, &acc.parameters, BvhLayout::Wide, acc.loc.as_ref(), reporter)?;
            let order = a.prim_order().to_vec();
            if !order.is_empty() {
                instances.instances = crate::accel::permute(&instances.instances, &order);
                a.set_identity_order();
            }
            Some(a)
        };
        Ok(Aggregate { prims, accel, instances, instance_accel })
    }
}
