//! Serializable results of an analysis (the `--json` output of `wheelrail analyze`).

use std::collections::BTreeMap;

/// One complex mode in the band.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ModeReport {
    pub frequency_hz: f64,
    /// Re λ (1/s): the growth rate; > 0 unstable.
    pub real: f64,
    /// Im λ (rad/s), > 0.
    pub imag: f64,
    /// ζ = −2 Re λ / |Im λ| (< 0 unstable).
    pub effective_damping_ratio: f64,
    pub unstable: bool,
    /// Dominant part and direction, e.g. "wheel 3 lateral".
    pub label: String,
    /// Share of the kinetic energy in the labelled part (0–1).
    pub part_fraction: f64,
    /// Relative residual of the eigenpair in the full, unprojected quadratic problem.
    pub residual: f64,
    /// Relative condition number of the eigenvalue in the reduced problem.
    pub condition: f64,
    /// dλ/dp per unit of each parameter: name → [d Re λ, d Im λ] (only with sensitivities).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub d_lambda: Option<BTreeMap<String, [f64; 2]>>,
    /// Parameters whose derivative is not returned because the mode is near a coalescence.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub near_coalescence: Vec<String>,
}

/// The projection basis.
#[derive(Clone, Debug, serde::Serialize)]
pub struct BasisReport {
    /// Real modes below `basis_hz`.
    pub real_modes: usize,
    /// Static correction vectors added.
    pub static_vectors: usize,
    /// Eigenvalues below the basis limit according to the inertia (Sturm) count.
    pub sturm_count: usize,
    pub basis_hz: f64,
    /// Largest relative residual ‖Kφ − ω²Mφ‖/‖Kφ‖ of the real modes.
    pub max_real_residual: f64,
    /// Lowest and highest real-mode frequency (Hz).
    pub lowest_hz: f64,
    pub highest_hz: f64,
}

/// Complete analysis result.
#[derive(Clone, Debug, serde::Serialize)]
pub struct AnalysisReport {
    pub dofs: usize,
    pub parameters: BTreeMap<String, f64>,
    pub band_hz: [f64; 2],
    pub modes: Vec<ModeReport>,
    pub unstable_count: usize,
    /// Smallest ζ over the modes in the band (NaN when there are none).
    pub min_effective_damping_ratio: f64,
    pub basis: BasisReport,
    /// Wall time per stage (s).
    pub timings_s: BTreeMap<String, f64>,
}

impl AnalysisReport {
    pub(crate) fn summarize(&mut self) {
        self.unstable_count = self.modes.iter().filter(|m| m.unstable).count();
        self.min_effective_damping_ratio = self
            .modes
            .iter()
            .map(|m| m.effective_damping_ratio)
            .fold(f64::NAN, f64::min);
    }
}
