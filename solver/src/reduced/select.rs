//! Basis selection: a reduced model on a subset of the basis vectors of a larger one, chosen by
//! their participation at the contacts, and its detailed evaluation (left/right vectors, labels,
//! sensitivities).
//!
//! With an M-orthonormal basis, the contact flexibility a basis vector j contributes at the
//! contacts is $p_j = \sum_c (g_{cj}^2 + h_{cj}^2)/\omega_j^2$ (g, h the normal and sliding rows).
//! Vectors with negligible $p_j$ neither feel the contact springs nor the friction, so they
//! keep their frictionless, damped eigenvalues and cannot become unstable; the modes that can are
//! spanned by the rest.

use super::sensitivity::{mode_sensitivities, reduced_derivatives};
use super::{ReducedError, ReducedModel};
use crate::model::Parameters;
use crate::stability::{
    effective_damping_ratio, is_unstable, qep_eigenvalues, solve_qep_right, solve_qep_unrefined, QepEigen,
    Sensitivity,
};
use faer::{c64, Mat};
use std::f64::consts::PI;

/// A mode of the reduced model with what the optimizer and the sweeps need.
#[derive(Clone, Debug)]
pub struct DetailedMode {
    pub eigen: QepEigen,
    pub frequency_hz: f64,
    pub effective_damping_ratio: f64,
    pub unstable: bool,
    pub label: String,
    /// dλ/dp per requested parameter (None: the model does not depend on it).
    pub sensitivities: Vec<(String, Option<Sensitivity>)>,
}

impl ReducedModel {
    /// The reduced model on the basis vectors `columns` (indices into this model's basis).
    pub fn select_columns(&self, columns: &[usize]) -> ReducedModel {
        let sub =
            |a: &Mat<f64>| Mat::from_fn(columns.len(), columns.len(), |i, j| a[(columns[i], columns[j])]);
        let rows = |a: &Mat<f64>| Mat::from_fn(a.nrows(), columns.len(), |i, j| a[(i, columns[j])]);
        let terms = |t: &[(String, Mat<f64>)]| t.iter().map(|(n, m)| (n.clone(), sub(m))).collect();
        ReducedModel {
            mass: sub(&self.mass),
            stiffness_base: sub(&self.stiffness_base),
            stiffness_terms: terms(&self.stiffness_terms),
            damping_base: sub(&self.damping_base),
            damping_terms: terms(&self.damping_terms),
            friction: sub(&self.friction),
            normal_rows: rows(&self.normal_rows),
            tangent_rows: rows(&self.tangent_rows),
            nominal: self.nominal.clone(),
            param_box: self.param_box.clone(),
            band_hz: self.band_hz,
            basis: format!(
                "{} of [{}], selected by contact participation",
                columns.len(),
                self.basis
            ),
            basis_labels: columns
                .iter()
                .filter_map(|&j| self.basis_labels.get(j).cloned())
                .collect(),
        }
    }

    /// Contact participation $p_j$ of every basis vector (see the module doc), with ω_j² the
    /// diagonal of the nominal reduced stiffness.
    pub fn contact_participation(&self) -> Result<Vec<f64>, ReducedError> {
        let k = self.point_matrices_unchecked(&self.nominal)?.k;
        Ok((0..self.size())
            .map(|j| {
                let w2 = k[(j, j)].abs().max(1e-30);
                let s: f64 = (0..self.contacts())
                    .map(|c| self.normal_rows[(c, j)].powi(2) + self.tangent_rows[(c, j)].powi(2))
                    .sum();
                s / w2
            })
            .collect())
    }

    /// The vectors whose participation is at least `rel_tol` times the largest.
    pub fn participating_columns(&self, rel_tol: f64) -> Result<Vec<usize>, ReducedError> {
        let p = self.contact_participation()?;
        let max = p.iter().cloned().fold(0.0, f64::max);
        Ok((0..p.len()).filter(|&j| p[j] >= rel_tol * max).collect())
    }

