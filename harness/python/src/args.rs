//! Checks of the arguments that Python gives as plain integers and names: each failure is
//! a `ValueError` in the command line's words (`invalid NAME = VALUE: expected …`), with
//! the parameter's Python name.

use pyo3::PyResult;
use sss_harness::method::{parse_placement, Method, Placement};

use crate::errors::value_error;

/// `value` as an integer in `min..=max`, or `invalid NAME = VALUE: expected …`.
///
/// # Errors
/// A `ValueError` naming the parameter and the range.
pub fn integer(name: &str, value: i128, min: u64, max: u64) -> PyResult<u64> {
    match u64::try_from(value) {
        Ok(v) if (min..=max).contains(&v) => Ok(v),
        // Too small for a range without an upper bound that matters: the command line's
        // words (`expected an integer >= 1`).
        _ if max == u64::MAX && value < i128::from(min) => Err(value_error(format!(
            "invalid {name} = {value}: expected an integer >= {min}"
        ))),
        _ => Err(value_error(format!(
            "invalid {name} = {value}: expected an integer from {min} to {max}"
        ))),
    }
}

/// An integer ≥ 1 of type `u32` (samples per pixel, the event bound).
///
/// # Errors
/// A `ValueError` naming the parameter.
pub fn positive_u32(name: &str, value: i128) -> PyResult<u32> {
    let v = integer(name, value, 1, u64::from(u32::MAX))?;
    Ok(u32::try_from(v).unwrap_or(u32::MAX))
}

/// A seed: any integer from 0 to 2⁶⁴ − 1.
///
/// # Errors
/// A `ValueError` naming the parameter.
pub fn seed(value: i128) -> PyResult<u64> {
    integer("seed", value, 0, u64::MAX)
}

/// `threads`: `None` (one per core) or an integer ≥ 1.
///
/// # Errors
/// A `ValueError` for 0, a negative number or more threads than a `usize` holds.
pub fn threads(value: Option<i128>) -> PyResult<Option<usize>> {
    value
        .map(|t| {
            let max = u64::try_from(usize::MAX).unwrap_or(u64::MAX);
            let n = integer("threads", t, 1, max)?;
            Ok(usize::try_from(n).unwrap_or(usize::MAX))
        })
        .transpose()
}

/// A method by its name (`mc`, `hybrid`, `hybrid-paper`, …) among `accepted`.
///
/// # Errors
/// A `ValueError` naming the value and the accepted names.
pub fn method(name: &str, accepted: &[Method], also: &str) -> PyResult<Method> {
    let expected = || {
        format!(
            "invalid method = {name:?}: expected {also}{}",
            sss_harness::method::names(accepted)
        )
    };
    // `hybrid` is the paper's hybrid where only the photon-tracing methods are accepted.
    let method: Method = if accepted.contains(&Method::HYBRID) {
        name.parse()
    } else {
        sss_harness::method::parse_for_photons(name)
    }
    .map_err(|_| value_error(expected()))?;
    if accepted.contains(&method) {
        Ok(method)
    } else {
        Err(value_error(expected()))
    }
}

/// A placement by its name (`paper`, `nearest`).
///
/// # Errors
/// A `ValueError`: `unknown placement "far": expected paper or nearest`.
pub fn placement(name: Option<&str>) -> PyResult<Option<Placement>> {
    name.map(|p| parse_placement(p).map_err(|e| value_error(e.to_string())))
        .transpose()
}
