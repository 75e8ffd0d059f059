//! Eigenvalues of the reduced model after a change of its contact terms alone (`mu`, `sliding`,
//! `wheel_load`), from one eigen-decomposition at a base point instead of a new dense solve.
//!
//! The contact springs and the friction coupling are of rank one per contact: with the normal
//! rows g_c and the sliding rows h_c (see [`super::ReducedModel`]), the stiffness at contact
//! stiffness k_H and effective friction coefficient μ is $K = K_0 + \delta_k \sum_c g_c^T g_c -
//! \delta_f \sum_c h_c^T g_c$ with δ_k = k_H − k_{H,0} and δ_f = μ k_H − μ_0 k_{H,0}: a change of
//! rank c (the number of contacts). With the eigentriples (λ_i, x_i, y_i) of the base problem
//! (all 2N, y_i^H(2λ_i M + C)x_i = 1), the resolvent is $Q(s)^{-1} = \sum_i x_i y_i^H/(s-\lambda_i)$,
//! so s is an eigenvalue of the changed problem exactly when
//!
//! $\det(I_c + G(s)) = 0$, $G(s) = \sum_i a_i b_i^T/(s - \lambda_i)$, $a_i = g\,x_i$,
//! $b_i^T = y_i^H(\delta_k g^T - \delta_f h^T)$,
//!
//! a c × c determinant (c = 4) instead of a 2N-dimensional eigenproblem. Each root is found near
//! its base pole ([`roots`]). The base is taken without friction (μ = 0), where the problem is
//! symmetric and its eigenvectors well conditioned. A change that fails to converge or fails the
//! checks below is an error, on which callers solve the point in full. The expansion of a base is
//! checked by the moment
//! identities $\sum_i a_i (g y_i)^H = 0$ and $\sum_i \lambda_i a_i (g y_i)^H = g M^{-1} g^T$, every
//! result by the trace identities of the state matrix A and its inverse: $\sum s = \sum \lambda$,
//! $\sum s^2 = \sum \lambda^2 - 2\,\mathrm{tr}(M^{-1}\Delta K)$ (weighted to the high roots) and
//! $\sum 1/s = -\mathrm{tr}(K^{-1}C)$ (to the low ones; with the Woodbury formula a c × c
//! expression).

mod cache;
mod checks;
mod derivatives;
mod local;
mod modal_form;
mod modes;
mod resolvent;
mod roots;
mod stepping;

pub use cache::{CacheCounts, ContactCache};
pub use derivatives::contact_derivatives_cover;
pub use modal_form::{FormInputs, UpdateModalForm};
pub use stepping::ContactDynamics;

use super::{ReducedError, ReducedModel};
use crate::model::{Parameters, SPECS};
use crate::stability::{solve_qep_symmetric, QepEigen};
use crate::system::CONTACT_STIFFNESS;
use faer::{c64, Mat};
use local::{LocalExpansions, LocalSums};
use std::sync::OnceLock;

/// Parameters a contact update may change; every other one is the base's.
pub const CONTACT_PARAMETERS: &[&str] = &["mu", "sliding", "wheel_load"];
/// Base eigenvalues closer than this (relative to |λ|) are bi-orthogonalized as a group.
const GROUP_GAP: f64 = 1e-6;
/// Relative tolerance of the trace identities …
const IDENTITY_TOL: f64 = 1e-8;
/// … and of the moment identities (sums of terms that cancel, whose rounding grows with the
/// condition of the base eigenvectors).
const MOMENT_TOL: f64 = 1e-5;
/// Largest relative mismatch accepted between the reduced contact matrices and their rank-one
/// forms $\sum_c g_c^T g_c$, $\sum_c h_c^T g_c$.
const RANK_TOL: f64 = 1e-9;

/// What one update did (for benchmarks and diagnostics).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct UpdateStats {
    /// Poles that move (the others are exact eigenvalues of the changed problem too).
    pub active: usize,
    /// Groups of poles solved together, and the size of the largest.
    pub clusters: usize,
    pub largest_cluster: usize,
    /// Sweeps of the fixed-point iteration.
    pub sweeps: usize,
    /// Evaluations of the secular function (over all sweeps) served by the local expansions,
    /// and by the sums over all poles.
    pub local_rows: usize,
    pub full_rows: usize,
}

