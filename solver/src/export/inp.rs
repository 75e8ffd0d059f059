//! The model as a CalculiX / ABAQUS input deck (`.inp`) with a `*FREQUENCY` step.
//!
//! The deck reproduces the stiffness and mass that [`crate::analysis::coefficients::matrices_at`]
//! evaluates for the real modes $K\varphi = \omega^2 M\varphi$ (friction and damping play no part
//! in a frequency step):
//! * nodes 1… = mesh nodes 0…, coordinates in m;
//! * solids `C3D8I` (same node order as [`MeshInfo::hexes`]), one `ELSET` per part (`WHEEL1`…,
//!   `RAIL`, `SLEEPER1`…) and one per material (`STEEL`: `E`, `nu`, `rho`; `CONCRETE`:
//!   `sleeper_E`, `sleeper_nu`, `sleeper_rho`) carrying the `*SOLID SECTION`;
//! * every [`crate::system::SpringInfo`] as a `SPRING1` (grounded) or `SPRING2` (two nodes) along
//!   its global axis, stiffness = coefficient × share, grouped into one element set per
//!   coefficient, axis and value; the matching dashpots as `DASHPOT1`/`DASHPOT2` (ABAQUS only:
//!   CalculiX has no such elements, so they are written only with [`InpOptions::dashpots`]);
//! * each contact spring $k_H\,[n;-n][n;-n]^T$ as a `SPRING2` between the coincident wheel and
//!   rail nodes along local axis 3 of an `*ORIENTATION` whose axis 3 is the contact normal n;
//! * the steel's Rayleigh damping β as a comment (ABAQUS `*DAMPING, BETA=` in the material);
//! * no `*BOUNDARY`: every support is a spring.

use super::ExportError;
use crate::analysis::coefficients::coefficient;
use crate::model::Parameters;
use crate::system::{ContactPair, MeshInfo, Part, CONTACT_STIFFNESS};
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// What the deck contains beyond the model.
#[derive(Clone, Debug)]
pub struct InpOptions {
    /// Number of eigenfrequencies of the `*FREQUENCY` step.
    pub modes: usize,
    /// Also write the dashpots (ABAQUS `DASHPOT1`/`DASHPOT2`; CalculiX rejects them).
    pub dashpots: bool,
    /// Request nodal displacements (`*NODE FILE`, U) of the modes.
    pub node_output: bool,
}

impl Default for InpOptions {
    fn default() -> Self {
        InpOptions {
            modes: 30,
            dashpots: false,
            node_output: true,
        }
    }
}

fn part_set(p: Part) -> String {
    match p {
        Part::Wheel(i) => format!("WHEEL{}", i + 1),
        Part::Rail => "RAIL".into(),
        Part::Sleeper(k) => format!("SLEEPER{}", k + 1),
    }
}

/// Material of a part: sleepers are concrete, wheels and rail steel.
fn is_concrete(p: Part) -> bool {
    matches!(p, Part::Sleeper(_))
}

/// Writes the input deck of the model (`mesh`, `contacts`) with the values of `params`.
pub fn write_inp(
    mesh: &MeshInfo,
    contacts: &[ContactPair],
    params: &Parameters,
    opts: &InpOptions,
) -> Result<String, ExportError> {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "*HEADING\nwheelrail model: {} nodes, {} C3D8I, {} springs, {} contacts (SI units)",
        mesh.nodes.len(),
        mesh.hexes.len(),
        mesh.springs.len(),
        contacts.len()
    );
    s.push_str("*NODE, NSET=NALL\n");
    for (i, p) in mesh.nodes.iter().enumerate() {
        let _ = writeln!(s, "{}, {:.12e}, {:.12e}, {:.12e}", i + 1, p[0], p[1], p[2]);
    }
    let mut next = solids(&mut s, mesh, params);
    next = springs(&mut s, mesh, params, opts.dashpots, next)?;
    contact_springs(&mut s, mesh, contacts, params, next)?;
    s.push_str("*STEP\n*FREQUENCY\n");
    let _ = writeln!(s, "{}", opts.modes);
    if opts.node_output {
        s.push_str("*NODE FILE\nU\n");
    }
    s.push_str("*END STEP\n");
    Ok(s)
}

