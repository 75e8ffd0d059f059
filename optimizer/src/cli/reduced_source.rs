//! Where commands get their reduced model: `--reduced FILE`, or a full analysis of the model.

use super::args::ModelSource;
use super::model_cmd::load_model;
use super::output::progress_printer;
use super::CliError;
use std::path::Path;
use wheelrail_solver::analysis::reduce::{reduced_model, DEFAULT_PARTICIPATION_TOL};
use wheelrail_solver::analysis::{analyze_model, AnalysisOptions, ModelAnalysis};
use wheelrail_solver::model::Model;
use wheelrail_solver::reduced::{ParamBox, ReducedModel};

/// Full analysis of `model` and its reduced model.
pub fn build_reduced(model: &Model) -> Result<(ModelAnalysis, ReducedModel), CliError> {
    let progress = progress_printer();
    let opts = AnalysisOptions {
        sensitivities: Vec::new(),
        progress: &progress,
    };
    let analysis = analyze_model(model, &opts).map_err(CliError::failure)?;
    let reduced = reduced_model(&analysis, DEFAULT_PARTICIPATION_TOL).map_err(CliError::failure)?;
    progress(&format!("reduced model: {}", reduced.basis));
    Ok((analysis, reduced))
}

/// A parameter value a command will evaluate: where the name came from (`--param`, a scenario),
/// the name, the value and where the value came from (`--from`, a lower bound).
pub type Probe<'a> = (&'a str, &'a str, f64, &'a str);

/// The reduced model from `--reduced FILE` or, without it, built from the model (slow), after
/// [`check_probes`] of the values the command will evaluate.
pub fn obtain_reduced(
    source: &ModelSource,
    file: Option<&Path>,
    probes: &[Probe<'_>],
) -> Result<(Model, ReducedModel), CliError> {
    let model = load_model(source)?;
    match file {
        Some(path) => {
            let reduced =
                ReducedModel::load(path).map_err(|e| CliError::Input(format!("{}: {e}", path.display())))?;
            check_probes(&model, source, Some(&reduced), probes)?;
            Ok((model, reduced))
        }
        None => {
            check_probes(&model, source, None, probes)?;
            eprintln!("no --reduced FILE given: building the reduced model from a full analysis (`wheelrail reduce --out FILE` saves one)");
            let (_, reduced) = build_reduced(&model)?;
            Ok((model, reduced))
        }
    }
}

/// Refuses, before any analysis, parameter values a command will evaluate that are unknown or
/// outside the box of the reduced model, read from `--reduced` or the one a full analysis of
/// `model` will build (known from assembly alone). Each value is checked where the command
/// evaluates it: at the reduced model's nominal point with the `--set` overrides of `source`.
pub fn check_probes(
    model: &Model,
    source: &ModelSource,
    reduced: Option<&ReducedModel>,
    probes: &[Probe<'_>],
) -> Result<(), CliError> {
    for (name_from, name, _, _) in probes {
        if wheelrail_solver::model::spec(name).is_none() {
            let known: Vec<&str> = wheelrail_solver::model::SPECS.iter().map(|s| s.name).collect();
            return Err(CliError::Input(format!(
                "{name_from}: unknown parameter `{name}`; parameters: {}",
                known.join(", ")
            )));
        }
    }
    if probes.is_empty() {
        return Ok(());
    }
    let (param_box, nominal) = match reduced {
        Some(r) => (r.param_box.clone(), r.nominal.clone()),
        None => {
            let system = wheelrail_solver::assembly::build_system(&model.params, &|_| {})
                .map_err(CliError::failure)?;
            (ParamBox::for_system(&system, &model.params), model.params.clone())
        }
    };
    let sets = overrides(model, source);
    for (_, name, value, option) in probes {
        let mut at = Model {
            params: nominal.clone(),
        };
        for (n, v) in &sets {
            at.set(n, *v)
                .map_err(|e| CliError::Input(format!("--set {n}={v}: {e}")))?;
        }
        at.set(name, *value)
            .map_err(|e| CliError::Input(format!("{option} {value}: {e}")))?;
        param_box.check(&at.params, &nominal).map_err(|e| {
            CliError::Input(format!(
                "{option} {value}: {e}{}",
                if reduced.is_none() {
                    " (the box of the reduced model a full analysis of this model builds)"
                } else {
                    ""
                }
            ))
        })?;
    }
    Ok(())
}

/// The `--set` overrides as a parameter point.
pub fn overrides(model: &Model, source: &ModelSource) -> Vec<(String, f64)> {
    source
        .set
        .iter()
        .filter_map(|a| a.split_once('=').map(|(n, _)| n.trim().to_string()))
        .filter_map(|n| model.params.get(&n).map(|v| (n, v)))
        .collect()
}