/// One eigen-decomposition of the reduced model at a base point, reduced to what contact updates
/// need: the 2N base eigenvalues and the contact components of their vectors (a few numbers per
/// mode, not the vectors).
#[derive(Clone, Debug)]
pub struct ContactBase {
    /// The base point.
    key: Parameters,
    k_h: f64,
    /// μ_eff k_H at the base.
    friction: f64,
    /// Whether the contact springs are a term of the model (else k_H enters the friction only).
    contact_term: bool,
    /// All 2N base eigenvalues (rad/s), both members of each pair.
    lambda: Vec<c64>,
    /// Index of the conjugate of each pole (itself for a real one).
    partner: Vec<usize>,
    /// $a_i = g x_i$ (2N × c).
    a: Mat<c64>,
    /// The right vectors $x_i$ (N × 2N), for the modes of an update ([`ContactBase::band_modes`]),
    /// and the left vectors $y_i$, for the modal coordinates of a state ([`ContactBase::coordinates`]).
    right: Mat<c64>,
    left: Mat<c64>,
    /// $g\bar y_i$ and $h\bar y_i$ (2N × c): $b_i = \delta_k\,g\bar y_i - \delta_f\,h\bar y_i$.
    yg: Mat<c64>,
    yh: Mat<c64>,
    /// g M⁻¹ gᵀ and g M⁻¹ hᵀ (c × c), for the moment and trace identities.
    mass_gg: Mat<f64>,
    mass_gh: Mat<f64>,
    sum: c64,
    sum_sq: c64,
    scale: f64,
    scale_sq: f64,
    /// $g K_0^{-1} [g^T\ h^T]$ and $(K_0^{-1}g^T)^T C K_0^{-1}[g^T\ h^T]$ (c × 2c), for
    /// $\sum 1/s - \sum 1/\lambda = \mathrm{tr}((I + P_1 D)^{-1} P_2 D)$, $D = [\delta_k I; -\delta_f I]$.
    flex: Mat<f64>,
    flex_damped: Mat<f64>,
    sum_inv: c64,
    scale_inv: f64,
    /// Local expansions of the secular function about the poles, once built
    /// ([`ContactBase::expand`]).
    local: OnceLock<LocalExpansions>,
}

impl ReducedModel {
    /// The base of contact updates at `point`'s track parameters and wheel load without friction
    /// (μ = 0: the problem is symmetric; with friction the repeated modes of the axisymmetric
    /// wheels turn into nearly defective pairs, whose eigenvectors expand the resolvent poorly):
    /// one dense eigen-solve for the right vectors, clusters refined, whose conjugates are the
    /// left vectors ([`crate::stability::solve_qep_symmetric`]). Fails when the model's
    /// contact matrices are not of the rank-one form the update needs (e.g. matrices from
    /// elsewhere) or the base vectors fail the moment identities.
    pub fn contact_base(&self, point: &Parameters) -> Result<ContactBase, ReducedError> {
        let mut key = point.clone();
        key.mu = 0.0;
        let pm = self.point_matrices(&key)?;
        let contact_term = self.check_contact_rank()?;
        let eig = solve_qep_symmetric(self.mass.as_ref(), pm.c.as_ref(), pm.k.as_ref())
            .map_err(|e| ReducedError::Eigen(e.to_string()))?;
        let eig = biorthogonal_groups(eig, &self.mass, &pm.c);
        let mut base = ContactBase::from_eigen(self, key, (pm.k_h, pm.mu_eff), contact_term, &eig)?;
        base.flexibilities(self, &pm.k, &pm.c)?;
        base.check_moments(self)?;
        base.expand();
        Ok(base)
    }

    /// Checks that the contact stiffness term and the friction coupling are $\sum_c g_c^T g_c$
    /// and $\sum_c h_c^T g_c$; returns whether the contact stiffness is a term at all.
    fn check_contact_rank(&self) -> Result<bool, ReducedError> {
        let (g, h) = (&self.normal_rows, &self.tangent_rows);
        let mismatch = |m: &Mat<f64>, left: &Mat<f64>| {
            let lr = super::dense::mul(left.transpose(), g.as_ref());
            ((m - &lr).norm_l2(), m.norm_l2().max(lr.norm_l2()))
        };
        let (e, s) = mismatch(&self.friction, h);
        if e > RANK_TOL * s {
            return Err(ReducedError::Eigen(format!(
                "contact update: the friction coupling is not the product of the sliding and normal rows (relative mismatch {:.1e})",
                e / s
            )));
        }
        let term = self.stiffness_terms.iter().find(|(n, _)| n == CONTACT_STIFFNESS);
        if let Some((_, kc)) = term {
            let (e, s) = mismatch(kc, g);
            if e > RANK_TOL * s {
                return Err(ReducedError::Eigen(format!(
                    "contact update: the contact stiffness term is not the product of the normal rows (relative mismatch {:.1e})",
                    e / s
                )));
            }
        }
        Ok(term.is_some())
    }
}

