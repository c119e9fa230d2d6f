//! pbrt-v4's `BasicSceneBuilder` (`scene.h/.cpp`; spec §2.4–2.7): the
//! [`ParserTarget`] that applies the graphics-state semantics to each
//! directive and produces a [`SceneDescription`].
//!
//! State, as in pbrt-v4: two CTMs (for the two `TransformTimes`) and the
//! `ActiveTransform` bits choosing which of them transform directives
//! change; the graphics-state stack pushed by `AttributeBegin` and
//! `ObjectBegin`; named coordinate systems (global, never pushed; `camera`
//! is set by `Camera`, `world` by `WorldBegin`); the render-from-world
//! transform fixed by `Camera` and the rendering coordinate system.
//!
//! Errors: pbrt-v4's `ErrorExit` is a returned [`SceneError`] (parsing
//! stops); its `ErrorExitDeferred` is reported to the [`Reporter`] at once
//! and parsing goes on, and [`ParserTarget::end_of_files`] then fails with
//! `Fatal errors during scene construction`; its `Error`/`Warning` are
//! reported and change nothing else. Messages are pbrt-v4's texts.
//!
//! `Import`: the builder parses the file into a child builder that starts
//! from a copy of the graphics state, the render-from-world transform and
//! the block (pbrt-v4 `CopyForImport`), adds materials, lights, media and
//! textures straight to the shared description, and on return merges its
//! shapes, instance uses and names back (`MergeImported`; duplicate names
//! are deferred errors). The child sees no named coordinate systems and its
//! graphics-state changes do not leak back, both as in pbrt-v4. pbrt-v4 may
//! parse imports on other threads; here they run at once, in order, which
//! is what pbrt-v4 does with one thread.
//!
//! Deviations from pbrt-v4 (all on inputs where pbrt-v4 crashes or is
//! ill-defined): an `ObjectEnd`/`AttributeEnd` with nothing left to pop does
//! not pop; an `ObjectBegin` left open at the end of an imported file is
//! dropped (pbrt-v4 fails an assertion); `Import` nesting is capped at
//! [`MAX_IMPORT_DEPTH`]; the fatal `unknown rendering coordinate system`
//! carries the `Option`'s location; a child builder does not add an extra
//! unused `diffuse` material per `Import` as pbrt-v4's constructor does.

