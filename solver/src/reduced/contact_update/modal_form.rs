//! The modal form of a contact update's truncated dynamics, for many steps at one point: the
//! dynamics $\dot\eta = (\Lambda - BA^T)\eta + E r$ of [`super::stepping`] diagonalized by the
//! retained roots' right and left vectors, so that a step costs O(R) for R retained roots
//! instead of the Taylor series' O(N c) per term and substep.
//!
//! With the right vectors $v_k$ and the left vectors $\tilde\xi_k$ (module docs of
//! [`super::stepping`]; bi-orthonormal, $\tilde\xi_k v_l = \delta_{kl}$, by the Gram matrix of
//! each cluster of nearly equal roots), a state in the retained span is $\eta = \sum_k v_k\zeta_k$,
//! $\zeta_k = \tilde\xi_k\eta$, and over a step h with the input r held constant
//!
//! $\zeta_k \leftarrow e^{s_k h}\zeta_k + \frac{e^{s_k h} - 1}{s_k}\,\tilde\xi_k E\,r$,
//!
//! exact for piecewise-constant inputs. A real state's coordinates come in conjugates, so the
//! form keeps one root of each conjugate pair (Im s > 0) and the real roots: with
//! $S = \sum_{\rm upper} v_k\zeta_k + \tfrac12\sum_{\rm real} v_k\zeta_k$ the state is
//! $\eta_i = S_i + \bar S_{p(i)}$ (p the conjugate pole) and the contact displacements are
//! $A^T\eta = 2\,\mathrm{Re}\,A^T S$.
//!
//! Building the form costs a root's vectors per retained root, O(N c²) each, and it holds two
//! dense R × 2N matrices; it is worth it only for many steps at one point, and it is kept only
//! when it passes its check: for a test vector of the retained span, the reconstruction
//! $\sum_k v_k\tilde\xi_k\eta = \eta$, one free step and one forced step from rest agree with the
//! Taylor series of [`ContactDynamics::step`] within [`CHECK_TOL`]. Nearly defective roots (at a
//! coalescence), whose vectors are ill conditioned, fail it, and the point keeps the series.

use super::local::LocalSums;
use super::roots::{product, solve_small, Root};
use super::stepping::{biorthonormalize, ContactDynamics};
use super::{Change, ContactBase};
use crate::model::Parameters;
use crate::reduced::{ReducedError, ReducedModel};
use faer::{c64, Mat, MatMut, MatRef};
use std::f64::consts::PI;

/// Roots with |Im s| at most this share of |s| are real (their own conjugates).
const REAL_TOL: f64 = 1e-10;
/// Roots closer than this (relative) are bi-orthonormalized together: nearly equal roots of
/// different groups have vectors whose residuals, over the small distance, would leave them
/// far from bi-orthogonal.
const CLUSTER_GAP: f64 = 1e-4;
/// Steps of inverse iteration on each root's vectors, at a shift of this share of |s|.
const REFINE_STEPS: usize = 1;
const REFINE_SHIFT: f64 = 1e-8;
/// Largest relative difference of the check from the Taylor series.
pub const CHECK_TOL: f64 = 1e-8;
/// Step sizes closer than this (relative) share their factors (the error, of order
/// SAME_STEP·h·|s|, is far below the model's accuracy).
const SAME_STEP: f64 = 1e-9;
/// Below this |s h| the input gain $(e^{sh} - 1)/s$ is summed as a series (no cancellation).
const SERIES_BELOW: f64 = 1e-2;

/// The change of the contact terms at a point and the basis frequency (rad/s), for
/// [`ContactBase::modal_form_of`].
pub struct FormInputs {
    change: Change,
    cut: f64,
}

/// The retained roots' modal form of one contact update (module docs).
#[derive(Clone, Debug)]
pub struct UpdateModalForm {
    /// The kept roots s_k (one per conjugate pair, and the real ones).
    values: Vec<c64>,
    /// $v_k$ and $\tilde\xi_k$, column k of each (2N × R, column-major; the real roots' right
    /// columns halved).
    right: Vec<c64>,
    left: Vec<c64>,
    partner: Vec<usize>,
    /// $\tilde\xi_k E$ (R × c) and $A^T v_k$ (c × R, halved as `right`).
    input: Mat<c64>,
    seen: Mat<c64>,
    direct: Mat<f64>,
    k_h: f64,
    /// The step size of `decay` = $e^{s_k h}$ and `gain` = $(e^{s_k h} - 1)/s_k$.
    discrete: Option<(f64, Vec<c64>, Vec<c64>)>,
}

