//! A row of `sweep.csv`: the figures of a run (one table, [`figures`], naming each and where a
//! summary holds it), its outcome and its folder, written and read back to the bits.

use std::path::Path;

use super::Member;
use crate::engine::ledger::{columns, Extra, Ledger};
use crate::run::{RunError, Summary, COMMIT, VERSION};

/// A figure of a run, a column of `sweep.csv` and `sweep-mean.csv`: its name and where a
/// summary holds it.
#[derive(Clone, Copy)]
pub struct Figure {
    /// The column's name.
    pub name: &'static str,
    of: Source,
}

/// Where a [`Figure`] is read.
#[derive(Clone, Copy)]
enum Source {
    Summary(fn(&Summary) -> f64),
    Ledger(fn(&Ledger) -> f64),
}

impl Figure {
    /// The figure of the run `summary` reports.
    pub fn of(&self, summary: &Summary) -> f64 {
        match self.of {
            Source::Summary(of) => of(summary),
            Source::Ledger(of) => of(&summary.ledger),
        }
    }
}

/// The figures of a row after the key, the seed and the stop reason, in the order of
/// `sweep.csv`: those of P(ε), the ledger's columns but `E_total` (whose balance
/// `max_energy_error` reports) with `E_visc` and `E_g` (0 under a law without a dashpot and in a
/// scene without gravity, so that a sweep over `contact.law` has one table), the share of plastic pairs, the energy error, and the peak
/// of the averaged signal (the one Fig. 1 draws).
pub fn figures() -> Vec<Figure> {
    let summary = |name, of| Figure {
        name,
        of: Source::Summary(of),
    };
    let mut all = vec![
        summary("peak_pressure", |s| s.figures.peak_pressure),
        summary("strain_at_peak", |s| s.figures.strain_at_peak),
        summary("max_strain", |s| s.figures.max_strain),
        summary("residual_strain", |s| s.residual_strain),
    ];
    all.extend(
        columns(Extra::ALL)
            .into_iter()
            .filter(|c| c.name != "E_total")
            .map(|c| Figure {
                name: c.name,
                of: Source::Ledger(c.value),
            }),
    );
    all.extend([
        summary("plastic_pair_fraction", |s| s.plastic_pair_fraction),
        summary("max_energy_error", |s| s.max_energy_error),
        summary("peak_pressure_avg", |s| s.peak_pressure_avg),
        summary("strain_at_peak_avg", |s| s.strain_at_peak_avg),
    ]);
    all
}

/// The position of the figure `name` among [`figures`].
pub fn figure_index(name: &str) -> Option<usize> {
    figures().iter().position(|f| f.name == name)
}

/// One row of `sweep.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct Row {
    /// The swept key's value, as the sweep gives it.
    pub value: String,
    /// The packing's seed.
    pub seed: u64,
    /// Why the run stopped: its `stop_reason`, `error: …` for a run that could not start,
    /// [`NOT_RUN`] for one the sweep never started.
    pub stop_reason: String,
    /// What it measured; `None` for a run that could not start or never started.
    pub measured: Option<Measured>,
    /// What ran it, on what: the program's version and commit, the resolved scene's digest.
    pub provenance: Provenance,
    /// The run's folder, relative to the sweep folder; `None` for a run never started.
    pub folder: Option<String>,
}

/// The program and the scene of a run, for a paper to cite it by.
#[derive(Clone, Debug, PartialEq)]
pub struct Provenance {
    /// The program's version.
    pub version: String,
    /// The git commit it was built from, if known.
    pub commit: Option<String>,
    /// The resolved scene's digest ([`crate::scene::Scene::hash`]).
    pub scene_hash: String,
}

impl Provenance {
    /// This program, on `member`'s scene.
    fn of(member: &Member) -> Self {
        Provenance {
            version: VERSION.into(),
            commit: COMMIT.map(String::from),
            scene_hash: member.resolved.scene.hash(),
        }
    }
}

/// What a run of a sweep measured.
#[derive(Clone, Debug, PartialEq)]
pub struct Measured {
    /// Its [`figures`], in their order.
    pub figures: Vec<f64>,
    /// Wall-clock seconds of its stepping.
    pub wall_seconds: f64,
    /// Its elements × steps per wall-clock second.
    pub particle_steps_per_second: f64,
}

impl Row {
    pub(super) fn of(member: &Member, outcome: &Result<Summary, RunError>) -> Self {
        let (stop_reason, measured, provenance) = match outcome {
            Ok(s) => (
                s.stop_reason.to_string(),
                Some(Measured {
                    figures: figures().iter().map(|f| f.of(s)).collect(),
                    wall_seconds: s.wall_seconds,
                    particle_steps_per_second: s.particle_steps_per_second,
                }),
                Provenance {
                    version: s.version.clone(),
                    commit: s.commit.clone(),
                    scene_hash: s.scene_hash.clone(),
                },
            ),
            Err(e) => (format!("error: {e}"), None, Provenance::of(member)),
        };
        Row {
            value: member.value.clone(),
            seed: member.seed,
            stop_reason,
            measured,
            provenance,
            folder: Some(member.folder.clone()),
        }
    }

    /// The row of a member that never started (the sweep was interrupted first).
    pub(super) fn not_run(member: &Member) -> Self {
        Row {
            value: member.value.clone(),
            seed: member.seed,
            stop_reason: NOT_RUN.into(),
            measured: None,
            provenance: Provenance::of(member),
            folder: None,
        }
    }

