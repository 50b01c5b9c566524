//! The run's events against values found independently of the time loop: the
//! K(1,1) ≤ 0 instant and static divergence against zeros located directly in t from a
//! closed-form flight, Mach milestones against v/a, and runs that show fuel burn, heating, the
//! thermal lag and the US76 atmosphere reaching the loop.
//!
//! The independent side never calls the trajectory crate or `LoadState::from_flight`: the boost
//! (docs/model.md §7) is v = 200 t m/s, v̇ = 200 m/s², fuel 250.8 − 8.4 t kg/m on region `ab`,
//! Mach = v/a, and the thermal station weights are the hat functions of Mach (stations at Ma 2
//! and 4, docs/model.md §6), optionally through the first-order lag in closed form. Only the
//! structural assembly (`StructuralModel::assemble`), which the structure crate's own tests
//! check, is shared with the run.
//!
//! The run reports the first *tracking instant* t_m = m/1000 s (tracking_rate_hz = 1000) at
//! which the condition holds, so for a zero t* of the independent function the run must say
//! t_m = the first grid point ≥ t*: t* ≤ t_m < t* + 1 ms.

mod common;

use common::root;
use hyperbeam::scenario::Scenario;
use nalgebra::DMatrix;
use std::sync::atomic::AtomicBool;
use structure::observer::{EventKind, FlightObserver, ObserverError, ResponseSample, RunEvent};
use structure::simulation::{RunStatus, RunSummary, Simulation};
use structure::{LoadState, StructuralModel};

/// Tracking interval of the boost scenario (tracking_rate_hz = 1000).
const DT_TRACK: f64 = 1e-3;
/// Output interval of the boost scenario (response_rate_hz = 1000).
const DT_OUT: f64 = 1e-3;
/// The boost's acceleration (m/s²), fuel (kg/m) and burn rate (kg/(m·s)) (docs/model.md §7).
const ACCEL: f64 = 200.0;
const FUEL0: f64 = 250.8;
const BURN: f64 = 8.4;
/// Constant speed of sound of the boost scenario (m/s).
const A_CONST: f64 = 340.0;
/// Speed of sound at Z = 20 km: 295.069 m/s, U.S. Standard Atmosphere 1976 (NOAA-S/T 76-1562),
/// Table I (geometric altitude, 20 000 m).
const A_20KM: f64 = 295.069;

/// One response sample, as much as these tests need.
struct Out {
    t_s: f64,
    speed_m_s: f64,
    mach: f64,
    thermal_weights: Vec<f64>,
}

/// Keeps the events and a copy of each response sample's flight state.
#[derive(Default)]
struct Record {
    events: Vec<RunEvent>,
    samples: Vec<Out>,
}

impl FlightObserver for Record {
    fn response(&mut self, s: &ResponseSample<'_>) -> Result<(), ObserverError> {
        self.samples.push(Out {
            t_s: s.t_s,
            speed_m_s: s.flight.speed_m_s,
            mach: s.flight.mach,
            thermal_weights: s.flight.thermal_weights.clone(),
        });
        Ok(())
    }
    fn event(&mut self, e: &RunEvent) -> Result<(), ObserverError> {
        self.events.push(e.clone());
        Ok(())
    }
}

/// The boost scenario's text with `edits` (from, to) applied, each of which must match.
fn boost_text(edits: &[(&str, &str)]) -> String {
    let mut text = std::fs::read_to_string(root().join("scenarios/x51a-boost-ma6.toml"))
        .expect("boost scenario");
    for (from, to) in edits {
        assert!(text.contains(from), "the boost scenario has no `{from}`");
        text = text.replacen(from, to, 1);
    }
    text
}

/// Loads a boost variant (paths resolve as for the committed scenario) and runs it.
fn run(edits: &[(&str, &str)]) -> (Scenario, StructuralModel, RunSummary, Record) {
    let text = boost_text(edits);
    let scenario = Scenario::from_text(text, &root().join("scenarios/x51a-boost-ma6.toml"))
        .expect("valid variant of the boost");
    let model = scenario.model(None);
    let mut record = Record::default();
    let summary = Simulation::new(&model, &scenario.flight, &scenario.file.analysis.time_loop)
        .scenario(&scenario.name, &scenario.text)
        .run(&mut record, &AtomicBool::new(false));
    assert_eq!(summary.status, RunStatus::Completed, "{:?}", summary.error);
    (scenario, model, summary, record)
}

