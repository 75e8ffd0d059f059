//! Minimax optimization on the friction toy against a fine grid search, with and without a
//! constraint, and the derivative-free reference.

use wheelrail::fd::FiniteDifferenceModel;
use wheelrail::optimize::{
    grid_search, minimize_nelder_mead, minimize_sqp, Constraint, DesignVariable, NelderMeadOptions,
    ObjectiveKind, Problem, Scenario, SqpOptions,
};
use wheelrail::toys::friction_toy;
use wheelrail::StabilityModel;

fn two_variable_problem(kind: ObjectiveKind) -> Problem {
    let var = |name: &str, nominal: f64| DesignVariable {
        name: name.into(),
        lower: 0.2 * nominal,
        upper: 10.0 * nominal,
        log: true,
        initial: nominal,
    };
    Problem {
        design: vec![var("K_RV", 5.0e7), var("K_RL", 2.5e7)],
        scenarios: [0.3, 0.4, 0.5, 0.6]
            .iter()
            .map(|mu| Scenario {
                overrides: vec![("mu".into(), *mu)],
            })
            .collect(),
        objective: kind,
        limits: Default::default(),
        search: Default::default(),
    }
}

fn monotone(h: &[f64]) -> bool {
    h.windows(2).all(|w| w[1] <= w[0] + 1e-12)
}

#[test]
fn sqp_matches_fine_grid_with_far_fewer_evaluations() {
    let model = friction_toy();
    let problem = two_variable_problem(ObjectiveKind::DampingRatio);
    let grid = grid_search(&model, &problem, &[], 61, 10.0).unwrap();
    let sqp = minimize_sqp(&model, &problem, &[], &SqpOptions::default()).unwrap();
    let nm = minimize_nelder_mead(&model, &problem, &[], &NelderMeadOptions::default()).unwrap();
    eprintln!(
        "damping_ratio: grid {} evals best {:.6}; sqp {} evals {:.6} ({} iterations, {}); nelder-mead {} evals {:.6}",
        grid.evaluations, grid.optimum.objective, sqp.evaluations, sqp.optimum.objective, sqp.iterations,
        sqp.stop_reason, nm.evaluations, nm.optimum.objective
    );
    eprintln!(
        "sqp optimum {:?}, grid optimum {:?}",
        sqp.optimum.parameters, grid.optimum.parameters
    );
    assert!(sqp.optimum.objective <= grid.optimum.objective + 1e-3);
    assert!(sqp.optimum.objective < sqp.initial.objective);
    assert!(5 * sqp.evaluations <= grid.evaluations);
    assert!(sqp.converged, "{}", sqp.stop_reason);
    assert!(monotone(&sqp.history), "{:?}", sqp.history);
    assert!(monotone(&nm.history));
    for (name, v) in &sqp.optimum.parameters {
        let [lo, hi] = sqp.bounds[name];
        assert!(*v >= lo && *v <= hi);
    }
}

#[test]
fn sqp_growth_rate_objective() {
    let model = friction_toy();
    let problem = two_variable_problem(ObjectiveKind::GrowthRate);
    let grid = grid_search(&model, &problem, &[], 41, 10.0).unwrap();
    let sqp = minimize_sqp(&model, &problem, &[], &SqpOptions::default()).unwrap();
    eprintln!(
        "growth_rate: grid {} evals best {:.5}; sqp {} evals {:.5}",
        grid.evaluations, grid.optimum.objective, sqp.evaluations, sqp.optimum.objective
    );
    // growth rates are in 1/s: allow 1e-3 relative to the scale of the objective
    assert!(sqp.optimum.objective <= grid.optimum.objective + 1e-3 * grid.optimum.objective.abs().max(1.0));
    assert!(monotone(&sqp.history));
}

