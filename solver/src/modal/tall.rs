//! Dense products with tall matrices ($n \times k$, $n \gg k$): $A^\top B$ and $C \mathrel{+}= \alpha A B$,
//! parallelized over blocks of rows, one sequential kernel per block.
//!
//! These are the kernels of block Gram–Schmidt and Rayleigh–Ritz. faer's own parallel
//! kernel for $A^\top B$ with a long inner dimension was an order of magnitude slower than its
//! sequential one ($n = 104\,580$, $k = 250$, 8 columns: 332 ms against 32 ms on 2 threads), so
//! with `Par::Rayon` the rows are split here instead: each thread forms the product of its rows
//! and the partial $k \times m$ results are summed. Sparse × dense products ([`sparse_mul`]) are
//! split by columns of the dense factor instead.

use super::Csc;
use faer::linalg::matmul::matmul;
use faer::sparse::linalg::matmul::sparse_dense_matmul;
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

/// $Y = A X$ for sparse $A$ ($n \times n$) and dense $X$, the columns of $X$ split among the threads
/// of `par`.
pub fn sparse_mul(a: &Csc, x: MatRef<'_, f64>, par: Par) -> Mat<f64> {
    let mut y = Mat::<f64>::zeros(a.nrows(), x.ncols());
    let parts = par.degree().max(1).min(x.ncols()).max(1);
    if parts == 1 || a.nrows() < MIN_ROWS {
        sparse_dense_matmul(y.as_mut(), Accum::Replace, a.as_ref(), x, 1.0, Par::Seq);
        return y;
    }
    let step = x.ncols().div_ceil(parts);
    let mut pieces = Vec::with_capacity(parts);
    let mut rest = y.as_mut();
    let mut c0 = 0;
    while c0 < x.ncols() {
        let len = step.min(x.ncols() - c0);
        let (left, right) = rest.split_at_col_mut(len);
        pieces.push((c0, len, left));
        rest = right;
        c0 += len;
    }
    use rayon::prelude::*;
    pieces.into_par_iter().for_each(|(c0, len, piece)| {
        sparse_dense_matmul(
            piece,
            Accum::Replace,
            a.as_ref(),
            x.subcols(c0, len),
            1.0,
            Par::Seq,
        );
    });
    y
}

#[cfg(test)]
mod tests {
    use super::*;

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
}
