//! dλ/dp and dζ/dp against central finite differences, dense (reduced) and sparse (full).

mod stability_common;
use faer::{c64, Mat};
use stability_common::*;
use wheelrail_solver::stability::{
    complex_modes, sensitivity_dense, sensitivity_sparse, solve_qep, DenseDerivative, QuadraticSystem,
    Sensitivity, SensitivityOptions, SparseDerivative,
};

fn rand_mat(n: usize, r: &mut Lcg, sym: bool, s: f64) -> Mat<f64> {
    let a = Mat::from_fn(n, n, |_, _| s * (r.next() - 0.5));
    if sym {
        Mat::from_fn(n, n, |i, j| a[(i, j)] + a[(j, i)])
    } else {
        a
    }
}

fn zeta(l: c64) -> f64 {
    -2.0 * l.re / l.im.abs()
}

#[test]
fn dense_sensitivity_matches_finite_differences() {
    let n = 6;
    let mut r = Lcg(42);
    let [m0, c0, k0, kf] = random_system(n, 4);
    let k0 = &k0 - &kf;
    let (dm, dc, dk) = (
        rand_mat(n, &mut r, true, 0.1),
        rand_mat(n, &mut r, true, 0.5),
        rand_mat(n, &mut r, false, 50.0),
    );
    let at = |p: f64| {
        let m = &m0 + &dm * faer::Scale(p);
        let c = &c0 + &dc * faer::Scale(p);
        let k = &k0 + &dk * faer::Scale(p);
        (solve_qep(m.as_ref(), c.as_ref(), k.as_ref()).unwrap(), m, c)
    };
    let (eig, m, c) = at(0.0);
    let all: Vec<_> = eig.iter().map(|e| e.lambda).collect();
    let d = DenseDerivative {
        dm: Some(dm.as_ref()),
        dc: Some(dc.as_ref()),
        dk: Some(dk.as_ref()),
    };
    let h = 1e-5;
    let (plus, minus) = (at(h).0, at(-h).0);
    let nearest = |set: &[wheelrail_solver::stability::QepEigen], l: c64| {
        set.iter()
            .map(|e| e.lambda)
            .min_by(|a, b| (a - l).norm().total_cmp(&(b - l).norm()))
            .unwrap()
    };
    let mut checked = 0;
    for e in eig.iter().filter(|e| !e.real) {
        let s = sensitivity_dense(
            e,
            &all,
            m.as_ref(),
            c.as_ref(),
            &d,
            &SensitivityOptions::default(),
        );
        let Sensitivity::Simple { dlambda, dzeta } = s else {
            panic!("unexpected {s:?}")
        };
        let (lp, lm) = (nearest(&plus, e.lambda), nearest(&minus, e.lambda));
        let fd = (lp - lm) / (2.0 * h);
        assert!(
            (fd - dlambda).norm() <= 1e-5 * dlambda.norm().max(1e-3 * e.lambda.norm()),
            "{dlambda:?} vs FD {fd:?}"
        );
        let fdz = (zeta(lp) - zeta(lm)) / (2.0 * h);
        assert!(
            (fdz - dzeta).abs() <= 1e-5 * dzeta.abs().max(1e-6),
            "dζ {dzeta} vs FD {fdz}"
        );
        checked += 1;
    }
    assert!(checked >= 4);
}

#[test]
fn sparse_full_sensitivity_matches_finite_differences() {
    let n = 20;
    let mut r = Lcg(7);
    let [m0, c0, k0, kf] = random_system(n, 5);
    let dk = Mat::from_fn(n, n, |i, j| {
        if (i + 2 * j) % 7 == 0 {
            30.0 * (r.next() - 0.5)
        } else {
            0.0
        }
    });
    let dc = Mat::from_fn(n, n, |i, j| if i == j { 0.01 * r.next() } else { 0.0 });
    let (dks, dcs) = (sparse(&dk), sparse(&dc));
    let basis = Mat::<f64>::identity(n, n);
    let at = |p: f64| {
        let (ms, cs) = (sparse(&m0), sparse(&(&c0 + &dc * faer::Scale(p))));
        let (ks, kfs) = (sparse(&(&k0 + &dk * faer::Scale(p))), sparse(&kf));
        let sys = QuadraticSystem {
            m: &ms,
            c: &cs,
            k: &ks,
            kf: &kfs,
        };
        (
            complex_modes(&sys, basis.as_ref(), (0.0, 1e9), faer::Par::Seq).unwrap(),
            ms,
            cs,
        )
    };
    let (modes, ms, cs) = at(0.0);
    let h = 1e-5;
    let (plus, minus) = (at(h).0, at(-h).0);
    let d = SparseDerivative {
        dc: Some(&dcs),
        dk: Some(&dks),
        ..Default::default()
    };
    let nearest = |set: &[c64], l: c64| {
        *set.iter()
            .min_by(|a, b| (*a - l).norm().total_cmp(&(*b - l).norm()))
            .unwrap()
    };
    for (i, md) in modes.modes.iter().enumerate() {
        let phi = modes.full_shape(basis.as_ref(), i).unwrap();
        let psi = faer::Col::from_fn(n, |j| modes.left[i][j]);
        let s = sensitivity_sparse(
            md.lambda,
            &phi,
            &psi,
            md.condition,
            &modes.all_lambda,
            &ms,
            &cs,
            &d,
            &SensitivityOptions::default(),
        );
        let Sensitivity::Simple { dlambda, .. } = s else {
            panic!("unexpected {s:?}")
        };
        let fd = (nearest(&plus.all_lambda, md.lambda) - nearest(&minus.all_lambda, md.lambda)) / (2.0 * h);
        assert!(
            (fd - dlambda).norm() <= 1e-5 * dlambda.norm().max(1e-3 * md.lambda.norm()),
            "mode {i}: {dlambda:?} vs FD {fd:?}"
        );
    }
}
