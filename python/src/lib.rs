//! `hyperbeam_sim._native`, the compiled part of the `hyperbeam_sim` package: scenarios
//! (loaded, changed by key path, pickled self-contained), frozen-time modes and matrices on a
//! cached model, and time-domain runs returning numpy arrays; errors as `ScenarioError` /
//! `NumericalError` with the CLI's messages. Runs release the GIL and stop on Ctrl-C (docs:
//! python/README.md).

use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayMethods, ToPyArray};
use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use scenario::keys::BaseScenario;
use scenario::{FrozenState, FrozenStateInput, Spelling};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, mpsc};
use std::time::Duration;
use structure::frozen::analyze_load;
use structure::observer::{FlightObserver, ModesSample, ObserverError, ResponseSample, RunEvent};
use structure::simulation::{IntegratorKind, MAX_MODES, RunStatus, Simulation};
use structure::tracking::ModeTracker;
use structure::{BasisKind, LoadState, StructuralModel};

create_exception!(
    hyperbeam_sim,
    ScenarioError,
    PyException,
    "Bad input: the message names the file, the key and the allowed range, as the CLI's exit-2 message does."
);
create_exception!(
    hyperbeam_sim,
    NumericalError,
    PyException,
    "A numerical failure. Attributes: kind (the summary's error.kind: eigen_solve, non_finite, mass_not_positive_definite, step_size_underflow, state_norm, integrator, tracking_stopped; model_state, flight) and t_s; from a run also mach, speed_m_s, accel_m_s2, fuel_kg_m (the flight state then) and result (the RunResult up to the failure)."
);

/// `NumericalError` for `e`, with its kind and time.
fn numerical_error(py: Python<'_>, e: &structure::StructureError) -> PyErr {
    let err = NumericalError::new_err(message(e));
    let value = err.value(py);
    let set = value
        .setattr("kind", e.kind_name())
        .and_then(|()| value.setattr("t_s", e.t_s()));
    set.err().unwrap_or(err)
}

/// The error and its causes, each cause added unless the text before holds it already (the
/// CLI's `error:` line).
fn message(e: &(dyn std::error::Error + 'static)) -> String {
    let mut text = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        let c_text = c.to_string();
        if !text.contains(&c_text) {
            text.push_str(": ");
            text.push_str(&c_text);
        }
        cause = c.source();
    }
    text
}

