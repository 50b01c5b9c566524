//! `hyperbeam`: time-domain flight-structure simulator of an axially moving free-free beam.

use hyperbeam::commands;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Flight-structure simulator of axially moving free-free beams (supersonic/hypersonic vehicles).
#[derive(Parser)]
#[command(name = "hyperbeam", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Frozen-time modes at one flight state.
    Modes(commands::ModesArgs),
    /// Frozen-time modes over a Mach range, tracked.
    Sweep(commands::SweepArgs),
    /// Print a scenario's flight-state table (t, v, Mach, fuel, temperatures).
    Flight(commands::FlightArgs),
    /// Run a scenario in the time domain and write the summary (and recordings).
    Run(commands::RunArgs),
    /// Recompute the paper's figures (PNG, SVG) and the validation page.
    Figures(hyperbeam::figures::FiguresArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Modes(args) => args.run(),
        Command::Sweep(args) => args.run(),
        Command::Flight(args) => args.run(),
        Command::Run(args) => args.run(),
        Command::Figures(args) => hyperbeam::figures::figures_command(&args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
