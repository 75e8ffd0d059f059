//! Invalid input is refused before any work with exit status 2 and a message naming the key,
//! the value and what is allowed; the default model file round-trips.

use std::process::Command;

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

fn write_temp(name: &str, text: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("wheelrail-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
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
fn default_file_parses_back_to_the_defaults() {
    let (code, text, _) = wheelrail(&["model", "--print-default"]);
    assert_eq!(code, 0);
    assert!(text.contains("K_RV = 5e7") && text.contains("mu = 0.4"), "{text}");
    let model = wheelrail_solver::model::Model::from_toml_str(&text).expect("default file parses");
    assert_eq!(model, wheelrail_solver::model::Model::default());
}

#[test]
fn bad_values_are_refused_with_key_value_and_range() {
    refused(&["model", "--set", "nu=0.5"], &["nu", "0.5", "< 0.5"]);
    refused(&["model", "--set", "mu=-0.1"], &["mu", "-0.1"]);
    refused(&["model", "--set", "K_RV=-1"], &["K_RV", "-1", ">= 0"]);
    refused(&["model", "--set", "K_RV=nan"], &["K_RV", "NaN"]);
    refused(&["model", "--set", "C_SV=inf"], &["C_SV", "inf"]);
    refused(
        &["model", "--set", "band_lo_hz=1500"],
        &["band_lo_hz", "1500", "band_hi_hz"],
    );
    refused(
        &["model", "--set", "rail_element_length=0.5"],
        &["rail_element_length", "too coarse"],
    );
    refused(&["model", "--set", "no_such=1"], &["no_such", "known parameters"]);
    refused(&["model", "--set", "mu"], &["NAME=VALUE"]);
    refused(&["analyze", "--set", "nu=0.7"], &["nu"]);
}

#[test]
fn bad_model_files_are_refused() {
    let unknown = write_temp("unknown.toml", "[contact]\nmuu = 0.3\n");
    refused(
        &["model", "--model", unknown.to_str().unwrap()],
        &["muu", "contact", "allowed keys"],
    );
    let section = write_temp("section.toml", "[contacts]\nmu = 0.3\n");
    refused(
        &["model", "--model", section.to_str().unwrap()],
        &["contacts", "allowed sections"],
    );
    let kind = write_temp("kind.toml", "[contact]\nsliding = 3\n");
    refused(
        &["model", "--model", kind.to_str().unwrap()],
        &["sliding", "true or false"],
    );
    let syntax = write_temp("syntax.toml", "[contact\nmu = \n");
    refused(&["model", "--model", syntax.to_str().unwrap()], &["TOML"]);
    refused(&["model", "--model", "/nonexistent/model.toml"], &["cannot read"]);
    let ok = write_temp("ok.toml", "[contact]\nmu = 0.3\n[fastener]\nK_RV = 1e8\n");
    let (code, text, _) = wheelrail(&["model", "--model", ok.to_str().unwrap()]);
    assert_eq!(code, 0);
    let json: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(json["mu"], 0.3);
    assert_eq!(json["K_RV"], 1e8);
}

#[test]
fn malformed_matrix_files_are_refused() {
    let dir = std::env::temp_dir().join(format!("wheelrail-badmtx-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("M.mtx"),
        "%%MatrixMarket matrix coordinate real symmetric\n2 2 2\n1 1 1\n2 2 1\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("K.mtx"),
        "%%MatrixMarket matrix coordinate real general\n2 2 2\n1 2 1\n3 1 1\n",
    )
    .unwrap();
    std::fs::write(
        dir.join("Kf.mtx"),
        "%%MatrixMarket matrix coordinate real general\n2 2 0\n",
    )
    .unwrap();
    refused(
        &["analyze", "--matrices", dir.to_str().unwrap()],
        &["K.mtx", "line 4", "outside"],
    );
    std::fs::write(
        dir.join("K.mtx"),
        "%%MatrixMarket matrix coordinate real general\n2 2 1\n1 2 1\n",
    )
    .unwrap();
    refused(
        &["analyze", "--matrices", dir.to_str().unwrap()],
        &["K.mtx", "symmetric"],
    );
}

#[test]
fn set_overrides_are_checked_together_whatever_their_order() {
    let shrink = ["rail_length=6", "bogie_spacing=2.6", "wheelbase=1.2"];
    for first in 0..shrink.len() {
        let mut args = vec!["model"];
        for k in 0..shrink.len() {
            args.extend(["--set", shrink[(first + k) % shrink.len()]]);
        }
        let (code, text, err) = wheelrail(&args);
        assert_eq!(code, 0, "{args:?}: {err}");
        assert!(text.contains("\"rail_length\": 6.0"), "{text}");
    }
    // The combination is still checked: wheels beyond the rail ends are refused.
    refused(
        &["model", "--set", "bogie_spacing=2.6", "--set", "rail_length=3"],
        &["rail_length"],
    );
}

/// Parameter values a command would evaluate outside the reduced model's box, or unknown
/// parameter names, are refused before the (long) full analysis that builds the reduced model.
#[test]
fn sweep_threshold_and_optimize_check_their_values_before_the_analysis() {
    refused(
        &["sweep", "--param", "no_such", "--from", "0", "--to", "1"],
        &["no_such", "unknown parameter", "K_RV"],
    );
    refused(
        &["sweep", "--param", "K_RV", "--from", "1e5", "--to", "1e8"],
        &["--from", "K_RV", "100000", "10000000 <= K_RV <= 500000000"],
    );
    refused(
        &["threshold", "--param", "mu", "--from", "0", "--to", "1.5"],
        &["--to", "mu", "1.5", "0 <= mu <= 0.8"],
    );
    refused(
        &["sweep", "--param", "rail_length", "--from", "10", "--to", "20"],
        &["rail_length", "not a parameter of the reduced model"],
    );
    let problem = write_temp(
        "wide.toml",
        "[design]\nnames = [\"K_RV\"]\nbounds = [[1.0e5, 1.0e8]]\n\n[[scenario]]\nmu = 0.3\n",
    );
    let (code, _, err) = wheelrail(&["optimize", "--problem", problem.to_str().unwrap()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("K_RV") && err.contains("100000"), "{err}");
    // Assembly only: far less than the minutes of a full analysis of the default model.
    assert!(!err.contains("real modes"), "an analysis ran: {err}");
    refused(
        &["optimize", "--starts", "3"],
        &["--starts 3", "0 sample points", "1 to samples + 1"],
    );
    refused(
        &["optimize", "--samples", "2", "--starts", "0"],
        &["--starts 0", "2 sample points"],
    );
}
