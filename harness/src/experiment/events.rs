//! E2 (SPEC §9, the paper's Fig. 6a): the cost of a photon, as the mean number of
//! scattering events per photon, against σs/σa and g, for pure Monte Carlo with **analog**
//! absorption (a photon is absorbed with probability 1 − α at each event, or leaves) and
//! for the hybrid method (implicit absorption, `paper` placement: events until it
//! switches or leaves), with the wall-clock time per photon.
//!
//! The beam and the half-space are E1's ([`PathStart::pencil_beam`]); σt = 1, so
//! σa = 1/(1 + R) and σs = R/(1 + R) for R = σs/σa. Event counts are summed as integers,
//! so their means do not depend on the thread count either.

use std::time::Instant;

use indicatif::ProgressBar;
use sss_kernel::geometry::HalfSpace;
use sss_kernel::hybrid::SourcePlacement;
use sss_kernel::rng::stream;
use sss_kernel::walk::{photon_walk, Absorption, Method, Outcome, PathStart, WalkConfig};
use sss_kernel::{Medium, MediumError};

use crate::parallel::{chunk_range, Merge, Runner};
use crate::stats::mean_and_stderr;

/// The paper's σs/σa grid of Fig. 6a.
pub const PAPER_RATIOS: [f64; 9] = [1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1000.0, 3000.0, 10000.0];

/// The paper's g values of Fig. 6a.
pub const PAPER_GS: [f64; 3] = [0.0, 0.5, 0.9];

/// Which walk E2 measures.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CostMethod {
    /// Pure Monte Carlo, analog absorption.
    MonteCarlo,
    /// Hybrid, implicit absorption, `paper` placement.
    Hybrid,
}

impl CostMethod {
    /// `mc` or `hybrid`.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            Self::MonteCarlo => "mc",
            Self::Hybrid => "hybrid",
        }
    }

    /// The walk configuration (with the given event bound).
    #[must_use]
    pub fn walk(self, max_events: u32) -> WalkConfig {
        let (method, absorption) = match self {
            Self::MonteCarlo => (Method::MonteCarlo, Absorption::Analog),
            Self::Hybrid => (Method::Hybrid(SourcePlacement::Paper), Absorption::Implicit),
        };
        WalkConfig {
            method,
            absorption,
            max_events,
            ..WalkConfig::default()
        }
    }
}

/// The medium of ratio R = σs/σa with σt = 1 (σa = 1/(1+R), σs = R/(1+R), computed in
/// f64 and rounded once).
///
/// # Errors
/// The medium's own validation (R must be finite and ≥ 0 for a valid σ pair).
pub fn ratio_medium(ratio: f64, g: f32, eta: f32) -> Result<Medium, MediumError> {
    let sigma_a = (1.0 / (1.0 + ratio)) as f32;
    let sigma_s = (ratio / (1.0 + ratio)) as f32;
    Medium::new(sigma_a, sigma_s, g, eta)
}

/// Integer sums of events over photons (exact in any order).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct EventTally {
    /// Photons.
    pub photons: u64,
    /// Σ events.
    pub events: u64,
    /// Σ events².
    pub events_sq: u128,
    /// Photons truncated at the event bound.
    pub truncated: u64,
}

impl Merge for EventTally {
    fn merge(&mut self, other: &Self) {
        self.photons += other.photons;
        self.events += other.events;
        self.events_sq += other.events_sq;
        self.truncated += other.truncated;
    }
}

/// One row of E2.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventsRow {
    /// σs/σa.
    pub ratio: f64,
    /// g.
    pub g: f32,
    /// The walk.
    pub method: CostMethod,
    /// Photons traced.
    pub photons: u64,
    /// Mean scattering events per photon.
    pub mean_events: f64,
    /// Its standard error.
    pub mean_events_stderr: f64,
    /// Wall-clock seconds of the run divided by the photons (on the runner's threads).
    pub seconds_per_photon: f64,
    /// Photons truncated at the event bound.
    pub truncated: u64,
}

/// What one E2 point runs on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventsPoint {
    /// The medium.
    pub medium: Medium,
    /// σs/σa as given (for the report).
    pub ratio: f64,
    /// The walk.
    pub method: CostMethod,
    /// Photons (≥ 1).
    pub photons: u64,
    /// The seed.
    pub seed: u64,
    /// Event bound.
    pub max_events: u32,
}

/// The tally of chunk `chunk` of `point` (the unit of parallel work).
#[must_use]
pub fn events_chunk(point: &EventsPoint, chunk: u64) -> EventTally {
    let (start, _) = PathStart::pencil_beam(point.medium.eta());
    let walk = point.method.walk(point.max_events);
    let mut tally = EventTally::default();
    for index in chunk_range(point.photons, chunk) {
        let mut rng = stream(point.seed, index);
        let summary = photon_walk(&point.medium, &HalfSpace, &walk, &start, &mut (), &mut rng);
        let n = u64::from(summary.events);
        tally.photons += 1;
        tally.events += n;
        tally.events_sq += u128::from(n) * u128::from(n);
        if summary.outcome == Outcome::Truncated {
            tally.truncated += 1;
        }
    }
    tally
}

/// Runs one E2 point.
#[must_use]
pub fn run_point(point: &EventsPoint, runner: &Runner, progress: &ProgressBar) -> EventsRow {
    let started = Instant::now();
    let tally = runner.run(point.photons, progress, EventTally::default(), |k| {
        events_chunk(point, k)
    });
    let seconds = started.elapsed().as_secs_f64();
    let (mean, stderr) =
        mean_and_stderr(tally.events as f64, tally.events_sq as f64, tally.photons);
    EventsRow {
        ratio: point.ratio,
        g: point.medium.g(),
        method: point.method,
        photons: tally.photons,
        mean_events: mean,
        mean_events_stderr: stderr,
        seconds_per_photon: seconds / tally.photons.max(1) as f64,
        truncated: tally.truncated,
    }
}
