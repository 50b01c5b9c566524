//! `hyperbeam`: time-domain flight-structure simulator of an axially moving free-free beam.

use hyperbeam::commands;

use clap::{CommandFactory, Parser, Subcommand};
use hyperbeam::exit::Exit;
use std::process::ExitCode;

/// Flight-structure simulator of axially moving free-free beams (supersonic/hypersonic vehicles).
#[derive(Parser)]
#[command(name = "hyperbeam", version, about, after_help = hyperbeam::exit::TABLE)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Frozen-time modes at one flight state.
    Modes(commands::ModesArgs),
    /// Frozen-time modes over a range of one load (Mach, v̇ or fuel), tracked.
    Sweep(commands::SweepArgs),
    /// Print a scenario's flight-state table (t, v, Mach, fuel, temperatures).
    Flight(commands::FlightArgs),
    /// The aerothermal model alone: one surface point's wall temperature along a trajectory.
    Heating(commands::HeatingArgs),
    /// Run a scenario in the time domain and write the summary (and recordings).
    Run(commands::RunArgs),
    /// Run many scenarios: a grid or a sample of a base scenario's keys, into one table.
    Study(hyperbeam::study::StudyArgs),
    /// Recompute the paper's figures (PNG, SVG) and the validation page.
    Figures(hyperbeam::figures::FiguresArgs),
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell).
    Completions {
        /// The shell.
        shell: clap_complete::Shell,
    },
    /// Print the manual page (roff; `hyperbeam man | man -l -`), or write every page.
    Man {
        /// Write hyperbeam.1 and one page per subcommand into this directory instead.
        #[arg(long)]
        out: Option<std::path::PathBuf>,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = inject_frozen_fault(&cli.command).and_then(|()| match cli.command {
        Command::Modes(args) => args.run(),
        Command::Sweep(args) => args.run(),
        Command::Flight(args) => args.run(),
        Command::Heating(args) => args.run(),
        Command::Run(args) => args.run(),
        Command::Study(args) => args.run(),
        Command::Figures(args) => hyperbeam::figures::figures_command(&args),
        Command::Completions { shell } => completions(shell),
        Command::Man { out } => man_pages(out.as_deref()),
    });
    match result {
        Ok(code) => code,
        // A reader that closed our stdout (`| head`) ends the program quietly and successfully,
        // as ripgrep does: what it wanted, it has.
        Err(e) if is_broken_pipe(&e) => Exit::Success.into(),
        Err(e) => {
            eprintln!("error: {}", message(&e));
            if is_output_failure(&e) {
                Exit::OutputFailure.into()
            } else if is_numerical_failure(&e) {
                Exit::NumericalFailure.into()
            } else {
                Exit::BadInput.into()
            }
        }
    }
}

/// The error and its causes, each cause added unless the text before holds it already.
fn message(e: &anyhow::Error) -> String {
    let mut text = e.to_string();
    for cause in e.chain().skip(1) {
        let cause = cause.to_string();
        if !text.contains(&cause) {
            text.push_str(": ");
            text.push_str(&cause);
        }
    }
    text
}

/// The error, or one of its causes, is a failure to write an output file.
fn is_output_failure(e: &anyhow::Error) -> bool {
    e.chain().any(|cause| {
        cause.is::<recorder::OutputError>()
            || cause
                .downcast_ref::<recorder::RecorderError>()
                .is_some_and(recorder::RecorderError::is_output_failure)
    })
}

/// The error, or one of its causes, is a numerical failure (an eigen-solve, a non-finite
/// matrix, …): exit 1, as a failed run's.
fn is_numerical_failure(e: &anyhow::Error) -> bool {
    e.chain().any(|cause| {
        matches!(
            cause.downcast_ref::<structure::StructureError>(),
            Some(structure::StructureError::Numerical { .. })
        )
    })
}

/// The testing hook (`HYPERBEAM_INJECT_FAULT`) for the commands whose frozen-time analyses
/// run outside a flight loop; `run` and `study` hand it to their loops themselves.
fn inject_frozen_fault(command: &Command) -> anyhow::Result<()> {
    if matches!(
        command,
        Command::Modes(_) | Command::Sweep(_) | Command::Figures(_)
    ) && let Some(fault) = hyperbeam::commands::run::injected_fault()?
    {
        structure::inject_into_frozen_analyses(fault);
    }
    Ok(())
}

/// The error, or one of its causes, is a write to a closed pipe.
fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|cause| {
        cause
            .downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// `hyperbeam completions SHELL`: the completion script from the same clap definitions.
fn completions(shell: clap_complete::Shell) -> anyhow::Result<ExitCode> {
    let mut stdout = hyperbeam::commands::output::stdout();
    clap_complete::generate(shell, &mut Cli::command(), "hyperbeam", &mut stdout);
    std::io::Write::flush(&mut stdout)?;
    Ok(ExitCode::SUCCESS)
}

/// `hyperbeam man`: the manual page from the same clap definitions; with `--out DIR`, it and
/// the page of every subcommand (`hyperbeam-sweep.1`, …) as files.
fn man_pages(out: Option<&std::path::Path>) -> anyhow::Result<ExitCode> {
    use anyhow::Context as _;
    match out {
        Some(dir) => {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("--out {}: cannot create directory", dir.display()))?;
            clap_mangen::generate_to(Cli::command(), dir)
                .with_context(|| format!("--out {}: cannot write the pages", dir.display()))?;
        }
        None => {
            let mut stdout = hyperbeam::commands::output::stdout();
            clap_mangen::Man::new(Cli::command()).render(&mut stdout)?;
            std::io::Write::flush(&mut stdout)?;
        }
    }
    Ok(ExitCode::SUCCESS)
}
