//! The 8-node hexahedron with incompatible modes (Wilson, Taylor, Beresford & Wilson 1976; ABAQUS
//! C3D8I).
//!
//! The displacement is enriched with nine internal modes, the bubbles
//! $P_k = 1 - \xi_k^2$ (k = ξ, η, ζ) in each of the three displacement components:
//! $u = \sum_a N_a u_a + \sum_k P_k \alpha_k$.
//! Taylor's correction evaluates their Cartesian gradients with the centre Jacobian $J_0$ and
//! scales them by $\det J_0/\det J$:
//! $G = (\det J_0/\det J)\, \mathcal B(J_0^{-1}\nabla_\xi P)$, so that $\int G\, dV = 0$ on any
//! shape and a constant strain field is reproduced exactly (the patch test passes).
//! With $K_{cc} = \int B^TDB$, $K_{ci} = \int B^TDG$, $K_{ii} = \int G^TDG$ (2 × 2 × 2 Gauss) the
//! internal modes are condensed statically: $K = K_{cc} - K_{ci} K_{ii}^{-1} K_{ci}^T$.
//! In pure bending of a rectangular element the bubbles represent the exact curvature field, so the
//! element does not lock in shear (the plain [`super::hex8_stiffness`] does).

use super::hex8::{b_matrix, jacobian};
use super::{fill_b, gauss_points_2x2x2, Elastic};
use nalgebra::SMatrix;

/// Stiffness (N/m) of the incompatible-mode hexahedron, 24 × 24, C3D8 node order.
/// A degenerate element (singular Jacobian) gives the compatible part only.
pub fn hex8i_stiffness(x: &[[f64; 3]; 8], mat: &Elastic) -> SMatrix<f64, 24, 24> {
    let d = mat.d_matrix();
    let j0 = jacobian(x, [0.0; 3]);
    let det0 = j0.determinant();
    let inv0 = j0.try_inverse().unwrap_or_else(SMatrix::zeros);
    let mut kcc = SMatrix::<f64, 24, 24>::zeros();
    let mut kci = SMatrix::<f64, 24, 9>::zeros();
    let mut kii = SMatrix::<f64, 9, 9>::zeros();
    for p in gauss_points_2x2x2() {
        let (b, det) = b_matrix(x, p);
        if det == 0.0 {
            continue;
        }
        let scale = det0 / det;
        let mut g = SMatrix::<f64, 6, 9>::zeros();
        for k in 0..3 {
            // ∇_ξ P_k = −2 ξ_k e_k; Cartesian: J0^{-1} column k times −2 ξ_k.
            let dp = -2.0 * p[k];
            let grad = [
                inv0[(0, k)] * dp * scale,
                inv0[(1, k)] * dp * scale,
                inv0[(2, k)] * dp * scale,
            ];
            fill_b(&mut g, k, grad);
        }
        let db = d * b * det;
        let dg = d * g * det;
        kcc += b.transpose() * db;
        kci += b.transpose() * dg;
        kii += g.transpose() * dg;
    }
    match kii.cholesky() {
        Some(ch) => {
            let x_ic = ch.solve(&kci.transpose());
            let mut k = kcc - kci * x_ic;
            // Symmetrize round-off.
            k = (k + k.transpose()) * 0.5;
            k
        }
        None => kcc,
    }
}
