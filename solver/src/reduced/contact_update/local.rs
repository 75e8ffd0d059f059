//! Local expansions of the secular function about the base poles, so that evaluating it at a
//! root costs a few dozen terms instead of a sum over all 2N poles.
//!
//! About a pole λ_j, the poles other than its [`NEAR`] nearest (the far set F_j, at distance
//! ρ_j or more) add
//!
//! $\sum_{i \in F_j} \frac{P_i}{s - \lambda_i} = \sum_{m \ge 0} (\lambda_j - s)^m\, T_m(j)$,
//! $T_m(j) = \sum_{i \in F_j} \frac{P_i}{(\lambda_j - \lambda_i)^{m+1}}$,
//!
//! which converges for |s − λ_j| < ρ_j; after [`ORDER`] terms the remainder is below
//! $S_j\, r^{M}/(1 - r)$, r = |s − λ_j|/ρ_j, $S_j = \sum_{F_j}|P_i|/|\lambda_j - \lambda_i|$, the
//! size that also bounds the rounding of the direct sum. A point whose r passes [`TAIL`] takes
//! its near poles' terms directly and the series for the rest; any other point takes the full
//! sums ([`super::resolvent`]). The products $P_i = a_i b_i^T$ are linear in the change,
//! $b_i = \delta_k\,g\bar y_i - \delta_f\,h\bar y_i$, so the moments of the two parts are
//! computed once per base and combined per update.
//!
//! The moments are matrix products, like the sums of a sweep: for each order, the coefficient
//! matrix of the anchors against the conjugate pairs of poles times the pairs' products
//! ([`super::resolvent`] explains the pairing). Only the anchors with Im λ ≥ 0 are expanded; a
//! pole in the lower half-plane takes the conjugate of its partner's expansion.

use faer::linalg::matmul::matmul;
use faer::{c64, Accum, Mat, Par};

/// Poles besides the anchor whose terms are summed directly.
const NEAR: usize = 16;
/// Terms of each expansion.
const ORDER: usize = 16;
/// Largest remainder accepted, relative to $S_j$.
const TAIL: f64 = 1e-14;
/// Anchors expanded per block of the matrix products (bounds the working memory).
const BLOCK: usize = 128;

/// The expansions about every pole of one base, for both parts of the change.
#[derive(Clone, Debug)]
pub struct LocalExpansions {
    /// Slot of each pole's expansion, and whether the pole takes its conjugate (the pole is its
    /// slot anchor's partner).
    slot_of: Vec<(usize, bool)>,
    /// Per slot: the anchor pole and its partner (if it has one).
    pairs: Vec<(usize, Option<usize>)>,
    /// Per slot: the near poles of the anchor (the anchor included) …
    near: Vec<Vec<usize>>,
    /// … and the distance from the anchor to the nearest far pole (rad/s).
    far: Vec<f64>,
    /// Moments $T_m$ of the parts $g\bar y$ and $h\bar y$: per slot, ORDER rows of c² entries.
    moments_g: Vec<c64>,
    moments_h: Vec<c64>,
    nc: usize,
}

impl LocalExpansions {
    /// The expansions of the base with poles `lambda`, conjugate partners `partner` and contact
    /// components `a`, `yg`, `yh` (2N × c each; see [`super::ContactBase`]).
    pub fn new(lambda: &[c64], partner: &[usize], a: &Mat<c64>, yg: &Mat<c64>, yh: &Mat<c64>) -> Self {
        let np = lambda.len();
        let nc = a.ncols();
        let width = nc * nc;
        let mut slot_of = vec![(usize::MAX, false); np];
        let mut pairs = Vec::new();
        for i in 0..np {
            if partner[i] >= i {
                slot_of[i] = (pairs.len(), false);
                let p = (partner[i] != i).then_some(partner[i]);
                if let Some(p) = p {
                    slot_of[p] = (pairs.len(), true);
                }
                pairs.push((i, p));
            }
        }
        let (near, far): (Vec<Vec<usize>>, Vec<f64>) =
            pairs.iter().map(|&(j, _)| near_poles(lambda, j)).unzip();
        // The pairs' products [a ⊗ g ȳ, a ⊗ h ȳ] (pairs × 2c²), real and imaginary parts.
        let product = |k: usize, col: usize| {
            let (i, pq) = (pairs[k].0, col % width);
            let y = if col < width { yg } else { yh };
            a[(i, pq / nc)] * y[(i, pq % nc)]
        };
        let real = Mat::<f64>::from_fn(pairs.len(), 2 * width, |k, col| product(k, col).re);
        let imag = Mat::<f64>::from_fn(pairs.len(), 2 * width, |k, col| product(k, col).im);
        let mut expansions = LocalExpansions {
            slot_of,
            pairs,
            near,
            far,
            moments_g: Vec::new(),
            moments_h: Vec::new(),
            nc,
        };
        expansions.compute_moments(lambda, &real, &imag);
        expansions
    }