    /// Modes in the band at `point` with left/right vectors, labels and dλ/dp for `names`.
    pub fn evaluate_detailed(
        &self,
        point: &Parameters,
        names: &[&str],
    ) -> Result<Vec<DetailedMode>, ReducedError> {
        let pm = self.point_matrices(point)?;
        // Sensitivities need the left vectors; modes alone (sweeps) do not.
        let solve = if names.is_empty() {
            solve_qep_right
        } else {
            solve_qep_unrefined
        };
        let eig = solve(self.mass.as_ref(), pm.c.as_ref(), pm.k.as_ref())
            .map_err(|e| ReducedError::Eigen(e.to_string()))?;
        let all: Vec<c64> = eig.iter().map(|e| e.lambda).collect();
        let derivatives = reduced_derivatives(self, point, names);
        let band: Vec<QepEigen> = eig
            .into_iter()
            .filter(|e| {
                let f = e.lambda.im / (2.0 * PI);
                !e.real && f >= self.band_hz[0] && f <= self.band_hz[1]
            })
            .collect();
        let refs: Vec<&QepEigen> = band.iter().collect();
        let sensitivities = if names.is_empty() {
            vec![Vec::new(); band.len()]
        } else {
            mode_sensitivities(self, &refs, &all, &pm.c, &derivatives)
        };
        let mut out: Vec<DetailedMode> = band
            .into_iter()
            .zip(sensitivities)
            .map(|(e, sensitivities)| {
                let label = self.label_of(&e.x);
                DetailedMode {
                    frequency_hz: e.lambda.im / (2.0 * PI),
                    effective_damping_ratio: effective_damping_ratio(e.lambda),
                    unstable: is_unstable(e.lambda),
                    label,
                    sensitivities,
                    eigen: e,
                }
            })
            .collect();
        out.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
        Ok(out)
    }

    /// Band modes without sensitivities (from a contact update, say), labelled and sorted by
    /// frequency as [`ReducedModel::evaluate_detailed`] returns them.
    pub fn detailed_modes(&self, band: Vec<QepEigen>) -> Vec<DetailedMode> {
        let none = vec![Vec::new(); band.len()];
        self.detailed_modes_with(band, none)
    }

    /// As [`ReducedModel::detailed_modes`], each mode with its sensitivities.
    pub fn detailed_modes_with(
        &self,
        band: Vec<QepEigen>,
        sensitivities: Vec<Vec<(String, Option<Sensitivity>)>>,
    ) -> Vec<DetailedMode> {
        let mut out: Vec<DetailedMode> = band
            .into_iter()
            .zip(sensitivities)
            .map(|(e, sensitivities)| DetailedMode {
                frequency_hz: e.lambda.im / (2.0 * PI),
                effective_damping_ratio: effective_damping_ratio(e.lambda),
                unstable: is_unstable(e.lambda),
                label: self.label_of(&e.x),
                sensitivities,
                eigen: e,
            })
            .collect();
        out.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
        out
    }

    /// The eigenvalues λ (rad/s, Im λ > 0) in the band at `point`, by increasing frequency, without
    /// vectors: the same eigenvalues as [`ReducedModel::evaluate_detailed`] for less than half
    /// its work.
    pub fn band_eigenvalues(&self, point: &Parameters) -> Result<Vec<c64>, ReducedError> {
        let pm = self.point_matrices(point)?;
        let values = qep_eigenvalues(self.mass.as_ref(), pm.c.as_ref(), pm.k.as_ref())
            .map_err(|e| ReducedError::Eigen(e.to_string()))?;
        Ok(in_band(values, self.band_hz))
    }

    /// Label of the basis vector with the largest share of a reduced eigenvector.
    pub fn label_of(&self, x: &faer::Col<c64>) -> String {
        let (j, _) = (0..x.nrows()).fold((0, 0.0), |b, j| {
            if x[j].norm_sqr() > b.1 {
                (j, x[j].norm_sqr())
            } else {
                b
            }
        });
        self.basis_labels
            .get(j)
            .cloned()
            .unwrap_or_else(|| format!("basis vector {}", j + 1))
    }
}

/// The eigenvalues of `values` with Im λ > 0 whose frequency lies in `band` (Hz), by increasing
/// frequency.
pub(crate) fn in_band(values: Vec<c64>, band: [f64; 2]) -> Vec<c64> {
    let mut values: Vec<c64> = values
        .into_iter()
        .filter(|l| {
            let f = l.im / (2.0 * PI);
            l.im > 0.0 && f >= band[0] && f <= band[1]
        })
        .collect();
    values.sort_by(|a, b| a.im.total_cmp(&b.im));
    values
}
