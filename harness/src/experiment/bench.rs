//! The workloads of `sss bench`: the speed measurements, as a report that prints as
//! markdown tables or JSON. Benchmarks, never timed tests: nothing here asserts a rate;
//! the tests check only the structure and the answers (`harness/tests/bench.rs`).
//!
//! Groups (`--only`, default all):
//! * `walk`: photon throughput of pure MC and the hybrid (paper placement) on E1 (a
//!   half-space under a pencil beam at normal incidence, η = 1), **one thread**, for
//!   σs/σa = 10, 100, 1000 at g = 0 and σs/σa = 100 at g = 0.5 and 0.9: photons/s,
//!   events per photon, events/s, and the total diffuse reflectance with its standard
//!   error, and photons per CPU-second of the thread ([`thread_cpu_seconds`], steadier
//!   than wall-clock rates on a shared machine). For g = 0 the exact value
//!   1 − H(1)·√(1 − α) (Chandrasekhar's H-function for isotropic scattering,
//!   [`crate::experiment::chandrasekhar`]) gives each estimate's deviation in standard
//!   errors (MC must be unbiased; the hybrid's deviation is the dipole's approximation,
//!   not noise).
//!   Then the hybrid/MC ratios at σs/σa = 1000 (targets: ≥ 50× fewer events per photon,
//!   ≥ 30× more photons/s). With `--rounds N` each medium's MC and hybrid rows
//!   run N times in turn and each row is its fastest round (`round_rates` lists them all):
//!   noise on a shared machine only slows a run down, so the best of alternated rounds is
//!   the steadier figure for the ratios.
//! * `scaling`: wall time on 1 and on `--threads` threads of an E1 slab run (pure MC,
//!   σs/σa = 100, the parallel driver `crate::parallel` through
//!   [`run_slab`]) and of a hybrid render of the thick bunny (`crate::render`), with the
//!   speedup, the cores each run actually obtained (process CPU seconds / wall seconds:
//!   on a loaded machine the 2-thread run may get far fewer than 2) and whether the two
//!   results are bit-identical (they must be).
//! * `e5`: eye-path samples/s (pixel samples, background pixels included) rendering E5's
//!   thick and thin bunny by mc, hybrid and jensen, **one thread**.
//!
//! ## The walk loop
//! Each photon runs exactly as in `sss slab` (see `crate::experiment::slab`): the pencil
//! beam of [`PathStart::pencil_beam`], the kernel's `photon_walk` on [`HalfSpace`] with
//! `WalkConfig::with_method` (the kernel's defaults: implicit capture, roulette below
//! weight 1e-4 with survival 0.1, MCML's estimator; printed with the results), photon `i`
//! on `stream(seed, i)`. The tally is lean, like a renderer's or MCML's: the exit weight
//! (MC), or for a switched photon (hybrid) w_iso times the corrected dipole's total,
//! plus one exit radius drawn from the dipole's radial sampler (the dipole's sampling is
//! part of the hybrid's cost), and each photon's weighted exit radius (reported
//! as the reflectance-weighted mean exit radius, a cross-check between the methods).
//! A row runs whole chunks of [`CHUNK_PHOTONS`] photons until `--seconds` have passed,
//! or exactly `--photons` photons (`--quick`: 20,000), so fixed-count runs are
//! deterministic except for their times.

use std::fmt::Write as _;
use std::time::Instant;

use indicatif::ProgressBar;
use serde::Serialize;
use sss_kernel::dipole::Dipole;
use sss_kernel::geometry::HalfSpace;
use sss_kernel::hybrid::IsotropicSource;
use sss_kernel::rng::{stream, unit_f32};
use sss_kernel::walk::{photon_walk, PathStart, Tally, WalkConfig};
use sss_kernel::{Medium, Vec3};

use super::bunny::{e5_scene, E5_METHODS, E5_VARIANTS};
use super::chandrasekhar::exact_reflectance;
use super::events::ratio_medium;
use super::slab::{run_slab, Rings, SlabConfig};
use super::ExperimentError;
use crate::method::{Method, Placement};
use crate::parallel::{Pool, CHUNK_PHOTONS};
use crate::render::{self, Stop};
use crate::stats::mean_and_stderr;

