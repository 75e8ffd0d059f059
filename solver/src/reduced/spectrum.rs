//! Complex eigenvalues of the reduced quadratic problem at one parameter point.
//!
//! $(M\lambda^2 + C\lambda + K - K_f)\varphi = 0$ is solved through its first companion
//! linearization $A = \begin{bmatrix}0 & I\\ -M^{-1}(K-K_f) & -M^{-1}C\end{bmatrix}$, the same
//! matrix that drives the dynamics, in the congruent and time-scaled form of
//! [`super::state_eigen`].

use super::dynamics::StateSpace;
use super::state_eigen::StateEigen;
use super::{ReducedError, ReducedModel};
use crate::model::Parameters;
use num_complex::Complex64;
use std::f64::consts::PI;

/// One mode in the band (Im λ > 0).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ReducedMode {
    /// |Im λ| / 2π (Hz).
    pub frequency_hz: f64,
    /// Re λ (1/s): the growth rate.
    pub real: f64,
    /// Im λ (rad/s).
    pub imag: f64,
    /// ζ = −2 Re λ / |Im λ|.
    pub effective_damping_ratio: f64,
    pub unstable: bool,
    /// Reduced eigenvector φ (N generalized coordinates), scaled to unit largest entry.
    #[serde(skip)]
    pub vector: Vec<Complex64>,
}

/// The modes in the band at one point and their summary.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ReducedSpectrum {
    /// Modes in the band, by increasing frequency.
    pub modes: Vec<ReducedMode>,
    /// Smallest ζ in the band (+∞ when the band holds no mode).
    pub min_effective_damping_ratio: f64,
    /// Largest Re λ in the band (1/s; −∞ when the band holds no mode).
    pub max_growth_rate: f64,
    pub unstable_count: usize,
    /// Frequency of the unstable mode that grows fastest (Hz), if any.
    pub dominant_unstable_frequency_hz: Option<f64>,
}

impl ReducedModel {
    /// Modes of the reduced model at `point` in the model's band. Points outside the box, or that
    /// change a parameter the model was not built for, are refused.
    pub fn evaluate(&self, point: &Parameters) -> Result<ReducedSpectrum, ReducedError> {
        let ss = StateSpace::new(self, point)?;
        Ok(spectrum_from(&ss.eigen(false)?, self.size(), self.band_hz))
    }
}

/// The modes in `band` (Hz) of the eigen-decomposition `eig` of a state matrix of N
/// generalized coordinates.
pub(crate) fn spectrum_from(eig: &StateEigen, n: usize, band: [f64; 2]) -> ReducedSpectrum {
    let modes = eig
        .values
        .iter()
        .enumerate()
        .filter(|(_, lam)| in_band(**lam, band))
        .map(|(k, &lam)| {
            let mut vector: Vec<Complex64> = (0..n).map(|i| eig.right[(i, k)]).collect();
            let big = vector
                .iter()
                .copied()
                .max_by(|a, b| a.norm().total_cmp(&b.norm()));
            if let Some(big) = big.filter(|b| b.norm() > 0.0) {
                vector.iter_mut().for_each(|v| *v /= big);
            }
            mode(lam, vector)
        })
        .collect();
    summarize(modes)
}

/// The modes in `band` (Hz) of the eigenvalues `values` (rad/s), without vectors.
pub(crate) fn spectrum_from_values(values: &[Complex64], band: [f64; 2]) -> ReducedSpectrum {
    summarize(
        values
            .iter()
            .filter(|lam| in_band(**lam, band))
            .map(|&lam| mode(lam, Vec::new()))
            .collect(),
    )
}

fn in_band(lam: Complex64, band: [f64; 2]) -> bool {
    let f = lam.im / (2.0 * PI);
    lam.im > 0.0 && f >= band[0] && f <= band[1]
}

fn mode(lam: Complex64, vector: Vec<Complex64>) -> ReducedMode {
    ReducedMode {
        frequency_hz: lam.im / (2.0 * PI),
        real: lam.re,
        imag: lam.im,
        effective_damping_ratio: -2.0 * lam.re / lam.im.abs(),
        unstable: lam.re > 0.0,
        vector,
    }
}

/// The spectrum of `modes`: sorted by frequency, with its summary.
fn summarize(mut modes: Vec<ReducedMode>) -> ReducedSpectrum {
    modes.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    let min_zeta = modes
        .iter()
        .map(|m| m.effective_damping_ratio)
        .fold(f64::INFINITY, f64::min);
    let max_re = modes.iter().map(|m| m.real).fold(f64::NEG_INFINITY, f64::max);
    let unstable_count = modes.iter().filter(|m| m.unstable).count();
    let dominant = modes
        .iter()
        .filter(|m| m.unstable)
        .max_by(|a, b| a.real.total_cmp(&b.real));
    ReducedSpectrum {
        min_effective_damping_ratio: min_zeta,
        max_growth_rate: max_re,
        unstable_count,
        dominant_unstable_frequency_hz: dominant.map(|m| m.frequency_hz),
        modes,
    }
}
