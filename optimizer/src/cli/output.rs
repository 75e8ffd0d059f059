//! Shared output helpers: JSON to a file or stdout, progress messages on stderr.

use super::CliError;
use std::io::Write;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Set when stdout carries JSON: the human-readable output then goes to stderr.
static STDOUT_RESERVED: AtomicBool = AtomicBool::new(false);

/// Sends the human-readable output to stderr when `json` is `-` (stdout).
pub fn reserve_stdout_for(json: Option<&Path>) {
    STDOUT_RESERVED.store(is_stdout(json), Ordering::Relaxed);
}

/// One line of human-readable output (see the `say!` macro).
pub fn say_fmt(args: std::fmt::Arguments<'_>) {
    if STDOUT_RESERVED.load(Ordering::Relaxed) {
        let _ = writeln!(std::io::stderr(), "{args}");
    } else {
        let _ = writeln!(std::io::stdout(), "{args}");
    }
}

/// Writes `value` as pretty JSON to `path`, or to stdout when `path` is `-`.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<(), CliError> {
    let text = serde_json::to_string_pretty(value).map_err(CliError::failure)?;
    if path.as_os_str() == "-" {
        let mut out = std::io::stdout().lock();
        match writeln!(out, "{text}").and_then(|_| out.flush()) {
            Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
                Err(CliError::Failure(format!("cannot write to stdout: {e}")))
            }
            _ => Ok(()),
        }
    } else {
        create_parent(path)?;
        std::fs::write(path, text + "\n")
            .map_err(|e| CliError::Failure(format!("cannot write {}: {e}", path.display())))
    }
}

/// Creates the folder that will hold `path`, if it has one and it is missing.
pub fn create_parent(path: &Path) -> Result<(), CliError> {
    match path.parent().filter(|p| !p.as_os_str().is_empty()) {
        Some(dir) => std::fs::create_dir_all(dir)
            .map_err(|e| CliError::Failure(format!("cannot create {}: {e}", dir.display()))),
        None => Ok(()),
    }
}

/// Whether a result file argument means standard output.
pub fn is_stdout(path: Option<&Path>) -> bool {
    path.is_some_and(|p| p.as_os_str() == "-")
}

/// A progress callback that prints each message on stderr with the elapsed time.
pub fn progress_printer() -> impl Fn(&str) + Sync {
    let start = Instant::now();
    move |msg: &str| eprintln!("[{:>7.1} s] {msg}", start.elapsed().as_secs_f64())
}
