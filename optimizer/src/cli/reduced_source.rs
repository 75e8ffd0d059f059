//! Where commands get their reduced model: `--reduced FILE`, or a full analysis of the model.

use super::args::ModelSource;
use super::model_cmd::load_model;
use super::output::progress_printer;
use super::CliError;
use std::path::Path;
use wheelrail_solver::analysis::reduce::{reduced_model, DEFAULT_PARTICIPATION_TOL};
use wheelrail_solver::analysis::{analyze_model, AnalysisOptions, ModelAnalysis};
use wheelrail_solver::model::Model;
use wheelrail_solver::reduced::ReducedModel;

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

/// The reduced model from `--reduced FILE` or, without it, built from the model (slow).
pub fn obtain_reduced(source: &ModelSource, file: Option<&Path>) -> Result<(Model, ReducedModel), CliError> {
    let model = load_model(source)?;
    match file {
        Some(path) => {
            let reduced =
                ReducedModel::load(path).map_err(|e| CliError::Input(format!("{}: {e}", path.display())))?;
            Ok((model, reduced))
        }
        None => {
            eprintln!("no --reduced FILE given: building the reduced model from a full analysis (`wheelrail reduce --out FILE` saves one)");
            let (_, reduced) = build_reduced(&model)?;
            Ok((model, reduced))
        }
    }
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
