//! Renders from Python: `render` (`sss render SCENE`), its `RenderResult`, and
//! `read_exr` (the images `sss render --out FILE.exr` writes).
//!
//! The scene is read and validated by the harness's scene loader, the options override
//! its `[render]` table as `sss render`'s do, and the render is the command line's
//! [`render`](sss_harness::render::render) with its stop: the image is the EXR's pixels
//! bit for bit.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use indicatif::ProgressBar;
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray2, PyArray3};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};
use sss_harness::cli::render::RenderReport;
use sss_harness::output::exr::read_exr as harness_read_exr;
use sss_harness::parallel::Pool;
use sss_harness::render::film::Component;
use sss_harness::render::{render as harness_render, Film, Scene, Stop, Transport};
use sss_harness::scene::{parse_scene, shadow_roulette as roulette_of};

use crate::args;
use crate::errors::{self, value_error};
use crate::run::{detached, OnInterrupt};
use crate::slab::json_value;

/// What a result names besides its film (the EXR header's `sss.scene`, `sss.method`,
/// `sss.seed`, `sss.spp_requested`).
#[derive(Clone, Debug)]
pub struct Labels {
    /// The scene's name (a file's stem; `scene` for a TOML string or dict).
    pub scene: String,
    /// The method's name.
    pub method: String,
    /// The seed.
    pub seed: u64,
    /// Samples per pixel requested.
    pub spp_requested: u32,
}

/// A rendered image with its diagnostics: the film of ``sss render``, whose EXR pixels
/// are ``image`` bit for bit.
///
/// ``image`` is the H x W x 3 float32 linear radiance (the mean over the samples done,
/// rows top to bottom); ``spp`` the samples per pixel it holds (fewer than
/// ``spp_requested`` if ``stopped``: Ctrl-C or the time budget, after a pass of 8);
/// ``k_ud`` the fraction of eye paths that switched to the dipole, ``mean_events`` the
/// mean scattering events per eye path, ``truncated`` the paths cut at the event bound;
/// ``mean`` the mean pixel per channel. ``k_ud_map()``, ``events_map()`` and
/// ``component(name)`` give the per-pixel diagnostics; ``to_json()`` is the report
/// ``sss render --json`` prints.
#[pyclass(frozen, module = "sss_hybrid", name = "RenderResult")]
pub struct RenderResult {
    labels: Labels,
    film: Film,
    image: Vec<[f32; 3]>,
    seconds: f64,
    stopped: bool,
}

impl RenderResult {
    /// The result of a film.
    #[must_use]
    pub fn new(labels: Labels, film: Film, seconds: f64, stopped: bool) -> Self {
        let image = film.image();
        Self {
            labels,
            film,
            image,
            seconds,
            stopped,
        }
    }

    /// The report of `sss render --json` (no comparison).
    fn report(&self) -> RenderReport {
        let film = &self.film;
        let totals = film.totals();
        let n = self.image.len().max(1) as f64;
        let mean = [0, 1, 2].map(|c| self.image.iter().map(|p| f64::from(p[c])).sum::<f64>() / n);
        RenderReport {
            scene: self.labels.scene.clone(),
            method: self.labels.method.clone(),
            seed: self.labels.seed,
            spp_requested: self.labels.spp_requested,
            spp: film.samples_per_pixel(),
            stopped: self.stopped,
            seconds: self.seconds,
            resolution: (film.width, film.height),
            mean,
            k_ud: totals.k_ud(),
            mean_events: totals.mean_events(),
            truncated: totals.truncated,
            comparison: None,
        }
    }

    fn rgb<'py>(
        &self,
        py: Python<'py>,
        pixels: &[[f32; 3]],
    ) -> PyResult<Bound<'py, PyArray3<f32>>> {
        rgb_array(py, self.film.width, self.film.height, pixels)
    }

    fn scalar_map<'py>(
        &self,
        py: Python<'py>,
        value: impl Fn(&sss_harness::render::film::PixelSums) -> f64,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (w, h) = (self.film.width as usize, self.film.height as usize);
        let values: Vec<f64> = self.film.pixels.iter().map(value).collect();
        let array = numpy::ndarray::Array2::from_shape_vec((h, w), values)
            .map_err(|e| value_error(format!("internal error: {e}")))?;
        Ok(array.into_pyarray(py))
    }
}