impl ContactBase {
    /// The modal form of `dynamics`, the update of this base at `point`, checked with steps of
    /// `h` (s); an error when a root has no vectors or the check fails.
    pub fn modal_form(
        &self,
        model: &ReducedModel,
        point: &Parameters,
        dynamics: &ContactDynamics,
        h: f64,
    ) -> Result<UpdateModalForm, ReducedError> {
        self.modal_form_of(&self.form_inputs(model, point)?, dynamics, h)
    }

    /// What [`ContactBase::modal_form`] needs of the model and the point, owned, so that the
    /// form can be built away from them (on another thread, [`crate::reduced::Simulator`]).
    pub fn form_inputs(&self, model: &ReducedModel, point: &Parameters) -> Result<FormInputs, ReducedError> {
        Ok(FormInputs {
            change: self.change(model, point)?,
            cut: 2.0 * PI * model.nominal.basis_hz,
        })
    }

    /// [`ContactBase::modal_form`] from its [`FormInputs`].
    pub fn modal_form_of(
        &self,
        inputs: &FormInputs,
        dynamics: &ContactDynamics,
        h: f64,
    ) -> Result<UpdateModalForm, ReducedError> {
        let (change, cut) = (&inputs.change, inputs.cut);
        let local = self.local_sums(change);
        let retained: Vec<&Root> = dynamics.roots.iter().filter(|r| r.value.norm() <= cut).collect();
        let is_real = |s: c64| s.im.abs() <= REAL_TOL * s.norm();
        let kept: Vec<Root> = retained
            .iter()
            .filter(|r| r.value.im > 0.0 || is_real(r.value))
            .map(|r| **r)
            .collect();
        let lower = retained
            .iter()
            .filter(|r| r.value.im < 0.0 && !is_real(r.value))
            .count();
        let upper = kept.iter().filter(|r| !is_real(r.value)).count();
        if lower != upper {
            return Err(ReducedError::Eigen(format!(
                "contact update: {upper} retained roots above the real axis and {lower} below"
            )));
        }
        let (np, count) = (self.poles(), kept.len());
        let zero = c64::new(0.0, 0.0);
        let (mut right, mut left) = (vec![zero; np * count], vec![zero; np * count]);
        // One root after the other: on the default model two threads were no faster (the
        // vectors are bound by memory), and the form is often built beside the steps.
        for (k, (v, xi)) in right
            .chunks_exact_mut(np)
            .zip(left.chunks_exact_mut(np))
            .enumerate()
        {
            let (rv, lv) = self.refined_vectors(&kept, k, &dynamics.groups, local.as_ref(), change)?;
            v.copy_from_slice(&rv);
            xi.copy_from_slice(&lv);
        }
        biorthonormalize(
            &kept,
            MatRef::from_column_major_slice(&right, np, count),
            MatMut::from_column_major_slice_mut(&mut left, np, count),
            CLUSTER_GAP,
        )?;
        for (k, column) in right.chunks_exact_mut(np).enumerate() {
            if is_real(kept[k].value) {
                column.iter_mut().for_each(|v| *v *= 0.5);
            }
        }
        let (right_view, left_view) = (
            MatRef::from_column_major_slice(&right, np, count),
            MatRef::from_column_major_slice(&left, np, count),
        );
        let form = UpdateModalForm {
            values: kept.iter().map(|r| r.value).collect(),
            input: product(left_view.transpose(), dynamics.input.as_ref()),
            seen: product(self.a.transpose(), right_view),
            right,
            left,
            partner: self.partner.clone(),
            direct: dynamics.direct.clone(),
            k_h: dynamics.k_h,
            discrete: None,
        };
        form.check(dynamics, h)?;
        Ok(form)
    }
}