    /// The row of a member that completed in its folder, made of its `summary.json` as
    /// [`Row::of`] makes it of the summary in memory (serde_json reads every f64 back to its
    /// bits); `None` unless the summary is there, readable and says "completed".
    pub(super) fn completed_in(member: &Member, folder: &Path) -> Option<Self> {
        let summary = Summary::read(&folder.join("summary.json")).ok()?;
        summary
            .stop_reason
            .completed()
            .then(|| Row::of(member, &Ok(summary)))
    }

    /// The row as the fields of `sweep.csv` ([`header`]): an empty field where it has nothing.
    pub fn fields(&self) -> Vec<String> {
        let mut fields = vec![
            self.value.clone(),
            self.seed.to_string(),
            self.stop_reason.clone(),
        ];
        match &self.measured {
            Some(m) => {
                fields.extend(m.figures.iter().map(f64::to_string));
                fields.push(m.wall_seconds.to_string());
                fields.push(m.particle_steps_per_second.to_string());
            }
            None => fields.extend((0..figures().len() + 2).map(|_| String::new())),
        }
        let p = &self.provenance;
        fields.extend([
            p.version.clone(),
            p.commit.clone().unwrap_or_default(),
            p.scene_hash.clone(),
            self.folder.clone().unwrap_or_default(),
        ]);
        fields
    }

    /// The row [`Row::fields`] wrote; why not, when `fields` is not such a row.
    pub fn parse(fields: &[&str]) -> Result<Self, String> {
        let count = figures().len();
        if fields.len() != count + 9 {
            return Err(format!(
                "has {} fields where a row of sweep.csv has {}",
                fields.len(),
                count + 9
            ));
        }
        let number = |text: &str| {
            text.parse::<f64>()
                .map_err(|_| format!("has {text:?} where a number belongs"))
        };
        let measured = if fields[3].is_empty() {
            None
        } else {
            Some(Measured {
                figures: fields[3..3 + count]
                    .iter()
                    .map(|t| number(t))
                    .collect::<Result<_, _>>()?,
                wall_seconds: number(fields[3 + count])?,
                particle_steps_per_second: number(fields[4 + count])?,
            })
        };
        Ok(Row {
            value: fields[0].to_string(),
            seed: fields[1]
                .parse()
                .map_err(|_| format!("has the seed {:?}", fields[1]))?,
            stop_reason: fields[2].to_string(),
            measured,
            provenance: Provenance {
                version: fields[5 + count].to_string(),
                commit: (!fields[6 + count].is_empty()).then(|| fields[6 + count].to_string()),
                scene_hash: fields[7 + count].to_string(),
            },
            folder: (!fields[8 + count].is_empty()).then(|| fields[8 + count].to_string()),
        })
    }

    /// True when the run was stopped by a signal, or never started because of one.
    pub fn interrupted(&self) -> bool {
        self.stop_reason == "interrupted" || self.stop_reason == NOT_RUN
    }

    /// True when the run reached its end.
    pub fn completed(&self) -> bool {
        self.stop_reason == "completed"
    }

    /// Figure `k` of [`figures`], if the run produced it.
    pub fn figure(&self, k: usize) -> Option<f64> {
        self.measured.as_ref().map(|m| m.figures[k])
    }

    /// The run's folder, relative to the sweep folder; empty for a run never started.
    pub fn folder(&self) -> &str {
        self.folder.as_deref().unwrap_or("")
    }
}

/// The stop reason of a member that never started.
pub const NOT_RUN: &str = "not run (interrupted)";

/// The header of `sweep.csv` for `key`.
pub fn header(key: &str) -> Vec<String> {
    let mut header = vec![key.to_string(), "packing.seed".into(), "stop_reason".into()];
    header.extend(figures().iter().map(|f| f.name.to_string()));
    header.extend(
        [
            "wall_seconds",
            "particle_steps_per_second",
            "version",
            "commit",
            "scene_hash",
            "folder",
        ]
        .map(String::from),
    );
    header
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_row_reads_back_from_its_fields_to_the_bits() {
        let count = figures().len();
        let rows = [
            Row {
                value: "1e9".into(),
                seed: 3,
                stop_reason: "completed".into(),
                measured: Some(Measured {
                    figures: (0..count).map(|k| 0.1 + k as f64 / 3.0).collect(),
                    wall_seconds: 1.0 / 7.0,
                    particle_steps_per_second: f64::INFINITY,
                }),
                provenance: Provenance {
                    version: "0.1.0".into(),
                    commit: Some("abc-dirty".into()),
                    scene_hash: "sha256:00".into(),
                },
                folder: Some("p_pl=1e9-seed3".into()),
            },
            Row {
                value: "inf".into(),
                seed: 1,
                stop_reason: "error: no".into(),
                measured: None,
                provenance: Provenance {
                    version: "0.1.0".into(),
                    commit: None,
                    scene_hash: "sha256:01".into(),
                },
                folder: Some("p_pl=inf-seed1".into()),
            },
        ];
        for row in rows {
            let fields = row.fields();
            assert_eq!(fields.len(), header("contact.p_pl").len());
            let texts: Vec<&str> = fields.iter().map(String::as_str).collect();
            assert_eq!(Row::parse(&texts).unwrap(), row);
        }
        assert!(Row::parse(&["1e9", "1"]).is_err());
    }
}
