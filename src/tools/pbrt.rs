//! The `pbrt` command (pbrt-v4 `cmd/pbrt.cpp`, spec §1.1): its flags, usage
//! text and validity checks, and the three things a run can do today:
//!
//! * `--format`, `--toply`, `--upgrade`: parse with the
//!   [`FormattingTarget`] and print the rewritten scene to stdout (no banner).
//! * anything else: build the whole scene with [`BasicSceneBuilder`],
//!   create the render objects (`render::create_scene`), render on
//!   `--nthreads` threads (all cores by default) and write the image;
//!   `--stats` prints the time of each phase and the ray counts; Ctrl-C
//!   writes the image rendered so far and exits with status 130.
//!
//! Exit status: 0 for `--help` and a successful `--format`; 1 for a usage
//! error or a fatal scene error (`Error: file:line:col: message` on stderr,
//! as pbrt-v4's `ErrorExit`). Nothing here calls `process::exit`: [`main`] returns the code.
//!
//! Choices where this build differs from pbrt-v4:
//! * `--gpu` and `--gpu-device` exist only in pbrt-v4's CUDA builds (a CPU
//!   build calls them unknown arguments). We recognise them and say plainly
//!   that this build has no GPU renderer, exit 1.
//! * A lone `-` is accepted as "read stdin" (pbrt-v4's parser supports it
//!   but its argument loop rejects it).
//! * `--nthreads` must not be negative (pbrt-v4 would pass a negative count
//!   on to its thread pool).