/// An H x W x 3 float32 array of row-major RGB pixels.
fn rgb_array<'py>(
    py: Python<'py>,
    width: u32,
    height: u32,
    pixels: &[[f32; 3]],
) -> PyResult<Bound<'py, PyArray3<f32>>> {
    let flat: Vec<f32> = pixels.iter().flatten().copied().collect();
    let array = Array3::from_shape_vec((height as usize, width as usize, 3), flat)
        .map_err(|e| value_error(format!("internal error: {e}")))?;
    Ok(array.into_pyarray(py))
}

#[pymethods]
impl RenderResult {
    /// The image: H x W x 3 float32, linear radiance.
    #[getter]
    fn image<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f32>>> {
        self.rgb(py, &self.image)
    }
    /// Samples per pixel in the image.
    #[getter]
    fn spp(&self) -> u32 {
        self.film.samples_per_pixel()
    }
    /// Samples per pixel requested.
    #[getter]
    fn spp_requested(&self) -> u32 {
        self.labels.spp_requested
    }
    /// Whether the render stopped before its last pass (Ctrl-C, the time budget, or a
    /// merge of an incomplete set).
    #[getter]
    fn stopped(&self) -> bool {
        self.stopped
    }
    /// Wall-clock seconds.
    #[getter]
    fn seconds(&self) -> f64 {
        self.seconds
    }
    /// The fraction of eye paths that switched to the corrected dipole.
    #[getter]
    fn k_ud(&self) -> f64 {
        self.film.totals().k_ud()
    }
    /// Mean scattering events per eye path.
    #[getter]
    fn mean_events(&self) -> f64 {
        self.film.totals().mean_events()
    }
    /// Eye paths truncated at the event bound.
    #[getter]
    fn truncated(&self) -> u64 {
        self.film.totals().truncated
    }
    /// The mean pixel per channel, as ``sss render --json`` reports it.
    #[getter]
    fn mean(&self) -> (f64, f64, f64) {
        let m = self.report().mean;
        (m[0], m[1], m[2])
    }
    /// Width in pixels.
    #[getter]
    fn width(&self) -> u32 {
        self.film.width
    }
    /// Height in pixels.
    #[getter]
    fn height(&self) -> u32 {
        self.film.height
    }
    /// The scene's name.
    #[getter]
    fn scene(&self) -> &str {
        &self.labels.scene
    }
    /// The method's name.
    #[getter]
    fn method(&self) -> &str {
        &self.labels.method
    }
    /// The seed.
    #[getter]
    fn seed(&self) -> u64 {
        self.labels.seed
    }

    /// Per pixel, the fraction of eye paths that switched (H x W float64).
    fn k_ud_map<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.scalar_map(py, |p| p.k_ud())
    }

    /// Per pixel, the mean scattering events per eye path (H x W float64).
    fn events_map<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.scalar_map(py, |p| p.mean_events())
    }

    /// One part of the image (H x W x 3 float32): ``"gloss"`` (the surface's specular
    /// gloss), ``"directional"`` (the Monte Carlo exits and single scattering) or
    /// ``"diffuse"`` (the dipole's share), as ``sss render --diagnostics`` writes them.
    fn component<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyArray3<f32>>> {
        let which = match name {
            "gloss" => Component::Gloss,
            "directional" => Component::Directional,
            "diffuse" => Component::Diffuse,
            other => {
                return Err(value_error(format!(
                    "invalid name = {other:?}: expected \"gloss\", \"directional\" or \"diffuse\""
                )))
            }
        };
        self.rgb(py, &self.film.component(which))
    }

    /// The JSON report ``sss render --json`` prints for this render.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.report())
            .map_err(|e| value_error(format!("cannot format the JSON: {e}")))
    }

    /// ``json.loads(self.to_json())``.
    fn to_dict(&self, py: Python<'_>) -> PyResult<Py<PyAny>> {
        json_value(py, &self.report())
    }

    fn __repr__(&self) -> String {
        format!(
            "RenderResult(scene={:?}, method={:?}, {}x{}, spp={} of {}, stopped={})",
            self.labels.scene,
            self.labels.method,
            self.film.width,
            self.film.height,
            self.film.samples_per_pixel(),
            self.labels.spp_requested,
            if self.stopped { "True" } else { "False" }
        )
    }
}

