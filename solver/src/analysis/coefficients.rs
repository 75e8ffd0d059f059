//! Values of the affine coefficients at a parameter point, and the matrices K(p), C(p), K_f(p).

use crate::contact::contact_stiffness;
use crate::model::Parameters;
use crate::system::{AffineMatrix, Csc, System, CONTACT_STIFFNESS};
use faer::sparse::Triplet;

/// Value of the coefficient called `name` at `p`: a parameter value, or the Hertz stiffness
/// k_H (N/m) for [`CONTACT_STIFFNESS`].
pub fn coefficient(p: &Parameters, name: &str) -> Option<f64> {
    if name == CONTACT_STIFFNESS {
        Some(contact_stiffness(p))
    } else {
        p.get(name)
    }
}

/// Effective friction coefficient: μ when the wheels slide, 0 otherwise.
pub fn effective_mu(p: &Parameters) -> f64 {
    if p.sliding != 0.0 {
        p.mu
    } else {
        0.0
    }
}

/// `base + Σ c_i term_i` as one sparse matrix.
pub fn evaluate(a: &AffineMatrix, p: &Parameters) -> Result<Csc, String> {
    let mut triplets = Vec::new();
    let mut push = |m: &Csc, scale: f64| {
        if scale == 0.0 {
            return;
        }
        for j in 0..m.ncols() {
            for (&i, &v) in m.symbolic().row_idx_of_col_raw(j).iter().zip(m.val_of_col(j)) {
                triplets.push(Triplet::new(i, j, scale * v));
            }
        }
    };
    push(&a.base, 1.0);
    for (name, m) in &a.terms {
        let c = coefficient(p, name).ok_or_else(|| format!("no parameter named `{name}`"))?;
        push(m, c);
    }
    let n = a.base.nrows();
    Csc::try_new_from_triplets(n, n, &triplets).map_err(|e| format!("{e:?}"))
}

/// K(p), C(p) and K_f(p) = μ k_H F of `system` at `p`.
pub fn matrices_at(system: &System, p: &Parameters) -> Result<(Csc, Csc, Csc), String> {
    let k = evaluate(&system.stiffness, p)?;
    let c = evaluate(&system.damping, p)?;
    let scale = effective_mu(p) * contact_stiffness(p);
    let mut kf = system.friction.clone();
    for j in 0..kf.ncols() {
        for v in kf.val_of_col_mut(j) {
            *v *= scale;
        }
    }
    Ok((k, c, kf))
}
