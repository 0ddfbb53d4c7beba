//! `dem2d tradeoff`: what each step size buys. The scene runs at several multiples of its
//! automatic time step (`--dt-factors`), on each engine and, with `--seeds`, on several
//! packings; the finest run of each engine and packing is the reference of the others.
//!
//! Each engine's runs are a sweep of `run.dt` ([`super::sweep`]) in `DIR/ENGINE/`. `tradeoff.csv`
//! has one row per engine and factor:
//!
//! `engine, dt_factor, dt, steps, wall_seconds, particle_steps_per_second, max_energy_error,
//! dev_max_strain, dev_residual_strain, dev_peak_pressure, dev_E_pl, dev_E_d, dev_W_ext,
//! dev_pressure_curve`, and with seeds `spread_…` of the same figures,
//!
//! where `dev_F = |F − F_ref|/|F_ref|` (0 when both are 0) averaged over the packings,
//! `dev_pressure_curve` is the largest difference of the averaged pressure from the
//! reference's over the reference's rows (the other run interpolated linearly in time) over the
//! reference's peak, and `spread_F` is the standard deviation of F between packings at that factor
//! over its mean: a deviation smaller than the spread is chaos, not the step size. Timing and
//! energy error are means over the packings. `tradeoff.json` adds the convergence order of the
//! energy error (the least-squares slope of log max_energy_error against log dt), and
//! `tradeoff.svg` draws the deviation of the pressure curve and the energy error against the
//! wall time, one series per engine: the front to choose a step from.

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::statistics::{mean_and_std, slope};
use super::sweep::{figure_index, figures, members, sweep, Definition, Figure, Row, Shard};
use super::Execution;
use crate::engine::EngineKind;
use crate::output::folder::default_folder;
use crate::output::record::read_columns;
use crate::report::plots::{grid, Mark, Panel, Series, PALETTE};
use crate::run::{OutputError, RunError, Summary};
use crate::scene::{engine_setting, setting_key, DerivedFrom, InputError, Resolved, Scene};

/// The figures compared with the reference run, among the sweep's ([`figures`]).
const FIGURES: [&str; 6] = [
    "max_strain",
    "residual_strain",
    "peak_pressure",
    "E_pl",
    "E_d",
    "W_ext",
];

/// What to run.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The scene file.
    pub scene: PathBuf,
    /// `--set` overrides.
    pub overrides: Vec<String>,
    /// Engines, in order.
    pub engines: Vec<EngineKind>,
    /// Multiples of the automatic step.
    pub factors: Vec<f64>,
    /// Packings per factor.
    pub seeds: u32,
}

impl Plan {
    /// The engines a trade-off compares unless told: both, the reference first.
    pub const ENGINES: [EngineKind; 2] = [EngineKind::Reference, EngineKind::Rapier];

    /// Where the trade-off writes unless told: `runs/NAME-tradeoff`, NAME the scene file's
    /// stem.
    pub fn default_out(&self) -> PathBuf {
        default_folder(&self.scene, "-tradeoff")
    }
}

/// One engine's convergence.
#[derive(Clone, Debug, Serialize)]
pub struct Convergence {
    /// The engine.
    pub engine: EngineKind,
    /// Least-squares slope of log(max_energy_error) against log(dt); `None` with fewer than
    /// two factors that have an energy error.
    pub energy_error_order: Option<f64>,
}

/// One row of `tradeoff.csv`.
#[derive(Clone, Debug)]
pub struct Line {
    /// The engine.
    pub engine: EngineKind,
    /// The factor.
    pub factor: f64,
    /// Its values, after `engine` and `dt_factor` (in the order of [`header`]); `None` where
    /// it has none (no run of the factor gave the figure).
    pub values: Vec<Option<f64>>,
}

/// The header of `tradeoff.csv`.
pub fn header(seeds: u32) -> Vec<String> {
    let mut header: Vec<String> = [
        "engine",
        "dt_factor",
        "dt",
        "steps",
        "wall_seconds",
        "particle_steps_per_second",
        "max_energy_error",
    ]
    .map(String::from)
    .to_vec();
    header.extend(FIGURES.iter().map(|name| format!("dev_{name}")));
    header.push("dev_pressure_curve".into());
    if seeds > 1 {
        header.extend(FIGURES.iter().map(|name| format!("spread_{name}")));
    }
    header
}

