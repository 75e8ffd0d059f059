//! Hertz contact between the wheel tread and the rail crown, linearized at the static wheel load.
//!
//! Curvature sums (Johnson, *Contact Mechanics*, §3.4 and §4.2): the wheel has rolling radius R_w
//! in the x–z plane and is straight across (tread treated as cylindrical); the rail is straight
//! along x with crown radius R_c across, so $A = 1/(2R_w)$, $B = 1/(2R_c)$. For a pressure
//! $p(x,y) = p_0\sqrt{1 - x^2/a^2 - y^2/b^2}$ with $a \ge b$, $e^2 = 1 - b^2/a^2$,
//! $E^* = E / (2(1-\nu^2))$ for two bodies of the same steel:
//!
//! $A = \frac{p_0 b}{E^* e^2 a^2}(K - E)$, $B = \frac{p_0 b}{E^* e^2 a^2}(\frac{a^2}{b^2}E - K)$,
//! approach $\delta = \frac{p_0 b}{E^*}K$, load $N = \frac{2}{3}\pi a b p_0$,
//!
//! with K(e), E(e) the complete elliptic integrals. Since δ ∝ N^{2/3}, the tangent stiffness is
//! $k_H = dN/d\delta = \tfrac32 N/\delta$ (N/m).

use std::f64::consts::PI;

/// The Hertz solution at one load.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hertz {
    /// Semi-axis along the direction of smaller curvature (m).
    pub a: f64,
    /// Semi-axis along the direction of larger curvature (m).
    pub b: f64,
    /// Peak pressure (Pa).
    pub p0: f64,
    /// Mutual approach of the two bodies (m).
    pub approach: f64,
    /// Tangent stiffness dN/dδ (N/m).
    pub stiffness: f64,
}

/// Complete elliptic integrals of the first and second kind, K(k) and E(k), modulus k < 1,
/// by the arithmetic–geometric mean.
pub fn elliptic_ke(k: f64) -> (f64, f64) {
    let mut a = 1.0;
    let mut g = (1.0 - k * k).sqrt();
    let mut c = k;
    let mut sum = 0.5 * c * c;
    let mut pow = 0.5;
    for _ in 0..60 {
        if c.abs() < 1e-16 {
            break;
        }
        let an = 0.5 * (a + g);
        c = 0.5 * (a - g);
        g = (a * g).sqrt();
        a = an;
        pow *= 2.0;
        sum += pow * c * c;
    }
    let kk = PI / (2.0 * a);
    (kk, kk * (1.0 - sum))
}

