//! FMI 2.0 Co-Simulation through `libloading`: every function of the API is looked up (as FMPy
//! does) and the instance is driven by variable names.
#![allow(clippy::type_complexity)]

use super::{Description, ImportError, ImportType};
use crate::fmi2::CallbackFunctions;
use std::ffi::{c_char, c_int, c_uint, c_void, CStr, CString};
use std::path::Path;

type C = *mut c_void;
type Vr = c_uint;

/// The log lines an instance received: (status, category, message).
pub type LogLines = Vec<(i32, String, String)>;

macro_rules! functions {
    ($($name:ident : $ty:ty;)*) => {
        /// All FMI 2 Co-Simulation functions of a loaded library.
        #[allow(non_snake_case)]
        pub struct Functions { $(pub $name: $ty,)* }
        impl Functions {
            /// Looks up every function; a missing one is an error.
            unsafe fn load(lib: &libloading::Library, path: &Path) -> Result<Functions, ImportError> {
                Ok(Functions { $($name: *lib.get::<$ty>(concat!(stringify!($name), "\0").as_bytes()).map_err(|e| ImportError::Load {
                    path: path.display().to_string(), message: format!("{}: {e}", stringify!($name)) })?,)* })
            }
        }
    };
}

functions! {
    fmi2GetTypesPlatform: unsafe extern "C" fn() -> *const c_char;
    fmi2GetVersion: unsafe extern "C" fn() -> *const c_char;
    fmi2SetDebugLogging: unsafe extern "C" fn(C, c_int, usize, *const *const c_char) -> c_int;
    fmi2Instantiate: unsafe extern "C" fn(*const c_char, c_int, *const c_char, *const c_char, *const CallbackFunctions, c_int, c_int) -> C;
    fmi2FreeInstance: unsafe extern "C" fn(C);
    fmi2SetupExperiment: unsafe extern "C" fn(C, c_int, f64, f64, c_int, f64) -> c_int;
    fmi2EnterInitializationMode: unsafe extern "C" fn(C) -> c_int;
    fmi2ExitInitializationMode: unsafe extern "C" fn(C) -> c_int;
    fmi2Terminate: unsafe extern "C" fn(C) -> c_int;
    fmi2Reset: unsafe extern "C" fn(C) -> c_int;
    fmi2GetReal: unsafe extern "C" fn(C, *const Vr, usize, *mut f64) -> c_int;
    fmi2GetInteger: unsafe extern "C" fn(C, *const Vr, usize, *mut c_int) -> c_int;
    fmi2GetBoolean: unsafe extern "C" fn(C, *const Vr, usize, *mut c_int) -> c_int;
    fmi2GetString: unsafe extern "C" fn(C, *const Vr, usize, *mut *const c_char) -> c_int;
    fmi2SetReal: unsafe extern "C" fn(C, *const Vr, usize, *const f64) -> c_int;
    fmi2SetInteger: unsafe extern "C" fn(C, *const Vr, usize, *const c_int) -> c_int;
    fmi2SetBoolean: unsafe extern "C" fn(C, *const Vr, usize, *const c_int) -> c_int;
    fmi2SetString: unsafe extern "C" fn(C, *const Vr, usize, *const *const c_char) -> c_int;
    fmi2GetFMUstate: unsafe extern "C" fn(C, *mut C) -> c_int;
    fmi2SetFMUstate: unsafe extern "C" fn(C, C) -> c_int;
    fmi2FreeFMUstate: unsafe extern "C" fn(C, *mut C) -> c_int;
    fmi2SerializedFMUstateSize: unsafe extern "C" fn(C, C, *mut usize) -> c_int;
    fmi2SerializeFMUstate: unsafe extern "C" fn(C, C, *mut c_char, usize) -> c_int;
    fmi2DeSerializeFMUstate: unsafe extern "C" fn(C, *const c_char, usize, *mut C) -> c_int;
    fmi2GetDirectionalDerivative: unsafe extern "C" fn(C, *const Vr, usize, *const Vr, usize, *const f64, *mut f64) -> c_int;
    fmi2SetRealInputDerivatives: unsafe extern "C" fn(C, *const Vr, usize, *const c_int, *const f64) -> c_int;
    fmi2GetRealOutputDerivatives: unsafe extern "C" fn(C, *const Vr, usize, *const c_int, *mut f64) -> c_int;
    fmi2DoStep: unsafe extern "C" fn(C, f64, f64, c_int) -> c_int;
    fmi2CancelStep: unsafe extern "C" fn(C) -> c_int;
    fmi2GetStatus: unsafe extern "C" fn(C, c_int, *mut c_int) -> c_int;
    fmi2GetRealStatus: unsafe extern "C" fn(C, c_int, *mut f64) -> c_int;
    fmi2GetIntegerStatus: unsafe extern "C" fn(C, c_int, *mut c_int) -> c_int;
    fmi2GetBooleanStatus: unsafe extern "C" fn(C, c_int, *mut c_int) -> c_int;
    fmi2GetStringStatus: unsafe extern "C" fn(C, c_int, *mut *const c_char) -> c_int;
}

