//! The PSD reader (issue 4, spec §4: pbrt-v4 reads PSD through
//! `stbi_load`). PSD files are built here byte by byte from Adobe's
//! description of the format (header, colour mode data, image resources,
//! layer and mask information, raw or PackBits image data), from known
//! pixel arrays; the reader must give back those pixels under stb_image's
//! rules (16-bit → high byte; colour mode RGB → R,G,B with missing channels
//! 0; extra channels ignored; a fourth channel un-mattes from white). The
//! same kinds of files are checked against Pillow in
//! `tests/python/test_psd.py`, which validates the writer's layout with an
//! independent reader. Truncated, bit-flipped and hostile files must give
//! an error naming the file, never a panic.

mod common;

use std::panic::{self, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use pbrt::color::ColorEncoding;
use pbrt::image::io::{decode, read_reporting};
use pbrt::image::{ImageMetadata, PixelFormat};
use pbrt::util::error::Reporter;

/// A deterministic generator for test data (SplitMix64).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
}

/// What goes into a test file: `planes[c][y * w + x]` are the samples of
/// channel `c` (only the low `depth` bits are used).
struct Psd {
    mode: u16,
    depth: u16,
    w: u32,
    h: u32,
    planes: Vec<Vec<u16>>,
    rle: bool,
    /// Non-empty colour mode data, image resources and layer sections.
    extras: bool,
}

const RGB: u16 = 3;
const GREY: u16 = 1;

/// Planes of samples with flat stretches (so PackBits makes runs) among
/// random values; `max` is the largest sample.
fn planes(n_channels: usize, w: u32, h: u32, max: u16, seed: u64) -> Vec<Vec<u16>> {
    let mut rng = Rng(seed);
    (0..n_channels)
        .map(|c| {
            (0..w * h)
                .map(|i| {
                    let (x, y) = (i % w, i / w);
                    if (x / 9 + y + c as u32) % 3 == 0 {
                        (max as u64 * (y as u64 + 1) / (h as u64 + 1)) as u16
                    } else {
                        (rng.next() % (max as u64 + 1)) as u16
                    }
                })
                .collect()
        })
        .collect()
}

fn be16(out: &mut Vec<u8>, v: u16) {
    out.extend_from_slice(&v.to_be_bytes());
}

fn be32(out: &mut Vec<u8>, v: u32) {
    out.extend_from_slice(&v.to_be_bytes());
}

/// A section: its 4-byte length, then its bytes.
fn section(out: &mut Vec<u8>, body: &[u8]) {
    be32(out, body.len() as u32);
    out.extend_from_slice(body);
}

/// Two image resource blocks ("8BIM", id, padded Pascal name, padded data).
fn resources() -> Vec<u8> {
    let mut r = Vec::new();
    r.extend_from_slice(b"8BIM");
    be16(&mut r, 1005);
    r.extend_from_slice(&[0, 0]); // empty name, padded to even
    be32(&mut r, 16);
    r.extend_from_slice(&[0, 72, 0, 0, 0, 1, 0, 1, 0, 72, 0, 0, 0, 1, 0, 1]);
    r.extend_from_slice(b"8BIM");
    be16(&mut r, 1000);
    r.extend_from_slice(&[2, b'a', b'b', 0]); // name "ab", padded
    be32(&mut r, 5);
    r.extend_from_slice(&[9, 8, 7, 6, 5, 0]); // odd data, padded
    r
}

/// Layer and mask information: layer info of zero layers, an empty global
/// mask, and trailing bytes that look like pixel data.
fn layers() -> Vec<u8> {
    let mut l = Vec::new();
    section(&mut l, &[0, 0, 0, 0]);
    section(&mut l, &[]);
    l.extend_from_slice(&[0x55; 8]);
    l
}

/// PackBits, row by row as Photoshop writes it: a run of 2 to 128 equal
/// bytes becomes (257 − n, byte), anything else literals of up to 128.
fn packbits(row: &[u8], out: &mut Vec<u8>) {
    let mut i = 0;
    while i < row.len() {
        let mut run = 1;
        while i + run < row.len() && row[i + run] == row[i] && run < 128 {
            run += 1;
        }
        if run >= 2 {
            out.push((257 - run) as u8);
            out.push(row[i]);
            i += run;
            continue;
        }
        let start = i;
        i += 1;
        while i < row.len() && i - start < 128 && !(i + 1 < row.len() && row[i] == row[i + 1]) {
            i += 1;
        }
        out.push((i - start - 1) as u8);
        out.extend_from_slice(&row[start..i]);
    }
}

