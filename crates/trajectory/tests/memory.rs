//! Memory of [`trajectory::FlightIntegrator`] stays bounded over a long flight.

mod common;

use common::flight;
use trajectory::CHUNK_STEPS;

/// A 100 s flight with thermal lag, its steps capped at 5 ms so it takes ≥ 20 000 steps.
const LONG: &str = r#"
[flight]
accel_m_s2 = 20.0
end = { duration_s = 100.0 }
[[flight.burn]]
region = "a"
rate_kg_m_s = 2.0
[flight.thermal]
mode = "tables"
stations = [ { mach = 2.0, file = "assets/thermal/ma2.csv" }, { mach = 4.0, file = "assets/thermal/ma4.csv" } ]
time_constant_s = 0.5
"#;

#[test]
fn forget_before_keeps_memory_bounded_over_a_100_s_flight() {
    let f = flight(LONG).expect("valid scenario");
    let mut integ = f.integrator().with_max_step_s(0.005);
    let dt = 0.002;
    let mut most = 0;
    for k in 0..=50_000 {
        let t = k as f64 * dt;
        // A forward query, then one slightly behind it (a caller's ODE stage).
        let s = integ.state_at(t).expect("in range");
        assert!((s.speed_m_s - 20.0 * t).abs() <= 1e-10 * (20.0 * t).max(1.0));
        integ
            .state_at((t - 0.6 * dt).max(0.0))
            .expect("slightly behind");
        integ.forget_before((t - dt).max(0.0));
        most = most.max(integ.stored_samples());
    }
    // Held: the steps since t − dt (≤ 1 at 5 ms steps), one chunk ahead, a breakpoint copy.
    assert!(most <= CHUNK_STEPS + 4, "up to {most} samples held");
}

#[test]
fn without_forget_before_the_history_grows() {
    // The counter-check: the bound above is not trivially met.
    let f = flight(LONG).expect("valid scenario");
    let mut integ = f.integrator().with_max_step_s(0.005);
    integ.state_at(100.0).expect("in range");
    assert!(
        integ.stored_samples() >= 20_000,
        "{} samples",
        integ.stored_samples()
    );
}
