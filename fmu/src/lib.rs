//! wheelrail-fmu: the wheel–rail stability model as an FMI 2.0 / FMI 3.0 Co-Simulation FMU
//! (modelIdentifier `WheelRail`), its packaging ([`build_fmu`]) and a small importer
//! ([`importer`]) that drives any FMU by variable names.
//!
//! Layers: `variables` (the one table) → `xml` (modelDescription.xml) and `model` (the physics,
//! free of FMI) → `instance` + `state` (state machine as data, logging, panics) → `fmi2` / `fmi3`
//! (the C entry points). One library serves both FMI versions.

pub mod fmi2;
pub mod fmi3;
pub mod importer;
pub mod instance;
pub mod logging;
pub mod model;
pub mod package;
pub mod resources;
pub mod snapshot;
pub mod state;
mod state_api;
pub mod synthetic;
pub mod variables;
pub mod xml;

pub use package::{build_fmu, PackageError};
pub use xml::{model_description, FmiVersion};