/// A TOML value of a Python value (tables from dicts with string keys).
fn toml_value(key: &str, obj: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if obj.is_instance_of::<pyo3::types::PyBool>() {
        return Ok(toml::Value::Boolean(obj.extract()?));
    }
    if obj.is_instance_of::<pyo3::types::PyInt>() {
        let v: i64 = obj
            .extract()
            .map_err(|_| value_error(format!("invalid scene key {key}: integer out of range")))?;
        return Ok(toml::Value::Integer(v));
    }
    if obj.is_instance_of::<pyo3::types::PyFloat>() {
        return Ok(toml::Value::Float(obj.extract()?));
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(toml::Value::String(s.to_cow()?.into_owned()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        return Ok(toml::Value::Table(toml_table(key, d)?));
    }
    if obj.is_instance_of::<PyList>() || obj.is_instance_of::<pyo3::types::PyTuple>() {
        let items = obj
            .try_iter()?
            .enumerate()
            .map(|(i, item)| toml_value(&format!("{key}[{i}]"), &item?))
            .collect::<PyResult<Vec<_>>>()?;
        return Ok(toml::Value::Array(items));
    }
    let type_name = obj
        .get_type()
        .name()
        .map_or_else(|_| "an unknown type".to_string(), |n| n.to_string());
    Err(PyTypeError::new_err(format!(
        "scene: the value of {key} is a {type_name}: expected a bool, int, float, str, list or dict"
    )))
}

fn toml_table(prefix: &str, dict: &Bound<'_, PyDict>) -> PyResult<toml::Table> {
    let mut table = toml::Table::new();
    for (k, v) in dict.iter() {
        let key: String = k
            .extract()
            .map_err(|_| PyTypeError::new_err(format!("scene: a key of {prefix} is not a str")))?;
        let path = if prefix.is_empty() {
            key.clone()
        } else {
            format!("{prefix}.{key}")
        };
        table.insert(key, toml_value(&path, &v)?);
    }
    Ok(table)
}

/// The scene of `render`'s `scene` argument: a path (str or os.PathLike) to a TOML file,
/// TOML text (a str with a newline or starting with `[`), or a dict of the file's tables.
fn load(scene: &Bound<'_, PyAny>) -> PyResult<Scene> {
    if let Ok(d) = scene.cast::<PyDict>() {
        let text = toml::to_string(&toml_table("", d)?)
            .map_err(|e| value_error(format!("scene: cannot write the dict as TOML: {e}")))?;
        return parse_scene("scene", &text).map_err(errors::scene);
    }
    if let Ok(s) = scene.cast::<PyString>() {
        let s = s.to_cow()?;
        if s.contains('\n') || s.trim_start().starts_with('[') {
            return parse_scene("scene", &s).map_err(errors::scene);
        }
    }
    let path: PathBuf = scene.extract().map_err(|_| {
        PyTypeError::new_err(
            "scene: expected a path (str or os.PathLike) to a TOML file, TOML text or a dict",
        )
    })?;
    load_file(&path)
}

/// The scene file at `path`, named by its stem (as `sss render` names it); an unreadable
/// file is an `OSError` (`FileNotFoundError` for a missing one).
fn load_file(path: &Path) -> PyResult<Scene> {
    let text = std::fs::read_to_string(path).map_err(PyErr::from)?;
    let mut scene = parse_scene(&path.display().to_string(), &text).map_err(errors::scene)?;
    scene.name = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("scene")
        .to_string();
    Ok(scene)
}

/// Renders a TOML scene (``sss render SCENE``): ``scene`` is a path to a scene file
/// (str or os.PathLike), TOML text (a str with a newline, or starting with ``[``), or a
/// dict of the file's tables (``{"camera": {...}, "light": [{...}], ...}``). The options
/// override the scene's ``[render]`` table as the command line's do: ``method`` (``"mc"``,
/// ``"hybrid"``, ``"hybrid-paper-diffusion"``, ``"hybrid-paper"``, ``"hybrid-nearest"``,
/// ``"jensen"``, ``"jensen-at-entry"``), ``placement``, ``core_depth`` (the hybrid's core
/// depth in transport mean free paths), ``spp``, ``seed``, ``max_events``,
/// ``shadow_roulette``, ``transport`` (``"exact"`` or ``"straight"``).
///
/// The image is the same bits as the EXR ``sss render`` writes for the same scene,
/// options and seed, for any ``threads``. Runs with the interpreter released. Ctrl-C, or
/// ``time_budget`` seconds, stops the render after the current pass of 8 samples per
/// pixel, and the result holds the passes done (``stopped`` is True, ``spp`` says how
/// many), as the command line keeps them; a second Ctrl-C raises ``KeyboardInterrupt`` at
/// once. ``progress(done, total)`` is called about every 0.1 s with pixel samples done.
///
/// Raises ``ValueError`` for a bad scene or option (one line naming the value and what
/// was expected), ``OSError`` for a scene file that cannot be read.
#[pyfunction]
#[pyo3(signature = (
    scene, method = None, spp = None, seed = None, threads = None, *, placement = None,
    core_depth = None, max_events = None, shadow_roulette = None, transport = None, time_budget = None,
    progress = None
))]
#[allow(clippy::too_many_arguments)]
pub fn render(
    py: Python<'_>,
    scene: &Bound<'_, PyAny>,
    method: Option<&str>,
    spp: Option<i128>,
    seed: Option<i128>,
    threads: Option<i128>,
    placement: Option<&str>,
    core_depth: Option<f64>,
    max_events: Option<i128>,
    shadow_roulette: Option<f64>,
    transport: Option<&str>,
    time_budget: Option<f64>,
    progress: Option<Bound<'_, PyAny>>,
) -> PyResult<RenderResult> {
    let threads = args::threads(threads)?;
    if let Some(t) = time_budget {
        if !(t.is_finite() && t >= 0.0) {
            return Err(value_error(format!(
                "invalid time_budget = {t}: expected a number of seconds >= 0"
            )));
        }
    }
    let placement = args::placement(placement)?;
    let transport = transport
        .map(|t| t.parse::<Transport>().map_err(value_error))
        .transpose()?;
    let mut scene = load(scene)?;
    let settings = &mut scene.settings;
    if let Some(method) = method {
        settings.method = args::method(method, &sss_harness::method::Method::RENDERED, "")?;
    }
    if let Some(p) = placement {
        settings.method = settings.method.with_placement(p);
    }
    if let Some(k) = core_depth {
        settings.core_depth = Some(
            sss_harness::method::check_core_depth(k)
                .map_err(|e| value_error(format!("invalid {e}")))?,
        );
    }
    if let Some(spp) = spp {
        settings.spp = args::positive_u32("spp", spp)?;
        sss_harness::render::film::check_spp(settings.spp).map_err(crate::errors::value_error)?;
    }
    if let Some(seed) = seed {
        settings.seed = args::seed(seed)?;
    }
    if let Some(m) = max_events {
        settings.max_events = args::positive_u32("max_events", m)?;
    }
    if let Some(t) = transport {
        settings.transport = t;
    }
    if let Some(floor) = shadow_roulette {
        settings.shadow_roulette = roulette_of(floor).map_err(value_error)?;
    }
    let pool = Pool::new(threads).map_err(errors::pool)?;
    let labels = Labels {
        scene: scene.name.clone(),
        method: scene.settings.method.name().to_string(),
        seed: scene.settings.seed,
        spp_requested: scene.settings.spp,
    };
    let flag = Arc::new(AtomicBool::new(false));
    let bar = ProgressBar::hidden();
    bar.set_length(scene.camera.pixels() * u64::from(scene.settings.spp));
    let (worker_flag, worker_bar) = (Arc::clone(&flag), bar.clone());
    let rendered = detached(
        py,
        &flag,
        &bar,
        progress.as_ref(),
        OnInterrupt::Finish,
        move || {
            let stop = Stop::new(Some(worker_flag), time_budget);
            harness_render(&scene, &pool, &worker_bar, &stop)
        },
    )?;
    Ok(RenderResult::new(
        labels,
        rendered.film,
        rendered.seconds,
        rendered.stopped,
    ))
}

/// Reads an OpenEXR image as ``sss render --out FILE.exr`` writes it: returns ``(image,
/// attributes)``, the H x W x 3 float32 RGB pixels and the header's string attributes
/// (``sss.scene``, ``sss.method``, ``sss.seed``, ``sss.spp``, …) as a dict.
#[pyfunction]
pub fn read_exr(py: Python<'_>, path: PathBuf) -> PyResult<(Py<PyAny>, Py<PyAny>)> {
    let (image, attributes) = py
        .detach(|| harness_read_exr(&path))
        .map_err(errors::output)?;
    let array = rgb_array(py, image.width, image.height, &image.pixels)?;
    let d = PyDict::new(py);
    for (k, v) in attributes {
        d.set_item(k, v)?;
    }
    Ok((array.into_any().unbind(), d.into_any().unbind()))
}
