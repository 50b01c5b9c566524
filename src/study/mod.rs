//! `hyperbeam study`: many scenarios in one command — a grid or a sample of a base scenario's
//! keys, run in parallel here or sharded over a Slurm job array, into one Parquet table.
//!
//! [`spec`] reads the study file, [`sampling`] expands its cases, [`keys`] writes a case's
//! values into the scenario, [`plan`] checks everything before a case runs, [`runner`] runs
//! and logs them, [`table`] is the table's format, [`merge`] joins the shards, [`plot`] draws
//! a column.

pub mod merge;
pub mod plan;
pub mod plot;
pub mod runner;
pub mod sampling;
pub mod spec;
pub mod table;

use crate::exit::Exit;
use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use plan::{Plan, Shard};
use runner::{Layout, Stop};
use std::io::{IsTerminal, Write};
use std::path::PathBuf;
use std::process::ExitCode;

/// `hyperbeam study`.
#[derive(Args, Debug)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct StudyArgs {
    /// merge or plot (without one: run the study).
    #[command(subcommand)]
    pub action: Option<StudyAction>,
    /// Run the study.
    #[command(flatten)]
    pub run: StudyRunArgs,
}

/// The study's subcommands besides running it.
#[derive(Subcommand, Debug)]
pub enum StudyAction {
    /// Join the shards of a study directory into one table, checking every case is there once.
    Merge {
        /// The study directory (every shard's `--out`).
        dir: PathBuf,
    },
    /// Draw a column of a study's table over one parameter (a line) or two (a heat map).
    Plot(plot::PlotArgs),
}

/// `hyperbeam study STUDY.toml …`.
#[derive(Args, Debug)]
pub struct StudyRunArgs {
    /// The study file.
    #[arg(required = true)]
    pub study: Option<PathBuf>,
    /// Output directory.
    #[arg(long, default_value = "study-out")]
    pub out: PathBuf,
    /// Cases run at once (default: every core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Run the slice K of N (0 <= K < N): the cases with index ≡ K (mod N).
    #[arg(long, value_parser = Shard::parse)]
    pub shard: Option<Shard>,
    /// Keep the rows already in --out and run only the missing (or interrupted) cases.
    #[arg(long)]
    pub resume: bool,
    /// Longest a finished row waits before it is written to a part file (s); 0 writes every
    /// row as soon as it arrives.
    #[arg(long, default_value_t = 1.0, value_parser = part_interval_s)]
    pub part_interval_s: f64,
}

/// A part interval: a finite number of seconds ≥ 0.
fn part_interval_s(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if s.is_finite() && s >= 0.0 => Ok(s),
        _ => Err(format!("`{text}`: expected a number of seconds >= 0")),
    }
}

impl StudyArgs {
    /// Dispatch.
    pub fn run(&self) -> Result<ExitCode> {
        match &self.action {
            Some(StudyAction::Merge { dir }) => merge::merge(dir),
            Some(StudyAction::Plot(args)) => plot::plot(args),
            None => self.run.run(),
        }
    }
}

impl StudyRunArgs {
    fn run(&self) -> Result<ExitCode> {
        let path = self.study.as_ref().context("the study file is required")?;
        let jobs = match self.jobs {
            Some(0) => anyhow::bail!("--jobs 0: must be an integer >= 1"),
            Some(n) => n,
            None => std::thread::available_parallelism().map_or(1, usize::from),
        };
        let shard = self.shard.unwrap_or(Shard::ALL);
        let plan = Plan::new(path, shard)?;
        let fault = crate::commands::run::injected_fault()?;
        crate::commands::output::announce_output_fault()?;
        static STOP: Stop = Stop::new();
        ctrlc::set_handler(|| {
            if STOP.signal() == 1 {
                eprintln!(
                    "interrupted: no new case starts; the cases in flight finish (a second \
                     Ctrl-C stops them)"
                );
            }
        })
        .context("cannot install the signal handler")?;
        let layout = Layout::new(&self.out, &plan);
        let options = runner::RunOptions {
            jobs,
            resume: self.resume,
            progress: std::io::stdout().is_terminal(),
            fault,
            part_interval: std::time::Duration::from_secs_f64(self.part_interval_s),
        };
        let outcome = runner::run(&plan, &layout, &options, &STOP)?;
        let expected = shard.cases(plan.manifest.case_count).count();
        let mut stdout = crate::commands::output::stdout();
        writeln!(
            stdout,
            "{}: {} of {expected} cases{} in {:.1} s ({} completed, {} failed{}{}), {} jobs",
            path.display(),
            outcome.rows,
            if shard.is_partial() {
                format!(" of shard {}/{}", shard.index, shard.count)
            } else {
                String::new()
            },
            outcome.wall_s,
            outcome.completed,
            outcome.failed,
            if outcome.interrupted_rows > 0 {
                format!(", {} interrupted", outcome.interrupted_rows)
            } else {
                String::new()
            },
            if outcome.resumed > 0 {
                format!(", {} from earlier runs", outcome.resumed)
            } else {
                String::new()
            },
            jobs,
        )?;
        writeln!(stdout, "  table: {}", outcome.table.display())?;
        for row in &outcome.failures {
            writeln!(
                stdout,
                "  case {} failed ({}): {}",
                row.case,
                plan.describe(&row.values),
                row.error.as_ref().map_or("", |e| e.message.as_str())
            )?;
        }
        stdout.flush()?;
        Ok(if outcome.interrupted {
            Exit::Interrupted
        } else {
            Exit::Success
        }
        .into())
    }
}
