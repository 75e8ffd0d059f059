//! Times the FMU through the importer: instantiate + initialize, DoStep with constant inputs, the
//! first change of μ, DoStep with μ new at every step, 1600 steps at constant inputs again, μ alternating
//! between two values seen before, and the same two values held for 50 steps each in turn, for
//! the synthetic model of the given basis size (default 40) or for a reduced-model file
//! (`wheelrail reduce --out FILE.wrm`).
//! Run: `cargo run --release -p wheelrail-fmu --example fmu_timing -- [N | FILE.wrm]` after
//! building the lib.

use std::time::Instant;
use wheelrail_fmu::importer::fmi2::{Fmi2, Options};
use wheelrail_fmu::importer::unpack;
use wheelrail_fmu::{build_fmu, FmiVersion};

fn main() {
    let arg = std::env::args().nth(1).unwrap_or_else(|| "40".into());
    let reduced = if arg.ends_with(".wrm") {
        wheelrail_solver::reduced::ReducedModel::load(std::path::Path::new(&arg)).expect("reduced-model file")
    } else {
        wheelrail_fmu::synthetic::reduced_model_of_size(arg.parse().expect("N or FILE.wrm"))
    };
    let n = reduced.size();
    let exe = std::env::current_exe().expect("own path");
    let lib = exe
        .parent()
        .and_then(|d| d.parent())
        .expect("target/<profile>")
        .join("libwheelrail_fmu.so");
    let dir = std::env::temp_dir().join(format!("wheelrail-fmu-timing-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let fmu = dir.join("t.fmu");
    build_fmu(FmiVersion::V2, None, &reduced, &lib, &fmu).expect("build");
    let d = unpack(&fmu, &dir.join("x")).expect("unpack");
    let f = Fmi2::load(&dir.join("x"), d).expect("load");
    let t0 = Instant::now();
    let inst = f
        .instantiate("t", &Options::for_dir(&dir.join("x"), false))
        .expect("instantiate");
    let t_inst = t0.elapsed();
    inst.setup_experiment(0.0, None);
    inst.enter_initialization_mode();
    assert_eq!(inst.exit_initialization_mode(), 0);
    let t_init = t0.elapsed();
    let (h, steps) = (1e-4, 200);
    let mut t = 0.0;
    assert_eq!(inst.do_step(t, h), 0);
    t += h;
    let s = Instant::now();
    for _ in 0..steps {
        assert_eq!(inst.do_step(t, h), 0);
        t += h;
    }
    let constant = s.elapsed() / steps;
    // The first change of μ builds the frictionless base of the contact updates (once per
    // track); every later new value is an update of it.
    let s = Instant::now();
    inst.set_real("mu", 0.299).expect("mu");
    assert_eq!(inst.do_step(t, h), 0);
    t += h;
    let first_change = s.elapsed();
    let s = Instant::now();
    let changes = if n > 200 { 40 } else { 200 };
    for k in 0..changes {
        inst.set_real("mu", 0.3 + 0.001 * k as f64).expect("mu");
        assert_eq!(inst.do_step(t, h), 0);
        t += h;
    }
    let changing = s.elapsed() / changes;
    // Constant inputs again, now at a point reached by an update (its first step was the last
    // of the loop above): 1024 steps by the update's Taylor series while its modal form is built
    // beside them (from the 16th on); the 1024th takes the form (waiting for it if it is not
    // ready) and starts the state's entry into it, spread over 32 more steps, the last of them
    // in the form; the rest step in it.
    let held = 8 * steps as usize;
    let (join, entered) = (1024 - 2, 1024 - 2 + 33);
    let mut each = Vec::with_capacity(held);
    for _ in 0..held {
        let s = Instant::now();
        assert_eq!(inst.do_step(t, h), 0);
        each.push(s.elapsed());
        t += h;
    }
    let over_1ms: Vec<String> = (0..held)
        .filter(|&k| each[k].as_secs_f64() > 1e-3)
        .map(|k| format!("step {}: {:?}", k + 2, each[k]))
        .collect();
    let mean = |r: &[std::time::Duration]| r.iter().sum::<std::time::Duration>() / r.len().max(1) as u32;
    let largest = |r: &[std::time::Duration]| r.iter().max().copied().unwrap_or_default();
    let (series, entry, in_form) = (&each[..join], &each[join..entered], &each[entered..]);
    // A master that returns to a few points (dry and wet patches): μ alternates between two
    // values seen once before.
    for mu in [0.5, 0.6] {
        inst.set_real("mu", mu).expect("mu");
        assert_eq!(inst.do_step(t, h), 0);
        t += h;
    }
    let s = Instant::now();
    let returns = 200;
    for k in 0..returns {
        inst.set_real("mu", if k % 2 == 0 { 0.5 } else { 0.6 })
            .expect("mu");
        assert_eq!(inst.do_step(t, h), 0);
        t += h;
    }
    let alternating = s.elapsed() / returns;
    // Returns to points held for a while (patches): 50 steps at each, alternately; each point's
    // modal form is built at its first long visit and entered again at the later ones.
    let (block, blocks) = (50, 8);
    let s = Instant::now();
    for k in 0..blocks {
        inst.set_real("mu", if k % 2 == 0 { 0.5 } else { 0.6 })
            .expect("mu");
        for _ in 0..block {
            assert_eq!(inst.do_step(t, h), 0);
            t += h;
        }
    }
    let patches = s.elapsed() / (block * blocks);
    println!("N = {n} (state 2N = {})", 2 * n);
    println!("instantiate: {t_inst:?}; instantiate + initialize: {t_init:?}");
    println!("DoStep, constant inputs: {constant:?}");
    println!("DoStep, first change of mu (builds the base of the updates): {first_change:?}");
    println!("DoStep, mu new every step: {changing:?}");
    println!(
        "DoStep, constant inputs at an updated point (steps counted from the point's first): \
         by the series {:?} (mean of {}, the largest {:?}); entering the form {:?} (mean of {}, the \
         largest {:?}); in the form {:?} (mean of {}); over 1 ms: {over_1ms:?}",
        mean(series),
        series.len(),
        largest(series),
        mean(entry),
        entry.len(),
        largest(entry),
        mean(in_form),
        in_form.len()
    );
    println!("DoStep, mu alternating between two values seen before: {alternating:?}");
    println!(
        "DoStep, mu alternating every {block} steps between the same two values: {patches:?} (mean of {})",
        block * blocks
    );
    std::fs::remove_dir_all(&dir).ok();
}