impl Psd {
    fn rgb(n_channels: usize, w: u32, h: u32, depth: u16, rle: bool, seed: u64) -> Psd {
        let max = if depth == 16 { u16::MAX } else { 255 };
        Psd {
            mode: RGB,
            depth,
            w,
            h,
            planes: planes(n_channels, w, h, max, seed),
            rle,
            extras: true,
        }
    }

    /// The bytes of one row of one channel, big-endian for 16 bits.
    fn row(&self, c: usize, y: u32) -> Vec<u8> {
        let row = &self.planes[c][(y * self.w) as usize..((y + 1) * self.w) as usize];
        if self.depth == 16 {
            row.iter().flat_map(|v| v.to_be_bytes()).collect()
        } else {
            row.iter().map(|&v| v as u8).collect()
        }
    }

    fn bytes(&self) -> Vec<u8> {
        let mut out = b"8BPS".to_vec();
        be16(&mut out, 1);
        out.extend_from_slice(&[0; 6]);
        be16(&mut out, self.planes.len() as u16);
        be32(&mut out, self.h);
        be32(&mut out, self.w);
        be16(&mut out, self.depth);
        be16(&mut out, self.mode);
        let (mode_data, res, lay) = if self.extras {
            (vec![1u8; 12], resources(), layers())
        } else {
            (Vec::new(), Vec::new(), Vec::new())
        };
        section(&mut out, &mode_data);
        section(&mut out, &res);
        section(&mut out, &lay);
        be16(&mut out, self.rle as u16);
        let rows = (0..self.planes.len()).flat_map(|c| (0..self.h).map(move |y| (c, y)));
        if self.rle {
            let packed: Vec<Vec<u8>> = rows
                .map(|(c, y)| {
                    let mut p = Vec::new();
                    packbits(&self.row(c, y), &mut p);
                    p
                })
                .collect();
            for p in &packed {
                be16(&mut out, p.len() as u16);
            }
            packed.iter().for_each(|p| out.extend_from_slice(p));
        } else {
            rows.for_each(|(c, y)| out.extend_from_slice(&self.row(c, y)));
        }
        out
    }

    /// stb_image's 8-bit value of a sample.
    fn sample8(&self, c: usize, i: usize) -> u8 {
        let v = self.planes[c][i];
        if self.depth == 16 {
            (v >> 8) as u8
        } else {
            v as u8
        }
    }

    /// What pbrt-v4 gets from `stbi_load` for an RGB-mode file whose alpha,
    /// if any, is 0 or 255 (no matte to remove): R,G,B with missing
    /// channels 0.
    fn expected_rgb(&self) -> Vec<u8> {
        let n = (self.w * self.h) as usize;
        (0..n)
            .flat_map(|i| (0..3).map(move |c| (c, i)))
            .map(|(c, i)| if c < self.planes.len() { self.sample8(c, i) } else { 0 })
            .collect()
    }
}

fn decode_ok(bytes: &[u8], name: &str) -> (Vec<String>, Vec<u8>, [usize; 2]) {
    let r = decode(bytes, Path::new(name), None, &mut Reporter::silent()).unwrap_or_else(|e| panic!("{name}: {e}"));
    assert_eq!(r.image.format(), PixelFormat::U256, "{name}");
    assert_eq!(r.image.encoding(), ColorEncoding::Srgb, "{name}");
    assert_eq!(r.metadata, ImageMetadata::default(), "{name}");
    let names = r.image.channel_names().iter().map(|s| s.to_string()).collect();
    (names, r.image.u8_data().to_vec(), [r.image.width(), r.image.height()])
}

fn decode_err(bytes: &[u8], name: &str) -> String {
    let e = decode(bytes, Path::new(name), None, &mut Reporter::silent())
        .err()
        .unwrap_or_else(|| panic!("{name} decoded without error"))
        .to_string();
    assert!(e.starts_with(name), "error does not name the file: {e}");
    e
}

