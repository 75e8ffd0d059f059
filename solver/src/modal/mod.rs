//! Real (undamped) modes of the symmetric pencil $(K, M)$:
//!
//! $$K \varphi = \omega^2 M \varphi,\qquad \Phi^\top M \Phi = I,$$
//!
//! with $K$ symmetric positive semi-definite (rigid-body modes allowed) and $M$
//! symmetric positive definite, both stored as full sparse matrices (both
//! triangles). Units: $\omega^2$ in rad²/s², frequencies in Hz.
//!
//! * [`ldlt`]: sparse $LDL^\top$ of $K - \sigma M$ with its inertia (Sturm count).
//! * [`lanczos`]: shift-invert block Lanczos in the $M$ inner product.
//! * `reorth`: reorthogonalization of each new Lanczos block.
//! * [`slicing`]: spectrum slicing with inertia counts, the public [`real_modes`].
//! * `lanes`: the lanes' work queues, with work stealing between the two facing lanes.
//! * [`dense`]: a dense reference solver for tests and small problems.
//! * [`tall`]: products of tall dense matrices, parallel over row blocks.

pub mod dense;
pub mod lanczos;
mod lanes;
pub mod ldlt;
mod plan;
mod reorth;
pub mod slicing;
pub mod tall;

pub use dense::dense_generalized_symmetric;
pub use ldlt::{ShiftPencil, ShiftedFactor};
pub use slicing::{real_modes, ModalStats, RealModeOptions, RealModes};

/// Sparse matrix type used by all analyses: compressed sparse columns, `usize` indices.
pub type Csc = faer::sparse::SparseColMat<usize, f64>;

/// Errors of the real-mode analysis.
#[derive(Debug, thiserror::Error)]
pub enum ModalError {
    /// Matrix dimensions are inconsistent.
    #[error("dimension mismatch: {what} (expected {expected}, got {got})")]
    Dimension {
        /// Which quantity is wrong.
        what: &'static str,
        /// Expected size.
        expected: usize,
        /// Actual size.
        got: usize,
    },
    /// An option is outside its allowed range.
    #[error("invalid option `{name}` = {value}: {allowed}")]
    InvalidOption {
        /// Option name.
        name: &'static str,
        /// Offending value (formatted).
        value: String,
        /// Allowed range.
        allowed: &'static str,
    },
    /// A matrix contains NaN or infinite entries.
    #[error("matrix `{0}` contains non-finite entries")]
    NonFinite(&'static str),
    /// The symbolic analysis failed (out of memory).
    #[error("symbolic factorization failed: {0}")]
    Symbolic(String),
    /// $K - \sigma M$ had a zero pivot at every perturbed shift tried.
    #[error("LDLᵀ of K − σM hit a zero pivot at σ = {sigma} after {attempts} perturbations")]
    ZeroPivot {
        /// Last shift tried (rad²/s²).
        sigma: f64,
        /// Number of attempts.
        attempts: usize,
    },
    /// The mass matrix is not positive definite.
    #[error("mass matrix is not positive definite")]
    MassNotPositiveDefinite,
    /// A dense eigensolver did not converge.
    #[error("dense eigensolver did not converge")]
    DenseNoConvergence,
    /// Lanczos could not converge the required number of modes in a slice that
    /// cannot be split any further.
    #[error("block Lanczos did not converge {expected} modes in [{lo}, {hi}] rad²/s² (found {found})")]
    NotConverged {
        /// Slice lower bound (rad²/s²).
        lo: f64,
        /// Slice upper bound (rad²/s²).
        hi: f64,
        /// Modes counted by inertia.
        expected: usize,
        /// Converged modes.
        found: usize,
    },
    /// The upper bound for `count` mode could not be bracketed.
    #[error("could not bracket {wanted} modes (reached ω² = {reached} with {found} modes)")]
    Bracket {
        /// Requested count.
        wanted: usize,
        /// Highest shift tried (rad²/s²).
        reached: f64,
        /// Modes counted below it.
        found: usize,
    },
}

/// Checks that a sparse matrix is square of size `n` with finite entries.
pub(crate) fn check_matrix(a: &Csc, n: usize, name: &'static str) -> Result<(), ModalError> {
    if a.nrows() != n || a.ncols() != n {
        return Err(ModalError::Dimension {
            what: name,
            expected: n,
            got: if a.nrows() != n { a.nrows() } else { a.ncols() },
        });
    }
    if a.val().iter().any(|v| !v.is_finite()) {
        return Err(ModalError::NonFinite(name));
    }
    Ok(())
}
