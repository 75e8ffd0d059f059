//! Step-by-step simulation of the reduced dynamics for the FMU, with the work of each parameter
//! point (state-space form, spectrum, modal form) kept for the points seen most recently.
//!
//! A co-simulation master changes μ, `sliding` or a tunable parameter between steps; a braking
//! run typically returns to a few points again and again (dry and wet patches, the wheels sliding
//! or rolling). Preparing a point costs one eigen-solve of the state matrix (seconds on the
//! default model), returning to a kept point only the transfer of the state into its modal
//! coordinates (O(N²)). Points without sliding are one point whatever μ is: the friction
//! coupling is off.
//!
//! A point that differs from the current one in `mu`, `sliding` or `wheel_load` alone and is not
//! kept is a contact update of a frictionless base at the same track
//! ([`crate::reduced::contact_update`]): its spectrum and its truncated dynamics come from the
//! update's roots and the state is held in the base's modal coordinates
//! ([`ContactDynamics`]), so that a master that changes μ at every step pays an update per step,
//! not an eigen-solve. The base is built at the first such change (once per track); a point
//! whose update is refused is prepared in full. An update held for [`BUILD_FROM`] steps starts
//! building its modal form ([`UpdateModalForm`], checked against the series when built) on a
//! thread of its own; the state enters it at step [`SERIES_STEPS`], over [`ENTRY_STEPS`] more,
//! and from then on a step costs O(N) with no series.

use super::contact_update::{same_track, ContactBase, ContactDynamics, UpdateModalForm};
use super::dynamics::{Discretization, StateSpace};
use super::isolate::{isolated, Background};
use super::modal_step::{ModalForm, ModalState, ModalStep};
use super::spectrum::{spectrum_from, ReducedSpectrum};
use super::{ReducedError, ReducedModel};
use crate::model::Parameters;
use num_complex::Complex64;
use std::sync::Arc;

/// Relative difference below which two step sizes share one discretization.
const SAME_STEP: f64 = 1e-9;
/// At most this many points are kept besides the current one …
const KEPT_POINTS: usize = 8;
/// … and no more than this memory (bytes) in all, by [`footprint`].
const KEPT_BYTES: usize = 512 << 20;
/// Contact updates kept besides the current point (each a few MB on the default model: the
/// removed roots' vectors and the inputs, O(N) columns).
const KEPT_UPDATES: usize = 8;
/// Steps by the Taylor series at one contact update after which it steps in its modal form. The
/// form is built on a thread of its own from step [`BUILD_FROM`] on, beside the series, and
/// taken at this step whether or not it is ready (waiting for it if need be), so that the
/// results do not depend on timing. Beside the series the build costs about 500 series steps
/// on the default model (0.12–0.15 s against 0.21–0.3 ms; alone it takes 0.08–0.12 s, the two
/// threads share the memory bus; about 50 on the 40-coordinate synthetic model).
const SERIES_STEPS: usize = 1024;
/// Series steps at one contact update after which its modal form starts building: a point held
/// for fewer costs nothing, one held longer one thread's build beside its steps.
const BUILD_FROM: usize = 16;
/// Steps over which the state enters a built modal form: its coordinates (a product with all
/// R left vectors, 31 MB on the default model, 2–3 ms) are computed a share per step from the
/// state of the first, while the series goes on; the last share's step advances them through
/// the steps since and steps in the form instead of the series.
const ENTRY_STEPS: usize = 32;
/// The modal forms of kept updates are kept within this memory (bytes; two R × 2N complex
/// matrices each, 62 MB on the default model), the most recently used first: a return to a
/// point held before then enters its form instead of building it again.
const KEPT_FORM_BYTES: usize = 256 << 20;

/// How the state is held between steps.
#[derive(Clone, Debug)]
enum Held {
    /// In the state coordinates x = [q; q̇].
    Physical(Vec<f64>),
    /// In the coordinates of the current point's [`ModalForm`].
    Modal(ModalState),
    /// In the modal coordinates of the contact base (all 2N, conjugates included).
    Base(Vec<Complex64>),
    /// In the coordinates of the current contact update's [`UpdateModalForm`].
    Roots(Vec<Complex64>),
}

