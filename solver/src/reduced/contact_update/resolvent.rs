//! The smooth part of the secular function at many points at once:
//! $G_R(s) = \sum_{j \notin S} P_j/(s - \lambda_j)$ and $G_R'(s) = -\sum_{j \notin S} P_j/(s - \lambda_j)^2$,
//! $P_j = a_j b_j^T$ (c × c), at every moving root s of a sweep, each with its own excluded
//! group S.
//!
//! The poles come in conjugate pairs whose products are conjugate too ($P_{\bar j} = \bar P_j$), so
//! a pair adds $d P + d' \bar P = (d + d')\,\mathrm{Re}\,P + i\,(d - d')\,\mathrm{Im}\,P$ with
//! $d = 1/(s - \lambda)$, $d' = 1/(s - \bar\lambda)$: two real matrix products over the pairs
//! (roots × pairs times pairs × c²) instead of one complex product over all poles, half the
//! arithmetic. A real pole, or a pole whose partner does not move, is a pair with $d' = 0$.

use faer::linalg::matmul::matmul;
use faer::{c64, Accum, Mat, Par};

/// The pairs of moving poles and the real and imaginary parts of their products.
pub struct PoleSums {
    /// Pole indices of each pair: the first, whose product is stored, and its conjugate partner.
    pairs: Vec<(usize, Option<usize>)>,
    /// Pair of each pole (by pole index; `usize::MAX` for poles that do not move).
    pair_of: Vec<usize>,
    real: Mat<f64>,
    imag: Mat<f64>,
    nc: usize,
    /// Buffers of the coefficient matrices, kept from sweep to sweep.
    e: Mat<f64>,
    f: Mat<f64>,
}

/// $G_R$ and $G_R'$ (rows of c² entries, row-major c × c) at each evaluation point.
pub struct Sums {
    pub g0: Mat<c64>,
    pub g1: Mat<c64>,
}

impl PoleSums {
    /// `active`: the moving poles; `partner[i]`: the conjugate of pole i (itself if real).
    pub fn new(active: &[usize], lambda: &[c64], partner: &[usize], a: &Mat<c64>, b: &Mat<c64>) -> PoleSums {
        let nc = a.ncols();
        let np = lambda.len();
        let mut moving = vec![false; np];
        active.iter().for_each(|&i| moving[i] = true);
        let product = |i: usize, pq: usize| a[(i, pq / nc)] * b[(i, pq % nc)];
        let conjugate_products =
            |i: usize, j: usize| (0..nc * nc).all(|pq| product(j, pq) == product(i, pq).conj());
        let mut pairs = Vec::with_capacity(active.len());
        let mut pair_of = vec![usize::MAX; np];
        for &i in active {
            if pair_of[i] != usize::MAX {
                continue;
            }
            let j = partner[i];
            let second =
                (j != i && moving[j] && pair_of[j] == usize::MAX && conjugate_products(i, j)).then_some(j);
            pair_of[i] = pairs.len();
            if let Some(j) = second {
                pair_of[j] = pairs.len();
            }
            pairs.push((i, second));
        }
        let real = Mat::from_fn(pairs.len(), nc * nc, |q, pq| product(pairs[q].0, pq).re);
        let imag = Mat::from_fn(pairs.len(), nc * nc, |q, pq| product(pairs[q].0, pq).im);
        PoleSums {
            pairs,
            pair_of,
            real,
            imag,
            nc,
            e: Mat::zeros(0, 0),
            f: Mat::zeros(0, 0),
        }
    }

