//! Eigenvectors of tight clusters, recomputed by subspace inverse iteration and Rayleigh–Ritz.
//!
//! Back-substitution in the Schur form gives each eigenvalue's vector on its own. Inside a cluster
//! of (nearly) repeated eigenvalues — the same rigid mode of four identical wheels, the two
//! directions of an axisymmetric wheel's mode — the triangular systems are nearly singular and
//! the vectors can come out wrong although the eigenvalues are right: on the default model two of
//! the four wheels' 42.6 Hz hub modes had relative residuals of 0.37 in the projected problem
//! itself. A vector whose residual
//!
//! $$\rho = \frac{\|(\lambda^2 M + \lambda C + K)x\|}{|\lambda|^2\|Mx\| + |\lambda|\|Cx\| + \|Kx\|}$$
//!
//! exceeds [`REFINE_RESIDUAL`], or whose cluster's vectors are nearly dependent (they then miss
//! part of the eigenspace), is recomputed with the others of its cluster (eigenvalues within
//! [`CLUSTER_GAP`] of it, relative): the cluster's vectors $Z$ are mapped by
//! $Z \leftarrow Q(\sigma)^{-1}Q'(\sigma)Z$ and orthonormalized three times, with $Q(\lambda) =
//! \lambda^2M + \lambda C + K$, $Q' = 2\lambda M + C$ and σ a hair off the cluster; the small
//! problem $Z^H Q(\lambda) Z s = 0$ then gives the cluster's eigenvalues and vectors $x = Zs$.
//! Left vectors are the right vectors of the transposed problem at $\bar\lambda$, treated the
//! same way, and the left and right vectors of a cluster are made bi-orthogonal. A refined vector
//! replaces the old one if its residual is smaller (or, for dependent vectors, within tolerance).

use faer::linalg::solvers::{DenseSolveCore, Solve};
use faer::{c64, Col, Mat, MatRef};

/// Residual above which a vector is recomputed (sound vectors have 1e-16–1e-7 on the models here).
pub const REFINE_RESIDUAL: f64 = 1e-6;

/// Relative distance |λᵢ − λⱼ| / |λⱼ| within which eigenvalues form one cluster.
pub const CLUSTER_GAP: f64 = 1e-6;

/// Relative offset of the inverse-iteration shift from the cluster.
const SHIFT_OFFSET: f64 = 1e-9;

const SWEEPS: usize = 3;

/// The real matrices of the quadratic problem (or of its transpose).
#[derive(Clone, Copy)]
pub(crate) struct Pencil<'a> {
    pub m: MatRef<'a, f64>,
    pub c: MatRef<'a, f64>,
    pub k: MatRef<'a, f64>,
}

impl Pencil<'_> {
    /// $Q(\lambda) = \lambda^2 M + \lambda C + K$.
    fn q(&self, l: c64) -> Mat<c64> {
        let l2 = l * l;
        Mat::from_fn(self.m.nrows(), self.m.ncols(), |i, j| {
            l2 * self.m[(i, j)] + l * self.c[(i, j)] + c64::new(self.k[(i, j)], 0.0)
        })
    }

    /// $Q'(\lambda) Z = (2\lambda M + C) Z$, from real matrix products.
    fn dq_times(&self, l: c64, z: MatRef<'_, c64>) -> Mat<c64> {
        let (mz, cz) = (times_many(self.m, z), times_many(self.c, z));
        Mat::from_fn(mz.nrows(), mz.ncols(), |i, j| l * 2.0 * mz[(i, j)] + cz[(i, j)])
    }

    /// ρ of the pair (λ, x), see the module docs.
    pub fn residual(&self, l: c64, x: &Col<c64>) -> f64 {
        let (mx, cx, kx) = (times(self.m, x), times(self.c, x), times(self.k, x));
        let r = Col::from_fn(x.nrows(), |i| l * l * mx[i] + l * cx[i] + kx[i]);
        let scale = l.norm_sqr() * mx.norm_l2() + l.norm() * cx.norm_l2() + kx.norm_l2();
        if scale > 0.0 {
            r.norm_l2() / scale
        } else {
            0.0
        }
    }
}

