//! `imgtool splitn` (pbrt-v4 `cmd/imgtool.cpp` `splitn`, spec §1.2): a
//! side-by-side comparison image made of slanted vertical strips, one per
//! input, and optionally a second image of enlarged crops.
//!
//! As pbrt-v4: the inputs must agree in resolution, channels and colour
//! space (`checkImageCompatibility`); the composite has the first input's
//! format, channels and encoding. On row y the boundary after strip i (of
//! n) is at `x = (i+1)/n · w − (2y/h − 1) · w/15`, and 6 pixels centred on it
//! are black; the last image fills the rest of the row. Each `--crop x,y`
//! (at most 3) is a `--cropsize`² box (default 96) outlined on the
//! composite with a 5-pixel border in red, green or blue (0.8/0.15); the
//! crops image (float R, G, B on white) holds one row per crop and one
//! column per input, each crop framed in its colour, 6 pixels apart. Only
//! the colour space is kept in the metadata.
//!
//! Deviations: the crops image goes to `crops-<name>` in the output's
//! directory (pbrt-v4 prefixes the whole path, so `out/a.png` gives
//! `crops-out/a.png`; for a bare file name the two agree); `--cropsize`
//! applies to every crop wherever it is given (pbrt-v4 sizes each crop with
//! the value current when it is parsed, and lays out the crops image with
//! the last one); more than 3 crops, no input, or inputs without R, G, B
//! are errors (pbrt-v4 aborts on `CHECK`s); an incompatible input exits 1
//! (pbrt-v4 returns `false`, i.e. 0); boxes and strips are clipped to the
//! image (pbrt-v4 writes outside it).

use std::path::{Path, PathBuf};

use super::average::check_image_compatibility;
use super::{Ctx, Failure, Usage};
use crate::color::{ColorEncoding, RgbColorSpace};
use crate::image::{Image, ImageChannelDesc, ImageMetadata, PixelFormat, WrapMode};
use crate::util::args::{split_list, Arg, Args};
use crate::util::bounds::Bounds2i;
use crate::util::error::print_error;

pub static USAGE: Usage = Usage {
    usage: "splitn [options] <filenames>",
    description: "Generate a composite image from the specified images by taking\n    \
                  a strip of pixels from each image, in the order given. An additional\n    \
                  image of cropped regions of each of the images may be optionally\n    \
                  generated as well.",
    options: r#"
    --crop <x,y>       Upper-left coordinate of one of the crops. May be specified
                       multiple times.
    --cropsize <n>     Pixel extent of crops in x and y. Default: 96
    --outfile <name>   Filename to store final image in. Crop images are stored in
                       the file "crops-<name>".
"#,
};

/// The slope constant of the strip boundaries and the separator width.
const SLOPE: f32 = 15.0;
const PAD: i32 = 6;
const BORDER: i32 = 5;
const EDGE_COLORS: [[f32; 3]; 3] = [[0.8, 0.15, 0.15], [0.15, 0.8, 0.15], [0.15, 0.15, 0.8]];

/// Fills the `border`-pixel frame around box `b` with `rgb`, clipped to the
/// image.
fn draw_box(image: &mut Image, desc: &ImageChannelDesc, b: Bounds2i, border: i32, rgb: [f32; 3]) {
    let outer = Bounds2i::new([b.min[0] - border, b.min[1] - border], [b.max[0] + border, b.max[1] + border]);
    let clip = outer.intersect(&Bounds2i::new([0, 0], image.resolution()));
    for p in clip.pixels() {
        if !b.inside_exclusive(p) {
            image.set_channels_desc(p, desc, &rgb);
        }
    }
}

/// `crops-<file name>` beside `outfile`.
fn crops_path(outfile: &str) -> PathBuf {
    let path = Path::new(outfile);
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!("crops-{name}"))
}

