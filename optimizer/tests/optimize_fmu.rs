//! `wheelrail optimize --fmu`: the optimizer through the synthetic FMU as a black box, against
//! `--reduced` on the same synthetic model, for FMI 2 and FMI 3; and the FMUs and problems it
//! refuses with exit status 2.

mod common;

use std::process::Command;
use wheelrail_fmu::FmiVersion;

fn wheelrail(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_wheelrail"))
        .args(args)
        .output()
        .expect("run wheelrail");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// Runs `optimize … --json -` and parses stdout, which holds the JSON alone.
fn optimize(args: &[&str]) -> serde_json::Value {
    let mut all = vec!["optimize"];
    all.extend_from_slice(args);
    all.extend(["--json", "-"]);
    let (code, out, err) = wheelrail(&all);
    assert_eq!(code, 0, "{all:?}: {err}");
    assert!(err.contains("objective"), "the table goes to stderr: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("stdout is not JSON ({e}): {out}"))
}

/// A problem on which the synthetic model's objective responds to every design variable: the
/// growth rate of the unstable modes at two friction levels, over the built-in fastener box.
const GROWTH_PROBLEM: &str = r#"
[design]
names = ["K_RV", "K_RL", "C_RV", "C_RL"]
bounds = [[1.0e7, 5.0e8], [5.0e6, 2.5e8], [5000.0, 2.5e5], [5200.0, 2.6e5]]
log = true
initial = [5.0e7, 2.5e7, 2.0e4, 2.0e4]

[[scenario]]
mu = 0.2
sliding = true

[[scenario]]
mu = 0.3
sliding = true

[objective]
kind = "growth_rate"
"#;

fn write(dir: &std::path::Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / a.abs().max(b.abs())
}

/// `a` and `b` hold the same keys, strings and counts, and numbers within 1e-9 relative: the
/// FMU's contact updates start from the previous point's roots, so a point's result depends on
/// the points its instance saw before (the optimizer's threads share the points out differently
/// from run to run) at the level of the roots' convergence, about 1e-12. The stop reason quotes
/// numbers: its words are compared.
fn assert_same_result(a: &serde_json::Value, b: &serde_json::Value, at: &str) {
    use serde_json::Value;
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            assert_eq!(
                x.keys().collect::<Vec<_>>(),
                y.keys().collect::<Vec<_>>(),
                "keys at {at}"
            );
            for (k, v) in x {
                assert_same_result(v, &y[k], &format!("{at}/{k}"));
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "length at {at}");
            for (i, (u, v)) in x.iter().zip(y).enumerate() {
                assert_same_result(u, v, &format!("{at}/{i}"));
            }
        }
        (Value::Number(_), Value::Number(_)) => {
            let (u, v) = (f(a), f(b));
            assert!(u == v || rel(u, v) <= 1e-9, "{at}: {u} vs {v}");
        }
        (Value::String(x), Value::String(y)) if at.ends_with("stop_reason") => {
            let words = |s: &str| s.split(" (").next().unwrap_or("").to_string();
            assert_eq!(words(x), words(y), "{at}");
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

fn f(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// (c), (d): through the FMU the optimization improves the objective and ends where the reduced
/// model's own (analytic sensitivities, every mode) ends, for FMI 2 and FMI 3 alike (to 1e-9:
/// see [`assert_same_result`]).
///
/// On this problem the worst case falls monotonically towards one vertex of the box (fasteners
/// soft, damping high), and both runs stop on that vertex. The design values are the bounds to
/// the accuracy of the subproblem solver, an interior-point method that leaves an active bound
/// slightly inside (measured up to 2e-8 in the unit variable, 8e-8 relative in x): 1e-6 relative
/// is asked, where the objective's slope makes the difference ~1e-9 of it. The objectives agree to the accuracy of the two eigensolvers, 1e-9 relative (~1e-10
/// measured): the FMU evaluates the same reduced model through its companion matrix, the
/// adapter through the quadratic eigenproblem. The FMU pays 1 + 2n runs per point for its n = 4
/// differences.
#[test]
fn fmu_optimum_matches_the_reduced_model_and_both_fmi_versions_agree() {
    let dir = common::temp_dir("problem");
    let problem = write(&dir, "growth.toml", GROWTH_PROBLEM);
    let wrm = common::reduced_file();
    let fmu3 = common::fmu(FmiVersion::V3).display().to_string();
    let fmu2 = common::fmu(FmiVersion::V2).display().to_string();
    let a = optimize(&["--fmu", &fmu3, "--problem", &problem]);
    let b = optimize(&["--fmu", &fmu2, "--problem", &problem]);
    let r = optimize(&[
        "--reduced",
        wrm.to_str().unwrap(),
        "--problem",
        &problem,
        "--no-full-check",
    ]);
    assert_same_result(&a, &b, "");
    let (f0, f1) = (f(&a["initial"]["objective"]), f(&a["optimum"]["objective"]));
    eprintln!(
        "FMU: {f0} -> {f1} in {} evaluations; reduced: {} -> {} in {} evaluations",
        a["evaluations"], r["initial"]["objective"], r["optimum"]["objective"], r["evaluations"]
    );
    assert!(f1 < f0 - 1e-3 * f0.abs(), "{f0} -> {f1}");
    assert!(rel(f0, f(&r["initial"]["objective"])) <= 1e-9);
    assert!(rel(f1, f(&r["optimum"]["objective"])) <= 1e-9, "{a}\n{r}");
    for (name, bounds) in a["bounds"].as_object().unwrap() {
        let (x, y) = (
            f(&a["optimum"]["parameters"][name]),
            f(&r["optimum"]["parameters"][name]),
        );
        assert!(rel(x, y) <= 1e-6, "{name}: {x} vs {y}");
        let [lo, hi] = [f(&bounds[0]), f(&bounds[1])];
        assert!(
            rel(x, lo) <= 1e-6 || rel(x, hi) <= 1e-6,
            "{name} = {x} on a bound"
        );
    }
    assert_eq!(a["converged"], true);
    assert_eq!(a["objective_kind"], "growth_rate");
    let evals = a["evaluations"].as_u64().unwrap();
    let iterations = a["iterations"].as_u64().unwrap();
    assert!(evals >= 2 * (1 + 2 * 4), "{evals}");
    assert_eq!(evals % (1 + 2 * 4), 0, "whole points of 2 scenarios × 9 FMU runs");
    assert!(iterations >= 1);
    assert!(a["full_model_check"]["skipped"]
        .as_str()
        .is_some_and(|s| s.contains("FMU")));
    assert!(r["full_model_check"].is_null());
    let history: Vec<f64> = a["history"].as_array().unwrap().iter().map(f).collect();
    assert!(history.windows(2).all(|w| w[1] <= w[0]), "{history:?}");
}

/// Without a problem file the built-in problem runs through an FMU without its rail-deflection
/// constraint, which needs wheelrail's finite-element track.
#[test]
fn built_in_problem_runs_without_the_deflection_constraint() {
    let fmu = common::fmu(FmiVersion::V3).display().to_string();
    let v = optimize(&["--fmu", &fmu]);
    assert_eq!(v["objective_kind"], "damping_ratio");
    assert_eq!(v["scenarios"].as_array().unwrap().len(), 4);
    assert!(v["optimum"].get("constraints").is_none(), "{v}");
    assert!(f(&v["optimum"]["objective"]) <= f(&v["initial"]["objective"]));
    assert!(v["full_model_check"]["skipped"].is_string());
}

#[track_caller]
fn refused(args: &[&str], must_contain: &[&str]) {
    let (code, _, err) = wheelrail(args);
    assert_eq!(code, 2, "{args:?} should exit with status 2, stderr: {err}");
    for s in must_contain {
        assert!(err.contains(s), "{args:?}: stderr `{err}` should mention `{s}`");
    }
    assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
}

#[test]
fn bad_fmus_and_problems_are_refused_with_status_2() {
    let dir = common::temp_dir("refused");
    let missing = dir.join("missing.fmu").display().to_string();
    refused(&["optimize", "--fmu", &missing], &["missing.fmu"]);
    let text = dir.join("text.fmu");
    std::fs::write(&text, "not a zip").unwrap();
    refused(
        &["optimize", "--fmu", text.to_str().unwrap()],
        &["text.fmu", "unpack"],
    );
    // A zip without modelDescription.xml, and one whose description is not an FMU's.
    let write_zip = |name: &str, entries: &[(&str, &str)]| {
        use std::io::Write;
        let path = dir.join(name);
        let mut z = zip::ZipWriter::new(std::fs::File::create(&path).unwrap());
        for (entry, body) in entries {
            z.start_file(*entry, zip::write::SimpleFileOptions::default())
                .unwrap();
            z.write_all(body.as_bytes()).unwrap();
        }
        z.finish().unwrap();
        path.display().to_string()
    };
    let empty = write_zip("empty.fmu", &[("readme.txt", "hello")]);
    refused(
        &["optimize", "--fmu", &empty],
        &["empty.fmu", "modelDescription.xml"],
    );
    let me = write_zip(
        "me.fmu",
        &[(
            "modelDescription.xml",
            r#"<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g"><ModelExchange modelIdentifier="m"/><ModelVariables/></fmiModelDescription>"#,
        )],
    );
    refused(&["optimize", "--fmu", &me], &["me.fmu", "CoSimulation"]);
    // A Co-Simulation FMU without the outputs the optimizer reads (and without a library).
    let other = write_zip(
        "other.fmu",
        &[(
            "modelDescription.xml",
            r#"<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="t"><CoSimulation modelIdentifier="m"/><ModelVariables><Float64 name="x" valueReference="1" causality="output"/></ModelVariables></fmiModelDescription>"#,
        )],
    );
    refused(&["optimize", "--fmu", &other], &["other.fmu"]);

    let fmu = common::fmu(FmiVersion::V2).display().to_string();
    refused(
        &["optimize", "--fmu", &fmu, "--reduced", "x.wrm"],
        &["--reduced", "cannot be used with"],
    );
    refused(
        &["optimize", "--fmu", &fmu, "--set", "mu=0.3"],
        &["cannot be used with"],
    );
    let with_constraint = write(
        &dir,
        "constraint.toml",
        &format!("{GROWTH_PROBLEM}\n[constraints]\nrail_deflection_mm = [0.5, 2.0]\n"),
    );
    refused(
        &["optimize", "--fmu", &fmu, "--problem", &with_constraint],
        &["rail_deflection_mm", "--reduced"],
    );
    let unknown = write(
        &dir,
        "unknown.toml",
        &GROWTH_PROBLEM.replace("mu = 0.3", "mu = 0.3\nrail_length = 30.0"),
    );
    refused(
        &["optimize", "--fmu", &fmu, "--problem", &unknown],
        &["rail_length", "scenario 2", "K_RV"],
    );
    let wide = write(
        &dir,
        "wide.toml",
        &GROWTH_PROBLEM.replace("[1.0e7, 5.0e8]", "[1.0e6, 5.0e8]"),
    );
    refused(
        &["optimize", "--fmu", &fmu, "--problem", &wide],
        &["K_RV", "1000000", "range"],
    );
    let friction = write(
        &dir,
        "friction.toml",
        &GROWTH_PROBLEM.replace("mu = 0.3", "mu = 0.95"),
    );
    refused(
        &["optimize", "--fmu", &fmu, "--problem", &friction],
        &["scenario 2", "mu", "0.95"],
    );
}
