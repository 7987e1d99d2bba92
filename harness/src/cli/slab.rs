//! `sss slab`: E1, the radially resolved diffuse reflectance R(r) of a semi-infinite
//! medium under a pencil beam at normal incidence (the paper's Fig. 5a), by pure Monte
//! Carlo, the hybrid method and the Jensen dipole. See [`crate::experiment::slab`] for the
//! estimators and their conventions.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use sss_kernel::hybrid::SourcePlacement;
use sss_kernel::Medium;

use super::{at_least_one, check_ratio, check_threads, medium, narrow, CliError};
use crate::experiment::events::ratio_medium;
use crate::experiment::slab::{band_ratio, run_slab, Rings, SlabConfig, SlabMethod, SlabResult};
use crate::output::csv::write_slab_csv;
use crate::output::json::SlabJson;
use crate::output::plot;
use crate::parallel::{progress_bar, Runner};
use crate::shard::slab::write_partial;
use crate::shard::ShardSpec;

/// The most rings `--bins` accepts (the paper placement costs about two exponentials per
/// ring per photon).
pub const MAX_BINS: usize = 100_000;

/// The range `--dr` accepts, in the medium's length unit.
pub const DR_RANGE: (f64, f64) = (1e-9, 1e9);

/// Which methods `sss slab` runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// Pure Monte Carlo.
    Mc,
    /// The hybrid method (placement from --placement).
    Hybrid,
    /// The Jensen dipole (closed form).
    Dipole,
    /// All three, in the order mc, hybrid, dipole.
    All,
}

/// The hybrid's source placement (SPEC §6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum PlacementArg {
    /// Centred on the entry point, depth = distance to it (the paper's).
    Paper,
    /// Centred on the surface point nearest the source, depth = its depth.
    Nearest,
}

impl From<PlacementArg> for SourcePlacement {
    fn from(p: PlacementArg) -> Self {
        match p {
            PlacementArg::Paper => Self::Paper,
            PlacementArg::Nearest => Self::Nearest,
        }
    }
}

/// Options of `sss slab`.
#[derive(Clone, Debug, Args)]
pub struct SlabArgs {
    /// Scattering coefficient σs [1/length] (default 100/101: σt = 1, σs/σa = 100).
    #[arg(long, allow_negative_numbers = true, conflicts_with = "ratio")]
    pub sigma_s: Option<f64>,
    /// Absorption coefficient σa [1/length] (default 1/101).
    #[arg(long, allow_negative_numbers = true, conflicts_with = "ratio")]
    pub sigma_a: Option<f64>,
    /// σs/σa with σt = 1 (instead of --sigma-s and --sigma-a).
    #[arg(long, allow_negative_numbers = true)]
    pub ratio: Option<f64>,
    /// Henyey-Greenstein mean cosine g, in (-1, 1).
    #[arg(long = "g", default_value_t = 0.0, allow_negative_numbers = true)]
    pub g: f64,
    /// Relative index of refraction η = n_medium / n_outside (> 0).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub eta: f64,
    /// Which estimator(s) to run.
    #[arg(long, value_enum, default_value_t = MethodArg::All)]
    pub method: MethodArg,
    /// Photons per Monte Carlo method.
    #[arg(long, default_value_t = 1_000_000, allow_negative_numbers = true)]
    pub photons: u64,
    /// Seed: photon i draws from stream (seed, i).
    #[arg(long, default_value_t = 1, allow_negative_numbers = true)]
    pub seed: u64,
    /// Ring width Δr \[length\].
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub dr: f64,
    /// Number of rings.
    #[arg(long, default_value_t = 200, allow_negative_numbers = true)]
    pub bins: usize,
    /// The hybrid's source placement.
    #[arg(long, value_enum, default_value_t = PlacementArg::Paper)]
    pub placement: PlacementArg,
    /// Worker threads (default: one per core). Results do not depend on it.
    #[arg(long, allow_negative_numbers = true)]
    pub threads: Option<usize>,
    /// Print JSON on stdout (one object, or an array for --method all) instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also write R(r) as CSV to this file.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Also plot R(r) (Fig. 5a) to this .png or .svg file.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Most scattering events per path; longer paths end truncated (and are counted).
    #[arg(long, default_value_t = 100_000, allow_negative_numbers = true)]
    pub max_events: u32,
    /// Run only shard I of N (0-based, 0 <= I < N: contiguous chunks of 4096 photons) and
    /// write it to --partial; `sss merge` combines the N partials into this run's output.
    #[arg(long, value_name = "I/N")]
    pub shard: Option<String>,
    /// Write the (shard's) partial result to this file instead of printing results (with
    /// --partial alone: the whole run as shard 0/1).
    #[arg(long, value_name = "FILE")]
    pub partial: Option<PathBuf>,
}

