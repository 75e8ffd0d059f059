//! Parametric reduced model: the assembled system projected onto one basis Φ (n × N), with every
//! matrix kept affine in the parameters, so that a new parameter point costs one small dense
//! eigen-solve.
//!
//! With generalized coordinates q (u ≈ Φ q) the reduced equation of motion is
//! $M_r\ddot q + C_r(p)\dot q + (K_r(p) - \mu_{\rm eff} k_H F_r) q = \Phi^T f$, with
//! $K_r(p) = \Phi^T K_0\Phi + \sum_i c_i(p)\,\Phi^T K_i \Phi$ (likewise $C_r$),
//! $F_r = \Phi^T F \Phi$ the friction coupling per unit μ·k_H, $\mu_{\rm eff} = \mu$ when the wheels
//! slide and 0 otherwise, and $c_i$ a parameter value (`K_RV`, `C_SL`, ...) or the Hertz contact
//! stiffness $k_H$ (`system::CONTACT_STIFFNESS`, N/m) computed from `wheel_load`.
//!
//! Per contact c: `normal_rows[c]` $= n^T(\Phi_{\rm wheel} - \Phi_{\rm rail})$ (the separation
//! $g_c = $ `normal_rows[c]`·q of wheel from rail along the normal n that points from the rail into
//! the wheel, m per unit q) and `tangent_rows[c]` $= t^T(\Phi_{\rm wheel} - \Phi_{\rm rail})$
//! (t: the sliding direction of the wheel relative to the rail).
//!
//! Eigenvalues λ of $(M_r\lambda^2 + C_r\lambda + K_r - K_f)\varphi = 0$ give the effective damping
//! ratio ζ = −2 Re λ / |Im λ| (ζ < 0: unstable), frequency |Im λ|/2π (Hz).

pub mod contact_update;
mod dense;
mod dynamics;
mod expm;
mod file;
mod isolate;
mod modal_step;
mod params;
mod project;
pub mod select;
pub mod sensitivity;
mod simulator;
mod spectrum;
mod state_eigen;
mod truncate;

pub use dynamics::{Discretization, StateSpace};
pub use file::{FILE_MAGIC, FORMAT_VERSION};
pub use params::ParamBox;
pub use simulator::Simulator;
pub use spectrum::{ReducedMode, ReducedSpectrum};

use crate::model::Parameters;
use crate::system::{System, CONTACT_STIFFNESS};
use faer::{Mat, MatRef};
use thiserror::Error;

/// Errors of building, evaluating, saving or loading a reduced model.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ReducedError {
    #[error("`{name}` = {value} is outside the box the reduced model was built for: {lo} <= {name} <= {hi}")]
    OutOfBox {
        name: String,
        value: f64,
        lo: f64,
        hi: f64,
    },
    #[error("`{name}` = {value} differs from {nominal}, the value the reduced model was built with; it is not a parameter of the reduced model (its parameters: {allowed})")]
    FixedParameter {
        name: String,
        value: f64,
        nominal: f64,
        allowed: String,
    },
    #[error("`{name}` = {value} is not a finite number")]
    NotFinite { name: String, value: f64 },
    #[error("unknown coefficient `{0}`: expected a parameter name or `{CONTACT_STIFFNESS}`")]
    UnknownCoefficient(String),
    #[error("inconsistent shapes: {0}")]
    Shape(String),
    #[error("the reduced mass matrix is singular")]
    SingularMass,
    #[error("the eigen-solver failed: {0}")]
    Eigen(String),
    #[error("cannot read or write {path}: {message}")]
    Io { path: String, message: String },
    #[error("not a reduced-model file: the first bytes are not the magic {expected:?}")]
    BadMagic { expected: String },
    #[error(
        "reduced-model file format version {found} is not supported (this build reads version {supported})"
    )]
    UnsupportedVersion { found: u32, supported: u32 },
    #[error("reduced-model file is truncated or padded: {expected} bytes expected, {found} found")]
    Size { expected: u64, found: u64 },
    #[error("reduced-model file header is invalid: {0}")]
    Header(String),
}

/// The parametric reduced model (all matrices dense, N × N unless stated; SI units per unit q).
#[derive(Clone, Debug, PartialEq)]
pub struct ReducedModel {
    /// Reduced mass $\Phi^T M \Phi$ (kg per unit q²).
    pub mass: Mat<f64>,
    pub stiffness_base: Mat<f64>,
    /// (coefficient name, matrix per unit coefficient).
    pub stiffness_terms: Vec<(String, Mat<f64>)>,
    pub damping_base: Mat<f64>,
    pub damping_terms: Vec<(String, Mat<f64>)>,
    /// Friction coupling per unit μ·k_H, $\Phi^T F \Phi$.
    pub friction: Mat<f64>,
    /// Contacts × N: $n^T(\Phi_{wheel} - \Phi_{rail})$ at each contact.
    pub normal_rows: Mat<f64>,
    /// Contacts × N: $t^T(\Phi_{wheel} - \Phi_{rail})$ at each contact.
    pub tangent_rows: Mat<f64>,
    /// The parameters the basis and the fixed matrices were built with.
    pub nominal: Parameters,
    /// Where the model is valid: parameter name → [lo, hi].
    pub param_box: ParamBox,
    /// Frequency band of the reported modes (Hz).
    pub band_hz: [f64; 2],
    /// What the basis is (e.g. "48 real modes below 2400 Hz + 4 static corrections").
    pub basis: String,
    /// Dominant part and direction of each basis vector (e.g. "wheel 2 lateral"); empty when
    /// unknown. A reduced mode is labelled by its largest generalized coordinate.
    pub basis_labels: Vec<String>,
}

