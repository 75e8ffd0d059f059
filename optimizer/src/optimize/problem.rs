//! The design problem: design variables with bounds and scaling, scenarios, the objective kind
//! and the limits of the general constraints.
//!
//! The optimizer works in unit variables $z \in [0, 1]^n$: $z = \ln(x/l)/\ln(u/l)$ for a
//! log-scaled variable, $z = (x - l)/(u - l)$ otherwise, so one trust-region radius fits all.

use serde::{Deserialize, Serialize};

/// What the worst case is taken of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObjectiveKind {
    /// Minimize max over scenarios and modes of −ζ (maximize the smallest damping ratio).
    DampingRatio,
    /// Minimize max over scenarios and modes of Re λ (1/s).
    GrowthRate,
}

impl ObjectiveKind {
    pub const ALLOWED: &'static str = "damping_ratio, growth_rate";

    pub fn name(&self) -> &'static str {
        match self {
            ObjectiveKind::DampingRatio => "damping_ratio",
            ObjectiveKind::GrowthRate => "growth_rate",
        }
    }
}

/// One design variable, SI units.
#[derive(Debug, Clone, PartialEq)]
pub struct DesignVariable {
    pub name: String,
    pub lower: f64,
    pub upper: f64,
    /// Optimize in ln x (needs lower > 0).
    pub log: bool,
    /// Start value.
    pub initial: f64,
}

impl DesignVariable {
    /// Unit variable z ∈ [0, 1] of x.
    pub fn to_unit(&self, x: f64) -> f64 {
        if self.log {
            (x / self.lower).ln() / (self.upper / self.lower).ln()
        } else {
            (x - self.lower) / (self.upper - self.lower)
        }
    }

    /// x of the unit variable z (clamped to [0, 1]).
    pub fn from_unit(&self, z: f64) -> f64 {
        let z = z.clamp(0.0, 1.0);
        if self.log {
            self.lower * (self.upper / self.lower).powf(z)
        } else {
            self.lower + z * (self.upper - self.lower)
        }
    }

    /// dx/dz at x.
    pub fn dx_dz(&self, x: f64) -> f64 {
        if self.log {
            x * (self.upper / self.lower).ln()
        } else {
            self.upper - self.lower
        }
    }
}

/// A load case: parameter overrides applied under the design variables.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Scenario {
    pub overrides: Vec<(String, f64)>,
}

/// Limits of the general constraints named in a problem file. The caller supplies the functions
/// (see [`super::Constraint`]).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstraintLimits {
    /// Static rail deflection under the wheel load, mm: [lower, upper].
    pub rail_deflection_mm: Option<[f64; 2]>,
}

/// The global phase before the local search (the problem file's `[search]`). The default, no
/// samples and one start, is a single local run from the initial point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SearchSettings {
    /// Points of the space-filling sample evaluated before the local runs (the box's corners
    /// first when they all fit, then Halton points).
    pub samples: usize,
    /// Local runs, from the best separated candidates (the initial point and the sample).
    pub starts: usize,
}

impl SearchSettings {
    /// At least one start, and no more than there are candidates (the samples and the initial
    /// point).
    pub fn is_valid(&self) -> bool {
        self.starts >= 1 && self.starts <= self.samples + 1
    }
}

impl Default for SearchSettings {
    fn default() -> Self {
        SearchSettings {
            samples: 0,
            starts: 1,
        }
    }
}

/// A minimax design problem.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    pub design: Vec<DesignVariable>,
    pub scenarios: Vec<Scenario>,
    pub objective: ObjectiveKind,
    pub limits: ConstraintLimits,
    pub search: SearchSettings,
}

/// Nominal fastener values of the default model (SI).
pub const NOMINAL_FASTENER: [(&str, f64); 4] = [
    ("K_RV", 5.0e7),
    ("K_RL", 2.5e7),
    ("C_RV", 5000.0),
    ("C_RL", 5200.0),
];

impl Problem {
    /// The built-in problem: fastener stiffness 0.2–10 × nominal and damping 1–50 × nominal, all
    /// log-scaled, started at nominal; scenarios μ ∈ {0.3, 0.4, 0.5, 0.6} with the wheels sliding;
    /// objective `damping_ratio`; static rail deflection within 0.5–2.0 mm.
    ///
    /// The deflection window is the usual one for ballasted track on concrete sleepers: below
    /// about 0.5 mm the track is too stiff (high dynamic wheel loads, sleeper and ballast damage),
    /// above about 2 mm rail bending and fastener wear grow and the gauge is harder to hold.
    pub fn default_fastener() -> Self {
        let design = NOMINAL_FASTENER
            .iter()
            .map(|(name, nominal)| {
                let (lo, hi) = if name.starts_with('K') {
                    (0.2, 10.0)
                } else {
                    (1.0, 50.0)
                };
                DesignVariable {
                    name: name.to_string(),
                    lower: lo * nominal,
                    upper: hi * nominal,
                    log: true,
                    initial: *nominal,
                }
            })
            .collect();
        let scenarios = [0.3, 0.4, 0.5, 0.6]
            .iter()
            .map(|mu| Scenario {
                overrides: vec![("mu".into(), *mu), ("sliding".into(), 1.0)],
            })
            .collect();
        Problem {
            design,
            scenarios,
            objective: ObjectiveKind::DampingRatio,
            limits: ConstraintLimits {
                rail_deflection_mm: Some([0.5, 2.0]),
            },
            search: SearchSettings::default(),
        }
    }

    /// Names of the design variables, in order.
    pub fn design_names(&self) -> Vec<String> {
        self.design.iter().map(|d| d.name.clone()).collect()
    }

    /// Physical design values of unit variables.
    pub fn from_unit(&self, z: &[f64]) -> Vec<f64> {
        self.design.iter().zip(z).map(|(d, z)| d.from_unit(*z)).collect()
    }

    /// Unit variables of physical design values.
    pub fn to_unit(&self, x: &[f64]) -> Vec<f64> {
        self.design.iter().zip(x).map(|(d, x)| d.to_unit(*x)).collect()
    }

    /// Model point of scenario `s` at design `x`.
    pub fn point(&self, s: usize, x: &[f64]) -> Vec<(String, f64)> {
        let mut p = self.scenarios[s].overrides.clone();
        p.extend(self.design.iter().zip(x).map(|(d, x)| (d.name.clone(), *x)));
        p
    }
}
