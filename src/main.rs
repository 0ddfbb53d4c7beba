//! The `dem2d` command line: parsing and printing only; the work is in the library.

use std::process::ExitCode;

use std::path::{Path, PathBuf};

use clap::{Parser, Subcommand};

use dem2d::engine::EngineKind;
use dem2d::output::observers::{resume_folder, run_folder};
use dem2d::run::interrupt;
use dem2d::run::{RunError, StopReason, Summary};
use dem2d::scene::packing::write_file;
use dem2d::scene::{experiments, InputError, Resolved, Scene, MAX_SEEDS};
use dem2d::studies::bench::{bench, Bench};
use dem2d::studies::collide::{check_overrides, CollideError, Collider, Impact};
use dem2d::studies::compare::compare;
use dem2d::studies::sweep::{
    members, merge, resume as sweep_resume, sweep, Definition, MergeError, Outcome, Shard,
};
use dem2d::studies::tradeoff::{tradeoff, Plan};

/// Exit code of bad input.
const BAD_INPUT: u8 = 2;
/// Exit code of a run stopped as unstable.
const UNSTABLE: u8 = 3;

/// `eprintln!` that cannot panic: a message to stderr is lost, never the command's exit code,
/// when stderr cannot be written (a full disk, a closed pipe).
macro_rules! tell {
    ($($arg:tt)*) => {
        tell(format_args!($($arg)*))
    };
}

/// Writes one line to stderr, ignoring a failure to (see [`tell!`]).
fn tell(message: std::fmt::Arguments) {
    use std::io::Write;
    // Nothing is left to tell a failure to.
    let _ = writeln!(std::io::stderr().lock(), "{message}");
}

#[derive(Parser)]
#[command(
    name = "dem2d",
    version,
    about = "2D DEM of structured media with an elastic-plastic Hertz law (Danylenko & Mykulyak 2009)"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// What `run` and `compare` share.
