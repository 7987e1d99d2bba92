//! E1 (method §9, the paper's Fig. 5a): a pencil beam at normal incidence on a
//! semi-infinite half-space; the radially resolved diffuse reflectance R(r) by pure Monte
//! Carlo, by the hybrid method (either source placement) and by the Jensen dipole.
//!
//! ## Conventions
//! * The beam arrives along −z at the origin of [`HalfSpace`] (surface z = 0). Its entry
//!   is MCML's deterministic specular term: the fraction F_r(η, 1) = ((η−1)/(η+1))² is
//!   reported as `specular` and never enters R or `rd_total`; every photon starts at the
//!   origin with weight F_t = 1 − F_r ([`PathStart::pencil_beam`]).
//! * Everything is **per incident photon**: ring sums are divided by the number of photons
//!   and, for R(r), by the ring's area π((i+1)² − i²)Δr², so R(r) is a density per unit
//!   area averaged over the ring [iΔr, (i+1)Δr). `rd_total` counts all diffuse
//!   reflectance, beyond the last ring too.
//! * **Dipole** (**choice**): Jensen's R_d is the response to unit power *entering* the
//!   medium, so to compare with MC per incident photon it is multiplied by the entry's
//!   F_t: R(r) = F_t · ∫ R_d 2πr dr / area (exact ring integral), `rd_total` = F_t ·
//!   closed form (method §5). At η = 1, F_t = 1.
//! * **Hybrid, `paper` placement**: the corrected dipole is centred on the entry point
//!   (the origin), so a switched photon adds w_iso times the *exact* ring integral of
//!   R_da(r; z_ra) to every ring, and w_iso · total to `rd_total`. The ring integrals come
//!   from the tails T(r) = ∫_r^∞ R_da 2πr dr at the Δr-spaced edges, ring i = T(r_i) −
//!   T(r_{i+1}): one exp and one sqrt per edge and term, i.e. about 2·(bins + 1) of each per
//!   switched photon, which dominates the hybrid's cost in this experiment (it is the
//!   price of a noise-free histogram; a renderer evaluates R_da once per sample). The
//!   difference of two tails loses at most log₁₀(T/ring) digits of f64 (≈ 2 for the
//!   default rings), far below the statistical error.
//! * **Hybrid, `nearest` placement**: the dipole is centred on the surface point nearest
//!   to p_iso, off the beam axis, so the rings around the origin are not rings around the
//!   source. After the walk returns, [`NEAREST_SAMPLES`] surface points are drawn from
//!   R_da's exact radial sampler around the centre (uniform azimuth), using the photon's
//!   own stream (the tally never draws during the walk), and each adds w_iso·total/K to
//!   the ring that contains its distance from the origin; `rd_total` gets w_iso · total
//!   exactly.
//! * Standard errors are from per-photon contributions: for each ring (and for
//!   `rd_total`, and each band) the tally keeps the sum and the sum of squares of every
//!   photon's contribution, so correlations between the rings of one photon do not bias a
//!   band's error.

use std::time::Instant;

use indicatif::ProgressBar;
use sss_kernel::dipole::Dipole;
use sss_kernel::geometry::HalfSpace;
use sss_kernel::hybrid::SourcePlacement;
use sss_kernel::rng::stream;
use sss_kernel::walk::{photon_walk, Outcome, PathStart, WalkConfig};
use sss_kernel::Medium;

use crate::ledger::LedgerTotals;
use crate::method::Method;
use crate::parallel::{chunk_range, progress_bar, Pool};
use crate::render::Stop;
use crate::stats::mean_and_stderr;

mod report;
mod tally;

pub use report::{csv, figure, json, table};
pub use tally::{ring_integrals, RadialTally, Rings};
use tally::{sample_nearest, PhotonRecord};

/// Surface points sampled per switched photon with the `nearest` placement.
pub const NEAREST_SAMPLES: usize = 4;

/// The acceptance bands of E1, in units of ℓ': ring averages pooled
/// over [0.2, 0.5), [0.5, 1), [1, 2), [2, 3), [3, 5) ℓ'.
pub const ACCEPTANCE_BANDS: [(f64, f64); 5] =
    [(0.2, 0.5), (0.5, 1.0), (1.0, 2.0), (2.0, 3.0), (3.0, 5.0)];

/// What E1 runs on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SlabConfig {
    /// The medium (validated).
    pub medium: Medium,
    /// Photons traced (≥ 1).
    pub photons: u64,
    /// Global seed: photon i draws from `stream(seed, i)`.
    pub seed: u64,
    /// The radial histogram.
    pub rings: Rings,
    /// The event bound of a path (`WalkConfig::max_events`).
    pub max_events: u32,
}