/// The matrices of one parameter point.
pub struct PointMatrices {
    /// $K_r(p) - \mu_{eff} k_H F_r$.
    pub k: Mat<f64>,
    pub c: Mat<f64>,
    pub k_h: f64,
    pub mu_eff: f64,
}

impl ReducedModel {
    /// Projects `system` onto `basis` (n × N, e.g. M-orthonormal real modes and static corrections)
    /// at the nominal parameters `params`; the box is the default one ([`ParamBox::default_for`]).
    pub fn from_system(
        system: &System,
        basis: MatRef<'_, f64>,
        params: &Parameters,
        description: &str,
    ) -> Result<ReducedModel, ReducedError> {
        let n = system.dofs();
        if basis.nrows() != n {
            return Err(ReducedError::Shape(format!(
                "basis has {} rows, the system {n} DOFs",
                basis.nrows()
            )));
        }
        let proj = |a: &crate::system::Csc| -> Result<Mat<f64>, ReducedError> {
            crate::stability::projection::project(a, basis, faer::Par::Seq)
                .map_err(|e| ReducedError::Shape(e.to_string()))
        };
        let terms = |t: &[(String, crate::system::Csc)]| -> Result<Vec<(String, Mat<f64>)>, ReducedError> {
            t.iter().map(|(name, m)| Ok((name.clone(), proj(m)?))).collect()
        };
        let (normal_rows, tangent_rows) = project::contact_rows(&system.contacts, basis)?;
        let mut model = ReducedModel {
            mass: proj(&system.mass)?,
            stiffness_base: proj(&system.stiffness.base)?,
            stiffness_terms: terms(&system.stiffness.terms)?,
            damping_base: proj(&system.damping.base)?,
            damping_terms: terms(&system.damping.terms)?,
            friction: proj(&system.friction)?,
            normal_rows,
            tangent_rows,
            nominal: params.clone(),
            param_box: ParamBox::default(),
            band_hz: [params.band_lo_hz, params.band_hi_hz],
            basis: description.to_string(),
            basis_labels: Vec::new(),
        };
        model.param_box = ParamBox::default_for(&model.coefficient_names(), params);
        model.check_shapes()?;
        Ok(model)
    }

    /// Basis size N.
    pub fn size(&self) -> usize {
        self.mass.nrows()
    }

    /// Number of wheel–rail contacts.
    pub fn contacts(&self) -> usize {
        self.normal_rows.nrows()
    }

    /// The coefficient names of the affine terms, each once, in order of appearance.
    pub fn coefficient_names(&self) -> Vec<String> {
        let mut names: Vec<String> = Vec::new();
        for (name, _) in self.stiffness_terms.iter().chain(&self.damping_terms) {
            if !names.contains(name) {
                names.push(name.clone());
            }
        }
        names
    }

    /// Checks that every matrix has the shape the mass matrix implies.
    pub fn check_shapes(&self) -> Result<(), ReducedError> {
        let n = self.size();
        let square = |what: &str, m: &Mat<f64>| {
            if m.nrows() == n && m.ncols() == n {
                Ok(())
            } else {
                Err(ReducedError::Shape(format!(
                    "{what} is {}×{}, expected {n}×{n}",
                    m.nrows(),
                    m.ncols()
                )))
            }
        };
        square("mass", &self.mass)?;
        square("stiffness_base", &self.stiffness_base)?;
        square("damping_base", &self.damping_base)?;
        square("friction", &self.friction)?;
        for (name, m) in self.stiffness_terms.iter().chain(&self.damping_terms) {
            square(name, m)?;
        }
        let nc = self.normal_rows.nrows();
        if self.normal_rows.ncols() != n || self.tangent_rows.nrows() != nc || self.tangent_rows.ncols() != n
        {
            return Err(ReducedError::Shape(format!(
                "contact rows are {}×{} and {}×{}, expected c×{n}",
                self.normal_rows.nrows(),
                self.normal_rows.ncols(),
                self.tangent_rows.nrows(),
                self.tangent_rows.ncols()
            )));
        }
        Ok(())
    }

    /// Value of the coefficient `name` at `p`.
    pub fn coefficient(name: &str, p: &Parameters) -> Result<f64, ReducedError> {
        if name == CONTACT_STIFFNESS {
            return Ok(crate::contact::contact_stiffness(p));
        }
        p.get(name)
            .ok_or_else(|| ReducedError::UnknownCoefficient(name.to_string()))
    }

    /// The stiffness (friction included) and damping matrices at `point`, after checking the point.
    pub fn point_matrices(&self, point: &Parameters) -> Result<PointMatrices, ReducedError> {
        self.param_box.check(point, &self.nominal)?;
        self.point_matrices_unchecked(point)
    }

    /// As [`ReducedModel::point_matrices`] without the box check (for the full-basis analysis).
    pub fn point_matrices_unchecked(&self, point: &Parameters) -> Result<PointMatrices, ReducedError> {
        let affine = |base: &Mat<f64>, terms: &[(String, Mat<f64>)]| -> Result<Mat<f64>, ReducedError> {
            let mut m = base.clone();
            for (name, t) in terms {
                let c = Self::coefficient(name, point)?;
                dense::axpy(&mut m, c, t);
            }
            Ok(m)
        };
        let k_h = crate::contact::contact_stiffness(point);
        let mu_eff = if point.sliding != 0.0 { point.mu } else { 0.0 };
        let mut k = affine(&self.stiffness_base, &self.stiffness_terms)?;
        dense::axpy(&mut k, -mu_eff * k_h, &self.friction);
        let c = affine(&self.damping_base, &self.damping_terms)?;
        Ok(PointMatrices { k, c, k_h, mu_eff })
    }
}
