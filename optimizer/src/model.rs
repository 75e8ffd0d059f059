//! The interface between the stability studies (thresholds, sweeps, optimization) and whatever
//! computes the complex modes: the reduced model, the full model, an FMU or a toy.
//!
//! A model solves $(M\lambda^2 + C\lambda + K - K_f)\varphi = 0$ at a parameter point and returns
//! the modes in its frequency band, one per conjugate pair ($\operatorname{Im}\lambda > 0$), with
//! the effective damping ratio $\zeta = -2\operatorname{Re}\lambda / |\operatorname{Im}\lambda|$
//! ($\zeta < 0$: unstable) and the growth rate $\operatorname{Re}\lambda$ (1/s).

use num_complex::Complex64;

/// Relative tolerance of the stability test: a mode counts as unstable when
/// Re λ > `STABILITY_TOL`·|λ|, so that round-off on an undamped mode (Re λ ≈ 1e-16·|λ|) is not
/// reported as an instability.
pub const STABILITY_TOL: f64 = 1e-9;

/// A parameter point: `(name, value)` overrides of the model's defaults, SI units.
pub type Point = [(String, f64)];

/// Why a model could not be evaluated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelEvalError {
    #[error("unknown parameter `{name}`; allowed: {allowed}")]
    UnknownParameter { name: String, allowed: String },
    #[error("parameter `{name}` = {value} is outside the model's range [{lo}, {hi}]")]
    OutOfRange {
        name: String,
        value: f64,
        lo: f64,
        hi: f64,
    },
    #[error("no value for parameter `{name}`: give it in the point (the model has no default)")]
    MissingValue { name: String },
    #[error("model evaluation failed: {0}")]
    Failed(String),
}

/// One complex mode (the member of a conjugate pair with Im λ > 0).
#[derive(Debug, Clone, PartialEq)]
pub struct Mode {
    /// Eigenvalue λ (1/s).
    pub lambda: Complex64,
    /// dλ/dp_j for the requested parameters, in the order asked, per unit of each parameter.
    /// `None`: unavailable, or flagged near a coalescence where the derivative is unbounded.
    pub gradient: Option<Vec<Complex64>>,
    /// Right eigenvector (any normalization), for tracking modes by MAC. Optional.
    pub vector: Option<Vec<Complex64>>,
    /// Description from the model ("wheel 2 lateral", "mode 7", ...).
    pub label: String,
}

impl Mode {
    /// A mode without gradient or vector.
    pub fn new(lambda: Complex64, label: impl Into<String>) -> Self {
        Mode {
            lambda,
            gradient: None,
            vector: None,
            label: label.into(),
        }
    }

    /// Effective damping ratio ζ = −2 Re λ / |Im λ|.
    pub fn zeta(&self) -> f64 {
        -2.0 * self.lambda.re / self.lambda.im.abs()
    }

    /// Damped frequency |Im λ| / 2π (Hz).
    pub fn frequency_hz(&self) -> f64 {
        self.lambda.im.abs() / (2.0 * std::f64::consts::PI)
    }

    /// Growth rate Re λ (1/s); positive means unstable.
    pub fn growth_rate(&self) -> f64 {
        self.lambda.re
    }

    /// dζ/dp_j from dλ/dp_j: dζ = −2 (dRe·Im − Re·dIm) / Im² (Im > 0).
    pub fn zeta_gradient(&self) -> Option<Vec<f64>> {
        let (re, im) = (self.lambda.re, self.lambda.im.abs());
        let sign = self.lambda.im.signum();
        self.gradient.as_ref().map(|g| {
            g.iter()
                .map(|d| -2.0 * (d.re * im - re * sign * d.im) / (im * im))
                .collect()
        })
    }

    /// Re λ > [`STABILITY_TOL`]·|λ|.
    pub fn is_unstable(&self) -> bool {
        self.lambda.re > STABILITY_TOL * self.lambda.norm()
    }

    /// d Re λ / dp_j.
    pub fn growth_gradient(&self) -> Option<Vec<f64>> {
        self.gradient.as_ref().map(|g| g.iter().map(|d| d.re).collect())
    }
}

/// The modes in the band at one parameter point.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Evaluation {
    pub modes: Vec<Mode>,
}

