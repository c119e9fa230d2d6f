//! Utilities shared by every layer: error reporting, argument parsing in
//! pbrt-v4's style, float printing, file helpers, bounds and transforms.

pub mod args;
pub mod bounds;
pub mod error;
pub mod file;
pub mod float_fmt;
pub mod transform;
pub mod hash;
pub mod lowdiscrepancy;
pub mod pmj02;
pub mod primes;
pub mod rng;
pub mod sampling;
pub mod sobol_matrices;