/// A stand-in for the static rail deflection: w = F/k_eff in mm, k_eff = K_RV K_SV/(K_RV + K_SV)
/// per sleeper and F = 75 kN shared by 3 sleepers, limited to [0.5, 2.0] mm.
fn deflection() -> Constraint {
    let (f, ksv) = (75.0e3 / 3.0, 8.9e7);
    Constraint::new("rail_deflection_mm", Some(0.5), Some(2.0), move |x: &[f64]| {
        let k = x[0];
        let w = 1e3 * f * (k + ksv) / (k * ksv);
        (w, vec![-1e3 * f / (k * k), 0.0])
    })
}

#[test]
fn constraint_is_respected() {
    let model = friction_toy();
    let problem = two_variable_problem(ObjectiveKind::DampingRatio);
    let free = minimize_sqp(&model, &problem, &[], &SqpOptions::default()).unwrap();
    let w_free = (deflection().value)(&free.optimum_values(&problem)).0;
    // the unconstrained optimum wants stiff fasteners: too stiff a track
    assert!(w_free < 0.5, "{w_free}");
    let cons = [deflection()];
    let sqp = minimize_sqp(&model, &problem, &cons, &SqpOptions::default()).unwrap();
    let grid = grid_search(&model, &problem, &cons, 61, 10.0).unwrap();
    let w = sqp.optimum.constraints["rail_deflection_mm"];
    eprintln!(
        "constrained: free optimum {w_free:.4} mm; sqp w = {w:.6} mm, objective {:.6} ({} evals, {} iterations); grid {:.6} ({} evals, w = {:.4})",
        sqp.optimum.objective, sqp.evaluations, sqp.iterations, grid.optimum.objective, grid.evaluations,
        grid.optimum.constraints["rail_deflection_mm"]
    );
    assert!(
        (0.5 * (1.0 - 1e-6)..=2.0).contains(&w),
        "deflection {w} outside [0.5, 2]"
    );
    assert!(sqp.converged, "{}", sqp.stop_reason);
    assert!(sqp.optimum.objective <= grid.optimum.objective + 1e-3);
    assert!(sqp.optimum.objective > free.optimum.objective - 1e-9);
    assert!(monotone(&sqp.history), "{:?}", sqp.history);
}

#[test]
fn finite_difference_model_optimizes_like_the_analytic_one() {
    let problem = two_variable_problem(ObjectiveKind::DampingRatio);
    let analytic = minimize_sqp(&friction_toy(), &problem, &[], &SqpOptions::default()).unwrap();
    let fd = FiniteDifferenceModel::new(friction_toy());
    let black_box = minimize_sqp(&fd, &problem, &[], &SqpOptions::default()).unwrap();
    eprintln!(
        "finite differences: {} evals {:.6}; analytic {} evals {:.6}",
        black_box.evaluations, black_box.optimum.objective, analytic.evaluations, analytic.optimum.objective
    );
    assert!((black_box.optimum.objective - analytic.optimum.objective).abs() < 1e-3);
    assert_eq!(black_box.evaluations, fd.evaluations());
}

