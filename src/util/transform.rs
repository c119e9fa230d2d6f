//! Transformations (book ch. 3; pbrt-v4 `util/transform.*`, `util/math.h`,
//! and `CameraTransform` from `cameras.cpp`).
//!
//! Conventions, as in pbrt-v4: matrices are `f32`, stored **row-major**
//! (`m[i][j]` is row `i`, column `j`), and act on column vectors, so a point
//! maps as `p' = M p` and the translation lives in `m[0][3]`, `m[1][3]`,
//! `m[2][3]`. `a * b` applies `b` first. A [`Transform`] carries its matrix
//! and the inverse; a singular matrix gets an all-NaN inverse (pbrt-v4's
//! behaviour) rather than an error, so nothing here panics on user input.
//!
//! Products, inverses and cross products are the sums of products that
//! pbrt-v4 evaluates with error-compensated `InnerProduct` /
//! `DifferenceOfProducts`; here each is evaluated in `f64`, where the
//! product of two `f32`s is exact, and rounded once to `f32`. That is at
//! least as accurate and much cheaper than compensated `f32` arithmetic
//! without a hardware FMA. (`Rotate 90` still leaves cos(90°) = -4.37e-8,
//! as in pbrt-v4: the angle's sine and cosine are `f32`.)

use std::ops::Mul;
use std::sync::Arc;

use glam::Vec3;

use crate::geometry::Bounds3f;
use crate::scene::options::RenderingCoordinateSystem;

// ---------------------------------------------------------------------------
// Sums of products (pbrt-v4 util/math.h `InnerProduct`, `DifferenceOfProducts`).

/// Σ aᵢbᵢ: exact products, summed in `f64` from the last term as pbrt-v4's
/// recursive template does, rounded once.
#[inline]
fn inner_product(terms: &[(f32, f32)]) -> f32 {
    let mut sum = 0.0f64;
    for &(a, b) in terms.iter().rev() {
        sum += f64::from(a) * f64::from(b);
    }
    sum as f32
}

/// `a*b - c*d` with exact products and one rounding in `f64`.
#[inline]
fn difference_of_products(a: f32, b: f32, c: f32, d: f32) -> f32 {
    (f64::from(a) * f64::from(b) - f64::from(c) * f64::from(d)) as f32
}

#[inline]
fn cross(a: Vec3, b: Vec3) -> Vec3 {
    Vec3::new(
        difference_of_products(a.y, b.z, a.z, b.y),
        difference_of_products(a.z, b.x, a.x, b.z),
        difference_of_products(a.x, b.y, a.y, b.x),
    )
}

/// pbrt's `Normalize`: `v / Length(v)`, NaN for a zero vector (glam's
/// `normalize` would do the same, but this keeps the arithmetic explicit).
#[inline]
fn normalize(v: Vec3) -> Vec3 {
    v / v.length()
}

#[inline]
fn feq(a: f32, b: f32) -> bool {
    a == b || a.to_bits() == b.to_bits()
}

// ---------------------------------------------------------------------------
// Matrix4

/// A row-major 4×4 matrix (pbrt-v4's `SquareMatrix<4>`): `m[i][j]` is row
/// `i`, column `j`.
#[derive(Clone, Copy, Debug)]
pub struct Matrix4 {
    pub m: [[f32; 4]; 4],
}

impl Default for Matrix4 {
    fn default() -> Self {
        Matrix4::IDENTITY
    }
}

/// Element-wise equality, with NaNs in the same place counting as equal (so
/// a description compares equal to itself).
impl PartialEq for Matrix4 {
    fn eq(&self, other: &Self) -> bool {
        (0..4).all(|i| (0..4).all(|j| feq(self.m[i][j], other.m[i][j])))
    }
}

impl Matrix4 {
    pub const IDENTITY: Matrix4 = Matrix4 {
        m: [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ],
    };

    pub const fn new(m: [[f32; 4]; 4]) -> Matrix4 {
        Matrix4 { m }
    }

    /// Sixteen numbers read row by row.
    pub fn from_row_major(v: &[f32; 16]) -> Matrix4 {
        let mut m = [[0.0f32; 4]; 4];
        for (i, row) in m.iter_mut().enumerate() {
            row.copy_from_slice(&v[4 * i..4 * i + 4]);
        }
        Matrix4 { m }
    }

    fn nan() -> Matrix4 {
        Matrix4 {
            m: [[f32::NAN; 4]; 4],
        }
    }

    pub fn is_identity(&self) -> bool {
        (0..4).all(|i| (0..4).all(|j| self.m[i][j] == if i == j { 1.0 } else { 0.0 }))
    }

