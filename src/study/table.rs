//! The study's table: one row a case, as Parquet (arrow 58, the version rerun pins) and CSV.

use anyhow::{Context, Result, bail};
use arrow_array::{Array, ArrayRef, Float64Array, Int64Array, RecordBatch, StringArray};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::ArrowWriter;
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::basic::{Compression, ZstdLevel};
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use recorder::OutputFile;
use scenario::keys::KeyKind;
use std::io::Write;
use std::path::Path;
use std::sync::Arc;
use structure::simulation::{RunStatus, RunSummary};

/// The Parquet metadata key holding the study's hash: a part of another study is refused.
const STUDY_HASH_KEY: &str = "hyperbeam.study_sha256";

/// A result column: its name and how a run's summary gives it.
pub struct Metric {
    /// The column's name.
    pub name: &'static str,
    /// Its value for a summary; None when the event did not happen.
    pub read: fn(&RunSummary) -> Option<f64>,
}

/// The run's results per case, nullable (an event that did not happen, a failed case): the
/// one list from which the columns, their order and the rows' values come.
pub const METRICS: [Metric; 8] = [
    Metric {
        name: "final_log_growth",
        read: |s| Some(s.final_log_growth),
    },
    Metric {
        name: "onset_time_s",
        read: |s| s.onset.map(|i| i.time_s),
    },
    Metric {
        name: "onset_mach",
        read: |s| s.onset.map(|i| i.mach),
    },
    Metric {
        name: "worst_case_final_log_growth",
        read: |s| s.worst_case.as_ref().map(|w| w.final_log_growth),
    },
    Metric {
        name: "worst_case_onset_time_s",
        read: |s| {
            s.worst_case
                .as_ref()
                .and_then(|w| w.onset)
                .map(|i| i.time_s)
        },
    },
    Metric {
        name: "frozen_prediction_time_s",
        read: |s| s.frozen_prediction.map(|i| i.time_s),
    },
    Metric {
        name: "stiffness_critical_mach",
        read: |s| s.stiffness_critical.map(|i| i.mach),
    },
    Metric {
        name: "divergence_mach",
        read: |s| s.divergence.map(|i| i.mach),
    },
];

/// How a case ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CaseStatus {
    /// Reached the end of the flight.
    Completed,
    /// Stopped by a numerical (or output) failure: the error says why.
    Failed,
    /// Stopped by a second Ctrl-C / SIGTERM; `--resume` runs it again.
    Interrupted,
}

impl CaseStatus {
    /// The table's spelling.
    pub fn name(self) -> &'static str {
        match self {
            CaseStatus::Completed => "completed",
            CaseStatus::Failed => "failed",
            CaseStatus::Interrupted => "interrupted",
        }
    }

    fn parse(text: &str) -> Option<Self> {
        [Self::Completed, Self::Failed, Self::Interrupted]
            .into_iter()
            .find(|s| s.name() == text)
    }
}

/// Why a case failed: the `error_kind` and `error` columns.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseError {
    /// The run's [`structure::simulation::RunError::kind`] (`eigen_solve`, `non_finite`, …),
    /// `input` when the case's scenario was refused, `internal` for a bug.
    pub kind: String,
    /// The whole message.
    pub message: String,
}

/// One case's row.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseRow {
    /// 0-based case index.
    pub case: u64,
    /// The parameter values, in the study's order.
    pub values: Vec<f64>,
    /// How it ended.
    pub status: CaseStatus,
    /// Why it failed.
    pub error: Option<CaseError>,
    /// [`METRICS`], in that order.
    pub metrics: [Option<f64>; METRICS.len()],
    /// Integration steps.
    pub steps: Option<i64>,
    /// The run's wall time (s): the one column that differs between identical studies.
    pub wall_s: Option<f64>,
}

