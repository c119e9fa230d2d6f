//! Axis-aligned 2D bounds, half-open `[min, max)`, as pbrt-v4's `Bounds2i`
//! and `Bounds2f` (book §3.7). Shared by the scene options (crop windows,
//! pixel bounds), images (metadata pixel bounds) and, later, the film.

/// Axis-aligned 2D bounds, `[min, max)`, as pbrt-v4's Bounds2f / Bounds2i.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default)]
pub struct Bounds2<T> {
    pub min: [T; 2],
    pub max: [T; 2],
}

/// Integer bounds (pixel coordinates).
pub type Bounds2i = Bounds2<i32>;

impl Bounds2<i32> {
    pub fn new(min: [i32; 2], max: [i32; 2]) -> Bounds2i {
        Bounds2 { min, max }
    }

    /// `max - min` per axis (may be negative for a degenerate box).
    pub fn diagonal(&self) -> [i32; 2] {
        [self.max[0] - self.min[0], self.max[1] - self.min[1]]
    }

    /// The number of pixels inside; 0 when the box is empty or inverted.
    pub fn area(&self) -> i64 {
        let d = self.diagonal();
        if d[0] <= 0 || d[1] <= 0 {
            0
        } else {
            d[0] as i64 * d[1] as i64
        }
    }

    pub fn is_empty(&self) -> bool {
        self.min[0] >= self.max[0] || self.min[1] >= self.max[1]
    }

    /// `p` inside the half-open box (pbrt-v4 `InsideExclusive`).
    pub fn inside_exclusive(&self, p: [i32; 2]) -> bool {
        p[0] >= self.min[0] && p[0] < self.max[0] && p[1] >= self.min[1] && p[1] < self.max[1]
    }

    /// The overlap of two boxes (possibly empty).
    pub fn intersect(&self, o: &Bounds2i) -> Bounds2i {
        Bounds2 {
            min: [self.min[0].max(o.min[0]), self.min[1].max(o.min[1])],
            max: [self.max[0].min(o.max[0]), self.max[1].min(o.max[1])],
        }
    }

    /// Every pixel of the box, row by row.
    pub fn pixels(&self) -> impl Iterator<Item = [i32; 2]> {
        let b = *self;
        (b.min[1]..b.max[1].max(b.min[1])).flat_map(move |y| (b.min[0]..b.max[0].max(b.min[0])).map(move |x| [x, y]))
    }
}
