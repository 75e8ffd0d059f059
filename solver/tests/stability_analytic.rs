//! Known answers: one-DOF damped oscillator, the Hoffmann two-DOF mode-coupling
//! oscillator (flutter threshold μ_c, merged frequency), near-coalescence flag at μ_c.

mod stability_common;
use faer::Mat;
use stability_common::*;
use wheelrail_solver::stability::{
    complex_modes, effective_damping_ratio, sensitivity_dense, solve_qep, DenseDerivative, QuadraticSystem,
    Sensitivity, SensitivityOptions,
};

#[test]
fn one_dof_gives_analytic_eigenvalue_and_damping_ratio() {
    let (m, wn, zv) = (2.0, 20.0, 0.01);
    let (c, k) = (2.0 * zv * wn * m, wn * wn * m);
    let one = |v: f64| sparse(&Mat::from_fn(1, 1, |_, _| v));
    let (ms, cs, ks, kf) = (one(m), one(c), one(k), sparse(&Mat::zeros(1, 1)));
    let sys = QuadraticSystem {
        m: &ms,
        c: &cs,
        k: &ks,
        kf: &kf,
    };
    let basis = Mat::<f64>::identity(1, 1);
    let modes = complex_modes(&sys, basis.as_ref(), (0.1, 100.0), faer::Par::Seq).unwrap();
    assert_eq!(modes.modes.len(), 1);
    let md = &modes.modes[0];
    let want = faer::c64::new(-zv * wn, wn * (1.0 - zv * zv).sqrt());
    assert!(
        (md.lambda - want).norm() <= 1e-13 * wn,
        "{:?} vs {want:?}",
        md.lambda
    );
    let zeta = 2.0 * zv / (1.0 - zv * zv).sqrt();
    assert!((md.effective_damping_ratio - zeta).abs() <= 1e-12);
    assert!((md.effective_damping_ratio - 0.0200010).abs() < 1e-7);
    assert!(!md.unstable && md.residual < 1e-14);
    assert!((md.frequency_hz - want.im / (2.0 * std::f64::consts::PI)).abs() < 1e-12);
    assert!((effective_damping_ratio(want) - zeta).abs() < 1e-14);
}

struct Hoffmann {
    m: f64,
    c: f64,
    k11: f64,
    k12: f64,
    k22: f64,
    k3: f64,
}

impl Hoffmann {
    fn mu_c(&self) -> f64 {
        let (a, d) = (self.k11, self.k22 + self.k3);
        ((a - d).powi(2) + 4.0 * self.k12 * self.k12 + 2.0 * self.c * self.c * (a + d) / self.m)
            / (4.0 * self.k12 * self.k3)
    }
    /// Max Re λ over all eigenvalues at friction coefficient μ.
    fn eig(&self, mu: f64) -> Vec<wheelrail_solver::stability::QepEigen> {
        let m = Mat::from_fn(2, 2, |i, j| if i == j { self.m } else { 0.0 });
        let c = Mat::from_fn(2, 2, |i, j| if i == j { self.c } else { 0.0 });
        let k = Mat::from_fn(2, 2, |i, j| match (i, j) {
            (0, 0) => self.k11,
            (0, 1) => self.k12 - mu * self.k3,
            (1, 0) => self.k12,
            _ => self.k22 + self.k3,
        });
        solve_qep(m.as_ref(), c.as_ref(), k.as_ref()).unwrap()
    }
    fn max_re(&self, mu: f64) -> f64 {
        self.eig(mu)
            .iter()
            .map(|e| e.lambda.re)
            .fold(f64::NEG_INFINITY, f64::max)
    }
}

#[test]
fn hoffmann_flutter_threshold_is_exact() {
    for c in [0.0, 0.05, 0.3] {
        let h = Hoffmann {
            m: 1.0,
            c,
            k11: 3.0e4,
            k12: 1.0e4,
            k22: 1.0e4,
            k3: 1.2e4,
        };
        let mu_c = h.mu_c();
        let below = h.max_re(0.999 * mu_c);
        let above = h.max_re(1.001 * mu_c);
        assert!(below <= 1e-9, "c = {c}: stable below μ_c, max Re = {below}");
        assert!(above > 1e-6, "c = {c}: unstable above μ_c, max Re = {above}");
    }
}

#[test]
fn hoffmann_undamped_frequencies_merge_and_coalescence_is_flagged() {
    let h = Hoffmann {
        m: 1.0,
        c: 0.0,
        k11: 3.0e4,
        k12: 1.0e4,
        k22: 1.0e4,
        k3: 1.2e4,
    };
    let mu_c = h.mu_c();
    let (a, d) = (h.k11, h.k22 + h.k3);
    let w2 = (a + d) / (2.0 * h.m);
    let eig = h.eig(mu_c);
    let all: Vec<_> = eig.iter().map(|e| e.lambda).collect();
    let m = Mat::<f64>::identity(2, 2);
    let c = Mat::<f64>::zeros(2, 2);
    let kf = Mat::from_fn(2, 2, |i, j| if (i, j) == (0, 1) { -h.k3 } else { 0.0 });
    let d = DenseDerivative {
        dk: Some(kf.as_ref()),
        ..Default::default()
    };
    for e in &eig {
        assert!(
            ((e.lambda.im * e.lambda.im) - w2).abs() <= 1e-6 * w2,
            "merged ω² {}",
            e.lambda.im.powi(2)
        );
        let s = sensitivity_dense(
            e,
            &all,
            m.as_ref(),
            c.as_ref(),
            &d,
            &SensitivityOptions::default(),
        );
        assert!(
            matches!(s, Sensitivity::NearCoalescence { .. }),
            "flagged at μ_c: {s:?}"
        );
    }
    // Away from μ_c the same eigenvalues have trustworthy sensitivities.
    let eig = h.eig(0.5 * mu_c);
    let all: Vec<_> = eig.iter().map(|e| e.lambda).collect();
    for e in &eig {
        let s = sensitivity_dense(
            e,
            &all,
            m.as_ref(),
            c.as_ref(),
            &d,
            &SensitivityOptions::default(),
        );
        assert!(matches!(s, Sensitivity::Simple { .. }), "simple at μ_c/2: {s:?}");
    }
}
