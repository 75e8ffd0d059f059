//! Planning of the spectrum slices: inertia counts at trial shifts, the cuts of the interval
//! into lanes and slices, and the bracket of the lowest modes. Every cut is a factorization of
//! $K - \sigma M$ whose negative pivots count the eigenvalues below σ (Sylvester's law of
//! inertia), so each slice knows exactly how many modes it holds.

use super::slicing::{ModalStats, RealModeOptions};
use super::{Csc, ModalError, ShiftPencil, ShiftedFactor};
use std::collections::VecDeque;
use std::f64::consts::PI;
use std::time::Instant;

/// A slice $[a, b)$ of ω² (rad²/s²) with the inertia counts at both ends.
#[derive(Clone, Copy)]
pub(super) struct Slice {
    pub(super) a: f64,
    pub(super) na: usize,
    pub(super) b: f64,
    pub(super) nb: usize,
}

/// The matrices, options and work counters shared by the planning and the slice solves.
pub(super) struct Ctx<'a, 'p> {
    pub(super) k: &'a Csc,
    pub(super) m: &'a Csc,
    pub(super) pencil: &'a ShiftPencil,
    pub(super) opts: &'a RealModeOptions<'p>,
    pub(super) stats: ModalStats,
    pub(super) floor: f64,
}

impl Ctx<'_, '_> {
    pub(super) fn factor(&mut self, sigma: f64) -> Result<ShiftedFactor<'_>, ModalError> {
        let t0 = Instant::now();
        let f = ShiftedFactor::new(self.pencil, sigma)?;
        self.stats.factorizations += 1;
        self.stats.t_factor += t0.elapsed().as_secs_f64();
        Ok(f)
    }
    pub(super) fn inertia(&mut self, sigma: f64) -> Result<(f64, usize), ModalError> {
        let f = self.factor(sigma)?;
        Ok((f.sigma(), f.negative_pivots()))
    }
    pub(super) fn say(&self, msg: &str) {
        if let Some(p) = self.opts.progress {
            p(msg);
        }
    }
}

/// Cuts $[a, b)$ into at most `lanes` contiguous intervals of about equal mode counts, each then
/// sliced and solved on its own thread. Each cut is interpolated linearly in frequency from
/// the counts and refined twice with inertia counts; a cut is kept out of tight clusters as in
/// [`initial_slices`].
pub(super) fn lane_intervals(
    cx: &mut Ctx<'_, '_>,
    whole: Slice,
    lanes: usize,
) -> Result<Vec<Slice>, ModalError> {
    let total = whole.nb.saturating_sub(whole.na);
    let lanes = lanes.clamp(1, (total / cx.opts.slice_target.max(1)).max(1));
    let mut out = Vec::with_capacity(lanes);
    let mut rest = whole;
    for k in 1..lanes {
        let want = rest.na.max(whole.na + total * k / lanes);
        let (mut lo, mut hi) = ((rest.a, rest.na), (rest.b, rest.nb));
        let mut cut = None;
        for _ in 0..3 {
            let x = interpolate(lo, hi, want);
            if !(x > lo.0 && x < hi.0) {
                break;
            }
            let (x, nx) = cx.inertia(x)?;
            cut = Some((x, nx));
            if nx < want {
                lo = (x, nx);
            } else {
                hi = (x, nx);
            }
        }
        let Some((x, nx)) = cut else { break };
        let (x, nx) = away_from_cluster(cx, &rest, x, nx)?;
        if !(x > rest.a && x < rest.b) || nx <= rest.na || nx >= rest.nb {
            continue;
        }
        let (lower, upper) = halves(&rest, x, nx);
        out.push(lower);
        rest = upper;
    }
    out.push(rest);
    Ok(out)
}

/// The shift at which the count, interpolated linearly in frequency between `lo` and `hi`
/// ((shift, count) pairs), reaches `want`.
fn interpolate(lo: (f64, usize), hi: (f64, usize), want: usize) -> f64 {
    let (fa, fb) = (lo.0.max(0.0).sqrt(), hi.0.sqrt());
    let span = hi.1.saturating_sub(lo.1).max(1) as f64;
    let t = (want.saturating_sub(lo.1) as f64 / span).clamp(0.0, 1.0);
    let f = fa + (fb - fa) * t;
    if lo.0 < 0.0 && f * f <= 0.0 {
        midpoint(lo.0, hi.0)
    } else {
        f * f
    }
}

pub(super) fn hz(w2: f64) -> f64 {
    w2.signum() * w2.abs().sqrt() / (2.0 * PI)
}

/// Midpoint in frequency for positive intervals, in $\omega^2$ otherwise.
pub(super) fn midpoint(a: f64, b: f64) -> f64 {
    if a >= 0.0 {
        (0.5 * (a.sqrt() + b.sqrt())).powi(2)
    } else {
        0.5 * (a + b)
    }
}

/// `s` cut at `x` (with `nx` eigenvalues below it): (lower, upper).
pub(super) fn halves(s: &Slice, x: f64, nx: usize) -> (Slice, Slice) {
    (
        Slice {
            a: s.a,
            na: s.na,
            b: x,
            nb: nx,
        },
        Slice {
            a: x,
            na: nx,
            b: s.b,
            nb: s.nb,
        },
    )
}

/// Largest ratio $b / \max(|a|, \omega_f^2)$ of a slice's ends (ω², so a factor 3 in frequency).
const MAX_SLICE_RATIO: f64 = 9.0;

