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

/// A fresh temporary directory.
pub fn temp_dir(tag: &str) -> PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(0);
    let d = std::env::temp_dir().join(format!(
        "wheelrail-opt-{tag}-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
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
        let out = temp_dir("fmu").join(format!("WheelRail-{version:?}.fmu"));
        build_fmu(
            version,
            None,
            &wheelrail_fmu::synthetic::reduced_model(),
            fmu_library(),
            &out,
        )
        .expect("build_fmu");
        out
    })
}

/// The synthetic reduced model written as a .wrm file.
pub fn reduced_file() -> PathBuf {
    let path = temp_dir("wrm").join("synthetic.wrm");
    wheelrail_fmu::synthetic::reduced_model()
        .save(&path)
        .expect("save the synthetic model");
    path
}
