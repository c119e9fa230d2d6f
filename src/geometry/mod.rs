//! Geometry shared by shapes, the accelerators, cameras and integrators
//! (book chapter 3): 3D bounds, rays, and the medium interface every
//! intersection carries. Vectors and points are `glam::Vec3`.

pub mod bounds3;
pub mod ray;

pub use bounds3::Bounds3f;
pub use ray::{MediumInterface, MediumRef, Ray, RayDifferential};