/// A loaded FMI 2 library with its description.
pub struct Fmi2 {
    pub f: Functions,
    pub description: Description,
    _lib: libloading::Library,
}

// The FMU calls the logger with the format "%s" and the message as the one variadic argument; on
// x86_64 System V a non-variadic function with that extra pointer parameter receives it unchanged.
unsafe extern "C" fn record(
    env: *mut c_void,
    _name: *const c_char,
    status: c_int,
    category: *const c_char,
    _fmt: *const c_char,
    msg: *const c_char,
) {
    if env.is_null() {
        return;
    }
    let lines = &mut *(env as *mut LogLines);
    let s = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            CStr::from_ptr(p).to_string_lossy().into_owned()
        }
    };
    lines.push((status, s(category), s(msg)));
}

/// How to instantiate (the variants other importers use).
#[derive(Clone, Debug)]
pub struct Options {
    /// Resource URI; `None` passes NULL.
    pub resource_uri: Option<String>,
    pub logging_on: bool,
    /// Pass no callback struct at all (NULL) instead of one with a logger and NULL memory functions.
    pub null_callbacks: bool,
    /// GUID to pass; `None` uses the description's.
    pub guid: Option<String>,
}

impl Options {
    /// The URI of an unpacked FMU's resources, `file:///…/resources` (with or without `/`).
    pub fn for_dir(dir: &Path, trailing_slash: bool) -> Options {
        let mut uri = format!("file://{}", dir.join("resources").display());
        if trailing_slash {
            uri.push('/');
        }
        Options {
            resource_uri: Some(uri),
            logging_on: true,
            null_callbacks: false,
            guid: None,
        }
    }
}

/// An FMU state owned by the FMU (free it with [`Instance::free_state`]).
#[derive(Debug)]
pub struct FmuState(C);

/// One FMI 2 instance.
pub struct Instance<'a> {
    pub fmu: &'a Fmi2,
    pub c: C,
    _callbacks: Box<CallbackFunctions>,
    /// Messages logged by the FMU.
    pub log: Box<LogLines>,
}

