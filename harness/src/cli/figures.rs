//! `sss figures`: every experiment (E1–E5) with plots, images, JSON and a report.md
//! ([`crate::experiment::report`]).

use std::path::PathBuf;

use clap::Args;

use super::{check_threads, CliError};
use crate::experiment::report::{self, Size};
use crate::parallel::Pool;

/// `sss figures` options.
#[derive(Clone, Debug, Args)]
pub struct FiguresArgs {
    /// The output folder (created).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Small settings: the whole command finishes in a few minutes on 2 cores (default).
    #[arg(long, conflicts_with = "full")]
    pub quick: bool,
    /// The paper-sized settings (long).
    #[arg(long)]
    pub full: bool,
    /// Extra-small settings for tests.
    #[arg(long, hide = true, conflicts_with = "full")]
    pub tiny: bool,
    /// No progress output (the experiments always run quietly).
    #[arg(long)]
    pub quiet: bool,
    /// Worker threads (default: all cores).
    #[arg(long, allow_negative_numbers = true)]
    pub threads: Option<usize>,
}

/// Runs `sss figures`: prints each experiment's table, then where the report is.
///
/// # Errors
/// [`CliError::Input`] for bad options, [`CliError::Failure`] if an output cannot be
/// written.
pub fn run(args: &FiguresArgs) -> Result<(), CliError> {
    check_threads(args.threads)?;
    let size = if args.tiny {
        Size::Tiny
    } else if args.full {
        Size::Full
    } else {
        Size::Quick
    };
    let pool = Pool::new(args.threads)?;
    let done = report::run(&args.out, size, &pool)?;
    for table in &done.tables {
        print!("{table}");
    }
    println!("figures ({}) -> {}", done.mode, done.report.display());
    Ok(())
}
