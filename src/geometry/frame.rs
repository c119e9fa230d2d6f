//! An orthonormal frame (pbrt-v4 `Frame`, book §3.3.3): three unit vectors
//! that take directions to and from a local coordinate system, as the
//! shading frame and the cone and spherical-rectangle samplers use.

use glam::Vec3;

use super::vecmath::coordinate_system;

/// Three orthonormal axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frame {
    pub x: Vec3,
    pub y: Vec3,
    pub z: Vec3,
}

impl Default for Frame {
    fn default() -> Frame {
        Frame {
            x: Vec3::X,
            y: Vec3::Y,
            z: Vec3::Z,
        }
    }
}

impl Frame {
    /// From three orthonormal vectors (not checked).
    pub fn new(x: Vec3, y: Vec3, z: Vec3) -> Frame {
        Frame { x, y, z }
    }

    /// From orthonormal `x` and `z`; `y = z × x`.
    pub fn from_xz(x: Vec3, z: Vec3) -> Frame {
        Frame {
            x,
            y: z.cross(x),
            z,
        }
    }

    /// From orthonormal `x` and `y`; `z = x × y`.
    pub fn from_xy(x: Vec3, y: Vec3) -> Frame {
        Frame {
            x,
            y,
            z: x.cross(y),
        }
    }

    /// A frame whose `z` is the unit vector `z`.
    pub fn from_z(z: Vec3) -> Frame {
        let (x, y) = coordinate_system(z);
        Frame { x, y, z }
    }

    /// A frame whose `x` is the unit vector `x`.
    pub fn from_x(x: Vec3) -> Frame {
        let (y, z) = coordinate_system(x);
        Frame { x, y, z }
    }

    /// A frame whose `y` is the unit vector `y`.
    pub fn from_y(y: Vec3) -> Frame {
        let (z, x) = coordinate_system(y);
        Frame { x, y, z }
    }

    /// Coordinates of `v` in this frame.
    #[inline]
    pub fn to_local(&self, v: Vec3) -> Vec3 {
        Vec3::new(v.dot(self.x), v.dot(self.y), v.dot(self.z))
    }

    /// The vector with local coordinates `v`.
    #[inline]
    pub fn from_local(&self, v: Vec3) -> Vec3 {
        v.x * self.x + v.y * self.y + v.z * self.z
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_orthonormal() {
        for z in [
            Vec3::Z,
            -Vec3::Z,
            Vec3::new(0.3, -0.4, 0.866).normalize(),
            Vec3::new(1.0, 1e-7, -1e-7).normalize(),
        ] {
            let f = Frame::from_z(z);
            for (a, b) in [(f.x, f.y), (f.y, f.z), (f.z, f.x)] {
                assert!(a.dot(b).abs() < 1e-6);
            }
            for a in [f.x, f.y, f.z] {
                assert!((a.length() - 1.0).abs() < 1e-6);
            }
            // Right-handed, as pbrt-v4's CoordinateSystem gives.
            assert!((f.x.cross(f.y) - f.z).length() < 1e-5);
            let v = Vec3::new(0.2, -3.0, 7.0);
            assert!((f.from_local(f.to_local(v)) - v).length() < 1e-5);
        }
    }
}