/// Per-photon ledger tolerance checked by a debug assertion: the kernel's books balance
/// to f64 rounding of f32 weights, orders of magnitude below this.
const LEDGER_TOLERANCE: f64 = 1e-9;

/// One band of pooled rings, in length units (its JSON: `from`, `to`, `R`, `R_stderr`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Band {
    /// Inner radius (inclusive), length units.
    pub from: f64,
    /// Outer radius (exclusive), length units.
    pub to: f64,
    /// Ring-area-weighted mean of R over the band's rings (rings whose centres lie in
    /// [from, to)), per unit area per incident photon.
    #[serde(rename = "R")]
    pub value: f64,
    /// Its standard error (from per-photon band contributions; 0 for the dipole).
    #[serde(rename = "R_stderr")]
    pub stderr: f64,
}

/// The result of one method on E1 (its JSON: [`json`]).
#[derive(Clone, Debug, PartialEq)]
pub struct SlabResult {
    /// The method: [`Method::MonteCarlo`], [`Method::Hybrid`] or [`Method::Dipole`].
    pub method: Method,
    /// The medium.
    pub medium: Medium,
    /// Photons traced (0 for the dipole).
    pub photons: u64,
    /// The seed.
    pub seed: u64,
    /// The rings.
    pub rings: Rings,
    /// Ring centres.
    pub r: Vec<f64>,
    /// R(r), ring averages per unit area per incident photon.
    pub values: Vec<f64>,
    /// Standard errors of `values` (0 for the dipole).
    pub stderr: Vec<f64>,
    /// Total diffuse reflectance per incident photon (all radii).
    pub rd_total: f64,
    /// Its standard error.
    pub rd_total_stderr: f64,
    /// Specular reflectance F_r at normal incidence (not in R or `rd_total`).
    pub specular: f64,
    /// Mean scattering events per photon (0 for the dipole).
    pub mean_events: f64,
    /// Photons that reached the event bound.
    pub truncated: u64,
    /// The summed energy ledger (`None` for the dipole).
    pub ledger: Option<LedgerTotals>,
    /// The acceptance bands ([`ACCEPTANCE_BANDS`] × ℓ').
    pub bands: Vec<Band>,
    /// Wall-clock seconds of the run.
    pub seconds: f64,
}

/// Everything a chunk needs, computed once per run.
pub struct SlabRun {
    config: SlabConfig,
    method: Method,
    walk: WalkConfig,
    start: PathStart,
    specular: f32,
    dipole: Dipole,
    /// Ring index ranges of the bands, and the bands in length units.
    bands: Vec<(std::ops::Range<usize>, f64, f64)>,
}

impl SlabRun {
    /// Prepares `method` on `config`.
    #[must_use]
    pub fn new(config: &SlabConfig, method: Method) -> Self {
        let (start, specular) = PathStart::pencil_beam(config.medium.eta());
        let walk = WalkConfig {
            max_events: config.max_events,
            ..WalkConfig::with_method(method.walk().unwrap_or_default())
        };
        let mfp = f64::from(config.medium.transport_mfp());
        let bands = ACCEPTANCE_BANDS
            .iter()
            .map(|&(lo, hi)| (config.rings.within(lo * mfp, hi * mfp), lo * mfp, hi * mfp))
            .collect();
        Self {
            config: *config,
            method,
            walk,
            start,
            specular,
            dipole: Dipole::new(&config.medium),
            bands,
        }
    }

    /// The acceptance bands a tally of this run sums over.
    #[must_use]
    pub fn band_count(&self) -> usize {
        self.bands.len()
    }

    /// An empty tally of this run's shape.
    #[must_use]
    pub fn empty(&self) -> RadialTally {
        RadialTally::new(self.config.rings.bins, self.bands.len())
    }

