//! FMI 2: FMPy's call sequence and the variants of other importers, illegal sequences, bad values,
//! reset, and FMU states, through the libloading importer.

mod common;

use wheelrail_fmu::importer::fmi2::{Fmi2, Options};
use wheelrail_fmu::FmiVersion;

fn load() -> (common::TempDir, Fmi2) {
    let (dir, d) = common::unpacked(FmiVersion::V2);
    let fmu = Fmi2::load(&dir, d).expect("load");
    (dir, fmu)
}

/// FMPy's sequence: instantiate, setup, start values, init, outputs at t0, steps, terminate.
fn run(inst: &wheelrail_fmu::importer::fmi2::Instance, mu: f64, steps: usize, h: f64) -> Vec<f64> {
    assert_eq!(inst.setup_experiment(0.0, Some(1.0)), 0);
    assert_eq!(inst.enter_initialization_mode(), 0);
    inst.set_real("mu", mu).unwrap();
    assert_eq!(inst.exit_initialization_mode(), 0, "{:?}", inst.errors());
    let mut forces = vec![inst.get_real("contact_force_1").unwrap()];
    let mut t = 0.0;
    for k in 0..steps {
        inst.set_real("irregularity_1", if k == 3 { 1e-6 } else { 0.0 })
            .unwrap();
        assert_eq!(inst.do_step(t, h), 0, "{:?}", inst.errors());
        t += h;
        forces.push(inst.get_real("contact_force_1").unwrap());
    }
    forces
}

#[test]
fn fmpy_sequence_and_outputs() {
    let (dir, fmu) = load();
    let inst = fmu.instantiate("a", &Options::for_dir(&dir, false)).unwrap();
    let f = run(&inst, 0.4, 50, 1e-3);
    assert!(f.iter().all(|v| v.is_finite()));
    assert!(inst.get_integer("unstable_count").unwrap() > 0);
    assert!(inst.get_real("min_effective_damping_ratio").unwrap() < 0.0);
    let speed = inst.get_real("train_speed").unwrap();
    let wl = inst.get_real("corrugation_wavelength_m").unwrap();
    assert!(wl > 0.0 && wl < speed);
    assert!(inst.get_real("growth_index").unwrap() > 0.0);
    assert_eq!(inst.terminate(), 0);
    // Stable friction: no unstable mode, no wavelength, no growth.
    assert_eq!(inst.reset(), 0);
    run(&inst, 0.1, 10, 1e-3);
    assert_eq!(inst.get_integer("unstable_count").unwrap(), 0);
    assert_eq!(inst.get_real("corrugation_wavelength_m").unwrap(), 0.0);
    assert_eq!(inst.get_real("growth_index").unwrap(), 0.0);
}

#[test]
fn importer_variants() {
    let (dir, fmu) = load();
    // Start values before SetupExperiment, URI with a trailing slash.
    let inst = fmu.instantiate("b", &Options::for_dir(&dir, true)).unwrap();
    inst.set_real("K_RV", 1e8).unwrap();
    inst.set_boolean("sliding", false).unwrap();
    run(&inst, 0.6, 5, 1e-3);
    assert_eq!(
        inst.get_integer("unstable_count").unwrap(),
        0,
        "no sliding, no friction coupling"
    );
    drop(inst);
    // file:/abs form, NULL callbacks.
    let mut o = Options::for_dir(&dir, false);
    o.resource_uri = Some(format!("file:{}", dir.join("resources").display()));
    o.null_callbacks = true;
    let inst = fmu.instantiate("c", &o).unwrap();
    run(&inst, 0.4, 3, 1e-3);
    drop(inst);
    // NULL resource location: found next to the library.
    let mut o = Options::for_dir(&dir, false);
    o.resource_uri = None;
    let inst = fmu.instantiate("d", &o).unwrap();
    run(&inst, 0.4, 3, 1e-3);
    drop(inst);
    // Wrong GUID: NULL with a message.
    let mut o = Options::for_dir(&dir, false);
    o.guid = Some("{wrong}".into());
    assert!(fmu.instantiate("e", &o).is_err());
    // Resources that do not exist.
    let mut o = Options::for_dir(&dir, false);
    o.resource_uri = Some("file:///nonexistent/resources".into());
    assert!(fmu.instantiate("f", &o).is_err());
}

