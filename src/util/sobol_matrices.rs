//! Sobol' generator matrices (pbrt-v4 `util/sobolmatrices.{h,cpp}`), built on
//! first use (about 1 ms; as a compile-time constant it cost rustc's const
//! evaluator 3 s on every build) from the direction numbers of S. Joe and F. Y. Kuo,
//! "Constructing Sobol sequences with better two-dimensional projections",
//! SIAM J. Sci. Comput. 30 (2008) 2635–2654, file `new-joe-kuo-6.21201`
//! (its first 1023 lines, dimensions 2–1024, carried in
//! `data/sobol/new-joe-kuo-6.21201.first1024.txt`; see the README there).
//!
//! * [`sobol_matrices_32`]: for each of the [`N_SOBOL_DIMENSIONS`] dimensions,
//!   [`SOBOL_MATRIX_SIZE`] (52) columns; column `j` is the top 32 bits of the
//!   52-bit direction number `v_j = m_j / 2^(j+1)`. Dimension 0 is the van der
//!   Corput sequence (the identity matrix). The direction numbers beyond the
//!   tabulated `m_1..m_s` follow Bratley and Fox's recurrence (ACM TOMS 14,
//!   1988): `m_j = 2 a_1 m_{j-1} ^ 4 a_2 m_{j-2} ^ ... ^ 2^s m_{j-s} ^ m_{j-s}`.
//!   These equal pbrt-v4's `SobolMatrices32` entry for entry.
//! * [`vdc_sobol_matrices`] and [`vdc_sobol_matrices_inv`]: for a 2^m × 2^m
//!   grid over the first two dimensions, the linear maps `SobolIntervalToIndex`
//!   uses to find the sample indices that fall in a given cell (Grünschloss,
//!   Raab and Keller, "Enumerating Quasi-Monte Carlo Point Sequences in
//!   Elementary Intervals", MCQMC 2010). Bit `c` of the low `2m` bits of an
//!   index moves the cell `(x, y)`, packed as `(x << m) | y`, by column `c`
//!   of a `2m × 2m` matrix over GF(2); `..._INV[m - 1]` is its inverse, and
//!   `VDC_SOBOL_MATRICES[m - 1][c]` is how frame bit `c` (index bit `2m + c`)
//!   moves `y`. These equal pbrt-v4's `VdCSobolMatrices{,Inv}`.

/// pbrt-v4 `NSobolDimensions`.
pub const N_SOBOL_DIMENSIONS: usize = 1024;
/// pbrt-v4 `SobolMatrixSize`: indices below 2^52 are supported.
pub const SOBOL_MATRIX_SIZE: usize = 52;
/// The largest `m` for which [`vdc_sobol_matrices_inv`] is defined (grids up
/// to 2^26 pixels wide).
pub const MAX_VDC_LOG2_RESOLUTION: usize = 26;

const DIRECTION_NUMBERS: &[u8] =
    include_bytes!("../../data/sobol/new-joe-kuo-6.21201.first1024.txt");

/// `[m - 1][c]` tables for `m` = 1 to [`MAX_VDC_LOG2_RESOLUTION`].
pub type VdcTable = [[u64; SOBOL_MATRIX_SIZE]; MAX_VDC_LOG2_RESOLUTION];

struct Tables {
    matrices: Box<[u32; N_SOBOL_DIMENSIONS * SOBOL_MATRIX_SIZE]>,
    vdc: VdcTable,
    vdc_inv: VdcTable,
}

static TABLES: std::sync::OnceLock<Tables> = std::sync::OnceLock::new();

fn tables() -> &'static Tables {
    TABLES.get_or_init(|| {
        let (vdc, vdc_inv) = build_vdc_matrices();
        Tables {
            matrices: build_matrices(),
            vdc,
            vdc_inv,
        }
    })
}

/// The 32-bit Sobol' generator matrices, dimension-major: column `j` of
/// dimension `d` is `sobol_matrices_32()[d * SOBOL_MATRIX_SIZE + j]`.
#[inline]
pub fn sobol_matrices_32() -> &'static [u32; N_SOBOL_DIMENSIONS * SOBOL_MATRIX_SIZE] {
    &tables().matrices
}

/// `vdc_sobol_matrices()[m - 1][c]`: the change of the packed cell
/// `(x << m) | y` for frame bit `c`; zero past `52 - 2m`.
#[inline]
pub fn vdc_sobol_matrices() -> &'static VdcTable {
    &tables().vdc
}

/// `vdc_sobol_matrices_inv()[m - 1][r]`: the low `2m` index bits that move
/// the packed cell by bit `r` alone; zero past `2m`.
#[inline]
pub fn vdc_sobol_matrices_inv() -> &'static VdcTable {
    &tables().vdc_inv
}

