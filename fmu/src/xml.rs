//! modelDescription.xml for FMI 2.0 and FMI 3.0, generated from the variable table through serde
//! and quick-xml. Element order follows the XSDs.

use crate::instance::{INSTANTIATION_TOKEN, MODEL_IDENTIFIER};
use crate::logging::CATEGORIES;
use crate::variables::{self, Causality, Initial, VarType, Variability, Variable, UNITS};
use serde::Serialize;
use wheelrail_solver::reduced::ReducedModel;

/// FMI version of a generated FMU.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmiVersion {
    V2,
    V3,
}

/// A number as an xs:double attribute (shortest round-trip form).
fn num(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e7 || v.abs() < 1e-4) {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

#[derive(Serialize)]
struct BaseUnit {
    #[serde(rename = "@kg", skip_serializing_if = "Option::is_none")]
    kg: Option<i32>,
    #[serde(rename = "@m", skip_serializing_if = "Option::is_none")]
    m: Option<i32>,
    #[serde(rename = "@s", skip_serializing_if = "Option::is_none")]
    s: Option<i32>,
}

#[derive(Serialize)]
struct Unit {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "BaseUnit")]
    base: BaseUnit,
}

#[derive(Serialize)]
struct UnitDefinitions {
    #[serde(rename = "Unit")]
    units: Vec<Unit>,
}

#[derive(Serialize)]
struct Category {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@description")]
    description: &'static str,
}

#[derive(Serialize)]
struct LogCategories {
    #[serde(rename = "Category")]
    categories: Vec<Category>,
}

#[derive(Serialize)]
struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    start: &'static str,
    #[serde(rename = "@stopTime")]
    stop: &'static str,
    #[serde(rename = "@stepSize")]
    step: &'static str,
}

fn unit_definitions() -> UnitDefinitions {
    let e = |x: i32| (x != 0).then_some(x);
    UnitDefinitions {
        units: UNITS
            .iter()
            .map(|(name, [kg, m, s])| Unit {
                name,
                base: BaseUnit {
                    kg: e(*kg),
                    m: e(*m),
                    s: e(*s),
                },
            })
            .collect(),
    }
}

fn log_categories() -> LogCategories {
    LogCategories {
        categories: CATEGORIES
            .iter()
            .map(|(name, description)| Category { name, description })
            .collect(),
    }
}

const DEFAULT_EXPERIMENT: DefaultExperiment = DefaultExperiment {
    start: "0",
    stop: "0.5",
    step: "0.001",
};

fn causality(c: Causality) -> &'static str {
    match c {
        Causality::Independent => "independent",
        Causality::Parameter => "parameter",
        Causality::Input => "input",
        Causality::Output => "output",
    }
}

fn variability(v: Variability) -> &'static str {
    match v {
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

fn initial(i: Option<Initial>) -> Option<&'static str> {
    i.map(|i| match i {
        Initial::Exact => "exact",
        Initial::Calculated => "calculated",
    })
}

fn start_text(v: &Variable) -> Option<String> {
    v.start.map(|s| match v.ty {
        VarType::Boolean => (if s != 0.0 { "true" } else { "false" }).to_string(),
        VarType::Integer => format!("{}", s as i64),
        VarType::Real => num(s),
    })
}

/// The attributes shared by the FMI 2 type element and the FMI 3 variable element.
#[derive(Serialize)]
struct TypeAttrs {
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<String>,
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    min: Option<String>,
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    max: Option<String>,
    #[serde(rename = "@unit", skip_serializing_if = "Option::is_none")]
    unit: Option<&'static str>,
}

fn type_attrs(v: &Variable) -> TypeAttrs {
    let real = v.ty == VarType::Real;
    TypeAttrs {
        start: start_text(v),
        min: v.min.filter(|_| real).map(num),
        max: v.max.filter(|_| real).map(num),
        unit: v.unit.filter(|_| real),
    }
}

mod v2 {
    use super::*;

    #[derive(Serialize)]
    pub struct CoSimulation {
        #[serde(rename = "@modelIdentifier")]
        pub model_identifier: &'static str,
        #[serde(rename = "@canHandleVariableCommunicationStepSize")]
        pub variable_step: bool,
        #[serde(rename = "@canGetAndSetFMUstate")]
        pub get_set_state: bool,
        #[serde(rename = "@canSerializeFMUstate")]
        pub serialize_state: bool,
        #[serde(rename = "@canNotUseMemoryManagementFunctions")]
        pub no_memory_functions: bool,
        #[serde(rename = "@providesDirectionalDerivative")]
        pub directional_derivative: bool,
    }

    #[derive(Serialize)]
    pub enum TypeElement {
        Real(TypeAttrs),
        Integer(TypeAttrs),
        Boolean(TypeAttrs),
    }

