//! Whole-image operations (pbrt-v4 `util/image.cpp`, book §B.5): format
//! conversion, channel selection, crop, rectangle copies, flips, averages,
//! NaN/Inf checks, the error metrics behind `imgtool diff` and `error`
//! (MAE, MSE, MRSE), Gaussian and joint bilateral filters, resampling up
//! with pbrt-v4's windowed-sinc weights, MIP pyramids, nearest and bilinear
//! lookups of all channels, the plain sampling distribution, and per-channel
//! statistics (`imgtool info`).
//!
//! Semantics follow pbrt-v4 function by function (each method names its
//! counterpart). Whole-image loops run over rows with rayon; sums are taken
//! per row in `f64` and the row sums added in row order, so results do not
//! depend on the thread count. Deviations, all deliberate:
//! - Gaussian weights use `exp`, where pbrt-v4 uses its `FastExp`
//!   approximation (the weights are normalised, so the difference is
//!   rounding).
//! - pbrt-v4's `JointBilateralFilter` nests the `dx` loop twice (the inner
//!   one shadows the outer), which multiplies both the weighted sum and the
//!   weight sum by `2·halfWidth − 1`; the single loop here gives the same
//!   ratio.
//! - The error image of `mae`/`mse`/`mrse` is named after the selected
//!   channels (pbrt-v4 names it after all channels of the image but fills
//!   only the first `desc.len()`; the two agree when every channel is
//!   selected, which is how `imgtool diff` calls them).
//! - Bad arguments (a crop with no area, mismatched resolutions, missing
//!   channels) give an empty image or an error instead of pbrt-v4's CHECK
//!   failures.

use half::f16;
use rayon::prelude::*;

use super::{remap_pixel_coords, Image, ImageChannelDesc, ImageChannelValues, PixelFormat, WrapMode, WrapMode2D};
use crate::color::ColorEncoding;
use crate::util::bounds::{Bounds2, Bounds2i};

/// Why two images could not be compared.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CompareError {
    /// pbrt-v4's `Channels not found in image: ...` (`Image::MSE`).
    #[error("Channels not found in image: [ {} ]", .0.join(", "))]
    MissingChannels(Vec<String>),
    #[error("image resolutions differ: ({}, {}) vs. ({}, {})", .0[0], .0[1], .1[0], .1[1])]
    Resolution([i32; 2], [i32; 2]),
}

/// One filter tap set of [`Image::resample_weights`] (pbrt-v4
/// `ResampleWeight`): four consecutive source pixels from `first_pixel`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ResampleWeight {
    pub first_pixel: i32,
    pub weight: [f32; 4],
}

/// Statistics of one channel over the finite values (what `imgtool info`
/// prints): NaNs and infinities are counted, not included.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChannelStats {
    /// Smallest finite value; `+inf` when there is none.
    pub min: f32,
    /// Largest finite value; `-inf` when there is none.
    pub max: f32,
    /// Sum of the finite values, in `f64`.
    pub sum: f64,
    pub n_valid: u64,
    pub n_nan: u64,
    pub n_inf: u64,
}

impl ChannelStats {
    fn empty() -> ChannelStats {
        ChannelStats {
            min: f32::INFINITY,
            max: f32::NEG_INFINITY,
            sum: 0.0,
            n_valid: 0,
            n_nan: 0,
            n_inf: 0,
        }
    }
    fn add(&mut self, v: f32) {
        if v.is_nan() {
            self.n_nan += 1;
        } else if v.is_infinite() {
            self.n_inf += 1;
        } else {
            // std::min / std::max of pbrt-v4: a value only replaces the
            // current one when strictly smaller / larger.
            if v < self.min {
                self.min = v;
            }
            if v > self.max {
                self.max = v;
            }
            self.sum += v as f64;
            self.n_valid += 1;
        }
    }
    fn merge(mut self, o: &ChannelStats) -> ChannelStats {
        if o.min < self.min {
            self.min = o.min;
        }
        if o.max > self.max {
            self.max = o.max;
        }
        self.sum += o.sum;
        self.n_valid += o.n_valid;
        self.n_nan += o.n_nan;
        self.n_inf += o.n_inf;
        self
    }
    /// The mean of the finite values (NaN when there are none).
    pub fn average(&self) -> f64 {
        self.sum / self.n_valid as f64
    }
}

/// pbrt-v4 `Gaussian(x, mu, sigma)`: the normal density.
pub fn gaussian(x: f32, mu: f32, sigma: f32) -> f32 {
    1.0 / (2.0 * std::f32::consts::PI * sigma * sigma).sqrt() * (-(x - mu) * (x - mu) / (2.0 * sigma * sigma)).exp()
}

/// pbrt-v4 `SinXOverX`.
fn sin_x_over_x(x: f32) -> f32 {
    if 1.0 - x * x == 1.0 {
        return 1.0;
    }
    x.sin() / x
}

