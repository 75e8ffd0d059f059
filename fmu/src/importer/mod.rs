//! A small FMU importer on `libloading`: unpack an FMU, read its variables from
//! modelDescription.xml, and drive FMI 2 ([`fmi2::Fmi2`]) or FMI 3 ([`fmi3::Fmi3`]) Co-Simulation
//! by variable name. Used by the FMU's tests and by the optimizer, which drives any FMU through
//! [`CoSimulation`] and [`open`].

pub mod fmi2;
pub mod fmi3;
mod session;

pub use session::{open, CoSimulation, Session};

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
    #[error("{function} returned NULL: {messages}")]
    Null {
        function: &'static str,
        messages: String,
    },
    #[error("the FMU does not export {0}")]
    Missing(&'static str),
}

impl ImportError {
    /// Instantiation failed: the messages the FMU logged meanwhile (status, category, message).
    fn null(function: &'static str, log: &[(i32, String, String)]) -> ImportError {
        let messages: Vec<&str> = log.iter().map(|(_, _, m)| m.as_str()).collect();
        ImportError::Null {
            function,
            messages: if messages.is_empty() {
                "the FMU logged no message".into()
            } else {
                messages.join("; ")
            },
        }
    }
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
    /// `parameter`, `input`, `output`, … (`local` when the XML gives none).
    pub causality: String,
    /// `fixed`, `tunable`, `discrete`, `continuous` (`continuous` when the XML gives none).
    pub variability: String,
    /// Start value (Booleans 1/0), min and max, where the XML gives them as numbers.
    pub start: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
}

/// FMI major version of a description.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Version {
    Fmi2,
    Fmi3,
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

    /// FMI 2 or FMI 3, from `fmiVersion` (any other version is an error).
    pub fn version(&self) -> Result<Version, ImportError> {
        match self.fmi_version.split('.').next() {
            Some("2") => Ok(Version::Fmi2),
            Some("3") => Ok(Version::Fmi3),
            _ => Err(ImportError::Description(format!(
                "fmiVersion = \"{}\" is not supported (2.0 or 3.0)",
                self.fmi_version
            ))),
        }
    }
}

#[derive(Deserialize)]
struct XmlCs {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: String,
}

/// `start`, `min` and `max` of an FMI 2 type element.
#[derive(Deserialize, Default)]
struct XmlAttrs {
    #[serde(rename = "@start", default)]
    start: Option<String>,
    #[serde(rename = "@min", default)]
    min: Option<String>,
    #[serde(rename = "@max", default)]
    max: Option<String>,
}

#[derive(Deserialize)]
struct XmlVariable {
    #[serde(rename = "@name")]
    name: String,
    #[serde(rename = "@valueReference")]
    vr: u32,
    #[serde(rename = "@causality", default)]
    causality: Option<String>,
    #[serde(rename = "@variability", default)]
    variability: Option<String>,
    /// FMI 3: `start`, `min`, `max` on the variable itself.
    #[serde(rename = "@start", default)]
    start: Option<String>,
    #[serde(rename = "@min", default)]
    min: Option<String>,
    #[serde(rename = "@max", default)]
    max: Option<String>,
    #[serde(rename = "Real")]
    real: Option<XmlAttrs>,
    #[serde(rename = "Integer")]
    integer: Option<XmlAttrs>,
    #[serde(rename = "Boolean")]
    boolean: Option<XmlAttrs>,
    /// FMI 3 arrays: such a variable is not a scalar, and the importer does not drive it.
    #[serde(rename = "Dimension", default)]
    dimensions: Vec<serde::de::IgnoredAny>,
}

/// A number of the XML (`true`/`false` as 1/0); `None` for anything else (e.g. an array start).
fn number(text: Option<&str>) -> Option<f64> {
    match text?.trim() {
        "true" => Some(1.0),
        "false" => Some(0.0),
        t => t.parse().ok(),
    }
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
        co_simulation: Option<XmlCs>,
        #[serde(rename = "ModelVariables")]
        variables: Vars,
    }
    #[derive(Deserialize)]
    struct Vars {
        #[serde(rename = "$value", default)]
        items: Vec<XmlAny>,
    }
    let root: Root = quick_xml::de::from_str(xml).map_err(|e| ImportError::Description(e.to_string()))?;
    let co_simulation = root.co_simulation.ok_or_else(|| {
        ImportError::Description("no <CoSimulation> element: the FMU does not support Co-Simulation".into())
    })?;
    let variables = root
        .variables
        .items
        .into_iter()
        .filter_map(|item| {
            let (mut v, ty) = match item {
                XmlAny::ScalarVariable(mut v) => {
                    // FMI 2: the attributes belong to the type element.
                    let (ty, a) = if let Some(a) = v.real.take() {
                        (ImportType::Real, a)
                    } else if let Some(a) = v.integer.take() {
                        (ImportType::Integer, a)
                    } else if let Some(a) = v.boolean.take() {
                        (ImportType::Boolean, a)
                    } else {
                        (ImportType::Other, XmlAttrs::default())
                    };
                    (v.start, v.min, v.max) = (a.start, a.min, a.max);
                    (v, ty)
                }
                XmlAny::Float64(v) => (v, ImportType::Real),
                XmlAny::Int32(v) => (v, ImportType::Integer),
                XmlAny::Boolean(v) => (v, ImportType::Boolean),
                XmlAny::Other => return None,
            };
            let ty = if v.dimensions.is_empty() {
                ty
            } else {
                ImportType::Other
            };
            let (start, min, max) = (v.start.take(), v.min.take(), v.max.take());
            Some(ImportVariable {
                name: v.name,
                vr: v.vr,
                ty,
                causality: v.causality.unwrap_or_else(|| "local".into()),
                variability: v.variability.unwrap_or_else(|| "continuous".into()),
                start: number(start.as_deref()),
                min: number(min.as_deref()),
                max: number(max.as_deref()),
            })
        })
        .collect();
    let d = Description {
        fmi_version: root.fmi_version,
        model_identifier: co_simulation.model_identifier,
        token: root.guid.or(root.token).unwrap_or_default(),
        variables,
    };
    d.version()?;
    Ok(d)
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
    let xml = std::fs::read_to_string(dir.join("modelDescription.xml"))
        .map_err(|e| err(format!("modelDescription.xml: {e}")))?;
    parse_description(&xml)
}

/// Path of the library inside an unpacked FMU (`binaries/linux64` for FMI 2,
/// `binaries/x86_64-linux` for FMI 3).
pub fn library_path(dir: &Path, d: &Description) -> PathBuf {
    let platform = match d.version() {
        Ok(Version::Fmi2) => "linux64",
        _ => "x86_64-linux",
    };
    dir.join("binaries")
        .join(platform)
        .join(format!("{}.so", d.model_identifier))
}
