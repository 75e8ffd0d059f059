//! FMI 3.0 Co-Simulation entry points: every function of fmi3Functions.h is exported; the Model
//! Exchange, Scheduled Execution, clock and configuration functions log "not implemented" and
//! return Error. (Those take the instance as their first argument and ignore the rest, which the
//! C calling convention allows.)
#![allow(non_snake_case, clippy::missing_safety_doc)]

use crate::instance::{call, guard, slice, slice_mut, Instance};
use crate::logging::{Fmi3Logger, Logger, LoggerKind, Status};
use crate::resources::{dir_next_to_library, opt_str};
use crate::snapshot::Snapshot;
use crate::state::State;
use crate::variables::VarType;
use std::ffi::{c_char, c_int, c_void};
use std::path::PathBuf;

type Inst = *mut c_void;
type VR = u32;

#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instance_name: *const c_char,
    token: *const c_char,
    resource_path: *const c_char,
    _visible: bool,
    logging_on: bool,
    _event_mode_used: bool,
    _early_return_allowed: bool,
    _required_intermediate: *const VR,
    _n_required: usize,
    env: *mut c_void,
    log_message: Option<Fmi3Logger>,
    _intermediate_update: *mut c_void,
) -> Inst {
    guard(std::ptr::null_mut(), || {
        let kind = log_message.map_or(LoggerKind::None, LoggerKind::Fmi3);
        let name = opt_str(instance_name).unwrap_or("WheelRail");
        let dir = match opt_str(resource_path).filter(|s| !s.is_empty()) {
            Some(p) => Ok(PathBuf::from(p)),
            None => dir_next_to_library(),
        };
        let made = dir
            .map_err(|e| format!("fmi3InstantiateCoSimulation: {e}"))
            .and_then(|d| {
                Instance::new(
                    "fmi3",
                    opt_str(token),
                    &d,
                    Logger::new(kind, env, name, logging_on),
                )
            });
        match made {
            Ok(inst) => Box::into_raw(Box::new(inst)) as Inst,
            Err(message) => {
                Logger::new(kind, env, name, true).error(Status::Error, &message);
                std::ptr::null_mut()
            }
        }
    })
}

