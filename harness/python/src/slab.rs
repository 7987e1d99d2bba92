//! E1 from Python: `slab` (one method, the result of `sss slab --method M --json`),
//! `slab_shard` (`sss slab --shard I/N --partial FILE`) and `merge` (`sss merge`).
//!
//! The options are validated by the command line's own [`SlabArgs::plan`], so a value
//! `sss slab` refuses is refused here with the same message (as a `ValueError`); the run
//! is the command line's [`run_slab`](sss_harness::experiment::slab::run_slab), stoppable
//! ([`run_slab_until`]), so its numbers are the same bits.

use std::ffi::CString;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use indicatif::ProgressBar;
use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeWarning};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use serde::Serialize;
use sss_harness::cli::slab::{SlabArgs, SlabMethods};
use sss_harness::experiment::slab::{run_slab_until, SlabPlan, SlabResult as Result1};
use sss_harness::method::Method;
use sss_harness::parallel::Pool;
use sss_harness::render::Stop;
use sss_harness::shard::slab::write_partial_until;
use sss_harness::shard::{self, Kind, Partial, ShardSpec};

use crate::closed::PyMedium;
use crate::errors::{self, value_error};
use crate::render::RenderResult;
use crate::run::{detached, OnInterrupt};
use crate::{args, render};

/// The methods `slab` runs.
const SLAB_METHODS: [Method; 4] = [
    Method::MonteCarlo,
    Method::Hybrid(sss_harness::method::Placement::Paper),
    Method::Hybrid(sss_harness::method::Placement::Nearest),
    Method::Dipole,
];

/// `json.loads` of `value`'s JSON: the command line's JSON as Python objects.
pub fn json_value(py: Python<'_>, value: &impl Serialize) -> PyResult<Py<PyAny>> {
    let text = serde_json::to_string(value)
        .map_err(|e| value_error(format!("cannot format the JSON: {e}")))?;
    json_loads(py, &text)
}

/// `json.loads(text)`.
pub fn json_loads(py: Python<'_>, text: &str) -> PyResult<Py<PyAny>> {
    Ok(py.import("json")?.call_method1("loads", (text,))?.unbind())
}

/// The result of one method on E1: the object `sss slab --method M --json` prints, with
/// R(r) and its standard errors as NumPy arrays.
///
/// Fields are named as in the JSON: ``method`` (the family: ``"mc"``, ``"hybrid"``,
/// ``"dipole"``), ``placement`` (hybrid only, else None), ``medium``, ``photons``,
/// ``seed``, ``dr``, ``r`` (ring centres), ``R`` (R(r): ring averages per unit area per
/// incident photon), ``R_stderr``, ``rd_total``, ``rd_total_stderr``, ``specular``,
/// ``mean_events``, ``truncated``, ``ledger`` (a dict; None for the dipole), ``bands``
/// (a list of dicts ``from``, ``to``, ``R``, ``R_stderr``) and ``seconds``.
/// ``to_json()`` is the command line's JSON text, ``to_dict()`` its parsed form.
#[pyclass(frozen, module = "sss_hybrid", name = "SlabResult")]
pub struct SlabResult(pub Result1);

