//! Galerkin projection of the assembled sparse matrices and contact geometry onto a basis Φ.
//! (Kept apart so that it can be replaced by `stability::projection` once that exists.)

use super::ReducedError;
use crate::system::{ContactPair, Csc};
use faer::{Mat, MatRef};

/// $\Phi^T A \Phi$ for a sparse n × n `a` and a dense n × N `phi`.
pub fn project(a: &Csc, phi: MatRef<'_, f64>) -> Mat<f64> {
    let n = phi.ncols();
    // A Φ, column by column of A: (AΦ)[i, :] += a_ij Φ[j, :].
    let mut a_phi = Mat::<f64>::zeros(a.nrows(), n);
    let a = a.as_ref();
    for j in 0..a.ncols() {
        for (&i, &v) in a.row_idx_of_col_raw(j).iter().zip(a.val_of_col(j)) {
            for k in 0..n {
                a_phi[(i, k)] += v * phi[(j, k)];
            }
        }
    }
    super::dense::mul_tn(phi, a_phi.as_ref())
}

/// Rows $n^T(\Phi_{wheel} - \Phi_{rail})$ and $t^T(\Phi_{wheel} - \Phi_{rail})$ of every contact.
pub fn contact_rows(
    contacts: &[ContactPair],
    phi: MatRef<'_, f64>,
) -> Result<(Mat<f64>, Mat<f64>), ReducedError> {
    let (n, nb) = (phi.nrows(), phi.ncols());
    let mut normal = Mat::<f64>::zeros(contacts.len(), nb);
    let mut tangent = Mat::<f64>::zeros(contacts.len(), nb);
    for (c, pair) in contacts.iter().enumerate() {
        for d in 0..3 {
            let (w, r) = (pair.wheel_dofs[d], pair.rail_dofs[d]);
            if w >= n || r >= n {
                return Err(ReducedError::Shape(format!(
                    "contact {c}: DOF {w} or {r} outside 0..{n}"
                )));
            }
            for k in 0..nb {
                let rel = phi[(w, k)] - phi[(r, k)];
                normal[(c, k)] += pair.normal[d] * rel;
                tangent[(c, k)] += pair.sliding[d] * rel;
            }
        }
    }
    Ok((normal, tangent))
}
