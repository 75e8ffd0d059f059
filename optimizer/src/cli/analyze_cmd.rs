//! `wheelrail analyze`: complex modes in the band, their stability, labels and residuals.

use super::args::AnalyzeArgs;
use super::model_cmd::load_model;
use super::output::{progress_printer, write_json};
use super::{CliError, CliResult};
use wheelrail_solver::analysis::{
    analyze_matrices, analyze_model, AnalysisOptions, AnalysisReport, ModelAnalysis,
};
use wheelrail_solver::export::write_mode_shapes;
use wheelrail_solver::model::Model;
use wheelrail_solver::mtx::read_matrices;
use wheelrail_solver::reduced::sensitivity::SENSITIVITY_PARAMETERS;

/// Applies `--band LO:HI` to the model.
pub fn apply_band(model: &mut Model, band: Option<&str>) -> Result<(), CliError> {
    let Some(band) = band else { return Ok(()) };
    let parts: Vec<&str> = band.split(':').collect();
    let parsed: Vec<f64> = parts.iter().filter_map(|s| s.trim().parse().ok()).collect();
    if parts.len() != 2 || parsed.len() != 2 {
        return Err(CliError::Input(format!(
            "--band {band}: expected LO:HI in Hz, e.g. 20:1200"
        )));
    }
    model
        .set("band_lo_hz", parsed[0])
        .map_err(|e| CliError::Input(format!("--band {band}: {e}")))?;
    model
        .set("band_hi_hz", parsed[1])
        .map_err(|e| CliError::Input(format!("--band {band}: {e}")))?;
    if model.params.basis_hz < parsed[1] {
        model.set("basis_hz", 2.0 * parsed[1]).map_err(CliError::input)?;
    }
    model
        .check_consistency()
        .map_err(|e| CliError::Input(format!("--band {band}: {e}")))
}

pub fn run(args: AnalyzeArgs) -> CliResult {
    super::output::reserve_stdout_for(args.json.as_deref());
    if let Some(file) = &args.reduced {
        return super::analyze_reduced::run(&args, file);
    }
    let mut model = load_model(&args.source)?;
    apply_band(&mut model, args.band.as_deref())?;
    let sensitivities = if args.sensitivities {
        SENSITIVITY_PARAMETERS.iter().map(|s| s.to_string()).collect()
    } else {
        Vec::new()
    };
    let progress = progress_printer();
    let opts = AnalysisOptions {
        sensitivities,
        progress: &progress,
    };
    let report = match &args.matrices {
        Some(dir) => {
            let user = read_matrices(dir).map_err(CliError::input)?;
            analyze_matrices(&user, &model, &opts).map_err(CliError::failure)?
        }
        None => {
            let analysis = analyze_model(&model, &opts).map_err(CliError::failure)?;
            if let Some(dir) = &args.vtu {
                write_complex_shapes(dir, &analysis)?;
            }
            analysis.report
        }
    };
    print_table(&report);
    if let Some(path) = &args.json {
        write_json(path, &report)?;
    }
    Ok(())
}

/// Writes the full complex shapes φ = Φx of the modes in the band as `.vtu` files and a `.pvd`.
fn write_complex_shapes(dir: &std::path::Path, a: &ModelAnalysis) -> CliResult {
    let mut shapes = Vec::with_capacity(a.complex.modes.len());
    for (i, mode) in a.complex.modes.iter().enumerate() {
        let phi = a
            .complex
            .full_shape(a.basis.as_ref(), i)
            .map_err(CliError::failure)?;
        shapes.push((mode.frequency_hz, phi.iter().copied().collect::<Vec<_>>()));
    }
    let files = write_mode_shapes(dir, "mode", &a.system.mesh, &shapes).map_err(CliError::failure)?;
    say!(
        "wrote {} complex mode shapes and mode.pvd to {}",
        files.len(),
        dir.display()
    );
    Ok(())
}

/// Prints the modes in the band and a summary.
pub fn print_table(r: &AnalysisReport) {
    say!(
        "{:>10} {:>13} {:>13} {:>11} {:>8}  {:<24} {:>9}",
        "f [Hz]",
        "Re λ [1/s]",
        "Im λ [rad/s]",
        "ζ",
        "unstable",
        "label",
        "residual"
    );
    for m in &r.modes {
        say!(
            "{:>10.2} {:>13.4e} {:>13.4e} {:>11.3e} {:>8}  {:<24} {:>9.2e}",
            m.frequency_hz,
            m.real,
            m.imag,
            m.effective_damping_ratio,
            if m.unstable { "YES" } else { "" },
            m.label,
            m.residual
        );
    }
    say!(
        "\n{} DOF; basis: {} real modes (Sturm count {}, max residual {:.1e}) + {} static vectors; band {}–{} Hz",
        r.dofs, r.basis.real_modes, r.basis.sturm_count, r.basis.max_real_residual, r.basis.static_vectors, r.band_hz[0], r.band_hz[1]
    );
    say!(
        "{} modes in the band, {} unstable; minimum effective damping ratio {:.4e}",
        r.modes.len(),
        r.unstable_count,
        r.min_effective_damping_ratio
    );
}
