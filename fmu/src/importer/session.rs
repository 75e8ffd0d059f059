//! One FMU as a black box: [`open`] unpacks it into a temporary directory, loads the library of
//! its FMI version and instantiates it once; [`CoSimulation`] is what the FMI 2 and FMI 3
//! instances have in common, by variable name.

use super::{fmi2, fmi3, unpack, Description, ImportError, Version};
use std::mem::ManuallyDrop;
use std::path::{Path, PathBuf};

/// A Co-Simulation instance of either FMI version, driven by variable names. Every call that the
/// FMU answers with Error or Fatal is an `Err`; [`CoSimulation::errors`] has what it logged.
pub trait CoSimulation: Send {
    fn description(&self) -> &Description;
    /// Back to the instantiated state with the start values.
    fn reset(&mut self) -> Result<(), ImportError>;
    fn set_real(&mut self, name: &str, v: f64) -> Result<(), ImportError>;
    fn set_integer(&mut self, name: &str, v: i32) -> Result<(), ImportError>;
    fn set_boolean(&mut self, name: &str, v: bool) -> Result<(), ImportError>;
    fn get_real(&mut self, name: &str) -> Result<f64, ImportError>;
    fn get_integer(&mut self, name: &str) -> Result<i32, ImportError>;
    /// Starts the experiment at `start` without a stop time and leaves initialization mode (FMI 2:
    /// SetupExperiment, Enter-, ExitInitializationMode; FMI 3: Enter-, ExitInitializationMode).
    fn initialize(&mut self, start: f64) -> Result<(), ImportError>;
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), ImportError>;
    fn terminate(&mut self) -> Result<(), ImportError>;
    /// Messages of status Error or worse logged since the last [`CoSimulation::clear_log`].
    fn errors(&self) -> Vec<String>;
    fn clear_log(&mut self);
}

fn check(function: &'static str, status: i32) -> Result<(), ImportError> {
    if status <= 1 {
        Ok(())
    } else {
        Err(ImportError::Status { function, status })
    }
}

impl CoSimulation for fmi2::Instance<'_> {
    fn description(&self) -> &Description {
        &self.fmu.description
    }
    fn reset(&mut self) -> Result<(), ImportError> {
        check("fmi2Reset", fmi2::Instance::reset(self))
    }
    fn set_real(&mut self, name: &str, v: f64) -> Result<(), ImportError> {
        fmi2::Instance::set_real(self, name, v)
    }
    fn set_integer(&mut self, name: &str, v: i32) -> Result<(), ImportError> {
        fmi2::Instance::set_integer(self, name, v)
    }
    fn set_boolean(&mut self, name: &str, v: bool) -> Result<(), ImportError> {
        fmi2::Instance::set_boolean(self, name, v)
    }
    fn get_real(&mut self, name: &str) -> Result<f64, ImportError> {
        fmi2::Instance::get_real(self, name)
    }
    fn get_integer(&mut self, name: &str) -> Result<i32, ImportError> {
        fmi2::Instance::get_integer(self, name)
    }
    fn initialize(&mut self, start: f64) -> Result<(), ImportError> {
        check("fmi2SetupExperiment", self.setup_experiment(start, None))?;
        check("fmi2EnterInitializationMode", self.enter_initialization_mode())?;
        check("fmi2ExitInitializationMode", self.exit_initialization_mode())
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), ImportError> {
        check("fmi2DoStep", fmi2::Instance::do_step(self, t, h))
    }
    fn terminate(&mut self) -> Result<(), ImportError> {
        check("fmi2Terminate", fmi2::Instance::terminate(self))
    }
    fn errors(&self) -> Vec<String> {
        fmi2::Instance::errors(self)
    }
    fn clear_log(&mut self) {
        self.log.clear();
    }
}