#[derive(clap::Args)]
struct RunOptions {
    /// Override a scene key, e.g. contact.p_pl=1e9 (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Output folder (default: runs/NAME, runs/NAME-compare for compare).
    #[arg(long)]
    out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

#[derive(Subcommand)]
enum Command {
    /// The named experiments (experiments/NAME.toml), one line each.
    List,
    /// The piston experiment on a scene: writes scene.toml, timeseries.csv, summary.json and SVG
    /// figures.
    Run {
        /// A named experiment (see `dem2d list`) or a path to a scene file.
        #[arg(default_value = "paper-steel")]
        scene: String,
        /// The engine (same as --set run.engine=...).
        #[arg(long, value_enum)]
        engine: Option<EngineKind>,
        #[command(flatten)]
        options: RunOptions,
    },
    /// Continues a stopped run from the checkpoint in its folder (checkpoint.bin), as if it had
    /// never stopped; run.t_end (and run.checkpoint_interval, run.threads) may be changed.
    Resume {
        /// The run folder.
        dir: PathBuf,
        /// Change run.t_end, run.checkpoint_interval or run.threads, e.g. run.t_end=5e-3.
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Both engines on the same scene and seed: writes and prints an agreement report.
    Compare {
        /// A named experiment (see `dem2d list`) or a path to a scene file.
        #[arg(default_value = "small")]
        scene: String,
        #[command(flatten)]
        options: RunOptions,
    },
    /// One scene key over several values (and packings), the runs in parallel: sweep.csv,
    /// sweep-mean.csv and a run folder per member.
    Sweep {
        /// A named experiment (see `dem2d list`) or a path to a scene file.
        #[arg(default_value = "paper-steel")]
        scene: String,
        /// The scene key to sweep, e.g. contact.p_pl (default: the scene's [sweep] table).
        #[arg(long)]
        key: Option<String>,
        /// Its values, comma-separated; inf is a value.
        #[arg(long, value_delimiter = ',', allow_negative_numbers = true)]
        values: Vec<String>,
        /// Packings per value (seeds packing.seed, packing.seed + 1, …).
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=i64::from(MAX_SEEDS)))]
        seeds: Option<u32>,
        /// The engine (same as --set run.engine=...).
        #[arg(long, value_enum)]
        engine: Option<EngineKind>,
        /// Runs at a time (default: the number of cores).
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
        jobs: Option<u32>,
        /// Run only the K-th of N slices of the sweep, e.g. 2/8; join them with dem2d merge.
        #[arg(long, value_name = "K/N")]
        shard: Option<String>,
        /// Complete the interrupted or killed sweep in folder DIR (what it sweeps is read from
        /// its sweep.toml): completed runs are kept, interrupted ones resumed, the rest run.
        #[arg(long, value_name = "DIR", conflicts_with_all = ["key", "values", "seeds", "engine", "shard", "set", "out"])]
        resume: Option<PathBuf>,
        #[command(flatten)]
        options: RunOptions,
    },
    /// The scene at several multiples of its automatic time step, on each engine: deviation,
    /// energy error and cost (tradeoff.csv, tradeoff.svg).
    Tradeoff {
        /// A named experiment (see `dem2d list`) or a path to a scene file.
        #[arg(default_value = "small")]
        scene: String,
        /// Multiples of the automatic step, comma-separated; the finest is the reference.
        #[arg(long, value_delimiter = ',', required = true)]
        dt_factors: Vec<f64>,
        /// An engine (repeatable; default both).
        #[arg(long, value_enum)]
        engine: Vec<EngineKind>,
        /// Packings per factor.
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=10_000))]
        seeds: u32,
        /// Runs at a time (default: the number of cores).
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
        jobs: Option<u32>,
        #[command(flatten)]
        options: RunOptions,
    },
    /// Joins the folders of sweep shards into one sweep folder.
    Merge {
        /// The shard folders.
        #[arg(required = true)]
        shards: Vec<PathBuf>,
        /// The folder of the joined sweep.
        #[arg(long)]
        out: PathBuf,
    },
    /// Writes a scene's initial packing as a CSV of centres (x, y in m), the format of
    /// packing.kind = "file".
    Packing {
        /// A named experiment (see `dem2d list`) or a path to a scene file.
        #[arg(default_value = "paper-steel")]
        scene: String,
        /// Override a scene key, e.g. packing.seed=7 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        /// The CSV file to write.
        #[arg(long)]
        out: PathBuf,
    },
    /// The speed of an engine on the elastic frictional piston scene, phase by phase (JSON).
    Bench {
        /// The engine.
        #[arg(long, value_enum, default_value = "rapier")]
        engine: EngineKind,
        /// Number of elements.
        #[arg(long, default_value_t = 10_500, value_parser = clap::value_parser!(u64).range(2..=10_000_000))]
        count: u64,
        /// Steps to time.
        #[arg(long, default_value_t = 1000, value_parser = clap::value_parser!(u64).range(1..=100_000_000))]
        steps: u64,
        /// Threads of the force pass (same as --set run.threads=N; default: the cores).
        #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
        threads: Option<u32>,
        /// Override a scene key, e.g. packing.kind="lattice" (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// A binary collision of two identical elements; one JSON object per collision on stdout.
    Collide {
        /// Relative approach speed V (m/s); each element moves at V/2.
        #[arg(long, allow_negative_numbers = true)]
        v0: f64,
        /// Angle of the relative velocity to the line of centres (degrees), in [0, 90).
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        angle: f64,
        /// Initial angular velocity of both elements (rad/s).
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        spin: f64,
        /// Number of collisions: the pair is sent in again at the same speed, with its memory.
        #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..))]
        repeat: u32,
        /// The engine (same as --set run.engine=...).
        #[arg(long, value_enum)]
        engine: Option<EngineKind>,
        /// Override a scene key, e.g. contact.p_pl=1e9 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
}

/// `--engine NAME` as the `--set` it stands for.
fn engine_setting(engine: Option<EngineKind>, set: &mut Vec<String>) {
    if let Some(engine) = engine {
        set.push(format!("run.engine=\"{}\"", engine));
    }
}

/// What stopped a command.
enum Failure {
    Input(InputError),
    Unstable(String),
    /// A run whose own `stop_reason` is an instability: exit 3 even if a signal came in its
    /// last step, so that the exit code and `summary.json` agree.
    UnstableRun(String),
    Output(String),
    /// stdout was closed by its reader.
    ClosedOutput,
}

impl From<InputError> for Failure {
    fn from(e: InputError) -> Self {
        Failure::Input(e)
    }
}

impl From<RunError> for Failure {
    fn from(e: RunError) -> Self {
        match e {
            RunError::Input(e) => Failure::Input(e),
            RunError::Output(e) => Failure::Output(e.to_string()),
        }
    }
}

impl From<CollideError> for Failure {
    fn from(e: CollideError) -> Self {
        match e {
            CollideError::Input(e) => Failure::Input(e),
            e => Failure::Unstable(e.to_string()),
        }
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) if e.kind() == clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            let _ = e.print();
            return ExitCode::from(BAD_INPUT);
        }
        Err(e) => {
            tell!("{}", one_line(&e.to_string()));
            return ExitCode::from(BAD_INPUT);
        }
    };
    if let Err(e) = interrupt::install() {
        tell!("warning: SIGINT and SIGTERM will kill runs without their summary: {e}");
    }
    let outcome = execute(cli.command);
    if let Err(Failure::UnstableRun(message)) = &outcome {
        tell!("stopped: {message}");
        return ExitCode::from(UNSTABLE);
    }
    if let Some(signal) = interrupt::requested() {
        tell!(
            "interrupted (signal {signal}): every run wrote its last row, figures, summary and \
             checkpoint (dem2d resume DIR continues a run, dem2d sweep --resume DIR a sweep)"
        );
        return ExitCode::from(interrupt::exit_code(signal));
    }
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(e)) => {
            tell!("error: {e}");
            ExitCode::from(BAD_INPUT)
        }
        Err(Failure::Unstable(message) | Failure::UnstableRun(message)) => {
            tell!("stopped: {message}");
            ExitCode::from(UNSTABLE)
        }
        Err(Failure::Output(message)) => {
            tell!("error: {message}");
            ExitCode::FAILURE
        }
        Err(Failure::ClosedOutput) => ExitCode::SUCCESS,
    }
}

