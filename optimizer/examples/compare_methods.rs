//! The default fastener problem (K_RV, K_RL, C_RV, C_RL; μ ∈ {0.3, 0.4, 0.5, 0.6}) on the 6-DOF
//! friction toy: the SQP against Nelder–Mead and a grid, evaluations and best objective of each.
//!
//! `cargo run -p wheelrail --release --example compare_methods [grid points per axis]`

use wheelrail::optimize::{
    grid_search, minimize_nelder_mead, minimize_sqp, NelderMeadOptions, OptimizationResult, Problem,
    SqpOptions,
};
use wheelrail::toys::friction_toy;

fn main() {
    let per_axis: usize = std::env::args().nth(1).and_then(|s| s.parse().ok()).unwrap_or(9);
    let mut problem = Problem::default_fastener();
    // the toy always slides: drop the `sliding` override it does not know
    for s in &mut problem.scenarios {
        s.overrides.retain(|(n, _)| n != "sliding");
    }
    let model = friction_toy();
    let row = |r: &OptimizationResult| {
        let p: Vec<String> = problem
            .design_names()
            .iter()
            .map(|n| format!("{n}={:.3e}", r.optimum.parameters[n]))
            .collect();
        println!(
            "{:<12} {:>8} {:>11.6} {:>11.6}  {}",
            r.method,
            r.evaluations,
            r.initial.objective,
            r.optimum.objective,
            p.join(" ")
        );
    };
    println!(
        "{:<12} {:>8} {:>11} {:>11}  optimum",
        "method", "evals", "initial", "best"
    );
    let sqp = minimize_sqp(&model, &problem, &[], &SqpOptions::default()).expect("sqp");
    row(&sqp);
    if std::env::var("SHOW_HISTORY").is_ok() {
        eprintln!("{:?}", sqp.history);
    }
    let nm = minimize_nelder_mead(&model, &problem, &[], &NelderMeadOptions::default()).expect("nelder-mead");
    row(&nm);
    let grid = grid_search(&model, &problem, &[], per_axis, 10.0).expect("grid");
    row(&grid);
    println!(
        "sqp: {} iterations, {}; objective = max over scenarios of -min zeta",
        sqp.iterations, sqp.stop_reason
    );
}
