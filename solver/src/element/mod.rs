//! Element kernels: pure functions from node coordinates and material to local matrices.
//!
//! * [`hex8`]: the 8-node trilinear hexahedron (shape functions, Jacobian, fully integrated
//!   stiffness, consistent mass).
//! * [`hex8i`]: the same hexahedron enriched with Wilson–Taylor incompatible modes (ABAQUS C3D8I),
//!   the element the model uses: it is free of shear and volumetric locking in bending.
//!
//! Conventions: node order is ABAQUS/VTK C3D8 (nodes 1–4 on the face ζ = −1 counter-clockwise seen
//! from ζ = +1, nodes 5–8 above them); element DOFs are ordered node by node,
//! `(u_x, u_y, u_z)` of node 0, then node 1, … (24 DOFs); strains are in Voigt order
//! `(ε_xx, ε_yy, ε_zz, γ_xy, γ_yz, γ_zx)` with engineering shear strains. SI units throughout.
//! No function here allocates.

pub mod hex8;
pub mod hex8i;

pub use hex8::{hex8_mass, hex8_mass_scalar, hex8_stiffness, hex8_volume};
pub use hex8i::hex8i_stiffness;

use nalgebra::SMatrix;

/// Isotropic linear elastic material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Elastic {
    /// Young's modulus E (Pa).
    pub young: f64,
    /// Poisson's ratio ν (−), 0 ≤ ν < 0.5.
    pub poisson: f64,
    /// Density ρ (kg/m³).
    pub density: f64,
}

impl Elastic {
    pub fn new(young: f64, poisson: f64, density: f64) -> Self {
        Elastic {
            young,
            poisson,
            density,
        }
    }

    /// Isotropic elasticity matrix `D` (Pa), σ = D ε in Voigt order:
    /// $D_{ii} = \lambda + 2G$ (normal), $D_{ij} = \lambda$ (normal, i ≠ j), $D_{ss} = G$ (shear), with
    /// $\lambda = E\nu/((1+\nu)(1-2\nu))$ and $G = E/(2(1+\nu))$.
    pub fn d_matrix(&self) -> SMatrix<f64, 6, 6> {
        let (e, nu) = (self.young, self.poisson);
        let lambda = e * nu / ((1.0 + nu) * (1.0 - 2.0 * nu));
        let g = e / (2.0 * (1.0 + nu));
        let mut d = SMatrix::<f64, 6, 6>::zeros();
        for i in 0..3 {
            for j in 0..3 {
                d[(i, j)] = lambda;
            }
            d[(i, i)] = lambda + 2.0 * g;
            d[(i + 3, i + 3)] = g;
        }
        d
    }
}

/// Abscissa of the 2-point Gauss–Legendre rule on [−1, 1] (weights 1).
pub const GAUSS2: f64 = 0.577_350_269_189_625_8;

/// The 2 × 2 × 2 Gauss points (weights all 1) in natural coordinates.
pub fn gauss_points_2x2x2() -> [[f64; 3]; 8] {
    let g = GAUSS2;
    let mut p = [[0.0; 3]; 8];
    for (k, pk) in p.iter_mut().enumerate() {
        *pk = [
            if k & 1 == 0 { -g } else { g },
            if k & 2 == 0 { -g } else { g },
            if k & 4 == 0 { -g } else { g },
        ];
    }
    p
}

/// Strain–displacement rows of one node (or mode) with Cartesian gradient `b = ∂N/∂x`, written into
/// columns `3c..3c+3` of a 6 × C matrix.
#[inline]
pub(crate) fn fill_b<const C: usize>(bmat: &mut SMatrix<f64, 6, C>, c: usize, b: [f64; 3]) {
    let col = 3 * c;
    bmat[(0, col)] = b[0];
    bmat[(1, col + 1)] = b[1];
    bmat[(2, col + 2)] = b[2];
    bmat[(3, col)] = b[1];
    bmat[(3, col + 1)] = b[0];
    bmat[(4, col + 1)] = b[2];
    bmat[(4, col + 2)] = b[1];
    bmat[(5, col)] = b[2];
    bmat[(5, col + 2)] = b[0];
}
