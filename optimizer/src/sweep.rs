//! Parameter sweeps: the modes at N values of one parameter (evaluated in parallel), each physical
//! mode followed from step to step by eigenvector correlation so a curve stays on one mode where
//! modes cross, and two-parameter stability charts (min ζ on a grid).

use crate::model::{mac, with_value, Evaluation, ModelEvalError, Point, StabilityModel};
use crate::threshold::scan_points;
use indicatif::{ProgressBar, ProgressStyle};
use num_complex::Complex64;
use rayon::prelude::*;
use std::fmt::Write as _;
use std::io::IsTerminal;

/// Values of one parameter: `steps` points from `from` to `to`, linear or log spaced.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pub name: String,
    pub from: f64,
    pub to: f64,
    pub steps: usize,
    pub log: bool,
}

impl Axis {
    pub fn new(name: &str, from: f64, to: f64, steps: usize, log: bool) -> Self {
        Axis {
            name: name.into(),
            from,
            to,
            steps,
            log,
        }
    }

    pub fn values(&self) -> Vec<f64> {
        scan_points(self.from, self.to, self.steps, self.log)
    }
}

/// Settings of [`sweep`] and [`stability_map`].
#[derive(Debug, Clone, PartialEq)]
pub struct SweepOptions {
    /// Show a progress bar on stderr (only when it is a terminal). Default true.
    pub progress: bool,
    /// Smallest MAC for two modes at neighbouring steps to count as the same mode. Default 0.5.
    pub mac_min: f64,
}

impl Default for SweepOptions {
    fn default() -> Self {
        SweepOptions {
            progress: true,
            mac_min: 0.5,
        }
    }
}

/// One step of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRow {
    pub value: f64,
    pub min_zeta: f64,
    pub unstable_count: usize,
    /// (ζ, frequency in Hz) per tracked mode; `None` where the mode is not in the band.
    pub modes: Vec<Option<(f64, f64)>>,
}

/// A one-parameter sweep with tracked modes.
#[derive(Debug, Clone, PartialEq)]
pub struct Sweep {
    pub param: String,
    pub rows: Vec<SweepRow>,
    /// Label of each tracked mode where it first appears.
    pub track_labels: Vec<String>,
}

impl Sweep {
    /// CSV header: the parameter, `min_effective_damping_ratio`, `unstable_count`, then
    /// `zeta_mode_k`, `f_mode_k` per tracked mode (k from 1).
    pub fn header(&self) -> Vec<String> {
        let mut h = vec![
            self.param.clone(),
            "min_effective_damping_ratio".into(),
            "unstable_count".into(),
        ];
        for k in 1..=self.track_labels.len() {
            h.push(format!("zeta_mode_{k}"));
            h.push(format!("f_mode_{k}"));
        }
        h
    }

    /// The sweep as CSV text (empty cells where a mode is out of the band).
    pub fn to_csv(&self) -> String {
        let mut s = self.header().join(",");
        s.push('\n');
        for r in &self.rows {
            let _ = write!(s, "{},{},{}", r.value, r.min_zeta, r.unstable_count);
            for m in &r.modes {
                match m {
                    Some((z, f)) => {
                        let _ = write!(s, ",{z},{f}");
                    }
                    None => s.push_str(",,"),
                }
            }
            s.push('\n');
        }
        s
    }
}

/// What [`evaluate_all`] computes at each point.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Detail {
    /// Modes with their vectors (for tracking by MAC), no sensitivities.
    Vectors,
    /// Eigenvalues only ([`StabilityModel::evaluate_spectrum`]).
    Spectrum,
}