use std::collections::{BTreeSet, HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::Vec3;
use unicode_normalization::{is_nfc_quick, IsNormalized, UnicodeNormalization};

use crate::color::NamedColorSpace;
use crate::scene::description::{
    AnimatedShapeSceneEntity, CameraSceneEntity, InstanceDefinitionSceneEntity,
    InstanceSceneEntity, InstanceTransform, LightSceneEntity, MaterialRef, SceneDescription,
    SceneEntity, ShapeSceneEntity, TransformedSceneEntity,
};
use crate::scene::options::{PbrtOptions, RenderingCoordinateSystem};
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{
    ActiveTransform, FileLoc, ParsedParameter, ParsedParameterVector, ParserTarget, Result,
    SceneError,
};
use crate::util::error::Reporter;
use crate::util::file::resolve_filename;
use crate::util::transform::{AnimatedTransform, CameraTransform, Transform, TransformCache};

/// Deepest chain of `Import`s inside `Import`s (an import cycle would
/// otherwise recurse until the stack overflows).
pub const MAX_IMPORT_DEPTH: usize = 32;

/// The message `end_of_files` fails with after deferred errors.
pub const FATAL_ERRORS_MESSAGE: &str = "Fatal errors during scene construction";

const START_TRANSFORM_BITS: u32 = 1 << 0;
const END_TRANSFORM_BITS: u32 = 1 << 1;
const ALL_TRANSFORMS_BITS: u32 = START_TRANSFORM_BITS | END_TRANSFORM_BITS;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum BlockState {
    Options,
    World,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum PushKind {
    Attribute,
    Object,
}

/// What `AttributeBegin` saves and `AttributeEnd` restores.
#[derive(Clone, Debug)]
struct GraphicsState {
    current_inside_medium: Arc<str>,
    current_outside_medium: Arc<str>,
    current_material: MaterialRef,
    area_light_name: String,
    area_light_params: ParameterDictionary,
    area_light_loc: Option<FileLoc>,
    shape_attributes: Vec<ParsedParameter>,
    light_attributes: Vec<ParsedParameter>,
    material_attributes: Vec<ParsedParameter>,
    medium_attributes: Vec<ParsedParameter>,
    texture_attributes: Vec<ParsedParameter>,
    reverse_orientation: bool,
    color_space: NamedColorSpace,
    ctm: [Transform; 2],
    active_transform_bits: u32,
    transform_start_time: f32,
    transform_end_time: f32,
}

impl Default for GraphicsState {
    fn default() -> Self {
        let vacuum: Arc<str> = Arc::from("");
        GraphicsState {
            current_inside_medium: Arc::clone(&vacuum),
            current_outside_medium: vacuum,
            current_material: MaterialRef::Index(0),
            area_light_name: String::new(),
            area_light_params: ParameterDictionary::default(),
            area_light_loc: None,
            shape_attributes: Vec::new(),
            light_attributes: Vec::new(),
            material_attributes: Vec::new(),
            medium_attributes: Vec::new(),
            texture_attributes: Vec::new(),
            reverse_orientation: false,
            color_space: NamedColorSpace::Srgb,
            ctm: [Transform::IDENTITY; 2],
            active_transform_bits: ALL_TRANSFORMS_BITS,
            transform_start_time: 0.0,
            transform_end_time: 1.0,
        }
    }
}

impl GraphicsState {
    fn for_active_transforms(&mut self, f: impl Fn(&Transform) -> Transform) {
        // Usually both CTMs are the same; then one product serves both.
        if self.active_transform_bits == ALL_TRANSFORMS_BITS && self.ctm[0].identical(&self.ctm[1])
        {
            let t = f(&self.ctm[0]);
            self.ctm = [t, t];
            return;
        }
        for (i, t) in self.ctm.iter_mut().enumerate() {
            if self.active_transform_bits & (1 << i) != 0 {
                *t = f(t);
            }
        }
    }
}

/// An open `ObjectBegin`. In a child builder for `Import` inside an
/// instance definition, `in_import` is set: its shapes go to the importing
/// builder's definition when the import is merged.
#[derive(Debug)]
struct ActiveInstanceDefinition {
    entity: InstanceDefinitionSceneEntity,
    in_import: bool,
}

/// pbrt-v4's scene builder. Create it, parse into it, then call
/// [`BasicSceneBuilder::finish`].
pub struct BasicSceneBuilder {
    scene: SceneDescription,
    reporter: Reporter,
    current_block: BlockState,
    graphics_state: GraphicsState,
    named_coordinate_systems: HashMap<String, [Transform; 2]>,
    render_from_world: Transform,
    pushed_graphics_states: Vec<GraphicsState>,
    push_stack: Vec<(PushKind, FileLoc)>,
    active_instance_definition: Option<ActiveInstanceDefinition>,
    /// Buffered, as pbrt-v4 buffers them (so imported files' shapes come first).
    shapes: Vec<ShapeSceneEntity>,
    instance_uses: Vec<InstanceSceneEntity>,
    named_material_names: BTreeSet<String>,
    medium_names: BTreeSet<String>,
    float_texture_names: BTreeSet<String>,
    spectrum_texture_names: BTreeSet<String>,
    instance_names: BTreeSet<String>,
    /// Shares equal transforms between entities (pbrt-v4 `transformCache`);
    /// a child builder for `Import` borrows it, like the description.
    transform_cache: TransformCache,
    /// Interned medium and material names (pbrt-v4 `InternCache<string>`).
    strings: HashSet<Arc<str>>,
    /// A deferred error happened.
    error_exit: bool,
    search_dir: Option<PathBuf>,
    import_depth: usize,
    warned_transform_begin: bool,
    ended: bool,
}

/// `dst.append(src)`, but when `dst` is empty it takes `src`'s buffer instead
/// of copying (the shape list is the largest thing a builder holds).
fn append_moving<T>(dst: &mut Vec<T>, src: &mut Vec<T>) {
    if dst.is_empty() {
        std::mem::swap(dst, src);
    } else {
        dst.append(src);
    }
}

/// pbrt-v4's `NormalizeUTF8`: Unicode NFC.
fn normalize_utf8(s: &str) -> String {
    match is_nfc_quick(s.chars()) {
        IsNormalized::Yes => s.to_string(),
        _ => s.nfc().collect(),
    }
}

/// Option names are normalised like command-line flags (pbrt-v4
/// `normalizeArg`): lower case, `-` and `_` dropped.
fn normalize_arg(s: &str) -> String {
    s.chars()
        .filter(|&c| c != '-' && c != '_')
        .flat_map(char::to_lowercase)
        .collect()
}

/// C's `atoi`: leading white space, an optional sign, digits; anything else
/// ends the number (out-of-range values saturate rather than being undefined).
fn atoi(s: &str) -> i32 {
    let s = s.trim_start();
    let (neg, digits) = match s.as_bytes().first() {
        Some(b'-') => (true, &s[1..]),
        Some(b'+') => (false, &s[1..]),
        _ => (false, s),
    };
    let mut v: i64 = 0;
    for b in digits.bytes() {
        if !b.is_ascii_digit() {
            break;
        }
        v = (v * 10 + i64::from(b - b'0')).min(i64::from(i32::MAX) + 1);
    }
    let v = if neg { -v } else { v };
    v.clamp(i64::from(i32::MIN), i64::from(i32::MAX)) as i32
}

/// `std::stof` as pbrt-v4's `Atof` uses it: the longest numeric prefix
/// after white space; no number, or one out of range, is a failure.
fn stof(s: &str) -> Option<f32> {
    let s = s.trim_start();
    let mut end = s.len();
    while end > 0 {
        if s.is_char_boundary(end) {
            if let Ok(v) = s[..end].parse::<f32>() {
                let word = s[..end].trim_start_matches(['+', '-']).to_ascii_lowercase();
                let is_inf_word = word.starts_with("inf");
                if v.is_infinite() && !is_inf_word {
                    return None;
                }
                return Some(v);
            }
        }
        end -= 1;
    }
    None
}

/// The text between the first and last character (pbrt-v4 takes
/// `substr(1, size - 2)` whether or not the quotes were there).
fn strip_quotes(value: &str) -> String {
    let n = value.chars().count();
    if n < 2 {
        return String::new();
    }
    value.chars().skip(1).take(n - 2).collect()
}

fn is_quoted(value: &str) -> bool {
    value.len() >= 3 && value.starts_with('"') && value.ends_with('"')
}

impl BasicSceneBuilder {
    /// A builder with pbrt-v4's scene defaults.
    pub fn new(options: PbrtOptions, reporter: Reporter) -> BasicSceneBuilder {
        BasicSceneBuilder {
            scene: SceneDescription::new(options),
            reporter,
            current_block: BlockState::Options,
            graphics_state: GraphicsState::default(),
            named_coordinate_systems: HashMap::new(),
            render_from_world: Transform::IDENTITY,
            pushed_graphics_states: Vec::new(),
            push_stack: Vec::new(),
            active_instance_definition: None,
            shapes: Vec::new(),
            instance_uses: Vec::new(),
            named_material_names: BTreeSet::new(),
            medium_names: BTreeSet::new(),
            float_texture_names: BTreeSet::new(),
            spectrum_texture_names: BTreeSet::new(),
            instance_names: BTreeSet::new(),
            transform_cache: TransformCache::new(),
            strings: HashSet::new(),
            error_exit: false,
            search_dir: None,
            import_depth: 0,
            warned_transform_begin: false,
            ended: false,
        }
    }

    pub fn reporter(&self) -> &Reporter {
        &self.reporter
    }

    pub fn reporter_mut(&mut self) -> &mut Reporter {
        &mut self.reporter
    }

    /// The options as changed so far by `Option` directives.
    pub fn options(&self) -> &PbrtOptions {
        &self.scene.options
    }

    /// Whether a deferred error has been reported.
    pub fn has_deferred_errors(&self) -> bool {
        self.error_exit
    }

    /// The description, or the error that ended the build, and the reporter
    /// either way (so its diagnostics can be read after a failure). Runs
    /// the end-of-input checks if the parser has not.
    pub fn into_parts(mut self) -> (Result<SceneDescription>, Reporter) {
        let r = self.end_of_files_checks();
        match r {
            Err(e) => (Err(e), self.reporter),
            Ok(()) => (Ok(self.scene), self.reporter),
        }
    }

    /// Just the reporter: for reading the diagnostics after parsing failed
    /// with a fatal error (runs no end-of-input checks).
    pub fn into_reporter(self) -> Reporter {
        self.reporter
    }

    /// The description and the reporter, or the error that ended the build.
    pub fn finish(self) -> Result<(SceneDescription, Reporter)> {
        let (r, rep) = self.into_parts();
        r.map(|d| (d, rep))
    }

    // ---- helpers ---------------------------------------------------------

    fn deferred(&mut self, loc: Option<&FileLoc>, message: impl Into<String>) {
        self.reporter.error(loc, message);
        self.error_exit = true;
    }

    /// The entity of an options-block directive (Film, Sampler, ...): its
    /// parameters checked, and the directive checked to be before WorldBegin.
    fn options_entity(&mut self, directive: &str, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<SceneEntity> {
        let dict = self.dict(params)?;
        self.verify_options(directive, &loc)?;
        Ok(SceneEntity::new(name, dict, Some(loc)))
    }

    fn verify_options(&self, func: &str, loc: &FileLoc) -> Result<()> {
        if self.current_block == BlockState::World {
            return Err(SceneError::at(
                loc,
                format!(
                    "Options cannot be set inside world block; \"{}\" is not allowed.",
                    func
                ),
            ));
        }
        Ok(())
    }

    fn verify_world(&self, func: &str, loc: &FileLoc) -> Result<()> {
        if self.current_block == BlockState::Options {
            return Err(SceneError::at(
                loc,
                format!(
                    "Scene description must be inside world block; \"{}\" is not allowed.",
                    func
                ),
            ));
        }
        Ok(())
    }

    /// Render-from-object for CTM `i`, rebuilt from its matrix as pbrt-v4 does.
    fn render_from_object_at(&self, i: usize) -> Transform {
        Transform::from_matrix(*(self.render_from_world * self.graphics_state.ctm[i]).matrix())
    }

    /// Render-from-object for both CTMs, shared through the transform cache.
    fn render_from_object(&mut self) -> Arc<AnimatedTransform> {
        let at = AnimatedTransform::new(
            self.render_from_object_at(0),
            self.graphics_state.transform_start_time,
            self.render_from_object_at(1),
            self.graphics_state.transform_end_time,
        );
        self.transform_cache.lookup_animated(at)
    }

    /// The one shared copy of `s`.
    fn intern(&mut self, s: &str) -> Arc<str> {
        if let Some(a) = self.strings.get(s) {
            return Arc::clone(a);
        }
        let a: Arc<str> = Arc::from(s);
        self.strings.insert(Arc::clone(&a));
        a
    }

    fn ctm_is_animated(&self) -> bool {
        self.graphics_state.ctm[0] != self.graphics_state.ctm[1]
    }

    fn dict(&self, params: ParsedParameterVector) -> Result<ParameterDictionary> {
        ParameterDictionary::new(params, self.graphics_state.color_space)
    }

    fn dict_with(
        &self,
        params: ParsedParameterVector,
        attributes: &[ParsedParameter],
    ) -> Result<ParameterDictionary> {
        ParameterDictionary::with_attributes(params, attributes, self.graphics_state.color_space)
    }

    /// pbrt-v4 `BasicScene::startLoadingNormalMaps` reads `normalmap` when a
    /// material is added (loading the image is for object creation).
    fn touch_normal_map(dict: &ParameterDictionary) -> Result<()> {
        dict.get_one_string("normalmap", "").map(|_| ())
    }

    /// `End of files` checks (pbrt-v4 `EndOfFiles`), once.
    fn end_of_files_checks(&mut self) -> Result<()> {
        if !self.ended {
            self.ended = true;
            if self.current_block != BlockState::World {
                self.deferred(None, "End of files before \"WorldBegin\".");
            }
            while self.pushed_graphics_states.pop().is_some() {
                self.deferred(None, "Missing end to AttributeBegin");
            }
            self.push_stack.clear();
            append_moving(&mut self.scene.shapes, &mut self.shapes);
            append_moving(&mut self.scene.instances, &mut self.instance_uses);
            self.scene.search_directory = self.search_dir.clone();
            self.scene.shrink_to_fit();
        }
        if self.error_exit {
            return Err(SceneError::msg(FATAL_ERRORS_MESSAGE));
        }
        Ok(())
    }

    /// pbrt-v4 `CopyForImport`: the child takes the shared description and
    /// the reporter until [`BasicSceneBuilder::merge_imported`] returns them.
    fn copy_for_import(&mut self) -> BasicSceneBuilder {
        let scene = std::mem::replace(
            &mut self.scene,
            SceneDescription::new(PbrtOptions::default()),
        );
        let reporter = std::mem::take(&mut self.reporter);
        let mut child = BasicSceneBuilder::new(PbrtOptions::default(), reporter);
        child.scene = scene;
        child.transform_cache = std::mem::take(&mut self.transform_cache);
        child.strings = std::mem::take(&mut self.strings);
        child.render_from_world = self.render_from_world;
        child.graphics_state = self.graphics_state.clone();
        child.current_block = self.current_block;
        child.active_instance_definition =
            self.active_instance_definition
                .as_ref()
                .map(|a| ActiveInstanceDefinition {
                    entity: InstanceDefinitionSceneEntity {
                        name: a.entity.name.clone(),
                        loc: a.entity.loc.clone(),
                        shapes: Vec::new(),
                        animated_shapes: Vec::new(),
                    },
                    in_import: true,
                });
        child.search_dir = self.search_dir.clone();
        child.import_depth = self.import_depth + 1;
        child.warned_transform_begin = self.warned_transform_begin;
        child
    }

    /// Takes back the description and reporter from a child builder.
    fn restore_from_import(&mut self, child: &mut BasicSceneBuilder) {
        self.scene = std::mem::replace(
            &mut child.scene,
            SceneDescription::new(PbrtOptions::default()),
        );
        self.reporter = std::mem::take(&mut child.reporter);
        self.transform_cache = std::mem::take(&mut child.transform_cache);
        self.strings = std::mem::take(&mut child.strings);
        self.warned_transform_begin |= child.warned_transform_begin;
    }

    /// pbrt-v4 `MergeImported`.
    fn merge_imported(&mut self, mut child: BasicSceneBuilder) {
        self.restore_from_import(&mut child);
        while child.pushed_graphics_states.pop().is_some() {
            self.deferred(None, "Missing end to AttributeBegin");
        }
        self.error_exit |= child.error_exit;
        self.scene.shapes.append(&mut child.shapes);
        self.scene.instances.append(&mut child.instance_uses);

        if let Some(def) = child.active_instance_definition.take() {
            // A definition the child opened itself and never closed was
            // already reported as a missing end; pbrt-v4 asserts here.
            if def.in_import {
                if let Some(mine) = self.active_instance_definition.as_mut() {
                    mine.entity.shapes.extend(def.entity.shapes);
                    mine.entity
                        .animated_shapes
                        .extend(def.entity.animated_shapes);
                }
            }
        }

        for (mine, theirs, what) in [
            (
                &mut self.named_material_names,
                std::mem::take(&mut child.named_material_names),
                "named material",
            ),
            (
                &mut self.float_texture_names,
                std::mem::take(&mut child.float_texture_names),
                "texture",
            ),
            (
                &mut self.spectrum_texture_names,
                std::mem::take(&mut child.spectrum_texture_names),
                "texture",
            ),
        ] {
            for name in theirs {
                if mine.contains(&name) {
                    self.reporter
                        .error(None, format!("{}: multiply defined {}.", name, what));
                    self.error_exit = true;
                }
                mine.insert(name);
            }
        }
    }

    /// Parses `path` into a child builder and merges it (the `Import`
    /// directive after its checks). An error with no location of its own
    /// (the file cannot be read) gets the `Import`'s.
    fn run_import(&mut self, path: &Path, loc: &FileLoc) -> Result<()> {
        let mut child = self.copy_for_import();
        let search_dir = self.search_dir.clone();
        let result = crate::scene::parser::parse_file(&mut child, path, search_dir.as_deref());
        match result {
            Ok(()) => {
                self.merge_imported(child);
                Ok(())
            }
            Err(mut e) => {
                self.restore_from_import(&mut child);
                if e.loc.is_none() {
                    e.loc = Some(loc.clone());
                }
                Err(e)
            }
        }
    }

    fn set_bool_option(
        &mut self,
        value: &str,
        loc: &FileLoc,
        set: impl FnOnce(&mut PbrtOptions, bool),
    ) {
        match value {
            "true" => set(&mut self.scene.options, true),
            "false" => set(&mut self.scene.options, false),
            _ => self.deferred(
                Some(loc),
                format!("{}: expected \"true\" or \"false\" for option value", value),
            ),
        }
    }

    fn quoted_option(&mut self, value: &str, loc: &FileLoc) -> String {
        if !is_quoted(value) {
            self.deferred(
                Some(loc),
                format!("{}: expected quoted string for option value", value),
            );
        }
        strip_quotes(value)
    }
}

impl ParserTarget for BasicSceneBuilder {
    fn option(&mut self, name: &str, value: &str, loc: FileLoc) -> Result<()> {
        let n = normalize_arg(name);
        match n.as_str() {
            "disablepixeljitter" => {
                self.set_bool_option(value, &loc, |o, b| o.disable_pixel_jitter = b)
            }
            "disabletexturefiltering" => {
                self.set_bool_option(value, &loc, |o, b| o.disable_texture_filtering = b)
            }
            "disablewavelengthjitter" => {
                self.set_bool_option(value, &loc, |o, b| o.disable_wavelength_jitter = b)
            }
            "forcediffuse" => self.set_bool_option(value, &loc, |o, b| o.force_diffuse = b),
            "pixelstats" => self.set_bool_option(value, &loc, |o, b| o.record_pixel_statistics = b),
            "wavefront" => self.set_bool_option(value, &loc, |o, b| o.wavefront = b),
            "displacementedgescale" => match stof(value) {
                Some(v) => self.scene.options.displacement_edge_scale = v,
                None => self.deferred(
                    Some(&loc),
                    format!("{}: expected floating-point option value", value),
                ),
            },
            "msereferenceimage" => {
                let s = self.quoted_option(value, &loc);
                self.scene.options.mse_reference_image = Some(s);
            }
            "msereferenceout" => {
                let s = self.quoted_option(value, &loc);
                self.scene.options.mse_reference_output = Some(s);
            }
            "rendercoordsys" => {
                let s = self.quoted_option(value, &loc);
                match RenderingCoordinateSystem::from_name(&s) {
                    Some(r) => self.scene.options.rendering_space = r,
                    None => {
                        return Err(SceneError::at(
                            &loc,
                            format!("{}: unknown rendering coordinate system.", s),
                        ));
                    }
                }
            }
            "seed" => self.scene.options.seed = atoi(value),
            _ => self.deferred(Some(&loc), format!("{}: unknown option", name)),
        }
        Ok(())
    }

    fn identity(&mut self, _loc: FileLoc) -> Result<()> {
        self.graphics_state
            .for_active_transforms(|_| Transform::IDENTITY);
        Ok(())
    }

    fn translate(&mut self, d: [f32; 3], _loc: FileLoc) -> Result<()> {
        let t = Transform::translate(Vec3::from_array(d));
        self.graphics_state.for_active_transforms(|c| *c * t);
        Ok(())
    }

    fn rotate(&mut self, angle: f32, axis: [f32; 3], _loc: FileLoc) -> Result<()> {
        let t = Transform::rotate(angle, Vec3::from_array(axis));
        self.graphics_state.for_active_transforms(|c| *c * t);
        Ok(())
    }

    fn scale(&mut self, s: [f32; 3], _loc: FileLoc) -> Result<()> {
        let t = Transform::scale(s[0], s[1], s[2]);
        self.graphics_state.for_active_transforms(|c| *c * t);
        Ok(())
    }

    fn look_at(&mut self, eye: [f32; 3], look: [f32; 3], up: [f32; 3], loc: FileLoc) -> Result<()> {
        let t = Transform::look_at(
            Vec3::from_array(eye),
            Vec3::from_array(look),
            Vec3::from_array(up),
        )
        .map_err(|m| SceneError::at(&loc, m))?;
        self.graphics_state.for_active_transforms(|c| *c * t);
        Ok(())
    }

    fn concat_transform(&mut self, m: [f32; 16], _loc: FileLoc) -> Result<()> {
        let t = Transform::from_directive_numbers(&m);
        self.graphics_state.for_active_transforms(|c| *c * t);
        Ok(())
    }

    fn transform(&mut self, m: [f32; 16], _loc: FileLoc) -> Result<()> {
        let t = Transform::from_directive_numbers(&m);
        self.graphics_state.for_active_transforms(|_| t);
        Ok(())
    }

    fn coordinate_system(&mut self, name: &str, _loc: FileLoc) -> Result<()> {
        self.named_coordinate_systems
            .insert(normalize_utf8(name), self.graphics_state.ctm);
        Ok(())
    }

    fn coord_sys_transform(&mut self, name: &str, loc: FileLoc) -> Result<()> {
        let name = normalize_utf8(name);
        match self.named_coordinate_systems.get(&name) {
            Some(ctm) => self.graphics_state.ctm = *ctm,
            None => self.reporter.warning(
                Some(&loc),
                format!("Couldn't find named coordinate system \"{}\"", name),
            ),
        }
        Ok(())
    }

    fn active_transform(&mut self, which: ActiveTransform, _loc: FileLoc) -> Result<()> {
        self.graphics_state.active_transform_bits = match which {
            ActiveTransform::All => ALL_TRANSFORMS_BITS,
            ActiveTransform::StartTime => START_TRANSFORM_BITS,
            ActiveTransform::EndTime => END_TRANSFORM_BITS,
        };
        Ok(())
    }

    fn transform_times(&mut self, start: f32, end: f32, loc: FileLoc) -> Result<()> {
        self.verify_options("TransformTimes", &loc)?;
        self.graphics_state.transform_start_time = start;
        self.graphics_state.transform_end_time = end;
        Ok(())
    }

    fn color_space(&mut self, name: &str, loc: FileLoc) -> Result<()> {
        match NamedColorSpace::from_name(name) {
            Some(cs) => self.graphics_state.color_space = cs,
            None => self
                .reporter
                .error(Some(&loc), format!("{}: color space unknown", name)),
        }
        Ok(())
    }

    fn pixel_filter(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.scene.filter = self.options_entity("PixelFilter", name, params, loc)?;
        Ok(())
    }

    fn film(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.scene.film = self.options_entity("Film", name, params, loc)?;
        Ok(())
    }

    fn sampler(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.scene.sampler = self.options_entity("Sampler", name, params, loc)?;
        Ok(())
    }

    fn accelerator(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.scene.accelerator = self.options_entity("Accelerator", name, params, loc)?;
        Ok(())
    }

    fn integrator(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.scene.integrator = self.options_entity("Integrator", name, params, loc)?;
        Ok(())
    }

    fn camera(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        let dict = self.dict(params)?;
        self.verify_options("Camera", &loc)?;
        let gs = &self.graphics_state;
        let world_from_camera = [gs.ctm[0].inverse(), gs.ctm[1].inverse()];
        self.named_coordinate_systems
            .insert("camera".to_string(), world_from_camera);
        let animated = AnimatedTransform::new(
            world_from_camera[0],
            gs.transform_start_time,
            world_from_camera[1],
            gs.transform_end_time,
        );
        let camera_transform = CameraTransform::new(&animated, self.scene.options.rendering_space);
        self.render_from_world = camera_transform.render_from_world();
        self.scene.camera = CameraSceneEntity {
            name: name.to_string(),
            parameters: dict,
            loc: Some(loc),
            camera_transform,
            medium: self.graphics_state.current_outside_medium.to_string(),
        };
        Ok(())
    }

    fn make_named_medium(
        &mut self,
        name: &str,
        params: ParsedParameterVector,
        loc: FileLoc,
    ) -> Result<()> {
        let name = normalize_utf8(name);
        if self.medium_names.contains(&name) {
            self.deferred(Some(&loc), format!("Named medium \"{}\" redefined.", name));
            return Ok(());
        }
        self.medium_names.insert(name.clone());
        let dict = self.dict_with(params, &self.graphics_state.medium_attributes)?;
        let render_from_object = self.render_from_object();
        // pbrt-v4 checks these in BasicScene::AddMedium's creation job, while
        // the scene is still being read.
        if dict.get_one_string("type", "")?.is_empty() {
            return Err(SceneError::at(
                &loc,
                "No parameter \"string type\" found for medium.",
            ));
        }
        if render_from_object.is_animated() {
            self.reporter.warning(
                Some(&loc),
                "Animated transformation provided for medium. Only the start transform will be used.",
            );
        }
        self.scene.media.insert(
            name.clone(),
            TransformedSceneEntity {
                name,
                parameters: dict,
                loc,
                render_from_object,
            },
        );
        Ok(())
    }

    fn medium_interface(&mut self, inside: &str, outside: &str, _loc: FileLoc) -> Result<()> {
        let inside = self.intern(&normalize_utf8(inside));
        let outside = self.intern(&normalize_utf8(outside));
        self.graphics_state.current_inside_medium = inside;
        self.graphics_state.current_outside_medium = outside;
        Ok(())
    }

    fn world_begin(&mut self, loc: FileLoc) -> Result<()> {
        self.verify_options("WorldBegin", &loc)?;
        self.current_block = BlockState::World;
        self.graphics_state.ctm = [Transform::IDENTITY; 2];
        self.graphics_state.active_transform_bits = ALL_TRANSFORMS_BITS;
        self.named_coordinate_systems
            .insert("world".to_string(), self.graphics_state.ctm);

        // What pbrt-v4's BasicScene::SetOptions checks at once.
        self.scene.film_color_space = self.scene.film.parameters.color_space();
        let camera = &self.scene.camera;
        let exposure = camera.parameters.get_one_float("shutterclose", 1.0)?
            - camera.parameters.get_one_float("shutteropen", 0.0)?;
        if exposure <= 0.0 {
            return Err(SceneError::new(
                camera.loc.as_ref(),
                "The specified camera shutter times imply that the shutter does not open.  A black image will \
                 result.",
            ));
        }
        if !camera.medium.is_empty() && !self.scene.media.contains_key(&camera.medium) {
            return Err(SceneError::new(
                camera.loc.as_ref(),
                format!("{}: medium is not defined.", camera.medium),
            ));
        }
        Ok(())
    }

    fn attribute_begin(&mut self, loc: FileLoc) -> Result<()> {
        self.verify_world("AttributeBegin", &loc)?;
        self.pushed_graphics_states
            .push(self.graphics_state.clone());
        self.push_stack.push((PushKind::Attribute, loc));
        Ok(())
    }

    fn attribute_end(&mut self, loc: FileLoc) -> Result<()> {
        self.verify_world("AttributeEnd", &loc)?;
        let Some(state) = self.pushed_graphics_states.pop() else {
            self.reporter.error(
                Some(&loc),
                "Unmatched AttributeEnd encountered. Ignoring it.",
            );
            return Ok(());
        };
        self.graphics_state = state;
        if let Some((kind, begin)) = self.push_stack.pop() {
            if kind == PushKind::Object {
                self.deferred(
                    Some(&loc),
                    format!(
                        "Mismatched nesting: open ObjectBegin from {} at AttributeEnd",
                        begin
                    ),
                );
            }
        }
        Ok(())
    }

    fn transform_begin(&mut self, loc: FileLoc) -> Result<()> {
        if !self.warned_transform_begin {
            self.reporter.warning(
                Some(&loc),
                "TransformBegin/End are deprecated and should be replaced with AttributeBegin/End",
            );
            self.warned_transform_begin = true;
        }
        self.attribute_begin(loc)
    }

    fn transform_end(&mut self, loc: FileLoc) -> Result<()> {
        self.attribute_end(loc)
    }

    fn attribute(
        &mut self,
        target: &str,
        params: ParsedParameterVector,
        loc: FileLoc,
    ) -> Result<()> {
        let cs = self.graphics_state.color_space;
        let gs = &mut self.graphics_state;
        let list = match target {
            "shape" => &mut gs.shape_attributes,
            "light" => &mut gs.light_attributes,
            "material" => &mut gs.material_attributes,
            "medium" => &mut gs.medium_attributes,
            "texture" => &mut gs.texture_attributes,
            _ => {
                self.deferred(
                    Some(&loc),
                    format!(
                        "Unknown attribute target \"{}\". Must be \"shape\", \"light\", \"material\", \"medium\", \
                         or \"texture\".",
                        target
                    ),
                );
                return Ok(());
            }
        };
        // Each keeps the colour space current now.
        for mut p in params {
            p.may_be_unused = true;
            p.color_space = Some(cs);
            list.push(p);
        }
        Ok(())
    }

    fn texture(
        &mut self,
        name: &str,
        ty: &str,
        texname: &str,
        params: ParsedParameterVector,
        loc: FileLoc,
    ) -> Result<()> {
        let name = normalize_utf8(name);
        self.verify_world("Texture", &loc)?;
        let dict = self.dict_with(params, &self.graphics_state.texture_attributes)?;
        if ty != "float" && ty != "spectrum" {
            self.deferred(
                Some(&loc),
                format!(
                    "{}: texture type unknown. Must be \"float\" or \"spectrum\".",
                    ty
                ),
            );
            return Ok(());
        }
        let names = if ty == "float" {
            &mut self.float_texture_names
        } else {
            &mut self.spectrum_texture_names
        };
        if names.contains(&name) {
            self.deferred(Some(&loc), format!("Redefining texture \"{}\".", name));
            return Ok(());
        }
        names.insert(name.clone());

        let render_from_object = self.render_from_object();
        // What BasicScene::AddFloatTexture / AddSpectrumTexture check at once.
        if ty == "float" && render_from_object.is_animated() {
            self.reporter.warning(
                Some(&loc),
                "Animated world to texture transforms are not supported. Using start transform.",
            );
        }
        if texname == "imagemap" || texname == "ptex" {
            let filename = dict.get_one_string("filename", "")?;
            let resolved = resolve_filename(self.search_dir.as_deref(), &filename);
            if filename.is_empty() {
                self.reporter.error(
                    Some(&loc),
                    "\"string filename\" not provided for image texture.",
                );
                self.scene.missing_textures += 1;
                return Ok(());
            }
            if !resolved.exists() {
                self.reporter.error(
                    Some(&loc),
                    format!("{}: file not found.", resolved.display()),
                );
                self.scene.missing_textures += 1;
                return Ok(());
            }
        }
        let entity = TransformedSceneEntity {
            name: texname.to_string(),
            parameters: dict,
            loc,
            render_from_object,
        };
        if ty == "float" {
            self.scene.float_textures.push((name, entity));
        } else {
            self.scene.spectrum_textures.push((name, entity));
        }
        Ok(())
    }

    fn material(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.verify_world("Material", &loc)?;
        let dict = self.dict_with(params, &self.graphics_state.material_attributes)?;
        Self::touch_normal_map(&dict)?;
        self.scene
            .materials
            .push(SceneEntity::new(name, dict, Some(loc)));
        self.graphics_state.current_material = MaterialRef::Index(self.scene.materials.len() - 1);
        Ok(())
    }

    fn make_named_material(
        &mut self,
        name: &str,
        params: ParsedParameterVector,
        loc: FileLoc,
    ) -> Result<()> {
        let name = normalize_utf8(name);
        self.verify_world("MakeNamedMaterial", &loc)?;
        let dict = self.dict_with(params, &self.graphics_state.material_attributes)?;
        if self.named_material_names.contains(&name) {
            self.deferred(Some(&loc), format!("{}: named material redefined.", name));
            return Ok(());
        }
        self.named_material_names.insert(name.clone());
        Self::touch_normal_map(&dict)?;
        self.scene
            .named_materials
            .push((name, SceneEntity::new("", dict, Some(loc))));
        Ok(())
    }

    fn named_material(&mut self, name: &str, loc: FileLoc) -> Result<()> {
        let name = normalize_utf8(name);
        self.verify_world("NamedMaterial", &loc)?;
        self.graphics_state.current_material = MaterialRef::Named(self.intern(&name));
        Ok(())
    }

    fn light_source(
        &mut self,
        name: &str,
        params: ParsedParameterVector,
        loc: FileLoc,
    ) -> Result<()> {
        self.verify_world("LightSource", &loc)?;
        let dict = self.dict_with(params, &self.graphics_state.light_attributes)?;
        let medium = Arc::clone(&self.graphics_state.current_outside_medium);
        // BasicScene::AddLight looks the medium up at once.
        if !medium.is_empty() && !self.scene.media.contains_key(&*medium) {
            return Err(SceneError::at(
                &loc,
                format!("{}: medium is not defined.", medium),
            ));
        }
        let render_from_light = self.render_from_object();
        if render_from_light.is_animated() {
            self.reporter.warning(
                Some(&loc),
                "Animated lights aren't supported. Using the start transform.",
            );
        }
        self.scene.lights.push(LightSceneEntity {
            name: name.to_string(),
            parameters: dict,
            loc,
            render_from_light,
            medium,
        });
        Ok(())
    }

    fn area_light_source(
        &mut self,
        name: &str,
        params: ParsedParameterVector,
        loc: FileLoc,
    ) -> Result<()> {
        self.verify_world("AreaLightSource", &loc)?;
        let dict = self.dict_with(params, &self.graphics_state.light_attributes)?;
        self.graphics_state.area_light_name = name.to_string();
        self.graphics_state.area_light_params = dict;
        self.graphics_state.area_light_loc = Some(loc);
        Ok(())
    }

    fn shape(&mut self, name: &str, params: ParsedParameterVector, loc: FileLoc) -> Result<()> {
        self.verify_world("Shape", &loc)?;
        let dict = self.dict_with(params, &self.graphics_state.shape_attributes)?;

        let mut light_index = None;
        if !self.graphics_state.area_light_name.is_empty() {
            let gs = &self.graphics_state;
            self.scene.area_lights.push(SceneEntity::new(
                gs.area_light_name.clone(),
                gs.area_light_params.clone(),
                gs.area_light_loc.clone(),
            ));
            light_index = Some(self.scene.area_lights.len() - 1);
            if self.active_instance_definition.is_some() {
                self.reporter.warning(
                    Some(&loc),
                    "Area lights not supported with object instancing",
                );
            }
        }

        if self.ctm_is_animated() {
            let render_from_object = self.render_from_object();
            let gs = &self.graphics_state;
            let entity = AnimatedShapeSceneEntity {
                name: name.to_string(),
                parameters: dict,
                loc,
                render_from_object,
                reverse_orientation: gs.reverse_orientation,
                material: gs.current_material.clone(),
                light_index,
                inside_medium: Arc::clone(&gs.current_inside_medium),
                outside_medium: Arc::clone(&gs.current_outside_medium),
            };
            match self.active_instance_definition.as_mut() {
                Some(def) => def.entity.animated_shapes.push(entity),
                None => self.scene.animated_shapes.push(entity),
            }
        } else {
            let render_from_object = self
                .transform_cache
                .lookup(self.render_from_object_at(0));
            let gs = &self.graphics_state;
            let entity = ShapeSceneEntity {
                name: name.to_string(),
                parameters: dict,
                loc,
                render_from_object,
                reverse_orientation: gs.reverse_orientation,
                material: gs.current_material.clone(),
                light_index,
                inside_medium: Arc::clone(&gs.current_inside_medium),
                outside_medium: Arc::clone(&gs.current_outside_medium),
            };
            match self.active_instance_definition.as_mut() {
                Some(def) => def.entity.shapes.push(entity),
                None => self.shapes.push(entity),
            }
        }
        Ok(())
    }

    fn reverse_orientation(&mut self, loc: FileLoc) -> Result<()> {
        self.verify_world("ReverseOrientation", &loc)?;
        self.graphics_state.reverse_orientation = !self.graphics_state.reverse_orientation;
        Ok(())
    }

    fn object_begin(&mut self, name: &str, loc: FileLoc) -> Result<()> {
        let name = normalize_utf8(name);
        self.verify_world("ObjectBegin", &loc)?;
        self.pushed_graphics_states
            .push(self.graphics_state.clone());
        self.push_stack.push((PushKind::Object, loc.clone()));
        if self.active_instance_definition.is_some() {
            self.deferred(
                Some(&loc),
                "ObjectBegin called inside of instance definition",
            );
            return Ok(());
        }
        if self.instance_names.contains(&name) {
            self.deferred(
                Some(&loc),
                format!("{}: trying to redefine an object instance", name),
            );
            return Ok(());
        }
        self.instance_names.insert(name.clone());
        self.active_instance_definition = Some(ActiveInstanceDefinition {
            entity: InstanceDefinitionSceneEntity {
                name,
                loc,
                shapes: Vec::new(),
                animated_shapes: Vec::new(),
            },
            in_import: false,
        });
        Ok(())
    }

    fn object_end(&mut self, loc: FileLoc) -> Result<()> {
        self.verify_world("ObjectEnd", &loc)?;
        match &self.active_instance_definition {
            None => {
                self.deferred(
                    Some(&loc),
                    "ObjectEnd called outside of instance definition",
                );
                return Ok(());
            }
            Some(def) if def.in_import => {
                self.deferred(
                    Some(&loc),
                    "ObjectEnd called inside Import for instance definition",
                );
                return Ok(());
            }
            Some(_) => {}
        }
        if let Some(state) = self.pushed_graphics_states.pop() {
            self.graphics_state = state;
        }
        if let Some((kind, begin)) = self.push_stack.pop() {
            if kind == PushKind::Attribute {
                self.deferred(
                    Some(&loc),
                    format!(
                        "Mismatched nesting: open AttributeBegin from {} at ObjectEnd",
                        begin
                    ),
                );
            }
        }
        if let Some(def) = self.active_instance_definition.take() {
            self.scene
                .instance_definitions
                .insert(def.entity.name.clone(), def.entity);
        }
        Ok(())
    }

    fn object_instance(&mut self, name: &str, loc: FileLoc) -> Result<()> {
        let name = normalize_utf8(name);
        self.verify_world("ObjectInstance", &loc)?;
        if self.active_instance_definition.is_some() {
            self.deferred(
                Some(&loc),
                "ObjectInstance can't be called inside instance definition",
            );
            return Ok(());
        }
        let world_from_render = self.render_from_world.inverse();
        if self.ctm_is_animated() {
            let animated = AnimatedTransform::new(
                self.render_from_object_at(0) * world_from_render,
                self.graphics_state.transform_start_time,
                self.render_from_object_at(1) * world_from_render,
                self.graphics_state.transform_end_time,
            );
            // Tiny differences can vanish in the product; then it is static.
            if animated.is_animated() {
                let shared = self.transform_cache.lookup_animated(animated);
                self.instance_uses.push(InstanceSceneEntity {
                    name,
                    loc,
                    render_from_instance: InstanceTransform::Animated(shared),
                });
                return Ok(());
            }
        }
        let render_from_instance = self
            .transform_cache
            .lookup(self.render_from_object_at(0) * world_from_render);
        self.instance_uses.push(InstanceSceneEntity {
            name,
            loc,
            render_from_instance: InstanceTransform::Static(render_from_instance),
        });
        Ok(())
    }

    fn end_of_files(&mut self) -> Result<()> {
        self.end_of_files_checks()
    }

    fn import(&mut self, filename: &str, loc: FileLoc) -> Result<()> {
        if self.current_block != BlockState::World {
            return Err(SceneError::at(
                &loc,
                "Import statement only allowed inside world definition block.",
            ));
        }
        if self.import_depth >= MAX_IMPORT_DEPTH {
            return Err(SceneError::at(
                &loc,
                format!(
                    "{}: Import nesting is deeper than {} files (is there an Import cycle?)",
                    filename, MAX_IMPORT_DEPTH
                ),
            ));
        }
        let path = resolve_filename(self.search_dir.as_deref(), filename);
        self.run_import(&path, &loc)
    }

    fn set_search_directory(&mut self, dir: Option<&Path>) {
        self.search_dir = dir.map(Path::to_path_buf);
    }

    fn parse_error(&mut self, loc: &FileLoc, message: &str) {
        self.reporter.error(Some(loc), message);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    fn loc(line: u32) -> FileLoc {
        FileLoc::new(Arc::from("u.pbrt"), line, 0)
    }

    fn builder() -> BasicSceneBuilder {
        BasicSceneBuilder::new(PbrtOptions::default(), Reporter::silent())
    }

    fn fparam(ty: &str, name: &str, v: &[f32]) -> ParsedParameter {
        let mut p = ParsedParameter::new(ty, name, loc(1));
        p.floats = v.to_vec();
        p
    }

    fn sparam(ty: &str, name: &str, v: &str) -> ParsedParameter {
        let mut p = ParsedParameter::new(ty, name, loc(1));
        p.strings = vec![v.to_string()];
        p
    }

    #[test]
    fn helpers() {
        assert_eq!(normalize_arg("Disable-Pixel_Jitter"), "disablepixeljitter");
        assert_eq!(atoi("  -42xyz"), -42);
        assert_eq!(atoi("\"5\""), 0);
        assert_eq!(atoi("99999999999"), i32::MAX);
        assert_eq!(stof(" 1.5abc"), Some(1.5));
        assert_eq!(stof("abc"), None);
        assert_eq!(stof("1e50"), None);
        assert_eq!(stof("\"1\""), None);
        assert_eq!(strip_quotes("\"world\""), "world");
        assert_eq!(strip_quotes("x"), "");
        assert!(is_quoted("\"a\""));
        assert!(!is_quoted("\"\""));
        // "é" decomposed (e + U+0301) normalises to the composed form.
        assert_eq!(normalize_utf8("e\u{301}"), "\u{e9}");
    }

    #[test]
    fn defaults_and_minimal_world() {
        let mut b = builder();
        b.world_begin(loc(1)).unwrap();
        b.shape("sphere", vec![], loc(2)).unwrap();
        b.end_of_files().unwrap();
        let (d, _) = b.finish().unwrap();
        assert_eq!(d.camera.name, "perspective");
        assert_eq!(d.sampler.name, "zsobol");
        assert_eq!(d.filter.name, "gaussian");
        assert_eq!(d.integrator.name, "volpath");
        assert_eq!(d.accelerator.name, "bvh");
        assert_eq!(d.film.name, "rgb");
        assert_eq!(d.materials.len(), 1);
        assert_eq!(d.materials[0].name, "diffuse");
        assert_eq!(d.shapes.len(), 1);
        assert_eq!(d.shapes[0].material, MaterialRef::Index(0));
        assert!(d.shapes[0].render_from_object.is_identity());
    }

    #[test]
    fn missing_world_begin_is_deferred() {
        let mut b = builder();
        let e = b.end_of_files().unwrap_err();
        assert_eq!(e.message, FATAL_ERRORS_MESSAGE);
        assert_eq!(
            b.reporter().diagnostics[0].message,
            "End of files before \"WorldBegin\"."
        );
    }

    #[test]
    fn block_placement() {
        let mut b = builder();
        let e = b.shape("sphere", vec![], loc(3)).unwrap_err();
        assert_eq!(
            e.message,
            "Scene description must be inside world block; \"Shape\" is not allowed."
        );
        b.world_begin(loc(4)).unwrap();
        let e = b.camera("perspective", vec![], loc(5)).unwrap_err();
        assert_eq!(
            e.message,
            "Options cannot be set inside world block; \"Camera\" is not allowed."
        );
        assert_eq!(e.loc.unwrap().line, 5);
    }

    #[test]
    fn attribute_defaults_apply_and_are_scoped() {
        let mut b = builder();
        b.world_begin(loc(1)).unwrap();
        b.attribute_begin(loc(2)).unwrap();
        b.attribute("shape", vec![fparam("float", "radius", &[3.0])], loc(3))
            .unwrap();
        b.shape("sphere", vec![], loc(4)).unwrap();
        b.shape("sphere", vec![fparam("float", "radius", &[1.0])], loc(5))
            .unwrap();
        b.attribute_end(loc(6)).unwrap();
        b.shape("sphere", vec![], loc(7)).unwrap();
        let (d, _) = b.finish().unwrap();
        assert_eq!(
            d.shapes[0].parameters.get_one_float("radius", 0.0).unwrap(),
            3.0
        );
        assert_eq!(
            d.shapes[1].parameters.get_one_float("radius", 0.0).unwrap(),
            1.0
        );
        assert_eq!(
            d.shapes[2].parameters.get_one_float("radius", 0.5).unwrap(),
            0.5
        );
        for s in &d.shapes {
            s.parameters.report_unused().unwrap();
        }
    }

    #[test]
    fn named_material_and_texture_checks() {
        let mut b = builder();
        b.world_begin(loc(1)).unwrap();
        b.make_named_material("m", vec![sparam("string", "type", "diffuse")], loc(2))
            .unwrap();
        b.make_named_material("m", vec![sparam("string", "type", "diffuse")], loc(3))
            .unwrap();
        b.texture("t", "float", "constant", vec![], loc(4)).unwrap();
        b.texture("t", "float", "constant", vec![], loc(5)).unwrap();
        b.texture("t", "spectrum", "constant", vec![], loc(6))
            .unwrap();
        b.texture("u", "color", "constant", vec![], loc(7)).unwrap();
        let msgs: Vec<String> = b
            .reporter()
            .diagnostics
            .iter()
            .map(|d| d.message.clone())
            .collect();
        assert_eq!(
            msgs,
            vec![
                "m: named material redefined.",
                "Redefining texture \"t\".",
                "color: texture type unknown. Must be \"float\" or \"spectrum\".",
            ]
        );
        assert_eq!(b.finish().unwrap_err().message, FATAL_ERRORS_MESSAGE);
    }
}
