//! `imgtool denoise-optix` and `scale-optix` (pbrt-v4 GPU builds only).

use super::{Ctx, Failure, Usage};

pub static DENOISE_USAGE: Usage = Usage { usage: "denoise-optix [options] <filename>", description: "(being written)", options: "" };
pub static SCALE_USAGE: Usage = Usage { usage: "scale-optix [options] <filename>", description: "(being written)", options: "" };

pub fn run_denoise(_args: &[String], _ctx: &mut Ctx) -> Result<i32, Failure> {
    Err(Failure::Fatal("being written".into()))
}
pub fn run_scale(_args: &[String], _ctx: &mut Ctx) -> Result<i32, Failure> {
    Err(Failure::Fatal("being written".into()))
}
