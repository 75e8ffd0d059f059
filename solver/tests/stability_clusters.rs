//! Eigenvectors of exactly repeated eigenvalues: copies of one damped mode-coupling oscillator
//! (as the four identical wheels of the track), mixed by an orthogonal change of coordinates so
//! that no copy is aligned with the axes, plus a well separated mode. Every eigentriple must
//! satisfy its equations: right and left residuals within the refinement tolerance,
//! y^H(2λM + C)x = 1, and the vectors of a cluster must span its whole eigenspace.

use faer::linalg::solvers::DenseSolveCore;
use faer::{c64, Col, Mat, MatRef};
use wheelrail_solver::stability::refine::REFINE_RESIDUAL;
use wheelrail_solver::stability::{solve_qep, solve_qep_symmetric};

/// Residual ρ = ‖Q(λ)v‖ / (|λ|²‖Mv‖ + |λ|‖Cv‖ + ‖Kv‖) of `v` for the pencil (m, c, k).
fn residual(m: MatRef<'_, f64>, c: MatRef<'_, f64>, k: MatRef<'_, f64>, l: c64, v: &Col<c64>) -> f64 {
    let times = |a: MatRef<'_, f64>| {
        Col::from_fn(a.nrows(), |i| {
            (0..a.ncols()).map(|j| v[j] * a[(i, j)]).sum::<c64>()
        })
    };
    let (mv, cv, kv) = (times(m), times(c), times(k));
    let r = Col::from_fn(v.nrows(), |i| l * l * mv[i] + l * cv[i] + kv[i]);
    r.norm_l2() / (l.norm_sqr() * mv.norm_l2() + l.norm() * cv.norm_l2() + kv.norm_l2())
}

/// `copies` decoupled Hoffmann oscillators (DOFs 2i, 2i+1) and one extra mode, rotated by an
/// orthogonal matrix: M, C, K (K unsymmetric by the friction term μ k₃).
fn repeated(copies: usize, mu: f64) -> (Mat<f64>, Mat<f64>, Mat<f64>) {
    let n = 2 * copies + 1;
    let (k1, k2, k3) = (4.0e4, 4.6e4, 2.0e3);
    let mut m = Mat::<f64>::zeros(n, n);
    let mut c = Mat::<f64>::zeros(n, n);
    let mut k = Mat::<f64>::zeros(n, n);
    for i in 0..copies {
        let (a, b) = (2 * i, 2 * i + 1);
        m[(a, a)] = 1.0;
        m[(b, b)] = 1.0;
        c[(a, a)] = 0.4;
        c[(b, b)] = 0.4;
        k[(a, a)] = k1 + k3;
        k[(b, b)] = k2 + k3;
        k[(a, b)] = -k3 + mu * k3;
        k[(b, a)] = -k3 - mu * k3;
    }
    let e = n - 1;
    m[(e, e)] = 2.0;
    c[(e, e)] = 1.0;
    k[(e, e)] = 9.0e5;
    // Householder reflection H = I − 2vvᵀ/vᵀv: orthogonal and symmetric, mixes every DOF.
    let v: Vec<f64> = (0..n).map(|i| 1.0 + 0.37 * i as f64).collect();
    let vv: f64 = v.iter().map(|x| x * x).sum();
    let h = Mat::from_fn(n, n, |i, j| f64::from(u8::from(i == j)) - 2.0 * v[i] * v[j] / vv);
    let rot = |a: &Mat<f64>| &h * a * &h;
    (rot(&m), rot(&c), rot(&k))
}

