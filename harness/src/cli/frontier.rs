//! `sss frontier`: the hybrid's accuracy/speed frontier (method §9.8) on its own
//! ([`crate::experiment::frontier`]); `sss figures` runs it too.

use std::path::PathBuf;

use clap::Args;

use super::{at_least_one, check_threads, CliError};
use crate::experiment::frontier::{self, FrontierPlan, SCENES};
use crate::method::check_core_depth;
use crate::output::{plot, write_atomic};
use crate::parallel::Pool;

/// `sss frontier` options.
#[derive(Clone, Debug, Args)]
pub struct FrontierArgs {
    /// The output folder (created): `frontier-SCENE.png` per scene and `frontier.json`.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// The larger sizes of `sss figures --full` (default: those of `--quick`).
    #[arg(long)]
    pub full: bool,
    /// Samples per pixel of each scored render (default: the size's).
    #[arg(long, allow_negative_numbers = true)]
    pub spp: Option<u32>,
    /// Samples per pixel of the MC reference (default: the size's).
    #[arg(long, allow_negative_numbers = true)]
    pub reference_spp: Option<u32>,
    /// The core depths swept, in ℓ', comma-separated (default: the size's).
    #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
    pub core_depths: Option<Vec<f64>>,
    /// Print JSON on stdout instead of the tables.
    #[arg(long)]
    pub json: bool,
    /// No progress lines on stderr.
    #[arg(long)]
    pub quiet: bool,
    /// Worker threads (default: all cores). Results do not depend on it.
    #[arg(long, allow_negative_numbers = true)]
    pub threads: Option<usize>,
}

/// Runs `sss frontier`.
///
/// # Errors
/// [`CliError::Input`] for bad options, [`CliError::Failure`] if an output cannot be
/// written.
pub fn run(args: &FrontierArgs) -> Result<(), CliError> {
    check_threads(args.threads)?;
    let mut plan = if args.full {
        FrontierPlan::full()
    } else {
        FrontierPlan::quick()
    };
    if let Some(spp) = args.spp {
        at_least_one("spp", u64::from(spp))?;
        plan.spp = spp;
    }
    if let Some(spp) = args.reference_spp {
        if spp < 2 {
            return Err(CliError::Input(format!(
                "invalid reference-spp = {spp}: expected an integer >= 2"
            )));
        }
        plan.reference_spp = spp;
    }
    if let Some(depths) = &args.core_depths {
        if depths.is_empty() {
            return Err(CliError::Input(
                "invalid core-depths = (none): expected at least one".into(),
            ));
        }
        plan.core_depths = depths
            .iter()
            .map(|&k| check_core_depth(k).map_err(|e| CliError::Input(format!("invalid {e}"))))
            .collect::<Result<_, _>>()?;
    }
    std::fs::create_dir_all(&args.out)
        .map_err(|e| CliError::Failure(format!("cannot create {}: {e}", args.out.display())))?;
    let pool = Pool::new(args.threads)?;
    let quiet = args.quiet;
    let points = frontier::run(&plan, &pool, &|what| {
        if !quiet {
            eprintln!("{what}");
        }
    })?;
    for scene in SCENES {
        plot::save(
            &args.out.join(format!("frontier-{scene}.png")),
            &frontier::figure(&points, scene),
        )?;
    }
    let json = serde_json::to_string_pretty(&points)
        .map_err(|e| CliError::Failure(format!("cannot encode JSON: {e}")))?;
    write_atomic(&args.out.join("frontier.json"), json.as_bytes())?;
    if args.json {
        println!("{json}");
    } else {
        print!("{}", frontier::markdown(&points));
    }
    Ok(())
}
