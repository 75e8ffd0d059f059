//! The truncated reduced dynamics after a contact update, stepped in the base's modal
//! coordinates: a new `mu`, `sliding` or `wheel_load` between two communication steps costs an
//! update, not an eigen-decomposition of the state matrix.
//!
//! With the base's eigentriples (λ_i, x_i, y_i), $y_i^H(2\lambda_i M + C)x_i = 1$, the state is
//! $[q; \dot q] = \sum_i [x_i; \lambda_i x_i]\,\eta_i$ with the modal coordinates
//! $\eta_i = y_i^H((C + \lambda_i M)q + M\dot q)$, and a force f on the structure drives them as
//! $\dot\eta_i = \lambda_i\eta_i + y_i^H f$. The change of the contact terms is the force
//! $-\Delta K q$ with $y_i^H\Delta K q = b_i^T(g q)$ and $g q = \sum_j a_j\eta_j$ (module docs of
//! [`super`]); the irregularity r pushes as in [`crate::reduced::StateSpace`]. At the changed
//! point
//!
//! $\dot\eta = (\Lambda - B A^T)\,\eta + E\,r$, $E = k_H\,G_y - \mu_{\rm eff}k_H\,H_y$
//! ($G_y$, $H_y$ the rows $g\bar y_i$, $h\bar y_i$), $\Delta N = -k_H\,A^T\eta + k_H r$:
//!
//! a diagonal matrix plus one of rank c. Its eigenvalues are the update's roots. A root s whose
//! group S has the small problem $sI - T(s)$ with right and left null vectors u, t
//! ([`super::roots`], [`super::modes`]) has the right vector $v_S = -u$,
//! $v_i = -b_i^T w/(s - \lambda_i)$, $w = -Z u$, and the left vector $\xi_S = t$,
//! $\xi_i = -a_i^T\tau/(s - \lambda_i)$, $\tau = (I + G_R(s))^{-T}B_S\,t$.
//!
//! The truncation is the dense path's ([`crate::reduced::StateSpace`], `truncate`): the roots
//! above `basis_hz` (set D) are removed by their spectral projector $P_D = \sum_{k\in D}
//! v_k\tilde\xi_k$ (the vectors refined by a step of inverse iteration, see
//! [`super::modal_form`], the left ones bi-orthonormalized within each cluster of nearly equal
//! roots), and follow the input statically: $E \leftarrow (I - P_D)E$,
//! $D \leftarrow k_H I + k_H\,\mathrm{Re}\,A^T A_D^+ E$, $A_D^+ = \sum_{k\in D}v_k\tilde\xi_k/s_k$.
//! A step of size h applies $\exp(h(\Lambda - BA^T))$ with the input held constant (the
//! augmented form $[[A, Er],[0, 0]]$) to the state without its removed part by a Taylor series
//! in substeps short enough that no retained root turns by more than [`THETA`] in one (the
//! state lies in their span), each summed until two successive terms fall below
//! [`SERIES_TOL`] of the sum; the removed part that rounding leaves is projected out at the end
//! of the step and before any pole could turn by more than [`PROJECT_THETA`] since the last
//! projection, so that it grows by at most e^PROJECT_THETA. A product with the matrix costs
//! O(N c), the projection O(N |D|).

use super::local::LocalSums;
use super::modes::{coincident_share, null_vector, NULL_TOL};
use super::roots::{inverse, product, solve_small, Root};
use super::{Change, ContactBase};
use crate::model::Parameters;
use crate::reduced::spectrum::spectrum_from_values;
use crate::reduced::{ReducedError, ReducedModel, ReducedSpectrum};
use faer::linalg::matmul::matmul;
use faer::{c64, Accum, Mat, MatMut, MatRef, Par};
use rayon::prelude::*;
use std::f64::consts::PI;

/// Largest |s|·τ of a retained root in a substep τ (radians).
const THETA: f64 = 2.0;
/// The removed part that rounding leaves is projected out before any pole could turn by more
/// than this (radians) since the last projection (it grows by at most e^PROJECT_THETA ≈ 2·10⁴) …
const PROJECT_THETA: f64 = 10.0;
/// A substep's series stops when two successive terms are below this share of the sum …
const SERIES_TOL: f64 = 1e-17;
/// … within this many terms (|λτ| ≤ 2 needs about 25).
const MAX_TERMS: usize = 60;
/// Removed roots closer than this (relative to |s|) are bi-orthonormalized together.
const CLUSTER_GAP: f64 = 1e-6;

