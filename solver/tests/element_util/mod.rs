//! Test helpers: small structured hexahedral meshes, dense assembly and a dense generalized
//! symmetric eigen solve (faer: Cholesky of M, then the self-adjoint eigenproblem of
//! L⁻¹ K L⁻ᵀ).
#![allow(dead_code)]

use faer::{Mat, Side};
use nalgebra::SMatrix;
use wheelrail_solver::element::{hex8_mass, Elastic};

/// Nodes and C3D8 hexahedra of a box [0, lx] × [0, ly] × [0, lz] with nx × ny × nz elements.
pub fn box_mesh(n: [usize; 3], l: [f64; 3]) -> (Vec<[f64; 3]>, Vec<[usize; 8]>) {
    let id = |i: usize, j: usize, k: usize| (k * (n[1] + 1) + j) * (n[0] + 1) + i;
    let mut nodes = Vec::new();
    for k in 0..=n[2] {
        for j in 0..=n[1] {
            for i in 0..=n[0] {
                nodes.push([
                    l[0] * i as f64 / n[0] as f64,
                    l[1] * j as f64 / n[1] as f64,
                    l[2] * k as f64 / n[2] as f64,
                ]);
            }
        }
    }
    let mut hexes = Vec::new();
    for k in 0..n[2] {
        for j in 0..n[1] {
            for i in 0..n[0] {
                hexes.push([
                    id(i, j, k),
                    id(i + 1, j, k),
                    id(i + 1, j + 1, k),
                    id(i, j + 1, k),
                    id(i, j, k + 1),
                    id(i + 1, j, k + 1),
                    id(i + 1, j + 1, k + 1),
                    id(i, j + 1, k + 1),
                ]);
            }
        }
    }
    (nodes, hexes)
}

pub type Kernel = fn(&[[f64; 3]; 8], &Elastic) -> SMatrix<f64, 24, 24>;

/// Dense global stiffness and consistent mass (DOF 3·node + axis).
pub fn assemble(
    nodes: &[[f64; 3]],
    hexes: &[[usize; 8]],
    kernel: Kernel,
    mat: &Elastic,
) -> (Mat<f64>, Mat<f64>) {
    let n = 3 * nodes.len();
    let mut k = Mat::<f64>::zeros(n, n);
    let mut m = Mat::<f64>::zeros(n, n);
    for h in hexes {
        let x: [[f64; 3]; 8] = std::array::from_fn(|a| nodes[h[a]]);
        let ke = kernel(&x, mat);
        let me = hex8_mass(&x, mat.density);
        for a in 0..8 {
            for b in 0..8 {
                for r in 0..3 {
                    for c in 0..3 {
                        k[(3 * h[a] + r, 3 * h[b] + c)] += ke[(3 * a + r, 3 * b + c)];
                        m[(3 * h[a] + r, 3 * h[b] + c)] += me[(3 * a + r, 3 * b + c)];
                    }
                }
            }
        }
    }
    (k, m)
}

/// Keeps the DOFs in `keep` (a constrained model).
pub fn restrict(a: &Mat<f64>, keep: &[usize]) -> Mat<f64> {
    Mat::from_fn(keep.len(), keep.len(), |i, j| a[(keep[i], keep[j])])
}

/// Eigenvalues ω² (ascending) and M-orthonormal eigenvectors of K φ = ω² M φ.
pub fn generalized_eigen(k: &Mat<f64>, m: &Mat<f64>) -> (Vec<f64>, Mat<f64>) {
    let llt = m.llt(Side::Lower).expect("mass matrix is positive definite");
    let l = llt.L().to_owned();
    let mut a = k.clone();
    l.solve_lower_triangular_in_place(&mut a);
    let mut s = a.transpose().to_owned();
    l.solve_lower_triangular_in_place(&mut s);
    let s = Mat::from_fn(s.nrows(), s.ncols(), |i, j| 0.5 * (s[(i, j)] + s[(j, i)]));
    let eig = s.self_adjoint_eigen(Side::Lower).expect("eigen solve");
    let vals: Vec<f64> = (0..s.nrows()).map(|i| eig.S().column_vector()[i]).collect();
    let mut phi = eig.U().to_owned();
    l.transpose().solve_upper_triangular_in_place(&mut phi);
    (vals, phi)
}

/// Frequency (Hz) of an eigenvalue ω².
pub fn hz(omega2: f64) -> f64 {
    omega2.max(0.0).sqrt() / (2.0 * std::f64::consts::PI)
}
