//! Derivatives of the band's eigenvalues after a contact update with respect to the contact
//! parameters `mu` and `wheel_load`, from the same secular equation.
//!
//! A root s of group S is an eigenvalue of the small problem $T(s) = \Lambda_S - B_S^T(I +
//! G_R(s))^{-1}A_S$ ([`super::roots`]), with right and left null vectors u, t of $sI - T(s)$.
//! Differentiating $(sI - T(s; p))\,u = 0$ and multiplying by $t^T$:
//!
//! $\dfrac{ds}{dp} = \dfrac{t^T\,\partial_p T\,u}{t^T (I - T'(s))\,u}$,
//! $\partial_p T = -\partial_p B_S^T Z + B_S^T (I + G_R)^{-1}\,\partial_p G_R\,Z$,
//! $T' = B_S^T (I + G_R)^{-1} G_R' Z$, $Z = (I + G_R)^{-1}A_S$,
//!
//! where $\partial_p b_i = \partial_p\delta_k\,g\bar y_i - \partial_p\delta_f\,h\bar y_i$ is linear in
//! the base's parts (so $\partial_p G_R$ comes from the same local expansions). A pole the change
//! does not reach is a group of its own here, whose derivative is the first-order shift
//! $-\partial_p b_j^T a_j$ (at the base itself every root is such a pole). The results are
//! classified as the dense sensitivities are (`crate::stability::Sensitivity`): near a
//! coalescence (close eigenvalues, or a large condition ‖t‖‖u‖/|tᵀ(I − T′)u|) a derivative is
//! flagged, not returned.

use super::local::LocalSums;
use super::modes::{null_vector, NULL_TOL};
use super::roots::solve_small;
use super::{Change, ContactBase};
use crate::model::Parameters;
use crate::reduced::select::DetailedMode;
use crate::reduced::{ReducedError, ReducedModel};
use crate::stability::sensitivity::{classify, SensitivityOptions};
use crate::stability::Sensitivity;
use faer::{c64, Mat};

/// Relative step of the wheel load for dk_H/dN (the Hertz stiffness is smooth in the load).
const LOAD_STEP: f64 = 1e-6;

impl ContactBase {
    /// The band's modes at `point` (a contact update of this base) with dλ/dp for each of
    /// `names` (`mu`, `wheel_load`), labelled and sorted by frequency.
    pub fn band_modes_with_derivatives(
        &self,
        model: &ReducedModel,
        point: &Parameters,
        names: &[&str],
    ) -> Result<Vec<DetailedMode>, ReducedError> {
        let directions: Vec<(f64, f64)> = names
            .iter()
            .map(|&name| self.direction(point, name))
            .collect::<Result<_, _>>()?;
        let solved = self.solve_modes(model, point)?;
        let change = &solved.change;
        let local = self.local_sums(change);
        let nc = self.a.ncols();
        let rows: Vec<Mat<c64>> = directions
            .iter()
            .map(|&(ddk, ddf)| {
                Mat::from_fn(self.poles(), nc, |i, c| {
                    self.yg[(i, c)] * ddk - self.yh[(i, c)] * ddf
                })
            })
            .collect();
        let partial: Vec<Option<LocalSums<'_>>> = directions
            .iter()
            .zip(&rows)
            .map(|(&(ddk, ddf), b)| self.local.get().map(|e| LocalSums::new(e, &self.a, b, ddk, ddf)))
            .collect();
        let opts = SensitivityOptions::default();
        let mut sensitivities = Vec::with_capacity(solved.band.len());
        for (k, root) in solved.band.iter().enumerate() {
            let own = [root.pole];
            let group: &[usize] = root.group.map_or(&own, |g| &solved.groups[g]);
            let at_root = Root {
                s: root.value,
                group,
                share: solved.shares[k],
            };
            let of_mode = match self.root_derivatives(&at_root, change, local.as_ref(), &rows, &partial) {
                Ok(quotients) => quotients
                    .into_iter()
                    .map(|(num, den, condition)| {
                        classify(at_root.s, -num, den, condition, &solved.all, &opts)
                    })
                    .collect(),
                Err(e) => {
                    // A root too close to another for its small problem (exactly repeated poles)
                    // is near a coalescence anyway: flagged. Any other failure refuses the update.
                    let flagged = classify(
                        at_root.s,
                        c64::new(0.0, 0.0),
                        c64::new(0.0, 0.0),
                        f64::INFINITY,
                        &solved.all,
                        &opts,
                    );
                    match flagged {
                        Sensitivity::NearCoalescence { rel_gap, .. }
                            if rel_gap < opts.coalescence_rel_gap =>
                        {
                            vec![flagged; names.len()]
                        }
                        _ => return Err(e),
                    }
                }
            };
            sensitivities.push(
                names
                    .iter()
                    .map(|n| n.to_string())
                    .zip(of_mode.into_iter().map(Some))
                    .collect(),
            );
        }
        Ok(model.detailed_modes_with(solved.modes, sensitivities))
    }

