//! Float printing as pbrt-v4 does it (spec §1.8).
//!
//! pbrt-v4's `StringPrintf`/`Printf` print a `float` or `double` given to a
//! bare `%f` or `%s` through double-conversion's `ToShortestSingle` /
//! `ToShortest` (`util/print.cpp`, `detail::FloatToString` and
//! `DoubleToString`), with a converter built as
//! `DoubleToStringConverter(NO_FLAGS, "Inf", "NaN", 'e', -6, 9, 5, 5)`.
//! What that means, from double-conversion's documented rules
//! (`double-to-string.h`, `ToShortestIeeeNumber`):
//!
//! * the digits are the shortest decimal string that reads back to the same
//!   value (as a single for `float`), the closest one when several are
//!   equally short;
//! * with `x = d.ddd × 10^e`, the number is written in plain decimal notation
//!   when `-6 <= e < 9` (`decimal_in_shortest_low`/`_high`), padded with
//!   zeros, and with no trailing decimal point (`NO_FLAGS`): `1`, `0.5`,
//!   `0.000001`, `123456790`;
//! * otherwise in exponential notation with a bare exponent (no `+`, no
//!   leading zeros, `min_exponent_width` 0): `1e-7`, `1.5e9`, `3.4028235e38`;
//! * the sign is printed whenever the sign bit is set (`UNIQUE_ZERO` is not
//!   given), so negative zero prints as `-0`;
//! * infinities print as `Inf` / `-Inf`, and any NaN as `NaN` (no sign).
//!
//! Rust's `{:e}` formatting of a float (no precision given) produces the
//! shortest round-trip digits, closest to the value. The one difference is
//! an exact tie between two equally short, equally close digit strings
//! (the value lies exactly halfway, e.g. the float 1.00390625 between
//! 1.0039062 and 1.0039063): double-conversion's bignum fallback then picks
//! the one whose last digit is even, Rust the upper one. `shortest`
//! detects ties exactly and applies double-conversion's rule; the result
//! was checked against double-conversion 3.2 for all 2^32 single-precision
//! bit patterns.

use std::fmt::Write as _;

/// `x` as pbrt-v4 prints a `Float` (single precision) with `%f` or `%s`.
pub fn format_float(x: f32) -> String {
    let mut s = String::with_capacity(16);
    push_float(&mut s, x);
    s
}

/// `x` as pbrt-v4 prints a `double` with `%f` or `%s`.
pub fn format_double(x: f64) -> String {
    let mut s = String::with_capacity(24);
    push_double(&mut s, x);
    s
}

/// Appends [`format_float`]'s text to `out` without allocating.
pub fn push_float(out: &mut String, x: f32) {
    if x.is_nan() {
        out.push_str("NaN");
        return;
    }
    if x.is_infinite() {
        out.push_str(if x < 0.0 { "-Inf" } else { "Inf" });
        return;
    }
    let a = x.abs();
    // a = mantissa × 2^exp2 exactly.
    let bits = a.to_bits();
    let (biased, frac) = ((bits >> 23) as i32, (bits & 0x7f_ffff) as u64);
    let (mantissa, exp2) = if biased == 0 { (frac, -149) } else { (frac | 0x80_0000, biased - 150) };
    let mut sci = NumBuf::new();
    let _ = write!(sci, "{:e}", a);
    let digits = shortest(sci.as_str(), mantissa, exp2, |cand| cand.parse::<f32>().ok() == Some(a));
    layout(out, x.is_sign_negative(), &digits);
}

/// Appends [`format_double`]'s text to `out` without allocating.
pub fn push_double(out: &mut String, x: f64) {
    if x.is_nan() {
        out.push_str("NaN");
        return;
    }
    if x.is_infinite() {
        out.push_str(if x < 0.0 { "-Inf" } else { "Inf" });
        return;
    }
    let a = x.abs();
    let bits = a.to_bits();
    let (biased, frac) = ((bits >> 52) as i32, bits & 0xf_ffff_ffff_ffff);
    let (mantissa, exp2) = if biased == 0 { (frac, -1074) } else { (frac | 1 << 52, biased - 1075) };
    let mut sci = NumBuf::new();
    let _ = write!(sci, "{:e}", a);
    let digits = shortest(sci.as_str(), mantissa, exp2, |cand| cand.parse::<f64>().ok() == Some(a));
    layout(out, x.is_sign_negative(), &digits);
}

