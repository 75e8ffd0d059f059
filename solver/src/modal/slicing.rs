//! Spectrum slicing: all modes with $\omega^2 \in [\sigma_{lo}, \omega_{max}^2)$ with a
//! Sturm-sequence certificate.
//!
//! The interval is cut into slices $[a, b)$; the inertia of $K - aM$ and $K - bM$
//! gives the exact number $\nu(b) - \nu(a)$ of eigenvalues in each. Slices holding more
//! than `slice_target` modes are bisected. Each slice runs the block Lanczos of
//! [`super::lanczos`] with its shift at the slice centre until exactly that many Ritz
//! pairs in the slice pass the residual test (restarting with the found pairs locked if
//! the basis fills up, splitting the slice if a restart makes no progress). The number
//! of modes returned therefore equals $\nu(\omega_{max}^2) - \nu(\sigma_{lo})$, the
//! Sturm count, which proves that no mode of the interval was missed.
//!
//! With `par` of degree $d > 1$ the interval is first cut into $d$ lanes of about equal
//! counts, each sliced and solved as a task of its own with sequential kernels (faer's parallel
//! sparse $LDL^\top$ was twice slower than its sequential one on 2 cores). The bottom lane runs
//! upwards, the top lane downwards, each deflating its previous slice's modes; a lane whose
//! queue is empty takes the next slice of the lane it faces (see [`super::lanes`]), and no
//! lane accepts a mode in a slice that another lane may solve, so every mode is found once.

use super::lanczos::{self, LanczosRun, SliceTask};
use super::lanes::{self, Assignment, Direction, LaneQueues};
use super::plan::{bracket, halves, hz, initial_slices, lane_intervals, midpoint, Ctx, Slice};
use super::{Csc, ModalError, ShiftPencil, ShiftedFactor};
use faer::{Mat, Par};
use std::f64::consts::PI;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// Options of [`real_modes`]. Shifts in rad²/s², frequencies in Hz.
pub struct RealModeOptions<'a> {
    /// Upper frequency limit (Hz): all modes with $f < f_{max}$.
    pub f_max_hz: Option<f64>,
    /// Number of lowest modes (alone, or as a cap below `f_max_hz`).
    pub count: Option<usize>,
    /// Lower end of the spectrum searched (rad²/s²); negative so that rigid-body modes
    /// ($\omega^2 \approx 0$) are included and $K - \sigma M$ is not singular. Default $-(2\pi\cdot 1\,\text{Hz})^2$.
    pub sigma_lo: f64,
    /// Relative residual tolerance (see [`super::lanczos`]). Default 1e-6: on the default mesh round-off in Kφ alone leaves ≈1.5e-8, and for a symmetric pencil the eigenvalue error is of the order of the squared residual.
    pub tol: f64,
    /// Lanczos block size. Default 8: against 24, all modes below 2400 Hz of the short track in
    /// 10.8 s instead of 19.3 s and of the default model in 571 s instead of 647 s (fewer solves
    /// and less orthogonalization for slightly more restarts).
    pub block_size: usize,
    /// Target number of modes per slice. Default 120.
    pub slice_target: usize,
    /// Parallelism of factorizations, solves and dense kernels. Default `Par::Seq`.
    pub par: Par,
    /// Progress callback, one message per slice.
    pub progress: Option<&'a (dyn Fn(&str) + Sync)>,
}

impl Default for RealModeOptions<'_> {
    fn default() -> Self {
        Self {
            f_max_hz: None,
            count: None,
            sigma_lo: -(2.0 * PI).powi(2),
            tol: 1e-6,
            block_size: 8,
            slice_target: 120,
            par: Par::Seq,
            progress: None,
        }
    }
}

/// Work counters and wall-clock times (s) of a [`real_modes`] call.
#[derive(Clone, Debug, Default)]
pub struct ModalStats {
    /// Numeric $LDL^\top$ factorizations.
    pub factorizations: usize,
    /// Right-hand-side columns solved.
    pub solves: usize,
    /// Lanczos block steps.
    pub blocks: usize,
    /// Slices processed with Lanczos.
    pub slices: usize,
    /// Lanczos restarts (with locking) beyond the first run of a slice.
    pub restarts: usize,
    /// Stored entries of $L$.
    pub nnz_l: usize,
    /// Symbolic analysis time.
    pub t_symbolic: f64,
    /// Numeric factorization time.
    pub t_factor: f64,
    /// Triangular solve time.
    pub t_solve: f64,
    /// Orthogonalization time.
    pub t_orth: f64,
    /// Rayleigh–Ritz and residual time.
    pub t_ritz: f64,
    /// Total time.
    pub t_total: f64,
}

