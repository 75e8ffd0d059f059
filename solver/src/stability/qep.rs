//! Dense quadratic eigenproblem $(M\lambda^2 + C\lambda + K)x = 0$, $y^H(M\lambda^2 + C\lambda + K) = 0$,
//! with $M$ symmetric positive definite and $C$, $K$ general real (m × m).
//!
//! With $M = LL^\top$, $\tilde C = L^{-1}CL^{-\top}$, $\tilde K = L^{-1}KL^{-\top}$ and the time scale
//! $\omega_0 = (\|\tilde K\|_F/\sqrt m)^{1/2}$ (rad/s), $\lambda = \omega_0\mu$ solves the standard problem
//!
//! $$A = \begin{bmatrix} 0 & I \\ -\tilde K/\omega_0^2 & -\tilde C/\omega_0 \end{bmatrix},\qquad
//! A\begin{bmatrix} z \\ \mu z\end{bmatrix} = \mu \begin{bmatrix} z \\ \mu z\end{bmatrix},$$
//!
//! solved by faer's real Schur-based `evd_real` (iteration: [`evd_params`]) with left and right vectors (not the QZ
//! algorithm, which stalls above m ≈ 520). The left vector of $A$ is $[w_1; w_2]$ with
//! $w_2^H(\mu^2 + \mu\tilde C/\omega_0 + \tilde K/\omega_0^2) = 0$. Back-transformation: $x = L^{-\top}z$,
//! $y = L^{-\top}w_2$. Normalization: $\|x\|_2 = 1$ and $y^H(2\lambda M + C)x = 1$. Condition
//! number (Tisseur 2000, relative, Frobenius norms):
//!
//! $$\kappa(\lambda) = \frac{(|\lambda|^2\|M\| + |\lambda|\|C\| + \|K\|)\,\|x\|\,\|y\|}{|\lambda|\,|y^H(2\lambda M + C)x|}.$$

use super::{refine, StabilityError};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::evd::{evd_real, evd_scratch, ComputeEigenvectors, EvdParams};
use faer::linalg::triangular_solve::solve_upper_triangular_in_place;
use faer::{c64, Col, Mat, MatRef, Par, Side};

/// One eigentriple of the quadratic problem; of a conjugate pair only $\mathrm{Im}\,\lambda > 0$ is kept.
#[derive(Clone, Debug)]
pub struct QepEigen {
    /// Eigenvalue (rad/s).
    pub lambda: c64,
    /// Right vector, $\|x\|_2 = 1$.
    pub x: Col<c64>,
    /// Left vector, $y^H(2\lambda M + C)x = 1$ (unless that product vanishes).
    pub y: Col<c64>,
    /// Real eigenvalue (its own conjugate).
    pub real: bool,
    /// Relative condition number $\kappa(\lambda)$ (∞ at a defective eigenvalue).
    pub condition: f64,
}

fn check(a: MatRef<'_, f64>, m: usize, name: &'static str) -> Result<(), StabilityError> {
    if a.nrows() != m || a.ncols() != m {
        return Err(StabilityError::Dimension {
            what: name,
            expected: m,
            got: a.nrows(),
        });
    }
    if a.col_iter().any(|c| c.iter().any(|v| !v.is_finite())) {
        return Err(StabilityError::NonFinite(name));
    }
    Ok(())
}

/// $\tilde A = L^{-1} A L^{-\top}$.
fn congruence(l: MatRef<'_, f64>, a: MatRef<'_, f64>, par: Par) -> Mat<f64> {
    let mut t = a.to_owned();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(l, t.as_mut(), par);
    let mut tt = t.transpose().to_owned();
    faer::linalg::triangular_solve::solve_lower_triangular_in_place(l, tt.as_mut(), par);
    tt.transpose().to_owned()
}

/// $A v$ for real $A$, complex $v$.
pub(crate) fn real_times(a: MatRef<'_, f64>, v: &Col<c64>) -> Col<c64> {
    let mut out = Col::<c64>::zeros(a.nrows());
    for j in 0..a.ncols() {
        let vj = v[j];
        for i in 0..a.nrows() {
            out[i] += vj * a[(i, j)];
        }
    }
    out
}

