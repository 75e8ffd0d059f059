//! wheelrail-solver: finite-element model of four wheels on a 60 kg/m rail, its real modes and
//! its complex-eigenvalue (friction-induced) stability analysis.

pub mod analysis;
pub mod assembly;
pub mod contact;
pub mod element;
pub mod export;
pub mod mesh;
pub mod modal;
pub mod model;
pub mod mtx;
pub mod reduced;
pub mod stability;
pub mod system;
