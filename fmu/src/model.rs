//! The model behind the FMU, free of FMI: values by value reference, validation of every set,
//! initialization and one communication step of the reduced dynamics. (The FMI glue in `fmi2`,
//! `fmi3` and `instance` knows nothing of the physics; this file knows nothing of FMI states.)

use crate::variables::{self, vr, Causality, VarType, Variability, Variable, TRACK_PARAMETERS};
use thiserror::Error;
use wheelrail_solver::model::Parameters;
use wheelrail_solver::reduced::{ReducedError, ReducedModel, ReducedSpectrum, Simulator};

/// What a set or step can get wrong; messages name the variable, the value and what is allowed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ModelError {
    #[error("unknown value reference {0}")]
    UnknownReference(u32),
    #[error("variable `{name}` (value reference {vr}) is of type {actual:?}, not {requested:?}")]
    WrongType {
        name: &'static str,
        vr: u32,
        actual: VarType,
        requested: VarType,
    },
    #[error("variable `{name}` cannot be set {when}: {why}")]
    NotSettable {
        name: &'static str,
        when: &'static str,
        why: &'static str,
    },
    #[error("`{name}` = {value} is not a finite number")]
    NotFinite { name: &'static str, value: f64 },
    #[error(
        "the linear response overflowed at t = {time} s (growth_index = {growth_index}): an unstable \
         mode has grown beyond what floating point holds; the state is kept at the last finite step \
         (reset, or lower initial_disturbance or the run length)"
    )]
    Overflow { time: f64, growth_index: f64 },
    #[error("`{name}` = {value} is outside its range [{min}, {max}]")]
    OutOfRange {
        name: &'static str,
        value: f64,
        min: f64,
        max: f64,
    },
    #[error("the reduced model has {0} contacts; the FMU needs 4")]
    Contacts(usize),
    #[error("{0}")]
    Reduced(#[from] ReducedError),
}

/// When a value is being set.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    /// Instantiated or initialization mode: every parameter and input.
    Setup,
    /// After initialization: inputs and tunable parameters only.
    Running,
}

/// The plain data of the model: what an FMU state holds.
#[derive(Clone, Debug, PartialEq)]
pub struct ModelData {
    pub values: Vec<f64>,
    /// The dynamic state x = [q; q̇] (2N) as of the last [`WheelRail::snapshot_data`] or
    /// [`WheelRail::restore_data`]: while the model steps, the live state is held by its simulator
    /// (in modal coordinates), and only its length is used here.
    pub x: Vec<f64>,
    pub time: f64,
    pub growth_index: f64,
}

/// The wheel–rail model of one FMU instance.
#[derive(Debug)]
pub struct WheelRail {
    reduced: ReducedModel,
    table: Vec<Variable>,
    pub data: ModelData,
    sim: Simulator,
}

impl WheelRail {
    /// A model at its start values.
    pub fn new(reduced: ReducedModel) -> Result<WheelRail, ModelError> {
        if reduced.contacts() != 4 {
            return Err(ModelError::Contacts(reduced.contacts()));
        }
        let table = variables::table(&reduced);
        let n = reduced.size();
        let data = ModelData {
            values: start_values(&table),
            x: vec![0.0; 2 * n],
            time: 0.0,
            growth_index: 0.0,
        };
        let mut sim = Simulator::new();
        sim.set_state(data.x.clone());
        Ok(WheelRail {
            reduced,
            table,
            data,
            sim,
        })
    }

    /// Back to the start values (the reduced model and its caches stay).
    pub fn reset(&mut self) {
        self.data = ModelData {
            values: start_values(&self.table),
            x: vec![0.0; 2 * self.reduced.size()],
            time: 0.0,
            growth_index: 0.0,
        };
        self.sim.set_state(self.data.x.clone());
    }

    /// The dynamic state x = [q; q̇] (2N).
    pub fn state(&self) -> Vec<f64> {
        self.sim.state()
    }

