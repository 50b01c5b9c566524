//! The study file (`*.study.toml`): a base scenario, the parameters to vary by the scenario's
//! own key paths, how to sample them, and what to record per case.

use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Most cases one study may expand to (a grid's product or `samples`).
pub const MAX_CASES: u64 = 1_000_000;

/// The Sobol generator's limits (Burley 2020 as `sobol_burley` implements it).
const MAX_SOBOL_SAMPLES: u64 = 1 << 16;
const MAX_SOBOL_DIMENSIONS: usize = 256;

/// A study file as written.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StudyFile {
    /// The base scenario, relative to the study file.
    pub scenario: PathBuf,
    /// One line saying what the study asks.
    #[serde(default)]
    pub description: String,
    /// How the cases are chosen.
    #[serde(default)]
    pub sampling: Sampling,
    /// The parameters, in the order of the table's columns.
    #[serde(rename = "parameter", default)]
    pub parameters: Vec<Parameter>,
    /// What each case writes.
    #[serde(default)]
    pub output: OutputOptions,
}

/// `[sampling]`.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Sampling {
    /// grid | random | latin_hypercube | sobol.
    #[serde(default)]
    pub method: Method,
    /// Number of cases of a sampled method.
    pub samples: Option<u64>,
    /// Seed of a sampled method (default 1).
    pub seed: Option<u64>,
}

/// How the cases are chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Every combination of the parameters' values (the last parameter varies fastest).
    #[default]
    Grid,
    /// Independent draws from each parameter's distribution.
    Random,
    /// One draw in each of `samples` equal-probability strata per parameter, strata shuffled.
    LatinHypercube,
    /// An Owen-scrambled Sobol sequence mapped through each parameter's distribution.
    Sobol,
}

impl Method {
    /// Whether the method draws `samples` points from distributions.
    pub fn is_sampled(self) -> bool {
        self != Method::Grid
    }
}

/// `[[parameter]]`: one varied key, with its grid values or its distribution.
#[derive(Clone, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Parameter {
    /// Key path into the scenario (`flight.accel_m_s2`, `flight.burn[0].rate_kg_m_s`) or
    /// its vehicle (`vehicle.segment[2].section.wall_m`).
    pub key: String,
    /// Grid values: numbers, or the names a text key takes (`["paper", "follower"]`).
    pub values: Option<Vec<GridValue>>,
    /// Grid values start, start + step, …, stop (`count` of them, both ends included).
    pub range: Option<Range>,
    /// Distribution of a sampled method.
    pub distribution: Option<Distribution>,
}

/// One grid value as written: a number, or a name for a key that holds text.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(untagged)]
pub enum GridValue {
    /// A number.
    Number(f64),
    /// A name (`"follower"`).
    Text(String),
}

/// `range = { start, stop, count }`.
#[derive(Clone, Copy, Debug, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Range {
    /// First value.
    pub start: f64,
    /// Last value.
    pub stop: f64,
    /// Number of values (≥ 1; 1 gives `start`).
    pub count: u64,
}

/// A parameter's distribution.
#[derive(Clone, Copy, Debug, Deserialize, Serialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Distribution {
    /// Uniform on [lo, hi].
    Uniform([f64; 2]),
    /// Normal with a mean and a standard deviation.
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (> 0).
        std: f64,
    },
    /// ln x uniform on [ln lo, ln hi] (0 < lo < hi).
    LogUniform([f64; 2]),
}

/// `[output]`.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct OutputOptions {
    /// none | summary | full.
    #[serde(default)]
    pub record: Record,
}

/// What each case writes besides its row.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Record {
    /// The row only.
    #[default]
    None,
    /// `cases/NNNNNN/summary.json`.
    Summary,
    /// The summary and the case's `flight.mcap` and `flight.rrd`.
    Full,
}

/// A study file that cannot be used: names the file and what is wrong.
#[derive(Debug, thiserror::Error)]
#[error("{file}: {message}")]
pub struct StudyError {
    /// The study file.
    pub file: PathBuf,
    /// What is wrong (the key and the allowed range).
    pub message: String,
}