/// A validated `sss slab` invocation.
#[derive(Clone, Debug, PartialEq)]
pub struct SlabPlan {
    /// What to run on.
    pub config: SlabConfig,
    /// The methods, in output order.
    pub methods: Vec<SlabMethod>,
}

impl SlabArgs {
    /// The medium from --sigma-s/--sigma-a or --ratio, and --g, --eta.
    ///
    /// # Errors
    /// [`CliError::Input`] naming the first bad value.
    pub fn medium(&self) -> Result<Medium, CliError> {
        let g = narrow("g", self.g)?;
        let eta = narrow("eta", self.eta)?;
        match self.ratio {
            Some(ratio) => {
                check_ratio(ratio)?;
                Ok(ratio_medium(ratio, g, eta)?)
            }
            None => medium(
                narrow("sigma_a", self.sigma_a.unwrap_or(1.0 / 101.0))?,
                narrow("sigma_s", self.sigma_s.unwrap_or(100.0 / 101.0))?,
                g,
                eta,
            ),
        }
    }

    /// Validates every option.
    ///
    /// # Errors
    /// [`CliError::Input`] naming the first bad value.
    pub fn plan(&self) -> Result<SlabPlan, CliError> {
        let medium = self.medium()?;
        at_least_one("photons", self.photons)?;
        at_least_one("max-events", u64::from(self.max_events))?;
        check_threads(self.threads)?;
        if !(self.dr >= DR_RANGE.0 && self.dr <= DR_RANGE.1) {
            return Err(CliError::Input(format!(
                "invalid dr = {}: expected a ring width from {:e} to {:e}",
                self.dr, DR_RANGE.0, DR_RANGE.1
            )));
        }
        if !(1..=MAX_BINS).contains(&self.bins) {
            return Err(CliError::Input(format!(
                "invalid bins = {}: expected an integer from 1 to {MAX_BINS}",
                self.bins
            )));
        }
        if let Some(path) = &self.plot {
            plot::format_of(path).map_err(CliError::Input)?;
        }
        let hybrid = SlabMethod::Hybrid(self.placement.into());
        let methods = match self.method {
            MethodArg::Mc => vec![SlabMethod::MonteCarlo],
            MethodArg::Hybrid => vec![hybrid],
            MethodArg::Dipole => vec![SlabMethod::Dipole],
            MethodArg::All => vec![SlabMethod::MonteCarlo, hybrid, SlabMethod::Dipole],
        };
        Ok(SlabPlan {
            config: SlabConfig {
                medium,
                photons: self.photons,
                seed: self.seed,
                rings: Rings {
                    dr: self.dr,
                    bins: self.bins,
                },
                max_events: self.max_events,
            },
            methods,
        })
    }
}

/// Runs the plan's methods in order, each with its own progress bar.
///
/// # Errors
/// [`CliError::Failure`] if the worker threads cannot start.
pub fn run_plan(
    plan: &SlabPlan,
    threads: Option<usize>,
    quiet: bool,
) -> Result<Vec<SlabResult>, CliError> {
    let runner = Runner::new(threads).map_err(|e| CliError::Failure(e.to_string()))?;
    Ok(plan
        .methods
        .iter()
        .map(|&method| {
            let photons = if method == SlabMethod::Dipole {
                0
            } else {
                plan.config.photons
            };
            let bar = progress_bar(photons, &method.label(), quiet || photons == 0);
            let result = run_slab(&plan.config, method, &runner, &bar);
            bar.finish_and_clear();
            result
        })
        .collect())
}

