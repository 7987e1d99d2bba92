//! E2 (method §9, the paper's Fig. 6a): the cost of a photon, as the mean number of
//! scattering events per photon, against σs/σa and g, for pure Monte Carlo with **analog**
//! absorption (a photon is absorbed with probability 1 − α at each event, or leaves) and
//! for the hybrid method (implicit absorption, `paper` placement: events until it
//! switches or leaves), with the wall-clock time per photon.
//!
//! The beam and the half-space are E1's ([`PathStart::pencil_beam`]); σt = 1, so
//! σa = 1/(1 + R) and σs = R/(1 + R) for R = σs/σa. Event counts are summed as integers,
//! so their means do not depend on the thread count either.

use std::time::Instant;

use std::fmt::Write as _;

use indicatif::ProgressBar;
use plotters::chart::SeriesLabelPosition;
use plotters::prelude::RGBColor;
use serde::{Serialize, Serializer};
use sss_kernel::geometry::HalfSpace;
use sss_kernel::rng::stream;
use sss_kernel::walk::{
    photon_walk, Absorption, Method as WalkMethod, Outcome, PathStart, WalkConfig,
};
use sss_kernel::{Medium, MediumError};

use super::ExperimentError;
use crate::method::Method;
use crate::output::plot::{Figure, Mark, Series};
use crate::parallel::{chunk_range, progress_bar, Merge, Pool};
use crate::stats::mean_and_stderr;

/// The paper's σs/σa grid of Fig. 6a.
pub const PAPER_RATIOS: [f64; 9] = [1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1000.0, 3000.0, 10000.0];

/// The paper's g values of Fig. 6a.
pub const PAPER_GS: [f64; 3] = [0.0, 0.5, 0.9];

/// The methods E2 measures, in output order: pure Monte Carlo with analog absorption and
/// the hybrid (paper placement) with implicit absorption.
pub const METHODS: [Method; 2] = [Method::MonteCarlo, Method::HYBRID_PAPER];

