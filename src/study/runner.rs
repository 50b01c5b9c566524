//! Running a study's cases: in parallel on this machine, rows appended as they finish (atomic
//! part files under `DIR/parts/`), a resumable log, Ctrl-C / SIGTERM handled in two stages.
//!
//! The directory of a study (`--out DIR`):
//! - `study.json` and `cases.parquet` + `cases.csv` for the whole study, or
//!   `shard-K-of-N.json` and `shard-K-of-N.parquet` for one slice (`--shard K/N`);
//! - `parts/TAG-NNNNNN.parquet` while it runs: each written whole and renamed into place, so
//!   a killed study keeps every finished case; folded into the table at the end;
//! - `cases/NNNNNN/` per case when `[output] record` is `summary` or `full`.

use super::plan::{Manifest, Plan};
use super::spec::{Record, StudyError};
use super::table::{CaseRow, CaseStatus, Columns, RowReader, TableWriter, merge_sorted};
use crate::commands::output::{ensure_writable_dir, write_atomically};
use crate::commands::run::{RunRequest, execute};
use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::{Duration, Instant};
use structure::InjectedFault;
use structure::observer::Fanout;
use structure::simulation::{Simulation, Tracking};

/// A part is written when this many rows wait, when a row has waited
/// [`RunOptions::part_interval`], at the first signal and at the end.
const PART_ROWS: usize = 256;
/// How often the collecting loop looks for a signal while no row waits.
const IDLE_WAKE: Duration = Duration::from_secs(1);

/// How to run the shard.
pub struct RunOptions {
    /// Cases at once.
    pub jobs: usize,
    /// Keep the rows already there and run the rest.
    pub resume: bool,
    /// Show a progress bar.
    pub progress: bool,
    /// The testing hook's forced failure, for every case.
    pub fault: Option<InjectedFault>,
    /// Longest a finished row waits for its part file (zero: none).
    pub part_interval: Duration,
}

impl RunOptions {
    /// Where each case tracks: inline when the study runs a case on every core (a tracking
    /// thread per case would only compete with the other cases), else on its own thread.
    fn tracking(&self) -> Tracking {
        let cores = std::thread::available_parallelism().map_or(1, usize::from);
        if self.jobs >= cores {
            Tracking::Inline
        } else {
            Tracking::Thread
        }
    }
}

/// How a study run ended.
pub struct Outcome {
    /// Rows in the shard's table.
    pub rows: u64,
    /// Completed rows.
    pub completed: u64,
    /// Failed rows.
    pub failed: u64,
    /// Interrupted rows.
    pub interrupted_rows: u64,
    /// The first failed rows (at most [`FAILURES_SHOWN`]).
    pub failures: Vec<CaseRow>,
    /// Rows found from earlier runs (`--resume`).
    pub resumed: u64,
    /// A signal asked it to stop (exit 130). The table may still be complete: the cases in
    /// flight finish, and every case may have started already.
    pub interrupted: bool,
    /// Whether the table holds every case of the shard, none interrupted.
    pub complete: bool,
    /// The table written.
    pub table: PathBuf,
    /// Wall time of this run (s).
    pub wall_s: f64,
}

/// Failed cases the outcome keeps for the report.
pub const FAILURES_SHOWN: usize = 5;

/// Parts beyond this many are merged into one while the study runs (bounds the open files of
/// the final merge and the directory's size).
const MAX_PARTS: usize = 32;

/// The signals seen: the first stops handing out cases, the second stops the runs in flight.
pub struct Stop {
    signals: AtomicUsize,
    cancel_runs: AtomicBool,
}

impl Stop {
    /// No signal yet.
    pub const fn new() -> Self {
        Self {
            signals: AtomicUsize::new(0),
            cancel_runs: AtomicBool::new(false),
        }
    }

    /// A signal arrived; returns how many have (1 at the first).
    pub fn signal(&self) -> usize {
        let before = self.signals.fetch_add(1, Ordering::SeqCst);
        if before >= 1 {
            self.cancel_runs.store(true, Ordering::SeqCst);
        }
        before + 1
    }

    /// Stop now: no new case, and the runs in flight stop at their next output sample.
    pub fn cancel(&self) {
        self.signals.fetch_add(1, Ordering::SeqCst);
        self.cancel_runs.store(true, Ordering::SeqCst);
    }