#[test]
fn result_json_has_the_documented_keys() {
    let model = friction_toy();
    let problem = two_variable_problem(ObjectiveKind::DampingRatio);
    let r = minimize_sqp(
        &model,
        &problem,
        &[],
        &SqpOptions {
            max_iter: 3,
            ..SqpOptions::default()
        },
    )
    .unwrap();
    let v: serde_json::Value = serde_json::from_str(&r.to_json()).unwrap();
    for key in [
        "objective_kind",
        "bounds",
        "scenarios",
        "initial",
        "optimum",
        "evaluations",
        "iterations",
        "converged",
        "history",
        "full_model_check",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert_eq!(v["objective_kind"], "damping_ratio");
    assert_eq!(v["bounds"]["K_RV"][0], 1.0e7);
    assert_eq!(v["scenarios"][3]["mu"], 0.6);
    assert!(v["optimum"]["parameters"]["K_RL"].is_number());
    assert!(v["initial"]["objective"].is_number());
    assert!(v["full_model_check"].is_null());
}

/// Two uncoupled oscillators (ω = 10 and 20 rad/s): the first with a fixed dashpot
/// (ζ = −2 Re λ/|Im λ| = c/ω = 0.02), the second with the design variable `c2` (ζ = c2/20 ≥ 0.1
/// over its bounds). The worst mode is the
/// first whatever `c2` is.
fn insensitive_problem() -> (wheelrail::toys::DenseToy, Problem) {
    let mut toy = wheelrail::toys::DenseToy::new(2);
    toy.k0[(0, 0)] = 100.0;
    toy.k0[(1, 1)] = 400.0;
    toy.c0[(0, 0)] = 0.2;
    let c2 = toy.parameter("c2", 4.0);
    toy.c_terms.push((
        c2,
        faer::Mat::from_fn(2, 2, |i, j| f64::from(u8::from(i == 1 && j == 1))),
    ));
    let problem = Problem {
        design: vec![DesignVariable {
            name: "c2".into(),
            lower: 2.0,
            upper: 20.0,
            log: true,
            initial: 4.0,
        }],
        scenarios: vec![Scenario { overrides: vec![] }],
        objective: ObjectiveKind::DampingRatio,
        limits: Default::default(),
        search: Default::default(),
    };
    (toy, problem)
}

/// A worst mode that the design moves, but by far less than the stopping tolerance over the
/// whole box (ζ₁ = (1e-6 + 1e-9·c2)/10 ≈ 1e-7: a relative change of 10 % across the bounds,
/// 1.8e-9 in absolute terms), is named as well: no design in the bounds improves the objective by
/// more than the optimizer resolves.
#[test]
fn a_worst_mode_moved_below_the_tolerance_is_named_in_the_stop_reason() {
    let mut toy = wheelrail::toys::DenseToy::new(2);
    toy.k0[(0, 0)] = 100.0;
    toy.k0[(1, 1)] = 400.0;
    toy.c0[(0, 0)] = 1e-6;
    let c2 = toy.parameter("c2", 4.0);
    toy.c_terms.push((
        c2,
        faer::Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 0) => 1e-9,
            (1, 1) => 1.0,
            _ => 0.0,
        }),
    ));
    let (_, mut problem) = insensitive_problem();
    problem.scenarios = vec![Scenario { overrides: vec![] }];
    let r = minimize_sqp(&toy, &problem, &[], &SqpOptions::default()).unwrap();
    assert!(r.converged, "{}", r.stop_reason);
    assert!(
        r.optimum.objective > -1.1e-7 && r.optimum.objective < -0.9e-7,
        "{}",
        r.optimum.objective
    );
    assert!(
        r.stop_reason.contains("cannot move it") && r.stop_reason.contains("dof 1"),
        "{}",
        r.stop_reason
    );
}

#[test]
fn a_worst_mode_the_design_cannot_move_is_named_in_the_stop_reason() {
    let (toy, problem) = insensitive_problem();
    let r = minimize_sqp(&toy, &problem, &[], &SqpOptions::default()).unwrap();
    // ζ = c/ω_d, ω_d = (ω² − c²/4)^½
    let zeta1 = 0.2 / (100.0f64 - 0.01).sqrt();
    assert!(
        (r.optimum.objective + zeta1).abs() < 1e-9,
        "{}",
        r.optimum.objective
    );
    assert!(r.converged);
    assert!(
        r.stop_reason.contains("cannot move it") && r.stop_reason.contains("dof 1"),
        "{}",
        r.stop_reason
    );
    // Where the design does move the worst mode, the sentence is absent.
    let sens = minimize_sqp(
        &friction_toy(),
        &two_variable_problem(ObjectiveKind::DampingRatio),
        &[],
        &SqpOptions::default(),
    )
    .unwrap();
    assert!(
        !sens.stop_reason.contains("cannot move it"),
        "{}",
        sens.stop_reason
    );
}
