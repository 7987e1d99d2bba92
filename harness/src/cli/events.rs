//! `sss events`: E2, the mean number of scattering events per photon against σs/σa and
//! g for pure Monte Carlo (analog absorption) and the hybrid method, with the time per
//! photon (the paper's Fig. 6a). See [`crate::experiment::events`].

use std::path::PathBuf;

use clap::Args;

use super::{at_least_one, check_ratio, check_threads, narrow, CliError};
use crate::experiment::events::{self, EventsConfig, PAPER_GS, PAPER_RATIOS};
use crate::output::plot;
use crate::parallel::Pool;

/// Options of `sss events`.
#[derive(Clone, Debug, Args)]
pub struct EventsArgs {
    /// Photons per (σs/σa, g, method) point.
    #[arg(long, default_value_t = 100_000, allow_negative_numbers = true)]
    pub photons: u64,
    /// Seed (every point uses it: photon i draws from stream (seed, i)).
    #[arg(long, default_value_t = 1, allow_negative_numbers = true)]
    pub seed: u64,
    /// σs/σa values, comma-separated (σt = 1). Default: the paper's 1, 3, …, 10000.
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub ratios: Option<Vec<f64>>,
    /// g values, comma-separated. Default: 0, 0.5, 0.9.
    #[arg(long = "g", value_delimiter = ',', allow_negative_numbers = true)]
    pub g: Option<Vec<f64>>,
    /// Relative index of refraction η.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub eta: f64,
    /// Worker threads (default: one per core). The counts do not depend on it.
    #[arg(long, allow_negative_numbers = true)]
    pub threads: Option<usize>,
    /// Print a JSON array of rows on stdout instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also plot events against σs/σa (Fig. 6a) to this .png or .svg file.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Most scattering events per path; longer paths end truncated (and are counted).
    #[arg(long, default_value_t = 100_000, allow_negative_numbers = true)]
    pub max_events: u32,
}

impl EventsArgs {
    /// Validates every option.
    ///
    /// # Errors
    /// [`CliError::Input`] naming the first bad value.
    pub fn config(&self) -> Result<EventsConfig, CliError> {
        at_least_one("photons", self.photons)?;
        at_least_one("max-events", u64::from(self.max_events))?;
        check_threads(self.threads)?;
        if let Some(path) = &self.plot {
            plot::format_of(path)?;
        }
        let ratios = self.ratios.clone().unwrap_or_else(|| PAPER_RATIOS.to_vec());
        for &ratio in &ratios {
            check_ratio(ratio)?;
        }
        let eta = narrow("eta", self.eta)?;
        let gs: Vec<f32> = self
            .g
            .clone()
            .unwrap_or_else(|| PAPER_GS.to_vec())
            .into_iter()
            .map(|g| narrow("g", g))
            .collect::<Result<_, _>>()?;
        let config = EventsConfig {
            photons: self.photons,
            seed: self.seed,
            ratios,
            gs,
            eta,
            max_events: self.max_events,
        };
        config.points()?;
        Ok(config)
    }
}

/// `sss events`.
///
/// # Errors
/// [`CliError::Input`] for bad options (before any work), [`CliError::Failure`] if the
/// threads cannot start or the plot cannot be written.
pub fn run(args: &EventsArgs) -> Result<(), CliError> {
    let config = args.config()?;
    let pool = Pool::new(args.threads)?;
    let rows = events::run(&config, &pool, args.quiet)?;
    if args.json {
        let text = serde_json::to_string(&rows)
            .map_err(|e| CliError::Failure(format!("cannot format the JSON: {e}")))?;
        println!("{text}");
    } else {
        print!("{}", events::table(&rows));
    }
    if let Some(path) = &args.plot {
        plot::save(path, &events::figure(&rows))?;
    }
    Ok(())
}
