//! Exact stepping of the truncated reduced dynamics in modal coordinates.
//!
//! The dense update $x^+ = \Phi x + \Gamma r$ costs a $2N \times 2N$ matrix–vector product per
//! step (1 978² entries, 31 MB, on the default model). In the eigenvector basis of the truncated
//! state matrix the same update is diagonal: with $A v_k = \lambda_k v_k$, left vectors scaled so
//! that $\tilde w_k^H v_k = 1$ and modal coordinates $z_k = \tilde w_k^H x$,
//!
//! $z_k^+ = e^{\lambda_k h} z_k + h\,\varphi_1(\lambda_k h)\,\tilde w_k^H B\,r$,
//! $\varphi_1(s) = (e^s - 1)/s$, exact for inputs held constant over the step.
//!
//! Only the member with Im λ > 0 of each conjugate pair is kept ($x = \sum 2\,\mathrm{Re}(v_k z_k)$
//! over pairs plus $\sum v_k z_k$ over real eigenvalues). Eigenvalues that are nearly equal (the
//! same mode of four identical wheels, or an exactly repeated mode of an axisymmetric wheel) are
//! bi-orthogonalized as a group, since their left and right vectors, computed one by one, need
//! not be. Groups whose vectors are nearly dependent (close to a coalescence of two modes, where
//! the eigenvector basis is ill-conditioned) are not diagonalized. Together with the removed
//! eigenvalues of [`super::truncate`] they span the range of the complementary projector
//! $P_b = I - P_{modal}$; an orthonormal basis $Q_b$ of it is taken from $P_b$ applied to random
//! vectors (in the balanced coordinates of [`super::dynamics`]), and the block
//! $\dot y = (L_b A Q_b) y + L_b B r$, $L_b = Q_b^T P_b$, is stepped with a small matrix
//! exponential, its removed part mapped to zero at each step as in the dense update.
//!
//! The decomposition is checked when it is built: coordinates → state → coordinates must be the
//! identity on a random state; [`ModalForm::new`] refuses a decomposition that fails (the caller
//! then steps with the dense $\Phi$).

use super::dynamics::StateSpace;
use super::state_eigen::StateEigen;
use super::{expm, ReducedError};
use faer::linalg::matmul::matmul;
use faer::traits::Conjugate;
use faer::{Accum, Mat, MatRef, Par};
use num_complex::Complex64;
use std::f64::consts::PI;

/// Eigenvalues closer than this (relative to |λ|) form one group.
const GROUP_GAP: f64 = 1e-6;
/// A group is stepped as a block when its bi-orthogonalized vectors amplify rounding by more than
/// this (the eigenvalue condition number ‖v‖‖w̃‖ in balanced coordinates).
const CONDITION_MAX: f64 = 1e4;
/// Largest relative error of the build check (state round trip) that is accepted.
const ROUND_TRIP_MAX: f64 = 1e-7;

/// The diagonal and block parts of the truncated dynamics at one parameter point.
#[derive(Clone, Debug)]
pub struct ModalForm {
    /// λ (rad/s) of each modal coordinate: one per conjugate pair (Im λ > 0) or real eigenvalue.
    lambda: Vec<Complex64>,
    /// 2 for a pair, 1 for a real eigenvalue.
    weight: Vec<f64>,
    /// Right vectors $v_k$ (2N × m).
    right: Mat<Complex64>,
    /// Left vectors scaled so that $\tilde w_k^H v_k = 1$ (2N × m).
    left: Mat<Complex64>,
    /// $\tilde w_k^H B$ (m × inputs).
    input: Mat<Complex64>,
    /// weight · $C v_k$ (outputs × m).
    output: Mat<Complex64>,
    block: Block,
    d: Mat<f64>,
    omega_scale: f64,
}

/// The ill-conditioned groups with the removed eigenvalues as one real block: $x_b = Q_b y$,
/// $y = L_b x$, on which the truncated dynamics are $\dot y = A_b y + B_b r$ with the removed
/// part $L_b P_D Q_b$ mapped to zero at every step, as the dense update does.
#[derive(Clone, Debug)]
struct Block {
    basis: Mat<f64>,
    coords: Mat<f64>,
    a: Mat<f64>,
    b: Mat<f64>,
    c: Mat<f64>,
    removed: Mat<f64>,
}

/// The state in the coordinates of one [`ModalForm`].
#[derive(Clone, Debug, PartialEq)]
pub struct ModalState {
    pub z: Vec<Complex64>,
    pub y: Vec<f64>,
}

