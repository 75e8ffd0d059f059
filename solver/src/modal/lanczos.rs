//! Shift-invert block Lanczos in the $M$ inner product.
//!
//! The operator $T = (K - \sigma M)^{-1} M$ is self-adjoint in
//! $\langle u, v\rangle_M = u^\top M v$; its eigenvalues $\theta = 1/(\omega^2 - \sigma)$
//! are largest in modulus for $\omega^2$ near the shift $\sigma$. Block Lanczos with
//! full reorthogonalization (see [`super::reorth`]) builds an
//! $M$-orthonormal basis $V$ of the block Krylov space and the projected matrix
//! $H = V^\top M T V$. Rayleigh–Ritz, $H s = \theta s$, gives Ritz pairs
//! $(\omega^2 = \sigma + 1/\theta,\ \varphi = V s)$ with the cheap estimate
//! $\|T\varphi - \theta\varphi\|_M = \|R_{j+1} s_{\text{last}}\|$; candidates are
//! accepted on the true residual
//!
//! $$\rho = \frac{\|K\varphi - \omega^2 M\varphi\|}{\max(\|K\varphi\|,\ \max(|\omega^2|, \omega_f^2)\,\|M\varphi\|)} \le \text{tol},$$
//!
//! where $\omega_f^2 > 0$ is a floor (the slicing lower bound) that keeps rigid-body
//! modes ($\omega^2 \approx 0$) measurable. Vectors in `locked` (already found, $M$-orthonormal)
//! are deflated from every new block. The environment variable `WR_MODAL_TRACE` prints one
//! line per true-residual check (basis size, candidates, accepted, stage times) to stderr.

use super::reorth::{pass, reorthogonalize};
use super::{tall, Csc, ModalError, ShiftedFactor};
use faer::linalg::matmul::matmul;
use faer::prelude::*;
use faer::{Accum, Mat, MatMut, MatRef, Par, Side};
use std::time::Instant;

/// One Lanczos run on a slice $[\text{lo}, \text{hi})$ (rad²/s²).
pub(crate) struct SliceTask<'a> {
    pub k: &'a Csc,
    pub m: &'a Csc,
    pub factor: &'a ShiftedFactor<'a>,
    pub lo: f64,
    pub hi: f64,
    /// Number of modes still to find in the slice.
    pub need: usize,
    /// Converged pairs in $[\text{accept\_lo}, \text{lo})$ and $[\text{hi}, \text{accept\_hi})$ are
    /// returned too (for the next slice of a lane).
    pub accept_lo: f64,
    pub accept_hi: f64,
    /// $M$-orthonormal vectors to deflate (n × L).
    pub locked: MatRef<'a, f64>,
    pub tol: f64,
    /// Residual floor $\omega_f^2$ (rad²/s²).
    pub floor: f64,
    pub block: usize,
    pub max_dim: usize,
    pub seed: u64,
    pub par: Par,
}

/// Converged Ritz pairs of a run, with work counters.
pub(crate) struct LanczosRun {
    pub omega2: Vec<f64>,
    pub vectors: Mat<f64>,
    pub residuals: Vec<f64>,
    pub solves: usize,
    pub blocks: usize,
    /// Thick restarts.
    pub restarts: usize,
    /// The run stopped early: the true residuals stopped improving although the recurrence
    /// estimates had converged (the pairs returned are those that passed). Splitting the
    /// slice, which moves the shift, is the remedy.
    pub stagnated: bool,
    pub t_solve: f64,
    pub t_orth: f64,
    pub t_ritz: f64,
}

/// SplitMix64 pseudo-random numbers in $[-1, 1)$ for start and replacement blocks.
pub(crate) struct Rng(u64);

impl Rng {
    pub(crate) fn new(seed: u64) -> Self {
        Self(seed ^ 0x9E37_79B9_7F4A_7C15)
    }
    pub(crate) fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }
}

