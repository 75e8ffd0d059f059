//! The FMU's dynamics after contact changes on a model whose truncation removes roots: the
//! contact-update path (the state in the base's modal coordinates, the removed roots projected
//! out) and the full preparation of every point (an eigen-solve of each state matrix) step the
//! same truncated dynamics.

use wheelrail_fmu::synthetic::reduced_model_of_size;
use wheelrail_solver::model::Parameters;
use wheelrail_solver::reduced::{ReducedModel, Simulator};

/// The synthetic model of 40 coordinates truncated at 1 kHz (its modes run from 40 Hz to 2 kHz,
/// so the truncation removes the upper part of the spectrum) and its points by μ, sliding and
/// the wheel load's share of nominal.
fn truncated_model() -> (ReducedModel, impl Fn(f64, bool, f64) -> Parameters) {
    let mut model = reduced_model_of_size(40);
    model.nominal.basis_hz = 1000.0;
    let nominal = model.nominal.clone();
    let at = move |mu: f64, sliding: bool, load: f64| {
        let mut p = nominal.clone();
        p.mu = mu;
        p.sliding = f64::from(u8::from(sliding));
        p.wheel_load = nominal.wheel_load * load;
        p
    };
    (model, at)
}

/// A state with every coordinate excited.
fn spread_state(n: usize) -> Vec<f64> {
    (0..2 * n)
        .map(|i| {
            if i < n {
                1e-7 * ((i as f64) * 0.7).sin()
            } else {
                1e-4 * ((i as f64) * 1.3).cos()
            }
        })
        .collect()
}

/// The largest difference of the states of `a` and `b`, relative to the largest entry of b's.
fn state_difference(a: &Simulator, b: &Simulator) -> f64 {
    let (a, b) = (a.state(), b.state());
    let scale = b.iter().map(|v| v.abs()).fold(0.0, f64::max);
    a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / scale
}

#[test]
fn contact_updates_step_the_truncated_dynamics_of_the_full_preparation() {
    let (model, at) = truncated_model();
    let points = [
        at(0.3, true, 1.0),
        at(0.32, true, 1.0),
        at(0.5, true, 1.0),
        at(0.1, true, 1.0),
        at(0.3, false, 1.0),
        at(0.3, true, 1.1),
        at(0.31, true, 0.9),
    ];
    let x0 = spread_state(model.size());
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
        let error = state_difference(&fast, &full);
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

#[test]
fn a_held_contact_update_steps_in_its_modal_form_like_the_full_preparation() {
    let (model, at) = truncated_model();
    let (start, held, other) = (at(0.3, true, 1.0), at(0.45, true, 1.1), at(0.2, true, 1.0));
    let r = [1e-6, -2e-6, 5e-7, 0.0];
    let h = 2e-4;
    let mut fast = Simulator::new();
    let mut full = Simulator::without_updates();
    fast.set_state(spread_state(model.size()));
    full.set_state(spread_state(model.size()));
    let both = |fast: &mut Simulator, full: &mut Simulator, p: &Parameters, steps: usize| {
        for _ in 0..steps {
            assert!(fast.step(&model, p, &r, h).unwrap());
            assert!(full.step(&model, p, &r, h).unwrap());
        }
    };
    both(&mut fast, &mut full, &start, 2);
    both(&mut fast, &mut full, &held, 1);
    assert!(
        matches!(fast.update_form(), Some(Err(_))),
        "the first steps take the series"
    );
    // Long enough for the form to be built (beside the first 1024 series steps), checked,
    // entered (over at most 33 more) and used.
    for block in 0..55 {
        both(&mut fast, &mut full, &held, 20);
        let error = state_difference(&fast, &full);
        assert!(
            error < 1e-8,
            "after {} steps: state differs by {error:.1e}",
            20 * (block + 1)
        );
        let (fa, fb) = (fast.outputs(&r), full.outputs(&r));
        for (c, (x, y)) in fa.iter().zip(&fb).enumerate() {
            assert!((x - y).abs() < 1e-7 * y.abs().max(1.0), "contact {c}: {x} vs {y}");
        }
    }
    let Some(Ok(roots)) = fast.update_form() else {
        panic!("no modal form after 1100 steps: {:?}", fast.update_form());
    };
    assert!(fast.in_update_form(), "the state entered the form");
    // One root per conjugate pair below the truncation (40 coordinates: at most 40).
    assert!(roots > 0 && roots <= model.size(), "{roots} roots");
    // A state set from outside (an FMU state restored) enters the form again, over at most 33
    // steps (the first, 32 shares of the coordinates, the last of them in the form).
    let x = fast.state();
    fast.set_state(x);
    both(&mut fast, &mut full, &held, 1);
    assert!(!fast.in_update_form(), "the entry starts afresh");
    both(&mut fast, &mut full, &held, 32);
    assert!(fast.in_update_form(), "the state entered the form again");
    assert!(state_difference(&fast, &full) < 1e-8);
    assert_eq!(fast.update_forms_built(), 1);
    // Leaving the point and coming back: the state leaves the form, steps by the series again at
    // first, then enters the form kept from the first visit (not built again).
    both(&mut fast, &mut full, &other, 3);
    both(&mut fast, &mut full, &held, 10);
    assert!(matches!(fast.update_form(), Some(Ok(_))));
    assert!(state_difference(&fast, &full) < 1e-8);
    both(&mut fast, &mut full, &held, 10);
    assert!(!fast.in_update_form(), "a return steps by the series at first");
    both(&mut fast, &mut full, &held, 1100);
    assert!(fast.in_update_form(), "then enters the kept form");
    let error = state_difference(&fast, &full);
    assert!(error < 1e-8, "after a return: state differs by {error:.1e}");
    assert_eq!(
        fast.update_forms_built(),
        1,
        "the kept form is entered, not built again"
    );
}

#[test]
fn modal_forms_built_beside_the_steps_give_the_results_of_forms_built_in_place() {
    let (model, at) = truncated_model();
    let (start, held) = (at(0.3, true, 1.0), at(0.45, true, 1.1));
    let r = [1e-6, -2e-6, 5e-7, 0.0];
    let h = 2e-4;
    let mut beside = Simulator::new();
    let mut in_place = Simulator::new().without_background_builds();
    for sim in [&mut beside, &mut in_place] {
        sim.set_state(spread_state(model.size()));
        assert!(sim.step(&model, &start, &r, h).unwrap());
    }
    let mut copy = None;
    for k in 0..1100 {
        for sim in [&mut beside, &mut in_place] {
            assert!(sim.step(&model, &held, &r, h).unwrap());
        }
        if k == 100 {
            // A copy taken while the form is being built builds its own when it needs it.
            copy = Some(beside.clone());
        }
        if let Some(copy) = copy.as_mut().filter(|_| k > 100) {
            assert!(copy.step(&model, &held, &r, h).unwrap());
        }
    }
    assert!(
        matches!(beside.update_form(), Some(Ok(_))),
        "{:?}",
        beside.update_form()
    );
    assert!(beside.in_update_form() && in_place.in_update_form());
    assert_eq!(beside.update_forms_built(), 1);
    assert_eq!(in_place.update_forms_built(), 1);
    let copy = copy.expect("copied");
    // The same form entered at the same step: identical states, not merely close ones.
    assert_eq!(beside.state(), in_place.state());
    assert_eq!(copy.state(), in_place.state());
    assert_eq!(beside.outputs(&r), in_place.outputs(&r));
}
