//! Image file I/O (issue 4 §1, spec §4): round trips of every format
//! (values, channel names, metadata), pbrt-v4's rules for each writer, the
//! blue-noise dither, and robustness: truncated and bit-flipped files of
//! every format give an error naming the file and never panic.
//!
//! Expected values come from the formats' definitions (sRGB curves, half
//! rounding, RGBE precision) or from files written by independent encoders
//! (the `image`, `exr` and `qoi` crates used directly), never from our own
//! output.
// Metadata fixtures read better set field by field.
#![allow(clippy::field_reassign_with_default)]

mod common;

use std::panic::{self, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use half::f16;
use pbrt::color::encoding::{linear_to_srgb, srgb8_to_linear, srgb_to_linear};
use pbrt::color::{ColorEncoding, RgbColorSpace};
use pbrt::image::io::{bluenoise, decode, encode, read_reporting, write_reporting};
use pbrt::image::{Image, ImageMetadata, PixelFormat, WrapMode};
use pbrt::util::bounds::Bounds2i;
use pbrt::util::error::{Reporter, Severity};
use pbrt::util::transform::Matrix4;

/// A fresh scratch folder for this test, removed when the guard is dropped.
fn tmpdir(tag: &str) -> common::TestDir {
    common::temp_dir(&format!("image-io-{tag}"))
}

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
    fn uniform(&mut self) -> f32 {
        (self.next() >> 40) as f32 / (1u64 << 24) as f32
    }
}

fn float_image(w: i32, h: i32, names: &[&str], seed: u64) -> Image {
    let mut rng = Rng(seed);
    let n = (w * h) as usize * names.len();
    let data: Vec<f32> = (0..n).map(|_| rng.uniform() * 4.0 - 1.0).collect();
    Image::from_f32(data, [w, h], names).unwrap()
}

fn write_read(image: &Image, md: &ImageMetadata, path: &Path) -> (Image, ImageMetadata, Reporter) {
    let mut rep = Reporter::silent();
    write_reporting(image, md, path, &mut rep).unwrap_or_else(|e| panic!("write {}: {e}", path.display()));
    let r = read_reporting(path, None, &mut rep).unwrap_or_else(|e| panic!("read {}: {e}", path.display()));
    (r.image, r.metadata, rep)
}

fn channel_of(image: &Image, name: &str) -> Vec<f32> {
    let c = image
        .channel_names()
        .iter()
        .position(|n| n == name)
        .unwrap_or_else(|| panic!("no channel {name}"));
    let mut v = Vec::new();
    for y in 0..image.height() as i32 {
        for x in 0..image.width() as i32 {
            v.push(image.get_channel([x, y], c, WrapMode::Clamp.into()));
        }
    }
    v
}

const GBUFFER: [&str; 25] = [
    "R",
    "G",
    "B",
    "Albedo.R",
    "Albedo.G",
    "Albedo.B",
    "P.X",
    "P.Y",
    "P.Z",
    "dzdx",
    "dzdy",
    "N.X",
    "N.Y",
    "N.Z",
    "Ns.X",
    "Ns.Y",
    "Ns.Z",
    "u",
    "v",
    "Variance.R",
    "Variance.G",
    "Variance.B",
    "RelativeVariance.R",
    "RelativeVariance.G",
    "RelativeVariance.B",
];

fn full_metadata() -> ImageMetadata {
    let mut md = ImageMetadata::default();
    md.render_time_seconds = Some(3725.25);
    md.camera_from_world = Some(Matrix4::new([
        [1.0, 2.0, 3.0, 4.0],
        [5.0, 6.0, 7.0, 8.0],
        [9.0, 10.0, 11.0, 12.0],
        [0.0, 0.0, 0.0, 1.0],
    ]));
    md.ndc_from_world = Some(Matrix4::new([
        [0.5, 0.0, 0.0, 0.25],
        [0.0, -0.5, 0.0, 0.125],
        [0.0, 0.0, 1.5, -1.0],
        [0.0, 0.0, 1.0, 0.0],
    ]));
    md.samples_per_pixel = Some(64);
    md.mse = Some(0.015625);
    md.pixel_bounds = Some(Bounds2i::new([10, 20], [22, 29]));
    md.full_resolution = Some([40, 30]);
    md.color_space = Some(RgbColorSpace::dci_p3());
    md.strings.insert("renderer".into(), "pbrt-rs".into());
    md.strings.insert("owner".into(), "someone".into());
    md.strings.insert("comments".into(), "a comment with ünïcödé".into());
    md.string_vectors.insert("makesky.albedo".into(), vec!["0.5".into()]);
    md.string_vectors
        .insert("list".into(), vec!["a".into(), "b c".into(), "".into()]);
    md
}

#[test]
fn exr_float_round_trip_with_all_metadata_and_gbuffer_channels() {
    let d = tmpdir("exr-float");
    let image = float_image(12, 9, &GBUFFER, 1);
    let md = full_metadata();
    let path = d.join("gbuffer.exr");
    let (back, md2, rep) = write_read(&image, &md, &path);
    assert!(rep.diagnostics.is_empty(), "{:?}", rep.diagnostics);
    assert_eq!(back.format(), PixelFormat::Float);
    assert_eq!(back.resolution(), [12, 9]);
    // EXR stores channels sorted by name; pbrt-v4 reads them in that order.
    let mut sorted: Vec<String> = GBUFFER.iter().map(|s| s.to_string()).collect();
    sorted.sort();
    assert_eq!(back.channel_names(), &sorted[..]);
    for name in GBUFFER {
        assert_eq!(channel_of(&back, name), channel_of(&image, name), "channel {name}");
    }
    assert_eq!(md2, md);
}

