//! `sss bench`: the speed measurements of [`crate::experiment::bench`], printed as
//! markdown tables or JSON.

use clap::Args;

use super::{at_least_one, CliError};
use crate::experiment::bench::{self, BenchPlan, Budget, Group, QUICK_PHOTONS};
use crate::parallel::CHUNK_PHOTONS;

/// The most `--rounds` accepted.
pub const MAX_ROUNDS: u32 = 100;

/// The longest `--seconds` accepted.
pub const MAX_SECONDS: f64 = 3600.0;

/// The largest image side accepted by the render options.
pub const MAX_RESOLUTION: u32 = 4096;

/// Options of `sss bench`.
#[derive(Clone, Debug, Args)]
pub struct BenchArgs {
    /// CI-sized: a few seconds in all (fixed photon counts, tiny images).
    #[arg(long)]
    pub quick: bool,
    /// Run only these groups (comma-separated or repeated; default: all).
    #[arg(long, value_enum, value_delimiter = ',')]
    pub only: Vec<Group>,
    /// Seconds per walk row (whole chunks of 4096 photons until the time is up).
    #[arg(long, allow_negative_numbers = true, conflicts_with = "photons")]
    pub seconds: Option<f64>,
    /// Photons per walk row (instead of --seconds; --quick: 20000).
    #[arg(long, allow_negative_numbers = true)]
    pub photons: Option<u64>,
    /// Alternated rounds of the walk group (default 1): each medium's MC and hybrid rows
    /// run this many times in turn, and each row reports its fastest round (photons per
    /// CPU second where the OS gives it, else per second). A shared machine's noise only
    /// ever slows a run down, so the best round is the steadier figure.
    #[arg(long, allow_negative_numbers = true)]
    pub rounds: Option<i64>,
    /// Photons of the scaling group's slab run (default 2000000: a few seconds, long enough
    /// to see past a shared machine's noise; --quick 32768).
    #[arg(long, allow_negative_numbers = true)]
    pub scaling_photons: Option<u64>,
    /// Side in pixels of the scaling group's render (default 192, --quick 32).
    #[arg(long, allow_negative_numbers = true)]
    pub scaling_resolution: Option<u32>,
    /// Samples per pixel of the scaling group's render (default 32, --quick 2).
    #[arg(long, allow_negative_numbers = true)]
    pub scaling_spp: Option<u32>,
    /// Side in pixels of the E5 renders (default 64, --quick 16).
    #[arg(long, allow_negative_numbers = true)]
    pub e5_resolution: Option<u32>,
    /// Samples per pixel of the E5 renders (default 8, --quick 1).
    #[arg(long, allow_negative_numbers = true)]
    pub e5_spp: Option<u32>,
    /// Threads at the top of the scaling group (default: one per core, at least 2). The
    /// walk and E5 groups always run on one thread.
    #[arg(long, allow_negative_numbers = true)]
    pub threads: Option<usize>,
    /// Seed: photon i of a walk row draws from stream (seed, i).
    #[arg(long, default_value_t = 1, allow_negative_numbers = true)]
    pub seed: u64,
    /// Print JSON on stdout instead of markdown tables.
    #[arg(long)]
    pub json: bool,
    /// No progress lines on stderr.
    #[arg(long)]
    pub quiet: bool,
}

fn check_resolution(name: &str, value: u32) -> Result<u32, CliError> {
    if (1..=MAX_RESOLUTION).contains(&value) {
        Ok(value)
    } else {
        Err(CliError::Input(format!(
            "invalid {name} = {value}: expected an integer from 1 to {MAX_RESOLUTION}"
        )))
    }
}

impl BenchArgs {
    /// Validates every option.
    ///
    /// # Errors
    /// [`CliError::Input`] naming the first bad value.
    pub fn plan(&self) -> Result<BenchPlan, CliError> {
        let budget = match (self.photons, self.seconds) {
            (Some(n), _) => {
                at_least_one("photons", n)?;
                Budget::Photons(n)
            }
            (None, Some(s)) => {
                if !(s > 0.0 && s <= MAX_SECONDS) {
                    return Err(CliError::Input(format!(
                        "invalid seconds = {s}: expected a number above 0 and at most {MAX_SECONDS}"
                    )));
                }
                Budget::Seconds(s)
            }
            (None, None) if self.quick => Budget::Photons(QUICK_PHOTONS),
            (None, None) => Budget::Seconds(2.0),
        };
        let rounds = match self.rounds {
            None => 1,
            Some(n) if (1..=i64::from(MAX_ROUNDS)).contains(&n) => n as u32,
            Some(n) => {
                return Err(CliError::Input(format!(
                    "invalid rounds = {n}: expected an integer from 1 to {MAX_ROUNDS}"
                )))
            }
        };
        let quick = self.quick;
        let scaling_photons =
            self.scaling_photons
                .unwrap_or(if quick { 8 * CHUNK_PHOTONS } else { 2_000_000 });
        at_least_one("scaling-photons", scaling_photons)?;
        let scaling_render = (
            check_resolution(
                "scaling-resolution",
                self.scaling_resolution
                    .unwrap_or(if quick { 32 } else { 192 }),
            )?,
            self.scaling_spp.unwrap_or(if quick { 2 } else { 32 }),
        );
        at_least_one("scaling-spp", u64::from(scaling_render.1))?;
        let e5_render = (
            check_resolution(
                "e5-resolution",
                self.e5_resolution.unwrap_or(if quick { 16 } else { 64 }),
            )?,
            self.e5_spp.unwrap_or(if quick { 1 } else { 8 }),
        );
        at_least_one("e5-spp", u64::from(e5_render.1))?;
        let threads = match self.threads {
            Some(0) => {
                return Err(CliError::Input(
                    "invalid threads = 0: expected an integer >= 1".to_string(),
                ))
            }
            Some(n) => n,
            None => std::thread::available_parallelism()
                .map_or(2, std::num::NonZeroUsize::get)
                .max(2),
        };
        let mut groups = Vec::new();
        for g in [Group::Walk, Group::Scaling, Group::E5] {
            if self.only.is_empty() || self.only.contains(&g) {
                groups.push(g);
            }
        }
        Ok(BenchPlan {
            groups,
            budget,
            rounds,
            scaling_photons,
            scaling_render,
            e5_render,
            threads,
            seed: self.seed,
        })
    }
}

/// `sss bench`.
///
/// # Errors
/// [`CliError::Input`] for bad options (before any work), [`CliError::Failure`] if the
/// run cannot complete.
pub fn run(args: &BenchArgs) -> Result<(), CliError> {
    let plan = args.plan()?;
    let report = bench::run(&plan, args.quick, args.quiet)?;
    if args.json {
        let text = serde_json::to_string(&report)
            .map_err(|e| CliError::Failure(format!("cannot format the JSON: {e}")))?;
        println!("{text}");
    } else {
        print!("{}", bench::markdown(&report));
    }
    Ok(())
}