/// The product of a real matrix with complex columns, as one real matrix product with the real
/// and imaginary parts side by side.
pub(crate) fn times_many(a: MatRef<'_, f64>, z: MatRef<'_, c64>) -> Mat<c64> {
    let (n, k) = (z.nrows(), z.ncols());
    let parts = Mat::from_fn(
        n,
        2 * k,
        |i, j| if j < k { z[(i, j)].re } else { z[(i, j - k)].im },
    );
    let mut out = Mat::<f64>::zeros(a.nrows(), 2 * k);
    faer::linalg::matmul::matmul(
        out.as_mut(),
        faer::Accum::Replace,
        a,
        parts.as_ref(),
        1.0,
        faer::Par::Seq,
    );
    Mat::from_fn(a.nrows(), k, |i, j| c64::new(out[(i, j)], out[(i, j + k)]))
}

/// The product of a real matrix with a complex vector.
fn times(a: MatRef<'_, f64>, x: &Col<c64>) -> Col<c64> {
    let z = times_many(a, x.as_mat());
    Col::from_fn(z.nrows(), |i| z[(i, 0)])
}

/// Indices of the eigenvalues within [`CLUSTER_GAP`] of `values[j]` (j included).
pub(crate) fn cluster_of(values: &[c64], j: usize) -> Vec<usize> {
    let l = values[j];
    (0..values.len())
        .filter(|&i| (values[i] - l).norm() <= CLUSTER_GAP * l.norm())
        .collect()
}

/// Orthonormal columns spanning `z` (thin QR).
fn orthonormal(z: &Mat<c64>) -> Mat<c64> {
    z.qr().compute_thin_Q()
}

/// The shifted matrix $Q(\sigma)$ of one cluster, factored once for its right vectors and, by
/// adjoint solves, for its left vectors ($Q(\sigma)^H$ is the transposed pencil at $\bar\sigma$).
pub(crate) struct Shift {
    sigma: c64,
    lu: faer::linalg::solvers::PartialPivLu<c64>,
}

impl Shift {
    /// σ a hair off `center` (see [`SHIFT_OFFSET`]).
    pub(crate) fn new(p: Pencil<'_>, center: c64) -> Shift {
        let offset = c64::from_polar(SHIFT_OFFSET * center.norm(), std::f64::consts::FRAC_PI_4);
        let sigma = center + offset;
        Shift {
            sigma,
            lu: p.q(sigma).partial_piv_lu(),
        }
    }
}

