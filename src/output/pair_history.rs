//! Pair histories (the paper's Fig. 3): `pairs.csv` and `pair-I-J.svg` for the pairs of
//! `record.pairs`, and the choice of `record.pairs = "auto"`.
//!
//! `pairs.csv` has a row per pair every `record.pair_interval` (every step by default): `t, i,
//! j, approach, normal_force, shear_force, max_approach, residual_approach, branch` (δ, F_n,
//! F_s, δ_m, δ_k in m and N, each number in its shortest form, in e-notation when small or
//! large, as `timeseries.csv` writes them; the branch of eqs. 2–5 by the code the VTK frames
//! use, [`branch_code`]: 0 apart, 1 reloading, 2 elastic, 3 plastic). Unless
//! `record.pair_figures = false`, `pair-I-J.svg` draws F_n (kN) against t and
//! against δ (µm), each contact in its own colour and named with the δ_k it leaves (and a memory
//! reset by eq. 6 before it), with the law's yield force (the paper's F_pl) on both: each
//! contact in which the pair yields again starts from a larger δ_k.
//!
//! `"auto"` is the pair that entered the plastic branch in the most separate contacts (ties:
//! the lowest (i, j)), found by a first run of the same scene: runs are deterministic, so the
//! second run, which records it, repeats the first.

use std::collections::HashMap;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use super::record::{read_columns, reopen, written_length};
use crate::contact::law::Branch;
use crate::engine::Core;
use crate::report::plots::{grid, Panel, Series, PALETTE};
use crate::run::checkpoint::{decode, encode};
use crate::run::{run, Context, Observer, OutputError, RunError, Summary};
use crate::scene::{PairSelection, Resolved};

/// The branch's name, in the dumps.
pub(super) fn branch_name(branch: Branch) -> &'static str {
    match branch {
        Branch::Apart => "apart",
        Branch::Reloading => "reloading",
        Branch::Elastic => "elastic",
        Branch::Plastic => "plastic",
    }
}

/// The branch's code in `pairs.csv` and the VTK frames: 0 apart, 1 reloading, 2 elastic,
/// 3 plastic.
pub(super) fn branch_code(branch: Branch) -> i32 {
    match branch {
        Branch::Apart => 0,
        Branch::Reloading => 1,
        Branch::Elastic => 2,
        Branch::Plastic => 3,
    }
}

/// One sample of a pair.
#[derive(Clone, Copy, Debug)]
struct Sample {
    t: f64,
    approach: f64,
    normal_force: f64,
    /// δ_k, what the pair remembers.
    residual_approach: f64,
}

/// Writes the histories of some pairs.
pub struct PairRecorder {
    dir: PathBuf,
    pairs: Vec<(u32, u32)>,
    /// Steps between rows.
    every: u64,
    /// Whether `pair-I-J.svg` is drawn (and so the samples kept).
    figures: bool,
    writer: Option<BufWriter<File>>,
    samples: Vec<Vec<Sample>>,
}

impl PairRecorder {
    /// Records `pairs` (element indices, any order) into folder `dir`, a row every `every`
    /// steps (at least 1), with their figures when `figures`.
    pub fn new(dir: &Path, pairs: &[[u32; 2]], every: u64, figures: bool) -> Self {
        PairRecorder {
            dir: dir.to_path_buf(),
            pairs: pairs.iter().map(|&[a, b]| (a.min(b), a.max(b))).collect(),
            every: every.max(1),
            figures,
            writer: None,
            samples: vec![Vec::new(); pairs.len()],
        }
    }

    fn path(&self) -> PathBuf {
        self.dir.join("pairs.csv")
    }

    fn record(&mut self, core: &Core) -> Result<(), OutputError> {
        let path = self.path();
        let writer = self.writer.as_mut().expect("rows come after the start");
        for (k, &(i, j)) in self.pairs.iter().enumerate() {
            let state = core.pair_state(i, j).unwrap_or_default();
            let (approach, normal_force, branch) = match core.pair(i, j) {
                Some(p) => (p.approach, p.normal_force, p.branch),
                None => {
                    let ([xi, yi], [xj, yj]) =
                        (core.position(i as usize), core.position(j as usize));
                    (
                        core.approach_of(i as usize, j as usize, (xi - xj).hypot(yi - yj)),
                        0.0,
                        Branch::Apart,
                    )
                }
            };
            let (max_approach, residual_approach) = core.law().loading(&state);
            let mut number = ryu::Buffer::new();
            let mut cell = |x: f64| number.format(x).to_string();
            writeln!(
                writer,
                "{},{i},{j},{},{},{},{},{},{}",
                cell(core.time()),
                cell(approach),
                cell(normal_force),
                cell(state.shear_force),
                cell(max_approach),
                cell(residual_approach),
                branch_code(branch)
            )
            .map_err(|e| OutputError::new(&path, e))?;
            if !self.figures {
                continue;
            }
            self.samples[k].push(Sample {
                t: core.time(),
                approach,
                normal_force,
                residual_approach,
            });
        }
        Ok(())
    }
}

