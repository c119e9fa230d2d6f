//! Whole-image operations (issue 4 §1; pbrt-v4 `util/image.cpp`) against
//! closed forms: crop, flip, channel selection, format conversion, resizing
//! a constant or linear image, pyramid levels as box averages, the error
//! metrics of known image pairs, filters, lookups and statistics.

use half::f16;
use pbrt::color::ColorEncoding;
use pbrt::image::ops::{gaussian, windowed_sinc, CompareError};
use pbrt::image::{Image, ImageChannelDesc, ImageChannelValues, PixelFormat, WrapMode, WrapMode2D};
use pbrt::util::bounds::Bounds2i;

fn clamp() -> WrapMode2D {
    WrapMode::Clamp.into()
}

/// An image whose channel c at (x, y) is `f(x, y, c)`.
fn make(w: i32, h: i32, names: &[&str], f: impl Fn(i32, i32, usize) -> f32) -> Image {
    let mut data = Vec::new();
    for y in 0..h {
        for x in 0..w {
            for c in 0..names.len() {
                data.push(f(x, y, c));
            }
        }
    }
    Image::from_f32(data, [w, h], names).unwrap()
}

fn all(image: &Image) -> ImageChannelDesc {
    image.all_channels_desc()
}

#[test]
fn crop_copies_the_window() {
    let img = make(7, 5, &["R", "G"], |x, y, c| (100 * y + 10 * x + c as i32) as f32);
    let b = Bounds2i::new([2, 1], [6, 4]);
    let c = img.crop(b);
    assert_eq!(c.resolution(), [4, 3]);
    for y in 0..3 {
        for x in 0..4 {
            for ch in 0..2 {
                assert_eq!(
                    c.get_channel([x, y], ch, clamp()),
                    (100 * (y + 1) + 10 * (x + 2) + ch as i32) as f32
                );
            }
        }
    }
    // Same for 8-bit and half images (raw copies).
    for fmt in [PixelFormat::U256, PixelFormat::Half] {
        let small = make(7, 5, &["Y"], |x, y, _| (x + y) as f32 / 10.0).convert_to_format(fmt, ColorEncoding::Srgb);
        let c = small.crop(b);
        for y in 0..3 {
            for x in 0..4 {
                assert_eq!(
                    c.get_channel([x, y], 0, clamp()),
                    small.get_channel([x + 2, y + 1], 0, clamp())
                );
            }
        }
    }
    // Outside the image, lookups clamp; no area gives an empty image.
    let c = img.crop(Bounds2i::new([5, 3], [9, 6]));
    assert_eq!(c.get_channel([3, 2], 0, clamp()), img.get_channel([6, 4], 0, clamp()));
    assert!(!img.crop(Bounds2i::new([2, 2], [2, 4])).is_valid());
}

#[test]
fn flip_y_reverses_rows_and_twice_is_identity() {
    for h in [1, 2, 5, 6] {
        let img = make(3, h, &["A", "B", "C"], |x, y, c| (y * 100 + x * 10 + c as i32) as f32);
        let mut f = img.clone();
        f.flip_y();
        for y in 0..h {
            for x in 0..3 {
                assert_eq!(
                    f.get_channels([x, y], clamp()),
                    img.get_channels([x, h - 1 - y], clamp())
                );
            }
        }
        f.flip_y();
        assert_eq!(f, img);
    }
}