/// The truncated dynamics of one contact update of a base, in the base's modal coordinates η
/// (both members of each conjugate pair: a real state has $\eta_{\bar i} = \bar\eta_i$). The
/// series runs on one member of each pair (the "upper" poles), since with
/// $\eta_{\bar i} = \bar\eta_i$ the contact displacements $A^T\eta = \sum_{upper} w_i\,\mathrm{Re}(a_i\eta_i)$
/// are real (w_i = 2 for a pair, 1 for a real pole).
#[derive(Clone, Debug)]
pub struct ContactDynamics {
    /// Number of contacts c.
    contacts: usize,
    /// The upper poles, the partner of every pole, and per upper pole λ_i, w_i and the rows
    /// $a_i$, $b_i$ (row-major, c each).
    upper: Vec<usize>,
    partner: Vec<usize>,
    lambda: Vec<c64>,
    weight: Vec<f64>,
    a: Vec<c64>,
    b: Vec<c64>,
    /// Number of removed roots d, their right vectors (2N × d) and bi-orthonormal left vectors
    /// (d × 2N), both row-major.
    removed: usize,
    removed_right: Vec<c64>,
    removed_left: Vec<c64>,
    /// E without its removed part (2N × c).
    pub(super) input: Mat<c64>,
    /// The feedthrough of the outputs (c × c).
    pub(super) direct: Mat<f64>,
    pub(super) k_h: f64,
    /// The change (δ_k, δ_f) and its roots, from which a nearby change starts, and the pole
    /// groups they were solved in.
    change: (f64, f64),
    pub(super) roots: Vec<Root>,
    pub(super) groups: Vec<Vec<usize>>,
    /// Largest |s| of the retained roots, which sets the substeps, and largest |λ| of the base
    /// poles and all roots, by which the rounding in the removed part may grow (rad/s).
    retained_radius: f64,
    radius: f64,
    spectrum: ReducedSpectrum,
}

impl ContactBase {
    /// The truncated dynamics at `point`, a contact update of this base (refused as
    /// [`ContactBase::eigenvalues`] refuses, or when a removed root has no vectors: a defective
    /// root above the truncation), with the band's spectrum from the same roots. The roots start
    /// from those of `previous` (the dynamics of another point of this base) when its change is
    /// nearer to this one than the base is.
    pub fn dynamics(
        &self,
        model: &ReducedModel,
        point: &Parameters,
        previous: Option<&ContactDynamics>,
    ) -> Result<ContactDynamics, ReducedError> {
        let change = self.change(model, point)?;
        let start = previous.filter(|p| {
            let (dk, df) = p.change;
            let same_base = p.partner.len() == self.poles()
                && p.upper.first().map(|&i| self.lambda[i]) == p.lambda.first().copied();
            same_base && (change.dk - dk).abs() + (change.df - df).abs() < change.dk.abs() + change.df.abs()
        });
        let local = self.local_sums(&change);
        let (found, _) = self.roots_from(&change, local.as_ref(), start.map(|p| p.roots.as_slice()))?;
        let values: Vec<c64> = found.roots.iter().map(|r| r.value).collect();
        let spectrum = spectrum_from_values(&values, model.band_hz);
        let cut = 2.0 * PI * model.nominal.basis_hz;
        let removed: Vec<Root> = found
            .roots
            .iter()
            .copied()
            .filter(|r| r.value.norm() > cut)
            .collect();
        let (np, nc, d) = (self.poles(), self.a.ncols(), removed.len());
        // The removed roots' vectors, independent of each other: in parallel.
        let vectors: Vec<(Vec<c64>, Vec<c64>)> = (0..d)
            .into_par_iter()
            .map(|k| self.refined_vectors(&removed, k, &found.groups, local.as_ref(), &change))
            .collect::<Result<_, _>>()?;
        let right = Mat::<c64>::from_fn(np, d, |i, k| vectors[k].0[i]);
        let mut left = Mat::<c64>::from_fn(np, d, |i, k| vectors[k].1[i]);
        biorthonormalize(&removed, right.as_ref(), left.as_mut(), CLUSTER_GAP)?;
        let k_h = crate::contact::contact_stiffness(point);
        let mu_eff = if point.sliding != 0.0 { point.mu } else { 0.0 };
        let mut input = Mat::<c64>::from_fn(np, nc, |i, c| {
            self.yg[(i, c)] * k_h - self.yh[(i, c)] * (mu_eff * k_h)
        });
        // ξ̃_k E (d × c) and aᵀv_k (c × d), then Σ_k (aᵀv_k)(ξ̃_k E)/s_k and E − V_D ξ̃ E.
        let left_input = product(left.transpose(), input.as_ref());
        let seen = product(self.a.transpose(), right.as_ref());
        let direct = Mat::<f64>::from_fn(nc, nc, |o, c| {
            let statics: c64 = (0..d)
                .map(|k| seen[(o, k)] * left_input[(k, c)] / removed[k].value)
                .sum();
            k_h * (f64::from(u8::from(o == c)) + statics.re)
        });
        input -= product(right.as_ref(), left_input.as_ref());
        let radius = self
            .lambda
            .iter()
            .chain(&values)
            .map(|l| l.norm())
            .fold(0.0, f64::max);
        let retained_radius = values
            .iter()
            .map(|l| l.norm())
            .filter(|&m| m <= cut)
            .fold(0.0, f64::max);
        let upper: Vec<usize> = (0..np).filter(|&i| self.partner[i] >= i).collect();
        let rows_of = |m: &Mat<c64>| {
            upper
                .iter()
                .flat_map(|&i| (0..nc).map(move |c| m[(i, c)]))
                .collect()
        };
        Ok(ContactDynamics {
            contacts: nc,
            lambda: upper.iter().map(|&i| self.lambda[i]).collect(),
            weight: upper
                .iter()
                .map(|&i| if self.partner[i] == i { 1.0 } else { 2.0 })
                .collect(),
            a: rows_of(&self.a),
            b: rows_of(&change.b),
            partner: self.partner.clone(),
            upper,
            removed: d,
            removed_right: (0..np)
                .flat_map(|i| (0..d).map(move |k| (i, k)))
                .map(|(i, k)| right[(i, k)])
                .collect(),
            removed_left: (0..d)
                .flat_map(|k| (0..np).map(move |i| (k, i)))
                .map(|(k, i)| left[(i, k)])
                .collect(),
            input,
            direct,
            k_h,
            change: (change.dk, change.df),
            roots: found.roots,
            groups: found.groups,
            retained_radius,
            radius,
            spectrum,
        })
    }

