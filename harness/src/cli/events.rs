//! `sss events`: E2, the mean number of scattering events per photon against σs/σa and
//! g for pure Monte Carlo (analog absorption) and the hybrid method, with the time per
//! photon (the paper's Fig. 6a). See [`crate::experiment::events`].

use std::fmt::Write as _;
use std::path::PathBuf;

use clap::Args;

use super::{at_least_one, check_ratio, check_threads, narrow, CliError};
use crate::experiment::events::{
    ratio_medium, run_point, CostMethod, EventsPoint, EventsRow, PAPER_GS, PAPER_RATIOS,
};
use crate::output::json::EventsJson;
use crate::output::plot;
use crate::parallel::{progress_bar, Runner};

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
    /// Validates every option and lists the points, ordered by method, then g, then ratio.
    ///
    /// # Errors
    /// [`CliError::Input`] naming the first bad value.
    pub fn points(&self) -> Result<Vec<EventsPoint>, CliError> {
        at_least_one("photons", self.photons)?;
        at_least_one("max-events", u64::from(self.max_events))?;
        check_threads(self.threads)?;
        if let Some(path) = &self.plot {
            plot::format_of(path).map_err(CliError::Input)?;
        }
        let ratios = self.ratios.clone().unwrap_or_else(|| PAPER_RATIOS.to_vec());
        let eta = narrow("eta", self.eta)?;
        let gs: Vec<f32> = self
            .g
            .clone()
            .unwrap_or_else(|| PAPER_GS.to_vec())
            .into_iter()
            .map(|g| narrow("g", g))
            .collect::<Result<_, _>>()?;
        let mut points = Vec::new();
        for method in [CostMethod::MonteCarlo, CostMethod::Hybrid] {
            for &g in &gs {
                for &ratio in &ratios {
                    check_ratio(ratio)?;
                    points.push(EventsPoint {
                        medium: ratio_medium(ratio, g, eta)?,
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

/// `sss events`.
///
/// # Errors
/// [`CliError::Input`] for bad options (before any work), [`CliError::Failure`] if the
/// threads cannot start or the plot cannot be written.
pub fn run(args: &EventsArgs) -> Result<(), CliError> {
    let points = args.points()?;
    let runner = Runner::new(args.threads).map_err(|e| CliError::Failure(e.to_string()))?;
    let bar = progress_bar(args.photons * points.len() as u64, "events", args.quiet);
    let rows: Vec<EventsRow> = points
        .iter()
        .map(|point| {
            bar.set_message(format!(
                "{} g={} R={}",
                point.method.name(),
                point.medium.g(),
                point.ratio
            ));
            run_point(point, &runner, &bar)
        })
        .collect();
    bar.finish_and_clear();
    if args.json {
        let views: Vec<EventsJson> = rows.iter().map(EventsJson::from).collect();
        let text = serde_json::to_string(&views)
            .map_err(|e| CliError::Failure(format!("cannot format the JSON: {e}")))?;
        println!("{text}");
    } else {
        print!("{}", table(&rows));
    }
    if let Some(path) = &args.plot {
        plot::save(path, &plot::events_figure(&rows)).map_err(CliError::Failure)?;
    }
    Ok(())
}

/// The readable report: one line per σs/σa, a column pair (events, µs per photon) per
/// (method, g).
#[must_use]
pub fn table(rows: &[EventsRow]) -> String {
    let mut columns: Vec<(CostMethod, f32)> = Vec::new();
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
        let _ = write!(out, "{:>22}", format!("{} g={g}", method.name()));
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
