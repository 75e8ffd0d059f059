//! The main job end to end on a small track (release slow suite, `--ignored`): `wheelrail study`
//! writes the analysis, the five figure sweeps with their root loci, the stability chart, the
//! optimization with its history, both FMUs and a report that shows every plot it wrote; then the
//! same study from the reduced model it saved (`--reduced`).

use std::path::Path;
use std::process::Command;

const SMALL_TRACK: [&str; 14] = [
    "--set",
    "band_hi_hz=400",
    "--set",
    "basis_hz=800",
    "--set",
    "rail_length=6",
    "--set",
    "bogie_spacing=2.6",
    "--set",
    "wheelbase=1.2",
    "--set",
    "mesh_refinement=0.25",
    "--set",
    "sliding_angle_deg=90",
];

fn rows(path: &Path) -> usize {
    std::fs::read_to_string(path).unwrap().lines().count() - 1
}

#[test]
#[ignore = "slow suite: a full study, run in release"]
fn study_writes_every_result_and_a_report_showing_each_plot() {
    let out = std::env::temp_dir().join(format!("wheelrail-study-{}", std::process::id()));
    let status = Command::new(env!("CARGO_BIN_EXE_wheelrail"))
        .arg("study")
        .args(SMALL_TRACK)
        .arg("--out")
        .arg(&out)
        .status()
        .expect("run wheelrail study");
    assert!(status.success());
    let report = std::fs::read_to_string(out.join("report.md")).expect("report.md");
    let mut svgs: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".svg"))
        .collect();
    svgs.sort();
    // Five figures with a root locus each, the stability chart, the optimization history.
    assert_eq!(svgs.len(), 12, "{svgs:?}");
    for svg in &svgs {
        assert!(
            report.contains(&format!("({svg})")),
            "report.md does not show {svg}"
        );
    }
    for fig in ["fig5_mu", "fig6_K_RV", "fig7_K_RL", "fig8_C_RV", "fig9_C_RL"] {
        assert_eq!(rows(&out.join(format!("{fig}.csv"))), 8, "{fig}");
    }
    // Figure 5 at the paper's friction coefficients 0.1, 0.2, …, 0.8 (the default μ is 0.4).
    let mu: Vec<f64> = std::fs::read_to_string(out.join("fig5_mu.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    for (k, m) in mu.iter().enumerate() {
        assert!((m - 0.1 * (k + 1) as f64).abs() < 1e-12, "Figure 5 at μ = {mu:?}");
    }
    assert_eq!(rows(&out.join("map_mu_K_RV.csv")), 36);
    let analysis: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("analysis.json")).unwrap()).unwrap();
    assert!(analysis["modes"].as_array().is_some_and(|m| !m.is_empty()));
    let opt: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("optimization.json")).unwrap()).unwrap();
    let (initial, optimum) = (
        opt["initial"]["objective"].as_f64().unwrap(),
        opt["optimum"]["objective"].as_f64().unwrap(),
    );
    assert!(
        optimum <= initial,
        "the optimum {optimum} is worse than the start {initial}"
    );
    // The study does not confirm the optimum with full analyses, and says so.
    assert!(
        opt["full_model_check"]["skipped"].is_string(),
        "{}",
        opt["full_model_check"]
    );
    assert!(report.contains("not confirmed with the full model"));
    for fmu in ["WheelRail-fmi2.fmu", "WheelRail-fmi3.fmu"] {
        let bytes = std::fs::read(out.join(fmu)).unwrap();
        assert_eq!(&bytes[..2], b"PK", "{fmu} is a zip archive");
    }
    again_from_the_saved_reduced_model(&out);
}

/// `study --reduced` on the reduced model the study saved gives the same figures without the
/// full analysis, and refuses a reduced model built at other parameters, naming the parameter.
fn again_from_the_saved_reduced_model(first: &Path) {
    let out = first.with_extension("reduced");
    let reduced = first.join("reduced.wrm");
    let run = |extra: &[&str]| {
        Command::new(env!("CARGO_BIN_EXE_wheelrail"))
            .arg("study")
            .args(SMALL_TRACK)
            .args(extra)
            .arg("--reduced")
            .arg(&reduced)
            .arg("--out")
            .arg(&out)
            .output()
            .expect("run wheelrail study --reduced")
    };
    let other = run(&["--set", "mu=0.5"]);
    let message = String::from_utf8_lossy(&other.stderr);
    assert_eq!(other.status.code(), Some(2), "{message}");
    assert!(message.contains("`mu`"), "{message}");
    let same = run(&[]);
    assert!(same.status.success(), "{}", String::from_utf8_lossy(&same.stderr));
    assert!(!out.join("analysis.json").exists());
    for fig in ["fig5_mu", "fig6_K_RV", "fig7_K_RL", "fig8_C_RV", "fig9_C_RL"] {
        let csv = |dir: &Path| std::fs::read_to_string(dir.join(format!("{fig}.csv"))).unwrap();
        assert_eq!(csv(&out), csv(first), "{fig}");
    }
    assert!(std::fs::read_to_string(out.join("report.md"))
        .unwrap()
        .contains("no full analysis"));
}
