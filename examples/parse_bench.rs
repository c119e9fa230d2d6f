//! Parse benchmark: throughput and peak memory of the scene parser.
//!
//! `cargo run --release --example parse_bench -- [--mb 200] [--keep DIR]
//! [--targets null,builder]`
//!
//! Generates two scenes (in a temporary folder, or in DIR with `--keep`,
//! where existing files of the right size are reused):
//! - `mesh.pbrt`: one `trianglemesh` of at least `--mb` megabytes of text
//!   (P, N, uv, indices), numbers written as exporters write them;
//! - `directives.pbrt`: 100,000 small directives (AttributeBegin/End,
//!   Translate, Material, Shape "sphere", LightSource).
//!
//! Each (scene, target) pair runs in a child process of this program so that
//! its peak resident memory (VmHWM in /proc/self/status) is its own. The
//! report gives file size, time, MB/s (10^6 bytes), peak RSS, the size of
//! the parsed numeric data (4 bytes per number) and peak / numeric.
//! Times are wall clock and this thread's CPU time (steadier on a shared
//! machine).
//!
//! Targets: `null` (tokenize + parse into a target that drops everything)
//! and `builder` (parse + `BasicSceneBuilder`, the scene description).
//! Adding a target is one arm in [`run_target`].

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use pbrt::scene::parser::parse_files;
use pbrt::scene::{ActiveTransform, FileLoc, ParsedParameterVector, ParserTarget, Result};

const DIRECTIVE_COUNT: usize = 100_000;

/// Drops everything, counting the numbers it is given.
#[derive(Default)]
struct NullTarget {
    numbers: u64,
}

impl NullTarget {
    fn take(&mut self, p: ParsedParameterVector) -> Result<()> {
        for q in &p {
            self.numbers += (q.floats.len() + q.ints.len()) as u64;
        }
        Ok(())
    }
}

impl ParserTarget for NullTarget {
    fn option(&mut self, _: &str, _: &str, _: FileLoc) -> Result<()> {
        Ok(())
    }
    fn identity(&mut self, _: FileLoc) -> Result<()> {
        Ok(())
    }
    fn translate(&mut self, _: [f32; 3], _: FileLoc) -> Result<()> {
        self.numbers += 3;
        Ok(())
    }
    fn rotate(&mut self, _: f32, _: [f32; 3], _: FileLoc) -> Result<()> {
        self.numbers += 4;
        Ok(())
    }
    fn scale(&mut self, _: [f32; 3], _: FileLoc) -> Result<()> {
        self.numbers += 3;
        Ok(())
    }
    fn look_at(&mut self, _: [f32; 3], _: [f32; 3], _: [f32; 3], _: FileLoc) -> Result<()> {
        self.numbers += 9;
        Ok(())
    }
    fn concat_transform(&mut self, _: [f32; 16], _: FileLoc) -> Result<()> {
        self.numbers += 16;
        Ok(())
    }
    fn transform(&mut self, _: [f32; 16], _: FileLoc) -> Result<()> {
        self.numbers += 16;
        Ok(())
    }
    fn coordinate_system(&mut self, _: &str, _: FileLoc) -> Result<()> {
        Ok(())
    }
    fn coord_sys_transform(&mut self, _: &str, _: FileLoc) -> Result<()> {
        Ok(())
    }
    fn active_transform(&mut self, _: ActiveTransform, _: FileLoc) -> Result<()> {
        Ok(())
    }
    fn transform_times(&mut self, _: f32, _: f32, _: FileLoc) -> Result<()> {
        self.numbers += 2;
        Ok(())
    }
    fn color_space(&mut self, _: &str, _: FileLoc) -> Result<()> {
        Ok(())
    }
    fn pixel_filter(&mut self, _: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.take(p)
    }
    fn film(&mut self, _: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.take(p)
    }
    fn sampler(&mut self, _: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.take(p)
    }
    fn accelerator(&mut self, _: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.take(p)
    }
    fn integrator(&mut self, _: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.take(p)
    }
    fn camera(&mut self, _: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.take(p)
    }
    fn make_named_medium(&mut self, _: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.take(p)
    }
    fn medium_interface(&mut self, _: &str, _: &str, _: FileLoc) -> Result<()> {
        Ok(())
    }
    fn world_begin(&mut self, _: FileLoc) -> Result<()> {
        Ok(())
    }
    fn attribute_begin(&mut self, _: FileLoc) -> Result<()> {
        Ok(())
    }
    fn attribute_end(&mut self, _: FileLoc) -> Result<()> {
        Ok(())
    }
    fn transform_begin(&mut self, _: FileLoc) -> Result<()> {
        Ok(())
    }
    fn transform_end(&mut self, _: FileLoc) -> Result<()> {
        Ok(())
    }
    fn attribute(&mut self, _: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.take(p)
    }
    fn texture(&mut self, _: &str, _: &str, _: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.take(p)
    }
    fn material(&mut self, _: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.take(p)
    }
    fn make_named_material(&mut self, _: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.take(p)
    }
    fn named_material(&mut self, _: &str, _: FileLoc) -> Result<()> {
        Ok(())
    }
    fn light_source(&mut self, _: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.take(p)
    }
    fn area_light_source(&mut self, _: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.take(p)
    }
    fn shape(&mut self, _: &str, p: ParsedParameterVector, _: FileLoc) -> Result<()> {
        self.take(p)
    }
    fn reverse_orientation(&mut self, _: FileLoc) -> Result<()> {
        Ok(())
    }
    fn object_begin(&mut self, _: &str, _: FileLoc) -> Result<()> {
        Ok(())
    }
    fn object_end(&mut self, _: FileLoc) -> Result<()> {
        Ok(())
    }
    fn object_instance(&mut self, _: &str, _: FileLoc) -> Result<()> {
        Ok(())
    }
    fn end_of_files(&mut self) -> Result<()> {
        Ok(())
    }
    fn import(&mut self, _: &str, _: FileLoc) -> Result<()> {
        Ok(())
    }
}