/// A clap message on one line: its lines joined, without the usage and the pointer to --help.
fn one_line(message: &str) -> String {
    message
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && !l.starts_with("Usage:") && !l.starts_with("For more"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Writes a line to stdout. A reader that went away (`| head`) ends the command quietly; any
/// other write error is a failure naming stdout.
fn emit(line: &str) -> Result<(), Failure> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    writeln!(out, "{line}").map_err(|e| match e.kind() {
        std::io::ErrorKind::BrokenPipe => Failure::ClosedOutput,
        _ => Failure::Output(format!("cannot write to stdout: {e}")),
    })
}

/// Loads a scene with its overrides and prepares it; the output folder defaults to
/// `runs/NAME{suffix}`.
fn load_and_prepare(
    scene: &str,
    set: &[String],
    out: Option<PathBuf>,
    suffix: &str,
) -> Result<(Resolved, PathBuf), Failure> {
    let (loaded, path) = Scene::load(scene, set)?;
    let name = scene_name(&path);
    let out = out.unwrap_or_else(|| PathBuf::from("runs").join(format!("{name}{suffix}")));
    Ok((Resolved::new(&loaded, &path)?, out))
}

/// Prints a report as JSON; a run that stopped early is a failure naming its reason.
fn print_outcome(
    report: &impl serde::Serialize,
    completed: bool,
    reason: &str,
    out: &Path,
) -> Result<(), Failure> {
    // What stopped the run decides the exit code, printed or not.
    let printed = emit(&serde_json::to_string_pretty(report).expect("a report serializes"));
    if !completed {
        return Err(Failure::Unstable(format!(
            "{reason} (outputs so far in {})",
            out.display()
        )));
    }
    printed?;
    tell!("wrote {}", out.display());
    Ok(())
}

/// Prints a run's summary; the run's own stop reason decides the failure.
fn run_outcome(summary: &Summary, out: &Path) -> Result<(), Failure> {
    let stop = &summary.stop_reason;
    for warning in &summary.warnings {
        tell!("warning: {warning}");
    }
    match print_outcome(summary, stop.completed(), &stop.to_string(), out) {
        Err(Failure::Unstable(message)) if *stop != StopReason::Interrupted => {
            Err(Failure::UnstableRun(message))
        }
        printed => printed,
    }
}

/// `--jobs`, or the number of cores.
fn jobs_or_cores(jobs: Option<u32>) -> usize {
    jobs.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        |n| n as usize,
    )
}

