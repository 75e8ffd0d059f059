//! Contact updates (`ContactBase`): the eigenvalues after a change of μ, `sliding` or
//! `wheel_load` from one base decomposition. On the 2-DOF mode-coupling oscillator against its
//! analytic eigenvalues, below and above the flutter threshold μ = 0.2 and at it; on the short
//! track (slow suite) against the dense solve of `band_eigenvalues`: the same number of modes, each
//! within 1e-5 relative and its ζ within 1 % of the reduced model's accuracy target
//! max(5e-4, 5 % of ζ). Prints the time per point:
//! `cargo test --release -p wheelrail-solver --test reduced_contact_update -- --ignored --nocapture`
mod common;

use faer::c64;
use std::time::Instant;
use wheelrail_solver::analysis::reduce::{reduced_model, DEFAULT_PARTICIPATION_TOL};
use wheelrail_solver::analysis::{analyze_model, AnalysisOptions};
use wheelrail_solver::model::{Model, Parameters};
use wheelrail_solver::reduced::contact_update::{ContactBase, ContactCache};
use wheelrail_solver::reduced::ReducedModel;
use wheelrail_solver::stability::{QepEigen, Sensitivity};

/// Largest relative distance from each of `a` to the nearest of `b`, and from each of `b` to `a`.
fn mismatch(a: &[c64], b: &[c64]) -> f64 {
    let one_way = |x: &[c64], y: &[c64]| {
        x.iter()
            .map(|p| {
                y.iter()
                    .map(|q| (p - q).norm() / p.norm())
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max)
    };
    one_way(a, b).max(one_way(b, a))
}

/// Largest error of the effective damping ratios of `a` against the nearest of `reference`, as a
/// share of the reduced model's accuracy target max(5e-4, 5 % of ζ).
fn zeta_budget(a: &[c64], reference: &[c64]) -> f64 {
    let zeta = |l: &c64| -2.0 * l.re / l.im.abs();
    reference
        .iter()
        .map(|q| {
            let near = a
                .iter()
                .min_by(|x, y| (*x - q).norm().total_cmp(&(*y - q).norm()))
                .expect("values");
            (zeta(near) - zeta(q)).abs() / (5e-4f64).max(0.05 * zeta(q).abs())
        })
        .fold(0.0, f64::max)
}

/// Largest relative residual $\|(s^2M + sC + K)x\| / ((|s|^2\|M\| + |s|\|C\| + \|K\|)\|x\|)$ of
/// the eigenpairs `modes` in the reduced problem at `point`.
fn largest_residual(model: &ReducedModel, point: &Parameters, modes: &[QepEigen]) -> f64 {
    let pm = model.point_matrices(point).expect("point matrices");
    let (m, c, k) = (&model.mass, &pm.c, &pm.k);
    let n = m.nrows();
    modes
        .iter()
        .map(|e| {
            let s = e.lambda;
            let r: f64 = (0..n)
                .map(|i| {
                    (0..n)
                        .map(|j| (s * s * m[(i, j)] + s * c[(i, j)] + k[(i, j)]) * e.x[j])
                        .sum::<c64>()
                        .norm_sqr()
                })
                .sum::<f64>()
                .sqrt();
            let scale = s.norm_sqr() * m.norm_l2() + s.norm() * c.norm_l2() + k.norm_l2();
            r / (scale * e.x.norm_l2())
        })
        .fold(0.0, f64::max)
}

/// The largest residual of the dense solve's band modes at `point` (right vectors, as sweeps
/// take them), for comparison.
fn dense_residual(model: &ReducedModel, point: &Parameters) -> f64 {
    let modes: Vec<QepEigen> = model
        .evaluate_detailed(point, &[])
        .expect("dense modes")
        .into_iter()
        .map(|d| d.eigen)
        .collect();
    largest_residual(model, point, &modes)
}

/// The largest residual of the update's band modes at `point` (see [`largest_residual`]), and
/// their eigenvalues.
fn mode_residuals(model: &ReducedModel, base: &ContactBase, point: &Parameters) -> (f64, Vec<c64>) {
    let modes = base.band_modes(model, point).expect("update modes");
    (
        largest_residual(model, point, &modes),
        modes.iter().map(|e| e.lambda).collect(),
    )
}

/// Smallest MAC between the update's and the dense solve's vector of each mode of the band whose
/// eigenvalue is separated from the others (by 1e-3 relative; nearly repeated modes have no
/// unique vectors).
fn mac_against_dense(model: &ReducedModel, base: &ContactBase, point: &Parameters) -> f64 {
    let modes = base.band_modes(model, point).expect("update modes");
    let dense = model.evaluate_detailed(point, &[]).expect("dense modes");
    let lambdas: Vec<c64> = dense.iter().map(|d| d.eigen.lambda).collect();
    dense
        .iter()
        .filter(|d| {
            let l = d.eigen.lambda;
            lambdas
                .iter()
                .filter(|&&o| o != l)
                .all(|o| (o - l).norm() > 1e-3 * l.norm())
        })
        .map(|d| {
            let u = modes
                .iter()
                .min_by(|p, q| {
                    (p.lambda - d.eigen.lambda)
                        .norm()
                        .total_cmp(&(q.lambda - d.eigen.lambda).norm())
                })
                .expect("modes");
            let dot: c64 = (0..u.x.nrows()).map(|i| u.x[i].conj() * d.eigen.x[i]).sum();
            dot.norm_sqr() / (u.x.squared_norm_l2() * d.eigen.x.squared_norm_l2())
        })
        .fold(1.0, f64::min)
}

#[test]
fn oscillator_eigenvalues_follow_the_analytic_flutter() {
    let model = common::oscillator();
    let base = model.contact_base(&common::at_mu(0.0)).expect("base");
    for mu in [0.05, 0.1, 0.19, 0.2, 0.21, 0.3, 0.5, 0.8] {
        let values = base
            .band_eigenvalues(&model, &common::at_mu(mu))
            .unwrap_or_else(|e| panic!("mu = {mu}: {e}"));
        let exact = common::analytic(mu);
        let err = mismatch(&values, &exact);
        // At μ = 0.2 the two eigenvalues coincide (a defective pair): each moves as √ of the error.
        let tol = if mu == 0.2 { 1e-6 } else { 1e-11 };
        assert!(err < tol, "mu = {mu}: {values:?} vs analytic {exact:?} ({err:e})");
        let dense = model.band_eigenvalues(&common::at_mu(mu)).expect("dense");
        assert!(
            mismatch(&values, &dense) < tol,
            "mu = {mu}: {values:?} vs dense {dense:?}"
        );
        // The modes' vectors, away from the defective pair at the threshold.
        if mu != 0.2 {
            let (residual, lambdas) = mode_residuals(&model, &base, &common::at_mu(mu));
            assert!(mismatch(&lambdas, &exact) < tol, "mu = {mu}: modes {lambdas:?}");
            assert!(residual < 1e-12, "mu = {mu}: eigenvector residual {residual:e}");
        }
    }
}

/// dλ/dp of the update's modes at `point` for `name`, by mode, each nearest its dense mode.
fn update_derivatives(
    model: &ReducedModel,
    base: &ContactBase,
    point: &Parameters,
    name: &str,
) -> Vec<(c64, Option<c64>)> {
    base.band_modes_with_derivatives(model, point, &[name])
        .expect("update derivatives")
        .into_iter()
        .map(|d| {
            let derivative = match &d.sensitivities[0].1 {
                Some(Sensitivity::Simple { dlambda, .. }) => Some(*dlambda),
                _ => None,
            };
            (d.eigen.lambda, derivative)
        })
        .collect()
}

#[test]
fn oscillator_update_derivatives_match_finite_differences_and_the_dense_sensitivities() {
    let model = common::oscillator();
    let base = model.contact_base(&common::at_mu(0.0)).expect("base");
    let nominal = Parameters::default();
    for (mu, load) in [(0.0, 1.0), (0.1, 1.0), (0.3, 1.0), (0.3, 1.3), (0.6, 0.7)] {
        let at = |mu: f64, load: f64| Parameters {
            mu,
            wheel_load: load * nominal.wheel_load,
            ..nominal.clone()
        };
        let p = at(mu, load);
        for name in ["mu", "wheel_load"] {
            let got = update_derivatives(&model, &base, &p, name);
            let dense = model.evaluate_detailed(&p, &[name]).expect("dense");
            // Central differences of the update's eigenvalues (steps of 1e-4 μ and 1e-4 of the load).
            let h = if name == "mu" { 1e-4 } else { 1e-4 * p.wheel_load };
            let shifted = |sign: f64| {
                let q = if name == "mu" {
                    at(mu + sign * h, load)
                } else {
                    at(mu, load + sign * 1e-4 * load)
                };
                base.band_eigenvalues(&model, &q).expect("shifted")
            };
            // At μ = 0 (the base itself) a forward difference, to first order in h.
            let forward = name == "mu" && mu < h;
            let (plus, minus) = (shifted(1.0), if forward { shifted(0.0) } else { shifted(-1.0) });
            let (width, tol) = if forward { (h, 1e-3) } else { (2.0 * h, 1e-5) };
            for (lambda, derivative) in &got {
                let derivative =
                    derivative.unwrap_or_else(|| panic!("mu {mu} load ×{load} {name}: flagged at {lambda}"));
                let nearest = |v: &[c64]| {
                    *v.iter()
                        .min_by(|a, b| (*a - lambda).norm().total_cmp(&(*b - lambda).norm()))
                        .expect("values")
                };
                let fd = (nearest(&plus) - nearest(&minus)) / width;
                let reference = dense
                    .iter()
                    .min_by(|a, b| {
                        (a.eigen.lambda - lambda)
                            .norm()
                            .total_cmp(&(b.eigen.lambda - lambda).norm())
                    })
                    .and_then(|d| match &d.sensitivities[0].1 {
                        Some(Sensitivity::Simple { dlambda, .. }) => Some(*dlambda),
                        _ => None,
                    })
                    .expect("dense sensitivity");
                let scale = reference.norm().max(1e-12 * lambda.norm() / h);
                assert!(
                    (derivative - fd).norm() <= tol * scale,
                    "mu {mu} load ×{load} d/d{name} at {lambda}: {derivative} vs central difference {fd}"
                );
                assert!(
                    (derivative - reference).norm() <= 1e-8 * scale,
                    "mu {mu} load ×{load} d/d{name} at {lambda}: {derivative} vs dense {reference}"
                );
            }
        }
    }
    // At the flutter threshold the two modes coalesce: the derivative is flagged.
    let flagged = update_derivatives(&model, &base, &common::at_mu(0.2), "mu");
    assert!(
        flagged.iter().all(|(_, d)| d.is_none()),
        "at the coalescence: {flagged:?}"
    );
}

#[test]
fn oscillator_wheel_load_and_sliding_changes_match_the_dense_solve() {
    let model = common::oscillator();
    let base = model
        .contact_base(&common::at_mu(0.3))
        .expect("base at any μ is taken at μ = 0");
    let nominal = Parameters::default();
    for (mu, sliding, load) in [(0.3, 1.0, 1.4), (0.6, 1.0, 0.6), (0.6, 0.0, 1.2), (0.0, 1.0, 1.0)] {
        let p = Parameters {
            mu,
            sliding,
            wheel_load: load * nominal.wheel_load,
            ..nominal.clone()
        };
        let values = base.band_eigenvalues(&model, &p).expect("update");
        let dense = model.band_eigenvalues(&p).expect("dense");
        let err = mismatch(&values, &dense);
        assert!(
            err < 1e-11,
            "mu {mu} sliding {sliding} load ×{load}: {values:?} vs {dense:?}"
        );
    }
    let mut other = common::at_mu(0.3);
    other.K_RV *= 2.0;
    assert!(!base.covers(&other));
    assert!(
        base.band_eigenvalues(&model, &other).is_err(),
        "a track change is refused"
    );
}

/// The largest relative difference, over 50 steps of 0.1 ms under a constant irregularity, of the
/// update's modal form from its Taylor series, from a state with every generalized coordinate
/// excited; and the form's number of roots.
fn modal_form_against_series(model: &ReducedModel, base: &ContactBase, p: &Parameters) -> (f64, usize) {
    let (h, r) = (1e-4, [1e-6, -2e-6, 5e-7, 0.0]);
    let dynamics = base.dynamics(model, p, None).expect("dynamics");
    let mut form = base.modal_form(model, p, &dynamics, h).expect("modal form");
    let n = model.size();
    let x: Vec<f64> = (0..2 * n)
        .map(|i| {
            if i < n {
                1e-7 * (i as f64 * 0.7).sin()
            } else {
                1e-4 * (i as f64 * 1.3).cos()
            }
        })
        .collect();
    let mut eta = base.coordinates(model, &x).expect("coordinates");
    dynamics.project(&mut eta);
    let mut zeta = form.coordinates(&eta);
    let mut worst = 0.0f64;
    for _ in 0..50 {
        assert!(dynamics.step(&mut eta, &r, h, true).expect("series step"));
        assert!(form.step(&mut zeta, &r, h));
        let by_form = form.base_coordinates(&zeta);
        let size = eta.iter().map(|e| e.norm_sqr()).sum::<f64>().sqrt();
        let error = eta
            .iter()
            .zip(&by_form)
            .map(|(a, b)| (a - b).norm_sqr())
            .sum::<f64>()
            .sqrt();
        worst = worst.max(error / size);
    }
    (worst, form.roots())
}

/// The short track with lateral sliding (the slow suite's reduced model).
fn short_track() -> ReducedModel {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../examples/short_track.toml");
    let mut model = Model::from_file(&path).expect("model file");
    model.set("sliding_angle_deg", 90.0).unwrap();
    let quiet = |_: &str| {};
    let opts = AnalysisOptions {
        sensitivities: Vec::new(),
        progress: &quiet,
    };
    let nominal = analyze_model(&model, &opts).expect("nominal analysis");
    reduced_model(&nominal, DEFAULT_PARTICIPATION_TOL).expect("reduced model")
}

#[test]
#[ignore = "slow: builds the short-track reduced model (release mode)"]
fn short_track_updates_reproduce_the_dense_band_eigenvalues() {
    let model = short_track();
    let mut tracks = vec![model.nominal.clone()];
    let mut stiff = model.nominal.clone();
    (stiff.K_RV, stiff.K_RL, stiff.C_RV, stiff.C_RL) = (
        stiff.K_RV * 5.0,
        stiff.K_RL * 0.3,
        stiff.C_RV * 20.0,
        stiff.C_RL * 3.0,
    );
    tracks.push(stiff);
    println!(
        "{:>5} {:>5} {:>5} {:>6} {:>8} {:>8} {:>7} {:>7} {:>7} {:>9} {:>9} {:>9}",
        "track",
        "mu",
        "load",
        "modes",
        "active",
        "largest",
        "sweeps",
        "local",
        "full",
        "update ms",
        "dense ms",
        "mismatch"
    );
    for (t, track) in tracks.iter().enumerate() {
        let mut frictionless = track.clone();
        frictionless.mu = 0.0;
        let clock = Instant::now();
        let base = model.contact_base(&frictionless).expect("base");
        println!(
            "track {t}: base {:.0} ms, {} poles",
            1e3 * clock.elapsed().as_secs_f64(),
            base.poles()
        );
        // Moderate changes of μ from the frictionless base must be solved.
        for (mu, load) in [(0.0, 1.0), (0.1, 1.0), (0.3, 1.0), (0.3, 1.05)] {
            let mut p = track.clone();
            p.mu = mu;
            p.wheel_load *= load;
            let clock = Instant::now();
            let (all, stats) = base
                .eigenvalues(&model, &p)
                .unwrap_or_else(|e| panic!("track {t} mu {mu} load ×{load}: {e}"));
            let t_update = clock.elapsed().as_secs_f64();
            let clock = Instant::now();
            let dense = model.band_eigenvalues(&p).expect("dense");
            let t_dense = clock.elapsed().as_secs_f64();
            assert_eq!(all.len(), base.poles());
            let values = base.band_eigenvalues(&model, &p).expect("update");
            assert_eq!(values.len(), dense.len(), "track {t} mu {mu}: mode count");
            let err = mismatch(&values, &dense);
            let (residual, lambdas) = mode_residuals(&model, &base, &p);
            let worst_mac = mac_against_dense(&model, &base, &p);
            let dense_residual = dense_residual(&model, &p);
            println!(
                "{t:>5} {mu:>5.2} {load:>5.2} {:>6} {:>8} {:>8} {:>7} {:>7} {:>7} {:>9.1} {:>9.1} {err:>9.1e}",
                values.len(),
                stats.active,
                stats.largest_cluster,
                stats.sweeps,
                stats.local_rows,
                stats.full_rows,
                1e3 * t_update,
                1e3 * t_dense
            );
            println!(
                "      vectors: largest residual {residual:.1e} (dense solve {dense_residual:.1e}), smallest MAC with the dense solve's {worst_mac:.6}"
            );
            // The modes' vectors: eigenpairs of the reduced problem, and the dense solve's
            // vectors wherever a mode is separated from the others.
            assert!(
                mismatch(&lambdas, &values) < 1e-14,
                "track {t} mu {mu}: modes vs eigenvalues"
            );
            assert!(
                residual < 1e-10f64.max(10.0 * dense_residual),
                "track {t} mu {mu} load ×{load}: eigenvector residual {residual:e} (dense {dense_residual:e})"
            );
            assert!(
                worst_mac > 0.999,
                "track {t} mu {mu} load ×{load}: MAC {worst_mac}"
            );
            // The FMU's modal form of the update steps as its Taylor series does.
            let (form_error, roots) = modal_form_against_series(&model, &base, &p);
            println!("      modal form: {roots} roots, 50 steps within {form_error:.1e} of the series");
            assert!(
                form_error < 1e-8,
                "track {t} mu {mu} load ×{load}: the modal form differs from the series by {form_error:e}"
            );
            // dλ/dμ from the update against the dense sensitivities, where both are trusted.
            if mu == 0.3 && load == 1.0 {
                let got = update_derivatives(&model, &base, &p, "mu");
                let dense = model.evaluate_detailed(&p, &["mu"]).expect("dense");
                let mut compared = 0;
                for d in &dense {
                    let Some(Sensitivity::Simple { dlambda, .. }) = &d.sensitivities[0].1 else {
                        continue;
                    };
                    let (lambda, mine) = got
                        .iter()
                        .min_by(|a, b| {
                            (a.0 - d.eigen.lambda)
                                .norm()
                                .total_cmp(&(b.0 - d.eigen.lambda).norm())
                        })
                        .expect("modes");
                    let Some(mine) = mine else { continue };
                    let scale = dlambda.norm().max(1e-9 * lambda.norm());
                    assert!(
                        (mine - dlambda).norm() <= 1e-5 * scale,
                        "track {t}: dλ/dμ at {lambda}: {mine} vs dense {dlambda}"
                    );
                    compared += 1;
                }
                println!(
                    "      dλ/dμ: {compared} of {} modes agree with the dense sensitivities",
                    dense.len()
                );
                assert!(
                    compared > dense.len() / 2,
                    "track {t}: only {compared} derivatives compared"
                );
            }
            // The base's local expansions serve most evaluations of the secular function.
            assert!(
                stats.local_rows >= stats.full_rows,
                "track {t} mu {mu} load ×{load}: {} evaluations by expansion, {} by full sums",
                stats.local_rows,
                stats.full_rows
            );
            let budget = zeta_budget(&values, &dense);
            assert!(
                err < 1e-5 && budget < 0.01,
                "track {t} mu {mu} load ×{load}: eigenvalues differ by {err:e} ({budget:e} of the ζ target)"
            );
        }
    }
}

/// A sweep of μ and of the wheel load at two tracks through a [`ContactCache`]: every point the
/// dense solve's eigenvalues as above, whether updated or solved in full.
#[test]
#[ignore = "slow: builds the short-track reduced model (release mode)"]
fn short_track_sweeps_through_the_cache_match_the_dense_solve() {
    let model = short_track();
    let cache = ContactCache::new();
    let (mut t_cache, mut t_dense, mut worst) = (0.0, 0.0, 0.0f64);
    let mut points = Vec::new();
    for k in [1.0, 4.0] {
        for step in 0..=16 {
            let mut p = model.nominal.clone();
            p.K_RV *= k;
            p.mu = 0.05 * step as f64;
            points.push(p.clone());
            if step % 4 == 2 {
                p.wheel_load *= 1.2;
                points.push(p);
            }
        }
    }
    for p in &points {
        let clock = Instant::now();
        let values = cache.band_eigenvalues(&model, p).expect("cache");
        t_cache += clock.elapsed().as_secs_f64();
        let clock = Instant::now();
        let dense = model.band_eigenvalues(p).expect("dense");
        t_dense += clock.elapsed().as_secs_f64();
        assert_eq!(values.len(), dense.len(), "mu {}: mode count", p.mu);
        let err = mismatch(&values, &dense);
        let budget = zeta_budget(&values, &dense);
        assert!(
            err < 1e-5 && budget < 0.01,
            "mu {} load {}: eigenvalues differ by {err:e} ({budget:e} of the ζ target)",
            p.mu,
            p.wheel_load
        );
        worst = worst.max(err);
    }
    let c = cache.counts();
    println!(
        "{} points: cache {:.2} s ({} updates from {} bases, {} solved in full of which {} after a refused update), dense {:.2} s; largest mismatch {worst:.1e}",
        points.len(),
        t_cache,
        c.updates,
        c.bases,
        c.full,
        c.refused,
        t_dense
    );
    assert_eq!(c.updates + c.full, points.len());
    assert!(c.updates > points.len() / 2, "most points are updates: {c:?}");
}

/// The default model's reduced model: from `WR_REDUCED=FILE` (from `wheelrail reduce`), or built
/// (about three minutes).
fn default_reduced_model() -> ReducedModel {
    match std::env::var("WR_REDUCED") {
        Ok(path) => ReducedModel::load(std::path::Path::new(&path)).expect("reduced model file"),
        Err(_) => {
            let quiet = |_: &str| {};
            let opts = AnalysisOptions {
                sensitivities: Vec::new(),
                progress: &quiet,
            };
            let nominal = analyze_model(&Model::default(), &opts).expect("nominal analysis");
            reduced_model(&nominal, DEFAULT_PARTICIPATION_TOL).expect("reduced model")
        }
    }
}

/// The band's modes with vectors from updates on the default model against the dense solve's
/// (run by name): residuals no worse than the dense solve's, and the dense vectors of separated
/// modes reproduced.
/// `cargo test --release -p wheelrail-solver --test reduced_contact_update default_model_update_modes -- --ignored --nocapture`
#[test]
#[ignore = "benchmark: the default model (minutes)"]
fn default_model_update_modes() {
    let model = default_reduced_model();
    let base = model.contact_base(&model.nominal).expect("base");
    for mu in [0.3, 0.6] {
        let p = Parameters {
            mu,
            ..model.nominal.clone()
        };
        let clock = Instant::now();
        let (residual, lambdas) = mode_residuals(&model, &base, &p);
        let t_update = clock.elapsed().as_secs_f64();
        let dense_residual = dense_residual(&model, &p);
        let worst_mac = mac_against_dense(&model, &base, &p);
        println!(
            "mu {mu}: {} modes, largest residual {residual:.1e} (dense {dense_residual:.1e}), smallest MAC {worst_mac:.6} ({t_update:.1} s with the residuals)",
            lambdas.len()
        );
        assert!(
            residual < 1e-10f64.max(10.0 * dense_residual),
            "mu {mu}: residual {residual:e}"
        );
        assert!(worst_mac > 0.999, "mu {mu}: MAC {worst_mac}");
    }
}

/// Benchmark on the default model (run by name; a table for the README): a μ sweep at the
/// nominal track and a μ × K_RV grid through a [`ContactCache`] against the dense eigenvalues-only
/// solve of every point. `WR_REDUCED=FILE` (from `wheelrail reduce`) skips building the reduced
/// model (about three minutes).
/// `cargo test --release -p wheelrail-solver --test reduced_contact_update default_model_contact_updates -- --ignored --nocapture`
#[test]
#[ignore = "benchmark: the default model (minutes)"]
fn default_model_contact_updates() {
    let model = default_reduced_model();
    println!(
        "reduced model: {} coordinates, band {:?} Hz",
        model.size(),
        model.band_hz
    );
    println!(
        "{:>26} {:>6} {:>8} {:>8} {:>7} {:>9} {:>5} {:>7} {:>4} {:>7} {:>8} {:>9}",
        "study",
        "points",
        "cache s",
        "dense s",
        "updates",
        "update ms",
        "bases",
        "base s",
        "full",
        "refused",
        "max |dl|",
        "dz/budget"
    );
    let sweep: Vec<Parameters> = (0..=40)
        .map(|k| Parameters {
            mu: 0.02 * k as f64,
            ..model.nominal.clone()
        })
        .collect();
    let grid: Vec<Parameters> = [0.2, 0.5, 1.0, 2.0, 5.0]
        .iter()
        .flat_map(|&f| {
            let nominal = model.nominal.clone();
            (0..=8).map(move |k| Parameters {
                mu: 0.1 * k as f64,
                K_RV: nominal.K_RV * f,
                ..nominal.clone()
            })
        })
        .collect();
    for (name, points) in [
        ("mu sweep 0-0.8, 41 steps", &sweep),
        ("mu x K_RV grid 9 x 5", &grid),
    ] {
        let cache = ContactCache::new();
        let (mut t_cache, mut t_dense, mut worst, mut budget) = (0.0, 0.0, 0.0f64, 0.0f64);
        let (mut t_updates, mut t_bases) = (0.0, 0.0);
        for p in points.iter() {
            let before = cache.counts();
            let clock = Instant::now();
            let values = cache.band_eigenvalues(&model, p).expect("cache");
            let t = clock.elapsed().as_secs_f64();
            t_cache += t;
            let after = cache.counts();
            if after.bases > before.bases {
                t_bases += t;
            } else if after.updates > before.updates {
                t_updates += t;
            }
            let clock = Instant::now();
            let dense = model.band_eigenvalues(p).expect("dense");
            t_dense += clock.elapsed().as_secs_f64();
            assert_eq!(values.len(), dense.len(), "mu {}: mode count", p.mu);
            worst = worst.max(mismatch(&values, &dense));
            budget = budget.max(zeta_budget(&values, &dense));
        }
        let c = cache.counts();
        println!(
            "{name:>26} {:>6} {t_cache:>8.2} {t_dense:>8.2} {:>7} {:>9.1} {:>5} {:>7.2} {:>4} {:>7} {worst:>8.1e} {budget:>9.1e}",
            points.len(),
            c.updates,
            1e3 * t_updates / (c.updates - c.bases).max(1) as f64,
            c.bases,
            t_bases / c.bases.max(1) as f64,
            c.full,
            c.refused
        );
        assert!(
            worst < 1e-5 && budget < 0.01,
            "{name}: eigenvalues differ by {worst:e} ({budget:e} of the ζ target)"
        );
    }
}

/// A first sighting of a track is solved in full, unless the caller announced that more points
/// of that track follow: then its base is built at once and every point is an update.
#[test]
fn announced_points_of_one_track_start_with_a_base() {
    let model = common::oscillator();
    let plain = ContactCache::new();
    for mu in [0.1, 0.3] {
        plain
            .band_eigenvalues(&model, &common::at_mu(mu))
            .expect("values");
    }
    let counts = plain.counts();
    assert_eq!(
        (counts.full, counts.bases, counts.updates),
        (1, 1, 1),
        "{counts:?}"
    );
    let announced = ContactCache::new();
    let points: Vec<Parameters> = [0.1, 0.3, 0.5].iter().map(|&mu| common::at_mu(mu)).collect();
    announced.expect(&points);
    for p in &points {
        let values = announced.band_eigenvalues(&model, p).expect("values");
        let dense = model.band_eigenvalues(p).expect("dense");
        assert!(
            mismatch(&values, &dense) < 1e-11,
            "mu {}: {values:?} vs {dense:?}",
            p.mu
        );
    }
    let counts = announced.counts();
    assert_eq!(
        (counts.full, counts.bases, counts.updates),
        (0, 1, 3),
        "{counts:?}"
    );
}