    /// $G_R$, $G_R'$ at each `points[r]`, leaving out the poles `excluded(r)`.
    pub fn evaluate<'a>(
        &mut self,
        lambda: &[c64],
        points: &[c64],
        excluded: impl Fn(usize) -> &'a [usize],
    ) -> Sums {
        let (rows, q) = (points.len(), self.pairs.len());
        if self.e.nrows() < 4 * rows {
            // Every entry in use is written below; the buffers are kept for the next sweep.
            self.e = Mat::zeros(4 * rows, q);
            self.f = Mat::zeros(4 * rows, q);
        }
        // Rows [Re E; Im E; Re E'; Im E'] and the same for F, E = d + d', F = d − d' and their
        // derivative counterparts E' = −(d² + d'²), F' = −(d² − d'²).
        let zero = c64::new(0.0, 0.0);
        let put = |e: &mut [f64], f: &mut [f64], r: usize, d: c64, d2: c64| {
            let (sum, diff) = (d + d2, d - d2);
            let (dsum, ddiff) = (-(d * d + d2 * d2), -(d * d - d2 * d2));
            e[r] = sum.re;
            e[rows + r] = sum.im;
            e[2 * rows + r] = dsum.re;
            e[3 * rows + r] = dsum.im;
            f[r] = diff.re;
            f[rows + r] = diff.im;
            f[2 * rows + r] = ddiff.re;
            f[3 * rows + r] = ddiff.im;
        };
        // The bulk, in plain f64 arithmetic over split columns so that it vectorizes.
        let (sr, si): (Vec<f64>, Vec<f64>) = points.iter().map(|s| (s.re, s.im)).unzip();
        for (k, &(i, j)) in self.pairs.iter().enumerate() {
            let (a, b) = (lambda[i], lambda[j.unwrap_or(i)]);
            let weight = if j.is_some() { 1.0 } else { 0.0 };
            let [e0, e1, e2, e3] = quarters(&mut self.e.col_as_slice_mut(k)[..4 * rows]);
            let [f0, f1, f2, f3] = quarters(&mut self.f.col_as_slice_mut(k)[..4 * rows]);
            for r in 0..rows {
                let (xr, xi) = (sr[r] - a.re, si[r] - a.im);
                let scale = (xr * xr + xi * xi).recip();
                let (dr, di) = (xr * scale, -xi * scale);
                let (yr, yi) = (sr[r] - b.re, si[r] - b.im);
                let scale = weight / (yr * yr + yi * yi);
                let (pr, pi) = (yr * scale, -yi * scale);
                let (qr, qi) = (dr * dr - di * di, 2.0 * dr * di);
                let (tr, ti) = (pr * pr - pi * pi, 2.0 * pr * pi);
                e0[r] = dr + pr;
                e1[r] = di + pi;
                e2[r] = -(qr + tr);
                e3[r] = -(qi + ti);
                f0[r] = dr - pr;
                f1[r] = di - pi;
                f2[r] = -(qr - tr);
                f3[r] = -(qi - ti);
            }
        }
        for (r, &s) in points.iter().enumerate() {
            let skipped = excluded(r);
            for &pole in skipped {
                let k = self.pair_of[pole];
                if k == usize::MAX {
                    continue;
                }
                let (i, j) = self.pairs[k];
                let term = |p: usize| {
                    if skipped.contains(&p) {
                        zero
                    } else {
                        reciprocal(s - lambda[p])
                    }
                };
                let (di, dj) = (term(i), j.map_or(zero, term));
                let e = &mut self.e.col_as_slice_mut(k)[..4 * rows];
                let f = &mut self.f.col_as_slice_mut(k)[..4 * rows];
                put(e, f, r, di, dj);
            }
        }
        let times = |m: &Mat<f64>, p: &Mat<f64>| {
            let mut out = Mat::<f64>::zeros(4 * rows, p.ncols());
            matmul(
                out.as_mut(),
                Accum::Replace,
                m.as_ref().subrows(0, 4 * rows),
                p.as_ref(),
                1.0,
                Par::Seq,
            );
            out
        };
        let (x, y) = (times(&self.e, &self.real), times(&self.f, &self.imag));
        let width = self.nc * self.nc;
        let combine = |offset: usize| {
            Mat::<c64>::from_fn(rows, width, |r, pq| {
                let (re, im) = (offset + r, offset + rows + r);
                c64::new(x[(re, pq)] - y[(im, pq)], x[(im, pq)] + y[(re, pq)])
            })
        };
        Sums {
            g0: combine(0),
            g1: combine(2 * rows),
        }
    }
}

/// The four equal quarters of `v`.
fn quarters(v: &mut [f64]) -> [&mut [f64]; 4] {
    let q = v.len() / 4;
    let (first, rest) = v.split_at_mut(q);
    let (second, rest) = rest.split_at_mut(q);
    let (third, fourth) = rest.split_at_mut(q);
    [first, second, third, fourth]
}

/// 1/z without the overflow guards of the library's division: |z| lies between the distance of
/// two poles and the spectral radius, far from the limits of the floating-point range.
fn reciprocal(z: c64) -> c64 {
    let scale = (z.re * z.re + z.im * z.im).recip();
    c64::new(z.re * scale, -z.im * scale)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pair_sums_equal_the_direct_sums() {
        // Two conjugate pairs, a real pole and an unpaired complex pole; c = 2.
        let lambda = [
            c64::new(-1.0, 30.0),
            c64::new(-1.0, -30.0),
            c64::new(-5.0, 0.0),
            c64::new(-0.5, 47.0),
            c64::new(-0.5, -47.0),
            c64::new(-2.0, 11.0),
        ];
        let partner = [1, 0, 2, 4, 3, 5];
        let rows = [
            [1.0, 0.5, -0.2, 0.7],
            [0.3, -1.1, 0.4, 0.9],
            [0.8, 0.1, 0.6, -0.4],
        ];
        let value = |i: usize, c: usize, k: usize| {
            let base = c64::new(rows[k][(i + c) % 4], rows[(k + 1) % 3][(2 * i + c) % 4]);
            if i == 1 || i == 4 {
                let orig = c64::new(rows[k][(i - 1 + c) % 4], rows[(k + 1) % 3][(2 * (i - 1) + c) % 4]);
                orig.conj()
            } else {
                base
            }
        };
        let a = Mat::<c64>::from_fn(6, 2, |i, c| value(i, c, 0));
        let b = Mat::<c64>::from_fn(6, 2, |i, c| value(i, c, 1));
        let active = [0, 1, 2, 3, 4, 5];
        let mut sums = PoleSums::new(&active, &lambda, &partner, &a, &b);
        let points = [c64::new(-0.9, 30.2), c64::new(0.1, 12.0)];
        let excluded: [&[usize]; 2] = [&[0], &[5, 3]];
        let out = sums.evaluate(&lambda, &points, |r| excluded[r]);
        for (r, &s) in points.iter().enumerate() {
            for pq in 0..4 {
                let (p, q) = (pq / 2, pq % 2);
                let (mut g0, mut g1) = (c64::new(0.0, 0.0), c64::new(0.0, 0.0));
                for j in (0..6).filter(|j| !excluded[r].contains(j)) {
                    let d = (s - lambda[j]).inv();
                    g0 += a[(j, p)] * b[(j, q)] * d;
                    g1 -= a[(j, p)] * b[(j, q)] * d * d;
                }
                assert!((out.g0[(r, pq)] - g0).norm() <= 1e-14 * g0.norm().max(1.0));
                assert!((out.g1[(r, pq)] - g1).norm() <= 1e-14 * g1.norm().max(1.0));
            }
        }
    }
}