#[pymethods]
impl SlabResult {
    /// The method's family: ``"mc"``, ``"hybrid"`` or ``"dipole"``.
    #[getter]
    fn method(&self) -> &'static str {
        self.0.method.family()
    }
    /// The hybrid's source placement (``"paper"``, ``"nearest"``); None for the others.
    #[getter]
    fn placement(&self) -> Option<&'static str> {
        self.0.method.placement().map(|p| p.name())
    }
    /// The method's full name: ``"mc"``, ``"hybrid-paper"``, ``"hybrid-nearest"`` or
    /// ``"dipole"``.
    #[getter]
    fn method_name(&self) -> &'static str {
        self.0.method.name()
    }
    /// The medium.
    #[getter]
    fn medium(&self) -> PyMedium {
        PyMedium(self.0.medium)
    }
    /// Photons traced (0 for the dipole).
    #[getter]
    fn photons(&self) -> u64 {
        self.0.photons
    }
    /// The seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.0.seed
    }
    /// The ring width.
    #[getter]
    fn dr(&self) -> f64 {
        self.0.rings.dr
    }
    /// The number of rings.
    #[getter]
    fn bins(&self) -> usize {
        self.0.rings.bins
    }
    /// The ring centres (float64 array).
    #[getter]
    fn r<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        numpy::PyArray1::from_slice(py, &self.0.r)
    }
    /// R(r): per ring, the reflectance per unit area per incident photon (float64 array).
    #[getter(R)]
    fn values<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        numpy::PyArray1::from_slice(py, &self.0.values)
    }
    /// The standard errors of R (float64 array; zeros for the dipole).
    #[getter(R_stderr)]
    fn stderr<'py>(&self, py: Python<'py>) -> Bound<'py, numpy::PyArray1<f64>> {
        numpy::PyArray1::from_slice(py, &self.0.stderr)
    }
    /// The total diffuse reflectance per incident photon (all radii).
    #[getter]
    fn rd_total(&self) -> f64 {
        self.0.rd_total
    }
    /// Its standard error.
    #[getter]
    fn rd_total_stderr(&self) -> f64 {
        self.0.rd_total_stderr
    }
    /// The specular reflectance at the entry (not in R or rd_total).
    #[getter]
    fn specular(&self) -> f64 {
        self.0.specular
    }
    /// Mean scattering events per photon.
    #[getter]
    fn mean_events(&self) -> f64 {
        self.0.mean_events
    }
    /// Photons that reached the event bound.
    #[getter]
    fn truncated(&self) -> u64 {
        self.0.truncated
    }
    /// The summed energy ledger (``incident``, ``exited``, ``absorbed``, ``dipole``,
    /// ``truncated``, ``roulette``, ``max_photon_imbalance``); None for the dipole.
    #[getter]
    fn ledger(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        match &self.0.ledger {
            Some(l) => json_value(py, l),
            None => Ok(py.None()),
        }
    }
    /// The acceptance bands: dicts ``from``, ``to``, ``R``, ``R_stderr``.
    #[getter]
    fn bands(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        json_value(py, &self.0.bands)
    }
    /// Wall-clock seconds of the run (of a merge: the shards' sum).
    #[getter]
    fn seconds(&self) -> f64 {
        self.0.seconds
    }

    /// The JSON text ``sss slab --method M --json`` prints for this result.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.0)
            .map_err(|e| value_error(format!("cannot format the JSON: {e}")))
    }

    /// ``json.loads(self.to_json())``: the command line's JSON as a dict.
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        json_value(py, &self.0)
    }

    fn __repr__(&self) -> String {
        let r = &self.0;
        format!(
            "SlabResult(method={:?}, photons={}, seed={}, rd_total={}, rd_total_stderr={}, mean_events={}, bins={})",
            r.method.name(),
            r.photons,
            r.seed,
            r.rd_total,
            r.rd_total_stderr,
            r.mean_events,
            r.rings.bins
        )
    }
}

/// The options of an E1 run as Python gives them.
struct SlabInputs<'a> {
    method: &'a str,
    photons: i128,
    seed: i128,
    threads: Option<i128>,
    sigma_s: Option<f64>,
    sigma_a: Option<f64>,
    ratio: Option<f64>,
    g: f64,
    eta: f64,
    placement: Option<&'a str>,
    dr: f64,
    bins: i128,
    max_events: i128,
}

