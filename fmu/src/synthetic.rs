//! A small synthetic reduced model with four contacts, for the FMU's own tests and benchmarks until
//! the model pipeline (mesh → assembly → modes → `ReducedModel::from_system`) produces the real
//! one. It is built directly in modal coordinates (M = I): N modes between 40 Hz and 2 kHz with
//! 0.2 % modal damping, the eight track parameters entering K and C through fixed low-rank terms,
//! the contact spring k_H Σ nᵀn and the friction coupling Σ tᵀn from deterministic contact rows.
//! At the nominal point (μ = 0.4, sliding) some modes in 20–1200 Hz are unstable; at μ = 0.1 none.

use faer::Mat;
use wheelrail_solver::model::Parameters;
use wheelrail_solver::reduced::{ParamBox, ReducedModel};
use wheelrail_solver::system::CONTACT_STIFFNESS;

/// Default basis size of the synthetic model.
pub const DEFAULT_SIZE: usize = 40;

fn pattern(seed: usize, k: usize) -> f64 {
    // A deterministic, irregular sequence in [-1, 1].
    let x = ((seed * 7919 + k * 104_729 + 13) % 10_007) as f64 / 10_007.0;
    (2.0 * std::f64::consts::PI * x * 3.0).sin()
}

/// The synthetic model with the default size.
pub fn reduced_model() -> ReducedModel {
    reduced_model_of_size(DEFAULT_SIZE)
}

/// The synthetic model with `n` generalized coordinates.
pub fn reduced_model_of_size(n: usize) -> ReducedModel {
    let nominal = Parameters::default();
    let two_pi = 2.0 * std::f64::consts::PI;
    let omega: Vec<f64> = (0..n)
        .map(|k| two_pi * 40.0 * (50.0f64).powf(k as f64 / (n.max(2) - 1) as f64))
        .collect();
    let k_h = wheelrail_solver::contact::contact_stiffness(&nominal);
    // Contact c couples the mode pair (i, j) = pair(c) like the 2-DOF mode-coupling oscillator:
    // normal row a e_j, tangent row a e_i (plus 5 % leakage into all modes), the contact spring
    // tunes mode j onto mode i, and a symmetric coupling 0.25 k_H a² sets the flutter threshold
    // near μ = 0.25.
    let pair = |c: usize| (n * (2 + 2 * c) / 10, n * (2 + 2 * c) / 10 + 1);
    let amp = |c: usize| (0.2 * omega[pair(c).1].powi(2) / k_h).sqrt();
    let normal = Mat::from_fn(4, n, |c, k| {
        amp(c) * (0.05 * pattern(c, k) + f64::from(u8::from(k == pair(c).1)))
    });
    let tangent = Mat::from_fn(4, n, |c, k| {
        amp(c) * (0.05 * pattern(c + 10, k) + f64::from(u8::from(k == pair(c).0)))
    });
    let mut base = Mat::from_fn(n, n, |i, j| if i == j { omega[i] * omega[i] } else { 0.0 });
    for c in 0..4 {
        let (i, j) = pair(c);
        let ka2 = k_h * amp(c).powi(2);
        base[(i, i)] = omega[j].powi(2) + ka2;
        base[(i, j)] = 0.25 * ka2;
        base[(j, i)] = 0.25 * ka2;
    }
    let outer = |a: &Mat<f64>, b: &Mat<f64>| {
        Mat::from_fn(n, n, |i, j| (0..4).map(|c| a[(c, i)] * b[(c, j)]).sum::<f64>())
    };
    let contact = outer(&normal, &normal);
    let friction = outer(&tangent, &normal);
    let names = ["K_RV", "K_RL", "K_SV", "K_SL"];
    let dnames = ["C_RV", "C_RL", "C_SV", "C_SL"];
    // Each track parameter acts on a rank-one pattern; scaled so that the nominal value adds about
    // 5 % (stiffness) or 0.1 % (damping) of the lowest modal stiffness / damping.
    let rank_one = |seed: usize, scale: f64| {
        let v: Vec<f64> = (0..n).map(|k| pattern(seed, k) / (1.0 + k as f64)).collect();
        Mat::from_fn(n, n, |i, j| scale * v[i] * v[j])
    };
    let stiffness_terms: Vec<(String, Mat<f64>)> = std::iter::once((CONTACT_STIFFNESS.to_string(), contact))
        .chain(names.iter().enumerate().map(|(i, name)| {
            let nom = nominal.get(name).unwrap_or(1.0);
            (
                name.to_string(),
                rank_one(20 + i, 0.05 * omega[0] * omega[0] / nom),
            )
        }))
        .collect();
    let damping_terms = dnames
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let nom = nominal.get(name).unwrap_or(1.0);
            (name.to_string(), rank_one(30 + i, 0.02 * omega[0] / nom))
        })
        .collect();
    let mut model = ReducedModel {
        mass: Mat::from_fn(n, n, |i, j| if i == j { 1.0 } else { 0.0 }),
        stiffness_base: base,
        stiffness_terms,
        damping_base: Mat::from_fn(n, n, |i, j| if i == j { 2.0 * 0.002 * omega[i] } else { 0.0 }),
        damping_terms,
        friction,
        normal_rows: normal,
        tangent_rows: tangent,
        nominal: nominal.clone(),
        param_box: ParamBox::default(),
        band_hz: [nominal.band_lo_hz, nominal.band_hi_hz],
        basis: format!("synthetic: {n} modal coordinates, 40 Hz to 2 kHz (test model)"),
        basis_labels: Vec::new(),
    };
    model.param_box = ParamBox::default_for(&model.coefficient_names(), &nominal);
    model
}

#[cfg(test)]
mod tests {
    #[test]
    fn unstable_at_nominal_friction_and_stable_at_low_friction() {
        let model = super::reduced_model();
        let mut p = model.nominal.clone();
        for mu in [0.0, 0.1, 0.2, 0.3, 0.4, 0.6, 0.8] {
            p.mu = mu;
            let s = model.evaluate(&p).unwrap();
            eprintln!(
                "mu {mu}: min zeta {:.4} unstable {} max re {:.2} f {:?}",
                s.min_effective_damping_ratio,
                s.unstable_count,
                s.max_growth_rate,
                s.dominant_unstable_frequency_hz
            );
        }
        p.mu = 0.4;
        assert!(model.evaluate(&p).unwrap().unstable_count > 0);
        p.mu = 0.1;
        assert_eq!(model.evaluate(&p).unwrap().unstable_count, 0);
    }
}
