//! Stability threshold of one parameter: the value at which a mode in the band first becomes
//! unstable, i.e. where $h(p) = \max_k \operatorname{Re}\lambda_k(p)$ crosses zero from below,
//! scanning from `from` towards `to`.
//!
//! Method: a coarse scan (its points evaluated in parallel, one chunk per round of threads)
//! brackets the first sign change; safeguarded Newton steps on
//! $d\operatorname{Re}\lambda/dp$ of the most unstable mode refine it, falling back to an Illinois
//! secant step or bisection whenever Newton leaves the bracket, has no derivative (flagged near a
//! coalescence) or the bracket fails to halve. Stops when the Newton step or the bracket is below
//! `rel_tol·|p|`.

use crate::model::{with_value, Evaluation, ModelEvalError, Point, StabilityModel};
use rayon::prelude::*;
use serde::Serialize;

/// Settings of [`find_threshold`].
#[derive(Debug, Clone, PartialEq)]
pub struct ThresholdOptions {
    /// Points of the coarse scan, ends included (≥ 2). Default 16.
    pub scan_steps: usize,
    /// Scan in log spacing (both ends must be > 0). Default false.
    pub log: bool,
    /// Relative tolerance on the threshold. Default 1e-6.
    pub rel_tol: f64,
    /// Refinement iterations at most. Default 60.
    pub max_iter: usize,
}

impl Default for ThresholdOptions {
    fn default() -> Self {
        ThresholdOptions {
            scan_steps: 16,
            log: false,
            rel_tol: 1e-6,
            max_iter: 60,
        }
    }
}

/// Number of unstable modes just below and just above the threshold (in parameter value).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct SideCounts {
    pub below: usize,
    pub above: usize,
}

/// A stability threshold, serializable to the `threshold` JSON.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Threshold {
    pub param: String,
    pub threshold: f64,
    /// Frequency (Hz) and label of the mode that crosses.
    pub frequency_hz: f64,
    pub label: String,
    pub unstable_count: SideCounts,
    /// Model evaluations spent.
    pub evaluations: usize,
}

/// Why no threshold was found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ThresholdError {
    #[error(transparent)]
    Model(#[from] ModelEvalError),
    #[error("invalid range for `{param}`: from = {from}, to = {to} ({reason})")]
    InvalidRange {
        param: String,
        from: f64,
        to: f64,
        reason: &'static str,
    },
    #[error("no mode becomes unstable for `{param}` from {from} to {to} (unstable modes: {unstable_at_from} at from, {unstable_at_to} at to)")]
    NoCrossing {
        param: String,
        from: f64,
        to: f64,
        unstable_at_from: usize,
        unstable_at_to: usize,
    },
}

#[derive(Clone)]
struct Sample {
    p: f64,
    h: f64,
    dh: Option<f64>,
    eval: Evaluation,
}

fn sample(
    model: &dyn StabilityModel,
    base: &Point,
    param: &str,
    p: f64,
    grad: bool,
) -> Result<Sample, ModelEvalError> {
    let point = with_value(base, param, p);
    let eval = if grad {
        model.evaluate(&point, &[param.to_string()])?
    } else {
        model.evaluate_spectrum(&point)?
    };
    let worst = eval.most_unstable();
    let h = eval.stability_margin();
    let dh = worst
        .and_then(|k| eval.modes[k].growth_gradient())
        .and_then(|g| g.first().copied())
        .filter(|d| d.is_finite());
    Ok(Sample { p, h, dh, eval })
}

/// Points of a scan from `from` to `to` (ends included), linear or log spaced.
pub fn scan_points(from: f64, to: f64, steps: usize, log: bool) -> Vec<f64> {
    let n = steps.max(2);
    (0..n)
        .map(|i| {
            let s = i as f64 / (n - 1) as f64;
            if log {
                (from.ln() + s * (to.ln() - from.ln())).exp()
            } else {
                from + s * (to - from)
            }
        })
        .collect()
}