const NO_BURN: (&str, &str) = ("[[flight.burn]]\nregion = \"ab\"\nrate_kg_m_s = 8.4\n", "");
const NO_HEATING: (&str, &str) = ("mode = \"tables\"", "mode = \"off\"");
/// Heating through a first-order lag of τ = 2 s.
const TAU: f64 = 2.0;
const LAG: (&str, &str) = (
    "mode = \"tables\"",
    "mode = \"tables\"\ntime_constant_s = 2.0",
);
const US76_20KM: (&str, &str) = (
    "speed_of_sound = \"constant\"\nspeed_of_sound_m_s = 340.0",
    "speed_of_sound = \"us76\"\naltitude_m = 20000.0",
);

/// The boost written out: speed of sound, burn on/off, heating off / unlagged / lagged τ.
#[derive(Clone, Copy)]
struct Boost {
    a_sound: f64,
    burn: bool,
    heating: Heating,
}

#[derive(Clone, Copy)]
enum Heating {
    Off,
    Unlagged,
    Lagged(f64),
}

/// Hat weights of stations Ma 2 and Ma 4 (ΔT = 0 at Ma 0, held beyond Ma 4), docs/model.md §6.
fn hat(mach: f64) -> [f64; 2] {
    if mach <= 2.0 {
        [mach / 2.0, 0.0]
    } else if mach <= 4.0 {
        [2.0 - mach / 2.0, mach / 2.0 - 1.0]
    } else {
        [0.0, 1.0]
    }
}

/// Response of ẇ = (g(t) − w)/τ, w(0) = g(0), to a target g that is linear on each piece
/// (t₀, g₀, slope), sorted: w(t) = g(t) − mτ + (w(t₀) − g₀ + mτ)·e^(−(t − t₀)/τ) on a piece.
fn lag(pieces: &[(f64, f64, f64)], tau: f64, t: f64) -> f64 {
    let mut w0 = pieces[0].1;
    for (k, &(t0, g0, m)) in pieces.iter().enumerate() {
        let t1 = pieces.get(k + 1).map_or(f64::INFINITY, |p| p.0);
        let at =
            |t: f64| g0 + m * (t - t0) - m * tau + (w0 - g0 + m * tau) * (-(t - t0) / tau).exp();
        if t <= t1 {
            return at(t);
        }
        w0 = at(t1);
    }
    unreachable!("the last piece is open-ended")
}

impl Boost {
    const BASE: Boost = Boost {
        a_sound: A_CONST,
        burn: true,
        heating: Heating::Unlagged,
    };

    fn mach(&self, t: f64) -> f64 {
        ACCEL * t / self.a_sound
    }

    fn weights(&self, t: f64) -> Vec<f64> {
        match self.heating {
            Heating::Off => Vec::new(),
            Heating::Unlagged => hat(self.mach(t)).to_vec(),
            Heating::Lagged(tau) => {
                // Mach is linear in t, so the hat targets are linear between Ma 2 and Ma 4.
                let (t2, t4) = (2.0 * self.a_sound / ACCEL, 4.0 * self.a_sound / ACCEL);
                let s = 1.0 / t2; // slope of Mach/2 in 1/s
                let w0 = [(0.0, 0.0, s), (t2, 1.0, -s), (t4, 0.0, 0.0)];
                let w1 = [(0.0, 0.0, 0.0), (t2, 0.0, s), (t4, 1.0, 0.0)];
                vec![lag(&w0, tau, t), lag(&w1, tau, t)]
            }
        }
    }

    fn load(&self, t: f64) -> LoadState {
        LoadState {
            speed_m_s: ACCEL * t,
            accel_m_s2: ACCEL,
            fuel_kg_m: vec![if self.burn {
                (FUEL0 - BURN * t).max(0.0)
            } else {
                FUEL0
            }],
            thermal_weights: self.weights(t),
            ..Default::default()
        }
    }
}

