//! FMU states: a deep copy of plain data, and its versioned, size-checked serialization
//! (magic, format version, counts, then little-endian numbers; no pointers).

use crate::model::ModelData;
use crate::state::State;

const MAGIC: &[u8; 8] = b"WRFMUST\x1a";
const VERSION: u32 = 1;

/// Everything needed to continue a simulation from a saved point.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    pub data: ModelData,
    pub state: State,
    pub start_time: f64,
    pub stop_time: Option<f64>,
}

impl Snapshot {
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut out = Vec::new();
        out.extend_from_slice(MAGIC);
        out.extend_from_slice(&VERSION.to_le_bytes());
        out.extend_from_slice(&(self.data.values.len() as u32).to_le_bytes());
        out.extend_from_slice(&(self.data.x.len() as u32).to_le_bytes());
        out.push(self.state as u8);
        out.push(u8::from(self.stop_time.is_some()));
        let scalars = [
            self.data.time,
            self.data.growth_index,
            self.start_time,
            self.stop_time.unwrap_or(0.0),
        ];
        for v in scalars.iter().chain(&self.data.values).chain(&self.data.x) {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out
    }

    /// Parses bytes of [`Snapshot::to_bytes`]; `values`/`states` are the counts this model needs.
    pub fn from_bytes(bytes: &[u8], values: usize, states: usize) -> Result<Snapshot, String> {
        const HEAD: usize = 8 + 4 + 4 + 4 + 2;
        if bytes.len() < HEAD || &bytes[..8] != MAGIC {
            return Err(format!(
                "serialized FMU state of {} bytes is not a WheelRail state",
                bytes.len()
            ));
        }
        let u32_at = |i: usize| u32::from_le_bytes([bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]]);
        let version = u32_at(8);
        if version != VERSION {
            return Err(format!(
                "serialized FMU state has format version {version}; this FMU reads version {VERSION}"
            ));
        }
        let (nv, nx) = (u32_at(12) as usize, u32_at(16) as usize);
        if nv != values || nx != states {
            return Err(format!(
                "serialized FMU state holds {nv} values and {nx} states; this FMU has {values} and {states}"
            ));
        }
        let expected = HEAD + 8 * (4 + nv + nx);
        if bytes.len() != expected {
            return Err(format!(
                "serialized FMU state has {} bytes; {expected} expected",
                bytes.len()
            ));
        }
        let state = State::from_u8(bytes[20])
            .ok_or_else(|| format!("serialized FMU state has unknown state {}", bytes[20]))?;
        let f = |k: usize| {
            let i = HEAD + 8 * k;
            let mut b = [0u8; 8];
            b.copy_from_slice(&bytes[i..i + 8]);
            f64::from_le_bytes(b)
        };
        Ok(Snapshot {
            data: ModelData {
                time: f(0),
                growth_index: f(1),
                values: (0..nv).map(|k| f(4 + k)).collect(),
                x: (0..nx).map(|k| f(4 + nv + k)).collect(),
            },
            state,
            start_time: f(2),
            stop_time: (bytes[21] != 0).then(|| f(3)),
        })
    }
}
