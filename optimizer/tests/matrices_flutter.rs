//! The two-DOF mode-coupling oscillator through `--matrices` (physics-reference §4.2):
//! M = mI, C = cI, K(μ) = [[k11, k12 − μk3], [k12, k22 + k3]], unstable exactly above
//! μ_c = [(a − d)² + 4k12² + 2c²(a + d)/m] / (4 k12 k3), a = k11, d = k22 + k3.

use std::process::Command;

fn write_oscillator(dir: &std::path::Path, m: f64, c: f64, k11: f64, k12: f64, k22: f64, k3: f64) {
    std::fs::create_dir_all(dir).unwrap();
    let sym = "%%MatrixMarket matrix coordinate real symmetric";
    std::fs::write(dir.join("M.mtx"), format!("{sym}\n2 2 2\n1 1 {m}\n2 2 {m}\n")).unwrap();
    std::fs::write(dir.join("C.mtx"), format!("{sym}\n2 2 2\n1 1 {c}\n2 2 {c}\n")).unwrap();
    std::fs::write(
        dir.join("K.mtx"),
        format!("{sym}\n2 2 3\n1 1 {k11}\n2 1 {k12}\n2 2 {}\n", k22 + k3),
    )
    .unwrap();
    std::fs::write(
        dir.join("Kf.mtx"),
        format!("%%MatrixMarket matrix coordinate real general\n2 2 1\n1 2 {k3}\n"),
    )
    .unwrap();
}

fn analyze(dir: &std::path::Path, mu: f64) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_wheelrail"))
        .args([
            "analyze",
            "--matrices",
            dir.to_str().unwrap(),
            "--band",
            "0.001:1000",
            "--json",
            "-",
        ])
        .arg("--set")
        .arg(format!("mu={mu}"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // With `--json -` stdout carries the JSON alone (the table goes to stderr).
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(String::from_utf8_lossy(&out.stderr).contains("f [Hz]"));
    serde_json::from_str(&text).expect("stdout is one JSON document")
}

#[test]
fn flutter_threshold_is_exact() {
    let (m, c, k11, k12, k22, k3) = (2.0, 0.4, 900.0, 150.0, 500.0, 300.0);
    let (a, d) = (k11, k22 + k3);
    let mu_c = ((a - d) * (a - d) + 4.0 * k12 * k12 + 2.0 * c * c * (a + d) / m) / (4.0 * k12 * k3);
    let dir = std::env::temp_dir().join(format!("wheelrail-hoffmann-{}", std::process::id()));
    write_oscillator(&dir, m, c, k11, k12, k22, k3);
    let below = analyze(&dir, mu_c * (1.0 - 1e-4));
    let above = analyze(&dir, mu_c * (1.0 + 1e-4));
    assert_eq!(below["unstable_count"], 0, "{below}");
    assert_eq!(above["unstable_count"], 1, "{above}");
    // Every eigenpair solves the full problem (the projection on all modes is exact).
    for mode in above["modes"].as_array().unwrap() {
        assert!(mode["residual"].as_f64().unwrap() < 1e-12, "{mode}");
    }
    // At the threshold the critical mode is neutral, λ = jω with ω² = (a + d)/(2m) exactly
    // (the imaginary part of det(−ω²M + jωC + K) vanishes only there).
    let at = analyze(&dir, mu_c);
    let critical = at["modes"]
        .as_array()
        .unwrap()
        .iter()
        .max_by(|x, y| {
            x["real"]
                .as_f64()
                .unwrap()
                .total_cmp(&y["real"].as_f64().unwrap())
        })
        .unwrap()
        .clone();
    let w_ref = ((a + d) / (2.0 * m)).sqrt();
    let w = critical["imag"].as_f64().unwrap();
    assert!((w - w_ref).abs() / w_ref < 1e-6, "{w} vs {w_ref}");
    assert!(
        critical["real"].as_f64().unwrap().abs() < 1e-8 * w_ref,
        "{critical}"
    );
    // One DOF damping-ratio convention: with c the pair is damped at ζ = -2Re/|Im| > 0 at μ = 0.
    let free = analyze(&dir, 0.0);
    for mode in free["modes"].as_array().unwrap() {
        let (re, im) = (mode["real"].as_f64().unwrap(), mode["imag"].as_f64().unwrap());
        let zeta = mode["effective_damping_ratio"].as_f64().unwrap();
        assert!((zeta + 2.0 * re / im.abs()).abs() < 1e-14);
        assert!(
            (re + c / (2.0 * m)).abs() < 1e-9,
            "proportional damping gives Re λ = -c/2m"
        );
    }
}
