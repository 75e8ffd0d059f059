//! One FMU instance: the model, its state, the logger, the experiment's times. The FMI 2 and
//! FMI 3 entry points go through [`call`], which checks the pointer and the state mask, catches
//! panics and logs every error.

use crate::logging::{Logger, Status};
use crate::model::{ModelError, Phase, WheelRail};
use crate::snapshot::Snapshot;
use crate::state::{self, State};
use std::ffi::c_void;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use wheelrail_solver::reduced::ReducedModel;

/// GUID (FMI 2) and instantiationToken (FMI 3) of this build; the XML carries the same string.
pub const INSTANTIATION_TOKEN: &str = "{6f1c8a52-3b7e-4d29-9a64-0c5e2f7b1d83}";
/// Model identifier: the library is `binaries/<platform>/WheelRail.so`.
pub const MODEL_IDENTIFIER: &str = "WheelRail";
/// Name of the reduced-model file in `resources/`.
pub const REDUCED_FILE: &str = "reduced.wrm";

/// An FMU instance.
#[derive(Debug)]
pub struct Instance {
    /// "fmi2" or "fmi3": prefix of the function names in messages.
    pub prefix: &'static str,
    pub logger: Logger,
    pub model: WheelRail,
    pub state: State,
    pub start_time: f64,
    pub stop_time: Option<f64>,
}

impl Instance {
    /// Loads the reduced model from `resources` and builds an instance at its start values.
    pub fn new(
        prefix: &'static str,
        token: Option<&str>,
        resources: &Path,
        logger: Logger,
    ) -> Result<Instance, String> {
        match token {
            Some(t) if t == INSTANTIATION_TOKEN => {}
            other => {
                return Err(format!(
                    "{prefix}Instantiate: token {other:?} does not match this binary's {INSTANTIATION_TOKEN}: the modelDescription.xml belongs to another build"
                ))
            }
        }
        let file = resources.join(REDUCED_FILE);
        let reduced = ReducedModel::load(&file).map_err(|e| format!("{prefix}Instantiate: {e}"))?;
        let model = WheelRail::new(reduced).map_err(|e| format!("{prefix}Instantiate: {e}"))?;
        logger.debug(
            "logEvents",
            &format!(
                "{prefix}Instantiate: loaded {} (N = {})",
                file.display(),
                model.reduced().size()
            ),
        );
        Ok(Instance {
            prefix,
            logger,
            model,
            state: State::Instantiated,
            start_time: 0.0,
            stop_time: None,
        })
    }

    /// Back to Instantiated with the start values.
    pub fn reset(&mut self) {
        self.model.reset();
        self.state = State::Instantiated;
        self.start_time = 0.0;
        self.stop_time = None;
    }

    /// The phase for value setting.
    pub fn phase(&self) -> Phase {
        match self.state {
            State::Instantiated | State::InitializationMode => Phase::Setup,
            _ => Phase::Running,
        }
    }

    pub fn set(&mut self, vr: u32, ty: crate::variables::VarType, value: f64) -> Result<(), String> {
        let phase = self.phase();
        self.model
            .set(vr, ty, value, phase)
            .map_err(|e| self.msg("Set", e))
    }

    pub fn get(&self, vr: u32, ty: crate::variables::VarType) -> Result<f64, String> {
        self.model.get(vr, ty).map_err(|e| self.msg("Get", e))
    }

    fn msg(&self, f: &str, e: ModelError) -> String {
        format!("{}{f}: {e}", self.prefix)
    }

    /// Records the experiment (start and stop time).
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<Status, String> {
        let p = self.prefix;
        if !start.is_finite() {
            return Err(format!("{p}: startTime = {start} is not finite"));
        }
        if let Some(s) = stop.filter(|s| !s.is_finite() || *s < start) {
            return Err(format!(
                "{p}: stopTime = {s} is before startTime = {start} or not finite"
            ));
        }
        self.start_time = start;
        self.stop_time = stop;
        self.model.data.time = start;
        Ok(Status::Ok)
    }

    /// ExitInitializationMode: initial state and outputs.
    pub fn exit_initialization(&mut self) -> Result<Status, String> {
        self.model
            .initialize(self.start_time)
            .map_err(|e| self.msg("ExitInitializationMode", e))?;
        self.state = State::StepComplete;
        Ok(Status::Ok)
    }

