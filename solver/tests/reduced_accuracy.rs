//! Accuracy of the reduced model over its box (slow suite): full re-analyses of the short-track
//! example at random points of the box (stiffness 0.2–10 ×, damping 1–50 ×, μ 0–0.8) against the
//! reduced model built at the nominal point, for the ten least damped modes of each point:
//! frequency within 0.5 %, ζ within max(5e-4, 5 %). Prints a table:
//! `cargo test --release -p wheelrail-solver --test reduced_accuracy -- --ignored --nocapture`
use wheelrail_solver::analysis::reduce::{reduced_model, DEFAULT_PARTICIPATION_TOL};
use wheelrail_solver::analysis::{analyze_model, AnalysisOptions};
use wheelrail_solver::model::Model;

#[test]
#[ignore = "slow: three full analyses of the short track (release mode)"]
fn reduced_model_matches_full_reanalysis_over_the_box() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/short_track.toml");
    let model = Model::from_file(&path).expect("model file");
    let points = 2;
    let quiet = |_: &str| {};
    let opts = AnalysisOptions {
        sensitivities: Vec::new(),
        progress: &quiet,
    };
    let nominal = analyze_model(&model, &opts).expect("nominal analysis");
    let reduced = reduced_model(&nominal, DEFAULT_PARTICIPATION_TOL).expect("reduced model");
    println!(
        "reduced model: {} (full basis {})",
        reduced.basis,
        nominal.basis.ncols()
    );
    let mut state = 12345u64;
    let mut rnd = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let (mut worst_f, mut worst_z) = (0.0f64, 0.0f64);
    println!(
        "{:>5} {:>10} {:>10} {:>11} {:>11} {:>9} {:>9}",
        "point", "f full", "f reduced", "ζ full", "ζ reduced", "df/f", "dζ/tol"
    );
    for k in 0..points {
        let mut m = model.clone();
        for (name, lo, hi, log) in [
            ("K_RV", 0.2_f64, 10.0_f64, true),
            ("K_RL", 0.2, 10.0, true),
            ("C_RV", 1.0, 50.0, true),
            ("C_RL", 1.0, 50.0, true),
            ("mu", 0.0, 0.8, false),
        ] {
            let u = rnd();
            let f = if log {
                lo.ln() + u * (hi.ln() - lo.ln())
            } else {
                lo + u * (hi - lo)
            };
            let v = if log {
                model.params.get(name).unwrap() * f.exp()
            } else {
                f
            };
            m.set(name, v).unwrap();
        }
        let full = analyze_model(&m, &opts).expect("full analysis");
        let red = reduced
            .evaluate_detailed(&m.params, &[])
            .expect("reduced evaluation");
        // The ten least damped full modes with a reduced counterpart nearest in λ.
        let mut modes = full.report.modes.clone();
        modes.sort_by(|a, b| a.effective_damping_ratio.total_cmp(&b.effective_damping_ratio));
        for fm in modes.iter().take(10) {
            let lf = faer::c64::new(fm.real, fm.imag);
            let Some(rm) = red.iter().min_by(|a, b| {
                (a.eigen.lambda - lf)
                    .norm()
                    .total_cmp(&(b.eigen.lambda - lf).norm())
            }) else {
                continue;
            };
            let df = (rm.frequency_hz - fm.frequency_hz).abs() / fm.frequency_hz;
            let tol = (0.05 * fm.effective_damping_ratio.abs()).max(5e-4);
            let dz = (rm.effective_damping_ratio - fm.effective_damping_ratio).abs() / tol;
            worst_f = worst_f.max(df);
            worst_z = worst_z.max(dz);
            println!(
                "{k:>5} {:>10.2} {:>10.2} {:>11.3e} {:>11.3e} {:>9.1e} {:>9.2}",
                fm.frequency_hz,
                rm.frequency_hz,
                fm.effective_damping_ratio,
                rm.effective_damping_ratio,
                df,
                dz
            );
        }
    }
    println!("worst relative frequency error {worst_f:.2e} (target 5e-3); worst ζ error {worst_z:.2} × max(5e-4, 5 %) (target ≤ 1)");
    assert!(worst_f < 5e-3 && worst_z <= 1.0);
}
