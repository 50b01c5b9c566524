//! Validation of the integrated flight against closed forms: a wrong integration of v, d, the
//! fuel or the thermal weights, or a breakpoint missed, shows here.

mod common;

use common::{close, flight};
use trajectory::FlightEventKind;

/// The ODE is integrated with rtol = 1e-12 and the Hermite dense output is exact for the
/// polynomial v(t), d(t) and f(t) of these cases, so only round-off (~1e-15 per step over at
/// most a few hundred steps) separates them from the closed forms: 1e-10 relative leaves a
/// margin of ~1e3.
const REL: f64 = 1e-10;

/// Query times: forward on a grid that does not align with the solver's steps, each followed
/// by a query slightly behind it (as an ODE stage or a rejected step of the caller would do).
fn query_times(t_end: f64, n: usize) -> Vec<f64> {
    let mut ts = Vec::new();
    for k in 0..=n {
        let t = t_end * k as f64 / n as f64;
        ts.push(t);
        ts.push((t - 0.37 * t_end / n as f64).max(0.0));
    }
    ts
}

#[test]
fn constant_acceleration_to_mach_6_ends_at_10_2_s() {
    // docs/model.md §7 boost case: v(0) = 0, 200 m/s² until Ma 6 at 340 m/s, so
    // v = 2040 m/s at t = 2040/200 = 10.2 s; fuel 250.8 kg/m at 8.4 kg/(m·s).
    let f = flight(
        r#"
        [flight]
        initial_speed_m_s = 0.0
        accel_m_s2 = 200.0
        end = { mach = 6.0 }
        [[flight.burn]]
        region = "a"
        rate_kg_m_s = 8.4
        [[flight.burn]]
        region = "b"
        rate_kg_m_s = 8.4
        start_s = 2.0
        "#,
    )
    .expect("valid scenario");
    // The end time comes from a bisection on the exact interpolant of v: 1e-12 relative.
    assert!(
        close(f.t_end_s(), 10.2, 1e-12, 1.0),
        "t_end = {}",
        f.t_end_s()
    );
    let last = f.events().last().expect("an end event");
    assert_eq!(last.kind, FlightEventKind::EndMachReached { mach: 6.0 });
    let mut integ = f.integrator();
    for t in query_times(f.t_end_s(), 997) {
        let s = integ.state_at(t).expect("t in range");
        assert!(
            close(s.speed_m_s, 200.0 * t, REL, 1.0),
            "v({t}) = {}",
            s.speed_m_s
        );
        assert!(
            close(s.distance_m, 100.0 * t * t, REL, 1.0),
            "d({t}) = {}",
            s.distance_m
        );
        assert!(close(s.mach, 200.0 * t / 340.0, REL, 1.0));
        assert_eq!(s.accel_m_s2, 200.0);
        // Fuel: relative to the initial fuel, since f → 0 at burnout.
        let fa = 250.8 - 8.4 * t;
        let fb = 250.8 - 8.4 * (t - 2.0).max(0.0);
        assert!(
            close(s.fuel_kg_m[0], fa, REL, 250.8),
            "fa({t}) = {}",
            s.fuel_kg_m[0]
        );
        assert!(
            close(s.fuel_kg_m[1], fb, REL, 250.8),
            "fb({t}) = {}",
            s.fuel_kg_m[1]
        );
    }
    let end = integ.state_at(f.t_end_s()).expect("end state");
    assert!(
        close(end.mach, 6.0, 1e-12, 1.0),
        "Mach at the end {}",
        end.mach
    );
}

#[test]
fn mass_loss_case_burns_out_at_250_8_over_8_4_s() {
    // docs/model.md §7 mass-loss case: v = 0, 45 m/s², 8.4 kg/(m·s) on a and b, 30 s;
    // burnout at 250.8/8.4 = 29.857142857… s.
    let f = flight(
        r#"
        [flight]
        accel_m_s2 = 45.0
        end = { duration_s = 30.0 }
        [[flight.burn]]
        region = "a"
        rate_kg_m_s = 8.4
        [[flight.burn]]
        region = "b"
        rate_kg_m_s = 8.4
        "#,
    )
    .expect("valid scenario");
    let t_burnout = 250.8 / 8.4;
    let burnouts: Vec<_> = f
        .events()
        .iter()
        .filter(|e| matches!(e.kind, FlightEventKind::Burnout { .. }))
        .collect();
    assert_eq!(burnouts.len(), 2);
    for e in burnouts {
        // The event time is start + f0/rate computed in closed form: 1e-9 s is generous.
        assert!((e.t_s - t_burnout).abs() < 1e-9, "{e}");
    }
    let mut integ = f.integrator();
    for t in query_times(30.0, 1201) {
        let s = integ.state_at(t).expect("t in range");
        let expected = (250.8 - 8.4 * t).max(0.0);
        for fuel in &s.fuel_kg_m {
            assert!(
                close(*fuel, expected, REL, 250.8),
                "f({t}) = {fuel}, expected {expected}"
            );
            assert!(*fuel >= 0.0);
        }
        assert!(close(s.speed_m_s, 45.0 * t, REL, 1.0));
        assert!(close(s.distance_m, 22.5 * t * t, REL, 1.0));
    }
    // At and after burnout the fuel is exactly zero (snapped at the breakpoint).
    assert_eq!(
        integ.state_at(t_burnout).expect("burnout").fuel_kg_m,
        vec![0.0, 0.0]
    );
    assert_eq!(integ.state_at(30.0).expect("end").fuel_kg_m, vec![0.0, 0.0]);
}