/// The stepping method of one parameter point.
#[derive(Clone, Debug)]
enum Stepper {
    /// Diagonal modal update (and a small block), see [`super::modal_step`].
    Modal(Box<ModalForm>, Option<ModalStep>),
    /// Dense $\Phi$, $\Gamma$: used when the modal decomposition fails (the reason).
    Dense(Option<Discretization>, String),
}

/// What one parameter point needs for stepping and outputs.
#[derive(Clone, Debug)]
struct Prepared {
    /// The point with μ set to 0 when the wheels do not slide (see [`friction_key`]).
    key: Parameters,
    state_space: StateSpace,
    spectrum: ReducedSpectrum,
    stepper: Stepper,
}

impl Prepared {
    fn compute(model: &ReducedModel, point: &Parameters) -> Result<Prepared, ReducedError> {
        isolated(|| {
            let mut ss = StateSpace::new(model, point)?;
            let eig = ss.eigen(true)?;
            let spectrum = spectrum_from(&eig, model.size(), model.band_hz);
            ss.truncate_with(&eig, model.nominal.basis_hz)?;
            let stepper = match ModalForm::new(&ss, &eig, model.nominal.basis_hz) {
                Ok(form) => Stepper::Modal(Box::new(form), None),
                Err(e) => Stepper::Dense(None, e.to_string()),
            };
            Ok(Prepared {
                key: friction_key(point),
                state_space: ss,
                spectrum,
                stepper,
            })
        })
    }
}

/// `point` as the simulator compares points: without sliding, μ does not enter the dynamics.
fn friction_key(point: &Parameters) -> Parameters {
    let mut key = point.clone();
    if key.sliding == 0.0 {
        key.mu = 0.0;
    }
    key
}

/// Memory of one prepared point of a model with N coordinates (bytes), an upper estimate: the
/// state matrix and the removed-subspace projector ((2N)² reals each), the mass factor (N²), the
/// right and left modal vectors (2N × N complex each) and the band's mode vectors (≤ N × N
/// complex).
fn footprint(n: usize) -> usize {
    (2 * 4 * 8 + 8 + 2 * 2 * 16 + 16) * n * n
}

/// A current point reached by a contact update of the base.
#[derive(Clone, Debug)]
struct Updated {
    key: Parameters,
    dynamics: Arc<ContactDynamics>,
    /// The step size of the first step of this visit, with which the modal form is checked
    /// (the same whenever and wherever it is built).
    first_h: Option<f64>,
    /// Steps taken by the Taylor series since the point became current.
    series_steps: usize,
    /// The held base coordinates are the end of a series step of these dynamics, their removed
    /// part projected out already (the next step need not project them first).
    projected: bool,
    form: UpdateForm,
    /// The entry into the built form under way.
    entry: Option<Entry>,
}

impl Updated {
    /// Starts building the modal form on a thread of its own, checked with steps of `h` (s).
    fn start_build(&mut self, model: &ReducedModel, base: &Arc<ContactBase>, h: f64) {
        if let Ok(inputs) = base.form_inputs(model, &self.key) {
            let (base, dynamics) = (Arc::clone(base), Arc::clone(&self.dynamics));
            self.form = UpdateForm::Building(Background::spawn(move || {
                base.modal_form_of(&inputs, &dynamics, h)
            }));
        }
    }

    /// Makes the modal form built or refused: the build under way taken (waiting for it), or
    /// the form built here when none was started. Returns whether a form was built or refused
    /// by this call.
    fn take_form(&mut self, model: &ReducedModel, base: &ContactBase, h: f64) -> bool {
        self.form = match std::mem::replace(&mut self.form, UpdateForm::Pending) {
            UpdateForm::Pending => {
                let (key, dynamics) = (&self.key, self.dynamics.as_ref());
                match isolated(|| base.modal_form(model, key, dynamics, h)) {
                    Ok(form) => UpdateForm::Built(Box::new(form)),
                    Err(e) => UpdateForm::Refused(e.to_string()),
                }
            }
            UpdateForm::Building(job) => UpdateForm::from_build(job.join()),
            done => {
                self.form = done;
                return false;
            }
        };
        true
    }
}

