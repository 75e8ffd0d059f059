//! An FMU as a black-box [`StabilityModel`]: on the synthetic FMU (FMI 2 and FMI 3) the summary
//! and its finite-difference sensitivities agree with the same synthetic reduced model evaluated
//! directly, and the two FMI versions agree bit for bit.

mod common;

use wheelrail::adapters::ReducedStability;
use wheelrail::fmu_model::FmuStability;
use wheelrail::{Evaluation, ModelEvalError, StabilityModel};
use wheelrail_fmu::importer::Version;
use wheelrail_fmu::FmiVersion;

fn open(version: FmiVersion) -> FmuStability {
    FmuStability::open(common::fmu(version)).expect("open the synthetic FMU")
}

fn point(pairs: &[(&str, f64)]) -> Vec<(String, f64)> {
    pairs.iter().map(|(n, v)| (n.to_string(), *v)).collect()
}

/// Points across stable and unstable friction, and across the fastener box.
fn points() -> Vec<Vec<(String, f64)>> {
    vec![
        point(&[("mu", 0.1)]),
        point(&[("mu", 0.2), ("sliding", 1.0)]),
        point(&[("mu", 0.3), ("K_RV", 1.2e8), ("C_RL", 4.0e4)]),
        point(&[("mu", 0.45), ("K_RL", 7.0e6), ("C_RV", 2.0e5)]),
        point(&[
            ("mu", 0.6),
            ("wheel_load", 9.0e4),
            ("K_RV", 1.0e7),
            ("C_RL", 2.6e5),
        ]),
        point(&[("mu", 0.6), ("sliding", 0.0)]),
    ]
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs())
}

/// The reduced model's parameters at a point (the synthetic model's nominal values overridden).
fn params(p: &[(String, f64)]) -> wheelrail_solver::model::Parameters {
    let mut m = wheelrail_solver::model::Model {
        params: wheelrail_fmu::synthetic::reduced_model().nominal,
    };
    for (n, v) in p {
        m.set(n, *v).unwrap();
    }
    m.params
}

/// (a) The FMU's summary is the reduced model's spectrum, to 1e-9 relative: `ReducedModel::evaluate`
/// is the same computation as the FMU's, and the optimizer's adapter, which solves the quadratic
/// eigenproblem by another method, agrees to ~1e-12 (printed).
#[test]
fn summary_agrees_with_the_reduced_model_and_the_modes_reproduce_it() {
    let fmu = open(FmiVersion::V3);
    let reduced = wheelrail_fmu::synthetic::reduced_model();
    let adapter = ReducedStability::new(reduced.clone());
    for p in points() {
        let s = fmu.summary(&p).unwrap();
        let direct = reduced.evaluate(&params(&p)).unwrap();
        assert!(
            rel(s.min_zeta, direct.min_effective_damping_ratio) <= 1e-9,
            "{p:?}"
        );
        assert!(rel(s.max_growth, direct.max_growth_rate) <= 1e-9, "{p:?}");
        assert_eq!(s.unstable_count, direct.unstable_count, "{p:?}");
        let a = adapter.evaluate(&p, &[]).unwrap();
        let dominant = &a.modes[a.most_unstable().unwrap()];
        let scale = dominant.lambda.norm();
        eprintln!(
            "{p:?}: ζ_min {:.12e} vs {:.12e} (rel {:.1e}), max Re λ {:.12e} vs {:.12e} (rel {:.1e}, {:.1e}·|λ|)",
            s.min_zeta,
            a.min_zeta(),
            rel(s.min_zeta, a.min_zeta()),
            s.max_growth,
            a.max_growth(),
            rel(s.max_growth, a.max_growth()),
            (s.max_growth - a.max_growth()).abs() / scale
        );
        assert!(rel(s.min_zeta, a.min_zeta()) <= 1e-9, "{p:?}");
        assert!(rel(s.max_growth, a.max_growth()) <= 1e-9, "{p:?}");
        assert!((s.dominant_frequency_hz - dominant.frequency_hz()).abs() <= 1e-9 * s.dominant_frequency_hz);
        assert_eq!(s.unstable_count, a.unstable_count(), "{p:?}");
        // The evaluation's modes reproduce the FMU's summary exactly.
        let e = fmu.evaluate(&p, &[]).unwrap();
        assert_eq!(e.min_zeta(), s.min_zeta, "{p:?}: {:?}", e.modes);
        assert_eq!(e.max_growth(), s.max_growth, "{p:?}: {:?}", e.modes);
        assert_eq!(e.unstable_count(), s.unstable_count, "{p:?}: {:?}", e.modes);
        let d = &e.modes[e.most_unstable().unwrap()];
        assert!((d.frequency_hz() - s.dominant_frequency_hz).abs() <= 1e-12 * s.dominant_frequency_hz);
    }
}

