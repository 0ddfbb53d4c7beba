//! `forces.svg`: the force chains of a run at the peak of its averaged pressure
//! (`record.force_chains = true`). Each pressing pair is a line between the two centres, its
//! width proportional to F_n (the largest force drawn 6 px wide, forces below 0.5 % of it left
//! out, as the title says) and its shade from pale to dark blue with F_n, the key giving the
//! shades; pairs on the plastic branch at that moment are red and thicker. The figure is cropped
//! to the loaded region, from a little below the lowest contact drawn to the piston's face,
//! drawn as a heavy line.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::record::Row;
use crate::contact::law::Branch;
use crate::engine::Core;
use crate::report::plots::{segments, Segment};
use crate::run::checkpoint::{decode, encode};
use crate::run::{Context, Observer, OutputError, Summary};

/// The smallest force drawn, as a share of the largest.
const CUT_OFF: f64 = 0.005;

/// The colour of a contact carrying `share` of the largest force: from a pale blue to a dark
/// one, so that the chains that carry the load stand out.
fn shade(share: f64) -> [u8; 3] {
    let t = share.clamp(0.0, 1.0);
    let mix = |pale: f64, dark: f64| (pale + (dark - pale) * t).round() as u8;
    [mix(170.0, 8.0), mix(205.0, 48.0), mix(235.0, 107.0)]
}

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
        let (red, grey, piston) = ([214, 39, 40], [150, 150, 150], [40, 40, 40]);
        let top = peak.piston_y;
        let drawn: Vec<&(u32, u32, f64, bool)> = peak
            .contacts
            .iter()
            .filter(|c| c.2 >= CUT_OFF * largest)
            .collect();
        // The loaded region: from a little below the lowest drawn contact to the piston.
        let radius = run.resolved.scene.material.radius;
        let lowest = drawn
            .iter()
            .map(|c| peak.centres[c.0 as usize][1].min(peak.centres[c.1 as usize][1]))
            .fold(top, f64::min);
        let bottom = (lowest - 4.0 * radius).max(0.0);
        let mut lines: Vec<Segment> = [
            ((0.0, bottom), (0.0, top)),
            ((width, bottom), (width, top)),
            ((0.0, 0.0), (width, 0.0)),
        ]
        .into_iter()
        // The floor only when the cropped figure reaches it.
        .filter(|(from, to)| from.1 >= bottom && to.1 >= bottom)
        .map(|(from, to)| Segment {
            from,
            to,
            width: 2,
            colour: grey,
        })
        .collect();
        lines.push(Segment {
            from: (0.0, top),
            to: (width, top),
            width: 5,
            colour: piston,
        });
        // Elastic contacts coloured by F_n, the plastic ones red and thicker on top of them.
        let segment = |&&(i, j, force, plastic): &&(u32, u32, f64, bool)| {
            let ([xi, yi], [xj, yj]) = (peak.centres[i as usize], peak.centres[j as usize]);
            let share = force / largest;
            Segment {
                from: (xi, yi),
                to: (xj, yj),
                width: ((6.0 * share).round() as u32).max(1) + if plastic { 2 } else { 0 },
                colour: if plastic { red } else { shade(share) },
            }
        };
        lines.extend(drawn.iter().filter(|c| !c.3).map(segment));
        lines.extend(drawn.iter().filter(|c| c.3).map(segment));
        let title = format!(
            "{}: force chains at t = {:.3} ms, averaged pressure {:.3} MPa; contacts with F_n ≥ {} % \
             of the largest ({:.3e} N)",
            run.resolved.scene.label(),
            peak.time * 1e3,
            peak.pressure_avg * 1e-6,
            CUT_OFF * 100.0,
            largest
        );
        let key: Vec<(String, [u8; 3])> = [0.25, 0.5, 0.75, 1.0]
            .iter()
            .map(|&share| {
                (
                    format!("F_n = {:.0} % of the largest", share * 100.0),
                    shade(share),
                )
            })
            .chain([
                ("on the plastic branch".to_string(), red),
                ("the piston's face".to_string(), piston),
            ])
            .collect();
        let key: Vec<(&str, [u8; 3])> = key.iter().map(|(l, c)| (l.as_str(), *c)).collect();
        let margin = 0.02 * width;
        segments(
            &self.path,
            &title,
            -margin..width + margin,
            bottom - margin..top + margin,
            &lines,
            &key,
        )
        .map_err(|e| OutputError::new(&self.path, std::io::Error::other(e.message)))
    }
}
