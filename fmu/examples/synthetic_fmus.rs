//! Builds WheelRail-fmi2.fmu and WheelRail-fmi3.fmu from the synthetic reduced model into the
//! directory given as the first argument (used by tests/python/run.sh until `wheelrail fmu`
//! exists). The library is `libwheelrail_fmu.so` of the same cargo profile.

use std::path::PathBuf;
use wheelrail_fmu::{build_fmu, FmiVersion};

fn main() {
    let out = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| ".".into()));
    let exe = std::env::current_exe().expect("own path");
    let lib = exe
        .parent()
        .and_then(|d| d.parent())
        .expect("target/<profile>")
        .join("libwheelrail_fmu.so");
    let model = wheelrail_fmu::synthetic::reduced_model();
    std::fs::create_dir_all(&out).expect("output directory");
    for (v, name) in [
        (FmiVersion::V2, "WheelRail-fmi2.fmu"),
        (FmiVersion::V3, "WheelRail-fmi3.fmu"),
    ] {
        let path = out.join(name);
        if let Err(e) = build_fmu(v, None, &model, &lib, &path) {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
        println!("{}", path.display());
    }
}
