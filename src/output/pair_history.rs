//! Pair histories (the paper's Fig. 3): `pairs.csv` and `pair-I-J.svg` for the pairs of
//! `record.pairs`, and the choice of `record.pairs = "auto"`.
//!
//! `pairs.csv` has a row per step and pair: `t, i, j, approach, normal_force, shear_force,
//! max_approach, residual_approach, branch` (δ, F_n, F_s, δ_m, δ_k in m and N; the branch of
//! eq. 2–5: apart, reloading, elastic or plastic). `pair-I-J.svg` draws F_n against t, and F_n
//! against δ with the law's yield force (the paper's F_pl) as a horizontal line: each contact in which the pair
//! yields again starts from a larger δ_k.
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
use crate::contact::pair::approach;
use crate::engine::Core;
use crate::report::plots::{grid, Panel, Series};
use crate::run::checkpoint::{decode, encode};
use crate::run::{run, Context, Observer, OutputError, RunError, Summary};
use crate::scene::{PairSelection, Resolved};

/// The branch's name in `pairs.csv`.
fn branch_name(branch: Branch) -> &'static str {
    match branch {
        Branch::Apart => "apart",
        Branch::Reloading => "reloading",
        Branch::Elastic => "elastic",
        Branch::Plastic => "plastic",
    }
}

/// One sample of a pair.
#[derive(Clone, Copy, Debug)]
struct Sample {
    t: f64,
    approach: f64,
    normal_force: f64,
}

/// Writes the histories of some pairs.
pub struct PairRecorder {
    dir: PathBuf,
    pairs: Vec<(u32, u32)>,
    writer: Option<BufWriter<File>>,
    samples: Vec<Vec<Sample>>,
}

impl PairRecorder {
    /// Records `pairs` (element indices, any order) into folder `dir`.
    pub fn new(dir: &Path, pairs: &[[u32; 2]]) -> Self {
        PairRecorder {
            dir: dir.to_path_buf(),
            pairs: pairs.iter().map(|&[a, b]| (a.min(b), a.max(b))).collect(),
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
                        approach(core.law().radius(), (xi - xj).hypot(yi - yj)),
                        0.0,
                        Branch::Apart,
                    )
                }
            };
            let (max_approach, residual_approach) = core.law().loading(&state);
            writeln!(
                writer,
                "{},{i},{j},{approach},{normal_force},{},{max_approach},{residual_approach},{}",
                core.time(),
                state.shear_force,
                branch_name(branch)
            )
            .map_err(|e| OutputError::new(&path, e))?;
            self.samples[k].push(Sample {
                t: core.time(),
                approach,
                normal_force,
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
        if self.writer.is_some() {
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
        let [t, i, j, approach, normal_force] = <[Vec<f64>; 5]>::try_from(read_columns(
            &path,
            &["t", "i", "j", "approach", "normal_force"],
        )?)
        .expect("five columns");
        for k in 0..t.len() {
            let pair = (i[k] as u32, j[k] as u32);
            if let Some(slot) = self.pairs.iter().position(|&p| p == pair) {
                self.samples[slot].push(Sample {
                    t: t[k],
                    approach: approach[k],
                    normal_force: normal_force[k],
                });
            }
        }
        self.writer = Some(BufWriter::new(file));
        Ok(())
    }

    fn finish(&mut self, run: &Context, _summary: &Summary) -> Result<(), OutputError> {
        let Some(mut writer) = self.writer.take() else {
            return Ok(());
        };
        writer
            .flush()
            .map_err(|e| OutputError::new(&self.path(), e))?;
        let yield_force = run.resolved.law().yield_force();
        for (&(i, j), samples) in self.pairs.iter().zip(&self.samples) {
            let force_time = Series {
                label: "F_n".into(),
                colour: [31, 119, 180],
                width: 2,
                points: samples
                    .iter()
                    .map(|s| (s.t * 1e3, s.normal_force))
                    .collect(),
            };
            let touching: Vec<&Sample> = samples.iter().filter(|s| s.normal_force > 0.0).collect();
            let mut force_approach = vec![Series {
                label: "F_n(δ)".into(),
                colour: [31, 119, 180],
                width: 2,
                points: touching
                    .iter()
                    .map(|s| (s.approach, s.normal_force))
                    .collect(),
            }];
            if yield_force.is_finite() {
                let (lo, hi) = touching
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
                        (lo.min(s.approach), hi.max(s.approach))
                    });
                if lo < hi {
                    force_approach.push(Series {
                        label: format!("yield force {yield_force:.4e} N"),
                        colour: [214, 39, 40],
                        width: 1,
                        points: vec![(lo, yield_force), (hi, yield_force)],
                    });
                }
            }
            let panels = [
                Panel {
                    caption: "normal force against time".into(),
                    x_label: "time (ms)".into(),
                    y_label: "F_n (N)".into(),
                    lines: vec![force_time],
                },
                Panel {
                    caption: "normal force against approach".into(),
                    x_label: "approach δ (m)".into(),
                    y_label: "F_n (N)".into(),
                    lines: force_approach,
                },
            ];
            let path = self.dir.join(format!("pair-{i}-{j}.svg"));
            grid(&path, &format!("pair ({i}, {j})"), &panels, false)
                .map_err(|e| OutputError::new(&path, std::io::Error::other(e.message)))?;
        }
        Ok(())
    }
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