/// Finds where a mode first becomes unstable when `param` goes from `from` to `to` (either
/// direction), the other parameters at `base`.
pub fn find_threshold(
    model: &dyn StabilityModel,
    base: &Point,
    param: &str,
    from: f64,
    to: f64,
    opts: &ThresholdOptions,
) -> Result<Threshold, ThresholdError> {
    let invalid = |reason| ThresholdError::InvalidRange {
        param: param.into(),
        from,
        to,
        reason,
    };
    if !(from.is_finite() && to.is_finite()) || from == to {
        return Err(invalid("ends must be finite and distinct"));
    }
    if opts.log && (from <= 0.0 || to <= 0.0) {
        return Err(invalid("log scan needs positive ends"));
    }
    let start = model.evaluations();
    let scan = scan_points(from, to, opts.scan_steps, opts.log);
    // One track: its contact base (where the model has them) comes with the first point.
    model.plan_points(
        &scan
            .iter()
            .map(|&p| with_value(base, param, p))
            .collect::<Vec<_>>(),
    );
    let mut prev = sample(model, base, param, from, false)?;
    let unstable_at_from = prev.eval.unstable_count();
    let mut bracket = None;
    // The scan runs in chunks of one point per thread, in order, and stops after the chunk
    // that holds the first sign change.
    let points: Vec<f64> = scan.into_iter().skip(1).collect();
    'scan: for chunk in points.chunks(rayon::current_num_threads().max(1)) {
        let samples: Vec<Sample> = chunk
            .par_iter()
            .map(|&p| sample(model, base, param, p, false))
            .collect::<Result<_, _>>()?;
        for s in samples {
            if prev.h <= 0.0 && s.h > 0.0 {
                bracket = Some((prev.clone(), s));
                break 'scan;
            }
            prev = s;
        }
    }
    let Some((stable, unstable)) = bracket else {
        return Err(ThresholdError::NoCrossing {
            param: param.into(),
            from,
            to,
            unstable_at_from,
            unstable_at_to: prev.eval.unstable_count(),
        });
    };
    let (stable, unstable) = refine(model, base, param, stable, unstable, opts)?;
    let (p_star, crossing) = unstable;
    let mode = crossing.eval.most_unstable().map(|k| &crossing.eval.modes[k]);
    let (below, above) = if stable.p < crossing.p {
        (stable.eval.unstable_count(), crossing.eval.unstable_count())
    } else {
        (crossing.eval.unstable_count(), stable.eval.unstable_count())
    };
    Ok(Threshold {
        param: param.into(),
        threshold: p_star,
        frequency_hz: mode.map_or(f64::NAN, |m| m.frequency_hz()),
        label: mode.map_or_else(String::new, |m| m.label.clone()),
        unstable_count: SideCounts { below, above },
        evaluations: model.evaluations() - start,
    })
}

/// Shrinks the bracket (stable `a`, unstable `b`); returns the final stable end and
/// (threshold estimate, the unstable sample nearest to it).
fn refine(
    model: &dyn StabilityModel,
    base: &Point,
    param: &str,
    mut a: Sample,
    mut b: Sample,
    opts: &ThresholdOptions,
) -> Result<(Sample, (f64, Sample)), ModelEvalError> {
    let scale = (a.p - b.p).abs();
    let tol = move |p: f64| opts.rel_tol * p.abs().max(1e-6 * scale);
    let (mut ha, mut hb) = (a.h, b.h);
    let mut last_side = 0i8;
    let mut width = (b.p - a.p).abs();
    // The iterate that drives Newton: start from the unstable end with a derivative.
    let mut current = sample(model, base, param, b.p, true)?;
    if current.h > 0.0 {
        // The scan's sample holds eigenvalues only; the crossing mode's label needs this one.
        b = current.clone();
    }
    for _ in 0..opts.max_iter {
        let (lo, hi) = (a.p.min(b.p), a.p.max(b.p));
        let newton = current
            .dh
            .filter(|d| *d != 0.0)
            .map(|d| current.p - current.h / d)
            .filter(|p| *p > lo && *p < hi);
        if let Some(p) = newton {
            if (p - current.p).abs() <= tol(p) {
                let end = if current.h > 0.0 { current } else { b };
                return Ok((a, (p, end)));
            }
        }
        let p = newton.unwrap_or_else(|| {
            let secant = a.p - ha * (b.p - a.p) / (hb - ha);
            if secant > lo && secant < hi && (hi - lo) < 0.75 * width {
                secant
            } else {
                0.5 * (a.p + b.p)
            }
        });
        width = hi - lo;
        current = sample(model, base, param, p, true)?;
        if current.h > 0.0 {
            b = current.clone();
            hb = current.h;
            if last_side == 1 {
                ha *= 0.5;
            }
            last_side = 1;
        } else {
            a = current.clone();
            ha = current.h;
            if last_side == -1 {
                hb *= 0.5;
            }
            last_side = -1;
        }
        if (b.p - a.p).abs() <= tol(b.p) {
            break;
        }
    }
    let p = 0.5 * (a.p + b.p);
    Ok((a, (p, b)))
}
