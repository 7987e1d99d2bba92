//! Long work off the interpreter: the work runs on a worker thread that owns its inputs,
//! while the calling thread, with the interpreter released, waits for it in steps of
//! [`POLL`]. Between two steps it attaches again to check for signals
//! (`PyErr_CheckSignals`: Ctrl-C in the main thread) and to call the progress callback.
//!
//! On Ctrl-C the stop flag is set, which the work checks between its chunks (slab) or
//! passes (render). [`OnInterrupt::Raise`] then waits for the work to return and raises
//! `KeyboardInterrupt`; [`OnInterrupt::Finish`] returns what the work returns (a render
//! stopped after its current pass, with the passes done), as the command line writes the
//! image of a render stopped by Ctrl-C. A second Ctrl-C while waiting raises at once and
//! leaves the worker to end on its own (it stops at its next check; it holds nothing of
//! Python's). A progress callback that raises stops the work the same way, and its
//! exception is raised.
//!
//! A panic on the worker thread (a bug: every input is validated before) is caught there
//! and raised as `RuntimeError`; it never unwinds into Python.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::Arc;
use std::time::Duration;

use indicatif::ProgressBar;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

/// How long the calling thread waits, released, between two checks for signals.
pub const POLL: Duration = Duration::from_millis(100);

/// What a Ctrl-C does to a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OnInterrupt {
    /// Stop the work and raise `KeyboardInterrupt` (E1 runs and shards).
    Raise,
    /// Stop the work at its next check and return what it returns (renders: the passes
    /// done).
    Finish,
}

/// A panic payload's message.
fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic without a message".to_string())
}

/// Runs `work` on a worker thread with the interpreter released, as the module docs say.
/// `stop` is the flag the work checks; `bar` the progress bar it advances, whose position
/// and length go to `progress(done, total)` at every step and once at the end.
///
/// # Errors
/// `KeyboardInterrupt` (see [`OnInterrupt`]), the callback's exception, or a
/// `RuntimeError` if the worker cannot start or panics.
pub fn detached<T, F>(
    py: Python<'_>,
    stop: &Arc<AtomicBool>,
    bar: &ProgressBar,
    progress: Option<&Bound<'_, PyAny>>,
    on_interrupt: OnInterrupt,
    work: F,
) -> PyResult<T>
where
    T: Send + 'static,
    F: FnOnce() -> T + Send + 'static,
{
    let (tx, rx) = mpsc::channel();
    std::thread::Builder::new()
        .name("sss-hybrid".to_string())
        .spawn(move || {
            let outcome = catch_unwind(AssertUnwindSafe(work)).map_err(|p| panic_message(&*p));
            // The caller may have stopped waiting (a second Ctrl-C): nobody to tell.
            let _ = tx.send(outcome);
        })
        .map_err(|e| PyRuntimeError::new_err(format!("cannot start a worker thread: {e}")))?;
    let mut rx = rx;
    // The exception to raise once the work has returned, and whether to raise it (a
    // Ctrl-C under `Finish` is consumed by the stopped result).
    let mut pending: Option<(PyErr, bool)> = None;
    let report = |cb: &Bound<'_, PyAny>| {
        cb.call1((bar.position(), bar.length().unwrap_or(0)))
            .map(drop)
    };
    loop {
        let (back, got) = py.detach(move || {
            let got = rx.recv_timeout(POLL);
            (rx, got)
        });
        rx = back;
        match got {
            Ok(Ok(value)) => {
                return match pending {
                    Some((e, true)) => Err(e),
                    Some((_, false)) => Ok(value),
                    None => {
                        if let Some(cb) = progress {
                            report(cb)?;
                        }
                        Ok(value)
                    }
                };
            }
            Ok(Err(message)) => {
                return Err(PyRuntimeError::new_err(format!(
                    "internal error on the worker thread: {message}"
                )))
            }
            Err(RecvTimeoutError::Disconnected) => {
                return Err(PyRuntimeError::new_err(
                    "internal error: the worker thread ended without a result",
                ))
            }
            Err(RecvTimeoutError::Timeout) => {}
        }
        if let Err(e) = py.check_signals() {
            stop.store(true, Ordering::Relaxed);
            if pending.is_some() {
                // A second interrupt: do not wait for the work to wind down.
                return Err(e);
            }
            pending = Some((e, on_interrupt == OnInterrupt::Raise));
            continue;
        }
        if pending.is_none() {
            if let Some(cb) = progress {
                if let Err(e) = report(cb) {
                    stop.store(true, Ordering::Relaxed);
                    pending = Some((e, true));
                }
            }
        }
    }
}
