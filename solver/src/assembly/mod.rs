//! Assembly of the [`System`]: mass, stiffness and damping affine in the track coefficients,
//! contact springs and the friction coupling.
//!
//! * Mass: consistent, $M = \sum_e \int \rho N^T N\, dV$ (steel wheels and rail, concrete sleepers).
//! * Stiffness: `base` = solids (C3D8I, [`crate::element::hex8i_stiffness`]); `terms` = one matrix
//!   per unit value of each spring coefficient (`K_RV`, `K_RL`, `K_RX`, `K_SV`, `K_SL`, `K_SX`,
//!   `K_PV`, `K_PL`, `K_PX`, N/m) and [`CONTACT_STIFFNESS`] (the contact springs per unit k).
//! * Damping: `base` = stiffness-proportional Rayleigh damping of the solids, $C_0 = \beta K_0$ with
//!   $\beta = 2\zeta_s/(2\pi f_s)$ (ζ_s = `steel_damping_ratio` at f_s = `steel_damping_ref_hz`:
//!   the modal damping ratio is $\zeta = \beta\omega/2$); `terms` = dashpots per unit `C_RV`, …
//!   (N s/m), on the same node pairs as their springs.
//!
//! # Friction coupling
//! At each contact the wheel node w and rail node r coincide; n = (0, −sin δ, cos δ) points from
//! the rail into the wheel (δ = `contact_angle_deg`), t = cos ψ x̂ + sin ψ (0, cos δ, sin δ) is the
//! direction in which the wheel slides relative to the rail (ψ = `sliding_angle_deg`; braking: the
//! wheel slides forward, +x). The friction force on the wheel is $-\mu N t$. With the contact
//! spring k the normal force fluctuates as $\Delta N = -k\, n^T(u_w - u_r)$ (separation unloads), so
//! $\Delta F_w = \mu k\, t\, n^T (u_w - u_r) = -\Delta F_r$ — the paper's eq. (1). In matrix form
//! $\Delta F = \mu k F u$ with $F = \sum_c [t; -t][n; -n]^T$ (unsymmetric, rank one per contact),
//! and the eigenproblem is $(M\lambda^2 + C\lambda + K - \mu k F)\varphi = 0$.
//!
//! DOFs: node i has DOFs 3i, 3i+1, 3i+2 (x, y, z), nodes sorted by x so the matrices are banded
//! along the track. No DOF is constrained (all supports are springs).

mod coupling;
pub mod pattern;

pub use coupling::{contact_frame, SPRING_NAMES};

use crate::element::{hex8_mass_scalar, hex8i_stiffness, Elastic};
use crate::mesh::{build_mesh, Material, Mesh};
use crate::model::{Model, ModelError, Parameters};
use crate::system::{AffineMatrix, ContactPair, MeshInfo, Part, System, CONTACT_STIFFNESS};
use nalgebra::SMatrix;
use pattern::{csc, NodeGraph};
use rayon::prelude::*;
use std::collections::HashMap;
use thiserror::Error;

/// Why the system could not be built.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum BuildError {
    #[error("invalid model: {0}")]
    Parameters(#[from] ModelError),
    #[error("cannot mesh the model: {0}")]
    Mesh(String),
    #[error("sparse assembly failed: {0}")]
    Sparse(String),
}

/// Elements of identical shape up to translation and of the same material share their matrices:
/// the key is the material and the node coordinates relative to node 0, rounded to 1 nm.
/// A distinct element: its material and node coordinates.
type ElementClass = (Material, [[f64; 3]; 8]);

fn classify(mesh: &Mesh) -> (Vec<u32>, Vec<ElementClass>) {
    let mut map: HashMap<(Material, [i64; 21]), u32> = HashMap::new();
    let mut reps = Vec::new();
    let class = mesh
        .hexes
        .iter()
        .zip(&mesh.hex_material)
        .map(|(h, &m)| {
            let x0 = mesh.nodes[h[0]];
            let mut key = [0i64; 21];
            for a in 1..8 {
                for c in 0..3 {
                    key[3 * (a - 1) + c] = ((mesh.nodes[h[a]][c] - x0[c]) * 1e9).round() as i64;
                }
            }
            *map.entry((m, key)).or_insert_with(|| {
                reps.push((m, std::array::from_fn(|a| mesh.nodes[h[a]])));
                (reps.len() - 1) as u32
            })
        })
        .collect();
    (class, reps)
}

/// Builds the finite-element system of the model described by `params`.
/// `progress` receives short status lines (mesh size, DOF counts per part).
pub fn build_system(params: &Parameters, progress: &dyn Fn(&str)) -> Result<System, BuildError> {
    Model {
        params: params.clone(),
    }
    .check_consistency()?;
    let mesh = build_mesh(params).map_err(BuildError::Mesh)?;
    assemble(params, mesh, progress)
}

