//! `wheelrail study`: the main job on a model (default: the paper's nominal model). Writes to the
//! output folder: `report.md` (tables, plots), `analysis.json`, `threshold_mu.json`, the sweeps of
//! the paper's Figures 5–9 (`fig*.csv`, `fig*.svg`), `optimization.json`, `reduced.wrm` and both
//! FMUs, and prints a summary.

use super::args::StudyArgs;
use super::fmu_cmd::package;
use super::model_cmd::load_model;
use super::optimize_cmd::{optimize, print_result};
use super::output::{progress_printer, write_json};
use super::reduced_source::build_reduced;
use super::{CliError, CliResult};
use std::fmt::Write as _;
use std::path::Path;
use wheelrail::adapters::ReducedStability;
use wheelrail::optimize::{ModelCheck, Problem};
use wheelrail::sweep::{
    evaluate_all, stability_map, sweep_of, sweep_points, Axis, Detail, Sweep, SweepOptions,
};
use wheelrail::threshold::{find_threshold, ThresholdOptions};
use wheelrail_fmu::FmiVersion;
use wheelrail_solver::analysis::AnalysisReport;

/// One of the paper's parameter studies.
struct Figure {
    file: &'static str,
    title: &'static str,
    param: &'static str,
    from_factor: f64,
    to_factor: f64,
    log: bool,
    /// K_RL follows K_RV / 2 (Figure 6).
    tie_lateral: bool,
}

/// Points per figure sweep: 8 puts Figure 5 at the paper's μ = 0.1, 0.2, …, 0.8.
const FIGURE_STEPS: usize = 8;

const FIGURES: [Figure; 5] = [
    Figure {
        file: "fig5_mu",
        title: "Fig. 5: ζ against μ",
        param: "mu",
        from_factor: 0.25,
        to_factor: 2.0,
        log: false,
        tie_lateral: false,
    },
    Figure {
        file: "fig6_K_RV",
        title: "Fig. 6: ζ against K_RV (K_RL = K_RV/2)",
        param: "K_RV",
        from_factor: 0.2,
        to_factor: 10.0,
        log: true,
        tie_lateral: true,
    },
    Figure {
        file: "fig7_K_RL",
        title: "Fig. 7: ζ against K_RL",
        param: "K_RL",
        from_factor: 0.2,
        to_factor: 10.0,
        log: true,
        tie_lateral: false,
    },
    Figure {
        file: "fig8_C_RV",
        title: "Fig. 8: ζ against C_RV",
        param: "C_RV",
        from_factor: 1.0,
        to_factor: 50.0,
        log: true,
        tie_lateral: false,
    },
    Figure {
        file: "fig9_C_RL",
        title: "Fig. 9: ζ against C_RL",
        param: "C_RL",
        from_factor: 1.0,
        to_factor: 50.0,
        log: true,
        tie_lateral: false,
    },
];

fn analysis_table(r: &AnalysisReport) -> String {
    let mut s = String::from(
        "| f (Hz) | Re λ (1/s) | ζ | unstable | mode | residual |\n|---:|---:|---:|:---:|---|---:|\n",
    );
    for m in r
        .modes
        .iter()
        .filter(|m| m.unstable || m.effective_damping_ratio < 0.01)
    {
        let _ = writeln!(
            s,
            "| {:.2} | {:.3e} | {:.3e} | {} | {} | {:.1e} |",
            m.frequency_hz,
            m.real,
            m.effective_damping_ratio,
            if m.unstable { "yes" } else { "" },
            m.label,
            m.residual
        );
    }
    s
}

/// The figure's range around the nominal value, clipped to the reduced model's box (the whole
/// box range when the nominal value is 0, e.g. μ = 0).
fn figure_range(model: &ReducedStability, fig: &Figure) -> (f64, f64) {
    let nominal = model.model.nominal.get(fig.param).unwrap_or(1.0);
    let wanted = (nominal * fig.from_factor, nominal * fig.to_factor);
    match model.model.param_box.range(fig.param) {
        Some([lo, hi]) if nominal <= 0.0 => (lo, hi),
        Some([lo, hi]) => (wanted.0.max(lo), wanted.1.min(hi)),
        None => wanted,
    }
}