impl ModalState {
    pub fn is_finite(&self) -> bool {
        self.z.iter().all(|v| v.re.is_finite() && v.im.is_finite()) && self.y.iter().all(|v| v.is_finite())
    }
}

/// The update of a [`ModalForm`] over one step size.
#[derive(Clone, Debug)]
pub struct ModalStep {
    pub h: f64,
    decay: Vec<Complex64>,
    gain: Mat<Complex64>,
    block_phi: Mat<f64>,
    block_gamma: Mat<f64>,
}

impl ModalForm {
    /// The modal form of the truncated `ss` from the eigen-decomposition `eig` of its A before
    /// truncation (with left vectors) and the truncation frequency `f_cut_hz` (eigenvalues above
    /// it are the removed ones).
    pub(crate) fn new(ss: &StateSpace, eig: &StateEigen, f_cut_hz: f64) -> Result<ModalForm, ReducedError> {
        let left = eig
            .left
            .as_ref()
            .ok_or_else(|| ReducedError::Eigen("modal stepping needs left eigenvectors".into()))?;
        let ns = eig.values.len();
        let n = ns / 2;
        let w = ss.omega_scale;
        // Balanced coordinates x̂ = T x: v̂ = T v, ŵ = T⁻¹ w.
        let t = |i: usize| if i < n { w } else { 1.0 };
        let kept = retained(eig, 2.0 * PI * f_cut_hz);
        let mut modal: Vec<usize> = Vec::new();
        // Real dimension of the blocked groups (a pair counts twice).
        let mut block_dim = 0usize;
        for group in groups(&eig.values, &kept) {
            if well_conditioned(eig, left, &group, &t) {
                modal.extend_from_slice(&group);
            } else {
                block_dim += group
                    .iter()
                    .map(|&k| if eig.values[k].im > 0.0 { 2 } else { 1 })
                    .sum::<usize>();
            }
        }
        let m = modal.len();
        let lambda: Vec<Complex64> = modal.iter().map(|&k| eig.values[k]).collect();
        let weight: Vec<f64> = lambda
            .iter()
            .map(|l| if l.im > 0.0 { 2.0 } else { 1.0 })
            .collect();
        let right = Mat::from_fn(ns, m, |i, k| eig.right[(i, modal[k])]);
        let left = biorthogonal_left(&right, left, &modal, &lambda)?;
        let input = Mat::from_fn(m, ss.b.ncols(), |k, c| {
            (0..ns).map(|i| left[(i, k)].conj() * ss.b[(i, c)]).sum()
        });
        let output = Mat::from_fn(ss.c.nrows(), m, |o, k| {
            weight[k] * (0..ns).map(|i| ss.c[(o, i)] * right[(i, k)]).sum::<Complex64>()
        });
        let mut form = ModalForm {
            lambda,
            weight,
            right,
            left,
            input,
            output,
            block: Block::empty(ns, ss.b.ncols(), ss.c.nrows()),
            d: ss.d.clone(),
            omega_scale: w,
        };
        if block_dim > 0 {
            form.block = Block::new(&form, ss, block_dim + ss.dropped)?;
        }
        form.check()?;
        Ok(form)
    }

    /// Number of modal coordinates and dimension of the block.
    pub fn sizes(&self) -> (usize, usize) {
        (self.lambda.len(), self.block.a.nrows())
    }

    /// The coordinates of state `x` (its part in the removed subspace is discarded).
    pub fn coordinates(&self, x: &[f64]) -> ModalState {
        let z = (0..self.lambda.len())
            .map(|k| {
                let col = self.left.col(k);
                (0..x.len()).map(|i| col[i].conj() * x[i]).sum()
            })
            .collect();
        let y = (0..self.block.coords.nrows())
            .map(|r| (0..x.len()).map(|i| self.block.coords[(r, i)] * x[i]).sum())
            .collect();
        ModalState { z, y }
    }

    /// The state of coordinates `s`.
    pub fn state(&self, s: &ModalState) -> Vec<f64> {
        let ns = self.right.nrows();
        let mut x = vec![0.0; ns];
        for (k, z) in s.z.iter().enumerate() {
            let col = self.right.col(k);
            let wk = self.weight[k];
            for (i, xi) in x.iter_mut().enumerate() {
                *xi += wk * (col[i] * z).re;
            }
        }
        for (j, y) in s.y.iter().enumerate() {
            for (i, xi) in x.iter_mut().enumerate() {
                *xi += self.block.basis[(i, j)] * y;
            }
        }
        x
    }

