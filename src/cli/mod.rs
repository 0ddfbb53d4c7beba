//! The command line's shared parts: the parser, the exit codes, what stopped a command, and the
//! writing of stdout and stderr. Each subcommand is a file of its own, its arguments and what it
//! calls in the library.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use dem2d::run::interrupt::{self, Cancel};
use dem2d::run::RunError;
use dem2d::scene::InputError;
use dem2d::studies::collide::CollideError;
use dem2d::studies::Execution;

/// `eprintln!` that cannot panic: a message to stderr is lost, never the command's exit code,
/// when stderr cannot be written (a full disk, a closed pipe).
macro_rules! tell {
    ($($arg:tt)*) => {
        $crate::cli::tell(format_args!($($arg)*))
    };
}

mod bench;
mod collide;
mod compare;
mod list;
mod merge;
mod packing;
mod report;
mod resume;
mod run;
mod sweep;
mod tradeoff;

/// Exit code of bad input.
const BAD_INPUT: u8 = 2;
/// Exit code of a run stopped as unstable.
const UNSTABLE: u8 = 3;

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

#[derive(Subcommand)]
enum Command {
    /// The named experiments (experiments/NAME.toml), one line each.
    List,
    /// The piston experiment on a scene: writes scene.toml, timeseries.csv, summary.json and SVG
    /// figures.
    Run(run::Run),
    /// Continues a stopped run from the checkpoint in its folder (checkpoint.bin), as if it had
    /// never stopped; run.t_end (and run.checkpoint_interval, run.threads) may be changed.
    Resume(resume::Resume),
    /// Both engines on the same scene and seed: writes and prints an agreement report.
    Compare(compare::Compare),
    /// One scene key over several values (and packings), the runs in parallel: sweep.csv,
    /// sweep-mean.csv and a run folder per member.
    Sweep(sweep::Sweep),
    /// The scene at several multiples of its automatic time step, on each engine: deviation,
    /// energy error and cost (tradeoff.csv, tradeoff.svg).
    Tradeoff(tradeoff::Tradeoff),
    /// Joins the folders of sweep shards into one sweep folder.
    Merge(merge::Merge),
    /// Writes a scene's initial packing as a CSV of centres (x, y in m), the format of
    /// packing.kind = "file".
    Packing(packing::Packing),
    /// Writes report.html in a run, sweep, trade-off or comparison folder: its scene, summary,
    /// tables and figures on one self-contained page.
    Report(report::Report),
    /// The speed of an engine on the elastic frictional piston scene, phase by phase (JSON).
    Bench(bench::Bench),
    /// A binary collision of two identical elements; one JSON object per collision on stdout.
    Collide(collide::Collide),
}

/// What `run`, `compare`, `sweep` and `tradeoff` share.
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

/// Parses the command line, runs the command and turns how it ended into the exit code: 0, 2
/// for bad input, 3 for a run stopped as unstable, 128 + N for signal N, 1 for an output error.
pub fn main() -> ExitCode {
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
    let cancel = interrupt::on_signals().unwrap_or_else(|e| {
        tell!("warning: SIGINT and SIGTERM will kill runs without their summary: {e}");
        Cancel::new()
    });
    let outcome = match cli.command {
        Command::List => list::execute(),
        Command::Run(command) => command.execute(&cancel),
        Command::Resume(command) => command.execute(&cancel),
        Command::Compare(command) => command.execute(&cancel),
        Command::Sweep(command) => command.execute(&cancel),
        Command::Tradeoff(command) => command.execute(&cancel),
        Command::Merge(command) => command.execute(),
        Command::Packing(command) => command.execute(),
        Command::Report(command) => command.execute(),
        Command::Bench(command) => command.execute(),
        Command::Collide(command) => command.execute(&cancel),
    };
    if let Err(Failure::UnstableRun(message)) = &outcome {
        tell!("stopped: {message}");
        return ExitCode::from(UNSTABLE);
    }
    if let Some(signal) = cancel.requested() {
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

/// Writes one line to stderr, ignoring a failure to (see [`tell!`]).
fn tell(message: std::fmt::Arguments) {
    use std::io::Write;
    // Nothing is left to tell a failure to.
    let _ = writeln!(std::io::stderr().lock(), "{message}");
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

/// A report as JSON on stdout.
fn emit_json(report: &impl serde::Serialize) -> Result<(), Failure> {
    emit(&serde_json::to_string_pretty(report).expect("a report serializes"))
}

/// Prints a report as JSON; a run that stopped early is a failure naming its reason.
fn print_outcome(
    report: &impl serde::Serialize,
    completed: bool,
    reason: &str,
    out: &Path,
) -> Result<(), Failure> {
    // What stopped the run decides the exit code, printed or not.
    let printed = emit_json(report);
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

/// `--jobs` (or the number of cores) runs at a time, a progress bar unless `quiet`, and `cancel`.
fn execution(jobs: Option<u32>, quiet: bool, cancel: &Cancel) -> Execution {
    Execution {
        jobs: jobs.map_or_else(
            || std::thread::available_parallelism().map_or(1, |n| n.get()),
            |n| n as usize,
        ),
        show_progress: !quiet,
        cancel: cancel.clone(),
    }
}
