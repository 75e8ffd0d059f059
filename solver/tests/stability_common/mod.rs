//! Helpers shared by the stability tests.
#![allow(dead_code)]

use faer::linalg::solvers::Solve;
use faer::sparse::Triplet;
use faer::{c64, Mat};
use wheelrail_solver::modal::Csc;

/// Deterministic pseudo-random numbers in [0, 1).
pub struct Lcg(pub u64);
impl Lcg {
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Sparse copy of a dense matrix (exact zeros dropped).
pub fn sparse(a: &Mat<f64>) -> Csc {
    let mut t = Vec::new();
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            if a[(i, j)] != 0.0 {
                t.push(Triplet::new(i, j, a[(i, j)]));
            }
        }
    }
    Csc::try_new_from_triplets(a.nrows(), a.ncols(), &t).unwrap()
}

/// Eigenvalues of the full quadratic problem by a dense companion matrix
/// [[0, I], [−M⁻¹K, −M⁻¹C]] (reference), with Im ≥ 0 only.
pub fn reference_eigenvalues(m: &Mat<f64>, c: &Mat<f64>, k: &Mat<f64>) -> Vec<c64> {
    let n = m.nrows();
    let lu = m.partial_piv_lu();
    let mk = lu.solve(k);
    let mc = lu.solve(c);
    let a = Mat::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
        (true, true) => 0.0,
        (true, false) => f64::from(u8::from(j - n == i)),
        (false, true) => -mk[(i - n, j)],
        (false, false) => -mc[(i - n, j - n)],
    });
    let ev = a.eigenvalues().unwrap();
    ev.into_iter().filter(|l: &c64| l.im >= 0.0).collect()
}

/// Random sparse-ish quadratic system of size n: (M SPD, C ≥ 0, K SPD, Kf unsymmetric).
pub fn random_system(n: usize, seed: u64) -> [Mat<f64>; 4] {
    let mut r = Lcg(seed);
    let mut m = Mat::<f64>::zeros(n, n);
    let mut k = Mat::<f64>::zeros(n, n);
    let mut kf = Mat::<f64>::zeros(n, n);
    for i in 0..n {
        m[(i, i)] = 1.0 + r.next();
        k[(i, i)] = 200.0 + 100.0 * r.next();
        if i + 1 < n {
            let km = 100.0 * (1.0 + r.next());
            let mm = 0.2 * r.next();
            k[(i, i)] += km;
            k[(i + 1, i + 1)] += km;
            k[(i, i + 1)] -= km;
            k[(i + 1, i)] -= km;
            m[(i, i + 1)] += mm;
            m[(i + 1, i)] += mm;
            m[(i, i)] += mm;
            m[(i + 1, i + 1)] += mm;
        }
    }
    for _ in 0..n / 3 + 1 {
        let i = (r.next() * n as f64) as usize % n;
        let j = (r.next() * n as f64) as usize % n;
        kf[(i, j)] += 400.0 * (r.next() - 0.3);
    }
    let c = Mat::from_fn(n, n, |i, j| 0.01 * m[(i, j)] + 1e-3 * k[(i, j)]);
    [m, c, k, kf]
}

/// Distance from `l` to the nearest entry of `set`, relative to |l|.
pub fn nearest_rel(l: c64, set: &[c64]) -> f64 {
    set.iter().map(|&s| (s - l).norm()).fold(f64::INFINITY, f64::min) / l.norm()
}
