//! Axis-aligned 3D bounds, closed `[min, max]`, as pbrt-v4's `Bounds3f`
//! (book §3.7). The empty box has `min = +inf`, `max = -inf`, so that the
//! union with any point gives that point.

use glam::Vec3;

use super::ray::Ray;

/// Axis-aligned box `[min, max]` in 3D.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds3f {
    pub min: Vec3,
    pub max: Vec3,
}

impl Default for Bounds3f {
    fn default() -> Bounds3f {
        Bounds3f::EMPTY
    }
}

impl Bounds3f {
    /// The empty box (union identity).
    pub const EMPTY: Bounds3f = Bounds3f {
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
    };

    /// The box spanned by two corners in any order.
    pub fn new(a: Vec3, b: Vec3) -> Bounds3f {
        Bounds3f { min: a.min(b), max: a.max(b) }
    }

    pub fn from_point(p: Vec3) -> Bounds3f {
        Bounds3f { min: p, max: p }
    }

    /// The smallest box holding all the points (empty for none).
    pub fn from_points<I: IntoIterator<Item = Vec3>>(pts: I) -> Bounds3f {
        pts.into_iter().fold(Bounds3f::EMPTY, |b, p| b.union_point(p))
    }

    pub fn is_empty(&self) -> bool {
        self.min.x > self.max.x || self.min.y > self.max.y || self.min.z > self.max.z
    }

    /// True when some axis has zero extent (or the box is empty).
    pub fn is_degenerate(&self) -> bool {
        self.min.x >= self.max.x || self.min.y >= self.max.y || self.min.z >= self.max.z
    }

    pub fn union_point(&self, p: Vec3) -> Bounds3f {
        Bounds3f { min: self.min.min(p), max: self.max.max(p) }
    }

    pub fn union(&self, b: &Bounds3f) -> Bounds3f {
        Bounds3f { min: self.min.min(b.min), max: self.max.max(b.max) }
    }

    /// The overlap; empty when the boxes do not overlap.
    pub fn intersect(&self, b: &Bounds3f) -> Bounds3f {
        Bounds3f { min: self.min.max(b.min), max: self.max.min(b.max) }
    }

    pub fn overlaps(&self, b: &Bounds3f) -> bool {
        self.max.cmpge(b.min).all() && self.min.cmple(b.max).all()
    }

    /// `p` inside, boundary included.
    pub fn inside(&self, p: Vec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }

    /// `p` inside, upper boundary excluded (pbrt-v4 `InsideExclusive`).
    pub fn inside_exclusive(&self, p: Vec3) -> bool {
        p.cmpge(self.min).all() && p.cmplt(self.max).all()
    }

    pub fn diagonal(&self) -> Vec3 {
        self.max - self.min
    }

    pub fn centroid(&self) -> Vec3 {
        0.5 * (self.min + self.max)
    }

    /// Surface area; 0 for an empty box.
    pub fn surface_area(&self) -> f32 {
        if self.is_empty() {
            return 0.0;
        }
        let d = self.diagonal();
        2.0 * (d.x * d.y + d.x * d.z + d.y * d.z)
    }

    pub fn volume(&self) -> f32 {
        if self.is_empty() {
            return 0.0;
        }
        let d = self.diagonal();
        d.x * d.y * d.z
    }

    /// The axis of greatest extent (0, 1 or 2; x wins ties, then y).
    pub fn max_dimension(&self) -> usize {
        let d = self.diagonal();
        if d.x > d.y && d.x > d.z {
            0
        } else if d.y > d.z {
            1
        } else {
            2
        }
    }

    /// Corner `i` (bit 0 picks x, bit 1 y, bit 2 z), as pbrt-v4's `Corner`.
    pub fn corner(&self, i: usize) -> Vec3 {
        Vec3::new(
            if i & 1 != 0 { self.max.x } else { self.min.x },
            if i & 2 != 0 { self.max.y } else { self.min.y },
            if i & 4 != 0 { self.max.z } else { self.min.z },
        )
    }

    /// Position of `p` relative to the box: 0 at `min`, 1 at `max`, per axis
    /// (pbrt-v4 `Offset`; an axis of zero extent gives the raw difference).
    pub fn offset(&self, p: Vec3) -> Vec3 {
        let mut o = p - self.min;
        for a in 0..3 {
            if self.max[a] > self.min[a] {
                o[a] /= self.max[a] - self.min[a];
            }
        }
        o
    }

    /// Linear interpolation between the corners per axis.
    pub fn lerp(&self, t: Vec3) -> Vec3 {
        self.min + t * (self.max - self.min)
    }

    /// The sphere that bounds the box: centre and radius (0 when empty).
    pub fn bounding_sphere(&self) -> (Vec3, f32) {
        let c = self.centroid();
        let r = if self.inside(c) { c.distance(self.max) } else { 0.0 };
        (c, r)
    }

