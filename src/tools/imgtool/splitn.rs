//! `imgtool splitn` (pbrt-v4 `cmd/imgtool.cpp`, spec §1.2).

use super::{Ctx, Failure, Usage};

pub static USAGE: Usage = Usage { usage: "splitn [options]", description: "(being written)", options: "" };

pub fn run(_args: &[String], _ctx: &mut Ctx) -> Result<i32, Failure> {
    Err(Failure::Fatal("imgtool splitn: being written".into()))
}
