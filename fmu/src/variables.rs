//! The one table of FMU variables: it generates modelDescription.xml for FMI 2 and FMI 3 and drives
//! the get/set dispatch. Value references are the positions in [`table`].

use wheelrail_solver::reduced::ReducedModel;

/// Scalar type of a variable.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
}

/// FMI causality.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Independent,
    Parameter,
    Input,
    Output,
}

/// FMI variability.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

/// FMI initial attribute.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Calculated,
}

/// One FMU variable.
#[derive(Clone, Debug, PartialEq)]
pub struct Variable {
    pub name: &'static str,
    pub vr: u32,
    pub ty: VarType,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    /// Start value (Booleans 0/1), for parameters and inputs.
    pub start: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub unit: Option<&'static str>,
    pub description: String,
}

/// Value references of the variables the model logic reads or writes.
pub mod vr {
    pub const TIME: u32 = 0;
    /// First of the eight tunable track parameters, in [`super::TRACK_PARAMETERS`] order.
    pub const TRACK: u32 = 1;
    pub const INITIAL_DISTURBANCE: u32 = 9;
    pub const MU: u32 = 10;
    pub const SLIDING: u32 = 11;
    pub const WHEEL_LOAD: u32 = 12;
    pub const TRAIN_SPEED: u32 = 13;
    /// First of the four irregularity inputs.
    pub const IRREGULARITY: u32 = 14;
    pub const MIN_ZETA: u32 = 18;
    pub const MAX_GROWTH: u32 = 19;
    pub const DOMINANT_FREQUENCY: u32 = 20;
    pub const UNSTABLE_COUNT: u32 = 21;
    pub const WAVELENGTH: u32 = 22;
    pub const GROWTH_INDEX: u32 = 23;
    /// First of the four contact-force outputs.
    pub const CONTACT_FORCE: u32 = 24;
    /// Number of variables.
    pub const COUNT: u32 = 28;
}

/// The tunable track parameters (names from the model vocabulary).
pub const TRACK_PARAMETERS: [&str; 8] = ["K_RV", "K_RL", "C_RV", "C_RL", "K_SV", "K_SL", "C_SV", "C_SL"];

/// Units used by the table, with their SI base-unit exponents (kg, m, s).
pub const UNITS: &[(&str, [i32; 3])] = &[
    ("s", [0, 0, 1]),
    ("m", [0, 1, 0]),
    ("N", [1, 1, -2]),
    ("N/m", [1, 0, -2]),
    ("N.s/m", [1, 0, -1]),
    ("m/s", [0, 1, -1]),
    ("1/s", [0, 0, -1]),
    ("Hz", [0, 0, -1]),
];

