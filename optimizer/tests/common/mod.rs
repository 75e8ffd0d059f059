//! The synthetic FMUs for the optimizer's tests: the FMU library is built (or found) in the
//! target directory of these tests, then packaged with the synthetic reduced model.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::OnceLock;
use wheelrail_fmu::{build_fmu, FmiVersion};

/// `target/<profile>`, from the test executable `target/<profile>/deps/<test>-<hash>`.
fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    exe.parent()
        .and_then(Path::parent)
        .expect("target/<profile>")
        .to_path_buf()
}

/// `libwheelrail_fmu.so` of this profile. `cargo test` does not build the cdylib, so it is built
/// here once per test process (a no-op when tests/run_all.sh has built it); a library already
/// there is used when that build cannot run.
pub fn fmu_library() -> &'static Path {
    static LIB: OnceLock<PathBuf> = OnceLock::new();
    LIB.get_or_init(|| {
        let dir = profile_dir();
        let lib = dir.join("libwheelrail_fmu.so");
        let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
        let mut cmd = std::process::Command::new(cargo);
        cmd.current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/..")).args([
            "build",
            "--quiet",
            "-p",
            "wheelrail-fmu",
            "--lib",
        ]);
        if dir.file_name().is_some_and(|n| n == "release") {
            cmd.arg("--release");
        }
        // The build writes where this test binary lives.
        if let Some(target) = dir.parent() {
            cmd.env("CARGO_TARGET_DIR", target);
        }
        let built = cmd.status().map(|s| s.success()).unwrap_or(false);
        assert!(
            built || lib.exists(),
            "{} is missing and `cargo build -p wheelrail-fmu --lib` failed",
            lib.display()
        );
        lib
    })
}

/// A temporary directory, removed with everything in it when dropped.
#[derive(Debug)]
pub struct TempDir(PathBuf);

impl std::ops::Deref for TempDir {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A fresh temporary directory.
pub fn temp_dir(tag: &str) -> TempDir {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(0);
    let d = std::env::temp_dir().join(format!(
        "wheelrail-opt-{tag}-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    TempDir(d)
}

/// `name` in cargo's scratch folder for tests, written by `make` under a name of this process
/// and renamed into place: each run replaces the last (an FMU holds the ~130 MB debug library),
/// and other processes reading the old file do not notice.
fn scratch_file(name: &str, make: impl FnOnce(&Path)) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("optimizer-tests");
    std::fs::create_dir_all(&dir).expect("scratch folder");
    let out = dir.join(name);
    let part = dir.join(format!("{name}.{}", std::process::id()));
    make(&part);
    std::fs::rename(&part, &out).expect("rename into place");
    out
}

/// The synthetic FMU of `version` (built once per test process).
pub fn fmu(version: FmiVersion) -> &'static Path {
    static V2: OnceLock<PathBuf> = OnceLock::new();
    static V3: OnceLock<PathBuf> = OnceLock::new();
    let cell = match version {
        FmiVersion::V2 => &V2,
        FmiVersion::V3 => &V3,
    };
    cell.get_or_init(|| {
        scratch_file(&format!("WheelRail-{version:?}.fmu"), |out| {
            build_fmu(
                version,
                None,
                &wheelrail_fmu::synthetic::reduced_model(),
                fmu_library(),
                out,
            )
            .expect("build_fmu")
        })
    })
}

/// The synthetic reduced model written as a .wrm file (once per test process).
pub fn reduced_file() -> PathBuf {
    static FILE: OnceLock<PathBuf> = OnceLock::new();
    FILE.get_or_init(|| {
        scratch_file("synthetic.wrm", |out| {
            wheelrail_fmu::synthetic::reduced_model()
                .save(out)
                .expect("save the synthetic model")
        })
    })
    .clone()
}
