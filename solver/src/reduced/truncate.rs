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
///
/// The dropped eigenvalues come in clusters (the same static correction at each of the four
/// wheels), inside which the left vectors, computed one by one, are not bi-orthogonal to the
/// right ones: the sum of rank-one terms $v_k w_k^H/(w_k^H v_k)$ is then no projector
/// ($P^2 \ne P$) and leaves spurious slow modes in the truncated dynamics. The dropped set is
/// therefore bi-orthogonalized as a whole: with $V$, $W$ its right and left vectors (one member of
/// each conjugate pair) and $G = W^H V$,
/// $P_D = s\,\mathrm{Re}(V G^{-1} W^H)$, $A P_D = s\,\mathrm{Re}(V\Lambda G^{-1} W^H)$,
/// $A_D^+ = s\,\mathrm{Re}(V\Lambda^{-1} G^{-1} W^H)$, s = 2 for the pairs and 1 for the real
/// eigenvalues (taken as a separate set). $P_D^2 = P_D$ then holds to rounding, and
/// $P_D v = 0$ for every retained eigenvector v (their left vectors are orthogonal to it).
pub(crate) fn dropped_above(eig: &StateEigen, f_cut_hz: f64) -> Result<Dropped, ReducedError> {
    let left = eig
        .left
        .as_ref()
        .ok_or_else(|| ReducedError::Eigen("truncation needs left eigenvectors".into()))?;
    let ns = eig.values.len();
    let cut = 2.0 * PI * f_cut_hz;
    let (mut pairs, mut reals) = (Vec::new(), Vec::new());
    let mut j = 0;
    while j < ns {
        let lam = eig.values[j];
        let pair = lam.im != 0.0 && j + 1 < ns;
        if lam.norm() > cut {
            if pair {
                pairs.push(j);
            } else {
                reals.push(j);
            }
        }
        j += if pair { 2 } else { 1 };
    }
    let mut dropped = Dropped {
        count: 2 * pairs.len() + reals.len(),
        max_growth_rate: pairs
            .iter()
            .chain(&reals)
            .map(|&k| eig.values[k].re)
            .fold(f64::NEG_INFINITY, f64::max),
        projector: Mat::zeros(ns, ns),
        a_part: Mat::zeros(ns, ns),
        pseudo_inverse: Mat::zeros(ns, ns),
    };
    for (set, weight) in [(&pairs, 2.0), (&reals, 1.0)] {
        add_biorthogonal_terms(eig, left, set, weight, &mut dropped)?;
    }
    Ok(dropped)
}