    /// Outputs ΔN = C x + D r.
    pub fn outputs(&self, s: &ModalState, r: &[f64]) -> Vec<f64> {
        (0..self.d.nrows())
            .map(|o| {
                let modal: f64 =
                    s.z.iter()
                        .enumerate()
                        .map(|(k, z)| (self.output[(o, k)] * z).re)
                        .sum();
                let block: f64 =
                    s.y.iter()
                        .enumerate()
                        .map(|(j, y)| self.block.c[(o, j)] * y)
                        .sum();
                let direct: f64 = r.iter().enumerate().map(|(j, v)| self.d[(o, j)] * v).sum();
                modal + block + direct
            })
            .collect()
    }

    /// The exact update over a step `h` (s) with inputs held constant.
    pub fn discretize(&self, h: f64) -> Result<ModalStep, ReducedError> {
        let decay: Vec<Complex64> = self.lambda.iter().map(|l| (l * h).exp()).collect();
        let gain = Mat::from_fn(self.lambda.len(), self.input.ncols(), |k, c| {
            h * phi1(self.lambda[k] * h) * self.input[(k, c)]
        });
        let (block_phi, block_gamma) = self.block.discretize(h)?;
        Ok(ModalStep {
            h,
            decay,
            gain,
            block_phi,
            block_gamma,
        })
    }

    /// Checks the decomposition on a random state: state → coordinates → state → coordinates
    /// returns the first coordinates (bi-orthogonality of every modal coordinate with every
    /// other and with the block).
    fn check(&self) -> Result<(), ReducedError> {
        let ns = self.right.nrows();
        let mut rng = SplitMix(0x5eed);
        let x: Vec<f64> = (0..ns)
            .map(|i| rng.normal() / if i < ns / 2 { self.omega_scale } else { 1.0 })
            .collect();
        let s = self.coordinates(&x);
        let again = self.coordinates(&self.state(&s));
        let size = s.z.iter().map(|v| v.norm_sqr()).sum::<f64>() + s.y.iter().map(|v| v * v).sum::<f64>();
        let diff =
            s.z.iter()
                .zip(&again.z)
                .map(|(a, b)| (a - b).norm_sqr())
                .sum::<f64>()
                + s.y
                    .iter()
                    .zip(&again.y)
                    .map(|(a, b)| (a - b).powi(2))
                    .sum::<f64>();
        let error = (diff / size.max(f64::MIN_POSITIVE)).sqrt();
        if error.is_finite() && error <= ROUND_TRIP_MAX {
            Ok(())
        } else {
            Err(ReducedError::Eigen(format!(
                "modal decomposition round trip error {error:.1e}"
            )))
        }
    }
}

impl ModalStep {
    /// One step of `s` with inputs `r` held constant.
    pub fn advance(&self, s: &mut ModalState, r: &[f64]) {
        for (k, z) in s.z.iter_mut().enumerate() {
            let mut next = self.decay[k] * *z;
            for (c, v) in r.iter().enumerate() {
                next += self.gain[(k, c)] * v;
            }
            *z = next;
        }
        if !s.y.is_empty() {
            let y = s.y.clone();
            for (i, yi) in s.y.iter_mut().enumerate() {
                let a: f64 = y
                    .iter()
                    .enumerate()
                    .map(|(j, v)| self.block_phi[(i, j)] * v)
                    .sum();
                let b: f64 = r
                    .iter()
                    .enumerate()
                    .map(|(j, v)| self.block_gamma[(i, j)] * v)
                    .sum();
                *yi = a + b;
            }
        }
    }
}

/// $\varphi_1(s) = (e^s - 1)/s$, by its series near 0.
fn phi1(s: Complex64) -> Complex64 {
    if s.norm() < 1e-5 {
        Complex64::new(1.0, 0.0) + s / 2.0 + s * s / 6.0
    } else {
        (s.exp() - 1.0) / s
    }
}

/// Indices of the retained eigenvalues (|λ| ≤ `cut`), one per conjugate pair (Im λ > 0) and
/// every real one.
fn retained(eig: &StateEigen, cut: f64) -> Vec<usize> {
    let mut out = Vec::new();
    let ns = eig.values.len();
    let mut j = 0;
    while j < ns {
        let lam = eig.values[j];
        let pair = lam.im != 0.0 && j + 1 < ns;
        if lam.norm() <= cut {
            // faer stores the member with Im > 0 first; take whichever it is.
            let k = if pair && lam.im < 0.0 { j + 1 } else { j };
            out.push(k);
        }
        j += if pair { 2 } else { 1 };
    }
    out
}

