//! Pixel reconstruction filters (pbrt-v4 `filters.{h,cpp}`, book §8.8;
//! spec §3.3). The [`Filter`] enum dispatches by `match` to one type per
//! file:
//!
//! | name | file | parameters (defaults) |
//! |---|---|---|
//! | `gaussian` (the scene default) | `gaussian.rs` | `float xradius` 1.5, `float yradius` 1.5, `float sigma` 0.5 |
//! | `box` | `boxfilter.rs` | `float xradius` 0.5, `float yradius` 0.5 |
//! | `mitchell` | `mitchell.rs` | `float xradius` 2, `float yradius` 2, `float B` 1/3, `float C` 1/3 |
//! | `sinc` (Lanczos) | `sinc.rs` | `float xradius` 4, `float yradius` 4, `float tau` 3 |
//! | `triangle` | `triangle.rs` | `float xradius` 2, `float yradius` 2 |
//!
//! Each filter is `f(x, y)` on `[-xradius, xradius] × [-yradius, yradius]`
//! and zero outside. [`Filter::sample`] draws an offset from the filter for
//! a camera sample and returns the weight to give it: box and triangle are
//! sampled exactly (weight 1); the others through a [`FilterSampler`], a
//! table of the filter at 32 cells per unit of radius sampled in proportion
//! to `|f|`, whose weight `f/pdf` carries the sign of negative lobes.
//!
//! Beyond pbrt-v4, which would crash or produce NaNs: a negative or
//! non-finite radius, a non-positive radius for a tabulated filter, a
//! table of more than 2^24 cells, a non-positive `sigma` and a zero `tau`
//! are errors at the directive's location.

mod boxfilter;
mod gaussian;
mod mitchell;
mod sampler;
mod sinc;
mod triangle;

pub use boxfilter::BoxFilter;
pub use gaussian::GaussianFilter;
pub use mitchell::MitchellFilter;
pub use sampler::FilterSampler;
pub use sinc::LanczosSincFilter;
pub use triangle::TriangleFilter;

use glam::Vec2;

use crate::scene::description::SceneEntity;
use crate::scene::paramdict::ParameterDictionary;
use crate::scene::{FileLoc, Result, SceneError};
use crate::util::error::Reporter;

/// The filter names pbrt-v4 knows.
pub const FILTER_NAMES: &[&str] = &["box", "gaussian", "mitchell", "sinc", "triangle"];

/// An offset from the pixel sample position and the weight the sample
/// carries (pbrt-v4 `FilterSample`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilterSample {
    pub p: Vec2,
    pub weight: f32,
}

/// One of pbrt-v4's filters. Cloning is cheap: the sampling tables are
/// shared.
#[derive(Clone, Debug)]
pub enum Filter {
    Box(BoxFilter),
    Gaussian(GaussianFilter),
    Mitchell(MitchellFilter),
    Sinc(LanczosSincFilter),
    Triangle(TriangleFilter),
}

/// pbrt-v4's default filter: gaussian with radius 1.5 and sigma 0.5.
impl Default for Filter {
    fn default() -> Filter {
        Filter::Gaussian(GaussianFilter::new(Vec2::splat(1.5), 0.5))
    }
}

impl Filter {
    /// pbrt-v4 `Filter::Create`: the named filter from its parameters.
    /// Unused parameters are an error, as in pbrt-v4. `reporter` is there
    /// for symmetry with the other `create` functions (no filter warns).
    pub fn create(
        name: &str,
        params: &ParameterDictionary,
        loc: Option<&FileLoc>,
        _reporter: &mut Reporter,
    ) -> Result<Filter> {
        let filter = match name {
            "box" => Filter::Box(BoxFilter::create(params, loc)?),
            "gaussian" => Filter::Gaussian(GaussianFilter::create(params, loc)?),
            "mitchell" => Filter::Mitchell(MitchellFilter::create(params, loc)?),
            "sinc" => Filter::Sinc(LanczosSincFilter::create(params, loc)?),
            "triangle" => Filter::Triangle(TriangleFilter::create(params, loc)?),
            _ => return Err(SceneError::new(loc, format!("{}: filter type unknown.", name))),
        };
        params.report_unused()?;
        Ok(filter)
    }

    /// [`Filter::create`] for the scene's `PixelFilter` entity.
    pub fn from_entity(entity: &SceneEntity, reporter: &mut Reporter) -> Result<Filter> {
        Filter::create(&entity.name, &entity.parameters, entity.loc.as_ref(), reporter)
    }

    /// The scene name of this filter.
    pub fn name(&self) -> &'static str {
        match self {
            Filter::Box(_) => "box",
            Filter::Gaussian(_) => "gaussian",
            Filter::Mitchell(_) => "mitchell",
            Filter::Sinc(_) => "sinc",
            Filter::Triangle(_) => "triangle",
        }
    }

    /// Half-widths in x and y; the filter is zero beyond them.
    #[inline]
    pub fn radius(&self) -> Vec2 {
        match self {
            Filter::Box(f) => f.radius(),
            Filter::Gaussian(f) => f.radius(),
            Filter::Mitchell(f) => f.radius(),
            Filter::Sinc(f) => f.radius(),
            Filter::Triangle(f) => f.radius(),
        }
    }

    /// The filter's value at offset `p` from the pixel centre.
    #[inline]
    pub fn evaluate(&self, p: Vec2) -> f32 {
        match self {
            Filter::Box(f) => f.evaluate(p),
            Filter::Gaussian(f) => f.evaluate(p),
            Filter::Mitchell(f) => f.evaluate(p),
            Filter::Sinc(f) => f.evaluate(p),
            Filter::Triangle(f) => f.evaluate(p),
        }
    }

    /// `∫∫ f(x, y) dx dy` over the filter's support (splats are divided by
    /// it).
    pub fn integral(&self) -> f32 {
        match self {
            Filter::Box(f) => f.integral(),
            Filter::Gaussian(f) => f.integral(),
            Filter::Mitchell(f) => f.integral(),
            Filter::Sinc(f) => f.integral(),
            Filter::Triangle(f) => f.integral(),
        }
    }

    /// An offset distributed as `|f|` for `u ∈ [0,1)²`, with the weight
    /// `f/pdf` (constant in magnitude; negative in negative lobes).
    #[inline]
    pub fn sample(&self, u: Vec2) -> FilterSample {
        match self {
            Filter::Box(f) => f.sample(u),
            Filter::Gaussian(f) => f.sample(u),
            Filter::Mitchell(f) => f.sample(u),
            Filter::Sinc(f) => f.sample(u),
            Filter::Triangle(f) => f.sample(u),
        }
    }
}

/// `xradius`/`yradius` with the given defaults, checked to be finite and
/// non-negative (positive when `tabulated`).
fn read_radius(params: &ParameterDictionary, default: f32, tabulated: bool, loc: Option<&FileLoc>) -> Result<Vec2> {
    let r = Vec2::new(params.get_one_float("xradius", default)?, params.get_one_float("yradius", default)?);
    for (name, v) in [("xradius", r.x), ("yradius", r.y)] {
        let bad = !v.is_finite() || v < 0.0 || (tabulated && v == 0.0);
        if bad {
            let need = if tabulated { "positive" } else { "non-negative" };
            return Err(SceneError::new(
                params.loc(name).or(loc),
                format!("\"{name}\" must be a finite {need} value (got {v})"),
            ));
        }
    }
    if tabulated {
        sampler::check_table_size(r).map_err(|m| SceneError::new(loc, m))?;
    }
    Ok(r)
}
