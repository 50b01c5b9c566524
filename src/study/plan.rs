//! A study made ready to run: the study file read and checked, the base scenario loaded, the
//! keys resolved, every case of the shard checked, and the manifest (`study.json`).

use super::sampling::case_values;
use super::spec::{StudyError, StudyFile};
use super::table::{Columns, ParameterColumn};
use rayon::prelude::*;
use scenario::keys::{BaseScenario, Key, KeyKind};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

/// A deterministic slice of the cases: those with index ≡ `index` (mod `count`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// K, 0-based.
    pub index: u64,
    /// N.
    pub count: u64,
}

impl Shard {
    /// The whole study.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// `K/N` with 0 ≤ K < N (Slurm's `$SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT`).
    pub fn parse(text: &str) -> Result<Self, String> {
        let bad = || format!("--shard {text}: must be K/N with integers 0 <= K < N");
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count): (u64, u64) = (
            k.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if index >= count {
            return Err(bad());
        }
        Ok(Self { index, count })
    }

    /// Whether the run is one slice of several.
    pub fn is_partial(self) -> bool {
        self.count > 1
    }

    /// `shard-K-of-N`, the stem of its files.
    pub fn tag(self) -> String {
        if self.is_partial() {
            format!("shard-{}-of-{}", self.index, self.count)
        } else {
            "all".into()
        }
    }

    /// The cases of this slice among `total`, in order.
    pub fn cases(self, total: u64) -> impl Iterator<Item = u64> {
        (self.index..total).step_by(self.count as usize)
    }
}

/// `study.json`: what was run, from which inputs, by which hyperbeam.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Manifest {
    /// The hyperbeam version that ran it.
    pub hyperbeam_version: String,
    /// The study file as given.
    pub study_file: String,
    /// The study as read.
    pub study: serde_json::Value,
    /// The study's text.
    pub study_text: String,
    /// Cases the study expands to (all shards).
    pub case_count: u64,
    /// The seed of a sampled method (null for a grid).
    pub seed: Option<u64>,
    /// The slice this manifest's table holds (null: the whole study).
    pub shard: Option<Shard>,
    /// (key, "float" | "integer") of each parameter, the table's columns after `case`.
    pub parameters: Vec<ManifestParameter>,
    /// The scenario, its vehicle and tables, with their SHA-256.
    pub files: Vec<ManifestFile>,
    /// SHA-256 of the study, the files' hashes and the version: parts and shards of one study
    /// carry the same.
    pub study_sha256: String,
    /// Rows in the table written beside it (null before the run's end).
    pub cases_in_table: Option<u64>,
    /// Whether every case of `shard` has a completed or failed row.
    pub complete: bool,
}

/// A parameter column of the manifest.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ManifestParameter {
    /// The key path.
    pub key: String,
    /// "float", "integer" or "text".
    #[serde(rename = "type")]
    pub kind: String,
    /// The names a text key takes, in the study's order.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub choices: Option<Vec<String>>,
}

/// A file of the manifest.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ManifestFile {
    /// Path.
    pub path: String,
    /// SHA-256 (hex).
    pub sha256: String,
}

impl Manifest {
    /// The table's columns this manifest describes.
    pub fn columns(&self) -> Result<Columns, String> {
        let parameters = self
            .parameters
            .iter()
            .map(|p| match (p.kind.as_str(), &p.choices) {
                ("float", None) => Ok(ParameterColumn::number(&p.key, KeyKind::Float)),
                ("integer", None) => Ok(ParameterColumn::number(&p.key, KeyKind::Integer)),
                ("text", Some(choices)) => Ok(ParameterColumn {
                    key: p.key.clone(),
                    kind: KeyKind::Text,
                    choices: choices.clone(),
                }),
                (other, _) => Err(format!("parameter {}: unknown type {other:?}", p.key)),
            })
            .collect::<Result<_, _>>()?;
        Ok(Columns { parameters })
    }
}

/// A study ready to run.
pub struct Plan {
    /// The study file.
    pub path: PathBuf,
    /// As read.
    pub study: StudyFile,
    /// The base scenario.
    pub base: BaseScenario,
    /// The parameters' keys, in order.
    pub keys: Vec<Key>,
    /// The slice to run.
    pub shard: Shard,
    /// The manifest (before the run: no rows yet).
    pub manifest: Manifest,
}