/// The state entering an update's modal form over [`ENTRY_STEPS`] steps.
#[derive(Clone, Debug)]
struct Entry {
    /// The base coordinates at the first step of the entry …
    start: Vec<Complex64>,
    /// … their modal coordinates computed so far …
    zeta: Vec<Complex64>,
    /// … and the inputs (m) and step sizes (s) of the steps since.
    since: Vec<(Vec<f64>, f64)>,
}

/// The modal form of an update, built after [`SERIES_STEPS`] steps at it.
#[derive(Debug)]
enum UpdateForm {
    Pending,
    /// Being built on a thread of its own.
    Building(Background<Result<UpdateModalForm, ReducedError>>),
    Built(Box<UpdateModalForm>),
    /// It failed its check (the reason): the point steps by the series.
    Refused(String),
}

impl Clone for UpdateForm {
    /// A form being built is pending in the copy, which builds its own (the same form) when it
    /// needs it.
    fn clone(&self) -> Self {
        match self {
            UpdateForm::Pending | UpdateForm::Building(_) => UpdateForm::Pending,
            UpdateForm::Built(form) => UpdateForm::Built(form.clone()),
            UpdateForm::Refused(why) => UpdateForm::Refused(why.clone()),
        }
    }
}

impl UpdateForm {
    /// The form of a build's result, or why there is none.
    fn from_build(built: std::thread::Result<Result<UpdateModalForm, ReducedError>>) -> UpdateForm {
        match built {
            Ok(Ok(form)) => UpdateForm::Built(Box::new(form)),
            Ok(Err(e)) => UpdateForm::Refused(e.to_string()),
            Err(_) => UpdateForm::Refused("the modal form's build failed".into()),
        }
    }

    fn is_building(&self) -> bool {
        matches!(self, UpdateForm::Building(job) if !job.is_finished())
    }
}

/// Advances the reduced dynamics step by step, keeping the state-space form, spectrum and
/// stepping method of the current point and of the points seen last, and the discretization per
/// (point, h). The state is held inside (in modal coordinates while the point stays the same),
/// so that a step costs O(N) work.
#[derive(Clone, Debug)]
pub struct Simulator {
    /// The current point when it was prepared in full …
    current: Option<Prepared>,
    /// … or when it is a contact update of `base`.
    updated: Option<Updated>,
    /// Updates of `base` seen before the current point, the most recently used last.
    kept_updates: Vec<Updated>,
    /// Points prepared before the current one, the most recently used last.
    kept: Vec<Prepared>,
    held: Held,
    /// Whether contact changes go through updates of a base.
    updates: bool,
    base: Option<Arc<ContactBase>>,
    /// A point at whose track a base could not be built (not tried again there).
    failed_base: Option<Parameters>,
    /// Modal forms of updates built so far (a diagnostic).
    forms_built: usize,
    /// Whether modal forms are built on a thread of their own beside the steps (else at the
    /// step that enters them).
    background: bool,
}

impl Default for Simulator {
    fn default() -> Self {
        Simulator {
            current: None,
            updated: None,
            kept_updates: Vec::new(),
            kept: Vec::new(),
            held: Held::Physical(Vec::new()),
            updates: true,
            base: None,
            failed_base: None,
            forms_built: 0,
            background: true,
        }
    }
}

impl Simulator {
    /// A simulator that steps contact changes through updates of a base.
    pub fn new() -> Simulator {
        Simulator::default()
    }

    /// A simulator that prepares every point in full (an eigen-solve of its state matrix), for
    /// comparisons.
    pub fn without_updates() -> Simulator {
        Simulator {
            updates: false,
            ..Simulator::default()
        }
    }