impl CaseRow {
    /// The row of a run's summary.
    pub fn from_summary(case: u64, values: Vec<f64>, s: &RunSummary) -> Self {
        let status = match s.status {
            RunStatus::Completed => CaseStatus::Completed,
            RunStatus::Interrupted => CaseStatus::Interrupted,
            _ => CaseStatus::Failed,
        };
        Self {
            case,
            values,
            status,
            error: s.error.as_ref().map(|e| CaseError {
                kind: e.kind.to_string(),
                message: e.message.clone(),
            }),
            metrics: METRICS.map(|m| (m.read)(s)),
            steps: i64::try_from(s.steps).ok(),
            wall_s: Some(s.wall_s),
        }
    }

    /// The row of a case that failed before its run could start, with the error's kind.
    pub fn failed(case: u64, values: Vec<f64>, kind: &str, message: String) -> Self {
        Self {
            case,
            values,
            status: CaseStatus::Failed,
            error: Some(CaseError {
                kind: kind.to_string(),
                message,
            }),
            metrics: [None; METRICS.len()],
            steps: None,
            wall_s: None,
        }
    }
}

/// The table's columns: `case`, one per parameter, then the results.
pub struct Columns {
    /// One column per parameter.
    pub parameters: Vec<ParameterColumn>,
}

/// A parameter's column: its key, its type and, for a text key, its names (a row's value is
/// the index of its name; the table holds the name).
#[derive(Clone, Debug, PartialEq)]
pub struct ParameterColumn {
    /// The key path.
    pub key: String,
    /// Float, integer or text.
    pub kind: KeyKind,
    /// The names of a text key, in the study's order.
    pub choices: Vec<String>,
}

impl ParameterColumn {
    /// A numeric column.
    pub fn number(key: &str, kind: KeyKind) -> Self {
        Self {
            key: key.to_string(),
            kind,
            choices: Vec::new(),
        }
    }

    /// The name of a text value (its index `value`).
    fn name(&self, value: f64) -> &str {
        self.choices.get(value as usize).map_or("", String::as_str)
    }
}

impl Columns {
    fn schema(&self) -> Schema {
        let mut fields = vec![Field::new("case", DataType::Int64, false)];
        for p in &self.parameters {
            let ty = match p.kind {
                KeyKind::Float => DataType::Float64,
                KeyKind::Integer => DataType::Int64,
                KeyKind::Text => DataType::Utf8,
            };
            fields.push(Field::new(&p.key, ty, false));
        }
        fields.push(Field::new("status", DataType::Utf8, false));
        fields.push(Field::new("error_kind", DataType::Utf8, true));
        fields.push(Field::new("error", DataType::Utf8, true));
        fields.extend(
            METRICS
                .iter()
                .map(|m| Field::new(m.name, DataType::Float64, true)),
        );
        fields.push(Field::new("steps", DataType::Int64, true));
        fields.push(Field::new("wall_s", DataType::Float64, true));
        Schema::new(fields)
    }

    /// Every column name, in order.
    pub fn names(&self) -> Vec<String> {
        self.schema()
            .fields()
            .iter()
            .map(|f| f.name().clone())
            .collect()
    }

    /// `rows` as one Arrow batch.
    fn batch(&self, rows: &[CaseRow]) -> Result<RecordBatch> {
        let mut columns: Vec<ArrayRef> = vec![Arc::new(Int64Array::from_iter_values(
            rows.iter().map(|r| r.case as i64),
        ))];
        for (j, p) in self.parameters.iter().enumerate() {
            columns.push(match p.kind {
                KeyKind::Float => Arc::new(Float64Array::from_iter_values(
                    rows.iter().map(|r| r.values[j]),
                )),
                KeyKind::Integer => Arc::new(Int64Array::from_iter_values(
                    rows.iter().map(|r| r.values[j] as i64),
                )),
                KeyKind::Text => Arc::new(StringArray::from_iter_values(
                    rows.iter().map(|r| p.name(r.values[j])),
                )),
            });
        }
        columns.push(Arc::new(StringArray::from_iter_values(
            rows.iter().map(|r| r.status.name()),
        )));
        columns.push(Arc::new(StringArray::from_iter(
            rows.iter()
                .map(|r| r.error.as_ref().map(|e| e.kind.as_str())),
        )));
        columns.push(Arc::new(StringArray::from_iter(
            rows.iter()
                .map(|r| r.error.as_ref().map(|e| e.message.as_str())),
        )));
        for m in 0..METRICS.len() {
            columns.push(Arc::new(Float64Array::from_iter(
                rows.iter().map(|r| r.metrics[m]),
            )));
        }
        columns.push(Arc::new(Int64Array::from_iter(
            rows.iter().map(|r| r.steps),
        )));
        columns.push(Arc::new(Float64Array::from_iter(
            rows.iter().map(|r| r.wall_s),
        )));
        Ok(RecordBatch::try_new(Arc::new(self.schema()), columns)?)
    }

