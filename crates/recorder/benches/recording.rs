//! Cost of the recorders alone, without the simulator: a synthetic flight shaped like the
//! `x51a-boost-ma6` boost (10.2 s, output and tracking at 1 kHz, 6 modes, 101 temperature
//! stations, one fuel region, two thermal weights) drives each recorder at its default rates.
//!
//! `cargo bench -p recorder --bench recording -- [RUNS] [SECONDS] [mcap|rerun|both|all]`
//! (default 5 runs of 10.2 s, all). Prints, per recorder, the median over the runs of the wall
//! time, the CPU time of the calling thread and of the whole process (every thread, the
//! recorders' own included), minus the same for generating the samples alone; and the file
//! sizes. Not a criterion bench (no statistics, no extra dependency): a quick, repeatable
//! measurement for a 2-core machine that is noisy anyway.

use nalgebra::DVector;
use recorder::{McapRecorder, RecordingOptions, RerunRecorder};
use std::path::Path;
use std::time::Instant;
use structure::basis::{Basis, BasisKind};
use structure::modal::{C64, ModeKind};
use structure::observer::{
    EventKind, Fanout, FlightObserver, ModesSample, ResponseSample, RunContext, RunEvent,
};
use structure::simulation::{AnalysisConfig, RunSummary};
use structure::tracking::TrackedMode;
use structure::vehicle::Vehicle;
use trajectory::FlightState;

const RATE_HZ: f64 = 1000.0;
const MODES: usize = 6;
const STATIONS: usize = 101;
const LENGTH_M: f64 = 8.0;

struct Flight {
    t_end_s: f64,
    basis: Basis,
    vehicle: Vehicle,
    fuel_regions: Vec<String>,
    temperature_x_m: Vec<f64>,
}

/// Buffers reused from sample to sample, as the simulation does: only the recorders allocate.
struct Scratch {
    state: FlightState,
    q: Vec<f64>,
    q_dot: Vec<f64>,
    temperature_k: Vec<f64>,
    modes: Vec<TrackedMode>,
    k_diagonal: Vec<f64>,
    m_diagonal: Vec<f64>,
}

fn frequency_hz(m: usize, t_s: f64) -> f64 {
    142.017_418_316 * (m * m) as f64 * (1.0 - 0.031_7 * t_s) + 0.123_456_789 * m as f64
}

impl Scratch {
    fn new() -> Self {
        Self {
            state: FlightState {
                t_s: 0.0,
                speed_m_s: 0.0,
                accel_m_s2: 200.0,
                mach: 0.0,
                altitude_m: 0.0,
                distance_m: 0.0,
                speed_of_sound_m_s: 340.0,
                fuel_kg_m: vec![250.8],
                thermal_weights: vec![0.0, 0.0],
                walls: Vec::new(),
            },
            q: vec![0.0; MODES],
            q_dot: vec![0.0; MODES],
            temperature_k: vec![0.0; STATIONS],
            modes: (1..=MODES)
                .map(|m| TrackedMode {
                    mode: m,
                    kind: ModeKind::Elastic,
                    diagonal_hz: 0.0,
                    undamped_hz: 0.0,
                    frequency_hz: 0.0,
                    growth_rate_1_s: 0.0,
                    damping_ratio: 0.0,
                    match_quality: 1.0,
                    shape: DVector::from_element(MODES, C64::new(0.0, 0.0)),
                })
                .collect(),
            k_diagonal: vec![0.0; MODES],
            m_diagonal: (1..=MODES).map(|j| 3000.0 + 0.1 * j as f64 / 3.0).collect(),
        }
    }

    /// Full-precision values (17 significant digits), like the simulation's.
    fn fill_response(&mut self, t_s: f64) {
        let s = &mut self.state;
        s.t_s = t_s;
        s.speed_m_s = 200.0 * t_s;
        s.mach = s.speed_m_s / 340.0;
        s.altitude_m = 3.0 * t_s * t_s / 7.0;
        s.distance_m = 100.0 * t_s * t_s;
        s.fuel_kg_m[0] = (250.8 - 8.4 * t_s).max(0.0);
        s.thermal_weights[0] = (s.mach / 2.0).min(1.0) / 3.0;
        s.thermal_weights[1] = (s.mach / 4.0).min(1.0) / 7.0;
        for j in 0..MODES {
            let w = 2.0 * std::f64::consts::PI * frequency_hz(j + 1, t_s);
            self.q[j] = (w * t_s + 0.3).cos() / (j + 1) as f64 / 1.7;
            self.q_dot[j] = -w * (w * t_s + 0.3).sin() / (j + 1) as f64 / 1.7;
        }
        for (i, t) in self.temperature_k.iter_mut().enumerate() {
            *t = 293.15 + 100.0 * s.mach * (0.2 + i as f64 / 137.0);
        }
    }

