//! The global phase of the optimizer on a model with two basins of known depth: a local run from
//! the initial point stops in the shallow one, the sample and the starts find the deep one.

use num_complex::Complex64;
use std::sync::atomic::{AtomicUsize, Ordering};
use wheelrail::model::{Evaluation, Mode, ModelEvalError, Point};
use wheelrail::optimize::search::{sample_points, MIN_SEPARATION};
use wheelrail::optimize::{
    evaluate_point, minimize, minimize_sqp, DesignVariable, FlaggedGradients, ObjectiveKind, Problem,
    Scenario, SearchSettings, SqpOptions,
};
use wheelrail::StabilityModel;

/// Angular frequency of the one mode (1/s).
const OMEGA: f64 = 2.0 * std::f64::consts::PI * 100.0;

/// One mode λ = −ζ(x, y)·ω + iω with ζ = 0.01 + 0.004·g(x − 0.2, y − 0.5) + 0.01·g(x − 0.8, y − 0.5),
/// g(u, v) = exp(−(u² + v²)/0.01): a shallow maximum of ζ near (0.2, 0.5) and a deep one near
/// (0.8, 0.5), so −min ζ has local minima of about −0.014 and −0.02.
struct TwoBasins {
    count: AtomicUsize,
    /// ζ of a second mode the model flags near a coalescence (no gradient), if any.
    flagged: Option<f64>,
}

impl TwoBasins {
    fn new(flagged: Option<f64>) -> Self {
        TwoBasins {
            count: AtomicUsize::new(0),
            flagged,
        }
    }
}

fn bump(x: f64, y: f64, cx: f64, cy: f64) -> (f64, f64, f64) {
    let (u, v) = (x - cx, y - cy);
    let g = (-(u * u + v * v) / 0.01).exp();
    (g, -2.0 * u / 0.01 * g, -2.0 * v / 0.01 * g)
}

fn zeta(x: f64, y: f64) -> (f64, f64, f64) {
    let (a, ax, ay) = bump(x, y, 0.2, 0.5);
    let (b, bx, by) = bump(x, y, 0.8, 0.5);
    (
        0.01 + 0.004 * a + 0.01 * b,
        0.004 * ax + 0.01 * bx,
        0.004 * ay + 0.01 * by,
    )
}

impl StabilityModel for TwoBasins {
    fn parameter_names(&self) -> Vec<String> {
        vec!["x".into(), "y".into(), "mu".into()]
    }

    fn evaluate(&self, point: &Point, wrt: &[String]) -> Result<Evaluation, ModelEvalError> {
        self.count.fetch_add(1, Ordering::Relaxed);
        let get = |n: &str| point.iter().find(|(k, _)| k == n).map(|(_, v)| *v).unwrap_or(0.0);
        let (z, zx, zy) = zeta(get("x"), get("y"));
        let d = |name: &str| match name {
            "x" => Complex64::new(-zx * OMEGA, 0.0),
            "y" => Complex64::new(-zy * OMEGA, 0.0),
            _ => Complex64::new(0.0, 0.0),
        };
        let mut modes = vec![Mode {
            lambda: Complex64::new(-z * OMEGA / 2.0, OMEGA),
            gradient: (!wrt.is_empty()).then(|| wrt.iter().map(|n| d(n) / 2.0).collect()),
            vector: Some(vec![Complex64::new(1.0, 0.0)]),
            label: "mode".into(),
        }];
        if let Some(zf) = self.flagged {
            modes.push(Mode::new(
                Complex64::new(-zf * 2.0 * OMEGA / 2.0, 2.0 * OMEGA),
                "flagged",
            ));
        }
        Ok(Evaluation { modes })
    }

    fn evaluations(&self) -> usize {
        self.count.load(Ordering::Relaxed)
    }
}

fn problem(search: SearchSettings) -> Problem {
    let var = |name: &str, initial: f64| DesignVariable {
        name: name.into(),
        lower: 0.0,
        upper: 1.0,
        log: false,
        initial,
    };
    Problem {
        design: vec![var("x", 0.25), var("y", 0.45)],
        scenarios: vec![
            Scenario {
                overrides: vec![("mu".into(), 0.3)],
            },
            Scenario {
                overrides: vec![("mu".into(), 0.5)],
            },
        ],
        objective: ObjectiveKind::DampingRatio,
        limits: Default::default(),
        search,
    }
}

