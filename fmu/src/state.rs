//! The instance state machine as data: one allowed-state mask per FMI function (after the
//! Reference FMUs). An illegal call logs "Illegal call sequence" and returns Error.

/// States of an FMU instance (Co-Simulation, both FMI versions).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum State {
    Instantiated = 1,
    InitializationMode = 2,
    StepComplete = 4,
    Terminated = 8,
    Error = 16,
    Fatal = 32,
}

impl State {
    pub fn from_u8(v: u8) -> Option<State> {
        [
            State::Instantiated,
            State::InitializationMode,
            State::StepComplete,
            State::Terminated,
            State::Error,
            State::Fatal,
        ]
        .into_iter()
        .find(|s| *s as u8 == v)
    }
}

const I: u8 = State::Instantiated as u8;
const INIT: u8 = State::InitializationMode as u8;
const STEP: u8 = State::StepComplete as u8;
const TERM: u8 = State::Terminated as u8;
const ERR: u8 = State::Error as u8;

/// Allowed states per function (function name without the `fmi2`/`fmi3` prefix).
pub const MASKS: &[(&str, u8)] = &[
    ("SetDebugLogging", I | INIT | STEP | TERM | ERR),
    ("SetupExperiment", I),
    ("EnterInitializationMode", I),
    ("ExitInitializationMode", INIT),
    ("Terminate", STEP),
    ("Reset", I | INIT | STEP | TERM | ERR),
    ("Get", INIT | STEP | TERM),
    ("Set", I | INIT | STEP),
    ("DoStep", STEP),
    ("FMUState", I | INIT | STEP | TERM | ERR),
    ("GetStatus", STEP | TERM),
    // Functions this FMU does not provide: always refused, with "not implemented" logged.
    ("NotImplemented", 0),
];

/// The mask of `function` (0 for unknown names: never allowed).
pub fn mask(function: &str) -> u8 {
    MASKS.iter().find(|(f, _)| *f == function).map_or(0, |(_, m)| *m)
}

/// Whether `function` may be called in `state`.
pub fn allowed(function: &str, state: State) -> bool {
    mask(function) & state as u8 != 0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn do_step_only_after_initialization_and_error_only_resets() {
        assert!(allowed("DoStep", State::StepComplete));
        assert!(!allowed("DoStep", State::Instantiated));
        assert!(!allowed("Get", State::Instantiated));
        for f in ["Get", "Set", "DoStep", "Terminate", "SetupExperiment"] {
            assert!(!allowed(f, State::Error), "{f}");
        }
        assert!(allowed("Reset", State::Error) && allowed("FMUState", State::Error));
        assert!(MASKS.iter().all(|(_, m)| m & State::Fatal as u8 == 0));
    }
}