/// The E1 media of the walk group: (σs/σa, g), σt = 1, η = 1.
pub const WALK_MEDIA: [(f64, f32); 5] = [
    (10.0, 0.0),
    (100.0, 0.0),
    (1000.0, 0.0),
    (100.0, 0.5),
    (100.0, 0.9),
];

/// The σs/σa of the hybrid/MC comparison (g = 0).
pub const RATIO_ROW: f64 = 1000.0;

/// The targets at σs/σa = 1000: MC events per photon / hybrid's, and hybrid
/// photons/s / MC's.
pub const TARGETS: (f64, f64) = (50.0, 30.0);

/// Photons per walk row with `--quick` (and no `--photons`).
pub const QUICK_PHOTONS: u64 = 20_000;

/// A group of measurements.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Group {
    /// Photon throughput on E1, one thread, and the hybrid/MC ratios.
    Walk,
    /// 1 → N thread scaling of a slab run and a render.
    Scaling,
    /// Eye-path samples/s on the E5 bunny scenes, one thread.
    E5,
}

/// How long a walk row runs.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Budget {
    /// Exactly this many photons.
    Photons(u64),
    /// Whole chunks until this many seconds have passed (at least one chunk).
    Seconds(f64),
}

/// A validated `sss bench` invocation.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchPlan {
    /// The groups, in output order.
    pub groups: Vec<Group>,
    /// Each walk row's budget.
    pub budget: Budget,
    /// Alternated rounds of the walk group (at least 1).
    pub rounds: u32,
    /// The slab run of the scaling group.
    pub scaling_photons: u64,
    /// The render of the scaling group: side and spp.
    pub scaling_render: (u32, u32),
    /// The E5 renders: side and spp.
    pub e5_render: (u32, u32),
    /// The top thread count of the scaling group.
    pub threads: usize,
    /// The walk rows' seed.
    pub seed: u64,
}

/// The CPU time the calling thread has run, in seconds, from Linux's
/// `/proc/thread-self/schedstat` (nanoseconds on the CPU; `None` elsewhere). On a shared
/// machine, rates per CPU-second are steadier than rates per wall-clock second: time
/// slices lost to other processes do not count (cache and memory contention still do).
#[must_use]
pub fn thread_cpu_seconds() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: u64 = text.split_whitespace().next()?.parse().ok()?;
    Some(ns as f64 * 1e-9)
}

/// The CPU time (user + system) of the whole process, in seconds, from fields 14 and 15
/// of Linux's `/proc/self/stat` (`None` elsewhere). They count in clock ticks of
/// USER_HZ = 100 (fixed by the kernel ABI on x86 and ARM), so the resolution is 10 ms.
#[must_use]
pub fn process_cpu_seconds() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/self/stat").ok()?;
    // The command name (field 2) is in parentheses and may contain spaces.
    let rest = text.rsplit_once(')')?.1;
    let mut fields = rest.split_whitespace().skip(11);
    let utime: u64 = fields.next()?.parse().ok()?;
    let stime: u64 = fields.next()?.parse().ok()?;
    Some((utime + stime) as f64 / 100.0)
}

/// CPU seconds spent by the process while `f` runs, with `f`'s result.
fn with_cpu<T>(f: impl FnOnce() -> T) -> (T, Option<f64>) {
    let before = process_cpu_seconds();
    let value = f();
    let cpu = before.zip(process_cpu_seconds()).map(|(a, b)| b - a);
    (value, cpu)
}

/// The load averages from `/proc/loadavg` (`None` elsewhere).
#[must_use]
pub fn load_average() -> Option<[f64; 3]> {
    let text = std::fs::read_to_string("/proc/loadavg").ok()?;
    let mut fields = text.split_whitespace().map(str::parse::<f64>);
    let mut next = || fields.next()?.ok();
    Some([next()?, next()?, next()?])
}

/// The methods of the walk rows, in order: pure MC and the hybrid (paper placement).
pub const WALK_METHODS: [Method; 2] = [Method::MonteCarlo, Method::HYBRID_PAPER];

/// The walk configuration every row uses, as printed.
#[derive(Clone, Debug, Serialize)]
pub struct WalkSettings {
    /// `implicit` (capture with roulette) or `analog`.
    pub absorption: String,
    /// Roulette below this fraction of the starting weight.
    pub roulette_threshold: f32,
    /// Roulette's survival probability.
    pub roulette_survival: f32,
    /// The event bound.
    pub max_events: u32,
    /// The hybrid's source placement.
    pub placement: &'static str,
    /// Threads (always 1: rates are per core).
    pub threads: usize,
    /// Alternated rounds; each row is its fastest (`--rounds`).
    pub rounds: u32,
}

