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

// ---------------------------------------------------------------------------------------------
// Grids.

/// Mach step of the speed sweeps (an integer clock: Mach = k·step).
pub const SWEEP_STEP_MACH: f64 = 0.01;
/// Last Mach of the speed sweeps.
pub const SWEEP_END_MACH: f64 = 6.5;
/// Time step of the mass-loss evaluation (s).
pub const MASS_LOSS_STEP_S: f64 = 0.05;