/// Groups of `kept` whose eigenvalues chain within [`GROUP_GAP`] of each other.
fn groups(values: &[Complex64], kept: &[usize]) -> Vec<Vec<usize>> {
    let mut order = kept.to_vec();
    order.sort_by(|&a, &b| {
        values[a]
            .im
            .total_cmp(&values[b].im)
            .then(values[a].re.total_cmp(&values[b].re))
    });
    let mut out: Vec<Vec<usize>> = Vec::new();
    let mut assigned = vec![false; order.len()];
    for a in 0..order.len() {
        if assigned[a] {
            continue;
        }
        assigned[a] = true;
        let mut group = vec![order[a]];
        let mut i = 0;
        while i < group.len() {
            let la = values[group[i]];
            for b in 0..order.len() {
                if !assigned[b] && (values[order[b]] - la).norm() <= GROUP_GAP * la.norm().max(1.0) {
                    assigned[b] = true;
                    group.push(order[b]);
                }
            }
            i += 1;
        }
        out.push(group);
    }
    out
}

/// Whether `group` is well conditioned: bi-orthogonalized within itself ($\tilde W = W G^{-H}$,
/// $G = W^H V$), the condition ‖v‖‖w̃‖ of each member in balanced coordinates `t` is at most
/// [`CONDITION_MAX`].
fn well_conditioned(
    eig: &StateEigen,
    left: &Mat<Complex64>,
    group: &[usize],
    t: &dyn Fn(usize) -> f64,
) -> bool {
    let ns = eig.values.len();
    let g = Mat::from_fn(group.len(), group.len(), |a, b| {
        (0..ns)
            .map(|i| left[(i, group[a])].conj() * eig.right[(i, group[b])])
            .sum::<Complex64>()
    });
    let Some(lu) = super::dense::Lu::new(g.as_ref()) else {
        return false;
    };
    // The rows W̃ᴴ = G⁻¹ Wᴴ.
    let wh = Mat::from_fn(group.len(), ns, |a, i| left[(i, group[a])].conj());
    let rows = lu.solve(wh.as_ref());
    group.iter().enumerate().all(|(a, &k)| {
        let nv = (0..ns)
            .map(|i| (eig.right[(i, k)] * t(i)).norm_sqr())
            .sum::<f64>()
            .sqrt();
        let nw = (0..ns)
            .map(|i| (rows[(a, i)] / t(i)).norm_sqr())
            .sum::<f64>()
            .sqrt();
        nv * nw <= CONDITION_MAX
    })
}

/// Left vectors $\tilde w_k$ of the modal eigenvalues `lambda` (columns `modal` of `left`) that are
/// bi-orthogonal to the right vectors `right` and to their conjugates, all at once: in real form,
/// with $V_r$ the columns Re v, Im v of each pair (v of a real eigenvalue) and $W_r$ likewise,
/// $L_r = (W_r^T V_r)^{-1} W_r^T$ satisfies $L_r V_r = I$, and the coordinates
/// $c = L_r x$ are $(2\,\mathrm{Re}\,z, -2\,\mathrm{Im}\,z)$ of a pair, so
/// $\tilde w_k = (L_{r,\mathrm{re}} + i L_{r,\mathrm{im}})^T / 2$. Eigenvalues a relative 10⁻⁶ apart
/// (the four wheels' modes) have vectors with cross terms $\tilde w_j^H v_k$ of 10⁻³ when
/// bi-orthogonalized only in groups; this makes every cross term vanish to rounding.
fn biorthogonal_left(
    right: &Mat<Complex64>,
    left: &Mat<Complex64>,
    modal: &[usize],
    lambda: &[Complex64],
) -> Result<Mat<Complex64>, ReducedError> {
    let ns = right.nrows();
    // Column of each modal coordinate in the real form (a pair takes two).
    let mut at = Vec::with_capacity(lambda.len());
    let mut nr = 0;
    for l in lambda {
        at.push(nr);
        nr += if l.im > 0.0 { 2 } else { 1 };
    }
    let mut vr = Mat::<f64>::zeros(ns, nr);
    let mut wr = Mat::<f64>::zeros(ns, nr);
    for (k, (&col, l)) in at.iter().zip(lambda).enumerate() {
        for i in 0..ns {
            let (v, w) = (right[(i, k)], left[(i, modal[k])]);
            vr[(i, col)] = v.re;
            wr[(i, col)] = w.re;
            if l.im > 0.0 {
                vr[(i, col + 1)] = v.im;
                wr[(i, col + 1)] = w.im;
            }
        }
    }
    let g = super::dense::mul(wr.transpose(), vr.as_ref());
    let lu = super::dense::Lu::new(g.as_ref())
        .ok_or_else(|| ReducedError::Eigen("dependent eigenvectors in the modal basis".into()))?;
    let lr = lu.solve(wr.transpose());
    Ok(Mat::from_fn(ns, lambda.len(), |i, k| {
        let col = at[k];
        if lambda[k].im > 0.0 {
            Complex64::new(lr[(col, i)], lr[(col + 1, i)]) / 2.0
        } else {
            Complex64::new(lr[(col, i)], 0.0)
        }
    }))
}