    /// Memory held (bytes).
    pub fn footprint(&self) -> usize {
        let near: usize = self.near.iter().map(Vec::len).sum();
        (self.moments_g.len() + self.moments_h.len()) * std::mem::size_of::<c64>()
            + (near + 3 * self.slot_of.len()) * std::mem::size_of::<usize>()
    }

    /// Fills the moments block of anchors by block: per order, E = d^{m+1} + d'^{m+1} and
    /// F = d^{m+1} − d'^{m+1} (d = 1/(λ_j − λ_i), d' = 1/(λ_j − λ̄_i), zero for near poles),
    /// then E·Re P and F·Im P.
    fn compute_moments(&mut self, lambda: &[c64], real: &Mat<f64>, imag: &Mat<f64>) {
        let slots = self.pairs.len();
        let width = self.nc * self.nc;
        let zero = c64::new(0.0, 0.0);
        self.moments_g = vec![zero; slots * ORDER * width];
        self.moments_h = vec![zero; slots * ORDER * width];
        for r0 in (0..slots).step_by(BLOCK) {
            let rows = BLOCK.min(slots - r0);
            // Column-major (pair k, anchor r): the reciprocals and their current powers.
            let mut base = vec![(zero, zero); rows * slots];
            for (k, &(i, p)) in self.pairs.iter().enumerate() {
                for r in 0..rows {
                    let lj = lambda[self.pairs[r0 + r].0];
                    base[k * rows + r] = (
                        reciprocal(lj - lambda[i]),
                        p.map_or(zero, |p| reciprocal(lj - lambda[p])),
                    );
                }
            }
            for r in 0..rows {
                for &i in &self.near[r0 + r] {
                    let (k, second) = self.slot_of[i];
                    let entry = &mut base[k * rows + r];
                    if second {
                        entry.1 = zero;
                    } else {
                        entry.0 = zero;
                    }
                }
            }
            let mut power = base.clone();
            let mut e = Mat::<f64>::zeros(2 * rows, slots);
            let mut f = Mat::<f64>::zeros(2 * rows, slots);
            let mut x = Mat::<f64>::zeros(2 * rows, 2 * width);
            let mut y = Mat::<f64>::zeros(2 * rows, 2 * width);
            for m in 0..ORDER {
                if m > 0 {
                    for (pw, b) in power.iter_mut().zip(&base) {
                        *pw = (pw.0 * b.0, pw.1 * b.1);
                    }
                }
                for k in 0..slots {
                    let (ec, fc) = (e.col_as_slice_mut(k), f.col_as_slice_mut(k));
                    for r in 0..rows {
                        let (d, d2) = power[k * rows + r];
                        let (sum, diff) = (d + d2, d - d2);
                        (ec[r], ec[rows + r]) = (sum.re, sum.im);
                        (fc[r], fc[rows + r]) = (diff.re, diff.im);
                    }
                }
                matmul(
                    x.as_mut(),
                    Accum::Replace,
                    e.as_ref(),
                    real.as_ref(),
                    1.0,
                    Par::Seq,
                );
                matmul(
                    y.as_mut(),
                    Accum::Replace,
                    f.as_ref(),
                    imag.as_ref(),
                    1.0,
                    Par::Seq,
                );
                for r in 0..rows {
                    let at = ((r0 + r) * ORDER + m) * width;
                    for col in 0..2 * width {
                        let v = c64::new(x[(r, col)] - y[(rows + r, col)], x[(rows + r, col)] + y[(r, col)]);
                        if col < width {
                            self.moments_g[at + col] = v;
                        } else {
                            self.moments_h[at + col - width] = v;
                        }
                    }
                }
            }
        }
    }
}

/// The [`NEAR`] poles nearest pole `j` (and j itself), and the distance to the next one
/// (infinite when there is none).
fn near_poles(lambda: &[c64], j: usize) -> (Vec<usize>, f64) {
    let mut by_distance: Vec<(f64, usize)> = lambda
        .iter()
        .enumerate()
        .map(|(i, l)| ((l - lambda[j]).norm(), i))
        .collect();
    if by_distance.len() <= NEAR + 1 {
        return (by_distance.into_iter().map(|(_, i)| i).collect(), f64::INFINITY);
    }
    by_distance.select_nth_unstable_by(NEAR, |p, q| p.0.total_cmp(&q.0).then(p.1.cmp(&q.1)));
    let far = by_distance[NEAR + 1..]
        .iter()
        .map(|p| p.0)
        .fold(f64::INFINITY, f64::min);
    let mut near: Vec<usize> = by_distance[..=NEAR].iter().map(|p| p.1).collect();
    if !near.contains(&j) {
        // Exact duplicates of λ_j tie with it at distance 0; the anchor is near in any case.
        near[0] = j;
    }
    (near, far)
}

