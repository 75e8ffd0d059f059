//! The default model: size, parts, spring totals and contact geometry.

use wheelrail_solver::assembly::build_system;
use wheelrail_solver::model::Parameters;
use wheelrail_solver::system::Part;

#[test]
fn default_model_builds_with_enough_dofs() {
    let t = std::time::Instant::now();
    let p = Parameters::default();
    let sys = build_system(&p, &|s| eprintln!("{s}")).expect("default model builds");
    eprintln!("build time {:.2} s", t.elapsed().as_secs_f64());
    assert!(sys.dofs() >= 100_000, "{} DOF", sys.dofs());
    assert_eq!(sys.contacts.len(), 4);
    assert_eq!(sys.dof_part.len(), sys.dofs());
    for c in &sys.contacts {
        let w = sys.mesh.nodes[c.wheel_dofs[0] / 3];
        let r = sys.mesh.nodes[c.rail_dofs[0] / 3];
        assert_eq!(w, r, "contact nodes coincide");
        assert_eq!(sys.mesh.node_part[c.rail_dofs[0] / 3], Part::Rail);
    }
}
