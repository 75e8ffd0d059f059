//! Test helpers: build the FMUs from the synthetic reduced model (`wheelrail_fmu::synthetic`, a
//! stand-in until the model pipeline exists) with the cdylib cargo built next to the tests.
//! Everything written is removed again or overwritten by the next run: an unpacked FMU holds
//! the debug library (~130 MB), and left behind by every test it filled the disk.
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

/// A temporary directory, removed with everything in it when dropped.
#[derive(Debug)]
pub struct TempDir(PathBuf);

impl std::ops::Deref for TempDir {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for TempDir {
    fn as_ref(&self) -> &Path {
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
        "wheelrail-fmu-{tag}-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    TempDir(d)
}

/// The FMU of `version`, built once per test process (packing the debug library takes seconds)
/// into cargo's scratch folder for tests under one name per version, so that each run replaces
/// the last; the file is written under a name of this process and renamed into place, which
/// other processes reading the old file do not notice. Callers only read it.
pub fn build(version: FmiVersion) -> PathBuf {
    static V2: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    static V3: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    let cell = match version {
        FmiVersion::V2 => &V2,
        FmiVersion::V3 => &V3,
    };
    cell.get_or_init(|| {
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fmu-tests");
        std::fs::create_dir_all(&dir).expect("scratch folder");
        let out = dir.join(format!("WheelRail-{version:?}.fmu"));
        let part = dir.join(format!("WheelRail-{version:?}.fmu.{}", std::process::id()));
        build_fmu(
            version,
            None,
            &wheelrail_fmu::synthetic::reduced_model(),
            &library(),
            &part,
        )
        .expect("build_fmu");
        std::fs::rename(&part, &out).expect("rename the FMU into place");
        out
    })
    .clone()
}

/// Builds and unpacks the FMU of `version` (the directory goes with the returned guard).
pub fn unpacked(version: FmiVersion) -> (TempDir, Description) {
    let fmu = build(version);
    let dir = temp_dir("unpacked");
    let d = unpack(&fmu, &dir).expect("unpack");
    (dir, d)
}

pub fn exists(p: &Path) -> bool {
    p.exists()
}
