//! `hyperbeam run`: a scenario in the time domain, recorded to MCAP and Rerun.

use super::output::{ensure_writable_dir, write_atomically};
use crate::exit::Exit;
use anyhow::{Context, Result, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use recorder::{McapRecorder, RerunRecorder};
use scenario::Scenario;
use serde::Serialize;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use structure::InjectedFault;
use structure::StructuralModel;
use structure::observer::{
    Fanout, FlightObserver, ObserverError, ResponseSample, RunContext, RunEvent,
};
use structure::simulation::{
    AnalysisConfig, FlightInstant, IntegratorKind, RunStatus, RunSummary, Simulation, Tracking,
};
use trajectory::Flight;

/// A progress bar on a terminal, advanced by response samples.
struct Progress {
    bar: ProgressBar,
}

impl FlightObserver for Progress {
    fn start(&mut self, context: &RunContext<'_>) -> Result<(), ObserverError> {
        self.bar
            .set_length((context.t_end_s * 1000.0).round() as u64);
        Ok(())
    }
    fn response(&mut self, sample: &ResponseSample<'_>) -> Result<(), ObserverError> {
        if sample.index.is_multiple_of(50) {
            self.bar.set_position((sample.t_s * 1000.0).round() as u64);
            self.bar.set_message(format!(
                "Ma {:.2}  g = {:.1}",
                sample.flight.mach, sample.log_growth
            ));
        }
        Ok(())
    }
    fn event(&mut self, event: &RunEvent) -> Result<(), ObserverError> {
        self.bar.println(format!(
            "  t = {:.4} s  Ma {:.3}: {}",
            event.t_s, event.mach, event.message
        ));
        Ok(())
    }
}

/// `hyperbeam run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// Scenario file.
    pub scenario: PathBuf,
    /// Output directory.
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Stop the flight at this time (s).
    #[arg(long, allow_hyphen_values = true)]
    pub until_s: Option<f64>,
    /// Integrator (overrides the scenario's).
    #[arg(long, value_enum)]
    pub integrator: Option<IntegratorArg>,
    /// Do not write DIR/flight.mcap.
    #[arg(long)]
    pub no_mcap: bool,
    /// Do not write DIR/flight.rrd.
    #[arg(long)]
    pub no_rrd: bool,
    /// Stream live to a running Rerun viewer (beside the .rrd file unless --no-rrd).
    #[arg(long, num_args = 0..=1, default_missing_value = "rerun+http://127.0.0.1:9876/proxy")]
    pub connect: Option<String>,
}

/// CLI names of the integrators.
#[derive(clap::ValueEnum, Clone, Copy, Debug)]
pub enum IntegratorArg {
    /// Interaction picture in the frozen eigenframe (Magnus where it is ill-conditioned).
    Fast,
    /// Fourth-order Magnus alone.
    Magnus,
    /// Dop853.
    Reference,
}

impl RunArgs {
    /// Run the scenario; exit 0 when complete, 130 when interrupted, 1 on a numerical failure,
    /// 74 when an output could not be written ([`Exit`]).
    pub fn run(&self) -> Result<ExitCode> {
        let args = self;
        let scenario = Scenario::load(&args.scenario)?;
        let fault = injected_fault()?;
        super::output::announce_output_fault()?;
        let mut config = scenario.file.analysis.time_loop.clone();
        if let Some(integrator) = args.integrator {
            config.integrator = match integrator {
                IntegratorArg::Fast => IntegratorKind::Fast,
                IntegratorArg::Magnus => IntegratorKind::Magnus,
                IntegratorArg::Reference => IntegratorKind::Reference,
            };
        }
        let mut flight = scenario.flight.clone();
        if let Some(t) = args.until_s {
            if !(t.is_finite() && t > 0.0) {
                bail!(
                    "--until-s {}: must be a number > 0",
                    super::state::compact(t)
                );
            }
            if t < flight.t_end_s() {
                flight = flight.with_end_s(t);
            }
        }
        // Before the model is built: an unwritable directory fails at once.
        ensure_writable_dir(&args.out)?;
        let model = scenario.model(Some(config.modes));
        let cancel = Arc::new(AtomicBool::new(false));
        {
            let cancel = cancel.clone();
            ctrlc::set_handler(move || cancel.store(true, Ordering::SeqCst))
                .context("cannot install the signal handler")?;
        }
        let request = RunRequest {
            out: &args.out,
            mcap: !args.no_mcap,
            rrd: !args.no_rrd,
            connect: args.connect.as_deref(),
            fault,
            progress: std::io::stdout().is_terminal(),
            tracking: Tracking::Thread,
        };
        let Executed {
            summary,
            summary_path,
            output_problems,
        } = execute(&scenario, &model, &flight, &config, &request, &cancel)?;
        print_summary(&summary, &scenario.name, &summary_path)?;
        let mut exit = match summary.status {
            RunStatus::Completed => Exit::Success,
            RunStatus::Interrupted => Exit::Interrupted,
            RunStatus::Failed => Exit::NumericalFailure,
        };
        for problem in &output_problems {
            eprintln!("error: {problem}");
            exit = Exit::OutputFailure;
        }
        Ok(exit.into())
    }
}

