//! The typed scene description the builder produces (pbrt-v4 `scene.h`:
//! `SceneEntity` and friends, and what `BasicScene` receives from the
//! builder). It says what the scene file said, in render space; the render
//! objects are made from it later, as pbrt-v4's `Create` functions do.
//!
//! Equality compares what the scene says and ignores file locations, so a
//! scene and its `--format`ted text build equal descriptions.
//!
//! Sharing (pbrt-v4's `transformCache` and interned strings): transforms are
//! held as `Arc<Transform>` / `Arc<AnimatedTransform>` handed out by the
//! builder's [`TransformCache`](crate::util::transform::TransformCache), so
//! every entity placed with the same CTM points at one heap copy (compare
//! with [`Arc::ptr_eq`] to find shared ones; `==` still compares values).
//! Medium names and `NamedMaterial` names are `Arc<str>`, shared by every
//! shape that uses the same graphics state; the empty string means "no
//! medium" (vacuum), as in pbrt-v4. A shape keeps only render-from-object:
//! [`ShapeSceneEntity::object_from_render`] is its inverse (a [`Transform`]
//! carries both matrices).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::Arc;

use crate::color::NamedColorSpace;
use crate::scene::options::PbrtOptions;
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::FileLoc;
use crate::util::transform::{AnimatedTransform, CameraTransform, Transform};

/// A named entity with its parameters: film, sampler, filter, integrator,
/// accelerator, materials, named materials (name empty, the type is the
/// `"string type"` parameter) and area lights. `loc` is `None` for the
/// defaults the builder makes itself.
#[derive(Clone, Debug, Default)]
pub struct SceneEntity {
    pub name: String,
    pub parameters: ParameterDictionary,
    pub loc: Option<FileLoc>,
}

impl PartialEq for SceneEntity {
    fn eq(&self, o: &Self) -> bool {
        self.name == o.name && self.parameters == o.parameters
    }
}

impl SceneEntity {
    pub fn new(
        name: impl Into<String>,
        parameters: ParameterDictionary,
        loc: Option<FileLoc>,
    ) -> SceneEntity {
        SceneEntity {
            name: name.into(),
            parameters,
            loc,
        }
    }
}

/// An entity placed by the CTM: textures (name is the texture class, e.g.
/// `imagemap`) and media (name is the medium's own name; its kind is the
/// `"string type"` parameter). The transform is render-from-object (shared
/// through the builder's transform cache; only its start is used).
#[derive(Clone, Debug)]
pub struct TransformedSceneEntity {
    pub name: String,
    pub parameters: ParameterDictionary,
    pub loc: FileLoc,
    pub render_from_object: Arc<AnimatedTransform>,
}

impl PartialEq for TransformedSceneEntity {
    fn eq(&self, o: &Self) -> bool {
        self.name == o.name
            && self.parameters == o.parameters
            && self.render_from_object == o.render_from_object
    }
}

pub type TextureSceneEntity = TransformedSceneEntity;
pub type MediumSceneEntity = TransformedSceneEntity;

/// The camera: its parameters, the camera transform (which also fixes the
/// rendering space) and the medium it sits in (the outside medium current at
/// `Camera`; empty for vacuum).
#[derive(Clone, Debug, Default)]
pub struct CameraSceneEntity {
    pub name: String,
    pub parameters: ParameterDictionary,
    pub loc: Option<FileLoc>,
    pub camera_transform: CameraTransform,
    pub medium: String,
}

impl PartialEq for CameraSceneEntity {
    fn eq(&self, o: &Self) -> bool {
        self.name == o.name
            && self.parameters == o.parameters
            && self.camera_transform == o.camera_transform
            && self.medium == o.medium
    }
}

/// Which material a shape uses: an index into [`SceneDescription::materials`]
/// (set by `Material`; 0 is the built-in `diffuse`) or a name given to
/// `NamedMaterial` (resolved when shapes are created; the name is shared by
/// all shapes given it by the same `NamedMaterial`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum MaterialRef {
    Index(usize),
    Named(Arc<str>),
}

