//! `timeseries.csv`: one row per recording interval, flushed as it is written so that a run
//! stopped early leaves every row so far intact.
//!
//! Columns (SI units): `t` (s); `strain` ε = (y_p(0) − y_p)/y_p(0); `pressure` (Pa), the force of
//! the elements on the piston over W·2r; `applied_pressure` (Pa), f(t)/(W·2r); `piston_y` (m);
//! `piston_velocity` (m/s, up positive); the ledger `E_k`, `E_r`, `E_p`, `E_pl`, `E_d`, `E_pis`,
//! `E_total`, `W_ext` (J); `energy_error` = (W_ext − E_total)/max W_ext so far (0 before any
//! work); `contacts`, pairs pressing on each other; `plastic_contacts`, those on the plastic
//! branch (eq. 3) at this step; `max_approach_over_r`, the largest δ/r so far.

use std::fs::File;
use std::path::Path;

use serde::{Deserialize, Serialize};

/// One row of the time series.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct Row {
    /// Time (s).
    pub t: f64,
    /// Strain ε.
    pub strain: f64,
    /// Pressure of the elements on the piston (Pa).
    pub pressure: f64,
    /// Pressure of the drive (Pa).
    pub applied_pressure: f64,
    /// Height of the piston's face (m).
    pub piston_y: f64,
    /// Piston velocity (m/s).
    pub piston_velocity: f64,
    /// Translational kinetic energy (J).
    #[serde(rename = "E_k")]
    pub kinetic: f64,
    /// Rotational kinetic energy (J).
    #[serde(rename = "E_r")]
    pub rotational: f64,
    /// Stored elastic energy (J).
    #[serde(rename = "E_p")]
    pub potential: f64,
    /// Plastic dissipation (J).
    #[serde(rename = "E_pl")]
    pub plastic: f64,
    /// Friction dissipation (J).
    #[serde(rename = "E_d")]
    pub friction: f64,
    /// Piston kinetic energy (J).
    #[serde(rename = "E_pis")]
    pub piston: f64,
    /// The paper's total (J).
    #[serde(rename = "E_total")]
    pub total: f64,
    /// Work of the drive (J).
    #[serde(rename = "W_ext")]
    pub external_work: f64,
    /// Relative imbalance.
    pub energy_error: f64,
    /// Touching pairs.
    pub contacts: usize,
    /// Pairs on the plastic branch.
    pub plastic_contacts: usize,
    /// Largest δ/r so far.
    pub max_approach_over_r: f64,
}

/// Reads the rows of a `timeseries.csv`.
pub fn read_rows(path: &Path) -> Result<Vec<Row>, csv::Error> {
    csv::Reader::from_path(path)?.deserialize().collect()
}

/// Writes rows to `timeseries.csv`.
pub struct Recorder {
    writer: csv::Writer<File>,
}

impl Recorder {
    /// Creates the file (header written with the first row).
    pub fn create(path: &Path) -> std::io::Result<Self> {
        Ok(Recorder {
            writer: csv::Writer::from_writer(File::create(path)?),
        })
    }

    /// Appends a row and flushes it to the file.
    pub fn write(&mut self, row: &Row) -> std::io::Result<()> {
        self.writer.serialize(row).map_err(std::io::Error::other)?;
        // Flushes csv's buffer and the file.
        self.writer.flush()
    }
}
