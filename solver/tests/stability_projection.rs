//! Projection onto real modes: all modes reproduce the full quadratic problem to
//! round-off; the lowest N modes converge the targeted eigenvalues as N grows.

mod stability_common;
use faer::Mat;
use stability_common::*;
use wheelrail_solver::modal::dense_generalized_symmetric;
use wheelrail_solver::stability::{complex_modes, QuadraticSystem};

#[test]
fn projection_on_all_modes_matches_full_dense_solve() {
    let n = 30;
    let [m, c, k, kf] = random_system(n, 3);
    let (ms, cs, ks, kfs) = (sparse(&m), sparse(&c), sparse(&k), sparse(&kf));
    let sys = QuadraticSystem {
        m: &ms,
        c: &cs,
        k: &ks,
        kf: &kfs,
    };
    let (_, phi) = dense_generalized_symmetric(&ks, &ms).unwrap();
    let modes = complex_modes(&sys, phi.as_ref(), (0.0, 1e6), faer::Par::Seq).unwrap();
    let reference = reference_eigenvalues(&m, &c, &(&k - &kf));
    assert_eq!(modes.modes.len(), reference.len());
    let mut unstable = 0;
    for md in &modes.modes {
        let e = nearest_rel(md.lambda, &reference);
        assert!(e <= 1e-11, "λ = {:?}: relative distance {e}", md.lambda);
        assert!(md.residual <= 1e-12, "full residual {}", md.residual);
        unstable += usize::from(md.unstable);
    }
    assert!(
        unstable > 0,
        "the test system should contain friction-unstable modes"
    );
    // Sorted by frequency, mapped-back shapes satisfy the full equation.
    assert!(modes
        .modes
        .windows(2)
        .all(|w| w[0].frequency_hz <= w[1].frequency_hz));
    let shape = modes.full_shape(phi.as_ref(), 0).unwrap();
    assert_eq!(shape.nrows(), n);
}

#[test]
fn truncated_basis_converges_as_modes_are_added() {
    let n = 160;
    let [m, c, k, kf] = random_system(n, 8);
    let (ms, cs, ks, kfs) = (sparse(&m), sparse(&c), sparse(&k), sparse(&kf));
    let sys = QuadraticSystem {
        m: &ms,
        c: &cs,
        k: &ks,
        kf: &kfs,
    };
    let (_, phi) = dense_generalized_symmetric(&ks, &ms).unwrap();
    let reference = reference_eigenvalues(&m, &c, &(&k - &kf));
    let full = complex_modes(&sys, phi.as_ref(), (0.0, 1e9), faer::Par::Seq).unwrap();
    let targets: Vec<_> = full.modes.iter().take(5).map(|md| md.lambda).collect();
    for t in &targets {
        assert!(nearest_rel(*t, &reference) < 1e-11);
    }
    let mut last = f64::INFINITY;
    for nb in [10, 20, 40, 80, 160] {
        let basis = phi.subcols(0, nb).to_owned();
        let red = complex_modes(&sys, basis.as_ref(), (0.0, 1e9), faer::Par::Seq).unwrap();
        let got: Vec<_> = red.all_lambda.clone();
        let err = targets.iter().map(|&t| nearest_rel(t, &got)).fold(0.0, f64::max);
        eprintln!("N = {nb}: max relative error of 5 lowest eigenvalues {err:.3e}");
        assert!(err <= last * 1.01 + 1e-13, "error grows: {err} after {last}");
        last = err;
    }
    assert!(last < 1e-11);
}

#[test]
fn bad_basis_is_an_error() {
    let [m, c, k, kf] = random_system(5, 1);
    let (ms, cs, ks, kfs) = (sparse(&m), sparse(&c), sparse(&k), sparse(&kf));
    let sys = QuadraticSystem {
        m: &ms,
        c: &cs,
        k: &ks,
        kf: &kfs,
    };
    let wrong = Mat::<f64>::identity(4, 4);
    assert!(complex_modes(&sys, wrong.as_ref(), (0.0, 10.0), faer::Par::Seq).is_err());
    let ok = Mat::<f64>::identity(5, 5);
    assert!(complex_modes(&sys, ok.as_ref(), (10.0, 1.0), faer::Par::Seq).is_err());
}
