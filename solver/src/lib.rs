//! wheelrail-solver: finite-element model of four wheels on a 60 kg/m rail, its real modes and
//! its complex-eigenvalue (friction-induced) stability analysis.

pub mod contact;
pub mod model;
pub mod reduced;
pub mod system;
