//! The eigenvalue-only evaluation of the reduced model (stability charts, threshold scans) against
//! the full evaluation with eigenvectors, on the synthetic reduced model across its flutter
//! threshold (μ ≈ 0.25): the same eigenvalues, hence the same min ζ and unstable counts, and a
//! stability chart whose cells equal pointwise evaluations.

use wheelrail::adapters::ReducedStability;
use wheelrail::sweep::{stability_map, Axis, SweepOptions};
use wheelrail::{Evaluation, StabilityModel};

fn model() -> ReducedStability {
    ReducedStability::new(wheelrail_fmu::synthetic::reduced_model())
}

fn point(mu: f64, k_rv: f64) -> Vec<(String, f64)> {
    vec![("mu".into(), mu), ("K_RV".into(), k_rv)]
}

fn assert_same_spectrum(full: &Evaluation, values: &Evaluation, what: &str) {
    assert_eq!(full.modes.len(), values.modes.len(), "{what}: number of modes");
    for m in &full.modes {
        let nearest = values
            .modes
            .iter()
            .map(|v| (v.lambda - m.lambda).norm() / m.lambda.norm())
            .fold(f64::INFINITY, f64::min);
        assert!(nearest < 1e-9, "{what}: {} missing ({nearest:e})", m.lambda);
    }
    assert!(values
        .modes
        .iter()
        .all(|m| m.vector.is_none() && m.gradient.is_none()));
    assert_eq!(full.unstable_count(), values.unstable_count(), "{what}");
    let (a, b) = (full.min_zeta(), values.min_zeta());
    assert!(
        (a - b).abs() <= 1e-9 * a.abs().max(1e-6),
        "{what}: min ζ {a} vs {b}"
    );
}

#[test]
fn eigenvalues_only_match_the_full_evaluation_across_the_threshold() {
    let m = model();
    let k0 = m.default_value("K_RV").unwrap();
    let mut unstable = Vec::new();
    for (mu, k) in [(0.0, 1.0), (0.2, 1.0), (0.3, 1.0), (0.6, 0.5), (0.6, 4.0)] {
        let p = point(mu, k * k0);
        let full = m.evaluate(&p, &[]).unwrap();
        let values = m.evaluate_spectrum(&p).unwrap();
        assert_same_spectrum(&full, &values, &format!("mu {mu}, K_RV {k} x"));
        unstable.push(values.unstable_count());
    }
    // The points straddle the threshold, so the comparison covers unstable modes too.
    assert_eq!(unstable[0], 0);
    assert!(unstable[2] > 0, "{unstable:?}");
}

#[test]
fn stability_chart_cells_equal_pointwise_evaluations() {
    let m = model();
    let k0 = m.default_value("K_RV").unwrap();
    let (mu_axis, k_axis) = (
        Axis::new("mu", 0.1, 0.5, 3, false),
        Axis::new("K_RV", 0.5 * k0, 2.0 * k0, 3, true),
    );
    let opts = SweepOptions {
        progress: false,
        ..Default::default()
    };
    let map = stability_map(&m, &[], &mu_axis, &k_axis, &opts).unwrap();
    for (i, mu) in map.values1.iter().enumerate() {
        for (j, k) in map.values2.iter().enumerate() {
            let e = m.evaluate(&point(*mu, *k), &[]).unwrap();
            assert_eq!(map.unstable_count[i][j], e.unstable_count(), "mu {mu}, K_RV {k}");
            let z = e.min_zeta();
            assert!(
                (map.min_zeta[i][j] - z).abs() <= 1e-9 * z.abs().max(1e-6),
                "mu {mu}, K_RV {k}"
            );
        }
    }
    assert!(map.unstable_count.iter().flatten().any(|&c| c > 0));
    assert!(map.unstable_count.iter().flatten().any(|&c| c == 0));
}
