//! `sss wedge`: E4, transmission through a wedge ([`crate::experiment::wedge`]).

use clap::Args;

use super::shadow::{emit, ExperimentArgs};
use super::CliError;
use crate::experiment::profiles::write_images;
use crate::experiment::wedge::{self, wedge_scene, WedgePlan, WEDGE_DEFAULT, WEDGE_METHODS};
use crate::output::plot;
use crate::parallel::Pool;

/// Options of `sss wedge`.
#[derive(Clone, Debug, Args)]
pub struct WedgeArgs {
    /// The wedge's opening angle in degrees, in (0, 90).
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
    pub angle: f64,
    /// The thickness at the right edge of the field, in ℓ.
    #[arg(long, default_value_t = 6.0, allow_negative_numbers = true)]
    pub max_thickness: f64,
    /// The common options.
    #[command(flatten)]
    pub common: ExperimentArgs,
}

/// `sss wedge`.
///
/// # Errors
/// [`CliError::Input`] for bad options (before any work), [`CliError::Failure`] if an
/// output cannot be written.
pub fn run(args: &WedgeArgs) -> Result<(), CliError> {
    let c = &args.common;
    let plan = WedgePlan {
        common: c.plan(WEDGE_DEFAULT, &WEDGE_METHODS)?,
        angle_deg: args.angle,
        max_thickness: args.max_thickness,
    };
    // The scene's own checks (angle, thickness) before any work.
    wedge_scene(
        plan.common.medium,
        plan.common.resolution,
        plan.common.settings(),
        plan.angle_deg,
        plan.max_thickness,
    )
    .map_err(CliError::Input)?;
    let pool = Pool::new(c.threads)?;
    let done = wedge::run(&plan, &pool, c.quiet)?;
    let report = &done.report;
    emit(c, &report.methods, "thickness", report, || {
        report.table(&plan)
    })?;
    if let Some(path) = &c.plot {
        let (profiles, events) = report.figures(&plan);
        plot::save(path, &profiles)?;
        plot::save(&wedge::events_path(path), &events)?;
    }
    if let Some(dir) = &c.images {
        write_images(dir, "wedge", &done.scene, &done.runs)?;
    }
    Ok(())
}
