//! The band's modes after a contact update: eigenvalues and right vectors, without a new dense
//! solve.
//!
//! At a root s of det(I + G(s)) = 0 with null vector w, (I + G(s)) w = 0, the vector of the
//! changed problem is $x = \sum_i c_i x_i$ over the base's right vectors $x_i$, with
//! $c_i = -(b_i^T w)/(s - \lambda_i)$ (module docs of [`super`]: with $w = g x$,
//! $x = -Q_0(s)^{-1}\Delta K x$). For the poles of the root's own group S the coefficients are
//! taken from the group's small problem instead, $(sI - T(s))\,u = 0$ with
//! $w = -(I + G_R(s))^{-1}A_S u$ ([`super::roots`]), which has no 0/0 at a pole the change barely
//! moves. All the band's vectors are then one matrix product of the base's vectors with these
//! coefficients; a pole the change does not reach keeps its vector. The small problem's null
//! vector is accepted where its singular value is below [`NULL_TOL`] |s| (the vector's residual in
//! the small problem). Roots of one group that coincide (within [`COINCIDENT`]) each take their
//! own singular vector of the null space: independent vectors of a repeated eigenvalue, as a
//! dense solve gives some basis of its eigenspace; at a defective eigenvalue (a null space of
//! fewer dimensions than roots, at a coalescence) they share one. A root without a null vector
//! refuses the update, and the caller solves the point in full.

use super::local::LocalSums;
use super::roots::{product, solve_small, Root};
use super::{Change, ContactBase};
use crate::model::Parameters;
use crate::reduced::{ReducedError, ReducedModel};
use crate::stability::QepEigen;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::svd::{svd, svd_scratch, ComputeSvdVectors};
use faer::{c64, Col, Mat, Par};
use std::cmp::Ordering;
use std::f64::consts::PI;

/// Largest singular value, relative to |s|, of the null space of the group's small problem at
/// an accepted root (its vector's residual there); the roots themselves converge to 1e-12, or
/// to 1e-7 near a coalescence.
pub(super) const NULL_TOL: f64 = 1e-7;
/// Roots of one group closer than this (relative to |s|) are taken as one repeated root.
const COINCIDENT: f64 = 1e-9;

impl ContactBase {
    /// The modes with Im λ > 0 in the model's band at `point` (a contact update of this base),
    /// each with its right vector (‖x‖ = 1; no left vector, infinite condition as from
    /// [`crate::stability::solve_qep_right`]), in no particular order.
    pub fn band_modes(
        &self,
        model: &ReducedModel,
        point: &Parameters,
    ) -> Result<Vec<QepEigen>, ReducedError> {
        Ok(self.solve_modes(model, point)?.modes)
    }

    /// The band's roots and modes at `point`, with what their derivatives need.
    pub(super) fn solve_modes(
        &self,
        model: &ReducedModel,
        point: &Parameters,
    ) -> Result<SolvedModes, ReducedError> {
        let change = self.change(model, point)?;
        let local = self.local_sums(&change);
        let (found, _) = self.roots_from(&change, local.as_ref(), None)?;
        let all: Vec<c64> = found.roots.iter().map(|r| r.value).collect();
        let band: Vec<Root> = found
            .roots
            .iter()
            .copied()
            .filter(|r| {
                let f = r.value.im / (2.0 * PI);
                r.value.im > 0.0 && f >= model.band_hz[0] && f <= model.band_hz[1]
            })
            .collect();
        let (np, nc) = (self.poles(), self.a.ncols());
        let mut coefficients = Mat::<c64>::zeros(np, band.len());
        let mut shares = Vec::with_capacity(band.len());
        for (k, root) in band.iter().enumerate() {
            let share = coincident_share(&band, k);
            shares.push(share);
            let Some(gi) = root.group else {
                coefficients[(root.pole, k)] = c64::new(1.0, 0.0);
                continue;
            };
            let group = &found.groups[gi];
            let s = root.value;
            let problem = self.group_problem(s, group, local.as_ref(), &change)?;
            let u = null_vector(&problem.small, share, NULL_TOL * s.norm())?;
            // w = −Z u, the contact vector.
            let w: Vec<c64> = (0..nc)
                .map(|c| -(0..group.len()).map(|l| problem.z[(c, l)] * u[l]).sum::<c64>())
                .collect();
            for i in 0..np {
                if let Some(j) = group.iter().position(|&p| p == i) {
                    coefficients[(i, k)] = -u[j];
                    continue;
                }
                let bw: c64 = (0..nc).map(|c| change.b[(i, c)] * w[c]).sum();
                let d = s - self.lambda[i];
                if bw != c64::new(0.0, 0.0) && d != c64::new(0.0, 0.0) {
                    coefficients[(i, k)] = -bw / d;
                }
            }
        }
        let x = product(self.right.as_ref(), coefficients.as_ref());
        let n = x.nrows();
        let modes = band
            .iter()
            .enumerate()
            .map(|(k, root)| {
                let col = x.col(k);
                let norm = col.norm_l2();
                QepEigen {
                    lambda: root.value,
                    x: Col::from_fn(n, |r| col[r] / norm),
                    y: Col::zeros(n),
                    real: false,
                    condition: f64::INFINITY,
                }
            })
            .collect();
        Ok(SolvedModes {
            modes,
            band,
            shares,
            groups: found.groups,
            all,
            change,
        })
    }