    /// For each direction (its rows ∂b and their local sums): the numerator tᵀ∂T u, the
    /// denominator tᵀ(I − T′)u and the condition ‖t‖‖u‖/|tᵀ(I − T′)u| at `root`.
    fn root_derivatives(
        &self,
        root: &Root<'_>,
        change: &Change,
        local: Option<&LocalSums<'_>>,
        rows: &[Mat<c64>],
        partial: &[Option<LocalSums<'_>>],
    ) -> Result<Vec<(c64, c64, f64)>, ReducedError> {
        let (s, group) = (root.s, root.group);
        let nc = self.a.ncols();
        let problem = self.group_problem(s, group, local, change)?;
        let u = null_vector(&problem.small, root.share, NULL_TOL * s.norm())?;
        let t = null_vector(
            &problem.small.transpose().to_owned(),
            root.share,
            NULL_TOL * s.norm(),
        )?;
        // Z u, then (I + G_R)⁻¹ applied to G_R' Z u and to each ∂G_R Z u.
        let zu = Mat::<c64>::from_fn(nc, 1, |c, _| {
            (0..group.len()).map(|l| problem.z[(c, l)] * u[l]).sum()
        });
        let through = |m: &Mat<c64>| -> Result<Vec<c64>, ReducedError> {
            let y = solve_small(problem.ig.as_ref(), (m * &zu).as_ref())?;
            Ok((0..nc).map(|c| y[(c, 0)]).collect())
        };
        let b_dot = |rows: &Mat<c64>, j: usize, v: &[c64]| (0..nc).map(|c| rows[(j, c)] * v[c]).sum::<c64>();
        let zu_col: Vec<c64> = (0..nc).map(|c| zu[(c, 0)]).collect();
        let slope = through(&problem.g1)?;
        let den: c64 = (0..group.len())
            .map(|p| t[p] * (u[p] - b_dot(&change.b, group[p], &slope)))
            .sum();
        let norm = |v: &[c64]| v.iter().map(|x| x.norm_sqr()).sum::<f64>().sqrt();
        let condition = norm(&t) * norm(&u) / den.norm();
        rows.iter()
            .zip(partial)
            .map(|(rows, partial)| {
                let (dg, _) = self.rest_sums(s, group, partial.as_ref(), rows);
                let y = through(&Mat::<c64>::from_fn(nc, nc, |p, q| dg[p * nc + q]))?;
                let num: c64 = (0..group.len())
                    .map(|p| t[p] * (b_dot(&change.b, group[p], &y) - b_dot(rows, group[p], &zu_col)))
                    .sum();
                Ok((num, den, condition))
            })
            .collect()
    }

    /// (∂δ_k/∂p, ∂δ_f/∂p) of contact parameter `name` at `point`.
    fn direction(&self, point: &Parameters, name: &str) -> Result<(f64, f64), ReducedError> {
        let sliding = point.sliding != 0.0;
        match name {
            "mu" => Ok((
                0.0,
                if sliding {
                    crate::contact::contact_stiffness(point)
                } else {
                    0.0
                },
            )),
            "wheel_load" => {
                let at = |f: f64| {
                    let mut p = point.clone();
                    p.wheel_load *= f;
                    crate::contact::contact_stiffness(&p)
                };
                let dk_h = (at(1.0 + LOAD_STEP) - at(1.0 - LOAD_STEP)) / (2.0 * LOAD_STEP * point.wheel_load);
                let mu_eff = if sliding { point.mu } else { 0.0 };
                Ok((if self.contact_term { dk_h } else { 0.0 }, mu_eff * dk_h))
            }
            other => Err(ReducedError::Eigen(format!(
                "contact update: no derivative with respect to `{other}` (only mu and wheel_load)"
            ))),
        }
    }
}

/// A band root and its group, with its share of a null space (see `modes::coincident_share`).
struct Root<'a> {
    s: c64,
    group: &'a [usize],
    share: (usize, usize),
}

/// Whether every name is a contact parameter with a derivative from the update.
pub fn contact_derivatives_cover(names: &[&str]) -> bool {
    !names.is_empty() && names.iter().all(|n| matches!(*n, "mu" | "wheel_load"))
}