impl StudyError {
    /// An error of the study `file`.
    pub fn new(file: &Path, message: impl Into<String>) -> Self {
        Self {
            file: file.to_path_buf(),
            message: message.into(),
        }
    }
}

impl StudyFile {
    /// Parse `text` of the study file `path` and check it on its own (counts, ranges,
    /// distributions); the keys are checked against the scenario later.
    pub fn parse(text: &str, path: &Path) -> Result<Self, StudyError> {
        let study: StudyFile =
            toml::from_str(text).map_err(|e| StudyError::new(path, e.to_string()))?;
        study.check(path)?;
        Ok(study)
    }

    fn check(&self, path: &Path) -> Result<(), StudyError> {
        let fail = |message: String| Err(StudyError::new(path, message));
        if self.parameters.is_empty() {
            return fail("no [[parameter]]: a study varies at least one key".into());
        }
        for (i, p) in self.parameters.iter().enumerate() {
            if self.parameters[..i].iter().any(|q| q.key == p.key) {
                return fail(format!("parameter {}: key given twice", p.key));
            }
        }
        let method = self.sampling.method;
        match (method.is_sampled(), self.sampling.samples) {
            (true, None) => {
                return fail(format!(
                    "sampling.samples: required by method {method:?}, in [1, {MAX_CASES}]"
                ));
            }
            (true, Some(n)) if !(1..=MAX_CASES).contains(&n) => {
                return fail(format!(
                    "sampling.samples = {n}: must be in [1, {MAX_CASES}]"
                ));
            }
            (false, Some(_)) => {
                return fail("sampling.samples: only for random, latin_hypercube and sobol (a grid has one case per combination)".into());
            }
            (false, None) if self.sampling.seed.is_some() => {
                return fail("sampling.seed: only for random, latin_hypercube and sobol".into());
            }
            _ => {}
        }
        for p in &self.parameters {
            let key = &p.key;
            if method.is_sampled() {
                let Some(d) = p.distribution else {
                    return fail(format!(
                        "parameter {key}: method {method:?} needs distribution = {{ uniform = [lo, hi] }} | {{ normal = {{ mean, std }} }} | {{ log_uniform = [lo, hi] }}"
                    ));
                };
                if p.values.is_some() || p.range.is_some() {
                    return fail(format!(
                        "parameter {key}: values and range are for method grid; method {method:?} takes a distribution"
                    ));
                }
                check_distribution(key, d).or_else(fail)?;
            } else {
                if p.distribution.is_some() {
                    return fail(format!(
                        "parameter {key}: a distribution needs a sampled method (random, latin_hypercube, sobol); a grid takes values or range"
                    ));
                }
                let finite = |x: f64| x.is_finite();
                match (&p.values, p.range) {
                    (Some(v), None) => {
                        if v.is_empty() {
                            return fail(format!(
                                "parameter {key}: values is empty (the grid would have no case)"
                            ));
                        }
                        let texts = v.iter().filter(|x| matches!(x, GridValue::Text(_))).count();
                        if texts > 0 && texts < v.len() {
                            return fail(format!(
                                "parameter {key}: values mixes numbers and names; give one kind"
                            ));
                        }
                        if let Some(x) = v.iter().find_map(|x| match x {
                            GridValue::Number(x) if !finite(*x) => Some(x),
                            _ => None,
                        }) {
                            return fail(format!(
                                "parameter {key}: value {x} is not a finite number"
                            ));
                        }
                    }
                    (None, Some(r)) => {
                        if !(1..=MAX_CASES).contains(&r.count) {
                            return fail(format!(
                                "parameter {key}: range.count = {}: must be in [1, {MAX_CASES}]",
                                r.count
                            ));
                        }
                        if !(finite(r.start) && finite(r.stop)) {
                            return fail(format!(
                                "parameter {key}: range = {{ start = {}, stop = {} }}: needs finite numbers",
                                r.start, r.stop
                            ));
                        }
                    }
                    _ => {
                        return fail(format!(
                            "parameter {key}: give exactly one of values = [...] and range = {{ start, stop, count }}"
                        ));
                    }
                }
            }
        }
        if method == Method::Sobol {
            // sobol_burley: 2¹⁶ distinct points and 256 dimensions.
            if self.case_count() > MAX_SOBOL_SAMPLES {
                return fail(format!(
                    "sampling.samples = {}: method sobol has at most {MAX_SOBOL_SAMPLES} distinct points (use random or latin_hypercube beyond)",
                    self.case_count()
                ));
            }
            if self.parameters.len() > MAX_SOBOL_DIMENSIONS {
                return fail(format!(
                    "{} parameters: method sobol takes at most {MAX_SOBOL_DIMENSIONS}",
                    self.parameters.len()
                ));
            }
        }
        let count = self.case_count();
        if count > MAX_CASES {
            return fail(format!(
                "the grid has {count} cases (the product of the parameters' value counts): at most {MAX_CASES}"
            ));
        }
        Ok(())
    }

