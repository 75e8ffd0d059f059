//! Mode shapes as VTK XML unstructured grids (ASCII `.vtu`) and a `.pvd` collection.
//!
//! Each file holds the undeformed mesh — points (m), `VTK_HEXAHEDRON` (type 12) cells whose node
//! order is the C3D8 order of [`MeshInfo::hexes`], an integer cell field `part` (wheels 1–4 →
//! 1–4, rail → 0, sleeper k → 100 + k, k from 1) — and the mode's nodal displacement:
//! `displacement` (3 components) for a real mode, `displacement_real` and `displacement_imag`
//! for a complex mode $\varphi = \varphi_r + i\varphi_i$. Constrained DOFs are written as 0.
//! The collection `<stem>.pvd` lists the files with the mode frequency in Hz as `timestep`, so
//! ParaView's time control steps through the modes.

use super::ExportError;
use crate::system::{MeshInfo, Part};
use faer::c64;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// VTK cell type of the 8-node hexahedron.
pub const VTK_HEXAHEDRON: u8 = 12;

/// A nodal value of a mode shape: real (real modes) or complex (complex modes).
pub trait ModeValue: Copy {
    /// Whether the value has an imaginary part to write.
    const COMPLEX: bool;
    fn re(self) -> f64;
    fn im(self) -> f64;
}

impl ModeValue for f64 {
    const COMPLEX: bool = false;
    fn re(self) -> f64 {
        self
    }
    fn im(self) -> f64 {
        0.0
    }
}

impl ModeValue for c64 {
    const COMPLEX: bool = true;
    fn re(self) -> f64 {
        self.re
    }
    fn im(self) -> f64 {
        self.im
    }
}

/// Integer code of a part in the `part` cell field.
pub fn part_code(p: Part) -> u32 {
    match p {
        Part::Rail => 0,
        Part::Wheel(i) => 1 + u32::from(i),
        Part::Sleeper(k) => 101 + u32::from(k),
    }
}

/// Writes `<stem>_NNN.vtu` for every `(frequency_hz, shape)` (shape indexed by global DOF) and
/// `<stem>.pvd` into `dir` (created if missing). Returns the paths of the `.vtu` files.
pub fn write_mode_shapes<T: ModeValue>(
    dir: &Path,
    stem: &str,
    mesh: &MeshInfo,
    shapes: &[(f64, Vec<T>)],
) -> Result<Vec<PathBuf>, ExportError> {
    let ndof = mesh
        .node_dofs
        .iter()
        .flatten()
        .flatten()
        .map(|&d| d + 1)
        .max()
        .unwrap_or(0);
    for (i, (_, s)) in shapes.iter().enumerate() {
        if s.len() < ndof {
            return Err(ExportError::ShapeLength {
                mode: i + 1,
                expected: ndof,
                got: s.len(),
            });
        }
    }
    std::fs::create_dir_all(dir).map_err(|e| ExportError::io(dir, e))?;
    let geometry = geometry_xml(mesh);
    let mut files = Vec::with_capacity(shapes.len());
    for (i, (_, shape)) in shapes.iter().enumerate() {
        let path = dir.join(format!("{stem}_{:03}.vtu", i + 1));
        let text = grid_xml(mesh, &geometry, shape);
        std::fs::write(&path, text).map_err(|e| ExportError::io(&path, e))?;
        files.push(path);
    }
    let pvd = dir.join(format!("{stem}.pvd"));
    std::fs::write(&pvd, collection_xml(shapes, &files)).map_err(|e| ExportError::io(&pvd, e))?;
    Ok(files)
}

/// Points, Cells and the `part` CellData, shared by all modes.
fn geometry_xml(mesh: &MeshInfo) -> String {
    let mut s = String::new();
    s.push_str(
        "      <Points>\n        <DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n",
    );
    for p in &mesh.nodes {
        let _ = writeln!(s, "          {:e} {:e} {:e}", p[0], p[1], p[2]);
    }
    s.push_str("        </DataArray>\n      </Points>\n      <Cells>\n");
    s.push_str("        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n");
    for h in &mesh.hexes {
        let ids: Vec<String> = h.iter().map(|n| n.to_string()).collect();
        let _ = writeln!(s, "          {}", ids.join(" "));
    }
    s.push_str(
        "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n",
    );
    for k in 1..=mesh.hexes.len() {
        let _ = writeln!(s, "          {}", 8 * k);
    }
    s.push_str("        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n");
    for _ in &mesh.hexes {
        let _ = writeln!(s, "          {VTK_HEXAHEDRON}");
    }
    s.push_str("        </DataArray>\n      </Cells>\n      <CellData Scalars=\"part\">\n");
    s.push_str("        <DataArray type=\"Int32\" Name=\"part\" format=\"ascii\">\n");
    for &p in &mesh.hex_part {
        let _ = writeln!(s, "          {}", part_code(p));
    }
    s.push_str("        </DataArray>\n      </CellData>\n");
    s
}

/// A point field: its name and the part of the value it writes.
type Field<T> = (&'static str, fn(T) -> f64);

fn grid_xml<T: ModeValue>(mesh: &MeshInfo, geometry: &str, shape: &[T]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n  <UnstructuredGrid>\n",
    );
    let _ = writeln!(
        s,
        "    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">",
        mesh.nodes.len(),
        mesh.hexes.len()
    );
    let fields: &[Field<T>] = if T::COMPLEX {
        &[("displacement_real", T::re), ("displacement_imag", T::im)]
    } else {
        &[("displacement", T::re)]
    };
    let _ = writeln!(s, "      <PointData Vectors=\"{}\">", fields[0].0);
    for (name, part) in fields {
        let _ = writeln!(
            s,
            "        <DataArray type=\"Float64\" Name=\"{name}\" NumberOfComponents=\"3\" format=\"ascii\">"
        );
        for dofs in &mesh.node_dofs {
            let v = dofs.map(|d| d.map_or(0.0, |d| part(shape[d])));
            let _ = writeln!(s, "          {:e} {:e} {:e}", v[0], v[1], v[2]);
        }
        s.push_str("        </DataArray>\n");
    }
    s.push_str("      </PointData>\n");
    s.push_str(geometry);
    s.push_str("    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
    s
}

fn collection_xml<T>(shapes: &[(f64, Vec<T>)], files: &[PathBuf]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for ((f, _), path) in shapes.iter().zip(files) {
        let name = path.file_name().map(|n| n.to_string_lossy()).unwrap_or_default();
        let _ = writeln!(
            s,
            "    <DataSet timestep=\"{f:e}\" group=\"\" part=\"0\" file=\"{name}\"/>"
        );
    }
    s.push_str("  </Collection>\n</VTKFile>\n");
    s
}