#[test]
fn select_channels_and_format_conversion() {
    let img = make(4, 3, &["R", "G", "B", "A"], |x, y, c| {
        (x + 4 * y) as f32 * 0.01 + c as f32
    });
    let desc = img.get_channel_desc(&["B", "R"]).unwrap();
    let s = img.select_channels(&desc);
    assert_eq!(s.channel_names(), ["B", "R"]);
    assert_eq!(s.get_channel([2, 1], 0, clamp()), img.get_channel([2, 1], 2, clamp()));
    assert_eq!(s.get_channel([2, 1], 1, clamp()), img.get_channel([2, 1], 0, clamp()));
    assert!(img.get_channel_desc(&["Z"]).is_err());

    // Half conversion rounds to the nearest half.
    let h = img.convert_to_format(PixelFormat::Half, ColorEncoding::Linear);
    for (a, b) in img.f32_data().iter().zip(h.f16_data()) {
        assert_eq!(*b, f16::from_f32(*a));
    }
    // 8-bit sRGB → float → 8-bit sRGB is the identity.
    let bytes: Vec<u8> = (0..=255).collect();
    let u = Image::from_u8(bytes.clone(), [256, 1], &["Y"], ColorEncoding::Srgb).unwrap();
    let f = u.convert_to_format(PixelFormat::Float, ColorEncoding::Linear);
    let back = f.convert_to_format(PixelFormat::U256, ColorEncoding::Srgb);
    assert_eq!(back.u8_data(), &bytes[..]);
    // NaN becomes 0.
    let n = Image::from_f32(vec![f32::NAN], [1, 1], &["Y"]).unwrap();
    assert_eq!(
        n.convert_to_format(PixelFormat::Half, ColorEncoding::Linear).f16_data()[0],
        f16::ZERO
    );
}

#[test]
fn copy_rect_round_trip() {
    let img = make(5, 4, &["R", "G"], |x, y, c| (x * 3 + y * 7 + c as i32) as f32);
    let b = Bounds2i::new([1, 1], [4, 3]);
    let mut buf = vec![0.0; 3 * 2 * 2];
    img.copy_rect_out(b, &mut buf, clamp());
    assert_eq!(buf[0], img.get_channel([1, 1], 0, clamp()));
    assert_eq!(buf[11], img.get_channel([3, 2], 1, clamp()));
    let mut other = Image::new(PixelFormat::Float, [5, 4], &["R", "G"], ColorEncoding::Linear);
    other.copy_rect_in(b, &buf);
    for p in b.pixels() {
        assert_eq!(other.get_channels(p, clamp()), img.get_channels(p, clamp()));
    }
    // Outside with black wrap gives zeros; repeat wraps around.
    let mut buf = vec![1.0; 2];
    img.copy_rect_out(Bounds2i::new([-1, 0], [0, 1]), &mut buf, WrapMode::Black.into());
    assert_eq!(buf, [0.0, 0.0]);
    img.copy_rect_out(Bounds2i::new([-1, 0], [0, 1]), &mut buf, WrapMode::Repeat.into());
    assert_eq!(
        buf,
        [img.get_channel([4, 0], 0, clamp()), img.get_channel([4, 0], 1, clamp())]
    );
}

#[test]
fn average_and_nan_inf_checks() {
    let img = make(
        4,
        2,
        &["A", "B"],
        |x, y, c| if c == 0 { (x + 4 * y) as f32 } else { 2.0 },
    );
    let avg = img.average(&all(&img));
    assert_eq!(avg.0, vec![3.5, 2.0]);
    assert!(!img.has_any_nan_pixels() && !img.has_any_infinite_pixels());
    let mut d = img.f32_data().to_vec();
    d[3] = f32::INFINITY;
    let inf = Image::from_f32(d.clone(), [4, 2], &["A", "B"]).unwrap();
    assert!(inf.has_any_infinite_pixels() && !inf.has_any_nan_pixels());
    d[5] = f32::NAN;
    let nan = Image::from_f32(d, [4, 2], &["A", "B"]).unwrap();
    assert!(nan.has_any_nan_pixels());
    let st = nan.channel_stats(1);
    assert_eq!((st.n_inf, st.n_nan, st.n_valid), (1, 1, 6));
    assert_eq!((st.min, st.max, st.average()), (2.0, 2.0, 2.0));
    // 8-bit images never hold NaN or Inf.
    assert!(!nan
        .convert_to_format(PixelFormat::U256, ColorEncoding::Linear)
        .has_any_nan_pixels());
}