    pub fn transpose(&self) -> Matrix4 {
        let mut r = [[0.0f32; 4]; 4];
        for (i, row) in r.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = self.m[j][i];
            }
        }
        Matrix4 { m: r }
    }

    /// The inverse by Laplace expansion in 2×2 sub-determinants (Eberly,
    /// "The Laplace Expansion Theorem"; the method pbrt-v4 uses), or `None`
    /// when the determinant is exactly zero.
    pub fn inverse(&self) -> Option<Matrix4> {
        let m = &self.m;
        let dp = difference_of_products;
        // 2×2 determinants of the top two rows (s) and bottom two rows (c),
        // for column pairs (0,1) (0,2) (0,3) (1,2) (1,3) (2,3).
        let s0 = dp(m[0][0], m[1][1], m[1][0], m[0][1]);
        let s1 = dp(m[0][0], m[1][2], m[1][0], m[0][2]);
        let s2 = dp(m[0][0], m[1][3], m[1][0], m[0][3]);
        let s3 = dp(m[0][1], m[1][2], m[1][1], m[0][2]);
        let s4 = dp(m[0][1], m[1][3], m[1][1], m[0][3]);
        let s5 = dp(m[0][2], m[1][3], m[1][2], m[0][3]);
        let c0 = dp(m[2][0], m[3][1], m[3][0], m[2][1]);
        let c1 = dp(m[2][0], m[3][2], m[3][0], m[2][2]);
        let c2 = dp(m[2][0], m[3][3], m[3][0], m[2][3]);
        let c3 = dp(m[2][1], m[3][2], m[3][1], m[2][2]);
        let c4 = dp(m[2][1], m[3][3], m[3][1], m[2][3]);
        let c5 = dp(m[2][2], m[3][3], m[3][2], m[2][3]);

        let det = inner_product(&[(s0, c5), (-s1, c4), (s2, c3), (s3, c2), (s5, c0), (-s4, c1)]);
        if det == 0.0 {
            return None;
        }
        let s = 1.0 / det;
        let ip = |t: &[(f32, f32)]| s * inner_product(t);
        let r = [
            [
                ip(&[(m[1][1], c5), (m[1][3], c3), (-m[1][2], c4)]),
                ip(&[(-m[0][1], c5), (m[0][2], c4), (-m[0][3], c3)]),
                ip(&[(m[3][1], s5), (m[3][3], s3), (-m[3][2], s4)]),
                ip(&[(-m[2][1], s5), (m[2][2], s4), (-m[2][3], s3)]),
            ],
            [
                ip(&[(-m[1][0], c5), (m[1][2], c2), (-m[1][3], c1)]),
                ip(&[(m[0][0], c5), (m[0][3], c1), (-m[0][2], c2)]),
                ip(&[(-m[3][0], s5), (m[3][2], s2), (-m[3][3], s1)]),
                ip(&[(m[2][0], s5), (m[2][3], s1), (-m[2][2], s2)]),
            ],
            [
                ip(&[(m[1][0], c4), (m[1][3], c0), (-m[1][1], c2)]),
                ip(&[(-m[0][0], c4), (m[0][1], c2), (-m[0][3], c0)]),
                ip(&[(m[3][0], s4), (m[3][3], s0), (-m[3][1], s2)]),
                ip(&[(-m[2][0], s4), (m[2][1], s2), (-m[2][3], s0)]),
            ],
            [
                ip(&[(-m[1][0], c3), (m[1][1], c1), (-m[1][2], c0)]),
                ip(&[(m[0][0], c3), (m[0][2], c0), (-m[0][1], c1)]),
                ip(&[(-m[3][0], s3), (m[3][1], s1), (-m[3][2], s0)]),
                ip(&[(m[2][0], s3), (m[2][2], s0), (-m[2][1], s1)]),
            ],
        ];
        Some(Matrix4 { m: r })
    }

    /// The inverse, or all NaN when singular (pbrt-v4's `Transform(m)`).
    fn inverse_or_nan(&self) -> Matrix4 {
        self.inverse().unwrap_or_else(Matrix4::nan)
    }

    /// Determinant of the upper-left 3×3 block.
    pub fn determinant3(&self) -> f32 {
        let m = &self.m;
        let minor12 = difference_of_products(m[1][1], m[2][2], m[1][2], m[2][1]);
        let minor02 = difference_of_products(m[1][0], m[2][2], m[1][2], m[2][0]);
        let minor01 = difference_of_products(m[1][0], m[2][1], m[1][1], m[2][0]);
        inner_product(&[(m[0][0], minor12), (-m[0][1], minor02), (m[0][2], minor01)])
    }

    fn add(&self, o: &Matrix4) -> Matrix4 {
        let mut r = self.m;
        for (i, row) in r.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v += o.m[i][j];
            }
        }
        Matrix4 { m: r }
    }

    fn scaled(&self, s: f32) -> Matrix4 {
        let mut r = self.m;
        for row in r.iter_mut() {
            for v in row.iter_mut() {
                *v *= s;
            }
        }
        Matrix4 { m: r }
    }
}

impl Mul for Matrix4 {
    type Output = Matrix4;
    fn mul(self, b: Matrix4) -> Matrix4 {
        let a = &self.m;
        let mut r = [[0.0f32; 4]; 4];
        for (i, row) in r.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = inner_product(&[
                    (a[i][0], b.m[0][j]),
                    (a[i][1], b.m[1][j]),
                    (a[i][2], b.m[2][j]),
                    (a[i][3], b.m[3][j]),
                ]);
            }
        }
        Matrix4 { m: r }
    }
}

// ---------------------------------------------------------------------------
// Transform

/// A transformation with its inverse (book §3.9). Equality compares the
/// matrix only, as pbrt-v4's `operator==` does.
#[derive(Clone, Copy, Debug, Default)]
pub struct Transform {
    m: Matrix4,
    m_inv: Matrix4,
}

impl PartialEq for Transform {
    fn eq(&self, other: &Self) -> bool {
        self.m == other.m
    }
}

impl Transform {
    pub const IDENTITY: Transform = Transform {
        m: Matrix4::IDENTITY,
        m_inv: Matrix4::IDENTITY,
    };

    /// From a matrix, computing the inverse (all NaN if `m` is singular).
    pub fn from_matrix(m: Matrix4) -> Transform {
        Transform {
            m,
            m_inv: m.inverse_or_nan(),
        }
    }

    /// From a matrix and its known inverse.
    pub fn from_matrices(m: Matrix4, m_inv: Matrix4) -> Transform {
        Transform { m, m_inv }
    }

    /// The 16 numbers of a `Transform`/`ConcatTransform` directive, which are
    /// written column by column (translation in elements 12–14): the matrix
    /// is the transpose of their row-major reading (scene.cpp
    /// `BasicSceneBuilder::Transform`).
    pub fn from_directive_numbers(v: &[f32; 16]) -> Transform {
        Transform::from_matrix(Matrix4::from_row_major(v)).transpose()
    }

    /// Whether both the matrix and the stored inverse are the same
    /// (`==` compares the matrix only, as pbrt-v4 does).
    pub fn identical(&self, o: &Transform) -> bool {
        self.m == o.m && self.m_inv == o.m_inv
    }

    pub fn matrix(&self) -> &Matrix4 {
        &self.m
    }

    pub fn inverse_matrix(&self) -> &Matrix4 {
        &self.m_inv
    }

    /// The inverse: swaps the two matrices (never fails; a singular
    /// transform's inverse is all NaN).
    pub fn inverse(&self) -> Transform {
        Transform {
            m: self.m_inv,
            m_inv: self.m,
        }
    }

    pub fn transpose(&self) -> Transform {
        Transform {
            m: self.m.transpose(),
            m_inv: self.m_inv.transpose(),
        }
    }

    pub fn is_identity(&self) -> bool {
        self.m.is_identity()
    }

    /// Whether the transform scales any of the coordinate axes by more than
    /// `tolerance` in squared length (pbrt-v4 default 1e-3).
    pub fn has_scale_tol(&self, tolerance: f32) -> bool {
        let la2 = self.apply_vector(Vec3::X).length_squared();
        let lb2 = self.apply_vector(Vec3::Y).length_squared();
        let lc2 = self.apply_vector(Vec3::Z).length_squared();
        (la2 - 1.0).abs() > tolerance
            || (lb2 - 1.0).abs() > tolerance
            || (lc2 - 1.0).abs() > tolerance
    }

    pub fn has_scale(&self) -> bool {
        self.has_scale_tol(1e-3)
    }

    pub fn swaps_handedness(&self) -> bool {
        self.m.determinant3() < 0.0
    }

    pub fn translate(d: Vec3) -> Transform {
        let m = Matrix4::new([
            [1.0, 0.0, 0.0, d.x],
            [0.0, 1.0, 0.0, d.y],
            [0.0, 0.0, 1.0, d.z],
            [0.0, 0.0, 0.0, 1.0],
        ]);
        let m_inv = Matrix4::new([
            [1.0, 0.0, 0.0, -d.x],
            [0.0, 1.0, 0.0, -d.y],
            [0.0, 0.0, 1.0, -d.z],
            [0.0, 0.0, 0.0, 1.0],
        ]);
        Transform { m, m_inv }
    }