impl SlabArgs {
    /// `--shard I/N --partial FILE`, validated: `None` for an unsharded run.
    ///
    /// # Errors
    /// [`CliError::Input`]: a bad `I/N`, `--shard` without `--partial`, or `--partial`
    /// with an output option (those belong to `sss merge`).
    pub fn shard_plan(&self) -> Result<Option<(ShardSpec, PathBuf)>, CliError> {
        let shard = self
            .shard
            .as_deref()
            .map(str::parse::<ShardSpec>)
            .transpose()
            .map_err(CliError::Input)?;
        match (&self.partial, shard) {
            (None, None) => Ok(None),
            (None, Some(s)) => Err(CliError::Input(format!(
                "invalid shard = {s} without --partial: expected --partial FILE to write the shard's result to"
            ))),
            (Some(path), _) if self.json || self.csv.is_some() || self.plot.is_some() => {
                Err(CliError::Input(format!(
                    "invalid --partial {} with --json, --csv or --plot: expected those on sss merge, which prints the merged result",
                    path.display()
                )))
            }
            (Some(path), s) => Ok(Some((s.unwrap_or(ShardSpec::WHOLE), path.clone()))),
        }
    }
}

/// `sss slab`.
///
/// # Errors
/// [`CliError::Input`] for bad options (before any work), [`CliError::Failure`] if an
/// output cannot be written.
pub fn run(args: &SlabArgs) -> Result<(), CliError> {
    let plan = args.plan()?;
    if let Some((shard, path)) = args.shard_plan()? {
        let runner = Runner::new(args.threads).map_err(|e| CliError::Failure(e.to_string()))?;
        let (header, trailer) = write_partial(
            &plan.config,
            &plan.methods,
            shard,
            &path,
            &runner,
            args.quiet,
        )?;
        println!(
            "wrote {}: shard {} of run {}, chunks {}..{} of {}, {} of {} photons, {:.2} s",
            path.display(),
            header.shard,
            header.run_hash,
            header.chunks.start,
            header.chunks.end,
            header.chunks.total,
            header.units.shard,
            header.units.total,
            trailer.seconds.iter().sum::<f64>()
        );
        return Ok(());
    }
    let results = run_plan(&plan, args.threads, args.quiet)?;
    write_outputs(
        &plan,
        &results,
        args.json,
        args.csv.as_deref(),
        args.plot.as_deref(),
    )
}

/// Prints `results` (a table, or with `json` the JSON: one object, or an array when the
/// plan has several methods) and writes the CSV and plot if asked: the output of
/// `sss slab`, and of `sss merge` of its partials.
///
/// # Errors
/// [`CliError::Failure`] if an output cannot be written.
pub fn write_outputs(
    plan: &SlabPlan,
    results: &[SlabResult],
    json: bool,
    csv: Option<&Path>,
    plot: Option<&Path>,
) -> Result<(), CliError> {
    let medium = &plan.config.medium;
    if json {
        let text = if plan.methods.len() > 1 {
            let views: Vec<SlabJson<'_>> =
                results.iter().map(|r| SlabJson::new(r, medium)).collect();
            serde_json::to_string(&views)
        } else {
            serde_json::to_string(&SlabJson::new(&results[0], medium))
        }
        .map_err(|e| CliError::Failure(format!("cannot format the JSON: {e}")))?;
        println!("{text}");
    } else {
        print!("{}", table(plan, results));
    }
    if let Some(path) = csv {
        write_slab_csv(path, results).map_err(CliError::Failure)?;
    }
    if let Some(path) = plot {
        let figure = plot::slab_figure(results, &medium_summary(medium));
        plot::save(path, &figure).map_err(CliError::Failure)?;
    }
    Ok(())
}

/// `sigma_s/sigma_a = 100, g = 0, eta = 1`.
fn medium_summary(medium: &Medium) -> String {
    let ratio = if medium.sigma_a() > 0.0 {
        format!(
            "{:.4}",
            f64::from(medium.sigma_s()) / f64::from(medium.sigma_a())
        )
        .trim_end_matches('0')
        .trim_end_matches('.')
        .to_string()
    } else {
        "inf".to_string()
    };
    format!(
        "sigma_s/sigma_a = {ratio}, g = {}, eta = {}",
        medium.g(),
        medium.eta()
    )
}

