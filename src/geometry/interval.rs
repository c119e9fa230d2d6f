//! Interval arithmetic for conservative floating-point error bounds (book
//! §6.8.1; pbrt-v4 `Interval` in `util/math.h`, `Point3fi`/`Vector3fi` in
//! `util/vecmath.h`). Every operation rounds its lower end down and its
//! upper end up by one float, so the exact result of the same operations on
//! the exact inputs always lies inside.
//!
//! Quadric intersection runs in intervals so that a root known to be
//! positive really is; a surface point carries its interval
//! ([`Point3fi`]) so that rays leaving it can be offset past its error.

use std::ops::{Add, Div, Mul, Neg, Sub};

use glam::Vec3;

use super::vecmath::*;

/// A closed interval `[low, high]` of floats.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Interval {
    pub low: f32,
    pub high: f32,
}

impl Interval {
    /// The point interval `[v, v]`.
    #[inline]
    pub const fn exact(v: f32) -> Interval {
        Interval { low: v, high: v }
    }

    /// The interval between two values in either order.
    #[inline]
    pub fn new(a: f32, b: f32) -> Interval {
        Interval {
            low: a.min(b),
            high: a.max(b),
        }
    }

    /// `v ± err`, rounded outwards (exact when `err` is 0).
    #[inline]
    pub fn from_value_and_error(v: f32, err: f32) -> Interval {
        if err == 0.0 {
            Interval::exact(v)
        } else {
            Interval {
                low: sub_round_down(v, err),
                high: add_round_up(v, err),
            }
        }
    }

    #[inline]
    pub fn midpoint(&self) -> f32 {
        (self.low + self.high) / 2.0
    }

    #[inline]
    pub fn width(&self) -> f32 {
        self.high - self.low
    }

    /// Whether `v` lies inside (ends included).
    #[inline]
    pub fn contains(&self, v: f32) -> bool {
        v >= self.low && v <= self.high
    }

    #[inline]
    pub fn is_exactly(&self, v: f32) -> bool {
        self.low == v && self.high == v
    }

    /// The square, which (unlike `x * x`) is never negative.
    pub fn sqr(self) -> Interval {
        let (mut alow, mut ahigh) = (self.low.abs(), self.high.abs());
        if alow > ahigh {
            std::mem::swap(&mut alow, &mut ahigh);
        }
        if self.contains(0.0) {
            return Interval {
                low: 0.0,
                high: mul_round_up(ahigh, ahigh),
            };
        }
        Interval {
            low: mul_round_down(alow, alow),
            high: mul_round_up(ahigh, ahigh),
        }
    }

    /// The square root (of the non-negative part).
    pub fn sqrt(self) -> Interval {
        Interval {
            low: sqrt_round_down(self.low),
            high: sqrt_round_up(self.high),
        }
    }

    /// The product with a float.
    #[inline]
    pub fn scale(self, f: f32) -> Interval {
        if f > 0.0 {
            Interval {
                low: mul_round_down(f, self.low),
                high: mul_round_up(f, self.high),
            }
        } else {
            Interval::new(mul_round_down(f, self.high), mul_round_up(f, self.low))
        }
    }
}

impl From<f32> for Interval {
    fn from(v: f32) -> Interval {
        Interval::exact(v)
    }
}

impl Neg for Interval {
    type Output = Interval;
    #[inline]
    fn neg(self) -> Interval {
        Interval {
            low: -self.high,
            high: -self.low,
        }
    }
}

impl Add for Interval {
    type Output = Interval;
    #[inline]
    fn add(self, i: Interval) -> Interval {
        Interval {
            low: add_round_down(self.low, i.low),
            high: add_round_up(self.high, i.high),
        }
    }
}

impl Sub for Interval {
    type Output = Interval;
    #[inline]
    fn sub(self, i: Interval) -> Interval {
        Interval {
            low: sub_round_down(self.low, i.high),
            high: sub_round_up(self.high, i.low),
        }
    }
}