    fn requested(&self) -> bool {
        self.signals.load(Ordering::SeqCst) > 0
    }
}

impl Default for Stop {
    fn default() -> Self {
        Self::new()
    }
}

/// Where the shard's files go.
pub struct Layout {
    /// The study directory.
    pub dir: PathBuf,
    tag: String,
    partial: bool,
}

impl Layout {
    /// The layout of `plan`'s shard in `dir`.
    pub fn new(dir: &Path, plan: &Plan) -> Self {
        Self {
            dir: dir.to_path_buf(),
            tag: plan.shard.tag(),
            partial: plan.shard.is_partial(),
        }
    }

    /// The layout of the whole study in `dir` (what `merge` writes).
    pub fn whole(dir: &Path) -> Self {
        Self {
            dir: dir.to_path_buf(),
            tag: super::plan::Shard::ALL.tag(),
            partial: false,
        }
    }

    /// `study.json` or `shard-K-of-N.json`.
    pub fn manifest(&self) -> PathBuf {
        self.dir.join(if self.partial {
            format!("{}.json", self.tag)
        } else {
            "study.json".into()
        })
    }

    /// `cases.parquet` or `shard-K-of-N.parquet`.
    pub fn table(&self) -> PathBuf {
        self.dir.join(if self.partial {
            format!("{}.parquet", self.tag)
        } else {
            "cases.parquet".into()
        })
    }

    /// `parts/TAG/`: each shard logs into its own directory, which only it removes.
    fn parts_dir(&self) -> PathBuf {
        self.dir.join("parts").join(&self.tag)
    }

    fn part(&self, seq: u64) -> PathBuf {
        self.parts_dir().join(format!("{seq:06}.parquet"))
    }

    /// The shard's part files, by sequence number.
    fn parts(&self) -> Result<Vec<(u64, PathBuf)>> {
        let dir = self.parts_dir();
        let entries = match std::fs::read_dir(&dir) {
            Ok(entries) => entries,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
            Err(e) => {
                return Err(
                    anyhow::Error::new(e).context(format!("{}: cannot list", dir.display()))
                );
            }
        };
        let mut parts = Vec::new();
        for entry in entries {
            let path = entry
                .with_context(|| format!("{}: cannot list", dir.display()))?
                .path();
            let name = path
                .file_name()
                .and_then(|n| n.to_str())
                .unwrap_or_default();
            if let Some(seq) = name
                .strip_suffix(".parquet")
                .and_then(|n| n.parse::<u64>().ok())
            {
                parts.push((seq, path));
            }
        }
        parts.sort();
        Ok(parts)
    }

    /// Hold `DIR/.TAG.lock` while the shard runs: a second process on the same shard (a double
    /// submission, a requeue while the first still runs) is refused instead of racing it.
    fn lock(&self) -> Result<std::fs::File> {
        let path = self.dir.join(format!(".{}.lock", self.tag));
        let file = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&path)
            .map_err(|source| recorder::OutputError {
                path: path.clone(),
                step: "open the lock",
                source,
            })?;
        match file.try_lock() {
            Ok(()) => Ok(file),
            Err(std::fs::TryLockError::WouldBlock) => Err(StudyError::new(
                &path,
                "another hyperbeam study runs this shard into the same --out (wait for it, or use another --out)",
            )
            .into()),
            Err(std::fs::TryLockError::Error(source)) => Err(recorder::OutputError {
                path,
                step: "lock",
                source,
            }
            .into()),
        }
    }
}

