//! The assembled default model: size, masses, spring totals, contact and friction conventions,
//! symmetry, rigid-body residuals and banding.

use std::sync::OnceLock;
use wheelrail_solver::assembly::{build_system, contact_frame};
use wheelrail_solver::mesh::rail::rail_profile;
use wheelrail_solver::model::Parameters;
use wheelrail_solver::system::{Csc, Part, System, CONTACT_STIFFNESS};

fn system() -> &'static System {
    static SYS: OnceLock<System> = OnceLock::new();
    SYS.get_or_init(|| {
        let t = std::time::Instant::now();
        let sys = build_system(&Parameters::default(), &|s| eprintln!("{s}")).expect("default model builds");
        eprintln!("build time {:.2} s", t.elapsed().as_secs_f64());
        sys
    })
}

fn term<'a>(sys: &'a System, name: &str) -> &'a Csc {
    &sys.stiffness.terms.iter().find(|(n, _)| n == name).expect(name).1
}

/// uᵀ A v for sparse A.
fn form(a: &Csc, u: &[f64], v: &[f64]) -> f64 {
    a.triplet_iter().map(|t| u[t.row] * t.val * v[t.col]).sum()
}

fn indicator(sys: &System, part: impl Fn(Part) -> bool, axis: u8) -> Vec<f64> {
    (0..sys.dofs())
        .map(|d| f64::from(u8::from(part(sys.dof_part[d]) && sys.dof_axis[d] == axis)))
        .collect()
}

#[test]
fn default_model_has_enough_dofs_and_coincident_contacts() {
    let sys = system();
    assert!(sys.dofs() >= 100_000, "{} DOF", sys.dofs());
    assert_eq!(sys.contacts.len(), 4);
    let p = Parameters::default();
    let xs: Vec<f64> = sys
        .contacts
        .iter()
        .map(|c| sys.mesh.nodes[c.wheel_dofs[0] / 3][0])
        .collect();
    assert_eq!(xs, wheelrail_solver::mesh::wheel_positions(&p).to_vec());
    for (i, c) in sys.contacts.iter().enumerate() {
        let (w, r) = (c.wheel_dofs[0] / 3, c.rail_dofs[0] / 3);
        assert_eq!(sys.mesh.nodes[w], sys.mesh.nodes[r], "zero-length contact");
        assert_eq!(sys.mesh.nodes[r][1], 0.0);
        assert_eq!(
            (sys.mesh.node_part[w], sys.mesh.node_part[r]),
            (Part::Wheel(i as u8), Part::Rail)
        );
    }
}

#[test]
fn part_masses_are_rho_v() {
    let sys = system();
    let p = Parameters::default();
    let mass = |f: &dyn Fn(Part) -> bool| {
        let u = indicator(sys, f, 0);
        form(&sys.mass, &u, &u)
    };
    let rail = p.rho * rail_profile(p.crown_radius, p.mesh_refinement).properties().area * p.rail_length;
    assert!((mass(&|q| q == Part::Rail) / rail - 1.0).abs() < 1e-9);
    let sleeper = p.sleeper_rho * p.sleeper_width * p.sleeper_length * p.sleeper_height;
    assert!((mass(&|q| q == Part::Sleeper(3)) / sleeper - 1.0).abs() < 1e-9);
    let (s, _) = wheelrail_solver::mesh::wheel::wheel_profile(&p).expect("wheel");
    let pr = s.properties();
    let wheel = p.rho * 2.0 * std::f64::consts::PI * pr.centroid[1] * pr.area;
    // Polygonal revolution: volume smaller by about (2π/n)²/6.
    assert!((mass(&|q| q == Part::Wheel(2)) / wheel - 1.0).abs() < 5e-3);
}

#[test]
fn spring_totals_per_sleeper_and_wheel_equal_the_parameters() {
    let sys = system();
    let n_sleepers = sys
        .mesh
        .node_part
        .iter()
        .filter_map(|q| if let Part::Sleeper(k) = q { Some(*k) } else { None })
        .max()
        .unwrap() as usize
        + 1;
    let mut fastener = vec![0.0; n_sleepers];
    let mut support = vec![0.0; n_sleepers];
    let mut hub = [0.0; 4];
    for s in &sys.mesh.springs {
        let owner = sys.mesh.node_part[s.b.unwrap_or(s.a)];
        match (s.stiffness.as_str(), owner) {
            ("K_RV", Part::Sleeper(k)) => fastener[k as usize] += s.share,
            ("K_SV", Part::Sleeper(k)) => support[k as usize] += s.share,
            ("K_PV", Part::Wheel(w)) => hub[w as usize] += s.share,
            _ => {}
        }
    }
    assert!(fastener
        .iter()
        .chain(&support)
        .chain(&hub)
        .all(|t| (t - 1.0).abs() < 1e-12));
    // The same through the matrices: uᵀ K u for a unit translation of one part = Σ shares.
    let rail_z = indicator(sys, |q| q == Part::Rail, 2);
    let all_sleepers_y = indicator(sys, |q| matches!(q, Part::Sleeper(_)), 1);
    let wheels_x = indicator(sys, |q| matches!(q, Part::Wheel(_)), 0);
    assert!((form(term(sys, "K_RV"), &rail_z, &rail_z) - n_sleepers as f64).abs() < 1e-9);
    assert!((form(term(sys, "K_SL"), &all_sleepers_y, &all_sleepers_y) - n_sleepers as f64).abs() < 1e-9);
    assert!((form(term(sys, "K_PX"), &wheels_x, &wheels_x) - 4.0).abs() < 1e-9);
}