/// The testing hook's forced numerical failure (`HYPERBEAM_INJECT_FAULT`), announced; a
/// malformed value is bad input.
pub fn injected_fault() -> Result<Option<InjectedFault>> {
    match std::env::var(InjectedFault::VARIABLE) {
        Ok(text) => {
            let fault = text
                .parse::<InjectedFault>()
                .map_err(|e| anyhow::anyhow!("{}: {e}", InjectedFault::VARIABLE))?;
            eprintln!(
                "warning: {}={fault}: this run fails on purpose (testing hook)",
                InjectedFault::VARIABLE
            );
            Ok(Some(fault))
        }
        Err(_) => Ok(None),
    }
}

/// Where a run writes, what it records and what it shows.
pub struct RunRequest<'a> {
    /// Output directory.
    pub out: &'a Path,
    /// Write `flight.mcap`.
    pub mcap: bool,
    /// Write `flight.rrd`.
    pub rrd: bool,
    /// Stream to a viewer at this URL.
    pub connect: Option<&'a str>,
    /// The testing hook's forced failure.
    pub fault: Option<InjectedFault>,
    /// Show a progress bar.
    pub progress: bool,
    /// Where the frozen-time tracking runs (a thread of its own, or inline in a study that
    /// runs one case per core).
    pub tracking: Tracking,
}

/// A finished run: its summary (written to `summary_path`) and what went wrong with its
/// outputs (a recording not written completely, the viewer lost), one message each.
pub struct Executed {
    /// The run's summary.
    pub summary: RunSummary,
    /// Where `summary.json` went.
    pub summary_path: PathBuf,
    /// Output failures, each a message; empty when every output is complete.
    pub output_problems: Vec<String>,
}

