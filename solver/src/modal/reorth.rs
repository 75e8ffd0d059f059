//! Reorthogonalization of a new Lanczos block $W = T V_k$ against the $M$-orthonormal Krylov
//! basis $V$ and the locked vectors $Y$, all matrix–matrix products.
//!
//! In exact arithmetic $T V_k$ has components only along the last two blocks of $V$ (the
//! block three-term recurrence) and, after a thick restart, along the kept Ritz vectors. The
//! block is therefore first cleared of the last two blocks (a pass over $2b$ columns), then
//! passed once against all of $V$ and $Y$: what that pass removes are rounding errors, small
//! against what is left of $W$, so one pass leaves $W$ orthogonal to working precision. Where
//! it is not small — a column whose $M$-norm the global pass reduces below $1/\sqrt2$ of its
//! value, as after a restart or when $W$ has almost cancelled — the pass against $V$ is
//! repeated (the criterion of Daniel, Gragg, Kaufman and Stewart, 1976). The norms come free:
//! $\|w\|_M^2$ before the pass is $\|w\|_M^2$ after it plus the squared coefficients it removed.
//!
//! Against two full passes of classical Gram–Schmidt over all of $V$ this saves one pass of
//! $q$ columns per block step whenever the repetition is not needed.

use super::lanczos::{spmm, Basis};
use super::{tall, Csc};
use faer::{Accum, Mat, Par};

/// A global pass is repeated for a column whose $M$-norm it reduced below this fraction.
const REPEAT_BELOW: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// One pass of block Gram–Schmidt of `w` against the $M$-orthonormal basis `o`:
/// $H = (MO)^\top W$, $W \leftarrow W - OH$. Returns $H$.
pub(super) fn pass(w: &mut Mat<f64>, o: Basis<'_>, par: Par) -> Mat<f64> {
    let h = tall::tn(o.1, w.as_ref(), par);
    tall::nn(w.as_mut(), Accum::Add, o.0, h.as_ref(), -1.0, par);
    h
}

/// Squared column norms of `h`, added to `acc`.
fn add_squared_columns(acc: &mut [f64], h: &Mat<f64>) {
    for (j, a) in acc.iter_mut().enumerate() {
        *a += h.col(j).iter().map(|x| x * x).sum::<f64>();
    }
}

