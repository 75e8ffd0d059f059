//! FMI 3.0 Co-Simulation through `libloading`: the common and Co-Simulation functions of
//! fmi3FunctionTypes.h are looked up (the FMU-state functions optionally: an FMU that cannot get
//! and set its state need not provide them) and the instance is driven by variable names.
#![allow(clippy::type_complexity)]

use super::{Description, ImportError, ImportType};
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::path::Path;

type C = *mut c_void;
type Vr = u32;

/// The log lines an instance received: (status, category, message).
pub type LogLines = Vec<(i32, String, String)>;

/// `fmi3LogMessageCallback`.
pub type LogMessage = unsafe extern "C" fn(C, c_int, *const c_char, *const c_char);

macro_rules! functions {
    (required { $($name:ident : $ty:ty;)* } optional { $($oname:ident : $oty:ty;)* }) => {
        /// The FMI 3 Co-Simulation functions of a loaded library.
        #[allow(non_snake_case)]
        pub struct Functions {
            $(pub $name: $ty,)*
            $(pub $oname: Option<$oty>,)*
        }
        impl Functions {
            /// Looks up every function; a missing required one is an error.
            unsafe fn load(lib: &libloading::Library, path: &Path) -> Result<Functions, ImportError> {
                Ok(Functions {
                    $($name: *lib.get::<$ty>(concat!(stringify!($name), "\0").as_bytes()).map_err(|e| ImportError::Load {
                        path: path.display().to_string(), message: format!("{}: {e}", stringify!($name)) })?,)*
                    $($oname: lib.get::<$oty>(concat!(stringify!($oname), "\0").as_bytes()).ok().map(|f| *f),)*
                })
            }
        }
    };
}

functions! {
    required {
        fmi3GetVersion: unsafe extern "C" fn() -> *const c_char;
        fmi3SetDebugLogging: unsafe extern "C" fn(C, bool, usize, *const *const c_char) -> c_int;
        fmi3InstantiateCoSimulation: unsafe extern "C" fn(
            *const c_char, *const c_char, *const c_char, bool, bool, bool, bool, *const Vr, usize, C,
            Option<LogMessage>, *mut c_void) -> C;
        fmi3FreeInstance: unsafe extern "C" fn(C);
        fmi3EnterInitializationMode: unsafe extern "C" fn(C, bool, f64, f64, bool, f64) -> c_int;
        fmi3ExitInitializationMode: unsafe extern "C" fn(C) -> c_int;
        fmi3Terminate: unsafe extern "C" fn(C) -> c_int;
        fmi3Reset: unsafe extern "C" fn(C) -> c_int;
        fmi3GetFloat64: unsafe extern "C" fn(C, *const Vr, usize, *mut f64, usize) -> c_int;
        fmi3GetInt32: unsafe extern "C" fn(C, *const Vr, usize, *mut i32, usize) -> c_int;
        fmi3GetBoolean: unsafe extern "C" fn(C, *const Vr, usize, *mut bool, usize) -> c_int;
        fmi3SetFloat64: unsafe extern "C" fn(C, *const Vr, usize, *const f64, usize) -> c_int;
        fmi3SetInt32: unsafe extern "C" fn(C, *const Vr, usize, *const i32, usize) -> c_int;
        fmi3SetBoolean: unsafe extern "C" fn(C, *const Vr, usize, *const bool, usize) -> c_int;
        fmi3DoStep: unsafe extern "C" fn(C, f64, f64, bool, *mut bool, *mut bool, *mut bool, *mut f64) -> c_int;
    }
    optional {
        fmi3GetFMUState: unsafe extern "C" fn(C, *mut C) -> c_int;
        fmi3SetFMUState: unsafe extern "C" fn(C, C) -> c_int;
        fmi3FreeFMUState: unsafe extern "C" fn(C, *mut C) -> c_int;
        fmi3SerializedFMUStateSize: unsafe extern "C" fn(C, C, *mut usize) -> c_int;
        fmi3SerializeFMUState: unsafe extern "C" fn(C, C, *mut u8, usize) -> c_int;
        fmi3DeserializeFMUState: unsafe extern "C" fn(C, *const u8, usize, *mut C) -> c_int;
    }
}