use std::io::{self, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use crate::integrators::RenderStats;
use crate::render::{create_scene, render, RenderOutcome};

use crate::scene::builder::BasicSceneBuilder;
use crate::scene::description::{AnimatedShapeSceneEntity, MaterialRef, SceneDescription, ShapeSceneEntity};
use crate::scene::options::{Bounds2, LogLevel, PbrtOptions, RenderingCoordinateSystem};
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::parser::parse_files;
use crate::scene::tokenizer::os_error_text;
use crate::scene::writer::{FormatMode, FormattingTarget};
use crate::scene::{FileLoc, SceneError};
use crate::util::args::{split_list, Arg, ArgError, Args};
use crate::util::error::{Diagnostic, Reporter, Severity};

/// pbrt-v4's `NSpectrumSamples`, quoted in the usage text.
const N_SPECTRUM_SAMPLES: usize = 4;

/// The usage text (pbrt-v4's flags, defaults and grouping; printed to
/// stderr as pbrt-v4 does). `--gpu`/`--gpu-device` are absent, as in a
/// pbrt-v4 build without GPU support.
pub fn usage_text() -> String {
    format!(
        r#"usage: pbrt [<options>] <filename.pbrt...>

Rendering options:
  --cropwindow <x0,x1,y0,y1>    Crop the image to this window of [0,1]^2.
  --debugstart <values>         Tell the Integrator where to start rendering, for
                                faster debugging. (<values> depend on the
                                Integrator and come from its error message.)
  --disable-image-textures      Image textures always return their average value.
  --disable-pixel-jitter        Always sample pixels at their centers.
  --disable-texture-filtering   Point-sample all textures.
  --disable-wavelength-jitter   Always sample the same {n} wavelengths of light.
  --displacement-edge-scale <s> Scale the target triangle edge length used for
                                displacement by <s>. (Default: 1)
  --display-server <addr:port>  Send the image to the display server at this
                                address and port while it is rendered.
  --force-diffuse               Make every material diffuse.
  --fullscreen                  Render full screen. Only with --interactive.
  --help                        Print this help text.
  --interactive                 Interactive rendering mode.
  --mse-reference-image <file>  Reference image for computing the MSE.
  --mse-reference-out <file>    File that receives the MSE as a function of spp.
  --nthreads <num>              Number of threads to render with.
                                (Default: 0, all cores)
  --outfile <filename>          Write the final image to <filename>.
  --pixel <x,y>                 Render only this pixel.
  --pixelbounds <x0,x1,y0,y1>   Crop the image to these pixel coordinates.
  --pixelmaterial <x,y>         Print information about the material seen at the
                                center of this pixel.
  --pixelstats                  Record statistics for each pixel and write them as
                                extra images.
  --quick                       Lower several quality settings to render faster.
  --quiet                       Print nothing but error messages.
  --render-coord-sys <name>     Coordinate system to render in: "camera",
                                "cameraworld", or "world". (Default: "cameraworld")
  --seed <n>                    Random number generator seed. (Default: 0)
  --stats                       Print statistics when rendering is done.
  --spp <n>                     Override the number of pixel samples given in the
                                scene description.
  --wavefront                   Use the wavefront volumetric path integrator.
  --write-partial-images        Write the current image to disk periodically, not
                                only at the end. (Default: off)

Logging options:
  --log-file <filename>         Write log messages to <filename> rather than to
                                standard error. Implies --log-level verbose.
  --log-level <level>           Log messages at or above <level>: "verbose",
                                "error", or "fatal". (Default: "error")
  --log-utilization             Log processor and memory use periodically (at the
                                verbose level).

Reformatting options:
  --format                      Print the input file(s), reformatted, to standard
                                output. Does not render an image.
  --toply                       Like --format, and also move every triangle mesh
                                into a PLY file. Does not render an image.
  --upgrade                     Convert a pbrt-v3 scene to pbrt-v4's format.
"#,
        n = N_SPECTRUM_SAMPLES
    )
}

/// What the command line asks for, after parsing.
#[derive(Clone, Debug, PartialEq)]
pub struct CommandLine {
    pub options: PbrtOptions,
    /// Scene files in order; empty means stdin, as does `-`.
    pub filenames: Vec<String>,
    pub format: bool,
    pub to_ply: bool,
    /// `--log-level` as given; checked by [`check_options`].
    pub log_level: String,
    /// `--render-coord-sys` as given; checked by [`check_options`].
    pub render_coord_sys: String,
}

impl Default for CommandLine {
    fn default() -> Self {
        CommandLine {
            options: PbrtOptions::default(),
            filenames: Vec::new(),
            format: false,
            to_ply: false,
            log_level: "error".to_string(),
            render_coord_sys: "cameraworld".to_string(),
        }
    }
}

impl CommandLine {
    /// `--format`, `--toply` or `--upgrade`: print, do not render.
    pub fn is_reformatting(&self) -> bool {
        self.format || self.to_ply || self.options.upgrade
    }
}

/// The outcome of reading the arguments.
#[derive(Clone, Debug, PartialEq)]
#[allow(clippy::large_enum_variant)] // made once per run
pub enum Parsed {
    /// `--help`, `-help` or `-h`: print the usage, exit 0.
    Help,
    Run(CommandLine),
}

/// A command-line error, printed as `pbrt: <message>` followed by the
/// usage text, exit 1 (pbrt-v4's `usage(msg)`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UsageError(pub String);

impl From<ArgError> for UsageError {
    fn from(e: ArgError) -> Self {
        UsageError(e.to_string())
    }
}

impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// Reads the arguments (without the program name) as pbrt-v4's argument
/// loop does, including its per-flag count messages for the list flags.
pub fn parse_command_line(args: &[String]) -> Result<Parsed, UsageError> {
    let mut cl = CommandLine::default();
    let mut a = Args::new(args.iter().cloned());
    while let Some(arg) = a.next() {
        let raw = match arg {
            Arg::Positional(f) => {
                cl.filenames.push(f);
                continue;
            }
            Arg::Option(raw) => raw,
        };
        let o = &mut cl.options;

        // The list flags are read as strings, then split, so each has its
        // own count message (cmd/pbrt.cpp).
        if let Some(s) = a.value::<String>("cropwindow")? {
            let c = split_list::<f32>(&s).unwrap_or_default();
            let [x0, x1, y0, y1] = c[..] else {
                return Err(UsageError("Didn't find four values after --cropwindow".into()));
            };
            o.crop_window = Some(Bounds2 { min: [x0, y0], max: [x1, y1] });
        } else if let Some(s) = a.value::<String>("pixel")? {
            let p = split_list::<i32>(&s).unwrap_or_default();
            let [x, y] = p[..] else {
                return Err(UsageError("Didn't find two values after --pixel".into()));
            };
            let (Some(x1), Some(y1)) = (x.checked_add(1), y.checked_add(1)) else {
                return Err(UsageError(format!("invalid value \"{}\" for --pixel argument", s)));
            };
            o.pixel_bounds = Some(Bounds2 { min: [x, y], max: [x1, y1] });
        } else if let Some(s) = a.value::<String>("pixelbounds")? {
            let p = split_list::<i32>(&s).unwrap_or_default();
            let [x0, x1, y0, y1] = p[..] else {
                return Err(UsageError("Didn't find four integer values after --pixelbounds".into()));
            };
            o.pixel_bounds = Some(Bounds2 { min: [x0, y0], max: [x1, y1] });
        } else if let Some(s) = a.value::<String>("pixelmaterial")? {
            let p = split_list::<i32>(&s).unwrap_or_default();
            let [x, y] = p[..] else {
                return Err(UsageError("Didn't find two values after --pixelmaterial".into()));
            };
            o.pixel_material = Some([x, y]);
        } else if a.is("gpu") || a.is("gpudevice") {
            // Read the value too, so `--gpu-device x` is reported as the
            // value error a GPU build would give first.
            if a.is("gpudevice") {
                let _: Option<i32> = a.value("gpu-device")?;
            } else {
                let _: Option<bool> = a.value("gpu")?;
            }
            return Err(UsageError(format!(
                "{}: this build of pbrt-rs has no GPU renderer (pbrt-v4 has --gpu and \
                 --gpu-device only when built with CUDA)",
                raw
            )));
        } else if a.set("debugstart", &mut o.debug_start)?
            || a.set("disable-image-textures", &mut o.disable_image_textures)?
            || a.set("disable-pixel-jitter", &mut o.disable_pixel_jitter)?
            || a.set("disable-texture-filtering", &mut o.disable_texture_filtering)?
            || a.set("disable-wavelength-jitter", &mut o.disable_wavelength_jitter)?
            || a.set("displacement-edge-scale", &mut o.displacement_edge_scale)?
            || a.set("display-server", &mut o.display_server)?
            || a.set("force-diffuse", &mut o.force_diffuse)?
            || a.set("format", &mut cl.format)?
            || a.set("log-level", &mut cl.log_level)?
            || a.set("log-utilization", &mut o.log_utilization)?
            || a.set("log-file", &mut o.log_file)?
            || a.set("interactive", &mut o.interactive)?
            || a.set("fullscreen", &mut o.fullscreen)?
            || a.set("mse-reference-image", &mut o.mse_reference_image)?
            || a.set("mse-reference-out", &mut o.mse_reference_output)?
            || a.set("nthreads", &mut o.n_threads)?
            || a.set("outfile", &mut o.image_file)?
            || a.set("pixelstats", &mut o.record_pixel_statistics)?
            || a.set("quick", &mut o.quick_render)?
            || a.set("quiet", &mut o.quiet)?
            || a.set("render-coord-sys", &mut cl.render_coord_sys)?
            || a.set("seed", &mut o.seed)?
            || a.set("spp", &mut o.pixel_samples)?
            || a.set("stats", &mut o.print_statistics)?
            || a.set("toply", &mut cl.to_ply)?
            || a.set("wavefront", &mut o.wavefront)?
            || a.set("write-partial-images", &mut o.write_partial_images)?
            || a.set("upgrade", &mut o.upgrade)?
        {
            // Stored.
        } else if a.is_help() {
            return Ok(Parsed::Help);
        } else {
            return Err(a.unknown().into());
        }
    }
    Ok(Parsed::Run(cl))
}

/// The checks pbrt-v4 makes after printing its banner, in its order. An
/// `Err` is fatal (`Error: <message>`, exit 1); warnings go to `reporter`.
/// Resolves `--render-coord-sys` and `--log-level` into the options.
pub fn check_options(cl: &mut CommandLine, reporter: &mut Reporter) -> Result<(), String> {
    let o = &mut cl.options;
    o.rendering_space = RenderingCoordinateSystem::from_name(&cl.render_coord_sys)
        .ok_or_else(|| format!("{}: unknown rendering coordinate system.", cl.render_coord_sys))?;

    if o.mse_reference_image.is_some() && o.mse_reference_output.is_none() {
        return Err("Must provide MSE reference output filename via --mse-reference-out".into());
    }
    if o.mse_reference_output.is_some() && o.mse_reference_image.is_none() {
        return Err("Must provide MSE reference image via --mse-reference-image".into());
    }
    // `use_gpu` cannot be set in this build, so pbrt-v4's two --gpu
    // warnings never apply.
    if o.pixel_material.is_some() && o.wavefront {
        reporter.warning(None, "Disabling --wavefront since --pixelmaterial was specified.");
        o.wavefront = false;
    }
    if o.interactive && !(o.use_gpu || o.wavefront) {
        return Err("The --interactive option is only supported with the --gpu and --wavefront integrators.".into());
    }
    if o.fullscreen && !o.interactive {
        return Err("The --fullscreen option is only supported in interactive mode".into());
    }
    if o.interactive && o.quick_render {
        return Err("The --quick option is not supported in interactive mode".into());
    }

    // pbrt-v4's InitLogging: the log file is opened (and forces verbose)
    // before the level is checked.
    let level = match cl.log_level.as_str() {
        "verbose" => Some(LogLevel::Verbose),
        "error" => Some(LogLevel::Error),
        "fatal" => Some(LogLevel::Fatal),
        _ => None,
    };
    o.log_level = level.unwrap_or_default();
    if let Some(path) = &o.log_file {
        if let Err(e) = std::fs::File::create(path) {
            return Err(format!("{}: {}", path, os_error_text(&e)));
        }
        o.log_level = LogLevel::Verbose;
    }
    if level.is_none() {
        return Err("Invalid --log-level specified.".into());
    }
    Ok(())
}

/// The banner pbrt-v4 prints before anything else (unless `--quiet` or a
/// reformatting mode), with our name and version.
pub fn banner() -> String {
    let mut s = format!("pbrt-rs version {} (pbrt version 4 compatible)\n", env!("CARGO_PKG_VERSION"));
    if cfg!(debug_assertions) {
        s.push_str("*** DEBUG BUILD ***\n");
    }
    s.push_str(
        "pbrt-v4 is Copyright (c)1998-2021 Matt Pharr, Wenzel Jakob, and Greg Humphreys.\n\
         The source code to pbrt (but *not* the book contents) is covered by the Apache 2.0 License.\n\
         See the file LICENSE.txt for the conditions of the license.\n",
    );
    s
}

/// Prints a fatal error as pbrt-v4's `ErrorExit` does (always, even with
/// `--quiet`), and gives the exit status.
fn fatal(loc: Option<&FileLoc>, message: &str) -> i32 {
    let d = Diagnostic { severity: Severity::Error, loc: loc.cloned(), message: message.to_string() };
    eprintln!("{}", d.colored());
    1
}

fn fatal_scene(e: &SceneError) -> i32 {
    fatal(e.loc.as_ref(), &e.message)
}

fn print_usage(message: Option<&str>) {
    let mut err = io::stderr().lock();
    if let Some(m) = message {
        let _ = write!(err, "pbrt: {}\n\n", m);
    }
    let _ = err.write_all(usage_text().as_bytes());
}

/// The whole `pbrt` command. `args` excludes the program name. Returns the
/// exit status.
pub fn main(args: Vec<String>) -> i32 {
    let mut cl = match parse_command_line(&args) {
        Ok(Parsed::Help) => {
            print_usage(None);
            return 0;
        }
        Ok(Parsed::Run(cl)) => cl,
        Err(UsageError(m)) => {
            print_usage(Some(&m));
            return 1;
        }
    };

    if !cl.options.quiet && !cl.is_reformatting() {
        let mut out = io::stdout().lock();
        let _ = out.write_all(banner().as_bytes());
        let _ = out.flush();
    }

    // Startup warnings are printed before --quiet takes effect, as in
    // pbrt-v4 (its SuppressErrorMessages comes later, in InitPBRT).
    let mut startup = Reporter::stderr(false);
    if let Err(m) = check_options(&mut cl, &mut startup) {
        return fatal(None, &m);
    }

    if cl.is_reformatting() {
        run_formatting(&cl)
    } else {
        run_scene(&cl)
    }
}

/// `--format` / `--toply` / `--upgrade`: the rewritten scene goes to
/// stdout, PLY files (for `--toply`) to the current directory.
fn run_formatting(cl: &CommandLine) -> i32 {
    let mode = FormatMode { to_ply: cl.to_ply, upgrade: cl.options.upgrade, ..FormatMode::default() };
    let out: Box<dyn Write> = Box::new(io::stdout().lock());
    let mut target = FormattingTarget::new(mode, out, Reporter::stderr(cl.options.quiet));
    let parsed = parse_files(&mut target, &cl.filenames);
    let finished = target.finish();
    match parsed.and(finished.result) {
        Ok(()) => 0,
        Err(e) => fatal_scene(&e),
    }
}

/// Set by Ctrl-C: the render stops and writes what it has.
static CANCEL: AtomicBool = AtomicBool::new(false);

/// Installs the Ctrl-C handler once per process: the first press asks the
/// render to stop and write the image so far, a second one exits at once.
fn install_interrupt_handler() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        let _ = ctrlc::set_handler(|| {
            if CANCEL.swap(true, Ordering::SeqCst) {
                std::process::exit(130);
            }
        });
    });
}

