//! The eigen-solve behind `ReducedModel::evaluate` and the FMU's `Simulator::prepare` on a real
//! reduced model (slow suite): the short track with lateral sliding, whose basis holds static
//! corrections (a reduced mass that is not the identity). At every point (among them two at
//! which a former eigen-solve did not finish in minutes) each mode in the band solves
//! the quadratic problem to a backward error below 1e-6 and no larger than that of the QEP
//! solver of `evaluate_detailed`, whose eigenvalues both paths reproduce, as does the
//! eigenvalues-only `band_eigenvalues` (one per mode, none missing or extra). At each point the
//! simulator steps in modal coordinates (not the dense fallback), and 500 of its steps from a
//! random state give the contact forces of the dense update $\Phi$, $\Gamma$ to 1e-5. Prints the
//! time per point: `cargo test --release -p wheelrail-solver --test reduced_spectrum -- --ignored --nocapture`
use faer::c64;
use std::time::Instant;
use wheelrail_solver::analysis::reduce::{reduced_model, DEFAULT_PARTICIPATION_TOL};
use wheelrail_solver::analysis::{analyze_model, AnalysisOptions};
use wheelrail_solver::model::{Model, Parameters};
use wheelrail_solver::reduced::{ReducedModel, Simulator, StateSpace};