#[test]
fn exr_half_round_trip_and_u256_written_as_half() {
    let d = tmpdir("exr-half");
    let f = float_image(7, 5, &["R", "G", "B", "A"], 2);
    let half = f.convert_to_format(PixelFormat::Half, ColorEncoding::Linear);
    let path = d.join("h.EXR"); // extension case does not matter
    let (back, md, _) = write_read(&half, &ImageMetadata::default(), &path);
    assert_eq!(back.format(), PixelFormat::Half);
    assert_eq!(back.channel_names(), ["A", "B", "G", "R"]);
    for name in ["R", "G", "B", "A"] {
        let want: Vec<f32> = channel_of(&f, name)
            .iter()
            .map(|&v| f16::from_f32(v).to_f32())
            .collect();
        assert_eq!(channel_of(&back, name), want);
    }
    // No pixel bounds or full resolution given: the image's own.
    assert_eq!(md.pixel_bounds, Some(Bounds2i::new([0, 0], [7, 5])));
    assert_eq!(md.full_resolution, Some([7, 5]));
    // sRGB is not written as chromaticities, so it reads back unspecified.
    assert_eq!(md.color_space, None);

    let bytes: Vec<u8> = (0..7 * 5 * 3).map(|i| (i * 7 % 256) as u8).collect();
    let u8img = Image::from_u8(bytes, [7, 5], &["R", "G", "B"], ColorEncoding::Srgb).unwrap();
    let (back, _, _) = write_read(&u8img, &ImageMetadata::default(), &d.join("u8.exr"));
    assert_eq!(back.format(), PixelFormat::Half);
    for name in ["R", "G", "B"] {
        let want: Vec<f32> = channel_of(&u8img, name)
            .iter()
            .map(|&v| f16::from_f32(v).to_f32())
            .collect();
        assert_eq!(channel_of(&back, name), want);
    }
}

#[test]
fn exr_chromaticities_map_to_colour_spaces() {
    let d = tmpdir("exr-cs");
    let img = float_image(3, 2, &["R", "G", "B"], 3);
    for cs in [
        RgbColorSpace::dci_p3(),
        RgbColorSpace::rec2020(),
        RgbColorSpace::aces2065_1(),
    ] {
        let md = ImageMetadata {
            color_space: Some(cs),
            ..Default::default()
        };
        let (_, back, _) = write_read(&img, &md, &d.join("cs.exr"));
        assert!(back.color_space == Some(cs));
    }
}

/// Files written by the `exr` crate directly: mixed channel types are an
/// error; unknown chromaticities warn and give sRGB; a file written with
/// another compression (PIZ) and a data window away from the origin reads.
#[test]
fn exr_files_from_an_independent_writer() {
    use exr::prelude::*;
    let d = tmpdir("exr-indep");
    let size = (4usize, 3usize);
    let mixed = AnyChannels::sort(SmallVec::from_vec(vec![
        AnyChannel::new("R", FlatSamples::F16(vec![f16::ONE; 12])),
        AnyChannel::new("G", FlatSamples::F32(vec![0.5; 12])),
    ]));
    let layer = Layer::new(size, LayerAttributes::default(), Encoding::FAST_LOSSLESS, mixed);
    let path = d.join("mixed.exr");
    Image::from_layer(layer).write().to_file(&path).unwrap();
    let err = read_reporting(&path, None, &mut Reporter::silent())
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("mixed.exr") && err.contains("multiple channel types"),
        "{err}"
    );

    let ch = AnyChannels::sort(SmallVec::from_vec(vec![
        AnyChannel::new("Y", FlatSamples::F32((0..12).map(|i| i as f32 * 0.25).collect())),
        AnyChannel::new("Z", FlatSamples::F32(vec![-2.0; 12])),
    ]));
    let mut la = LayerAttributes::default();
    la.layer_position = Vec2(-3, 5);
    let enc = Encoding {
        compression: Compression::PIZ,
        blocks: Blocks::ScanLines,
        line_order: LineOrder::Increasing,
    };
    let mut img = Image::from_layer(Layer::new(size, la, enc, ch));
    img.attributes.display_window = IntegerBounds::new(Vec2(0, 0), Vec2(100, 50));
    img.attributes.chromaticities = Some(exr::meta::attribute::Chromaticities {
        red: Vec2(0.5, 0.3),
        green: Vec2(0.2, 0.7),
        blue: Vec2(0.1, 0.1),
        white: Vec2(0.3, 0.3),
    });
    let path = d.join("piz.exr");
    img.write().to_file(&path).unwrap();
    let mut rep = Reporter::silent();
    let r = read_reporting(&path, None, &mut rep).unwrap();
    assert_eq!(r.image.channel_names(), ["Y", "Z"]);
    assert_eq!(
        channel_of(&r.image, "Y"),
        (0..12).map(|i| i as f32 * 0.25).collect::<Vec<_>>()
    );
    assert_eq!(r.metadata.pixel_bounds, Some(Bounds2i::new([-3, 5], [1, 8])));
    assert_eq!(r.metadata.full_resolution, Some([100, 50]));
    assert!(r.metadata.color_space == Some(RgbColorSpace::srgb()));
    let w: Vec<&str> = rep.warnings().map(|d| d.message.as_str()).collect();
    assert_eq!(w.len(), 1);
    assert!(
        w[0].starts_with("Couldn't find supported color space that matches chromaticities: r (0.5, 0.3)"),
        "{}",
        w[0]
    );
}

