//! Files written whole or not at all: the bytes go to `NAME.partial` beside the file, which is
//! then renamed over it. A reader sees the old file or the new one, never half of one; a failed
//! write (a full disk) removes the partial file and leaves the old file as it was.

use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` whole or not at all; on failure, the error and the path that failed.
pub fn write_whole(path: &Path, bytes: &[u8]) -> Result<(), (PathBuf, std::io::Error)> {
    let partial = path.with_extension(format!(
        "{}.partial",
        path.extension()
            .map_or(String::new(), |e| e.to_string_lossy().into_owned())
    ));
    if let Err(e) = std::fs::write(&partial, bytes) {
        // Nothing to tell a failure to remove it to: the write's error is the one to report.
        let _ = std::fs::remove_file(&partial);
        return Err((partial, e));
    }
    std::fs::rename(&partial, path).map_err(|e| {
        let _ = std::fs::remove_file(&partial);
        (path.to_path_buf(), e)
    })
}