    /// zstd for tables; uncompressed for the short-lived parts (a zstd reader context per
    /// column of each part open in the merge would cost about 128 KiB).
    fn properties(study_sha256: &str, compression: Compression) -> WriterProperties {
        WriterProperties::builder()
            .set_compression(compression)
            .set_max_row_group_row_count(Some(ROW_GROUP))
            .set_key_value_metadata(Some(vec![KeyValue::new(
                STUDY_HASH_KEY.to_string(),
                study_sha256.to_string(),
            )]))
            .build()
    }

    /// `rows` as an uncompressed Parquet file, tagged with the study's hash (the tests' way to
    /// write one; the study streams through [`TableWriter`]).
    #[cfg(test)]
    fn parquet(&self, rows: &[CaseRow], study_sha256: &str) -> Result<Vec<u8>> {
        let mut bytes = Vec::new();
        let batch = self.batch(rows)?;
        let properties = Self::properties(study_sha256, Compression::UNCOMPRESSED);
        let mut writer = ArrowWriter::try_new(&mut bytes, batch.schema(), Some(properties))?;
        writer.write(&batch)?;
        writer.close()?;
        Ok(bytes)
    }

    /// The rows of a Parquet file this study wrote; an error if it belongs to another study
    /// (its hash differs) or its columns are not this study's.
    pub fn read_parquet(&self, path: &Path, study_sha256: &str) -> Result<Vec<CaseRow>> {
        self.reader(path, study_sha256)?.collect()
    }

