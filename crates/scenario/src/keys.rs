//! Key paths into a scenario and its vehicle (`flight.burn[0].rate_kg_m_s`,
//! `vehicle.segment[2].section.wall_m`), and a scenario with values written at those keys: the
//! base scenario's text, changed, then checked by the scenario's own loader. Studies vary
//! scenarios this way, and so does the Python package's `with_values`.

use crate::{Scenario, ScenarioError};
use std::path::{Path, PathBuf};
use toml::Value;
use trajectory::InputError;

/// One step of a key path.
#[derive(Clone, Debug, PartialEq)]
enum Segment {
    /// A table key.
    Name(String),
    /// An array element (0-based).
    Index(usize),
}

/// The number type a key holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum KeyKind {
    /// A float (`accel_m_s2`).
    Float,
    /// An integer (`analysis.modes`): study values must be whole.
    Integer,
    /// Text (`model.thrust`): a study gives its values by name, and a case's value is the
    /// index of its name in [`Key::choices`].
    Text,
}

/// Which document a key lives in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Document {
    Scenario,
    Vehicle,
}

/// A resolved key: where it lives and what it holds.
#[derive(Clone, Debug)]
pub struct Key {
    /// As written in the study.
    pub text: String,
    /// Its type.
    pub kind: KeyKind,
    /// The names a text key takes (the study's values), empty for a number.
    pub choices: Vec<String>,
    document: Document,
    path: Vec<Segment>,
}

/// The vehicle file of a scenario, parsed, for vehicle keys.
struct VehicleDocument {
    path: PathBuf,
    text_doc: Value,
    full: Value,
}

/// The base scenario of a study: its text as a document, with every key's default filled in a
/// second document to resolve keys the text leaves out.
pub struct BaseScenario {
    /// The scenario file.
    pub path: PathBuf,
    /// The base scenario, loaded and validated.
    pub scenario: Scenario,
    text_doc: Value,
    full: Value,
    vehicle: Option<VehicleDocument>,
}

impl BaseScenario {
    /// Load and validate the base scenario.
    pub fn load(path: &Path) -> Result<Self, ScenarioError> {
        Self::new(Scenario::load(path)?)
    }

    /// The base of a loaded scenario (its vehicle file, if it names one, is read again).
    pub fn new(scenario: Scenario) -> Result<Self, ScenarioError> {
        let path = &scenario.path.clone();
        let text_doc: Value =
            toml::from_str(&scenario.text).map_err(|e| InputError::parse(path, e))?;
        // The parsed file serialised again: every key with its default (cannot fail for the
        // scenario's own types; said as a parse error of the file if it ever does).
        let full = Value::try_from(&scenario.file).map_err(|e| {
            InputError::parse(
                path,
                format!("the parsed scenario does not serialise back to TOML: {e}"),
            )
        })?;
        let vehicle = match &scenario.file.vehicle.file {
            Some(file) => {
                let vehicle_path = path.parent().unwrap_or(Path::new(".")).join(file);
                let text = std::fs::read_to_string(&vehicle_path).map_err(|cause| {
                    ScenarioError::Read {
                        file: vehicle_path.clone(),
                        cause,
                    }
                })?;
                let parse = |e: toml::de::Error| InputError::parse(&vehicle_path, e);
                let text_doc: Value = toml::from_str(&text).map_err(parse)?;
                let config: structure::vehicle::VehicleConfig =
                    toml::from_str(&text).map_err(parse)?;
                let full = Value::try_from(&config).map_err(|e| {
                    InputError::parse(
                        &vehicle_path,
                        format!("the parsed vehicle does not serialise back to TOML: {e}"),
                    )
                })?;
                Some(VehicleDocument {
                    path: vehicle_path,
                    text_doc,
                    full,
                })
            }
            None => None,
        };
        Ok(Self {
            path: path.to_path_buf(),
            scenario,
            text_doc,
            full,
            vehicle,
        })
    }

