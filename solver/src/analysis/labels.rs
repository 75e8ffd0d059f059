//! Mode labels from kinetic-energy fractions: the part (wheel k, rail, sleepers) and direction
//! (longitudinal x, lateral y, vertical z) holding most of $\sum_i m_{ii}|\varphi_i|^2$.

use crate::system::Part;
use faer::c64;
use std::collections::HashMap;

const AXES: [&str; 3] = ["longitudinal", "lateral", "vertical"];

/// Energy fractions of one mode by part name ("wheel 1", "rail", "sleepers") and axis.
#[derive(Clone, Debug, serde::Serialize)]
pub struct EnergySplit {
    pub part: String,
    pub axis: String,
    /// Fraction of the mode's kinetic energy in `part` (0–1).
    pub part_fraction: f64,
    /// Fraction of that part's energy along `axis` (0–1).
    pub axis_fraction: f64,
}

fn group(part: Part) -> String {
    match part {
        Part::Sleeper(_) => "sleepers".into(),
        other => other.name(),
    }
}

/// Dominant part and direction of a complex shape `phi` with diagonal mass `mass_diag`.
pub fn energy_split(phi: &[c64], mass_diag: &[f64], dof_part: &[Part], dof_axis: &[u8]) -> EnergySplit {
    let mut by_part: HashMap<String, [f64; 3]> = HashMap::new();
    let mut total = 0.0;
    for i in 0..phi.len() {
        let e = mass_diag[i] * phi[i].norm_sqr();
        total += e;
        by_part.entry(group(dof_part[i])).or_insert([0.0; 3])[dof_axis[i] as usize % 3] += e;
    }
    let (part, axes) = by_part
        .into_iter()
        .max_by(|a, b| a.1.iter().sum::<f64>().total_cmp(&b.1.iter().sum::<f64>()))
        .unwrap_or_else(|| ("none".into(), [0.0; 3]));
    let part_energy: f64 = axes.iter().sum();
    let (axis, axis_energy) = (0..3)
        .map(|a| (a, axes[a]))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or((0, 0.0));
    EnergySplit {
        part,
        axis: AXES[axis].into(),
        part_fraction: if total > 0.0 { part_energy / total } else { 0.0 },
        axis_fraction: if part_energy > 0.0 {
            axis_energy / part_energy
        } else {
            0.0
        },
    }
}

impl EnergySplit {
    /// E.g. "wheel 3 lateral".
    pub fn label(&self) -> String {
        format!("{} {}", self.part, self.axis)
    }
}