impl ContactBase {
    /// The vectors `v`, `xi` of the root s after [`REFINE_STEPS`] steps of inverse iteration on
    /// $F = \Lambda - BA^T$ at σ = s + [`REFINE_SHIFT`]|s|·e^{iπ/4}: $v \leftarrow (F - \sigma I)^{-1}v$
    /// and $\xi \leftarrow \xi(F - \sigma I)^{-1}$, by the Woodbury formula with D = Λ − σI and
    /// $M = I - A^T D^{-1} B$ (c × c): $(F - \sigma I)^{-1}y = D^{-1}(y + B M^{-1}A^T D^{-1}y)$, and
    /// transposed for ξ. Each step shrinks the components along the other roots by their distance
    /// over the shift's, which the vectors' own residuals (from the small problems) do not.
    pub(super) fn refine(
        &self,
        s: c64,
        group: &[usize],
        local: Option<&LocalSums<'_>>,
        b: &Mat<c64>,
        (mut v, mut xi): (Vec<c64>, Vec<c64>),
    ) -> Result<(Vec<c64>, Vec<c64>), ReducedError> {
        let (np, nc) = (self.poles(), self.a.ncols());
        let sigma = s + c64::from_polar(REFINE_SHIFT * s.norm().max(1.0), PI / 4.0);
        let d_inv: Vec<c64> = self.lambda.iter().map(|l| (l - sigma).inv()).collect();
        // M = I + G(σ): the poles outside the group from the local expansions where they serve,
        // the group's own poles directly.
        let (rest, _) = self.rest_sums(sigma, group, local, b);
        let m = Mat::<c64>::from_fn(nc, nc, |p, q| {
            let own: c64 = group.iter().map(|&i| self.a[(i, p)] * b[(i, q)] * d_inv[i]).sum();
            c64::new(f64::from(u8::from(p == q)), 0.0) + rest[p * nc + q] - own
        });
        let mt = m.transpose().to_owned();
        let unit = |x: &mut Vec<c64>| {
            let n = x.iter().map(|z| z.norm_sqr()).sum::<f64>().sqrt();
            x.iter_mut().for_each(|z| *z /= n);
        };
        for _ in 0..REFINE_STEPS {
            // Right: t = D⁻¹v, z = M⁻¹Aᵀt, v = t + D⁻¹Bz; left likewise with A and B exchanged.
            for (x, (rows, cols, small)) in [(&mut v, (&self.a, b, &m)), (&mut xi, (b, &self.a, &mt))] {
                let t = Mat::<c64>::from_fn(np, 1, |i, _| x[i] * d_inv[i]);
                let z = solve_small(small.as_ref(), product(rows.transpose(), t.as_ref()).as_ref())?;
                let bz = product(cols.as_ref(), z.as_ref());
                for i in 0..np {
                    x[i] = t[(i, 0)] + d_inv[i] * bz[(i, 0)];
                }
                unit(x);
            }
        }
        Ok((v, xi))
    }
}

impl UpdateModalForm {
    /// Number of kept roots R.
    pub fn roots(&self) -> usize {
        self.values.len()
    }

    /// Memory held (bytes): the vectors, two R × 2N complex matrices, and the R × c tables.
    pub fn bytes(&self) -> usize {
        let c64_size = std::mem::size_of::<c64>();
        (self.right.len() + self.left.len() + self.input.nrows() * self.input.ncols() * 2) * c64_size
    }

    fn views(&self) -> (MatRef<'_, c64>, MatRef<'_, c64>) {
        let (np, count) = (self.partner.len(), self.roots());
        (
            MatRef::from_column_major_slice(&self.right, np, count),
            MatRef::from_column_major_slice(&self.left, np, count),
        )
    }

    /// The modal coordinates ζ of the base coordinates `eta` (all 2N, a real state's), whose
    /// part in the removed roots' span is dropped.
    pub fn coordinates(&self, eta: &[c64]) -> Vec<c64> {
        self.coordinate_rows(eta, 0..self.roots())
    }

    /// The coordinates ζ_k, k in `rows`, of [`UpdateModalForm::coordinates`]: $\tilde\xi_k\eta$,
    /// one column of the left vectors each, so that the entry into the form (reading all R
    /// columns, 31 MB on the default model) can be spread over several steps.
    pub fn coordinate_rows(&self, eta: &[c64], rows: std::ops::Range<usize>) -> Vec<c64> {
        let np = self.partner.len();
        rows.map(|k| {
            self.left[k * np..(k + 1) * np]
                .iter()
                .zip(eta)
                .map(|(l, e)| l * e)
                .sum()
        })
        .collect()
    }