impl ContactBase {
    fn from_eigen(
        model: &ReducedModel,
        key: Parameters,
        (k_h, mu_eff): (f64, f64),
        contact_term: bool,
        eig: &[QepEigen],
    ) -> Result<ContactBase, ReducedError> {
        let (g, h) = (&model.normal_rows, &model.tangent_rows);
        let nc = g.nrows();
        let poles: usize = eig.iter().map(|e| if e.real { 1 } else { 2 }).sum();
        let (mut lambda, mut partner) = (Vec::with_capacity(poles), Vec::with_capacity(poles));
        let mut a = Mat::<c64>::zeros(poles, nc);
        let mut yg = Mat::<c64>::zeros(poles, nc);
        let mut yh = Mat::<c64>::zeros(poles, nc);
        let mut right = Mat::<c64>::zeros(g.ncols(), poles);
        let mut left = Mat::<c64>::zeros(g.ncols(), poles);
        for e in eig {
            let i = lambda.len();
            for r in 0..g.ncols() {
                (right[(r, i)], left[(r, i)]) = (e.x[r], e.y[r]);
                if !e.real {
                    (right[(r, i + 1)], left[(r, i + 1)]) = (e.x[r].conj(), e.y[r].conj());
                }
            }
            for c in 0..nc {
                let (mut ax, mut gy, mut hy) = (c64::new(0.0, 0.0), c64::new(0.0, 0.0), c64::new(0.0, 0.0));
                for r in 0..g.ncols() {
                    ax += e.x[r] * g[(c, r)];
                    gy += e.y[r].conj() * g[(c, r)];
                    hy += e.y[r].conj() * h[(c, r)];
                }
                (a[(i, c)], yg[(i, c)], yh[(i, c)]) = (ax, gy, hy);
                if !e.real {
                    (a[(i + 1, c)], yg[(i + 1, c)], yh[(i + 1, c)]) = (ax.conj(), gy.conj(), hy.conj());
                }
            }
            lambda.push(e.lambda);
            if e.real {
                partner.push(i);
            } else {
                lambda.push(e.lambda.conj());
                partner.extend([i + 1, i]);
            }
        }
        let sum_inv = lambda.iter().map(|l| l.inv()).sum();
        let scale_inv = lambda.iter().map(|l| l.norm().recip()).sum();
        let sum = lambda.iter().sum();
        let sum_sq = lambda.iter().map(|l| l * l).sum();
        let scale = lambda.iter().map(|l| l.norm()).sum();
        let scale_sq = lambda.iter().map(|l| l.norm_sqr()).sum();
        Ok(ContactBase {
            key,
            k_h,
            friction: mu_eff * k_h,
            contact_term,
            mass_gg: mass_flexibility(model, g)?,
            mass_gh: mass_flexibility(model, h)?,
            lambda,
            partner,
            a,
            right,
            left,
            yg,
            yh,
            sum,
            sum_sq,
            scale,
            scale_sq,
            flex: Mat::zeros(0, 0),
            flex_damped: Mat::zeros(0, 0),
            sum_inv,
            scale_inv,
            local: OnceLock::new(),
        })
    }

    /// Builds the local expansions of the secular function about the poles (once; see
    /// [`local`]): the cost of a few updates (0.2–0.3 s on the default model, 2–3 % of its
    /// base), after which an update evaluates the secular function at most roots from a few
    /// dozen terms instead of a sum over all poles. [`ReducedModel::contact_base`] builds them.
    pub fn expand(&self) {
        self.local
            .get_or_init(|| LocalExpansions::new(&self.lambda, &self.partner, &self.a, &self.yg, &self.yh));
    }

