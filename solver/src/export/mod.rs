//! Export of the model and its modes to other tools.
//!
//! * [`vtu`]: mode shapes as VTK XML unstructured grids (`.vtu`, one per mode) and a `.pvd`
//!   collection for ParaView, with the mode frequency (Hz) as the collection's `timestep`.
//! * [`inp`]: the model as a CalculiX / ABAQUS input deck with a `*FREQUENCY` step.
//!
//! Both read the assembled [`crate::system::System`] (its [`crate::system::MeshInfo`]) and the
//! parameter values, never the mesh generator, so they write what the analyses actually solve.

pub mod inp;
pub mod vtu;

pub use inp::{write_inp, InpOptions};
pub use vtu::{write_mode_shapes, ModeValue};

/// Why an export failed.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    #[error("cannot write {path}: {message}")]
    Io { path: String, message: String },
    #[error("mode {mode}: shape has {got} entries, the mesh has {expected} DOF")]
    ShapeLength {
        mode: usize,
        expected: usize,
        got: usize,
    },
    #[error("no value for coefficient `{0}` in the parameters")]
    Coefficient(String),
}

impl ExportError {
    pub(crate) fn io(path: &std::path::Path, e: impl std::fmt::Display) -> Self {
        ExportError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        }
    }
}