    /// The rows of a Parquet file this study wrote, read a batch at a time.
    pub fn reader<'c>(&'c self, path: &Path, study_sha256: &str) -> Result<RowReader<'c>> {
        let file = std::fs::File::open(path)
            .with_context(|| format!("{}: cannot open", path.display()))?;
        let builder = ParquetRecordBatchReaderBuilder::try_new(file)
            .with_context(|| format!("{}: not a Parquet file", path.display()))?;
        let hash = builder
            .metadata()
            .file_metadata()
            .key_value_metadata()
            .and_then(|kv| kv.iter().find(|k| k.key == STUDY_HASH_KEY))
            .and_then(|k| k.value.clone());
        if hash.as_deref() != Some(study_sha256) {
            bail!(
                "{}: written by another study (its study hash {} is not {study_sha256})",
                path.display(),
                hash.as_deref().unwrap_or("missing")
            );
        }
        if builder.schema().fields() != self.schema().fields() {
            bail!("{}: its columns are not this study's", path.display());
        }
        Ok(RowReader {
            columns: self,
            path: path.to_path_buf(),
            batches: builder.with_batch_size(READ_BATCH).build()?,
            rows: std::collections::VecDeque::new(),
        })
    }

    fn rows_of(&self, batch: &RecordBatch) -> Result<Vec<CaseRow>> {
        let ints = |i| typed::<Int64Array>(batch, i, "Int64");
        let floats = |i| typed::<Float64Array>(batch, i, "Float64");
        let strings = |i| typed::<StringArray>(batch, i, "Utf8");
        let optional = |a: &Float64Array, r: usize| (!a.is_null(r)).then(|| a.value(r));
        let p = self.parameters.len();
        let case = ints(0)?;
        let mut parameter_columns = Vec::with_capacity(p);
        for (j, p) in self.parameters.iter().enumerate() {
            parameter_columns.push(match p.kind {
                KeyKind::Float => floats(1 + j)?,
                KeyKind::Integer => {
                    Float64Array::from_iter_values(ints(1 + j)?.values().iter().map(|&x| x as f64))
                }
                KeyKind::Text => {
                    let names = strings(1 + j)?;
                    let index = |r: usize| {
                        p.choices
                            .iter()
                            .position(|c| c == names.value(r))
                            .map(|i| i as f64)
                            .with_context(|| {
                                format!(
                                    "{}: {:?} is not one of {:?}",
                                    p.key,
                                    names.value(r),
                                    p.choices
                                )
                            })
                    };
                    Float64Array::from_iter_values(
                        (0..batch.num_rows())
                            .map(index)
                            .collect::<Result<Vec<_>>>()?,
                    )
                }
            });
        }
        let status = strings(1 + p)?;
        let error_kind = strings(2 + p)?;
        let error = strings(3 + p)?;
        let metrics: Vec<Float64Array> = (0..METRICS.len())
            .map(|m| floats(4 + p + m))
            .collect::<Result<_>>()?;
        let steps = ints(4 + p + METRICS.len())?;
        let wall = floats(5 + p + METRICS.len())?;
        (0..batch.num_rows())
            .map(|r| {
                Ok(CaseRow {
                    case: u64::try_from(case.value(r)).context("negative case index")?,
                    values: parameter_columns.iter().map(|c| c.value(r)).collect(),
                    status: CaseStatus::parse(status.value(r))
                        .with_context(|| format!("unknown status {:?}", status.value(r)))?,
                    error: (!error.is_null(r)).then(|| CaseError {
                        kind: error_kind.value(r).to_string(),
                        message: error.value(r).to_string(),
                    }),
                    metrics: std::array::from_fn(|m| optional(&metrics[m], r)),
                    steps: (!steps.is_null(r)).then(|| steps.value(r)),
                    wall_s: optional(&wall, r),
                })
            })
            .collect()
    }

    /// `rows` as CSV (the tests' view of what [`TableWriter`] streams).
    #[cfg(test)]
    fn csv(&self, rows: &[CaseRow]) -> String {
        let mut out = self.csv_header();
        for r in rows {
            out.push_str(&self.csv_line(r));
        }
        out
    }

    fn csv_header(&self) -> String {
        self.names().join(",") + "\n"
    }

    fn csv_line(&self, r: &CaseRow) -> String {
        let number = |x: Option<f64>| x.map(|x| x.to_string()).unwrap_or_default();
        let mut cells = vec![r.case.to_string()];
        for (j, p) in self.parameters.iter().enumerate() {
            cells.push(match p.kind {
                KeyKind::Float => r.values[j].to_string(),
                KeyKind::Integer => (r.values[j] as i64).to_string(),
                KeyKind::Text => quote(p.name(r.values[j])),
            });
        }
        cells.push(r.status.name().to_string());
        cells.push(r.error.as_ref().map(|e| quote(&e.kind)).unwrap_or_default());
        cells.push(
            r.error
                .as_ref()
                .map(|e| quote(&e.message))
                .unwrap_or_default(),
        );
        cells.extend(r.metrics.iter().map(|&m| number(m)));
        cells.push(r.steps.map(|s| s.to_string()).unwrap_or_default());
        cells.push(number(r.wall_s));
        cells.join(",") + "\n"
    }
}

/// Rows read back a batch at a time.
pub struct RowReader<'c> {
    columns: &'c Columns,
    path: std::path::PathBuf,
    batches: parquet::arrow::arrow_reader::ParquetRecordBatchReader,
    rows: std::collections::VecDeque<CaseRow>,
}

