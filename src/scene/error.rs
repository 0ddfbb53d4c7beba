//! A bad input, named: the file (or the command line), the key, and what is allowed.

/// A bad input: which file (or command line), which key, what is allowed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{origin}: {message}")]
pub struct InputError {
    /// The file or the command-line flag the input came from.
    pub origin: String,
    /// The key (or line) and the allowed range, on one line.
    pub message: String,
}

impl InputError {
    /// An error of `source` about `key`.
    pub fn new(source: impl Into<String>, key: &str, message: impl std::fmt::Display) -> Self {
        InputError {
            origin: source.into(),
            message: format!("{key}: {message}"),
        }
    }
}
