//! The published numbers the figures and the page compare against, each with its source, and
//! the grids of the sweeps.

// ---------------------------------------------------------------------------------------------
// Sources of the published numbers.

/// The paper, §2.1 and conclusion (1): "the critical velocity is about Ma 5.4".
pub const PAPER_CRITICAL_MACH: f64 = 5.4;
/// The paper, conclusion (2): mass loss raises the first frequency by "about 65 Hz".
pub const PAPER_MASS_LOSS_RISE_HZ: f64 = 65.0;
/// Free-free beam roots λⱼl of cosh·cos = 1 as published by Blevins, *Formulas for Natural
/// Frequency and Mode Shape* (1979), Table 8-1 (nine significant digits).
pub const BLEVINS_LAMBDA_L: [f64; 5] = [4.73004074, 7.85320462, 10.9956078, 14.1371655, 17.2787597];

/// Beal, "Dynamic stability of a flexible missile under constant and pulsating thrusts",
/// AIAA J. 3(3), 1965: a uniform free-free beam under a follower thrust flutters at
/// T l²/EI = 109.69 (modes 1 and 2 coalescing).
pub const BEAL_FOLLOWER_FLUTTER: f64 = 109.69;
/// The uniform free-free strip under first-order piston theory (stiffness only) flutters at
/// λ = 4qbl³/(βEI) = 636.5691: docs/derivations/piston_strip.py, Hermite-cubic finite elements
/// and Chebyshev collocation of y⁗ − λy′ = Ω²y agreeing to 7 digits (derived for this code,
/// not published).
pub const PISTON_STRIP_FLUTTER_LAMBDA: f64 = 636.5691;

// ---------------------------------------------------------------------------------------------
// Grids.

/// Mach step of the speed sweeps (an integer clock: Mach = k·step).
pub const SWEEP_STEP_MACH: f64 = 0.01;
/// Last Mach of the speed sweeps.
pub const SWEEP_END_MACH: f64 = 6.5;
/// Time step of the mass-loss evaluation (s).
pub const MASS_LOSS_STEP_S: f64 = 0.05;

// ---------------------------------------------------------------------------------------------
// Aerothermal heating against a measured flight (docs/validation-data-notes.md).

/// The agreement band of the flight comparison (K): 10 K, about a quarter of the
/// HIFiRE-5 ascent rise (≈ 42 K) and larger than what the digitization of a plot drawn over
/// ≈ 100 K can resolve (a line width, ≈ 1 K), so a difference beyond it is the model's.
pub const AGREEMENT_TOLERANCE_K: f64 = 10.0;

/// How the boundary layer of a run is modelled (`--boundary-layer`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LayerChoice {
    /// Quinn & Gong's transition criterion (the default).
    Transition,
    /// Laminar throughout.
    Laminar,
    /// Turbulent throughout.
    Turbulent,
}

impl LayerChoice {
    /// The `hyperbeam heating` option value.
    pub fn option(self) -> &'static str {
        match self {
            LayerChoice::Transition => "transition",
            LayerChoice::Laminar => "laminar",
            LayerChoice::Turbulent => "turbulent",
        }
    }
}

/// The inputs of one heating run (the options of `hyperbeam heating`).
#[derive(Clone, Debug, PartialEq)]
pub struct HeatingInputs {
    /// Running length x (m).
    pub x_m: f64,
    /// Inclination δ (°).
    pub inclination_deg: f64,
    /// Material name.
    pub material: &'static str,
    /// Wall thickness (m).
    pub thickness_m: f64,
    /// Emissivity.
    pub emissivity: f64,
    /// Uniform wall temperature at t = 0 (K).
    pub initial_temperature_k: f64,
    /// Boundary layer.
    pub layer: LayerChoice,
    /// Conduction nodes through the thickness; `None` for the thin skin.
    pub conduction_nodes: Option<usize>,
    /// Beyond the attached-shock limit (low supersonic Mach at 7°): the normal-shock state
    /// (`--detached-shock normal-shock`) rather than an error.
    pub normal_shock_when_detached: bool,
}

impl HeatingInputs {
    /// The `--detached-shock` option value.
    pub fn detached_shock_option(&self) -> &'static str {
        if self.normal_shock_when_detached {
            "normal-shock"
        } else {
            "error"
        }
    }

    /// The `--wall` option value.
    pub fn wall_option(&self) -> String {
        self.conduction_nodes
            .map_or_else(|| "thin-skin".into(), |n| format!("conduction:{n}"))
    }
}

/// One input changed from the nominal run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Change {
    /// Another boundary-layer model.
    Layer(LayerChoice),
    /// Another wall thickness (m).
    Thickness(f64),
    /// The thin-skin wall instead of conduction.
    ThinSkin,
    /// Another running length (m).
    RunningLength(f64),
    /// Another emissivity.
    Emissivity(f64),
}

/// A variant of the nominal run: what it changes and why.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variant {
    /// Label on the page and in the figure.
    pub label: &'static str,
    /// The change.
    pub change: Change,
}

impl Variant {
    /// The nominal inputs with this variant's change.
    pub fn apply(&self, nominal: &HeatingInputs) -> HeatingInputs {
        let mut inputs = nominal.clone();
        match self.change {
            Change::Layer(layer) => inputs.layer = layer,
            Change::Thickness(t) => inputs.thickness_m = t,
            Change::ThinSkin => inputs.conduction_nodes = None,
            Change::RunningLength(x) => inputs.x_m = x,
            Change::Emissivity(e) => inputs.emissivity = e,
        }
        inputs
    }
}

