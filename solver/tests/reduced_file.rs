//! Save/load of the reduced model, and refusal of points outside its box.

mod common;

use wheelrail_solver::reduced::{ReducedError, ReducedModel, FORMAT_VERSION};

#[test]
fn round_trip_is_bit_identical() {
    let model = common::oscillator();
    let dir = std::env::temp_dir().join(format!("wrm-roundtrip-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("m.wrm");
    model.save(&path).unwrap();
    let back = ReducedModel::load(&path).unwrap();
    assert_eq!(back, model);
    assert_eq!(back.to_bytes(), model.to_bytes());
    for j in 0..2 {
        for i in 0..2 {
            assert_eq!(
                model.stiffness_base[(i, j)].to_bits(),
                back.stiffness_base[(i, j)].to_bits()
            );
        }
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn wrong_magic_version_and_size_are_errors() {
    let bytes = common::oscillator().to_bytes();
    let mut bad = bytes.clone();
    bad[0] = b'X';
    assert!(matches!(
        ReducedModel::from_bytes(&bad),
        Err(ReducedError::BadMagic { .. })
    ));
    let mut v2 = bytes.clone();
    v2[8..12].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
    let e = ReducedModel::from_bytes(&v2).unwrap_err();
    assert_eq!(
        e,
        ReducedError::UnsupportedVersion {
            found: FORMAT_VERSION + 1,
            supported: FORMAT_VERSION
        }
    );
    assert!(e.to_string().contains("version 2"));
    for cut in [4, 15, 30, bytes.len() - 1] {
        let e = ReducedModel::from_bytes(&bytes[..cut]).unwrap_err();
        assert!(
            matches!(e, ReducedError::Size { .. } | ReducedError::BadMagic { .. }),
            "{cut}: {e}"
        );
    }
    let mut long = bytes.clone();
    long.push(0);
    assert!(matches!(
        ReducedModel::from_bytes(&long),
        Err(ReducedError::Size { .. })
    ));
    assert!(matches!(
        ReducedModel::load(std::path::Path::new("/nonexistent/x.wrm")),
        Err(ReducedError::Io { .. })
    ));
}

#[test]
fn points_outside_the_box_are_refused_by_name() {
    let model = common::oscillator();
    let e = model.evaluate(&common::at_mu(0.95)).unwrap_err();
    assert!(
        matches!(&e, ReducedError::OutOfBox { name, .. } if name == "mu"),
        "{e}"
    );
    assert!(
        e.to_string().contains("0.95") && e.to_string().contains("0.8"),
        "{e}"
    );
    let mut p = common::at_mu(0.3);
    p.K_RV *= 20.0;
    let e = model.evaluate(&p).unwrap_err();
    assert!(
        matches!(&e, ReducedError::OutOfBox { name, .. } if name == "K_RV"),
        "{e}"
    );
    let mut p = common::at_mu(0.3);
    p.wheel_load *= 2.0;
    assert!(matches!(model.evaluate(&p), Err(ReducedError::OutOfBox { name, .. }) if name == "wheel_load"));
    let mut p = common::at_mu(0.3);
    p.rail_length = 10.0;
    assert!(
        matches!(model.evaluate(&p), Err(ReducedError::FixedParameter { name, .. }) if name == "rail_length")
    );
    let mut p = common::at_mu(0.3);
    p.mu = f64::NAN;
    assert!(matches!(model.evaluate(&p), Err(ReducedError::NotFinite { .. })));
}

#[test]
fn spectrum_matches_the_analytic_oscillator() {
    let model = common::oscillator();
    for mu in [0.0, 0.1, 0.3, 0.5] {
        let s = model.evaluate(&common::at_mu(mu)).unwrap();
        let exact = common::analytic(mu);
        assert_eq!(s.modes.len(), 2, "mu {mu}");
        for l in exact {
            let near = s
                .modes
                .iter()
                .map(|m| ((m.real - l.re).powi(2) + (m.imag - l.im).powi(2)).sqrt())
                .fold(f64::INFINITY, f64::min);
            assert!(near < 1e-6 * l.norm(), "mu {mu}: {l} missing, off by {near}");
        }
        let max_re = exact[0].re.max(exact[1].re);
        assert!((s.max_growth_rate - max_re).abs() < 1e-6 * exact[0].norm());
        assert_eq!(s.unstable_count, exact.iter().filter(|l| l.re > 0.0).count());
    }
    let mut p = common::at_mu(0.5);
    p.sliding = 0.0;
    let s = model.evaluate(&p).unwrap();
    assert_eq!(s.unstable_count, 0, "no friction coupling without sliding");
}