#[test]
fn png_8bit_round_trip_is_exact_and_16bit_reads_as_linear_half() {
    let d = tmpdir("png");
    for names in [&["Y"][..], &["R", "G", "B"][..], &["R", "G", "B", "A"][..]] {
        let n = 9 * 4 * names.len();
        let bytes: Vec<u8> = (0..n).map(|i| (i * 37 % 256) as u8).collect();
        let img = Image::from_u8(bytes.clone(), [9, 4], names, ColorEncoding::Srgb).unwrap();
        let (back, md, rep) = write_read(&img, &ImageMetadata::default(), &d.join("a.png"));
        assert!(rep.diagnostics.is_empty());
        assert_eq!(back.format(), PixelFormat::U256);
        assert_eq!(back.channel_names(), names);
        assert_eq!(back.u8_data(), &bytes[..]);
        // Grey PNGs carry no colour space in pbrt-v4; RGB ones are sRGB.
        assert_eq!(md.color_space.is_some(), names.len() > 1);
    }
    // Channels are reordered to R,G,B on output.
    let img = Image::from_u8(vec![10, 20, 30], [1, 1], &["B", "G", "R"], ColorEncoding::Srgb).unwrap();
    let (back, _, _) = write_read(&img, &ImageMetadata::default(), &d.join("bgr.png"));
    assert_eq!(back.u8_data(), &[30, 20, 10]);

    // 16-bit files from the image crate's encoder.
    let vals: Vec<u16> = (0..6 * 3 * 3).map(|i| (i * 1201 % 65536) as u16).collect();
    let buf = image::ImageBuffer::<image::Rgb<u16>, _>::from_raw(6, 3, vals.clone()).unwrap();
    let p16 = d.join("sixteen.png");
    buf.save(&p16).unwrap();
    let r = read_reporting(&p16, None, &mut Reporter::silent()).unwrap();
    assert_eq!(r.image.format(), PixelFormat::Half);
    assert_eq!(r.image.channel_names(), ["R", "G", "B"]);
    let got = r.image.f16_data();
    for (g, &v) in got.iter().zip(&vals) {
        assert_eq!(*g, f16::from_f32(srgb_to_linear(v as f32 / 65535.0)));
    }
    // With a linear encoding requested, values are v/65535.
    let r = pbrt::image::read_with_encoding(&p16, Some(ColorEncoding::Linear)).unwrap();
    assert_eq!(r.image.f16_data()[1], f16::from_f32(vals[1] as f32 / 65535.0));

    // Grey + alpha, 16-bit: one Y channel.
    let la: Vec<u16> = vec![0, 65535, 32768, 1000, 65535, 0];
    let buf = image::ImageBuffer::<image::LumaA<u16>, _>::from_raw(3, 1, la).unwrap();
    let pla = d.join("la16.png");
    buf.save(&pla).unwrap();
    let r = read_reporting(&pla, None, &mut Reporter::silent()).unwrap();
    assert_eq!(r.image.channel_names(), ["Y"]);
    assert_eq!(r.image.f16_data()[2].to_f32(), 1.0);
}

#[test]
fn png_quantisation_dithers_and_counts_clamped_values() {
    let d = tmpdir("png-q");
    // A constant image: each output value is within one step of the exact
    // sRGB encoding, and the mean over the image matches it closely (the
    // dither is unbiased).
    for v in [0.02f32, 0.18, 0.5, 0.77] {
        let img = Image::from_f32(vec![v; 64 * 64 * 3], [64, 64], &["R", "G", "B"]).unwrap();
        let (back, _, rep) = write_read(&img, &ImageMetadata::default(), &d.join("q.png"));
        assert!(rep.diagnostics.is_empty());
        let exact = 255.0 * linear_to_srgb(v);
        let vals = back.u8_data();
        assert!(vals.iter().all(|&b| (b as f32 - exact).abs() <= 1.0), "{v}");
        let mean = vals.iter().map(|&b| b as f64).sum::<f64>() / vals.len() as f64;
        assert!((mean - exact as f64).abs() < 0.02, "{v}: mean {mean} vs {exact}");
    }
    let img = Image::from_f32(vec![-0.5, 0.5, 1.5, 2.0, 0.25, 0.0], [2, 1], &["R", "G", "B"]).unwrap();
    let mut rep = Reporter::silent();
    write_reporting(&img, &ImageMetadata::default(), &d.join("g.png"), &mut rep).unwrap();
    let w: Vec<&str> = rep.warnings().map(|d| d.message.as_str()).collect();
    assert_eq!(w.len(), 1);
    assert!(
        w[0].ends_with("g.png: 3 out of gamut pixel channels clamped to [0,1]."),
        "{}",
        w[0]
    );
}

