//! The samplers (issue 5; spec §3.2, §5 samplers_test): bit-exactness with
//! pbrt-v4, pbrt-v4's own test properties (ConsistentValues,
//! ElementaryIntervals, ZSobolSampler.ValidIndices), stratification, seeds,
//! creation from scene parameters; and `pspec` (spec §1.4): its spectrum
//! against the definition, the shapes of known spectra, the text output,
//! thread-count independence and the command line.

mod common;

use std::collections::HashSet;

use pbrt::samplers::*;
use pbrt::scene::builder::BasicSceneBuilder;
use pbrt::scene::options::PbrtOptions;
use pbrt::scene::parser::parse_string;
use pbrt::scene::SceneError;
use pbrt::tools::pspec;
use pbrt::util::error::Reporter;

const RES: [i32; 2] = [100, 101];

fn strategies() -> [(RandomizeStrategy, &'static str); 4] {
    [
        (RandomizeStrategy::None, "none"),
        (RandomizeStrategy::PermuteDigits, "permutedigits"),
        (RandomizeStrategy::FastOwen, "fastowen"),
        (RandomizeStrategy::Owen, "owen"),
    ]
}

/// The configurations of the pinned values below, by their names there.
fn configured(name: &str, seed: i32) -> Sampler {
    let mut rep = Reporter::silent();
    let (kind, strategy) = name.split_once('-').unwrap_or((name, ""));
    let r = strategies()
        .iter()
        .find(|s| s.1 == strategy)
        .map(|s| s.0)
        .unwrap_or(RandomizeStrategy::None);
    match kind {
        "independent" => Sampler::Independent(IndependentSampler::new(16, seed)),
        "stratified" if strategy == "nojitter" => {
            Sampler::Stratified(StratifiedSampler::new(3, 5, false, seed))
        }
        "stratified" => Sampler::Stratified(StratifiedSampler::new(4, 4, true, seed)),
        "halton" => Sampler::Halton(HaltonSampler::new(16, RES, r, seed)),
        "paddedsobol" => Sampler::PaddedSobol(PaddedSobolSampler::new(16, r, seed, &mut rep)),
        "zsobol" => Sampler::ZSobol(ZSobolSampler::new(16, RES, r, seed, &mut rep)),
        "zsobol8" => Sampler::ZSobol(ZSobolSampler::new(8, RES, r, seed, &mut rep)),
        "sobol" => Sampler::Sobol(SobolSampler::new(16, RES, r, seed, &mut rep)),
        _ => panic!("unknown configuration {name}"),
    }
}

/// pbrt-v4's values (HEAD 5f7a606, its samplers.h built with g++ 12 -O2 in
/// a harness that calls the sampler classes directly; seed 7, film
/// 100 × 101, 16 spp unless named otherwise): after StartPixelSample({1, 5},
/// 3, dim), the bits of GetPixel2D, then Get1D three times, then Get2D
/// three times.
const PBRT_V4_VALUES: &[(&str, i32, [u32; 11])] = &[
    (
        "independent",
        0,
        [
            0x3efdee35, 0x3f08c22e, 0x3f5adc6d, 0x3f1b4f92, 0x3e656002, 0x3f0d6cbd, 0x3eff3cfb,
            0x3f75b78d, 0x3f22d39e, 0x3f442864, 0x3ec9e829,
        ],
    ),
    (
        "independent",
        5,
        [
            0x3f0d6cbd, 0x3eff3cfb, 0x3f75b78d, 0x3f22d39e, 0x3f442864, 0x3ec9e829, 0x3f34265a,
            0x3dd4c729, 0x3f02bd12, 0x3f1f9818, 0x3ed147cb,
        ],
    ),
    (
        "stratified",
        0,
        [
            0x3dfdee35, 0x3e08c22e, 0x3f2dadc7, 0x3ed369f2, 0x3ec72b00, 0x3e0d6cbd, 0x3ebfcf3f,
            0x3efadbc6, 0x3ed169cf, 0x3e442864, 0x3f593d05,
        ],
    ),
    (
        "stratified",
        5,
        [
            0x3e0d6cbd, 0x3ebfcf3f, 0x3ebeb6f2, 0x3f4a2d3a, 0x3f4c4286, 0x3f593d05, 0x3eda132d,
            0x3f06a639, 0x3f60af44, 0x3f67e606, 0x3eb451f3,
        ],
    ),
    (
        "stratified-nojitter",
        0,
        [
            0x3e2aaaab, 0x3f000000, 0x3dcccccd, 0x3ebbbbbc, 0x3f000000, 0x3f000000, 0x3e99999a,
            0x3f555555, 0x3f000000, 0x3f000000, 0x3dcccccd,
        ],
    ),
    (
        "stratified-nojitter",
        5,
        [
            0x3f000000, 0x3e99999a, 0x3f111111, 0x3d088889, 0x3dcccccd, 0x3e2aaaab, 0x3e99999a,
            0x3e2aaaab, 0x3dcccccd, 0x3f555555, 0x3dcccccd,
        ],
    ),
    (
        "halton-none",
        0,
        [
            0x3f6cc000, 0x3eb5e76e, 0x3f276a6a, 0x3ea10e63, 0x3f0e2ecf, 0x3ebbbfb5, 0x3f037a40,
            0x3f571f8c, 0x3f779cb6, 0x3f450adb, 0x3e8f9811,
        ],
    ),
    (
        "halton-none",
        5,
        [
            0x3f6cc000, 0x3eb5e76e, 0x3ebbbfb5, 0x3f037a40, 0x3f571f8c, 0x3f779cb6, 0x3f450adb,
            0x3e8f9811, 0x3f6425d1, 0x3f719c48, 0x3eb2b1e9,
        ],
    ),
    (
        "paddedsobol-none",
        0,
        [
            0x00000000, 0x00000000, 0x3ea00000, 0x3ec00000, 0x3ec00000, 0x3e000000, 0x3f200000,
            0x3f200000, 0x3e000000, 0x3e400000, 0x3ea00000,
        ],
    ),
    (
        "paddedsobol-none",
        5,
        [
            0x3e000000, 0x3f200000, 0x3f200000, 0x3e400000, 0x3e400000, 0x3f600000, 0x3f600000,
            0x3ee00000, 0x3f100000, 0x3f600000, 0x3f600000,
        ],
    ),
    (
        "zsobol-none",
        0,
        [
            0x3dea0000, 0x3f0bc000, 0x3e1b5500, 0x3ede8000, 0x3e88d500, 0x3de95400, 0x3e930500,
            0x3f51bfc0, 0x3f4ec140, 0x3f5c7fc0, 0x3e560500,
        ],
    ),
    (
        "zsobol-none",
        5,
        [
            0x3de95400, 0x3e930500, 0x3f51bfc0, 0x3f0dea80, 0x3f5c7fc0, 0x3f142a80, 0x3f3e8280,
            0x3f0b9540, 0x3f5e43c0, 0x3f3b7fc0, 0x3f4c8140,
        ],
    ),
    (
        "zsobol8-none",
        0,
        [
            0x3f1a8000, 0x3f528000, 0x3e36aa00, 0x3efd0000, 0x3f68d500, 0x3ef4aa00, 0x3f310300,
            0x3e86ff00, 0x3f148180, 0x3ef1ff00, 0x3f190180,
        ],
    ),
    (
        "zsobol8-none",
        5,
        [
            0x3ef4aa00, 0x3f310300, 0x3e86ff00, 0x3f5bd500, 0x3ef1ff00, 0x3d055000, 0x3f0b0300,
            0x3f772a80, 0x3f0b8280, 0x3f16ff80, 0x3f170180,
        ],
    ),
    (
        "sobol-none",
        0,
        [
            0x3edf0000, 0x3f508000, 0x3f1f9f00, 0x3e504c00, 0x3f0b6500, 0x3f2e7100, 0x3f0d8d00,
            0x3da83800, 0x3f0c2300, 0x3e84ee00, 0x3f56c900,
        ],
    ),
    (
        "sobol-none",
        5,
        [
            0x3edf0000, 0x3f508000, 0x3f2e7100, 0x3f0d8d00, 0x3da83800, 0x3f0c2300, 0x3e84ee00,
            0x3f56c900, 0x3f605d00, 0x3c6f4000, 0x3e036c00,
        ],
    ),
    (
        "halton-permutedigits",
        0,
        [
            0x3f6cc000, 0x3eb5e76e, 0x3ebdc2cb, 0x3e897772, 0x3eb4ddd4, 0x3f14b94f, 0x3f4d3e3b,
            0x3f29c0a8, 0x3e9cb390, 0x3ed1aad7, 0x3eb8f2c2,
        ],
    ),
    (
        "halton-permutedigits",
        5,
        [
            0x3f6cc000, 0x3eb5e76e, 0x3f14b94f, 0x3f4d3e3b, 0x3f29c0a8, 0x3e9cb390, 0x3ed1aad7,
            0x3eb8f2c2, 0x3f557007, 0x3e3f31ed, 0x3e1072cf,
        ],
    ),
    (
        "paddedsobol-permutedigits",
        0,
        [
            0x3f2b6be4, 0x3dca972f, 0x3f7bb4f6, 0x3f370b66, 0x3f67e350, 0x3f36dea9, 0x3f06174c,
            0x3f20f07a, 0x3f05fe6e, 0x3f270c21, 0x3f326e17,
        ],
    ),
    (
        "paddedsobol-permutedigits",
        5,
        [
            0x3f36dea9, 0x3f06174c, 0x3cbfcdb2, 0x3f3d8122, 0x3f526e17, 0x3f440fe9, 0x3f5bc6f6,
            0x3c50c999, 0x3e05791b, 0x3f56e455, 0x3ecde26b,
        ],
    ),
    (
        "zsobol-permutedigits",
        0,
        [
            0x3f60a267, 0x3e1a6fa0, 0x3e9e847f, 0x3f720036, 0x3dcd6961, 0x3dc608fd, 0x3eaef1c5,
            0x3f2dd01e, 0x3f1f3970, 0x3ec737be, 0x3eef9e93,
        ],
    ),
    (
        "zsobol-permutedigits",
        5,
        [
            0x3dc608fd, 0x3eaef1c5, 0x3e0c08b7, 0x3f71855e, 0x3f2c4788, 0x3ed5727a, 0x3e818a62,
            0x3f32778b, 0x3f3fc76a, 0x3f0ba943, 0x3c9ec924,
        ],
    ),
    (
        "zsobol8-permutedigits",
        0,
        [
            0x3ecec4cf, 0x3effb7d0, 0x3e887bff, 0x3f63c036, 0x3f3512ac, 0x3eff7d3f, 0x3f2ff962,
            0x3e7c4178, 0x3f4579b0, 0x3f471b9f, 0x3f5b4f89,
        ],
    ),
    (
        "zsobol8-permutedigits",
        5,
        [
            0x3eff7d3f, 0x3f2ff962, 0x3f31c26e, 0x3f27bade, 0x3d0c7c86, 0x3f76c6bd, 0x3eea8962,
            0x3f4ec84b, 0x3f6a062a, 0x3f262903, 0x3ebeed12,
        ],
    ),
    (
        "sobol-permutedigits",
        0,
        [
            0x3edf0000, 0x3f508000, 0x3ec4facf, 0x3ebb08ff, 0x3db129b2, 0x3f73b6ac, 0x3f484127,
            0x3d8764fd, 0x3efd3ddc, 0x3e786378, 0x3f26f148,
        ],
    ),
    (
        "sobol-permutedigits",
        5,
        [
            0x3edf0000, 0x3f508000, 0x3f73b6ac, 0x3f484127, 0x3d8764fd, 0x3efd3ddc, 0x3e786378,
            0x3f26f148, 0x3ebf723e, 0x3f7d2ebd, 0x3edff97a,
        ],
    ),
    (
        "paddedsobol-fastowen",
        0,
        [
            0x3f430ac4, 0x3f75ff01, 0x3f63156e, 0x3e16bfad, 0x3cdd9c5c, 0x3eaa93ae, 0x3ed3470b,
            0x3e4496cb, 0x3f570e74, 0x3f12e12e, 0x3de8c023,
        ],
    ),
    (
        "paddedsobol-fastowen",
        5,
        [
            0x3eaa93ae, 0x3ed3470b, 0x3eba2678, 0x3e92ca03, 0x3ed7e756, 0x3f40383a, 0x3f546b53,
            0x3ec3739a, 0x3f33de84, 0x3ea758a9, 0x3edcf6d1,
        ],
    ),
    (
        "zsobol-fastowen",
        0,
        [
            0x3e239527, 0x3ef08d05, 0x3eff9d7d, 0x3d8e4ebb, 0x3dfaed78, 0x3edcffb6, 0x3f09093e,
            0x3e6df201, 0x3eae8249, 0x3e80bc21, 0x3d5d53fa,
        ],
    ),
    (
        "zsobol-fastowen",
        5,
        [
            0x3edcffb6, 0x3f09093e, 0x3ebc127e, 0x3e856fbf, 0x3e826b2d, 0x3f671e6b, 0x3f4392a4,
            0x3e6247b1, 0x3e023b7d, 0x3f1c78c0, 0x3f173cb7,
        ],
    ),
    (
        "zsobol8-fastowen",
        0,
        [
            0x3f710675, 0x3dfad81d, 0x3eedcaf8, 0x3ce6cfec, 0x3f61c878, 0x3d1054fb, 0x3ed66a0c,
            0x3f2d4d82, 0x3e142c2a, 0x3f09aaec, 0x3f596f90,
        ],
    ),
    (
        "zsobol8-fastowen",
        5,
        [
            0x3d1054fb, 0x3ed66a0c, 0x3f20875b, 0x3e451aa2, 0x3f2d1be7, 0x3e34d60a, 0x3f7728a2,
            0x3e91b4ef, 0x3efaa8c9, 0x3f25f1d3, 0x3f584401,
        ],
    ),
    (
        "sobol-fastowen",
        0,
        [
            0x3edf0000, 0x3f508000, 0x3f779248, 0x3ecc9c8f, 0x3f4ea862, 0x3f001adf, 0x3e8a1d0f,
            0x3ec019ab, 0x3e79529d, 0x3f2c05a5, 0x3e92d0a3,
        ],
    ),
    (
        "sobol-fastowen",
        5,
        [
            0x3edf0000, 0x3f508000, 0x3f001adf, 0x3e8a1d0f, 0x3ec019ab, 0x3e79529d, 0x3f2c05a5,
            0x3e92d0a3, 0x3ef4a730, 0x3e14c4eb, 0x3e53acaa,
        ],
    ),
    (
        "halton-owen",
        0,
        [
            0x3f6cc000, 0x3eb5e76e, 0x3f400b26, 0x3e8c12e9, 0x3f2f433b, 0x3f55970c, 0x3f5de1ed,
            0x3dadd18e, 0x3ef26dfd, 0x3f18cd65, 0x3ec8c744,
        ],
    ),
    (
        "halton-owen",
        5,
        [
            0x3f6cc000, 0x3eb5e76e, 0x3f55970c, 0x3f5de1ed, 0x3dadd18e, 0x3ef26dfd, 0x3f18cd65,
            0x3ec8c744, 0x3e12582c, 0x3e81ae82, 0x3ca5d86e,
        ],
    ),
    (
        "paddedsobol-owen",
        0,
        [
            0x3f0cf58d, 0x3f31bbf4, 0x3f26f881, 0x3ec235d7, 0x3e3231be, 0x3e824646, 0x3e8a6df3,
            0x3eb3cc7c, 0x3f3c43ac, 0x3f254b05, 0x3ef348d2,
        ],
    ),
    (
        "paddedsobol-owen",
        5,
        [
            0x3e824646, 0x3e8a6df3, 0x3ee4203e, 0x3e767d8a, 0x3e25deba, 0x3f0dc68c, 0x3f1447f9,
            0x3e284402, 0x3f493079, 0x3edd9361, 0x3eb67a8d,
        ],
    ),
    (
        "zsobol-owen",
        0,
        [
            0x3ea464c3, 0x3ee5c56b, 0x3efc610a, 0x3e93b319, 0x3ef61d17, 0x3cc65d34, 0x3f11b90a,
            0x3e76488a, 0x3eead95a, 0x3dbb9b42, 0x3e8b69fd,
        ],
    ),
    (
        "zsobol-owen",
        5,
        [
            0x3cc65d34, 0x3f11b90a, 0x3e428ec6, 0x3ea6b475, 0x3ef0e196, 0x3f3a08a2, 0x3f1a590d,
            0x3c45c12a, 0x3e8a08ba, 0x3f78ad2c, 0x3f72d016,
        ],
    ),
    (
        "zsobol8-owen",
        0,
        [
            0x3f1e7713, 0x3dc4400d, 0x3ee50979, 0x3eb3f777, 0x3f6a6fd0, 0x3ef6485b, 0x3e735560,
            0x3f313e1e, 0x3d15cfba, 0x3f50f1f7, 0x3f4c7a4f,
        ],
    ),
    (
        "zsobol8-owen",
        5,
        [
            0x3ef6485b, 0x3e735560, 0x3f466e28, 0x3e446e25, 0x3f066f5c, 0x3e207720, 0x3f3fd215,
            0x3e902823, 0x3e60670c, 0x3f4c3ab1, 0x3f3befc1,
        ],
    ),
    (
        "sobol-owen",
        0,
        [
            0x3edf0000, 0x3f508000, 0x3f1afa52, 0x3edabeea, 0x3f4da025, 0x3f3a79c7, 0x3d7f3521,
            0x3d1a1172, 0x3ef587c2, 0x3f30f9d7, 0x3ee5f557,
        ],
    ),
    (
        "sobol-owen",
        5,
        [
            0x3edf0000, 0x3f508000, 0x3f3a79c7, 0x3d7f3521, 0x3d1a1172, 0x3ef587c2, 0x3f30f9d7,
            0x3ee5f557, 0x3e742267, 0x3e13c9ae, 0x3eccd892,
        ],
    ),
];

fn draw(s: &mut Sampler) -> Vec<u32> {
    let mut v = Vec::new();
    let p = s.get_pixel_2d();
    v.extend([p[0].to_bits(), p[1].to_bits()]);
    for _ in 0..3 {
        v.push(s.get_1d().to_bits());
    }
    for _ in 0..3 {
        let u = s.get_2d();
        v.extend([u[0].to_bits(), u[1].to_bits()]);
    }
    v
}

#[test]
fn values_match_pbrt_v4_bit_for_bit() {
    for (name, dim, expected) in PBRT_V4_VALUES {
        let mut s = configured(name, 7);
        s.start_pixel_sample([1, 5], 3, *dim);
        assert_eq!(
            draw(&mut s),
            expected.to_vec(),
            "{name}, starting dimension {dim}"
        );
    }
}

/// Every configuration pbrt-v4's ConsistentValues test uses (plus the
/// stratified one without jitter).
fn all_samplers(spp_root: i32, seed: i32) -> Vec<(String, Sampler)> {
    let spp = spp_root * spp_root;
    let mut rep = Reporter::silent();
    let mut v: Vec<(String, Sampler)> = vec![
        (
            "independent".into(),
            Sampler::Independent(IndependentSampler::new(spp, seed)),
        ),
        (
            "stratified".into(),
            Sampler::Stratified(StratifiedSampler::new(spp_root, spp_root, true, seed)),
        ),
        (
            "stratified-nojitter".into(),
            Sampler::Stratified(StratifiedSampler::new(spp_root, spp_root, false, seed)),
        ),
        (
            "pmj02bn".into(),
            Sampler::Pmj02bn(Pmj02bnSampler::new(spp, seed, &mut rep).unwrap()),
        ),
    ];
    for (r, n) in strategies() {
        if r != RandomizeStrategy::FastOwen {
            v.push((
                format!("halton-{n}"),
                Sampler::Halton(HaltonSampler::new(spp, RES, r, seed)),
            ));
        }
        v.push((
            format!("paddedsobol-{n}"),
            Sampler::PaddedSobol(PaddedSobolSampler::new(spp, r, seed, &mut rep)),
        ));
        v.push((
            format!("zsobol-{n}"),
            Sampler::ZSobol(ZSobolSampler::new(spp, RES, r, seed, &mut rep)),
        ));
        v.push((
            format!("sobol-{n}"),
            Sampler::Sobol(SobolSampler::new(spp, RES, r, seed, &mut rep)),
        ));
    }
    v
}

/// pbrt-v4 Sampler.ConsistentValues: values depend only on (pixel, sample
/// index, dimension), not on what the sampler did before; also across
/// clones (one per thread).
#[test]
fn consistent_values() {
    for (name, mut s) in all_samplers(4, 0) {
        let spp = s.samples_per_pixel();
        let mut first = Vec::new();
        for i in 0..spp {
            s.start_pixel_sample([1, 5], i, 0);
            let mut v = Vec::new();
            for _ in 0..10 {
                let u = s.get_2d();
                v.extend([u[0], u[1], s.get_1d()]);
            }
            first.push(v);
        }
        s.start_pixel_sample([0, 6], 10, 0);
        s.get_2d();
        s.get_2d();
        s.get_1d();
        let mut clone = s.clone();
        for i in (0..spp).rev() {
            for t in [&mut s, &mut clone] {
                t.start_pixel_sample([1, 5], i, 0);
                let mut v = Vec::new();
                for _ in 0..10 {
                    let u = t.get_2d();
                    v.extend([u[0], u[1], t.get_1d()]);
                }
                assert_eq!(v, first[i as usize], "{name}, sample {i}");
            }
        }
    }
}

#[test]
fn values_lie_in_unit_interval_and_seeds_matter() {
    let a = all_samplers(4, 0);
    let b = all_samplers(4, 1234);
    for ((name, mut s), (_, mut t)) in a.into_iter().zip(b) {
        let (mut same, mut total) = (0, 0);
        for p in [[0, 0], [3, 7], [99, 100], [64, 1]] {
            for i in 0..s.samples_per_pixel() {
                s.start_pixel_sample(p, i, 0);
                t.start_pixel_sample(p, i, 0);
                let mut vs = s.get_pixel_2d().to_vec();
                let mut vt = t.get_pixel_2d().to_vec();
                for _ in 0..40 {
                    vs.push(s.get_1d());
                    vt.push(t.get_1d());
                    vs.extend(s.get_2d());
                    vt.extend(t.get_2d());
                }
                for (x, y) in vs.iter().zip(&vt) {
                    assert!((0.0..1.0).contains(x), "{name}: {x}");
                    assert!((0.0..1.0).contains(y), "{name}: {y}");
                    same += (x == y) as usize;
                    total += 1;
                }
            }
        }
        // As in pbrt-v4, some configurations ignore the seed: unrandomized
        // Halton and Sobol', zsobol without randomization (its digit
        // permutations hash only the dimension), and Halton's Owen
        // scrambling; pmj02bn uses it for 1D values only.
        match name.as_str() {
            "halton-none" | "halton-owen" | "sobol-none" | "zsobol-none" => {
                assert_eq!(same, total, "{name}")
            }
            "pmj02bn" => assert!(same < total, "{name}"),
            // Only the order of the 16 stratum centres changes.
            "stratified-nojitter" => assert!(same * 3 < total, "{name}"),
            _ => assert!(
                same * 10 < total,
                "{name}: {same} of {total} values unchanged by the seed"
            ),
        }
    }
}

/// pbrt-v4's checkElementary: the samples of a pixel, mapped to every
/// elementary interval shape of area 1/spp, land one per interval.
fn check_elementary(name: &str, samples: &[[f32; 2]], log_samples: u32) {
    for i in 0..=log_samples {
        let (nx, ny) = (1usize << i, 1usize << (log_samples - i));
        let mut count = vec![0u8; 1 << log_samples];
        for s in samples {
            let (x, y) = (nx as f32 * s[0], ny as f32 * s[1]);
            assert!(
                x >= 0.0 && x < nx as f32 && y >= 0.0 && y < ny as f32,
                "{name}"
            );
            let index = y.floor() as usize * nx + x.floor() as usize;
            assert_eq!(count[index], 0, "{name}: interval {nx} x {ny}");
            count[index] += 1;
        }
    }
}

fn check_elementary_sampler(name: &str, mut s: Sampler, log_samples: u32, res: i32) {
    let spp = s.samples_per_pixel();
    for y in 0..res {
        for x in 0..res {
            let samples: Vec<[f32; 2]> = (0..spp)
                .map(|i| {
                    s.start_pixel_sample([x, y], i, 0);
                    s.get_pixel_2d()
                })
                .collect();
            check_elementary(name, &samples, log_samples);
        }
    }
}

#[test]
fn elementary_intervals() {
    let mut rep = Reporter::silent();
    for r in [RandomizeStrategy::None, RandomizeStrategy::PermuteDigits] {
        for log in 2..=10 {
            check_elementary_sampler(
                "paddedsobol",
                Sampler::PaddedSobol(PaddedSobolSampler::new(1 << log, r, 0, &mut rep)),
                log,
                1,
            );
        }
        for seed in [0, 1, 5, 6, 10, 15] {
            for log in 2..=8 {
                let s = ZSobolSampler::new(1 << log, [10, 10], r, seed, &mut rep);
                check_elementary_sampler("zsobol", Sampler::ZSobol(s), log, 10);
            }
        }
    }
    for r in [
        RandomizeStrategy::None,
        RandomizeStrategy::PermuteDigits,
        RandomizeStrategy::Owen,
    ] {
        for log in 2..=10 {
            check_elementary_sampler(
                "sobol",
                Sampler::Sobol(SobolSampler::new(1 << log, [1, 1], r, 0, &mut rep)),
                log,
                1,
            );
        }
    }
    for log in (2..=10).step_by(2) {
        let s = Pmj02bnSampler::new(1 << log, 0, &mut rep).unwrap();
        check_elementary_sampler("pmj02bn", Sampler::Pmj02bn(s), log, 3);
    }
}

/// pbrt-v4 ZSobolSampler.ValidIndices.
#[test]
fn zsobol_valid_indices() {
    let res = [16, 9];
    let mut rep = Reporter::silent();
    for log in 0..=10 {
        let spp = 1 << log;
        let mut s = ZSobolSampler::new(spp, res, RandomizeStrategy::PermuteDigits, 0, &mut rep);
        for dim in [0, 3, 6] {
            let mut seen = HashSet::new();
            for y in 0..res[1] {
                for x in 0..res[0] {
                    let mut base = None;
                    for i in 0..spp {
                        s.start_pixel_sample([x, y], i, dim);
                        let index = s.sample_index();
                        assert!(seen.insert(index), "index {index} repeated");
                        let b = index / spp as u64;
                        assert_eq!(*base.get_or_insert(b), b);
                    }
                }
            }
        }
    }
}

/// The zsobol per-pixel digit cache gives the index the digit-by-digit formula gives
/// (which `values_match_pbrt_v4_bit_for_bit` ties to pbrt-v4's values through the
/// cache): pixels visited in an order that returns to earlier ones, even and odd
/// powers of 2, dimensions inside and beyond the cached range, and sample numbers past
/// the pixel's count (which spill into the pixel bits).
#[test]
fn zsobol_pixel_digit_cache_changes_no_index() {
    let mut rep = Reporter::silent();
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = move |n: u64| {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state % n
    };
    for log in [0, 1, 2, 3, 5, 6, 9] {
        let spp = 1i32 << log;
        let mut s = ZSobolSampler::new(spp, [300, 200], RandomizeStrategy::FastOwen, 0, &mut rep);
        for _ in 0..4000 {
            let p = [next(300) as i32, next(200) as i32];
            let index = if next(8) == 0 { spp + next(3 * spp as u64 + 1) as i32 } else { next(spp as u64) as i32 };
            let dim = [0, 1, 2, 5, 30, 62, 63, 64, 65, 200][next(10) as usize];
            // Several samples of the pixel in a row, as the renderer takes them.
            for k in 0..1 + next(3) as i32 {
                s.start_pixel_sample(p, (index + k) % (4 * spp), dim);
                for _ in 0..3 {
                    let want = s.sample_index_uncached();
                    assert_eq!(s.sample_index(), want, "spp {spp}, pixel {p:?}, index {index}, dim {dim}");
                    s.get_2d();
                }
            }
        }
    }
}

/// Stratified: in every dimension a pixel's samples take each stratum once.
#[test]
fn stratified_strata_hold_one_sample_each() {
    for (nx, ny) in [(4, 4), (3, 5), (1, 7)] {
        let mut s = StratifiedSampler::new(nx, ny, true, 3);
        let n = (nx * ny) as usize;
        for p in [[0, 0], [17, 4]] {
            let mut strata2 = vec![vec![0; n]; 5];
            let mut strata1 = vec![vec![0; n]; 5];
            for i in 0..n as i32 {
                s.start_pixel_sample(p, i, 0);
                for d in 0..5 {
                    let u = s.get_2d();
                    let (x, y) = ((u[0] * nx as f32) as usize, (u[1] * ny as f32) as usize);
                    strata2[d][y * nx as usize + x] += 1;
                    strata1[d][(s.get_1d() * n as f32) as usize] += 1;
                }
            }
            assert!(strata2
                .iter()
                .chain(&strata1)
                .all(|c| c.iter().all(|&k| k == 1)));
        }
    }
}

/// pmj02bn: a pixel's positions, and its 1D values, take each stratum of
/// a sqrt(spp)-grid (and of spp 1D strata) once.
#[test]
fn pmj02bn_strata_hold_one_sample_each() {
    let mut rep = Reporter::silent();
    for root in [1usize, 2, 4, 8] {
        let n = root * root;
        let mut s = Pmj02bnSampler::new(n as i32, 9, &mut rep).unwrap();
        for p in [[0, 0], [5, 300], [1000, 2]] {
            let mut grid = vec![0; n];
            let mut strata1 = vec![vec![0; n]; 3];
            for i in 0..n as i32 {
                s.start_pixel_sample(p, i, 0);
                let u = s.get_pixel_2d();
                grid[(u[1] * root as f32) as usize * root + (u[0] * root as f32) as usize] += 1;
                for c in strata1.iter_mut() {
                    c[(s.get_1d() * n as f32) as usize] += 1;
                }
            }
            assert!(grid.iter().all(|&k| k == 1), "spp {n} pixel {p:?}");
            assert!(strata1.iter().all(|c| c.iter().all(|&k| k == 1)));
        }
    }
}

// ---- creation from scene parameters ------------------------------------

fn create_with(
    options: PbrtOptions,
    directive: &str,
    res: [i32; 2],
) -> (Result<Sampler, SceneError>, Vec<String>) {
    let mut b = BasicSceneBuilder::new(options.clone(), Reporter::silent());
    parse_string(&mut b, &format!("{}\nWorldBegin\n", directive)).expect("scene parses");
    let (desc, _) = b.finish().expect("scene builds");
    let mut rep = Reporter::silent();
    let r = Sampler::from_entity(&desc.sampler, res, &options, &mut rep);
    (
        r,
        rep.diagnostics.iter().map(|d| d.message.clone()).collect(),
    )
}

fn create(directive: &str) -> Result<Sampler, SceneError> {
    create_with(PbrtOptions::default(), directive, RES).0
}

#[test]
fn defaults_and_overrides() {
    // No Sampler directive: zsobol, 16 spp, fastowen.
    let s = create("").unwrap();
    assert_eq!((s.name(), s.samples_per_pixel()), ("ZSobolSampler", 16));
    match &s {
        Sampler::ZSobol(z) => assert_eq!(z.randomize_strategy(), RandomizeStrategy::FastOwen),
        _ => unreachable!(),
    }
    assert_eq!(
        create("Sampler \"independent\"")
            .unwrap()
            .samples_per_pixel(),
        4
    );
    assert_eq!(
        create("Sampler \"stratified\"")
            .unwrap()
            .samples_per_pixel(),
        16
    );
    match create("Sampler \"halton\"").unwrap() {
        Sampler::Halton(h) => assert_eq!(h.randomize_strategy(), RandomizeStrategy::PermuteDigits),
        _ => unreachable!(),
    }
    for name in ["sobol", "paddedsobol", "zsobol", "halton", "pmj02bn"] {
        let s = create(&format!("Sampler \"{name}\" \"integer pixelsamples\" 64")).unwrap();
        assert_eq!(s.samples_per_pixel(), 64, "{name}");
    }
    let spp = PbrtOptions {
        pixel_samples: Some(12),
        ..PbrtOptions::default()
    };
    let quick = PbrtOptions {
        quick_render: true,
        ..PbrtOptions::default()
    };
    for name in ["sobol", "paddedsobol", "halton", "independent", "pmj02bn"] {
        let d = format!("Sampler \"{name}\" \"integer pixelsamples\" 64");
        assert_eq!(
            create_with(spp.clone(), &d, RES)
                .0
                .unwrap()
                .samples_per_pixel(),
            12,
            "{name}"
        );
        let q = create_with(quick.clone(), &d, RES)
            .0
            .unwrap()
            .samples_per_pixel();
        assert_eq!(
            q,
            if name == "independent" { 64 } else { 1 },
            "{name} --quick"
        );
    }
    // --spp 12 on stratified: d = 3 (largest divisor <= sqrt 12), x = 4, y = 3.
    match create_with(spp, "Sampler \"stratified\" \"integer xsamples\" 2", RES)
        .0
        .unwrap()
    {
        Sampler::Stratified(s) => assert_eq!((s.x_pixel_samples(), s.y_pixel_samples()), (4, 3)),
        _ => unreachable!(),
    }
    assert_eq!(stratified::factor_spp(7), (7, 1));
    assert_eq!(stratified::factor_spp(16), (4, 4));
    assert_eq!(stratified::factor_spp(18), (6, 3));
    match create_with(quick, "Sampler \"stratified\"", RES).0.unwrap() {
        Sampler::Stratified(s) => assert_eq!(s.samples_per_pixel(), 1),
        _ => unreachable!(),
    }
}

#[test]
fn seed_comes_from_options_unless_given() {
    let draw_one = |options: PbrtOptions, d: &str| {
        let mut s = create_with(options, d, RES).0.unwrap();
        s.start_pixel_sample([3, 3], 1, 0);
        s.get_2d()
    };
    let seeded = PbrtOptions {
        seed: 5,
        ..PbrtOptions::default()
    };
    let a = draw_one(seeded.clone(), "Sampler \"independent\"");
    let b = draw_one(
        PbrtOptions::default(),
        "Sampler \"independent\" \"integer seed\" 5",
    );
    let c = draw_one(PbrtOptions::default(), "Sampler \"independent\"");
    let d = draw_one(seeded, "Sampler \"independent\" \"integer seed\" 0");
    assert_eq!(a, b);
    assert_eq!(c, d);
    assert_ne!(a, c);
}

#[test]
fn messages_follow_pbrt_v4() {
    let msg = |d: &str| create(d).err().map(|e| e.message).unwrap_or_default();
    assert_eq!(msg("Sampler \"bogus\""), "bogus: sampler type unknown.");
    assert_eq!(
        msg("Sampler \"halton\" \"string randomization\" \"fastowen\""),
        "\"fastowen\" randomization not supported by Halton sampler."
    );
    for (name, class) in [
        ("halton", "HaltonSampler"),
        ("sobol", "SobolSampler"),
        ("paddedsobol", "PaddedSobolSampler"),
        ("zsobol", "ZSobolSampler"),
    ] {
        assert_eq!(
            msg(&format!(
                "Sampler \"{name}\" \"string randomization\" \"xor\""
            )),
            format!("xor: unknown randomization strategy given to {class}")
        );
    }
    assert_eq!(
        msg("Sampler \"stratified\" \"float radius\" 1"),
        "\"radius\": unused parameter."
    );
    assert_eq!(
        msg("Sampler \"pmj02bn\" \"integer pixelsamples\" 262144"),
        "PMJ02BNSampler only supports up to 65536 samples per pixel"
    );
    assert!(msg("Sampler \"zsobol\" \"integer pixelsamples\" 0").contains("pixelsamples"));
    assert!(create("Sampler \"stratified\" \"integer xsamples\" -1").is_err());

    let warnings = |d: &str| create_with(PbrtOptions::default(), d, RES).1;
    assert_eq!(
        warnings("Sampler \"zsobol\" \"integer pixelsamples\" 12"),
        ["Sobol samplers with non power-of-two sample counts (12) are suboptimal."]
    );
    assert_eq!(
        warnings("Sampler \"paddedsobol\" \"integer pixelsamples\" 12"),
        ["Sobol samplers with non power-of-two sample counts (12) are suboptimal."]
    );
    assert_eq!(
        warnings("Sampler \"sobol\" \"integer pixelsamples\" 12"),
        ["Non power-of-two sample count 12 will perform suboptimally with the SobolSampler."]
    );
    assert_eq!(
        warnings("Sampler \"pmj02bn\" \"integer pixelsamples\" 8"),
        ["PMJ02BNSampler results are best with power-of-4 samples per pixel (1, 4, 16, 64, ...)"]
    );
    assert!(warnings("Sampler \"pmj02bn\" \"integer pixelsamples\" 64").is_empty());
    // zsobol keeps the power of 2 below a count that is not one, as pbrt-v4.
    assert_eq!(
        create("Sampler \"zsobol\" \"integer pixelsamples\" 12")
            .unwrap()
            .samples_per_pixel(),
        8
    );
}

/// Sample values do not depend on which thread draws which pixel.
#[test]
fn threads_do_not_change_values() {
    use rayon::prelude::*;
    let s = create("Sampler \"zsobol\"").unwrap();
    let draw_pixel = |s: &mut Sampler, p: [i32; 2]| {
        let mut v = Vec::new();
        for i in 0..s.samples_per_pixel() {
            s.start_pixel_sample(p, i, 0);
            v.extend(s.get_pixel_2d());
            v.push(s.get_1d());
        }
        v
    };
    let pixels: Vec<[i32; 2]> = (0..40).flat_map(|y| (0..40).map(move |x| [x, y])).collect();
    let serial: Vec<Vec<f32>> = {
        let mut t = s.clone();
        pixels.iter().map(|&p| draw_pixel(&mut t, p)).collect()
    };
    let parallel: Vec<Vec<f32>> = pixels
        .par_iter()
        .map_with(s.clone(), |t, &p| draw_pixel(t, p))
        .collect();
    assert_eq!(serial, parallel);
}

// ---- pspec --------------------------------------------------------------

fn opts(sampler: &str, n_points: i32, n_sets: Option<i32>, res: i32) -> pspec::PspecOptions {
    pspec::PspecOptions {
        sampler: sampler.into(),
        n_points,
        n_sets,
        resolution: res,
        outbase: None,
    }
}

fn compute(o: &pspec::PspecOptions) -> pspec::PspecResult {
    let mut err = Vec::new();
    pspec::compute(
        o,
        &mut std::io::empty(),
        std::path::Path::new("."),
        &mut err,
    )
    .unwrap()
}

/// Checks `pspec`'s spectrum of `points` at resolution `res` against the
/// definition evaluated directly in f64: |Σ exp(-2πi (wx u + wy v))|² / N,
/// within `tol` relative (absolute below 1).
fn check_against_definition(points: &[[f32; 2]], res: usize, tol: f64) {
    let mut ps = pspec::PowerSpectrum::new(res);
    ps.add_set(points);
    let got = ps.normalized();
    let c = (res / 2) as f64;
    for y in 0..res {
        for x in 0..res {
            let (wx, wy) = (x as f64 - c, y as f64 - c);
            let (mut re, mut im) = (0.0f64, 0.0f64);
            for p in points {
                let a = -2.0 * std::f64::consts::PI * (wx * p[0] as f64 + wy * p[1] as f64);
                re += a.cos();
                im += a.sin();
            }
            let want = (re * re + im * im) / points.len() as f64;
            let g = got[y * res + x] as f64;
            assert!((g - want).abs() <= tol * want.max(1.0), "({x}, {y}): {g} vs {want}");
        }
    }
    // The centre is N.
    let n = points.len() as f32;
    assert!((got[(res / 2) * res + res / 2] - n).abs() < 1e-3 * n.max(1.0));
}

/// The separated, blocked transform equals the definition.
#[test]
fn pspec_spectrum_matches_definition() {
    let points = pspec::generate_points("independent", 37, 3).unwrap();
    check_against_definition(&points, 71, 1e-4); // more than one column block
    // More points than one block of the transform: the blocks continue one
    // sum, so the result is the same as the definition's.
    let many = pspec::generate_points("sobol.owen", pspec::POINT_BLOCK as i32 * 2 + 77, 1).unwrap();
    check_against_definition(&many, 9, 1e-3);
}

/// White noise has expected power exactly 1 at every nonzero integer
/// frequency: the radial average of independent points is flat at 1.
#[test]
fn pspec_independent_is_flat() {
    let r = compute(&opts("independent", 256, Some(16), 101));
    assert_eq!(r.n_sets, 16);
    let band: Vec<f64> = r
        .radial
        .iter()
        .filter(|(i, _)| *i >= 8)
        .map(|(_, v)| *v)
        .collect();
    let mean = band.iter().sum::<f64>() / band.len() as f64;
    assert!((mean - 1.0).abs() < 0.05, "mean power {mean}");
    for (i, v) in &r.radial {
        if *i >= 8 {
            // Each bucket averages about 2π i × 16 exponential variables.
            assert!(
                (v - 1.0).abs() < 5.0 / (2.0 * std::f64::consts::PI * *i as f64 * 16.0).sqrt(),
                "radius {i}: {v}"
            );
        }
    }
}

/// Stratified, pmj02bn and z-order Sobol' points have little energy at low
/// frequencies (blue noise); independent points do not. Measured here (1024
/// points, 4 sets, mean power over radii 1–8): independent 0.96,
/// stratified 0.086, pmj02bn 0.032, sobol.z 0.043.
#[test]
fn pspec_low_frequency_energy() {
    let low = |name: &str| {
        let r = compute(&opts(name, 1024, Some(2), 65));
        let v: Vec<f64> = r
            .radial
            .iter()
            .filter(|(i, _)| *i <= 8)
            .map(|(_, v)| *v)
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    assert!(low("independent") > 0.7);
    for (name, bound) in [("stratified", 0.15), ("pmj02bn", 0.06), ("sobol.z", 0.08)] {
        let e = low(name);
        assert!(e < bound, "{name}: mean power at radii 1-8 is {e}");
    }
}

#[test]
fn pspec_does_not_depend_on_thread_count() {
    let run_with = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| compute(&opts("pmj02bn", 512, Some(2), 151)).spectrum)
    };
    let one = run_with(1);
    let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&one), bits(&run_with(2)));
    assert_eq!(bits(&one), bits(&run_with(3)));
}

