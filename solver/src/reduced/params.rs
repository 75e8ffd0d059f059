//! The parameter box of a reduced model: where its basis is trusted.

use super::ReducedError;
use crate::model::{Parameters, SPECS};
use crate::system::CONTACT_STIFFNESS;
use std::collections::BTreeMap;

/// Parameters that a point may set freely (they do not change the reduced matrices).
const FREE: &[&str] = &["sliding", "band_lo_hz", "band_hi_hz"];

/// Parameter name → [lo, hi] (SI units of the parameter).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ParamBox(pub BTreeMap<String, [f64; 2]>);

impl ParamBox {
    /// The default box around `nominal` for the coefficients `names`: stiffness `K_*` 0.2–10 ×
    /// nominal, damping `C_*` 1–50 × nominal, `mu` 0–0.8, `wheel_load` 0.5–1.5 × nominal (when the
    /// contact stiffness is a coefficient).
    pub fn default_for(names: &[String], nominal: &Parameters) -> ParamBox {
        let mut b = BTreeMap::new();
        b.insert("mu".to_string(), [0.0, 0.8]);
        for name in names {
            if name == CONTACT_STIFFNESS {
                let w = nominal.wheel_load;
                b.insert("wheel_load".to_string(), [0.5 * w, 1.5 * w]);
                continue;
            }
            let Some(v) = nominal.get(name) else { continue };
            let range = if name.starts_with("K_") {
                [0.2 * v, 10.0 * v]
            } else if name.starts_with("C_") {
                [v, 50.0 * v]
            } else {
                [v, v]
            };
            b.insert(name.clone(), range);
        }
        ParamBox(b)
    }

    /// The box of a reduced model of `system` built at `nominal`, known before any modal
    /// analysis (the coefficients of its affine stiffness and damping terms).
    pub fn for_system(system: &crate::system::System, nominal: &Parameters) -> ParamBox {
        let mut names: Vec<String> = Vec::new();
        for (name, _) in system.stiffness.terms.iter().chain(&system.damping.terms) {
            if !names.contains(name) {
                names.push(name.clone());
            }
        }
        ParamBox::default_for(&names, nominal)
    }

    /// [lo, hi] of `name`, if it is a parameter of the box.
    pub fn range(&self, name: &str) -> Option<[f64; 2]> {
        self.0.get(name).copied()
    }

    /// Checks `point`: every boxed parameter inside its range (a relative slack of 1e-12), every
    /// other parameter (except the free ones) equal to its nominal value.
    pub fn check(&self, point: &Parameters, nominal: &Parameters) -> Result<(), ReducedError> {
        for spec in SPECS {
            let name = spec.name;
            let value = point.get(name).unwrap_or(f64::NAN);
            if !value.is_finite() {
                return Err(ReducedError::NotFinite {
                    name: name.into(),
                    value,
                });
            }
            if let Some([lo, hi]) = self.range(name) {
                let slack = 1e-12 * lo.abs().max(hi.abs());
                if value < lo - slack || value > hi + slack {
                    return Err(ReducedError::OutOfBox {
                        name: name.into(),
                        value,
                        lo,
                        hi,
                    });
                }
            } else if !FREE.contains(&name) {
                let nom = nominal.get(name).unwrap_or(f64::NAN);
                if value != nom {
                    return Err(ReducedError::FixedParameter {
                        name: name.into(),
                        value,
                        nominal: nom,
                        allowed: self.0.keys().cloned().collect::<Vec<_>>().join(", "),
                    });
                }
            }
        }
        Ok(())
    }
}
