//! Dense reference solver for $K\varphi = \omega^2 M\varphi$ (tests, small problems).
//!
//! With $M = LL^\top$: $L^{-1} K L^{-\top} u = \omega^2 u$, $\varphi = L^{-\top} u$, so that
//! $\Phi^\top M \Phi = I$. Cost $O(n^3)$.

use super::{Csc, ModalError};
use faer::linalg::triangular_solve::{solve_lower_triangular_in_place, solve_upper_triangular_in_place};
use faer::{Mat, Par, Side};

/// Dense matrix of a sparse one.
pub fn to_dense(a: &Csc) -> Mat<f64> {
    a.as_ref().to_dense()
}

/// All eigenpairs of the symmetric pencil $(K, M)$, eigenvalues ascending (rad²/s²),
/// vectors $M$-orthonormal.
pub fn dense_generalized_symmetric(k: &Csc, m: &Csc) -> Result<(Vec<f64>, Mat<f64>), ModalError> {
    let n = k.nrows();
    super::check_matrix(k, n, "K")?;
    super::check_matrix(m, n, "M")?;
    let md = to_dense(m);
    let kd = to_dense(k);
    let llt = md
        .llt(Side::Lower)
        .map_err(|_| ModalError::MassNotPositiveDefinite)?;
    let l = llt.L();
    // A = L⁻¹ K L⁻ᵀ
    let mut a = kd;
    solve_lower_triangular_in_place(l, a.as_mut(), Par::Seq);
    let mut at = a.transpose().to_owned();
    solve_lower_triangular_in_place(l, at.as_mut(), Par::Seq);
    let a = Mat::from_fn(n, n, |i, j| 0.5 * (at[(i, j)] + at[(j, i)]));
    let e = a
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| ModalError::DenseNoConvergence)?;
    let vals = (0..n).map(|i| e.S()[i]).collect();
    let mut phi = e.U().to_owned();
    solve_upper_triangular_in_place(l.transpose(), phi.as_mut(), Par::Seq);
    Ok((vals, phi))
}
