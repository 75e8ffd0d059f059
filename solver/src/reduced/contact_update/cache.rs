//! Band eigenvalues of many parameter points through contact updates where they pay.
//!
//! A base is frictionless, at one set of track parameters (everything but `mu`, `sliding`,
//! `wheel_load`) and one wheel load, and serves the points of that track within [`SAME_LOAD`] of
//! its contact stiffness. A point such a base serves is its update. When there is none, the
//! first point that needs it is solved in full for its eigenvalues alone, and the second builds
//! it (a sweep of a fastener parameter or of the wheel load never repeats a base, and a base
//! costs two to three times the eigenvalues-only solve). A point whose update is refused (see
//! [`super`]) is solved in full. A caller that knows its next points announces them
//! ([`ContactCache::expect`]): a base that two of them share is then built at the first. Threads
//! that need the base another thread is building wait for it instead of building it twice.

use super::{same_track, ContactBase};
use crate::model::Parameters;
use crate::reduced::select::DetailedMode;
use crate::reduced::{ReducedError, ReducedModel};
use faer::c64;
use std::sync::{Arc, Condvar, Mutex};

/// Bases kept (at most, and within [`KEPT_BYTES`]), and points remembered (one per base they
/// would need).
const KEPT_BASES: usize = 16;
const KEPT_BYTES: usize = 512 << 20;
const KEPT_POINTS: usize = 64;
/// Relative change of the contact stiffness within which a base serves a point; beyond, a base
/// at the point's wheel load is built (a change of k_H moves every mode that feels the contact).
const SAME_LOAD: f64 = 0.01;

/// How the points were solved.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CacheCounts {
    pub updates: usize,
    pub bases: usize,
    pub full: usize,
    /// Updates that were refused (and solved in full).
    pub refused: usize,
}

#[derive(Default)]
struct State {
    bases: Vec<Arc<ContactBase>>,
    seen_points: Vec<Parameters>,
    /// Points whose bases are being built, and points whose bases failed (not tried again).
    building: Vec<Parameters>,
    failed: Vec<Parameters>,
    counts: CacheCounts,
}

impl State {
    fn base_for(&self, point: &Parameters) -> Option<Arc<ContactBase>> {
        self.bases
            .iter()
            .filter(|b| b.covers(point) && b.load_change(point).abs() <= SAME_LOAD)
            .min_by(|a, b| a.distance(point).total_cmp(&b.distance(point)))
            .cloned()
    }

    fn is_building(&self, point: &Parameters) -> bool {
        self.building.iter().any(|b| same_base(b, point))
    }

    fn seen(&self, point: &Parameters) -> bool {
        self.seen_points.iter().any(|t| same_base(t, point))
    }

    fn remember(&mut self, point: &Parameters) {
        if !self.seen(point) {
            if self.seen_points.len() == KEPT_POINTS {
                self.seen_points.remove(0);
            }
            self.seen_points.push(point.clone());
        }
    }
}

/// Whether one base would serve both points: the same track and nearly the same wheel load.
fn same_base(a: &Parameters, b: &Parameters) -> bool {
    let load = crate::contact::contact_stiffness(a) / crate::contact::contact_stiffness(b) - 1.0;
    same_track(a, b) && load.abs() <= SAME_LOAD
}

/// Shared by the threads that evaluate points of one reduced model.
#[derive(Default)]
pub struct ContactCache {
    state: Mutex<State>,
    built: Condvar,
}

/// Takes a point off the building list when its build ends, however it ends.
struct Building<'a> {
    cache: &'a ContactCache,
    point: Parameters,
}

impl Drop for Building<'_> {
    fn drop(&mut self) {
        let mut st = self.cache.lock();
        if let Some(k) = st.building.iter().position(|b| *b == self.point) {
            st.building.remove(k);
        }
        drop(st);
        self.cache.built.notify_all();
    }
}

impl ContactCache {
    pub fn new() -> Self {
        Self::default()
    }