/// One walk row.
#[derive(Clone, Debug, Serialize)]
pub struct WalkRow {
    /// `mc` or `hybrid`.
    pub method: &'static str,
    /// σs/σa (σt = 1).
    pub ratio: f64,
    /// g.
    pub g: f32,
    /// Photons traced.
    pub photons: u64,
    /// Wall-clock seconds (one thread).
    pub seconds: f64,
    /// CPU seconds of the thread (`None` where the OS does not say).
    pub cpu_seconds: Option<f64>,
    /// Photons per wall-clock second.
    pub photons_per_s: f64,
    /// Photons per CPU second.
    pub photons_per_cpu_s: Option<f64>,
    /// Mean scattering events per photon.
    pub events_per_photon: f64,
    /// Scattering events per second.
    pub events_per_s: f64,
    /// Total diffuse reflectance per incident photon.
    pub rd_total: f64,
    /// Its standard error.
    pub rd_total_stderr: f64,
    /// The exact value (g = 0), else `None`.
    pub exact: Option<f64>,
    /// (rd_total − exact) / stderr, else `None`.
    pub deviation_se: Option<f64>,
    /// Reflectance-weighted mean exit radius (ℓ = 1).
    pub mean_exit_radius: f64,
    /// Photons that reached the event bound.
    pub truncated: u64,
    /// The rate of every round, in order (photons per CPU second where the OS gives it,
    /// else per second); the row is the round with the largest. Filled in by the walk
    /// group, which runs the rounds.
    pub round_rates: Vec<f64>,
}

/// What one photon left: its exit, or its isotropic source.
#[derive(Default)]
struct Record {
    exit: Option<(Vec3, f32)>,
    source: Option<IsotropicSource>,
}

impl Tally for Record {
    fn exit(&mut self, point: Vec3, _direction: Vec3, weight: f32) {
        self.exit = Some((point, weight));
    }
    fn switch(&mut self, source: &IsotropicSource) {
        self.source = Some(*source);
    }
}

/// Sums over a row's photons.
#[derive(Default)]
struct RowSums {
    photons: u64,
    events: u64,
    truncated: u64,
    sum: f64,
    sum_sq: f64,
    radius: f64,
}

/// The kernel's walk configuration for `method` (the same as `sss slab`'s).
#[must_use]
pub fn walk_config(method: Method) -> WalkConfig {
    WalkConfig::with_method(method.walk().unwrap_or_default())
}

/// Traces photons `range` into `sums`.
fn trace(
    medium: &Medium,
    walk: &WalkConfig,
    start: &PathStart,
    dipole: &Dipole,
    seed: u64,
    range: std::ops::Range<u64>,
    sums: &mut RowSums,
) {
    for index in range {
        let mut rng = stream(seed, index);
        let mut record = Record::default();
        let summary = photon_walk(medium, &HalfSpace, walk, start, &mut record, &mut rng);
        sums.photons += 1;
        sums.events += u64::from(summary.events);
        if summary.outcome == sss_kernel::walk::Outcome::Truncated {
            sums.truncated += 1;
        }
        let (w, r) = if let Some((point, weight)) = record.exit {
            let r = f64::from(point.x).hypot(f64::from(point.y));
            (f64::from(weight), r)
        } else if let Some(source) = record.source {
            let pair = source.dipole(dipole);
            let w = f64::from(source.weight) * pair.total();
            let (xi_term, xi_radius) = (unit_f32(&mut rng), unit_f32(&mut rng));
            (w, f64::from(pair.sample_radius_only(xi_term, xi_radius)))
        } else {
            (0.0, 0.0)
        };
        sums.sum += w;
        sums.sum_sq += w * w;
        sums.radius += w * r;
    }
}