/// The axis of a figure's sweep.
fn figure_axis(model: &ReducedStability, fig: &Figure) -> Axis {
    let (from, to) = figure_range(model, fig);
    Axis::new(fig.param, from, to, FIGURE_STEPS, fig.log)
}

/// The points of a figure's sweep (with K_RL = K_RV / 2 for Figure 6).
fn figure_points(model: &ReducedStability, fig: &Figure) -> Vec<Vec<(String, f64)>> {
    let mut points = sweep_points(&[], &figure_axis(model, fig));
    if fig.tie_lateral {
        for p in &mut points {
            if let Some(&(_, v)) = p.iter().find(|(n, _)| n == "K_RV") {
                p.push(("K_RL".into(), v / 2.0));
            }
        }
    }
    points
}

/// Every figure's sweep, all points evaluated in one parallel batch (no thread idles at the end
/// of a figure), each figure written as CSV, plot and root locus.
fn run_figures(model: &ReducedStability, out: &Path) -> Result<Vec<Sweep>, CliError> {
    let per_figure: Vec<_> = FIGURES.iter().map(|f| figure_points(model, f)).collect();
    let all: Vec<_> = per_figure.iter().flatten().cloned().collect();
    let mut evals = evaluate_all(model, &all, "Figs. 5–9", true, Detail::Vectors)
        .map_err(CliError::failure)?
        .into_iter();
    let mut sweeps = Vec::new();
    for (fig, points) in FIGURES.iter().zip(&per_figure) {
        let own: Vec<_> = evals.by_ref().take(points.len()).collect();
        let s = sweep_of(&figure_axis(model, fig), &own, &SweepOptions::default());
        std::fs::write(out.join(format!("{}.csv", fig.file)), s.to_csv()).map_err(CliError::failure)?;
        super::plots::sweep_chart(&out.join(format!("{}.svg", fig.file)), &s, fig.log)
            .map_err(CliError::Failure)?;
        super::plot_locus::root_locus_chart(&out.join(format!("{}_locus.svg", fig.file)), &s)
            .map_err(CliError::Failure)?;
        sweeps.push(s);
    }
    Ok(sweeps)
}

/// Why the study's optimum is not confirmed with the full model (`optimization.json`).
const STUDY_NOT_CHECKED: &str =
    "the study optimizes on the reduced model only: confirming the optimum takes one full \
     analysis per scenario (minutes each on the default model); `wheelrail optimize` does it";

/// Points per axis of the study's two-parameter chart.
const MAP_STEPS: usize = 6;

/// min ζ over μ ∈ [0.1, 0.8] × K_RV ∈ [0.2, 10] × nominal (log): `map_mu_K_RV.csv` and `.svg`.
/// Returns (unstable points, points).
fn stability_chart(model: &ReducedStability, out: &Path) -> Result<(usize, usize), CliError> {
    let k = model.model.nominal.get("K_RV").unwrap_or(5e7);
    let mu = Axis::new("mu", 0.1, 0.8, MAP_STEPS, false);
    let krv = Axis::new("K_RV", 0.2 * k, 10.0 * k, MAP_STEPS, true);
    let map = stability_map(model, &[], &mu, &krv, &SweepOptions::default()).map_err(CliError::failure)?;
    std::fs::write(out.join("map_mu_K_RV.csv"), map.to_csv()).map_err(CliError::failure)?;
    super::plots::stability_chart(&out.join("map_mu_K_RV.svg"), &map).map_err(CliError::Failure)?;
    let unstable = map.unstable_count.iter().flatten().filter(|&&c| c > 0).count();
    Ok((unstable, MAP_STEPS * MAP_STEPS))
}

