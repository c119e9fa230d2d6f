//! From a parsed scene to an image (pbrt-v4 `scene.cpp` object creation,
//! `cpu/render.cpp`, `cpu/integrators.cpp`'s render loop).

pub mod spectra;
