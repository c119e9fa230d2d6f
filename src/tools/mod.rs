//! The logic of each binary, callable as a library.

pub mod imgtool;
pub mod pbrt;
pub mod plytool;
pub mod pspec;
pub mod rgb2spec_opt;