/// The expansions combined for one change: $T_m = \delta_k T_m^g - \delta_f T_m^h$, with the
/// products $P_i = a_i b_i^T$ of every pole for the direct terms.
pub struct LocalSums<'a> {
    expansions: &'a LocalExpansions,
    moments: Moments<'a>,
    products: Vec<c64>,
}

/// The combined moments, or one part's moments and its factor when the other part's factor is
/// zero (a change of μ alone, or of the contact stiffness without friction): then nothing is
/// combined per change.
enum Moments<'a> {
    Combined(Vec<c64>),
    Scaled(&'a [c64], f64),
}

impl<'a> LocalSums<'a> {
    pub fn new(expansions: &'a LocalExpansions, a: &Mat<c64>, b: &Mat<c64>, dk: f64, df: f64) -> Self {
        let nc = expansions.nc;
        let moments = if dk == 0.0 {
            Moments::Scaled(&expansions.moments_h, -df)
        } else if df == 0.0 {
            Moments::Scaled(&expansions.moments_g, dk)
        } else {
            Moments::Combined(
                expansions
                    .moments_g
                    .iter()
                    .zip(&expansions.moments_h)
                    .map(|(g, h)| g * dk - h * df)
                    .collect(),
            )
        };
        let products = (0..a.nrows())
            .flat_map(|i| (0..nc * nc).map(move |pq| (i, pq)))
            .map(|(i, pq)| a[(i, pq / nc)] * b[(i, pq % nc)])
            .collect();
        LocalSums {
            expansions,
            moments,
            products,
        }
    }

    /// $G_R(s)$ and $G_R'(s)$ (row-major c × c) with the poles `excluded` left out, from the
    /// expansion about the excluded pole nearest s; false (outputs untouched) when s is too far
    /// from every one of them for the series.
    pub fn evaluate(
        &self,
        lambda: &[c64],
        s: c64,
        excluded: &[usize],
        g0: &mut [c64],
        g1: &mut [c64],
    ) -> bool {
        let ex = self.expansions;
        let Some(&j) = excluded
            .iter()
            .min_by(|&&p, &&q| (s - lambda[p]).norm_sqr().total_cmp(&(s - lambda[q]).norm_sqr()))
        else {
            return false;
        };
        let (slot, mirrored) = ex.slot_of[j];
        let r = (s - lambda[j]).norm_sqr().sqrt() / ex.far[slot];
        if !(r < 1.0 && r.powi(ORDER as i32) <= TAIL * (1.0 - r)) {
            return false;
        }
        let width = ex.nc * ex.nc;
        // Horner in x = λ_j − s: G = Σ T_m x^m, G' = −Σ m T_m x^{m−1}. A mirrored expansion's
        // moments are the conjugates of the stored ones: its sums are the conjugates of the
        // stored moments' sums at conj(x) (exactly, as conjugation commutes with rounding).
        let x = if mirrored {
            (lambda[j] - s).conj()
        } else {
            lambda[j] - s
        };
        let (all, factor) = match &self.moments {
            Moments::Combined(m) => (m.as_slice(), 1.0),
            Moments::Scaled(m, f) => (*m, *f),
        };
        let moments = &all[slot * ORDER * width..(slot + 1) * ORDER * width];
        let (g0, g1) = (&mut g0[..width], &mut g1[..width]);
        g0.fill(c64::new(0.0, 0.0));
        g1.fill(c64::new(0.0, 0.0));
        // All c² entries at once per order, so that the inner loop runs over contiguous moments.
        for term in moments.chunks_exact(width).rev() {
            for ((value, slope), t) in g0.iter_mut().zip(g1.iter_mut()).zip(term) {
                *slope = *slope * x + *value;
                *value = *value * x + t;
            }
        }
        for (value, slope) in g0.iter_mut().zip(g1.iter_mut()) {
            let (v, d) = if mirrored {
                (value.conj(), slope.conj())
            } else {
                (*value, *slope)
            };
            *value = v * factor;
            *slope = -d * factor;
        }
        let mut direct = |i: usize, sign: f64| {
            let d = reciprocal(s - lambda[i]);
            let (t0, t1) = (d * sign, -(d * d) * sign);
            let p = &self.products[i * width..(i + 1) * width];
            for pq in 0..width {
                g0[pq] += p[pq] * t0;
                g1[pq] += p[pq] * t1;
            }
        };
        let near = &ex.near[slot];
        for &n in near {
            let i = if mirrored { mirror(ex, n) } else { n };
            if !excluded.contains(&i) {
                direct(i, 1.0);
            }
        }
        for &i in excluded {
            let n = if mirrored { mirror(ex, i) } else { i };
            if !near.contains(&n) {
                direct(i, -1.0);
            }
        }
        true
    }
}

