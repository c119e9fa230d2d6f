//! Samplers (pbrt-v4 `samplers.{h,cpp}`, book chapter 8; spec §3.2): the
//! [`Sampler`] enum dispatches by `match` to one type per file.
//!
//! The interface the integrators use, as pbrt-v4's:
//! [`Sampler::start_pixel_sample`] (pixel, sample index, first dimension),
//! then [`Sampler::get_1d`], [`Sampler::get_2d`] and [`Sampler::get_pixel_2d`],
//! each consuming dimensions as pbrt-v4 does. Every value is a pure function
//! of (pixel, sample index, dimension, seed, parameters): no sampler carries
//! state from one pixel sample to the next, so a render does not depend on
//! how pixels are spread over threads. Clone one sampler per thread
//! ([`Clone`] shares the large read-only tables).
//!
//! For the same seed and parameters the values equal pbrt-v4's bit for bit,
//! except: `pmj02bn` (its point tables and blue-noise textures are generated
//! here, see `pmj02bn.rs`), and `stratified`, where pbrt-v4 can return
//! exactly 1.0 when the jitter rounds up and we return the largest float
//! below 1.
//!
//! | name | parameters (defaults) |
//! |---|---|
//! | `zsobol` (the default) | `integer pixelsamples` 16, `string randomization` "fastowen", `integer seed` |
//! | `paddedsobol` | `integer pixelsamples` 16, `string randomization` "fastowen", `integer seed` |
//! | `sobol` | `integer pixelsamples` 16, `string randomization` "fastowen", `integer seed` |
//! | `halton` | `integer pixelsamples` 16, `string randomization` "permutedigits", `integer seed` |
//! | `pmj02bn` | `integer pixelsamples` 16, `integer seed` |
//! | `independent` | `integer pixelsamples` 4, `integer seed` |
//! | `stratified` | `bool jitter` true, `integer xsamples` 4, `integer ysamples` 4, `integer seed` |
//!
//! `seed` defaults to `--seed` (0). `--spp` overrides the sample count (for
//! `stratified` it is factored into x·y with y the largest divisor at most
//! its square root); `--quick` makes it 1 for all but `independent`.

pub mod halton;
pub mod independent;
pub mod paddedsobol;
pub mod pmj02bn;
pub mod sobol;
pub mod stratified;
pub mod zsobol;

pub use halton::HaltonSampler;
pub use independent::IndependentSampler;
pub use paddedsobol::PaddedSobolSampler;
pub use pmj02bn::Pmj02bnSampler;
pub use sobol::SobolSampler;
pub use stratified::StratifiedSampler;
pub use zsobol::ZSobolSampler;

pub use crate::util::lowdiscrepancy::RandomizeStrategy;

use crate::scene::description::SceneEntity;
use crate::scene::options::PbrtOptions;
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result, SceneError};
use crate::util::error::Reporter;

/// The sampler names pbrt-v4 knows.
pub const SAMPLER_NAMES: &[&str] = &[
    "zsobol",
    "paddedsobol",
    "halton",
    "sobol",
    "pmj02bn",
    "independent",
    "stratified",
];

/// One of pbrt-v4's samplers.
#[derive(Clone, Debug)]
pub enum Sampler {
    Independent(IndependentSampler),
    Stratified(StratifiedSampler),
    Halton(HaltonSampler),
    Sobol(SobolSampler),
    PaddedSobol(PaddedSobolSampler),
    ZSobol(ZSobolSampler),
    Pmj02bn(Pmj02bnSampler),
}

impl Sampler {
    /// pbrt-v4 `Sampler::Create`: the named sampler from its parameters,
    /// the film's full resolution and the command-line options; warnings go
    /// to `reporter`. Unused parameters are an error, as in pbrt-v4.
    pub fn create(
        name: &str,
        params: &ParameterDictionary,
        full_resolution: [i32; 2],
        options: &PbrtOptions,
        loc: Option<&FileLoc>,
        reporter: &mut Reporter,
    ) -> Result<Sampler> {
        let sampler = match name {
            "zsobol" => Sampler::ZSobol(ZSobolSampler::create(
                params,
                full_resolution,
                options,
                loc,
                reporter,
            )?),
            "paddedsobol" => {
                Sampler::PaddedSobol(PaddedSobolSampler::create(params, options, loc, reporter)?)
            }
            "halton" => Sampler::Halton(HaltonSampler::create(
                params,
                full_resolution,
                options,
                loc,
            )?),
            "sobol" => Sampler::Sobol(SobolSampler::create(
                params,
                full_resolution,
                options,
                loc,
                reporter,
            )?),
            "pmj02bn" => Sampler::Pmj02bn(Pmj02bnSampler::create(params, options, loc, reporter)?),
            "independent" => {
                Sampler::Independent(IndependentSampler::create(params, options, loc)?)
            }
            "stratified" => Sampler::Stratified(StratifiedSampler::create(params, options, loc)?),
            _ => {
                return Err(SceneError::new(
                    loc,
                    format!("{}: sampler type unknown.", name),
                ))
            }
        };
        params.report_unused()?;
        Ok(sampler)
    }

    /// [`Sampler::create`] for the scene's `Sampler` entity.
    pub fn from_entity(
        entity: &SceneEntity,
        full_resolution: [i32; 2],
        options: &PbrtOptions,
        reporter: &mut Reporter,
    ) -> Result<Sampler> {
        Sampler::create(
            &entity.name,
            &entity.parameters,
            full_resolution,
            options,
            entity.loc.as_ref(),
            reporter,
        )
    }