    /// The tally of chunk `chunk` (photons [`chunk_range`]`(photons, chunk)`): the unit of
    /// parallel work, and of sharding a run across machines. Depends only on the run and
    /// `chunk`. The dipole method traces no photons and returns an empty tally.
    #[must_use]
    pub fn chunk(&self, chunk: u64) -> RadialTally {
        let mut tally = self.empty();
        if !self.method.traces_paths() {
            return tally;
        }
        let rings = self.config.rings;
        let mut contribution = vec![0.0_f64; rings.bins];
        let mut tails = vec![0.0_f64; rings.bins + 1];
        for index in chunk_range(self.config.photons, chunk) {
            let mut rng = stream(self.config.seed, index);
            let mut record = PhotonRecord::default();
            let summary = photon_walk(
                &self.config.medium,
                &HalfSpace,
                &self.walk,
                &self.start,
                &mut record,
                &mut rng,
            );
            debug_assert!(
                summary.ledger.imbalance().abs() <= LEDGER_TOLERANCE * summary.ledger.incident,
                "photon {index}: ledger {:?} does not balance",
                summary.ledger
            );
            tally.photons += 1;
            tally.events += u64::from(summary.events);
            if summary.outcome == Outcome::Truncated {
                tally.truncated += 1;
            }
            tally.ledger.add(&summary.ledger);

            if let Some((point, weight)) = record.exit {
                // One exit: one ring (or none, beyond the last).
                let w = f64::from(weight);
                let r = f64::from(point.x).hypot(f64::from(point.y));
                if let Some(i) = rings.index(r) {
                    self.add_sparse(&mut tally, &[(i, w)]);
                }
                tally.total += w;
                tally.total_sq += w * w;
            } else if let Some(source) = record.source {
                let w = f64::from(source.weight);
                let pair = source.dipole(&self.dipole);
                let photon_total = w * pair.total();
                tally.total += photon_total;
                tally.total_sq += photon_total * photon_total;
                match self.method.placement().unwrap_or_default() {
                    SourcePlacement::Paper => {
                        ring_integrals(&pair, &rings, &mut tails, &mut contribution);
                        for c in &mut contribution {
                            *c *= w;
                        }
                        self.add_dense(&mut tally, &contribution);
                    }
                    SourcePlacement::Nearest => {
                        let hits = sample_nearest(&source, &pair, &rings, photon_total, &mut rng);
                        self.add_sparse(&mut tally, &hits[..]);
                    }
                }
            }
        }
        tally
    }

    /// Adds one photon's contributions to every ring (`contribution[i]` for ring i).
    fn add_dense(&self, tally: &mut RadialTally, contribution: &[f64]) {
        for ((s, s2), &c) in tally
            .sum
            .iter_mut()
            .zip(&mut tally.sum_sq)
            .zip(contribution)
        {
            *s += c;
            *s2 += c * c;
        }
        for (b, (range, _, _)) in self.bands.iter().enumerate() {
            let c: f64 = contribution[range.clone()].iter().sum();
            tally.band_sum[b] += c;
            tally.band_sum_sq[b] += c * c;
        }
    }

    /// Adds one photon's contributions to a few rings: `(ring, value)` pairs with
    /// distinct rings.
    fn add_sparse(&self, tally: &mut RadialTally, hits: &[(usize, f64)]) {
        for &(i, c) in hits {
            tally.sum[i] += c;
            tally.sum_sq[i] += c * c;
        }
        for (b, (range, _, _)) in self.bands.iter().enumerate() {
            let c: f64 = hits
                .iter()
                .filter(|(i, _)| range.contains(i))
                .map(|&(_, c)| c)
                .sum();
            if c != 0.0 {
                tally.band_sum[b] += c;
                tally.band_sum_sq[b] += c * c;
            }
        }
    }

    /// Turns the run's merged tally into R(r), totals and errors.
    #[must_use]
    pub fn finish(&self, tally: &RadialTally, seconds: f64) -> SlabResult {
        let rings = self.config.rings;
        let r: Vec<f64> = (0..rings.bins).map(|i| rings.centre(i)).collect();
        let specular = f64::from(self.specular);
        if !self.method.traces_paths() {
            return self.finish_dipole(r, seconds);
        }
        let n = tally.photons;
        let (values, stderr): (Vec<f64>, Vec<f64>) = (0..rings.bins)
            .map(|i| {
                let (mean, se) = mean_and_stderr(tally.sum[i], tally.sum_sq[i], n);
                let area = rings.area(i);
                (mean / area, se / area)
            })
            .unzip();
        let (rd_total, rd_total_stderr) = mean_and_stderr(tally.total, tally.total_sq, n);
        let bands = self
            .bands
            .iter()
            .enumerate()
            .map(|(b, (range, from, to))| {
                let area: f64 = range.clone().map(|i| rings.area(i)).sum();
                let (mean, se) = mean_and_stderr(tally.band_sum[b], tally.band_sum_sq[b], n);
                let (value, stderr) = if area > 0.0 {
                    (mean / area, se / area)
                } else {
                    (0.0, 0.0)
                };
                Band {
                    from: *from,
                    to: *to,
                    value,
                    stderr,
                }
            })
            .collect();
        SlabResult {
            method: self.method,
            medium: self.config.medium,
            photons: n,
            seed: self.config.seed,
            rings,
            r,
            values,
            stderr,
            rd_total,
            rd_total_stderr,
            specular,
            mean_events: if n > 0 {
                tally.events as f64 / n as f64
            } else {
                0.0
            },
            truncated: tally.truncated,
            ledger: Some(tally.ledger),
            bands,
            seconds,
        }
    }