/// $Y = A X$ for sparse $A$.
pub(crate) fn spmm(a: &Csc, x: MatRef<'_, f64>, par: Par) -> Mat<f64> {
    tall::sparse_mul(a, x, par)
}

/// An $M$-orthonormal set $V$ with its product $MV$ (so that $V^\top M W = (MV)^\top W$
/// needs no sparse product).
pub(crate) type Basis<'a> = (MatRef<'a, f64>, MatRef<'a, f64>);

/// Two passes of classical block Gram–Schmidt of `w` against the $M$-orthonormal `others`
/// (start and replacement blocks; the Lanczos steps use [`reorthogonalize`]).
fn project_out(w: &mut Mat<f64>, others: &[Basis<'_>], par: Par) {
    for _ in 0..2 {
        for o in others.iter().filter(|o| o.0.ncols() > 0) {
            pass(w, *o, par);
        }
    }
}

/// $M$-orthonormalizes the columns of `w` (with `mw` = $MW$) in place so that
/// $W_{\text{old}} = W_{\text{new}} R$, $R$ upper triangular. Returns $(R, MW_{\text{new}})$.
///
/// Fast path: Cholesky QR twice in the $M$ inner product (all BLAS-3): $G = W^\top M W = LL^\top$,
/// $W \leftarrow W L^{-\top}$, repeated once, so $R = L_2^\top L_1^\top$. It is stable while
/// $\kappa_M(W) \lesssim \varepsilon^{-1/2}$; a failed Cholesky or a pivot ratio below $10^{-6}$
/// (block Krylov breakdown) falls back to [`orthonormalize_mgs`].
fn orthonormalize(
    w: &mut Mat<f64>,
    mut mw: Mat<f64>,
    m: &Csc,
    others: &[Basis<'_>],
    rng: &mut Rng,
    par: Par,
) -> (Mat<f64>, Mat<f64>) {
    let b = w.ncols();
    let mut r = Mat::<f64>::identity(b, b);
    for _ in 0..2 {
        let Some((l, linv)) = chol_inverse(w.as_ref(), mw.as_ref(), par) else {
            let (r2, mw) = orthonormalize_mgs(w, m, others, rng, par);
            return (&r2 * &r, mw);
        };
        *w = tall::mul(w.as_ref(), linv.transpose(), par);
        mw = tall::mul(mw.as_ref(), linv.transpose(), par);
        r = l.transpose() * &r;
    }
    // MW was updated linearly; one sparse product removes the drift before MW enters the basis.
    let mw = spmm(m, w.as_ref(), par);
    (r, mw)
}

/// $(L, L^{-1})$ for the Cholesky factor of $G = W^\top (MW)$, or `None` if $G$ is not numerically
/// positive definite (pivot ratio below $10^{-6}$).
fn chol_inverse(w: MatRef<'_, f64>, mw: MatRef<'_, f64>, par: Par) -> Option<(Mat<f64>, Mat<f64>)> {
    let g = tall::tn(w, mw, par);
    chol_of(&g, par)
}

/// $(L, L^{-1})$ for the Cholesky factor of the symmetrized `g`, or `None` (see [`chol_inverse`]).
fn chol_of(g: &Mat<f64>, par: Par) -> Option<(Mat<f64>, Mat<f64>)> {
    let b = g.ncols();
    let gs = Mat::from_fn(b, b, |i, j| 0.5 * (g[(i, j)] + g[(j, i)]));
    let llt = gs.llt(Side::Lower).ok()?;
    let l = llt.L().to_owned();
    let (mut lo, mut hi) = (f64::INFINITY, 0.0f64);
    for i in 0..b {
        lo = lo.min(l[(i, i)]);
        hi = hi.max(l[(i, i)]);
    }
    if !(lo > 1e-6 * hi && lo.is_finite()) {
        return None;
    }
    let mut linv = Mat::<f64>::zeros(b, b);
    faer::linalg::triangular_inverse::invert_lower_triangular(linv.as_mut(), l.as_ref(), par);
    Some((l, linv))
}

/// Column-by-column fallback of [`orthonormalize`] (modified Gram–Schmidt, twice, with
/// $MW$ updated linearly). Columns that vanish (block Krylov breakdown) are replaced by
/// random vectors orthogonal to `others` and get $R_{cc} = 0$.
fn orthonormalize_mgs(
    w: &mut Mat<f64>,
    m: &Csc,
    others: &[Basis<'_>],
    rng: &mut Rng,
    par: Par,
) -> (Mat<f64>, Mat<f64>) {
    let b = w.ncols();
    let n = w.nrows();
    let mut mw = spmm(m, w.as_ref(), par);
    let mut r = Mat::<f64>::zeros(b, b);
    for c in 0..b {
        let orig = dot(w.col(c), mw.col(c)).max(0.0).sqrt();
        mgs_column(w, &mut mw, c, Some(&mut r));
        let nrm = dot(w.col(c), mw.col(c)).max(0.0).sqrt();
        if nrm > 1e-10 * orig && nrm > 0.0 {
            scale_col(w, &mut mw, c, 1.0 / nrm);
            r[(c, c)] = nrm;
            continue;
        }
        for attempt in 0..3 {
            let mut z = Mat::from_fn(n, 1, |_, _| rng.next());
            project_out(&mut z, others, par);
            let mz = spmm(m, z.as_ref(), par);
            w.col_mut(c).copy_from(z.col(0));
            mw.col_mut(c).copy_from(mz.col(0));
            let before = dot(w.col(c), mw.col(c)).max(0.0).sqrt();
            mgs_column(w, &mut mw, c, None);
            let nz = dot(w.col(c), mw.col(c)).max(0.0).sqrt();
            if nz > 1e-6 * before || attempt == 2 {
                scale_col(w, &mut mw, c, if nz > 0.0 { 1.0 / nz } else { 0.0 });
                break;
            }
        }
    }
    (r, mw)
}

/// Orthogonalizes column `c` of `w` against columns `0..c` (twice), updating `mw`.
fn mgs_column(w: &mut Mat<f64>, mw: &mut Mat<f64>, c: usize, mut r: Option<&mut Mat<f64>>) {
    for _ in 0..2 {
        for i in 0..c {
            let h = dot(w.col(i), mw.col(c));
            let (wi, mut wc) = two_cols(w.as_mut(), i, c);
            axpy(wc.rb_mut(), -h, wi);
            let (mwi, mut mwc) = two_cols(mw.as_mut(), i, c);
            axpy(mwc.rb_mut(), -h, mwi);
            if let Some(r) = r.as_deref_mut() {
                r[(i, c)] += h;
            }
        }
    }
}

fn two_cols(a: MatMut<'_, f64>, i: usize, c: usize) -> (faer::ColRef<'_, f64>, faer::ColMut<'_, f64>) {
    let (left, right) = a.split_at_col_mut(c);
    (left.into_const().col(i), right.col_mut(0))
}

fn axpy(mut y: faer::ColMut<'_, f64>, a: f64, x: faer::ColRef<'_, f64>) {
    for i in 0..y.nrows() {
        y[i] += a * x[i];
    }
}

fn scale_col(w: &mut Mat<f64>, mw: &mut Mat<f64>, c: usize, s: f64) {
    for i in 0..w.nrows() {
        w[(i, c)] *= s;
        mw[(i, c)] *= s;
    }
}

pub(crate) fn dot(a: faer::ColRef<'_, f64>, b: faer::ColRef<'_, f64>) -> f64 {
    let mut s = 0.0;
    for i in 0..a.nrows() {
        s += a[i] * b[i];
    }
    s
}

/// Block Gram–Schmidt in ascending column order: column $j$ loses its $M$-components
/// along columns $i < j$, then is $M$-normalized. Used on modes sorted by $\omega^2$
/// from different slices, whose mutual $M$-orthogonality is only $O(\text{tol})$: the
/// correction is applied to the higher mode, whose residual carried the error, so
/// residuals change by $O(|\varphi_i^\top M\varphi_j|)$ only. Within a chunk of 64 columns an
/// upper-triangular Cholesky QR has the same ascending-order property. Its Gram matrix needs no
/// second sparse product: with $H = \Phi_{<}^\top M B$ for the chunk $B$ and the $M$-orthonormal
/// columns before it, $(B - \Phi_{<} H)^\top M (B - \Phi_{<} H) = B^\top M B - H^\top H$, and
/// $B^\top M B$ is within $O(\text{tol})$ of $I$, so one pass ($G = LL^\top$,
/// $B \leftarrow B L^{-\top}$) is orthonormal to round-off. A chunk whose Gram matrix is not
/// safely positive definite (near-duplicate vectors) takes two passes with fresh products, or
/// column-wise Gram–Schmidt. Cost $\approx 2 n m^2$ flops, all matrix–matrix products.
pub(crate) fn triangular_m_orthonormalize(phi: &mut Mat<f64>, m: &Csc, par: Par) {
    let total = phi.ncols();
    let chunk = 64;
    let mut start = 0;
    while start < total {
        let w = chunk.min(total - start);
        let mut blk = phi.subcols(start, w).to_owned();
        let mb = spmm(m, blk.as_ref(), par);
        let mut g = tall::tn(blk.as_ref(), mb.as_ref(), par);
        if start > 0 {
            let prev = phi.subcols(0, start);
            let h = tall::tn(prev, mb.as_ref(), par);
            tall::nn(blk.as_mut(), Accum::Add, prev, h.as_ref(), -1.0, par);
            g -= h.transpose() * &h;
        }
        let identity = |i: usize, j: usize| if i == j { 1.0 } else { 0.0 };
        let near_identity = (0..w).all(|j| (0..w).all(|i| (g[(i, j)] - identity(i, j)).abs() < 1e-3));
        match near_identity.then(|| chol_of(&g, par)).flatten() {
            Some((_, linv)) => blk = tall::mul(blk.as_ref(), linv.transpose(), par),
            None => cholesky_qr_twice(&mut blk, m, par),
        }
        phi.subcols_mut(start, w).copy_from(&blk);
        start += w;
    }
}

/// Two passes of $M$-Cholesky QR with fresh products, or column-wise Gram–Schmidt where the
/// Gram matrix is not numerically positive definite.
fn cholesky_qr_twice(blk: &mut Mat<f64>, m: &Csc, par: Par) {
    let w = blk.ncols();
    for _ in 0..2 {
        let mb = spmm(m, blk.as_ref(), par);
        match chol_inverse(blk.as_ref(), mb.as_ref(), par) {
            Some((_, linv)) => {
                *blk = tall::mul(blk.as_ref(), linv.transpose(), par);
            }
            None => {
                let mut mb = mb;
                for c in 0..w {
                    mgs_column(blk, &mut mb, c, None);
                    let nrm = dot(blk.col(c), mb.col(c)).max(0.0).sqrt();
                    if nrm > 0.0 {
                        scale_col(blk, &mut mb, c, 1.0 / nrm);
                    }
                }
            }
        }
    }
}

/// True relative residuals of the pairs $(\omega_i^2, y_i)$ (see the module docs; they do not
/// depend on the scale of $y_i$), with the squared $M$-norms $y_i^\top M y_i$ from the same
/// products.
pub(crate) fn residuals(
    k: &Csc,
    m: &Csc,
    y: MatRef<'_, f64>,
    omega2: &[f64],
    floor: f64,
    par: Par,
) -> (Vec<f64>, Vec<f64>) {
    // In chunks of 64 columns: KY and MY never exist for all modes at once.
    let mut out = Vec::with_capacity(y.ncols());
    let mut m_norm2 = Vec::with_capacity(y.ncols());
    let mut start = 0;
    while start < y.ncols() {
        let w = 64.min(y.ncols() - start);
        let yc = y.subcols(start, w);
        let ky = spmm(k, yc, par);
        let my = spmm(m, yc, par);
        for j in 0..w {
            let w2 = omega2[start + j];
            let (mut r2, mut k2, mut m2, mut ym) = (0.0, 0.0, 0.0, 0.0);
            for i in 0..yc.nrows() {
                let r = ky[(i, j)] - w2 * my[(i, j)];
                r2 += r * r;
                k2 += ky[(i, j)] * ky[(i, j)];
                m2 += my[(i, j)] * my[(i, j)];
                ym += yc[(i, j)] * my[(i, j)];
            }
            m_norm2.push(ym);
            let denom = k2.sqrt().max(w2.abs().max(floor) * m2.sqrt());
            out.push(if denom > 0.0 {
                r2.sqrt() / denom
            } else {
                f64::INFINITY
            });
        }
        start += w;
    }
    (out, m_norm2)
}

/// Relative eigenvalue-error estimate of a Ritz pair from the block recurrence:
/// $\|T\varphi - \theta\varphi\|_M = \|R_{j+1} s_{\text{last}}\|$ maps to an error
/// $\approx \|R_{j+1} s_{\text{last}}\|/\theta^2$ in $\omega^2$, divided by $\max(|\omega^2|, \omega_f^2)$.
fn estimate(r: MatRef<'_, f64>, s_last: MatRef<'_, f64>, i: usize, th: f64, om2: f64, floor: f64) -> f64 {
    let b = r.nrows();
    let mut est = 0.0;
    for row in 0..b {
        let mut acc = 0.0;
        for col in row..b {
            acc += r[(row, col)] * s_last[(col, i)];
        }
        est += acc * acc;
    }
    est.sqrt() / (th * th * om2.abs().max(floor))
}

/// Runs thick-restart block Lanczos until `need` Ritz pairs in the slice pass the
/// residual test; returns all accepted pairs (Ritz vectors in `vectors`).
///
/// The basis holds at most `max_dim` columns. When it is full, the `keep` Ritz vectors
/// nearest the wanted window (converged ones included) are kept as the new start of the
/// basis, $V \leftarrow V S_k$, $H \leftarrow \operatorname{diag}(\theta_k)$ with the coupling
/// $R\,S_{\text{last},k}$ to the current residual block, which continues the recurrence.
/// True residuals ($\|K\varphi - \omega^2 M\varphi\|$, a sparse product per pair) are only
/// computed for Ritz pairs whose recurrence estimate has converged.
pub(crate) fn run(task: &SliceTask<'_>, ws: &mut Workspace) -> Result<LanczosRun, ModalError> {
    let n = task.k.nrows();
    let free = n.saturating_sub(task.locked.ncols());
    let b = task.block.min(free).max(1);
    let cap = task.max_dim.min(free).max(b);
    let (mut v, mut mv) = ws.take(n, cap + b);
    let out = run_in(task, &mut v, &mut mv);
    ws.v = v;
    ws.mv = mv;
    out
}

/// The basis $V$ and $MV$ of the runs of one lane, kept from run to run: each is up to
/// n × (max_dim + block), hundreds of MB on the default model, and memory freshly mapped for
/// every run cost as much system time in page faults as the solves took.
pub(crate) struct Workspace {
    v: Mat<f64>,
    mv: Mat<f64>,
}

impl Default for Workspace {
    fn default() -> Self {
        Self {
            v: Mat::new(),
            mv: Mat::new(),
        }
    }
}

impl Workspace {
    /// The two matrices, n × cols; their entries are unspecified (every column is written
    /// before it is read).
    fn take(&mut self, n: usize, cols: usize) -> (Mat<f64>, Mat<f64>) {
        let fit = |mut a: Mat<f64>| {
            if a.nrows() != n {
                a = Mat::new();
            }
            if a.ncols() > cols {
                a.truncate(n, cols);
            } else {
                a.resize_with(n, cols, |_, _| 0.0);
            }
            a
        };
        (
            fit(std::mem::replace(&mut self.v, Mat::new())),
            fit(std::mem::replace(&mut self.mv, Mat::new())),
        )
    }
}

fn run_in(task: &SliceTask<'_>, v: &mut Mat<f64>, mv: &mut Mat<f64>) -> Result<LanczosRun, ModalError> {
    let n = task.k.nrows();
    let par = task.par;
    let free = n.saturating_sub(task.locked.ncols());
    let b = task.block.min(free).max(1);
    let cap = task.max_dim.min(free).max(b);
    let sigma = task.factor.sigma();
    let trace = std::env::var_os("WR_MODAL_TRACE").is_some();
    let mut out = LanczosRun {
        omega2: Vec::new(),
        vectors: Mat::zeros(0, 0),
        residuals: Vec::new(),
        solves: 0,
        blocks: 0,
        restarts: 0,
        stagnated: false,
        t_solve: 0.0,
        t_orth: 0.0,
        t_ritz: 0.0,
    };
    let mut rng = Rng::new(task.seed);
    // `v` and `mv` have room for one block beyond `cap`: the residual block that continues a
    // restart.
    let mut h = Mat::<f64>::zeros(cap + b, cap + b);

    let t0 = Instant::now();
    let mut w = Mat::from_fn(n, b, |_, _| rng.next());
    let mlocked = spmm(task.m, task.locked, par);
    let locked: Basis<'_> = (task.locked, mlocked.as_ref());
    project_out(&mut w, &[locked], par);
    let mw = spmm(task.m, w.as_ref(), par);
    let (_, mut mv_last) = orthonormalize(&mut w, mw, task.m, &[locked], &mut rng, par);
    v.subcols_mut(0, b).copy_from(&w);
    mv.subcols_mut(0, b).copy_from(&mv_last);
    let mut q = b;
    out.t_orth += t0.elapsed().as_secs_f64();
    let mut next_check = 0usize;
    // True-residual checks that failed without raising the number of accepted pairs.
    let (mut best_ok, mut fruitless_checks) = (0usize, 0usize);
    let mut restarts = 0usize;
    let max_restarts = 30usize;
    let in_window = |om2: f64| om2 >= task.accept_lo && om2 < task.accept_hi;
    let in_slice_w2 = |om2: f64| om2 >= task.lo && om2 < task.hi;
    loop {
        let t0 = Instant::now();
        let mut w = mv_last;
        task.factor.solve_in_place(w.as_mut())?;
        out.solves += b;
        out.blocks += 1;
        out.t_solve += t0.elapsed().as_secs_f64();

        let t0 = Instant::now();
        let (r, mw) = {
            let kb: Basis<'_> = (v.subcols(0, q), mv.subcols(0, q));
            let (hcol, mw) = reorthogonalize(&mut w, kb, locked, task.m, par);
            h.submatrix_mut(0, q - b, q, b).copy_from(&hcol);
            orthonormalize(&mut w, mw, task.m, &[kb, locked], &mut rng, par)
        };
        out.t_orth += t0.elapsed().as_secs_f64();

        let full = q + b > cap;
        let give_up = full && restarts >= max_restarts;
        // A basis of q vectors holds at most q Ritz pairs: skip Rayleigh–Ritz until q ≥ need.
        if q < task.need && !full {
            v.subcols_mut(q, b).copy_from(&w);
            mv.subcols_mut(q, b).copy_from(&mw);
            h.submatrix_mut(q, q - b, b, b).copy_from(&r);
            h.submatrix_mut(q - b, q, b, b).copy_from(r.transpose());
            mv_last = mw;
            q += b;
            continue;
        }
        let t0 = Instant::now();
        let (theta, s) = ritz(h.submatrix(0, 0, q, q))?;
        let s_last = s.subrows(q - b, b);
        let mut cand = Vec::new();
        for (i, &th) in theta.iter().enumerate() {
            if th == 0.0 || !th.is_finite() {
                continue;
            }
            let om2 = sigma + 1.0 / th;
            if !in_window(om2) {
                continue;
            }
            // Half the tolerance: the estimate is within a small factor of the true residual.
            if estimate(r.as_ref(), s_last, i, th, om2, task.floor) <= 0.5 * task.tol || give_up {
                cand.push(i);
            }
        }
        out.t_ritz += t0.elapsed().as_secs_f64();
        let in_slice = |i: &usize| in_slice_w2(sigma + 1.0 / theta[*i]);
        let cand_in = cand.iter().filter(|i| in_slice(i)).count();
        if (cand_in >= task.need && out.blocks >= next_check) || give_up {
            let t0 = Instant::now();
            let sel = Mat::from_fn(q, cand.len(), |i, j| s[(i, cand[j])]);
            let mut y = tall::mul(v.subcols(0, q), sel.as_ref(), par);
            // Purification z = T y / θ = y + W R s_last / θ (W: the next block): one more
            // application of T, for free, removes the high-frequency error of y, so that
            // Kz − ω²Mz = −M W R s_last / θ² is the recurrence residual itself.
            let sl = Mat::from_fn(b, cand.len(), |i, j| s[(q - b + i, cand[j])] / theta[cand[j]]);
            let mut c = Mat::<f64>::zeros(b, cand.len());
            matmul(c.as_mut(), Accum::Replace, r.as_ref(), sl.as_ref(), 1.0, Par::Seq);
            tall::nn(y.as_mut(), Accum::Add, w.as_ref(), c.as_ref(), 1.0, par);
            // The residual does not depend on the scale of y: the products it forms also give
            // the M-norms that normalize y afterwards.
            let om2: Vec<f64> = cand.iter().map(|&i| sigma + 1.0 / theta[i]).collect();
            let (res, m_norm2) = residuals(task.k, task.m, y.as_ref(), &om2, task.floor, par);
            for (j, &nrm2) in m_norm2.iter().enumerate() {
                let nrm = nrm2.max(0.0).sqrt();
                if nrm > 0.0 {
                    for i in 0..n {
                        y[(i, j)] /= nrm;
                    }
                }
            }
            let ok: Vec<usize> = (0..cand.len()).filter(|&j| res[j] <= task.tol).collect();
            let ok_in = ok.iter().filter(|&&j| in_slice_w2(om2[j])).count();
            if trace {
                let worst = res.iter().fold(0.0f64, |a, &b| a.max(b));
                let best = res.iter().fold(f64::INFINITY, |a, &b| a.min(b));
                eprintln!(
                    "    q {q} b {b} need {} cand {} cand_in {cand_in} ok {} ok_in {ok_in} res {best:.1e}..{worst:.1e} \
                     restarts {restarts} solve {:.1} orth {:.1} ritz {:.1}",
                    task.need,
                    cand.len(),
                    ok.len(),
                    out.t_solve,
                    out.t_orth,
                    out.t_ritz
                );
            }
            out.t_ritz += t0.elapsed().as_secs_f64();
            if ok_in > best_ok {
                (best_ok, fruitless_checks) = (ok_in, 0);
            } else {
                fruitless_checks += 1;
            }
            out.stagnated = fruitless_checks >= MAX_FRUITLESS_CHECKS && ok_in < task.need;
            if ok_in >= task.need || give_up || out.stagnated {
                out.omega2 = ok.iter().map(|&j| om2[j]).collect();
                out.residuals = ok.iter().map(|&j| res[j]).collect();
                if ok.len() == cand.len() {
                    out.vectors = y;
                } else {
                    out.vectors = Mat::from_fn(n, ok.len(), |i, j| y[(i, ok[j])]);
                }
                return Ok(out);
            }
            // True residuals cost a sparse product per candidate: back off after a miss.
            next_check = out.blocks + 2;
        }
        if full {
            // Thick restart: keep the Ritz vectors nearest the wanted window.
            let t0 = Instant::now();
            let mut order: Vec<usize> = (0..q)
                .filter(|&i| theta[i].is_finite() && theta[i] != 0.0)
                .collect();
            let dist = |i: usize| {
                let om2 = sigma + 1.0 / theta[i];
                if om2 < task.lo {
                    (task.lo - om2) / (task.hi - task.lo)
                } else if om2 >= task.hi {
                    (om2 - task.hi) / (task.hi - task.lo)
                } else {
                    0.0
                }
            };
            order.sort_by(|&x, &y| {
                dist(x)
                    .total_cmp(&dist(y))
                    .then(theta[y].abs().total_cmp(&theta[x].abs()))
            });
            let keep = (task.need + 2 * b)
                .max(cap / 2)
                .min(cap.saturating_sub(2 * b))
                .max(1)
                .min(order.len());
            order.truncate(keep);
            let sk = Mat::from_fn(q, keep, |i, j| s[(i, order[j])]);
            let mut y = tall::mul(v.subcols(0, q), sk.as_ref(), par);
            v.subcols_mut(0, keep).copy_from(&y);
            tall::nn(
                y.as_mut(),
                Accum::Replace,
                mv.subcols(0, q),
                sk.as_ref(),
                1.0,
                par,
            );
            mv.subcols_mut(0, keep).copy_from(&y);
            drop(y);
            // Coupling of the kept vectors to the residual block: R · S_last,k.
            let mut c = Mat::<f64>::zeros(b, keep);
            let sl = Mat::from_fn(b, keep, |i, j| s[(q - b + i, order[j])]);
            matmul(c.as_mut(), Accum::Replace, r.as_ref(), sl.as_ref(), 1.0, Par::Seq);
            h.fill(0.0);
            for (j, &i) in order.iter().enumerate() {
                h[(j, j)] = theta[i];
            }
            h.submatrix_mut(keep, 0, b, keep).copy_from(&c);
            h.submatrix_mut(0, keep, keep, b).copy_from(c.transpose());
            v.subcols_mut(keep, b).copy_from(&w);
            mv.subcols_mut(keep, b).copy_from(&mw);
            mv_last = mw;
            q = keep + b;
            restarts += 1;
            out.restarts += 1;
            out.t_orth += t0.elapsed().as_secs_f64();
            continue;
        }
        v.subcols_mut(q, b).copy_from(&w);
        mv.subcols_mut(q, b).copy_from(&mw);
        h.submatrix_mut(q, q - b, b, b).copy_from(&r);
        h.submatrix_mut(q - b, q, b, b).copy_from(r.transpose());
        mv_last = mw;
        q += b;
    }
}

/// Failed true-residual checks in a row, with no more pairs accepted than before, after which
/// a run gives up on its shift (see [`LanczosRun::stagnated`]).
const MAX_FRUITLESS_CHECKS: usize = 4;

/// Eigen-decomposition of the symmetrized projected matrix.
fn ritz(h: MatRef<'_, f64>) -> Result<(Vec<f64>, Mat<f64>), ModalError> {
    let q = h.nrows();
    let hs = Mat::from_fn(q, q, |i, j| 0.5 * (h[(i, j)] + h[(j, i)]));
    let e = hs
        .self_adjoint_eigen(Side::Lower)
        .map_err(|_| ModalError::DenseNoConvergence)?;
    let theta = (0..q).map(|i| e.S()[i]).collect();
    Ok((theta, e.U().to_owned()))
}
