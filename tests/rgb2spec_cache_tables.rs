//! The standard colour spaces load their renderer tables from the table
//! cache (`PBRT_RGB2SPEC_CACHE`). Its own test binary, so that setting the
//! environment variable races with no other test.

mod common;

use pbrt::color::rgb2spec::{cache_file_name, Rgb2SpecGamut, RgbToSpectrumTable, RENDER_RES};
use pbrt::color::RgbColorSpace;

#[test]
fn standard_spaces_attach_their_cached_tables() {
    let dir = common::temp_dir("rgb2spec-tables");
    // A valid res-64 sRGB table whose coefficients are all zero, so every
    // non-grey lookup is the sigmoid of 0: 1/2 at every wavelength (an
    // optimised table would give the RGB's own spectrum instead).
    let r = RENDER_RES;
    let nodes: Vec<f32> = (0..r).map(|i| i as f32 / (r - 1) as f32).collect();
    let t = RgbToSpectrumTable::from_parts(Rgb2SpecGamut::Srgb, r, nodes, &vec![0.0; 9 * r * r * r]).unwrap();
    std::fs::write(dir.join(cache_file_name(Rgb2SpecGamut::Srgb, r)), t.to_bytes()).unwrap();
    std::env::set_var("PBRT_RGB2SPEC_CACHE", dir.path());

    let srgb = RgbColorSpace::srgb();
    assert!(srgb.albedo_spectrum([0.2, 0.5, 0.8]).is_none(), "nothing attached before loading");
    let loaded = srgb.load_rgb_to_spectrum_table().unwrap();
    assert_eq!(loaded, &t, "the cached table, not a freshly optimised one");
    assert!(std::ptr::eq(srgb.load_rgb_to_spectrum_table().unwrap(), loaded), "loaded once");
    let albedo = srgb.albedo_spectrum([0.2, 0.5, 0.8]).unwrap();
    for l in [400.0, 550.0, 700.0] {
        assert!((albedo.eval(l) - 0.5).abs() < 1e-6);
    }
    // A space of one's own has no standard table to load.
    let d65 = pbrt::spectrum::named::get("stdillum-D65").unwrap();
    let own = RgbColorSpace::new([0.6, 0.3], [0.3, 0.6], [0.15, 0.06], d65, None).unwrap();
    assert!(own.load_rgb_to_spectrum_table().is_err());
}
