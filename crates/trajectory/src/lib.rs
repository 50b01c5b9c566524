//! Flight state over time.