impl ModalStats {
    /// Adds the counters and times of a lane (wall-clock times of parallel lanes add up as CPU
    /// time).
    fn add(&mut self, o: &ModalStats) {
        self.factorizations += o.factorizations;
        self.solves += o.solves;
        self.blocks += o.blocks;
        self.slices += o.slices;
        self.restarts += o.restarts;
        self.t_factor += o.t_factor;
        self.t_solve += o.t_solve;
        self.t_orth += o.t_orth;
        self.t_ritz += o.t_ritz;
    }
}

/// Real modes, sorted by $\omega^2$.
#[derive(Debug)]
pub struct RealModes {
    /// Eigenvalues $\omega^2$ (rad²/s²).
    pub omega2: Vec<f64>,
    /// Mode shapes, n × m, $M$-orthonormal ($\Phi^\top M \Phi = I$).
    pub vectors: Mat<f64>,
    /// True relative residuals of each pair.
    pub residuals: Vec<f64>,
    /// $\nu(\text{hi}) - \nu(\sigma_{lo})$: eigenvalues in the searched interval, all found.
    pub sturm_count: usize,
    /// Upper end of the certified interval (rad²/s²).
    pub sigma_hi: f64,
    /// Work counters and timings.
    pub stats: ModalStats,
}

impl RealModes {
    /// Frequencies $f = \operatorname{sign}(\omega^2)\sqrt{|\omega^2|}/2\pi$ (Hz); tiny negative
    /// $\omega^2$ of rigid-body modes give tiny negative frequencies.
    pub fn frequencies_hz(&self) -> Vec<f64> {
        self.omega2
            .iter()
            .map(|&w| w.signum() * w.abs().sqrt() / (2.0 * PI))
            .collect()
    }
}

fn validate(k: &Csc, m: &Csc, o: &RealModeOptions<'_>) -> Result<(), ModalError> {
    let bad = |name, value: String, allowed| Err(ModalError::InvalidOption { name, value, allowed });
    if k.nrows() != m.nrows() || k.ncols() != m.ncols() {
        return Err(ModalError::Dimension {
            what: "M vs K",
            expected: k.nrows(),
            got: m.nrows(),
        });
    }
    if o.f_max_hz.is_none() && o.count.is_none() {
        return bad("f_max_hz/count", "None".into(), "set at least one of them");
    }
    if let Some(f) = o.f_max_hz {
        if !(f.is_finite() && f > 0.0) {
            return bad("f_max_hz", format!("{f}"), "finite and > 0");
        }
    }
    if o.count == Some(0) {
        return bad("count", "0".into(), ">= 1");
    }
    if !o.sigma_lo.is_finite() {
        return bad(
            "sigma_lo",
            format!("{}", o.sigma_lo),
            "finite (negative recommended)",
        );
    }
    if !(o.tol > 0.0 && o.tol < 1e-2) {
        return bad("tol", format!("{}", o.tol), "in (0, 1e-2)");
    }
    if o.block_size == 0 {
        return bad("block_size", "0".into(), ">= 1");
    }
    if o.slice_target == 0 {
        return bad("slice_target", "0".into(), ">= 1");
    }
    Ok(())
}

