//! First-order eigenvalue sensitivity of $(M\lambda^2 + C\lambda + K)x = 0$ for a simple eigenvalue
//! with right $x$ and left $y$ vectors:
//!
//! $$\frac{d\lambda}{dp} = -\frac{y^H(\lambda^2 \partial_p M + \lambda\,\partial_p C + \partial_p K)x}{y^H(2\lambda M + C)x},\qquad
//! \frac{d\zeta}{dp} = -2\,\frac{\dot{\mathrm{Re}}\,|\mathrm{Im}| - \mathrm{Re}\,\dot{|\mathrm{Im}|}}{\mathrm{Im}^2}.$$
//!
//! Here $K$ is the total stiffness (for the friction system $\partial_p(K - K_f)$). The derivative
//! is unbounded at a coalescence (defective double eigenvalue, the flutter threshold):
//! when the condition number exceeds `max_condition` or another eigenvalue lies within
//! `coalescence_rel_gap`·|λ|, [`Sensitivity::NearCoalescence`] is returned instead of a number.
//! Units: $d\lambda/dp$ in rad/s per unit of $p$.

use super::qep::{dot_h, real_times, QepEigen};
use crate::modal::Csc;
use faer::{c64, Col, MatRef};

/// Thresholds of the near-coalescence test.
#[derive(Clone, Copy, Debug)]
pub struct SensitivityOptions {
    /// Largest trusted condition number κ(λ). Default 1e6.
    pub max_condition: f64,
    /// Relative distance |λ_j − λ|/|λ| below which eigenvalues count as coalescing. Default 1e-4.
    pub coalescence_rel_gap: f64,
}

impl Default for SensitivityOptions {
    fn default() -> Self {
        Self {
            max_condition: 1e6,
            coalescence_rel_gap: 1e-4,
        }
    }
}

/// Result of a sensitivity evaluation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sensitivity {
    /// A simple, well-conditioned eigenvalue.
    Simple {
        /// $d\lambda/dp$.
        dlambda: c64,
        /// $d\zeta/dp$.
        dzeta: f64,
    },
    /// Near a coalescence: the derivative is not to be trusted.
    NearCoalescence {
        /// Condition number κ(λ).
        condition: f64,
        /// Relative distance to the nearest other eigenvalue (or its conjugate).
        rel_gap: f64,
    },
}

/// Dense parameter derivatives of the reduced matrices (None = zero).
#[derive(Clone, Copy, Debug, Default)]
pub struct DenseDerivative<'a> {
    /// $\partial M/\partial p$.
    pub dm: Option<MatRef<'a, f64>>,
    /// $\partial C/\partial p$.
    pub dc: Option<MatRef<'a, f64>>,
    /// $\partial K/\partial p$ (total stiffness).
    pub dk: Option<MatRef<'a, f64>>,
}

/// Sparse parameter derivatives of the full matrices (None = zero).
#[derive(Clone, Copy, Debug, Default)]
pub struct SparseDerivative<'a> {
    /// $\partial M/\partial p$.
    pub dm: Option<&'a Csc>,
    /// $\partial C/\partial p$.
    pub dc: Option<&'a Csc>,
    /// $\partial K/\partial p$ (total stiffness).
    pub dk: Option<&'a Csc>,
}

/// $d\zeta/dp$ from $\lambda$ and $d\lambda/dp$.
pub fn damping_ratio_derivative(lambda: c64, dlambda: c64) -> f64 {
    let im = lambda.im;
    if im == 0.0 {
        return f64::NAN;
    }
    let d_abs_im = im.signum() * dlambda.im;
    -2.0 * (dlambda.re * im.abs() - lambda.re * d_abs_im) / (im * im)
}

pub(crate) fn classify(
    lambda: c64,
    num: c64,
    den: c64,
    condition: f64,
    all: &[c64],
    opts: &SensitivityOptions,
) -> Sensitivity {
    let scale = lambda.norm().max(f64::MIN_POSITIVE);
    let rel_gap = all
        .iter()
        .flat_map(|&l| [l, l.conj()])
        .map(|l| (l - lambda).norm() / scale)
        .filter(|&g| g > 0.0)
        .fold(f64::INFINITY, f64::min);
    let self_conj_gap = if lambda.im != 0.0 {
        2.0 * lambda.im.abs() / scale
    } else {
        f64::INFINITY
    };
    let rel_gap = rel_gap.min(self_conj_gap);
    let trusted = condition.is_finite() && condition <= opts.max_condition;
    if !trusted || rel_gap < opts.coalescence_rel_gap || den.norm() == 0.0 {
        return Sensitivity::NearCoalescence { condition, rel_gap };
    }
    let dlambda = -num / den;
    Sensitivity::Simple {
        dlambda,
        dzeta: damping_ratio_derivative(lambda, dlambda),
    }
}

/// Sensitivity of a reduced eigentriple `e` of $(M, C, K)$ (dense, m × m); `all` holds
/// the other eigenvalues for the gap test.
pub fn sensitivity_dense(
    e: &QepEigen,
    all: &[c64],
    m: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    d: &DenseDerivative<'_>,
    opts: &SensitivityOptions,
) -> Sensitivity {
    let l = e.lambda;
    let mut q = Col::<c64>::zeros(e.x.nrows());
    for (a, w) in [(d.dm, l * l), (d.dc, l), (d.dk, c64::new(1.0, 0.0))] {
        if let Some(a) = a {
            q += real_times(a, &e.x) * faer::Scale(w);
        }
    }
    let den = dot_h(
        &e.y,
        &(real_times(m, &e.x) * faer::Scale(l * 2.0) + real_times(c, &e.x)),
    );
    classify(l, dot_h(&e.y, &q), den, e.condition, all, opts)
}

/// $A v$ for sparse real $A$ and complex $v$.
fn sparse_times(a: &Csc, v: &Col<c64>) -> Col<c64> {
    let mut out = Col::<c64>::zeros(a.nrows());
    let s = a.symbolic();
    for j in 0..a.ncols() {
        let vj = v[j];
        for (&i, &x) in s.row_idx_of_col_raw(j).iter().zip(a.val_of_col(j)) {
            out[i] += vj * x;
        }
    }
    out
}

/// Sensitivity in the full problem from full right/left vectors $\varphi = \Phi x$,
/// $\psi = \Phi y$ (length n) and sparse derivatives.
#[allow(clippy::too_many_arguments)]
pub fn sensitivity_sparse(
    lambda: c64,
    phi: &Col<c64>,
    psi: &Col<c64>,
    condition: f64,
    all: &[c64],
    m: &Csc,
    c: &Csc,
    d: &SparseDerivative<'_>,
    opts: &SensitivityOptions,
) -> Sensitivity {
    let l = lambda;
    let mut q = Col::<c64>::zeros(phi.nrows());
    for (a, w) in [(d.dm, l * l), (d.dc, l), (d.dk, c64::new(1.0, 0.0))] {
        if let Some(a) = a {
            q += sparse_times(a, phi) * faer::Scale(w);
        }
    }
    let den = dot_h(
        psi,
        &(sparse_times(m, phi) * faer::Scale(l * 2.0) + sparse_times(c, phi)),
    );
    classify(l, dot_h(psi, &q), den, condition, all, opts)
}
