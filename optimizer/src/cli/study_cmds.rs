//! `wheelrail reduce`, `threshold` and `sweep`: repeated stability evaluations on the reduced
//! model.

use super::args::{ReduceArgs, SweepArgs, ThresholdArgs};
use super::model_cmd::load_model;
use super::output::write_json;
use super::reduced_source::{build_reduced, obtain_reduced, overrides, Probe};
use super::{CliError, CliResult};
use wheelrail::adapters::{MatricesStability, ReducedStability};
use wheelrail::model::StabilityModel;
use wheelrail::sweep::{stability_map, sweep, Axis, SweepOptions};
use wheelrail::threshold::{find_threshold, ThresholdOptions};
use wheelrail_solver::mtx::read_matrices;

pub fn reduce(args: ReduceArgs) -> CliResult {
    let model = load_model(&args.source)?;
    // The folder first: a missing one must not fail the save after a long analysis.
    super::output::create_parent(&args.out)?;
    let (analysis, reduced) = build_reduced(&model)?;
    reduced.save(&args.out).map_err(CliError::failure)?;
    say!(
        "{}: {} ({} of {} basis vectors; full analysis: {} unstable modes, min ζ {:.4e})",
        args.out.display(),
        reduced.basis,
        reduced.size(),
        analysis.basis.ncols(),
        analysis.report.unstable_count,
        analysis.report.min_effective_damping_ratio
    );
    Ok(())
}

/// A stability model and the parameter point the command starts from.
type ModelAndBase = (Box<dyn StabilityModel>, Vec<(String, f64)>);

fn model_for(
    source: &super::args::ModelSource,
    matrices: Option<&std::path::Path>,
    reduced: Option<&std::path::Path>,
    band: Option<&str>,
    probes: &[Probe<'_>],
) -> Result<ModelAndBase, CliError> {
    if let Some(dir) = matrices {
        let mut model = load_model(source)?;
        super::analyze_cmd::apply_band(&mut model, band)?;
        let user = read_matrices(dir).map_err(CliError::input)?;
        return Ok((Box::new(MatricesStability::new(user, model)), Vec::new()));
    }
    let (model, mut r) = obtain_reduced(source, reduced, probes)?;
    if let Some(b) = band {
        let mut m = model.clone();
        super::analyze_cmd::apply_band(&mut m, Some(b))?;
        r.band_hz = [m.params.band_lo_hz, m.params.band_hi_hz];
    }
    let base = overrides(&model, source);
    Ok((Box::new(ReducedStability::new(r)), base))
}

pub fn threshold(args: ThresholdArgs) -> CliResult {
    super::output::reserve_stdout_for(args.json.as_deref());
    let (from, to) = match (args.from, args.to) {
        (Some(a), Some(b)) => (a, b),
        _ => default_range(&args.param)?,
    };
    let (model, base) = model_for(
        &args.source,
        args.matrices.as_deref(),
        args.reduced.as_deref(),
        args.band.as_deref(),
        &[
            ("--param", &args.param, from, "--from"),
            ("--param", &args.param, to, "--to"),
        ],
    )?;
    let opts = ThresholdOptions {
        rel_tol: 1e-5,
        ..Default::default()
    };
    let t = find_threshold(model.as_ref(), &base, &args.param, from, to, &opts).map_err(CliError::failure)?;
    say!(
        "{} threshold {:.6e}: mode at {:.2} Hz ({}) becomes unstable; unstable modes {} before, {} after ({} evaluations)",
        t.param, t.threshold, t.frequency_hz, t.label, t.unstable_count.below, t.unstable_count.above, t.evaluations
    );
    if let Some(path) = &args.json {
        write_json(path, &t)?;
    }
    Ok(())
}

fn default_range(param: &str) -> Result<(f64, f64), CliError> {
    match param {
        "mu" => Ok((0.0, 0.8)),
        _ => Err(CliError::Input(format!(
            "--param {param}: give --from A --to B (the default range is known only for mu)"
        ))),
    }
}

pub fn sweep_cmd(args: SweepArgs) -> CliResult {
    if args.steps < 2 {
        return Err(CliError::Input(format!(
            "--steps {}: expected at least 2",
            args.steps
        )));
    }
    let mut probes: Vec<Probe<'_>> = vec![
        ("--param", args.param.as_str(), args.from, "--from"),
        ("--param", args.param.as_str(), args.to, "--to"),
    ];
    if let (Some(p2), Some(a), Some(b)) = (&args.param2, args.from2, args.to2) {
        probes.push(("--param2", p2.as_str(), a, "--from2"));
        probes.push(("--param2", p2.as_str(), b, "--to2"));
    }
    let (model, base) = model_for(&args.source, None, args.reduced.as_deref(), None, &probes)?;
    let axis = Axis::new(&args.param, args.from, args.to, args.steps, args.log);
    let opts = SweepOptions::default();
    if let Some(p2) = &args.param2 {
        let (Some(a), Some(b)) = (args.from2, args.to2) else {
            return Err(CliError::Input("--param2 needs --from2 and --to2".into()));
        };
        let axis2 = Axis::new(p2, a, b, args.steps2.unwrap_or(args.steps), args.log2);
        let map = stability_map(model.as_ref(), &base, &axis, &axis2, &opts).map_err(CliError::failure)?;
        write_text(args.csv.as_deref(), &map.to_csv())?;
        if let Some(plot) = &args.plot {
            super::plots::stability_chart(plot, &map).map_err(CliError::Failure)?;
        }
        if args.root_locus.is_some() {
            return Err(CliError::Input(
                "--root-locus: only for a one-parameter sweep (drop --param2)".into(),
            ));
        }
        return Ok(());
    }
    let s = sweep(model.as_ref(), &base, &axis, &opts).map_err(CliError::failure)?;
    write_text(args.csv.as_deref(), &s.to_csv())?;
    if let Some(plot) = &args.plot {
        super::plots::sweep_chart(plot, &s, args.log).map_err(CliError::Failure)?;
    }
    if let Some(plot) = &args.root_locus {
        super::plot_locus::root_locus_chart(plot, &s).map_err(CliError::Failure)?;
    }
    Ok(())
}

fn write_text(path: Option<&std::path::Path>, text: &str) -> CliResult {
    match path {
        Some(p) if p.as_os_str() != "-" => {
            super::output::create_parent(p)?;
            std::fs::write(p, text)
                .map_err(|e| CliError::Failure(format!("cannot write {}: {e}", p.display())))
        }
        _ => {
            use std::io::Write;
            // A closed pipe (`| head`) ends the output quietly.
            let _ = std::io::stdout().write_all(text.as_bytes());
            Ok(())
        }
    }
}
