//! CSV of E1: a column of ring centres `r`, then `R_<method>` and `R_stderr_<method>` for
//! each method run. Numbers are written in the shortest form that reads back to the same
//! f64 (the JSON's formatting).

use std::fmt::Write as _;
use std::path::Path;

use crate::experiment::slab::{SlabMethod, SlabResult};

/// The column suffix of a method: `mc`, `hybrid_paper`, `hybrid_nearest`, `dipole`.
fn suffix(method: SlabMethod) -> String {
    match method.placement() {
        Some(p) => format!("{}_{}", method.name(), p.name()),
        None => method.name().to_string(),
    }
}

/// A number as the JSON writes it (finite values only reach here; others as `nan`).
fn number(x: f64) -> String {
    if x.is_finite() {
        serde_json::to_string(&x).unwrap_or_else(|_| x.to_string())
    } else {
        "nan".to_string()
    }
}

/// The CSV text of `results` (which share their rings).
#[must_use]
pub fn slab_csv(results: &[SlabResult]) -> String {
    let mut out = String::from("r");
    for result in results {
        let s = suffix(result.method);
        let _ = write!(out, ",R_{s},R_stderr_{s}");
    }
    out.push('\n');
    let rows = results.first().map_or(0, |r| r.r.len());
    for i in 0..rows {
        out.push_str(&number(results[0].r[i]));
        for result in results {
            let _ = write!(
                out,
                ",{},{}",
                number(result.values[i]),
                number(result.stderr[i])
            );
        }
        out.push('\n');
    }
    out
}

/// Writes [`slab_csv`] to `path`, creating its directory.
///
/// # Errors
/// A one-line message naming the file.
pub fn write_slab_csv(path: &Path, results: &[SlabResult]) -> Result<(), String> {
    super::create_parent(path)?;
    std::fs::write(path, slab_csv(results))
        .map_err(|e| format!("cannot write {}: {e}", path.display()))
}