    /// The scenario as one text that needs no other file: the vehicle written inline
    /// (`[vehicle.inline]`) and every thermal table as `csv = """…"""`. It loads the same
    /// scenario from anywhere (a worker on another machine, say).
    pub fn self_contained_text(&self) -> Result<String, ScenarioError> {
        let mut doc = self.text_doc.clone();
        let base = self.path.parent().unwrap_or(Path::new("."));
        if let (Some(v), Value::Table(t)) = (&self.vehicle, &mut doc) {
            let mut section = toml::Table::new();
            section.insert("inline".into(), v.text_doc.clone());
            t.insert("vehicle".into(), Value::Table(section));
        }
        let stations = doc
            .get_mut("flight")
            .and_then(|f| f.get_mut("thermal"))
            .and_then(|t| t.get_mut("stations"))
            .and_then(Value::as_array_mut);
        for station in stations.into_iter().flatten() {
            if let Value::Table(table) = station {
                inline_file(table, base)?;
            }
        }
        let trajectory = doc.get_mut("flight").and_then(|f| f.get_mut("trajectory"));
        if let Some(Value::Table(table)) = trajectory {
            inline_file(table, base)?;
        }
        toml::to_string(&doc).map_err(|e| {
            InputError::parse(
                &self.path,
                format!("cannot write the self-contained scenario: {e}"),
            )
            .into()
        })
    }

    /// Resolve `key`: it must name a number in the scenario (or, after `vehicle.`, in its
    /// vehicle), written or defaulted.
    pub fn resolve(&self, key: &str) -> Result<Key, String> {
        let segments = parse_key(key)?;
        let (document, path, full) = match segments.split_first() {
            Some((Segment::Name(first), rest)) if first == "vehicle" => match &self.vehicle {
                Some(v) => (Document::Vehicle, rest.to_vec(), &v.full),
                None => {
                    let mut path = vec![
                        Segment::Name("vehicle".into()),
                        Segment::Name("inline".into()),
                    ];
                    path.extend_from_slice(rest);
                    (Document::Scenario, path, &self.full)
                }
            },
            _ => (Document::Scenario, segments.clone(), &self.full),
        };
        let value = lookup(full, &path).ok_or_else(|| {
            format!(
                "parameter {key}: no such key in the scenario {}{}",
                self.path.display(),
                match (document, &self.vehicle) {
                    (Document::Vehicle, Some(v)) => format!(" (its vehicle {})", v.path.display()),
                    _ => String::new(),
                }
            )
        })?;
        let kind = match value {
            Value::Float(_) => KeyKind::Float,
            Value::Integer(_) => KeyKind::Integer,
            Value::String(_) => KeyKind::Text,
            other => {
                return Err(format!(
                    "parameter {key}: the key holds a {}, not a number or text",
                    other.type_str()
                ));
            }
        };
        Ok(Key {
            text: key.to_string(),
            kind,
            choices: Vec::new(),
            document,
            path,
        })
    }

    /// The scenario of one case: `values` written at `keys`, loaded and validated. An error
    /// names the key and its allowed range (from the scenario's or the vehicle's checks).
    pub fn case(&self, keys: &[Key], values: &[f64]) -> Result<Scenario, CaseError> {
        let mut doc = self.text_doc.clone();
        // The vehicle file's document, only when a key of it changes (else the file stays).
        let vehicle_doc = keys
            .iter()
            .any(|k| k.document == Document::Vehicle)
            .then(|| self.vehicle.as_ref().map(|v| v.text_doc.clone()))
            .flatten();
        let mut vehicle_doc = vehicle_doc;
        for (key, &x) in keys.iter().zip(values) {
            let value = match key.kind {
                KeyKind::Float => Value::Float(x),
                KeyKind::Integer => {
                    if x.fract() != 0.0 || x.abs() > 9.0e15 {
                        return Err(CaseError::Value(format!(
                            "parameter {} = {x}: the key holds an integer",
                            key.text
                        )));
                    }
                    Value::Integer(x as i64)
                }
                KeyKind::Text => match key.choices.get(x as usize) {
                    Some(name) if x.fract() == 0.0 && x >= 0.0 => Value::String(name.clone()),
                    _ => {
                        return Err(CaseError::Value(format!(
                            "parameter {} = {x}: not the index of one of its values {:?}",
                            key.text, key.choices
                        )));
                    }
                },
            };
            match (key.document, vehicle_doc.as_mut(), &self.vehicle) {
                (Document::Vehicle, Some(target), Some(v)) => {
                    set(target, &v.full, &key.path, value)
                }
                _ => set(&mut doc, &self.full, &key.path, value),
            }
            .then_some(())
            .ok_or_else(|| {
                CaseError::Value(format!("parameter {}: cannot write the key", key.text))
            })?;
        }
        if let (Some(vehicle), Some(v)) = (vehicle_doc, &self.vehicle) {
            // The vehicle's own checks first, so their errors name the vehicle file; then the
            // modified vehicle goes inline into the case's scenario.
            let text = toml::to_string(&vehicle).map_err(|e| CaseError::Value(e.to_string()))?;
            structure::Vehicle::from_toml_str(&text, &v.path).map_err(|e| {
                CaseError::Scenario(Box::new(ScenarioError::VehicleFile {
                    file: self.path.clone(),
                    vehicle: v.path.display().to_string(),
                    cause: Box::new(e),
                }))
            })?;
            if let Value::Table(t) = &mut doc {
                let mut section = toml::Table::new();
                section.insert("inline".into(), vehicle);
                t.insert("vehicle".into(), Value::Table(section));
            }
        }
        let text = toml::to_string(&doc).map_err(|e| CaseError::Value(e.to_string()))?;
        Scenario::from_text(text, &self.path).map_err(|e| CaseError::Scenario(Box::new(e)))
    }

