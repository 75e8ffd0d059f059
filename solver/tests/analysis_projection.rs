//! The structured projection (spring rows, contact rows, Ψ columns) equals the generic
//! Galerkin projection BᵀAB of every assembled matrix, on a coarse model and an M-orthonormal
//! basis of random vectors (no modal block).

use faer::{Mat, Par};
use wheelrail_solver::analysis::project_structured;
use wheelrail_solver::assembly::build_system;
use wheelrail_solver::model::Model;
use wheelrail_solver::stability::project;

fn m_orthonormal_random(m: &wheelrail_solver::modal::Csc, n: usize, k: usize) -> Mat<f64> {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut rnd = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state as f64 / u64::MAX as f64) - 0.5
    };
    let mut b = Mat::from_fn(n, k, |_, _| rnd());
    // With the Gram matrix G = BᵀMB = QΛQᵀ, B G^{-1/2} is M-orthonormal.
    let g = project(m, b.as_ref(), Par::Seq).unwrap();
    let eig = g.self_adjoint_eigen(faer::Side::Lower).unwrap();
    let (q, s) = (eig.U(), eig.S());
    let inv_sqrt = Mat::from_fn(k, k, |i, j| {
        (0..k).map(|l| q[(i, l)] * q[(j, l)] / s[l].sqrt()).sum::<f64>()
    });
    b = &b * &inv_sqrt;
    b
}

#[test]
fn structured_projection_equals_generic_projection() {
    let mut model = Model::default();
    model.set("mesh_refinement", 0.4).unwrap();
    let system = build_system(&model.params, &|_| {}).unwrap();
    let basis = m_orthonormal_random(&system.mass, system.dofs(), 12);
    let proj = project_structured(&system, basis.as_ref(), &[], &model.params);
    let close = |a: &Mat<f64>, b: &Mat<f64>, what: &str| {
        let scale = b.norm_max().max(1e-300);
        let err = (a - b).norm_max() / scale;
        assert!(err < 1e-9, "{what}: relative difference {err:.2e}");
    };
    close(
        &proj.mass,
        &project(&system.mass, basis.as_ref(), Par::Seq).unwrap(),
        "mass",
    );
    close(
        &proj.stiffness_base,
        &project(&system.stiffness.base, basis.as_ref(), Par::Seq).unwrap(),
        "solids",
    );
    for ((name, p), (_, a)) in proj.stiffness_terms.iter().zip(&system.stiffness.terms) {
        close(p, &project(a, basis.as_ref(), Par::Seq).unwrap(), name);
    }
    for ((name, p), (_, a)) in proj.damping_terms.iter().zip(&system.damping.terms) {
        close(p, &project(a, basis.as_ref(), Par::Seq).unwrap(), name);
    }
    close(
        &proj.damping_base,
        &project(&system.damping.base, basis.as_ref(), Par::Seq).unwrap(),
        "Rayleigh",
    );
    close(
        &proj.friction,
        &project(&system.friction, basis.as_ref(), Par::Seq).unwrap(),
        "friction",
    );
}

/// The rail deflection of the FE track against the beam on an elastic foundation with the
/// discrete supports smeared: k = (K_RV ⊕ K_SV)/spacing, β = (k/4EI)^{1/4}, w = Pβ/(2k). The
/// discrete support and the other wheels make the FE value differ by some per cent.
#[test]
fn rail_deflection_matches_beam_on_elastic_foundation() {
    use wheelrail_solver::analysis::deflection::rail_deflection_mm;
    let mut model = Model::default();
    model.set("mesh_refinement", 0.4).unwrap();
    let system = build_system(&model.params, &|_| {}).unwrap();
    let p = &model.params;
    let w_fe = rail_deflection_mm(&system, p).unwrap();
    let series = 1.0 / (1.0 / p.K_RV + 1.0 / p.K_SV);
    let k = series / p.sleeper_spacing;
    let ei = p.E * wheelrail_solver::model::rail60::RAIL_I_VERTICAL;
    let beta = (k / (4.0 * ei)).powf(0.25);
    let w_beam = p.wheel_load * beta / (2.0 * k) * 1e3;
    assert!(
        (w_fe - w_beam).abs() / w_beam < 0.15,
        "FE {w_fe:.3} mm, beam {w_beam:.3} mm"
    );
    // Stiffer fasteners deflect less.
    let mut stiff = model.clone();
    stiff.set("K_RV", 2.0 * p.K_RV).unwrap();
    assert!(rail_deflection_mm(&system, &stiff.params).unwrap() < w_fe);
}