    /// The modal coordinates η of the state x = [q; q̇] (module docs).
    pub fn coordinates(&self, model: &ReducedModel, x: &[f64]) -> Result<Vec<c64>, ReducedError> {
        let n = self.right.nrows();
        if x.len() != 2 * n {
            return Err(ReducedError::Shape(format!(
                "a state of {} entries for {n} generalized coordinates",
                x.len()
            )));
        }
        let c = model.point_matrices(&self.key)?.c;
        let (q, qd) = x.split_at(n);
        let times = |m: &Mat<f64>, v: &[f64]| -> Vec<f64> {
            (0..n).map(|i| (0..n).map(|j| m[(i, j)] * v[j]).sum()).collect()
        };
        let (mq, mqd, cq) = (times(&model.mass, q), times(&model.mass, qd), times(&c, q));
        // Yᴴ(Cq + Mq̇) and Yᴴ(Mq) in one product.
        let rhs = Mat::<c64>::from_fn(n, 2, |r, j| {
            c64::new(if j == 0 { cq[r] + mqd[r] } else { mq[r] }, 0.0)
        });
        let mut out = Mat::<c64>::zeros(self.poles(), 2);
        matmul(
            out.as_mut(),
            Accum::Replace,
            self.left.adjoint(),
            rhs.as_ref(),
            c64::new(1.0, 0.0),
            Par::Seq,
        );
        Ok((0..self.poles())
            .map(|k| out[(k, 0)] + self.lambda[k] * out[(k, 1)])
            .collect())
    }

    /// The state x = [q; q̇] of modal coordinates `eta` (the real part: a real state's
    /// coordinates come in conjugates).
    pub fn state(&self, eta: &[c64]) -> Vec<f64> {
        let n = self.right.nrows();
        let coords = Mat::<c64>::from_fn(eta.len(), 2, |k, j| {
            if j == 0 {
                eta[k]
            } else {
                eta[k] * self.lambda[k]
            }
        });
        let out = product(self.right.as_ref(), coords.as_ref());
        (0..2 * n).map(|r| out[(r % n, r / n)].re).collect()
    }