/// The conjugate partner of pole `i` (itself if real).
fn mirror(ex: &LocalExpansions, i: usize) -> usize {
    let (slot, second) = ex.slot_of[i];
    let (first, partner) = ex.pairs[slot];
    match (second, partner) {
        (false, Some(p)) => p,
        _ if second => first,
        _ => i,
    }
}

/// 1/z without the library's overflow guards (see [`super::resolvent`]).
fn reciprocal(z: c64) -> c64 {
    let scale = (z.re * z.re + z.im * z.im).recip();
    c64::new(z.re * scale, -z.im * scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A reproducible sequence in (−1, 1).
    fn sequence(seed: u64) -> impl FnMut() -> f64 {
        let mut state = seed;
        move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 52) as f64 - 1.0
        }
    }

    #[test]
    fn local_expansions_equal_the_direct_sums_near_the_poles() {
        // 60 conjugate pairs along the imaginary axis, unevenly spaced, and two real poles; c = 2.
        let mut next = sequence(7);
        let mut lambda = Vec::new();
        let mut partner = Vec::new();
        for k in 0..60 {
            let l = c64::new(
                -0.02 * (k as f64 + 1.0) + 0.01 * next(),
                10.0 + 3.0 * k as f64 + next(),
            );
            let i = lambda.len();
            lambda.extend([l, l.conj()]);
            partner.extend([i + 1, i]);
        }
        for x in [-40.0, -75.0] {
            partner.push(lambda.len());
            lambda.push(c64::new(x, 0.0));
        }
        let np = lambda.len();
        let random_rows = |next: &mut dyn FnMut() -> f64| {
            let mut m = Mat::<c64>::zeros(np, 2);
            for i in 0..np {
                for c in 0..2 {
                    m[(i, c)] = if partner[i] < i {
                        m[(partner[i], c)].conj()
                    } else if partner[i] == i {
                        c64::new(next(), 0.0)
                    } else {
                        c64::new(next(), next())
                    };
                }
            }
            m
        };
        let (a, yg, yh) = (
            random_rows(&mut next),
            random_rows(&mut next),
            random_rows(&mut next),
        );
        let (dk, df) = (0.7, 0.3);
        let b = Mat::<c64>::from_fn(np, 2, |i, c| yg[(i, c)] * dk - yh[(i, c)] * df);
        let expansions = LocalExpansions::new(&lambda, &partner, &a, &yg, &yh);
        let sums = LocalSums::new(&expansions, &a, &b, dk, df);
        // Near poles in both half-planes and a real one, with excluded groups of one and two.
        let cases: [(c64, Vec<usize>); 6] = [
            (lambda[40] + c64::new(0.01, -0.02), vec![40]),
            (lambda[41] + c64::new(0.003, 0.01), vec![41]),
            (lambda[70] + c64::new(-0.02, 0.0), vec![70, 72]),
            (lambda[121], vec![121]),
            (lambda[3] + c64::new(0.0, 0.02), vec![3, 1]),
            (lambda[40] + c64::new(0.01, 0.0), vec![40, 100]),
        ];
        for (s, excluded) in &cases {
            let (mut g0, mut g1) = ([c64::new(0.0, 0.0); 4], [c64::new(0.0, 0.0); 4]);
            assert!(
                sums.evaluate(&lambda, *s, excluded, &mut g0, &mut g1),
                "{s} not served"
            );
            for pq in 0..4 {
                let (p, q) = (pq / 2, pq % 2);
                let (mut d0, mut d1, mut size) = (c64::new(0.0, 0.0), c64::new(0.0, 0.0), 0.0);
                for i in (0..np).filter(|i| !excluded.contains(i)) {
                    let t = a[(i, p)] * b[(i, q)] / (s - lambda[i]);
                    d0 += t;
                    d1 -= t / (s - lambda[i]);
                    size += t.norm() * (1.0 + 1.0 / (s - lambda[i]).norm());
                }
                assert!(
                    (g0[pq] - d0).norm() <= 1e-13 * size,
                    "G at {s}: {} vs {d0}",
                    g0[pq]
                );
                assert!(
                    (g1[pq] - d1).norm() <= 1e-12 * size,
                    "G' at {s}: {} vs {d1}",
                    g1[pq]
                );
            }
        }
        // A point halfway between far poles is left to the full sums.
        let (mut g0, mut g1) = ([c64::new(0.0, 0.0); 4], [c64::new(0.0, 0.0); 4]);
        assert!(!sums.evaluate(&lambda, lambda[40] + c64::new(0.0, 40.0), &[40], &mut g0, &mut g1));
    }
}