/// Alpha samples of 0 or 255 only, so that no matte is removed.
fn binary_alpha(psd: &mut Psd) {
    let full = if psd.depth == 16 { u16::MAX } else { 255 };
    let alpha = &mut psd.planes[3];
    for (i, a) in alpha.iter_mut().enumerate() {
        *a = if i % 5 == 0 { 0 } else { full };
    }
}

#[test]
fn rgb_files_raw_and_packbits_8_and_16_bit_give_their_pixels() {
    for depth in [8, 16] {
        for rle in [false, true] {
            for n_channels in [1, 2, 3, 4, 5] {
                for extras in [false, true] {
                    let mut psd = Psd::rgb(n_channels, 13, 7, depth, rle, 100 + n_channels as u64);
                    psd.extras = extras;
                    if n_channels >= 4 {
                        binary_alpha(&mut psd);
                    }
                    let what = format!("{n_channels}ch-{depth}bit-rle{rle}-extras{extras}.psd");
                    let (names, px, res) = decode_ok(&psd.bytes(), &what);
                    assert_eq!(names, ["R", "G", "B"], "{what}");
                    assert_eq!(res, [13, 7], "{what}");
                    assert_eq!(px, psd.expected_rgb(), "{what}");
                }
            }
        }
    }
}

#[test]
fn long_runs_span_several_packets_and_no_op_packets_are_skipped() {
    // Rows of 300 samples: runs longer than 128 and literal stretches
    // longer than 128 need several packets each.
    let w = 300;
    let mut psd = Psd::rgb(3, w, 3, 8, true, 7);
    let mut rng = Rng(9);
    for plane in &mut psd.planes {
        for (i, v) in plane.iter_mut().enumerate() {
            let x = i as u32 % w;
            *v = if x < 200 { 77 } else { (rng.next() % 256) as u16 };
        }
    }
    let bytes = psd.bytes();
    assert_eq!(decode_ok(&bytes, "runs.psd").1, psd.expected_rgb());
    // A no-op header byte (128) before the first packet of each channel:
    // the decoder skips it (the row byte counts, which it ignores as
    // stb_image does, are not updated).
    let data = bytes.len() - packed_len(&psd);
    let mut with_noop = bytes[..data].to_vec();
    let mut rest = &bytes[data..];
    for c in 0..3 {
        let plane_len = (0..psd.h).map(|y| packed_row_len(&psd, c, y)).sum::<usize>();
        with_noop.push(128);
        with_noop.extend_from_slice(&rest[..plane_len]);
        rest = &rest[plane_len..];
    }
    assert_eq!(decode_ok(&with_noop, "noop.psd").1, psd.expected_rgb());
}

fn packed_row_len(psd: &Psd, c: usize, y: u32) -> usize {
    let mut p = Vec::new();
    packbits(&psd.row(c, y), &mut p);
    p.len()
}

/// Bytes of PackBits data after the row byte-count table.
fn packed_len(psd: &Psd) -> usize {
    (0..psd.planes.len())
        .flat_map(|c| (0..psd.h).map(move |y| (c, y)))
        .map(|(c, y)| packed_row_len(psd, c, y))
        .sum()
}

#[test]
fn grayscale_files_give_one_y_channel() {
    for depth in [8, 16] {
        for rle in [false, true] {
            for n_channels in [1, 2] {
                let max = if depth == 16 { u16::MAX } else { 255 };
                let psd = Psd {
                    mode: GREY,
                    depth,
                    w: 11,
                    h: 6,
                    planes: planes(n_channels, 11, 6, max, 5),
                    rle,
                    extras: true,
                };
                let what = format!("grey{n_channels}-{depth}-{rle}.psd");
                let (names, px, res) = decode_ok(&psd.bytes(), &what);
                assert_eq!(names, ["Y"], "{what}");
                assert_eq!(res, [11, 6]);
                let want: Vec<u8> = (0..66).map(|i| psd.sample8(0, i)).collect();
                assert_eq!(px, want, "{what}");
            }
        }
    }
}