impl Plan {
    /// Read the study at `path`, load its scenario, resolve its keys and check every case of
    /// `shard`: any error is bad input (exit 2), before anything runs or is written.
    pub fn new(path: &Path, shard: Shard) -> anyhow::Result<Self> {
        if !std::fs::metadata(path)
            .map(|m| m.is_file())
            .unwrap_or(false)
        {
            return Err(StudyError::new(path, "cannot read the study: not a regular file").into());
        }
        let text = std::fs::read_to_string(path)
            .map_err(|e| StudyError::new(path, format!("cannot read the study: {e}")))?;
        let study = StudyFile::parse(&text, path)?;
        let scenario_path = path
            .parent()
            .unwrap_or(Path::new("."))
            .join(&study.scenario);
        let base = BaseScenario::load(&scenario_path).map_err(|e| {
            StudyError::new(path, format!("scenario {}: {e}", study.scenario.display()))
        })?;
        let keys = study
            .parameters
            .iter()
            .map(|p| {
                let mut key = base.resolve(&p.key).map_err(|m| StudyError::new(path, m))?;
                key.choices = p.names();
                match (key.kind, key.choices.is_empty()) {
                    (KeyKind::Text, true) => Err(StudyError::new(
                        path,
                        format!(
                            "parameter {}: the key holds text: give its values by name (values = [\"a\", \"b\"]) on a grid",
                            p.key
                        ),
                    )),
                    (KeyKind::Float | KeyKind::Integer, false) => Err(StudyError::new(
                        path,
                        format!("parameter {}: the key holds a number, not a name", p.key),
                    )),
                    _ => Ok(key),
                }
            })
            .collect::<Result<Vec<_>, _>>()?;
        let files = hashed_files(&base).map_err(|e| {
            StudyError::new(path, format!("scenario {}: {e}", study.scenario.display()))
        })?;
        let manifest = manifest(path, &text, &study, &keys, &files, shard)
            .map_err(|e| StudyError::new(path, format!("the study as JSON, to hash it: {e}")))?;
        let plan = Self {
            path: path.to_path_buf(),
            study,
            base,
            keys,
            shard,
            manifest,
        };
        plan.check_cases()?;
        Ok(plan)
    }

    /// Every case of the study (all shards: a bad case fails every shard alike) builds a
    /// valid scenario; else the first bad one, named.
    fn check_cases(&self) -> Result<(), StudyError> {
        let count = usize::try_from(self.manifest.case_count).unwrap_or(usize::MAX);
        let first_bad = (0..count)
            .into_par_iter()
            .with_min_len(16)
            .map(|case| case as u64)
            .find_first(|&case| self.scenario(case).is_err());
        match first_bad {
            None => Ok(()),
            Some(case) => {
                let values = self.values(case);
                let error = self
                    .scenario(case)
                    .err()
                    .map(|e| e.to_string())
                    .unwrap_or_default();
                Err(StudyError::new(
                    &self.path,
                    format!("case {case} ({}): {error}", self.describe(&values)),
                ))
            }
        }
    }

    /// The parameter values of `case`.
    /// A sampled value of an integer key is rounded to the nearest integer.
    pub fn values(&self, case: u64) -> Vec<f64> {
        let mut values = case_values(&self.study, case);
        if self.study.sampling.method.is_sampled() {
            for (v, key) in values.iter_mut().zip(&self.keys) {
                if key.kind == KeyKind::Integer {
                    *v = v.round();
                }
            }
        }
        values
    }

    /// The scenario of `case`.
    pub fn scenario(&self, case: u64) -> Result<scenario::Scenario, scenario::keys::CaseError> {
        self.base.case(&self.keys, &self.values(case))
    }

    /// `key = value, …` of a case.
    pub fn describe(&self, values: &[f64]) -> String {
        self.keys
            .iter()
            .zip(values)
            .map(|(k, &v)| match k.choices.get(v as usize) {
                Some(name) if k.kind == KeyKind::Text => format!("{} = {name:?}", k.text),
                _ => format!("{} = {v}", k.text),
            })
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The table's columns.
    pub fn columns(&self) -> Columns {
        Columns {
            parameters: self
                .keys
                .iter()
                .map(|k| ParameterColumn {
                    key: k.text.clone(),
                    kind: k.kind,
                    choices: k.choices.clone(),
                })
                .collect(),
        }
    }
}

/// Lower-case hex of `bytes`.
fn hex(bytes: &[u8]) -> String {
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// The scenario's text and every file it names, with their SHA-256.
fn hashed_files(base: &BaseScenario) -> Result<Vec<ManifestFile>, String> {
    let mut files = vec![ManifestFile {
        path: base.path.display().to_string(),
        sha256: hex(&Sha256::digest(base.scenario.text.as_bytes())),
    }];
    for path in base.referenced_files() {
        let bytes =
            std::fs::read(&path).map_err(|e| format!("{}: cannot read: {e}", path.display()))?;
        files.push(ManifestFile {
            path: path.display().to_string(),
            sha256: hex(&Sha256::digest(&bytes)),
        });
    }
    Ok(files)
}

fn manifest(
    path: &Path,
    text: &str,
    study: &StudyFile,
    keys: &[Key],
    files: &[ManifestFile],
    shard: Shard,
) -> Result<Manifest, serde_json::Error> {
    let study_json = serde_json::to_value(study)?;
    let version = env!("CARGO_PKG_VERSION").to_string();
    let mut hasher = Sha256::new();
    hasher.update(version.as_bytes());
    hasher.update([0]);
    hasher.update(study_json.to_string().as_bytes());
    for f in files {
        hasher.update([0]);
        hasher.update(f.sha256.as_bytes());
    }
    Ok(Manifest {
        hyperbeam_version: version,
        study_file: path.display().to_string(),
        study: study_json,
        study_text: text.to_string(),
        case_count: study.case_count(),
        seed: study.sampling.method.is_sampled().then(|| study.seed()),
        shard: shard.is_partial().then_some(shard),
        parameters: keys
            .iter()
            .map(|k| ManifestParameter {
                key: k.text.clone(),
                kind: match k.kind {
                    KeyKind::Float => "float",
                    KeyKind::Integer => "integer",
                    KeyKind::Text => "text",
                }
                .into(),
                choices: (k.kind == KeyKind::Text).then(|| k.choices.clone()),
            })
            .collect(),
        files: files.to_vec(),
        study_sha256: hex(&hasher.finalize()),
        cases_in_table: None,
        complete: false,
    })
}