    /// Ray–box slab test with pbrt-v4's conservative rounding (the far
    /// distance is scaled by `1 + 2 gamma(3)`, book §6.8.2), so that a ray
    /// grazing the box is never reported as a miss. Returns the parametric
    /// interval `[t0, t1]` inside the box clipped to `[0, t_max]`.
    pub fn intersect_p(&self, o: Vec3, d: Vec3, t_max: f32) -> Option<(f32, f32)> {
        let mut t0 = 0.0f32;
        let mut t1 = t_max;
        for a in 0..3 {
            let inv = 1.0 / d[a];
            let mut tn = (self.min[a] - o[a]) * inv;
            let mut tf = (self.max[a] - o[a]) * inv;
            if tn > tf {
                std::mem::swap(&mut tn, &mut tf);
            }
            tf *= 1.0 + 2.0 * gamma(3);
            // Written so that NaN (0 * inf) leaves the interval unchanged.
            t0 = if tn > t0 { tn } else { t0 };
            t1 = if tf < t1 { tf } else { t1 };
            if t0 > t1 {
                return None;
            }
        }
        Some((t0, t1))
    }

    /// Slab test with precomputed reciprocal direction and sign flags, the
    /// form BVH traversal uses (`dir_is_neg[a]` is `inv_dir[a] < 0`).
    #[inline]
    pub fn intersect_p_inv(&self, o: Vec3, ray_t_max: f32, inv_dir: Vec3, dir_is_neg: [usize; 3]) -> bool {
        let b = [self.min, self.max];
        let mut t_min = (b[dir_is_neg[0]].x - o.x) * inv_dir.x;
        let mut t_max = (b[1 - dir_is_neg[0]].x - o.x) * inv_dir.x;
        let ty_min = (b[dir_is_neg[1]].y - o.y) * inv_dir.y;
        let mut ty_max = (b[1 - dir_is_neg[1]].y - o.y) * inv_dir.y;
        let g = 1.0 + 2.0 * gamma(3);
        t_max *= g;
        ty_max *= g;
        if t_min > ty_max || ty_min > t_max {
            return false;
        }
        if ty_min > t_min {
            t_min = ty_min;
        }
        if ty_max < t_max {
            t_max = ty_max;
        }
        let tz_min = (b[dir_is_neg[2]].z - o.z) * inv_dir.z;
        let mut tz_max = (b[1 - dir_is_neg[2]].z - o.z) * inv_dir.z;
        tz_max *= g;
        if t_min > tz_max || tz_min > t_max {
            return false;
        }
        if tz_min > t_min {
            t_min = tz_min;
        }
        if tz_max < t_max {
            t_max = tz_max;
        }
        t_min < ray_t_max && t_max > 0.0
    }

    /// [`Bounds3f::intersect_p`] for a [`Ray`] (its `o`, `d`).
    pub fn intersect_ray(&self, r: &Ray, t_max: f32) -> Option<(f32, f32)> {
        self.intersect_p(r.o, r.d, t_max)
    }
}

/// Half of the float32 unit roundoff, `2^-24` (pbrt-v4 `MachineEpsilon`).
pub const MACHINE_EPSILON: f32 = f32::EPSILON * 0.5;

/// The error bound `n ε / (1 - n ε)` of `n` rounded operations (book §6.8.1).
#[inline]
pub const fn gamma(n: i32) -> f32 {
    let ne = n as f32 * MACHINE_EPSILON;
    ne / (1.0 - ne)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn union_and_area() {
        let b = Bounds3f::from_points([Vec3::ZERO, Vec3::new(1.0, 2.0, 3.0)]);
        assert_eq!(b.surface_area(), 2.0 * (2.0 + 3.0 + 6.0));
        assert_eq!(b.volume(), 6.0);
        assert_eq!(b.max_dimension(), 2);
        assert!(Bounds3f::EMPTY.is_empty());
        assert_eq!(Bounds3f::EMPTY.union(&b), b);
    }

    #[test]
    fn slab_test() {
        let b = Bounds3f::new(Vec3::splat(-1.0), Vec3::splat(1.0));
        let (t0, t1) = b.intersect_p(Vec3::new(-3.0, 0.0, 0.0), Vec3::X, f32::INFINITY).unwrap();
        assert!((t0 - 2.0).abs() < 1e-6 && (t1 - 4.0).abs() < 1e-5);
        assert!(b.intersect_p(Vec3::new(-3.0, 2.0, 0.0), Vec3::X, f32::INFINITY).is_none());
        // Axis-parallel ray on the boundary plane: still a hit.
        assert!(b.intersect_p(Vec3::new(-3.0, 1.0, 0.0), Vec3::X, f32::INFINITY).is_some());
        let d = Vec3::new(1.0, 0.1, 0.0);
        let inv = d.recip();
        let neg = [(inv.x < 0.0) as usize, (inv.y < 0.0) as usize, (inv.z < 0.0) as usize];
        assert!(b.intersect_p_inv(Vec3::new(-3.0, 0.0, 0.0), f32::INFINITY, inv, neg));
        assert!(!b.intersect_p_inv(Vec3::new(-3.0, 0.0, 0.0), 1.0, inv, neg));
    }
}
