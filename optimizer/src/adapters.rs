//! [`StabilityModel`]s of wheelrail's own models: the parametric reduced model (fast, with
//! sensitivities) and user matrices (`--matrices`, where μ is the only parameter).

use crate::model::{Evaluation, Mode, ModelEvalError, Point, StabilityModel};
use num_complex::Complex64;
use std::sync::atomic::{AtomicUsize, Ordering};
use wheelrail_solver::model::{Model, SPECS};
use wheelrail_solver::mtx::UserMatrices;
use wheelrail_solver::reduced::contact_update::{CacheCounts, ContactCache};
use wheelrail_solver::reduced::{ReducedError, ReducedModel};
use wheelrail_solver::stability::Sensitivity;

/// The reduced model as a [`StabilityModel`]; parameters are the model vocabulary. Eigenvalue-only
/// evaluations of points that differ in `mu`, `sliding` or `wheel_load` alone are contact updates
/// ([`ContactCache`]).
pub struct ReducedStability {
    pub model: ReducedModel,
    count: AtomicUsize,
    contact: ContactCache,
}

impl ReducedStability {
    pub fn new(model: ReducedModel) -> Self {
        ReducedStability {
            model,
            count: AtomicUsize::new(0),
            contact: ContactCache::new(),
        }
    }

    /// How the eigenvalue-only evaluations were solved.
    pub fn contact_counts(&self) -> CacheCounts {
        self.contact.counts()
    }
}

fn point_model(
    nominal: &wheelrail_solver::model::Parameters,
    point: &Point,
) -> Result<Model, ModelEvalError> {
    let mut m = Model {
        params: nominal.clone(),
    };
    for (name, value) in point {
        m.set(name, *value).map_err(|e| match e {
            wheelrail_solver::model::ModelError::UnknownParameter { name, allowed } => {
                ModelEvalError::UnknownParameter { name, allowed }
            }
            other => ModelEvalError::Failed(other.to_string()),
        })?;
    }
    Ok(m)
}

fn reduced_error(e: ReducedError) -> ModelEvalError {
    match e {
        ReducedError::OutOfBox { name, value, lo, hi } => ModelEvalError::OutOfRange { name, value, lo, hi },
        other => ModelEvalError::Failed(other.to_string()),
    }
}

impl StabilityModel for ReducedStability {
    fn parameter_names(&self) -> Vec<String> {
        SPECS.iter().map(|s| s.name.to_string()).collect()
    }

    fn default_value(&self, name: &str) -> Option<f64> {
        self.model.nominal.get(name)
    }

    fn evaluate(&self, point: &Point, wrt: &[String]) -> Result<Evaluation, ModelEvalError> {
        self.count.fetch_add(1, Ordering::Relaxed);
        let m = point_model(&self.model.nominal, point)?;
        let names: Vec<&str> = wrt.iter().map(String::as_str).collect();
        // Modes alone (sweeps) and their derivatives in `mu` and `wheel_load` (thresholds) may
        // be contact updates of a kept base.
        let modes = self
            .contact
            .band_modes(&self.model, &m.params, &names)
            .map_err(reduced_error)?;
        let modes = modes
            .into_iter()
            .map(|d| {
                let gradient: Option<Vec<Complex64>> = d
                    .sensitivities
                    .iter()
                    .map(|(_, s)| match s {
                        Some(Sensitivity::Simple { dlambda, .. }) => {
                            Some(Complex64::new(dlambda.re, dlambda.im))
                        }
                        Some(Sensitivity::NearCoalescence { .. }) => None,
                        None => Some(Complex64::new(0.0, 0.0)),
                    })
                    .collect();
                Mode {
                    lambda: Complex64::new(d.eigen.lambda.re, d.eigen.lambda.im),
                    gradient: if wrt.is_empty() { None } else { gradient },
                    vector: Some(
                        (0..d.eigen.x.nrows())
                            .map(|i| Complex64::new(d.eigen.x[i].re, d.eigen.x[i].im))
                            .collect(),
                    ),
                    label: d.label,
                }
            })
            .collect();
        Ok(Evaluation { modes })
    }

    fn evaluate_spectrum(&self, point: &Point) -> Result<Evaluation, ModelEvalError> {
        self.count.fetch_add(1, Ordering::Relaxed);
        let m = point_model(&self.model.nominal, point)?;
        let values = self
            .contact
            .band_eigenvalues(&self.model, &m.params)
            .map_err(reduced_error)?;
        Ok(Evaluation {
            modes: values
                .into_iter()
                .map(|l| Mode::new(Complex64::new(l.re, l.im), ""))
                .collect(),
        })
    }

    /// Points that share a track get its contact base at their first evaluation, and are
    /// evaluated together ([`ContactCache::expect`]); for spectra and for modes without
    /// sensitivities alike.
    fn plan_points(&self, points: &[Vec<(String, f64)>]) -> Vec<usize> {
        let params: Result<Vec<_>, _> = points
            .iter()
            .map(|p| point_model(&self.model.nominal, p).map(|m| m.params))
            .collect();
        match params {
            Ok(params) => self.contact.expect(&params),
            // A bad point fails in its evaluation, with its own message.
            Err(_) => (0..points.len()).collect(),
        }
    }

    fn evaluations(&self) -> usize {
        self.count.load(Ordering::Relaxed)
    }
}

/// User matrices (Mλ² + Cλ + K − μ·Kf)φ = 0 as a [`StabilityModel`] of the one parameter `mu`,
/// solved in full at every point (dense for small problems).
pub struct MatricesStability {
    pub matrices: UserMatrices,
    pub model: Model,
    count: AtomicUsize,
}

impl MatricesStability {
    pub fn new(matrices: UserMatrices, model: Model) -> Self {
        MatricesStability {
            matrices,
            model,
            count: AtomicUsize::new(0),
        }
    }
}

impl StabilityModel for MatricesStability {
    fn parameter_names(&self) -> Vec<String> {
        vec!["mu".into()]
    }

    fn default_value(&self, name: &str) -> Option<f64> {
        (name == "mu").then_some(self.model.params.mu)
    }

    fn evaluate(&self, point: &Point, wrt: &[String]) -> Result<Evaluation, ModelEvalError> {
        self.count.fetch_add(1, Ordering::Relaxed);
        if let Some(other) = point
            .iter()
            .map(|(n, _)| n)
            .chain(wrt)
            .find(|n| n.as_str() != "mu")
        {
            return Err(ModelEvalError::UnknownParameter {
                name: other.clone(),
                allowed: "mu".into(),
            });
        }
        let m = point_model(&self.model.params, point)?;
        let quiet = |_: &str| {};
        let opts = wheelrail_solver::analysis::AnalysisOptions {
            sensitivities: Vec::new(),
            progress: &quiet,
        };
        let report = wheelrail_solver::analysis::analyze_matrices(&self.matrices, &m, &opts)
            .map_err(|e| ModelEvalError::Failed(e.to_string()))?;
        let modes = report
            .modes
            .iter()
            .map(|r| Mode::new(Complex64::new(r.real, r.imag), r.label.clone()))
            .collect();
        Ok(Evaluation { modes })
    }

    fn evaluations(&self) -> usize {
        self.count.load(Ordering::Relaxed)
    }
}
