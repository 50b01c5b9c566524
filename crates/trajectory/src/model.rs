//! The validated flight model: the right-hand side of the flight ODE and everything the state
//! needs besides the integrated variables. Crate-private.

use nalgebra::DVector;

use crate::TrajectoryError;
use crate::thermal::{ThermalStation, hat_weights};
use crate::us76;
use crate::wall_field::WallField;

/// Acceleration a(t). Right-continuous at steps: at a step time the new value holds.
#[derive(Debug, Clone)]
pub(crate) enum AccelProfile {
    /// Constant for the whole flight.
    Constant(f64),
    /// `accel_m_s2[i]` on [until_s[i−1], until_s[i]) (until_s[−1] = 0), then 0.
    Steps {
        until_s: Vec<f64>,
        accel_m_s2: Vec<f64>,
    },
    /// Linear between the points (t_s[0] = 0), then 0.
    Table { t_s: Vec<f64>, accel_m_s2: Vec<f64> },
}

impl AccelProfile {
    /// Times where a(t) or its slope jumps.
    pub(crate) fn breakpoints(&self) -> Vec<f64> {
        match self {
            AccelProfile::Constant(_) => Vec::new(),
            AccelProfile::Steps { until_s, .. } => until_s.clone(),
            AccelProfile::Table { t_s, .. } => t_s[1..].to_vec(),
        }
    }

    /// Index of the smooth piece containing t (pieces are half-open intervals).
    pub(crate) fn piece(&self, t: f64) -> usize {
        match self {
            AccelProfile::Constant(_) => 0,
            AccelProfile::Steps { until_s, .. } => until_s.partition_point(|&u| u <= t),
            AccelProfile::Table { t_s, .. } => t_s.partition_point(|&k| k <= t).saturating_sub(1),
        }
    }

    /// The formula of piece `piece` evaluated at t (also slightly outside the piece, as the ODE
    /// solver's last stage does at a segment end).
    pub(crate) fn on_piece(&self, piece: usize, t: f64) -> f64 {
        match self {
            AccelProfile::Constant(a) => *a,
            AccelProfile::Steps { accel_m_s2, .. } => accel_m_s2.get(piece).copied().unwrap_or(0.0),
            AccelProfile::Table { t_s, accel_m_s2 } => {
                if piece + 1 < t_s.len() {
                    let (t0, t1) = (t_s[piece], t_s[piece + 1]);
                    let (a0, a1) = (accel_m_s2[piece], accel_m_s2[piece + 1]);
                    a0 + (a1 - a0) * (t - t0) / (t1 - t0)
                } else {
                    0.0
                }
            }
        }
    }

    /// a(t), right-continuous.
    pub(crate) fn at(&self, t: f64) -> f64 {
        self.on_piece(self.piece(t), t)
    }

    /// Acceleration after the last breakpoint.
    pub(crate) fn final_accel_m_s2(&self) -> f64 {
        match self {
            AccelProfile::Constant(a) => *a,
            _ => 0.0,
        }
    }
}

/// Geometric altitude h(t).
#[derive(Debug, Clone)]
pub(crate) enum AltitudeProfile {
    Constant(f64),
    /// Linear between points, held outside.
    Table {
        t_s: Vec<f64>,
        altitude_m: Vec<f64>,
    },
}

impl AltitudeProfile {
    /// The lowest and the highest altitude (m): at the knots, as it is linear between them.
    pub(crate) fn range_m(&self) -> (f64, f64) {
        match self {
            AltitudeProfile::Constant(h) => (*h, *h),
            AltitudeProfile::Table { altitude_m, .. } => altitude_m
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &h| {
                    (lo.min(h), hi.max(h))
                }),
        }
    }

    pub(crate) fn at(&self, t: f64) -> f64 {
        match self {
            AltitudeProfile::Constant(h) => *h,
            AltitudeProfile::Table { t_s, altitude_m } => {
                let n = t_s.len();
                if t <= t_s[0] {
                    return altitude_m[0];
                }
                if t >= t_s[n - 1] {
                    return altitude_m[n - 1];
                }
                let i = t_s.partition_point(|&k| k <= t) - 1;
                let f = (t - t_s[i]) / (t_s[i + 1] - t_s[i]);
                altitude_m[i] + f * (altitude_m[i + 1] - altitude_m[i])
            }
        }
    }

    pub(crate) fn breakpoints(&self) -> Vec<f64> {
        match self {
            AltitudeProfile::Constant(_) => Vec::new(),
            AltitudeProfile::Table { t_s, .. } => t_s.clone(),
        }
    }
}

/// Speed of sound a(t).
#[derive(Debug, Clone, Copy)]
pub(crate) enum SoundModel {
    Constant(f64),
    Us76,
}

/// Burn of one region: rate on [start_s, burnout_s), burnout_s = start_s + f₀/rate
/// (∞ without burn).
#[derive(Debug, Clone)]
pub(crate) struct RegionBurn {
    pub rate_kg_m_s: f64,
    pub start_s: f64,
    pub burnout_s: f64,
}

impl RegionBurn {
    fn burning_at(&self, t: f64) -> bool {
        self.rate_kg_m_s > 0.0 && self.start_s <= t && t < self.burnout_s
    }
}

/// What is constant over one integration segment (between two breakpoints): the acceleration
/// piece and which regions burn.
#[derive(Debug, Clone)]
pub(crate) struct Phase {
    accel_piece: usize,
    burning: Vec<bool>,
}

