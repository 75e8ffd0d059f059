//! `wheelrail model`: print the default model file or check one.

use super::args::{ModelArgs, ModelSource};
use super::{CliError, CliResult};
use wheelrail_solver::model::{default_model_file, Model};

/// Loads the model file (or the default) and applies the `--set` overrides, validating all.
pub fn load_model(source: &ModelSource) -> Result<Model, CliError> {
    let mut model = match &source.model {
        Some(path) => {
            Model::from_file(path).map_err(|e| CliError::Input(format!("{}: {e}", path.display())))?
        }
        None => Model::default(),
    };
    for assignment in &source.set {
        model
            .set_assignment(assignment)
            .map_err(|e| CliError::Input(format!("--set {assignment}: {e}")))?;
    }
    // Relations between parameters are checked once every override is in, so that the order of
    // the `--set` options does not matter.
    model.check_consistency().map_err(|e| {
        let origin = match &source.model {
            Some(path) => path.display().to_string(),
            None => "the default model".into(),
        };
        if source.set.is_empty() {
            CliError::Input(format!("{origin}: {e}"))
        } else {
            CliError::Input(format!("{origin} with the --set overrides: {e}"))
        }
    })?;
    Ok(model)
}

pub fn run(args: ModelArgs) -> CliResult {
    if args.print_default {
        use std::io::Write;
        // A closed pipe (`| head`) ends the output quietly.
        let _ = std::io::stdout().write_all(default_model_file().as_bytes());
        return Ok(());
    }
    let model = load_model(&args.source)?;
    let json = serde_json::to_string_pretty(&model.params).map_err(CliError::failure)?;
    say!("{json}");
    Ok(())
}