    /// Right and left vectors of `roots[k]` (its group among `groups`, its share of a pole it
    /// coincides with), refined by [`ContactBase::refine`].
    pub(super) fn refined_vectors(
        &self,
        roots: &[Root],
        k: usize,
        groups: &[Vec<usize>],
        local: Option<&LocalSums<'_>>,
        change: &Change,
    ) -> Result<(Vec<c64>, Vec<c64>), ReducedError> {
        let root = &roots[k];
        let own = [root.pole];
        let group: &[usize] = root.group.map_or(&own, |g| &groups[g]);
        let share = coincident_share(roots, k);
        let found = self.root_vectors(root.value, group, share, local, change)?;
        self.refine(root.value, group, local, &change.b, found)
    }

    /// Right and left vectors of the changed problem at root `s` of `group` (module docs),
    /// each 2N coefficients over the base's modes.
    pub(super) fn root_vectors(
        &self,
        s: c64,
        group: &[usize],
        share: (usize, usize),
        local: Option<&LocalSums<'_>>,
        change: &Change,
    ) -> Result<(Vec<c64>, Vec<c64>), ReducedError> {
        let (np, nc, k) = (self.poles(), self.a.ncols(), group.len());
        let zero = c64::new(0.0, 0.0);
        let problem = self.group_problem(s, group, local, change)?;
        let u = null_vector(&problem.small, share, NULL_TOL * s.norm())?;
        let t = null_vector(&problem.small.transpose().to_owned(), share, NULL_TOL * s.norm())?;
        let w: Vec<c64> = (0..nc)
            .map(|c| -(0..k).map(|l| problem.z[(c, l)] * u[l]).sum::<c64>())
            .collect();
        let b_s = Mat::<c64>::from_fn(nc, k, |c, l| change.b[(group[l], c)]);
        let z_left = solve_small(problem.ig.transpose().to_owned().as_ref(), b_s.as_ref())?;
        let tau: Vec<c64> = (0..nc)
            .map(|c| (0..k).map(|l| z_left[(c, l)] * t[l]).sum::<c64>())
            .collect();
        // B w and A τ in two products, then the divisions by s − λ_i.
        let column = |x: &[c64]| Mat::<c64>::from_fn(nc, 1, |c, _| x[c]);
        let bw = product(change.b.as_ref(), column(&w).as_ref());
        let at = product(self.a.as_ref(), column(&tau).as_ref());
        let (mut v, mut xi) = (vec![zero; np], vec![zero; np]);
        for i in 0..np {
            let d = s - self.lambda[i];
            if d != zero {
                let inv = -d.inv();
                (v[i], xi[i]) = (bw[(i, 0)] * inv, at[(i, 0)] * inv);
            } else if !group.contains(&i) && (bw[(i, 0)] != zero || at[(i, 0)] != zero) {
                return Err(ReducedError::Eigen(format!(
                    "contact update: the root {s:.6e} coincides with a pole outside its group"
                )));
            }
        }
        for (j, &i) in group.iter().enumerate() {
            (v[i], xi[i]) = (-u[j], t[j]);
        }
        Ok((v, xi))
    }
}

/// The clusters of `roots` (indices): the roots of one group, and chains of roots closer than
/// `gap` (relative) to each other.
fn clusters(roots: &[Root], gap: f64) -> Vec<Vec<usize>> {
    let mut cluster_of: Vec<usize> = (0..roots.len()).collect();
    fn find(c: &mut [usize], mut k: usize) -> usize {
        while c[k] != k {
            c[k] = c[c[k]];
            k = c[k];
        }
        k
    }
    let join = |c: &mut Vec<usize>, k: usize, l: usize| {
        let (a, b) = (find(c, k), find(c, l));
        c[a.max(b)] = a.min(b);
    };
    // Close roots have close imaginary parts: a sweep over the roots sorted by Im s.
    let mut order: Vec<usize> = (0..roots.len()).collect();
    order.sort_by(|&k, &l| roots[k].value.im.total_cmp(&roots[l].value.im));
    for (p, &k) in order.iter().enumerate() {
        let s = roots[k].value;
        let reach = gap * s.norm();
        for &l in order[p + 1..]
            .iter()
            .take_while(|&&l| roots[l].value.im - s.im <= reach)
        {
            if (roots[l].value - s).norm_sqr() <= reach * reach {
                join(&mut cluster_of, k, l);
            }
        }
    }
    let mut first_of_group = std::collections::HashMap::new();
    for (k, root) in roots.iter().enumerate() {
        if let Some(g) = root.group {
            let first = *first_of_group.entry(g).or_insert(k);
            join(&mut cluster_of, first, k);
        }
    }
    let mut members: Vec<Vec<usize>> = vec![Vec::new(); roots.len()];
    for k in 0..roots.len() {
        let c = find(&mut cluster_of, k);
        members[c].push(k);
    }
    members.retain(|m| !m.is_empty());
    members
}

