//! Eigen-decomposition of the state matrix $A = \begin{bmatrix}0 & I\\ -M^{-1}K & -M^{-1}C\end{bmatrix}$
//! of the reduced dynamics, computed where it is well conditioned and returned in the state
//! coordinates $x = [q; \dot q]$.
//!
//! With $M = LL^\top$ and $x = S y$, $S = \operatorname{diag}(L^{-\top}, \omega_0 L^{-\top})$,
//!
//! $$\tilde A = S^{-1} A S / \omega_0 = \begin{bmatrix}0 & I\\ -\tilde K/\omega_0^2 & -\tilde C/\omega_0\end{bmatrix},
//! \qquad \tilde K = L^\top M^{-1}K L^{-\top} = L^{-1} K L^{-\top},$$
//!
//! (likewise $\tilde C$), $\omega_0 = (\|\tilde K\|_F/\sqrt N)^{1/2}$: the blocks are of order one
//! and the frictionless part of $\tilde K$ is symmetric (`stability::qep` solves the same
//! matrix). The plain $M^{-1}K$ of a basis that is not $M$-orthonormal (static corrections) is
//! far from normal; on it faer's multishift QR stalled at a point of the short-track model where
//! this form did not. It stalled on this form too at another point, so the Schur form is computed
//! with the iteration of [`evd_params`] (bounded work up to dimension 1 600).
//! Right vectors: $v = S\tilde v$; left vectors ($w^H A = \lambda w^H$): $w = S^{-\top}\tilde w$;
//! eigenvalues $\lambda = \omega_0\tilde\lambda$ (rad/s).

use super::ReducedError;
use crate::stability::{evd_params, qep::scaled_companion};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{evd_real, evd_scratch, ComputeEigenvectors};
use faer::linalg::triangular_solve::{solve_lower_triangular_in_place, solve_upper_triangular_in_place};
use faer::{Mat, MatRef, Par};
use num_complex::Complex64;

/// Eigenvalues and vectors of A (all 2N).
pub(crate) struct StateEigen {
    /// λ (rad/s); a conjugate pair occupies two adjacent entries.
    pub values: Vec<Complex64>,
    /// Right vectors as columns (2N × 2N), in the state coordinates.
    pub right: Mat<Complex64>,
    /// Left vectors ($w^H A = \lambda w^H$), when asked for.
    pub left: Option<Mat<Complex64>>,
}

/// Eigen-decomposition of the state matrix `a` (2N × 2N, of the companion form above) with
/// `mass_factor` the lower Cholesky factor L of the reduced mass.
pub(crate) fn state_eigen(
    a: MatRef<'_, f64>,
    mass_factor: MatRef<'_, f64>,
    want_left: bool,
) -> Result<StateEigen, ReducedError> {
    let ns = a.nrows();
    let n = ns / 2;
    if (0..ns).any(|j| (0..ns).any(|i| !a[(i, j)].is_finite())) {
        return Err(ReducedError::Eigen("state matrix has non-finite entries".into()));
    }
    let l = mass_factor;
    // L^T B L^{-T} for B = −(bottom block): X = B L^{-T} from L Xᵀ = Bᵀ, then Lᵀ X.
    let congruent = |col0: usize| -> Mat<f64> {
        let mut xt = Mat::from_fn(n, n, |i, j| -a[(n + j, col0 + i)]);
        solve_lower_triangular_in_place(l, xt.as_mut(), Par::Seq);
        let x = xt.transpose().to_owned();
        super::dense::mul(l.transpose(), x.as_ref())
    };
    let kt = congruent(0);
    let ct = congruent(n);
    let (scaled, w0) = scaled_companion(&kt, &ct);
    let (mut sr, mut si) = (
        faer::diag::Diag::<f64>::zeros(ns),
        faer::diag::Diag::<f64>::zeros(ns),
    );
    let mut ur = Mat::<f64>::zeros(ns, ns);
    let mut ul = Mat::<f64>::zeros(if want_left { ns } else { 0 }, if want_left { ns } else { 0 });
    let yes = ComputeEigenvectors::Yes;
    let left_flag = if want_left { yes } else { ComputeEigenvectors::No };
    let scratch = evd_scratch::<f64>(ns, left_flag, yes, Par::Seq, evd_params(ns).into());
    let mut buf = MemBuffer::try_new(scratch)
        .map_err(|_| ReducedError::Eigen("out of memory for the eigen-solve".into()))?;
    evd_real(
        scaled.as_ref(),
        sr.as_mut(),
        si.as_mut(),
        if want_left { Some(ul.as_mut()) } else { None },
        Some(ur.as_mut()),
        Par::Seq,
        MemStack::new(&mut buf),
        evd_params(ns).into(),
    )
    .map_err(|e| ReducedError::Eigen(format!("{e:?}")))?;
    // Back to the state coordinates (real linear maps, applied to the real Schur-form columns).
    for half in [0, n] {
        let mut block = ur.as_mut().subrows_mut(half, n);
        solve_upper_triangular_in_place(l.transpose(), block.as_mut(), Par::Seq);
        if half == n {
            for j in 0..ns {
                for i in 0..n {
                    block[(i, j)] *= w0;
                }
            }
        }
    }
    let left = want_left.then(|| {
        let mut w = Mat::<f64>::zeros(ns, ns);
        for half in [0, n] {
            let lw = super::dense::mul(l, ul.as_ref().subrows(half, n));
            let s = if half == n { 1.0 / w0 } else { 1.0 };
            w.as_mut().subrows_mut(half, n).copy_from(&lw * faer::Scale(s));
        }
        complex_columns(&w, &si)
    });
    let values = (0..ns).map(|j| Complex64::new(sr[j] * w0, si[j] * w0)).collect();
    Ok(StateEigen {
        values,
        right: complex_columns(&ur, &si),
        left,
    })
}