#[test]
fn illegal_sequences_and_bad_values_are_errors_and_reset_recovers() {
    let (dir, fmu) = load();
    let inst = fmu.instantiate("g", &Options::for_dir(&dir, false)).unwrap();
    assert_eq!(inst.do_step(0.0, 1e-3), 3);
    assert!(
        inst.errors().last().unwrap().contains("Illegal call sequence"),
        "{:?}",
        inst.errors()
    );
    assert_eq!(
        inst.setup_experiment(0.0, Some(1.0)),
        3,
        "after Error only Reset is allowed"
    );
    assert_eq!(inst.reset(), 0);
    let cases: [(&str, f64, &str); 5] = [
        ("mu", f64::NAN, "mu"),
        ("mu", 0.9, "mu"),
        ("K_RV", -1.0, "K_RV"),
        ("wheel_load", f64::INFINITY, "wheel_load"),
        ("contact_force_1", 1.0, "output"),
    ];
    for (name, value, needle) in cases {
        assert!(inst.set_real(name, value).is_err(), "{name} = {value}");
        assert!(
            inst.errors().last().unwrap().contains(needle),
            "{:?}",
            inst.errors()
        );
        assert_eq!(inst.reset(), 0);
    }
    assert_eq!(inst.set_real_vr(&[999], &[1.0]), 3);
    assert!(inst.errors().last().unwrap().contains("999"));
    assert_eq!(inst.reset(), 0);
    run(&inst, 0.4, 2, 1e-3);
    assert_eq!(inst.do_step(0.5, 1e-3), 3, "wrong communication point");
    assert!(inst.errors().last().unwrap().contains("0.5"));
    assert_eq!(inst.reset(), 0);
    run(&inst, 0.4, 2, 1e-3);
    assert_eq!(inst.do_step(0.002, 0.0), 3, "zero step");
    assert_eq!(inst.reset(), 0);
    run(&inst, 0.4, 2, 1e-3);
    assert_eq!(inst.do_step(0.002, 1.0), 3, "past stop time");
    assert!(inst.errors().last().unwrap().contains("stopTime"));
    assert_eq!(inst.reset(), 0);
    let f = run(&inst, 0.4, 5, 1e-3);
    assert!(f.iter().all(|v| v.is_finite()), "works again after reset");
}

#[test]
fn serialized_state_continues_identically_in_a_fresh_instance() {
    let (dir, fmu) = load();
    let a = fmu.instantiate("h", &Options::for_dir(&dir, false)).unwrap();
    run(&a, 0.4, 10, 1e-3);
    let s = a.get_state().unwrap();
    let bytes = a.serialize(&s).unwrap();
    assert_eq!(a.free_state(s), 0);
    let mut reference = Vec::new();
    let mut t = 0.01;
    for _ in 0..10 {
        assert_eq!(a.do_step(t, 1e-3), 0);
        t += 1e-3;
        reference.push(a.get_real("contact_force_2").unwrap());
    }
    let b = fmu.instantiate("i", &Options::for_dir(&dir, false)).unwrap();
    let (st, s2) = b.deserialize(&bytes);
    assert_eq!(st, 0);
    assert_eq!(b.set_state(&s2), 0);
    b.free_state(s2);
    let mut t = 0.01;
    for r in &reference {
        assert_eq!(b.do_step(t, 1e-3), 0, "{:?}", b.errors());
        t += 1e-3;
        assert_eq!(b.get_real("contact_force_2").unwrap().to_bits(), r.to_bits());
    }
    // Truncated and foreign bytes are refused.
    assert_eq!(b.deserialize(&bytes[..bytes.len() - 3]).0, 3);
    assert_eq!(b.reset(), 0);
    assert_eq!(b.deserialize(b"not a state").0, 3);
}
