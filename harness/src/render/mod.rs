//! The renderer: pure Monte Carlo, hybrid and Jensen images of a medium under point and
//! directional lights (SPEC §5–7), over any [`Geometry`].
//!
//! * [`geometry`]: the [`Geometry`] trait (the kernel's `Surface` plus camera-ray, probe
//!   and self-shadow queries), its analytic implementations, and [`SceneSurface`];
//! * [`camera`], [`light`], [`material`]: cameras, lights and occluders with the shared
//!   straight-line light connection, media per RGB channel and Jensen's presets;
//! * [`incidence`]: the incidence-point sampler of SPEC §7;
//! * [`integrator`]: the per-sample estimators;
//! * [`film`]: exact per-pixel sums, passes, streams ([`film`] states the determinism
//!   rule);
//! * [`profile`]: profiles of an image averaged along one axis (E3, E4).
//!
//! [`render`] renders the passes in order on a rayon pool, parallel over rows, with a
//! progress bar and an optional stop (Ctrl-C or a time budget) checked between passes;
//! [`add_pass`] renders one pass into a film in place, the unit a sharded render
//! distributes, and [`render_pass`] renders one into a film of its own.

// NaN handling is deliberate: `!(x > 0.0)` is true for NaN, which is the point.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod camera;
pub mod experiment;
pub mod film;
pub mod geometry;
pub mod incidence;
pub mod integrator;
pub mod light;
pub mod material;
pub mod mesh_geometry;
pub mod profile;

use std::collections::BTreeSet;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use indicatif::ProgressBar;
use rayon::prelude::*;
use sss_kernel::hybrid::SourcePlacement;

pub use camera::{Camera, Projection};
pub use film::{Film, FoldError, PASS_SPP};
pub use geometry::{Geometry, SceneSurface};
pub use light::{Gloss, Light, Lights, Occluder, ShadowRays, ShadowRoulette};
pub use material::Material;

use film::{pass_count, pass_samples};
use incidence::IncidenceSampler;

/// Which subsurface estimator renders the image.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RenderMethod {
    /// Pure Monte Carlo eye walks with next-event estimation.
    MonteCarlo,
    /// The hybrid method with the given source placement.
    Hybrid(SourcePlacement),
    /// Jensen et al. 2001: S⁽¹⁾ + S_d, with S⁽¹⁾'s light evaluated as given.
    Jensen(SingleScatter),
}

/// Where Jensen's single-scattering term S⁽¹⁾ meets the light.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SingleScatter {
    /// SPEC §5: each sample point connects straight toward the light and finds its own
    /// x_i, whose visibility and F_t count (the shared straight-line connection). Equal
    /// in expectation to pure MC's first next-event estimate.
    #[default]
    Connected,
    /// The common BRDF-style shortcut: the light's direction, visibility, emission and
    /// F_t are taken at the eye ray's entry point x_o; inside, the refracted light
    /// direction from x_o's light is followed back from the sample point to the surface
    /// for the attenuation e^(−σt s_i). A shadow edge on the surface then becomes a step
    /// in S⁽¹⁾ (the discontinuity the paper reports for Jensen's method in E3).
    AtEntry,
}

impl RenderMethod {
    /// `mc`, `hybrid-paper`, `hybrid-nearest` or `jensen`.
    #[must_use]
    pub fn label(self) -> String {
        match self {
            Self::MonteCarlo => "mc".to_string(),
            Self::Hybrid(p) => format!("hybrid-{}", p.name()),
            Self::Jensen(SingleScatter::Connected) => "jensen".to_string(),
            Self::Jensen(SingleScatter::AtEntry) => "jensen-at-entry".to_string(),
        }
    }
}

/// How to render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSettings {
    /// The estimator.
    pub method: RenderMethod,
    /// Samples per pixel (≥ 1).
    pub spp: u32,
    /// The seed of every stream.
    pub seed: u64,
    /// The most scattering events per eye path.
    pub max_events: u32,
    /// Russian roulette on the light connections' shadow rays (unbiased; see
    /// [`light`]'s "Shadow-ray roulette").
    pub shadow_roulette: ShadowRoulette,
    /// Light and paths that meet the medium again ([`light`]'s "Light through the
    /// medium"; [`Scene::through_medium`], [`Scene::follows_reentry`]).
    pub transport: Transport,
}