    /// This simulator with the modal forms of contact updates built at the step that enters
    /// them instead of beside the steps before it (the same forms and results; for comparisons).
    pub fn without_background_builds(mut self) -> Simulator {
        self.background = false;
        self
    }

    /// Whether the current point is a contact update (else it was prepared in full).
    pub fn is_update(&self) -> bool {
        self.updated.is_some()
    }

    /// Roots removed by the truncation at the current point, when it is a contact update.
    pub fn update_removed(&self) -> Option<usize> {
        self.updated.as_ref().map(|u| u.dynamics.removed())
    }

    /// Makes `point` the current point (computing it only when it is neither current nor kept)
    /// and returns its spectrum.
    pub fn prepare(
        &mut self,
        model: &ReducedModel,
        point: &Parameters,
    ) -> Result<&ReducedSpectrum, ReducedError> {
        let key = friction_key(point);
        let is_current = self.current.as_ref().is_some_and(|c| c.key == key)
            || self.updated.as_ref().is_some_and(|u| u.key == key);
        if !is_current {
            self.leave_update_form();
            if let Some(i) = self.kept.iter().position(|p| p.key == key) {
                let next = self.kept.remove(i);
                self.make_current(next, model);
            } else if let Some(updated) = self.update(model, &key) {
                // The held state enters the base's coordinates (it may be there already).
                if !matches!(self.held, Held::Base(_)) {
                    let x = self.state();
                    if let Some(base) = self.base.as_ref() {
                        self.held = Held::Base(base.coordinates(model, &x)?);
                    }
                }
                if let Some(old) = self.current.take() {
                    self.keep(old, model.size());
                }
                if let Some(old) = self.updated.replace(updated) {
                    self.keep_update(old);
                }
            } else {
                let next = Prepared::compute(model, point)?;
                self.make_current(next, model);
            }
        }
        if let (Some(u), Held::Physical(x), Some(base)) = (&mut self.updated, &self.held, &self.base) {
            if !x.is_empty() {
                self.held = Held::Base(base.coordinates(model, x)?);
                u.projected = false;
            }
        }
        match (&self.updated, &self.current) {
            (Some(u), _) => Ok(u.dynamics.spectrum()),
            (None, Some(c)) => Ok(&c.spectrum),
            (None, None) => Err(ReducedError::Eigen("no spectrum".into())),
        }
    }

    /// Moves a state held in the current update's modal form to the base's coordinates.
    fn leave_update_form(&mut self) {
        if let (Held::Roots(zeta), Some(u)) = (&self.held, &mut self.updated) {
            if let UpdateForm::Built(form) = &u.form {
                self.held = Held::Base(form.base_coordinates(zeta));
                u.projected = false;
            }
        }
    }

    /// How the current contact update steps: `Some(Ok(roots))` in its modal form of that many
    /// roots, `Some(Err(why))` by the Taylor series (not yet built, or why it was refused), None
    /// when the point is not an update.
    pub fn update_form(&self) -> Option<Result<usize, String>> {
        self.updated.as_ref().map(|u| match &u.form {
            UpdateForm::Built(form) => Ok(form.roots()),
            UpdateForm::Pending | UpdateForm::Building(_) => {
                Err(format!("{} of {SERIES_STEPS} series steps taken", u.series_steps))
            }
            UpdateForm::Refused(why) => Err(why.clone()),
        })
    }

    /// Whether the state is held in the current contact update's modal form (it steps there).
    pub fn in_update_form(&self) -> bool {
        matches!(self.held, Held::Roots(_))
    }

    /// How many modal forms of updates were built (or tried and refused) so far.
    pub fn update_forms_built(&self) -> usize {
        self.forms_built
    }

    /// Makes the prepared point `next` current, the held state leaving the old point's
    /// coordinates first.
    fn make_current(&mut self, next: Prepared, model: &ReducedModel) {
        self.held = Held::Physical(self.state());
        if let Some(old) = self.updated.take() {
            self.keep_update(old);
        }
        if let Some(old) = self.current.replace(next) {
            self.keep(old, model.size());
        }
    }