#[test]
fn writer_channel_rules() {
    let d = tmpdir("rules");
    let two = float_image(2, 2, &["Y", "A"], 4);
    let err = write_reporting(
        &two,
        &ImageMetadata::default(),
        &d.join("two.png"),
        &mut Reporter::silent(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("two.png") && err.contains("unable to write a 2 channel image in this format."),
        "{err}"
    );

    let five = float_image(2, 2, &["R", "G", "B", "A", "Z"], 5);
    let mut rep = Reporter::silent();
    let (back, _, _) = {
        write_reporting(&five, &ImageMetadata::default(), &d.join("five.pfm"), &mut rep).unwrap();
        let r = read_reporting(&d.join("five.pfm"), None, &mut Reporter::silent()).unwrap();
        (r.image, r.metadata, ())
    };
    let errors: Vec<&str> = rep.errors().map(|d| d.message.as_str()).collect();
    assert_eq!(errors.len(), 1);
    assert!(
        errors[0].ends_with("ignoring additional channels for this image format: \"A\" \"Z\" "),
        "{}",
        errors[0]
    );
    assert_eq!(channel_of(&back, "B"), channel_of(&five, "B"));

    let nonrgb = float_image(2, 2, &["X", "Y", "Z", "W", "Q"], 6);
    let err = encode(
        &nonrgb,
        &ImageMetadata::default(),
        Path::new("x.png"),
        &mut Reporter::silent(),
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("multi-channel image does not have R, G, and B"), "{err}");

    let xyz = float_image(2, 2, &["X", "Y", "Z"], 7);
    let mut rep = Reporter::silent();
    encode(&xyz, &ImageMetadata::default(), Path::new("x.pfm"), &mut rep).unwrap();
    assert!(rep
        .warnings()
        .next()
        .unwrap()
        .message
        .contains("not R, G, and B. Image may be garbled."));

    // Non-sRGB colour spaces are converted to sRGB with a warning.
    let rgb = Image::from_f32(vec![0.2, 0.5, 0.7], [1, 1], &["R", "G", "B"]).unwrap();
    let md = ImageMetadata {
        color_space: Some(RgbColorSpace::rec2020()),
        ..Default::default()
    };
    let mut rep = Reporter::silent();
    let path = d.join("conv.pfm");
    write_reporting(&rgb, &md, &path, &mut rep).unwrap();
    assert!(rep
        .warnings()
        .next()
        .unwrap()
        .message
        .ends_with("converting pixel colors to sRGB to match output image format."));
    let back = read_reporting(&path, None, &mut Reporter::silent()).unwrap().image;
    let m = pbrt::color::convert_rgb_color_space(RgbColorSpace::rec2020(), RgbColorSpace::srgb());
    let want = m.mul_vec([0.2, 0.5, 0.7]);
    assert_eq!(back.f32_data(), &want[..]);

    // Pixel bounds must cover the image.
    let md = ImageMetadata {
        pixel_bounds: Some(Bounds2i::new([0, 0], [3, 3])),
        ..Default::default()
    };
    let err = encode(&rgb, &md, Path::new("pb.exr"), &mut Reporter::silent())
        .unwrap_err()
        .to_string();
    assert!(err.starts_with("pb.exr: metadata pixel bounds"), "{err}");

    let err = encode(
        &rgb,
        &ImageMetadata::default(),
        Path::new("x.tga"),
        &mut Reporter::silent(),
    )
    .unwrap_err()
    .to_string();
    assert_eq!(err, "x.tga: no support for writing images with this extension");
    let err = encode(
        &float_image(2, 2, &["Y"], 1),
        &ImageMetadata::default(),
        Path::new("y.qoi"),
        &mut Reporter::silent(),
    )
    .unwrap_err()
    .to_string();
    assert!(
        err.contains("only 3 and 4 channel images are supported for QOI"),
        "{err}"
    );
}

#[test]
fn pfm_round_trip_byte_orders_and_scale() {
    let d = tmpdir("pfm");
    let img = float_image(5, 3, &["R", "G", "B"], 8);
    let path = d.join("a.pfm");
    let (back, md, _) = write_read(&img, &ImageMetadata::default(), &path);
    assert_eq!(back.f32_data(), img.f32_data());
    assert!(md.color_space == Some(RgbColorSpace::srgb()));
    // The file: little-endian header and the bottom row first.
    let bytes = std::fs::read(&path).unwrap();
    let header = b"PF\n5 3\n-1.000000\n";
    assert_eq!(&bytes[..header.len()], header);
    let first = f32::from_le_bytes(bytes[header.len()..header.len() + 4].try_into().unwrap());
    assert_eq!(first, img.get_channel([0, 2], 0, WrapMode::Clamp.into()));

    // A big-endian grey file with scale 2 and CR LF line ends.
    let mut f = b"Pf\r\n2 2\r\n2.0\r\n".to_vec();
    for v in [1.0f32, 2.0, 3.0, 4.0] {
        f.extend_from_slice(&v.to_be_bytes());
    }
    let r = decode(&f, Path::new("be.pfm"), None, &mut Reporter::silent()).unwrap();
    assert_eq!(r.image.channel_names(), ["Y"]);
    // Rows bottom-up: the file's first row is the image's last.
    assert_eq!(r.image.f32_data(), &[6.0, 8.0, 2.0, 4.0]);
    let err = decode(&f[..f.len() - 1], Path::new("be.pfm"), None, &mut Reporter::silent())
        .unwrap_err()
        .to_string();
    assert_eq!(err, "be.pfm: premature end of file in PFM file");
    let err = decode(b"P7\n1 1\n-1\n", Path::new("x.pfm"), None, &mut Reporter::silent())
        .unwrap_err()
        .to_string();
    assert_eq!(err, "x.pfm: unable to decode PFM file type \"P7\"");
}

#[test]
fn hdr_round_trip_within_rgbe_precision() {
    let d = tmpdir("hdr");
    let mut rng = Rng(9);
    let data: Vec<f32> = (0..16 * 8 * 3).map(|_| (rng.uniform() * 10.0).powi(3)).collect();
    let img = Image::from_f32(data.clone(), [16, 8], &["R", "G", "B"]).unwrap();
    let (back, md, rep) = write_read(&img, &ImageMetadata::default(), &d.join("a.hdr"));
    assert!(rep.diagnostics.is_empty());
    assert_eq!(back.channel_names(), ["R", "G", "B"]);
    assert_eq!(md, ImageMetadata::default());
    // RGBE keeps 8 mantissa bits relative to the pixel's largest channel.
    for (px, bx) in data.chunks(3).zip(back.f32_data().chunks(3)) {
        let m = px.iter().cloned().fold(0.0f32, f32::max);
        for (a, b) in px.iter().zip(bx) {
            assert!((a - b).abs() <= m / 128.0 + 1e-30, "{a} vs {b}");
        }
    }
    // Negative and infinite values become 0, with a warning.
    let img = Image::from_f32(vec![-1.0, 0.5, f32::INFINITY], [1, 1], &["R", "G", "B"]).unwrap();
    let (back, _, rep) = write_read(&img, &ImageMetadata::default(), &d.join("b.hdr"));
    assert_eq!(rep.warnings().count(), 1);
    assert_eq!(back.f32_data()[0], 0.0);
    assert!((back.f32_data()[1] - 0.5).abs() < 0.5 / 128.0);
}

#[test]
fn qoi_round_trip_and_flags() {
    let d = tmpdir("qoi");
    for enc in [ColorEncoding::Srgb, ColorEncoding::Linear] {
        let bytes: Vec<u8> = (0..8 * 8 * 4).map(|i| (i * 13 % 256) as u8).collect();
        let img = Image::from_u8(bytes.clone(), [8, 8], &["R", "G", "B", "A"], enc).unwrap();
        let (back, md, _) = write_read(&img, &ImageMetadata::default(), &d.join("a.qoi"));
        assert_eq!(back.u8_data(), &bytes[..]);
        assert_eq!(back.encoding(), enc);
        assert!(md.color_space == Some(RgbColorSpace::srgb()));
        // The header's colour-space byte as the QOI specification puts it.
        let file = std::fs::read(d.join("a.qoi")).unwrap();
        assert_eq!(&file[..4], b"qoif");
        assert_eq!(file[13], if enc == ColorEncoding::Linear { 1 } else { 0 });
    }
    // Float data is dithered to sRGB.
    let img = Image::from_f32(vec![0.5; 4 * 4 * 3], [4, 4], &["R", "G", "B"]).unwrap();
    let (back, _, _) = write_read(&img, &ImageMetadata::default(), &d.join("f.qoi"));
    assert_eq!(back.encoding(), ColorEncoding::Srgb);
    let exact = 255.0 * linear_to_srgb(0.5);
    assert!(back.u8_data().iter().all(|&b| (b as f32 - exact).abs() <= 1.0));
}

#[test]
fn other_formats_read_through_the_image_crate_as_srgb_u256() {
    let d = tmpdir("other");
    let rgb: Vec<u8> = (0..10 * 6 * 3).map(|i| (i * 11 % 256) as u8).collect();
    let rgba: Vec<u8> = (0..10 * 6 * 4).map(|i| (i * 5 % 256) as u8).collect();
    let rgb_img = image::RgbImage::from_raw(10, 6, rgb.clone()).unwrap();
    let rgba_img = image::RgbaImage::from_raw(10, 6, rgba.clone()).unwrap();
    let grey = image::GrayImage::from_raw(10, 6, rgb[..60].to_vec()).unwrap();
    // Lossless formats: exact values. (Name the files with upper-case
    // extensions: the content decides, as in stb_image.)
    for (name, img, want, names) in [
        (
            "a.TGA",
            image::DynamicImage::ImageRgb8(rgb_img.clone()),
            rgb.clone(),
            vec!["R", "G", "B"],
        ),
        (
            "b.bmp",
            image::DynamicImage::ImageRgb8(rgb_img.clone()),
            rgb.clone(),
            vec!["R", "G", "B"],
        ),
        (
            "c.ppm",
            image::DynamicImage::ImageRgb8(rgb_img.clone()),
            rgb.clone(),
            vec!["R", "G", "B"],
        ),
        (
            "d.pgm",
            image::DynamicImage::ImageLuma8(grey.clone()),
            rgb[..60].to_vec(),
            vec!["Y"],
        ),
        (
            "e.tga",
            image::DynamicImage::ImageRgba8(rgba_img.clone()),
            rgba.chunks(4).flat_map(|p| p[..3].to_vec()).collect(),
            vec!["R", "G", "B"],
        ),
    ] {
        let path = d.join(name);
        let fmt = image::ImageFormat::from_extension(Path::new(name).extension().unwrap()).unwrap();
        img.save_with_format(&path, fmt).unwrap();
        let r = read_reporting(&path, None, &mut Reporter::silent()).unwrap();
        assert_eq!(r.image.format(), PixelFormat::U256, "{name}");
        assert_eq!(r.image.encoding(), ColorEncoding::Srgb, "{name}");
        assert_eq!(r.image.channel_names(), &names[..], "{name}");
        assert_eq!(r.image.u8_data(), &want[..], "{name}");
        assert_eq!(r.metadata, ImageMetadata::default());
    }
    // JPEG is lossy: a smooth image comes back close.
    let smooth: Vec<u8> = (0..32 * 32 * 3).map(|i| ((i / 3) % 32 * 8) as u8).collect();
    let path = d.join("s.jpg");
    image::RgbImage::from_raw(32, 32, smooth.clone())
        .unwrap()
        .save(&path)
        .unwrap();
    let r = read_reporting(&path, None, &mut Reporter::silent()).unwrap();
    let max_diff = r
        .image
        .u8_data()
        .iter()
        .zip(&smooth)
        .map(|(&a, &b)| (a as i32 - b as i32).abs())
        .max()
        .unwrap();
    assert!(max_diff < 24, "{max_diff}");
    assert_eq!(
        srgb8_to_linear(r.image.u8_data()[0]),
        r.image.get_channel([0, 0], 0, WrapMode::Clamp.into())
    );

    std::fs::write(d.join("junk.xyz"), b"not an image at all").unwrap();
    let err = read_reporting(&d.join("junk.xyz"), None, &mut Reporter::silent())
        .unwrap_err()
        .to_string();
    assert!(
        err.ends_with("junk.xyz: no support for reading images with this extension"),
        "{err}"
    );
    let err = read_reporting(&d.join("missing.png"), None, &mut Reporter::silent())
        .unwrap_err()
        .to_string();
    assert!(err.contains("missing.png"), "{err}");
}

#[test]
fn writes_leave_no_temporary_files() {
    let d = tmpdir("atomic");
    let img = float_image(4, 4, &["R", "G", "B"], 10);
    for ext in ["exr", "png", "pfm", "hdr", "qoi"] {
        pbrt::image::write(&img, &ImageMetadata::default(), &d.join(format!("x.{ext}"))).unwrap();
    }
    let mut names: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["x.exr", "x.hdr", "x.pfm", "x.png", "x.qoi"]);
}