/// All real modes with $\omega^2 \in [\sigma_{lo}, (2\pi f_{max})^2)$, or the lowest `count`
/// modes above $\sigma_{lo}$ (see [`RealModeOptions`]), certified by the Sturm count.
pub fn real_modes(k: &Csc, m: &Csc, opts: &RealModeOptions<'_>) -> Result<RealModes, ModalError> {
    let t_start = Instant::now();
    validate(k, m, opts)?;
    let t0 = Instant::now();
    // Sequential factorizations and solves: faer's parallel sparse LDLᵀ took twice as long on
    // the default model (0.60 s against 0.29 s per factorization, 19 ms against 7.9 ms per
    // right-hand side on 2 cores); the parallelism goes to the lanes instead.
    let pencil = ShiftPencil::new(k, m, Par::Seq)?;
    let mut cx = Ctx {
        k,
        m,
        pencil: &pencil,
        opts,
        stats: ModalStats {
            nnz_l: pencil.nnz_l(),
            ..Default::default()
        },
        floor: opts.sigma_lo.abs().max(1e-12 * pencil.scale()),
    };
    cx.stats.t_symbolic = t0.elapsed().as_secs_f64();
    let (lo, n_lo) = cx.inertia(opts.sigma_lo)?;
    let (hi, n_hi) = match (opts.f_max_hz, opts.count) {
        (Some(f), _) => cx.inertia((2.0 * PI * f).powi(2))?,
        (None, Some(c)) => bracket(&mut cx, lo, n_lo, c)?,
        _ => unreachable!("validated"),
    };
    if hi <= lo {
        return Err(ModalError::InvalidOption {
            name: "sigma_lo",
            value: format!("{lo}"),
            allowed: "below (2π f_max)²",
        });
    }
    let total = n_hi.saturating_sub(n_lo);
    let n = k.nrows();
    let whole = Slice {
        a: lo,
        na: n_lo,
        b: hi,
        nb: n_hi,
    };
    let lanes = lane_intervals(&mut cx, whole, opts.par.degree())?;
    let done = AtomicUsize::new(0);
    let lane_par = if lanes.len() > 1 { Par::Seq } else { opts.par };
    let floor = cx.floor;
    let queues = LaneQueues::new(lanes.len());
    let lane_count = lanes.len();
    let run_lane = |(index, interval): (usize, Slice)| {
        let mut lane = Ctx {
            k,
            m,
            pencil: &pencil,
            opts,
            stats: ModalStats::default(),
            floor,
        };
        // The first lane's store receives the other lanes' modes at the end: room for all. A
        // lane may take slices of its neighbour: room for half of the others' modes besides.
        let own = interval.nb.saturating_sub(interval.na);
        let capacity = if index == 0 {
            total
        } else {
            own + (total - own) / 2
        } + opts.block_size;
        let found = initial_slices(&mut lane, interval).and_then(|slices| {
            queues.publish(index, slices);
            solve_lane(
                &mut lane,
                (&queues, index, lanes::direction(index, lane_count)),
                capacity,
                lane_par,
                (&done, total, t_start),
            )
        });
        (found, lane.stats)
    };
    // The lanes are rayon tasks, not threads of their own: a lane's dense kernels may hand work
    // to the rayon pool, and when the caller is itself a rayon task (scenarios analysed in
    // parallel) a worker blocked in joining a lane thread cannot take that work. With two
    // scenarios on two workers that was a deadlock.
    let results: Vec<_> = if lanes.len() == 1 {
        lanes.into_iter().enumerate().map(run_lane).collect()
    } else {
        use rayon::prelude::*;
        lanes.into_par_iter().enumerate().map(run_lane).collect()
    };
    // Every found mode is stored once, in one n × m matrix: the first lane's, reserved for all.
    let mut results = results.into_iter();
    let (first, stats) = results.next().expect("at least one lane");
    cx.stats.add(&stats);
    let mut found = first?;
    for (lane_found, stats) in results {
        cx.stats.add(&stats);
        let lane_found = lane_found?;
        let m0 = found.phi.ncols();
        found.phi.resize_with(n, m0 + lane_found.omega2.len(), |i, j| {
            lane_found.phi[(i, j - m0)]
        });
        found.omega2.extend_from_slice(&lane_found.omega2);
        found.residual.extend_from_slice(&lane_found.residual);
    }
    // Sort in place by ω², modes outside [lo, hi) last, then drop those.
    let Found {
        mut phi,
        omega2: all_w2,
        residual: all_res,
    } = found;
    let mut perm: Vec<usize> = (0..all_w2.len()).collect();
    let inside = |w: f64| w >= lo && w < hi;
    perm.sort_by(|&x, &y| {
        inside(all_w2[y])
            .cmp(&inside(all_w2[x]))
            .then(all_w2[x].total_cmp(&all_w2[y]))
    });
    let kept = perm.iter().filter(|&&j| inside(all_w2[j])).count();
    if kept != total {
        return Err(ModalError::NotConverged {
            lo,
            hi,
            expected: total,
            found: kept,
        });
    }
    permute_columns(&mut phi, &perm);
    let mut omega2: Vec<f64> = perm.iter().map(|&j| all_w2[j]).collect();
    let mut keep = kept;
    if let Some(cnt) = opts.count {
        keep = keep.min(cnt);
    }
    omega2.truncate(keep);
    drop(all_res);
    phi.truncate(n, keep);
    let mut vectors = phi;
    let t0 = Instant::now();
    lanczos::triangular_m_orthonormalize(&mut vectors, m, opts.par);
    let (residuals, _) = lanczos::residuals(k, m, vectors.as_ref(), &omega2, cx.floor, opts.par);
    cx.stats.t_ritz += t0.elapsed().as_secs_f64();
    cx.stats.t_total = t_start.elapsed().as_secs_f64();
    Ok(RealModes {
        omega2,
        residuals,
        vectors,
        sturm_count: total,
        sigma_hi: hi,
        stats: cx.stats,
    })
}