impl Block {
    fn empty(ns: usize, inputs: usize, outputs: usize) -> Block {
        Block {
            basis: Mat::zeros(ns, 0),
            coords: Mat::zeros(0, ns),
            a: Mat::zeros(0, 0),
            b: Mat::zeros(0, inputs),
            c: Mat::zeros(outputs, 0),
            removed: Mat::zeros(0, 0),
        }
    }

    /// The block on the range of $I - P_{modal}$, of dimension `dim` (the ill-conditioned groups and
    /// the removed eigenvalues), built in the balanced coordinates of `form`. The removed subspace
    /// is included rather than projected out because $P_D$ of a cluster of static corrections is
    /// oblique (‖P_D‖ ≈ 450 on the track models) and its rounding would tilt the basis.
    fn new(form: &ModalForm, ss: &StateSpace, dim: usize) -> Result<Block, ReducedError> {
        let ns = form.right.nrows();
        let n = ns / 2;
        let w = form.omega_scale;
        let t = |i: usize| if i < n { w } else { 1.0 };
        // P_b Ω for random Ω (original coordinates, balanced entries), then T P_b Ω.
        let p = dim + 8;
        let mut rng = SplitMix(0xb10c);
        let omega = Mat::from_fn(ns, p, |i, _| rng.normal() / t(i));
        let mut y = form.complement(omega.as_ref());
        for j in 0..p {
            for i in 0..ns {
                y[(i, j)] *= t(i);
            }
        }
        let q = pivoted_orthonormal(&mut y, dim)?;
        let basis = Mat::from_fn(ns, dim, |i, j| q[(i, j)] / t(i));
        // L_b = Q̂ᵀ T P_b, as P_bᵀ (T Q̂) transposed.
        let tq = Mat::from_fn(ns, dim, |i, j| q[(i, j)] * t(i));
        let coords = form.complement_transpose(tq.as_ref()).transpose().to_owned();
        let project = |x: &Mat<f64>| {
            let xq = super::dense::mul(x.as_ref(), basis.as_ref());
            super::dense::mul(coords.as_ref(), xq.as_ref())
        };
        let a = project(&ss.a);
        let removed = ss
            .dropped_projector()
            .map_or_else(|| Mat::zeros(dim, dim), project);
        let b = super::dense::mul(coords.as_ref(), ss.b.as_ref());
        let c = super::dense::mul(ss.c.as_ref(), basis.as_ref());
        Ok(Block {
            basis,
            coords,
            a,
            b,
            c,
            removed,
        })
    }

    /// $[\Phi_b\ \Gamma_b]$ over a step `h`, from the exponential of the augmented block.
    fn discretize(&self, h: f64) -> Result<(Mat<f64>, Mat<f64>), ReducedError> {
        let (m, nc) = (self.a.nrows(), self.b.ncols());
        if m == 0 {
            return Ok((Mat::zeros(0, 0), Mat::zeros(0, nc)));
        }
        let norm1 = |x: &Mat<f64>| {
            (0..x.ncols())
                .map(|j| (0..x.nrows()).map(|i| x[(i, j)].abs()).sum::<f64>())
                .fold(0.0, f64::max)
        };
        let (na, nb) = (norm1(&self.a), norm1(&self.b));
        let beta = if na > 0.0 && nb > 0.0 { nb / na } else { 1.0 };
        let aug = Mat::from_fn(m + nc, m + nc, |i, j| {
            if i >= m {
                0.0
            } else if j < m {
                h * self.a[(i, j)]
            } else {
                h * self.b[(i, j - m)] / beta
            }
        });
        let e = expm::expm(aug.as_ref())
            .ok_or_else(|| ReducedError::Eigen(format!("matrix exponential failed for h = {h}")))?;
        let phi = Mat::from_fn(m, m, |i, j| e[(i, j)] - self.removed[(i, j)]);
        let gamma = Mat::from_fn(m, nc, |i, j| e[(i, m + j)] * beta);
        Ok((phi, gamma))
    }
}

