//! Global phase before the local SQP: a space-filling sample of the unit box, then local runs from
//! the best separated sample points.
//!
//! The minimax eigenvalue objective has several basins (the worst mode changes from one region of
//! the box to another) and its optima often lie on bounds, so one local run from the initial
//! point can stop in a poor local minimum. The sample is the box's $2^n$ corners (a two-level
//! full factorial) when they fit in `samples`, then the Halton sequence in the first $n$ primes
//! for the rest; the initial point is always a candidate. Candidates are ranked by the ℓ∞ merit
//! of the SQP, and starts are taken best first, each at least [`MIN_SEPARATION`] (∞-norm, unit
//! variables) from the starts already taken.

use super::objective::{evaluate_point, Constraint, PointEval};
use super::problem::Problem;
use super::result::{OptimizationResult, PointReport, SearchReport, StartReport};
use super::sqp::{minimize_sqp_with, IterationReport, OptimizeError, SqpOptions};
use crate::model::StabilityModel;

/// Smallest ∞-distance in unit variables between two starts of local runs.
pub const MIN_SEPARATION: f64 = 0.25;

/// What [`minimize`] reports while it runs.
#[derive(Debug, Clone, PartialEq)]
pub enum SearchEvent {
    /// `done` of `total` sample points evaluated; `best` is the best merit so far.
    Sampled { done: usize, total: usize, best: f64 },
    /// Local run `index` (1-based) of `of` starts at a point of objective `objective`.
    Start { index: usize, of: usize, objective: f64 },
    /// A subproblem of the current local run (its `evaluations` count from the start of
    /// [`minimize`], the sample included).
    Iteration(IterationReport),
}

/// The unit-box sample of the global phase: corners first when all $2^n$ fit, then Halton points
/// (indices 1, 2, ...; index 0 would be a corner).
pub fn sample_points(n: usize, samples: usize) -> Vec<Vec<f64>> {
    let mut points = Vec::with_capacity(samples);
    if n < usize::BITS as usize && (1usize << n) <= samples {
        for c in 0..(1usize << n) {
            points.push((0..n).map(|i| ((c >> i) & 1) as f64).collect());
        }
    }
    let bases = first_primes(n);
    let mut k = 1;
    while points.len() < samples {
        points.push(bases.iter().map(|&b| radical_inverse(k, b)).collect());
        k += 1;
    }
    points
}

fn radical_inverse(mut k: usize, base: usize) -> f64 {
    let (mut scale, mut value) = (1.0, 0.0);
    while k > 0 {
        scale /= base as f64;
        value += scale * (k % base) as f64;
        k /= base;
    }
    value
}

fn first_primes(n: usize) -> Vec<usize> {
    let mut primes: Vec<usize> = Vec::with_capacity(n);
    let mut c = 2;
    while primes.len() < n {
        if primes.iter().all(|p| c % p != 0) {
            primes.push(c);
        }
        c += 1;
    }
    primes
}

fn distance_inf(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).fold(0.0, |m, (x, y)| m.max((x - y).abs()))
}

/// Indices of up to `starts` candidates, best merit first, pairwise at least
/// [`MIN_SEPARATION`] apart.
fn choose_starts(candidates: &[PointEval], starts: usize, penalty: f64) -> Vec<usize> {
    let mut order: Vec<usize> = (0..candidates.len()).collect();
    order.sort_by(|&a, &b| {
        candidates[a]
            .merit(penalty)
            .total_cmp(&candidates[b].merit(penalty))
    });
    let mut chosen: Vec<usize> = Vec::with_capacity(starts);
    for k in order {
        if chosen.len() == starts {
            break;
        }
        let far = chosen
            .iter()
            .all(|&c| distance_inf(&candidates[c].z, &candidates[k].z) >= MIN_SEPARATION);
        if far {
            chosen.push(k);
        }
    }
    chosen
}

/// Minimizes the worst case of `problem` on `model`: with `problem.search` at its default
/// (no samples, one start) exactly [`minimize_sqp_with`] from the initial point; otherwise the
/// sample, then a local SQP from each chosen start, and the best optimum by merit (feasible
/// optima before infeasible ones). `evaluations` counts everything, the sample included.
pub fn minimize(
    model: &dyn StabilityModel,
    problem: &Problem,
    constraints: &[Constraint],
    opts: &SqpOptions,
    progress: &dyn Fn(&SearchEvent),
) -> Result<OptimizationResult, OptimizeError> {
    let search = problem.search;
    if search.samples == 0 && search.starts <= 1 {
        return minimize_sqp_with(model, problem, constraints, opts, &|r| {
            progress(&SearchEvent::Iteration(r.clone()))
        });
    }
    problem.check_names(&model.parameter_names())?;
    let first = model.evaluations();
    let x0: Vec<f64> = problem.design.iter().map(|d| d.initial).collect();
    let mut points = vec![problem.to_unit(&x0)];
    points.extend(sample_points(problem.design.len(), search.samples));
    let mut candidates: Vec<PointEval> = Vec::with_capacity(points.len());
    let mut best = f64::INFINITY;
    for z in &points {
        let p = evaluate_point(model, problem, constraints, z, None)?;
        best = best.min(p.merit(opts.penalty));
        candidates.push(p);
        progress(&SearchEvent::Sampled {
            done: candidates.len(),
            total: points.len(),
            best,
        });
    }
    let sample_evaluations = model.evaluations() - first;
    let chosen = choose_starts(&candidates, search.starts.max(1), opts.penalty);
    let mut runs: Vec<OptimizationResult> = Vec::with_capacity(chosen.len());
    for (i, &k) in chosen.iter().enumerate() {
        progress(&SearchEvent::Start {
            index: i + 1,
            of: chosen.len(),
            objective: candidates[k].objective,
        });
        let mut local = problem.clone();
        for (d, x) in local.design.iter_mut().zip(&candidates[k].x) {
            d.initial = *x;
        }
        let before = model.evaluations() - first;
        runs.push(minimize_sqp_with(model, &local, constraints, opts, &|r| {
            progress(&SearchEvent::Iteration(IterationReport {
                evaluations: before + r.evaluations,
                ..r.clone()
            }))
        })?);
    }
    let score = |r: &OptimizationResult| (r.optimum.violation > opts.feas_tol, r.optimum.objective);
    let winner = (0..runs.len())
        .min_by(|&a, &b| {
            let (va, fa) = score(&runs[a]);
            let (vb, fb) = score(&runs[b]);
            va.cmp(&vb).then(fa.total_cmp(&fb))
        })
        .unwrap_or(0);
    let starts: Vec<StartReport> = chosen
        .iter()
        .zip(&runs)
        .map(|(&k, r)| StartReport {
            start: PointReport::new(problem, &candidates[k]).parameters,
            start_objective: candidates[k].objective,
            optimum_objective: r.optimum.objective,
            evaluations: r.evaluations,
            iterations: r.iterations,
            converged: r.converged,
        })
        .collect();
    let mut result = runs.swap_remove(winner);
    result.initial = PointReport::new(problem, &candidates[0]);
    result.iterations = starts.iter().map(|s| s.iterations).sum();
    result.evaluations = model.evaluations() - first;
    result.stop_reason = format!("start {} of {}: {}", winner + 1, starts.len(), result.stop_reason);
    result.search = Some(SearchReport {
        samples: search.samples,
        sample_evaluations,
        winner: winner + 1,
        starts,
    });
    Ok(result)
}
