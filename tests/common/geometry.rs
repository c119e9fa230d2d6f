//! Geometry fixtures shared by the mesh tests.

use glam::Vec3;

/// The regular octahedron with unit vertices on the axes, its eight faces
/// counter-clockwise seen from outside.
pub fn octahedron() -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let p = vec![Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z];
    let t = vec![[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]];
    (p, t)
}