/// Run the shard's cases that have no row yet (all of them without `resume`), with
/// `options.jobs` workers, into `layout`. Memory stays flat in the number of cases: rows go to
/// sorted part files as they finish, and the table is the streaming merge of the parts.
pub fn run(plan: &Plan, layout: &Layout, options: &RunOptions, stop: &Stop) -> Result<Outcome> {
    let started = Instant::now();
    let columns = plan.columns();
    let hash = &plan.manifest.study_sha256;
    let shard = plan.shard;
    let total = shard.cases(plan.manifest.case_count).count();
    // One byte per case of the shard: 1 when an earlier run has a final row for it.
    let mut done = vec![0u8; total];
    let resumed = earlier_rows(plan, layout, &columns, options.resume, &mut done)?;
    ensure_writable_dir(&layout.dir)?;
    let _lock = layout.lock()?;
    write_manifest(&layout.manifest(), &plan.manifest)?;
    let mut next_part = layout.parts()?.last().map_or(0, |(seq, _)| seq + 1);

    let bar = progress_bar(options.progress, total - resumed as usize);
    let next = AtomicUsize::new(0);
    let mut failure: Option<anyhow::Error> = None;
    let tracking = options.tracking();
    std::thread::scope(|scope| {
        let (sender, receiver) = mpsc::channel::<Result<CaseRow>>();
        for _ in 0..options.jobs.max(1) {
            let sender = sender.clone();
            let (done, next) = (&done, &next);
            scope.spawn(move || {
                while !stop.requested() {
                    let position = next.fetch_add(1, Ordering::SeqCst);
                    if position >= done.len() {
                        break;
                    }
                    if done[position] == 1 {
                        continue;
                    }
                    let case = shard.index + position as u64 * shard.count;
                    let row = run_case(
                        plan,
                        case,
                        &layout.dir,
                        (options.fault, tracking),
                        &stop.cancel_runs,
                    );
                    if sender.send(row).is_err() {
                        break;
                    }
                }
            });
        }
        drop(sender);
        let (mut batch, mut last_part, mut failed) = (Vec::new(), Instant::now(), 0);
        let mut stopping = false;
        loop {
            // Rows wait at most the part interval for their part, and none once a signal came;
            // with none waiting, the loop wakes every IDLE_WAKE to see a signal.
            let wait = if batch.is_empty() {
                IDLE_WAKE
            } else {
                options.part_interval.saturating_sub(last_part.elapsed())
            };
            let received = receiver.recv_timeout(wait);
            let closed = matches!(received, Err(mpsc::RecvTimeoutError::Disconnected));
            match received {
                Ok(Ok(row)) => {
                    failed += usize::from(row.status == CaseStatus::Failed);
                    bar.inc(1);
                    bar.set_message(format!("{failed} failed"));
                    batch.push(row);
                }
                Ok(Err(e)) => {
                    // A case's own output could not be written: what is finished is kept,
                    // nothing more is run.
                    stop.cancel();
                    failure.get_or_insert(e);
                }
                Err(_) => {}
            }
            let signalled = stop.requested() && !stopping;
            stopping |= signalled;
            let due = batch.len() >= PART_ROWS || last_part.elapsed() >= options.part_interval;
            if failure.is_none()
                && !batch.is_empty()
                && (due || signalled || closed)
                && let Err(e) = write_part(layout, &columns, &mut batch, hash, &mut next_part)
            {
                stop.cancel();
                failure = Some(e);
            }
            if due || signalled {
                last_part = Instant::now();
            }
            if closed {
                break;
            }
        }
    });
    bar.finish_and_clear();
    if let Some(e) = failure {
        return Err(e);
    }
    let runs = sources(layout, &columns, hash)?;
    let mut outcome = write_table(layout, &columns, runs, &plan.manifest, total as u64)?;
    // The table holds every row now; the parts were its log.
    for (_, part) in layout.parts()? {
        std::fs::remove_file(&part).ok();
    }
    std::fs::remove_dir(layout.parts_dir()).ok();
    if !shard.is_partial() {
        // Shards share `parts/`; the whole study owns it.
        std::fs::remove_dir(layout.dir.join("parts")).ok();
    }
    outcome.resumed = resumed;
    outcome.interrupted = stop.requested();
    outcome.wall_s = started.elapsed().as_secs_f64();
    Ok(outcome)
}

/// The sorted runs of rows in `layout`: its table, then its parts, oldest first (a later row
/// of a case replaces an earlier one).
fn sources<'c>(layout: &Layout, columns: &'c Columns, hash: &str) -> Result<Vec<RowReader<'c>>> {
    let table = layout.table();
    let mut runs = Vec::new();
    if table.is_file() {
        runs.push(columns.reader(&table, hash)?);
    }
    for (_, part) in layout.parts()? {
        runs.push(columns.reader(&part, hash)?);
    }
    Ok(runs)
}

