//! Static rail deflection under the wheel loads: K(p) u = f with each wheel's load `wheel_load`
//! applied downwards at its rail contact node (the wheel is not in the load path, so the result
//! is the track's own deflection), reported as the largest downward displacement of a rail
//! contact node (mm). Track design practice for ballastless high-speed track keeps it between
//! about 0.5 mm (too stiff: high dynamic loads) and 2 mm (too soft: rail stresses, gauge).

use super::coefficients::evaluate;
use crate::modal::{ModalError, ShiftPencil, ShiftedFactor};
use crate::model::Parameters;
use crate::system::System;
use faer::{Mat, Par};

/// Design limits of the static rail deflection under one wheel load (mm).
pub const RAIL_DEFLECTION_LIMITS_MM: [f64; 2] = [0.5, 2.0];

/// Unit-load vector: −1 N along z at every rail contact node.
pub fn rail_load_pattern(system: &System) -> Mat<f64> {
    let mut f = Mat::<f64>::zeros(system.dofs(), 1);
    for c in &system.contacts {
        f[(c.rail_dofs[2], 0)] = -1.0;
    }
    f
}

/// Largest downward deflection (mm) of the rail contact nodes under the wheel loads at `p`.
pub fn rail_deflection_mm(system: &System, p: &Parameters) -> Result<f64, ModalError> {
    let k = evaluate(&system.stiffness, p).map_err(ModalError::Symbolic)?;
    let pencil = ShiftPencil::new(&k, &system.mass, Par::Seq)?;
    // A tiny negative shift keeps the factorization regular; its effect is ~1e-12 relative.
    let factor = ShiftedFactor::new(&pencil, -1e-6)?;
    let mut u = rail_load_pattern(system);
    u *= faer::Scale(p.wheel_load);
    factor.solve_in_place(u.as_mut())?;
    let worst = system
        .contacts
        .iter()
        .map(|c| -u[(c.rail_dofs[2], 0)])
        .fold(f64::MIN, f64::max);
    Ok(worst * 1e3)
}