/// $u^H v$.
pub(crate) fn dot_h(u: &Col<c64>, v: &Col<c64>) -> c64 {
    let mut s = c64::new(0.0, 0.0);
    for i in 0..u.nrows() {
        s += u[i].conj() * v[i];
    }
    s
}

/// The time-scaled companion matrix $\begin{bmatrix}0 & I\\ -\tilde K/\omega_0^2 & -\tilde C/\omega_0\end{bmatrix}$
/// of the congruent $\tilde K$, $\tilde C$ (N × N) and its $\omega_0 = (\|\tilde K\|_F/\sqrt N)^{1/2}$
/// (1 when that is zero or not finite).
pub(crate) fn scaled_companion(kt: &Mat<f64>, ct: &Mat<f64>) -> (Mat<f64>, f64) {
    let n = kt.nrows();
    let w0 = {
        let f = kt.norm_l2() / (n.max(1) as f64).sqrt();
        if f > 0.0 && f.is_finite() {
            f.sqrt()
        } else {
            1.0
        }
    };
    let a = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => 0.0,
        (true, false) => f64::from(u8::from(j - n == i)),
        (false, true) => -kt[(i - n, j)] / (w0 * w0),
        (false, false) => -ct[(i - n, j - n)] / w0,
    });
    (a, w0)
}

/// Largest matrix whose real Schur form is computed by the unblocked double-shift QR.
pub const UNBLOCKED_SCHUR_MAX: usize = 1600;

/// Eigen-decomposition parameters for a dense matrix of dimension `dim`: up to
/// [`UNBLOCKED_SCHUR_MAX`] the unblocked double-shift QR (LAPACK's `lahqr`), whose work is bounded
/// (it stops with an error after 30·max(10, dim) iterations of O(dim²) each); above, faer's
/// default multishift QR with aggressive early deflation, about 3–4 times faster. On companion
/// matrices of reduced wheel–rail models (dimension ≈ 700) the multishift iteration was seen to
/// stall at isolated parameter points for tens of minutes, which a repeated evaluation inside an
/// FMU or an optimizer cannot afford.
pub fn evd_params(dim: usize) -> EvdParams {
    let mut p = <EvdParams as faer::Auto<f64>>::auto();
    if dim <= UNBLOCKED_SCHUR_MAX {
        p.schur.blocking_threshold = dim + 1;
    }
    p
}

/// All eigentriples of the quadratic problem (see the module docs), the vectors of poor or
/// dependent clusters recomputed ([`super::refine`]).
pub fn solve_qep(
    m: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    k: MatRef<'_, f64>,
) -> Result<Vec<QepEigen>, StabilityError> {
    solve_qep_with(m, c, k, Left::Solve, Refine::All, Par::Seq)
}

/// [`solve_qep`] with the cluster refinement restricted to eigenvalues whose frequency
/// Im λ / 2π lies in `band_hz` (each refined cluster costs a complex LU of the problem's size),
/// the dense eigen-decomposition and products run with `par` (one large solve of a full
/// analysis; the repeated small solves of the reduced model stay sequential and run in parallel
/// with each other instead).
pub fn solve_qep_band(
    m: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    k: MatRef<'_, f64>,
    band_hz: (f64, f64),
    par: Par,
) -> Result<Vec<QepEigen>, StabilityError> {
    solve_qep_with(m, c, k, Left::Solve, Refine::Band(band_hz), par)
}

/// [`solve_qep`] without the cluster refinement, for repeated evaluations (the reduced model's
/// sensitivities): modes in tight clusters, whose vectors it would repair, have their
/// derivatives withheld as near a coalescence anyway, and each refined cluster costs a complex
/// LU of the problem's size (about 0.5 s at 1 000 coordinates).
pub fn solve_qep_unrefined(
    m: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    k: MatRef<'_, f64>,
) -> Result<Vec<QepEigen>, StabilityError> {
    solve_qep_with(m, c, k, Left::Solve, Refine::Nothing, Par::Seq)
}

/// Eigenvalues and right vectors of the quadratic problem, without the left vectors (about 15 %
/// less work) and without the cluster refinement: `y` is zero and `condition` infinite. For
/// sweeps, which track modes by their right vectors and need no sensitivities.
pub fn solve_qep_right(
    m: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    k: MatRef<'_, f64>,
) -> Result<Vec<QepEigen>, StabilityError> {
    solve_qep_with(m, c, k, Left::Skip, Refine::Nothing, Par::Seq)
}