    /// Non-uniform scale; a zero factor gives an infinite inverse entry, as
    /// in pbrt-v4.
    pub fn scale(x: f32, y: f32, z: f32) -> Transform {
        let m = Matrix4::new([
            [x, 0.0, 0.0, 0.0],
            [0.0, y, 0.0, 0.0],
            [0.0, 0.0, z, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ]);
        let m_inv = Matrix4::new([
            [1.0 / x, 0.0, 0.0, 0.0],
            [0.0, 1.0 / y, 0.0, 0.0],
            [0.0, 0.0, 1.0 / z, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ]);
        Transform { m, m_inv }
    }

    /// Rotation by `theta` degrees about `axis` (book §3.9.6, Rodrigues'
    /// formula on the normalised axis). A zero axis gives NaNs.
    pub fn rotate(theta_degrees: f32, axis: Vec3) -> Transform {
        let theta = theta_degrees.to_radians();
        Transform::rotate_sin_cos(theta.sin(), theta.cos(), axis)
    }

    pub fn rotate_sin_cos(sin_theta: f32, cos_theta: f32, axis: Vec3) -> Transform {
        let a = normalize(axis);
        let (s, c) = (sin_theta, cos_theta);
        let m = Matrix4::new([
            [
                a.x * a.x + (1.0 - a.x * a.x) * c,
                a.x * a.y * (1.0 - c) - a.z * s,
                a.x * a.z * (1.0 - c) + a.y * s,
                0.0,
            ],
            [
                a.x * a.y * (1.0 - c) + a.z * s,
                a.y * a.y + (1.0 - a.y * a.y) * c,
                a.y * a.z * (1.0 - c) - a.x * s,
                0.0,
            ],
            [
                a.x * a.z * (1.0 - c) - a.y * s,
                a.y * a.z * (1.0 - c) + a.x * s,
                a.z * a.z + (1.0 - a.z * a.z) * c,
                0.0,
            ],
            [0.0, 0.0, 0.0, 1.0],
        ]);
        Transform {
            m,
            m_inv: m.transpose(),
        }
    }

    /// The camera-from-world transform of a camera at `pos` looking at
    /// `look` with `up` (book §3.9.7). An `up` parallel to the viewing
    /// direction is an error with pbrt-v4's text (it is a fatal error there).
    /// Numbers in the message print as pbrt-v4's `%f` prints a float
    /// (shortest round trip).
    pub fn look_at(pos: Vec3, look: Vec3, up: Vec3) -> Result<Transform, String> {
        use crate::util::float_fmt::format_float as ff;
        let dir = normalize(look - pos);
        let up_n = normalize(up);
        if cross(up_n, dir).length() == 0.0 {
            return Err(format!(
                "LookAt: \"up\" vector ({}, {}, {}) and viewing direction ({}, {}, {}) passed to \
                 LookAt are pointing in the same direction.",
                ff(up.x),
                ff(up.y),
                ff(up.z),
                ff(dir.x),
                ff(dir.y),
                ff(dir.z)
            ));
        }
        let right = normalize(cross(up_n, dir));
        let new_up = cross(dir, right);
        // Columns: right, newUp, dir, position.
        let world_from_camera = Matrix4::new([
            [right.x, new_up.x, dir.x, pos.x],
            [right.y, new_up.y, dir.y, pos.y],
            [right.z, new_up.z, dir.z, pos.z],
            [0.0, 0.0, 0.0, 1.0],
        ]);
        let camera_from_world = world_from_camera.inverse_or_nan();
        Ok(Transform {
            m: camera_from_world,
            m_inv: world_from_camera,
        })
    }

    /// The rotation a unit quaternion represents (book §3.10).
    pub fn from_quaternion(q: Quaternion) -> Transform {
        let [x, y, z] = q.v;
        let (xx, yy, zz) = (x * x, y * y, z * z);
        let (xy, xz, yz) = (x * y, x * z, y * z);
        let (wx, wy, wz) = (x * q.w, y * q.w, z * q.w);
        let m = Matrix4::new([
            [1.0 - 2.0 * (yy + zz), 2.0 * (xy - wz), 2.0 * (xz + wy), 0.0],
            [2.0 * (xy + wz), 1.0 - 2.0 * (xx + zz), 2.0 * (yz - wx), 0.0],
            [2.0 * (xz - wy), 2.0 * (yz + wx), 1.0 - 2.0 * (xx + yy), 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ]);
        Transform {
            m,
            m_inv: m.transpose(),
        }
    }

    /// The quaternion of the rotation in the upper 3×3 block (Shoemake's
    /// method, book §3.10; the matrix is assumed to be a rotation).
    pub fn to_quaternion(&self) -> Quaternion {
        let m = &self.m.m;
        let trace = m[0][0] + m[1][1] + m[2][2];
        if trace > 0.0 {
            let s = (trace + 1.0).sqrt();
            let w = s / 2.0;
            let s = 0.5 / s;
            Quaternion {
                v: [
                    (m[2][1] - m[1][2]) * s,
                    (m[0][2] - m[2][0]) * s,
                    (m[1][0] - m[0][1]) * s,
                ],
                w,
            }
        } else {
            // Start from the largest diagonal element.
            let mut i = 0;
            if m[1][1] > m[0][0] {
                i = 1;
            }
            if m[2][2] > m[i][i] {
                i = 2;
            }
            let j = (i + 1) % 3;
            let k = (j + 1) % 3;
            let mut s = ((m[i][i] - (m[j][j] + m[k][k])) + 1.0).max(0.0).sqrt();
            let mut q = [0.0f32; 3];
            q[i] = s * 0.5;
            if s != 0.0 {
                s = 0.5 / s;
            }
            let w = (m[k][j] - m[j][k]) * s;
            q[j] = (m[j][i] + m[i][j]) * s;
            q[k] = (m[k][i] + m[i][k]) * s;
            Quaternion { v: q, w }
        }
    }

    /// Splits `M = T R S` into a translation, a rotation and a scale by
    /// polar decomposition (Shoemake and Duff, "Matrix animation and polar
    /// decomposition"; book §3.10 / pbrt-v4 `Transform::Decompose`).
    pub fn decompose(&self) -> (Vec3, Matrix4, Matrix4) {
        let m = &self.m.m;
        let t = Vec3::new(m[0][3], m[1][3], m[2][3]);
        let mut mm = self.m;
        for i in 0..3 {
            mm.m[i][3] = 0.0;
            mm.m[3][i] = 0.0;
        }
        mm.m[3][3] = 1.0;

        // Average R with its inverse transpose until it stops changing.
        let mut r = mm;
        for _ in 0..100 {
            let r_it = r.transpose().inverse_or_nan();
            let r_next = r.add(&r_it).scaled(0.5);
            let mut norm = 0.0f32;
            for i in 0..3 {
                let n = (r.m[i][0] - r_next.m[i][0]).abs()
                    + (r.m[i][1] - r_next.m[i][1]).abs()
                    + (r.m[i][2] - r_next.m[i][2]).abs();
                norm = norm.max(n);
            }
            r = r_next;
            if norm.is_nan() || norm <= 0.0001 {
                break;
            }
        }
        let s = r.inverse_or_nan() * mm;
        (t, r, s)
    }

    pub fn apply_point(&self, p: Vec3) -> Vec3 {
        let m = &self.m.m;
        let xp = m[0][0] * p.x + m[0][1] * p.y + m[0][2] * p.z + m[0][3];
        let yp = m[1][0] * p.x + m[1][1] * p.y + m[1][2] * p.z + m[1][3];
        let zp = m[2][0] * p.x + m[2][1] * p.y + m[2][2] * p.z + m[2][3];
        let wp = m[3][0] * p.x + m[3][1] * p.y + m[3][2] * p.z + m[3][3];
        if wp == 1.0 {
            Vec3::new(xp, yp, zp)
        } else {
            Vec3::new(xp, yp, zp) / wp
        }
    }

    pub fn apply_vector(&self, v: Vec3) -> Vec3 {
        let m = &self.m.m;
        Vec3::new(
            m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z,
            m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
            m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z,
        )
    }

    /// Normals transform by the inverse transpose (book §3.10.3).
    pub fn apply_normal(&self, n: Vec3) -> Vec3 {
        let mi = &self.m_inv.m;
        Vec3::new(
            mi[0][0] * n.x + mi[1][0] * n.y + mi[2][0] * n.z,
            mi[0][1] * n.x + mi[1][1] * n.y + mi[2][1] * n.z,
            mi[0][2] * n.x + mi[1][2] * n.y + mi[2][2] * n.z,
        )
    }

    pub fn apply_inverse_point(&self, p: Vec3) -> Vec3 {
        self.inverse().apply_point(p)
    }

    /// The box around a box's eight corners after the transform (pbrt-v4
    /// `Transform::operator()(Bounds3f)`); empty stays empty.
    pub fn apply_bounds(&self, b: &Bounds3f) -> Bounds3f {
        if b.is_empty() {
            return Bounds3f::EMPTY;
        }
        (0..8).fold(Bounds3f::EMPTY, |acc, i| acc.union_point(self.apply_point(b.corner(i))))
    }

    pub fn apply_inverse_vector(&self, v: Vec3) -> Vec3 {
        self.inverse().apply_vector(v)
    }

    pub fn apply_inverse_normal(&self, n: Vec3) -> Vec3 {
        self.inverse().apply_normal(n)
    }
}

impl Mul for Transform {
    type Output = Transform;
    fn mul(self, t2: Transform) -> Transform {
        Transform {
            m: self.m * t2.m,
            m_inv: t2.m_inv * self.m_inv,
        }
    }
}

impl Mul<&Transform> for &Transform {
    type Output = Transform;
    fn mul(self, t2: &Transform) -> Transform {
        *self * *t2
    }
}

// ---------------------------------------------------------------------------
// Quaternion

/// A quaternion `v·(i,j,k) + w` (book §3.10).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Quaternion {
    pub v: [f32; 3],
    pub w: f32,
}

impl Quaternion {
    pub const IDENTITY: Quaternion = Quaternion {
        v: [0.0, 0.0, 0.0],
        w: 1.0,
    };

    pub fn dot(&self, o: &Quaternion) -> f32 {
        self.v[0] * o.v[0] + self.v[1] * o.v[1] + self.v[2] * o.v[2] + self.w * o.w
    }

    pub fn length(&self) -> f32 {
        self.dot(self).sqrt()
    }

    pub fn normalize(&self) -> Quaternion {
        self.scale(1.0 / self.length())
    }

    pub fn scale(&self, s: f32) -> Quaternion {
        Quaternion {
            v: [self.v[0] * s, self.v[1] * s, self.v[2] * s],
            w: self.w * s,
        }
    }

    pub fn add(&self, o: &Quaternion) -> Quaternion {
        Quaternion {
            v: [self.v[0] + o.v[0], self.v[1] + o.v[1], self.v[2] + o.v[2]],
            w: self.w + o.w,
        }
    }

    pub fn sub(&self, o: &Quaternion) -> Quaternion {
        self.add(&o.neg())
    }

    pub fn neg(&self) -> Quaternion {
        self.scale(-1.0)
    }

    /// The angle between two unit quaternions, computed stably (pbrt-v4
    /// `AngleBetween`).
    pub fn angle_between(&self, q2: &Quaternion) -> f32 {
        if self.dot(q2) < 0.0 {
            std::f32::consts::PI - 2.0 * (self.add(q2).length() / 2.0).clamp(-1.0, 1.0).asin()
        } else {
            2.0 * (q2.sub(self).length() / 2.0).clamp(-1.0, 1.0).asin()
        }
    }

    /// Spherical linear interpolation, in the form that stays accurate for
    /// nearly equal quaternions (Hatch, "the right way", as pbrt-v4 does).
    pub fn slerp(t: f32, q1: &Quaternion, q2: &Quaternion) -> Quaternion {
        let theta = q1.angle_between(q2);
        let sin_theta_over_theta = sin_x_over_x(theta);
        q1.scale((1.0 - t) * sin_x_over_x((1.0 - t) * theta) / sin_theta_over_theta)
            .add(&q2.scale(t * sin_x_over_x(t * theta) / sin_theta_over_theta))
    }
}

fn sin_x_over_x(x: f32) -> f32 {
    if 1.0 - x * x == 1.0 {
        1.0
    } else {
        x.sin() / x
    }
}

// ---------------------------------------------------------------------------
// AnimatedTransform

/// A transform that moves between two keyframes (book §3.10.5): translation
/// and scale are interpolated linearly, rotation by slerp of the quaternions
/// from the polar decomposition of each keyframe. Equality compares the
/// keyframes and times.
#[derive(Clone, Copy, Debug)]
pub struct AnimatedTransform {
    pub start_transform: Transform,
    pub end_transform: Transform,
    pub start_time: f32,
    pub end_time: f32,
    actually_animated: bool,
    t: [Vec3; 2],
    r: [Quaternion; 2],
    s: [Matrix4; 2],
    has_rotation: bool,
}

impl PartialEq for AnimatedTransform {
    fn eq(&self, o: &Self) -> bool {
        self.start_transform == o.start_transform
            && self.end_transform == o.end_transform
            && feq(self.start_time, o.start_time)
            && feq(self.end_time, o.end_time)
    }
}

impl Default for AnimatedTransform {
    fn default() -> Self {
        AnimatedTransform::from_static(Transform::IDENTITY)
    }
}

impl AnimatedTransform {
    /// A transform that does not move (times 0 and 1, as pbrt-v4's
    /// single-transform constructor).
    pub fn from_static(t: Transform) -> AnimatedTransform {
        AnimatedTransform::new(t, 0.0, t, 1.0)
    }

    pub fn new(
        start_transform: Transform,
        start_time: f32,
        end_transform: Transform,
        end_time: f32,
    ) -> AnimatedTransform {
        let mut at = AnimatedTransform {
            start_transform,
            end_transform,
            start_time,
            end_time,
            actually_animated: start_transform != end_transform,
            t: [Vec3::ZERO; 2],
            r: [Quaternion::IDENTITY; 2],
            s: [Matrix4::IDENTITY; 2],
            has_rotation: false,
        };
        if !at.actually_animated {
            return at;
        }
        let (t0, r0, s0) = start_transform.decompose();
        let (t1, r1, s1) = end_transform.decompose();
        let q0 = Transform::from_matrix(r0).to_quaternion();
        let mut q1 = Transform::from_matrix(r1).to_quaternion();
        // Take the shorter way round.
        if q0.dot(&q1) < 0.0 {
            q1 = q1.neg();
        }
        at.has_rotation = q0.dot(&q1) < 0.9995;
        at.t = [t0, t1];
        at.r = [q0, q1];
        at.s = [s0, s1];
        at
    }

    pub fn is_animated(&self) -> bool {
        self.actually_animated
    }

    pub fn has_rotation(&self) -> bool {
        self.actually_animated && self.has_rotation
    }

    pub fn has_scale(&self) -> bool {
        self.start_transform.has_scale() || self.end_transform.has_scale()
    }

    /// The decomposed keyframes: translations, rotations, scales.
    pub fn components(&self) -> ([Vec3; 2], [Quaternion; 2], [Matrix4; 2]) {
        (self.t, self.r, self.s)
    }

    /// The transform at `time`, clamped to the keyframes outside
    /// `[start_time, end_time]`.
    pub fn interpolate(&self, time: f32) -> Transform {
        if !self.actually_animated || time <= self.start_time {
            return self.start_transform;
        }
        if time >= self.end_time {
            return self.end_transform;
        }
        let dt = (time - self.start_time) / (self.end_time - self.start_time);
        self.blend(dt)
    }

    /// `T(u) R(u) S(u)` from the decomposed keyframes at the fraction
    /// `u ∈ [0, 1]` of the time range, without snapping to the keyframes at
    /// the ends (the decomposition reproduces them only to its tolerance).
    fn blend(&self, u: f32) -> Transform {
        let trans = self.t[0] * (1.0 - u) + self.t[1] * u;
        let rotate = Quaternion::slerp(u, &self.r[0], &self.r[1]);
        let scale = self.s[0].scaled(1.0 - u).add(&self.s[1].scaled(u));
        Transform::translate(trans)
            * Transform::from_quaternion(rotate)
            * Transform::from_matrix(scale)
    }

    /// A box holding `b` transformed at every time in
    /// `[start_time, end_time]` (pbrt-v4 `AnimatedTransform::MotionBounds`,
    /// which solves for the zeros of each corner's velocity; this uses a
    /// sampled bound that is conservative by construction instead).
    ///
    /// # Why it is conservative
    ///
    /// Between the keyframes a point `x` of the box moves on
    /// `p(u) = T(u) + R(u) S(u) x`, `u ∈ [0, 1]`, with `T`, `S` linear in
    /// `u` and `R(u) = R₀ Rot(a, ωu)` (slerp turns at the constant rate
    /// `ω = 2 φ`, `φ` the angle between the unit quaternions). So
    /// `p'' = R'' S x + 2 R' ΔS x` (`T'' = S'' = 0`), and as
    /// `|R' v| ≤ ω |v|`, `|R'' v| ≤ ω² |v|`:
    ///
    /// `|p''| ≤ M = ω² max|S(u) x| + 2 ω max|ΔS x|`.
    ///
    /// `|S(u) x| ≤ max(|S₀ x|, |S₁ x|)` and both norms are convex in `x`,
    /// so their maxima over the box are at its corners: `M` holds for every
    /// point of the box. On each interval `[u_k, u_k + h]` of `N` equal
    /// steps, every coordinate of `p` stays within `M h² / 8` of the chord
    /// between `p(u_k)` and `p(u_k + h)` (linear interpolation error). The
    /// chord lies in the union of the boxes at the two sample times (each
    /// the box of the eight transformed corners, which holds the whole
    /// transformed box since the map is affine), so the union of the sample
    /// boxes grown by `M h² / 8` holds the motion. Without rotation `M = 0`
    /// and the bound is the union of the end boxes (motion is then linear
    /// in `u` per point). The keyframe boxes themselves are added too,
    /// since the times at the ends snap to the exact keyframes. `N` is the
    /// smallest step count making the growth at most 1/1000 of the end
    /// boxes' diagonal (at most 64), and a relative 2e-5 of the magnitudes
    /// involved covers `f32` rounding in the evaluated transforms.
    pub fn motion_bounds(&self, b: &Bounds3f) -> Bounds3f {
        if b.is_empty() {
            return Bounds3f::EMPTY;
        }
        let ends = self.start_transform.apply_bounds(b);
        if !self.actually_animated {
            return ends;
        }
        let ends = ends.union(&self.end_transform.apply_bounds(b));
        let ds = self.s[1].add(&self.s[0].scaled(-1.0));
        let (mut s_max, mut ds_max, mut mag) = (0.0f32, 0.0f32, 0.0f32);
        for i in 0..8 {
            let c = b.corner(i);
            s_max = s_max.max(affine(&self.s[0], c).length()).max(affine(&self.s[1], c).length());
            ds_max = ds_max.max(affine(&ds, c).length());
            mag = mag.max(abs_affine(&self.s[0], c)).max(abs_affine(&self.s[1], c));
        }
        let omega = 2.0 * self.r[0].angle_between(&self.r[1]) * (1.0 + 1e-3);
        let m = omega * omega * s_max + 2.0 * omega * ds_max;
        let target = 1e-3 * ends.diagonal().length();
        let n = if m > 0.0 { ((m / (8.0 * target)).sqrt().ceil().min(64.0) as usize).max(1) } else { 1 };
        let h = 1.0 / n as f32;
        let mag = mag + self.t[0].abs().max_element().max(self.t[1].abs().max_element());
        let pad = m * h * h / 8.0 + 2e-5 * mag;
        let swept = (0..=n).fold(ends, |acc, k| acc.union(&self.blend(k as f32 * h).apply_bounds(b)));
        Bounds3f { min: swept.min - Vec3::splat(pad), max: swept.max + Vec3::splat(pad) }
    }

    fn at(&self, time: f32) -> Transform {
        if !self.actually_animated || time <= self.start_time {
            self.start_transform
        } else if time >= self.end_time {
            self.end_transform
        } else {
            self.interpolate(time)
        }
    }

    pub fn apply_point(&self, p: Vec3, time: f32) -> Vec3 {
        self.at(time).apply_point(p)
    }

    pub fn apply_vector(&self, v: Vec3, time: f32) -> Vec3 {
        self.at(time).apply_vector(v)
    }

    pub fn apply_normal(&self, n: Vec3, time: f32) -> Vec3 {
        self.at(time).apply_normal(n)
    }

    pub fn apply_inverse_point(&self, p: Vec3, time: f32) -> Vec3 {
        self.at(time).apply_inverse_point(p)
    }
}

/// The affine part of `m` applied to `p` (rows 0–2 with the translation).
fn affine(m: &Matrix4, p: Vec3) -> Vec3 {
    let r = |i: usize| m.m[i][0] * p.x + m.m[i][1] * p.y + m.m[i][2] * p.z + m.m[i][3];
    Vec3::new(r(0), r(1), r(2))
}

/// The largest `Σⱼ |m_ij| |p_j| + |m_i3|` over rows 0–2: the magnitude that
/// the rounding error of `affine(m, p)` scales with.
fn abs_affine(m: &Matrix4, p: Vec3) -> f32 {
    let a = p.abs();
    (0..3)
        .map(|i| m.m[i][0].abs() * a.x + m.m[i][1].abs() * a.y + m.m[i][2].abs() * a.z + m.m[i][3].abs())
        .fold(0.0, f32::max)
}

// ---------------------------------------------------------------------------
// CameraTransform

/// The camera's placement and the choice of rendering space (pbrt-v4
/// `cameras.h/.cpp CameraTransform`; spec §2.7). Rendering space is
/// `camera` (world-from-camera at mid-shutter), `cameraworld` (world axes,
/// origin at the camera position at mid-shutter) or `world`.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct CameraTransform {
    render_from_camera: AnimatedTransform,
    world_from_render: Transform,
}

impl CameraTransform {
    pub fn new(
        world_from_camera: &AnimatedTransform,
        space: RenderingCoordinateSystem,
    ) -> CameraTransform {
        let t_mid = (world_from_camera.start_time + world_from_camera.end_time) / 2.0;
        let world_from_render = match space {
            RenderingCoordinateSystem::Camera => world_from_camera.interpolate(t_mid),
            RenderingCoordinateSystem::CameraWorld => {
                Transform::translate(world_from_camera.apply_point(Vec3::ZERO, t_mid))
            }
            RenderingCoordinateSystem::World => Transform::IDENTITY,
        };
        let render_from_world = world_from_render.inverse();
        let render_from_camera = AnimatedTransform::new(
            render_from_world * world_from_camera.start_transform,
            world_from_camera.start_time,
            render_from_world * world_from_camera.end_transform,
            world_from_camera.end_time,
        );
        CameraTransform {
            render_from_camera,
            world_from_render,
        }
    }

