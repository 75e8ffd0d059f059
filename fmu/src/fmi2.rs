//! FMI 2.0 Co-Simulation entry points (all 34 functions of the common and CS API).
#![allow(non_snake_case, clippy::missing_safety_doc)]

use crate::instance::{call, guard, slice, slice_mut, Instance};
use crate::logging::{Fmi2Logger, Logger, LoggerKind, Status};
use crate::resources::{dir_from_uri, dir_next_to_library, opt_str};
use crate::snapshot::Snapshot;
use crate::state::State;
use crate::variables::VarType;
use std::ffi::{c_char, c_int, c_uint, c_void};

type Component = *mut c_void;
type VR = c_uint;

/// `fmi2CallbackFunctions`; every field may be NULL.
#[repr(C)]
pub struct CallbackFunctions {
    pub logger: Option<Fmi2Logger>,
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub step_finished: Option<unsafe extern "C" fn(*mut c_void, c_int)>,
    pub component_environment: *mut c_void,
}

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: *const c_char,
    fmu_type: c_int,
    guid: *const c_char,
    resource_location: *const c_char,
    functions: *const CallbackFunctions,
    _visible: c_int,
    logging_on: c_int,
) -> Component {
    guard(std::ptr::null_mut(), || {
        let (kind, env) = match functions.as_ref() {
            Some(f) => (
                f.logger.map_or(LoggerKind::None, LoggerKind::Fmi2),
                f.component_environment,
            ),
            None => (LoggerKind::None, std::ptr::null_mut()),
        };
        let name = opt_str(instance_name).unwrap_or("WheelRail");
        let logger = Logger::new(kind, env, name, logging_on != 0);
        if fmu_type != 1 {
            logger.error(
                Status::Error,
                &format!("fmi2Instantiate: fmuType = {fmu_type}: only Co-Simulation (1) is supported"),
            );
            return std::ptr::null_mut();
        }
        let dir = match opt_str(resource_location).filter(|s| !s.is_empty()) {
            Some(uri) => dir_from_uri(uri),
            None => dir_next_to_library(),
        };
        let made = dir
            .map_err(|e| format!("fmi2Instantiate: {e}"))
            .and_then(|d| Instance::new("fmi2", opt_str(guid), &d, logger));
        match made {
            Ok(inst) => Box::into_raw(Box::new(inst)) as Component,
            Err(message) => {
                let (kind, env) = match functions.as_ref() {
                    Some(f) => (
                        f.logger.map_or(LoggerKind::None, LoggerKind::Fmi2),
                        f.component_environment,
                    ),
                    None => (LoggerKind::None, std::ptr::null_mut()),
                };
                Logger::new(kind, env, name, true).error(Status::Error, &message);
                std::ptr::null_mut()
            }
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: Component) {
    guard((), || {
        if !c.is_null() {
            drop(Box::from_raw(c as *mut Instance));
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Component,
    on: c_int,
    n: usize,
    categories: *const *const c_char,
) -> c_int {
    call(c, "fmi2SetDebugLogging", "SetDebugLogging", |inst| {
        let cats = slice(categories, n, "categories")?;
        let names: Vec<String> = cats
            .iter()
            .map(|p| opt_str(*p).unwrap_or("").to_string())
            .collect();
        inst.logger
            .set_debug_logging(on != 0, &names)
            .map_err(|e| format!("fmi2SetDebugLogging: {e}"))?;
        Ok(Status::Ok)
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Component,
    _tol_defined: c_int,
    _tol: f64,
    start: f64,
    stop_defined: c_int,
    stop: f64,
) -> c_int {
    call(c, "fmi2SetupExperiment", "SetupExperiment", |inst| {
        inst.setup_experiment(start, (stop_defined != 0).then_some(stop))
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Component) -> c_int {
    call(
        c,
        "fmi2EnterInitializationMode",
        "EnterInitializationMode",
        |inst| {
            inst.state = State::InitializationMode;
            Ok(Status::Ok)
        },
    ) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Component) -> c_int {
    call(
        c,
        "fmi2ExitInitializationMode",
        "ExitInitializationMode",
        |inst| inst.exit_initialization(),
    ) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: Component) -> c_int {
    call(c, "fmi2Terminate", "Terminate", |inst| {
        inst.state = State::Terminated;
        Ok(Status::Ok)
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: Component) -> c_int {
    call(c, "fmi2Reset", "Reset", |inst| {
        inst.reset();
        Ok(Status::Ok)
    }) as c_int
}

unsafe fn get<T>(
    c: Component,
    f: &str,
    vr: *const VR,
    n: usize,
    out: *mut T,
    ty: VarType,
    conv: impl Fn(f64) -> T,
) -> c_int {
    call(c, f, "Get", |inst| {
        let vrs = slice(vr, n, "vr")?;
        let out = slice_mut(out, n, "value")?;
        for (o, r) in out.iter_mut().zip(vrs) {
            *o = conv(inst.get(*r, ty)?);
        }
        Ok(Status::Ok)
    }) as c_int
}

unsafe fn set<T: Copy>(
    c: Component,
    f: &str,
    vr: *const VR,
    n: usize,
    vals: *const T,
    ty: VarType,
    conv: impl Fn(T) -> f64,
) -> c_int {
    call(c, f, "Set", |inst| {
        let vrs = slice(vr, n, "vr")?;
        let vals = slice(vals, n, "value")?;
        for (r, v) in vrs.iter().zip(vals) {
            inst.set(*r, ty, conv(*v))?;
        }
        Ok(Status::Ok)
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(c: Component, vr: *const VR, n: usize, value: *mut f64) -> c_int {
    get(c, "fmi2GetReal", vr, n, value, VarType::Real, |v| v)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(c: Component, vr: *const VR, n: usize, value: *mut c_int) -> c_int {
    get(c, "fmi2GetInteger", vr, n, value, VarType::Integer, |v| {
        v as c_int
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(c: Component, vr: *const VR, n: usize, value: *mut c_int) -> c_int {
    get(c, "fmi2GetBoolean", vr, n, value, VarType::Boolean, |v| {
        c_int::from(v != 0.0)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: Component,
    vr: *const VR,
    n: usize,
    _value: *mut *const c_char,
) -> c_int {
    call(c, "fmi2GetString", "Get", |_| {
        let vrs = slice(vr, n, "vr")?;
        match vrs.first() {
            Some(r) => Err(format!(
                "fmi2GetString: value reference {r} is not a String variable (this FMU has none)"
            )),
            None => Ok(Status::Ok),
        }
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(c: Component, vr: *const VR, n: usize, value: *const f64) -> c_int {
    set(c, "fmi2SetReal", vr, n, value, VarType::Real, |v| v)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(c: Component, vr: *const VR, n: usize, value: *const c_int) -> c_int {
    set(c, "fmi2SetInteger", vr, n, value, VarType::Integer, f64::from)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(c: Component, vr: *const VR, n: usize, value: *const c_int) -> c_int {
    set(c, "fmi2SetBoolean", vr, n, value, VarType::Boolean, |v| {
        f64::from(u8::from(v != 0))
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: Component,
    vr: *const VR,
    n: usize,
    _value: *const *const c_char,
) -> c_int {
    call(c, "fmi2SetString", "Set", |_| {
        let vrs = slice(vr, n, "vr")?;
        match vrs.first() {
            Some(r) => Err(format!(
                "fmi2SetString: value reference {r} is not a String variable (this FMU has none)"
            )),
            None => Ok(Status::Ok),
        }
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Component, state: *mut *mut c_void) -> c_int {
    call(c, "fmi2GetFMUstate", "FMUState", |inst| {
        crate::state_api::get(inst, "fmi2GetFMUstate", state)
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Component, state: *mut c_void) -> c_int {
    call(c, "fmi2SetFMUstate", "FMUState", |inst| {
        crate::state_api::set(inst, "fmi2SetFMUstate", state)
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(c: Component, state: *mut *mut c_void) -> c_int {
    call(c, "fmi2FreeFMUstate", "FMUState", |_| {
        crate::state_api::free(state)
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Component,
    state: *mut c_void,
    size: *mut usize,
) -> c_int {
    call(c, "fmi2SerializedFMUstateSize", "FMUState", |_| {
        crate::state_api::serialized_size("fmi2SerializedFMUstateSize", state, size)
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Component,
    state: *mut c_void,
    bytes: *mut c_char,
    size: usize,
) -> c_int {
    call(c, "fmi2SerializeFMUstate", "FMUState", |_| {
        crate::state_api::serialize("fmi2SerializeFMUstate", state, bytes as *mut u8, size)
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Component,
    bytes: *const c_char,
    size: usize,
    state: *mut *mut c_void,
) -> c_int {
    call(c, "fmi2DeSerializeFMUstate", "FMUState", |inst| {
        let data = slice(bytes as *const u8, size, "serializedState")?;
        let snap = inst.deserialize(data)?;
        let slot = state
            .as_mut()
            .ok_or("fmi2DeSerializeFMUstate: FMUstate is NULL")?;
        if !slot.is_null() {
            drop(Box::from_raw(*slot as *mut Snapshot));
        }
        *slot = Box::into_raw(Box::new(snap)) as *mut c_void;
        Ok(Status::Ok)
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Component,
    _unknown: *const VR,
    _n_unknown: usize,
    _known: *const VR,
    _n_known: usize,
    _dv_known: *const f64,
    _dv_unknown: *mut f64,
) -> c_int {
    call(c, "fmi2GetDirectionalDerivative", "NotImplemented", |_| {
        Ok(Status::Error)
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Component,
    _vr: *const VR,
    _n: usize,
    _order: *const c_int,
    _value: *const f64,
) -> c_int {
    call(c, "fmi2SetRealInputDerivatives", "NotImplemented", |_| {
        Ok(Status::Error)
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Component,
    _vr: *const VR,
    _n: usize,
    _order: *const c_int,
    _value: *mut f64,
) -> c_int {
    call(c, "fmi2GetRealOutputDerivatives", "NotImplemented", |_| {
        Ok(Status::Error)
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(c: Component, t: f64, h: f64, _no_set_prior: c_int) -> c_int {
    call(c, "fmi2DoStep", "DoStep", |inst| inst.do_step(t, h)) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: Component) -> c_int {
    call(c, "fmi2CancelStep", "NotImplemented", |_| Ok(Status::Error)) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(c: Component, kind: c_int, value: *mut c_int) -> c_int {
    call(c, "fmi2GetStatus", "GetStatus", |_| {
        let v = value.as_mut().ok_or("fmi2GetStatus: value is NULL")?;
        match kind {
            0 => {
                *v = Status::Ok as c_int;
                Ok(Status::Ok)
            }
            _ => Ok(Status::Discard),
        }
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(c: Component, kind: c_int, value: *mut f64) -> c_int {
    call(c, "fmi2GetRealStatus", "GetStatus", |inst| {
        let v = value.as_mut().ok_or("fmi2GetRealStatus: value is NULL")?;
        if kind == 2 {
            *v = inst.model.data.time;
            Ok(Status::Ok)
        } else {
            Ok(Status::Discard)
        }
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(c: Component, _kind: c_int, _value: *mut c_int) -> c_int {
    call(c, "fmi2GetIntegerStatus", "GetStatus", |_| Ok(Status::Discard)) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(c: Component, kind: c_int, value: *mut c_int) -> c_int {
    call(c, "fmi2GetBooleanStatus", "GetStatus", |_| {
        let v = value.as_mut().ok_or("fmi2GetBooleanStatus: value is NULL")?;
        if kind == 3 {
            // fmi2Terminated: this FMU never asks to end the simulation.
            *v = 0;
            Ok(Status::Ok)
        } else {
            Ok(Status::Discard)
        }
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: Component,
    _kind: c_int,
    _value: *mut *const c_char,
) -> c_int {
    call(c, "fmi2GetStringStatus", "GetStatus", |_| Ok(Status::Discard)) as c_int
}