fn scenario_error(e: &(dyn std::error::Error + 'static)) -> PyErr {
    ScenarioError::new_err(message(e))
}

/// A loaded, validated scenario (immutable; `with_values` makes a changed copy).
#[pyclass(frozen, module = "hyperbeam_sim")]
struct Scenario {
    inner: Arc<scenario::Scenario>,
}

impl Scenario {
    fn wrap(s: scenario::Scenario) -> Self {
        Self { inner: Arc::new(s) }
    }

    /// The same scenario, parsed again (scenario::Scenario is not Clone).
    fn reparse(&self) -> PyResult<scenario::Scenario> {
        scenario::Scenario::from_text(self.inner.text.clone(), &self.inner.path)
            .map_err(|e| scenario_error(&e))
    }
}

#[pymethods]
impl Scenario {
    /// Read, parse and validate a scenario file.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        scenario::Scenario::load(&path)
            .map(Self::wrap)
            .map_err(|e| scenario_error(&e))
    }

    /// Parse and validate scenario `text`; relative paths in it are resolved against
    /// `base_dir` (default: the working directory).
    #[staticmethod]
    #[pyo3(signature = (text, base_dir = None, name = "scenario"))]
    fn from_text(text: String, base_dir: Option<PathBuf>, name: &str) -> PyResult<Self> {
        let path = base_dir
            .unwrap_or_else(|| PathBuf::from("."))
            .join(format!("{name}.toml"));
        scenario::Scenario::from_text(text, &path)
            .map(Self::wrap)
            .map_err(|e| scenario_error(&e))
    }

    /// A copy with `values` ({"flight.accel_m_s2": 400.0, "vehicle.segment[2].section.wall_m":
    /// 0.05, …}) written at those keys: the key paths of study files.
    fn with_values(&self, values: BTreeMap<String, f64>) -> PyResult<Self> {
        let base = BaseScenario::new(self.reparse()?).map_err(|e| scenario_error(&e))?;
        let mut keys = Vec::with_capacity(values.len());
        for key in values.keys() {
            let resolved = base.resolve(key).map_err(|m| {
                ScenarioError::new_err(format!("{}: {m}", self.inner.path.display()))
            })?;
            keys.push(resolved);
        }
        let numbers: Vec<f64> = values.values().copied().collect();
        base.case(&keys, &numbers)
            .map(Self::wrap)
            .map_err(|e| ScenarioError::new_err(e.to_string()))
    }

    /// The scenario as one TOML text needing no other file (vehicle and tables inline).
    fn self_contained_text(&self) -> PyResult<String> {
        let base = BaseScenario::new(self.reparse()?).map_err(|e| scenario_error(&e))?;
        base.self_contained_text().map_err(|e| scenario_error(&e))
    }

    /// The file stem it was loaded from.
    #[getter]
    fn name(&self) -> String {
        self.inner.name.clone()
    }

    /// The path it was loaded from.
    #[getter]
    fn path(&self) -> PathBuf {
        self.inner.path.clone()
    }

    /// Its TOML text.
    #[getter]
    fn text(&self) -> String {
        self.inner.text.clone()
    }

    /// Elastic modes of its time-domain run (`analysis.modes`).
    #[getter]
    fn modes(&self) -> usize {
        self.inner.file.analysis.time_loop.modes
    }

    /// Flight time (s).
    #[getter]
    fn t_end_s(&self) -> f64 {
        self.inner.flight.t_end_s()
    }

    /// Pickles as self-contained data: a worker without the files rebuilds it.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.get();
        let text = this.self_contained_text()?;
        let rebuild = py
            .import("hyperbeam_sim")?
            .getattr("_scenario_from_state")?;
        let state = (text, this.inner.name.clone()).into_pyobject(py)?;
        PyTuple::new(py, [rebuild.into_any(), state.into_any()])
    }

    fn __repr__(&self) -> String {
        format!(
            "Scenario({:?}, {} modes, {:.3} s of flight)",
            self.inner.name,
            self.inner.file.analysis.time_loop.modes,
            self.inner.flight.t_end_s()
        )
    }
}

/// Rebuild a pickled scenario from its self-contained text.
#[pyfunction]
fn _scenario_from_state(text: String, name: String) -> PyResult<Scenario> {
    scenario::Scenario::from_text(text, Path::new(&format!("{name}.toml")))
        .map(Scenario::wrap)
        .map_err(|e| scenario_error(&e))
}

/// A structural model (vehicle + basis + thermal profiles), built once: `modes` and
/// `matrices` at many states reuse it.
#[pyclass(frozen, module = "hyperbeam_sim")]
struct Model {
    model: StructuralModel,
    /// The scenario's flight, for thermal weights at a Mach.
    scenario: Option<Arc<scenario::Scenario>>,
}

fn basis_kind(basis: Option<&str>) -> PyResult<Option<BasisKind>> {
    match basis {
        None => Ok(None),
        Some("paper") => Ok(Some(BasisKind::Paper)),
        Some("with_rigid_modes") => Ok(Some(BasisKind::WithRigidModes)),
        Some(other) => Err(ScenarioError::new_err(format!(
            "basis = {other:?}: must be \"paper\" or \"with_rigid_modes\""
        ))),
    }
}

/// Python's six frozen-state keywords as the input the CLI's options become too (at sea level:
/// `modes()` and `matrices()` take no altitude).
fn keywords(
    mach: Option<f64>,
    speed_m_s: Option<f64>,
    accel_m_s2: f64,
    fuel_kg_m: Option<f64>,
    thermal_mach: Option<f64>,
    speed_of_sound_m_s: f64,
) -> FrozenStateInput {
    FrozenStateInput {
        mach,
        speed_m_s,
        accel_m_s2,
        fuel_kg_m,
        thermal_mach,
        speed_of_sound_m_s,
        ..FrozenStateInput::default()
    }
}

