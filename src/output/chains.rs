//! `forces.svg`: the force chains of a run at the peak of its averaged pressure
//! (`record.force_chains = true`). Each pressing pair is a line between the two centres, its
//! width proportional to F_n (the largest force drawn 6 px wide, forces below 0.5 % of it left
//! out); pairs on the plastic branch at that moment are red. The box and the piston's face are
//! outlined.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::record::Row;
use crate::contact::law::Branch;
use crate::engine::Core;
use crate::report::plots::{segments, Segment};
use crate::run::checkpoint::{decode, encode};
use crate::run::{Context, Observer, OutputError, Summary};

/// The state drawn: the centres and the pressing pairs (i, j, F_n, plastic).
#[derive(Serialize, Deserialize)]
struct Snapshot {
    time: f64,
    pressure_avg: f64,
    piston_y: f64,
    centres: Vec<[f64; 2]>,
    contacts: Vec<(u32, u32, f64, bool)>,
}

/// Keeps the state at the largest averaged pressure and draws it at the end.
pub struct ForceChains {
    path: PathBuf,
    peak: Option<Snapshot>,
}

impl ForceChains {
    /// `dir/forces.svg`.
    pub fn new(dir: &Path) -> Self {
        ForceChains {
            path: dir.join("forces.svg"),
            peak: None,
        }
    }
}

impl Observer for ForceChains {
    fn row(&mut self, row: &Row, core: &Core) -> Result<(), OutputError> {
        if self
            .peak
            .as_ref()
            .is_some_and(|p| p.pressure_avg >= row.pressure_avg)
        {
            return Ok(());
        }
        let contacts = core
            .pairs()
            .iter()
            .filter(|p| p.normal_force > 0.0)
            .map(|p| (p.i, p.j, p.normal_force, p.branch == Branch::Plastic))
            .collect();
        self.peak = Some(Snapshot {
            time: row.t,
            pressure_avg: row.pressure_avg,
            piston_y: row.piston_y,
            centres: (0..core.len()).map(|k| core.position(k)).collect(),
            contacts,
        });
        Ok(())
    }

    fn save(&mut self) -> Result<Vec<u8>, OutputError> {
        Ok(encode(&self.peak))
    }

    fn resume(&mut self, _run: &Context, saved: &[u8]) -> Result<(), OutputError> {
        self.peak = decode(saved, &self.path)?;
        Ok(())
    }

    fn finish(&mut self, run: &Context, _summary: &Summary) -> Result<(), OutputError> {
        let Some(peak) = &self.peak else {
            return Ok(());
        };
        let width = run.resolved.scene.packing.width;
        let largest = peak.contacts.iter().map(|c| c.2).fold(0.0, f64::max);
        let (blue, red, grey) = ([31, 119, 180], [214, 39, 40], [150, 150, 150]);
        let top = peak.piston_y;
        let mut lines: Vec<Segment> = [
            ((0.0, 0.0), (0.0, top)),
            ((width, 0.0), (width, top)),
            ((0.0, 0.0), (width, 0.0)),
            ((0.0, top), (width, top)),
        ]
        .into_iter()
        .map(|(from, to)| Segment {
            from,
            to,
            width: 2,
            colour: grey,
        })
        .collect();
        lines.extend(peak.contacts.iter().filter(|c| c.2 >= 0.005 * largest).map(
            |&(i, j, force, plastic)| {
                let ([xi, yi], [xj, yj]) = (peak.centres[i as usize], peak.centres[j as usize]);
                Segment {
                    from: (xi, yi),
                    to: (xj, yj),
                    width: ((6.0 * force / largest).round() as u32).max(1),
                    colour: if plastic { red } else { blue },
                }
            },
        ));
        let title = format!(
            "force chains at t = {:.3} ms, averaged pressure {:.3} MPa (largest F_n {:.3e} N)",
            peak.time * 1e3,
            peak.pressure_avg * 1e-6,
            largest
        );
        let margin = 0.02 * width;
        segments(
            &self.path,
            &title,
            -margin..width + margin,
            -margin..top + margin,
            &lines,
            &[("elastic", blue), ("plastic branch", red)],
        )
        .map_err(|e| OutputError::new(&self.path, std::io::Error::other(e.message)))
    }
}
