//! Matrix Market exchange of the system matrices (`--matrices DIR`, `wheelrail export --mtx DIR`).
//!
//! A directory holds `M.mtx`, `K.mtx` (symmetric), optionally `C.mtx`, and `Kf.mtx` — the friction
//! coupling per unit μ, so the problem is (Mλ² + Cλ + K − μ·Kf)φ = 0. Files are in the coordinate
//! format, `real`, `general` or `symmetric` (only one triangle stored), 1-based indices.

use crate::system::Csc;
use faer::sparse::Triplet;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// A malformed or inconsistent Matrix Market file.
#[derive(Debug, Error)]
pub enum MtxError {
    #[error("{path}: cannot read: {source}")]
    Io { path: PathBuf, source: std::io::Error },
    #[error("{path}, line {line}: {message}")]
    Format {
        path: PathBuf,
        line: usize,
        message: String,
    },
    #[error("{path}: {message}")]
    Invalid { path: PathBuf, message: String },
}

/// Matrices read from a `--matrices` directory.
#[derive(Clone, Debug)]
pub struct UserMatrices {
    pub mass: Csc,
    pub damping: Option<Csc>,
    pub stiffness: Csc,
    /// Friction coupling per unit μ.
    pub friction: Csc,
}

fn fmt_err(path: &Path, line: usize, message: impl Into<String>) -> MtxError {
    MtxError::Format {
        path: path.to_path_buf(),
        line,
        message: message.into(),
    }
}