fn figure_summary(s: &Sweep) -> String {
    let first = s.rows.first().map_or(f64::NAN, |r| r.min_zeta);
    let last = s.rows.last().map_or(f64::NAN, |r| r.min_zeta);
    let (best_value, best) =
        s.rows
            .iter()
            .map(|r| (r.value, r.min_zeta))
            .fold(
                (f64::NAN, f64::NEG_INFINITY),
                |b, x| if x.1 > b.1 { x } else { b },
            );
    format!(
        "min ζ {first:.3e} at the start, {last:.3e} at the end; largest {best:.3e} at {} = {best_value:.4e}",
        s.param
    )
}

/// The reduced model of `path`, refused unless it was built at `model`'s parameters.
fn saved_reduced(
    model: &wheelrail_solver::model::Model,
    path: &Path,
) -> Result<wheelrail_solver::reduced::ReducedModel, CliError> {
    let reduced = wheelrail_solver::reduced::ReducedModel::load(path)
        .map_err(|e| CliError::Input(format!("{}: {e}", path.display())))?;
    // The study runs at the reduced model's nominal point: every parameter must agree with it.
    for spec in wheelrail_solver::model::SPECS {
        let (here, there) = (model.params.get(spec.name), reduced.nominal.get(spec.name));
        if here != there {
            return Err(CliError::Input(format!(
                "{}: built with `{}` = {}, the model here has {}; build it from the same model and `--set`s (`wheelrail reduce`)",
                path.display(),
                spec.name,
                there.unwrap_or(f64::NAN),
                here.unwrap_or(f64::NAN)
            )));
        }
    }
    Ok(reduced)
}

