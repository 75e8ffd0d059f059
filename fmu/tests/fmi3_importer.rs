//! FMI 3: FMPy's call sequence and the variants of other importers, fmi3DoStep's out-arguments,
//! illegal sequences, bad values, reset, and FMU states, through the libloading importer; and the
//! version-independent [`open`] on both FMUs.

mod common;

use wheelrail_fmu::importer::fmi3::{Fmi3, Instance, Options};
use wheelrail_fmu::importer::{open, parse_description, ImportType, Version};
use wheelrail_fmu::FmiVersion;

fn load() -> (common::TempDir, Fmi3) {
    let (dir, d) = common::unpacked(FmiVersion::V3);
    let fmu = Fmi3::load(&dir, d).expect("load");
    (dir, fmu)
}

/// FMPy's FMI 3 sequence: instantiate, start values, enter initialization at t0, exit, outputs at
/// t0, steps.
fn run(inst: &Instance, mu: f64, steps: usize, h: f64) -> Vec<f64> {
    inst.set_float64("mu", mu).unwrap();
    assert_eq!(inst.enter_initialization_mode(0.0, Some(1.0)), 0);
    assert_eq!(inst.exit_initialization_mode(), 0, "{:?}", inst.errors());
    let mut forces = vec![inst.get_float64("contact_force_1").unwrap()];
    let mut t = 0.0;
    for k in 0..steps {
        inst.set_float64("irregularity_1", if k == 3 { 1e-6 } else { 0.0 })
            .unwrap();
        let r = inst.do_step_full(t, h);
        assert_eq!(r.status, 0, "{:?}", inst.errors());
        assert!(!r.event_handling_needed && !r.terminate_simulation && !r.early_return);
        t += h;
        assert!((r.last_successful_time - t).abs() < 1e-12, "{r:?} at {t}");
        forces.push(inst.get_float64("contact_force_1").unwrap());
    }
    forces
}

#[test]
fn description_of_the_fmi3_fmu() {
    let (_, fmu) = load();
    let d = &fmu.description;
    assert_eq!(d.fmi_version, "3.0");
    assert_eq!(d.version().unwrap(), Version::Fmi3);
    assert_eq!(d.token, wheelrail_fmu::instance::INSTANTIATION_TOKEN);
    assert_eq!(fmu.version(), "3.0");
    let mu = d.variable("mu").unwrap();
    assert_eq!((mu.ty, mu.causality.as_str()), (ImportType::Real, "input"));
    assert_eq!((mu.min, mu.max), (Some(0.0), Some(0.8)));
    let krv = d.variable("K_RV").unwrap();
    assert_eq!(krv.variability, "tunable");
    assert_eq!(krv.start, Some(5.0e7));
    assert_eq!(d.variable("sliding").unwrap().ty, ImportType::Boolean);
    assert_eq!(d.variable("sliding").unwrap().start, Some(1.0));
    assert_eq!(d.variable("unstable_count").unwrap().ty, ImportType::Integer);
    // The two versions describe the same variables with the same attributes.
    let (_, d2) = common::unpacked(FmiVersion::V2);
    assert_eq!(d2.version().unwrap(), Version::Fmi2);
    assert_eq!(d2.variables, d.variables);
}

#[test]
fn descriptions_that_cannot_be_driven_are_refused() {
    let me_only = r#"<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="t">
        <ModelExchange modelIdentifier="m"/><ModelVariables/></fmiModelDescription>"#;
    let e = parse_description(me_only).unwrap_err().to_string();
    assert!(e.contains("CoSimulation"), "{e}");
    let v1 = r#"<fmiModelDescription fmiVersion="1.0" modelName="m" guid="g">
        <CoSimulation modelIdentifier="m"/><ModelVariables/></fmiModelDescription>"#;
    let e = parse_description(v1).unwrap_err().to_string();
    assert!(e.contains("1.0"), "{e}");
    // An FMI 3 array is not a scalar the importer can set.
    let array = r#"<fmiModelDescription fmiVersion="3.0" modelName="m" instantiationToken="t">
        <CoSimulation modelIdentifier="m"/><ModelVariables>
        <Float64 name="a" valueReference="1" causality="parameter" variability="tunable" start="1 2">
        <Dimension start="2"/></Float64>
        <Int64 name="b" valueReference="2"/>
        </ModelVariables></fmiModelDescription>"#;
    let d = parse_description(array).unwrap();
    assert_eq!(d.variables.len(), 1);
    assert_eq!(
        (d.variables[0].ty, d.variables[0].start),
        (ImportType::Other, None)
    );
}

