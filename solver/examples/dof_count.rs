//! Prints the DOF count of the default model at the mesh refinements given on the command line.
fn main() {
    for arg in std::env::args().skip(1) {
        let r: f64 = arg.parse().expect("a number");
        let mut model = wheelrail_solver::model::Model::default();
        if let Err(e) = model
            .set("mesh_refinement", r)
            .and_then(|_| model.check_consistency())
        {
            println!("refinement {r}: {e}");
            continue;
        }
        match wheelrail_solver::assembly::build_system(&model.params, &|_| {}) {
            Ok(s) => println!("refinement {r}: {} DOF", s.dofs()),
            Err(e) => println!("refinement {r}: {e}"),
        }
    }
}