/// A shape with a fixed transform. `render_from_object` is shared with every
/// other entity placed by the same CTM (pbrt-v4's `const Transform *`);
/// object-from-render is its inverse, [`ShapeSceneEntity::object_from_render`].
#[derive(Clone, Debug)]
pub struct ShapeSceneEntity {
    pub name: String,
    pub parameters: ParameterDictionary,
    pub loc: FileLoc,
    pub render_from_object: Arc<Transform>,
    pub reverse_orientation: bool,
    pub material: MaterialRef,
    /// Index into [`SceneDescription::area_lights`].
    pub light_index: Option<usize>,
    /// Medium names; empty for none.
    pub inside_medium: Arc<str>,
    pub outside_medium: Arc<str>,
}

impl ShapeSceneEntity {
    /// Object-from-render: the inverse of `render_from_object` (the same two
    /// matrices, swapped; no arithmetic).
    pub fn object_from_render(&self) -> Transform {
        self.render_from_object.inverse()
    }
}

impl PartialEq for ShapeSceneEntity {
    fn eq(&self, o: &Self) -> bool {
        self.name == o.name
            && self.parameters == o.parameters
            && self.render_from_object == o.render_from_object
            && self.reverse_orientation == o.reverse_orientation
            && self.material == o.material
            && self.light_index == o.light_index
            && self.inside_medium == o.inside_medium
            && self.outside_medium == o.outside_medium
    }
}

/// A shape whose CTM differed between the two transform times.
#[derive(Clone, Debug)]
pub struct AnimatedShapeSceneEntity {
    pub name: String,
    pub parameters: ParameterDictionary,
    pub loc: FileLoc,
    pub render_from_object: Arc<AnimatedTransform>,
    pub reverse_orientation: bool,
    pub material: MaterialRef,
    pub light_index: Option<usize>,
    pub inside_medium: Arc<str>,
    pub outside_medium: Arc<str>,
}

impl PartialEq for AnimatedShapeSceneEntity {
    fn eq(&self, o: &Self) -> bool {
        self.name == o.name
            && self.parameters == o.parameters
            && self.render_from_object == o.render_from_object
            && self.reverse_orientation == o.reverse_orientation
            && self.material == o.material
            && self.light_index == o.light_index
            && self.inside_medium == o.inside_medium
            && self.outside_medium == o.outside_medium
    }
}

/// A `LightSource`: render-from-light (only its start transform is used;
/// an animated one was warned about) and the medium it sits in (empty for
/// none).
#[derive(Clone, Debug)]
pub struct LightSceneEntity {
    pub name: String,
    pub parameters: ParameterDictionary,
    pub loc: FileLoc,
    pub render_from_light: Arc<AnimatedTransform>,
    pub medium: Arc<str>,
}

impl PartialEq for LightSceneEntity {
    fn eq(&self, o: &Self) -> bool {
        self.name == o.name
            && self.parameters == o.parameters
            && self.render_from_light == o.render_from_light
            && self.medium == o.medium
    }
}

/// An `ObjectBegin`/`ObjectEnd` block: its shapes, in object space
/// (the transforms are render-from-object with the CTM inside the block).
#[derive(Clone, Debug)]
pub struct InstanceDefinitionSceneEntity {
    pub name: String,
    pub loc: FileLoc,
    pub shapes: Vec<ShapeSceneEntity>,
    pub animated_shapes: Vec<AnimatedShapeSceneEntity>,
}

impl PartialEq for InstanceDefinitionSceneEntity {
    fn eq(&self, o: &Self) -> bool {
        self.name == o.name && self.shapes == o.shapes && self.animated_shapes == o.animated_shapes
    }
}

/// Where an `ObjectInstance` puts its definition: render-from-instance,
/// fixed or animated (shared through the builder's transform cache).
#[derive(Clone, Debug, PartialEq)]
pub enum InstanceTransform {
    Static(Arc<Transform>),
    Animated(Arc<AnimatedTransform>),
}

/// An `ObjectInstance` use (the definition is checked to exist when the
/// scene is created).
#[derive(Clone, Debug)]
pub struct InstanceSceneEntity {
    pub name: String,
    pub loc: FileLoc,
    pub render_from_instance: InstanceTransform,
}

impl PartialEq for InstanceSceneEntity {
    fn eq(&self, o: &Self) -> bool {
        self.name == o.name && self.render_from_instance == o.render_from_instance
    }
}