/// E2's walk for `method` (pure MC: analog absorption; the hybrid: implicit absorption,
/// its own placement), with the given event bound.
#[must_use]
pub fn cost_walk(method: Method, max_events: u32) -> WalkConfig {
    let absorption = if method == Method::MonteCarlo {
        Absorption::Analog
    } else {
        Absorption::Implicit
    };
    WalkConfig {
        method: method.walk().unwrap_or(WalkMethod::MonteCarlo),
        absorption,
        max_events,
        ..WalkConfig::default()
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

/// One row of E2 (its JSON: these keys in this order, `method` as its family, `mc` or
/// `hybrid`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EventsRow {
    /// σs/σa.
    pub ratio: f64,
    /// g.
    pub g: f32,
    /// The walk.
    #[serde(serialize_with = "family")]
    pub method: Method,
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
    /// The walk ([`METHODS`]).
    pub method: Method,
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
    let walk = cost_walk(point.method, point.max_events);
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
pub fn run_point(point: &EventsPoint, pool: &Pool, progress: &ProgressBar) -> EventsRow {
    let started = Instant::now();
    let tally = pool.run(point.photons, progress, EventTally::default(), |k| {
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

fn family<S: Serializer>(method: &Method, serializer: S) -> Result<S::Ok, S::Error> {
    serializer.serialize_str(method.family())
}

/// What `sss events` runs: every (method, g, σs/σa) point, σt = 1.
#[derive(Clone, Debug, PartialEq)]
pub struct EventsConfig {
    /// Photons per point (≥ 1).
    pub photons: u64,
    /// The seed of every point.
    pub seed: u64,
    /// σs/σa values (finite, ≥ 0).
    pub ratios: Vec<f64>,
    /// g values.
    pub gs: Vec<f32>,
    /// η.
    pub eta: f32,
    /// Event bound (≥ 1).
    pub max_events: u32,
}

impl EventsConfig {
    /// The points, ordered by method, then g, then σs/σa.
    ///
    /// # Errors
    /// [`ExperimentError::Medium`] for a (ratio, g, η) that is not a valid medium.
    pub fn points(&self) -> Result<Vec<EventsPoint>, ExperimentError> {
        let mut points = Vec::new();
        for method in METHODS {
            for &g in &self.gs {
                for &ratio in &self.ratios {
                    points.push(EventsPoint {
                        medium: ratio_medium(ratio, g, self.eta)?,
                        ratio,
                        method,
                        photons: self.photons,
                        seed: self.seed,
                        max_events: self.max_events,
                    });
                }
            }
        }
        Ok(points)
    }
}

/// Runs every point of `config` on `pool`, one progress bar over all (hidden with
/// `quiet`).
///
/// # Errors
/// [`ExperimentError::Medium`] for an invalid point (before any work).
pub fn run(
    config: &EventsConfig,
    pool: &Pool,
    quiet: bool,
) -> Result<Vec<EventsRow>, ExperimentError> {
    let points = config.points()?;
    let bar = progress_bar(config.photons * points.len() as u64, "events", quiet);
    let rows = points
        .iter()
        .map(|point| {
            bar.set_message(format!(
                "{} g={} R={}",
                point.method.family(),
                point.medium.g(),
                point.ratio
            ));
            run_point(point, pool, &bar)
        })
        .collect();
    bar.finish_and_clear();
    Ok(rows)
}

/// The readable report: one line per σs/σa, a column pair (events, µs per photon) per
/// (method, g).
#[must_use]
pub fn table(rows: &[EventsRow]) -> String {
    let mut columns: Vec<(Method, f32)> = Vec::new();
    let mut ratios: Vec<f64> = Vec::new();
    for row in rows {
        if !columns.contains(&(row.method, row.g)) {
            columns.push((row.method, row.g));
        }
        if !ratios.contains(&row.ratio) {
            ratios.push(row.ratio);
        }
    }
    let mut out = String::new();
    let photons = rows.first().map_or(0, |r| r.photons);
    let _ = writeln!(
        out,
        "E2 mean scattering events per photon (and microseconds per photon), {photons} photons a point;"
    );
    let _ = writeln!(
        out,
        "mc: analog absorption; hybrid: implicit absorption, paper placement; sigma_t = 1"
    );
    let _ = write!(out, "\n{:>10}", "s_s/s_a");
    for (method, g) in &columns {
        let _ = write!(out, "{:>22}", format!("{} g={g}", method.family()));
    }
    out.push('\n');
    for ratio in ratios {
        let _ = write!(out, "{ratio:>10}");
        for &(method, g) in &columns {
            let cell = rows
                .iter()
                .find(|r| r.method == method && r.g == g && r.ratio == ratio)
                .map_or_else(
                    || "-".to_string(),
                    |r| {
                        format!(
                            "{:.2} ({:.2} us)",
                            r.mean_events,
                            r.seconds_per_photon * 1e6
                        )
                    },
                );
            let _ = write!(out, "{cell:>22}");
        }
        out.push('\n');
    }
    let truncated: u64 = rows.iter().map(|r| r.truncated).sum();
    if truncated > 0 {
        let _ = writeln!(
            out,
            "\n{truncated} photons reached --max-events (truncated)"
        );
    }
    out
}

/// Fig. 6a: mean scattering events per photon against σs/σa (log-log), one series per
/// (method, g): Monte Carlo in warm colours, hybrid in cool ones.
#[must_use]
pub fn figure(rows: &[EventsRow]) -> Figure {
    let mut keys: Vec<(Method, f32)> = Vec::new();
    for row in rows {
        if !keys.contains(&(row.method, row.g)) {
            keys.push((row.method, row.g));
        }
    }
    const WARM: [RGBColor; 3] = [
        RGBColor(214, 39, 40),
        RGBColor(255, 127, 14),
        RGBColor(140, 86, 75),
    ];
    const COOL: [RGBColor; 3] = [
        RGBColor(31, 119, 180),
        RGBColor(44, 160, 44),
        RGBColor(148, 103, 189),
    ];
    let (mut warm, mut cool) = (0, 0);
    let series = keys
        .iter()
        .map(|&(method, g)| {
            let color = if method == Method::MonteCarlo {
                warm += 1;
                WARM[(warm - 1) % WARM.len()]
            } else {
                cool += 1;
                COOL[(cool - 1) % COOL.len()]
            };
            Series {
                label: format!("{} g = {g}", method.family()),
                points: rows
                    .iter()
                    .filter(|r| r.method == method && r.g == g)
                    .map(|r| (r.ratio, r.mean_events))
                    .collect(),
                color,
                mark: Mark::LineDots,
            }
        })
        .collect();
    Figure {
        title: "Mean scattering events per photon (semi-infinite medium)".to_string(),
        x_label: "sigma_s / sigma_a".to_string(),
        y_label: "events per photon".to_string(),
        x_log: true,
        y_log: true,
        series,
        legend: SeriesLabelPosition::UpperLeft,
    }
}