#[test]
fn contact_and_friction_sign_conventions() {
    let sys = system();
    let p = Parameters::default();
    let (n, t) = contact_frame(p.contact_angle_deg, p.sliding_angle_deg);
    assert!(
        n[2] > 0.99 && n[1] < 0.0,
        "n from rail into wheel, tilted to the gauge side"
    );
    assert_eq!(t, [1.0, 0.0, 0.0], "braking: the wheel slides along +x");
    let c = &sys.contacts[1];
    let g = 1e-5;
    let mut u = vec![0.0; sys.dofs()];
    for i in 0..3 {
        u[c.wheel_dofs[i]] = g * n[i];
    }
    let f = &sys.friction * faer::ColRef::from_slice(&u);
    let fc = term(sys, CONTACT_STIFFNESS) * faer::ColRef::from_slice(&u);
    for i in 0..3 {
        // Friction per unit μ and k: +g t on the wheel, −g t on the rail.
        assert!((f[c.wheel_dofs[i]] - g * t[i]).abs() < 1e-18);
        assert!((f[c.rail_dofs[i]] + g * t[i]).abs() < 1e-18);
        // Contact spring per unit k: K u = +g n on the wheel, −g n on the rail.
        assert!((fc[c.wheel_dofs[i]] - g * n[i]).abs() < 1e-18);
        assert!((fc[c.rail_dofs[i]] + g * n[i]).abs() < 1e-18);
    }
    let others: f64 = (0..sys.dofs())
        .filter(|d| !c.wheel_dofs.contains(d) && !c.rail_dofs.contains(d))
        .map(|d| f[d].abs())
        .sum();
    assert_eq!(others, 0.0);
    // Rank one per contact: every entry is (±t_i)(±n_j).
    for e in sys.friction.triplet_iter() {
        let c = sys
            .contacts
            .iter()
            .find(|c| c.wheel_dofs.contains(&e.row) || c.rail_dofs.contains(&e.row))
            .unwrap();
        let (si, i) = if c.wheel_dofs.contains(&e.row) {
            (1.0, e.row - c.wheel_dofs[0])
        } else {
            (-1.0, e.row - c.rail_dofs[0])
        };
        let (sj, j) = if c.wheel_dofs.contains(&e.col) {
            (1.0, e.col - c.wheel_dofs[0])
        } else {
            (-1.0, e.col - c.rail_dofs[0])
        };
        assert!((*e.val - si * t[i] * sj * n[j]).abs() < 1e-15);
    }
}

#[test]
fn matrices_are_symmetric_free_and_banded() {
    let sys = system();
    let k = &sys.stiffness.base;
    let kt = k.to_row_major().expect("transpose");
    let scale = k.val().iter().fold(0.0f64, |a, v| a.max(v.abs()));
    // CSC of Kᵀ read as CSR of K: equal values in the same pattern means K = Kᵀ.
    assert_eq!(k.val().len(), kt.val().len());
    let asym = k
        .val()
        .iter()
        .zip(kt.val())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(asym < 1e-9 * scale, "asymmetry {asym}");
    // Free solids: a rigid translation produces no force.
    for axis in 0..3u8 {
        let u: Vec<f64> = sys
            .dof_axis
            .iter()
            .map(|&a| f64::from(u8::from(a == axis)))
            .collect();
        let f = k * faer::ColRef::from_slice(&u);
        let r = (0..sys.dofs()).map(|d| f[d].abs()).fold(0.0, f64::max);
        assert!(r < 1e-6 * scale, "rigid residual {r}");
    }
    let p = Parameters::default();
    let beta = 2.0 * p.steel_damping_ratio / (2.0 * std::f64::consts::PI * p.steel_damping_ref_hz);
    assert!(sys
        .damping
        .base
        .val()
        .iter()
        .zip(k.val())
        .all(|(c, k)| (c - beta * k).abs() <= 1e-12 * k.abs()));
    let band = k.triplet_iter().map(|t| t.row.abs_diff(t.col)).max().unwrap();
    assert!(band < sys.dofs() / 100, "bandwidth {band} of {}", sys.dofs());
}

/// The paper-scale mesh (`mesh_refinement = 2.1`): run with `--ignored` (several GB).
#[test]
#[ignore]
fn refinement_2_1_exceeds_a_million_dofs() {
    let p = Parameters {
        mesh_refinement: 2.1,
        ..Parameters::default()
    };
    let t = std::time::Instant::now();
    let sys = build_system(&p, &|s| eprintln!("{s}")).expect("refined model builds");
    eprintln!("build time {:.2} s", t.elapsed().as_secs_f64());
    assert!(sys.dofs() > 1_000_000, "{} DOF", sys.dofs());
}