#[test]
fn error_metrics_of_known_images() {
    // a = 1 everywhere; b = 1 + d(x) with d = 0.1·x: closed-form means.
    let (w, h) = (8, 3);
    let a = make(w, h, &["R", "G"], |_, _, _| 1.0);
    let b = make(w, h, &["R", "G"], |x, _, c| 1.0 + 0.1 * x as f32 * (c + 1) as f32);
    let desc = all(&a);
    let xs: Vec<f64> = (0..w).map(|x| 0.1 * x as f64).collect();
    for c in 0..2usize {
        let k = (c + 1) as f64;
        let mae = xs.iter().map(|d| d * k).sum::<f64>() / w as f64;
        let mse = xs.iter().map(|d| (d * k).powi(2)).sum::<f64>() / w as f64;
        let mrse = xs
            .iter()
            .map(|d| (d * k).powi(2) / (1.0 + d * k + 0.01).powi(2))
            .sum::<f64>()
            / w as f64;
        let got_mae = a.mae(&desc, &b, None).unwrap()[c] as f64;
        let got_mse = a.mse(&desc, &b, None).unwrap()[c] as f64;
        let got_mrse = a.mrse(&desc, &b, None).unwrap()[c] as f64;
        assert!((got_mae - mae).abs() < 1e-6 * mae.max(1.0), "{got_mae} {mae}");
        assert!((got_mse - mse).abs() < 1e-6 * mse.max(1.0), "{got_mse} {mse}");
        // MRSE divides by the reference (here b).
        assert!((got_mrse - mrse).abs() < 1e-6, "{got_mrse} {mrse}");
    }
    // The error image holds the per-pixel terms.
    let mut err = Image::default();
    a.mse(&desc, &b, Some(&mut err)).unwrap();
    assert_eq!(err.channel_names(), ["R", "G"]);
    assert!((err.get_channel([5, 1], 1, clamp()) - (1.0f32 - 2.0).powi(2)).abs() < 1e-5);

    // Infinite terms are skipped but the divisor stays the pixel count.
    let mut d = a.f32_data().to_vec();
    d[0] = f32::INFINITY;
    let ai = Image::from_f32(d, [w, h], &["R", "G"]).unwrap();
    let zero = make(w, h, &["R", "G"], |_, _, _| 0.0);
    let mae = ai.mae(&desc, &zero, None).unwrap();
    assert!((mae[0] - (w * h - 1) as f32 / (w * h) as f32).abs() < 1e-6);
    assert_eq!(mae[1], 1.0);

    // The reference's channels are found by name, in any order.
    let swapped = b.select_channels(&b.get_channel_desc(&["G", "R"]).unwrap());
    assert_eq!(a.mse(&desc, &swapped, None).unwrap(), a.mse(&desc, &b, None).unwrap());
    let other = make(w, h, &["X", "Y"], |_, _, _| 0.0);
    assert!(matches!(
        a.mse(&desc, &other, None),
        Err(CompareError::MissingChannels(_))
    ));
    let small = make(2, 2, &["R", "G"], |_, _, _| 0.0);
    assert!(matches!(a.mae(&desc, &small, None), Err(CompareError::Resolution(..))));
}

#[test]
fn resample_weights_and_resize_up() {
    // Weights are normalised and symmetric for an exact 2x upsampling.
    let w = Image::resample_weights(4, 8);
    for r in &w {
        let s: f32 = r.weight.iter().sum();
        assert!((s - 1.0).abs() < 1e-6);
    }
    // Output pixel 2 is at source 1.25; pixel 3 at 1.75: mirror images.
    assert_eq!((w[2].first_pixel, w[3].first_pixel), (-1, 0));
    for j in 0..4 {
        assert!((w[2].weight[j] - w[3].weight[3 - j]).abs() < 1e-6);
    }
    // The windowed sinc: 1 at 0, 0 at the integers and beyond the radius.
    assert_eq!(windowed_sinc(0.0, 2.0, 2.0), 1.0);
    assert!(windowed_sinc(1.0, 2.0, 2.0).abs() < 1e-6);
    assert_eq!(windowed_sinc(2.5, 2.0, 2.0), 0.0);

    // A constant image stays constant (clamp, repeat); the result is float.
    let c = make(5, 3, &["R", "G"], |_, _, ch| 0.25 + ch as f32);
    for wrap in [WrapMode::Clamp, WrapMode::Repeat] {
        let up = c.float_resize_up([13, 8], wrap.into());
        assert_eq!(up.resolution(), [13, 8]);
        assert_eq!(up.format(), PixelFormat::Float);
        for v in up.f32_data().chunks(2) {
            assert!((v[0] - 0.25).abs() < 1e-5 && (v[1] - 1.25).abs() < 1e-5, "{v:?}");
        }
    }
    // Same resolution reproduces pixel centres (the sinc is 1 at 0 and 0 at
    // the other integers).
    let r = make(6, 4, &["Y"], |x, y, _| (x * 7 + y * 3) as f32);
    let same = r.float_resize_up([6, 4], WrapMode::Clamp.into());
    for (a, b) in same.f32_data().iter().zip(r.f32_data()) {
        assert!((a - b).abs() < 1e-4, "{a} {b}");
    }
    // Smaller target: empty.
    assert!(!r.float_resize_up([3, 4], clamp()).is_valid());
    // Negative results are clamped to 0: a dark pixel next to bright ones
    // would ring below zero.
    let spike = make(8, 1, &["Y"], |x, _, _| if x == 4 { 10.0 } else { 0.0 });
    let up = spike.float_resize_up([32, 1], clamp());
    assert!(up.f32_data().iter().all(|&v| v >= 0.0));
}