/// A plain run: build the scene, create the render objects, render, write
/// the image (pbrt-v4 `RenderCPU`).
fn run_scene(cl: &CommandLine) -> i32 {
    let t_start = Instant::now();
    let mut builder = BasicSceneBuilder::new(cl.options.clone(), Reporter::stderr(cl.options.quiet));
    if let Err(e) = parse_files(&mut builder, &cl.filenames) {
        return fatal_scene(&e);
    }
    let (description, mut reporter) = match builder.finish() {
        Ok(r) => r,
        Err(e) => return fatal_scene(&e),
    };
    if let Err(e) = preflight(&description, &mut reporter) {
        return fatal_scene(&e);
    }
    let t_parse = t_start.elapsed();
    let threads = match description.options.n_threads {
        0 => std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
        n => n,
    };
    let pool = match rayon::ThreadPoolBuilder::new().num_threads(threads).build() {
        Ok(p) => p,
        Err(e) => return fatal(None, &format!("unable to start {} threads: {}", threads, e)),
    };
    let t_create_start = Instant::now();
    let created = match create_scene(&description, &mut reporter) {
        Ok(c) => c,
        Err(e) => return fatal_scene(&e),
    };
    let t_create = t_create_start.elapsed();
    if let Some(p) = description.options.pixel_material {
        return match pixel_material_report(&created, p, &mut reporter) {
            Ok(text) => {
                let _ = io::stdout().lock().write_all(text.as_bytes());
                0
            }
            Err(m) => fatal(None, &m),
        };
    }
    install_interrupt_handler();
    CANCEL.store(false, Ordering::SeqCst);
    let stats = RenderStats::default();
    let outcome = match pool.install(|| render(&created, &CANCEL, &stats)) {
        Ok(o) => o,
        Err(m) => return fatal(None, &m),
    };
    if description.options.print_statistics {
        let mut out = io::stdout().lock();
        let _ = out.write_all(statistics_text(&outcome, t_parse.as_secs_f64(), t_create.as_secs_f64(), threads).as_bytes());
    }
    if outcome.interrupted {
        eprintln!(
            "pbrt: interrupted; wrote the image rendered so far ({} samples per pixel).",
            outcome.spp
        );
        return 130;
    }
    0
}

