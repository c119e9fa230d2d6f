//! The portal infinite light (book §12.5.3; pbrt-v4
//! `PortalImageInfiniteLight`): an environment map seen only through a
//! rectangular portal (a window), sampled within the part of the map the
//! portal shows from the reference point.
//!
//! The equal-area map is resampled at creation into a rectified image
//! over the portal's hemisphere, parameterised by the angles
//! `α = atan(x/z)`, `β = atan(y/z)` in the portal's frame: from any point
//! the portal is then an axis-aligned rectangle in `(u, v)`, and a
//! summed-area table ([`WindowedPiecewiseConstant2D`]) samples any such
//! rectangle in proportion to the image times the solid angle per texel.

use std::f32::consts::PI;

use glam::{Vec2, Vec3};

use super::common::{light_interaction, RgbIlluminant};
use super::{LightLeSample, LightLiSample, LightSampleContext};
use crate::color::RgbColorSpace;
use crate::geometry::{Bounds3f, Frame, MediumInterface, MediumRef, Ray};
use crate::image::sky::equal_area_sphere_to_square;
use crate::image::{Image, PixelFormat, WrapMode};
use crate::spectrum::{SampledSpectrum, SampledWavelengths};
use crate::util::error::Reporter;
use crate::util::sampling::sample_uniform_disk_concentric;
use crate::util::transform::Transform;

/// An axis-aligned rectangle of `[0,1]²` (pbrt-v4 `Bounds2f`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window {
    pub min: Vec2,
    pub max: Vec2,
}

impl Window {
    /// The rectangle spanned by two corners in any order.
    pub fn new(a: Vec2, b: Vec2) -> Window {
        Window {
            min: a.min(b),
            max: a.max(b),
        }
    }

    pub fn unit() -> Window {
        Window {
            min: Vec2::ZERO,
            max: Vec2::ONE,
        }
    }

    pub fn inside(&self, p: Vec2) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }
}

/// Prefix sums of a grid of values, integrated over any rectangle of
/// `[0,1]²` with bilinear interpolation of the table (pbrt-v4
/// `SummedAreaTable`; sums in f64).
#[derive(Clone, Debug)]
pub struct SummedAreaTable {
    nx: usize,
    ny: usize,
    sum: Vec<f64>,
}

impl SummedAreaTable {
    /// From `nx × ny` values, row-major (`nx` per row).
    pub fn new(values: &[f32], nx: usize, ny: usize) -> SummedAreaTable {
        let mut sum = vec![0.0f64; nx * ny];
        for y in 0..ny {
            for x in 0..nx {
                let left = if x > 0 { sum[y * nx + x - 1] } else { 0.0 };
                let up = if y > 0 { sum[(y - 1) * nx + x] } else { 0.0 };
                let diag = if x > 0 && y > 0 {
                    sum[(y - 1) * nx + x - 1]
                } else {
                    0.0
                };
                sum[y * nx + x] = values[y * nx + x] as f64 + left + up - diag;
            }
        }
        SummedAreaTable { nx, ny, sum }
    }

    /// The integral over `w` of the piecewise-constant function with the
    /// table's values on `[0,1]²`.
    pub fn integral(&self, w: &Window) -> f32 {
        let s = (self.lookup(w.max.x, w.max.y) - self.lookup(w.min.x, w.max.y))
            + (self.lookup(w.min.x, w.min.y) - self.lookup(w.max.x, w.min.y));
        ((s / (self.nx * self.ny) as f64) as f32).max(0.0)
    }

    fn lookup(&self, x: f32, y: f32) -> f64 {
        let x = x * self.nx as f32;
        let y = y * self.ny as f32;
        let (x0, y0) = (x as i64, y as i64);
        let v00 = self.lookup_int(x0, y0);
        let v10 = self.lookup_int(x0 + 1, y0);
        let v01 = self.lookup_int(x0, y0 + 1);
        let v11 = self.lookup_int(x0 + 1, y0 + 1);
        let dx = (x - x0 as f32) as f64;
        let dy = (y - y0 as f32) as f64;
        (1.0 - dx) * (1.0 - dy) * v00
            + (1.0 - dx) * dy * v01
            + dx * (1.0 - dy) * v10
            + dx * dy * v11
    }

    /// The sum of the values below and left of grid corner `(x, y)`.
    fn lookup_int(&self, x: i64, y: i64) -> f64 {
        if x <= 0 || y <= 0 {
            return 0.0;
        }
        let x = ((x - 1) as usize).min(self.nx - 1);
        let y = ((y - 1) as usize).min(self.ny - 1);
        self.sum[y * self.nx + x]
    }
}

