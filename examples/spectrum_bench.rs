//! Spectral-core benchmark behind `scripts/bench` (issue 3 §4, §5): the cost of one
//! RGB-to-spectrum lookup plus evaluation at four wavelengths, in ns, on the
//! renderer's res-64 sRGB table, and the RGB -> spectrum -> RGB round-trip error of
//! each of the renderer's four tables (loaded from the table cache, generated there on
//! first use). The round trip integrates at 1 nm with the CIE 1931 tables of
//! `spectrum::cie` and converts with the colour space's own matrix (`color::colorspace`,
//! checked against the published standards in tests/color.rs), so it does not reuse the
//! optimiser's own tables.
//!
//!   cargo run --release --example spectrum_bench

use std::hint::black_box;
use std::time::Instant;

use pbrt::color::rgb2spec::{cache_dir, Rgb2SpecGamut, RgbToSpectrumTable, RENDER_RES};
use pbrt::color::{NamedColorSpace, RgbColorSpace};
use pbrt::spectrum::cie;

/// Max and mean |RGB - round trip| over an (n+1)^3 grid of [lo, hi]^3.
fn round_trip(cs: &RgbColorSpace, table: &RgbToSpectrumTable, lo: f64, hi: f64, n: usize) -> (f64, f64) {
    let lambdas: Vec<f32> = (360..=830).map(|l| l as f32).collect();
    let w: Vec<[f64; 4]> = lambdas
        .iter()
        .map(|&l| {
            let i = cs.illuminant.eval(l) as f64;
            [i * cie::x().eval(l) as f64, i * cie::y().eval(l) as f64, i * cie::z().eval(l) as f64, i]
        })
        .collect();
    let norm: f64 = w.iter().map(|v| v[1]).sum();
    let (mut max, mut sum, mut count) = (0.0f64, 0.0f64, 0usize);
    for a in 0..=n {
        for b in 0..=n {
            for c in 0..=n {
                let v = |k: usize| lo + (hi - lo) * k as f64 / n as f64;
                let rgb = [v(a), v(b), v(c)];
                let p = table.eval(rgb.map(|x| x as f32));
                let mut xyz = [0.0f64; 3];
                for (&l, wv) in lambdas.iter().zip(&w) {
                    let s = p.evaluate(l) as f64;
                    for k in 0..3 {
                        xyz[k] += s * wv[k];
                    }
                }
                let back = cs.rgb_from_xyz.mul_vec(xyz.map(|x| (x / norm) as f32));
                for k in 0..3 {
                    let e = (back[k] as f64 - rgb[k]).abs();
                    max = max.max(e);
                    sum += e;
                }
                count += 3;
            }
        }
    }
    (max, sum / count as f64)
}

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

    println!("round trip RGB -> spectrum -> RGB under each space's illuminant, 31^3 grid:");
    for (name, ncs) in [
        ("sRGB", NamedColorSpace::Srgb),
        ("DCI-P3", NamedColorSpace::DciP3),
        ("Rec2020", NamedColorSpace::Rec2020),
        ("ACES2065-1", NamedColorSpace::Aces2065_1),
    ] {
        let t = match RgbToSpectrumTable::load_or_generate(&cache_dir(), Rgb2SpecGamut::for_color_space(ncs), RENDER_RES) {
            Ok(t) => t,
            Err(e) => {
                eprintln!("spectrum_bench: {e}");
                std::process::exit(1);
            }
        };
        let cs = RgbColorSpace::named(ncs);
        print!("  {name:<10}");
        for (lo, hi) in [(0.1, 0.9), (0.05, 0.95), (0.0, 1.0)] {
            let (max, mean) = round_trip(cs, &t, lo, hi, 30);
            print!("  [{lo},{hi}]^3: max {max:.2e} mean {mean:.2e}");
        }
        println!();
    }

    // Two access patterns: "scene" colours (64 distinct colours, as a scene's materials give,
    // so the table corners stay in cache) and "random" colours (4096 over the whole cube, so
    // most lookups miss the caches: the table is 12.6 MB). Both counts are powers of two, so
    // the index is a mask, not a division. Each figure is the best of 2000 runs of 4096
    // lookups (about 0.1 ms each), so that a run the scheduler interrupts does not count: on
    // a shared machine the best short run is the repeatable figure. The four-wavelength
    // evaluation is `evaluate4`, which the RGB spectra's `sample` uses.
    for (label, distinct) in [("scene colours (64 distinct)", 64usize), ("random colours (4096)", 4096)] {
        let mut best_lookup = f64::INFINITY;
        let mut best_full = f64::INFINITY;
        for _ in 0..2000 {
            let t = Instant::now();
            let mut acc = 0.0f32;
            for k in 0..lambdas.len() {
                let p = table.eval(black_box(rgbs[k & (distinct - 1)]));
                acc += p.c0 + p.c1 + p.c2;
            }
            black_box(acc);
            best_lookup = best_lookup.min(t.elapsed().as_secs_f64() * 1e9 / lambdas.len() as f64);

            let t = Instant::now();
            let mut acc = 0.0f32;
            for (k, l) in lambdas.iter().enumerate() {
                let p = table.eval(black_box(rgbs[k & (distinct - 1)]));
                let v = p.evaluate4(*l);
                acc += v[0] + v[1] + v[2] + v[3];
            }
            black_box(acc);
            best_full = best_full.min(t.elapsed().as_secs_f64() * 1e9 / lambdas.len() as f64);
        }
        println!("{label}:");
        println!("  RGB -> coefficients lookup:            {best_lookup:6.1} ns");
        println!("  lookup + evaluation at 4 wavelengths:  {best_full:6.1} ns (target < 20 ns)");
    }
}
