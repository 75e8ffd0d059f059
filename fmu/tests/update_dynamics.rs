//! The FMU's dynamics after contact changes on a model whose truncation removes roots: the
//! contact-update path (the state in the base's modal coordinates, the removed roots projected
//! out) and the full preparation of every point (an eigen-solve of each state matrix) step the
//! same truncated dynamics.

use wheelrail_fmu::synthetic::reduced_model_of_size;
use wheelrail_solver::reduced::Simulator;

#[test]
fn contact_updates_step_the_truncated_dynamics_of_the_full_preparation() {
    let mut model = reduced_model_of_size(40);
    // Modes from 40 Hz to 2 kHz: a truncation at 1 kHz removes the upper part of the spectrum.
    model.nominal.basis_hz = 1000.0;
    let nominal = model.nominal.clone();
    let at = |mu: f64, sliding: bool, load: f64| {
        let mut p = nominal.clone();
        p.mu = mu;
        p.sliding = f64::from(u8::from(sliding));
        p.wheel_load = nominal.wheel_load * load;
        p
    };
    let points = [
        at(0.3, true, 1.0),
        at(0.32, true, 1.0),
        at(0.5, true, 1.0),
        at(0.1, true, 1.0),
        at(0.3, false, 1.0),
        at(0.3, true, 1.1),
        at(0.31, true, 0.9),
    ];
    let n = model.size();
    let x0: Vec<f64> = (0..2 * n)
        .map(|i| {
            if i < n {
                1e-7 * ((i as f64) * 0.7).sin()
            } else {
                1e-4 * ((i as f64) * 1.3).cos()
            }
        })
        .collect();
    let r = [1e-6, -2e-6, 5e-7, 0.0];
    let h = 2e-4;
    let mut fast = Simulator::new();
    let mut full = Simulator::without_updates();
    fast.set_state(x0.clone());
    full.set_state(x0);
    for (k, p) in points.iter().enumerate() {
        for _ in 0..3 {
            assert!(fast.step(&model, p, &r, h).unwrap());
            assert!(full.step(&model, p, &r, h).unwrap());
        }
        assert_eq!(fast.is_update(), k > 0, "point {k}");
        if k > 0 {
            let removed = fast.update_removed().unwrap();
            assert!(removed > 0, "point {k}: the truncation removes no root");
        }
        let (a, b) = (fast.state(), full.state());
        let scale = b.iter().map(|v| v.abs()).fold(0.0, f64::max);
        let error = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / scale;
        assert!(error < 1e-8, "point {k}: state differs by {error:.1e} (relative)");
        let (fa, fb) = (fast.outputs(&r), full.outputs(&r));
        for (c, (x, y)) in fa.iter().zip(&fb).enumerate() {
            assert!(
                (x - y).abs() < 1e-7 * y.abs().max(1.0),
                "point {k}, contact {c}: {x} vs {y}"
            );
        }
        let (sa, sb) = (
            fast.prepare(&model, p).unwrap().clone(),
            full.prepare(&model, p).unwrap().clone(),
        );
        assert_eq!(sa.unstable_count, sb.unstable_count, "point {k}");
        let relative = (sa.max_growth_rate - sb.max_growth_rate).abs() / sb.max_growth_rate.abs().max(1.0);
        assert!(
            relative < 1e-8,
            "point {k}: growth {} vs {}",
            sa.max_growth_rate,
            sb.max_growth_rate
        );
    }
}