    /// pbrt-v4's class name (`Name()`).
    pub fn name(&self) -> &'static str {
        match self {
            Sampler::Independent(_) => "IndependentSampler",
            Sampler::Stratified(_) => "StratifiedSampler",
            Sampler::Halton(_) => "HaltonSampler",
            Sampler::Sobol(_) => "SobolSampler",
            Sampler::PaddedSobol(_) => "PaddedSobolSampler",
            Sampler::ZSobol(_) => "ZSobolSampler",
            Sampler::Pmj02bn(_) => "PMJ02BNSampler",
        }
    }

    #[inline]
    pub fn samples_per_pixel(&self) -> i32 {
        match self {
            Sampler::Independent(s) => s.samples_per_pixel(),
            Sampler::Stratified(s) => s.samples_per_pixel(),
            Sampler::Halton(s) => s.samples_per_pixel(),
            Sampler::Sobol(s) => s.samples_per_pixel(),
            Sampler::PaddedSobol(s) => s.samples_per_pixel(),
            Sampler::ZSobol(s) => s.samples_per_pixel(),
            Sampler::Pmj02bn(s) => s.samples_per_pixel(),
        }
    }

    /// Starts sample `index` of pixel `p` at `dimension` (0 for a camera
    /// sample; the dimension count restarts for each pixel sample).
    #[inline]
    pub fn start_pixel_sample(&mut self, p: [i32; 2], index: i32, dimension: i32) {
        match self {
            Sampler::Independent(s) => s.start_pixel_sample(p, index, dimension),
            Sampler::Stratified(s) => s.start_pixel_sample(p, index, dimension),
            Sampler::Halton(s) => s.start_pixel_sample(p, index, dimension),
            Sampler::Sobol(s) => s.start_pixel_sample(p, index, dimension),
            Sampler::PaddedSobol(s) => s.start_pixel_sample(p, index, dimension),
            Sampler::ZSobol(s) => s.start_pixel_sample(p, index, dimension),
            Sampler::Pmj02bn(s) => s.start_pixel_sample(p, index, dimension),
        }
    }

    /// The next dimension's value, in [0, 1).
    #[inline]
    pub fn get_1d(&mut self) -> f32 {
        match self {
            Sampler::Independent(s) => s.get_1d(),
            Sampler::Stratified(s) => s.get_1d(),
            Sampler::Halton(s) => s.get_1d(),
            Sampler::Sobol(s) => s.get_1d(),
            Sampler::PaddedSobol(s) => s.get_1d(),
            Sampler::ZSobol(s) => s.get_1d(),
            Sampler::Pmj02bn(s) => s.get_1d(),
        }
    }

    /// The next two dimensions' values, in [0, 1)².
    #[inline]
    pub fn get_2d(&mut self) -> [f32; 2] {
        match self {
            Sampler::Independent(s) => s.get_2d(),
            Sampler::Stratified(s) => s.get_2d(),
            Sampler::Halton(s) => s.get_2d(),
            Sampler::Sobol(s) => s.get_2d(),
            Sampler::PaddedSobol(s) => s.get_2d(),
            Sampler::ZSobol(s) => s.get_2d(),
            Sampler::Pmj02bn(s) => s.get_2d(),
        }
    }

    /// The sample's position inside its pixel, in [0, 1)².
    #[inline]
    pub fn get_pixel_2d(&mut self) -> [f32; 2] {
        match self {
            Sampler::Independent(s) => s.get_pixel_2d(),
            Sampler::Stratified(s) => s.get_pixel_2d(),
            Sampler::Halton(s) => s.get_pixel_2d(),
            Sampler::Sobol(s) => s.get_pixel_2d(),
            Sampler::PaddedSobol(s) => s.get_pixel_2d(),
            Sampler::ZSobol(s) => s.get_pixel_2d(),
            Sampler::Pmj02bn(s) => s.get_pixel_2d(),
        }
    }
}

// ---- helpers shared by the Create functions ----------------------------

/// `pixelsamples` with the `--spp` and (unless `independent`) `--quick`
/// overrides, in pbrt-v4's order.
pub(crate) fn pixel_samples(
    params: &ParameterDictionary,
    default: i32,
    options: &PbrtOptions,
    quick: bool,
    loc: Option<&FileLoc>,
) -> Result<i32> {
    let mut n = params.get_one_int("pixelsamples", default)?;
    if let Some(spp) = options.pixel_samples {
        n = spp;
    }
    if quick && options.quick_render {
        n = 1;
    }
    check_positive(n, "pixelsamples", params, loc)?;
    Ok(n)
}

/// pbrt-v4 has no check here and misbehaves on counts below 1; we stop
/// with an error at the parameter (or the directive).
pub(crate) fn check_positive(
    n: i32,
    name: &str,
    params: &ParameterDictionary,
    loc: Option<&FileLoc>,
) -> Result<()> {
    if n < 1 {
        let at = params.loc(name).or(loc);
        return Err(SceneError::new(
            at,
            format!("\"{}\" must be at least 1; got {}.", name, n),
        ));
    }
    Ok(())
}

/// `seed`, defaulting to `--seed`.
pub(crate) fn seed(params: &ParameterDictionary, options: &PbrtOptions) -> Result<i32> {
    params.get_one_int("seed", options.seed)
}

/// `randomization` for the Sobol' samplers (all four strategies).
pub(crate) fn sobol_randomization(
    params: &ParameterDictionary,
    class: &str,
    loc: Option<&FileLoc>,
) -> Result<RandomizeStrategy> {
    let s = params.get_one_string("randomization", "fastowen")?;
    RandomizeStrategy::from_name(&s).ok_or_else(|| {
        SceneError::new(
            loc,
            format!("{}: unknown randomization strategy given to {}", s, class),
        )
    })
}