    fn fill_modes(&mut self, t_s: f64) {
        for (j, mode) in self.modes.iter_mut().enumerate() {
            let m = j + 1;
            let f = frequency_hz(m, t_s);
            mode.frequency_hz = f;
            mode.diagonal_hz = 1.028_3 * f;
            mode.undamped_hz = 0.999_7 * f + 1e-7;
            mode.growth_rate_1_s = 1.7e-3 * (m as f64 * t_s).sin() / 3.0;
            mode.damping_ratio = -mode.growth_rate_1_s / (2.0 * std::f64::consts::PI * f);
            mode.match_quality = 1.0 - 1e-5 * t_s / 3.0;
            for (i, c) in mode.shape.iter_mut().enumerate() {
                let a = if i == j { 1.0 } else { 0.1 / (1.0 + i as f64) };
                *c = C64::new(a * (0.3 * t_s).cos(), a * (0.3 * t_s).sin());
            }
        }
        for (j, k) in self.k_diagonal.iter_mut().enumerate() {
            *k = 3.356e8 * ((j + 1) * (j + 1)) as f64 * (1.0 - 0.09 * t_s) / 3.0;
        }
    }
}

impl Flight {
    fn new(t_end_s: f64) -> Self {
        let vehicle = Vehicle::x51a();
        Self {
            t_end_s,
            basis: Basis::new(BasisKind::Paper, MODES, LENGTH_M),
            vehicle,
            fuel_regions: vec!["ab".to_owned()],
            temperature_x_m: (0..STATIONS)
                .map(|i| LENGTH_M * i as f64 / (STATIONS - 1) as f64)
                .collect(),
        }
    }

    fn samples(&self) -> u64 {
        (self.t_end_s * RATE_HZ).round() as u64 + 1
    }

    /// What the loop calls, in order: per index the tracking instant, then the output sample.
    fn drive(&self, observer: &mut dyn FlightObserver) {
        let context = RunContext {
            scenario_name: "bench",
            scenario_toml: "name = \"bench\"\n",
            vehicle: &self.vehicle,
            basis: &self.basis,
            fuel_regions: &self.fuel_regions,
            temperature_x_m: &self.temperature_x_m,
            t_end_s: self.t_end_s,
            response_rate_hz: RATE_HZ,
            tracking_rate_hz: RATE_HZ,
            worst_case: true,
            flight: None,
        };
        observer.start(&context).expect("start");
        let mut scratch = Scratch::new();
        for index in 0..self.samples() {
            let t_s = index as f64 / RATE_HZ;
            if index % 1000 == 500 {
                observer
                    .event(&RunEvent {
                        t_s,
                        mach: scratch.state.mach,
                        speed_m_s: scratch.state.speed_m_s,
                        kind: EventKind::MachMilestone,
                        message: format!("Mach {}", index / 1000),
                    })
                    .expect("event");
            }
            scratch.fill_response(t_s);
            scratch.fill_modes(t_s);
            observer
                .modes(&ModesSample {
                    t_s,
                    index,
                    flight: &scratch.state,
                    modes: &scratch.modes,
                    k_diagonal: &scratch.k_diagonal,
                    m_diagonal: &scratch.m_diagonal,
                    frozen_log_growth: 0.0,
                })
                .expect("modes");
            observer
                .response(&ResponseSample {
                    t_s,
                    index,
                    flight: &scratch.state,
                    q: &scratch.q,
                    q_dot: &scratch.q_dot,
                    log_growth: 0.75 * t_s / 1.1,
                    growth_rate_1_s: 0.75 / 1.1,
                    worst_case_log_growth: Some(0.8 * t_s),
                    temperature_k: &scratch.temperature_k,
                    loads: Default::default(),
                })
                .expect("response");
        }
        observer
            .finish(&RunSummary::new(&AnalysisConfig::default(), self.t_end_s))
            .expect("finish");
    }
}

struct Nothing;
impl FlightObserver for Nothing {}

/// CPU time (s) of the calling thread (ns resolution, from schedstat).
fn thread_cpu_s() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(f64::NAN, |ns| ns * 1e-9)
}

/// CPU time (s) of the whole process, user + system, every thread, exited ones included
/// (clock-tick resolution, usually 10 ms).
fn process_cpu_s() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return f64::NAN;
    };
    // Fields after the command name (which is in parentheses and may hold spaces).
    let Some(rest) = stat.rsplit_once(')').map(|(_, rest)| rest) else {
        return f64::NAN;
    };
    let fields: Vec<&str> = rest.split_whitespace().collect();
    // utime and stime are fields 14 and 15 of the line, 12 and 13 of `rest` (0-based, after
    // the state field at 0).
    let ticks = |i: usize| fields.get(i).and_then(|f| f.parse::<f64>().ok());
    match (ticks(11), ticks(12)) {
        (Some(u), Some(s)) => (u + s) / 100.0,
        _ => f64::NAN,
    }
}