/// A measured flight: its files, nominal inputs (each with its source below) and variants.
#[derive(Debug)]
pub struct FlightHeatingCase {
    /// Name on the page.
    pub flight: &'static str,
    /// Trajectory CSV for `hyperbeam heating` (repository-relative).
    pub trajectory: &'static str,
    /// Measured surface temperature CSV (repository-relative).
    pub measured: &'static str,
    /// Subtracted from the measured file's times to put them on the trajectory's clock (s).
    pub measured_time_offset_s: f64,
    /// The nominal run.
    pub nominal: HeatingInputs,
    /// The variants of what is uncertain.
    pub variants: &'static [Variant],
    /// Times of the page's table (s from launch): the measured point nearest each.
    pub table_times_s: &'static [f64],
    /// What the page says of the case's data beyond the table of inputs.
    pub remarks: &'static str,
}

/// HIFiRE-5, front face at x = 300 mm on the 7° (minor-axis) ray (docs/validation-data-notes.md
/// §4). x = 0.300 m: pyRATT's file name `hifire_5_300mm_7degminoraxis_temps.csv`; δ = 7°: the
/// minor-axis half-angle (pyRATT `ShockList(["oblique"], [7.0])`); aluminium 6061, 0.02 m, ε = 0.8,
/// T₀ = 281.25 K, 26 conduction nodes: **pyRATT's assumptions** (`hifire_5.py`,
/// `materials_solid.py`), not from the flight report.
pub const HIFIRE5: FlightHeatingCase = FlightHeatingCase {
    flight: "HIFiRE-5",
    trajectory: "assets/flights/hifire5/trajectory.csv",
    measured: "assets/flights/hifire5/measured.csv",
    measured_time_offset_s: 0.0,
    nominal: HeatingInputs {
        x_m: 0.3,
        inclination_deg: 7.0,
        material: "aluminium-6061",
        thickness_m: 0.02,
        emissivity: 0.8,
        initial_temperature_k: 281.25,
        layer: LayerChoice::Transition,
        conduction_nodes: Some(26),
        normal_shock_when_detached: true,
    },
    variants: &[
        Variant {
            label: "laminar throughout",
            change: Change::Layer(LayerChoice::Laminar),
        },
        Variant {
            label: "turbulent throughout",
            change: Change::Layer(LayerChoice::Turbulent),
        },
        Variant {
            label: "wall 0.01 m",
            change: Change::Thickness(0.01),
        },
        Variant {
            label: "wall 0.03 m",
            change: Change::Thickness(0.03),
        },
        Variant {
            label: "thin skin (no conduction)",
            change: Change::ThinSkin,
        },
        Variant {
            // pyRATT's own HIFiRE-5 runs use x_location = 0.2 m (notes §4).
            label: "x = 0.2 m (pyRATT's runs)",
            change: Change::RunningLength(0.2),
        },
        Variant {
            // The material's own default (bare, oxidised aluminium).
            label: "ε = 0.1",
            change: Change::Emissivity(0.1),
        },
    ],
    table_times_s: &[
        5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 50.0, 100.0, 150.0, 180.0, 195.0, 205.0, 212.0,
    ],
    remarks: "The trajectory file is derived from the two digitized series (the speed file's times, the altitude \
              interpolated linearly onto them; launch from rest at t = 0 is an assumption): \
              `assets/flights/hifire5/derive_trajectory.py`.",
};

/// HIFiRE-5b, surface at x = 400 mm on the 7° ray, descent window 510–520 s from launch
/// (docs/validation-data-notes.md §2, §5.6). x = 0.400 m: the file name
/// `hifire_5b_temp_time_400.csv`; δ = 7°, aluminium 6061, 0.02 m, 26 nodes, T₀ = 368.15 K
/// uniform, transition: **pyRATT's assumptions** (`validation_cases/hifire_5b.py`); ε = 0.8 as
/// for HIFiRE-5 (pyRATT's aluminium).
pub const HIFIRE5B: FlightHeatingCase = FlightHeatingCase {
    flight: "HIFiRE-5b",
    trajectory: "assets/flights/hifire5b/trajectory_from_510s.csv",
    measured: "assets/flights/hifire5b/measured.csv",
    measured_time_offset_s: 510.0,
    nominal: HeatingInputs {
        x_m: 0.4,
        inclination_deg: 7.0,
        material: "aluminium-6061",
        thickness_m: 0.02,
        emissivity: 0.8,
        initial_temperature_k: 368.15,
        layer: LayerChoice::Transition,
        conduction_nodes: Some(26),
        normal_shock_when_detached: true,
    },
    variants: &[
        Variant {
            label: "laminar throughout",
            change: Change::Layer(LayerChoice::Laminar),
        },
        Variant {
            label: "turbulent throughout",
            change: Change::Layer(LayerChoice::Turbulent),
        },
    ],
    table_times_s: &[510.5, 512.0, 514.0, 516.0, 518.0, 519.5],
    remarks: "A second, smaller comparison: a 10 s window of the descent at Mach 7.4–7.9 (the trajectory is pyRATT's \
              processing, its altitude column of unstated origin; the times shifted by −510 s for `hyperbeam heating` by \
              `assets/flights/hifire5b/derive_trajectory.py`). The wall is already warm at 510 s and its through-wall \
              profile is unknown: the uniform initial temperature is pyRATT's assumption. Above about Mach 7 the \
              calorically perfect gas overestimates the edge and recovery temperatures (docs/model.md §6.6).",
};

/// The measured flights of the page, in page order.
pub const FLIGHT_CASES: [&FlightHeatingCase; 2] = [&HIFIRE5, &HIFIRE5B];
