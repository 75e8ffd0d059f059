//! `wheelrail export`: the built-in model's matrices in Matrix Market form (`--mtx DIR`).

use super::args::ExportArgs;
use super::model_cmd::load_model;
use super::output::progress_printer;
use super::{CliError, CliResult};
use wheelrail_solver::analysis::coefficients::matrices_at;
use wheelrail_solver::assembly::build_system;
use wheelrail_solver::contact::contact_stiffness;
use wheelrail_solver::mtx::write_mtx;

pub fn run(args: ExportArgs) -> CliResult {
    let model = load_model(&args.source)?;
    let Some(dir) = &args.mtx else {
        return Err(CliError::Input("give --mtx DIR".into()));
    };
    let progress = progress_printer();
    let system = build_system(&model.params, &progress).map_err(CliError::failure)?;
    let (k, c, _) = matrices_at(&system, &model.params).map_err(CliError::Failure)?;
    let mut kf = system.friction.clone();
    let kh = contact_stiffness(&model.params);
    for j in 0..kf.ncols() {
        kf.val_of_col_mut(j).iter_mut().for_each(|v| *v *= kh);
    }
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::Failure(format!("cannot create {}: {e}", dir.display())))?;
    for (name, a, sym) in [
        ("M.mtx", &system.mass, true),
        ("K.mtx", &k, true),
        ("C.mtx", &c, true),
        ("Kf.mtx", &kf, false),
    ] {
        progress(&format!("writing {}", dir.join(name).display()));
        write_mtx(&dir.join(name), a, sym).map_err(CliError::failure)?;
    }
    println!(
        "wrote M, K, C and Kf (per unit mu) of {} DOF to {}",
        system.dofs(),
        dir.display()
    );
    Ok(())
}