impl ModalForm {
    /// $(I - P_{modal}) X = X - \sum_k w_k \mathrm{Re}(v_k \tilde w_k^H X)$.
    fn complement(&self, x: MatRef<'_, f64>) -> Mat<f64> {
        let coeff = cmul(self.left.adjoint(), complex(x).as_ref());
        self.subtract(x, self.right.as_ref(), coeff)
    }

    /// $(I - P_{modal})^T X = X - \sum_k w_k \mathrm{Re}(\bar{\tilde w}_k v_k^T X)$.
    fn complement_transpose(&self, x: MatRef<'_, f64>) -> Mat<f64> {
        let coeff = cmul(self.right.transpose(), complex(x).as_ref());
        self.subtract(x, self.left.conjugate(), coeff)
    }

    /// $X - \mathrm{Re}(U\,\mathrm{diag}(w)\,\mathrm{coeff})$.
    fn subtract<U: Conjugate<Canonical = Complex64>>(
        &self,
        x: MatRef<'_, f64>,
        u: MatRef<'_, U>,
        mut coeff: Mat<Complex64>,
    ) -> Mat<f64> {
        for k in 0..coeff.nrows() {
            for j in 0..coeff.ncols() {
                coeff[(k, j)] *= self.weight[k];
            }
        }
        let modal = cmul(u, coeff.as_ref());
        Mat::from_fn(x.nrows(), x.ncols(), |i, j| x[(i, j)] - modal[(i, j)].re)
    }
}

/// `a · b` for complex matrices (single-threaded).
fn cmul<L: Conjugate<Canonical = Complex64>>(a: MatRef<'_, L>, b: MatRef<'_, Complex64>) -> Mat<Complex64> {
    let mut c = Mat::zeros(a.nrows(), b.ncols());
    matmul(
        c.as_mut(),
        Accum::Replace,
        a,
        b,
        Complex64::new(1.0, 0.0),
        Par::Seq,
    );
    c
}

fn complex(x: MatRef<'_, f64>) -> Mat<Complex64> {
    Mat::from_fn(x.nrows(), x.ncols(), |i, j| Complex64::new(x[(i, j)], 0.0))
}

/// The first `dim` columns of a column-pivoted Gram–Schmidt (twice, for orthogonality) of `y`,
/// which must have numerical rank `dim`: the next pivot must be below 1e-6 of the first.
fn pivoted_orthonormal(y: &mut Mat<f64>, dim: usize) -> Result<Mat<f64>, ReducedError> {
    let (ns, p) = (y.nrows(), y.ncols());
    let norm = |y: &Mat<f64>, j: usize| (0..ns).map(|i| y[(i, j)].powi(2)).sum::<f64>().sqrt();
    let mut q = Mat::<f64>::zeros(ns, dim);
    let mut used = vec![false; p];
    let mut first = 0.0;
    for r in 0..=dim.min(p - 1) {
        let (best, size) = (0..p)
            .filter(|&j| !used[j])
            .map(|j| (j, norm(y, j)))
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap_or((0, 0.0));
        if r == 0 {
            first = size;
        }

        if r == dim {
            if size > 1e-6 * first {
                return Err(ReducedError::Eigen(format!(
                    "the ill-conditioned modes span more than {dim} dimensions (next pivot {:.1e} of the first)",
                    size / first
                )));
            }
            break;
        }
        if size.is_nan() || size <= 1e-10 * first || size == 0.0 {
            return Err(ReducedError::Eigen(format!(
                "the ill-conditioned modes span fewer than {dim} dimensions"
            )));
        }
        used[best] = true;
        for i in 0..ns {
            q[(i, r)] = y[(i, best)] / size;
        }
        // Re-orthogonalize the new column, then remove it from the rest.
        for _ in 0..2 {
            for s in 0..r {
                let d: f64 = (0..ns).map(|i| q[(i, s)] * q[(i, r)]).sum();
                for i in 0..ns {
                    q[(i, r)] -= d * q[(i, s)];
                }
            }
            let nr = (0..ns).map(|i| q[(i, r)].powi(2)).sum::<f64>().sqrt();
            for i in 0..ns {
                q[(i, r)] /= nr;
            }
        }
        for j in 0..p {
            if !used[j] {
                let d: f64 = (0..ns).map(|i| q[(i, r)] * y[(i, j)]).sum();
                for i in 0..ns {
                    y[(i, j)] -= d * q[(i, r)];
                }
            }
        }
    }
    Ok(q)
}