/// A fresh scratch folder for this test, removed when the guard is dropped.
fn temp_dir(name: &str) -> common::TestDir {
    common::temp_dir(&format!("pspec-{name}"))
}

fn run_pspec(args: &[&str], stdin: &[u8], cwd: &std::path::Path) -> (i32, String) {
    let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    let mut err = Vec::new();
    let code = pspec::run(&args, &mut &stdin[..], &mut err, cwd);
    (code, String::from_utf8_lossy(&err).into_owned())
}

#[test]
fn pspec_writes_exr_and_text() {
    let dir = temp_dir("out");
    let (code, err) = run_pspec(
        &["halton", "--npoints", "64", "--resolution", "20"],
        b"",
        &dir,
    );
    assert_eq!(code, 0, "{err}");
    // --nsets defaults to 4 (pbrt-v4 documents 4; its code never stops).
    let txt = std::fs::read_to_string(dir.join("halton-64pts-4sets.txt")).unwrap();
    let lines: Vec<&str> = txt.lines().collect();
    // Resolution 20 becomes 21; radii 1..9.
    assert_eq!(lines.len(), 9);
    for (k, line) in lines.iter().enumerate() {
        let (i, v) = line.split_once(' ').unwrap();
        assert_eq!(i, (k + 1).to_string());
        assert_eq!(v.split_once('.').unwrap().1.len(), 6, "{line}");
    }
    let r = compute(&opts("halton", 64, None, 20));
    assert_eq!(r.base, "halton-64pts-4sets");
    assert_eq!(txt, pspec::radial_average_text(&r.radial));
    let img = pbrt::image::read(&dir.join("halton-64pts-4sets.exr"))
        .unwrap()
        .image;
    assert_eq!(img.resolution(), [21, 21]);
    assert_eq!(img.channel_names(), ["power"]);
    assert_eq!(img.f32_data(), &r.spectrum[..]);
    // Unrandomized Halton: every set is the same, so the average is one set's.
    let one = compute(&opts("halton", 64, Some(1), 20));
    for (a, b) in r.spectrum.iter().zip(&one.spectrum) {
        assert!((a - b).abs() <= 1e-5 * b.max(1.0));
    }
}