/// Parses `file` into the named target; returns how many numbers it read.
fn run_target(target: &str, file: &Path) -> std::result::Result<u64, String> {
    let files = [file.to_string_lossy().into_owned()];
    match target {
        "null" => {
            let mut t = NullTarget::default();
            parse_files(&mut t, &files).map_err(|e| e.to_string())?;
            Ok(t.numbers)
        }
        "builder" => {
            use pbrt::scene::builder::BasicSceneBuilder;
            use pbrt::scene::options::PbrtOptions;
            use pbrt::util::error::Reporter;
            let mut b = BasicSceneBuilder::new(PbrtOptions::default(), Reporter::silent());
            parse_files(&mut b, &files).map_err(|e| e.to_string())?;
            let (scene, _reporter) = b.finish().map_err(|e| e.to_string())?;
            std::hint::black_box(&scene);
            // VmHWM is a high-water mark, so it is still right after the
            // description is dropped. The number count comes from the null
            // run of the same scene.
            Ok(0)
        }
        other => Err(format!("unknown target \"{}\"", other)),
    }
}

/// Time this thread has spent on a CPU, in seconds (/proc/self/schedstat).
/// Parsing is single-threaded; on a busy machine this is steadier than the
/// wall-clock time.
fn cpu_seconds() -> f64 {
    let s = std::fs::read_to_string("/proc/self/schedstat").unwrap_or_default();
    let ns: f64 = s.split_whitespace().next().and_then(|v| v.parse().ok()).unwrap_or(0.0);
    ns / 1e9
}

/// VmHWM (peak resident set) of this process, in KiB.
fn peak_rss_kb() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    for line in status.lines() {
        if let Some(rest) = line.strip_prefix("VmHWM:") {
            return rest.trim().trim_end_matches("kB").trim().parse().unwrap_or(0);
        }
    }
    0
}

