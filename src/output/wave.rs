//! The wave along a column (`packing.kind = "column"`, the `chain-impact` experiment): every
//! contact's peak force and when it came, followed at every step, and the wave's speed from
//! those times (docs/model.md §15).
//!
//! The column's contacts are the pairs (k, k+1) of neighbours, numbered from the struck end,
//! the top: contact n joins the n-th and (n+1)-th elements from the top, at depth
//! `d_n = h_0 − (y_k + y_{k+1})/2` below the column's top h_0 at t = 0. Each step the contact's
//! normal force is read until the first wave has passed it (the force below half its peak:
//! what comes after, a reflection from the floor, is another wave); its largest value, and the
//! force a step before and a step after it, place the peak's time by the vertex of the parabola
//! through the three, `t* = t_p + ½·dt·(F₋ − F₊)/(F₋ − 2F_p + F₊)`, well inside a step.
//!
//! * `wave.csv`: `contact, depth, peak_force, peak_time, passed` (m, N, s; `passed` 1 when the
//!   wave had passed the contact by the end of the run), from the top down;
//! * `wave.json`: `speed`, the least-squares slope of depth against peak time over the middle
//!   three fifths of the column (where the wave has formed and has not yet met the floor; the
//!   contacts it has passed), and
//!   `speed_first`, `speed_second`, the same over each half of that span; with `contacts` and
//!   `span` (the first and last contact fitted);
//! * `wave.svg`: the peak force against depth.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::engine::Core;
use crate::report::plots::{line_chart, Series, PALETTE};
use crate::run::checkpoint::{decode, encode};
use crate::run::{Context, Observer, OutputError, Summary};
use crate::studies::statistics::slope;

/// One contact's peak so far.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
struct Peak {
    /// The force at the first step read: a static load (under gravity) the wave adds to.
    preload: Option<f64>,
    /// The largest normal force (N).
    force: f64,
    /// When it was read (s).
    time: f64,
    /// The force a step before it.
    before: f64,
    /// The force a step after it, once read.
    after: Option<f64>,
    /// The force at the last step.
    last: f64,
    /// Whether the wave has passed: the force fell back below the preload plus half the
    /// wave's rise, a rise of at least a hundredth of the largest in the column. What comes
    /// later (a reflection from the floor, the striker again) is not this wave.
    passed: bool,
}

impl Peak {
    /// Takes the force at `time`; `largest` is the largest rise any contact of the column has
    /// had so far.
    fn read(&mut self, force: f64, time: f64, largest: f64) {
        let Some(preload) = self.preload else {
            *self = Peak {
                preload: Some(force),
                force,
                time,
                before: force,
                after: None,
                last: force,
                passed: false,
            };
            return;
        };
        if self.passed {
            return;
        }
        if force > self.force {
            *self = Peak {
                preload: Some(preload),
                force,
                time,
                before: self.last,
                after: None,
                last: force,
                passed: false,
            };
        } else {
            if self.after.is_none() && self.force > preload {
                self.after = Some(force);
            }
            self.last = force;
            let rise = self.force - preload;
            self.passed = rise > 0.0 && rise >= 0.01 * largest && force < preload + 0.5 * rise;
        }
    }

    /// How far the force rose above its preload.
    fn rise(&self) -> f64 {
        self.force - self.preload.unwrap_or(0.0)
    }

    /// The peak's time by the parabola through the three samples around it, `dt` apart; the
    /// time of the largest sample itself while the one after it is not read yet.
    fn vertex(&self, dt: f64) -> f64 {
        let Some(after) = self.after else {
            return self.time;
        };
        let curvature = self.before - 2.0 * self.force + after;
        if curvature < 0.0 {
            self.time + 0.5 * dt * (self.before - after) / curvature
        } else {
            self.time
        }
    }
}

/// What the wave observer keeps between steps.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
struct State {
    peaks: Vec<Peak>,
}

/// The wave observer of a column run.
pub struct Wave {
    dir: PathBuf,
    /// The pairs (k, k+1) from the top down, and each one's depth (m).
    contacts: Vec<(u32, u32, f64)>,
    dt: f64,
    state: State,
}

impl Wave {
    /// The wave of the column run in folder `dir`.
    pub fn new(dir: &Path) -> Self {
        Wave {
            dir: dir.to_path_buf(),
            contacts: Vec::new(),
            dt: 0.0,
            state: State::default(),
        }
    }

    fn contacts_of(run: &Context) -> Vec<(u32, u32, f64)> {
        let centres = &run.resolved.centres;
        let mut order: Vec<usize> = (0..centres.len()).collect();
        order.sort_by(|&a, &b| centres[b][1].total_cmp(&centres[a][1]));
        let top = run.resolved.initial_piston_y();
        order
            .windows(2)
            .map(|w| {
                let (upper, lower) = (w[0], w[1]);
                let depth = top - 0.5 * (centres[upper][1] + centres[lower][1]);
                (upper.min(lower) as u32, upper.max(lower) as u32, depth)
            })
            .collect()
    }

    fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }
}

/// `wave.json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Speeds {
    /// The wave's speed over the middle three fifths of the column (m/s).
    pub speed: f64,
    /// Over the first half of that span.
    pub speed_first: f64,
    /// Over its second half.
    pub speed_second: f64,
    /// Contacts of the column.
    pub contacts: usize,
    /// The first and the last contact fitted (0 is the top one).
    pub span: [usize; 2],
}

