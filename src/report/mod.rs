//! Figures written beside a run's data, and the one way they and the run's files are written
//! whole.

pub mod plots;
pub mod png;
pub mod whole;
