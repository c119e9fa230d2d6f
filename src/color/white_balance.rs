//! White balance by von Kries scaling in the Bradford LMS cone space
//! (pbrt-v4 `util/color.h`: `LMSFromXYZ`, `XYZFromLMS`, `WhiteBalance`;
//! used by the film's sensor and `imgtool`).

use super::colorspace::{xyz_from_xyy, SquareMatrix3};

/// XYZ to Bradford "sharpened" cone responses: the matrix of the Bradford
/// chromatic adaptation transform (K. M. Lam, "Metamerism and colour
/// constancy", PhD thesis, University of Bradford, 1985; as tabulated in
/// B. Lindbloom, "Chromatic Adaptation", brucelindbloom.com), the values
/// pbrt-v4 uses.
pub const LMS_FROM_XYZ: SquareMatrix3 = SquareMatrix3::new([
    [0.8951, 0.2664, -0.1614],
    [-0.7502, 1.7135, 0.0367],
    [0.0389, -0.0685, 1.0296],
]);

/// The inverse of [`LMS_FROM_XYZ`] to six significant digits, as Lindbloom
/// tabulates it and pbrt-v4 uses it.
pub const XYZ_FROM_LMS: SquareMatrix3 = SquareMatrix3::new([
    [0.986993, -0.147054, 0.159963],
    [0.432305, 0.51836, 0.0492912],
    [-0.00852866, 0.0400428, 0.968487],
]);

/// The XYZ-to-XYZ matrix that maps white `src_white` (xy, at Y = 1) to
/// `target_white`: each Bradford cone response is scaled by the ratio of
/// the target's to the source's (pbrt-v4 `WhiteBalance`).
pub fn white_balance(src_white: [f32; 2], target_white: [f32; 2]) -> SquareMatrix3 {
    let src = LMS_FROM_XYZ.mul_vec(xyz_from_xyy(src_white, 1.0));
    let dst = LMS_FROM_XYZ.mul_vec(xyz_from_xyy(target_white, 1.0));
    let correct = SquareMatrix3::diag([dst[0] / src[0], dst[1] / src[1], dst[2] / src[2]]);
    XYZ_FROM_LMS * correct * LMS_FROM_XYZ
}
