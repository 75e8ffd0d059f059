//! Benchmark of contact updates on a saved reduced model: the frictionless base at the nominal
//! track, then the eigenvalues at μ = 0.1, 0.3, 0.5, 0.3, 0.31 from it, `REPEATS` times (default
//! 2). Prints the base's time and a table of the updates (ms, poles that move, groups, sweeps).
//! Run: `cargo run --release -p wheelrail-solver --example contact_update_timing -- FILE.wrm [REPEATS]`
//! (`FILE.wrm` from `wheelrail reduce`).

use std::time::Instant;
use wheelrail_solver::model::Parameters;
use wheelrail_solver::reduced::ReducedModel;

fn main() {
    let mut args = std::env::args().skip(1);
    let Some(path) = args.next() else {
        eprintln!("usage: contact_update_timing FILE.wrm [REPEATS]");
        std::process::exit(2);
    };
    let repeats: usize = match args.next().map(|s| s.parse()) {
        None => 2,
        Some(Ok(n)) => n,
        Some(Err(_)) => {
            eprintln!("REPEATS must be a whole number");
            std::process::exit(2);
        }
    };
    let model = match ReducedModel::load(std::path::Path::new(&path)) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("{path}: {e}");
            std::process::exit(2);
        }
    };
    let clock = Instant::now();
    let base = match model.contact_base(&model.nominal) {
        Ok(b) => b,
        Err(e) => {
            eprintln!("base: {e}");
            std::process::exit(1);
        }
    };
    println!(
        "{} coordinates, {} poles: base {:.2} s",
        model.size(),
        base.poles(),
        clock.elapsed().as_secs_f64()
    );
    println!(
        "{:>6} {:>10} {:>7} {:>7} {:>8} {:>7}",
        "mu", "update ms", "moving", "groups", "largest", "sweeps"
    );
    for _ in 0..repeats {
        for mu in [0.1, 0.3, 0.5, 0.3, 0.31] {
            let point = Parameters {
                mu,
                ..model.nominal.clone()
            };
            let clock = Instant::now();
            match base.eigenvalues(&model, &point) {
                Ok((_, stats)) => println!(
                    "{mu:>6} {:>10.1} {:>7} {:>7} {:>8} {:>7}",
                    1e3 * clock.elapsed().as_secs_f64(),
                    stats.active,
                    stats.clusters,
                    stats.largest_cluster,
                    stats.sweeps
                ),
                Err(e) => println!("{mu:>6} refused: {e}"),
            }
        }
    }
}