impl Observer for PairRecorder {
    fn start(&mut self, _run: &Context) -> Result<(), OutputError> {
        if self.pairs.is_empty() {
            return Ok(());
        }
        let path = self.path();
        let mut writer =
            BufWriter::new(File::create(&path).map_err(|e| OutputError::new(&path, e))?);
        writeln!(
            writer,
            "t,i,j,approach,normal_force,shear_force,max_approach,residual_approach,branch"
        )
        .map_err(|e| OutputError::new(&path, e))?;
        self.writer = Some(writer);
        Ok(())
    }

    fn step(&mut self, core: &Core) -> Result<(), OutputError> {
        if self.writer.is_some() && core.steps().is_multiple_of(self.every) {
            self.record(core)?;
        }
        Ok(())
    }

    fn save(&mut self) -> Result<Vec<u8>, OutputError> {
        let path = self.path();
        let Some(writer) = self.writer.as_mut() else {
            return Ok(Vec::new());
        };
        writer.flush().map_err(|e| OutputError::new(&path, e))?;
        Ok(encode(&written_length(&path)?))
    }

    /// Cuts `pairs.csv` back to its length at the checkpoint and reads the samples back.
    fn resume(&mut self, _run: &Context, saved: &[u8]) -> Result<(), OutputError> {
        if self.pairs.is_empty() {
            return Ok(());
        }
        let path = self.path();
        let file = reopen(&path, decode(saved, &path)?)?;
        self.writer = Some(BufWriter::new(file));
        if !self.figures {
            return Ok(());
        }
        let [t, i, j, approach, normal_force, residual] = <[Vec<f64>; 6]>::try_from(read_columns(
            &path,
            &[
                "t",
                "i",
                "j",
                "approach",
                "normal_force",
                "residual_approach",
            ],
        )?)
        .expect("six columns");
        for k in 0..t.len() {
            let pair = (i[k] as u32, j[k] as u32);
            if let Some(slot) = self.pairs.iter().position(|&p| p == pair) {
                self.samples[slot].push(Sample {
                    t: t[k],
                    approach: approach[k],
                    normal_force: normal_force[k],
                    residual_approach: residual[k],
                });
            }
        }
        Ok(())
    }

    fn finish(&mut self, run: &Context, _summary: &Summary) -> Result<(), OutputError> {
        let Some(mut writer) = self.writer.take() else {
            return Ok(());
        };
        writer
            .flush()
            .map_err(|e| OutputError::new(&self.path(), e))?;
        if !self.figures {
            return Ok(());
        }
        let yield_force = run.resolved.law().yield_force();
        for (&(i, j), samples) in self.pairs.iter().zip(&self.samples) {
            let path = self.dir.join(format!("pair-{i}-{j}.svg"));
            let (panels, legend) = contact_figure(samples, yield_force);
            grid(
                &path,
                &format!("{}: pair ({i}, {j})", run.resolved.scene.label()),
                &panels,
                (2, false),
                &legend,
            )
            .map_err(|e| OutputError::new(&path, std::io::Error::other(e.message)))?;
        }
        Ok(())
    }
}

