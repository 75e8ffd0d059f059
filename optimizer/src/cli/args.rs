//! Command-line arguments (clap).

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

#[derive(Parser, Debug)]
#[command(
    name = "wheelrail",
    version,
    about = "Rail corrugation from friction-induced self-excited vibration of the wheel–rail system"
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Show or check model files.
    Model(ModelArgs),
    /// Complex-eigenvalue stability analysis: the modes in the band, which are unstable, how
    /// strongly, what they are and how far each projected eigenpair can be trusted.
    Analyze(AnalyzeArgs),
    /// Real modes K φ = ω² M φ (rigid-body modes included) with the Sturm-sequence check.
    Modes(ModesArgs),
    /// Export the built-in model's matrices (Matrix Market).
    Export(ExportArgs),
    /// Build the parametric reduced model from a full analysis and save it.
    Reduce(ReduceArgs),
    /// The parameter value at which a mode in the band first becomes unstable.
    Threshold(ThresholdArgs),
    /// Evaluate the reduced model along one parameter (or over two) with mode tracking.
    Sweep(SweepArgs),
    /// Minimax design of fastener stiffness and damping (clarabel trust-region SQP).
    Optimize(OptimizeArgs),
    /// Package the model as an FMI 2.0 or 3.0 Co-Simulation FMU.
    Fmu(FmuArgs),
    /// The main job: analysis, friction threshold, the paper's sweeps, optimization and both FMUs.
    Study(StudyArgs),
}

#[derive(Args, Debug)]
pub struct OptimizeArgs {
    #[command(flatten)]
    pub source: ModelSource,
    /// Problem file (TOML); the built-in default problem when omitted.
    #[arg(long, value_name = "FILE")]
    pub problem: Option<PathBuf>,
    /// Reduced-model file (from `wheelrail reduce`); built from the model when omitted.
    #[arg(long, value_name = "FILE")]
    pub reduced: Option<PathBuf>,
    /// Optimize through this FMU (FMI 2.0 or 3.0 Co-Simulation) as a black box, instead of
    /// wheelrail's own model: its outputs min_effective_damping_ratio, max_growth_rate,
    /// dominant_frequency_hz and unstable_count, sensitivities by finite differences.
    #[arg(long, value_name = "FILE.fmu", conflicts_with_all = ["reduced", "model", "set"])]
    pub fmu: Option<PathBuf>,
    /// Write the result as JSON to FILE (`-`: stdout, and the table goes to stderr).
    #[arg(long, value_name = "FILE|-")]
    pub json: Option<PathBuf>,
    /// Skip the confirmation of the optimum with the full model.
    #[arg(long)]
    pub no_full_check: bool,
    /// Objective against iteration (.svg or .png).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Points of the global phase's space-filling sample (the problem file's `[search] samples`).
    #[arg(long, value_name = "N")]
    pub samples: Option<usize>,
    /// Local runs from the best separated candidates (the problem file's `[search] starts`).
    #[arg(long, value_name = "N")]
    pub starts: Option<usize>,
}