/// Scales the left vectors of the roots `roots` (the columns of `left`, as the right vectors
/// are those of `right`) so that ξ̃_k v_l = δ_kl within each cluster of roots closer than `gap`
/// (relative; between clusters it holds by the distinct eigenvalues, up to the vectors'
/// residuals over the distance): ξ̃ = G⁻¹ξ with the cluster's Gram matrix $G_{kl} = \xi_k v_l$.
pub(super) fn biorthonormalize(
    roots: &[Root],
    right: MatRef<'_, c64>,
    mut left: MatMut<'_, c64>,
    gap: f64,
) -> Result<(), ReducedError> {
    let np = right.nrows();
    for cluster in clusters(roots, gap) {
        if let [k] = cluster[..] {
            let dot: c64 = left
                .as_ref()
                .col(k)
                .iter()
                .zip(right.col(k).iter())
                .map(|(l, r)| l * r)
                .sum();
            let scale = dot.inv();
            left.as_mut().col_mut(k).iter_mut().for_each(|l| *l *= scale);
            continue;
        }
        let cols = |m: MatRef<'_, c64>| Mat::<c64>::from_fn(np, cluster.len(), |i, q| m[(i, cluster[q])]);
        let (xi, v) = (cols(left.as_ref()), cols(right));
        let gram = product(xi.transpose(), v.as_ref());
        let inv = inverse(gram.as_ref()).map_err(|_| {
            ReducedError::Eigen(format!(
                "contact update: the roots near {:.6e} are defective",
                roots[cluster[0]].value
            ))
        })?;
        let scaled = product(xi.as_ref(), inv.transpose());
        for (p, &m) in cluster.iter().enumerate() {
            left.as_mut().col_mut(m).copy_from(scaled.col(p));
        }
    }
    if left
        .as_ref()
        .col_iter()
        .any(|c| c.iter().any(|z| !(z.re.is_finite() && z.im.is_finite())))
    {
        return Err(ReducedError::Eigen(
            "contact update: the roots' left vectors are not finite".into(),
        ));
    }
    Ok(())
}

impl ContactDynamics {
    /// The band's spectrum at the point.
    pub fn spectrum(&self) -> &ReducedSpectrum {
        &self.spectrum
    }

    /// Number of roots removed by the truncation.
    pub fn removed(&self) -> usize {
        self.removed
    }

    /// Removes the part of `eta` in the span of the removed roots.
    pub fn project(&self, eta: &mut [c64]) {
        let (np, d) = (eta.len(), self.removed);
        if d == 0 {
            return;
        }
        let one = c64::new(1.0, 0.0);
        let mut coords = Mat::<c64>::zeros(d, 1);
        matmul(
            coords.as_mut(),
            Accum::Replace,
            MatRef::from_row_major_slice(&self.removed_left, d, np),
            MatRef::from_column_major_slice(eta, np, 1),
            one,
            Par::Seq,
        );
        matmul(
            MatMut::from_column_major_slice_mut(eta, np, 1),
            Accum::Add,
            MatRef::from_row_major_slice(&self.removed_right, np, d),
            coords.as_ref(),
            -one,
            Par::Seq,
        );
    }

    /// The contact displacements $A^T\eta$ (real) of the upper coordinates `v`.
    fn seen(&self, v: &[c64]) -> Vec<f64> {
        let nc = self.contacts;
        let mut seen = vec![0.0; nc];
        for ((row, vi), w) in self.a.chunks_exact(nc).zip(v).zip(&self.weight) {
            for (s, a) in seen.iter_mut().zip(row) {
                *s += w * (a.re * vi.re - a.im * vi.im);
            }
        }
        seen
    }

    /// `out` = (Λ − B Aᵀ) v on the upper coordinates.
    fn apply(&self, v: &[c64], out: &mut [c64]) {
        let nc = self.contacts;
        let seen = self.seen(v);
        for (((o, row), vi), l) in out
            .iter_mut()
            .zip(self.b.chunks_exact(nc))
            .zip(v)
            .zip(&self.lambda)
        {
            let coupled: c64 = row.iter().zip(&seen).map(|(b, s)| b * s).sum();
            *o = l * vi - coupled;
        }
    }