    /// The contact update to `key` when it differs from the current point in contact
    /// parameters alone (building the base at the first such change), or None.
    fn update(&mut self, model: &ReducedModel, key: &Parameters) -> Option<Updated> {
        let from = match (&self.updated, &self.current) {
            (Some(u), _) => &u.key,
            (None, Some(c)) => &c.key,
            (None, None) => return None,
        };
        if !self.updates || !same_track(from, key) {
            return None;
        }
        if let Some(i) = self.kept_updates.iter().position(|u| u.key == *key) {
            return Some(self.kept_updates.remove(i));
        }
        if !self.base.as_ref().is_some_and(|b| b.covers(key)) {
            if self.failed_base.as_ref().is_some_and(|f| same_track(f, key)) {
                return None;
            }
            match isolated(|| model.contact_base(key)) {
                Ok(base) => {
                    self.base = Some(Arc::new(base));
                    self.kept_updates.clear();
                }
                Err(_) => {
                    self.failed_base = Some(key.clone());
                    return None;
                }
            }
        }
        let base = self.base.as_ref()?;
        let previous = self.updated.as_ref().map(|u| u.dynamics.as_ref());
        let dynamics = isolated(|| base.dynamics(model, key, previous)).ok()?;
        Some(Updated {
            key: key.clone(),
            dynamics: Arc::new(dynamics),
            first_h: None,
            series_steps: 0,
            projected: false,
            form: UpdateForm::Pending,
            entry: None,
        })
    }

    /// Adds `old` to the kept updates, dropping the least recently used beyond [`KEPT_UPDATES`],
    /// and the modal forms of the least recently used beyond [`KEPT_FORM_BYTES`]. A point that
    /// becomes current again counts its series steps afresh before it enters its form.
    fn keep_update(&mut self, mut old: Updated) {
        old.series_steps = 0;
        old.projected = false;
        old.first_h = None;
        old.entry = None;
        self.kept_updates.push(old);
        if self.kept_updates.len() > KEPT_UPDATES {
            self.kept_updates.remove(0);
        }
        let mut bytes = 0;
        for kept in self.kept_updates.iter_mut().rev() {
            if let UpdateForm::Built(form) = &kept.form {
                bytes += form.bytes();
                if bytes > KEPT_FORM_BYTES {
                    kept.form = UpdateForm::Pending;
                }
            }
        }
    }

    /// Adds `old` to the kept points, dropping the least recently used beyond the limits.
    fn keep(&mut self, old: Prepared, n: usize) {
        let limit = KEPT_POINTS.min(KEPT_BYTES / footprint(n).max(1));
        self.kept.push(old);
        while self.kept.len() > limit {
            self.kept.remove(0);
        }
    }

    /// How many points are kept besides the current one.
    pub fn kept_points(&self) -> usize {
        self.kept.len()
    }

    /// The state-space form of the current point, if prepared.
    pub fn state_space(&self) -> Option<&StateSpace> {
        self.current.as_ref().map(|c| &c.state_space)
    }

    /// Whether the current point steps in modal coordinates (true) or with the dense Φ.
    pub fn is_modal(&self) -> bool {
        matches!(self.stepper(), Some(Stepper::Modal(..)))
    }

    fn stepper(&self) -> Option<&Stepper> {
        self.current.as_ref().map(|c| &c.stepper)
    }

    /// Sizes (modal coordinates, block dimension) of the current point's modal form, or why the
    /// point steps with the dense Φ instead.
    pub fn modal_sizes(&self) -> Result<(usize, usize), String> {
        match self.stepper() {
            Some(Stepper::Modal(form, _)) => Ok(form.sizes()),
            Some(Stepper::Dense(_, why)) => Err(why.clone()),
            None => Err("not prepared".into()),
        }
    }