    /// This base without its local expansions (its updates take the sums over all poles), for
    /// comparisons.
    pub fn without_expansions(&self) -> ContactBase {
        let mut plain = self.clone();
        plain.local.take();
        plain
    }

    /// Whether `point` differs from the base in the contact parameters alone.
    pub fn covers(&self, point: &Parameters) -> bool {
        same_track(point, &self.key)
    }

    /// Relative change of the contact stiffness k_H from the base to `point`.
    pub fn load_change(&self, point: &Parameters) -> f64 {
        crate::contact::contact_stiffness(point) / self.k_h - 1.0
    }

    /// A measure of how far `point`'s contact terms are from the base's: |Δ(μ_eff k_H)| + |Δk_H|
    /// relative to the base's k_H.
    pub fn distance(&self, point: &Parameters) -> f64 {
        let k_h = crate::contact::contact_stiffness(point);
        let mu_eff = if point.sliding != 0.0 { point.mu } else { 0.0 };
        ((mu_eff * k_h - self.friction).abs() + (k_h - self.k_h).abs()) / self.k_h
    }

    /// Number of base poles (2N).
    pub fn poles(&self) -> usize {
        self.lambda.len()
    }

    /// Memory held (bytes), mostly the right and left vectors (N × 2N complex each) and the
    /// local expansions.
    pub fn footprint(&self) -> usize {
        let complex = std::mem::size_of::<c64>();
        let vectors = 2 * self.right.nrows() * self.right.ncols() + 4 * self.a.nrows() * self.a.ncols();
        vectors * complex + self.local.get().map_or(0, LocalExpansions::footprint)
    }

    /// All 2N eigenvalues (rad/s) of the reduced model at `point`, which must differ from the base
    /// in the contact parameters alone (and lie in the model's box).
    pub fn eigenvalues(
        &self,
        model: &ReducedModel,
        point: &Parameters,
    ) -> Result<(Vec<c64>, UpdateStats), ReducedError> {
        let change = self.change(model, point)?;
        let (roots, stats) = self.roots(&change)?;
        Ok((roots.roots.iter().map(|r| r.value).collect(), stats))
    }

    /// The change from the base to `point` (refused unless it is a contact update in the box).
    fn change(&self, model: &ReducedModel, point: &Parameters) -> Result<Change, ReducedError> {
        if !self.covers(point) {
            return Err(ReducedError::Eigen(
                "contact update: the point changes more than mu, sliding and wheel_load".into(),
            ));
        }
        model.param_box.check(point, &model.nominal)?;
        let k_h = crate::contact::contact_stiffness(point);
        let mu_eff = if point.sliding != 0.0 { point.mu } else { 0.0 };
        let dk = if self.contact_term { k_h - self.k_h } else { 0.0 };
        let df = mu_eff * k_h - self.friction;
        let nc = self.a.ncols();
        let b = Mat::from_fn(self.poles(), nc, |i, c| {
            self.yg[(i, c)] * dk - self.yh[(i, c)] * df
        });
        Ok(Change { dk, df, b })
    }

    /// The roots of the change, checked by the trace identities.
    fn roots(&self, change: &Change) -> Result<(roots::Roots, UpdateStats), ReducedError> {
        self.roots_from(change, self.local_sums(change).as_ref(), None)
    }

    /// The roots of the change with its local sums `local` (see [`ContactBase::local_sums`]),
    /// from the roots `start` of a nearby change (see [`roots::solve`]); when those fail the
    /// checks, from the poles.
    fn roots_from(
        &self,
        change: &Change,
        local: Option<&LocalSums<'_>>,
        start: Option<&[roots::Root]>,
    ) -> Result<(roots::Roots, UpdateStats), ReducedError> {
        let solve = |start| -> Result<_, ReducedError> {
            let (roots, stats) = roots::solve(&self.lambda, &self.partner, &self.a, &change.b, local, start)?;
            let values: Vec<c64> = roots.roots.iter().map(|r| r.value).collect();
            self.check_traces(&values, change.dk, change.df)?;
            Ok((roots, stats))
        };
        match start {
            Some(start) => solve(Some(start)).or_else(|_| solve(None)),
            None => solve(None),
        }
    }

