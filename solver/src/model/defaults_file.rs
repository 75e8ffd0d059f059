//! The commented default model file (`wheelrail model --print-default`).

use super::params::SPECS;
use super::spec::Kind;

/// The default model file: every key with its default, unit, range and meaning.
pub fn default_model_file() -> String {
    let mut out = String::from(
        "# wheelrail model file (TOML). Every key is optional; the defaults below are the nominal\n\
         # model of Chen, Cui & Qian (four wheels on a 46 m 60 kg/m rail). All values are SI.\n",
    );
    let mut section = "";
    for s in SPECS {
        if s.section != section {
            section = s.section;
            out.push_str(&format!("\n[{section}]\n"));
        }
        let value = match s.kind {
            Kind::Bool => (if s.default != 0.0 { "true" } else { "false" }).to_string(),
            Kind::Integer => format!("{}", s.default as i64),
            Kind::Real => format_real(s.default),
        };
        out.push_str(&format!(
            "# {} [{}]; {}\n{} = {}\n",
            s.doc,
            s.unit,
            s.range.describe(),
            s.name,
            value
        ));
    }
    out
}

fn format_real(v: f64) -> String {
    if v != 0.0 && (v.abs() >= 1e5 || v.abs() < 1e-3) {
        format!("{v:e}")
    } else if v.fract() == 0.0 {
        format!("{v:.1}")
    } else {
        format!("{v}")
    }
}