/// Everything a scene file describes, after pbrt-v4's builder semantics.
/// Orders are pbrt-v4's: shapes merged from `Import`ed files come before the
/// importing file's own shapes, as pbrt-v4 adds them when each import ends.
///
/// Equality compares everything the scene says; not where it was read from
/// (`search_directory`) nor the file locations.
#[derive(Clone, Debug)]
pub struct SceneDescription {
    /// The run-time options after every `Option` directive.
    pub options: PbrtOptions,
    pub camera: CameraSceneEntity,
    pub film: SceneEntity,
    pub sampler: SceneEntity,
    pub filter: SceneEntity,
    pub integrator: SceneEntity,
    pub accelerator: SceneEntity,
    /// The colour space current at `Film` (the film's output space).
    pub film_color_space: NamedColorSpace,
    pub shapes: Vec<ShapeSceneEntity>,
    pub animated_shapes: Vec<AnimatedShapeSceneEntity>,
    pub lights: Vec<LightSceneEntity>,
    /// One per shape that had an area light (shapes refer to them by index).
    pub area_lights: Vec<SceneEntity>,
    /// Anonymous materials in order; index 0 is the built-in `diffuse`.
    pub materials: Vec<SceneEntity>,
    /// `MakeNamedMaterial`s in order (the entity name is empty; the type is
    /// the `"string type"` parameter).
    pub named_materials: Vec<(String, SceneEntity)>,
    /// Float textures in order of definition (name, entity).
    pub float_textures: Vec<(String, TextureSceneEntity)>,
    pub spectrum_textures: Vec<(String, TextureSceneEntity)>,
    pub media: BTreeMap<String, MediumSceneEntity>,
    pub instance_definitions: BTreeMap<String, InstanceDefinitionSceneEntity>,
    pub instances: Vec<InstanceSceneEntity>,
    /// The search directory last set (the last command-line file's folder).
    pub search_directory: Option<PathBuf>,
    /// Image textures dropped because their file was missing (pbrt-v4
    /// reports each at once and stops with `N missing textures` when it
    /// creates the textures).
    pub missing_textures: usize,
}

impl PartialEq for SceneDescription {
    fn eq(&self, o: &Self) -> bool {
        self.options == o.options
            && self.camera == o.camera
            && self.film == o.film
            && self.sampler == o.sampler
            && self.filter == o.filter
            && self.integrator == o.integrator
            && self.accelerator == o.accelerator
            && self.film_color_space == o.film_color_space
            && self.shapes == o.shapes
            && self.animated_shapes == o.animated_shapes
            && self.lights == o.lights
            && self.area_lights == o.area_lights
            && self.materials == o.materials
            && self.named_materials == o.named_materials
            && self.float_textures == o.float_textures
            && self.spectrum_textures == o.spectrum_textures
            && self.media == o.media
            && self.instance_definitions == o.instance_definitions
            && self.instances == o.instances
            && self.missing_textures == o.missing_textures
    }
}

impl SceneDescription {
    /// pbrt-v4's scene defaults (the builder's constructor): perspective
    /// camera, zsobol sampler, gaussian filter, volpath integrator, bvh
    /// accelerator, rgb film, and material 0 a parameterless `diffuse`.
    pub fn new(options: PbrtOptions) -> SceneDescription {
        let empty = ParameterDictionary::default;
        SceneDescription {
            options,
            camera: CameraSceneEntity {
                name: "perspective".into(),
                ..CameraSceneEntity::default()
            },
            film: SceneEntity::new("rgb", empty(), None),
            sampler: SceneEntity::new("zsobol", empty(), None),
            filter: SceneEntity::new("gaussian", empty(), None),
            integrator: SceneEntity::new("volpath", empty(), None),
            accelerator: SceneEntity::new("bvh", empty(), None),
            film_color_space: NamedColorSpace::Srgb,
            shapes: Vec::new(),
            animated_shapes: Vec::new(),
            lights: Vec::new(),
            area_lights: Vec::new(),
            materials: vec![SceneEntity::new("diffuse", empty(), None)],
            named_materials: Vec::new(),
            float_textures: Vec::new(),
            spectrum_textures: Vec::new(),
            media: BTreeMap::new(),
            instance_definitions: BTreeMap::new(),
            instances: Vec::new(),
            search_directory: None,
            missing_textures: 0,
        }
    }

