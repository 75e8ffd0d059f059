//! The optimization result, serializable to the `optimize` JSON.

use super::objective::PointEval;
use super::problem::{ObjectiveKind, Problem};
use serde::Serialize;
use std::collections::BTreeMap;

/// The mode that sets the worst case at a point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WorstMode {
    /// Index into `scenarios`.
    pub scenario: usize,
    pub label: String,
    pub frequency_hz: f64,
    /// Effective damping ratio ζ = −2 Re λ / |Im λ|.
    pub zeta: f64,
    /// Re λ (1/s).
    pub growth_rate: f64,
}

/// A design point of the result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PointReport {
    /// Design variable name → value (SI).
    pub parameters: BTreeMap<String, f64>,
    /// Worst case over scenarios and modes (−ζ or Re λ).
    pub objective: f64,
    /// Worst case per scenario.
    pub scenario_objectives: Vec<f64>,
    /// Constraint name → value of the constrained quantity.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    pub constraints: BTreeMap<String, f64>,
    pub worst_mode: Option<WorstMode>,
    /// Largest normalized constraint violation (0 when feasible).
    #[serde(skip)]
    pub violation: f64,
}

impl PointReport {
    pub fn new(problem: &Problem, p: &PointEval) -> Self {
        let worst_mode = p.worst().map(|k| {
            let pc = &p.pieces[k];
            WorstMode {
                scenario: pc.scenario,
                label: pc.label.clone(),
                frequency_hz: pc.lambda.im.abs() / (2.0 * std::f64::consts::PI),
                zeta: -2.0 * pc.lambda.re / pc.lambda.im.abs(),
                growth_rate: pc.lambda.re,
            }
        });
        PointReport {
            parameters: problem
                .design_names()
                .into_iter()
                .zip(p.x.iter().copied())
                .collect(),
            objective: p.objective,
            scenario_objectives: p.per_scenario.clone(),
            constraints: p.constraint_values.iter().cloned().collect(),
            worst_mode,
            violation: p.violation(),
        }
    }
}

/// The objective of the optimum recomputed with another (full) model; filled by the caller.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FullModelCheck {
    pub objective: f64,
    pub scenario_objectives: Vec<f64>,
    /// objective(full) − objective(model optimized on).
    pub difference: f64,
}

/// The `full_model_check` of a result: the optimum recomputed with the full model, or why it was
/// not (`{"skipped": "…"}`).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum ModelCheck {
    Checked(FullModelCheck),
    Skipped { skipped: String },
}

/// Result of an optimization (or of a search it is compared with).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OptimizationResult {
    /// `sqp`, `nelder_mead` or `grid`.
    pub method: String,
    pub objective_kind: ObjectiveKind,
    /// Design variable name → [lower, upper].
    pub bounds: BTreeMap<String, [f64; 2]>,
    /// Parameter overrides per scenario.
    pub scenarios: Vec<BTreeMap<String, f64>>,
    pub initial: PointReport,
    pub optimum: PointReport,
    /// Model evaluations (one per scenario and design point, finite differences included).
    pub evaluations: usize,
    pub iterations: usize,
    pub converged: bool,
    pub stop_reason: String,
    /// Objective at the start and after each accepted step.
    pub history: Vec<f64>,
    /// `null` when not asked for.
    pub full_model_check: Option<ModelCheck>,
    /// The global phase, when the problem asks for one (`[search]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub search: Option<SearchReport>,
}

/// The global phase of a result: the sample and the local run from each start.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SearchReport {
    /// Sample points besides the initial point.
    pub samples: usize,
    /// Model evaluations of the sample, the initial point included.
    pub sample_evaluations: usize,
    /// Which start (1-based) gave the optimum.
    pub winner: usize,
    pub starts: Vec<StartReport>,
}

/// One local run of the global phase.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StartReport {
    /// Design variable name → start value (SI).
    pub start: BTreeMap<String, f64>,
    pub start_objective: f64,
    pub optimum_objective: f64,
    pub evaluations: usize,
    pub iterations: usize,
    pub converged: bool,
}

pub(crate) struct ResultBuilder<'a> {
    pub method: &'a str,
    pub problem: &'a Problem,
    pub initial: &'a PointEval,
    pub optimum: &'a PointEval,
    pub evaluations: usize,
    pub iterations: usize,
    pub converged: bool,
    pub stop_reason: &'a str,
    pub history: Vec<f64>,
}

impl ResultBuilder<'_> {
    pub fn build(self) -> OptimizationResult {
        let p = self.problem;
        OptimizationResult {
            method: self.method.into(),
            objective_kind: p.objective,
            bounds: p
                .design
                .iter()
                .map(|d| (d.name.clone(), [d.lower, d.upper]))
                .collect(),
            scenarios: p
                .scenarios
                .iter()
                .map(|s| s.overrides.iter().cloned().collect())
                .collect(),
            initial: PointReport::new(p, self.initial),
            optimum: PointReport::new(p, self.optimum),
            evaluations: self.evaluations,
            iterations: self.iterations,
            converged: self.converged,
            stop_reason: self.stop_reason.into(),
            history: self.history,
            full_model_check: None,
            search: None,
        }
    }
}

impl OptimizationResult {
    /// Optimum design values in the order of the problem's design variables.
    pub fn optimum_values(&self, problem: &Problem) -> Vec<f64> {
        problem
            .design
            .iter()
            .map(|d| self.optimum.parameters[&d.name])
            .collect()
    }

    /// The result as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_else(|e| format!("{{\"error\": \"{e}\"}}"))
    }
}