#[test]
fn blue_noise_tiles_are_rank_permutations_with_little_low_frequency_power() {
    let n = bluenoise::TILE * bluenoise::TILE;
    for tile in bluenoise::tiles() {
        let mut sorted = tile.clone();
        sorted.sort();
        assert_eq!(sorted, (0..n as u32).collect::<Vec<_>>());
    }
    // Power at the lowest non-zero frequencies, |k| <= 2, against the
    // expectation for white noise with the same values (N·variance per
    // frequency): blue noise has almost none there.
    let t = bluenoise::TILE as f64;
    for tile in bluenoise::tiles() {
        let vals: Vec<f64> = tile.iter().map(|&r| (r as f64 + 0.5) / n as f64 - 0.5).collect();
        let var = vals.iter().map(|v| v * v).sum::<f64>() / n as f64;
        let mut low = 0.0;
        let mut count = 0;
        for ky in -2i32..=2 {
            for kx in -2i32..=2 {
                if kx == 0 && ky == 0 {
                    continue;
                }
                let (mut re, mut im) = (0.0, 0.0);
                for (i, v) in vals.iter().enumerate() {
                    let (x, y) = ((i % bluenoise::TILE) as f64, (i / bluenoise::TILE) as f64);
                    let a = -2.0 * std::f64::consts::PI * (kx as f64 * x + ky as f64 * y) / t;
                    re += v * a.cos();
                    im += v * a.sin();
                }
                low += re * re + im * im;
                count += 1;
            }
        }
        let ratio = low / count as f64 / (n as f64 * var);
        assert!(ratio < 0.01, "low-frequency power {ratio} of white noise");
    }
    assert!(bluenoise::blue_noise(5, 1000, 7) > 0.0 && bluenoise::blue_noise(5, 1000, 7) < 1.0);
}

