//! Sturm counts of the sparse LDLᵀ of K − σM against dense eigenvalue counts.

mod modal_common;
use faer::sparse::Triplet;
use modal_common::*;
use wheelrail_solver::modal::{dense_generalized_symmetric, Csc, ShiftPencil, ShiftedFactor};

/// Random sparse symmetric K (indefinite allowed) and SPD M of size n.
fn random_pencil(n: usize, seed: u64) -> (Csc, Csc) {
    let mut rng = Lcg(seed);
    let mut kt = Vec::new();
    let mut mt = Vec::new();
    for i in 0..n {
        kt.push(Triplet::new(i, i, 10.0 * rng.next()));
        mt.push(Triplet::new(i, i, 4.0 + rng.next()));
        for _ in 0..3 {
            let j = (rng.next() * n as f64) as usize % n;
            if j == i {
                continue;
            }
            let (kv, mv) = (rng.next() - 0.5, 0.5 * (rng.next() - 0.5));
            for (a, b) in [(i, j), (j, i)] {
                kt.push(Triplet::new(a, b, kv));
                mt.push(Triplet::new(a, b, mv));
            }
        }
    }
    (
        Csc::try_new_from_triplets(n, n, &kt).unwrap(),
        Csc::try_new_from_triplets(n, n, &mt).unwrap(),
    )
}

#[test]
fn inertia_matches_dense_count_on_random_pencils() {
    for seed in 1..6 {
        let n = 80 + 20 * seed as usize;
        let (k, m) = random_pencil(n, seed);
        let (vals, _) = dense_generalized_symmetric(&k, &m).unwrap();
        let pencil = ShiftPencil::new(&k, &m, faer::Par::Seq).unwrap();
        for frac in [0.05, 0.3, 0.5, 0.77, 0.95] {
            let idx = (frac * n as f64) as usize;
            let sigma = 0.5 * (vals[idx] + vals[idx + 1]);
            let f = ShiftedFactor::new(&pencil, sigma).unwrap();
            let dense_count = vals.iter().filter(|&&v| v < f.sigma()).count();
            assert_eq!(f.negative_pivots(), dense_count, "seed {seed}, σ = {sigma}");
        }
    }
}

#[test]
fn shifted_solve_is_accurate_for_many_right_hand_sides() {
    let (k, m) = lattice(&[20, 20], 10.0, 0.3, 7);
    let pencil = ShiftPencil::new(&k, &m, faer::Par::Seq).unwrap();
    let f = ShiftedFactor::new(&pencil, 1.0e4).unwrap();
    let n = k.nrows();
    let b = faer::Mat::from_fn(n, 8, |i, j| ((i * 7 + j * 13) % 17) as f64 - 8.0);
    let mut x = b.clone();
    f.solve_in_place(x.as_mut()).unwrap();
    let r = k.as_ref() * x.as_ref() - (m.as_ref() * x.as_ref()) * faer::Scale(f.sigma()) - &b;
    assert!(
        r.norm_max() <= 1e-9 * b.norm_max(),
        "solve residual {}",
        r.norm_max()
    );
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let (k, _) = lattice(&[10], 1.0, 0.0, 1);
    let (_, m) = lattice(&[11], 1.0, 0.0, 1);
    assert!(ShiftPencil::new(&k, &m, faer::Par::Seq).is_err());
    let (k, m) = lattice(&[10], 1.0, 0.0, 1);
    let pencil = ShiftPencil::new(&k, &m, faer::Par::Seq).unwrap();
    assert!(ShiftedFactor::new(&pencil, f64::NAN).is_err());
    let opts = wheelrail_solver::modal::RealModeOptions::default();
    assert!(
        wheelrail_solver::modal::real_modes(&k, &m, &opts).is_err(),
        "no f_max and no count"
    );
}