/// Eigenvalues and unit vectors of the cluster `vectors` (columns; eigenvalues near `center`) by
/// subspace inverse iteration with `shift` and Rayleigh–Ritz on the pencil `p` — the pencil the
/// shift was built on, or (`adjoint`) its transpose, with `center` conjugated — as many pairs as
/// columns, nearest `center` first. None if the iteration or the small eigenproblem fails.
pub(crate) fn refine_cluster(
    p: Pencil<'_>,
    center: c64,
    shift: &Shift,
    adjoint: bool,
    vectors: &Mat<c64>,
) -> Option<Vec<(c64, Col<c64>)>> {
    let k = vectors.ncols();
    let sigma = if adjoint { shift.sigma.conj() } else { shift.sigma };
    let mut z = orthonormal(vectors);
    for _ in 0..SWEEPS {
        let rhs = p.dq_times(sigma, z.as_ref());
        let w = if adjoint {
            shift.lu.solve_adjoint(&rhs)
        } else {
            shift.lu.solve(&rhs)
        };
        if w.as_ref().norm_l2().is_nan() {
            return None;
        }
        z = orthonormal(&w);
    }
    // Z^H (λ²M + λC + K) Z s = 0 through its companion form (Z^H M Z is Hermitian positive definite).
    let project = |a: MatRef<'_, f64>| -> Mat<c64> { z.adjoint() * times_many(a, z.as_ref()) };
    let (mz, cz, kz) = (project(p.m), project(p.c), project(p.k));
    let mlu = mz.partial_piv_lu();
    let (mk, mc) = (mlu.solve(&kz), mlu.solve(&cz));
    // Time-scaled by |center| so that both halves of [s; μs] are of the same size.
    let w = center.norm().max(f64::MIN_POSITIVE);
    let companion = Mat::from_fn(2 * k, 2 * k, |i, j| match (i < k, j < k) {
        (true, true) => c64::new(0.0, 0.0),
        (true, false) => c64::new(f64::from(u8::from(j - k == i)), 0.0),
        (false, true) => -mk[(i - k, j)] / (w * w),
        (false, false) => -mc[(i - k, j - k)] / w,
    });
    let eig = companion.eigen().ok()?;
    let value = |i: usize| eig.S()[i] * w;
    let mut order: Vec<usize> = (0..2 * k).collect();
    order.sort_by(|&a, &b| (value(a) - center).norm().total_cmp(&(value(b) - center).norm()));
    let pairs = order
        .into_iter()
        .take(k)
        .map(|i| {
            let s = Col::from_fn(k, |r| eig.U()[(r, i)]);
            let x = &z * &s;
            let norm = x.norm_l2();
            (
                value(i),
                if norm > 0.0 {
                    &x * faer::Scale(c64::new(1.0 / norm, 0.0))
                } else {
                    x
                },
            )
        })
        .collect();
    Some(pairs)
}

/// The pairs of `pairs` nearest each of `targets` (greedy, each pair used once).
fn nearest_pairs(targets: &[c64], mut pairs: Vec<(c64, Col<c64>)>) -> Vec<Option<(c64, Col<c64>)>> {
    targets
        .iter()
        .map(|t| {
            let best = (0..pairs.len())
                .min_by(|&a, &b| (pairs[a].0 - t).norm().total_cmp(&(pairs[b].0 - t).norm()))?;
            Some(pairs.swap_remove(best))
        })
        .collect()
}

/// Recomputes, cluster by cluster, the right and left vectors of the `relevant` eigenvalues of
/// `eig` whose residual exceeds [`REFINE_RESIDUAL`] (`rho`: those of the right vectors) or whose
/// cluster's vectors are dependent. Every cluster of two or more is then made bi-orthogonal, $Y^H Q'(\lambda) X = I$ (within an exactly
/// repeated eigenvalue any pairing of left and right vectors is as good as another, and the
/// separately computed ones need not match), and the condition numbers are recomputed. With
/// `symmetric` only the right vectors are treated (the caller conjugates them into left ones).
/// Returns the indices whose right vector was replaced.
pub(crate) fn refine_poor_vectors(
    p: Pencil<'_>,
    eig: &mut [super::QepEigen],
    rho: &[f64],
    relevant: &dyn Fn(c64) -> bool,
    symmetric: bool,
) -> Vec<usize> {
    let mut changed = Vec::new();
    let n = p.m.nrows();
    let values: Vec<c64> = eig.iter().map(|e| e.lambda).collect();
    let transposed = Pencil {
        m: p.m.transpose(),
        c: p.c.transpose(),
        k: p.k.transpose(),
    };
    let mut done = vec![false; eig.len()];
    for j in 0..eig.len() {
        if done[j] || eig[j].real || !relevant(values[j]) {
            continue;
        }
        let members = cluster_of(&values, j);
        members.iter().for_each(|&i| done[i] = true);
        let xs = Mat::from_fn(n, members.len(), |r, c| eig[members[c]].x[r]);
        let dependent = deficient(&xs);
        let poor = members.iter().any(|&i| rho[i] > REFINE_RESIDUAL) || dependent;
        if !poor && members.len() < 2 {
            continue;
        }
        let targets: Vec<c64> = members.iter().map(|&i| values[i]).collect();
        let mut shift = None;
        if poor {
            let sh = shift.get_or_insert_with(|| Shift::new(p, values[j]));
            if let Some(pairs) = refine_cluster(p, values[j], sh, false, &xs) {
                for (&i, pair) in members.iter().zip(nearest_pairs(&targets, pairs)) {
                    let Some((l, x)) = pair else { continue };
                    let r = p.residual(l, &x);
                    if r < rho[i] || (dependent && r <= REFINE_RESIDUAL) {
                        eig[i].lambda = l;
                        eig[i].x = x;
                        changed.push(i);
                    }
                }
            }
        }
        if symmetric {
            // The caller takes the left vectors from the (refined) right ones.
            continue;
        }
        let ys = Mat::from_fn(n, members.len(), |r, c| eig[members[c]].y[r]);
        let left_dependent = deficient(&ys);
        let left_poor = left_dependent
            || members
                .iter()
                .any(|&i| transposed.residual(values[i].conj(), &eig[i].y) > REFINE_RESIDUAL);
        if left_poor {
            let conj: Vec<c64> = targets.iter().map(|t| t.conj()).collect();
            let sh = shift.get_or_insert_with(|| Shift::new(p, values[j]));
            if let Some(pairs) = refine_cluster(transposed, values[j].conj(), sh, true, &ys) {
                for (&i, pair) in members.iter().zip(nearest_pairs(&conj, pairs)) {
                    let Some((l, y)) = pair else { continue };
                    let r = transposed.residual(l, &y);
                    if r < transposed.residual(eig[i].lambda.conj(), &eig[i].y)
                        || (left_dependent && r <= REFINE_RESIDUAL)
                    {
                        eig[i].y = y;
                    }
                }
            }
        }
        biorthogonalize(p, eig, &members);
    }
    changed
}

