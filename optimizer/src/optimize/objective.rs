//! The minimax objective at a design point: every mode of every scenario as a piece
//! $f_k(z)$ ($-\zeta$ or $\operatorname{Re}\lambda$) with its gradient in unit variables, the
//! worst case $F(z) = \max_k f_k(z)$, and the general constraints $g_j(z) \le 0$.

use super::problem::{ObjectiveKind, Problem};
use crate::model::{ModelEvalError, StabilityModel};
use num_complex::Complex64;
use rayon::prelude::*;

/// A general constraint on a quantity of the design, `lower ≤ value(x) ≤ upper`.
///
/// `value` maps the physical design values (in the order of the design variables) to the
/// quantity and its gradient d value / dx. Internally each limit becomes
/// $g = \pm(\text{value} - \text{limit})/s \le 0$ with $s = \max(|lower|, |upper|)$.
pub struct Constraint {
    pub name: String,
    pub lower: Option<f64>,
    pub upper: Option<f64>,
    #[allow(clippy::type_complexity)]
    pub value: Box<dyn Fn(&[f64]) -> (f64, Vec<f64>) + Send + Sync>,
}

impl std::fmt::Debug for Constraint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Constraint")
            .field("name", &self.name)
            .field("lower", &self.lower)
            .field("upper", &self.upper)
            .finish_non_exhaustive()
    }
}

impl Constraint {
    /// `lower ≤ value(x) ≤ upper` (either side optional).
    pub fn new(
        name: &str,
        lower: Option<f64>,
        upper: Option<f64>,
        value: impl Fn(&[f64]) -> (f64, Vec<f64>) + Send + Sync + 'static,
    ) -> Self {
        Constraint {
            name: name.into(),
            lower,
            upper,
            value: Box::new(value),
        }
    }

    fn scale(&self) -> f64 {
        let s = self
            .lower
            .unwrap_or(0.0)
            .abs()
            .max(self.upper.unwrap_or(0.0).abs());
        if s > 0.0 {
            s
        } else {
            1.0
        }
    }
}

/// One piece of the objective: a mode of one scenario.
#[derive(Debug, Clone)]
pub struct Piece {
    pub scenario: usize,
    pub value: f64,
    /// df/dz; `None` if the model flagged the mode (near coalescence) and no fallback was made.
    pub grad: Option<Vec<f64>>,
    pub lambda: Complex64,
    pub vector: Option<Vec<Complex64>>,
    pub label: String,
}

/// A linearized constraint g(z) ≤ 0.
#[derive(Debug, Clone)]
pub struct LinConstraint {
    pub value: f64,
    pub grad: Vec<f64>,
}

/// Everything known at one design point.
#[derive(Debug, Clone)]
pub struct PointEval {
    pub z: Vec<f64>,
    pub x: Vec<f64>,
    pub objective: f64,
    pub pieces: Vec<Piece>,
    /// Worst piece per scenario.
    pub per_scenario: Vec<f64>,
    pub constraints: Vec<LinConstraint>,
    /// (name, quantity value) per [`Constraint`].
    pub constraint_values: Vec<(String, f64)>,
}

impl PointEval {
    /// Largest constraint value max(0, g_j).
    pub fn violation(&self) -> f64 {
        self.constraints.iter().map(|c| c.value).fold(0.0, f64::max)
    }

    /// ℓ∞ merit F + ρ·max(0, g).
    pub fn merit(&self, penalty: f64) -> f64 {
        self.objective + penalty * self.violation()
    }

    /// Index of the worst piece.
    pub fn worst(&self) -> Option<usize> {
        (0..self.pieces.len()).max_by(|&a, &b| self.pieces[a].value.total_cmp(&self.pieces[b].value))
    }
}

/// How [`evaluate_point`] obtains the gradients of the pieces the model flags (near a
/// coalescence, where the eigenvalue derivative is unbounded).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlaggedGradients {
    /// Central-difference step in unit variables.
    pub step: f64,
    /// Only flagged pieces within `window` (objective units) of the worst case get one; the
    /// others keep no gradient and stay out of the linearization until they come that close.
    pub window: f64,
}

