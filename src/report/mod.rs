//! Figures written beside a run's data.

pub mod plots;
