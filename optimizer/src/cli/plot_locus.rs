//! Plots of how modes and designs move: the complex-plane root locus of the tracked modes of a
//! sweep (Re λ against the frequency, one curve per mode, ending in a dot at the last step) and
//! the objective history of an optimization. SVG or PNG by the file extension.

use plotters::prelude::*;
use std::f64::consts::PI;
use std::path::Path;
use wheelrail::sweep::Sweep;

use super::plots::{err, with_backend, PlotResult};

/// Most tracked modes drawn in a root locus (the least damped over the sweep).
const LOCUS_MODES: usize = 12;

/// λ of track `k` at each step, as (Re λ in 1/s, |Im λ| / 2π in Hz): Re λ = −ζ π f.
fn locus(s: &Sweep, k: usize) -> Vec<(f64, f64)> {
    s.rows
        .iter()
        .filter_map(|r| r.modes.get(k).copied().flatten())
        .filter(|(z, f)| z.is_finite() && f.is_finite())
        .map(|(z, f)| (-z * PI * f, f))
        .collect()
}

/// The tracks drawn: the `LOCUS_MODES` whose smallest ζ over the sweep is lowest.
fn least_damped_tracks(s: &Sweep) -> Vec<usize> {
    let mut ranked: Vec<(f64, usize)> = (0..s.track_labels.len())
        .map(|k| {
            let z = s
                .rows
                .iter()
                .filter_map(|r| r.modes.get(k).copied().flatten().map(|m| m.0))
                .fold(f64::INFINITY, f64::min);
            (z, k)
        })
        .filter(|(z, _)| z.is_finite())
        .collect();
    ranked.sort_by(|a, b| a.0.total_cmp(&b.0));
    ranked.into_iter().take(LOCUS_MODES).map(|(_, k)| k).collect()
}

fn draw_locus<DB: DrawingBackend>(area: DrawingArea<DB, plotters::coord::Shift>, s: &Sweep) -> PlotResult {
    area.fill(&WHITE).map_err(err)?;
    let tracks = least_damped_tracks(s);
    let pts: Vec<(f64, f64)> = tracks.iter().flat_map(|&k| locus(s, k)).collect();
    if pts.is_empty() {
        return Err("plot: no mode in the band at any step".into());
    }
    let (mut x0, mut x1) = pts
        .iter()
        .fold((0.0f64, 0.0f64), |(a, b), p| (a.min(p.0), b.max(p.0)));
    let pad = 0.05 * (x1 - x0).max(1e-3);
    (x0, x1) = (x0 - pad, x1 + pad);
    let (y0, y1) = pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
        (a.min(p.1), b.max(p.1))
    });
    let ypad = 0.05 * (y1 - y0).max(1.0);
    let (first, last) = (
        s.rows.first().map_or(0.0, |r| r.value),
        s.rows.last().map_or(0.0, |r| r.value),
    );
    let mut chart = ChartBuilder::on(&area)
        .caption(
            format!(
                "root locus: {} from {first:.4e} to {last:.4e} (dot: end)",
                s.param
            ),
            ("sans-serif", 20),
        )
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(x0..x1, (y0 - ypad)..(y1 + ypad))
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("Re λ (1/s): > 0 unstable")
        .y_desc("frequency |Im λ| / 2π (Hz)")
        .draw()
        .map_err(err)?;
    chart
        .draw_series(LineSeries::new(
            [(0.0, y0 - ypad), (0.0, y1 + ypad)],
            BLACK.stroke_width(1),
        ))
        .map_err(err)?;
    for (i, &k) in tracks.iter().enumerate() {
        let curve = locus(s, k);
        let colour = Palette99::pick(i).to_rgba();
        let end = *curve.last().expect("tracks have points");
        chart
            .draw_series(LineSeries::new(curve, colour.stroke_width(2)))
            .map_err(err)?
            .label(s.track_labels[k].clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
        chart
            .draw_series(std::iter::once(Circle::new(end, 4, colour.filled())))
            .map_err(err)?;
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(err)?;
    area.present().map_err(err)
}

fn draw_history<DB: DrawingBackend>(
    area: DrawingArea<DB, plotters::coord::Shift>,
    history: &[f64],
    what: &str,
) -> PlotResult {
    area.fill(&WHITE).map_err(err)?;
    if history.is_empty() {
        return Err("plot: the optimization has no history".into());
    }
    let (lo, hi) = history
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let pad = 0.05 * (hi - lo).abs().max(1e-12 * hi.abs().max(1.0));
    let mut chart = ChartBuilder::on(&area)
        .caption("optimization history", ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(80)
        .build_cartesian_2d(0.0..(history.len().max(2) - 1) as f64, (lo - pad)..(hi + pad))
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc("iteration")
        .y_desc(what)
        .draw()
        .map_err(err)?;
    let pts: Vec<(f64, f64)> = history.iter().enumerate().map(|(i, &v)| (i as f64, v)).collect();
    chart
        .draw_series(LineSeries::new(pts.clone(), BLUE.stroke_width(2)))
        .map_err(err)?;
    chart
        .draw_series(pts.into_iter().map(|p| Circle::new(p, 3, BLUE.filled())))
        .map_err(err)?;
    area.present().map_err(err)
}

/// Root locus of the least damped tracked modes of a sweep.
pub fn root_locus_chart(path: &Path, s: &Sweep) -> PlotResult {
    with_backend(path, |a| draw_locus(a, s), |a| draw_locus(a, s))
}

/// Objective against iteration (`what` names the objective on the axis).
pub fn history_chart(path: &Path, history: &[f64], what: &str) -> PlotResult {
    with_backend(
        path,
        |a| draw_history(a, history, what),
        |a| draw_history(a, history, what),
    )
}