#[test]
fn partial_alpha_removes_the_white_matte() {
    // A colour C with alpha a composited over white is
    // c = C·a/255 + 255 − a; these (a, C) make c an integer and 255/a
    // exact in f32, so un-matting must give C back exactly. Alpha 0 and
    // 255 leave the colour alone. Data that cannot come from a white
    // matte (c < 255 − a) would un-matte below 0: it becomes 0.
    let cases: [(u8, u8); 7] = [(51, 100), (51, 0), (85, 99), (85, 255), (15, 34), (0, 123), (255, 45)];
    let mut planes: Vec<Vec<u16>> = vec![Vec::new(); 4];
    let mut want = Vec::new();
    for &(a, colour) in &cases {
        let c = if a == 0 || a == 255 {
            colour as u32
        } else {
            colour as u32 * a as u32 / 255 + 255 - a as u32
        };
        for (k, plane) in planes.iter_mut().take(3).enumerate() {
            plane.push(if k == 1 { 255 - a as u16 } else { c as u16 });
        }
        planes[3].push(a as u16);
        // The green channel holds 255 − a, the darkest a white matte can
        // leave: it un-mattes to 0.
        want.extend_from_slice(&[colour, 0, colour]);
    }
    // Alpha 0 and 255: the colour as stored.
    let n = cases.len();
    want[3 * (n - 2) + 1] = 255;
    want[3 * (n - 1) + 1] = 0;
    let mut psd = Psd {
        mode: RGB,
        depth: 8,
        w: n as u32,
        h: 1,
        planes,
        rle: false,
        extras: true,
    };
    assert_eq!(decode_ok(&psd.bytes(), "matte.psd").1, want);
    psd.planes[1][0] = 0;
    want[1] = 0;
    assert_eq!(decode_ok(&psd.bytes(), "below.psd").1, want, "negative results become 0");
}

#[test]
fn the_content_decides_whatever_the_extension() {
    let d = common::temp_dir("psd");
    let psd = Psd::rgb(3, 5, 4, 8, true, 3);
    for name in ["a.psd", "b.PSD", "c.texture"] {
        let path = d.join(name);
        std::fs::write(&path, psd.bytes()).unwrap();
        let r = read_reporting(&path, None, &mut Reporter::silent()).unwrap();
        assert_eq!(r.image.u8_data(), &psd.expected_rgb()[..], "{name}");
    }
    // A .psd that is not one: the usual message.
    std::fs::write(d.join("x.psd"), b"not a psd at all").unwrap();
    let e = read_reporting(&d.join("x.psd"), None, &mut Reporter::silent())
        .unwrap_err()
        .to_string();
    assert!(e.ends_with("x.psd: no support for reading images with this extension"), "{e}");
}

/// `bytes` with the big-endian `value` written at `at`.
fn patched(bytes: &[u8], at: usize, value: &[u8]) -> Vec<u8> {
    let mut b = bytes.to_vec();
    b[at..at + value.len()].copy_from_slice(value);
    b
}

#[test]
fn unsupported_and_corrupt_headers_are_errors_that_say_why() {
    let good = Psd::rgb(3, 6, 5, 8, false, 1).bytes();
    let cases: Vec<(Vec<u8>, &str)> = vec![
        (patched(&good, 4, &2u16.to_be_bytes()), "unsupported PSD version 2"),
        (patched(&good, 12, &0u16.to_be_bytes()), "channel count 0"),
        (patched(&good, 12, &57u16.to_be_bytes()), "channel count 57"),
        (patched(&good, 14, &0u32.to_be_bytes()), "empty"),
        (patched(&good, 18, &((1u32 << 24) + 1).to_be_bytes()), "larger than"),
        (patched(&good, 22, &32u16.to_be_bytes()), "bit depth 32"),
        (patched(&good, 22, &1u16.to_be_bytes()), "bit depth 1"),
        (patched(&good, 24, &4u16.to_be_bytes()), "colour mode 4 (CMYK)"),
        (patched(&good, 24, &2u16.to_be_bytes()), "colour mode 2 (indexed)"),
        // The colour mode data length runs past the end of the file.
        (patched(&good, 26, &1000u32.to_be_bytes()), "colour mode data needs 1000 bytes"),
        // Height 2^24 in a small raw file.
        (patched(&good, 14, &(1u32 << 24).to_be_bytes()), "raw image data needs"),
    ];
    for (bytes, want) in cases {
        let e = decode_err(&bytes, "bad.psd");
        assert!(e.contains(want), "{e} (wanted {want:?})");
    }
    // Compression: ZIP and unknown values.
    let at = good.len() - 6 * 5 * 3 - 2;
    for (c, want) in [(2u16, "ZIP compression (2)"), (3, "ZIP compression (3)"), (7, "unknown PSD compression 7")] {
        let e = decode_err(&patched(&good, at, &c.to_be_bytes()), "z.psd");
        assert!(e.contains(want), "{e}");
    }
}

