//! `wheelrail analyze --reduced FILE`: the modes in the band at one point of a saved reduced
//! model — its nominal point with the `--set` overrides — in the table and JSON of `analyze`,
//! without the full analysis.

use super::args::AnalyzeArgs;
use super::output::write_json;
use super::{CliError, CliResult};
use std::path::Path;
use wheelrail_solver::analysis::reduced_report::{reduced_report, ReducedReport};
use wheelrail_solver::model::Model;
use wheelrail_solver::reduced::sensitivity::SENSITIVITY_PARAMETERS;
use wheelrail_solver::reduced::ReducedModel;

pub fn run(args: &AnalyzeArgs, file: &Path) -> CliResult {
    if let Some(model) = &args.source.model {
        return Err(CliError::Input(format!(
            "--model {} with --reduced {}: the reduced model carries the model it was built from; \
             change its parameters with --set",
            model.display(),
            file.display()
        )));
    }
    let reduced =
        ReducedModel::load(file).map_err(|e| CliError::Input(format!("{}: {e}", file.display())))?;
    let mut at = Model {
        params: reduced.nominal.clone(),
    };
    for assignment in &args.source.set {
        at.set_assignment(assignment)
            .map_err(|e| CliError::Input(format!("--set {assignment}: {e}")))?;
    }
    reduced
        .param_box
        .check(&at.params, &reduced.nominal)
        .map_err(|e| CliError::Input(format!("{}: {e}", file.display())))?;
    let names: Vec<&str> = if args.sensitivities {
        SENSITIVITY_PARAMETERS.to_vec()
    } else {
        Vec::new()
    };
    let report = reduced_report(&reduced, &at.params, &names).map_err(CliError::failure)?;
    print_table(&report, file);
    if let Some(path) = &args.json {
        write_json(path, &report)?;
    }
    Ok(())
}

fn print_table(r: &ReducedReport, file: &Path) {
    say!(
        "{:>10} {:>13} {:>13} {:>11} {:>8}  {:<24}",
        "f [Hz]",
        "Re λ [1/s]",
        "Im λ [rad/s]",
        "ζ",
        "unstable",
        "label"
    );
    for m in &r.modes {
        say!(
            "{:>10.2} {:>13.4e} {:>13.4e} {:>11.3e} {:>8}  {:<24}",
            m.frequency_hz,
            m.real,
            m.imag,
            m.effective_damping_ratio,
            if m.unstable { "YES" } else { "" },
            m.label
        );
    }
    say!(
        "\nreduced model {}: {} coordinates; band {}–{} Hz; no residuals in the full problem (run \
         `wheelrail analyze` without --reduced for them)",
        file.display(),
        r.coordinates,
        r.band_hz[0],
        r.band_hz[1]
    );
    say!(
        "{} modes in the band, {} unstable; minimum effective damping ratio {:.4e}",
        r.modes.len(),
        r.unstable_count,
        r.min_effective_damping_ratio
    );
}