/// Run `scenario` (its `model` along `flight`, with `config`), recording as `request` says,
/// and write `summary.json` into `request.out` (which the caller has checked with
/// `ensure_writable_dir`); `cancel` stops it at the next output sample.
pub fn execute(
    scenario: &Scenario,
    model: &StructuralModel,
    flight: &Flight,
    config: &AnalysisConfig,
    request: &RunRequest<'_>,
    cancel: &AtomicBool,
) -> Result<Executed> {
    let out = request.out;
    let options = &scenario.file.analysis.recording;

    // Recordings are written under `.partial` names and renamed when complete, so a run
    // that fails to write, or is killed hard, never leaves a complete-looking file, nor
    // replaces an earlier good one.
    let mcap_path = out.join("flight.mcap");
    let rrd_path = out.join("flight.rrd");
    let mut mcap = if request.mcap {
        Some(McapRecorder::create(&mcap_path, options.clone())?)
    } else {
        None
    };
    let mut rerun = match (request.rrd, request.connect) {
        (false, None) => None,
        (false, Some(url)) => Some(RerunRecorder::connect(url, options.clone())?),
        (true, None) => Some(RerunRecorder::save(&rrd_path, options.clone())?),
        (true, Some(url)) => Some(RerunRecorder::save_and_connect(
            &rrd_path,
            url,
            options.clone(),
        )?),
    };

    let mut progress = Progress {
        bar: if request.progress {
            let bar = ProgressBar::new(0);
            bar.set_style(
                ProgressStyle::with_template("{elapsed_precise} [{bar:40}] {pos}/{len} ms {msg}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            bar
        } else {
            ProgressBar::hidden()
        },
    };
    let mut fanout = Fanout::new();
    fanout.push(&mut progress);
    if let Some(m) = mcap.as_mut() {
        fanout.push(m);
    }
    if let Some(r) = rerun.as_mut() {
        fanout.push(r);
    }
    let summary = Simulation::new(model, flight, config)
        .scenario(&scenario.name, &scenario.text)
        .fault(request.fault)
        .tracking(request.tracking)
        .run(&mut fanout, cancel);
    drop(fanout);
    progress.bar.finish_and_clear();
    // (final name, committed?) of each recording asked for.
    let recordings = [
        mcap.as_ref().map(|m| (&mcap_path, m.committed().is_some())),
        rerun
            .as_ref()
            .filter(|_| request.rrd)
            .map(|r| (&rrd_path, r.committed().is_some())),
    ];
    let viewer_lost = rerun.as_ref().is_some_and(RerunRecorder::viewer_lost);
    drop(mcap);
    drop(rerun);
    let files = recordings
        .iter()
        .flatten()
        .filter(|(_, committed)| *committed)
        .map(|(path, _)| path.display().to_string())
        .collect();

    let summary_file = SummaryFile {
        run: &summary,
        scenario: scenario.path.display().to_string(),
        files,
        injected_fault: request.fault.map(|f| f.to_string()),
    };
    let summary_path = out.join("summary.json");
    // Through a JSON value: the keys in alphabetical order, as the recordings store them.
    let text = serde_json::to_string_pretty(&serde_json::to_value(&summary_file)?)?;
    write_atomically(&summary_path, text.as_bytes())?;
    let mut output_problems: Vec<String> = recordings
        .iter()
        .flatten()
        .filter(|(_, ok)| !ok)
        .map(|(path, _)| {
            format!(
                "{}: not written completely (see the summary's error); what was written is \
                 in {}",
                path.display(),
                recorder::partial_path(path).display()
            )
        })
        .collect();
    if viewer_lost {
        output_problems
            .push("the live stream to the viewer is incomplete (see the summary's error)".into());
    }
    Ok(Executed {
        summary,
        summary_path,
        output_problems,
    })
}

/// `summary.json`: the run's summary and where it came from and went.
#[derive(Serialize)]
struct SummaryFile<'a> {
    #[serde(flatten)]
    run: &'a RunSummary,
    /// The scenario file as given.
    scenario: String,
    /// The recordings written.
    files: Vec<String>,
    /// The forced failure of a testing run.
    #[serde(skip_serializing_if = "Option::is_none")]
    injected_fault: Option<String>,
}

/// The summary as text on stdout.
fn print_summary(s: &RunSummary, name: &str, path: &Path) -> std::io::Result<()> {
    let mut stdout = super::output::stdout();
    let show = |i: &Option<FlightInstant>| match i {
        Some(i) => format!(
            "t = {:.4} s, Mach {:.3}, v = {:.1} m/s",
            i.time_s, i.mach, i.speed_m_s
        ),
        None => "none".into(),
    };
    writeln!(
        stdout,
        "{name}: {:?} at t = {:.4} s (Mach {:.3}), {:?} integrator, {} modes",
        s.status, s.t_end_s, s.mach_end, s.integrator, s.modes
    )?;
    if let Some(e) = &s.error {
        writeln!(stdout, "  error: {e}")?;
    }
    writeln!(
        stdout,
        "  final log-growth g      {:.3} (amplitude × e^{:.1})",
        s.final_log_growth, s.final_log_growth
    )?;
    writeln!(
        stdout,
        "  onset (g ≥ {:.3})       {}",
        s.onset_log_threshold,
        show(&s.onset)
    )?;
    if let Some(w) = &s.worst_case {
        writeln!(
            stdout,
            "  worst case G            {:.3} (the most any unit z(0) grows)",
            w.final_log_growth
        )?;
        writeln!(stdout, "  worst-case onset        {}", show(&w.onset))?;
    }
    writeln!(
        stdout,
        "  frozen-time prediction  {}",
        show(&s.frozen_prediction)
    )?;
    writeln!(
        stdout,
        "  K(1,1) ≤ 0              {}",
        show(&s.stiffness_critical)
    )?;
    writeln!(stdout, "  divergence (M⁻¹K)       {}", show(&s.divergence))?;
    writeln!(
        stdout,
        "  steps {} (+{} redone), {} tracking instants, wall {:.3} s",
        s.steps, s.rejected_steps, s.tracking_instants, s.wall_s
    )?;
    writeln!(stdout, "  summary: {}", path.display())?;
    stdout.flush()
}
