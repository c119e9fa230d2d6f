//! Fuzz target `parse`: arbitrary bytes as a scene file, through the parser
//! into the scene builder and into the `--format` writer (plain, `--toply`
//! and `--upgrade`). Any panic, hang or crash is a bug: bad input must end
//! in a `SceneError`. Run with `cargo +nightly fuzz run parse` (README.md).

#![no_main]

use libfuzzer_sys::fuzz_target;
use pbrt::scene::builder::BasicSceneBuilder;
use pbrt::scene::options::PbrtOptions;
use pbrt::scene::parser::parse_tokenizer;
use pbrt::scene::tokenizer::Tokenizer;
use pbrt::scene::writer::{FormatMode, FormattingTarget};
use pbrt::scene::ParserTarget;
use pbrt::util::error::Reporter;

fuzz_target!(|data: &[u8]| {
    // Builder: the whole description, as a plain `pbrt` run builds it.
    let mut builder = BasicSceneBuilder::new(PbrtOptions::default(), Reporter::silent());
    if parse_tokenizer(&mut builder, Tokenizer::from_bytes(data.to_vec(), "<fuzz>"), None).is_ok()
        && builder.end_of_files().is_ok()
    {
        if let Ok((description, _)) = builder.finish() {
            let _ = description.summary();
        }
    }

    // Formatter, in each mode; the first input byte picks it so the corpus
    // explores all three. PLY files from --toply go to a scratch folder.
    let mode = match data.first().map(|b| b % 3) {
        Some(1) => FormatMode { to_ply: true, ..FormatMode::default() },
        Some(2) => FormatMode { upgrade: true, ..FormatMode::default() },
        _ => FormatMode::default(),
    };
    let mut target = FormattingTarget::new(mode, std::io::sink(), Reporter::silent());
    target.set_ply_output(std::env::temp_dir().join("pbrt-rs-fuzz-ply"), "mesh");
    if parse_tokenizer(&mut target, Tokenizer::from_bytes(data.to_vec(), "<fuzz>"), None).is_ok() {
        let _ = target.end_of_files();
    }
    let _ = target.finish();
});
