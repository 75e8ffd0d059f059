//! Modal truncation of the reduced dynamics above the frequency the basis resolves.
//!
//! The basis holds real modes up to `basis_hz` and static correction vectors. The eigenvalues
//! of the state matrix above `basis_hz` belong to the static corrections: they make the contact
//! flexibility right at low frequency, but their own dynamics are not converged, and with
//! friction some of them come out unstable (at 5–7 kHz on the short track). Left in the
//! dynamics they would swamp the response with growth that belongs to no mode of the
//! structure. They are removed by spectral projection and kept quasi-statically:
//!
//! with $A v_k = \lambda_k v_k$, $w_k^H A = \lambda_k w_k^H$ and the dropped set $D$,
//! $P_D = \sum_{k\in D} v_k w_k^H / (w_k^H v_k)$ (real, as $D$ is closed under conjugation),
//!
//! $A \leftarrow A - A P_D$, $B \leftarrow (I - P_D) B$,
//! $D \leftarrow D - C A_D^{+} B$ with $A_D^{+} = \sum_{k\in D} v_k w_k^H / (\lambda_k w_k^H v_k)$,
//!
//! so that the retained modes evolve exactly and the dropped ones follow the input statically.
//! The eigen-decomposition is the one of [`super::state_eigen`], shared with the spectrum.

use super::state_eigen::StateEigen;
use super::ReducedError;
use faer::Mat;
use num_complex::Complex64;
use std::f64::consts::PI;

/// The spectral pieces of the dropped eigenvalues, in the original state coordinates.
pub(crate) struct Dropped {
    /// Number of eigenvalues dropped.
    pub count: usize,
    /// Largest Re λ among them (1/s), −∞ if none.
    pub max_growth_rate: f64,
    /// $P_D$ (2N × 2N).
    pub projector: Mat<f64>,
    /// $A P_D$.
    pub a_part: Mat<f64>,
    /// $A_D^{+}$.
    pub pseudo_inverse: Mat<f64>,
}

/// Eigenvalues with $|\lambda| > 2\pi f_{cut}$ and their projectors, from the eigen-decomposition
/// `eig` of the state matrix (with left vectors).
pub(crate) fn dropped_above(eig: &StateEigen, f_cut_hz: f64) -> Result<Dropped, ReducedError> {
    let left = eig
        .left
        .as_ref()
        .ok_or_else(|| ReducedError::Eigen("truncation needs left eigenvectors".into()))?;
    let ns = eig.values.len();
    let cut = 2.0 * PI * f_cut_hz;
    let mut projector = Mat::<f64>::zeros(ns, ns);
    let mut a_part = Mat::<f64>::zeros(ns, ns);
    let mut pseudo_inverse = Mat::<f64>::zeros(ns, ns);
    let (mut count, mut max_growth_rate) = (0usize, f64::NEG_INFINITY);
    let mut j = 0;
    while j < ns {
        let lam = eig.values[j];
        let pair = lam.im != 0.0 && j + 1 < ns;
        if lam.norm() > cut {
            let v = eig.right.col(j);
            let w = left.col(j);
            let wv: Complex64 = (0..ns).map(|i| w[i].conj() * v[i]).sum();
            if wv.norm() == 0.0 || !wv.is_finite() {
                return Err(ReducedError::Eigen("defective eigenvalue above the basis".into()));
            }
            // A conjugate pair contributes twice the real part of one member's term.
            let weight = if pair { 2.0 } else { 1.0 };
            for c in 0..ns {
                let wc = w[c].conj() / wv;
                for r in 0..ns {
                    let p = v[r] * wc;
                    projector[(r, c)] += weight * p.re;
                    a_part[(r, c)] += weight * (p * lam).re;
                    pseudo_inverse[(r, c)] += weight * (p / lam).re;
                }
            }
            count += if pair { 2 } else { 1 };
            max_growth_rate = max_growth_rate.max(lam.re);
        }
        j += if pair { 2 } else { 1 };
    }
    Ok(Dropped {
        count,
        max_growth_rate,
        projector,
        a_part,
        pseudo_inverse,
    })
}

#[cfg(test)]
mod tests {
    use super::super::dense;
    use super::super::dynamics::StateSpace;
    use super::*;