#[derive(Args, Debug)]
pub struct FmuArgs {
    #[command(flatten)]
    pub source: ModelSource,
    /// FMI version: 2 or 3.
    #[arg(long, default_value_t = 2)]
    pub fmi: u32,
    /// Reduced-model file (from `wheelrail reduce`); built from the model when omitted.
    #[arg(long, value_name = "FILE")]
    pub reduced: Option<PathBuf>,
    /// Output file (default out/WheelRail-fmi<V>.fmu).
    #[arg(long, value_name = "FILE.fmu")]
    pub out: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct StudyArgs {
    #[command(flatten)]
    pub source: ModelSource,
    /// Reduced-model file (from `wheelrail reduce` on the same model and `--set`s): skips the
    /// full analysis; the report then has no analysis table.
    #[arg(long, value_name = "FILE")]
    pub reduced: Option<PathBuf>,
    /// Output folder of the report, plots, data and FMUs.
    #[arg(long, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
}

#[derive(Args, Debug)]
pub struct ReduceArgs {
    #[command(flatten)]
    pub source: ModelSource,
    /// Reduced-model file to write.
    #[arg(long, value_name = "FILE", default_value = "out/reduced.wrm")]
    pub out: PathBuf,
}

#[derive(Args, Debug)]
pub struct ThresholdArgs {
    #[command(flatten)]
    pub source: ModelSource,
    /// Parameter to vary (e.g. mu, K_RV).
    #[arg(long)]
    pub param: String,
    #[arg(long)]
    pub from: Option<f64>,
    #[arg(long)]
    pub to: Option<f64>,
    /// User matrices instead of the built-in model (the parameter must be mu).
    #[arg(long, value_name = "DIR")]
    pub matrices: Option<PathBuf>,
    /// Reduced-model file (from `wheelrail reduce`); built from the model when omitted.
    #[arg(long, value_name = "FILE")]
    pub reduced: Option<PathBuf>,
    #[arg(long, value_name = "LO:HI")]
    pub band: Option<String>,
    #[arg(long, value_name = "FILE|-")]
    pub json: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct SweepArgs {
    #[command(flatten)]
    pub source: ModelSource,
    #[arg(long)]
    pub param: String,
    #[arg(long)]
    pub from: f64,
    #[arg(long)]
    pub to: f64,
    #[arg(long, default_value_t = 21)]
    pub steps: usize,
    /// Logarithmic spacing.
    #[arg(long)]
    pub log: bool,
    /// Second parameter: a two-parameter stability chart.
    #[arg(long)]
    pub param2: Option<String>,
    #[arg(long)]
    pub from2: Option<f64>,
    #[arg(long)]
    pub to2: Option<f64>,
    #[arg(long)]
    pub steps2: Option<usize>,
    #[arg(long)]
    pub log2: bool,
    /// Reduced-model file (from `wheelrail reduce`); built from the model when omitted.
    #[arg(long, value_name = "FILE")]
    pub reduced: Option<PathBuf>,
    /// CSV output (stdout when omitted).
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Plot (.svg or .png).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
    /// Root locus of the least damped tracked modes (.svg or .png; one-parameter sweeps).
    #[arg(long, value_name = "FILE")]
    pub root_locus: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct AnalyzeArgs {
    #[command(flatten)]
    pub source: ModelSource,
    /// Analyse matrices M.mtx, K.mtx, [C.mtx], Kf.mtx from DIR instead of the built-in model.
    #[arg(long, value_name = "DIR")]
    pub matrices: Option<PathBuf>,
    /// Frequency band LO:HI (Hz); default from the model (20:1200).
    #[arg(long, value_name = "LO:HI")]
    pub band: Option<String>,
    /// Write the results as JSON to FILE (`-` for stdout).
    #[arg(long, value_name = "FILE|-")]
    pub json: Option<PathBuf>,
    /// Add dλ/dp of every mode for the track parameters, mu and wheel_load.
    #[arg(long)]
    pub sensitivities: bool,
    /// Write the complex mode shapes in the band as ParaView files (mode_NNN.vtu, mode.pvd) to DIR.
    #[arg(long, value_name = "DIR", conflicts_with = "matrices")]
    pub vtu: Option<PathBuf>,
    /// Evaluate the reduced model FILE (from `wheelrail reduce`) at its nominal point with the
    /// --set overrides, instead of a full analysis: seconds instead of minutes, no residuals.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["matrices", "vtu", "band"])]
    pub reduced: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct ModesArgs {
    #[command(flatten)]
    pub source: ModelSource,
    #[arg(long, value_name = "DIR")]
    pub matrices: Option<PathBuf>,
    /// Number of lowest modes.
    #[arg(long, value_name = "N", conflicts_with = "fmax")]
    pub count: Option<usize>,
    /// All modes below this frequency (Hz).
    #[arg(long, value_name = "HZ")]
    pub fmax: Option<f64>,
    #[arg(long, value_name = "FILE|-")]
    pub json: Option<PathBuf>,
    /// Write the mode shapes as ParaView files (mode_NNN.vtu, mode.pvd) to DIR.
    #[arg(long, value_name = "DIR", conflicts_with = "matrices")]
    pub vtu: Option<PathBuf>,
}

#[derive(Args, Debug)]
pub struct ExportArgs {
    #[command(flatten)]
    pub source: ModelSource,
    /// Write M.mtx, K.mtx, C.mtx and Kf.mtx (friction per unit mu) to DIR.
    #[arg(long, value_name = "DIR")]
    pub mtx: Option<PathBuf>,
    /// Write the model as a CalculiX / ABAQUS input deck with a *FREQUENCY step to FILE.
    #[arg(long, value_name = "FILE.inp")]
    pub inp: Option<PathBuf>,
    /// Number of eigenfrequencies requested by the deck's *FREQUENCY step.
    #[arg(long, value_name = "N", default_value_t = 30)]
    pub inp_modes: usize,
    /// Also write the dashpots (DASHPOT1/DASHPOT2: ABAQUS only, CalculiX rejects them).
    #[arg(long)]
    pub inp_dashpots: bool,
}

/// Where the model comes from: a model file with overrides.
#[derive(Args, Debug, Clone, Default)]
pub struct ModelSource {
    /// Model file (TOML); the built-in default model when omitted.
    #[arg(long, value_name = "FILE")]
    pub model: Option<PathBuf>,
    /// Override one parameter, e.g. `--set mu=0.3` (repeatable).
    #[arg(long = "set", value_name = "NAME=VALUE")]
    pub set: Vec<String>,
}

#[derive(Args, Debug)]
pub struct ModelArgs {
    /// Print the default model file, with every key commented.
    #[arg(long)]
    pub print_default: bool,
    /// Check a model file (with --set overrides) and print the resolved parameters.
    #[command(flatten)]
    pub source: ModelSource,
}
