//! The versioned reduced-model file (`.wrm`).
//!
//! Layout (little-endian): 8 magic bytes [`FILE_MAGIC`], `u32` format version, `u64` header length
//! L, L bytes of UTF-8 JSON ([`Header`]: basis size, contacts, term names, nominal parameters, box,
//! band, basis description, and the list of arrays with their shapes), then the arrays in header
//! order as column-major `f64`. The total size must equal what the header implies.

use super::{ParamBox, ReducedError, ReducedModel};
use crate::model::{Parameters, SPECS};
use faer::Mat;
use std::collections::BTreeMap;
use std::path::Path;

/// First bytes of every reduced-model file.
pub const FILE_MAGIC: &[u8; 8] = b"WRREDMD\x1a";
/// Version written by this build, and the only one it reads.
pub const FORMAT_VERSION: u32 = 1;

#[derive(serde::Serialize, serde::Deserialize)]
struct Header {
    size: usize,
    contacts: usize,
    stiffness_terms: Vec<String>,
    damping_terms: Vec<String>,
    nominal: BTreeMap<String, f64>,
    param_box: ParamBox,
    band_hz: [f64; 2],
    basis: String,
    #[serde(default)]
    basis_labels: Vec<String>,
    /// (name, rows, cols) of every array, in file order.
    arrays: Vec<(String, usize, usize)>,
}

impl ReducedModel {
    fn arrays(&self) -> Vec<(String, &Mat<f64>)> {
        let mut v: Vec<(String, &Mat<f64>)> = vec![
            ("mass".into(), &self.mass),
            ("stiffness_base".into(), &self.stiffness_base),
            ("damping_base".into(), &self.damping_base),
            ("friction".into(), &self.friction),
            ("normal_rows".into(), &self.normal_rows),
            ("tangent_rows".into(), &self.tangent_rows),
        ];
        v.extend(
            self.stiffness_terms
                .iter()
                .map(|(n, m)| (format!("stiffness:{n}"), m)),
        );
        v.extend(
            self.damping_terms
                .iter()
                .map(|(n, m)| (format!("damping:{n}"), m)),
        );
        v
    }

    /// The file contents.
    pub fn to_bytes(&self) -> Vec<u8> {
        let arrays = self.arrays();
        let header = Header {
            size: self.size(),
            contacts: self.contacts(),
            stiffness_terms: self.stiffness_terms.iter().map(|(n, _)| n.clone()).collect(),
            damping_terms: self.damping_terms.iter().map(|(n, _)| n.clone()).collect(),
            nominal: SPECS
                .iter()
                .filter_map(|s| Some((s.name.to_string(), self.nominal.get(s.name)?)))
                .collect(),
            param_box: self.param_box.clone(),
            band_hz: self.band_hz,
            basis: self.basis.clone(),
            basis_labels: self.basis_labels.clone(),
            arrays: arrays
                .iter()
                .map(|(n, m)| (n.clone(), m.nrows(), m.ncols()))
                .collect(),
        };
        let json = serde_json::to_vec(&header).unwrap_or_default();
        let mut out = Vec::with_capacity(
            20 + json.len() + 8 * arrays.iter().map(|(_, m)| m.nrows() * m.ncols()).sum::<usize>(),
        );
        out.extend_from_slice(FILE_MAGIC);
        out.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
        out.extend_from_slice(&(json.len() as u64).to_le_bytes());
        out.extend_from_slice(&json);
        for (_, m) in &arrays {
            for j in 0..m.ncols() {
                for i in 0..m.nrows() {
                    out.extend_from_slice(&m[(i, j)].to_le_bytes());
                }
            }
        }
        out
    }