/// pbrt-v4 `WindowedSinc(x, radius, tau)`: `sinc(x)·sinc(x/tau)` inside the
/// radius (the Lanczos window), 0 outside.
pub fn windowed_sinc(x: f32, radius: f32, tau: f32) -> f32 {
    if x.abs() > radius {
        return 0.0;
    }
    let pi = std::f32::consts::PI;
    sin_x_over_x(pi * x) * sin_x_over_x(pi * x / tau)
}

fn is_power_of_2(v: i32) -> bool {
    v > 0 && (v & (v - 1)) == 0
}

fn round_up_pow2(v: i32) -> Option<i32> {
    if v <= 0 {
        return None;
    }
    (v as u32)
        .checked_next_power_of_two()
        .and_then(|p| i32::try_from(p).ok())
}

fn log2_int(v: i32) -> i32 {
    31 - (v.max(1) as u32).leading_zeros() as i32
}

impl Image {
    /// Reads row `y` of every channel as linear floats into `out`
    /// (`width·n_channels` values).
    pub(crate) fn row_linear(&self, y: usize, out: &mut [f32]) {
        let n = self.width() * self.n_channels();
        let start = y * n;
        match self.format {
            PixelFormat::U256 => {
                for (o, &v) in out.iter_mut().zip(&self.p8[start..start + n]) {
                    *o = self.encoding.to_linear_u8(v);
                }
            }
            PixelFormat::Half => {
                for (o, &v) in out.iter_mut().zip(&self.p16[start..start + n]) {
                    *o = v.to_f32();
                }
            }
            PixelFormat::Float => out[..n].copy_from_slice(&self.p32[start..start + n]),
        }
    }

