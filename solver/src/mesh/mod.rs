//! Mesh generation: the rail (extruded CHN60 profile), four wheels (revolved cross-section),
//! the sleepers (solid blocks) and the discrete springs between them and to the ground.
//!
//! Axes: x along the track, y lateral (+y towards the field side), z vertical up; the rail spans
//! x ∈ [−L/2, L/2] with its foot on z = 0; sleepers lie below z = 0; the wheels stand on the rail
//! crown (z = 0.176 m at y = 0). All lengths in metres.
//!
//! Element density: every count of elements is its value at `mesh_refinement = 1` times
//! `mesh_refinement`, rounded (at least 1), in the cross-sections as well as along the track and
//! around the wheels.

pub mod rail;
pub mod section;
pub mod track;
pub mod wheel;

use crate::element::hex8::jacobian;
use crate::model::Parameters;
use crate::system::{Part, SpringInfo};

/// Solid material of an element.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Material {
    /// Wheel and rail steel (`E`, `nu`, `rho`).
    Steel,
    /// Sleeper concrete (`sleeper_E`, `sleeper_nu`, `sleeper_rho`).
    Concrete,
}

/// A wheel–rail contact node pair (zero-length: both nodes at the same point).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactNodes {
    pub wheel: usize,
    pub wheel_node: usize,
    pub rail_node: usize,
}

/// The complete mesh of the model.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    pub nodes: Vec<[f64; 3]>,
    pub node_part: Vec<Part>,
    /// 8-node hexahedra, C3D8 order, positive Jacobian at the centre.
    pub hexes: Vec<[usize; 8]>,
    pub hex_part: Vec<Part>,
    pub hex_material: Vec<Material>,
    pub springs: Vec<SpringInfo>,
    pub contacts: Vec<ContactNodes>,
}

/// Scaled element count: `round(n0 · refinement)`, at least 1.
pub fn count(n0: f64, refinement: f64) -> usize {
    ((n0 * refinement).round() as usize).max(1)
}

impl Mesh {
    pub fn add_node(&mut self, p: [f64; 3], part: Part) -> usize {
        self.nodes.push(p);
        self.node_part.push(part);
        self.nodes.len() - 1
    }

    /// Adds a hexahedron; if its Jacobian at the centre is negative the two faces are swapped
    /// (nodes 0–3 ↔ 4–7) so that it becomes positive. A degenerate element is an error.
    pub fn add_hex(&mut self, mut h: [usize; 8], part: Part, mat: Material) -> Result<(), String> {
        let x: [[f64; 3]; 8] = std::array::from_fn(|a| self.nodes[h[a]]);
        let det = jacobian(&x, [0.0; 3]).determinant();
        if det == 0.0 || !det.is_finite() {
            return Err(format!("degenerate element in {} at {:?}", part.name(), x[0]));
        }
        if det < 0.0 {
            h = [h[4], h[5], h[6], h[7], h[0], h[1], h[2], h[3]];
        }
        self.hexes.push(h);
        self.hex_part.push(part);
        self.hex_material.push(mat);
        Ok(())
    }

    /// A spring of `share` times the coefficient pair (`stiffness`, `damping`) along `direction`.
    pub fn add_spring(
        &mut self,
        a: usize,
        b: Option<usize>,
        direction: usize,
        names: (&str, &str),
        share: f64,
    ) {
        self.springs.push(SpringInfo {
            a,
            b,
            direction,
            stiffness: names.0.into(),
            damping: names.1.into(),
            share,
        });
    }

    /// Renumbers the nodes in order of increasing x (stable), so that DOFs numbered node by node
    /// give matrices banded along the track.
    pub fn sort_by_x(&mut self) {
        let mut order: Vec<usize> = (0..self.nodes.len()).collect();
        order.sort_by(|&a, &b| self.nodes[a][0].total_cmp(&self.nodes[b][0]));
        let mut new_of = vec![0usize; order.len()];
        for (new, &old) in order.iter().enumerate() {
            new_of[old] = new;
        }
        self.nodes = order.iter().map(|&o| self.nodes[o]).collect();
        self.node_part = order.iter().map(|&o| self.node_part[o]).collect();
        for h in &mut self.hexes {
            for n in h.iter_mut() {
                *n = new_of[*n];
            }
        }
        for s in &mut self.springs {
            s.a = new_of[s.a];
            s.b = s.b.map(|b| new_of[b]);
        }
        for c in &mut self.contacts {
            c.wheel_node = new_of[c.wheel_node];
            c.rail_node = new_of[c.rail_node];
        }
    }
}

/// x positions of the four wheels, in order along +x: ±bogie_spacing/2 ± wheelbase/2.
pub fn wheel_positions(p: &Parameters) -> [f64; 4] {
    let (b, w) = (p.bogie_spacing / 2.0, p.wheelbase / 2.0);
    [-b - w, -b + w, b - w, b + w]
}

/// Builds the whole mesh: rail, sleepers with fastener and support springs, wheels with hub
/// springs and contact node pairs; nodes sorted by x.
pub fn build_mesh(p: &Parameters) -> Result<Mesh, String> {
    let mut mesh = Mesh::default();
    let sleepers = track::sleeper_positions(p);
    let rail = rail::build_rail(p, &sleepers, &mut mesh)?;
    track::build_sleepers(p, &sleepers, &rail, &mut mesh)?;
    for (i, &x) in wheel_positions(p).iter().enumerate() {
        let w = wheel::build_wheel(p, i as u8, x, &mut mesh)?;
        let rail_node = rail
            .node_at(x, rail.contact_node)
            .ok_or_else(|| format!("no rail slice at wheel {} (x = {x} m)", i + 1))?;
        mesh.contacts.push(ContactNodes {
            wheel: i,
            wheel_node: w,
            rail_node,
        });
    }
    mesh.sort_by_x();
    Ok(mesh)
}