/// Runs one walk row on the calling thread.
#[must_use]
pub fn walk_row(ratio: f64, g: f32, method: Method, budget: Budget, seed: u64) -> WalkRow {
    // The media of WALK_MEDIA are valid by construction.
    let medium = ratio_medium(ratio, g, 1.0).expect("a valid E1 medium");
    let walk = walk_config(method);
    let (start, _) = PathStart::pencil_beam(medium.eta());
    let dipole = Dipole::new(&medium);
    let mut sums = RowSums::default();
    let cpu_started = thread_cpu_seconds();
    let started = Instant::now();
    match budget {
        Budget::Photons(n) => trace(&medium, &walk, &start, &dipole, seed, 0..n, &mut sums),
        Budget::Seconds(s) => {
            let mut next = 0;
            loop {
                let end = next + CHUNK_PHOTONS;
                trace(&medium, &walk, &start, &dipole, seed, next..end, &mut sums);
                next = end;
                if started.elapsed().as_secs_f64() >= s {
                    break;
                }
            }
        }
    }
    let seconds = started.elapsed().as_secs_f64().max(1e-9);
    let cpu_seconds = cpu_started
        .zip(thread_cpu_seconds())
        .map(|(a, b)| (b - a).max(1e-9));
    let (rd_total, rd_total_stderr) = mean_and_stderr(sums.sum, sums.sum_sq, sums.photons);
    let exact = exact_reflectance(&medium);
    let n = sums.photons as f64;
    WalkRow {
        method: method.family(),
        ratio,
        g,
        photons: sums.photons,
        seconds,
        cpu_seconds,
        photons_per_s: n / seconds,
        photons_per_cpu_s: cpu_seconds.map(|c| n / c),
        events_per_photon: sums.events as f64 / n,
        events_per_s: sums.events as f64 / seconds,
        rd_total,
        rd_total_stderr,
        exact,
        deviation_se: exact
            .filter(|_| rd_total_stderr > 0.0)
            .map(|e| (rd_total - e) / rd_total_stderr),
        mean_exit_radius: if sums.sum > 0.0 {
            sums.radius / sums.sum
        } else {
            0.0
        },
        truncated: sums.truncated,
        round_rates: Vec::new(), // the walk group's, which runs the rounds
    }
}

/// The hybrid against MC at σs/σa = [`RATIO_ROW`], g = 0.
#[derive(Clone, Debug, Serialize)]
pub struct HybridVsMc {
    /// σs/σa.
    pub ratio: f64,
    /// MC events per photon / hybrid events per photon.
    pub events_per_photon_ratio: f64,
    /// Hybrid photons/s / MC photons/s.
    pub photons_per_s_ratio: f64,
    /// The same per CPU second.
    pub photons_per_cpu_s_ratio: Option<f64>,
    /// The target for `events_per_photon_ratio`.
    pub events_target: f64,
    /// The target for `photons_per_s_ratio`.
    pub photons_per_s_target: f64,
}

/// 1 → N threads on one run.
#[derive(Clone, Debug, Serialize)]
pub struct Scaling {
    /// `slab` or `render`.
    pub run: String,
    /// What ran.
    pub what: String,
    /// The thread counts, [1, N].
    pub threads: [usize; 2],
    /// Wall-clock seconds at each.
    pub seconds: [f64; 2],
    /// CPU seconds of the process at each (`None` where the OS does not say).
    pub cpu_seconds: [Option<f64>; 2],
    /// CPU seconds / wall seconds at each: the cores the run actually got (on a loaded
    /// machine, the 2-thread run may get far fewer than 2, which caps its speedup).
    pub cores_obtained: [Option<f64>; 2],
    /// `seconds[0] / seconds[1]`.
    pub speedup: f64,
    /// Whether the two results are bit-identical.
    pub identical: bool,
}

/// One E5 render's rate.
#[derive(Clone, Debug, Serialize)]
pub struct E5Rate {
    /// `thick` or `thin`.
    pub variant: &'static str,
    /// `mc`, `hybrid` or `jensen`.
    pub method: &'static str,
    /// Side in pixels.
    pub resolution: u32,
    /// Samples per pixel.
    pub spp: u32,
    /// Pixel samples (eye paths) rendered.
    pub samples: u64,
    /// Wall-clock seconds (one thread).
    pub seconds: f64,
    /// Samples per second.
    pub samples_per_s: f64,
}