/// Whether the columns of `v` (one cluster's vectors), each scaled to unit length, are nearly
/// dependent: they then do not span the cluster's eigenspace.
fn deficient(v: &Mat<c64>) -> bool {
    if v.ncols() < 2 {
        return false;
    }
    let unit = Mat::from_fn(v.nrows(), v.ncols(), |r, c| {
        let norm = v.col(c).norm_l2();
        if norm > 0.0 {
            v[(r, c)] / norm
        } else {
            v[(r, c)]
        }
    });
    match unit.singular_values() {
        Ok(s) => s[s.len() - 1] < 1e-3 * s[0],
        Err(_) => true,
    }
}

/// $Y \leftarrow Y G^{-H}$ with $G_{ij} = y_i^H Q'(\lambda_j) x_j$ over the cluster `members`, so
/// that $y_i^H Q'(\lambda_j) x_j = \delta_{ij}$; then the condition numbers (see `qep`).
fn biorthogonalize(p: Pencil<'_>, eig: &mut [super::QepEigen], members: &[usize]) {
    let n = p.m.nrows();
    let k = members.len();
    let dqx: Vec<Col<c64>> = members
        .iter()
        .map(|&i| {
            let q = p.dq_times(eig[i].lambda, eig[i].x.as_mat());
            Col::from_fn(n, |r| q[(r, 0)])
        })
        .collect();
    let y = Mat::from_fn(n, k, |r, c| eig[members[c]].y[r]);
    let g = Mat::from_fn(k, k, |a, b| {
        (0..n).map(|r| y[(r, a)].conj() * dqx[b][r]).sum::<c64>()
    });
    let inv = g.partial_piv_lu().inverse();
    if !inv.as_ref().norm_l2().is_finite() {
        return;
    }
    let y = &y * inv.adjoint();
    let (nm, nc, nk) = (p.m.norm_l2(), p.c.norm_l2(), p.k.norm_l2());
    for (c, &i) in members.iter().enumerate() {
        let e = &mut eig[i];
        e.y = Col::from_fn(n, |r| y[(r, c)]);
        let l = e.lambda;
        let scale = l.norm_sqr() * nm + l.norm() * nc + nk;
        e.condition = scale * e.x.norm_l2() * e.y.norm_l2() / l.norm().max(f64::MIN_POSITIVE);
    }
}
