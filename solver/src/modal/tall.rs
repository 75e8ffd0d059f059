//! Dense products with tall matrices ($n \times k$, $n \gg k$): $A^\top B$ and $C \mathrel{+}= \alpha A B$,
//! parallelized over blocks of rows, one sequential kernel per block.
//!
//! These are the kernels of block Gram–Schmidt and Rayleigh–Ritz. faer's own parallel
//! kernel for $A^\top B$ with a long inner dimension was an order of magnitude slower than its
//! sequential one ($n = 104\,580$, $k = 250$, 8 columns: 332 ms against 32 ms on 2 threads), so
//! with `Par::Rayon` the rows are split here instead: each thread forms the product of its rows
//! and the partial $k \times m$ results are summed. Sparse × dense products ([`sparse_mul`]) are
//! split into panels of eight columns of the dense factor instead.

use super::Csc;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par};

/// Rows per block below which a product is not split.
const MIN_ROWS: usize = 8192;

/// Row blocks for `par`: (start, len) pairs covering `0..n`.
fn row_blocks(n: usize, par: Par) -> Vec<(usize, usize)> {
    let parts = par.degree().max(1).min(n.div_ceil(MIN_ROWS)).max(1);
    let step = n.div_ceil(parts).max(1);
    (0..n).step_by(step).map(|r| (r, step.min(n - r))).collect()
}

/// $A^\top B$ for $A$ ($n \times k$) and $B$ ($n \times m$).
pub fn tn(a: MatRef<'_, f64>, b: MatRef<'_, f64>, par: Par) -> Mat<f64> {
    let blocks = row_blocks(a.nrows(), par);
    let partial = |&(r, len): &(usize, usize)| {
        let mut h = Mat::<f64>::zeros(a.ncols(), b.ncols());
        matmul(
            h.as_mut(),
            Accum::Replace,
            a.subrows(r, len).transpose(),
            b.subrows(r, len),
            1.0,
            Par::Seq,
        );
        h
    };
    if blocks.len() <= 1 {
        return blocks
            .first()
            .map_or_else(|| Mat::zeros(a.ncols(), b.ncols()), partial);
    }
    use rayon::prelude::*;
    let parts: Vec<Mat<f64>> = blocks.par_iter().map(partial).collect();
    let mut sum = Mat::<f64>::zeros(a.ncols(), b.ncols());
    for p in &parts {
        sum += p;
    }
    sum
}

/// $C \leftarrow C + \alpha A B$ (`Accum::Add`) or $C \leftarrow \alpha A B$ (`Accum::Replace`) for
/// $A$ ($n \times k$), $B$ ($k \times m$), $C$ ($n \times m$).
pub fn nn(c: MatMut<'_, f64>, accum: Accum, a: MatRef<'_, f64>, b: MatRef<'_, f64>, alpha: f64, par: Par) {
    let blocks = row_blocks(a.nrows(), par);
    if blocks.len() <= 1 {
        matmul(c, accum, a, b, alpha, Par::Seq);
        return;
    }
    let mut pieces = Vec::with_capacity(blocks.len());
    let mut rest = c;
    for &(r, len) in &blocks {
        let (top, bottom) = rest.split_at_row_mut(len);
        pieces.push((r, len, top));
        rest = bottom;
    }
    use rayon::prelude::*;
    pieces.into_par_iter().for_each(|(r, len, top)| {
        matmul(top, accum, a.subrows(r, len), b, alpha, Par::Seq);
    });
}

/// $A B$ as a new matrix.
pub fn mul(a: MatRef<'_, f64>, b: MatRef<'_, f64>, par: Par) -> Mat<f64> {
    let mut c = Mat::<f64>::zeros(a.nrows(), b.ncols());
    nn(c.as_mut(), Accum::Replace, a, b, 1.0, par);
    c
}

/// Columns of X per panel of [`sparse_mul`]: one cache line of f64.
const PANEL: usize = 8;