/// A loaded FMI 3 library with its description.
pub struct Fmi3 {
    pub f: Functions,
    pub description: Description,
    _lib: libloading::Library,
}

unsafe extern "C" fn record(env: C, status: c_int, category: *const c_char, msg: *const c_char) {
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
    /// Resource path (a directory, FMI 3 asks for a trailing separator); `None` passes NULL.
    pub resource_path: Option<String>,
    pub logging_on: bool,
    /// Pass no logger (NULL) instead of one that records the messages.
    pub null_logger: bool,
    /// instantiationToken to pass; `None` uses the description's.
    pub token: Option<String>,
}

impl Options {
    /// The resources of an unpacked FMU, `…/resources/` (with or without the trailing `/`).
    pub fn for_dir(dir: &Path, trailing_slash: bool) -> Options {
        let mut path = dir.join("resources").display().to_string();
        if trailing_slash {
            path.push('/');
        }
        Options {
            resource_path: Some(path),
            logging_on: true,
            null_logger: false,
            token: None,
        }
    }
}

/// An FMU state owned by the FMU (free it with [`Instance::free_state`]).
#[derive(Debug)]
pub struct FmuState(C);

/// What fmi3DoStep reported besides its status.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepResult {
    pub status: c_int,
    pub event_handling_needed: bool,
    pub terminate_simulation: bool,
    pub early_return: bool,
    pub last_successful_time: f64,
}

/// One FMI 3 Co-Simulation instance.
pub struct Instance<'a> {
    pub fmu: &'a Fmi3,
    pub c: C,
    /// Messages logged by the FMU.
    pub log: Box<LogLines>,
}

