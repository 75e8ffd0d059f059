//! Matrix exponential by scaling and squaring with the degree-13 Padé approximant
//! (Higham, SIAM J. Matrix Anal. Appl. 26 (2005) 1179–1193, Algorithm 2.3).

use super::dense::{mul, Lu};
use faer::{Mat, MatRef};

const B13: [f64; 14] = [
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
];
const THETA13: f64 = 5.371920351148152;

fn norm1(a: MatRef<'_, f64>) -> f64 {
    (0..a.ncols())
        .map(|j| (0..a.nrows()).map(|i| a[(i, j)].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

/// `Σ c_k · m_k + c_id · I`.
fn combo(n: usize, terms: &[(f64, &Mat<f64>)], c_id: f64) -> Mat<f64> {
    Mat::from_fn(n, n, |i, j| {
        let mut v = if i == j { c_id } else { 0.0 };
        for (c, m) in terms {
            v += c * m[(i, j)];
        }
        v
    })
}

/// $e^{A}$; `None` when `a` has non-finite entries or the Padé denominator is singular.
pub fn expm(a: MatRef<'_, f64>) -> Option<Mat<f64>> {
    let n = a.nrows();
    let norm = norm1(a);
    if !norm.is_finite() {
        return None;
    }
    let s = if norm > THETA13 {
        (norm / THETA13).log2().ceil() as i32
    } else {
        0
    };
    let scale = 0.5f64.powi(s);
    let a = Mat::from_fn(n, n, |i, j| a[(i, j)] * scale);
    let a2 = mul(a.as_ref(), a.as_ref());
    let a4 = mul(a2.as_ref(), a2.as_ref());
    let a6 = mul(a4.as_ref(), a2.as_ref());
    let b = &B13;
    let inner_u = combo(n, &[(b[13], &a6), (b[11], &a4), (b[9], &a2)], 0.0);
    let u_even = mul(a6.as_ref(), inner_u.as_ref());
    let u_sum = combo(n, &[(1.0, &u_even), (b[7], &a6), (b[5], &a4), (b[3], &a2)], b[1]);
    let u = mul(a.as_ref(), u_sum.as_ref());
    let inner_v = combo(n, &[(b[12], &a6), (b[10], &a4), (b[8], &a2)], 0.0);
    let v_even = mul(a6.as_ref(), inner_v.as_ref());
    let v = combo(n, &[(1.0, &v_even), (b[6], &a6), (b[4], &a4), (b[2], &a2)], b[0]);
    let p = combo(n, &[(1.0, &v), (1.0, &u)], 0.0);
    let q = combo(n, &[(1.0, &v), (-1.0, &u)], 0.0);
    let mut r = Lu::new(q.as_ref())?.solve(p.as_ref());
    for _ in 0..s {
        r = mul(r.as_ref(), r.as_ref());
    }
    Some(r)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_generator_gives_rotation() {
        // exp([[0, -w], [w, 0]] t) = [[cos, -sin], [sin, cos]], also far above θ13 (squaring).
        for t in [0.1, 3.0, 40.0] {
            let a = Mat::from_fn(2, 2, |i, j| match (i, j) {
                (0, 1) => -t,
                (1, 0) => t,
                _ => 0.0,
            });
            let e = expm(a.as_ref()).expect("finite");
            assert!((e[(0, 0)] - t.cos()).abs() < 1e-12 * (1.0 + t));
            assert!((e[(1, 0)] - t.sin()).abs() < 1e-12 * (1.0 + t));
        }
    }

    #[test]
    fn nilpotent_block_is_exact() {
        // exp([[0, 1], [0, 0]]) = [[1, 1], [0, 1]].
        let a = Mat::from_fn(2, 2, |i, j| if (i, j) == (0, 1) { 1.0 } else { 0.0 });
        let e = expm(a.as_ref()).expect("finite");
        assert!(
            (e[(0, 1)] - 1.0).abs() < 1e-15 && (e[(0, 0)] - 1.0).abs() < 1e-15 && e[(1, 0)].abs() < 1e-15
        );
    }
}