/// v(t) of the schedule [{until 5 s, 200 m/s²}, {until 8 s, 50 m/s²}] from v0 = 10 m/s, a = 0 after 8 s.
fn schedule_v(t: f64) -> f64 {
    10.0 + 200.0 * t.min(5.0) + 50.0 * (t.clamp(5.0, 8.0) - 5.0)
}

/// Distance of the same schedule (integral of `schedule_v`).
fn schedule_d(t: f64) -> f64 {
    let t1 = t.min(5.0);
    let mut d = 10.0 * t1 + 100.0 * t1 * t1;
    if t > 5.0 {
        let t2 = t.min(8.0) - 5.0;
        d += 1010.0 * t2 + 25.0 * t2 * t2;
    }
    if t > 8.0 {
        d += 1160.0 * (t - 8.0);
    }
    d
}

#[test]
fn piecewise_schedule_is_continuous_and_hits_its_kinks_exactly() {
    let f = flight(
        r#"
        [flight]
        initial_speed_m_s = 10.0
        schedule = [ { until_s = 5.0, accel_m_s2 = 200.0 }, { until_s = 8.0, accel_m_s2 = 50.0 } ]
        end = { duration_s = 10.0 }
        "#,
    )
    .expect("valid scenario");
    let kinks: Vec<f64> = f
        .events()
        .iter()
        .filter(|e| matches!(e.kind, FlightEventKind::AccelBreakpoint { .. }))
        .map(|e| e.t_s)
        .collect();
    assert_eq!(kinks, vec![5.0, 8.0]);
    let mut integ = f.integrator();
    // Dense grid plus points within 1 µs of the kinks: were a kink not a step end, the cubic
    // interpolant across it would miss v by ~Δa·h/8 ≫ 1e-10.
    let mut ts = query_times(10.0, 613);
    ts.extend([4.999_999, 5.0, 5.000_001, 7.999_999, 8.0, 8.000_001]);
    ts.sort_by(f64::total_cmp);
    for t in ts {
        let s = integ.state_at(t).expect("t in range");
        assert!(
            close(s.speed_m_s, schedule_v(t), REL, 1.0),
            "v({t}) = {}",
            s.speed_m_s
        );
        assert!(
            close(s.distance_m, schedule_d(t), REL, 1.0),
            "d({t}) = {}",
            s.distance_m
        );
    }
    // Acceleration is right-continuous at the steps; v is continuous across them.
    assert_eq!(integ.state_at(5.0).expect("t").accel_m_s2, 50.0);
    assert_eq!(integ.state_at(4.999_999).expect("t").accel_m_s2, 200.0);
    assert_eq!(integ.state_at(8.0).expect("t").accel_m_s2, 0.0);
    assert!(close(
        integ.state_at(5.0).expect("t").speed_m_s,
        1010.0,
        1e-14,
        1.0
    ));
}

#[test]
fn accel_table_matches_the_integral_of_the_linear_table() {
    // a(t) = 20 t on [0, 5], 100 on [5, 10], 0 after: v = 10 t² (t ≤ 5),
    // 250 + 100 (t − 5) (5 ≤ t ≤ 10), 750 after; d = 10 t³/3, …
    let f = flight(
        r#"
        [flight]
        accel_table = { t_s = [0.0, 5.0, 10.0], accel_m_s2 = [0.0, 100.0, 100.0] }
        end = { duration_s = 12.0 }
        "#,
    )
    .expect("valid scenario");
    let v = |t: f64| {
        if t <= 5.0 {
            10.0 * t * t
        } else {
            250.0 + 100.0 * (t.min(10.0) - 5.0)
        }
    };
    let d = |t: f64| {
        let t1 = t.min(5.0);
        let mut d = 10.0 * t1 * t1 * t1 / 3.0;
        if t > 5.0 {
            let t2 = t.min(10.0) - 5.0;
            d += 250.0 * t2 + 50.0 * t2 * t2;
        }
        if t > 10.0 {
            d += 750.0 * (t - 10.0);
        }
        d
    };
    let mut integ = f.integrator();
    for t in query_times(12.0, 701) {
        let s = integ.state_at(t).expect("t in range");
        assert!(
            close(s.speed_m_s, v(t), REL, 1.0),
            "v({t}) = {} vs {}",
            s.speed_m_s,
            v(t)
        );
        assert!(
            close(s.distance_m, d(t), REL, 1.0),
            "d({t}) = {} vs {}",
            s.distance_m,
            d(t)
        );
        let a = if t < 5.0 {
            20.0 * t
        } else if t < 10.0 {
            100.0
        } else {
            0.0
        };
        assert!(
            close(s.accel_m_s2, a, 1e-14, 1.0),
            "a({t}) = {}",
            s.accel_m_s2
        );
    }
}

