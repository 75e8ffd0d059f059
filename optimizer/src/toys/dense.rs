//! A small dense model affine in its parameters, solved through the linearization
//! $A = \begin{bmatrix}0 & I\\ -M^{-1}K & -M^{-1}C\end{bmatrix}$ with faer's `Mat::eigen`.
//!
//! $C(p) = C_0 + \sum_j p_j C_j$, $K(p) = K_0 + \sum_j p_j K_j$ (friction enters as a
//! non-symmetric $K_j$ per unit μ), $M$ diagonal. Sensitivities from right $x$ and left $w$
//! eigenvectors of the quadratic problem ($w^T Q(\lambda) = 0$):
//! $d\lambda/dp = -w^T(\lambda C_p + K_p)x \,/\, w^T(2\lambda M + C)x$, flagged (`None`) when
//! another eigenvalue lies within `coalescence_tol·|λ|`.

use crate::model::{Evaluation, Mode, ModelEvalError, Point, StabilityModel};
use faer::Mat;
use num_complex::Complex64;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Dense toy model (see the module docs).
#[derive(Debug)]
pub struct DenseToy {
    pub names: Vec<String>,
    pub defaults: Vec<f64>,
    pub mass: Vec<f64>,
    pub c0: Mat<f64>,
    pub k0: Mat<f64>,
    /// (parameter index, matrix per unit of the parameter)
    pub c_terms: Vec<(usize, Mat<f64>)>,
    pub k_terms: Vec<(usize, Mat<f64>)>,
    pub dof_labels: Vec<String>,
    /// Frequency band (Hz) of the modes returned.
    pub band_hz: (f64, f64),
    pub coalescence_tol: f64,
    counter: AtomicUsize,
}

impl DenseToy {
    /// An empty model of `n` DOF with unit masses and no parameters.
    pub fn new(n: usize) -> Self {
        DenseToy {
            names: vec![],
            defaults: vec![],
            mass: vec![1.0; n],
            c0: Mat::zeros(n, n),
            k0: Mat::zeros(n, n),
            c_terms: vec![],
            k_terms: vec![],
            dof_labels: (0..n).map(|i| format!("dof {}", i + 1)).collect(),
            band_hz: (0.0, f64::INFINITY),
            coalescence_tol: 1e-3,
            counter: AtomicUsize::new(0),
        }
    }

    /// Adds a parameter and returns its index.
    pub fn parameter(&mut self, name: &str, default: f64) -> usize {
        self.names.push(name.into());
        self.defaults.push(default);
        self.names.len() - 1
    }

    fn n(&self) -> usize {
        self.mass.len()
    }

    fn values(&self, point: &Point) -> Result<Vec<f64>, ModelEvalError> {
        let mut v = self.defaults.clone();
        for (name, value) in point {
            let i = self.index(name)?;
            v[i] = *value;
        }
        Ok(v)
    }

    fn index(&self, name: &str) -> Result<usize, ModelEvalError> {
        self.names
            .iter()
            .position(|n| n == name)
            .ok_or_else(|| ModelEvalError::UnknownParameter {
                name: name.into(),
                allowed: self.names.join(", "),
            })
    }

    fn assemble(&self, base: &Mat<f64>, terms: &[(usize, Mat<f64>)], p: &[f64]) -> Mat<f64> {
        let mut m = base.clone();
        for (j, t) in terms {
            m += t * faer::Scale(p[*j]);
        }
        m
    }

    /// Eigenvalues (Im > 0) and top halves of the right eigenvectors of the linearization of
    /// (M, C, K), or of (M, Cᵀ, Kᵀ) when `transpose`.
    fn modes(
        &self,
        c: &Mat<f64>,
        k: &Mat<f64>,
        transpose: bool,
    ) -> Result<Vec<(Complex64, Vec<Complex64>)>, ModelEvalError> {
        let n = self.n();
        // Scaled time (λ = ω₀ s) balances the linearization: residuals drop by orders of magnitude.
        let w0 = ((0..n).map(|i| k[(i, i)].abs() / self.mass[i]).sum::<f64>() / n as f64)
            .sqrt()
            .max(1e-300);
        let a = Mat::<f64>::from_fn(2 * n, 2 * n, |i, j| {
            if i < n {
                f64::from(u8::from(j == i + n))
            } else {
                let r = i - n;
                let (kk, cc) = if transpose {
                    (k[(j % n, r)], c[(j % n, r)])
                } else {
                    (k[(r, j % n)], c[(r, j % n)])
                };
                -(if j < n { kk / (w0 * w0) } else { cc / w0 }) / self.mass[r]
            }
        });
        let evd = a
            .eigen()
            .map_err(|e| ModelEvalError::Failed(format!("dense eigen-solve: {e:?}")))?;
        let s = evd.S().column_vector();
        let u = evd.U();
        Ok((0..2 * n)
            .filter(|&i| s[i].im > 1e-9 * s[i].norm())
            .map(|i| (s[i] * w0, (0..n).map(|r| u[(r, i)]).collect()))
            .collect())
    }
}

