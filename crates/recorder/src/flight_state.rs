//! The `/flight/state` record as one table: after `t_s` and `index`, the fields of
//! [`FLIGHT_STATE`] in the order they are written, each with its JSON key, its schema
//! description, how it is read from a response sample and its Rerun entity where it has one.
//! The MCAP message (`json::flight_state`), its JSON Schema (`schemas::flight_state`) and the
//! `.rrd`'s flight scalars ([`flight_scalars`]) all come from it, so a field is one row.

use crate::messages::TemperatureStats;
use FlightValue::{FuelByRegion, Number, NumberOrNull, ThermalWeights};
use structure::observer::ResponseSample;

/// How a number of the record is read: from the response sample and the statistics of its
/// T(x) (each recorder's stand-in where there are no stations); NaN where it does not exist.
pub(crate) type ReadNumber = fn(&ResponseSample<'_>, &TemperatureStats) -> f64;

/// What a field of `/flight/state` holds.
#[derive(Clone, Copy)]
pub(crate) enum FlightValue {
    /// A number (JSON `null` if not finite, as serde_json writes it).
    Number(ReadNumber),
    /// A number that may not exist: `read` gives NaN, the JSON `null`, and the schema allows
    /// `null`.
    NumberOrNull(ReadNumber),
    /// Fuel per length by region, a JSON object keyed by the regions' names (`region_<i>` past
    /// them); in the `.rrd` one scalar per region (`fuel_entity`), after [`flight_scalars`].
    FuelByRegion,
    /// The temperature shapes' weights wₖ, a JSON array.
    ThermalWeights,
}

/// One field of `/flight/state`.
pub(crate) struct FlightField {
    /// Its JSON key (the schema's property).
    pub(crate) key: &'static str,
    /// Its description in the schema.
    pub(crate) description: &'static str,
    /// The `.rrd`'s scalar entity of a number, where it has one.
    pub(crate) entity: Option<&'static str>,
    /// What it holds and how it is read.
    pub(crate) value: FlightValue,
}

/// The fields of `/flight/state` after `t_s` and `index`, in the order written: the one list
/// from which the JSON, its schema and the `.rrd`'s flight scalars come.
pub(crate) const FLIGHT_STATE: [FlightField; 13] = [
    FlightField {
        key: "speed_m_s",
        description: "Speed v (m/s)",
        entity: Some("/flight/speed_m_s"),
        value: Number(|s, _| s.flight.speed_m_s),
    },
    FlightField {
        key: "accel_m_s2",
        description: "Acceleration dv/dt (m/s^2)",
        entity: Some("/flight/accel_m_s2"),
        value: Number(|s, _| s.flight.accel_m_s2),
    },
    FlightField {
        key: "mach",
        description: "Mach number v / a",
        entity: Some("/flight/mach"),
        value: Number(|s, _| s.flight.mach),
    },
    FlightField {
        key: "altitude_m",
        description: "Geometric altitude (m)",
        entity: Some("/flight/altitude_m"),
        value: Number(|s, _| s.flight.altitude_m),
    },
    FlightField {
        key: "distance_m",
        description: "Distance flown (m)",
        entity: Some("/flight/distance_m"),
        value: Number(|s, _| s.flight.distance_m),
    },
    FlightField {
        key: "speed_of_sound_m_s",
        description: "Speed of sound a (m/s)",
        entity: None,
        value: Number(|s, _| s.flight.speed_of_sound_m_s),
    },
    FlightField {
        key: "fuel_kg_m",
        description: "Fuel per length (kg/m) by fuel region name",
        entity: None,
        value: FuelByRegion,
    },
    FlightField {
        key: "temperature_min_k",
        description: "Minimum of T(x) (K)",
        entity: Some("/flight/temperature_k/min"),
        value: Number(|_, t| t.min_k),
    },
    FlightField {
        key: "temperature_mean_k",
        description: "Mean of T(x) over the stations (K)",
        entity: Some("/flight/temperature_k/mean"),
        value: Number(|_, t| t.mean_k),
    },
    FlightField {
        key: "temperature_max_k",
        description: "Maximum of T(x) (K)",
        entity: Some("/flight/temperature_k/max"),
        value: Number(|_, t| t.max_k),
    },
    FlightField {
        key: "thermal_weights",
        description: "Thermal station weights after the lag",
        entity: None,
        value: ThermalWeights,
    },
    FlightField {
        key: "thrust_n",
        description: "Thrust T = dv/dt times the whole mass (N)",
        entity: Some("/flight/thrust_n"),
        value: Number(|s, _| s.loads.thrust_n),
    },
    FlightField {
        key: "dynamic_pressure_pa",
        description: "Dynamic pressure q = rho v^2 / 2 (Pa), rho by US76 at the altitude; null outside 0-86 km",
        entity: Some("/flight/dynamic_pressure_pa"),
        value: NumberOrNull(|s, _| s.loads.dynamic_pressure_pa.unwrap_or(f64::NAN)),
    },
];

/// A number of `/flight/state` that the `.rrd` records: its scalar entity and how it is read.
#[derive(Clone, Copy)]
pub struct FlightScalar {
    /// The entity path.
    pub entity: &'static str,
    pub(crate) read: ReadNumber,
}

/// The `.rrd`'s flight scalars: the numbers of [`FLIGHT_STATE`] that have an entity, in its
/// order (the order they are batched).
pub fn flight_scalars() -> impl Iterator<Item = FlightScalar> {
    FLIGHT_STATE
        .iter()
        .filter_map(|field| match (field.entity, field.value) {
            (Some(entity), Number(read) | NumberOrNull(read)) => {
                Some(FlightScalar { entity, read })
            }
            _ => None,
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Guards against a `.rrd` flight entity renamed, dropped or moved when the table changes
    /// (blueprints, readers and saved layouts name them): the entities as recordings have them.
    #[test]
    fn the_rrd_flight_scalars_keep_their_entities() {
        let entities: Vec<&str> = flight_scalars().map(|s| s.entity).collect();
        assert_eq!(
            entities,
            [
                "/flight/speed_m_s",
                "/flight/accel_m_s2",
                "/flight/mach",
                "/flight/altitude_m",
                "/flight/distance_m",
                "/flight/temperature_k/min",
                "/flight/temperature_k/mean",
                "/flight/temperature_k/max",
                "/flight/thrust_n",
                "/flight/dynamic_pressure_pa",
            ]
        );
    }

    /// Guards against RECORDINGS.md's list of `/flight/state` fields drifting from the table:
    /// every key, in the order written, after `t_s` and `index`.
    #[test]
    fn recordings_md_lists_the_fields_in_order() {
        let page = include_str!("../RECORDINGS.md");
        let section = page
            .split("### `/flight/state`")
            .nth(1)
            .and_then(|rest| rest.split("\n### ").next())
            .expect("RECORDINGS.md has a /flight/state section");
        // The code spans after the schema's name, less the examples (`fuel_kg_m.ab`, `null`).
        let listed: Vec<&str> = section
            .split('`')
            .skip(3)
            .step_by(2)
            .filter(|word| !word.contains('.') && *word != "null")
            .collect();
        let keys: Vec<&str> = ["t_s", "index"]
            .into_iter()
            .chain(FLIGHT_STATE.iter().map(|f| f.key))
            .collect();
        assert_eq!(listed, keys);
    }

    /// Guards against an entity given to a field that is not a number, which
    /// [`flight_scalars`] would leave out without a word.
    #[test]
    fn only_numbers_have_an_entity() {
        for field in &FLIGHT_STATE {
            let number = matches!(field.value, Number(_) | NumberOrNull(_));
            assert!(number || field.entity.is_none(), "{}", field.key);
        }
    }
}