    /// Every file the scenario names (`file = …` anywhere in it: the vehicle, the thermal
    /// tables), resolved against its directory, in key order.
    pub fn referenced_files(&self) -> Vec<PathBuf> {
        let base = self.path.parent().unwrap_or(Path::new("."));
        let mut named = Vec::new();
        collect_files(&self.text_doc, &mut named);
        named.into_iter().map(|name| base.join(name)).collect()
    }
}

/// Why a case's scenario cannot be built.
#[derive(Debug)]
pub enum CaseError {
    /// The scenario or vehicle loader refused the values.
    Scenario(Box<ScenarioError>),
    /// A value the key cannot hold.
    Value(String),
}

impl std::fmt::Display for CaseError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CaseError::Scenario(e) => write!(f, "{e}"),
            CaseError::Value(m) => f.write_str(m),
        }
    }
}

/// `a.b[2].c` → [a, b, 2, c].
fn parse_key(key: &str) -> Result<Vec<Segment>, String> {
    let bad = || {
        format!("parameter {key}: not a key path (names joined by '.', array elements as name[i])")
    };
    let mut segments = Vec::new();
    for part in key.split('.') {
        let (name, mut rest) = match part.find('[') {
            Some(i) => (&part[..i], &part[i..]),
            None => (part, ""),
        };
        if name.is_empty()
            || !name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            return Err(bad());
        }
        segments.push(Segment::Name(name.to_string()));
        while !rest.is_empty() {
            let close = rest.find(']').ok_or_else(bad)?;
            if !rest.starts_with('[') {
                return Err(bad());
            }
            let index: usize = rest[1..close].parse().map_err(|_| bad())?;
            segments.push(Segment::Index(index));
            rest = &rest[close + 1..];
        }
    }
    Ok(segments)
}

fn child<'v>(value: &'v Value, segment: &Segment) -> Option<&'v Value> {
    match (value, segment) {
        (Value::Table(t), Segment::Name(name)) => t.get(name),
        (Value::Array(a), Segment::Index(i)) => a.get(*i),
        _ => None,
    }
}

fn lookup<'v>(value: &'v Value, path: &[Segment]) -> Option<&'v Value> {
    path.iter().try_fold(value, child)
}

/// Write `value` at `path` in `doc`; a part of the path the text leaves out is copied from
/// `full` (the same document with the defaults). False if the path is not in `full`.
fn set(doc: &mut Value, full: &Value, path: &[Segment], value: Value) -> bool {
    let Some((segment, rest)) = path.split_first() else {
        *doc = value;
        return true;
    };
    let Some(full_child) = child(full, segment) else {
        return false;
    };
    if child(doc, segment).is_none() {
        match (&mut *doc, segment) {
            (Value::Table(t), Segment::Name(name)) => {
                t.insert(name.clone(), full_child.clone());
            }
            (array, Segment::Index(_)) => *array = full.clone(),
            _ => return false,
        }
    }
    let next = match (doc, segment) {
        (Value::Table(t), Segment::Name(name)) => t.get_mut(name),
        (Value::Array(a), Segment::Index(i)) => a.get_mut(*i),
        _ => None,
    };
    next.is_some_and(|next| set(next, full_child, rest, value))
}

