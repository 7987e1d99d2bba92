//! Elementwise maps of kernel functions over Python floats and NumPy arrays.
//!
//! An argument is a float (a Python `float` or `int`, or a NumPy scalar) or a NumPy array
//! of dtype `float64` or `float32`; any other dtype is a `TypeError` naming the argument.
//! A direction is three floats (a sequence, or an array of shape `(3,)`), or an array of
//! shape `(..., 3)`. Arrays of one call must have one shape (directions: one shape before
//! their last axis), which is the result's; floats and single directions stand for every
//! element. With no array at all the result is a float (or a direction of shape `(3,)`).
//!
//! Every value is taken as an f64 (a float32 element exactly) and rounded to f32 where
//! the kernel's function takes f32, so an array's element i gives exactly what the same
//! value gives alone. Results are `float64` arrays (an f32 result widened exactly).

use numpy::ndarray::{ArrayD, IxDyn};
use numpy::{
    IntoPyArray, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArray,
    PyUntypedArrayMethods,
};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// One argument of a map, read from Python.
pub struct Arg {
    name: &'static str,
    /// 1 for a float, 3 for a direction.
    width: usize,
    /// The element shape (without a direction's last axis); `None` for a float or a single
    /// direction.
    shape: Option<Vec<usize>>,
    /// The values, `width` per element, in C order.
    values: Vec<f64>,
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map_or_else(|_| "an unknown type".to_string(), |n| n.to_string())
}

/// A NumPy array's values as f64 in C order, if its dtype is float64 or float32.
fn array_values(name: &str, array: &Bound<'_, PyUntypedArray>) -> PyResult<(Vec<usize>, Vec<f64>)> {
    let py = array.py();
    let dtype = array.dtype();
    let shape = array.shape().to_vec();
    if dtype.is_equiv_to(&numpy::dtype::<f64>(py)) {
        let a = array.cast::<PyArrayDyn<f64>>()?.try_readonly()?;
        return Ok((shape, a.as_array().iter().copied().collect()));
    }
    if dtype.is_equiv_to(&numpy::dtype::<f32>(py)) {
        let a = array.cast::<PyArrayDyn<f32>>()?.try_readonly()?;
        return Ok((shape, a.as_array().iter().map(|&x| f64::from(x)).collect()));
    }
    let dtype = dtype
        .str()
        .map_or_else(|_| "unknown".to_string(), |s| s.to_string());
    Err(PyTypeError::new_err(format!(
        "{name}: expected a float or a NumPy array of dtype float64 or float32, got an array of dtype {dtype}"
    )))
}

/// A float argument: a float or a float64/float32 array of any shape.
///
/// # Errors
/// `TypeError` naming the argument for anything else.
pub fn float(name: &'static str, obj: &Bound<'_, PyAny>) -> PyResult<Arg> {
    if let Ok(array) = obj.cast::<PyUntypedArray>() {
        let (shape, values) = array_values(name, array)?;
        return Ok(Arg {
            name,
            width: 1,
            shape: Some(shape),
            values,
        });
    }
    match obj.extract::<f64>() {
        Ok(x) => Ok(Arg {
            name,
            width: 1,
            shape: None,
            values: vec![x],
        }),
        Err(_) => Err(PyTypeError::new_err(format!(
            "{name}: expected a float or a NumPy array of dtype float64 or float32, got {}",
            type_name(obj)
        ))),
    }
}

/// A direction argument: three floats, or a float64/float32 array of shape `(..., 3)`
/// (shape `(3,)` is one direction).
///
/// # Errors
/// `TypeError` naming the argument for anything else.
pub fn direction(name: &'static str, obj: &Bound<'_, PyAny>) -> PyResult<Arg> {
    let bad_shape = |shape: &[usize]| {
        PyTypeError::new_err(format!(
            "{name}: expected three floats or an array of shape (..., 3), got shape {}",
            shape_text(shape)
        ))
    };
    if let Ok(array) = obj.cast::<PyUntypedArray>() {
        let (shape, values) = array_values(name, array)?;
        return match shape.split_last() {
            Some((3, [])) => Ok(Arg {
                name,
                width: 3,
                shape: None,
                values,
            }),
            Some((3, rest)) => Ok(Arg {
                name,
                width: 3,
                shape: Some(rest.to_vec()),
                values,
            }),
            _ => Err(bad_shape(&shape)),
        };
    }
    match obj.extract::<Vec<f64>>() {
        Ok(v) if v.len() == 3 => Ok(Arg {
            name,
            width: 3,
            shape: None,
            values: v,
        }),
        Ok(v) => Err(bad_shape(&[v.len()])),
        Err(_) => Err(PyTypeError::new_err(format!(
            "{name}: expected three floats or an array of shape (..., 3), got {}",
            type_name(obj)
        ))),
    }
}