/// Reorthogonalizes the block `w` against the Krylov basis `krylov` (q columns) and the locked
/// vectors `locked` as the module docs describe. Returns the summed coefficients against
/// `krylov` (q × b, a block column of the projected matrix) and $MW$ of the result.
pub(super) fn reorthogonalize(
    w: &mut Mat<f64>,
    krylov: Basis<'_>,
    locked: Basis<'_>,
    m: &Csc,
    par: Par,
) -> (Mat<f64>, Mat<f64>) {
    let (q, b) = (krylov.0.ncols(), w.ncols());
    let mut h = Mat::<f64>::zeros(q, b);
    let recent = (2 * b).min(q);
    if recent > 0 {
        let start = q - recent;
        let tail: Basis<'_> = (krylov.0.subcols(start, recent), krylov.1.subcols(start, recent));
        let hl = pass(w, tail, par);
        let mut rows = h.subrows_mut(start, recent);
        rows += &hl;
    }
    let mut removed = vec![0.0; b];
    if q > 0 {
        let hg = pass(w, krylov, par);
        add_squared_columns(&mut removed, &hg);
        h += &hg;
    }
    if locked.0.ncols() > 0 {
        let hy = pass(w, locked, par);
        add_squared_columns(&mut removed, &hy);
    }
    let mut mw = spmm(m, w.as_ref(), par);
    let cut = REPEAT_BELOW * REPEAT_BELOW;
    let repeat = (0..b).any(|j| {
        let after: f64 = w.col(j).iter().zip(mw.col(j).iter()).map(|(x, y)| x * y).sum();
        after < cut * (after + removed[j])
    });
    if repeat && q > 0 {
        h += &pass(w, krylov, par);
        mw = spmm(m, w.as_ref(), par);
    }
    (h, mw)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::modal::lanczos::Rng;
    use faer::sparse::Triplet;

    /// A tridiagonal SPD mass-like matrix (diagonal 4, off-diagonals 1).
    fn mass(n: usize) -> Csc {
        let mut t = Vec::new();
        for i in 0..n {
            t.push(Triplet::new(i, i, 4.0));
            if i + 1 < n {
                t.push(Triplet::new(i, i + 1, 1.0));
                t.push(Triplet::new(i + 1, i, 1.0));
            }
        }
        Csc::try_new_from_triplets(n, n, &t).expect("valid triplets")
    }

    /// An M-orthonormal n × q basis (Gram–Schmidt, twice, of pseudo-random columns).
    fn basis(m: &Csc, q: usize, rng: &mut Rng) -> (Mat<f64>, Mat<f64>) {
        let n = m.nrows();
        let mut v = Mat::<f64>::zeros(n, q);
        for j in 0..q {
            let mut x = Mat::from_fn(n, 1, |_, _| rng.next());
            for _ in 0..2 {
                if j > 0 {
                    let mv = spmm(m, v.subcols(0, j), Par::Seq);
                    pass(&mut x, (v.subcols(0, j), mv.as_ref()), Par::Seq);
                }
            }
            let mx = spmm(m, x.as_ref(), Par::Seq);
            let nrm = (0..n).map(|i| x[(i, 0)] * mx[(i, 0)]).sum::<f64>().sqrt();
            for i in 0..n {
                v[(i, j)] = x[(i, 0)] / nrm;
            }
        }
        let mv = spmm(m, v.as_ref(), Par::Seq);
        (v, mv)
    }

    fn max_abs(a: &Mat<f64>) -> f64 {
        let mut out = 0.0f64;
        for j in 0..a.ncols() {
            for i in 0..a.nrows() {
                out = out.max(a[(i, j)].abs());
            }
        }
        out
    }

    /// A block with components of size `big` along the last two blocks of the basis, `old` along
    /// the rest and `small` beyond it must come out M-orthogonal to the basis, with
    /// W_old = V H + W_new.
    fn check(big: f64, old: f64, small: f64) {
        let (n, q, l, b) = (400, 40, 10, 4);
        let m = mass(n);
        let mut rng = Rng::new(7);
        let (all, mall) = basis(&m, q + l + b, &mut rng);
        let (v, mv) = (all.subcols(0, q), mall.subcols(0, q));
        let (y, my) = (all.subcols(q, l), mall.subcols(q, l));
        let fresh = all.subcols(q + l, b);
        let coef = Mat::from_fn(q, b, |i, _| if i + 2 * b >= q { big } else { old } * rng.next());
        let mut w = Mat::from_fn(n, b, |i, j| small * fresh[(i, j)]);
        tall::nn(w.as_mut(), Accum::Add, v, coef.as_ref(), 1.0, Par::Seq);
        let yc = Mat::from_fn(l, b, |_, _| 1e-3 * rng.next());
        tall::nn(w.as_mut(), Accum::Add, y, yc.as_ref(), 1.0, Par::Seq);
        let original = w.clone();
        let (h, mw) = reorthogonalize(&mut w, (v, mv), (y, my), &m, Par::Seq);
        let scale = small.max(f64::EPSILON * big);
        let along_v = tall::tn(mv, w.as_ref(), Par::Seq);
        let along_y = tall::tn(my, w.as_ref(), Par::Seq);
        assert!(
            max_abs(&along_v) < 1e-12 * scale.max(1e-3),
            "{:e}",
            max_abs(&along_v)
        );
        assert!(
            max_abs(&along_y) < 1e-12 * scale.max(1e-3),
            "{:e}",
            max_abs(&along_y)
        );
        assert!(
            max_abs(&(&h - &coef)) < 1e-12 * big,
            "{:e}",
            max_abs(&(&h - &coef))
        );
        let mw_exact = spmm(&m, w.as_ref(), Par::Seq);
        assert!(max_abs(&(&mw - &mw_exact)) < 1e-14 * max_abs(&mw_exact).max(1e-300));
        // What was removed is V H plus the locked components: the rest is the fresh part.
        let mut rebuilt = w.clone();
        tall::nn(rebuilt.as_mut(), Accum::Add, v, h.as_ref(), 1.0, Par::Seq);
        tall::nn(rebuilt.as_mut(), Accum::Add, y, yc.as_ref(), 1.0, Par::Seq);
        assert!(max_abs(&(&rebuilt - &original)) < 1e-12 * big.max(small));
    }

    #[test]
    fn a_lanczos_like_block_ends_orthogonal_in_one_global_pass() {
        // The recurrence's components along the last two blocks, rounding-size ones elsewhere.
        check(1.0, 1e-13, 0.5);
    }

    #[test]
    fn a_block_coupled_to_the_whole_basis_ends_orthogonal() {
        // As after a thick restart: O(1) components along every kept vector.
        check(1.0, 1.0, 0.5);
    }

    #[test]
    fn a_block_almost_inside_the_basis_is_passed_again_and_ends_orthogonal() {
        // Cancellation: 1e-9 of fresh direction under O(1) components along V.
        check(1.0, 1.0, 1e-9);
    }
}