    pub fn counts(&self) -> CacheCounts {
        self.lock().counts
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, State> {
        // A panic elsewhere while the lock was held leaves the kept data valid: every change is
        // one push or one counter increment.
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Announces points about to be evaluated: a base that two of them would share (the same
    /// track at nearly the same wheel load) is built at the first of them. Returns the order in
    /// which to evaluate them: the points of one base together, in order of first appearance, so
    /// that threads that take contiguous shares of the list build different bases.
    pub fn expect(&self, points: &[Parameters]) -> Vec<usize> {
        let mut st = self.lock();
        let mut track_of = Vec::with_capacity(points.len());
        for (k, p) in points.iter().enumerate() {
            let first = points[..k].iter().position(|q| same_base(p, q));
            if first.is_some() {
                st.remember(p);
            }
            track_of.push(first.unwrap_or(k));
        }
        let mut order: Vec<usize> = (0..points.len()).collect();
        order.sort_by_key(|&k| (track_of[k], k));
        order
    }

    /// The base that serves `point`: a kept one, one another thread is building (waited for),
    /// or a new one when the track was seen before; `None` for a first sighting or when the
    /// build fails.
    fn base(&self, model: &ReducedModel, point: &Parameters) -> Option<Arc<ContactBase>> {
        let mut st = self.lock();
        loop {
            if let Some(base) = st.base_for(point) {
                return Some(base);
            }
            if !st.is_building(point) {
                break;
            }
            st = self.built.wait(st).unwrap_or_else(|e| e.into_inner());
        }
        let seen = st.seen(point);
        st.remember(point);
        if !seen || st.failed.iter().any(|f| same_base(f, point)) {
            return None;
        }
        st.building.push(point.clone());
        drop(st);
        let _building = Building {
            cache: self,
            point: point.clone(),
        };
        let Ok(new) = model.contact_base(point) else {
            let mut st = self.lock();
            if st.failed.len() == KEPT_POINTS {
                st.failed.remove(0);
            }
            st.failed.push(point.clone());
            return None;
        };
        let new = Arc::new(new);
        let mut st = self.lock();
        st.counts.bases += 1;
        st.bases.push(new.clone());
        let bytes = |bases: &[Arc<ContactBase>]| bases.iter().map(|b| b.footprint()).sum::<usize>();
        while st.bases.len() > KEPT_BASES || (st.bases.len() > 1 && bytes(&st.bases) > KEPT_BYTES) {
            st.bases.remove(0);
        }
        Some(new)
    }

    /// The modes in the model's band at `point` with their right vectors and dλ/dp for each of
    /// `names`, by increasing frequency (as [`ReducedModel::evaluate_detailed`]). Updates serve
    /// the modes alone and the derivatives with respect to `mu` and `wheel_load`
    /// ([`super::contact_derivatives_cover`]); other parameters take the dense solve.
    pub fn band_modes(
        &self,
        model: &ReducedModel,
        point: &Parameters,
        names: &[&str],
    ) -> Result<Vec<DetailedMode>, ReducedError> {
        let served = names.is_empty() || super::contact_derivatives_cover(names);
        if let Some(base) = served.then(|| self.base(model, point)).flatten() {
            let modes = if names.is_empty() {
                base.band_modes(model, point).map(|m| model.detailed_modes(m))
            } else {
                base.band_modes_with_derivatives(model, point, names)
            };
            match modes {
                Ok(modes) => {
                    self.lock().counts.updates += 1;
                    return Ok(modes);
                }
                Err(_) => self.lock().counts.refused += 1,
            }
        }
        let modes = model.evaluate_detailed(point, names)?;
        self.lock().counts.full += 1;
        Ok(modes)
    }

    /// The eigenvalues with Im λ > 0 in the model's band at `point`, by increasing frequency (as
    /// [`ReducedModel::band_eigenvalues`]).
    pub fn band_eigenvalues(
        &self,
        model: &ReducedModel,
        point: &Parameters,
    ) -> Result<Vec<c64>, ReducedError> {
        if let Some(base) = self.base(model, point) {
            match base.band_eigenvalues(model, point) {
                Ok(values) => {
                    self.lock().counts.updates += 1;
                    return Ok(values);
                }
                Err(_) => self.lock().counts.refused += 1,
            }
        }
        let values = model.band_eigenvalues(point)?;
        self.lock().counts.full += 1;
        Ok(values)
    }
}