/// Cuts $[a, b)$ into slices of at most `slice_target` modes by bisection on inertia counts.
///
/// Each cut is placed where the count, interpolated linearly in frequency between the
/// slice ends, splits the slice into whole multiples of the target; the factorization
/// there gives the exact count. A cut that lands in a tight cluster (a narrow window
/// around it, one extra inertia, holds more than a quarter of the target) is moved
/// to the sparse side of the window, so that no slice boundary splits a cluster.
pub(super) fn initial_slices(cx: &mut Ctx<'_, '_>, s: Slice) -> Result<VecDeque<Slice>, ModalError> {
    let target = cx.opts.slice_target;
    let mut todo = vec![s];
    let mut out: Vec<Slice> = Vec::new();
    while let Some(s) = todo.pop() {
        let c = s.nb.saturating_sub(s.na);
        if c > 1 && s.b > MAX_SLICE_RATIO * s.a.abs().max(cx.floor) {
            // A slice spanning a wide range of ω² puts the modes at its low end in a tight
            // cluster of θ = 1/(ω² − σ) around the shift's far side, where Lanczos resolves them
            // slowly: cut it at the geometric mean first, whatever its count.
            let (x, nx) = cx.inertia((s.a.abs().max(cx.floor) * s.b).sqrt())?;
            if x > s.a && x < s.b {
                let (lower, upper) = halves(&s, x, nx);
                todo.push(upper);
                todo.push(lower);
                continue;
            }
        }
        if c <= target || c <= 1 {
            out.push(s);
            continue;
        }
        let pieces = c.div_ceil(target);
        let want = s.na + c * (pieces / 2) / pieces;
        let (fa, fb) = (s.a.max(0.0).sqrt(), s.b.sqrt());
        let t = (want - s.na) as f64 / c as f64;
        let f = fa + (fb - fa) * t;
        let mut x = if s.a < 0.0 && f * f <= 0.0 {
            midpoint(s.a, s.b)
        } else {
            f * f
        };
        if !(x > s.a && x < s.b) {
            x = midpoint(s.a, s.b);
        }
        let (x, nx) = cx.inertia(x)?;
        let (mut x, mut nx) = if c > 8 {
            away_from_cluster(cx, &s, x, nx)?
        } else {
            (x, nx)
        };
        if !(x > s.a && x < s.b) || nx <= s.na || nx >= s.nb {
            // No progress from the interpolated cut: fall back to plain bisection.
            let (m, nm) = cx.inertia(midpoint(s.a, s.b))?;
            if !(m > s.a && m < s.b) {
                out.push(s);
                continue;
            }
            (x, nx) = (m, nm);
        }
        let (lower, upper) = halves(&s, x, nx);
        todo.push(upper);
        todo.push(lower);
    }
    out.sort_by(|x, y| x.a.total_cmp(&y.a));
    Ok(out.into())
}

/// Cluster check of a cut at `x` (with `nx` eigenvalues below it) inside `s`: if the window of
/// ±0.25 % in frequency above it holds more than a quarter of the slice target, the cut moves
/// to whichever side of the window has fewer modes near it.
fn away_from_cluster(cx: &mut Ctx<'_, '_>, s: &Slice, x: f64, nx: usize) -> Result<(f64, usize), ModalError> {
    if x <= 0.0 {
        return Ok((x, nx));
    }
    let d = 1.0025f64.powi(2);
    let (y, ny) = cx.inertia((x * d).min(0.5 * (x + s.b)))?;
    if ny.saturating_sub(nx) <= cx.opts.slice_target / 4 {
        return Ok((x, nx));
    }
    let (z, nz) = cx.inertia((x / d).max(0.5 * (x + s.a)))?;
    Ok(if nx.saturating_sub(nz) < ny.saturating_sub(nx) {
        (z, nz)
    } else {
        (y, ny)
    })
}

/// Finds hi with at least `want` eigenvalues in $[lo, hi)$, then tightens it.
pub(super) fn bracket(
    cx: &mut Ctx<'_, '_>,
    lo: f64,
    n_lo: usize,
    want: usize,
) -> Result<(f64, usize), ModalError> {
    let n = cx.k.nrows();
    if want > n - n_lo.min(n) {
        return Err(ModalError::Bracket {
            wanted: want,
            reached: lo,
            found: n - n_lo.min(n),
        });
    }
    let frac = (want as f64 / n as f64).min(1.0);
    let mut hi = (cx.pencil.scale() * frac * frac)
        .max(lo.abs() * 4.0)
        .max(f64::MIN_POSITIVE);
    let mut below = (lo, n_lo);
    for _ in 0..200 {
        let (x, nx) = cx.inertia(hi)?;
        if nx - n_lo >= want {
            let mut upper = (x, nx);
            let slack = (want / 5).max(cx.opts.block_size);
            for _ in 0..8 {
                if upper.1 - n_lo <= want + slack {
                    break;
                }
                let mid = if below.0 > 0.0 {
                    (below.0 * upper.0).sqrt()
                } else {
                    0.5 * (below.0 + upper.0)
                };
                let (y, ny) = cx.inertia(mid)?;
                if ny - n_lo >= want {
                    upper = (y, ny);
                } else {
                    below = (y, ny);
                }
            }
            return Ok(upper);
        }
        below = (x, nx);
        hi = x.abs().max(f64::MIN_POSITIVE) * 4.0;
    }
    Err(ModalError::Bracket {
        wanted: want,
        reached: hi,
        found: below.1 - n_lo,
    })
}