/// First zero of a function that is > 0 at t = 0: scan at 10 ms for the first t with
/// f(t) ≤ 0, then bisect to 1e-12 s. None if f stays > 0 up to `t_end`.
fn first_zero(t_end: f64, f: impl Fn(f64) -> f64) -> Option<f64> {
    assert!(f(0.0) > 0.0, "positive at t = 0");
    let steps = (t_end / 0.01).ceil() as usize;
    let mut lo = 0.0;
    for i in 1..=steps {
        let hi = (i as f64 * 0.01).min(t_end);
        if f(hi) <= 0.0 {
            let (mut a, mut b) = (lo, hi);
            while b - a > 1e-12 {
                let m = 0.5 * (a + b);
                if f(m) <= 0.0 { b = m } else { a = m }
            }
            return Some(b);
        }
        lo = hi;
    }
    None
}

fn k11(model: &StructuralModel, boost: Boost, t: f64) -> f64 {
    model.assemble(&boost.load(t)).stiffness[(0, 0)]
}

/// t* with K(1,1)(t*) = 0 from the closed-form boost.
fn k11_zero(model: &StructuralModel, boost: Boost, t_end: f64) -> f64 {
    first_zero(t_end, |t| k11(model, boost, t)).expect("K(1,1) reaches 0 in the flight")
}

/// The run's instant t_m must be the first tracking instant at or after t*, up to `slack`
/// (how far the run's flight state may shift t*): t* − slack ≤ t_m < t* + 1 ms + slack.
fn assert_first_instant_after(what: &str, t_m: f64, t_star: f64, dt: f64, slack: f64) {
    assert!(
        t_m >= t_star - slack && t_m < t_star + dt + slack,
        "{what}: run says t = {t_m} s, independent zero at t* = {t_star} s (expected in \
         [t*, t* + {dt}) ± {slack})"
    );
}

/// The slack of the constant-sound runs: the run's flight state comes from Dopri5 at
/// rtol = atol = 1e-12 with Hermite output, exact for the linear v and fuel (trajectory tests:
/// 1e-10 relative), so K(1,1) differs by ~1e-10·|K_E| and t* by ~1e-10·K_E/|dK₁₁/dt|
/// ≈ 1e-9 s; 1e-7 s is that with a margin and still 10⁴ times below one interval.
const SLACK: f64 = 1e-7;

