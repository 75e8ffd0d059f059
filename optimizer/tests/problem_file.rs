//! Problem files: the default round-trips, bad files are rejected with errors that name the key.

use wheelrail::optimize::{ObjectiveKind, Problem, ProblemError, SearchSettings, DEFAULT_PROBLEM_TOML};

#[test]
fn default_file_is_the_built_in_problem() {
    let p = Problem::from_toml(DEFAULT_PROBLEM_TOML).unwrap();
    assert_eq!(p, Problem::default_fastener());
    assert_eq!(p.design_names(), ["K_RV", "K_RL", "C_RV", "C_RL"]);
    assert_eq!(p.design[0].lower, 1.0e7);
    assert_eq!(p.design[3].upper, 2.6e5);
    assert_eq!(p.scenarios.len(), 4);
    assert_eq!(
        p.scenarios[2].overrides,
        vec![("mu".to_string(), 0.5), ("sliding".to_string(), 1.0)]
    );
    assert_eq!(p.limits.rail_deflection_mm, Some([0.5, 2.0]));
}

#[test]
fn unit_scaling_round_trips() {
    let p = Problem::default_fastener();
    let x: Vec<f64> = p.design.iter().map(|d| d.initial).collect();
    let z = p.to_unit(&x);
    assert!(z.iter().all(|z| (0.0..=1.0).contains(z)));
    for (a, b) in p.from_unit(&z).iter().zip(&x) {
        assert!((a - b).abs() <= 1e-12 * b);
    }
}

fn err(text: &str) -> String {
    Problem::from_toml(text).unwrap_err().to_string()
}

const MINIMAL: &str = "[design]\nnames = [\"K_RV\"]\nbounds = [[1e7, 5e8]]\n[[scenario]]\nmu = 0.4\n";

#[test]
fn minimal_file_uses_defaults() {
    let p = Problem::from_toml(MINIMAL).unwrap();
    assert_eq!(p.objective, ObjectiveKind::DampingRatio);
    assert!(!p.design[0].log);
    assert_eq!(p.design[0].initial, 0.5 * (1e7 + 5e8));
    assert_eq!(p.limits.rail_deflection_mm, None);
}

#[test]
fn bad_files_name_key_value_and_allowed() {
    let e = err(&MINIMAL.replace("[design]", "[design]\nstep = 3"));
    assert!(e.contains("unknown field `step`") && e.contains("names"), "{e}");
    let e = err(&format!("{MINIMAL}[objective]\nkind = \"loss\"\n"));
    assert!(
        e.contains("\"loss\"") && e.contains("damping_ratio, growth_rate"),
        "{e}"
    );
    let e = err(&MINIMAL.replace("[[1e7, 5e8]]", "[[5e8, 1e7]]"));
    assert!(e.contains("`K_RV`") && e.contains("[500000000, 10000000]"), "{e}");
    let e = err(&MINIMAL.replace("bounds = [[1e7, 5e8]]", "bounds = [[0.0, 5e8]]\nlog = true"));
    assert!(e.contains("log scaling needs lower > 0"), "{e}");
    let e = err(&MINIMAL.replace("bounds = [[1e7, 5e8]]", "bounds = [[1e7, 5e8]]\ninitial = [1e9]"));
    assert!(e.contains("initial value of `K_RV` = 1000000000"), "{e}");
    let e = err(&MINIMAL.replace("bounds = [[1e7, 5e8]]", "bounds = [[1e7, 5e8], [1, 2]]"));
    assert!(e.contains("`bounds` has 2 entries, `names` has 1"), "{e}");
    let e = err(&MINIMAL.replace("mu = 0.4", "mu = \"high\""));
    assert!(
        e.contains("scenario 1") && e.contains("`mu`") && e.contains("\"high\""),
        "{e}"
    );
    let e = err(&MINIMAL.replace("mu = 0.4", "K_RV = 1e8"));
    assert!(e.contains("design variable"), "{e}");
    let e = err(&format!(
        "{MINIMAL}[constraints]\nrail_deflection_mm = [2.0, 0.5]\n"
    ));
    assert!(e.contains("rail_deflection_mm") && e.contains("[2, 0.5]"), "{e}");
    let e = err(&format!("{MINIMAL}[constraints]\nrail_sag = [0.5, 2.0]\n"));
    assert!(
        e.contains("unknown field `rail_sag`") && e.contains("rail_deflection_mm"),
        "{e}"
    );
    let e = err(MINIMAL.split("[[scenario]]").next().unwrap());
    assert!(
        matches!(
            Problem::from_toml(MINIMAL.split("[[scenario]]").next().unwrap()),
            Err(ProblemError::Empty)
        ),
        "{e}"
    );
}

#[test]
fn search_settings_are_read_and_checked() {
    let p = Problem::from_toml(&format!("{MINIMAL}[search]\nsamples = 16\nstarts = 3\n")).unwrap();
    assert_eq!((p.search.samples, p.search.starts), (16, 3));
    let p = Problem::from_toml(&format!("{MINIMAL}[search]\nsamples = 4\n")).unwrap();
    assert_eq!((p.search.samples, p.search.starts), (4, 1));
    assert_eq!(
        Problem::from_toml(MINIMAL).unwrap().search,
        SearchSettings::default()
    );
    let e = err(&format!("{MINIMAL}[search]\nsamples = 2\nstarts = 4\n"));
    assert!(
        e.contains("starts = 4") && e.contains("samples = 2") && e.contains("1 to samples + 1"),
        "{e}"
    );
    let e = err(&format!("{MINIMAL}[search]\nstarts = 0\n"));
    assert!(e.contains("starts = 0"), "{e}");
    let e = err(&format!("{MINIMAL}[search]\nsamples = -3\n"));
    assert!(e.contains("samples") && e.contains("-3"), "{e}");
    let e = err(&format!("{MINIMAL}[search]\nrestarts = 2\n"));
    assert!(
        e.contains("unknown field `restarts`") && e.contains("starts"),
        "{e}"
    );
}

#[test]
fn names_checked_against_the_model() {
    let p = Problem::from_toml(MINIMAL).unwrap();
    let allowed = vec!["mu".to_string(), "K_RL".to_string()];
    let e = p.check_names(&allowed).unwrap_err().to_string();
    assert!(
        e.contains("design: unknown parameter `K_RV`; allowed: mu, K_RL"),
        "{e}"
    );
}