/// Progress shared by the lanes: modes done so far, the total, the start time.
type LaneProgress<'a> = (&'a AtomicUsize, usize, Instant);

/// Solves the slices of lane `index`, in order (ascending or descending), then those it takes
/// from the lane it faces. Converged modes beyond a slice, in the lane's next slice, are kept
/// for it (see [`super::lanes`]). The store is reserved for `capacity` modes, so that it
/// grows in place.
fn solve_lane(
    cx: &mut Ctx<'_, '_>,
    (queues, index, direction): (&LaneQueues, usize, Direction),
    capacity: usize,
    par: Par,
    (done, total, t_start): LaneProgress<'_>,
) -> Result<Found, ModalError> {
    let n = cx.k.nrows();
    let mut found = Found {
        phi: Mat::with_capacity(n, capacity),
        omega2: Vec::with_capacity(capacity),
        residual: Vec::with_capacity(capacity),
    };
    found.phi.resize_with(n, 0, |_, _| 0.0);
    let mut workspace = lanczos::Workspace::default();
    while let Some(Assignment {
        slice: s,
        accept,
        stolen,
    }) = queues.next(index)
    {
        let c = s.nb.saturating_sub(s.na);
        if c == 0 {
            continue;
        }
        let mid = midpoint(s.a, s.b);
        match solve_slice(
            cx,
            &s,
            mid,
            c,
            (accept, direction),
            par,
            (&mut found, &mut workspace),
        )? {
            SliceResult::Done(c) => {
                let so_far = done.fetch_add(c, Ordering::Relaxed) + c;
                let st = &cx.stats;
                cx.say(&format!(
                    "slice {:.2}–{:.2} Hz: {} modes (total {}/{}){}; {:.1} s: factor {:.1} ({}), \
                     solve {:.1} ({} cols), orth {:.1}, ritz {:.1}, restarts {}",
                    hz(s.a),
                    hz(s.b),
                    c,
                    so_far,
                    total,
                    if stolen {
                        ", from the neighbouring lane"
                    } else {
                        ""
                    },
                    t_start.elapsed().as_secs_f64(),
                    st.t_factor,
                    st.factorizations,
                    st.t_solve,
                    st.solves,
                    st.t_orth,
                    st.t_ritz,
                    st.restarts
                ));
            }
            SliceResult::Split(mid, nm) if c > 1 => {
                let (lower, upper) = halves(&s, mid, nm);
                queues.push_split(index, lower, upper);
            }
            SliceResult::Split(..) => {
                return Err(ModalError::NotConverged {
                    lo: s.a,
                    hi: s.b,
                    expected: c,
                    found: 0,
                })
            }
        }
    }
    Ok(found)
}

/// Found modes: vectors (columns of `phi`), ω², residuals, in the order found.
struct Found {
    phi: Mat<f64>,
    omega2: Vec<f64>,
    residual: Vec<f64>,
}