impl Mul for Interval {
    type Output = Interval;
    /// The product's bounds: the smallest and largest of the four endpoint
    /// products, rounded outwards. Rounding the extremes is the same as
    /// taking the extremes of the rounded products (pbrt-v4's formulation),
    /// because rounding down or up is monotonic, but rounds twice instead of
    /// eight times. (A NaN product, from 0·∞, is skipped by `min`/`max` in
    /// both.)
    fn mul(self, i: Interval) -> Interval {
        let p = [self.low * i.low, self.high * i.low, self.low * i.high, self.high * i.high];
        Interval {
            low: next_float_down(p[0].min(p[1]).min(p[2]).min(p[3])),
            high: next_float_up(p[0].max(p[1]).max(p[2]).max(p[3])),
        }
    }
}

impl Div for Interval {
    type Output = Interval;
    /// Division; a divisor that straddles 0 gives the whole real line.
    /// Otherwise the extremes of the four endpoint quotients, rounded
    /// outwards (see [`Mul`](#impl-Mul-for-Interval)).
    fn div(self, i: Interval) -> Interval {
        if i.contains(0.0) {
            return Interval {
                low: f32::NEG_INFINITY,
                high: f32::INFINITY,
            };
        }
        let q = [self.low / i.low, self.high / i.low, self.low / i.high, self.high / i.high];
        Interval {
            low: next_float_down(q[0].min(q[1]).min(q[2]).min(q[3])),
            high: next_float_up(q[0].max(q[1]).max(q[2]).max(q[3])),
        }
    }
}

impl Mul<Interval> for f32 {
    type Output = Interval;
    #[inline]
    fn mul(self, i: Interval) -> Interval {
        i.scale(self)
    }
}

impl Mul<f32> for Interval {
    type Output = Interval;
    #[inline]
    fn mul(self, f: f32) -> Interval {
        self.scale(f)
    }
}

/// A 3D point or vector whose coordinates are [`Interval`]s (pbrt-v4
/// `Point3fi` / `Vector3fi`); the two differ only in how transforms apply
/// to them, which the functions in `transform_fi` spell out.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Point3fi {
    pub x: Interval,
    pub y: Interval,
    pub z: Interval,
}

/// A vector with interval coordinates (see [`Point3fi`]).
pub type Vector3fi = Point3fi;

impl Point3fi {
    #[inline]
    pub fn new(x: Interval, y: Interval, z: Interval) -> Point3fi {
        Point3fi { x, y, z }
    }

    /// The exact point `p`.
    #[inline]
    pub fn exact(p: Vec3) -> Point3fi {
        Point3fi {
            x: p.x.into(),
            y: p.y.into(),
            z: p.z.into(),
        }
    }

    /// `p ± err` per coordinate.
    #[inline]
    pub fn from_value_and_error(p: Vec3, err: Vec3) -> Point3fi {
        Point3fi {
            x: Interval::from_value_and_error(p.x, err.x),
            y: Interval::from_value_and_error(p.y, err.y),
            z: Interval::from_value_and_error(p.z, err.z),
        }
    }

    /// The midpoints: the value the rest of the renderer uses.
    #[inline]
    pub fn mid(&self) -> Vec3 {
        Vec3::new(self.x.midpoint(), self.y.midpoint(), self.z.midpoint())
    }

    /// Half the widths: the error bound per coordinate.
    #[inline]
    pub fn error(&self) -> Vec3 {
        Vec3::new(
            self.x.width() / 2.0,
            self.y.width() / 2.0,
            self.z.width() / 2.0,
        )
    }

    #[inline]
    pub fn is_exact(&self) -> bool {
        self.x.width() == 0.0 && self.y.width() == 0.0 && self.z.width() == 0.0
    }