impl Fmi2 {
    /// Loads the library of an unpacked FMU in `dir`.
    pub fn load(dir: &Path, description: Description) -> Result<Fmi2, ImportError> {
        let path = super::library_path(dir, &description);
        // SAFETY: loading a library runs its initializers; the FMU is trusted test input.
        let lib = unsafe { libloading::Library::new(&path) }.map_err(|e| ImportError::Load {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        // SAFETY: the types are those of fmi2FunctionTypes.h.
        let f = unsafe { Functions::load(&lib, &path)? };
        Ok(Fmi2 {
            f,
            description,
            _lib: lib,
        })
    }

    /// fmi2Instantiate for Co-Simulation.
    pub fn instantiate(&self, name: &str, opts: &Options) -> Result<Instance<'_>, ImportError> {
        let mut log: Box<LogLines> = Box::default();
        // SAFETY: `record` takes the logger's leading parameters plus the one "%s" argument.
        let logger =
            unsafe { std::mem::transmute::<*const (), crate::logging::Fmi2Logger>(record as *const ()) };
        let callbacks = Box::new(CallbackFunctions {
            logger: Some(logger),
            allocate_memory: None,
            free_memory: None,
            step_finished: None,
            component_environment: &mut *log as *mut LogLines as *mut c_void,
        });
        let cname = CString::new(name).unwrap_or_default();
        let guid = CString::new(
            opts.guid
                .clone()
                .unwrap_or_else(|| self.description.token.clone()),
        )
        .unwrap_or_default();
        let uri = opts
            .resource_uri
            .as_ref()
            .map(|u| CString::new(u.as_str()).unwrap_or_default());
        let cb: *const CallbackFunctions = if opts.null_callbacks {
            std::ptr::null()
        } else {
            &*callbacks
        };
        // SAFETY: every pointer lives until the call returns; callbacks and log live in Instance.
        let c = unsafe {
            (self.f.fmi2Instantiate)(
                cname.as_ptr(),
                1,
                guid.as_ptr(),
                uri.as_ref().map_or(std::ptr::null(), |u| u.as_ptr()),
                cb,
                0,
                c_int::from(opts.logging_on),
            )
        };
        if c.is_null() {
            return Err(ImportError::null("fmi2Instantiate", &log));
        }
        Ok(Instance {
            fmu: self,
            c,
            _callbacks: callbacks,
            log,
        })
    }
}

fn check(function: &'static str, status: c_int) -> Result<(), ImportError> {
    if status <= 1 {
        Ok(())
    } else {
        Err(ImportError::Status { function, status })
    }
}

impl Instance<'_> {
    fn vr(&self, name: &str, ty: ImportType) -> Result<Vr, ImportError> {
        let v = self.fmu.description.variable(name)?;
        if v.ty != ty {
            return Err(ImportError::UnknownVariable(format!("{name} (not {ty:?})")));
        }
        Ok(v.vr)
    }

