//! Discrete couplings: spring/dashpot matrices per unit coefficient, the contact springs and the
//! friction coupling.
//!
//! * A spring of share s along axis d between nodes a and b adds $s\,(e_a - e_b)(e_a - e_b)^T$ on
//!   the d-components (grounded: $s\, e_a e_a^T$). The matrix of coefficient `K_RV` (per unit N/m) is
//!   the sum over its springs; the same matrix multiplies `C_RV` (per unit N s/m).
//! * Contact c (wheel node w, rail node r, normal n from rail into wheel):
//!   $k\,[n; -n][n; -n]^T$ on the DOFs (w, r), per unit k.
//! * Friction: $F = \sum_c [t; -t][n; -n]^T$ on (w, r), per unit μ and unit k (see
//!   [`super`] for the derivation and sign conventions).

use super::BuildError;
use crate::system::{ContactPair, Csc, SpringInfo};
use faer::sparse::Triplet;

/// Names of the spring coefficients, in the order of `System::stiffness.terms`.
pub const SPRING_NAMES: [(&str, &str); 9] = [
    ("K_RV", "C_RV"),
    ("K_RL", "C_RL"),
    ("K_RX", "C_RX"),
    ("K_SV", "C_SV"),
    ("K_SL", "C_SL"),
    ("K_SX", "C_SX"),
    ("K_PV", "C_PV"),
    ("K_PL", "C_PL"),
    ("K_PX", "C_PX"),
];

fn matrix(n: usize, t: &[Triplet<usize, usize, f64>]) -> Result<Csc, BuildError> {
    Csc::try_new_from_triplets(n, n, t).map_err(|e| BuildError::Sparse(format!("{e:?}")))
}

/// Matrix per unit of the stiffness coefficient `name`, over the DOFs `3·node + direction`.
pub fn spring_matrix(n: usize, springs: &[SpringInfo], name: &str) -> Result<Csc, BuildError> {
    let mut t = Vec::new();
    for s in springs.iter().filter(|s| s.stiffness == name) {
        let a = 3 * s.a + s.direction;
        t.push(Triplet::new(a, a, s.share));
        if let Some(b) = s.b {
            let b = 3 * b + s.direction;
            t.push(Triplet::new(b, b, s.share));
            t.push(Triplet::new(a, b, -s.share));
            t.push(Triplet::new(b, a, -s.share));
        }
    }
    matrix(n, &t)
}

/// Unit contact normal n = (0, −sin δ, cos δ) (from rail into wheel) and sliding direction
/// t = cos ψ x̂ + sin ψ (0, cos δ, sin δ) of the wheel relative to the rail.
pub fn contact_frame(contact_angle_deg: f64, sliding_angle_deg: f64) -> ([f64; 3], [f64; 3]) {
    let (sd, cd) = contact_angle_deg.to_radians().sin_cos();
    let (sp, cp) = sliding_angle_deg.to_radians().sin_cos();
    ([0.0, -sd, cd], [cp, sp * cd, sp * sd])
}

/// $\sum_c [a; -a][n; -n]^T$ on (wheel, rail) DOFs, with `a` = n (contact springs) or t (friction).
pub fn pair_matrix(n: usize, contacts: &[ContactPair], friction: bool) -> Result<Csc, BuildError> {
    let mut t = Vec::new();
    for c in contacts {
        let left = if friction { c.sliding } else { c.normal };
        for (ri, rs) in [(c.wheel_dofs, 1.0), (c.rail_dofs, -1.0)] {
            for (ci, cs) in [(c.wheel_dofs, 1.0), (c.rail_dofs, -1.0)] {
                for (&row, &l) in ri.iter().zip(&left) {
                    for (&col, &nj) in ci.iter().zip(&c.normal) {
                        let v = rs * cs * l * nj;
                        if v != 0.0 {
                            t.push(Triplet::new(row, col, v));
                        }
                    }
                }
            }
        }
    }
    matrix(n, &t)
}
