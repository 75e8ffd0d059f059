//! Range and consistency checks of parameter values.

use super::params::Parameters;
use super::spec::{Kind, ParamSpec};
use super::ModelError;

/// Minimum number of elements per shortest bending wavelength of the rail in the band.
pub const MIN_ELEMENTS_PER_WAVELENGTH: f64 = 6.0;

pub(super) fn check_value(spec: &ParamSpec, value: f64) -> Result<(), ModelError> {
    let out = |allowed: String| ModelError::OutOfRange {
        key: spec.name.into(),
        value: format!("{value}"),
        allowed,
    };
    if !spec.range.contains(value) {
        return Err(out(format!("{} ({})", spec.range.describe(), spec.unit)));
    }
    match spec.kind {
        Kind::Integer if value.fract() != 0.0 => Err(out("a whole number".into())),
        Kind::Bool if value != 0.0 && value != 1.0 => Err(out("true or false".into())),
        _ => Ok(()),
    }
}

/// Shortest wavelength (m) of lateral bending waves of the free 60 kg/m rail at `f_hz`
/// (Euler–Bernoulli: k⁴ = ω² ρA / (E I_lateral)); shorter than vertical bending, torsion
/// and longitudinal waves in the band.
pub fn rail_bending_wavelength(p: &Parameters, f_hz: f64) -> f64 {
    let area = super::rail60::RAIL_AREA;
    let i_lat = super::rail60::RAIL_I_LATERAL;
    let omega = 2.0 * std::f64::consts::PI * f_hz;
    let k = (omega * omega * p.rho * area / (p.E * i_lat)).powf(0.25);
    2.0 * std::f64::consts::PI / k
}

pub(super) fn check_consistency(p: &Parameters) -> Result<(), ModelError> {
    let bad = |msg: String| Err(ModelError::Inconsistent(msg));
    if p.band_lo_hz >= p.band_hi_hz {
        return bad(format!(
            "band_lo_hz = {} must be below band_hi_hz = {}: the band is inverted or empty",
            p.band_lo_hz, p.band_hi_hz
        ));
    }
    if p.basis_hz < p.band_hi_hz {
        return bad(format!(
            "basis_hz = {} must be at least band_hi_hz = {} (practice: 1.5-2.5 times the top of the band)",
            p.basis_hz, p.band_hi_hz
        ));
    }
    let h = p.rail_element_length / p.mesh_refinement;
    let wavelength = rail_bending_wavelength(p, p.band_hi_hz);
    if h > wavelength / MIN_ELEMENTS_PER_WAVELENGTH {
        return bad(format!(
            "rail_element_length / mesh_refinement = {h:.4} m is too coarse for band_hi_hz = {} Hz: \
             the shortest rail bending wavelength there is {wavelength:.3} m and needs at least \
             {MIN_ELEMENTS_PER_WAVELENGTH} elements, i.e. an element length <= {:.4} m",
            p.band_hi_hz,
            wavelength / MIN_ELEMENTS_PER_WAVELENGTH
        ));
    }
    let radius = p.wheel_diameter / 2.0;
    let arc = 2.0 * std::f64::consts::PI * radius / (p.wheel_segments * p.mesh_refinement);
    // Flexural waves in the wheel web are slower than in the rail; require the same rule on the
    // tread circumference with the rail wavelength as a conservative bound.
    if arc > wavelength / MIN_ELEMENTS_PER_WAVELENGTH {
        return bad(format!(
            "wheel_segments = {} gives {arc:.4} m per element on the tread, too coarse for band_hi_hz = {} Hz (at most {:.4} m)",
            p.wheel_segments,
            p.band_hi_hz,
            wavelength / MIN_ELEMENTS_PER_WAVELENGTH
        ));
    }
    if !(p.bore_diameter < p.hub_diameter && p.hub_diameter < p.wheel_diameter - 2.0 * p.rim_depth) {
        return bad(format!(
            "wheel geometry: need bore_diameter ({}) < hub_diameter ({}) < wheel_diameter - 2 rim_depth ({})",
            p.bore_diameter,
            p.hub_diameter,
            p.wheel_diameter - 2.0 * p.rim_depth
        ));
    }
    if p.web_thickness >= p.rim_width || p.web_thickness >= p.hub_width {
        return bad(format!(
            "web_thickness = {} must be thinner than rim_width ({}) and hub_width ({})",
            p.web_thickness, p.rim_width, p.hub_width
        ));
    }
    if p.sleeper_width >= p.sleeper_spacing {
        return bad(format!(
            "sleeper_width = {} must be less than sleeper_spacing = {}",
            p.sleeper_width, p.sleeper_spacing
        ));
    }
    let span = p.bogie_spacing + p.wheelbase;
    if span >= p.rail_length - 2.0 * p.sleeper_spacing {
        return bad(format!(
            "the wheels span bogie_spacing + wheelbase = {span} m, which does not fit on rail_length = {} m",
            p.rail_length
        ));
    }
    if p.wheelbase >= p.bogie_spacing {
        return bad(format!(
            "wheelbase = {} must be less than bogie_spacing = {}",
            p.wheelbase, p.bogie_spacing
        ));
    }
    Ok(())
}
