//! `sss shadow`: E3, the profile across a shadow edge ([`crate::experiment::shadow`]),
//! and [`ExperimentArgs`], the options it shares with `sss wedge`.

use std::path::PathBuf;

use clap::Args;
use serde::Serialize;

use super::{at_least_one, check_ratio, check_threads, narrow, CliError};
use crate::experiment::events::ratio_medium;
use crate::experiment::profiles::{profiles_csv, write_images, MethodReport, ProfilePlan};
use crate::experiment::shadow::{self, shadow_scene, ShadowPlan, SHADOW_DEFAULT, SHADOW_METHODS};
use crate::method::{self, Method};
use crate::output::{plot, write_atomic};
use crate::parallel::Pool;

/// The options `sss shadow` and `sss wedge` share.
#[derive(Clone, Debug, Args)]
pub struct ExperimentArgs {
    /// Image width in pixels (the profile's columns).
    #[arg(long, allow_negative_numbers = true)]
    pub width: Option<u32>,
    /// Image height in pixels (averaged along the edge).
    #[arg(long, allow_negative_numbers = true)]
    pub height: Option<u32>,
    /// Samples per pixel.
    #[arg(long, allow_negative_numbers = true)]
    pub spp: Option<u32>,
    /// The paper's size: 256 x 256 pixels at 100 samples per pixel (slow: minutes per
    /// method); --width, --height and --spp still override it.
    #[arg(long)]
    pub full: bool,
    /// Seed (sample k of pixel p draws from stream (seed, k * pixels + p)).
    #[arg(long, default_value_t = 1, allow_negative_numbers = true)]
    pub seed: u64,
    /// Worker threads (default: one per core). Results do not depend on it.
    #[arg(long, allow_negative_numbers = true)]
    pub threads: Option<usize>,
    /// σs/σa with σt = 1.
    #[arg(long, default_value_t = 100.0, allow_negative_numbers = true)]
    pub ratio: f64,
    /// Henyey-Greenstein g.
    #[arg(long = "g", default_value_t = 0.0, allow_negative_numbers = true)]
    pub g: f64,
    /// Relative index of refraction η.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub eta: f64,
    /// Methods, comma-separated (default: mc, hybrid-paper, hybrid-nearest, jensen, and
    /// for `sss shadow` also jensen-at-entry).
    #[arg(long, value_parser = method::parser(&Method::RENDERED), value_delimiter = ',')]
    pub methods: Option<Vec<Method>>,
    /// Profile bins (columns are pooled; at least the column count keeps every column).
    #[arg(long, default_value_t = 32, allow_negative_numbers = true)]
    pub bins: usize,
    /// Print JSON on stdout instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also write the profiles as CSV to this file.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Also plot the profiles to this .png or .svg file.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Also write each method's image (EXR and PNG) and diagnostics to this directory.
    #[arg(long, value_name = "DIR")]
    pub images: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Most scattering events per eye path.
    #[arg(long, default_value_t = 100_000, allow_negative_numbers = true)]
    pub max_events: u32,
    /// The hybrids' core depth in transport mean free paths ℓ' (default: each method's
    /// own, 5 for hybrid and hybrid-paper-diffusion, 1 for the paper's).
    #[arg(long, allow_negative_numbers = true)]
    pub core_depth: Option<f64>,
}

