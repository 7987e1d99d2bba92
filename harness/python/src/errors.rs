//! The harness's errors as Python exceptions: bad input is a `ValueError` (the one-line
//! message names the parameter, its value and what was expected), a file that cannot be
//! read or written an `OSError`, threads that cannot start a `RuntimeError`.

use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::PyErr;
use sss_harness::cli::CliError;
use sss_harness::experiment::ExperimentError;
use sss_harness::output::OutputError;
use sss_harness::parallel::PoolError;
use sss_harness::scene::SceneError;
use sss_harness::shard::ShardError;
use sss_kernel::MediumError;

/// A `ValueError` with `message`.
pub fn value_error(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// The command line's error: its input errors (exit 2) are `ValueError`s, its failures
/// (exit 1: a file that cannot be written) `OSError`s.
pub fn cli(e: CliError) -> PyErr {
    match e {
        CliError::Input(m) => PyValueError::new_err(m),
        CliError::Failure(m) => PyOSError::new_err(m),
    }
}

/// The kernel's medium error: a `ValueError` with its text.
pub fn medium(e: MediumError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// A refused set of partials is a `ValueError`; a file that cannot be read or written an
/// `OSError`.
pub fn shard(e: ShardError) -> PyErr {
    match e {
        ShardError::Refused(m) => PyValueError::new_err(m),
        ShardError::Io(m) => PyOSError::new_err(m),
    }
}

/// A bad scene: a `ValueError` with the scene's one-line message.
pub fn scene(e: SceneError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// An image that cannot be read (`ValueError` if it is not a readable EXR) or written
/// (`OSError`).
pub fn output(e: OutputError) -> PyErr {
    match e {
        OutputError::Invalid(m) | OutputError::Read(m) => PyValueError::new_err(m),
        OutputError::Write(m) => PyOSError::new_err(m),
    }
}

/// Threads that cannot start: a `RuntimeError`.
pub fn pool(e: PoolError) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// An experiment's error, sorted as the command line sorts it.
pub fn experiment(e: ExperimentError) -> PyErr {
    cli(CliError::from(e))
}