/// Valid files of every format, in memory, with the extension that selects
/// the reader.
fn corpus() -> Vec<(&'static str, Vec<u8>)> {
    let mut out = Vec::new();
    let mut rep = Reporter::silent();
    let f = float_image(19, 13, &["R", "G", "B", "A"], 11);
    let mut md = full_metadata();
    md.pixel_bounds = Some(Bounds2i::new([3, 4], [22, 17]));
    let g = float_image(19, 13, &GBUFFER[..8], 12);
    out.push(("a.exr", encode(&f, &md, Path::new("a.exr"), &mut rep).unwrap()));
    out.push((
        "h.exr",
        encode(
            &g.convert_to_format(PixelFormat::Half, ColorEncoding::Linear),
            &ImageMetadata::default(),
            Path::new("h.exr"),
            &mut rep,
        )
        .unwrap(),
    ));
    out.push((
        "a.png",
        encode(&f, &ImageMetadata::default(), Path::new("a.png"), &mut rep).unwrap(),
    ));
    let mut png16 = Vec::new();
    let vals: Vec<u16> = (0..19 * 13 * 3).map(|i| (i * 977 % 65536) as u16).collect();
    image::DynamicImage::ImageRgb16(image::ImageBuffer::from_raw(19, 13, vals).unwrap())
        .write_to(&mut std::io::Cursor::new(&mut png16), image::ImageFormat::Png)
        .unwrap();
    out.push(("b.png", png16));
    let f3 = f.select_channels(&f.get_channel_desc(&["R", "G", "B"]).unwrap());
    out.push((
        "a.pfm",
        encode(&f3, &ImageMetadata::default(), Path::new("a.pfm"), &mut rep).unwrap(),
    ));
    out.push((
        "a.hdr",
        encode(&f, &ImageMetadata::default(), Path::new("a.hdr"), &mut rep).unwrap(),
    ));
    out.push((
        "a.qoi",
        encode(&f, &ImageMetadata::default(), Path::new("a.qoi"), &mut rep).unwrap(),
    ));
    let rgb: Vec<u8> = (0..19 * 13 * 3).map(|i| (i * 31 % 256) as u8).collect();
    let dynimg = image::DynamicImage::ImageRgb8(image::RgbImage::from_raw(19, 13, rgb).unwrap());
    for (name, fmt) in [
        ("a.jpg", image::ImageFormat::Jpeg),
        ("a.tga", image::ImageFormat::Tga),
        ("a.bmp", image::ImageFormat::Bmp),
        ("a.gif", image::ImageFormat::Gif),
        ("a.ppm", image::ImageFormat::Pnm),
    ] {
        let mut v = Vec::new();
        dynimg.write_to(&mut std::io::Cursor::new(&mut v), fmt).unwrap();
        out.push((name, v));
    }
    out
}