#[test]
fn the_sample_and_two_starts_find_the_deep_basin_that_a_local_run_misses() {
    let model = TwoBasins::new(None);
    let local = minimize_sqp(
        &model,
        &problem(SearchSettings::default()),
        &[],
        &SqpOptions::default(),
    )
    .unwrap();
    let (shallow, _, _) = zeta(0.2, 0.5);
    let (deep, _, _) = zeta(0.8, 0.5);
    assert!(
        (local.optimum.objective + shallow).abs() < 1e-5,
        "{}",
        local.optimum.objective
    );

    let settings = SearchSettings {
        samples: 12,
        starts: 2,
    };
    let before = model.evaluations();
    let global = minimize(&model, &problem(settings), &[], &SqpOptions::default(), &|_| {}).unwrap();
    let used = model.evaluations() - before;
    assert!(
        (global.optimum.objective + deep).abs() < 1e-5,
        "{}",
        global.optimum.objective
    );
    assert!(
        (global.optimum.parameters["x"] - 0.8).abs() < 1e-2,
        "{:?}",
        global.optimum.parameters
    );
    // the initial point of the result is the problem's, not the winning start
    assert_eq!(global.initial.parameters["x"], 0.25);
    let search = global.search.as_ref().expect("search report");
    assert_eq!(search.starts.len(), 2);
    // 13 candidates (initial point and 12 samples), two scenarios each
    assert_eq!(search.sample_evaluations, 26);
    let local_runs: usize = search.starts.iter().map(|s| s.evaluations).sum();
    assert_eq!(global.evaluations, used);
    assert_eq!(global.evaluations, search.sample_evaluations + local_runs);
    let winner = &search.starts[search.winner - 1];
    assert_eq!(winner.optimum_objective, global.optimum.objective);
    assert!(search
        .starts
        .iter()
        .all(|s| s.optimum_objective >= global.optimum.objective));
    let a = &search.starts[0].start;
    let b = &search.starts[1].start;
    let gap = (a["x"] - b["x"]).abs().max((a["y"] - b["y"]).abs());
    assert!(gap >= MIN_SEPARATION, "starts {a:?} and {b:?}");
    let json = global.to_json();
    for key in ["\"search\"", "\"sample_evaluations\"", "\"starts\"", "\"winner\""] {
        assert!(json.contains(key), "{key} missing");
    }
}

#[test]
fn without_a_sample_the_search_is_the_local_run() {
    let model = TwoBasins::new(None);
    let p = problem(SearchSettings::default());
    let local = minimize_sqp(&model, &p, &[], &SqpOptions::default()).unwrap();
    let search = minimize(&model, &p, &[], &SqpOptions::default(), &|_| {}).unwrap();
    assert_eq!(local, search);
    assert!(search.search.is_none());
}

#[test]
fn the_sample_holds_the_corners_then_distinct_halton_points_inside_the_box() {
    let p = sample_points(3, 12);
    assert_eq!(p.len(), 12);
    for c in 0..8 {
        let corner: Vec<f64> = (0..3).map(|i| ((c >> i) & 1) as f64).collect();
        assert!(p[..8].contains(&corner), "corner {corner:?}");
    }
    // Halton in bases 2, 3, 5: index 1 is (1/2, 1/3, 1/5), index 2 (1/4, 2/3, 2/5)
    assert_eq!(p[8], vec![0.5, 1.0 / 3.0, 0.2]);
    assert_eq!(p[9], vec![0.25, 2.0 / 3.0, 0.4]);
    // too few samples for the corners: Halton points only
    let q = sample_points(4, 10);
    assert!(q.iter().all(|z| z.iter().all(|v| *v > 0.0 && *v < 1.0)));
    for (i, a) in q.iter().enumerate() {
        assert!(q[..i].iter().all(|b| b != a));
    }
}

#[test]
fn only_flagged_modes_near_the_worst_case_get_finite_differences() {
    let p = problem(SearchSettings::default());
    let z = p.to_unit(&[0.25, 0.45]);
    let (worst, _, _) = zeta(0.25, 0.45);
    let fd = FlaggedGradients {
        step: 1e-4,
        window: 1e-3,
    };
    // far below the worst case: one evaluation per scenario, the flagged mode left without gradient
    let far = TwoBasins::new(Some(worst + 0.05));
    let e = evaluate_point(&far, &p, &[], &z, Some(fd)).unwrap();
    assert_eq!(far.evaluations(), 2);
    assert_eq!(e.pieces.iter().filter(|q| q.grad.is_none()).count(), 2);
    // within the window: each scenario's worst case by central differences in both variables
    let near = TwoBasins::new(Some(worst + 5e-4));
    let e = evaluate_point(&near, &p, &[], &z, Some(fd)).unwrap();
    assert_eq!(near.evaluations(), 2 + 2 * 2 * 2);
    assert!(e.pieces.iter().all(|q| q.grad.is_some()));
    // the flagged piece gets the gradient of its scenario's worst case, the smooth mode's
    let smooth = e
        .pieces
        .iter()
        .find(|q| q.label == "mode")
        .and_then(|q| q.grad.clone())
        .unwrap();
    let flagged = e
        .pieces
        .iter()
        .find(|q| q.label == "flagged")
        .and_then(|q| q.grad.clone())
        .unwrap();
    for (a, b) in smooth.iter().zip(&flagged) {
        assert!((a - b).abs() < 1e-6 * a.abs().max(1e-3), "{smooth:?} {flagged:?}");
    }
}
