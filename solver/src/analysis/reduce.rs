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

/// Real modes up to this multiple of the top of the band are always kept.
pub const BAND_MARGIN: f64 = 1.1;

/// The reduced model of `analysis`: every real mode below `BAND_MARGIN` × the top of the band
/// (lightly damped modes that couple only weakly at the contacts, such as the wheels' axial
/// modes, can still be destabilized), the modes above it whose contact participation is at least
/// `tol` times the largest of any real mode, and all static correction vectors.
pub fn reduced_model(
    analysis: &ModelAnalysis,
    tol: f64,
) -> Result<ReducedModel, crate::reduced::ReducedError> {
    let mut full = analysis.projected.clone();
    full.basis_labels = basis_labels(analysis);
    let participation = full.contact_participation()?;
    let modes = analysis.omega2.len();
    let top = (2.0 * std::f64::consts::PI * BAND_MARGIN * analysis.report.band_hz[1]).powi(2);
    let max_modal = participation[..modes].iter().cloned().fold(0.0, f64::max);
    let columns: Vec<usize> = (0..full.size())
        .filter(|&j| j >= modes || analysis.omega2[j] <= top || participation[j] >= tol * max_modal)
        .collect();
    Ok(full.select_columns(&columns))
}