unsafe fn refuse_instantiate(
    what: &str,
    instance_name: *const c_char,
    env: *mut c_void,
    log: Option<Fmi3Logger>,
) -> Inst {
    guard(std::ptr::null_mut(), || {
        let name = opt_str(instance_name).unwrap_or("WheelRail");
        let logger = Logger::new(log.map_or(LoggerKind::None, LoggerKind::Fmi3), env, name, true);
        logger.error(
            Status::Error,
            &format!("{what}: not implemented: this FMU supports Co-Simulation only"),
        );
        std::ptr::null_mut()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instance_name: *const c_char,
    _token: *const c_char,
    _resource_path: *const c_char,
    _visible: bool,
    _logging_on: bool,
    env: *mut c_void,
    log_message: Option<Fmi3Logger>,
) -> Inst {
    refuse_instantiate("fmi3InstantiateModelExchange", instance_name, env, log_message)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instance_name: *const c_char,
    _token: *const c_char,
    _resource_path: *const c_char,
    _visible: bool,
    _logging_on: bool,
    env: *mut c_void,
    log_message: Option<Fmi3Logger>,
    _clock_update: *mut c_void,
    _lock: *mut c_void,
    _unlock: *mut c_void,
) -> Inst {
    refuse_instantiate(
        "fmi3InstantiateScheduledExecution",
        instance_name,
        env,
        log_message,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(c: Inst) {
    guard((), || {
        if !c.is_null() {
            drop(Box::from_raw(c as *mut Instance));
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    c: Inst,
    on: bool,
    n: usize,
    categories: *const *const c_char,
) -> c_int {
    call(c, "fmi3SetDebugLogging", "SetDebugLogging", |inst| {
        let cats = slice(categories, n, "categories")?;
        let names: Vec<String> = cats
            .iter()
            .map(|p| opt_str(*p).unwrap_or("").to_string())
            .collect();
        inst.logger
            .set_debug_logging(on, &names)
            .map_err(|e| format!("fmi3SetDebugLogging: {e}"))?;
        Ok(Status::Ok)
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    c: Inst,
    _tol_defined: bool,
    _tol: f64,
    start: f64,
    stop_defined: bool,
    stop: f64,
) -> c_int {
    call(
        c,
        "fmi3EnterInitializationMode",
        "EnterInitializationMode",
        |inst| {
            inst.setup_experiment(start, stop_defined.then_some(stop))?;
            inst.state = State::InitializationMode;
            Ok(Status::Ok)
        },
    ) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(c: Inst) -> c_int {
    call(
        c,
        "fmi3ExitInitializationMode",
        "ExitInitializationMode",
        |inst| inst.exit_initialization(),
    ) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(c: Inst) -> c_int {
    call(c, "fmi3Terminate", "Terminate", |inst| {
        inst.state = State::Terminated;
        Ok(Status::Ok)
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(c: Inst) -> c_int {
    call(c, "fmi3Reset", "Reset", |inst| {
        inst.reset();
        Ok(Status::Ok)
    }) as c_int
}

#[allow(clippy::too_many_arguments)]
unsafe fn get<T>(
    c: Inst,
    f: &str,
    vr: *const VR,
    n: usize,
    out: *mut T,
    nv: usize,
    ty: VarType,
    conv: impl Fn(f64) -> T,
) -> c_int {
    call(c, f, "Get", |inst| {
        if nv != n {
            return Err(format!(
                "{f}: nValues = {nv} differs from nValueReferences = {n} (all variables are scalars)"
            ));
        }
        let vrs = slice(vr, n, "valueReferences")?;
        let out = slice_mut(out, nv, "values")?;
        for (o, r) in out.iter_mut().zip(vrs) {
            *o = conv(inst.get(*r, ty)?);
        }
        Ok(Status::Ok)
    }) as c_int
}

#[allow(clippy::too_many_arguments)]
unsafe fn set<T: Copy>(
    c: Inst,
    f: &str,
    vr: *const VR,
    n: usize,
    vals: *const T,
    nv: usize,
    ty: VarType,
    conv: impl Fn(T) -> f64,
) -> c_int {
    call(c, f, "Set", |inst| {
        if nv != n {
            return Err(format!(
                "{f}: nValues = {nv} differs from nValueReferences = {n} (all variables are scalars)"
            ));
        }
        let vrs = slice(vr, n, "valueReferences")?;
        let vals = slice(vals, nv, "values")?;
        for (r, v) in vrs.iter().zip(vals) {
            inst.set(*r, ty, conv(*v))?;
        }
        Ok(Status::Ok)
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFloat64(c: Inst, vr: *const VR, n: usize, v: *mut f64, nv: usize) -> c_int {
    get(c, "fmi3GetFloat64", vr, n, v, nv, VarType::Real, |x| x)
}
#[no_mangle]
pub unsafe extern "C" fn fmi3GetInt32(c: Inst, vr: *const VR, n: usize, v: *mut i32, nv: usize) -> c_int {
    get(c, "fmi3GetInt32", vr, n, v, nv, VarType::Integer, |x| x as i32)
}
#[no_mangle]
pub unsafe extern "C" fn fmi3GetBoolean(c: Inst, vr: *const VR, n: usize, v: *mut bool, nv: usize) -> c_int {
    get(c, "fmi3GetBoolean", vr, n, v, nv, VarType::Boolean, |x| x != 0.0)
}
#[no_mangle]
pub unsafe extern "C" fn fmi3SetFloat64(c: Inst, vr: *const VR, n: usize, v: *const f64, nv: usize) -> c_int {
    set(c, "fmi3SetFloat64", vr, n, v, nv, VarType::Real, |x| x)
}
#[no_mangle]
pub unsafe extern "C" fn fmi3SetInt32(c: Inst, vr: *const VR, n: usize, v: *const i32, nv: usize) -> c_int {
    set(c, "fmi3SetInt32", vr, n, v, nv, VarType::Integer, f64::from)
}
#[no_mangle]
pub unsafe extern "C" fn fmi3SetBoolean(
    c: Inst,
    vr: *const VR,
    n: usize,
    v: *const bool,
    nv: usize,
) -> c_int {
    set(c, "fmi3SetBoolean", vr, n, v, nv, VarType::Boolean, |x| {
        f64::from(u8::from(x))
    })
}

/// Get/Set of a type this FMU has no variables of: Error naming the first value reference.
macro_rules! no_variables_of_type {
    ($($name:ident, $group:literal, $ty:literal;)*) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: Inst, vr: *const VR, n: usize) -> c_int {
            call(c, stringify!($name), $group, |_| {
                let vrs = slice(vr, n, "valueReferences")?;
                match vrs.first() {
                    Some(r) => Err(format!(concat!(stringify!($name), ": value reference {} is not a ", $ty, " variable (this FMU has none)"), r)),
                    None => Ok(Status::Ok),
                }
            }) as c_int
        }
    )*};
}

no_variables_of_type! {
    fmi3GetFloat32, "Get", "Float32"; fmi3GetInt8, "Get", "Int8"; fmi3GetUInt8, "Get", "UInt8";
    fmi3GetInt16, "Get", "Int16"; fmi3GetUInt16, "Get", "UInt16"; fmi3GetUInt32, "Get", "UInt32";
    fmi3GetInt64, "Get", "Int64"; fmi3GetUInt64, "Get", "UInt64"; fmi3GetString, "Get", "String";
    fmi3GetBinary, "Get", "Binary";
    fmi3SetFloat32, "Set", "Float32"; fmi3SetInt8, "Set", "Int8"; fmi3SetUInt8, "Set", "UInt8";
    fmi3SetInt16, "Set", "Int16"; fmi3SetUInt16, "Set", "UInt16"; fmi3SetUInt32, "Set", "UInt32";
    fmi3SetInt64, "Set", "Int64"; fmi3SetUInt64, "Set", "UInt64"; fmi3SetString, "Set", "String";
    fmi3SetBinary, "Set", "Binary";
}

/// Functions this Co-Simulation FMU does not provide: "not implemented" is logged, Error returned.
macro_rules! not_implemented {
    ($($name:ident),* $(,)?) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $name(c: Inst) -> c_int {
            call(c, stringify!($name), "NotImplemented", |_| Ok(Status::Error)) as c_int
        }
    )*};
}

not_implemented!(
    fmi3EnterEventMode,
    fmi3GetClock,
    fmi3SetClock,
    fmi3GetNumberOfVariableDependencies,
    fmi3GetVariableDependencies,
    fmi3GetDirectionalDerivative,
    fmi3GetAdjointDerivative,
    fmi3EnterConfigurationMode,
    fmi3ExitConfigurationMode,
    fmi3GetIntervalDecimal,
    fmi3GetIntervalFraction,
    fmi3GetShiftDecimal,
    fmi3GetShiftFraction,
    fmi3SetIntervalDecimal,
    fmi3SetIntervalFraction,
    fmi3SetShiftDecimal,
    fmi3SetShiftFraction,
    fmi3EvaluateDiscreteStates,
    fmi3UpdateDiscreteStates,
    fmi3EnterContinuousTimeMode,
    fmi3CompletedIntegratorStep,
    fmi3SetTime,
    fmi3SetContinuousStates,
    fmi3GetContinuousStateDerivatives,
    fmi3GetEventIndicators,
    fmi3GetContinuousStates,
    fmi3GetNominalsOfContinuousStates,
    fmi3GetNumberOfEventIndicators,
    fmi3GetNumberOfContinuousStates,
    fmi3EnterStepMode,
    fmi3GetOutputDerivatives,
    fmi3ActivateModelPartition,
);

#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    c: Inst,
    t: f64,
    h: f64,
    _no_set_prior: bool,
    event_handling_needed: *mut bool,
    terminate_simulation: *mut bool,
    early_return: *mut bool,
    last_successful_time: *mut f64,
) -> c_int {
    call(c, "fmi3DoStep", "DoStep", |inst| {
        let result = inst.do_step(t, h);
        // Every out-parameter is written, also on failure.
        for p in [event_handling_needed, terminate_simulation, early_return] {
            if let Some(p) = p.as_mut() {
                *p = false;
            }
        }
        if let Some(p) = last_successful_time.as_mut() {
            *p = inst.model.data.time;
        }
        result
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(c: Inst, state: *mut *mut c_void) -> c_int {
    call(c, "fmi3GetFMUState", "FMUState", |inst| {
        crate::state_api::get(inst, "fmi3GetFMUState", state)
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(c: Inst, state: *mut c_void) -> c_int {
    call(c, "fmi3SetFMUState", "FMUState", |inst| {
        crate::state_api::set(inst, "fmi3SetFMUState", state)
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(c: Inst, state: *mut *mut c_void) -> c_int {
    call(c, "fmi3FreeFMUState", "FMUState", |_| {
        crate::state_api::free(state)
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(c: Inst, state: *mut c_void, size: *mut usize) -> c_int {
    call(c, "fmi3SerializedFMUStateSize", "FMUState", |_| {
        crate::state_api::serialized_size("fmi3SerializedFMUStateSize", state, size)
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    c: Inst,
    state: *mut c_void,
    bytes: *mut u8,
    size: usize,
) -> c_int {
    call(c, "fmi3SerializeFMUState", "FMUState", |_| {
        crate::state_api::serialize("fmi3SerializeFMUState", state, bytes, size)
    }) as c_int
}

#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    c: Inst,
    bytes: *const u8,
    size: usize,
    state: *mut *mut c_void,
) -> c_int {
    call(c, "fmi3DeserializeFMUState", "FMUState", |inst| {
        let snap = inst.deserialize(slice(bytes, size, "serializedState")?)?;
        let slot = state
            .as_mut()
            .ok_or("fmi3DeserializeFMUState: FMUState is NULL")?;
        if !slot.is_null() {
            drop(Box::from_raw(*slot as *mut Snapshot));
        }
        *slot = Box::into_raw(Box::new(snap)) as *mut c_void;
        Ok(Status::Ok)
    }) as c_int
}