/// [`solve_qep`] for a symmetric problem (M, C and K symmetric, as without friction): its left
/// vectors are the conjugates of the right ones ($y^H Q(\lambda) = (Q(\lambda)\,x)^T$ for
/// $y = \bar x$), so the Schur form's left vectors are not computed (about a quarter of the dense
/// work) and only the right vectors of poor clusters are refined. An unsymmetric problem is
/// refused.
pub fn solve_qep_symmetric(
    m: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    k: MatRef<'_, f64>,
) -> Result<Vec<QepEigen>, StabilityError> {
    for (a, name) in [(m, "M_r"), (c, "C_r"), (k, "K_r")] {
        let asymmetry = (a - a.transpose()).norm_l2();
        if asymmetry > SYMMETRY_TOL * a.norm_l2() {
            return Err(StabilityError::Unsymmetric(name));
        }
    }
    solve_qep_with(m, c, k, Left::Conjugate, Refine::All, Par::Seq)
}

/// Relative asymmetry up to which [`solve_qep_symmetric`] takes a matrix as symmetric.
const SYMMETRY_TOL: f64 = 1e-13;

/// How the left vectors are obtained.
#[derive(Clone, Copy, PartialEq)]
enum Left {
    /// From the Schur form.
    Solve,
    /// As the conjugates of the right vectors (symmetric problems).
    Conjugate,
    /// Not at all (`y` is zero).
    Skip,
}

/// The scaled companion matrix of the quadratic problem (see the module docs), its time scale
/// ω₀ and the Cholesky factor of M; `None` for an empty problem.
struct Companion {
    a: Mat<f64>,
    w0: f64,
    l: faer::linalg::solvers::Llt<f64>,
}

fn companion(
    m: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    k: MatRef<'_, f64>,
    par: Par,
) -> Result<Option<Companion>, StabilityError> {
    let n = m.nrows();
    check(m, n, "M_r")?;
    check(c, n, "C_r")?;
    check(k, n, "K_r")?;
    if n == 0 {
        return Ok(None);
    }
    let ms = Mat::from_fn(n, n, |i, j| 0.5 * (m[(i, j)] + m[(j, i)]));
    let llt = ms
        .llt(Side::Lower)
        .map_err(|_| StabilityError::MassNotPositiveDefinite)?;
    let kt = congruence(llt.L(), k, par);
    let ct = congruence(llt.L(), c, par);
    let (a, w0) = scaled_companion(&kt, &ct);
    Ok(Some(Companion { a, w0, l: llt }))
}

/// The eigenvalues of the quadratic problem alone, of a conjugate pair the member with
/// Im λ > 0 (real ones once each), without any vector: the Schur form without its Schur vectors,
/// about 40 % of the work of [`solve_qep_right`]. For stability maps and threshold scans, which
/// need only the spectrum.
pub fn qep_eigenvalues(
    m: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    k: MatRef<'_, f64>,
) -> Result<Vec<c64>, StabilityError> {
    let Some(Companion { a, w0, .. }) = companion(m, c, k, Par::Seq)? else {
        return Ok(Vec::new());
    };
    let big = a.nrows();
    let (mut sr, mut si) = (
        faer::diag::Diag::<f64>::zeros(big),
        faer::diag::Diag::<f64>::zeros(big),
    );
    let no = ComputeEigenvectors::No;
    let scratch = evd_scratch::<f64>(big, no, no, Par::Seq, evd_params(big).into());
    let mut mem = MemBuffer::try_new(scratch).map_err(|_| StabilityError::NoConvergence)?;
    evd_real(
        a.as_ref(),
        sr.as_mut(),
        si.as_mut(),
        None,
        None,
        Par::Seq,
        MemStack::new(&mut mem),
        evd_params(big).into(),
    )
    .map_err(|_| StabilityError::NoConvergence)?;
    Ok((0..big)
        .filter(|&i| si[i] >= 0.0)
        .map(|i| c64::new(sr[i], si[i]) * w0)
        .collect())
}

/// Which clusters [`refine::refine_poor_vectors`] may recompute.
#[derive(Clone, Copy, PartialEq)]
enum Refine {
    All,
    /// Frequencies Im λ / 2π in this band (Hz).
    Band((f64, f64)),
    Nothing,
}