    /// Gives back the spare capacity of the entity lists (the builder calls
    /// it once the last file is read).
    pub fn shrink_to_fit(&mut self) {
        self.shapes.shrink_to_fit();
        self.animated_shapes.shrink_to_fit();
        self.lights.shrink_to_fit();
        self.area_lights.shrink_to_fit();
        self.materials.shrink_to_fit();
        self.named_materials.shrink_to_fit();
        self.float_textures.shrink_to_fit();
        self.spectrum_textures.shrink_to_fit();
        self.instances.shrink_to_fit();
        for def in self.instance_definitions.values_mut() {
            def.shapes.shrink_to_fit();
            def.animated_shapes.shrink_to_fit();
        }
    }

    pub fn float_texture(&self, name: &str) -> Option<&TextureSceneEntity> {
        self.float_textures
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, t)| t)
    }

    pub fn spectrum_texture(&self, name: &str) -> Option<&TextureSceneEntity> {
        self.spectrum_textures
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, t)| t)
    }

    pub fn named_material(&self, name: &str) -> Option<&SceneEntity> {
        self.named_materials
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, m)| m)
    }

    /// A one-screen overview: the six option entities, the film resolution
    /// if given, and counts of everything else by type. Reading it marks no
    /// parameter as used.
    pub fn summary(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "Scene summary");
        let _ = writeln!(s, "  camera:       {}", self.camera.name);
        let res = |n: &str| peek_int(&self.film.parameters, n);
        let resolution = match (res("xresolution"), res("yresolution")) {
            (None, None) => String::new(),
            (x, y) => format!(
                " {}x{}",
                x.map_or_else(|| "1280".to_string(), |v| v.to_string()),
                y.map_or_else(|| "720".to_string(), |v| v.to_string())
            ),
        };
        let _ = writeln!(
            s,
            "  film:         {}{} ({})",
            self.film.name,
            resolution,
            self.film_color_space.name()
        );
        let _ = writeln!(s, "  sampler:      {}", self.sampler.name);
        let _ = writeln!(s, "  filter:       {}", self.filter.name);
        let _ = writeln!(s, "  integrator:   {}", self.integrator.name);
        let _ = writeln!(s, "  accelerator:  {}", self.accelerator.name);
        let _ = writeln!(s, "  render space: {}", self.options.rendering_space.name());

        let mut shapes: BTreeMap<&str, usize> = BTreeMap::new();
        for sh in &self.shapes {
            *shapes.entry(&sh.name).or_default() += 1;
        }
        for sh in &self.animated_shapes {
            *shapes.entry(&sh.name).or_default() += 1;
        }
        let _ = writeln!(
            s,
            "  shapes:       {}{}",
            self.shapes.len() + self.animated_shapes.len(),
            by_type(&shapes, self.animated_shapes.len(), "animated")
        );
        let mut lights: BTreeMap<&str, usize> = BTreeMap::new();
        for l in &self.lights {
            *lights.entry(&l.name).or_default() += 1;
        }
        let _ = writeln!(
            s,
            "  lights:       {}{}",
            self.lights.len(),
            by_type(&lights, 0, "")
        );
        let _ = writeln!(s, "  area lights:  {}", self.area_lights.len());
        let mut materials: BTreeMap<&str, usize> = BTreeMap::new();
        for m in &self.materials {
            *materials.entry(&m.name).or_default() += 1;
        }
        let _ = writeln!(
            s,
            "  materials:    {}{}",
            self.materials.len(),
            by_type(&materials, 0, "")
        );
        let _ = writeln!(s, "  named materials: {}", self.named_materials.len());
        let _ = writeln!(
            s,
            "  textures:     {} float, {} spectrum",
            self.float_textures.len(),
            self.spectrum_textures.len()
        );
        let _ = writeln!(s, "  media:        {}", self.media.len());
        let _ = writeln!(
            s,
            "  instances:    {} definitions, {} uses",
            self.instance_definitions.len(),
            self.instances.len()
        );
        s
    }
}

fn peek_int(d: &ParameterDictionary, name: &str) -> Option<i32> {
    d.find(name, "integer")
        .and_then(|p| p.ints.first().copied())
}

fn by_type(counts: &BTreeMap<&str, usize>, extra: usize, extra_name: &str) -> String {
    if counts.is_empty() {
        return String::new();
    }
    let mut parts: Vec<String> = counts.iter().map(|(k, v)| format!("{} {}", v, k)).collect();
    if extra > 0 {
        parts.push(format!("{} {}", extra, extra_name));
    }
    format!(" ({})", parts.join(", "))
}