pub fn run(argv: &[String], ctx: &mut Ctx) -> Result<i32, Failure> {
    if argv.is_empty() {
        return Err(Failure::Usage("no filenames provided to \"splitn\"?".into()));
    }
    let mut outfile = String::new();
    let mut infiles: Vec<String> = Vec::new();
    let mut crop_origins: Vec<[i32; 2]> = Vec::new();
    let mut crop_size: i32 = 96;
    let mut args = Args::new(argv.iter().cloned());
    while let Some(arg) = args.next() {
        match arg {
            Arg::Option(raw) => {
                if args.set("outfile", &mut outfile)? || args.set("cropsize", &mut crop_size)? {
                } else if let Some(c) = args.value::<String>("crop")? {
                    match split_list::<i32>(&c) {
                        Some(v) if v.len() == 2 => crop_origins.push([v[0], v[1]]),
                        _ => return Err(Failure::Usage("2 values not provided to --crop".into())),
                    }
                } else {
                    return Err(Failure::Usage(format!("{raw}: unknown command flag")));
                }
            }
            Arg::Positional(p) => infiles.push(p),
        }
    }
    if outfile.is_empty() {
        return Err(Failure::Usage("--outfile not provided for \"splitn\"".into()));
    }
    if infiles.is_empty() {
        return Err(Failure::Usage("no filenames provided to \"splitn\"?".into()));
    }
    if crop_origins.len() > EDGE_COLORS.len() {
        return Err(Failure::Usage(format!("at most {} crops may be given.", EDGE_COLORS.len())));
    }
    if crop_size < 1 {
        return Err(Failure::Usage(format!("--cropsize must be at least 1 (got {crop_size})")));
    }
    let crops: Vec<Bounds2i> = crop_origins
        .iter()
        .map(|c| Bounds2i::new(*c, [c[0].saturating_add(crop_size), c[1].saturating_add(crop_size)]))
        .collect();

    let mut images: Vec<Image> = Vec::new();
    let mut color_space: &'static RgbColorSpace = RgbColorSpace::srgb();
    for (i, file) in infiles.iter().enumerate() {
        let read = super::average::read_image(Path::new(file), ctx.err)?;
        let cs = read.metadata.get_color_space();
        if i == 0 {
            color_space = cs;
        } else if !check_image_compatibility(ctx.err, &infiles[0], &images[0], color_space, file, &read.image, cs) {
            return Ok(1);
        }
        if read.image.get_channel_desc(&["R", "G", "B"]).is_err() {
            print_error(ctx.err, &format!("{file}: doesn't have R, G, B channels."));
            return Ok(1);
        }
        images.push(read.image);
    }

    let first = &images[0];
    let [w, h] = first.resolution();
    let names: Vec<&str> = first.channel_names().iter().map(String::as_str).collect();
    let mut result = Image::new(first.format(), [w, h], &names, first.encoding());
    let nc = result.n_channels();
    let n = images.len();
    let clamp = WrapMode::Clamp.into();
    let zeros = vec![0.0f32; nc];
    for y in 0..h {
        let mut x = 0i32;
        for (i, im) in images.iter().enumerate() {
            let copy_to = |result: &mut Image, from: i32, to: i32| {
                for xx in from.max(0)..to.min(w) {
                    result.set_channels([xx, y], &im.get_channels([xx, y], clamp).0);
                }
            };
            if i + 1 == n {
                copy_to(&mut result, x, w);
                x = w;
            } else {
                let x1 = ((i + 1) as f32 / n as f32 * w as f32
                    + (2.0 * (y as f32 / h as f32) - 1.0) * w as f32 / -SLOPE) as i32;
                let strip_end = x1 - PAD / 2;
                copy_to(&mut result, x, strip_end);
                x = x.max(strip_end);
                let pad_end = x1 + PAD / 2;
                for xx in x.max(0)..pad_end.min(w) {
                    result.set_channels([xx, y], &zeros);
                }
                x = x.max(pad_end);
            }
        }
    }

    // The crops image, white, with each crop of each image framed.
    let cell = crop_size as i64 + 2 * BORDER as i64;
    let extent = |count: i64| (cell * count + PAD as i64 * (count - 1)).max(1);
    let (x_res, y_res) = (extent(n as i64), extent(crops.len() as i64));
    if x_res * y_res > 1 << 28 {
        return Err(Failure::Usage(format!(
            "the crops image would be {x_res}x{y_res} pixels; use a smaller --cropsize"
        )));
    }
    let (cell, x_res, y_res) = (cell as i32, x_res as i32, y_res as i32);
    let mut crops_image = Image::new(PixelFormat::Float, [x_res, y_res], &["R", "G", "B"], ColorEncoding::Linear);
    crops_image.f32_data_mut().fill(1.0);
    let crops_desc = ImageChannelDesc { offset: vec![0, 1, 2] };
    let result_desc =
        result.get_channel_desc(&["R", "G", "B"]).map_err(|e| Failure::Fatal(format!("{}: {e}", infiles[0])))?;
    for (c, crop) in crops.iter().enumerate() {
        draw_box(&mut result, &result_desc, *crop, BORDER, EDGE_COLORS[c]);
        for (i, im) in images.iter().enumerate() {
            let y0 = c as i32 * (cell + PAD);
            let x0 = i as i32 * (cell + PAD);
            let inner = Bounds2i::new([x0 + BORDER, y0 + BORDER], [x0 + BORDER + crop_size, y0 + BORDER + crop_size]);
            draw_box(&mut crops_image, &crops_desc, inner, BORDER, EDGE_COLORS[c]);
            let desc =
                im.get_channel_desc(&["R", "G", "B"]).map_err(|e| Failure::Fatal(format!("{}: {e}", infiles[i])))?;
            for p in crop.pixels() {
                let out = [inner.min[0] + (p[0] - crop.min[0]), inner.min[1] + (p[1] - crop.min[1])];
                let v = im.get_channels_desc(p, &desc, clamp);
                crops_image.set_channels_desc(out, &crops_desc, &v.0);
            }
        }
    }

    let metadata = ImageMetadata { color_space: Some(color_space), ..Default::default() };
    super::average::write_image(&result, &metadata, Path::new(&outfile), ctx.err)?;
    if !crops.is_empty() {
        super::average::write_image(&crops_image, &metadata, &crops_path(&outfile), ctx.err)?;
    }
    Ok(0)
}

#[cfg(test)]
mod tests {
    use super::crops_path;
    use std::path::PathBuf;

    #[test]
    fn crops_file_sits_beside_the_output() {
        assert_eq!(crops_path("a.png"), PathBuf::from("crops-a.png"));
        assert_eq!(crops_path("out/dir/a.exr"), PathBuf::from("out/dir/crops-a.exr"));
    }
}