fn format_vec(v: glam::Vec3) -> String {
    format!("[ {}, {}, {} ]", v.x, v.y, v.z)
}

/// `--pixelmaterial x,y` (pbrt-v4 `RenderCPU`): follows the ray through the
/// centre of pixel (x, y) and prints, for each surface it meets, the
/// world-space point and normals, the distance from the camera and the
/// material (its name if it has one). Interface surfaces are passed with a
/// warning (pbrt-v4 warns and then loops on the same hit forever).
pub fn pixel_material_report(
    created: &crate::render::CreatedScene,
    p: [i32; 2],
    reporter: &mut Reporter,
) -> Result<String, String> {
    use crate::cameras::CameraSample;
    use crate::spectrum::SampledWavelengths;
    let scene = &created.scene;
    let lambda = SampledWavelengths::sample_uniform(0.5);
    let cs = CameraSample {
        p_film: glam::Vec2::new(p[0] as f32 + 0.5, p[1] as f32 + 0.5),
        p_lens: glam::Vec2::splat(0.5),
        time: 0.5,
        filter_weight: 1.0,
    };
    let cr = scene.camera.generate_ray(cs, &lambda).ok_or("Unable to generate camera ray for specified pixel.")?;
    let world = *scene.camera.camera_transform().world_from_render();
    let mut out = String::new();
    let mut ray = cr.ray;
    let mut depth = 1;
    // Each step passes one surface; the bound keeps a degenerate scene finite.
    for _ in 0..1000 {
        let Some(hit) = scene.aggregate.intersect(&ray, f32::INFINITY) else {
            if depth == 1 {
                return Err("No geometry visible at specified pixel.".into());
            }
            break;
        };
        let si = hit.si;
        match si.material {
            None => reporter.warning(None, "Ignoring \"interface\" material at intersection."),
            Some(id) => {
                out += &format!("Intersection depth {}\n", depth);
                out += &format!("World-space p: {}\n", format_vec(world.apply_point(si.p())));
                out += &format!("World-space n: {}\n", format_vec(world.apply_normal(si.n)));
                out += &format!("World-space ns: {}\n", format_vec(world.apply_normal(si.shading.n)));
                out += &format!("Distance from camera: {:.6}\n", si.p().distance(cr.ray.o));
                match scene.materials.named.iter().find(|(_, &m)| m == id) {
                    Some((name, _)) => out += &format!("Named material: {}\n\n", name),
                    None => out += &format!("{:?}\n\n", scene.materials.all[id as usize]),
                }
                depth += 1;
            }
        }
        ray = si.spawn_ray(ray.d);
    }
    Ok(out)
}

