//! Structured projection of the assembled [`System`] onto a basis $B = [\Phi\ \Psi]$ of
//! M-orthonormal real modes Φ ($K\Phi = M\Phi\Omega^2$ at the point p₀ where they were computed)
//! and M-orthonormal extra vectors Ψ (static corrections), without any n × m × m product:
//!
//! * every spring term is $S_i = \sum_s w_s (e_a - e_b)(e_a - e_b)^\top$ along one axis, so
//!   $B^\top S_i B = D_i^\top D_i$ with one row $\sqrt{w_s}(B_a - B_b)$ per spring;
//! * contacts: $B^\top K_c B = \sum_c g_c^\top g_c$, friction $B^\top F B = \sum_c h_c^\top g_c$, with
//!   $g_c = n^\top(B_w - B_r)$, $h_c = t^\top(B_w - B_r)$ (rows of length m);
//! * solids: on the modal block $\Phi^\top K_0\Phi = \Omega^2 - \sum_i c_i(p_0)\,\Phi^\top S_i\Phi$; the
//!   columns of Ψ are projected directly ($B^\top(K_0\Psi)$);
//! * mass: $B^\top M B = I$; Rayleigh damping of the solids $B^\top C_0 B = \beta\, B^\top K_0 B$.
//!
//! The result is the affine reduced model ([`ReducedModel`]): every matrix projected once.

use super::coefficients::coefficient;
use crate::modal::tall;
use crate::model::Parameters;
use crate::reduced::{ParamBox, ReducedModel};
use crate::system::{Csc, System, CONTACT_STIFFNESS};
use faer::{Mat, MatRef, Par};

fn spring_projection(system: &System, basis: MatRef<'_, f64>, name: &str) -> Mat<f64> {
    let springs: Vec<_> = system
        .mesh
        .springs
        .iter()
        .filter(|s| s.stiffness == name || s.damping == name)
        .collect();
    let m = basis.ncols();
    let mut d = Mat::<f64>::zeros(springs.len(), m);
    for (row, s) in springs.iter().enumerate() {
        let dof = |node: usize| system.mesh.node_dofs[node][s.direction];
        let w = s.share.sqrt();
        let a = dof(s.a);
        let b = s.b.and_then(dof);
        for j in 0..m {
            let va = a.map_or(0.0, |i| basis[(i, j)]);
            let vb = b.map_or(0.0, |i| basis[(i, j)]);
            d[(row, j)] = w * (va - vb);
        }
    }
    tall::tn(d.as_ref(), d.as_ref(), Par::rayon(0))
}

fn contact_rows(system: &System, basis: MatRef<'_, f64>) -> (Mat<f64>, Mat<f64>) {
    let m = basis.ncols();
    let nc = system.contacts.len();
    let mut g = Mat::<f64>::zeros(nc, m);
    let mut h = Mat::<f64>::zeros(nc, m);
    for (c, pair) in system.contacts.iter().enumerate() {
        for j in 0..m {
            for axis in 0..3 {
                let rel = basis[(pair.wheel_dofs[axis], j)] - basis[(pair.rail_dofs[axis], j)];
                g[(c, j)] += pair.normal[axis] * rel;
                h[(c, j)] += pair.sliding[axis] * rel;
            }
        }
    }
    (g, h)
}

fn gram(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    tall::tn(a, b, Par::rayon(0))
}

fn apply(a: &Csc, x: MatRef<'_, f64>) -> Mat<f64> {
    tall::sparse_mul(a, x, Par::rayon(0))
}

/// Projects `system` onto `basis` = [Φ (first `omega2.len()` columns) | Ψ], where Φ are modes of
/// K(p0) with eigenvalues `omega2` (rad²/s²) and the whole basis is M-orthonormal.
pub fn project_structured(
    system: &System,
    basis: MatRef<'_, f64>,
    omega2: &[f64],
    p0: &Parameters,
) -> ReducedModel {
    let m = basis.ncols();
    let nm = omega2.len();
    let mut stiffness_terms = Vec::new();
    let mut damping_terms = Vec::new();
    let (g, h) = contact_rows(system, basis);
    for (name, _) in &system.stiffness.terms {
        let p = if name == CONTACT_STIFFNESS {
            gram(g.as_ref(), g.as_ref())
        } else {
            spring_projection(system, basis, name)
        };
        stiffness_terms.push((name.clone(), p));
    }
    for (name, _) in &system.damping.terms {
        // A dashpot group sits on the same springs as its stiffness group: reuse that projection.
        let partner = system
            .mesh
            .springs
            .iter()
            .find(|s| &s.damping == name)
            .map(|s| s.stiffness.clone());
        let p = partner
            .and_then(|k| {
                stiffness_terms
                    .iter()
                    .find(|(n, _)| *n == k)
                    .map(|(_, p)| p.clone())
            })
            .unwrap_or_else(|| spring_projection(system, basis, name));
        damping_terms.push((name.clone(), p));
    }
    // Solids: modal block from the eigenvalues, Ψ columns directly.
    let mut k0 = Mat::<f64>::zeros(m, m);
    for i in 0..nm {
        k0[(i, i)] = omega2[i];
    }
    for (name, p) in &stiffness_terms {
        let c = coefficient(p0, name).unwrap_or(0.0);
        for j in 0..nm {
            for i in 0..nm {
                k0[(i, j)] -= c * p[(i, j)];
            }
        }
    }
    if nm < m {
        let psi = basis.subcols(nm, m - nm);
        let k0_psi = gram(basis, apply(&system.stiffness.base, psi).as_ref());
        for j in nm..m {
            for i in 0..m {
                k0[(i, j)] = k0_psi[(i, j - nm)];
                k0[(j, i)] = k0_psi[(i, j - nm)];
            }
        }
    }
    let beta = 2.0 * p0.steel_damping_ratio / (2.0 * std::f64::consts::PI * p0.steel_damping_ref_hz);
    let damping_base = Mat::from_fn(m, m, |i, j| beta * k0[(i, j)]);
    let mut model = ReducedModel {
        mass: Mat::identity(m, m),
        stiffness_base: k0,
        stiffness_terms,
        damping_base,
        damping_terms,
        friction: gram(h.as_ref(), g.as_ref()),
        normal_rows: g,
        tangent_rows: h,
        nominal: p0.clone(),
        param_box: ParamBox::default(),
        band_hz: [p0.band_lo_hz, p0.band_hi_hz],
        basis_labels: Vec::new(),
        basis: format!(
            "{nm} real modes below {} Hz + {} static corrections",
            p0.basis_hz,
            m - nm
        ),
    };
    model.param_box = ParamBox::default_for(&model.coefficient_names(), p0);
    model
}
