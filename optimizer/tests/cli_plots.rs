//! The plot options of the command line on the synthetic reduced model: `sweep --root-locus`
//! draws one curve per tracked mode (at most 12) ending in a dot, and `optimize --plot` one
//! marker per entry of the optimization history in the JSON.

use std::process::Command;

fn temp_dir() -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("wheelrail-cli-plots-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn wheelrail(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_wheelrail"))
        .args(args)
        .output()
        .expect("run wheelrail");
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn synthetic_model(dir: &std::path::Path) -> String {
    let path = dir.join("synthetic.wrm");
    wheelrail_fmu::synthetic::reduced_model()
        .save(&path)
        .expect("save");
    path.display().to_string()
}

#[test]
fn root_locus_has_one_curve_and_one_end_dot_per_drawn_mode() {
    let dir = temp_dir();
    let model = synthetic_model(&dir);
    let svg = dir.join("locus.svg");
    let csv = dir.join("mu.csv");
    wheelrail(&[
        "sweep",
        "--reduced",
        &model,
        "--param",
        "mu",
        "--from",
        "0",
        "--to",
        "0.8",
        "--steps",
        "5",
        "--csv",
        csv.to_str().unwrap(),
        "--root-locus",
        svg.to_str().unwrap(),
    ]);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.contains("<svg") && text.contains("root locus"));
    let tracks = std::fs::read_to_string(&csv)
        .unwrap()
        .lines()
        .next()
        .unwrap()
        .matches("zeta_mode_")
        .count();
    let drawn = tracks.min(12);
    assert!(drawn > 0);
    assert_eq!(
        text.matches("<circle").count(),
        drawn,
        "one end dot per drawn mode"
    );
    // Curves: one polyline per mode plus the Re λ = 0 line and the legend samples.
    assert!(text.matches("<polyline").count() > drawn);
}

#[test]
fn optimization_history_has_one_marker_per_iteration() {
    let dir = temp_dir();
    let model = synthetic_model(&dir);
    let svg = dir.join("history.svg");
    let json = dir.join("opt.json");
    wheelrail(&[
        "optimize",
        "--reduced",
        &model,
        "--no-full-check",
        "--json",
        json.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    let result: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let history = result["history"].as_array().expect("history").len();
    assert!(history > 0);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert_eq!(text.matches("<circle").count(), history);
}

/// A reduced model built for another model file (here a 12 m track) is swept without `--model`:
/// the values are checked at the reduced model's own nominal point, not at the default model's.
#[test]
fn sweep_of_a_reduced_model_of_another_track_needs_no_model_file() {
    let dir = temp_dir();
    let path = dir.join("short.wrm");
    let mut reduced = wheelrail_fmu::synthetic::reduced_model();
    reduced.nominal.rail_length = 12.0;
    reduced.save(&path).expect("save");
    let csv = dir.join("mu.csv");
    wheelrail(&[
        "sweep",
        "--reduced",
        path.to_str().unwrap(),
        "--param",
        "mu",
        "--from",
        "0.1",
        "--to",
        "0.4",
        "--steps",
        "2",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(std::fs::read_to_string(&csv).unwrap().lines().count(), 3);
}
