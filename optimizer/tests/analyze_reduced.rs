//! `wheelrail analyze --reduced FILE` on the synthetic reduced model: its dλ/dp against central
//! differences of its own eigenvalues, its unstable counts on either side of the threshold that
//! `wheelrail threshold` finds, and its refusals (exit status 2, naming the key).

mod common;

use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output};

fn run(file: &Path, args: &[String]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wheelrail"))
        .arg("analyze")
        .arg("--reduced")
        .arg(file)
        .args(args)
        .output()
        .expect("run wheelrail")
}

/// The JSON of `analyze --reduced FILE --set NAME=VALUE... [extra]`.
fn analyze(file: &Path, sets: &[(&str, f64)], extra: &[&str]) -> Value {
    let mut args: Vec<String> = sets.iter().map(|(n, v)| format!("--set={n}={v:e}")).collect();
    args.extend(extra.iter().map(|s| s.to_string()));
    args.extend(["--json".to_string(), "-".to_string()]);
    let out = run(file, &args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

fn lambdas(report: &Value) -> Vec<(f64, f64)> {
    report["modes"]
        .as_array()
        .expect("modes")
        .iter()
        .map(|m| (m["real"].as_f64().unwrap(), m["imag"].as_f64().unwrap()))
        .collect()
}

/// The eigenvalue of `others` nearest to `l`, if it is clearly nearer than the second nearest.
fn nearest(l: (f64, f64), others: &[(f64, f64)]) -> Option<(f64, f64)> {
    let dist = |o: &(f64, f64)| (o.0 - l.0).hypot(o.1 - l.1);
    let mut sorted: Vec<&(f64, f64)> = others.iter().collect();
    sorted.sort_by(|a, b| dist(a).total_cmp(&dist(b)));
    match sorted.as_slice() {
        [first, second, ..] if dist(first) < 0.3 * dist(second) => Some(**first),
        [first] => Some(**first),
        _ => None,
    }
}

#[test]
fn sensitivities_match_central_differences_of_the_reported_eigenvalues() {
    let file = common::reduced_file();
    let mu = 0.15;
    let base = analyze(&file, &[("mu", mu)], &["--sensitivities"]);
    let nominal_k = base["parameters"]["K_RV"].as_f64().expect("K_RV");
    let mut checked = 0;
    for (name, value) in [("mu", mu), ("K_RV", nominal_k)] {
        let h = 1e-4 * value;
        let at = |v: f64| {
            let sets = if name == "mu" {
                vec![("mu", v)]
            } else {
                vec![("mu", mu), (name, v)]
            };
            lambdas(&analyze(&file, &sets, &[]))
        };
        let (plus, minus) = (at(value + h), at(value - h));
        for mode in base["modes"].as_array().unwrap() {
            if mode["near_coalescence"]
                .as_array()
                .is_some_and(|n| n.iter().any(|x| x == name))
            {
                continue;
            }
            let l = (mode["real"].as_f64().unwrap(), mode["imag"].as_f64().unwrap());
            let (Some(p), Some(m)) = (nearest(l, &plus), nearest(l, &minus)) else {
                continue;
            };
            let d = &mode["d_lambda"][name];
            let analytic = (d[0].as_f64().unwrap(), d[1].as_f64().unwrap());
            let fd = ((p.0 - m.0) / (2.0 * h), (p.1 - m.1) / (2.0 * h));
            // Rounding of λ itself, amplified by 1/h, bounds what a difference can resolve.
            let noise = 1e-10 * l.0.hypot(l.1) / h;
            let err = (fd.0 - analytic.0).hypot(fd.1 - analytic.1);
            assert!(
                err <= 2e-3 * analytic.0.hypot(analytic.1) + noise,
                "dλ/d{name} of the mode at {l:?}: analytic {analytic:?}, differences {fd:?}"
            );
            checked += 1;
        }
    }
    assert!(checked > 20, "only {checked} comparisons");
}

#[test]
fn unstable_counts_change_at_the_threshold_that_threshold_finds() {
    let file = common::reduced_file();
    let out = Command::new(env!("CARGO_BIN_EXE_wheelrail"))
        .args([
            "threshold",
            "--param",
            "mu",
            "--from",
            "0",
            "--to",
            "0.8",
            "--reduced",
        ])
        .arg(&file)
        .args(["--json", "-"])
        .output()
        .expect("run wheelrail threshold");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let t: Value = serde_json::from_slice(&out.stdout).expect("threshold JSON");
    let mu = t["threshold"].as_f64().expect("threshold");
    let below = analyze(&file, &[("mu", mu * (1.0 - 1e-3))], &[]);
    let above = analyze(&file, &[("mu", mu * (1.0 + 1e-3))], &[]);
    assert_eq!(below["unstable_count"], t["unstable_count"]["below"]);
    assert_eq!(above["unstable_count"], t["unstable_count"]["above"]);
    assert!(above["unstable_count"].as_u64() > below["unstable_count"].as_u64());
    let f = t["frequency_hz"].as_f64().unwrap();
    let crossing = above["modes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|m| m["unstable"] == true)
        .map(|m| m["frequency_hz"].as_f64().unwrap())
        .any(|g| (g - f).abs() <= 1e-3 * f);
    assert!(crossing, "no unstable mode near {f} Hz above μ = {mu}");
}

#[test]
fn refusals_name_the_key_and_exit_with_status_2() {
    let file = common::reduced_file();
    for (args, needle) in [
        (vec!["--set", "K_RV=1e12"], "K_RV"),
        (vec!["--set", "no_such_key=1"], "no_such_key"),
        (vec!["--set", "mu=-0.1"], "mu"),
        (vec!["--model", "examples/short_track.toml"], "--model"),
    ] {
        let args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
        let out = run(&file, &args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    let out = run(Path::new("/nonexistent/model.wrm"), &[]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent/model.wrm"));
}