impl SlabInputs<'_> {
    /// The validated plan (one method) and the thread count.
    fn plan(&self) -> PyResult<(SlabPlan, Option<usize>)> {
        let method = args::method(self.method, &SLAB_METHODS, "hybrid, ")?;
        let placement = args::placement(self.placement)?;
        if let (Some(ratio), true) = (self.ratio, self.sigma_s.is_some() || self.sigma_a.is_some())
        {
            return Err(value_error(format!(
                "invalid ratio = {ratio} with sigma_s or sigma_a: expected either ratio or sigma_s and sigma_a"
            )));
        }
        let photons = args::integer("photons", self.photons, 1, u64::MAX)?;
        let seed = args::seed(self.seed)?;
        let max_bins = u64::try_from(sss_harness::cli::slab::MAX_BINS).unwrap_or(u64::MAX);
        let bins = args::integer("bins", self.bins, 1, max_bins)?;
        let max_events = args::positive_u32("max_events", self.max_events)?;
        let threads = args::threads(self.threads)?;
        let cli = SlabArgs {
            sigma_s: self.sigma_s,
            sigma_a: self.sigma_a,
            ratio: self.ratio,
            g: self.g,
            eta: self.eta,
            method: SlabMethods(vec![method]),
            photons,
            seed,
            dr: self.dr,
            bins: usize::try_from(bins).unwrap_or(usize::MAX),
            placement,
            threads,
            json: true,
            csv: None,
            plot: None,
            quiet: true,
            max_events,
            shard: None,
            partial: None,
        };
        Ok((cli.plan().map_err(errors::cli)?, threads))
    }
}

/// A hidden progress bar of `len` units, advanced by the run and read by the callback.
fn hidden_bar(len: u64) -> ProgressBar {
    let bar = ProgressBar::hidden();
    bar.set_length(len);
    bar
}

