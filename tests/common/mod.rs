//! Helpers shared by the `imgtool` integration tests: run the tool in memory
//! and make fresh temporary folders (removed when their guard drops);
//! `geometry` holds mesh fixtures.
#![allow(dead_code)]

pub mod geometry;

use std::ops::Deref;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use pbrt::tools::imgtool::{self, Ctx};

/// What one `imgtool` run returned and printed.
pub struct Out {
    pub code: i32,
    pub out: String,
    pub err: String,
}

/// Runs `imgtool` with `args` (without the program name), capturing both streams.
pub fn run(args: &[&str]) -> Out {
    let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    let (mut out, mut err) = (Vec::new(), Vec::new());
    let code = imgtool::main(&args, &mut Ctx { out: &mut out, err: &mut err });
    Out { code, out: String::from_utf8_lossy(&out).into_owned(), err: String::from_utf8_lossy(&err).into_owned() }
}

static COUNTER: AtomicUsize = AtomicUsize::new(0);

/// A scratch folder that is removed (with everything in it) when dropped, so a
/// test leaves nothing behind whether it passes or panics. Keep the guard bound
/// to a variable for as long as files in the folder are used.
pub struct TestDir(PathBuf);

impl TestDir {
    /// The folder's path.
    pub fn path(&self) -> &Path {
        &self.0
    }
}

impl Deref for TestDir {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for TestDir {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl Drop for TestDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A new empty folder, unique to this process and call; `tag` names the test
/// file. The folder is removed when the returned guard is dropped.
pub fn temp_dir(tag: &str) -> TestDir {
    let n = COUNTER.fetch_add(1, Ordering::SeqCst);
    let dir = std::env::temp_dir().join(format!("pbrt-rs-{tag}-{}-{}", std::process::id(), n));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    TestDir(dir)
}

pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}
pub mod render;