/// Everything `sss bench` measured.
#[derive(Clone, Debug, Serialize)]
pub struct BenchReport {
    /// Whether the binary has debug assertions (record only release numbers).
    pub debug_assertions: bool,
    /// Cores the OS reports.
    pub cores: usize,
    /// The 1, 5 and 15 minute load averages at the start (Linux `/proc/loadavg`).
    pub load_average: Option<[f64; 3]>,
    /// `--quick`.
    pub quick: bool,
    /// The walk configuration (walk group).
    pub walk_settings: Option<WalkSettings>,
    /// The walk rows: for each medium of [`WALK_MEDIA`], mc then hybrid.
    pub walk: Option<Vec<WalkRow>>,
    /// The hybrid/MC ratios.
    pub hybrid_vs_mc: Option<HybridVsMc>,
    /// The scaling runs.
    pub scaling: Option<Vec<Scaling>>,
    /// The E5 rates.
    pub e5: Option<Vec<E5Rate>>,
}

fn note(quiet: bool, message: &str) {
    if !quiet {
        eprintln!("bench: {message}");
    }
}

/// The rate a round is judged by: photons per CPU second where the OS gives it.
fn round_rate(row: &WalkRow) -> f64 {
    row.photons_per_cpu_s.unwrap_or(row.photons_per_s)
}

fn walk_group(plan: &BenchPlan, quiet: bool) -> (Vec<WalkRow>, HybridVsMc) {
    let mut rows = Vec::new();
    for &(ratio, g) in &WALK_MEDIA {
        // MC and hybrid alternate round by round, so that both meet the same moments of a
        // shared machine; each keeps its fastest round.
        let mut runs: [Vec<WalkRow>; 2] = [Vec::new(), Vec::new()];
        for round in 1..=plan.rounds {
            for (k, method) in WALK_METHODS.into_iter().enumerate() {
                note(
                    quiet,
                    &format!(
                        "walk {} sigma_s/sigma_a = {ratio}, g = {g} (round {round}/{})",
                        method.family(),
                        plan.rounds
                    ),
                );
                runs[k].push(walk_row(ratio, g, method, plan.budget, plan.seed));
            }
        }
        for runs in runs {
            let round_rates: Vec<f64> = runs.iter().map(round_rate).collect();
            let mut row = runs
                .into_iter()
                .max_by(|a, b| round_rate(a).total_cmp(&round_rate(b)))
                .expect("at least one round");
            row.round_rates = round_rates;
            rows.push(row);
        }
    }
    let find = |m: &str| {
        rows.iter()
            .find(|r| r.method == m && r.ratio == RATIO_ROW && r.g == 0.0)
            .expect("the ratio row is in WALK_MEDIA")
    };
    let (mc, hybrid) = (find("mc"), find("hybrid"));
    let ratios = HybridVsMc {
        ratio: RATIO_ROW,
        events_per_photon_ratio: mc.events_per_photon / hybrid.events_per_photon,
        photons_per_s_ratio: hybrid.photons_per_s / mc.photons_per_s,
        photons_per_cpu_s_ratio: hybrid
            .photons_per_cpu_s
            .zip(mc.photons_per_cpu_s)
            .map(|(h, m)| h / m),
        events_target: TARGETS.0,
        photons_per_s_target: TARGETS.1,
    };
    (rows, ratios)
}