/// A fixed-size text buffer for one number's `{:e}` text (at most 17
/// digits, a point, `e`, a sign and 3 exponent digits).
struct NumBuf {
    bytes: [u8; 40],
    len: usize,
}

impl NumBuf {
    fn new() -> NumBuf {
        NumBuf { bytes: [0; 40], len: 0 }
    }
    fn as_str(&self) -> &str {
        std::str::from_utf8(&self.bytes[..self.len]).unwrap_or("0e0")
    }
}

impl std::fmt::Write for NumBuf {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        let end = self.len + s.len();
        if end > self.bytes.len() {
            return Err(std::fmt::Error);
        }
        self.bytes[self.len..end].copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

/// Significant decimal digits (no trailing zeros, at least one) and the
/// decimal exponent of the first.
struct Digits {
    d: [u8; 24],
    n: usize,
    exp: i32,
}

impl Digits {
    fn as_bytes(&self) -> &[u8] {
        &self.d[..self.n]
    }
    fn value(&self) -> u64 {
        self.as_bytes().iter().fold(0u64, |v, &c| v * 10 + (c - b'0') as u64)
    }
    fn from_integer(mut m: u64, last_exp: i32) -> Digits {
        let mut out = Digits { d: [b'0'; 24], n: 0, exp: last_exp };
        while m > 0 && m % 10 == 0 {
            m /= 10;
            out.exp += 1;
        }
        let mut tmp = [0u8; 24];
        let mut k = 0;
        while m > 0 && k < tmp.len() {
            tmp[k] = b'0' + (m % 10) as u8;
            m /= 10;
            k += 1;
        }
        if k == 0 {
            out.n = 1;
            return out;
        }
        for i in 0..k {
            out.d[i] = tmp[k - 1 - i];
        }
        out.n = k;
        out.exp += k as i32 - 1;
        out
    }
}

/// Splits Rust's `{:e}` text (`d[.ddd]e[-]n`).
fn split_sci(sci: &str) -> Digits {
    let (mantissa, exp_text) = sci.split_once('e').unwrap_or((sci, "0"));
    let mut out = Digits { d: [b'0'; 24], n: 0, exp: exp_text.parse().unwrap_or(0) };
    for c in mantissa.bytes().filter(u8::is_ascii_digit) {
        if out.n < out.d.len() {
            out.d[out.n] = c;
            out.n += 1;
        }
    }
    while out.n > 1 && out.d[out.n - 1] == b'0' {
        out.n -= 1;
    }
    if out.n == 0 {
        out.n = 1;
    }
    out
}

/// Whether `c × 10^k` equals `m × 2^e` exactly, for `c` ending in the
/// digit 5 (so `c × 10^k` is an integer exactly when `k >= 0`). Sizes that
/// do not fit the integer arithmetic cannot be equal here: such values
/// have more significant decimal digits than `c`.
fn decimal_equals_binary(c: u64, k: i32, m: u64, e: i32) -> bool {
    if m == 0 {
        return false;
    }
    // Make the binary mantissa odd.
    let tz = m.trailing_zeros() as i32;
    let (m, e) = (m >> tz, e + tz);
    if e >= 0 {
        // An integer; c × 10^k must be one too.
        if k < 0 {
            return false;
        }
        let lhs = 10u128.checked_pow(k as u32).and_then(|p| p.checked_mul(c as u128));
        let rhs = if e < 64 { Some((m as u128) << e) } else { None };
        matches!((lhs, rhs), (Some(l), Some(r)) if l == r)
    } else {
        // m / 2^-e has exactly -e digits after the point (m odd), and so
        // does c × 10^k (c not a multiple of 10): they must agree, and then
        // c = m × 5^-e.
        if k != e {
            return false;
        }
        let p = 5u128.checked_pow((-e) as u32).and_then(|p| p.checked_mul(m as u128));
        p == Some(c as u128)
    }
}

/// The shortest digits of a finite, non-negative value `mantissa × 2^exp2`,
/// with double-conversion's choice between two equally short candidates
/// when the value lies exactly halfway between them: the one whose last
/// digit is even. `sci` is Rust's shortest `{:e}` text of the value,
/// `round_trips` says whether a candidate text reads back as the value.
fn shortest(sci: &str, mantissa: u64, exp2: i32, round_trips: impl Fn(&str) -> bool) -> Digits {
    let digits = split_sci(sci);
    let last = digits.as_bytes()[digits.n - 1];
    if digits.n > 18 || (last - b'0') % 2 == 0 {
        // Zero, or already the even candidate of any tie.
        return digits;
    }
    let m = digits.value();
    // The digits stand for m × 10^q; the midpoints to the neighbouring
    // candidates are (10m ± 5) × 10^(q-1).
    let q = digits.exp - (digits.n as i32 - 1);
    for (mid, other) in [(m * 10 - 5, m - 1), (m * 10 + 5, m + 1)] {
        if decimal_equals_binary(mid, q - 1, mantissa, exp2) && round_trips(&format!("{}e{}", other, q)) {
            return Digits::from_integer(other, q);
        }
    }
    digits
}

/// ASCII digits as text.
fn text(b: &[u8]) -> &str {
    std::str::from_utf8(b).unwrap_or("")
}

/// Lays out the significant digits following double-conversion's
/// `CreateDecimalRepresentation` / `CreateExponentialRepresentation` for the
/// converter pbrt-v4 builds.
fn layout(s: &mut String, negative: bool, digits: &Digits) {
    let d = digits.as_bytes();
    let exponent = digits.exp;
    if negative {
        s.push('-');
    }
    if (-6..9).contains(&exponent) {
        // Position of the decimal point relative to the first digit.
        let point = exponent + 1;
        let n = d.len() as i32;
        if point <= 0 {
            s.push_str("0.");
            for _ in 0..(-point) {
                s.push('0');
            }
            s.push_str(text(d));
        } else if point >= n {
            s.push_str(text(d));
            for _ in 0..(point - n) {
                s.push('0');
            }
        } else {
            let (int_part, frac_part) = d.split_at(point as usize);
            s.push_str(text(int_part));
            s.push('.');
            s.push_str(text(frac_part));
        }
    } else {
        s.push_str(text(&d[..1]));
        if d.len() > 1 {
            s.push('.');
            s.push_str(text(&d[1..]));
        }
        s.push('e');
        let _ = write!(s, "{}", exponent);
    }
}

/// C's `printf("%*.*g", width, precision, v)` for a `double` (C11
/// §7.21.6.1, as glibc prints it), for output pbrt-v4 makes with plain
/// `printf` (`imgtool info`'s statistics use `%12g`, its MSE `%g`).
///
/// With P the precision (6 when `None`, 1 when 0) and X the decimal
/// exponent of `v` rounded to P significant digits: `%.(P−1−X)f` when
/// `P > X ≥ −4`, else `%.(P−1)e` with a signed exponent of at least two
/// digits; then trailing zeros of the fraction are removed, and the point
/// with them. Infinities print as `inf`/`-inf`, NaN as `nan`, or `-nan`
/// when its sign bit is set, as glibc does. The result is right-aligned
/// in `width` columns. Rounding is exact (ties to even), like glibc's.
pub fn printf_g(v: f64, width: usize, precision: Option<usize>) -> String {
    let body = g_body(v, precision.unwrap_or(6).max(1));
    format!("{:>width$}", body, width = width)
}

/// C's `printf("%.*f", precision, v)` for a `double`: Rust's fixed
/// formatting rounds exactly as glibc does; only the spelling of
/// infinities and NaN differs, and that is C's here.
pub fn printf_f(v: f64, precision: usize) -> String {
    if let Some(s) = non_finite_c(v) {
        return s.to_string();
    }
    format!("{:.*}", precision, v)
}

fn non_finite_c(v: f64) -> Option<&'static str> {
    if v.is_nan() {
        Some(if v.is_sign_negative() { "-nan" } else { "nan" })
    } else if v.is_infinite() {
        Some(if v < 0.0 { "-inf" } else { "inf" })
    } else {
        None
    }
}

