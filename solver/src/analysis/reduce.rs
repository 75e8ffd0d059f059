//! From a full analysis to the parametric reduced model the FMU, sweeps and the optimizer use:
//! label every basis vector, keep the vectors that participate at the contacts.

use super::labels::energy_split;
use super::ModelAnalysis;
use crate::reduced::ReducedModel;

/// Relative contact participation below which a basis vector is dropped (see
/// [`ReducedModel::participating_columns`]).
pub const DEFAULT_PARTICIPATION_TOL: f64 = 1e-6;

/// Labels of the basis vectors of `analysis` (dominant part and direction of each).
pub fn basis_labels(analysis: &ModelAnalysis) -> Vec<String> {
    let system = &analysis.system;
    let diag: Vec<f64> = (0..system.dofs())
        .map(|j| {
            let rows = system.mass.symbolic().row_idx_of_col_raw(j);
            rows.iter()
                .zip(system.mass.val_of_col(j))
                .filter(|(&i, _)| i == j)
                .map(|(_, v)| *v)
                .sum()
        })
        .collect();
    (0..analysis.basis.ncols())
        .map(|j| {
            let col: Vec<faer::c64> = (0..system.dofs())
                .map(|i| faer::c64::new(analysis.basis[(i, j)], 0.0))
                .collect();
            energy_split(&col, &diag, &system.dof_part, &system.dof_axis).label()
        })
        .collect()
}

/// The reduced model of `analysis` on the basis vectors with contact participation ≥ `tol`
/// times the largest.
pub fn reduced_model(
    analysis: &ModelAnalysis,
    tol: f64,
) -> Result<ReducedModel, crate::reduced::ReducedError> {
    let mut full = analysis.projected.clone();
    full.basis_labels = basis_labels(analysis);
    let columns = full.participating_columns(tol)?;
    Ok(full.select_columns(&columns))
}
