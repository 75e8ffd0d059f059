//! Block Lanczos with spectrum slicing against the dense reference on spring–mass lattices.

mod modal_common;
use modal_common::*;
use wheelrail_solver::modal::{dense_generalized_symmetric, real_modes, Csc, RealModeOptions};

/// Runs `real_modes` up to `w2_max` and checks every dense eigenvalue in [σ_lo, w2_max) is
/// found to 1e-9 relative, M-orthonormality 1e-10, residuals ≤ tol, Sturm count = dense count.
fn check_against_dense(k: &Csc, m: &Csc, w2_max: f64, target: usize, block: usize) -> usize {
    check_against_dense_with(k, m, w2_max, target, block, faer::Par::Seq)
}

/// As [`check_against_dense`], with `par` (two threads: the slices are solved in two lanes).
fn check_against_dense_with(
    k: &Csc,
    m: &Csc,
    w2_max: f64,
    target: usize,
    block: usize,
    par: faer::Par,
) -> usize {
    let (dense, _) = dense_generalized_symmetric(k, m).unwrap();
    let f_max = w2_max.sqrt() / (2.0 * std::f64::consts::PI);
    let msgs = std::sync::Mutex::new(Vec::new());
    let cb = |s: &str| msgs.lock().expect("no panic while locked").push(s.to_string());
    let opts = RealModeOptions {
        f_max_hz: Some(f_max),
        slice_target: target,
        block_size: block,
        progress: Some(&cb),
        par,
        ..Default::default()
    };
    let modes = real_modes(k, m, &opts).unwrap();
    let expected: Vec<f64> = dense
        .iter()
        .copied()
        .filter(|&w| w >= opts.sigma_lo && w < w2_max)
        .collect();
    assert_eq!(modes.sturm_count, expected.len(), "Sturm count vs dense count");
    assert_eq!(modes.omega2.len(), expected.len(), "modes found vs dense count");
    // The dense reference itself carries an absolute error ≈ ε·λ_max (Cholesky of M).
    let dense_floor = 1e-14 * dense.last().unwrap().abs();
    for (got, want) in modes.omega2.iter().zip(&expected) {
        assert!(
            (got - want).abs() <= 1e-9 * want.abs() + dense_floor,
            "eigenvalue {got} vs dense {want}"
        );
    }
    let orth = m_orthonormality(m, &modes.vectors);
    assert!(orth <= 1e-10, "M-orthonormality {orth}");
    assert!(
        modes.residuals.iter().all(|&r| r <= opts.tol),
        "residuals {:?}",
        modes.residuals
    );
    assert_eq!(
        msgs.lock().expect("no panic while locked").len(),
        modes.stats.slices,
        "one progress message per slice"
    );
    eprintln!(
        "n = {}, modes = {}, slices = {}, factorizations = {}, solves = {}, restarts = {}, {:.2} s",
        k.nrows(),
        modes.omega2.len(),
        modes.stats.slices,
        modes.stats.factorizations,
        modes.stats.solves,
        modes.stats.restarts,
        modes.stats.t_total
    );
    modes.omega2.len()
}

#[test]
fn lattice_1d_matches_dense() {
    let (k, m) = lattice(&[2000], 10.0, 0.3, 1);
    let (dense, _) = dense_generalized_symmetric(&k, &m).unwrap();
    let found = check_against_dense(&k, &m, 0.5 * (dense[149] + dense[150]), 40, 16);
    assert_eq!(found, 150);
}

#[test]
fn lattice_2d_matches_dense() {
    let (k, m) = lattice(&[50, 50], 10.0, 0.3, 2);
    let (dense, _) = dense_generalized_symmetric(&k, &m).unwrap();
    check_against_dense(&k, &m, 0.5 * (dense[199] + dense[200]), 60, 16);
}

#[test]
fn two_lanes_find_every_mode_once() {
    // Eight slices in two lanes of four: the lower lane may not accept modes of the upper one.
    let (k, m) = lattice(&[2000], 10.0, 0.3, 5);
    let (dense, _) = dense_generalized_symmetric(&k, &m).unwrap();
    let found = check_against_dense_with(
        &k,
        &m,
        0.5 * (dense[239] + dense[240]),
        30,
        8,
        faer::Par::rayon(2),
    );
    assert_eq!(found, 240);
}

#[test]
fn lattice_3d_matches_dense() {
    let (k, m) = lattice(&[14, 14, 14], 10.0, 0.3, 3);
    let (dense, _) = dense_generalized_symmetric(&k, &m).unwrap();
    check_against_dense(&k, &m, 0.5 * (dense[119] + dense[120]), 50, 24);
}

#[test]
fn free_lattice_has_rigid_mode_at_zero() {
    let (k, m) = lattice(&[30, 20], 0.0, 0.3, 4);
    let (dense, _) = dense_generalized_symmetric(&k, &m).unwrap();
    let opts = RealModeOptions {
        count: Some(20),
        ..Default::default()
    };
    let modes = real_modes(&k, &m, &opts).unwrap();
    assert_eq!(modes.omega2.len(), 20);
    assert!(
        modes.omega2[0].abs() < 1e-8 * dense[1],
        "rigid mode ω² = {}",
        modes.omega2[0]
    );
    assert!(modes.omega2[1] > 1e-3 * dense[1], "exactly one rigid mode");
    for (got, want) in modes.omega2.iter().zip(&dense).skip(1) {
        assert!((got - want).abs() <= 1e-9 * want.abs(), "{got} vs {want}");
    }
    assert!(m_orthonormality(&m, &modes.vectors) <= 1e-10);
}