fn bilinear(w: &[Complex64], a: &Mat<f64>, x: &[Complex64]) -> Complex64 {
    let mut s = Complex64::new(0.0, 0.0);
    for (i, wi) in w.iter().enumerate() {
        for (j, xj) in x.iter().enumerate() {
            let aij = a[(i, j)];
            if aij != 0.0 {
                s += wi * aij * xj;
            }
        }
    }
    s
}

impl StabilityModel for DenseToy {
    fn parameter_names(&self) -> Vec<String> {
        self.names.clone()
    }

    fn default_value(&self, name: &str) -> Option<f64> {
        self.index(name).ok().map(|i| self.defaults[i])
    }

    fn evaluate(&self, point: &Point, wrt: &[String]) -> Result<Evaluation, ModelEvalError> {
        self.counter.fetch_add(1, Ordering::Relaxed);
        let p = self.values(point)?;
        let wrt_idx: Vec<usize> = wrt.iter().map(|n| self.index(n)).collect::<Result<_, _>>()?;
        let c = self.assemble(&self.c0, &self.c_terms, &p);
        let k = self.assemble(&self.k0, &self.k_terms, &p);
        let right = self.modes(&c, &k, false)?;
        let left = if wrt.is_empty() {
            vec![]
        } else {
            self.modes(&c, &k, true)?
        };
        let band = |l: &Complex64| {
            let f = l.im / (2.0 * std::f64::consts::PI);
            f >= self.band_hz.0 && f <= self.band_hz.1
        };
        let mut modes = Vec::new();
        for (lam, x) in right.iter().filter(|(l, _)| band(l)) {
            let gap = right
                .iter()
                .map(|(l, _)| (l - lam).norm())
                .filter(|&d| d > 0.0)
                .fold(f64::INFINITY, f64::min);
            let gradient = if wrt.is_empty() || gap < self.coalescence_tol * lam.norm() {
                None
            } else {
                left.iter()
                    .min_by(|a, b| (a.0 - lam).norm().total_cmp(&(b.0 - lam).norm()))
                    .map(|(_, w)| self.sensitivity(*lam, w, x, &c, &wrt_idx))
            };
            let dominant = (0..x.len())
                .max_by(|&a, &b| x[a].norm().total_cmp(&x[b].norm()))
                .unwrap_or(0);
            let norm = x.iter().map(|v| v.norm_sqr()).sum::<f64>().sqrt();
            modes.push(Mode {
                lambda: *lam,
                gradient,
                vector: Some(x.iter().map(|v| v / norm).collect()),
                label: self.dof_labels[dominant].clone(),
            });
        }
        modes.sort_by(|a, b| a.lambda.im.total_cmp(&b.lambda.im));
        Ok(Evaluation { modes })
    }

    fn evaluations(&self) -> usize {
        self.counter.load(Ordering::Relaxed)
    }
}

impl DenseToy {
    fn sensitivity(
        &self,
        lam: Complex64,
        w: &[Complex64],
        x: &[Complex64],
        c: &Mat<f64>,
        wrt: &[usize],
    ) -> Vec<Complex64> {
        let n = self.n();
        let mut denom = bilinear(w, c, x);
        for i in 0..n {
            denom += w[i] * 2.0 * lam * self.mass[i] * x[i];
        }
        wrt.iter()
            .map(|&j| {
                let mut num = Complex64::new(0.0, 0.0);
                for (_, t) in self.c_terms.iter().filter(|(i, _)| *i == j) {
                    num += lam * bilinear(w, t, x);
                }
                for (_, t) in self.k_terms.iter().filter(|(i, _)| *i == j) {
                    num += bilinear(w, t, x);
                }
                -num / denom
            })
            .collect()
    }
}