    /// The small problem of group S at s: $I + G_R(s)$, $G_R'(s)$, $Z = (I + G_R)^{-1}A_S$ and
    /// $sI - T(s) = sI - \Lambda_S + B_S^T Z$ (see [`super::roots`]).
    pub(super) fn group_problem(
        &self,
        s: c64,
        group: &[usize],
        local: Option<&LocalSums<'_>>,
        change: &Change,
    ) -> Result<GroupProblem, ReducedError> {
        let (nc, k) = (self.a.ncols(), group.len());
        let zero = c64::new(0.0, 0.0);
        let (g0, g1) = self.rest_sums(s, group, local, &change.b);
        let ig = Mat::<c64>::from_fn(nc, nc, |p, q| {
            g0[p * nc + q] + if p == q { c64::new(1.0, 0.0) } else { zero }
        });
        let a_s = Mat::<c64>::from_fn(nc, k, |c, l| self.a[(group[l], c)]);
        let z = solve_small(ig.as_ref(), a_s.as_ref())?;
        let small = Mat::<c64>::from_fn(k, k, |p, l| {
            let bz: c64 = (0..nc).map(|c| change.b[(group[p], c)] * z[(c, l)]).sum();
            bz + if p == l { s - self.lambda[group[p]] } else { zero }
        });
        Ok(GroupProblem {
            ig,
            g1: Mat::from_fn(nc, nc, |p, q| g1[p * nc + q]),
            z,
            small,
        })
    }

    /// $G_R(s)$ and $G_R'(s)$ (row-major c × c) of the rows `b` without the poles `group`: from
    /// the local expansions `local` (built for the same rows) where they serve, else summed.
    pub(super) fn rest_sums(
        &self,
        s: c64,
        group: &[usize],
        local: Option<&LocalSums<'_>>,
        b: &Mat<c64>,
    ) -> (Vec<c64>, Vec<c64>) {
        let nc = self.a.ncols();
        let zero = c64::new(0.0, 0.0);
        let (mut g0, mut g1) = (vec![zero; nc * nc], vec![zero; nc * nc]);
        if !local.is_some_and(|l| l.evaluate(&self.lambda, s, group, &mut g0, &mut g1)) {
            for i in (0..self.poles()).filter(|i| !group.contains(i)) {
                let d = (s - self.lambda[i]).inv();
                for pq in 0..nc * nc {
                    let t = self.a[(i, pq / nc)] * b[(i, pq % nc)] * d;
                    g0[pq] += t;
                    g1[pq] -= t * d;
                }
            }
        }
        (g0, g1)
    }
}

/// The band's modes of an update and what their derivatives need.
pub(super) struct SolvedModes {
    pub modes: Vec<QepEigen>,
    pub band: Vec<Root>,
    /// Per band root: (dimension, rank) of its share of a null space (see [`coincident_share`]).
    pub shares: Vec<(usize, usize)>,
    pub groups: Vec<Vec<usize>>,
    /// All roots' values.
    pub all: Vec<c64>,
    pub change: Change,
}

