//! Complex modes of the friction-coupled system
//!
//! $$\left(M\lambda^2 + C\lambda + K - K_f\right)\varphi = 0,$$
//!
//! by projection onto a real basis $\Phi$ (usually real modes, [`crate::modal`]):
//! $(M_r\lambda^2 + C_r\lambda + K_r)x = 0$ with $A_r = \Phi^\top A \Phi$, $K_r = \Phi^\top(K - K_f)\Phi$,
//! $\varphi = \Phi x$. $\lambda$ in rad/s; the effective damping ratio is
//! $\zeta = -2\,\mathrm{Re}\,\lambda / |\mathrm{Im}\,\lambda|$ ($\zeta < 0$: unstable, $\mathrm{Re}\,\lambda > 0$);
//! frequency $f = |\mathrm{Im}\,\lambda| / 2\pi$ in Hz. $K_f$ is the (unsymmetric) friction
//! stiffness, entering with a minus sign.
//!
//! * [`projection`]: $\Phi^\top A \Phi$ for sparse $A$.
//! * [`qep`]: dense quadratic eigenproblem with right and left vectors.
//! * [`sensitivity`]: $d\lambda/dp$, $d\zeta/dp$ and near-coalescence detection.

pub mod projection;
pub mod qep;
pub mod refine;
pub mod sensitivity;
mod symmetric;

pub use projection::{project, project_system, ReducedSystem};
pub use qep::{
    evd_params, qep_eigenvalues, solve_qep, solve_qep_band, solve_qep_right, solve_qep_symmetric,
    solve_qep_unrefined, QepEigen, UNBLOCKED_SCHUR_MAX,
};
pub use sensitivity::{
    damping_ratio_derivative, sensitivity_dense, sensitivity_sparse, DenseDerivative, Sensitivity,
    SensitivityOptions, SparseDerivative,
};

use crate::modal::{tall, Csc};
use faer::{c64, Col, Mat, MatRef, Par};
use std::f64::consts::PI;

