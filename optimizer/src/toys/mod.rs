//! Toy models with known behaviour, for tests and examples: the 2-DOF mode-coupling oscillator
//! of Hoffmann et al. (2002) with its exact flutter threshold, and a 6-DOF wheel–rail friction toy
//! whose fastener parameters carry the project's names.

mod dense;

pub use dense::DenseToy;
use faer::Mat;

/// Parameters of the Hoffmann oscillator: M = mI, C = diag(c1, c2),
/// K(μ) = [[k11, k12 − μ k3], [k12, k22 + k3]].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hoffmann {
    pub m: f64,
    pub c1: f64,
    pub c2: f64,
    pub k11: f64,
    pub k12: f64,
    pub k22: f64,
    pub k3: f64,
}

impl Default for Hoffmann {
    fn default() -> Self {
        Hoffmann {
            m: 1.0,
            c1: 0.5,
            c2: 0.5,
            k11: 1.0e4,
            k12: 2.0e3,
            k22: 5.0e3,
            k3: 5.0e3,
        }
    }
}

impl Hoffmann {
    /// Exact flutter threshold for equal damping c = c1 = c2:
    /// μ_c = [(a − d)² + 4k12² + 2c²(a + d)/m] / (4 k12 k3), a = k11, d = k22 + k3.
    pub fn threshold(&self) -> f64 {
        let (a, d, c) = (self.k11, self.k22 + self.k3, self.c1);
        ((a - d).powi(2) + 4.0 * self.k12.powi(2) + 2.0 * c * c * (a + d) / self.m)
            / (4.0 * self.k12 * self.k3)
    }

    /// The model, with parameters `mu` (default 0), `c1`, `c2`.
    pub fn model(&self) -> DenseToy {
        let mut t = DenseToy::new(2);
        t.mass = vec![self.m; 2];
        t.k0 = Mat::from_fn(2, 2, |i, j| {
            [[self.k11, self.k12], [self.k12, self.k22 + self.k3]][i][j]
        });
        let mu = t.parameter("mu", 0.0);
        t.k_terms.push((
            mu,
            Mat::from_fn(2, 2, |i, j| if (i, j) == (0, 1) { -self.k3 } else { 0.0 }),
        ));
        let c1 = t.parameter("c1", self.c1);
        let c2 = t.parameter("c2", self.c2);
        t.c_terms.push((c1, unit(2, 0, 0)));
        t.c_terms.push((c2, unit(2, 1, 1)));
        t.dof_labels = vec!["x1".into(), "x2".into()];
        t
    }
}

fn unit(n: usize, i: usize, j: usize) -> Mat<f64> {
    Mat::from_fn(n, n, |r, c| f64::from(u8::from((r, c) == (i, j))))
}

/// A spring (or dashpot) of unit value between DOFs `i` and `j` (`None`: to ground).
fn link(n: usize, i: usize, j: Option<usize>) -> Mat<f64> {
    let mut m = unit(n, i, i);
    if let Some(j) = j {
        m[(j, j)] += 1.0;
        m[(i, j)] -= 1.0;
        m[(j, i)] -= 1.0;
    }
    m
}

/// Inclination (rad) of the contact normal of the friction toy from vertical.
pub const CONTACT_ANGLE: f64 = 0.3;

/// DOFs of the friction toy.
pub const FRICTION_TOY_DOFS: [&str; 6] = [
    "wheel vertical",
    "wheel lateral",
    "rail vertical",
    "rail lateral",
    "sleeper vertical",
    "sleeper lateral",
];

/// Nominal fastener values of the friction toy (the project's defaults).
pub const FRICTION_TOY_NOMINAL: [(&str, f64); 5] = [
    ("mu", 0.4),
    ("K_RV", 5.0e7),
    ("K_RL", 2.5e7),
    ("C_RV", 5000.0),
    ("C_RL", 5200.0),
];

/// A 6-DOF wheel–rail friction toy: a wheel (one vertical and one lateral modal DOF on springs to
/// the axle), the rail (vertical, lateral) on fasteners `K_RV`, `K_RL`, `C_RV`, `C_RL`, a sleeper on
/// the bed, a vertical contact spring, a lateral creep spring, and lateral sliding: the friction
/// force μ·k_c·(z_r − z_w) acts laterally on the wheel and, opposite, on the rail. Parameters
/// `mu`, `K_RV`, `K_RL`, `C_RV`, `C_RL` (defaults [`FRICTION_TOY_NOMINAL`]).
pub fn friction_toy() -> DenseToy {
    friction_toy_with_angle(CONTACT_ANGLE)
}

/// The friction toy with another contact angle α (rad); with α = 0 the vertical and lateral
/// systems are uncoupled at μ = 0 (their modes cross exactly) and friction couples them one way
/// only (no instability).
pub fn friction_toy_with_angle(alpha: f64) -> DenseToy {
    let n = 6;
    let mut t = DenseToy::new(n);
    t.mass = vec![60.0, 60.0, 30.0, 30.0, 150.0, 150.0];
    t.dof_labels = FRICTION_TOY_DOFS.iter().map(|s| s.to_string()).collect();
    let (kc, kl) = (4.0e8, 2.0e8);
    let (kwv, kwl) = (6.0e8, 3.5e8);
    let (ksv, ksl) = (8.9e7, 5.0e7);
    let (csv, csl) = (8.98e4, 4.0e4);
    let cw = 150.0;
    t.k0 = link(n, 1, Some(3)) * faer::Scale(kl)
        + link(n, 0, None) * faer::Scale(kwv)
        + link(n, 1, None) * faer::Scale(kwl)
        + link(n, 4, None) * faer::Scale(ksv)
        + link(n, 5, None) * faer::Scale(ksl);
    t.c0 = link(n, 0, None) * faer::Scale(cw)
        + link(n, 1, None) * faer::Scale(cw)
        + link(n, 4, None) * faer::Scale(csv)
        + link(n, 5, None) * faer::Scale(csl);
    let idx: Vec<usize> = FRICTION_TOY_NOMINAL
        .iter()
        .map(|(name, v)| t.parameter(name, *v))
        .collect();
    // (y, z) DOFs of wheel and rail, contact normal n and sliding direction t in the (y, z) plane.
    let (w, r) = ([1, 0], [3, 2]);
    let nrm = [alpha.sin(), alpha.cos()];
    let tan = [alpha.cos(), -alpha.sin()];
    // Compression δ = nᵀ(u_r − u_w); contact spring k_c δ²/2; friction force μ k_c δ t on the
    // rail and −μ k_c δ t on the wheel, moved to the left-hand side (K − K_f per unit μ).
    let mut kf = Mat::<f64>::zeros(n, n);
    for a in 0..2 {
        for b in 0..2 {
            let kn = kc * nrm[a] * nrm[b];
            t.k0[(r[a], r[b])] += kn;
            t.k0[(w[a], w[b])] += kn;
            t.k0[(r[a], w[b])] -= kn;
            t.k0[(w[a], r[b])] -= kn;
            let kt = kc * tan[a] * nrm[b];
            kf[(w[a], r[b])] += kt;
            kf[(w[a], w[b])] -= kt;
            kf[(r[a], r[b])] -= kt;
            kf[(r[a], w[b])] += kt;
        }
    }
    t.k_terms.push((idx[0], kf));
    t.k_terms.push((idx[1], link(n, 2, Some(4))));
    t.k_terms.push((idx[2], link(n, 3, Some(5))));
    t.c_terms.push((idx[3], link(n, 2, Some(4))));
    t.c_terms.push((idx[4], link(n, 3, Some(5))));
    t
}