    pub fn render_from_camera(&self) -> &AnimatedTransform {
        &self.render_from_camera
    }

    pub fn world_from_render(&self) -> &Transform {
        &self.world_from_render
    }

    pub fn render_from_world(&self) -> Transform {
        self.world_from_render.inverse()
    }

    pub fn camera_from_render(&self, time: f32) -> Transform {
        self.render_from_camera.interpolate(time).inverse()
    }

    pub fn camera_from_world(&self, time: f32) -> Transform {
        (self.world_from_render * self.render_from_camera.interpolate(time)).inverse()
    }

    pub fn camera_from_render_has_scale(&self) -> bool {
        self.render_from_camera.has_scale()
    }
}

// ---------------------------------------------------------------------------
// TransformCache

/// 64-bit FNV-1a style mix of 32-bit words followed by a final avalanche;
/// good enough to spread matrix bit patterns over a hash table.
fn hash_words(words: impl Iterator<Item = u32>) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for w in words {
        h = (h ^ u64::from(w)).wrapping_mul(0x0000_0100_0000_01b3);
    }
    // splitmix64 finaliser
    h ^= h >> 30;
    h = h.wrapping_mul(0xbf58_476d_1ce4_e5b9);
    h ^= h >> 27;
    h = h.wrapping_mul(0x94d0_49bb_1331_11eb);
    h ^ (h >> 31)
}