/// Hertz contact of two steel bodies with curvature sums `a_curv` ≤ `b_curv` (1/m) under normal
/// load `load` (N).
pub fn hertz(a_curv: f64, b_curv: f64, young: f64, poisson: f64, load: f64) -> Hertz {
    let (small, large) = if a_curv <= b_curv {
        (a_curv, b_curv)
    } else {
        (b_curv, a_curv)
    };
    let ratio = large / small;
    let e_star = young / (2.0 * (1.0 - poisson * poisson));
    // B/A as a function of the eccentricity grows monotonically from 1 (e = 0) to infinity (e → 1).
    let ratio_of = |e: f64| {
        let (k, ee) = elliptic_ke(e);
        let ab2 = 1.0 / (1.0 - e * e);
        (ab2 * ee - k) / (k - ee)
    };
    let (mut lo, mut hi) = (1e-6, 1.0 - 1e-15);
    let e = if ratio <= 1.0 + 1e-12 {
        1e-6
    } else {
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if ratio_of(mid) < ratio {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    };
    let (k, ee) = elliptic_ke(e);
    let e2 = e * e;
    // (K − E)/e², by its series where the difference cancels.
    let k_minus_e_over_e2 = if e < 1e-3 {
        PI / 4.0 * (1.0 + 0.375 * e2)
    } else {
        (k - ee) / e2
    };
    let a = (3.0 * load * k_minus_e_over_e2 / (2.0 * PI * small * e_star)).cbrt();
    let b = a * (1.0 - e2).sqrt();
    let p0 = 3.0 * load / (2.0 * PI * a * b);
    let approach = p0 * b * k / e_star;
    Hertz {
        a,
        b,
        p0,
        approach,
        stiffness: 1.5 * load / approach,
    }
}

/// Linearized contact stiffness k_H (N/m) of the model's wheels on its rail at `wheel_load`.
/// The normal load is the wheel load divided by cos(contact angle).
pub fn contact_stiffness(p: &crate::model::Parameters) -> f64 {
    let normal_load = p.wheel_load / p.contact_angle_deg.to_radians().cos();
    let rolling = 1.0 / p.wheel_diameter;
    let crown = 1.0 / (2.0 * p.crown_radius);
    hertz(rolling, crown, p.E, p.nu, normal_load).stiffness
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn elliptic_integrals_known_values() {
        let (k, e) = elliptic_ke(0.0);
        assert!((k - PI / 2.0).abs() < 1e-15 && (e - PI / 2.0).abs() < 1e-15);
        // K(1/√2) = Γ(1/4)² / (4√π); E(1/√2) = (K² + π/2)/(2K)  (Legendre's relation)
        let (k, e) = elliptic_ke(std::f64::consts::FRAC_1_SQRT_2);
        let k_ref = 3.625_609_908_221_908_f64.powi(2) / (4.0 * PI.sqrt());
        assert!((k - k_ref).abs() < 1e-13);
        assert!((e - (k * k + PI / 2.0) / (2.0 * k)).abs() < 1e-13);
    }

    #[test]
    fn sphere_reduces_to_circular_hertz() {
        // Two spheres of radius R: a = (3NR*/(4E*'))^(1/3) with R* = R/2 and E*' = E/(2(1-ν²)).
        let (r, e, nu, n) = (0.05, 2.0e11, 0.3, 1000.0);
        let h = hertz(1.0 / r, 1.0 / r, e, nu, n);
        let e_star = e / (2.0 * (1.0 - nu * nu));
        let a_ref = (3.0 * n * (r / 2.0) / (4.0 * e_star)).cbrt();
        assert!((h.a - a_ref).abs() / a_ref < 1e-5, "{} {}", h.a, a_ref);
        let delta_ref = a_ref * a_ref / (r / 2.0);
        assert!((h.approach - delta_ref).abs() / delta_ref < 1e-5);
    }

    #[test]
    fn wheel_on_crown_matches_reference_solution() {
        // physics-reference §3: 0.42 m wheel on 0.30 m crown, 75 kN: 6.26 × 5.01 mm, 1142 MPa,
        // 88.5 µm, 1.27e9 N/m.
        let h = hertz(1.0 / 0.84, 1.0 / 0.6, 2.06e11, 0.3, 75_000.0);
        assert!((h.a - 6.26e-3).abs() < 0.02e-3, "a = {}", h.a);
        assert!((h.b - 5.01e-3).abs() < 0.02e-3, "b = {}", h.b);
        assert!((h.p0 - 1142e6).abs() < 5e6, "p0 = {}", h.p0);
        assert!((h.approach - 88.5e-6).abs() < 0.5e-6, "δ = {}", h.approach);
        assert!((h.stiffness - 1.27e9).abs() < 0.01e9, "k = {}", h.stiffness);
        // The tangent stiffness is the derivative of the load–approach curve.
        let d = 1e-3 * 75_000.0;
        let up = hertz(1.0 / 0.84, 1.0 / 0.6, 2.06e11, 0.3, 75_000.0 + d).approach;
        let dn = hertz(1.0 / 0.84, 1.0 / 0.6, 2.06e11, 0.3, 75_000.0 - d).approach;
        let fd = 2.0 * d / (up - dn);
        assert!((fd - h.stiffness).abs() / h.stiffness < 1e-5);
    }
}