/// Solid elements grouped by part (consecutive numbers per part), materials and sections.
/// Returns the next free element number.
fn solids(s: &mut String, mesh: &MeshInfo, p: &Parameters) -> usize {
    let mut by_part: BTreeMap<String, (Part, Vec<usize>)> = BTreeMap::new();
    for (e, &part) in mesh.hex_part.iter().enumerate() {
        by_part
            .entry(part_set(part))
            .or_insert((part, Vec::new()))
            .1
            .push(e);
    }
    let mut id = 1;
    let mut ranges: [Vec<(usize, usize)>; 2] = [Vec::new(), Vec::new()];
    for (name, (part, elems)) in &by_part {
        let _ = writeln!(s, "*ELEMENT, TYPE=C3D8I, ELSET={name}");
        let first = id;
        for &e in elems {
            let n: Vec<String> = mesh.hexes[e].iter().map(|&k| (k + 1).to_string()).collect();
            let _ = writeln!(s, "{id}, {}", n.join(", "));
            id += 1;
        }
        ranges[usize::from(is_concrete(*part))].push((first, id - 1));
    }
    let beta = 2.0 * p.steel_damping_ratio / (2.0 * std::f64::consts::PI * p.steel_damping_ref_hz);
    let materials = [
        ("STEEL", p.E, p.nu, p.rho),
        ("CONCRETE", p.sleeper_E, p.sleeper_nu, p.sleeper_rho),
    ];
    for ((name, e, nu, rho), ranges) in materials.iter().zip(&ranges) {
        if ranges.is_empty() {
            continue;
        }
        let _ = writeln!(s, "*ELSET, ELSET={name}, GENERATE");
        for (a, b) in ranges {
            let _ = writeln!(s, "{a}, {b}, 1");
        }
        let _ = writeln!(
            s,
            "*MATERIAL, NAME={name}\n*ELASTIC\n{e:.12e}, {nu}\n*DENSITY\n{rho:.12e}"
        );
        let _ = writeln!(
            s,
            "** ABAQUS: *DAMPING, BETA={beta:.6e} (stiffness-proportional damping of all solids)"
        );
        let _ = writeln!(s, "*SOLID SECTION, ELSET={name}, MATERIAL={name}\n,");
    }
    id
}

