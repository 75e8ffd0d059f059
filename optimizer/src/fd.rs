//! Sensitivities of a black-box model (an FMU, a model without derivatives) by central
//! differences.
//!
//! For each requested parameter p with value v the model is evaluated at v ± h,
//! h = `rel_step`·max(|v|, 1); each mode is matched to the perturbed spectra by MAC (nearest
//! eigenvalue without vectors), and dλ/dp = (λ₊ − λ₋)/2h. The derivative is flagged (`None`) when
//! the match is ambiguous or the one-sided differences disagree by more than `asymmetry_tol`
//! (the signature of a coalescence, where λ is not differentiable).

use crate::model::{mac, value_at, with_value, Evaluation, Mode, ModelEvalError, Point, StabilityModel};
use num_complex::Complex64;

/// Wraps a model and gives it central-difference sensitivities.
#[derive(Debug)]
pub struct FiniteDifferenceModel<M> {
    pub inner: M,
    /// Relative step. Default 1e-4.
    pub rel_step: f64,
    /// Smallest MAC of a match, and the margin it needs over the second best. Defaults 0.8, 0.2.
    pub mac_min: f64,
    pub mac_margin: f64,
    /// Largest relative disagreement of the one-sided differences. Default 0.5.
    pub asymmetry_tol: f64,
}

impl<M: StabilityModel> FiniteDifferenceModel<M> {
    pub fn new(inner: M) -> Self {
        FiniteDifferenceModel {
            inner,
            rel_step: 1e-4,
            mac_min: 0.8,
            mac_margin: 0.2,
            asymmetry_tol: 0.5,
        }
    }

    /// The mode of `e` that continues `m`, if unambiguous.
    fn find(&self, m: &Mode, e: &Evaluation) -> Option<Complex64> {
        let mut scored: Vec<(f64, Complex64)> = e
            .modes
            .iter()
            .map(|q| match (&m.vector, &q.vector) {
                (Some(a), Some(b)) => (mac(a, b), q.lambda),
                _ => (-(q.lambda - m.lambda).norm() / m.lambda.norm(), q.lambda),
            })
            .collect();
        scored.sort_by(|a, b| b.0.total_cmp(&a.0));
        let (best, lambda) = *scored.first()?;
        let second = scored.get(1).map_or(f64::NEG_INFINITY, |s| s.0);
        let with_vectors = m.vector.is_some() && best >= 0.0;
        let ok = if with_vectors {
            best >= self.mac_min && best - second >= self.mac_margin
        } else {
            // nearest eigenvalue: the second must be at least 3 times farther
            second < 3.0 * best
        };
        ok.then_some(lambda)
    }
}

impl<M: StabilityModel> StabilityModel for FiniteDifferenceModel<M> {
    fn parameter_names(&self) -> Vec<String> {
        self.inner.parameter_names()
    }

    fn default_value(&self, name: &str) -> Option<f64> {
        self.inner.default_value(name)
    }

    fn evaluate(&self, point: &Point, wrt: &[String]) -> Result<Evaluation, ModelEvalError> {
        let mut base = self.inner.evaluate(point, &[])?;
        if wrt.is_empty() {
            return Ok(base);
        }
        let mut grads: Vec<Vec<Option<Complex64>>> = vec![Vec::with_capacity(wrt.len()); base.modes.len()];
        for name in wrt {
            let v = value_at(&self.inner, point, name)?;
            let h = self.rel_step * v.abs().max(1.0);
            let plus = self.inner.evaluate(&with_value(point, name, v + h), &[])?;
            let minus = self.inner.evaluate(&with_value(point, name, v - h), &[])?;
            for (m, g) in base.modes.iter().zip(grads.iter_mut()) {
                let d = match (self.find(m, &plus), self.find(m, &minus)) {
                    (Some(lp), Some(lm)) => {
                        let (dp, dm) = ((lp - m.lambda) / h, (m.lambda - lm) / h);
                        let scale = dp.norm().max(dm.norm());
                        let tiny = 1e-9 * m.lambda.norm() / h;
                        ((dp - dm).norm() <= self.asymmetry_tol * scale + tiny).then(|| (lp - lm) / (2.0 * h))
                    }
                    _ => None,
                };
                g.push(d);
            }
        }
        for (m, g) in base.modes.iter_mut().zip(grads) {
            m.gradient = g.into_iter().collect();
        }
        Ok(base)
    }

    fn evaluations(&self) -> usize {
        self.inner.evaluations()
    }
}
