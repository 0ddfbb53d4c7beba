//! Why a run stops early: the faults an engine diagnoses as it steps, each naming where and when.

/// A number in a message, short: as Rust writes it when that is short, else with six
/// significant digits (in scientific notation outside [10⁻³, 10⁶)).
pub fn short(value: f64) -> String {
    let plain = format!("{value}");
    if plain.len() <= 10 {
        return plain;
    }
    let trim = |digits: String| {
        if digits.contains('.') {
            digits
                .trim_end_matches('0')
                .trim_end_matches('.')
                .to_string()
        } else {
            digits
        }
    };
    if (1e-3..1e6).contains(&value.abs()) {
        trim(format!("{value:.6}"))
    } else {
        let text = format!("{value:.5e}");
        let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
        format!("{}e{exponent}", trim(mantissa.to_string()))
    }
}

/// Why a run cannot continue.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Fault {
    /// A position or velocity became NaN or infinite.
    #[error("{what} has a non-finite state at t = {} s", short(*.time))]
    NotFinite {
        /// What went non-finite, e.g. "element 17" or "the piston".
        what: String,
        /// Simulated time (s).
        time: f64,
    },
    /// An element moved too far in one step for the candidate pairs to be complete.
    #[error(
        "an element moved {} m in one step at t = {} s: Rapier's candidate pairs are complete \
         only while 2 × 1.25 × that stays within the prediction distance {} m; lower run.dt",
        short(*.largest_move),
        short(*.time),
        short(*.prediction)
    )]
    Margin {
        /// Largest displacement of the step (m).
        largest_move: f64,
        /// Prediction distance (m).
        prediction: f64,
        /// Simulated time (s).
        time: f64,
    },
    /// A body would turn by more than Rapier's solver allows in one step.
    #[error(
        "an element would turn by {} rad in one step at t = {} s: Rapier's solver caps a body's \
         rotation at π/4 per step (MAX_ROTATION) and would silently slow it; lower run.dt or use \
         run.rapier_pipeline = \"skin\"",
        short(*.largest_turn),
        short(*.time)
    )]
    Rotation {
        /// Largest |ω|·dt (rad).
        largest_turn: f64,
        /// Simulated time (s).
        time: f64,
    },
    /// Two elements (or an element and a wall) overlap past the safe limit.
    #[error(
        "{what} overlap with approach δ/r = {approach_over_r:.4} at t = {} s, past the safe limit \
         {} (run.max_approach_over_r): the time step is too large or the medium too soft",
        short(*.time),
        short(*.limit)
    )]
    Overlap {
        /// What overlap, e.g. "elements 3 and 17".
        what: String,
        /// δ/r reached.
        approach_over_r: f64,
        /// The limit.
        limit: f64,
        /// Simulated time (s).
        time: f64,
    },
}