#[test]
fn pspec_command_line() {
    let dir = temp_dir("cli");
    let (code, err) = run_pspec(&[], b"", &dir);
    assert_eq!(code, 1);
    assert!(err.contains("usage: pspec <sampler>"));
    let (code, err) = run_pspec(&["--help"], b"", &dir);
    assert_eq!(code, 0);
    assert!(err.contains("(Default: 4 for the generated point sets"));
    let (code, err) = run_pspec(&["halton", "extra"], b"", &dir);
    assert_eq!(code, 1);
    assert!(err.contains("pspec: unknown argument \"extra\""));
    let (code, err) = run_pspec(&["halton", "--bogus"], b"", &dir);
    assert_eq!(code, 1);
    assert!(err.contains("pspec: unknown argument \"--bogus\""));
    let (code, err) = run_pspec(&["nonsense"], b"", &dir);
    assert_eq!(code, 1);
    assert!(err.contains("pspec: nonsense: sampler unknown"));
    let (code, err) = run_pspec(&["halton", "--npoints", "many"], b"", &dir);
    assert_eq!(code, 1);
    assert!(err.contains("invalid value \"many\" for --npoints argument"));
    let (code, err) = run_pspec(
        &["sobol.z", "--npoints", "100", "--resolution", "9"],
        b"",
        &dir,
    );
    assert_eq!(code, 1);
    assert!(err.contains("Must use power of 2 points for \"sobol.z\"."));
    let (code, err) = run_pspec(&["grid", "--npoints", "0"], b"", &dir);
    assert_eq!(code, 1, "{err}");
}

