//! Thresholds against the exact flutter threshold of the Hoffmann oscillator.

use wheelrail::threshold::{find_threshold, ThresholdError, ThresholdOptions};
use wheelrail::toys::{friction_toy, Hoffmann};
use wheelrail::StabilityModel;

#[test]
fn hoffmann_damped_threshold_is_exact() {
    let h = Hoffmann::default();
    let model = h.model();
    let t = find_threshold(&model, &[], "mu", 0.0, 2.0, &ThresholdOptions::default()).unwrap();
    let exact = h.threshold();
    assert!(
        (t.threshold - exact).abs() <= 1e-4 * exact,
        "{} vs {exact}",
        t.threshold
    );
    assert_eq!(t.param, "mu");
    assert_eq!(t.unstable_count.below, 0);
    assert_eq!(t.unstable_count.above, 1);
    // the modes merge at ω² = (a + d)/(2m)
    let w = ((h.k11 + h.k22 + h.k3) / (2.0 * h.m)).sqrt();
    assert!((t.frequency_hz * 2.0 * std::f64::consts::PI - w).abs() < 0.02 * w);
    assert!(t.evaluations < 40, "{} evaluations", t.evaluations);
}

#[test]
fn hoffmann_undamped_threshold_is_the_coalescence() {
    // c = 0: Re λ grows like √(μ − μ_c), Newton has no derivative at the root; bisection must take over.
    let h = Hoffmann {
        c1: 0.0,
        c2: 0.0,
        ..Hoffmann::default()
    };
    let model = h.model();
    let t = find_threshold(&model, &[], "mu", 0.05, 1.5, &ThresholdOptions::default()).unwrap();
    let exact = h.threshold();
    assert!(
        (t.threshold - exact).abs() <= 1e-4 * exact,
        "{} vs {exact}",
        t.threshold
    );
}

#[test]
fn threshold_other_parameters_and_directions() {
    // Several damping values: the formula holds for every equal damping.
    for c in [0.1, 1.0, 3.0] {
        let h = Hoffmann {
            c1: c,
            c2: c,
            ..Hoffmann::default()
        };
        let t = find_threshold(&h.model(), &[], "mu", 0.0, 3.0, &ThresholdOptions::default()).unwrap();
        assert!((t.threshold - h.threshold()).abs() <= 1e-4 * h.threshold());
    }
    // Scanning downwards: the softest safe fastener of the friction toy at μ = 0.6.
    let model = friction_toy();
    let base = [("mu".to_string(), 0.6), ("K_RL".to_string(), 2.5e8)];
    let opts = ThresholdOptions {
        log: true,
        ..ThresholdOptions::default()
    };
    let t = find_threshold(&model, &base, "K_RV", 5.0e8, 1.0e7, &opts).unwrap();
    let re = |k: f64| {
        let mut p = base.to_vec();
        p.push(("K_RV".into(), k));
        model.evaluate(&p, &[]).unwrap().max_growth()
    };
    assert!(
        re(t.threshold * (1.0 + 1e-4)) <= 0.0 && re(t.threshold * (1.0 - 1e-4)) > 0.0,
        "{t:?}"
    );
    assert_eq!(t.unstable_count.below, 1);
    assert_eq!(t.unstable_count.above, 0);
}

#[test]
fn no_crossing_is_an_error_with_counts() {
    let model = Hoffmann::default().model();
    let e = find_threshold(&model, &[], "mu", 0.0, 0.2, &ThresholdOptions::default()).unwrap_err();
    assert!(
        matches!(
            e,
            ThresholdError::NoCrossing {
                unstable_at_from: 0,
                unstable_at_to: 0,
                ..
            }
        ),
        "{e}"
    );
    let e = find_threshold(&model, &[], "nu", 0.0, 0.2, &ThresholdOptions::default()).unwrap_err();
    assert!(
        e.to_string().contains("`nu`") && e.to_string().contains("mu"),
        "{e}"
    );
}

#[test]
fn friction_toy_threshold_in_mu() {
    let model = friction_toy();
    let base = [("K_RV".to_string(), 1.0e7), ("K_RL".to_string(), 2.5e8)];
    let t = find_threshold(&model, &base, "mu", 0.0, 0.8, &ThresholdOptions::default()).unwrap();
    let re = |mu: f64| {
        let mut p = base.to_vec();
        p.push(("mu".into(), mu));
        model.evaluate(&p, &[]).unwrap().max_growth()
    };
    assert!(
        re(t.threshold * (1.0 - 1e-4)) <= 0.0 && re(t.threshold * (1.0 + 1e-4)) > 0.0,
        "{t:?}"
    );
    assert!(!t.label.is_empty());
}
