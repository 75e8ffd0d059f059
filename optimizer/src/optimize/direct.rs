//! Derivative-free references on the same objective: Nelder–Mead in the unit box (points
//! projected onto it, constraints through the ℓ∞ penalty) and a full grid search.

use super::objective::{evaluate_point, Constraint, PointEval};
use super::problem::Problem;
use super::result::{OptimizationResult, ResultBuilder};
use super::OptimizeError;
use crate::model::StabilityModel;
use rayon::prelude::*;

/// Settings of [`minimize_nelder_mead`].
#[derive(Debug, Clone, PartialEq)]
pub struct NelderMeadOptions {
    /// Edge of the initial simplex in unit variables. Default 0.1.
    pub initial_step: f64,
    /// Stop when the simplex values spread less than `f_tol` and its size is below `x_tol`.
    /// Defaults 1e-6, 1e-4.
    pub f_tol: f64,
    pub x_tol: f64,
    /// Design points at most. Default 400.
    pub max_points: usize,
    /// Penalty ρ of the merit. Default 10.
    pub penalty: f64,
}

impl Default for NelderMeadOptions {
    fn default() -> Self {
        NelderMeadOptions {
            initial_step: 0.1,
            f_tol: 1e-6,
            x_tol: 1e-4,
            max_points: 400,
            penalty: 10.0,
        }
    }
}

/// Nelder–Mead (reflection 1, expansion 2, contraction ½, shrink ½) from the initial point.
pub fn minimize_nelder_mead(
    model: &dyn StabilityModel,
    problem: &Problem,
    constraints: &[Constraint],
    opts: &NelderMeadOptions,
) -> Result<OptimizationResult, OptimizeError> {
    problem.check_names(&model.parameter_names())?;
    let start = model.evaluations();
    let n = problem.design.len();
    let x0: Vec<f64> = problem.design.iter().map(|d| d.initial).collect();
    let z0 = problem.to_unit(&x0);
    let eval = |z: &[f64]| -> Result<PointEval, OptimizeError> {
        let z: Vec<f64> = z.iter().map(|v| v.clamp(0.0, 1.0)).collect();
        Ok(evaluate_point(model, problem, constraints, &z, None)?)
    };
    let merit = |p: &PointEval| p.merit(opts.penalty);
    let mut simplex = vec![eval(&z0)?];
    let initial = simplex[0].clone();
    for i in 0..n {
        let mut z = z0.clone();
        z[i] = if z[i] + opts.initial_step <= 1.0 {
            z[i] + opts.initial_step
        } else {
            z[i] - opts.initial_step
        };
        simplex.push(eval(&z)?);
    }
    let mut points = n + 1;
    let mut history = vec![initial.objective];
    let mut best_merit = merit(&initial);
    let mut iterations = 0;
    let mut stop = "point limit reached";
    let mut converged = false;
    while points < opts.max_points {
        iterations += 1;
        simplex.sort_by(|a, b| merit(a).total_cmp(&merit(b)));
        let (best, worst) = (merit(&simplex[0]), merit(&simplex[n]));
        let size = simplex[1..]
            .iter()
            .map(|p| {
                p.z.iter()
                    .zip(&simplex[0].z)
                    .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()))
            })
            .fold(0.0, f64::max);
        if worst - best <= opts.f_tol * (1.0 + best.abs()) && size <= opts.x_tol {
            stop = "simplex converged";
            converged = true;
            break;
        }
        let centroid: Vec<f64> = (0..n)
            .map(|i| simplex[..n].iter().map(|p| p.z[i]).sum::<f64>() / n as f64)
            .collect();
        let along = |t: f64| -> Vec<f64> {
            centroid
                .iter()
                .zip(&simplex[n].z)
                .map(|(c, w)| (c + t * (w - c)).clamp(0.0, 1.0))
                .collect()
        };
        let r = eval(&along(-1.0))?;
        points += 1;
        let fr = merit(&r);
        let second = merit(&simplex[n - 1]);
        if fr < best {
            let e = eval(&along(-2.0))?;
            points += 1;
            simplex[n] = if merit(&e) < fr { e } else { r };
        } else if fr < second {
            simplex[n] = r;
        } else {
            let c = if fr < worst {
                eval(&along(-0.5))?
            } else {
                eval(&along(0.5))?
            };
            points += 1;
            if merit(&c) < fr.min(worst) {
                simplex[n] = c;
            } else {
                let b = simplex[0].z.clone();
                for p in simplex.iter_mut().skip(1) {
                    let z: Vec<f64> = p.z.iter().zip(&b).map(|(z, b)| b + 0.5 * (z - b)).collect();
                    *p = eval(&z)?;
                    points += 1;
                }
            }
        }
        if let Some(p) = simplex.iter().min_by(|a, b| merit(a).total_cmp(&merit(b))) {
            if merit(p) < best_merit {
                best_merit = merit(p);
                history.push(p.objective);
            }
        }
    }
    simplex.sort_by(|a, b| merit(a).total_cmp(&merit(b)));
    Ok(ResultBuilder {
        method: "nelder_mead",
        problem,
        initial: &initial,
        optimum: &simplex[0],
        evaluations: model.evaluations() - start,
        iterations,
        converged,
        stop_reason: stop,
        history,
    }
    .build())
}

/// Evaluates the full grid of `per_axis` points per design variable (in unit variables, ends
/// included) in parallel and returns the best point by merit.
pub fn grid_search(
    model: &dyn StabilityModel,
    problem: &Problem,
    constraints: &[Constraint],
    per_axis: usize,
    penalty: f64,
) -> Result<OptimizationResult, OptimizeError> {
    problem.check_names(&model.parameter_names())?;
    let start = model.evaluations();
    let n = problem.design.len();
    let m = per_axis.max(2);
    let total = m.pow(n as u32);
    let x0: Vec<f64> = problem.design.iter().map(|d| d.initial).collect();
    let initial = evaluate_point(model, problem, constraints, &problem.to_unit(&x0), None)?;
    let evals: Vec<PointEval> = (0..total)
        .into_par_iter()
        .map(|mut k| {
            let z: Vec<f64> = (0..n)
                .map(|_| {
                    let i = k % m;
                    k /= m;
                    i as f64 / (m - 1) as f64
                })
                .collect();
            evaluate_point(model, problem, constraints, &z, None)
        })
        .collect::<Result<_, _>>()?;
    let best = evals
        .iter()
        .min_by(|a, b| a.merit(penalty).total_cmp(&b.merit(penalty)))
        .unwrap_or(&initial);
    Ok(ResultBuilder {
        method: "grid",
        problem,
        initial: &initial,
        optimum: best,
        evaluations: model.evaluations() - start,
        iterations: 1,
        converged: true,
        stop_reason: "grid exhausted",
        history: vec![initial.objective, best.objective],
    }
    .build())
}
