//! Known answers with solid elements: a free–free steel bar (Euler–Bernoulli bending and axial
//! frequencies; plain 8-node hexahedra lock in bending on the same mesh, incompatible modes do not)
//! and NAFEMS FV52 (deep simply supported plate).

mod element_util;

use element_util::{assemble, box_mesh, generalized_eigen, hz, restrict, Kernel};
use std::f64::consts::PI;
use wheelrail_solver::element::{hex8_stiffness, hex8i_stiffness, Elastic};

/// Free–free frequencies (Hz) above the six rigid modes, and the fraction of kinetic energy in x
/// of each mode.
fn bar_modes(kernel: Kernel, n: [usize; 3]) -> Vec<(f64, f64)> {
    let mat = Elastic::new(2.06e11, 0.3, 7800.0);
    let (nodes, hexes) = box_mesh(n, [1.0, 0.05, 0.05]);
    let (k, m) = assemble(&nodes, &hexes, kernel, &mat);
    let (w2, phi) = generalized_eigen(&k, &m);
    (6..w2.len())
        .take(40)
        .map(|i| {
            let col = phi.col(i);
            let total: f64 = (0..col.nrows()).map(|d| col[d] * col[d]).sum();
            let x: f64 = (0..col.nrows()).step_by(3).map(|d| col[d] * col[d]).sum();
            (hz(w2[i]), x / total)
        })
        .collect()
}

/// Euler–Bernoulli free–free first bending frequency: (β₁L)² / (2π L²) √(EI/ρA), β₁L = 4.7300.
fn euler_bernoulli_first() -> f64 {
    let (e, rho, l, a): (f64, f64, f64, f64) = (2.06e11, 7800.0, 1.0, 0.05);
    let bl = 4.730_040_745;
    bl * bl / (2.0 * PI * l * l) * (e * a * a / 12.0 / rho).sqrt()
}

#[test]
fn free_bar_bending_and_axial_frequencies() {
    let modes = bar_modes(hex8i_stiffness, [20, 2, 2]);
    let fb = euler_bernoulli_first();
    assert!((fb - 264.13).abs() < 0.05, "reference {fb}");
    // Square section: the first bending pair (y and z) is degenerate.
    for &(f, _) in &modes[0..2] {
        assert!(
            f < fb * 1.002 && f > fb * 0.98,
            "bending {f} Hz vs Euler–Bernoulli {fb} Hz"
        );
    }
    // Axial: f = c/(2L), c = √(E/ρ); the mode is the one dominated by x motion.
    let fa = (2.06e11f64 / 7800.0).sqrt() / 2.0;
    let axial = modes
        .iter()
        .filter(|m| m.1 > 0.9)
        .map(|m| m.0)
        .next()
        .expect("an axial mode");
    assert!((axial - fa).abs() < 0.01 * fa, "axial {axial} Hz vs {fa} Hz");
}

#[test]
fn plain_hexahedra_lock_in_bending() {
    for n in [[20, 2, 2], [10, 1, 1]] {
        let fi = bar_modes(hex8i_stiffness, n)[0].0;
        let f8 = bar_modes(hex8_stiffness, n)[0].0;
        eprintln!("{n:?}: first bending C3D8I {fi:.2} Hz, C3D8 {f8:.2} Hz");
        // Both are near Euler–Bernoulli with incompatible modes; plain hexahedra are far stiffer
        // (bending stiffness ∝ f²: +42 % on 20 × 2 × 2, +166 % on 10 × 1 × 1).
        assert!((fi / euler_bernoulli_first() - 1.0).abs() < 0.02, "C3D8I {fi} Hz");
        assert!(f8 > 1.15 * fi, "plain hex {f8} Hz, incompatible modes {fi} Hz");
    }
}

#[test]
fn nafems_fv52_simply_supported_thick_plate() {
    let mat = Elastic::new(2.0e11, 0.3, 8000.0);
    let (nodes, hexes) = box_mesh([12, 12, 2], [10.0, 10.0, 1.0]);
    let (k, m) = assemble(&nodes, &hexes, hex8i_stiffness, &mat);
    let edge = |p: &[f64; 3]| p[2] == 0.0 && (p[0] == 0.0 || p[0] == 10.0 || p[1] == 0.0 || p[1] == 10.0);
    let keep: Vec<usize> = (0..3 * nodes.len())
        .filter(|&d| !(d % 3 == 2 && edge(&nodes[d / 3])))
        .collect();
    let (w2, _) = generalized_eigen(&restrict(&k, &keep), &restrict(&m, &keep));
    let f: Vec<f64> = w2.iter().map(|&v| hz(v)).collect();
    assert!(
        f[2] < 1e-2 && f[3] > 10.0,
        "three rigid in-plane modes: {:?}",
        &f[..4]
    );
    // The line supports are singular in a solid: the fundamental drops slowly as the mesh is
    // refined (C3D8I, 2 layers: 45.50 Hz on 8 × 8, 45.00 on 10 × 10, 44.69 on 12 × 12, 44.33 on
    // 16 × 16), so it gets 3 %; the higher modes converge and get 1 %.
    let expected = [45.897, 109.44, 109.44, 167.89, 193.59, 206.19, 206.19];
    for (i, (got, want)) in f[3..10].iter().zip(expected).enumerate() {
        let tol = if i == 0 { 0.03 } else { 0.01 };
        assert!(
            (got - want).abs() < tol * want,
            "FV52: {got} Hz vs {want} Hz; all {:?}",
            &f[3..10]
        );
    }
}