/// A small deterministic generator (SplitMix64) of standard normal numbers (Box–Muller).
struct SplitMix(u64);

impl SplitMix {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        ((z >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn normal(&mut self) -> f64 {
        let (u, v) = (self.next(), self.next());
        (-2.0 * u.ln()).sqrt() * (2.0 * PI * v).cos()
    }
}

#[cfg(test)]
mod tests {
    use super::super::dense;
    use super::*;

    /// The state-space form of $\ddot q + C\dot q + Kq = B_q r$ (M = I) with output $y = C_y q + D r$,
    /// in coordinates mixed by the orthogonal `r` so that no mode is aligned with them.
    fn oscillators(k: &Mat<f64>, c: &Mat<f64>, bq: &[f64], cy: &[f64], scale: f64) -> StateSpace {
        let n = k.nrows();
        let mut rot = Mat::<f64>::identity(n, n);
        // Givens rotations between neighbours.
        for i in 0..n - 1 {
            let (cs, sn) = (0.8f64, 0.6f64);
            let g = Mat::from_fn(n, n, |a, b| match (a, b) {
                _ if a == i && b == i => cs,
                _ if a == i + 1 && b == i + 1 => cs,
                _ if a == i && b == i + 1 => -sn,
                _ if a == i + 1 && b == i => sn,
                _ => f64::from(u8::from(a == b)),
            });
            rot = dense::mul(g.as_ref(), rot.as_ref());
        }
        let mix = |x: &Mat<f64>| dense::mul(dense::mul(rot.as_ref(), x.as_ref()).as_ref(), rot.transpose());
        let (k, c) = (mix(k), mix(c));
        let a = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
            (true, true) => 0.0,
            (true, false) => f64::from(u8::from(j - n == i)),
            (false, true) => -k[(i - n, j)],
            (false, false) => -c[(i - n, j - n)],
        });
        let b = Mat::from_fn(2 * n, 1, |i, _| if i < n { 0.0 } else { bq[i - n] });
        let cy = Mat::from_fn(1, 2 * n, |_, j| if j < n { cy[j] } else { 0.0 });
        StateSpace::from_matrices(a, b, cy, Mat::from_fn(1, 1, |_, _| 0.25), scale)
    }

    fn w(hz: f64) -> f64 {
        2.0 * PI * hz
    }

    /// Four DOF: two copies of a 100 Hz mode, coupled one way by `one_way` (K₁₂ = one_way·ω², K₂₁ = 0),
    /// a damped 300 Hz mode and an unstable 5 kHz mode (removed by the truncation) coupled to it.
    fn four_dof(one_way: f64) -> StateSpace {
        let (w1, w3, w4) = (w(100.0), w(300.0), w(5000.0));
        let k = Mat::from_fn(4, 4, |i, j| match (i, j) {
            (0, 0) | (1, 1) => w1 * w1,
            (0, 1) => one_way * w1 * w1,
            (2, 2) => w3 * w3,
            (3, 3) => w4 * w4,
            (2, 3) | (3, 2) => 0.3 * w3 * w4,
            _ => 0.0,
        });
        let c = Mat::from_fn(4, 4, |i, j| match (i, j) {
            (0, 0) | (1, 1) => 2.0 * 0.01 * w1,
            (2, 2) => 2.0 * 0.02 * w3,
            (3, 3) => -2.0 * 0.01 * w4,
            _ => 0.0,
        });
        oscillators(&k, &c, &[1.0, 0.5, -0.3, 0.2], &[1.0, 2.0, -1.0, 0.5], w4)
    }

    /// K = [[ω², a], [0, ω²]] for the pair: the state matrix is defective, its eigenvectors parallel.
    fn defective() -> StateSpace {
        four_dof(0.2)
    }