/// Reorders columns in place so that new column t is old column `perm[t]` (one spare column).
fn permute_columns(a: &mut Mat<f64>, perm: &[usize]) {
    let n = a.nrows();
    let mut visited = vec![false; perm.len()];
    let mut tmp = vec![0.0; n];
    for start in 0..perm.len() {
        if visited[start] || perm[start] == start {
            visited[start] = true;
            continue;
        }
        for i in 0..n {
            tmp[i] = a[(i, start)];
        }
        let mut t = start;
        loop {
            visited[t] = true;
            let src = perm[t];
            if src == start {
                for i in 0..n {
                    a[(i, t)] = tmp[i];
                }
                break;
            }
            for i in 0..n {
                a[(i, t)] = a[(i, src)];
            }
            t = src;
        }
    }
}

enum SliceResult {
    /// The slice holds its inertia count of found modes.
    Done(usize),
    /// No progress: split at this (shift, inertia).
    Split(f64, usize),
}

/// Runs thick-restart Lanczos on one slice with its shift at `mid`. Modes already in
/// `found` count towards the slice and are deflated; converged modes up to one slice
/// width above it are added to `found` as well (they shorten the next slice).
fn solve_slice(
    cx: &mut Ctx<'_, '_>,
    s: &Slice,
    mid: f64,
    c: usize,
    ((accept_lo, accept_hi), direction): ((f64, f64), Direction),
    par: Par,
    (found, workspace): (&mut Found, &mut lanczos::Workspace),
) -> Result<SliceResult, ModalError> {
    let width = s.b - s.a;
    let count_in = |f: &Found| f.omega2.iter().filter(|&&w| w >= s.a && w < s.b).count();
    let n = cx.k.nrows();
    let mut have = count_in(found);
    if have >= c {
        return Ok(SliceResult::Done(have));
    }
    let t0 = Instant::now();
    let factor = ShiftedFactor::new(cx.pencil, mid)?;
    cx.stats.factorizations += 1;
    cx.stats.t_factor += t0.elapsed().as_secs_f64();
    cx.stats.slices += 1;
    let b = cx.opts.block_size;
    for attempt in 0..3 {
        let need = c - have;
        // The lane's slices are solved in order, so the modes near this one (the previous
        // slice's, and those it found in this one) form a tail of the store: deflate against
        // that tail (a view, no copy).
        let near = |w: f64| match direction {
            Direction::Up => w >= s.a - width,
            Direction::Down => w < s.b + width,
        };
        let first = found
            .omega2
            .iter()
            .position(|&w| near(w))
            .unwrap_or(found.omega2.len());
        let lock = found.phi.as_ref().subcols(first, found.omega2.len() - first);
        let (accept_lo, accept_hi) = match direction {
            Direction::Up => (s.a, (s.b + width).min(accept_hi)),
            Direction::Down => ((s.a - width).max(accept_lo), s.b),
        };
        let task = SliceTask {
            k: cx.k,
            m: cx.m,
            factor: &factor,
            lo: s.a,
            hi: s.b,
            need,
            accept_lo,
            accept_hi,
            locked: lock,
            tol: cx.opts.tol,
            floor: cx.floor,
            block: b,
            max_dim: (3 * need).max(need + 8 * b).min(n),
            seed: 0x5eed ^ (s.a.to_bits() >> 3) ^ ((attempt as u64) << 40),
            par,
        };
        let run: LanczosRun = lanczos::run(&task, workspace)?;
        cx.stats.solves += run.solves;
        cx.stats.blocks += run.blocks;
        cx.stats.t_solve += run.t_solve;
        cx.stats.t_orth += run.t_orth;
        cx.stats.t_ritz += run.t_ritz;
        cx.stats.restarts += run.restarts + usize::from(attempt > 0);
        let got = run.omega2.len();
        let m0 = found.phi.ncols();
        found
            .phi
            .resize_with(n, m0 + got, |i, j| run.vectors[(i, j - m0)]);
        found.omega2.extend_from_slice(&run.omega2);
        found.residual.extend_from_slice(&run.residuals);
        have = count_in(found);
        if have > c {
            return Err(ModalError::NotConverged {
                lo: s.a,
                hi: s.b,
                expected: c,
                found: have,
            });
        }
        if have == c {
            return Ok(SliceResult::Done(c));
        }
        if got == 0 || (run.stagnated && c > 1) {
            // A stagnating shift is not helped by a fresh start at the same shift: split.
            break;
        }
    }
    Ok(SliceResult::Split(factor.sigma(), factor.negative_pivots()))
}