    /// A copy of the model's data with its current dynamic state (for an FMU state). The live
    /// state is re-expressed from that copy, as [`WheelRail::restore_data`] does, so that this
    /// instance and one restored from the copy continue bit for bit alike (the round trip through
    /// the state coordinates changes the modal coordinates by rounding).
    pub fn snapshot_data(&mut self) -> ModelData {
        let x = self.state();
        self.sim.set_state(x.clone());
        ModelData {
            x,
            ..self.data.clone()
        }
    }

    /// Restores data of [`WheelRail::snapshot_data`].
    pub fn restore_data(&mut self, data: ModelData) {
        self.sim.set_state(data.x.clone());
        self.data = data;
    }

    pub fn table(&self) -> &[Variable] {
        &self.table
    }

    pub fn reduced(&self) -> &ReducedModel {
        &self.reduced
    }

    fn variable(&self, r: u32, ty: VarType) -> Result<&Variable, ModelError> {
        let v = self
            .table
            .get(r as usize)
            .ok_or(ModelError::UnknownReference(r))?;
        if v.ty != ty {
            return Err(ModelError::WrongType {
                name: v.name,
                vr: r,
                actual: v.ty,
                requested: ty,
            });
        }
        Ok(v)
    }

    /// The value of `r` (Booleans 0/1).
    pub fn get(&self, r: u32, ty: VarType) -> Result<f64, ModelError> {
        self.variable(r, ty)?;
        Ok(if r == vr::TIME {
            self.data.time
        } else {
            self.data.values[r as usize]
        })
    }

    /// Sets `r` after checking causality, variability, finiteness and range.
    pub fn set(&mut self, r: u32, ty: VarType, value: f64, phase: Phase) -> Result<(), ModelError> {
        let v = self.variable(r, ty)?;
        let name = v.name;
        match (v.causality, v.variability, phase) {
            (Causality::Output, ..) => {
                return Err(ModelError::NotSettable {
                    name,
                    when: "ever",
                    why: "it is an output",
                })
            }
            (Causality::Independent, ..) => {
                return Err(ModelError::NotSettable {
                    name,
                    when: "ever",
                    why: "it is the independent variable",
                })
            }
            (Causality::Parameter, Variability::Fixed, Phase::Running) => {
                return Err(ModelError::NotSettable {
                    name,
                    when: "after initialization",
                    why: "it is a fixed parameter",
                })
            }
            _ => {}
        }
        if !value.is_finite() {
            return Err(ModelError::NotFinite { name, value });
        }
        if let (Some(min), Some(max)) = (v.min, v.max) {
            if value < min || value > max {
                return Err(ModelError::OutOfRange {
                    name,
                    value,
                    min,
                    max,
                });
            }
        }
        self.data.values[r as usize] = value;
        Ok(())
    }

    /// The parameter point of the current values.
    pub fn point(&self) -> Parameters {
        let v = &self.data.values;
        let mut p = self.reduced.nominal.clone();
        let track = |i: usize| v[vr::TRACK as usize + i];
        for (i, name) in TRACK_PARAMETERS.iter().enumerate() {
            let slot = match *name {
                "K_RV" => &mut p.K_RV,
                "K_RL" => &mut p.K_RL,
                "C_RV" => &mut p.C_RV,
                "C_RL" => &mut p.C_RL,
                "K_SV" => &mut p.K_SV,
                "K_SL" => &mut p.K_SL,
                "C_SV" => &mut p.C_SV,
                _ => &mut p.C_SL,
            };
            *slot = track(i);
        }
        p.mu = v[vr::MU as usize];
        p.sliding = v[vr::SLIDING as usize];
        p.wheel_load = v[vr::WHEEL_LOAD as usize];
        p
    }

    fn inputs(&self) -> [f64; 4] {
        let i0 = vr::IRREGULARITY as usize;
        [0, 1, 2, 3].map(|c| self.data.values[i0 + c])
    }