/// What a model is built from: a scenario, a vehicle file, or the default vehicle.
enum Source {
    Scenario(Arc<scenario::Scenario>),
    Vehicle(PathBuf),
    Default,
}

impl Source {
    /// A `Scenario`, a vehicle file's path (str or os.PathLike), or None.
    fn of(object: Option<&Bound<'_, PyAny>>) -> PyResult<Self> {
        let Some(object) = object.filter(|o| !o.is_none()) else {
            return Ok(Self::Default);
        };
        if let Ok(scenario) = object.cast::<Scenario>() {
            return Ok(Self::Scenario(scenario.get().inner.clone()));
        }
        let path: PathBuf = object.extract().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(
                "expected a Scenario, a vehicle file's path or None (the default vehicle)",
            )
        })?;
        Ok(Self::Vehicle(path))
    }

    /// The cache's key of this source.
    fn key(&self) -> String {
        match self {
            Self::Scenario(s) => format!("scenario@{:p}", Arc::as_ptr(s)),
            Self::Vehicle(path) => format!("vehicle:{}", path.display()),
            Self::Default => "default".into(),
        }
    }
}

impl Model {
    fn build(source: &Source, modes: Option<usize>, basis: Option<&str>) -> PyResult<Self> {
        let kind = basis_kind(basis)?;
        let default = || {
            (
                structure::ModelConfig::default(),
                Vec::new(),
                6,
                None::<Arc<scenario::Scenario>>,
            )
        };
        let (vehicle, (mut config, profiles, default_modes, inner)) = match source {
            Source::Scenario(s) => (
                s.vehicle.clone(),
                (
                    s.file.model.clone(),
                    s.temperature_profiles(),
                    s.file.analysis.time_loop.modes,
                    Some(s.clone()),
                ),
            ),
            Source::Vehicle(path) => (
                structure::Vehicle::from_file(path).map_err(|e| scenario_error(&e))?,
                default(),
            ),
            Source::Default => (structure::Vehicle::x51a(), default()),
        };
        if let Some(kind) = kind {
            config.basis = kind;
        }
        let modes = modes.unwrap_or(default_modes);
        if !(1..=MAX_MODES).contains(&modes) {
            return Err(ScenarioError::new_err(format!(
                "modes = {modes}: must be an integer in 1..={MAX_MODES}"
            )));
        }
        Ok(Self {
            model: StructuralModel::new(&vehicle, config.switches(), modes, profiles),
            scenario: inner,
        })
    }

    /// The load of a frozen state on this model: `state` checked by the one constructor the
    /// CLI's `modes` and `sweep` use too, its messages naming Python's keywords.
    fn load(&self, state: &FrozenStateInput) -> PyResult<LoadState> {
        if self.model.has_aerodynamics() {
            // The frozen state here has no altitude, so no free-stream density.
            return Err(ScenarioError::new_err(
                "aerodynamics = \"piston_theory\": a frozen state needs the altitude of its free stream, which modes() and matrices() do not take; use `hyperbeam modes --altitude-m H` (run() flies the scenario's altitude)",
            ));
        }
        FrozenState::new(state, Spelling::Keyword)
            .and_then(|state| state.load(&self.model, self.scenario.as_deref()))
            .map_err(|e| scenario_error(&e))
    }