/// $Y = A X$ for sparse $A$ and dense $X$, in panels of [`PANEL`] columns of $X$ spread over the
/// threads of `par`. Within a panel Y is held row by row and the panel's row of X is gathered
/// once per column of A, so that each stored entry of A updates one cache line of Y (faer's
/// column-at-a-time product of the default model's K with 64 columns took 0.77 s; see the
/// benchmark in the README).
pub fn sparse_mul(a: &Csc, x: MatRef<'_, f64>, par: Par) -> Mat<f64> {
    let mut y = Mat::<f64>::zeros(a.nrows(), x.ncols());
    let mut panels = Vec::with_capacity(x.ncols().div_ceil(PANEL));
    let mut rest = y.as_mut();
    let mut c0 = 0;
    while c0 < x.ncols() {
        let len = PANEL.min(x.ncols() - c0);
        let (left, right) = rest.split_at_col_mut(len);
        panels.push((x.subcols(c0, len), left));
        rest = right;
        c0 += len;
    }
    if par.degree() <= 1 || panels.len() == 1 {
        panels.into_iter().for_each(|(x, y)| sparse_panel(a, x, y));
    } else {
        use rayon::prelude::*;
        panels.into_par_iter().for_each(|(x, y)| sparse_panel(a, x, y));
    }
    y
}

/// $Y = A X$ for one panel of at most [`PANEL`] columns.
fn sparse_panel(a: &Csc, x: MatRef<'_, f64>, mut y: MatMut<'_, f64>) {
    let w = x.ncols();
    if a.compute_nnz() < a.nrows() {
        // Fewer entries than rows (the friction coupling): scatter them directly.
        for j in 0..a.ncols() {
            for (&i, &v) in a.row_idx_of_col_raw(j).iter().zip(a.val_of_col(j)) {
                for c in 0..w {
                    y[(i, c)] += v * x[(j, c)];
                }
            }
        }
        return;
    }
    let columns: Vec<std::borrow::Cow<'_, [f64]>> = (0..w)
        .map(|c| match x.col(c).try_as_col_major() {
            Some(col) => std::borrow::Cow::Borrowed(col.as_slice()),
            None => std::borrow::Cow::Owned(x.col(c).iter().copied().collect()),
        })
        .collect();
    PANEL_ROWS.with_borrow_mut(|yt| {
        yt.clear();
        yt.resize(a.nrows() * PANEL, 0.0);
        let mut xj = [0.0; PANEL];
        for j in 0..a.ncols() {
            for (v, col) in xj.iter_mut().zip(&columns) {
                *v = col[j];
            }
            for (&i, &v) in a.row_idx_of_col_raw(j).iter().zip(a.val_of_col(j)) {
                let yi = &mut yt[i * PANEL..(i + 1) * PANEL];
                for (yv, &xv) in yi.iter_mut().zip(&xj) {
                    *yv += v * xv;
                }
            }
        }
        for c in 0..w {
            for (yv, row) in y.as_mut().col_mut(c).iter_mut().zip(yt.chunks_exact(PANEL)) {
                *yv = row[c];
            }
        }
    });
}

