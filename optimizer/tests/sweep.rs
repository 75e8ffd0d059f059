//! Sweeps: tracking through a crossing, CSV layout, stability maps.

use wheelrail::sweep::{stability_map, sweep, track_modes, Axis, SweepOptions};
use wheelrail::toys::{friction_toy, friction_toy_with_angle};
use wheelrail::StabilityModel;

fn quiet() -> SweepOptions {
    SweepOptions {
        progress: false,
        ..SweepOptions::default()
    }
}

/// Without friction and with the contact normal vertical, the vertical and lateral systems of the
/// toy are exactly uncoupled, so the rail
/// vertical mode rising with K_RV crosses the lateral modes. The tracked curves must stay on one
/// mode: vertical stays vertical and its frequency rises monotonically.
#[test]
fn tracking_follows_modes_through_a_crossing() {
    let model = friction_toy_with_angle(0.0);
    let base = [("mu".to_string(), 0.0)];
    let axis = Axis::new("K_RV", 1.0e7, 2.0e9, 40, true);
    let s = sweep(&model, &base, &axis, &quiet()).unwrap();
    let values = axis.values();
    let evals: Vec<_> = values
        .iter()
        .map(|v| {
            model
                .evaluate(&[("mu".into(), 0.0), ("K_RV".into(), *v)], &[])
                .unwrap()
        })
        .collect();
    let tracks = track_modes(&evals, 0.5);
    // Per track, the share of vertical motion (DOFs 0, 2, 4) at every step.
    let vertical_share = |step: usize, mode: usize| {
        let v = evals[step].modes[mode].vector.as_ref().unwrap();
        [0, 2, 4].iter().map(|&i| v[i].norm_sqr()).sum::<f64>() / v.iter().map(|x| x.norm_sqr()).sum::<f64>()
    };
    let n_tracks = tracks[0].len();
    let mut crossings = 0;
    for k in 0..n_tracks {
        let shares: Vec<f64> = (0..values.len())
            .filter_map(|s| tracks[s].get(k).copied().flatten().map(|m| vertical_share(s, m)))
            .collect();
        let first_vertical = shares[0] > 0.5;
        // a tracked mode keeps its character
        assert!(
            shares
                .iter()
                .all(|&sh| if first_vertical { sh > 0.99 } else { sh < 0.01 }),
            "track {k} changes character: {shares:?}"
        );
    }
    // Sorting by frequency would swap: check that a vertical track and a lateral one exchange order.
    for a in 0..n_tracks {
        for b in 0..n_tracks {
            let fa: Vec<f64> = s
                .rows
                .iter()
                .map(|r| r.modes[a].map_or(f64::NAN, |m| m.1))
                .collect();
            let fb: Vec<f64> = s
                .rows
                .iter()
                .map(|r| r.modes[b].map_or(f64::NAN, |m| m.1))
                .collect();
            if fa[0] < fb[0] && fa[values.len() - 1] > fb[values.len() - 1] {
                crossings += 1;
            }
        }
    }
    assert!(
        crossings >= 1,
        "the sweep should contain a crossing of tracked modes"
    );
    // the sweep's table agrees with the tracking
    assert_eq!(s.track_labels.len(), n_tracks);
    assert!(s.rows.iter().all(|r| r.unstable_count == 0 && r.min_zeta > 0.0));
}

#[test]
fn csv_layout() {
    let model = friction_toy();
    let s = sweep(&model, &[], &Axis::new("mu", 0.0, 0.8, 9, false), &quiet()).unwrap();
    let csv = s.to_csv();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        &header[..5],
        &[
            "mu",
            "min_effective_damping_ratio",
            "unstable_count",
            "zeta_mode_1",
            "f_mode_1"
        ]
    );
    assert_eq!(header.len(), 3 + 2 * s.track_labels.len());
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 9);
    for (r, row) in s.rows.iter().zip(rows) {
        let cells: Vec<&str> = row.split(',').collect();
        assert_eq!(cells.len(), header.len());
        let min_tracked = r
            .modes
            .iter()
            .flatten()
            .map(|m| m.0)
            .fold(f64::INFINITY, f64::min);
        assert_eq!(min_tracked, r.min_zeta);
        assert_eq!(cells[0].parse::<f64>().unwrap(), r.value);
    }
}

#[test]
fn stability_map_matches_pointwise_evaluation() {
    let model = friction_toy();
    let base = [("mu".to_string(), 0.6)];
    let a1 = Axis::new("K_RV", 1.0e7, 5.0e8, 5, true);
    let a2 = Axis::new("K_RL", 5.0e6, 2.5e8, 4, true);
    let map = stability_map(&model, &base, &a1, &a2, &quiet()).unwrap();
    assert_eq!(map.min_zeta.len(), 5);
    assert_eq!(map.min_zeta[0].len(), 4);
    let e = model
        .evaluate(
            &[
                ("mu".into(), 0.6),
                ("K_RV".into(), map.values1[4]),
                ("K_RL".into(), map.values2[0]),
            ],
            &[],
        )
        .unwrap();
    assert_eq!(map.min_zeta[4][0], e.min_zeta());
    assert_eq!(map.unstable_count[4][0], e.unstable_count());
    assert!(
        map.min_zeta.iter().flatten().any(|z| *z < 0.0),
        "the chart should show an unstable region"
    );
    assert_eq!(map.to_csv().lines().count(), 1 + 20);
}