/// Reads one coordinate-format Matrix Market file.
pub fn read_mtx(path: &Path) -> Result<Csc, MtxError> {
    let text = std::fs::read_to_string(path).map_err(|source| MtxError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let mut lines = text.lines().enumerate();
    let (_, header) = lines.next().ok_or_else(|| fmt_err(path, 1, "empty file"))?;
    let words: Vec<String> = header
        .split_whitespace()
        .map(|w| w.to_ascii_lowercase())
        .collect();
    if words.len() != 5 || words[0] != "%%matrixmarket" || words[1] != "matrix" {
        return Err(fmt_err(
            path,
            1,
            format!("expected `%%MatrixMarket matrix coordinate real general|symmetric`, found `{header}`"),
        ));
    }
    if words[2] != "coordinate" {
        return Err(fmt_err(
            path,
            1,
            format!("format `{}` is not supported: use `coordinate`", words[2]),
        ));
    }
    if words[3] != "real" && words[3] != "integer" {
        return Err(fmt_err(
            path,
            1,
            format!("field `{}` is not supported: use `real`", words[3]),
        ));
    }
    let symmetric = match words[4].as_str() {
        "general" => false,
        "symmetric" => true,
        other => {
            return Err(fmt_err(
                path,
                1,
                format!("symmetry `{other}` is not supported: use `general` or `symmetric`"),
            ))
        }
    };
    let mut size: Option<(usize, usize, usize)> = None;
    let mut triplets = Vec::new();
    for (index, line) in lines {
        let line_no = index + 1;
        let trimmed = line.trim();
        if trimmed.is_empty() || trimmed.starts_with('%') {
            continue;
        }
        let fields: Vec<&str> = trimmed.split_whitespace().collect();
        match size {
            None => {
                let parsed: Result<Vec<usize>, _> = fields.iter().map(|f| f.parse::<usize>()).collect();
                match parsed.as_deref() {
                    Ok([r, c, n]) => size = Some((*r, *c, *n)),
                    _ => {
                        return Err(fmt_err(
                            path,
                            line_no,
                            format!("expected `rows columns entries`, found `{trimmed}`"),
                        ))
                    }
                }
            }
            Some((rows, cols, _)) => {
                if fields.len() != 3 {
                    return Err(fmt_err(
                        path,
                        line_no,
                        format!("expected `row column value`, found `{trimmed}`"),
                    ));
                }
                let (Ok(i), Ok(j), Ok(v)) = (
                    fields[0].parse::<usize>(),
                    fields[1].parse::<usize>(),
                    fields[2].parse::<f64>(),
                ) else {
                    return Err(fmt_err(
                        path,
                        line_no,
                        format!("cannot parse `{trimmed}` as `row column value`"),
                    ));
                };
                if i == 0 || j == 0 || i > rows || j > cols {
                    return Err(fmt_err(
                        path,
                        line_no,
                        format!("index ({i}, {j}) outside the {rows} x {cols} matrix (indices are 1-based)"),
                    ));
                }
                if !v.is_finite() {
                    return Err(fmt_err(
                        path,
                        line_no,
                        format!("value {v} at ({i}, {j}) is not finite"),
                    ));
                }
                triplets.push(Triplet::new(i - 1, j - 1, v));
                if symmetric && i != j {
                    triplets.push(Triplet::new(j - 1, i - 1, v));
                }
            }
        }
    }
    let Some((rows, cols, entries)) = size else {
        return Err(fmt_err(path, 1, "missing the size line `rows columns entries`"));
    };
    let stored = if symmetric {
        triplets.iter().filter(|t| t.row >= t.col).count()
    } else {
        triplets.len()
    };
    if stored != entries {
        return Err(MtxError::Invalid {
            path: path.to_path_buf(),
            message: format!("the size line announces {entries} entries but the file has {stored}"),
        });
    }
    Csc::try_new_from_triplets(rows, cols, &triplets).map_err(|e| MtxError::Invalid {
        path: path.to_path_buf(),
        message: format!("cannot assemble the matrix: {e:?}"),
    })
}

/// Writes `a` in coordinate format; `symmetric` stores the lower triangle only.
pub fn write_mtx(path: &Path, a: &Csc, symmetric: bool) -> Result<(), MtxError> {
    use std::fmt::Write as _;
    let mut body = String::new();
    let mut count = 0usize;
    for j in 0..a.ncols() {
        let rows = a.symbolic().row_idx_of_col_raw(j);
        let vals = a.val_of_col(j);
        for (&i, &v) in rows.iter().zip(vals) {
            if symmetric && i < j {
                continue;
            }
            let _ = writeln!(body, "{} {} {:.17e}", i + 1, j + 1, v);
            count += 1;
        }
    }
    let kind = if symmetric { "symmetric" } else { "general" };
    let text = format!(
        "%%MatrixMarket matrix coordinate real {kind}\n% written by wheelrail\n{} {} {count}\n{body}",
        a.nrows(),
        a.ncols()
    );
    std::fs::write(path, text).map_err(|source| MtxError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Largest |A − Aᵀ| relative to the largest |A| entry.
pub fn asymmetry(a: &Csc) -> f64 {
    let mut entries = std::collections::HashMap::new();
    let mut largest = 0.0f64;
    for j in 0..a.ncols() {
        for (&i, &v) in a.symbolic().row_idx_of_col_raw(j).iter().zip(a.val_of_col(j)) {
            *entries.entry((i, j)).or_insert(0.0) += v;
            largest = largest.max(v.abs());
        }
    }
    let mut worst = 0.0f64;
    for (&(i, j), &v) in &entries {
        let w = entries.get(&(j, i)).copied().unwrap_or(0.0);
        worst = worst.max((v - w).abs());
    }
    if largest > 0.0 {
        worst / largest
    } else {
        0.0
    }
}

/// Reads `M.mtx`, `K.mtx`, optional `C.mtx` and `Kf.mtx` from `dir` and checks that they fit.
pub fn read_matrices(dir: &Path) -> Result<UserMatrices, MtxError> {
    let file = |name: &str| dir.join(name);
    let mass = read_mtx(&file("M.mtx"))?;
    let stiffness = read_mtx(&file("K.mtx"))?;
    let damping = if file("C.mtx").exists() {
        Some(read_mtx(&file("C.mtx"))?)
    } else {
        None
    };
    let friction = read_mtx(&file("Kf.mtx"))?;
    let n = mass.nrows();
    let check = |name: &str, a: &Csc, must_be_symmetric: bool| -> Result<(), MtxError> {
        let path = file(name);
        if a.nrows() != n || a.ncols() != n {
            return Err(MtxError::Invalid {
                path,
                message: format!("is {} x {}, but M.mtx is {n} x {n}", a.nrows(), a.ncols()),
            });
        }
        if must_be_symmetric {
            let s = asymmetry(a);
            if s > 1e-10 {
                return Err(MtxError::Invalid {
                    path,
                    message: format!("must be symmetric: relative asymmetry {s:.3e} exceeds 1e-10"),
                });
            }
        }
        Ok(())
    };
    check("M.mtx", &mass, true)?;
    check("K.mtx", &stiffness, true)?;
    if let Some(c) = &damping {
        check("C.mtx", c, true)?;
    }
    check("Kf.mtx", &friction, false)?;
    Ok(UserMatrices {
        mass,
        damping,
        stiffness,
        friction,
    })
}