/// The two panels of Fig. 3 and their legend: F_n (kN) against time, cropped to the contacts,
/// and against δ (µm), each contact (a run of samples pressing, reaching a hundredth of the
/// largest force) in its own colour, named with the δ_k it ends with and whether eq. (6) reset
/// the memory before it; the yield force on both.
fn contact_figure(samples: &[Sample], yield_force: f64) -> (Vec<Panel>, Vec<Series>) {
    let all: Vec<&[Sample]> = samples
        .split(|s| s.normal_force <= 0.0)
        .filter(|c| !c.is_empty())
        .collect();
    // The touches a deposition leaves (10⁻¹³ N) would stretch the time axis over the whole run:
    // the contacts drawn are those that reach a hundredth of the largest force.
    let peak = |c: &[Sample]| c.iter().map(|s| s.normal_force).fold(0.0, f64::max);
    let largest = all.iter().map(|c| peak(c)).fold(0.0, f64::max);
    let contacts: Vec<&[Sample]> = all
        .iter()
        .copied()
        .filter(|c| peak(c) >= 0.01 * largest)
        .collect();
    let touches = all.len() - contacts.len();
    let (mut in_time, mut in_approach, mut legend) = (Vec::new(), Vec::new(), Vec::new());
    let mut remembered = 0.0;
    for (k, contact) in contacts.iter().enumerate() {
        let colour = PALETTE[k % PALETTE.len()];
        let first = contact[0];
        let last = contact[contact.len() - 1];
        let reset = remembered > 0.0 && first.residual_approach == 0.0;
        remembered = last.residual_approach;
        let label = format!(
            "contact {}: δ_k → {:.3} µm{}",
            k + 1,
            last.residual_approach * 1e6,
            if reset { " (memory reset, eq. 6)" } else { "" }
        );
        let series = |points: Vec<(f64, f64)>| Series {
            label: label.clone(),
            colour,
            width: if reset { 3 } else { 2 },
            points,
        };
        in_time.push(series(
            contact
                .iter()
                .map(|s| (s.t * 1e3, s.normal_force * 1e-3))
                .collect(),
        ));
        in_approach.push(series(
            contact
                .iter()
                .map(|s| (s.approach * 1e6, s.normal_force * 1e-3))
                .collect(),
        ));
        legend.push(series(Vec::new()));
    }
    let span = |points: &mut dyn Iterator<Item = f64>| {
        points.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(x), hi.max(x))
        })
    };
    let level = |lines: &[Series]| {
        let (lo, hi) = span(&mut lines.iter().flat_map(|l| l.points.iter().map(|p| p.0)));
        (lo < hi && yield_force.is_finite()).then(|| Series {
            label: format!("yield force F_pl = {:.4} kN", yield_force * 1e-3),
            colour: [120, 120, 120],
            width: 1,
            points: vec![(lo, yield_force * 1e-3), (hi, yield_force * 1e-3)],
        })
    };
    if let Some(line) = level(&in_time) {
        in_time.push(line.clone());
        in_approach.extend(level(&in_approach));
        legend.push(line);
    }
    let panels = vec![
        Panel {
            caption: match touches {
                0 => "normal force against time".into(),
                n => format!("F_n against time ({n} touches < 1 % of the peak left out)"),
            },
            x_label: "time (ms)".into(),
            y_label: "F_n (kN)".into(),
            lines: in_time,
            marks: Vec::new(),
        },
        Panel {
            caption: "normal force against approach".into(),
            x_label: "approach δ (µm)".into(),
            y_label: "F_n (kN)".into(),
            lines: in_approach,
            marks: Vec::new(),
        },
    ];
    (panels, legend)
}

/// Counts, for every pair, the separate contacts in which it entered the plastic branch.
#[derive(Debug, Default)]
struct PlasticEpisodes {
    /// (contacts that went plastic, plastic in the current contact).
    pairs: HashMap<(u32, u32), (u32, bool)>,
}

impl Observer for PlasticEpisodes {
    fn step(&mut self, core: &Core) -> Result<(), OutputError> {
        for p in core.pairs() {
            let plastic = p.branch == Branch::Plastic;
            if plastic {
                let entry = self.pairs.entry((p.i, p.j)).or_default();
                if !entry.1 {
                    *entry = (entry.0 + 1, true);
                }
            } else if !p.state.touching {
                if let Some(entry) = self.pairs.get_mut(&(p.i, p.j)) {
                    entry.1 = false;
                }
            }
        }
        Ok(())
    }
}

/// `resolved` with `record.pairs = "auto"` replaced by the pair it stands for (none if no pair
/// yields), found by running the scene once.
pub fn choose_pairs(resolved: &Resolved) -> Result<Resolved, RunError> {
    let mut chosen = resolved.clone();
    if chosen.scene.record.pairs != PairSelection::Auto {
        return Ok(chosen);
    }
    let mut episodes = PlasticEpisodes::default();
    run(resolved, &mut [&mut episodes])?;
    let best = episodes
        .pairs
        .iter()
        .map(|(&(i, j), &(count, _))| (count, std::cmp::Reverse((i, j))))
        .max()
        .map(|(_, std::cmp::Reverse((i, j)))| [i, j]);
    chosen.scene.record.pairs = PairSelection::Listed(best.into_iter().collect());
    Ok(chosen)
}