/// Check `layout` for earlier results of this study and mark in `done` the cases that have a
/// completed or failed row; the number of them. Without `resume`, any earlier result is an
/// error: a study never overwrites finished cases silently.
fn earlier_rows(
    plan: &Plan,
    layout: &Layout,
    columns: &Columns,
    resume: bool,
    done: &mut [u8],
) -> Result<u64> {
    let manifest_path = layout.manifest();
    let dir = layout.dir.display();
    if let Ok(text) = std::fs::read_to_string(&manifest_path) {
        let earlier: Manifest = serde_json::from_str(&text)
            .map_err(|e| StudyError::new(&manifest_path, format!("not a study manifest: {e}")))?;
        if earlier.study_sha256 != plan.manifest.study_sha256 {
            return Err(StudyError::new(
                &plan.path,
                format!(
                    "--out {dir} holds the results of another study ({}, study hash {}): use another --out",
                    earlier.study_file, earlier.study_sha256
                ),
            )
            .into());
        }
    }
    let has_results = layout.table().is_file() || !layout.parts()?.is_empty();
    if !resume {
        if has_results {
            return Err(StudyError::new(
                &plan.path,
                format!("--out {dir} already holds results of this study: --resume runs only its missing cases (or use another --out)"),
            )
            .into());
        }
        return Ok(0);
    }
    let mut count = 0;
    for row in merge_sorted(sources(layout, columns, &plan.manifest.study_sha256)?) {
        let row = row?;
        if row.case % plan.shard.count != plan.shard.index {
            anyhow::bail!("{dir}: holds case {}, which is not of this shard", row.case);
        }
        let position = ((row.case - plan.shard.index) / plan.shard.count) as usize;
        if position >= done.len() {
            anyhow::bail!("{dir}: holds case {}, beyond the study's cases", row.case);
        }
        if row.status != CaseStatus::Interrupted {
            done[position] = 1;
            count += 1;
        }
    }
    Ok(count)
}

/// Why a case gave no row.
enum CaseFailure {
    /// The case itself failed (its scenario, a panic): a `failed` row.
    Row(String),
    /// Its outputs (`record = summary | full`) could not be written: the study stops, as
    /// `hyperbeam run` would (exit 74), and the case stays missing for `--resume`.
    Output(anyhow::Error),
}

/// One case: its row, or the output failure that stops the study.
fn run_case(
    plan: &Plan,
    case: u64,
    dir: &Path,
    (fault, tracking): (Option<InjectedFault>, Tracking),
    cancel: &AtomicBool,
) -> Result<CaseRow> {
    let values = plan.values(case);
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let scenario = plan
            .scenario(case)
            .map_err(|e| CaseFailure::Row(e.to_string()))?;
        let config = &scenario.file.analysis.time_loop;
        let model = scenario.model(Some(config.modes));
        let record = plan.study.output.record;
        if record == Record::None {
            let summary = Simulation::new(&model, &scenario.flight, config)
                .scenario(&scenario.name, &scenario.text)
                .fault(fault)
                .tracking(tracking)
                .run(&mut Fanout::new(), cancel);
            return Ok(CaseRow::from_summary(case, values.clone(), &summary));
        }
        let case_dir = dir.join("cases").join(format!("{case:06}"));
        ensure_writable_dir(&case_dir).map_err(|e| CaseFailure::Output(e.into()))?;
        let request = RunRequest {
            out: &case_dir,
            mcap: record == Record::Full,
            rrd: record == Record::Full,
            connect: None,
            fault,
            progress: false,
            tracking,
        };
        let executed = execute(
            &scenario,
            &model,
            &scenario.flight,
            config,
            &request,
            cancel,
        )
        .map_err(CaseFailure::Output)?;
        if !executed.output_problems.is_empty() {
            return Err(CaseFailure::Output(anyhow::anyhow!(
                "case {case}: {}",
                executed.output_problems.join("; ")
            )));
        }
        Ok(CaseRow::from_summary(
            case,
            values.clone(),
            &executed.summary,
        ))
    }));
    match outcome {
        Ok(Ok(row)) => Ok(row),
        Ok(Err(CaseFailure::Row(message))) => Ok(CaseRow::failed(case, values, "input", message)),
        Ok(Err(CaseFailure::Output(e))) => Err(e),
        Err(panic) => {
            let message = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            Ok(CaseRow::failed(
                case,
                values,
                "internal",
                format!("internal error (a bug: please report it): {message}"),
            ))
        }
    }
}