/// Guards against the run's K(1,1) ≤ 0 event being late, early, taken from the wrong matrix
/// entry or from a flight state other than the one at its time (the event was untested):
/// it must be the first tracking instant after the zero of K(1,1) found directly in t.
/// Also Mach milestones (v/a = 1, 2, … at t = 1.7 m s) and that fuel burn and heating reach
/// the loop: without the burn the heavier vehicle's v² term brings K(1,1) = 0 earlier; without
/// heating E stays at E₀ and it comes later (or not at all before Ma 6).
#[test]
fn stiffness_critical_instant_equals_the_zero_of_k11_and_burn_and_heating_reach_the_loop() {
    let (scenario, model, summary, record) = run(&[]);
    let t_end = scenario.flight.t_end_s();
    // Ma 6 at 200 m/s² and 340 m/s: t_end = 6·340/200 = 10.2 s.
    assert!((t_end - 10.2).abs() < 1e-9, "t_end = {t_end}");
    let t_star = k11_zero(&model, Boost::BASE, t_end);
    let hit = summary
        .stiffness_critical
        .expect("K(1,1) <= 0 during the boost");
    eprintln!(
        "K(1,1) = 0: independent t* = {t_star:.6} s, run {} s",
        hit.time_s
    );
    assert_first_instant_after("K(1,1) <= 0", hit.time_s, t_star, DT_TRACK, SLACK);
    // The event carries the state at its time: Mach = 200 t/340 (1e-9: the flight's 1e-10).
    assert!((hit.mach - Boost::BASE.mach(hit.time_s)).abs() < 1e-9 * hit.mach);
    assert!((hit.speed_m_s - ACCEL * hit.time_s).abs() < 1e-9 * hit.speed_m_s);
    let events: Vec<&RunEvent> = record
        .events
        .iter()
        .filter(|e| e.kind == EventKind::StiffnessCritical)
        .collect();
    assert_eq!(events.len(), 1, "one K(1,1) <= 0 event");
    assert_eq!(events[0].t_s, hit.time_s);

    // Mach milestones: Mach m at t = m·340/200 s; emitted at the first output sample with
    // floor(Mach) = m, so within one output interval after (and the Ma 6 at the very end
    // may or may not be announced: Mach equals 6 there up to the end search's round-off).
    let milestones: Vec<&RunEvent> = record
        .events
        .iter()
        .filter(|e| e.kind == EventKind::MachMilestone)
        .collect();
    assert!(
        (5..=6).contains(&milestones.len()),
        "{} Mach milestones",
        milestones.len()
    );
    for (i, e) in milestones.iter().enumerate() {
        let m = (i + 1) as f64;
        let t_m = m * A_CONST / ACCEL;
        assert_first_instant_after(&format!("Mach {m}"), e.t_s, t_m, DT_OUT, SLACK);
        assert!(
            e.mach >= m && e.message.contains(&format!("Mach {m:.0}")),
            "{e:?}"
        );
    }

    // Burn off: more mass per length everywhere on a and b (250.8 kg/m held), so the
    // destabilising v²∫ρφφ″ grows and K(1,1) = 0 comes earlier.
    let (_, model_nb, summary_nb, _) = run(&[NO_BURN]);
    let no_burn = Boost {
        burn: false,
        ..Boost::BASE
    };
    let t_nb = k11_zero(&model_nb, no_burn, t_end);
    let hit_nb = summary_nb
        .stiffness_critical
        .expect("K(1,1) <= 0 without burn");
    assert_first_instant_after("K(1,1) <= 0, no burn", hit_nb.time_s, t_nb, DT_TRACK, SLACK);
    // Heating off: E = E₀ (α_E < 0, so heating lowers E): K(1,1) = 0 later, if at all.
    let (_, model_nh, summary_nh, _) = run(&[NO_HEATING]);
    let no_heating = Boost {
        heating: Heating::Off,
        ..Boost::BASE
    };
    let t_nh = first_zero(t_end, |t| k11(&model_nh, no_heating, t));
    match (t_nh, summary_nh.stiffness_critical) {
        (Some(t_nh), Some(hit_nh)) => assert_first_instant_after(
            "K(1,1) <= 0, no heating",
            hit_nh.time_s,
            t_nh,
            DT_TRACK,
            SLACK,
        ),
        (None, None) => {}
        (independent, run) => panic!("no heating: independent {independent:?}, run {run:?}"),
    }
    eprintln!(
        "K(1,1) = 0: boost {:.4} s, no burn {:.4} s, no heating {:?}",
        hit.time_s,
        hit_nb.time_s,
        summary_nh.stiffness_critical.map(|h| h.time_s)
    );
    // Each switch moves the instant by many tracking intervals, in the predicted direction.
    assert!(
        hit_nb.time_s < hit.time_s - 10.0 * DT_TRACK,
        "burn off must bring K(1,1) = 0 earlier: {} vs {}",
        hit_nb.time_s,
        hit.time_s
    );
    if let Some(h) = summary_nh.stiffness_critical {
        assert!(
            h.time_s > hit.time_s + 10.0 * DT_TRACK,
            "heating off must delay K(1,1) = 0: {} vs {}",
            h.time_s,
            hit.time_s
        );
    }
}

/// Whether M⁻¹K has a real eigenvalue ≤ 0, computed with nalgebra's real Schur form of the
/// similar matrix L⁻¹KL⁻ᵀ (M = LLᵀ), independently of the structure crate's eigen-solvers.
/// Returns the smallest real eigenvalue (scaled by the largest |μ|), +∞ if none is real.
fn smallest_real_undamped(m: &DMatrix<f64>, k: &DMatrix<f64>) -> f64 {
    let l = m.clone().cholesky().expect("M is SPD").l();
    let l_inv = l.try_inverse().expect("L invertible");
    let g = &l_inv * k * l_inv.transpose();
    let mu = g.complex_eigenvalues();
    let scale = mu.iter().map(|z| z.norm()).fold(0.0, f64::max);
    mu.iter()
        .filter(|z| z.im.abs() <= 1e-9 * scale)
        .map(|z| z.re / scale)
        .fold(f64::INFINITY, f64::min)
}

