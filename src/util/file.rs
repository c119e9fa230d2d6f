//! File helpers: the search-directory rule for relative paths (spec §2.8)
//! and writes that never leave a truncated file over a good one.

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// pbrt-v4's `ResolveFilename`: a relative `name` is joined to the search
/// directory (the directory of the command-line scene file being read) if
/// that path exists; otherwise it is used as given. Paths are never relative
/// to the including file.
pub fn resolve_filename(search_dir: Option<&Path>, name: &str) -> PathBuf {
    let p = Path::new(name);
    if name.is_empty() || p.is_absolute() {
        return p.to_path_buf();
    }
    if let Some(dir) = search_dir {
        let joined = dir.join(p);
        if joined.exists() {
            return joined;
        }
    }
    p.to_path_buf()
}

/// The search directory for a command-line scene file: its parent folder
/// (`.` for a bare file name).
pub fn search_directory_for(file: &Path) -> PathBuf {
    match file.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Writes `path` by writing a temporary file in the same folder and renaming
/// it into place, so a failure never leaves a truncated file behind.
pub fn write_atomically(path: &Path, write: impl FnOnce(&mut dyn Write) -> io::Result<()>) -> io::Result<()> {
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{}.tmp{}", name, std::process::id()));
    let result = (|| {
        let file = fs::File::create(&tmp)?;
        let mut w = io::BufWriter::new(file);
        write(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}

/// A file's bytes: mapped into memory for a large regular file, read into
/// a buffer otherwise (small files, pipes, `/dev/stdin`).
pub enum FileBytes {
    Mapped(memmap2::Mmap),
    Read(Vec<u8>),
}

impl std::ops::Deref for FileBytes {
    type Target = [u8];
    fn deref(&self) -> &[u8] {
        match self {
            FileBytes::Mapped(m) => m,
            FileBytes::Read(v) => v,
        }
    }
}

/// Files at least this large are mapped rather than read.
const MAP_AT_LEAST: u64 = 1 << 20;

/// The whole of `path`, as [`std::fs::read`] gives it, but mapped when it is
/// a regular file of 1 MiB or more. Reading a 200 MB image copies it out of
/// the page cache into freshly zeroed pages: about 0.1 s of CPU that the
/// decoder then cannot use (measured with `imgtool diff` on two 4096²
/// float EXRs). Mapping shares the page cache instead.
///
/// A mapped file that another process truncates while it is being decoded
/// makes the next access to the lost pages a bus error (SIGBUS), as with any
/// program that maps its input; files are only read, never changed through
/// the map.
pub fn read_bytes(path: &Path) -> io::Result<FileBytes> {
    let file = fs::File::open(path)?;
    let meta = file.metadata()?;
    if meta.is_file() && meta.len() >= MAP_AT_LEAST {
        // SAFETY: the map is read-only and lives no longer than the returned
        // value; see the note above on concurrent truncation.
        if let Ok(map) = unsafe { memmap2::Mmap::map(&file) } {
            #[cfg(unix)]
            let _ = map.advise(memmap2::Advice::WillNeed);
            return Ok(FileBytes::Mapped(map));
        }
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    io::Read::read_to_end(&mut &file, &mut bytes)?;
    Ok(FileBytes::Read(bytes))
}

/// The regular files in `prefix`'s folder whose names start with its file
/// name part, as `folder/name` (just `name` for a prefix without a folder),
/// sorted (pbrt-v4 `MatchingFilenames` in
/// util/file.cpp; used by `imgtool average` and `imgtool error`).
pub fn matching_filenames(prefix: &str) -> Result<Vec<String>, String> {
    let base = Path::new(prefix);
    let parent = base.parent().unwrap_or(Path::new(""));
    // A prefix ending in '/' names a folder: every file in it matches.
    let stem = if prefix.ends_with('/') {
        String::new()
    } else {
        base.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
    };
    let folder = if prefix.ends_with('/') { base } else { parent };
    let dir = if folder.as_os_str().is_empty() { Path::new(".") } else { folder };
    let entries = std::fs::read_dir(dir).map_err(|_| format!("{}: unable to open directory", folder.display()))?;
    let mut names: Vec<String> = entries
        .filter_map(|e| e.ok())
        .filter(|e| e.file_type().map(|t| t.is_file()).unwrap_or(false))
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.starts_with(&stem).then(|| {
                if folder.as_os_str().is_empty() {
                    name
                } else {
                    PathBuf::from(folder).join(&name).display().to_string()
                }
            })
        })
        .collect();
    names.sort();
    Ok(names)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_replaces_and_cleans_up() {
        let dir = std::env::temp_dir().join(format!("pbrt-rs-file-test-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let target = dir.join("out.txt");
        fs::write(&target, b"good").unwrap();
        let err = write_atomically(&target, |w| {
            w.write_all(b"partial")?;
            Err(io::Error::other("boom"))
        });
        assert!(err.is_err());
        assert_eq!(fs::read(&target).unwrap(), b"good");
        assert_eq!(fs::read_dir(&dir).unwrap().count(), 1, "temporary file left behind");
        write_atomically(&target, |w| w.write_all(b"new")).unwrap();
        assert_eq!(fs::read(&target).unwrap(), b"new");
        fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn resolve_prefers_existing_joined_path() {
        let dir = std::env::temp_dir().join(format!("pbrt-rs-resolve-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        fs::write(dir.join("a.txt"), b"x").unwrap();
        assert_eq!(resolve_filename(Some(&dir), "a.txt"), dir.join("a.txt"));
        assert_eq!(resolve_filename(Some(&dir), "missing.txt"), PathBuf::from("missing.txt"));
        assert_eq!(resolve_filename(Some(&dir), "/abs/x"), PathBuf::from("/abs/x"));
        fs::remove_dir_all(&dir).unwrap();
    }
}
