//! The packaged FMU: entry names, library location, resources, and the XML's token.

mod common;

use wheelrail_fmu::FmiVersion;

#[test]
fn zip_layout_for_both_versions() {
    for (v, lib) in [
        (FmiVersion::V2, "binaries/linux64/WheelRail.so"),
        (FmiVersion::V3, "binaries/x86_64-linux/WheelRail.so"),
    ] {
        let fmu = common::build(v);
        let zip = zip::ZipArchive::new(std::fs::File::open(&fmu).unwrap()).unwrap();
        let mut names: Vec<&str> = zip.file_names().collect();
        names.sort();
        let mut want = vec![
            "modelDescription.xml",
            lib,
            "resources/model.toml",
            "resources/reduced.wrm",
        ];
        want.sort();
        assert_eq!(names, want);
        assert!(names
            .iter()
            .all(|n| !n.starts_with('/') && !n.starts_with("./") && !n.contains('\\')));
        let (dir, d) = common::unpacked(v);
        assert_eq!(d.model_identifier, "WheelRail");
        assert_eq!(d.token, wheelrail_fmu::instance::INSTANTIATION_TOKEN);
        let reduced =
            wheelrail_solver::reduced::ReducedModel::load(&dir.join("resources/reduced.wrm")).unwrap();
        assert_eq!(reduced, wheelrail_fmu::synthetic::reduced_model());
        let outputs = d.variables.iter().filter(|x| x.causality == "output").count();
        assert_eq!(outputs, 10);
    }
}
