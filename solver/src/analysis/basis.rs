//! The projection basis: real modes plus optional static correction vectors.
//!
//! Static corrections (residual flexibility at the contacts): ψ = (K − σ₀M)⁻¹ f for unit forces f
//! along the contact normal n and the sliding direction t at each wheel and rail contact node,
//! σ₀ < 0 so that the pencil is regular even with rigid-body modes; then M-orthogonalized
//! against the modes and each other (twice), vectors that are (numerically) in the span dropped.

use crate::modal::{tall, Csc, ModalError, ShiftPencil, ShiftedFactor};
use crate::system::ContactPair;
use faer::{Accum, Mat, MatRef, Par};

/// Unit-load right-hand sides at the contacts (n × 4·contacts: wheel/rail × normal/sliding).
pub fn contact_loads(n: usize, contacts: &[ContactPair]) -> Mat<f64> {
    let mut f = Mat::<f64>::zeros(n, 4 * contacts.len());
    for (c, pair) in contacts.iter().enumerate() {
        for (k, dir) in [pair.normal, pair.sliding].iter().enumerate() {
            for axis in 0..3 {
                f[(pair.wheel_dofs[axis], 4 * c + 2 * k)] = dir[axis];
                f[(pair.rail_dofs[axis], 4 * c + 2 * k + 1)] = dir[axis];
            }
        }
    }
    f
}

fn m_times(m: &Csc, x: MatRef<'_, f64>) -> Mat<f64> {
    tall::sparse_mul(m, x, Par::rayon(0))
}

/// Appends to the M-orthonormal `modes` the static responses to `loads`, M-orthonormalized.
/// Returns the basis [Φ | Ψ] and the number of vectors added.
pub fn with_static_corrections(
    k: &Csc,
    m: &Csc,
    modes: MatRef<'_, f64>,
    loads: MatRef<'_, f64>,
    sigma0: f64,
) -> Result<(Mat<f64>, usize), ModalError> {
    let pencil = ShiftPencil::new(k, m, Par::Seq)?;
    let factor = ShiftedFactor::new(&pencil, sigma0)?;
    let mut psi = loads.to_owned();
    factor.solve_in_place(psi.as_mut())?;
    let n = modes.nrows();
    for _ in 0..2 {
        let mpsi = m_times(m, psi.as_ref());
        let coef = tall::tn(modes, mpsi.as_ref(), Par::rayon(0));
        tall::nn(
            psi.as_mut(),
            Accum::Add,
            modes,
            coef.as_ref(),
            -1.0,
            Par::rayon(0),
        );
    }
    // Modified Gram–Schmidt in the M inner product among the new vectors.
    let mut kept: Vec<Vec<f64>> = Vec::new();
    for j in 0..psi.ncols() {
        let mut v: Vec<f64> = (0..n).map(|i| psi[(i, j)]).collect();
        let norm0 = m_norm(m, &v);
        if norm0 == 0.0 {
            continue;
        }
        for _ in 0..2 {
            for q in &kept {
                let d = m_dot(m, q, &v);
                v.iter_mut().zip(q).for_each(|(a, b)| *a -= d * b);
            }
        }
        let norm = m_norm(m, &v);
        if norm > 1e-8 * norm0 {
            v.iter_mut().for_each(|a| *a /= norm);
            kept.push(v);
        }
    }
    let nm = modes.ncols();
    let basis = Mat::from_fn(n, nm + kept.len(), |i, j| {
        if j < nm {
            modes[(i, j)]
        } else {
            kept[j - nm][i]
        }
    });
    Ok((basis, kept.len()))
}

fn m_dot(m: &Csc, a: &[f64], b: &[f64]) -> f64 {
    let col = faer::ColRef::from_slice(b);
    let mb = m_times(m, col.as_mat());
    a.iter().enumerate().map(|(i, x)| x * mb[(i, 0)]).sum()
}

fn m_norm(m: &Csc, a: &[f64]) -> f64 {
    m_dot(m, a, a).max(0.0).sqrt()
}
