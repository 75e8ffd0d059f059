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
use crate::stability::{sensitivity_dense, DenseDerivative, QepEigen, Sensitivity, SensitivityOptions};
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

/// dλ/dp of one reduced eigentriple for each parameter in `names` (None: no dependence).
pub fn mode_sensitivities(
    proj: &ReducedModel,
    p: &Parameters,
    eigen: &QepEigen,
    all: &[c64],
    damping: &Mat<f64>,
    names: &[&str],
) -> Vec<(String, Option<Sensitivity>)> {
    names
        .iter()
        .map(|&name| {
            let s = reduced_derivative(proj, p, name).map(|(dc, dk)| {
                let d = DenseDerivative {
                    dm: None,
                    dc: dc.as_ref().map(|m| m.as_ref()),
                    dk: dk.as_ref().map(|m| m.as_ref()),
                };
                sensitivity_dense(
                    eigen,
                    all,
                    proj.mass.as_ref(),
                    damping.as_ref(),
                    &d,
                    &SensitivityOptions::default(),
                )
            });
            (name.to_string(), s)
        })
        .collect()
}