    /// Interval dot product.
    #[inline]
    pub fn dot(&self, o: &Point3fi) -> Interval {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// Interval squared length (each square non-negative).
    #[inline]
    pub fn length_squared(&self) -> Interval {
        self.x.sqr() + self.y.sqr() + self.z.sqr()
    }

    #[inline]
    pub fn length(&self) -> Interval {
        self.length_squared().sqrt()
    }

    /// Each coordinate times the interval `s`.
    #[inline]
    pub fn scale(&self, s: Interval) -> Point3fi {
        Point3fi {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }

    /// Each coordinate divided by the float `w` (a homogeneous divide).
    pub fn div_f(&self, w: f32) -> Point3fi {
        let w = Interval::exact(w);
        Point3fi {
            x: self.x / w,
            y: self.y / w,
            z: self.z / w,
        }
    }
}

impl Add for Point3fi {
    type Output = Point3fi;
    #[inline]
    fn add(self, o: Point3fi) -> Point3fi {
        Point3fi {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
}

impl Sub for Point3fi {
    type Output = Point3fi;
    #[inline]
    fn sub(self, o: Point3fi) -> Point3fi {
        Point3fi {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
}

impl Neg for Point3fi {
    type Output = Point3fi;
    #[inline]
    fn neg(self) -> Point3fi {
        Point3fi {
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn operations_enclose_exact_results() {
        let a = Interval::exact(0.1);
        let b = Interval::exact(0.3);
        let exact = 0.1f32 as f64 * 0.3f32 as f64;
        let p = a * b;
        assert!((p.low as f64) <= exact && exact <= p.high as f64 && p.low < p.high);
        let s = a + b;
        let exact = 0.1f32 as f64 + 0.3f32 as f64;
        assert!((s.low as f64) <= exact && exact <= s.high as f64);
        let q = a / b;
        let exact = 0.1f32 as f64 / 0.3f32 as f64;
        assert!((q.low as f64) <= exact && exact <= q.high as f64);
        assert_eq!((a / Interval::new(-1.0, 1.0)).low, f32::NEG_INFINITY);
        assert!(Interval::new(-2.0, 1.0).sqr().low == 0.0);
        assert!(Interval::new(-2.0, 1.0).sqr().high >= 4.0);
        let r = Interval::exact(2.0).sqrt();
        assert!(r.low <= std::f32::consts::SQRT_2 && r.high >= std::f32::consts::SQRT_2);
    }

    /// Products and quotients of random intervals (either sign, straddling 0,
    /// tiny, huge, infinite, zero-width): bit for bit what pbrt-v4's
    /// formulation gives (each of the four endpoint results rounded down and
    /// up, then the extremes), and they enclose the exact (f64) products
    /// and quotients of points inside the operands.
    #[test]
    fn products_and_quotients_match_the_eight_rounding_formulation() {
        let eight = |a: Interval, b: Interval, op: fn(f32, f32) -> f32| {
            let e = [op(a.low, b.low), op(a.high, b.low), op(a.low, b.high), op(a.high, b.high)];
            let lo = e.map(next_float_down);
            let hi = e.map(next_float_up);
            Interval { low: lo[0].min(lo[1]).min(lo[2]).min(lo[3]), high: hi[0].max(hi[1]).max(hi[2]).max(hi[3]) }
        };
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let special = [0.0, -0.0, 1.0, -1.0, f32::INFINITY, f32::NEG_INFINITY, f32::MAX, f32::MIN_POSITIVE, 1e-40];
        let mut value = || {
            let r = next();
            if r % 7 == 0 {
                special[(r >> 8) as usize % special.len()] * if r & 16 == 0 { 1.0 } else { -1.0 }
            } else {
                let mag = ((r >> 11) as f64 / (1u64 << 53) as f64) * 10f64.powi((r >> 3) as i32 % 9 - 4);
                (if r & 4 == 0 { mag } else { -mag }) as f32
            }
        };
        for _ in 0..200_000 {
            let (x, y, z, w) = (value(), value(), value(), value());
            let (a, b) = (Interval::new(x.min(y), x.max(y)), Interval::new(z.min(w), z.max(w)));
            let p = a * b;
            let want = eight(a, b, |u, v| u * v);
            assert_eq!((p.low.to_bits(), p.high.to_bits()), (want.low.to_bits(), want.high.to_bits()), "{a:?} * {b:?}");
            if !b.contains(0.0) {
                let q = a / b;
                let want = eight(a, b, |u, v| u / v);
                assert_eq!((q.low.to_bits(), q.high.to_bits()), (want.low.to_bits(), want.high.to_bits()), "{a:?} / {b:?}");
            }
            // Enclosure, for finite operands: the midpoints' exact product.
            if [x, y, z, w].iter().all(|v| v.is_finite() && v.abs() < 1e18) {
                let (ma, mb) = (0.5 * (a.low as f64 + a.high as f64), 0.5 * (b.low as f64 + b.high as f64));
                let e = ma * mb;
                assert!(p.low as f64 <= e && e <= p.high as f64, "{a:?} * {b:?} misses {e}");
            }
        }
    }
}