    /// The local expansions combined for `change`, when built.
    fn local_sums(&self, change: &Change) -> Option<LocalSums<'_>> {
        self.local
            .get()
            .map(|e| LocalSums::new(e, &self.a, &change.b, change.dk, change.df))
    }

    /// The eigenvalues with Im λ > 0 in the model's band at `point`, by increasing frequency (as
    /// [`ReducedModel::band_eigenvalues`]).
    pub fn band_eigenvalues(
        &self,
        model: &ReducedModel,
        point: &Parameters,
    ) -> Result<Vec<c64>, ReducedError> {
        let (values, _) = self.eigenvalues(model, point)?;
        Ok(super::select::in_band(values, model.band_hz))
    }
}

/// A change of the contact terms: δ_k, δ_f and the rows $b_i$ (2N × c) of the module docs.
struct Change {
    dk: f64,
    df: f64,
    b: Mat<c64>,
}

/// $g M^{-1} r^T$ for the normal rows g and `rows` r of `model`: $(L^{-1}g^T)^T(L^{-1}r^T)$.
fn mass_flexibility(model: &ReducedModel, rows: &Mat<f64>) -> Result<Mat<f64>, ReducedError> {
    let l = super::state_eigen::mass_factor(model.mass.as_ref())?;
    let solve = |m: &Mat<f64>| {
        let mut t = m.transpose().to_owned();
        faer::linalg::triangular_solve::solve_lower_triangular_in_place(
            l.as_ref(),
            t.as_mut(),
            faer::Par::Seq,
        );
        t
    };
    Ok(super::dense::mul(
        solve(&model.normal_rows).transpose(),
        solve(rows).as_ref(),
    ))
}

/// Whether `a` and `b` differ in the contact parameters alone.
pub fn same_track(a: &Parameters, b: &Parameters) -> bool {
    SPECS
        .iter()
        .filter(|s| !CONTACT_PARAMETERS.contains(&s.name))
        .all(|s| a.get(s.name) == b.get(s.name))
}

/// Eigentriples with their left vectors bi-orthogonalized within each group of nearly equal
/// eigenvalues: $y_k^H((\lambda_k + \lambda_l)M + C)x_l = \delta_{kl}$ (computed one by one, the
/// vectors of an exactly repeated eigenvalue need not be).
fn biorthogonal_groups(mut eig: Vec<QepEigen>, m: &Mat<f64>, c: &Mat<f64>) -> Vec<QepEigen> {
    eig.sort_by(|p, q| {
        p.lambda
            .im
            .total_cmp(&q.lambda.im)
            .then(p.lambda.re.total_cmp(&q.lambda.re))
    });
    let mut start = 0;
    while start < eig.len() {
        let mut end = start + 1;
        while end < eig.len()
            && (eig[end].lambda - eig[end - 1].lambda).norm() <= GROUP_GAP * eig[end].lambda.norm()
        {
            end += 1;
        }
        if end - start > 1 {
            orthogonalize_group(&mut eig[start..end], m, c);
        }
        start = end;
    }
    eig
}

fn orthogonalize_group(group: &mut [QepEigen], m: &Mat<f64>, c: &Mat<f64>) {
    let k = group.len();
    let n = m.nrows();
    let times = |a: &Mat<f64>, x: &faer::Col<c64>| -> Vec<c64> {
        (0..n).map(|i| (0..n).map(|j| x[j] * a[(i, j)]).sum()).collect()
    };
    let mx: Vec<Vec<c64>> = group.iter().map(|e| times(m, &e.x)).collect();
    let cx: Vec<Vec<c64>> = group.iter().map(|e| times(c, &e.x)).collect();
    let gram = Mat::<c64>::from_fn(k, k, |p, q| {
        let lam = group[p].lambda + group[q].lambda;
        (0..n)
            .map(|i| group[p].y[i].conj() * (mx[q][i] * lam + cx[q][i]))
            .sum()
    });
    // Y' = Y G^{-H}: the new y_p^H = Σ_q (G^{-1})_{pq} y_q^H.
    let Ok(inv) = roots::inverse(gram.as_ref()) else {
        return;
    };
    let ys: Vec<faer::Col<c64>> = group.iter().map(|e| e.y.clone()).collect();
    for (p, e) in group.iter_mut().enumerate() {
        e.y = faer::Col::from_fn(n, |i| (0..k).map(|q| inv[(p, q)].conj() * ys[q][i]).sum());
    }
}
