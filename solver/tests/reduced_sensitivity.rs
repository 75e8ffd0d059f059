//! Eigenvalue sensitivities of the reduced model (all band modes at once, as the optimizer and
//! `analyze --sensitivities` get them) against central differences of the eigenvalues.

mod common;

use num_complex::Complex64;
use wheelrail_solver::model::Parameters;
use wheelrail_solver::stability::Sensitivity;

fn lambdas(model: &wheelrail_solver::reduced::ReducedModel, p: &Parameters) -> Vec<Complex64> {
    model
        .evaluate_detailed(p, &[])
        .unwrap()
        .iter()
        .map(|m| Complex64::new(m.eigen.lambda.re, m.eigen.lambda.im))
        .collect()
}

fn nearest(list: &[Complex64], z: Complex64) -> Complex64 {
    *list
        .iter()
        .min_by(|a, b| (*a - z).norm().total_cmp(&(*b - z).norm()))
        .unwrap()
}

#[test]
fn batched_sensitivities_match_central_differences() {
    let model = common::oscillator();
    let names = ["mu", "K_RV", "wheel_load"];
    for mu in [0.05, 0.1, 0.3] {
        let p = common::at_mu(mu);
        let modes = model.evaluate_detailed(&p, &names).unwrap();
        assert_eq!(modes.len(), 2);
        for (k, name) in names.iter().enumerate() {
            let value = p.get(name).unwrap();
            let h = 1e-5 * value.abs();
            let shifted = |v: f64| {
                let mut q = p.clone();
                match *name {
                    "mu" => q.mu = v,
                    "K_RV" => q.K_RV = v,
                    _ => q.wheel_load = v,
                }
                lambdas(&model, &q)
            };
            let (up, down) = (shifted(value + h), shifted(value - h));
            for m in &modes {
                let l = Complex64::new(m.eigen.lambda.re, m.eigen.lambda.im);
                let fd = (nearest(&up, l) - nearest(&down, l)) / (2.0 * h);
                let Some(Sensitivity::Simple { dlambda, .. }) = m.sensitivities[k].1 else {
                    panic!("mu {mu}: d/d{name} not returned: {:?}", m.sensitivities[k]);
                };
                let analytic = Complex64::new(dlambda.re, dlambda.im);
                assert!(
                    (analytic - fd).norm() <= 1e-4 * fd.norm(),
                    "mu {mu}, d/d{name} at {l}: {analytic} vs {fd}"
                );
            }
        }
    }
}
