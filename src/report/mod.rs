//! Figures written beside a run's data, the one-page HTML report of a folder, and the one way
//! they and the run's files are written whole.

pub mod html;
pub mod page;
pub mod plots;
pub mod png;
pub mod whole;
