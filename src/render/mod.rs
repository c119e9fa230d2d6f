//! From a parsed scene to an image (pbrt-v4 `scene.cpp` object creation,
//! `cpu/render.cpp`, `cpu/integrators.cpp`'s render loop).

pub mod spectra;
pub mod primitives;
pub mod waves;
pub mod scene;

use std::sync::atomic::AtomicBool;

use crate::integrators::RenderStats;
use crate::scene::builder::BasicSceneBuilder;
use crate::scene::description::SceneDescription;
use crate::scene::options::PbrtOptions;
use crate::scene::parser::parse_string;
use crate::util::error::Reporter;

pub use waves::{render, RenderOutcome};
pub use scene::{create_scene, CreatedScene, RenderScene};

/// The scene description of a scene text (as `pbrt` would build it from a
/// file in `search_dir`).
pub fn describe_string(
    text: &str,
    options: PbrtOptions,
    search_dir: Option<&std::path::Path>,
) -> Result<(SceneDescription, Reporter), crate::scene::SceneError> {
    let mut builder = BasicSceneBuilder::new(options, Reporter::silent());
    if let Some(d) = search_dir {
        crate::scene::ParserTarget::set_search_directory(&mut builder, Some(d));
    }
    parse_string(&mut builder, text)?;
    builder.finish()
}

/// Creates the render objects of `desc` and renders it, writing the film's
/// image; what `pbrt scene.pbrt` does after parsing.
pub fn render_description(desc: &SceneDescription, reporter: &mut Reporter) -> Result<RenderOutcome, String> {
    let created = create_scene(desc, reporter).map_err(|e| e.to_string())?;
    let stats = RenderStats::default();
    render(&created, &AtomicBool::new(false), &stats)
}
