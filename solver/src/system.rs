//! The assembled model: sparse matrices affine in the track parameters, the contact pairs, and
//! what each degree of freedom belongs to.
//!
//! Equation of motion (SI, displacements in m):
//! $M\ddot u + C(p)\dot u + (K(p) - K_f)u = f$, with
//! $K(p) = K_0 + \sum_i c_i(p) K_i$, $C(p) = C_0 + \sum_i c_i(p) C_i$ and
//! $K_f = \mu\, k_H\, F$ where `F` is the friction coupling per unit μ and unit contact stiffness.
//! The coefficients $c_i$ are parameter values (`K_RV`, `C_SL`, ...) or the Hertz contact stiffness
//! `k_H` (name [`CONTACT_STIFFNESS`]), which depends on `wheel_load`.
//!
//! Axes: x along the track (direction of travel), y lateral (towards the field side), z vertical up.

/// Sparse matrix type of the assembled system (compressed sparse columns).
pub type Csc = faer::sparse::SparseColMat<usize, f64>;

/// Name of the coefficient that multiplies the contact spring matrix: the linearized Hertz
/// stiffness k_H (N/m), computed from `wheel_load`.
pub const CONTACT_STIFFNESS: &str = "k_contact";

/// What a node or DOF belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
pub enum Part {
    /// Wheel 1..=4 (index 0..=3), numbered along +x.
    Wheel(u8),
    Rail,
    /// Sleeper index along +x.
    Sleeper(u16),
}

impl Part {
    /// Display name such as "wheel 3", "rail", "sleeper 12" (1-based for users).
    pub fn name(&self) -> String {
        match self {
            Part::Wheel(i) => format!("wheel {}", i + 1),
            Part::Rail => "rail".into(),
            Part::Sleeper(i) => format!("sleeper {}", i + 1),
        }
    }
}

/// A matrix `base + Σ coefficient(name) · term`.
#[derive(Clone, Debug)]
pub struct AffineMatrix {
    pub base: Csc,
    /// (coefficient name, matrix per unit of that coefficient)
    pub terms: Vec<(String, Csc)>,
}

/// One wheel–rail contact: the wheel node and rail node that touch, the contact normal `n`
/// (unit, pointing from the rail into the wheel) and the sliding direction `t` (unit, in the
/// contact plane: the direction in which the wheel slides relative to the rail).
#[derive(Clone, Debug, PartialEq)]
pub struct ContactPair {
    pub wheel: usize,
    /// Global DOF indices (x, y, z) of the wheel contact node.
    pub wheel_dofs: [usize; 3],
    /// Global DOF indices (x, y, z) of the rail contact node.
    pub rail_dofs: [usize; 3],
    pub normal: [f64; 3],
    pub sliding: [f64; 3],
}

/// Geometry kept for labels and export: node coordinates and 8-node hexahedra.
#[derive(Clone, Debug, Default)]
pub struct MeshInfo {
    /// Node coordinates (m).
    pub nodes: Vec<[f64; 3]>,
    /// Part of each node.
    pub node_part: Vec<Part>,
    /// Global DOF index of each node's (x, y, z) displacement, or `None` where constrained.
    pub node_dofs: Vec<[Option<usize>; 3]>,
    /// Hexahedra (node indices, ABAQUS/VTK C3D8 order) and the part each belongs to.
    pub hexes: Vec<[usize; 8]>,
    pub hex_part: Vec<Part>,
    /// Discrete springs/dashpots: (node a, node b or None for ground, direction 0..3, coefficient
    /// name, share of the per-sleeper or per-wheel total).
    pub springs: Vec<SpringInfo>,
}

/// A grounded or two-node spring/dashpot along a global axis.
#[derive(Clone, Debug, PartialEq)]
pub struct SpringInfo {
    pub a: usize,
    pub b: Option<usize>,
    /// 0 = x, 1 = y, 2 = z.
    pub direction: usize,
    /// Stiffness coefficient name (e.g. "K_RV") and damping coefficient name (e.g. "C_RV").
    pub stiffness: String,
    pub damping: String,
    /// Fraction of the coefficient carried by this spring.
    pub share: f64,
}

/// The assembled system.
#[derive(Clone, Debug)]
pub struct System {
    pub mass: Csc,
    pub stiffness: AffineMatrix,
    pub damping: AffineMatrix,
    /// Friction coupling per unit μ and unit contact stiffness (unsymmetric):
    /// $K_f = \mu k_H F$, $F = \sum_c [t; -t][n; -n]^T$ on (wheel, rail) DOFs of contact c.
    pub friction: Csc,
    pub contacts: Vec<ContactPair>,
    /// Part and axis (0 = x, 1 = y, 2 = z) of each DOF.
    pub dof_part: Vec<Part>,
    pub dof_axis: Vec<u8>,
    pub mesh: MeshInfo,
}

impl System {
    pub fn dofs(&self) -> usize {
        self.mass.nrows()
    }
}