/// How light and eye paths that leave the medium and meet it again are treated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Transport {
    /// Exact at η = 1: light rays are attenuated through other parts of the medium, and
    /// eye paths that leave it continue in a straight line and may enter it again (MC and
    /// hybrid). At η ≠ 1 it is [`Transport::Straight`].
    #[default]
    Exact,
    /// The straight-line model: the medium blocks light rays that would cross it again,
    /// and a path that leaves it ends.
    Straight,
}

impl Transport {
    /// The scene-file and command-line name.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Self::Exact => "exact",
            Self::Straight => "straight",
        }
    }
}

impl Default for RenderSettings {
    fn default() -> Self {
        Self {
            method: RenderMethod::Hybrid(SourcePlacement::Paper),
            spp: 16,
            seed: 1,
            max_events: 100_000,
            shadow_roulette: ShadowRoulette::default(),
            transport: Transport::Exact,
        }
    }
}

/// Everything a render needs.
#[derive(Clone, Debug)]
pub struct Scene {
    /// A name for headers and reports (the scene file's stem).
    pub name: String,
    /// The camera and resolution.
    pub camera: Camera,
    /// Lights and occluders.
    pub lights: Lights,
    /// The medium's surface.
    pub surface: SceneSurface,
    /// The medium per channel and the gloss.
    pub material: Material,
    /// Method, spp, seed, bounds.
    pub settings: RenderSettings,
}

impl Scene {
    /// How light rays treat the medium they cross again, in `channel` (the `through` of
    /// [`Lights::transmission`]): `Some(σt)` of that channel's medium, attenuated, iff
    /// [`Scene::follows_reentry`]; `None`, blocked, otherwise.
    #[must_use]
    pub fn through_medium(&self, channel: usize) -> Option<f32> {
        self.follows_reentry()
            .then(|| self.material.media[channel.min(2)].sigma_t())
    }

    /// The light connections' shadow rays in `channel` (once per walk).
    #[must_use]
    pub fn shadow_rays(&self, channel: usize) -> ShadowRays {
        self.settings.shadow_roulette.rays(
            &self.material.media[channel.min(2)],
            self.through_medium(channel),
        )
    }

    /// Whether eye paths that leave the medium are followed back into it: exact
    /// transport and η = 1 in every channel.
    #[must_use]
    pub fn follows_reentry(&self) -> bool {
        self.settings.transport == Transport::Exact
            && self.material.media.iter().all(|m| m.eta() == 1.0)
    }
}

/// When to stop early: a flag (set by a Ctrl-C handler) and a deadline, both checked
/// after each pass.
#[derive(Clone, Debug, Default)]
pub struct Stop {
    /// Set to stop after the current pass.
    pub flag: Option<Arc<AtomicBool>>,
    /// Stop after the pass during which this instant passes.
    pub deadline: Option<Instant>,
}

impl Stop {
    /// Never stops.
    #[must_use]
    pub fn never() -> Self {
        Self::default()
    }

    /// Stops after `seconds` of rendering (`None`: no budget) or when `flag` is set.
    #[must_use]
    pub fn new(flag: Option<Arc<AtomicBool>>, seconds: Option<f64>) -> Self {
        Self {
            flag,
            deadline: seconds.map(|s| Instant::now() + Duration::from_secs_f64(s.max(0.0))),
        }
    }

    /// Whether to stop now.
    #[must_use]
    pub fn requested(&self) -> bool {
        self.flag
            .as_ref()
            .is_some_and(|f| f.load(Ordering::Relaxed))
            || self.deadline.is_some_and(|d| Instant::now() >= d)
    }
}

/// A rendered film with its wall time.
#[derive(Clone, Debug)]
pub struct Rendered {
    /// The film (every pass, or those done before a stop).
    pub film: Film,
    /// Wall-clock seconds spent rendering.
    pub seconds: f64,
    /// Whether the render stopped before its last pass.
    pub stopped: bool,
}

/// A rayon pool of a given size, or rayon's global pool.
pub struct Pool(Option<rayon::ThreadPool>);

