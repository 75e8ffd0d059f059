//! Exactly repeated eigenvalues and `count` mode.

mod modal_common;
use modal_common::*;
use wheelrail_solver::modal::{dense_generalized_symmetric, real_modes, RealModeOptions};

#[test]
fn repeated_eigenvalues_are_all_found() {
    // Four identical disconnected chains: every eigenvalue has multiplicity 4; also a
    // symmetric square lattice (x ↔ y symmetry gives pairs). Block size 2 < multiplicity
    // forces the restart-with-locking path.
    let (k1, m1) = lattice(&[300], 50.0, 0.2, 9);
    let (k, m) = replicate(&k1, &m1, 4);
    let (d1, _) = dense_generalized_symmetric(&k1, &m1).unwrap();
    let w2_max = 0.5 * (d1[29] + d1[30]);
    for block in [2, 16] {
        let opts = RealModeOptions {
            f_max_hz: Some(w2_max.sqrt() / (2.0 * std::f64::consts::PI)),
            block_size: block,
            slice_target: 50,
            ..Default::default()
        };
        let modes = real_modes(&k, &m, &opts).unwrap();
        assert_eq!(modes.sturm_count, 120, "block {block}");
        assert_eq!(modes.omega2.len(), 120, "block {block}");
        for (i, w) in modes.omega2.iter().enumerate() {
            let want = d1[i / 4];
            assert!(
                (w - want).abs() <= 1e-9 * want,
                "block {block}: mode {i}: {w} vs {want}"
            );
        }
        assert!(m_orthonormality(&m, &modes.vectors) <= 1e-10);
    }
}

#[test]
fn symmetric_square_lattice_keeps_degenerate_pairs() {
    let (k, m) = lattice(&[40, 40], 10.0, 0.0, 0);
    let (dense, _) = dense_generalized_symmetric(&k, &m).unwrap();
    let w2_max = 0.5 * (dense[99] + dense[100]);
    let opts = RealModeOptions {
        f_max_hz: Some(w2_max.sqrt() / (2.0 * std::f64::consts::PI)),
        ..Default::default()
    };
    let modes = real_modes(&k, &m, &opts).unwrap();
    assert_eq!(modes.sturm_count, 100);
    assert_eq!(modes.omega2.len(), 100);
    for (w, want) in modes.omega2.iter().zip(&dense) {
        assert!((w - want).abs() <= 1e-9 * want, "{w} vs {want}");
    }
    assert!(m_orthonormality(&m, &modes.vectors) <= 1e-10);
}

#[test]
fn count_mode_returns_lowest_modes() {
    let (k, m) = lattice(&[40, 30], 10.0, 0.3, 5);
    let (dense, _) = dense_generalized_symmetric(&k, &m).unwrap();
    let opts = RealModeOptions {
        count: Some(75),
        ..Default::default()
    };
    let modes = real_modes(&k, &m, &opts).unwrap();
    assert_eq!(modes.omega2.len(), 75);
    assert!(modes.sturm_count >= 75);
    for (w, want) in modes.omega2.iter().zip(&dense) {
        assert!((w - want).abs() <= 1e-9 * want, "{w} vs {want}");
    }
    let f = modes.frequencies_hz();
    assert!((f[0] - dense[0].sqrt() / (2.0 * std::f64::consts::PI)).abs() < 1e-9 * f[0]);
}
