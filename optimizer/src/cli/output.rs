//! Shared output helpers: JSON to a file or stdout, progress messages on stderr.

use super::CliError;
use std::path::Path;
use std::time::Instant;

/// Writes `value` as pretty JSON to `path`, or to stdout when `path` is `-`.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<(), CliError> {
    let text = serde_json::to_string_pretty(value).map_err(CliError::failure)?;
    if path.as_os_str() == "-" {
        println!("{text}");
        Ok(())
    } else {
        std::fs::write(path, text + "\n")
            .map_err(|e| CliError::Failure(format!("cannot write {}: {e}", path.display())))
    }
}

/// A progress callback that prints each message on stderr with the elapsed time.
pub fn progress_printer() -> impl Fn(&str) + Sync {
    let start = Instant::now();
    move |msg: &str| eprintln!("[{:>7.1} s] {msg}", start.elapsed().as_secs_f64())
}
