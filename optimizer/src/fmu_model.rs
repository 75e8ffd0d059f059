//! Any Co-Simulation FMU (FMI 2 or FMI 3) as a [`StabilityModel`], driven as a black box.
//!
//! The FMU is unpacked into a temporary directory and loaded once; one instance serves every
//! evaluation (behind a mutex, since the trait is `Sync`): Reset, the point's values as start
//! values, initialization at t = 0, one step of [`FmuStability::step_size`], and the outputs
//! `min_effective_damping_ratio` (ζ_min), `max_growth_rate` (g = max Re λ, 1/s),
//! `dominant_frequency_hz` (f, of the mode with the largest Re λ) and `unstable_count` (n).
//! The parameters are the FMU's tunable parameters and inputs, checked against its min/max.
//!
//! # Modes from a summary
//!
//! An FMU reports a summary, not the modes. [`modes_of`] builds an [`Evaluation`] whose
//! `min_zeta()`, `max_growth()` and `unstable_count()` are the FMU's ζ_min, g and n exactly (to
//! the last bit), so both objectives of the optimizer (worst −ζ and worst Re λ) see what the FMU
//! says:
//!
//! - the **fastest-growing mode** D, λ = g + i·2πf, is the FMU's own dominant mode. When it is
//!   also the least damped (−2g/(2πf) rounds to ζ_min for an Im λ within a few ulps of 2πf), it is
//!   the only mode and carries both ζ_min and g.
//! - otherwise a **least-damped mode** Z carries ζ_min. Its frequency is not an output, so it is
//!   placed where its growth rate equals the largest one, λ = g + i·(−2g/ζ_min) (the true mode
//!   lies on the far side of that frequency: below it when unstable, above it when stable). Re λ
//!   is lowered by a few ulps where needed for −2 Re λ / Im λ to round to ζ_min; should no such
//!   pair exist nearby, Z is λ = −ζ_min·s + i·2s with s the power of two that keeps Re λ ≤ g
//!   (exact in binary floating point). (ζ_min = 0 goes with g = 0: one neutral mode D.)
//! - further **unstable modes**, λ = g/2 + i·2πf, bring the count to n (they are less damped
//!   and slower-growing than D, so they change neither the minimum nor the maximum).
//!
//! dominant_frequency_hz = 0 is the FMU's "no mode in the band": the evaluation has no modes, as
//! for the reduced model. A summary that contradicts itself (ζ_min < 0 with g ≤ 0, ζ_min > 0
//! with g ≥ 0, or D less damped than ζ_min) is an error. The count matches n except for modes
//! within 1e-9·|λ| of neutral, which an FMU that counts Re λ > 0 counts and
//! [`Evaluation::unstable_count`] (tolerance [`crate::model::STABILITY_TOL`]) does not.
//!
//! # Sensitivities
//!
//! dλ/dp of every constructed mode comes from central differences of ζ_min, g and f, so that the
//! optimizer's dζ/dp of the mode carrying ζ_min is dζ_min/dp and d Re λ/dp of the mode carrying g
//! is dg/dp: D gets d Re λ = dg, d Im λ = 2π df; Z (and the merged mode) the d Im λ that makes
//! its dζ equal dζ_min. The step is [`FmuStability::rel_step`] (1e-4) in ln p for a positive
//! parameter, ±h·max(|p|, 1) otherwise; where the central stencil would leave the FMU's
//! [min, max], the one-sided second-order formula (3f₀ − 4f₁ + f₂)/2h inward is used. Each point
//! with n sensitivities costs 1 + 2n FMU evaluations, every one counted in
//! [`StabilityModel::evaluations`].

use crate::model::{value_at, Evaluation, Mode, ModelEvalError, Point, StabilityModel};
use num_complex::Complex64;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use wheelrail_fmu::importer::{open, ImportError, ImportType, Session, Version};

/// The outputs read at every point, with their types.
pub const OUTPUTS: [(&str, ImportType); 4] = [
    ("min_effective_damping_ratio", ImportType::Real),
    ("max_growth_rate", ImportType::Real),
    ("dominant_frequency_hz", ImportType::Real),
    ("unstable_count", ImportType::Integer),
];

/// Relative slack of the range check, as for the reduced model's parameter box: a value this
/// close outside [min, max] (round-off of the design scaling) is set as the bound.
const RANGE_SLACK: f64 = 1e-12;

