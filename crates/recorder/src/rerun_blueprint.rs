//! The layout a Rerun recording opens with.

use crate::rerun_entities::{
    ENTITY_AXIS, ENTITY_DEFLECTION, ENTITY_EVENTS, ENTITY_GROWTH_RATE, ENTITY_LOG_GROWTH,
    ENTITY_SCENARIO, ENTITY_SUMMARY, ENTITY_TEMPERATURE_PROFILE, ENTITY_WALL_PROFILES,
    ENTITY_WORST_CASE_LOG_GROWTH, fuel_entity, mode_entity, shape_entity,
};
use rerun::blueprint::{
    BarChartView, Blueprint, ContainerLike, Horizontal, Spatial3DView, Tabs, TextDocumentView,
    TextLogView, TimeSeriesView, Vertical,
};

/// The layout the recording opens with (G(t) beside g(t) when the run has the worst case; the
/// walls' temperatures along the beam and in time with the aerothermal model).
pub(crate) fn blueprint(
    modes: usize,
    shapes: usize,
    fuel_regions: &[String],
    worst_case: bool,
    walls: bool,
) -> Blueprint {
    let per_mode = |name: &str| -> Vec<String> {
        (1..=modes)
            .map(|m| format!("+ {}", mode_entity(m, name)))
            .collect()
    };
    let mut growth = per_mode("growth_rate_1_s");
    growth.push(format!("+ {ENTITY_GROWTH_RATE}"));
    let mut beam = vec![format!("+ {ENTITY_AXIS}"), format!("+ {ENTITY_DEFLECTION}")];
    beam.extend((1..=shapes).map(|s| format!("+ {}", shape_entity(s))));
    let mut fuel: Vec<String> = fuel_regions
        .iter()
        .map(|r| format!("+ {}", fuel_entity(r)))
        .collect();
    if fuel.is_empty() {
        fuel.push("+ /flight/fuel_kg_m/**".to_owned());
    }
    let left: Vec<ContainerLike> = vec![
        TimeSeriesView::new("Frequencies ω/2π (Hz)")
            .with_contents(per_mode("frequency_hz"))
            .into(),
        TimeSeriesView::new("Growth rates σ (1/s)")
            .with_contents(growth)
            .into(),
        if worst_case {
            TimeSeriesView::new("Log-amplification g(t) and worst case G(t)").with_contents([
                format!("+ {ENTITY_LOG_GROWTH}"),
                format!("+ {ENTITY_WORST_CASE_LOG_GROWTH}"),
            ])
        } else {
            TimeSeriesView::new("Log-amplification g(t)")
                .with_contents([format!("+ {ENTITY_LOG_GROWTH}")])
        }
        .into(),
    ];
    let mut flight_views: Vec<ContainerLike> = Vec::new();
    if walls {
        flight_views.push(
            BarChartView::new("Wall T(x) (K), windward and leeward")
                .with_contents(ENTITY_WALL_PROFILES.map(|e| format!("+ {e}")))
                .into(),
        );
        flight_views.push(
            TimeSeriesView::new("Wall temperatures (K)")
                .with_contents(["+ /flight/wall_temperature_k/**"])
                .into(),
        );
    }
    let flight_tabs = Tabs::new(
        flight_views.into_iter().chain([
            TimeSeriesView::new("Mach")
                .with_contents(["+ /flight/mach"])
                .into(),
            TimeSeriesView::new("Fuel (kg/m)")
                .with_contents(fuel)
                .into(),
            TimeSeriesView::new("Temperature (K)")
                .with_contents(["+ /flight/temperature_k/**"])
                .into(),
            BarChartView::new("T(x) (K)")
                .with_contents([format!("+ {ENTITY_TEMPERATURE_PROFILE}")])
                .into(),
            TimeSeriesView::new("Paper's diagonal f (Hz)")
                .with_contents(per_mode("diagonal_hz"))
                .into(),
        ]),
    );
    let log_tabs = Tabs::new([
        TextLogView::new("Events")
            .with_contents([format!("+ {ENTITY_EVENTS}")])
            .into(),
        TextDocumentView::new("Scenario")
            .with_contents([format!("+ {ENTITY_SCENARIO}")])
            .into(),
        TextDocumentView::new("Summary")
            .with_contents([format!("+ {ENTITY_SUMMARY}")])
            .into(),
    ]);
    let right: Vec<ContainerLike> = vec![
        Spatial3DView::new("Beam: deflection and mode shapes (normalised)")
            .with_origin("/beam")
            .with_contents(beam)
            .into(),
        flight_tabs.into(),
        log_tabs.into(),
    ];
    Blueprint::new(Horizontal::new([
        Vertical::new(left).into(),
        Vertical::new(right)
            .with_row_shares([0.45, 0.3, 0.25])
            .into(),
    ]))
}
