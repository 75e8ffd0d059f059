//! Left vectors of a symmetric quadratic problem (M, C and K symmetric: no friction) from its
//! right vectors.
//!
//! For symmetric matrices $y^H Q(\lambda) = (Q(\lambda)\,x)^T$ with $y = \bar x$, so the left
//! vector of each eigenvalue is the conjugate of its right vector. Conjugating the computed
//! right vectors, however, also conjugates their errors: inside a group of nearly equal
//! eigenvalues (the same mode of four identical wheels, 1e-6 apart) each computed vector is mixed
//! with its neighbours' by about ε/gap, and the conjugates are then not bi-orthogonal to the
//! right vectors to that order. Every group of eigenvalues closer than [`GROUP_GAP`] (a chain,
//! relative to |λ|) is therefore made bi-orthogonal in the relation of the quadratic problem,
//! $y_p^H((\lambda_p + \lambda_q)M + C)x_q = \delta_{pq}$, which exact eigenvectors of distinct
//! eigenvalues satisfy, and which scales each y as [`super::QepEigen`] states.

use super::refine::times_many;
use super::QepEigen;
use faer::linalg::solvers::DenseSolveCore;
use faer::{c64, Col, Mat, MatRef};

/// Relative distance of neighbouring eigenvalues below which they are bi-orthogonalized together.
/// Farther apart, the mixing of computed vectors (ε‖A‖/gap) is below 1e-11.
const GROUP_GAP: f64 = 1e-4;

/// Sets every left vector of `eig` that needs it (members of groups, and the vectors in
/// `changed`, whose right vector was replaced) to the bi-orthogonalized conjugate of the right
/// vectors, and recomputes their condition numbers. The others already hold $\bar x$ scaled.
pub(crate) fn conjugate_left_vectors(
    eig: &mut [QepEigen],
    changed: &[usize],
    (m, c, k): (MatRef<'_, f64>, MatRef<'_, f64>, MatRef<'_, f64>),
) {
    let mut order: Vec<usize> = (0..eig.len()).collect();
    order.sort_by(|&p, &q| {
        let (a, b) = (eig[p].lambda, eig[q].lambda);
        a.im.total_cmp(&b.im).then(a.re.total_cmp(&b.re))
    });
    let norms = (m.norm_l2(), c.norm_l2(), k.norm_l2());
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() {
            let (a, b) = (eig[order[end - 1]].lambda, eig[order[end]].lambda);
            if (b - a).norm() > GROUP_GAP * b.norm() {
                break;
            }
            end += 1;
        }
        let group = &order[start..end];
        if group.len() > 1 || changed.contains(&group[0]) {
            biorthogonal_conjugates(eig, group, (m, c), norms);
        }
        start = end;
    }
}

/// $Y = \bar X G^{-H}$ with $G_{pq} = x_p^T((\lambda_p + \lambda_q)M + C)x_q$ for one group.
fn biorthogonal_conjugates(
    eig: &mut [QepEigen],
    group: &[usize],
    (m, c): (MatRef<'_, f64>, MatRef<'_, f64>),
    (nm, nc, nk): (f64, f64, f64),
) {
    let n = m.nrows();
    let x = Mat::<c64>::from_fn(n, group.len(), |r, j| eig[group[j]].x[r]);
    let (mx, cx) = (times_many(m, x.as_ref()), times_many(c, x.as_ref()));
    let gram = Mat::<c64>::from_fn(group.len(), group.len(), |p, q| {
        let sum = eig[group[p]].lambda + eig[group[q]].lambda;
        (0..n).map(|r| x[(r, p)] * (mx[(r, q)] * sum + cx[(r, q)])).sum()
    });
    // Columns of Ȳ G^{-H}: y_q = Σ_p x̄_p (G^{-1})_{qp}^*; G is complex symmetric, G^{-H} = conj(G^{-1}).
    let inverse = gram.partial_piv_lu().inverse();
    if !inverse.norm_l2().is_finite() {
        return;
    }
    for (q, &i) in group.iter().enumerate() {
        let y = Col::<c64>::from_fn(n, |r| {
            (0..group.len())
                .map(|p| x[(r, p)].conj() * inverse[(q, p)].conj())
                .sum()
        });
        let e = &mut eig[i];
        e.y = y;
        let l = e.lambda;
        let scale = l.norm_sqr() * nm + l.norm() * nc + nk;
        e.condition = scale * e.x.norm_l2() * e.y.norm_l2() / l.norm().max(f64::MIN_POSITIVE);
    }
}