/// Reads the next unsigned decimal number at or after `*pos`, stopping at
/// the end of the line; `None` at a newline or the end of the data.
const fn next_number(data: &[u8], pos: &mut usize) -> Option<u64> {
    while *pos < data.len() && (data[*pos] == b' ' || data[*pos] == b'\t' || data[*pos] == b'\r') {
        *pos += 1;
    }
    if *pos >= data.len() || data[*pos] == b'\n' {
        return None;
    }
    let mut v = 0u64;
    let mut any = false;
    while *pos < data.len() && data[*pos] >= b'0' && data[*pos] <= b'9' {
        v = v * 10 + (data[*pos] - b'0') as u64;
        *pos += 1;
        any = true;
    }
    if !any {
        panic!("direction numbers: unexpected character");
    }
    Some(v)
}

const fn skip_line(data: &[u8], pos: &mut usize) {
    while *pos < data.len() && data[*pos] != b'\n' {
        *pos += 1;
    }
    if *pos < data.len() {
        *pos += 1;
    }
}

fn build_matrices() -> Box<[u32; N_SOBOL_DIMENSIONS * SOBOL_MATRIX_SIZE]> {
    const L: usize = SOBOL_MATRIX_SIZE;
    let mut out: Box<[u32; N_SOBOL_DIMENSIONS * SOBOL_MATRIX_SIZE]> =
        match vec![0u32; N_SOBOL_DIMENSIONS * SOBOL_MATRIX_SIZE]
            .into_boxed_slice()
            .try_into()
        {
            Ok(b) => b,
            Err(_) => unreachable!("the vector has the table's length"),
        };
    // Dimension 0: van der Corput, v_j = 2^-(j+1).
    let mut j = 0;
    while j < 32 {
        out[j] = 1u32 << (31 - j);
        j += 1;
    }
    let data = DIRECTION_NUMBERS;
    let mut pos = 0usize;
    skip_line(data, &mut pos); // "d s a m_i"
    let mut dim = 1usize;
    while dim < N_SOBOL_DIMENSIONS {
        let d = match next_number(data, &mut pos) {
            Some(d) => d,
            None => panic!("direction numbers: missing line"),
        };
        if d as usize != dim + 1 {
            panic!("direction numbers: lines out of order");
        }
        let s = match next_number(data, &mut pos) {
            Some(s) => s as usize,
            None => panic!("direction numbers: missing degree"),
        };
        let a = match next_number(data, &mut pos) {
            Some(a) => a,
            None => panic!("direction numbers: missing polynomial"),
        };
        if s == 0 || s > 20 {
            panic!("direction numbers: bad degree");
        }
        let mut m = [0u64; L];
        let mut i = 0;
        while i < s {
            m[i] = match next_number(data, &mut pos) {
                Some(v) => v,
                None => panic!("direction numbers: too few m_i"),
            };
            if m[i] % 2 == 0 || m[i] >= (1u64 << (i + 1)) {
                panic!("direction numbers: m_i must be odd and below 2^i");
            }
            i += 1;
        }
        if next_number(data, &mut pos).is_some() {
            panic!("direction numbers: too many m_i");
        }
        skip_line(data, &mut pos);
        // Bratley–Fox recurrence for the remaining direction numbers.
        let mut j = s;
        while j < L {
            let mut v = m[j - s] ^ (m[j - s] << s);
            let mut k = 1;
            while k < s {
                if (a >> (s - 1 - k)) & 1 != 0 {
                    v ^= m[j - k] << k;
                }
                k += 1;
            }
            m[j] = v;
            j += 1;
        }
        // Column j as a 52-bit fraction, then its top 32 bits.
        let mut j = 0;
        while j < L {
            out[dim * L + j] = ((m[j] << (L - 1 - j)) >> (L - 32)) as u32;
            j += 1;
        }
        dim += 1;
    }
    out
}

