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
    /// Merge the partial files of a sharded run (`sss slab|render … --shard I/N --partial
    /// FILE`) into the output of the unsharded run, bit for bit.
    Merge(cli::merge::MergeArgs),
    /// Render a TOML scene by pure MC, hybrid or Jensen to EXR or PNG.
    Render(cli::render::RenderArgs),
    /// E3: the profile across a shadow edge on a half-space (Fig. 5b).
    Shadow(cli::shadow::ShadowArgs),
    /// E4: transmission through a wedge, and events against thickness (Fig. 5c, 6b).
    Wedge(cli::wedge::WedgeArgs),
    /// Every experiment (E1–E5) with plots, images, JSON and a report.md.
    Figures(cli::figures::FiguresArgs),
    /// The hybrid's accuracy/speed frontier: every hand-off model at a range of core
    /// depths on E3, E4 and E5, its bias and time to 5 % and 1 % relative RMSE.
    Frontier(cli::frontier::FrontierArgs),
    /// Speed benchmarks: photons/s and events/s on E1 (one thread), hybrid/MC ratios,
    /// 1 -> N thread scaling, E5 samples/s; markdown tables or JSON.
    Bench(cli::bench::BenchArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result: Result<(), CliError> = match &cli.command {
        Command::Slab(args) => cli::slab::run(args),
        Command::Events(args) => cli::events::run(args),
        Command::Merge(args) => cli::merge::run(args),
        Command::Render(args) => cli::render::run(args),
        Command::Shadow(args) => cli::shadow::run(args),
        Command::Wedge(args) => cli::wedge::run(args),
        Command::Figures(args) => cli::figures::run(args),
        Command::Frontier(args) => cli::frontier::run(args),
        Command::Bench(args) => cli::bench::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