/// Evaluates the objective pieces, and with `grad` their gradients in unit variables. Flagged
/// pieces within `grad.window` of the worst case get the central-difference gradient (step
/// `grad.step` in z) of their scenario's worst case, a smoothed gradient over the small
/// neighbourhood where the modes coalesce.
pub fn evaluate_point(
    model: &dyn StabilityModel,
    problem: &Problem,
    constraints: &[Constraint],
    z: &[f64],
    grad: Option<FlaggedGradients>,
) -> Result<PointEval, ModelEvalError> {
    let x = problem.from_unit(z);
    let names = problem.design_names();
    let wrt: &[String] = if grad.is_some() { &names } else { &[] };
    let dxdz: Vec<f64> = problem.design.iter().zip(&x).map(|(d, x)| d.dx_dz(*x)).collect();
    let per: Vec<Vec<Piece>> = (0..problem.scenarios.len())
        .into_par_iter()
        .map(|s| scenario_pieces(model, problem, s, &x, wrt, &dxdz))
        .collect::<Result<_, _>>()?;
    let mut pieces: Vec<Piece> = per.into_iter().flatten().collect();
    if let Some(fd) = grad {
        fill_flagged(model, problem, z, fd, &mut pieces)?;
    }
    let per_scenario: Vec<f64> = (0..problem.scenarios.len())
        .map(|s| {
            pieces
                .iter()
                .filter(|p| p.scenario == s)
                .map(|p| p.value)
                .fold(f64::NEG_INFINITY, f64::max)
        })
        .collect();
    let objective = per_scenario.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut lin = Vec::new();
    let mut constraint_values = Vec::new();
    for c in constraints {
        let (v, dv) = (c.value)(&x);
        let s = c.scale();
        let gz: Vec<f64> = dv.iter().zip(&dxdz).map(|(d, j)| d * j / s).collect();
        if let Some(u) = c.upper {
            lin.push(LinConstraint {
                value: (v - u) / s,
                grad: gz.clone(),
            });
        }
        if let Some(l) = c.lower {
            lin.push(LinConstraint {
                value: (l - v) / s,
                grad: gz.iter().map(|g| -g).collect(),
            });
        }
        constraint_values.push((c.name.clone(), v));
    }
    Ok(PointEval {
        z: z.to_vec(),
        x,
        objective,
        pieces,
        per_scenario,
        constraints: lin,
        constraint_values,
    })
}

fn scenario_pieces(
    model: &dyn StabilityModel,
    problem: &Problem,
    s: usize,
    x: &[f64],
    wrt: &[String],
    dxdz: &[f64],
) -> Result<Vec<Piece>, ModelEvalError> {
    let e = model.evaluate(&problem.point(s, x), wrt)?;
    Ok(e.modes
        .into_iter()
        .map(|m| {
            let (value, g) = match problem.objective {
                ObjectiveKind::DampingRatio => (-m.zeta(), m.zeta_gradient().map(|g| neg(&g))),
                ObjectiveKind::GrowthRate => (m.growth_rate(), m.growth_gradient()),
            };
            Piece {
                scenario: s,
                value,
                grad: g.map(|g| g.iter().zip(dxdz).map(|(a, b)| a * b).collect()),
                lambda: m.lambda,
                vector: m.vector,
                label: m.label,
            }
        })
        .collect())
}

fn neg(v: &[f64]) -> Vec<f64> {
    v.iter().map(|a| -a).collect()
}

/// Worst piece of scenario `s` at unit point `z`, from the eigenvalues alone
/// ([`StabilityModel::evaluate_spectrum`]: no vectors, no sensitivities).
pub fn scenario_worst(
    model: &dyn StabilityModel,
    problem: &Problem,
    s: usize,
    z: &[f64],
) -> Result<f64, ModelEvalError> {
    let x = problem.from_unit(z);
    let e = model.evaluate_spectrum(&problem.point(s, &x))?;
    Ok(e.modes
        .iter()
        .map(|m| match problem.objective {
            ObjectiveKind::DampingRatio => -m.zeta(),
            ObjectiveKind::GrowthRate => m.growth_rate(),
        })
        .fold(f64::NEG_INFINITY, f64::max))
}

fn fill_flagged(
    model: &dyn StabilityModel,
    problem: &Problem,
    z: &[f64],
    fd: FlaggedGradients,
    pieces: &mut [Piece],
) -> Result<(), ModelEvalError> {
    let h = fd.step;
    let worst = pieces.iter().map(|p| p.value).fold(f64::NEG_INFINITY, f64::max);
    let near = |p: &Piece| p.grad.is_none() && p.value >= worst - fd.window;
    let mut flagged: Vec<usize> = pieces.iter().filter(|p| near(p)).map(|p| p.scenario).collect();
    flagged.dedup();
    let steps = |i: usize| {
        let (mut zp, mut zm) = (z.to_vec(), z.to_vec());
        zp[i] = (z[i] + h).min(1.0);
        zm[i] = (z[i] - h).max(0.0);
        (zp, zm)
    };
    let announced: Vec<Vec<(String, f64)>> = flagged
        .iter()
        .flat_map(|&s| {
            (0..z.len()).flat_map(move |i| {
                let (zp, zm) = steps(i);
                [
                    problem.point(s, &problem.from_unit(&zp)),
                    problem.point(s, &problem.from_unit(&zm)),
                ]
            })
        })
        .collect();
    // Each design point recurs once per flagged scenario.
    model.plan_points(&announced);
    for s in flagged {
        let g = (0..z.len())
            .into_par_iter()
            .map(|i| {
                let (zp, zm) = steps(i);
                let fp = scenario_worst(model, problem, s, &zp)?;
                let fm = scenario_worst(model, problem, s, &zm)?;
                Ok((fp - fm) / (zp[i] - zm[i]))
            })
            .collect::<Result<Vec<f64>, ModelEvalError>>()?;
        for p in pieces.iter_mut().filter(|p| p.scenario == s && near(p)) {
            p.grad = Some(g.clone());
        }
    }
    Ok(())
}