/// Guards against the run's divergence event (M⁻¹K with a real eigenvalue ≤ 0) being reported
/// at the wrong time or from the wrong eigenvalue: it must be the first tracking instant after
/// the first zero of det K (a real eigenvalue of M⁻¹K crossing 0; det M > 0), and just before
/// it all real eigenvalues must be > 0, just after one ≤ 0, by nalgebra's Schur form.
#[test]
fn divergence_instant_equals_the_zero_of_the_lowest_undamped_eigenvalue() {
    let (scenario, model, summary, _) = run(&[]);
    let t_end = scenario.flight.t_end_s();
    let det = |t: f64| model.assemble(&Boost::BASE.load(t)).stiffness.determinant();
    let t_star = first_zero(t_end, |t| det(t) / det(0.0)).expect("det K reaches 0");
    let hit = summary.divergence.expect("divergence during the boost");
    eprintln!(
        "divergence: independent t* = {t_star:.6} s, run {} s",
        hit.time_s
    );
    assert_first_instant_after("divergence", hit.time_s, t_star, DT_TRACK, SLACK);
    // The zero of det K is a real eigenvalue crossing 0 (not a complex pair): check both sides
    // 0.1 ms away (the eigenvalue moves by ~1e-5 of |μ|max there, far above round-off).
    let lowest = |t: f64| {
        let s = model.assemble(&Boost::BASE.load(t));
        smallest_real_undamped(&s.mass, &s.stiffness)
    };
    assert!(lowest(t_star - 1e-4) > 0.0, "{}", lowest(t_star - 1e-4));
    assert!(lowest(t_star + 1e-4) <= 0.0, "{}", lowest(t_star + 1e-4));
    // And nothing earlier: the smallest real eigenvalue stays > 0 at every 10 ms before t*.
    for i in 0..(t_star / 0.01) as usize {
        let t = i as f64 * 0.01;
        assert!(
            lowest(t) > 0.0,
            "a real eigenvalue <= 0 at t = {t} before t*"
        );
    }
    // README: divergence at 9.889 s, K(1,1) <= 0 at 9.182 s; divergence after K(1,1) <= 0.
    assert!(hit.time_s > summary.stiffness_critical.expect("K11").time_s);
}

/// Guards against the thermal lag not reaching the loop (or a wrong τ): with τ = 2 s the
/// station weights in the run's flight states follow the first-order response to the hat
/// targets, and the K(1,1) = 0 instant is the zero computed with the lagged weights, later
/// than without the lag (the hotter Ma 4 table comes in late).
#[test]
fn thermal_lag_reaches_the_loop() {
    let (scenario, model, summary, record) = run(&[LAG]);
    assert_eq!(scenario.flight.thermal_time_constant_s(), TAU);
    let t_end = scenario.flight.t_end_s();
    let lagged = Boost {
        heating: Heating::Lagged(TAU),
        ..Boost::BASE
    };
    // Weights: Dopri5 at 1e-12 with Hermite output errs ≤ h⁴/384·max|w⁗| (|w⁗| ≤ slope/τ³
    // = 0.037 s⁻⁴; the steps here are < 0.5 s): ≤ 6e-6 at the very worst, 1e-7 measured in the
    // trajectory tests at τ = 0.5 s; 1e-6 is far below the 0.1–0.6 by which the lagged
    // weights differ from the unlagged ones mid-flight.
    let mut worst: f64 = 0.0;
    let mut largest_lag: f64 = 0.0;
    for s in &record.samples {
        let want = lagged.weights(s.t_s);
        assert_eq!(s.thermal_weights.len(), 2);
        for (got, want) in s.thermal_weights.iter().zip(&want) {
            worst = worst.max((got - want).abs());
        }
        largest_lag = largest_lag.max((want[1] - Boost::BASE.weights(s.t_s)[1]).abs());
    }
    assert!(worst < 1e-6, "lagged weights off by {worst:e}");
    assert!(
        largest_lag > 0.1,
        "the lag changes the weights by {largest_lag}"
    );
    let t_star = k11_zero(&model, lagged, t_end);
    let hit = summary
        .stiffness_critical
        .expect("K(1,1) <= 0 with the lag");
    // Slack: the weights' 1e-6 moves K(1,1) by ≤ 1e-6·|∂K₁₁/∂w| and t* by ≲ 1e-5 s.
    assert_first_instant_after("K(1,1) <= 0, lagged", hit.time_s, t_star, DT_TRACK, 2e-5);
    let unlagged = k11_zero(&model, Boost::BASE, t_end);
    assert!(
        hit.time_s > unlagged + 10.0 * DT_TRACK,
        "the lag must delay K(1,1) = 0: {} vs {unlagged}",
        hit.time_s
    );
}