/// `batch` (emptied), sorted by case, as the next part; past [`MAX_PARTS`] parts, all of them
/// merged into one (written before the merged ones are removed: a crash in between leaves
/// duplicates, which the merge resolves).
fn write_part(
    layout: &Layout,
    columns: &Columns,
    batch: &mut Vec<CaseRow>,
    hash: &str,
    next: &mut u64,
) -> Result<()> {
    if batch.is_empty() {
        return Ok(());
    }
    let dir = layout.parts_dir();
    std::fs::create_dir_all(&dir).map_err(|source| recorder::OutputError {
        path: dir.clone(),
        step: "create the directory",
        source,
    })?;
    batch.sort_by_key(|r| r.case);
    write_run(layout, columns, batch.drain(..).map(Ok), hash, next)?;
    let parts = layout.parts()?;
    if parts.len() > MAX_PARTS {
        let runs = parts
            .iter()
            .map(|(_, p)| columns.reader(p, hash))
            .collect::<Result<Vec<_>>>()?;
        write_run(layout, columns, merge_sorted(runs), hash, next)?;
        for (_, part) in parts {
            std::fs::remove_file(&part).ok();
        }
    }
    Ok(())
}

/// `rows` (sorted by case) as part `next`, which then moves on: uncompressed, committed whole.
fn write_run(
    layout: &Layout,
    columns: &Columns,
    rows: impl Iterator<Item = Result<CaseRow>>,
    hash: &str,
    next: &mut u64,
) -> Result<()> {
    let mut writer = TableWriter::create(columns, &layout.part(*next), None, hash, false)?;
    for row in rows {
        writer.push(row?)?;
    }
    writer.finish()?;
    *next += 1;
    Ok(())
}

/// The table of the rows of `runs` (Parquet, and CSV for the whole study), by case, into
/// `layout`, and the manifest saying how many rows it holds; complete when they are
/// `expected` and none was interrupted.
pub fn write_table(
    layout: &Layout,
    columns: &Columns,
    runs: Vec<RowReader<'_>>,
    manifest: &Manifest,
    expected: u64,
) -> Result<Outcome> {
    let table = layout.table();
    let csv = (!layout.partial).then(|| table.with_extension("csv"));
    let mut writer = TableWriter::create(
        columns,
        &table,
        csv.as_deref(),
        &manifest.study_sha256,
        true,
    )?;
    let mut outcome = Outcome {
        rows: 0,
        completed: 0,
        failed: 0,
        interrupted_rows: 0,
        failures: Vec::new(),
        resumed: 0,
        interrupted: false,
        complete: false,
        table: table.clone(),
        wall_s: 0.0,
    };
    for row in merge_sorted(runs) {
        let row = row?;
        match row.status {
            CaseStatus::Completed => outcome.completed += 1,
            CaseStatus::Failed => {
                outcome.failed += 1;
                if outcome.failures.len() < FAILURES_SHOWN {
                    outcome.failures.push(row.clone());
                }
            }
            CaseStatus::Interrupted => outcome.interrupted_rows += 1,
        }
        writer.push(row)?;
    }
    outcome.rows = writer.rows();
    writer.finish()?;
    outcome.complete = outcome.rows == expected && outcome.interrupted_rows == 0;
    let mut manifest = manifest.clone();
    manifest.cases_in_table = Some(outcome.rows);
    manifest.complete = outcome.complete;
    write_manifest(&layout.manifest(), &manifest)?;
    Ok(outcome)
}

fn write_manifest(path: &Path, manifest: &Manifest) -> Result<()> {
    let text = serde_json::to_string_pretty(manifest)?;
    write_atomically(path, text.as_bytes())?;
    Ok(())
}

fn progress_bar(show: bool, cases: usize) -> ProgressBar {
    if !show {
        return ProgressBar::hidden();
    }
    let bar = ProgressBar::new(cases as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} cases, {msg}, {per_sec}, ETA {eta}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar.set_message("0 failed");
    bar
}
