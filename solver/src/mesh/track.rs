//! Sleepers and the track springs.
//!
//! Sleepers: `n` concrete blocks (sleeper_width along x × sleeper_length along y × sleeper_height,
//! top at z = 0, centred under the rail at y = 0) at x_k = (k − (n − 1)/2) · sleeper_spacing, with
//! n = floor(rail_length / sleeper_spacing) + 1, reduced until the outermost seats lie on the rail.
//! Each block's top nodes coincide in (x, y) with the rail-foot bottom nodes on its seat (the rail
//! slices inside the seat × the foot's bottom nodes), extended laterally to the block size.
//!
//! Springs, per sleeper (coefficient names as in the model file):
//! * fastener: one spring triple (K_RX along x, K_RL along y, K_RV along z; dashpots C_R…) between
//!   every rail-foot node on the seat and the sleeper node at the same point, each carrying
//!   1 / (number of seat nodes) of the per-sleeper total;
//! * support: one grounded triple (K_SX, K_SL, K_SV; C_S…) on every node of the block's base,
//!   each carrying 1 / (number of base nodes) of the per-sleeper total.

use super::rail::RailMesh;
use super::section::{join, lin};
use super::{count, Material, Mesh};
use crate::model::Parameters;
use crate::system::Part;

/// Sleeper centre positions x_k (m), in order along +x.
pub fn sleeper_positions(p: &Parameters) -> Vec<f64> {
    let mut n = (p.rail_length / p.sleeper_spacing).floor() as usize + 1;
    while n > 1 && ((n - 1) as f64 / 2.0) * p.sleeper_spacing + p.sleeper_width / 2.0 > p.rail_length / 2.0 {
        n -= 1;
    }
    (0..n)
        .map(|k| (k as f64 - (n - 1) as f64 / 2.0) * p.sleeper_spacing)
        .collect()
}

/// Builds the sleeper blocks, the fastener springs and the support springs into `mesh`.
pub fn build_sleepers(
    p: &Parameters,
    sleepers: &[f64],
    rail: &RailMesh,
    mesh: &mut Mesh,
) -> Result<(), String> {
    let r = p.mesh_refinement;
    let foot = rail.foot_bottom();
    let foot_y: Vec<f64> = foot.iter().map(|&k| rail.section.nodes[k][0]).collect();
    let half_l = p.sleeper_length / 2.0;
    let (y0, y1) = (foot_y[0], foot_y[foot_y.len() - 1]);
    if half_l <= y1 {
        return Err(format!(
            "sleeper_length = {} m is narrower than the rail foot ({} m)",
            p.sleeper_length,
            y1 - y0
        ));
    }
    let ne = count(2.0, r);
    let ys = join(&[lin(-half_l, y0, ne), foot_y.clone(), lin(y1, half_l, ne)]);
    let zs = lin(-p.sleeper_height, 0.0, count(2.0, r));
    for (k, &xc) in sleepers.iter().enumerate() {
        let part = Part::Sleeper(k as u16);
        let (xa, xb) = (xc - p.sleeper_width / 2.0, xc + p.sleeper_width / 2.0);
        let seat: Vec<usize> = (0..rail.slices.len())
            .filter(|&s| rail.slices[s] >= xa && rail.slices[s] <= xb)
            .collect();
        if seat.len() < 2 {
            return Err(format!("sleeper {} at x = {xc} m has no rail seat", k + 1));
        }
        let (nx, ny, nz) = (seat.len(), ys.len(), zs.len());
        let mut grid = vec![0usize; nx * ny * nz];
        let id = |i: usize, j: usize, l: usize| (i * ny + j) * nz + l;
        for (i, &s) in seat.iter().enumerate() {
            for (j, &y) in ys.iter().enumerate() {
                for (l, &z) in zs.iter().enumerate() {
                    grid[id(i, j, l)] = mesh.add_node([rail.slices[s], y, z], part);
                }
            }
        }
        for i in 0..nx - 1 {
            for j in 0..ny - 1 {
                for l in 0..nz - 1 {
                    let g = |di: usize, dj: usize, dl: usize| grid[id(i + di, j + dj, l + dl)];
                    let h = [
                        g(0, 0, 0),
                        g(1, 0, 0),
                        g(1, 1, 0),
                        g(0, 1, 0),
                        g(0, 0, 1),
                        g(1, 0, 1),
                        g(1, 1, 1),
                        g(0, 1, 1),
                    ];
                    mesh.add_hex(h, part, Material::Concrete)?;
                }
            }
        }
        let share = 1.0 / (nx * foot.len()) as f64;
        let nss = rail.section.nodes.len();
        for (i, &s) in seat.iter().enumerate() {
            for (f, &kf) in foot.iter().enumerate() {
                let rn = rail.nodes[s * nss + kf];
                let sn = grid[id(i, ne + f, nz - 1)];
                mesh.add_spring(rn, Some(sn), 0, ("K_RX", "C_RX"), share);
                mesh.add_spring(rn, Some(sn), 1, ("K_RL", "C_RL"), share);
                mesh.add_spring(rn, Some(sn), 2, ("K_RV", "C_RV"), share);
            }
        }
        let share = 1.0 / (nx * ny) as f64;
        for i in 0..nx {
            for j in 0..ny {
                let n = grid[id(i, j, 0)];
                mesh.add_spring(n, None, 0, ("K_SX", "C_SX"), share);
                mesh.add_spring(n, None, 1, ("K_SL", "C_SL"), share);
                mesh.add_spring(n, None, 2, ("K_SV", "C_SV"), share);
            }
        }
    }
    Ok(())
}
