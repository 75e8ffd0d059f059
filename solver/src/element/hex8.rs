//! The 8-node trilinear hexahedron (C3D8): shape functions
//! $N_a(\xi,\eta,\zeta) = \tfrac18(1+\xi_a\xi)(1+\eta_a\eta)(1+\zeta_a\zeta)$, Jacobian
//! $J_{rc} = \sum_a \partial N_a/\partial\xi_r\, x_{a,c}$, Cartesian gradients
//! $\nabla_x N = J^{-1}\nabla_\xi N$, stiffness $K = \int B^T D B\, dV$ (2 × 2 × 2 Gauss, "fully
//! integrated": this element locks in bending and is kept as the reference that shows it), and the
//! consistent mass $M_{ab} = \int \rho N_a N_b\, dV\; I_3$.

use super::{fill_b, gauss_points_2x2x2, Elastic};
use nalgebra::{Matrix3, SMatrix};

/// Natural coordinates of the 8 nodes, C3D8 order.
pub const NODES: [[f64; 3]; 8] = [
    [-1.0, -1.0, -1.0],
    [1.0, -1.0, -1.0],
    [1.0, 1.0, -1.0],
    [-1.0, 1.0, -1.0],
    [-1.0, -1.0, 1.0],
    [1.0, -1.0, 1.0],
    [1.0, 1.0, 1.0],
    [-1.0, 1.0, 1.0],
];

/// Shape function values at natural point `p`.
pub fn shape(p: [f64; 3]) -> [f64; 8] {
    let mut n = [0.0; 8];
    for (a, na) in n.iter_mut().enumerate() {
        let q = NODES[a];
        *na = 0.125 * (1.0 + q[0] * p[0]) * (1.0 + q[1] * p[1]) * (1.0 + q[2] * p[2]);
    }
    n
}

/// Natural derivatives `dN[a][r] = ∂N_a/∂ξ_r` at `p`.
pub fn shape_derivatives(p: [f64; 3]) -> [[f64; 3]; 8] {
    let mut d = [[0.0; 3]; 8];
    for (a, da) in d.iter_mut().enumerate() {
        let q = NODES[a];
        let f = [1.0 + q[0] * p[0], 1.0 + q[1] * p[1], 1.0 + q[2] * p[2]];
        *da = [
            0.125 * q[0] * f[1] * f[2],
            0.125 * q[1] * f[0] * f[2],
            0.125 * q[2] * f[0] * f[1],
        ];
    }
    d
}

/// Jacobian `J[r][c] = ∂x_c/∂ξ_r` at natural point `p`.
pub fn jacobian(x: &[[f64; 3]; 8], p: [f64; 3]) -> Matrix3<f64> {
    let d = shape_derivatives(p);
    let mut j = Matrix3::zeros();
    for a in 0..8 {
        for r in 0..3 {
            for c in 0..3 {
                j[(r, c)] += d[a][r] * x[a][c];
            }
        }
    }
    j
}

/// Cartesian gradients `∂N_a/∂x` and det J at `p`; `None` if J is singular.
pub fn gradients(x: &[[f64; 3]; 8], p: [f64; 3]) -> Option<([[f64; 3]; 8], f64)> {
    let j = jacobian(x, p);
    let det = j.determinant();
    let inv = j.try_inverse()?;
    let d = shape_derivatives(p);
    let mut g = [[0.0; 3]; 8];
    for a in 0..8 {
        for c in 0..3 {
            g[a][c] = inv[(c, 0)] * d[a][0] + inv[(c, 1)] * d[a][1] + inv[(c, 2)] * d[a][2];
        }
    }
    Some((g, det))
}

/// Compatible strain–displacement matrix B (6 × 24) and det J at `p`.
pub fn b_matrix(x: &[[f64; 3]; 8], p: [f64; 3]) -> (SMatrix<f64, 6, 24>, f64) {
    let mut b = SMatrix::<f64, 6, 24>::zeros();
    let (g, det) = gradients(x, p).unwrap_or(([[0.0; 3]; 8], 0.0));
    for (a, ga) in g.iter().enumerate() {
        fill_b(&mut b, a, *ga);
    }
    (b, det)
}

/// Volume $\int dV$ (m³) by 2 × 2 × 2 Gauss (exact for the trilinear map).
pub fn hex8_volume(x: &[[f64; 3]; 8]) -> f64 {
    gauss_points_2x2x2()
        .iter()
        .map(|&p| jacobian(x, p).determinant())
        .sum()
}

/// Fully integrated stiffness of the plain trilinear hexahedron (N/m), $K = \int B^T D B\,dV$.
pub fn hex8_stiffness(x: &[[f64; 3]; 8], mat: &Elastic) -> SMatrix<f64, 24, 24> {
    let d = mat.d_matrix();
    let mut k = SMatrix::<f64, 24, 24>::zeros();
    for p in gauss_points_2x2x2() {
        let (b, det) = b_matrix(x, p);
        let db = d * b * det;
        k += b.transpose() * db;
    }
    k
}

/// Consistent mass per displacement component (kg): $m_{ab} = \int \rho N_a N_b\, dV$
/// (2 × 2 × 2 Gauss; exact for parallelepipeds). The 24 × 24 mass is $m \otimes I_3$.
pub fn hex8_mass_scalar(x: &[[f64; 3]; 8], rho: f64) -> SMatrix<f64, 8, 8> {
    let mut m = SMatrix::<f64, 8, 8>::zeros();
    for p in gauss_points_2x2x2() {
        let n = shape(p);
        let w = rho * jacobian(x, p).determinant();
        for a in 0..8 {
            for b in 0..8 {
                m[(a, b)] += w * n[a] * n[b];
            }
        }
    }
    m
}

/// Consistent mass (kg), 24 × 24, DOFs node by node: $M = m \otimes I_3$ (see [`hex8_mass_scalar`]).
pub fn hex8_mass(x: &[[f64; 3]; 8], rho: f64) -> SMatrix<f64, 24, 24> {
    let m = hex8_mass_scalar(x, rho);
    let mut full = SMatrix::<f64, 24, 24>::zeros();
    for a in 0..8 {
        for b in 0..8 {
            for c in 0..3 {
                full[(3 * a + c, 3 * b + c)] = m[(a, b)];
            }
        }
    }
    full
}