    /// Sets the initial state from `initial_disturbance` and computes the outputs at `start`.
    pub fn initialize(&mut self, start: f64) -> Result<(), ModelError> {
        let n = self.reduced.size();
        let rows = &self.reduced.normal_rows;
        let v: Vec<f64> = (0..n).map(|k| (0..4).map(|c| rows[(c, k)]).sum()).collect();
        let sep = (0..4)
            .map(|c| (0..n).map(|k| rows[(c, k)] * v[k]).sum::<f64>().abs())
            .fold(0.0, f64::max);
        let d = self.data.values[vr::INITIAL_DISTURBANCE as usize];
        let mut x = vec![0.0; 2 * n];
        if sep > 0.0 {
            for k in 0..n {
                x[k] = d * v[k] / sep;
            }
        }
        self.sim.set_state(x.clone());
        self.data.x = x;
        self.data.time = start;
        self.data.growth_index = 0.0;
        self.update_outputs()
    }

    /// Advances by `h` with the current inputs held constant.
    pub fn step(&mut self, h: f64) -> Result<(), ModelError> {
        let point = self.point();
        let growth = self.sim.prepare(&self.reduced, &point)?.max_growth_rate;
        let r = self.inputs();
        if !self.sim.step(&self.reduced, &point, &r, h)? {
            return Err(ModelError::Overflow {
                time: self.data.time,
                growth_index: self.data.growth_index,
            });
        }
        self.data.time += h;
        self.data.growth_index += growth.max(0.0) * h;
        self.update_outputs()
    }

    /// Recomputes every output from the current values and state (the spectrum is read in place:
    /// a copy of its mode vectors cost more than the step itself on the default model).
    pub fn update_outputs(&mut self) -> Result<(), ModelError> {
        let point = self.point();
        let r = self.inputs();
        let speed = self.data.values[vr::TRAIN_SPEED as usize];
        let s: &ReducedSpectrum = self.sim.prepare(&self.reduced, &point)?;
        let dominant = s.modes.iter().max_by(|a, b| a.real.total_cmp(&b.real));
        let (min_zeta, max_growth) = if s.modes.is_empty() {
            (1.0, 0.0)
        } else {
            (s.min_effective_damping_ratio, s.max_growth_rate)
        };
        let dominant_hz = dominant.map_or(0.0, |m| m.frequency_hz);
        let unstable = s.unstable_count as f64;
        let wavelength = s.dominant_unstable_frequency_hz.map_or(0.0, |f| speed / f);
        let forces = self.sim.outputs(&r);
        let out = &mut self.data.values;
        out[vr::MIN_ZETA as usize] = min_zeta;
        out[vr::MAX_GROWTH as usize] = max_growth;
        out[vr::DOMINANT_FREQUENCY as usize] = dominant_hz;
        out[vr::UNSTABLE_COUNT as usize] = unstable;
        out[vr::WAVELENGTH as usize] = wavelength;
        out[vr::GROWTH_INDEX as usize] = self.data.growth_index;
        for (c, f) in forces.iter().enumerate().take(4) {
            out[vr::CONTACT_FORCE as usize + c] = *f;
        }
        Ok(())
    }
}

fn start_values(table: &[Variable]) -> Vec<f64> {
    table.iter().map(|v| v.start.unwrap_or(0.0)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An unstable run that outgrows floating point stops with an error and keeps its last
    /// finite state, instead of returning NaN outputs with an OK status.
    #[test]
    fn overflowing_response_is_an_error_and_keeps_the_last_finite_state() {
        let mut m = WheelRail::new(crate::synthetic::reduced_model()).expect("model");
        m.set(vr::MU, VarType::Real, 0.8, Phase::Setup).expect("mu");
        m.initialize(0.0).expect("initialize");
        let rate = m.get(vr::MAX_GROWTH, VarType::Real).unwrap();
        assert!(rate > 0.0, "the synthetic model is unstable at mu = 0.8");
        // exp(rate·h) = e^200 per step overflows f64 within a few steps.
        let h = 200.0 / rate;
        let mut failure = None;
        for _ in 0..10 {
            if let Err(e) = m.step(h) {
                failure = Some(e);
                break;
            }
        }
        let e = failure.expect("the response overflows");
        assert!(matches!(e, ModelError::Overflow { .. }), "{e}");
        assert!(m.state().iter().all(|v| v.is_finite()));
        let force = m.get(vr::CONTACT_FORCE, VarType::Real).unwrap();
        assert!(force.is_finite());
    }
}
