//! The render loop: passes of [`PASS_SPP`](super::PASS_SPP) samples per pixel rendered
//! in order, each in parallel over rows, added to the film in place, with an optional
//! stop between passes.

use std::collections::BTreeSet;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use indicatif::ProgressBar;
use rayon::prelude::*;

use sss_kernel::incidence::IncidenceSampler;

use super::film::{pass_count, pass_samples, Film, FoldError};
use super::integrator;
use super::scene::Scene;
use crate::parallel::Pool;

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