    #[derive(Serialize)]
    pub struct ScalarVariable {
        #[serde(rename = "@name")]
        pub name: &'static str,
        #[serde(rename = "@valueReference")]
        pub vr: u32,
        #[serde(rename = "@description")]
        pub description: String,
        #[serde(rename = "@causality")]
        pub causality: &'static str,
        #[serde(rename = "@variability")]
        pub variability: &'static str,
        #[serde(rename = "@initial", skip_serializing_if = "Option::is_none")]
        pub initial: Option<&'static str>,
        #[serde(rename = "$value")]
        pub ty: TypeElement,
    }

    #[derive(Serialize)]
    pub struct ModelVariables {
        #[serde(rename = "ScalarVariable")]
        pub vars: Vec<ScalarVariable>,
    }

    #[derive(Serialize)]
    pub struct Unknown {
        #[serde(rename = "@index")]
        pub index: usize,
    }

    #[derive(Serialize)]
    pub struct Unknowns {
        #[serde(rename = "Unknown")]
        pub items: Vec<Unknown>,
    }

    #[derive(Serialize)]
    pub struct ModelStructure {
        #[serde(rename = "Outputs")]
        pub outputs: Unknowns,
        #[serde(rename = "InitialUnknowns")]
        pub initial_unknowns: Unknowns,
    }

    #[derive(Serialize)]
    #[serde(rename = "fmiModelDescription")]
    pub struct ModelDescription {
        #[serde(rename = "@fmiVersion")]
        pub fmi_version: &'static str,
        #[serde(rename = "@modelName")]
        pub model_name: &'static str,
        #[serde(rename = "@guid")]
        pub guid: &'static str,
        #[serde(rename = "@description")]
        pub description: String,
        #[serde(rename = "@generationTool")]
        pub tool: String,
        #[serde(rename = "@variableNamingConvention")]
        pub naming: &'static str,
        #[serde(rename = "@numberOfEventIndicators")]
        pub event_indicators: u32,
        #[serde(rename = "CoSimulation")]
        pub co_simulation: CoSimulation,
        #[serde(rename = "UnitDefinitions")]
        pub units: UnitDefinitions,
        #[serde(rename = "LogCategories")]
        pub log_categories: LogCategories,
        #[serde(rename = "DefaultExperiment")]
        pub default_experiment: DefaultExperiment,
        #[serde(rename = "ModelVariables")]
        pub variables: ModelVariables,
        #[serde(rename = "ModelStructure")]
        pub structure: ModelStructure,
    }
}

mod v3 {
    use super::*;

    #[derive(Serialize)]
    pub struct CoSimulation {
        #[serde(rename = "@modelIdentifier")]
        pub model_identifier: &'static str,
        #[serde(rename = "@canHandleVariableCommunicationStepSize")]
        pub variable_step: bool,
        #[serde(rename = "@canGetAndSetFMUState")]
        pub get_set_state: bool,
        #[serde(rename = "@canSerializeFMUState")]
        pub serialize_state: bool,
        #[serde(rename = "@providesDirectionalDerivatives")]
        pub directional_derivatives: bool,
        #[serde(rename = "@hasEventMode")]
        pub event_mode: bool,
    }

    #[derive(Serialize)]
    pub struct Var {
        #[serde(rename = "@name")]
        pub name: &'static str,
        #[serde(rename = "@valueReference")]
        pub vr: u32,
        #[serde(rename = "@description")]
        pub description: String,
        #[serde(rename = "@causality")]
        pub causality: &'static str,
        #[serde(rename = "@variability")]
        pub variability: &'static str,
        #[serde(rename = "@initial", skip_serializing_if = "Option::is_none")]
        pub initial: Option<&'static str>,
        #[serde(flatten)]
        pub attrs: TypeAttrs,
    }

    #[derive(Serialize)]
    pub enum Variable {
        Float64(Var),
        Int32(Var),
        Boolean(Var),
    }

    #[derive(Serialize)]
    pub struct ModelVariables {
        #[serde(rename = "$value")]
        pub vars: Vec<Variable>,
    }

    #[derive(Serialize)]
    pub struct Reference {
        #[serde(rename = "@valueReference")]
        pub vr: u32,
    }

    #[derive(Serialize)]
    pub struct ModelStructure {
        #[serde(rename = "Output")]
        pub outputs: Vec<Reference>,
        #[serde(rename = "InitialUnknown")]
        pub initial_unknowns: Vec<Reference>,
    }

