//! The checks of a contact base and of its updates (see [`super`]): the moment identities of the
//! expansion, the trace identities of each result, and the expansion error at a point.

use super::{ContactBase, IDENTITY_TOL, MOMENT_TOL};
use crate::reduced::{ReducedError, ReducedModel};
use faer::{c64, Mat};

impl ContactBase {
    /// The contact flexibilities of the base stiffness K₀ for the inverse trace identity.
    pub(super) fn flexibilities(
        &mut self,
        model: &ReducedModel,
        k0: &Mat<f64>,
        c: &Mat<f64>,
    ) -> Result<(), ReducedError> {
        let (g, h) = (&model.normal_rows, &model.tangent_rows);
        let (nc, n) = (g.nrows(), g.ncols());
        let w = Mat::<f64>::from_fn(n, 2 * nc, |r, j| if j < nc { g[(j, r)] } else { h[(j - nc, r)] });
        let singular = || ReducedError::Eigen("contact update: the base stiffness is singular".into());
        let u = crate::reduced::dense::Lu::new(k0.as_ref())
            .ok_or_else(singular)?
            .solve(w.as_ref());
        // (g K₀⁻¹)ᵀ = K₀⁻ᵀ gᵀ
        let v = crate::reduced::dense::Lu::new(k0.transpose())
            .ok_or_else(singular)?
            .solve(w.as_ref().subcols(0, nc));
        self.flex = crate::reduced::dense::mul(g.as_ref(), u.as_ref());
        let cu = crate::reduced::dense::mul(c.as_ref(), u.as_ref());
        self.flex_damped = crate::reduced::dense::mul(v.transpose(), cu.as_ref());
        Ok(())
    }

    /// The moment identities of the expansion (module docs), for the normal and sliding rows.
    pub(super) fn check_moments(&self, model: &ReducedModel) -> Result<(), ReducedError> {
        let nc = model.normal_rows.nrows();
        for (y, target, what) in [
            (&self.yg, &self.mass_gg, "normal"),
            (&self.yh, &self.mass_gh, "sliding"),
        ] {
            let (mut m0, mut m1) = (Mat::<c64>::zeros(nc, nc), Mat::<c64>::zeros(nc, nc));
            let (mut s0, mut s1) = (0.0, 0.0);
            for i in 0..self.lambda.len() {
                let an: f64 = (0..nc).map(|c| self.a[(i, c)].norm_sqr()).sum::<f64>().sqrt();
                let yn: f64 = (0..nc).map(|c| y[(i, c)].norm_sqr()).sum::<f64>().sqrt();
                s0 += an * yn;
                s1 += an * yn * self.lambda[i].norm();
                for p in 0..nc {
                    for q in 0..nc {
                        let t = self.a[(i, p)] * y[(i, q)];
                        m0[(p, q)] += t;
                        m1[(p, q)] += t * self.lambda[i];
                    }
                }
            }
            let e0 = m0.norm_l2();
            let e1 = Mat::from_fn(nc, nc, |p, q| m1[(p, q)] - target[(p, q)]).norm_l2();
            if !(e0 <= MOMENT_TOL * s0 && e1 <= MOMENT_TOL * s1.max(target.norm_l2())) {
                return Err(ReducedError::Eigen(format!(
                    "contact update: the base eigenvectors do not expand the {what} contact flexibility (moment errors {:.1e}, {:.1e})",
                    e0 / s0.max(f64::MIN_POSITIVE),
                    e1 / s1.max(f64::MIN_POSITIVE)
                )));
            }
        }
        Ok(())
    }

    /// Relative error of the contact flexibilities $g Q(s)^{-1}[g^T\ h^T]$ at `s` (rad/s) from the
    /// expansion against a direct solve with the base matrices of `model`.
    pub fn expansion_error(&self, model: &ReducedModel, s: c64) -> Result<f64, ReducedError> {
        let pm = model.point_matrices(&self.key)?;
        let (g, h) = (&model.normal_rows, &model.tangent_rows);
        let (nc, n) = (g.nrows(), g.ncols());
        let q = Mat::<c64>::from_fn(n, n, |i, j| {
            s * s * model.mass[(i, j)] + s * pm.c[(i, j)] + pm.k[(i, j)]
        });
        let w = Mat::<c64>::from_fn(n, 2 * nc, |r, j| {
            c64::new(if j < nc { g[(j, r)] } else { h[(j - nc, r)] }, 0.0)
        });
        let lu = crate::reduced::dense::Lu::new(q.as_ref())
            .ok_or_else(|| ReducedError::Eigen("contact update: Q(s) is singular".into()))?;
        let x = lu.solve(w.as_ref());
        let direct = Mat::<c64>::from_fn(nc, 2 * nc, |p, j| (0..n).map(|r| x[(r, j)] * g[(p, r)]).sum());
        let expanded = Mat::<c64>::from_fn(nc, 2 * nc, |p, j| {
            (0..self.poles())
                .map(|i| {
                    self.a[(i, p)]
                        * if j < nc {
                            self.yg[(i, j)]
                        } else {
                            self.yh[(i, j - nc)]
                        }
                        / (s - self.lambda[i])
                })
                .sum()
        });
        let diff = Mat::<c64>::from_fn(nc, 2 * nc, |p, j| direct[(p, j)] - expanded[(p, j)]);
        Ok(diff.norm_l2() / direct.norm_l2())
    }

    pub(super) fn check_traces(&self, values: &[c64], dk: f64, df: f64) -> Result<(), ReducedError> {
        let sum: c64 = values.iter().sum();
        let sum_sq: c64 = values.iter().map(|s| s * s).sum();
        let trace_of = |m: &Mat<f64>| (0..m.nrows()).map(|i| m[(i, i)]).sum::<f64>();
        let trace = dk * trace_of(&self.mass_gg) - df * trace_of(&self.mass_gh);
        let e1 = (sum - self.sum).norm();
        let e2 = (sum_sq - self.sum_sq + 2.0 * trace).norm();
        let nc = self.a.ncols();
        let mix = |p: &Mat<f64>| {
            Mat::<c64>::from_fn(nc, nc, |i, j| c64::new(dk * p[(i, j)] - df * p[(i, nc + j)], 0.0))
        };
        let ipd = Mat::<c64>::from_fn(nc, nc, |i, j| {
            mix(&self.flex)[(i, j)] + if i == j { 1.0 } else { 0.0 }
        });
        let rhs = mix(&self.flex_damped);
        let inv_change: c64 = super::roots::solve_small(ipd.as_ref(), rhs.as_ref())
            .map(|x| (0..nc).map(|i| x[(i, i)]).sum())
            .unwrap_or(c64::new(f64::NAN, 0.0));
        let sum_inv: c64 = values.iter().map(|s| s.inv()).sum();
        let e3 = (sum_inv - self.sum_inv - inv_change).norm();
        let errors = [e1 / self.scale, e2 / self.scale_sq, e3 / self.scale_inv];
        if values.len() != self.poles() || !errors.iter().all(|e| *e <= IDENTITY_TOL) {
            return Err(ReducedError::Eigen(format!(
                "contact update: the trace identities fail (relative errors {:.1e}, {:.1e}, {:.1e})",
                errors[0], errors[1], errors[2]
            )));
        }
        Ok(())
    }
}