thread_local! {
    /// The row-major panel of Y of [`sparse_panel`], kept per thread from one product to the
    /// next: a fresh n × 8 buffer (6.7 MB on the default model) is mapped anew by the allocator
    /// and costs a page fault per 4 KiB, over thousands of products per real-mode solve.
    static PANEL_ROWS: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::linalg::matmul::sparse_dense_matmul;
    use faer::sparse::Triplet;

    fn sample(n: usize, k: usize, seed: usize) -> Mat<f64> {
        Mat::from_fn(n, k, |i, j| {
            (((i * 31 + j * 17 + seed) % 101) as f64 - 50.0) / 50.0
        })
    }

    #[test]
    fn split_products_equal_the_sequential_ones() {
        let n = 3 * MIN_ROWS + 5;
        let (a, b, x) = (sample(n, 7, 1), sample(n, 3, 2), sample(7, 3, 3));
        let par = Par::rayon(3);
        assert!(row_blocks(n, par).len() == 3);
        let mut want = Mat::<f64>::zeros(7, 3);
        matmul(
            want.as_mut(),
            Accum::Replace,
            a.transpose(),
            b.as_ref(),
            1.0,
            Par::Seq,
        );
        let got = tn(a.as_ref(), b.as_ref(), par);
        assert!((&got - &want).norm_max() <= 1e-12 * want.norm_max());
        let mut c_want = b.clone();
        matmul(
            c_want.as_mut(),
            Accum::Add,
            a.as_ref(),
            x.as_ref(),
            -0.5,
            Par::Seq,
        );
        let mut c = b.clone();
        nn(c.as_mut(), Accum::Add, a.as_ref(), x.as_ref(), -0.5, par);
        assert!((&c - &c_want).norm_max() <= 1e-12 * c_want.norm_max());
        let blocks = row_blocks(n, par);
        assert_eq!(blocks.iter().map(|b| b.1).sum::<usize>(), n);
    }

    #[test]
    fn split_sparse_product_equals_the_sequential_one() {
        let n = MIN_ROWS + 3;
        let trip: Vec<_> = (0..n)
            .flat_map(|i| {
                let mut t = vec![faer::sparse::Triplet::new(i, i, 2.0 + (i % 7) as f64)];
                if i + 1 < n {
                    t.push(faer::sparse::Triplet::new(i, i + 1, -1.0));
                    t.push(faer::sparse::Triplet::new(i + 1, i, -1.0));
                }
                t
            })
            .collect();
        let a = Csc::try_new_from_triplets(n, n, &trip).expect("valid triplets");
        let x = sample(n, 5, 4);
        let mut want = Mat::<f64>::zeros(n, 5);
        sparse_dense_matmul(
            want.as_mut(),
            Accum::Replace,
            a.as_ref(),
            x.as_ref(),
            1.0,
            Par::Seq,
        );
        let got = sparse_mul(&a, x.as_ref(), Par::rayon(2));
        assert!((&got - &want).norm_max() <= 1e-14 * want.norm_max());
    }

    #[test]
    fn short_and_empty_matrices_are_not_split() {
        assert_eq!(row_blocks(100, Par::rayon(4)).len(), 1);
        assert!(row_blocks(0, Par::rayon(4)).is_empty());
        let z = tn(
            Mat::<f64>::zeros(0, 2).as_ref(),
            Mat::<f64>::zeros(0, 3).as_ref(),
            Par::rayon(2),
        );
        assert_eq!((z.nrows(), z.ncols()), (2, 3));
    }

    /// An unsymmetric n × n matrix with `per_col` pseudo-random entries per column (duplicates
    /// summed), and its dense copy.
    fn sparse(n: usize, per_col: usize) -> (Csc, Mat<f64>) {
        let mut seed = 12345u64;
        let mut next = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            seed >> 33
        };
        let mut t = Vec::new();
        let mut dense = Mat::<f64>::zeros(n, n);
        for j in 0..n {
            for _ in 0..per_col {
                let i = (next() as usize) % n;
                let v = (next() % 1000) as f64 / 250.0 - 2.0;
                t.push(Triplet::new(i, j, v));
                dense[(i, j)] += v;
            }
        }
        (
            Csc::try_new_from_triplets(n, n, &t).expect("valid triplets"),
            dense,
        )
    }

    fn max_diff(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
        (0..a.ncols())
            .flat_map(|j| (0..a.nrows()).map(move |i| (i, j)))
            .map(|(i, j)| (a[(i, j)] - b[(i, j)]).abs())
            .fold(0.0, f64::max)
    }

    /// Panels of 8 with a ragged last one, on one and two threads, contiguous and strided X, and
    /// the direct path of a matrix with fewer entries than rows: all equal the dense product.
    #[test]
    fn sparse_mul_equals_the_dense_product() {
        let few = [
            Triplet::new(3, 7, 2.0),
            Triplet::new(7, 3, -1.5),
            Triplet::new(0, 299, 0.5),
        ];
        let mut few_dense = Mat::<f64>::zeros(300, 300);
        for e in &few {
            few_dense[(e.row, e.col)] += e.val;
        }
        let cases = [
            sparse(300, 5),
            sparse(40, 1),
            (
                Csc::try_new_from_triplets(300, 300, &few).expect("valid triplets"),
                few_dense,
            ),
        ];
        for (a, dense) in &cases {
            let n = a.nrows();
            for w in [1, 8, 13] {
                let x = Mat::<f64>::from_fn(n, w, |i, j| ((i * 7 + j * 3) % 11) as f64 - 5.0);
                let expected = dense * &x;
                for par in [Par::Seq, Par::rayon(2)] {
                    let y = sparse_mul(a, x.as_ref(), par);
                    assert!(max_diff(&y, &expected) < 1e-12, "n {n}, w {w}, {par:?}");
                }
                // A strided view (the transpose of a row-major copy) is copied column by column.
                let xt = x.transpose().to_owned();
                let y = sparse_mul(a, xt.transpose(), Par::Seq);
                assert!(max_diff(&y, &expected) < 1e-12, "strided, n {n}, w {w}");
            }
        }
    }
}
