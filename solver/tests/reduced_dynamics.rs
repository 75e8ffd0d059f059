//! The FMU dynamics of the reduced model: exact steps, free-response growth rate.

mod common;

use wheelrail_solver::reduced::{Simulator, StateSpace};

fn rk4(ss: &StateSpace, x: &[f64], r: &[f64], h: f64, substeps: usize) -> Vec<f64> {
    let n = x.len();
    let f = |x: &[f64]| -> Vec<f64> {
        (0..n)
            .map(|i| {
                (0..n).map(|j| ss.a[(i, j)] * x[j]).sum::<f64>()
                    + (0..r.len()).map(|j| ss.b[(i, j)] * r[j]).sum::<f64>()
            })
            .collect()
    };
    let dt = h / substeps as f64;
    let mut x = x.to_vec();
    for _ in 0..substeps {
        let k1 = f(&x);
        let x2: Vec<f64> = (0..n).map(|i| x[i] + 0.5 * dt * k1[i]).collect();
        let k2 = f(&x2);
        let x3: Vec<f64> = (0..n).map(|i| x[i] + 0.5 * dt * k2[i]).collect();
        let k3 = f(&x3);
        let x4: Vec<f64> = (0..n).map(|i| x[i] + dt * k3[i]).collect();
        let k4 = f(&x4);
        for i in 0..n {
            x[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
    }
    x
}

#[test]
fn exact_step_equals_fine_rk4() {
    let model = common::oscillator();
    for mu in [0.1, 0.4] {
        let p = common::at_mu(mu);
        let ss = StateSpace::new(&model, &p).unwrap();
        let mut sim = Simulator::new();
        let x0 = [1e-6, -2e-6, 3e-3, 1e-3];
        let r = [2e-6];
        let h = 1e-3;
        sim.set_state(x0.to_vec());
        assert!(sim.step(&model, &p, &r, h).unwrap());
        assert!(sim.is_modal(), "{:?}", sim.modal_sizes());
        let exact = sim.state();
        let reference = rk4(&ss, &x0, &r, h, 20_000);
        let scale = reference.iter().map(|v| v.abs()).fold(0.0, f64::max);
        for (a, b) in exact.iter().zip(&reference) {
            assert!((a - b).abs() < 1e-8 * scale, "mu {mu}: {a} vs {b}");
        }
    }
}

/// The state carried from one parameter point to another (a change of μ between steps) leaves
/// the modal coordinates of the first point as the state it represents, and returning to a point
/// seen before reuses its decomposition: after each of four steps alternating between two points
/// the state equals the fine RK4 integrations in sequence, the second visit of each point finds
/// it kept, and its spectrum is the one a fresh simulator computes.
#[test]
fn alternating_points_are_kept_and_stay_exact() {
    let model = common::oscillator();
    let (p1, p2) = (common::at_mu(0.1), common::at_mu(0.4));
    let (ss1, ss2) = (
        StateSpace::new(&model, &p1).unwrap(),
        StateSpace::new(&model, &p2).unwrap(),
    );
    let mut sim = Simulator::without_updates();
    let x0 = [1e-6, -2e-6, 3e-3, 1e-3];
    let (r, h) = ([2e-6], 1e-3);
    sim.set_state(x0.to_vec());
    let mut reference = x0.to_vec();
    for (k, (p, ss)) in [(&p1, &ss1), (&p2, &ss2), (&p1, &ss1), (&p2, &ss2)]
        .into_iter()
        .enumerate()
    {
        assert!(sim.step(&model, p, &r, h).unwrap());
        assert_eq!(sim.kept_points(), k.min(1), "step {k}");
        reference = rk4(ss, &reference, &r, h, 20_000);
        let scale = reference.iter().map(|v| v.abs()).fold(0.0, f64::max);
        for (a, b) in sim.state().iter().zip(&reference) {
            assert!((a - b).abs() < 1e-8 * scale, "step {k}: {a} vs {b}");
        }
    }
    let kept = sim.prepare(&model, &p1).unwrap().clone();
    let fresh = Simulator::new().prepare(&model, &p1).unwrap().clone();
    assert_eq!(
        kept.min_effective_damping_ratio,
        fresh.min_effective_damping_ratio
    );
    assert_eq!(kept.modes.len(), fresh.modes.len());
}

/// A master that changes μ (or stops the wheels sliding) at every step: after the first point,
/// prepared in full, each new point is a contact update stepped in the base's modal coordinates,
/// and after every step the state (and the contact force) equals the fine RK4 integration of
/// that point's state matrix in sequence; the update's spectrum is the one the full
/// preparation of the same point gives.
#[test]
fn contact_updates_step_like_fine_rk4() {
    let model = common::oscillator();
    let mut points: Vec<_> = [0.1, 0.4, 0.25, 0.3, 0.05]
        .iter()
        .map(|&mu| common::at_mu(mu))
        .collect();
    let mut rolling = common::at_mu(0.3);
    rolling.sliding = 0.0;
    points.push(rolling);
    let mut sim = Simulator::new();
    let x0 = [1e-6, -2e-6, 3e-3, 1e-3];
    let (r, h) = ([2e-6], 1e-3);
    sim.set_state(x0.to_vec());
    let mut reference = x0.to_vec();
    for (k, p) in points.iter().enumerate() {
        let ss = StateSpace::new(&model, p).unwrap();
        assert!(sim.step(&model, p, &r, h).unwrap());
        assert_eq!(sim.is_update(), k > 0, "step {k}");
        reference = rk4(&ss, &reference, &r, h, 20_000);
        let scale = reference.iter().map(|v| v.abs()).fold(0.0, f64::max);
        for (a, b) in sim.state().iter().zip(&reference) {
            assert!((a - b).abs() < 1e-8 * scale, "step {k}: {a} vs {b}");
        }
        let force = ss.outputs(&reference, &r)[0];
        let got = sim.outputs(&r)[0];
        assert!(
            (got - force).abs() < 1e-7 * force.abs().max(1.0),
            "step {k}: {got} vs {force}"
        );
        let updated = sim.prepare(&model, p).unwrap().clone();
        let full = Simulator::without_updates().prepare(&model, p).unwrap().clone();
        assert_eq!(updated.modes.len(), full.modes.len(), "step {k}");
        // As sets: a flutter pair has one frequency.
        let value = |m: &wheelrail_solver::reduced::ReducedMode| num_complex::Complex64::new(m.real, m.imag);
        for u in &updated.modes {
            let gap = full
                .modes
                .iter()
                .map(|f| (value(f) - value(u)).norm() / value(f).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                gap < 1e-9,
                "step {k}: {} is {gap:.1e} from the full spectrum",
                value(u)
            );
        }
    }
}

/// Without sliding μ does not enter the dynamics, so two such points are one.
#[test]
fn points_without_sliding_differ_by_mu_only_in_name() {
    let model = common::oscillator();
    let (mut a, mut b) = (common::at_mu(0.1), common::at_mu(0.4));
    a.sliding = 0.0;
    b.sliding = 0.0;
    let mut sim = Simulator::new();
    let sa = sim.prepare(&model, &a).unwrap().clone();
    let sb = sim.prepare(&model, &b).unwrap().clone();
    assert_eq!(sim.kept_points(), 0);
    let fresh = Simulator::new().prepare(&model, &b).unwrap().clone();
    assert_eq!(sa.max_growth_rate, fresh.max_growth_rate);
    assert_eq!(sb.max_growth_rate, fresh.max_growth_rate);
    let sliding = Simulator::new()
        .prepare(&model, &common::at_mu(0.4))
        .unwrap()
        .clone();
    assert!(
        sliding.max_growth_rate > sb.max_growth_rate,
        "friction must matter when sliding"
    );
}

/// Log-slope of the envelope (local maxima of |y|) between t0 and t1.
fn envelope_rate(model: &wheelrail_solver::reduced::ReducedModel, mu: f64, t0: f64, t1: f64) -> f64 {
    let p = common::at_mu(mu);
    let mut sim = Simulator::new();
    let h = 2e-5;
    sim.set_state(vec![1e-6, 0.0, 0.0, 0.0]);
    let (mut t, mut ys) = (0.0, Vec::new());
    while t < t1 {
        assert!(sim.step(model, &p, &[0.0], h).unwrap());
        t += h;
        ys.push((t, sim.outputs(&[0.0])[0].abs()));
    }
    let peaks: Vec<(f64, f64)> = ys
        .windows(3)
        .filter(|w| w[1].1 > w[0].1 && w[1].1 >= w[2].1 && w[1].0 >= t0)
        .map(|w| w[1])
        .collect();
    let (first, last) = (peaks[0], peaks[peaks.len() - 1]);
    (last.1.ln() - first.1.ln()) / (last.0 - first.0)
}

#[test]
fn free_response_grows_at_max_re_lambda_when_unstable() {
    let model = common::oscillator();
    let mu = 0.4;
    let expected = common::analytic(mu)
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(expected > 50.0, "test case must be unstable: {expected}");
    let rate = envelope_rate(&model, mu, 0.01, 0.04);
    assert!(
        (rate - expected).abs() < 0.02 * expected,
        "envelope {rate} vs max Re λ {expected}"
    );
}

#[test]
fn free_response_decays_when_stable() {
    let model = common::oscillator();
    let mu = 0.1;
    let expected = common::analytic(mu)
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(expected < 0.0);
    let rate = envelope_rate(&model, mu, 0.01, 0.2);
    // Two close frequencies beat, so only the trend is asserted: the envelope decays at least as
    // fast as the slowest mode (e^{-1.9} over the window).
    assert!(rate < 0.5 * expected, "envelope {rate} vs {expected}");
}