/// The summary outputs of the FMU at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Summary {
    pub min_zeta: f64,
    pub max_growth: f64,
    pub dominant_frequency_hz: f64,
    pub unstable_count: usize,
}

/// d/dp of the three real outputs for one parameter.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SummaryGradient {
    pub min_zeta: f64,
    pub max_growth: f64,
    pub dominant_frequency_hz: f64,
}

/// A parameter or input of the FMU.
#[derive(Debug, Clone, PartialEq)]
struct Param {
    name: String,
    ty: ImportType,
    start: Option<f64>,
    min: Option<f64>,
    max: Option<f64>,
}

impl Param {
    fn lo(&self) -> f64 {
        self.min.unwrap_or(f64::NEG_INFINITY)
    }
    fn hi(&self) -> f64 {
        self.max.unwrap_or(f64::INFINITY)
    }
}

/// An FMU as a [`StabilityModel`] (see the module documentation).
pub struct FmuStability {
    session: Mutex<Session>,
    params: Vec<Param>,
    path: PathBuf,
    version: Version,
    count: AtomicUsize,
    /// Relative finite-difference step (in ln p for positive parameters). Default 1e-4.
    pub rel_step: f64,
    /// Length of the one communication step per evaluation (s). Default 1e-4.
    pub step_size: f64,
}

impl std::fmt::Debug for FmuStability {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FmuStability")
            .field("path", &self.path)
            .field("version", &self.version)
            .field("parameters", &self.parameter_names())
            .finish_non_exhaustive()
    }
}

fn failed(what: &str, e: ImportError, log: &[String]) -> ModelEvalError {
    if log.is_empty() {
        ModelEvalError::Failed(format!("FMU {what}: {e}"))
    } else {
        ModelEvalError::Failed(format!("FMU {what}: {e}: {}", log.join("; ")))
    }
}

impl FmuStability {
    /// Unpacks and loads `path` and makes its one instance; checks that it has the outputs.
    pub fn open(path: &Path) -> Result<FmuStability, ImportError> {
        let session = open(path, "wheelrail-optimize")?;
        let d = session.description();
        for (name, ty) in OUTPUTS {
            let v = d.variable(name).map_err(|_| {
                ImportError::Description(format!(
                    "{}: no output `{name}`; the optimizer reads {}",
                    path.display(),
                    OUTPUTS.map(|o| o.0).join(", ")
                ))
            })?;
            if v.ty != ty || v.causality != "output" {
                return Err(ImportError::Description(format!(
                    "{}: `{name}` is a {:?} {} variable; the optimizer needs a {ty:?} output",
                    path.display(),
                    v.ty,
                    v.causality
                )));
            }
        }
        let params = d
            .variables
            .iter()
            .filter(|v| {
                let settable =
                    v.causality == "input" || (v.causality == "parameter" && v.variability == "tunable");
                settable && v.ty != ImportType::Other
            })
            .map(|v| Param {
                name: v.name.clone(),
                ty: v.ty,
                start: v.start,
                min: v.min,
                max: v.max,
            })
            .collect();
        let version = session.version();
        Ok(FmuStability {
            session: Mutex::new(session),
            params,
            path: path.to_path_buf(),
            version,
            count: AtomicUsize::new(0),
            rel_step: 1e-4,
            step_size: 1e-4,
        })
    }