    /// Number of cases (saturating at u64::MAX for a huge grid).
    pub fn case_count(&self) -> u64 {
        match self.sampling.samples {
            Some(n) if self.sampling.method.is_sampled() => n,
            _ => self
                .parameters
                .iter()
                .map(Parameter::grid_len)
                .fold(1u64, u64::saturating_mul),
        }
    }

    /// The seed of a sampled method (1 unless given).
    pub fn seed(&self) -> u64 {
        self.sampling.seed.unwrap_or(1)
    }
}

impl Range {
    /// Value i: start + i(stop − start)/(count − 1), the last one exactly `stop`.
    pub fn value(&self, i: u64) -> f64 {
        if self.count <= 1 {
            self.start
        } else if i + 1 >= self.count {
            self.stop
        } else {
            self.start + (self.stop - self.start) * (i as f64 / (self.count - 1) as f64)
        }
    }
}

impl Parameter {
    /// Number of grid values (0 for a sampled parameter).
    pub fn grid_len(&self) -> u64 {
        match (&self.values, self.range) {
            (Some(v), _) => v.len() as u64,
            (None, Some(r)) => r.count,
            _ => 0,
        }
    }

    /// Grid value i (i < [`Parameter::grid_len`]); for names, i itself (the index into
    /// [`Parameter::names`]).
    pub fn grid_value(&self, i: u64) -> f64 {
        match (&self.values, self.range) {
            (Some(v), _) => match &v[i as usize] {
                GridValue::Number(x) => *x,
                GridValue::Text(_) => i as f64,
            },
            (None, Some(r)) => r.value(i),
            _ => f64::NAN,
        }
    }

    /// The names of a parameter given by name (empty for numbers).
    pub fn names(&self) -> Vec<String> {
        self.values
            .iter()
            .flatten()
            .filter_map(|v| match v {
                GridValue::Text(name) => Some(name.clone()),
                GridValue::Number(_) => None,
            })
            .collect()
    }
}

fn check_distribution(key: &str, d: Distribution) -> Result<(), String> {
    let finite = |xs: &[f64]| xs.iter().all(|x| x.is_finite());
    match d {
        Distribution::Uniform([lo, hi]) if !(finite(&[lo, hi]) && lo < hi) => Err(format!(
            "parameter {key}: uniform = [{lo}, {hi}]: needs finite lo < hi"
        )),
        Distribution::LogUniform([lo, hi]) if !(finite(&[lo, hi]) && 0.0 < lo && lo < hi) => Err(
            format!("parameter {key}: log_uniform = [{lo}, {hi}]: needs 0 < lo < hi"),
        ),
        Distribution::Normal { mean, std } if !(finite(&[mean, std]) && std > 0.0) => Err(format!(
            "parameter {key}: normal = {{ mean = {mean}, std = {std} }}: needs a finite mean and std > 0"
        )),
        _ => Ok(()),
    }
}
