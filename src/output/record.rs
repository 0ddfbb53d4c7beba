//! The rows of a run and `timeseries.csv`, one row per recording interval, flushed as it is
//! written so that a run stopped early leaves every row so far intact.
//!
//! Columns (SI units), in [`FIRST`], then the ledger's [`COLUMNS`], then [`LAST`] and [`MICRO`]: `t` (s);
//! `strain` ε = (y_p(0) − y_p)/y_p(0); `pressure` (Pa), the force of the elements on the piston
//! over W·2r; `applied_pressure` (Pa), f(t)/(W·2r); `pressure_avg` (Pa) and `strain_avg`, the
//! trailing means of the pressure and the strain over the steps of `run.pressure_window`;
//! `piston_y` (m); `piston_velocity` (m/s, up
//! positive); `E_k`, `E_r`, `E_p`, `E_pl`, `E_d`, (`E_visc` under a law with a dashpot),
//! `E_pis`, `E_total`, `W_ext` (J);
//! `energy_error` = (E_0 + W_ext − E_total)/max W_ext so far (0 before any work); `contacts`,
//! pairs pressing on each other; `plastic_contacts`, those on the plastic branch (eq. 3) at
//! this step; `max_approach_over_r`, the largest δ/r so far; then [`MICRO`], the massif's
//! micromechanics (docs/model.md §14): `coordination` and `rattlers`, the Love–Weber stress
//! `stress_xx`, `stress_yy`, `stress_xy` (Pa, compression positive) and the fabric
//! `fabric_xx`, `fabric_yy`, `fabric_xy`.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::engine::ledger::{columns, Extra, Ledger};
use crate::engine::micro::Micromechanics;
use crate::engine::Core;
use crate::run::checkpoint::{decode, encode};
pub use crate::run::row::{Row, FIRST, LAST, MICRO};
use crate::run::{Context, Observer, OutputError, Summary};

/// Writes the rows to `timeseries.csv` in a folder. A row is written whole or not at all: it is
/// encoded first, and a write that fails (a full disk) cuts the file back to its last row.
pub struct CsvRecorder {
    path: PathBuf,
    file: Option<File>,
    /// Whether the next row is the first of the file, after the header.
    header_due: bool,
    /// Bytes of whole rows in the file.
    length: u64,
}

impl CsvRecorder {
    /// A recorder of `dir/timeseries.csv`; the file is created when the run starts.
    pub fn new(dir: &Path) -> Self {
        CsvRecorder {
            path: dir.join("timeseries.csv"),
            file: None,
            header_due: false,
            length: 0,
        }
    }

    fn fail(&self) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
        |source| OutputError::new(&self.path, source)
    }
}

impl Observer for CsvRecorder {
    fn start(&mut self, _run: &Context) -> Result<(), OutputError> {
        self.file = Some(File::create(&self.path).map_err(self.fail())?);
        (self.header_due, self.length) = (true, 0);
        Ok(())
    }

    fn row(&mut self, row: &Row, _core: &Core) -> Result<(), OutputError> {
        let path = &self.path;
        let mut encoder = csv::WriterBuilder::new()
            .has_headers(self.header_due)
            .from_writer(Vec::new());
        let other = |e: csv::Error| OutputError::new(path, std::io::Error::other(e));
        encoder.serialize(row).map_err(other)?;
        let bytes = encoder
            .into_inner()
            .map_err(|e| OutputError::new(path, std::io::Error::other(e.to_string())))?;
        let file = self.file.as_mut().expect("rows come after the start");
        let written = file.write_all(&bytes).and_then(|()| file.flush());
        if let Err(e) = written {
            // The failure is what to report; a cut that fails too leaves what the disk has.
            let _ = file.set_len(self.length);
            return Err(OutputError::new(path, e));
        }
        self.length += bytes.len() as u64;
        self.header_due = false;
        Ok(())
    }

    fn finish(&mut self, _run: &Context, _summary: &Summary) -> Result<(), OutputError> {
        self.file = None;
        Ok(())
    }

    fn save(&mut self) -> Result<Vec<u8>, OutputError> {
        Ok(encode(&written_length(&self.path)?))
    }

    fn resume(&mut self, _run: &Context, saved: &[u8]) -> Result<(), OutputError> {
        self.length = decode(saved, &self.path)?;
        self.file = Some(reopen(&self.path, self.length)?);
        self.header_due = false;
        Ok(())
    }
}

/// The length of the file at `path` (bytes), all of it written.
pub fn written_length(path: &Path) -> Result<u64, OutputError> {
    Ok(std::fs::metadata(path)
        .map_err(|e| OutputError::new(path, e))?
        .len())
}

/// The file at `path` cut back to `length` bytes, open for appending; refused if it is shorter
/// (lost to a crash of the machine after the checkpoint was written).
pub fn reopen(path: &Path, length: u64) -> Result<File, OutputError> {
    let fail = |e| OutputError::new(path, e);
    let file = OpenOptions::new().append(true).open(path).map_err(fail)?;
    let found = file.metadata().map_err(fail)?.len();
    if found < length {
        let message = format!("holds {found} bytes, fewer than the {length} of the checkpoint");
        return Err(fail(std::io::Error::other(message)));
    }
    file.set_len(length).map_err(fail)?;
    Ok(file)
}

