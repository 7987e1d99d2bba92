//! The `sss` command line: clap dispatch only (the subcommands live in
//! `sss_harness::cli`).

use std::process::ExitCode;

use clap::{Parser, Subcommand};
use sss_harness::cli::{self, CliError};

/// Hybrid Monte Carlo subsurface scattering (Li, Pellacini & Torrance 2005): the paper's
/// experiments.
#[derive(Debug, Parser)]
#[command(name = "sss", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// E1: radially resolved diffuse reflectance R(r) of a semi-infinite medium under a
    /// pencil beam (Fig. 5a), by Monte Carlo, hybrid and dipole.
    Slab(cli::slab::SlabArgs),
    /// E2: mean scattering events per photon against sigma_s/sigma_a and g (Fig. 6a).
    Events(cli::events::EventsArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result: Result<(), CliError> = match &cli.command {
        Command::Slab(args) => cli::slab::run(args),
        Command::Events(args) => cli::events::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