/// The readable report: medium, totals per method, R at a few radii, and, when Monte
/// Carlo ran, every other method's ratio to it in the acceptance bands.
#[must_use]
pub fn table(plan: &SlabPlan, results: &[SlabResult]) -> String {
    let c = &plan.config;
    let m = &c.medium;
    let mfp = f64::from(m.transport_mfp());
    let mut out = String::new();
    let _ = writeln!(
        out,
        "E1 semi-infinite medium, pencil beam at normal incidence: sigma_s = {}, sigma_a = {}, g = {}, eta = {} (l' = {mfp:.6})",
        m.sigma_s(),
        m.sigma_a(),
        m.g(),
        m.eta()
    );
    let _ = writeln!(
        out,
        "{} photons per Monte Carlo method, seed {}, {} rings of width {}; R per unit area per incident photon",
        c.photons, c.seed, c.rings.bins, c.rings.dr
    );
    let w = 22;
    let _ = write!(out, "\n{:<16}", "");
    for r in results {
        let _ = write!(out, "{:>w$}", r.method.label());
    }
    out.push('\n');
    let row = |out: &mut String, name: &str, f: &dyn Fn(&SlabResult) -> String| {
        let _ = write!(out, "{name:<16}");
        for r in results {
            let _ = write!(out, "{:>w$}", f(r));
        }
        out.push('\n');
    };
    row(&mut out, "rd_total", &|r| {
        if r.rd_total_stderr > 0.0 {
            format!("{:.5} ± {:.5}", r.rd_total, r.rd_total_stderr)
        } else {
            format!("{:.5}", r.rd_total)
        }
    });
    row(&mut out, "specular", &|r| format!("{:.5}", r.specular));
    row(&mut out, "mean events", &|r| {
        format!("{:.2}", r.mean_events)
    });
    row(&mut out, "truncated", &|r| r.truncated.to_string());
    row(&mut out, "seconds", &|r| format!("{:.2}", r.seconds));

    let _ = write!(out, "\n{:<16}", "R(r) at r =");
    out.push('\n');
    let mut shown: Vec<usize> = Vec::new();
    for k in [0.0, 0.25, 0.5, 1.0, 2.0, 3.0, 5.0, 10.0, 15.0] {
        if let Some(i) = c.rings.index(k * mfp) {
            if !shown.contains(&i) {
                shown.push(i);
            }
        }
    }
    for i in shown {
        let _ = write!(out, "{:<16}", format!("{:.3}", c.rings.centre(i)));
        for r in results {
            let cell = if r.stderr[i] > 0.0 {
                format!("{:.4e} ± {:.1e}", r.values[i], r.stderr[i])
            } else {
                format!("{:.4e}", r.values[i])
            };
            let _ = write!(out, "{cell:>w$}");
        }
        out.push('\n');
    }

    if let Some(mc) = results.iter().find(|r| r.method == SlabMethod::MonteCarlo) {
        let others: Vec<&SlabResult> = results
            .iter()
            .filter(|r| r.method != SlabMethod::MonteCarlo)
            .collect();
        if !others.is_empty() {
            let _ = writeln!(out, "\nratio to mc, ring averages pooled in bands of l':");
            let _ = write!(out, "{:<16}", "band");
            for r in &others {
                let _ = write!(out, "{:>w$}", r.method.label());
            }
            out.push('\n');
            for (b, band) in mc.bands.iter().enumerate() {
                let _ = write!(
                    out,
                    "{:<16}",
                    format!("[{:.1}, {:.1})", band.from / mfp, band.to / mfp)
                );
                for r in &others {
                    let cell = match band_ratio(&r.bands[b], band) {
                        Some((ratio, se)) => format!("{ratio:.4} ± {se:.4}"),
                        None => "-".to_string(),
                    };
                    let _ = write!(out, "{cell:>w$}");
                }
                out.push('\n');
            }
            let _ = write!(out, "{:<16}", "rd_total");
            for r in &others {
                let cell = if mc.rd_total > 0.0 {
                    format!("{:.4}", r.rd_total / mc.rd_total)
                } else {
                    "-".to_string()
                };
                let _ = write!(out, "{cell:>w$}");
            }
            out.push('\n');
        }
    }
    out
}