/// Adds the terms of the eigenvalues `set` (columns of `eig`) to `out` (see [`dropped_above`]).
fn add_biorthogonal_terms(
    eig: &StateEigen,
    left: &Mat<Complex64>,
    set: &[usize],
    weight: f64,
    out: &mut Dropped,
) -> Result<(), ReducedError> {
    if set.is_empty() {
        return Ok(());
    }
    let ns = eig.values.len();
    let g = Mat::from_fn(set.len(), set.len(), |a, b| {
        (0..ns)
            .map(|i| left[(i, set[a])].conj() * eig.right[(i, set[b])])
            .sum()
    });
    let g_inv = super::dense::Lu::new(g.as_ref())
        .map(|lu| lu.solve(Mat::<Complex64>::identity(set.len(), set.len()).as_ref()))
        .ok_or_else(|| ReducedError::Eigen("defective eigenvalue above the basis".into()))?;
    // Rows of G⁻¹ W^H.
    let rows = Mat::from_fn(set.len(), ns, |a, i| {
        (0..set.len())
            .map(|b| g_inv[(a, b)] * left[(i, set[b])].conj())
            .sum::<Complex64>()
    });
    for (a, &k) in set.iter().enumerate() {
        let lam = eig.values[k];
        for c in 0..ns {
            let wc = rows[(a, c)];
            for r in 0..ns {
                let p = eig.right[(r, k)] * wc;
                out.projector[(r, c)] += weight * p.re;
                out.a_part[(r, c)] += weight * (p * lam).re;
                out.pseudo_inverse[(r, c)] += weight * (p / lam).re;
            }
        }
    }
    Ok(())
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

    /// Two identical copies of [`two_modes`], mixed by a rotation so that neither is aligned
    /// with the coordinates: the unstable 5 kHz eigenvalue is exactly double.
    fn two_copies() -> StateSpace {
        let one = two_modes();
        let (k1, c1) = (
            one.a.as_ref().submatrix(2, 0, 2, 2).to_owned(),
            one.a.as_ref().submatrix(2, 2, 2, 2).to_owned(),
        );
        let (cs, sn) = (0.6f64, 0.8f64);
        // R mixes DOF 1 with 3 and 2 with 4; R is orthogonal, so M = I stays the identity.
        let r = Mat::from_fn(4, 4, |i, j| match (i, j) {
            (0, 0) | (1, 1) | (2, 2) | (3, 3) => cs,
            (0, 2) | (1, 3) => -sn,
            (2, 0) | (3, 1) => sn,
            _ => 0.0,
        });
        let block =
            |b: &Mat<f64>| Mat::from_fn(4, 4, |i, j| if i / 2 == j / 2 { b[(i % 2, j % 2)] } else { 0.0 });
        let rot =
            |b: &Mat<f64>| dense::mul(dense::mul(r.as_ref(), block(b).as_ref()).as_ref(), r.transpose());
        let (k, c) = (rot(&k1), rot(&c1));
        let a = Mat::from_fn(8, 8, |i, j| match (i < 4, j < 4) {
            (true, true) => 0.0,
            (true, false) => f64::from(u8::from(j - 4 == i)),
            (false, true) => k[(i - 4, j)],
            (false, false) => c[(i - 4, j - 4)],
        });
        let b = Mat::from_fn(8, 1, |i, _| [0.0, 0.0, 0.0, 0.0, 1.0, 0.5, -0.3, 0.2][i]);
        let cy = Mat::from_fn(1, 8, |_, j| [1.0, 2.0, -1.0, 0.5, 0.0, 0.0, 0.0, 0.0][j]);
        let d = Mat::from_fn(1, 1, |_, _| 0.25);
        StateSpace::from_matrices(a, b, cy, d, one.omega_scale)
    }

    /// With the dropped eigenvalue repeated, P_D is still a projector, annihilates the retained
    /// eigenvectors, and the truncated A has the retained eigenvalues and zeros only (no spurious
    /// growth left by a sum of rank-one terms that is no projector).
    #[test]
    fn a_repeated_dropped_eigenvalue_gives_a_projector() {
        let full = two_copies();
        let eig = full.eigen(true).unwrap();
        let p = dropped_above(&eig, 1000.0).unwrap();
        assert_eq!(p.count, 4);
        let pp = dense::mul(p.projector.as_ref(), p.projector.as_ref());
        let mut defect = pp.clone();
        dense::axpy(&mut defect, -1.0, &p.projector);
        assert!(
            defect.norm_l2() < 1e-10 * p.projector.norm_l2(),
            "|P² − P| = {:e}, |P| = {:e}",
            defect.norm_l2(),
            p.projector.norm_l2()
        );
        let mut cut = two_copies();
        cut.truncate_above(1000.0).unwrap();
        let before = eigenvalues(&full.a);
        let after = eigenvalues(&cut.a);
        let low: Vec<_> = before.iter().filter(|l| l.norm() < 2.0 * PI * 1000.0).collect();
        assert_eq!(low.len(), 4);
        for l in &low {
            let kept = after
                .iter()
                .map(|m| (m - *l).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(kept < 1e-8 * l.norm(), "{l} lost: {after:?}");
        }
        let zeros = after
            .iter()
            .filter(|m| m.norm() < 1e-6 * 2.0 * PI * 1000.0)
            .count();
        assert_eq!(zeros, 4, "{after:?}");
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