    /// The dipole's closed forms, scaled by the entry's F_t (module docs).
    fn finish_dipole(&self, r: Vec<f64>, seconds: f64) -> SlabResult {
        let rings = self.config.rings;
        let f_t = f64::from(self.start.weight);
        let albedo = self.dipole.reduced_albedo();
        let pair = self.dipole.pair();
        let ring_power: Vec<f64> = (0..rings.bins)
            .map(|i| f_t * albedo * pair.ring(rings.edge(i), rings.edge(i + 1)))
            .collect();
        let values = ring_power
            .iter()
            .enumerate()
            .map(|(i, p)| p / rings.area(i))
            .collect();
        let bands = self
            .bands
            .iter()
            .map(|(range, from, to)| {
                let area: f64 = range.clone().map(|i| rings.area(i)).sum();
                let power: f64 = ring_power[range.clone()].iter().sum();
                Band {
                    from: *from,
                    to: *to,
                    value: if area > 0.0 { power / area } else { 0.0 },
                    stderr: 0.0,
                }
            })
            .collect();
        SlabResult {
            method: self.method,
            medium: self.config.medium,
            photons: 0,
            seed: self.config.seed,
            rings,
            r,
            values,
            stderr: vec![0.0; rings.bins],
            rd_total: f_t * self.dipole.rd_total(),
            rd_total_stderr: 0.0,
            specular: f64::from(self.specular),
            mean_events: 0.0,
            truncated: 0,
            ledger: None,
            bands,
            seconds,
        }
    }
}

/// Runs `method` on `config` on `pool`, advancing `progress` per chunk.
#[must_use]
pub fn run_slab(
    config: &SlabConfig,
    method: Method,
    pool: &Pool,
    progress: &ProgressBar,
) -> SlabResult {
    run_slab_until(config, method, pool, progress, &Stop::never())
        .expect("a stop that is never requested never stops a run")
}

/// [`run_slab`], abandoned when `stop` is requested: no chunk starts after the request,
/// and the result is `None`. Not stopped, it is [`run_slab`]'s
/// result bit for bit (the same chunk tallies folded in the same order). A caller that
/// stops a run from another thread (the Python binding, polling for Ctrl-C) sets the
/// stop's flag; chunks in progress finish first, so a stop takes effect within one chunk
/// per thread.
#[must_use]
pub fn run_slab_until(
    config: &SlabConfig,
    method: Method,
    pool: &Pool,
    progress: &ProgressBar,
    stop: &Stop,
) -> Option<SlabResult> {
    let started = Instant::now();
    let run = SlabRun::new(config, method);
    let tally = if method.traces_paths() {
        pool.run_until(
            config.photons,
            progress,
            run.empty(),
            &|| stop.requested(),
            |k| run.chunk(k),
        )?
    } else {
        run.empty()
    };
    Some(run.finish(&tally, started.elapsed().as_secs_f64()))
}

/// The methods E1 runs: pure Monte Carlo, the hybrid (either placement) and the dipole.
#[must_use]
pub fn accepts(method: Method) -> bool {
    matches!(
        method,
        Method::MonteCarlo | Method::Hybrid(_) | Method::Dipole
    )
}

/// A whole E1 run: its configuration and the methods, in output order.
#[derive(Clone, Debug, PartialEq)]
pub struct SlabPlan {
    /// What to run on.
    pub config: SlabConfig,
    /// The methods, in output order (each [`accepts`]).
    pub methods: Vec<Method>,
}

/// Runs the plan's methods in order on `pool`, each with its own progress bar (hidden
/// with `quiet`).
///
/// # Errors
/// [`ExperimentError::Invalid`](super::ExperimentError::Invalid) for a method E1 does
/// not run (before any work).
pub fn run(
    plan: &SlabPlan,
    pool: &Pool,
    quiet: bool,
) -> Result<Vec<SlabResult>, super::ExperimentError> {
    if let Some(m) = plan.methods.iter().find(|m| !accepts(**m)) {
        return Err(super::ExperimentError::Invalid(format!(
            "invalid method = {m}: expected mc, hybrid-paper, hybrid-nearest or dipole"
        )));
    }
    Ok(plan
        .methods
        .iter()
        .map(|&method| {
            let photons = if method.traces_paths() {
                plan.config.photons
            } else {
                0
            };
            let bar = progress_bar(photons, &label(method), quiet || photons == 0);
            let result = run_slab(&plan.config, method, pool, &bar);
            bar.finish_and_clear();
            result
        })
        .collect())
}