/// The complex vectors of faer's real form: for a pair at (j, j+1) the vector of eigenvalue j
/// is `u[:, j] + i·u[:, j+1]` and that of j+1 its conjugate.
fn complex_columns(u: &Mat<f64>, si: &faer::diag::Diag<f64>) -> Mat<Complex64> {
    let ns = u.nrows();
    let mut out = Mat::<Complex64>::zeros(ns, ns);
    let mut j = 0;
    while j < ns {
        if si[j] == 0.0 || j + 1 == ns {
            for i in 0..ns {
                out[(i, j)] = Complex64::new(u[(i, j)], 0.0);
            }
            j += 1;
        } else {
            for i in 0..ns {
                out[(i, j)] = Complex64::new(u[(i, j)], u[(i, j + 1)]);
                out[(i, j + 1)] = Complex64::new(u[(i, j)], -u[(i, j + 1)]);
            }
            j += 2;
        }
    }
    out
}

/// Lower Cholesky factor of the symmetric part of `m` (the reduced mass), single-threaded: the
/// high-level `Mat::llt` runs on faer's global parallelism, whose thread pool would outlive an FMU
/// instance and keep its library from being unloaded.
pub(crate) fn mass_factor(m: MatRef<'_, f64>) -> Result<Mat<f64>, ReducedError> {
    use faer::linalg::cholesky::llt::factor::{
        cholesky_in_place, cholesky_in_place_scratch, LltRegularization,
    };
    let n = m.nrows();
    let mut l = Mat::from_fn(n, n, |i, j| {
        if i >= j {
            0.5 * (m[(i, j)] + m[(j, i)])
        } else {
            0.0
        }
    });
    let scratch = cholesky_in_place_scratch::<f64>(n, Par::Seq, Default::default());
    let mut buf = MemBuffer::try_new(scratch)
        .map_err(|_| ReducedError::Eigen("out of memory for the mass factor".into()))?;
    cholesky_in_place(
        l.as_mut(),
        LltRegularization::default(),
        Par::Seq,
        MemStack::new(&mut buf),
        Default::default(),
    )
    .map_err(|_| ReducedError::SingularMass)?;
    // Only the lower triangle holds L.
    for j in 1..n {
        for i in 0..j {
            l[(i, j)] = 0.0;
        }
    }
    Ok(l)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two masses, unsymmetric K (a follower-force term) and damping: residuals of right and left
    /// vectors of A in the state coordinates, and eigenvalues against faer's on A itself.
    #[test]
    fn right_and_left_vectors_of_the_state_matrix() {
        let m = [[2.0, 0.3], [0.3, 1.0]];
        let k = [[900.0, -200.0], [50.0, 400.0]];
        let c = [[0.4, 0.1], [0.1, 0.2]];
        let mm = Mat::from_fn(2, 2, |i, j| m[i][j]);
        let lu = super::super::dense::Lu::new(mm.as_ref()).unwrap();
        let mk = lu.solve(Mat::from_fn(2, 2, |i, j| k[i][j]).as_ref());
        let mc = lu.solve(Mat::from_fn(2, 2, |i, j| c[i][j]).as_ref());
        let a = Mat::from_fn(4, 4, |i, j| match (i < 2, j < 2) {
            (true, true) => 0.0,
            (true, false) => f64::from(u8::from(j - 2 == i)),
            (false, true) => -mk[(i - 2, j)],
            (false, false) => -mc[(i - 2, j - 2)],
        });
        let l = mass_factor(mm.as_ref()).unwrap();
        let e = state_eigen(a.as_ref(), l.as_ref(), true).unwrap();
        let left = e.left.as_ref().unwrap();
        for (k, lam) in e.values.iter().enumerate() {
            let (mut rr, mut rl, mut nv, mut nw) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
            for i in 0..4 {
                let mut av = Complex64::new(0.0, 0.0);
                let mut wa = Complex64::new(0.0, 0.0);
                for j in 0..4 {
                    av += a[(i, j)] * e.right[(j, k)];
                    wa += left[(j, k)].conj() * a[(j, i)];
                }
                rr = rr.max((av - lam * e.right[(i, k)]).norm());
                rl = rl.max((wa - lam * left[(i, k)].conj()).norm());
                nv = nv.max(e.right[(i, k)].norm());
                nw = nw.max(left[(i, k)].norm());
            }
            assert!(rr < 1e-10 * lam.norm() * nv, "right residual {rr} at {lam}");
            assert!(rl < 1e-10 * lam.norm() * nw, "left residual {rl} at {lam}");
        }
        let direct = a.eigen().unwrap();
        for i in 0..4 {
            let d = direct.S()[i];
            let near = e
                .values
                .iter()
                .map(|v| (v - d).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(near < 1e-10 * d.norm(), "{d} not found in {:?}", e.values);
        }
    }
}