/// A piecewise-constant 2D density on `[0,1]²` that can be restricted to
/// any rectangle at sampling time (pbrt-v4 `WindowedPiecewiseConstant2D`):
/// the marginal in x and the conditional in y are inverted by bisection on
/// summed-area-table integrals.
#[derive(Clone, Debug)]
pub struct WindowedPiecewiseConstant2D {
    sat: SummedAreaTable,
    func: Vec<f32>,
    nx: usize,
    ny: usize,
}

impl WindowedPiecewiseConstant2D {
    /// From `nx × ny` non-negative values, row-major.
    pub fn new(func: &[f32], nx: usize, ny: usize) -> WindowedPiecewiseConstant2D {
        WindowedPiecewiseConstant2D {
            sat: SummedAreaTable::new(func, nx, ny),
            func: func.to_vec(),
            nx,
            ny,
        }
    }

    /// A point of `b` and its density (with respect to area in `[0,1]²`,
    /// restricted to `b`); `None` when the function is zero over `b`.
    pub fn sample(&self, u: Vec2, b: &Window) -> Option<(Vec2, f32)> {
        let b_int = self.sat.integral(b);
        if b_int == 0.0 {
            return None;
        }
        let px = |x: f32| {
            let mut bx = *b;
            bx.max.x = x;
            self.sat.integral(&bx) / b_int
        };
        let x = sample_bisection(px, u.x, b.min.x, b.max.x, self.nx);

        // The column of texels holding x, over the window's y range.
        let nx = self.nx as f32;
        let mut b_cond = Window {
            min: Vec2::new((x * nx).floor() / nx, b.min.y),
            max: Vec2::new((x * nx).ceil() / nx, b.max.y),
        };
        if b_cond.min.x == b_cond.max.x {
            b_cond.max.x += 1.0 / nx;
        }
        let cond_int = self.sat.integral(&b_cond);
        if cond_int == 0.0 {
            return None;
        }
        let py = |y: f32| {
            let mut by = b_cond;
            by.max.y = y;
            self.sat.integral(&by) / cond_int
        };
        let y = sample_bisection(py, u.y, b.min.y, b.max.y, self.ny);
        let p = Vec2::new(x, y);
        Some((p, self.eval(p) / b_int))
    }

    /// The density at `p` restricted to `b`.
    pub fn pdf(&self, p: Vec2, b: &Window) -> f32 {
        let f_int = self.sat.integral(b);
        if f_int == 0.0 {
            return 0.0;
        }
        self.eval(p) / f_int
    }

    fn eval(&self, p: Vec2) -> f32 {
        let ix = ((p.x * self.nx as f32).max(0.0) as usize).min(self.nx - 1);
        let iy = ((p.y * self.ny as f32).max(0.0) as usize).min(self.ny - 1);
        self.func[iy * self.nx + ix]
    }
}

/// Inverts the monotone CDF `p` on `[min, max]` at `u`: bisection until
/// the bracket is within one of the `n` texels, then linear interpolation
/// (pbrt-v4 `SampleBisection`).
fn sample_bisection(p: impl Fn(f32) -> f32, u: f32, mut min: f32, mut max: f32, n: usize) -> f32 {
    let n = n as f32;
    // Each step halves the bracket; 64 steps exhaust f32 precision.
    for _ in 0..64 {
        if (n * max).ceil() - (n * min).floor() <= 1.0 {
            break;
        }
        let mid = (min + max) / 2.0;
        if p(mid) > u {
            max = mid;
        } else {
            min = mid;
        }
    }
    let (p0, p1) = (p(min), p(max));
    let t = if p1 > p0 { (u - p0) / (p1 - p0) } else { 0.0 };
    ((1.0 - t) * min + t * max).clamp(min, max)
}

/// An environment map seen through a rectangular portal.
#[derive(Clone, Debug)]
pub struct PortalImageInfiniteLight {
    render_from_light: Transform,
    portal: [Vec3; 4],
    portal_frame: Frame,
    /// The rectified image over the portal hemisphere (R, G, B, float).
    image: Image,
    distribution: WindowedPiecewiseConstant2D,
    emission: RgbIlluminant,
    scale: f32,
    scene_center: Vec3,
    scene_radius: f32,
}