/// The first `count` rows of a `timeseries.csv`.
pub fn read_rows(path: &Path, count: usize) -> Result<Vec<Row>, OutputError> {
    let viscous = read_columns(path, &["E_visc"]).is_ok();
    let gravity = read_columns(path, &["E_g"]).is_ok();
    let ledger = columns(Extra { viscous, gravity });
    let mut names: Vec<&str> = FIRST.to_vec();
    names.extend(ledger.iter().map(|c| c.name));
    names.extend(LAST);
    names.extend(MICRO);
    let columns = read_columns(path, &names)?;
    let available = columns[0].len();
    if available < count {
        let message = format!("holds {available} rows, the checkpoint counts {count}");
        return Err(OutputError::new(path, std::io::Error::other(message)));
    }
    let ledger_at = FIRST.len();
    let last_at = ledger_at + ledger.len();
    Ok((0..count)
        .map(|k| {
            let value = |c: usize| columns[c][k];
            let energy = |name: &str| {
                value(
                    ledger_at
                        + ledger
                            .iter()
                            .position(|c| c.name == name)
                            .expect("a column"),
                )
            };
            Row {
                t: value(0),
                strain: value(1),
                pressure: value(2),
                applied_pressure: value(3),
                pressure_avg: value(4),
                strain_avg: value(5),
                piston_y: value(6),
                piston_velocity: value(7),
                ledger: Ledger {
                    kinetic: energy("E_k"),
                    rotational: energy("E_r"),
                    potential: energy("E_p"),
                    plastic: energy("E_pl"),
                    friction: energy("E_d"),
                    viscous: viscous.then(|| energy("E_visc")),
                    piston: energy("E_pis"),
                    gravity: gravity.then(|| energy("E_g")),
                    external_work: energy("W_ext"),
                },
                energy_error: value(last_at),
                contacts: value(last_at + 1) as usize,
                plastic_contacts: value(last_at + 2) as usize,
                max_approach_over_r: value(last_at + 3),
                micro: {
                    let at = last_at + LAST.len();
                    Micromechanics {
                        coordination: value(at),
                        rattlers: value(at + 1) as usize,
                        stress: [value(at + 2), value(at + 3), value(at + 4)],
                        fabric: [value(at + 5), value(at + 6), value(at + 7)],
                    }
                },
            }
        })
        .collect())
}

/// The recorder in memory: every row the run records, in order, as `timeseries.csv` would
/// hold them, for a program that runs a scene without a folder.
///
/// ```
/// use dem2d::prelude::*;
///
/// let (scene, path) = Scene::load("small", &["run.t_end=1e-4".into()])?;
/// let resolved = Resolved::new(&scene, &path)?;
/// let mut rows = Rows::default();
/// let summary = run(&resolved, &mut [&mut rows])?;
/// assert!(summary.stop_reason.completed());
/// // The columns of timeseries.csv, by name.
/// let columns = rows.columns();
/// let (name, times) = &columns[0];
/// assert_eq!(*name, "t");
/// assert_eq!(times.len(), rows.0.len());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Default)]
pub struct Rows(pub Vec<Row>);

impl Rows {
    /// The rows as columns: each column's name (`timeseries.csv`'s header) and its values.
    pub fn columns(&self) -> Vec<(&'static str, Vec<f64>)> {
        let Some(first) = self.0.first() else {
            return Vec::new();
        };
        let mut columns: Vec<(&'static str, Vec<f64>)> = first
            .columns()
            .into_iter()
            .map(|(name, _)| (name, Vec::with_capacity(self.0.len())))
            .collect();
        for row in &self.0 {
            for ((_, values), (_, value)) in columns.iter_mut().zip(row.columns()) {
                values.push(value);
            }
        }
        columns
    }
}

impl Observer for Rows {
    fn row(&mut self, row: &Row, _core: &Core) -> Result<(), OutputError> {
        self.0.push(*row);
        Ok(())
    }
}

/// Reads the columns `names` of a `timeseries.csv`, one vector each.
pub fn read_columns(path: &Path, names: &[&str]) -> Result<Vec<Vec<f64>>, OutputError> {
    read(path, names, false)
}

/// [`read_columns`], with an empty vector for a column the file does not have.
pub fn read_columns_where_present(
    path: &Path,
    names: &[&str],
) -> Result<Vec<Vec<f64>>, OutputError> {
    read(path, names, true)
}

fn read(path: &Path, names: &[&str], allow_missing: bool) -> Result<Vec<Vec<f64>>, OutputError> {
    let fail = |e: csv::Error| OutputError::new(path, std::io::Error::other(e));
    let mut reader = csv::Reader::from_path(path).map_err(fail)?;
    let header = reader.headers().map_err(fail)?.clone();
    let positions: Vec<Option<usize>> = names
        .iter()
        .map(|name| match header.iter().position(|h| h == *name) {
            None if !allow_missing => {
                let message = format!("no column {name}");
                Err(OutputError::new(path, std::io::Error::other(message)))
            }
            found => Ok(found),
        })
        .collect::<Result<_, _>>()?;
    let mut columns = vec![Vec::new(); names.len()];
    for (line, record) in reader.records().enumerate() {
        let record = record.map_err(fail)?;
        for ((column, k), name) in columns.iter_mut().zip(&positions).zip(names) {
            if let Some(k) = *k {
                let text = record.get(k).unwrap_or("");
                let value = text.parse().map_err(|_| {
                    let message = format!(
                        "row {} has {text:?} in column {name}, where a number belongs",
                        line + 1
                    );
                    OutputError::new(path, std::io::Error::other(message))
                })?;
                column.push(value);
            }
        }
    }
    Ok(columns)
}
