//! Packaging: the .fmu zip with modelDescription.xml at the root, the library under
//! `binaries/<platform>/WheelRail.so`, and `resources/{model.toml, reduced.wrm}`.

use crate::instance::{MODEL_IDENTIFIER, REDUCED_FILE};
use crate::xml::{model_description, FmiVersion};
use std::io::Write;
use std::path::Path;
use thiserror::Error;
use wheelrail_solver::reduced::ReducedModel;

/// Why an FMU could not be written.
#[derive(Debug, Error)]
pub enum PackageError {
    #[error("cannot read {path}: {message}")]
    Read { path: String, message: String },
    #[error("cannot write {path}: {message}")]
    Write { path: String, message: String },
    #[error("cannot generate modelDescription.xml: {0}")]
    Xml(String),
}

/// The platform folder of the library inside the FMU.
pub fn binary_dir(version: FmiVersion) -> &'static str {
    match version {
        FmiVersion::V2 => "binaries/linux64",
        FmiVersion::V3 => "binaries/x86_64-linux",
    }
}

/// Writes the FMU `out` for `version`: `library` is the built cdylib (`libwheelrail_fmu.so`),
/// `model_file` the model file shipped as `resources/model.toml` (the default file when `None`).
pub fn build_fmu(
    version: FmiVersion,
    model_file: Option<&Path>,
    reduced: &ReducedModel,
    library: &Path,
    out: &Path,
) -> Result<(), PackageError> {
    let read = |p: &Path| {
        std::fs::read(p).map_err(|e| PackageError::Read {
            path: p.display().to_string(),
            message: e.to_string(),
        })
    };
    let lib = read(library)?;
    let toml = match model_file {
        Some(p) => read(p)?,
        None => wheelrail_solver::model::default_model_file().into_bytes(),
    };
    let xml = model_description(version, reduced).map_err(PackageError::Xml)?;
    let werr = |e: String| PackageError::Write {
        path: out.display().to_string(),
        message: e,
    };
    let file = std::fs::File::create(out).map_err(|e| werr(e.to_string()))?;
    let mut zip = zip::ZipWriter::new(file);
    let opts = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated)
        .unix_permissions(0o644);
    let entries: [(String, &[u8]); 4] = [
        ("modelDescription.xml".into(), xml.as_bytes()),
        (format!("{}/{MODEL_IDENTIFIER}.so", binary_dir(version)), &lib),
        ("resources/model.toml".into(), &toml),
        (format!("resources/{REDUCED_FILE}"), &reduced.to_bytes()),
    ];
    for (name, data) in entries {
        zip.start_file(name, opts).map_err(|e| werr(e.to_string()))?;
        zip.write_all(data).map_err(|e| werr(e.to_string()))?;
    }
    zip.finish().map_err(|e| werr(e.to_string()))?;
    Ok(())
}