/// Every string under a key named `file`, in document order.
fn collect_files(value: &Value, out: &mut Vec<String>) {
    match value {
        Value::Table(t) => {
            for (k, v) in t {
                match v {
                    Value::String(s) if k == "file" => out.push(s.clone()),
                    other => collect_files(other, out),
                }
            }
        }
        Value::Array(a) => a.iter().for_each(|v| collect_files(v, out)),
        _ => {}
    }
}

/// A table's `file = "…"` (relative to `base`) replaced by `csv = "…"` holding the file's text,
/// so the scenario carries its own data (thermal tables, a measured trajectory).
fn inline_file(table: &mut toml::Table, base: &Path) -> Result<(), ScenarioError> {
    if let Some(Value::String(file)) = table.remove("file") {
        let path = base.join(&file);
        let text = std::fs::read_to_string(&path).map_err(|cause| ScenarioError::Read {
            file: path.clone(),
            cause,
        })?;
        table.insert("csv".into(), Value::String(text));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Defect guarded: a pickled scenario with a measured trajectory (`flight.trajectory.file`)
    /// that still names its file, which a remote worker does not have.
    #[test]
    fn the_self_contained_text_carries_the_measured_trajectory() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
        let dir = std::env::temp_dir().join(format!("hyperbeam-keys-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("scratch");
        let csv = "t_s,speed_m_s,altitude_m\n0,0,1000\n2,400,1500\n";
        std::fs::write(dir.join("flight.csv"), csv).expect("write");
        let vehicle = root.join("assets/vehicles/x51a.toml");
        let text = format!(
            "[vehicle]\nfile = {:?}\n[flight]\ntrajectory = {{ file = \"flight.csv\" }}\n",
            vehicle.display().to_string()
        );
        std::fs::write(dir.join("s.toml"), &text).expect("write");
        let base = BaseScenario::load(&dir.join("s.toml")).expect("loads");
        let inline = base.self_contained_text().expect("self-contained");
        std::fs::remove_dir_all(&dir).expect("clean up");
        let doc: Value = toml::from_str(&inline).expect("TOML");
        let trajectory = &doc["flight"]["trajectory"];
        assert!(trajectory.get("file").is_none(), "{inline}");
        assert_eq!(trajectory["csv"].as_str(), Some(csv));
        // It loads anywhere, the file gone.
        let moved = Scenario::from_text(inline, Path::new("/nonexistent/s.toml")).expect("loads");
        assert_eq!(moved.flight.t_end_s(), 2.0);
    }

    #[test]
    fn key_paths_parse() {
        assert_eq!(
            parse_key("flight.burn[0].rate_kg_m_s").expect("test input"),
            vec![
                Segment::Name("flight".into()),
                Segment::Name("burn".into()),
                Segment::Index(0),
                Segment::Name("rate_kg_m_s".into())
            ]
        );
        for bad in ["", "a..b", "a[x]", "a[0", "a]0[", "a b"] {
            assert!(parse_key(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn a_key_left_out_of_the_text_is_written_with_its_parents() {
        let mut doc: Value = toml::from_str("[flight]\naccel_m_s2 = 1.0\n").expect("test input");
        let full: Value =
            toml::from_str("[flight]\naccel_m_s2 = 1.0\n[analysis]\nmodes = 6\nrate = 2.0\n")
                .expect("test input");
        let path = parse_key("analysis.modes").expect("test input");
        assert!(set(&mut doc, &full, &path, Value::Integer(9)));
        assert_eq!(lookup(&doc, &path), Some(&Value::Integer(9)));
        assert_eq!(
            lookup(&doc, &parse_key("analysis.rate").expect("test input")),
            Some(&Value::Float(2.0))
        );
        assert!(!set(
            &mut doc,
            &full,
            &parse_key("analysis.nope").expect("test input"),
            Value::Integer(1)
        ));
    }
}