fn scaling_group(plan: &BenchPlan, quiet: bool) -> Result<Vec<Scaling>, ExperimentError> {
    let counts = [1, plan.threads];
    let mut out = Vec::new();

    let config = SlabConfig {
        medium: ratio_medium(100.0, 0.0, 1.0)?,
        photons: plan.scaling_photons,
        seed: plan.seed,
        rings: Rings { dr: 0.1, bins: 200 },
        max_events: WalkConfig::default().max_events,
    };
    let mut results = Vec::new();
    let mut cpu = [None; 2];
    for (k, &threads) in counts.iter().enumerate() {
        note(quiet, &format!("scaling slab on {threads} thread(s)"));
        let pool = Pool::new(Some(threads))?;
        let (result, c) =
            with_cpu(|| run_slab(&config, Method::MonteCarlo, &pool, &ProgressBar::hidden()));
        results.push(result);
        cpu[k] = c;
    }
    let seconds = [results[0].seconds, results[1].seconds];
    out.push(Scaling {
        run: "slab".to_string(),
        what: format!(
            "sss slab --method mc --ratio 100 --photons {} (200 rings)",
            plan.scaling_photons
        ),
        threads: counts,
        seconds,
        cpu_seconds: cpu,
        cores_obtained: obtained(cpu, seconds),
        speedup: seconds[0] / seconds[1].max(1e-9),
        identical: results[0].rd_total.to_bits() == results[1].rd_total.to_bits()
            && results[0].values == results[1].values,
    });

    let (res, spp) = plan.scaling_render;
    let mut scene = e5_scene("thick", res)?;
    scene.settings.method = Method::HYBRID_PAPER;
    scene.settings.spp = spp;
    let mut images = Vec::new();
    let mut times = [0.0; 2];
    let mut cpu = [None; 2];
    for (k, &threads) in counts.iter().enumerate() {
        note(quiet, &format!("scaling render on {threads} thread(s)"));
        let pool = Pool::new(Some(threads))?;
        let (r, c) =
            with_cpu(|| render::render(&scene, &pool, &ProgressBar::hidden(), &Stop::never()));
        times[k] = r.seconds;
        cpu[k] = c;
        images.push(r.film.image());
    }
    out.push(Scaling {
        run: "render".to_string(),
        what: format!("thick bunny (E5), hybrid, {res}x{res}, {spp} spp"),
        threads: counts,
        seconds: times,
        cpu_seconds: cpu,
        cores_obtained: obtained(cpu, times),
        speedup: times[0] / times[1].max(1e-9),
        identical: images[0] == images[1],
    });
    Ok(out)
}

fn obtained(cpu: [Option<f64>; 2], wall: [f64; 2]) -> [Option<f64>; 2] {
    [0, 1].map(|k| cpu[k].map(|c| c / wall[k].max(1e-9)))
}

fn e5_group(plan: &BenchPlan, quiet: bool) -> Result<Vec<E5Rate>, ExperimentError> {
    let (res, spp) = plan.e5_render;
    let pool = Pool::new(Some(1))?;
    let mut out = Vec::new();
    for variant in E5_VARIANTS {
        let base = e5_scene(variant, res)?;
        for method in E5_METHODS {
            note(quiet, &format!("e5 {variant} {}", method.name()));
            let mut scene = base.clone();
            scene.settings.method = method;
            scene.settings.spp = spp;
            let r = render::render(&scene, &pool, &ProgressBar::hidden(), &Stop::never());
            let samples = scene.camera.pixels() * u64::from(spp);
            let seconds = r.seconds.max(1e-9);
            out.push(E5Rate {
                variant,
                method: method.name(),
                resolution: res,
                spp,
                samples,
                seconds,
                samples_per_s: samples as f64 / seconds,
            });
        }
    }
    Ok(out)
}

/// Runs the plan's groups.
///
/// # Errors
/// [`ExperimentError`] if threads cannot start or a built-in scene does not parse.
pub fn run(plan: &BenchPlan, quick: bool, quiet: bool) -> Result<BenchReport, ExperimentError> {
    let walk = walk_config(Method::MonteCarlo);
    let mut report = BenchReport {
        debug_assertions: cfg!(debug_assertions),
        cores: std::thread::available_parallelism().map_or(1, std::num::NonZeroUsize::get),
        load_average: load_average(),
        quick,
        walk_settings: None,
        walk: None,
        hybrid_vs_mc: None,
        scaling: None,
        e5: None,
    };
    for group in &plan.groups {
        match group {
            Group::Walk => {
                report.walk_settings = Some(WalkSettings {
                    absorption: format!("{:?}", walk.absorption).to_lowercase(),
                    roulette_threshold: walk.roulette_threshold,
                    roulette_survival: walk.roulette_survival,
                    max_events: walk.max_events,
                    placement: Placement::Paper.name(),
                    threads: 1,
                    rounds: plan.rounds,
                });
                let (rows, ratios) = walk_group(plan, quiet);
                report.walk = Some(rows);
                report.hybrid_vs_mc = Some(ratios);
            }
            Group::Scaling => report.scaling = Some(scaling_group(plan, quiet)?),
            Group::E5 => report.e5 = Some(e5_group(plan, quiet)?),
        }
    }
    Ok(report)
}

/// `1234567` as `1,234,567`.
fn grouped(x: f64) -> String {
    let digits = format!("{:.0}", x.max(0.0));
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    out
}

fn cores(x: Option<f64>) -> String {
    x.map_or("—".to_string(), |c| format!("{c:.2}"))
}