    /// Sets the state x = [q; q̇].
    pub fn set_state(&mut self, x: Vec<f64>) {
        self.held = Held::Physical(x);
    }

    /// The state x = [q; q̇].
    pub fn state(&self) -> Vec<f64> {
        match (&self.held, self.stepper()) {
            (Held::Physical(x), _) => x.clone(),
            (Held::Modal(s), Some(Stepper::Modal(form, _))) => form.state(s),
            (Held::Base(eta), _) => self.base.as_ref().map_or_else(Vec::new, |b| b.state(eta)),
            (Held::Roots(zeta), _) => match (&self.updated, &self.base) {
                (
                    Some(Updated {
                        form: UpdateForm::Built(form),
                        ..
                    }),
                    Some(b),
                ) => b.state(&form.base_coordinates(zeta)),
                _ => Vec::new(),
            },
            // Modal coordinates exist only with their form.
            (Held::Modal(_), _) => Vec::new(),
        }
    }

    /// One exact step of size `h` with inputs `r` held constant, at `point`. Returns false, and
    /// keeps the state, when the new state would not be finite (an unstable response that
    /// outgrew floating point).
    pub fn step(
        &mut self,
        model: &ReducedModel,
        point: &Parameters,
        r: &[f64],
        h: f64,
    ) -> Result<bool, ReducedError> {
        self.prepare(model, point)?;
        // Importers compute the step as the difference of two communication points, so a
        // nominally constant step jitters by rounding (fmpy: ~1e-16 s): a step within
        // `SAME_STEP` (relative) of the cached one reuses its discretization (the error,
        // of order SAME_STEP·h·|λ|, is far below the model's accuracy).
        let same = |cached: f64| (cached - h).abs() <= SAME_STEP * h.abs();
        if self.updated.is_some() {
            return self.step_update(model, r, h);
        }
        let Some(current) = self.current.as_mut() else {
            return Err(ReducedError::Eigen("not prepared".into()));
        };
        match &mut current.stepper {
            Stepper::Modal(form, step) => {
                if !step.as_ref().is_some_and(|d| same(d.h)) {
                    *step = Some(isolated(|| form.discretize(h))?);
                }
                let Some(step) = step.as_ref() else {
                    return Err(ReducedError::Eigen("no discretization".into()));
                };
                let mut s = match &self.held {
                    Held::Modal(s) => s.clone(),
                    Held::Physical(x) => form.coordinates(x),
                    Held::Base(eta) => {
                        form.coordinates(&self.base.as_ref().map_or_else(Vec::new, |b| b.state(eta)))
                    }
                    // The update's coordinates leave with it (`make_current`).
                    Held::Roots(_) => {
                        return Err(ReducedError::Eigen(
                            "update coordinates without the update".into(),
                        ))
                    }
                };
                step.advance(&mut s, r);
                if !s.is_finite() {
                    return Ok(false);
                }
                self.held = Held::Modal(s);
            }
            Stepper::Dense(discrete, _) => {
                if !discrete.as_ref().is_some_and(|d| same(d.h)) {
                    let ss = &current.state_space;
                    *discrete = Some(isolated(|| ss.discretize(h))?);
                }
                let Some(d) = discrete.as_ref() else {
                    return Err(ReducedError::Eigen("no discretization".into()));
                };
                let Held::Physical(x) = &self.held else {
                    return Err(ReducedError::Eigen("modal state without a modal form".into()));
                };
                let next = d.step(x, r);
                if next.iter().any(|v| !v.is_finite()) {
                    return Ok(false);
                }
                self.held = Held::Physical(next);
            }
        }
        Ok(true)
    }