    /// The base coordinates η (all 2N) of the modal coordinates `zeta`.
    pub fn base_coordinates(&self, zeta: &[c64]) -> Vec<c64> {
        self.base_columns(&[zeta]).remove(0)
    }

    /// [`UpdateModalForm::base_coordinates`] of several ζ in one product.
    fn base_columns(&self, zetas: &[&[c64]]) -> Vec<Vec<c64>> {
        let columns = Mat::<c64>::from_fn(self.roots(), zetas.len(), |k, j| zetas[j][k]);
        let s = product(self.views().0, columns.as_ref());
        (0..zetas.len())
            .map(|j| {
                (0..self.partner.len())
                    .map(|i| s[(i, j)] + s[(self.partner[i], j)].conj())
                    .collect()
            })
            .collect()
    }

    /// $e^{s_k h}$ and $(e^{s_k h} - 1)/s_k$ of every kept root.
    fn factors(&self, h: f64) -> (Vec<c64>, Vec<c64>) {
        (
            self.values.iter().map(|s| (s * h).exp()).collect(),
            self.values.iter().map(|&s| input_gain(s, h)).collect(),
        )
    }

    /// One step of size `h` (s) with the inputs `r` (m) held constant. Returns false, and keeps
    /// `zeta`, when the new state would not be finite.
    pub fn step(&mut self, zeta: &mut [c64], r: &[f64], h: f64) -> bool {
        // Importers compute h as a difference of communication points, so a nominally constant
        // step jitters by rounding: within SAME_STEP (relative) the factors are reused.
        if !self
            .discrete
            .as_ref()
            .is_some_and(|(cached, ..)| (cached - h).abs() <= SAME_STEP * h.abs())
        {
            let (decay, gain) = self.factors(h);
            self.discrete = Some((h, decay, gain));
        }
        match &self.discrete {
            Some((_, decay, gain)) => self.advance(zeta, r, decay, gain),
            None => false,
        }
    }

    /// `zeta` advanced with the factors of [`UpdateModalForm::factors`] (false, and `zeta` kept,
    /// when it would not be finite).
    fn advance(&self, zeta: &mut [c64], r: &[f64], decay: &[c64], gain: &[c64]) -> bool {
        let next: Vec<c64> = (0..zeta.len())
            .map(|k| {
                let forced: c64 = r.iter().enumerate().map(|(c, rc)| self.input[(k, c)] * rc).sum();
                decay[k] * zeta[k] + gain[k] * forced
            })
            .collect();
        if next.iter().any(|v| !(v.re.is_finite() && v.im.is_finite())) {
            return false;
        }
        zeta.copy_from_slice(&next);
        true
    }

    /// Contact force fluctuations ΔN (N) at the modal coordinates `zeta` and inputs `r`.
    pub fn outputs(&self, zeta: &[c64], r: &[f64]) -> Vec<f64> {
        (0..self.seen.nrows())
            .map(|o| {
                let seen: c64 = zeta.iter().enumerate().map(|(k, z)| self.seen[(o, k)] * z).sum();
                let direct: f64 = r.iter().enumerate().map(|(c, rc)| self.direct[(o, c)] * rc).sum();
                direct - self.k_h * 2.0 * seen.re
            })
            .collect()
    }

