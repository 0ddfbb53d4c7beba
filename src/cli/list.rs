//! `dem2d list`: the named experiments, one line each.

use dem2d::scene::experiments;

use super::{emit, Failure};

/// Each named experiment with its description, or why its file does not load.
pub(super) fn execute() -> Result<(), Failure> {
    for (name, description) in experiments() {
        match description {
            Ok(description) => emit(&format!("{name:<16} {description}"))?,
            Err(e) => emit(&format!("{name:<16} (does not load: {e})"))?,
        }
    }
    Ok(())
}