/// Guards against the US76 speed of sound not reaching the run (Mach, the end time, the
/// milestones and the heating scheduled on Mach): at a constant 20 km, Mach = v/a with
/// a = 295.069 m/s (Table I), so Ma 6 comes at 6a/200 s, the milestones at m·a/200 s, and the
/// station weights the structure receives are the hat functions of v/a. (The K(1,1) = 0
/// instant is no check here: past Ma 4 the weights are held, so K(1,1)(t) is that of the
/// sea-level boost, whose zero at 9.18 s lies beyond this flight's 8.85 s.)
#[test]
fn us76_atmosphere_sets_mach_in_the_run() {
    let (scenario, _, summary, record) = run(&[US76_20KM]);
    // Table I prints a = 295.069 m/s; the standard's formula √(γR*T/M₀) at 216.65 K gives
    // 295.0696 m/s, 2.0e-6 above the printed value (the implementation agrees with the formula).
    // Relative tolerance 5e-6 on Mach covers that; a γ or T off by 1e-4 is 10× outside. Times
    // t = m·a/200 carry ≤ 6·5e-6·295/200 = 4.4e-5 s; slack 5e-5 s.
    let slack = 5e-5;
    let t_end = scenario.flight.t_end_s();
    assert!(
        (t_end - 6.0 * A_20KM / ACCEL).abs() < slack,
        "t_end = {t_end}"
    );
    let high = Boost {
        a_sound: A_20KM,
        ..Boost::BASE
    };
    let mut worst_weight: f64 = 0.0;
    for s in &record.samples {
        assert!(
            (s.mach - s.speed_m_s / A_20KM).abs() <= 5e-6 * s.mach.max(1e-3),
            "t = {}: Mach {} vs v/a = {}",
            s.t_s,
            s.mach,
            s.speed_m_s / A_20KM
        );
        let want = high.weights(s.t_s);
        assert_eq!(s.thermal_weights.len(), want.len(), "one weight per shape");
        for (got, want) in s.thermal_weights.iter().zip(want) {
            worst_weight = worst_weight.max((got - want).abs());
        }
    }
    // The weights are linear in Mach with slope ≤ 1/2: 5e-6 relative in a moves them by
    // ≤ 0.5·6·5e-6 = 1.5e-5; 3e-5. With 340 m/s they would differ by up to 0.3.
    assert!(worst_weight < 3e-5, "weights off by {worst_weight:e}");
    let milestones: Vec<&RunEvent> = record
        .events
        .iter()
        .filter(|e| e.kind == EventKind::MachMilestone)
        .collect();
    assert!(
        (5..=6).contains(&milestones.len()),
        "{} milestones",
        milestones.len()
    );
    for (i, e) in milestones.iter().enumerate() {
        let m = (i + 1) as f64;
        assert_first_instant_after(
            &format!("Mach {m}"),
            e.t_s,
            m * A_20KM / ACCEL,
            DT_OUT,
            slack,
        );
    }
    assert!(
        (summary.mach_end - 6.0).abs() < 1e-9,
        "Mach at the end {}",
        summary.mach_end
    );
}