/// What `--stats` prints: time per phase and the ray counts.
pub fn statistics_text(o: &RenderOutcome, parse_s: f64, create_s: f64, threads: usize) -> String {
    let c = &o.counters;
    let rays = c.intersection_tests + c.shadow_tests;
    let line = |name: &str, v: String| format!("    {:<42}{:>16}\n", name, v);
    let mut s = String::from("Statistics:\n");
    s += "  Time\n";
    s += &line("Parsing and checks", format!("{:.3} s", parse_s));
    s += &line("Scene creation (objects, accelerators)", format!("{:.3} s", create_s));
    s += &line("Rendering", format!("{:.3} s", o.seconds));
    s += "  Integrator\n";
    s += &line("Threads", threads.to_string());
    s += &line("Samples per pixel", o.spp.to_string());
    s += &line("Camera rays traced", c.camera_rays.to_string());
    s += &line("Path vertices", c.path_vertices.to_string());
    s += "  Intersections\n";
    s += &line("Regular ray intersection tests", c.intersection_tests.to_string());
    s += &line("Shadow ray intersection tests", c.shadow_tests.to_string());
    s += &line("Rays per second", format!("{:.0}", rays as f64 / o.seconds.max(1e-9)));
    s
}

/// The checks pbrt-v4 makes when it turns the scene description into
/// render objects (`cpu/render.cpp RenderCPU` calling `BasicScene`'s
/// `CreateTextures`, `CreateLights`, `CreateMaterials`, `CreateAggregate`),
/// limited to those that need no render object: references by name that
/// were never defined, and the area-light rules. They run in pbrt-v4's
/// order, so the first fatal error is the one pbrt-v4 would stop at (among
/// these). The renderer's object creation takes them over.
pub fn preflight(scene: &SceneDescription, reporter: &mut Reporter) -> Result<(), SceneError> {
    // CreateTextures.
    if scene.missing_textures > 0 {
        return Err(SceneError::msg(format!("{} missing textures", scene.missing_textures)));
    }

    let named_material_type = |name: &str| -> Option<String> {
        scene
            .named_material(name)
            .map(|m| m.parameters.find("type", "string").and_then(|p| p.strings.first().cloned()).unwrap_or_default())
    };
    let material_of = |m: &MaterialRef, loc: &FileLoc| -> Result<String, SceneError> {
        match m {
            MaterialRef::Named(n) => {
                named_material_type(n).ok_or_else(|| SceneError::at(loc, format!("{}: no named material defined.", n)))
            }
            MaterialRef::Index(i) => Ok(scene.materials.get(*i).map(|m| m.name.clone()).unwrap_or_default()),
        }
    };
    let find_medium = |name: &str, loc: &FileLoc| -> Result<(), SceneError> {
        if name.is_empty() || scene.media.contains_key(name) {
            Ok(())
        } else {
            Err(SceneError::at(loc, format!("{}: medium not defined", name)))
        }
    };
    let alpha_texture = |params: &ParameterDictionary, loc: &FileLoc| -> Result<(), SceneError> {
        if let Some(p) = params.find("alpha", "texture") {
            let name = p.strings.first().map(String::as_str).unwrap_or_default();
            if scene.float_texture(name).is_none() {
                return Err(SceneError::at(
                    loc,
                    format!("{}: couldn't find float texture for \"alpha\" parameter.", name),
                ));
            }
        }
        Ok(())
    };

    // CreateLights: the shapes that carry area lights.
    for sh in scene.shapes.iter().filter(|s| s.light_index.is_some()) {
        let material = material_of(&sh.material, &sh.loc)?;
        if matches!(material.as_str(), "interface" | "none" | "") {
            reporter.warning(Some(&sh.loc), "Ignoring area light specification for shape with \"interface\" material.");
            continue;
        }
        alpha_texture(&sh.parameters, &sh.loc)?;
        find_medium(&sh.inside_medium, &sh.loc)?;
        find_medium(&sh.outside_medium, &sh.loc)?;
    }

    // CreateMaterials: named materials need a type.
    for (name, m) in &scene.named_materials {
        if named_material_type(name).unwrap_or_default().is_empty() {
            return Err(SceneError::new(
                m.loc.as_ref(),
                format!("{}: \"string type\" not provided in named material's parameters.", name),
            ));
        }
    }

    // CreateAggregate: shapes, animated shapes, instance definitions, uses.
    let check_shapes = |shapes: &[ShapeSceneEntity], animated: &[AnimatedShapeSceneEntity]| {
        for sh in shapes {
            alpha_texture(&sh.parameters, &sh.loc)?;
            material_of(&sh.material, &sh.loc)?;
            find_medium(&sh.inside_medium, &sh.loc)?;
            find_medium(&sh.outside_medium, &sh.loc)?;
        }
        for sh in animated {
            alpha_texture(&sh.parameters, &sh.loc)?;
            material_of(&sh.material, &sh.loc)?;
            find_medium(&sh.inside_medium, &sh.loc)?;
            find_medium(&sh.outside_medium, &sh.loc)?;
            if sh.light_index.is_some() {
                return Err(SceneError::at(&sh.loc, "Animated area lights are not supported."));
            }
        }
        Ok::<(), SceneError>(())
    };
    check_shapes(&scene.shapes, &scene.animated_shapes)?;
    for def in scene.instance_definitions.values() {
        check_shapes(&def.shapes, &def.animated_shapes)?;
    }
    for inst in &scene.instances {
        if !scene.instance_definitions.contains_key(&inst.name) {
            return Err(SceneError::at(&inst.loc, format!("{}: object instance not defined", inst.name)));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(args: &[&str]) -> Result<Parsed, UsageError> {
        let v: Vec<String> = args.iter().map(|s| s.to_string()).collect();
        parse_command_line(&v)
    }

    fn run(args: &[&str]) -> CommandLine {
        match parse(args) {
            Ok(Parsed::Run(cl)) => cl,
            other => panic!("{:?}: {:?}", args, other),
        }
    }

    fn err(args: &[&str]) -> String {
        match parse(args) {
            Err(UsageError(m)) => m,
            other => panic!("{:?}: expected an error, got {:?}", args, other),
        }
    }

    #[test]
    fn defaults_are_pbrt_v4s() {
        let cl = run(&[]);
        assert_eq!(cl.options, PbrtOptions::default());
        assert!(cl.filenames.is_empty());
        assert_eq!(cl.log_level, "error");
        assert_eq!(cl.render_coord_sys, "cameraworld");
    }

    #[test]
    fn every_flag_lands_in_its_field() {
        let cl = run(&[
            "--cropwindow",
            "0.25,0.75,0,0.5",
            "--debugstart",
            "1,2,3",
            "--disable-image-textures",
            "--disable-pixel-jitter",
            "--disable-texture-filtering",
            "--disable-wavelength-jitter",
            "--displacement-edge-scale",
            "2.5",
            "--display-server",
            "localhost:14158",
            "--force-diffuse",
            "--log-level",
            "verbose",
            "--log-utilization",
            "--log-file",
            "log.txt",
            "--mse-reference-image",
            "ref.exr",
            "--mse-reference-out",
            "mse.txt",
            "--nthreads",
            "3",
            "--outfile",
            "out.exr",
            "--pixelmaterial",
            "5,6",
            "--pixelstats",
            "--quick",
            "--quiet",
            "--render-coord-sys",
            "world",
            "--seed",
            "-7",
            "--spp",
            "64",
            "--stats",
            "--wavefront",
            "--write-partial-images",
            "a.pbrt",
            "b.pbrt",
        ]);
        let o = &cl.options;
        assert_eq!(o.crop_window, Some(Bounds2 { min: [0.25, 0.0], max: [0.75, 0.5] }));
        assert_eq!(o.debug_start.as_deref(), Some("1,2,3"));
        assert!(o.disable_image_textures && o.disable_pixel_jitter);
        assert!(o.disable_texture_filtering && o.disable_wavelength_jitter);
        assert_eq!(o.displacement_edge_scale, 2.5);
        assert_eq!(o.display_server.as_deref(), Some("localhost:14158"));
        assert!(o.force_diffuse && o.log_utilization && o.record_pixel_statistics);
        assert_eq!(cl.log_level, "verbose");
        assert_eq!(o.log_file.as_deref(), Some("log.txt"));
        assert_eq!(o.mse_reference_image.as_deref(), Some("ref.exr"));
        assert_eq!(o.mse_reference_output.as_deref(), Some("mse.txt"));
        assert_eq!(o.n_threads, 3);
        assert_eq!(o.image_file.as_deref(), Some("out.exr"));
        assert_eq!(o.pixel_material, Some([5, 6]));
        assert!(o.quick_render && o.quiet && o.print_statistics && o.wavefront && o.write_partial_images);
        assert_eq!(cl.render_coord_sys, "world");
        assert_eq!(o.seed, -7);
        assert_eq!(o.pixel_samples, Some(64));
        assert_eq!(cl.filenames, ["a.pbrt", "b.pbrt"]);
        assert!(!cl.is_reformatting());
    }

    #[test]
    fn reformatting_flags() {
        assert!(run(&["--format"]).format);
        assert!(run(&["--toply"]).to_ply);
        assert!(run(&["--upgrade"]).options.upgrade);
        assert!(run(&["-upgrade=true"]).is_reformatting());
        assert!(!run(&["--format=false"]).is_reformatting());
    }

    #[test]
    fn pixel_and_pixelbounds_are_half_open_boxes() {
        assert_eq!(run(&["--pixel", "3,4"]).options.pixel_bounds, Some(Bounds2 { min: [3, 4], max: [4, 5] }));
        assert_eq!(run(&["--pixelbounds=1,9,2,8"]).options.pixel_bounds, Some(Bounds2 { min: [1, 2], max: [9, 8] }));
        assert_eq!(err(&["--pixel", "2147483647,0"]), "invalid value \"2147483647,0\" for --pixel argument");
    }

    #[test]
    fn list_count_messages() {
        assert_eq!(err(&["--cropwindow", "0,1,0"]), "Didn't find four values after --cropwindow");
        assert_eq!(err(&["--cropwindow", "0,1,0,x"]), "Didn't find four values after --cropwindow");
        assert_eq!(err(&["--pixel", "1"]), "Didn't find two values after --pixel");
        assert_eq!(err(&["--pixelbounds", "1,2,3"]), "Didn't find four integer values after --pixelbounds");
        assert_eq!(err(&["--pixelmaterial", "1,2,3"]), "Didn't find two values after --pixelmaterial");
        assert_eq!(err(&["--cropwindow="]), "invalid value \"\" for --cropwindow argument");
    }

    #[test]
    fn value_errors() {
        assert_eq!(err(&["--spp"]), "missing value after --spp argument");
        assert_eq!(err(&["--nThreads"]), "missing value after --nThreads argument");
        assert_eq!(err(&["--spp", "x"]), "invalid value \"x\" for --spp argument");
        assert_eq!(err(&["--nthreads", "-2"]), "invalid value \"-2\" for --nthreads argument");
        assert_eq!(err(&["--quick=maybe"]), "invalid value \"maybe\" for --quick argument");
        assert_eq!(
            err(&["--displacement-edge-scale", "big"]),
            "invalid value \"big\" for --displacement-edge-scale argument"
        );
        assert_eq!(err(&["--bogus"]), "argument \"--bogus\" unknown");
        assert!(err(&["--gpu"]).contains("no GPU renderer"));
        assert!(err(&["--gpu-device", "0"]).contains("no GPU renderer"));
        assert_eq!(err(&["--gpu-device", "x"]), "invalid value \"x\" for --gpu-device argument");
    }

    #[test]
    fn help() {
        assert_eq!(parse(&["--help"]), Ok(Parsed::Help));
        assert_eq!(parse(&["-h"]), Ok(Parsed::Help));
        assert_eq!(parse(&["-help"]), Ok(Parsed::Help));
        // Help wins only when reached: an earlier error comes first.
        assert!(parse(&["--bogus", "--help"]).is_err());
    }

    #[test]
    fn usage_lists_every_flag() {
        let u = usage_text();
        for flag in [
            "cropwindow",
            "debugstart",
            "disable-image-textures",
            "disable-pixel-jitter",
            "disable-texture-filtering",
            "disable-wavelength-jitter",
            "displacement-edge-scale",
            "display-server",
            "force-diffuse",
            "fullscreen",
            "help",
            "interactive",
            "mse-reference-image",
            "mse-reference-out",
            "nthreads",
            "outfile",
            "pixel ",
            "pixelbounds",
            "pixelmaterial",
            "pixelstats",
            "quick",
            "quiet",
            "render-coord-sys",
            "seed",
            "stats",
            "spp",
            "wavefront",
            "write-partial-images",
            "log-file",
            "log-level",
            "log-utilization",
            "format",
            "toply",
            "upgrade",
        ] {
            assert!(u.contains(&format!("  --{}", flag)), "usage lacks --{}", flag);
        }
        assert!(u.contains("same 4 wavelengths"));
    }

    fn checked(args: &[&str]) -> Result<CommandLine, String> {
        let mut cl = run(args);
        let mut r = Reporter::silent();
        check_options(&mut cl, &mut r).map(|_| cl)
    }

    #[test]
    fn validity_checks() {
        assert_eq!(
            checked(&["--render-coord-sys", "camera"]).unwrap().options.rendering_space,
            RenderingCoordinateSystem::Camera
        );
        assert_eq!(
            checked(&["--render-coord-sys", "bogus"]).unwrap_err(),
            "bogus: unknown rendering coordinate system."
        );
        assert_eq!(
            checked(&["--mse-reference-image", "a.exr"]).unwrap_err(),
            "Must provide MSE reference output filename via --mse-reference-out"
        );
        assert_eq!(
            checked(&["--mse-reference-out", "a.txt"]).unwrap_err(),
            "Must provide MSE reference image via --mse-reference-image"
        );
        assert!(checked(&["--mse-reference-out", "a.txt", "--mse-reference-image", "a.exr"]).is_ok());
        assert_eq!(
            checked(&["--interactive"]).unwrap_err(),
            "The --interactive option is only supported with the --gpu and --wavefront integrators."
        );
        assert!(checked(&["--interactive", "--wavefront"]).is_ok());
        assert_eq!(
            checked(&["--interactive", "--wavefront", "--quick"]).unwrap_err(),
            "The --quick option is not supported in interactive mode"
        );
        assert_eq!(
            checked(&["--fullscreen"]).unwrap_err(),
            "The --fullscreen option is only supported in interactive mode"
        );
        assert_eq!(checked(&["--log-level", "warning"]).unwrap_err(), "Invalid --log-level specified.");
        assert_eq!(checked(&["--log-level", "fatal"]).unwrap().options.log_level, LogLevel::Fatal);
    }

    #[test]
    fn pixelmaterial_turns_off_wavefront_with_a_warning() {
        let mut cl = run(&["--pixelmaterial", "1,1", "--wavefront"]);
        let mut r = Reporter::silent();
        check_options(&mut cl, &mut r).unwrap();
        assert!(!cl.options.wavefront);
        assert_eq!(r.warnings().count(), 1);
    }

    #[test]
    fn log_file_is_created_and_forces_verbose() {
        let dir = std::env::temp_dir().join(format!("pbrt-rs-logfile-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("log.txt");
        let p = path.to_string_lossy().into_owned();
        let cl = checked(&["--log-file", &p]).unwrap();
        assert_eq!(cl.options.log_level, LogLevel::Verbose);
        assert!(path.exists());
        let missing = dir.join("no/such/dir/log.txt").to_string_lossy().into_owned();
        let e = checked(&["--log-file", &missing]).unwrap_err();
        assert_eq!(e, format!("{}: No such file or directory", missing));
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