/// Reads a member's summary.
fn summary(folder: &Path) -> Option<Summary> {
    Summary::read(&folder.join("summary.json")).ok()
}

fn relative(a: f64, reference: f64) -> f64 {
    if a == reference {
        0.0
    } else {
        (a - reference).abs() / reference.abs()
    }
}

/// Largest |P_avg − P_avg,ref| over the reference's rows, over the reference's peak.
fn curve_deviation(run: &Path, reference: &Path) -> Option<f64> {
    let names = ["t", "pressure_avg"];
    let a = read_columns(&run.join("timeseries.csv"), &names).ok()?;
    let r = read_columns(&reference.join("timeseries.csv"), &names).ok()?;
    let peak = r[1].iter().fold(0.0f64, |m, &p| m.max(p.abs()));
    let at = |t: f64| -> Option<f64> {
        let k = a[0].partition_point(|&x| x < t);
        if k == 0 || k >= a[0].len() {
            return (k < a[0].len() && a[0][k] == t).then(|| a[1][k]);
        }
        let (t0, t1) = (a[0][k - 1], a[0][k]);
        let w = (t - t0) / (t1 - t0);
        Some(a[1][k - 1] * (1.0 - w) + a[1][k] * w)
    };
    let largest = r[0]
        .iter()
        .zip(&r[1])
        .filter_map(|(&t, &p)| at(t).map(|q| (q - p).abs()))
        .fold(0.0, f64::max);
    (peak > 0.0).then(|| largest / peak)
}

/// Runs the plan into `out` and writes `tradeoff.csv`, `tradeoff.json` and `tradeoff.svg`;
/// returns the rows, the convergence and how many runs did not complete (left out of the rows).
pub fn tradeoff(
    plan: &Plan,
    out: &Path,
    execution: &Execution,
) -> Result<(Vec<Line>, Vec<Convergence>, usize), RunError> {
    if plan.factors.iter().any(|f| !(*f > 0.0 && f.is_finite())) || plan.factors.is_empty() {
        return Err(InputError::new(
            "command line",
            "--dt-factors",
            "give one or more finite factors > 0, e.g. 1,2,4,8",
        )
        .into());
    }
    if let Some(twice) = plan
        .engines
        .iter()
        .enumerate()
        .find(|(k, e)| plan.engines[..*k].contains(e))
    {
        return Err(InputError::new(
            "command line",
            "--engine",
            format!("{} is given twice; give each engine once", twice.1),
        )
        .into());
    }
    for setting in &plan.overrides {
        let key = setting_key(setting);
        if key == "run.dt" || key == "run.engine" {
            return Err(InputError::new(
                "--set",
                key,
                "the trade-off sets it (from --dt-factors and --engine); use those instead",
            )
            .into());
        }
    }
    let _held = crate::output::folder::lock(out, "--out")?;
    let holds_other_data =
        !crate::output::folder::is_empty(out) && !out.join("tradeoff.csv").is_file();
    if holds_other_data {
        return Err(InputError::new(
            "--out",
            &out.display().to_string(),
            "is not empty and holds no trade-off; name a new or empty folder, or an earlier \
             trade-off's",
        )
        .into());
    }
    let report = out.join(crate::report::page::FILE);
    if report.is_file() {
        std::fs::remove_file(&report).map_err(|e| OutputError::new(&report, e))?;
    }
    let text = plan.scene.display().to_string();
    let (scene, path) = Scene::load(&text, &plan.overrides)?;
    if scene.piston.f0 == 0.0 {
        let given = plan.overrides.iter().any(|o| setting_key(o) == "piston.f0");
        return Err(InputError::new(
            if given {
                "--set".to_string()
            } else {
                path.display().to_string()
            },
            "piston.f0",
            "is 0: the trade-off compares the loaded response at each step (its deviations are \
             relative to the finest run's work and pressure); give a load > 0",
        )
        .into());
    }
    let mut auto = scene.clone();
    auto.run.dt = crate::scene::Setting::Auto;
    let auto_dt = Resolved::new(&auto, &path)?.dt;
    let mut factors = plan.factors.clone();
    factors.sort_by(f64::total_cmp);
    factors.dedup();
    let mut lines = Vec::new();
    let mut convergence = Vec::new();
    let mut failed = 0;
    for &engine in &plan.engines {
        let mut overrides = plan.overrides.clone();
        overrides.push(engine_setting(engine));
        let definition = Definition {
            scene: path.clone(),
            overrides,
            key: "run.dt".into(),
            values: factors.iter().map(|f| (f * auto_dt).to_string()).collect(),
            seeds: plan.seeds,
            shard: None,
        };
        let folder = out.join(engine.name());
        let all = members(&definition)?;
        let outcome = sweep(&definition, &all, Shard::WHOLE, &folder, false, execution)?;
        failed += outcome.failed;
        let engine_lines = compare(
            &definition,
            &outcome.rows,
            &folder,
            engine,
            &factors,
            auto_dt,
        );
        let points: Vec<(f64, f64)> = engine_lines
            .iter()
            .filter_map(|l| Some((l.values[0]?, l.values[4].filter(|e| *e > 0.0)?)))
            .map(|(dt, error)| (dt.ln(), error.ln()))
            .collect();
        convergence.push(Convergence {
            engine,
            energy_error_order: slope(&points),
        });
        lines.extend(engine_lines);
    }
    write(plan, &lines, &convergence, out, scene.record.png)?;
    if scene.record.report {
        crate::report::page::write_output(out)?;
    }
    Ok((lines, convergence, failed))
}

