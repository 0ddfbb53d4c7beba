//! The `dem2d` command line: parsing and printing only; the work is in the library.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use dem2d::harness::collide::{CollideError, Collider, Impact};
use dem2d::scene::{InputError, Scene};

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
        /// Override a scene key, e.g. contact.p_pl=1e9 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
}

/// What stopped a command.
enum Failure {
    Input(InputError),
    Unstable(String),
}

impl From<InputError> for Failure {
    fn from(e: InputError) -> Self {
        Failure::Input(e)
    }
}

impl From<CollideError> for Failure {
    fn from(e: CollideError) -> Self {
        Failure::Unstable(e.to_string())
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) if !e.use_stderr() => {
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) => {
            let message = e.to_string();
            eprintln!(
                "{}",
                message.lines().next().unwrap_or("error: bad arguments")
            );
            return ExitCode::from(BAD_INPUT);
        }
    };
    match execute(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(e)) => {
            eprintln!("error: {e}");
            ExitCode::from(BAD_INPUT)
        }
        Err(Failure::Unstable(message)) => {
            eprintln!("stopped: {message}");
            ExitCode::from(UNSTABLE)
        }
    }
}

fn execute(command: Command) -> Result<(), Failure> {
    match command {
        Command::Collide {
            v0,
            angle,
            spin,
            repeat,
            set,
        } => {
            let impact = Impact {
                speed: v0,
                angle_degrees: angle,
                spin,
            };
            impact.validate()?;
            let scene = Scene::with_overrides(&set)?;
            let mut collider = Collider::new(&scene, impact)?;
            for _ in 0..repeat {
                let report = collider.collide(None)?;
                println!(
                    "{}",
                    serde_json::to_string(&report).expect("a report serializes")
                );
            }
            Ok(())
        }
    }
}