/// The name of a scene file, for the default output folder.
fn scene_name(path: &Path) -> String {
    path.file_stem()
        .map_or("run".into(), |s| s.to_string_lossy().into_owned())
}

/// Says where a sweep went; a sweep with a run that did not complete is a failure.
fn sweep_outcome(outcome: &Outcome, out: &Path) -> Result<(), Failure> {
    let runs = outcome.rows.len();
    if outcome.failed == 0 {
        tell!("wrote {} ({runs} runs)", out.join("sweep.csv").display());
        return Ok(());
    }
    Err(Failure::Unstable(format!(
        "{} of {runs} runs did not complete; their rows in {} say why",
        outcome.failed,
        out.join("sweep.csv").display()
    )))
}

fn execute(command: Command) -> Result<(), Failure> {
    match command {
        Command::List => {
            for (name, description) in experiments() {
                match description {
                    Ok(description) => emit(&format!("{name:<16} {description}"))?,
                    Err(e) => emit(&format!("{name:<16} (does not load: {e})"))?,
                }
            }
            Ok(())
        }
        Command::Run {
            scene,
            engine,
            options:
                RunOptions {
                    mut set,
                    out,
                    quiet,
                },
        } => {
            engine_setting(engine, &mut set);
            let (resolved, out) = load_and_prepare(&scene, &set, out, "")?;
            let summary = run_folder(&resolved, &out, !quiet, &mut [])?;
            run_outcome(&summary, &out)
        }
        Command::Resume { dir, set, quiet } => {
            let summary = resume_folder(&dir, &set, !quiet)?;
            run_outcome(&summary, &dir)
        }
        Command::Compare {
            scene,
            options: RunOptions { set, out, quiet },
        } => {
            let (resolved, out) = load_and_prepare(&scene, &set, out, "-compare")?;
            let comparison = compare(&resolved, &out, !quiet)?;
            let stopped: Vec<String> = [
                ("reference", &comparison.reference),
                ("rapier", &comparison.rapier),
            ]
            .iter()
            .filter(|(_, run)| !run.stop_reason.completed())
            .map(|(engine, run)| format!("the {engine} engine stopped: {}", run.stop_reason))
            .collect();
            print_outcome(
                &comparison,
                comparison.completed(),
                &stopped.join("; "),
                &out,
            )
        }
        Command::Sweep {
            jobs,
            resume: Some(dir),
            options: RunOptions { quiet, .. },
            ..
        } => {
            let (definition, members, shard) = sweep_resume(&dir)?;
            let jobs = jobs_or_cores(jobs);
            let outcome = sweep(&definition, &members, shard, jobs, &dir, !quiet, true)?;
            sweep_outcome(&outcome, &dir)
        }
        Command::Sweep {
            scene,
            key,
            values,
            seeds,
            engine,
            jobs,
            shard,
            resume: None,
            options:
                RunOptions {
                    mut set,
                    out,
                    quiet,
                },
        } => {
            engine_setting(engine, &mut set);
            let (loaded, path) = Scene::load(&scene, &set)?;
            let shard = shard.as_deref().map_or(Ok(Shard::WHOLE), Shard::parse)?;
            let definition = Definition::asked(&path, &loaded, set, key, values, seeds, shard)?;
            let out = out.unwrap_or_else(|| definition.default_out(shard));
            let members = members(&definition)?;
            let jobs = jobs_or_cores(jobs);
            let outcome = sweep(&definition, &members, shard, jobs, &out, !quiet, false)?;
            sweep_outcome(&outcome, &out)
        }
        Command::Tradeoff {
            scene,
            dt_factors,
            engine,
            seeds,
            jobs,
            options: RunOptions { set, out, quiet },
        } => {
            let (_, path) = Scene::load(&scene, &set)?;
            let engines = if engine.is_empty() {
                Plan::ENGINES.to_vec()
            } else {
                engine
            };
            let plan = Plan {
                scene: path.clone(),
                overrides: set,
                engines,
                factors: dt_factors,
                seeds,
            };
            let out = out.unwrap_or_else(|| plan.default_out());
            let jobs = jobs_or_cores(jobs);
            let (_, convergence, failed) = tradeoff(&plan, jobs, &out, !quiet)?;
            let printed =
                emit(&serde_json::to_string_pretty(&convergence).expect("a report serializes"));
            if failed > 0 {
                return Err(Failure::Unstable(format!(
                    "{failed} runs did not complete; their rows in the engines' sweep.csv under {} \
                     say why, and they are left out of tradeoff.csv",
                    out.display()
                )));
            }
            printed?;
            tell!("wrote {}", out.join("tradeoff.csv").display());
            Ok(())
        }
        Command::Merge { shards, out } => {
            let outcome = merge(&shards, &out).map_err(|e| match e {
                MergeError::Input(e) => Failure::Input(e),
                MergeError::Output(e) => Failure::Output(e.to_string()),
            })?;
            sweep_outcome(&outcome, &out)
        }
        Command::Packing { scene, set, out } => {
            let (loaded, path) = Scene::load(&scene, &set)?;
            let resolved = Resolved::new(&loaded, &path)?;
            write_file(&out, &resolved.centres)
                .map_err(|e| Failure::Output(format!("cannot write {}: {e}", out.display())))?;
            tell!(
                "wrote {} centres to {}",
                resolved.centres.len(),
                out.display()
            );
            Ok(())
        }
        Command::Bench {
            engine,
            count,
            steps,
            threads,
            set,
        } => {
            let options = Bench {
                engine,
                count: count as usize,
                steps,
                threads,
                overrides: set,
            };
            let report = bench(&options)?;
            let printed =
                emit(&serde_json::to_string_pretty(&report).expect("a report serializes"));
            if !report.stop_reason.completed() {
                return Err(Failure::Unstable(report.stop_reason.to_string()));
            }
            printed
        }
        Command::Collide {
            v0,
            angle,
            spin,
            repeat,
            engine,
            mut set,
        } => {
            engine_setting(engine, &mut set);
            let impact = Impact {
                speed: v0,
                angle_degrees: angle,
                spin,
            };
            impact.validate()?;
            check_overrides(&set)?;
            let scene = Scene::with_overrides(&set)?;
            let mut collider = Collider::new(&scene, impact)?;
            for _ in 0..repeat {
                if interrupt::requested().is_some() {
                    break;
                }
                let report = collider.collide(None)?;
                emit(&serde_json::to_string(&report).expect("a report serializes"))?;
            }
            Ok(())
        }
    }
}