#[test]
fn pspec_reads_points() {
    let dir = temp_dir("in");
    let pts = pspec::generate_points("sobol.owen", 16, 0).unwrap();
    let text: String = pts.iter().map(|p| format!("{} {}\n", p[0], p[1])).collect();
    // stdin.dat: sets separated by '#'; all of them by default.
    let o = opts("stdin.dat", 16, None, 15);
    let input = format!("{text}#\n{text}#\n");
    let r = pspec::compute(&o, &mut input.as_bytes(), &dir, &mut Vec::new()).unwrap();
    assert_eq!(r.n_sets, 2);
    let mut ps = pspec::PowerSpectrum::new(15);
    ps.add_set(&pts);
    for (a, b) in r.spectrum.iter().zip(ps.normalized()) {
        assert!((a - b).abs() <= 1e-5 * b.max(1.0));
    }
    let e = pspec::compute(
        &o,
        &mut format!("{text}#\n0.5 0.5\n").as_bytes(),
        &dir,
        &mut Vec::new(),
    )
    .unwrap_err();
    assert_eq!(
        e,
        "Partial point set provided in standard input: have 1 points at EOF."
    );
    // stdin.binary: f32 pairs.
    let mut bytes = Vec::new();
    for p in pts.iter().chain(&pts).chain(&pts) {
        bytes.extend(p[0].to_le_bytes());
        bytes.extend(p[1].to_le_bytes());
    }
    let ob = opts("stdin.binary", 16, Some(2), 15);
    assert_eq!(
        pspec::compute(&ob, &mut &bytes[..], &dir, &mut Vec::new())
            .unwrap()
            .n_sets,
        2
    );
    let ob = opts("stdin.binary", 16, None, 15);
    assert_eq!(
        pspec::compute(&ob, &mut &bytes[..], &dir, &mut Vec::new())
            .unwrap()
            .n_sets,
        3
    );
    let e = pspec::compute(&ob, &mut &bytes[..bytes.len() - 8], &dir, &mut Vec::new()).unwrap_err();
    assert!(e.contains("have 15 points at EOF"), "{e}");
    // cwd.pts: files pts-*, a short one skipped with pbrt-v4's warning.
    let oc = opts("cwd.pts", 16, None, 15);
    let e = pspec::compute(&oc, &mut std::io::empty(), &dir, &mut Vec::new()).unwrap_err();
    assert!(e.contains("pts-*"));
    std::fs::write(dir.join("pts-a"), &text).unwrap();
    std::fs::write(dir.join("pts-b"), "0.1 0.2\n").unwrap();
    std::fs::write(dir.join("pts-c"), &text).unwrap();
    std::fs::write(dir.join("other"), "garbage").unwrap();
    let mut warn = Vec::new();
    let r = pspec::compute(&oc, &mut std::io::empty(), &dir, &mut warn).unwrap();
    assert_eq!(r.n_sets, 2);
    let warn = String::from_utf8(warn).unwrap();
    assert!(
        warn.contains("pts-b: premature EOF. Read 1 / 16 points. Ignoring file."),
        "{warn}"
    );
}