#[derive(Clone, Copy, Default)]
struct Cost {
    wall_s: f64,
    thread_cpu_s: f64,
    process_cpu_s: f64,
}

fn measure(mut f: impl FnMut()) -> Cost {
    let (wall, thread, process) = (Instant::now(), thread_cpu_s(), process_cpu_s());
    f();
    Cost {
        wall_s: wall.elapsed().as_secs_f64(),
        thread_cpu_s: thread_cpu_s() - thread,
        process_cpu_s: process_cpu_s() - process,
    }
}

fn median(mut values: Vec<f64>) -> f64 {
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}

fn summarise(name: &str, costs: &[Cost], baseline: Cost, seconds: f64) -> Cost {
    let m = Cost {
        wall_s: median(costs.iter().map(|c| c.wall_s).collect()),
        thread_cpu_s: median(costs.iter().map(|c| c.thread_cpu_s).collect()),
        process_cpu_s: median(costs.iter().map(|c| c.process_cpu_s).collect()),
    };
    let min_wall = costs.iter().map(|c| c.wall_s).fold(f64::INFINITY, f64::min);
    println!(
        "{name:>8}: wall {:6.3} s (min {:6.3}), calling-thread CPU {:6.3} s, process CPU {:6.3} s; \
         recorder only: wall {:6.3} s, thread CPU {:6.3} s, process CPU {:6.3} s ({:.1} ms per flight second)",
        m.wall_s,
        min_wall,
        m.thread_cpu_s,
        m.process_cpu_s,
        m.wall_s - baseline.wall_s,
        m.thread_cpu_s - baseline.thread_cpu_s,
        m.process_cpu_s - baseline.process_cpu_s,
        1e3 * (m.process_cpu_s - baseline.process_cpu_s) / seconds,
    );
    m
}

fn size(path: &Path) -> String {
    std::fs::metadata(path).map_or_else(
        |e| format!("{}: {e}", path.display()),
        |m| format!("{}: {} bytes", path.display(), m.len()),
    )
}

fn main() {
    // `cargo bench` passes `--bench`; ignore flags.
    let args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| !a.starts_with('-'))
        .collect();
    let runs: usize = args.first().and_then(|s| s.parse().ok()).unwrap_or(5);
    let seconds: f64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(10.2);
    let which = args.get(2).map_or("all", String::as_str);
    let flight = Flight::new(seconds);
    let dir = std::env::temp_dir().join(format!("recorder-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch directory");
    let (mcap_path, rrd_path) = (dir.join("bench.mcap"), dir.join("bench.rrd"));
    println!(
        "synthetic boost: {seconds} s, {} samples at {RATE_HZ} Hz (output and tracking), {runs} runs, medians",
        flight.samples()
    );

    let baseline: Vec<Cost> = (0..runs)
        .map(|_| measure(|| flight.drive(&mut Nothing)))
        .collect();
    let baseline = summarise("samples", &baseline, Cost::default(), seconds);
    let options = RecordingOptions::default();
    let mcap = || {
        let mut mcap = McapRecorder::create(&mcap_path, options.clone()).expect("mcap");
        flight.drive(&mut mcap);
    };
    let rerun = || {
        let mut rrd = RerunRecorder::save(&rrd_path, options.clone()).expect("rrd");
        flight.drive(&mut rrd);
    };
    let both = || {
        let mut mcap = McapRecorder::create(&mcap_path, options.clone()).expect("mcap");
        let mut rrd = RerunRecorder::save(&rrd_path, options.clone()).expect("rrd");
        let mut fanout = Fanout::new();
        fanout.push(&mut mcap);
        fanout.push(&mut rrd);
        flight.drive(&mut fanout);
    };
    let cases: [(&str, &dyn Fn()); 3] = [("mcap", &mcap), ("rerun", &rerun), ("both", &both)];
    for (name, case) in cases {
        if which != "all" && which != name {
            continue;
        }
        let costs: Vec<Cost> = (0..runs).map(|_| measure(case)).collect();
        summarise(name, &costs, baseline, seconds);
    }
    println!("{}", size(&mcap_path));
    println!("{}", size(&rrd_path));
    if std::env::var_os("RECORDER_BENCH_KEEP").is_some() {
        println!("kept {}", dir.display());
    } else {
        let _ = std::fs::remove_dir_all(&dir);
    }
}
