//! A wheel: a quad mesh of the cross-section in (a, r) — axial coordinate a (parallel to y, the
//! wheel's contact plane at a = 0) and radius r — revolved about the axle (parallel to y) with
//! `wheel_segments · mesh_refinement` segments.
//!
//! Cross-section (lengths in m, R = wheel_diameter/2 the rolling radius at a = 0):
//! * rim: a ∈ [−0.52 w, 0.48 w] (w = rim_width; the gauge-side back face at −0.52 w), r from
//!   R − rim_depth to the tread, a 1:20 cone r = R − a/20 (larger towards the flange);
//! * flange on the gauge side: [`FLANGE_WIDTH`] wide, [`FLANGE_HEIGHT`] high, rounded top;
//! * web: `web_thickness` thick, dished: its mid-plane runs from a = [`HUB_OFFSET`]·(2R/0.84) at the
//!   hub to a = 0 at the rim;
//! * hub: `hub_width` long, centred on the web's mid-plane at the hub, from the bore
//!   (bore_diameter/2) to hub_diameter/2.
//!
//! Placement: wheel centre at (x_w, 0, z_top + R) with z_top = 0.176 m the rail crown; a section
//! point (a, r) at angle θ (θ = 0 at the bottom) lies at
//! (x_w + r sin θ, a, z_top + R − r cos θ). The tread node (a = 0, r = R, θ = 0) is the wheel's
//! contact node and coincides with the rail's crown node at x_w.
//!
//! The hub support (primary suspension and axle box holding the hub) is a set of grounded springs
//! on all bore nodes, `K_PV` (z), `K_PL` (y), `K_PX` (x) with dashpots `C_P…`, each shared equally by
//! the bore nodes. Spread around the bore, the x and z springs also restrain the rotation about the
//! axle (braking torque reaction) with stiffness ≈ (K_PX + K_PV)/2 · r_bore².

use super::section::{join, lin, Section};
use super::{count, Material, Mesh};
use crate::model::rail60::RAIL_HEIGHT;
use crate::model::Parameters;
use crate::system::Part;
use std::f64::consts::PI;

/// Flange width (axial, m) and height above the tread (m).
pub const FLANGE_WIDTH: f64 = 0.032;
pub const FLANGE_HEIGHT: f64 = 0.028;
/// Axial offset of the web mid-plane at the hub for an 840 mm wheel (m; negative: gauge side).
pub const HUB_OFFSET: f64 = -0.02;

/// Tread radius at axial position a: a 1:20 cone through (0, R).
fn tread(a: f64, radius: f64) -> f64 {
    if a == 0.0 {
        radius
    } else {
        radius - a / 20.0
    }
}

/// Cross-section mesh in (u, v) = (a, r), and the index of the contact node (0, R).
pub fn wheel_profile(p: &Parameters) -> Result<(Section, usize), String> {
    let r = p.mesh_refinement;
    let radius = p.wheel_diameter / 2.0;
    let t = p.web_thickness / 2.0;
    let (a_back, a_field) = (-0.52 * p.rim_width, 0.48 * p.rim_width);
    let a_fl = a_back + FLANGE_WIDTH;
    if a_fl >= -t || t >= a_field {
        return Err(format!(
            "wheel cross-section: the web ({} m) does not fit between the flange and the field face of the rim ({} m)",
            p.web_thickness, p.rim_width
        ));
    }
    let r_rim = radius - p.rim_depth;
    let (r_hub, r_bore) = (p.hub_diameter / 2.0, p.bore_diameter / 2.0);
    let a_hub = HUB_OFFSET * p.wheel_diameter / 0.84;
    let nw = 2 * count(1.0, r);
    let web_rim = lin(-t, t, nw);
    let web_hub = lin(a_hub - t, a_hub + t, nw);
    let rim_cols = join(&[
        lin(a_back, a_fl, count(2.0, r)),
        lin(a_fl, -t, count(1.0, r)),
        web_rim.clone(),
        lin(t, a_field, count(2.0, r)),
    ]);
    let hh = p.hub_width / 2.0;
    let hub_cols = join(&[
        lin(a_hub - hh, a_hub - t, count(3.0, r)),
        web_hub.clone(),
        lin(a_hub + t, a_hub + hh, count(3.0, r)),
    ]);
    let at = |cols: &[f64], v: f64| cols.iter().map(|&a| [a, v]).collect::<Vec<_>>();
    let on_tread = |cols: &[f64]| cols.iter().map(|&a| [a, tread(a, radius)]).collect::<Vec<_>>();
    let mut s = Section::default();
    s.block(&at(&hub_cols, r_bore), &at(&hub_cols, r_hub), count(1.0, r));
    s.block(&at(&web_hub, r_hub), &at(&web_rim, r_rim), count(6.0, r));
    s.block(&at(&rim_cols, r_rim), &on_tread(&rim_cols), count(2.0, r));
    let fl_cols = lin(a_back, a_fl, count(2.0, r));
    let mid = 0.5 * (a_back + a_fl);
    let fl_top: Vec<[f64; 2]> = fl_cols
        .iter()
        .map(|&a| {
            let q = (a - mid) / (0.5 * FLANGE_WIDTH);
            [a, tread(a, radius) + FLANGE_HEIGHT * (1.0 - 0.5 * q * q)]
        })
        .collect();
    s.block(&on_tread(&fl_cols), &fl_top, count(2.0, r));
    let contact = s
        .find([0.0, radius])
        .ok_or("wheel section has no tread node in the contact plane")?;
    Ok((s, contact))
}

/// Builds wheel `index` at x = `x_w` into `mesh` with its hub springs; returns the contact node.
pub fn build_wheel(p: &Parameters, index: u8, x_w: f64, mesh: &mut Mesh) -> Result<usize, String> {
    let (section, contact) = wheel_profile(p)?;
    let part = Part::Wheel(index);
    let radius = p.wheel_diameter / 2.0;
    let nseg = count(p.wheel_segments, p.mesh_refinement);
    let nn = section.nodes.len();
    let mut nodes = Vec::with_capacity(nn * nseg);
    for k in 0..nseg {
        let th = 2.0 * PI * k as f64 / nseg as f64;
        let (s, c) = if k == 0 { (0.0, 1.0) } else { th.sin_cos() };
        for q in &section.nodes {
            let (a, r) = (q[0], q[1]);
            nodes.push(mesh.add_node([x_w + r * s, a, RAIL_HEIGHT + (radius - r * c)], part));
        }
    }
    for k in 0..nseg {
        let k1 = (k + 1) % nseg;
        for q in &section.quads {
            let g = |i: usize, kk: usize| nodes[kk * nn + q[i]];
            let h = [
                g(0, k),
                g(1, k),
                g(2, k),
                g(3, k),
                g(0, k1),
                g(1, k1),
                g(2, k1),
                g(3, k1),
            ];
            mesh.add_hex(h, part, Material::Steel)?;
        }
    }
    let r_bore = p.bore_diameter / 2.0;
    let bore: Vec<usize> = (0..nn).filter(|&i| section.nodes[i][1] == r_bore).collect();
    let share = 1.0 / (bore.len() * nseg) as f64;
    for k in 0..nseg {
        for &i in &bore {
            let n = nodes[k * nn + i];
            mesh.add_spring(n, None, 0, ("K_PX", "C_PX"), share);
            mesh.add_spring(n, None, 1, ("K_PL", "C_PL"), share);
            mesh.add_spring(n, None, 2, ("K_PV", "C_PV"), share);
        }
    }
    Ok(nodes[contact])
}