/// A validated flight.
#[derive(Debug, Clone)]
pub(crate) struct Model {
    pub initial_speed_m_s: f64,
    pub accel: AccelProfile,
    pub altitude: AltitudeProfile,
    pub sound: SoundModel,
    pub region_names: Vec<String>,
    pub fuel0_kg_m: Vec<f64>,
    pub burns: Vec<RegionBurn>,
    pub stations: Vec<ThermalStation>,
    pub station_mach: Vec<f64>,
    /// τ (s); the weights are part of the ODE state only when τ > 0 and there are stations.
    pub time_constant_s: f64,
    /// The aerothermal field (`mode = "aerothermal"`): its walls are the last ODE states.
    pub walls: Option<WallField>,
}

/// Index of the first fuel entry in the state vector [v, distance, fuel…, weights…].
pub(crate) const FUEL_OFFSET: usize = 2;

impl Model {
    pub(crate) fn lagged(&self) -> bool {
        self.time_constant_s > 0.0 && !self.stations.is_empty()
    }

    pub(crate) fn weight_offset(&self) -> usize {
        FUEL_OFFSET + self.fuel0_kg_m.len()
    }

    /// Index of the first wall state (after the lagged weights).
    pub(crate) fn wall_offset(&self) -> usize {
        self.weight_offset()
            + if self.lagged() {
                self.stations.len()
            } else {
                0
            }
    }

    pub(crate) fn state_len(&self) -> usize {
        self.wall_offset() + self.walls.as_ref().map_or(0, WallField::state_len)
    }

    pub(crate) fn speed_of_sound_m_s(&self, t: f64) -> f64 {
        match self.sound {
            SoundModel::Constant(a) => a,
            SoundModel::Us76 => {
                us76::at_geometric_altitude_clamped(self.altitude.at(t)).speed_of_sound_m_s
            }
        }
    }

    pub(crate) fn unlagged_weights(&self, mach: f64) -> Vec<f64> {
        let mut w = vec![0.0; self.stations.len()];
        hat_weights(&self.station_mach, mach, &mut w);
        w
    }

    /// All times where the right-hand side jumps or kinks (unsorted, may repeat).
    pub(crate) fn breakpoints(&self) -> Vec<f64> {
        let mut b = self.accel.breakpoints();
        b.extend(self.altitude.breakpoints());
        for burn in &self.burns {
            if burn.rate_kg_m_s > 0.0 {
                b.push(burn.start_s);
                if burn.burnout_s.is_finite() {
                    b.push(burn.burnout_s);
                }
            }
        }
        b
    }

    /// The phase of the segment containing `t_mid` (a time strictly inside the segment).
    pub(crate) fn phase_at(&self, t_mid: f64) -> Phase {
        Phase {
            accel_piece: self.accel.piece(t_mid),
            burning: self.burns.iter().map(|b| b.burning_at(t_mid)).collect(),
        }
    }

    pub(crate) fn initial_state(&self) -> DVector<f64> {
        let mut y = DVector::zeros(self.state_len());
        y[0] = self.initial_speed_m_s;
        for (i, f0) in self.fuel0_kg_m.iter().enumerate() {
            y[FUEL_OFFSET + i] = *f0;
        }
        if self.lagged() {
            let mach0 = self.initial_speed_m_s / self.speed_of_sound_m_s(0.0);
            let off = self.weight_offset();
            hat_weights(
                &self.station_mach,
                mach0,
                &mut y.as_mut_slice()[off..off + self.stations.len()],
            );
        }
        if let Some(walls) = &self.walls {
            walls.initial_state(&mut y.as_mut_slice()[self.wall_offset()..]);
        }
        y
    }

    /// Sets the fuel of every region burnt out by `t` (within `tol`) to exactly 0: the integrated
    /// value carries round-off of order ε·f₀ at burnout.
    pub(crate) fn snap_burnouts(&self, t: f64, tol: f64, y: &mut DVector<f64>) {
        for (i, burn) in self.burns.iter().enumerate() {
            if burn.rate_kg_m_s > 0.0 && burn.burnout_s <= t + tol {
                y[FUEL_OFFSET + i] = 0.0;
            }
        }
    }

    /// ẏ for y = [v, distance, fuel_r…, w_s…, walls…]:
    /// v̇ = a(t); ḋ = v; ḟ_r = −rate_r while burning; ẇ_s = (ŵ_s(v/a_sound(t)) − w_s)/τ;
    /// the walls' dT/dt from their heating at v and h(t) ([`WallField::rates`], which is what
    /// can fail).
    pub(crate) fn rhs(
        &self,
        phase: &Phase,
        t: f64,
        y: &DVector<f64>,
        dy: &mut DVector<f64>,
    ) -> Result<(), TrajectoryError> {
        dy[0] = self.accel.on_piece(phase.accel_piece, t);
        dy[1] = y[0];
        for (i, burn) in self.burns.iter().enumerate() {
            dy[FUEL_OFFSET + i] = if phase.burning[i] {
                -burn.rate_kg_m_s
            } else {
                0.0
            };
        }
        if self.lagged() {
            let off = self.weight_offset();
            let mach = y[0] / self.speed_of_sound_m_s(t);
            let rates = &mut dy.as_mut_slice()[off..off + self.stations.len()];
            hat_weights(&self.station_mach, mach, rates);
            for (s, rate) in rates.iter_mut().enumerate() {
                *rate = (*rate - y[off + s]) / self.time_constant_s;
            }
        }
        if let Some(walls) = &self.walls {
            let off = self.wall_offset();
            walls.rates(
                t,
                y[0],
                self.altitude.at(t),
                &y.as_slice()[off..],
                &mut dy.as_mut_slice()[off..],
            )?;
        }
        Ok(())
    }
}