    /// Frozen-time modes at `state`: a dict of numpy arrays by tracked mode.
    fn modes_at<'py>(
        &self,
        py: Python<'py>,
        state: &FrozenStateInput,
    ) -> PyResult<Bound<'py, PyDict>> {
        let load = self.load(state)?;
        let frozen = py
            .detach(|| analyze_load(&self.model, &load, 0.0))
            .map_err(|e| numerical_error(py, &e))?;
        let tracked = ModeTracker::new().track(&frozen, self.model.basis().rigid_count());
        let out = PyDict::new(py);
        let column = |f: fn(&structure::tracking::TrackedMode) -> f64| {
            tracked.iter().map(f).collect::<Vec<f64>>()
        };
        out.set_item(
            "mode",
            tracked
                .iter()
                .map(|m| m.mode as i64)
                .collect::<Vec<_>>()
                .into_pyarray(py),
        )?;
        out.set_item(
            "kind",
            tracked
                .iter()
                .map(|m| match m.kind {
                    structure::modal::ModeKind::Elastic => "elastic",
                    structure::modal::ModeKind::Rigid => "rigid",
                })
                .collect::<Vec<_>>(),
        )?;
        out.set_item("diagonal_hz", column(|m| m.diagonal_hz).into_pyarray(py))?;
        out.set_item("undamped_hz", column(|m| m.undamped_hz).into_pyarray(py))?;
        out.set_item("frequency_hz", column(|m| m.frequency_hz).into_pyarray(py))?;
        out.set_item(
            "growth_rate_1_s",
            column(|m| m.growth_rate_1_s).into_pyarray(py),
        )?;
        out.set_item(
            "damping_ratio",
            column(|m| m.damping_ratio).into_pyarray(py),
        )?;
        out.set_item("k_diagonal", frozen.k_diagonal.clone().into_pyarray(py))?;
        out.set_item("m_diagonal", frozen.m_diagonal.clone().into_pyarray(py))?;
        out.set_item("divergent", frozen.is_divergent())?;
        out.set_item("speed_m_s", load.speed_m_s)?;
        Ok(out)
    }

    /// M, C, K at `state`.
    fn matrices_at<'py>(
        &self,
        py: Python<'py>,
        state: &FrozenStateInput,
    ) -> PyResult<Matrices<'py>> {
        let m = self.model.assemble(&self.load(state)?);
        Ok((
            m.mass.to_pyarray(py),
            m.damping.to_pyarray(py),
            m.stiffness.to_pyarray(py),
        ))
    }
}

#[pymethods]
impl Model {
    /// The model of a scenario (its vehicle, model switches, heating profiles and
    /// `analysis.modes`), of a vehicle file, or of the default vehicle (None); `modes` and
    /// `basis` ("paper", "with_rigid_modes") override.
    #[new]
    #[pyo3(signature = (scenario_or_vehicle = None, modes = None, basis = None))]
    fn new(
        scenario_or_vehicle: Option<&Bound<'_, PyAny>>,
        modes: Option<usize>,
        basis: Option<&str>,
    ) -> PyResult<Self> {
        Self::build(&Source::of(scenario_or_vehicle)?, modes, basis)
    }

    /// Frozen-time modes at one flight state: a dict of numpy arrays by tracked mode.
    // The default speed of sound is `trajectory::DEFAULT_SPEED_OF_SOUND_M_S` written out: pyo3
    // shows a default in the signature (`inspect.signature`, `help`) only when it is a literal,
    // and `...` for a constant. The Python tests hold every such default to the CLI's.
    #[pyo3(signature = (mach = None, speed_m_s = None, accel_m_s2 = 0.0, fuel_kg_m = None, thermal_mach = None, speed_of_sound_m_s = 340.0))]
    fn modes<'py>(
        slf: &Bound<'py, Self>,
        mach: Option<f64>,
        speed_m_s: Option<f64>,
        accel_m_s2: f64,
        fuel_kg_m: Option<f64>,
        thermal_mach: Option<f64>,
        speed_of_sound_m_s: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        let state = keywords(
            mach,
            speed_m_s,
            accel_m_s2,
            fuel_kg_m,
            thermal_mach,
            speed_of_sound_m_s,
        );
        slf.get().modes_at(slf.py(), &state)
    }

    /// M, C, K (numpy arrays, n×n) at one flight state.
    #[pyo3(signature = (mach = None, speed_m_s = None, accel_m_s2 = 0.0, fuel_kg_m = None, thermal_mach = None, speed_of_sound_m_s = 340.0))]
    fn matrices<'py>(
        slf: &Bound<'py, Self>,
        mach: Option<f64>,
        speed_m_s: Option<f64>,
        accel_m_s2: f64,
        fuel_kg_m: Option<f64>,
        thermal_mach: Option<f64>,
        speed_of_sound_m_s: f64,
    ) -> PyResult<Matrices<'py>> {
        let state = keywords(
            mach,
            speed_m_s,
            accel_m_s2,
            fuel_kg_m,
            thermal_mach,
            speed_of_sound_m_s,
        );
        slf.get().matrices_at(slf.py(), &state)
    }

    /// Basis functions (rigid + elastic).
    #[getter]
    fn dof(&self) -> usize {
        self.model.dof()
    }
}