    /// The full coordinates from the upper ones.
    fn expand(&self, half: &[c64], full: &mut [c64]) {
        for (&i, h) in self.upper.iter().zip(half) {
            full[i] = *h;
            full[self.partner[i]] = h.conj();
        }
    }

    /// One step of size `h` (s) with the inputs `r` (m) held constant. Returns false, and keeps
    /// `eta`, when the new state would not be finite; an error when the series does not converge
    /// even in short substeps. `projected`: `eta` has no part in the removed roots' span (it is
    /// the end of a step of these dynamics), so the step need not project it first.
    pub fn step(&self, eta: &mut [c64], r: &[f64], h: f64, projected: bool) -> Result<bool, ReducedError> {
        let force: Vec<c64> = self
            .upper
            .iter()
            .map(|&i| r.iter().enumerate().map(|(c, rc)| self.input[(i, c)] * rc).sum())
            .collect();
        // The retained roots set the substeps; the removed ones, whose rounding grows by up to
        // e^(τ|s|) in a substep τ, at most PROJECT_THETA between projections.
        let by_retained = (h * self.retained_radius / THETA).ceil();
        let by_removed = (h * self.radius / PROJECT_THETA).ceil();
        let substeps = by_retained.max(by_removed).max(1.0) as usize;
        for refine in [1, 4, 16] {
            if let Some(next) = self.series_steps(eta, &force, h, substeps * refine, projected) {
                if next.iter().any(|v| !(v.re.is_finite() && v.im.is_finite())) {
                    return Ok(false);
                }
                eta.copy_from_slice(&next);
                return Ok(true);
            }
        }
        Err(ReducedError::Eigen(format!(
            "the step of {h:e} s: the Taylor series of the contact update's dynamics did not converge in {} substeps",
            16 * substeps
        )))
    }

    /// `eta` advanced over `h` in `substeps` Taylor substeps with the (upper) forcing `force`, or
    /// None when a substep's series does not converge within [`MAX_TERMS`].
    fn series_steps(
        &self,
        eta: &[c64],
        force: &[c64],
        h: f64,
        substeps: usize,
        projected: bool,
    ) -> Option<Vec<c64>> {
        let zero = c64::new(0.0, 0.0);
        let nu = self.upper.len();
        let tau = h / substeps as f64;
        let mut full = eta.to_vec();
        if !projected {
            self.project(&mut full);
        }
        let mut state: Vec<c64> = self.upper.iter().map(|&i| full[i]).collect();
        let (mut term, mut next) = (vec![zero; nu], vec![zero; nu]);
        let norm = |v: &[c64]| v.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt();
        let turn = tau * self.radius;
        let mut turned = 0.0;
        for substep in 0..substeps {
            self.apply(&state, &mut next);
            for i in 0..nu {
                term[i] = (next[i] + force[i]) * tau;
            }
            let mut sum: Vec<c64> = state.iter().zip(&term).map(|(s, t)| s + t).collect();
            let mut last = norm(&term);
            let scale = norm(&state).max(last);
            let mut converged = false;
            for k in 2..=MAX_TERMS {
                self.apply(&term, &mut next);
                let factor = tau / k as f64;
                for i in 0..nu {
                    term[i] = next[i] * factor;
                    sum[i] += term[i];
                }
                let size = norm(&term);
                if size + last <= SERIES_TOL * scale {
                    converged = true;
                    break;
                }
                last = size;
            }
            if !converged {
                return None;
            }
            state = sum;
            turned += turn;
            if turned + turn > PROJECT_THETA || substep + 1 == substeps {
                self.expand(&state, &mut full);
                self.project(&mut full);
                state = self.upper.iter().map(|&i| full[i]).collect();
                turned = 0.0;
            }
        }
        Some(full)
    }

    /// Contact force fluctuations ΔN (N) at the state `eta` and inputs `r`.
    pub fn outputs(&self, eta: &[c64], r: &[f64]) -> Vec<f64> {
        let half: Vec<c64> = self.upper.iter().map(|&i| eta[i]).collect();
        let seen = self.seen(&half);
        (0..self.contacts)
            .map(|o| {
                let direct: f64 = r.iter().enumerate().map(|(c, rc)| self.direct[(o, c)] * rc).sum();
                direct - self.k_h * seen[o]
            })
            .collect()
    }
}
