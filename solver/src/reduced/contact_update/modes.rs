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
//! the small problem). Roots of one group that coincide (within [`COINCIDENT`]) share a null
//! space of their number of dimensions, and each takes one of its singular vectors: independent
//! vectors of the repeated eigenvalue, as a dense solve gives some basis of its eigenspace.
//! Otherwise the update is refused and the caller solves the point in full.

use super::local::LocalSums;
use super::roots::{solve_small, Root};
use super::{Change, ContactBase};
use crate::model::Parameters;
use crate::reduced::{ReducedError, ReducedModel};
use crate::stability::QepEigen;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::matmul::matmul;
use faer::linalg::svd::{svd, svd_scratch, ComputeSvdVectors};
use faer::{c64, Accum, Col, Mat, Par};
use std::cmp::Ordering;
use std::f64::consts::PI;

/// Largest singular value, relative to |s|, of the null space of the group's small problem at
/// an accepted root (its vector's residual there); the roots themselves converge to 1e-12, or
/// to 1e-7 near a coalescence.
const NULL_TOL: f64 = 1e-7;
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
        let change = self.change(model, point)?;
        let (found, _) = self.roots(&change)?;
        let band: Vec<Root> = found
            .roots
            .into_iter()
            .filter(|r| {
                let f = r.value.im / (2.0 * PI);
                r.value.im > 0.0 && f >= model.band_hz[0] && f <= model.band_hz[1]
            })
            .collect();
        let local = self.local_sums(&change);
        let (np, nc) = (self.poles(), self.a.ncols());
        let mut coefficients = Mat::<c64>::zeros(np, band.len());
        for (k, root) in band.iter().enumerate() {
            let Some(gi) = root.group else {
                coefficients[(root.pole, k)] = c64::new(1.0, 0.0);
                continue;
            };
            let group = &found.groups[gi];
            let s = root.value;
            // Roots of the group that coincide with this one share a null space: each takes its
            // own vector of it, by its rank among them.
            let coincident: Vec<(usize, c64)> = band
                .iter()
                .enumerate()
                .filter(|(_, r)| r.group == Some(gi) && (r.value - s).norm() <= COINCIDENT * s.norm())
                .map(|(l, r)| (l, r.value))
                .collect();
            let rank = coincident.iter().position(|&(l, _)| l == k).unwrap_or(0);
            let (u, w) = self.group_vectors(s, group, (coincident.len(), rank), local.as_ref(), &change)?;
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
        let mut x = Mat::<c64>::zeros(self.right.nrows(), band.len());
        matmul(
            x.as_mut(),
            Accum::Replace,
            self.right.as_ref(),
            coefficients.as_ref(),
            c64::new(1.0, 0.0),
            Par::Seq,
        );
        let n = x.nrows();
        Ok(band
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
            .collect())
    }

    /// At a root s of group S: the coefficients u of the group's own vectors, the null vector of
    /// $sI - T(s)$ (see [`super::roots`]), and the contact vector $w = -(I + G_R(s))^{-1}A_S u$,
    /// from which the other poles' coefficients are $-b_i^T w/(s - \lambda_i)$. (Through the
    /// group's small problem, so that a pole the change barely moves has no 0/0.)
    fn group_vectors(
        &self,
        s: c64,
        group: &[usize],
        (dimension, rank): (usize, usize),
        local: Option<&LocalSums<'_>>,
        change: &Change,
    ) -> Result<(Vec<c64>, Vec<c64>), ReducedError> {
        let (nc, k) = (self.a.ncols(), group.len());
        let zero = c64::new(0.0, 0.0);
        let (mut g0, mut g1) = (vec![zero; nc * nc], vec![zero; nc * nc]);
        if !local.is_some_and(|l| l.evaluate(&self.lambda, s, group, &mut g0, &mut g1)) {
            for i in (0..self.poles()).filter(|i| !group.contains(i)) {
                let d = s - self.lambda[i];
                for (pq, g) in g0.iter_mut().enumerate() {
                    *g += self.a[(i, pq / nc)] * change.b[(i, pq % nc)] / d;
                }
            }
        }
        let ig = Mat::<c64>::from_fn(nc, nc, |p, q| {
            g0[p * nc + q] + if p == q { c64::new(1.0, 0.0) } else { zero }
        });
        let a_s = Mat::<c64>::from_fn(nc, k, |c, l| self.a[(group[l], c)]);
        let z = solve_small(ig.as_ref(), a_s.as_ref())?;
        let small = Mat::<c64>::from_fn(k, k, |p, l| {
            let bz: c64 = (0..nc).map(|c| change.b[(group[p], c)] * z[(c, l)]).sum();
            bz + if p == l { s - self.lambda[group[p]] } else { zero }
        });
        let u = null_vector(&small, dimension, rank, NULL_TOL * s.norm())?;
        let w = (0..nc)
            .map(|c| -(0..k).map(|l| z[(c, l)] * u[l]).sum::<c64>())
            .collect();
        Ok((u, w))
    }
}

/// The right singular vector of the `rank`-th smallest singular value of `m`, which has a null
/// space of `dimension`: its singular values must not exceed `tol`.
fn null_vector(m: &Mat<c64>, dimension: usize, rank: usize, tol: f64) -> Result<Vec<c64>, ReducedError> {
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
    let value = |k: usize| order.get(k).map_or(f64::INFINITY, |&i| s[i].re);
    let last = value(dimension.max(1) - 1);
    // A NaN is not below the tolerance either.
    let small_enough = matches!(last.partial_cmp(&tol), Some(Ordering::Less | Ordering::Equal));
    if rank >= n || !small_enough {
        return Err(ReducedError::Eigen(format!(
            "contact update: no null space of {dimension} at the root (singular value {last:.1e} above {tol:.1e})"
        )));
    }
    Ok((0..n).map(|r| v[(r, order[rank])]).collect())
}
