//! Interruption: a [`Cancel`] token asks the runs that hold it to stop.
//!
//! A run loop reads its token after each step; a run that sees it set finishes the step it is
//! in, writes its last row, its figures and `summary.json` with `stop_reason = "interrupted"`,
//! and returns. Whoever holds a clone may set it: the command line's token is set by SIGINT and
//! SIGTERM ([`on_signals`]), after which the process exits 130 or 143; a library caller sets its
//! own from a callback or another thread. A run given a token nobody sets is never interrupted.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;

use signal_hook::consts::{SIGINT, SIGTERM};

/// A request to stop, shared between whoever may ask and the runs that obey: clones share one
/// request.
#[derive(Clone, Debug, Default)]
pub struct Cancel(Arc<AtomicUsize>);

impl Cancel {
    /// A token nothing has asked to stop yet.
    pub fn new() -> Self {
        Cancel::default()
    }

    /// Asks every run holding this token to stop, for `reason`: a signal's number, or any
    /// positive code of the caller's.
    pub fn request(&self, reason: i32) {
        self.0.store(reason.max(1) as usize, Ordering::Relaxed);
    }

    /// The reason a stop was asked for, if one was.
    pub fn requested(&self) -> Option<i32> {
        match self.0.load(Ordering::Relaxed) {
            0 => None,
            reason => Some(reason as i32),
        }
    }
}

/// A token that SIGINT and SIGTERM set (with their numbers) instead of killing the process.
pub fn on_signals() -> std::io::Result<Cancel> {
    let cancel = Cancel::new();
    for signal in [SIGINT, SIGTERM] {
        signal_hook::flag::register_usize(signal, Arc::clone(&cancel.0), signal as usize)?;
    }
    Ok(cancel)
}

/// The exit code of a process stopped by `signal`: 128 + its number (130 for SIGINT, 143 for
/// SIGTERM).
pub fn exit_code(signal: i32) -> u8 {
    (128 + signal).clamp(0, 255) as u8
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_clone_sees_one_request() {
        let cancel = Cancel::new();
        let held = cancel.clone();
        assert_eq!(held.requested(), None);
        cancel.request(SIGTERM);
        assert_eq!(held.requested(), Some(SIGTERM));
        assert_eq!(Cancel::new().requested(), None);
    }
}