#[test]
fn pyramid_levels_are_box_averages() {
    let img = make(8, 4, &["Y", "Z"], |x, y, c| (x * x + 3 * y + c as i32) as f32);
    let pyr = Image::generate_pyramid(img.clone(), clamp());
    assert_eq!(pyr.len(), 4); // 8x4, 4x2, 2x1, 1x1
    let sizes: Vec<[i32; 2]> = pyr.iter().map(|l| l.resolution()).collect();
    assert_eq!(sizes, [[8, 4], [4, 2], [2, 1], [1, 1]]);
    assert_eq!(pyr[0], img);
    for l in 1..pyr.len() {
        let (prev, cur) = (&pyr[l - 1], &pyr[l]);
        let pr = prev.resolution();
        for y in 0..cur.resolution()[1] {
            for x in 0..cur.resolution()[0] {
                for c in 0..2 {
                    let (x0, y0) = (2 * x, 2 * y);
                    let x1 = if pr[0] == 1 { x0 } else { x0 + 1 };
                    let y1 = if pr[1] == 1 { y0 } else { y0 + 1 };
                    let g = |x, y| prev.get_channel([x, y], c, clamp());
                    let want = (g(x0, y0) + g(x1, y0) + g(x0, y1) + g(x1, y1)) / 4.0;
                    assert_eq!(cur.get_channel([x, y], c, clamp()), want);
                }
            }
        }
    }
    // The top of a power-of-two pyramid is the mean.
    let avg = img.average(&all(&img));
    assert!((pyr[3].get_channel([0, 0], 0, clamp()) - avg[0]).abs() < 1e-5);
    // Level counts: 1 + log2(max(w, h)) after rounding up to powers of two.
    for (w, h, n) in [(1, 1, 1), (2, 1, 2), (5, 3, 4), (16, 16, 5), (17, 2, 6), (1, 9, 5)] {
        let p = Image::generate_pyramid(make(w, h, &["Y"], |_, _, _| 0.5), clamp());
        assert_eq!(p.len(), n, "{w}x{h}");
        assert_eq!(p[n - 1].resolution(), [1, 1]);
        // A constant image stays constant at every level.
        for l in &p {
            assert!(l.f32_data().iter().all(|&v| (v - 0.5).abs() < 1e-5));
        }
    }
    // Levels keep the original format.
    let u = make(4, 4, &["Y"], |x, _, _| x as f32 / 4.0).convert_to_format(PixelFormat::U256, ColorEncoding::Srgb);
    let p = Image::generate_pyramid(u, clamp());
    assert!(p
        .iter()
        .all(|l| l.format() == PixelFormat::U256 && l.encoding() == ColorEncoding::Srgb));
    assert!(Image::generate_pyramid(Image::default(), clamp()).is_empty());
}