    /// Parses file contents written by [`ReducedModel::to_bytes`].
    pub fn from_bytes(bytes: &[u8]) -> Result<ReducedModel, ReducedError> {
        let size_err = |expected: u64| ReducedError::Size {
            expected,
            found: bytes.len() as u64,
        };
        if bytes.len() < 8 || &bytes[..8] != FILE_MAGIC {
            return Err(ReducedError::BadMagic {
                expected: String::from_utf8_lossy(FILE_MAGIC).into_owned(),
            });
        }
        if bytes.len() < 20 {
            return Err(size_err(20));
        }
        let version = u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]);
        if version != FORMAT_VERSION {
            return Err(ReducedError::UnsupportedVersion {
                found: version,
                supported: FORMAT_VERSION,
            });
        }
        let mut len8 = [0u8; 8];
        len8.copy_from_slice(&bytes[12..20]);
        let hlen = u64::from_le_bytes(len8);
        let data_start = 20u64.checked_add(hlen).ok_or_else(|| size_err(u64::MAX))?;
        if (bytes.len() as u64) < data_start {
            return Err(size_err(data_start));
        }
        let header: Header = serde_json::from_slice(&bytes[20..data_start as usize])
            .map_err(|e| ReducedError::Header(e.to_string()))?;
        let mut total = data_start;
        for (_, r, c) in &header.arrays {
            let count = (*r as u64).checked_mul(*c as u64).and_then(|x| x.checked_mul(8));
            total = count
                .and_then(|x| total.checked_add(x))
                .ok_or_else(|| ReducedError::Header("array sizes overflow".into()))?;
        }
        if total != bytes.len() as u64 {
            return Err(size_err(total));
        }
        let mut pos = data_start as usize;
        let mut arrays: BTreeMap<String, Mat<f64>> = BTreeMap::new();
        for (name, r, c) in &header.arrays {
            let m = Mat::from_fn(*r, *c, |i, j| {
                let k = pos + 8 * (j * r + i);
                let mut b = [0u8; 8];
                b.copy_from_slice(&bytes[k..k + 8]);
                f64::from_le_bytes(b)
            });
            pos += 8 * r * c;
            arrays.insert(name.clone(), m);
        }
        let mut take = |name: &str| {
            arrays
                .remove(name)
                .ok_or_else(|| ReducedError::Header(format!("array `{name}` is missing")))
        };
        let mut nominal = Parameters::default();
        for (name, v) in &header.nominal {
            let slot = nominal
                .slot(name)
                .ok_or_else(|| ReducedError::Header(format!("unknown parameter `{name}`")))?;
            *slot = *v;
        }
        let model = ReducedModel {
            mass: take("mass")?,
            stiffness_base: take("stiffness_base")?,
            damping_base: take("damping_base")?,
            friction: take("friction")?,
            normal_rows: take("normal_rows")?,
            tangent_rows: take("tangent_rows")?,
            stiffness_terms: header
                .stiffness_terms
                .iter()
                .map(|n| Ok((n.clone(), take(&format!("stiffness:{n}"))?)))
                .collect::<Result<_, ReducedError>>()?,
            damping_terms: header
                .damping_terms
                .iter()
                .map(|n| Ok((n.clone(), take(&format!("damping:{n}"))?)))
                .collect::<Result<_, ReducedError>>()?,
            nominal,
            param_box: header.param_box,
            band_hz: header.band_hz,
            basis: header.basis,
            basis_labels: header.basis_labels,
        };
        if model.size() != header.size || model.contacts() != header.contacts {
            return Err(ReducedError::Header(
                "size or contact count disagrees with the arrays".into(),
            ));
        }
        model.check_shapes()?;
        Ok(model)
    }

    /// Writes the model to `path`.
    pub fn save(&self, path: &Path) -> Result<(), ReducedError> {
        std::fs::write(path, self.to_bytes()).map_err(|e| ReducedError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })
    }

    /// Reads a model from `path`.
    pub fn load(path: &Path) -> Result<ReducedModel, ReducedError> {
        let bytes = std::fs::read(path).map_err(|e| ReducedError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        ReducedModel::from_bytes(&bytes)
    }
}
