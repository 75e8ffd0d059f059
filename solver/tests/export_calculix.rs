//! Cross-check of the `.inp` export against CalculiX: the first 30 real frequencies of a wheel on
//! its hub springs and of a short track with four wheels, computed by `ccx` from the exported
//! deck and by wheelrail, must agree within 0.5 % (the modes carried by the springs within 5e-4).
//! Needs `ccx` on the PATH (Debian `calculix-ccx`; tests/run_all.sh installs it); release-mode
//! slow suite (`--ignored`).
//!
//! Both codes use 8-node hexahedra with incompatible modes, but not the same variant: on the
//! distorted elements of a coarse revolved wheel (17 segments) they differ by up to 12 % at
//! 2–3 kHz. The difference falls as h² (1.8 % with 60 segments, 0.47 % with 120 segments and
//! twice the cross-section density), so the wheel is meshed at mesh_refinement 2 (72 360 DOF).

use std::path::Path;
use std::process::Command;
use wheelrail_solver::analysis::coefficients::matrices_at;
use wheelrail_solver::assembly::{assemble, build_system};
use wheelrail_solver::export::{write_inp, InpOptions};
use wheelrail_solver::mesh::{wheel::build_wheel, Mesh};
use wheelrail_solver::modal::{real_modes, RealModeOptions};
use wheelrail_solver::model::{Model, Parameters};
use wheelrail_solver::system::System;

const MODES: usize = 30;
/// Modes below this frequency are suspension (spring) modes.
const SPRING_MODE_HZ: f64 = 50.0;
const SPRING_TOLERANCE: f64 = 5e-4;
const ELASTIC_TOLERANCE: f64 = 5e-3;

/// One wheel (120 segments) held by its hub springs.
fn wheel_only() -> (Parameters, System) {
    let mut m = Model::default();
    m.set("wheel_segments", 60.0).unwrap();
    m.set("mesh_refinement", 2.0).unwrap();
    let mut mesh = Mesh::default();
    build_wheel(&m.params, 0, 0.0, &mut mesh).expect("wheel meshes");
    mesh.sort_by_x();
    let sys = assemble(&m.params, mesh, &|_| {}).expect("wheel assembles");
    (m.params, sys)
}

/// A 6 m track, 10 sleepers, the four wheels close together, for a 400 Hz band.
fn short_track() -> (Parameters, System) {
    let mut m = Model::default();
    for (k, v) in [
        ("band_hi_hz", 400.0),
        ("basis_hz", 800.0),
        ("rail_length", 6.0),
        ("bogie_spacing", 2.6),
        ("wheelbase", 1.2),
        ("mesh_refinement", 0.5),
    ] {
        m.set(k, v).unwrap();
    }
    m.check_consistency().expect("short track is consistent");
    let sys = build_system(&m.params, &|_| {}).expect("short track builds");
    (m.params, sys)
}

fn wheelrail_frequencies(p: &Parameters, sys: &System) -> Vec<f64> {
    let (k, _, _) = matrices_at(sys, p).unwrap();
    let opts = RealModeOptions {
        count: Some(MODES),
        sigma_lo: -1.0e4,
        block_size: 8,
        ..Default::default()
    };
    let t = std::time::Instant::now();
    let r = real_modes(&k, &sys.mass, &opts).expect("real modes");
    println!("wheelrail real modes: {:.1} s", t.elapsed().as_secs_f64());
    r.frequencies_hz()
}

/// Frequencies (cycles/time) of the EIGENVALUE OUTPUT table of a CalculiX `.dat` file.
fn dat_frequencies(text: &str) -> Vec<f64> {
    let mut out = Vec::new();
    let mut inside = false;
    for line in text.lines() {
        if line.contains("E I G E N V A L U E   O U T P U T") {
            inside = true;
            continue;
        }
        if inside && line.contains("P A R T I C I P A T I O N") {
            break;
        }
        let t: Vec<&str> = line.split_whitespace().collect();
        if inside && t.len() == 5 && t[0].parse::<usize>().is_ok() {
            out.push(t[3].parse().expect("frequency"));
        }
    }
    out
}

fn ccx_frequencies(dir: &Path, job: &str, deck: &str) -> Vec<f64> {
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join(format!("{job}.inp")), deck).unwrap();
    let out = Command::new("ccx")
        .arg("-i")
        .arg(job)
        .current_dir(dir)
        .env("OMP_NUM_THREADS", "1")
        .output()
        .expect("ccx runs (install Debian's calculix-ccx)");
    assert!(
        out.status.success(),
        "ccx failed: {}",
        String::from_utf8_lossy(&out.stdout)
    );
    let dat = std::fs::read_to_string(dir.join(format!("{job}.dat"))).unwrap();
    dat_frequencies(&dat)
}

fn compare(name: &str, p: &Parameters, sys: &System) {
    println!("{name}: {} DOF", sys.dofs());
    let deck = write_inp(&sys.mesh, &sys.contacts, p, &InpOptions::default()).unwrap();
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("calculix").join(name);
    let ours = wheelrail_frequencies(p, sys);
    let theirs = ccx_frequencies(&dir, name, &deck);
    assert!(theirs.len() >= MODES, "ccx gave {} frequencies", theirs.len());
    println!(
        "{name}: {} DOF\n mode   wheelrail [Hz]   ccx [Hz]   rel. diff",
        sys.dofs()
    );
    let mut worst: f64 = 0.0;
    for i in 0..MODES {
        let d = (ours[i] - theirs[i]) / theirs[i].abs();
        worst = worst.max(d.abs());
        println!("{:>5} {:>16.4} {:>10.4} {:>11.2e}", i + 1, ours[i], theirs[i], d);
        if theirs[i] < SPRING_MODE_HZ {
            assert!(
                d.abs() < SPRING_TOLERANCE,
                "{name}: spring mode {}: {d:.3e}",
                i + 1
            );
        } else {
            assert!(
                d.abs() < ELASTIC_TOLERANCE,
                "{name}: elastic mode {}: {d:.3e}",
                i + 1
            );
        }
    }
    println!("{name}: max relative difference {worst:.2e}");
}

#[test]
#[ignore = "slow suite: needs ccx, run in release"]
fn calculix_matches_wheel_only_model() {
    let (p, sys) = wheel_only();
    compare("wheel", &p, &sys);
}

#[test]
#[ignore = "slow suite: needs ccx, run in release"]
fn calculix_matches_short_track() {
    let (p, sys) = short_track();
    compare("track", &p, &sys);
}

#[test]
fn dat_table_is_parsed() {
    let dat = "\n     E I G E N V A L U E   O U T P U T\n\n MODE NO    EIGENVALUE    FREQUENCY\n\n      1   0.3948E+04   0.6283E+02   0.1000E+02   0.0000E+00\n      2   0.1579E+05   0.1257E+03   0.2000E+02   0.0000E+00\n\n     P A R T I C I P A T I O N   F A C T O R S\n      1   0.1E+01   0.0E+00   0.0E+00   0.0E+00\n";
    assert_eq!(dat_frequencies(dat), vec![10.0, 20.0]);
}