/// Errors of the complex-mode analysis.
#[derive(Debug, thiserror::Error)]
pub enum StabilityError {
    /// Inconsistent dimensions.
    #[error("dimension mismatch: {what} (expected {expected}, got {got})")]
    Dimension {
        /// Which quantity.
        what: &'static str,
        /// Expected size.
        expected: usize,
        /// Actual size.
        got: usize,
    },
    /// Non-finite matrix entries.
    #[error("matrix `{0}` contains non-finite entries")]
    NonFinite(&'static str),
    /// The (reduced) mass matrix is not positive definite.
    #[error("reduced mass matrix is not positive definite")]
    MassNotPositiveDefinite,
    /// The dense eigensolver did not converge.
    #[error("dense eigensolver did not converge")]
    NoConvergence,
    /// A matrix that must be symmetric is not.
    #[error("matrix `{0}` is not symmetric")]
    Unsymmetric(&'static str),
    /// Invalid argument.
    #[error("invalid argument `{name}` = {value}: {allowed}")]
    Invalid {
        /// Name.
        name: &'static str,
        /// Offending value.
        value: String,
        /// Allowed range.
        allowed: &'static str,
    },
}

/// The full second-order system $M\ddot u + C\dot u + (K - K_f)u = 0$ (SI units).
#[derive(Clone, Copy, Debug)]
pub struct QuadraticSystem<'a> {
    /// Mass matrix (kg), symmetric positive definite.
    pub m: &'a Csc,
    /// Damping matrix (N·s/m).
    pub c: &'a Csc,
    /// Symmetric stiffness (N/m).
    pub k: &'a Csc,
    /// Friction stiffness (N/m), unsymmetric, subtracted from `k`.
    pub kf: &'a Csc,
}

/// $\zeta = -2\,\mathrm{Re}\,\lambda/|\mathrm{Im}\,\lambda|$; $\mp\infty$ for real $\lambda$ of sign $\pm$.
pub fn effective_damping_ratio(lambda: c64) -> f64 {
    if lambda.im == 0.0 {
        if lambda.re > 0.0 {
            f64::NEG_INFINITY
        } else {
            f64::INFINITY
        }
    } else {
        -2.0 * lambda.re / lambda.im.abs()
    }
}

/// One complex mode in the requested band.
#[derive(Clone, Debug)]
pub struct ComplexMode {
    /// Eigenvalue $\lambda$ (rad/s), $\mathrm{Im}\,\lambda \ge 0$.
    pub lambda: c64,
    /// $|\mathrm{Im}\,\lambda|/2\pi$ (Hz).
    pub frequency_hz: f64,
    /// $\zeta = -2\,\mathrm{Re}\,\lambda/|\mathrm{Im}\,\lambda|$.
    pub effective_damping_ratio: f64,
    /// $\mathrm{Re}\,\lambda > 0$.
    pub unstable: bool,
    /// Real eigenvalue (overdamped or divergence), not one of a conjugate pair.
    pub real: bool,
    /// $\|(M\lambda^2 + C\lambda + K - K_f)\varphi\| / (|\lambda|^2\|M\varphi\| + |\lambda|\|C\varphi\| + \|(K-K_f)\varphi\|)$ in the full problem.
    pub residual: f64,
    /// Relative eigenvalue condition number of the reduced problem (see [`qep`]).
    pub condition: f64,
}

/// Complex modes in a band with their reduced right/left vectors.
#[derive(Debug)]
pub struct ComplexModes {
    /// Modes sorted by frequency.
    pub modes: Vec<ComplexMode>,
    /// Reduced right vectors $x$ (length m), $\varphi = \Phi x$.
    pub right: Vec<Col<c64>>,
    /// Reduced left vectors $y$, normalized $y^H(2\lambda M_r + C_r)x = 1$ when possible.
    pub left: Vec<Col<c64>>,
    /// All eigenvalues of the reduced problem (one per conjugate pair, $\mathrm{Im} \ge 0$), for gap checks.
    pub all_lambda: Vec<c64>,
    /// The projected matrices.
    pub reduced: ReducedSystem,
}

impl ComplexModes {
    /// Full complex shape $\varphi = \Phi x_i$ (length n) of mode `i`.
    pub fn full_shape(&self, basis: MatRef<'_, f64>, i: usize) -> Result<Col<c64>, StabilityError> {
        let x = self.right.get(i).ok_or(StabilityError::Invalid {
            name: "mode index",
            value: format!("{i}"),
            allowed: "< number of modes",
        })?;
        if basis.ncols() != x.nrows() {
            return Err(StabilityError::Dimension {
                what: "basis columns",
                expected: x.nrows(),
                got: basis.ncols(),
            });
        }
        Ok(map_back(basis, x))
    }
}

/// $\Phi x$ for real $\Phi$ and complex $x$.
pub(crate) fn map_back(basis: MatRef<'_, f64>, x: &Col<c64>) -> Col<c64> {
    let xr = Col::from_fn(x.nrows(), |i| x[i].re);
    let xi = Col::from_fn(x.nrows(), |i| x[i].im);
    let pr = basis * &xr;
    let pi = basis * &xi;
    Col::from_fn(basis.nrows(), |i| c64::new(pr[i], pi[i]))
}

/// A band (lo, hi) in Hz must be finite with lo < hi (checked before any projection).
fn check_band(band_hz: (f64, f64)) -> Result<(), StabilityError> {
    if !(band_hz.0.is_finite() && band_hz.1 > band_hz.0) {
        return Err(StabilityError::Invalid {
            name: "band_hz",
            value: format!("{band_hz:?}"),
            allowed: "finite lo < hi",
        });
    }
    Ok(())
}

/// Complex modes of `full` projected onto `basis` (n × m), those with frequency in
/// `band_hz` = (lo, hi) Hz (real eigenvalues are kept when lo ≤ 0), sorted by frequency,
/// each with its residual in the full problem.
pub fn complex_modes(
    full: &QuadraticSystem<'_>,
    basis: MatRef<'_, f64>,
    band_hz: (f64, f64),
    par: Par,
) -> Result<ComplexModes, StabilityError> {
    check_band(band_hz)?;
    let reduced = project_system(full, basis, par)?;
    complex_modes_projected(full, basis, reduced, band_hz, par, &mut |_, _| {})
}

/// As [`complex_modes`], with the projection `reduced` of `full` onto `basis` already at hand
/// (e.g. from a structured projection); `on_shape(i, φ)` sees the full complex shape of each
/// band mode i as it is computed for its residual.
pub fn complex_modes_projected(
    full: &QuadraticSystem<'_>,
    basis: MatRef<'_, f64>,
    reduced: ReducedSystem,
    band_hz: (f64, f64),
    par: Par,
    on_shape: &mut dyn FnMut(usize, &[c64]),
) -> Result<ComplexModes, StabilityError> {
    check_band(band_hz)?;
    let kr = reduced.stiffness();
    let eig = solve_qep_band(reduced.m.as_ref(), reduced.c.as_ref(), kr.as_ref(), band_hz, par)?;
    let all_lambda: Vec<c64> = eig.iter().map(|e| e.lambda).collect();
    let mut picked: Vec<QepEigen> = eig
        .into_iter()
        .filter(|e| {
            let f = e.lambda.im.abs() / (2.0 * PI);
            if e.real {
                band_hz.0 <= 0.0
            } else {
                f >= band_hz.0 && f < band_hz.1
            }
        })
        .collect();
    picked.sort_by(|a, b| {
        a.lambda
            .im
            .total_cmp(&b.lambda.im)
            .then(a.lambda.re.total_cmp(&b.lambda.re))
    });
    let res = full_residuals(full, basis, &picked, par, on_shape);
    let modes = picked
        .iter()
        .zip(&res)
        .map(|(e, &residual)| ComplexMode {
            lambda: e.lambda,
            frequency_hz: e.lambda.im.abs() / (2.0 * PI),
            effective_damping_ratio: effective_damping_ratio(e.lambda),
            unstable: is_unstable(e.lambda),
            real: e.real,
            residual,
            condition: e.condition,
        })
        .collect();
    let (right, left) = picked.into_iter().map(|e| (e.x, e.y)).unzip();
    Ok(ComplexModes {
        modes,
        right,
        left,
        all_lambda,
        reduced,
    })
}

/// Full-problem residuals of $\varphi = \Phi x$, in chunks of 32 modes (bounded memory).
fn full_residuals(
    full: &QuadraticSystem<'_>,
    basis: MatRef<'_, f64>,
    eig: &[QepEigen],
    par: Par,
    on_shape: &mut dyn FnMut(usize, &[c64]),
) -> Vec<f64> {
    let mut out = Vec::with_capacity(eig.len());
    for (chunk_index, chunk) in eig.chunks(32).enumerate() {
        let w = chunk.len();
        let xr = Mat::from_fn(basis.ncols(), 2 * w, |i, j| {
            let x = chunk[j / 2].x[i];
            if j % 2 == 0 {
                x.re
            } else {
                x.im
            }
        });
        let phi = tall::mul(basis, xr.as_ref(), par);
        let apply = |a: &Csc| tall::sparse_mul(a, phi.as_ref(), par);
        let (mp, cp, kp, fp) = (apply(full.m), apply(full.c), apply(full.k), apply(full.kf));
        for (j, e) in chunk.iter().enumerate() {
            let shape: Vec<c64> = (0..phi.nrows())
                .map(|i| c64::new(phi[(i, 2 * j)], phi[(i, 2 * j + 1)]))
                .collect();
            on_shape(chunk_index * 32 + j, &shape);
            let l = e.lambda;
            let l2 = l * l;
            let (mut r2, mut nm, mut nc, mut nk) = (0.0, 0.0, 0.0, 0.0);
            for i in 0..phi.nrows() {
                let m = c64::new(mp[(i, 2 * j)], mp[(i, 2 * j + 1)]);
                let c = c64::new(cp[(i, 2 * j)], cp[(i, 2 * j + 1)]);
                let k = c64::new(
                    kp[(i, 2 * j)] - fp[(i, 2 * j)],
                    kp[(i, 2 * j + 1)] - fp[(i, 2 * j + 1)],
                );
                r2 += (l2 * m + l * c + k).norm_sqr();
                nm += m.norm_sqr();
                nc += c.norm_sqr();
                nk += k.norm_sqr();
            }
            let denom = l.norm_sqr() * nm.sqrt() + l.norm() * nc.sqrt() + nk.sqrt();
            out.push(if denom > 0.0 {
                r2.sqrt() / denom
            } else {
                f64::INFINITY
            });
        }
    }
    out
}

/// Relative size of Re λ, against |λ|, below which a mode counts as neutral rather than
/// unstable: round-off of the dense eigen-solve leaves |Re λ| ≈ 1e-15 |λ| on undamped modes.
pub const NEUTRAL_TOLERANCE: f64 = 1e-9;

/// Re λ > [`NEUTRAL_TOLERANCE`] · |λ|: the mode grows (ζ < −2·1e-9).
pub fn is_unstable(lambda: c64) -> bool {
    lambda.re > NEUTRAL_TOLERANCE * lambda.norm()
}