    /// Two identical uncoupled copies: an exactly repeated, non-defective eigenvalue.
    fn repeated() -> StateSpace {
        four_dof(0.0)
    }

    /// Steps the truncated `ss` from a random state with a constant input in modal coordinates and
    /// with the dense Φ, Γ, and returns the largest relative difference of the states and of the
    /// outputs over `steps` steps of `h`, and the modal sizes.
    fn compare(mut ss: StateSpace, h: f64, steps: usize) -> (f64, f64, (usize, usize)) {
        let eig = ss.eigen(true).unwrap();
        ss.truncate_with(&eig, 1000.0).unwrap();
        let form = ModalForm::new(&ss, &eig, 1000.0).expect("modal form");
        let dense_step = ss.discretize(h).unwrap();
        let modal_step = form.discretize(h).unwrap();
        let ns = ss.a.nrows();
        let mut rng = SplitMix(7);
        let x0: Vec<f64> = (0..ns)
            .map(|i| rng.normal() * if i < ns / 2 { 1e-4 } else { 1e-1 })
            .collect();
        // Both start from the retained part of x0 (the dense step removes the rest in one step).
        let mut s = form.coordinates(&x0);
        let mut x = form.state(&s);
        let r = [1e-5];
        let (mut dx, mut dy) = (0.0f64, 0.0f64);
        for _ in 0..steps {
            x = dense_step.step(&x, &r);
            modal_step.advance(&mut s, &r);
            let xm = form.state(&s);
            let scale = x.iter().map(|v| v * v).sum::<f64>().sqrt();
            let diff = x
                .iter()
                .zip(&xm)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt();
            dx = dx.max(diff / scale);
            let (yd, ym) = (ss.outputs(&x, &r)[0], form.outputs(&s, &r)[0]);
            dy = dy.max((yd - ym).abs() / yd.abs().max(1e-300));
        }
        (dx, dy, form.sizes())
    }

    /// An exactly repeated eigenvalue is bi-orthogonalized as a group and stepped diagonally: the
    /// modal and the dense updates agree to rounding.
    #[test]
    fn a_repeated_mode_steps_diagonally_as_the_dense_update() {
        let (dx, dy, sizes) = compare(repeated(), 2e-4, 500);
        assert_eq!(sizes, (3, 0), "three retained pairs, no block");
        assert!(dx < 1e-9 && dy < 1e-9, "state {dx:e}, output {dy:e}");
    }

    /// A defective pair (parallel eigenvectors) goes to the block; the rest stays diagonal; the
    /// update matches the dense one, at two step sizes.
    #[test]
    fn a_defective_pair_is_stepped_as_a_block_as_the_dense_update() {
        for h in [2e-4, 1.3e-3] {
            let (dx, dy, sizes) = compare(defective(), h, 400);
            assert_eq!(
                sizes,
                (1, 6),
                "the 100 Hz pairs and the removed pair in a block of 6"
            );
            assert!(dx < 1e-8 && dy < 1e-8, "h = {h}: state {dx:e}, output {dy:e}");
        }
    }

    /// Coordinates and states are inverse, and after a step the state has no component on the
    /// removed eigenvalues.
    #[test]
    fn coordinates_and_states_are_inverse_and_steps_leave_the_removed_subspace() {
        let mut ss = defective();
        let eig = ss.eigen(true).unwrap();
        ss.truncate_with(&eig, 1000.0).unwrap();
        let form = ModalForm::new(&ss, &eig, 1000.0).unwrap();
        let mut s = ModalState {
            z: vec![Complex64::new(0.3, -0.2)],
            y: vec![0.1, -0.2, 0.3, 0.05, -0.4, 0.2],
        };
        let back = form.coordinates(&form.state(&s));
        let err =
            s.z.iter()
                .zip(&back.z)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max)
                + s.y
                    .iter()
                    .zip(&back.y)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max);
        assert!(err < 1e-9, "round trip error {err:e}");
        form.discretize(1e-4).unwrap().advance(&mut s, &[0.0]);
        let x = form.state(&s);
        let p = ss.dropped_projector().expect("truncated");
        let px = dense::mul(p.as_ref(), MatRef::from_column_major_slice(&x, x.len(), 1));
        let size = x.iter().map(|v| v.abs()).fold(0.0, f64::max);
        assert!(px.norm_max() < 1e-9 * size, "P_D x = {:e}", px.norm_max());
    }
}