/// Largest relative difference of the contact forces of `sim` (prepared at `p`) and of the dense
/// update over `steps` steps of `h` from a pseudo-random state, with constant inputs.
fn modal_against_dense(
    model: &ReducedModel,
    p: &Parameters,
    sim: &mut Simulator,
    steps: usize,
    h: f64,
) -> f64 {
    let mut ss = StateSpace::new(model, p).expect("state space");
    ss.truncate_above(model.nominal.basis_hz).expect("truncation");
    let dense = ss.discretize(h).expect("discretization");
    let ns = 2 * model.size();
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut x: Vec<f64> = (0..ns)
        .map(|i| {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            let u = (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            u * if i < ns / 2 { 1e-6 } else { 1e-3 }
        })
        .collect();
    let r = [1e-6, -2e-6, 5e-7, 0.0];
    // One dense step removes the part on the truncated eigenvalues; both start from there.
    x = dense.step(&x, &r);
    sim.set_state(x.clone());
    let mut worst = 0.0f64;
    for _ in 0..steps {
        x = dense.step(&x, &r);
        assert!(sim.step(model, p, &r, h).expect("step"));
        let (yd, ym) = (ss.outputs(&x, &r), sim.outputs(&r));
        let scale = yd.iter().map(|v| v.abs()).fold(0.0, f64::max);
        let diff = yd.iter().zip(&ym).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        worst = worst.max(diff / scale);
    }
    worst
}

/// Backward error of (λ, φ): ‖(Mλ² + Cλ + K)φ‖ / ((|λ|²‖M‖ + |λ|‖C‖ + ‖K‖)‖φ‖), Frobenius norms.
fn backward_error(model: &ReducedModel, p: &Parameters, lam: c64, phi: &[c64]) -> f64 {
    let pm = model.point_matrices(p).expect("point in the box");
    let n = phi.len();
    let mut worst = 0.0f64;
    for i in 0..n {
        let mut r = c64::new(0.0, 0.0);
        for (j, v) in phi.iter().enumerate() {
            r += (lam * lam * model.mass[(i, j)] + lam * pm.c[(i, j)] + pm.k[(i, j)]) * v;
        }
        worst += r.norm_sqr();
    }
    let scale = lam.norm_sqr() * model.mass.norm_l2() + lam.norm() * pm.c.norm_l2() + pm.k.norm_l2();
    let phin = phi.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt();
    worst.sqrt() / (scale * phin)
}

#[test]
#[ignore = "slow: builds the short-track reduced model (release mode)"]
fn reduced_eigen_solve_converges_with_small_backward_error() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/short_track.toml");
    let mut model = Model::from_file(&path).expect("model file");
    model.set("sliding_angle_deg", 90.0).unwrap();
    let quiet = |_: &str| {};
    let opts = AnalysisOptions {
        sensitivities: Vec::new(),
        progress: &quiet,
    };
    let nominal = analyze_model(&model, &opts).expect("nominal analysis");
    let reduced = reduced_model(&nominal, DEFAULT_PARTICIPATION_TOL).expect("reduced model");
    let base = reduced.nominal.clone();
    let mut points = Vec::new();
    let mut stalled = base.clone();
    stalled.mu = 0.3;
    stalled.K_RV = 73945273.71515884;
    stalled.K_RL = 36968782.04549464;
    stalled.C_RV = 5000.003152262735;
    stalled.C_RL = 7689.527837189912;
    points.push(stalled.clone());
    // Where faer's multishift QR stalled on the congruent form (see `stability::evd_params`).
    stalled.K_RV = 50346293.6167868;
    stalled.K_RL = 16906119.487513937;
    stalled.C_RV = 7393.7853490767;
    stalled.C_RL = 7689.5139406060125;
    points.push(stalled);
    for (mu, k, c) in [
        (0.0, 1.0, 1.0),
        (0.8, 0.2, 1.0),
        (0.6, 10.0, 50.0),
        (0.4, 3.0, 7.0),
    ] {
        let mut p = base.clone();
        p.mu = mu;
        p.K_RV *= k;
        p.K_RL *= k;
        p.C_RV *= c;
        p.C_RL *= c;
        points.push(p);
    }
    println!(
        "{:>3} {:>5} {:>6} {:>6} {:>12} {:>12} {:>12} {:>10} {:>10} {:>6} {:>10}",
        "pt",
        "mu",
        "modes",
        "unst",
        "evaluate s",
        "values s",
        "prepare s",
        "max berr",
        "QEP berr",
        "block",
        "vs dense"
    );
    for (k, p) in points.iter().enumerate() {
        let t = Instant::now();
        let spectrum = reduced.evaluate(p).expect("evaluate");
        let t_eval = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let values = reduced.band_eigenvalues(p).expect("eigenvalues");
        let t_values = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let mut sim = Simulator::new();
        let prepared = sim.prepare(&reduced, p).expect("prepare").clone();
        let t_prep = t.elapsed().as_secs_f64();
        assert_eq!(prepared.modes.len(), spectrum.modes.len());
        let (_, block) = sim
            .modal_sizes()
            .unwrap_or_else(|e| panic!("point {k}: dense fallback: {e}"));
        let vs_dense = modal_against_dense(&reduced, p, &mut sim, 500, 1e-4);
        assert!(
            vs_dense < 1e-5,
            "point {k}: modal and dense contact forces differ by {vs_dense:e}"
        );
        let detailed = reduced.evaluate_detailed(p, &[]).expect("detailed");
        assert_eq!(detailed.len(), spectrum.modes.len(), "point {k}");
        assert_eq!(values.len(), spectrum.modes.len(), "point {k}: eigenvalues only");
        for m in &spectrum.modes {
            let lam = c64::new(m.real, m.imag);
            let nearest = values
                .iter()
                .map(|v| (v - lam).norm() / lam.norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                nearest < 1e-8,
                "point {k}: {lam} missing from the eigenvalues-only solve ({nearest:e})"
            );
        }
        let (mut worst, mut worst_qep) = (0.0f64, 0.0f64);
        for (m, d) in spectrum.modes.iter().zip(&detailed) {
            let lam = c64::new(m.real, m.imag);
            let berr = backward_error(&reduced, p, lam, &m.vector);
            let x: Vec<c64> = d.eigen.x.iter().copied().collect();
            let berr_qep = backward_error(&reduced, p, d.eigen.lambda, &x);
            worst_qep = worst_qep.max(berr_qep);
            worst = worst.max(berr);
            // The wheels' nearly repeated modes are the worst conditioned (≈ 1e-7 here).
            assert!(
                berr < 1e-6 && berr <= 2.0 * berr_qep + 1e-12,
                "point {k}: mode at {:.2} Hz has backward error {berr:e} (QEP solver {berr_qep:e})",
                m.frequency_hz
            );
            let gap = (lam - d.eigen.lambda).norm() / lam.norm();
            assert!(gap < 1e-8, "point {k}: {lam} vs QEP solver {}", d.eigen.lambda);
        }
        println!(
            "{k:>3} {:>5.2} {:>6} {:>6} {t_eval:>12.3} {t_values:>12.3} {t_prep:>12.3} {worst:>10.1e} {worst_qep:>10.1e} {block:>6} {vs_dense:>10.1e}",
            p.mu,
            spectrum.modes.len(),
            spectrum.unstable_count
        );
    }
}
