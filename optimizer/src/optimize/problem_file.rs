//! The problem file (TOML). Every table rejects unknown keys; errors name the key, the value and
//! what is allowed. [`DEFAULT_PROBLEM_TOML`] is the built-in problem written out.

use super::problem::{ConstraintLimits, DesignVariable, ObjectiveKind, Problem, Scenario, SearchSettings};
use serde::Deserialize;

/// The built-in problem ([`Problem::default_fastener`]) as a problem file.
pub const DEFAULT_PROBLEM_TOML: &str = r#"# wheelrail optimization problem
[design]
names = ["K_RV", "K_RL", "C_RV", "C_RL"]
# [lower, upper] per variable, SI units: stiffness 0.2-10 x nominal, damping 1-50 x nominal
bounds = [[1.0e7, 5.0e8], [5.0e6, 2.5e8], [5000.0, 2.5e5], [5200.0, 2.6e5]]
# optimize in log scale (one flag for all, or one per variable)
log = true
# start point (default: the geometric mean of log-scaled bounds, the midpoint otherwise)
initial = [5.0e7, 2.5e7, 5000.0, 5200.0]

# load cases: parameter overrides
[[scenario]]
mu = 0.3
sliding = true

[[scenario]]
mu = 0.4
sliding = true

[[scenario]]
mu = 0.5
sliding = true

[[scenario]]
mu = 0.6
sliding = true

[objective]
# damping_ratio: minimize max(-zeta); growth_rate: minimize max(Re lambda)
kind = "damping_ratio"

[constraints]
# static rail deflection under the wheel load, mm
rail_deflection_mm = [0.5, 2.0]

[search]
# space-filling sample evaluated before the local search: the 2^n corners of the box first
# when they all fit, then Halton points (0: none)
samples = 0
# local runs, from the best candidates at least 0.25 apart in unit variables (initial point
# and sample); the best optimum wins
starts = 1
"#;

