//! The contact geometry on a basis Φ (the matrices are projected by `stability::projection`).

use super::ReducedError;
use crate::system::ContactPair;
use faer::{Mat, MatRef};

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