    pub fn version(&self) -> Version {
        self.version
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Whether `value` may be set for `name`: a parameter or input of the FMU, inside its range.
    pub fn check_value(&self, name: &str, value: f64) -> Result<(), ModelEvalError> {
        self.checked(self.param(name)?, value).map(|_| ())
    }

    /// [min, max] of a parameter (infinite where the FMU gives none).
    pub fn range(&self, name: &str) -> Option<[f64; 2]> {
        self.param(name).ok().map(|p| [p.lo(), p.hi()])
    }

    fn param(&self, name: &str) -> Result<&Param, ModelEvalError> {
        self.params
            .iter()
            .find(|p| p.name == name)
            .ok_or_else(|| ModelEvalError::UnknownParameter {
                name: name.into(),
                allowed: self.parameter_names().join(", "),
            })
    }

    /// The value to set for `name` = `value`: range-checked (with [`RANGE_SLACK`]) and clamped.
    fn checked(&self, p: &Param, value: f64) -> Result<f64, ModelEvalError> {
        let (lo, hi) = (p.lo(), p.hi());
        let slack = |b: f64| if b.is_finite() { RANGE_SLACK * b.abs() } else { 0.0 };
        if !(value >= lo - slack(lo) && value <= hi + slack(hi)) {
            return Err(ModelEvalError::OutOfRange {
                name: p.name.clone(),
                value,
                lo,
                hi,
            });
        }
        Ok(value.clamp(lo, hi))
    }

    /// One FMU evaluation at `point` (counted).
    pub fn summary(&self, point: &Point) -> Result<Summary, ModelEvalError> {
        self.count.fetch_add(1, Ordering::Relaxed);
        let mut values = Vec::with_capacity(point.len());
        for (name, v) in point {
            let p = self.param(name)?;
            let v = self.checked(p, *v)?;
            if p.ty == ImportType::Integer && v.fract() != 0.0 {
                return Err(ModelEvalError::Failed(format!(
                    "`{name}` = {v}: the FMU's variable is an integer"
                )));
            }
            values.push((p, v));
        }
        let mut guard = self.session.lock().unwrap_or_else(|e| e.into_inner());
        let s = &mut **guard;
        s.clear_log();
        let run =
            |s: &mut dyn wheelrail_fmu::importer::CoSimulation| -> Result<Summary, (&str, ImportError)> {
                s.reset().map_err(|e| ("reset", e))?;
                for (p, v) in &values {
                    match p.ty {
                        ImportType::Real => s.set_real(&p.name, *v),
                        ImportType::Integer => s.set_integer(&p.name, *v as i32),
                        _ => s.set_boolean(&p.name, *v != 0.0),
                    }
                    .map_err(|e| ("set", e))?;
                }
                s.initialize(0.0).map_err(|e| ("initialization", e))?;
                s.do_step(0.0, self.step_size).map_err(|e| ("step", e))?;
                let get = |s: &mut dyn wheelrail_fmu::importer::CoSimulation, name| s.get_real(name);
                let out = Summary {
                    min_zeta: get(s, OUTPUTS[0].0).map_err(|e| ("output", e))?,
                    max_growth: get(s, OUTPUTS[1].0).map_err(|e| ("output", e))?,
                    dominant_frequency_hz: get(s, OUTPUTS[2].0).map_err(|e| ("output", e))?,
                    unstable_count: s.get_integer(OUTPUTS[3].0).map_err(|e| ("output", e))?.max(0) as usize,
                };
                Ok(out)
            };
        let out = run(s).map_err(|(what, e)| failed(what, e, &s.errors()))?;
        drop(guard);
        if ![out.min_zeta, out.max_growth, out.dominant_frequency_hz]
            .iter()
            .all(|v| v.is_finite())
        {
            return Err(ModelEvalError::Failed(format!(
                "FMU outputs are not finite at this point: {out:?}"
            )));
        }
        Ok(out)
    }

    /// Central (or one-sided, at a bound) differences of the summary for `name` at `point`.
    pub fn summary_gradient(
        &self,
        point: &Point,
        base: &Summary,
        name: &str,
    ) -> Result<SummaryGradient, ModelEvalError> {
        let p = self.param(name)?;
        if p.ty != ImportType::Real {
            return Err(ModelEvalError::Failed(format!(
                "cannot differentiate with respect to `{name}`: the FMU's variable is {:?}, not Real",
                p.ty
            )));
        }
        let v = value_at(self, point, name)?;
        let h = self.rel_step;
        // Positive parameters step in t = ln p (p = e^t), others in p itself: x(t) and dp/dt.
        let (at, dp_dt): (Box<dyn Fn(f64) -> f64>, f64) = if v > 0.0 {
            (Box::new(move |t: f64| v * t.exp()), v)
        } else {
            let s = v.abs().max(1.0);
            (Box::new(move |t: f64| v + s * t), s)
        };
        let inside = |t: f64| {
            let x = at(t);
            x >= p.lo() && x <= p.hi()
        };
        let f = |t: f64| -> Result<[f64; 3], ModelEvalError> {
            let s = self.summary(&crate::model::with_value(point, name, at(t)))?;
            Ok([s.min_zeta, s.max_growth, s.dominant_frequency_hz])
        };
        let f0 = [base.min_zeta, base.max_growth, base.dominant_frequency_hz];
        let d: [f64; 3] = if inside(h) && inside(-h) {
            let (fp, fm) = (f(h)?, f(-h)?);
            std::array::from_fn(|i| (fp[i] - fm[i]) / (2.0 * h))
        } else {
            let dir = if inside(h) && inside(2.0 * h) {
                1.0
            } else if inside(-h) && inside(-2.0 * h) {
                -1.0
            } else {
                return Err(ModelEvalError::Failed(format!(
                    "`{name}` = {v}: the FMU's range [{}, {}] is too narrow for a difference step",
                    p.lo(),
                    p.hi()
                )));
            };
            let (f1, f2) = (f(dir * h)?, f(dir * 2.0 * h)?);
            std::array::from_fn(|i| dir * (-3.0 * f0[i] + 4.0 * f1[i] - f2[i]) / (2.0 * h))
        };
        Ok(SummaryGradient {
            min_zeta: d[0] / dp_dt,
            max_growth: d[1] / dp_dt,
            dominant_frequency_hz: d[2] / dp_dt,
        })
    }
}

impl StabilityModel for FmuStability {
    fn parameter_names(&self) -> Vec<String> {
        self.params.iter().map(|p| p.name.clone()).collect()
    }