fn matrix_words(m: &Matrix4) -> impl Iterator<Item = u32> + '_ {
    m.m.iter().flatten().map(|v| v.to_bits())
}

fn transform_hash(t: &Transform) -> u64 {
    hash_words(matrix_words(&t.m).chain(matrix_words(&t.m_inv)))
}

fn bits_equal(a: &Matrix4, b: &Matrix4) -> bool {
    matrix_words(a).eq(matrix_words(b))
}

/// Bit-for-bit equality of matrix and inverse (stricter than `==`, which
/// compares the matrix only and treats `-0 == 0`).
fn transforms_bit_identical(a: &Transform, b: &Transform) -> bool {
    bits_equal(&a.m, &b.m) && bits_equal(&a.m_inv, &b.m_inv)
}

/// The keys are already hashes; pass them through.
#[derive(Default)]
struct PassThroughHasher(u64);

impl std::hash::Hasher for PassThroughHasher {
    fn finish(&self) -> u64 {
        self.0
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 << 8) | u64::from(b);
        }
    }
    fn write_u64(&mut self, v: u64) {
        self.0 = v;
    }
}

type HashIndex<V> =
    std::collections::HashMap<u64, V, std::hash::BuildHasherDefault<PassThroughHasher>>;

/// Shares one heap copy between equal transforms (pbrt-v4's
/// `BasicScene::transformCache`, an `InternCache<Transform>`): shapes,
/// lights, textures, media and instances placed with the same CTM hold the
/// same `Arc`. Two transforms share an entry only when they are bit-for-bit
/// identical (matrix and inverse; for animated ones also both keyframes and
/// times), so a cached value is always exactly what the caller built.
///
/// The table is keyed by a 64-bit hash of those bits and holds one entry per
/// hash; in the (astronomically rare) case that two different transforms
/// hash alike, the second simply gets its own uncached `Arc`. Either way the
/// result equals the input, so correctness never depends on the cache.
#[derive(Default)]
pub struct TransformCache {
    statics: HashIndex<Arc<Transform>>,
    animated: HashIndex<Arc<AnimatedTransform>>,
}

