//! Convergence of the unstable eigenvalues with the modal basis and the mesh (slow suite).
//!
//! The short track (`examples/short_track.toml`) with the wheels sliding across the rail
//! (`sliding_angle_deg = 90`, μ = 0.4), the case in which the model has unstable modes (the
//! wheels' lateral modes near 430 and 600 Hz; sliding along the rail, the paper's case, leaves
//! none to follow):
//!
//! * basis: all real modes below 2400 Hz against all below 3600 Hz on the same mesh — every
//!   unstable mode of the larger basis is found by the smaller one within 1e-4 in frequency and 1 %
//!   in ζ (the projection has converged);
//! * mesh: `mesh_refinement` 0.4, 0.55, 0.7 (element size h ∝ 1/refinement) — ζ of the least
//!   stable mode changes less from 0.55 to 0.7 than a first-order method would predict from its
//!   change from 0.4 to 0.55, i.e. it converges at least linearly in h.
//!
//! The frequency of that mode is printed, not asserted: it falls with every refinement (633, 600,
//! 590, 577 Hz at 0.4, 0.55, 0.7, 1.0), at about first order in h. The contact is one node pair
//! per wheel, and the compliance of a solid under a nodal force grows like 1/h as the elements
//! shrink (it is singular for a point force on a continuum), in series with the Hertz spring:
//! modes that deform the contact soften with the mesh. Spreading the contact spring over the
//! nodes of the Hertz patch would remove this; the model does not do it yet.
//!
//! `cargo test --release -p wheelrail-solver --test convergence_unstable -- --ignored --nocapture`
//! prints the table.
use wheelrail_solver::analysis::{analyze_model, AnalysisOptions};
use wheelrail_solver::model::Model;

/// (frequency Hz, ζ) of the unstable modes in the band, and the DOF count.
fn unstable_modes(refinement: f64, basis_hz: f64) -> (usize, Vec<(f64, f64)>) {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/short_track.toml");
    let mut model = Model::from_file(&path).expect("model file");
    for (name, value) in [
        ("sliding_angle_deg", 90.0),
        ("mu", 0.4),
        ("mesh_refinement", refinement),
        ("basis_hz", basis_hz),
    ] {
        model.set(name, value).expect("valid parameter");
    }
    let quiet = |_: &str| {};
    let opts = AnalysisOptions {
        sensitivities: Vec::new(),
        progress: &quiet,
    };
    let analysis = analyze_model(&model, &opts).expect("analysis");
    let modes = analysis
        .report
        .modes
        .iter()
        .filter(|m| m.unstable)
        .map(|m| (m.frequency_hz, m.effective_damping_ratio))
        .collect();
    (analysis.report.dofs, modes)
}

fn least_stable(modes: &[(f64, f64)]) -> (f64, f64) {
    *modes
        .iter()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("an unstable mode")
}

#[test]
#[ignore = "slow: four full analyses of the short track (release mode)"]
fn unstable_eigenvalues_converge_with_basis_and_mesh() {
    let (small_dofs, small) = unstable_modes(0.4, 2400.0);
    let (_, large) = unstable_modes(0.4, 3600.0);
    assert!(!large.is_empty(), "the case has unstable modes");
    for &(f, z) in &large {
        let &(fs, zs) = small
            .iter()
            .min_by(|a, b| (a.0 - f).abs().total_cmp(&(b.0 - f).abs()))
            .expect("the smaller basis has unstable modes");
        println!("basis 2400 vs 3600 Hz: {fs:.3} vs {f:.3} Hz, ζ {zs:.5e} vs {z:.5e}");
        assert!((fs - f).abs() <= 1e-4 * f, "frequency {fs} vs {f}");
        assert!((zs - z).abs() <= 0.01 * z.abs() + 1e-7, "ζ {zs} vs {z}");
    }

    let levels = [0.4, 0.55, 0.7];
    let mut rows = Vec::new();
    for &r in &levels {
        let (dofs, modes) = if r == 0.4 {
            (small_dofs, small.clone())
        } else {
            unstable_modes(r, 2400.0)
        };
        let (f, z) = least_stable(&modes);
        println!(
            "refinement {r}: {dofs} DOF, {} unstable, least stable {f:.3} Hz ζ {z:.4e}",
            modes.len()
        );
        rows.push((f, z));
    }
    let h: Vec<f64> = levels.iter().map(|r| 1.0 / r).collect();
    // A first-order method changes by (h₂ − h₃)/(h₁ − h₂) of its previous change.
    let first_order = (h[1] - h[2]) / (h[0] - h[1]);
    for (what, pick) in [("frequency", 0usize), ("ζ", 1)] {
        let v: Vec<f64> = rows.iter().map(|r| if pick == 0 { r.0 } else { r.1 }).collect();
        let (d1, d2) = ((v[1] - v[0]).abs(), (v[2] - v[1]).abs());
        println!(
            "{what}: changes {d1:.4e} then {d2:.4e} (first order: ≤ {:.4e})",
            first_order * d1
        );
        assert!(d2 < first_order * d1, "{what} does not converge: {v:?}");
    }
}
