//! `wheelrail export`: the built-in model's matrices in Matrix Market form (`--mtx DIR`) and the
//! model as a CalculiX / ABAQUS input deck (`--inp FILE`).

use super::args::ExportArgs;
use super::model_cmd::load_model;
use super::output::progress_printer;
use super::{CliError, CliResult};
use std::path::Path;
use wheelrail_solver::analysis::coefficients::matrices_at;
use wheelrail_solver::assembly::build_system;
use wheelrail_solver::contact::contact_stiffness;
use wheelrail_solver::export::{write_inp, InpOptions};
use wheelrail_solver::model::Parameters;
use wheelrail_solver::mtx::write_mtx;
use wheelrail_solver::system::System;

pub fn run(args: ExportArgs) -> CliResult {
    let model = load_model(&args.source)?;
    if args.mtx.is_none() && args.inp.is_none() {
        return Err(CliError::Input("give --mtx DIR and/or --inp FILE".into()));
    }
    if args.inp_modes == 0 {
        return Err(CliError::Input(
            "--inp-modes 0: expected at least one mode".into(),
        ));
    }
    let progress = progress_printer();
    let system = build_system(&model.params, &progress).map_err(CliError::failure)?;
    if let Some(dir) = &args.mtx {
        write_matrices(dir, &system, &model.params, &progress)?;
    }
    if let Some(path) = &args.inp {
        let opts = InpOptions {
            modes: args.inp_modes,
            dashpots: args.inp_dashpots,
            ..Default::default()
        };
        let deck =
            write_inp(&system.mesh, &system.contacts, &model.params, &opts).map_err(CliError::failure)?;
        if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
            std::fs::create_dir_all(parent)
                .map_err(|e| CliError::Failure(format!("cannot create {}: {e}", parent.display())))?;
        }
        std::fs::write(path, deck)
            .map_err(|e| CliError::Failure(format!("cannot write {}: {e}", path.display())))?;
        say!(
            "wrote the input deck of {} DOF ({} modes requested) to {}",
            system.dofs(),
            args.inp_modes,
            path.display()
        );
    }
    Ok(())
}

fn write_matrices(dir: &Path, system: &System, p: &Parameters, progress: &dyn Fn(&str)) -> CliResult {
    let (k, c, _) = matrices_at(system, p).map_err(CliError::Failure)?;
    let mut kf = system.friction.clone();
    let kh = contact_stiffness(p);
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
    say!(
        "wrote M, K, C and Kf (per unit mu) of {} DOF to {}",
        system.dofs(),
        dir.display()
    );
    Ok(())
}