    pub fn setup_experiment(&self, start: f64, stop: Option<f64>) -> c_int {
        unsafe {
            (self.fmu.f.fmi2SetupExperiment)(
                self.c,
                0,
                0.0,
                start,
                c_int::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        }
    }
    pub fn enter_initialization_mode(&self) -> c_int {
        unsafe { (self.fmu.f.fmi2EnterInitializationMode)(self.c) }
    }
    pub fn exit_initialization_mode(&self) -> c_int {
        unsafe { (self.fmu.f.fmi2ExitInitializationMode)(self.c) }
    }
    pub fn do_step(&self, t: f64, h: f64) -> c_int {
        unsafe { (self.fmu.f.fmi2DoStep)(self.c, t, h, 1) }
    }
    pub fn terminate(&self) -> c_int {
        unsafe { (self.fmu.f.fmi2Terminate)(self.c) }
    }
    pub fn reset(&self) -> c_int {
        unsafe { (self.fmu.f.fmi2Reset)(self.c) }
    }
    /// Raw fmi2SetReal of value references.
    pub fn set_real_vr(&self, vr: &[Vr], v: &[f64]) -> c_int {
        unsafe { (self.fmu.f.fmi2SetReal)(self.c, vr.as_ptr(), vr.len().min(v.len()), v.as_ptr()) }
    }
    /// Raw fmi2GetReal of value references.
    pub fn get_real_vr(&self, vr: &[Vr], out: &mut [f64]) -> c_int {
        unsafe { (self.fmu.f.fmi2GetReal)(self.c, vr.as_ptr(), vr.len().min(out.len()), out.as_mut_ptr()) }
    }
    pub fn set_real(&self, name: &str, v: f64) -> Result<(), ImportError> {
        check(
            "fmi2SetReal",
            self.set_real_vr(&[self.vr(name, ImportType::Real)?], &[v]),
        )
    }
    pub fn get_real(&self, name: &str) -> Result<f64, ImportError> {
        let mut out = [0.0];
        check(
            "fmi2GetReal",
            self.get_real_vr(&[self.vr(name, ImportType::Real)?], &mut out),
        )?;
        Ok(out[0])
    }
    pub fn set_boolean(&self, name: &str, v: bool) -> Result<(), ImportError> {
        let vr = [self.vr(name, ImportType::Boolean)?];
        check("fmi2SetBoolean", unsafe {
            (self.fmu.f.fmi2SetBoolean)(self.c, vr.as_ptr(), 1, [c_int::from(v)].as_ptr())
        })
    }
    pub fn set_integer(&self, name: &str, v: i32) -> Result<(), ImportError> {
        let vr = [self.vr(name, ImportType::Integer)?];
        check("fmi2SetInteger", unsafe {
            (self.fmu.f.fmi2SetInteger)(self.c, vr.as_ptr(), 1, [v].as_ptr())
        })
    }
    pub fn get_integer(&self, name: &str) -> Result<i32, ImportError> {
        let vr = [self.vr(name, ImportType::Integer)?];
        let mut out = [0];
        check("fmi2GetInteger", unsafe {
            (self.fmu.f.fmi2GetInteger)(self.c, vr.as_ptr(), 1, out.as_mut_ptr())
        })?;
        Ok(out[0])
    }
    /// fmi2GetFMUstate into a new state.
    pub fn get_state(&self) -> Result<FmuState, ImportError> {
        let mut s: C = std::ptr::null_mut();
        check("fmi2GetFMUstate", unsafe {
            (self.fmu.f.fmi2GetFMUstate)(self.c, &mut s)
        })?;
        Ok(FmuState(s))
    }
    pub fn set_state(&self, s: &FmuState) -> c_int {
        unsafe { (self.fmu.f.fmi2SetFMUstate)(self.c, s.0) }
    }
    pub fn free_state(&self, s: FmuState) -> c_int {
        let mut p = s.0;
        unsafe { (self.fmu.f.fmi2FreeFMUstate)(self.c, &mut p) }
    }
    /// Serializes a state to bytes.
    pub fn serialize(&self, s: &FmuState) -> Result<Vec<u8>, ImportError> {
        let s = s.0;
        let mut n = 0usize;
        check("fmi2SerializedFMUstateSize", unsafe {
            (self.fmu.f.fmi2SerializedFMUstateSize)(self.c, s, &mut n)
        })?;
        let mut buf = vec![0u8; n];
        check("fmi2SerializeFMUstate", unsafe {
            (self.fmu.f.fmi2SerializeFMUstate)(self.c, s, buf.as_mut_ptr() as *mut c_char, n)
        })?;
        Ok(buf)
    }
    /// Deserializes bytes into a new state (status and state pointer).
    pub fn deserialize(&self, bytes: &[u8]) -> (c_int, FmuState) {
        let mut s: C = std::ptr::null_mut();
        let st = unsafe {
            (self.fmu.f.fmi2DeSerializeFMUstate)(self.c, bytes.as_ptr() as *const c_char, bytes.len(), &mut s)
        };
        (st, FmuState(s))
    }
    /// Messages of status Error or worse.
    pub fn errors(&self) -> Vec<String> {
        self.log
            .iter()
            .filter(|(s, _, _)| *s >= 3)
            .map(|(_, _, m)| m.clone())
            .collect()
    }
}

// SAFETY: FMI lets an instance be called from any thread as long as the calls do not overlap,
// which `&mut`/`Mutex` ensure for a moved instance; the log is written only during those calls.
unsafe impl Send for Instance<'_> {}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        // SAFETY: `c` came from fmi2Instantiate of this library and is freed once.
        unsafe { (self.fmu.f.fmi2FreeInstance)(self.c) }
    }
}
