//! The report of one parameter point of a reduced model (`wheelrail analyze --reduced FILE`):
//! the modes in the band from the reduced model's dense eigen-solve, labelled by their dominant
//! basis vector, with dλ/dp on request. The reduced model holds no full matrices, so there is no
//! residual in the full problem; its accuracy over the parameter box is that of the reduced-model
//! tests (quoted in the README).

use super::{parameter_values, sensitivity_maps};
use crate::model::Parameters;
use crate::reduced::{ReducedError, ReducedModel};
use std::collections::BTreeMap;
use std::time::Instant;

/// One mode in the band of the reduced model.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ReducedModeReport {
    pub frequency_hz: f64,
    /// Re λ (1/s).
    pub real: f64,
    /// Im λ (rad/s).
    pub imag: f64,
    pub effective_damping_ratio: f64,
    pub unstable: bool,
    pub label: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub d_lambda: Option<BTreeMap<String, [f64; 2]>>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub near_coalescence: Vec<String>,
}

/// The modes in the band at one point of a reduced model, and their summary.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ReducedReport {
    /// Generalized coordinates of the reduced model.
    pub coordinates: usize,
    pub parameters: BTreeMap<String, f64>,
    pub band_hz: [f64; 2],
    /// Sorted by frequency.
    pub modes: Vec<ReducedModeReport>,
    pub unstable_count: usize,
    /// NaN when the band holds no mode.
    pub min_effective_damping_ratio: f64,
    pub timings_s: BTreeMap<String, f64>,
}

/// Evaluates `model` at `point` (refused outside its box) with dλ/dp for `names`.
pub fn reduced_report(
    model: &ReducedModel,
    point: &Parameters,
    names: &[&str],
) -> Result<ReducedReport, ReducedError> {
    let start = Instant::now();
    let detailed = model.evaluate_detailed(point, names)?;
    let modes: Vec<ReducedModeReport> = detailed
        .into_iter()
        .map(|m| {
            let (d_lambda, near_coalescence) = if names.is_empty() {
                (None, Vec::new())
            } else {
                let (map, near) = sensitivity_maps(m.sensitivities);
                (Some(map), near)
            };
            ReducedModeReport {
                frequency_hz: m.frequency_hz,
                real: m.eigen.lambda.re,
                imag: m.eigen.lambda.im,
                effective_damping_ratio: m.effective_damping_ratio,
                unstable: m.unstable,
                label: m.label,
                d_lambda,
                near_coalescence,
            }
        })
        .collect();
    let mut timings_s = BTreeMap::new();
    timings_s.insert("reduced_evaluation".to_string(), start.elapsed().as_secs_f64());
    Ok(ReducedReport {
        coordinates: model.size(),
        parameters: parameter_values(point),
        band_hz: model.band_hz,
        unstable_count: modes.iter().filter(|m| m.unstable).count(),
        min_effective_damping_ratio: modes
            .iter()
            .map(|m| m.effective_damping_ratio)
            .fold(f64::NAN, f64::min),
        modes,
        timings_s,
    })
}
