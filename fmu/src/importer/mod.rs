//! A small FMU importer on `libloading`: unpack an FMU, read its variables from
//! modelDescription.xml, and drive FMI 2 ([`fmi2::Fmi2`]) or FMI 3 ([`fmi3::Fmi3`]) Co-Simulation
//! by variable name. Used by the FMU's tests and reusable by the optimizer.

pub mod fmi2;
pub mod fmi3;

use serde::Deserialize;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Importer errors.
#[derive(Debug, Error)]
pub enum ImportError {
    #[error("cannot unpack {path}: {message}")]
    Unpack { path: String, message: String },
    #[error("modelDescription.xml: {0}")]
    Description(String),
    #[error("cannot load {path}: {message}")]
    Load { path: String, message: String },
    #[error("{function} returned status {status}")]
    Status { function: &'static str, status: i32 },
    #[error("unknown variable `{0}`")]
    UnknownVariable(String),
    #[error("{0} returned NULL")]
    Null(&'static str),
}

/// Scalar type of an imported variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ImportType {
    Real,
    Integer,
    Boolean,
    Other,
}

/// One variable of an imported FMU.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportVariable {
    pub name: String,
    pub vr: u32,
    pub ty: ImportType,
    pub causality: String,
}

/// What the importer needs from modelDescription.xml.
#[derive(Clone, Debug, PartialEq)]
pub struct Description {
    pub fmi_version: String,
    pub model_identifier: String,
    /// GUID (FMI 2) or instantiationToken (FMI 3).
    pub token: String,
    pub variables: Vec<ImportVariable>,
}

impl Description {
    pub fn variable(&self, name: &str) -> Result<&ImportVariable, ImportError> {
        self.variables
            .iter()
            .find(|v| v.name == name)
            .ok_or_else(|| ImportError::UnknownVariable(name.into()))
    }
}

#[derive(Deserialize)]
struct XmlCs {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: String,
}

#[derive(Deserialize)]
struct XmlVariable {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@valueReference")]
    vr: u32,
    #[serde(rename = "@causality", default)]
    causality: Option<String>,
    #[serde(rename = "Real")]
    real: Option<serde::de::IgnoredAny>,
    #[serde(rename = "Integer")]
    integer: Option<serde::de::IgnoredAny>,
    #[serde(rename = "Boolean")]
    boolean: Option<serde::de::IgnoredAny>,
}

#[derive(Deserialize)]
enum XmlAny {
    ScalarVariable(XmlVariable),
    Float64(XmlVariable),
    Int32(XmlVariable),
    Boolean(XmlVariable),
    #[serde(other)]
    Other,
}

/// Parses the parts of modelDescription.xml that the importer uses.
pub fn parse_description(xml: &str) -> Result<Description, ImportError> {
    #[derive(Deserialize)]
    struct Root {
        #[serde(rename = "@fmiVersion")]
        fmi_version: String,
        #[serde(rename = "@guid")]
        guid: Option<String>,
        #[serde(rename = "@instantiationToken")]
        token: Option<String>,
        #[serde(rename = "CoSimulation")]
        co_simulation: XmlCs,
        #[serde(rename = "ModelVariables")]
        variables: Vars,
    }
    #[derive(Deserialize)]
    struct Vars {
        #[serde(rename = "$value", default)]
        items: Vec<XmlAny>,
    }
    let root: Root = quick_xml::de::from_str(xml).map_err(|e| ImportError::Description(e.to_string()))?;
    let variables = root
        .variables
        .items
        .into_iter()
        .filter_map(|item| {
            let (v, ty) = match item {
                XmlAny::ScalarVariable(v) => {
                    let ty = if v.real.is_some() {
                        ImportType::Real
                    } else if v.integer.is_some() {
                        ImportType::Integer
                    } else if v.boolean.is_some() {
                        ImportType::Boolean
                    } else {
                        ImportType::Other
                    };
                    (v, ty)
                }
                XmlAny::Float64(v) => (v, ImportType::Real),
                XmlAny::Int32(v) => (v, ImportType::Integer),
                XmlAny::Boolean(v) => (v, ImportType::Boolean),
                XmlAny::Other => return None,
            };
            Some(ImportVariable {
                name: v.name,
                vr: v.vr,
                ty,
                causality: v.causality.unwrap_or_else(|| "local".into()),
            })
        })
        .collect();
    Ok(Description {
        fmi_version: root.fmi_version,
        model_identifier: root.co_simulation.model_identifier,
        token: root.guid.or(root.token).unwrap_or_default(),
        variables,
    })
}

/// Unpacks `fmu` into `dir` and returns its description.
pub fn unpack(fmu: &Path, dir: &Path) -> Result<Description, ImportError> {
    let err = |e: String| ImportError::Unpack {
        path: fmu.display().to_string(),
        message: e,
    };
    let file = std::fs::File::open(fmu).map_err(|e| err(e.to_string()))?;
    let mut zip = zip::ZipArchive::new(file).map_err(|e| err(e.to_string()))?;
    zip.extract(dir).map_err(|e| err(e.to_string()))?;
    let xml = std::fs::read_to_string(dir.join("modelDescription.xml")).map_err(|e| err(e.to_string()))?;
    parse_description(&xml)
}

/// Path of the library inside an unpacked FMU.
pub fn library_path(dir: &Path, d: &Description) -> PathBuf {
    let platform = if d.fmi_version.starts_with('2') {
        "linux64"
    } else {
        "x86_64-linux"
    };
    dir.join("binaries")
        .join(platform)
        .join(format!("{}.so", d.model_identifier))
}
