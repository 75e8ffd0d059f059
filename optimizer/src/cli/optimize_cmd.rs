//! `wheelrail optimize`: minimax design of the fastener on the reduced model, confirmed with a
//! full analysis; or, with `--fmu`, through any FMU as a black box.

use super::args::OptimizeArgs;
use super::output::{progress_printer, write_json};
use super::reduced_source::{obtain_reduced, Probe};
use super::{CliError, CliResult};
use std::path::Path;
use wheelrail::adapters::ReducedStability;
use wheelrail::fmu_model::FmuStability;
use wheelrail::full_model::{rail_deflection_constraint, FullStability};
use wheelrail::optimize::{
    check_with_full_model, minimize, IterationReport, ModelCheck, OptimizationResult, Problem, SearchEvent,
    SqpOptions,
};
use wheelrail::StabilityModel;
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

/// The problem with the command line's `--samples` and `--starts` over its `[search]`.
fn with_search(
    mut problem: Problem,
    samples: Option<usize>,
    starts: Option<usize>,
) -> Result<Problem, CliError> {
    if let Some(n) = samples {
        problem.search.samples = n;
    }
    if let Some(n) = starts {
        problem.search.starts = n;
    }
    let s = problem.search;
    if !s.is_valid() {
        return Err(CliError::Input(format!(
            "--starts {} is not allowed with {} sample points; allowed: 1 to samples + 1 (raise --samples)",
            s.starts, s.samples
        )));
    }
    Ok(problem)
}

