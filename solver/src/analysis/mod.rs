//! The analysis pipeline: model → assembled system → real modes (with the Sturm proof) → basis
//! with static corrections → structured projection → complex modes with full residuals, labels
//! and (optionally) sensitivities. Also the same analysis for user matrices (`--matrices`).

pub mod basis;
pub mod coefficients;
pub mod deflection;
pub mod labels;
pub mod projector;
pub mod reduce;
pub mod reduced_report;
pub mod report;

pub use projector::project_structured;
pub use report::{AnalysisReport, BasisReport, ModeReport};

use crate::assembly::{build_system, BuildError};
use crate::modal::{dense_generalized_symmetric, real_modes, Csc, ModalError, RealModeOptions};
use crate::model::{Model, SPECS};
use crate::mtx::UserMatrices;
use crate::stability::{
    complex_modes_projected, project_system, ComplexModes, QepEigen, QuadraticSystem, Sensitivity,
    StabilityError,
};
use crate::system::System;
use faer::{c64, Mat, Par};
use std::collections::BTreeMap;
use std::time::Instant;

/// Why an analysis failed.
#[derive(Debug, thiserror::Error)]
pub enum AnalysisError {
    #[error(transparent)]
    Build(#[from] BuildError),
    #[error("real-mode analysis failed: {0}")]
    Modal(#[from] ModalError),
    #[error("complex-mode analysis failed: {0}")]
    Stability(#[from] StabilityError),
    #[error("{0}")]
    Other(String),
}

/// What to compute and where to report progress.
pub struct AnalysisOptions<'a> {
    /// Also compute dλ/dp for these parameters.
    pub sensitivities: Vec<String>,
    pub progress: &'a (dyn Fn(&str) + Sync),
}

/// Everything an analysis of the built-in model produces, for reuse (reduced model, export).
pub struct ModelAnalysis {
    pub report: AnalysisReport,
    pub system: System,
    /// Basis [Φ | Ψ] (n × m) and the real-mode eigenvalues ω² of Φ.
    pub basis: Mat<f64>,
    pub omega2: Vec<f64>,
    pub projected: crate::reduced::ReducedModel,
    pub complex: ComplexModes,
}

fn lap(timings: &mut BTreeMap<String, f64>, stage: &str, start: &mut Instant) {
    timings.insert(stage.into(), start.elapsed().as_secs_f64());
    *start = Instant::now();
}

fn parameters_map(model: &Model) -> BTreeMap<String, f64> {
    parameter_values(&model.params)
}

/// Every parameter of the vocabulary with its value at `p`.
pub(crate) fn parameter_values(p: &crate::model::Parameters) -> BTreeMap<String, f64> {
    SPECS
        .iter()
        .map(|s| (s.name.to_string(), p.get(s.name).unwrap_or(f64::NAN)))
        .collect()
}

/// Full analysis of the model.
pub fn analyze_model(model: &Model, opts: &AnalysisOptions<'_>) -> Result<ModelAnalysis, AnalysisError> {
    let p = &model.params;
    model.check_consistency().map_err(BuildError::from)?;
    let mut timings = BTreeMap::new();
    let mut clock = Instant::now();
    let system = build_system(p, &|s| (opts.progress)(s))?;
    lap(&mut timings, "mesh_and_assembly", &mut clock);
    let (k, c, kf) = coefficients::matrices_at(&system, p).map_err(AnalysisError::Other)?;
    lap(&mut timings, "evaluate_matrices", &mut clock);
    let progress = |s: &str| (opts.progress)(s);
    let modal_opts = RealModeOptions {
        f_max_hz: Some(p.basis_hz),
        par: Par::rayon(0),
        progress: Some(&progress),
        ..Default::default()
    };
    (opts.progress)(&format!(
        "real modes below {} Hz of {} DOF",
        p.basis_hz,
        system.dofs()
    ));
    let modes = real_modes(&k, &system.mass, &modal_opts)?;
    timings.insert(
        "factorization".into(),
        modes.stats.t_factor + modes.stats.t_symbolic,
    );
    lap(&mut timings, "real_modes", &mut clock);
    let (basis, added) = if p.static_correction != 0.0 {
        let loads = basis::contact_loads(system.dofs(), &system.contacts);
        basis::with_static_corrections(
            &k,
            &system.mass,
            modes.vectors.as_ref(),
            loads.as_ref(),
            modal_opts.sigma_lo,
        )?
    } else {
        (modes.vectors.clone(), 0)
    };
    lap(&mut timings, "static_correction", &mut clock);
    let projected = project_structured(&system, basis.as_ref(), &modes.omega2, p);
    let point = projected
        .point_matrices_unchecked(p)
        .map_err(|e| AnalysisError::Other(e.to_string()))?;
    let cr = point.c.clone();
    let reduced = crate::stability::ReducedSystem {
        m: projected.mass.clone(),
        c: point.c,
        k: point.k,
        kf: Mat::zeros(basis.ncols(), basis.ncols()),
    };
    lap(&mut timings, "projection", &mut clock);
    (opts.progress)(&format!(
        "complex modes of the {}-vector projected problem",
        basis.ncols()
    ));
    let full = QuadraticSystem {
        m: &system.mass,
        c: &c,
        k: &k,
        kf: &kf,
    };
    let mass_diag = diagonal(&system.mass);
    let mut splits = BTreeMap::new();
    let complex = complex_modes_projected(
        &full,
        basis.as_ref(),
        reduced,
        (p.band_lo_hz, p.band_hi_hz),
        Par::rayon(0),
        &mut |i, phi| {
            splits.insert(
                i,
                labels::energy_split(phi, &mass_diag, &system.dof_part, &system.dof_axis),
            );
        },
    )?;
    lap(&mut timings, "complex_modes", &mut clock);
    let names: Vec<&str> = opts.sensitivities.iter().map(String::as_str).collect();
    let derivatives = crate::reduced::sensitivity::reduced_derivatives(&projected, p, &names);
    let triples: Vec<QepEigen> = if names.is_empty() {
        Vec::new()
    } else {
        complex
            .modes
            .iter()
            .enumerate()
            .map(|(i, mode)| QepEigen {
                lambda: mode.lambda,
                x: complex.right[i].clone(),
                y: complex.left[i].clone(),
                real: mode.real,
                condition: mode.condition,
            })
            .collect()
    };
    let refs: Vec<&QepEigen> = triples.iter().collect();
    let mut sensitivities = crate::reduced::sensitivity::mode_sensitivities(
        &projected,
        &refs,
        &complex.all_lambda,
        &cr,
        &derivatives,
    )
    .into_iter();
    let mut mode_reports = Vec::new();
    for (i, mode) in complex.modes.iter().enumerate() {
        let split = splits.get(&i);
        let mut r = mode_report(
            mode,
            split.map(|s| s.label()).unwrap_or_default(),
            split.map_or(0.0, |s| s.part_fraction),
        );
        if let Some(sens) = sensitivities.next().filter(|_| !names.is_empty()) {
            attach_sensitivities(&mut r, sens);
        }
        mode_reports.push(r);
    }
    lap(&mut timings, "labels_and_sensitivities", &mut clock);
    let freqs = modes.frequencies_hz();
    let mut report = AnalysisReport {
        dofs: system.dofs(),
        parameters: parameters_map(model),
        band_hz: [p.band_lo_hz, p.band_hi_hz],
        modes: mode_reports,
        unstable_count: 0,
        min_effective_damping_ratio: f64::NAN,
        basis: BasisReport {
            real_modes: modes.omega2.len(),
            static_vectors: added,
            sturm_count: modes.sturm_count,
            basis_hz: p.basis_hz,
            max_real_residual: modes.residuals.iter().cloned().fold(0.0, f64::max),
            lowest_hz: freqs.first().copied().unwrap_or(f64::NAN),
            highest_hz: freqs.last().copied().unwrap_or(f64::NAN),
        },
        timings_s: timings,
    };
    report.summarize();
    Ok(ModelAnalysis {
        report,
        system,
        basis,
        omega2: modes.omega2,
        projected,
        complex,
    })
}

fn diagonal(a: &Csc) -> Vec<f64> {
    let mut d = vec![0.0; a.nrows()];
    for j in 0..a.ncols() {
        for (&i, &v) in a.symbolic().row_idx_of_col_raw(j).iter().zip(a.val_of_col(j)) {
            if i == j {
                d[i] += v;
            }
        }
    }
    d
}

fn mode_report(mode: &crate::stability::ComplexMode, label: String, part_fraction: f64) -> ModeReport {
    ModeReport {
        frequency_hz: mode.frequency_hz,
        real: mode.lambda.re,
        imag: mode.lambda.im,
        effective_damping_ratio: mode.effective_damping_ratio,
        unstable: mode.unstable,
        label,
        part_fraction,
        residual: mode.residual,
        condition: mode.condition,
        d_lambda: None,
        near_coalescence: Vec::new(),
    }
}

fn attach_sensitivities(r: &mut ModeReport, sens: Vec<(String, Option<Sensitivity>)>) {
    let (map, near) = sensitivity_maps(sens);
    r.d_lambda = Some(map);
    r.near_coalescence = near;
}

/// `d_lambda` (name → [d Re λ, d Im λ] per unit of the parameter; zero where the model does not
/// depend on it) and the names whose derivative is flagged near a coalescence.
pub(crate) fn sensitivity_maps(
    sens: Vec<(String, Option<Sensitivity>)>,
) -> (BTreeMap<String, [f64; 2]>, Vec<String>) {
    let mut map = BTreeMap::new();
    let mut near = Vec::new();
    for (name, s) in sens {
        match s {
            Some(Sensitivity::Simple { dlambda, .. }) => {
                map.insert(name, [dlambda.re, dlambda.im]);
            }
            Some(Sensitivity::NearCoalescence { .. }) => near.push(name),
            None => {
                map.insert(name, [0.0, 0.0]);
            }
        }
    }
    (map, near)
}

/// Largest dense problem solved directly (all modes: the projection is then exact).
const DENSE_LIMIT: usize = 2000;

/// The same analysis for user matrices: (Mλ² + Cλ + K − μ·Kf)φ = 0, μ = `mu` of the model
/// (0 when `sliding` is false), band and basis limit from the model's analysis section.
pub fn analyze_matrices(
    user: &UserMatrices,
    model: &Model,
    opts: &AnalysisOptions<'_>,
) -> Result<AnalysisReport, AnalysisError> {
    let p = &model.params;
    let n = user.mass.nrows();
    let mut timings = BTreeMap::new();
    let mut clock = Instant::now();
    let zero = Csc::try_new_from_triplets(n, n, &[]).map_err(|e| AnalysisError::Other(format!("{e:?}")))?;
    let c = user.damping.clone().unwrap_or(zero);
    let mu = coefficients::effective_mu(p);
    let mut kf = user.friction.clone();
    for j in 0..n {
        kf.val_of_col_mut(j).iter_mut().for_each(|v| *v *= mu);
    }
    let (omega2, basis, sturm, residual) = if n <= DENSE_LIMIT {
        let (w, v) = dense_generalized_symmetric(&user.stiffness, &user.mass)?;
        let count = w.len();
        (w, v, count, 0.0)
    } else {
        let progress = |s: &str| (opts.progress)(s);
        let o = RealModeOptions {
            f_max_hz: Some(p.basis_hz),
            par: Par::rayon(0),
            progress: Some(&progress),
            ..Default::default()
        };
        let modes = real_modes(&user.stiffness, &user.mass, &o)?;
        let r = modes.residuals.iter().cloned().fold(0.0, f64::max);
        (modes.omega2, modes.vectors, modes.sturm_count, r)
    };
    lap(&mut timings, "real_modes", &mut clock);
    let full = QuadraticSystem {
        m: &user.mass,
        c: &c,
        k: &user.stiffness,
        kf: &kf,
    };
    let reduced = project_system(&full, basis.as_ref(), Par::rayon(0))?;
    let mut labels = BTreeMap::new();
    let complex = complex_modes_projected(
        &full,
        basis.as_ref(),
        reduced,
        (p.band_lo_hz, p.band_hi_hz),
        Par::rayon(0),
        &mut |i, phi: &[c64]| {
            let (dof, _) =
                phi.iter().enumerate().fold(
                    (0, 0.0),
                    |best, (k, v)| if v.norm() > best.1 { (k, v.norm()) } else { best },
                );
            labels.insert(i, format!("dof {}", dof + 1));
        },
    )?;
    lap(&mut timings, "complex_modes", &mut clock);
    let freqs: Vec<f64> = omega2
        .iter()
        .map(|w| w.signum() * w.abs().sqrt() / (2.0 * std::f64::consts::PI))
        .collect();
    let mut report = AnalysisReport {
        dofs: n,
        parameters: parameters_map(model),
        band_hz: [p.band_lo_hz, p.band_hi_hz],
        modes: complex
            .modes
            .iter()
            .enumerate()
            .map(|(i, m)| mode_report(m, labels.get(&i).cloned().unwrap_or_default(), 1.0))
            .collect(),
        unstable_count: 0,
        min_effective_damping_ratio: f64::NAN,
        basis: BasisReport {
            real_modes: omega2.len(),
            static_vectors: 0,
            sturm_count: sturm,
            basis_hz: if n <= DENSE_LIMIT {
                f64::INFINITY
            } else {
                p.basis_hz
            },
            max_real_residual: residual,
            lowest_hz: freqs.first().copied().unwrap_or(f64::NAN),
            highest_hz: freqs.last().copied().unwrap_or(f64::NAN),
        },
        timings_s: timings,
    };
    report.summarize();
    Ok(report)
}