/// Evaluates `points` in parallel (no sensitivities), with a progress bar titled `what`.
pub fn evaluate_all(
    model: &dyn StabilityModel,
    points: &[Vec<(String, f64)>],
    what: &str,
    progress: bool,
    detail: Detail,
) -> Result<Vec<Evaluation>, ModelEvalError> {
    let bar = if progress && std::io::stderr().is_terminal() {
        ProgressBar::new(points.len() as u64)
    } else {
        ProgressBar::hidden()
    };
    if let Ok(style) = ProgressStyle::with_template("{msg} [{bar:40}] {pos}/{len} ({eta})") {
        bar.set_style(style);
    }
    bar.set_message(what.to_string());
    let order = model.plan_points(points);
    let mut evaluated: Vec<(usize, Result<Evaluation, ModelEvalError>)> = order
        .par_iter()
        .map(|&k| {
            let p = &points[k];
            let e = match detail {
                Detail::Vectors => model.evaluate(p, &[]),
                Detail::Spectrum => model.evaluate_spectrum(p),
            };
            bar.inc(1);
            (k, e)
        })
        .collect();
    bar.finish_and_clear();
    // The order is a permutation: back to the points' order.
    evaluated.sort_by_key(|(k, _)| *k);
    evaluated.into_iter().map(|(_, e)| e).collect()
}

/// Sweeps `axis` with the other parameters at `base`.
pub fn sweep(
    model: &dyn StabilityModel,
    base: &Point,
    axis: &Axis,
    opts: &SweepOptions,
) -> Result<Sweep, ModelEvalError> {
    let points = sweep_points(base, axis);
    let evals = evaluate_all(
        model,
        &points,
        &format!("sweep {}", axis.name),
        opts.progress,
        Detail::Vectors,
    )?;
    Ok(sweep_of(axis, &evals, opts))
}

/// The points of a sweep along `axis` from `base`, in order.
pub fn sweep_points(base: &Point, axis: &Axis) -> Vec<Vec<(String, f64)>> {
    axis.values()
        .iter()
        .map(|v| with_value(base, &axis.name, *v))
        .collect()
}

/// The sweep along `axis` from its evaluations (with vectors, one per value of the axis): modes
/// tracked by MAC, one row per value.
pub fn sweep_of(axis: &Axis, evals: &[Evaluation], opts: &SweepOptions) -> Sweep {
    let values = axis.values();
    let tracks = track_modes(evals, opts.mac_min);
    let n_tracks = tracks.iter().map(Vec::len).max().unwrap_or(0);
    let mut track_labels = vec![String::new(); n_tracks];
    let rows = values
        .iter()
        .zip(evals)
        .zip(&tracks)
        .map(|((v, e), t)| {
            let modes = (0..n_tracks)
                .map(|k| {
                    t.get(k).copied().flatten().map(|i| {
                        let m = &e.modes[i];
                        if track_labels[k].is_empty() {
                            track_labels[k] = m.label.clone();
                        }
                        (m.zeta(), m.frequency_hz())
                    })
                })
                .collect();
            SweepRow {
                value: *v,
                min_zeta: e.min_zeta(),
                unstable_count: e.unstable_count(),
                modes,
            }
        })
        .collect();
    Sweep {
        param: axis.name.clone(),
        rows,
        track_labels,
    }
}

struct Track {
    vector: Option<Vec<Complex64>>,
    lambda: Complex64,
}

