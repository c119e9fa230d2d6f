//! Sampler and `pspec` benchmark behind `scripts/bench` (issue 5 §5): 2D
//! samples per second for each sampler, on one thread and on all threads
//! (a 256 × 256 film at 16 spp; each pixel sample draws its pixel position
//! and seven more 2D values), the one-time setup costs (Sobol' matrices,
//! Halton digit permutations, a pmj02bn table), and `pspec` for 1024 points
//! × 4 sets at the default resolution.
//!
//!   cargo run --release --example sampler_bench

use std::hint::black_box;
use std::time::Instant;

use rayon::prelude::*;

use pbrt::samplers::*;
use pbrt::util::error::Reporter;

const RES: i32 = 256;
const SPP: i32 = 16;
const DRAWS: usize = 8;

fn film(s: &mut Sampler, rows: std::ops::Range<i32>) -> f32 {
    let mut acc = 0.0f32;
    for y in rows {
        for x in 0..RES {
            for i in 0..s.samples_per_pixel() {
                s.start_pixel_sample([x, y], i, 0);
                let p = s.get_pixel_2d();
                acc += p[0] + p[1];
                for _ in 1..DRAWS {
                    let u = s.get_2d();
                    acc += u[0] + u[1];
                }
            }
        }
    }
    acc
}

fn main() {
    let t = Instant::now();
    black_box(pbrt::util::sobol_matrices::sobol_matrices_32());
    println!(
        "setup: Sobol' matrices {:.2} ms",
        t.elapsed().as_secs_f64() * 1e3
    );
    let t = Instant::now();
    black_box(pbrt::util::lowdiscrepancy::compute_radical_inverse_permutations(0));
    println!(
        "setup: Halton digit permutations (1000 bases) {:.0} ms",
        t.elapsed().as_secs_f64() * 1e3
    );
    let t = Instant::now();
    black_box(pbrt::util::pmj02::pmj02bn_set(0));
    println!(
        "setup: one pmj02bn table (65536 points) {:.0} ms",
        t.elapsed().as_secs_f64() * 1e3
    );

    let mut rep = Reporter::silent();
    let res = [RES, RES];
    let samplers: Vec<(&str, Sampler)> = vec![
        (
            "independent",
            Sampler::Independent(IndependentSampler::new(SPP, 0)),
        ),
        (
            "stratified",
            Sampler::Stratified(StratifiedSampler::new(4, 4, true, 0)),
        ),
        (
            "halton",
            Sampler::Halton(HaltonSampler::new(
                SPP,
                res,
                RandomizeStrategy::PermuteDigits,
                0,
            )),
        ),
        (
            "halton owen",
            Sampler::Halton(HaltonSampler::new(SPP, res, RandomizeStrategy::Owen, 0)),
        ),
        (
            "sobol",
            Sampler::Sobol(SobolSampler::new(
                SPP,
                res,
                RandomizeStrategy::FastOwen,
                0,
                &mut rep,
            )),
        ),
        (
            "sobol owen",
            Sampler::Sobol(SobolSampler::new(
                SPP,
                res,
                RandomizeStrategy::Owen,
                0,
                &mut rep,
            )),
        ),
        (
            "paddedsobol",
            Sampler::PaddedSobol(PaddedSobolSampler::new(
                SPP,
                RandomizeStrategy::FastOwen,
                0,
                &mut rep,
            )),
        ),
        (
            "zsobol",
            Sampler::ZSobol(ZSobolSampler::new(
                SPP,
                res,
                RandomizeStrategy::FastOwen,
                0,
                &mut rep,
            )),
        ),
        (
            "zsobol none",
            Sampler::ZSobol(ZSobolSampler::new(
                SPP,
                res,
                RandomizeStrategy::None,
                0,
                &mut rep,
            )),
        ),
        (
            "pmj02bn",
            Sampler::Pmj02bn(Pmj02bnSampler::new(SPP, 0, &mut rep).expect("16 spp")),
        ),
    ];
    let n2d = (RES * RES * SPP) as f64 * DRAWS as f64;
    let threads = rayon::current_num_threads();
    println!(
        "2D samples per second (million), {RES}x{RES} pixels x {SPP} spp x {DRAWS} 2D values:"
    );
    println!(
        "  {:<14} {:>9} {:>14}",
        "sampler",
        "1 thread",
        format!("{threads} threads")
    );
    for (name, s) in samplers {
        let mut one = s.clone();
        let t = Instant::now();
        black_box(film(&mut one, 0..RES));
        let single = n2d / t.elapsed().as_secs_f64() / 1e6;
        let t = Instant::now();
        let sum: f32 = (0..RES)
            .into_par_iter()
            .map_with(s.clone(), |s, y| film(s, y..y + 1))
            .sum();
        black_box(sum);
        let all = n2d / t.elapsed().as_secs_f64() / 1e6;
        println!("  {:<14} {:>9.1} {:>14.1}", name, single, all);
    }

    let o = pbrt::tools::pspec::PspecOptions {
        sampler: "independent".into(),
        n_points: 1024,
        n_sets: Some(4),
        resolution: 1500,
        outbase: None,
    };
    let t = Instant::now();
    let r = pbrt::tools::pspec::compute(
        &o,
        &mut std::io::empty(),
        std::path::Path::new("."),
        &mut Vec::new(),
    )
    .expect("pspec runs");
    black_box(&r.spectrum);
    println!(
        "pspec independent, 1024 points x 4 sets, resolution 1501: {:.2} s wall on {} threads \
         (pbrt-v4: about 62 s on two cores here)",
        t.elapsed().as_secs_f64(),
        threads
    );
}
