//! pbrt-rs: pbrt-v4 and its tool suite as one Rust library.
//!
//! Layers, lowest first (see ARCHITECTURE.md): `util`, `color`, `mesh`,
//! `scene`, then the render objects (later issues), `tools`.

pub mod accel;
pub mod cameras;
pub mod bxdfs;
pub mod color;
pub mod film;
pub mod filters;
pub mod geometry;
pub mod image;
pub mod integrators;
pub mod lights;
pub mod lightsamplers;
pub mod materials;
pub mod mesh;
pub mod samplers;
pub mod scene;
pub mod shapes;
pub mod render;
pub mod spectrum;
pub mod textures;
pub mod tools;
pub mod util;