impl Iterator for RowReader<'_> {
    type Item = Result<CaseRow>;

    fn next(&mut self) -> Option<Self::Item> {
        while self.rows.is_empty() {
            let batch = match self.batches.next()? {
                Ok(batch) => batch,
                Err(e) => {
                    return Some(Err(
                        anyhow::Error::new(e).context(self.path.display().to_string())
                    ));
                }
            };
            match self.columns.rows_of(&batch) {
                Ok(rows) => self.rows.extend(rows),
                Err(e) => return Some(Err(e.context(self.path.display().to_string()))),
            }
        }
        self.rows.pop_front().map(Ok)
    }
}

/// Rows read and written a batch at a time: memory stays flat in the number of cases.
const READ_BATCH: usize = 4096;
const WRITE_BATCH: usize = 4096;
const ROW_GROUP: usize = 65_536;

/// Sorted runs of rows (each in increasing `case`) merged into one sorted stream; where runs
/// hold the same case, the row of the latest run (the last given) wins.
pub fn merge_sorted<'c>(runs: Vec<RowReader<'c>>) -> impl Iterator<Item = Result<CaseRow>> + 'c {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    let mut runs = runs;
    let mut heap: BinaryHeap<Reverse<(u64, Reverse<usize>)>> = BinaryHeap::new();
    let mut heads: Vec<Option<CaseRow>> = Vec::with_capacity(runs.len());
    let mut failure: Option<anyhow::Error> = None;
    for (i, run) in runs.iter_mut().enumerate() {
        match run.next().transpose() {
            Ok(head) => {
                if let Some(row) = &head {
                    heap.push(Reverse((row.case, Reverse(i))));
                }
                heads.push(head);
            }
            Err(e) => {
                failure.get_or_insert(e);
                heads.push(None);
            }
        }
    }
    std::iter::from_fn(move || {
        if let Some(e) = failure.take() {
            heap.clear();
            return Some(Err(e));
        }
        // The smallest case; among equal cases the latest run (largest index) pops first.
        let Reverse((case, Reverse(first))) = heap.pop()?;
        let mut winner = (first, heads[first].take());
        let mut advance = vec![first];
        while let Some(&Reverse((next_case, Reverse(i)))) = heap.peek() {
            if next_case != case {
                break;
            }
            heap.pop();
            let row = heads[i].take();
            if i > winner.0 {
                winner = (i, row);
            }
            advance.push(i);
        }
        for i in advance {
            match runs[i].next().transpose() {
                Ok(Some(row)) => {
                    if row.case <= case {
                        return Some(Err(anyhow::anyhow!(
                            "{}: rows not in increasing case order (case {} after {case})",
                            runs[i].path.display(),
                            row.case
                        )));
                    }
                    heap.push(Reverse((row.case, Reverse(i))));
                    heads[i] = Some(row);
                }
                Ok(None) => {}
                Err(e) => return Some(Err(e)),
            }
        }
        winner.1.map(Ok)
    })
}

/// A table written as its rows come (sorted by the caller): Parquet, and CSV beside it when
/// asked, each under `NAME.partial` until [`TableWriter::finish`] commits it.
pub struct TableWriter<'c> {
    columns: &'c Columns,
    parquet: ArrowWriter<OutputFile>,
    csv: Option<(std::io::BufWriter<OutputFile>, std::path::PathBuf)>,
    pending: Vec<CaseRow>,
    rows: u64,
}

