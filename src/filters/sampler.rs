//! The tabulated filter sampler (pbrt-v4 `FilterSampler`, book §8.8.1):
//! the filter evaluated at the centres of a grid of `⌊32·r⌋` cells per
//! axis over `[-r, r]²`, sampled by a piecewise-constant distribution over
//! `|f|` (the marginal over rows, then the row's conditional; the algorithm
//! of [`PiecewiseConstant2D`](crate::util::sampling::PiecewiseConstant2D),
//! kept here as its 1D parts because the weight needs the chosen cell's
//! signed value). A sample's weight is `f(cell) / pdf`, i.e. `±∫|f|` of the
//! table, so negative lobes give negative weights.

use glam::Vec2;

use super::FilterSample;
use crate::geometry::vecmath::lerp;
use crate::util::sampling::PiecewiseConstant1D;

/// Table cells per unit of filter radius (pbrt-v4's constant).
const CELLS_PER_UNIT: f32 = 32.0;

/// The largest table we build (beyond it, pbrt-v4 would allocate
/// whatever the radius asks for).
const MAX_CELLS: usize = 1 << 24;

/// Cells per axis for radius `r` (at least one).
fn cells(r: Vec2) -> (usize, usize) {
    let n = |v: f32| ((CELLS_PER_UNIT * v) as usize).max(1);
    (n(r.x), n(r.y))
}

/// An error message if the table for radius `r` would be too large.
pub(super) fn check_table_size(r: Vec2) -> Result<(), String> {
    let (nx, ny) = cells(r);
    match nx.checked_mul(ny) {
        Some(n) if n <= MAX_CELLS => Ok(()),
        _ => Err(format!(
            "filter radius ({}, {}) needs a sampling table of {nx} x {ny} cells; at most {MAX_CELLS} are supported",
            r.x, r.y
        )),
    }
}

/// A filter tabulated for sampling in proportion to `|f|`.
pub struct FilterSampler {
    radius: Vec2,
    nx: usize,
    /// Signed filter values, row by row (row = y).
    f: Vec<f32>,
    /// Density over rows (y), from each row's integral of `|f|`.
    marginal: PiecewiseConstant1D,
    /// Density over x within each row.
    conditional: Vec<PiecewiseConstant1D>,
}

/// Prints the table's size, not its values.
impl std::fmt::Debug for FilterSampler {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let (nx, ny) = self.resolution();
        write!(f, "FilterSampler {{ radius: {:?}, cells: {nx} x {ny} }}", self.radius)
    }
}

impl FilterSampler {
    /// Tabulates `eval` at the cell centres over `[-radius, radius]²`.
    pub fn new(radius: Vec2, eval: impl Fn(Vec2) -> f32) -> FilterSampler {
        let (nx, ny) = cells(radius);
        let mut f = Vec::with_capacity(nx * ny);
        for y in 0..ny {
            for x in 0..nx {
                let t = Vec2::new((x as f32 + 0.5) / nx as f32, (y as f32 + 0.5) / ny as f32);
                f.push(eval(Vec2::new(lerp(t.x, -radius.x, radius.x), lerp(t.y, -radius.y, radius.y))));
            }
        }
        let conditional: Vec<PiecewiseConstant1D> = f
            .chunks(nx)
            .map(|row| PiecewiseConstant1D::with_domain(row, -radius.x, radius.x))
            .collect();
        let row_integrals: Vec<f32> = conditional.iter().map(|c| c.integral()).collect();
        let marginal = PiecewiseConstant1D::with_domain(&row_integrals, -radius.y, radius.y);
        FilterSampler {
            radius,
            nx,
            f,
            marginal,
            conditional,
        }
    }

    /// The tabulated domain's half-widths.
    pub fn radius(&self) -> Vec2 {
        self.radius
    }

    /// `(nx, ny)`: the table's size.
    pub fn resolution(&self) -> (usize, usize) {
        (self.nx, self.conditional.len())
    }

    /// `∫|f|` of the table (the weight's magnitude).
    pub fn abs_integral(&self) -> f32 {
        self.marginal.integral()
    }

    /// A point distributed as the table's `|f|`, weighted `f/pdf`; weight 0
    /// if the table is zero everywhere.
    pub fn sample(&self, u: Vec2) -> FilterSample {
        let (y, pdf_y, iy) = self.marginal.sample(u.y);
        let (x, pdf_x, ix) = self.conditional[iy].sample(u.x);
        let pdf = pdf_x * pdf_y;
        let value = self.f[iy * self.nx + ix];
        FilterSample {
            p: Vec2::new(x, y),
            weight: if pdf > 0.0 { value / pdf } else { 0.0 },
        }
    }
}
