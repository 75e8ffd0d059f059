//! Test helpers: build the FMUs from the synthetic reduced model (`wheelrail_fmu::synthetic`, a
//! stand-in until the model pipeline exists) with the cdylib cargo built next to the tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use wheelrail_fmu::importer::{unpack, Description};
use wheelrail_fmu::{build_fmu, FmiVersion};

/// `target/<profile>/libwheelrail_fmu.so`.
pub fn library() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let dir = exe.parent().and_then(|d| d.parent()).expect("target/<profile>");
    dir.join("libwheelrail_fmu.so")
}

/// A fresh temporary directory.
pub fn temp_dir(tag: &str) -> PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(0);
    let d = std::env::temp_dir().join(format!(
        "wheelrail-fmu-{tag}-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

/// Builds the FMU of `version` (once per test process: packing the debug library takes seconds)
/// and returns its path; callers only read it.
pub fn build(version: FmiVersion) -> PathBuf {
    static V2: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    static V3: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    let cell = match version {
        FmiVersion::V2 => &V2,
        FmiVersion::V3 => &V3,
    };
    cell.get_or_init(|| {
        let dir = temp_dir("build");
        let out = dir.join("WheelRail.fmu");
        build_fmu(
            version,
            None,
            &wheelrail_fmu::synthetic::reduced_model(),
            &library(),
            &out,
        )
        .expect("build_fmu");
        out
    })
    .clone()
}

/// Builds and unpacks the FMU of `version`.
pub fn unpacked(version: FmiVersion) -> (PathBuf, Description) {
    let fmu = build(version);
    let dir = temp_dir("unpacked");
    let d = unpack(&fmu, &dir).expect("unpack");
    (dir, d)
}

pub fn exists(p: &Path) -> bool {
    p.exists()
}