impl Fmi3 {
    /// Loads the library of an unpacked FMU in `dir`.
    pub fn load(dir: &Path, description: Description) -> Result<Fmi3, ImportError> {
        let path = super::library_path(dir, &description);
        // SAFETY: loading a library runs its initializers; the FMU is trusted input.
        let lib = unsafe { libloading::Library::new(&path) }.map_err(|e| ImportError::Load {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        // SAFETY: the types are those of fmi3FunctionTypes.h.
        let f = unsafe { Functions::load(&lib, &path)? };
        Ok(Fmi3 {
            f,
            description,
            _lib: lib,
        })
    }

    /// fmi3GetVersion.
    pub fn version(&self) -> String {
        // SAFETY: fmi3GetVersion returns a static NUL-terminated string.
        unsafe {
            let p = (self.f.fmi3GetVersion)();
            if p.is_null() {
                String::new()
            } else {
                CStr::from_ptr(p).to_string_lossy().into_owned()
            }
        }
    }

    /// fmi3InstantiateCoSimulation (no event mode, no early return, no intermediate update).
    pub fn instantiate(&self, name: &str, opts: &Options) -> Result<Instance<'_>, ImportError> {
        let mut log: Box<LogLines> = Box::default();
        let cname = CString::new(name).unwrap_or_default();
        let token = CString::new(
            opts.token
                .clone()
                .unwrap_or_else(|| self.description.token.clone()),
        )
        .unwrap_or_default();
        let resources = opts
            .resource_path
            .as_ref()
            .map(|p| CString::new(p.as_str()).unwrap_or_default());
        let logger: Option<LogMessage> = (!opts.null_logger).then_some(record as LogMessage);
        // SAFETY: every pointer lives until the call returns; the log lives in Instance.
        let c = unsafe {
            (self.f.fmi3InstantiateCoSimulation)(
                cname.as_ptr(),
                token.as_ptr(),
                resources.as_ref().map_or(std::ptr::null(), |p| p.as_ptr()),
                false,
                opts.logging_on,
                false,
                false,
                std::ptr::null(),
                0,
                &mut *log as *mut LogLines as C,
                logger,
                std::ptr::null_mut(),
            )
        };
        if c.is_null() {
            return Err(ImportError::null("fmi3InstantiateCoSimulation", &log));
        }
        Ok(Instance { fmu: self, c, log })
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

    /// fmi3SetDebugLogging for `categories` (all when empty).
    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> c_int {
        let owned: Vec<CString> = categories
            .iter()
            .map(|c| CString::new(*c).unwrap_or_default())
            .collect();
        let ptrs: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        unsafe { (self.fmu.f.fmi3SetDebugLogging)(self.c, on, ptrs.len(), ptrs.as_ptr()) }
    }
    /// fmi3EnterInitializationMode without tolerance, at `start`, with an optional stop time.
    pub fn enter_initialization_mode(&self, start: f64, stop: Option<f64>) -> c_int {
        unsafe {
            (self.fmu.f.fmi3EnterInitializationMode)(
                self.c,
                false,
                0.0,
                start,
                stop.is_some(),
                stop.unwrap_or(0.0),
            )
        }
    }
    pub fn exit_initialization_mode(&self) -> c_int {
        unsafe { (self.fmu.f.fmi3ExitInitializationMode)(self.c) }
    }
    /// fmi3DoStep with noSetFMUStatePriorToCurrentPoint = true; every out-argument is returned.
    pub fn do_step_full(&self, t: f64, h: f64) -> StepResult {
        // Filled with values the FMU must overwrite, so a test sees whether it did.
        let (mut event, mut terminate, mut early, mut last) = (true, true, true, f64::NAN);
        let status = unsafe {
            (self.fmu.f.fmi3DoStep)(
                self.c,
                t,
                h,
                true,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        StepResult {
            status,
            event_handling_needed: event,
            terminate_simulation: terminate,
            early_return: early,
            last_successful_time: last,
        }
    }
    pub fn do_step(&self, t: f64, h: f64) -> c_int {
        self.do_step_full(t, h).status
    }
    pub fn terminate(&self) -> c_int {
        unsafe { (self.fmu.f.fmi3Terminate)(self.c) }
    }
    pub fn reset(&self) -> c_int {
        unsafe { (self.fmu.f.fmi3Reset)(self.c) }
    }
    /// Raw fmi3SetFloat64 of value references (nValues = the number of values passed).
    pub fn set_float64_vr(&self, vr: &[Vr], v: &[f64]) -> c_int {
        unsafe { (self.fmu.f.fmi3SetFloat64)(self.c, vr.as_ptr(), vr.len(), v.as_ptr(), v.len()) }
    }
    /// Raw fmi3GetFloat64 of value references.
    pub fn get_float64_vr(&self, vr: &[Vr], out: &mut [f64]) -> c_int {
        unsafe { (self.fmu.f.fmi3GetFloat64)(self.c, vr.as_ptr(), vr.len(), out.as_mut_ptr(), out.len()) }
    }
    pub fn set_float64(&self, name: &str, v: f64) -> Result<(), ImportError> {
        check(
            "fmi3SetFloat64",
            self.set_float64_vr(&[self.vr(name, ImportType::Real)?], &[v]),
        )
    }
    pub fn get_float64(&self, name: &str) -> Result<f64, ImportError> {
        let mut out = [0.0];
        check(
            "fmi3GetFloat64",
            self.get_float64_vr(&[self.vr(name, ImportType::Real)?], &mut out),
        )?;
        Ok(out[0])
    }
    pub fn set_int32(&self, name: &str, v: i32) -> Result<(), ImportError> {
        let vr = [self.vr(name, ImportType::Integer)?];
        check("fmi3SetInt32", unsafe {
            (self.fmu.f.fmi3SetInt32)(self.c, vr.as_ptr(), 1, [v].as_ptr(), 1)
        })
    }
    pub fn get_int32(&self, name: &str) -> Result<i32, ImportError> {
        let vr = [self.vr(name, ImportType::Integer)?];
        let mut out = [0];
        check("fmi3GetInt32", unsafe {
            (self.fmu.f.fmi3GetInt32)(self.c, vr.as_ptr(), 1, out.as_mut_ptr(), 1)
        })?;
        Ok(out[0])
    }
    pub fn set_boolean(&self, name: &str, v: bool) -> Result<(), ImportError> {
        let vr = [self.vr(name, ImportType::Boolean)?];
        check("fmi3SetBoolean", unsafe {
            (self.fmu.f.fmi3SetBoolean)(self.c, vr.as_ptr(), 1, [v].as_ptr(), 1)
        })
    }
    pub fn get_boolean(&self, name: &str) -> Result<bool, ImportError> {
        let vr = [self.vr(name, ImportType::Boolean)?];
        let mut out = [false];
        check("fmi3GetBoolean", unsafe {
            (self.fmu.f.fmi3GetBoolean)(self.c, vr.as_ptr(), 1, out.as_mut_ptr(), 1)
        })?;
        Ok(out[0])
    }
    /// fmi3GetFMUState into a new state.
    pub fn get_state(&self) -> Result<FmuState, ImportError> {
        let f = self
            .fmu
            .f
            .fmi3GetFMUState
            .ok_or(ImportError::Missing("fmi3GetFMUState"))?;
        let mut s: C = std::ptr::null_mut();
        check("fmi3GetFMUState", unsafe { f(self.c, &mut s) })?;
        Ok(FmuState(s))
    }
    pub fn set_state(&self, s: &FmuState) -> Result<c_int, ImportError> {
        let f = self
            .fmu
            .f
            .fmi3SetFMUState
            .ok_or(ImportError::Missing("fmi3SetFMUState"))?;
        Ok(unsafe { f(self.c, s.0) })
    }
    pub fn free_state(&self, s: FmuState) -> Result<c_int, ImportError> {
        let f = self
            .fmu
            .f
            .fmi3FreeFMUState
            .ok_or(ImportError::Missing("fmi3FreeFMUState"))?;
        let mut p = s.0;
        Ok(unsafe { f(self.c, &mut p) })
    }
    /// Serializes a state to bytes.
    pub fn serialize(&self, s: &FmuState) -> Result<Vec<u8>, ImportError> {
        let size = self
            .fmu
            .f
            .fmi3SerializedFMUStateSize
            .ok_or(ImportError::Missing("fmi3SerializedFMUStateSize"))?;
        let ser = self
            .fmu
            .f
            .fmi3SerializeFMUState
            .ok_or(ImportError::Missing("fmi3SerializeFMUState"))?;
        let mut n = 0usize;
        check("fmi3SerializedFMUStateSize", unsafe { size(self.c, s.0, &mut n) })?;
        let mut buf = vec![0u8; n];
        check("fmi3SerializeFMUState", unsafe {
            ser(self.c, s.0, buf.as_mut_ptr(), n)
        })?;
        Ok(buf)
    }
    /// Deserializes bytes into a new state (status and state pointer).
    pub fn deserialize(&self, bytes: &[u8]) -> Result<(c_int, FmuState), ImportError> {
        let f = self
            .fmu
            .f
            .fmi3DeserializeFMUState
            .ok_or(ImportError::Missing("fmi3DeserializeFMUState"))?;
        let mut s: C = std::ptr::null_mut();
        let st = unsafe { f(self.c, bytes.as_ptr(), bytes.len(), &mut s) };
        Ok((st, FmuState(s)))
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
        // SAFETY: `c` came from fmi3InstantiateCoSimulation of this library and is freed once.
        unsafe { (self.fmu.f.fmi3FreeInstance)(self.c) }
    }
}