impl ExperimentArgs {
    /// Validates the common options with the experiment's default size.
    ///
    /// # Errors
    /// [`CliError::Input`] naming the first bad value.
    pub fn plan(
        &self,
        default: (u32, u32, u32),
        default_methods: &[Method],
    ) -> Result<ProfilePlan, CliError> {
        let (dw, dh, ds) = if self.full { (256, 256, 100) } else { default };
        let (w, h, spp) = (
            self.width.unwrap_or(dw),
            self.height.unwrap_or(dh),
            self.spp.unwrap_or(ds),
        );
        for (name, v) in [("width", w), ("height", h)] {
            if !(1..=16384).contains(&v) {
                return Err(CliError::Input(format!(
                    "invalid {name} = {v}: expected an integer from 1 to 16384"
                )));
            }
        }
        at_least_one("spp", u64::from(spp))?;
        at_least_one("max-events", u64::from(self.max_events))?;
        at_least_one("bins", self.bins as u64)?;
        check_threads(self.threads)?;
        check_ratio(self.ratio)?;
        let core_depth = self
            .core_depth
            .map(method::check_core_depth)
            .transpose()
            .map_err(|e| CliError::Input(format!("invalid {e}")))?;
        let names = self.methods.as_deref().unwrap_or(default_methods);
        if names.is_empty() {
            return Err(CliError::Input(format!(
                "invalid methods = (none): expected at least one of {}",
                method::names(&Method::RENDERED)
            )));
        }
        if let Some(path) = &self.plot {
            plot::format_of(path)?;
        }
        let medium = ratio_medium(self.ratio, narrow("g", self.g)?, narrow("eta", self.eta)?)?;
        let mut methods: Vec<Method> = Vec::new();
        for &m in names {
            m.accepted_in("methods", &Method::RENDERED)
                .map_err(CliError::Input)?;
            if !methods.contains(&m) {
                methods.push(m);
            }
        }
        Ok(ProfilePlan {
            ratio: self.ratio,
            g: self.g,
            eta: self.eta,
            medium,
            resolution: (w, h),
            spp,
            seed: self.seed,
            max_events: self.max_events,
            core_depth,
            methods,
            bins: self.bins,
        })
    }
}

/// Options of `sss shadow`.
#[derive(Clone, Debug, Args)]
pub struct ShadowArgs {
    /// The light's angle from the surface normal in degrees, toward the lit side (0: the
    /// light is straight above the edge).
    #[arg(long, default_value_t = 45.0, allow_negative_numbers = true)]
    pub light_angle: f64,
    /// The field of view across the edge in ℓ.
    #[arg(long, default_value_t = 5.0, allow_negative_numbers = true)]
    pub field: f64,
    /// The common options.
    #[command(flatten)]
    pub common: ExperimentArgs,
}

/// `sss shadow`.
///
/// # Errors
/// [`CliError::Input`] for bad options (before any work), [`CliError::Failure`] if an
/// output cannot be written.
pub fn run(args: &ShadowArgs) -> Result<(), CliError> {
    let c = &args.common;
    let plan = ShadowPlan {
        common: c.plan(SHADOW_DEFAULT, &SHADOW_METHODS)?,
        light_angle_deg: args.light_angle,
        field: args.field,
    };
    // The scene's own checks (angle, field) before any work.
    shadow_scene(
        plan.common.medium,
        plan.common.resolution,
        plan.common.settings(),
        plan.light_angle_deg,
        plan.field,
    )
    .map_err(CliError::Input)?;
    let pool = Pool::new(c.threads)?;
    let done = shadow::run(&plan, &pool, c.quiet)?;
    let report = &done.report;
    emit(c, &report.methods, "x", report, || report.table(&plan))?;
    if let Some(path) = &c.plot {
        plot::save(path, &report.figure(&plan))?;
    }
    if let Some(dir) = &c.images {
        write_images(dir, "shadow", &done.scene, &done.runs)?;
    }
    Ok(())
}

/// Prints the JSON or the table, and writes the CSV.
///
/// # Errors
/// [`CliError::Failure`] if the JSON cannot be formatted or the CSV written.
pub fn emit<T: Serialize>(
    c: &ExperimentArgs,
    reports: &[MethodReport],
    x_name: &str,
    report: &T,
    table: impl FnOnce() -> String,
) -> Result<(), CliError> {
    if c.json {
        let text = serde_json::to_string(report)
            .map_err(|e| CliError::Failure(format!("cannot format the JSON: {e}")))?;
        println!("{text}");
    } else {
        print!("{}", table());
    }
    if let Some(path) = &c.csv {
        write_atomic(path, profiles_csv(x_name, reports).as_bytes())?;
    }
    Ok(())
}
