//! Two-dimensional quad meshes of cross-sections, built from structured blocks, and their
//! section properties by Gauss integration.
//!
//! A block is given by a bottom and a top polyline with the same number of points; its rows
//! interpolate linearly between them. Blocks that share an edge must compute that edge's points with
//! the same expressions: nodes are merged by exact coordinates.

use std::collections::HashMap;

/// A 2D quad mesh in coordinates (u, v); quads are counter-clockwise in (u, v).
#[derive(Clone, Debug, Default)]
pub struct Section {
    pub nodes: Vec<[f64; 2]>,
    pub quads: Vec<[usize; 4]>,
    index: HashMap<(u64, u64), usize>,
}

/// Section properties (SI): area (m²), centroid (m), second moments about the centroidal axes
/// (m⁴): `i_vv` = ∫(v − v̄)² dA, `i_uu` = ∫(u − ū)² dA.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SectionProperties {
    pub area: f64,
    pub centroid: [f64; 2],
    pub i_uu: f64,
    pub i_vv: f64,
}

fn key(p: [f64; 2]) -> (u64, u64) {
    // +0.0 and −0.0 are the same point.
    ((p[0] + 0.0).to_bits(), (p[1] + 0.0).to_bits())
}

/// `n + 1` points from `a` to `b`, equally spaced, with the end points exact.
pub fn lin(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..=n)
        .map(|i| {
            if i == n {
                b
            } else {
                a + (b - a) * i as f64 / n as f64
            }
        })
        .collect()
}

/// Joins breakpoint lists end to end, dropping the repeated joint.
pub fn join(parts: &[Vec<f64>]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for p in parts {
        let skip = usize::from(!out.is_empty());
        out.extend_from_slice(&p[skip..]);
    }
    out
}

impl Section {
    /// Index of the node at `p`, creating it if new.
    pub fn node(&mut self, p: [f64; 2]) -> usize {
        let k = key(p);
        if let Some(&i) = self.index.get(&k) {
            return i;
        }
        self.nodes.push(p);
        self.index.insert(k, self.nodes.len() - 1);
        self.nodes.len() - 1
    }

    /// Index of an existing node at exactly `p`.
    pub fn find(&self, p: [f64; 2]) -> Option<usize> {
        self.index.get(&key(p)).copied()
    }

    /// Adds a structured block of `(bottom.len() − 1) × rows` quads between the polylines `bottom`
    /// and `top` (same length); quads are oriented counter-clockwise whatever the polyline direction.
    pub fn block(&mut self, bottom: &[[f64; 2]], top: &[[f64; 2]], rows: usize) {
        let cols = bottom.len();
        let mut grid = vec![0usize; cols * (rows + 1)];
        for i in 0..cols {
            for j in 0..=rows {
                let (b, t) = (bottom[i], top[i]);
                let p = match j {
                    0 => b,
                    _ if j == rows => t,
                    _ => {
                        let s = j as f64 / rows as f64;
                        [b[0] + (t[0] - b[0]) * s, b[1] + (t[1] - b[1]) * s]
                    }
                };
                grid[i * (rows + 1) + j] = self.node(p);
            }
        }
        for i in 0..cols - 1 {
            for j in 0..rows {
                let g = |ii: usize, jj: usize| grid[ii * (rows + 1) + jj];
                let mut q = [g(i, j), g(i + 1, j), g(i + 1, j + 1), g(i, j + 1)];
                if self.signed_area(&q) < 0.0 {
                    q = [q[1], q[0], q[3], q[2]];
                }
                self.quads.push(q);
            }
        }
    }

    fn signed_area(&self, q: &[usize; 4]) -> f64 {
        let p: Vec<[f64; 2]> = q.iter().map(|&i| self.nodes[i]).collect();
        let mut a = 0.0;
        for k in 0..4 {
            let (p0, p1) = (p[k], p[(k + 1) % 4]);
            a += p0[0] * p1[1] - p1[0] * p0[1];
        }
        0.5 * a
    }

    /// Area, centroid and centroidal second moments by 2 × 2 Gauss integration of the bilinear quads
    /// (exact for straight-sided quads).
    pub fn properties(&self) -> SectionProperties {
        let g = crate::element::GAUSS2;
        let (mut a, mut su, mut sv, mut suu, mut svv) = (0.0, 0.0, 0.0, 0.0, 0.0);
        for q in &self.quads {
            let p: Vec<[f64; 2]> = q.iter().map(|&i| self.nodes[i]).collect();
            for (xi, eta) in [(-g, -g), (g, -g), (g, g), (-g, g)] {
                let n = [
                    0.25 * (1.0 - xi) * (1.0 - eta),
                    0.25 * (1.0 + xi) * (1.0 - eta),
                    0.25 * (1.0 + xi) * (1.0 + eta),
                    0.25 * (1.0 - xi) * (1.0 + eta),
                ];
                let dxi = [
                    -0.25 * (1.0 - eta),
                    0.25 * (1.0 - eta),
                    0.25 * (1.0 + eta),
                    -0.25 * (1.0 + eta),
                ];
                let deta = [
                    -0.25 * (1.0 - xi),
                    -0.25 * (1.0 + xi),
                    0.25 * (1.0 + xi),
                    0.25 * (1.0 - xi),
                ];
                let (mut u, mut v, mut j) = (0.0, 0.0, [0.0; 4]);
                for k in 0..4 {
                    u += n[k] * p[k][0];
                    v += n[k] * p[k][1];
                    j[0] += dxi[k] * p[k][0];
                    j[1] += dxi[k] * p[k][1];
                    j[2] += deta[k] * p[k][0];
                    j[3] += deta[k] * p[k][1];
                }
                let w = j[0] * j[3] - j[1] * j[2];
                a += w;
                su += w * u;
                sv += w * v;
                suu += w * u * u;
                svv += w * v * v;
            }
        }
        let (cu, cv) = (su / a, sv / a);
        SectionProperties {
            area: a,
            centroid: [cu, cv],
            i_uu: suu - a * cu * cu,
            i_vv: svv - a * cv * cv,
        }
    }
}