    /// Two coupled oscillators, ω₁ = 2π·100 Hz damped, ω₂ = 2π·5 kHz with negative damping
    /// (unstable), coupled through K and driven by one input.
    fn two_modes() -> StateSpace {
        let (w1, w2) = (2.0 * PI * 100.0, 2.0 * PI * 5000.0);
        let k = [[w1 * w1, 0.3 * w1 * w2], [0.3 * w1 * w2, w2 * w2]];
        let c = [[2.0 * 0.02 * w1, 0.0], [0.0, -2.0 * 0.01 * w2]];
        let a = Mat::from_fn(4, 4, |i, j| match (i < 2, j < 2) {
            (true, true) => 0.0,
            (true, false) => f64::from(u8::from(j - 2 == i)),
            (false, true) => -k[i - 2][j],
            (false, false) => -c[i - 2][j - 2],
        });
        let b = Mat::from_fn(4, 1, |i, _| [0.0, 0.0, 1.0, 0.5][i]);
        let cy = Mat::from_fn(1, 4, |_, j| [1.0, 2.0, 0.0, 0.0][j]);
        let d = Mat::from_fn(1, 1, |_, _| 0.25);
        StateSpace::from_matrices(a, b, cy, d, w2)
    }

    fn eigenvalues(a: &Mat<f64>) -> Vec<Complex64> {
        let e = a.eigen().expect("eigen");
        (0..a.nrows()).map(|i| e.S()[i]).collect()
    }

    /// Static gain −C A⁻¹ B + D (for the truncated system: the retained part's −C A_S⁺ B_S is
    /// −C A⁻¹ (I − P_D) B, computed here from the original A).
    fn static_gain(ss: &StateSpace, a: &Mat<f64>, b: &Mat<f64>) -> f64 {
        let x = dense::Lu::new(a.as_ref()).expect("regular").solve(b.as_ref());
        ss.d[(0, 0)] - dense::mul(ss.c.as_ref(), x.as_ref())[(0, 0)]
    }

    #[test]
    fn dropping_the_high_mode_keeps_the_low_one_and_the_static_gain() {
        let full = two_modes();
        let before = eigenvalues(&full.a);
        let mut cut = two_modes();
        cut.truncate_above(1000.0).expect("truncates");
        assert_eq!(cut.dropped, 2);
        let high = before
            .iter()
            .find(|l| l.norm() > 2.0 * PI * 1000.0)
            .expect("high mode");
        assert!(high.re > 0.0, "the high mode is unstable: {high}");
        assert!((cut.dropped_max_growth_rate - high.re).abs() < 1e-9 * high.norm());
        // The low pair survives unchanged, the high pair becomes zero.
        let after = eigenvalues(&cut.a);
        for l in &before {
            let kept = after.iter().map(|m| (m - l).norm()).fold(f64::INFINITY, f64::min);
            if l.norm() < 2.0 * PI * 1000.0 {
                assert!(kept < 1e-8 * l.norm(), "{l} lost: {after:?}");
            }
        }
        assert_eq!(after.iter().filter(|m| m.norm() < 1e-6).count(), 2);
        // Static gain: the retained part from the original A on (I − P_D)B, plus the new D.
        let p = dropped_above(&full.eigen(true).unwrap(), 1000.0)
            .unwrap()
            .projector;
        let pb = dense::mul(p.as_ref(), full.b.as_ref());
        let mut retained_b = full.b.clone();
        dense::axpy(&mut retained_b, -1.0, &pb);
        let x = dense::Lu::new(full.a.as_ref())
            .unwrap()
            .solve(retained_b.as_ref());
        let truncated = cut.d[(0, 0)] - dense::mul(full.c.as_ref(), x.as_ref())[(0, 0)];
        let exact = static_gain(&full, &full.a, &full.b);
        assert!(
            (truncated - exact).abs() < 1e-9 * exact.abs(),
            "{truncated} vs {exact}"
        );
    }

    #[test]
    fn stepping_the_truncated_system_stays_bounded_and_decays() {
        let mut cut = two_modes();
        cut.truncate_above(1000.0).unwrap();
        let step = cut.discretize(1e-3).unwrap();
        let mut x = vec![1e-3, 0.0, 0.0, 0.0];
        let mut peak: f64 = 0.0;
        for _ in 0..2000 {
            x = step.step(&x, &[0.0]);
            peak = peak.max(x[0].abs().max(x[1].abs()));
        }
        // Displacements stay of the order of the initial one (the unstable 5 kHz mode, left in,
        // would grow by e^(0.01·2π·5000·2) ≈ e^628); after 2 s at ζ = 0.02 and 100 Hz the low
        // mode has decayed by e^(−25).
        assert!(peak.is_finite() && peak < 2e-3, "peak {peak}");
        assert!(x.iter().all(|v| v.abs() < 1e-9), "{x:?}");
    }
}