/// One group's small problem at a root (see [`ContactBase::group_problem`]).
pub(super) struct GroupProblem {
    pub ig: Mat<c64>,
    pub g1: Mat<c64>,
    pub z: Mat<c64>,
    pub small: Mat<c64>,
}

/// Roots of one group that coincide with root k share a null space: its dimension (how many
/// coincide) and root k's rank among them, by which it takes its own vector of the space.
pub(super) fn coincident_share(band: &[Root], k: usize) -> (usize, usize) {
    let (s, group) = (band[k].value, band[k].group);
    let coincident: Vec<usize> = (0..band.len())
        .filter(|&l| {
            group.is_some() && band[l].group == group && (band[l].value - s).norm() <= COINCIDENT * s.norm()
        })
        .collect();
    (
        coincident.len().max(1),
        coincident.iter().position(|&l| l == k).unwrap_or(0),
    )
}

/// The right singular vector of the `rank`-th smallest singular value of `m` at `dimension`
/// coincident roots (`share`), within its null space (the singular values up to `tol`). For a
/// root of its own (dimension 1) two steps of inverse iteration give it at a fraction of the
/// SVD's cost when the vector they find has a residual within `tol`.
pub(super) fn null_vector(
    m: &Mat<c64>,
    (dimension, rank): (usize, usize),
    tol: f64,
) -> Result<Vec<c64>, ReducedError> {
    if dimension == 1 {
        if let Some(v) = inverse_iteration(m, tol) {
            return Ok(v);
        }
    }
    let n = m.nrows();
    let mut s = faer::diag::Diag::<c64>::zeros(n);
    let mut v = Mat::<c64>::zeros(n, n);
    let params = Default::default();
    let scratch = svd_scratch::<c64>(
        n,
        n,
        ComputeSvdVectors::No,
        ComputeSvdVectors::Full,
        Par::Seq,
        params,
    );
    let mut buf = MemBuffer::try_new(scratch)
        .map_err(|_| ReducedError::Eigen("contact update: out of memory".into()))?;
    svd(
        m.as_ref(),
        s.as_mut(),
        None,
        Some(v.as_mut()),
        Par::Seq,
        MemStack::new(&mut buf),
        params,
    )
    .map_err(|e| ReducedError::Eigen(format!("contact update: {e:?}")))?;
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&p, &q| s[p].re.total_cmp(&s[q].re));
    // The null space: the singular values up to `tol` (a NaN is not below it), at most one per
    // coincident root. Fewer than the roots is a defective eigenvalue, whose roots share vectors.
    let small_enough = |k: usize| {
        matches!(
            s[order[k]].re.partial_cmp(&tol),
            Some(Ordering::Less | Ordering::Equal)
        )
    };
    let null = (0..dimension.min(n)).take_while(|&k| small_enough(k)).count();
    if null == 0 {
        return Err(ReducedError::Eigen(format!(
            "contact update: no null vector at the root (smallest singular value {:.1e} above {tol:.1e})",
            s[order[0]].re
        )));
    }
    Ok((0..n).map(|r| v[(r, order[rank.min(null - 1)])]).collect())
}

/// A unit vector x with ‖m x‖ ≤ `tol` by two steps of inverse iteration, or None.
fn inverse_iteration(m: &Mat<c64>, tol: f64) -> Option<Vec<c64>> {
    let n = m.nrows();
    // A start with a component along any null vector (not orthogonal to it by accident).
    let mut x = Mat::<c64>::from_fn(n, 1, |i, _| c64::new(1.0, 0.37 * i as f64 + 0.11));
    for _ in 0..2 {
        x = solve_small(m.as_ref(), x.as_ref()).ok()?;
        let norm = x.norm_l2();
        if !(norm.is_finite() && norm > 0.0) {
            return None;
        }
        x.col_mut(0).iter_mut().for_each(|v| *v /= norm);
    }
    let residual = (m * &x).norm_l2();
    (residual <= tol).then(|| (0..n).map(|i| x[(i, 0)]).collect())
}