#[test]
fn repeated_modes_have_sound_vectors_spanning_their_eigenspace() {
    for (copies, mu) in [(2usize, 0.1), (4, 0.1), (4, 0.0)] {
        let (m, c, k) = repeated(copies, mu);
        let eig = solve_qep(m.as_ref(), c.as_ref(), k.as_ref()).expect("solves");
        let (mt, ct, kt) = (m.transpose(), c.transpose(), k.transpose());
        for e in &eig {
            let r = residual(m.as_ref(), c.as_ref(), k.as_ref(), e.lambda, &e.x);
            let l = residual(mt, ct, kt, e.lambda.conj(), &e.y);
            assert!(
                r <= REFINE_RESIDUAL,
                "{copies} copies, μ = {mu}: λ = {}: right residual {r:.1e}",
                e.lambda
            );
            assert!(
                l <= REFINE_RESIDUAL,
                "{copies} copies, μ = {mu}: λ = {}: left residual {l:.1e}",
                e.lambda
            );
            let dq = Mat::from_fn(m.nrows(), m.ncols(), |i, j| {
                e.lambda * 2.0 * m[(i, j)] + c64::new(c[(i, j)], 0.0)
            });
            let d: c64 = (0..m.nrows())
                .map(|i| e.y[i].conj() * (0..m.ncols()).map(|j| dq[(i, j)] * e.x[j]).sum::<c64>())
                .sum();
            assert!((d - c64::new(1.0, 0.0)).norm() < 1e-8, "y^H Q' x = {d}");
        }
        // Each oscillator has two modes with Im λ > 0, repeated `copies` times: the vectors
        // of each cluster span a space of dimension `copies`.
        let mut clusters: Vec<Vec<&Col<c64>>> = Vec::new();
        let mut centers: Vec<c64> = Vec::new();
        for e in eig.iter().filter(|e| !e.real) {
            match centers
                .iter()
                .position(|l| (l - e.lambda).norm() < 1e-6 * l.norm())
            {
                Some(i) => clusters[i].push(&e.x),
                None => {
                    centers.push(e.lambda);
                    clusters.push(vec![&e.x]);
                }
            }
        }
        let sizes: Vec<usize> = clusters.iter().map(|c| c.len()).collect();
        assert_eq!(sizes.iter().filter(|&&s| s == copies).count(), 2, "{sizes:?}");
        for cluster in clusters.iter().filter(|c| c.len() == copies) {
            let z = Mat::from_fn(m.nrows(), copies, |i, j| cluster[j][i]);
            let s = z.singular_values().expect("svd");
            let (big, small) = (s[0], s[copies - 1]);
            assert!(
                small > 1e-3 * big,
                "{copies} copies, μ = {mu}: cluster rank-deficient: {s:?}"
            );
        }
    }
}

/// Without friction the problem is symmetric and [`solve_qep_symmetric`] takes the left vectors
/// as conjugates of the right ones. The whole set must expand the resolvent
/// $Q(s)^{-1} = \sum_i x_i y_i^H/(s - \lambda_i)$ over all 2n eigenvalues, whose first two
/// moments are known: $\sum_i x_i y_i^H = 0$ and $\sum_i \lambda_i x_i y_i^H = M^{-1}$. That fails
/// when the left vectors of a cluster of repeated modes are not bi-orthogonal to its right ones.
#[test]
fn symmetric_problems_take_conjugate_left_vectors_that_expand_the_resolvent() {
    let (m, c, k) = repeated(4, 0.0);
    let eig = solve_qep_symmetric(m.as_ref(), c.as_ref(), k.as_ref()).expect("solves");
    let general = solve_qep(m.as_ref(), c.as_ref(), k.as_ref()).expect("solves");
    let n = m.nrows();
    assert_eq!(eig.len(), general.len());
    for (e, g) in eig.iter().zip(&general) {
        assert!(
            (e.lambda - g.lambda).norm() <= 1e-12 * g.lambda.norm(),
            "{} vs {}",
            e.lambda,
            g.lambda
        );
        let r = residual(m.as_ref(), c.as_ref(), k.as_ref(), e.lambda, &e.x);
        let (mt, ct, kt) = (m.transpose(), c.transpose(), k.transpose());
        let l = residual(mt, ct, kt, e.lambda.conj(), &e.y);
        assert!(
            r <= REFINE_RESIDUAL && l <= REFINE_RESIDUAL,
            "λ = {}: residuals {r:.1e}, {l:.1e}",
            e.lambda
        );
    }
    let (mut first, mut second) = (Mat::<c64>::zeros(n, n), Mat::<c64>::zeros(n, n));
    for e in &eig {
        let copies: &[(c64, bool)] = if e.real {
            &[(e.lambda, false)]
        } else {
            &[(e.lambda, false), (e.lambda.conj(), true)]
        };
        for &(l, conj) in copies {
            for i in 0..n {
                for j in 0..n {
                    let (x, y) = (e.x[i], e.y[j].conj());
                    let t = if conj { (x * y).conj() } else { x * y };
                    first[(i, j)] += t;
                    second[(i, j)] += l * t;
                }
            }
        }
    }
    let m_inv = m.partial_piv_lu().inverse();
    let scale = m_inv.norm_l2();
    let err0 = first.norm_l2() / scale;
    let err1 = Mat::from_fn(n, n, |i, j| second[(i, j)] - c64::new(m_inv[(i, j)], 0.0)).norm_l2() / scale;
    assert!(err0 < 1e-9 && err1 < 1e-9, "moment errors {err0:.1e}, {err1:.1e}");
    let (_, _, unsymmetric) = repeated(4, 0.1);
    assert!(
        solve_qep_symmetric(m.as_ref(), c.as_ref(), unsymmetric.as_ref()).is_err(),
        "an unsymmetric stiffness is refused"
    );
}
