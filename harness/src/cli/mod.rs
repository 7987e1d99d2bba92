//! The subcommands: each declares its options (clap), validates them, calls one library
//! function ([`crate::experiment`], [`crate::shard`], [`crate::render`]) and prints. One
//! module a subcommand.
//!
//! Validation happens before any work: every bad value ends the program with exit code 2
//! and exactly one line on stderr naming the value and what was expected (clap's own
//! parse errors are clap's). clap parses `NaN` and `inf` as valid floats, so every float
//! is checked here or by `sss_kernel::Medium::new`.

pub mod bench;
pub mod events;
pub mod figures;
pub mod frontier;
pub mod merge;
pub mod render;
pub mod shadow;
pub mod slab;
pub mod wedge;

use std::fmt;

use sss_kernel::{Medium, MediumError};

use crate::experiment::ExperimentError;
use crate::output::OutputError;
use crate::parallel::PoolError;
use crate::scene::SceneError;
use crate::shard::ShardError;

/// Why a subcommand failed: the top of the harness's error types (one per layer, each a
/// `thiserror` enum), sorted by whose fault it is, which sets the exit code.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum CliError {
    /// A bad option value (exit code 2, like clap's usage errors).
    Input(String),
    /// The run could not complete: an output could not be written, threads could not start
    /// (exit code 1).
    Failure(String),
}

impl CliError {
    /// The process exit code.
    #[must_use]
    pub const fn exit_code(&self) -> u8 {
        match self {
            Self::Input(_) => 2,
            Self::Failure(_) => 1,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Input(m) | Self::Failure(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for CliError {}

impl From<MediumError> for CliError {
    fn from(e: MediumError) -> Self {
        Self::Input(e.to_string())
    }
}

impl From<SceneError> for CliError {
    fn from(e: SceneError) -> Self {
        Self::Input(e.to_string())
    }
}

impl From<OutputError> for CliError {
    fn from(e: OutputError) -> Self {
        match e {
            OutputError::Invalid(m) | OutputError::Read(m) => Self::Input(m),
            OutputError::Write(m) => Self::Failure(m),
        }
    }
}

impl From<PoolError> for CliError {
    fn from(e: PoolError) -> Self {
        Self::Failure(e.to_string())
    }
}

impl From<ShardError> for CliError {
    fn from(e: ShardError) -> Self {
        match e {
            ShardError::Refused(m) => Self::Input(m),
            ShardError::Io(m) => Self::Failure(m),
        }
    }
}

impl From<ExperimentError> for CliError {
    fn from(e: ExperimentError) -> Self {
        match e {
            ExperimentError::Invalid(m) => Self::Input(m),
            ExperimentError::Medium(e) => e.into(),
            ExperimentError::Scene(e) => Self::Failure(e.to_string()),
            ExperimentError::Output(e) => e.into(),
            ExperimentError::Pool(e) => e.into(),
        }
    }
}

/// `Ok` if `n ≥ 1`, else `invalid NAME = 0: expected an integer >= 1`.
///
/// # Errors
/// [`CliError::Input`].
pub fn at_least_one(name: &str, n: u64) -> Result<(), CliError> {
    if n >= 1 {
        Ok(())
    } else {
        Err(CliError::Input(format!(
            "invalid {name} = {n}: expected an integer >= 1"
        )))
    }
}

/// `Ok` if `x` is finite and ≥ 0 (a ratio σs/σa), else a one-line error naming it.
///
/// # Errors
/// [`CliError::Input`].
pub fn check_ratio(x: f64) -> Result<(), CliError> {
    if x.is_finite() && x >= 0.0 {
        Ok(())
    } else {
        Err(CliError::Input(format!(
            "invalid ratio = {x}: expected a finite number >= 0 (sigma_s / sigma_a)"
        )))
    }
}

/// `x` as the kernel's f32, or an error naming it if it is finite but beyond the f32
/// range (NaN and infinities pass through: the medium's validation names them).
///
/// # Errors
/// [`CliError::Input`].
pub fn narrow(name: &str, x: f64) -> Result<f32, CliError> {
    let narrowed = x as f32;
    if x.is_finite() && !narrowed.is_finite() {
        return Err(CliError::Input(format!(
            "invalid {name} = {x:e}: expected a finite number of magnitude below 3.4e38"
        )));
    }
    Ok(narrowed)
}

/// The medium (σa, σs, g, η), validated by the kernel.
///
/// # Errors
/// [`CliError::Input`] with the kernel's one-line message.
pub fn medium(sigma_a: f32, sigma_s: f32, g: f32, eta: f32) -> Result<Medium, CliError> {
    Ok(Medium::new(sigma_a, sigma_s, g, eta)?)
}

/// `--threads`: `None` (all cores) or `Some(n ≥ 1)`.
///
/// # Errors
/// [`CliError::Input`] for 0.
pub fn check_threads(threads: Option<usize>) -> Result<(), CliError> {
    match threads {
        Some(0) => Err(CliError::Input(
            "invalid threads = 0: expected an integer >= 1".to_string(),
        )),
        _ => Ok(()),
    }
}
