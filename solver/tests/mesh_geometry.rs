//! Mesh geometry: CHN60 section properties of the meshed profile, extrusion slices, sleeper layout,
//! wheel cross-section.

use wheelrail_solver::mesh::rail::{rail_profile, rail_slices};
use wheelrail_solver::mesh::track::sleeper_positions;
use wheelrail_solver::mesh::wheel::wheel_profile;
use wheelrail_solver::mesh::wheel_positions;
use wheelrail_solver::model::rail60::*;
use wheelrail_solver::model::Parameters;

fn close(got: f64, want: f64, tol: f64) -> bool {
    (got / want - 1.0).abs() < tol
}

#[test]
fn rail_profile_matches_chn60_within_three_percent() {
    for refinement in [1.0, 2.0] {
        let p = rail_profile(0.3, refinement).properties();
        eprintln!("refinement {refinement}: {p:?}");
        assert!(close(p.area, RAIL_AREA, 0.03), "area {}", p.area);
        assert!(close(p.i_vv, RAIL_I_VERTICAL, 0.03), "I vertical {}", p.i_vv);
        assert!(close(p.i_uu, RAIL_I_LATERAL, 0.03), "I lateral {}", p.i_uu);
        assert!(
            close(p.centroid[1], RAIL_CENTROID_HEIGHT, 0.03),
            "centroid {}",
            p.centroid[1]
        );
        assert!(p.centroid[0].abs() < 1e-12, "symmetric profile");
    }
    let s = rail_profile(0.3, 1.0);
    let (ymin, ymax) = s
        .nodes
        .iter()
        .fold((0.0f64, 0.0f64), |(a, b), n| (a.min(n[0]), b.max(n[0])));
    let zmax = s.nodes.iter().map(|n| n[1]).fold(0.0, f64::max);
    assert_eq!(
        (ymin, ymax, zmax),
        (-RAIL_FOOT_WIDTH / 2.0, RAIL_FOOT_WIDTH / 2.0, RAIL_HEIGHT)
    );
    assert!(s.find([0.0, RAIL_HEIGHT]).is_some(), "crown centre node");
    // Refinement scales the in-plane density.
    assert!(rail_profile(0.3, 2.0).quads.len() >= 3 * s.quads.len());
}

#[test]
fn slices_hit_wheels_and_seat_edges_with_bounded_spacing() {
    for refinement in [1.0, 1.7] {
        let p = Parameters {
            mesh_refinement: refinement,
            ..Parameters::default()
        };
        let sleepers = sleeper_positions(&p);
        let s = rail_slices(&p, &sleepers);
        let h = p.rail_element_length / p.mesh_refinement;
        assert_eq!(
            (s[0], s[s.len() - 1]),
            (-p.rail_length / 2.0, p.rail_length / 2.0)
        );
        for w in s.windows(2) {
            assert!(
                w[1] > w[0] && w[1] - w[0] <= h * (1.0 + 1e-9),
                "spacing {}",
                w[1] - w[0]
            );
        }
        for x in wheel_positions(&p) {
            assert!(s.contains(&x), "wheel at {x}");
        }
        for x in &sleepers {
            for e in [x - p.sleeper_width / 2.0, x + p.sleeper_width / 2.0] {
                assert!(s.iter().any(|v| (v - e).abs() < 1e-9), "seat edge {e}");
            }
        }
    }
}

#[test]
fn sleepers_are_evenly_spaced_on_the_rail() {
    let p = Parameters::default();
    let x = sleeper_positions(&p);
    assert_eq!(x.len(), (p.rail_length / p.sleeper_spacing).floor() as usize + 1);
    for w in x.windows(2) {
        assert!((w[1] - w[0] - p.sleeper_spacing).abs() < 1e-12);
    }
    assert!((x[0] + x[x.len() - 1]).abs() < 1e-12, "symmetric about x = 0");
    assert!(x[x.len() - 1] + p.sleeper_width / 2.0 <= p.rail_length / 2.0);
}

#[test]
fn wheel_section_is_an_840_mm_wheel() {
    let p = Parameters::default();
    let (s, contact) = wheel_profile(&p).expect("wheel profile");
    assert_eq!(s.nodes[contact], [0.0, p.wheel_diameter / 2.0]);
    let rmin = s.nodes.iter().map(|n| n[1]).fold(f64::INFINITY, f64::min);
    assert_eq!(rmin, p.bore_diameter / 2.0);
    // Mass of the revolved section: ρ 2π ∫ r dA, a few hundred kg for an 840 mm wheel.
    let pr = s.properties();
    let mass = p.rho * 2.0 * std::f64::consts::PI * pr.centroid[1] * pr.area;
    eprintln!("wheel: section area {:.4e} m², mass {mass:.1} kg", pr.area);
    assert!(mass > 250.0 && mass < 450.0, "{mass} kg");
}