impl Evaluation {
    /// Smallest ζ over the modes (+∞ without modes).
    pub fn min_zeta(&self) -> f64 {
        self.modes.iter().map(Mode::zeta).fold(f64::INFINITY, f64::min)
    }

    /// Largest Re λ over the modes (−∞ without modes).
    pub fn max_growth(&self) -> f64 {
        self.modes
            .iter()
            .map(Mode::growth_rate)
            .fold(f64::NEG_INFINITY, f64::max)
    }

    /// Index of the mode with the largest Re λ.
    pub fn most_unstable(&self) -> Option<usize> {
        (0..self.modes.len()).max_by(|&a, &b| self.modes[a].lambda.re.total_cmp(&self.modes[b].lambda.re))
    }

    /// Number of unstable modes (Re λ > [`STABILITY_TOL`]·|λ|).
    pub fn unstable_count(&self) -> usize {
        self.modes.iter().filter(|m| m.is_unstable()).count()
    }

    /// max_k (Re λ_k − [`STABILITY_TOL`]·|λ_k|): positive exactly when a mode is unstable.
    pub fn stability_margin(&self) -> f64 {
        self.modes
            .iter()
            .map(|m| m.lambda.re - STABILITY_TOL * m.lambda.norm())
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

/// A model that, at a parameter point, returns the modes in the band with their sensitivities.
pub trait StabilityModel: Sync {
    /// Names the model accepts in a point.
    fn parameter_names(&self) -> Vec<String>;

    /// Value the model uses for `name` when the point does not set it, if it has one.
    fn default_value(&self, _name: &str) -> Option<f64> {
        None
    }

    /// Modes in the band at `point`, each with dλ/dp for the names in `wrt` (in that order).
    fn evaluate(&self, point: &Point, wrt: &[String]) -> Result<Evaluation, ModelEvalError>;

    /// The eigenvalues in the band at `point`, for callers that need neither vectors nor
    /// sensitivities (stability maps, threshold scans). A mode's `vector` and `gradient` may be
    /// `None` and its label empty. By default a full [`StabilityModel::evaluate`]; a model that
    /// can skip its eigenvectors overrides it.
    fn evaluate_spectrum(&self, point: &Point) -> Result<Evaluation, ModelEvalError> {
        self.evaluate(point, &[])
    }

    /// Announces the points whose spectra ([`StabilityModel::evaluate_spectrum`]) or modes without
    /// sensitivities come next, so that a model can prepare work they share, and returns the
    /// order in which to evaluate them (a permutation of the indices). By default nothing is
    /// prepared and the order is as given.
    fn plan_points(&self, points: &[Vec<(String, f64)>]) -> Vec<usize> {
        (0..points.len()).collect()
    }

    /// Number of evaluations so far (every call of [`StabilityModel::evaluate`] or
    /// [`StabilityModel::evaluate_spectrum`]).
    fn evaluations(&self) -> usize;
}

/// Value of `name` at `point`, or the model's default.
pub fn value_at(model: &dyn StabilityModel, point: &Point, name: &str) -> Result<f64, ModelEvalError> {
    point
        .iter()
        .rev()
        .find(|(n, _)| n == name)
        .map(|(_, v)| *v)
        .or_else(|| model.default_value(name))
        .ok_or_else(|| ModelEvalError::MissingValue { name: name.into() })
}

/// `point` with `name` set to `value` (replacing an existing entry).
pub fn with_value(point: &Point, name: &str, value: f64) -> Vec<(String, f64)> {
    let mut p: Vec<(String, f64)> = point.iter().filter(|(n, _)| n != name).cloned().collect();
    p.push((name.to_string(), value));
    p
}

/// Modal assurance criterion |aᴴb|² / (aᴴa · bᴴb) of two complex vectors, in [0, 1].
pub fn mac(a: &[Complex64], b: &[Complex64]) -> f64 {
    let dot: Complex64 = a.iter().zip(b).map(|(x, y)| x.conj() * y).sum();
    let na: f64 = a.iter().map(|x| x.norm_sqr()).sum();
    let nb: f64 = b.iter().map(|x| x.norm_sqr()).sum();
    if na == 0.0 || nb == 0.0 {
        0.0
    } else {
        dot.norm_sqr() / (na * nb)
    }
}