impl PortalImageInfiniteLight {
    /// `equal_area_image` must be square with exactly the channels R, G, B;
    /// `portal` its four corners in rendering space, in order around the
    /// rectangle, the normal `(p3 − p0) × (p1 − p0)` pointing out of the
    /// scene. A portal that is not a planar rectangle is reported to
    /// `reporter` (as pbrt-v4's non-fatal error) and used anyway.
    pub fn new(
        render_from_light: Transform,
        equal_area_image: &Image,
        color_space: &'static RgbColorSpace,
        scale: f32,
        filename: &str,
        portal: &[Vec3],
        reporter: &mut Reporter,
    ) -> Result<PortalImageInfiniteLight, String> {
        if equal_area_image.channel_names() != ["R", "G", "B"] {
            return Err(format!(
                "{filename}: image used for PortalImageInfiniteLight doesn't have R, G, B channels."
            ));
        }
        let [w, h] = equal_area_image.resolution();
        if w != h || w <= 0 {
            return Err(format!(
                "{filename}: image resolution ({w}, {h}) is non-square. It's unlikely this is an equal area environment map."
            ));
        }
        let portal: [Vec3; 4] = portal.try_into().map_err(|_| {
            format!(
                "Expected 4 vertices for infinite light portal but given {}",
                portal.len()
            )
        })?;
        let p01 = (portal[1] - portal[0]).normalize();
        let p12 = (portal[2] - portal[1]).normalize();
        let p32 = (portal[2] - portal[3]).normalize();
        let p03 = (portal[3] - portal[0]).normalize();
        let not_rect = (p01.dot(p32) - 1.0).abs() > 0.001
            || (p12.dot(p03) - 1.0).abs() > 0.001
            || p01.dot(p12).abs() > 0.001
            || p12.dot(p32).abs() > 0.001
            || p32.dot(p03).abs() > 0.001
            || p03.dot(p01).abs() > 0.001;
        if not_rect {
            reporter.error(None, "Infinite light portal isn't a planar quadrilateral");
        }
        let portal_frame = Frame::from_xy(p03, p01);

        let mut light = PortalImageInfiniteLight {
            render_from_light,
            portal,
            portal_frame,
            image: Image::new(
                PixelFormat::Float,
                [w, h],
                &["R", "G", "B"],
                crate::color::ColorEncoding::Linear,
            ),
            distribution: WindowedPiecewiseConstant2D::new(&[0.0], 1, 1),
            emission: RgbIlluminant::new(color_space)?,
            scale,
            scene_center: Vec3::ZERO,
            scene_radius: 0.0,
        };
        light.rectify(equal_area_image);
        let d = light.image.get_sampling_distribution_with(
            |p| light.render_from_image(Vec2::from(p)).1,
            crate::util::bounds::Bounds2 {
                min: [0.0, 0.0],
                max: [1.0, 1.0],
            },
        );
        light.distribution = WindowedPiecewiseConstant2D::new(&d, w as usize, h as usize);
        Ok(light)
    }

