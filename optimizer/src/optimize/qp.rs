//! The epigraph trust-region subproblem, solved with clarabel:
//!
//! $$\min_{d,t,v}\; t + \rho v + \tfrac12 d^T B d \quad\text{s.t.}\quad
//! f_k - F + g_k^T d \le t,\; c_j + a_j^T d \le v,\; v \ge 0,\;
//! \max(-\Delta, -z) \le d \le \min(\Delta, 1 - z).$$
//!
//! `d = 0, t = 0, v = max(0, c)` is always feasible, so the subproblem never fails for lack of a
//! feasible point; the elastic variable `v` keeps it feasible when the linearized constraints
//! cannot be met inside the trust region.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus};

/// A linear piece `offset + gradᵀd`.
#[derive(Debug, Clone)]
pub struct Cut {
    pub offset: f64,
    pub grad: Vec<f64>,
}

/// Data of one subproblem.
#[derive(Debug, Clone)]
pub struct Subproblem<'a> {
    /// Mode pieces f_k − F + g_kᵀd (offset f_k − F).
    pub pieces: &'a [Cut],
    /// Constraint pieces c_j + a_jᵀd.
    pub constraints: &'a [Cut],
    /// Symmetric n×n model Hessian, row-major.
    pub hessian: &'a [f64],
    pub z: &'a [f64],
    pub radius: f64,
    pub penalty: f64,
}

/// Solution of a subproblem.
#[derive(Debug, Clone)]
pub struct Step {
    pub d: Vec<f64>,
    /// Model value t + ρv + ½dᵀBd.
    pub model: f64,
    /// Multipliers of the mode pieces (sum to one at a solution) and of the constraints.
    pub piece_duals: Vec<f64>,
    pub constraint_duals: Vec<f64>,
}

/// Why the subproblem failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum QpError {
    #[error("trust-region subproblem: clarabel setup failed: {0}")]
    Setup(String),
    #[error("trust-region subproblem: clarabel stopped with status {0}")]
    Status(String),
}

/// Solves the subproblem.
pub fn solve(sp: &Subproblem) -> Result<Step, QpError> {
    let n = sp.z.len();
    let (it, iv) = (n, n + 1);
    let nv = n + 2;
    // P: upper triangle of B (d block), zero for t and v.
    let (mut pi, mut pj, mut pv) = (vec![], vec![], vec![]);
    for i in 0..n {
        for j in i..n {
            let b = sp.hessian[i * n + j];
            if b != 0.0 {
                pi.push(i);
                pj.push(j);
                pv.push(b);
            }
        }
    }
    let p = CscMatrix::new_from_triplets(nv, nv, pi, pj, pv);
    let mut q = vec![0.0; nv];
    q[it] = 1.0;
    q[iv] = sp.penalty;
    let (mut ai, mut aj, mut av, mut b) = (vec![], vec![], vec![], vec![]);
    let mut row = 0;
    let mut push_row = |coefs: &[(usize, f64)], rhs: f64, b: &mut Vec<f64>| {
        for &(j, c) in coefs {
            if c != 0.0 {
                ai.push(row);
                aj.push(j);
                av.push(c);
            }
        }
        b.push(rhs);
        row += 1;
    };
    for c in sp.pieces {
        let mut coefs: Vec<(usize, f64)> = c.grad.iter().copied().enumerate().collect();
        coefs.push((it, -1.0));
        push_row(&coefs, -c.offset, &mut b);
    }
    for c in sp.constraints {
        let mut coefs: Vec<(usize, f64)> = c.grad.iter().copied().enumerate().collect();
        coefs.push((iv, -1.0));
        push_row(&coefs, -c.offset, &mut b);
    }
    push_row(&[(iv, -1.0)], 0.0, &mut b);
    for (k, zk) in sp.z.iter().enumerate() {
        push_row(&[(k, 1.0)], sp.radius.min(1.0 - zk).max(0.0), &mut b);
        push_row(&[(k, -1.0)], sp.radius.min(*zk).max(0.0), &mut b);
    }
    let m = b.len();
    let a = CscMatrix::new_from_triplets(m, nv, ai, aj, av);
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .max_iter(200)
        .build()
        .map_err(|e| QpError::Setup(format!("{e:?}")))?;
    let cones = [NonnegativeConeT(m)];
    let mut solver =
        DefaultSolver::new(&p, &q, &a, &b, &cones, settings).map_err(|e| QpError::Setup(format!("{e:?}")))?;
    solver.solve();
    let sol = &solver.solution;
    if !matches!(sol.status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
        return Err(QpError::Status(format!("{:?}", sol.status)));
    }
    let d: Vec<f64> = sol.x[..n]
        .iter()
        .zip(sp.z)
        .map(|(d, z)| d.clamp(-z, 1.0 - z))
        .collect();
    let lin = |c: &Cut| c.offset + c.grad.iter().zip(&d).map(|(g, d)| g * d).sum::<f64>();
    let t = sp.pieces.iter().map(lin).fold(f64::NEG_INFINITY, f64::max);
    let v = sp.constraints.iter().map(lin).fold(0.0, f64::max);
    let mut quad = 0.0;
    for i in 0..n {
        for j in 0..n {
            quad += 0.5 * d[i] * sp.hessian[i * n + j] * d[j];
        }
    }
    let np = sp.pieces.len();
    Ok(Step {
        model: t + sp.penalty * v + quad,
        d,
        piece_duals: sol.z[..np].to_vec(),
        constraint_duals: sol.z[np..np + sp.constraints.len()].to_vec(),
    })
}
