//! Real-mode benchmark on the assembled default model (release, ignored by default):
//! `cargo test --release -p wheelrail-solver --test modal_default -- --ignored --nocapture`.
//!
//! Builds `build_system(&Parameters::default())`, evaluates $K(p) = K_0 + \sum_i c_i K_i$ at the
//! default parameters (contact coefficient $k_H$ from `contact_stiffness`) and computes all modes
//! below `WR_FMAX` Hz (default 2400) with the Sturm proof, residual tolerance `WR_TOL`
//! (default 1e-6: rounding in $K\varphi$ alone gives relative residuals ≈ 1.5e-8 on this mesh). `WR_REFINE` sets `mesh_refinement`
//! (default 1), `WR_MODEL` a model file instead of the default model, `WR_BLOCK` the Lanczos
//! block size (default 8), `WR_SLICE` the target modes per slice (default 120). Prints one
//! table: DOF, nnz, peak RSS and time per stage.

use std::time::Instant;
use wheelrail_solver::assembly::build_system;
use wheelrail_solver::contact::contact_stiffness;
use wheelrail_solver::modal::{real_modes, Csc, RealModeOptions};
use wheelrail_solver::model::Parameters;
use wheelrail_solver::system::CONTACT_STIFFNESS;

/// Peak resident set size (VmHWM) in MiB, 0 where /proc is unavailable.
fn peak_rss_mib() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .and_then(|l| l.split_whitespace().nth(1).and_then(|v| v.parse::<f64>().ok()))
        })
        .map_or(0.0, |kib| kib / 1024.0)
}

fn env_f64(name: &str, default: f64) -> f64 {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// $K(p)$ at the parameters `p`.
fn stiffness(sys: &wheelrail_solver::system::System, p: &Parameters) -> Csc {
    let mut k = sys.stiffness.base.clone();
    for (name, term) in &sys.stiffness.terms {
        let c = if name == CONTACT_STIFFNESS {
            contact_stiffness(p)
        } else {
            p.get(name)
                .unwrap_or_else(|| panic!("unknown coefficient {name}"))
        };
        k = faer::sparse::ops::add(k.as_ref(), (term * faer::Scale(c)).as_ref()).expect("same size");
    }
    k
}

#[test]
#[ignore]
fn default_model_modes_below_2400_hz() {
    let base = match std::env::var("WR_MODEL") {
        Ok(path) => {
            wheelrail_solver::model::Model::from_file(std::path::Path::new(&path))
                .expect("WR_MODEL: a model file")
                .params
        }
        Err(_) => Parameters::default(),
    };
    let p = Parameters {
        mesh_refinement: env_f64("WR_REFINE", base.mesh_refinement),
        ..base
    };
    let f_max = env_f64("WR_FMAX", 2400.0);
    let t0 = Instant::now();
    let sys = build_system(&p, &|_| {}).expect("model builds");
    let k = stiffness(&sys, &p);
    let t_asm = t0.elapsed().as_secs_f64();
    let cb = |s: &str| eprintln!("  {s}");
    let opts = RealModeOptions {
        f_max_hz: Some(f_max),
        tol: env_f64("WR_TOL", 1e-6),
        progress: Some(&cb),
        sigma_lo: match std::env::var("WR_FMIN") {
            Ok(f) => (2.0 * std::f64::consts::PI * f.parse::<f64>().expect("WR_FMIN in Hz")).powi(2),
            Err(_) => RealModeOptions::default().sigma_lo,
        },
        block_size: env_f64("WR_BLOCK", 8.0) as usize,
        slice_target: env_f64("WR_SLICE", 120.0) as usize,
        par: if std::env::var("WR_PAR").is_ok() {
            faer::Par::rayon(0)
        } else {
            faer::Par::Seq
        },
        ..Default::default()
    };
    let modes = real_modes(&k, &sys.mass, &opts).expect("real modes");
    let s = &modes.stats;
    let worst = modes.residuals.iter().fold(0.0f64, |a, &b| a.max(b));
    let rows: Vec<(&str, String)> = vec![
        ("mesh_refinement", format!("{}", p.mesh_refinement)),
        ("DOF", format!("{}", k.nrows())),
        ("nnz(K)", format!("{}", k.val().len())),
        ("nnz(L)", format!("{}", s.nnz_l)),
        ("peak RSS (MiB)", format!("{:.0}", peak_rss_mib())),
        ("assembly (s)", format!("{t_asm:.2}")),
        ("symbolic (s)", format!("{:.2}", s.t_symbolic)),
        (
            "factorizations (s)",
            format!("{:.2} ({} ×)", s.t_factor, s.factorizations),
        ),
        ("solves (s)", format!("{:.2} ({} columns)", s.t_solve, s.solves)),
        ("orthogonalization (s)", format!("{:.2}", s.t_orth)),
        ("Rayleigh–Ritz + residuals (s)", format!("{:.2}", s.t_ritz)),
        ("real_modes total (s)", format!("{:.2}", s.t_total)),
        ("end to end (s)", format!("{:.2}", t0.elapsed().as_secs_f64())),
        ("slices / restarts", format!("{} / {}", s.slices, s.restarts)),
        ("modes found", format!("{}", modes.omega2.len())),
        ("Sturm count", format!("{}", modes.sturm_count)),
        ("max residual", format!("{worst:.2e}")),
    ];
    eprintln!("\n| quantity | value |\n|---|---|");
    for (a, b) in &rows {
        eprintln!("| {a} | {b} |");
    }
    assert_eq!(modes.omega2.len(), modes.sturm_count);
    assert!(worst <= opts.tol);
}
