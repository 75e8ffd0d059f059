//! Small dense kernels for the reduced model, all single-threaded (`Par::Seq`): the reduced model
//! runs inside an FMU, which must not start a global thread pool in its host process.

use faer::linalg::matmul::matmul;
use faer::traits::math_utils::abs;
use faer::traits::ComplexField;
use faer::{Accum, Mat, MatRef, Par};

/// `a · b`.
pub fn mul(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    let mut c = Mat::zeros(a.nrows(), b.ncols());
    matmul(c.as_mut(), Accum::Replace, a, b, 1.0, Par::Seq);
    c
}

/// `y += alpha · x` (same shapes).
pub fn axpy(y: &mut Mat<f64>, alpha: f64, x: &Mat<f64>) {
    for j in 0..y.ncols() {
        for i in 0..y.nrows() {
            y[(i, j)] += alpha * x[(i, j)];
        }
    }
}

/// LU factors with partial pivoting, PA = LU, of a real or complex matrix.
pub struct Lu<T: ComplexField<Real = f64> = f64> {
    lu: Mat<T>,
    fwd: Vec<usize>,
    bwd: Vec<usize>,
}

impl<T: ComplexField<Real = f64>> Lu<T> {
    /// Factors `a`; `None` when a pivot is zero or not finite (singular or invalid matrix).
    pub fn new(a: MatRef<'_, T>) -> Option<Lu<T>> {
        let n = a.nrows();
        assert_eq!(n, a.ncols(), "LU of a non-square matrix");
        let mut lu = a.to_owned();
        let mut fwd = vec![0usize; n];
        let mut bwd = vec![0usize; n];
        let scratch = faer::linalg::lu::partial_pivoting::factor::lu_in_place_scratch::<usize, T>(
            n,
            n,
            Par::Seq,
            Default::default(),
        );
        let mut buf = faer::dyn_stack::MemBuffer::new(scratch);
        let stack = faer::dyn_stack::MemStack::new(&mut buf);
        faer::linalg::lu::partial_pivoting::factor::lu_in_place(
            lu.as_mut(),
            &mut fwd,
            &mut bwd,
            Par::Seq,
            stack,
            Default::default(),
        );
        let pivot = |i: usize| abs(&lu[(i, i)]);
        let scale = (0..n).map(pivot).fold(0.0, f64::max);
        if (0..n).any(|i| !pivot(i).is_finite() || pivot(i) <= 1e-300 + 1e-15 * scale) {
            return None;
        }
        Some(Lu { lu, fwd, bwd })
    }

    /// Solves `A X = b`.
    pub fn solve(&self, b: MatRef<'_, T>) -> Mat<T> {
        let n = self.lu.nrows();
        let mut x = Mat::zeros(n, b.ncols());
        let perm = faer::perm::PermRef::new_checked(&self.fwd, &self.bwd, n);
        faer::perm::permute_rows(x.as_mut(), b, perm);
        faer::linalg::triangular_solve::solve_unit_lower_triangular_in_place(
            self.lu.as_ref(),
            x.as_mut(),
            Par::Seq,
        );
        faer::linalg::triangular_solve::solve_upper_triangular_in_place(
            self.lu.as_ref(),
            x.as_mut(),
            Par::Seq,
        );
        x
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(n: usize) -> Mat<f64> {
        Mat::from_fn(n, n, |i, j| {
            ((i * 7 + j * 13) % 11) as f64 - 5.0 + if i == j { 3.0 } else { 0.0 }
        })
    }

    #[test]
    fn lu_solve_residual() {
        let a = sample(9);
        let b = Mat::from_fn(9, 2, |i, j| (i + 3 * j) as f64);
        let x = Lu::new(a.as_ref()).expect("regular").solve(b.as_ref());
        let r = mul(a.as_ref(), x.as_ref());
        for j in 0..2 {
            for i in 0..9 {
                assert!((r[(i, j)] - b[(i, j)]).abs() < 1e-10);
            }
        }
    }
}