/// Decodes `bytes`; a panic is a test failure, an error must name the file.
fn must_not_panic(name: &str, bytes: &[u8], what: &str) {
    let r = panic::catch_unwind(AssertUnwindSafe(|| {
        decode(bytes, Path::new(name), None, &mut Reporter::silent())
    }));
    match r {
        Err(_) => {
            let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("image-io-failures");
            let _ = std::fs::create_dir_all(&dir);
            let _ = std::fs::write(dir.join(format!("{what}-{name}")), bytes);
            panic!("decoding {name} ({what}) panicked; input saved in {}", dir.display());
        }
        Ok(Err(e)) => assert!(e.to_string().starts_with(name), "error does not name the file: {e}"),
        Ok(Ok(_)) => {}
    }
}

#[test]
fn truncated_files_of_every_format_give_errors_not_panics() {
    for (name, bytes) in corpus() {
        // Every length up to 512 bytes, then 300 more spread over the file.
        let n = bytes.len();
        let mut cuts: Vec<usize> = (0..n.min(512)).collect();
        cuts.extend(
            (0..300)
                .map(|i| 512 + i * n.saturating_sub(512) / 300)
                .filter(|&c| c < n),
        );
        for cut in cuts {
            must_not_panic(name, &bytes[..cut], &format!("cut{cut}"));
        }
        // Truncation well into the file must be an error for the formats
        // that know their length (JPEG and GIF decoders tolerate missing
        // tails).
        if !matches!(name, "a.jpg" | "a.gif") {
            let r = decode(&bytes[..n - n / 4], Path::new(name), None, &mut Reporter::silent());
            assert!(r.is_err(), "{name} truncated to 3/4 read without error");
        }
    }
}

#[test]
fn bit_flipped_files_of_every_format_give_errors_not_panics() {
    let mut rng = Rng(0x5eed);
    for (name, bytes) in corpus() {
        for round in 0..400 {
            let mut b = bytes.clone();
            // Mostly the header, where sizes and counts live, sometimes
            // anywhere.
            let flips = 1 + (rng.next() % 4) as usize;
            for _ in 0..flips {
                let span = if rng.next() % 3 == 0 { b.len() } else { b.len().min(400) };
                let i = (rng.next() % span as u64) as usize;
                b[i] ^= 1 << (rng.next() % 8);
            }
            if std::env::var_os("IMAGE_IO_TRACE").is_some() {
                eprintln!("{name} {round}");
                std::fs::write("/tmp/lastflip.bin", &b).unwrap();
            }
            must_not_panic(name, &b, &format!("flip{round}"));
        }
    }
}

#[test]
fn hostile_headers_do_not_allocate_what_they_declare() {
    // Enormous declared sizes in tiny files must fail fast.
    let mut rep = Reporter::silent();
    let pfm = b"PF\n2000000000 2000000000\n-1\n\0\0\0\0";
    assert!(decode(pfm, Path::new("big.pfm"), None, &mut rep).is_err());
    let mut qoi = b"qoif".to_vec();
    qoi.extend_from_slice(&400_000u32.to_be_bytes());
    qoi.extend_from_slice(&400_000u32.to_be_bytes());
    qoi.extend_from_slice(&[4, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 1]);
    let err = decode(&qoi, Path::new("big.qoi"), None, &mut rep)
        .unwrap_err()
        .to_string();
    assert!(err.starts_with("big.qoi"), "{err}");
    // A PNG whose IHDR claims 2^30 x 2^30 pixels.
    let mut png = Vec::new();
    image::DynamicImage::ImageRgb8(image::RgbImage::new(2, 2))
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    png[16..20].copy_from_slice(&(1u32 << 30).to_be_bytes());
    png[20..24].copy_from_slice(&(1u32 << 30).to_be_bytes());
    let err = decode(&png, Path::new("big.png"), None, &mut rep)
        .unwrap_err()
        .to_string();
    assert!(err.contains("more pixel data than"), "{err}");
    // An EXR data window of 2^30 rows.
    let img = float_image(2, 2, &["R"], 1);
    let mut exr = encode(&img, &ImageMetadata::default(), Path::new("a.exr"), &mut rep).unwrap();
    let at = exr.windows(10).position(|w| w == b"dataWindow").unwrap();
    // name\0 "box2i"\0 size(4) then xmin ymin xmax ymax
    let v = at + 11 + 6 + 4;
    exr[v + 12..v + 16].copy_from_slice(&(1i32 << 30).to_le_bytes());
    assert!(decode(&exr, Path::new("big.exr"), None, &mut rep).is_err());
    let _ = Severity::Warning;
}

