//! Interruption: SIGINT and SIGTERM ask the runs of the process to stop.
//!
//! [`install`] (called by the command line) makes the two signals set a flag instead of killing
//! the process; every run loop reads it after each step, and a run that sees it finishes the
//! step it is in, writes its last row, its figures and `summary.json` with `stop_reason =
//! "interrupted"`, and returns. The process then exits 130 (SIGINT) or 143 (SIGTERM). A library
//! caller that installs nothing is never interrupted this way.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};

use signal_hook::consts::{SIGINT, SIGTERM};

/// The signal received (0: none).
fn flag() -> &'static Arc<AtomicUsize> {
    static FLAG: OnceLock<Arc<AtomicUsize>> = OnceLock::new();
    FLAG.get_or_init(|| Arc::new(AtomicUsize::new(0)))
}

/// Makes SIGINT and SIGTERM request a stop instead of killing the process.
pub fn install() -> std::io::Result<()> {
    for signal in [SIGINT, SIGTERM] {
        signal_hook::flag::register_usize(signal, Arc::clone(flag()), signal as usize)?;
    }
    Ok(())
}

/// The signal that asked the runs to stop, if one did.
pub fn requested() -> Option<i32> {
    match flag().load(Ordering::Relaxed) {
        0 => None,
        signal => Some(signal as i32),
    }
}

/// The exit code of a process stopped by `signal`: 128 + its number (130 for SIGINT, 143 for
/// SIGTERM).
pub fn exit_code(signal: i32) -> u8 {
    (128 + signal).clamp(0, 255) as u8
}
