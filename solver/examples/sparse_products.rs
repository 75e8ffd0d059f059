//! Benchmark of the sparse × dense products of the default model: faer's
//! `sparse_dense_matmul` against `modal::tall::sparse_mul` (panels of eight columns), for M, K
//! and C with 8 columns (a Lanczos block) and 64 columns (a chunk of the complex modes'
//! residuals). Prints a table (best of three runs, ms).
//! Run: `cargo run --release -p wheelrail-solver --example sparse_products`

use faer::sparse::linalg::matmul::sparse_dense_matmul;
use faer::{Accum, Mat, Par};
use std::time::Instant;
use wheelrail_solver::analysis::coefficients::matrices_at;
use wheelrail_solver::modal::tall::sparse_mul;

fn best_ms(mut f: impl FnMut()) -> f64 {
    (0..3)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e3
        })
        .fold(f64::INFINITY, f64::min)
}

fn main() {
    let model = wheelrail_solver::model::Model::default();
    let system = match wheelrail_solver::assembly::build_system(&model.params, &|_| {}) {
        Ok(s) => s,
        Err(e) => return eprintln!("default model: {e}"),
    };
    let (k, c, _) = match matrices_at(&system, &model.params) {
        Ok(m) => m,
        Err(e) => return eprintln!("default model: {e}"),
    };
    let n = system.dofs();
    println!("default model, {n} DOF; best of 3 runs (ms)");
    println!("| matrix | nnz | columns | faer, 1 thread | panels, 1 thread | panels, 2 threads |");
    println!("|---|---|---|---|---|---|");
    for w in [8, 64] {
        let x = Mat::<f64>::from_fn(n, w, |i, j| ((i * 3 + j * 5) % 17) as f64 - 8.0);
        for (name, a) in [("M", &system.mass), ("K", &k), ("C", &c)] {
            let faer = best_ms(|| {
                let mut y = Mat::<f64>::zeros(n, w);
                sparse_dense_matmul(y.as_mut(), Accum::Replace, a.as_ref(), x.as_ref(), 1.0, Par::Seq);
                std::hint::black_box(&y);
            });
            let one = best_ms(|| {
                std::hint::black_box(sparse_mul(a, x.as_ref(), Par::Seq));
            });
            let two = best_ms(|| {
                std::hint::black_box(sparse_mul(a, x.as_ref(), Par::rayon(2)));
            });
            let nnz = a.compute_nnz();
            println!("| {name} | {nnz} | {w} | {faer:.1} | {one:.1} | {two:.1} |");
        }
    }
}