/// E1 (method §9.2, the paper's Fig. 5a): the radially resolved diffuse reflectance R(r)
/// of a semi-infinite medium under a pencil beam at normal incidence, by one method:
/// ``"mc"``, ``"hybrid"`` (the paper's placement, or ``placement``), ``"hybrid-paper"``,
/// ``"hybrid-nearest"`` or ``"dipole"`` (the closed form; no photons traced).
///
/// The same run as ``sss slab --method METHOD --json`` with the same options: the result
/// is the same bits (``seconds`` apart) on any platform and for any ``threads``. The
/// medium is ``sigma_s`` and ``sigma_a`` (default 100/101 and 1/101: sigma_t = 1,
/// sigma_s / sigma_a = 100) or ``ratio`` = sigma_s / sigma_a with sigma_t = 1, with ``g``
/// and ``eta``; R(r) is tallied in ``bins`` rings of width ``dr``; a path ends truncated
/// after ``max_events`` scattering events.
///
/// Runs on a worker thread with the interpreter released. Ctrl-C stops it within a chunk
/// of 4096 photons per thread and raises ``KeyboardInterrupt``. ``progress(done,
/// total)``, if given, is called about every 0.1 s (and at the end) with the photons
/// traced; if it raises, the run stops and the exception propagates.
///
/// Raises ``ValueError`` naming a bad option, its value and what was expected (the
/// command line's messages), ``TypeError`` for an argument of the wrong type.
#[pyfunction]
#[pyo3(signature = (
    method = "hybrid", photons = 1_000_000, seed = 1, threads = None, sigma_s = None,
    sigma_a = None, g = 0.0, eta = 1.0, placement = None, dr = 0.1, bins = 200,
    max_events = 100_000, *, ratio = None, progress = None
))]
#[allow(clippy::too_many_arguments)]
pub fn slab(
    py: Python<'_>,
    method: &str,
    photons: i128,
    seed: i128,
    threads: Option<i128>,
    sigma_s: Option<f64>,
    sigma_a: Option<f64>,
    g: f64,
    eta: f64,
    placement: Option<&str>,
    dr: f64,
    bins: i128,
    max_events: i128,
    ratio: Option<f64>,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<SlabResult> {
    let inputs = SlabInputs {
        method,
        photons,
        seed,
        threads,
        sigma_s,
        sigma_a,
        ratio,
        g,
        eta,
        placement,
        dr,
        bins,
        max_events,
    };
    let (plan, threads) = inputs.plan()?;
    let pool = Pool::new(threads).map_err(errors::pool)?;
    let config = plan.config;
    let method = plan.methods[0];
    let flag = Arc::new(AtomicBool::new(false));
    let bar = hidden_bar(if method.traces_paths() {
        config.photons
    } else {
        0
    });
    let (stop, worker_bar) = (Stop::new(Some(Arc::clone(&flag)), None), bar.clone());
    let result = detached(
        py,
        &flag,
        &bar,
        progress.as_ref(),
        OnInterrupt::Raise,
        move || run_slab_until(&config, method, &pool, &worker_bar, &stop),
    )?;
    result
        .map(SlabResult)
        .ok_or_else(|| PyKeyboardInterrupt::new_err("the run was stopped before its last chunk"))
}

/// One shard of an E1 run, for cluster runs: ``sss slab --method METHOD --shard I/N
/// --partial PATH`` with the same options. Runs shard ``shard = (i, n)`` (0 <= i < n: the
/// contiguous chunks floor(i C / n) .. floor((i + 1) C / n) - 1 of the run's C chunks of
/// 4096 photons) and writes its partial file to ``path`` (atomically: under a temporary
/// name, renamed when complete). ``merge`` of the n partials equals ``slab`` with the
/// same options, bit for bit; a partial from here and one from the command line of the
/// same run merge together.
///
/// Returns a dict: ``path`` (a ``pathlib.Path``), ``shard`` (i, n), ``run_hash``, ``chunks`` (start, end,
/// total), ``photons`` (the shard's), ``total_photons`` and ``seconds``. Ctrl-C stops the
/// shard, leaves no file and raises ``KeyboardInterrupt``; ``progress`` as for ``slab``.
#[pyfunction]
#[pyo3(signature = (
    method = "hybrid", photons = 1_000_000, seed = 1, threads = None, sigma_s = None,
    sigma_a = None, g = 0.0, eta = 1.0, placement = None, dr = 0.1, bins = 200,
    max_events = 100_000, *, shard, path, ratio = None, progress = None
))]
#[allow(clippy::too_many_arguments)]
pub fn slab_shard(
    py: Python<'_>,
    method: &str,
    photons: i128,
    seed: i128,
    threads: Option<i128>,
    sigma_s: Option<f64>,
    sigma_a: Option<f64>,
    g: f64,
    eta: f64,
    placement: Option<&str>,
    dr: f64,
    bins: i128,
    max_events: i128,
    shard: (i128, i128),
    path: PathBuf,
    ratio: Option<f64>,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<Py<PyAny>> {
    let inputs = SlabInputs {
        method,
        photons,
        seed,
        threads,
        sigma_s,
        sigma_a,
        ratio,
        g,
        eta,
        placement,
        dr,
        bins,
        max_events,
    };
    let (plan, threads) = inputs.plan()?;
    let spec: ShardSpec = format!("{}/{}", shard.0, shard.1)
        .parse()
        .map_err(value_error)?;
    let pool = Pool::new(threads).map_err(errors::pool)?;
    let header = shard::slab::header(&plan.config, &plan.methods, spec);
    let traced = if plan.methods[0].traces_paths() {
        header.units.shard
    } else {
        0
    };
    let flag = Arc::new(AtomicBool::new(false));
    let bar = hidden_bar(traced);
    let (stop, worker_bar, target) = (
        Stop::new(Some(Arc::clone(&flag)), None),
        bar.clone(),
        path.clone(),
    );
    let written = detached(
        py,
        &flag,
        &bar,
        progress.as_ref(),
        OnInterrupt::Raise,
        move || {
            let bars = |_: Method, _: u64| worker_bar.clone();
            write_partial_until(
                &plan.config,
                &plan.methods,
                spec,
                &target,
                &pool,
                &bars,
                &stop,
            )
        },
    )?;
    let (header, trailer) = written
        .map_err(errors::shard)?
        .ok_or_else(|| PyKeyboardInterrupt::new_err("the shard was stopped; no file written"))?;
    let d = PyDict::new(py);
    d.set_item("path", path)?;
    d.set_item("shard", (header.shard.index, header.shard.count))?;
    d.set_item("run_hash", &header.run_hash)?;
    d.set_item(
        "chunks",
        (header.chunks.start, header.chunks.end, header.chunks.total),
    )?;
    d.set_item("photons", header.units.shard)?;
    d.set_item("total_photons", header.units.total)?;
    d.set_item("seconds", trailer.seconds.iter().sum::<f64>())?;
    Ok(d.into_any().unbind())
}

/// Merges the partial files of a sharded run (``sss merge``): of ``slab_shard`` or ``sss
/// slab --shard``, or of ``sss render --shard``. Checks the set as the command line does
/// (one run, no shard twice, no overlap, every shard present) and raises ``ValueError``
/// with its one-line refusal otherwise, ``OSError`` for a file that cannot be read.
///
/// Returns, for slab partials, the ``SlabResult`` (a list of them for a run of several
/// methods, ``sss slab --method all``), equal to the unsharded run's bit for bit but for
/// ``seconds`` (the shards' sum); for render partials, the ``RenderResult`` of the whole
/// render. With ``allow_partial=True`` an incomplete set is merged over the photons
/// (samples per pixel) present, with a ``RuntimeWarning`` saying how much is missing.
#[pyfunction]
#[pyo3(signature = (paths, *, allow_partial = false))]
pub fn merge(py: Python<'_>, paths: Vec<PathBuf>, allow_partial: bool) -> PyResult<Py<PyAny>> {
    let checked = py.detach(move || -> Result<_, shard::ShardError> {
        let mut partials = Vec::with_capacity(paths.len());
        for path in &paths {
            let mut p = Partial::read(path)?;
            p.drop_payload();
            partials.push(p);
        }
        let coverage = shard::set::check(&partials)?;
        Ok((partials, coverage))
    });
    let (partials, coverage) = checked.map_err(errors::shard)?;
    let first = &partials[0].header;
    if !matches!(first.kind, Kind::Slab | Kind::Render) {
        return Err(value_error(format!(
            "{}: cannot merge partials of kind {:?}: this sss merges slab and render partials",
            partials[0].path.display(),
            first.kind.name()
        )));
    }
    if !coverage.is_complete() {
        let missing = coverage.describe_missing(first.chunks.total);
        if !allow_partial {
            return Err(value_error(format!(
                "cannot merge an incomplete set: {missing} of run {} (run the missing shards, or pass allow_partial=True to merge the rest)",
                first.run_hash
            )));
        }
        let message = format!(
            "merging an incomplete set ({missing}): {} of {} {} ({:.2} %); the result is normalised by the {} present",
            coverage.units,
            coverage.total_units,
            coverage.unit_name,
            100.0 * coverage.fraction(),
            coverage.unit_name
        );
        let message = CString::new(message).map_err(|e| value_error(e.to_string()))?;
        PyErr::warn(py, &py.get_type::<PyRuntimeWarning>(), &message, 1)?;
    }
    if first.kind == Kind::Render {
        let merged = py
            .detach(|| shard::render::merge(&partials, &coverage.order))
            .map_err(errors::shard)?;
        let labels = render::Labels {
            scene: merged.run.scene.clone(),
            method: merged.run.method.name().to_string(),
            seed: merged.run.seed,
            spp_requested: merged.run.spp,
        };
        let stopped = !merged.film.is_complete();
        let result = RenderResult::new(labels, merged.film, merged.seconds, stopped);
        return Ok(Py::new(py, result)?.into_any());
    }
    let (_, _, results) = py
        .detach(|| shard::slab::merge(&partials, &coverage.order))
        .map_err(errors::shard)?;
    let mut objects = results
        .into_iter()
        .map(|r| Py::new(py, SlabResult(r)).map(Py::into_any))
        .collect::<PyResult<Vec<_>>>()?;
    if objects.len() == 1 {
        Ok(objects.remove(0))
    } else {
        Ok(PyList::new(py, objects)?.into_any().unbind())
    }
}