    /// DoStep after checking its arguments.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<Status, String> {
        let p = self.prefix;
        let now = self.model.data.time;
        if !(h > 0.0 && h.is_finite()) {
            return Err(format!(
                "{p}DoStep: communicationStepSize = {h} must be positive and finite"
            ));
        }
        let tol = 1e-9 * now.abs().max(h).max(1e-3);
        if !t.is_finite() || (t - now).abs() > tol {
            return Err(format!(
                "{p}DoStep: currentCommunicationPoint = {t} differs from the previous communication point plus its step, {now}"
            ));
        }
        if let Some(stop) = self.stop_time {
            if t + h > stop + tol {
                return Err(format!("{p}DoStep: currentCommunicationPoint + communicationStepSize = {} passes stopTime = {stop}", t + h));
            }
        }
        let started = std::time::Instant::now();
        self.model.step(h).map_err(|e| self.msg("DoStep", e))?;
        self.logger.debug(
            "logDynamics",
            &format!("{p}DoStep: t = {t}, h = {h}: {:?}", started.elapsed()),
        );
        Ok(Status::Ok)
    }

    pub fn snapshot(&mut self) -> Snapshot {
        Snapshot {
            data: self.model.snapshot_data(),
            state: self.state,
            start_time: self.start_time,
            stop_time: self.stop_time,
        }
    }

    pub fn restore(&mut self, s: &Snapshot) -> Result<Status, String> {
        if s.data.values.len() != self.model.data.values.len() || s.data.x.len() != self.model.data.x.len() {
            return Err(format!(
                "{}SetFMUState: the state belongs to a model of another size",
                self.prefix
            ));
        }
        self.model.restore_data(s.data.clone());
        self.state = s.state;
        self.start_time = s.start_time;
        self.stop_time = s.stop_time;
        Ok(Status::Ok)
    }

    pub fn deserialize(&self, bytes: &[u8]) -> Result<Snapshot, String> {
        Snapshot::from_bytes(bytes, self.model.data.values.len(), self.model.data.x.len())
            .map_err(|e| format!("{}DeserializeFMUState: {e}", self.prefix))
    }
}

fn panic_text(p: &(dyn std::any::Any + Send)) -> String {
    p.downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| p.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Runs `f` on the instance behind `ptr` if `function` (mask `group`) is allowed in its state;
/// errors are logged and move the instance to Error, panics to Fatal.
///
/// # Safety
/// `ptr` is NULL or a pointer returned by this library's Instantiate and not yet freed.
pub unsafe fn call(
    ptr: *mut c_void,
    function: &str,
    group: &str,
    f: impl FnOnce(&mut Instance) -> Result<Status, String>,
) -> Status {
    if ptr.is_null() {
        return Status::Error;
    }
    let inst = &mut *(ptr as *mut Instance);
    let result = catch_unwind(AssertUnwindSafe(|| {
        if !state::allowed(group, inst.state) {
            if group == "NotImplemented" {
                return Err(format!("{function}: not implemented by this Co-Simulation FMU"));
            }
            return Err(format!(
                "{function}: Illegal call sequence: not allowed in state {:?}",
                inst.state
            ));
        }
        inst.logger.debug("logEvents", function);
        f(inst)
    }));
    match result {
        Ok(Ok(status)) => status,
        Ok(Err(message)) => {
            inst.logger.error(Status::Error, &message);
            if inst.state != State::Fatal {
                inst.state = State::Error;
            }
            Status::Error
        }
        Err(panic) => {
            let _ = catch_unwind(AssertUnwindSafe(|| {
                inst.logger.error(
                    Status::Fatal,
                    &format!("{function}: internal error: {}", panic_text(&*panic)),
                )
            }));
            inst.state = State::Fatal;
            Status::Fatal
        }
    }
}

/// Runs `f` with panics turned into `fallback` (for functions without an instance).
pub fn guard<R>(fallback: R, f: impl FnOnce() -> R) -> R {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(fallback)
}

/// A slice from an importer's array; NULL is accepted only for n = 0.
///
/// # Safety
/// `p` points to `n` valid elements or is NULL.
pub unsafe fn slice<'a, T>(p: *const T, n: usize, what: &str) -> Result<&'a [T], String> {
    if n == 0 {
        Ok(&[])
    } else if p.is_null() {
        Err(format!("{what} is NULL but its length is {n}"))
    } else {
        Ok(std::slice::from_raw_parts(p, n))
    }
}

/// A mutable slice from an importer's array; NULL is accepted only for n = 0.
///
/// # Safety
/// `p` points to `n` valid elements or is NULL.
pub unsafe fn slice_mut<'a, T>(p: *mut T, n: usize, what: &str) -> Result<&'a mut [T], String> {
    if n == 0 {
        Ok(&mut [])
    } else if p.is_null() {
        Err(format!("{what} is NULL but its length is {n}"))
    } else {
        Ok(std::slice::from_raw_parts_mut(p, n))
    }
}
