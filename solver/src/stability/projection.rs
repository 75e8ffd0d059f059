//! Galerkin projection $A_r = \Phi^\top A \Phi$ of sparse matrices onto a dense real basis
//! $\Phi$ (n × m): one sparse × dense product ($A\Phi$, n × m) then one dense product.

use super::{QuadraticSystem, StabilityError};
use crate::modal::{tall, Csc};
use faer::{Mat, MatRef, Par};

/// The projected system $(M_r, C_r, K_r, K_{f,r})$ (m × m, SI units).
#[derive(Clone, Debug)]
pub struct ReducedSystem {
    /// $\Phi^\top M \Phi$.
    pub m: Mat<f64>,
    /// $\Phi^\top C \Phi$.
    pub c: Mat<f64>,
    /// $\Phi^\top K \Phi$.
    pub k: Mat<f64>,
    /// $\Phi^\top K_f \Phi$.
    pub kf: Mat<f64>,
}

impl ReducedSystem {
    /// Total reduced stiffness $K_r - K_{f,r}$.
    pub fn stiffness(&self) -> Mat<f64> {
        &self.k - &self.kf
    }
}

/// $\Phi^\top A \Phi$.
pub fn project(a: &Csc, basis: MatRef<'_, f64>, par: Par) -> Result<Mat<f64>, StabilityError> {
    let n = basis.nrows();
    if a.nrows() != n || a.ncols() != n {
        return Err(StabilityError::Dimension {
            what: "sparse matrix vs basis rows",
            expected: n,
            got: a.nrows(),
        });
    }
    if a.val().iter().any(|v| !v.is_finite()) {
        return Err(StabilityError::NonFinite("sparse matrix"));
    }
    let ap = tall::sparse_mul(a, basis, par);
    let out = tall::tn(basis, ap.as_ref(), par);
    Ok(out)
}

/// Projects all four matrices of `sys`.
pub fn project_system(
    sys: &QuadraticSystem<'_>,
    basis: MatRef<'_, f64>,
    par: Par,
) -> Result<ReducedSystem, StabilityError> {
    if basis.ncols() == 0 {
        return Err(StabilityError::Invalid {
            name: "basis",
            value: "0 columns".into(),
            allowed: ">= 1 column",
        });
    }
    if basis.col_iter().any(|c| c.iter().any(|v| !v.is_finite())) {
        return Err(StabilityError::NonFinite("basis"));
    }
    Ok(ReducedSystem {
        m: project(sys.m, basis, par)?,
        c: project(sys.c, basis, par)?,
        k: project(sys.k, basis, par)?,
        kf: project(sys.kf, basis, par)?,
    })
}
