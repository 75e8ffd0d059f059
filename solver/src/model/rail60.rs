//! Reference section properties of the CHN60 (60 kg/m) rail that the meshed profile must match.

/// Cross-section area (m²).
pub const RAIL_AREA: f64 = 7.745e-3;
/// Second moment of area for vertical bending, about the horizontal axis (m⁴).
pub const RAIL_I_VERTICAL: f64 = 3.217e-5;
/// Second moment of area for lateral bending, about the vertical axis (m⁴).
pub const RAIL_I_LATERAL: f64 = 5.24e-6;
/// Height of the centroid above the rail foot (m).
pub const RAIL_CENTROID_HEIGHT: f64 = 0.0809;
/// Overall height (m), foot width (m), head width (m), web thickness (m).
pub const RAIL_HEIGHT: f64 = 0.176;
pub const RAIL_FOOT_WIDTH: f64 = 0.150;
pub const RAIL_HEAD_WIDTH: f64 = 0.073;
pub const RAIL_WEB_THICKNESS: f64 = 0.0165;