/// The progress line of a search event.
fn event_line(e: &SearchEvent) -> Option<String> {
    match e {
        SearchEvent::Sampled { done, total, best } => (*done == *total || done % 8 == 0)
            .then(|| format!("sample {done:>3} of {total}: best merit {best:.6e}")),
        SearchEvent::Start { index, of, objective } => Some(format!(
            "local run {index} of {of} from a point of objective {objective:.6e}"
        )),
        SearchEvent::Iteration(r) => Some(iteration_line(r)),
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
    let mut constraints = Vec::new();
    // The finite-element track is assembled only for a problem that constrains its deflection.
    if problem.limits.rail_deflection_mm.is_some() {
        let system = build_system(&model.params, &|_| {}).map_err(CliError::failure)?;
        let w0 = rail_deflection_mm(&system, &model.params).map_err(CliError::failure)?;
        progress(&format!(
            "static rail deflection at the nominal point: {w0:.3} mm"
        ));
        constraints.extend(rail_deflection_constraint(problem, model, w0));
    }
    let stability = ReducedStability::new(reduced);
    let mut result = minimize(&stability, problem, &constraints, &SqpOptions::default(), &|e| {
        if let Some(line) = event_line(e) {
            progress(&line)
        }
    })
    .map_err(CliError::failure)?;
    if full_check {
        progress("confirming the optimum with a full analysis per scenario");
        let full = FullStability::new(model.clone());
        check_with_full_model(&full, problem, &mut result).map_err(CliError::failure)?;
    }
    Ok(result)
}

/// Why an FMU's optimum is not confirmed with the full model (the JSON's `full_model_check`).
pub const FMU_NOT_CHECKED: &str =
    "the model is an FMU, optimized as a black box: there is no full model of it to confirm the optimum with";

/// The problem for an FMU (before `--samples`, `--starts`). The rail-deflection constraint is
/// computed from wheelrail's own finite-element track, which an FMU does not expose: the
/// built-in problem goes without it, a problem file that asks for it is refused.
fn fmu_problem(path: Option<&Path>) -> Result<Problem, CliError> {
    let mut problem = load_problem(path)?;
    if problem.limits.rail_deflection_mm.is_some() {
        match path {
            None => problem.limits = Default::default(),
            Some(p) => {
                return Err(CliError::Input(format!(
                    "{}: [constraints] rail_deflection_mm needs wheelrail's finite-element track, which an \
                     FMU does not provide: remove it to optimize through --fmu, or optimize --reduced",
                    p.display()
                )))
            }
        }
    }
    Ok(problem)
}

/// Every design variable and scenario key is a parameter of the FMU, inside its range.
fn check_against_fmu(problem: &Problem, model: &FmuStability, source: &str) -> CliResult {
    problem
        .check_names(&model.parameter_names())
        .map_err(|e| CliError::Input(format!("{source}: {e} (the FMU's tunable parameters and inputs)")))?;
    for d in &problem.design {
        for v in [d.lower, d.upper] {
            model
                .check_value(&d.name, v)
                .map_err(|e| CliError::Input(format!("{source}: design bounds of `{}`: {e}", d.name)))?;
        }
    }
    for (i, s) in problem.scenarios.iter().enumerate() {
        for (name, v) in &s.overrides {
            model
                .check_value(name, *v)
                .map_err(|e| CliError::Input(format!("{source}: scenario {}: {e}", i + 1)))?;
        }
    }
    Ok(())
}

/// Minimizes `problem` (read from `problem_file`, or the built-in one) through the FMU at `path`
/// (no constraints, no full-model check).
pub fn optimize_fmu(
    path: &Path,
    problem: &Problem,
    problem_file: Option<&Path>,
) -> Result<OptimizationResult, CliError> {
    let progress = progress_printer();
    let model = FmuStability::open(path).map_err(|e| {
        let text = e.to_string();
        let shown = path.display().to_string();
        CliError::Input(if text.contains(&shown) {
            text
        } else {
            format!("{shown}: {text}")
        })
    })?;
    let source = problem_file.map_or("the built-in problem".to_string(), |p| p.display().to_string());
    check_against_fmu(problem, &model, &source)?;
    progress(&format!(
        "FMU {} ({:?}): {} parameters and inputs; sensitivities by central differences",
        path.display(),
        model.version(),
        model.parameter_names().len()
    ));
    let mut result = minimize(&model, problem, &[], &SqpOptions::default(), &|e| {
        if let Some(line) = event_line(e) {
            progress(&line)
        }
    })
    .map_err(CliError::failure)?;
    result.full_model_check = Some(ModelCheck::Skipped {
        skipped: FMU_NOT_CHECKED.into(),
    });
    Ok(result)
}

pub fn print_result(r: &OptimizationResult) {
    if let Some(s) = &r.search {
        say!(
            "global phase: {} sample points and the initial point ({} evaluations); local runs:",
            s.samples,
            s.sample_evaluations
        );
        say!(
            "{:<6} {:>14} {:>14} {:>11} {:>10}  converged",
            "start",
            "objective at",
            "optimum",
            "evaluations",
            "iterations"
        );
        for (i, st) in s.starts.iter().enumerate() {
            say!(
                "{:<6} {:>14.6e} {:>14.6e} {:>11} {:>10}  {}{}",
                i + 1,
                st.start_objective,
                st.optimum_objective,
                st.evaluations,
                st.iterations,
                st.converged,
                if i + 1 == s.winner { "  (optimum)" } else { "" }
            );
        }
    }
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
    match &r.full_model_check {
        Some(ModelCheck::Checked(c)) => say!(
            "{:<12} {:>14} {:>14.6e}  (full model; difference {:.2e})",
            "",
            "",
            c.objective,
            c.difference
        ),
        Some(ModelCheck::Skipped { skipped }) => say!("not confirmed with a full model: {skipped}"),
        None => {}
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
    let result = match &args.fmu {
        Some(fmu) => {
            let problem = with_search(fmu_problem(args.problem.as_deref())?, args.samples, args.starts)?;
            optimize_fmu(fmu, &problem, args.problem.as_deref())?
        }
        None => {
            let problem = with_search(load_problem(args.problem.as_deref())?, args.samples, args.starts)?;
            let labels: Vec<String> = (1..=problem.scenarios.len())
                .map(|i| format!("scenario {i}"))
                .collect();
            let mut probes: Vec<Probe<'_>> = Vec::new();
            for d in &problem.design {
                probes.push(("design", d.name.as_str(), d.lower, "lower bound"));
                probes.push(("design", d.name.as_str(), d.upper, "upper bound"));
            }
            for (s, label) in problem.scenarios.iter().zip(&labels) {
                for (name, value) in &s.overrides {
                    probes.push((label.as_str(), name.as_str(), *value, label.as_str()));
                }
            }
            let (model, reduced) = obtain_reduced(&args.source, args.reduced.as_deref(), &probes)?;
            optimize(&model, reduced, &problem, !args.no_full_check)?
        }
    };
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

/// One progress line per subproblem.
fn iteration_line(r: &IterationReport) -> String {
    format!(
        "iteration {:>3}: objective {:.6e}, step {}, trust radius {:.3e}, {} evaluations",
        r.iteration,
        r.objective,
        if r.accepted { "accepted" } else { "rejected" },
        r.radius,
        r.evaluations
    )
}

/// Axis label of the objective of `r`.
pub fn objective_axis(r: &wheelrail::optimize::OptimizationResult) -> String {
    format!("worst-case objective ({:?})", r.objective_kind)
}