const fn build_vdc_matrices() -> (VdcTable, VdcTable) {
    let c1 = {
        // Dimension 1: the Pascal matrix mod 2, C(c, r) odd iff r & c == r
        // (the tests check it against the direction numbers).
        let mut c = [0u32; SOBOL_MATRIX_SIZE];
        let mut j = 0;
        while j < SOBOL_MATRIX_SIZE {
            let mut r = 0;
            while r < 32 {
                if r & j == r {
                    c[j] |= 1u32 << (31 - r);
                }
                r += 1;
            }
            j += 1;
        }
        c
    };
    let mut fwd = [[0u64; SOBOL_MATRIX_SIZE]; MAX_VDC_LOG2_RESOLUTION];
    let mut inv = [[0u64; SOBOL_MATRIX_SIZE]; MAX_VDC_LOG2_RESOLUTION];
    let mut m = 1usize;
    while m <= MAX_VDC_LOG2_RESOLUTION {
        let n = 2 * m;
        // Column c of the map from the low 2m index bits to the packed cell:
        // x takes index bits 0..m reversed (van der Corput), y the top m bits
        // of dimension 1's column c.
        let mut cols = [0u64; SOBOL_MATRIX_SIZE];
        let mut c = 0;
        while c < n {
            let x = if c < m { 1u64 << (m - 1 - c) } else { 0 };
            let y = (c1[c] >> (32 - m)) as u64;
            cols[c] = (x << m) | y;
            c += 1;
        }
        // Gauss–Jordan over GF(2): rows[r] has bit c set when column c has
        // bit r; aug[r] records which cell bits make up row r.
        let mut rows = [0u64; SOBOL_MATRIX_SIZE];
        let mut aug = [0u64; SOBOL_MATRIX_SIZE];
        let mut r = 0;
        while r < n {
            let mut c = 0;
            while c < n {
                rows[r] |= ((cols[c] >> r) & 1) << c;
                c += 1;
            }
            aug[r] = 1u64 << r;
            r += 1;
        }
        let mut c = 0;
        while c < n {
            let mut piv = c;
            while piv < n && (rows[piv] >> c) & 1 == 0 {
                piv += 1;
            }
            if piv == n {
                panic!("Sobol' (0,2) map is singular");
            }
            let (tr, ta) = (rows[c], aug[c]);
            rows[c] = rows[piv];
            aug[c] = aug[piv];
            rows[piv] = tr;
            aug[piv] = ta;
            let mut i = 0;
            while i < n {
                if i != c && (rows[i] >> c) & 1 != 0 {
                    rows[i] ^= rows[c];
                    aug[i] ^= aug[c];
                }
                i += 1;
            }
            c += 1;
        }
        // Now index bit c = parity of (cell & aug[c]); transpose into
        // per-cell-bit columns.
        let mut c = 0;
        while c < n {
            let mut r = 0;
            while r < n {
                if (aug[c] >> r) & 1 != 0 {
                    inv[m - 1][r] |= 1u64 << c;
                }
                r += 1;
            }
            c += 1;
        }
        let mut c = 0;
        while c + n < SOBOL_MATRIX_SIZE {
            fwd[m - 1][c] = (c1[n + c] >> (32 - m)) as u64;
            c += 1;
        }
        m += 1;
    }
    (fwd, inv)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Dimension 1 of every Sobol' construction is the Pascal matrix mod 2
    /// (its direction numbers are all m_j = 1 with polynomial x + 1): entry
    /// (r, c) is C(c, r) mod 2, i.e. set when r & c == r (Lucas).
    #[test]
    fn dimension_one_is_pascal_mod_2() {
        for c in 0..32usize {
            let mut col = 0u32;
            for r in 0..32usize {
                if r & c == r {
                    col |= 1 << (31 - r);
                }
            }
            assert_eq!(
                sobol_matrices_32()[SOBOL_MATRIX_SIZE + c],
                col,
                "column {c}"
            );
        }
    }

    /// Every generator matrix is triangular with a unit diagonal (m_j odd):
    /// column j has its lowest set bit at 31 - j (row j), nothing below.
    #[test]
    fn columns_have_unit_leading_bits() {
        for d in 0..N_SOBOL_DIMENSIONS {
            for j in 0..32 {
                let col = sobol_matrices_32()[d * SOBOL_MATRIX_SIZE + j];
                assert_eq!(
                    col.trailing_zeros(),
                    31 - j as u32,
                    "dimension {d} column {j}"
                );
            }
        }
    }

    /// The inverse tables undo the forward map of the low 2m bits.
    #[test]
    fn vdc_inverse_inverts() {
        let c1 = &sobol_matrices_32()[SOBOL_MATRIX_SIZE..2 * SOBOL_MATRIX_SIZE];
        for m in 1..=MAX_VDC_LOG2_RESOLUTION {
            for low in [1u64, 2, 3, 5, 0x1234567, (1u64 << (2 * m)) - 1] {
                let low = low & ((1u64 << (2 * m)) - 1);
                let x = (low & ((1 << m) - 1)).reverse_bits() >> (64 - m);
                let mut v = 0u32;
                for (c, col) in c1.iter().enumerate().take(2 * m) {
                    if (low >> c) & 1 != 0 {
                        v ^= col;
                    }
                }
                let cell = (x << m) | (v >> (32 - m)) as u64;
                let mut back = 0u64;
                for r in 0..2 * m {
                    if (cell >> r) & 1 != 0 {
                        back ^= vdc_sobol_matrices_inv()[m - 1][r];
                    }
                }
                assert_eq!(back, low, "m = {m}");
            }
        }
    }
}