    /// One step at the current contact update: by the Taylor series for its first
    /// [`SERIES_STEPS`] steps since it became current, and [`ENTRY_STEPS`] more while the state
    /// enters its modal form, then in the form (built beside the series, or kept from an
    /// earlier visit). A state set from outside enters the form again the same way.
    fn step_update(&mut self, model: &ReducedModel, r: &[f64], h: f64) -> Result<bool, ReducedError> {
        let (Some(updated), Some(base)) = (self.updated.as_mut(), self.base.as_ref()) else {
            return Err(ReducedError::Eigen("an update without its base".into()));
        };
        if let (UpdateForm::Built(form), Held::Roots(zeta)) = (&mut updated.form, &mut self.held) {
            return Ok(form.step(zeta, r, h));
        }
        let Held::Base(eta) = &mut self.held else {
            return Err(ReducedError::Eigen("an update without base coordinates".into()));
        };
        let first_h = *updated.first_h.get_or_insert(h);
        let continued = updated.projected;
        // The entry's last share: the coordinates are completed and advanced through the steps
        // since its start, and this step is taken in the form.
        let last_share = |form: &UpdateModalForm, entry: &Entry| {
            form.roots() - entry.zeta.len() <= form.roots().div_ceil(ENTRY_STEPS)
        };
        if continued
            && matches!((&updated.form, &updated.entry), (UpdateForm::Built(f), Some(e)) if last_share(f, e))
        {
            if let (UpdateForm::Built(form), Some(entry)) = (&mut updated.form, updated.entry.take()) {
                let Entry {
                    start,
                    mut zeta,
                    since,
                } = entry;
                zeta.extend(form.coordinate_rows(&start, zeta.len()..form.roots()));
                // A state that would not be finite in the form stays with the series.
                if since.iter().all(|(r, h)| form.step(&mut zeta, r, *h)) && form.step(&mut zeta, r, h) {
                    self.held = Held::Roots(zeta);
                    return Ok(true);
                }
            }
        }
        if !updated.dynamics.step(eta, r, h, continued)? {
            return Ok(false);
        }
        updated.projected = true;
        updated.series_steps += 1;
        // One build at a time: another update's that still runs defers this one (asked last,
        // so that a step with nothing to start looks at no other update).
        if self.background
            && updated.series_steps >= BUILD_FROM
            && matches!(updated.form, UpdateForm::Pending)
            && !self.kept_updates.iter().any(|u| u.form.is_building())
        {
            updated.start_build(model, base, first_h);
        }
        if updated.series_steps < SERIES_STEPS {
            return Ok(true);
        }
        if updated.take_form(model, base, first_h) {
            self.forms_built += 1;
        }
        let UpdateForm::Built(form) = &mut updated.form else {
            // Refused: the point steps by the series.
            return Ok(true);
        };
        // The entry starts afresh (at the state after this step) whenever the state came from
        // elsewhere; a share of the coordinates is computed at each step after.
        match updated.entry.as_mut() {
            Some(entry) if continued => {
                entry.since.push((r.to_vec(), h));
                let (done, share) = (entry.zeta.len(), form.roots().div_ceil(ENTRY_STEPS));
                entry
                    .zeta
                    .extend(form.coordinate_rows(&entry.start, done..done + share));
            }
            _ => {
                updated.entry = Some(Entry {
                    start: eta.clone(),
                    zeta: Vec::with_capacity(form.roots()),
                    since: Vec::new(),
                })
            }
        }
        Ok(true)
    }

    /// Contact force fluctuations ΔN at the held state and inputs `r` for the current point.
    pub fn outputs(&self, r: &[f64]) -> Vec<f64> {
        if let (Some(u), Held::Base(eta)) = (&self.updated, &self.held) {
            return u.dynamics.outputs(eta, r);
        }
        if let (Some(u), Held::Roots(zeta)) = (&self.updated, &self.held) {
            if let UpdateForm::Built(form) = &u.form {
                return form.outputs(zeta, r);
            }
        }
        match (&self.held, self.current.as_ref()) {
            (Held::Modal(s), Some(c)) => match &c.stepper {
                Stepper::Modal(form, _) => form.outputs(s, r),
                Stepper::Dense(..) => vec![0.0; r.len()],
            },
            (Held::Physical(x), Some(c)) if !x.is_empty() => c.state_space.outputs(x, r),
            _ => vec![0.0; r.len()],
        }
    }
}