/// Follows modes across consecutive evaluations: result\[step\]\[track\] = index of the mode of
/// that step on the track. Pairs are matched greedily by MAC (at least `mac_min`) against the
/// track's last vector; modes without vectors fall back to the nearest eigenvalue. Unmatched
/// modes open new tracks.
pub fn track_modes(evals: &[Evaluation], mac_min: f64) -> Vec<Vec<Option<usize>>> {
    let mut tracks: Vec<Track> = Vec::new();
    let mut out = Vec::with_capacity(evals.len());
    let mut active: Vec<bool> = vec![true; tracks.len()];
    for e in evals {
        let mut pairs: Vec<(f64, usize, usize)> = Vec::new();
        // Only tracks continued at the previous step are candidates: a mode that left the band
        // (or lost its identity) starts a new track, and the work per step stays bounded.
        for (t, tr) in tracks
            .iter()
            .enumerate()
            .filter(|(t, _)| active.get(*t).copied().unwrap_or(false))
        {
            for (i, m) in e.modes.iter().enumerate() {
                let score = match (&tr.vector, &m.vector) {
                    (Some(a), Some(b)) if a.len() == b.len() => {
                        let s = mac(a, b);
                        if s < mac_min {
                            continue;
                        }
                        1.0 + s
                    }
                    _ => 1.0 / (1.0 + (m.lambda - tr.lambda).norm() / tr.lambda.norm()),
                };
                pairs.push((score, t, i));
            }
        }
        pairs.sort_by(|a, b| b.0.total_cmp(&a.0));
        let mut row = vec![None; tracks.len()];
        let mut used = vec![false; e.modes.len()];
        for (_, t, i) in pairs {
            if row[t].is_none() && !used[i] {
                row[t] = Some(i);
                used[i] = true;
            }
        }
        for (i, _) in e.modes.iter().enumerate().filter(|(i, _)| !used[*i]) {
            tracks.push(Track {
                vector: None,
                lambda: e.modes[i].lambda,
            });
            row.push(Some(i));
        }
        for (t, slot) in row.iter().enumerate() {
            if let Some(i) = slot {
                tracks[t].vector = e.modes[*i].vector.clone();
                tracks[t].lambda = e.modes[*i].lambda;
            }
        }
        active = row.iter().map(Option::is_some).collect();
        out.push(row);
    }
    out
}

/// A stability chart: min ζ and the number of unstable modes on a grid of two parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct StabilityMap {
    pub param1: String,
    pub values1: Vec<f64>,
    pub param2: String,
    pub values2: Vec<f64>,
    /// min_zeta\[i\]\[j\] at (values1\[i\], values2\[j\]).
    pub min_zeta: Vec<Vec<f64>>,
    pub unstable_count: Vec<Vec<usize>>,
}

impl StabilityMap {
    /// Long-format CSV: `param1,param2,min_effective_damping_ratio,unstable_count`.
    pub fn to_csv(&self) -> String {
        let mut s = format!(
            "{},{},min_effective_damping_ratio,unstable_count\n",
            self.param1, self.param2
        );
        for (i, a) in self.values1.iter().enumerate() {
            for (j, b) in self.values2.iter().enumerate() {
                let _ = writeln!(s, "{a},{b},{},{}", self.min_zeta[i][j], self.unstable_count[i][j]);
            }
        }
        s
    }
}

/// Evaluates the grid `axis1 × axis2` with the other parameters at `base`.
pub fn stability_map(
    model: &dyn StabilityModel,
    base: &Point,
    axis1: &Axis,
    axis2: &Axis,
    opts: &SweepOptions,
) -> Result<StabilityMap, ModelEvalError> {
    let (v1, v2) = (axis1.values(), axis2.values());
    let points: Vec<_> = v1
        .iter()
        .flat_map(|a| {
            v2.iter()
                .map(move |b| with_value(&with_value(base, &axis1.name, *a), &axis2.name, *b))
        })
        .collect();
    let what = format!("map {} × {}", axis1.name, axis2.name);
    let evals = evaluate_all(model, &points, &what, opts.progress, Detail::Spectrum)?;
    let rows = |f: &dyn Fn(&Evaluation) -> f64| -> Vec<Vec<f64>> {
        evals
            .chunks(v2.len())
            .map(|c| c.iter().map(f).collect())
            .collect()
    };
    let min_zeta = rows(&|e| e.min_zeta());
    let unstable_count = evals
        .chunks(v2.len())
        .map(|c| c.iter().map(Evaluation::unstable_count).collect())
        .collect();
    Ok(StabilityMap {
        param1: axis1.name.clone(),
        values1: v1,
        param2: axis2.name.clone(),
        values2: v2,
        min_zeta,
        unstable_count,
    })
}
