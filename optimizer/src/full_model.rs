//! The full finite-element model as a [`StabilityModel`] (one complete analysis per point:
//! slow, used to confirm an optimum) and the rail-deflection constraint of the design problem.

use crate::model::{Evaluation, Mode, ModelEvalError, Point, StabilityModel};
use crate::optimize::{Constraint, Problem};
use num_complex::Complex64;
use std::sync::atomic::{AtomicUsize, Ordering};
use wheelrail_solver::analysis::{analyze_model, AnalysisOptions};
use wheelrail_solver::model::{Model, SPECS};

/// Full re-analysis at every point.
pub struct FullStability {
    pub model: Model,
    count: AtomicUsize,
}

impl FullStability {
    pub fn new(model: Model) -> Self {
        FullStability {
            model,
            count: AtomicUsize::new(0),
        }
    }
}

impl StabilityModel for FullStability {
    fn parameter_names(&self) -> Vec<String> {
        SPECS.iter().map(|s| s.name.to_string()).collect()
    }

    fn default_value(&self, name: &str) -> Option<f64> {
        self.model.params.get(name)
    }

    fn evaluate(&self, point: &Point, _wrt: &[String]) -> Result<Evaluation, ModelEvalError> {
        self.count.fetch_add(1, Ordering::Relaxed);
        let mut m = self.model.clone();
        for (n, v) in point {
            m.set(n, *v).map_err(|e| ModelEvalError::Failed(e.to_string()))?;
        }
        let quiet = |_: &str| {};
        let opts = AnalysisOptions {
            sensitivities: Vec::new(),
            progress: &quiet,
        };
        let a = analyze_model(&m, &opts).map_err(|e| ModelEvalError::Failed(e.to_string()))?;
        let modes = a
            .report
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

/// Static rail deflection (mm) as a function of the fastener and support stiffness: the finite-
/// element static solve at the nominal point, `w_fe`, scaled by the beam on an elastic foundation
/// with smeared supports, w ∝ β/k with k = (K_RV ⊕ K_SV)/spacing and β = (k/4EI)^{1/4}, i.e.
/// w ∝ k^{-3/4}. The gradient is analytic.
pub fn rail_deflection_constraint(
    problem: &Problem,
    model: &Model,
    w_fe_nominal_mm: f64,
) -> Option<Constraint> {
    let [lo, hi] = problem.limits.rail_deflection_mm?;
    let names = problem.design_names();
    let p = model.params.clone();
    let series = |krv: f64, ksv: f64| 1.0 / (1.0 / krv + 1.0 / ksv);
    let k0 = series(p.K_RV, p.K_SV);
    Some(Constraint::new(
        "rail_deflection_mm",
        Some(lo),
        Some(hi),
        move |x: &[f64]| {
            let get = |n: &str, d: f64| names.iter().position(|m| m == n).map_or(d, |i| x[i]);
            let (krv, ksv) = (get("K_RV", p.K_RV), get("K_SV", p.K_SV));
            let k = series(krv, ksv);
            let w = w_fe_nominal_mm * (k / k0).powf(-0.75);
            // dw/dK_RV = dw/dk · dk/dK_RV with dk/dK_RV = (k/K_RV)²
            let dw_dk = -0.75 * w / k;
            let grad = names
                .iter()
                .map(|n| match n.as_str() {
                    "K_RV" => dw_dk * (k / krv).powi(2),
                    "K_SV" => dw_dk * (k / ksv).powi(2),
                    _ => 0.0,
                })
                .collect();
            (w, grad)
        },
    ))
}