#[test]
fn with_end_s_cuts_the_flight_and_its_events() {
    let f = flight(
        r#"
        [flight]
        accel_m_s2 = 200.0
        end = { mach = 6.0 }
        "#,
    )
    .expect("valid scenario")
    .with_end_s(4.0);
    assert_eq!(f.t_end_s(), 4.0);
    assert!(f.events().is_empty(), "{:?}", f.events());
    let mut integ = f.integrator();
    assert!(close(
        integ.state_at(4.0).expect("end").speed_m_s,
        800.0,
        REL,
        1.0
    ));
    let err = integ.state_at(4.5).expect_err("beyond the end").to_string();
    assert!(err.contains("4.5") && err.contains("[0, 4]"), "{err}");
}

#[test]
fn us76_mach_follows_the_altitude_table() {
    // h(t) linear 0 → 20 km over 10 s; Mach = v / a_US76(h(t)); a(0) = 340.294 m/s (Table I).
    let f = flight(
        r#"
        [flight]
        accel_m_s2 = 100.0
        end = { duration_s = 12.0 }
        speed_of_sound = "us76"
        altitude_table = { t_s = [0.0, 10.0], altitude_m = [0.0, 20000.0] }
        "#,
    )
    .expect("valid scenario");
    let mut integ = f.integrator();
    for k in 0..=120 {
        let t = 0.1 * k as f64;
        let s = integ.state_at(t).expect("t in range");
        let h = 2000.0 * t.min(10.0);
        assert!(close(s.altitude_m, h, 1e-12, 1.0));
        // Same altitude bits in, same speed of sound out.
        let a = trajectory::us76::at_geometric_altitude(s.altitude_m)
            .expect("in range")
            .speed_of_sound_m_s;
        assert_eq!(s.speed_of_sound_m_s, a);
        assert!(close(s.mach, 100.0 * t / a, REL, 1.0));
    }
    assert!((integ.state_at(0.0).expect("t").speed_of_sound_m_s - 340.294).abs() < 1e-3);
}

/// Defect guarded: the acceleration table interpolated with the wrong offset or slope past its
/// first row (every other table test starts its pieces at t₀ = 0, where t − t₀ = t + t₀).
/// a(t) = 100 + 200t on [0, 1], 300 − 150(t − 1) on [1, 3]: a(2) = 150 m/s² and
/// v(2) = ∫₀² a = 200 + 225 = 425 m/s (v₀ = 0). 1e-9: the ODE is solved to 1e-12.
#[test]
fn acceleration_table_interpolates_on_every_row_interval() {
    let f = flight(
        "[flight]\naccel_table = { t_s = [0.0, 1.0, 3.0], accel_m_s2 = [100.0, 300.0, 0.0] }\nend = { duration_s = 3.0 }\n",
    )
    .expect("valid scenario");
    let s = f.integrator().state_at(2.0).expect("t = 2");
    assert!(
        close(s.accel_m_s2, 150.0, 1e-12, 1.0),
        "a(2) = {}",
        s.accel_m_s2
    );
    assert!(
        close(s.speed_m_s, 425.0, 1e-9, 1.0),
        "v(2) = {}",
        s.speed_m_s
    );
}

/// Defect guarded: the altitude table interpolated wrongly past its first interval, which
/// moves the speed of sound and so Mach. h(t) linear 20 → 30 km over [10, 20] s: h(15) = 25 km,
/// and Mach = v/a(25 km) with a from the US76 model (itself checked against Table I).
#[test]
fn altitude_table_interpolates_on_every_interval() {
    let f = flight(
        "[flight]\ninitial_speed_m_s = 600.0\naccel_m_s2 = 0.0\nend = { duration_s = 20.0 }\nspeed_of_sound = \"us76\"\naltitude_table = { t_s = [0.0, 10.0, 20.0], altitude_m = [0.0, 20000.0, 30000.0] }\n",
    )
    .expect("valid scenario");
    let s = f.integrator().state_at(15.0).expect("t = 15");
    assert!(
        close(s.altitude_m, 25_000.0, 1e-12, 1.0),
        "h(15) = {}",
        s.altitude_m
    );
    let a = trajectory::us76::at_geometric_altitude(25_000.0)
        .expect("in range")
        .speed_of_sound_m_s;
    assert!(
        close(s.mach, 600.0 / a, 1e-12, 1.0),
        "Mach {} vs {}",
        s.mach,
        600.0 / a
    );
}
