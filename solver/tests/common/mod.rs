//! Shared test helper: the 2-DOF mode-coupling oscillator as a reduced model.
//!
//! M = m I, C = c I, K − K_f = [[k22 + k_H, k12 − μ k_H], [k12, k22 + k_H]] with k_H the Hertz
//! contact stiffness at the nominal wheel load: one contact whose normal row is [0, 1] (the contact
//! spring k_H nᵀn) and whose tangent row is [1, 0], so that F = tᵀn = [[0, 1], [0, 0]]. The two
//! frequencies coincide, so the pair flutters for μ k_H > k12 (μ > 0.2 here) once the friction
//! growth exceeds the damping c/2m.
#![allow(dead_code)]

use faer::Mat;
use wheelrail_solver::model::Parameters;
use wheelrail_solver::reduced::{ParamBox, ReducedModel};
use wheelrail_solver::system::CONTACT_STIFFNESS;

pub const MASS: f64 = 100.0;
pub const DAMPING: f64 = 2000.0;
pub const K22: f64 = 1.0e9;

pub fn k_h() -> f64 {
    wheelrail_solver::contact::contact_stiffness(&Parameters::default())
}

pub fn oscillator() -> ReducedModel {
    let kh = k_h();
    let k12 = 0.2 * kh;
    let nominal = Parameters::default();
    let mat = |a: [[f64; 2]; 2]| Mat::from_fn(2, 2, |i, j| a[i][j]);
    let mut model = ReducedModel {
        mass: mat([[MASS, 0.0], [0.0, MASS]]),
        stiffness_base: mat([[K22 + kh, k12], [k12, K22]]),
        // Per unit K_RV: a small symmetric term so that the box is exercised.
        stiffness_terms: vec![
            (CONTACT_STIFFNESS.to_string(), mat([[0.0, 0.0], [0.0, 1.0]])),
            ("K_RV".to_string(), mat([[1e-3, 0.0], [0.0, 1e-3]])),
        ],
        damping_base: mat([[DAMPING, 0.0], [0.0, DAMPING]]),
        damping_terms: vec![("C_RV".to_string(), mat([[0.0, 0.0], [0.0, 0.0]]))],
        friction: mat([[0.0, 1.0], [0.0, 0.0]]),
        normal_rows: Mat::from_fn(1, 2, |_, j| if j == 1 { 1.0 } else { 0.0 }),
        tangent_rows: Mat::from_fn(1, 2, |_, j| if j == 0 { 1.0 } else { 0.0 }),
        nominal: nominal.clone(),
        param_box: ParamBox::default(),
        band_hz: [0.0, 5000.0],
        basis: "2-DOF mode-coupling oscillator".into(),
        basis_labels: Vec::new(),
    };
    model.param_box = ParamBox::default_for(&model.coefficient_names(), &nominal);
    // The K_RV term shifts the stiffness by K_RV·1e-3: subtract the nominal share from the base.
    model.stiffness_base[(0, 0)] -= nominal.K_RV * 1e-3;
    model.stiffness_base[(1, 1)] -= nominal.K_RV * 1e-3;
    model
}

/// The nominal parameters with friction coefficient `mu`.
pub fn at_mu(mu: f64) -> Parameters {
    Parameters {
        mu,
        ..Parameters::default()
    }
}

/// Analytic eigenvalues λ of the oscillator at `mu` (both with Im λ ≥ 0).
pub fn analytic(mu: f64) -> [num_complex::Complex64; 2] {
    use num_complex::Complex64 as C;
    let kh = k_h();
    let (a, d, b, c) = (K22 + kh, K22 + kh, 0.2 * kh - mu * kh, 0.2 * kh);
    let tr = a + d;
    let disc = C::new((a - d) * (a - d) + 4.0 * b * c, 0.0).sqrt();
    [(tr + disc) / 2.0, (tr - disc) / 2.0].map(|kappa| {
        // m λ² + c λ + κ = 0
        let s = (C::new(DAMPING * DAMPING, 0.0) - 4.0 * MASS * kappa).sqrt();
        let l1 = (-DAMPING + s) / (2.0 * MASS);
        let l2 = (-DAMPING - s) / (2.0 * MASS);
        if l1.im >= 0.0 {
            l1
        } else {
            l2
        }
    })
}
