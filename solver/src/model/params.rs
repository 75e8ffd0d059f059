//! [`Parameters`]: every model parameter as a named field, generated from one table together with
//! the vocabulary [`SPECS`], so that a name means the same thing in the model file, on the command
//! line, in the FMU and in JSON. All values are SI.
#![allow(non_snake_case)]

use super::spec::{Kind, ParamSpec, Range};

macro_rules! parameter_table {
    ($( $section:literal { $( $name:ident : $kind:ident = $default:expr, $unit:literal, $range:expr, $doc:literal; )* } )*) => {
        /// All model parameters, SI units (see [`SPECS`] for each one's unit, range and meaning).
        #[derive(Clone, Debug, PartialEq, serde::Serialize)]
        pub struct Parameters {
            $($( #[doc = $doc] pub $name: f64, )*)*
        }

        /// The vocabulary, in model-file order.
        pub const SPECS: &[ParamSpec] = &[
            $($( ParamSpec {
                name: stringify!($name),
                section: $section,
                kind: Kind::$kind,
                default: $default,
                unit: $unit,
                range: $range,
                doc: $doc,
            }, )*)*
        ];

        impl Default for Parameters {
            fn default() -> Self {
                Parameters { $($( $name: $default, )*)* }
            }
        }

        impl Parameters {
            /// Value of the parameter called `name`, if there is one.
            pub fn get(&self, name: &str) -> Option<f64> {
                match name {
                    $($( stringify!($name) => Some(self.$name), )*)*
                    _ => None,
                }
            }

            /// Mutable slot of the parameter called `name` (no validation: see `Model::set`).
            pub(crate) fn slot(&mut self, name: &str) -> Option<&mut f64> {
                match name {
                    $($( stringify!($name) => Some(&mut self.$name), )*)*
                    _ => None,
                }
            }
        }
    };
}

const STIFF: Range = Range::non_negative();
const POS: Range = Range::positive();

parameter_table! {
    "material" {
        E: Real = 2.06e11, "Pa", POS, "Young's modulus of the wheel and rail steel";
        nu: Real = 0.3, "-", Range::right_open(0.0, 0.5), "Poisson's ratio of the steel";
        rho: Real = 7800.0, "kg/m^3", POS, "density of the steel";
        steel_damping_ratio: Real = 1.0e-4, "-", Range::right_open(0.0, 0.2), "viscous damping ratio of the steel at steel_damping_ref_hz (stiffness-proportional Rayleigh damping; measured wheel modes: 1e-4 to 1e-3)";
        steel_damping_ref_hz: Real = 1000.0, "Hz", POS, "frequency at which the steel has steel_damping_ratio";
    }
    "rail" {
        rail_length: Real = 46.0, "m", Range::open(1.0, 1000.0), "length of the 60 kg/m rail (ends free)";
        crown_radius: Real = 0.3, "m", POS, "transverse radius of the rail crown (Hertz contact)";
        rail_element_length: Real = 0.05, "m", POS, "element length along the track at mesh_refinement = 1";
    }
    "sleeper" {
        sleeper_spacing: Real = 0.6, "m", POS, "distance between sleeper centres";
        sleeper_width: Real = 0.16, "m", POS, "sleeper block size along the rail";
        sleeper_length: Real = 0.6, "m", POS, "sleeper block size across the rail (under one rail)";
        sleeper_height: Real = 0.2, "m", POS, "sleeper block height";
        sleeper_E: Real = 3.6e10, "Pa", POS, "Young's modulus of the sleeper concrete";
        sleeper_nu: Real = 0.2, "-", Range::right_open(0.0, 0.5), "Poisson's ratio of the sleeper concrete";
        sleeper_rho: Real = 2500.0, "kg/m^3", POS, "density of the sleeper concrete";
    }
    "fastener" {
        K_RV: Real = 5.0e7, "N/m", STIFF, "fastener vertical stiffness per sleeper (rail to sleeper)";
        K_RL: Real = 2.5e7, "N/m", STIFF, "fastener lateral stiffness per sleeper";
        K_RX: Real = 2.0e7, "N/m", STIFF, "fastener longitudinal stiffness per sleeper";
        C_RV: Real = 5000.0, "N s/m", STIFF, "fastener vertical damping per sleeper";
        C_RL: Real = 5200.0, "N s/m", STIFF, "fastener lateral damping per sleeper";
        C_RX: Real = 5000.0, "N s/m", STIFF, "fastener longitudinal damping per sleeper";
    }
    "support" {
        K_SV: Real = 8.9e7, "N/m", STIFF, "sleeper-to-bed vertical stiffness per sleeper";
        K_SL: Real = 5.0e7, "N/m", STIFF, "sleeper-to-bed lateral stiffness per sleeper";
        K_SX: Real = 5.0e7, "N/m", STIFF, "sleeper-to-bed longitudinal stiffness per sleeper";
        C_SV: Real = 8.98e4, "N s/m", STIFF, "sleeper-to-bed vertical damping per sleeper";
        C_SL: Real = 4.0e4, "N s/m", STIFF, "sleeper-to-bed lateral damping per sleeper";
        C_SX: Real = 4.0e4, "N s/m", STIFF, "sleeper-to-bed longitudinal damping per sleeper";
    }
    "wheel" {
        wheel_diameter: Real = 0.84, "m", Range::open(0.3, 2.0), "nominal (rolling) diameter of each wheel";
        rim_width: Real = 0.135, "m", POS, "axial width of the rim and tread";
        rim_depth: Real = 0.06, "m", POS, "radial depth of the rim below the tread";
        web_thickness: Real = 0.03, "m", POS, "axial thickness of the wheel web (disc)";
        hub_diameter: Real = 0.26, "m", POS, "outer diameter of the hub";
        bore_diameter: Real = 0.19, "m", POS, "diameter of the axle seat (hub bore)";
        hub_width: Real = 0.175, "m", POS, "axial length of the hub";
        wheel_segments: Integer = 60.0, "-", Range::closed(12.0, 2000.0), "elements around the circumference at mesh_refinement = 1";
        wheelbase: Real = 2.5, "m", POS, "distance between the two axles of a bogie";
        bogie_spacing: Real = 17.5, "m", POS, "distance between the two bogie centres of the car";
    }
    "axle_box" {
        K_PV: Real = 1.0e6, "N/m", STIFF, "vertical primary-suspension stiffness holding each wheel hub";
        K_PL: Real = 1.0e7, "N/m", STIFF, "lateral primary-suspension stiffness holding each wheel hub";
        K_PX: Real = 2.0e7, "N/m", STIFF, "longitudinal primary-suspension stiffness holding each wheel hub";
        C_PV: Real = 1.0e4, "N s/m", STIFF, "vertical primary-suspension damping of each wheel hub";
        C_PL: Real = 0.0, "N s/m", STIFF, "lateral primary-suspension damping of each wheel hub";
        C_PX: Real = 0.0, "N s/m", STIFF, "longitudinal primary-suspension damping of each wheel hub";
    }
    "contact" {
        wheel_load: Real = 75000.0, "N", POS, "vertical force on each wheel from its axle box (static wheel load)";
        contact_angle_deg: Real = 2.5, "deg", Range::open(-45.0, 45.0), "inclination of the contact normal from vertical, in the lateral plane";
        mu: Real = 0.4, "-", Range::closed(0.0, 2.0), "friction coefficient of the saturated creep force F = mu N";
        sliding: Bool = 1.0, "-", Range::closed(0.0, 1.0), "whether the wheels slide on the rail (false: no friction coupling)";
        sliding_angle_deg: Real = 0.0, "deg", Range::closed(-180.0, 180.0), "direction of the wheels' sliding in the contact plane: 0 = along the track (braking), 90 = lateral";
    }
    "analysis" {
        band_lo_hz: Real = 20.0, "Hz", Range::non_negative(), "lower end of the frequency band of interest";
        band_hi_hz: Real = 1200.0, "Hz", POS, "upper end of the frequency band of interest";
        basis_hz: Real = 2400.0, "Hz", POS, "upper frequency of the real-mode basis of the complex-eigenvalue analysis";
        mesh_refinement: Real = 0.7, "-", Range::closed(0.25, 8.0), "scales every mesh density (0.7: 104 580 DOF, 1: 261 918 DOF, 2.1: 1.65 M DOF)";
        static_correction: Bool = 1.0, "-", Range::closed(0.0, 1.0), "augment the modal basis with static correction vectors at the contacts";
    }
}