/// Discrete springs (and optionally dashpots), grouped by coefficient, axis and value.
fn springs(
    s: &mut String,
    mesh: &MeshInfo,
    p: &Parameters,
    dashpots: bool,
    mut id: usize,
) -> Result<usize, ExportError> {
    // (kind, coefficient, grounded, axis, value bits) -> node pairs
    type Key = (&'static str, String, bool, usize, u64);
    let mut groups: BTreeMap<Key, Vec<(usize, Option<usize>)>> = BTreeMap::new();
    for sp in &mesh.springs {
        let mut kinds = vec![("SPRING", &sp.stiffness)];
        if dashpots {
            kinds.push(("DASHPOT", &sp.damping));
        }
        for (kind, name) in kinds {
            let c = coefficient(p, name).ok_or_else(|| ExportError::Coefficient(name.clone()))?;
            let v = c * sp.share;
            if v != 0.0 {
                let key = (kind, name.clone(), sp.b.is_none(), sp.direction, v.to_bits());
                groups.entry(key).or_default().push((sp.a, sp.b));
            }
        }
    }
    let mut count: BTreeMap<String, usize> = BTreeMap::new();
    for ((kind, name, grounded, axis, bits), pairs) in &groups {
        let n = count.entry(format!("{name}{axis}")).or_insert(0);
        *n += 1;
        let set = format!("{name}_{}_{n}", ["X", "Y", "Z"][*axis]);
        let ty = format!("{kind}{}", if *grounded { 1 } else { 2 });
        let _ = writeln!(s, "*ELEMENT, TYPE={ty}, ELSET={set}");
        for (a, b) in pairs {
            match b {
                Some(b) => writeln!(s, "{id}, {}, {}", a + 1, b + 1),
                None => writeln!(s, "{id}, {}", a + 1),
            }
            .ok();
            id += 1;
        }
        let dof = axis + 1;
        let dofs = if *grounded {
            format!("{dof}")
        } else {
            format!("{dof}, {dof}")
        };
        let _ = writeln!(s, "*{kind}, ELSET={set}\n{dofs}\n{:.12e}", f64::from_bits(*bits));
    }
    Ok(id)
}

/// Contact springs k_H along each contact normal (local axis 3 of an orientation per normal).
fn contact_springs(
    s: &mut String,
    mesh: &MeshInfo,
    contacts: &[ContactPair],
    p: &Parameters,
    mut id: usize,
) -> Result<(), ExportError> {
    if contacts.is_empty() {
        return Ok(());
    }
    let k = coefficient(p, CONTACT_STIFFNESS)
        .ok_or_else(|| ExportError::Coefficient(CONTACT_STIFFNESS.into()))?;
    let mut node_of = BTreeMap::new();
    for (i, d) in mesh.node_dofs.iter().enumerate() {
        if let Some(d) = d[0] {
            node_of.insert(d, i);
        }
    }
    let node = |d: usize| {
        node_of
            .get(&d)
            .copied()
            .ok_or_else(|| ExportError::Coefficient(format!("node of DOF {d}")))
    };
    let mut by_normal: BTreeMap<[u64; 3], Vec<(usize, usize)>> = BTreeMap::new();
    for c in contacts {
        let pair = (node(c.wheel_dofs[0])?, node(c.rail_dofs[0])?);
        by_normal
            .entry(c.normal.map(f64::to_bits))
            .or_default()
            .push(pair);
    }
    for (i, (bits, pairs)) in by_normal.iter().enumerate() {
        let n = bits.map(f64::from_bits);
        let (a, b) = orientation_points(n);
        let name = format!("CONTACT{}", i + 1);
        let _ = writeln!(
            s,
            "*ORIENTATION, NAME={name}, SYSTEM=RECTANGULAR\n{:.15e}, {:.15e}, {:.15e}, {:.15e}, {:.15e}, {:.15e}",
            a[0], a[1], a[2], b[0], b[1], b[2]
        );
        let _ = writeln!(s, "*ELEMENT, TYPE=SPRING2, ELSET={name}");
        for (w, r) in pairs {
            let _ = writeln!(s, "{id}, {}, {}", w + 1, r + 1);
            id += 1;
        }
        let _ = writeln!(s, "*SPRING, ELSET={name}, ORIENTATION={name}\n3, 3\n{k:.12e}");
    }
    Ok(())
}

/// Points a (on local axis 1) and b (in the local 1–2 plane) of a rectangular orientation whose
/// local axis 3 = a × b is the unit vector `n`.
pub fn orientation_points(n: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    // Axis 1: the global axis least aligned with n, made orthogonal to n.
    let i = (0..3)
        .min_by(|&a, &b| n[a].abs().total_cmp(&n[b].abs()))
        .unwrap_or(0);
    let mut e1 = [0.0; 3];
    e1[i] = 1.0;
    let d = n[i];
    let mut a = [e1[0] - d * n[0], e1[1] - d * n[1], e1[2] - d * n[2]];
    let len = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    a.iter_mut().for_each(|v| *v /= len);
    // Axis 2 = n × a, so that a × (n × a) = n.
    let b = [
        n[1] * a[2] - n[2] * a[1],
        n[2] * a[0] - n[0] * a[2],
        n[0] * a[1] - n[1] * a[0],
    ];
    (a, b)
}