#[test]
fn gaussian_filter_normalised_and_separable() {
    let c = make(9, 7, &["R", "G", "B"], |_, _, ch| ch as f32 + 0.5);
    let desc = c.get_channel_desc(&["G", "B"]).unwrap();
    let f = c.gaussian_filter(&desc, 3, 1.5);
    assert_eq!(f.channel_names(), ["G", "B"]);
    for v in f.f32_data().chunks(2) {
        assert!((v[0] - 1.5).abs() < 1e-5 && (v[1] - 2.5).abs() < 1e-5);
    }
    // An impulse spreads into the outer product of the normalised 1D weights.
    let imp = make(9, 9, &["Y"], |x, y, _| if x == 4 && y == 4 { 1.0 } else { 0.0 });
    let f = imp.gaussian_filter(&all(&imp), 2, 1.0);
    let wts: Vec<f32> = (-2..=2).map(|d| gaussian(d as f32, 0.0, 1.0)).collect();
    let s: f32 = wts.iter().sum();
    for dy in -2i32..=2 {
        for dx in -2i32..=2 {
            let want = wts[(dx + 2) as usize] / s * wts[(dy + 2) as usize] / s;
            let got = f.get_channel([4 + dx, 4 + dy], 0, clamp());
            assert!((got - want).abs() < 1e-6, "{dx},{dy}: {got} vs {want}");
        }
    }
    assert_eq!(f.get_channel([1, 4], 0, clamp()), 0.0);
}

#[test]
fn lookups_bilerp_and_nearest() {
    // Bilinear interpolation reproduces a linear function inside the image.
    let img = make(
        6,
        5,
        &["U", "V"],
        |x, y, c| if c == 0 { x as f32 } else { 2.0 * y as f32 },
    );
    let p = [0.4f32, 0.5];
    let v = img.bilerp(p, clamp());
    assert!((v[0] - (0.4 * 6.0 - 0.5)).abs() < 1e-5);
    assert!((v[1] - 2.0 * (0.5 * 5.0 - 0.5)).abs() < 1e-5);
    let d = img.get_channel_desc(&["V"]).unwrap();
    assert_eq!(img.bilerp_desc(p, &d, clamp()).0, vec![v[1]]);
    // Nearest: the pixel containing the point.
    assert_eq!(img.lookup_nearest([0.51, 0.99], clamp()).0, vec![3.0, 8.0]);
    assert_eq!(img.lookup_nearest_desc([0.0, 0.0], &d, clamp()).0, vec![0.0]);
    assert_eq!(img.lookup_nearest([1.2, 0.0], WrapMode::Black.into()).0, vec![0.0, 0.0]);
}

#[test]
fn joint_bilateral_filter_respects_edges() {
    // Two flat regions split by a step in the joint channel: filtering keeps
    // each side's value; a constant stays constant.
    let img = make(10, 6, &["R", "D"], |x, _, c| {
        if c == 0 {
            if x < 5 {
                1.0
            } else {
                3.0
            }
        } else if x < 5 {
            0.0
        } else {
            100.0
        }
    });
    let r = img.get_channel_desc(&["R"]).unwrap();
    let dch = img.get_channel_desc(&["D"]).unwrap();
    let out = img.joint_bilateral_filter(&r, 3, [1.0, 1.0], &dch, &ImageChannelValues(vec![0.5]));
    for y in 0..6 {
        for x in 0..10 {
            let want = if x < 5 { 1.0 } else { 3.0 };
            assert!((out.get_channel([x, y], 0, clamp()) - want).abs() < 1e-5);
        }
    }
    // Without the joint term it is a plain blur: the edge mixes.
    let plain = img.joint_bilateral_filter(
        &r,
        3,
        [1.0, 1.0],
        &ImageChannelDesc::default(),
        &ImageChannelValues(vec![]),
    );
    let at_edge = plain.get_channel([4, 2], 0, clamp());
    assert!(at_edge > 1.1 && at_edge < 2.0, "{at_edge}");
}

#[test]
fn sampling_distribution_is_the_channel_average() {
    let img = make(3, 2, &["R", "G", "B"], |x, y, c| (x + y * 3) as f32 + c as f32);
    let d = img.get_sampling_distribution();
    assert_eq!(d.len(), 6);
    for y in 0..2 {
        for x in 0..3 {
            assert_eq!(d[(y * 3 + x) as usize], (x + y * 3) as f32 + 1.0);
        }
    }
}