    /// Every value, linear, in storage order (a copy for 8-bit and half
    /// images, borrowed for float ones).
    pub(crate) fn linear_values(&self) -> std::borrow::Cow<'_, [f32]> {
        match self.format {
            PixelFormat::Float => std::borrow::Cow::Borrowed(&self.p32),
            PixelFormat::Half => std::borrow::Cow::Owned(self.p16.par_iter().map(|v| v.to_f32()).collect()),
            PixelFormat::U256 => {
                let enc = self.encoding;
                std::borrow::Cow::Owned(self.p8.par_iter().map(|&v| enc.to_linear_u8(v)).collect())
            }
        }
    }

    /// The image with the same pixels in another format (pbrt-v4
    /// `ConvertToFormat`); `encoding` is used when the new format is 8-bit.
    /// Values go through linear floats; NaN becomes 0 as in `set_channel`.
    pub fn convert_to_format(&self, format: PixelFormat, encoding: ColorEncoding) -> Image {
        if format == self.format {
            return self.clone();
        }
        let names: Vec<&str> = self.channel_names.iter().map(|s| s.as_str()).collect();
        let mut out = Image::new(format, self.resolution, &names, encoding);
        let src = self.linear_values();
        let fix = |v: f32| if v.is_nan() { 0.0 } else { v };
        match format {
            PixelFormat::Float => out
                .p32
                .par_iter_mut()
                .zip(src.par_iter())
                .for_each(|(o, &v)| *o = fix(v)),
            PixelFormat::Half => out
                .p16
                .par_iter_mut()
                .zip(src.par_iter())
                .for_each(|(o, &v)| *o = f16::from_f32(fix(v))),
            PixelFormat::U256 => {
                let enc = out.encoding;
                out.p8
                    .par_iter_mut()
                    .zip(src.par_iter())
                    .for_each(|(o, &v)| *o = enc.from_linear_u8(fix(v)))
            }
        }
        out
    }

    /// A new image of the selected channels, in the order given, same format
    /// and encoding (pbrt-v4 `SelectChannels`). Offsets past the last
    /// channel are dropped.
    pub fn select_channels(&self, desc: &ImageChannelDesc) -> Image {
        let nc = self.n_channels();
        let offs: Vec<usize> = desc.offset.iter().copied().filter(|&o| o < nc).collect();
        let names: Vec<&str> = offs.iter().map(|&o| self.channel_names[o].as_str()).collect();
        let mut out = Image::new(self.format, self.resolution, &names, self.encoding);
        let no = offs.len();
        if nc == 0 || no == 0 {
            return out;
        }
        fn pick<T: Copy + Send + Sync>(src: &[T], dst: &mut [T], nc: usize, offs: &[usize]) {
            let no = offs.len();
            dst.par_chunks_mut(no * 1024)
                .zip(src.par_chunks(nc * 1024))
                .for_each(|(d, s)| {
                    for (dp, sp) in d.chunks_exact_mut(no).zip(s.chunks_exact(nc)) {
                        for (k, &o) in offs.iter().enumerate() {
                            dp[k] = sp[o];
                        }
                    }
                });
        }
        match self.format {
            PixelFormat::U256 => pick(&self.p8, &mut out.p8, nc, &offs),
            PixelFormat::Half => pick(&self.p16, &mut out.p16, nc, &offs),
            PixelFormat::Float => pick(&self.p32, &mut out.p32, nc, &offs),
        }
        out
    }

    /// The pixels of `bounds` as a new image (pbrt-v4 `Crop`); pixels outside
    /// this image are read with clamping, as pbrt-v4's `GetChannel` does by
    /// default. Bounds with no area give an empty image.
    pub fn crop(&self, bounds: Bounds2i) -> Image {
        let names: Vec<&str> = self.channel_names.iter().map(|s| s.as_str()).collect();
        if bounds.area() <= 0 {
            return Image::new(self.format, [0, 0], &names, self.encoding);
        }
        let d = bounds.diagonal();
        let mut out = Image::new(self.format, d, &names, self.encoding);
        let nc = self.n_channels();
        let inside = bounds.min[0] >= 0
            && bounds.min[1] >= 0
            && bounds.max[0] <= self.resolution[0]
            && bounds.max[1] <= self.resolution[1];
        if inside {
            // Same format: copy the raw values row by row.
            let (w, sw) = (d[0] as usize * nc, self.width() * nc);
            let x0 = bounds.min[0] as usize * nc;
            let y0 = bounds.min[1] as usize;
            fn rows<T: Copy + Send + Sync>(src: &[T], dst: &mut [T], w: usize, sw: usize, x0: usize, y0: usize) {
                if w == 0 {
                    return;
                }
                dst.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
                    let s = (y0 + y) * sw + x0;
                    row.copy_from_slice(&src[s..s + w]);
                });
            }
            match self.format {
                PixelFormat::U256 => rows(&self.p8, &mut out.p8, w, sw, x0, y0),
                PixelFormat::Half => rows(&self.p16, &mut out.p16, w, sw, x0, y0),
                PixelFormat::Float => rows(&self.p32, &mut out.p32, w, sw, x0, y0),
            }
            return out;
        }
        for p in bounds.pixels() {
            for c in 0..nc {
                let v = self.get_channel_clamp(p, c);
                out.set_channel([p[0] - bounds.min[0], p[1] - bounds.min[1]], c, v);
            }
        }
        out
    }

    /// Copies the pixels of `extent` (all channels, linear) into `buf`, row
    /// by row (pbrt-v4 `CopyRectOut`); pixels outside the image follow the
    /// wrap mode (black gives 0). `buf` must hold `area·n_channels` values;
    /// a shorter buffer receives what fits.
    pub fn copy_rect_out(&self, extent: Bounds2i, buf: &mut [f32], wrap: WrapMode2D) {
        let nc = self.n_channels();
        let mut i = 0;
        for p in extent.pixels() {
            let mut q = p;
            let ok = remap_pixel_coords(&mut q, self.resolution, wrap);
            for c in 0..nc {
                if i >= buf.len() {
                    return;
                }
                buf[i] = if ok {
                    self.get_channel(q, c, WrapMode::Clamp.into())
                } else {
                    0.0
                };
                i += 1;
            }
        }
    }

    /// Writes `buf` (row by row, all channels, linear) into the pixels of
    /// `extent` (pbrt-v4 `CopyRectIn`); pixels outside the image are clamped
    /// onto its edge, as pbrt-v4 does.
    pub fn copy_rect_in(&mut self, extent: Bounds2i, buf: &[f32]) {
        if !self.is_valid() {
            return;
        }
        let nc = self.n_channels();
        let mut it = buf.iter();
        for p in extent.pixels() {
            let mut q = p;
            remap_pixel_coords(&mut q, self.resolution, WrapMode::Clamp.into());
            for c in 0..nc {
                let Some(&v) = it.next() else { return };
                self.set_channel(q, c, v);
            }
        }
    }

    /// Flips the image upside down in place (pbrt-v4 `FlipY`).
    pub fn flip_y(&mut self) {
        let row = self.width() * self.n_channels();
        let h = self.height();
        if row == 0 || h < 2 {
            return;
        }
        fn flip<T: Send>(v: &mut [T], row: usize, h: usize) {
            let (top, bottom) = v.split_at_mut(row * (h / 2));
            // `bottom` starts at the middle row for odd heights.
            let skip = if h % 2 == 1 { row } else { 0 };
            let bottom = &mut bottom[skip..];
            top.par_chunks_mut(row)
                .zip(bottom.par_chunks_mut(row).rev())
                .for_each(|(a, b)| a.swap_with_slice(b));
        }
        match self.format {
            PixelFormat::U256 => flip(&mut self.p8, row, h),
            PixelFormat::Half => flip(&mut self.p16, row, h),
            PixelFormat::Float => flip(&mut self.p32, row, h),
        }
    }

    /// Sums per row in parallel (in `f64`), then over rows in order.
    fn sum_rows<F>(&self, n: usize, f: F) -> Vec<f64>
    where
        F: Fn(usize, &[f32], &mut [f64]) + Sync,
    {
        let w = self.width() * self.n_channels();
        let rows: Vec<Vec<f64>> = (0..self.height())
            .into_par_iter()
            .map_init(
                || vec![0.0f32; w],
                |buf, y| {
                    self.row_linear(y, buf);
                    let mut acc = vec![0.0f64; n];
                    f(y, buf, &mut acc);
                    acc
                },
            )
            .collect();
        let mut total = vec![0.0f64; n];
        for r in rows {
            for (t, v) in total.iter_mut().zip(r) {
                *t += v;
            }
        }
        total
    }

    /// The mean of each selected channel over all pixels (pbrt-v4
    /// `Average`).
    pub fn average(&self, desc: &ImageChannelDesc) -> ImageChannelValues {
        let nc = self.n_channels();
        let offs = desc.offset.clone();
        let sums = self.sum_rows(offs.len(), |_, row, acc| {
            for px in row.chunks_exact(nc.max(1)) {
                for (k, &o) in offs.iter().enumerate() {
                    acc[k] += px.get(o).copied().unwrap_or(0.0) as f64;
                }
            }
        });
        let n = self.resolution[0] as f32 * self.resolution[1] as f32;
        ImageChannelValues(sums.iter().map(|&s| (s / n as f64) as f32).collect())
    }

    /// True if any value is infinite; always false for 8-bit images (pbrt-v4
    /// `HasAnyInfinitePixels`).
    pub fn has_any_infinite_pixels(&self) -> bool {
        match self.format {
            PixelFormat::U256 => false,
            PixelFormat::Half => self.p16.par_iter().any(|v| v.is_infinite()),
            PixelFormat::Float => self.p32.par_iter().any(|v| v.is_infinite()),
        }
    }

    /// True if any value is NaN; always false for 8-bit images (pbrt-v4
    /// `HasAnyNaNPixels`).
    pub fn has_any_nan_pixels(&self) -> bool {
        match self.format {
            PixelFormat::U256 => false,
            PixelFormat::Half => self.p16.par_iter().any(|v| v.is_nan()),
            PixelFormat::Float => self.p32.par_iter().any(|v| v.is_nan()),
        }
    }

    /// Per-channel statistics over the finite values (what `imgtool info`
    /// prints for each channel).
    pub fn channel_stats(&self, c: usize) -> ChannelStats {
        let nc = self.n_channels();
        if c >= nc {
            return ChannelStats::empty();
        }
        let w = self.width() * nc;
        let rows: Vec<ChannelStats> = (0..self.height())
            .into_par_iter()
            .map_init(
                || vec![0.0f32; w],
                |buf, y| {
                    self.row_linear(y, buf);
                    let mut s = ChannelStats::empty();
                    for px in buf.chunks_exact(nc) {
                        s.add(px[c]);
                    }
                    s
                },
            )
            .collect();
        rows.iter().fold(ChannelStats::empty(), |a, r| a.merge(r))
    }

    /// Shared body of the three metrics: `err(v, ref)` per value, skipped
    /// when infinite, summed per channel and divided by the pixel count.
    fn error_metric(
        &self,
        desc: &ImageChannelDesc,
        reference: &Image,
        error_image: Option<&mut Image>,
        err: impl Fn(f64, f64) -> f64 + Sync,
    ) -> Result<ImageChannelValues, CompareError> {
        let names = self.channel_names_desc(desc);
        let name_refs: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
        if names.len() != desc.len() {
            return Err(CompareError::MissingChannels(names));
        }
        let ref_desc = reference
            .get_channel_desc(&name_refs)
            .map_err(|_| CompareError::MissingChannels(names.clone()))?;
        if self.resolution != reference.resolution {
            return Err(CompareError::Resolution(self.resolution, reference.resolution));
        }
        let n = desc.len();
        let (nc, rnc) = (self.n_channels(), reference.n_channels());
        let (w, rw) = (self.width() * nc, reference.width() * rnc);
        let width = self.width();
        let want_errors = error_image.is_some();
        let rows: Vec<(Vec<f64>, Vec<f32>)> = (0..self.height())
            .into_par_iter()
            .map_init(
                || (vec![0.0f32; w], vec![0.0f32; rw]),
                |(a, b), y| {
                    self.row_linear(y, a);
                    reference.row_linear(y, b);
                    let mut acc = vec![0.0f64; n];
                    let mut errs = vec![0.0f32; if want_errors { width * n } else { 0 }];
                    for x in 0..width {
                        for c in 0..n {
                            let v = a[x * nc + desc.offset[c]] as f64;
                            let r = b[x * rnc + ref_desc.offset[c]] as f64;
                            let e = err(v, r);
                            if e.is_infinite() {
                                continue;
                            }
                            acc[c] += e;
                            if !errs.is_empty() {
                                errs[x * n + c] = e as f32;
                            }
                        }
                    }
                    (acc, errs)
                },
            )
            .collect();
        let mut sums = vec![0.0f64; n];
        for (acc, _) in &rows {
            for (s, v) in sums.iter_mut().zip(acc) {
                *s += v;
            }
        }
        if let Some(ei) = error_image {
            let mut data = Vec::with_capacity(width * self.height() * n);
            for (_, errs) in rows {
                data.extend(errs.into_iter().map(|e| if e.is_nan() { 0.0 } else { e }));
            }
            *ei = Image::from_f32(data, self.resolution, &name_refs).unwrap_or_default();
        }
        let npix = self.resolution[0] as f32 * self.resolution[1] as f32;
        Ok(ImageChannelValues(
            sums.iter().map(|&s| (s / npix as f64) as f32).collect(),
        ))
    }

    /// Mean absolute error per selected channel against `reference`
    /// (pbrt-v4 `MAE`): `|v − r|` summed in `f64`, infinite terms skipped,
    /// divided by the full pixel count. The reference's channels are found
    /// by name. `error_image` receives the per-pixel errors (float, one
    /// channel per selected channel; skipped terms are 0).
    pub fn mae(
        &self,
        desc: &ImageChannelDesc,
        reference: &Image,
        error_image: Option<&mut Image>,
    ) -> Result<ImageChannelValues, CompareError> {
        self.error_metric(desc, reference, error_image, |v, r| (v - r).abs())
    }

    /// Mean squared error (pbrt-v4 `MSE`): `(v − r)²`, as [`mae`](Self::mae).
    pub fn mse(
        &self,
        desc: &ImageChannelDesc,
        reference: &Image,
        error_image: Option<&mut Image>,
    ) -> Result<ImageChannelValues, CompareError> {
        self.error_metric(desc, reference, error_image, |v, r| (v - r) * (v - r))
    }

    /// Mean relative squared error (pbrt-v4 `MRSE`): `(v − r)² / (r + 0.01)²`,
    /// as [`mae`](Self::mae).
    pub fn mrse(
        &self,
        desc: &ImageChannelDesc,
        reference: &Image,
        error_image: Option<&mut Image>,
    ) -> Result<ImageChannelValues, CompareError> {
        self.error_metric(desc, reference, error_image, |v, r| {
            (v - r) * (v - r) / ((r + 0.01) * (r + 0.01))
        })
    }

    /// A separable Gaussian blur of the selected channels (pbrt-v4
    /// `GaussianFilter`): `2·half_width + 1` taps of the normal density with
    /// `sigma`, normalised; lookups past the edges clamp. Float result with
    /// the selected channels.
    pub fn gaussian_filter(&self, desc: &ImageChannelDesc, half_width: usize, sigma: f32) -> Image {
        let hw = half_width.min(1 << 20) as i32;
        let mut wts: Vec<f32> = (0..2 * hw + 1).map(|d| gaussian((d - hw) as f32, 0.0, sigma)).collect();
        let sum: f32 = wts.iter().sum();
        for w in &mut wts {
            *w /= sum;
        }
        let names = self.channel_names_desc(desc);
        let name_refs: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
        let nd = names.len();
        let (w, h) = (self.width(), self.height());
        let mut blurx = Image::new(PixelFormat::Float, self.resolution, &name_refs, ColorEncoding::Linear);
        if nd == 0 || w == 0 || h == 0 {
            return blurx;
        }
        let nc = self.n_channels();
        let offs: Vec<usize> = desc.offset.iter().copied().filter(|&o| o < nc).collect();
        blurx.p32.par_chunks_mut(w * nd).enumerate().for_each_init(
            || vec![0.0f32; w * nc],
            |src, (y, row)| {
                self.row_linear(y, src);
                for x in 0..w as i32 {
                    for (r, &wt) in (-hw..=hw).zip(&wts) {
                        let xx = (x + r).clamp(0, w as i32 - 1) as usize;
                        for (k, &o) in offs.iter().enumerate() {
                            row[x as usize * nd + k] += wt * src[xx * nc + o];
                        }
                    }
                }
            },
        );
        let mut blury = Image::new(PixelFormat::Float, self.resolution, &name_refs, ColorEncoding::Linear);
        let bx = &blurx.p32;
        blury.p32.par_chunks_mut(w * nd).enumerate().for_each(|(y, row)| {
            for (r, &wt) in (-hw..=hw).zip(&wts) {
                let yy = (y as i32 + r).clamp(0, h as i32 - 1) as usize;
                let srow = &bx[yy * w * nd..(yy + 1) * w * nd];
                for (o, &s) in row.iter_mut().zip(srow) {
                    *o += wt * s;
                }
            }
        });
        blury
    }

    /// pbrt-v4 `ResampleWeights`: for each of `new_res` output pixels, four
    /// source taps of a Lanczos windowed sinc (radius 2, tau 2) centred on
    /// the output pixel's centre in source coordinates, normalised to sum
    /// to 1.
    pub fn resample_weights(old_res: i32, new_res: i32) -> Vec<ResampleWeight> {
        let (filter_radius, tau) = (2.0f32, 2.0f32);
        (0..new_res.max(0))
            .map(|i| {
                let center = (i as f32 + 0.5) * old_res as f32 / new_res as f32;
                let first_pixel = ((center - filter_radius) + 0.5).floor() as i32;
                let mut weight = [0.0f32; 4];
                for (j, w) in weight.iter_mut().enumerate() {
                    let pos = first_pixel as f32 + j as f32 + 0.5;
                    *w = windowed_sinc(pos - center, filter_radius, tau);
                }
                let inv = 1.0 / (weight[0] + weight[1] + weight[2] + weight[3]);
                for w in &mut weight {
                    *w *= inv;
                }
                ResampleWeight { first_pixel, weight }
            })
            .collect()
    }

    /// Resamples to a resolution at least as large in each axis (pbrt-v4
    /// `FloatResizeUp`): separable four-tap windowed-sinc filtering, first
    /// in x then in y, source pixels outside the image by `wrap` (black
    /// gives 0); results are clamped to be non-negative. Float result; an
    /// empty image if `new_res` is smaller than the image.
    pub fn float_resize_up(&self, new_res: [i32; 2], wrap: WrapMode2D) -> Image {
        let names: Vec<&str> = self.channel_names.iter().map(|s| s.as_str()).collect();
        if new_res[0] < self.resolution[0] || new_res[1] < self.resolution[1] || !self.is_valid() {
            return Image::new(PixelFormat::Float, [0, 0], &names, ColorEncoding::Linear);
        }
        let nc = self.n_channels();
        let nw = new_res[0] as usize;
        let mut out = Image::new(PixelFormat::Float, new_res, &names, ColorEncoding::Linear);
        if nc == 0 {
            return out;
        }
        let xw = Image::resample_weights(self.resolution[0], new_res[0]);
        let yw = Image::resample_weights(self.resolution[1], new_res[1]);
        let (w, h) = (self.width(), self.height());
        // x pass over every source row: xbuf[y][x'][c].
        let mut xbuf = vec![0.0f32; h * nw * nc];
        let res = self.resolution;
        xbuf.par_chunks_mut(nw * nc).enumerate().for_each_init(
            || vec![0.0f32; w * nc],
            |src, (y, row)| {
                self.row_linear(y, src);
                for (xo, rw) in xw.iter().enumerate() {
                    // Source column of each tap after the wrap mode (None: black).
                    let mut cols = [None; 4];
                    for (j, col) in cols.iter_mut().enumerate() {
                        let mut p = [rw.first_pixel + j as i32, y as i32];
                        if remap_pixel_coords(&mut p, res, wrap) {
                            *col = Some(p);
                        }
                    }
                    for c in 0..nc {
                        let tap = |j: usize| match cols[j] {
                            Some(p) if p[1] == y as i32 => src[p[0] as usize * nc + c],
                            Some(p) => self.get_channel(p, c, WrapMode::Clamp.into()),
                            None => 0.0,
                        };
                        row[xo * nc + c] = rw.weight[0] * tap(0)
                            + rw.weight[1] * tap(1)
                            + rw.weight[2] * tap(2)
                            + rw.weight[3] * tap(3);
                    }
                }
            },
        );
        // y pass: each output row from four x-resampled rows.
        out.p32.par_chunks_mut(nw * nc).enumerate().for_each(|(yo, row)| {
            let rw = &yw[yo];
            let mut rows: [Option<&[f32]>; 4] = [None; 4];
            for (j, r) in rows.iter_mut().enumerate() {
                // The row after the wrap mode, looked up at x = 0 (only the
                // y coordinate matters here; octahedral wrapping, which
                // couples the axes, is approximated by its row).
                let mut p = [0, rw.first_pixel + j as i32];
                if remap_pixel_coords(&mut p, res, wrap) {
                    let yy = p[1] as usize;
                    *r = Some(&xbuf[yy * nw * nc..(yy + 1) * nw * nc]);
                }
            }
            for (i, o) in row.iter_mut().enumerate() {
                let tap = |j: usize| rows[j].map_or(0.0, |r| r[i]);
                let v = rw.weight[0] * tap(0) + rw.weight[1] * tap(1) + rw.weight[2] * tap(2) + rw.weight[3] * tap(3);
                *o = v.max(0.0);
            }
        });
        out
    }

    /// The MIP pyramid of `image` (pbrt-v4 `GeneratePyramid`): a resolution
    /// that is not a power of two in both axes is first resized up to the
    /// next powers of two with [`float_resize_up`](Self::float_resize_up);
    /// each following level averages 2×2 blocks (a box filter; an axis of
    /// size 1 is not halved further), down to 1×1, giving
    /// `1 + log2(max(w, h))` levels. Levels keep the original format and
    /// encoding. Empty for an empty image or one too large to round up.
    pub fn generate_pyramid(image: Image, wrap: WrapMode2D) -> Vec<Image> {
        if !image.is_valid() {
            return Vec::new();
        }
        let (orig_format, orig_encoding) = (image.format, image.encoding);
        let nc = image.n_channels();
        let names: Vec<String> = image.channel_names.clone();
        let name_refs: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
        let mut img = if !is_power_of_2(image.resolution[0]) || !is_power_of_2(image.resolution[1]) {
            let (Some(w), Some(h)) = (round_up_pow2(image.resolution[0]), round_up_pow2(image.resolution[1])) else {
                return Vec::new();
            };
            image.float_resize_up([w, h], wrap)
        } else if image.format != PixelFormat::Float {
            image.convert_to_format(PixelFormat::Float, ColorEncoding::Linear)
        } else {
            image
        };
        let n_levels = 1 + log2_int(img.resolution[0].max(img.resolution[1]));
        let mut pyramid = Vec::with_capacity(n_levels as usize);
        for _ in 0..n_levels - 1 {
            let res = img.resolution;
            let next_res = [(res[0] / 2).max(1), (res[1] / 2).max(1)];
            let (w, nw) = (res[0] as usize, next_res[0] as usize);
            // Offsets from a pixel to the other three of its 2×2 block; an
            // axis of size 1 uses the same pixel twice.
            let dx = if res[0] == 1 { 0 } else { nc };
            let dy = if res[1] == 1 { 0 } else { nc * w };
            let mut next = vec![0.0f32; nw * next_res[1] as usize * nc];
            let src = &img.p32;
            next.par_chunks_mut((nw * nc).max(1)).enumerate().for_each(|(y, row)| {
                let mut s = 2 * y * w * nc;
                for x in 0..nw {
                    for c in 0..nc {
                        row[x * nc + c] = (src[s] + src[s + dx] + src[s + dy] + src[s + dx + dy]) / 4.0;
                        s += 1;
                    }
                    s += nc;
                }
            });
            let level = img.convert_to_format(orig_format, orig_encoding);
            pyramid.push(level);
            img = Image::from_f32(next, next_res, &name_refs).unwrap_or_default();
        }
        pyramid.push(img.convert_to_format(orig_format, orig_encoding));
        pyramid
    }

    /// Channel `c` at `p` in [0,1]² from the pixel containing it (pbrt-v4
    /// `LookupNearestChannel`: the coordinates are scaled by the resolution
    /// and truncated).
    pub fn lookup_nearest_channel(&self, p: [f32; 2], c: usize, wrap: WrapMode2D) -> f32 {
        let pi = [
            (p[0] * self.resolution[0] as f32) as i32,
            (p[1] * self.resolution[1] as f32) as i32,
        ];
        self.get_channel(pi, c, wrap)
    }

    /// All channels at `p` by nearest-pixel lookup (pbrt-v4 `LookupNearest`).
    pub fn lookup_nearest(&self, p: [f32; 2], wrap: WrapMode2D) -> ImageChannelValues {
        ImageChannelValues(
            (0..self.n_channels())
                .map(|c| self.lookup_nearest_channel(p, c, wrap))
                .collect(),
        )
    }

    /// The selected channels at `p` by nearest-pixel lookup.
    pub fn lookup_nearest_desc(&self, p: [f32; 2], desc: &ImageChannelDesc, wrap: WrapMode2D) -> ImageChannelValues {
        ImageChannelValues(
            desc.offset
                .iter()
                .map(|&c| self.lookup_nearest_channel(p, c, wrap))
                .collect(),
        )
    }

    /// All channels at `p` by bilinear interpolation (pbrt-v4 `Bilerp`).
    pub fn bilerp(&self, p: [f32; 2], wrap: WrapMode2D) -> ImageChannelValues {
        ImageChannelValues(
            (0..self.n_channels())
                .map(|c| self.bilerp_channel(p, c, wrap))
                .collect(),
        )
    }

    /// The selected channels at `p` by bilinear interpolation.
    pub fn bilerp_desc(&self, p: [f32; 2], desc: &ImageChannelDesc, wrap: WrapMode2D) -> ImageChannelValues {
        ImageChannelValues(desc.offset.iter().map(|&c| self.bilerp_channel(p, c, wrap)).collect())
    }

    /// A joint (cross) bilateral filter (pbrt-v4 `JointBilateralFilter`):
    /// each output pixel of the `to_filter` channels is the weighted mean of
    /// its neighbours within `half_width − 1` pixels (inside the image),
    /// with weights `G(dx; σx)·G(dy; σy)·Π_c G(joint_c(p); joint_c(q), σ_c)`.
    /// Float result with the `to_filter` channels. `joint_sigma` needs one
    /// value per joint channel (missing ones count as 1).
    pub fn joint_bilateral_filter(
        &self,
        to_filter: &ImageChannelDesc,
        half_width: usize,
        xy_sigma: [f32; 2],
        joint: &ImageChannelDesc,
        joint_sigma: &ImageChannelValues,
    ) -> Image {
        let names = self.channel_names_desc(to_filter);
        let name_refs: Vec<&str> = names.iter().map(|s| s.as_str()).collect();
        let mut result = Image::new(PixelFormat::Float, self.resolution, &name_refs, ColorEncoding::Linear);
        let (w, h) = (self.width(), self.height());
        let nf = to_filter.len();
        if w == 0 || h == 0 || nf == 0 || names.len() != nf {
            return result;
        }
        let hw = half_width.min(1 << 16) as i32;
        let fx: Vec<f32> = (0..=hw).map(|i| gaussian(i as f32, 0.0, xy_sigma[0])).collect();
        let fy: Vec<f32> = (0..=hw).map(|i| gaussian(i as f32, 0.0, xy_sigma[1])).collect();
        let clamp = WrapMode::Clamp.into();
        result.p32.par_chunks_mut(w * nf).enumerate().for_each(|(y, row)| {
            let y = y as i32;
            for x in 0..w as i32 {
                let jp = self.get_channels_desc([x, y], joint, clamp);
                let mut sum = vec![0.0f32; nf];
                let mut wsum = 0.0f32;
                for dy in -hw + 1..hw {
                    if y + dy < 0 || y + dy >= h as i32 {
                        continue;
                    }
                    for dx in -hw + 1..hw {
                        if x + dx < 0 || x + dx >= w as i32 {
                            continue;
                        }
                        let q = [x + dx, y + dy];
                        let jo = self.get_channels_desc(q, joint, clamp);
                        let mut wt = fx[dx.unsigned_abs() as usize] * fy[dy.unsigned_abs() as usize];
                        for c in 0..joint.len() {
                            let s = joint_sigma.0.get(c).copied().unwrap_or(1.0);
                            wt *= gaussian(jp[c], jo[c], s);
                        }
                        wsum += wt;
                        for (k, &o) in to_filter.offset.iter().enumerate() {
                            sum[k] += wt * self.get_channel(q, o, clamp);
                        }
                    }
                }
                if wsum > 0.0 {
                    for v in &mut sum {
                        *v /= wsum;
                    }
                }
                row[x as usize * nf..(x as usize + 1) * nf].copy_from_slice(&sum);
            }
        });
        result
    }

    /// The plain sampling distribution (pbrt-v4 `GetSamplingDistribution()`
    /// with a constant Jacobian): each pixel's channel average, row-major
    /// (`width` values per row).
    pub fn get_sampling_distribution(&self) -> Vec<f32> {
        self.get_sampling_distribution_with(
            |_| 1.0,
            Bounds2 {
                min: [0.0, 0.0],
                max: [1.0, 1.0],
            },
        )
    }

    /// pbrt-v4's general `GetSamplingDistribution(dxdA, domain)`: the channel
    /// average times `dxda` at the pixel centre mapped into `domain`.
    pub fn get_sampling_distribution_with(
        &self,
        dxda: impl Fn([f32; 2]) -> f32 + Sync,
        domain: Bounds2<f32>,
    ) -> Vec<f32> {
        let (w, h) = (self.width(), self.height());
        let nc = self.n_channels();
        let mut dist = vec![0.0f32; w * h];
        if w == 0 {
            return dist;
        }
        dist.par_chunks_mut(w).enumerate().for_each_init(
            || vec![0.0f32; w * nc],
            |buf, (y, row)| {
                self.row_linear(y, buf);
                for (x, d) in row.iter_mut().enumerate() {
                    let px = &buf[x * nc..(x + 1) * nc];
                    let value = if nc == 0 {
                        0.0
                    } else {
                        px.iter().sum::<f32>() / nc as f32
                    };
                    let u = (x as f32 + 0.5) / w as f32;
                    let v = (y as f32 + 0.5) / h as f32;
                    let p = [
                        (1.0 - u) * domain.min[0] + u * domain.max[0],
                        (1.0 - v) * domain.min[1] + v * domain.max[1],
                    ];
                    *d = value * dxda(p);
                }
            },
        );
        dist
    }
}
