//! [`FlightEvent`]: what happens at a known time of the flight (acceleration breakpoints,
//! burn starts, burnouts, the end Mach), listed when the flight is built.

use std::fmt;

use serde::Serialize;

/// Something that happens at a known time of the flight.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FlightEvent {
    /// Time (s).
    pub t_s: f64,
    /// What happens.
    pub kind: FlightEventKind,
}

/// Kinds of [`FlightEvent`].
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FlightEventKind {
    /// The acceleration schedule steps or kinks; `accel_m_s2` holds from this time on. Not
    /// listed for a measured trajectory (`flight.trajectory`), whose acceleration steps at
    /// every row: [`crate::Flight::breakpoints_s`] has those times, [`crate::Flight::measured_trajectory`]
    /// the rows.
    AccelBreakpoint {
        /// Acceleration just after the breakpoint (m/s²).
        accel_m_s2: f64,
    },
    /// A region starts burning (only for start_s > 0).
    BurnStart {
        /// Fuel region name.
        region: String,
    },
    /// A region's fuel reaches 0: t = start_s + f₀/rate.
    Burnout {
        /// Fuel region name.
        region: String,
    },
    /// Mach reaches `end.mach`; the flight ends.
    EndMachReached {
        /// The end Mach number.
        mach: f64,
    },
}

impl fmt::Display for FlightEvent {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.kind {
            FlightEventKind::AccelBreakpoint { accel_m_s2 } => {
                write!(
                    f,
                    "t = {} s: acceleration becomes {accel_m_s2} m/s²",
                    self.t_s
                )
            }
            FlightEventKind::BurnStart { region } => {
                write!(f, "t = {} s: region `{region}` starts burning", self.t_s)
            }
            FlightEventKind::Burnout { region } => {
                write!(f, "t = {} s: region `{region}` burns out", self.t_s)
            }
            FlightEventKind::EndMachReached { mach } => {
                write!(f, "t = {} s: Mach {mach} reached", self.t_s)
            }
        }
    }
}