/// M, C, K as numpy arrays.
type Matrices<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
);

/// A cached model's key (its source, modes, basis) and the model.
type CachedModel = (String, Option<usize>, Option<String>, Py<Model>);

/// The models built by the module-level `modes` and `matrices`, by (source, modes, basis).
static MODELS: Mutex<Vec<CachedModel>> = Mutex::new(Vec::new());
const CACHED_MODELS: usize = 8;

/// The cached model of a scenario, a vehicle file or the default vehicle (None), `modes` and
/// `basis` overriding: the module-level `modes` and `matrices` (python/hyperbeam_sim/) call its
/// methods, so a sweep from Python builds each model once.
#[pyfunction]
#[pyo3(signature = (scenario_or_vehicle = None, modes = None, basis = None))]
fn _cached_model(
    py: Python<'_>,
    scenario_or_vehicle: Option<&Bound<'_, PyAny>>,
    modes: Option<usize>,
    basis: Option<&str>,
) -> PyResult<Py<Model>> {
    let source = Source::of(scenario_or_vehicle)?;
    let (key, basis_key) = (source.key(), basis.map(str::to_string));
    let mut cache = MODELS
        .lock()
        .unwrap_or_else(std::sync::PoisonError::into_inner);
    if let Some((.., model)) = cache
        .iter()
        .find(|(s, m, b, _)| *s == key && *m == modes && *b == basis_key)
    {
        return Ok(model.clone_ref(py));
    }
    // A scenario's model keeps its data alive: its address is not reused while cached.
    let model = Py::new(py, Model::build(&source, modes, basis)?)?;
    if cache.len() >= CACHED_MODELS {
        cache.remove(0);
    }
    cache.push((key, modes, basis_key, model.clone_ref(py)));
    Ok(model)
}

/// What a run keeps: every `every`-th response sample and tracking instant, and the events.
#[derive(Default)]
struct Collector {
    every: u64,
    t: Vec<f64>,
    g: Vec<f64>,
    worst: Vec<f64>,
    mach: Vec<f64>,
    modes_t: Vec<f64>,
    frequency_hz: Vec<Vec<f64>>,
    growth_rate: Vec<Vec<f64>>,
    events: Vec<RunEvent>,
}

impl FlightObserver for Collector {
    fn response(&mut self, s: &ResponseSample<'_>) -> Result<(), ObserverError> {
        if s.index.is_multiple_of(self.every) {
            self.t.push(s.t_s);
            self.g.push(s.log_growth);
            self.worst.push(s.worst_case_log_growth.unwrap_or(f64::NAN));
            self.mach.push(s.flight.mach);
        }
        Ok(())
    }
    fn modes(&mut self, s: &ModesSample<'_>) -> Result<(), ObserverError> {
        if s.index.is_multiple_of(self.every) {
            self.modes_t.push(s.t_s);
            self.frequency_hz
                .push(s.modes.iter().map(|m| m.frequency_hz).collect());
            self.growth_rate
                .push(s.modes.iter().map(|m| m.growth_rate_1_s).collect());
        }
        Ok(())
    }
    fn event(&mut self, e: &RunEvent) -> Result<(), ObserverError> {
        self.events.push(e.clone());
        Ok(())
    }
}

/// A run's summary (the keys of `summary.json`) and its samples as numpy arrays.
#[pyclass(frozen, module = "hyperbeam_sim")]
struct RunResult {
    /// summary.json's run keys (status, final_log_growth, onset, worst_case, …).
    #[pyo3(get)]
    summary: Py<PyAny>,
    /// Output times (s).
    #[pyo3(get)]
    t: Py<PyAny>,
    /// g(t) = ln ‖z(t)‖/‖z(0)‖.
    #[pyo3(get)]
    g: Py<PyAny>,
    /// G(t) = ln σ_max Φ(t, 0) (None when analysis.worst_case is off).
    #[pyo3(get, name = "G")]
    worst: Py<PyAny>,
    /// Mach at each output time.
    #[pyo3(get)]
    mach: Py<PyAny>,
    /// Tracking instants (s).
    #[pyo3(get)]
    modes_t: Py<PyAny>,
    /// ω/2π of each tracked mode (instants × modes, Hz).
    #[pyo3(get)]
    frequency_hz: Py<PyAny>,
    /// σ of each tracked mode (instants × modes, 1/s).
    #[pyo3(get)]
    growth_rate_1_s: Py<PyAny>,
    /// The events: dicts with t_s, mach, speed_m_s, kind, message.
    #[pyo3(get)]
    events: Py<PyAny>,
}

