//! `sss slab`: E1, the radially resolved diffuse reflectance R(r) of a semi-infinite
//! medium under a pencil beam at normal incidence (the paper's Fig. 5a), by pure Monte
//! Carlo, the hybrid method and the Jensen dipole. See [`crate::experiment::slab`] for the
//! estimators and their conventions.

use std::path::{Path, PathBuf};

use clap::builder::{PossibleValue, PossibleValuesParser, TypedValueParser};
use clap::Args;
use sss_kernel::Medium;

use super::{at_least_one, check_ratio, check_threads, medium, narrow, CliError};
use crate::experiment::events::ratio_medium;
use crate::experiment::slab::{self, Rings, SlabConfig, SlabPlan, SlabResult};
use crate::method::{parse_for_photons, placement_parser, Method, Placement, UnknownName};
use crate::output::{plot, write_atomic};
use crate::parallel::Pool;
use crate::shard::slab::write_partial;
use crate::shard::ShardSpec;

/// The most rings `--bins` accepts ([`Rings::MAX_BINS`]).
pub const MAX_BINS: usize = Rings::MAX_BINS;

/// The range `--dr` accepts, in the medium's length unit ([`Rings::DR_RANGE`]).
pub const DR_RANGE: (f64, f64) = Rings::DR_RANGE;

/// `--method`: the methods `sss slab` runs, in output order (`all`: mc, hybrid, dipole).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SlabMethods(pub Vec<Method>);

impl std::str::FromStr for SlabMethods {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s == "all" {
            return Ok(Self(vec![
                Method::MonteCarlo,
                Method::HYBRID_PAPER,
                Method::Dipole,
            ]));
        }
        let method = parse_for_photons(s).map_err(|e: UnknownName| e.to_string())?;
        if slab::accepts(method) {
            Ok(Self(vec![method]))
        } else {
            Err(format!(
                "invalid method = {method}: expected mc, hybrid, hybrid-paper, hybrid-nearest, dipole or all"
            ))
        }
    }
}

fn slab_methods() -> impl clap::builder::TypedValueParser<Value = SlabMethods> {
    PossibleValuesParser::new([
        PossibleValue::new("mc").help("Pure Monte Carlo"),
        PossibleValue::new("hybrid")
            .help("The paper's hybrid (placement from --placement; exitance has no exit model)"),
        PossibleValue::new("hybrid-paper").help("The hybrid, the paper's placement"),
        PossibleValue::new("hybrid-nearest").help("The hybrid, the nearest placement"),
        PossibleValue::new("dipole").help("The Jensen dipole (closed form)"),
        PossibleValue::new("all").help("All three, in the order mc, hybrid, dipole"),
    ])
    .try_map(|s| s.parse::<SlabMethods>())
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
    #[arg(long, value_parser = slab_methods(), default_value = "all")]
    pub method: SlabMethods,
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
    /// The hybrid's source placement (replaces a hybrid method's own; default paper).
    #[arg(long, value_parser = placement_parser())]
    pub placement: Option<Placement>,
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
        Rings {
            dr: self.dr,
            bins: self.bins,
        }
        .check()
        .map_err(CliError::Input)?;
        if let Some(path) = &self.plot {
            plot::format_of(path)?;
        }
        let methods = self
            .method
            .0
            .iter()
            .map(|m| self.placement.map_or(*m, |p| m.with_placement(p)))
            .collect();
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
        let pool = Pool::new(args.threads)?;
        let (header, trailer) =
            write_partial(&plan.config, &plan.methods, shard, &path, &pool, args.quiet)?;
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
    let pool = Pool::new(args.threads)?;
    let results = slab::run(&plan, &pool, args.quiet)?;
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
    if json {
        let text = slab::json(plan, results)
            .map_err(|e| CliError::Failure(format!("cannot format the JSON: {e}")))?;
        println!("{text}");
    } else {
        print!("{}", slab::table(plan, results));
    }
    if let Some(path) = csv {
        write_atomic(path, slab::csv(results).as_bytes())?;
    }
    if let Some(path) = plot {
        plot::save(path, &slab::figure(results))?;
    }
    Ok(())
}
