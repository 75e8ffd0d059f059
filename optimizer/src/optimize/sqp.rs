//! Epigraph trust-region SQP for the minimax eigenvalue problem.
//!
//! At the iterate $z$ (unit variables) every piece $f_k$ (mode × scenario) that can matter inside
//! the trust region, $f_k + 2\|g_k\|_1\Delta \ge F - \tau$, is linearized, together with cutting
//! planes kept from rejected trial points (a bundle: modes that swap order or coalesce between
//! $z$ and the trial are represented by their linearizations from both sides). The subproblem
//! ([`super::qp`]) gives the step $d$; the ℓ∞ merit $\phi = F + \rho\max(0, g)$ decides:
//! ratio $r = (\phi(z) - \phi(z+d)) / (\phi(z) - m(d))$, accept if $r \ge \eta$, expand Δ if
//! $r > 0.75$ at the boundary, halve it if $r < 0.25$, set it to $\|d\|_\infty/2$ on rejection.
//! $B$ is a damped-BFGS estimate of the Hessian of the Lagrangian $\sum_k w_k f_k + \sum_j
//! \mu_j g_j$ with the subproblem's multipliers, each mode matched to the trial point by MAC.
//!
//! Stops when the predicted reduction $\phi(z) - m(d) \le$ `pred_tol`·(1 + |φ|) (first-order
//! stationarity of the minimax model) or when Δ < `radius_min`.

use super::objective::{evaluate_point, Constraint, FlaggedGradients, Piece, PointEval};
use super::problem::Problem;
use super::qp::{self, Cut, Subproblem};
use super::result::{OptimizationResult, ResultBuilder};
use crate::model::{mac, ModelEvalError, StabilityModel};

/// Settings of [`minimize_sqp`].
#[derive(Debug, Clone, PartialEq)]
pub struct SqpOptions {
    /// Subproblems at most. Default 60.
    pub max_iter: usize,
    /// Initial, smallest and largest trust-region radius in unit variables. Defaults 0.1, 1e-5, 0.5.
    pub radius0: f64,
    pub radius_min: f64,
    pub radius_max: f64,
    /// Tolerance on the predicted reduction, relative to 1 + |φ|. Default 1e-6: for the damping
    /// objective that is 1e-6 in ζ, a thousandth of the worst ζ of a typical design (1e-3) and far
    /// below the reduced model's accuracy (5e-4), so that runs from different starts, and other
    /// methods, are compared on their converged values rather than on where each stopped.
    pub pred_tol: f64,
    /// Extra margin τ (objective units) of the near-active set. Default 1e-3.
    pub active_abs: f64,
    /// Penalty ρ of the ℓ∞ merit per unit of normalized constraint. Default 10.
    pub penalty: f64,
    /// Acceptance ratio η. Default 0.05.
    pub eta: f64,
    /// Central-difference step (unit variables) for modes flagged near coalescence, taken for
    /// those within `active_abs` of the worst case. Default 1e-4.
    pub fd_step: f64,
    /// Initial model Hessian B₀ = b₀ I; `bfgs` turns the damped-BFGS update on. Defaults 1e-3, true.
    pub hessian0: f64,
    pub bfgs: bool,
    /// Largest constraint value accepted as feasible at the end. Default 1e-6.
    pub feas_tol: f64,
}

impl Default for SqpOptions {
    fn default() -> Self {
        SqpOptions {
            max_iter: 60,
            radius0: 0.1,
            radius_min: 1e-5,
            radius_max: 0.5,
            pred_tol: 1e-6,
            active_abs: 1e-3,
            penalty: 10.0,
            eta: 0.05,
            fd_step: 1e-4,
            hessian0: 1e-3,
            bfgs: true,
            feas_tol: 1e-6,
        }
    }
}

impl SqpOptions {
    /// The gradients of flagged modes: central differences for those in the near-active margin.
    pub fn flagged(&self) -> FlaggedGradients {
        FlaggedGradients {
            step: self.fd_step,
            window: self.active_abs,
        }
    }
}

/// Why an optimization stopped.
#[derive(Debug, thiserror::Error)]
pub enum OptimizeError {
    #[error(transparent)]
    Model(#[from] ModelEvalError),
    #[error(transparent)]
    Problem(#[from] super::ProblemError),
}

fn norm_inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |a, b| a.max(b.abs()))
}

fn active_cuts(p: &PointEval, radius: f64, tau: f64) -> (Vec<usize>, Vec<Cut>) {
    let f = p.objective;
    let worst = p.worst();
    p.pieces
        .iter()
        .enumerate()
        .filter_map(|(k, pc)| {
            let g = pc.grad.as_ref()?;
            let reach = 2.0 * g.iter().map(|a| a.abs()).sum::<f64>() * radius;
            (Some(k) == worst || pc.value + reach >= f - tau).then(|| {
                (
                    k,
                    Cut {
                        offset: pc.value - f,
                        grad: g.clone(),
                    },
                )
            })
        })
        .unzip()
}