/// The speeds of a wave whose contact n at `depth[n]` peaked at `time[n]`, over the contacts of
/// the span it has `passed`; `None` when fewer than ten of them did.
pub fn speeds(depth: &[f64], time: &[f64], passed: &[bool]) -> Option<Speeds> {
    let n = depth.len();
    let span = [n / 5, n - n / 5];
    let points: Vec<(f64, f64)> = (span[0]..span[1])
        .filter(|&k| passed[k])
        .map(|k| (time[k], depth[k]))
        .collect();
    if points.len() < 10 {
        return None;
    }
    let half = points.len() / 2;
    Some(Speeds {
        speed: slope(&points)?,
        speed_first: slope(&points[..half])?,
        speed_second: slope(&points[half..])?,
        contacts: n,
        span: [span[0], span[1] - 1],
    })
}

impl Observer for Wave {
    fn start(&mut self, run: &Context) -> Result<(), OutputError> {
        self.contacts = Self::contacts_of(run);
        self.dt = run.resolved.dt;
        self.state.peaks = vec![Peak::default(); self.contacts.len()];
        Ok(())
    }

    fn step(&mut self, core: &Core) -> Result<(), OutputError> {
        let time = core.time();
        let largest = self.state.peaks.iter().map(Peak::rise).fold(0.0, f64::max);
        for (&(i, j, _), peak) in self.contacts.iter().zip(&mut self.state.peaks) {
            let force = core.pair(i, j).map_or(0.0, |p| p.normal_force);
            peak.read(force, time, largest);
        }
        Ok(())
    }

    fn finish(&mut self, _run: &Context, _summary: &Summary) -> Result<(), OutputError> {
        let csv = self.path("wave.csv");
        let fail = |path: &Path, e: std::io::Error| OutputError::new(path, e);
        let mut text = String::from("contact,depth,peak_force,peak_time,passed\n");
        let (mut depth, mut time, mut force, mut passed) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for (n, (&(_, _, d), peak)) in self.contacts.iter().zip(&self.state.peaks).enumerate() {
            let t = peak.vertex(self.dt);
            text.push_str(&format!(
                "{n},{d},{},{t},{}\n",
                peak.force,
                u8::from(peak.passed)
            ));
            depth.push(d);
            time.push(t);
            force.push(peak.force);
            passed.push(peak.passed);
        }
        std::fs::write(&csv, text).map_err(|e| fail(&csv, e))?;
        if let Some(speeds) = speeds(&depth, &time, &passed) {
            let json = self.path("wave.json");
            let text = serde_json::to_string_pretty(&speeds).expect("speeds serialize");
            std::fs::write(&json, text + "\n").map_err(|e| fail(&json, e))?;
        }
        let svg = self.path("wave.svg");
        let line = Series {
            label: "largest F_n of each contact".into(),
            colour: PALETTE[0],
            width: 2,
            points: depth
                .iter()
                .zip(&force)
                .map(|(&d, &f)| (d, f * 1e-3))
                .collect(),
        };
        line_chart(
            &svg,
            "the wave along the column: each contact's peak force",
            "depth below the struck end (m)",
            "peak normal force (kN)",
            &[line],
            &[],
        )
        .map_err(|e| fail(&svg, std::io::Error::other(e.message)))
    }

    fn save(&mut self) -> Result<Vec<u8>, OutputError> {
        Ok(encode(&self.state))
    }

    fn resume(&mut self, run: &Context, saved: &[u8]) -> Result<(), OutputError> {
        self.contacts = Self::contacts_of(run);
        self.dt = run.resolved.dt;
        self.state = decode(saved, &self.path("checkpoint.bin"))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_vertex_of_a_sampled_parabola_is_its_peak() {
        // F(t) = 5 − (t − 0.37)² sampled at whole t: the vertex is found at 0.37 exactly.
        let mut peak = Peak::default();
        for k in -3..=4 {
            let t = k as f64;
            peak.read(5.0 - (t - 0.37) * (t - 0.37), t, 0.0);
        }
        assert!(peak.passed);
        assert!(
            (peak.vertex(1.0) - 0.37).abs() < 1e-12,
            "{}",
            peak.vertex(1.0)
        );
        // A preload the wave adds to: it passes once back under half its rise above it.
        let mut loaded = Peak::default();
        for (t, force) in [
            (0.0, 10.0),
            (1.0, 14.0),
            (2.0, 18.0),
            (3.0, 15.0),
            (4.0, 13.0),
        ] {
            loaded.read(force, t, 8.0);
            assert_eq!(loaded.passed, t == 4.0, "{t}");
        }
        // A rise under a hundredth of the column's largest is not the wave.
        let mut faint = Peak::default();
        for (t, force) in [(0.0, 0.0), (1.0, 0.5), (2.0, 0.0)] {
            faint.read(force, t, 100.0);
        }
        assert!(!faint.passed);
    }

    #[test]
    fn a_wave_at_constant_speed_is_measured_at_it() {
        let depth: Vec<f64> = (0..50).map(|k| 0.02 * k as f64).collect();
        let time: Vec<f64> = depth.iter().map(|d| 1e-4 + d / 321.0).collect();
        let s = speeds(&depth, &time, &[true; 50]).unwrap();
        for v in [s.speed, s.speed_first, s.speed_second] {
            assert!((v / 321.0 - 1.0).abs() < 1e-12, "{v}");
        }
        assert_eq!(s.span, [10, 39]);
    }
}
