//! Linear dynamics of the reduced model for the FMU, driven by the wheels' irregularities.
//!
//! State $x = [q; \dot q]$ (2N), inputs $r_c$ (m, one per contact: an irregularity that pushes the
//! wheel and the rail apart, i.e. interpenetration added to the contact spring), outputs the normal
//! contact force fluctuations $\Delta N_c$ (N, compression positive):
//!
//! $\Delta N_c = k_H (r_c - g_c)$, $g_c = n_c^T(u_{wheel} - u_{rail}) = $ `normal_rows[c]`·q.
//!
//! The wheel receives $\Delta N_c\, n_c - \mu_{eff}\Delta N_c\, t_c$ (normal push and the friction
//! increment, opposite to the sliding direction t), the rail the opposite. The parts in $g_c$ are
//! the contact spring in K and the friction matrix $K_f = \mu_{eff} k_H F$ of `system.rs`; the parts
//! in $r_c$ are the generalized force $(n^T_{rows,c} - \mu_{eff} t^T_{rows,c})\, k_H r_c$. Hence
//!
//! $\dot x = A x + B r$, $A = \begin{bmatrix}0 & I\\ -M^{-1}(K-K_f) & -M^{-1}C\end{bmatrix}$,
//! $B = \begin{bmatrix}0\\ M^{-1}(N_{rows} - \mu_{eff} T_{rows})^T k_H\end{bmatrix}$,
//! $\Delta N = C_y x + D r$, $C_y = [-k_H N_{rows},\ 0]$, $D = k_H I$.
//!
//! For inputs held constant over a step h the exact update is $x^+ = \Phi x + \Gamma r$ with
//! $[\Phi\ \Gamma] $ the top block row of $\exp(h[[A, B],[0, 0]])$; the state is scaled by
//! diag(ω_s I, I) and the inputs by a constant first so that the augmented matrix is balanced.

use super::state_eigen::{mass_factor, state_eigen, StateEigen};
use super::{dense, expm, truncate, ReducedError, ReducedModel};
use crate::model::Parameters;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};

/// The continuous-time state-space form at one parameter point.
#[derive(Clone, Debug)]
pub struct StateSpace {
    pub a: Mat<f64>,
    pub b: Mat<f64>,
    pub c: Mat<f64>,
    pub d: Mat<f64>,
    /// ω_s (rad/s): square root of the 1-norm of $M^{-1}(K - K_f)$, used to balance.
    pub omega_scale: f64,
    pub k_h: f64,
    pub mu_eff: f64,
    /// Eigenvalues removed by [`StateSpace::truncate_above`] (0 before).
    pub dropped: usize,
    /// Largest Re λ of the removed eigenvalues (1/s; −∞ if none).
    pub dropped_max_growth_rate: f64,
    /// Spectral projector on the removed eigenvalues, applied at every step.
    dropped_projector: Option<Mat<f64>>,
    /// Lower Cholesky factor of the reduced mass (the eigen-solve's congruence).
    pub(crate) mass_factor: Mat<f64>,
}