/// The rows of one engine, the finest factor its reference.
fn compare(
    definition: &Definition,
    rows: &[Row],
    folder: &Path,
    engine: EngineKind,
    factors: &[f64],
    auto_dt: f64,
) -> Vec<Line> {
    let by_seed = |value: &str| -> Vec<&Row> { rows.iter().filter(|r| r.value == value).collect() };
    let compared: Vec<Figure> = FIGURES
        .iter()
        .map(|name| figures()[figure_index(name).expect("a sweep figure")])
        .collect();
    let reference = by_seed(&definition.values[0]);
    factors
        .iter()
        .zip(&definition.values)
        .filter_map(|(&factor, value)| {
            let runs = by_seed(value);
            let mut deviations = vec![Vec::new(); FIGURES.len() + 1];
            let mut samples = vec![Vec::new(); FIGURES.len()];
            let (mut wall, mut rate, mut error, mut steps) =
                (Vec::new(), Vec::new(), Vec::new(), None);
            for (run, base) in runs.iter().zip(&reference) {
                if !(run.completed() && base.completed()) {
                    continue;
                }
                let (Some(s), Some(b)) = (
                    summary(&folder.join(run.folder())),
                    summary(&folder.join(base.folder())),
                ) else {
                    continue;
                };
                for (k, figure) in compared.iter().enumerate() {
                    let (a, r) = (figure.of(&s), figure.of(&b));
                    deviations[k].push(relative(a, r));
                    samples[k].push(a);
                }
                if let Some(d) =
                    curve_deviation(&folder.join(run.folder()), &folder.join(base.folder()))
                {
                    deviations[FIGURES.len()].push(d);
                }
                wall.push(s.wall_seconds);
                rate.push(s.particle_steps_per_second);
                error.push(s.max_energy_error);
                steps = Some(s.steps as f64);
            }
            // A factor none of whose runs completed beside its reference has no line.
            if wall.is_empty() {
                return None;
            }
            let mean = |v: &[f64]| mean_and_std(v).0;
            let mut values = vec![
                Some(factor * auto_dt),
                steps,
                mean(&wall),
                mean(&rate),
                mean(&error),
            ];
            values.extend(deviations.iter().map(|d| mean(d)));
            if definition.seeds > 1 {
                values.extend(samples.iter().map(|s| {
                    let (m, sd) = mean_and_std(s);
                    let (m, sd) = (m?, sd?);
                    Some(if m == 0.0 { 0.0 } else { sd / m.abs() })
                }));
            }
            Some(Line {
                engine,
                factor,
                values,
            })
        })
        .collect()
}