/// The mode of `e` with the smallest ζ and the one with the largest Re λ.
fn worst(e: &Evaluation) -> (usize, usize) {
    let z = (0..e.modes.len())
        .min_by(|&a, &b| e.modes[a].zeta().total_cmp(&e.modes[b].zeta()))
        .unwrap();
    (z, e.most_unstable().unwrap())
}

/// Gap between the smallest and the second smallest ζ, and between the two largest Re λ.
fn gaps(e: &Evaluation) -> (f64, f64) {
    let mut z: Vec<f64> = e.modes.iter().map(|m| m.zeta()).collect();
    let mut g: Vec<f64> = e.modes.iter().map(|m| m.growth_rate()).collect();
    z.sort_by(f64::total_cmp);
    g.sort_by(|a, b| b.total_cmp(a));
    (z[1] - z[0], g[0] - g[1])
}

/// (b) Central differences of the FMU's ζ_min and max Re λ against the reduced model's analytic
/// dλ/dp of the mode that sets them, per unit of ln p (the scale of the step h = 1e-4). Their
/// error is h²/6 times the third derivative (~1e-9 relative here) plus the round-off of the
/// eigenvalues over 2h: they jitter by ~1e-14·|λ| from point to point, so ~1e-10·|λ| for
/// d Re λ/d ln p and ~1e-10 for dζ/d ln p. The tolerance is 1e-4 relative plus ten times that
/// floor (some fastener sensitivities of the synthetic model are as small as 1e-9 per unit
/// ln p). At each point the active mode is separated from the next by far more than the
/// stencil moves it.
#[test]
fn finite_differences_agree_with_the_analytic_sensitivities() {
    let fmu = open(FmiVersion::V2);
    let adapter = ReducedStability::new(wheelrail_fmu::synthetic::reduced_model());
    let wrt: Vec<String> = ["K_RV", "K_RL", "C_RV", "C_RL", "mu", "wheel_load"]
        .map(String::from)
        .to_vec();
    let h = fmu.rel_step;
    let mut compared = 0;
    for p in points()
        .into_iter()
        .filter(|p| !p.contains(&("sliding".into(), 0.0)))
    {
        let before = fmu.evaluations();
        let e = fmu.evaluate(&p, &wrt).unwrap();
        assert_eq!(
            fmu.evaluations() - before,
            1 + 2 * wrt.len(),
            "every FMU run is counted"
        );
        let a = adapter.evaluate(&p, &wrt).unwrap();
        let (fz, fg) = worst(&e);
        let (az, ag) = worst(&a);
        let (zeta_gap, growth_gap) = gaps(&a);
        let scale = a.modes[ag].lambda.norm();
        let dz_fmu = e.modes[fz].zeta_gradient().unwrap();
        let dz_an = a.modes[az].zeta_gradient().unwrap();
        let dg_fmu = e.modes[fg].growth_gradient().unwrap();
        let dg_an = a.modes[ag].growth_gradient().unwrap();
        for (i, name) in wrt.iter().enumerate() {
            let v = wheelrail::model::value_at(&fmu, &p, name).unwrap();
            let (zf, za) = (dz_fmu[i] * v, dz_an[i] * v);
            let (gf, ga) = (dg_fmu[i] * v, dg_an[i] * v);
            eprintln!(
                "{p:?} {name}: dζ/dln p fd {zf:.6e} analytic {za:.6e}; dRe λ/dln p fd {gf:.6e} analytic {ga:.6e}"
            );
            // No switch of the active mode inside the stencil ±2h.
            assert!(
                zeta_gap > 100.0 * 2.0 * h * za.abs(),
                "{p:?} {name}: ζ gap {zeta_gap}"
            );
            assert!(
                growth_gap > 100.0 * 2.0 * h * ga.abs(),
                "{p:?} {name}: Re λ gap {growth_gap}"
            );
            assert!(
                (zf - za).abs() <= 1e-4 * za.abs() + 1e-9,
                "{p:?} {name}: dζ {zf} vs {za}"
            );
            assert!(
                (gf - ga).abs() <= 1e-4 * ga.abs() + 1e-9 * scale,
                "{p:?} {name}: d Re λ {gf} vs {ga}"
            );
            compared += 1;
        }
    }
    assert_eq!(compared, 5 * wrt.len());
}