pub fn run(args: StudyArgs) -> CliResult {
    use wheelrail::StabilityModel as _;
    let model = load_model(&args.source)?;
    let out = &args.out;
    std::fs::create_dir_all(out)
        .map_err(|e| CliError::Failure(format!("cannot create {}: {e}", out.display())))?;
    let progress = progress_printer();
    let (report, reduced) = match &args.reduced {
        Some(path) => (None, saved_reduced(&model, path)?),
        None => {
            let (analysis, reduced) = build_reduced(&model)?;
            write_json(&out.join("analysis.json"), &analysis.report)?;
            reduced
                .save(&out.join("reduced.wrm"))
                .map_err(CliError::failure)?;
            super::analyze_cmd::print_table(&analysis.report);
            (Some(analysis.report), reduced)
        }
    };
    let stability = ReducedStability::new(reduced.clone());
    progress("friction threshold");
    let threshold = find_threshold(
        &stability,
        &[],
        "mu",
        0.0,
        0.8,
        &ThresholdOptions {
            rel_tol: 1e-5,
            ..Default::default()
        },
    );
    let threshold_text = match &threshold {
        Ok(t) => {
            write_json(&out.join("threshold_mu.json"), t)?;
            format!(
                "μ = {:.4} (mode at {:.2} Hz, {})",
                t.threshold, t.frequency_hz, t.label
            )
        }
        Err(e) => format!("none found in 0–0.8: {e}"),
    };
    let mut figures = String::new();
    progress("Figs. 5–9: ζ against μ, K_RV (K_RL = K_RV/2), K_RL, C_RV, C_RL");
    for (fig, s) in FIGURES.iter().zip(run_figures(&stability, out)?) {
        let _ = writeln!(
            figures,
            "### {}\n\n![{}]({}.svg)\n\n![root locus]({}_locus.svg)\n\n{}\n",
            fig.title,
            fig.title,
            fig.file,
            fig.file,
            figure_summary(&s)
        );
    }
    progress("stability chart μ × K_RV");
    let map = stability_chart(&stability, out)?;
    let _ = writeln!(
        figures,
        "### Stability chart: μ against K_RV\n\n![stability chart](map_mu_K_RV.svg)\n\n{} of {} points unstable.\n",
        map.0, map.1
    );
    progress("optimization (reduced model)");
    let problem = Problem::default_fastener();
    let mut result = optimize(&model, reduced.clone(), &problem, false)?;
    result.full_model_check = Some(ModelCheck::Skipped {
        skipped: STUDY_NOT_CHECKED.into(),
    });
    write_json(&out.join("optimization.json"), &result)?;
    super::plot_locus::history_chart(
        &out.join("optimization_history.svg"),
        &result.history,
        &super::optimize_cmd::objective_axis(&result),
    )
    .map_err(CliError::Failure)?;
    print_result(&result);
    for (v, name) in [
        (FmiVersion::V2, "WheelRail-fmi2.fmu"),
        (FmiVersion::V3, "WheelRail-fmi3.fmu"),
    ] {
        progress(&format!("packaging {name}"));
        package(v, args.source.model.as_deref(), &reduced, &out.join(name))?;
    }
    let mut text = String::from("# wheelrail study\n\n");
    match &report {
        Some(r) => {
            let _ = writeln!(text, "Model: {} DOF; basis {} real modes (Sturm count {}) + {} static vectors; reduced model: {}.\n", r.dofs, r.basis.real_modes, r.basis.sturm_count, r.basis.static_vectors, reduced.basis);
            let _ = writeln!(
                text,
                "## Complex modes in {}–{} Hz (unstable or ζ < 0.01)\n\n{}\n{} unstable modes; minimum ζ = {:.4e}.\n",
                r.band_hz[0],
                r.band_hz[1],
                analysis_table(r),
                r.unstable_count,
                r.min_effective_damping_ratio
            );
        }
        None => {
            let _ = writeln!(
                text,
                "Reduced model {} ({}); no full analysis in this run (`wheelrail analyze` gives it).\n",
                args.reduced
                    .as_deref()
                    .map_or(String::new(), |p| p.display().to_string()),
                reduced.basis
            );
        }
    }
    let mut report_text = text;
    let _ = writeln!(
        report_text,
        "## Friction threshold\n\n{threshold_text}\n\n## The paper's parameter studies\n\n{figures}"
    );
    let _ = writeln!(report_text, "## Optimization\n\nobjective ({:?}) {:.4e} → {:.4e} in {} evaluations ({}); optimum: {:?}; not confirmed with the full model: {}.\n\n![optimization history](optimization_history.svg)\n\n## FMUs\n\n`WheelRail-fmi2.fmu`, `WheelRail-fmi3.fmu`\n", result.objective_kind, result.initial.objective, result.optimum.objective, result.evaluations, result.stop_reason, result.optimum.parameters, STUDY_NOT_CHECKED);
    if let Some(r) = &report {
        let _ = writeln!(report_text, "## Timings (s)\n\n{:?}\n", r.timings_s);
    }
    std::fs::write(out.join("report.md"), report_text).map_err(CliError::failure)?;
    say!(
        "\nfriction threshold: {threshold_text}\nreport: {}",
        out.join("report.md").display()
    );
    say!("reduced-model evaluations: {}", stability.evaluations());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn figure(param: &str) -> &'static Figure {
        FIGURES.iter().find(|f| f.param == param).expect("figure")
    }

    /// The figure ranges stay inside the reduced model's box whatever the nominal value.
    #[test]
    fn figure_ranges_are_clipped_to_the_box() {
        let mut reduced = wheelrail_fmu::synthetic::reduced_model();
        let mu_box = reduced.param_box.range("mu").expect("mu in the box");
        // μ = 0.4: 0.25 × 0.4 to 2 × 0.4 = 0.8, the box's top.
        let model = ReducedStability::new(reduced.clone());
        assert_eq!(figure_range(&model, figure("mu")), (0.1, 0.8));
        // μ = 0.6: 2 × 0.6 = 1.2 is clipped to 0.8.
        reduced.nominal.mu = 0.6;
        let model = ReducedStability::new(reduced.clone());
        assert_eq!(figure_range(&model, figure("mu")), (0.15, mu_box[1]));
        // μ = 0: the whole box.
        reduced.nominal.mu = 0.0;
        let model = ReducedStability::new(reduced.clone());
        assert_eq!(figure_range(&model, figure("mu")), (mu_box[0], mu_box[1]));
        // Stiffness: 0.2–10 × nominal is the box itself.
        let k_box = reduced.param_box.range("K_RV").expect("K_RV in the box");
        assert_eq!(figure_range(&model, figure("K_RV")), (k_box[0], k_box[1]));
    }
}