/// What [`minimize_sqp_with`] reports after each subproblem.
#[derive(Debug, Clone, PartialEq)]
pub struct IterationReport {
    /// Subproblems solved so far (1, 2, ...).
    pub iteration: usize,
    /// Worst-case objective at the current iterate.
    pub objective: f64,
    /// Trust-region radius for the next subproblem (unit variables).
    pub radius: f64,
    /// Whether this subproblem's step was accepted.
    pub accepted: bool,
    /// Model evaluations so far.
    pub evaluations: usize,
}

/// Minimizes the worst case of `problem` on `model` from the problem's initial point.
pub fn minimize_sqp(
    model: &dyn StabilityModel,
    problem: &Problem,
    constraints: &[Constraint],
    opts: &SqpOptions,
) -> Result<OptimizationResult, OptimizeError> {
    minimize_sqp_with(model, problem, constraints, opts, &|_| {})
}

/// [`minimize_sqp`] calling `on_iteration` after every subproblem whose step was evaluated.
pub fn minimize_sqp_with(
    model: &dyn StabilityModel,
    problem: &Problem,
    constraints: &[Constraint],
    opts: &SqpOptions,
    on_iteration: &dyn Fn(&IterationReport),
) -> Result<OptimizationResult, OptimizeError> {
    problem.check_names(&model.parameter_names())?;
    let start = model.evaluations();
    let n = problem.design.len();
    let x0: Vec<f64> = problem.design.iter().map(|d| d.initial).collect();
    let z0 = problem.to_unit(&x0);
    let mut cur = evaluate_point(model, problem, constraints, &z0, Some(opts.flagged()))?;
    let initial = cur.clone();
    let mut history = vec![cur.objective];
    let mut b = identity(n, opts.hessian0);
    let mut radius = opts.radius0;
    let mut bundle: Vec<Cut> = Vec::new();
    let mut iterations = 0;
    let mut stop = String::from("iteration limit reached");
    let mut converged = false;
    while iterations < opts.max_iter {
        iterations += 1;
        let phi = cur.merit(opts.penalty);
        let (active, mut cuts) = active_cuts(&cur, radius, opts.active_abs);
        let n_active = cuts.len();
        cuts.extend(bundle.iter().cloned());
        let lin: Vec<Cut> = cur
            .constraints
            .iter()
            .map(|c| Cut {
                offset: c.value,
                grad: c.grad.clone(),
            })
            .collect();
        let sp = Subproblem {
            pieces: &cuts,
            constraints: &lin,
            hessian: &b,
            z: &cur.z,
            radius,
            penalty: opts.penalty,
        };
        let Ok(step) = qp::solve(&sp) else {
            radius *= 0.25;
            if radius < opts.radius_min {
                stop = "trust region below radius_min (subproblem failures)".into();
                break;
            }
            continue;
        };
        let pred = phi - (cur.objective + step.model);
        let tol = opts.pred_tol * (1.0 + phi.abs());
        if pred <= tol {
            stop = format!("predicted reduction below tolerance ({pred:.2e} ≤ {tol:.2e})");
            if let Some(why) = insensitive_worst(&cur, problem, tol) {
                stop = format!("{stop}; {why}");
            }
            converged = true;
            break;
        }
        let z_new: Vec<f64> = cur
            .z
            .iter()
            .zip(&step.d)
            .map(|(z, d)| (z + d).clamp(0.0, 1.0))
            .collect();
        let trial = evaluate_point(model, problem, constraints, &z_new, Some(opts.flagged()))?;
        let ratio = (phi - trial.merit(opts.penalty)) / pred;
        let dn = norm_inf(&step.d);
        let accepted = ratio >= opts.eta;
        if accepted {
            if opts.bfgs {
                let w: Vec<(usize, f64)> = active
                    .iter()
                    .copied()
                    .zip(step.piece_duals[..n_active].iter().copied())
                    .collect();
                bfgs_update(&mut b, &cur, &trial, &w, &step.constraint_duals, &step.d);
            }
            if ratio > 0.75 && dn >= 0.8 * radius {
                radius = (2.0 * radius).min(opts.radius_max);
            } else if ratio < 0.25 {
                radius *= 0.5;
            }
            cur = trial;
            history.push(cur.objective);
            bundle.clear();
        } else {
            radius = 0.5 * dn.min(radius);
            add_trial_cuts(&mut bundle, &cur, &trial, &step.d, radius, opts.active_abs);
        }
        on_iteration(&IterationReport {
            iteration: iterations,
            objective: cur.objective,
            radius,
            accepted,
            evaluations: model.evaluations() - start,
        });
        if radius < opts.radius_min {
            stop = "trust region below radius_min".into();
            converged = true;
            break;
        }
    }
    converged &= cur.violation() <= opts.feas_tol;
    Ok(ResultBuilder {
        method: "sqp",
        problem,
        initial: &initial,
        optimum: &cur,
        evaluations: model.evaluations() - start,
        iterations,
        converged,
        stop_reason: &stop,
        history,
    }
    .build())
}

