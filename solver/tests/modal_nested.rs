//! Real-mode solves that run inside rayon tasks, as the optimizer runs one full analysis per
//! scenario in parallel. Each solve cuts its spectrum into two lanes, and the lanes' dense
//! kernels use the rayon pool. When the lanes were threads of their own, both workers of a
//! two-thread pool blocked in joining them while the lanes waited for the pool: a deadlock.

mod modal_common;
use modal_common::*;
use rayon::prelude::*;
use std::sync::mpsc;
use std::time::Duration;
use wheelrail_solver::modal::{real_modes, RealModeOptions};

#[test]
fn two_solves_in_parallel_tasks_with_two_lanes_each_finish() {
    // The global pool with two workers, whatever the machine: the case of the 2-core machine.
    // (Another test of this binary may have built it first; any size then serves.)
    rayon::ThreadPoolBuilder::new().num_threads(2).build_global().ok();
    let (k, m) = lattice(&[2000], 10.0, 0.3, 5);
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let counts: Vec<usize> = (0..2)
            .into_par_iter()
            .map(|_| {
                let opts = RealModeOptions {
                    count: Some(120),
                    slice_target: 30,
                    block_size: 8,
                    par: faer::Par::rayon(2),
                    ..Default::default()
                };
                real_modes(&k, &m, &opts).map(|r| r.omega2.len()).unwrap_or(0)
            })
            .collect();
        tx.send(counts).ok();
    });
    // A few seconds of work; a deadlock never answers.
    let counts = rx
        .recv_timeout(Duration::from_secs(300))
        .expect("two parallel real-mode solves did not finish in 300 s (deadlock)");
    assert_eq!(counts, vec![120, 120]);
}