/// What is wrong with a problem file.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ProblemError {
    #[error("problem file: {0}")]
    Syntax(String),
    #[error("design: `{key}` has {found} entries, `names` has {expected}")]
    Length {
        key: &'static str,
        expected: usize,
        found: usize,
    },
    #[error("design: variable `{name}` appears twice in `names`")]
    Duplicate { name: String },
    #[error("design: bounds of `{name}` = [{lower}, {upper}] are invalid: {reason}")]
    Bounds {
        name: String,
        lower: f64,
        upper: f64,
        reason: &'static str,
    },
    #[error("design: initial value of `{name}` = {value} is outside its bounds [{lower}, {upper}]")]
    Initial {
        name: String,
        value: f64,
        lower: f64,
        upper: f64,
    },
    #[error("objective: kind = \"{value}\" is not allowed; allowed: {allowed}")]
    ObjectiveKind { value: String, allowed: &'static str },
    #[error("scenario {index}: `{key}` = {value} must be a number or a boolean")]
    ScenarioValue {
        index: usize,
        key: String,
        value: String,
    },
    #[error("scenario {index}: `{key}` is a design variable; scenarios may not override it")]
    ScenarioSetsDesign { index: usize, key: String },
    #[error("constraints: `{key}` = [{lower}, {upper}] needs 0 <= lower < upper")]
    Limits {
        key: &'static str,
        lower: f64,
        upper: f64,
    },
    #[error("{place}: unknown parameter `{name}`; allowed: {allowed}")]
    UnknownParameter {
        place: String,
        name: String,
        allowed: String,
    },
    #[error("the problem needs at least one design variable and one scenario")]
    Empty,
    #[error("search: starts = {starts} is not allowed with samples = {samples}; allowed: 1 to samples + 1")]
    Starts { starts: usize, samples: usize },
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawProblem {
    design: RawDesign,
    #[serde(default)]
    scenario: Vec<toml::Table>,
    objective: Option<RawObjective>,
    constraints: Option<ConstraintLimits>,
    search: Option<SearchSettings>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawDesign {
    names: Vec<String>,
    bounds: Vec<[f64; 2]>,
    #[serde(default)]
    log: Option<LogFlags>,
    #[serde(default)]
    initial: Option<Vec<f64>>,
}

#[derive(Deserialize)]
#[serde(untagged)]
enum LogFlags {
    All(bool),
    Each(Vec<bool>),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawObjective {
    kind: String,
}

impl Problem {
    /// Parses and validates a problem file.
    pub fn from_toml(text: &str) -> Result<Problem, ProblemError> {
        let raw: RawProblem = toml::from_str(text).map_err(|e| ProblemError::Syntax(e.to_string()))?;
        let n = raw.design.names.len();
        let check_len = |key, found| {
            if found == n {
                Ok(())
            } else {
                Err(ProblemError::Length {
                    key,
                    expected: n,
                    found,
                })
            }
        };
        check_len("bounds", raw.design.bounds.len())?;
        let log = match raw.design.log {
            None => vec![false; n],
            Some(LogFlags::All(b)) => vec![b; n],
            Some(LogFlags::Each(v)) => {
                check_len("log", v.len())?;
                v
            }
        };
        if let Some(init) = &raw.design.initial {
            check_len("initial", init.len())?;
        }
        let mut design = Vec::with_capacity(n);
        for (i, name) in raw.design.names.iter().enumerate() {
            if raw.design.names[..i].contains(name) {
                return Err(ProblemError::Duplicate { name: name.clone() });
            }
            let [lower, upper] = raw.design.bounds[i];
            let bad = |reason| ProblemError::Bounds {
                name: name.clone(),
                lower,
                upper,
                reason,
            };
            if !(lower.is_finite() && upper.is_finite() && lower < upper) {
                return Err(bad("need finite lower < upper"));
            }
            if log[i] && lower <= 0.0 {
                return Err(bad("log scaling needs lower > 0"));
            }
            let initial = match &raw.design.initial {
                Some(v) => v[i],
                None if log[i] => (lower * upper).sqrt(),
                None => 0.5 * (lower + upper),
            };
            if !(initial >= lower && initial <= upper) {
                return Err(ProblemError::Initial {
                    name: name.clone(),
                    value: initial,
                    lower,
                    upper,
                });
            }
            design.push(DesignVariable {
                name: name.clone(),
                lower,
                upper,
                log: log[i],
                initial,
            });
        }
        let scenarios = raw
            .scenario
            .iter()
            .enumerate()
            .map(|(i, t)| scenario(i + 1, t, &raw.design.names))
            .collect::<Result<Vec<_>, _>>()?;
        let objective = match raw.objective.as_ref().map(|o| o.kind.as_str()) {
            None | Some("damping_ratio") => ObjectiveKind::DampingRatio,
            Some("growth_rate") => ObjectiveKind::GrowthRate,
            Some(other) => {
                return Err(ProblemError::ObjectiveKind {
                    value: other.into(),
                    allowed: ObjectiveKind::ALLOWED,
                })
            }
        };
        let limits = raw.constraints.unwrap_or_default();
        if let Some([lower, upper]) = limits.rail_deflection_mm {
            if !(lower >= 0.0 && lower < upper && upper.is_finite()) {
                return Err(ProblemError::Limits {
                    key: "rail_deflection_mm",
                    lower,
                    upper,
                });
            }
        }
        if design.is_empty() || scenarios.is_empty() {
            return Err(ProblemError::Empty);
        }
        let search = raw.search.unwrap_or_default();
        if !search.is_valid() {
            return Err(ProblemError::Starts {
                starts: search.starts,
                samples: search.samples,
            });
        }
        Ok(Problem {
            design,
            scenarios,
            objective,
            limits,
            search,
        })
    }

    /// Checks that every design variable and scenario key is a parameter of the model.
    pub fn check_names(&self, allowed: &[String]) -> Result<(), ProblemError> {
        let unknown = |place: String, name: &str| ProblemError::UnknownParameter {
            place,
            name: name.into(),
            allowed: allowed.join(", "),
        };
        for d in &self.design {
            if !allowed.contains(&d.name) {
                return Err(unknown("design".into(), &d.name));
            }
        }
        for (i, s) in self.scenarios.iter().enumerate() {
            for (name, _) in &s.overrides {
                if !allowed.contains(name) {
                    return Err(unknown(format!("scenario {}", i + 1), name));
                }
            }
        }
        Ok(())
    }
}

fn scenario(index: usize, t: &toml::Table, design: &[String]) -> Result<Scenario, ProblemError> {
    let mut overrides = Vec::with_capacity(t.len());
    for (key, value) in t {
        if design.contains(key) {
            return Err(ProblemError::ScenarioSetsDesign {
                index,
                key: key.clone(),
            });
        }
        let v = match value {
            toml::Value::Float(f) => *f,
            toml::Value::Integer(i) => *i as f64,
            toml::Value::Boolean(b) => f64::from(u8::from(*b)),
            other => {
                return Err(ProblemError::ScenarioValue {
                    index,
                    key: key.clone(),
                    value: other.to_string(),
                })
            }
        };
        overrides.push((key.clone(), v));
    }
    Ok(Scenario { overrides })
}