fn g_body(v: f64, p: usize) -> String {
    if let Some(s) = non_finite_c(v) {
        return s.to_string();
    }
    // The exponent after rounding to p significant digits.
    let e_form = format!("{:.*e}", p - 1, v);
    let (mantissa, exp) = e_form.split_once('e').unwrap_or((e_form.as_str(), "0"));
    let x: i64 = exp.parse().unwrap_or(0);
    if (x < p as i64) && x >= -4 {
        let f = format!("{:.*}", (p as i64 - 1 - x) as usize, v);
        strip_fraction_zeros(&f).to_string()
    } else {
        let m = strip_fraction_zeros(mantissa);
        let sign = if x < 0 { '-' } else { '+' };
        format!("{}e{}{:02}", m, sign, x.unsigned_abs())
    }
}

fn strip_fraction_zeros(s: &str) -> &str {
    if !s.contains('.') {
        return s;
    }
    s.trim_end_matches('0').trim_end_matches('.')
}

#[cfg(test)]
mod printf_tests {
    use super::*;

    #[test]
    #[allow(clippy::approx_constant)] // printf test values, not an approximation of pi
    fn g_matches_c() {
        // Expected strings are C's (C11 7.21.6.1 rules, as printed by glibc).
        let cases: &[(f64, &str)] = &[
            (0.0, "0"),
            (-0.0, "-0"),
            (1.0, "1"),
            (0.5, "0.5"),
            (100.0, "100"),
            (123456.0, "123456"),
            (1234567.0, "1.23457e+06"),
            (999999.5, "1e+06"),
            (0.0001, "0.0001"),
            (0.00001, "1e-05"),
            (0.000123456789, "0.000123457"),
            (1e100, "1e+100"),
            (1.5e-300, "1.5e-300"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
            (3.14159265, "3.14159"),
            (-2.5, "-2.5"),
            (0.1f32 as f64, "0.1"),
            (1e-5 * 9.999995, "0.0001"),
        ];
        for &(v, want) in cases {
            assert_eq!(printf_g(v, 0, None), want, "{v:e}");
        }
        assert_eq!(printf_g(0.25, 12, None), "        0.25");
        assert_eq!(printf_g(f64::NAN, 12, None).trim_start(), "nan");
        assert_eq!(printf_g(-f64::NAN, 0, None), "-nan");
        assert_eq!(printf_g(2.5, 0, Some(1)), "2");
        assert_eq!(printf_g(3.5, 0, Some(0)), "4");
        assert_eq!(printf_g(123.456, 0, Some(9)), "123.456");
        assert_eq!(printf_f(1.005, 2), "1.00");
        assert_eq!(printf_f(2.0, 2), "2.00");
        assert_eq!(printf_f(f64::INFINITY, 2), "inf");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Expected strings worked out by hand from double-conversion's rules
    /// for the converter `(NO_FLAGS, "Inf", "NaN", 'e', -6, 9, 5, 5)`.
    #[test]
    fn documented_layouts() {
        let cases: &[(f32, &str)] = &[
            (0.0, "0"),
            (-0.0, "-0"),
            (1.0, "1"),
            (-1.0, "-1"),
            (0.5, "0.5"),
            (1.5, "1.5"),
            (-8.125, "-8.125"),
            (0.1, "0.1"),
            (100.0, "100"),
            (1e-6, "0.000001"),
            (1.5e-6, "0.0000015"),
            (1e-7, "1e-7"),
            (1.25e-7, "1.25e-7"),
            (123456.0, "123456"),
            (1e8, "100000000"),
            (123456790.0, "123456790"),
            (1e9, "1e9"),
            (1.5e10, "1.5e10"),
            (f32::MAX, "3.4028235e38"),
            (f32::MIN_POSITIVE, "1.1754944e-38"),
            (1e-45, "1e-45"), // smallest subnormal
            (f32::INFINITY, "Inf"),
            (f32::NEG_INFINITY, "-Inf"),
            (f32::NAN, "NaN"),
            (-f32::NAN, "NaN"),
            (0.3, "0.3"),
            // Exactly halfway between two shortest candidates: the even one.
            // (1 + 2^-8 = 1.00390625 and 1 + 5·2^-8 = 1.01953125.)
            (f32::from_bits(0x3f80_8000), "1.0039062"),
            (f32::from_bits(0x3f82_8000), "1.0195312"),
            (16777216.0, "16777216"),
            (3.25, "3.25"),
            (f32::from_bits(0x4049_0fdb), "3.1415927"),
        ];
        for &(x, want) in cases {
            assert_eq!(format_float(x), want, "formatting {:?} (bits {:#x})", x, x.to_bits());
        }
    }

    #[test]
    fn double_layouts() {
        assert_eq!(format_double(0.1), "0.1");
        assert_eq!(format_double(1e-7), "1e-7");
        assert_eq!(format_double(1e9), "1e9");
        assert_eq!(format_double(999999999.0), "999999999");
        assert_eq!(format_double(0.1f32 as f64), "0.10000000149011612");
        assert_eq!(format_double(-0.0), "-0");
        assert_eq!(format_double(f64::MAX), "1.7976931348623157e308");
        assert_eq!(format_double(18014398509481988.0), "1.8014398509481988e16");
    }

    fn round_trips(x: f32) {
        let s = format_float(x);
        let back: f32 = match s.as_str() {
            "Inf" => f32::INFINITY,
            "-Inf" => f32::NEG_INFINITY,
            _ => s.parse().unwrap_or_else(|_| panic!("{:?} does not parse", s)),
        };
        if x.is_nan() {
            assert_eq!(s, "NaN");
        } else {
            assert_eq!(back.to_bits(), x.to_bits(), "{:?} printed as {:?}", x, s);
        }
    }

    #[test]
    fn round_trip_edges() {
        for bits in [
            0u32,
            0x8000_0000,
            1,
            0x8000_0001,
            0x007f_ffff,
            0x0080_0000,
            0x7f7f_ffff,
            0xff7f_ffff,
            0x7f80_0000,
            0xff80_0000,
            0x3f80_0000,
            0x3f80_0001,
            0x3f7f_ffff,
            0x4b80_0000,
        ] {
            round_trips(f32::from_bits(bits));
        }
        // Every power of ten and its neighbours, across the layout switch points.
        for e in -45..=38 {
            let x: f32 = format!("1e{}", e).parse().unwrap();
            for b in [x.to_bits().wrapping_sub(1), x.to_bits(), x.to_bits() + 1] {
                round_trips(f32::from_bits(b));
            }
        }
    }

    #[test]
    fn round_trip_random_bits() {
        // xorshift64*, fixed seed: a few million bit patterns.
        let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
        for _ in 0..3_000_000 {
            state ^= state >> 12;
            state ^= state << 25;
            state ^= state >> 27;
            let bits = (state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 32) as u32;
            round_trips(f32::from_bits(bits));
        }
    }

    #[test]
    fn shortest_digits() {
        // No shorter string reads back to the same float: dropping the last
        // significant digit (rounding either way) must change the value.
        let mut state: u64 = 12345;
        for _ in 0..200_000 {
            state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let x = f32::from_bits((state >> 32) as u32);
            if !x.is_finite() || x == 0.0 {
                continue;
            }
            let sci = format!("{:e}", x.abs());
            let (m, e) = sci.split_once('e').unwrap();
            let digits: String = m.chars().filter(|c| *c != '.').collect();
            if digits.len() < 2 {
                continue;
            }
            let e: i32 = e.parse().unwrap();
            let head: u64 = digits[..digits.len() - 1].parse().unwrap();
            for cand in [head, head + 1] {
                let text = format!("{}e{}", cand, e - (digits.len() as i32 - 2));
                let y: f32 = text.parse().unwrap();
                assert_ne!(y, x.abs(), "{} is shorter than {} for {:?}", text, sci, x);
            }
        }
    }
}
