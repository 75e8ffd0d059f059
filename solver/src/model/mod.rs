//! The model file: TOML with one table per section of the vocabulary ([`SPECS`]), every key
//! optional (defaults are the paper's nominal model), unknown keys refused.
//!
//! Validation happens before any work: [`Model::from_toml_str`] and [`Model::set`] return a
//! [`ModelError`] naming the key, the value and what is allowed.

mod defaults_file;
mod params;
pub mod rail60;
mod spec;
mod validate;

pub use defaults_file::default_model_file;
pub use params::{Parameters, SPECS};
pub use spec::{Kind, ParamSpec, Range};

use thiserror::Error;

/// An invalid model file, parameter name or value.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ModelError {
    #[error("model file is not valid TOML: {0}")]
    Syntax(String),
    #[error("unknown section [{section}]: allowed sections are {allowed}")]
    UnknownSection { section: String, allowed: String },
    #[error("unknown key `{key}` in section [{section}]: allowed keys are {allowed}")]
    UnknownKey {
        section: String,
        key: String,
        allowed: String,
    },
    #[error("unknown parameter `{name}`: known parameters are {allowed}")]
    UnknownParameter { name: String, allowed: String },
    #[error("`{key}` = {value}: expected {expected}")]
    WrongType {
        key: String,
        value: String,
        expected: String,
    },
    #[error("`{key}` = {value} is not allowed: expected {allowed}")]
    OutOfRange {
        key: String,
        value: String,
        allowed: String,
    },
    #[error("{0}")]
    Inconsistent(String),
}

/// A validated set of parameters.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Model {
    pub params: Parameters,
}

/// The spec of the parameter called `name`.
pub fn spec(name: &str) -> Option<&'static ParamSpec> {
    SPECS.iter().find(|s| s.name == name)
}

fn section_names() -> Vec<&'static str> {
    let mut names: Vec<&'static str> = Vec::new();
    for s in SPECS {
        if !names.contains(&s.section) {
            names.push(s.section);
        }
    }
    names
}

fn list(names: impl Iterator<Item = &'static str>) -> String {
    names.collect::<Vec<_>>().join(", ")
}

impl Model {
    /// Parses and validates a model file.
    pub fn from_toml_str(text: &str) -> Result<Model, ModelError> {
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| ModelError::Syntax(e.to_string()))?;
        let mut model = Model::default();
        for (section, body) in &table {
            if !section_names().contains(&section.as_str()) {
                return Err(ModelError::UnknownSection {
                    section: section.clone(),
                    allowed: list(section_names().into_iter()),
                });
            }
            let Some(body) = body.as_table() else {
                return Err(ModelError::WrongType {
                    key: section.clone(),
                    value: body.to_string(),
                    expected: "a table of keys".into(),
                });
            };
            for (key, value) in body {
                let Some(spec) = SPECS.iter().find(|s| s.section == section && s.name == key) else {
                    return Err(ModelError::UnknownKey {
                        section: section.clone(),
                        key: key.clone(),
                        allowed: list(SPECS.iter().filter(|s| s.section == section).map(|s| s.name)),
                    });
                };
                let v = toml_number(spec, value)?;
                model.set(key, v)?;
            }
        }
        model.check_consistency()?;
        Ok(model)
    }

    /// Reads and validates a model file from disk.
    pub fn from_file(path: &std::path::Path) -> Result<Model, ModelError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ModelError::Syntax(format!("cannot read {}: {e}", path.display())))?;
        Model::from_toml_str(&text)
    }

    /// Sets one parameter after checking its name, kind and range. Cross-parameter consistency
    /// is checked by [`Model::check_consistency`].
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), ModelError> {
        let Some(spec) = spec(name) else {
            return Err(ModelError::UnknownParameter {
                name: name.into(),
                allowed: list(SPECS.iter().map(|s| s.name)),
            });
        };
        validate::check_value(spec, value)?;
        let slot = self.params.slot(name).expect("every spec has a field");
        *slot = value;
        Ok(())
    }

    /// Applies `NAME=VALUE` (as given to `--set`); booleans accept true/false. Checks the value
    /// against its own range only: call [`Model::check_consistency`] once all are applied.
    pub fn set_assignment(&mut self, assignment: &str) -> Result<(), ModelError> {
        let Some((name, value)) = assignment.split_once('=') else {
            return Err(ModelError::WrongType {
                key: assignment.into(),
                value: String::new(),
                expected: "NAME=VALUE".into(),
            });
        };
        let name = name.trim();
        let value = value.trim();
        let parsed = match value {
            "true" => Ok(1.0),
            "false" => Ok(0.0),
            v => v.parse::<f64>(),
        };
        let Ok(v) = parsed else {
            return Err(ModelError::WrongType {
                key: name.into(),
                value: value.into(),
                expected: "a number".into(),
            });
        };
        self.set(name, v)
    }

    /// Checks relations between parameters (band order, mesh fine enough for the band, geometry).
    pub fn check_consistency(&self) -> Result<(), ModelError> {
        validate::check_consistency(&self.params)
    }

    /// Whether the wheels slide (friction coupling present).
    pub fn sliding(&self) -> bool {
        self.params.sliding != 0.0
    }
}

fn toml_number(spec: &ParamSpec, value: &toml::Value) -> Result<f64, ModelError> {
    let wrong = |expected: &str| ModelError::WrongType {
        key: spec.name.into(),
        value: value.to_string(),
        expected: expected.into(),
    };
    match (spec.kind, value) {
        (Kind::Bool, toml::Value::Boolean(b)) => Ok(if *b { 1.0 } else { 0.0 }),
        (Kind::Bool, _) => Err(wrong("true or false")),
        (_, toml::Value::Float(f)) => Ok(*f),
        (_, toml::Value::Integer(i)) => Ok(*i as f64),
        (Kind::Integer, _) => Err(wrong("a whole number")),
        (Kind::Real, _) => Err(wrong("a number")),
    }
}
