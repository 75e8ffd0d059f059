//! `wheelrail modes`: real modes Kφ = ω²Mφ, rigid-body modes included, with the Sturm proof.

use super::args::ModesArgs;
use super::model_cmd::load_model;
use super::output::{progress_printer, write_json};
use super::{CliError, CliResult};
use wheelrail_solver::analysis::coefficients::matrices_at;
use wheelrail_solver::assembly::build_system;
use wheelrail_solver::export::write_mode_shapes;
use wheelrail_solver::modal::{real_modes, RealModeOptions};
use wheelrail_solver::mtx::read_matrices;

#[derive(serde::Serialize)]
struct ModesJson {
    dofs: usize,
    frequencies_hz: Vec<f64>,
    residuals: Vec<f64>,
    sturm_count: usize,
}

pub fn run(args: ModesArgs) -> CliResult {
    super::output::reserve_stdout_for(args.json.as_deref());
    let model = load_model(&args.source)?;
    if args.count.is_none() && args.fmax.is_none() {
        return Err(CliError::Input("give --count N or --fmax HZ".into()));
    }
    if let Some(f) = args.fmax {
        if !(f.is_finite() && f > 0.0) {
            return Err(CliError::Input(format!(
                "--fmax {f}: expected a positive frequency in Hz"
            )));
        }
    }
    if args.count == Some(0) {
        return Err(CliError::Input("--count 0: expected at least one mode".into()));
    }
    let progress = progress_printer();
    let (k, m, mesh) = match &args.matrices {
        Some(dir) => {
            let user = read_matrices(dir).map_err(CliError::input)?;
            (user.stiffness, user.mass, None)
        }
        None => {
            let system = build_system(&model.params, &progress).map_err(CliError::failure)?;
            let (k, _, _) = matrices_at(&system, &model.params).map_err(CliError::Failure)?;
            (k, system.mass, Some(system.mesh))
        }
    };
    let opts = RealModeOptions {
        f_max_hz: args.fmax,
        count: args.count,
        par: faer::Par::rayon(0),
        progress: Some(&progress),
        ..Default::default()
    };
    let modes = real_modes(&k, &m, &opts).map_err(CliError::failure)?;
    let freqs = modes.frequencies_hz();
    for (i, (f, r)) in freqs.iter().zip(&modes.residuals).enumerate() {
        say!("{:>5} {:>12.4} Hz  residual {:.1e}", i + 1, f, r);
    }
    say!(
        "{} modes; Sturm count {} ({} DOF)",
        freqs.len(),
        modes.sturm_count,
        k.nrows()
    );
    if let (Some(dir), Some(mesh)) = (&args.vtu, &mesh) {
        let shapes: Vec<(f64, Vec<f64>)> = freqs
            .iter()
            .enumerate()
            .map(|(j, &f)| (f, modes.vectors.col(j).iter().copied().collect()))
            .collect();
        let files = write_mode_shapes(dir, "mode", mesh, &shapes).map_err(CliError::failure)?;
        say!(
            "wrote {} mode shapes and mode.pvd to {}",
            files.len(),
            dir.display()
        );
    }
    if let Some(path) = &args.json {
        let out = ModesJson {
            dofs: k.nrows(),
            frequencies_hz: freqs,
            residuals: modes.residuals.clone(),
            sturm_count: modes.sturm_count,
        };
        write_json(path, &out)?;
    }
    Ok(())
}
