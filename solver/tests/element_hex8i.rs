//! Properties of the element kernels: symmetry, rigid-body modes, patch test, exact constant-strain
//! energy, mass = ρV.

mod element_util;

use element_util::{generalized_eigen, Kernel};
use wheelrail_solver::element::{hex8_mass, hex8_stiffness, hex8_volume, hex8i_stiffness, Elastic};

const STEEL: Elastic = Elastic {
    young: 2.06e11,
    poisson: 0.3,
    density: 7800.0,
};

/// A distorted (non-parallelepiped) hexahedron, C3D8 order.
fn distorted() -> [[f64; 3]; 8] {
    [
        [0.0, 0.0, 0.0],
        [1.1, 0.05, -0.1],
        [1.3, 0.9, 0.05],
        [-0.1, 1.2, 0.1],
        [0.1, -0.05, 0.8],
        [1.0, 0.1, 1.2],
        [1.2, 1.1, 0.9],
        [0.05, 0.95, 1.1],
    ]
}

/// Displacement of the linear field u = A x + b at x.
fn linear_field(x: [f64; 3]) -> [f64; 3] {
    let a = [[1e-3, 2e-4, -3e-4], [5e-4, -7e-4, 1e-4], [-2e-4, 3e-4, 9e-4]];
    let b = [1e-3, -2e-3, 5e-4];
    std::array::from_fn(|i| b[i] + a[i][0] * x[0] + a[i][1] * x[1] + a[i][2] * x[2])
}

#[test]
fn stiffness_is_symmetric_and_has_six_rigid_modes() {
    for kernel in [hex8i_stiffness as Kernel, hex8_stiffness as Kernel] {
        let x = distorted();
        let k = kernel(&x, &STEEL);
        let scale = k.abs().max();
        assert!((k - k.transpose()).abs().max() < 1e-12 * scale);
        let m = hex8_mass(&x, STEEL.density);
        let kd = faer::Mat::from_fn(24, 24, |i, j| k[(i, j)]);
        let md = faer::Mat::from_fn(24, 24, |i, j| m[(i, j)]);
        let (w2, _) = generalized_eigen(&kd, &md);
        let top = w2[23];
        let zeros = w2.iter().filter(|v| v.abs() < 1e-10 * top).count();
        assert_eq!(zeros, 6, "eigenvalues {w2:?}");
        assert!(w2[6] > 1e-4 * top);
    }
}

#[test]
fn patch_test_on_a_distorted_mesh() {
    // 2 × 2 × 2 unit-cube patch with every interior and face node moved: the element boundaries
    // are no longer planar-parallel, the centre node is far off.
    let (mut nodes, hexes) = element_util::box_mesh([2, 2, 2], [1.0, 1.0, 1.0]);
    for (i, p) in nodes.iter_mut().enumerate() {
        let f = (i as f64 * 0.7).sin() * 0.08;
        let g = (i as f64 * 1.3).cos() * 0.06;
        for (c, v) in p.iter_mut().enumerate() {
            if *v > 0.0 && *v < 1.0 {
                *v += if c == 1 { g } else { f };
            }
        }
    }
    nodes[13] = [0.62, 0.41, 0.55];
    let (k, _) = element_util::assemble(&nodes, &hexes, hex8i_stiffness, &STEEL);
    let n = k.nrows();
    let u = faer::Mat::from_fn(n, 1, |d, _| linear_field(nodes[d / 3])[d % 3]);
    let f = &k * &u;
    let fmax = (0..n).map(|i| f[(i, 0)].abs()).fold(0.0, f64::max);
    // Node 13 is the only interior node: its force must vanish.
    for c in 0..3 {
        assert!(
            f[(39 + c, 0)].abs() < 1e-9 * fmax,
            "interior force {} vs {fmax}",
            f[(39 + c, 0)]
        );
    }
    // The compatible hexahedron passes as well (reference).
    let (k8, _) = element_util::assemble(&nodes, &hexes, hex8_stiffness, &STEEL);
    let f8 = &k8 * &u;
    assert!(f8[(39, 0)].abs() < 1e-9 * fmax);
}

#[test]
fn constant_strain_energy_is_exact() {
    let x = distorted();
    let k = hex8i_stiffness(&x, &STEEL);
    let u = nalgebra::SVector::<f64, 24>::from_fn(|d, _| linear_field(x[d / 3])[d % 3]);
    let a = [[1e-3, 2e-4, -3e-4], [5e-4, -7e-4, 1e-4], [-2e-4, 3e-4, 9e-4]];
    let eps = nalgebra::SVector::<f64, 6>::from([
        a[0][0],
        a[1][1],
        a[2][2],
        a[0][1] + a[1][0],
        a[1][2] + a[2][1],
        a[2][0] + a[0][2],
    ]);
    let exact = 0.5 * (eps.transpose() * STEEL.d_matrix() * eps)[0] * hex8_volume(&x);
    let energy = 0.5 * (u.transpose() * k * u)[0];
    assert!((energy - exact).abs() < 1e-10 * exact, "{energy} vs {exact}");
}

#[test]
fn mass_is_rho_v() {
    let x = distorted();
    let m = hex8_mass(&x, STEEL.density);
    let total: f64 = (0..24)
        .map(|i| (0..24).map(|j| m[(i, j)]).sum::<f64>())
        .sum::<f64>()
        / 3.0;
    let v = hex8_volume(&x);
    assert!((total - STEEL.density * v).abs() < 1e-12 * total);
}