impl StateSpace {
    /// Builds A, B, C, D at `point` (checked against the model's box).
    pub fn new(model: &ReducedModel, point: &Parameters) -> Result<StateSpace, ReducedError> {
        let pm = model.point_matrices(point)?;
        let (n, nc) = (model.size(), model.contacts());
        let lu = dense::Lu::new(model.mass.as_ref()).ok_or(ReducedError::SingularMass)?;
        let mk = lu.solve(pm.k.as_ref());
        let mc = lu.solve(pm.c.as_ref());
        let g = Mat::from_fn(n, nc, |i, c| {
            pm.k_h * (model.normal_rows[(c, i)] - pm.mu_eff * model.tangent_rows[(c, i)])
        });
        let mg = lu.solve(g.as_ref());
        let a = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
            (true, true) => 0.0,
            (true, false) => f64::from(u8::from(j - n == i)),
            (false, true) => -mk[(i - n, j)],
            (false, false) => -mc[(i - n, j - n)],
        });
        let b = Mat::from_fn(2 * n, nc, |i, c| if i < n { 0.0 } else { mg[(i - n, c)] });
        let c = Mat::from_fn(nc, 2 * n, |c, j| {
            if j < n {
                -pm.k_h * model.normal_rows[(c, j)]
            } else {
                0.0
            }
        });
        let d = Mat::from_fn(nc, nc, |i, j| if i == j { pm.k_h } else { 0.0 });
        let norm = (0..n)
            .map(|j| (0..n).map(|i| mk[(i, j)].abs()).sum::<f64>())
            .fold(0.0, f64::max);
        let omega_scale = if norm > 0.0 && norm.is_finite() {
            norm.sqrt()
        } else {
            1.0
        };
        Ok(StateSpace {
            a,
            b,
            c,
            d,
            omega_scale,
            k_h: pm.k_h,
            mu_eff: pm.mu_eff,
            dropped: 0,
            dropped_max_growth_rate: f64::NEG_INFINITY,
            dropped_projector: None,
            mass_factor: mass_factor(model.mass.as_ref())?,
        })
    }

    /// A state-space form from its matrices (tests of the modal truncation).
    #[cfg(test)]
    pub(crate) fn from_matrices(
        a: Mat<f64>,
        b: Mat<f64>,
        c: Mat<f64>,
        d: Mat<f64>,
        omega_scale: f64,
    ) -> Self {
        let n = a.nrows() / 2;
        StateSpace {
            a,
            b,
            c,
            d,
            omega_scale,
            k_h: 1.0,
            mu_eff: 0.0,
            dropped: 0,
            dropped_max_growth_rate: f64::NEG_INFINITY,
            dropped_projector: None,
            mass_factor: Mat::identity(n, n),
        }
    }

    /// Removes the eigenvalues with $|\lambda| > 2\pi f_{cut}$ from the dynamics and keeps their
    /// part of the response quasi-statically (see [`super::truncate`]). Eigenvalues in the band
    /// are unchanged; the static gain from the inputs to the outputs is preserved.
    pub fn truncate_above(&mut self, f_cut_hz: f64) -> Result<(), ReducedError> {
        let eig = self.eigen(true)?;
        self.truncate_with(&eig, f_cut_hz)
    }

    /// Eigen-decomposition of A (with left vectors if `want_left`).
    pub(crate) fn eigen(&self, want_left: bool) -> Result<StateEigen, ReducedError> {
        state_eigen(self.a.as_ref(), self.mass_factor.as_ref(), want_left)
    }

    /// [`StateSpace::truncate_above`] with the eigen-decomposition `eig` of the current A
    /// (with left vectors).
    pub(crate) fn truncate_with(&mut self, eig: &StateEigen, f_cut_hz: f64) -> Result<(), ReducedError> {
        let dropped = truncate::dropped_above(eig, f_cut_hz)?;
        if dropped.count == 0 {
            return Ok(());
        }
        let pb = dense::mul(dropped.projector.as_ref(), self.b.as_ref());
        let gb = dense::mul(dropped.pseudo_inverse.as_ref(), self.b.as_ref());
        let cgb = dense::mul(self.c.as_ref(), gb.as_ref());
        dense::axpy(&mut self.a, -1.0, &dropped.a_part);
        dense::axpy(&mut self.b, -1.0, &pb);
        dense::axpy(&mut self.d, -1.0, &cgb);
        self.dropped = dropped.count;
        self.dropped_max_growth_rate = dropped.max_growth_rate;
        self.dropped_projector = Some(dropped.projector);
        Ok(())
    }

    /// The spectral projector on the removed eigenvalues, once truncated.
    pub(crate) fn dropped_projector(&self) -> Option<&Mat<f64>> {
        self.dropped_projector.as_ref()
    }

    /// The exact zero-order-hold discretization over a step `h` (s).
    pub fn discretize(&self, h: f64) -> Result<Discretization, ReducedError> {
        let ns = self.a.nrows();
        let n = ns / 2;
        let nc = self.b.ncols();
        let w = self.omega_scale;
        // Balanced state z = T x, T = diag(w I, I): A' = T A T⁻¹, B' = T B.
        let t = |i: usize| if i < n { w } else { 1.0 };
        let bnorm = (0..nc)
            .map(|j| (0..ns).map(|i| self.b[(i, j)].abs()).sum::<f64>())
            .fold(0.0, f64::max);
        let beta = if bnorm > 0.0 { bnorm / w } else { 1.0 };
        let aug = Mat::from_fn(ns + nc, ns + nc, |i, j| {
            if i >= ns {
                0.0
            } else if j < ns {
                h * t(i) * self.a[(i, j)] / t(j)
            } else {
                h * t(i) * self.b[(i, j - ns)] / beta
            }
        });
        let e = expm::expm(aug.as_ref())
            .ok_or_else(|| ReducedError::Eigen(format!("matrix exponential failed for h = {h}")))?;
        let mut phi = Mat::from_fn(ns, ns, |i, j| e[(i, j)] * t(j) / t(i));
        if let Some(p) = &self.dropped_projector {
            // exp(hA) is the identity on the removed subspace (A P_D = 0 there): map it to zero,
            // so that a state component in it (the initial disturbance) does not linger.
            dense::axpy(&mut phi, -1.0, p);
        }
        let gamma = Mat::from_fn(ns, nc, |i, j| e[(i, ns + j)] * beta / t(i));
        Ok(Discretization { h, phi, gamma })
    }

    /// Outputs ΔN = C x + D r.
    pub fn outputs(&self, x: &[f64], r: &[f64]) -> Vec<f64> {
        (0..self.c.nrows())
            .map(|i| {
                let cx: f64 = (0..x.len()).map(|j| self.c[(i, j)] * x[j]).sum();
                let dr: f64 = (0..r.len()).map(|j| self.d[(i, j)] * r[j]).sum();
                cx + dr
            })
            .collect()
    }
}

/// $x^+ = \Phi x + \Gamma r$ for one step size.
#[derive(Clone, Debug)]
pub struct Discretization {
    pub h: f64,
    pub phi: Mat<f64>,
    pub gamma: Mat<f64>,
}

impl Discretization {
    /// One step from `x` with inputs `r` held constant: $\Phi x + \Gamma r$ as matrix products,
    /// in which faer uses the widest vector instructions of the host (chosen at run time).
    pub fn step(&self, x: &[f64], r: &[f64]) -> Vec<f64> {
        let mut out = Mat::<f64>::zeros(x.len(), 1);
        let xs = MatRef::from_column_major_slice(x, x.len(), 1);
        let rs = MatRef::from_column_major_slice(r, r.len(), 1);
        matmul(out.as_mut(), Accum::Replace, self.phi.as_ref(), xs, 1.0, Par::Seq);
        matmul(out.as_mut(), Accum::Add, self.gamma.as_ref(), rs, 1.0, Par::Seq);
        out.col(0).iter().copied().collect()
    }
}
