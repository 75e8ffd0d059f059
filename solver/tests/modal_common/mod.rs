//! Spring–mass lattices and random pencils shared by the modal tests.
#![allow(dead_code)]

use faer::sparse::Triplet;
use faer::Mat;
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

/// Scalar spring–mass lattice on an `dims` grid: a spring of stiffness k_e between grid
/// neighbours with consistent (two-node bar) mass m_e/6·[[2,1],[1,2]], plus ground springs
/// `ground` on every node (0 for a free lattice). `jitter` > 0 randomizes k_e and m_e by
/// that relative amount (generic, simple spectrum); 0 keeps the lattice symmetric.
pub fn lattice(dims: &[usize], ground: f64, jitter: f64, seed: u64) -> (Csc, Csc) {
    let n: usize = dims.iter().product();
    let mut rng = Lcg(seed);
    let mut kt = Vec::new();
    let mut mt = Vec::new();
    let stride: Vec<usize> = (0..dims.len()).map(|d| dims[..d].iter().product()).collect();
    for node in 0..n {
        if ground != 0.0 {
            kt.push(Triplet::new(node, node, ground));
        }
        mt.push(Triplet::new(node, node, 1e-3));
        for d in 0..dims.len() {
            let coord = (node / stride[d]) % dims[d];
            if coord + 1 == dims[d] {
                continue;
            }
            let other = node + stride[d];
            let ke = 1.0e6 * (1.0 + jitter * (rng.next() - 0.5));
            let me = 1.0 * (1.0 + jitter * (rng.next() - 0.5));
            for (i, j, s) in [
                (node, node, 1.0),
                (other, other, 1.0),
                (node, other, -1.0),
                (other, node, -1.0),
            ] {
                kt.push(Triplet::new(i, j, s * ke));
            }
            for (i, j, s) in [
                (node, node, 2.0),
                (other, other, 2.0),
                (node, other, 1.0),
                (other, node, 1.0),
            ] {
                mt.push(Triplet::new(i, j, s * me / 6.0));
            }
        }
    }
    (
        Csc::try_new_from_triplets(n, n, &kt).unwrap(),
        Csc::try_new_from_triplets(n, n, &mt).unwrap(),
    )
}

/// Block-diagonal pencil with `copies` identical copies of (k, m): every eigenvalue has
/// multiplicity `copies`.
pub fn replicate(k: &Csc, m: &Csc, copies: usize) -> (Csc, Csc) {
    let n = k.nrows();
    let mut out = Vec::new();
    for a in [k, m] {
        let d = a.as_ref().to_dense();
        let mut t = Vec::new();
        for c in 0..copies {
            for j in 0..n {
                for i in 0..n {
                    if d[(i, j)] != 0.0 {
                        t.push(Triplet::new(c * n + i, c * n + j, d[(i, j)]));
                    }
                }
            }
        }
        out.push(Csc::try_new_from_triplets(n * copies, n * copies, &t).unwrap());
    }
    let m = out.pop().unwrap();
    let k = out.pop().unwrap();
    (k, m)
}

/// max |ΦᵀMΦ − I|.
pub fn m_orthonormality(m: &Csc, phi: &Mat<f64>) -> f64 {
    let mut mphi = Mat::<f64>::zeros(phi.nrows(), phi.ncols());
    faer::sparse::linalg::matmul::sparse_dense_matmul(
        mphi.as_mut(),
        faer::Accum::Replace,
        m.as_ref(),
        phi.as_ref(),
        1.0,
        faer::Par::Seq,
    );
    let g = phi.transpose() * &mphi;
    let mut worst: f64 = 0.0;
    for j in 0..g.ncols() {
        for i in 0..g.nrows() {
            let e = if i == j { 1.0 } else { 0.0 };
            worst = worst.max((g[(i, j)] - e).abs());
        }
    }
    worst
}
