//! Scale benchmark (release, ignored by default):
//! `cargo test --release -p wheelrail-solver --test modal_scale -- --ignored --nocapture`.
//! A quasi-one-dimensional 3D lattice (a long bar of 400 × 16 × 16 nodes, 102 400 DOF)
//! and its ~500 lowest modes: timings, factorizations and the Sturm check.

mod modal_common;
use modal_common::*;
use wheelrail_solver::modal::{real_modes, RealModeOptions};

#[test]
#[ignore]
fn slender_lattice_100k_dof_500_modes() {
    let (k, m) = lattice(&[400, 16, 16], 0.0, 0.3, 11);
    let cb = |s: &str| eprintln!("  {s}");
    let opts = RealModeOptions {
        count: Some(500),
        par: faer::Par::rayon(2),
        progress: Some(&cb),
        ..Default::default()
    };
    let modes = real_modes(&k, &m, &opts).unwrap();
    let s = &modes.stats;
    eprintln!(
        "n = {}, modes = {}, sturm = {}, f = {:.3}..{:.3} Hz, nnz(L) = {}, factorizations = {}, \
         slices = {}, restarts = {}, solves = {}, blocks = {}",
        k.nrows(),
        modes.omega2.len(),
        modes.sturm_count,
        modes.frequencies_hz()[0],
        modes.frequencies_hz().last().unwrap(),
        s.nnz_l,
        s.factorizations,
        s.slices,
        s.restarts,
        s.solves,
        s.blocks
    );
    eprintln!(
        "times: symbolic {:.2} s, factor {:.2} s, solve {:.2} s, orth {:.2} s, ritz {:.2} s, total {:.2} s",
        s.t_symbolic, s.t_factor, s.t_solve, s.t_orth, s.t_ritz, s.t_total
    );
    let worst = modes.residuals.iter().fold(0.0f64, |a, &b| a.max(b));
    eprintln!("worst residual {worst:.2e}");
    assert_eq!(modes.omega2.len(), 500);
    assert!(worst <= opts.tol);
}
