//! Spectral-core benchmark behind `scripts/bench` (issue 3 §5): the cost of one
//! RGB-to-spectrum lookup plus evaluation at four wavelengths, in ns, on the
//! renderer's res-64 sRGB table (loaded from the table cache, generated there
//! on first use).
//!
//!   cargo run --release --example spectrum_bench

use std::hint::black_box;
use std::time::Instant;

use pbrt::color::rgb2spec::{cache_dir, Rgb2SpecGamut, RgbToSpectrumTable, RENDER_RES};

fn main() {
    let t0 = Instant::now();
    let table = match RgbToSpectrumTable::load_or_generate(&cache_dir(), Rgb2SpecGamut::Srgb, RENDER_RES) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("spectrum_bench: {e}");
            std::process::exit(1);
        }
    };
    println!("sRGB res-64 table ready in {:.3} s (cache: {})", t0.elapsed().as_secs_f64(), cache_dir().display());

    // A fixed pseudo-random set of colours, so every run measures the same work.
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 40) as f32 / (1u64 << 24) as f32
    };
    let rgbs: Vec<[f32; 3]> = (0..4096).map(|_| [next(), next(), next()]).collect();
    let lambdas: Vec<[f32; 4]> =
        (0..4096).map(|_| [360.0 + 470.0 * next(), 360.0 + 470.0 * next(), 360.0 + 470.0 * next(), 360.0 + 470.0 * next()]).collect();

    // Two access patterns: "scene" colours (64 distinct colours, as a scene's materials give,
    // so the table corners stay in cache) and "random" colours (4096 over the whole cube, so
    // most lookups miss the caches: the table is 9.4 MB). Both counts are powers of two, so the
    // index is a mask, not a division.
    for (label, distinct) in [("scene colours (64 distinct)", 64usize), ("random colours (4096)", 4096)] {
        let rounds = 500 * 4096 / rgbs.len().min(4096);
        let mut best_lookup = f64::INFINITY;
        let mut best_full = f64::INFINITY;
        for _ in 0..5 {
            let t = Instant::now();
            let mut acc = 0.0f32;
            for _ in 0..rounds {
                for (k, _) in lambdas.iter().enumerate() {
                    let p = table.eval(black_box(rgbs[k & (distinct - 1)]));
                    acc += p.c0 + p.c1 + p.c2;
                }
            }
            black_box(acc);
            best_lookup = best_lookup.min(t.elapsed().as_secs_f64() * 1e9 / (rounds * lambdas.len()) as f64);

            let t = Instant::now();
            let mut acc = 0.0f32;
            for _ in 0..rounds {
                for (k, l) in lambdas.iter().enumerate() {
                    let p = table.eval(black_box(rgbs[k & (distinct - 1)]));
                    acc += p.evaluate(l[0]) + p.evaluate(l[1]) + p.evaluate(l[2]) + p.evaluate(l[3]);
                }
            }
            black_box(acc);
            best_full = best_full.min(t.elapsed().as_secs_f64() * 1e9 / (rounds * lambdas.len()) as f64);
        }
        println!("{label}:");
        println!("  RGB -> coefficients lookup:            {best_lookup:6.1} ns (best of 5)");
        println!("  lookup + evaluation at 4 wavelengths:  {best_full:6.1} ns (best of 5; target < 20 ns)");
    }
}