/// xorshift64*, so the scenes are the same on every run.
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    fn unit(&mut self) -> f64 {
        (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// A coordinate as exporters write them: mostly fixed six decimals, some in
/// exponent form.
fn write_float(w: &mut impl Write, rng: &mut Rng, scale: f64) -> std::io::Result<()> {
    let v = (rng.unit() * 2.0 - 1.0) * scale;
    if rng.next() % 8 == 0 {
        write!(w, "{:.1e} ", v * 1e-3)
    } else {
        write!(w, "{:.6} ", v)
    }
}

fn write_array(
    out: &mut BufWriter<File>,
    decl: &str,
    n: usize,
    mut item: impl FnMut(&mut BufWriter<File>, usize) -> std::io::Result<()>,
) -> std::io::Result<()> {
    writeln!(out, "    \"{}\" [", decl)?;
    for i in 0..n {
        item(out, i)?;
        if i % 8 == 7 {
            out.write_all(b"\n")?;
        }
    }
    writeln!(out, "\n    ]")
}

fn generate_mesh(path: &Path, megabytes: u64) -> std::io::Result<()> {
    // About 136 bytes of text per vertex (8 floats, 6 indices).
    let vertices = (megabytes * 1_000_000 / 110) as usize + 1000;
    let side = (vertices as f64).sqrt() as usize;
    let vertices = side * side;
    let mut rng = Rng(0x1234_5678_9abc_def1);
    let mut out = BufWriter::with_capacity(1 << 20, File::create(path)?);
    writeln!(out, "# generated by examples/parse_bench.rs")?;
    writeln!(out, "LookAt 0 0 5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 45\nWorldBegin")?;
    writeln!(out, "Shape \"trianglemesh\"")?;
    write_array(&mut out, "point3 P", vertices * 3, |w, _| write_float(w, &mut rng, 10.0))?;
    write_array(&mut out, "normal N", vertices * 3, |w, _| write_float(w, &mut rng, 1.0))?;
    write_array(&mut out, "point2 uv", vertices * 2, |w, _| write_float(w, &mut rng, 1.0))?;
    // Two triangles per grid cell.
    let cells = (side - 1) * (side - 1);
    write_array(&mut out, "integer indices", cells * 6, |w, i| {
        let cell = i / 6;
        let (x, y) = (cell % (side - 1), cell / (side - 1));
        let v = y * side + x;
        let corner = [v, v + 1, v + side, v + 1, v + side + 1, v + side][i % 6];
        write!(w, "{} ", corner)
    })?;
    out.flush()
}

fn generate_directives(path: &Path) -> std::io::Result<()> {
    let mut rng = Rng(42);
    let mut out = BufWriter::new(File::create(path)?);
    writeln!(out, "# generated by examples/parse_bench.rs")?;
    writeln!(out, "LookAt 0 0 5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 45\nWorldBegin")?;
    let mut count = 3;
    let mut group = 0;
    while count < DIRECTIVE_COUNT {
        let r = |rng: &mut Rng| (rng.unit() * 20.0 - 10.0) as f32;
        writeln!(out, "AttributeBegin")?;
        writeln!(out, "    Translate {} {} {}", r(&mut rng), r(&mut rng), r(&mut rng))?;
        writeln!(
            out,
            "    Material \"diffuse\" \"rgb reflectance\" [ {:.3} {:.3} {:.3} ]",
            rng.unit(),
            rng.unit(),
            rng.unit()
        )?;
        writeln!(out, "    Shape \"sphere\" \"float radius\" {:.4} \"float zmax\" 0.5", rng.unit() + 0.1)?;
        writeln!(out, "AttributeEnd")?;
        count += 5;
        if group % 10 == 0 {
            writeln!(
                out,
                "LightSource \"point\" \"rgb I\" [ {:.2} {:.2} {:.2} ] \"point3 from\" [ {} {} {} ]",
                rng.unit() * 10.0,
                rng.unit() * 10.0,
                rng.unit() * 10.0,
                r(&mut rng),
                r(&mut rng),
                r(&mut rng)
            )?;
            count += 1;
        }
        group += 1;
    }
    out.flush()
}

struct Measured {
    bytes: u64,
    secs: f64,
    cpu_secs: f64,
    hwm_kb: u64,
    numbers: u64,
}

/// Child mode: parse one file, print one `RESULT` line.
fn child(target: &str, file: &Path) -> i32 {
    let bytes = std::fs::metadata(file).map(|m| m.len()).unwrap_or(0);
    let start = Instant::now();
    let cpu_start = cpu_seconds();
    match run_target(target, file) {
        Ok(numbers) => {
            let secs = start.elapsed().as_secs_f64();
            let cpu = cpu_seconds() - cpu_start;
            println!(
                "RESULT bytes={} secs={} cpu_secs={} hwm_kb={} numbers={}",
                bytes,
                secs,
                cpu,
                peak_rss_kb(),
                numbers
            );
            0
        }
        Err(e) => {
            eprintln!("parse_bench: {}: {}", file.display(), e);
            1
        }
    }
}

fn run_child(target: &str, file: &Path) -> std::result::Result<Measured, String> {
    let exe = std::env::current_exe().map_err(|e| e.to_string())?;
    let out = Command::new(exe).args(["--child", target]).arg(file).output().map_err(|e| e.to_string())?;
    if !out.status.success() {
        return Err(String::from_utf8_lossy(&out.stderr).trim().to_string());
    }
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().find(|l| l.starts_with("RESULT ")).ok_or("no RESULT line")?;
    let mut m = Measured { bytes: 0, secs: 0.0, cpu_secs: 0.0, hwm_kb: 0, numbers: 0 };
    for kv in line["RESULT ".len()..].split_whitespace() {
        let (k, v) = kv.split_once('=').ok_or("bad RESULT line")?;
        match k {
            "bytes" => m.bytes = v.parse().map_err(|_| "bad bytes")?,
            "secs" => m.secs = v.parse().map_err(|_| "bad secs")?,
            "cpu_secs" => m.cpu_secs = v.parse().map_err(|_| "bad cpu_secs")?,
            "hwm_kb" => m.hwm_kb = v.parse().map_err(|_| "bad hwm")?,
            "numbers" => m.numbers = v.parse().map_err(|_| "bad numbers")?,
            _ => {}
        }
    }
    Ok(m)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().map(String::as_str) == Some("--child") {
        if args.len() != 3 {
            eprintln!("usage: parse_bench --child TARGET FILE");
            std::process::exit(2);
        }
        std::process::exit(child(&args[1], Path::new(&args[2])));
    }

    let mut megabytes: u64 = 200;
    let mut keep: Option<PathBuf> = None;
    let mut targets = vec!["null".to_string(), "builder".to_string()];
    let mut i = 0;
    while i < args.len() {
        let value = args.get(i + 1).cloned();
        match (args[i].as_str(), value) {
            ("--mb", Some(v)) => megabytes = v.parse().unwrap_or_else(|_| usage()),
            ("--keep", Some(v)) => keep = Some(PathBuf::from(v)),
            ("--targets", Some(v)) => targets = v.split(',').map(str::to_string).collect(),
            _ => usage(),
        }
        i += 2;
    }

    let (dir, temporary) = match &keep {
        Some(d) => (d.clone(), false),
        None => (std::env::temp_dir().join(format!("pbrt-parse-bench-{}", std::process::id())), true),
    };
    if let Err(e) = std::fs::create_dir_all(&dir) {
        eprintln!("parse_bench: {}: {}", dir.display(), e);
        std::process::exit(1);
    }
    let mesh = dir.join(format!("mesh-{}mb.pbrt", megabytes));
    let directives = dir.join("directives.pbrt");
    let t0 = Instant::now();
    if !mesh.exists() {
        generate_mesh(&mesh, megabytes).unwrap_or_else(|e| fail(&mesh, e));
    }
    if !directives.exists() {
        generate_directives(&directives).unwrap_or_else(|e| fail(&directives, e));
    }
    eprintln!("scenes ready in {} ({:.1}s)", dir.display(), t0.elapsed().as_secs_f64());

    println!(
        "{:<22} {:<8} {:>8} {:>7} {:>7} {:>7} {:>8} {:>8} {:>8} {:>12}",
        "scene", "target", "size MB", "wall s", "MB/s", "cpu s", "MB/s cpu", "peak MB", "data MB", "peak/data"
    );
    let mut failed = false;
    for file in [&mesh, &directives] {
        let mut numbers = 0;
        for target in &targets {
            let name = file.file_name().unwrap_or_default().to_string_lossy();
            match run_child(target, file) {
                Ok(m) => {
                    if m.numbers > 0 {
                        numbers = m.numbers;
                    }
                    let size_mb = m.bytes as f64 / 1e6;
                    let numeric_mb = numbers as f64 * 4.0 / 1e6;
                    let peak_mb = m.hwm_kb as f64 * 1024.0 / 1e6;
                    println!(
                        "{:<22} {:<8} {:>8.1} {:>7.3} {:>7.1} {:>7.3} {:>8.1} {:>8.1} {:>8.1} {:>12.2}",
                        name,
                        target,
                        size_mb,
                        m.secs,
                        size_mb / m.secs,
                        m.cpu_secs,
                        size_mb / m.cpu_secs.max(1e-9),
                        peak_mb,
                        numeric_mb,
                        if numeric_mb > 0.0 { peak_mb / numeric_mb } else { 0.0 }
                    );
                }
                Err(e) => {
                    println!("{:<22} {:<8} failed: {}", name, target, e);
                    failed = true;
                }
            }
        }
    }
    if temporary {
        let _ = std::fs::remove_dir_all(&dir);
    }
    if failed {
        std::process::exit(1);
    }
}

fn usage() -> ! {
    eprintln!("usage: parse_bench [--mb N] [--keep DIR] [--targets null,builder]");
    std::process::exit(2);
}

fn fail(path: &Path, e: std::io::Error) -> ! {
    eprintln!("parse_bench: {}: {}", path.display(), e);
    std::process::exit(1);
}