    fn default_value(&self, name: &str) -> Option<f64> {
        self.params.iter().find(|p| p.name == name)?.start
    }

    fn evaluate(&self, point: &Point, wrt: &[String]) -> Result<Evaluation, ModelEvalError> {
        let base = self.summary(point)?;
        let grads = wrt
            .iter()
            .map(|name| self.summary_gradient(point, &base, name))
            .collect::<Result<Vec<_>, _>>()?;
        let modes = modes_of(&base, (!wrt.is_empty()).then_some(grads.as_slice()))?;
        Ok(Evaluation { modes })
    }

    fn evaluations(&self) -> usize {
        self.count.load(Ordering::Relaxed)
    }
}

/// The next float above (`up`) or below `x` (finite, non-zero `x`).
fn next(x: f64, up: bool) -> f64 {
    let b = x.to_bits();
    let away = (x > 0.0) == up;
    f64::from_bits(if away { b + 1 } else { b - 1 })
}

/// `x` and its neighbours up to `k` ulps away, nearest first.
fn around(x: f64, k: usize) -> Vec<f64> {
    let mut out = vec![x];
    let (mut a, mut b) = (x, x);
    for _ in 0..k {
        a = next(a, true);
        b = next(b, false);
        out.extend([a, b]);
    }
    out
}

/// ζ as [`Mode::zeta`] computes it.
fn zeta(re: f64, im: f64) -> f64 {
    Mode::new(Complex64::new(re, im), "").zeta()
}

/// The derivative of Im λ that gives a mode at (re, im) the derivatives dζ and d Re λ.
fn d_im_for(re: f64, im: f64, d_zeta: f64, d_re: f64) -> f64 {
    im * (d_zeta * im / 2.0 + d_re) / re
}

fn inconsistent(s: &Summary, why: &str) -> ModelEvalError {
    ModelEvalError::Failed(format!(
        "the FMU's outputs contradict each other ({why}): min_effective_damping_ratio = {}, \
         max_growth_rate = {}, dominant_frequency_hz = {}, unstable_count = {}",
        s.min_zeta, s.max_growth, s.dominant_frequency_hz, s.unstable_count
    ))
}

/// dλ/dp per parameter from its summary gradient.
fn gradient(
    grads: Option<&[SummaryGradient]>,
    each: &dyn Fn(&SummaryGradient) -> Complex64,
) -> Option<Vec<Complex64>> {
    grads.map(|gs| gs.iter().map(each).collect())
}

/// The modes that reproduce `s` (see the module documentation), with dλ/dp from `grads` (one per
/// parameter) when given.
pub fn modes_of(s: &Summary, grads: Option<&[SummaryGradient]>) -> Result<Vec<Mode>, ModelEvalError> {
    let (z, g, f) = (s.min_zeta, s.max_growth, s.dominant_frequency_hz);
    if f <= 0.0 {
        return Ok(Vec::new());
    }
    if (z < 0.0 && g <= 0.0) || (z > 0.0 && g >= 0.0) {
        return Err(inconsistent(s, "the sign of ζ_min and of max Re λ differ"));
    }
    let w = 2.0 * PI * f;
    let gradient =
        |each: &dyn Fn(&SummaryGradient) -> Complex64| grads.map(|gs| gs.iter().map(each).collect());
    let mut modes = Vec::new();
    // The dominant mode, when it is also the least damped one.
    let merged = if z == 0.0 {
        (g == 0.0).then_some(w)
    } else {
        around(w, 4).into_iter().find(|im| zeta(g, *im) == z)
    };
    if let Some(im) = merged {
        let mut m = Mode::new(
            Complex64::new(g, im),
            "fastest-growing and least-damped mode (FMU summary)",
        );
        m.gradient = gradient(&|d| {
            let d_im = if g == 0.0 {
                2.0 * PI * d.dominant_frequency_hz
            } else {
                d_im_for(g, im, d.min_zeta, d.max_growth)
            };
            Complex64::new(d.max_growth, d_im)
        });
        modes.push(m);
    } else {
        // D, with Im λ moved by at most a few ulps should round-off make it less damped than ζ_min.
        let im_d = around(w, 8)
            .into_iter()
            .find(|im| zeta(g, *im) >= z)
            .ok_or_else(|| inconsistent(s, "the fastest-growing mode is less damped than ζ_min"))?;
        let mut d = Mode::new(Complex64::new(g, im_d), "fastest-growing mode (FMU summary)");
        d.gradient = gradient(&|d| Complex64::new(d.max_growth, 2.0 * PI * d.dominant_frequency_hz));
        // Z first: where its Re λ equals g, D is still the mode with the largest Re λ (the last
        // of equals), and the one reported as setting a growth-rate objective.
        modes.push(least_damped(z, g, grads));
        modes.push(d);
    }
    let unstable = modes.iter().filter(|m| m.is_unstable()).count();
    for _ in unstable..s.unstable_count {
        let mut p = Mode::new(
            Complex64::new(g / 2.0, w),
            "unstable mode (FMU summary: counted by unstable_count only)",
        );
        p.gradient = gradient(&|d| Complex64::new(d.max_growth / 2.0, 2.0 * PI * d.dominant_frequency_hz));
        modes.push(p);
    }
    Ok(modes)
}

/// Z: ζ = z exactly with Re λ ≤ g (see the module documentation); z and g are non-zero and of
/// opposite signs.
fn least_damped(z: f64, g: f64, grads: Option<&[SummaryGradient]>) -> Mode {
    let label = "least-damped mode (FMU summary: its frequency is not an FMU output)";
    let (re, im) = (0..=8)
        .scan(g, |re, k| {
            if k > 0 {
                *re = next(*re, false);
            }
            Some(*re)
        })
        .find_map(|re| {
            around(-2.0 * re / z, 4)
                .into_iter()
                .find(|im| *im > 0.0 && zeta(re, *im) == z)
                .map(|im| (re, im))
        })
        .unwrap_or_else(|| {
            // λ = −z·s + 2s·i: −2(−z·s)/(2s) = z exactly for a power of two s; Re λ ≤ g needs
            // s ≤ g/|z| when unstable and s ≥ |g|/z when stable.
            let mut k = (g / z).abs().log2().round().clamp(-900.0, 900.0) as i32;
            let ok = |k: i32| -z * 2f64.powi(k) <= g;
            let step = if z < 0.0 { -1 } else { 1 };
            while !ok(k) && k.abs() < 1000 {
                k += step;
            }
            let s = 2f64.powi(k);
            (-z * s, 2.0 * s)
        });
    let mut m = Mode::new(Complex64::new(re, im), label);
    m.gradient = gradient(grads, &|d| {
        let d_re = if (re - g).abs() <= 8.0 * f64::EPSILON * g.abs() {
            d.max_growth
        } else {
            // Z = −z·s + 2s·i with s fixed.
            d.min_zeta * re / z
        };
        Complex64::new(d_re, d_im_for(re, im, d.min_zeta, d_re))
    });
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(s: Summary) -> Vec<Mode> {
        let grads = [SummaryGradient {
            min_zeta: 0.3,
            max_growth: -2.0,
            dominant_frequency_hz: 5.0,
        }];
        let modes = modes_of(&s, Some(&grads)).unwrap();
        let e = Evaluation { modes: modes.clone() };
        assert_eq!(e.min_zeta(), s.min_zeta, "{s:?}: {modes:?}");
        assert_eq!(e.max_growth(), s.max_growth, "{s:?}: {modes:?}");
        assert_eq!(e.unstable_count(), s.unstable_count, "{s:?}: {modes:?}");
        // The mode carrying ζ_min has dζ = dζ_min, the one carrying g has d Re λ = dg.
        let zk = (0..modes.len()).find(|&k| modes[k].zeta() == s.min_zeta).unwrap();
        let dz = modes[zk].zeta_gradient().unwrap()[0];
        assert!((dz - 0.3).abs() < 1e-12 * (1.0 + dz.abs()), "{dz}");
        let gk = e.most_unstable().unwrap();
        assert_eq!(modes[gk].growth_gradient().unwrap()[0], -2.0);
        modes
    }

    fn summary(z: f64, g: f64, f: f64, n: usize) -> Summary {
        Summary {
            min_zeta: z,
            max_growth: g,
            dominant_frequency_hz: f,
            unstable_count: n,
        }
    }

    #[test]
    fn one_mode_when_the_dominant_mode_is_the_least_damped() {
        let (re, im) = (12.5, 2.0 * PI * 310.0);
        let z = -2.0 * re / im;
        let modes = check(summary(z, re, im / (2.0 * PI), 1));
        assert_eq!(modes.len(), 1);
        assert!((modes[0].frequency_hz() - 310.0).abs() < 1e-9);
    }

    #[test]
    fn two_modes_when_another_mode_is_less_damped() {
        // Unstable: D at 900 Hz grows fastest, a lower mode has the smaller ζ.
        let modes = check(summary(-0.02, 30.0, 900.0, 2));
        assert_eq!(modes.len(), 2);
        assert!(modes[0].frequency_hz() <= 900.0);
        let e = Evaluation { modes: modes.clone() };
        assert_eq!(e.modes[e.most_unstable().unwrap()].frequency_hz(), 900.0);
        // Stable.
        let modes = check(summary(0.004, -3.0, 200.0, 0));
        assert_eq!(modes.len(), 2);
        // Many unstable modes.
        let modes = check(summary(-0.02, 30.0, 900.0, 5));
        assert_eq!(modes.len(), 5);
        // A neutral dominant mode: ζ_min = 0 with max Re λ = 0.
        let neutral = modes_of(&summary(0.0, 0.0, 100.0, 0), None).unwrap();
        assert_eq!(neutral.len(), 1);
        assert_eq!(Evaluation { modes: neutral }.min_zeta(), 0.0);
        // A sweep of values: exact wherever the summary is consistent.
        for k in 0..200 {
            let x = k as f64 / 7.0;
            let f = 20.0 + 37.0 * x;
            let g = (x - 14.03) * 0.37;
            let zd = -2.0 * g / (2.0 * PI * f);
            for factor in [1.0, 1.5, 3.0] {
                let z = if zd < 0.0 { zd * factor } else { zd / factor };
                check(summary(
                    z,
                    g,
                    f,
                    usize::from(g > 0.0) * (1 + usize::from(factor > 1.0)),
                ));
            }
        }
    }

    #[test]
    fn no_mode_in_the_band_and_contradictions() {
        assert!(modes_of(&summary(1.0, 0.0, 0.0, 0), None).unwrap().is_empty());
        assert!(modes_of(&summary(-0.1, -1.0, 100.0, 1), None).is_err());
        assert!(modes_of(&summary(0.1, 1.0, 100.0, 0), None).is_err());
        assert!(modes_of(&summary(0.0, 4.0, 100.0, 1), None).is_err());
        // D would be less damped than ζ_min.
        assert!(modes_of(&summary(-0.001, 100.0, 100.0, 1), None).is_err());
    }

    #[test]
    fn neighbours_in_ulps() {
        let a = around(1.0, 2);
        assert_eq!(a[0], 1.0);
        assert!(a[1] > 1.0 && a[2] < 1.0 && a[3] > a[1] && a[4] < a[2]);
        assert!(next(-1.0, true) > -1.0);
    }
}