/// Assembles the system of an arbitrary `mesh` (a part model, e.g. one wheel on its hub springs)
/// with the materials and coefficients of `params`; no consistency check of the track layout.
pub fn assemble(params: &Parameters, mesh: Mesh, progress: &dyn Fn(&str)) -> Result<System, BuildError> {
    let n = 3 * mesh.nodes.len();
    report_counts(&mesh, progress);

    let steel = Elastic::new(params.E, params.nu, params.rho);
    let concrete = Elastic::new(params.sleeper_E, params.sleeper_nu, params.sleeper_rho);
    let (class, reps) = classify(&mesh);
    progress(&format!(
        "element matrices: {} distinct of {} elements",
        reps.len(),
        mesh.hexes.len()
    ));
    let mats: Vec<(SMatrix<f64, 24, 24>, SMatrix<f64, 8, 8>)> = reps
        .par_iter()
        .map(|(m, x)| {
            let mat = if *m == Material::Steel { steel } else { concrete };
            (hex8i_stiffness(x, &mat), hex8_mass_scalar(x, mat.density))
        })
        .collect();
    let (ks, ms): (Vec<_>, Vec<_>) = mats.into_iter().unzip();

    let mut pairs: Vec<(usize, usize)> = mesh
        .springs
        .iter()
        .filter_map(|s| s.b.map(|b| (s.a, b)))
        .collect();
    pairs.extend(mesh.contacts.iter().map(|c| (c.wheel_node, c.rail_node)));
    let graph = NodeGraph::new(mesh.nodes.len(), &mesh.hexes, &pairs);
    let kvals = graph.assemble_block(&mesh.hexes, &class, &ks);
    let mvals = graph.assemble_diagonal(&mesh.hexes, &class, &ms);
    let beta = 2.0 * params.steel_damping_ratio / (2.0 * std::f64::consts::PI * params.steel_damping_ref_hz);
    let cvals: Vec<f64> = kvals.par_iter().map(|v| beta * v).collect();
    let block = graph.symbolic(true);
    let stiffness_base = csc(block.clone(), kvals);
    let damping_base = csc(block, cvals);
    let mass = csc(graph.symbolic(false), mvals);
    drop(graph);

    let (normal, sliding) = contact_frame(params.contact_angle_deg, params.sliding_angle_deg);
    let dofs = |i: usize| [3 * i, 3 * i + 1, 3 * i + 2];
    let contacts: Vec<ContactPair> = mesh
        .contacts
        .iter()
        .map(|c| ContactPair {
            wheel: c.wheel,
            wheel_dofs: dofs(c.wheel_node),
            rail_dofs: dofs(c.rail_node),
            normal,
            sliding,
        })
        .collect();
    let mut kterms = Vec::new();
    let mut cterms = Vec::new();
    for (kn, cn) in SPRING_NAMES {
        let m = coupling::spring_matrix(n, &mesh.springs, kn)?;
        cterms.push((cn.to_string(), m.clone()));
        kterms.push((kn.to_string(), m));
    }
    kterms.push((
        CONTACT_STIFFNESS.to_string(),
        coupling::pair_matrix(n, &contacts, false)?,
    ));
    let friction = coupling::pair_matrix(n, &contacts, true)?;

    let dof_part = mesh.node_part.iter().flat_map(|&p| [p; 3]).collect();
    let dof_axis = (0..n).map(|d| (d % 3) as u8).collect();
    let info = MeshInfo {
        node_dofs: (0..mesh.nodes.len()).map(|i| dofs(i).map(Some)).collect(),
        nodes: mesh.nodes,
        node_part: mesh.node_part,
        hexes: mesh.hexes,
        hex_part: mesh.hex_part,
        springs: mesh.springs,
    };
    progress(&format!(
        "assembled: {n} DOF, {} stiffness nonzeros",
        stiffness_base.compute_nnz()
    ));
    Ok(System {
        mass,
        stiffness: AffineMatrix {
            base: stiffness_base,
            terms: kterms,
        },
        damping: AffineMatrix {
            base: damping_base,
            terms: cterms,
        },
        friction,
        contacts,
        dof_part,
        dof_axis,
        mesh: info,
    })
}

fn report_counts(mesh: &Mesh, progress: &dyn Fn(&str)) {
    let (mut rail, mut wheels, mut sleepers) = (0usize, [0usize; 4], 0usize);
    for p in &mesh.node_part {
        match p {
            Part::Rail => rail += 3,
            Part::Wheel(i) => wheels[*i as usize] += 3,
            Part::Sleeper(_) => sleepers += 3,
        }
    }
    let total = rail + wheels.iter().sum::<usize>() + sleepers;
    progress(&format!(
        "mesh: {} nodes, {} hexahedra, {} springs; DOF: rail {rail}, wheels {wheels:?}, sleepers {sleepers}, total {total}",
        mesh.nodes.len(),
        mesh.hexes.len(),
        mesh.springs.len()
    ));
}