/// Relative first-order change over the design box below which the worst mode counts as
/// unaffected by the design.
const INSENSITIVE_REL: f64 = 1e-3;

/// When the worst piece at `cur` hardly depends on the design (its first-order change over the
/// whole unit box, Σ|∂f/∂z_i|, below [`INSENSITIVE_REL`]·|f| or below the stopping tolerance
/// `tol` of the predicted reduction), a sentence that says so: no design in the bounds can then
/// improve the objective much, whatever the other modes do.
fn insensitive_worst(cur: &PointEval, problem: &Problem, tol: f64) -> Option<String> {
    let piece = &cur.pieces[cur.worst()?];
    let change: f64 = piece.grad.as_ref()?.iter().map(|g| g.abs()).sum();
    (change <= (INSENSITIVE_REL * piece.value.abs()).max(tol)).then(|| {
        format!(
            "the worst mode ({}, {:.2} Hz, scenario {} of {}) changes by at most {change:.1e} over the whole \
             design box to first order (objective {:.3e}): the design variables {} cannot move it",
            if piece.label.is_empty() { "unlabelled" } else { &piece.label },
            piece.lambda.im.abs() / (2.0 * std::f64::consts::PI),
            piece.scenario + 1,
            problem.scenarios.len(),
            piece.value,
            problem
                .design
                .iter()
                .map(|d| d.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )
    })
}

/// Cutting planes from a rejected trial z + d_T, moved to the current point: offset
/// f_T − F − g_Tᵀd_T, kept only when they do not exceed the current worst case at d = 0.
fn add_trial_cuts(
    bundle: &mut Vec<Cut>,
    cur: &PointEval,
    trial: &PointEval,
    d: &[f64],
    radius: f64,
    tau: f64,
) {
    let (_, cuts) = active_cuts(trial, radius, tau);
    for c in cuts {
        let offset = c.offset + trial.objective
            - cur.objective
            - c.grad.iter().zip(d).map(|(g, d)| g * d).sum::<f64>();
        if offset <= 0.0 {
            bundle.push(Cut { offset, grad: c.grad });
        }
    }
}

fn identity(n: usize, s: f64) -> Vec<f64> {
    let mut b = vec![0.0; n * n];
    for i in 0..n {
        b[i * n + i] = s;
    }
    b
}

/// The piece of `trial` that continues `p` (same scenario, largest MAC, else nearest λ).
fn matching<'a>(p: &Piece, trial: &'a PointEval) -> Option<&'a Piece> {
    let score = |q: &Piece| match (&p.vector, &q.vector) {
        (Some(a), Some(b)) => mac(a, b),
        _ => 1.0 / (1.0 + (q.lambda - p.lambda).norm() / p.lambda.norm()),
    };
    trial
        .pieces
        .iter()
        .filter(|q| q.scenario == p.scenario)
        .max_by(|a, b| score(a).total_cmp(&score(b)))
}

/// Damped BFGS (Powell) update of B with s = d and y = ∇L(trial) − ∇L(cur).
// Index loops mirror the formulas on these n × n (n ≤ 10) arrays.
#[allow(clippy::needless_range_loop)]
fn bfgs_update(b: &mut [f64], cur: &PointEval, trial: &PointEval, w: &[(usize, f64)], mu: &[f64], d: &[f64]) {
    let n = d.len();
    let mut y = vec![0.0; n];
    for &(k, wk) in w.iter().filter(|(_, wk)| *wk > 1e-8) {
        let p = &cur.pieces[k];
        let (Some(g0), Some(g1)) = (p.grad.as_ref(), matching(p, trial).and_then(|q| q.grad.as_ref())) else {
            return;
        };
        for i in 0..n {
            y[i] += wk * (g1[i] - g0[i]);
        }
    }
    for (j, mj) in mu.iter().enumerate() {
        if let (Some(c0), Some(c1)) = (cur.constraints.get(j), trial.constraints.get(j)) {
            for i in 0..n {
                y[i] += mj * (c1.grad[i] - c0.grad[i]);
            }
        }
    }
    let bs: Vec<f64> = (0..n)
        .map(|i| (0..n).map(|j| b[i * n + j] * d[j]).sum())
        .collect();
    let sbs: f64 = d.iter().zip(&bs).map(|(a, b)| a * b).sum();
    let mut sy: f64 = d.iter().zip(&y).map(|(a, b)| a * b).sum();
    if sbs <= 0.0 {
        return;
    }
    if sy < 0.2 * sbs {
        let theta = 0.8 * sbs / (sbs - sy);
        for i in 0..n {
            y[i] = theta * y[i] + (1.0 - theta) * bs[i];
        }
        sy = d.iter().zip(&y).map(|(a, b)| a * b).sum();
    }
    for i in 0..n {
        for j in 0..n {
            b[i * n + j] += y[i] * y[j] / sy - bs[i] * bs[j] / sbs;
        }
    }
}
