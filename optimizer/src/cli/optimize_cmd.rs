//! `wheelrail optimize`: minimax design of the fastener on the reduced model, confirmed with a
//! full analysis.

use super::args::OptimizeArgs;
use super::output::{progress_printer, write_json};
use super::reduced_source::obtain_reduced;
use super::{CliError, CliResult};
use wheelrail::adapters::ReducedStability;
use wheelrail::full_model::{rail_deflection_constraint, FullStability};
use wheelrail::optimize::{check_with_full_model, minimize_sqp, OptimizationResult, Problem, SqpOptions};
use wheelrail_solver::analysis::deflection::rail_deflection_mm;
use wheelrail_solver::assembly::build_system;
use wheelrail_solver::model::Model;
use wheelrail_solver::reduced::ReducedModel;

/// Loads the problem file or the built-in default.
pub fn load_problem(path: Option<&std::path::Path>) -> Result<Problem, CliError> {
    match path {
        None => Ok(Problem::default_fastener()),
        Some(p) => {
            let text =
                std::fs::read_to_string(p).map_err(|e| CliError::Input(format!("{}: {e}", p.display())))?;
            Problem::from_toml(&text).map_err(|e| CliError::Input(format!("{}: {e}", p.display())))
        }
    }
}

/// Runs the optimization on `reduced`; `full_check` recomputes the optimum with the full model.
pub fn optimize(
    model: &Model,
    reduced: ReducedModel,
    problem: &Problem,
    full_check: bool,
) -> Result<OptimizationResult, CliError> {
    let progress = progress_printer();
    let system = build_system(&model.params, &|_| {}).map_err(CliError::failure)?;
    let w0 = rail_deflection_mm(&system, &model.params).map_err(CliError::failure)?;
    progress(&format!(
        "static rail deflection at the nominal point: {w0:.3} mm"
    ));
    let constraints: Vec<_> = rail_deflection_constraint(problem, model, w0)
        .into_iter()
        .collect();
    let stability = ReducedStability::new(reduced);
    let mut result =
        minimize_sqp(&stability, problem, &constraints, &SqpOptions::default()).map_err(CliError::failure)?;
    for (i, f) in result.history.iter().enumerate() {
        progress(&format!("iteration {i:>3}: objective {f:.6e}"));
    }
    if full_check {
        progress("confirming the optimum with a full analysis per scenario");
        let full = FullStability::new(model.clone());
        check_with_full_model(&full, problem, &mut result).map_err(CliError::failure)?;
    }
    Ok(result)
}

pub fn print_result(r: &OptimizationResult) {
    say!("{:<12} {:>14} {:>14}", "parameter", "initial", "optimum");
    for (name, v) in &r.optimum.parameters {
        let v0 = r.initial.parameters.get(name).copied().unwrap_or(f64::NAN);
        say!("{name:<12} {v0:>14.4e} {v:>14.4e}");
    }
    say!(
        "{:<12} {:>14.6e} {:>14.6e}",
        "objective",
        r.initial.objective,
        r.optimum.objective
    );
    if let Some(c) = &r.full_model_check {
        say!(
            "{:<12} {:>14} {:>14.6e}  (full model; difference {:.2e})",
            "",
            "",
            c.objective,
            c.difference
        );
    }
    say!(
        "{} iterations, {} evaluations, converged: {} ({})",
        r.iterations,
        r.evaluations,
        r.converged,
        r.stop_reason
    );
}

pub fn run(args: OptimizeArgs) -> CliResult {
    super::output::reserve_stdout_for(args.json.as_deref());
    let problem = load_problem(args.problem.as_deref())?;
    let (model, reduced) = obtain_reduced(&args.source, args.reduced.as_deref())?;
    let result = optimize(&model, reduced, &problem, !args.no_full_check)?;
    print_result(&result);
    if let Some(path) = &args.json {
        write_json(path, &result)?;
    }
    if let Some(path) = &args.plot {
        super::plot_locus::history_chart(path, &result.history, &objective_axis(&result))
            .map_err(CliError::Failure)?;
    }
    Ok(())
}

/// Axis label of the objective of `r`.
pub fn objective_axis(r: &wheelrail::optimize::OptimizationResult) -> String {
    format!("worst-case objective ({:?})", r.objective_kind)
}
