//! `wheelrail fmu`: package the reduced model as an FMI 2.0 or 3.0 Co-Simulation FMU.

use super::args::FmuArgs;
use super::reduced_source::obtain_reduced;
use super::{CliError, CliResult};
use std::path::{Path, PathBuf};
use wheelrail_fmu::{build_fmu, FmiVersion};
use wheelrail_solver::reduced::ReducedModel;

/// The FMU library built with the `wheelrail` executable: cargo builds `libwheelrail_fmu.so`
/// into `deps/` as a dependency of the executable and copies it up beside it when the FMU
/// crate is built by itself. Of those present, the newest is taken.
pub fn fmu_library() -> Result<PathBuf, CliError> {
    let exe = std::env::current_exe().map_err(CliError::failure)?;
    let dir = exe
        .parent()
        .ok_or_else(|| CliError::Failure("cannot locate the executable's folder".into()))?;
    let newest = [
        dir.join("libwheelrail_fmu.so"),
        dir.join("deps/libwheelrail_fmu.so"),
        dir.join("../libwheelrail_fmu.so"),
    ]
    .into_iter()
    .filter_map(|p| {
        let modified = std::fs::metadata(&p).and_then(|m| m.modified()).ok()?;
        Some((modified, p))
    })
    .max_by_key(|(modified, _)| *modified);
    newest.map(|(_, p)| p).ok_or_else(|| {
        CliError::Failure(format!(
            "libwheelrail_fmu.so not found next to {}: build it with `cargo build --release -p wheelrail-fmu`",
            exe.display()
        ))
    })
}

/// Writes the FMU of `reduced` for `version` to `out`.
pub fn package(
    version: FmiVersion,
    model_file: Option<&Path>,
    reduced: &ReducedModel,
    out: &Path,
) -> CliResult {
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)
            .map_err(|e| CliError::Failure(format!("cannot create {}: {e}", dir.display())))?;
    }
    build_fmu(version, model_file, reduced, &fmu_library()?, out).map_err(CliError::failure)
}

pub fn run(args: FmuArgs) -> CliResult {
    let version = match args.fmi {
        2 => FmiVersion::V2,
        3 => FmiVersion::V3,
        v => return Err(CliError::Input(format!("--fmi {v}: expected 2 or 3"))),
    };
    let (_, reduced) = obtain_reduced(&args.source, args.reduced.as_deref(), &[])?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("out/WheelRail-fmi{}.fmu", args.fmi)));
    package(version, args.source.model.as_deref(), &reduced, &out)?;
    say!(
        "{}: FMI {} Co-Simulation FMU, reduced model {}",
        out.display(),
        args.fmi,
        reduced.basis
    );
    Ok(())
}
