//! The rail: a quad mesh of the CHN60 profile in the (y, z) plane, extruded along x.
//!
//! Profile (symmetric about y = 0, foot on z = 0, lengths in m): a foot 0.150 wide whose upper face
//! tapers linearly from [`FOOT_ROOT`] thick at the web to [`FOOT_EDGE`] at the edges; a web 0.0165
//! thick; a head 0.073 wide whose underside rises from [`HEAD_ROOT`] at the web to [`HEAD_EDGE`] at
//! the sides (the fillets and jaws, simplified), under a crown of radius `crown_radius` with its top at
//! z = 0.176. The taper and fillet heights were chosen so that the meshed area and both second moments
//! agree with [`crate::model::rail60`] within 2 % (tested by Gauss integration of the mesh).
//!
//! Extrusion: the slices along x include exactly both rail ends, the edges of every sleeper seat and
//! every wheel position; between consecutive mandatory positions the spacing is uniform and at most
//! `rail_element_length / mesh_refinement`.

use super::section::{join, lin, Section};
use super::{count, wheel_positions, Material, Mesh};
use crate::model::rail60::{RAIL_FOOT_WIDTH, RAIL_HEAD_WIDTH, RAIL_HEIGHT, RAIL_WEB_THICKNESS};
use crate::model::Parameters;
use crate::system::Part;

/// Foot thickness at the web (m).
pub const FOOT_ROOT: f64 = 0.0296;
/// Foot thickness at the edge (m).
pub const FOOT_EDGE: f64 = 0.0089;
/// Height of the head underside at the web (m).
pub const HEAD_ROOT: f64 = 0.1224;
/// Height of the head underside at the head sides (m).
pub const HEAD_EDGE: f64 = 0.1516;

/// The extruded rail: slice positions, profile, and the global node of each (slice, profile node).
#[derive(Clone, Debug)]
pub struct RailMesh {
    pub slices: Vec<f64>,
    pub section: Section,
    /// `nodes[s * section.nodes.len() + k]`: global node of profile node k on slice s.
    pub nodes: Vec<usize>,
    /// Profile node at the crown top centre (y = 0, z = 0.176): the contact node.
    pub contact_node: usize,
}

impl RailMesh {
    /// Global node of profile node `k` on the slice at exactly `x`.
    pub fn node_at(&self, x: f64, k: usize) -> Option<usize> {
        let s = self.slices.iter().position(|&v| v == x)?;
        Some(self.nodes[s * self.section.nodes.len() + k])
    }

    /// Profile nodes on the foot bottom (z = 0), by increasing y.
    pub fn foot_bottom(&self) -> Vec<usize> {
        let mut v: Vec<usize> = (0..self.section.nodes.len())
            .filter(|&k| self.section.nodes[k][1] == 0.0)
            .collect();
        v.sort_by(|&a, &b| self.section.nodes[a][0].total_cmp(&self.section.nodes[b][0]));
        v
    }
}

fn foot_top(y: f64) -> f64 {
    let (w, t) = (RAIL_FOOT_WIDTH / 2.0, RAIL_WEB_THICKNESS / 2.0);
    let a = y.abs();
    if a <= t {
        FOOT_ROOT
    } else {
        FOOT_EDGE + (FOOT_ROOT - FOOT_EDGE) * (w - a) / (w - t)
    }
}

fn head_bottom(y: f64) -> f64 {
    let (w, t) = (RAIL_HEAD_WIDTH / 2.0, RAIL_WEB_THICKNESS / 2.0);
    let a = y.abs();
    if a <= t {
        HEAD_ROOT
    } else {
        HEAD_ROOT + (HEAD_EDGE - HEAD_ROOT) * (a - t) / (w - t)
    }
}

fn crown(y: f64, radius: f64) -> f64 {
    if y == 0.0 {
        return RAIL_HEIGHT;
    }
    RAIL_HEIGHT - (radius - (radius * radius - y * y).max(0.0).sqrt())
}

/// The CHN60 profile mesh in (u, v) = (y, z); `r` = mesh_refinement.
pub fn rail_profile(crown_radius: f64, r: f64) -> Section {
    let (wf, wh, t) = (
        RAIL_FOOT_WIDTH / 2.0,
        RAIL_HEAD_WIDTH / 2.0,
        RAIL_WEB_THICKNESS / 2.0,
    );
    let web = lin(-t, t, 2 * count(1.0, r));
    let nf = count(3.0, r);
    let nh = count(2.0, r);
    let foot_cols = join(&[lin(-wf, -t, nf), web.clone(), lin(t, wf, nf)]);
    let head_cols = join(&[lin(-wh, -t, nh), web.clone(), lin(t, wh, nh)]);
    let mut s = Section::default();
    let pts = |cols: &[f64], f: &dyn Fn(f64) -> f64| cols.iter().map(|&y| [y, f(y)]).collect::<Vec<_>>();
    s.block(
        &pts(&foot_cols, &|_| 0.0),
        &pts(&foot_cols, &foot_top),
        count(2.0, r),
    );
    s.block(&pts(&web, &foot_top), &pts(&web, &head_bottom), count(4.0, r));
    s.block(
        &pts(&head_cols, &head_bottom),
        &pts(&head_cols, &|y| crown(y, crown_radius)),
        count(2.0, r),
    );
    s
}

/// Slice positions along x: mandatory points (ends, seat edges, wheels) with uniform subdivision
/// of every gap into `ceil(gap / h)` elements, `h = rail_element_length / mesh_refinement`.
pub fn rail_slices(p: &Parameters, sleepers: &[f64]) -> Vec<f64> {
    let half = p.rail_length / 2.0;
    let mut pts = vec![-half, half];
    for &x in sleepers {
        pts.push(x - p.sleeper_width / 2.0);
        pts.push(x + p.sleeper_width / 2.0);
    }
    pts.extend_from_slice(&wheel_positions(p));
    pts.retain(|x| x.abs() <= half);
    pts.sort_by(f64::total_cmp);
    pts.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
    let h = p.rail_element_length / p.mesh_refinement;
    let mut out = vec![pts[0]];
    for w in pts.windows(2) {
        let n = ((w[1] - w[0]) / h - 1e-9).ceil().max(1.0) as usize;
        out.extend_from_slice(&lin(w[0], w[1], n)[1..]);
    }
    out
}

/// Builds the rail into `mesh`.
pub fn build_rail(p: &Parameters, sleepers: &[f64], mesh: &mut Mesh) -> Result<RailMesh, String> {
    let section = rail_profile(p.crown_radius, p.mesh_refinement);
    let slices = rail_slices(p, sleepers);
    let contact_node = section
        .find([0.0, RAIL_HEIGHT])
        .ok_or("rail profile has no crown-centre node")?;
    let nn = section.nodes.len();
    let mut nodes = Vec::with_capacity(nn * slices.len());
    for &x in &slices {
        for q in &section.nodes {
            nodes.push(mesh.add_node([x, q[0], q[1]], Part::Rail));
        }
    }
    for s in 0..slices.len() - 1 {
        for q in &section.quads {
            let a = |k: usize, ds: usize| nodes[(s + ds) * nn + q[k]];
            let h = [
                a(0, 0),
                a(1, 0),
                a(2, 0),
                a(3, 0),
                a(0, 1),
                a(1, 1),
                a(2, 1),
                a(3, 1),
            ];
            mesh.add_hex(h, Part::Rail, Material::Steel)?;
        }
    }
    Ok(RailMesh {
        slices,
        section,
        nodes,
        contact_node,
    })
}
