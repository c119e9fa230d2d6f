//! Rays and ray differentials (book §3.6), and the medium interface that
//! every ray and intersection carries so that participating media (a later
//! issue) slot in without changing these types.

use glam::Vec3;

/// A reference to a medium of the scene: an index into the scene's media
/// array, or none (vacuum). A plain index keeps rays `Copy` and small.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct MediumRef(pub Option<u32>);

impl MediumRef {
    pub const NONE: MediumRef = MediumRef(None);

    pub fn is_none(&self) -> bool {
        self.0.is_none()
    }
}

/// The media on the two sides of a surface: `inside` is on the side the
/// geometric normal points away from, `outside` on the side it points to
/// (pbrt-v4 `MediumInterface`). A surface that is not a boundary between
/// media has the same medium on both sides.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct MediumInterface {
    pub inside: MediumRef,
    pub outside: MediumRef,
}

impl MediumInterface {
    /// The same medium on both sides.
    pub fn uniform(m: MediumRef) -> MediumInterface {
        MediumInterface { inside: m, outside: m }
    }

    /// True when the two sides differ (pbrt-v4 `IsMediumTransition`).
    pub fn is_transition(&self) -> bool {
        self.inside != self.outside
    }
}

/// A ray `o + t d` at a time, in a medium. `d` need not be normalised.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Ray {
    pub o: Vec3,
    pub d: Vec3,
    pub time: f32,
    pub medium: MediumRef,
}

impl Ray {
    pub fn new(o: Vec3, d: Vec3) -> Ray {
        Ray { o, d, time: 0.0, medium: MediumRef::NONE }
    }

    pub fn with_time(o: Vec3, d: Vec3, time: f32, medium: MediumRef) -> Ray {
        Ray { o, d, time, medium }
    }

    #[inline]
    pub fn at(&self, t: f32) -> Vec3 {
        self.o + t * self.d
    }
}

/// A ray with the offset rays of the neighbouring pixels in x and y, used
/// to filter textures (book §10.1).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct RayDifferential {
    pub ray: Ray,
    pub has_differentials: bool,
    pub rx_origin: Vec3,
    pub ry_origin: Vec3,
    pub rx_direction: Vec3,
    pub ry_direction: Vec3,
}

impl RayDifferential {
    pub fn new(ray: Ray) -> RayDifferential {
        RayDifferential { ray, ..Default::default() }
    }

    /// Scale the differential offsets, as for `s` samples per pixel
    /// (pbrt-v4 `ScaleDifferentials`).
    pub fn scale_differentials(&mut self, s: f32) {
        let o = self.ray.o;
        let d = self.ray.d;
        self.rx_origin = o + (self.rx_origin - o) * s;
        self.ry_origin = o + (self.ry_origin - o) * s;
        self.rx_direction = d + (self.rx_direction - d) * s;
        self.ry_direction = d + (self.ry_direction - d) * s;
    }
}