#[test]
fn fmpy_sequence_and_outputs() {
    let (dir, fmu) = load();
    let inst = fmu.instantiate("a", &Options::for_dir(&dir, true)).unwrap();
    let f = run(&inst, 0.4, 50, 1e-3);
    assert!(f.iter().all(|v| v.is_finite()));
    assert!(inst.get_int32("unstable_count").unwrap() > 0);
    assert!(inst.get_float64("min_effective_damping_ratio").unwrap() < 0.0);
    let speed = inst.get_float64("train_speed").unwrap();
    let wl = inst.get_float64("corrugation_wavelength_m").unwrap();
    assert!(wl > 0.0 && wl < speed);
    assert!(inst.get_float64("growth_index").unwrap() > 0.0);
    assert!(inst.get_boolean("sliding").unwrap());
    assert_eq!(inst.terminate(), 0);
    // Stable friction: no unstable mode, no wavelength, no growth.
    assert_eq!(inst.reset(), 0);
    run(&inst, 0.1, 10, 1e-3);
    assert_eq!(inst.get_int32("unstable_count").unwrap(), 0);
    assert_eq!(inst.get_float64("corrugation_wavelength_m").unwrap(), 0.0);
    assert_eq!(inst.get_float64("growth_index").unwrap(), 0.0);
}

#[test]
fn importer_variants() {
    let (dir, fmu) = load();
    // Resource path without the trailing separator, start values for a parameter and a Boolean.
    let inst = fmu.instantiate("b", &Options::for_dir(&dir, false)).unwrap();
    inst.set_float64("K_RV", 1e8).unwrap();
    inst.set_boolean("sliding", false).unwrap();
    run(&inst, 0.6, 5, 1e-3);
    assert_eq!(
        inst.get_int32("unstable_count").unwrap(),
        0,
        "no sliding, no friction coupling"
    );
    assert_eq!(inst.set_debug_logging(true, &["logEvents"]), 0);
    assert_ne!(inst.set_debug_logging(true, &["noSuchCategory"]), 0);
    assert!(inst.errors().last().unwrap().contains("noSuchCategory"));
    drop(inst);
    // No logger at all.
    let mut o = Options::for_dir(&dir, true);
    o.null_logger = true;
    let inst = fmu.instantiate("c", &o).unwrap();
    run(&inst, 0.4, 3, 1e-3);
    drop(inst);
    // NULL resource path: found next to the library.
    let mut o = Options::for_dir(&dir, true);
    o.resource_path = None;
    let inst = fmu.instantiate("d", &o).unwrap();
    run(&inst, 0.4, 3, 1e-3);
    drop(inst);
    // Wrong instantiationToken: NULL with the FMU's message.
    let mut o = Options::for_dir(&dir, true);
    o.token = Some("{wrong}".into());
    let e = fmu.instantiate("e", &o).err().expect("wrong token refused");
    assert!(e.to_string().contains("{wrong}"), "{e}");
    // Resources that do not exist.
    let mut o = Options::for_dir(&dir, true);
    o.resource_path = Some("/nonexistent/resources/".into());
    assert!(fmu.instantiate("f", &o).is_err());
}

