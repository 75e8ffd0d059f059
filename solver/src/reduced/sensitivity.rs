//! Eigenvalue sensitivities dλ/dp of the projected model with respect to the named parameters,
//! from the reduced left and right eigenvectors (physics-reference §4.3):
//! $d\lambda/dp = -y^H(\lambda^2 \partial M + \lambda\partial C + \partial K)x / y^H(2\lambda M + C)x$.
//!
//! Derivatives of the reduced matrices: a spring or dashpot coefficient enters linearly through
//! its projected term; μ through $-k_H F_r$; `wheel_load` through the Hertz stiffness,
//! $k_H \propto N^{1/3}$, so $\partial K_r/\partial w = (k_H/3w)(P_c - \mu F_r)$.

use super::ReducedModel;
use crate::analysis::coefficients::effective_mu;
use crate::contact::contact_stiffness;
use crate::model::Parameters;
use crate::stability::sensitivity::classify;
use crate::stability::{QepEigen, Sensitivity, SensitivityOptions};
use crate::system::CONTACT_STIFFNESS;
use faer::{c64, Mat};

/// Parameters for which sensitivities are reported by default.
pub const SENSITIVITY_PARAMETERS: [&str; 10] = [
    "mu",
    "K_RV",
    "K_RL",
    "C_RV",
    "C_RL",
    "K_SV",
    "K_SL",
    "C_SV",
    "C_SL",
    "wheel_load",
];

/// (∂C_r/∂p, ∂K_r/∂p); None where a matrix does not depend on the parameter.
pub type Derivative = (Option<Mat<f64>>, Option<Mat<f64>>);

/// ∂C_r/∂p and ∂K_r/∂p for the parameter `name`, or None if the model does not depend on it.
pub fn reduced_derivative(proj: &ReducedModel, p: &Parameters, name: &str) -> Option<Derivative> {
    let kh = contact_stiffness(p);
    let find = |terms: &[(String, Mat<f64>)], key: &str| {
        terms.iter().find(|(n, _)| n == key).map(|(_, m)| m.clone())
    };
    match name {
        "mu" => {
            let slide = if p.sliding != 0.0 { 1.0 } else { 0.0 };
            Some((None, Some(-(kh * slide) * &proj.friction)))
        }
        "wheel_load" => {
            let contact = find(&proj.stiffness_terms, CONTACT_STIFFNESS)?;
            let dk = (kh / (3.0 * p.wheel_load)) * (&contact - effective_mu(p) * &proj.friction);
            Some((None, Some(dk)))
        }
        _ => {
            let dk = find(&proj.stiffness_terms, name);
            let dc = find(&proj.damping_terms, name);
            if dk.is_none() && dc.is_none() {
                None
            } else {
                Some((dc, dk))
            }
        }
    }
}

/// [`reduced_derivative`] of each parameter in `names`, formed once for all the modes of a point.
pub fn reduced_derivatives(
    proj: &ReducedModel,
    p: &Parameters,
    names: &[&str],
) -> Vec<(String, Option<Derivative>)> {
    names
        .iter()
        .map(|&name| (name.to_string(), reduced_derivative(proj, p, name)))
        .collect()
}

/// $A[x_1 \dots x_k]$ for real $A$ (m × m) and complex columns $x_j$, as one real product.
fn times_all(a: &Mat<f64>, xs: &Mat<f64>) -> Mat<f64> {
    super::dense::mul(a.as_ref(), xs.as_ref())
}

/// Column j of `ax` (interleaved real and imaginary parts) as a complex vector dotted with
/// $y^H$.
fn dot_column(y: &faer::Col<c64>, ax: &Mat<f64>, j: usize) -> c64 {
    (0..y.nrows())
        .map(|i| y[i].conj() * c64::new(ax[(i, 2 * j)], ax[(i, 2 * j + 1)]))
        .sum()
}

/// dλ/dp of the reduced eigentriples `modes` for each parameter of `derivatives` (from
/// [`reduced_derivatives`]; None: no dependence), one list per mode. The products of each
/// matrix with the right vectors of all the modes are one matrix product.
pub fn mode_sensitivities(
    proj: &ReducedModel,
    modes: &[&QepEigen],
    all: &[c64],
    damping: &Mat<f64>,
    derivatives: &[(String, Option<Derivative>)],
) -> Vec<Vec<(String, Option<Sensitivity>)>> {
    let n = proj.size();
    let xs = Mat::from_fn(n, 2 * modes.len(), |i, j| {
        let x = modes[j / 2].x[i];
        if j % 2 == 0 {
            x.re
        } else {
            x.im
        }
    });
    let (mx, cx) = (times_all(&proj.mass, &xs), times_all(damping, &xs));
    let dens: Vec<c64> = modes
        .iter()
        .enumerate()
        .map(|(j, e)| dot_column(&e.y, &mx, j) * (e.lambda * 2.0) + dot_column(&e.y, &cx, j))
        .collect();
    let products: Vec<Option<Derivative>> = derivatives
        .iter()
        .map(|(_, d)| {
            d.as_ref().map(|(dc, dk)| {
                (
                    dc.as_ref().map(|m| times_all(m, &xs)),
                    dk.as_ref().map(|m| times_all(m, &xs)),
                )
            })
        })
        .collect();
    let opts = SensitivityOptions::default();
    modes
        .iter()
        .enumerate()
        .map(|(j, e)| {
            derivatives
                .iter()
                .zip(&products)
                .map(|((name, _), prod)| {
                    let s = prod.as_ref().map(|(dcx, dkx)| {
                        let mut num = c64::new(0.0, 0.0);
                        if let Some(dcx) = dcx {
                            num += dot_column(&e.y, dcx, j) * e.lambda;
                        }
                        if let Some(dkx) = dkx {
                            num += dot_column(&e.y, dkx, j);
                        }
                        classify(e.lambda, num, dens[j], e.condition, all, &opts)
                    });
                    (name.clone(), s)
                })
                .collect()
        })
        .collect()
}
