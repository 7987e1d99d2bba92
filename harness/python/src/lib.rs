//! # sss-python
//!
//! The extension module `sss_hybrid._native` of the Python package `sss-hybrid` (import
//! `sss_hybrid`): the E1 experiment, renders of TOML scenes, the closed forms of the
//! kernel over NumPy arrays and the cluster shards, each the same bits as the `sss`
//! command line for the same inputs and seed. The package's guide is
//! `harness/python/README.md`; the type stubs are `python/sss_hybrid/_native.pyi`.
//!
//! Every entry point validates its arguments before any work, as the command line does,
//! and raises `ValueError` naming the parameter, its value and what was expected (the
//! kernel's and the harness's one-line messages), `TypeError` for an argument of the
//! wrong type, array dtype or shape. Long calls run on a worker thread with the
//! interpreter released ([`run`]), and the calling thread polls for Ctrl-C.
//!
//! Files:
//! * [`errors`]: the harness's error types as Python exceptions;
//! * [`args`]: integer and option checks shared by the entry points;
//! * [`run`]: work on a worker thread, signals and progress callbacks;
//! * [`arrays`]: elementwise maps of kernel functions over floats and NumPy arrays;
//! * [`closed`]: `Medium`, `Dipole`, `DipolePair`, Fresnel and Henyey-Greenstein;
//! * [`slab`]: E1 (`slab`), its shards (`slab_shard`) and `merge`;
//! * [`render`]: `render`, `RenderResult` and `read_exr`.

#![forbid(unsafe_code)]

pub mod args;
pub mod arrays;
pub mod closed;
pub mod errors;
pub mod render;
pub mod run;
pub mod slab;

use pyo3::prelude::*;

/// The extension module `sss_hybrid._native`; `sss_hybrid` re-exports all of it.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("CHUNK_PHOTONS", sss_harness::parallel::CHUNK_PHOTONS)?;
    m.add("PASS_SPP", sss_harness::render::PASS_SPP)?;
    m.add_class::<closed::PyMedium>()?;
    m.add_class::<closed::PyDipole>()?;
    m.add_class::<closed::PyDipolePair>()?;
    m.add_function(wrap_pyfunction!(closed::fresnel_reflectance, m)?)?;
    m.add_function(wrap_pyfunction!(closed::fresnel_transmittance, m)?)?;
    m.add_function(wrap_pyfunction!(closed::diffuse_fresnel_reflectance, m)?)?;
    m.add_function(wrap_pyfunction!(closed::hg_eval, m)?)?;
    m.add_function(wrap_pyfunction!(closed::hg_cdf, m)?)?;
    m.add_function(wrap_pyfunction!(closed::hg_sample_cos, m)?)?;
    m.add_function(wrap_pyfunction!(closed::hg_sample, m)?)?;
    m.add_function(wrap_pyfunction!(closed::hg_pdf, m)?)?;
    m.add_class::<slab::SlabResult>()?;
    m.add_function(wrap_pyfunction!(slab::slab, m)?)?;
    m.add_function(wrap_pyfunction!(slab::slab_shard, m)?)?;
    m.add_function(wrap_pyfunction!(slab::merge, m)?)?;
    m.add_class::<render::RenderResult>()?;
    m.add_function(wrap_pyfunction!(render::render, m)?)?;
    m.add_function(wrap_pyfunction!(render::read_exr, m)?)?;
    Ok(())
}
