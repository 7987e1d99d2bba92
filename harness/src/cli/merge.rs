//! `sss merge`: combines the partial files of a sharded run (`sss slab --shard I/N
//! --partial FILE`) into the output the unsharded command gives, bit for bit (seconds
//! apart: the merged `seconds` is the sum of the shards'). The file format, the shard
//! rule and the refusals are in [`crate::shard`].

use std::path::PathBuf;

use clap::Args;

use super::slab::{write_outputs, SlabPlan};
use super::CliError;
use crate::output::plot;
use crate::shard::{self, Partial, ShardError};

/// Options of `sss merge`.
#[derive(Clone, Debug, Args)]
pub struct MergeArgs {
    /// The partial files, in any order (every shard of one run).
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// Print JSON on stdout (as the unsharded command's --json) instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Also write R(r) as CSV to this file.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Also plot R(r) to this .png or .svg file.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Merge an incomplete set: the result is over the photons present (and says so on
    /// stderr) instead of refusing.
    #[arg(long)]
    pub allow_partial: bool,
    /// Accepted for symmetry with the other subcommands (a merge shows no progress bar).
    #[arg(long)]
    pub quiet: bool,
}

impl From<ShardError> for CliError {
    fn from(e: ShardError) -> Self {
        match e {
            ShardError::Refused(m) => Self::Input(m),
            ShardError::Io(m) => Self::Failure(m),
        }
    }
}

/// `sss merge`.
///
/// # Errors
/// [`CliError::Input`] (exit 2) for a refused set of partials, one line saying why;
/// [`CliError::Failure`] (exit 1) if a file cannot be read or an output written.
pub fn run(args: &MergeArgs) -> Result<(), CliError> {
    if let Some(path) = &args.plot {
        plot::format_of(path).map_err(CliError::Input)?;
    }
    // Pass 1: check every file and the set; keep headers only. Pass 2 (the kind's merge)
    // reads the files again one at a time, so memory is one partial's payload.
    let mut partials = Vec::with_capacity(args.files.len());
    for path in &args.files {
        let mut p = Partial::read(path)?;
        p.drop_payload();
        partials.push(p);
    }
    let coverage = shard::set::check(&partials)?;
    let first = &partials[0].header;
    // The kinds this sss merges: slab (a render kind adds its merge beside it).
    if first.kind != shard::slab::KIND {
        return Err(CliError::Input(format!(
            "{}: cannot merge partials of kind {:?}: this sss merges slab partials",
            partials[0].path.display(),
            first.kind
        )));
    }
    if !coverage.is_complete() {
        let missing = coverage.describe_missing(first.chunks.total);
        if !args.allow_partial {
            return Err(CliError::Input(format!(
                "cannot merge an incomplete set: {missing} of run {} (run the missing shards, or pass --allow-partial to merge the rest)",
                first.run_hash
            )));
        }
        eprintln!(
            "warning: merging an incomplete set ({missing}): {} of {} {} ({:.2} %); the result is normalised by the {} present",
            coverage.units,
            coverage.total_units,
            coverage.unit_name,
            100.0 * coverage.fraction(),
            coverage.unit_name
        );
    }
    let (config, methods, results) = shard::slab::merge(&partials, &coverage.order)?;
    let mut plan = SlabPlan { config, methods };
    // The table's header names the photons merged (the JSON's come from the tallies).
    plan.config.photons = coverage.units;
    write_outputs(
        &plan,
        &results,
        args.json,
        args.csv.as_deref(),
        args.plot.as_deref(),
    )
}
