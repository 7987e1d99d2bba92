//! Writing results: JSON ([`json`]), CSV ([`csv`]) and plots ([`plot`]); images: EXR
//! ([`exr`]), tone-mapped and false-colour PNG ([`image`]), comparisons against a
//! reference ([`compare`]).

pub mod compare;
pub mod csv;
pub mod exr;
pub mod image;
pub mod json;
pub mod plot;

use std::fs;
use std::path::Path;

/// Creates the parent directories of `path` (so `--plot out/slab.png` works in a fresh
/// checkout).
///
/// # Errors
/// A one-line message naming the directory and the operating system's reason.
pub fn create_parent(path: &Path) -> Result<(), String> {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => fs::create_dir_all(dir)
            .map_err(|e| format!("cannot create directory {}: {e}", dir.display())),
        _ => Ok(()),
    }
}

/// Writes `bytes` to `path` atomically: to `NAME.PID.tmp` beside it, synced, then renamed
/// to `path` (creating the directory), so a reader never sees a half-written file and a
/// killed writer leaves only the `*.tmp`.
///
/// # Errors
/// A one-line message naming the file and the operating system's reason (the temporary
/// file is removed).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    use std::io::Write as _;
    create_parent(path)?;
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(format!(".{}.tmp", std::process::id()));
    let temp = path.with_file_name(name);
    let written = fs::File::create(&temp).and_then(|mut f| {
        f.write_all(bytes)?;
        f.sync_all()
    });
    match written.and_then(|()| fs::rename(&temp, path)) {
        Ok(()) => Ok(()),
        Err(e) => {
            let _ = fs::remove_file(&temp);
            Err(format!("cannot write {}: {e}", path.display()))
        }
    }
}
