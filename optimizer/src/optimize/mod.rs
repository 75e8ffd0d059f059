//! Minimax design optimization: minimize the worst case over scenarios and modes in the band of
//! −ζ (`damping_ratio`) or Re λ (`growth_rate`) over bounded design variables, subject to general
//! constraints g(x) ≤ 0.
//!
//! [`minimize_sqp`] is the gradient-based method (epigraph trust-region SQP on the near-active
//! modes, subproblems solved by clarabel); [`minimize`] puts the problem's global phase (a
//! space-filling sample and several local starts, [`search`]) before it;
//! [`minimize_nelder_mead`] and [`grid_search`] are the derivative-free references on the same
//! objective.

mod direct;
mod objective;
mod problem;
mod problem_file;
mod qp;
mod result;
pub mod search;
mod sqp;

pub use direct::{grid_search, minimize_nelder_mead, NelderMeadOptions};
pub use objective::{evaluate_point, Constraint, FlaggedGradients, LinConstraint, Piece, PointEval};
pub use problem::{
    ConstraintLimits, DesignVariable, ObjectiveKind, Problem, Scenario, SearchSettings, NOMINAL_FASTENER,
};
pub use problem_file::{ProblemError, DEFAULT_PROBLEM_TOML};
pub use result::{
    FullModelCheck, ModelCheck, OptimizationResult, PointReport, SearchReport, StartReport, WorstMode,
};
pub use search::{minimize, SearchEvent};
pub use sqp::{minimize_sqp, minimize_sqp_with, IterationReport, OptimizeError, SqpOptions};

use crate::model::{ModelEvalError, StabilityModel};

/// Recomputes the objective of `result`'s optimum with `full` (e.g. the full model, when the
/// optimization ran on the reduced one) and stores it in `result.full_model_check`.
pub fn check_with_full_model(
    full: &dyn StabilityModel,
    problem: &Problem,
    result: &mut OptimizationResult,
) -> Result<(), ModelEvalError> {
    let x = result.optimum_values(problem);
    let z = problem.to_unit(&x);
    let p = evaluate_point(full, problem, &[], &z, None)?;
    result.full_model_check = Some(ModelCheck::Checked(FullModelCheck {
        objective: p.objective,
        scenario_objectives: p.per_scenario.clone(),
        difference: p.objective - result.optimum.objective,
    }));
    Ok(())
}
