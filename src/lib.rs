//! # hyperbeam
//!
//! The `hyperbeam` binary's library: scenario files and the subcommands, wiring the
//! `trajectory` (flight state over time), `structure` (Galerkin beam, frozen-time modes, time
//! integration) and `recorder` (MCAP, Rerun) crates. See ARCHITECTURE.md for the data flow.

pub mod commands;
pub mod exit;
pub mod figures;
pub mod study;

/// Scenario files (the `scenario` crate).
pub use scenario;