/// The markdown report.
#[must_use]
pub fn markdown(report: &BenchReport) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "sss bench{}: {} build, {} cores reported, load average at the start {}\n",
        if report.quick { " --quick" } else { "" },
        if report.debug_assertions {
            "debug-assertions (not a release number)"
        } else {
            "release"
        },
        report.cores,
        report
            .load_average
            .map_or("unknown".to_string(), |l| format!(
                "{} {} {}",
                l[0], l[1], l[2]
            ))
    );
    if let (Some(cfg), Some(rows)) = (&report.walk_settings, &report.walk) {
        let _ = writeln!(
            s,
            "### Photon throughput on E1 (half-space, normal incidence, eta = 1), one thread\n"
        );
        let _ = writeln!(
            s,
            "Walk: {} absorption, roulette below {:e} with survival {}, at most {} events; hybrid placement {}.\n",
            cfg.absorption, cfg.roulette_threshold, cfg.roulette_survival, cfg.max_events, cfg.placement
        );
        if cfg.rounds > 1 {
            let _ = writeln!(
                s,
                "Each row is the fastest of {} rounds, MC and hybrid alternated.\n",
                cfg.rounds
            );
        }
        let _ = writeln!(
            s,
            "| method | σs/σa | g | photons | photons/s | photons/CPU-s | events/photon | M events/s | R total ± SE | exact | (R − exact)/SE |"
        );
        let _ = writeln!(s, "|---|---|---|---|---|---|---|---|---|---|---|");
        for r in rows {
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {} | {} | {:.2} | {:.2} | {:.5} ± {:.5} | {} | {} |",
                r.method,
                r.ratio,
                r.g,
                grouped(r.photons as f64),
                grouped(r.photons_per_s),
                r.photons_per_cpu_s.map_or("—".to_string(), grouped),
                r.events_per_photon,
                r.events_per_s / 1e6,
                r.rd_total,
                r.rd_total_stderr,
                r.exact.map_or("—".to_string(), |e| format!("{e:.5}")),
                r.deviation_se
                    .map_or("—".to_string(), |d| format!("{d:+.1}")),
            );
        }
        if let Some(h) = &report.hybrid_vs_mc {
            let _ = writeln!(
                s,
                "\nHybrid against MC at σs/σa = {}, g = 0: {:.1}× fewer events per photon (target ≥ {}×), {:.1}× the photons/s (per CPU-second: {}; target ≥ {}×).\n",
                h.ratio,
                h.events_per_photon_ratio,
                h.events_target,
                h.photons_per_s_ratio,
                h.photons_per_cpu_s_ratio
                    .map_or("—".to_string(), |r| format!("{r:.1}×")),
                h.photons_per_s_target
            );
        }
    }
    if let Some(rows) = &report.scaling {
        let _ = writeln!(s, "### Parallel scaling\n");
        let _ = writeln!(
            s,
            "| run | threads | seconds | speedup | cores obtained (CPU s / wall s) | bit-identical |\n|---|---|---|---|---|---|"
        );
        for r in rows {
            let _ = writeln!(
                s,
                "| {}: {} | {} → {} | {:.3} → {:.3} | {:.2}× | {} → {} | {} |",
                r.run,
                r.what,
                r.threads[0],
                r.threads[1],
                r.seconds[0],
                r.seconds[1],
                r.speedup,
                cores(r.cores_obtained[0]),
                cores(r.cores_obtained[1]),
                if r.identical { "yes" } else { "NO" }
            );
        }
        s.push('\n');
    }
    if let Some(rows) = &report.e5 {
        let _ = writeln!(s, "### E5 eye-path samples/s (bunny), one thread\n");
        let _ = writeln!(
            s,
            "| scene | method | pixels × spp | seconds | samples/s |\n|---|---|---|---|---|"
        );
        for r in rows {
            let _ = writeln!(
                s,
                "| {} | {} | {}² × {} | {:.3} | {} |",
                r.variant,
                r.method,
                r.resolution,
                r.spp,
                r.seconds,
                grouped(r.samples_per_s)
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grouped_thousands() {
        assert_eq!(grouped(0.4), "0");
        assert_eq!(grouped(999.0), "999");
        assert_eq!(grouped(1000.0), "1,000");
        assert_eq!(grouped(1_234_567.0), "1,234,567");
    }
}
