//! Geometry shared by shapes, the accelerators, cameras and integrators
//! (book chapters 3 and 6): 3D bounds, rays, the medium interface every
//! intersection carries, interval arithmetic for error bounds, frames,
//! direction cones, interactions, and the float and vector helpers they
//! use. Vectors and points are `glam::Vec3`.
//!
//! This module sits beside `util` at the bottom of the layering: it uses
//! `util::transform`, and `util::sampling` uses its vector helpers and
//! [`Frame`].

pub mod bounds3;
pub mod direction_cone;
pub mod frame;
pub mod interaction;
pub mod interval;
pub mod ray;
pub mod transform_fi;
pub mod vecmath;

pub use bounds3::Bounds3f;
pub use direction_cone::DirectionCone;
pub use frame::Frame;
pub use interaction::{Interaction, Shading, SurfaceInteraction, SHADOW_EPSILON};
pub use interval::{Interval, Point3fi, Vector3fi};
pub use ray::{MediumInterface, MediumRef, Ray, RayDifferential};