#[test]
fn illegal_sequences_and_bad_values_are_errors_and_reset_recovers() {
    let (dir, fmu) = load();
    let inst = fmu.instantiate("g", &Options::for_dir(&dir, true)).unwrap();
    let r = inst.do_step_full(0.0, 1e-3);
    assert_eq!(r.status, 3);
    assert!(
        inst.errors().last().unwrap().contains("Illegal call sequence"),
        "{:?}",
        inst.errors()
    );
    assert_eq!(
        inst.enter_initialization_mode(0.0, None),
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
        assert!(inst.set_float64(name, value).is_err(), "{name} = {value}");
        assert!(
            inst.errors().last().unwrap().contains(needle),
            "{:?}",
            inst.errors()
        );
        assert_eq!(inst.reset(), 0);
    }
    assert_eq!(inst.set_float64_vr(&[999], &[1.0]), 3);
    assert!(inst.errors().last().unwrap().contains("999"));
    assert_eq!(inst.reset(), 0);
    // nValues must match nValueReferences for scalars.
    assert_eq!(
        inst.set_float64_vr(&[10], &[0.3, 0.4]),
        3,
        "two values for one reference"
    );
    assert!(inst.errors().last().unwrap().contains("nValues"));
    assert_eq!(inst.reset(), 0);
    assert!(inst.set_int32("mu", 1).is_err(), "a Float64 is not set as Int32");
    run(&inst, 0.4, 2, 1e-3);
    let r = inst.do_step_full(0.5, 1e-3);
    assert_eq!(r.status, 3, "wrong communication point");
    assert!(!r.event_handling_needed && !r.terminate_simulation && !r.early_return);
    assert!(
        (r.last_successful_time - 0.002).abs() < 1e-12,
        "still written on failure: {r:?}"
    );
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
    let a = fmu.instantiate("h", &Options::for_dir(&dir, true)).unwrap();
    run(&a, 0.4, 10, 1e-3);
    let s = a.get_state().unwrap();
    let bytes = a.serialize(&s).unwrap();
    let mut reference = Vec::new();
    let mut t = 0.01;
    for _ in 0..10 {
        assert_eq!(a.do_step(t, 1e-3), 0);
        t += 1e-3;
        reference.push(a.get_float64("contact_force_2").unwrap());
    }
    // Back to the saved state in the same instance: the same steps again.
    assert_eq!(a.set_state(&s).unwrap(), 0);
    assert_eq!(a.free_state(s).unwrap(), 0);
    let mut t = 0.01;
    for r in &reference {
        assert_eq!(a.do_step(t, 1e-3), 0);
        t += 1e-3;
        assert_eq!(a.get_float64("contact_force_2").unwrap().to_bits(), r.to_bits());
    }
    let b = fmu.instantiate("i", &Options::for_dir(&dir, true)).unwrap();
    let (st, s2) = b.deserialize(&bytes).unwrap();
    assert_eq!(st, 0);
    assert_eq!(b.set_state(&s2).unwrap(), 0);
    b.free_state(s2).unwrap();
    let mut t = 0.01;
    for r in &reference {
        assert_eq!(b.do_step(t, 1e-3), 0, "{:?}", b.errors());
        t += 1e-3;
        assert_eq!(b.get_float64("contact_force_2").unwrap().to_bits(), r.to_bits());
    }
    // Truncated and foreign bytes are refused.
    assert_eq!(b.deserialize(&bytes[..bytes.len() - 3]).unwrap().0, 3);
    assert_eq!(b.reset(), 0);
    assert_eq!(b.deserialize(b"not a state").unwrap().0, 3);
}

/// The version-independent session: both FMUs give bit-identical outputs for the same sequence,
/// and an instance is reused with reset.
#[test]
fn open_drives_both_versions_identically() {
    let outputs = |version: FmiVersion| {
        let path = common::build(version);
        let mut s = open(&path, "session").expect("open");
        let dir = s.dir().to_path_buf();
        assert!(dir.join("modelDescription.xml").exists());
        let mut out = Vec::new();
        for mu in [0.1, 0.5] {
            s.reset().unwrap();
            s.clear_log();
            s.set_real("mu", mu).unwrap();
            s.set_boolean("sliding", true).unwrap();
            s.initialize(0.0).unwrap();
            s.do_step(0.0, 1e-4).unwrap();
            for name in [
                "min_effective_damping_ratio",
                "max_growth_rate",
                "dominant_frequency_hz",
            ] {
                out.push(s.get_real(name).unwrap().to_bits());
            }
            out.push(s.get_integer("unstable_count").unwrap() as u64);
        }
        // A refused value is an error with the FMU's message.
        s.reset().unwrap();
        s.clear_log();
        assert!(s.set_real("mu", 2.0).is_err());
        assert!(s.errors().iter().any(|m| m.contains("mu")), "{:?}", s.errors());
        let v = s.version();
        drop(s);
        assert!(!dir.exists(), "the unpacked FMU is removed with the session");
        (v, out)
    };
    let (v2, a) = outputs(FmiVersion::V2);
    let (v3, b) = outputs(FmiVersion::V3);
    assert_eq!((v2, v3), (Version::Fmi2, Version::Fmi3));
    assert_eq!(a, b);
}

#[test]
fn open_reports_bad_files() {
    let dir = common::temp_dir("bad");
    let e = open(&dir.join("missing.fmu"), "x").err().unwrap();
    assert!(e.to_string().contains("missing.fmu"), "{e}");
    let not_zip = dir.join("not_a_zip.fmu");
    std::fs::write(&not_zip, b"hello").unwrap();
    let e = open(&not_zip, "x").err().unwrap();
    assert!(e.to_string().contains("not_a_zip.fmu"), "{e}");
}