/// The table for a reduced model (its nominal values are the start values, its box the limits).
pub fn table(model: &ReducedModel) -> Vec<Variable> {
    let nominal = &model.nominal;
    let range = |name: &str| model.param_box.range(name);
    let mut t = Vec::with_capacity(vr::COUNT as usize);
    let mut push = |name: &'static str,
                    ty,
                    causality,
                    variability,
                    start: Option<f64>,
                    mm: Option<[f64; 2]>,
                    unit,
                    description: String| {
        let initial = match causality {
            Causality::Parameter | Causality::Input => Some(Initial::Exact),
            Causality::Output => Some(Initial::Calculated),
            Causality::Independent => None,
        };
        t.push(Variable {
            name,
            vr: t.len() as u32,
            ty,
            causality,
            variability,
            initial,
            start,
            min: mm.map(|m| m[0]),
            max: mm.map(|m| m[1]),
            unit,
            description,
        });
    };
    use Causality::*;
    use VarType::*;
    use Variability::*;
    push(
        "time",
        Real,
        Independent,
        Continuous,
        None,
        None,
        Some("s"),
        "simulation time".into(),
    );
    for name in TRACK_PARAMETERS {
        let unit = if name.starts_with("K_") { "N/m" } else { "N.s/m" };
        let doc = wheelrail_solver::model::SPECS
            .iter()
            .find(|s| s.name == name)
            .map_or("", |s| s.doc);
        let start = nominal.get(name);
        let mm = range(name).or(start.map(|v| [v, v]));
        push(
            name,
            Real,
            Parameter,
            Tunable,
            start,
            mm,
            Some(unit),
            doc.to_string(),
        );
    }
    push(
        "initial_disturbance",
        Real,
        Parameter,
        Fixed,
        Some(1e-6),
        Some([0.0, 1e-2]),
        Some("m"),
        "largest contact separation of the initial state (it excites the modes that couple at the contacts)"
            .into(),
    );
    push(
        "mu",
        Real,
        Input,
        Continuous,
        Some(nominal.mu.min(0.8)),
        Some(range("mu").unwrap_or([0.0, 0.8])),
        None,
        "friction coefficient of the saturated creep force".into(),
    );
    push(
        "sliding",
        Boolean,
        Input,
        Discrete,
        Some(nominal.sliding),
        None,
        None,
        "whether the wheels slide on the rail (false: no friction coupling)".into(),
    );
    let w = nominal.wheel_load;
    push(
        "wheel_load",
        Real,
        Input,
        Continuous,
        Some(w),
        Some(range("wheel_load").unwrap_or([w, w])),
        Some("N"),
        "static vertical force on each wheel (sets the Hertz contact stiffness)".into(),
    );
    push(
        "train_speed",
        Real,
        Input,
        Continuous,
        Some(20.0),
        Some([0.0, 150.0]),
        Some("m/s"),
        "train speed (converts the unstable frequency into a corrugation wavelength)".into(),
    );
    const IRR: [&str; 4] = [
        "irregularity_1",
        "irregularity_2",
        "irregularity_3",
        "irregularity_4",
    ];
    for (i, name) in IRR.into_iter().enumerate() {
        push(
            name,
            Real,
            Input,
            Continuous,
            Some(0.0),
            Some([-0.01, 0.01]),
            Some("m"),
            format!(
                "irregularity under wheel {} (positive pushes wheel and rail apart)",
                i + 1
            ),
        );
    }
    push("min_effective_damping_ratio", Real, Output, Continuous, None, None, None,
        "smallest effective damping ratio -2 Re(lambda)/|Im(lambda)| of the modes in the band (negative: unstable)".into());
    push(
        "max_growth_rate",
        Real,
        Output,
        Continuous,
        None,
        None,
        Some("1/s"),
        "largest Re(lambda) of the modes in the band".into(),
    );
    push(
        "dominant_frequency_hz",
        Real,
        Output,
        Continuous,
        None,
        None,
        Some("Hz"),
        "frequency of the mode with the largest Re(lambda) in the band".into(),
    );
    push(
        "unstable_count",
        Integer,
        Output,
        Discrete,
        None,
        None,
        None,
        "number of unstable modes in the band".into(),
    );
    push(
        "corrugation_wavelength_m",
        Real,
        Output,
        Continuous,
        None,
        None,
        Some("m"),
        "train_speed / frequency of the fastest-growing unstable mode (0 when none is unstable)".into(),
    );
    push(
        "growth_index",
        Real,
        Output,
        Continuous,
        None,
        None,
        None,
        "integral of max(0, max Re(lambda)) over time: e-foldings gained by self-excited vibration".into(),
    );
    const CF: [&str; 4] = [
        "contact_force_1",
        "contact_force_2",
        "contact_force_3",
        "contact_force_4",
    ];
    for (i, name) in CF.into_iter().enumerate() {
        push(
            name,
            Real,
            Output,
            Continuous,
            None,
            None,
            Some("N"),
            format!(
                "fluctuation of the normal contact force of wheel {} (compression positive)",
                i + 1
            ),
        );
    }
    t
}

/// The variable called `name`.
pub fn by_name<'a>(table: &'a [Variable], name: &str) -> Option<&'a Variable> {
    table.iter().find(|v| v.name == name)
}

#[cfg(test)]
mod tests {
    #[test]
    fn value_references_are_positions_and_names_unique() {
        let model = crate::synthetic::reduced_model();
        let t = super::table(&model);
        assert_eq!(t.len() as u32, super::vr::COUNT);
        for (i, v) in t.iter().enumerate() {
            assert_eq!(v.vr as usize, i);
            assert_eq!(t.iter().filter(|w| w.name == v.name).count(), 1, "{}", v.name);
        }
        assert_eq!(t[super::vr::CONTACT_FORCE as usize].name, "contact_force_1");
        assert_eq!(t[super::vr::MU as usize].name, "mu");
        assert_eq!(t[super::vr::UNSTABLE_COUNT as usize].name, "unstable_count");
    }
}