    /// The check of the module docs, with steps of `h`.
    fn check(&self, dynamics: &ContactDynamics, h: f64) -> Result<(), ReducedError> {
        let np = self.partner.len();
        let zero = c64::new(0.0, 0.0);
        let mut eta = vec![zero; np];
        for i in 0..np {
            let p = self.partner[i];
            if p >= i {
                let t = (i + 1) as f64;
                let value = c64::new(
                    (t * 0.618_033_988_75).fract() - 0.5,
                    (t * 0.414_213_562_37).fract() - 0.5,
                );
                eta[i] = if p == i { c64::new(value.re, 0.0) } else { value };
                eta[p] = eta[i].conj();
            }
        }
        dynamics.project(&mut eta);
        let nc = self.seen.nrows();
        let (none, unit) = (vec![0.0; nc], vec![1.0; nc]);
        let (decay, gain) = self.factors(h);
        let start = self.coordinates(&eta);
        let (mut free_zeta, mut forced_zeta) = (start.clone(), vec![zero; self.roots()]);
        let (mut free, mut forced) = (eta.clone(), vec![zero; np]);
        let stepped = self.advance(&mut free_zeta, &none, &decay, &gain)
            && self.advance(&mut forced_zeta, &unit, &decay, &gain)
            && dynamics.step(&mut free, &none, h, false)?
            && dynamics.step(&mut forced, &unit, h, false)?;
        if !stepped {
            return Err(ReducedError::Eigen(
                "contact update: the check's steps overflowed".into(),
            ));
        }
        let got = self.base_columns(&[&start, &free_zeta, &forced_zeta]);
        compare("the reconstruction", &got[0], &eta)?;
        compare("a free step", &got[1], &free)?;
        compare("a forced step", &got[2], &forced)?;
        let (by_form, by_series) = (
            self.outputs(&forced_zeta, &unit),
            dynamics.outputs(&forced, &unit),
        );
        let to_complex = |v: &[f64]| v.iter().map(|x| c64::new(*x, 0.0)).collect::<Vec<_>>();
        compare(
            "the forced step's outputs",
            &to_complex(&by_form),
            &to_complex(&by_series),
        )
    }
}

/// $(e^{sh} - 1)/s$, by its series where |sh| is small.
fn input_gain(s: c64, h: f64) -> c64 {
    let z = s * h;
    if z.norm() < SERIES_BELOW {
        // h Σ z^k/(k+1)!, k < 8: the remainder is below 1e-16 of the sum.
        let (mut term, mut sum) = (c64::new(1.0, 0.0), c64::new(1.0, 0.0));
        for k in 1..8 {
            term *= z / (k + 1) as f64;
            sum += term;
        }
        sum * h
    } else {
        (z.exp() - 1.0) / s
    }
}

/// An error unless `got` is within [`CHECK_TOL`] of `want` (relative, in the 2-norm).
fn compare(what: &str, got: &[c64], want: &[c64]) -> Result<(), ReducedError> {
    let norm = |v: &mut dyn Iterator<Item = c64>| v.map(|x| x.norm_sqr()).sum::<f64>().sqrt();
    let size = norm(&mut want.iter().copied());
    let error = norm(&mut got.iter().zip(want).map(|(g, w)| g - w));
    if error <= CHECK_TOL * size {
        Ok(())
    } else {
        Err(ReducedError::Eigen(format!(
            "contact update: the modal form misses {what} by {:.3e} (relative)",
            error / size
        )))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn input_gain_agrees_with_its_series_and_direct_forms_at_the_switch() {
        let h = 1e-4;
        // Just below the switch the series, just above the direct formula: each agrees with the
        // other's value at the same point.
        let series = |s: c64| -> c64 {
            let z = s * h;
            (0..12)
                .rev()
                .fold(c64::new(0.0, 0.0), |acc, k| acc * z / (k + 2) as f64 + 1.0)
                * h
        };
        let direct = |s: c64| ((s * h).exp() - 1.0) / s;
        for angle in [0.0, 1.0, 2.0, 3.0, -2.5] {
            let (below, above) = (SERIES_BELOW * (1.0 - 1e-9) / h, SERIES_BELOW * (1.0 + 1e-9) / h);
            let (b, a) = (c64::from_polar(below, angle), c64::from_polar(above, angle));
            assert!(
                (input_gain(b, h) - direct(b)).norm() <= 1e-13 * h,
                "angle {angle}, below"
            );
            assert!(
                (input_gain(a, h) - series(a)).norm() <= 1e-13 * h,
                "angle {angle}, above"
            );
        }
        // (e^z − 1)/s = h(1 + z/2 + z²/6 + z³/24 + …) for small z = s h.
        let s = c64::new(-3.0, 4.0);
        let z = s * h;
        let expected = (c64::new(1.0, 0.0) + z / 2.0 + z * z / 6.0 + z * z * z / 24.0) * h;
        assert!((input_gain(s, h) - expected).norm() <= 1e-15 * h);
        // Far from the switch the direct formula: a decaying mode's gain over a long step → 1/|Re s|.
        let decaying = c64::new(-50.0, 0.0);
        assert!((input_gain(decaying, 10.0) - c64::new(1.0 / 50.0, 0.0)).norm() < 1e-15);
    }
}