/// `(2, 3)`, `(4,)`, `()`.
fn shape_text(shape: &[usize]) -> String {
    match shape {
        [one] => format!("({one},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(ToString::to_string)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The element shape common to the arrays among `args` (`None`: no array).
fn common_shape(args: &[Arg]) -> PyResult<Option<Vec<usize>>> {
    let mut first: Option<&Arg> = None;
    for arg in args {
        let Some(shape) = &arg.shape else { continue };
        match first {
            None => first = Some(arg),
            Some(f) if f.shape.as_ref() == Some(shape) => {}
            Some(f) => {
                let full = |a: &Arg| {
                    let mut s = a.shape.clone().unwrap_or_default();
                    if a.width == 3 {
                        s.push(3);
                    }
                    shape_text(&s)
                };
                return Err(PyTypeError::new_err(format!(
                    "shape mismatch: {} has shape {} and {} has shape {}: expected arrays of one shape (or floats)",
                    f.name,
                    full(f),
                    arg.name,
                    full(arg)
                )));
            }
        }
    }
    Ok(first.and_then(|a| a.shape.clone()))
}

/// Applies `f` elementwise: `f(inputs, outputs)` gets each argument's element (its width
/// of values, in the order of `args`) and writes the outputs' (`widths` of them, in
/// order). Returns one Python object per output: a float (or a `(3,)` array for width 3)
/// if no argument is an array, else a float64 array of the common shape (plus a last
/// axis of 3 for width 3). The loop runs with the interpreter released.
///
/// # Errors
/// `TypeError` for arrays of different shapes.
pub fn map<F>(py: Python<'_>, args: &[Arg], widths: &[usize], f: F) -> PyResult<Vec<Py<PyAny>>>
where
    F: Fn(&[f64], &mut [f64]) + Send + Sync,
{
    let shape = common_shape(args)?;
    let elements = shape.as_ref().map_or(1, |s| s.iter().product::<usize>());
    let in_width: usize = args.iter().map(|a| a.width).sum();
    let out_width: usize = widths.iter().sum();
    let inputs: Vec<(&[f64], usize, bool)> = args
        .iter()
        .map(|a| (a.values.as_slice(), a.width, a.shape.is_some()))
        .collect();
    let mut outputs: Vec<Vec<f64>> = widths
        .iter()
        .map(|w| Vec::with_capacity(w * elements))
        .collect();
    py.detach(|| {
        let mut x = vec![0.0; in_width];
        let mut y = vec![0.0; out_width];
        for i in 0..elements {
            let mut at = 0;
            for &(values, width, is_array) in &inputs {
                let from = if is_array { i * width } else { 0 };
                x[at..at + width].copy_from_slice(&values[from..from + width]);
                at += width;
            }
            f(&x, &mut y);
            let mut at = 0;
            for (out, &w) in outputs.iter_mut().zip(widths) {
                out.extend_from_slice(&y[at..at + w]);
                at += w;
            }
        }
    });
    outputs
        .into_iter()
        .zip(widths)
        .map(|(values, &width)| match &shape {
            None if width == 1 => Ok(values[0].into_pyobject(py)?.into_any().unbind()),
            None => Ok(values.into_pyarray(py).into_any().unbind()),
            Some(s) => {
                let mut full = s.clone();
                if width != 1 {
                    full.push(width);
                }
                let array = ArrayD::from_shape_vec(IxDyn(&full), values)
                    .map_err(|e| PyTypeError::new_err(format!("internal error: {e}")))?;
                Ok(array.into_pyarray(py).into_any().unbind())
            }
        })
        .collect()
}

/// [`map`] with one output: the object itself.
///
/// # Errors
/// As [`map`].
pub fn map1<F>(py: Python<'_>, args: &[Arg], f: F) -> PyResult<Py<PyAny>>
where
    F: Fn(&[f64]) -> f64 + Send + Sync,
{
    let mut out = map(py, args, &[1], |x, y| y[0] = f(x))?;
    Ok(out.remove(0))
}

/// The outputs of [`map`] as a tuple.
///
/// # Errors
/// If the tuple cannot be made.
pub fn tuple(py: Python<'_>, outputs: Vec<Py<PyAny>>) -> PyResult<Py<PyAny>> {
    Ok(PyTuple::new(py, outputs)?.into_any().unbind())
}
