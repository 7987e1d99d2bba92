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