/// The direct scan-line reader (no, ZIPS and ZIP compression) against files the `exr`
/// crate writes on its own: every value of several channels, half and float, both line
/// orders, a data window away from the origin, sizes that leave a partial last block,
/// and noisy data (chunks that deflate) beside flat data (chunks that shrink a lot).
#[test]
fn exr_scanline_reader_matches_an_independent_writer() {
    use exr::prelude::*;
    let d = tmpdir("exr-scan");
    let (w, h) = (37usize, 41usize);
    let mut s = 0x2545_f491_4f6c_dd1du64;
    let mut next = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 40) as f32 / (1u64 << 24) as f32
    };
    let noisy: Vec<f32> = (0..w * h).map(|_| next() * 8.0 - 2.0).collect();
    let flat: Vec<f32> = (0..w * h).map(|i| (i / w) as f32 * 0.5).collect();
    for compression in [Compression::Uncompressed, Compression::ZIP1, Compression::ZIP16] {
        for line_order in [LineOrder::Increasing, LineOrder::Decreasing] {
            for half in [false, true] {
                let samples = |v: &[f32]| {
                    if half {
                        FlatSamples::F16(v.iter().map(|&x| f16::from_f32(x)).collect())
                    } else {
                        FlatSamples::F32(v.to_vec())
                    }
                };
                let ch = AnyChannels::sort(SmallVec::from_vec(vec![
                    AnyChannel::new("A", samples(&flat)),
                    AnyChannel::new("B", samples(&noisy)),
                    AnyChannel::new("C", samples(&noisy.iter().map(|x| -x).collect::<Vec<_>>())),
                ]));
                let mut la = LayerAttributes::default();
                la.layer_position = Vec2(5, -7);
                let enc = Encoding { compression, blocks: Blocks::ScanLines, line_order };
                let path = d.join(format!("{compression:?}-{line_order:?}-{half}.exr"));
                Image::from_layer(Layer::new((w, h), la, enc, ch)).write().to_file(&path).unwrap();
                let r = read_reporting(&path, None, &mut Reporter::silent()).unwrap();
                let rounded = |v: &[f32]| -> Vec<f32> {
                    v.iter().map(|&x| if half { f16::from_f32(x).to_f32() } else { x }).collect()
                };
                let what = format!("{compression:?} {line_order:?} half={half}");
                assert_eq!(r.image.channel_names(), ["A", "B", "C"], "{what}");
                assert_eq!(channel_of(&r.image, "A"), rounded(&flat), "{what}");
                assert_eq!(channel_of(&r.image, "B"), rounded(&noisy), "{what}");
                let neg: Vec<f32> = noisy.iter().map(|x| -x).collect();
                assert_eq!(channel_of(&r.image, "C"), rounded(&neg), "{what}");
                assert_eq!(r.metadata.pixel_bounds, Some(Bounds2i::new([5, -7], [5 + w as i32, -7 + h as i32])), "{what}");
            }
        }
    }
}

/// `read_bytes` gives what `std::fs::read` gives: mapped for a file of 1 MiB or more,
/// read for a smaller one, and read for something that is not a regular file (a pipe
/// cannot be mapped). A large EXR decodes the same either way.
#[test]
fn read_bytes_maps_large_files_and_reads_the_rest() {
    use pbrt::util::file::{read_bytes, FileBytes};
    let d = tmpdir("read-bytes");
    std::fs::create_dir_all(&d).unwrap();
    let big: Vec<u8> = (0..(3u32 << 19)).map(|i| (i.wrapping_mul(2_654_435_761) >> 24) as u8).collect();
    let (fb, fs) = (d.join("big.bin"), d.join("small.bin"));
    std::fs::write(&fb, &big).unwrap();
    std::fs::write(&fs, &big[..1000]).unwrap();
    let b = read_bytes(&fb).unwrap();
    assert!(matches!(b, FileBytes::Mapped(_)));
    assert_eq!(&b[..], &big[..]);
    let s = read_bytes(&fs).unwrap();
    assert!(matches!(s, FileBytes::Read(_)));
    assert_eq!(&s[..], &big[..1000]);
    assert!(read_bytes(&d.join("missing.bin")).is_err());
    #[cfg(unix)]
    {
        let mut child = std::process::Command::new("sh")
            .arg("-c")
            .arg(format!("head -c 1500000 {}", fb.display()))
            .stdout(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        let fd = child.stdout.take().unwrap();
        use std::os::fd::AsRawFd;
        let p = PathBuf::from(format!("/dev/fd/{}", fd.as_raw_fd()));
        let piped = read_bytes(&p).unwrap();
        assert!(matches!(piped, FileBytes::Read(_)));
        assert_eq!(&piped[..], &big[..1_500_000]);
        child.wait().unwrap();
    }
    // A 512² float EXR (3 MB) through the mapped path decodes to the image written.
    let im = float_image(512, 512, &["B", "G", "R"], 7);
    let fe = d.join("big.exr");
    pbrt::image::io::write(&im, &ImageMetadata::default(), &fe).unwrap();
    assert!(std::fs::metadata(&fe).unwrap().len() >= 1 << 20);
    let back = pbrt::image::io::read(&fe).unwrap();
    assert_eq!(back.image, im);
}
