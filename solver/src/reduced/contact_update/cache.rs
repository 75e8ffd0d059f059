//! Band eigenvalues of many parameter points through contact updates where they pay.
//!
//! A point whose track parameters (everything but `mu`, `sliding`, `wheel_load`) were seen before
//! is an update of the nearest kept base with those track parameters and nearly its wheel load (a
//! base is frictionless, at one wheel load); when there is none, one is built. A point with
//! track parameters seen for the first time, or whose update is refused (see [`super`]), is
//! solved in full for its eigenvalues alone (a sweep of a fastener parameter never repeats a
//! track, and a base costs about three times the eigenvalues-only solve).

use super::{same_track, ContactBase};
use crate::model::Parameters;
use crate::reduced::{ReducedError, ReducedModel};
use faer::c64;
use std::sync::{Arc, Mutex};

/// Bases kept, and track parameters remembered.
const KEPT_BASES: usize = 16;
const KEPT_TRACKS: usize = 64;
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
    tracks: Vec<Parameters>,
    counts: CacheCounts,
}

/// Shared by the threads that evaluate points of one reduced model.
#[derive(Default)]
pub struct ContactCache {
    state: Mutex<State>,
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

    /// The eigenvalues with Im λ > 0 in the model's band at `point`, by increasing frequency (as
    /// [`ReducedModel::band_eigenvalues`]).
    pub fn band_eigenvalues(
        &self,
        model: &ReducedModel,
        point: &Parameters,
    ) -> Result<Vec<c64>, ReducedError> {
        let (base, seen) = {
            let mut st = self.lock();
            let base = st
                .bases
                .iter()
                .filter(|b| b.covers(point) && b.load_change(point).abs() <= SAME_LOAD)
                .min_by(|a, b| a.distance(point).total_cmp(&b.distance(point)))
                .cloned();
            let seen = st.tracks.iter().any(|t| same_track(t, point));
            if !seen {
                if st.tracks.len() == KEPT_TRACKS {
                    st.tracks.remove(0);
                }
                st.tracks.push(point.clone());
            }
            (base, seen)
        };
        let base = match base {
            Some(b) => Some(b),
            None if seen => model.contact_base(point).ok().map(|new| {
                let new = Arc::new(new);
                let mut st = self.lock();
                st.counts.bases += 1;
                if st.bases.len() == KEPT_BASES {
                    st.bases.remove(0);
                }
                st.bases.push(new.clone());
                new
            }),
            None => None,
        };
        if let Some(base) = &base {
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