impl std::fmt::Debug for TransformCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TransformCache")
            .field("statics", &self.statics.len())
            .field("animated", &self.animated.len())
            .finish()
    }
}

impl TransformCache {
    pub fn new() -> TransformCache {
        TransformCache::default()
    }

    /// The shared copy of `t`.
    pub fn lookup(&mut self, t: Transform) -> Arc<Transform> {
        let h = transform_hash(&t);
        match self.statics.entry(h) {
            std::collections::hash_map::Entry::Occupied(e) => {
                if transforms_bit_identical(e.get(), &t) {
                    Arc::clone(e.get())
                } else {
                    Arc::new(t)
                }
            }
            std::collections::hash_map::Entry::Vacant(e) => Arc::clone(e.insert(Arc::new(t))),
        }
    }

    /// The shared copy of `at` (its derived decomposition is a function of
    /// the keyframes, so comparing keyframes and times suffices).
    pub fn lookup_animated(&mut self, at: AnimatedTransform) -> Arc<AnimatedTransform> {
        let h = hash_words(
            matrix_words(&at.start_transform.m)
                .chain(matrix_words(&at.start_transform.m_inv))
                .chain(matrix_words(&at.end_transform.m))
                .chain(matrix_words(&at.end_transform.m_inv))
                .chain([at.start_time.to_bits(), at.end_time.to_bits()]),
        );
        let same = |a: &AnimatedTransform| {
            transforms_bit_identical(&a.start_transform, &at.start_transform)
                && transforms_bit_identical(&a.end_transform, &at.end_transform)
                && a.start_time.to_bits() == at.start_time.to_bits()
                && a.end_time.to_bits() == at.end_time.to_bits()
        };
        match self.animated.entry(h) {
            std::collections::hash_map::Entry::Occupied(e) => {
                if same(e.get()) {
                    Arc::clone(e.get())
                } else {
                    Arc::new(at)
                }
            }
            std::collections::hash_map::Entry::Vacant(e) => Arc::clone(e.insert(Arc::new(at))),
        }
    }