#[test]
fn both_fmi_versions_give_identical_evaluations() {
    let (a, b) = (open(FmiVersion::V2), open(FmiVersion::V3));
    assert_eq!((a.version(), b.version()), (Version::Fmi2, Version::Fmi3));
    assert_eq!(a.parameter_names(), b.parameter_names());
    let wrt = ["K_RL".to_string(), "C_RL".to_string()];
    for p in points() {
        assert_eq!(
            a.evaluate(&p, &wrt).unwrap(),
            b.evaluate(&p, &wrt).unwrap(),
            "{p:?}"
        );
    }
    assert_eq!(a.evaluations(), b.evaluations());
}

#[test]
fn parameters_ranges_and_refusals() {
    let fmu = open(FmiVersion::V3);
    let names = fmu.parameter_names();
    for n in [
        "K_RV",
        "K_RL",
        "C_RV",
        "C_RL",
        "K_SV",
        "K_SL",
        "C_SV",
        "C_SL",
        "mu",
        "sliding",
        "wheel_load",
    ] {
        assert!(names.iter().any(|m| m == n), "{n} in {names:?}");
    }
    // Outputs, the independent variable and the fixed parameter are not parameters.
    for n in ["time", "min_effective_damping_ratio", "initial_disturbance"] {
        assert!(!names.iter().any(|m| m == n), "{n}");
    }
    assert_eq!(fmu.default_value("K_RV"), Some(5.0e7));
    assert_eq!(fmu.default_value("sliding"), Some(1.0));
    assert_eq!(fmu.range("mu"), Some([0.0, 0.8]));
    let before = fmu.evaluations();
    match fmu.evaluate(&point(&[("mu", 0.9)]), &[]) {
        Err(ModelEvalError::OutOfRange { name, value, lo, hi }) => {
            assert_eq!((name.as_str(), value, lo, hi), ("mu", 0.9, 0.0, 0.8))
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        fmu.evaluate(&point(&[("no_such", 1.0)]), &[]),
        Err(ModelEvalError::UnknownParameter { .. })
    ));
    assert!(fmu
        .evaluate(&point(&[("mu", 0.3)]), &["sliding".to_string()])
        .is_err());
    // A bound reached through round-off of the design scaling is accepted as the bound.
    let [_, hi] = fmu.range("K_RV").unwrap();
    fmu.evaluate(&point(&[("K_RV", hi * (1.0 + 1e-15))]), &[])
        .unwrap();
    // At a bound the differences are one-sided and still counted.
    let mid = fmu.evaluations();
    fmu.evaluate(&point(&[("K_RV", hi)]), &["K_RV".to_string()])
        .unwrap();
    assert_eq!(fmu.evaluations() - mid, 3);
    assert!(fmu.evaluations() > before);
    // After an error the instance is reset and used again.
    let e = fmu.evaluate(&point(&[("mu", 0.3)]), &[]).unwrap();
    assert!(e.unstable_count() > 0);
}

#[test]
fn files_that_are_not_usable_fmus_are_refused() {
    let dir = common::temp_dir("bad");
    let missing = dir.join("missing.fmu");
    let e = FmuStability::open(&missing).unwrap_err().to_string();
    assert!(e.contains("missing.fmu"), "{e}");
    let not_zip = dir.join("text.fmu");
    std::fs::write(&not_zip, "not a zip").unwrap();
    assert!(FmuStability::open(&not_zip).is_err());
}