    #[derive(Serialize)]
    #[serde(rename = "fmiModelDescription")]
    pub struct ModelDescription {
        #[serde(rename = "@fmiVersion")]
        pub fmi_version: &'static str,
        #[serde(rename = "@modelName")]
        pub model_name: &'static str,
        #[serde(rename = "@instantiationToken")]
        pub token: &'static str,
        #[serde(rename = "@description")]
        pub description: String,
        #[serde(rename = "@generationTool")]
        pub tool: String,
        #[serde(rename = "@variableNamingConvention")]
        pub naming: &'static str,
        #[serde(rename = "CoSimulation")]
        pub co_simulation: CoSimulation,
        #[serde(rename = "UnitDefinitions")]
        pub units: UnitDefinitions,
        #[serde(rename = "LogCategories")]
        pub log_categories: LogCategories,
        #[serde(rename = "DefaultExperiment")]
        pub default_experiment: DefaultExperiment,
        #[serde(rename = "ModelVariables")]
        pub variables: ModelVariables,
        #[serde(rename = "ModelStructure")]
        pub structure: ModelStructure,
    }
}

fn description(model: &ReducedModel) -> String {
    format!(
        "Friction-induced instability of four wheels sliding on a rail (reduced model: {})",
        model.basis
    )
}

fn tool() -> String {
    format!("wheelrail {}", env!("CARGO_PKG_VERSION"))
}

fn to_xml<T: Serialize>(md: &T) -> Result<String, String> {
    let mut body = String::new();
    let mut ser = quick_xml::se::Serializer::new(&mut body);
    ser.indent(' ', 2);
    md.serialize(ser).map_err(|e| e.to_string())?;
    Ok(format!("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n{body}\n"))
}

/// modelDescription.xml for `version` of the FMU built on `model`.
pub fn model_description(version: FmiVersion, model: &ReducedModel) -> Result<String, String> {
    let table = variables::table(model);
    let outputs: Vec<&Variable> = table
        .iter()
        .filter(|v| v.causality == Causality::Output)
        .collect();
    match version {
        FmiVersion::V2 => {
            let vars = table
                .iter()
                .map(|v| v2::ScalarVariable {
                    name: v.name,
                    vr: v.vr,
                    description: v.description.clone(),
                    causality: causality(v.causality),
                    variability: variability(v.variability),
                    initial: initial(v.initial).filter(|_| v.causality != Causality::Input),
                    ty: match v.ty {
                        VarType::Real => v2::TypeElement::Real(type_attrs(v)),
                        VarType::Integer => v2::TypeElement::Integer(type_attrs(v)),
                        VarType::Boolean => v2::TypeElement::Boolean(type_attrs(v)),
                    },
                })
                .collect();
            // FMI 2 indices are 1-based positions in ModelVariables (= value reference + 1 here).
            let unknowns = || v2::Unknowns {
                items: outputs
                    .iter()
                    .map(|v| v2::Unknown {
                        index: v.vr as usize + 1,
                    })
                    .collect(),
            };
            to_xml(&v2::ModelDescription {
                fmi_version: "2.0",
                model_name: MODEL_IDENTIFIER,
                guid: INSTANTIATION_TOKEN,
                description: description(model),
                tool: tool(),
                naming: "flat",
                event_indicators: 0,
                co_simulation: v2::CoSimulation {
                    model_identifier: MODEL_IDENTIFIER,
                    variable_step: true,
                    get_set_state: true,
                    serialize_state: true,
                    no_memory_functions: true,
                    directional_derivative: false,
                },
                units: unit_definitions(),
                log_categories: log_categories(),
                default_experiment: DEFAULT_EXPERIMENT,
                variables: v2::ModelVariables { vars },
                structure: v2::ModelStructure {
                    outputs: unknowns(),
                    initial_unknowns: unknowns(),
                },
            })
        }
        FmiVersion::V3 => {
            let vars = table
                .iter()
                .map(|v| {
                    let var = v3::Var {
                        name: v.name,
                        vr: v.vr,
                        description: v.description.clone(),
                        causality: causality(v.causality),
                        variability: variability(v.variability),
                        initial: initial(v.initial).filter(|_| v.causality != Causality::Input),
                        attrs: type_attrs(v),
                    };
                    match v.ty {
                        VarType::Real => v3::Variable::Float64(var),
                        VarType::Integer => v3::Variable::Int32(var),
                        VarType::Boolean => v3::Variable::Boolean(var),
                    }
                })
                .collect();
            let refs = || outputs.iter().map(|v| v3::Reference { vr: v.vr }).collect();
            to_xml(&v3::ModelDescription {
                fmi_version: "3.0",
                model_name: MODEL_IDENTIFIER,
                token: INSTANTIATION_TOKEN,
                description: description(model),
                tool: tool(),
                naming: "flat",
                co_simulation: v3::CoSimulation {
                    model_identifier: MODEL_IDENTIFIER,
                    variable_step: true,
                    get_set_state: true,
                    serialize_state: true,
                    directional_derivatives: false,
                    event_mode: false,
                },
                units: unit_definitions(),
                log_categories: log_categories(),
                default_experiment: DEFAULT_EXPERIMENT,
                variables: v3::ModelVariables { vars },
                structure: v3::ModelStructure {
                    outputs: refs(),
                    initial_unknowns: refs(),
                },
            })
        }
    }
}