    /// Resamples the equal-area map into the rectified image (bilinear,
    /// octahedral wrap).
    fn rectify(&mut self, equal_area_image: &Image) {
        let [w, h] = self.image.resolution();
        let wrap = WrapMode::OctahedralSphere.into();
        for y in 0..h {
            for x in 0..w {
                let uv = Vec2::new((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
                let wr = self.render_from_image(uv).0;
                let wl = self.render_from_light.apply_inverse_vector(wr).normalize();
                let uv_equi = equal_area_sphere_to_square(wl.to_array());
                for c in 0..3 {
                    let v = equal_area_image.bilerp_channel(uv_equi, c, wrap);
                    self.image.set_channel([x, y], c, v);
                }
            }
        }
    }

    pub fn preprocess(&mut self, scene_bounds: &Bounds3f) {
        (self.scene_center, self.scene_radius) = scene_bounds.bounding_sphere();
    }

    /// The solid angle per unit image area, dω/d(u,v), at the unit
    /// portal-frame direction `w` (pbrt-v4's `duv_dw`).
    fn dw_duv(w: Vec3) -> f32 {
        PI * PI * (1.0 - w.x * w.x) * (1.0 - w.y * w.y) / w.z
    }

    /// Image coordinates of a rendering-space direction and dω/d(u,v);
    /// `None` behind the portal.
    fn image_from_render(&self, w_render: Vec3) -> Option<(Vec2, f32)> {
        let w = self.portal_frame.to_local(w_render);
        if w.z <= 0.0 {
            return None;
        }
        let alpha = w.x.atan2(w.z);
        let beta = w.y.atan2(w.z);
        let uv = Vec2::new(
            ((alpha + PI / 2.0) / PI).clamp(0.0, 1.0),
            ((beta + PI / 2.0) / PI).clamp(0.0, 1.0),
        );
        Some((uv, Self::dw_duv(w)))
    }

    /// The rendering-space direction of image coordinates `uv` and
    /// dω/d(u,v).
    fn render_from_image(&self, uv: Vec2) -> (Vec3, f32) {
        let alpha = -PI / 2.0 + uv.x * PI;
        let beta = -PI / 2.0 + uv.y * PI;
        let w = Vec3::new(alpha.tan(), beta.tan(), 1.0).normalize();
        (self.portal_frame.from_local(w), Self::dw_duv(w))
    }

    /// The rectangle of image coordinates the portal covers from `p`.
    fn image_bounds(&self, p: Vec3) -> Option<Window> {
        let (p0, _) = self.image_from_render((self.portal[0] - p).normalize())?;
        let (p1, _) = self.image_from_render((self.portal[2] - p).normalize())?;
        Some(Window::new(p0, p1))
    }

    fn portal_area(&self) -> f32 {
        (self.portal[1] - self.portal[0]).length() * (self.portal[3] - self.portal[0]).length()
    }

    fn image_lookup(&self, uv: Vec2, lambda: &SampledWavelengths) -> SampledSpectrum {
        let wrap = WrapMode::Clamp.into();
        let rgb = [0, 1, 2].map(|c| self.image.lookup_nearest_channel(uv.to_array(), c, wrap));
        self.scale * self.emission.sample(rgb, lambda)
    }

    pub fn le(&self, ray: &Ray, lambda: &SampledWavelengths) -> SampledSpectrum {
        let zero = SampledSpectrum::splat(0.0);
        let Some((uv, _)) = self.image_from_render(ray.d.normalize()) else {
            return zero;
        };
        match self.image_bounds(ray.o) {
            Some(b) if b.inside(uv) => self.image_lookup(uv, lambda),
            _ => zero,
        }
    }

    pub fn sample_li(
        &self,
        ctx: &LightSampleContext,
        u: Vec2,
        lambda: &SampledWavelengths,
        _allow_incomplete_pdf: bool,
    ) -> Option<LightLiSample> {
        let b = self.image_bounds(ctx.p())?;
        let (uv, map_pdf) = self.distribution.sample(u, &b)?;
        let (wi, dw_duv) = self.render_from_image(uv);
        if dw_duv == 0.0 {
            return None;
        }
        let pdf = map_pdf / dw_duv;
        if !pdf.is_finite() {
            return None;
        }
        Some(LightLiSample {
            l: self.image_lookup(uv, lambda),
            wi,
            pdf,
            p_light: light_interaction(
                ctx.p() + 2.0 * self.scene_radius * wi,
                Some(MediumInterface::default()),
            ),
        })
    }

    pub fn pdf_li(&self, ctx: &LightSampleContext, w: Vec3, _allow_incomplete_pdf: bool) -> f32 {
        let Some((uv, dw_duv)) = self.image_from_render(w) else {
            return 0.0;
        };
        if dw_duv == 0.0 {
            return 0.0;
        }
        match self.image_bounds(ctx.p()) {
            // Zero for directions that miss the portal (pbrt-v4 returns the
            // window density there too; `le` is zero for them).
            Some(b) if b.inside(uv) => self.distribution.pdf(uv, &b) / dw_duv,
            _ => 0.0,
        }
    }

    /// pbrt-v4's power estimate: portal area times the image mean of
    /// radiance divided by dω/d(u,v).
    pub fn phi(&self, lambda: &SampledWavelengths) -> SampledSpectrum {
        let [w, h] = self.image.resolution();
        let mut sum = SampledSpectrum::splat(0.0);
        for y in 0..h {
            for x in 0..w {
                let rgb = [0, 1, 2].map(|c| self.image.get_channel_clamp([x, y], c));
                let st = Vec2::new((x as f32 + 0.5) / w as f32, (y as f32 + 0.5) / h as f32);
                let dw_duv = self.render_from_image(st).1;
                sum += self.emission.sample(rgb, lambda) / dw_duv;
            }
        }
        self.scale * self.portal_area() * sum / (w * h) as f32
    }

    pub fn sample_le(
        &self,
        u1: Vec2,
        u2: Vec2,
        lambda: &SampledWavelengths,
        time: f32,
    ) -> Option<LightLeSample> {
        let (uv, map_pdf) = self.distribution.sample(u1, &Window::unit())?;
        let (wr, dw_duv) = self.render_from_image(uv);
        if dw_duv == 0.0 {
            return None;
        }
        let w = -wr;
        let frame = Frame::from_z(-w);
        let cd = sample_uniform_disk_concentric(u2);
        let p_disk =
            self.scene_center + self.scene_radius * frame.from_local(Vec3::new(cd.x, cd.y, 0.0));
        Some(LightLeSample {
            l: self.image_lookup(uv, lambda),
            ray: Ray::with_time(p_disk + self.scene_radius * -w, w, time, MediumRef::NONE),
            intr: None,
            pdf_pos: 1.0 / (PI * self.scene_radius * self.scene_radius),
            pdf_dir: map_pdf / dw_duv,
        })
    }

    pub fn pdf_le(&self, ray: &Ray) -> (f32, f32) {
        let w = -ray.d.normalize();
        match self.image_from_render(w) {
            Some((uv, dw_duv)) if dw_duv != 0.0 => (
                1.0 / (PI * self.scene_radius * self.scene_radius),
                self.distribution.pdf(uv, &Window::unit()) / dw_duv,
            ),
            _ => (0.0, 0.0),
        }
    }
}