fn solve_qep_with(
    m: MatRef<'_, f64>,
    c: MatRef<'_, f64>,
    k: MatRef<'_, f64>,
    left_vectors: Left,
    refinement: Refine,
    par: Par,
) -> Result<Vec<QepEigen>, StabilityError> {
    let refinement = if left_vectors == Left::Skip {
        Refine::Nothing
    } else {
        refinement
    };
    let left = left_vectors == Left::Solve;
    let Some(Companion { a, w0, l: llt }) = companion(m, c, k, par)? else {
        return Ok(Vec::new());
    };
    let n = m.nrows();
    let l = llt.L();
    let big = 2 * n;
    let (mut sr, mut si) = (
        faer::diag::Diag::<f64>::zeros(big),
        faer::diag::Diag::<f64>::zeros(big),
    );
    let left_size = if left { big } else { 0 };
    let (mut ul, mut ur) = (
        Mat::<f64>::zeros(left_size, left_size),
        Mat::<f64>::zeros(big, big),
    );
    let scratch = evd_scratch::<f64>(
        big,
        if left {
            ComputeEigenvectors::Yes
        } else {
            ComputeEigenvectors::No
        },
        ComputeEigenvectors::Yes,
        par,
        evd_params(big).into(),
    );
    let mut mem = MemBuffer::try_new(scratch).map_err(|_| StabilityError::NoConvergence)?;
    evd_real(
        a.as_ref(),
        sr.as_mut(),
        si.as_mut(),
        left.then_some(ul.as_mut()),
        Some(ur.as_mut()),
        par,
        MemStack::new(&mut mem),
        evd_params(big).into(),
    )
    .map_err(|_| StabilityError::NoConvergence)?;
    // One entry per eigenvalue (Im λ > 0 member of a pair): μ, its columns in faer's real form,
    // whether it is real, whether the stored member is the conjugate.
    let mut picked = Vec::with_capacity(n + 1);
    let mut i = 0;
    while i < big {
        let real = si[i] == 0.0;
        let flip = !real && si[i] < 0.0;
        let mu = c64::new(sr[i], if real { 0.0 } else { si[i] });
        picked.push((
            if flip { mu.conj() } else { mu },
            i,
            (!real).then_some(i + 1),
            real,
            flip,
        ));
        i += if real { 1 } else { 2 };
    }
    let count = picked.len();
    let vec_of = |u: &Mat<f64>, row: usize, (re_col, im_col, flip): (usize, Option<usize>, bool)| {
        let v = c64::new(u[(row, re_col)], im_col.map_or(0.0, |ic| u[(row, ic)]));
        if flip {
            v.conj()
        } else {
            v
        }
    };
    // Right and left vectors of the quadratic problem in the congruent coordinates, as
    // interleaved real and imaginary columns, back-transformed together: x = L^{-T} z, y = L^{-T} w₂.
    let mut xs = Mat::<f64>::zeros(n, 2 * count);
    let mut ys = Mat::<f64>::zeros(n, 2 * count);
    for (j, &(mu, re_col, im_col, _, flip)) in picked.iter().enumerate() {
        let cols = (re_col, im_col, flip);
        for r in 0..n {
            let z = if mu.norm() <= 1.0 {
                vec_of(&ur, r, cols)
            } else {
                vec_of(&ur, n + r, cols) / mu
            };
            (xs[(r, 2 * j)], xs[(r, 2 * j + 1)]) = (z.re, z.im);
            if left {
                let w = vec_of(&ul, n + r, cols);
                (ys[(r, 2 * j)], ys[(r, 2 * j + 1)]) = (w.re, w.im);
            }
        }
    }
    drop((ul, ur));
    solve_upper_triangular_in_place(l.transpose(), xs.as_mut(), par);
    if left {
        solve_upper_triangular_in_place(l.transpose(), ys.as_mut(), par);
    }
    if left_vectors == Left::Conjugate {
        ys = Mat::from_fn(
            n,
            2 * count,
            |r, j| if j % 2 == 0 { xs[(r, j)] } else { -xs[(r, j)] },
        );
    }
    let column = |a: &Mat<f64>, j: usize| Col::from_fn(n, |r| c64::new(a[(r, 2 * j)], a[(r, 2 * j + 1)]));
    for j in 0..count {
        let xn = column(&xs, j).norm_l2();
        if xn > 0.0 {
            for r in 0..n {
                xs[(r, 2 * j)] /= xn;
                xs[(r, 2 * j + 1)] /= xn;
            }
        }
    }
    let product = |a: MatRef<'_, f64>| {
        let mut out = Mat::<f64>::zeros(n, 2 * count);
        faer::linalg::matmul::matmul(out.as_mut(), faer::Accum::Replace, a, xs.as_ref(), 1.0, par);
        out
    };
    // y^H(2λM + C)x needs MX and CX only when there are left vectors.
    let (mx, cx) = if left_vectors != Left::Skip {
        (product(m), product(c))
    } else {
        (Mat::zeros(n, 2 * count), Mat::zeros(n, 2 * count))
    };
    let kx = if refinement == Refine::Nothing {
        Mat::zeros(0, 0)
    } else {
        product(k)
    };
    let (nm, nc, nk) = (m.norm_l2(), c.norm_l2(), k.norm_l2());
    let mut out = Vec::with_capacity(count);
    let mut rho = Vec::with_capacity(count);
    for (j, &(mu, _, _, real, _)) in picked.iter().enumerate() {
        let lambda = mu * w0;
        let x = column(&xs, j);
        let y = column(&ys, j);
        // y^H (2λM + C) x
        let d: c64 = (0..n)
            .map(|r| {
                let dq = c64::new(mx[(r, 2 * j)], mx[(r, 2 * j + 1)]) * (lambda * 2.0)
                    + c64::new(cx[(r, 2 * j)], cx[(r, 2 * j + 1)]);
                y[r].conj() * dq
            })
            .sum();
        if refinement != Refine::Nothing {
            rho.push(residual(lambda, j, (&mx, &cx, &kx)));
        }
        let scale = lambda.norm_sqr() * nm + lambda.norm() * nc + nk;
        let denom = lambda.norm() * d.norm();
        let condition = if denom > 0.0 {
            scale * x.norm_l2() * y.norm_l2() / denom
        } else {
            f64::INFINITY
        };
        let y = if d.norm() > f64::MIN_POSITIVE * 1e10 {
            &y * faer::Scale(d.conj().inv())
        } else {
            y
        };
        out.push(QepEigen {
            lambda,
            x,
            y,
            real,
            condition,
        });
    }
    if refinement != Refine::Nothing {
        let relevant = |l: c64| match refinement {
            Refine::Band((lo, hi)) => {
                let f = l.im / (2.0 * std::f64::consts::PI);
                f >= lo && f <= hi
            }
            _ => true,
        };
        let changed = refine::refine_poor_vectors(
            refine::Pencil { m, c, k },
            &mut out,
            &rho,
            &relevant,
            left_vectors == Left::Conjugate,
        );
        if left_vectors == Left::Conjugate {
            super::symmetric::conjugate_left_vectors(&mut out, &changed, (m, c, k));
        }
    }
    Ok(out)
}

/// ρ = ‖(λ²M + λC + K)x‖ / (|λ|²‖Mx‖ + |λ|‖Cx‖ + ‖Kx‖) of vector `j`, from the products MX, CX, KX
/// of the interleaved real and imaginary columns.
fn residual(lambda: c64, j: usize, (mx, cx, kx): (&Mat<f64>, &Mat<f64>, &Mat<f64>)) -> f64 {
    let at = |a: &Mat<f64>, r: usize| c64::new(a[(r, 2 * j)], a[(r, 2 * j + 1)]);
    let (mut res, mut sm, mut sc, mut sk) = (0.0, 0.0, 0.0, 0.0);
    for r in 0..mx.nrows() {
        let (m, c, k) = (at(mx, r), at(cx, r), at(kx, r));
        res += (lambda * lambda * m + lambda * c + k).norm_sqr();
        sm += m.norm_sqr();
        sc += c.norm_sqr();
        sk += k.norm_sqr();
    }
    let scale = lambda.norm_sqr() * sm.sqrt() + lambda.norm() * sc.sqrt() + sk.sqrt();
    if scale > 0.0 {
        res.sqrt() / scale
    } else {
        0.0
    }
}
