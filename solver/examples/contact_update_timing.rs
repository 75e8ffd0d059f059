//! Benchmark of contact updates on a saved reduced model: the frictionless base at the nominal
//! track, then the eigenvalues at μ = 0.1, 0.3, 0.5, 0.3, 0.31 and at μ = 0.3 with the wheel load
//! 0.5 % up from it, `REPEATS` times (default 2): the first round with the sums over all poles,
//! the later ones with the local expansions, compared with the first. Prints the base's time and
//! a table of the updates (ms, poles that move, groups, sweeps, evaluations of the secular
//! function by expansion and by full sums, the largest relative change of an eigenvalue), then
//! the time of the band's modes with their vectors at μ = 0.3, from the update and dense.
//! Run: `cargo run --release -p wheelrail-solver --example contact_update_timing -- FILE.wrm [REPEATS]`
//! (`FILE.wrm` from `wheelrail reduce`).

use faer::c64;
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
        "{:>6} {:>6} {:>10} {:>7} {:>7} {:>8} {:>7} {:>7} {:>7} {:>9}",
        "mu", "load", "update ms", "moving", "groups", "largest", "sweeps", "local", "full", "max dλ/λ"
    );
    // The points: μ alone, then μ with the wheel load 0.5 % up (a change of k_H too).
    let points: Vec<Parameters> = [
        (0.1, 1.0),
        (0.3, 1.0),
        (0.5, 1.0),
        (0.3, 1.0),
        (0.31, 1.0),
        (0.3, 1.005),
    ]
    .iter()
    .map(|&(mu, load)| Parameters {
        mu,
        wheel_load: load * model.nominal.wheel_load,
        ..model.nominal.clone()
    })
    .collect();
    // The first round without the local expansions; later rounds with them, compared with it.
    let plain = base.without_expansions();
    let mut reference: Vec<Option<Vec<c64>>> = vec![None; points.len()];
    for repeat in 0..repeats {
        let base = if repeat == 0 { &plain } else { &base };
        if repeat == 1 {
            let clock = Instant::now();
            plain.without_expansions().expand();
            println!(
                "local expansions (part of the base) {:.2} s",
                clock.elapsed().as_secs_f64()
            );
        }
        for (k, point) in points.iter().enumerate() {
            let clock = Instant::now();
            let load = point.wheel_load / model.nominal.wheel_load;
            match base.eigenvalues(&model, point) {
                Ok((mut values, stats)) => {
                    let ms = 1e3 * clock.elapsed().as_secs_f64();
                    values.sort_by(|p, q| p.im.total_cmp(&q.im).then(p.re.total_cmp(&q.re)));
                    let change = match &reference[k] {
                        Some(r) => format!("{:.1e}", largest_difference(r, &values)),
                        None => "-".into(),
                    };
                    if reference[k].is_none() {
                        reference[k] = Some(values);
                    }
                    println!(
                        "{:>6} {load:>6} {ms:>10.1} {:>7} {:>7} {:>8} {:>7} {:>7} {:>7} {change:>9}",
                        point.mu,
                        stats.active,
                        stats.clusters,
                        stats.largest_cluster,
                        stats.sweeps,
                        stats.local_rows,
                        stats.full_rows
                    );
                }
                Err(e) => println!("{:>6} {load:>6} refused: {e}", point.mu),
            }
        }
    }
    time_modes(&model, &base, &points[1]);
}

/// The band's modes with their vectors at `point`: from the update and from the dense solve.
fn time_modes(
    model: &ReducedModel,
    base: &wheelrail_solver::reduced::contact_update::ContactBase,
    point: &Parameters,
) {
    let clock = Instant::now();
    let modes = base.band_modes(model, point);
    let t_update = clock.elapsed().as_secs_f64();
    let clock = Instant::now();
    let dense = model.evaluate_detailed(point, &[]);
    let t_dense = clock.elapsed().as_secs_f64();
    match (modes, dense) {
        (Ok(m), Ok(d)) => println!(
            "band modes with vectors at mu {}: update {:.2} s ({} modes), dense {:.2} s ({} modes)",
            point.mu,
            t_update,
            m.len(),
            t_dense,
            d.len()
        ),
        (m, d) => println!("band modes: update {:?}, dense {:?}", m.err(), d.err()),
    }
}

/// Largest |s − t|/|t| between two spectra sorted alike.
fn largest_difference(reference: &[c64], values: &[c64]) -> f64 {
    if reference.len() != values.len() {
        return f64::INFINITY;
    }
    reference
        .iter()
        .zip(values)
        .map(|(t, s)| (s - t).norm() / t.norm().max(1.0))
        .fold(0.0, f64::max)
}