fn write(
    plan: &Plan,
    lines: &[Line],
    convergence: &[Convergence],
    out: &Path,
    png: bool,
) -> Result<(), OutputError> {
    let path = out.join("tradeoff.csv");
    let fail = |path: &Path| {
        let path = path.to_path_buf();
        move |e: csv::Error| OutputError::new(&path, std::io::Error::other(e))
    };
    let mut writer = csv::Writer::from_path(&path).map_err(fail(&path))?;
    writer
        .write_record(header(plan.seeds))
        .map_err(fail(&path))?;
    for line in lines {
        let mut record = vec![line.engine.to_string(), line.factor.to_string()];
        record.extend(
            line.values
                .iter()
                .map(|v| v.map_or(String::new(), |v| v.to_string())),
        );
        writer.write_record(&record).map_err(fail(&path))?;
    }
    writer.flush().map_err(|e| OutputError::new(&path, e))?;
    let path = out.join("tradeoff.json");
    let text = serde_json::to_string_pretty(convergence).expect("convergence serializes");
    std::fs::write(&path, text + "\n").map_err(|e| OutputError::new(&path, e))?;
    // Against the step, not the wall time: the step is what the user sets, and the wall time
    // of a run is noisy here (±25 %); its cost is in tradeoff.csv.
    let points = |engine: EngineKind, column: usize| -> Vec<(f64, f64, f64)> {
        lines
            .iter()
            .filter(|l| l.engine == engine)
            .filter_map(|l| {
                let (dt, value) = (l.values[0]?, l.values[column].filter(|v| *v > 0.0)?);
                Some((dt.log10(), value.log10(), l.factor))
            })
            .collect()
    };
    let series = |column: usize| -> Vec<Series> {
        plan.engines
            .iter()
            .enumerate()
            .map(|(k, engine)| Series {
                label: engine.to_string(),
                colour: PALETTE[k % PALETTE.len()],
                width: 2,
                points: points(*engine, column)
                    .into_iter()
                    .map(|(x, y, _)| (x, y))
                    .collect(),
            })
            .collect()
    };
    // Every run a dot; the first engine's named by its factor of the automatic step (the
    // engines' runs share their steps).
    let marks = |column: usize| -> Vec<Mark> {
        plan.engines
            .iter()
            .enumerate()
            .flat_map(|(k, engine)| {
                points(*engine, column)
                    .into_iter()
                    .map(move |(x, y, factor)| Mark {
                        at: (x, y),
                        colour: PALETTE[k % PALETTE.len()],
                        text: if k == 0 {
                            format!(" ×{factor}")
                        } else {
                            String::new()
                        },
                    })
            })
            .collect()
    };
    let factors: Vec<String> = plan.factors.iter().map(|f| format!("{f}")).collect();
    let curve = 5 + FIGURES.len();
    // Both engines give the same bits: their lines lie on each other, which the caption says.
    let caption = |what: &str, column: usize| {
        let first = plan.engines.first().map(|e| points(*e, column));
        let alike = plan.engines.len() > 1
            && plan
                .engines
                .iter()
                .all(|e| Some(points(*e, column)) == first);
        match alike {
            true => format!("{what} (the engines' points coincide)"),
            false => what.to_string(),
        }
    };
    let panels = [
        Panel {
            caption: caption(
                "deviation of the averaged pressure curve from the finest run",
                curve,
            ),
            x_label: "log10 of the step dt (s)".into(),
            y_label: "log10 of the deviation".into(),
            lines: series(curve),
            marks: marks(curve),
        },
        Panel {
            caption: caption("largest energy error", 4),
            x_label: "log10 of the step dt (s)".into(),
            y_label: "log10 of max_energy_error".into(),
            lines: series(4),
            marks: marks(4),
        },
    ];
    // One legend for both panels: an engine's colour.
    let legend: Vec<Series> = series(4)
        .into_iter()
        .map(|line| Series {
            points: Vec::new(),
            ..line
        })
        .collect();
    let path = out.join("tradeoff.svg");
    grid(
        &path,
        &format!(
            "{}: accuracy against the step, at {} × the automatic step",
            DerivedFrom {
                scene: plan.scene.display().to_string(),
                set: plan.overrides.clone(),
            }
            .label(),
            factors.join(", ")
        ),
        &panels,
        (2, false),
        &legend,
    )
    .map_err(|e| OutputError::new(&path, std::io::Error::other(e.message)))?;
    if png {
        crate::report::png::render_folder(out)
            .map_err(|e| OutputError::new(out, std::io::Error::other(e.message)))?;
    }
    Ok(())
}