impl Pool {
    /// `threads` worker threads (`None`: one per core).
    ///
    /// # Errors
    /// A one-line message if the threads cannot be started.
    pub fn new(threads: Option<usize>) -> Result<Self, String> {
        match threads {
            None => Ok(Self(None)),
            Some(n) => rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .map(|p| Self(Some(p)))
                .map_err(|e| format!("could not start the worker threads: {e}")),
        }
    }

    /// Runs `f` on the pool.
    pub fn install<T: Send>(&self, f: impl FnOnce() -> T + Send) -> T {
        match &self.0 {
            Some(p) => p.install(f),
            None => f(),
        }
    }
}

/// Renders pass `pass` of `scene` into a new film holding only that pass, in parallel
/// over rows on the current rayon pool; `progress` advances by one per pixel sample.
#[must_use]
pub fn render_pass(scene: &Scene, pass: u32, progress: &ProgressBar) -> Film {
    let camera = &scene.camera;
    let settings = &scene.settings;
    let mut film = Film::new(camera.width, camera.height, settings.spp, settings.seed);
    // A new film of the scene's own size, holding no pass: cannot fail.
    let _ = add_pass(&mut film, scene, pass, progress);
    film
}

/// Renders pass `pass` of `scene` and adds it to `film` in place, in parallel over rows on
/// the current rayon pool; `progress` advances by one per pixel sample.
///
/// The same film as [`Film::fold`] of [`render_pass`] (the sums are fixed-point integers,
/// so adding the samples one by one or as a pass gives the same bits, as long as no sum
/// saturates at 2⁶³ in radiance), without a second film of the whole image (16.8 MB at
/// 256²) to allocate, fault in and fold on one thread each pass. That cost 7 % of a
/// one-thread render at 256² × 64 spp, and 13 % of a two-thread one at 192² × 32 spp.
///
/// # Errors
/// The film is not of this scene's render (resolution, spp or seed) or already holds
/// the pass; the film is then unchanged.
pub fn add_pass(
    film: &mut Film,
    scene: &Scene,
    pass: u32,
    progress: &ProgressBar,
) -> Result<(), FoldError> {
    let camera = &scene.camera;
    let settings = &scene.settings;
    film.accepts(
        camera.width,
        camera.height,
        settings.spp,
        settings.seed,
        &BTreeSet::from([pass]),
    )?;
    let samples = pass_samples(settings.spp, pass);
    if samples.is_empty() {
        return Ok(());
    }
    film.passes.insert(pass);
    let width = camera.width as usize;
    let per_row = (width * samples.len()) as u64;
    film.pixels
        .par_chunks_mut(width)
        .enumerate()
        .for_each(|(row, pixels)| {
            let mut sampler = IncidenceSampler::new();
            for (column, sums) in pixels.iter_mut().enumerate() {
                for sample in samples.clone() {
                    let value = integrator::render_sample(
                        scene,
                        &scene.surface,
                        column as u32,
                        row as u32,
                        sample,
                        &mut sampler,
                    );
                    sums.add(&value);
                }
            }
            progress.inc(per_row);
        });
    Ok(())
}

/// Renders every pass of `scene` in order on `pool`, adding each to the film, and
/// stops early if `stop` asks: it is checked after each pass, so at least one pass is
/// always rendered.
#[must_use]
pub fn render(scene: &Scene, pool: &Pool, progress: &ProgressBar, stop: &Stop) -> Rendered {
    let start = Instant::now();
    let settings = &scene.settings;
    let camera = &scene.camera;
    let mut film = Film::new(camera.width, camera.height, settings.spp, settings.seed);
    let passes = pass_count(settings.spp);
    let mut stopped = false;
    for pass in 0..passes {
        // This render's own film, each pass once: cannot fail.
        let _ = pool.install(|| add_pass(&mut film, scene, pass, progress));
        if pass + 1 < passes && stop.requested() {
            stopped = true;
            break;
        }
    }
    Rendered {
        film,
        seconds: start.elapsed().as_secs_f64(),
        stopped,
    }
}

/// A progress bar on stderr over `len` pixel samples labelled `label`; hidden with
/// `quiet` or when stderr is not a terminal.
#[must_use]
pub fn progress_bar(len: u64, label: &str, quiet: bool) -> ProgressBar {
    crate::parallel::progress_bar_of(len, "samples", label, quiet)
}