#[pymethods]
impl RunResult {
    fn __repr__(&self, py: Python<'_>) -> String {
        let summary = self.summary.bind(py);
        let get = |k: &str| {
            summary
                .get_item(k)
                .map(|v| v.to_string())
                .unwrap_or_default()
        };
        format!(
            "RunResult(status={}, final_log_growth={})",
            get("status"),
            get("final_log_growth")
        )
    }
}

fn matrix<'py>(py: Python<'py>, rows: &[Vec<f64>]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let columns = rows.first().map_or(0, Vec::len);
    let flat: Vec<f64> = rows
        .iter()
        .flat_map(|r| {
            r.iter()
                .copied()
                .chain(std::iter::repeat(f64::NAN))
                .take(columns)
        })
        .collect();
    flat.into_pyarray(py).reshape([rows.len(), columns])
}

/// Run `scenario` in the time domain (no recordings); `until_s` ends the flight early,
/// `integrator` ("fast", "magnus", "reference") overrides the scenario's, `every` keeps every
/// k-th sample. The GIL is released; Ctrl-C stops the run and raises KeyboardInterrupt.
/// A numerical failure raises NumericalError (its .result holds the run up to then).
#[pyfunction]
#[pyo3(signature = (scenario, *, until_s = None, integrator = None, every = 1))]
fn run(
    py: Python<'_>,
    scenario: PyRef<'_, Scenario>,
    until_s: Option<f64>,
    integrator: Option<&str>,
    every: u64,
) -> PyResult<RunResult> {
    let inner = scenario.inner.clone();
    let mut config = inner.file.analysis.time_loop.clone();
    if let Some(name) = integrator {
        config.integrator = match name {
            "fast" => IntegratorKind::Fast,
            "magnus" => IntegratorKind::Magnus,
            "reference" => IntegratorKind::Reference,
            other => {
                return Err(ScenarioError::new_err(format!(
                    "integrator = {other:?}: must be \"fast\", \"magnus\" or \"reference\""
                )));
            }
        };
    }
    if every == 0 {
        return Err(ScenarioError::new_err("every = 0: must be an integer >= 1"));
    }
    let mut flight = inner.flight.clone();
    if let Some(t) = until_s {
        if !(t.is_finite() && t > 0.0) {
            return Err(ScenarioError::new_err(format!(
                "until_s = {}: must be a number > 0",
                trajectory::compact(t)
            )));
        }
        if t < flight.t_end_s() {
            flight = flight.with_end_s(t);
        }
    }
    // The CLI's testing hook (HYPERBEAM_INJECT_FAULT=<kind>@<t_s>), for the failure paths.
    let fault = match std::env::var(structure::InjectedFault::VARIABLE) {
        Ok(text) => Some(text.parse::<structure::InjectedFault>().map_err(|e| {
            ScenarioError::new_err(format!("{}: {e}", structure::InjectedFault::VARIABLE))
        })?),
        Err(_) => None,
    };
    let cancel = Arc::new(AtomicBool::new(false));
    let (sender, receiver) = mpsc::channel();
    // Behind a mutex, so the GIL-free wait may borrow it (a Receiver is not Sync).
    let receiver = Mutex::new(receiver);
    let worker = {
        let cancel = cancel.clone();
        std::thread::spawn(move || {
            let model = inner.model(Some(config.modes));
            let mut collector = Collector {
                every,
                ..Collector::default()
            };
            let summary = Simulation::new(&model, &flight, &config)
                .scenario(&inner.name, &inner.text)
                .fault(fault)
                .run(&mut collector, &cancel);
            let state = flight.integrator().state_at(summary.t_end_s).ok();
            sender.send((summary, collector, state)).ok();
        })
    };
    // Wait with the GIL released, taking it back every 50 ms to see a Ctrl-C.
    let (summary, collector, state) = loop {
        let wait = || {
            receiver
                .lock()
                .unwrap_or_else(std::sync::PoisonError::into_inner)
                .recv_timeout(Duration::from_millis(50))
        };
        match py.detach(wait) {
            Ok(done) => break done,
            Err(mpsc::RecvTimeoutError::Timeout) => {
                if let Err(interrupt) = py.check_signals() {
                    cancel.store(true, Ordering::SeqCst);
                    py.detach(|| worker.join()).ok();
                    return Err(interrupt);
                }
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                return Err(PyException::new_err(
                    "the run's thread ended without a result (a bug)",
                ));
            }
        }
    };
    worker.join().ok();
    let json = py.import("json")?;
    let summary_text =
        serde_json::to_string(&summary).map_err(|e| PyException::new_err(e.to_string()))?;
    let events = PyList::empty(py);
    for e in &collector.events {
        let d = PyDict::new(py);
        d.set_item("t_s", e.t_s)?;
        d.set_item("mach", e.mach)?;
        d.set_item("speed_m_s", e.speed_m_s)?;
        d.set_item(
            "kind",
            serde_json::to_value(e.kind)
                .ok()
                .and_then(|v| v.as_str().map(str::to_string)),
        )?;
        d.set_item("message", &e.message)?;
        events.append(d)?;
    }
    let worst_case = summary.worst_case.is_some();
    let result = RunResult {
        summary: json.call_method1("loads", (summary_text,))?.unbind(),
        t: PyArray1::from_vec(py, collector.t).into_any().unbind(),
        g: PyArray1::from_vec(py, collector.g).into_any().unbind(),
        worst: if worst_case {
            PyArray1::from_vec(py, collector.worst).into_any().unbind()
        } else {
            py.None()
        },
        mach: PyArray1::from_vec(py, collector.mach).into_any().unbind(),
        modes_t: PyArray1::from_vec(py, collector.modes_t)
            .into_any()
            .unbind(),
        frequency_hz: matrix(py, &collector.frequency_hz)?.into_any().unbind(),
        growth_rate_1_s: matrix(py, &collector.growth_rate)?.into_any().unbind(),
        events: events.into_any().unbind(),
    };
    match summary.status {
        RunStatus::Completed => Ok(result),
        RunStatus::Interrupted => Err(pyo3::exceptions::PyKeyboardInterrupt::new_err(
            "run interrupted",
        )),
        RunStatus::Failed => {
            let error = summary.error.as_ref();
            let err = NumericalError::new_err(error.map_or(String::new(), |e| e.message.clone()));
            let value = err.value(py);
            value.setattr("kind", error.map(|e| e.kind))?;
            value.setattr("t_s", summary.t_end_s)?;
            value.setattr("mach", summary.mach_end)?;
            value.setattr("speed_m_s", state.as_ref().map(|f| f.speed_m_s))?;
            value.setattr("accel_m_s2", state.as_ref().map(|f| f.accel_m_s2))?;
            value.setattr("fuel_kg_m", state.map(|f| f.fuel_kg_m))?;
            value.setattr("result", Py::new(py, result)?)?;
            Err(err)
        }
    }
}

/// The compiled part of `hyperbeam_sim`; the package (python/hyperbeam_sim/) re-exports it and
/// adds the module-level `modes` and `matrices`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("ScenarioError", m.py().get_type::<ScenarioError>())?;
    m.add("NumericalError", m.py().get_type::<NumericalError>())?;
    m.add_class::<Scenario>()?;
    m.add_class::<Model>()?;
    m.add_class::<RunResult>()?;
    m.add(
        "DEFAULT_SPEED_OF_SOUND_M_S",
        trajectory::DEFAULT_SPEED_OF_SOUND_M_S,
    )?;
    m.add_function(wrap_pyfunction!(_cached_model, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(_scenario_from_state, m)?)?;
    Ok(())
}
