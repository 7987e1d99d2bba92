//! Writing results, knowing nothing of the experiments: plots ([`plot`]), images (EXR
//! ([`exr`]), tone-mapped and false-colour PNG ([`image`])), comparisons against a
//! reference ([`compare`]), numbers as text ([`number`]) and files written atomically
//! ([`write_atomic`]). The experiments build their tables, CSV, JSON and figures from
//! these.

pub mod compare;
pub mod exr;
pub mod image;
pub mod plot;

use std::fs;
use std::path::Path;

/// A number as the JSON writes it (the shortest form that reads back to the same f64),
/// `nan` for a non-finite value (CSV cells).
#[must_use]
pub fn number(x: f64) -> String {
    if x.is_finite() {
        serde_json::to_string(&x).unwrap_or_else(|_| x.to_string())
    } else {
        "nan".to_string()
    }
}

/// Why an output could not be written (or an input image read): one line naming the file
/// or value and the reason. [`OutputError::Invalid`] and [`OutputError::Read`] are about
/// what the user gave (an unknown extension, an unreadable reference image), and
/// [`OutputError::Write`] about the machine (a full disk, a missing permission).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum OutputError {
    /// A path or image the caller chose is not acceptable (extension, size).
    #[error("{0}")]
    Invalid(String),
    /// A file given as input cannot be read as what it should be.
    #[error("{0}")]
    Read(String),
    /// A file cannot be written.
    #[error("{0}")]
    Write(String),
}

/// Creates the parent directories of `path` (so `--plot out/slab.png` works in a fresh
/// checkout).
///
/// # Errors
/// A one-line message naming the directory and the operating system's reason.
pub fn create_parent(path: &Path) -> Result<(), OutputError> {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => fs::create_dir_all(dir).map_err(|e| {
            OutputError::Write(format!("cannot create directory {}: {e}", dir.display()))
        }),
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
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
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
            Err(OutputError::Write(format!(
                "cannot write {}: {e}",
                path.display()
            )))
        }
    }
}