impl CoSimulation for fmi3::Instance<'_> {
    fn description(&self) -> &Description {
        &self.fmu.description
    }
    fn reset(&mut self) -> Result<(), ImportError> {
        check("fmi3Reset", fmi3::Instance::reset(self))
    }
    fn set_real(&mut self, name: &str, v: f64) -> Result<(), ImportError> {
        self.set_float64(name, v)
    }
    fn set_integer(&mut self, name: &str, v: i32) -> Result<(), ImportError> {
        self.set_int32(name, v)
    }
    fn set_boolean(&mut self, name: &str, v: bool) -> Result<(), ImportError> {
        fmi3::Instance::set_boolean(self, name, v)
    }
    fn get_real(&mut self, name: &str) -> Result<f64, ImportError> {
        self.get_float64(name)
    }
    fn get_integer(&mut self, name: &str) -> Result<i32, ImportError> {
        self.get_int32(name)
    }
    fn initialize(&mut self, start: f64) -> Result<(), ImportError> {
        check(
            "fmi3EnterInitializationMode",
            self.enter_initialization_mode(start, None),
        )?;
        check("fmi3ExitInitializationMode", self.exit_initialization_mode())
    }
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), ImportError> {
        let r = self.do_step_full(t, h);
        check("fmi3DoStep", r.status)?;
        if r.terminate_simulation {
            return Err(ImportError::Status {
                function: "fmi3DoStep (terminateSimulation)",
                status: r.status,
            });
        }
        Ok(())
    }
    fn terminate(&mut self) -> Result<(), ImportError> {
        check("fmi3Terminate", fmi3::Instance::terminate(self))
    }
    fn errors(&self) -> Vec<String> {
        fmi3::Instance::errors(self)
    }
    fn clear_log(&mut self) {
        self.log.clear();
    }
}

enum Library {
    V2(fmi2::Fmi2),
    V3(fmi3::Fmi3),
}

/// An FMU unpacked into its own temporary directory, its library loaded and one instance made.
/// It dereferences to the instance; dropping it frees the instance, unloads the library and
/// removes the directory.
pub struct Session {
    /// Borrows `*library`: freed first (see `Drop`).
    instance: ManuallyDrop<Box<dyn CoSimulation>>,
    library: ManuallyDrop<Box<Library>>,
    dir: PathBuf,
    version: Version,
}

impl Session {
    /// The FMI version of the FMU.
    pub fn version(&self) -> Version {
        self.version
    }

    /// The directory the FMU was unpacked into.
    pub fn dir(&self) -> &Path {
        &self.dir
    }
}

impl std::ops::Deref for Session {
    type Target = dyn CoSimulation;
    fn deref(&self) -> &Self::Target {
        &**self.instance
    }
}

impl std::ops::DerefMut for Session {
    fn deref_mut(&mut self) -> &mut Self::Target {
        &mut **self.instance
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        // SAFETY: each field is dropped once, the instance before the library it borrows.
        unsafe {
            ManuallyDrop::drop(&mut self.instance);
            ManuallyDrop::drop(&mut self.library);
        }
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

fn temp_dir() -> Result<PathBuf, ImportError> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(0);
    let d = std::env::temp_dir().join(format!(
        "wheelrail-import-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).map_err(|e| ImportError::Unpack {
        path: d.display().to_string(),
        message: e.to_string(),
    })?;
    Ok(d)
}

/// Unpacks `fmu`, loads its FMI 2 or FMI 3 Co-Simulation library (from modelDescription.xml's
/// `fmiVersion`) and instantiates it as `name`, with debug logging off (errors are still
/// recorded).
pub fn open(fmu: &Path, name: &str) -> Result<Session, ImportError> {
    let dir = temp_dir()?;
    let made = open_in(fmu, name, &dir);
    if made.is_err() {
        let _ = std::fs::remove_dir_all(&dir);
    }
    made
}

fn open_in(fmu: &Path, name: &str, dir: &Path) -> Result<Session, ImportError> {
    let description = unpack(fmu, dir)?;
    let version = description.version()?;
    let library = Box::new(match version {
        Version::Fmi2 => Library::V2(fmi2::Fmi2::load(dir, description)?),
        Version::Fmi3 => Library::V3(fmi3::Fmi3::load(dir, description)?),
    });
    // SAFETY: the instance borrows the boxed library, whose address does not change when the box
    // moves into the session, and which the session drops only after the instance.
    let lib: &'static Library = unsafe { &*(&*library as *const Library) };
    let instance: Box<dyn CoSimulation> = match lib {
        Library::V2(f) => {
            let mut o = fmi2::Options::for_dir(dir, false);
            o.logging_on = false;
            Box::new(f.instantiate(name, &o)?)
        }
        Library::V3(f) => {
            let mut o = fmi3::Options::for_dir(dir, true);
            o.logging_on = false;
            Box::new(f.instantiate(name, &o)?)
        }
    };
    Ok(Session {
        instance: ManuallyDrop::new(instance),
        library: ManuallyDrop::new(library),
        dir: dir.to_path_buf(),
        version,
    })
}
