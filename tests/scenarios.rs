//! Every scenario and every study in `scenarios/` loads and validates (STYLE.md §7).

mod common;

use hyperbeam::scenario::Scenario;

#[test]
fn every_scenario_loads() {
    let dir = common::root().join("scenarios");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).expect("scenarios/") {
        let path = entry.expect("entry").path();
        let name = path.to_string_lossy();
        if name.ends_with(".study.toml") {
            // A study: its cases all build (the checks `hyperbeam study` makes before a run).
            let plan = hyperbeam::study::plan::Plan::new(&path, hyperbeam::study::plan::Shard::ALL)
                .unwrap_or_else(|e| panic!("{}: {e:#}", path.display()));
            assert!(plan.manifest.case_count >= 2, "{}", path.display());
            assert!(
                !plan.study.description.is_empty(),
                "{}: add a description",
                path.display()
            );
        } else if path.extension().is_some_and(|e| e == "toml") {
            let scenario =
                Scenario::load(&path).unwrap_or_else(|e| panic!("{}: {e:#}", path.display()));
            assert!(scenario.flight.t_end_s() > 0.0, "{}", path.display());
            assert!(
                !scenario.file.description.is_empty(),
                "{}: add a description",
                path.display()
            );
            count += 1;
        }
    }
    assert!(count >= 2, "found {count} scenarios");
}

/// The boost reaches Ma 6 (2040 m/s at 340 m/s) at t = 10.2 s; the mass-loss case burns a and b
/// out at 250.8/8.4 s (docs/model.md §7).
#[test]
fn paper_scenarios_have_the_paper_timings() {
    let boost =
        Scenario::load(&common::root().join("scenarios/x51a-boost-ma6.toml")).expect("boost");
    assert!(
        (boost.flight.t_end_s() - 10.2).abs() < 1e-9,
        "{}",
        boost.flight.t_end_s()
    );
    let mass =
        Scenario::load(&common::root().join("scenarios/paper-mass-loss.toml")).expect("mass loss");
    let burnout = mass
        .flight
        .events()
        .iter()
        .find(|e| matches!(e.kind, trajectory::FlightEventKind::Burnout { .. }))
        .expect("burnout event");
    assert!((burnout.t_s - 250.8 / 8.4).abs() < 1e-9);
}
