//! Logging through the importer's callback. Errors are always logged (category logStatusError);
//! other messages follow loggingOn and the categories enabled by SetDebugLogging. Nothing is ever
//! written to stdout or stderr.

use std::ffi::{c_char, c_int, c_void, CString};

/// FMI 2 logger: variadic, called with a "%s" format.
pub type Fmi2Logger = unsafe extern "C" fn(
    env: *mut c_void,
    name: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
    ...
);
/// FMI 3 logger.
pub type Fmi3Logger =
    unsafe extern "C" fn(env: *mut c_void, status: c_int, category: *const c_char, message: *const c_char);

/// Status codes (the same numbers in FMI 2 and FMI 3).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
#[repr(i32)]
pub enum Status {
    Ok = 0,
    Warning = 1,
    Discard = 2,
    Error = 3,
    Fatal = 4,
}

/// Declared log categories (name, description).
pub const CATEGORIES: &[(&str, &str)] = &[
    ("logEvents", "calls of the FMI functions and state changes"),
    ("logStatusWarning", "messages of calls that return Warning"),
    ("logStatusError", "messages of calls that return Error"),
    ("logStatusFatal", "messages of calls that return Fatal"),
    (
        "logDynamics",
        "recomputation of the reduced dynamics and spectrum",
    ),
];

/// The importer's logger and the enabled categories.
#[derive(Debug)]
pub struct Logger {
    pub kind: LoggerKind,
    pub env: *mut c_void,
    pub instance_name: CString,
    pub logging_on: bool,
    pub enabled: [bool; 5],
}

#[derive(Debug, Clone, Copy)]
pub enum LoggerKind {
    None,
    Fmi2(Fmi2Logger),
    Fmi3(Fmi3Logger),
}

fn c_string(s: &str) -> CString {
    // Under 2 KiB, valid UTF-8 (cut on a character boundary), no interior NUL.
    let mut end = s.len().min(2000);
    while !s.is_char_boundary(end) {
        end -= 1;
    }
    CString::new(s[..end].replace('\0', " ")).unwrap_or_default()
}

impl Logger {
    pub fn new(kind: LoggerKind, env: *mut c_void, name: &str, logging_on: bool) -> Logger {
        Logger {
            kind,
            env,
            instance_name: c_string(name),
            logging_on,
            enabled: [true; 5],
        }
    }

    fn category_index(category: &str) -> Option<usize> {
        CATEGORIES.iter().position(|(c, _)| *c == category)
    }

    /// Enables or disables `categories` (all when empty); an unknown name is returned as an error.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[String]) -> Result<(), String> {
        self.logging_on = on;
        if categories.is_empty() {
            self.enabled = [on; 5];
            return Ok(());
        }
        for c in categories {
            let i = Self::category_index(c).ok_or_else(|| {
                let known: Vec<&str> = CATEGORIES.iter().map(|(n, _)| *n).collect();
                format!(
                    "unknown log category `{c}`: declared categories are {}",
                    known.join(", ")
                )
            })?;
            self.enabled[i] = on;
        }
        Ok(())
    }

    /// Logs a debug message in `category` when enabled.
    pub fn debug(&self, category: &str, message: &str) {
        let on = self.logging_on && Self::category_index(category).is_some_and(|i| self.enabled[i]);
        if on {
            self.emit(Status::Ok, category, message);
        }
    }

    /// Logs an error (always).
    pub fn error(&self, status: Status, message: &str) {
        let category = if status == Status::Fatal {
            "logStatusFatal"
        } else {
            "logStatusError"
        };
        self.emit(status, category, message);
    }

    fn emit(&self, status: Status, category: &str, message: &str) {
        let (cat, msg) = (c_string(category), c_string(message));
        // SAFETY: the callbacks come from the importer with the signatures of the FMI headers;
        // every pointer passed lives until the call returns.
        unsafe {
            match self.kind {
                LoggerKind::None => {}
                LoggerKind::Fmi2(f) => f(
                    self.env,
                    self.instance_name.as_ptr(),
                    status as c_int,
                    cat.as_ptr(),
                    c"%s".as_ptr(),
                    msg.as_ptr(),
                ),
                LoggerKind::Fmi3(f) => f(self.env, status as c_int, cat.as_ptr(), msg.as_ptr()),
            }
        }
    }
}
