//! `sss merge`: combines the partial files of a sharded run (`sss slab --shard I/N
//! --partial FILE`, `sss render SCENE --shard I/N --partial FILE`) into the output the
//! unsharded command gives, bit for bit (seconds apart: the merged `seconds` is the sum of
//! the shards'). The file format, the shard rule and the refusals are in
//! [`crate::shard`].

use std::path::PathBuf;

use clap::Args;

use super::render::{check_exposure, load_reference, out_format, RenderLabels, RenderOutputs};
use super::slab::write_outputs;
use super::CliError;
use crate::experiment::slab::SlabPlan;
use crate::output::plot;
use crate::render::Rendered;
use crate::shard::set::Coverage;
use crate::shard::{self, Kind, Partial};

/// Options of `sss merge`.
#[derive(Clone, Debug, Args)]
pub struct MergeArgs {
    /// The partial files, in any order (every shard of one run).
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// Print JSON on stdout (as the unsharded command's --json) instead of a table (of a
    /// render: its report).
    #[arg(long)]
    pub json: bool,
    /// Slab: also write R(r) as CSV to this file.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Slab: also plot R(r) to this .png or .svg file.
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Render (required): the image, .exr or .png, as `sss render --out`.
    #[arg(long, value_name = "IMAGE")]
    pub out: Option<PathBuf>,
    /// Render: a reference EXR, as `sss render --reference`.
    #[arg(long, value_name = "REF.exr")]
    pub reference: Option<PathBuf>,
    /// Render: also write the diagnostics images, as `sss render --diagnostics`.
    #[arg(long)]
    pub diagnostics: bool,
    /// Render: the PNG exposure, as `sss render --exposure`.
    #[arg(long, allow_negative_numbers = true)]
    pub exposure: Option<f32>,
    /// Merge an incomplete set: the result is over the photons (samples per pixel)
    /// present, and says so on stderr, instead of refusing.
    #[arg(long)]
    pub allow_partial: bool,
    /// Accepted for symmetry with the other subcommands (a merge shows no progress bar).
    #[arg(long)]
    pub quiet: bool,
}

/// `sss merge`.
///
/// # Errors
/// [`CliError::Input`] (exit 2) for a refused set of partials, one line saying why;
/// [`CliError::Failure`] (exit 1) if a file cannot be read or an output written.
pub fn run(args: &MergeArgs) -> Result<(), CliError> {
    if let Some(path) = &args.plot {
        plot::format_of(path)?;
    }
    if let Some(path) = &args.out {
        out_format(path)?;
    }
    check_exposure(args.exposure)?;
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
    // The kinds this sss merges, each with its own options.
    let render = match &first.kind {
        Kind::Slab => false,
        Kind::Render => true,
        Kind::Other(other) => {
            return Err(CliError::Input(format!(
            "{}: cannot merge partials of kind {other:?}: this sss merges slab and render partials",
            partials[0].path.display()
        )))
        }
    };
    let (kind, theirs, foreign) = if render {
        (
            "render",
            "--out IMAGE, --json, --reference, --diagnostics or --exposure",
            vec![
                (args.csv.is_some(), "--csv"),
                (args.plot.is_some(), "--plot"),
            ],
        )
    } else {
        (
            "slab",
            "--json, --csv or --plot",
            vec![
                (args.out.is_some(), "--out"),
                (args.reference.is_some(), "--reference"),
                (args.diagnostics, "--diagnostics"),
                (args.exposure.is_some(), "--exposure"),
            ],
        )
    };
    if let Some((_, option)) = foreign.iter().find(|(given, _)| *given) {
        return Err(CliError::Input(format!(
            "invalid {option} for {kind} partials: expected {theirs}"
        )));
    }
    if render && args.out.is_none() {
        return Err(CliError::Input(
            "invalid merge of render partials without --out: expected --out IMAGE (.exr or .png)"
                .to_string(),
        ));
    }
    check_coverage(&coverage, first, args.allow_partial)?;
    if render {
        return merge_render(args, &partials, &coverage);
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

/// Refuses an incomplete set, naming what is missing, unless `allow_partial`: then one
/// warning line saying which fraction of the run the merge has.
fn check_coverage(
    coverage: &Coverage,
    first: &shard::Header,
    allow_partial: bool,
) -> Result<(), CliError> {
    if !coverage.is_complete() {
        let missing = coverage.describe_missing(first.chunks.total);
        if !allow_partial {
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
    Ok(())
}

/// The render branch: adds the partials' films and writes what `sss render` writes (an
/// incomplete set, with `--allow-partial`, as a render stopped early: its EXR header and
/// report give the samples per pixel it holds).
fn merge_render(
    args: &MergeArgs,
    partials: &[Partial],
    coverage: &Coverage,
) -> Result<(), CliError> {
    let merged = shard::render::merge(partials, &coverage.order)?;
    let film = merged.film;
    let reference = match &args.reference {
        Some(path) => Some(load_reference(path, film.width, film.height)?),
        None => None,
    };
    let labels = RenderLabels {
        scene: merged.run.scene.clone(),
        method: merged.run.method.name().to_string(),
        seed: merged.run.seed,
        spp_requested: merged.run.spp,
        core_depth: merged.run.core_depth,
    };
    let rendered = Rendered {
        stopped: !film.is_complete(),
        film,
        seconds: merged.seconds,
    };
    let out = args.out.as_deref().ok_or_else(|| {
        CliError::Input("invalid merge of render partials: expected --out IMAGE".to_string())
    })?;
    let outputs = RenderOutputs {
        out,
        reference: reference.as_ref(),
        diagnostics: args.diagnostics,
        exposure: args.exposure,
        json: args.json,
    };
    super::render::write_outputs(&labels, &rendered, &outputs)
}