impl<'c> TableWriter<'c> {
    /// Start `path` (and `csv`); `compressed`: zstd (a table) or none (a part).
    pub fn create(
        columns: &'c Columns,
        path: &Path,
        csv: Option<&Path>,
        study_sha256: &str,
        compressed: bool,
    ) -> Result<Self> {
        let schema = Arc::new(columns.schema());
        let compression = if compressed {
            Compression::ZSTD(ZstdLevel::default())
        } else {
            Compression::UNCOMPRESSED
        };
        let properties = Columns::properties(study_sha256, compression);
        let parquet = ArrowWriter::try_new(OutputFile::create(path)?, schema, Some(properties))?;
        let csv = match csv {
            Some(csv) => {
                let mut out = std::io::BufWriter::new(OutputFile::create(csv)?);
                out.write_all(columns.csv_header().as_bytes())
                    .map_err(|source| write_error(csv, source))?;
                Some((out, csv.to_path_buf()))
            }
            None => None,
        };
        Ok(Self {
            columns,
            parquet,
            csv,
            pending: Vec::new(),
            rows: 0,
        })
    }

    /// Add a row.
    pub fn push(&mut self, row: CaseRow) -> Result<()> {
        if let Some((csv, path)) = self.csv.as_mut() {
            csv.write_all(self.columns.csv_line(&row).as_bytes())
                .map_err(|source| write_error(path, source))?;
        }
        self.pending.push(row);
        self.rows += 1;
        if self.pending.len() >= WRITE_BATCH {
            self.flush()?;
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<()> {
        if !self.pending.is_empty() {
            let batch = self.columns.batch(&self.pending)?;
            self.parquet.write(&batch)?;
            self.pending.clear();
        }
        Ok(())
    }

    /// Rows so far.
    pub fn rows(&self) -> u64 {
        self.rows
    }

    /// Write the rest and commit both files (fsync, rename).
    pub fn finish(mut self) -> Result<()> {
        self.flush()?;
        let file = self.parquet.into_inner()?;
        file.commit()?;
        if let Some((csv, path)) = self.csv {
            let file = csv
                .into_inner()
                .map_err(|e| write_error(&path, e.into_error()))?;
            file.commit()?;
        }
        Ok(())
    }
}

fn write_error(path: &Path, source: std::io::Error) -> anyhow::Error {
    recorder::OutputError {
        path: path.to_path_buf(),
        step: "write",
        source,
    }
    .into()
}

/// Column `i` of `batch` as the array type `A` (named `what` in the error).
fn typed<A: Array + Clone + 'static>(batch: &RecordBatch, i: usize, what: &str) -> Result<A> {
    batch
        .column(i)
        .as_any()
        .downcast_ref::<A>()
        .cloned()
        .with_context(|| format!("column {i} is not {what}"))
}

/// A CSV cell: quoted (with doubled quotes) when it holds a comma, a quote or a line break.
fn quote(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows() -> Vec<CaseRow> {
        vec![
            CaseRow {
                case: 0,
                values: vec![100.0, 6.0],
                status: CaseStatus::Completed,
                error: None,
                metrics: [
                    Some(1.5),
                    None,
                    Some(0.25),
                    Some(2.0),
                    None,
                    Some(0.4),
                    Some(5.4),
                    None,
                ],
                steps: Some(10_202),
                wall_s: Some(0.5),
            },
            CaseRow::failed(
                1,
                vec![200.0, 8.0],
                "non_finite",
                "M(1,1) = NaN, \"here\"".into(),
            ),
        ]
    }

    #[test]
    fn the_merge_of_sorted_runs_is_sorted_and_the_latest_row_wins() {
        let columns = Columns {
            parameters: vec![ParameterColumn::number("x", KeyKind::Float)],
        };
        let row = |case: u64, status: CaseStatus| CaseRow {
            case,
            values: vec![case as f64],
            status,
            error: None,
            metrics: [None; METRICS.len()],
            steps: None,
            wall_s: None,
        };
        let dir = tempfile::tempdir().expect("tempdir");
        let write = |name: &str, rows: &[CaseRow]| {
            let path = dir.path().join(name);
            std::fs::write(&path, columns.parquet(rows, "h").expect("parquet")).expect("write");
            path
        };
        use CaseStatus::{Completed, Failed, Interrupted};
        let a = write(
            "a",
            &[row(0, Completed), row(3, Interrupted), row(7, Completed)],
        );
        let b = write("b", &[row(1, Completed), row(3, Failed)]);
        let c = write("c", &[row(2, Completed), row(3, Completed), row(9, Failed)]);
        let runs = [&a, &b, &c]
            .iter()
            .map(|p| columns.reader(p, "h").expect("reader"))
            .collect();
        let merged: Vec<(u64, CaseStatus)> = merge_sorted(runs)
            .map(|r| r.map(|r| (r.case, r.status)).expect("row"))
            .collect();
        assert_eq!(
            merged,
            [
                (0, Completed),
                (1, Completed),
                (2, Completed),
                (3, Completed),
                (7, Completed),
                (9, Failed)
            ]
        );
        let unsorted = write("u", &[row(5, Completed), row(4, Completed)]);
        let runs = vec![columns.reader(&unsorted, "h").expect("reader")];
        let err = merge_sorted(runs)
            .find_map(Result::err)
            .expect("an error")
            .to_string();
        assert!(err.contains("not in increasing case order"), "{err}");
    }

    #[test]
    fn parquet_round_trips_rows_and_refuses_another_study() {
        let columns = Columns {
            parameters: vec![
                ParameterColumn::number("flight.accel_m_s2", KeyKind::Float),
                ParameterColumn::number("analysis.modes", KeyKind::Integer),
            ],
        };
        let dir = tempfile::tempdir().expect("test input");
        let path = dir.path().join("t.parquet");
        std::fs::write(&path, columns.parquet(&rows(), "abc").expect("test input"))
            .expect("test input");
        assert_eq!(
            columns.read_parquet(&path, "abc").expect("test input"),
            rows()
        );
        let err = columns
            .read_parquet(&path, "def")
            .expect_err("another study")
            .to_string();
        assert!(err.contains("written by another study"), "{err}");
        let csv = columns.csv(&rows());
        assert!(
            csv.starts_with(
                "case,flight.accel_m_s2,analysis.modes,status,error_kind,error,final_log_growth,"
            ),
            "{csv}"
        );
        assert!(
            csv.contains("\n1,200,8,failed,non_finite,\"M(1,1) = NaN, \"\"here\"\"\",,,,,,,,,,\n"),
            "{csv}"
        );
    }

    /// Defect guarded: a text key's names lost or shifted between the rows' indices and the
    /// table (written as the index, read back as another name).
    #[test]
    fn a_text_parameter_is_written_by_name_and_read_back_as_its_index() {
        let columns = Columns {
            parameters: vec![
                ParameterColumn {
                    key: "model.thrust".into(),
                    kind: KeyKind::Text,
                    choices: vec!["paper".into(), "follower".into(), "dead".into()],
                },
                ParameterColumn::number("analysis.modes", KeyKind::Integer),
            ],
        };
        let mut rows = rows();
        rows[0].values[0] = 2.0;
        rows[1].values[0] = 1.0;
        let dir = tempfile::tempdir().expect("test input");
        let path = dir.path().join("t.parquet");
        std::fs::write(&path, columns.parquet(&rows, "abc").expect("test input"))
            .expect("test input");
        assert_eq!(columns.read_parquet(&path, "abc").expect("read"), rows);
        let csv = columns.csv(&rows);
        assert!(csv.contains("\n0,dead,6,completed,"), "{csv}");
        assert!(csv.contains("\n1,follower,8,failed,"), "{csv}");
        // A table whose names are not this study's is refused, not misread.
        let other = Columns {
            parameters: vec![
                ParameterColumn {
                    choices: vec!["paper".into(), "follower".into()],
                    ..columns.parameters[0].clone()
                },
                columns.parameters[1].clone(),
            ],
        };
        let err = other
            .read_parquet(&path, "abc")
            .expect_err("dead is not a choice");
        assert!(
            format!("{err:#}").contains("\"dead\" is not one of"),
            "{err:#}"
        );
    }
}