/// E1's label of a method in tables and plots: `mc`, `hybrid (paper)`, `dipole`.
#[must_use]
pub fn label(method: Method) -> String {
    match method.placement() {
        Some(p) => format!("{} ({})", method.family(), p.name()),
        None => method.family().to_string(),
    }
}

/// The ratio of two results' band values with its standard error (errors treated as
/// independent, which overstates it when both runs share a seed), or `None` where the
/// denominator is 0.
#[must_use]
pub fn band_ratio(numerator: &Band, denominator: &Band) -> Option<(f64, f64)> {
    if denominator.value == 0.0 {
        return None;
    }
    let ratio = numerator.value / denominator.value;
    let rel_n = if numerator.value == 0.0 {
        0.0
    } else {
        numerator.stderr / numerator.value
    };
    let rel_d = denominator.stderr / denominator.value;
    Some((ratio, ratio.abs() * rel_n.hypot(rel_d)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn medium() -> Medium {
        Medium::new(1.0 / 101.0, 100.0 / 101.0, 0.0, 1.0).unwrap()
    }

    #[test]
    fn tail_differences_match_the_kernel_ring_integrals() {
        let dipole = Dipole::new(&medium());
        let rings = Rings { dr: 0.1, bins: 200 };
        for z in [1e-3_f32, 0.3, 1.0, 4.0, 30.0] {
            let pair = dipole.corrected(z);
            let mut tails = vec![0.0; rings.bins + 1];
            let mut ring = vec![0.0; rings.bins];
            ring_integrals(&pair, &rings, &mut tails, &mut ring);
            for (i, &c) in ring.iter().enumerate() {
                let exact = pair.ring(rings.edge(i), rings.edge(i + 1));
                let scale = exact.abs().max(1e-300);
                assert!(
                    (c - exact).abs() <= 1e-10 * scale + 1e-300,
                    "z {z}, ring {i}: {c} vs {exact}"
                );
            }
            let sum: f64 = ring.iter().sum::<f64>() + tails[rings.bins];
            assert!((sum - pair.total()).abs() <= 1e-12 * pair.total());
        }
    }

    #[test]
    fn rings_index_and_bands() {
        let rings = Rings { dr: 0.1, bins: 200 };
        assert_eq!(rings.index(0.0), Some(0));
        assert_eq!(rings.index(0.15), Some(1));
        assert_eq!(rings.index(19.99), Some(199));
        assert_eq!(rings.index(20.0), None);
        assert_eq!(rings.index(f64::NAN), None);
        assert_eq!(rings.within(0.2, 0.5), 2..5);
        assert_eq!(rings.within(3.0, 5.0), 30..50);
        assert_eq!(rings.within(30.0, 50.0), 200..200);
    }

    #[test]
    fn a_stoppable_run_is_the_run_and_a_stopped_one_gives_nothing() {
        let config = SlabConfig {
            medium: medium(),
            photons: 9000,
            seed: 3,
            rings: Rings { dr: 0.1, bins: 20 },
            max_events: 100_000,
        };
        let pool = Pool::new(Some(2)).unwrap();
        let bar = ProgressBar::hidden();
        let method = Method::Hybrid(SourcePlacement::Paper);
        let mut whole = run_slab(&config, method, &pool, &bar);
        let mut until = run_slab_until(&config, method, &pool, &bar, &Stop::never()).unwrap();
        (whole.seconds, until.seconds) = (0.0, 0.0);
        assert_eq!(whole, until);
        let flag = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(true));
        let stopped = Stop::new(Some(flag), None);
        assert_eq!(run_slab_until(&config, method, &pool, &bar, &stopped), None);
        // The dipole traces nothing, so a stop cannot cut it short.
        assert!(run_slab_until(&config, Method::Dipole, &pool, &bar, &stopped).is_some());
    }

    #[test]
    fn chunk_tallies_are_reproducible() {
        let config = SlabConfig {
            medium: medium(),
            photons: 5000,
            seed: 7,
            rings: Rings { dr: 0.1, bins: 50 },
            max_events: 100_000,
        };
        for method in [
            Method::MonteCarlo,
            Method::Hybrid(SourcePlacement::Paper),
            Method::Hybrid(SourcePlacement::Nearest),
        ] {
            let run = SlabRun::new(&config, method);
            let a = run.chunk(1);
            assert_eq!(a.photons, 5000 - 4096);
            assert_eq!(a, run.chunk(1));
            assert_ne!(a, run.chunk(0));
            assert!(a.ledger.max_photon_imbalance <= LEDGER_TOLERANCE);
        }
    }
}