#[test]
fn hostile_packbits_data_is_refused_before_allocating() {
    let psd = Psd::rgb(3, 6, 5, 8, true, 2);
    let good = psd.bytes();
    // 2^24 x 2^24 pixels declared: the row table does not fit.
    let big = patched(&patched(&good, 14, &(1u32 << 24).to_be_bytes()), 18, &(1u32 << 24).to_be_bytes());
    assert!(decode_err(&big, "big.psd").contains("row byte counts"));
    // Wide rows but only a handful of bytes: more than the data can hold.
    let wide = patched(&good, 18, &(1u32 << 24).to_be_bytes());
    assert!(decode_err(&wide, "wide.psd").contains("more pixel data than"));
    // A run that passes the end of a channel.
    let data = good.len() - packed_len(&psd);
    let mut overrun = good[..data].to_vec();
    overrun.extend_from_slice(&[129, 7]); // 128 copies in a 30-byte channel
    let e = decode_err(&overrun, "overrun.psd");
    assert!(e.contains("overruns a channel of 30 bytes"), "{e}");
}

/// Valid files of every kind, for the robustness tests.
fn corpus() -> Vec<(&'static str, Vec<u8>)> {
    let mut rgba16 = Psd::rgb(4, 9, 7, 16, true, 21);
    binary_alpha(&mut rgba16);
    let grey = Psd {
        mode: GREY,
        depth: 8,
        w: 10,
        h: 6,
        planes: planes(1, 10, 6, 255, 22),
        rle: true,
        extras: true,
    };
    vec![
        ("raw8.psd", Psd::rgb(3, 11, 8, 8, false, 20).bytes()),
        ("rle8.psd", Psd::rgb(4, 12, 9, 8, true, 23).bytes()),
        ("rle16.psd", rgba16.bytes()),
        ("raw16.psd", Psd::rgb(2, 7, 6, 16, false, 24).bytes()),
        ("grey.psd", grey.bytes()),
    ]
}

/// Decodes `bytes`; a panic is a test failure, an error must name the file.
fn must_not_panic(name: &str, bytes: &[u8], what: &str) -> bool {
    let r = panic::catch_unwind(AssertUnwindSafe(|| {
        decode(bytes, Path::new(name), None, &mut Reporter::silent())
    }));
    match r {
        Err(_) => {
            let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("image-psd-failures");
            let _ = std::fs::create_dir_all(&dir);
            let _ = std::fs::write(dir.join(format!("{what}-{name}")), bytes);
            panic!("decoding {name} ({what}) panicked; input saved in {}", dir.display());
        }
        Ok(Err(e)) => {
            assert!(e.to_string().starts_with(name), "error does not name the file: {e}");
            false
        }
        Ok(Ok(_)) => true,
    }
}

#[test]
fn truncation_at_every_byte_is_an_error() {
    for (name, bytes) in corpus() {
        assert!(must_not_panic(name, &bytes, "whole"), "{name} does not decode");
        // Every section and the pixel data are sized, so any cut fails.
        for cut in 0..bytes.len() {
            assert!(!must_not_panic(name, &bytes[..cut], &format!("cut{cut}")), "{name} cut at {cut} decoded");
        }
    }
}

#[test]
fn bit_flips_give_errors_or_images_never_panics() {
    let mut rng = Rng(0x5eed);
    for (name, bytes) in corpus() {
        for round in 0..600 {
            let mut b = bytes.clone();
            let flips = 1 + (rng.next() % 4) as usize;
            for _ in 0..flips {
                // Mostly the header and section lengths, sometimes anywhere.
                let span = if rng.next() % 3 == 0 { b.len() } else { b.len().min(120) };
                let i = (rng.next() % span as u64) as usize;
                b[i] ^= 1 << (rng.next() % 8);
            }
            must_not_panic(name, &b, &format!("flip{round}"));
        }
    }
}
