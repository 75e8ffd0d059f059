//! Complex eigenvalues of the reduced quadratic problem at one parameter point.
//!
//! $(M\lambda^2 + C\lambda + K - K_f)\varphi = 0$ is solved through its first companion
//! linearization $A = \begin{bmatrix}0 & I\\ -M^{-1}(K-K_f) & -M^{-1}C\end{bmatrix}$ (the same
//! matrix that drives the dynamics), with time scaled by ω₀ so that both blocks are of order one.
//! (A dense QEP solver with left vectors, `stability::qep`, replaces this once it exists.)

use super::dynamics::StateSpace;
use super::{dense, ReducedError, ReducedModel};
use crate::model::Parameters;
use faer::Mat;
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
        spectrum_of(&ss, self.size(), self.band_hz)
    }
}

/// Eigenvalues of the state matrix of `ss` (N generalized coordinates) kept in `band` (Hz).
pub(crate) fn spectrum_of(
    ss: &StateSpace,
    n: usize,
    band: [f64; 2],
) -> Result<ReducedSpectrum, ReducedError> {
    // Balanced and time-scaled: with x̃ = diag(ω₀ I, I) x the matrix A/ω₀ becomes
    // [[0, I], [−M⁻¹K/ω₀², −M⁻¹C/ω₀]], whose blocks are all of order one (plain A/ω₀ has blocks
    // of order 1/ω₀ and ω₀, on which the Schur iteration can take very many sweeps). The
    // eigenvalues are those of A/ω₀; the top half of an eigenvector is still proportional to q.
    let w0 = ss.omega_scale;
    let scaled = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => 0.0,
        (true, false) => ss.a[(i, j)],
        (false, true) => ss.a[(i, j)] / (w0 * w0),
        (false, false) => ss.a[(i, j)] / w0,
    });
    let eig = dense::eigen_real(scaled.as_ref()).map_err(ReducedError::Eigen)?;
    let mut modes = Vec::new();
    for (k, s) in eig.values.iter().enumerate() {
        let lam = s * w0;
        let f = lam.im / (2.0 * PI);
        if lam.im <= 0.0 || f < band[0] || f > band[1] {
            continue;
        }
        let mut vector: Vec<Complex64> = (0..n).map(|i| eig.vectors[(i, k)]).collect();
        let big = vector
            .iter()
            .copied()
            .max_by(|a, b| a.norm().total_cmp(&b.norm()));
        if let Some(big) = big.filter(|b| b.norm() > 0.0) {
            vector.iter_mut().for_each(|v| *v /= big);
        }
        let zeta = -2.0 * lam.re / lam.im.abs();
        modes.push(ReducedMode {
            frequency_hz: f,
            real: lam.re,
            imag: lam.im,
            effective_damping_ratio: zeta,
            unstable: lam.re > 0.0,
            vector,
        });
    }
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
    Ok(ReducedSpectrum {
        min_effective_damping_ratio: min_zeta,
        max_growth_rate: max_re,
        unstable_count,
        dominant_unstable_frequency_hz: dominant.map(|m| m.frequency_hz),
        modes,
    })
}
