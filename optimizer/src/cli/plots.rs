//! Plots with plotters, SVG or PNG by the file extension: sweeps (ζ of each tracked mode against
//! the parameter) and two-parameter stability charts (min ζ colour map, ζ = 0 marked).

use plotters::prelude::*;
use std::path::Path;
use wheelrail::sweep::{StabilityMap, Sweep};

pub(super) type PlotResult = Result<(), String>;

pub(super) fn err(e: impl std::fmt::Display) -> String {
    format!("plot: {e}")
}

pub(super) fn with_backend(
    path: &Path,
    draw: impl Fn(DrawingArea<SVGBackend, plotters::coord::Shift>) -> PlotResult,
    draw_png: impl Fn(DrawingArea<BitMapBackend, plotters::coord::Shift>) -> PlotResult,
) -> PlotResult {
    if let Some(dir) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| format!("plot: cannot create {}: {e}", dir.display()))?;
    }
    match path.extension().and_then(|e| e.to_str()) {
        Some("svg") => draw(SVGBackend::new(path, (900, 600)).into_drawing_area()),
        Some("png") => draw_png(BitMapBackend::new(path, (900, 600)).into_drawing_area()),
        _ => Err(format!("plot file {}: use a .svg or .png name", path.display())),
    }
}

fn draw_sweep<DB: DrawingBackend>(
    area: DrawingArea<DB, plotters::coord::Shift>,
    s: &Sweep,
    log: bool,
) -> PlotResult {
    area.fill(&WHITE).map_err(err)?;
    let xs: Vec<f64> = s.rows.iter().map(|r| r.value).collect();
    let (x0, x1) = (
        xs.iter().cloned().fold(f64::INFINITY, f64::min),
        xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
    );
    let drawn = drawn_tracks(s);
    let zetas: Vec<f64> = drawn
        .iter()
        .flat_map(|&k| {
            s.rows
                .iter()
                .filter_map(move |r| r.modes.get(k).copied().flatten())
        })
        .map(|m| m.0)
        .filter(|z| z.is_finite())
        .collect();
    let lo = zetas.iter().cloned().fold(0.0, f64::min);
    let top = zetas.iter().cloned().fold(0.0, f64::max);
    // Unstable tracks: ζ from the lowest to a little above zero; stable ones: their whole range.
    let hi = if lo < 0.0 {
        top.min(lo.abs() * 4.0 + 1e-3)
    } else {
        1.05 * top + 1e-12
    };
    let tx = |x: f64| if log { x.log10() } else { x };
    let mut chart = ChartBuilder::on(&area)
        .caption(
            format!("effective damping ratio against {}", s.param),
            ("sans-serif", 22),
        )
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(tx(x0)..tx(x1), lo..hi)
        .map_err(err)?;
    let xdesc = if log {
        format!("log10 {}", s.param)
    } else {
        s.param.clone()
    };
    chart
        .configure_mesh()
        .x_desc(xdesc)
        .y_desc("ζ = -2 Re λ / |Im λ|")
        .draw()
        .map_err(err)?;
    chart
        .draw_series(LineSeries::new(
            [(tx(x0), 0.0), (tx(x1), 0.0)],
            BLACK.stroke_width(1),
        ))
        .map_err(err)?;
    for k in 0..s.track_labels.len() {
        let pts: Vec<(f64, f64)> = s
            .rows
            .iter()
            .filter_map(|r| r.modes.get(k).copied().flatten().map(|m| (tx(r.value), m.0)))
            .filter(|p| p.1 <= hi)
            .collect();
        if !drawn.contains(&k) {
            continue;
        }
        let colour = Palette99::pick(k).to_rgba();
        chart
            .draw_series(LineSeries::new(pts, colour.stroke_width(2)))
            .map_err(err)?
            .label(s.track_labels[k].clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .draw()
        .map_err(err)?;
    area.present().map_err(err)
}

/// Tracks that become unstable somewhere in the sweep; if none does, the `STABLE_TRACKS` least
/// damped ones (so that a stable sweep still shows how close it comes).
fn drawn_tracks(s: &Sweep) -> Vec<usize> {
    let min_zeta = |k: usize| {
        s.rows
            .iter()
            .filter_map(|r| r.modes.get(k).copied().flatten().map(|m| m.0))
            .fold(f64::INFINITY, f64::min)
    };
    let unstable: Vec<usize> = (0..s.track_labels.len())
        .filter(|&k| min_zeta(k) <= 0.0)
        .collect();
    if !unstable.is_empty() {
        return unstable;
    }
    let mut ranked: Vec<(f64, usize)> = (0..s.track_labels.len())
        .map(|k| (min_zeta(k), k))
        .filter(|(z, _)| z.is_finite())
        .collect();
    ranked.sort_by(|a, b| a.0.total_cmp(&b.0));
    ranked.into_iter().take(STABLE_TRACKS).map(|(_, k)| k).collect()
}

/// Tracks drawn when the whole sweep is stable.
const STABLE_TRACKS: usize = 8;

/// ζ of every tracked mode that is unstable somewhere in the sweep (or of the least damped ones
/// when none is), against the parameter.
pub fn sweep_chart(path: &Path, s: &Sweep, log: bool) -> PlotResult {
    with_backend(path, |a| draw_sweep(a, s, log), |a| draw_sweep(a, s, log))
}

fn draw_map<DB: DrawingBackend>(
    area: DrawingArea<DB, plotters::coord::Shift>,
    m: &StabilityMap,
) -> PlotResult {
    area.fill(&WHITE).map_err(err)?;
    let (n1, n2) = (m.values1.len(), m.values2.len());
    let mut chart = ChartBuilder::on(&area)
        .caption(
            format!("minimum ζ over {} × {}", m.param1, m.param2),
            ("sans-serif", 22),
        )
        .margin(15)
        .x_label_area_size(40)
        .y_label_area_size(70)
        .build_cartesian_2d(0..n1, 0..n2)
        .map_err(err)?;
    chart
        .configure_mesh()
        .x_desc(format!("{} (index)", m.param1))
        .y_desc(format!("{} (index)", m.param2))
        .draw()
        .map_err(err)?;
    let scale = m
        .min_zeta
        .iter()
        .flatten()
        .filter(|z| z.is_finite())
        .fold(1e-6f64, |a, z| a.max(z.abs()));
    chart
        .draw_series((0..n1).flat_map(|i| (0..n2).map(move |j| (i, j))).map(|(i, j)| {
            let z = m.min_zeta[i][j];
            let t = (z / scale).clamp(-1.0, 1.0);
            let colour = if t < 0.0 {
                RGBColor(255, (255.0 * (1.0 + t)) as u8, (255.0 * (1.0 + t)) as u8)
            } else {
                RGBColor((255.0 * (1.0 - t)) as u8, (255.0 * (1.0 - t)) as u8, 255)
            };
            Rectangle::new([(i, j), (i + 1, j + 1)], colour.filled())
        }))
        .map_err(err)?;
    area.present().map_err(err)
}

/// Colour map of min ζ: red unstable, blue stable.
pub fn stability_chart(path: &Path, m: &StabilityMap) -> PlotResult {
    with_backend(path, |a| draw_map(a, m), |a| draw_map(a, m))
}
