//! `imgtool whitebalance` (pbrt-v4 `cmd/imgtool.cpp` `whitebalance`, spec
//! §1.2): von Kries white balance of an image's R, G, B channels.
//!
//! As pbrt-v4: exactly one source white is given, by `--illuminant <name>`
//! (the named spectrum `stdillum-<name>`: A, D50, D65, F1 … F12), by
//! `--temperature T` (the CIE daylight illuminant `Spectra::D(T)`, which
//! below 4000 K is a blackbody), or by `--primaries x,y` (its chromaticity).
//! A temperature ≤ 0 or an x of 0 counts as not given. The pixels are
//! mapped by `RGB_from_XYZ · WB(src → w) · XYZ_from_RGB` of the image's
//! colour space, whose white w is the target (Bradford cone scaling,
//! `color::white_balance`). Other channels, the format and the metadata are
//! kept.

use std::path::Path;

use super::{Ctx, Failure, Usage};
use crate::color::colorspace::xyz_to_xy;
use crate::color::white_balance;
use crate::image::WrapMode;
use crate::spectrum::{daylight, named, spectrum_to_xyz};
use crate::util::args::{Arg, Args};
use crate::util::error::print_error;

pub static USAGE: Usage = Usage {
    usage: "whitebalance [options] <filename>",
    description: "Apply white balancing to the specified image.",
    options: r#"
    --illuminant <n>   Apply white balance for the given standard illuminant
                       (e.g. D65, D50, A, F1, F2, ...)
    --outfile <name>   Filename to store result image.
    --primaries <x,y>  Apply white balance for the primaries (x,y).
    --temperature <T>  Apply white balance for a color temperature T.
"#,
};

/// The chromaticity of the source white for `--illuminant` (`Err`: pbrt-v4's
/// message).
pub(super) fn illuminant_white(name: &str) -> Result<[f32; 2], String> {
    let full = format!("stdillum-{name}");
    match named::get(&full) {
        Some(s) => Ok(xyz_to_xy(spectrum_to_xyz(s))),
        None => Err(format!("{full}: illuminant unknown.")),
    }
}

/// The chromaticity of the CIE daylight illuminant at `t` K.
pub(super) fn temperature_white(t: f32) -> [f32; 2] {
    xyz_to_xy(spectrum_to_xyz(&daylight(t)))
}

pub fn run(argv: &[String], ctx: &mut Ctx) -> Result<i32, Failure> {
    let (mut infile, mut outfile) = (String::new(), String::new());
    let mut temperature: f32 = 0.0;
    let mut xy: [f32; 2] = [0.0, 0.0];
    let mut illuminant = String::new();
    let mut args = Args::new(argv.iter().cloned());
    while let Some(arg) = args.next() {
        match arg {
            Arg::Option(raw) => {
                if !(args.set("outfile", &mut outfile)?
                    || args.set("primaries", &mut xy)?
                    || args.set("illuminant", &mut illuminant)?
                    || args.set("temperature", &mut temperature)?)
                {
                    return Err(Failure::Usage(format!("argument {raw} invalid")));
                }
            }
            Arg::Positional(p) if infile.is_empty() && !p.starts_with('-') => infile = p,
            Arg::Positional(p) => return Err(Failure::Usage(format!("argument {p} invalid"))),
        }
    }
    if outfile.is_empty() {
        return Err(Failure::Usage("--outfile must be specified".into()));
    }
    if infile.is_empty() {
        return Err(Failure::Usage("input filename must be specified".into()));
    }
    let given = [!illuminant.is_empty(), temperature > 0.0, xy[0] != 0.0];
    match given.iter().filter(|&&g| g).count() {
        0 => return Err(Failure::Usage("must provide one of --illuminant, --primaries, or --temperature".into())),
        1 => {}
        _ => return Err(Failure::Usage("can only provide one of --illuminant, --primaries, --temperature".into())),
    }

    let mut read = super::average::read_image(Path::new(&infile), ctx.err)?;
    let image = &mut read.image;
    let Ok(desc) = image.get_channel_desc(&["R", "G", "B"]) else {
        print_error(ctx.err, &format!("{infile}: doesn't have R, G, B channels."));
        return Ok(1);
    };
    let cs = read.metadata.get_color_space();
    let src_white = if !illuminant.is_empty() {
        match illuminant_white(&illuminant) {
            Ok(w) => w,
            Err(msg) => {
                print_error(ctx.err, &msg);
                return Ok(1);
            }
        }
    } else if temperature > 0.0 {
        temperature_white(temperature)
    } else {
        xy
    };
    let m = cs.rgb_from_xyz * white_balance(src_white, cs.w) * cs.xyz_from_rgb;
    let clamp = WrapMode::Clamp.into();
    for y in 0..image.resolution()[1] {
        for x in 0..image.resolution()[0] {
            let v = image.get_channels_desc([x, y], &desc, clamp);
            let rgb = m.mul_vec([v[0], v[1], v[2]]);
            image.set_channels_desc([x, y], &desc, &rgb);
        }
    }
    super::average::write_image(image, &read.metadata, Path::new(&outfile), ctx.err)?;
    Ok(0)
}
