//! Image I/O throughput (issue 4 §4): EXR read and write of an RGB image
//! in float and half (ZIP, the default compression), and PNG read and write
//! (8-bit, with the blue-noise quantisation of float data on write).
//!
//! ```text
//! cargo run --release --example image_bench [-- SIZE [DIR]]
//! ```
//!
//! SIZE is the image side (default 4096, the issue's 4096×4096); DIR where
//! the files go (default a temporary folder, removed afterwards). Throughput
//! is the uncompressed pixel data (width · height · 3 · bytes per value) per
//! second of wall time, with the file size beside it; each figure is the best
//! of three runs. The image is a smooth gradient with 1 % noise, roughly what
//! a converged render looks like to a compressor.

use std::path::PathBuf;
use std::time::Instant;

use pbrt::color::ColorEncoding;
use pbrt::image::{read, write, Image, ImageMetadata, PixelFormat};

fn test_image(size: usize) -> Image {
    let mut state = 0x1234_5678_9abc_def0u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 40) as f32 / (1u64 << 24) as f32
    };
    let mut data = Vec::with_capacity(size * size * 3);
    for y in 0..size {
        for x in 0..size {
            let (u, v) = (x as f32 / size as f32, y as f32 / size as f32);
            let base = [0.2 + 0.7 * u, 0.1 + 0.8 * v * u, 0.9 - 0.6 * v];
            for b in base {
                data.push(b * (0.99 + 0.02 * next()));
            }
        }
    }
    Image::from_f32(data, [size as i32, size as i32], &["R", "G", "B"]).unwrap_or_default()
}

fn best_of<T>(n: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..n {
        let t = Instant::now();
        let r = f();
        best = best.min(t.elapsed().as_secs_f64());
        last = Some(r);
    }
    (best, last.expect("at least one run"))
}

fn report(what: &str, bytes: usize, file: &std::path::Path, secs: f64) {
    let mb = bytes as f64 / 1e6;
    let file_mb = std::fs::metadata(file).map(|m| m.len() as f64 / 1e6).unwrap_or(0.0);
    println!(
        "{what:<28} {:>8.1} MB/s   ({mb:.1} MB of pixels in {:.3} s; file {file_mb:.1} MB)",
        mb / secs,
        secs
    );
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let size: usize = args.first().and_then(|s| s.parse().ok()).unwrap_or(4096);
    let (dir, keep) = match args.get(1) {
        Some(d) => (PathBuf::from(d), true),
        None => (
            std::env::temp_dir().join(format!("pbrt-image-bench-{}", std::process::id())),
            false,
        ),
    };
    if let Err(e) = std::fs::create_dir_all(&dir) {
        eprintln!("image_bench: {}: {e}", dir.display());
        std::process::exit(1);
    }
    println!("image I/O, {size}x{size} RGB, {} threads", rayon::current_num_threads());
    let float = test_image(size);
    let half = float.convert_to_format(PixelFormat::Half, ColorEncoding::Linear);
    let md = ImageMetadata::default();
    let px = size * size * 3;

    for (name, image, bytes) in [("float", &float, 4 * px), ("half", &half, 2 * px)] {
        let path = dir.join(format!("bench-{name}.exr"));
        let (t, r) = best_of(3, || write(image, &md, &path));
        if let Err(e) = r {
            eprintln!("image_bench: {e}");
            std::process::exit(1);
        }
        report(&format!("EXR {name} write (ZIP)"), bytes, &path, t);
        let (t, r) = best_of(3, || read(&path));
        match r {
            Ok(back) if back.image.resolution() == image.resolution() => {}
            Ok(_) => eprintln!("image_bench: {} read back with another size", path.display()),
            Err(e) => eprintln!("image_bench: {e}"),
        }
        report(&format!("EXR {name} read"), bytes, &path, t);
    }

    let path = dir.join("bench.png");
    let (t, r) = best_of(3, || write(&float, &md, &path));
    if let Err(e) = r {
        eprintln!("image_bench: {e}");
        std::process::exit(1);
    }
    report("PNG write (float -> 8-bit)", px, &path, t);
    let png8 = match read(&path) {
        Ok(r) => r.image,
        Err(e) => {
            eprintln!("image_bench: {e}");
            std::process::exit(1);
        }
    };
    let (t, _) = best_of(3, || write(&png8, &md, &path));
    report("PNG write (8-bit)", px, &path, t);
    let (t, _) = best_of(3, || read(&path));
    report("PNG read (8-bit)", px, &path, t);

    if !keep {
        let _ = std::fs::remove_dir_all(&dir);
    }
}
