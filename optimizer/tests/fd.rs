//! Central-difference sensitivities against the analytic left/right-eigenvector ones, and the
//! coalescence flag.

use wheelrail::fd::FiniteDifferenceModel;
use wheelrail::toys::{friction_toy, Hoffmann};
use wheelrail::StabilityModel;

#[test]
fn central_differences_match_analytic_sensitivities() {
    let names: Vec<String> = ["mu", "K_RV", "K_RL", "C_RV", "C_RL"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let point = [("mu".to_string(), 0.5), ("K_RV".to_string(), 1.2e8)];
    let analytic = friction_toy().evaluate(&point, &names).unwrap();
    let fd = FiniteDifferenceModel::new(friction_toy());
    let numeric = fd.evaluate(&point, &names).unwrap();
    assert_eq!(fd.evaluations(), 1 + 2 * names.len());
    for (a, n) in analytic.modes.iter().zip(&numeric.modes) {
        let (ga, gn) = (a.gradient.as_ref().unwrap(), n.gradient.as_ref().unwrap());
        for (j, (x, y)) in ga.iter().zip(gn).enumerate() {
            assert!(
                (x - y).norm() <= 1e-4 * x.norm() + 1e-12,
                "mode {} d/d{}: {x} vs {y}",
                a.label,
                names[j]
            );
        }
    }
}

#[test]
fn coalescence_is_flagged_not_returned_as_a_huge_number() {
    let h = Hoffmann {
        c1: 0.0,
        c2: 0.0,
        ..Hoffmann::default()
    };
    let mu_c = h.threshold();
    let point = [("mu".to_string(), mu_c * (1.0 - 1e-7))];
    let wrt = ["mu".to_string()];
    // analytic: flagged by the eigenvalue gap
    let analytic = h.model().evaluate(&point, &wrt).unwrap();
    assert!(analytic.modes.iter().all(|m| m.gradient.is_none()));
    // finite differences straddle the coalescence: one-sided differences disagree
    let fd = FiniteDifferenceModel::new(h.model());
    let numeric = fd.evaluate(&point, &wrt).unwrap();
    assert!(numeric.modes.iter().all(|m| m.gradient.is_none()), "{numeric:?}");
    // away from it both give finite, agreeing derivatives
    let point = [("mu".to_string(), 0.5 * mu_c)];
    let a = h.model().evaluate(&point, &wrt).unwrap();
    let n = fd.evaluate(&point, &wrt).unwrap();
    for (x, y) in a.modes.iter().zip(&n.modes) {
        let (gx, gy) = (x.gradient.as_ref().unwrap()[0], y.gradient.as_ref().unwrap()[0]);
        assert!((gx - gy).norm() <= 1e-4 * gx.norm(), "{gx} vs {gy}");
    }
}