    /// Number of distinct transforms held (static, animated).
    pub fn len(&self) -> (usize, usize) {
        (self.statics.len(), self.animated.len())
    }

    pub fn is_empty(&self) -> bool {
        self.statics.is_empty() && self.animated.is_empty()
    }
}

// ---------------------------------------------------------------------------

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: Vec3, b: Vec3, eps: f32) -> bool {
        (a - b).abs().max_element() <= eps
    }

    fn mat_close(a: &Matrix4, b: &Matrix4, eps: f32) -> bool {
        (0..4).all(|i| (0..4).all(|j| (a.m[i][j] - b.m[i][j]).abs() <= eps))
    }

    #[test]
    fn rotate_90_about_z_maps_x_to_y() {
        let r = Transform::rotate(90.0, Vec3::Z);
        assert!(close(r.apply_point(Vec3::X), Vec3::Y, 1e-6));
        assert!(close(r.apply_vector(Vec3::Y), -Vec3::X, 1e-6));
        // Non-unit axis is normalised.
        let r2 = Transform::rotate(90.0, Vec3::new(0.0, 0.0, 5.0));
        assert!(mat_close(r.matrix(), r2.matrix(), 1e-7));
        // Rotation about (1,1,1) by 120° permutes the axes x→y→z.
        let r3 = Transform::rotate(120.0, Vec3::ONE);
        assert!(close(r3.apply_vector(Vec3::X), Vec3::Y, 1e-6));
        assert!(close(r3.apply_vector(Vec3::Y), Vec3::Z, 1e-6));
    }

    #[test]
    fn inverse_times_matrix_is_identity() {
        let t = Transform::translate(Vec3::new(1.0, -2.0, 3.5))
            * Transform::rotate(33.0, Vec3::new(0.3, 1.0, -0.2))
            * Transform::scale(2.0, 0.5, 3.0);
        let m = Transform::from_matrix(*t.matrix());
        let prod = *m.inverse_matrix() * *m.matrix();
        assert!(mat_close(&prod, &Matrix4::IDENTITY, 1e-5));
        let prod2 = *t.inverse_matrix() * *t.matrix();
        assert!(mat_close(&prod2, &Matrix4::IDENTITY, 1e-5));
        assert!(t.has_scale());
        assert!(!Transform::rotate(10.0, Vec3::X).has_scale());
    }

    #[test]
    fn singular_inverse_is_nan_not_panic() {
        let m = Matrix4::new([
            [1.0, 2.0, 3.0, 0.0],
            [2.0, 4.0, 6.0, 0.0],
            [0.0, 0.0, 1.0, 0.0],
            [0.0, 0.0, 0.0, 1.0],
        ]);
        assert!(m.inverse().is_none());
        let t = Transform::from_matrix(m);
        assert!(t.inverse_matrix().m[0][0].is_nan());
        assert_eq!(t, t); // NaN-bearing transforms still equal themselves
        let _ = t.inverse().apply_point(Vec3::ONE);
        let _ = AnimatedTransform::new(t, 0.0, Transform::IDENTITY, 1.0).interpolate(0.5);
    }

    #[test]
    fn directive_numbers_are_column_major() {
        // Translation (1,2,3) written the pbrt way: elements 12..14.
        let v = [
            1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 2.0, 3.0, 1.0,
        ];
        let t = Transform::from_directive_numbers(&v);
        assert_eq!(t, Transform::translate(Vec3::new(1.0, 2.0, 3.0)));
        assert!(close(
            t.inverse().apply_point(Vec3::new(1.0, 2.0, 3.0)),
            Vec3::ZERO,
            1e-6
        ));
    }

    #[test]
    fn look_at_known_cases() {
        // Camera at origin looking down +z with +y up: identity.
        let t = Transform::look_at(Vec3::ZERO, Vec3::Z, Vec3::Y).unwrap();
        assert!(mat_close(t.matrix(), &Matrix4::IDENTITY, 1e-6));
        // Camera at (0,0,-5) looking at the origin: camera-from-world is a
        // translation by +5 in z.
        let t = Transform::look_at(Vec3::new(0.0, 0.0, -5.0), Vec3::ZERO, Vec3::Y).unwrap();
        assert!(close(
            t.apply_point(Vec3::ZERO),
            Vec3::new(0.0, 0.0, 5.0),
            1e-6
        ));
        // Looking down -x with +z up: world -x is camera +z, world +z is
        // camera +y, and right = up × dir = z × (-x) = -y in world.
        let t = Transform::look_at(Vec3::new(1.0, 2.0, 3.0), Vec3::new(0.0, 2.0, 3.0), Vec3::Z)
            .unwrap();
        assert!(close(t.apply_vector(-Vec3::X), Vec3::Z, 1e-6));
        assert!(close(t.apply_vector(Vec3::Z), Vec3::Y, 1e-6));
        assert!(close(t.apply_vector(-Vec3::Y), Vec3::X, 1e-6));
        assert!(close(
            t.apply_point(Vec3::new(1.0, 2.0, 3.0)),
            Vec3::ZERO,
            1e-6
        ));
        // Degenerate up vector.
        let e = Transform::look_at(Vec3::ZERO, Vec3::Y, Vec3::new(0.0, 2.0, 0.0)).unwrap_err();
        assert_eq!(
            e,
            "LookAt: \"up\" vector (0, 2, 0) and viewing direction (0, 1, 0) passed to LookAt are pointing in \
             the same direction."
        );
    }

    #[test]
    fn normals_use_inverse_transpose() {
        let t = Transform::scale(2.0, 1.0, 1.0);
        // The plane x + y = 0 has normal (1,1,0); after scaling x by 2 the
        // plane is x/2 + y = 0 with normal (1/2, 1, 0).
        assert!(close(
            t.apply_normal(Vec3::new(1.0, 1.0, 0.0)),
            Vec3::new(0.5, 1.0, 0.0),
            1e-7
        ));
        assert!(Transform::scale(-1.0, 1.0, 1.0).swaps_handedness());
        assert!(!Transform::rotate(45.0, Vec3::Y).swaps_handedness());
    }

    #[test]
    fn quaternion_round_trip() {
        let r = Transform::rotate(70.0, Vec3::new(1.0, -2.0, 0.5));
        let q = r.to_quaternion();
        assert!((q.length() - 1.0).abs() < 1e-6);
        let back = Transform::from_quaternion(q);
        assert!(mat_close(back.matrix(), r.matrix(), 1e-6));
        // The trace ≤ 0 branch: a 180° rotation about y.
        let r = Transform::rotate(180.0, Vec3::Y);
        let back = Transform::from_quaternion(r.to_quaternion());
        assert!(mat_close(back.matrix(), r.matrix(), 1e-6));
    }

    #[test]
    fn decomposition_recomposes() {
        let t = Transform::translate(Vec3::new(4.0, 5.0, -6.0))
            * Transform::rotate(40.0, Vec3::new(1.0, 1.0, 0.0))
            * Transform::scale(1.5, 2.0, 0.25);
        let (tr, r, s) = t.decompose();
        assert!(close(tr, Vec3::new(4.0, 5.0, -6.0), 1e-6));
        let recomposed =
            Transform::translate(tr) * Transform::from_matrix(r) * Transform::from_matrix(s);
        assert!(mat_close(recomposed.matrix(), t.matrix(), 1e-4));
        // R is a rotation: Rᵀ R = I, det = 1.
        assert!(mat_close(&(r.transpose() * r), &Matrix4::IDENTITY, 1e-5));
        assert!((r.determinant3() - 1.0).abs() < 1e-5);
    }

    #[test]
    fn slerp_midpoint_and_interpolation() {
        let q0 = Quaternion::IDENTITY;
        let q1 = Transform::rotate(90.0, Vec3::Z).to_quaternion();
        let mid = Quaternion::slerp(0.5, &q0, &q1);
        let expect = Transform::rotate(45.0, Vec3::Z).to_quaternion();
        assert!((mid.dot(&expect) - 1.0).abs() < 1e-6);

        let a = AnimatedTransform::new(
            Transform::translate(Vec3::ZERO),
            0.0,
            Transform::translate(Vec3::new(2.0, 0.0, 0.0)) * Transform::rotate(90.0, Vec3::Z),
            2.0,
        );
        assert!(a.is_animated());
        let m = a.interpolate(1.0);
        let expect =
            Transform::translate(Vec3::new(1.0, 0.0, 0.0)) * Transform::rotate(45.0, Vec3::Z);
        assert!(mat_close(m.matrix(), expect.matrix(), 1e-5));
        // Clamped outside the time range.
        assert_eq!(a.interpolate(-1.0), a.start_transform);
        assert_eq!(a.interpolate(3.0), a.end_transform);
        // Linear scale interpolation.
        let s = AnimatedTransform::new(
            Transform::scale(1.0, 1.0, 1.0),
            0.0,
            Transform::scale(3.0, 3.0, 3.0),
            1.0,
        );
        assert!(mat_close(
            s.interpolate(0.5).matrix(),
            Transform::scale(2.0, 2.0, 2.0).matrix(),
            1e-5
        ));
        let st = AnimatedTransform::from_static(Transform::rotate(10.0, Vec3::X));
        assert!(!st.is_animated());
    }

    #[test]
    fn camera_transform_modes() {
        // World-from-camera: camera at (1,2,3), rotated 90° about y.
        let wfc = Transform::translate(Vec3::new(1.0, 2.0, 3.0)) * Transform::rotate(90.0, Vec3::Y);
        let at = AnimatedTransform::from_static(wfc);

        let world = CameraTransform::new(&at, RenderingCoordinateSystem::World);
        assert!(world.world_from_render().is_identity());
        assert_eq!(world.render_from_camera().start_transform, wfc);

        let cw = CameraTransform::new(&at, RenderingCoordinateSystem::CameraWorld);
        assert_eq!(
            *cw.world_from_render(),
            Transform::translate(Vec3::new(1.0, 2.0, 3.0))
        );
        // The camera sits at the render-space origin, axes still world-aligned.
        let origin = cw.render_from_camera().apply_point(Vec3::ZERO, 0.5);
        assert!(close(origin, Vec3::ZERO, 1e-6));
        assert!(close(
            cw.render_from_camera().apply_vector(Vec3::Z, 0.0),
            Vec3::X,
            1e-6
        ));

        let cam = CameraTransform::new(&at, RenderingCoordinateSystem::Camera);
        assert_eq!(*cam.world_from_render(), wfc);
        assert!(mat_close(
            cam.render_from_camera().start_transform.matrix(),
            &Matrix4::IDENTITY,
            1e-6
        ));
        assert!(close(
            cam.render_from_world()
                .apply_point(Vec3::new(1.0, 2.0, 3.0)),
            Vec3::ZERO,
            1e-6
        ));

        // Animated camera: cameraworld takes the position at mid-shutter.
        let moving = AnimatedTransform::new(
            Transform::translate(Vec3::ZERO),
            0.0,
            Transform::translate(Vec3::new(0.0, 0.0, 4.0)),
            1.0,
        );
        let cw = CameraTransform::new(&moving, RenderingCoordinateSystem::CameraWorld);
        assert!(close(
            cw.world_from_render().apply_point(Vec3::ZERO),
            Vec3::new(0.0, 0.0, 2.0),
            1e-6
        ));
    }

    #[test]
    fn transform_cache_shares_equal_and_separates_different() {
        let mut c = TransformCache::new();
        let a = c.lookup(Transform::translate(Vec3::new(1.0, 2.0, 3.0)));
        let b = c.lookup(Transform::translate(Vec3::new(1.0, 2.0, 3.0)));
        assert!(Arc::ptr_eq(&a, &b));
        let d = c.lookup(Transform::translate(Vec3::new(1.0, 2.0, 4.0)));
        assert!(!Arc::ptr_eq(&a, &d));
        assert_eq!(*d, Transform::translate(Vec3::new(1.0, 2.0, 4.0)));
        // -0 and +0 compare equal by value but are not bit-identical: the
        // cache keeps them apart so a shared value is always exact.
        let pz = c.lookup(Transform::translate(Vec3::new(0.0, 0.0, 0.0)));
        let nz = c.lookup(Transform::translate(Vec3::new(-0.0, 0.0, 0.0)));
        assert!(!Arc::ptr_eq(&pz, &nz));
        assert_eq!(nz.matrix().m[0][3].to_bits(), (-0.0f32).to_bits());
        // Two singular matrices share the all-NaN inverse but not an entry.
        let singular = |v: f32| {
            let mut m = Matrix4::IDENTITY;
            m.m[0][0] = 0.0;
            m.m[1][1] = v;
            Transform::from_matrix(m)
        };
        let s1 = c.lookup(singular(1.0));
        let s2 = c.lookup(singular(2.0));
        assert!(s1.inverse_matrix().m[0][0].is_nan());
        assert!(!Arc::ptr_eq(&s1, &s2));
        assert!(Arc::ptr_eq(&s2, &c.lookup(singular(2.0))));
        assert_eq!(c.len(), (6, 0));

        let m0 = Transform::translate(Vec3::ZERO);
        let m1 = Transform::translate(Vec3::X);
        let x = c.lookup_animated(AnimatedTransform::new(m0, 0.0, m1, 1.0));
        let y = c.lookup_animated(AnimatedTransform::new(m0, 0.0, m1, 1.0));
        let z = c.lookup_animated(AnimatedTransform::new(m0, 0.0, m1, 2.0));
        assert!(Arc::ptr_eq(&x, &y));
        assert!(!Arc::ptr_eq(&x, &z));
        assert_eq!(z.end_time, 2.0);
    }
}
