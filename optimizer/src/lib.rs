//! Stability studies on top of any model of the complex modes: friction thresholds, parameter
//! sweeps with mode tracking, and minimax design optimization of the fastener parameters.
//!
//! Everything here is written against [`model::StabilityModel`]; the reduced model, the full
//! model and FMUs plug in through it ([`fmu_model::FmuStability`] drives any FMU as a black box,
//! [`fd::FiniteDifferenceModel`] gives a black box its sensitivities). [`toys`] holds small
//! models with known answers for tests and examples.

pub mod adapters;
pub mod fd;
pub mod fmu_model;
pub mod full_model;
pub mod model;
pub mod optimize;
pub mod sweep;
pub mod threshold;
pub mod toys;

pub use model::{Evaluation, Mode, ModelEvalError, StabilityModel};
